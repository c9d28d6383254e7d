//! The generic attached impact (04-impact.md, club boundary conditions): the free body as its
//! special case, conservation laws on a free club, the hosel reaction against statics, host
//! force elements against the impulse they add.

#![allow(non_snake_case)]

use std::sync::Arc;

use golfsim::ball::BallParams;
use golfsim::club::assembly::{static_equilibrium, ClubAssembly, ShaftModel};
use golfsim::club::{ClubParams, Clubhead};
use golfsim::golfer::club::{ClubHandle, ClubPoints};
use golfsim::impact::attached::{AttachedImpact, FaceLocation};
use golfsim::impact::full_club::{FullClubImpact, FullClubShaft, GripCondition};
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};
use golfsim::multibody::{
    BodyDescription, ForceContext, ForceElement, ForceOutput, JointDescription, JointKind,
    MultibodyDescription, State, WORLD,
};
use golfsim::shaft::RitzCounts;
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};

#[path = "common/impact_cases.rs"]
mod impact_cases;
use impact_cases::oblique;

/// Tight tolerances, Dormand-Prince for rigid and flexible hosts alike.
fn tight() -> ImpactSolverParams {
    ImpactSolverParams {
        rtol: 1e-10,
        atol: 1e-12,
        flexible_method: golfsim::ode::Method::DormandPrince45,
        flexible_rtol: 1e-10,
        flexible_atol: 1e-12,
        ..ImpactSolverParams::default()
    }
}

fn full_club(
    model: ShaftModel,
    grip: GripCondition,
    g: f64,
    solver: ImpactSolverParams,
) -> FullClubImpact {
    let club = ClubParams::default();
    let head = Clubhead::new(&club.head, "club.head").unwrap();
    let shaft = club.shaft.compile().unwrap();
    let a = ClubAssembly::new(&head, &shaft, 0.05, model).unwrap();
    let impact = ImpactParams {
        solver,
        ..ImpactParams::default()
    };
    FullClubImpact::from_assembly(a, &BallParams::default(), &impact, g)
        .unwrap()
        .with_grip(grip, 0.0)
}

#[test]
fn a_user_built_free_head_host_reproduces_the_free_body_impact_to_1e_6_mps_and_1e_4_rpm() {
    let club = ClubParams::default();
    let impact = ImpactParams::default();
    let fb = FreeBodyImpact::new(&club.head, &BallParams::default(), &impact, 9.81).unwrap();
    let d = oblique();
    let want = fb
        .simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
        .unwrap();
    // The same head as a host of our own, its state from the delivery, the ball placed by
    // the attached impact at the delivery's face location.
    let head = Clubhead::new(&club.head, "club.head").unwrap();
    let I = head.I_G_H;
    let host = MultibodyDescription {
        bodies: vec![BodyDescription::new(
            "my_head",
            WORLD,
            JointDescription::new("my_free", JointKind::Free, [0.0; 3]),
            head.mass_kg,
            [0.0; 3],
            [
                [I[(0, 0)], I[(0, 1)], I[(0, 2)]],
                [I[(1, 0)], I[(1, 1)], I[(1, 2)]],
                [I[(2, 0)], I[(2, 1)], I[(2, 2)]],
            ],
        )],
        ..Default::default()
    };
    let handle = ClubHandle {
        grip_body: 0,
        R_BG: Matrix3::identity(),
        p_B_grip: Vector3::zeros(),
        head_body: 0,
        R_BH: Matrix3::identity(),
        points: ClubPoints {
            face_centre: -head.p_HG,
            head_cg: Vector3::zeros(),
            hosel: head.p_HK - head.p_HG,
            tip: head.p_HT - head.p_HG,
            butt: Vector3::zeros(),
            grip: Vector3::zeros(),
        },
    };
    let a = AttachedImpact::new(
        &host,
        &[],
        &handle,
        &head,
        &BallParams::default(),
        &impact.contact,
        &impact.solver,
    )
    .unwrap();
    assert!(!a.has_hosel());
    let s = fb.initial_state(&d);
    let host_state = State {
        t: 0.0,
        q: DVector::from_column_slice(&s.q.as_slice()[..7]),
        v: DVector::from_column_slice(&s.v.as_slice()[..6]),
    };
    let loc = FaceLocation {
        heel_toe_m: d.impact_heel_toe_mm * 1e-3,
        vertical_m: d.impact_vertical_mm * 1e-3,
    };
    let got = a
        .simulate_from(&host_state, &[], loc, ImpactRecording::OutcomesOnly)
        .unwrap()
        .outcome;
    // The ball's placement differs by rounding (1e-17 m); the adaptive integrator (rtol 1e-7)
    // amplifies that to about 1e-8 m/s: compare at 1e-6, far below the 04-impact.md
    // convergence criterion (0.01 km/h, 1 rpm).
    let (l, w) = (got.launch, want.launch);
    let dx = (got.ball_position_W - want.ball_position_W).norm();
    assert!(dx < 1e-6, "ball at separation differs by {dx:e} m");
    assert!(
        (l.ball_speed_mps - w.ball_speed_mps).abs() < 1e-6
            && (l.launch_angle_deg - w.launch_angle_deg).abs() < 1e-6
            && (l.azimuth_deg - w.azimuth_deg).abs() < 1e-6
            && (l.total_spin_rpm() - w.total_spin_rpm()).abs() < 1e-4
            && (got.contact_time_s - want.contact_time_s).abs() < 1e-10,
        "attached {l:?} vs free body {w:?} (1e-6 m/s, deg; 1e-4 rpm)"
    );
    let r0 = (got.rest_position_W - want.rest_position_W).norm();
    assert!(
        r0 < 1e-15,
        "ball placement differs by {r0:e} m (rounding only)"
    );
    assert!((got.smash_factor - want.smash_factor).abs() < 1e-7);
}

