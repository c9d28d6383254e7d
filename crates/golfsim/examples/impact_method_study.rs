//! Work and accuracy of the free-body impact's integrators: `impact_method_study [N]` runs,
//! for each method and tolerance pair of the table below (or `CASES="method:rtol:atol ..."`),
//! the four deliveries of the convergence test (centre, toe -20 mm, high +10 mm, oblique) and
//! prints the evaluations (largest and mean), the time per impact (N repeats, default 20), the largest error
//! against Dormand-Prince at rtol 1e-11 (ball speed km/h, spin rpm), and the largest change
//! when both tolerances are halved (the criterion of 04-impact.md: < 0.01 km/h, < 1 rpm).
//! `CLUB=rigid` runs the rigid full club instead, `CLUB=ritz [COUNTS=uABCD]` the flexible one
//! (the cases then set its `flexible_method`, `flexible_rtol`, `flexible_atol`; reference:
//! Dormand-Prince at rtol 1e-9, atol 1e-11); `WIDE=count` replaces the four deliveries by
//! `count` spread over the usable range.

use golfsim::flight::Launch;
use golfsim::impact::{Delivery, ImpactSolverParams};
use golfsim::ode::Method;

#[path = "../tests/common/impact_cases.rs"]
mod impact_cases;

/// The four deliveries of the convergence test, or `WIDE=count` spread ones.
fn deliveries() -> Vec<(&'static str, Delivery)> {
    match std::env::var("WIDE")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
    {
        Some(count) => impact_cases::spread(count)
            .into_iter()
            .map(|d| ("wide", d))
            .collect(),
        None => impact_cases::convergence_set(),
    }
}

/// Launch, right-hand-side evaluations and seconds per impact (the model built each time
/// included: a rough figure; the criterion benchmarks time the impact alone).
fn run(solver: &ImpactSolverParams, d: &Delivery, repeats: usize) -> (Launch, usize, f64) {
    let club = std::env::var("CLUB").unwrap_or_default();
    let counts = ritz_counts();
    let t0 = std::time::Instant::now();
    let mut out = None;
    for _ in 0..repeats.max(1) {
        out = Some(match counts {
            Some(c) => impact_cases::full_club_launch_and_evaluations(
                golfsim::impact::full_club::FullClubShaft::Ritz,
                Some(c),
                solver,
                d,
            ),
            None => impact_cases::launch_and_evaluations(club == "rigid", solver, d),
        });
    }
    let dt = t0.elapsed().as_secs_f64() / repeats.max(1) as f64;
    let (launch, evals) = out.unwrap();
    (launch, evals, dt)
}

/// The Ritz counts with `CLUB=ritz` (`COUNTS`, default the full club's default).
fn ritz_counts() -> Option<golfsim::shaft::RitzCounts> {
    (std::env::var("CLUB").as_deref() == Ok("ritz")).then(|| {
        std::env::var("COUNTS").map_or_else(
            |_| {
                golfsim::impact::ImpactParams::default()
                    .full_club
                    .ritz_coordinates
            },
            |c| golfsim::shaft::RitzCounts::parse(&c).expect("COUNTS=uABCD"),
        )
    })
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let defaults = ImpactSolverParams::default();
    let flexible = ritz_counts().is_some();
    let with = |method: Method, rtol: f64, atol: f64| {
        if flexible {
            ImpactSolverParams {
                flexible_method: method,
                flexible_rtol: rtol,
                flexible_atol: atol,
                ..defaults.clone()
            }
        } else {
            ImpactSolverParams {
                method,
                rtol,
                atol,
                ..defaults.clone()
            }
        }
    };
    let cases: Vec<(Method, f64, f64)> = match std::env::var("CASES") {
        Ok(s) => s
            .split_whitespace()
            .map(|c| {
                let p: Vec<&str> = c.split(':').collect();
                let m = match p[0] {
                    "dp45" => Method::DormandPrince45,
                    "ros34pw2" => Method::Ros34pw2,
                    "exprk4" => Method::ExpRk4,
                    "sdirk4" => Method::Sdirk4,
                    other => panic!("method {other}"),
                };
                (m, p[1].parse().unwrap(), p[2].parse().unwrap())
            })
            .collect(),
        Err(_) => vec![
            (Method::DormandPrince45, 1e-6, 1e-8),
            (Method::ExpRk4, 1e-4, 1e-6),
            (Method::ExpRk4, 5e-5, 1e-6),
            (Method::ExpRk4, 2.5e-5, 5e-7),
        ],
    };
    let reference: Vec<Launch> = deliveries()
        .iter()
        .map(|(_, d)| {
            let (rtol, atol) = if flexible {
                (1e-9, 1e-11)
            } else {
                (1e-11, 1e-13)
            };
            run(&with(Method::DormandPrince45, rtol, atol), d, 1).0
        })
        .collect();
    println!(
        "method rtol atol | evals (max, mean) | us/impact (mean) | err km/h, rpm | halving km/h, rpm"
    );
    for (method, rtol, atol) in cases {
        let (mut ev, mut us, mut err, mut half) = (0usize, 0.0, (0.0f64, 0.0f64), (0.0f64, 0.0f64));
        let mut ev_sum = 0usize;
        let us_total = deliveries().len() as f64;
        for ((name, d), r) in deliveries().iter().zip(&reference) {
            let (a, e, dt) = run(&with(method, rtol, atol), d, repeats);
            let (b, _, _) = run(&with(method, 0.5 * rtol, 0.5 * atol), d, 1);
            if std::env::var("VERBOSE").is_ok() {
                let (ev, es) = impact_cases::differences(&a, r);
                let (hv, hs) = impact_cases::differences(&a, &b);
                println!("  {name}: {e} evaluations, error {ev:.2e} km/h {es:.2e} rpm, halving {hv:.2e} km/h {hs:.2e} rpm");
            }
            ev = ev.max(e);
            ev_sum += e;
            us += dt * 1e6 / us_total;
            let (dv, ds) = impact_cases::differences(&a, r);
            err = (err.0.max(dv), err.1.max(ds));
            let (dv, ds) = impact_cases::differences(&a, &b);
            half = (half.0.max(dv), half.1.max(ds));
        }
        println!(
            "{method:?} {rtol:e} {atol:e} | {ev} ({:.0} mean) | {us:.0} | {:.2e}, {:.2e} | {:.2e}, {:.2e}",
            ev_sum as f64 / us_total,
            err.0,
            err.1,
            half.0,
            half.1
        );
    }
}
