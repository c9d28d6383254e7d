//! The linearly implicit stepper: the Rosenbrock-W method ROS34PW2 of Rang & Angermann (2005;
//! *BIT* 45, 761-787): four stages, order 3 with an embedded method of order 2, L-stable,
//! stiffly accurate, and a **W-method**: its order conditions hold for any matrix `J` in the
//! stage equations, not only the exact Jacobian (Hairer & Wanner, *Solving Ordinary
//! Differential Equations II*, 2nd ed., section IV.7). So `J` may be approximate, lagged over
//! steps, or contain only the stiff part of the problem; stability needs it to capture the
//! stiff eigenvalues.
//!
//! - Stage equations in Hairer & Wanner's transformed form (IV.7, (7.25)), which needs no
//!   products with `J`: `(I - h gamma J) u_i = h gamma (f(t + alpha_i h, y + sum_{j<i} a_ij
//!   u_j) + sum_{j<i} (c_ij / h) u_j)`, `y_new = y + sum m_j u_j`, error `sum (m_j - mhat_j)
//!   u_j`. The time derivative `f_t` of a non-autonomous right-hand side is taken as zero: for a
//!   W-method that is one more entry of the approximate Jacobian (of the system augmented by
//!   `t' = 1`), so the order is kept.
//! - The linear solves: the system's own ([`OdeSystem::prepare_w`] / [`OdeSystem::solve_w`],
//!   for a structured stiff part, e.g. the impact's contact friction: a rank-3 update of the
//!   identity), or else a dense `J` from [`OdeSystem::jacobian`] or forward differences and an
//!   LU of `I - h gamma J` per attempted step. The dense `J` is reused over up to
//!   [`DENSE_JACOBIAN_AGE`] accepted steps and refreshed after a rejected step.
//! - Dense output: the cubic Hermite interpolant on `(y, f)` at both ends of a step (order 3),
//!   stored in Dormand-Prince's coefficient form, so [`super::Solution::interpolate`] and the
//!   event location are shared. `f(y_new)` is the first stage of the next step: four
//!   evaluations per step.

use nalgebra::DMatrix;

use super::{
    accept_with_end_slope, all_finite, guard_step, lu, scaled, start, AfterStep, OdeSystem,
    Solution, SolverError, SolverOptions, SolverStats, Start, StepControl, Work,
};

/// Number of stages.
pub(super) const STAGES: usize = 4;
/// Diagonal coefficient `gamma`.
// The published 17-digit coefficients, kept as printed.
#[allow(clippy::excessive_precision)]
pub(super) const GAMMA: f64 = 4.358_665_215_084_590e-1;
/// `alpha_ij` (strictly lower triangular): stage arguments `y + sum alpha_ij k_j`.
// The published 17-digit coefficients, kept as printed.
#[allow(clippy::excessive_precision)]
pub(super) const ALPHA: [[f64; STAGES]; STAGES] = [
    [0.0, 0.0, 0.0, 0.0],
    [8.717_330_430_169_180_1e-1, 0.0, 0.0, 0.0],
    [
        8.445_706_001_536_942_3e-1,
        -1.129_906_423_648_418_5e-1,
        0.0,
        0.0,
    ],
    [0.0, 0.0, 1.0, 0.0],
];
/// `gamma_ij` (lower triangular, `gamma` on the diagonal).
// The published 17-digit coefficients, kept as printed.
#[allow(clippy::excessive_precision)]
pub(super) const GAMMA_IJ: [[f64; STAGES]; STAGES] = [
    [GAMMA, 0.0, 0.0, 0.0],
    [-8.717_330_430_169_180_1e-1, GAMMA, 0.0, 0.0],
    [
        -9.033_805_701_304_408_2e-1,
        5.418_067_238_809_532_6e-2,
        GAMMA,
        0.0,
    ],
    [
        2.421_238_070_609_534_6e-1,
        -1.223_250_583_904_514_7,
        5.452_602_553_351_021_4e-1,
        GAMMA,
    ],
];
/// Weights `b` (order 3).
// The published 17-digit coefficients, kept as printed.
#[allow(clippy::excessive_precision)]
pub(super) const B: [f64; STAGES] = [
    2.421_238_070_609_534_6e-1,
    -1.223_250_583_904_514_7,
    1.545_260_255_335_102_0,
    GAMMA,
];
/// Weights of the embedded method (order 2).
// The published 17-digit coefficients, kept as printed.
#[allow(clippy::excessive_precision)]
pub(super) const B_HAT: [f64; STAGES] = [
    3.781_090_314_581_936_9e-1,
    -9.604_229_221_242_317_8e-2,
    0.5,
    2.179_332_607_542_295_0e-1,
];
/// Accepted steps over which a dense (analytic or finite-difference) Jacobian is reused.
pub(super) const DENSE_JACOBIAN_AGE: usize = 4;

