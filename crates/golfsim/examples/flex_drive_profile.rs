//! Phase times of one drive of the stored best swing with each shaft model.
//!
//! `cargo run --release --example flex_drive_profile -- [rigid|ritz|chain] [uABCD]`
use golfsim::drive::{DriveModel, PhaseTimes};
use golfsim::impact::full_club::FullClubShaft;
use golfsim::params::Scenario;
use golfsim::shaft::RitzCounts;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let stored = Scenario::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/best_swing.toml").as_ref(),
    )
    .expect("best swing");
    let timings = stored.swing.timings.expect("timings");
    let mut scenario = Scenario::default();
    scenario.drive.shaft = match args.get(1).map(String::as_str) {
        Some("chain") => FullClubShaft::Chain,
        Some("rigid") => FullClubShaft::Rigid,
        _ => FullClubShaft::Ritz,
    };
    if let Some(c) = args.get(2) {
        scenario.club.shaft.coordinates = RitzCounts::parse(c).expect("uABCD");
    }
    // SWING_METHOD=auto|dormand_prince45|sdirk4|ros34pw2 overrides drive.swing_method.
    if let Ok(m) = std::env::var("SWING_METHOD") {
        scenario.drive.swing_method =
            serde_json::from_value(serde_json::Value::String(m)).expect("swing method");
    }
    let model = DriveModel::new(&scenario).expect("model");
    let mut times = PhaseTimes::default();
    let run = model.run(&timings, &mut times).expect("run");
    let st = run.swing.solution.stats;
    println!("{times:?}");
    println!("swing stats {st:?}");
    match &run.result {
        Ok(o) => println!(
            "carry {:.2} m, club {:.2} m/s, {} candidates",
            o.flight.carry_m,
            o.delivery.club_speed_mps,
            o.candidates.len()
        ),
        Err(d) => println!("discarded: {d}"),
    }
}
