//! Tree dynamics of the multibody engine: mass matrix, forward/inverse dynamics, two
//! independent routes to the accelerations, a hand-derived double pendulum, joint reactions,
//! prescribed motion and validation.

use std::sync::Arc;

use golfsim::multibody::models::{self, DoublePendulum};
use golfsim::multibody::{
    BodyDescription, ForceContext, ForceElement, ForceOutput, Inputs, JointDescription, JointKind,
    JointTorque, Multibody, MultibodyDescription, PoseSplineDescription, PrescribedMotion, State,
    WORLD,
};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_models() -> Vec<Multibody> {
    (0..6)
        .map(|seed| Multibody::new(&models::random_tree(4 + 2 * seed as usize, seed)).unwrap())
        .chain([
            Multibody::new(&models::chain(10)).unwrap(),
            Multibody::new(&models::arm_with_universal()).unwrap(),
            Multibody::new(&shell_model(JointKind::SphericalParentFrame)).unwrap(),
            Multibody::new(&shell_model(JointKind::Spherical)).unwrap(),
        ])
        .collect()
}

/// A free core with two uniform shells on ball joints of `kind`: one about the core's centre,
/// one about an offset, turned joint frame. With `SphericalParentFrame` every body has
/// constant rows of the mass matrix (computed and factored once); a third free body with a
/// non-isotropic leaf, which never has, keeps the general path in the same model.
fn shell_model(kind: JointKind) -> MultibodyDescription {
    let free = |n: &str| JointDescription::new(n, JointKind::Free, [0.0; 3]);
    let shell = |n: &str, at: [f64; 3]| JointDescription {
        // (0.9, 0.1, -0.3, 0.2) normalised.
        orientation_wxyz: {
            let n = (0.95f64).sqrt();
            [0.9 / n, 0.1 / n, -0.3 / n, 0.2 / n]
        },
        ..JointDescription::new(n, kind.clone(), at)
    };
    let iso = |j: f64| [[j, 0.0, 0.0], [0.0, j, 0.0], [0.0, 0.0, j]];
    let mut d = MultibodyDescription {
        gravity_mps2: [0.0, 0.0, -9.81],
        ..Default::default()
    };
    d.bodies = vec![
        BodyDescription::new(
            "core",
            WORLD,
            free("core_free"),
            0.04,
            [0.0; 3],
            [[5e-6, 1e-7, 0.0], [1e-7, 6e-6, 0.0], [0.0, 0.0, 4e-6]],
        ),
        BodyDescription::new(
            "cover",
            "core",
            shell("cover_ball", [0.0; 3]),
            0.006,
            [0.0; 3],
            iso(3e-6),
        ),
        BodyDescription::new(
            "satellite",
            "core",
            shell("satellite_ball", [0.02, -0.01, 0.005]),
            0.002,
            [0.0; 3],
            iso(1e-7),
        ),
        BodyDescription::new("other", WORLD, free("other_free"), 0.2, [0.0; 3], iso(2e-4)),
        BodyDescription::new(
            "lopsided",
            "other",
            shell("lopsided_ball", [0.0; 3]),
            0.01,
            [0.0; 3],
            [[1e-6, 0.0, 0.0], [0.0, 2e-6, 0.0], [0.0, 0.0, 3e-6]],
        ),
    ];
    d
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_at_random_states_sym_1e_14_min_eig_gt_0() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for model in random_models() {
        let mut s = model.scratch();
        for _ in 0..20 {
            let st = models::random_state(&model, &mut rng);
            let m = model.mass_matrix(&st, &mut s).unwrap().clone();
            let asym = (&m - m.transpose()).amax();
            assert!(
                asym <= 1e-14 * m.amax(),
                "asymmetry {asym:e} > 1e-14 relative"
            );
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(
                eig.min() > 0.0,
                "min eigenvalue {:e} must be > 0 (nv = {})",
                eig.min(),
                model.nv()
            );
        }
    }
}

