//! Free-body impact verification (04-impact.md): conservation of momentum, energy bookkeeping,
//! restitution against speed, spin symmetries, the gear effect, convergence under tolerance
//! halving, the literature's ranges (reported) and bad input.

use golfsim::ball::BallParams;
use golfsim::club::HeadParams;
use golfsim::impact::{
    ContactParams, Delivery, FreeBodyImpact, ImpactOutcome, ImpactParams, ImpactRecording,
    ImpactSolverParams,
};
use golfsim::units::radps_to_rpm;

#[path = "common/impact_cases.rs"]
mod impact_cases;
use impact_cases::{convergence_set, differences, oblique};

/// A tight solver for the conservation and energy tests.
fn tight() -> ImpactSolverParams {
    ImpactSolverParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..ImpactSolverParams::default()
    }
}

fn build(
    head: &HeadParams,
    contact: ContactParams,
    solver: ImpactSolverParams,
    g: f64,
) -> FreeBodyImpact {
    let impact = ImpactParams {
        contact,
        solver,
        ..ImpactParams::default()
    };
    FreeBodyImpact::new(head, &BallParams::default(), &impact, g).unwrap()
}

fn default_model() -> FreeBodyImpact {
    build(
        &HeadParams::default(),
        ContactParams::default(),
        ImpactSolverParams::default(),
        9.81,
    )
}

/// A test head whose CG lies on the face normal through CF: no loft, CG 35 mm straight behind.
fn centred_head() -> HeadParams {
    HeadParams {
        loft_deg: 0.0,
        cg_mm: [-35.0, 0.0, 0.0],
        ..HeadParams::default()
    }
}

/// A strike along the face normal at CF of a head with `loft_deg` of loft.
fn head_on(speed_mps: f64, loft_deg: f64) -> Delivery {
    Delivery {
        club_speed_mps: speed_mps,
        attack_angle_deg: loft_deg,
        dynamic_loft_deg: loft_deg,
        ..Delivery::default()
    }
}

/// The mirror image of a delivery in the XZ plane (01-conventions.md: left-handed = `Y -> -Y`):
/// directions about `Z` and the toe-up tilt change sign, rates about `X` and `Z` change sign,
/// the heel-toe location changes side.
fn mirrored(d: &Delivery) -> Delivery {
    let static_lie = HeadParams::default().static_lie_deg;
    Delivery {
        club_path_deg: -d.club_path_deg,
        face_angle_deg: -d.face_angle_deg,
        dynamic_lie_deg: 2.0 * static_lie - d.dynamic_lie_deg,
        closure_rate_rpm: -d.closure_rate_rpm,
        lie_rate_rpm: -d.lie_rate_rpm,
        impact_heel_toe_mm: -d.impact_heel_toe_mm,
        ..d.clone()
    }
}

fn run(m: &FreeBodyImpact, d: &Delivery) -> ImpactOutcome {
    m.simulate(d, "delivery", ImpactRecording::OutcomesOnly)
        .unwrap()
}

#[test]
fn head_on_strike_through_the_cg_conserves_linear_momentum_to_1e_9_and_makes_no_spin() {
    // Gravity off: the only forces are the contact's, equal and opposite.
    let m = build(&centred_head(), ContactParams::default(), tight(), 0.0);
    let o = run(&m, &head_on(45.0, 0.0));
    let mb = m.multibody();
    let mut s = mb.scratch();
    let before = mb.momentum(&o.initial_state, &mut s).force;
    let after = mb.momentum(&o.final_state, &mut s).force;
    let rel = (after - before).norm() / before.norm();
    eprintln!(
        "head-on 45 m/s, CG on the normal: linear momentum relative change {rel:.2e}, ball spin \
         {:.2e} rpm, head spin {:.2e} rpm, ball speed {:.4} m/s",
        radps_to_rpm(o.ball_spin_W.norm()),
        radps_to_rpm(o.head_angular_velocity_after_W.norm()),
        o.launch.ball_speed_mps
    );
    assert!(
        rel < 1e-9,
        "linear momentum changed by {rel:.2e} (limit 1e-9)"
    );
    assert!(
        radps_to_rpm(o.ball_spin_W.norm()) < 1e-6,
        "ball spin {:e} rpm (limit 1e-6 rpm)",
        radps_to_rpm(o.ball_spin_W.norm())
    );
    assert!(
        radps_to_rpm(o.head_angular_velocity_after_W.norm()) < 1e-6,
        "head spin {:e} rpm (limit 1e-6 rpm)",
        radps_to_rpm(o.head_angular_velocity_after_W.norm())
    );
    // The ball leaves along the normal (+X): no launch angle or azimuth (1e-9 deg).
    assert!(o.launch.launch_angle_deg.abs() < 1e-9 && o.launch.azimuth_deg.abs() < 1e-9);
}

