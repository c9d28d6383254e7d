//! The simulation experiments of 07-experiments.md (`golfsim experiment NAME`).
//!
//! Every experiment runs through one [`Runner`]: it owns the output directory, writes every
//! result file atomically (CSV, JSON, figures as SVG and PNG), reports progress through a
//! [`Reporter`], watches the interrupt flag, keeps the experiment's checkpoint (for the long
//! ones, E3 and E4, and re-optimising sweeps) and finally writes `manifest.json` (experiment,
//! program version, command line, seed, size, settings, the resolved scenario, wall time,
//! status and the list of files) and `scenario.toml`.
//!
//! - [`figures`]: the model's own figures;
//! - [`free_body`] (E1): full club against free body, driven against free club;
//! - [`loft`] (E2): mean carry against loft over a set of deliveries;
//! - [`mass`] (E3): the swing re-optimised per head mass, warm started outwards from 200 g;
//! - [`shaft_profile`] (E4): the swing and five shaft stiffness points searched together;
//! - [`sweep`] (E5): any scalar of the scenario by its path, with or without re-optimising;
//! - [`deliveries`]: the delivery sets (derived from the swing, the elite set, a user CSV).
//!
//! Sizes: [`Size::Full`] is the experiment as 07-experiments.md describes it; [`Size::Quick`]
//! shrinks the grids and the optimiser budgets to a smoke test of seconds.

pub mod deliveries;
pub mod figures;
pub mod free_body;
pub mod loft;
pub mod mass;
pub mod shaft_profile;
pub mod sweep;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::drive::{DriveError, DriveOutcome};
use crate::error::ValidationError;
use crate::golfer::SwingTimings;
use crate::optimize::{
    optimize, resume, Checkpoint, Method, Objective, OptimizeError, OptimizeParams, OptimizeResult,
    Progress, RunOptions, SearchSpace, StopReason,
};
use crate::output::{write_atomic, OutputError};
use crate::params::Scenario;
use crate::plot::{Figure, PlotError};

/// A failed experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Bad settings or scenario.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The optimiser failed.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// A model could not be built.
    #[error(transparent)]
    Drive(#[from] DriveError),
    /// A simulation the experiment needs failed (the message says which and why).
    #[error("{0}")]
    Simulation(String),
    /// The checkpoint could not be used.
    #[error("experiment checkpoint: {0}")]
    Checkpoint(String),
}

/// How big a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Size {
    /// Small grids and optimiser budgets: a smoke test of seconds.
    Quick,
    /// The experiment as 07-experiments.md describes it.
    Full,
}

/// Options shared by every experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentOptions {
    /// Quick or full.
    pub size: Size,
    /// Optimiser budget per optimisation [evaluations]; `None`: the size's default (quick:
    /// 8; full: the scenario's `optimize.budget_evaluations`).
    pub budget: Option<u64>,
    /// Seed; `None`: the scenario's `optimize.seed`.
    pub seed: Option<u64>,
    /// Continue from the checkpoint in the output directory.
    pub resume: bool,
    /// The command line, for the manifest.
    pub command_line: Vec<String>,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        Self {
            size: Size::Quick,
            budget: None,
            seed: None,
            resume: false,
            command_line: Vec::new(),
        }
    }
}

/// Progress of an experiment (an indicatif bar in the binary; [`Silent`] in tests).
pub trait Reporter: Sync {
    /// A new stage of `total` steps.
    fn stage(&self, what: &str, total: u64);
    /// `n` steps done.
    fn advance(&self, n: u64);
    /// A status line (best carry so far, the point being optimised).
    fn message(&self, text: &str);
}

/// A reporter that reports nothing.
pub struct Silent;

impl Reporter for Silent {
    fn stage(&self, _what: &str, _total: u64) {}
    fn advance(&self, _n: u64) {}
    fn message(&self, _text: &str) {}
}

/// How an experiment ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// All points done.
    Complete,
    /// Interrupted; `--resume` continues from the checkpoint.
    Interrupted,
}

/// The experiment's own checkpoint: the completed points (in order) and the label of the
/// point whose optimisation was under way (its optimiser checkpoint is
/// [`Runner::optimizer_checkpoint_path`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentCheckpoint {
    /// `golfsim-experiment-checkpoint-1`.
    pub format: String,
    /// The experiment's name.
    pub experiment: String,
    /// What the points are (the masses, the sweep's path and values): a resume must match.
    pub plan: Value,
    /// Completed points, as the experiment stores them.
    pub points: Vec<Value>,
    /// Label of the point being optimised when the run stopped.
    pub current: Option<String>,
}

