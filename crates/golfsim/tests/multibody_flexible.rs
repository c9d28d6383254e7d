//! Flexible bodies in the multibody engine: a flexible body that is exactly a rigid
//! revolute-prismatic chain with springs against that chain built from rigid bodies (two
//! independent routes), and a Rayleigh cantilever with a rigid tip body (conservation,
//! dissipation, forward/inverse consistency, spin stiffening against its closed form).

use std::sync::Arc;

use golfsim::multibody::models::{self, ElasticCantilever};
use golfsim::multibody::{
    BodyDescription, ConstraintDescription, Dual2, DualPose, FlexibleBody, FlexibleBodySpec,
    ForceElementDescription, Inputs, JointDescription, JointKind, MassElement, Multibody,
    MultibodyDescription, MultibodySystem, PoseSample, PoseTrajectory, PrescribedMotion, State,
    WORLD,
};
use golfsim::ode::{integrate, Record, SolverOptions};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tight() -> SolverOptions {
    SolverOptions {
        rtol: 1e-12,
        atol: 1e-12,
        record: Record::Steps,
        ..Default::default()
    }
}

fn sym(a: [f64; 6]) -> Matrix3<f64> {
    Matrix3::new(a[0], a[3], a[4], a[3], a[1], a[5], a[4], a[5], a[2])
}

fn arr(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

fn c3(v: [f64; 3]) -> [Dual2; 3] {
    v.map(Dual2::constant)
}

/// Geometry of the revolute-prismatic reference.
#[derive(Clone, Debug)]
struct Chain {
    pivot: [f64; 3],
    rev_axis: [f64; 3],
    com1: [f64; 3],
    m1: f64,
    j1: Matrix3<f64>,
    slide_axis: [f64; 3],
    com2: [f64; 3],
    m2: f64,
    j2: Matrix3<f64>,
    tip_at: [f64; 3],
    k: [f64; 2],
    c: [f64; 2],
}

impl Chain {
    fn new() -> Self {
        let n = |v: [f64; 3]| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / l, v[1] / l, v[2] / l]
        };
        Self {
            pivot: [0.1, -0.05, 0.2],
            rev_axis: n([0.3, 1.0, -0.2]),
            com1: [0.15, 0.02, -0.03],
            m1: 0.7,
            j1: sym([0.011, 0.009, 0.006, 0.001, -0.0005, 0.0007]),
            slide_axis: n([1.0, 0.2, 0.1]),
            com2: [0.05, -0.04, 0.02],
            m2: 0.4,
            j2: sym([0.004, 0.005, 0.003, -0.0004, 0.0002, 0.0006]),
            tip_at: [0.12, 0.03, 0.0],
            k: [35.0, 420.0],
            c: [0.3, 2.5],
        }
    }
}

/// The chain as a flexible body with coordinates (angle, slide).
struct ChainFlex {
    g: Chain,
    elements: [MassElement; 2],
}

impl FlexibleBody for ChainFlex {
    fn coordinate_count(&self) -> usize {
        2
    }
    fn mass_elements(&self) -> &[MassElement] {
        &self.elements
    }
    fn attachment_count(&self) -> usize {
        1
    }
    fn poses(&self, eta: &[Dual2], out: &mut [DualPose]) {
        let g = &self.g;
        let b1 = DualPose::translation(c3(g.pivot))
            .compose(&DualPose::rotation_about(&g.rev_axis, eta[0]));
        out[0] = b1.compose(&DualPose::translation(c3(g.com1)));
        let a = g.slide_axis;
        let b2 = b1.compose(&DualPose::translation([
            eta[1] * a[0],
            eta[1] * a[1],
            eta[1] * a[2],
        ]));
        out[1] = b2.compose(&DualPose::translation(c3(g.com2)));
        out[2] = b2.compose(&DualPose::translation(c3(g.tip_at)));
    }
    fn generalized_forces(&self, eta: &[f64], eta_dot: &[f64], out: &mut [f64]) {
        for j in 0..2 {
            out[j] = -self.g.k[j] * eta[j] - self.g.c[j] * eta_dot[j];
        }
    }
    fn strain_energy(&self, eta: &[f64]) -> f64 {
        0.5 * (self.g.k[0] * eta[0] * eta[0] + self.g.k[1] * eta[1] * eta[1])
    }
}

