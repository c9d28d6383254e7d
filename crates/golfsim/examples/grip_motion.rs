//! Writes the example grip-motion file `models/grip_swing_example.csv` from a simulated
//! golfer swing: the default golfer with the default (rigid) club and the stored optimised
//! timings (`models/best_swing.toml`, written by `golfsim optimize`), from address at rest to
//! the head's lowest point in the downswing; the grip point and the grip frame's Y-X-Z Euler
//! angles at every accepted integration step.
//!
//! `cargo run -p golfsim --profile test --example grip_motion [-- OUT.csv]`
use golfsim::club::ClubParams;
use golfsim::golfer::model::GolferModel;
use golfsim::golfer::swing::SwingOptions;
use golfsim::golfer::{GolferParams, GolferTorques};
use golfsim::params::Scenario;
use golfsim::shaft::grip_kinematics::GripKinematics;

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "models/grip_swing_example.csv".into());
    let p = GolferParams::default();
    let stored = Scenario::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/best_swing.toml").as_ref(),
    )
    .expect("models/best_swing.toml");
    let timings = stored.swing.timings.expect("stored timings");
    let model = GolferModel::new(&p, &ClubParams::default(), timings.h_p).expect("golfer model");
    let address = model.solve_address().expect("address");
    let torques = GolferTorques::new(&p, &timings).expect("torques");
    let swing = model
        .simulate_swing(&torques, &address, &SwingOptions::default())
        .expect("swing");
    let k = GripKinematics::from_swing(&swing);
    let (t0, t1) = k.time_span_s();
    let largest_step = k
        .times_s
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0f64, f64::max);
    let stop = format!("{:?}", swing.stop);
    let comment = [
        "Grip kinematics of a simulated swing (golfsim example grip_motion):",
        "default golfer, default rigid club, the stored optimised swing (models/best_swing.toml),",
        "from address at rest to the head CG's lowest point in the downswing; every accepted",
        "step of the integration (rtol 1e-9, steps <= 1 ms). Grip point in the world [m]; grip",
        "frame R_WG = R_Y(rot_y) R_X(rot_x) R_Z(rot_z) [deg]. Format: docs/shaft.md.",
    ];
    let stop_line = format!("swing stop: {stop}");
    let mut lines: Vec<&str> = comment.to_vec();
    lines.push(&stop_line);
    golfsim::output::write_atomic(std::path::Path::new(&out), |w| k.write_csv(w, &lines))
        .expect("write");
    println!(
        "wrote {out}: {} rows, t = {t0:.4} .. {t1:.4} s, largest step {:.2e} s; {stop}",
        k.times_s.len(),
        largest_step
    );
}
