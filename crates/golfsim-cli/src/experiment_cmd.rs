//! `golfsim experiment NAME`: the simulation experiments of 07-experiments.md (library:
//! `golfsim::experiments`). Thin: parse, resolve the swing, run, print.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use golfsim::experiments::{
    self, figures, free_body, loft, mass, shaft_profile, sweep, ExperimentOptions, Reporter,
    Runner, Size, Status,
};
use indicatif::{ProgressBar, ProgressStyle};

use crate::Common;

/// The experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Experiment {
    /// The model's own figures.
    Figures,
    /// E1: full club against free body; driven against free club.
    FreeBody,
    /// E2: mean carry against loft over a set of deliveries.
    Loft,
    /// E3: the swing re-optimised per head mass (checkpoint, --resume).
    Mass,
    /// E4: swing and shaft stiffness profile searched together (checkpoint, --resume).
    ShaftProfile,
    /// E5: sweep a scenario parameter by its path.
    Sweep,
}

impl Experiment {
    fn name(self) -> &'static str {
        match self {
            Experiment::Figures => "figures",
            Experiment::FreeBody => "free-body",
            Experiment::Loft => "loft",
            Experiment::Mass => "mass",
            Experiment::ShaftProfile => "shaft-profile",
            Experiment::Sweep => "sweep",
        }
    }
}

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct ExperimentArgs {
    /// Which experiment.
    #[arg(value_enum)]
    name: Experiment,
    #[command(flatten)]
    common: Common,
    /// Output directory (results CSV and JSON, figures, manifest, checkpoints).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Small grids and budgets (a smoke test of seconds).
    #[arg(long)]
    quick: bool,
    /// Optimiser budget per optimisation [drives] (quick default 8; full: the scenario's).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    budget: Option<u64>,
    /// Seed (default: the scenario's optimize.seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Continue an interrupted run from DIR/experiment-checkpoint.json (mass,
    /// shaft-profile, sweep --reoptimize).
    #[arg(long)]
    resume: bool,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0, value_parser = crate::threads)]
    threads: usize,
    /// free-body, loft: a CSV of deliveries (the columns of `golfsim impact --deliveries`;
    /// models/elite_deliveries.csv is the elite set). Default: the swing's delivery and its
    /// perturbations.
    #[arg(long, value_name = "FILE")]
    deliveries: Option<PathBuf>,
    /// loft: free-body impacts instead of the full club.
    #[arg(long)]
    free_body: bool,
    /// sweep: the parameter's path, e.g. club.head.loft_deg.
    #[arg(long, value_name = "PATH")]
    param: Option<String>,
    /// sweep: the values, comma separated (in the parameter's unit).
    #[arg(long, value_name = "V1,V2,...", value_delimiter = ',')]
    values: Vec<f64>,
    /// sweep: re-optimise the swing for every value (warm started from the previous one).
    #[arg(long)]
    reoptimize: bool,
    /// sweep: the outcomes to plot, comma separated (default carry_m, club_speed_mps,
    /// ball_speed_mps, launch_angle_deg, backspin_rpm).
    #[arg(long, value_name = "COLUMNS", value_delimiter = ',')]
    plot: Vec<String>,
    /// shaft-profile: the reference work's nested search instead of the joint one: for
    /// every swing of the outer search (`--budget` swings) an inner CMA-ES search over the
    /// five stiffness points with this many drives (a run costs about budget x this).
    #[arg(long, value_name = "INNER_BUDGET")]
    nested: Option<u64>,
    /// Use the reference timings instead of the stored best swing when the scenario gives
    /// no swing.timings.
    #[arg(long)]
    reference: bool,
}

struct Bar(ProgressBar);

