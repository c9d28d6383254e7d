//! The exponential Runge-Kutta stepper of Hochbruck & Ostermann (2005; *SIAM J. Numer. Anal.*
//! 43, 1069-1090, section 5, the five-stage method of stiff order 4), for a system whose
//! stiff part is a low-rank linear map (the impact's contact, and a flexible shaft's stiff
//! elastic damping: [`OdeSystem::low_rank_w`]).
//!
//! The split. Each step writes `f(y) = L (y - y_n) + N(y)` with `L = P Q` the system's
//! linearisation of its stiff part at the step's start (rank `r`: 3 for the contact force's
//! dependence on the relative velocity of the contact point, plus one per stiff elastic mode
//! of a flexible shaft; the `r x r` algebra runs at a compiled bound, [`RANK_BOUNDS`], with
//! the rows beyond `r` zero). The linear part is
//! integrated exactly, through the functions `phi_k(z) = sum_m z^m / (m + k)!`, the rest by
//! the method's quadrature. Its *stiff* order 4 holds whatever the norm of `L`, as long as
//! `N` is smooth with a moderate Lipschitz constant (Hochbruck & Ostermann, Theorem 4.7): no
//! stage-order barrier, unlike the implicit methods (ESDIRK, Rosenbrock), whose local error
//! falls only like `h^2.6` while the cover sticks to the face (measured with the additive
//! ARK4(3)6L[2]SA on the impact, which took as many steps as Dormand-Prince; the friction
//! then acts like the multiplier of a velocity constraint, a near index-2 problem).
//!
//! The stages in incremental form (`D_j = N(U_j) - N(y_n)`, `f_n = f(y_n)`, `phi_{k,c}` for
//! `phi_k(c h L)`):
//!
//! ```text
//! U_2 = y_n + h/2 phi_{1,1/2} f_n
//! U_3 = y_n + h/2 phi_{1,1/2} f_n + h phi_{2,1/2} D_2
//! U_4 = y_n + h phi_{1,1} f_n + h phi_{2,1} (D_2 + D_3)
//! U_5 = y_n + h/2 phi_{1,1/2} f_n + h a_52 (D_2 + D_3) + h a_54 D_4
//! y_n+1 = y_n + h phi_{1,1} f_n + h b_4 D_4 + h b_5 D_5
//! ```
//!
//! with `a_52 = phi_{2,1/2}/2 - phi_{3,1} + phi_{2,1}/4 - phi_{3,1/2}/2`,
//! `a_54 = phi_{2,1/2}/4 - a_52`, `b_4 = -phi_{2,1} + 4 phi_{3,1}`, `b_5 = 4 phi_{2,1} -
//! 8 phi_{3,1}`.
//!
//! Error estimate. The method has no embedded pair. Solutions of stiff order 3 built from
//! its own stages (`beta (2 D_5 - D_2 - D_3)`: `c_2 = c_3` cancels their `psi_2`) are blind
//! to two of the four trees of order 4 (the nodes are only 0, 1/2 and 1, and such weights
//! integrate cubics exactly): alone, that estimate let steps through whose errors were a
//! hundred times the tolerance on the impact (the energy balance at rtol 1e-10 closed to
//! 1.4e-6 only). One more stage at a fourth node, `U_6 = y_n + h/4 phi_{1,1/4} f_n + h/16
//! phi_{2,1/4} (D_2 + D_3)` (its `psi_2` vanishes, as for `U_4` and `U_5`), gives the
//! embedded solution with weights `b_4 - 4/3 (phi_2 - 2 phi_3)` on `D_4` and
//! `16/3 (phi_2 - 2 phi_3)` on `D_6`, also of stiff order 3 (Hochbruck & Ostermann, Table
//! 5.1), which sees those trees but is exactly zero on linear problems (its stability
//! polynomial is the method's): alone, it integrated the 20-segment chain's stiff springs
//! unstably (78.1 m/s instead of 72.73). The estimate is the sum of the two, still of stiff
//! order 3:
//!
//! ```text
//! err = h (phi_{2,1} - 2 phi_{3,1}) (-2/3 D_4 + 4 D_5 - 16/3 D_6) + h phi_{2,1} (2 D_5 - D_2 - D_3)
//! ```
//!
//! Its scale follows the tolerance (the energy balance without friction: 6.8e-7 at rtol 1e-6
//! down to 2.2e-13 at 1e-12), and the chain gives Dormand-Prince's launch.
//!
//! The operator functions never form an `n x n` matrix: for `g` analytic,
//! `g(c h L) = g(0) I + c h P g_1(c h Q P) Q` with `g_1(z) = (g(z) - g(0)) / z`, and
//! `phi_k(z) = 1/k! + z phi_{k+1}(z)`; so everything reduces to `phi_2 .. phi_4` of the
//! `r x r` matrix `Z = c h Q P`, computed by a Taylor series at `Z / 2^s` and the doubling
//! formula `phi_k(2 Z) = 2^-k (e^Z phi_k(Z) + sum_{j=1..k} phi_j(Z) / (k - j)!)` (Skaflestad
//! & Wright 2009, *Appl. Numer. Math.* 59, 783-799). The three nodes' matrices are powers of
//! two apart: `phi_k(Z_1/4)` by the series, then one doubling each for `Z_1/2` and `Z_1`.
//!
//! Six evaluations per step (stages 2 to 6 and `f(y_n+1)`, the next step's `f_n`), as many as
//! Dormand-Prince. Dense output: the cubic Hermite interpolant on `(y, f)` at both ends of
//! the step. A step across which a terminal event fires is redone to end just past the event
//! (`super::accept_with_end_slope`), so the solve ends on a step's end, not inside the
//! interpolant, whose error is an order lower.

