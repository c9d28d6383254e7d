//! `golfsim grip-driven`: the flexible club driven by a grip-kinematics time series.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::Clubhead;
use golfsim::shaft::grip_driven::{
    deflection_figure, grip_load_figure, history_json, run_json, write_history_csv, DeliveryAt,
    GripDrivenClub, GripDrivenOptions, GripDrivenRun,
};
use golfsim::shaft::grip_kinematics::{GripKinematics, KinematicsRules};
use golfsim::shaft::RitzCounts;
use golfsim::units::{Quantity, Speed};

use crate::{quantity, Common};

/// The shaft's discretisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Discretisation {
    /// The Ritz Rayleigh beam (coordinates from the scenario's club.shaft.coordinates or
    /// --coordinates).
    Ritz,
    /// The chain of rigid segments on bending and torsion springs (--segments).
    Chain,
}

#[derive(Args, Debug)]
#[command(
    // A negative number is a value to check, not an unknown flag.
    allow_negative_numbers = true,
    after_help = "GRIP-KINEMATICS FILE (CSV, docs/shaft.md): a header row, then one row per \
instant; lines starting with # are comments. Columns (any order, unit suffix required):\n  \
t_s (or t_ms): time, strictly increasing, steps <= --max-time-step\n  \
x_m, y_m, z_m (or _mm, _in): the grip point (lead hand, on the shaft axis) in the world\n  \
rot_y_deg, rot_x_deg, rot_z_deg (or _rad): the grip frame R_WG = R_Y(rot_y) R_X(rot_x) R_Z(rot_z)\n\
The grip frame: Z_G up the shaft to the butt, X_G in the plane of X_C and Z_C of a square head.\n\
Every row needs all seven values (finite); between rows the grip moves at most 50 m/s and \
turns at most 300 rad/s. Example: models/grip_swing_example.csv."
)]
pub struct GripArgs {
    #[command(flatten)]
    common: Common,
    /// The grip's motion (CSV; format below).
    #[arg(long, value_name = "FILE.csv")]
    grip_kinematics: PathBuf,
    /// Take the delivery at this time (s) instead of the head CG's lowest point.
    #[arg(long, value_name = "SECONDS")]
    at: Option<f64>,
    /// Largest time step between rows of the file (s); a larger one is a gap (an error).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.01)]
    max_time_step: f64,
    /// The grip point's distance below the butt (m unless a unit is given: 50mm).
    #[arg(
        long,
        value_parser = quantity(Quantity::Length),
        default_value = "0.050",
        allow_hyphen_values = true
    )]
    grip_point: f64,
    /// The shaft's discretisation.
    #[arg(long, value_enum, default_value_t = Discretisation::Ritz)]
    shaft_model: Discretisation,
    /// Ritz coordinates per direction (uABCD, e.g. u0111, or four counts, e.g. [0,12,12,12]);
    /// default the scenario's.
    #[arg(long, value_name = "uABCD")]
    coordinates: Option<String>,
    /// Segments of the chain.
    #[arg(long, default_value_t = 20)]
    segments: usize,
    /// Relative tolerance of the integration (converged at the default, docs/shaft.md).
    #[arg(long, default_value_t = golfsim::shaft::grip_driven::GripDrivenOptions::default().rtol)]
    rtol: f64,
    /// Spacing of the recorded history (s); the extremes and peak loads are located on the
    /// continuous solution whatever it is.
    #[arg(long, default_value_t = golfsim::shaft::grip_driven::GripDrivenOptions::default().sample_dt_s)]
    sample_dt: f64,
    /// Write history.csv, deflections.svg/.png, grip_loads.svg/.png and run.json here.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `--coordinates`: uABCD or four counts, checked as the scenario's counts are.
fn parse_counts(s: &str) -> Result<RitzCounts> {
    let counts = RitzCounts::parse(s).map_err(|e| anyhow::anyhow!("--coordinates: {e}"))?;
    let mut v = golfsim::error::Validator::new();
    counts.validate("--coordinates", &mut v);
    v.finish()?;
    Ok(counts)
}

