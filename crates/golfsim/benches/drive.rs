//! One complete drive evaluation on one core (target at most 20 ms median,
//! 06-drive-and-optimization.md / issue 6): the default scenario with a feasible fixture
//! swing (tests/drive.rs), with the attached full-club strike (the default) and with the
//! free-body strike; and the phases alone: the golfer model and address, the swing, and the
//! breakdown of a complete evaluation (swing, placement, impacts, flights) from
//! `DriveModel::evaluate_profiled`, printed on stderr.

use std::time::Duration;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use golfsim::drive::{DriveModel, PhaseTimes, StrikeModel};
use golfsim::golfer::model::GolferModel;
use golfsim::golfer::SwingTimings;
use golfsim::params::Scenario;

const FIXTURE: [f64; 13] = [
    0.48030305973631443,
    0.508256931631957,
    0.5266987366703559,
    0.73902008605343,
    0.29433908580503576,
    0.17744391365460332,
    0.4880165461143388,
    0.8638281207911389,
    0.925990116171284,
    0.9376606877508069,
    0.9034752821844261,
    0.7606832340981015,
    0.9775447110020967,
];

fn model(strike: StrikeModel) -> DriveModel {
    let mut s = Scenario::default();
    s.drive.strike = strike;
    DriveModel::new(&s).unwrap()
}

fn breakdown(name: &str, m: &DriveModel, t: &SwingTimings) {
    // Warm up (caches, allocator) before the measured runs.
    for _ in 0..3 {
        black_box(m.evaluate_profiled(t).0.is_ok());
    }
    let n = 30;
    let mut sum = PhaseTimes::default();
    for _ in 0..n {
        let (r, p) = m.evaluate_profiled(t);
        let o = r.expect("feasible fixture");
        black_box(o.flight.carry_m);
        sum.setup += p.setup;
        sum.swing += p.swing;
        sum.placement += p.placement;
        sum.impacts += p.impacts;
        sum.flights += p.flights;
    }
    let ms = |d: Duration| d.as_secs_f64() * 1e3 / n as f64;
    eprintln!(
        "{name}: mean of {n}: setup {:.2} ms, swing {:.2} ms, placement {:.2} ms, impacts {:.2} ms, flights {:.2} ms",
        ms(sum.setup),
        ms(sum.swing),
        ms(sum.placement),
        ms(sum.impacts),
        ms(sum.flights)
    );
}

fn drive(c: &mut Criterion) {
    let t = SwingTimings::from_vector(&FIXTURE);
    let attached = model(StrikeModel::Attached);
    let free = model(StrikeModel::FreeBody);
    breakdown("attached strike", &attached, &t);
    breakdown("free-body strike", &free, &t);
    let mut group = c.benchmark_group("drive");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(8));
    group.bench_function("complete_drive_attached_strike", |b| {
        b.iter(|| attached.evaluate(black_box(&t)).unwrap().flight.carry_m)
    });
    group.bench_function("complete_drive_free_body_strike", |b| {
        b.iter(|| free.evaluate(black_box(&t)).unwrap().flight.carry_m)
    });
    let s = Scenario::default();
    group.bench_function("golfer_model_and_address", |b| {
        b.iter(|| {
            let g = GolferModel::new(&s.golfer, &s.club, black_box(t.h_p)).unwrap();
            g.solve_address().unwrap().iterations
        })
    });
    group.bench_function("reference_swing_discarded", |b| {
        let r = SwingTimings::default();
        b.iter(|| attached.evaluate(black_box(&r)).is_err())
    });
    group.finish();
}

criterion_group!(benches, drive);
criterion_main!(benches);
