//! Muscle torque generators and passive joint torques of the golfer (02-golfer.md).

use golfsim::golfer::muscles::{activation, shoulder_split, TorqueVelocity};
use golfsim::golfer::{
    Dof, GeneratorTable, GolferParams, GolferTorques, MuscleGenerator, PassiveJoint, PassiveParams,
    Phase, SwingTimings, SwitchTimes,
};

/// The check generator of 02-golfer.md: T_iso 50 Nm, w_max 10 rad/s, G 3, S 2, Tr 1.5.
fn check_law() -> TorqueVelocity {
    TorqueVelocity {
        max_velocity_radps: 10.0,
        shape_factor: 3.0,
        slope_factor: 2.0,
        eccentric_ratio: 1.5,
        clamp_concentric_at_zero: false,
    }
}

#[test]
fn check_values_50nm_at_rest_0_at_wmax_towards_75nm_lengthening() {
    let law = check_law();
    let t = |w: f64| 50.0 * law.factor(w);
    assert_eq!(t(0.0), 50.0, "02-golfer.md: 50 Nm at rest (exact)");
    assert!(
        t(10.0).abs() < 1e-12,
        "0 Nm at w_max = 10 rad/s: {}",
        t(10.0)
    );
    // Lengthening: monotonically rising, below 75 Nm, and within the closed-form gap
    // 75 - T = 50 (Tr - 1)^2 w_max / |(1 - Tr) w_max + S w (G + 1)|.
    let mut previous = t(0.0);
    for k in 1..=2000 {
        let w = -(k as f64) * 0.05 * 1.01f64.powi(k);
        let v = t(w);
        assert!(
            v > previous,
            "rises in lengthening: T({w}) = {v} <= {previous}"
        );
        assert!(v < 75.0, "stays below Tr T_iso = 75 Nm: T({w}) = {v}");
        let gap = 50.0 * 0.25 * 10.0 / (5.0 + 8.0 * w.abs());
        assert!(
            ((75.0 - v) - gap).abs() < 1e-9,
            "gap to 75 Nm at w = {w}: {} vs closed form {gap}",
            75.0 - v
        );
        previous = v;
    }
    assert!(
        (75.0 - t(-1e6)).abs() < 2e-5,
        "T(-1e6 rad/s) = {} -> 75 Nm",
        t(-1e6)
    );
    // One lengthening point by hand: w = -10: (-5 - 120) / (-5 - 80) = 125/85.
    assert!(
        (t(-10.0) - 50.0 * 125.0 / 85.0).abs() < 1e-12,
        "T(-10) = {}",
        t(-10.0)
    );
}

#[test]
fn torque_velocity_continuous_at_zero_value_and_slope_ratio_is_s() {
    let law = check_law();
    let h = 1e-7;
    let left = law.factor(-h);
    let right = law.factor(h);
    assert!((left - 1.0).abs() < 1e-6 && (right - 1.0).abs() < 1e-6);
    // Slopes by one-sided differences against the closed forms -(1+G)/w_max and S times it.
    let slope_conc = (law.factor(h) - law.factor(0.0)) / h;
    let slope_ecc = (law.factor(0.0) - law.factor(-h)) / h;
    assert!(
        (slope_conc + 0.4).abs() < 1e-6,
        "concentric slope {slope_conc} vs -(1+G)/w_max = -0.4 (1e-6)"
    );
    assert!(
        (slope_ecc + 0.8).abs() < 1e-6,
        "eccentric slope {slope_ecc} vs -S(1+G)/w_max = -0.8 (1e-6)"
    );
    // With S = 1 the law is C1 at w = 0.
    let c1 = TorqueVelocity {
        slope_factor: 1.0,
        ..law
    };
    let a = (c1.factor(h) - 1.0) / h;
    let b = (1.0 - c1.factor(-h)) / h;
    assert!(
        (a - b).abs() < 1e-6,
        "S = 1: slopes {a} and {b} agree (1e-6)"
    );
}

#[test]
fn eccentric_branch_has_no_singularity_for_tr_above_one() {
    // Denominator (1 - Tr) w_max + S w (G + 1) < 0 for every w < 0 when Tr > 1: the factor
    // is finite and within [1, Tr) over eleven decades of lengthening velocity.
    for tr in [1.0001, 1.2, 1.5, 3.0] {
        let law = TorqueVelocity {
            eccentric_ratio: tr,
            ..check_law()
        };
        for e in -6..=5 {
            for m in [1.0, 2.5, 5.0, 7.5] {
                let f = law.factor(-m * 10f64.powi(e));
                assert!(f.is_finite() && (1.0..tr).contains(&f), "Tr {tr}: f = {f}");
            }
        }
    }
}

