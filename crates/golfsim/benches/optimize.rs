//! A full swing optimisation of the default model (issue 7: "a benchmark of a full optimisation
//! on this machine (2 cores) at the chosen budget: target at most 10 minutes"), on 2 threads:
//!
//! - `optimize_full`: the default settings (`OptimizeParams::default()`: 6000 drives, CMA-ES
//!   sigma 0.3 pop 16 then CMA-ES sigma 0.05 pop 16), seed 3. Ten samples of a run of several
//!   minutes: run it alone on an idle machine (`cargo bench --bench optimize -- optimize_full`).
//! - `optimize_small`: the same settings at a budget of 160 drives (10 generations), which
//!   measures the per-drive cost of the optimiser with its parallel evaluation
//!   (`cargo bench --bench optimize -- optimize_small`); docs/optimizer.md gives its median.
//!
//! Both use `SamplingMode::Flat` (one run per sample).

use criterion::{black_box, criterion_group, criterion_main, Criterion, SamplingMode};
use golfsim::drive::DriveModel;
use golfsim::golfer::SwingTimings;
use golfsim::optimize::{optimize, DriveObjective, OptimizeParams, RunOptions, SearchSpace};
use golfsim::params::Scenario;

fn run(model: &DriveModel, pool: &rayon::ThreadPool, budget: u64) -> f64 {
    let space = SearchSpace::swing();
    let objective = DriveObjective::new(model, &space, SwingTimings::default()).unwrap();
    let params = OptimizeParams {
        seed: 3,
        budget_evaluations: budget,
        ..OptimizeParams::default()
    };
    let r = pool
        .install(|| optimize(&objective, &space, &params, None, RunOptions::default()))
        .unwrap();
    r.best.evaluation.value().unwrap_or(f64::NAN)
}

fn bench(c: &mut Criterion) {
    let model = DriveModel::new(&Scenario::default()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();

    let mut g = c.benchmark_group("optimize_small");
    g.sampling_mode(SamplingMode::Flat).sample_size(10);
    g.bench_function("default_settings_budget_160_2_threads", |b| {
        b.iter(|| black_box(run(&model, &pool, 160)))
    });
    g.finish();

    let full = OptimizeParams::default().budget_evaluations;
    let mut g = c.benchmark_group("optimize_full");
    g.sampling_mode(SamplingMode::Flat).sample_size(10);
    g.bench_function(format!("default_settings_budget_{full}_2_threads"), |b| {
        b.iter(|| black_box(run(&model, &pool, full)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
