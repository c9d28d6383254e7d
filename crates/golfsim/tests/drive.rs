//! The complete drive (06-drive-and-optimization.md): discard reasons from constructed cases,
//! the ball placement, convergence of the best carry in the candidate sampling,
//! bit-identical repeats, and the JSON of 09-interface.md.

use golfsim::drive::output::{discard_json, drive_json};
use golfsim::drive::{DiscardReason, DriveModel, DriveOutcome};
use golfsim::golfer::SwingTimings;
use golfsim::params::Scenario;

/// A feasible swing of the default model, found by `examples/drive_search.rs -- 200 400` (seed 7,
/// rtol 1e-6; a fixture, not an optimum).
const FEASIBLE: [f64; 13] = [
    0.48030305973631443,
    0.508256931631957,
    0.5266987366703559,
    0.73902008605343,
    0.29433908580503576,
    0.17744391365460332,
    0.4880165461143388,
    0.8638281207911389,
    0.925990116171284,
    0.9376606877508069,
    0.9034752821844261,
    0.7606832340981015,
    0.9775447110020967,
];

const M_PER_YD: f64 = 0.9144;

fn feasible() -> SwingTimings {
    SwingTimings::from_vector(&FEASIBLE)
}

fn model(f: impl FnOnce(&mut Scenario)) -> DriveModel {
    let mut s = Scenario::default();
    f(&mut s);
    DriveModel::new(&s).expect("valid scenario")
}

fn outcome(m: &DriveModel, t: &SwingTimings) -> DriveOutcome {
    match m.evaluate(t) {
        Ok(o) => o,
        Err(d) => panic!("expected a feasible drive: {d}"),
    }
}

#[test]
fn the_reference_swing_is_discarded_as_too_close_to_the_body() {
    // The reference timings bring the head into the tee band behind the golfer's trail side,
    // at most 0.168 m in front of the pelvis axis (docs/drive.md).
    let d = model(|_| {})
        .evaluate(&SwingTimings::default())
        .unwrap_err();
    match d.reason {
        DiscardReason::TooCloseToBody {
            best_distance_m,
            min_distance_m,
        } => {
            assert!(best_distance_m < min_distance_m, "{d}");
            assert!((best_distance_m - 0.168).abs() < 0.01, "{d}");
        }
        _ => panic!("expected too close, got {d}"),
    }
    assert!(d.distance_from_feasible() > 2.0 && d.distance_from_feasible() < 3.0);
    assert!(
        d.max_constraint_drift_m < 1e-9,
        "{}",
        d.max_constraint_drift_m
    );
}

#[test]
fn each_discard_reason_is_triggered_by_a_constructed_case() {
    let reference = SwingTimings::default();
    // Face: allow any distance; the reference's band instants have the face > 90 deg open.
    let d = model(|s| s.drive.min_ball_distance_m = -10.0)
        .evaluate(&reference)
        .unwrap_err();
    assert!(
        matches!(d.reason, DiscardReason::FaceTooOpenOrClosed { best_face_angle_deg, .. } if best_face_angle_deg > 10.0),
        "{d}"
    );
    let face = d.distance_from_feasible();
    assert!((1.0..2.0).contains(&face), "{face}");

    // Ground: a tee pushed in to leave 1.6 mm: the sole (about 30 mm below the ball's lowest
    // point on this descending path) reaches the ground before the ball can be that low.
    let d = model(|s| s.drive.tee_depth_m = 0.1)
        .evaluate(&reference)
        .unwrap_err();
    assert!(
        matches!(d.reason, DiscardReason::GroundContact { depth_m, .. } if depth_m > 0.0),
        "{d}"
    );
    let ground = d.distance_from_feasible();
    assert!((3.0..4.0).contains(&ground), "{ground}");

    // Too close: the reference swing (above), and any swing with a 5 m threshold.
    let d = model(|s| s.drive.min_ball_distance_m = 5.0)
        .evaluate(&feasible())
        .unwrap_err();
    assert!(
        matches!(d.reason, DiscardReason::TooCloseToBody { .. }),
        "{d}"
    );
    let close = d.distance_from_feasible();
    assert!((2.0..3.0).contains(&close), "{close}");

    // Head too high: the address sole 0.6 m above the ground; the downswing comes back to
    // about the address height and stays far above a 4 in tee.
    let d = model(|s| s.golfer.address_sole_clearance_m = 0.6)
        .evaluate(&reference)
        .unwrap_err();
    assert!(
        matches!(d.reason, DiscardReason::HeadTooHigh { lowest_ball_bottom_m, max_tee_height_m } if lowest_ball_bottom_m > max_tee_height_m),
        "{d}"
    );
    let high = d.distance_from_feasible();
    assert!((4.0..5.0).contains(&high), "{high}");
    // The grades order the reasons by how far the pipeline got.
    assert!(face < close && close < ground && ground < high);
}