const BASE_MASS: f64 = 1.3;
const TIP_MASS: f64 = 0.25;

fn base_body() -> BodyDescription {
    BodyDescription::new(
        "base",
        WORLD,
        JointDescription::new("free", JointKind::Free, [0.0; 3]),
        BASE_MASS,
        [0.02, -0.01, 0.03],
        arr(&sym([0.02, 0.03, 0.025, 0.002, 0.001, -0.003])),
    )
}

fn tip_body(parent: &str, at: [f64; 3]) -> BodyDescription {
    BodyDescription::new(
        "tip",
        parent,
        JointDescription::new(
            "tip_hinge",
            JointKind::Revolute {
                axis: [0.0, 0.6, 0.8],
            },
            at,
        ),
        TIP_MASS,
        [0.03, 0.01, -0.02],
        arr(&sym([0.0008, 0.0006, 0.0005, 0.0001, 0.00005, -0.0001])),
    )
}

fn tip_constraint(with: bool) -> Vec<ConstraintDescription> {
    if !with {
        return Vec::new();
    }
    vec![ConstraintDescription::PointCoincident {
        name: "tip_to_world".into(),
        body_a: "tip".into(),
        point_a_m: [0.05, 0.0, 0.0],
        body_b: WORLD.into(),
        point_b_m: [0.3, 0.1, 0.2],
    }]
}

/// The rigid twin: base -rev-> b1 -prism-> b2 -rev-> tip, springs on rev and prism.
fn rigid_chain(constrained: bool) -> Multibody {
    let g = Chain::new();
    let d = MultibodyDescription {
        bodies: vec![
            base_body(),
            BodyDescription::new(
                "b1",
                "base",
                JointDescription::new("rev", JointKind::Revolute { axis: g.rev_axis }, g.pivot),
                g.m1,
                g.com1,
                arr(&g.j1),
            ),
            BodyDescription::new(
                "b2",
                "b1",
                JointDescription::new(
                    "slide",
                    JointKind::Prismatic { axis: g.slide_axis },
                    [0.0; 3],
                ),
                g.m2,
                g.com2,
                arr(&g.j2),
            ),
            tip_body("b2", g.tip_at),
        ],
        force_elements: vec![
            ForceElementDescription::JointSpringDamper {
                name: "k_rev".into(),
                joint: "rev".into(),
                coordinate: 0,
                stiffness: g.k[0],
                damping: g.c[0],
                rest_position: 0.0,
            },
            ForceElementDescription::JointSpringDamper {
                name: "k_slide".into(),
                joint: "slide".into(),
                coordinate: 0,
                stiffness: g.k[1],
                damping: g.c[1],
                rest_position: 0.0,
            },
        ],
        constraints: tip_constraint(constrained),
        ..Default::default()
    };
    Multibody::new(&d).unwrap()
}

/// The same chain with base carrying the two coordinates as a flexible body.
fn flexible_chain(constrained: bool) -> Multibody {
    let g = Chain::new();
    let elements = [
        MassElement {
            mass_kg: g.m1,
            inertia_kgm2: g.j1,
        },
        MassElement {
            mass_kg: g.m2,
            inertia_kgm2: g.j2,
        },
    ];
    let d = MultibodyDescription {
        bodies: vec![base_body(), tip_body("base", [0.0; 3])],
        constraints: tip_constraint(constrained),
        ..Default::default()
    };
    Multibody::with_flexible_bodies(
        &d,
        &[FlexibleBodySpec {
            body: "base".into(),
            model: Arc::new(ChainFlex { g, elements }),
            children: vec![("tip".into(), 0)],
        }],
    )
    .unwrap()
}

