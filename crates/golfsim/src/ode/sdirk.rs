//! The implicit stepper: the L-stable, stiffly accurate SDIRK method of order 4 with an
//! embedded method of order 3 (Hairer & Wanner, *Solving Ordinary Differential Equations II*,
//! 2nd ed., section IV.6, Table 6.5; five implicit stages, diagonal `gamma = 1/4`).
//!
//! - Each stage `Y_i = s_i + h gamma f(t + c_i h, Y_i)`, `s_i = y + h sum_{j<i} a_ij k_j`, is
//!   solved by simplified Newton with the iteration matrix `I - h gamma J`, factorised once
//!   and reused for all stages and for later steps while `h` stays within 20 % and Newton
//!   converges fast. `J` comes from [`OdeSystem::jacobian`] or forward differences.
//! - Newton stops when the estimated remaining error `theta / (1 - theta) |dY|` is below
//!   `kappa` times the tolerance, with Hairer's `kappa = max(10 eps / rtol, min(0.03,
//!   rtol^0.5))`; it is abandoned (step halved, or the Jacobian refreshed first if it is
//!   not current) when the contraction rate reaches 1 or the predicted error after the
//!   remaining iterations is too large.
//! - The stage derivatives are `k_i = (Y_i - s_i) / (h gamma)` (no extra evaluation).
//! - Error estimate `e = h sum (b_i - bhat_i) k_i`, filtered by `(I - h gamma J)^{-1}` as in
//!   Hairer's RADAU5 and Shampine's stiff codes, so that the non-stiffly-accurate embedded
//!   method does not reject steps for stiff components that are already damped.
//! - Dense output: the cubic Hermite interpolant on `(y, f)` at both ends of a step (order 3,
//!   local error `O(h^4)`), stored in the same five-coefficient form as Dormand-Prince's so
//!   that [`Solution::interpolate`] and the event location are shared.

use nalgebra::DMatrix;

use super::{
    all_finite, error_norm, guard_step, lu, start, Accepted, OdeSystem, Solution, SolverError,
    SolverOptions, SolverStats, Start, Work,
};

/// Number of stages.
const STAGES: usize = 5;
/// Diagonal coefficient.
pub(super) const GAMMA: f64 = 0.25;
/// Nodes.
pub(super) const C: [f64; STAGES] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
/// Coefficients; the last row is also the weights `b` (stiffly accurate).
pub(super) const A: [[f64; STAGES]; STAGES] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.25, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
];
/// Weights of the embedded third-order method.
pub(super) const B_HAT: [f64; STAGES] =
    [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];
/// Most Newton iterations per stage (Hairer's SDIRK4 uses 7).
const MAX_NEWTON: usize = 7;
/// Contraction rate above which the Jacobian is refreshed before the next step.
const SLOW_RATE: f64 = 0.3;
/// Relative change of the step size within which the factorised matrix is kept.
const LU_REUSE: f64 = 0.2;

/// The implicit method's scratch, allocated once per solve.
struct Implicit {
    jac: DMatrix<f64>,
    matrix: DMatrix<f64>,
    pivots: Vec<usize>,
    /// Step size of the factorised matrix (NaN: none).
    h_lu: f64,
    /// Whether `jac` exists at all.
    jac_valid: bool,
    /// Whether `jac` was evaluated at the current `(t, y)`.
    jac_current: bool,
    /// Whether `jac` must be refreshed before the next attempt.
    jac_stale: bool,
    /// Last Newton `theta / (1 - theta)`.
    eta: f64,
    kappa: f64,
    s: Vec<f64>,
    ys: Vec<f64>,
    delta: Vec<f64>,
    f: Vec<f64>,
    f_base: Vec<f64>,
    y_pert: Vec<f64>,
}

impl Implicit {
    fn new(n: usize, options: &SolverOptions) -> Self {
        Self {
            jac: DMatrix::zeros(n, n),
            matrix: DMatrix::zeros(n, n),
            pivots: vec![0; n],
            h_lu: f64::NAN,
            jac_valid: false,
            jac_current: false,
            jac_stale: true,
            eta: 1.0,
            kappa: (10.0 * f64::EPSILON / options.rtol).max(options.rtol.sqrt().min(0.03)),
            s: vec![0.0; n],
            ys: vec![0.0; n],
            delta: vec![0.0; n],
            f: vec![0.0; n],
            f_base: vec![0.0; n],
            y_pert: vec![0.0; n],
        }
    }