#[test]
fn normal_cor_falls_monotonically_as_impact_speed_rises_from_10_to_70_mps() {
    let m = build(
        &centred_head(),
        ContactParams::default(),
        ImpactSolverParams::default(),
        0.0,
    );
    let mut previous = f64::INFINITY;
    let mut line = String::new();
    for speed in [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0] {
        let o = run(&m, &head_on(speed, 0.0));
        line += &format!(" {speed}: {:.4}", o.normal_cor);
        assert!(
            o.normal_cor < previous,
            "COR at {speed} m/s {:.5} not below {previous:.5}",
            o.normal_cor
        );
        assert!(o.normal_cor > 0.0 && o.normal_cor < 1.0);
        previous = o.normal_cor;
    }
    eprintln!("normal COR by speed [m/s]:{line}");
}

#[test]
fn without_friction_and_cover_damping_the_energy_lost_equals_the_hysteresis_work_to_1e_7() {
    let contact = ContactParams {
        friction_coefficient: 0.0,
        cover_damping_nms_per_rad: 0.0,
        ..ContactParams::default()
    };
    let m = build(&HeadParams::default(), contact, tight(), 0.0);
    let o = run(&m, &oblique());
    let e = o.energy;
    let lost = e.kinetic_before_j - e.kinetic_after_j;
    eprintln!(
        "no friction, no cover damping: kinetic energy lost {lost:.9} J, hysteresis work {:.9} J, \
         friction {:e}, cover damping {:e}, cover spring {:e}",
        e.hysteresis_j, e.friction_j, e.cover_damping_j, e.cover_spring_after_j
    );
    assert_eq!(e.friction_j, 0.0);
    assert_eq!(e.cover_damping_j, 0.0);
    assert!(lost > 1.0, "{lost}");
    assert!(
        (lost - e.hysteresis_j).abs() < 1e-7 * lost,
        "lost {lost} vs hysteresis {} (limit 1e-7 relative)",
        e.hysteresis_j
    );
}

#[test]
fn with_all_dissipation_the_energy_balance_closes_to_1e_7_of_the_loss() {
    let m = build(
        &HeadParams::default(),
        ContactParams::default(),
        tight(),
        9.81,
    );
    for d in [oblique(), Delivery::default()] {
        let o = run(&m, &d);
        let e = o.energy;
        let lost = e.kinetic_before_j - e.kinetic_after_j;
        eprintln!(
            "energy [J]: kinetic lost {lost:.6}, hysteresis {:.6}, friction {:.6}, cover damping \
             {:.6}, cover spring left {:.6}, gravity {:.3e}; residual {:.3e}",
            e.hysteresis_j,
            e.friction_j,
            e.cover_damping_j,
            e.cover_spring_after_j,
            e.gravitational_change_j,
            e.residual_j()
        );
        assert!(e.hysteresis_j > 0.0 && e.friction_j > 0.0 && e.cover_damping_j > 0.0);
        assert!(
            e.residual_j().abs() < 1e-7 * lost,
            "residual {:e} J of {lost} J lost (limit 1e-7 relative)",
            e.residual_j()
        );
    }
}