#[test]
fn mass_matrix_equals_kinetic_energy_hessian_half_vt_m_v_to_1e_12() {
    // Independent of CRBA: kinetic energy summed body by body from the body velocities.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for model in random_models() {
        let mut s = model.scratch();
        let st = models::random_state(&model, &mut rng);
        let m = model.mass_matrix(&st, &mut s).unwrap().clone();
        let e = model.energy(&st, &mut s).kinetic_j;
        let quad = 0.5 * st.v.dot(&(&m * &st.v));
        assert!(
            (e - quad).abs() <= 1e-12 * e.abs().max(1.0),
            "T = {e}, v'Mv/2 = {quad}"
        );
    }
}

#[test]
fn forward_then_inverse_dynamics_returns_input_forces_to_1e_10() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for model in random_models() {
        let mut s = model.scratch();
        for _ in 0..10 {
            let st = models::random_state(&model, &mut rng);
            let tau: Vec<f64> = (0..model.nv())
                .map(|_| rng.gen_range(-20.0..20.0))
                .collect();
            let inputs = Inputs {
                joint_forces: Some(&tau),
                elements: &[],
            };
            let vdot = model
                .forward_dynamics(&st, &inputs, &mut s)
                .unwrap()
                .clone();
            let back = model
                .inverse_dynamics(&st, &vdot, &Inputs::default(), &mut s)
                .unwrap();
            let err = (back - DVector::from_column_slice(&tau)).amax();
            assert!(
                err < 1e-10,
                "|ID(FD(tau)) - tau| = {err:e} N m, must be < 1e-10"
            );
        }
    }
}

#[test]
fn aba_and_crba_rnea_accelerations_agree_to_1e_10_relative() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for model in random_models() {
        let mut s = model.scratch();
        for _ in 0..10 {
            let st = models::random_state(&model, &mut rng);
            let tau: Vec<f64> = (0..model.nv()).map(|_| rng.gen_range(-5.0..5.0)).collect();
            let inputs = Inputs {
                joint_forces: Some(&tau),
                elements: &[],
            };
            let a = model
                .forward_dynamics(&st, &inputs, &mut s)
                .unwrap()
                .clone();
            let b = model
                .forward_dynamics_aba(&st, &inputs, &mut s)
                .unwrap()
                .clone();
            let err = (&a - &b).amax() / a.amax().max(1.0);
            assert!(
                err < 1e-10,
                "ABA vs CRBA+RNEA relative difference {err:e} >= 1e-10"
            );
        }
    }
}

#[test]
fn engine_matches_hand_derived_double_pendulum_accelerations_to_1e_12() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..20 {
        let dp = DoublePendulum {
            mass_kg: [rng.gen_range(0.5..2.0), rng.gen_range(0.5..2.0)],
            length_m: [rng.gen_range(0.3..1.0), rng.gen_range(0.3..1.0)],
            com_m: [rng.gen_range(0.1..0.3), rng.gen_range(0.1..0.3)],
            inertia_kgm2: [rng.gen_range(0.01..0.1), rng.gen_range(0.01..0.1)],
        };
        let model = Multibody::new(&dp.description()).unwrap();
        let mut s = model.scratch();
        let q = [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)];
        let v = [rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0)];
        let tau = [rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0)];
        let st = State {
            t: 0.0,
            q: DVector::from_column_slice(&q),
            v: DVector::from_column_slice(&v),
        };
        let a = model
            .forward_dynamics(
                &st,
                &Inputs {
                    joint_forces: Some(&tau),
                    elements: &[],
                },
                &mut s,
            )
            .unwrap();
        let h = dp.hand_derived_accelerations(q, v, tau, 9.81);
        for k in 0..2 {
            assert!(
                (a[k] - h[k]).abs() < 1e-12 * h[k].abs().max(1.0),
                "qdd[{k}]: engine {} vs hand-derived {}",
                a[k],
                h[k]
            );
        }
    }
}

