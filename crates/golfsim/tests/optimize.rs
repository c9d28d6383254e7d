//! The optimiser on shifted standard test functions in 13-dimensional boxes: it finds the known
//! optimum; the same seed gives identical runs on 1 and 2 threads; stopping and resuming from a
//! checkpoint ends exactly where an uninterrupted run ends.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use golfsim::optimize::testfns::{Kind, TestFunction};
use golfsim::optimize::{
    optimize, resume, Checkpoint, Evaluation, Method, OptimizeParams, OptimizeResult, RunOptions,
    StopReason,
};

const N: usize = 13;

fn run(t: &TestFunction, params: &OptimizeParams, threads: usize) -> OptimizeResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| optimize(t, &t.space(), params, None, RunOptions::default()).unwrap())
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn params(budget: u64) -> OptimizeParams {
    OptimizeParams {
        seed: 7,
        budget_evaluations: budget,
        ..OptimizeParams::default()
    }
}

fn check_found(kind: Kind, p: &OptimizeParams, f_tol: f64, x_tol: f64) {
    let t = TestFunction::new(kind, N);
    let r = run(&t, p, 2);
    let f = -r.best.evaluation.value().expect("feasible best");
    let d = distance(&r.best.x, &t.optimum());
    eprintln!(
        "{kind:?}: f = {f:.3e}, |x - x*| = {d:.3e}, {} evaluations, {:?}",
        r.evaluations, r.stop
    );
    assert!(
        f - t.optimum_f() < f_tol && d < x_tol,
        "{kind:?}: f - f* = {:.3e} (tol {f_tol:e}), |x - x*| = {d:.3e} (tol {x_tol:e})",
        f - t.optimum_f()
    );
}

#[test]
fn finds_the_shifted_sphere_minimum_to_1e_4_in_x() {
    check_found(Kind::Sphere, &params(4000), 1e-8, 1e-4);
}

#[test]
fn finds_the_shifted_rosenbrock_minimum_to_1e_2_in_x() {
    check_found(Kind::Rosenbrock, &params(30_000), 1e-4, 1e-2);
}

#[test]
fn finds_the_shifted_ackley_global_minimum_to_1e_3_in_x() {
    check_found(Kind::Ackley, &params(8000), 1e-2, 1e-3);
}

#[test]
fn finds_the_constrained_sphere_optimum_on_the_feasibility_boundary() {
    check_found(Kind::ConstrainedSphere, &params(8000), 1e-4, 1e-2);
}

fn assert_identical(a: &OptimizeResult, b: &OptimizeResult) {
    assert_eq!(a.best, b.best, "best point");
    assert_eq!(a.evaluations, b.evaluations, "evaluations");
    assert_eq!(a.checkpoint.history, b.checkpoint.history, "history");
    assert_eq!(a.checkpoint.points, b.checkpoint.points, "points");
}

#[test]
fn the_same_seed_gives_identical_runs_on_one_and_two_threads() {
    let t = TestFunction::new(Kind::Ackley, N);
    for (global, local) in [
        (
            Method::CmaEs {
                sigma: 0.3,
                population: 16,
            },
            Method::Bobyqa {
                initial_radius: 0.05,
                final_radius: 1e-6,
            },
        ),
        (
            Method::De { population: 30 },
            Method::Mads {
                initial_poll: 0.05,
                minimum_poll: 1e-6,
            },
        ),
    ] {
        let p = OptimizeParams {
            global,
            local,
            budget_evaluations: 1500,
            ..params(0)
        };
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let go = |n| {
            pool(n).install(|| {
                optimize(
                    &t,
                    &t.space(),
                    &p,
                    None,
                    RunOptions {
                        record_points: true,
                        ..RunOptions::default()
                    },
                )
                .unwrap()
            })
        };
        let (one, two) = (go(1), go(2));
        assert!(one.evaluations > 200, "{} evaluations", one.evaluations);
        assert_identical(&one, &two);
        let other = pool(2).install(|| {
            optimize(
                &t,
                &t.space(),
                &OptimizeParams {
                    seed: 8,
                    ..p.clone()
                },
                None,
                RunOptions::default(),
            )
            .unwrap()
        });
        assert_ne!(other.best.x, one.best.x, "another seed, another run");
    }
}