fn rel_diff(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn flexible_chain_equals_rigid_revolute_prismatic_chain_mass_matrix_accelerations_reactions_1e_12()
{
    let rigid = rigid_chain(false);
    let flex = flexible_chain(false);
    assert_eq!((rigid.nq(), rigid.nv()), (flex.nq(), flex.nv()));
    let (mut sr, mut sf) = (rigid.scratch(), flex.scratch());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = [0.0f64; 5];
    for _ in 0..20 {
        let st = models::random_state(&rigid, &mut rng);
        let tau = DVector::from_fn(rigid.nv(), |_, _| rng.gen_range(-3.0..3.0));
        let inputs = Inputs {
            joint_forces: Some(tau.as_slice()),
            elements: &[],
        };
        let mr = rigid.mass_matrix(&st, &mut sr).unwrap().clone();
        let mf = flex.mass_matrix(&st, &mut sf).unwrap().clone();
        worst[0] = worst[0].max((&mr - &mf).amax() / mr.amax());
        let ar = rigid
            .forward_dynamics(&st, &inputs, &mut sr)
            .unwrap()
            .clone();
        let af = flex
            .forward_dynamics(&st, &inputs, &mut sf)
            .unwrap()
            .clone();
        worst[1] = worst[1].max(rel_diff(&af, &ar));
        // The tip's joint reaction: its joint sits on the flexible body's attachment frame.
        let rr = rigid.joint_reactions(&st, &inputs, &mut sr).unwrap()[3];
        let rf = flex.joint_reactions(&st, &inputs, &mut sf).unwrap()[1];
        let scale = rr.to_vector().amax();
        worst[2] = worst[2].max((rr.to_vector() - rf.to_vector()).amax() / scale);
        let (er, ef) = (rigid.energy(&st, &mut sr), flex.energy(&st, &mut sf));
        worst[3] = worst[3].max(
            ((er.total_j() - ef.total_j()).abs() + (er.kinetic_j - ef.kinetic_j).abs())
                / er.kinetic_j.abs(),
        );
        let (hr, hf) = (rigid.momentum(&st, &mut sr), flex.momentum(&st, &mut sf));
        worst[4] = worst[4].max((hr.to_vector() - hf.to_vector()).amax() / hr.to_vector().amax());
    }
    eprintln!(
        "flexible vs rigid chain: mass matrix {:.2e}, accelerations {:.2e}, tip reaction {:.2e}, \
         energy {:.2e}, momentum {:.2e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
    let names = [
        "mass matrix",
        "accelerations",
        "tip joint reaction",
        "energy",
        "momentum",
    ];
    for (w, n) in worst.iter().zip(names) {
        assert!(
            *w < 1e-12,
            "{n}: flexible vs rigid twin differ by {w:e} relative (tol 1e-12)"
        );
    }
}

#[test]
fn flexible_chain_with_loop_constraint_through_attachment_equals_rigid_twin_1e_11() {
    let rigid = rigid_chain(true);
    let flex = flexible_chain(true);
    let (mut sr, mut sf) = (rigid.scratch(), flex.scratch());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut worst = 0.0f64;
    let mut worst_lambda = 0.0f64;
    for _ in 0..10 {
        let st = models::random_state(&rigid, &mut rng);
        let ar = rigid
            .forward_dynamics(&st, &Inputs::default(), &mut sr)
            .unwrap()
            .clone();
        let af = flex
            .forward_dynamics(&st, &Inputs::default(), &mut sf)
            .unwrap()
            .clone();
        worst = worst.max(rel_diff(&af, &ar));
        worst_lambda = worst_lambda.max(rel_diff(sf.multipliers(), sr.multipliers()));
    }
    eprintln!("constrained: accelerations {worst:.2e}, multipliers {worst_lambda:.2e}");
    assert!(
        worst < 1e-11,
        "accelerations differ by {worst:e} (tol 1e-11)"
    );
    assert!(
        worst_lambda < 1e-11,
        "multipliers differ by {worst_lambda:e} (tol 1e-11)"
    );
}

#[test]
fn flexible_chain_trajectory_equals_rigid_twin_over_2_s_1e_9() {
    let rigid = rigid_chain(false);
    let flex = flexible_chain(false);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let st = models::random_state(&rigid, &mut rng);
    let mut sys_r = MultibodySystem::new(&rigid);
    let mut sys_f = MultibodySystem::new(&flex);
    let opts = tight();
    let y0 = sys_r.y_from_state(&st);
    let sol_r = integrate(&mut sys_r, 0.0, &y0, 2.0, &opts).unwrap();
    let sol_f = integrate(&mut sys_f, 0.0, &y0, 2.0, &opts).unwrap();
    let (yr, yf) = (
        &sol_r.samples.last().unwrap().1,
        &sol_f.samples.last().unwrap().1,
    );
    let mut worst = 0.0f64;
    for k in 0..yr.len() {
        worst = worst.max((yr[k] - yf[k]).abs() / (1.0 + yr[k].abs()));
    }
    eprintln!(
        "trajectory after 2 s: max difference {worst:.2e} ({} vs {} steps)",
        sol_r.samples.len(),
        sol_f.samples.len()
    );
    assert!(worst < 1e-9, "final states differ by {worst:e} (tol 1e-9)");
}

/// A cantilever on a universal joint (spin about world z, pitch about y) carrying a rigid tip
/// body on its tip attachment with a fixed joint (the hosel).
fn cantilever_model(beta_s: f64, coordinates: usize) -> Multibody {
    let beam = ElasticCantilever::new(1.0, 0.3, 2e-6, 40.0, coordinates, beta_s, 6);
    let d = MultibodyDescription {
        bodies: vec![
            BodyDescription::new(
                "shaft",
                WORLD,
                JointDescription::new(
                    "grip",
                    JointKind::Universal {
                        first_axis: [0.0, 0.0, 1.0],
                        second_axis: [0.0, 1.0, 0.0],
                    },
                    [0.0; 3],
                ),
                0.05,
                [-0.02, 0.0, 0.0],
                models::rod_inertia(0.05, 0.04, 0.01),
            ),
            BodyDescription::new(
                "head",
                "shaft",
                JointDescription::new("hosel", JointKind::Fixed, [0.0; 3]),
                0.2,
                [0.02, 0.03, -0.01],
                arr(&sym([2e-4, 4e-4, 3e-4, 2e-5, -1e-5, 3e-5])),
            ),
        ],
        force_elements: vec![ForceElementDescription::JointSpringDamper {
            name: "pitch_spring".into(),
            joint: "grip".into(),
            coordinate: 1,
            stiffness: 30.0,
            damping: 0.0,
            rest_position: 0.0,
        }],
        ..Default::default()
    };
    Multibody::with_flexible_bodies(
        &d,
        &[FlexibleBodySpec {
            body: "shaft".into(),
            model: Arc::new(beam),
            children: vec![("head".into(), 0)],
        }],
    )
    .unwrap()
}

fn cantilever_state(model: &Multibody) -> State {
    let mut st = model.state();
    st.v[0] = 6.0; // spin [rad/s]
    st.q[1] = 0.2;
    st.v[1] = -0.5;
    for k in 0..model.nv() - 2 {
        st.q[2 + k] = 0.03 / (k + 1) as f64;
        st.v[2 + k] = -0.4 / (k + 1) as f64;
    }
    st
}

#[test]
fn cantilever_mass_matrix_symmetric_positive_definite_and_kinetic_energy_matches_elements_1e_12() {
    let mut worst_asym = 0.0f64;
    let mut worst_ke = 0.0f64;
    let mut min_eig = f64::INFINITY;
    for n in [1, 3] {
        let model = cantilever_model(0.0, n);
        let mut s = model.scratch();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..20 {
            let mut st = models::random_state(&model, &mut rng);
            for k in 2..model.nq() {
                st.q[k] *= 0.2; // tip deflections up to 0.3 m on the 1 m beam
            }
            let m = model.mass_matrix(&st, &mut s).unwrap().clone();
            worst_asym = worst_asym.max((&m - m.transpose()).amax() / m.amax());
            let e = m.clone().symmetric_eigenvalues();
            min_eig = min_eig.min(e.min() / e.max());
            let ke_m = 0.5 * st.v.dot(&(&m * &st.v));
            let ke = model.energy(&st, &mut s).kinetic_j;
            worst_ke = worst_ke.max((ke_m - ke).abs() / ke);
        }
    }
    eprintln!(
        "cantilever: asymmetry {worst_asym:.2e}, min eigenvalue ratio {min_eig:.2e}, \
         v^T M v / 2 vs element kinetic energy {worst_ke:.2e}"
    );
    assert!(worst_asym <= 1e-14, "asymmetry {worst_asym:e} (tol 1e-14)");
    assert!(
        min_eig > 0.0,
        "mass matrix not positive definite: {min_eig:e}"
    );
    assert!(worst_ke < 1e-12, "kinetic energy {worst_ke:e} (tol 1e-12)");
}

#[test]
fn cantilever_forward_then_inverse_dynamics_returns_inputs_1e_13_of_the_balance_scale() {
    let model = cantilever_model(0.006, 3);
    let mut s = model.scratch();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut worst, mut worst_abs, mut largest) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..20 {
        let mut st = models::random_state(&model, &mut rng);
        for k in 2..model.nq() {
            st.q[k] *= 0.2;
        }
        let tau = DVector::from_fn(model.nv(), |_, _| rng.gen_range(-2.0..2.0));
        let inputs = Inputs {
            joint_forces: Some(tau.as_slice()),
            elements: &[],
        };
        let a = model
            .forward_dynamics(&st, &inputs, &mut s)
            .unwrap()
            .clone();
        // The balance tau = M vdot + h - Q_elastic: a backward-stable solve leaves a residual
        // of round-off times |M| |vdot| + |h| + |tau|.
        let h = s.bias_forces().amax();
        let scale = tau.amax() + h + model.mass_matrix(&st, &mut s).unwrap().amax() * a.amax();
        let back = model
            .inverse_dynamics(&st, &a, &Inputs::default(), &mut s)
            .unwrap();
        worst_abs = worst_abs.max((back - &tau).amax());
        worst = worst.max((back - &tau).amax() / scale);
        largest = largest.max(scale);
    }
    eprintln!(
        "cantilever ID(FD(tau)) - tau: {worst_abs:.2e} absolute, {worst:.2e} of \
         |tau| + |h| + |M| |vdot| (up to {largest:.1})"
    );
    assert!(
        worst < 1e-13,
        "ID(FD(tau)) differs from tau by {worst:e} of |tau| + |h| + |M| |vdot| (tol 1e-13)"
    );
    assert!(
        worst_abs < 1e-9,
        "ID(FD(tau)) - tau = {worst_abs:e} absolute (tol 1e-9)"
    );
}

#[test]
fn cantilever_conserves_energy_over_3_s_to_1e_8_of_initial_kinetic_energy_at_rtol_1e_12() {
    let model = cantilever_model(0.0, 2);
    let st = cantilever_state(&model);
    let mut s = model.scratch();
    let e0 = model.energy(&st, &mut s);
    let mut sys = MultibodySystem::new(&model);
    let y0 = sys.y_from_state(&st);
    let sol = integrate(&mut sys, 0.0, &y0, 3.0, &tight()).unwrap();
    let mut worst = 0.0f64;
    let mut peak_tip = 0.0f64;
    for (t, y) in &sol.samples {
        let x = sys.state_from_y(*t, y);
        worst = worst.max((model.energy(&x, &mut s).total_j() - e0.total_j()).abs());
        peak_tip = peak_tip.max((x.q[2] + x.q[3]).abs());
    }
    let rel = worst / e0.kinetic_j;
    eprintln!(
        "cantilever energy drift over 3 s: {rel:.2e} of T0 = {:.4} J ({} steps, peak tip \
         deflection {peak_tip:.4} m)",
        e0.kinetic_j,
        sol.samples.len()
    );
    assert!(rel < 1e-8, "energy drift {rel:e} of T0 (tol 1e-8)");
}

#[test]
fn cantilever_damping_dissipates_monotonically_at_rate_eta_dot_beta_k_eta_dot_1e_6() {
    let beta = 0.006;
    let model = cantilever_model(beta, 2);
    let beam = ElasticCantilever::new(1.0, 0.3, 2e-6, 40.0, 2, beta, 6);
    let st = cantilever_state(&model);
    let mut s = model.scratch();
    let mut sys = MultibodySystem::new(&model);
    let y0 = sys.y_from_state(&st);
    let sol = integrate(&mut sys, 0.0, &y0, 3.0, &tight()).unwrap();
    let e_start = model.energy(&st, &mut s).total_j();
    let mut last = e_start;
    let mut worst_rise = 0.0f64;
    for (t, y) in &sol.samples {
        let e = model.energy(&sys.state_from_y(*t, y), &mut s).total_j();
        worst_rise = worst_rise.max(e - last);
        last = e;
    }
    // Power balance at the initial state: dE/dt along the flow (central differences of the
    // engine's energy over +-h of the engine's own state derivative) = -eta' beta K eta'.
    let n = y0.len();
    let mut dydt = vec![0.0; n];
    golfsim::ode::OdeSystem::rhs(&mut sys, 0.0, &y0, &mut dydt);
    let h = 1e-5;
    let at = |sgn: f64, s: &mut golfsim::multibody::Scratch| {
        let y: Vec<f64> = (0..n).map(|k| y0[k] + sgn * h * dydt[k]).collect();
        let mut x = sys.state_from_y(sgn * h, &y);
        // Renormalising is not needed: the universal joint has no quaternion.
        x.t = 0.0;
        model.energy(&x, s).total_j()
    };
    let de_dt = (at(1.0, &mut s) - at(-1.0, &mut s)) / (2.0 * h);
    let k = beam.stiffness();
    let ed = DVector::from_column_slice(&st.v.as_slice()[2..4]);
    let dissipation = -beta * ed.dot(&(k * &ed));
    let rel = (de_dt - dissipation).abs() / dissipation.abs();
    eprintln!(
        "damped cantilever: energy {e_start:.6} -> {last:.6} J over 3 s, largest rise \
         {worst_rise:.2e} J; dE/dt {de_dt:.8} vs -eta' beta K eta' {dissipation:.8} W \
         (relative {rel:.2e})"
    );
    assert!(
        worst_rise <= 1e-10 * e_start.abs(),
        "energy rose by {worst_rise:e} J between steps (tol 1e-10 of E0)"
    );
    assert!(
        last < e_start - 1e-3,
        "no dissipation: {e_start} -> {last} J"
    );
    assert!(rel < 1e-6, "power balance off by {rel:e} (tol 1e-6)");
}

/// A hub spinning at a constant rate about world z.
#[derive(Debug)]
struct Spin(f64);

impl PoseTrajectory for Spin {
    fn sample(&self, t: f64) -> PoseSample {
        let (s, c) = (self.0 * t).sin_cos();
        PoseSample {
            position_m: Vector3::zeros(),
            velocity_mps: Vector3::zeros(),
            acceleration_mps2: Vector3::zeros(),
            rotation: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            angular_velocity_radps: Vector3::new(0.0, 0.0, self.0),
            angular_acceleration_radps2: Vector3::zeros(),
        }
    }
}

/// `omega^2 = -d eta'' / d eta` of a one-coordinate cantilever on a hub spinning at `spin`
/// in its bending plane, by central differences of the engine's forward dynamics.
fn spinning_frequency_squared(beam: ElasticCantilever, spin: f64) -> f64 {
    let d = MultibodyDescription {
        gravity_mps2: [0.0; 3],
        bodies: vec![BodyDescription::new(
            "beam",
            WORLD,
            JointDescription::new(
                "hub",
                JointKind::Prescribed {
                    motion: PrescribedMotion::Custom(Arc::new(Spin(spin))),
                },
                [0.0; 3],
            ),
            0.0,
            [0.0; 3],
            [[0.0; 3]; 3],
        )],
        ..Default::default()
    };
    let model = Multibody::with_flexible_bodies(
        &d,
        &[FlexibleBodySpec {
            body: "beam".into(),
            model: Arc::new(beam),
            children: vec![],
        }],
    )
    .unwrap();
    let mut s = model.scratch();
    let h = 1e-6;
    let mut acc = |q: f64| {
        let st = State {
            t: 0.3,
            q: DVector::from_element(1, q),
            v: DVector::zeros(1),
        };
        model
            .forward_dynamics(&st, &Inputs::default(), &mut s)
            .unwrap()[0]
    };
    -(acc(h) - acc(-h)) / (2.0 * h)
}

#[test]
fn spinning_cantilever_stiffens_as_closed_form_with_foreshortening_and_softens_without_1e_7() {
    // Uniform beam, one quadratic shape, root on the spin axis, bending in the spin plane:
    // omega^2 = (4 EI / L^3 + Omega^2 mu L (4/15 - 1/5)) / (mu L / 5 + 4 rhoI / (3 L)).
    // Without foreshortening the 4/15 (centrifugal tension) term is missing
    // (Kane, Ryan and Banerjee 1987): the beam softens and is unstable above its frequency.
    let (l, mu, rho_i, ei): (f64, f64, f64, f64) = (2.0, 1.2, 3e-4, 50.0);
    let m = mu * l / 5.0 + 4.0 * rho_i / (3.0 * l);
    let k = 4.0 * ei / l.powi(3);
    let mut worst = 0.0f64;
    for spin in [0.0, 3.0, 6.0, 10.0] {
        let beam = ElasticCantilever::new(l, mu, rho_i, ei, 1, 0.0, 5);
        let with = spinning_frequency_squared(beam.clone(), spin);
        let without = spinning_frequency_squared(beam.without_foreshortening(), spin);
        let closed_with = (k + spin * spin * mu * l * (4.0 / 15.0 - 0.2)) / m;
        let closed_without = (k - spin * spin * mu * l * 0.2) / m;
        let e1 = (with - closed_with).abs() / closed_with.abs();
        let e2 = (without - closed_without).abs() / closed_without.abs();
        eprintln!(
            "spin {spin:4.1} rad/s: omega^2 {with:.6} (closed {closed_with:.6}), without \
             foreshortening {without:.6} (closed {closed_without:.6})"
        );
        worst = worst.max(e1).max(e2);
    }
    assert!(
        worst < 1e-7,
        "frequency^2 vs closed form: {worst:e} relative (tol 1e-7)"
    );
}

#[test]
fn flexible_validation_names_field_value_and_rule() {
    let g = Chain::new();
    let bad = ChainFlex {
        g,
        elements: [
            MassElement {
                mass_kg: -1.0,
                inertia_kgm2: Matrix3::identity(),
            },
            MassElement {
                mass_kg: 1.0,
                inertia_kgm2: Matrix3::identity() * 0.01,
            },
        ],
    };
    let d = MultibodyDescription {
        bodies: vec![base_body(), tip_body("base", [0.0; 3])],
        ..Default::default()
    };
    let spec = |model: Arc<dyn FlexibleBody>, children: Vec<(String, usize)>| FlexibleBodySpec {
        body: "base".into(),
        model,
        children,
    };
    let e = Multibody::with_flexible_bodies(&d, &[spec(Arc::new(bad), vec![])])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mass_elements[0].mass_kg") && e.contains("-1") && e.contains(">= 0"),
        "{e}"
    );
    let good = || {
        Arc::new(ChainFlex {
            g: Chain::new(),
            elements: [
                MassElement {
                    mass_kg: 1.0,
                    inertia_kgm2: Matrix3::identity() * 0.01,
                },
                MassElement {
                    mass_kg: 1.0,
                    inertia_kgm2: Matrix3::identity() * 0.01,
                },
            ],
        })
    };
    let e = Multibody::with_flexible_bodies(&d, &[spec(good(), vec![("tip".into(), 3)])])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("attachment index must be < attachment_count() = 1"),
        "{e}"
    );
    let e = Multibody::with_flexible_bodies(&d, &[spec(good(), vec![("nobody".into(), 0)])])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nobody") && e.contains("parent is this flexible body"),
        "{e}"
    );
    let model = Multibody::with_flexible_bodies(&d, &[spec(good(), vec![])]).unwrap();
    let mut s = model.scratch();
    let err = model
        .forward_dynamics_aba(&model.state(), &Inputs::default(), &mut s)
        .unwrap_err()
        .to_string();
    assert!(err.contains("flexible"), "{err}");
    assert!(golfsim::multibody::export::to_mjcf(&model, "m").is_err());
    assert_eq!(model.elastic_coordinate("base", 1).unwrap(), (8, 7));
    let _ = DMatrix::<f64>::zeros(1, 1);
}

