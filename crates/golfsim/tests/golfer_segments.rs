//! Golfer parameters, validation and body segments against de Leva's table (08-data.md).

use golfsim::golfer::segments::combine_stacked;
use golfsim::golfer::{GolferParams, Segments};
use nalgebra::{Matrix3, Vector3};

/// de Leva 1996 as printed in 08-data.md, typed in here independently of the library's data:
/// (length mm, mass %, CoM %, r_sag %, r_trans %, r_long %).
const UPPER_TRUNK: [f64; 6] = [170.7, 15.96, 29.99, 71.6, 45.4, 65.9];
const MIDDLE_TRUNK: [f64; 6] = [215.5, 16.33, 45.02, 48.2, 38.3, 46.8];
const LOWER_TRUNK: [f64; 6] = [145.7, 11.17, 61.15, 61.5, 55.1, 58.7];
const UPPER_ARM: [f64; 6] = [281.7, 2.71, 57.72, 28.5, 26.9, 15.8];
const FOREARM: [f64; 6] = [268.9, 1.62, 45.74, 27.6, 26.5, 12.1];
const HAND: [f64; 6] = [86.2, 0.61, 79.00, 62.8, 51.3, 40.1];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn check_segment(
    name: &str,
    s: &golfsim::golfer::SegmentProperties,
    row: &[f64; 6],
    h: f64,
    m: f64,
) {
    let l = row[0] * 1e-3 * h / 1.741;
    let mass = row[1] * 1e-2 * m;
    let tol = 1e-12;
    assert!(
        rel(s.length_m, l) < tol,
        "{name}: length {} vs {l} (1e-12)",
        s.length_m
    );
    assert!(
        rel(s.mass_kg, mass) < tol,
        "{name}: mass {} vs {mass} (1e-12)",
        s.mass_kg
    );
    assert!(
        rel(s.com_from_origin_m, row[2] * 1e-2 * l) < tol,
        "{name}: CoM {} vs {} (1e-12)",
        s.com_from_origin_m,
        row[2] * 1e-2 * l
    );
    for (axis, k) in [(0, 3), (1, 4), (2, 5)] {
        let i = mass * (row[k] * 1e-2 * l).powi(2);
        assert!(
            rel(s.inertia_com_kgm2[(axis, axis)], i) < tol,
            "{name}: I[{axis}] {} vs {i} (1e-12)",
            s.inertia_com_kgm2[(axis, axis)]
        );
    }
    let off = s.inertia_com_kgm2 - Matrix3::from_diagonal(&s.inertia_com_kgm2.diagonal());
    assert_eq!(off.norm(), 0.0, "{name}: diagonal in the segment frame");
}

#[test]
fn default_golfer_segments_match_de_leva_table() {
    let p = GolferParams::default();
    assert_eq!((p.height_m, p.mass_kg), (1.74, 73.0));
    let s = p.segments();
    check_segment("pelvis", &s.pelvis, &LOWER_TRUNK, 1.74, 73.0);
    check_segment("upper_arm", &s.upper_arm, &UPPER_ARM, 1.74, 73.0);
    check_segment("forearm", &s.forearm, &FOREARM, 1.74, 73.0);
    check_segment("hand", &s.hand, &HAND, 1.74, 73.0);
    // Hand 0.61 % of 73 kg = 0.4453 kg (not the 6.1 % typo, 4.453 kg).
    assert!(
        (s.hand.mass_kg - 0.4453).abs() < 1e-12,
        "hand {}",
        s.hand.mass_kg
    );
    // Modelled mass = (11.17 + 15.96 + 16.33 + 2.71 + 1.62 + 0.61) % of 73 kg = 35.332 kg.
    assert!(
        (s.total_mass_kg() - 35.332).abs() < 1e-12,
        "segment masses sum {} vs 35.332 kg (1e-12)",
        s.total_mass_kg()
    );
}