/// Most stages of the tableaus here.
pub(super) const MAX_STAGES: usize = 6;

/// A Rosenbrock tableau in transformed coefficients (Hairer & Wanner IV.7, (7.25)):
/// `a = alpha Gamma^-1`, `c = diag(1/gamma) - Gamma^-1`, `m = b Gamma^-1`,
/// `e = (b - bhat) Gamma^-1`, the nodes `alpha_i`, and the error exponent `1 / (q + 1)` of
/// the embedded order `q`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Transformed {
    pub stages: usize,
    pub gamma: f64,
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    pub c: [[f64; MAX_STAGES]; MAX_STAGES],
    pub m: [f64; MAX_STAGES],
    pub e: [f64; MAX_STAGES],
    pub nodes: [f64; MAX_STAGES],
    pub error_exponent: f64,
}

impl Transformed {
    /// ROS34PW2 from its `alpha`, `Gamma`, `b`, `bhat`.
    pub(super) fn ros34pw2() -> Self {
        // Inverse of the lower-triangular Gamma by forward substitution.
        let mut inv = [[0.0; STAGES]; STAGES];
        for col in 0..STAGES {
            for i in 0..STAGES {
                let mut s = if i == col { 1.0 } else { 0.0 };
                for (k, inv_k) in inv.iter().enumerate().take(i) {
                    s -= GAMMA_IJ[i][k] * inv_k[col];
                }
                inv[i][col] = s / GAMMA_IJ[i][i];
            }
        }
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        for i in 0..STAGES {
            for j in 0..i {
                a[i][j] = (0..STAGES).map(|k| ALPHA[i][k] * inv[k][j]).sum();
                c[i][j] = -inv[i][j];
            }
        }
        let mut m = [0.0; MAX_STAGES];
        let mut e = [0.0; MAX_STAGES];
        for j in 0..STAGES {
            m[j] = (0..STAGES).map(|k| B[k] * inv[k][j]).sum();
            e[j] = (0..STAGES).map(|k| (B[k] - B_HAT[k]) * inv[k][j]).sum();
        }
        let mut nodes = [0.0; MAX_STAGES];
        for i in 0..STAGES {
            nodes[i] = ALPHA[i].iter().sum();
        }
        Self {
            stages: STAGES,
            gamma: GAMMA,
            a,
            c,
            m,
            e,
            nodes,
            error_exponent: 1.0 / 3.0,
        }
    }
}

/// The linear algebra of one solve: the system's own W-solver or a dense `J` and its LU.
struct Linear {
    /// Whether the system solves with its own structured `J` (decided at the first step).
    own: Option<bool>,
    jac: DMatrix<f64>,
    matrix: DMatrix<f64>,
    pivots: Vec<usize>,
    jac_valid: bool,
    /// Whether `jac` was evaluated at the current step's start.
    jac_current: bool,
    jac_age: usize,
    /// `h gamma` of the factorised matrix (NaN: none).
    hg_lu: f64,
    f: Vec<f64>,
    f_base: Vec<f64>,
    y_pert: Vec<f64>,
}

impl Linear {
    fn new(n: usize) -> Self {
        Self {
            own: None,
            jac: DMatrix::zeros(0, 0),
            matrix: DMatrix::zeros(0, 0),
            pivots: vec![0; n],
            jac_valid: false,
            jac_current: false,
            jac_age: 0,
            hg_lu: f64::NAN,
            f: vec![0.0; n],
            f_base: vec![0.0; n],
            y_pert: vec![0.0; n],
        }
    }

