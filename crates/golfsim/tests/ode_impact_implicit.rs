//! The free-body impact with the implicit SDIRK4 method against the explicit Dormand-Prince
//! default: the launch must agree within the convergence criterion of 04-impact.md (ball
//! speed 0.01 km/h, spin 1 rpm), for the default delivery and an off-centre one. The work of
//! both is printed (time per impact is in `benches/ode.rs`).

use golfsim::ball::BallParams;
use golfsim::club::HeadParams;
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};
use golfsim::ode::Method;

#[path = "common/impact_cases.rs"]
mod impact_cases;
use impact_cases::differences;

/// The tolerances at which Dormand-Prince (and SDIRK4) meet the convergence criterion with
/// margin: Dormand-Prince's default before the exponential method `exp_rk4` (docs/impact.md).
const DP45_RTOL: f64 = 1e-6;
const DP45_ATOL: f64 = 1e-8;

fn model(method: Method, rtol: f64, atol: f64) -> FreeBodyImpact {
    let impact = ImpactParams {
        solver: ImpactSolverParams {
            rtol,
            atol,
            method,
            ..ImpactSolverParams::default()
        },
        ..ImpactParams::default()
    };
    FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &impact,
        9.81,
    )
    .unwrap()
}

/// The full club of the default club and ball for `impact`.
fn full_club(impact: &ImpactParams) -> golfsim::impact::full_club::FullClubImpact {
    golfsim::impact::full_club::FullClubImpact::new(
        &golfsim::club::ClubParams::default(),
        &BallParams::default(),
        impact,
        9.81,
    )
    .unwrap()
}

#[test]
fn sdirk4_launch_matches_dormand_prince_within_0_01_kmh_and_1_rpm() {
    let deliveries = [
        ("default", Delivery::default()),
        (
            "toe 15 mm, 50 m/s",
            Delivery {
                club_speed_mps: 50.0,
                impact_heel_toe_mm: 15.0,
                ..Delivery::default()
            },
        ),
    ];
    let explicit = model(Method::DormandPrince45, DP45_RTOL, DP45_ATOL);
    let implicit = model(Method::Sdirk4, DP45_RTOL, DP45_ATOL);
    let reference = model(Method::DormandPrince45, 1e-10, 1e-12);
    for (name, d) in deliveries {
        let r = reference
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        let e = explicit
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        let i = implicit
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        println!("{name}: DP45 rtol 1e-10 {:?}\n  {:?}", r.stats, r.launch);
        println!("{name}: DP45 default {:?}\n  {:?}", e.stats, e.launch);
        println!("{name}: SDIRK4 default {:?}\n  {:?}", i.stats, i.launch);
        let (ds, dw) = differences(&i.launch, &e.launch);
        let (dse, dwe) = differences(&e.launch, &r.launch);
        let (dsi, dwi) = differences(&i.launch, &r.launch);
        println!(
            "{name}: SDIRK4 - DP45 {ds:.2e} km/h {dw:.2e} rpm; DP45 - ref {dse:.2e} km/h \
             {dwe:.2e} rpm; SDIRK4 - ref {dsi:.2e} km/h {dwi:.2e} rpm; contact {:.4e} vs {:.4e} s",
            i.contact_time_s, e.contact_time_s
        );
        assert!(
            ds < 0.01 && dw < 1.0,
            "{name}: SDIRK4 and DP45 launches differ by {ds:e} km/h and {dw:e} rpm \
             (criterion 0.01 km/h, 1 rpm)"
        );
        assert!(
            dsi < 0.01 && dwi < 1.0,
            "{name}: SDIRK4 differs from the DP45 reference at rtol 1e-10 by {dsi:e} km/h and \
             {dwi:e} rpm (criterion 0.01 km/h, 1 rpm)"
        );
    }
}

#[test]
fn sdirk4_impact_converges_under_tolerance_halving_within_0_01_kmh_and_1_rpm() {
    let d = Delivery::default();
    let a = model(Method::Sdirk4, DP45_RTOL, DP45_ATOL)
        .simulate(&d, "d", ImpactRecording::OutcomesOnly)
        .unwrap();
    let b = model(Method::Sdirk4, 0.5 * DP45_RTOL, 0.5 * DP45_ATOL)
        .simulate(&d, "d", ImpactRecording::OutcomesOnly)
        .unwrap();
    let (ds, dw) = differences(&a.launch, &b.launch);
    println!("SDIRK4 halving: {ds:e} km/h {dw:e} rpm");
    assert!(
        ds < 0.01 && dw < 1.0,
        "halving the SDIRK4 tolerance moves the launch by {ds:e} km/h and {dw:e} rpm \
         (criterion 0.01 km/h, 1 rpm)"
    );
}

