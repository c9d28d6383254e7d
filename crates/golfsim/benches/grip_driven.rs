//! Grip-driven swing benchmarks (docs/shaft.md): the shipped one-second grip motion
//! (`models/grip_swing_example.csv`, the stored optimised swing's grip, 1.008 s) driving the
//! default club, settle + integrate + 2 ms history + extremes + delivery, with `u0111`
//! (target at most 5 ms median) and the default count `u0333`, at the default options
//! (rtol 1e-4, converged: docs/shaft.md, "Tolerance"), and
//! `u0111` on the analytic half-speed swing (0.42 s).

use std::sync::Arc;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::{Clubhead, HeadParams};
use golfsim::shaft::grip_driven::{GripDrivenClub, GripDrivenOptions, SwingLikeGrip};
use golfsim::shaft::grip_kinematics::{GripKinematics, KinematicsRules};
use golfsim::shaft::{RitzCounts, ShaftParams};

fn assembly(counts: RitzCounts) -> ClubAssembly {
    let head = Clubhead::new(&HeadParams::default(), "club.head").unwrap();
    let shaft = ShaftParams::default().compile().unwrap();
    ClubAssembly::new(&head, &shaft, 0.050, ShaftModel::ritz(counts)).unwrap()
}

fn grip_driven(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/grip_swing_example.csv"
    );
    let (k, _) = GripKinematics::from_csv_path(path.as_ref(), &KinematicsRules::default()).unwrap();
    let opts = GripDrivenOptions::default();
    let mut group = c.benchmark_group("grip_driven");
    group.sample_size(10);
    for (name, counts) in [
        ("example_swing_u0111", RitzCounts::REFERENCE_U0111),
        ("example_swing_u0333", RitzCounts::DEFAULT),
    ] {
        let club = GripDrivenClub::new(&assembly(counts), &k, opts.gravity_mps2).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| club.simulate(black_box(&opts)).unwrap().delivery)
        });
    }
    let m = SwingLikeGrip::half_speed();
    let club = GripDrivenClub::with_trajectory(
        &assembly(RitzCounts::REFERENCE_U0111),
        Arc::new(m),
        (0.0, m.duration_s + 0.02),
        opts.gravity_mps2,
    )
    .unwrap();
    group.bench_function("half_speed_analytic_u0111", |b| {
        b.iter(|| club.simulate(black_box(&opts)).unwrap().delivery)
    });
    group.finish();
}

criterion_group!(benches, grip_driven);
criterion_main!(benches);
