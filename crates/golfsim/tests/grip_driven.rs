//! Grip-driven swings (03-club.md, "By grip kinematics"): the round trip through a sampled
//! CSV, Ritz beam against the segment chain, energy balance with damping off, settling, the
//! shipped example file, and bad input.

use std::sync::Arc;

use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::{Clubhead, HeadParams};
use golfsim::multibody::PoseTrajectory;
use golfsim::shaft::grip_driven::{
    DeliveryAt, GripDrivenClub, GripDrivenOptions, GripDrivenRun, GripDrivenSample, SwingLikeGrip,
};
use golfsim::shaft::grip_kinematics::{GripKinematics, KinematicsRules};
use golfsim::shaft::{Profile, RitzCounts, ShaftParams};

const GRIP_POINT_M: f64 = 0.050;
const G: [f64; 3] = [0.0, 0.0, -9.81];

fn assembly(shaft: &ShaftParams, model: ShaftModel) -> ClubAssembly {
    let head = Clubhead::new(&HeadParams::default(), "club.head").unwrap();
    ClubAssembly::new(&head, &shaft.compile().unwrap(), GRIP_POINT_M, model).unwrap()
}

/// The analytic swing and its time span: 0.3 s downswing and 20 ms beyond.
fn swing() -> (SwingLikeGrip, (f64, f64)) {
    (SwingLikeGrip::default(), (0.0, 0.32))
}

fn options(rtol: f64, dt: f64) -> GripDrivenOptions {
    GripDrivenOptions {
        rtol,
        atol: rtol * 1e-2,
        sample_dt_s: dt,
        ..Default::default()
    }
}

fn run_trajectory(a: &ClubAssembly, rtol: f64) -> GripDrivenRun {
    let (m, span) = swing();
    GripDrivenClub::with_trajectory(a, Arc::new(m), span, G)
        .unwrap()
        .simulate(&options(rtol, 1e-3))
        .unwrap()
}

/// The shipped example grip motion (models/grip_swing_example.csv) and its warnings.
fn example_file() -> (GripKinematics, Vec<String>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/grip_swing_example.csv"
    );
    GripKinematics::from_csv_path(path.as_ref(), &KinematicsRules::default()).unwrap()
}

/// Samples the analytic motion every `h`, writes it as CSV text, reads it back.
fn through_csv(h: f64) -> GripKinematics {
    let (m, (t0, t1)) = swing();
    let k = GripKinematics::from_trajectory(&m, t0, t1, h);
    let mut buf = Vec::new();
    k.write_csv(&mut buf, &["analytic swing"]).unwrap();
    GripKinematics::from_csv_reader(buf.as_slice(), "swing.csv", &KinematicsRules::default())
        .unwrap()
        .0
}

/// Largest difference of lead, droop (m) and twist (rad) histories, and the peaks of `a`.
fn max_difference(a: &GripDrivenRun, b: &GripDrivenRun) -> ([f64; 3], [f64; 3]) {
    assert_eq!(a.samples.len(), b.samples.len());
    let mut d = [0.0f64; 3];
    let mut p = [0.0f64; 3];
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert!((x.t_s - y.t_s).abs() < 1e-12);
        let (u, v) = (
            [x.lead_m, x.droop_m, x.twist_rad],
            [y.lead_m, y.droop_m, y.twist_rad],
        );
        for k in 0..3 {
            d[k] = d[k].max((u[k] - v[k]).abs());
            p[k] = p[k].max(u[k].abs());
        }
    }
    (d, p)
}