/// The operating point of the Rosenbrock-W method on the impact (rtol, atol): the loosest
/// measured where it meets the criterion with margin (docs/integrators.md). Its order 3 needs
/// an absolute tolerance looser than DP45's `rtol / 100` (the cover's spin starts at zero and
/// grows like t^3, which the order-2 error estimate resolves only with sub-microsecond steps
/// at atol 1e-7).
const ROS_RTOL: f64 = 1e-5;
const ROS_ATOL: f64 = 1e-5;

#[test]
fn ros34pw2_launch_matches_the_dormand_prince_reference_within_0_01_kmh_and_1_rpm() {
    let deliveries = [
        ("default", Delivery::default()),
        (
            "toe 15 mm, 50 m/s",
            Delivery {
                club_speed_mps: 50.0,
                impact_heel_toe_mm: 15.0,
                ..Delivery::default()
            },
        ),
        (
            "high 10 mm, heel 10 mm, 40 m/s",
            Delivery {
                club_speed_mps: 40.0,
                impact_heel_toe_mm: -10.0,
                impact_vertical_mm: 10.0,
                ..Delivery::default()
            },
        ),
    ];
    let reference = model(Method::DormandPrince45, 1e-10, 1e-12);
    let w = model(Method::Ros34pw2, ROS_RTOL, ROS_ATOL);
    for (name, d) in deliveries {
        let r = reference
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        let o = w.simulate(&d, "d", ImpactRecording::OutcomesOnly).unwrap();
        let (ds, dw) = differences(&o.launch, &r.launch);
        let dt = (o.contact_time_s - r.contact_time_s).abs();
        let df = (o.peak_normal_force_n - r.peak_normal_force_n).abs();
        println!(
            "{name}: ROS34PW2 rtol {ROS_RTOL:e} atol {ROS_ATOL:e} {:?}: - DP45 ref {ds:.2e} km/h \
             {dw:.2e} rpm, contact {dt:.2e} s, peak {df:.2e} N",
            o.stats
        );
        assert!(
            ds < 0.01 && dw < 1.0,
            "{name}: ROS34PW2 differs from the DP45 reference at rtol 1e-10 by {ds:e} km/h and \
             {dw:e} rpm (criterion 0.01 km/h, 1 rpm)"
        );
        assert_eq!(
            o.stats.lu_factorisations, 0,
            "the structured solver needs no LU"
        );
    }
}

#[test]
fn ros34pw2_impact_converges_under_tolerance_halving_within_0_01_kmh_and_1_rpm() {
    for d in [
        Delivery::default(),
        Delivery {
            impact_heel_toe_mm: -20.0,
            ..Delivery::default()
        },
    ] {
        let a = model(Method::Ros34pw2, ROS_RTOL, ROS_ATOL)
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        let b = model(Method::Ros34pw2, 0.5 * ROS_RTOL, 0.5 * ROS_ATOL)
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap();
        let (ds, dw) = differences(&a.launch, &b.launch);
        println!(
            "ROS34PW2 halving (toe {} mm): {ds:e} km/h {dw:e} rpm; {:?} / {:?}",
            d.impact_heel_toe_mm, a.stats, b.stats
        );
        assert!(
            ds < 0.01 && dw < 1.0,
            "halving the ROS34PW2 tolerance moves the launch by {ds:e} km/h and {dw:e} rpm \
             (criterion 0.01 km/h, 1 rpm)"
        );
    }
}

#[test]
fn ros34pw2_rigid_full_club_launch_matches_the_dormand_prince_reference() {
    use golfsim::impact::full_club::{FullClubImpact, FullClubShaft};
    let mut impact = ImpactParams::default();
    impact.full_club.shaft = FullClubShaft::Rigid;
    let base = full_club(&impact);
    let with = |method, rtol, atol| {
        base.with_solver(ImpactSolverParams {
            rtol,
            atol,
            method,
            ..ImpactSolverParams::default()
        })
    };
    let d = Delivery::default();
    let run = |m: FullClubImpact| {
        m.simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap()
            .attached
            .outcome
    };
    let r = run(with(Method::DormandPrince45, 1e-10, 1e-12));
    let e = run(with(Method::DormandPrince45, DP45_RTOL, DP45_ATOL));
    let w = run(with(Method::Ros34pw2, ROS_RTOL, ROS_ATOL));
    let (dse, dwe) = differences(&e.launch, &r.launch);
    let (dsw, dww) = differences(&w.launch, &r.launch);
    println!(
        "rigid full club: DP45 default {:?}: {dse:.2e} km/h {dwe:.2e} rpm; ROS34PW2 {:?}: \
         {dsw:.2e} km/h {dww:.2e} rpm (against DP45 at 1e-10)",
        e.stats, w.stats
    );
    assert!(
        dsw < 0.01 && dww < 1.0,
        "rigid full club: ROS34PW2 differs from the DP45 reference by {dsw:e} km/h and {dww:e} \
         rpm (criterion 0.01 km/h, 1 rpm)"
    );
}

