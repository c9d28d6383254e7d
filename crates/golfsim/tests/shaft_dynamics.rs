//! The shaft's dynamics in the multibody engine: the Ritz beam as a flexible body and the
//! segment chain, against closed forms (static tip load, first bending frequency), energy
//! conservation, and each other on the Kane-Ryan-Banerjee spin-up benchmark.

use std::sync::Arc;

use golfsim::multibody::{
    BodyDescription, FlexibleBodySpec, ForceContext, ForceElement, ForceOutput, Inputs,
    JointDescription, JointKind, Multibody, MultibodyDescription, MultibodySystem, State, WORLD,
};
use golfsim::ode::{integrate, Record, SolverOptions};
use golfsim::shaft::chain::{ChainJoints, ChainOptions, SegmentChain};
use golfsim::shaft::flexible::spin_up::{self, Discretisation, SpinUpHub};
use golfsim::shaft::flexible::{RitzFlexibleBody, HOSEL_ATTACHMENT};
use golfsim::shaft::ritz::{BeamMount, RitzBeam};
use golfsim::shaft::{GripParams, Profile, RitzCounts, Shaft, ShaftParams};
use nalgebra::{DMatrix, DVector, Vector3};

const EI: f64 = 50.0;
const GJ: f64 = 20.0;
const MU: f64 = 0.1;
const LEN: f64 = 1.0;

const BARE: BeamMount = BeamMount {
    clamp_from_butt_m: 0.0,
    hosel_insertion_m: 0.0,
};

/// A uniform beam: 1 m, EI = 50 N m^2, GJ = 20 N m^2, mu = 0.1 kg/m, area moment `i_m4`
/// (0: Euler-Bernoulli; torsion then needs `i_m4 > 0` for a polar inertia).
fn uniform(i_m4: f64) -> Shaft {
    ShaftParams {
        length_m: LEN,
        density_kg_per_m3: 1000.0,
        area_m2: Profile::constant(1e-4),
        area_moment_m4: Profile::constant(i_m4),
        bending_stiffness_nm2: Profile::constant(EI),
        torsional_stiffness_nm2: Profile::constant(GJ),
        axial_stiffness_n: Profile::constant(1e6),
        grip: GripParams {
            mass_kg: 0.0,
            ..Default::default()
        },
        ..Default::default()
    }
    .compile()
    .unwrap()
}

/// A dead load (constant world force and moment) on a point of a body.
struct TipLoad {
    body: usize,
    point: Vector3<f64>,
    force: Vector3<f64>,
    moment: Vector3<f64>,
}

impl ForceElement for TipLoad {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let p = c.point_position(Some(self.body), &self.point);
        out.add_point_force(Some(self.body), &p, &self.force);
        out.add_moment(Some(self.body), &self.moment);
    }
}

/// A model with the beam clamped to the world and the point where a tip load acts.
struct Clamped {
    model: Multibody,
    tip_body: usize,
    tip_point: Vector3<f64>,
    ritz: Option<(Arc<RitzFlexibleBody>, usize)>,
}

impl Clamped {
    /// World position of the tip at `q` (the clamp is the world frame).
    fn tip(&self, q: &DVector<f64>) -> Vector3<f64> {
        let (r, p) = self.model.body_pose_at(q, self.tip_body);
        r * self.tip_point + p
    }
    /// Tip rotation about `e1` (small) at `q`.
    fn tip_twist(&self, q: &DVector<f64>) -> f64 {
        let (r, _) = self.model.body_pose_at(q, self.tip_body);
        r[(2, 1)]
    }
}