#[test]
fn without_friction_the_ball_leaves_without_spin() {
    let contact = ContactParams {
        friction_coefficient: 0.0,
        ..ContactParams::default()
    };
    let m = build(
        &HeadParams::default(),
        contact,
        ImpactSolverParams::default(),
        9.81,
    );
    for d in [oblique(), Delivery::default()] {
        let o = run(&m, &d);
        let spin = radps_to_rpm(o.ball_spin_W.norm());
        assert!(
            spin < 1e-9,
            "spin {spin:e} rpm without friction (limit 1e-9 rpm)"
        );
        // The head still twists: the normal force misses its CG.
        assert!(radps_to_rpm(o.head_angular_velocity_after_W.norm()) > 10.0);
    }
}

#[test]
fn mirrored_oblique_strike_gives_mirrored_launch_and_spin_to_1e_3_rpm() {
    let m = default_model();
    let a = run(&m, &oblique());
    let b = run(&m, &mirrored(&oblique()));
    let (la, lb) = (a.launch, b.launch);
    eprintln!("oblique: {la:?}\nmirrored: {lb:?}");
    assert!((la.ball_speed_mps - lb.ball_speed_mps).abs() < 1e-6);
    assert!((la.launch_angle_deg - lb.launch_angle_deg).abs() < 1e-6);
    assert!((la.azimuth_deg + lb.azimuth_deg).abs() < 1e-6);
    assert!((la.backspin_rpm - lb.backspin_rpm).abs() < 1e-3);
    assert!((la.sidespin_rpm + lb.sidespin_rpm).abs() < 1e-3);
    assert!((la.rifle_spin_rpm + lb.rifle_spin_rpm).abs() < 1e-3);
    assert!(
        la.sidespin_rpm.abs() > 10.0,
        "a real side spin: {}",
        la.sidespin_rpm
    );
    // The head's angular velocity is an axial vector: w' = (-w_x, w_y, -w_z).
    let (wa, wb) = (
        a.head_angular_velocity_after_W,
        b.head_angular_velocity_after_W,
    );
    assert!((wa.x + wb.x).abs() < 1e-6 && (wa.y - wb.y).abs() < 1e-6 && (wa.z + wb.z).abs() < 1e-6);
}

#[test]
fn total_angular_momentum_about_a_fixed_point_is_conserved_to_1e_9() {
    let m = build(
        &HeadParams::default(),
        ContactParams::default(),
        tight(),
        0.0,
    );
    let o = run(&m, &oblique());
    let mb = m.multibody();
    let mut s = mb.scratch();
    let before = mb.momentum(&o.initial_state, &mut s);
    let after = mb.momentum(&o.final_state, &mut s);
    // About the world origin (the tee's foot) and about a point 1 m away.
    let p = nalgebra::Vector3::new(0.3, -1.0, 0.2);
    let about = |h: &golfsim::multibody::Force| h.moment - p.cross(&h.force);
    for (name, hb, ha) in [
        ("origin", before.moment, after.moment),
        ("(0.3, -1, 0.2) m", about(&before), about(&after)),
    ] {
        let rel = (ha - hb).norm() / hb.norm();
        eprintln!(
            "angular momentum about {name}: |H| {:.6e} N m s, relative change {rel:.2e}",
            hb.norm()
        );
        assert!(
            rel < 1e-9,
            "about {name}: relative change {rel:.2e} (limit 1e-9)"
        );
    }
}

#[test]
fn launch_is_converged_halving_the_tolerance_moves_speed_under_0p01_kmh_and_spin_under_1_rpm() {
    let m = default_model();
    let defaults = m.solver().clone();
    let half = m.with_solver(ImpactSolverParams {
        rtol: 0.5 * defaults.rtol,
        atol: 0.5 * defaults.atol,
        ..defaults
    });
    for (name, d) in convergence_set() {
        let a = run(&m, &d).launch;
        let b = run(&half, &d).launch;
        let (dv, ds) = differences(&a, &b);
        eprintln!("{name}: halving rtol moves ball speed {dv:.2e} km/h, spin {ds:.2e} rpm");
        assert!(dv < 0.01, "{name}: ball speed moved {dv} km/h (limit 0.01)");
        assert!(ds < 1.0, "{name}: spin moved {ds} rpm (limit 1)");
    }
}