#[test]
fn concentric_clamp_option_stops_braking_above_wmax() {
    let free = check_law();
    let clamped = TorqueVelocity {
        clamp_concentric_at_zero: true,
        ..free
    };
    // w = 2 w_max: (w_max - 2 w_max) / (w_max + 2 G w_max) = -1/7.
    assert!((free.factor(20.0) + 1.0 / 7.0).abs() < 1e-15);
    assert_eq!(clamped.factor(20.0), 0.0);
    assert_eq!(clamped.factor(5.0), free.factor(5.0));
    assert_eq!(clamped.factor(-5.0), free.factor(-5.0));
}

#[test]
fn activation_timing_limits_and_smooth_onset() {
    let sw = SwitchTimes {
        on_s: 0.1,
        off_s: 0.5,
    };
    let (ta, td, n) = (0.020, 0.040, 3.0);
    let a = |t: f64| activation(t, &sw, ta, td, n);
    assert_eq!(a(0.0), 0.0, "zero before t_on");
    assert_eq!(a(0.1 - 1e-12), 0.0, "zero just before t_on");
    assert_eq!(a(0.1), 0.0, "zero at t_on");
    let e1 = (1.0 - (-1.0f64).exp()).powi(3);
    assert!(
        (a(0.1 + ta) - e1).abs() < 1e-14,
        "(1 - 1/e)^3 one tau_act after t_on"
    );
    // Onset behaves as ((t - t_on)/tau)^n: smooth (C^(n-1)) switch-on.
    let h = 1e-6;
    assert!(
        (a(0.1 + h) / (h / ta).powi(3) - 1.0).abs() < 1e-4,
        "onset ~ (h/tau)^3"
    );
    // Saturates towards 1 before switch-off (gap 1 - (1 - e^-20)^3 ~ 6.2e-9 at 20 tau).
    assert!((a(0.1 + 20.0 * ta) - 1.0).abs() < 1e-8);
    // One tau_deact after switch-off: onset ~ 1 minus (1 - 1/e)^3.
    assert!(
        (a(0.5 + td) - (1.0 - e1)).abs() < 1e-8,
        "a = {}",
        a(0.5 + td)
    );
    // Falls towards 0 (30 tau_deact later: < 1e-12).
    assert!(a(0.5 + 30.0 * td).abs() < 1e-12);
    // Never negative, never above 1, on a fine grid.
    for k in 0..20_000 {
        let v = a(k as f64 * 1e-4);
        assert!((0.0..=1.0).contains(&v), "a({}) = {v}", k as f64 * 1e-4);
    }
}

#[test]
fn saturated_onset_shortcut_is_exactly_the_formula_past_40_time_constants() {
    // Past 40 tau the generator skips the exponential and returns 1: the formula
    // (1 - exp(-x/tau))^n gives exactly 1.0 there in double precision (exp(-40) = 4.2e-18,
    // below half an ulp of 1), so the shortcut changes no bit. Checked on the formula
    // itself, not on the shortcut: the onset term long after switch-on, off never reached.
    let sw = SwitchTimes {
        on_s: 0.0,
        off_s: 1e9,
    };
    for tau in [0.002, 0.020, 0.040, 0.1] {
        for k in 0..2000 {
            let z = 40.0 + k as f64 * 0.01;
            assert_eq!(
                (-(-z).exp_m1()).powi(3),
                1.0,
                "formula at {z} time constants"
            );
            assert_eq!(activation(z * tau, &sw, tau, tau, 3.0), 1.0);
        }
        // Just below the threshold the formula is still used and still 1 - tiny.
        let below = activation(39.0 * tau, &sw, tau, tau, 3.0);
        assert!((1.0 - below).abs() < 1e-15, "39 tau: {below}");
    }
}

#[test]
fn generator_never_switches_on_when_off_not_after_on() {
    let table = GeneratorTable::default();
    for (on, off) in [(0.9, 0.9), (0.95, 0.85)] {
        let g = MuscleGenerator::new(
            &table,
            Dof::Forearm,
            Phase::Downswing,
            60.0,
            SwitchTimes {
                on_s: on,
                off_s: off,
            },
        );
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            for dq in [-100.0, -1.0, 0.0, 3.0] {
                assert_eq!(
                    g.torque_nm(t, dq),
                    0.0,
                    "on {on}, off {off}, t {t}, dq {dq}"
                );
            }
        }
    }
}

