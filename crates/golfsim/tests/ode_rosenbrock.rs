//! The linearly implicit Rosenbrock-W method ROS34PW2 (`Method::Ros34pw2`): order 3 with the
//! exact Jacobian and with a wrong one (the W property), stiff benchmarks against published
//! and tight references, the system's own structured solver, events, dense output,
//! `after_step`, failures.

use golfsim::ode::{
    integrate, EventDirection, Method, OdeSystem, Record, SolverError, SolverOptions, StopReason,
};
use nalgebra::DMatrix;

#[path = "common/stiff_problems.rs"]
mod stiff_problems;
use stiff_problems::{Blowup, Robertson};

fn rosenbrock(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol,
        method: Method::Ros34pw2,
        ..Default::default()
    }
}

/// How the oscillator hands its Jacobian to the method.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Jac {
    /// Forward differences by the solver.
    Differences,
    /// `scale` times the exact Jacobian, as a dense matrix.
    Scaled(f64),
    /// Its own solver with `J = 0` (the method is then an explicit Runge-Kutta method).
    OwnZero,
}

/// Harmonic oscillator x'' = -x, x(0) = 0, x'(0) = 1, with a falling event at x = 0.
struct Oscillator {
    jac: Jac,
    project: bool,
    after_step_calls: usize,
    prepare_calls: usize,
}
impl Oscillator {
    fn new(jac: Jac) -> Self {
        Self {
            jac,
            project: false,
            after_step_calls: 0,
            prepare_calls: 0,
        }
    }
}
impl OdeSystem for Oscillator {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = -y[0];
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
    fn after_step(&mut self, _t: f64, y: &mut [f64]) -> bool {
        self.after_step_calls += 1;
        if self.project {
            let r = y[0].hypot(y[1]);
            y[0] /= r;
            y[1] /= r;
        }
        self.project
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) -> bool {
        match self.jac {
            Jac::Scaled(s) => {
                j[(0, 0)] = 0.0;
                j[(0, 1)] = s;
                j[(1, 0)] = -s;
                j[(1, 1)] = 0.0;
                true
            }
            _ => false,
        }
    }
    fn prepare_w(&mut self, _t: f64, _y: &[f64]) -> bool {
        self.prepare_calls += 1;
        self.jac == Jac::OwnZero
    }
    fn solve_w(&mut self, _h_gamma: f64, _b: &mut [f64]) {}
}

#[test]
fn global_error_shrinks_at_third_order_with_exact_wrong_and_zero_jacobians() {
    for jac in [
        Jac::Scaled(1.0),
        Jac::Differences,
        Jac::Scaled(0.5),
        Jac::Scaled(-2.0),
        Jac::OwnZero,
    ] {
        let err = |h: f64| {
            let options = SolverOptions {
                initial_step_s: Some(h),
                max_step_s: h,
                ..rosenbrock(1.0, 1.0)
            };
            let mut osc = Oscillator::new(jac);
            let sol = integrate(&mut osc, 0.0, &[0.0, 1.0], 1.0, &options).unwrap();
            assert_eq!(
                sol.stats.accepted_steps,
                (1.0 / h).round() as usize,
                "fixed steps"
            );
            (sol.y[0] - 1f64.sin()).hypot(sol.y[1] - 1f64.cos())
        };
        let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
        println!(
            "{jac:?}: fixed-step errors {e1:e} {e2:e} {e3:e}: ratios {} {}",
            e1 / e2,
            e2 / e3
        );
        for (ratio, what) in [(e1 / e2, "0.1 -> 0.05"), (e2 / e3, "0.05 -> 0.025")] {
            // Order 3: halving h divides the error by about 8, whatever J is (W-method).
            assert!(
                (6.5..9.5).contains(&ratio),
                "{jac:?}: error ratio {ratio} on halving the step {what}: expected about \
                 2^3 = 8 (6.5..9.5)"
            );
        }
    }
}

#[test]
fn robertson_at_t_40_matches_hairer_wanner_reference_to_1e_6_relative() {
    // HNW II reference at t = 40.
    let reference = [0.7158270687, 9.185534764e-6, 0.2841637457];
    for analytic in [false, true] {
        let sol = integrate(
            &mut Robertson { analytic },
            0.0,
            &[1.0, 0.0, 0.0],
            40.0,
            &rosenbrock(1e-8, 1e-14),
        )
        .unwrap();
        let worst = (0..3)
            .map(|i| (sol.y[i] - reference[i]).abs() / reference[i])
            .fold(0.0, f64::max);
        println!(
            "Robertson ROS34PW2 (analytic Jacobian {analytic}): worst relative error {worst:e}, \
             {:?}",
            sol.stats
        );
        assert!(
            worst < 1e-6,
            "Robertson at t = 40 (analytic {analytic}): {:?}, worst relative error {worst:e} \
             against Hairer & Wanner's {reference:?}, tolerance 1e-6",
            sol.y
        );
        assert!(sol.stats.jacobian_evaluations >= 1);
        assert!(sol.stats.lu_factorisations >= 1);
    }
}

/// Van der Pol's oscillator x'' - mu (1 - x^2) x' + x = 0 (MATLAB's vdp1000 form), with its
/// analytic Jacobian.
struct VanDerPol {
    mu: f64,
}
impl OdeSystem for VanDerPol {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -2.0 * self.mu * y[0] * y[1] - 1.0;
        j[(1, 1)] = self.mu * (1.0 - y[0] * y[0]);
        true
    }
}