#[test]
fn toe_strike_gives_draw_spin_and_heel_strike_fade_spin_with_the_head_twisting_the_right_way() {
    let m = default_model();
    let at = |y: f64| Delivery {
        impact_heel_toe_mm: y,
        ..Delivery::default()
    };
    let centre = run(&m, &at(0.0));
    let toe = run(&m, &at(-20.0));
    let heel = run(&m, &at(20.0));
    eprintln!(
        "side spin [rpm]: toe {:.1}, centre {:.2e}, heel {:.1}; head closure rate after [rpm]: \
         toe {:.1}, centre {:.2e}, heel {:.1}",
        toe.launch.sidespin_rpm,
        centre.launch.sidespin_rpm,
        heel.launch.sidespin_rpm,
        radps_to_rpm(toe.head_angular_velocity_after_W.z),
        radps_to_rpm(centre.head_angular_velocity_after_W.z),
        radps_to_rpm(heel.head_angular_velocity_after_W.z),
    );
    assert!(centre.launch.sidespin_rpm.abs() < 1e-6);
    // Toe strike: the head opens (turns about -Z, closure rate < 0), the ball gets draw spin.
    assert!(toe.head_angular_velocity_after_W.z < 0.0);
    assert!(toe.launch.sidespin_rpm < 0.0, "{}", toe.launch.sidespin_rpm);
    // Heel strike: the head closes, the ball gets fade spin.
    assert!(heel.head_angular_velocity_after_W.z > 0.0);
    assert!(
        heel.launch.sidespin_rpm > 0.0,
        "{}",
        heel.launch.sidespin_rpm
    );
    // The head is symmetric heel-toe about its CG: equal and opposite to 1e-3 rpm.
    assert!((toe.launch.sidespin_rpm + heel.launch.sidespin_rpm).abs() < 1e-3);
    // The bulge turns the face normal at the toe open: the ball starts right of target and
    // the draw spin curves it back (the bulge's purpose).
    assert!(toe.launch.azimuth_deg > 0.0 && heel.launch.azimuth_deg < 0.0);
    // On a flat face (100 m radius) the start direction is the head's opened face alone and
    // the gear effect is the only source of side spin: report both.
    let flat = FreeBodyImpact::new(
        &HeadParams {
            face_radius_mm: 100_000.0,
            ..HeadParams::default()
        },
        &BallParams::default(),
        &ImpactParams::default(),
        9.81,
    )
    .unwrap();
    let flat_toe = run(&flat, &at(-20.0));
    eprintln!(
        "toe -20 mm: azimuth {:.3} deg, side spin {:.1} rpm (12 in bulge); flat face: azimuth {:.3} deg, side spin {:.1} rpm",
        toe.launch.azimuth_deg,
        toe.launch.sidespin_rpm,
        flat_toe.launch.azimuth_deg,
        flat_toe.launch.sidespin_rpm
    );
    assert!(flat_toe.launch.sidespin_rpm < 0.0 && flat_toe.head_angular_velocity_after_W.z < 0.0);
}

#[test]
fn contact_time_and_peak_force_at_40_and_51_mps_against_the_literature_ranges() {
    let m = default_model();
    let loft = HeadParams::default().loft_deg;
    for speed in [40.0, 51.0] {
        let o = run(&m, &head_on(speed, loft));
        let us = o.contact_time_s * 1e6;
        let kn = o.peak_normal_force_n * 1e-3;
        eprintln!(
            "head-on {speed} m/s (default head): contact {us:.1} us (literature: under 430 to over \
             530), peak normal force {kn:.2} kN (literature: about 15 kN), normal COR {:.4} \
             (rules: at most 0.83 club-ball), smash {:.4}, normal impulse {:.4} N s",
            o.normal_cor, o.smash_factor, o.normal_impulse_ns
        );
        // The impulse is the ball's momentum along the normal (gravity's 4.5e-6 N s aside).
        let n = o.ball_velocity_W.normalize();
        let p = o.ball_velocity_W.norm() * m.ball().mass_kg();
        assert!(
            (o.normal_impulse_ns - p * n.dot(&o.ball_velocity_W.normalize())).abs() < 2e-3 * p,
            "impulse {} vs momentum {p}",
            o.normal_impulse_ns
        );
        // Sanity, not targets: the literature's spread.
        assert!(
            (300.0..700.0).contains(&us),
            "contact {us} us far outside 430-530"
        );
        assert!((5.0..25.0).contains(&kn), "peak {kn} kN far from 15");
    }
}

