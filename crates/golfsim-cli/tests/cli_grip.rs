//! End-to-end tests of `golfsim grip-driven`: the shipped example, the output files, JSON,
//! and bad input naming the line and the column.

use std::path::PathBuf;

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("grip", name)
}

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/grip_swing_example.csv"
);

#[test]
fn example_file_runs_with_json_and_writes_history_figures_and_run_json() {
    let dir = temp_dir("out");
    let out = golfsim(&[
        "grip-driven",
        "--grip-kinematics",
        EXAMPLE,
        "--coordinates",
        "u0111",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    let g = &v["grip_driven"];
    for key in [
        "lead_m",
        "droop_m",
        "twist_rad",
        "delivery",
        "at_delivery",
        "settled",
    ] {
        assert!(!g[key].is_null(), "missing {key}: {v}");
    }
    assert!(g["delivery"]["club_speed_mps"].as_f64().unwrap() > 10.0);
    for f in [
        "history.csv",
        "deflections.svg",
        "deflections.png",
        "grip_loads.svg",
        "grip_loads.png",
        "run.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} not written");
    }
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(history.starts_with("t_s,lead_m,droop_m,twist_deg,"));
    // The default 2 ms history of the 1.008 s motion: a header and 505 rows.
    let rows = history.lines().count() - 1;
    assert!((500..=510).contains(&rows), "{rows} history rows");
}

#[test]
fn bad_grip_files_fail_naming_line_and_column_and_write_nothing() {
    let dir = temp_dir("bad");
    let file = dir.join("bad.csv");
    std::fs::write(
        &file,
        "t_s,x_m,y_m,z_m,rot_y_deg,rot_x_deg,rot_z_deg\n\
         0,0,0,1,0,0,0\n0.001,0,0,1,0,0,0\n0.001,0,0,1,0,0,0\n0.003,0,NaN,1,0,0,0\n0.2,0,0,1,0,0,0\n",
    )
    .unwrap();
    let outdir = dir.join("out");
    let out = golfsim(&[
        "grip-driven",
        "--grip-kinematics",
        file.to_str().unwrap(),
        "--out",
        outdir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 4, column t_s = 0.001: time must increase"),
        "{err}"
    );
    assert!(
        err.contains("line 5, column y_m = NaN: must be finite"),
        "{err}"
    );
    assert!(err.contains("line 6, column t_s = 0.2: a gap of"), "{err}");
    assert!(!outdir.exists(), "no output on error");
}

#[test]
fn bad_options_fail_naming_the_option_value_and_rule_once_and_write_nothing() {
    let dir = temp_dir("bad_options");
    let outdir = dir.join("out");
    let cases: [(&[&str], &str); 7] = [
        (
            &["--coordinates", "u0000"],
            "--coordinates = u0000: needs at least one coordinate in some direction",
        ),
        (
            &["--coordinates", "[0,1,1]"],
            "nor four counts (e.g. \"[0, 12, 12, 12]\"",
        ),
        (
            &["--sample-dt", "1e-9"],
            "sample_dt_s = 1e-9 s: gives 1.008e9 history samples over the motion's 1.0080 s; \
             at most 200000",
        ),
        (&["--rtol", "1"], "rtol = 1: must be within (1e-14, 1e-2)"),
        (
            &["--max-time-step", "-1"],
            "--max-time-step = -1 s: must be finite and > 0",
        ),
        (
            &["--grip-point", "-5"],
            "golfer.grip.point_from_butt_m = -5: must be within [0, 1.12]",
        ),
        (
            &["--shaft-model", "chain", "--segments", "100000"],
            "club.chain.segments = 100000: must be within [1, 400]",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec![
            "grip-driven",
            "--grip-kinematics",
            EXAMPLE,
            "--out",
            outdir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = golfsim(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
        // The message is said once (the causes are not repeated after it).
        assert_eq!(err.matches(expected).count(), 1, "{extra:?}: {err}");
        assert!(!outdir.exists(), "{extra:?}: no output on error");
    }
}
