//! The method comparison: for each candidate (a global and a local method), the evaluations it
//! needs to reach a target value, over several seeds (06-drive-and-optimization.md: "compare,
//! on this problem, the number of evaluations each needs to reach the same carry").

use std::fmt::Write as _;

use super::methods::Method;
use super::objective::Objective;
use super::run::{optimize, OptimizeParams, RunOptions};
use super::space::SearchSpace;
use super::OptimizeError;
use crate::plot::{Figure, Panel, RefLine, Series, XyPanel, PALETTE};

/// One candidate pairing.
#[derive(Clone, Debug)]
pub struct Candidate {
    /// Label in tables and figures.
    pub name: String,
    /// Its settings (the seed is replaced by each run's seed).
    pub params: OptimizeParams,
}

/// One seed's run of a candidate.
#[derive(Clone, Debug)]
pub struct SeedRun {
    /// The seed.
    pub seed: u64,
    /// Evaluations when the best value first reached the target (`None`: never).
    pub evaluations_to_target: Option<u64>,
    /// Best value at the end (`None`: nothing feasible).
    pub final_best: Option<f64>,
    /// Evaluations spent.
    pub evaluations: u64,
    /// (evaluations, best value) after each iteration, feasible ones only.
    pub curve: Vec<[f64; 2]>,
    /// Wall time [s].
    pub elapsed_s: f64,
    /// The best point's full variable vector (a start for a later local study).
    pub best_x: Vec<f64>,
}

/// Evaluations after which a best-so-far curve (from [`SeedRun::curve`]) first reaches
/// `target` (`None`: never).
pub fn evaluations_to(curve: &[[f64; 2]], target: f64) -> Option<u64> {
    curve
        .iter()
        .find(|p| p[1] >= target)
        .map(|p| p[0].round() as u64)
}

/// A candidate's runs.
#[derive(Clone, Debug)]
pub struct CandidateResult {
    /// The candidate's label.
    pub name: String,
    /// One run per seed.
    pub runs: Vec<SeedRun>,
}

impl CandidateResult {
    /// Runs that reached the target.
    pub fn successes(&self) -> usize {
        self.runs
            .iter()
            .filter(|r| r.evaluations_to_target.is_some())
            .count()
    }

    /// Median evaluations to target, counting a failure as infinitely many (`None` if half
    /// or more failed).
    pub fn median_to_target(&self) -> Option<f64> {
        let mut v: Vec<f64> = self
            .runs
            .iter()
            .map(|r| r.evaluations_to_target.map_or(f64::INFINITY, |e| e as f64))
            .collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            return None;
        }
        let m = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        m.is_finite().then_some(m)
    }

    /// Median final best value.
    pub fn median_final(&self) -> Option<f64> {
        let mut v: Vec<f64> = self.runs.iter().filter_map(|r| r.final_best).collect();
        if v.len() < self.runs.len() || v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        Some(if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        })
    }
}

/// The candidates compared by default: the reference work's GA then pattern search, and CMA-ES
/// or DE globally with each local method. `population` is the global population size (0:
/// each method's default).
pub fn default_candidates(budget: u64, global_fraction: f64) -> Vec<Candidate> {
    let cma_g = Method::CmaEs {
        sigma: 0.3,
        population: 16,
    };
    let de_g = Method::De { population: 40 };
    let ga_g = Method::Ga { population: 40 };
    let cma_l = Method::CmaEs {
        sigma: 0.05,
        population: 16,
    };
    let mads_l = Method::Mads {
        initial_poll: 0.05,
        minimum_poll: 1e-6,
    };
    let bobyqa_l = Method::Bobyqa {
        initial_radius: 0.05,
        final_radius: 1e-6,
    };
    let nm_l = Method::NelderMead { initial_step: 0.05 };
    let pairs = [
        ("GA + MADS (reference)", ga_g.clone(), mads_l.clone()),
        ("CMA-ES + CMA-ES(local)", cma_g.clone(), cma_l.clone()),
        ("CMA-ES + BOBYQA", cma_g.clone(), bobyqa_l.clone()),
        ("CMA-ES + MADS", cma_g.clone(), mads_l.clone()),
        ("CMA-ES + Nelder-Mead", cma_g, nm_l),
        ("DE + BOBYQA", de_g.clone(), bobyqa_l),
        ("DE + MADS", de_g, mads_l),
        ("GA + CMA-ES(local)", ga_g, cma_l),
    ];
    pairs
        .into_iter()
        .map(|(name, global, local)| Candidate {
            name: name.to_string(),
            params: OptimizeParams {
                seed: 0,
                budget_evaluations: budget,
                global_fraction,
                global,
                local,
            },
        })
        .collect()
}