#[test]
fn a_feasible_drive_places_the_ball_on_a_legal_tee_touching_the_face() {
    let m = model(|_| {});
    let o = outcome(&m, &feasible());
    let h_max = m.params().max_tee_height_m();
    assert!(
        o.tee_height_m >= -1e-12 && o.tee_height_m <= h_max + 1e-12,
        "tee {}",
        o.tee_height_m
    );
    assert!(o.impact_time_s > o.top_of_backswing_time_s);
    assert!(
        o.feasible_intervals
            .iter()
            .any(|(a, b)| o.impact_time_s >= *a && o.impact_time_s <= *b),
        "{} in {:?}",
        o.impact_time_s,
        o.feasible_intervals
    );
    assert!(o.delivery.face_angle_deg.abs() <= m.params().max_face_angle_deg + 1e-9);
    assert!(-o.ball_position_m.y >= m.params().min_ball_distance_m - 1e-9);
    assert_eq!(o.impact.rest_position_W, o.ball_position_m);
    // The ball touches the face at CF: the delivery's impact location is CF (1e-9 mm).
    assert!(
        o.delivery.impact_heel_toe_mm.abs() < 1e-9,
        "{:?}",
        o.delivery
    );
    assert!(
        o.delivery.impact_vertical_mm.abs() < 1e-9,
        "{:?}",
        o.delivery
    );
    assert!(o.max_constraint_drift_m < 1e-9);
    // The chosen instant is the best candidate evaluated.
    let best = o
        .candidates
        .iter()
        .filter(|c| !c.carry_m.is_nan())
        .fold(f64::NEG_INFINITY, |a, c| a.max(c.carry_m));
    assert_eq!(best, o.flight.carry_m);
}

#[test]
fn the_best_carry_is_converged_in_the_candidate_sampling_to_0_1_yd() {
    let t = feasible();
    // The default thresholds and a 45 deg face limit. On this swing both optima are at an end
    // of the feasible interval (with 10 deg where the face reaches its limit), measured 140.025510 and 141.762578 m: the 24-sample grid (every 0.1-0.3 ms)
    // finds nothing better inside, so the end-of-interval shortcut misses no interior maximum.
    for face in [10.0, 45.0] {
        let run = |samples: usize, tol: f64| {
            outcome(
                &model(|s| {
                    s.drive.max_face_angle_deg = face;
                    s.drive.candidate_samples = samples;
                    s.drive.candidate_time_tolerance_s = tol;
                }),
                &t,
            )
        };
        let defaults = golfsim::drive::DriveParams::default();
        let base = run(
            defaults.candidate_samples,
            defaults.candidate_time_tolerance_s,
        );
        let fine = run(24, 2e-6);
        let coarse = run(3, 2e-5);
        let d = (base.flight.carry_m - fine.flight.carry_m).abs() / M_PER_YD;
        let dc = (coarse.flight.carry_m - fine.flight.carry_m).abs() / M_PER_YD;
        eprintln!(
            "face limit {face}: carry default {:.6} m at {:.6} s ({} candidates), fine {:.6} m at {:.6} s ({}), coarse {:.6} m ({}): {d:.2e} yd, {dc:.2e} yd; intervals {:?}",
            base.flight.carry_m,
            base.impact_time_s,
            base.candidates.len(),
            fine.flight.carry_m,
            fine.impact_time_s,
            fine.candidates.len(),
            coarse.flight.carry_m,
            coarse.candidates.len(),
            base.feasible_intervals
        );
        assert!(
            d < 0.1,
            "face limit {face}: default {} m vs fine {} m: {d} yd",
            base.flight.carry_m,
            fine.flight.carry_m
        );
    }
}

