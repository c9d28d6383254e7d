//! The golfer and club as engine data (02-golfer.md): masses against de Leva's table, the
//! rigid club against an independent discretisation, joint geometry and signs, the torso loop,
//! the address inverse kinematics, energy conservation and the sign of each generator.

use std::sync::Arc;

use golfsim::club::{ClubParams, Clubhead};
use golfsim::golfer::model::{
    passive_potential_j, without_damping, without_generators, GolferJointTorques, GolferModel,
};
use golfsim::golfer::{Dof, GolferParams, GolferTorques, Phase, SwingTimings, SwitchTimes};
use golfsim::multibody::{MultibodySystem, State};
use golfsim::ode::{integrate, Record, SolverOptions};
use nalgebra::{DVector, Matrix3, Vector3};

fn model(h_p: f64) -> GolferModel {
    GolferModel::new(&GolferParams::default(), &ClubParams::default(), h_p).unwrap()
}

fn default_model() -> GolferModel {
    model(SwingTimings::default().h_p)
}

fn state(m: &GolferModel, q: DVector<f64>) -> State {
    State {
        t: 0.0,
        q,
        v: DVector::zeros(m.multibody.nv()),
    }
}

#[test]
fn engine_segment_masses_match_de_leva_table_48_40_percent_1e_12() {
    // 08-data.md: lower 11.17, upper 15.96, middle 16.33, upper arm 2.71, forearm 1.62,
    // hand 0.61 (% of body mass), typed in independently of the library's table.
    let expected = (11.17 + 15.96 + 16.33 + 2.71 + 1.62 + 0.61) * 1e-2 * 73.0;
    let m = default_model();
    let got = m.segment_mass_kg();
    assert!(
        (got - expected).abs() < 1e-12 * expected,
        "segments {got} kg vs de Leva {expected} kg (1e-12)"
    );
    // 8 coordinates, 3 loop equations of rank 2: six degrees of freedom.
    assert_eq!(m.multibody.nv(), 8);
    assert_eq!(m.multibody.constraint_rows(), 3);
}

#[test]
fn rigid_club_mass_com_inertia_match_a_20000_slice_discretisation_1e_6() {
    let club = ClubParams::default();
    let head = Clubhead::new(&club.head, "club.head").unwrap();
    let shaft = club.shaft.compile().unwrap();
    let m = default_model();
    let c = &m.club;
    // Mass: bare shaft (its own integral) + grip + head.
    let mass = shaft.mass_kg() + club.shaft.grip.mass_kg + head.mass_kg;
    assert!(
        (c.mass_kg - mass).abs() < 1e-12,
        "club mass {} vs {mass} (1e-12)",
        c.mass_kg
    );
    // Independent: midpoint slices of the shaft as point masses with rotary inertia, plus the
    // head, all summed about the grip origin, then shifted.
    let n = 20000;
    let l = shaft.length_m();
    let d = GolferParams::default().grip.point_from_butt_m;
    let (mut m0, mut m1, mut j) = (0.0, Vector3::zeros(), Matrix3::zeros());
    // Slices split at the grip's end (the mass per length jumps there).
    let grip_end = club.shaft.grip.length_m;
    let slices = (0..n).map(|k| {
        let (a, b, k, n) = if k < n / 4 {
            (0.0, grip_end, k, n / 4)
        } else {
            (grip_end, l, k - n / 4, n - n / 4)
        };
        let h = (b - a) / n as f64;
        (a + (k as f64 + 0.5) * h, h)
    });
    for (x, h) in slices {
        let s = shaft.section(x);
        let dm = s.mass_per_length_kg_per_m * h;
        let r = Vector3::new(0.0, 0.0, d - x);
        m0 += dm;
        m1 += dm * r;
        j += dm * (Matrix3::identity() * r.dot(&r) - r * r.transpose())
            + Matrix3::from_diagonal(&Vector3::new(
                s.diametral_inertia_kg_m,
                s.diametral_inertia_kg_m,
                s.polar_inertia_kg_m,
            )) * h;
    }
    let rh = c.points.head_cg;
    m0 += head.mass_kg;
    m1 += head.mass_kg * rh;
    j += c.R_GH * head.I_G_H * c.R_GH.transpose()
        + head.mass_kg * (Matrix3::identity() * rh.dot(&rh) - rh * rh.transpose());
    let com = m1 / m0;
    let j_com = j - m0 * (Matrix3::identity() * com.dot(&com) - com * com.transpose());
    assert!(
        (c.com_G - com).norm() < 1e-6,
        "CoM {:?} vs slices {:?} (1e-6 m)",
        c.com_G,
        com
    );
    let err = (c.inertia_com_G - j_com).abs().max() / j_com.abs().max();
    assert!(err < 1e-6, "inertia relative error {err:.2e} (1e-6)");
    // The grip point is 50 mm below the butt on the shaft axis.
    assert!((c.points.butt - Vector3::new(0.0, 0.0, d)).norm() < 1e-15);
    eprintln!(
        "club vs slices: CoM {:.2e} m, inertia {err:.2e} relative",
        (c.com_G - com).norm()
    );
    eprintln!(
        "club: {:.4} kg, CoM {:.4} m below the grip, I_com diag {:?}",
        c.mass_kg,
        -c.com_G.z,
        c.inertia_com_G.diagonal().as_slice()
    );
}

