//! `golfsim drive`: one complete drive (golfer, club, ball placement, impact, flight) with the
//! stored best swing, the scenario's, or the reference timings.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use golfsim::drive::output::{discard_json, drive_json, write_swing_csv};
use golfsim::drive::{DriveModel, DriveOutcome, PhaseTimes};
use golfsim::golfer::figures::save_swing_figures;
use golfsim::golfer::SwingTimings;
use golfsim::impact::outcome::write_history_csv;
use golfsim::output::write_atomic;
use golfsim::params::Scenario;
use golfsim::units::{Speed, Yards};

use crate::Common;

/// Where the optimiser stores the default model's best swing (a partial scenario with
/// `[swing.timings]`), relative to the repository root.
pub const BEST_SWING_FILE: &str = "models/best_swing.toml";

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct DriveArgs {
    #[command(flatten)]
    common: Common,
    /// Write the time histories (CSV) and the figures (SVG, PNG) to this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Use the reference timings of 02-golfer.md even if a stored best swing exists.
    #[arg(long)]
    reference: bool,
}

/// The stored best swing, if `models/best_swing.toml` exists (in the working directory's
/// `models/`, else the repository's).
pub(crate) fn stored_best_swing() -> Result<Option<(SwingTimings, PathBuf)>> {
    let candidates = [
        PathBuf::from(BEST_SWING_FILE),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(BEST_SWING_FILE),
    ];
    for path in candidates {
        if path.is_file() {
            let s = Scenario::load(&path)
                .with_context(|| format!("the stored best swing {}", path.display()))?;
            if let Some(t) = s.swing.timings {
                return Ok(Some((t, path)));
            }
        }
    }
    Ok(None)
}