/// The format tag of [`ExperimentCheckpoint`].
pub const EXPERIMENT_CHECKPOINT_FORMAT: &str = "golfsim-experiment-checkpoint-1";

/// The manifest of a run (`manifest.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// `golfsim-experiment-manifest-1`.
    pub format: String,
    /// The experiment's name.
    pub experiment: String,
    /// `golfsim` and its version.
    pub program: String,
    /// The program version.
    pub program_version: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// `quick` or `full`.
    pub size: Size,
    /// The seed of every random number.
    pub seed: u64,
    /// Optimiser budget per optimisation, if the experiment optimises.
    pub budget_evaluations: Option<u64>,
    /// The experiment's own settings (grids, lists, options).
    pub settings: Value,
    /// The resolved scenario (every field, defaults filled in).
    pub scenario: Value,
    /// Start, seconds since the Unix epoch.
    pub started_unix_s: u64,
    /// Wall time of this session [s].
    pub wall_time_s: f64,
    /// How it ended.
    pub status: Status,
    /// A summary of the results (the numbers a reader looks for first).
    pub summary: Value,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
}

/// Runs one experiment: output directory, files, progress, interruption, checkpoints.
pub struct Runner<'a> {
    /// The experiment's name (`mass`, ...).
    pub name: &'static str,
    /// The output directory.
    pub out: PathBuf,
    /// The resolved scenario.
    pub scenario: Scenario,
    /// Shared options.
    pub options: ExperimentOptions,
    /// Progress.
    pub reporter: &'a dyn Reporter,
    /// Raised to stop at the next safe point.
    pub interrupt: Arc<AtomicBool>,
    settings: Mutex<Value>,
    files: Mutex<Vec<String>>,
    started: Instant,
    started_unix_s: u64,
}

impl<'a> Runner<'a> {
    /// Validates the scenario and creates the output directory.
    pub fn new(
        name: &'static str,
        out: &Path,
        scenario: Scenario,
        options: ExperimentOptions,
        reporter: &'a dyn Reporter,
        interrupt: Arc<AtomicBool>,
    ) -> Result<Self, ExperimentError> {
        scenario.validate()?;
        std::fs::create_dir_all(out).map_err(|e| OutputError {
            path: out.to_path_buf(),
            source: e,
        })?;
        Ok(Self {
            name,
            out: out.to_path_buf(),
            scenario,
            options,
            reporter,
            interrupt,
            settings: Mutex::new(json!({})),
            files: Mutex::new(Vec::new()),
            started: Instant::now(),
            started_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        })
    }

    /// Whether the run is quick.
    pub fn quick(&self) -> bool {
        self.options.size == Size::Quick
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.options.seed.unwrap_or(self.scenario.optimize.seed)
    }

    /// The optimiser settings of one optimisation: the scenario's, with the seed and budget
    /// of the options; quick runs use CMA-ES with a population of 4 in both stages (half the
    /// budget each) so a budget of 8 is two generations.
    pub fn optimize_params(&self) -> OptimizeParams {
        let mut p = self.scenario.optimize.clone();
        p.seed = self.seed();
        if self.quick() {
            p.budget_evaluations = self.options.budget.unwrap_or(8);
            p.global_fraction = 0.5;
            p.global = Method::CmaEs {
                sigma: 0.1,
                population: 4,
            };
            p.local = Method::CmaEs {
                sigma: 0.03,
                population: 4,
            };
        } else if let Some(b) = self.options.budget {
            p.budget_evaluations = b;
        }
        p
    }

    /// Records a setting for the manifest.
    pub fn set(&self, key: &str, value: Value) {
        if let Ok(mut s) = self.settings.lock() {
            s[key] = value;
        }
    }