#[test]
fn the_same_input_gives_bit_identical_output_on_any_thread() {
    let m = model(|_| {});
    let t = feasible();
    let a = m.evaluate(&t);
    let b = m.evaluate(&t);
    assert_eq!(a, b);
    let c = std::thread::scope(|s| s.spawn(|| m.evaluate(&t)).join().unwrap());
    assert_eq!(a, c);
    let d1 = m.evaluate(&SwingTimings::default());
    let d2 = m.evaluate(&SwingTimings::default());
    assert_eq!(d1, d2);
    // And the JSON, apart from the evaluation time.
    let o = a.unwrap();
    assert_eq!(drive_json(&o, 0.0), drive_json(&c.unwrap(), 0.0));
}

#[test]
fn drive_json_has_the_09_interface_keys() {
    let m = model(|_| {});
    let o = outcome(&m, &feasible());
    let v = drive_json(&o, 0.01);
    let keys = |path: &str, names: &[&str]| {
        for n in names {
            assert!(!v[path][n].is_null(), "{path}.{n} missing in {v}");
        }
    };
    keys(
        "swing",
        &["impact_time_s", "top_of_backswing_time_s", "tempo"],
    );
    for n in golfsim::golfer::timing::TIMING_NAMES {
        assert!(v["swing"]["timings"][n].is_f64(), "{n}");
    }
    keys(
        "delivery",
        &[
            "club_speed_mps",
            "attack_angle_deg",
            "club_path_deg",
            "face_angle_deg",
            "dynamic_loft_deg",
            "dynamic_lie_deg",
            "closure_rate_rpm",
            "loft_rate_rpm",
            "lie_rate_rpm",
        ],
    );
    keys(
        "launch",
        &[
            "ball_speed_mps",
            "launch_angle_deg",
            "azimuth_deg",
            "backspin_rpm",
            "sidespin_rpm",
            "rifle_spin_rpm",
            "total_spin_rpm",
            "spin_axis_deg",
        ],
    );
    keys(
        "impact",
        &[
            "smash_factor",
            "contact_time_s",
            "peak_normal_force_n",
            "normal_impulse_ns",
            "normal_cor",
            "head_angular_velocity_after_rpm",
        ],
    );
    keys(
        "flight",
        &[
            "carry_m",
            "offline_m",
            "apex_m",
            "flight_time_s",
            "descent_angle_deg",
            "landing_speed_mps",
        ],
    );
    assert_eq!(v["ball"]["position_m"].as_array().unwrap().len(), 3);
    assert_eq!(v["ball"]["tee_height_m"].as_f64(), Some(o.tee_height_m));
    keys(
        "diagnostics",
        &["max_constraint_drift_m", "evaluation_time_s"],
    );
    let d = m.evaluate(&SwingTimings::default()).unwrap_err();
    let v = discard_json(&d, &SwingTimings::default(), 0.0);
    assert_eq!(v["discarded"]["reason"], "too_close_to_body");
}