#[test]
fn backswing_generators_scaled_and_negative() {
    let table = GeneratorTable::default();
    let sw = SwitchTimes {
        on_s: 0.0,
        off_s: 10.0,
    };
    let g = MuscleGenerator::new(&table, Dof::Pelvis, Phase::Backswing, 250.0, sw);
    assert!((g.max_torque_nm - 0.65 * 250.0).abs() < 1e-12);
    assert!((g.torque_velocity.max_velocity_radps - 0.07 * 30.0).abs() < 1e-12);
    let t = 1.0; // fully active (50 tau_act)
    let rest = g.torque_nm(t, 0.0);
    assert!(
        (rest + 162.5).abs() < 1e-6,
        "backswing pelvis at rest: {rest} vs -162.5 Nm"
    );
    // Shortening in its own direction (joint moving negative at its w_max = 2.1 rad/s): zero.
    assert!(g.torque_nm(t, -2.1).abs() < 1e-6);
    // Lengthening (joint pushed positive): larger magnitude, still negative, below Tr.
    let ecc = g.torque_nm(t, 1.0);
    assert!(
        ecc < rest && ecc > 1.5 * rest,
        "eccentric {ecc} vs isometric {rest}"
    );
}

#[test]
fn shoulder_split_magnitudes_and_signs() {
    for r in [0.3, 0.5, 0.856, 1.0, 1.2] {
        let (h, v) = shoulder_split(160.0, r);
        assert!(
            ((h * h + v * v).sqrt() - 160.0).abs() < 1e-12,
            "r {r}: sqrt(Th^2 + Tv^2) = {} vs T_s = 160 (1e-12)",
            (h * h + v * v).sqrt()
        );
        assert!((v / h - r).abs() < 1e-14);
    }
    // In the compiled swing both components carry their generator's sign and each scales with
    // its own joint's velocity.
    let timings = SwingTimings::default();
    let torques = GolferTorques::new(&GolferParams::default(), &timings).unwrap();
    let (h, v) = shoulder_split(160.0, timings.r);
    let t_back = 0.5; // backswing TS generators fully on, downswing off
    let sh = torques.active_torque_nm(Dof::ShoulderHorizontal, t_back, 0.0);
    let sv = torques.active_torque_nm(Dof::ShoulderVertical, t_back, 0.0);
    assert!(
        (sh + 0.65 * h).abs() < 1e-6,
        "backswing Sh {sh} vs -0.65 Th"
    );
    assert!(
        (sv + 0.65 * v).abs() < 1e-6,
        "backswing Sv {sv} vs -0.65 Tv"
    );
    let t_down = 0.95; // backswing off 0.331 s ago (8 tau_deact), downswing on 0.291 s
    let sh = torques.active_torque_nm(Dof::ShoulderHorizontal, t_down, 0.0);
    let sv = torques.active_torque_nm(Dof::ShoulderVertical, t_down, 0.0);
    assert!(sh > 0.999 * h && sh < h, "downswing Sh {sh} vs Th {h}");
    assert!(sv > 0.999 * v && sv < v, "downswing Sv {sv} vs Tv {v}");
    let g_h = torques
        .generators
        .get(Dof::ShoulderHorizontal, Phase::Downswing);
    let g_v = torques
        .generators
        .get(Dof::ShoulderVertical, Phase::Downswing);
    let dq = 20.0;
    assert!(
        (g_h.torque_nm(t_down, dq) / g_h.isometric_torque_nm(t_down)
            - g_v.torque_nm(t_down, dq) / g_v.isometric_torque_nm(t_down))
        .abs()
            < 1e-14,
        "both components follow the same law of their own velocity"
    );
}

#[test]
fn joint_torque_law_matches_direct_evaluation() {
    let torques = GolferTorques::new(&GolferParams::default(), &SwingTimings::default()).unwrap();
    for dof in Dof::ALL {
        let law = torques.joint_torque_law(dof);
        for (t, q, dq) in [(0.05, -0.1, -1.0), (0.7, -0.8, 0.5), (0.95, 0.3, 12.0)] {
            assert_eq!(law(t, q, dq), torques.joint_torque_nm(dof, t, q, dq));
            let split =
                torques.active_torque_nm(dof, t, dq) + torques.passive_torque_nm(dof, q, dq);
            assert_eq!(law(t, q, dq), split);
        }
    }
}

// ---------------------------------------------------------------- passive torques

fn passive(dof: Dof) -> PassiveJoint {
    PassiveJoint::new(&PassiveParams::default(), dof)
}