#[test]
fn zero_pose_geometry_and_joint_directions_match_02_golfer_1e_12() {
    let m = default_model();
    let g = m.geometry;
    let mut sc = m.multibody.scratch();
    let mut q = m.multibody.neutral_configuration();
    let st = state(&m, q.clone());
    m.multibody.kinematics(&st, &mut sc);
    let sk = m.skeleton_from(&sc);
    let tilt = GolferParams::default().spine_tilt_deg.to_radians();
    let a_t = Vector3::new(0.0, -tilt.sin(), tilt.cos());
    assert!((g.torso_axis_W - a_t).norm() < 1e-15);
    assert!((sk.suprasternale - g.suprasternale_W).norm() < 1e-14);
    assert!(
        (sk.lead_shoulder - (g.suprasternale_W + Vector3::new(0.20, 0.0, 0.0))).norm() < 1e-14,
        "lead shoulder 0.20 m towards the target, level with the suprasternale"
    );
    // Arm at zero: straight out of the chest, perpendicular to the torso axis and shoulders.
    let arm = (sk.elbow - sk.lead_shoulder).normalize();
    let out = Vector3::new(0.0, -tilt.cos(), -tilt.sin());
    assert!((arm - out).norm() < 1e-14, "arm {arm:?} vs {out:?}");
    // q_Sv = 90 deg - tilt hangs the arm vertically.
    q[m.dofs[Dof::ShoulderVertical.index()].q] = std::f64::consts::FRAC_PI_2 - tilt;
    m.multibody.kinematics(&state(&m, q.clone()), &mut sc);
    let sk = m.skeleton_from(&sc);
    let arm = (sk.wrist - sk.lead_shoulder).normalize();
    assert!(
        (arm + Vector3::z()).norm() < 1e-14,
        "arm {arm:?} should hang along -Z"
    );
    // Positive directions: each small positive rotation moves the point as 02-golfer.md says.
    let mut moved = |dof: Dof, f: &dyn Fn(&golfsim::golfer::model::Skeleton) -> Vector3<f64>| {
        let mut qq = q.clone();
        m.multibody.kinematics(&state(&m, qq.clone()), &mut sc);
        let before = f(&m.skeleton_from(&sc));
        qq[m.dofs[dof.index()].q] += 1e-3;
        m.multibody.kinematics(&state(&m, qq), &mut sc);
        f(&m.skeleton_from(&sc)) - before
    };
    // pelvis +: the front (-Y) turns to +X, so the lead side (+X) turns back to +Y.
    assert!(moved(Dof::Pelvis, &|s| s.pelvis_lead).y > 0.0);
    // torso +: the trail shoulder comes towards the ball (-Y), the lead shoulder goes back (+Y).
    assert!(moved(Dof::Torso, &|s| s.lead_shoulder).y > 0.0);
    // shoulder horizontal +: the hanging hand moves towards the target.
    assert!(moved(Dof::ShoulderHorizontal, &|s| s.wrist).x > 0.0);
    // shoulder vertical +: the hanging hand moves towards the body (+Y, towards the torso axis).
    assert!(moved(Dof::ShoulderVertical, &|s| s.wrist).y > 0.0);
}

