//! The driver: a global stage then a local stage within a budget of evaluations, with
//! progress, interruption, checkpoints and history.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::methods::{
    EvalLog, EvaluatedPoint, Method, Optimizer, StageRun, StepStatus, UnitProblem,
};
use super::objective::{Evaluation, Objective};
use super::space::SearchSpace;
use super::OptimizeError;
use crate::error::{ValidationError, Validator};
use crate::output::write_atomic;

/// The optimiser's settings (the scenario's `optimize` section).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizeParams {
    /// Seed of every random number of the run. Default 1.
    pub seed: u64,
    /// Budget in objective evaluations (one evaluation is one simulated drive); a stage
    /// stops at the first iteration boundary at or past its share. Default 6000 (fresh runs
    /// with seeds 2 and 3 land within 0.34 yd of the stored seed-1 swing of the default
    /// model; docs/optimizer.md).
    pub budget_evaluations: u64,
    /// Share of the budget for the global stage; the local stage gets the rest. Default 0.75.
    pub global_fraction: f64,
    /// The global stage. Default CMA-ES, sigma 0.3 (unit box), lambda 16.
    pub global: Method,
    /// The local stage, started from the best point of the global one. Default CMA-ES with a
    /// small step (sigma 0.05), lambda 16: a parallel local search that tolerates the
    /// objective's discontinuities.
    pub local: Method,
}

impl Default for OptimizeParams {
    fn default() -> Self {
        Self {
            seed: 1,
            budget_evaluations: 6000,
            global_fraction: 0.75,
            global: Method::CmaEs {
                sigma: 0.3,
                population: 16,
            },
            local: Method::CmaEs {
                sigma: 0.05,
                population: 16,
            },
        }
    }
}

impl OptimizeParams {
    /// Checks every setting; fields are reported under `path`.
    pub fn validate(&self, path: &str, v: &mut Validator) {
        if self.budget_evaluations == 0 {
            v.push(format!("{path}.budget_evaluations"), 0, "must be > 0");
        }
        v.within(
            &format!("{path}.global_fraction"),
            self.global_fraction,
            0.0,
            1.0,
        );
        self.global.validate(&format!("{path}.global"), v);
        self.local.validate(&format!("{path}.local"), v);
    }

    /// [`OptimizeParams::validate`] as a result.
    pub fn check(&self) -> Result<(), ValidationError> {
        let mut v = Validator::new();
        self.validate("optimize", &mut v);
        v.finish()
    }

    fn stage_method(&self, stage: usize) -> &Method {
        if stage == 0 {
            &self.global
        } else {
            &self.local
        }
    }

    /// Evaluations at which stage `stage` ends (cumulative).
    fn stage_limit(&self, stage: usize) -> u64 {
        if stage == 0 {
            (self.budget_evaluations as f64 * self.global_fraction).round() as u64
        } else {
            self.budget_evaluations
        }
    }