#[test]
fn van_der_pol_mu_1000_matches_a_tight_implicit_reference_and_beats_explicit_steps() {
    let mut vdp = VanDerPol { mu: 1000.0 };
    let y0 = [2.0, 0.0];
    let t_end = 3000.0;
    // Reference: the independent SDIRK4 at rtol 1e-10 (its error at 1e-9 against DP45 at
    // 1e-12 is 3.5e-9 relative, docs/integrators.md).
    let reference = integrate(
        &mut vdp,
        0.0,
        &y0,
        t_end,
        &SolverOptions {
            rtol: 1e-10,
            atol: 1e-10,
            method: Method::Sdirk4,
            max_steps: 10_000_000,
            ..Default::default()
        },
    )
    .unwrap();
    let explicit = integrate(
        &mut vdp,
        0.0,
        &y0,
        t_end,
        &SolverOptions {
            rtol: 1e-6,
            atol: 1e-6,
            max_steps: 100_000_000,
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "vdP reference SDIRK4 1e-10: {:?} y = {:?}",
        reference.stats, reference.y
    );
    println!("vdP DP45 1e-6: {:?}", explicit.stats);
    for (rtol, bound) in [(1e-6, 1e-4), (1e-9, 1e-7)] {
        let sol = integrate(
            &mut vdp,
            0.0,
            &y0,
            t_end,
            &SolverOptions {
                max_steps: 10_000_000,
                ..rosenbrock(rtol, rtol)
            },
        )
        .unwrap();
        let err = (0..2)
            .map(|i| (sol.y[i] - reference.y[i]).abs() / reference.y[i].abs().max(1.0))
            .fold(0.0, f64::max);
        println!(
            "vdP ROS34PW2 {rtol:e}: {:?} y = {:?}, error {err:e}",
            sol.stats, sol.y
        );
        assert!(
            err < bound,
            "vdP at t = {t_end}: ROS34PW2 at rtol {rtol:e} gives {:?}, SDIRK4 at 1e-10 {:?}: \
             relative error {err:e} >= {bound:e} (100 rtol)",
            sol.y,
            reference.y
        );
        if rtol == 1e-6 {
            assert!(
                sol.stats.accepted_steps * 100 < explicit.stats.accepted_steps,
                "ROS34PW2 took {} steps, DP45 {} at rtol 1e-6: expected at least 100x fewer",
                sol.stats.accepted_steps,
                explicit.stats.accepted_steps
            );
        }
    }
}

#[test]
fn falling_event_of_the_oscillator_is_at_pi_to_1e_9() {
    for jac in [Jac::Scaled(1.0), Jac::OwnZero] {
        let mut osc = Oscillator::new(jac);
        let sol = integrate(&mut osc, 0.0, &[0.0, 1.0], 10.0, &rosenbrock(1e-11, 1e-13)).unwrap();
        assert_eq!(sol.stop, StopReason::Event { index: 0 });
        assert!(
            (sol.t - std::f64::consts::PI).abs() < 1e-9,
            "{jac:?}: event at {} instead of pi (tolerance 1e-9)",
            sol.t
        );
        assert!(sol.y[0].abs() < 1e-9, "x at the event {:e}", sol.y[0]);
        if jac == Jac::OwnZero {
            // The own solver is prepared once per accepted step (and at the start).
            assert!(osc.prepare_calls >= sol.stats.accepted_steps);
            assert_eq!(sol.stats.lu_factorisations, 0, "own solver: no LU");
        }
    }
}

#[test]
fn dense_output_matches_closed_form_between_steps_to_1e_7() {
    let options = SolverOptions {
        record: Record::Dense,
        ..rosenbrock(1e-10, 1e-12)
    };
    let sol = integrate(
        &mut Oscillator::new(Jac::Scaled(1.0)),
        0.0,
        &[0.0, 1.0],
        3.0,
        &options,
    )
    .unwrap();
    let mut out = [0.0; 2];
    let mut worst: f64 = 0.0;
    for i in 0..=3000 {
        let t = i as f64 * 0.001;
        sol.interpolate(t, &mut out).unwrap();
        worst = worst
            .max((out[0] - t.sin()).abs())
            .max((out[1] - t.cos()).abs());
    }
    println!("dense output worst error {worst:e}, {:?}", sol.stats);
    assert!(worst < 1e-7, "dense output error {worst:e} >= 1e-7");
    assert!(sol.interpolate(3.5, &mut out).is_err());
    assert_eq!(sol.samples.len(), sol.stats.accepted_steps + 1);
}

#[test]
fn after_step_is_called_once_per_accepted_step_and_its_projection_is_kept() {
    let mut osc = Oscillator::new(Jac::Scaled(1.0));
    osc.project = true;
    let sol = integrate(&mut osc, 0.0, &[0.0, 1.0], 3.0, &rosenbrock(1e-7, 1e-9)).unwrap();
    assert_eq!(osc.after_step_calls, sol.stats.accepted_steps);
    let r = sol.y[0].hypot(sol.y[1]);
    assert!(
        (r - 1.0).abs() < 1e-15,
        "radius {r} after projection: expected 1 to 1e-15"
    );
    assert!((sol.y[0] - 3f64.sin()).abs() < 1e-5, "x(3) = {}", sol.y[0]);
}

#[test]
fn finite_time_blowup_is_reported_with_time_and_state() {
    let err = integrate(&mut Blowup, 0.0, &[1.0], 2.0, &rosenbrock(1e-8, 1e-10)).unwrap_err();
    match err {
        SolverError::StepSizeTooSmall { t, ref y, .. }
        | SolverError::NonFinite { t, ref y }
        | SolverError::MaxSteps { t, ref y, .. } => {
            assert!(
                t > 0.9 && t < 1.0 + 1e-6,
                "failure reported at t = {t}, blow-up at 1 ({err})"
            );
            assert!(y[0] > 10.0, "state reached {y:?}");
        }
        other => panic!("unexpected error {other:?}"),
    }
}
