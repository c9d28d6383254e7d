//! `golfsim optimize` end to end with a small budget: the JSON of the final swing, the files
//! of `--out`, an interrupted and resumed run that ends where a whole run ends, and a bad flag's error.

use std::path::PathBuf;
use std::process::Command;

mod common;
use common::golfsim;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("optimize", name)
}

#[test]
fn optimize_writes_the_best_swing_its_drive_json_and_resumes_exactly() {
    let dir = temp_dir("optimize");
    let d = |f: &str| dir.join(f).display().to_string();
    // A whole run of 2 threads, 40 drives.
    let out = golfsim(&[
        "optimize",
        "--budget",
        "40",
        "--threads",
        "2",
        "--seed",
        "3",
        "--json",
        "--out",
        &d("whole"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    assert!(v["swing"]["timings"]["r"].is_number(), "{v}");
    for f in [
        "best_swing.toml",
        "drive.json",
        "history.csv",
        "checkpoint.json",
    ] {
        assert!(dir.join("whole").join(f).is_file(), "{f}");
    }
    // The stored swing loads as a scenario with swing.timings.
    let s = golfsim::params::Scenario::load(&dir.join("whole/best_swing.toml")).unwrap();
    assert!(s.swing.timings.is_some());

    // The same run in two sessions: interrupted (SIGINT, as Ctrl-C) once its first
    // checkpoint exists, then resumed on another thread count.
    let part = dir.join("part");
    std::fs::create_dir_all(&part).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_golfsim"))
        .args([
            "optimize",
            "--budget",
            "40",
            "--threads",
            "1",
            "--seed",
            "3",
            "--checkpoint-every",
            "1",
            "--out",
            &d("part"),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = part.join("checkpoint.json");
    while !checkpoint.is_file() {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    assert!(status.success() || status.code() == Some(130), "{status:?}");
    let out = golfsim(&[
        "optimize",
        "--resume",
        &d("part/checkpoint.json"),
        "--threads",
        "2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["swing"]["timings"], w["swing"]["timings"]);
    assert_eq!(v["flight"], w["flight"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_fix_names_the_variable_and_fails() {
    let out = golfsim(&["optimize", "--budget", "10", "--fix", "h_p=0.9"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("h_p") && err.contains("0.9"), "{err}");
}

#[test]
fn a_thread_count_above_1024_is_refused_before_any_thread_starts() {
    // 100,000 threads did not start within a minute before this check.
    for cmd in [
        &["optimize", "--budget", "2", "--threads", "100000"][..],
        &[
            "experiment",
            "sweep",
            "--param",
            "club.head.mass_kg",
            "--values",
            "0.2",
            "--threads",
            "100000",
        ][..],
    ] {
        let out = golfsim(cmd);
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("'--threads <THREADS>': 100000: at most 1024 (0: all cores)"),
            "{cmd:?}: {err}"
        );
    }
}

#[test]
fn a_zero_budget_is_refused_naming_the_option_before_anything_runs() {
    for cmd in [
        &["optimize", "--budget", "0"][..],
        &["experiment", "mass", "--quick", "--budget", "0"][..],
    ] {
        let out = golfsim(cmd);
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("'0'") && err.contains("--budget"),
            "{cmd:?}: {err}"
        );
    }
}