/// The flexible full club's integrations against Dormand-Prince at rtol 1e-8
/// (stability-limited, hence far more accurate than asked): the default
/// (`impact.solver.flexible_*`: `exp_rk4` with the contact and the shaft's stiff elastic modes
/// in its linear part, rtol 7e-5, atol 3e-5; 5e-5 and 1e-6 until 2026-12-25) and the former
/// default (ROS34PW2 with the
/// shaft's elastic damping and the contact in `W`, rtol = atol = 1e-5). Both within
/// 04-impact.md's criterion (0.01 km/h, 1 rpm) and converged (halving the tolerances moves
/// less than the criterion); neither is stability-limited (the overdamped torsion modes of
/// u0666 hold Dormand-Prince at its default tolerance to about ten times more steps: limit a
/// fifth); and the exponential method needs at most three quarters of ROS34PW2's
/// evaluations (measured: 395 against 951 for u0333, 405 against 1,057 for u0666; 529 and
/// 555 at the former tolerances).
#[test]
fn flexible_full_club_exp_rk4_default_and_ros34pw2_match_dp45_within_0p01_kmh_1_rpm_and_the_default_takes_under_three_quarters_of_the_evaluations(
) {
    use golfsim::shaft::RitzCounts;
    let d = Delivery::default();
    for counts in [RitzCounts::DEFAULT, RitzCounts::uniform(6)] {
        let mut impact = ImpactParams::default();
        impact.full_club.ritz_coordinates = counts;
        let base = full_club(&impact);
        let default = ImpactSolverParams::default();
        // The defaults of the rigid and the flexible settings agree since 2026-12-25, so
        // every one of the six is marked with a value of its own: a flexible shaft must take
        // the three flexible_* ones.
        let marked = ImpactSolverParams {
            method: Method::DormandPrince45,
            rtol: 3e-6,
            atol: 4e-8,
            flexible_method: Method::ExpRk4,
            flexible_rtol: 1.25e-5,
            flexible_atol: 2.5e-7,
            ..default.clone()
        };
        assert_eq!(
            base.with_solver(marked).attached().integration(),
            (Method::ExpRk4, 1.25e-5, 2.5e-7),
            "a flexible shaft takes the flexible_* solver settings"
        );
        let run = |solver: ImpactSolverParams| {
            base.with_solver(solver)
                .simulate(&d, "d", ImpactRecording::OutcomesOnly)
                .unwrap()
                .attached
                .outcome
        };
        let with = |method: Method, rtol: f64, atol: f64| ImpactSolverParams {
            flexible_method: method,
            flexible_rtol: rtol,
            flexible_atol: atol,
            ..default.clone()
        };
        let reference = run(with(Method::DormandPrince45, 1e-8, 1e-10));
        let dp45 = (counts == RitzCounts::uniform(6))
            .then(|| run(with(Method::DormandPrince45, DP45_RTOL, DP45_ATOL)));
        let mut evaluations = Vec::new();
        for (name, method, rtol, atol) in [
            (
                "exp_rk4 (default)",
                default.flexible_method,
                default.flexible_rtol,
                default.flexible_atol,
            ),
            ("ROS34PW2", Method::Ros34pw2, 1e-5, 1e-5),
        ] {
            let w = run(with(method, rtol, atol));
            let half = run(with(method, 0.5 * rtol, 0.5 * atol));
            let (ds, dw) = differences(&w.launch, &reference.launch);
            let (dsh, dwh) = differences(&w.launch, &half.launch);
            println!(
                "{counts:?}: {name} {:?}: {ds:.2e} km/h {dw:.2e} rpm from DP45 1e-8 {:?}; \
                 halving moves {dsh:.2e} km/h {dwh:.2e} rpm",
                w.stats, reference.stats
            );
            assert!(
                ds < 0.01 && dw < 1.0,
                "{counts:?}: {name} differs from DP45 at rtol 1e-8 by {ds:e} km/h, {dw:e} rpm \
                 (criterion 0.01 km/h, 1 rpm)"
            );
            assert!(
                dsh < 0.01 && dwh < 1.0,
                "{counts:?}: {name}: halving the tolerances moves {dsh:e} km/h, {dwh:e} rpm \
                 (0.01, 1)"
            );
            if let Some(dp45) = &dp45 {
                assert!(
                    10 * w.stats.accepted_steps < 2 * dp45.stats.accepted_steps,
                    "u0666: {name} {} steps against DP45's {} at its default tolerance: the \
                     method should not be held by the torsion modes (limit a fifth)",
                    w.stats.accepted_steps,
                    dp45.stats.accepted_steps
                );
            }
            evaluations.push(w.stats.rhs_evaluations);
        }
        assert!(
            4 * evaluations[0] < 3 * evaluations[1],
            "{counts:?}: exp_rk4 {} evaluations against ROS34PW2's {} (limit three quarters)",
            evaluations[0],
            evaluations[1]
        );
    }
}