/// The golfer swinging the flexible club (`drive.shaft = "ritz"`): the `auto` integrator
/// picks the explicit method for `u0111` (no stiff mode) and the implicit one for `u0333`
/// (overdamped second torsion mode), and on `u0111` the two integrators give the same drive.
#[test]
fn flexible_club_drive_u0111_explicit_and_implicit_agree_on_carry_to_0_1_yd() {
    use golfsim::drive::PhaseTimes;
    use golfsim::impact::full_club::FullClubShaft;
    use golfsim::ode::{MethodChoice as SwingMethod, STIFF_RATE_PER_S};
    use golfsim::shaft::RitzCounts;
    let flexible = |counts: &str, method: SwingMethod| {
        model(|s| {
            s.drive.shaft = FullClubShaft::Ritz;
            s.drive.swing_method = method;
            s.club.shaft.coordinates = RitzCounts::parse(counts).unwrap();
        })
    };
    // The stored best swing (optimised with the rigid club; the FEASIBLE fixture misses the
    // ball with the flexible club: its head's lowest point stays 0.46 m up).
    let stored = Scenario::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/best_swing.toml").as_ref(),
    )
    .expect("models/best_swing.toml");
    let best = stored.swing.timings.expect("stored timings");
    let mut runs = Vec::new();
    for method in [SwingMethod::Auto, SwingMethod::Sdirk4] {
        let m = flexible("u0111", method);
        let run = m.run(&best, &mut PhaseTimes::default()).expect("swing");
        let rate = run.golfer.stiffest_elastic_rate_per_s;
        assert!(
            rate > 100.0 && rate < STIFF_RATE_PER_S,
            "u0111 stiffest rate {rate} 1/s (first torsion mode, expected about 236)"
        );
        let o = run
            .result
            .as_ref()
            .expect("feasible with the flexible club");
        let history = m.swing_history(&run, o.impact_time_s);
        let deflections = m.shaft_deflections(&run, &history);
        let peak_lead = deflections.iter().map(|d| d[0].abs()).fold(0.0, f64::max);
        assert!(
            peak_lead > 1e-3,
            "the shaft bends in the swing: peak lead {peak_lead} m"
        );
        // The validity warning fires exactly when lead or droop passes 10 % of the flexible
        // length; the rigid-club swing drives this shaft to about a quarter of it.
        let peak = deflections
            .iter()
            .map(|d| d[0].abs().max(d[1].abs()))
            .fold(0.0, f64::max);
        let ratio = peak / run.golfer.flexible_length_m;
        let warnings = m.shaft_deflection_warnings(&run, o.impact_time_s);
        assert!(
            ratio > 0.1 && warnings.len() == 1,
            "peak deflection {peak} m = {ratio} of the flexible length: warnings {warnings:?}"
        );
        runs.push((o.flight.carry_m, run.swing.solution.stats));
    }
    let rigid = model(|_| {});
    let run = rigid.run(&best, &mut PhaseTimes::default()).expect("swing");
    let t = run.result.as_ref().expect("feasible").impact_time_s;
    assert!(rigid.shaft_deflection_warnings(&run, t).is_empty());
    let ((c_explicit, st_e), (c_implicit, st_i)) = (runs[0], runs[1]);
    eprintln!(
        "u0111 carry: explicit {c_explicit} m ({st_e:?}), implicit {c_implicit} m ({st_i:?})"
    );
    assert_eq!(
        st_e.lu_factorisations, 0,
        "auto picked the explicit method for u0111"
    );
    assert!(st_i.lu_factorisations > 0);
    assert!(
        (c_explicit - c_implicit).abs() < 0.1 * M_PER_YD,
        "u0111 carry: Dormand-Prince {c_explicit} m vs SDIRK4 {c_implicit} m (limit 0.1 yd)"
    );
    let stiff = flexible("u0333", SwingMethod::Auto);
    let run = stiff.run(&best, &mut PhaseTimes::default()).expect("swing");
    assert!(run.golfer.stiffest_elastic_rate_per_s > STIFF_RATE_PER_S);
    assert!(
        run.swing.solution.stats.lu_factorisations > 0,
        "auto picked SDIRK4 for u0333"
    );
}