#[test]
fn csv_spline_of_the_analytic_motion_matches_its_pose_and_rates() {
    // Natural cubic splines: interior position error ~ h^4 f''''/384, velocity ~ h^3,
    // acceleration ~ h^2 f''''/12. With h = 1 ms on a 0.3 s motion these are tiny; checked at
    // mid-knots away from the natural end conditions.
    let (m, _) = swing();
    let spline = through_csv(1e-3).spline().unwrap();
    let mut worst = [0.0f64; 4];
    for k in 20..280 {
        let t = (k as f64 + 0.5) * 1e-3;
        let (a, b) = (m.sample(t), spline.sample(t));
        worst[0] = worst[0].max((a.position_m - b.position_m).norm());
        worst[1] = worst[1].max((a.rotation - b.rotation).norm());
        worst[2] = worst[2].max((a.acceleration_mps2 - b.acceleration_mps2).norm());
        worst[3] =
            worst[3].max((a.angular_acceleration_radps2 - b.angular_acceleration_radps2).norm());
    }
    // Rotation: angular rates ~30 rad/s, so f ~ 30^4 and h^4 f/384 ~ 2e-9.
    assert!(worst[0] < 1e-9 && worst[1] < 1e-8, "pose error {worst:?}");
    // Accelerations reach ~600 m/s^2 and ~2000 rad/s^2.
    assert!(
        worst[2] < 0.5 && worst[3] < 2.0,
        "acceleration error {worst:?}"
    );
}

#[test]
fn round_trip_through_the_csv_recovers_the_deflections_and_converges_as_h_squared() {
    // Drive the club with the analytic motion, then with cubic splines through its samples
    // (every 2 ms and every 1 ms, through CSV text). The spline's acceleration error is
    // O(h^2) (largest near the natural ends), so the deflection difference must shrink about
    // 4x when h halves (at least 3x) and be small at 1 ms (below 1 % of each peak).
    let a = assembly(
        &ShaftParams::default(),
        ShaftModel::ritz(RitzCounts::uniform(2)),
    );
    let reference = run_trajectory(&a, 1e-9);
    let mut diffs = Vec::new();
    for h in [2e-3, 1e-3] {
        let k = through_csv(h);
        let r = GripDrivenClub::new(&a, &k, G)
            .unwrap()
            .simulate(&options(1e-9, 1e-3))
            .unwrap();
        let (d, p) = max_difference(&reference, &r);
        eprintln!("h = {h}: max differences {d:?}, peaks {p:?}");
        diffs.push((d, p));
    }
    for k in 0..3 {
        let (d2, d1, peak) = (diffs[0].0[k], diffs[1].0[k], diffs[0].1[k]);
        assert!(
            d1 < 0.01 * peak,
            "component {k}: difference {d1:e} at h = 1 ms must be < 1 % of the peak {peak:e}"
        );
        assert!(
            d2 / d1 > 3.0,
            "component {k}: difference ratio h=2ms/h=1ms {} must be > 3 (O(h^2))",
            d2 / d1
        );
    }
}

#[test]
fn ritz_and_segment_chain_agree_on_lead_and_droop_of_a_swing_like_motion_within_5_percent_of_peak()
{
    // 03-club.md: converged, the two discretisations agree on a whole swing's deflection
    // history to within 5 % of its peak. Ritz u0333 (the default) against a 20-span chain
    // with bending and torsion joints (chain 20 vs 40: 0.02 % in lead and droop), on the
    // half-speed analytic swing (peaks about 11 cm lead and 6 cm droop, the range of measured
    // swings). The twist does not agree (docs/shaft.md: 57 % of its 1.1 deg peak, both sides
    // converged) until the Ritz section rotation got its bend-twist term int w'v' ds: now
    // 2.3 %, tested below. At full speed (20 cm lead) the gap is 10 % in lead.
    let shaft = ShaftParams::default();
    let m = SwingLikeGrip::half_speed();
    let span = (0.0, m.duration_s + 0.02);
    let run = |model| {
        GripDrivenClub::with_trajectory(&assembly(&shaft, model), Arc::new(m), span, G)
            .unwrap()
            .simulate(&options(1e-7, 1e-3))
            .unwrap()
    };
    let ritz = run(ShaftModel::ritz(RitzCounts::DEFAULT));
    let chain = run(ShaftModel::chain(20));
    let (d, p) = max_difference(&chain, &ritz);
    eprintln!("chain 20 vs ritz u0333: max differences {d:?}, chain peaks {p:?}");
    for (k, name) in ["lead", "droop"].iter().enumerate() {
        assert!(
            d[k] <= 0.05 * p[k],
            "{name}: max difference {:e} must be within 5 % of the chain's peak {:e}",
            d[k],
            p[k]
        );
    }
}