#[test]
fn scaled_golfer_lengths_with_height_masses_with_mass() {
    let p = GolferParams {
        height_m: 1.90,
        mass_kg: 90.0,
        ..GolferParams::default()
    };
    let s = p.segments();
    check_segment("pelvis", &s.pelvis, &LOWER_TRUNK, 1.90, 90.0);
    check_segment("upper_arm", &s.upper_arm, &UPPER_ARM, 1.90, 90.0);
    check_segment("forearm", &s.forearm, &FOREARM, 1.90, 90.0);
    check_segment("hand", &s.hand, &HAND, 1.90, 90.0);
    // Scaling laws against the default golfer: m, H, m H^2.
    let d = GolferParams::default().segments();
    let (kh, km) = (1.90 / 1.74, 90.0 / 73.0);
    assert!(rel(s.total_mass_kg(), km * d.total_mass_kg()) < 1e-12);
    assert!(rel(s.torso.length_m, kh * d.torso.length_m) < 1e-12);
    assert!(rel(s.torso.com_from_origin_m, kh * d.torso.com_from_origin_m) < 1e-12);
    for a in 0..3 {
        assert!(
            rel(
                s.torso.inertia_com_kgm2[(a, a)],
                km * kh * kh * d.torso.inertia_com_kgm2[(a, a)]
            ) < 1e-12,
            "torso inertia scales with m H^2"
        );
    }
}

#[test]
fn torso_parallel_axis_matches_hand_computation() {
    // Hand computation (python, printed to 16 digits) of upper + middle trunk for H 1.74 m,
    // m 73 kg: mass 23.5717 kg, CoM 0.16060375770150 m below the suprasternale,
    // I = diag(0.57823447305800, 0.42693381684025, 0.26837784683647) kg m^2.
    let t = GolferParams::default().segments().torso;
    assert!((t.mass_kg - 23.5717).abs() < 1e-12, "mass {}", t.mass_kg);
    assert!(rel(t.com_from_origin_m, 0.160_603_757_701_502_15) < 1e-13);
    let hand = [
        0.578_234_473_058_002_2,
        0.426_933_816_840_248_2,
        0.268_377_846_836_473_7,
    ];
    for (a, h) in hand.iter().enumerate() {
        assert!(
            rel(t.inertia_com_kgm2[(a, a)], *h) < 1e-13,
            "I[{a}] {} vs hand {h} (1e-13)",
            t.inertia_com_kgm2[(a, a)]
        );
    }
    // Independent route: the inertia about the suprasternale is the same whether the parts
    // are transferred there one by one or the combined body is transferred as a whole.
    let s = GolferParams::default().segments();
    let u = golfsim::golfer::SegmentProperties::from_de_leva(
        &GolferParams::default().segment_table.upper_trunk,
        1.74,
        73.0,
        1.741,
    );
    let m = golfsim::golfer::SegmentProperties::from_de_leva(
        &GolferParams::default().segment_table.middle_trunk,
        1.74,
        73.0,
        1.741,
    );
    let about_origin = |i: Matrix3<f64>, mass: f64, z: f64| {
        i + Matrix3::from_diagonal(&Vector3::new(mass * z * z, mass * z * z, 0.0))
    };
    let parts = about_origin(u.inertia_com_kgm2, u.mass_kg, u.com_from_origin_m)
        + about_origin(
            m.inertia_com_kgm2,
            m.mass_kg,
            u.length_m + m.com_from_origin_m,
        );
    let whole = about_origin(
        s.torso.inertia_com_kgm2,
        s.torso.mass_kg,
        s.torso.com_from_origin_m,
    );
    assert!((parts - whole).norm() < 1e-14 * parts.norm());
    assert_eq!(combine_stacked(&u, &m), s.torso);
    assert!(rel(s.torso.length_m, (0.1707 + 0.2155) * 1.74 / 1.741) < 1e-12);
}