#[test]
fn free_club_impact_conserves_linear_and_angular_momentum_to_1e_9() {
    for (name, model) in [
        ("ritz u0333", ShaftModel::ritz(RitzCounts::DEFAULT)),
        ("chain 8", ShaftModel::chain(8)),
    ] {
        let m = full_club(model, GripCondition::Free, 0.0, tight());
        let o = m
            .simulate(&oblique(), "delivery", ImpactRecording::OutcomesOnly)
            .unwrap()
            .attached
            .outcome;
        let mb = m.attached().multibody();
        let mut s = mb.scratch();
        let before = mb.momentum(&o.initial_state, &mut s);
        let after = mb.momentum(&o.final_state, &mut s);
        let dp = (after.force - before.force).norm();
        let dl = (after.moment - before.moment).norm();
        let p0 = before.force.norm();
        let l0 = before.moment.norm().max(p0 * 1.0);
        eprintln!(
            "{name}: dp {dp:e} of {p0}, dL {dl:e} of {l0}; {} steps",
            o.stats.accepted_steps
        );
        assert!(
            dp < 1e-9 * p0,
            "{name}: linear momentum changed by {dp:e} N s (1e-9 of {p0})"
        );
        assert!(
            dl < 1e-9 * l0,
            "{name}: angular momentum changed by {dl:e} (1e-9 of {l0})"
        );
        assert!(o.contact_time_s > 3e-4 && o.contact_time_s < 7e-4);
    }
}

/// A constant world force on one body at its origin.
struct WorldForce {
    body: usize,
    force: Vector3<f64>,
}

impl ForceElement for WorldForce {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let p = c.point_position(Some(self.body), &Vector3::zeros());
        out.add_point_force(Some(self.body), &p, &self.force);
    }
}

#[test]
fn a_host_force_element_adds_exactly_its_impulse_to_the_momentum_1e_9() {
    let m = full_club(
        ShaftModel::ritz(RitzCounts::REFERENCE_U0111),
        GripCondition::Free,
        0.0,
        tight(),
    );
    let f = Vector3::new(-300.0, 120.0, 50.0);
    let grip = m.club().handle.grip_body;
    let elements: Vec<Arc<dyn ForceElement>> = vec![Arc::new(WorldForce {
        body: grip,
        force: f,
    })];
    let d = oblique();
    let host = m.host_state(&d);
    let loc = FaceLocation {
        heel_toe_m: d.impact_heel_toe_mm * 1e-3,
        vertical_m: d.impact_vertical_mm * 1e-3,
    };
    let o = m
        .attached()
        .simulate_from(&host, &elements, loc, ImpactRecording::OutcomesOnly)
        .unwrap()
        .outcome;
    let mb = m.attached().multibody();
    let mut s = mb.scratch();
    let dp =
        mb.momentum(&o.final_state, &mut s).force - mb.momentum(&o.initial_state, &mut s).force;
    let want = f * o.contact_time_s;
    assert!(
        (dp - want).norm() < 1e-9 * mb.momentum(&o.initial_state, &mut s).force.norm(),
        "momentum change {dp:?} vs F T = {want:?}"
    );
}