#[test]
fn work_of_the_grip_equals_the_change_of_kinetic_strain_and_potential_energy_damping_off() {
    // Damping off: the hand's work int (F . v + M . w) dt (Simpson on 0.1 ms samples of a
    // smooth power) equals the change of the club's kinetic + strain + gravitational energy.
    let shaft = ShaftParams {
        damping_beta_s: 0.0,
        ..Default::default()
    };
    let a = assembly(&shaft, ShaftModel::ritz(RitzCounts::uniform(1)));
    let (m, span) = swing();
    let club = GripDrivenClub::with_trajectory(&a, Arc::new(m), span, G).unwrap();
    let r = club.simulate(&options(1e-10, 1e-4)).unwrap();
    let s = &r.samples;
    let n = s.len() - 1;
    assert!(
        n.is_multiple_of(2),
        "Simpson needs an even number of intervals ({n})"
    );
    let h = s[1].t_s - s[0].t_s;
    let mut work = s[0].grip_power_w + s[n].grip_power_w;
    for (i, x) in s.iter().enumerate().take(n).skip(1) {
        work += if i % 2 == 1 { 4.0 } else { 2.0 } * x.grip_power_w;
    }
    work *= h / 3.0;
    let e = |x: &golfsim::shaft::grip_driven::GripDrivenSample| {
        x.kinetic_j + x.strain_j + x.gravitational_j
    };
    let de = e(&s[n]) - e(&s[0]);
    let scale = s[n].kinetic_j;
    eprintln!("work {work} J, energy change {de} J, final kinetic {scale} J");
    assert!(
        (work - de).abs() < 1e-6 * scale,
        "work {work} J vs energy change {de} J: must agree to 1e-6 of the final kinetic energy {scale} J"
    );
}

#[test]
fn settled_state_is_static_and_ritz_and_chain_droop_agree() {
    // After settling, forward dynamics with the grip held gives no elastic acceleration;
    // the droop under gravity of Ritz u0333 and the 20-span chain agree to 1 %.
    let shaft = ShaftParams::default();
    let mut droops = Vec::new();
    for model in [ShaftModel::ritz(RitzCounts::DEFAULT), ShaftModel::chain(20)] {
        let a = assembly(&shaft, model);
        let (m, span) = swing();
        let club = GripDrivenClub::with_trajectory(&a, Arc::new(m), span, G).unwrap();
        let (mut st, _) = club.settle().unwrap();
        st.t = -0.5;
        let mb = club.model();
        let mut scratch = mb.scratch();
        let inputs = golfsim::multibody::Inputs {
            joint_forces: None,
            elements: &[],
        };
        let vdot = mb.forward_dynamics(&st, &inputs, &mut scratch).unwrap();
        let worst = club
            .elastic_indices()
            .iter()
            .fold(0.0f64, |w, &(_, vi)| w.max(vdot[vi].abs()));
        assert!(
            worst < 1e-6,
            "elastic acceleration {worst:e} after settling must be ~0"
        );
        let s = club.sample(&st, &mut scratch).unwrap();
        droops.push((s.lead_m, s.droop_m, s.twist_rad));
    }
    eprintln!(
        "settled (lead, droop, twist): ritz {:?}, chain {:?}",
        droops[0], droops[1]
    );
    assert!(
        (droops[0].1 - droops[1].1).abs() < 0.01 * droops[1].1.abs(),
        "settled droop {droops:?}: Ritz and chain must agree to 1 %"
    );
}

