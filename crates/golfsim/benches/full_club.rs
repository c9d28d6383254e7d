//! Full-club impact benchmarks (issue 5, target at most 1 ms median): one impact from the
//! default delivery, loaded grip, default tolerance (rtol 1e-7), with the default Ritz shaft
//! of the full-club impact (u0666, Legendre), the swing's u0333, the reference u0111 and a
//! rigid shaft (the engine's cost without elastic coordinates); u0666 and u0333 also with the
//! implicit SDIRK4 (the overdamped high torsion modes are stiffer than the contact).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use golfsim::ball::BallParams;
use golfsim::club::ClubParams;
use golfsim::impact::full_club::{FullClubImpact, FullClubShaft};
use golfsim::impact::{Delivery, ImpactParams, ImpactRecording, ImpactSolverParams};
use golfsim::ode::Method;
use golfsim::shaft::RitzCounts;

fn model(shaft: FullClubShaft, counts: RitzCounts, method: Method) -> FullClubImpact {
    let mut impact = ImpactParams::default();
    impact.solver.method = method;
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
    let (dp5, sdirk) = (Method::DormandPrince45, Method::Sdirk4);
    for (name, shaft, counts, method) in [
        (
            "ritz_u0666_default",
            FullClubShaft::Ritz,
            RitzCounts::uniform(6),
            dp5,
        ),
        (
            "ritz_u0666_sdirk4",
            FullClubShaft::Ritz,
            RitzCounts::uniform(6),
            sdirk,
        ),
        ("ritz_u0333", FullClubShaft::Ritz, RitzCounts::DEFAULT, dp5),
        (
            "ritz_u0333_sdirk4",
            FullClubShaft::Ritz,
            RitzCounts::DEFAULT,
            sdirk,
        ),
        (
            "ritz_u0111",
            FullClubShaft::Ritz,
            RitzCounts::REFERENCE_U0111,
            dp5,
        ),
        (
            "rigid_shaft",
            FullClubShaft::Rigid,
            RitzCounts::DEFAULT,
            dp5,
        ),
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
    let mut m = model(FullClubShaft::Rigid, RitzCounts::DEFAULT, dp5);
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