    fn stage_seed(&self, stage: usize) -> u64 {
        // SplitMix64 of (seed, stage): independent streams per stage.
        let mut z = self
            .seed
            .wrapping_add((stage as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// One row of the history: the state after one iteration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Iteration, counted over both stages (the global stage's initialisation is 0).
    pub iteration: u64,
    /// 0 global, 1 local.
    pub stage: usize,
    /// The stage's method name.
    pub method: String,
    /// Evaluations so far (cumulative).
    pub evaluations: u64,
    /// Best evaluation so far.
    pub best: Evaluation,
    /// Best evaluation of this iteration alone.
    pub iteration_best: Option<Evaluation>,
}

/// Everything needed to continue a run exactly (JSON, written atomically).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// `golfsim-optimize-checkpoint-1`.
    pub format: String,
    /// The settings (the budget may be raised before resuming).
    pub params: OptimizeParams,
    /// The search space.
    pub space: SearchSpace,
    /// The warm start the run began from (full vector), if any.
    pub warm_start: Option<Vec<f64>>,
    /// Current stage: 0 global, 1 local, 2 done.
    pub stage: usize,
    /// Evaluations spent before the current stage began.
    pub evaluations_before_stage: u64,
    /// Iterations completed over both stages.
    pub iterations: u64,
    /// The current stage's exact solver state (basin's solver, state and counters).
    pub solver: Option<serde_json::Value>,
    /// The best point so far.
    pub best: Option<EvaluatedPoint>,
    /// Best per iteration.
    pub history: Vec<HistoryRow>,
    /// Every evaluated point, when recorded.
    pub points: Option<Vec<EvaluatedPoint>>,
    /// Why the last session ended, if it did.
    pub stop: Option<StopReason>,
}

/// The format tag of [`Checkpoint`].
pub const CHECKPOINT_FORMAT: &str = "golfsim-optimize-checkpoint-1";

impl Checkpoint {
    /// Reads a checkpoint file.
    pub fn load(path: &Path) -> Result<Self, OptimizeError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            OptimizeError::Checkpoint(format!("cannot read {}: {e}", path.display()))
        })?;
        let c: Checkpoint = serde_json::from_str(&text).map_err(|e| {
            OptimizeError::Checkpoint(format!("{} is not a checkpoint: {e}", path.display()))
        })?;
        if c.format != CHECKPOINT_FORMAT {
            return Err(OptimizeError::Checkpoint(format!(
                "{}: format {:?}, expected {CHECKPOINT_FORMAT:?}",
                path.display(),
                c.format
            )));
        }
        Ok(c)
    }

    /// Writes the checkpoint atomically.
    pub fn save(&self, path: &Path) -> Result<(), OptimizeError> {
        write_atomic(path, |w| {
            serde_json::to_writer(&mut *w, self).map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })?;
        Ok(())
    }
}

/// Why a run (or a session of it) ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// The budget is spent.
    Budget,
    /// The local stage stopped by its own criterion (the text says which).
    Converged {
        /// basin's termination code.
        detail: String,
    },
    /// The interrupt flag was raised; a checkpoint allows resuming.
    Interrupted,
}

/// What the progress callback sees after each iteration.
#[derive(Clone, Debug)]
pub struct Progress<'p> {
    /// Evaluations so far.
    pub evaluations: u64,
    /// The budget.
    pub budget: u64,
    /// Iterations so far.
    pub iterations: u64,
    /// The running stage's method.
    pub method: &'p str,
    /// 0 global, 1 local.
    pub stage: usize,
    /// Best so far.
    pub best: Option<&'p EvaluatedPoint>,
}

/// Options of one session that are not part of the run's identity.
#[derive(Default)]
pub struct RunOptions<'o> {
    /// Raised (by Ctrl-C, say) to stop at the end of the current iteration.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Called after every iteration.
    pub progress: Option<&'o mut dyn FnMut(&Progress)>,
    /// Keep every evaluated point.
    pub record_points: bool,
    /// Write a checkpoint here every `checkpoint_every` iterations and when the session ends.
    pub checkpoint_path: Option<&'o Path>,
    /// Iterations between checkpoints (0: only at the end). Default 0.
    pub checkpoint_every: u64,
}

/// The result of a session.
#[derive(Clone, Debug)]
pub struct OptimizeResult {
    /// The best point found.
    pub best: EvaluatedPoint,
    /// Why it ended.
    pub stop: StopReason,
    /// Evaluations spent (over all sessions of the run).
    pub evaluations: u64,
    /// Wall time of this session [s].
    pub elapsed_s: f64,
    /// The run's final state (history, points): resumable with a larger budget.
    pub checkpoint: Checkpoint,
}

/// Starts a run: `warm_start` is a full variable vector to begin from (the global stage's
/// mean, or a member of its first population; with `global_fraction` 0, the local stage's
/// start).
pub fn optimize(
    objective: &dyn Objective,
    space: &SearchSpace,
    params: &OptimizeParams,
    warm_start: Option<&[f64]>,
    options: RunOptions,
) -> Result<OptimizeResult, OptimizeError> {
    space.check()?;
    params.check()?;
    if let Some(w) = warm_start {
        if w.len() != space.len() {
            return Err(OptimizeError::Invalid(ValidationError::single(
                "optimize.warm_start",
                w.len(),
                format!("must have {} values (one per variable)", space.len()),
            )));
        }
    }
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT.to_string(),
        params: params.clone(),
        space: space.clone(),
        warm_start: warm_start.map(<[f64]>::to_vec),
        stage: 0,
        evaluations_before_stage: 0,
        iterations: 0,
        solver: None,
        best: None,
        history: Vec::new(),
        points: options.record_points.then(Vec::new),
        stop: None,
    };
    drive(objective, checkpoint, options)
}