#[test]
fn peak_force_and_impulse_agree_with_the_recorded_history() {
    let m = default_model();
    let o = m
        .simulate(&Delivery::default(), "delivery", ImpactRecording::History)
        .unwrap();
    let h = &o.history;
    assert!(h.len() > 50);
    assert_eq!(h[0].normal_force_n, 0.0);
    assert!(h.last().unwrap().normal_force_n < 1e-6 * o.peak_normal_force_n);
    let max = h.iter().map(|s| s.normal_force_n).fold(0.0, f64::max);
    let trapezoid: f64 = h
        .windows(2)
        .map(|w| 0.5 * (w[0].normal_force_n + w[1].normal_force_n) * (w[1].t_s - w[0].t_s))
        .sum();
    eprintln!(
        "peak {:.3} N (largest sample {max:.3} N), impulse {:.6} N s (trapezoid of the history \
         {trapezoid:.6})",
        o.peak_normal_force_n, o.normal_impulse_ns
    );
    // The refined peak is at least the largest sample and within 1e-4 of it (smooth pulse).
    assert!(o.peak_normal_force_n >= max && o.peak_normal_force_n < max * (1.0 + 1e-4));
    assert!((trapezoid - o.normal_impulse_ns).abs() < 1e-3 * o.normal_impulse_ns);
    // 04-impact.md: the cover sticks and the friction reverses late in the contact. Report the
    // friction component along the ball's tangential launch direction.
    let n = o.ball_velocity_W.normalize();
    let first = h[1].friction_n;
    let along = |f: [f64; 3]| {
        let f = nalgebra::Vector3::from(f);
        (f - f.dot(&n) * n).normalize()
    };
    let t0 = along(first);
    let reversed = h
        .iter()
        .filter(|s| nalgebra::Vector3::from(s.friction_n).dot(&t0) < 0.0)
        .map(|s| s.t_s)
        .next();
    eprintln!(
        "friction reverses at {reversed:?} s of {:.6} s",
        o.contact_time_s
    );
    assert!(
        reversed.is_some(),
        "04-impact.md: friction reverses late in the contact"
    );
}

#[test]
fn launch_spin_against_the_cover_mass_split_reported() {
    let base = default_model();
    let d = Delivery::default();
    let reference = run(&base, &d).launch;
    let uniform = base.ball().cover_mass_kg / base.ball().mass_kg();
    for fraction in [0.10, 0.20, uniform, 0.35, 0.50] {
        let ball = BallParams {
            cover_mass_fraction: Some(fraction),
            ..BallParams::default()
        };
        let m = FreeBodyImpact::new(
            &HeadParams::default(),
            &ball,
            &ImpactParams::default(),
            9.81,
        )
        .unwrap();
        let l = run(&m, &d).launch;
        eprintln!(
            "cover mass fraction {fraction:.4}: ball speed {:.3} m/s, launch {:.3} deg, backspin \
             {:.1} rpm ({:+.1} vs uniform)",
            l.ball_speed_mps,
            l.launch_angle_deg,
            l.backspin_rpm,
            l.backspin_rpm - reference.backspin_rpm
        );
        // The total mass and inertia are kept, so ball speed hardly moves (0.1 %).
        assert!((l.ball_speed_mps / reference.ball_speed_mps - 1.0).abs() < 1e-3);
    }
}

