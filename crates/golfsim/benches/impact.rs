//! Free-body impact benchmarks: one converged impact at the defaults (the exponential method
//! `exp_rk4`, rtol 7e-5, atol 3e-5 since 2026-12-25; target at most 200 us median), the same
//! at the former default tolerances (rtol 5e-5, atol 1e-6), with Dormand-Prince at its
//! converged tolerance (rtol 1e-6, atol 1e-8, the default before the exponential method) and
//! with the Rosenbrock-W method, the cost of one multibody evaluation of the impact model in
//! contact (where the time goes), and batch throughput on all cores.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use golfsim::ball::BallParams;
use golfsim::club::HeadParams;
use golfsim::impact::batch::{simulate_all, DeliveryRow};
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};
use golfsim::multibody::Inputs;
use golfsim::ode::Method;
use golfsim::parallel::BatchControl;

fn model() -> FreeBodyImpact {
    FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &ImpactParams::default(),
        9.81,
    )
    .unwrap()
}

fn one_impact(c: &mut Criterion) {
    let m = model();
    let d = Delivery::default();
    let mut group = c.benchmark_group("impact");
    group.sample_size(20);
    // The default; the former default tolerances of the same method (until 2026-12-25);
    // Dormand-Prince at its converged tolerance (the default before the exponential method);
    // the Rosenbrock-W method with the contact's structured solver at its operating point
    // (rtol = atol = 1e-5: within the convergence criterion, docs/integrators.md).
    let defaults = ImpactSolverParams::default();
    let solver = |method, rtol, atol| ImpactSolverParams {
        method,
        rtol,
        atol,
        ..defaults.clone()
    };
    for (name, params) in [
        ("one_free_body_impact_default_exp_rk4", defaults.clone()),
        (
            "one_free_body_impact_exp_rk4_rtol_5e-5_atol_1e-6",
            solver(Method::ExpRk4, 5e-5, 1e-6),
        ),
        (
            "one_free_body_impact_dormand_prince45_rtol_1e-6",
            solver(Method::DormandPrince45, 1e-6, 1e-8),
        ),
        (
            "one_free_body_impact_ros34pw2_rtol_1e-5_atol_1e-5",
            solver(Method::Ros34pw2, 1e-5, 1e-5),
        ),
    ] {
        let model = m.with_solver(params);
        group.bench_function(name, |b| {
            b.iter(|| {
                model
                    .simulate(black_box(&d), "d", ImpactRecording::OutcomesOnly)
                    .unwrap()
                    .launch
            })
        });
    }
    // One forward-dynamics evaluation (kinematics, both force elements, CRBA, the sparse
    // factorisation) at a state in contact.
    let o = m.simulate(&d, "d", ImpactRecording::History).unwrap();
    let mut state = o.initial_state.clone();
    // Half-way through the contact: move the ball into the face by 3 mm along X (the cover
    // is carried by the core's free joint).
    let mb = m.multibody();
    let qo = mb.bodies()[mb.body_index("core").unwrap()].q_offset;
    state.q[qo] -= 0.003;
    let mut scratch = mb.scratch();
    mb.kinematics(&state, &mut scratch);
    assert!(
        m.contact_element().evaluate(&scratch.kinematics).is_some(),
        "the benchmark state must be in contact"
    );
    group.bench_function("forward_dynamics_in_contact", |b| {
        b.iter(|| {
            mb.forward_dynamics(black_box(&state), &Inputs::default(), &mut scratch)
                .unwrap()[0]
        })
    });
    group.finish();
}

fn batch(c: &mut Criterion) {
    let m = model();
    let rows: Vec<DeliveryRow> = (0..64)
        .map(|i| {
            let f = i as f64 / 64.0;
            DeliveryRow {
                line: i + 2,
                id: None,
                delivery: Ok(Delivery {
                    club_speed_mps: 40.0 + 15.0 * f,
                    impact_heel_toe_mm: -20.0 + 40.0 * f,
                    ..Delivery::default()
                }),
            }
        })
        .collect();
    let mut group = c.benchmark_group("impact/batch");
    group.sample_size(10);
    group.throughput(Throughput::Elements(rows.len() as u64));
    group.bench_function("64_deliveries_all_cores", |b| {
        b.iter(|| {
            simulate_all(&m, None, rows.clone(), BatchControl::silent()).map_or(0, |r| r.len())
        })
    });
    group.finish();
}

criterion_group!(benches, one_impact, batch);
criterion_main!(benches);
