//! Closed loops: a four-bar linkage (energy and constraint residual over 10 s), a redundant
//! loop shaped like the golfer's torso (three equations of rank two) against its
//! non-redundant twin, and forward/inverse dynamics with constraint forces.

use golfsim::multibody::models;
use golfsim::multibody::{
    BodyDescription, ConstraintDescription, ConstraintOptions, Inputs, JointDescription, JointKind,
    Multibody, MultibodyDescription, MultibodySystem, State, WORLD,
};
use golfsim::ode::{integrate, Record, SolverOptions};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn tight() -> SolverOptions {
    SolverOptions {
        rtol: 1e-11,
        atol: 1e-12,
        record: Record::Steps,
        ..Default::default()
    }
}

fn four_bar_state(model: &Multibody) -> State {
    let (_, q0) = models::four_bar();
    let mut st = State {
        t: 0.0,
        q: DVector::from_column_slice(&q0),
        v: DVector::from_vec(vec![4.0, 0.0, 0.0]),
    };
    model.project(&mut st, &mut model.scratch()).unwrap();
    st
}

#[test]
fn four_bar_conserves_energy_1e_8_and_keeps_residual_below_1e_9_m_over_10_s() {
    let (desc, _) = models::four_bar();
    let model = Multibody::new(&desc).unwrap();
    let st = four_bar_state(&model);
    let mut scratch = model.scratch();
    let r0 = model.constraint_residual(&st, &mut scratch);
    assert!(
        r0.position_m < 1e-12 && r0.velocity_mps < 1e-12,
        "initial state not closed: {r0:?}"
    );
    let e0 = model.energy(&st, &mut scratch);
    let mut sys = MultibodySystem::new(&model);
    let y0 = sys.y_from_state(&st);
    let sol = integrate(&mut sys, 0.0, &y0, 10.0, &tight()).unwrap();
    let mut worst_e = 0.0f64;
    let mut worst_r = 0.0f64;
    for (t, y) in &sol.samples {
        let s = sys.state_from_y(*t, y);
        worst_e = worst_e.max((model.energy(&s, &mut scratch).total_j() - e0.total_j()).abs());
        worst_r = worst_r.max(model.constraint_residual(&s, &mut scratch).position_m);
    }
    let scale = e0.kinetic_j;
    let drift = sys.drift();
    eprintln!(
        "four-bar: {} steps, max |E - E0| / T0 = {:.3e}, residual after projection {:.3e} m (before {:.3e} m), rank {}",
        sol.stats.accepted_steps,
        worst_e / scale,
        worst_r,
        drift.max_before_projection.position_m,
        sys.scratch().constraint_rank()
    );
    // The planar loop's out-of-plane equation is identically satisfied: rank 2 of 3.
    assert_eq!(sys.scratch().constraint_rank(), 2);
    assert!(
        worst_r < 1e-9,
        "constraint residual {worst_r:e} m exceeds 1e-9 m"
    );
    assert!(
        worst_e / scale < 1e-8,
        "energy drift {:e} of the initial kinetic energy exceeds 1e-8",
        worst_e / scale
    );
    // The linkage really moves: the crank swings through more than a radian.
    let (lo, hi) = sol
        .samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, y)| {
            (lo.min(y[0]), hi.max(y[0]))
        });
    assert!(hi - lo > 1.0, "crank range {lo}..{hi} rad");
}