#[test]
fn torso_loop_keeps_the_torso_axis_fixed_for_any_pelvis_turn_1e_12() {
    let m = default_model();
    let mut sc = m.multibody.scratch();
    for qp in [-1.2, -0.6, 0.3, 0.9] {
        let mut q = m.multibody.neutral_configuration();
        q[m.dofs[Dof::Pelvis.index()].q] = qp;
        let mut st = state(&m, q);
        let rep = m.multibody.project(&mut st, &mut sc).unwrap();
        assert!(rep.after.position_m < 1e-12, "{qp}: {:?}", rep.after);
        m.multibody.kinematics(&st, &mut sc);
        let r_wt = sc.kinematics.body_rotation(Some(m.bodies.torso));
        let z = r_wt.column(2).into_owned();
        assert!(
            (z - m.geometry.torso_axis_W).norm() < 1e-12,
            "q_P = {qp}: torso axis {z:?} moved"
        );
        assert!((st.q[m.dofs[Dof::Pelvis.index()].q] - qp).abs() < 0.05);
    }
}

#[test]
fn address_residuals_below_1e_9_for_h_p_0_45_0_496_0_55_and_targets_met_independently() {
    let p = GolferParams::default();
    for h_p in [0.45, SwingTimings::default().h_p, 0.55] {
        let m = model(h_p);
        let a = m.solve_address().unwrap();
        let deg = a.arm_angles_rad.map(f64::to_degrees);
        eprintln!(
            "h_p {h_p}: address Sh {:.3} Sv {:.3} A {:.3} W {:.3} deg ({} iterations), residuals {:?}",
            deg[0], deg[1], deg[2], deg[3], a.iterations, a.residuals
        );
        assert!(a.residuals.max_scaled() < 1e-9, "{:?}", a.residuals);
        // Independent check from landmark points: the shaft through hosel and grip.
        let mut sc = m.multibody.scratch();
        let c = m.club_kinematics(&state(&m, a.q.clone()), &mut sc);
        let s = (c.grip_W - c.hosel_W).normalize();
        assert!(s.x.abs() < 1e-9, "shaft lean {}", s.x);
        assert!(
            (s.z.asin() - m.head.static_lie_rad).abs() < 1e-9,
            "shaft angle {} deg vs the lie",
            s.z.asin().to_degrees()
        );
        let x_c = c.R_WH * (m.head.R_HC * Vector3::x());
        assert!(x_c.y.abs() < 1e-9, "face normal {x_c:?} not square");
        assert!(
            (c.lowest_sole_W.z - p.address_sole_clearance_m).abs() < 1e-10,
            "sole {}",
            c.lowest_sole_W.z
        );
        // Pelvis, universal and torso stay at zero, so the loop is closed exactly.
        let r = m
            .multibody
            .constraint_residual(&state(&m, a.q.clone()), &mut sc);
        assert!(r.position_m < 1e-15);
    }
}

#[test]
fn passive_potential_is_minus_the_integral_of_the_elastic_torque_1e_7() {
    let t = GolferTorques::new(&GolferParams::default(), &SwingTimings::default()).unwrap();
    for d in Dof::ALL {
        let p = &t.passive[d.index()];
        for q in [-1.5, -0.7, -0.1, 0.0, 0.4, 1.1, 1.6] {
            let h = 1e-6;
            let dv = (passive_potential_j(p, q + h) - passive_potential_j(p, q - h)) / (2.0 * h);
            let tau = p.elastic_torque_nm(q);
            assert!(
                (dv + tau).abs() < 1e-7 * (1.0 + tau.abs()),
                "{d:?} at {q}: dV/dq {dv} vs -T {}",
                -tau
            );
        }
    }
}

