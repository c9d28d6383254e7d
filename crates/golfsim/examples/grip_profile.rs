//! One grip-driven swing of the shipped example grip motion with the default club and a
//! chosen Ritz count, repeated: solver statistics and wall time per swing (for callgrind and
//! quick comparisons; the criterion numbers are in `benches/grip_driven.rs`). For callgrind,
//! build it portable, as `examples/impact_profile.rs` says.
//!
//! `RTOL=1e-4 SAMPLE_DT=2e-3 METHOD=dp45|sdirk4|ros34pw2 cargo run --release --example grip_profile -- [uABCD] [repeats]`
use std::time::Instant;

use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::{Clubhead, HeadParams};
use golfsim::shaft::grip_driven::{GripDrivenClub, GripDrivenOptions};
use golfsim::shaft::grip_kinematics::{GripKinematics, KinematicsRules};
use golfsim::shaft::{RitzCounts, ShaftParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let counts = args.get(1).map_or(RitzCounts::REFERENCE_U0111, |c| {
        RitzCounts::parse(c).expect("uABCD")
    });
    let repeats: usize = args.get(2).map_or(5, |s| s.parse().expect("repeats"));
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/grip_swing_example.csv"
    );
    let (k, _) = GripKinematics::from_csv_path(path.as_ref(), &KinematicsRules::default())
        .expect("example grip motion");
    let head = Clubhead::new(&HeadParams::default(), "club.head").expect("head");
    let shaft = ShaftParams::default().compile().expect("shaft");
    let assembly =
        ClubAssembly::new(&head, &shaft, 0.050, ShaftModel::ritz(counts)).expect("assembly");
    let mut opts = GripDrivenOptions::default();
    if let Ok(r) = std::env::var("RTOL") {
        opts.rtol = r.parse().expect("RTOL");
    }
    if let Ok(m) = std::env::var("METHOD") {
        opts.method = match m.as_str() {
            "dp45" => golfsim::ode::MethodChoice::DormandPrince45,
            "sdirk4" => golfsim::ode::MethodChoice::Sdirk4,
            "ros34pw2" => golfsim::ode::MethodChoice::Ros34pw2,
            other => panic!("METHOD = {other}: dp45, sdirk4 or ros34pw2"),
        };
    }
    if let Ok(r) = std::env::var("SAMPLE_DT") {
        opts.sample_dt_s = r.parse().expect("SAMPLE_DT");
    }
    let club = GripDrivenClub::new(&assembly, &k, opts.gravity_mps2).expect("club");
    for _ in 0..repeats {
        let start = Instant::now();
        let run = club.simulate(&opts).expect("swing");
        println!(
            "{:.2} ms, {:?}, club speed {:.4} m/s",
            start.elapsed().as_secs_f64() * 1e3,
            run.stats,
            run.delivery.club_speed_mps
        );
    }
}