    /// Prepares the solves at `(t, y)` (the system's last evaluation was `f(t, y)`); false if
    /// the dense Jacobian is not finite.
    fn prepare<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        rejected: bool,
        stats: &mut SolverStats,
    ) -> bool {
        if self.own == Some(true) && rejected {
            // The system's structured J at the step's start stays valid; only h changes.
            return true;
        }
        if self.own != Some(false) {
            let own = system.prepare_w(t, y);
            if self.own.is_none() {
                self.own = Some(own);
            }
            if own {
                return true;
            }
            self.own = Some(false);
        }
        let refresh = !self.jac_valid
            || (!self.jac_current && (rejected || self.jac_age >= DENSE_JACOBIAN_AGE));
        if !refresh {
            return true;
        }
        let n = y.len();
        if self.jac.nrows() != n {
            self.jac = DMatrix::zeros(n, n);
            self.matrix = DMatrix::zeros(n, n);
        }
        stats.jacobian_evaluations += 1;
        self.jac_valid = true;
        self.jac_current = true;
        self.jac_age = 0;
        self.hg_lu = f64::NAN;
        if !system.jacobian(t, y, &mut self.jac) {
            system.rhs(t, y, &mut self.f_base);
            self.y_pert.copy_from_slice(y);
            for (j, &yj) in y.iter().enumerate() {
                self.y_pert[j] = yj + (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
                let d = self.y_pert[j] - yj;
                system.rhs(t, &self.y_pert, &mut self.f);
                self.y_pert[j] = yj;
                let col = &mut self.jac.as_mut_slice()[j * n..(j + 1) * n];
                for ((c, f), fb) in col.iter_mut().zip(&self.f).zip(&self.f_base) {
                    *c = (f - fb) / d;
                }
            }
            stats.rhs_evaluations += n + 1;
        }
        all_finite(self.jac.as_slice())
    }

    /// Readies the solves for `h gamma`; false if the matrix is singular.
    fn factor(&mut self, hg: f64, stats: &mut SolverStats) -> bool {
        if self.own == Some(true) || hg == self.hg_lu {
            return true;
        }
        for (m, j) in self
            .matrix
            .as_mut_slice()
            .iter_mut()
            .zip(self.jac.as_slice())
        {
            *m = -hg * j;
        }
        for i in 0..self.matrix.nrows() {
            self.matrix[(i, i)] += 1.0;
        }
        stats.lu_factorisations += 1;
        self.hg_lu = hg;
        lu::factor(&mut self.matrix, &mut self.pivots)
    }

    /// `x <- (I - h gamma J)^-1 x`.
    fn solve<S: OdeSystem + ?Sized>(&mut self, system: &mut S, hg: f64, x: &mut [f64]) {
        if self.own == Some(true) {
            system.solve_w(hg, x);
        } else {
            lu::solve(&self.matrix, &self.pivots, x);
        }
    }
}

/// Stage solutions and the stage right-hand side of one solve.
struct Stages {
    u: Vec<Vec<f64>>,
    rhs: Vec<f64>,
}

/// One attempted step from `(t, w.y)` with `w.k[0] = f(t, y)`: stage solutions `u_i` into
/// `st.u`, the new state into `w.y_new`; returns the scaled RMS error (NaN if not finite).
#[allow(clippy::too_many_arguments)]
fn attempt<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    h: f64,
    w: &mut Work,
    st: &mut Stages,
    lin: &mut Linear,
    tr: &Transformed,
    options: &SolverOptions,
    stats: &mut SolverStats,
) -> f64 {
    let n = w.n;
    let hg = h * tr.gamma;
    let inv_h = 1.0 / h;
    for i in 0..tr.stages {
        if i == 0 {
            st.rhs.copy_from_slice(&w.k[0]);
        } else {
            for r in 0..n {
                let mut acc = 0.0;
                for j in 0..i {
                    acc += tr.a[i][j] * st.u[j][r];
                }
                w.y_stage[r] = w.y[r] + acc;
            }
            system.rhs(t + tr.nodes[i] * h, &w.y_stage, &mut st.rhs);
            stats.rhs_evaluations += 1;
        }
        for r in 0..n {
            let mut acc = st.rhs[r];
            for j in 0..i {
                acc += tr.c[i][j] * inv_h * st.u[j][r];
            }
            st.rhs[r] = hg * acc;
        }
        lin.solve(system, hg, &mut st.rhs);
        st.u[i].copy_from_slice(&st.rhs);
    }
    let mut sum = 0.0;
    for r in 0..n {
        let mut dy = 0.0;
        let mut e = 0.0;
        for j in 0..tr.stages {
            dy += tr.m[j] * st.u[j][r];
            e += tr.e[j] * st.u[j][r];
        }
        w.y_new[r] = w.y[r] + dy;
        let q = scaled(e, w.y[r], w.y_new[r], options);
        sum += q * q;
    }
    if !all_finite(&w.y_new) {
        return f64::NAN;
    }
    (sum / n.max(1) as f64).sqrt()
}