#[test]
fn the_shipped_example_file_is_valid_and_drives_the_rigid_club_along_the_golfers_head_path() {
    // The file models/grip_swing_example.csv reads and validates; its grip motion (the
    // simulated golfer's, examples/grip_motion.rs) moves the rigid club's head CG along the
    // golfer's recorded head path: the same frames and conventions (1 mm at the samples,
    // where the spline passes through the knots exactly; the file holds 13 digits).
    let (k, w) = example_file();
    assert!(w.is_empty(), "{w:?}");
    assert!(k.times_s.len() > 1000);
    let (t0, t1) = k.time_span_s();
    assert!(t0 == 0.0 && (0.5..2.0).contains(&t1), "span {t0} .. {t1}");
    let a = assembly(&ShaftParams::default(), ShaftModel::Rigid);
    let club = GripDrivenClub::new(&a, &k, G).unwrap();
    let mb = club.model();
    let mut scratch = mb.scratch();
    let golfer = golfsim::golfer::GolferParams::default();
    // The file is the stored optimised swing's grip motion (examples/grip_motion.rs).
    let stored = golfsim::params::Scenario::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/best_swing.toml").as_ref(),
    )
    .unwrap();
    let timings = stored.swing.timings.unwrap();
    let model = golfsim::golfer::model::GolferModel::new(
        &golfer,
        &golfsim::club::ClubParams::default(),
        timings.h_p,
    )
    .unwrap();
    let address = model.solve_address().unwrap();
    let torques = golfsim::golfer::GolferTorques::new(&golfer, &timings).unwrap();
    let swing = model
        .simulate_swing(&torques, &address, &Default::default())
        .unwrap();
    let mut worst = 0.0f64;
    for g in swing.samples.iter().step_by(10) {
        let st = golfsim::multibody::State {
            t: g.t_s,
            q: mb.neutral_configuration(),
            v: nalgebra::DVector::zeros(mb.nv()),
        };
        let s = club.sample(&st, &mut scratch).unwrap();
        let d =
            (nalgebra::Vector3::from(s.head_cg_m) - nalgebra::Vector3::from(g.head_cg_m)).norm();
        worst = worst.max(d);
    }
    assert!(worst < 1e-3, "head CG path differs by {worst} m");
}

#[test]
fn a_stiffness_that_is_not_positive_along_the_shaft_is_caught_by_shaft_validation() {
    // GJ = 10 - 20 x N m^2 turns negative beyond x = 0.5 m from the butt.
    let shaft = ShaftParams {
        torsional_stiffness_nm2: Profile::Polynomial(vec![10.0, -20.0]),
        ..Default::default()
    };
    let e = shaft.compile().unwrap_err().to_string();
    assert!(
        e.contains("shaft.torsional_stiffness_nm2") && e.contains("must be finite and > 0"),
        "{e}"
    );
}

