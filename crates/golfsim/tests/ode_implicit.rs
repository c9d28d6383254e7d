//! The implicit SDIRK4 method (`Method::Sdirk4`): order, stiff benchmarks with published or
//! tight explicit references, events, dense output, `after_step`, failures.

use golfsim::ode::{
    integrate, EventDirection, Method, OdeSystem, Record, SolverError, SolverOptions, StopReason,
};

#[path = "common/stiff_problems.rs"]
mod stiff_problems;
use stiff_problems::{Blowup, Robertson};

fn implicit(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol,
        method: Method::Sdirk4,
        ..Default::default()
    }
}

/// Harmonic oscillator x'' = -x, x(0) = 0, x'(0) = 1, with a falling event at x = 0.
struct Oscillator {
    project: bool,
    after_step_calls: usize,
}
impl Oscillator {
    fn new() -> Self {
        Self {
            project: false,
            after_step_calls: 0,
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
}

#[test]
fn global_error_shrinks_at_fourth_order_with_fixed_steps() {
    let err = |h: f64| {
        let options = SolverOptions {
            initial_step_s: Some(h),
            max_step_s: h,
            ..implicit(1.0, 1.0)
        };
        let sol = integrate(&mut Oscillator::new(), 0.0, &[0.0, 1.0], 1.0, &options).unwrap();
        assert_eq!(
            sol.stats.accepted_steps,
            (1.0 / h).round() as usize,
            "fixed steps"
        );
        (sol.y[0] - 1f64.sin()).abs()
    };
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    println!(
        "fixed-step errors {e1:e} {e2:e} {e3:e}: ratios {} {}",
        e1 / e2,
        e2 / e3
    );
    for (ratio, what) in [(e1 / e2, "0.1 -> 0.05"), (e2 / e3, "0.05 -> 0.025")] {
        // Order 4: halving h divides the error by about 16.
        assert!(
            (13.0..19.0).contains(&ratio),
            "error ratio {ratio} on halving the step {what}: expected about 2^4 = 16 (13..19)"
        );
    }
}

#[test]
fn robertson_at_t_40_matches_hairer_wanner_reference_to_1e_6_relative() {
    // HNW II reference at t = 40.
    let reference = [0.7158270687, 9.185534764e-6, 0.2841637457];
    for analytic in [false, true] {
        let options = implicit(1e-8, 1e-14);
        let sol = integrate(
            &mut Robertson { analytic },
            0.0,
            &[1.0, 0.0, 0.0],
            40.0,
            &options,
        )
        .unwrap();
        for (i, (&y, &reference)) in sol.y.iter().zip(&reference).enumerate() {
            let rel = (y - reference).abs() / reference;
            assert!(
                rel < 1e-6,
                "Robertson y{} = {:e} at t = 40 (analytic Jacobian {analytic}): relative error \
                 {rel:e} against Hairer & Wanner's {:e}, tolerance 1e-6",
                i + 1,
                y,
                reference
            );
        }
        let worst = (0..3)
            .map(|i| (sol.y[i] - reference[i]).abs() / reference[i])
            .fold(0.0, f64::max);
        println!(
            "Robertson (analytic Jacobian {analytic}): worst relative error {worst:e}, {:?}",
            sol.stats
        );
        assert!(sol.stats.jacobian_evaluations >= 1);
        assert!(sol.stats.lu_factorisations >= 1);
    }
}

/// Van der Pol's oscillator x'' - mu (1 - x^2) x' + x = 0 (MATLAB's vdp1000 form).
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
}

#[test]
fn van_der_pol_mu_1000_takes_far_fewer_steps_than_explicit_and_matches_tight_reference() {
    let mut vdp = VanDerPol { mu: 1000.0 };
    let y0 = [2.0, 0.0];
    // MATLAB's vdp1000 span: two relaxation jumps (at about 807 and 1614), then the slow branch.
    let t_end = 3000.0;
    let reference = integrate(
        &mut vdp,
        0.0,
        &y0,
        t_end,
        &SolverOptions {
            rtol: 1e-12,
            atol: 1e-12,
            max_steps: 100_000_000,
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
    let stiff = integrate(&mut vdp, 0.0, &y0, t_end, &implicit(1e-6, 1e-6)).unwrap();
    let tight = integrate(&mut vdp, 0.0, &y0, t_end, &implicit(1e-9, 1e-9)).unwrap();
    println!(
        "vdP reference (DP45 1e-12): {:?} y = {:?}",
        reference.stats, reference.y
    );
    println!(
        "vdP explicit DP45 1e-6: {:?} y = {:?}",
        explicit.stats, explicit.y
    );
    println!("vdP SDIRK4 1e-6: {:?} y = {:?}", stiff.stats, stiff.y);
    println!("vdP SDIRK4 1e-9: {:?} y = {:?}", tight.stats, tight.y);
    assert!(
        stiff.stats.accepted_steps * 100 < explicit.stats.accepted_steps,
        "SDIRK4 took {} steps, DP45 {} at rtol 1e-6: expected at least 100x fewer",
        stiff.stats.accepted_steps,
        explicit.stats.accepted_steps
    );
    assert!(
        stiff.stats.accepted_steps < 5_000,
        "SDIRK4 took {} steps over two relaxation jumps (bound 5,000)",
        stiff.stats.accepted_steps
    );
    // Global error bound: 100 x rtol.
    for (sol, tol, what) in [(&stiff, 1e-4, "1e-6"), (&tight, 1e-7, "1e-9")] {
        for i in 0..2 {
            let err = (sol.y[i] - reference.y[i]).abs() / reference.y[i].abs().max(1.0);
            assert!(
                err < tol,
                "vdP y{} at t = {t_end}: SDIRK4 at rtol {what} gives {:e}, DP45 at 1e-12 \
                 {:e}: error {err:e} >= {tol:e}",
                i + 1,
                sol.y[i],
                reference.y[i]
            );
        }
    }
}

#[test]
fn falling_event_of_the_oscillator_is_at_pi_to_1e_9() {
    let sol = integrate(
        &mut Oscillator::new(),
        0.0,
        &[0.0, 1.0],
        10.0,
        &implicit(1e-10, 1e-12),
    )
    .unwrap();
    assert_eq!(sol.stop, StopReason::Event { index: 0 });
    assert!(
        (sol.t - std::f64::consts::PI).abs() < 1e-9,
        "event at {} instead of pi (tolerance 1e-9)",
        sol.t
    );
    assert!(sol.y[0].abs() < 1e-9, "x at the event {:e}", sol.y[0]);
    assert!(
        (sol.y[1] + 1.0).abs() < 1e-9,
        "x' at the event {}",
        sol.y[1]
    );
}

#[test]
fn dense_output_matches_closed_form_between_steps_to_1e_7() {
    let options = SolverOptions {
        record: Record::Dense,
        ..implicit(1e-9, 1e-12)
    };
    let sol = integrate(&mut Oscillator::new(), 0.0, &[0.0, 1.0], 3.0, &options).unwrap();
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
    let mut osc = Oscillator::new();
    osc.project = true;
    let sol = integrate(&mut osc, 0.0, &[0.0, 1.0], 3.0, &implicit(1e-6, 1e-9)).unwrap();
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
    // y' = y^2, y(0) = 1 blows up at t = 1.
    let err = integrate(&mut Blowup, 0.0, &[1.0], 2.0, &implicit(1e-8, 1e-10)).unwrap_err();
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