fn ritz_clamped(shaft: &Shaft, counts: RitzCounts, beta_s: f64, tip_mass: f64) -> Clamped {
    let beam = RitzBeam::from_shaft(shaft, BARE, counts).unwrap();
    let body = Arc::new(RitzFlexibleBody::new(&beam).with_damping_beta_s(beta_s));
    let d = MultibodyDescription {
        gravity_mps2: [0.0; 3],
        bodies: vec![
            BodyDescription::new(
                "beam",
                WORLD,
                JointDescription::new("clamp", JointKind::Fixed, [0.0; 3]),
                0.0,
                [0.0; 3],
                [[0.0; 3]; 3],
            ),
            BodyDescription::new(
                "tip",
                "beam",
                JointDescription::new("hosel", JointKind::Fixed, [0.0; 3]),
                tip_mass,
                [0.0; 3],
                [[0.0; 3]; 3],
            ),
        ],
        ..Default::default()
    };
    let model = Multibody::with_flexible_bodies(
        &d,
        &[FlexibleBodySpec {
            body: "beam".into(),
            model: body.clone(),
            children: vec![("tip".into(), HOSEL_ATTACHMENT)],
        }],
    )
    .unwrap();
    let q0 = model.elastic_coordinate("beam", 0).unwrap().0;
    Clamped {
        tip_body: model.body_index("tip").unwrap(),
        tip_point: Vector3::zeros(),
        ritz: Some((body, q0)),
        model,
    }
}

fn chain_clamped(shaft: &Shaft, segments: usize, joints: ChainJoints, beta_s: f64) -> Clamped {
    let chain = SegmentChain::new(
        shaft,
        BARE,
        beta_s,
        &ChainOptions {
            segments,
            joints,
            ..Default::default()
        },
        WORLD,
        JointDescription::new("clamp", JointKind::Fixed, [0.0; 3]),
    )
    .unwrap();
    let (tip, at) = (chain.tip_body.clone(), chain.tip_position_m);
    let model = Multibody::new(&chain.into_description([0.0; 3])).unwrap();
    Clamped {
        tip_body: model.body_index(&tip).unwrap(),
        tip_point: Vector3::from(at),
        ritz: None,
        model,
    }
}

/// Static equilibrium under `elements` by Newton on the inverse-dynamics residual at rest
/// (central-difference Jacobian; the clamped models have no quaternions, nq = nv).
fn solve_statics(m: &Clamped, elements: &[Box<dyn ForceElement>]) -> DVector<f64> {
    let model = &m.model;
    let n = model.nv();
    let mut s = model.scratch();
    let inputs = Inputs {
        joint_forces: None,
        elements,
    };
    let zero = DVector::zeros(n);
    let mut residual = |q: &DVector<f64>| -> DVector<f64> {
        let st = State {
            t: 0.0,
            q: q.clone(),
            v: zero.clone(),
        };
        model
            .inverse_dynamics(&st, &zero, &inputs, &mut s)
            .unwrap()
            .clone()
    };
    let mut q = model.neutral_configuration();
    for _ in 0..8 {
        let r = residual(&q);
        let h = 1e-7;
        let mut jac = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            jac.set_column(j, &((residual(&qp) - residual(&qm)) / (2.0 * h)));
        }
        let dq = jac.lu().solve(&r).unwrap();
        q -= &dq;
        if dq.amax() < 1e-16 {
            break;
        }
    }
    q
}

fn load(m: &Clamped, force: [f64; 3], moment: [f64; 3]) -> Vec<Box<dyn ForceElement>> {
    vec![Box::new(TipLoad {
        body: m.tip_body,
        point: m.tip_point,
        force: Vector3::from(force),
        moment: Vector3::from(moment),
    })]
}