#[test]
fn four_bar_with_baumgarte_only_drifts_but_stays_bounded_1e_6_m() {
    let (mut desc, _) = models::four_bar();
    desc.constraint_options.baumgarte_time_constant_s = Some(0.02);
    let model = Multibody::new(&desc).unwrap();
    let st = four_bar_state(&model);
    let mut sys = MultibodySystem::new(&model);
    sys.projection = false;
    let y0 = sys.y_from_state(&st);
    let opts = SolverOptions {
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    integrate(&mut sys, 0.0, &y0, 10.0, &opts).unwrap();
    let d = sys.drift();
    eprintln!(
        "four-bar, Baumgarte only (T = 0.02 s), rtol 1e-8: max residual {:.3e} m, {:.3e} m/s",
        d.max_before_projection.position_m, d.max_before_projection.velocity_mps
    );
    assert!(
        d.max_before_projection.position_m < 1e-6,
        "Baumgarte-only residual {:e} m",
        d.max_before_projection.position_m
    );
}

#[test]
fn closed_loop_forward_then_inverse_dynamics_returns_inputs_plus_constraint_forces_1e_10() {
    let (desc, _) = models::four_bar();
    let model = Multibody::new(&desc).unwrap();
    let st = four_bar_state(&model);
    let mut s = model.scratch();
    let tau = [1.5, -0.7, 0.3];
    let vdot = model
        .forward_dynamics(
            &st,
            &Inputs {
                joint_forces: Some(&tau),
                elements: &[],
            },
            &mut s,
        )
        .unwrap()
        .clone();
    // Constraint at acceleration level: J vdot + J'v = -Baumgarte terms (zero on the manifold).
    let jv = s.constraint_jacobian() * &vdot;
    let mut jtl = DVector::zeros(3);
    model.constraint_generalized_forces(&s, &mut jtl);
    let id = model
        .inverse_dynamics(&st, &vdot, &Inputs::default(), &mut s)
        .unwrap()
        .clone();
    let err = (id - jtl - DVector::from_column_slice(&tau)).amax();
    assert!(err < 1e-10, "ID(FD) - J^T lambda - tau = {err:e}");
    assert!(jv.norm().is_finite());
}

/// The golfer's torso loop in miniature (02-golfer.md): pelvis about world Z, a universal
/// joint at the lumbar point, the torso about its own tilted axis, and the suprasternale fixed
/// in the world (three equations, rank two). Returns (loop model, twin model, spine tilt).
fn torso_models() -> (Multibody, Multibody, f64) {
    let tilt: f64 = 0.5; // rad, forward towards -Y
    let (hip, lumbar, sternum) = (0.9, 0.1, 0.45);
    let half = tilt / 2.0;
    let tilt_quat = [half.cos(), half.sin(), 0.0, 0.0];
    let pelvis = BodyDescription::new(
        "pelvis",
        WORLD,
        JointDescription::new(
            "pelvis_rotation",
            JointKind::Revolute {
                axis: [0.0, 0.0, 1.0],
            },
            [0.0, 0.0, hip],
        ),
        11.0,
        [0.0, 0.01, 0.05],
        [[0.1, 0.0, 0.0], [0.0, 0.08, 0.0], [0.0, 0.0, 0.12]],
    );
    let torso_body =
        |parent: &str, position: [f64; 3], orientation_wxyz: [f64; 4]| BodyDescription {
            name: "torso".into(),
            parent: parent.into(),
            joint: JointDescription {
                name: "torso_rotation".into(),
                kind: JointKind::Revolute {
                    axis: [0.0, 0.0, 1.0],
                },
                position_m: position,
                orientation_wxyz,
            },
            mass_kg: 30.0,
            com_m: [0.06, -0.02, 0.25],
            inertia_kgm2: [[0.9, 0.02, 0.01], [0.02, 0.7, 0.03], [0.01, 0.03, 0.35]],
        };
    let s_world = Vector3::new(0.0, 0.0, hip + lumbar)
        + nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), tilt)
            * Vector3::new(0.0, 0.0, sternum);
    let looped = MultibodyDescription {
        bodies: vec![
            pelvis.clone(),
            BodyDescription::new(
                "cardan",
                "pelvis",
                JointDescription::new(
                    "lumbar_universal",
                    JointKind::Universal {
                        first_axis: [1.0, 0.0, 0.0],
                        second_axis: [0.0, 1.0, 0.0],
                    },
                    [0.0, 0.0, lumbar],
                ),
                0.0,
                [0.0; 3],
                [[0.0; 3]; 3],
            ),
            torso_body("cardan", [0.0; 3], tilt_quat),
        ],
        constraints: vec![ConstraintDescription::PointCoincident {
            name: "suprasternale_fixed".into(),
            body_a: "torso".into(),
            point_a_m: [0.0, 0.0, sternum],
            body_b: WORLD.into(),
            point_b_m: [s_world.x, s_world.y, s_world.z],
        }],
        constraint_options: ConstraintOptions::default(),
        ..Default::default()
    };
    let twin = MultibodyDescription {
        bodies: vec![
            pelvis,
            torso_body(WORLD, [0.0, 0.0, hip + lumbar], tilt_quat),
        ],
        ..Default::default()
    };
    (
        Multibody::new(&looped).unwrap(),
        Multibody::new(&twin).unwrap(),
        tilt,
    )
}

