//! Ball-flight benchmarks: one carry with the default model at the default tolerance
//! (converged to 1 mm; target at most 10 us median) and batch throughput on all cores.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use golfsim::ball::BallParams;
use golfsim::flight::batch::{fly_all, LaunchRow};
use golfsim::flight::{EnvironmentParams, FlightModel, FlightParams, Launch, Sampling};
use golfsim::parallel::BatchControl;
use golfsim::units::MPS_PER_MPH;

fn model() -> FlightModel {
    FlightModel::new(
        &EnvironmentParams::default(),
        &BallParams::default(),
        &FlightParams::default(),
    )
    .unwrap()
}

fn one_carry(c: &mut Criterion) {
    let model = model();
    let launch = Launch::straight(167.0 * MPS_PER_MPH, 10.9, 2686.0);
    c.bench_function("flight/one_carry_default_model", |b| {
        b.iter(|| {
            model
                .fly_launch(black_box(&launch), Sampling::OutcomesOnly)
                .unwrap()
                .carry_m
        })
    });
    c.bench_function("flight/one_carry_with_trajectory", |b| {
        b.iter(|| {
            model
                .fly_launch(black_box(&launch), Sampling::Trajectory)
                .unwrap()
                .carry_m
        })
    });
}

fn batch(c: &mut Criterion) {
    let model = model();
    let rows: Vec<LaunchRow> = (0..1000)
        .map(|i| {
            let f = i as f64 / 1000.0;
            LaunchRow {
                line: i + 2,
                id: None,
                launch: Ok((
                    Launch {
                        sidespin_rpm: -800.0 + 1600.0 * f,
                        ..Launch::straight(55.0 + 25.0 * f, 8.0 + 8.0 * f, 2000.0 + 2000.0 * f)
                    },
                    None,
                )),
            }
        })
        .collect();
    let mut group = c.benchmark_group("flight/batch");
    group.throughput(Throughput::Elements(rows.len() as u64));
    group.bench_function("1000_launches_all_cores", |b| {
        b.iter(|| fly_all(&model, rows.clone(), BatchControl::silent()).map_or(0, |r| r.len()))
    });
    group.finish();
}

criterion_group!(benches, one_carry, batch);
criterion_main!(benches);
