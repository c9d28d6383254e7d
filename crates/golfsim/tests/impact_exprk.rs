//! The impact's default integrator, the exponential Runge-Kutta method `exp_rk4` at its
//! default tolerances, against Dormand-Prince at rtol 1e-11 (an independent method, converged
//! far below the criterion): the launch must agree within the convergence criterion of
//! 04-impact.md (ball speed 0.01 km/h, spin 1 rpm) on the four deliveries of the convergence
//! test, for the free head and for the rigid club on its loaded grip; and its work is at
//! most half of Dormand-Prince's at that method's own converged tolerance (rtol 1e-6). And
//! the convergence criterion (halving both tolerances) on deliveries spread over the usable
//! range, not only the four, and the error against Dormand-Prince on them.

use golfsim::impact::ImpactSolverParams;
use golfsim::ode::Method;

#[path = "common/impact_cases.rs"]
mod impact_cases;
use impact_cases::{convergence_set, differences, launch_and_evaluations as run, spread};

fn dp45(rtol: f64, atol: f64) -> ImpactSolverParams {
    ImpactSolverParams {
        method: Method::DormandPrince45,
        rtol,
        atol,
        ..ImpactSolverParams::default()
    }
}

fn check(rigid_club: bool) {
    let defaults = ImpactSolverParams::default();
    assert_eq!(defaults.method, Method::ExpRk4);
    for (name, d) in convergence_set() {
        let (reference, _) = run(rigid_club, &dp45(1e-11, 1e-13), &d);
        let (a, evals) = run(rigid_club, &defaults, &d);
        let (_, dp45_evals) = run(rigid_club, &dp45(1e-6, 1e-8), &d);
        let (dv, ds) = differences(&a, &reference);
        eprintln!(
            "{} {name}: exp_rk4 {evals} evaluations (dormand_prince45 at 1e-6: {dp45_evals}), \
             error {dv:.2e} km/h, {ds:.2e} rpm",
            if rigid_club {
                "rigid club"
            } else {
                "free head"
            }
        );
        assert!(
            dv < 0.01,
            "{name}: ball speed off by {dv} km/h (limit 0.01)"
        );
        assert!(ds < 1.0, "{name}: spin off by {ds} rpm (limit 1)");
        assert!(
            2 * evals <= dp45_evals,
            "{name}: {evals} evaluations, not half of Dormand-Prince's {dp45_evals}"
        );
    }
}

#[test]
fn free_head_exp_rk4_launch_matches_dormand_prince_at_1e_11_within_0_01_kmh_and_1_rpm() {
    check(false);
}

#[test]
fn rigid_club_exp_rk4_launch_matches_dormand_prince_at_1e_11_within_0_01_kmh_and_1_rpm() {
    check(true);
}

#[test]
fn halving_the_default_tolerances_moves_launch_under_0_01_kmh_and_1_rpm_over_30_spread_deliveries()
{
    // 04-impact.md's convergence criterion beyond the four deliveries of
    // tests/impact_freebody.rs. Measured on the first 60 of this sequence: at most
    // 1.9e-4 km/h and 0.10 rpm at the default rtol 7e-5, atol 3e-5 (2.7e-3 km/h and 0.10 rpm
    // at the former 5e-5 / 1e-6 with the final state interpolated; there, at rtol 2e-4, one
    // delivery moved 1.06e-2 km/h).
    let defaults = ImpactSolverParams::default();
    let half = ImpactSolverParams {
        rtol: 0.5 * defaults.rtol,
        atol: 0.5 * defaults.atol,
        ..defaults.clone()
    };
    let (mut worst_v, mut worst_s) = (0.0f64, 0.0f64);
    for (k, d) in spread(30).iter().enumerate() {
        let (a, _) = run(false, &defaults, d);
        let (b, _) = run(false, &half, d);
        let (dv, ds) = differences(&a, &b);
        worst_v = worst_v.max(dv);
        worst_s = worst_s.max(ds);
        assert!(
            dv < 0.01 && ds < 1.0,
            "delivery {k} ({d:?}): halving moves {dv:e} km/h, {ds:e} rpm (0.01, 1)"
        );
    }
    eprintln!("30 spread deliveries: halving moves at most {worst_v:.2e} km/h, {worst_s:.2e} rpm");
}

#[test]
fn default_ball_speed_is_within_1e_3_kmh_and_spin_1_rpm_of_dormand_prince_1e_11_over_30_spread_deliveries(
) {
    // The launch is taken at the contact's end, a terminal event. Since the step across it is
    // redone to end just past the event (ode::accept_with_end_slope), the ball speed is that
    // of a step's end, not of the cubic Hermite interpolant inside a step of up to 20 us: on
    // 60 spread deliveries the largest error fell from 3.0e-3 km/h (free head; rigid club
    // 3.1e-3) to 7.6e-5 at the former default tolerances (5e-5 / 1e-6), and is 3.2e-4
    // (free) and 4.9e-4 km/h (rigid) at the present ones (7e-5 / 3e-5; docs/impact.md).
    let defaults = ImpactSolverParams::default();
    for rigid_club in [false, true] {
        let (mut worst_v, mut worst_s) = (0.0f64, 0.0f64);
        for (k, d) in spread(30).iter().enumerate() {
            let (reference, _) = run(rigid_club, &dp45(1e-11, 1e-13), d);
            let (a, _) = run(rigid_club, &defaults, d);
            let (dv, ds) = differences(&a, &reference);
            worst_v = worst_v.max(dv);
            worst_s = worst_s.max(ds);
            assert!(
                dv < 1e-3 && ds < 1.0,
                "rigid club {rigid_club}, delivery {k} ({d:?}): {dv:e} km/h, {ds:e} rpm off \
                 (limits 1e-3, 1)"
            );
        }
        eprintln!(
            "rigid club {rigid_club}, 30 spread deliveries: at most {worst_v:.2e} km/h, \
             {worst_s:.2e} rpm off Dormand-Prince 1e-11"
        );
    }
}