use nalgebra::{SMatrix, SVector};

use super::rosenbrock::fill_hermite;
use super::{
    accept_with_end_slope, all_finite, error_norm, guard_step, start, AfterStep, LowRankW,
    OdeSystem, Solution, SolverError, SolverOptions, SolverStats, Start, StepControl, Work,
};

/// The rank bounds the stepper is compiled for, written once: [`RANK_BOUNDS`] and the
/// dispatch of [`integrate`] to [`integrate_at`] come from the same list.
macro_rules! rank_bounds {
    ($($bound:literal),+) => {
        /// The rank bounds the stepper is compiled for (the `r x r` algebra runs at the
        /// smallest bound at or above the system's [`OdeSystem::max_low_rank`]; the rows
        /// beyond the rank are zero): 3 for the contact alone, the others for the contact
        /// and a flexible shaft's stiff elastic modes.
        pub(super) const RANK_BOUNDS: &[usize] = &[$($bound),+];

        /// [`integrate_at`] at the smallest bound that holds `rank`, or `None` above them.
        fn integrate_at_bound<S: OdeSystem + ?Sized>(
            rank: usize,
            system: &mut S,
            t0: f64,
            y0: &[f64],
            t_end: f64,
            options: &SolverOptions,
        ) -> Option<Result<Solution, SolverError>> {
            $(
                if rank <= $bound {
                    return Some(integrate_at::<S, $bound>(system, t0, y0, t_end, options));
                }
            )+
            None
        }
    };
}

rank_bounds!(3, 6, 9, 12, 15, 18, 24, 32);

/// `phi_0 .. phi_4` of an `R x R` matrix (of rank-`r` storage only the leading `r x r` block
/// is read: the matrices are block diagonal when the rest of `Z` is zero).
#[derive(Clone, Copy, Debug)]
pub(super) struct Phi<const R: usize> {
    pub phi: [SMatrix<f64, R, R>; 5],
}

/// `1 / k!` for `k = 0 ..= 4`.
const INV_FACTORIAL: [f64; 5] = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0];

