//! The `golfsim` command-line tool: parse, load, call the library, print.

mod cpu;
mod drive_cmd;
mod experiment_cmd;
mod export_cmd;
mod flight_cmd;
mod grip_cmd;
mod impact_cmd;
mod optimize_cmd;
mod shaft_cmd;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use golfsim::parallel::{BatchControl, Interrupted};
use golfsim::params::Scenario;
use golfsim::units::{self, Quantity};
use indicatif::{ProgressBar, ProgressStyle};

/// Predictive simulation of a golf drive: golfer, flexible club, impact, ball flight.
#[derive(Parser, Debug)]
#[command(name = "golfsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate one complete drive: the golfer swings the club (stored best swing, the
    /// scenario's swing.timings, or the reference timings), the ball is placed where the swing
    /// strikes it best, launched and flown.
    Drive(Box<drive_cmd::DriveArgs>),
    /// Write the golfer and club as a model file other tools can load (URDF or MJCF).
    Export(export_cmd::ExportArgs),
    /// Fly a ball from launch conditions (one, or a CSV of many with --launches).
    Flight(Box<flight_cmd::FlightArgs>),
    /// A shaft's frequency (cpm), torque rating, mass, balance point and stiffness profile.
    Shaft(shaft_cmd::ShaftArgs),
    /// Simulate an impact from a clubhead delivery (one, a CSV of many with --deliveries, or
    /// a face map with --face-map), optionally fly the ball (--fly).
    Impact(Box<impact_cmd::ImpactArgs>),
    /// Drive the flexible club by a grip-kinematics time series (CSV): deflections at the
    /// hosel, clubhead delivery, grip forces and torques.
    GripDriven(Box<grip_cmd::GripArgs>),
    /// Optimise the swing timings for a scenario (maximise carry; Ctrl-C writes a
    /// checkpoint, --resume continues it).
    Optimize(Box<optimize_cmd::OptimizeArgs>),
    /// Run a simulation experiment of 07-experiments.md (figures, free-body, loft, mass,
    /// shaft-profile, sweep) into --out DIR; --quick for a smoke-test size.
    Experiment(Box<experiment_cmd::ExperimentArgs>),
    /// Print the complete default scenario as TOML.
    Defaults,
    /// Check a scenario file and report every problem with the field's path.
    Validate {
        /// The scenario file (TOML).
        file: PathBuf,
    },
}

/// Options every simulation command shares.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// A TOML scenario; anything it omits takes its default (see `golfsim defaults`).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Machine-readable JSON on stdout (SI units, unit-suffixed keys); nothing else on stdout.
    #[arg(long)]
    pub json: bool,
}

impl Common {
    /// The scenario: the file's, or the defaults.
    pub fn load_scenario(&self) -> Result<Scenario> {
        match &self.scenario {
            Some(path) => Ok(Scenario::load(path)?),
            None => Ok(Scenario::default()),
        }
    }
}

/// Installs the Ctrl-C handler of a long command and returns its flag: the first Ctrl-C
/// raises the flag and prints `message` (what the command does next); a second one exits at
/// once with status 130.
pub fn interrupt_flag(message: &'static str) -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = flag.clone();
    ctrlc::set_handler(move || {
        if handler_flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: {message} (Ctrl-C again to abort)");
    })
    .context("cannot install the Ctrl-C handler")?;
    Ok(flag)
}

/// A batch of `n` items under a progress bar (`pos/len {what}`) and Ctrl-C (the flag of
/// [`interrupt_flag`], installed by the caller before it reads its input): the batch's
/// result, or, if it was interrupted, the exit code 130 after saying how far it got and that
/// nothing was written.
pub fn interruptible<T>(
    interrupt: &AtomicBool,
    n: usize,
    what: &str,
    batch: impl FnOnce(BatchControl<'_>) -> std::result::Result<T, Interrupted>,
) -> std::result::Result<T, ExitCode> {
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, {{per_sec}}, eta {{eta}}"
        ))
        .expect("valid template"),
    );
    let tick = || bar.inc(1);
    let result = batch(BatchControl {
        tick: &tick,
        interrupt: Some(interrupt),
    });
    bar.finish_and_clear();
    result.map_err(|e| {
        eprintln!(
            "interrupted after {} of {} {what}: nothing written",
            e.done, e.total
        );
        ExitCode::from(130)
    })
}