    /// Whether the interrupt flag is raised.
    pub fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::SeqCst)
    }

    /// The path of a file in the output directory.
    pub fn path(&self, file: &str) -> PathBuf {
        self.out.join(file)
    }

    /// Records a file written by other means for the manifest.
    pub fn note(&self, file: &str) {
        if let Ok(mut f) = self.files.lock() {
            if !f.iter().any(|x| x == file) {
                f.push(file.to_string());
            }
        }
    }

    /// Writes `value` as pretty JSON to `file`.
    pub fn write_json(&self, file: &str, value: &Value) -> Result<(), ExperimentError> {
        let text = serde_json::to_string_pretty(value)
            .map_err(|e| ExperimentError::Simulation(format!("cannot serialise {file}: {e}")))?;
        write_atomic(&self.path(file), |w| {
            w.write_all(text.as_bytes())?;
            w.write_all(b"\n")
        })?;
        self.note(file);
        Ok(())
    }

    /// Writes a CSV table: a header and rows of numbers (non-finite values as empty cells).
    pub fn write_csv(
        &self,
        file: &str,
        header: &[&str],
        rows: &[Vec<f64>],
    ) -> Result<(), ExperimentError> {
        let text = csv_table(header, rows);
        write_atomic(&self.path(file), |w| w.write_all(text.as_bytes()))?;
        self.note(file);
        Ok(())
    }

    /// Writes a CSV table whose first column is text (labels), then numbers.
    pub fn write_labelled_csv(
        &self,
        file: &str,
        header: &[&str],
        rows: &[(String, Vec<f64>)],
    ) -> Result<(), ExperimentError> {
        let mut text = header.join(",");
        text.push('\n');
        for (label, values) in rows {
            text.push_str(&label.replace(',', ";"));
            for v in values {
                text.push(',');
                text.push_str(&cell(*v));
            }
            text.push('\n');
        }
        write_atomic(&self.path(file), |w| w.write_all(text.as_bytes()))?;
        self.note(file);
        Ok(())
    }

    /// Saves a figure as `stem.svg` and `stem.png`.
    pub fn save_figure(&self, stem: &str, figure: &Figure) -> Result<(), ExperimentError> {
        for ext in ["svg", "png"] {
            let file = format!("{stem}.{ext}");
            figure.save(&self.path(&file))?;
            self.note(&file);
        }
        Ok(())
    }

    /// The path of the optimiser checkpoint of the point under optimisation.
    pub fn optimizer_checkpoint_path(&self) -> PathBuf {
        self.path("optimizer-checkpoint.json")
    }

    fn checkpoint_path(&self) -> PathBuf {
        self.path("experiment-checkpoint.json")
    }

    /// The experiment's checkpoint to continue from: `None` without `--resume`; an error if
    /// `--resume` was asked for and the checkpoint is missing or belongs to another plan.
    pub fn load_checkpoint(
        &self,
        plan: &Value,
    ) -> Result<Option<ExperimentCheckpoint>, ExperimentError> {
        if !self.options.resume {
            return Ok(None);
        }
        let path = self.checkpoint_path();
        let text = std::fs::read_to_string(&path).map_err(|e| {
            ExperimentError::Checkpoint(format!("--resume: cannot read {}: {e}", path.display()))
        })?;
        let c: ExperimentCheckpoint = serde_json::from_str(&text).map_err(|e| {
            ExperimentError::Checkpoint(format!(
                "{} is not an experiment checkpoint: {e}",
                path.display()
            ))
        })?;
        if c.format != EXPERIMENT_CHECKPOINT_FORMAT || c.experiment != self.name {
            return Err(ExperimentError::Checkpoint(format!(
                "{} belongs to experiment {:?} ({}), not {:?}",
                path.display(),
                c.experiment,
                c.format,
                self.name
            )));
        }
        if &c.plan != plan {
            return Err(ExperimentError::Checkpoint(format!(
                "{}: its plan {} differs from this run's {}",
                path.display(),
                c.plan,
                plan
            )));
        }
        Ok(Some(c))
    }

    /// Writes the experiment's checkpoint.
    pub fn save_checkpoint(&self, c: &ExperimentCheckpoint) -> Result<(), ExperimentError> {
        let text = serde_json::to_string_pretty(c)
            .map_err(|e| ExperimentError::Checkpoint(e.to_string()))?;
        write_atomic(&self.checkpoint_path(), |w| w.write_all(text.as_bytes()))?;
        self.note("experiment-checkpoint.json");
        Ok(())
    }

    /// A fresh experiment checkpoint for `plan`.
    pub fn new_checkpoint(&self, plan: Value) -> ExperimentCheckpoint {
        ExperimentCheckpoint {
            format: EXPERIMENT_CHECKPOINT_FORMAT.into(),
            experiment: self.name.into(),
            plan,
            points: Vec::new(),
            current: None,
        }
    }

    /// One optimisation of the point `label` (checkpointed in
    /// [`Runner::optimizer_checkpoint_path`]): resumed from that checkpoint if `resume_it`
    /// and it exists, else started from `warm_start`. Progress goes to the reporter's
    /// message line.
    pub fn optimise(
        &self,
        label: &str,
        objective: &dyn Objective,
        space: &SearchSpace,
        warm_start: Option<&[f64]>,
        resume_it: bool,
    ) -> Result<OptimizeResult, ExperimentError> {
        let params = self.optimize_params();
        let path = self.optimizer_checkpoint_path();
        let mut on_progress = |p: &Progress| {
            let best = p
                .best
                .and_then(|b| b.evaluation.value())
                .map_or("no feasible swing yet".to_string(), |v| {
                    format!("best carry {v:.2} m")
                });
            self.reporter.message(&format!(
                "{label}: {}/{} drives, {best}",
                p.evaluations, p.budget
            ));
        };
        let options = RunOptions {
            interrupt: Some(self.interrupt.clone()),
            progress: Some(&mut on_progress),
            record_points: false,
            checkpoint_path: Some(&path),
            checkpoint_every: 5,
        };
        let result = if resume_it && path.is_file() {
            let c = Checkpoint::load(&path)?;
            resume(objective, c, options)?
        } else {
            optimize(objective, space, &params, warm_start, options)?
        };
        self.note("optimizer-checkpoint.json");
        Ok(result)
    }

    /// Writes `scenario.toml` and `manifest.json`; returns the manifest.
    pub fn finish(&self, status: Status, summary: Value) -> Result<Manifest, ExperimentError> {
        let scenario_toml = self.scenario.to_toml();
        write_atomic(&self.path("scenario.toml"), |w| {
            w.write_all(scenario_toml.as_bytes())
        })?;
        self.note("scenario.toml");
        let mut files = self.files.lock().map(|f| f.clone()).unwrap_or_default();
        files.push("manifest.json".into());
        let optimises = optimises(
            self.name,
            self.settings
                .lock()
                .map(|s| s.get("reoptimize") == Some(&Value::Bool(true)))
                .unwrap_or(false),
        );
        let manifest = Manifest {
            format: "golfsim-experiment-manifest-1".into(),
            experiment: self.name.into(),
            program: "golfsim".into(),
            program_version: env!("CARGO_PKG_VERSION").into(),
            command_line: self.options.command_line.clone(),
            size: self.options.size,
            seed: self.seed(),
            budget_evaluations: optimises.then(|| self.optimize_params().budget_evaluations),
            settings: self
                .settings
                .lock()
                .map(|s| s.clone())
                .unwrap_or(Value::Null),
            scenario: serde_json::to_value(&self.scenario).unwrap_or(Value::Null),
            started_unix_s: self.started_unix_s,
            wall_time_s: self.started.elapsed().as_secs_f64(),
            status,
            summary,
            files,
        };
        let value = serde_json::to_value(&manifest)
            .map_err(|e| ExperimentError::Simulation(format!("manifest: {e}")))?;
        self.write_json("manifest.json", &value)?;
        Ok(manifest)
    }
}

fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// A CSV table of numbers (non-finite values as empty cells).
pub fn csv_table(header: &[&str], rows: &[Vec<f64>]) -> String {
    let mut text = header.join(",");
    text.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| cell(*v)).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

/// Mean and sample standard deviation of the finite values (NaN if there are none; the
/// deviation is 0 for one value).
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Least-squares polynomial of degree `degree` through `(x, y)` (finite pairs only):
/// coefficients `c[0] + c[1] x + ...`, or `None` with too few points. Solved by SVD on
/// `x` centred and scaled to `[-1, 1]`, then expanded back.
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Option<Vec<f64>> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    if pts.len() < degree + 1 {
        return None;
    }
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.0), h.max(p.0))
        });
    let c0 = 0.5 * (lo + hi);
    let s = if hi > lo { 0.5 * (hi - lo) } else { 1.0 };
    let a = nalgebra::DMatrix::from_fn(pts.len(), degree + 1, |i, j| {
        ((pts[i].0 - c0) / s).powi(j as i32)
    });
    let b = nalgebra::DVector::from_iterator(pts.len(), pts.iter().map(|p| p.1));
    let sol = a.svd(true, true).solve(&b, 1e-14).ok()?;
    // Expand p(u) with u = (x - c0) / s into powers of x.
    let mut coeffs = vec![0.0; degree + 1];
    for (j, cj) in sol.iter().enumerate() {
        // ((x - c0)/s)^j = sum_k binom(j,k) x^k (-c0)^(j-k) / s^j
        for (k, ck) in coeffs.iter_mut().enumerate().take(j + 1) {
            let binom = (0..k).fold(1.0, |acc, i| acc * (j - i) as f64 / (i + 1) as f64);
            *ck += cj * binom * (-c0).powi((j - k) as i32) / s.powi(j as i32);
        }
    }
    Some(coeffs)
}

