//! The exponential Runge-Kutta method of stiff order 4 (`Method::ExpRk4`): its order with a
//! stiff low-rank linear part (Prothero-Robinson, no order reduction whatever the
//! stiffness), its order without one (an explicit Runge-Kutta method), adaptive solves
//! against the closed form, events and dense output.

use golfsim::ode::{
    integrate, EventDirection, LowRankW, Method, OdeSystem, Record, SolverOptions, StopReason,
};

/// `y0' = lambda (y0 - cos y1) - sin(y1)`, `y1' = 1`, `y2' = y0^2`: from `(1, 0, 0)` the
/// solution is `y0 = cos t`, `y1 = t`, `y2 = t / 2 + sin(2 t) / 4` for any `lambda`
/// (Prothero & Robinson 1974, with a slow variable that depends on the stiff one). With
/// `low_rank` the system hands the stiff part `lambda e0 e0^T` to the method.
struct ProtheroRobinson {
    lambda: f64,
    low_rank: bool,
    p: [f64; 3],
    q: [f64; 3],
    prepared: usize,
}

impl ProtheroRobinson {
    fn new(lambda: f64, low_rank: bool) -> Self {
        Self {
            lambda,
            low_rank,
            p: [1.0, 0.0, 0.0],
            q: [lambda, 0.0, 0.0],
            prepared: 0,
        }
    }

    fn exact(t: f64) -> [f64; 3] {
        [t.cos(), t, 0.5 * t + 0.25 * (2.0 * t).sin()]
    }
}

impl OdeSystem for ProtheroRobinson {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = self.lambda * (y[0] - y[1].cos()) - y[1].sin();
        dydt[1] = 1.0;
        dydt[2] = y[0] * y[0];
    }
    fn prepare_w(&mut self, _t: f64, _y: &[f64]) -> bool {
        self.prepared += 1;
        self.low_rank
    }
    fn low_rank_w(&self) -> Option<LowRankW<'_>> {
        self.low_rank.then_some(LowRankW {
            offset: 0,
            len: 3,
            rank: 1,
            p: &self.p,
            q: &self.q,
        })
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        // y0 = cos t falls through 0.5 at t = pi / 3.
        g[0] = y[0] - 0.5;
    }
    fn event_direction(&self, _index: usize) -> EventDirection {
        EventDirection::Falling
    }
    fn event_terminal(&self, _index: usize) -> bool {
        false
    }
}