/// Runs every candidate with every seed on the current rayon pool (each run parallel inside;
/// runs one after another) and reports progress through `on_run(candidate, seed, run)`.
pub fn compare(
    objective: &dyn Objective,
    space: &SearchSpace,
    candidates: &[Candidate],
    seeds: &[u64],
    target: f64,
    warm_start: Option<&[f64]>,
    mut on_run: impl FnMut(&str, &SeedRun),
) -> Result<Vec<CandidateResult>, OptimizeError> {
    let mut out = Vec::new();
    for c in candidates {
        let mut runs = Vec::new();
        for &seed in seeds {
            let params = OptimizeParams {
                seed,
                ..c.params.clone()
            };
            let r = optimize(objective, space, &params, warm_start, RunOptions::default())?;
            let h = &r.checkpoint.history;
            let evaluations_to_target = h
                .iter()
                .find(|row| row.best.value().is_some_and(|v| v >= target))
                .map(|row| row.evaluations);
            let curve = h
                .iter()
                .filter_map(|row| row.best.value().map(|v| [row.evaluations as f64, v]))
                .collect();
            let run = SeedRun {
                seed,
                evaluations_to_target,
                final_best: r.best.evaluation.value(),
                evaluations: r.evaluations,
                curve,
                elapsed_s: r.elapsed_s,
                best_x: r.best.x.clone(),
            };
            on_run(&c.name, &run);
            runs.push(run);
        }
        out.push(CandidateResult {
            name: c.name.clone(),
            runs,
        });
    }
    Ok(out)
}

/// A Markdown table: successes, median and range of evaluations to the target, median final.
pub fn markdown_table(results: &[CandidateResult], target: f64, value_unit: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| candidate | reached {target} {value_unit} | median evaluations to it | fewest | most | median final best [{value_unit}] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in results {
        let reached: Vec<u64> = r
            .runs
            .iter()
            .filter_map(|x| x.evaluations_to_target)
            .collect();
        let fmt_opt = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |v| format!("{v:.d$}"));
        let _ = writeln!(
            s,
            "| {} | {}/{} | {} | {} | {} | {} |",
            r.name,
            r.successes(),
            r.runs.len(),
            fmt_opt(r.median_to_target(), 0),
            reached.iter().min().map_or("-".into(), |v| v.to_string()),
            reached.iter().max().map_or("-".into(), |v| v.to_string()),
            fmt_opt(r.median_final(), 3),
        );
    }
    s
}

/// Two panels: the best value against evaluations for every run (one colour a candidate), and
/// the evaluations each run needed to reach the target (failures drawn at the budget line).
pub fn figure(
    results: &[CandidateResult],
    title: &str,
    value_label: &str,
    target: f64,
    budget: u64,
    y_floor: Option<f64>,
) -> Figure {
    let mut curves = XyPanel::new("best so far", "evaluations", value_label);
    let mut hits = XyPanel::new(
        format!("evaluations to reach {target}"),
        "candidate (index in the table)",
        "evaluations",
    );
    for (i, r) in results.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        for (k, run) in r.runs.iter().enumerate() {
            let pts: Vec<[f64; 2]> = run
                .curve
                .iter()
                .map(|&[e, v]| [e, y_floor.map_or(v, |f| v.max(f))])
                .collect();
            let name = if k == 0 {
                r.name.clone()
            } else {
                String::new()
            };
            curves
                .series
                .push(Series::line(name, pts).with_color(color));
        }
        let pts: Vec<[f64; 2]> = r
            .runs
            .iter()
            .map(|run| {
                [
                    i as f64 + 1.0,
                    run.evaluations_to_target
                        .map_or(budget as f64 * 1.05, |e| e as f64),
                ]
            })
            .collect();
        hits.series
            .push(Series::markers(format!("{}: {}", i + 1, r.name), pts).with_color(color));
    }
    curves.h_lines.push(RefLine::new(target, "target"));
    hits.h_lines
        .push(RefLine::new(budget as f64, "budget (above: not reached)"));
    hits.x_range = Some([0.5, results.len() as f64 + 0.5]);
    Figure::new(title, vec![Panel::Xy(curves), Panel::Xy(hits)])
        .with_columns(2)
        .with_size(1500, 650)
}
