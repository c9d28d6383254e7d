//! The transition of the shipped flexible-club swing (`models/flexible_u0333.toml`): the
//! velocity of the head CG as carried by the grip (the undeflected club), in the grip frame
//! `(X_G, Y_G, Z_G)`, and the head CG relative to the grip in that frame, every 10 ms from
//! 0.60 to 0.90 s. Shows along which grip axis the club moves while the shaft's peak "droop"
//! (along `Y_G`) builds up (docs/drive.md, "The optimised flexible-club swing").
//!
//! `cargo run --release --example flex_transition` (from the repository root)
use golfsim::drive::{DriveModel, PhaseTimes};
use golfsim::params::Scenario;

fn main() {
    let s = Scenario::load("models/flexible_u0333.toml".as_ref())
        .expect("models/flexible_u0333.toml (run from the repository root)");
    let timings = s.swing.timings.expect("stored timings");
    let model = DriveModel::new(&s).expect("model");
    let run = model
        .run(&timings, &mut PhaseTimes::default())
        .expect("run");
    let g = &run.golfer;
    let mb = &g.multibody;
    let (mut state, mut scratch) = (mb.state(), mb.scratch());
    let mut y = vec![0.0; mb.nq() + mb.nv()];
    println!("t [s]  carried head CG velocity in G [m/s]  |v|  head CG - grip in G [m]");
    for k in 0..=30 {
        let t = 0.60 + k as f64 * 0.01;
        if t > run.swing.solution.t {
            break;
        }
        run.swing.state_at(g, t, &mut state, &mut y);
        let c = g.club_kinematics(&state, &mut scratch);
        let v = c.R_WG.transpose() * c.carried_head_cg_velocity_W;
        let d = c.R_WG.transpose() * (c.head_cg_W - c.grip_W);
        println!(
            "{t:.3}  ({:+6.2}, {:+6.2}, {:+6.2})  {:5.2}  ({:+.3}, {:+.3}, {:+.3})",
            v.x,
            v.y,
            v.z,
            v.norm(),
            d.x,
            d.y,
            d.z
        );
    }
}
