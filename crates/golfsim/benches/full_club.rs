//! Full-club impact benchmarks (issue 5, target at most 1 ms median): one impact from the
//! default delivery, loaded grip, with the default Ritz shaft of the full-club impact (u0666,
//! Legendre), the swing's u0333, the reference u0111 and a rigid shaft (the engine's cost
//! without elastic coordinates). Every shaft at its default integration (the exponential
//! method `exp_rk4`, rtol 7e-5, atol 3e-5 since 2026-12-25, 5e-5 and 1e-6 before; with a
//! flexible shaft its linear part holds the shaft's stiff elastic modes besides the
//! contact), the flexible ones also with the
//! Rosenbrock-W ROS34PW2 (the shaft's elastic damping in `W`, rtol = atol = 1e-5: their
//! default from 2026-12-15 to 2026-12-25) and, for comparison, with Dormand-Prince and SDIRK4
//! at Dormand-Prince's converged tolerance (rtol 1e-6, atol 1e-8; Dormand-Prince was the
//! default of the flexible shafts until 2026-12-15 and of the rigid models until the
//! exponential method).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use golfsim::ball::BallParams;
use golfsim::club::ClubParams;
use golfsim::impact::full_club::{FullClubImpact, FullClubShaft};
use golfsim::impact::{Delivery, ImpactParams, ImpactRecording, ImpactSolverParams};
use golfsim::ode::Method;
use golfsim::shaft::RitzCounts;

fn model(shaft: FullClubShaft, counts: RitzCounts, method: Option<Method>) -> FullClubImpact {
    let mut impact = ImpactParams::default();
    if method == Some(Method::Ros34pw2) {
        // The flexible shafts' former default.
        impact.solver.flexible_method = Method::Ros34pw2;
        impact.solver.flexible_rtol = 1e-5;
        impact.solver.flexible_atol = 1e-5;
    } else if let Some(method) = method {
        // Any host: the method at Dormand-Prince's converged tolerances.
        impact.solver.method = method;
        impact.solver.rtol = 1e-6;
        impact.solver.atol = 1e-8;
        impact.solver.flexible_method = method;
        impact.solver.flexible_rtol = 1e-6;
        impact.solver.flexible_atol = 1e-8;
    }
    impact.full_club.shaft = shaft;
    impact.full_club.ritz_coordinates = counts;
    FullClubImpact::new(
        &ClubParams::default(),
        &BallParams::default(),
        &impact,
        9.81,
    )
    .unwrap()
}

fn full_club(c: &mut Criterion) {
    let d = Delivery::default();
    let mut group = c.benchmark_group("full_club_impact");
    group.sample_size(10);
    let (dp5, sdirk, ros) = (
        Some(Method::DormandPrince45),
        Some(Method::Sdirk4),
        Some(Method::Ros34pw2),
    );
    let (ritz, u6, u3, u1) = (
        FullClubShaft::Ritz,
        RitzCounts::uniform(6),
        RitzCounts::DEFAULT,
        RitzCounts::REFERENCE_U0111,
    );
    for (name, shaft, counts, method) in [
        ("ritz_u0666_default", ritz, u6, None),
        ("ritz_u0666_ros34pw2", ritz, u6, ros),
        ("ritz_u0666_dormand_prince", ritz, u6, dp5),
        ("ritz_u0666_sdirk4", ritz, u6, sdirk),
        ("ritz_u0333_default", ritz, u3, None),
        ("ritz_u0333_ros34pw2", ritz, u3, ros),
        ("ritz_u0333_dormand_prince", ritz, u3, dp5),
        ("ritz_u0111_default", ritz, u1, None),
        ("ritz_u0111_ros34pw2", ritz, u1, ros),
        ("rigid_shaft", FullClubShaft::Rigid, u3, None),
        ("rigid_shaft_dormand_prince", FullClubShaft::Rigid, u3, dp5),
    ] {
        let m = model(shaft, counts, method);
        group.bench_function(name, |b| {
            b.iter(|| {
                m.simulate(black_box(&d), "d", ImpactRecording::OutcomesOnly)
                    .unwrap()
                    .attached
                    .outcome
                    .launch
            })
        });
    }
    // The rigid shaft with the Rosenbrock-W method and the contact's structured solver, at
    // its operating point on the free-body impact (docs/integrators.md).
    let mut m = model(FullClubShaft::Rigid, RitzCounts::DEFAULT, None);
    m = m.with_solver(ImpactSolverParams {
        rtol: 1e-5,
        atol: 1e-5,
        method: Method::Ros34pw2,
        ..ImpactSolverParams::default()
    });
    group.bench_function("rigid_shaft_ros34pw2_rtol_1e-5_atol_1e-5", |b| {
        b.iter(|| {
            m.simulate(black_box(&d), "d", ImpactRecording::OutcomesOnly)
                .unwrap()
                .attached
                .outcome
                .launch
        })
    });
    group.finish();
}

criterion_group!(benches, full_club);
criterion_main!(benches);
