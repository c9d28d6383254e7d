//! Where does the Ritz beam's and the segment chain's head twist differ (docs/shaft.md,
//! "Ritz beam against the segment chain", issue 5)? Both models on the same grip motions:
//! the half-speed swing-like motion (with and without the grip's roll), grip shakes that bend
//! the shaft in one plane (translation along `X_G` or `Y_G`, gravity off), the two together,
//! and a pure twist of the grip about `Z_G`. For each, the head's twist by the swing-twist
//! decomposition ([`GripDrivenSample::twist_rad`]) and the elastic torsion coordinate
//! ([`GripDrivenClub::elastic_twist_rad`]), and the Ritz bend-twist term
//! ([`GripDrivenClub::bend_twist_coupling_rad`]) that was missing from its section rotation
//! before (the cause of the old gap, docs/shaft.md).
//!
//! `cargo run -p golfsim --profile test --example grip_twist_study`
use std::f64::consts::PI;
use std::sync::Arc;

use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::{Clubhead, HeadParams};
use golfsim::multibody::{PoseSample, PoseTrajectory};
use golfsim::shaft::grip_driven::{GripDrivenClub, GripDrivenOptions, SwingLikeGrip};
use golfsim::shaft::{RitzCounts, ShaftParams};
use nalgebra::{Rotation3, Unit, Vector3};

/// A smooth out-and-back grip motion `A sin^4(pi t / T)` (at rest with zero acceleration at
/// both ends): a translation of the grip along `axis` (in `G`) or a rotation about it.
#[derive(Clone, Copy, Debug)]
struct Shake {
    duration_s: f64,
    /// Translation amplitudes along `X_G`, `Y_G` [m].
    translate_m: [f64; 2],
    /// Rotation amplitude about `Z_G` [rad].
    rotate_rad: f64,
}

impl Shake {
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        if t <= 0.0 || t >= self.duration_s {
            return (0.0, 0.0, 0.0);
        }
        let k = PI / self.duration_s;
        let (s, c) = (k * t).sin_cos();
        (
            s.powi(4),
            4.0 * k * s.powi(3) * c,
            k * k * (12.0 * s * s * c * c - 4.0 * s.powi(4)),
        )
    }
}

impl PoseTrajectory for Shake {
    fn sample(&self, t_s: f64) -> PoseSample {
        let (g, dg, ddg) = self.profile(t_s);
        let d = Vector3::new(self.translate_m[0], self.translate_m[1], 0.0);
        let z = Vector3::z();
        PoseSample {
            position_m: Vector3::new(0.0, 0.0, 1.5) + d * g,
            velocity_mps: d * dg,
            acceleration_mps2: d * ddg,
            rotation: *Rotation3::from_axis_angle(&Unit::new_unchecked(z), self.rotate_rad * g)
                .matrix(),
            angular_velocity_radps: z * self.rotate_rad * dg,
            angular_acceleration_radps2: z * self.rotate_rad * ddg,
        }
    }
}

/// Per sample: lead, droop, swing-twist, elastic twist, and for the Ritz beam
/// `I = int_0^L w' v'' ds` (the torsion curvature `phi' + w' v''` of its section rotation
/// `R_e3(v') R_e2(-w') R_e1(phi)` less the `phi'` its strain energy sees; 0 for the chain).
fn run(traj: Arc<dyn PoseTrajectory>, end_s: f64, g: f64, model: ShaftModel) -> Vec<[f64; 5]> {
    let head = Clubhead::new(&HeadParams::default(), "club.head").unwrap();
    let shaft = ShaftParams::default().compile().unwrap();
    let a = ClubAssembly::new(&head, &shaft, 0.050, model).unwrap();
    let club = GripDrivenClub::with_trajectory(&a, traj, (0.0, end_s), [0.0, 0.0, g]).unwrap();
    let opts = GripDrivenOptions {
        rtol: 1e-7,
        atol: 1e-9,
        ..Default::default()
    };
    let (sol, _, _) = club.integrate(&opts, &|_| {}).unwrap();
    let mut scratch = club.model().scratch();
    let mut y = vec![0.0; club.model().nq() + club.model().nv()];
    let n = 400;
    (0..=n)
        .map(|k| {
            let st = club
                .state_at(&sol, end_s * k as f64 / n as f64, &mut y)
                .unwrap();
            let s = club.sample(&st, &mut scratch).unwrap();
            [
                s.lead_m,
                s.droop_m,
                s.twist_rad,
                club.elastic_twist_rad(&st),
                club.bend_twist_coupling_rad(&st),
            ]
        })
        .collect()
}

