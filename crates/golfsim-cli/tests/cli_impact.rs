//! End-to-end tests of `golfsim impact`: the JSON contract of 09-interface.md, units, errors,
//! the batch of deliveries, the history and the face map files.

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("impact", name)
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn impact_json_has_the_09_interface_keys_and_fly_adds_the_flight() {
    let v = json(&golfsim(&[
        "impact",
        "--club-speed",
        "113mph",
        "--fly",
        "--json",
    ]));
    for key in [
        "ball_speed_mps",
        "launch_angle_deg",
        "azimuth_deg",
        "backspin_rpm",
        "sidespin_rpm",
        "rifle_spin_rpm",
        "total_spin_rpm",
        "spin_axis_deg",
    ] {
        assert!(v["launch"][key].is_number(), "launch.{key} missing in {v}");
    }
    for key in [
        "smash_factor",
        "contact_time_s",
        "peak_normal_force_n",
        "normal_impulse_ns",
        "normal_cor",
    ] {
        assert!(v["impact"][key].is_number(), "impact.{key} missing in {v}");
    }
    assert_eq!(
        v["impact"]["head_angular_velocity_after_rpm"]
            .as_array()
            .map(Vec::len),
        Some(3)
    );
    assert!(v["flight"]["carry_m"].as_f64().unwrap() > 150.0);
    let plain = json(&golfsim(&["impact", "--json"]));
    assert!(plain.get("flight").is_none());
}

#[test]
fn units_on_the_command_line_agree_for_speed_and_face_location() {
    let speed = |args: &[&str]| {
        let mut a = vec!["impact", "--json"];
        a.extend_from_slice(args);
        json(&golfsim(&a))["launch"]["ball_speed_mps"]
            .as_f64()
            .unwrap()
    };
    let a = speed(&["--club-speed", "45", "--impact-heel-toe", "10"]);
    let b = speed(&["--club-speed", "162km/h", "--impact-heel-toe", "10mm"]);
    let c = speed(&["--club-speed", "45m/s", "--impact-heel-toe", "1cm"]);
    assert_eq!(a, b);
    assert_eq!(a, c);
}