#[test]
fn passive_torques_restore_towards_the_soft_middle_on_every_joint() {
    // d/dq [s T(s (q - n))] = T'(x) < 0 on every joint: the elastic torque decreases
    // strictly with q (restoring) and crosses zero once, inside (q1, q2) of the table.
    for dof in Dof::ALL {
        let p = passive(dof);
        let mut previous = f64::INFINITY;
        let mut crossings = 0;
        for k in -300..=300 {
            let q = p.neutral_rad + k as f64 * 0.01;
            let t = p.elastic_torque_nm(q);
            assert!(t < previous, "{dof:?}: elastic torque must fall with q");
            if previous.is_finite() && previous > 0.0 && t <= 0.0 {
                crossings += 1;
                let x = p.table_angle_rad(q);
                assert!(x > p.curve.q1_rad && x < p.curve.q2_rad + 0.01);
            }
            previous = t;
        }
        assert_eq!(crossings, 1, "{dof:?}");
    }
}

#[test]
fn passive_damping_is_0_1_nms_per_rad() {
    for dof in Dof::ALL {
        let p = passive(dof);
        let d = p.torque_nm(0.2, 5.0) - p.torque_nm(0.2, 0.0);
        assert!((d + 0.5).abs() < 1e-12, "{dof:?}: -c dq = {d} vs -0.5 Nm");
    }
}

#[test]
fn passive_signs_large_backswing_angles_push_towards_the_downswing() {
    // (dof, backswing-extreme angle [rad], follow-through-extreme angle [rad])
    let cases = [
        (Dof::Pelvis, -1.0, 1.0), // pelvis turned far away from / towards the target
        (Dof::Torso, -1.0, 1.0),  // X-factor 57 deg / reverse
        (Dof::ShoulderHorizontal, -1.2, 2.6), // arm far across the chest / far behind
        (Dof::ShoulderVertical, -1.2, 2.2), // arm raised high / pushed down behind
        (Dof::Forearm, -1.6, 1.6), // pronated / supinated
        (Dof::Wrist, -1.0, 0.6),  // wrist cocked 57 deg / ulnar 34 deg
    ];
    for (dof, back, through) in cases {
        let p = passive(dof);
        let tb = p.elastic_torque_nm(back);
        let tt = p.elastic_torque_nm(through);
        println!("{dof:?}: T({back}) = {tb:.2} Nm, T({through}) = {tt:.2} Nm");
        assert!(
            tb > 2.0,
            "{dof:?}: backswing extreme {back} rad must push + : {tb}"
        );
        assert!(
            tt < -2.0,
            "{dof:?}: follow-through extreme {through} rad must push - : {tt}"
        );
    }
    // The wrist cock is resisted by the table's stiff side (k4 = 7.82/rad): a 57 deg cock gives
    // 0.79 exp(7.82 (1.0 - 0.22)) - 0.55 exp(-4.70 (1.0 + 0.31)) Nm towards release.
    let w = passive(Dof::Wrist).elastic_torque_nm(-1.0);
    let hand = 0.79 * (7.82f64 * 0.78).exp() - 0.55 * (-4.70f64 * 1.31).exp();
    assert!(
        (w - hand).abs() < 1e-9,
        "wrist cock: {w} vs hand value {hand}"
    );
}

/// Elite address and top-of-backswing poses in model coordinates [deg] (see docs/golfer.md
/// for the sources and how each was converted).
const ADDRESS_DEG: [f64; 6] = [0.0, 0.0, 0.0, 50.0, 0.0, 0.0];
const TOP_DEG: [f64; 6] = [-45.0, -45.0, -50.0, -5.0, -45.0, -27.0];

#[test]
fn elite_address_is_soft_and_top_of_backswing_meets_finite_resistance() {
    for dof in Dof::ALL {
        let p = passive(dof);
        let qa = ADDRESS_DEG[dof.index()].to_radians();
        let qt = TOP_DEG[dof.index()].to_radians();
        let ta = p.elastic_torque_nm(qa);
        let tt = p.elastic_torque_nm(qt);
        let h = 1e-6;
        let ka = -(p.elastic_torque_nm(qa + h) - p.elastic_torque_nm(qa - h)) / (2.0 * h);
        let kt = -(p.elastic_torque_nm(qt + h) - p.elastic_torque_nm(qt - h)) / (2.0 * h);
        println!(
            "{dof:?}: address {:.0} deg: {ta:.3} Nm, {ka:.2} Nm/rad; top {:.0} deg: {tt:.3} Nm, {kt:.2} Nm/rad",
            ADDRESS_DEG[dof.index()],
            TOP_DEG[dof.index()]
        );
        assert!(
            ta.abs() < 2.0,
            "{dof:?}: address must be soft (|T| < 2 Nm): {ta}"
        );
        assert!(
            tt.is_finite() && tt > 0.0,
            "{dof:?}: top resists towards the downswing: {tt}"
        );
        assert!(tt > ta + 1.0, "{dof:?}: top {tt} vs address {ta}");
    }
}