impl<const R: usize> Phi<R> {
    /// `phi_0 .. phi_4` of `z` and the number of doublings `s` used: `phi_4` by its Taylor series to degree 14 at
    /// `Y = z / 2^s` with `||Y||_1 <= 1` (truncation below `e / 19! < 3e-17`), the others by
    /// `phi_k(Y) = 1/k! I + Y phi_{k+1}(Y)`, then `s` doublings.
    pub(super) fn of(z: &SMatrix<f64, R, R>) -> (Self, u32) {
        let norm = (0..R)
            .map(|c| (0..R).map(|r| z[(r, c)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut s = 0u32;
        let mut scale = 1.0;
        while norm * scale > 1.0 {
            scale *= 0.5;
            s += 1;
        }
        let y = z * scale;
        let mut phi = [SMatrix::<f64, R, R>::zeros(); 5];
        let mut acc = SMatrix::<f64, R, R>::identity() * PHI4_TAYLOR[DEGREE];
        for m in (0..DEGREE).rev() {
            acc = y * acc;
            add_to_diagonal(&mut acc, PHI4_TAYLOR[m]);
        }
        phi[4] = acc;
        for k in (0..4).rev() {
            phi[k] = y * phi[k + 1];
            add_to_diagonal(&mut phi[k], INV_FACTORIAL[k]);
        }
        let mut out = Self { phi };
        for _ in 0..s {
            out.double_in_place(0);
        }
        (out, s)
    }

    /// `phi_k(Z) -> phi_k(2 Z)` (Skaflestad & Wright 2009, (3.2)) for `k >= k_min`, the others
    /// set to NaN so that a use shows (the step's last doubling, whose `phi_0` and `phi_1`
    /// nothing reads, has `k_min = 2`). `phi_k(2 Z)` reads `phi_0(Z) .. phi_k(Z)`, so going
    /// down from `k = 4` each `phi_k` is overwritten after its last read, and `phi_0` last.
    fn double_in_place(&mut self, k_min: usize) {
        const HALF_POWERS: [f64; 5] = [1.0, 0.5, 0.25, 0.125, 0.0625];
        let p = &mut self.phi;
        for k in (k_min.max(1)..5).rev() {
            let mut acc = p[0] * p[k];
            for j in 1..=k {
                acc += p[j] * INV_FACTORIAL[k - j];
            }
            p[k] = acc * HALF_POWERS[k];
        }
        if k_min == 0 {
            p[0] = p[0] * p[0];
        } else {
            for m in &mut p[..k_min] {
                *m = SMatrix::repeat(f64::NAN);
            }
        }
    }
}

/// `m += c I` (the diagonal alone: the same numbers as adding `c I`).
fn add_to_diagonal<const R: usize>(m: &mut SMatrix<f64, R, R>, c: f64) {
    for i in 0..R {
        m[(i, i)] += c;
    }
}

/// Degree of the Taylor series of `phi_4`.
const DEGREE: usize = 14;

/// `1 / (m + 4)!` for `m = 0 ..= DEGREE`: the coefficients of `phi_4`'s series.
const PHI4_TAYLOR: [f64; DEGREE + 1] = {
    let mut c = [0.0; DEGREE + 1];
    c[0] = 1.0 / 24.0;
    let mut m = 1;
    while m <= DEGREE {
        c[m] = c[m - 1] / (m + 4) as f64;
        m += 1;
    }
    c
};

/// An operator function `g(c h L) = g0 I + P C Q` of the step: its value at zero and the
/// `r x r` matrix `C`.
#[derive(Clone, Copy, Debug)]
struct OpFn<const R: usize> {
    g0: f64,
    c: SMatrix<f64, R, R>,
}

impl<const R: usize> OpFn<R> {
    /// Zero (`g0 = 0`, no low-rank part).
    const ZERO: Self = Self {
        g0: 0.0,
        c: SMatrix::from_array_storage(nalgebra::ArrayStorage([[0.0; R]; R])),
    };

    /// The identity (`g0 = 1`, no low-rank part).
    const IDENTITY: Self = Self {
        g0: 1.0,
        ..Self::ZERO
    };

    /// `phi_k(c h L)` from the `phi`s of `Z_c = c h Q P`: `1/k! I + c h P phi_{k+1}(Z_c) Q`.
    fn phi(k: usize, ch: f64, z: &Phi<R>) -> Self {
        Self {
            g0: INV_FACTORIAL[k],
            c: z.phi[k + 1] * ch,
        }
    }

    fn combine(terms: &[(f64, OpFn<R>)]) -> Self {
        let mut out = Self::ZERO;
        for (w, f) in terms {
            out.g0 += w * f.g0;
            out.c += f.c * *w;
        }
        out
    }
}

/// The operator functions of one step size.
struct Coefficients<const R: usize> {
    phi1_half: OpFn<R>,
    phi2_half: OpFn<R>,
    phi1: OpFn<R>,
    phi2: OpFn<R>,
    a52: OpFn<R>,
    a54: OpFn<R>,
    b4: OpFn<R>,
    b5: OpFn<R>,
    phi1_quarter: OpFn<R>,
    phi2_quarter: OpFn<R>,
    gamma: OpFn<R>,
}

impl<const R: usize> Coefficients<R> {
    /// For step `h` and `QP` (the `r x r` product).
    fn new(h: f64, qp: &SMatrix<f64, R, R>) -> Self {
        let (quarter, _) = Phi::of(&(qp * (0.25 * h)));
        let mut half = quarter;
        half.double_in_place(0);
        // Only phi_2 .. phi_4 of the full step are read (OpFn::phi(k) takes phi_{k+1}).
        let mut full = half;
        full.double_in_place(2);
        let phi1_half = OpFn::phi(1, 0.5 * h, &half);
        let phi2_half = OpFn::phi(2, 0.5 * h, &half);
        let phi3_half = OpFn::phi(3, 0.5 * h, &half);
        let phi1 = OpFn::phi(1, h, &full);
        let phi2 = OpFn::phi(2, h, &full);
        let phi3 = OpFn::phi(3, h, &full);
        let a52 = OpFn::combine(&[
            (0.5, phi2_half),
            (-1.0, phi3),
            (0.25, phi2),
            (-0.5, phi3_half),
        ]);
        let a54 = OpFn::combine(&[(0.25, phi2_half), (-1.0, a52)]);
        let b4 = OpFn::combine(&[(-1.0, phi2), (4.0, phi3)]);
        let b5 = OpFn::combine(&[(4.0, phi2), (-8.0, phi3)]);
        Self {
            phi1_half,
            phi2_half,
            phi1,
            phi2,
            a52,
            a54,
            b4,
            b5,
            phi1_quarter: OpFn::phi(1, 0.25 * h, &quarter),
            phi2_quarter: OpFn::phi(2, 0.25 * h, &quarter),
            gamma: OpFn::combine(&[(1.0, phi2), (-2.0, phi3)]),
        }
    }
}

/// The low-rank factors of the step, copied from the system.
struct Factors<const R: usize> {
    offset: usize,
    len: usize,
    rank: usize,
    p: Vec<f64>,
    q: Vec<f64>,
    qp: SMatrix<f64, R, R>,
}

impl<const R: usize> Factors<R> {
    fn new(n: usize) -> Self {
        Self {
            offset: 0,
            len: 0,
            rank: 0,
            p: vec![0.0; R * n],
            q: vec![0.0; R * n],
            qp: SMatrix::zeros(),
        }
    }

    fn load(&mut self, w: Option<LowRankW<'_>>) {
        self.rank = 0;
        self.len = 0;
        self.qp = SMatrix::zeros();
        let Some(w) = w else {
            return;
        };
        assert!(w.rank <= R, "low-rank W of rank {} > {R}", w.rank);
        let (len, rank) = (w.len, w.rank);
        self.offset = w.offset;
        self.len = len;
        self.rank = rank;
        self.p[..rank * len].copy_from_slice(&w.p[..rank * len]);
        self.q[..rank * len].copy_from_slice(&w.q[..rank * len]);
        if R == 3 {
            // Rows beyond the rank are zero, so the rank-3 products below always run over
            // three (the general path reads the rank's rows only).
            self.p[rank * len..3 * len].fill(0.0);
            self.q[rank * len..3 * len].fill(0.0);
        }
        for i in 0..rank {
            for j in 0..rank {
                let (qi, pj) = (
                    &self.q[i * len..(i + 1) * len],
                    &self.p[j * len..(j + 1) * len],
                );
                self.qp[(i, j)] = qi.iter().zip(pj).map(|(a, b)| a * b).sum();
            }
        }
    }

    /// The three rows of `Q` (or columns of `P`) on the block, zero beyond the rank (the
    /// rank-3 stepper).
    fn rows(m: &[f64], len: usize) -> (&[f64], &[f64], &[f64]) {
        let (r0, rest) = m[..3 * len].split_at(len);
        let (r1, r2) = rest.split_at(len);
        (r0, r1, r2)
    }

    /// `Q x` on the block (zero beyond the rank): with `R = 3` the three rows in one pass,
    /// otherwise row by row up to the rank (each entry summed in the same order).
    fn q_times(&self, x: &[f64]) -> SVector<f64, R> {
        let xb = &x[self.offset..self.offset + self.len];
        let mut out = SVector::<f64, R>::zeros();
        if R == 3 {
            let (q0, q1, q2) = Self::rows(&self.q, self.len);
            let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
            for (((xi, a), b), c) in xb.iter().zip(q0).zip(q1).zip(q2) {
                s0 += a * xi;
                s1 += b * xi;
                s2 += c * xi;
            }
            (out[0], out[1], out[2]) = (s0, s1, s2);
        } else if self.rank > 0 {
            for (k, row) in self.q[..self.rank * self.len]
                .chunks_exact(self.len)
                .enumerate()
            {
                let mut s = 0.0;
                for (a, xi) in row.iter().zip(xb) {
                    s += a * xi;
                }
                out[k] = s;
            }
        }
        out
    }

    /// `out += P z` (on the block): the three columns in one pass, each entry summed in
    /// column order.
    fn add_p_times(&self, z: &SVector<f64, R>, out: &mut [f64]) {
        let ob = &mut out[self.offset..self.offset + self.len];
        if R != 3 {
            if self.rank == 0 {
                return;
            }
            // Column by column: every entry gets the same additions in the same order.
            for (k, col) in self.p[..self.rank * self.len]
                .chunks_exact(self.len)
                .enumerate()
            {
                let zk = z[k];
                for (o, a) in ob.iter_mut().zip(col) {
                    *o += zk * a;
                }
            }
            return;
        }
        let (p0, p1, p2) = Self::rows(&self.p, self.len);
        let (z0, z1, z2) = (z[0], z[1], z[2]);
        for (((o, a), b), c) in ob.iter_mut().zip(p0).zip(p1).zip(p2) {
            let mut x = *o;
            x += z0 * a;
            x += z1 * b;
            x += z2 * c;
            *o = x;
        }
    }
}

/// A vector of the step (an evaluation's `f_n` or `D_i`, a stage increment) with its image
/// `Q x` in the rank space, so that every operator function applies in `r x r` arithmetic:
/// `g(c h L) x = g0 x + P C (Q x)`.
#[derive(Clone, Copy)]
struct Term<'a, const R: usize> {
    x: &'a [f64],
    qx: SVector<f64, R>,
}

impl<'a, const R: usize> Term<'a, R> {
    fn new(x: &'a [f64], qx: SVector<f64, R>) -> Self {
        Self { x, qx }
    }
}

/// `out = sum_i w_i g_i(c_i h L) x_i` for the terms `(w_i, g_i, x_i)`; returns `Q out`
/// (`sum_i w_i (g0_i Q x_i + Q P C_i Q x_i)`), from which `L out = P (Q out)` needs no pass
/// over `out`.
fn combine_into<const R: usize>(
    fac: &Factors<R>,
    terms: &[(f64, &OpFn<R>, Term<'_, R>)],
    out: &mut [f64],
) -> SVector<f64, R> {
    let mut z = SVector::<f64, R>::zeros();
    let mut q_out = SVector::<f64, R>::zeros();
    for (w, g, t) in terms {
        z += g.c * t.qx * *w;
        q_out += t.qx * (w * g.g0);
    }
    match terms {
        [(w0, g0, t0)] => {
            let a0 = w0 * g0.g0;
            for (o, x0) in out.iter_mut().zip(t0.x) {
                *o = a0 * x0;
            }
        }
        [(w0, g0, t0), (w1, g1, t1)] => {
            let (a0, a1) = (w0 * g0.g0, w1 * g1.g0);
            for ((o, x0), x1) in out.iter_mut().zip(t0.x).zip(t1.x) {
                *o = a0 * x0 + a1 * x1;
            }
        }
        _ => {
            out.fill(0.0);
            for (w, g, t) in terms {
                let a = w * g.g0;
                for (o, x) in out.iter_mut().zip(t.x) {
                    *o += a * x;
                }
            }
        }
    }
    fac.add_p_times(&z, out);
    q_out + fac.qp * z
}

/// Stage storage of one step.
struct Stages<const R: usize> {
    /// `D_2 .. D_6` at indices 2 to 6 (0 and 1 unused).
    d: [Vec<f64>; 7],
    /// `Q D_i` (index 2 to 6) and `Q f_n` (index 0).
    qd: [SVector<f64, R>; 7],
    /// The stage increments `U_i - y_n` (index 2 to 6) and the step's at index 1.
    delta: [Vec<f64>; 7],
    /// `D_2 + D_3`, then the combinations of the error estimate.
    sum: Vec<f64>,
    sum2: Vec<f64>,
    err: Vec<f64>,
}

/// `D_i = f(U_i) - L (U_i - y_n) - f_n` at stage `i` (node `c`) from its increment and the
/// increment's `Q delta_i`; also `Q D_i`.
#[allow(clippy::too_many_arguments)]
fn stage<S: OdeSystem + ?Sized, const R: usize>(
    system: &mut S,
    t: f64,
    w: &mut Work,
    st: &mut Stages<R>,
    fac: &Factors<R>,
    i: usize,
    q_delta: SVector<f64, R>,
    stats: &mut SolverStats,
) {
    let delta = &st.delta[i];
    for ((u, y), dl) in w.y_stage.iter_mut().zip(&w.y).zip(delta) {
        *u = y + dl;
    }
    system.rhs(t, &w.y_stage, &mut st.d[i]);
    stats.rhs_evaluations += 1;
    let d = &mut st.d[i];
    for (d, f) in d.iter_mut().zip(&w.k[0]) {
        *d -= f;
    }
    fac.add_p_times(&(-q_delta), d);
    st.qd[i] = fac.q_times(d);
}

/// One attempted step from `(t, w.y)` with `w.k[0] = f(t, y)`: the new state into
/// `w.y_new`; returns the scaled RMS error (NaN if not finite).
#[allow(clippy::too_many_arguments)]
fn attempt<S: OdeSystem + ?Sized, const R: usize>(
    system: &mut S,
    t0: f64,
    h: f64,
    w: &mut Work,
    st: &mut Stages<R>,
    fac: &Factors<R>,
    options: &SolverOptions,
    stats: &mut SolverStats,
) -> f64 {
    let n = w.n;
    let co = Coefficients::new(h, &fac.qp);
    st.qd[0] = fac.q_times(&w.k[0]);
    let f_n = Term::new(&w.k[0], st.qd[0]);
    // U_2 (its increment is also the first term of U_3 and U_5).
    let q2 = combine_into(fac, &[(0.5 * h, &co.phi1_half, f_n)], &mut st.delta[2]);
    stage(system, t0 + 0.5 * h, w, st, fac, 2, q2, stats);
    // U_3 = U_2 + h phi_{2,1/2} D_2.
    let (head, tail) = st.delta.split_at_mut(3);
    let q3 = combine_into(
        fac,
        &[
            (1.0, &OpFn::IDENTITY, Term::new(&head[2], q2)),
            (h, &co.phi2_half, Term::new(&st.d[2], st.qd[2])),
        ],
        &mut tail[0],
    );
    stage(system, t0 + 0.5 * h, w, st, fac, 3, q3, stats);
    // U_4.
    for r in 0..n {
        st.sum[r] = st.d[2][r] + st.d[3][r];
    }
    let q_sum = st.qd[2] + st.qd[3];
    let f_n = Term::new(&w.k[0], st.qd[0]);
    let q4 = combine_into(
        fac,
        &[(h, &co.phi1, f_n), (h, &co.phi2, Term::new(&st.sum, q_sum))],
        &mut st.delta[4],
    );
    stage(system, t0 + h, w, st, fac, 4, q4, stats);
    // U_5.
    let (head, tail) = st.delta.split_at_mut(5);
    let q5 = combine_into(
        fac,
        &[
            (1.0, &OpFn::IDENTITY, Term::new(&head[2], q2)),
            (h, &co.a52, Term::new(&st.sum, q_sum)),
            (h, &co.a54, Term::new(&st.d[4], st.qd[4])),
        ],
        &mut tail[0],
    );
    stage(system, t0 + 0.5 * h, w, st, fac, 5, q5, stats);
    // The new state and the error estimate.
    let f_n = Term::new(&w.k[0], st.qd[0]);
    combine_into(
        fac,
        &[
            (h, &co.phi1, f_n),
            (h, &co.b4, Term::new(&st.d[4], st.qd[4])),
            (h, &co.b5, Term::new(&st.d[5], st.qd[5])),
        ],
        &mut st.delta[1],
    );
    for ((y_new, y), dy) in w.y_new.iter_mut().zip(&w.y).zip(&st.delta[1]) {
        *y_new = y + dy;
    }
    // U_6 at c = 1/4, for the error estimate only.
    let q6 = combine_into(
        fac,
        &[
            (0.25 * h, &co.phi1_quarter, f_n),
            (0.0625 * h, &co.phi2_quarter, Term::new(&st.sum, q_sum)),
        ],
        &mut st.delta[6],
    );
    stage(system, t0 + 0.25 * h, w, st, fac, 6, q6, stats);
    for r in 0..n {
        st.sum[r] = -2.0 / 3.0 * st.d[4][r] + 4.0 * st.d[5][r] - 16.0 / 3.0 * st.d[6][r];
        st.sum2[r] = 2.0 * st.d[5][r] - st.d[2][r] - st.d[3][r];
    }
    let q_s1 = st.qd[4] * (-2.0 / 3.0) + st.qd[5] * 4.0 - st.qd[6] * (16.0 / 3.0);
    let q_s2 = st.qd[5] * 2.0 - st.qd[2] - st.qd[3];
    combine_into(
        fac,
        &[
            (h, &co.gamma, Term::new(&st.sum, q_s1)),
            (h, &co.phi2, Term::new(&st.sum2, q_s2)),
        ],
        &mut st.err,
    );
    if !all_finite(&w.y_new) {
        return f64::NAN;
    }
    error_norm(&st.err, &w.y, &w.y_new, options)
}

/// The exponential Runge-Kutta counterpart of [`super::integrate`] (arguments already
/// validated): the `r x r` algebra at the smallest of [`RANK_BOUNDS`] that holds the
/// system's [`OdeSystem::max_low_rank`].
pub(super) fn integrate<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
) -> Result<Solution, SolverError> {
    let r = system.max_low_rank();
    integrate_at_bound(r, system, t0, y0, t_end, options).unwrap_or_else(|| {
        Err(SolverError::InvalidRequest(format!(
            "exp_rk4: the system's low-rank stiff part has rank up to {r}, more than the \
             largest supported {}",
            RANK_BOUNDS[RANK_BOUNDS.len() - 1]
        )))
    })
}

/// [`integrate`] with the rank bound `R`.
fn integrate_at<S: OdeSystem + ?Sized, const R: usize>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
) -> Result<Solution, SolverError> {
    let n = system.dimension();
    let mut st = Stages::<R> {
        d: std::array::from_fn(|_| vec![0.0; n]),
        qd: [SVector::zeros(); 7],
        delta: std::array::from_fn(|_| vec![0.0; n]),
        sum: vec![0.0; n],
        sum2: vec![0.0; n],
        err: vec![0.0; n],
    };
    let mut fac = Factors::<R>::new(n);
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
        // 1 / (embedded order + 1).
        exponent: 0.25,
        growth: 5.0,
    };
    let mut attempts = 0usize;
    let mut prepared = false;
    // Whether this attempt redoes a step that crossed a terminal event.
    let mut redone = false;

    loop {
        let last_step = guard_step(&mut attempts, t, &mut c.h, t_end, span, options, &w.y)?;
        if !prepared {
            let own = system.prepare_w(t, &w.y);
            fac.load(if own { system.low_rank_w() } else { None });
            prepared = true;
        }
        let h = c.h;
        let error = attempt(system, t, h, &mut w, &mut st, &fac, options, &mut stats);
        if !c.judge(error, &mut stats, t, span, &w.y)? {
            continue;
        }
        let after = accept_with_end_slope(
            system, &mut trace, &mut w, &mut stats, t, h, t_end, last_step, !redone,
        )?;
        match after {
            AfterStep::Done(solution) => return Ok(solution),
            AfterStep::Advanced(t_new) => t = t_new,
            AfterStep::RedoTo(h_redo) => {
                // The same start (and linearisation), a shorter step ending just past the
                // terminal event; redone once.
                c.h = h_redo;
                redone = true;
                continue;
            }
        }
        redone = false;
        prepared = false;
        c.accepted(error, options.max_step_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn inv_factorial(k: usize) -> f64 {
        (1..=k).fold(1.0, |acc, i| acc / i as f64)
    }

    #[test]
    fn the_last_doubling_gives_the_same_phi_2_to_4_and_nan_for_the_unread_ones() {
        let z = Matrix3::new(-17.0, 0.4, 3.0, 0.2, -16.5, -1.0, 0.0, 0.3, -0.05);
        let (p, _) = Phi::of(&z);
        let (mut full, mut upper) = (p, p);
        full.double_in_place(0);
        upper.double_in_place(2);
        for k in 2..5 {
            assert_eq!(full.phi[k], upper.phi[k], "phi_{k}");
        }
        assert!(upper.phi[0]
            .iter()
            .chain(upper.phi[1].iter())
            .all(|x| x.is_nan()));
    }

    /// `Q x`, `x + P z` and `Q P` of a bound-`R` `Factors` against plain per-row loops over
    /// the rank's rows, for each rank in turn (the system's `P` and `Q` hold `R` rows of random
    /// numbers, so stale or extra rows must not count), then without a low-rank part.
    fn check_low_rank_products<const R: usize>(
        (n, offset, len): (usize, usize, usize),
        ranks: &[usize],
        mut seed: u64,
    ) {
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut fac = Factors::<R>::new(n);
        for &rank in ranks {
            let p: Vec<f64> = (0..R * len).map(|_| next()).collect();
            let q: Vec<f64> = (0..R * len).map(|_| next()).collect();
            fac.load(Some(LowRankW {
                offset,
                len,
                rank,
                p: &p,
                q: &q,
            }));
            let x: Vec<f64> = (0..n).map(|_| next()).collect();
            let qx = fac.q_times(&x);
            for k in 0..R {
                let mut s = 0.0;
                if k < rank {
                    for i in 0..len {
                        s += q[k * len + i] * x[offset + i];
                    }
                }
                assert_eq!(qx[k], s, "bound {R}, rank {rank}, row {k}");
            }
            let z = SVector::<f64, R>::from_fn(|_, _| next());
            let mut out = x.clone();
            fac.add_p_times(&z, &mut out);
            for i in 0..n {
                let mut e = x[i];
                if (offset..offset + len).contains(&i) {
                    for k in 0..rank {
                        e += z[k] * p[k * len + i - offset];
                    }
                }
                assert_eq!(out[i], e, "bound {R}, rank {rank}, entry {i}");
            }
            // Q P, the r x r matrix of the phi functions, zero beyond the rank.
            for i in 0..R {
                for j in 0..R {
                    let e: f64 = if i < rank && j < rank {
                        (0..len).map(|c| q[i * len + c] * p[j * len + c]).sum()
                    } else {
                        0.0
                    };
                    assert_eq!(fac.qp[(i, j)], e, "bound {R}, rank {rank}, QP[{i}, {j}]");
                }
            }
        }
        // Without a low-rank part nothing is touched.
        fac.load(None);
        let x: Vec<f64> = (0..n).map(|_| next()).collect();
        assert_eq!(fac.q_times(&x), SVector::<f64, R>::zeros());
        let mut out = x.clone();
        fac.add_p_times(&SVector::<f64, R>::from_element(1.0), &mut out);
        assert_eq!(out, x);
    }

    #[test]
    fn low_rank_products_equal_the_row_by_row_sums_exactly_at_every_rank() {
        // The rank-3 stepper's one-pass products, after a load of a higher rank.
        check_low_rank_products::<3>((20, 4, 11), &[3, 2, 0, 3], 7);
    }

    #[test]
    fn low_rank_products_of_the_general_bound_equal_the_row_by_row_sums_exactly() {
        // The row-by-row Q x and column-by-column x + P z of a bound above 3.
        check_low_rank_products::<9>((30, 5, 17), &[9, 5, 0, 7], 11);
    }

    #[test]
    fn phi_functions_of_a_padded_matrix_equal_those_of_its_block_to_1e_15() {
        // The bound-6 algebra on a 3 x 3 Z padded with zeros: the leading block of phi_k is
        // phi_k(Z), the rest 1/k! I (block diagonal), to round-off (the products sum in
        // another order).
        let z3 = Matrix3::new(-17.0, 0.4, 3.0, 0.2, -16.5, -1.0, 0.0, 0.3, -0.05);
        let z6 =
            SMatrix::<f64, 6, 6>::from_fn(|r, c| if r < 3 && c < 3 { z3[(r, c)] } else { 0.0 });
        let (p3, s3) = Phi::of(&z3);
        let (p6, s6) = Phi::of(&z6);
        assert_eq!(s3, s6, "doublings");
        for (k, inv) in INV_FACTORIAL.iter().enumerate() {
            for r in 0..6 {
                for c in 0..6 {
                    let e = if r < 3 && c < 3 {
                        p3.phi[k][(r, c)]
                    } else if r == c {
                        *inv
                    } else {
                        0.0
                    };
                    let got = p6.phi[k][(r, c)];
                    assert!(
                        (got - e).abs() <= 1e-15 * e.abs().max(1.0),
                        "phi_{k}[{r}, {c}] = {got}, block {e}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_series_coefficients_are_one_over_m_plus_4_factorial() {
        for (m, c) in PHI4_TAYLOR.iter().enumerate() {
            assert_eq!(*c, inv_factorial(m + 4), "m = {m}");
        }
    }

    /// Scalar `phi_k(z)` by its recurrence from `e^z` (accurate for `|z| >= 1`).
    fn phi_scalar(k: usize, z: f64) -> f64 {
        let mut p = z.exp();
        for j in 1..=k {
            p = (p - INV_FACTORIAL[j - 1]) / z;
        }
        p
    }

    #[test]
    fn phi_functions_of_a_diagonal_matrix_match_the_scalar_closed_forms_to_1e_12() {
        // Eigenvalues as in a sticking contact (two large negative rates, one small) and a
        // step from 1 to 30 us.
        for h in [1e-6, 1e-5, 3e-5] {
            let lam = [-1.77e6, -1.74e6, -2.4e3];
            let z = Matrix3::from_diagonal(&Vector3::from_iterator(lam.iter().map(|l| l * h)));
            let (p, _) = Phi::of(&z);
            for k in 0..5 {
                for (i, l) in lam.iter().enumerate() {
                    let zi = l * h;
                    let exact = if zi.abs() >= 1.0 {
                        phi_scalar(k, zi)
                    } else {
                        // Taylor series for small arguments.
                        (0..30)
                            .map(|m| zi.powi(m) * inv_factorial(m as usize + k))
                            .sum()
                    };
                    let got = p.phi[k][(i, i)];
                    assert!(
                        (got - exact).abs() <= 1e-12 * exact.abs().max(1e-3),
                        "phi_{k}({zi}) = {got}, exact {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn phi_functions_of_a_non_normal_matrix_satisfy_the_recurrence_to_1e_12() {
        // phi_k(Z) = 1/k! I + Z phi_{k+1}(Z) for a non-symmetric Z (a friction Jacobian's
        // coupling of normal and tangential directions).
        let z = Matrix3::new(-17.0, 0.4, 3.0, 0.2, -16.5, -1.0, 0.0, 0.3, -0.05);
        let (p, s) = Phi::of(&z);
        assert!(s >= 5, "doublings {s}");
        for (k, inv) in INV_FACTORIAL.iter().enumerate().take(4) {
            let r = p.phi[k] - Matrix3::identity() * *inv - z * p.phi[k + 1];
            assert!(
                r.amax() < 1e-12,
                "phi_{k} recurrence residual {:e}",
                r.amax()
            );
        }
    }
}