/// The engine's structured `W` for the Rosenbrock-W method (`MultibodySystem::prepare_w`:
/// the flexible bodies' elastic damping `C`, `W_v = M^-1 (M + h gamma C)`): on the damped
/// cantilever, whose overdamped high modes make it stiff, ROS34PW2 follows Dormand-Prince at
/// rtol 1e-11 to the accuracy its tolerance asks and is not held by those modes.
#[test]
fn damped_cantilever_ros34pw2_with_elastic_w_matches_dp45_and_is_not_stability_limited() {
    use golfsim::ode::Method;
    let model = cantilever_model(0.05, 4);
    let st = cantilever_state(&model);
    let run = |method: Method, rtol: f64| {
        let mut sys = MultibodySystem::new(&model);
        let y0 = sys.y_from_state(&st);
        let opts = SolverOptions {
            rtol,
            atol: rtol,
            method,
            ..Default::default()
        };
        let sol = integrate(&mut sys, 0.0, &y0, 0.3, &opts).unwrap();
        (sol.y.clone(), sol.stats)
    };
    let (reference, ref_stats) = run(Method::DormandPrince45, 1e-11);
    let (w, w_stats) = run(Method::Ros34pw2, 1e-6);
    let (_, e_stats) = run(Method::DormandPrince45, 1e-6);
    let err = w
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = reference.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "damped cantilever 0.3 s: ROS34PW2 1e-6 {w_stats:?} max error {:.2e} of {scale:.3}; \
         DP45 1e-6 {e_stats:?}; reference DP45 1e-11 {ref_stats:?}",
        err
    );
    assert!(
        err < 1e-4 * scale,
        "ROS34PW2 state differs from the DP45 reference by {err:e} (limit 1e-4 of {scale})"
    );
    assert!(
        2 * w_stats.accepted_steps < e_stats.accepted_steps,
        "ROS34PW2 took {} steps, DP45 {} at the same tolerance: the elastic W should free it \
         from the overdamped modes (limit half)",
        w_stats.accepted_steps,
        e_stats.accepted_steps
    );
}
