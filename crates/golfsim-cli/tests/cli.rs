//! End-to-end tests of the `golfsim` binary: exit codes, stdout/stderr contract, files.

use std::path::PathBuf;

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("cli", name)
}

#[test]
fn flight_json_has_the_contract_keys_and_nothing_else_on_stdout() {
    let out = golfsim(&[
        "flight",
        "--ball-speed",
        "150mph",
        "--launch-angle",
        "12",
        "--backspin",
        "2800",
        "--run",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    for key in [
        "carry_m",
        "offline_m",
        "apex_m",
        "flight_time_s",
        "descent_angle_deg",
        "landing_speed_mps",
        "total_m",
        "roll_m",
    ] {
        assert!(v["flight"][key].is_number(), "flight.{key} missing in {v}");
    }
}

#[test]
fn units_on_the_command_line_agree() {
    let carry = |speed: &str| {
        let out = golfsim(&["flight", "--ball-speed", speed, "--json"]);
        assert!(out.status.success());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["flight"]["carry_m"].as_f64().unwrap()
    };
    let a = carry("150mph");
    let b = carry("67.056");
    let c = carry("241.4016km/h");
    assert!((a - b).abs() < 1e-9 && (a - c).abs() < 1e-6, "{a} {b} {c}");
}

#[test]
fn bad_flags_fail_with_a_message_naming_the_option() {
    for (args, needle) in [
        (vec!["flight", "--ball-speed", "-5"], "ball-speed"),
        (vec!["flight", "--launch-angle", "95"], "launch-angle"),
        (vec!["flight", "--ball-speed", "NaN"], "not a number"),
        (vec!["flight", "--ball-speed", "70furlongs"], "unknown unit"),
        (
            vec!["flight", "--humidity", "120"],
            "--humidity [%] (environment.air.relative_humidity_percent) = 120",
        ),
        (
            vec!["flight", "--ball-speed", "1e9"],
            "--ball-speed [m/s] = 1000000000: must be within [0, 150]",
        ),
        (
            vec!["flight", "--spin", "40000", "--spin-axis", "10"],
            "--spin, --spin-axis [rpm, deg] give backspin_rpm = 39392",
        ),
    ] {
        let out = golfsim(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr {err:?} should name {needle}"
        );
        assert!(out.stdout.is_empty(), "nothing on stdout on error");
    }
}

#[test]
fn batch_reports_bad_rows_with_line_numbers_and_writes_the_good_ones() {
    let dir = temp_dir("batch");
    let input = dir.join("launches.csv");
    std::fs::write(
        &input,
        "id,ball_speed_mph,launch_angle_deg,backspin_rpm,sidespin_rpm\n\
         a,167,10.9,2686,0\n\
         b,-3,10,2500,0\n\
         c,140,13.2,2611,-200\n\
         d,150,x,2500,0\n",
    )
    .unwrap();
    let output = dir.join("results.csv");
    let out = golfsim(&[
        "flight",
        "--launches",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "a failed row makes the exit non-zero"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 3") && err.contains("line 5"), "{err}");
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let headers = reader.headers().unwrap().clone();
    let carry = headers.iter().position(|h| h == "carry_m").unwrap();
    let error = headers.iter().position(|h| h == "error").unwrap();
    assert!(!rows[0][carry].is_empty() && rows[0][error].is_empty());
    assert!(rows[1][carry].is_empty() && !rows[1][error].is_empty());
    assert!(!rows[2][carry].is_empty());
    assert!(!rows[3][error].is_empty());
    // JSON lines on stdout.
    let out = golfsim(&["flight", "--launches", input.to_str().unwrap(), "--json"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 4);
    for line in text.lines() {
        let _: serde_json::Value = serde_json::from_str(line).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn defaults_validate_and_an_unknown_field_is_rejected() {
    let dir = temp_dir("validate");
    let out = golfsim(&["defaults"]);
    assert!(out.status.success());
    let file = dir.join("s.toml");
    std::fs::write(&file, &out.stdout).unwrap();
    assert!(golfsim(&["validate", file.to_str().unwrap()])
        .status
        .success());
    std::fs::write(&file, "[environment.air]\naltitude_metres = 3\n").unwrap();
    let out = golfsim(&["validate", file.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("altitude_metres"));
    std::fs::write(&file, "[ball]\nmass_kg = nan\n").unwrap();
    let out = golfsim(&["validate", file.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ball.mass_kg"), "{err}");
    // The file is named once, at the start.
    let name = file.to_str().unwrap();
    assert!(
        err.starts_with(&format!("error: {name}: invalid scenario:")),
        "{err}"
    );
    assert_eq!(err.matches(name).count(), 1, "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn trajectory_csv_is_written_and_ends_at_the_landing() {
    let dir = temp_dir("traj");
    let path = dir.join("t.csv");
    let out = golfsim(&["flight", "--trajectory", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert!(rows.len() > 500);
    let last = rows.last().unwrap();
    let t: f64 = last[0].parse().unwrap();
    assert!((t - v["flight"]["flight_time_s"].as_f64().unwrap()).abs() < 1e-4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plot_writes_svg_and_png() {
    let dir = temp_dir("plot");
    for name in ["f.svg", "f.png"] {
        let path = dir.join(name);
        let out = golfsim(&["flight", "--run", "--plot", path.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let bytes = std::fs::read(&path).unwrap();
        if name.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        } else {
            assert!(String::from_utf8_lossy(&bytes).contains("<svg"));
        }
    }
    let out = golfsim(&["flight", "--plot", dir.join("f.gif").to_str().unwrap()]);
    assert!(!out.status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shaft_reports_the_default_shaft_inside_its_calibration_ranges() {
    // 03-club.md: a stiff driver at 255-265 cpm and 3-5 deg under 1 ft-lb; 08-data.md: 63.4 g.
    let out = golfsim(&["shaft", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cpm = v["shaft"]["frequency_cpm"].as_f64().unwrap();
    let torque = v["shaft"]["torque_rating_deg"].as_f64().unwrap();
    let mass = v["shaft"]["mass_kg"].as_f64().unwrap();
    assert!((255.0..=265.0).contains(&cpm), "frequency {cpm} cpm");
    assert!((3.0..=5.0).contains(&torque), "torque {torque} deg");
    assert!((mass - 0.0634).abs() < 1e-6, "mass {mass} kg");
}