/// The largest error at `t = 1` with fixed steps `h` (the tolerance never rejects).
fn fixed_step_error(lambda: f64, low_rank: bool, h: f64) -> f64 {
    let mut s = ProtheroRobinson::new(lambda, low_rank);
    let options = SolverOptions {
        rtol: 1e6,
        atol: 1e6,
        initial_step_s: Some(h),
        max_step_s: h,
        method: Method::ExpRk4,
        ..Default::default()
    };
    let sol = integrate(&mut s, 0.0, &[1.0, 0.0, 0.0], 1.0, &options).unwrap();
    assert_eq!(sol.stats.rejected_steps, 0);
    let exact = ProtheroRobinson::exact(1.0);
    (0..3)
        .map(|i| (sol.y[i] - exact[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn prothero_robinson_error_is_uniform_in_the_stiffness_from_minus_1e4_to_minus_1e8_order_3() {
    // With steps 10 to 1e7 times the stiff time scale the error does not depend on lambda
    // (within 2 %) and falls at least like h^3 (ratio >= 7 under halving; measured 7.9 to
    // 8.0). The Prothero-Robinson nonlinearity `lambda cos y1` has derivatives of size
    // lambda, outside the assumptions of the stiff order-4 theory (a smooth `N` with bounded
    // derivatives, Hochbruck & Ostermann 2005): order 3 is what a method of stiff order 4
    // keeps there. Explicit methods would need steps under 3.3 / |lambda|.
    let hs = [0.1, 0.05, 0.025, 0.0125];
    let errors = |lambda: f64| -> Vec<f64> {
        hs.iter()
            .map(|&h| fixed_step_error(lambda, true, h))
            .collect()
    };
    let reference = errors(-1e8);
    for lambda in [-1e4, -1e6, -1e8] {
        let e = errors(lambda);
        eprintln!("lambda {lambda:e}: errors {e:?}");
        for k in 0..hs.len() - 1 {
            let ratio = e[k] / e[k + 1];
            assert!(
                ratio > 7.0,
                "lambda {lambda:e}, h {}: error ratio {ratio} (order 3: 8)",
                hs[k]
            );
            let spread = (e[k] / reference[k] - 1.0).abs();
            assert!(
                spread < 0.02,
                "lambda {lambda:e}, h {}: error {} vs {} at -1e8",
                hs[k],
                e[k],
                reference[k]
            );
        }
        assert!(
            e[3] < 1e-7,
            "lambda {lambda:e}: error {:e} at h = 0.0125",
            e[3]
        );
    }
    // Mildly stiff and non-stiff: order 4 (the classical order).
    for lambda in [0.0, -1.0] {
        let e = errors(lambda);
        for k in 0..hs.len() - 1 {
            let ratio = e[k] / e[k + 1];
            assert!(
                ratio > 14.0,
                "lambda {lambda:e}: error ratio {ratio} (order 4: 16)"
            );
        }
    }
}

#[test]
fn without_a_low_rank_part_it_is_an_explicit_method_of_order_4() {
    // lambda = -1 (not stiff) with nothing handed to the method: the classical order.
    let e: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&h| fixed_step_error(-1.0, false, h))
        .collect();
    for k in 0..2 {
        let ratio = e[k] / e[k + 1];
        assert!(
            ratio > 12.0 && ratio < 40.0,
            "error ratio {ratio} (order 4: 16)"
        );
    }
}

#[test]
fn adaptive_solve_of_a_stiff_problem_meets_the_tolerance_and_locates_the_event_to_1e_9() {
    // lambda = -1e7: an explicit method would need steps under 3e-7; this one takes a few
    // dozen, prepares its linear part once per step, and its error follows the tolerance.
    for (rtol, limit) in [(1e-6, 1e-6), (1e-9, 1e-9)] {
        let mut s = ProtheroRobinson::new(-1e7, true);
        let options = SolverOptions {
            rtol,
            atol: rtol,
            record: Record::Dense,
            method: Method::ExpRk4,
            ..Default::default()
        };
        let sol = integrate(&mut s, 0.0, &[1.0, 0.0, 0.0], 2.0, &options).unwrap();
        assert_eq!(sol.stop, StopReason::EndTime);
        let exact = ProtheroRobinson::exact(2.0);
        let err = (0..3)
            .map(|i| (sol.y[i] - exact[i]).abs())
            .fold(0.0, f64::max);
        eprintln!("rtol {rtol:e}: {:?}, error {err:.2e}", sol.stats);
        assert!(
            err < limit,
            "rtol {rtol:e}: error {err:e} (limit {limit:e})"
        );
        // An explicit method would need 2 / 3.3e-7 = 6e6 steps.
        assert!(sol.stats.accepted_steps < 3000, "{:?}", sol.stats);
        assert_eq!(s.prepared, sol.stats.accepted_steps);
        let hit = &sol.events[0];
        let te = std::f64::consts::FRAC_PI_3;
        assert!(
            (hit.t - te).abs() < 1e3 * limit,
            "event at {} (exact {te})",
            hit.t
        );
        // Dense output between steps.
        let mut y = [0.0; 3];
        sol.interpolate(1.234, &mut y).unwrap();
        let ex = ProtheroRobinson::exact(1.234);
        assert!(
            (y[0] - ex[0]).abs() < 1e3 * limit,
            "dense {} vs {}",
            y[0],
            ex[0]
        );
    }
}

/// A contact's end in miniature: `x' = -1` from 1 (the gap closing, `x` the depth), `q' =
/// max(x, 0)^2` from 0 (an impulse of a force that fades out), the event `x = 0` at `t = 1`,
/// where `q = 1/3`. Before it `q` is a cubic in `t`, which the method and the cubic Hermite
/// interpolant both reproduce exactly; the right-hand side has a kink at the event, so a step
/// across it is only as good as the kink lets it be.
struct FadingContact {
    terminal: bool,
}

impl OdeSystem for FadingContact {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = -1.0;
        dydt[1] = y[0].max(0.0).powi(2);
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn event_direction(&self, _index: usize) -> EventDirection {
        EventDirection::Falling
    }
    fn event_terminal(&self, _index: usize) -> bool {
        self.terminal
    }
}

#[test]
fn a_terminal_event_inside_a_step_ends_on_a_redone_step_100x_closer_than_the_interpolant() {
    // Non-terminal, the event's state comes from the interpolant of the step that crosses
    // the kink; terminal, that step is redone to end just past the event (1e-3 of its
    // length), so the solve ends on a step's end before the kink has any effect.
    for max_step_s in [0.3, 0.7, 1.3] {
        let options = SolverOptions {
            rtol: 1e-6,
            atol: 1e-9,
            method: Method::ExpRk4,
            max_step_s,
            ..Default::default()
        };
        let solve = |terminal| {
            integrate(
                &mut FadingContact { terminal },
                0.0,
                &[1.0, 0.0],
                3.0,
                &options,
            )
            .unwrap()
        };
        let through = solve(false);
        let hit = &through.events[0];
        let stopped = solve(true);
        assert_eq!(stopped.stop, StopReason::Event { index: 0 });
        let (interpolated, at_step_end) = (
            (hit.y[1] - 1.0 / 3.0).abs(),
            (stopped.y[1] - 1.0 / 3.0).abs(),
        );
        eprintln!(
            "max step {max_step_s}: event at {} / {}, q off by {interpolated:.2e} interpolated, \
             {at_step_end:.2e} at the redone step's end ({:?})",
            hit.t, stopped.t, stopped.stats
        );
        assert!((stopped.t - 1.0).abs() < 1e-12, "event at {}", stopped.t);
        // The overshoot's own part is of order (1e-3 h)^3: 6e-11 with the longest steps.
        assert!(
            at_step_end * 100.0 < interpolated,
            "max step {max_step_s}: {at_step_end:e} at the step's end, {interpolated:e} interpolated"
        );
    }
}

/// `y' = A (y - g(t)) + g'(t)` with `g_i(t) = cos(t + i / 2)` and `A = V diag(lambda) V^T` a
/// symmetric stiff matrix of `m` components (rates from -1e3 to -1e7, `V` a fixed rotation),
/// the time as the last state: from `y(0) = g(0)` the solution is `g(t)` whatever `A`. The
/// system hands its whole stiff part to the method, `P = V diag(lambda)`, `Q = V^T`: rank `m`
/// (above the contact's 3: the compiled bound that holds it).
struct CoupledProtheroRobinson {
    m: usize,
    a: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CoupledProtheroRobinson {
    fn new(m: usize) -> Self {
        // V: Householder reflection I - 2 u u^T / u^T u of a fixed u (orthogonal, dense).
        let u: Vec<f64> = (0..m).map(|i| 1.0 + 0.3 * i as f64).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        let v = |r: usize, c: usize| f64::from(u8::from(r == c)) - 2.0 * u[r] * u[c] / uu;
        let lambda: Vec<f64> = (0..m)
            .map(|k| -1e3 * 10f64.powf(4.0 * k as f64 / (m - 1) as f64))
            .collect();
        let n = m + 1;
        let mut a = vec![0.0; m * m];
        let (mut p, mut q) = (vec![0.0; m * n], vec![0.0; m * n]);
        for k in 0..m {
            for r in 0..m {
                // Column k of P = V diag(lambda), row k of Q = V^T (length n, time last).
                p[k * n + r] = v(r, k) * lambda[k];
                q[k * n + r] = v(r, k);
                for c in 0..m {
                    a[r * m + c] += v(r, k) * lambda[k] * v(c, k);
                }
            }
        }
        Self { m, a, p, q }
    }
}

impl OdeSystem for CoupledProtheroRobinson {
    fn dimension(&self) -> usize {
        self.m + 1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let (m, t) = (self.m, y[self.m]);
        for (r, (d, row)) in dydt.iter_mut().zip(self.a.chunks_exact(m)).enumerate() {
            let mut s = 0.0;
            for (c, (a, yc)) in row.iter().zip(y).enumerate() {
                s += a * (yc - (t + 0.5 * c as f64).cos());
            }
            *d = s - (t + 0.5 * r as f64).sin();
        }
        dydt[m] = 1.0;
    }
    fn prepare_w(&mut self, _t: f64, _y: &[f64]) -> bool {
        true
    }
    fn low_rank_w(&self) -> Option<LowRankW<'_>> {
        Some(LowRankW {
            offset: 0,
            len: self.m + 1,
            rank: self.m,
            p: &self.p,
            q: &self.q,
        })
    }
    fn max_low_rank(&self) -> usize {
        self.m
    }
}

#[test]
fn a_stiff_part_of_rank_7_to_20_is_integrated_to_the_tolerance_in_a_few_hundred_steps() {
    // Ranks 7, 12 and 20 (bounds 9, 12 and 24): the error at t = 2 follows the tolerance
    // (limit 10 rtol) and the steps stay far from the explicit bound (2 / 3.3e-7 = 6e6).
    for m in [7, 12, 20] {
        for rtol in [1e-6, 1e-9] {
            let mut s = CoupledProtheroRobinson::new(m);
            let options = SolverOptions {
                rtol,
                atol: rtol,
                method: Method::ExpRk4,
                ..Default::default()
            };
            let y0: Vec<f64> = (0..=m)
                .map(|i| if i < m { (0.5 * i as f64).cos() } else { 0.0 })
                .collect();
            let sol = integrate(&mut s, 0.0, &y0, 2.0, &options).unwrap();
            let err = (0..m)
                .map(|i| (sol.y[i] - (2.0 + 0.5 * i as f64).cos()).abs())
                .fold(0.0, f64::max);
            eprintln!("rank {m}, rtol {rtol:e}: {:?}, error {err:.2e}", sol.stats);
            assert!(
                err < 10.0 * rtol,
                "rank {m}, rtol {rtol:e}: error {err:e} (limit {:e})",
                10.0 * rtol
            );
            assert!(sol.stats.accepted_steps < 1000, "rank {m}: {:?}", sol.stats);
        }
    }
}

#[test]
fn a_stiff_part_above_the_largest_bound_is_refused_with_its_rank() {
    let mut s = CoupledProtheroRobinson::new(33);
    let y0 = vec![0.0; 34];
    let options = SolverOptions {
        method: Method::ExpRk4,
        ..Default::default()
    };
    let e = integrate(&mut s, 0.0, &y0, 1.0, &options).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("rank up to 33") && msg.contains("32"),
        "message: {msg}"
    );
}