/// Cubic Hermite interpolant of the step on `(y, f)` at both ends (`w.k[0]` and `w.k[6]`), in
/// Dormand-Prince's coefficient form (`r5 = 0`).
pub(super) fn fill_hermite(w: &mut Work, h: f64) {
    let n = w.n;
    let (r1, rest) = w.dense.split_at_mut(n);
    let (r2, rest) = rest.split_at_mut(n);
    let (r3, rest) = rest.split_at_mut(n);
    let (r4, r5) = rest.split_at_mut(n);
    for i in 0..n {
        let dy = w.y_new[i] - w.y[i];
        let b = h * w.k[0][i] - dy;
        r1[i] = w.y[i];
        r2[i] = dy;
        r3[i] = b;
        r4[i] = dy - h * w.k[6][i] - b;
        r5[i] = 0.0;
    }
}

/// The Rosenbrock-W counterpart of [`super::integrate`] (arguments already validated).
pub(super) fn integrate<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
    tr: &Transformed,
) -> Result<Solution, SolverError> {
    let n = system.dimension();
    let mut st = Stages {
        u: vec![vec![0.0; n]; tr.stages],
        rhs: vec![0.0; n],
    };
    let mut lin = Linear::new(n);
    // k[6] is f at the new point, evaluated after each accepted step.
    let Start {
        mut w,
        mut stats,
        mut trace,
        span,
        h,
    } = start(system, t0, y0, t_end, options, fill_hermite, 6, true)?;
    let mut t = t0;
    let mut c = StepControl {
        h,
        last_rejected: false,
        exponent: tr.error_exponent,
        growth: 5.0,
    };
    let mut attempts = 0usize;
    let mut prepared = false;

    loop {
        let last_step = guard_step(&mut attempts, t, &mut c.h, t_end, span, options, &w.y)?;
        if !prepared || c.last_rejected {
            if !lin.prepare(system, t, &w.y, c.last_rejected, &mut stats) {
                return Err(SolverError::NonFinite { t, y: w.y.clone() });
            }
            prepared = true;
        }
        let h = c.h;
        if !lin.factor(h * tr.gamma, &mut stats) {
            c.halve(&mut stats);
            continue;
        }
        let error = attempt(
            system, t, h, &mut w, &mut st, &mut lin, tr, options, &mut stats,
        );
        if !c.judge(error, &mut stats, t, span, &w.y)? {
            continue;
        }
        // Accepted: f at the new point (the next step's first stage, and the Hermite
        // interpolant's end slope).
        let after = accept_with_end_slope(
            system, &mut trace, &mut w, &mut stats, t, h, t_end, last_step, false,
        )?;
        match after {
            AfterStep::Done(solution) => return Ok(solution),
            AfterStep::Advanced(t_new) => t = t_new,
            AfterStep::RedoTo(_) => unreachable!("terminal steps are not redone here"),
        }
        lin.jac_current = false;
        lin.jac_age += 1;
        prepared = false;
        c.accepted(error, options.max_step_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beta(i: usize, j: usize) -> f64 {
        ALPHA[i][j] + GAMMA_IJ[i][j]
    }

    #[test]
    fn tableau_satisfies_the_w_order_conditions_to_order_3_to_1e_14() {
        // W-method conditions (Hairer & Wanner IV.7, Table 7.3; Steihaug & Wolfbrandt 1979):
        // with alpha_i = sum_j alpha_ij and g_i = sum_j gamma_ij (diagonal included), any J.
        let s = STAGES;
        let al: Vec<f64> = (0..s).map(|i| ALPHA[i].iter().sum()).collect();
        let g: Vec<f64> = (0..s).map(|i| GAMMA_IJ[i].iter().sum()).collect();
        let sb = |f: &dyn Fn(usize) -> f64| (0..s).map(|i| B[i] * f(i)).sum::<f64>();
        let pair = |x: &dyn Fn(usize, usize) -> f64, v: &[f64]| {
            sb(&|i| (0..s).map(|j| x(i, j) * v[j]).sum())
        };
        let conditions = [
            ("b 1", sb(&|_| 1.0) - 1.0),
            ("b alpha", sb(&|i| al[i]) - 0.5),
            ("b gamma", sb(&|i| g[i])),
            ("b alpha^2", sb(&|i| al[i] * al[i]) - 1.0 / 3.0),
            ("b alpha alpha", pair(&|i, j| ALPHA[i][j], &al) - 1.0 / 6.0),
            ("b alpha gamma", pair(&|i, j| ALPHA[i][j], &g)),
            ("b gamma alpha", pair(&|i, j| GAMMA_IJ[i][j], &al)),
            ("b gamma gamma", pair(&|i, j| GAMMA_IJ[i][j], &g)),
        ];
        for (name, r) in conditions {
            assert!(r.abs() < 1e-14, "condition {name}: residual {r:e}");
        }
        // The embedded method: order 2 (first three conditions), not order 3.
        let sh = |f: &dyn Fn(usize) -> f64| (0..s).map(|i| B_HAT[i] * f(i)).sum::<f64>();
        assert!((sh(&|_| 1.0) - 1.0).abs() < 1e-14);
        assert!((sh(&|i| al[i]) - 0.5).abs() < 1e-14);
        assert!(sh(&|i| g[i]).abs() < 1e-14);
        assert!((sh(&|i| al[i] * al[i]) - 1.0 / 3.0).abs() > 1e-3);
        // Stiffly accurate: b_j = beta_sj, b_s = gamma.
        for (j, b) in B.iter().enumerate() {
            assert!((b - beta(s - 1, j)).abs() < 1e-15, "b_{j} != beta_s{j}");
        }
    }

    #[test]
    fn stability_function_vanishes_at_infinity() {
        // R(z) = 1 + z b^T (I - z B)^{-1} 1 with B = alpha + Gamma; L-stability: R(-inf) = 0.
        for z in [-1e3, -1e6, -1e9] {
            let mut m = DMatrix::<f64>::zeros(STAGES, STAGES);
            for i in 0..STAGES {
                for j in 0..STAGES {
                    m[(i, j)] = if i == j { 1.0 } else { 0.0 } - z * beta(i, j);
                }
            }
            let mut piv = [0usize; STAGES];
            assert!(lu::factor(&mut m, &mut piv));
            let mut x = [1.0; STAGES];
            lu::solve(&m, &piv, &mut x);
            let r: f64 = 1.0 + z * (0..STAGES).map(|j| B[j] * x[j]).sum::<f64>();
            assert!(r.abs() < 10.0 / -z, "R({z:e}) = {r:e}: not L-stable");
        }
    }

    #[test]
    fn transformed_coefficients_reproduce_the_weights() {
        // m Gamma = b and e Gamma = b - bhat.
        let tr = Transformed::ros34pw2();
        for k in 0..STAGES {
            let mb: f64 = (0..STAGES).map(|j| tr.m[j] * GAMMA_IJ[j][k]).sum();
            let eb: f64 = (0..STAGES).map(|j| tr.e[j] * GAMMA_IJ[j][k]).sum();
            assert!((mb - B[k]).abs() < 1e-14, "m Gamma [{k}] = {mb}");
            assert!(
                (eb - (B[k] - B_HAT[k])).abs() < 1e-14,
                "e Gamma [{k}] = {eb}"
            );
        }
        assert!((tr.nodes[3] - 1.0).abs() < 1e-15);
    }
}