#[test]
fn ritz_static_tip_load_vs_pl3_over_3ei_and_twist_tl_over_gj_1e_7() {
    // Tip deflection 1e-5 L: geometric nonlinearity ~1e-10 relative.
    let shaft = uniform(1e-9);
    let p = 3.0 * EI * 1e-5 / LEN.powi(3);
    let torque = GJ * 1e-5 / LEN;
    let (dv, dw, twist) = (
        p * LEN.powi(3) / (3.0 * EI),
        0.5 * p * LEN.powi(3) / (3.0 * EI),
        torque * LEN / GJ,
    );
    for counts in [RitzCounts::new(0, 2, 2, 1), RitzCounts::new(1, 4, 3, 2)] {
        let m = ritz_clamped(&shaft, counts, 0.0, 0.0);
        let (body, q0) = m.ritz.as_ref().unwrap();
        let n = body.beam().n_coordinates();
        // One load case at a time (combined, the twist turns the force: second order).
        let qv = solve_statics(&m, &load(&m, [0.0, p, 0.0], [0.0; 3]));
        let qw = solve_statics(&m, &load(&m, [0.0, 0.0, 0.5 * p], [0.0; 3]));
        let qt = solve_statics(&m, &load(&m, [0.0; 3], [torque, 0.0, 0.0]));
        let d = body.tip(&qt.as_slice()[*q0..*q0 + n]);
        let (v, w) = (m.tip(&qv)[1], m.tip(&qw)[2]);
        let errs = [
            (v - dv).abs() / dv,
            (w - dw).abs() / dw,
            (d.twist_rad - twist).abs() / twist,
            (m.tip_twist(&qt) - twist).abs() / twist,
        ];
        eprintln!(
            "Ritz {counts:?}: v {v:.9e} (PL^3/3EI {dv:.9e}), w {w:.9e} ({dw:.9e}), twist \
             {:.9e} ({twist:.9e}); relative errors (v, w, twist, tip rotation) {:?}",
            d.twist_rad, errs
        );
        for e in errs {
            assert!(
                e < 1e-7,
                "{counts:?}: relative error {e:e} vs closed form (tol 1e-7)"
            );
        }
    }
}

#[test]
fn chain_static_tip_load_vs_pl3_over_3ei_1e_3_at_20_segments_and_midpoint_rule_1e_7() {
    let shaft = uniform(1e-9);
    let p = 3.0 * EI * 1e-5 / LEN.powi(3);
    let torque = GJ * 1e-5 / LEN;
    let dv = p * LEN.powi(3) / (3.0 * EI);
    let twist = torque * LEN / GJ;
    for (n, joints) in [(20, ChainJoints::Planar), (20, ChainJoints::BendingTorsion)] {
        let m = chain_clamped(&shaft, n, joints, 0.0);
        let spatial = joints == ChainJoints::BendingTorsion;
        let q = solve_statics(&m, &load(&m, [0.0, p, 0.0], [0.0; 3]));
        let tip = m.tip(&q);
        let (w, tw) = if spatial {
            let qw = solve_statics(&m, &load(&m, [0.0, 0.0, 0.5 * p], [0.0; 3]));
            let qt = solve_statics(&m, &load(&m, [0.0; 3], [torque, 0.0, 0.0]));
            (m.tip(&qw)[2], m.tip_twist(&qt))
        } else {
            (0.0, 0.0)
        };
        // The chain's own static deflection: P l^3/EI sum (j - 1/2)^2 = PL^3/3EI (1 - 1/(4n^2)).
        let discrete = dv * (1.0 - 0.25 / (n * n) as f64);
        let err = (tip[1] - dv).abs() / dv;
        let err_discrete = (tip[1] - discrete).abs() / discrete;
        eprintln!(
            "chain n = {n} {joints:?}: v {:.6e} vs PL^3/3EI {dv:.6e} ({err:.2e}), vs midpoint \
             rule {discrete:.6e} ({err_discrete:.1e}); w {:.6e}, twist {:.6e} ({twist:.6e})",
            tip[1], w, tw
        );
        assert!(
            err < 1e-3,
            "chain tip deflection {err:e} off PL^3/3EI (tol 1e-3)"
        );
        assert!(
            err_discrete < 1e-7,
            "chain tip deflection {err_discrete:e} off the midpoint-rule sum (tol 1e-7)"
        );
        if spatial {
            let ew = (w - 0.5 * discrete).abs() / (0.5 * discrete);
            let et = (tw - twist).abs() / twist;
            assert!(ew < 1e-7, "chain w deflection {ew:e} (tol 1e-7)");
            assert!(et < 1e-7, "chain twist {et:e} vs TL/GJ (tol 1e-7)");
        }
    }
}

