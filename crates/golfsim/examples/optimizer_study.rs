//! The method study of docs/optimizer.md on the drive (default scenario, final pipeline), in two
//! parts so that each stage's candidates are compared on equal terms:
//!
//! 1. global methods alone (GA as in the reference work, CMA-ES, DE) from scratch, one run per
//!    seed, `GLOBAL_BUDGET` drives each: evaluations to reach given carries;
//! 2. local methods alone (a local-only run: `global_fraction` 0 and the start as warm start) (CMA-ES with a small step, MADS, BOBYQA, Nelder-Mead), each started
//!    from the best swing of every CMA-ES run of part 1, `LOCAL_BUDGET` drives each: carry gained
//!    after given numbers of drives, and drives to gain given amounts (the start counts as
//!    reached: a gain is never below 0, as in the two-stage run, which keeps the global best).
//!
//! `cargo run --release --example optimizer_study -- SEEDS GLOBAL_BUDGET LOCAL_BUDGET OUTDIR`
//!
//! Writes OUTDIR/study-drive.{svg,png,md} and OUTDIR/study-drive-curves.csv (best carry after
//! every iteration of every run).

use std::fmt::Write as _;
use std::path::PathBuf;

use golfsim::drive::DriveModel;
use golfsim::golfer::SwingTimings;
use golfsim::optimize::compare::{compare, evaluations_to, Candidate, CandidateResult};
use golfsim::optimize::{DriveObjective, Method, OptimizeParams, SearchSpace};
use golfsim::params::Scenario;
use golfsim::plot::{Figure, Panel, RefLine, Series, XyPanel, PALETTE};

const GLOBAL_TARGETS_M: [f64; 4] = [200.0, 250.0, 280.0, 295.0];
const LOCAL_GAINS_M: [f64; 3] = [1.0, 3.0, 10.0];

fn candidate(name: &str, budget: u64, global_fraction: f64, method: Method) -> Candidate {
    let base = OptimizeParams::default();
    let (global, local) = if global_fraction > 0.0 {
        (method, base.local.clone())
    } else {
        (base.global.clone(), method)
    };
    Candidate {
        name: name.to_string(),
        params: OptimizeParams {
            seed: 0,
            budget_evaluations: budget,
            global_fraction,
            global,
            local,
        },
    }
}

fn fmt_evals(v: Option<u64>) -> String {
    v.map_or("-".to_string(), |e| e.to_string())
}