pub fn run(args: &DriveArgs) -> Result<ExitCode> {
    let scenario = args.common.load_scenario()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let (timings, source) = match (scenario.swing.timings, args.reference) {
        (Some(t), false) => (t, "the scenario's swing.timings".to_string()),
        (_, true) => (SwingTimings::default(), "the reference timings".to_string()),
        (None, false) => match stored_best_swing()? {
            Some((t, path)) => (t, format!("the stored best swing ({})", path.display())),
            None => (
                SwingTimings::default(),
                "the reference timings (no stored best swing)".to_string(),
            ),
        },
    };
    let clock = Instant::now();
    let model = DriveModel::new(&scenario)?;
    if let Some(dir) = &args.out {
        // Before the run: an output directory that cannot be made fails the command at once,
        // not after the summary has been printed (and after the model: an invalid one leaves
        // no empty directory behind).
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut times = PhaseTimes::default();
    let run = model
        .run(&timings, &mut times)
        .map_err(|d| anyhow::anyhow!("{d}"))?;
    let elapsed = clock.elapsed().as_secs_f64();
    match &run.result {
        Ok(o) => {
            let warnings = model.shaft_deflection_warnings(&run, o.impact_time_s);
            for w in &warnings {
                eprintln!("warning: {w}");
            }
            if args.common.json {
                let mut v = drive_json(o, elapsed);
                v["diagnostics"]["warnings"] = serde_json::json!(warnings);
                println!("{v}");
            } else {
                print_summary(&model, o, &source, elapsed);
            }
        }
        Err(d) => {
            if args.common.json {
                println!("{}", discard_json(d, &timings, elapsed));
            } else {
                println!("Swing: {source}");
                println!("DISCARDED: {d}");
                println!(
                    "  (reason {}, distance from feasible {:.3}; the optimiser (`golfsim optimize`) searches for a feasible swing)",
                    d.code(),
                    d.distance_from_feasible()
                );
                if let Some(t) = d.top_of_backswing_time_s {
                    println!("  top of the backswing at {t:.3} s");
                }
            }
        }
    }
    if let Some(dir) = &args.out {
        write_outputs(&model, &run, dir)?;
        eprintln!("wrote the histories and figures to {}", dir.display());
    }
    Ok(if run.result.is_ok() {
        ExitCode::SUCCESS
    } else {
        eprintln!("the swing was discarded (exit code 1)");
        ExitCode::from(1)
    })
}

fn print_summary(model: &DriveModel, o: &DriveOutcome, source: &str, elapsed: f64) {
    let d = &o.delivery;
    let l = &o.impact.launch;
    let f = &o.flight;
    println!("Swing: {source}");
    println!(
        "  top of the backswing {:.3} s, impact {:.3} s, downswing {:.3} s, tempo {:.2}:1",
        o.top_of_backswing_time_s,
        o.impact_time_s,
        o.impact_time_s - o.top_of_backswing_time_s,
        o.tempo
    );
    println!("Delivery (clubhead CG at first contact):");
    println!("  club speed {}", Speed(d.club_speed_mps));
    println!(
        "  attack {:+.1} deg, path {:+.1} deg, face {:+.1} deg, dynamic loft {:.1} deg, dynamic lie {:.1} deg",
        d.attack_angle_deg, d.club_path_deg, d.face_angle_deg, d.dynamic_loft_deg, d.dynamic_lie_deg
    );
    println!(
        "  closure {:+.0} rpm, loft rate {:+.0} rpm, lie rate {:+.0} rpm",
        d.closure_rate_rpm, d.loft_rate_rpm, d.lie_rate_rpm
    );
    println!("Launch:");
    println!(
        "  ball speed {}, smash {:.3}, launch {:.1} deg, azimuth {:+.1} deg",
        Speed(l.ball_speed_mps),
        o.impact.smash_factor,
        l.launch_angle_deg,
        l.azimuth_deg
    );
    println!(
        "  backspin {:.0} rpm, sidespin {:+.0} rpm (contact {:.0} us, peak force {:.1} kN)",
        l.backspin_rpm,
        l.sidespin_rpm,
        o.impact.contact_time_s * 1e6,
        o.impact.peak_normal_force_n * 1e-3
    );
    println!("Flight:");
    println!(
        "  carry {}, offline {:+.1} m, apex {:.1} m, flight time {:.2} s",
        Yards(f.carry_m),
        f.offline_m,
        f.apex_m,
        f.flight_time_s
    );
    println!("Ball:");
    let p = o.ball_position_m;
    println!(
        "  centre at ({:+.3}, {:+.3}, {:.3}) m from the golfer's pelvis axis (+X to the target, +Y towards the golfer); tee height {:.1} mm",
        p.x,
        p.y,
        p.z,
        o.tee_height_m * 1e3
    );
    println!(
        "Diagnostics: torso-loop drift {:.1e} m; {} candidate strikes; strike: {}; {:.3} s",
        o.max_constraint_drift_m,
        o.candidates.len(),
        model.striker_description(),
        elapsed
    );
}

fn write_outputs(model: &DriveModel, run: &golfsim::drive::DriveRun, dir: &Path) -> Result<()> {
    let t_stop = match &run.result {
        Ok(o) => o.impact_time_s,
        Err(_) => run.swing.solution.t,
    };
    let swing = model.swing_history(run, t_stop);
    let deflections = model.shaft_deflections(run, &swing);
    write_atomic(&dir.join("swing.csv"), |w| {
        write_swing_csv(w, &swing, &deflections).map_err(std::io::Error::other)
    })?;
    if let Ok(o) = &run.result {
        let (_, impact) = model
            .strike_with_history(run, o.impact_time_s, &o.ball_position_m)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        write_atomic(&dir.join("impact.csv"), |w| {
            write_history_csv(w, &impact.history).map_err(std::io::Error::other)
        })?;
        write_atomic(&dir.join("candidates.csv"), |w| {
            writeln!(w, "t_s,carry_m")?;
            for c in &o.candidates {
                writeln!(w, "{:.9},{:.6}", c.t_s, c.carry_m)?;
            }
            Ok(())
        })?;
    }
    save_swing_figures(&swing, dir)?;
    Ok(())
}
