//! `golfsim experiment NAME --quick` end to end: every experiment writes its files, the
//! manifest lists them and describes the run, the tables agree with each other, resuming a
//! finished or truncated mass run reproduces it, bad input writes nothing.
//!
//! Kept cheap: the fixture swing with free-body strikes in the drive and a rigid shaft in the
//! full-club impacts (the default flexible shaft costs about 0.6 s an impact), budgets of 4.

use std::path::{Path, PathBuf};

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("exp", name)
}

/// The feasible fixture swing of crates/golfsim/tests/drive.rs, cheap settings.
const SCENARIO: &str = "[swing.timings]
r = 0.48030305973631443
h_p = 0.508256931631957
p_off_back_s = 0.5266987366703559
ts_off_back_s = 0.73902008605343
a_off_back_s = 0.29433908580503576
w_on_back_s = 0.17744391365460332
w_off_back_s = 0.4880165461143388
p_off_down_s = 0.8638281207911389
ts_off_down_s = 0.925990116171284
a_on_down_s = 0.9376606877508069
a_off_down_s = 0.9034752821844261
w_on_down_s = 0.7606832340981015
w_off_down_s = 0.9775447110020967

[drive]
strike = \"free_body\"

[impact.full_club]
shaft = \"rigid\"
";

/// Runs an experiment into `dir/out`; returns the output directory and the manifest.
fn run(name: &str, extra: &[&str]) -> (PathBuf, serde_json::Value) {
    let dir = temp_dir(name);
    let scenario = dir.join("scenario_in.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let out = dir.join("out");
    let mut args = vec![
        "experiment",
        name,
        "--quick",
        "--threads",
        "2",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = golfsim(&args);
    assert!(
        o.status.success(),
        "{name}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let manifest = read_json(&out.join("manifest.json"));
    check_manifest(&out, &manifest, name);
    (out, manifest)
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
    )
    .expect("valid JSON")
}

fn check_manifest(out: &Path, m: &serde_json::Value, name: &str) {
    assert_eq!(m["experiment"], name);
    assert_eq!(m["status"], "complete");
    assert_eq!(m["size"], "quick");
    assert_eq!(m["program_version"], env!("CARGO_PKG_VERSION"));
    assert!(m["seed"].is_u64());
    assert!(m["wall_time_s"].as_f64().unwrap() > 0.0);
    assert!(m["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "--quick"));
    // The resolved scenario: the fixture swing and the scenario's own settings.
    assert_eq!(m["scenario"]["swing"]["timings"]["h_p"], 0.508256931631957);
    assert_eq!(m["scenario"]["drive"]["strike"], "free_body");
    for f in m["files"].as_array().unwrap() {
        let p = out.join(f.as_str().unwrap());
        assert!(
            p.is_file(),
            "the manifest lists {} but it is missing",
            p.display()
        );
        assert!(
            std::fs::metadata(&p).unwrap().len() > 0,
            "{} is empty",
            p.display()
        );
    }
    // No temporary files left behind.
    for e in std::fs::read_dir(out).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.ends_with(".tmp"), "left over {n}");
    }
}

/// A CSV as its header and rows of cells.
fn csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"))
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or(f64::NAN)
}

#[test]
fn figures_writes_the_model_figures_and_the_torque_velocity_curve_is_50_nm_at_rest() {
    let (out, m) = run("figures", &[]);
    for stem in [
        "torque_velocity",
        "activation",
        "passive",
        "example_flight",
        "impact_forces",
    ] {
        for ext in ["svg", "png"] {
            assert!(out.join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
        }
    }
    let (h, rows) = csv(&out.join("torque_velocity.csv"));
    let (w, t) = (col(&h, "shortening_velocity_radps"), col(&h, "torque_nm"));
    for r in &rows {
        let (wv, tv) = (num(&r[w]), num(&r[t]));
        if wv.abs() < 1e-9 {
            assert!((tv - 50.0).abs() < 1e-9, "T(0) = {tv}, isometric 50 N m");
        }
        if (wv - 10.0).abs() < 1e-9 {
            assert!(tv.abs() < 1e-9, "T(w_max) = {tv}, expected 0");
        }
        if wv < -0.05 {
            assert!(
                tv > 50.0 && tv < 75.0,
                "eccentric T({wv}) = {tv} must lie in (50, 1.5 * 50)"
            );
        }
    }
    let carry = m["summary"]["example_flight_carry_m"].as_f64().unwrap();
    assert!(
        carry > 150.0 && carry < 300.0,
        "example flight carry {carry} m"
    );
}

#[test]
fn free_body_tables_agree_with_each_other() {
    let (out, m) = run("free-body", &[]);
    let (h, rows) = csv(&out.join("impacts.csv"));
    assert_eq!(rows.len(), 4, "quick set: CF, toe, heel, face +2");
    let (f, b) = (
        col(&h, "full_ball_speed_mps"),
        col(&h, "free_body_ball_speed_mps"),
    );
    let diffs: Vec<f64> = rows.iter().map(|r| num(&r[f]) - num(&r[b])).collect();
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let reported = m["summary"]["full_minus_free_body"]["ball_speed_mps"]["mean"]
        .as_f64()
        .unwrap();
    assert!(
        (mean - reported).abs() < 1e-9,
        "mean from impacts.csv {mean}, summary {reported}"
    );
    for r in &rows {
        let v = num(&r[f]);
        assert!(v > 40.0 && v < 90.0, "full-club ball speed {v} m/s");
    }
    let (dh, drows) = csv(&out.join("differences.csv"));
    assert_eq!(drows.len(), 5);
    assert!((num(&drows[0][col(&dh, "mean_full_minus_free_body")]) - reported).abs() < 1e-9);
    let (_, spin) = csv(&out.join("head_spin.csv"));
    assert_eq!(spin.len(), 3);
    let (_, map) = csv(&out.join("face_map.csv"));
    assert_eq!(map.len(), 9);
    let (_, hosel) = csv(&out.join("hosel.csv"));
    assert!(
        hosel.len() > 10,
        "the hosel history has {} samples",
        hosel.len()
    );
    for stem in ["face_map", "head_spin", "hosel", "differences"] {
        assert!(out.join(format!("{stem}.png")).is_file(), "{stem}.png");
    }
}

#[test]
fn loft_mean_carry_is_the_mean_over_the_deliveries() {
    let dir = temp_dir("loft-csv");
    let deliveries = dir.join("d.csv");
    std::fs::write(
        &deliveries,
        "id,club_speed_kmh,attack_angle_deg,club_path_deg,face_angle_deg,dynamic_loft_deg,dynamic_lie_deg\n\
         a,185,-3.65,2.2,1.08,12.2,58.2\nb,173,0.616,4.32,2.58,17.4,55.4\n",
    )
    .unwrap();
    let (out, m) = run(
        "loft",
        &["--free-body", "--deliveries", deliveries.to_str().unwrap()],
    );
    let (h, rows) = csv(&out.join("carry_vs_loft.csv"));
    assert_eq!(rows.len(), 3);
    let (bh, by) = csv(&out.join("carry_by_delivery.csv"));
    assert_eq!(by.len(), 2);
    for (i, r) in rows.iter().enumerate() {
        let mean = num(&r[col(&h, "mean_carry_m")]);
        let from = (num(&by[0][i + 1]) + num(&by[1][i + 1])) / 2.0;
        assert!(
            (mean - from).abs() < 1e-9,
            "loft row {i}: {mean} vs {from} ({bh:?})"
        );
        assert!(mean > 100.0 && mean < 300.0, "mean carry {mean} m");
    }
    let best = m["summary"]["best_loft_deg"].as_f64().unwrap();
    assert!((8.0..=12.0).contains(&best), "best loft {best}");
}

#[test]
fn mass_runs_resumes_to_the_same_result_and_the_default_mass_is_not_reoptimised() {
    let (out, m) = run("mass", &["--budget", "4"]);
    let (h, rows) = csv(&out.join("mass.csv"));
    assert_eq!(rows.len(), 3);
    let (mg, opt, ev) = (
        col(&h, "mass_g"),
        col(&h, "optimised"),
        col(&h, "evaluations"),
    );
    let masses: Vec<f64> = rows.iter().map(|r| num(&r[mg])).collect();
    assert_eq!(masses, vec![190.0, 200.0, 210.0]);
    assert_eq!(num(&rows[1][opt]), 0.0);
    assert_eq!(num(&rows[1][ev]), 0.0);
    assert!(num(&rows[0][ev]) >= 4.0);
    assert_eq!(m["budget_evaluations"], 4);
    let before = std::fs::read_to_string(out.join("mass.csv")).unwrap();

    // Drop the last completed point from the checkpoint and resume: it is recomputed
    // bit for bit (same seed, same warm start).
    let ck_path = out.join("experiment-checkpoint.json");
    let mut ck = read_json(&ck_path);
    ck["points"].as_array_mut().unwrap().pop();
    std::fs::write(&ck_path, serde_json::to_string(&ck).unwrap()).unwrap();
    let scenario = out.parent().unwrap().join("scenario_in.toml");
    let o = golfsim(&[
        "experiment",
        "mass",
        "--quick",
        "--budget",
        "4",
        "--resume",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let after = std::fs::read_to_string(out.join("mass.csv")).unwrap();
    assert_eq!(before, after, "the resumed run differs");

    // A resume with another plan is refused.
    let o = golfsim(&[
        "experiment",
        "mass",
        "--quick",
        "--budget",
        "5",
        "--resume",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("plan"));
}

#[test]
fn shaft_profile_keeps_the_factors_within_their_bounds() {
    let (out, m) = run("shaft-profile", &["--budget", "4"]);
    let factors = m["summary"]["factors"].as_array().unwrap();
    assert_eq!(factors.len(), 5);
    for f in factors {
        let f = f.as_f64().unwrap();
        assert!((0.5..=2.0).contains(&f), "factor {f} outside [0.5, 2]");
    }
    let (h, rows) = csv(&out.join("profile.csv"));
    assert_eq!(rows.len(), 51);
    for r in &rows {
        assert!(num(&r[col(&h, "ei_optimal_nm2")]) > 0.0);
    }
    let (_, cmp) = csv(&out.join("comparison.csv"));
    assert!(cmp.iter().any(|r| r[0] == "carry_m"));
}

#[test]
fn shaft_profile_nested_runs_an_inner_search_per_swing_and_bad_nested_values_write_nothing() {
    let (out, m) = run("shaft-profile", &["--budget", "4", "--nested", "3"]);
    let r = read_json(&out.join("results.json"));
    assert_eq!(r["search"]["form"], "nested");
    assert_eq!(r["search"]["inner_budget"], 3);
    assert_eq!(m["settings"]["search"]["form"], "nested");
    let swings = r["evaluations"].as_u64().unwrap();
    let drives = r["drives_this_session"].as_u64().unwrap();
    // Every swing's inner search spends at least its budget, plus one for the best swing.
    assert!(
        drives >= 3 * (swings + 1),
        "{drives} drives for {swings} swings"
    );
    for f in r["factors"].as_array().unwrap() {
        assert!((0.5..=2.0).contains(&f.as_f64().unwrap()));
    }
    assert!(out.join("profile.csv").is_file());
    for (name, nested, message) in [
        ("shaft-profile", "0", "at least 1"),
        ("mass", "3", "only shaft-profile"),
    ] {
        let dir = temp_dir("nested-bad").join(name);
        let o = golfsim(&[
            "experiment",
            name,
            "--quick",
            "--nested",
            nested,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_ne!(o.status.code(), Some(0));
        assert!(String::from_utf8_lossy(&o.stderr).contains(message));
        assert!(!dir.exists(), "nothing written for a bad --nested");
    }
}

#[test]
fn sweep_sets_the_parameter_and_a_bad_path_writes_nothing() {
    let (out, m) = run(
        "sweep",
        &["--param", "club.head.loft_deg", "--values", "8,10"],
    );
    let (h, rows) = csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 2);
    let v = col(&h, "club.head.loft_deg");
    assert_eq!(num(&rows[0][v]), 8.0);
    assert_eq!(m["settings"]["path"], "club.head.loft_deg");
    // The dynamic loft follows the head's loft at the same swing.
    let dl = col(&h, "dynamic_loft_deg");
    let shift = num(&rows[1][dl]) - num(&rows[0][dl]);
    assert!(shift > 0.0, "dynamic loft must rise with loft, got {shift}");

    let dir = temp_dir("sweep-bad");
    let out = dir.join("out");
    let o = golfsim(&[
        "experiment",
        "sweep",
        "--quick",
        "--param",
        "club.head.no_such_deg",
        "--values",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("club.head.no_such_deg"));
    assert!(!out.join("manifest.json").exists());
}

#[test]
fn a_budget_for_a_run_that_does_not_optimise_is_reported_as_unused() {
    let dir = temp_dir("loft-budget");
    let out = dir.join("out");
    let o = golfsim(&[
        "experiment",
        "loft",
        "--quick",
        "--budget",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: --budget 5 will not be used: experiment loft does not optimise"),
        "{err}"
    );
    assert!(read_json(&out.join("manifest.json"))["budget_evaluations"].is_null());
}