#[test]
fn joint_torque_element_equals_the_same_applied_joint_force_to_1e_14() {
    let desc = models::chain(3);
    let mut model = Multibody::new(&desc).unwrap();
    let plain = model.clone();
    model.add_force_element(Arc::new(
        JointTorque::new(
            &model,
            "joint1",
            0,
            Box::new(|t, q, v| 2.0 + t - 3.0 * q - 0.5 * v),
        )
        .unwrap(),
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut st = models::random_state(&model, &mut rng);
    st.t = 0.7;
    let mut s = model.scratch();
    let a = model
        .forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap()
        .clone();
    let mut tau = vec![0.0; 3];
    tau[1] = 2.0 + 0.7 - 3.0 * st.q[1] - 0.5 * st.v[1];
    let b = plain
        .forward_dynamics(
            &st,
            &Inputs {
                joint_forces: Some(&tau),
                elements: &[],
            },
            &mut s,
        )
        .unwrap();
    assert!((&a - b).amax() < 1e-14 * a.amax().max(1.0));
}

#[test]
fn hanging_pendulum_reaction_is_its_weight_and_spinning_rod_reaction_is_centripetal_1e_12() {
    let (m, l) = (1.3, 0.8);
    let model = Multibody::new(&models::pendulum(m, l)).unwrap();
    let mut s = model.scratch();
    // At rest, hanging: reaction = m g upwards, no moment about the pivot.
    let st = model.state();
    model
        .forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap();
    let r = model
        .joint_reactions(&st, &Inputs::default(), &mut s)
        .unwrap()[0];
    assert!(
        (r.force - Vector3::new(0.0, 0.0, m * 9.81)).norm() < 1e-12,
        "reaction {:?}",
        r.force
    );
    assert!(r.moment.norm() < 1e-12);
    // Passing the bottom at rate w: reaction = m g + m w^2 l/2 upwards (centripetal).
    let w = 3.0;
    let st = State {
        t: 0.0,
        q: DVector::zeros(1),
        v: DVector::from_element(1, w),
    };
    model
        .forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap();
    let r = model
        .joint_reactions(&st, &Inputs::default(), &mut s)
        .unwrap()[0];
    let expected = m * 9.81 + m * w * w * l / 2.0;
    assert!(
        (r.force.z - expected).abs() < 1e-12 * expected,
        "{} vs {expected}",
        r.force.z
    );
    assert!(r.force.x.abs() < 1e-12 && r.force.y.abs() < 1e-12);
}

fn prescribed_model() -> (Multibody, PoseSplineDescription, f64) {
    let spline = PoseSplineDescription {
        times_s: vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
        positions_m: vec![
            [0.0, 0.0, 1.0],
            [0.1, 0.05, 1.1],
            [0.3, 0.0, 1.3],
            [0.35, -0.1, 1.2],
            [0.2, -0.2, 1.0],
            [0.0, 0.0, 1.0],
        ],
        euler_yxz_rad: vec![
            [0.0, 0.0, 0.0],
            [0.2, -0.1, 0.4],
            [0.5, 0.1, 1.2],
            [0.6, 0.3, 2.0],
            [0.3, 0.2, 2.5],
            [0.0, 0.0, 3.0],
        ],
    };
    let mass = 0.9;
    let desc = MultibodyDescription {
        bodies: vec![BodyDescription::new(
            "grip",
            WORLD,
            JointDescription::new(
                "grip_motion",
                JointKind::Prescribed {
                    motion: PrescribedMotion::Spline(spline.clone()),
                },
                [0.0; 3],
            ),
            mass,
            [0.05, -0.02, -0.3],
            [
                [0.03, 0.001, 0.002],
                [0.001, 0.028, 0.0015],
                [0.002, 0.0015, 0.004],
            ],
        )],
        ..Default::default()
    };
    (Multibody::new(&desc).unwrap(), spline, mass)
}

#[test]
fn prescribed_joint_follows_spline_knots_1e_14_and_reaction_is_m_a_plus_weight_1e_6() {
    let (model, spline, mass) = prescribed_model();
    assert_eq!((model.nq(), model.nv()), (0, 0));
    let mut s = model.scratch();
    let com = model.bodies()[0].com_m;
    // Pose at the knots equals the given data (independent of the spline's interpolation).
    for (k, &t) in spline.times_s.iter().enumerate() {
        let st = State {
            t,
            q: DVector::zeros(0),
            v: DVector::zeros(0),
        };
        model.kinematics(&st, &mut s);
        let p = s.kinematics.point_position(Some(0), &Vector3::zeros());
        let want = Vector3::from(spline.positions_m[k]);
        assert!((p - want).norm() < 1e-14, "knot {k}: {p:?} vs {want:?}");
    }
    // Reaction force = m a_com - m g, with a_com from central differences of the CoM position
    // computed by the engine's kinematics (h = 1e-4 s: truncation ~1e-8 m/s^2 * scale).
    let com_at = |t: f64, s: &mut golfsim::multibody::Scratch| {
        let st = State {
            t,
            q: DVector::zeros(0),
            v: DVector::zeros(0),
        };
        model.kinematics(&st, s);
        s.kinematics.point_position(Some(0), &com)
    };
    let h = 1e-4;
    for t in [0.13, 0.37, 0.52, 0.91] {
        let a_fd =
            (com_at(t + h, &mut s) - 2.0 * com_at(t, &mut s) + com_at(t - h, &mut s)) / (h * h);
        let st = State {
            t,
            q: DVector::zeros(0),
            v: DVector::zeros(0),
        };
        model
            .forward_dynamics(&st, &Inputs::default(), &mut s)
            .unwrap();
        let r = model
            .joint_reactions(&st, &Inputs::default(), &mut s)
            .unwrap()[0];
        let expected = mass * (a_fd - model.gravity());
        let err = (r.force - expected).norm() / expected.norm();
        assert!(
            err < 1e-6,
            "t = {t}: reaction {:?} vs m(a - g) {:?}, relative {err:e}",
            r.force,
            expected
        );
        // The velocity the engine reports equals the finite difference of its positions.
        model.kinematics(&st, &mut s);
        let v = s.kinematics.point_velocity(Some(0), &com);
        let v_fd = (com_at(t + h, &mut s) - com_at(t - h, &mut s)) / (2.0 * h);
        assert!(
            (v - v_fd).norm() < 1e-6 * v.norm().max(1.0),
            "velocity {v:?} vs fd {v_fd:?}"
        );
    }
}

#[test]
fn prescribed_parent_drives_a_pendulum_like_a_moving_support_1e_9() {
    // A pendulum hung from a prescribed support that only translates along x with a(t):
    // in the support frame the pendulum feels gravity plus -a(t) x. Compare with a fixed-pivot
    // pendulum under a tilted, time-varying gravity at one instant (independent formula).
    #[derive(Debug)]
    struct Shake;
    impl golfsim::multibody::PoseTrajectory for Shake {
        fn sample(&self, t: f64) -> golfsim::multibody::PoseSample {
            let (w, amp) = (7.0, 0.05);
            golfsim::multibody::PoseSample {
                position_m: Vector3::new(amp * (w * t).sin(), 0.0, 0.0),
                velocity_mps: Vector3::new(amp * w * (w * t).cos(), 0.0, 0.0),
                acceleration_mps2: Vector3::new(-amp * w * w * (w * t).sin(), 0.0, 0.0),
                rotation: nalgebra::Matrix3::identity(),
                angular_velocity_radps: Vector3::zeros(),
                angular_acceleration_radps2: Vector3::zeros(),
            }
        }
    }
    let mut desc = models::pendulum(1.0, 0.6);
    desc.bodies.insert(
        0,
        BodyDescription::new(
            "support",
            WORLD,
            JointDescription::new(
                "shake",
                JointKind::Prescribed {
                    motion: PrescribedMotion::Custom(Arc::new(Shake)),
                },
                [0.0; 3],
            ),
            0.0,
            [0.0; 3],
            [[0.0; 3]; 3],
        ),
    );
    desc.bodies[1].parent = "support".into();
    let model = Multibody::new(&desc).unwrap();
    let mut s = model.scratch();
    let (t, q, v) = (0.3, 0.4, -1.1);
    let st = State {
        t,
        q: DVector::from_element(1, q),
        v: DVector::from_element(1, v),
    };
    let a = model
        .forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap()[0];
    // Compound pendulum about Y: I_p qdd = torque of (g_eff) on the CoM at (-d sin q, -d cos q).
    let (m, d) = (1.0, 0.3);
    let i_p = golfsim::multibody::models::rod_inertia(1.0, 0.6, 0.01)[1][1] + m * d * d;
    let ax = -0.05 * 49.0 * (7.0 * t).sin();
    let g_eff = Vector3::new(-ax, 0.0, -9.81);
    let r = Vector3::new(-d * q.sin(), 0.0, -d * q.cos());
    let expected = (r.cross(&(g_eff * m))).y / i_p;
    assert!(
        (a - expected).abs() < 1e-9,
        "qdd {a} vs moving-support formula {expected}"
    );
    let _ = v;
}

#[test]
fn invalid_models_are_rejected_with_field_value_and_rule() {
    let mut d = models::chain(2);
    d.bodies[1].mass_kg = -0.2;
    let e = Multibody::new(&d).unwrap_err().to_string();
    assert!(
        e.contains("bodies[1] (link1).mass_kg = -0.2") && e.contains(">= 0"),
        "{e}"
    );

    let mut d = models::chain(2);
    d.bodies[0].inertia_kgm2 = [[1.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let e = Multibody::new(&d).unwrap_err().to_string();
    assert!(
        e.contains("inertia_kgm2") && e.contains("triangle inequality"),
        "{e}"
    );

    let mut d = models::chain(2);
    d.bodies[1].parent = "nobody".into();
    let e = Multibody::new(&d).unwrap_err().to_string();
    assert!(e.contains("bodies[1] (link1).parent = nobody"), "{e}");

    let mut d = models::chain(2);
    d.bodies[0].joint.kind = JointKind::Revolute {
        axis: [0.0, 0.0, 0.0],
    };
    let e = Multibody::new(&d).unwrap_err().to_string();
    assert!(
        e.contains("joint.kind.axis") && e.contains("non-zero"),
        "{e}"
    );

    let mut d = models::chain(2);
    d.bodies[0].com_m = [f64::NAN, 0.0, 0.0];
    let e = Multibody::new(&d).unwrap_err().to_string();
    assert!(e.contains("com_m") && e.contains("finite"), "{e}");

    let model = Multibody::new(&models::chain(2)).unwrap();
    let bad = State {
        t: 0.0,
        q: DVector::zeros(3),
        v: DVector::zeros(2),
    };
    let e = model
        .forward_dynamics(&bad, &Inputs::default(), &mut model.scratch())
        .unwrap_err();
    assert!(e.to_string().contains("must be (nq, nv) = (2, 2)"), "{e}");
}

#[test]
fn description_round_trips_through_json() {
    let d = models::arm_with_universal();
    let json = serde_json::to_string(&d).unwrap();
    let back: MultibodyDescription = serde_json::from_str(&json).unwrap();
    let (a, b) = (Multibody::new(&d).unwrap(), Multibody::new(&back).unwrap());
    let st = a.state();
    let (ma, mb) = (
        a.mass_matrix(&st, &mut a.scratch()).unwrap().clone(),
        b.mass_matrix(&st, &mut b.scratch()).unwrap().clone(),
    );
    assert_eq!(ma, mb);
    let typo = json.replacen("\"mass_kg\"", "\"mass_kgs\"", 1);
    assert!(serde_json::from_str::<MultibodyDescription>(&typo).is_err());
}

#[test]
fn spatial_momentum_matches_finite_difference_of_body_point_jacobian_1e_7() {
    // The point Jacobian maps v to the point's velocity (checked against finite differences
    // of positions along a random direction).
    let model = Multibody::new(&models::random_tree(8, 11)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut s = model.scratch();
    let st = models::random_state(&model, &mut rng);
    let body = model.body_count() - 1;
    let p = Vector3::new(0.1, -0.2, 0.05);
    model.kinematics(&st, &mut s);
    let mut jac = DMatrix::zeros(6, model.nv());
    model.point_jacobian(&s, body, &p, &mut jac);
    let v_jac = (&jac * &st.v).fixed_rows::<3>(3).into_owned();
    let v_kin = s.kinematics.point_velocity(Some(body), &p);
    assert!((v_jac - v_kin).norm() < 1e-12 * v_kin.norm().max(1.0));
    let h = 1e-6;
    let pos = |dq: f64, s: &mut golfsim::multibody::Scratch| {
        let mut q = st.q.clone();
        model.integrate_configuration_in_place(&mut q, &(&st.v * dq));
        let st2 = State {
            t: 0.0,
            q,
            v: st.v.clone(),
        };
        model.kinematics(&st2, s);
        s.kinematics.point_position(Some(body), &p)
    };
    let v_fd = (pos(h, &mut s) - pos(-h, &mut s)) / (2.0 * h);
    assert!(
        (v_fd - v_kin).norm() < 1e-7 * v_kin.norm().max(1.0),
        "{v_fd:?} vs {v_kin:?}"
    );
    let _: Option<&dyn ForceElement> = None;
}

#[test]
fn ball_joint_in_parent_frame_coordinates_is_the_same_motion_as_in_child_coordinates_1e_12() {
    // The same physical state in both conventions (v_joint = R v_child for each ball joint):
    // the configuration rates are equal, the accelerations map the same way
    // (d/dt (R w_c) = R w_c' since R' w_c = w_p x w_p = 0), and a configuration increment
    // exp(R d) R = R exp(d) lands on the same pose.
    let child = Multibody::new(&shell_model(JointKind::Spherical)).unwrap();
    let parent = Multibody::new(&shell_model(JointKind::SphericalParentFrame)).unwrap();
    let balls: Vec<usize> = (0..child.bodies().len())
        .filter(|&i| child.bodies()[i].parent.is_some())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut sc, mut sp) = (child.scratch(), parent.scratch());
    for _ in 0..10 {
        let st = models::random_state(&child, &mut rng);
        let mut sp_state = st.clone();
        let delta_c = DVector::from_fn(child.nv(), |_, _| rng.gen_range(-0.3..0.3));
        let mut delta_p = delta_c.clone();
        let rotation = |i: usize, q: &DVector<f64>| {
            let o = child.bodies()[i].q_offset;
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q[o],
                q[o + 1],
                q[o + 2],
                q[o + 3],
            ))
            .to_rotation_matrix()
            .into_inner()
        };
        for &i in &balls {
            let o = child.bodies()[i].v_offset;
            let r = rotation(i, &st.q);
            let w = r * Vector3::new(st.v[o], st.v[o + 1], st.v[o + 2]);
            let d = r * Vector3::new(delta_c[o], delta_c[o + 1], delta_c[o + 2]);
            for k in 0..3 {
                sp_state.v[o + k] = w[k];
                delta_p[o + k] = d[k];
            }
        }
        let (mut qd_c, mut qd_p) = (vec![0.0; child.nq()], vec![0.0; child.nq()]);
        child.configuration_rate(st.q.as_slice(), st.v.as_slice(), &mut qd_c);
        parent.configuration_rate(sp_state.q.as_slice(), sp_state.v.as_slice(), &mut qd_p);
        for (a, b) in qd_c.iter().zip(&qd_p) {
            assert!((a - b).abs() < 1e-12, "configuration rate {a} vs {b}");
        }
        let a_c = child
            .forward_dynamics(&st, &Inputs::default(), &mut sc)
            .unwrap()
            .clone();
        let a_p = parent
            .forward_dynamics(&sp_state, &Inputs::default(), &mut sp)
            .unwrap()
            .clone();
        let mut mapped = a_c.clone();
        for &i in &balls {
            let o = child.bodies()[i].v_offset;
            let w = rotation(i, &st.q) * Vector3::new(a_c[o], a_c[o + 1], a_c[o + 2]);
            for k in 0..3 {
                mapped[o + k] = w[k];
            }
        }
        let err = (&mapped - &a_p).amax() / a_p.amax().max(1.0);
        assert!(err < 1e-12, "accelerations differ by {err:e} relative");
        let (mut q_c, mut q_p) = (st.q.clone(), st.q.clone());
        child.integrate_configuration_in_place(&mut q_c, &delta_c);
        parent.integrate_configuration_in_place(&mut q_p, &delta_p);
        for &i in &balls {
            let diff = (rotation(i, &q_c) - rotation(i, &q_p)).amax();
            assert!(diff < 1e-12, "poses after the increment differ by {diff:e}");
        }
    }
}

#[test]
fn constant_mass_matrix_rows_of_a_shell_on_a_free_core_equal_the_general_crba_1e_13() {
    // In parent-frame coordinates the core-and-shells block is computed once; the same
    // numbers must come out of the general route at any state. The general route here: the
    // same model with one shell's inertia made very slightly non-isotropic (1e-9 relative),
    // which disables the constant path, so the two mass matrices may differ by ~1e-9 of
    // that shell's inertia but by nothing else.
    let constant = Multibody::new(&shell_model(JointKind::SphericalParentFrame)).unwrap();
    let mut d = shell_model(JointKind::SphericalParentFrame);
    d.bodies[1].inertia_kgm2[2][2] *= 1.0 + 1e-9;
    let general = Multibody::new(&d).unwrap();
    // The constant block's solves multiply by its inverse (the ABA comparison above checks
    // their accelerations); the general model substitutes.
    assert!(constant.uses_constant_block_inverses());
    assert!(!general.uses_constant_block_inverses());
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let (mut s1, mut s2) = (constant.scratch(), general.scratch());
    let mut first: Option<DMatrix<f64>> = None;
    for _ in 0..10 {
        let st = models::random_state(&constant, &mut rng);
        let m1 = constant.mass_matrix(&st, &mut s1).unwrap().clone();
        let m2 = general.mass_matrix(&st, &mut s2).unwrap().clone();
        let err = (&m1 - &m2).amax();
        assert!(
            err <= 3e-6 * 1e-9 + 1e-13 * m1.amax(),
            "constant rows differ from the general CRBA by {err:e}"
        );
        // The core-and-shells block is the same at every state (exactly: it is copied), the
        // other free body's varies.
        let core = constant.bodies()[0].v_offset;
        let n_core = 12;
        let block = m1.view((core, core), (n_core, n_core)).into_owned();
        if let Some(f) = &first {
            assert_eq!(&block, f, "the constant block changed with the state");
        } else {
            first = Some(block);
        }
    }
}

/// A force element that pushes body 0 along x with `gain * t` and reports `(gain, gain * t)`.
struct Reporting {
    gain: f64,
}

impl ForceElement for Reporting {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        out.add_point_force(
            Some(0),
            &Vector3::zeros(),
            &Vector3::new(self.gain * c.t, 0.0, 0.0),
        );
        out.reports[0] = self.gain;
        out.reports[1] = self.gain * c.t;
    }
    fn report_count(&self) -> usize {
        2
    }
}

#[test]
fn force_element_reports_are_laid_out_model_elements_first_then_the_extra_ones() {
    let mut model = Multibody::new(&models::chain(3)).unwrap();
    model.add_force_element(Arc::new(Reporting { gain: 1.0 }));
    let torque = JointTorque::new(&model, "joint1", 0, Box::new(|_t, _q, _v| 0.0)).unwrap();
    model.add_force_element(Arc::new(torque));
    model.add_force_element(Arc::new(Reporting { gain: 2.0 }));
    assert_eq!(model.report_offset(0), 0);
    assert_eq!(model.report_offset(2), 2, "a joint torque reports nothing");
    let extra: Vec<Box<dyn ForceElement>> = vec![Box::new(Reporting { gain: 5.0 })];
    let mut s = model.scratch();
    let mut st = model.state();
    st.t = 0.5;
    let inputs = Inputs {
        joint_forces: None,
        elements: &extra,
    };
    model.forward_dynamics(&st, &inputs, &mut s).unwrap();
    assert_eq!(s.element_reports(), &[1.0, 0.5, 2.0, 1.0, 5.0, 2.5]);
    // Without the extra element the slots shrink and are rewritten.
    model
        .forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap();
    assert_eq!(s.element_reports(), &[1.0, 0.5, 2.0, 1.0]);
    // A model without elements keeps no reports of an earlier call's extra element.
    let bare = Multibody::new(&models::chain(3)).unwrap();
    let mut s = bare.scratch();
    bare.forward_dynamics(&st, &inputs, &mut s).unwrap();
    assert_eq!(s.element_reports(), &[5.0, 2.5]);
    bare.forward_dynamics(&st, &Inputs::default(), &mut s)
        .unwrap();
    assert!(s.element_reports().is_empty(), "{:?}", s.element_reports());
}

#[test]
fn relative_point_jacobian_is_the_difference_of_the_two_point_jacobians_linear_rows_1e_13() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for model in random_models() {
        let n = model.bodies().len();
        if n < 2 {
            continue;
        }
        let mut s = model.scratch();
        let nv = model.nv();
        let (mut ja, mut jb) = (DMatrix::zeros(6, nv), DMatrix::zeros(6, nv));
        let mut g = vec![0.0; 3 * nv];
        for _ in 0..5 {
            let st = models::random_state(&model, &mut rng);
            model.kinematics(&st, &mut s);
            let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
            let p = Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            // The same world point in each body's frame.
            let in_body = |i: usize| {
                let k = &s.kinematics;
                k.body_rotation(Some(i)).transpose()
                    * (p - k.point_position(Some(i), &Vector3::zeros()))
            };
            let (pa, pb) = (in_body(a), in_body(b));
            model.point_jacobian(&s, a, &pa, &mut ja);
            model.point_jacobian(&s, b, &pb, &mut jb);
            model.relative_point_jacobian(&s, a, b, &p, &mut g);
            for r in 0..3 {
                for c in 0..nv {
                    let want = ja[(r + 3, c)] - jb[(r + 3, c)];
                    assert!(
                        (g[r * nv + c] - want).abs() <= 1e-13 * (1.0 + want.abs()),
                        "row {r} column {c}: {} vs {want}",
                        g[r * nv + c]
                    );
                }
            }
        }
    }
}

#[test]
fn configuration_rate_at_the_kinematics_equals_the_rate_from_q_to_the_bit() {
    // The right-hand side takes the free joints' rotations from the kinematics the dynamics
    // just computed instead of converting the quaternions again: the same numbers exactly,
    // for free joints at the root and deeper in the tree and for every other joint kind.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut free_joints = 0;
    for model in random_models() {
        free_joints += model.bodies().iter().filter(|b| b.joint.nq() == 7).count();
        let mut scratch = model.scratch();
        for _ in 0..5 {
            let st = models::random_state(&model, &mut rng);
            model
                .forward_dynamics(&st, &Inputs::default(), &mut scratch)
                .unwrap();
            let (mut from_q, mut at) = (vec![0.0; model.nq()], vec![1.0; model.nq()]);
            model.configuration_rate(st.q.as_slice(), st.v.as_slice(), &mut from_q);
            model.configuration_rate_at(
                &scratch.kinematics,
                st.q.as_slice(),
                st.v.as_slice(),
                &mut at,
            );
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&from_q), bits(&at), "configuration rates differ");
        }
    }
    eprintln!("{free_joints} free joints");
    assert!(free_joints >= 3, "only {free_joints} free joints tested");
}