#[test]
fn bad_deliveries_fail_naming_the_option_the_value_and_the_rule() {
    for (args, expect) in [
        (
            vec!["--club-speed", "0"],
            "--club-speed [m/s] = 0: must be > 0",
        ),
        (
            vec!["--club-speed", "-10"],
            "--club-speed [m/s] = -10: must be > 0",
        ),
        (
            vec!["--impact-heel-toe", "70"],
            "--impact-heel-toe [mm], --impact-vertical [mm] = (70, 0): must lie on the face",
        ),
        // NaN is refused by the option's parser (the library's own check is tested there).
        (
            vec!["--face-angle", "NaN"],
            "invalid value 'NaN' for '--face-angle",
        ),
        (
            vec!["--club", "full-club", "--grip-force", "-5"],
            "--grip-force = -5: must be within [0, 5000]",
        ),
        (
            vec!["--club", "full-club", "--grip-force", "1e30"],
            "--grip-force = 1e30: must be within [0, 5000]",
        ),
        (
            vec!["--club", "full-club", "--shaft-coordinates", "u0000"],
            "impact.full_club.ritz_coordinates = u0000: needs at least one coordinate",
        ),
        (
            vec!["--club-speed", "1e300"],
            "--club-speed [m/s] = 1e300: must be > 0 and at most 90",
        ),
        (
            vec!["--club", "full-club", "--club-speed", "0"],
            "--club-speed [m/s] = 0: must be > 0",
        ),
        (vec!["--hosel", "h.csv"], "--hosel needs --club full-club"),
        (
            vec![
                "--club",
                "full-club",
                "--grip",
                "free",
                "--grip-force",
                "300",
            ],
            "contradicts --grip free",
        ),
    ] {
        let mut a = vec!["impact"];
        a.extend(args.iter().copied());
        let out = golfsim(&a);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
    // A head whose inertia cannot exist, from a scenario file.
    let dir = temp_dir("badhead");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "[club.head]\ninertia_xx_kg_m2 = 1e-4\ninertia_yy_kg_m2 = 1e-4\n",
    )
    .unwrap();
    let out = golfsim(&["impact", "--scenario", file.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("club.head.inertia_*_kg_m2") && err.contains("triangle inequality"),
        "{err}"
    );
    // A tee higher than the rules allow (4 in), a grip no club has, a shaft damped 14 times
    // critical on its first mode and a cover that only slows the solve (each failed in the
    // solver or the ratings before it was caught here).
    std::fs::write(
        &file,
        "[impact.ball_position]\ntee_height_mm = 120\n\
         [impact.contact]\ncover_stiffness_nm_per_rad = 1e30\ncover_damping_nms_per_rad = 1e12\n\
         [club.shaft]\ndamping_beta_s = 1e30\n[club.shaft.grip]\nmass_kg = 1e30\n",
    )
    .unwrap();
    let out = golfsim(&["impact", "--scenario", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("impact.ball_position.tee_height_mm = 120: must be within [0, 101.6]"),
        "{err}"
    );
    assert!(
        err.contains("club.shaft.grip.mass_kg = 1e30: must be within [0, 1]"),
        "{err}"
    );
    for expect in [
        "impact.contact.cover_stiffness_nm_per_rad = 1e30: must be > 0 and at most 1e6 N m/rad",
        "impact.contact.cover_damping_nms_per_rad = 1000000000000: must be within [0, 10] N m s/rad",
        "club.shaft.damping_beta_s = 1e30: must be within [0, 1] s",
    ] {
        assert!(err.contains(expect), "{expect}: {err}");
    }
    assert!(out.stdout.is_empty());
}

#[test]
fn full_club_writes_json_history_hosel_csv_and_plot() {
    let dir = temp_dir("fullclub");
    let (csv, svg, hist) = (
        dir.join("hosel.csv"),
        dir.join("hosel.svg"),
        dir.join("h.csv"),
    );
    let v = json(&golfsim(&[
        "impact",
        "--club",
        "full-club",
        "--shaft-coordinates",
        "u0222",
        "--json",
        "--hosel",
        csv.to_str().unwrap(),
        "--hosel-plot",
        svg.to_str().unwrap(),
        "--history",
        hist.to_str().unwrap(),
    ]));
    let speed = v["launch"]["ball_speed_mps"].as_f64().unwrap();
    assert!(speed > 60.0 && speed < 85.0, "{v}");
    assert!(v["impact"]["grip_force_n"].as_f64().unwrap() > 0.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t_s,force_x_n,force_y_n,force_z_n,torque_x_nm"));
    let rows = text.lines().count();
    assert!(rows > 10);
    assert_eq!(
        std::fs::read_to_string(&hist).unwrap().lines().count(),
        rows
    );
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn batch_reports_bad_rows_with_line_numbers_and_writes_the_good_ones() {
    let dir = temp_dir("batch");
    let input = dir.join("deliveries.csv");
    std::fs::write(
        &input,
        "shot,club_speed_mph,attack_angle_deg,dynamic_loft_deg,impact_heel_toe_mm\n\
         a,113,-1.3,12,0\n\
         b,-5,0,12,0\n\
         c,100,2,14,-15\n",
    )
    .unwrap();
    let output = dir.join("out.csv");
    let out = golfsim(&[
        "impact",
        "--deliveries",
        input.to_str().unwrap(),
        "--fly",
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "one row failed");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 3") && err.contains("club_speed_mps"),
        "{err}"
    );
    let text = std::fs::read_to_string(&output).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 3);
    assert!(rows[0][col("carry_m")].parse::<f64>().unwrap() > 150.0);
    assert!(!rows[1][col("error")].is_empty());
    assert!(rows[2][col("error")].is_empty());
    // JSON lines: one object a row, each with launch or error.
    let out = golfsim(&["impact", "--deliveries", input.to_str().unwrap(), "--json"]);
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[1].get("error").is_some() && lines[2].get("launch").is_some());
}

#[test]
fn history_and_face_map_files_are_written() {
    let dir = temp_dir("files");
    let history = dir.join("h.csv");
    let out = golfsim(&["impact", "--history", history.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&history).unwrap();
    assert!(text.starts_with("t_s,normal_force_n,friction_x_n,friction_y_n,friction_z_n"));
    assert!(text.lines().count() > 50);
    let out = golfsim(&[
        "impact",
        "--face-map",
        "backspin",
        "--face-map-grid",
        "3",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("face_map.csv")).unwrap();
    assert!(csv.starts_with("impact_heel_toe_mm,impact_vertical_mm,backspin_rpm"));
    assert_eq!(csv.lines().count(), 7);
    assert!(std::fs::read_to_string(dir.join("face_map.svg"))
        .unwrap()
        .contains("<svg"));
    assert!(std::fs::read(dir.join("face_map.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
}

/// Ctrl-C on a long batch: the first SIGINT stops it, the command says how far it got,
/// writes no output file (no half-written table) and exits with 130. The signal is sent once
/// the process has installed its handler (`SigCgt` in `/proc/PID/status`), on one worker
/// thread so that the batch (with its flights) lasts far longer than the wait.
#[cfg(target_os = "linux")]
#[test]
fn an_interrupted_batch_says_how_far_it_got_writes_nothing_and_exits_130() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = temp_dir("interrupt");
    let input = dir.join("deliveries.csv");
    let rows = 200_000;
    let mut csv = String::from("club_speed_mps,attack_angle_deg\n");
    for i in 0..rows {
        csv += &format!("{},{}\n", 45 + i % 10, -1 - (i % 3));
    }
    std::fs::write(&input, csv).unwrap();
    let output = dir.join("out.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_golfsim"))
        .args([
            "impact",
            "--deliveries",
            input.to_str().unwrap(),
            "--fly",
            "--output",
            output.to_str().unwrap(),
        ])
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("golfsim starts");
    // Wait for the handler: bit 2 (SIGINT) of the caught-signals mask.
    let status = format!("/proc/{}/status", child.id());
    let start = Instant::now();
    let caught = || {
        std::fs::read_to_string(&status)
            .ok()
            .and_then(|s| {
                let mask = s.lines().find(|l| l.starts_with("SigCgt:"))?[7..]
                    .trim()
                    .to_string();
                u64::from_str_radix(&mask, 16).ok()
            })
            .is_some_and(|m| m & 0x2 != 0)
    };
    while !caught() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no SIGINT handler after 60 s"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // Inside the batch (the CSV is read after the handler is installed).
    std::thread::sleep(Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains(&format!("of {rows} deliveries: nothing written")),
        "{stderr}"
    );
    assert!(!output.exists(), "an interrupted batch wrote {output:?}");
    assert!(out.stdout.is_empty());
}