fn peak(r: &[[f64; 5]], i: usize) -> f64 {
    r.iter().map(|x| x[i].abs()).fold(0.0, f64::max)
}

fn maxdiff(a: &[[f64; 5]], b: &[[f64; 5]], f: impl Fn(&[f64; 5]) -> f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (f(x) - f(y)).abs())
        .fold(0.0, f64::max)
}

/// Largest `|swing-twist - elastic twist|` over the history [rad].
fn geometric(r: &[[f64; 5]]) -> f64 {
    r.iter().map(|x| (x[2] - x[3]).abs()).fold(0.0, f64::max)
}

fn main() {
    let half = SwingLikeGrip::half_speed();
    let planar = SwingLikeGrip {
        roll_rad: 0.0,
        ..half
    };
    let shake = |tx: f64, ty: f64, rz: f64| Shake {
        duration_s: 0.2,
        translate_m: [tx, ty],
        rotate_rad: rz,
    };
    let cases: Vec<(&str, Arc<dyn PoseTrajectory>, f64, f64)> = vec![
        (
            "swing-like half speed",
            Arc::new(half),
            half.duration_s + 0.02,
            -9.81,
        ),
        (
            "swing-like half speed, no roll",
            Arc::new(planar),
            half.duration_s + 0.02,
            -9.81,
        ),
        (
            "shake along X_G (lead plane), g = 0",
            Arc::new(shake(0.1, 0.0, 0.0)),
            0.3,
            0.0,
        ),
        (
            "shake along Y_G (droop plane), g = 0",
            Arc::new(shake(0.0, 0.1, 0.0)),
            0.3,
            0.0,
        ),
        (
            "shake along X_G + Y_G (both), g = 0",
            Arc::new(shake(0.1, 0.1, 0.0)),
            0.3,
            0.0,
        ),
        (
            "twist about Z_G 30 deg, g = 0",
            Arc::new(shake(0.0, 0.0, 30f64.to_radians())),
            0.3,
            0.0,
        ),
    ];
    let only: Option<usize> = std::env::args().nth(1).and_then(|s| s.parse().ok());
    for (k, (label, traj, end, g)) in cases.into_iter().enumerate() {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        let c = run(traj.clone(), end, g, ShaftModel::chain(20));
        let r = run(traj, end, g, ShaftModel::ritz(RitzCounts::uniform(3)));
        println!(
            "  Ritz peak |I| = |int w' v'' ds| at the hosel {:.3} deg (in its section rotation)",
            peak(&r, 4).to_degrees()
        );
        let tw = peak(&c, 2);
        println!(
            "{label}: chain 20 peaks lead {:.1} mm, droop {:.1} mm, twist {:.3} deg, elastic twist {:.3} deg; Ritz u0333 peaks {:.1} mm, {:.1} mm, {:.3} deg, {:.3} deg",
            1e3 * peak(&c, 0), 1e3 * peak(&c, 1), tw.to_degrees(), peak(&c, 3).to_degrees(),
            1e3 * peak(&r, 0), 1e3 * peak(&r, 1), peak(&r, 2).to_degrees(), peak(&r, 3).to_degrees()
        );
        println!(
            "  max |Ritz - chain| / chain peak: lead {:.2} %, droop {:.2} %, swing-twist {:.2} % (of {:.3} deg), elastic twist {:.2} % (of {:.3} deg)",
            100.0 * maxdiff(&r, &c, |x| x[0]) / peak(&c, 0),
            100.0 * maxdiff(&r, &c, |x| x[1]) / peak(&c, 1),
            100.0 * maxdiff(&r, &c, |x| x[2]) / tw,
            tw.to_degrees(),
            100.0 * maxdiff(&r, &c, |x| x[3]) / peak(&c, 3),
            peak(&c, 3).to_degrees(),
        );
        println!(
            "  geometric part max |swing-twist - elastic|: chain {:.3} deg, Ritz {:.3} deg",
            geometric(&c).to_degrees(),
            geometric(&r).to_degrees()
        );
    }
}