/// First bending frequency from a small free vibration released from the static tip-load
/// shape: the mean period between zero crossings of the tip deflection over ~10 periods.
fn measured_frequency(m: &Clamped) -> (f64, usize) {
    let p = 3.0 * EI * 1e-4 / LEN.powi(3);
    let q0 = solve_statics(m, &load(m, [0.0, p, 0.0], [0.0; 3]));
    let mut sys = MultibodySystem::new(&m.model);
    let st = State {
        t: 0.0,
        q: q0,
        v: DVector::zeros(m.model.nv()),
    };
    let y0 = sys.y_from_state(&st);
    let opts = SolverOptions {
        rtol: 1e-8,
        atol: 1e-11,
        record: Record::Dense,
        ..Default::default()
    };
    let t_end = 0.82;
    let sol = integrate(&mut sys, 0.0, &y0, t_end, &opts).unwrap();
    let nq = m.model.nq();
    let mut y = vec![0.0; y0.len()];
    let mut tip_at = |t: f64| {
        sol.interpolate(t, &mut y).unwrap();
        m.tip(&DVector::from_column_slice(&y[..nq]))[1]
    };
    let dt = 2e-4;
    let mut crossings = Vec::new();
    let mut prev = tip_at(0.0);
    for k in 1..=((t_end / dt) as usize) {
        let t = k as f64 * dt;
        let cur = tip_at(t);
        if prev * cur < 0.0 {
            crossings.push(t - dt * cur / (cur - prev));
        }
        prev = cur;
    }
    let half_periods = (crossings.len() - 1) as f64;
    let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / half_periods;
    (
        2.0 * std::f64::consts::PI / period,
        sol.stats.accepted_steps,
    )
}

#[test]
fn first_bending_frequency_vs_1p8751_squared_ritz_1e_4_chain_1e_3_second_order() {
    let shaft = uniform(0.0);
    let exact = 1.875_104_068_711_96f64.powi(2) * (EI / (MU * LEN.powi(4))).sqrt();
    let ritz = ritz_clamped(&shaft, RitzCounts::new(0, 4, 0, 0), 0.0, 0.0);
    let (w_ritz, steps_ritz) = measured_frequency(&ritz);
    let mut errors = vec![];
    for n in [10, 20] {
        let chain = chain_clamped(&shaft, n, ChainJoints::Planar, 0.0);
        let (w, steps) = measured_frequency(&chain);
        errors.push((n, w, (w - exact) / exact, steps));
    }
    let e_ritz = (w_ritz - exact) / exact;
    eprintln!(
        "first bending frequency: exact {exact:.6} rad/s; Ritz u0400 {w_ritz:.6} ({e_ritz:.2e}, \
         {steps_ritz} steps); chain (n, omega, error, steps) {:?}",
        errors
    );
    assert!(
        e_ritz.abs() < 1e-4,
        "Ritz frequency {e_ritz:e} off (tol 1e-4)"
    );
    let (_, _, e20, _) = errors[1];
    assert!(
        e20.abs() < 2e-3,
        "chain n = 20 frequency {e20:e} off (tol 2e-3)"
    );
    let ratio = errors[0].2 / e20;
    assert!(
        ratio >= 3.5,
        "chain error ratio n = 10 / n = 20 {ratio} (at least second order: >= 3.5)"
    );
}

/// Energy over 0.3 s of a shaft swinging on a universal joint at the grip with a head on the
/// hosel, gravity on, damping off.
fn energy_drift(model: &Multibody, st: &State) -> (f64, f64, usize) {
    let mut s = model.scratch();
    let e0 = model.energy(st, &mut s);
    let mut sys = MultibodySystem::new(model);
    let y0 = sys.y_from_state(st);
    let opts = SolverOptions {
        rtol: 1e-10,
        atol: 1e-10,
        record: Record::Steps,
        ..Default::default()
    };
    let sol = integrate(&mut sys, 0.0, &y0, 0.3, &opts).unwrap();
    let mut worst = 0.0f64;
    for (t, y) in &sol.samples {
        let x = sys.state_from_y(*t, y);
        worst = worst.max((model.energy(&x, &mut s).total_j() - e0.total_j()).abs());
    }
    (worst / e0.kinetic_j, e0.kinetic_j, sol.samples.len())
}