/// The field-to-option replacements of an error message: each `field` of `names` that the
/// message mentions becomes its option (the library names scenario fields, the command line
/// its options).
pub fn name_options(message: &str, names: &[(impl AsRef<str>, impl AsRef<str>)]) -> String {
    let mut m = message.to_string();
    for (field, option) in names {
        m = m.replace(field.as_ref(), option.as_ref());
    }
    m
}

/// Writes a batch's results (to `output` atomically, or to stdout) and turns the count of
/// failed rows into the exit code: every failed row was already reported on stderr.
pub fn finish_batch(
    output: Option<&std::path::Path>,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
    failed: usize,
    total: usize,
    what: &str,
) -> Result<ExitCode> {
    match output {
        Some(out) => golfsim::output::write_atomic(out, write)?,
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write(&mut lock)?;
        }
    }
    if failed > 0 {
        eprintln!("{failed} of {total} {what} failed");
        Ok(ExitCode::from(1))
    } else {
        Ok(ExitCode::SUCCESS)
    }
}

/// The most worker threads `--threads` accepts: far above any machine's cores, below the
/// count where spawning them takes longer than the work (100,000 did not start in a minute).
pub const MAX_THREADS: usize = 1024;

/// A clap value parser for `--threads`: 0 (all cores) to [`MAX_THREADS`].
pub fn threads(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("{s:?}: not a whole number >= 0"))?;
    if n > MAX_THREADS {
        return Err(format!("{n}: at most {MAX_THREADS} (0: all cores)"));
    }
    Ok(n)
}

/// A clap value parser for a quantity with an optional unit.
pub fn quantity(q: Quantity) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |s: &str| units::parse(s, q).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    if let Err(message) = cpu::check() {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes, `: `-separated, leaving out a cause whose text the message
/// already holds (most of the library's errors print their source themselves).
fn error_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Drive(args) => drive_cmd::run(&args),
        Command::Export(args) => export_cmd::run(&args),
        Command::Flight(args) => flight_cmd::run(&args),
        Command::Shaft(args) => shaft_cmd::run(&args),
        Command::Impact(args) => impact_cmd::run(&args),
        Command::GripDriven(args) => grip_cmd::run(&args),
        Command::Optimize(args) => optimize_cmd::run(&args),
        Command::Experiment(args) => experiment_cmd::run(&args),
        Command::Defaults => {
            print!("{}", defaults_toml());
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate { file } => {
            // The load's errors name the file ("FILE: invalid scenario: ...").
            let scenario = Scenario::load(&file)?;
            for w in scenario.warnings() {
                eprintln!("warning: {w}");
            }
            println!("{}: valid", file.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn defaults_toml() -> String {
    format!(
        "# golfsim default scenario (golfsim {}). Every field is optional; SI units, named by\n\
         # suffix. Omitted optional fields: environment.air.temperature_c and pressure_pa\n\
         # (default: the standard atmosphere at altitude_m), ball.moment_of_inertia_kg_m2\n\
         # (default: a uniform sphere, 0.4 m r^2), ball.cover_mass_fraction (default: one\n\
         # density for the impact model's core and cover), golfer.address_shaft_angle_deg\n\
         # (default: the club's static lie), drive.max_shaft_deflection_fraction (default: not\n\
         # checked), swing.timings (default: the stored best swing\n\
         # models/best_swing.toml if there is one, else the reference timings of 02-golfer.md:\n\
         # r, h_p, p_off_back_s, ts_off_back_s, a_off_back_s, w_on_back_s, w_off_back_s,\n\
         # p_off_down_s, ts_off_down_s, a_on_down_s, a_off_down_s, w_on_down_s, w_off_down_s).\n\n{}",
        env!("CARGO_PKG_VERSION"),
        Scenario::default().to_toml()
    )
}

#[cfg(test)]
mod tests {
    use super::error_text;

    /// An error that prints its source and also returns it, as the library's do.
    #[derive(Debug)]
    struct Writes {
        source: std::io::Error,
    }

    impl std::fmt::Display for Writes {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "cannot write out.csv: {}", self.source)
        }
    }

    impl std::error::Error for Writes {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.source)
        }
    }

    #[test]
    fn a_cause_the_message_already_prints_is_not_repeated_and_a_context_gets_its_cause() {
        let io = || std::io::Error::new(std::io::ErrorKind::NotFound, "no such directory");
        let printed = anyhow::Error::new(Writes { source: io() });
        assert_eq!(
            error_text(&printed),
            "cannot write out.csv: no such directory"
        );
        let context = anyhow::Error::new(io()).context("reading the deliveries");
        assert_eq!(
            error_text(&context),
            "reading the deliveries: no such directory"
        );
    }
}