#[test]
fn generators_and_damping_off_energy_conserved_1e_8_of_peak_kinetic_over_1_s() {
    let m = default_model();
    let a = m.solve_address().unwrap();
    let torques = without_damping(without_generators(
        GolferTorques::new(&m.params, &SwingTimings::default()).unwrap(),
    ));
    let mut mb = m.multibody.clone();
    mb.add_force_element(Arc::new(GolferJointTorques::new(&m, torques)));
    let mut sys = MultibodySystem::new(&mb);
    let st = state(&m, a.q.clone());
    let y0 = sys.y_from_state(&st);
    let opts = SolverOptions {
        rtol: 1e-12,
        atol: 1e-12,
        record: Record::Steps,
        ..Default::default()
    };
    let sol = integrate(&mut sys, 0.0, &y0, 1.0, &opts).unwrap();
    let mut sc = mb.scratch();
    let e0 = mb.energy(&st, &mut sc).total_j();
    let (mut worst, mut peak_kinetic, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
    for (t, y) in &sol.samples {
        let s = sys.state_from_y(*t, y);
        let e = mb.energy(&s, &mut sc);
        worst = worst.max((e.total_j() - e0).abs());
        peak_kinetic = peak_kinetic.max(e.kinetic_j);
        worst_r = worst_r.max(mb.constraint_residual(&s, &mut sc).position_m);
    }
    eprintln!(
        "passive fall from address, 1 s: {} steps, peak kinetic {peak_kinetic:.3} J, max |E - E0| {worst:.3e} J = {:.3e} of peak kinetic, loop residual {worst_r:.2e} m",
        sol.stats.accepted_steps,
        worst / peak_kinetic
    );
    assert!(peak_kinetic > 1.0, "the golfer should move under gravity");
    assert!(
        worst < 1e-8 * peak_kinetic,
        "energy drift {worst:.3e} J > 1e-8 x peak kinetic {peak_kinetic:.3} J"
    );
    assert!(worst_r < 1e-9, "loop residual {worst_r:.2e} m (1e-9)");
}

#[test]
fn each_downswing_generator_alone_drives_its_joint_positive_against_a_passive_baseline() {
    let m = default_model();
    let a = m.solve_address().unwrap();
    let base = without_generators(GolferTorques::new(&m.params, &SwingTimings::default()).unwrap());
    let run = |torques: GolferTorques| -> Vec<f64> {
        let mut sys = MultibodySystem::new(&m.multibody);
        sys.elements
            .push(Box::new(GolferJointTorques::new(&m, torques)));
        let y0 = sys.y_from_state(&state(&m, a.q.clone()));
        let opts = SolverOptions {
            rtol: 1e-10,
            atol: 1e-10,
            ..Default::default()
        };
        integrate(&mut sys, 0.0, &y0, 0.05, &opts).unwrap().y
    };
    let y_base = run(base);
    let full = GolferTorques::new(&m.params, &SwingTimings::default()).unwrap();
    for d in Dof::ALL {
        let mut t = base;
        let mut g = *full.generators.get(d, Phase::Downswing);
        g.switch = SwitchTimes {
            on_s: 0.0,
            off_s: 1.0,
        };
        t.generators.generators[d.index()][Phase::Downswing.index()] = g;
        let y = run(t);
        let k = m.dofs[d.index()].q;
        let dq = y[k] - y_base[k];
        eprintln!(
            "{d:?}: downswing generator alone, 50 ms: {:+.4} deg relative to the passive fall",
            dq.to_degrees()
        );
        assert!(
            dq > 1e-4,
            "{d:?}: generator moved its joint by {dq:.3e} rad (must be > 0)"
        );
    }
}

#[test]
fn the_joint_torque_element_with_shared_activations_equals_the_per_joint_law_to_the_bit() {
    // GolferJointTorques computes each distinct activation once (the torso and the shoulders
    // share theirs); it must give the same accelerations as applying
    // GolferTorques::joint_torque_nm joint by joint, bit for bit, through the switching
    // times, saturated onsets (> 40 tau) and both signs of the joint rates.
    use golfsim::multibody::{ForceElement, Inputs};
    let m = default_model();
    let a = m.solve_address().unwrap();
    let torques = GolferTorques::new(&m.params, &SwingTimings::default()).unwrap();
    let element: Vec<Box<dyn ForceElement>> = vec![Box::new(GolferJointTorques::new(&m, torques))];
    let mb = &m.multibody;
    let mut sc = mb.scratch();
    let mut compared = 0;
    for k in 0..=120 {
        let t = 0.01 * k as f64;
        let mut s = state(&m, a.q.clone());
        s.t = t;
        for (i, v) in s.v.iter_mut().enumerate() {
            *v = 3.0 * ((i as f64 + 1.0) * (t + 0.3)).sin();
        }
        let mut tau = vec![0.0; mb.nv()];
        for d in Dof::ALL {
            let c = m.dofs[d.index()];
            tau[c.v] = torques.joint_torque_nm(d, t, s.q[c.q], s.v[c.v]);
        }
        let law = mb
            .forward_dynamics(
                &s,
                &Inputs {
                    joint_forces: Some(&tau),
                    elements: &[],
                },
                &mut sc,
            )
            .unwrap()
            .clone();
        let shared = mb
            .forward_dynamics(
                &s,
                &Inputs {
                    joint_forces: None,
                    elements: &element,
                },
                &mut sc,
            )
            .unwrap();
        for i in 0..mb.nv() {
            assert_eq!(
                law[i].to_bits(),
                shared[i].to_bits(),
                "t = {t}: coordinate {i}: {} against {}",
                law[i],
                shared[i]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 121);
}