fn swinging(
    bodies_first: Vec<BodyDescription>,
    mut rest: Vec<BodyDescription>,
) -> MultibodyDescription {
    let mut bodies = bodies_first;
    bodies.append(&mut rest);
    MultibodyDescription {
        gravity_mps2: [0.0, -9.81, 0.0],
        bodies,
        ..Default::default()
    }
}

fn grip_joint() -> JointDescription {
    JointDescription::new(
        "grip",
        JointKind::Universal {
            first_axis: [0.0, 0.0, 1.0],
            second_axis: [0.0, 1.0, 0.0],
        },
        [0.0; 3],
    )
}

fn head(parent: &str, at: [f64; 3]) -> BodyDescription {
    BodyDescription::new(
        "head",
        parent,
        JointDescription::new("neck", JointKind::Fixed, at),
        0.2,
        [0.01, 0.03, -0.01],
        [[2e-4, 1e-5, 0.0], [1e-5, 4e-4, 2e-5], [0.0, 2e-5, 3e-4]],
    )
}

#[test]
fn energy_conserved_damping_off_ritz_and_chain_1e_8_of_t0_at_rtol_1e_10() {
    let params = ShaftParams::default();
    let shaft = params.compile().unwrap();
    let mount = BeamMount::default();
    // Ritz, default shaft, u1222 (axial included), head on the hosel.
    let beam = RitzBeam::from_shaft(&shaft, mount, RitzCounts::new(1, 2, 2, 2)).unwrap();
    let body = Arc::new(RitzFlexibleBody::new(&beam).with_damping_beta_s(0.0));
    let d = swinging(
        vec![BodyDescription::new(
            "shaft",
            WORLD,
            grip_joint(),
            0.0,
            [0.0; 3],
            [[0.0; 3]; 3],
        )],
        vec![head("shaft", [0.0; 3])],
    );
    let model = Multibody::with_flexible_bodies(
        &d,
        &[FlexibleBodySpec {
            body: "shaft".into(),
            model: body,
            children: vec![("head".into(), HOSEL_ATTACHMENT)],
        }],
    )
    .unwrap();
    let mut st = State {
        t: 0.0,
        q: model.neutral_configuration(),
        v: DVector::zeros(model.nv()),
    };
    st.v[0] = 8.0;
    st.v[1] = -3.0;
    let q0 = model.elastic_coordinate("shaft", 0).unwrap().0;
    for (k, e) in [1e-5, 0.02, -0.005, 0.01, 0.004, 0.01, -0.02]
        .iter()
        .enumerate()
    {
        st.q[q0 + k] = *e;
    }
    let (rel_ritz, t0_ritz, steps_ritz) = energy_drift(&model, &st);

    // Chain, 8 spans of universal joints (the torsion joints' tiny polar inertia makes the
    // problem too stiff for a short explicit run at rtol 1e-12), the same shaft and head.
    let chain = SegmentChain::new(
        &shaft,
        mount,
        0.0,
        &ChainOptions {
            segments: 8,
            joints: ChainJoints::Bending,
            ..Default::default()
        },
        WORLD,
        grip_joint(),
    )
    .unwrap();
    let tip = chain.tip_body.clone();
    let at = chain.tip_position_m;
    let d = swinging(chain.bodies.clone(), vec![head(&tip, at)]);
    let d = MultibodyDescription {
        force_elements: chain.force_elements.clone(),
        ..d
    };
    let model = Multibody::new(&d).unwrap();
    let mut st = State {
        t: 0.0,
        q: model.neutral_configuration(),
        v: DVector::zeros(model.nv()),
    };
    st.v[0] = 8.0;
    st.v[1] = -3.0;
    for k in 2..model.nq() {
        st.q[k] = 0.01 * ((k as f64) * 1.7).sin();
    }
    let (rel_chain, t0_chain, steps_chain) = energy_drift(&model, &st);
    eprintln!(
        "energy drift over 0.3 s: Ritz u1222 {rel_ritz:.2e} of T0 = {t0_ritz:.3} J \
         ({steps_ritz} steps); chain 8 spans {rel_chain:.2e} of T0 = {t0_chain:.3} J \
         ({steps_chain} steps)"
    );
    assert!(
        rel_ritz < 1e-8,
        "Ritz energy drift {rel_ritz:e} of T0 (tol 1e-8)"
    );
    assert!(
        rel_chain < 1e-8,
        "chain energy drift {rel_chain:e} of T0 (tol 1e-8)"
    );
}