#[test]
fn redundant_torso_loop_rank_2_of_3_matches_its_non_redundant_twin_1e_8_over_2_s() {
    let (looped, twin, tilt) = torso_models();
    let (w_pelvis, w_torso) = (1.5, -2.0);
    // Twin: pelvis and torso on their own fixed axes.
    let twin_state = State {
        t: 0.0,
        q: DVector::zeros(2),
        v: DVector::from_vec(vec![w_pelvis, w_torso]),
    };
    // Loop: find joint rates giving the same pelvis rate and torso angular velocity.
    let a_t = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), tilt) * Vector3::z();
    let mut s = looped.scratch();
    let mut st = looped.state();
    looped.kinematics(&st, &mut s);
    let torso = looped.body_index("torso").unwrap();
    let mut jac = DMatrix::zeros(6, looped.nv());
    looped.point_jacobian(&s, torso, &Vector3::zeros(), &mut jac);
    let mut a = DMatrix::zeros(4, 4);
    a[(0, 0)] = 1.0;
    a.view_mut((1, 0), (3, 4)).copy_from(&jac.rows(0, 3));
    let w = a_t * w_torso;
    let rhs = DVector::from_vec(vec![w_pelvis, w.x, w.y, w.z]);
    st.v = a.lu().solve(&rhs).unwrap();
    let r0 = looped.constraint_residual(&st, &mut s);
    assert!(
        r0.velocity_mps < 1e-14,
        "initial velocity residual {:e}",
        r0.velocity_mps
    );

    let opts = SolverOptions {
        rtol: 1e-11,
        atol: 1e-12,
        record: Record::Dense,
        ..Default::default()
    };
    let mut sys_loop = MultibodySystem::new(&looped);
    let y0 = sys_loop.y_from_state(&st);
    let sol_loop = integrate(&mut sys_loop, 0.0, &y0, 2.0, &opts).unwrap();
    let mut sys_twin = MultibodySystem::new(&twin);
    let y0t = sys_twin.y_from_state(&twin_state);
    let sol_twin = integrate(&mut sys_twin, 0.0, &y0t, 2.0, &opts).unwrap();
    assert_eq!(
        sys_loop.scratch().constraint_rank(),
        2,
        "three equations of rank two"
    );

    let mut st_twin = twin.scratch();
    let mut worst_rot = 0.0f64;
    let mut worst_pelvis = 0.0f64;
    let mut y = vec![0.0; looped.nq() + looped.nv()];
    let mut yt = vec![0.0; twin.nq() + twin.nv()];
    for k in 0..=40 {
        let t = 0.05 * k as f64;
        sol_loop.interpolate(t, &mut y).unwrap();
        sol_twin.interpolate(t, &mut yt).unwrap();
        let sl = sys_loop.state_from_y(t, &y);
        let stw = sys_twin.state_from_y(t, &yt);
        looped.kinematics(&sl, &mut s);
        twin.kinematics(&stw, &mut st_twin);
        let r_loop: Matrix3<f64> = s.kinematics.body_rotation(Some(torso));
        let r_twin = st_twin.kinematics.body_rotation(Some(1));
        worst_rot = worst_rot.max((r_loop - r_twin).norm());
        worst_pelvis = worst_pelvis.max((sl.q[0] - stw.q[0]).abs());
    }
    let d = sys_loop.drift();
    eprintln!(
        "torso loop: steps loop {} / twin {}, |R_loop - R_twin| max {:.3e}, pelvis angle diff {:.3e} rad, residual {:.3e} m (before projection {:.3e} m)",
        sol_loop.stats.accepted_steps, sol_twin.stats.accepted_steps, worst_rot, worst_pelvis,
        d.max_after_projection.position_m, d.max_before_projection.position_m
    );
    assert!(
        worst_rot < 1e-8,
        "torso orientation differs from the twin by {worst_rot:e}"
    );
    assert!(
        worst_pelvis < 1e-8,
        "pelvis angle differs from the twin by {worst_pelvis:e} rad"
    );
    assert!(d.max_after_projection.position_m < 1e-9);
    // "Runs as well": no more than twice the twin's steps.
    assert!(sol_loop.stats.accepted_steps <= 2 * sol_twin.stats.accepted_steps.max(1));
}

