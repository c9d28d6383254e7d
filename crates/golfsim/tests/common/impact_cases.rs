//! What the impact tests (and `examples/impact_method_study.rs`) share: the oblique
//! delivery, the four of the convergence criterion, a fixed spread over the usable range,
//! one impact of the free head or of the full club (rigid or Ritz shaft), and the launch
//! differences the criterion is stated in.

// Each test binary uses some of these.
#![allow(dead_code)]

use golfsim::ball::BallParams;
use golfsim::club::{ClubParams, HeadParams};
use golfsim::flight::Launch;
use golfsim::impact::full_club::{FullClubImpact, FullClubShaft};
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};

/// An oblique, off-centre strike at 48 m/s with all three head rotation rates.
pub fn oblique() -> Delivery {
    Delivery {
        club_speed_mps: 48.0,
        attack_angle_deg: 2.0,
        club_path_deg: -3.0,
        face_angle_deg: 2.0,
        dynamic_loft_deg: 11.0,
        dynamic_lie_deg: 60.0,
        closure_rate_rpm: 300.0,
        loft_rate_rpm: 100.0,
        lie_rate_rpm: 50.0,
        impact_heel_toe_mm: 8.0,
        impact_vertical_mm: 4.0,
    }
}

/// The four deliveries of the convergence test: centre, toe -20 mm, high +10 mm, oblique.
pub fn convergence_set() -> Vec<(&'static str, Delivery)> {
    vec![
        ("centre", Delivery::default()),
        (
            "toe -20 mm",
            Delivery {
                impact_heel_toe_mm: -20.0,
                ..Delivery::default()
            },
        ),
        (
            "high +10 mm",
            Delivery {
                impact_vertical_mm: 10.0,
                ..Delivery::default()
            },
        ),
        ("oblique", oblique()),
    ]
}

/// `count` deliveries spread over the usable range by a fixed linear congruential sequence
/// (the same as `examples/impact_method_study.rs` with `WIDE`): club speed 15-70 m/s, attack,
/// path and face -8..8 deg, dynamic loft 4-35 deg, lie 50-66 deg, rates -600..600 rpm,
/// impact location -30..30 mm heel-toe and -15..15 mm vertical.
pub fn spread(count: usize) -> Vec<Delivery> {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut u = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut span = move |lo: f64, hi: f64| lo + (hi - lo) * u();
    (0..count)
        .map(|_| Delivery {
            club_speed_mps: span(15.0, 70.0),
            attack_angle_deg: span(-8.0, 8.0),
            club_path_deg: span(-8.0, 8.0),
            face_angle_deg: span(-8.0, 8.0),
            dynamic_loft_deg: span(4.0, 35.0),
            dynamic_lie_deg: span(50.0, 66.0),
            closure_rate_rpm: span(-600.0, 600.0),
            loft_rate_rpm: span(-600.0, 600.0),
            lie_rate_rpm: span(-600.0, 600.0),
            impact_heel_toe_mm: span(-30.0, 30.0),
            impact_vertical_mm: span(-15.0, 15.0),
        })
        .collect()
}

/// Launch and right-hand-side evaluations of one impact of the default head and ball with
/// `solver`: the free head, or the rigid club on its loaded grip.
pub fn launch_and_evaluations(
    rigid_club: bool,
    solver: &ImpactSolverParams,
    d: &Delivery,
) -> (Launch, usize) {
    if rigid_club {
        return full_club_launch_and_evaluations(FullClubShaft::Rigid, None, solver, d);
    }
    let m = FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &ImpactParams::default(),
        9.81,
    )
    .unwrap()
    .with_solver(solver.clone());
    let o = m.simulate(d, "d", ImpactRecording::OutcomesOnly).unwrap();
    (o.launch, o.stats.rhs_evaluations)
}

/// Launch and right-hand-side evaluations of one full-club impact of the default club and
/// ball (loaded grip) with `shaft`, and the Ritz shaft's `counts` if given (a flexible shaft
/// integrates with `solver.flexible_*`).
pub fn full_club_launch_and_evaluations(
    shaft: FullClubShaft,
    counts: Option<golfsim::shaft::RitzCounts>,
    solver: &ImpactSolverParams,
    d: &Delivery,
) -> (Launch, usize) {
    let mut impact = ImpactParams::default();
    impact.full_club.shaft = shaft;
    if let Some(c) = counts {
        impact.full_club.ritz_coordinates = c;
    }
    let club = FullClubImpact::new(
        &ClubParams::default(),
        &BallParams::default(),
        &impact,
        9.81,
    )
    .unwrap()
    .with_solver(solver.clone());
    let o = club
        .simulate(d, "d", ImpactRecording::OutcomesOnly)
        .unwrap();
    (
        o.attached.outcome.launch,
        o.attached.outcome.stats.rhs_evaluations,
    )
}

/// The convergence criterion's measures of two launches: ball speed difference [km/h] and
/// the largest spin component difference [rpm].
pub fn differences(a: &Launch, b: &Launch) -> (f64, f64) {
    let speed_kmh = 3.6 * (a.ball_speed_mps - b.ball_speed_mps).abs();
    let spin_rpm = (a.backspin_rpm - b.backspin_rpm)
        .abs()
        .max((a.sidespin_rpm - b.sidespin_rpm).abs())
        .max((a.rifle_spin_rpm - b.rifle_spin_rpm).abs());
    (speed_kmh, spin_rpm)
}