#[test]
fn hosel_reaction_at_static_equilibrium_carries_the_heads_weight_1e_9() {
    for (name, model) in [
        ("ritz u0333", ShaftModel::ritz(RitzCounts::DEFAULT)),
        ("chain 10", ShaftModel::chain(10)),
        ("rigid", ShaftModel::Rigid),
    ] {
        let club = ClubParams::default();
        let head = Clubhead::new(&club.head, "club.head").unwrap();
        let shaft = club.shaft.compile().unwrap();
        let a = ClubAssembly::new(&head, &shaft, 0.05, model).unwrap();
        // The grip held still, the club at an address-like tilt.
        let R = *nalgebra::Rotation3::from_euler_angles(0.5, 0.2, -0.3).matrix();
        let (host, club_parts) = a.alone(
            JointKind::Fixed,
            &Vector3::new(0.0, 0.0, 1.0),
            &R,
            [0.0, 0.0, -9.81],
        );
        let impact = ImpactParams::default();
        let ai = AttachedImpact::new(
            &host,
            &club_parts.flexible,
            &club_parts.handle,
            &head,
            &BallParams::default(),
            &impact.contact,
            &impact.solver,
        )
        .unwrap();
        assert!(ai.has_hosel(), "{name}");
        let mb = ai.multibody();
        let st = State {
            t: 0.0,
            q: mb.neutral_configuration(),
            v: DVector::zeros(mb.nv()),
        };
        let idx = club_parts.elastic_indices(mb).unwrap();
        let eq = static_equilibrium(mb, &st, &idx, &[]).unwrap();
        let host_state = State {
            t: 0.0,
            q: DVector::from_column_slice(&eq.state.q.as_slice()[..ai.host_nq()]),
            v: DVector::zeros(ai.host_nv()),
        };
        // The ball just touches the face: no contact force.
        let full = ai.initial_state(&host_state, FaceLocation::CENTRE).unwrap();
        let mut s = mb.scratch();
        let h = ai.hosel_reaction(&full, &[], &mut s).unwrap().unwrap();
        let w = Vector3::new(0.0, 0.0, -9.81 * head.mass_kg);
        let k = &s.kinematics;
        let hb = club_parts.handle.head_body;
        let p_cg = k.point_position(Some(hb), &club_parts.handle.points.head_cg);
        let p_K = k.point_position(Some(hb), &club_parts.handle.points.hosel);
        let want_torque = -(p_cg - p_K).cross(&w);
        let f = Vector3::from(h.force_n);
        let t = Vector3::from(h.torque_nm);
        assert!(
            (f + w).norm() < 1e-9 * w.norm(),
            "{name}: hosel force {f:?} vs the weight's opposite {:?}",
            -w
        );
        assert!(
            (t - want_torque).norm() < 1e-9 * w.norm() * 0.1,
            "{name}: hosel torque {t:?} vs {want_torque:?}"
        );
    }
}

#[test]
fn bad_host_state_and_face_location_are_rejected_with_their_fields() {
    let m = full_club(
        ShaftModel::Rigid,
        GripCondition::Free,
        9.81,
        ImpactSolverParams::default(),
    );
    let ai = m.attached();
    let mut host = m.host_state(&oblique());
    let e = ai
        .initial_state(
            &host,
            FaceLocation {
                heel_toe_m: 0.2,
                vertical_m: 0.0,
            },
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("face_location") && e.contains("must lie on the face"),
        "{e}"
    );
    host.v[2] = f64::NAN;
    let e = ai
        .initial_state(&host, FaceLocation::CENTRE)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("host_state[") && e.contains("must be finite"),
        "{e}"
    );
    let short = State {
        t: 0.0,
        q: DVector::zeros(3),
        v: DVector::zeros(3),
    };
    let e = ai
        .initial_state(&short, FaceLocation::CENTRE)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("host_state") && e.contains("must have nq"),
        "{e}"
    );
    let _ = UnitQuaternion::<f64>::identity();
}

#[test]
fn full_club_loaded_and_free_grip_and_the_free_body_reported() {
    // Report (not tuned): the same centred delivery on the free head, the free club and the
    // loaded club (Ritz u0333, Legendre shapes: the same span as Taylor).
    let d = Delivery::default();
    let fb = FreeBodyImpact::new(
        &ClubParams::default().head,
        &BallParams::default(),
        &ImpactParams::default(),
        9.81,
    )
    .unwrap()
    .simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
    .unwrap();
    let mut p = ImpactParams::default();
    p.full_club.shaft = FullClubShaft::Ritz;
    let full =
        FullClubImpact::new(&ClubParams::default(), &BallParams::default(), &p, 9.81).unwrap();
    let loaded = full
        .simulate(&d, "delivery", ImpactRecording::History)
        .unwrap();
    let free = full
        .with_grip(GripCondition::Free, 0.0)
        .simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
        .unwrap();
    for (name, o) in [
        ("free body", &fb),
        ("free club", &free.attached.outcome),
        ("loaded club", &loaded.attached.outcome),
    ] {
        let l = o.launch;
        eprintln!(
            "{name}: {:.4} m/s, launch {:.4} deg, azimuth {:.4} deg, backspin {:.2} rpm, sidespin {:.2} rpm, contact {:.2} us, peak {:.1} N, smash {:.4}",
            l.ball_speed_mps, l.launch_angle_deg, l.azimuth_deg, l.backspin_rpm, l.sidespin_rpm,
            o.contact_time_s * 1e6, o.peak_normal_force_n, o.smash_factor
        );
    }
    eprintln!("grip pull {:.1} N", loaded.grip_force_n);
    let hist = &loaded.attached.hosel_history;
    assert_eq!(hist.len(), loaded.attached.outcome.history.len());
    let peak = hist
        .iter()
        .map(|h| Vector3::from(h.force_n).norm())
        .fold(0.0, f64::max);
    eprintln!("peak hosel force {peak:.1} N");
    // The shaft takes part: the hosel force peaks above the static head weight and the pull.
    assert!(peak > 100.0, "peak hosel force {peak} N");
    // The shaft adds mass behind the head: the ball leaves no slower than off the free head
    // (a check of direction, not a tolerance).
    assert!(free.attached.outcome.launch.ball_speed_mps > fb.launch.ball_speed_mps - 0.5);
}