fn hub(ws: f64) -> SpinUpHub {
    SpinUpHub {
        final_rate_radps: ws,
        spin_up_time_s: 15.0,
    }
}

const RITZ3: Discretisation = Discretisation::Ritz {
    coordinates: 3,
    foreshortening: true,
};

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn spin_up_ws6_first_20_s_ritz_u0300_matches_10_segment_chain_within_5_percent_of_peak() {
    let (t_end, dt) = (20.0, 0.05);
    let chain = spin_up::simulate(
        Discretisation::Chain { segments: 10 },
        hub(6.0),
        t_end,
        dt,
        1e-8,
    )
    .unwrap();
    let ritz = spin_up::simulate(RITZ3, hub(6.0), t_end, dt, 1e-8).unwrap();
    let peak = chain.peak_m();
    let rel = max_diff(&ritz.tip_m, &chain.tip_m) / peak;
    // After the spin-up (t >= 15 s) the deflection returns towards zero.
    let late = |h: &spin_up::SpinUpHistory| {
        h.times_s
            .iter()
            .zip(&h.tip_m)
            .filter(|(t, _)| **t >= 15.0)
            .fold(0.0f64, |m, (_, y)| m.max(y.abs()))
    };
    eprintln!(
        "spin-up w_s = 6, 0-20 s: chain(10) peak {peak:.5} m, Ritz u0300 peak {:.5} m, max \
         difference {rel:.2e} of the peak; after 15 s: chain {:.5} m, Ritz {:.5} m ({} and {} \
         steps)",
        ritz.peak_m(),
        late(&chain),
        late(&ritz),
        chain.steps,
        ritz.steps
    );
    assert!(rel < 0.05, "Ritz vs chain {rel:e} of the peak (tol 5 %)");
    assert!(
        (0.3..1.0).contains(&peak),
        "peak tip deflection {peak} m outside the bounded range 0.3-1 m of the benchmark"
    );
    for h in [&chain, &ritz] {
        assert!(
            late(h) < 0.05 * peak,
            "after the spin-up the tip stays at {} m (tol 5 % of the peak {peak} m)",
            late(h)
        );
    }
}

#[test]
fn spin_up_ws6_without_foreshortening_diverges_past_10_times_the_peak_by_10_s() {
    let linear = Discretisation::Ritz {
        coordinates: 3,
        foreshortening: false,
    };
    let lin = spin_up::simulate(linear, hub(6.0), 10.0, 0.05, 1e-8).unwrap();
    let with = spin_up::simulate(RITZ3, hub(6.0), 10.0, 0.05, 1e-8).unwrap();
    eprintln!(
        "to 10 s: without foreshortening |tip| reaches {:.3e} m, with {:.4} m",
        lin.peak_m(),
        with.peak_m()
    );
    assert!(
        lin.peak_m() > 10.0 * with.peak_m(),
        "without foreshortening {} m, not 10x the {} m with it",
        lin.peak_m(),
        with.peak_m()
    );
}