    /// `J(t, y)`: analytic if the system provides it, otherwise forward differences with
    /// Hairer's increment `sqrt(eps max(1e-5, |y_j|))`. Returns false if not finite.
    fn evaluate_jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        stats: &mut SolverStats,
    ) -> bool {
        stats.jacobian_evaluations += 1;
        self.jac_valid = true;
        self.jac_current = true;
        self.jac_stale = false;
        self.h_lu = f64::NAN;
        if !system.jacobian(t, y, &mut self.jac) {
            let n = y.len();
            system.rhs(t, y, &mut self.f_base);
            self.y_pert.copy_from_slice(y);
            for (j, &yj) in y.iter().enumerate() {
                self.y_pert[j] = yj + (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
                // The increment actually represented.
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

    /// Factorises `I - h gamma J`; false if singular.
    fn factor(&mut self, h: f64, stats: &mut SolverStats) -> bool {
        let hg = h * GAMMA;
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
        self.h_lu = h;
        lu::factor(&mut self.matrix, &mut self.pivots)
    }
}

enum Attempt {
    /// All stages converged: scaled error estimate, and whether Newton converged slowly.
    Done { error: f64, slow: bool },
    /// Newton diverged, converged too slowly, or met a non-finite value.
    NewtonFailed,
}

/// One step from `(t, w.y)` with `w.k[0] = f(t, y)`: stages into `w.k[1..=5]`, the new state
/// into `w.y_new`.
fn attempt<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    h: f64,
    w: &mut Work,
    im: &mut Implicit,
    options: &SolverOptions,
    stats: &mut SolverStats,
) -> Attempt {
    let n = w.n;
    let hg = h * GAMMA;
    let mut slow = false;
    for i in 0..STAGES {
        for r in 0..n {
            let mut acc = 0.0;
            for (a, k) in A[i][..i].iter().zip(&w.k[1..]) {
                acc += a * k[r];
            }
            im.s[r] = w.y[r] + h * acc;
            // Predictor: the previous stage's derivative.
            im.ys[r] = im.s[r] + hg * w.k[i][r];
        }
        let ti = t + C[i] * h;
        let mut eta = im.eta.max(f64::EPSILON).powf(0.8);
        let mut previous = 0.0;
        let mut converged = false;
        for it in 0..MAX_NEWTON {
            system.rhs(ti, &im.ys, &mut im.f);
            stats.rhs_evaluations += 1;
            for r in 0..n {
                im.delta[r] = im.s[r] + hg * im.f[r] - im.ys[r];
            }
            lu::solve(&im.matrix, &im.pivots, &mut im.delta);
            // The weights of `y` alone: `max(|y|, |y|)`.
            let norm = error_norm(&im.delta, &w.y, &w.y, options);
            if !norm.is_finite() {
                return Attempt::NewtonFailed;
            }
            for (y, d) in im.ys.iter_mut().zip(&im.delta) {
                *y += d;
            }
            if norm == 0.0 {
                converged = true;
                break;
            }
            if it > 0 {
                let theta = norm / previous;
                if theta > SLOW_RATE {
                    slow = true;
                }
                if theta >= 0.99 {
                    return Attempt::NewtonFailed;
                }
                eta = theta / (1.0 - theta);
                // Predicted error after the remaining iterations still too large.
                let remaining = (MAX_NEWTON - 1 - it) as i32;
                if theta.powi(remaining) * eta * norm > im.kappa {
                    return Attempt::NewtonFailed;
                }
            }
            previous = norm;
            if eta * norm <= im.kappa {
                converged = true;
                break;
            }
        }
        if !converged {
            return Attempt::NewtonFailed;
        }
        im.eta = eta;
        let inv = 1.0 / hg;
        for ((k, y), s) in w.k[i + 1].iter_mut().zip(&im.ys).zip(&im.s) {
            *k = (y - s) * inv;
        }
    }
    w.y_new.copy_from_slice(&im.ys);
    if !all_finite(&w.y_new) {
        return Attempt::NewtonFailed;
    }
    // Error estimate, filtered by the iteration matrix.
    for r in 0..n {
        let mut e = 0.0;
        for j in 0..STAGES {
            e += (A[STAGES - 1][j] - B_HAT[j]) * w.k[j + 1][r];
        }
        im.delta[r] = h * e;
    }
    lu::solve(&im.matrix, &im.pivots, &mut im.delta);
    Attempt::Done {
        error: error_norm(&im.delta[..n], &w.y[..n], &w.y_new[..n], options),
        slow,
    }
}

/// Cubic Hermite interpolant of the step in Dormand-Prince's coefficient form (`r5 = 0`).
fn fill_hermite(w: &mut Work, h: f64) {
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
        r4[i] = dy - h * w.k[STAGES][i] - b;
        r5[i] = 0.0;
    }
}

/// The implicit counterpart of [`super::integrate`] (arguments already validated).
pub(super) fn integrate<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
) -> Result<Solution, SolverError> {
    let mut im = Implicit::new(system.dimension(), options);
    // Stiffly accurate: the last stage's derivative k[STAGES] is f at the new point.
    let Start {
        mut w,
        mut stats,
        mut trace,
        span,
        mut h,
    } = start(system, t0, y0, t_end, options, fill_hermite, STAGES, false)?;
    let mut t = t0;
    let mut attempts = 0usize;
    let mut last_rejected = false;

    loop {
        let last_step = guard_step(&mut attempts, t, &mut h, t_end, span, options, &w.y)?;
        if (im.jac_stale || !im.jac_valid) && !im.jac_current {
            if !im.evaluate_jacobian(system, t, &w.y, &mut stats) {
                return Err(SolverError::NonFinite { t, y: w.y.clone() });
            }
        } else {
            im.jac_stale = false;
        }
        // h_lu is NaN before the first factorisation: the comparison is then false.
        let keep_lu = (h / im.h_lu - 1.0).abs() <= LU_REUSE;
        if !keep_lu && !im.factor(h, &mut stats) {
            // Singular iteration matrix: a smaller step makes it closer to the identity.
            stats.rejected_steps += 1;
            h *= 0.5;
            last_rejected = true;
            continue;
        }
        let error = match attempt(system, t, h, &mut w, &mut im, options, &mut stats) {
            Attempt::NewtonFailed => {
                stats.newton_failures += 1;
                stats.rejected_steps += 1;
                last_rejected = true;
                if im.jac_current {
                    h *= 0.5;
                } else {
                    im.jac_stale = true;
                }
                im.eta = 1.0;
                continue;
            }
            Attempt::Done { error, slow } => {
                if slow {
                    im.jac_stale = true;
                }
                error
            }
        };
        if error > 1.0 {
            stats.rejected_steps += 1;
            h *= (0.9 * error.powf(-0.25)).clamp(0.2, 1.0);
            last_rejected = true;
            continue;
        }

        // Accepted step.
        stats.accepted_steps += 1;
        let t_new = if last_step { t_end } else { t + h };
        let step = Accepted {
            t,
            h,
            t_new,
            last: last_step,
        };
        if let Some(solution) = trace.accept(system, &mut w, step, &mut stats) {
            return Ok(solution);
        }
        t = t_new;
        im.jac_current = false;
        let mut factor = (0.9 * error.max(1e-10).powf(-0.25)).clamp(0.2, 5.0);
        if last_rejected {
            factor = factor.min(1.0);
        }
        last_rejected = false;
        h = (h * factor).min(options.max_step_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sum_i b_i phi_i - 1/gamma(tree)` for the trees up to `order` (8 trees to order 4).
    fn order_residuals(b: &[f64; STAGES], order: usize) -> Vec<f64> {
        let c = C;
        let ac: Vec<f64> = (0..STAGES)
            .map(|i| (0..STAGES).map(|j| A[i][j] * c[j]).sum())
            .collect();
        let s = |f: &dyn Fn(usize) -> f64| (0..STAGES).map(|i| b[i] * f(i)).sum::<f64>();
        let mut r = vec![s(&|_| 1.0) - 1.0, s(&|i| c[i]) - 0.5];
        if order >= 3 {
            r.push(s(&|i| c[i] * c[i]) - 1.0 / 3.0);
            r.push(s(&|i| ac[i]) - 1.0 / 6.0);
        }
        if order >= 4 {
            r.push(s(&|i| c[i].powi(3)) - 0.25);
            r.push(s(&|i| c[i] * ac[i]) - 0.125);
            r.push(s(&|i| (0..STAGES).map(|j| A[i][j] * c[j] * c[j]).sum()) - 1.0 / 12.0);
            r.push(s(&|i| (0..STAGES).map(|j| A[i][j] * ac[j]).sum()) - 1.0 / 24.0);
        }
        r
    }

    #[test]
    fn tableau_satisfies_order_conditions_4_and_3_to_1e_14() {
        for (i, row) in A.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            assert!(
                (sum - C[i]).abs() < 1e-14,
                "row {i} sums to {sum}, c = {}",
                C[i]
            );
            assert_eq!(row[i], GAMMA, "diagonal of row {i}");
        }
        for (k, r) in order_residuals(&A[STAGES - 1], 4).iter().enumerate() {
            assert!(r.abs() < 1e-14, "b: order condition {k} residual {r:e}");
        }
        for (k, r) in order_residuals(&B_HAT, 3).iter().enumerate() {
            assert!(r.abs() < 1e-14, "bhat: order condition {k} residual {r:e}");
        }
        // The embedded method must not be of order 4 too (or the estimate would vanish).
        let r4 = order_residuals(&B_HAT, 4);
        assert!(r4[4..].iter().any(|r| r.abs() > 1e-3), "bhat is of order 4");
    }

    #[test]
    fn stability_function_decays_like_1_over_z_at_infinity() {
        // R(z) = 1 + z b^T (I - z A)^{-1} 1 = P4(z) / (1 - z/4)^5: L-stability needs
        // R(-inf) = 0, so |R(z)| must fall like 1/|z| (bound 10/|z|).
        for z in [-1e3, -1e6, -1e9] {
            let mut m = DMatrix::<f64>::zeros(STAGES, STAGES);
            for i in 0..STAGES {
                for j in 0..STAGES {
                    m[(i, j)] = if i == j { 1.0 } else { 0.0 } - z * A[i][j];
                }
            }
            let mut piv = [0usize; STAGES];
            assert!(lu::factor(&mut m, &mut piv));
            let mut x = [1.0; STAGES];
            lu::solve(&m, &piv, &mut x);
            let r: f64 = 1.0 + z * (0..STAGES).map(|j| A[STAGES - 1][j] * x[j]).sum::<f64>();
            assert!(
                r.abs() < 10.0 / -z,
                "R({z:e}) = {r:e}, bound 10/|z|: not L-stable"
            );
        }
    }
}