#[test]
fn segment_in_other_frame_rotates_inertia() {
    let s = GolferParams::default().segments().upper_arm;
    // Segment z along body -x: R_BS maps z_S to -x_B, x_S to z_B.
    let r = Matrix3::new(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    let p = Vector3::new(0.1, 0.2, 0.3);
    let (c, i) = s.in_frame(&p, &r);
    assert!((c - Vector3::new(0.1 + s.com_from_origin_m, 0.2, 0.3)).norm() < 1e-15);
    let d = s.inertia_com_kgm2;
    assert!((i[(0, 0)] - d[(2, 2)]).abs() < 1e-15 && (i[(2, 2)] - d[(0, 0)]).abs() < 1e-15);
    assert!((i[(1, 1)] - d[(1, 1)]).abs() < 1e-15);
}

#[test]
fn segments_new_uses_table_reference_height() {
    let mut p = GolferParams::default();
    p.segment_table.reference_height_m = 1.74;
    let s = Segments::new(&p.segment_table, 1.74, 73.0);
    assert!(rel(s.upper_arm.length_m, 0.2817) < 1e-12);
}

#[test]
fn default_params_validate_and_round_trip_toml() {
    let p = GolferParams::default();
    p.check("golfer").unwrap();
    let text = toml::to_string(&p).unwrap();
    let back: GolferParams = toml::from_str(&text).unwrap();
    assert_eq!(back, p);
    let partial: GolferParams = toml::from_str(
        "height_m = 1.80\n[generators.wrist]\nmax_torque_nm = 80.0\nmax_velocity_radps = 60.0\n",
    )
    .unwrap();
    assert_eq!(partial.height_m, 1.80);
    assert_eq!(partial.generators.wrist.max_torque_nm, 80.0);
    assert_eq!(
        partial.generators.wrist.tau_deact_ms, 40.0,
        "common column default"
    );
    assert_eq!(
        partial.generators.pelvis,
        GolferParams::default().generators.pelvis
    );
    // A row naming only its torque must not borrow another row's w_max.
    let e = toml::from_str::<GolferParams>("[generators.wrist]\nmax_torque_nm = 80.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_velocity_radps"), "{e}");
    assert!(
        toml::from_str::<GolferParams>("heigth_m = 1.8").is_err(),
        "typo rejected"
    );
}

#[test]
fn validation_names_field_value_and_rule() {
    let mut p = GolferParams {
        mass_kg: -73.0,
        height_m: 1e6,
        ..GolferParams::default()
    };
    p.segment_table.hand.mass_percent = 6.1;
    p.generators.shoulder.eccentric_ratio = 1.0;
    p.generators.pelvis.tau_act_ms = 50.0;
    p.passive.wrist.curve.q1_rad = 0.5;
    p.spine_tilt_deg = f64::NAN;
    let e = p.check("golfer").unwrap_err().to_string();
    for expected in [
        "golfer.mass_kg = -73: must be within [25, 250]",
        "golfer.height_m = 1000000: must be within [1.2, 2.3]",
        "golfer.segment_table.hand.mass_percent = 6.1: must be < forearm.mass_percent = 1.62",
        "golfer.generators.shoulder.eccentric_ratio = 1: must be > 1",
        "golfer.generators.pelvis.tau_act_ms = 50: must be <= tau_deact_ms = 40",
        "golfer.passive.wrist.curve.q1_rad = 0.5: must be < q2_rad = 0.22",
        "golfer.spine_tilt_deg = NaN: must be a finite number",
    ] {
        assert!(e.contains(expected), "missing {expected:?} in:\n{e}");
    }
}

#[test]
fn library_table_is_08_data_md_row_by_row() {
    let t = GolferParams::default().segment_table;
    assert_eq!(t.reference_height_m, 1.741);
    for (name, row, want) in [
        ("upper_trunk", t.upper_trunk, UPPER_TRUNK),
        ("middle_trunk", t.middle_trunk, MIDDLE_TRUNK),
        ("lower_trunk", t.lower_trunk, LOWER_TRUNK),
        ("upper_arm", t.upper_arm, UPPER_ARM),
        ("forearm", t.forearm, FOREARM),
        ("hand", t.hand, HAND),
    ] {
        let got = [
            row.length_mm,
            row.mass_percent,
            row.com_percent,
            row.r_sagittal_percent,
            row.r_transverse_percent,
            row.r_longitudinal_percent,
        ];
        assert_eq!(got, want, "{name}");
    }
}