#[test]
fn delivery_at_a_time_outside_the_motion_is_an_error() {
    let a = assembly(
        &ShaftParams::default(),
        ShaftModel::ritz(RitzCounts::uniform(1)),
    );
    let (m, span) = swing();
    let club = GripDrivenClub::with_trajectory(&a, Arc::new(m), span, G).unwrap();
    let e = club
        .simulate(&GripDrivenOptions {
            delivery_at: DeliveryAt::Time(0.5),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("--at = 0.5 s: must lie inside"), "{e}");
}

#[test]
fn swing_outputs_converge_as_ritz_coordinates_are_added_and_u0333_is_within_1_percent_of_u0444() {
    // The default count u0333 (chosen on static tip slope and twist, docs/shaft.md) on a
    // swing: peak lead, droop, twist and the delivery's speed, face angle and loft of the
    // half-speed analytic swing, against u0444. u0111 must be further off than u0333.
    let shaft = ShaftParams::default();
    let m = SwingLikeGrip::half_speed();
    let span = (0.0, m.duration_s + 0.02);
    let outputs = |n: usize| {
        let a = assembly(&shaft, ShaftModel::ritz(RitzCounts::uniform(n)));
        let r = GripDrivenClub::with_trajectory(&a, Arc::new(m), span, G)
            .unwrap()
            .simulate(&options(1e-6, 1e-3))
            .unwrap();
        [
            r.lead.peak_abs(),
            r.droop.peak_abs(),
            r.twist.peak_abs(),
            r.delivery.club_speed_mps,
            r.delivery.face_angle_deg,
            r.delivery.dynamic_loft_deg,
        ]
    };
    let (o1, o3, o4) = (outputs(1), outputs(3), outputs(4));
    eprintln!("u0111 {o1:?}\nu0333 {o3:?}\nu0444 {o4:?}");
    let names = [
        "peak lead",
        "peak droop",
        "peak twist",
        "speed",
        "face",
        "loft",
    ];
    for k in 0..6 {
        let (e1, e3) = ((o1[k] - o4[k]).abs(), (o3[k] - o4[k]).abs());
        assert!(
            e3 <= e1,
            "{}: u0333 error {e3:e} must not exceed u0111's {e1:e}",
            names[k]
        );
        // Angles: 0.05 deg; the rest: 1 % of the value.
        let tol = if k >= 4 { 0.05 } else { 0.01 * o4[k].abs() };
        assert!(
            e3 < tol,
            "{}: u0333 {} vs u0444 {}: must be within {tol}",
            names[k],
            o3[k],
            o4[k]
        );
    }
}

#[test]
fn ritz_with_bend_twist_term_and_chain_agree_on_head_and_elastic_twist_of_the_half_speed_swing_within_5_percent_of_peak(
) {
    // docs/shaft.md, "Ritz beam against the segment chain": without the bend-twist term
    // I = int w' v'' ds in its section rotation, the Ritz u0333 head twist was 56 % of the
    // chain's 1.06 deg peak off (its torsion curvature phi' + w' v'' against a strain energy
    // GJ phi'^2/2), while the torsion coordinates agreed (1.7 %). With the section rotation
    // R_e3(v') R_e2(-w') R_e1(phi - I) both agree. I itself is large here (0.6 deg), so the
    // test would fail without it.
    let shaft = ShaftParams::default();
    let m = SwingLikeGrip::half_speed();
    let span = (0.0, m.duration_s + 0.02);
    // Per sample: head twist (swing-twist), elastic twist, I.
    let run = |model| {
        let club = GripDrivenClub::with_trajectory(&assembly(&shaft, model), Arc::new(m), span, G)
            .unwrap();
        let (sol, _, _) = club.integrate(&options(1e-7, 1e-3), &|_| {}).unwrap();
        let mut scratch = club.model().scratch();
        let mut y = vec![0.0; club.model().nq() + club.model().nv()];
        (0..=200)
            .map(|k| {
                let t = span.0 + (span.1 - span.0) * k as f64 / 200.0;
                let st = club.state_at(&sol, t, &mut y).unwrap();
                let s = club.sample(&st, &mut scratch).unwrap();
                [
                    s.twist_rad,
                    club.elastic_twist_rad(&st),
                    club.bend_twist_coupling_rad(&st),
                ]
            })
            .collect::<Vec<_>>()
    };
    let ritz = run(ShaftModel::ritz(RitzCounts::DEFAULT));
    let chain = run(ShaftModel::chain(20));
    let peak = |r: &[[f64; 3]], i: usize| r.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
    let diff = |i: usize| {
        ritz.iter()
            .zip(&chain)
            .map(|(r, c)| (r[i] - c[i]).abs())
            .fold(0.0, f64::max)
    };
    let (head, elastic) = (diff(0), diff(1));
    let (p_head, p_elastic, p_i) = (peak(&chain, 0), peak(&chain, 1), peak(&ritz, 2));
    eprintln!(
        "max |ritz - chain|: head twist {head:e} rad, elastic twist {elastic:e}; chain peaks {p_head:e}, {p_elastic:e}; Ritz peak |I| {p_i:e}"
    );
    assert_eq!(peak(&chain, 2), 0.0, "the chain has no bend-twist term");
    assert!(
        p_i >= 0.3 * p_head,
        "the bend-twist term {p_i:e} rad must matter on this swing (>= 30 % of the twist peak {p_head:e})"
    );
    assert!(
        elastic <= 0.05 * p_elastic,
        "elastic twist: max difference {elastic:e} rad must be within 5 % of the chain's peak {p_elastic:e}"
    );
    assert!(
        head <= 0.05 * p_head,
        "head twist: max difference {head:e} rad must be within 5 % of the chain's peak {p_head:e}"
    );
}

/// The default tolerance of a grip-driven run is converged on the shipped example swing
/// (its one-second grip motion, the clubhead at about 51 m/s) for the benchmark's count
/// `u0111` and the default `u0333`: halving `rtol` and `atol` moves the delivery's club
/// speed by under 0.01 km/h (the launch criterion of 04-impact.md), its face angle, loft and
/// lie by under 0.01 deg, the lead and droop at the delivery and the peak lead, droop and
/// twist of the history by under 0.1 mm and 0.01 deg.
#[test]
fn default_tolerance_is_converged_on_the_example_swing_halving_moves_speed_under_0_01_kmh() {
    let (k, _) = example_file();
    let base = GripDrivenOptions::default();
    let half = GripDrivenOptions {
        rtol: base.rtol / 2.0,
        atol: base.atol / 2.0,
        ..base.clone()
    };
    for counts in [RitzCounts::REFERENCE_U0111, RitzCounts::DEFAULT] {
        let a = assembly(&ShaftParams::default(), ShaftModel::ritz(counts));
        let club = GripDrivenClub::new(&a, &k, G).unwrap();
        let (r1, r2) = (club.simulate(&base).unwrap(), club.simulate(&half).unwrap());
        let (d1, d2) = (&r1.delivery, &r2.delivery);
        let speed_kmh = 3.6 * (d1.club_speed_mps - d2.club_speed_mps).abs();
        let angles_deg = [
            d1.face_angle_deg - d2.face_angle_deg,
            d1.dynamic_loft_deg - d2.dynamic_loft_deg,
            d1.dynamic_lie_deg - d2.dynamic_lie_deg,
        ]
        .map(f64::abs);
        let (s1, s2) = (&r1.at_delivery, &r2.at_delivery);
        let deflection_mm = [
            s1.lead_m - s2.lead_m,
            s1.droop_m - s2.droop_m,
            r1.lead.max - r2.lead.max,
            r1.lead.min - r2.lead.min,
            r1.droop.max - r2.droop.max,
            r1.droop.min - r2.droop.min,
        ]
        .map(|x| 1e3 * x.abs());
        let twist_deg = [
            s1.twist_rad - s2.twist_rad,
            r1.twist.max - r2.twist.max,
            r1.twist.min - r2.twist.min,
        ]
        .map(|x| x.abs().to_degrees());
        eprintln!(
            "{counts:?} rtol {} vs {}: speed {speed_kmh:.2e} km/h, face/loft/lie {angles_deg:?} \
             deg, deflections {deflection_mm:?} mm, twist {twist_deg:?} deg; steps {} / {}",
            base.rtol, half.rtol, r1.stats.accepted_steps, r2.stats.accepted_steps
        );
        assert!(
            speed_kmh < 0.01,
            "{counts:?}: club speed moves {speed_kmh} km/h (limit 0.01)"
        );
        for (x, name) in angles_deg.iter().zip(["face", "loft", "lie"]) {
            assert!(*x < 0.01, "{counts:?}: {name} moves {x} deg (limit 0.01)");
        }
        for x in deflection_mm {
            assert!(x < 0.1, "{counts:?}: a deflection moves {x} mm (limit 0.1)");
        }
        for x in twist_deg {
            assert!(x < 0.01, "{counts:?}: a twist moves {x} deg (limit 0.01)");
        }
    }
}

/// The extremes of lead, droop and twist and the peak grip force and torque are located on
/// the continuous solution: a 5 ms and a 0.5 ms history give the same values (to 1e-9 of
/// each, and the times to 1e-6 s), never below the largest sample.
#[test]
fn extremes_and_peak_loads_do_not_depend_on_the_history_spacing_1e_9() {
    let a = assembly(
        &ShaftParams::default(),
        ShaftModel::ritz(RitzCounts::REFERENCE_U0111),
    );
    let (m, span) = swing();
    let club = GripDrivenClub::with_trajectory(&a, Arc::new(m), span, G).unwrap();
    let run = |dt: f64| {
        club.simulate(&GripDrivenOptions {
            sample_dt_s: dt,
            ..Default::default()
        })
        .unwrap()
    };
    let (coarse, fine) = (run(5e-3), run(5e-4));
    let pairs = [
        (coarse.lead, fine.lead),
        (coarse.droop, fine.droop),
        (coarse.twist, fine.twist),
    ];
    for (k, (c, f)) in pairs.iter().enumerate() {
        for (x, y, tx, ty) in [
            (c.max, f.max, c.max_t_s, f.max_t_s),
            (c.min, f.min, c.min_t_s, f.min_t_s),
        ] {
            assert!(
                (x - y).abs() <= 1e-9 * y.abs().max(1e-6) && (tx - ty).abs() < 1e-6,
                "quantity {k}: {x} at {tx} s (5 ms history) vs {y} at {ty} s (0.5 ms)"
            );
        }
    }
    // The largest sampled magnitude of a load of the fine history.
    let largest = |load: fn(&GripDrivenSample) -> [f64; 3]| {
        fine.samples
            .iter()
            .map(|s| load(s).iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    };
    for (c, f, largest_sample) in [
        (
            coarse.peak_grip_force_n,
            fine.peak_grip_force_n,
            largest(|s| s.grip_force_world_n),
        ),
        (
            coarse.peak_grip_torque_nm,
            fine.peak_grip_torque_nm,
            largest(|s| s.grip_torque_world_nm),
        ),
    ] {
        assert!(
            (c.0 - f.0).abs() <= 1e-9 * f.0 && (c.1 - f.1).abs() < 1e-6,
            "peak load {c:?} (5 ms history) vs {f:?} (0.5 ms)"
        );
        assert!(
            f.0 >= largest_sample,
            "peak {} below a sample {largest_sample}",
            f.0
        );
    }
    let largest_lead = fine
        .samples
        .iter()
        .map(|s| s.lead_m)
        .fold(f64::MIN, f64::max);
    assert!(fine.lead.max >= largest_lead);
}

#[test]
fn above_five_coordinates_a_direction_the_swing_models_take_legendre_shapes_which_agree_with_taylor(
) {
    use golfsim::shaft::ShapeBasis;
    let model = |counts, basis| ShaftModel::Ritz { counts, basis };
    let u0555 = RitzCounts::uniform(5);
    let u0666 = RitzCounts::uniform(6);
    assert_eq!(ShaftModel::ritz(u0555), model(u0555, ShapeBasis::Taylor));
    let mixed = RitzCounts::new(0, 6, 1, 1);
    assert_eq!(
        ShaftModel::ritz(mixed),
        model(mixed, ShapeBasis::ScaledLegendre)
    );
    // The same span, so the same club: the settled shape (Newton to round-off) to 1e-9 of
    // the droop, and the example swing at the default tolerance within its halving
    // criterion (0.01 km/h of club speed) and 1e-3 of the peaks. At rtol 1e-6 the Taylor
    // u0666 stalled on the analytic swing after a million steps at 0.7 ms; the Legendre
    // shapes took 3.4 s.
    let (k, _) = example_file();
    let clubs: Vec<GripDrivenClub> = [ShapeBasis::Taylor, ShapeBasis::ScaledLegendre]
        .into_iter()
        .map(|b| {
            GripDrivenClub::new(&assembly(&ShaftParams::default(), model(u0666, b)), &k, G).unwrap()
        })
        .collect();
    let settled: Vec<GripDrivenSample> = clubs
        .iter()
        .map(|c| {
            let (state, _) = c.settle().unwrap();
            c.sample(&state, &mut c.model().scratch()).unwrap()
        })
        .collect();
    let (t, l) = (&settled[0], &settled[1]);
    assert!(
        (t.droop_m - l.droop_m).abs() <= 1e-9 * t.droop_m.abs(),
        "settled droop {} vs {}",
        t.droop_m,
        l.droop_m
    );
    assert!((t.lead_m - l.lead_m).abs() <= 1e-9 * t.droop_m.abs());
    let runs: Vec<GripDrivenRun> = clubs
        .iter()
        .map(|c| c.simulate(&GripDrivenOptions::default()).unwrap())
        .collect();
    let speed_kmh = 3.6 * (runs[0].delivery.club_speed_mps - runs[1].delivery.club_speed_mps);
    assert!(
        speed_kmh.abs() < 0.01,
        "club speed differs by {speed_kmh} km/h"
    );
    let (diff, peak) = max_difference(&runs[0], &runs[1]);
    for k in 0..3 {
        assert!(
            diff[k] <= 1e-3 * peak[k],
            "component {k}: Taylor and Legendre differ by {:.3e} of a {:.3e} peak",
            diff[k],
            peak[k]
        );
    }
}