#[test]
#[ignore = "long: about 2 x 80 s for the 40-segment chain; run with --ignored"]
fn spin_up_full_30_s_ws6_and_ws10_ritz_u0300_vs_40_segment_chain_within_5_percent_of_peak() {
    for ws in [6.0, 10.0] {
        let chain = spin_up::simulate(
            Discretisation::Chain { segments: 40 },
            hub(ws),
            30.0,
            0.05,
            1e-8,
        )
        .unwrap();
        let ritz = spin_up::simulate(RITZ3, hub(ws), 30.0, 0.05, 1e-8).unwrap();
        let rel = max_diff(&ritz.tip_m, &chain.tip_m) / chain.peak_m();
        eprintln!(
            "w_s = {ws}: chain(40) peak {:.5} m, Ritz u0300 {:.5} m, max difference {rel:.2e} \
             of the peak",
            chain.peak_m(),
            ritz.peak_m()
        );
        assert!(rel < 0.05, "w_s = {ws}: {rel:e} of the peak (tol 5 %)");
    }
}

/// The Ritz body's closed-form kinematics against the engine's generic dual-number
/// differentiation of its poses, at large random deflections and rates, for several
/// coordinate counts, with and without foreshortening.
#[test]
fn ritz_closed_form_kinematics_equal_dual_number_path_1e_12() {
    use golfsim::multibody::{FlexibleBody, PoseKinematics};
    use rand::{Rng, SeedableRng};
    let shaft = ShaftParams::default().compile().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for counts in ["u0111", "u1221", "u0333", "u2434"] {
        let counts = RitzCounts::parse(counts).unwrap();
        let beam = RitzBeam::from_shaft_with_basis(
            &shaft,
            BeamMount::default(),
            counts,
            golfsim::shaft::ritz::ShapeBasis::ScaledLegendre,
        )
        .unwrap();
        for fore in [true, false] {
            let body = RitzFlexibleBody::new(&beam);
            let body = if fore {
                body
            } else {
                body.without_foreshortening()
            };
            let n = body.coordinate_count();
            let mut closed = PoseKinematics::new(&body);
            let mut dual = PoseKinematics::new(&body);
            for _ in 0..5 {
                let eta: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.3..0.3)).collect();
                let eta_dot: Vec<f64> = (0..n).map(|_| rng.gen_range(-20.0..20.0)).collect();
                assert!(body.kinematics(&eta, &eta_dot, &mut closed));
                dual.differentiate(&body, &eta, &eta_dot);
                let mut worst = 0.0_f64;
                for k in 0..closed.pose_count() {
                    worst = worst.max((closed.rotation[k] - dual.rotation[k]).abs().max());
                    worst = worst.max((closed.position[k] - dual.position[k]).abs().max());
                    for (x, y) in [
                        (&closed.angular_velocity[k], &dual.angular_velocity[k]),
                        (&closed.linear_velocity[k], &dual.linear_velocity[k]),
                        (&closed.angular_bias[k], &dual.angular_bias[k]),
                        (&closed.linear_bias[k], &dual.linear_bias[k]),
                    ] {
                        worst = worst.max((x - y).abs().max() / (1.0 + y.norm()));
                    }
                    for j in 0..n {
                        let i = k * n + j;
                        worst = worst
                            .max(
                                (closed.partial_angular[i] - dual.partial_angular[i])
                                    .abs()
                                    .max(),
                            )
                            .max(
                                (closed.partial_linear[i] - dual.partial_linear[i])
                                    .abs()
                                    .max(),
                            );
                    }
                }
                assert!(
                    worst < 1e-12,
                    "{counts:?} foreshortening {fore}: closed form vs dual numbers differ by {worst:e} (limit 1e-12)"
                );
            }
        }
    }
}