/// The constraint solve's two paths (the pivoted Cholesky factor with the minimum-norm
/// correction, the default; the pseudo-inverse from a Jacobi eigen-decomposition, the
/// reference) on the golfer's own model: 8 coordinates, the torso loop's three equations of
/// rank two, at random configurations and rates projected onto the loop.
#[test]
fn pivoted_cholesky_and_pseudo_inverse_give_the_same_accelerations_and_multipliers_1e_12() {
    use golfsim::club::ClubParams;
    use golfsim::golfer::model::GolferModel;
    use golfsim::golfer::{GolferParams, SwingTimings};
    use rand::{Rng, SeedableRng};
    let golfer = GolferModel::new(
        &GolferParams::default(),
        &ClubParams::default(),
        SwingTimings::default().h_p,
    )
    .unwrap();
    let mb = &golfer.multibody;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut fast, mut reference) = (mb.scratch(), mb.scratch());
    reference.set_reference_constraint_solver(true);
    let mut worst_vdot = 0.0f64;
    let mut worst_lambda = 0.0f64;
    for _ in 0..50 {
        let mut st = mb.state();
        for x in st.q.iter_mut() {
            *x += rng.gen_range(-0.8..0.8);
        }
        for x in st.v.iter_mut() {
            *x = rng.gen_range(-10.0..10.0);
        }
        // On the constraint manifold (position and velocity), where the redundant row's
        // acceleration equation is consistent with the others: off it no multiplier meets
        // all three rows, and the two paths resolve the inconsistency differently (least
        // squares against the pivoted rows exactly).
        mb.project(&mut st, &mut fast).unwrap();
        let a = mb
            .forward_dynamics(&st, &Inputs::default(), &mut fast)
            .unwrap()
            .clone();
        let b = mb
            .forward_dynamics(&st, &Inputs::default(), &mut reference)
            .unwrap()
            .clone();
        assert_eq!(fast.constraint_rank(), 2, "torso loop: rank 2 of 3");
        assert_eq!(reference.constraint_rank(), 2, "torso loop: rank 2 of 3");
        worst_vdot = worst_vdot.max((&a - &b).amax() / b.amax().max(1.0));
        let (la, lb) = (fast.multipliers(), reference.multipliers());
        worst_lambda = worst_lambda.max((la - lb).amax() / lb.amax().max(1.0));
    }
    eprintln!("golfer loop: vdot {worst_vdot:.2e}, multipliers {worst_lambda:.2e} (relative)");
    assert!(
        worst_vdot < 1e-12,
        "accelerations differ by {worst_vdot:e} relative (limit 1e-12)"
    );
    assert!(
        worst_lambda < 1e-12,
        "multipliers differ by {worst_lambda:e} relative (limit 1e-12: both minimum norm)"
    );
}