impl Reporter for Bar {
    fn stage(&self, what: &str, total: u64) {
        self.0.reset();
        self.0.set_length(total);
        self.0.set_position(0);
        self.0.set_prefix(what.to_string());
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
    fn message(&self, text: &str) {
        self.0.set_message(text.to_string());
    }
}

pub fn run(args: &ExperimentArgs) -> Result<ExitCode> {
    match args.nested {
        Some(n) if args.name != Experiment::ShaftProfile => {
            anyhow::bail!("--nested {n}: only shaft-profile has a nested form")
        }
        Some(0) => anyhow::bail!("--nested 0: the inner budget must be at least 1 drive"),
        _ => {}
    }
    let mut scenario = args.common.load_scenario()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let mut swing_source = "the scenario's swing.timings".to_string();
    if scenario.swing.timings.is_none() {
        match (args.reference, crate::drive_cmd::stored_best_swing()?) {
            (false, Some((t, path))) => {
                scenario.swing.timings = Some(t);
                swing_source = format!("the stored best swing ({})", path.display());
            }
            _ => {
                scenario.swing.timings = Some(Default::default());
                swing_source = "the reference timings".into();
            }
        }
    }
    let options = ExperimentOptions {
        size: if args.quick { Size::Quick } else { Size::Full },
        budget: args.budget,
        seed: args.seed,
        resume: args.resume,
        command_line: std::env::args().collect(),
    };
    if let Some(b) = args.budget {
        if !experiments::optimises(args.name.name(), args.reoptimize) {
            eprintln!(
                "warning: --budget {b} will not be used: experiment {} does not optimise{}",
                args.name.name(),
                if matches!(args.name, Experiment::Sweep) {
                    " without --reoptimize"
                } else {
                    ""
                }
            );
        }
    }
    let interrupt =
        crate::interrupt_flag("stopping at the next safe point and writing the checkpoint")?;
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} {bar:25} {pos}/{len} {elapsed_precise} eta {eta} | {msg}",
        )
        .expect("valid template"),
    );
    let reporter = Bar(bar);
    let runner = Runner::new(
        args.name.name(),
        &args.out,
        scenario,
        options,
        &reporter,
        interrupt,
    )?;
    runner.set("swing_source", serde_json::json!(swing_source));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("cannot build the thread pool")?;
    let (status, summary) = pool.install(|| -> Result<_> {
        Ok(match args.name {
            Experiment::Figures => figures::run(&runner)?,
            Experiment::FreeBody => free_body::run(&runner, args.deliveries.as_deref())?,
            Experiment::Loft => loft::run(&runner, args.deliveries.as_deref(), args.free_body)?,
            Experiment::Mass => mass::run(&runner)?,
            Experiment::ShaftProfile => shaft_profile::run_form(
                &runner,
                match args.nested {
                    Some(inner_budget) => shaft_profile::Form::Nested { inner_budget },
                    None => shaft_profile::Form::Joint,
                },
            )?,
            Experiment::Sweep => {
                let param = args
                    .param
                    .as_deref()
                    .context("sweep needs --param PATH (e.g. club.head.loft_deg) and --values")?;
                let plot = if args.plot.is_empty() {
                    [
                        "carry_m",
                        "club_speed_mps",
                        "ball_speed_mps",
                        "launch_angle_deg",
                        "backspin_rpm",
                    ]
                    .map(String::from)
                    .to_vec()
                } else {
                    args.plot.clone()
                };
                sweep::run(&runner, param, &args.values, args.reoptimize, &plot)?
            }
        })
    })?;
    let manifest = runner.finish(status, summary)?;
    reporter.0.finish_and_clear();
    if args.common.json {
        println!("{}", serde_json::to_string_pretty(&manifest)?);
    } else {
        println!(
            "experiment {} ({:?}): {:?} in {:.1} s; {} files in {}",
            manifest.experiment,
            manifest.size,
            manifest.status,
            manifest.wall_time_s,
            manifest.files.len(),
            args.out.display()
        );
        println!("{}", serde_json::to_string_pretty(&manifest.summary)?);
        if status == Status::Interrupted {
            println!("interrupted: continue with --resume");
        }
    }
    Ok(if status == Status::Interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}