/// Best value of a curve at or before `evaluations` (None: nothing feasible yet).
fn best_at(curve: &[[f64; 2]], evaluations: f64) -> Option<f64> {
    curve
        .iter()
        .filter(|p| p[0] <= evaluations)
        .map(|p| p[1])
        .reduce(f64::max)
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 4 {
        eprintln!("usage: optimizer_study SEEDS GLOBAL_BUDGET LOCAL_BUDGET OUTDIR");
        std::process::exit(2);
    }
    let seeds: Vec<u64> = (1..=a[0].parse::<u64>().expect("SEEDS")).collect();
    let g_budget: u64 = a[1].parse().expect("GLOBAL_BUDGET");
    let l_budget: u64 = a[2].parse().expect("LOCAL_BUDGET");
    let out = PathBuf::from(&a[3]);
    std::fs::create_dir_all(&out).expect("OUTDIR");

    let scenario = Scenario::default();
    let model = DriveModel::new(&scenario).expect("default drive model");
    let space = SearchSpace::swing();
    let objective = DriveObjective::new(&model, &space, SwingTimings::default()).expect("space");
    let started = std::time::Instant::now();
    let report = |name: &str, run: &golfsim::optimize::compare::SeedRun| {
        eprintln!(
            "{name} seed {}: final {:?}, {} evaluations, {:.1} s (total {:.0} s)",
            run.seed,
            run.final_best,
            run.evaluations,
            run.elapsed_s,
            started.elapsed().as_secs_f64()
        );
    };

    // Part 1: global methods alone.
    let globals = vec![
        candidate(
            "GA pop 40 (reference)",
            g_budget,
            1.0,
            Method::Ga { population: 40 },
        ),
        candidate(
            "CMA-ES sigma 0.3 pop 16 (default)",
            g_budget,
            1.0,
            Method::CmaEs {
                sigma: 0.3,
                population: 16,
            },
        ),
        candidate("DE pop 40", g_budget, 1.0, Method::De { population: 40 }),
    ];
    let global_results = compare(
        &objective,
        &space,
        &globals,
        &seeds,
        GLOBAL_TARGETS_M[0],
        None,
        report,
    )
    .expect("global comparison");

    // Part 2: local methods from the best swing of each CMA-ES run.
    let cma = &global_results[1];
    let starts: Vec<(u64, Vec<f64>, f64)> = cma
        .runs
        .iter()
        .map(|r| {
            let carry = r.final_best.expect("a feasible CMA-ES best");
            (r.seed, r.best_x.clone(), carry)
        })
        .collect();
    let locals = vec![
        candidate(
            "CMA-ES sigma 0.05 pop 16 (default)",
            l_budget,
            0.0,
            Method::CmaEs {
                sigma: 0.05,
                population: 16,
            },
        ),
        candidate(
            "MADS poll 0.05",
            l_budget,
            0.0,
            Method::Mads {
                initial_poll: 0.05,
                minimum_poll: 1e-6,
            },
        ),
        candidate(
            "BOBYQA radius 0.05",
            l_budget,
            0.0,
            Method::Bobyqa {
                initial_radius: 0.05,
                final_radius: 1e-6,
            },
        ),
        candidate(
            "Nelder-Mead step 0.05",
            l_budget,
            0.0,
            Method::NelderMead { initial_step: 0.05 },
        ),
    ];
    let mut local_results: Vec<CandidateResult> = locals
        .iter()
        .map(|c| CandidateResult {
            name: c.name.clone(),
            runs: Vec::new(),
        })
        .collect();
    for (seed, x, _carry) in &starts {
        let r = compare(
            &objective,
            &space,
            &locals,
            &[*seed],
            f64::INFINITY,
            Some(x),
            report,
        )
        .expect("local comparison");
        for (acc, res) in local_results.iter_mut().zip(r) {
            acc.runs.extend(res.runs);
        }
    }
    let total_s = started.elapsed().as_secs_f64();

    // Tables.
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Part 1, global methods alone, {g_budget} drives, seeds {seeds:?}: drives to reach a carry (one value per seed; `-`: not reached)\n"
    );
    let _ = write!(md, "| method |");
    for t in GLOBAL_TARGETS_M {
        let _ = write!(md, " {t} m |");
    }
    let _ = writeln!(md, " best carry [m] | wall time [s] |");
    let _ = writeln!(md, "|---|{}---|---|", "---|".repeat(GLOBAL_TARGETS_M.len()));
    for r in &global_results {
        let _ = write!(md, "| {} |", r.name);
        for t in GLOBAL_TARGETS_M {
            let v: Vec<String> = r
                .runs
                .iter()
                .map(|run| fmt_evals(evaluations_to(&run.curve, t)))
                .collect();
            let _ = write!(md, " {} |", v.join(", "));
        }
        let f: Vec<String> = r
            .runs
            .iter()
            .map(|run| run.final_best.map_or("-".into(), |v| format!("{v:.2}")))
            .collect();
        let w: Vec<String> = r
            .runs
            .iter()
            .map(|run| format!("{:.0}", run.elapsed_s))
            .collect();
        let _ = writeln!(md, " {} | {} |", f.join(", "), w.join(", "));
    }
    let _ = writeln!(
        md,
        "\nPart 2, local methods alone from the best swing of each CMA-ES run (start carries {}), {l_budget} drives: carry gained after N drives, and drives to gain G (one value per start)\n",
        starts
            .iter()
            .map(|s| format!("{:.2} m", s.2))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let checkpoints = [100.0, 250.0, l_budget as f64];
    let _ = write!(md, "| method |");
    for n in checkpoints {
        let _ = write!(md, " gain after {n} [m] |");
    }
    for g in LOCAL_GAINS_M {
        let _ = write!(md, " drives to +{g} m |");
    }
    let _ = writeln!(md, " drives used | wall time [s] |");
    let _ = writeln!(
        md,
        "|---|{}---|---|",
        "---|".repeat(checkpoints.len() + LOCAL_GAINS_M.len())
    );
    for r in &local_results {
        let _ = write!(md, "| {} |", r.name);
        for n in checkpoints {
            let v: Vec<String> = r
                .runs
                .iter()
                .zip(&starts)
                .map(|(run, s)| {
                    best_at(&run.curve, n)
                        .map_or("-".into(), |b| format!("{:.2}", (b - s.2).max(0.0)))
                })
                .collect();
            let _ = write!(md, " {} |", v.join(", "));
        }
        for g in LOCAL_GAINS_M {
            let v: Vec<String> = r
                .runs
                .iter()
                .zip(&starts)
                .map(|(run, s)| fmt_evals(evaluations_to(&run.curve, s.2 + g)))
                .collect();
            let _ = write!(md, " {} |", v.join(", "));
        }
        let e: Vec<String> = r
            .runs
            .iter()
            .map(|run| run.evaluations.to_string())
            .collect();
        let w: Vec<String> = r
            .runs
            .iter()
            .map(|run| format!("{:.0}", run.elapsed_s))
            .collect();
        let _ = writeln!(md, " {} | {} |", e.join(", "), w.join(", "));
    }
    let _ = writeln!(md, "\nTotal wall time {total_s:.0} s.");
    println!("{md}");
    std::fs::write(out.join("study-drive.md"), &md).expect("md");

    // Curves.
    let mut csv = String::from("part,method,seed,evaluations,best_carry_m\n");
    for (part, results) in [("global", &global_results), ("local", &local_results)] {
        for r in results {
            for run in &r.runs {
                for [e, v] in &run.curve {
                    let _ = writeln!(csv, "{part},{},{},{e},{v}", r.name, run.seed);
                }
            }
        }
    }
    std::fs::write(out.join("study-drive-curves.csv"), csv).expect("csv");

    // Figure: best carry against drives (global), carry gained against drives (local).
    let mut g = XyPanel::new(
        format!("global methods alone, {} seeds", seeds.len()),
        "drives",
        "best carry [m]",
    );
    for (i, r) in global_results.iter().enumerate() {
        for (k, run) in r.runs.iter().enumerate() {
            let pts: Vec<[f64; 2]> = run.curve.iter().map(|&[e, v]| [e, v.max(150.0)]).collect();
            let name = if k == 0 {
                r.name.clone()
            } else {
                String::new()
            };
            g.series
                .push(Series::line(name, pts).with_color(PALETTE[i % PALETTE.len()]));
        }
    }
    for t in GLOBAL_TARGETS_M {
        g.h_lines.push(RefLine::new(t, format!("{t} m")));
    }
    let mut l = XyPanel::new(
        "local methods alone, from each CMA-ES run's best",
        "drives",
        "carry gained over the start [m]",
    );
    for (i, r) in local_results.iter().enumerate() {
        for (k, (run, s)) in r.runs.iter().zip(&starts).enumerate() {
            let pts: Vec<[f64; 2]> = run
                .curve
                .iter()
                .map(|&[e, v]| [e, (v - s.2).max(0.0)])
                .collect();
            let name = if k == 0 {
                r.name.clone()
            } else {
                String::new()
            };
            l.series
                .push(Series::line(name, pts).with_color(PALETTE[i % PALETTE.len()]));
        }
    }
    let fig = Figure::new(
        format!(
            "optimiser study on the drive (attached strike): {} seeds, {g_budget} + {l_budget} drives",
            seeds.len()
        ),
        vec![Panel::Xy(g), Panel::Xy(l)],
    )
    .with_columns(2)
    .with_size(1500, 650);
    fig.save(&out.join("study-drive.svg")).expect("svg");
    fig.save(&out.join("study-drive.png")).expect("png");
}