pub fn run(args: &GripArgs) -> Result<ExitCode> {
    let scenario = args.common.load_scenario()?;
    if !(args.max_time_step > 0.0 && args.max_time_step.is_finite()) {
        anyhow::bail!(
            "--max-time-step = {} s: must be finite and > 0",
            args.max_time_step
        );
    }
    let rules = KinematicsRules {
        max_time_step_s: args.max_time_step,
        ..Default::default()
    };
    let (kinematics, warnings) = GripKinematics::from_csv_path(&args.grip_kinematics, &rules)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let head = Clubhead::new(&scenario.club.head, "club.head")?;
    let shaft = scenario.club.shaft.compile()?;
    let model = match args.shaft_model {
        Discretisation::Ritz => {
            let counts = match &args.coordinates {
                Some(s) => parse_counts(s)?,
                None => scenario.club.shaft.coordinates,
            };
            ShaftModel::ritz(counts)
        }
        Discretisation::Chain => ShaftModel::chain(args.segments),
    };
    let assembly = ClubAssembly::new(&head, &shaft, args.grip_point, model)?;
    let options = GripDrivenOptions {
        rtol: args.rtol,
        sample_dt_s: args.sample_dt,
        delivery_at: match args.at {
            Some(t) => DeliveryAt::Time(t),
            None => DeliveryAt::LowestPoint,
        },
        ..Default::default()
    };
    let club = GripDrivenClub::new(&assembly, &kinematics, options.gravity_mps2)?;
    let (t0, t1) = kinematics.time_span_s();
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {msg} swing time, elapsed {elapsed}")
            .expect("valid template"),
    );
    let run = club.simulate_with_progress(&options, &|t| {
        bar.set_position((1000.0 * (t - t0) / (t1 - t0)).clamp(0.0, 1000.0) as u64);
        bar.set_message(format!("{t:.3} s"));
    });
    bar.finish_and_clear();
    let run = run?;
    for w in run.warnings() {
        eprintln!("warning: {w}");
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        golfsim::output::write_atomic(&dir.join("history.csv"), |w| {
            write_history_csv(w, &run.samples)
        })?;
        let title = format!("golfsim grip-driven: {}", args.grip_kinematics.display());
        for ext in ["svg", "png"] {
            deflection_figure(&title, &run).save(&dir.join(format!("deflections.{ext}")))?;
            grip_load_figure(&title, &run).save(&dir.join(format!("grip_loads.{ext}")))?;
        }
        let mut json = run_json(&run);
        json["history"] = history_json(&run.samples);
        golfsim::output::write_atomic(&dir.join("run.json"), |w| {
            writeln!(w, "{}", serde_json::to_string_pretty(&json)?)
        })?;
    }
    if args.common.json {
        println!("{}", serde_json::to_string_pretty(&run_json(&run))?);
    } else {
        print_summary(args, &kinematics, &run);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(args: &GripArgs, kinematics: &GripKinematics, run: &GripDrivenRun) {
    let (t0, t1) = kinematics.time_span_s();
    println!(
        "Grip-driven club: {} ({} rows, t = {t0:.4} .. {t1:.4} s)",
        args.grip_kinematics.display(),
        kinematics.times_s.len()
    );
    let s = &run.settled;
    println!(
        "settled under gravity at the first pose ({} Newton iterations): lead {:+.2} mm, droop {:+.2} mm, twist {:+.3} deg",
        run.settle_iterations,
        1e3 * s.lead_m,
        1e3 * s.droop_m,
        s.twist_rad.to_degrees()
    );
    let row = |name: &str, e: &golfsim::shaft::grip_driven::Extremes, scale: f64, unit: &str| {
        println!(
            "  {name:<6} min {:+8.2} {unit} at {:.4} s, max {:+8.2} {unit} at {:.4} s",
            scale * e.min,
            e.min_t_s,
            scale * e.max,
            e.max_t_s
        );
    };
    println!("deflections at the hosel relative to the grip frame:");
    row("lead", &run.lead, 1e3, "mm ");
    row("droop", &run.droop, 1e3, "mm ");
    row("twist", &run.twist, 1f64.to_degrees(), "deg");
    let a = &run.at_delivery;
    println!(
        "delivery at t = {:.5} s ({}): lead {:+.2} mm, droop {:+.2} mm, twist {:+.3} deg",
        run.delivery_instant.time_s(),
        run.delivery_instant.describe(),
        1e3 * a.lead_m,
        1e3 * a.droop_m,
        a.twist_rad.to_degrees()
    );
    let d = &run.delivery;
    println!("  club speed      {}", Speed(d.club_speed_mps));
    println!("  attack angle    {:+.2} deg", d.attack_angle_deg);
    println!("  club path       {:+.2} deg", d.club_path_deg);
    println!("  face angle      {:+.2} deg", d.face_angle_deg);
    println!("  dynamic loft    {:.2} deg", d.dynamic_loft_deg);
    println!("  dynamic lie     {:.2} deg", d.dynamic_lie_deg);
    println!(
        "  closure / loft / lie rate  {:+.0} / {:+.0} / {:+.0} rpm",
        d.closure_rate_rpm, d.loft_rate_rpm, d.lie_rate_rpm
    );
    let f = a.grip_force_grip_n;
    let m = a.grip_torque_grip_nm;
    println!(
        "  grip force (grip frame)  ({:+.1}, {:+.1}, {:+.1}) N, torque ({:+.2}, {:+.2}, {:+.2}) N m",
        f[0], f[1], f[2], m[0], m[1], m[2]
    );
    let ((force, t_force), (torque, t_torque)) = (run.peak_grip_force_n, run.peak_grip_torque_nm);
    println!(
        "peak grip force {force:.1} N at {t_force:.4} s, peak grip torque {torque:.2} N m at \
         {t_torque:.4} s"
    );
    println!(
        "integration: {} steps ({} rejected), {} evaluations",
        run.stats.accepted_steps, run.stats.rejected_steps, run.stats.rhs_evaluations
    );
}
