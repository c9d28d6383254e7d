//! `golfsim optimize`: optimise the swing timings for a scenario (maximise carry).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use golfsim::drive::output::{discard_json, drive_json};
use golfsim::drive::{DriveModel, PhaseTimes};
use golfsim::golfer::figures::save_swing_figures;
use golfsim::golfer::SwingTimings;
use golfsim::optimize::{
    optimize, resume, write_history_csv, write_points_csv, Checkpoint, DriveObjective, Evaluation,
    OptimizeResult, Progress, RunOptions, SearchSpace, StopReason,
};
use golfsim::output::write_atomic;
use golfsim::params::Scenario;
use indicatif::{ProgressBar, ProgressStyle};

use crate::Common;

const YARD_M: f64 = 0.9144;

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct OptimizeArgs {
    #[command(flatten)]
    common: Common,
    /// Seed of every random number (default: the scenario's optimize.seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Budget in drive evaluations (default: the scenario's optimize.budget_evaluations).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    budget: Option<u64>,
    /// Worker threads (0: all cores). The result does not depend on it.
    #[arg(long, default_value_t = 0, value_parser = crate::threads)]
    threads: usize,
    /// Continue the run saved in this checkpoint (its settings; --budget may raise the budget
    /// of an unfinished run).
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Write the checkpoint here (on Ctrl-C, every --checkpoint-every generations and at the
    /// end). Default: the --resume file, else DIR/checkpoint.json with --out, else
    /// optimize-checkpoint.json.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Generations between checkpoints (0: only on Ctrl-C and at the end).
    #[arg(long, default_value_t = 10)]
    checkpoint_every: u64,
    /// Write the best carry per generation (CSV).
    #[arg(long, value_name = "FILE")]
    history: Option<PathBuf>,
    /// Write every evaluated swing (CSV).
    #[arg(long, value_name = "FILE")]
    points: Option<PathBuf>,
    /// Start from a swing: `reference` (02-golfer.md), `scenario` (the scenario's
    /// swing.timings) or a TOML file with [swing.timings] (e.g. models/best_swing.toml).
    #[arg(long, value_name = "SWING")]
    warm_start: Option<String>,
    /// Hold a timing variable fixed, `NAME=VALUE` (repeatable).
    #[arg(long, value_name = "NAME=VALUE")]
    fix: Vec<String>,
    /// Write the best swing as a partial scenario ([swing.timings]) to this file, e.g.
    /// models/best_swing.toml (what `golfsim drive` uses by default).
    #[arg(long, value_name = "FILE")]
    store: Option<PathBuf>,
    /// Write best_swing.toml, drive.json, history.csv, the checkpoint and the best swing's
    /// figures (joint angles, torques, grip, clubhead path; SVG and PNG) to this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn warm_start_timings(source: &str, scenario: &Scenario) -> Result<SwingTimings> {
    match source {
        "reference" => Ok(SwingTimings::default()),
        "scenario" => Ok(scenario.swing.timings.unwrap_or_default()),
        path => {
            let s = Scenario::load(Path::new(path))
                .with_context(|| format!("the warm start {path}"))?;
            s.swing
                .timings
                .with_context(|| format!("the warm start {path} has no [swing.timings]"))
        }
    }
}

/// The best swing as a partial scenario: only `[swing.timings]`, with a comment header.
pub fn best_swing_toml(timings: &SwingTimings, header: &str) -> Result<String> {
    let mut swing = toml::Table::new();
    swing.insert("timings".into(), toml::Value::try_from(timings)?);
    let mut root = toml::Table::new();
    root.insert("swing".into(), toml::Value::Table(swing));
    let body = toml::to_string(&root)?;
    let mut s = String::new();
    for line in header.lines() {
        s.push_str("# ");
        s.push_str(line);
        s.push('\n');
    }
    s.push('\n');
    s.push_str(&body);
    Ok(s)
}

fn describe(e: &Evaluation) -> String {
    match *e {
        Evaluation::Feasible { value } => {
            format!("carry {:.2} m ({:.2} yd)", value, value / YARD_M)
        }
        Evaluation::Infeasible { violation } => {
            format!("no feasible swing yet (grade {violation:.3})")
        }
    }
}

pub fn run(args: &OptimizeArgs) -> Result<ExitCode> {
    let scenario = args.common.load_scenario()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let model = DriveModel::new(&scenario)?;
    let base = scenario.swing.timings.unwrap_or_default();

    let checkpoint_path =
        args.checkpoint
            .clone()
            .unwrap_or_else(|| match (&args.resume, &args.out) {
                (Some(file), _) => file.clone(),
                (None, Some(dir)) => dir.join("checkpoint.json"),
                (None, None) => PathBuf::from("optimize-checkpoint.json"),
            });
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }

    // The run: fresh or resumed.
    let mut fresh: Option<(SearchSpace, Option<Vec<f64>>)> = None;
    let mut resumed: Option<Checkpoint> = None;
    let mut params = scenario.optimize.clone();
    if let Some(path) = &args.resume {
        let mut c = Checkpoint::load(path)?;
        if let Some(b) = args.budget {
            c.params.budget_evaluations = b;
        }
        if args.seed.is_some() || args.warm_start.is_some() || !args.fix.is_empty() {
            bail!("--resume continues the saved run: --seed, --warm-start and --fix do not apply");
        }
        params = c.params.clone();
        resumed = Some(c);
    } else {
        if let Some(s) = args.seed {
            params.seed = s;
        }
        if let Some(b) = args.budget {
            params.budget_evaluations = b;
        }
        let mut space = SearchSpace::swing();
        for f in &args.fix {
            let (name, value) = f
                .split_once('=')
                .with_context(|| format!("--fix {f}: expected NAME=VALUE"))?;
            let value: f64 = value
                .trim()
                .parse()
                .with_context(|| format!("--fix {f}: {value} is not a number"))?;
            space = space.fix(name.trim(), value)?;
        }
        let warm = match &args.warm_start {
            Some(src) => Some(space.full_from_timings(&warm_start_timings(src, &scenario)?)),
            None => None,
        };
        fresh = Some((space, warm));
    }
    let space = resumed.as_ref().map_or_else(
        || {
            fresh
                .as_ref()
                .map(|f| f.0.clone())
                .unwrap_or_else(SearchSpace::swing)
        },
        |c| c.space.clone(),
    );
    let objective = DriveObjective::new(&model, &space, base)?;

    // Ctrl-C: finish the generation, write the checkpoint.
    let interrupt =
        crate::interrupt_flag("finishing this generation, then writing the checkpoint")?;

    let bar = ProgressBar::new(params.budget_evaluations);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} drives, {per_sec}, eta {eta} | {msg}")
            .expect("valid template"),
    );
    let mut on_progress = |p: &Progress| {
        bar.set_length(p.budget);
        bar.set_position(p.evaluations.min(p.budget));
        let best = p.best.map_or("-".to_string(), |b| describe(&b.evaluation));
        bar.set_message(format!("{best}, gen {} ({})", p.iterations, p.method));
    };
    let options = RunOptions {
        interrupt: Some(interrupt),
        progress: Some(&mut on_progress),
        record_points: args.points.is_some(),
        checkpoint_path: Some(&checkpoint_path),
        checkpoint_every: args.checkpoint_every,
    };
    // The global pool (this process runs one optimisation).
    rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build_global()
        .context("cannot build the thread pool")?;
    let clock = Instant::now();
    let result: OptimizeResult = match (resumed, fresh) {
        (Some(c), _) => resume(&objective, c, options),
        (None, Some((space, warm))) => {
            optimize(&objective, &space, &params, warm.as_deref(), options)
        }
        (None, None) => unreachable!("either resumed or fresh"),
    }?;
    bar.finish_and_clear();
    let wall_s = clock.elapsed().as_secs_f64();

    // Files.
    let history = args
        .history
        .clone()
        .or_else(|| args.out.as_ref().map(|d| d.join("history.csv")));
    if let Some(path) = &history {
        write_history_csv(path, &result.checkpoint.history, "carry_m")?;
    }
    if let (Some(path), Some(points)) = (&args.points, &result.checkpoint.points) {
        write_points_csv(path, &space, points, "carry_m")?;
    }
    let best_timings = objective.timings(&result.best.x);
    let header = format!(
        "The optimised swing (golfsim optimize): {}\nseed {}, budget {} drives ({} evaluated), global {:?}, local {:?}\nLoaded by `golfsim drive` when the scenario gives no swing.timings.",
        describe(&result.best.evaluation),
        params.seed,
        params.budget_evaluations,
        result.evaluations,
        params.global,
        params.local
    );
    let store = args
        .store
        .clone()
        .or_else(|| args.out.as_ref().map(|d| d.join("best_swing.toml")));
    if let Some(path) = &store {
        let text = best_swing_toml(&best_timings, &header)?;
        write_atomic(path, |w| w.write_all(text.as_bytes()))?;
    }

    // The final swing's full outcome.
    let t0 = Instant::now();
    let run = model
        .run(&best_timings, &mut PhaseTimes::default())
        .map_err(|d| anyhow::anyhow!("the best swing cannot be simulated: {d}"))?;
    let eval_s = t0.elapsed().as_secs_f64();
    let outcome = run.result.clone();
    if let Some(dir) = &args.out {
        // Joint angles, torques, grip kinematics, clubhead path, stick figures.
        let t_stop = match &outcome {
            Ok(o) => o.impact_time_s,
            Err(_) => run.swing.solution.t,
        };
        save_swing_figures(&model.swing_history(&run, t_stop), dir)?;
    }
    let json = match &outcome {
        Ok(o) => drive_json(o, eval_s),
        Err(d) => discard_json(d, &best_timings, eval_s),
    };
    if let Some(dir) = &args.out {
        let text = serde_json::to_string_pretty(&json)?;
        write_atomic(&dir.join("drive.json"), |w| w.write_all(text.as_bytes()))?;
    }
    if args.common.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!(
            "{} after {} drives; this session {:.1} s on {} threads; stop: {:?}",
            describe(&result.best.evaluation),
            result.evaluations,
            wall_s,
            rayon::current_num_threads(),
            result.stop
        );
        if let Ok(o) = &outcome {
            let d = &o.delivery;
            let l = &o.impact.launch;
            println!(
                "impact {:.3} s, top {:.3} s, tempo {:.2}; club {:.2} m/s, attack {:.2} deg, loft {:.2} deg; ball {:.2} m/s, launch {:.2} deg, backspin {:.0} rpm; tee {:.1} mm",
                o.impact_time_s,
                o.top_of_backswing_time_s,
                o.tempo,
                d.club_speed_mps,
                d.attack_angle_deg,
                d.dynamic_loft_deg,
                l.ball_speed_mps,
                l.launch_angle_deg,
                l.backspin_rpm,
                o.tee_height_m * 1e3
            );
        }
        let t = best_timings.to_vector();
        let names = golfsim::golfer::timing::TIMING_NAMES;
        let parts: Vec<String> = names
            .iter()
            .zip(t)
            .map(|(n, v)| format!("{n} {v:.4}"))
            .collect();
        println!("timings: {}", parts.join(", "));
        if result.stop == StopReason::Interrupted {
            println!(
                "checkpoint: {} (continue with --resume)",
                checkpoint_path.display()
            );
        }
    }
    Ok(if result.stop == StopReason::Interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}