#[test]
fn bad_input_names_the_field_the_value_and_the_rule() {
    let m = default_model();
    let err = |d: Delivery| {
        m.simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
            .unwrap_err()
            .to_string()
    };
    let e = err(Delivery {
        club_speed_mps: 0.0,
        ..Delivery::default()
    });
    assert!(
        e.contains("delivery.club_speed_mps = 0: must be > 0"),
        "{e}"
    );
    let e = err(Delivery {
        club_speed_mps: -40.0,
        ..Delivery::default()
    });
    assert!(
        e.contains("delivery.club_speed_mps = -40: must be > 0"),
        "{e}"
    );
    let e = err(Delivery {
        impact_heel_toe_mm: 60.0,
        ..Delivery::default()
    });
    assert!(
        e.contains(
            "delivery.impact_heel_toe_mm, impact_vertical_mm = (60, 0): must lie on the face"
        ),
        "{e}"
    );
    let e = err(Delivery {
        face_angle_deg: f64::NAN,
        ..Delivery::default()
    });
    assert!(e.contains("delivery.face_angle_deg = NaN"), "{e}");
    // A head whose principal moments break the triangle inequality.
    let head = HeadParams {
        inertia_xx_kg_m2: 1.0e-4,
        inertia_yy_kg_m2: 1.0e-4,
        inertia_zz_kg_m2: 4.9e-4,
        ..HeadParams::default()
    };
    let e = FreeBodyImpact::new(
        &head,
        &BallParams::default(),
        &ImpactParams::default(),
        9.81,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("club.head.inertia_*_kg_m2"), "{e}");
    assert!(e.contains("triangle inequality"), "{e}");
    // Bad solver options.
    let impact = ImpactParams {
        solver: ImpactSolverParams {
            rtol: 0.0,
            ..ImpactSolverParams::default()
        },
        ..ImpactParams::default()
    };
    let e = FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &impact,
        9.81,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("impact.solver.rtol = 0"), "{e}");
}

#[test]
fn a_contact_longer_than_the_limit_is_an_error_with_the_state_reached() {
    let impact = ImpactParams {
        solver: ImpactSolverParams {
            max_contact_time_s: 1e-4,
            ..ImpactSolverParams::default()
        },
        ..ImpactParams::default()
    };
    let m = FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &impact,
        9.81,
    )
    .unwrap();
    let e = run_err(&m);
    assert!(e.contains("had not left the face after 0.0001 s"), "{e}");
}

fn run_err(m: &FreeBodyImpact) -> String {
    m.simulate(
        &Delivery::default(),
        "delivery",
        ImpactRecording::OutcomesOnly,
    )
    .unwrap_err()
    .to_string()
}

#[test]
fn cover_core_spring_from_the_joint_coordinates_equals_the_world_rotation_route_to_1e_12() {
    // The spring acts as a generalised force on the cover joint's rates (its coordinates);
    // the energy balance evaluates it from the bodies' world rotations. The generalised
    // force is the world moment on the cover in core coordinates.
    let m = default_model();
    let mb = m.multibody();
    let spring = m.attached().cover_spring();
    let mut scratch = mb.scratch();
    let mut state = m.initial_state(&Delivery::default());
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut worst = 0.0f64;
    for _ in 0..50 {
        // A random core attitude, relative cover rotation (up to about 0.6 rad) and rates.
        for i in 0..state.v.len() {
            state.v[i] = 300.0 * uniform();
        }
        let (qc, qj) = (spring.q_index, mb.bodies()[spring.core].q_offset);
        for k in 0..4 {
            state.q[qc + k] = if k == 0 { 1.0 } else { 0.3 * uniform() };
            state.q[qj + 3 + k] = uniform();
        }
        mb.kinematics(&state, &mut scratch);
        let k = &scratch.kinematics;
        let (m_world, e_world, p_world) = spring.evaluate(k);
        let (tau, e_joint, p_joint) = spring.evaluate_joint(state.q.as_slice(), state.v.as_slice());
        let m_core = k.body_rotation(Some(spring.core)).transpose() * m_world;
        let scale = m_world.norm().max(1e-3);
        worst = worst.max((tau - m_core).norm() / scale);
        worst = worst.max((e_joint - e_world).abs() / e_world.max(1e-12));
        worst = worst.max((p_joint - p_world).abs() / p_world.max(1e-12));
    }
    assert!(
        worst < 1e-12,
        "joint vs world spring: {worst:e} relative (limit 1e-12)"
    );
}