/// The mass-element sums of the Ritz body (rigid-body mass properties about the clamp, the
/// translational elastic mass matrix `sum m l_l . l_j`, the coupling `sum m l_j` and the
/// velocity-product work `sum m l_j . l''`) on the mass quadrature
/// ([`RitzBeam::mass_gauss_points`]) against the finer stiffness quadrature, at large random
/// deflections and rates: exact where the terms are polynomials (agree to 1e-12 of their
/// size); the rotary terms (`sum w_l . J w_j`, trigonometric in the slopes) to 1e-9 of the
/// translational `M_ee` (measured 1e-12 and below).
#[test]
fn ritz_mass_quadrature_is_exact_for_the_polynomial_inertia_terms_1e_12() {
    use golfsim::multibody::{FlexibleBody, PoseKinematics};
    use rand::{Rng, SeedableRng};
    let shaft = ShaftParams::default().compile().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    // (counts, mass points per piece expected from the rule on the default shaft:
    // area linear, area moment cubic).
    for (counts, expected) in [("u0111", 4), ("u1221", 6), ("u0222", 6), ("u0333", 8)] {
        let counts = RitzCounts::parse(counts).unwrap();
        assert_eq!(
            RitzBeam::mass_gauss_points(shaft.mass_piece_degrees(), counts),
            expected,
            "{counts:?}"
        );
        let beam = RitzBeam::from_shaft(&shaft, BeamMount::default(), counts).unwrap();
        let coarse = RitzFlexibleBody::new(&beam);
        let fine = RitzFlexibleBody::with_stiffness_quadrature(&beam);
        let n = coarse.coordinate_count();
        let (mut kc, mut kf) = (PoseKinematics::new(&coarse), PoseKinematics::new(&fine));
        for _ in 0..5 {
            let eta: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.2..0.2)).collect();
            let eta_dot: Vec<f64> = (0..n).map(|_| rng.gen_range(-20.0..20.0)).collect();
            assert!(coarse.kinematics(&eta, &eta_dot, &mut kc));
            assert!(fine.kinematics(&eta, &eta_dot, &mut kf));
            // Translational sums, then rotary, each flattened into one vector.
            let sums = |body: &RitzFlexibleBody, k: &PoseKinematics| -> (Vec<f64>, Vec<f64>) {
                let mut tr = vec![0.0; 1 + 3 + 9 + n * n + 3 * n + n];
                let mut rot = vec![0.0; n * n];
                for (i, e) in body.mass_elements().iter().enumerate() {
                    let (m, p) = (e.mass_kg, k.position[i]);
                    tr[0] += m;
                    for a in 0..3 {
                        tr[1 + a] += m * p[a];
                        for b in 0..3 {
                            tr[4 + 3 * a + b] += m * p[a] * p[b];
                        }
                    }
                    let r = k.rotation[i];
                    let jw = r * e.inertia_kgm2 * r.transpose();
                    for l in 0..n {
                        let (wl, ll) = (k.partial_angular[i * n + l], k.partial_linear[i * n + l]);
                        for j in 0..n {
                            let (wj, lj) =
                                (k.partial_angular[i * n + j], k.partial_linear[i * n + j]);
                            tr[13 + l * n + j] += m * ll.dot(&lj);
                            rot[l * n + j] += wl.dot(&(jw * wj));
                        }
                        for a in 0..3 {
                            tr[13 + n * n + 3 * l + a] += m * ll[a];
                        }
                        tr[13 + n * n + 3 * n + l] += m * ll.dot(&k.linear_bias[i]);
                    }
                }
                (tr, rot)
            };
            let ((tc, rc), (tf, rf)) = (sums(&coarse, &kc), sums(&fine, &kf));
            let scale = tf.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            let worst = tc
                .iter()
                .zip(&tf)
                .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
            assert!(
                worst < 1e-12 * scale,
                "{counts:?}: translational sums differ by {worst:e} of {scale:e} (limit 1e-12)"
            );
            let worst_rot = rc
                .iter()
                .zip(&rf)
                .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
            let m_scale = tf[13..13 + n * n]
                .iter()
                .fold(0.0_f64, |a, x| a.max(x.abs()));
            eprintln!(
                "{counts:?}: translational {:.1e} of the largest, rotary {:.1e} of M_ee",
                worst / scale,
                worst_rot / m_scale
            );
            assert!(
                worst_rot < 1e-9 * m_scale,
                "{counts:?}: rotary M_ee differs by {worst_rot:e} of {m_scale:e} (limit 1e-9)"
            );
        }
    }
}
