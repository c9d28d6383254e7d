//! Explicit Dormand-Prince 5(4) against implicit SDIRK4 and the Rosenbrock-W ROS34PW2
//! (`Method`) on the free-body impact
//! at the default tolerance (rtol 1e-7) and at looser ones (the implicit method is more
//! accurate per tolerance, see docs/integrators.md), and the stiff methods on Robertson's
//! kinetics to t = 40.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use golfsim::ball::BallParams;
use golfsim::club::HeadParams;
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};
use golfsim::ode::{integrate, Method, OdeSystem, SolverOptions};

fn model(method: Method, rtol: f64) -> FreeBodyImpact {
    let impact = ImpactParams {
        solver: ImpactSolverParams {
            rtol,
            atol: 1e-2 * rtol,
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

fn impact(c: &mut Criterion) {
    let d = Delivery::default();
    let mut group = c.benchmark_group("ode/impact");
    group.sample_size(20);
    for (method, name) in [
        (Method::DormandPrince45, "dormand_prince45"),
        (Method::Sdirk4, "sdirk4"),
    ] {
        for rtol in [1e-7, 1e-5, 1e-4] {
            let m = model(method, rtol);
            let stats = m
                .simulate(&d, "d", ImpactRecording::OutcomesOnly)
                .unwrap()
                .stats;
            println!("{name} rtol {rtol:e}: {stats:?}");
            group.bench_function(format!("{name}_rtol_{rtol:e}"), |b| {
                b.iter(|| {
                    m.simulate(black_box(&d), "d", ImpactRecording::OutcomesOnly)
                        .unwrap()
                        .launch
                })
            });
        }
    }
    // The Rosenbrock-W method with the impact's structured (rank-3 contact) solver, at the
    // tolerances where it meets the convergence criterion (docs/integrators.md).
    for (rtol, atol) in [(1e-5, 1e-5), (2e-5, 2e-5)] {
        let m = model(Method::Ros34pw2, rtol).with_solver(ImpactSolverParams {
            rtol,
            atol,
            method: Method::Ros34pw2,
            ..ImpactSolverParams::default()
        });
        let stats = m
            .simulate(&d, "d", ImpactRecording::OutcomesOnly)
            .unwrap()
            .stats;
        println!("ros34pw2 rtol {rtol:e} atol {atol:e}: {stats:?}");
        group.bench_function(format!("ros34pw2_rtol_{rtol:e}_atol_{atol:e}"), |b| {
            b.iter(|| {
                m.simulate(black_box(&d), "d", ImpactRecording::OutcomesOnly)
                    .unwrap()
                    .launch
            })
        });
    }
    group.finish();
}

struct Robertson;
impl OdeSystem for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        let a = 0.04 * y[0];
        let b = 1e4 * y[1] * y[2];
        let c = 3e7 * y[1] * y[1];
        d[0] = -a + b;
        d[1] = a - b - c;
        d[2] = c;
    }
}

fn robertson(c: &mut Criterion) {
    let options = SolverOptions {
        rtol: 1e-6,
        atol: 1e-12,
        method: Method::Sdirk4,
        ..Default::default()
    };
    c.bench_function("ode/robertson_to_40_sdirk4_rtol_1e-6", |b| {
        b.iter(|| {
            integrate(
                &mut Robertson,
                0.0,
                black_box(&[1.0, 0.0, 0.0]),
                40.0,
                &options,
            )
            .unwrap()
            .y[0]
        })
    });
}

fn robertson_ros34pw2(c: &mut Criterion) {
    let options = SolverOptions {
        rtol: 1e-6,
        atol: 1e-12,
        method: Method::Ros34pw2,
        ..Default::default()
    };
    c.bench_function("ode/robertson_to_40_ros34pw2_rtol_1e-6", |b| {
        b.iter(|| {
            integrate(
                &mut Robertson,
                0.0,
                black_box(&[1.0, 0.0, 0.0]),
                40.0,
                &options,
            )
            .unwrap()
            .y[0]
        })
    });
}

criterion_group!(benches, impact, robertson, robertson_ros34pw2);
criterion_main!(benches);
