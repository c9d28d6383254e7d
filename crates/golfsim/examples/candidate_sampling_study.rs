//! How many uniform candidate samples the ball placement needs (06: the best carry converged
//! to 0.1 yd): swings around the stored best swing (Gaussian perturbations in the optimiser's
//! unit box, several spreads, seeded), each feasible one evaluated with 3, 4, 5 and 6 samples
//! (refinement tolerance 2e-5 s, the default) and with a fine reference (24 samples, 2e-6 s).
//! Prints the error against the reference, the strikes used and where the best instant lies.
//!
//! `SWINGS=120 cargo run --release --example candidate_sampling_study`
use golfsim::drive::{DriveModel, DriveOutcome};
use golfsim::golfer::timing::{N_TIMINGS, TIMING_LOWER, TIMING_UPPER};
use golfsim::golfer::SwingTimings;
use golfsim::params::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const M_PER_YD: f64 = 0.9144;
const SAMPLES: [usize; 4] = [3, 4, 5, 6];

fn model(samples: usize, tol: f64) -> DriveModel {
    let mut s = Scenario::default();
    s.drive.candidate_samples = samples;
    s.drive.candidate_time_tolerance_s = tol;
    DriveModel::new(&s).expect("model")
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen::<f64>().max(1e-300);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn main() {
    let wanted: usize = std::env::var("SWINGS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120);
    let stored = Scenario::load(std::path::Path::new("models/best_swing.toml"))
        .expect("models/best_swing.toml (run from the repository root)")
        .swing
        .timings
        .expect("stored timings");
    let x0 = stored.to_vector();
    let fine = model(24, 2e-6);
    let coarse: Vec<DriveModel> = SAMPLES.iter().map(|&n| model(n, 2e-5)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // errors[k] for SAMPLES[k]: (max |error| yd, count > 0.1 yd, strikes)
    let mut max_err = [0.0f64; SAMPLES.len()];
    let mut over = [0usize; SAMPLES.len()];
    let mut strikes = [0usize; SAMPLES.len()];
    let (mut at_end, mut interior, mut tried, mut feasible) = (0, 0, 0, 0);
    let mut fine_strikes = 0;
    for &sigma in &[0.02, 0.05, 0.1] {
        let mut found = 0;
        while found < wanted / 3 && tried < 100 * wanted {
            tried += 1;
            let mut x = [0.0; N_TIMINGS];
            for i in 0..N_TIMINGS {
                let span = TIMING_UPPER[i] - TIMING_LOWER[i];
                let u =
                    ((x0[i] - TIMING_LOWER[i]) / span + sigma * gauss(&mut rng)).clamp(0.0, 1.0);
                x[i] = TIMING_LOWER[i] + u * span;
            }
            let t = SwingTimings::from_vector(&x);
            let Ok(reference): Result<DriveOutcome, _> = fine.evaluate(&t) else {
                continue;
            };
            found += 1;
            feasible += 1;
            fine_strikes += reference.candidates.len();
            let ends = reference.feasible_intervals.iter().any(|&(a, b)| {
                (reference.impact_time_s - a).abs() < 1e-5
                    || (b - reference.impact_time_s).abs() < 1e-5
            });
            if ends {
                at_end += 1;
            } else {
                interior += 1;
            }
            let mut line = format!(
                "sigma {sigma}: fine {:.4} m ({} strikes, {})",
                reference.flight.carry_m,
                reference.candidates.len(),
                if ends { "end" } else { "interior" }
            );
            for (k, m) in coarse.iter().enumerate() {
                let o = m.evaluate(&t).expect("feasible with the fine sampling");
                let e = (o.flight.carry_m - reference.flight.carry_m) / M_PER_YD;
                max_err[k] = max_err[k].max(e.abs());
                if e.abs() > 0.1 {
                    over[k] += 1;
                }
                strikes[k] += o.candidates.len();
                line += &format!("; n={} {:+.4} yd ({})", SAMPLES[k], e, o.candidates.len());
            }
            println!("{line}");
        }
    }
    println!(
        "{feasible} feasible swings of {tried} tried; best instant at an interval end {at_end}, interior {interior}; fine: {:.1} strikes a drive",
        fine_strikes as f64 / feasible as f64
    );
    for (k, &n) in SAMPLES.iter().enumerate() {
        println!(
            "samples {n}: max |carry - fine| {:.4} yd, {} of {feasible} beyond 0.1 yd, {:.2} strikes a drive",
            max_err[k],
            over[k],
            strikes[k] as f64 / feasible as f64
        );
    }
}
