//! `golfsim drive` and `golfsim export` end to end: exit codes, the JSON contract, the files.

use std::path::PathBuf;

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("drive", name)
}

/// The feasible fixture swing of crates/golfsim/tests/drive.rs.
const FIXTURE: &str = "[swing.timings]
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
";

#[test]
fn the_reference_swing_is_reported_as_discarded_with_exit_code_1() {
    let out = golfsim(&["drive", "--reference", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["discarded"]["reason"], "too_close_to_body");
    assert!(v["discarded"]["distance_from_feasible"].as_f64().unwrap() > 0.0);
    let text = golfsim(&["drive", "--reference"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("DISCARDED"));
}

#[test]
fn a_feasible_swing_gives_the_09_interface_json_and_the_files() {
    let dir = temp_dir("fixture");
    let scenario = dir.join("fixture.toml");
    std::fs::write(&scenario, FIXTURE).unwrap();
    let out_dir = dir.join("out");
    let out = golfsim(&[
        "drive",
        "--scenario",
        scenario.to_str().unwrap(),
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    for key in [
        "swing",
        "delivery",
        "launch",
        "impact",
        "flight",
        "ball",
        "diagnostics",
    ] {
        assert!(v[key].is_object(), "{key} in {v}");
    }
    let carry = v["flight"]["carry_m"].as_f64().unwrap();
    assert!(carry > 100.0, "{carry}");
    assert_eq!(
        v["swing"]["timings"]["h_p"].as_f64(),
        Some(0.508256931631957)
    );
    for f in [
        "swing.csv",
        "impact.csv",
        "candidates.csv",
        "swing_joint_angles.svg",
        "swing_torques.png",
        "swing_grip.svg",
        "swing_clubhead_path.svg",
        "swing_stick_figures.png",
    ] {
        assert!(out_dir.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out_dir.join("swing.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "t_s",
        "wrist_angle_deg",
        "pelvis_passive_torque_nm",
        "x_factor_deg",
        "grip_euler_y_deg",
        "shaft_droop_m",
    ] {
        assert!(header.split(',').any(|h| h == c), "{c} in {header}");
    }
    // The summary names the carry in yards and metres and the tee height.
    let text = golfsim(&["drive", "--scenario", scenario.to_str().unwrap()]);
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(
        s.contains(" yd (") && s.contains("tee height") && s.contains("tempo"),
        "{s}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_drive_section_names_the_field() {
    let dir = temp_dir("bad");
    let scenario = dir.join("bad.toml");
    std::fs::write(&scenario, "[drive]\ntee_depth_m = 0.2\n").unwrap();
    let out = golfsim(&["drive", "--scenario", scenario.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("drive.tee_depth_m = 0.2"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_writes_urdf_and_mjcf_of_the_golfer_and_club() {
    let urdf = golfsim(&["export", "--format", "urdf"]);
    assert!(urdf.status.success());
    let u = String::from_utf8_lossy(&urdf.stdout);
    assert!(u.contains("<robot") && u.contains("pelvis_rotation") && u.contains("club"));
    let mjcf = golfsim(&["export", "--format", "mjcf"]);
    assert!(mjcf.status.success());
    let m = String::from_utf8_lossy(&mjcf.stdout);
    assert!(m.contains("<mujoco") && m.contains("connect") && m.contains("wrist_deviation"));
    // The shaft as a segment chain by default: its segments are bodies.
    assert!(m.contains("shaft_seg"), "chain segments in the MJCF");
    let rigid = golfsim(&["export", "--format", "urdf", "--shaft", "rigid"]);
    assert!(!String::from_utf8_lossy(&rigid.stdout).contains("shaft_seg"));
}

/// The repository's root (the tests run in the crate's directory).
fn repo(path: &str) -> String {
    format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_shipped_scenario_file_validates() {
    let dir = repo("models");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            let p = path.to_str().unwrap();
            let out = golfsim(&["validate", p]);
            assert!(
                out.status.success(),
                "{p}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            n += 1;
        }
    }
    assert!(n >= 3, "{n} scenario files in {dir}");
}

#[test]
fn the_shipped_flexible_swing_reproduces_its_optimiser_run_and_warns_about_the_deflection() {
    // The optimiser's own drive of this swing (docs/figures/flexible_u0333/drive.json).
    let stored: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo("docs/figures/flexible_u0333/drive.json")).unwrap(),
    )
    .unwrap();
    let out = golfsim(&[
        "drive",
        "--scenario",
        &repo("models/flexible_u0333.toml"),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let carry = |v: &serde_json::Value| v["flight"]["carry_m"].as_f64().unwrap();
    // 1 mm: the drive's numerical resolution is about 1e-4 m (docs/drive.md).
    assert!(
        (carry(&v) - carry(&stored)).abs() < 1e-3,
        "carry {} m against the optimiser's {} m",
        carry(&v),
        carry(&stored)
    );
    let warnings = v["diagnostics"]["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].as_str().unwrap().contains("droop"));
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning: peak shaft droop"));
}

#[test]
fn an_out_directory_that_cannot_be_made_fails_before_the_run_prints_anything() {
    let dir = temp_dir("bad-out");
    let file = dir.join("a_file");
    std::fs::write(&file, "not a directory").unwrap();
    let out = golfsim(&["drive", "--out", file.join("out").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        out.stdout.is_empty(),
        "printed a summary before failing: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot create") && err.contains("a_file"),
        "{err}"
    );
}