/// Projecting the torso loop only past 3e-11 m / 3e-10 m/s (the default) instead of after
/// every swing step: against the tight reference (rtol 1e-9, projecting every step) the
/// carry is no further off than twice the every-step drive's own error at the default
/// tolerance, the loop stays below 1e-9 m, and the swing takes fewer right-hand sides (no
/// restart of the reused last evaluation after a skipped projection).
#[test]
fn projecting_the_loop_past_3e_11_m_only_is_as_accurate_as_every_step_against_rtol_1e_9() {
    let t = feasible();
    let lazy_model = model(|_| {});
    let every = |s: &mut Scenario| {
        s.drive.swing_projection_trigger_m = 0.0;
        s.drive.swing_projection_trigger_mps = 0.0;
    };
    let every_model = model(every);
    let tight_model = model(|s| {
        every(s);
        s.drive.swing_rtol = 1e-9;
        s.drive.swing_atol = 1e-9;
    });
    let lazy = outcome(&lazy_model, &t);
    let each = outcome(&every_model, &t);
    let tight = outcome(&tight_model, &t);
    let dc = (lazy.flight.carry_m - tight.flight.carry_m).abs();
    let d_tol = (each.flight.carry_m - tight.flight.carry_m).abs();
    let swing_rhs = |m: &DriveModel| {
        let mut times = golfsim::drive::PhaseTimes::default();
        m.run(&t, &mut times)
            .unwrap()
            .swing
            .solution
            .stats
            .rhs_evaluations
    };
    let (n_lazy, n_every) = (swing_rhs(&lazy_model), swing_rhs(&every_model));
    eprintln!(
        "carry {} (trigger), {} (every step), {} m (rtol 1e-9): off by {dc:.2e} and \
         {d_tol:.2e} m; drift {:.2e} vs {:.2e} m; swing right-hand sides {n_lazy} vs {n_every}",
        lazy.flight.carry_m,
        each.flight.carry_m,
        tight.flight.carry_m,
        lazy.max_constraint_drift_m,
        each.max_constraint_drift_m
    );
    assert!(
        dc <= 2.0 * d_tol,
        "with the trigger the carry is {dc:e} m off the rtol-1e-9 reference, projecting every \
         step {d_tol:e} m (limit twice that)"
    );
    assert!(lazy.max_constraint_drift_m < 1e-9);
    assert!(
        n_lazy < n_every,
        "{n_lazy} right-hand sides with the trigger, {n_every} projecting every step"
    );
}

#[test]
fn the_shaft_over_deflected_discard_fires_past_its_limit_only_with_a_flexible_shaft() {
    use golfsim::drive::DiscardReason;
    use golfsim::impact::full_club::FullClubShaft;
    use golfsim::shaft::RitzCounts;
    let stored = Scenario::load(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/best_swing.toml").as_ref(),
    )
    .expect("models/best_swing.toml");
    let best = stored.swing.timings.expect("stored timings");
    let drive = |flexible: bool, limit: Option<f64>| {
        model(|s| {
            if flexible {
                s.drive.shaft = FullClubShaft::Ritz;
                s.club.shaft.coordinates = RitzCounts::parse("u0111").unwrap();
            }
            s.drive.max_shaft_deflection_fraction = limit;
        })
        .evaluate(&best)
    };
    // The rigid-club swing drives the u0111 shaft to about a quarter of its flexible length.
    let free = drive(true, None).expect("feasible without the limit");
    let loose = drive(true, Some(0.5)).expect("feasible under a 50 % limit");
    assert_eq!(free.flight.carry_m, loose.flight.carry_m);
    let d = drive(true, Some(0.1)).expect_err("discarded past 10 %");
    let DiscardReason::ShaftOverDeflected {
        peak_fraction,
        max_fraction,
        ..
    } = d.reason
    else {
        panic!("wrong reason: {d}");
    };
    assert!(peak_fraction > 0.1 && peak_fraction < 0.5 && max_fraction == 0.1);
    assert_eq!(d.code(), "shaft_over_deflected");
    let g = d.distance_from_feasible();
    assert!(
        g > 0.25 && g < 0.5,
        "graded below every earlier discard: {g}"
    );
    // A rigid club has no deflection to limit.
    assert!(drive(false, Some(0.1)).is_ok());
}