/// Evaluates a polynomial `c[0] + c[1] x + ...`.
pub fn polyval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ci| acc * x + ci)
}

/// The numbers of a drive outcome a table reports, `(column, value)`.
pub fn drive_columns(o: &DriveOutcome) -> Vec<(&'static str, f64)> {
    let d = &o.delivery;
    let l = &o.impact.launch;
    vec![
        ("club_speed_mps", d.club_speed_mps),
        ("attack_angle_deg", d.attack_angle_deg),
        ("club_path_deg", d.club_path_deg),
        ("face_angle_deg", d.face_angle_deg),
        ("dynamic_loft_deg", d.dynamic_loft_deg),
        ("dynamic_lie_deg", d.dynamic_lie_deg),
        ("ball_speed_mps", l.ball_speed_mps),
        ("launch_angle_deg", l.launch_angle_deg),
        ("azimuth_deg", l.azimuth_deg),
        ("backspin_rpm", l.backspin_rpm),
        ("sidespin_rpm", l.sidespin_rpm),
        ("smash_factor", o.impact.smash_factor),
        ("normal_impulse_ns", o.impact.normal_impulse_ns),
        ("carry_m", o.flight.carry_m),
        ("offline_m", o.flight.offline_m),
        ("impact_time_s", o.impact_time_s),
        ("top_of_backswing_time_s", o.top_of_backswing_time_s),
        ("tempo", o.tempo),
        ("tee_height_m", o.tee_height_m),
    ]
}

/// The column names of [`drive_columns`].
pub fn drive_column_names() -> Vec<&'static str> {
    vec![
        "club_speed_mps",
        "attack_angle_deg",
        "club_path_deg",
        "face_angle_deg",
        "dynamic_loft_deg",
        "dynamic_lie_deg",
        "ball_speed_mps",
        "launch_angle_deg",
        "azimuth_deg",
        "backspin_rpm",
        "sidespin_rpm",
        "smash_factor",
        "normal_impulse_ns",
        "carry_m",
        "offline_m",
        "impact_time_s",
        "top_of_backswing_time_s",
        "tempo",
        "tee_height_m",
    ]
}

/// The JSON object of a swing's timings.
pub fn timings_json(t: &SwingTimings) -> Value {
    serde_json::to_value(t).unwrap_or(Value::Null)
}

/// The swing of the scenario (its `swing.timings`, or the reference timings).
pub fn scenario_swing(scenario: &Scenario) -> SwingTimings {
    scenario.swing.timings.unwrap_or_default()
}

/// Whether an optimisation was interrupted.
pub fn was_interrupted(r: &OptimizeResult) -> bool {
    r.stop == StopReason::Interrupted
}

/// Whether a run of experiment `name` optimises swings, and so spends an optimiser budget:
/// `mass` and `shaft-profile` always, `sweep` when it re-optimises each value.
pub fn optimises(name: &str, sweep_reoptimizes: bool) -> bool {
    matches!(name, "mass" | "shaft-profile") || (name == "sweep" && sweep_reoptimizes)
}

/// Runs `f` over `items` in parallel (rayon, input order), advancing the reporter once per
/// item ([`crate::parallel::par_map`] without an interrupt flag: the experiments stop at
/// their own safe points).
pub fn par_map<T: Sync, R: Send>(
    runner: &Runner,
    items: &[T],
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let tick = || runner.reporter.advance(1);
    crate::parallel::par_map(items, crate::parallel::BatchControl::ticking(&tick), f)
        .unwrap_or_else(|_| unreachable!("a batch without an interrupt flag is not interrupted"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyfit_recovers_a_cubic_exactly_to_1e_9() {
        let c = [2.0, -3.0, 0.5, 0.25];
        let x: Vec<f64> = (0..9).map(|i| 100.0 + 20.0 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|&xi| polyval(&c, xi)).collect();
        let fit = polyfit(&x, &y, 3).expect("enough points");
        for &xi in &x {
            let rel = (polyval(&fit, xi) - polyval(&c, xi)).abs() / polyval(&c, xi).abs();
            assert!(rel < 1e-9, "relative error {rel} at {xi} (tolerance 1e-9)");
        }
    }

    #[test]
    fn mean_sd_of_known_values() {
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(m, 2.0);
        assert!((s - 1.0).abs() < 1e-15, "sample sd of 1,2,3 is 1, got {s}");
    }
}
