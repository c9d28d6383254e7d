//! Deliveries shared by the impact tests: the oblique one, the four of the convergence
//! criterion, and a fixed spread over the usable range.

// Each test binary uses some of these.
#![allow(dead_code)]

use golfsim::impact::Delivery;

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