/// Continues a run from a checkpoint (its settings, space and state).
pub fn resume(
    objective: &dyn Objective,
    checkpoint: Checkpoint,
    options: RunOptions,
) -> Result<OptimizeResult, OptimizeError> {
    checkpoint.space.check()?;
    checkpoint.params.check()?;
    drive(objective, checkpoint, options)
}

fn best_of(points: &[EvaluatedPoint], floor: f64) -> Option<&EvaluatedPoint> {
    let mut best: Option<&EvaluatedPoint> = None;
    for p in points {
        if best.is_none_or(|b| p.evaluation.better_than(&b.evaluation, floor)) {
            best = Some(p);
        }
    }
    best
}

fn drive(
    objective: &dyn Objective,
    mut ck: Checkpoint,
    mut options: RunOptions,
) -> Result<OptimizeResult, OptimizeError> {
    let started = Instant::now();
    let floor = objective.value_floor();
    let space = ck.space.clone();
    let params = ck.params.clone();
    let log = EvalLog::new();
    if options.record_points && ck.points.is_none() {
        ck.points = Some(Vec::new());
    }
    ck.stop = None;

    // The stage to run, started or resumed.
    let mut run: Option<Box<dyn StageRun + '_>> = None;
    if ck.stage < 2 {
        if let Some(snapshot) = &ck.solver {
            let method = params.stage_method(ck.stage);
            run = Some(method.resume(UnitProblem::new(objective, &space, &log), snapshot)?);
        }
    }

    let total = |ck: &Checkpoint, run: &Option<Box<dyn StageRun + '_>>| {
        ck.evaluations_before_stage + run.as_ref().map_or(0, |r| r.evaluations())
    };

    let stop = loop {
        if ck.stage >= 2 {
            break ck.stop.clone().unwrap_or(StopReason::Budget);
        }
        let method = params.stage_method(ck.stage);
        // Start the stage if needed (its initialisation evaluates points: an iteration).
        let mut status = StepStatus::Continue;
        if run.is_none() && ck.evaluations_before_stage >= params.stage_limit(ck.stage) {
            // No budget left for this stage.
            if ck.stage == 1 {
                ck.stop = Some(StopReason::Budget);
            }
            ck.stage += 1;
            continue;
        }
        if run.is_none() {
            let start_unit = if ck.stage == 0 {
                ck.warm_start.as_ref().map(|w| space.to_unit(w))
            } else {
                // The global stage's best; a local-only run (global_fraction 0) starts from
                // the warm start.
                ck.best
                    .as_ref()
                    .map(|b| b.unit.clone())
                    .or_else(|| ck.warm_start.as_ref().map(|w| space.to_unit(w)))
            };
            run = Some(method.start(
                UnitProblem::new(objective, &space, &log),
                start_unit.as_deref(),
                params.stage_seed(ck.stage),
            )?);
        } else if total(&ck, &run) >= params.stage_limit(ck.stage) {
            status = StepStatus::Stopped("budget".into());
        } else {
            status = run
                .as_mut()
                .map_or(Ok(StepStatus::Continue), |r| r.step())?;
        }

        // Record this iteration's points, in a deterministic order.
        let points = log.drain();
        let iteration_best = best_of(&points, floor).cloned();
        if let Some(b) = &iteration_best {
            if ck
                .best
                .as_ref()
                .is_none_or(|old| b.evaluation.better_than(&old.evaluation, floor))
            {
                ck.best = Some(b.clone());
            }
        }
        let evaluated = !points.is_empty();
        if let Some(all) = ck.points.as_mut() {
            all.extend(points);
        }
        if evaluated {
            if let Some(best) = &ck.best {
                ck.history.push(HistoryRow {
                    iteration: ck.iterations,
                    stage: ck.stage,
                    method: method.name().to_string(),
                    evaluations: total(&ck, &run),
                    best: best.evaluation,
                    iteration_best: iteration_best.map(|p| p.evaluation),
                });
            }
            ck.iterations += 1;
        }

        // Stage ends: by budget or by the algorithm's own criterion.
        let exhausted = total(&ck, &run) >= params.stage_limit(ck.stage);
        if let StepStatus::Stopped(detail) = &status {
            let spent = total(&ck, &run);
            ck.evaluations_before_stage = spent;
            run = None;
            ck.solver = None;
            if ck.stage == 1 && detail != "budget" && spent < params.budget_evaluations {
                ck.stop = Some(StopReason::Converged {
                    detail: detail.clone(),
                });
            } else if ck.stage == 1 {
                ck.stop = Some(StopReason::Budget);
            }
            ck.stage += 1;
            continue;
        }
        ck.solver = match &run {
            Some(r) => Some(r.snapshot()?),
            None => None,
        };

        if let Some(cb) = options.progress.as_mut() {
            cb(&Progress {
                evaluations: total(&ck, &run),
                budget: params.budget_evaluations,
                iterations: ck.iterations,
                method: method.name(),
                stage: ck.stage,
                best: ck.best.as_ref(),
            });
        }
        let interrupted = options
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst));
        if interrupted && !exhausted {
            ck.stop = Some(StopReason::Interrupted);
            break StopReason::Interrupted;
        }
        if let Some(path) = options.checkpoint_path {
            if options.checkpoint_every > 0
                && ck.iterations.is_multiple_of(options.checkpoint_every)
            {
                ck.save(path)?;
            }
        }
    };
    ck.stop = Some(stop.clone());
    if let Some(path) = options.checkpoint_path {
        ck.save(path)?;
    }
    let best = ck.best.clone().ok_or_else(|| {
        OptimizeError::Algorithm("the run ended before evaluating any point".into())
    })?;
    Ok(OptimizeResult {
        best,
        stop,
        evaluations: total(&ck, &run),
        elapsed_s: started.elapsed().as_secs_f64(),
        checkpoint: ck,
    })
}