#[test]
fn stopping_and_resuming_from_a_checkpoint_ends_where_an_uninterrupted_run_ends() {
    let t = TestFunction::new(Kind::Rosenbrock, N);
    let dir = std::env::temp_dir().join(format!("golfsim-opt-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("checkpoint.json");
    for (global, local) in [
        (
            Method::CmaEs {
                sigma: 0.3,
                population: 16,
            },
            Method::CmaEs {
                sigma: 0.05,
                population: 16,
            },
        ),
        (
            Method::Ga { population: 30 },
            Method::Bobyqa {
                initial_radius: 0.05,
                final_radius: 1e-8,
            },
        ),
        (
            Method::De { population: 30 },
            Method::NelderMead { initial_step: 0.05 },
        ),
    ] {
        let p = OptimizeParams {
            global,
            local,
            budget_evaluations: 2000,
            global_fraction: 0.5,
            ..params(0)
        };
        let options = || RunOptions {
            record_points: true,
            ..RunOptions::default()
        };
        let whole = optimize(&t, &t.space(), &p, None, options()).unwrap();

        // Interrupt twice: once in the global stage, once in the local one.
        let mut last: Option<OptimizeResult> = None;
        for (pieces, stop_at) in [400_u64, 1400, u64::MAX].into_iter().enumerate() {
            let flag = Arc::new(AtomicBool::new(false));
            let f2 = flag.clone();
            let mut cb = move |pr: &golfsim::optimize::Progress| {
                if pr.evaluations >= stop_at {
                    f2.store(true, Ordering::SeqCst);
                }
            };
            let opts = RunOptions {
                interrupt: Some(flag),
                progress: Some(&mut cb),
                record_points: true,
                checkpoint_path: Some(&path),
                checkpoint_every: 0,
            };
            let r = match pieces {
                0 => optimize(&t, &t.space(), &p, None, opts).unwrap(),
                _ => resume(&t, Checkpoint::load(&path).unwrap(), opts).unwrap(),
            };
            if stop_at != u64::MAX {
                assert_eq!(r.stop, StopReason::Interrupted, "{}", p.global.name_of());
            }
            last = Some(r);
        }
        let last = last.unwrap();
        assert_ne!(last.stop, StopReason::Interrupted);
        assert_identical(&whole, &last);
        assert!(matches!(last.best.evaluation, Evaluation::Feasible { .. }));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

trait NameOf {
    fn name_of(&self) -> &'static str;
}
impl NameOf for Method {
    fn name_of(&self) -> &'static str {
        use golfsim::optimize::Optimizer;
        self.name()
    }
}

#[test]
fn a_local_only_run_starts_from_the_warm_start() {
    // global_fraction 0: the local stage begins at the warm start (not the box centre), as the
    // local-method study of docs/optimizer.md needs.
    let t = TestFunction::new(Kind::Sphere, N);
    let start: Vec<f64> = t.optimum().iter().map(|v| v + 0.5).collect();
    let p = OptimizeParams {
        seed: 3,
        budget_evaluations: 300,
        global_fraction: 0.0,
        local: Method::NelderMead { initial_step: 0.05 },
        ..OptimizeParams::default()
    };
    let options = RunOptions {
        record_points: true,
        ..RunOptions::default()
    };
    let r = optimize(&t, &t.space(), &p, Some(&start), options).unwrap();
    let points = r.checkpoint.points.as_ref().expect("points recorded");
    let nearest = points
        .iter()
        .map(|q| distance(&q.x, &start))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 1e-9,
        "the warm start itself is evaluated (nearest point {nearest:.3e} from it, tol 1e-9)"
    );
    let f_start = t.f(&start);
    let f_best = -r.best.evaluation.value().expect("feasible");
    assert!(
        f_best < 0.5 * f_start,
        "300 Nelder-Mead steps from the start improve it: f {f_best:.3e} vs start {f_start:.3e}"
    );
    assert!(
        r.checkpoint.history.iter().all(|h| h.stage == 1),
        "no global stage ran"
    );
}