fn eval_columns(e: &Evaluation) -> (u8, String, String) {
    match *e {
        Evaluation::Feasible { value } => (1, format!("{value}"), String::new()),
        Evaluation::Infeasible { violation } => (0, String::new(), format!("{violation}")),
    }
}

/// Writes the history (one row per iteration) as CSV; `value_name` heads the value columns
/// (`carry_m` for the drive).
pub fn write_history_csv(
    path: &Path,
    history: &[HistoryRow],
    value_name: &str,
) -> Result<(), OptimizeError> {
    write_atomic(path, |w| {
        writeln!(
            w,
            "iteration,stage,method,evaluations,best_feasible,best_{value_name},best_violation,iteration_best_{value_name}"
        )?;
        for r in history {
            let (f, v, d) = eval_columns(&r.best);
            let ib = r
                .iteration_best
                .and_then(|e| e.value())
                .map_or(String::new(), |v| format!("{v}"));
            writeln!(
                w,
                "{},{},{},{},{f},{v},{d},{ib}",
                r.iteration, r.stage, r.method, r.evaluations
            )?;
        }
        Ok(())
    })?;
    Ok(())
}

/// Writes every evaluated point as CSV: the variables by name, then feasibility, value and
/// violation (points of one iteration sorted by their coordinates).
pub fn write_points_csv(
    path: &Path,
    space: &SearchSpace,
    points: &[EvaluatedPoint],
    value_name: &str,
) -> Result<(), OptimizeError> {
    write_atomic(path, |w| {
        write!(w, "evaluation")?;
        for n in space.names() {
            write!(w, ",{n}")?;
        }
        writeln!(w, ",feasible,{value_name},violation")?;
        for (i, p) in points.iter().enumerate() {
            write!(w, "{i}")?;
            for x in &p.x {
                write!(w, ",{x}")?;
            }
            let (f, v, d) = eval_columns(&p.evaluation);
            writeln!(w, ",{f},{v},{d}")?;
        }
        Ok(())
    })?;
    Ok(())
}
