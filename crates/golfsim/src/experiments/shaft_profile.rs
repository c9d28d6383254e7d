//! E4: the shaft's bending-stiffness profile searched with the swing (07-experiments.md):
//! five equally spaced stiffness points (butt, three interior, tip), each a factor in
//! [0.5, 2] of the original `EI` there, a monotone cubic spline through them, a cubic
//! least-squares polynomial fitted to the spline (sampled at 41 points) for the beam model,
//! checked positive at 201 points (a non-positive profile is infeasible); density, area and
//! `GJ` unchanged. One joint search over the thirteen swing variables and the five points,
//! warm started from the default swing and the original profile (factors 1). The nested
//! form of the reference work is the option [`Form::Nested`]: the outer search is over the
//! swing only and every swing's carry is the best of an inner search over the five points
//! (CMA-ES, `inner_budget` drives, from factors 1), so a run costs about `budget x
//! inner_budget` drives.
//!
//! Outputs: `profile.csv` and figure (original, optimal, bounds), `comparison.csv`
//! (optimised minus default: delivery and launch), `results.json`.

use serde_json::{json, Value};

use super::{
    drive_column_names, drive_columns, polyfit, polyval, scenario_swing, was_interrupted,
    ExperimentError, Runner, Status,
};
use crate::drive::DriveModel;
use crate::golfer::timing::{SwingTimings, N_TIMINGS};
use crate::optimize::{
    optimize, Evaluation, Method, Objective, OptimizeParams, RunOptions, SearchSpace,
};
use crate::params::Scenario;
use crate::plot::{Figure, Panel, Series};
use crate::shaft::profile::{Interpolation, Profile, SplineProfile};

/// Names of the five stiffness factors.
pub const POINT_NAMES: [&str; 5] = [
    "ei_factor_butt",
    "ei_factor_1",
    "ei_factor_2",
    "ei_factor_3",
    "ei_factor_tip",
];

/// The scenario's shaft with the five factors applied (the fitted cubic), or why not.
pub fn with_factors(base: &Scenario, factors: &[f64]) -> Result<(Scenario, Vec<f64>), String> {
    let shaft = &base.club.shaft;
    let l = shaft.length_m;
    let ei0 = shaft.bending_stiffness_nm2.compile();
    let xs: Vec<f64> = (0..5).map(|i| l * i as f64 / 4.0).collect();
    let values: Vec<f64> = xs
        .iter()
        .zip(factors)
        .map(|(x, f)| f * ei0.eval(*x))
        .collect();
    let spline = Profile::Spline(SplineProfile {
        x_m: xs,
        values,
        interpolation: Interpolation::Monotone,
    })
    .compile();
    let sx: Vec<f64> = (0..=40).map(|k| l * k as f64 / 40.0).collect();
    let sy: Vec<f64> = sx.iter().map(|x| spline.eval(*x)).collect();
    let c = polyfit(&sx, &sy, 3).ok_or("the cubic fit failed")?;
    let min = (0..=200)
        .map(|k| polyval(&c, l * k as f64 / 200.0))
        .fold(f64::INFINITY, f64::min);
    if min.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(format!(
            "the fitted EI is not positive everywhere (minimum {min:.3} N m^2)"
        ));
    }
    let mut s = base.clone();
    s.club.shaft.bending_stiffness_nm2 = Profile::Polynomial(c.clone());
    s.validate().map_err(|e| e.to_string())?;
    Ok((s, c))
}

/// Carry of the drive with the swing and the five factors of a point.
pub struct ProfileObjective<'s> {
    base: &'s Scenario,
    space: SearchSpace,
    timings: SwingTimings,
}

impl ProfileObjective<'_> {
    fn split(&self, x: &[f64]) -> (SwingTimings, Vec<f64>) {
        let mut t = self.timings.to_vector();
        t.copy_from_slice(&x[..N_TIMINGS]);
        let timings = SwingTimings::from_vector(&t);
        (timings, x[N_TIMINGS..].to_vec())
    }
}

impl Objective for ProfileObjective<'_> {
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        debug_assert_eq!(x.len(), self.space.len());
        let (timings, factors) = self.split(x);
        FactorObjective {
            base: self.base,
            timings,
        }
        .evaluate(&factors)
    }
}

/// Carry of the drive of a fixed swing with the five factors of a point.
struct FactorObjective<'s> {
    base: &'s Scenario,
    timings: SwingTimings,
}

impl Objective for FactorObjective<'_> {
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let Ok((scenario, _)) = with_factors(self.base, x) else {
            return Evaluation::Infeasible { violation: 7.0 };
        };
        let Ok(model) = DriveModel::new(&scenario) else {
            return Evaluation::Infeasible { violation: 7.0 };
        };
        match model.evaluate(&self.timings) {
            Ok(o) if o.flight.carry_m.is_finite() => Evaluation::Feasible {
                value: o.flight.carry_m.max(0.0),
            },
            Ok(_) => Evaluation::Infeasible { violation: 0.5 },
            Err(d) => Evaluation::Infeasible {
                violation: d.distance_from_feasible(),
            },
        }
    }
}

/// The joint search (one search over swing and profile, the default) or the reference
/// work's nested one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// One search over the thirteen swing variables and the five points.
    Joint,
    /// An outer search over the swing; for every swing an inner CMA-ES search over the five
    /// points with this many drives, from factors 1.
    Nested {
        /// Drives of each inner search.
        inner_budget: u64,
    },
}

impl Form {
    /// The search's name in the checkpoint and the results.
    fn label(self) -> &'static str {
        match self {
            Form::Joint => "joint",
            Form::Nested { .. } => "nested",
        }
    }

    /// The inner search's budget (0 for the joint form).
    fn inner_budget(self) -> u64 {
        match self {
            Form::Joint => 0,
            Form::Nested { inner_budget } => inner_budget,
        }
    }
}

/// The nested form's outer objective: a swing's carry with its best profile.
struct NestedObjective<'s> {
    base: &'s Scenario,
    inner: OptimizeParams,
    /// Drives spent by the inner searches.
    drives: std::sync::atomic::AtomicU64,
}

impl NestedObjective<'_> {
    /// The inner search for `timings`: the best factors and their evaluation.
    fn best_profile(&self, timings: SwingTimings) -> Option<(Vec<f64>, Evaluation)> {
        let objective = FactorObjective {
            base: self.base,
            timings,
        };
        let mut space = SearchSpace {
            variables: Vec::new(),
        };
        for n in POINT_NAMES {
            space = space.add(n, 0.5, 2.0).ok()?;
        }
        let r = optimize(
            &objective,
            &space,
            &self.inner,
            Some(&[1.0; 5]),
            RunOptions::default(),
        )
        .ok()?;
        self.drives
            .fetch_add(r.evaluations, std::sync::atomic::Ordering::Relaxed);
        Some((r.best.x.clone(), r.best.evaluation))
    }
}

impl Objective for NestedObjective<'_> {
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let mut t = [0.0; N_TIMINGS];
        t.copy_from_slice(&x[..N_TIMINGS]);
        self.best_profile(SwingTimings::from_vector(&t))
            .map_or(Evaluation::Infeasible { violation: 7.0 }, |(_, e)| e)
    }
}

/// The inner search's settings: local CMA-ES (sigma 0.1 of the unit box, population 8) from
/// factors 1, seeded from the outer seed.
fn inner_params(seed: u64, budget: u64) -> OptimizeParams {
    OptimizeParams {
        seed,
        budget_evaluations: budget,
        global_fraction: 0.0,
        local: Method::CmaEs {
            sigma: 0.1,
            population: 8,
        },
        ..OptimizeParams::default()
    }
}

/// Runs E4 in its default, joint form.
pub fn run(runner: &Runner) -> Result<(Status, Value), ExperimentError> {
    run_form(runner, Form::Joint)
}

/// Runs E4 in the given form.
pub fn run_form(runner: &Runner, form: Form) -> Result<(Status, Value), ExperimentError> {
    let base = &runner.scenario;
    let timings0 = scenario_swing(base);
    let mut space = SearchSpace::swing();
    if form == Form::Joint {
        for n in POINT_NAMES {
            space = space.add(n, 0.5, 2.0)?;
        }
    }
    let joint = ProfileObjective {
        base,
        space: space.clone(),
        timings: timings0,
    };
    let nested = NestedObjective {
        base,
        inner: inner_params(runner.optimize_params().seed, form.inner_budget()),
        drives: Default::default(),
    };
    let objective: &dyn Objective = match form {
        Form::Joint => &joint,
        Form::Nested { .. } => &nested,
    };
    let mut warm = space.full_from_timings(&timings0);
    for w in warm.iter_mut().skip(N_TIMINGS) {
        *w = 1.0;
    }
    // With the rigid club in the golfer (the default `drive.shaft`) EI does not enter the
    // drive: the search is then over the swing only, and the results say so.
    let golfer_shaft = serde_json::to_value(base.drive.shaft).unwrap_or(Value::Null);
    let ei_enters_drive = base.drive.shaft != crate::impact::full_club::FullClubShaft::Rigid;
    runner.set("drive_shaft", golfer_shaft.clone());
    runner.set("points", json!(POINT_NAMES));
    runner.set("bounds", json!([0.5, 2.0]));
    let form_json = match form {
        Form::Joint => json!({"form": "joint"}),
        Form::Nested { inner_budget } => json!({
            "form": "nested",
            "inner_budget": inner_budget,
            "inner": serde_json::to_value(&nested.inner).unwrap_or(Value::Null),
        }),
    };
    runner.set("search", form_json.clone());
    runner.set(
        "optimize",
        serde_json::to_value(runner.optimize_params()).unwrap_or(Value::Null),
    );
    let plan = json!({"budget": runner.optimize_params().budget_evaluations, "search": form_json});
    let mut ck = match runner.load_checkpoint(&plan)? {
        Some(c) => c,
        None => runner.new_checkpoint(plan),
    };
    let label = form.label();
    let resume_it = ck.current.as_deref() == Some(label);
    ck.current = Some(label.into());
    runner.save_checkpoint(&ck)?;
    runner.reporter.stage(
        match form {
            Form::Joint => "E4 joint search (swing + five stiffness points)",
            Form::Nested { .. } => "E4 nested search (swing; five stiffness points per swing)",
        },
        1,
    );
    let r = runner.optimise(label, objective, &space, Some(&warm), resume_it)?;
    if was_interrupted(&r) {
        return Ok((Status::Interrupted, json!({"evaluations": r.evaluations})));
    }
    ck.current = None;
    runner.save_checkpoint(&ck)?;
    runner.reporter.advance(1);

    let (timings, factors) = match form {
        Form::Joint => joint.split(&r.best.x),
        Form::Nested { .. } => {
            // The inner search again for the best swing (deterministic: the same factors).
            let (timings, _) = joint.split(&r.best.x);
            let (factors, _) = nested.best_profile(timings).ok_or_else(|| {
                ExperimentError::Simulation("the inner search of the best swing failed".into())
            })?;
            (timings, factors)
        }
    };
    // The default (original shaft, default swing) and the optimum.
    let (best_scenario, coeffs) =
        with_factors(base, &factors).map_err(ExperimentError::Simulation)?;
    let default = DriveModel::new(base)?.evaluate(&timings0);
    let optimum = DriveModel::new(&best_scenario)?.evaluate(&timings);
    // The stiffness alone: the default swing with the profile at the bounds.
    let carry_at = |f: f64| -> f64 {
        with_factors(base, &[f; 5])
            .ok()
            .and_then(|(s, _)| DriveModel::new(&s).ok())
            .and_then(|m| m.evaluate(&timings0).ok())
            .map_or(f64::NAN, |o| o.flight.carry_m)
    };
    let sensitivity = json!({"carry_m_ei_x0_5": carry_at(0.5), "carry_m_ei_x1": carry_at(1.0), "carry_m_ei_x2": carry_at(2.0)});

    let names = drive_column_names();
    let cols = |o: &Result<crate::drive::DriveOutcome, crate::drive::Discard>| -> Vec<f64> {
        o.as_ref().map_or(vec![f64::NAN; names.len()], |o| {
            drive_columns(o).into_iter().map(|c| c.1).collect()
        })
    };
    let (a, b) = (cols(&default), cols(&optimum));
    let rows: Vec<(String, Vec<f64>)> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.to_string(), vec![a[i], b[i], b[i] - a[i]]))
        .collect();
    runner.write_labelled_csv(
        "comparison.csv",
        &[
            "quantity",
            "default",
            "optimised",
            "optimised_minus_default",
        ],
        &rows,
    )?;

    let l = base.club.shaft.length_m;
    let ei0 = base.club.shaft.bending_stiffness_nm2.compile();
    let xs: Vec<f64> = (0..=50).map(|k| l * k as f64 / 50.0).collect();
    let prow: Vec<Vec<f64>> = xs
        .iter()
        .map(|&x| {
            vec![
                x,
                ei0.eval(x),
                polyval(&coeffs, x),
                0.5 * ei0.eval(x),
                2.0 * ei0.eval(x),
            ]
        })
        .collect();
    runner.write_csv(
        "profile.csv",
        &[
            "x_from_butt_m",
            "ei_original_nm2",
            "ei_optimal_nm2",
            "ei_lower_bound_nm2",
            "ei_upper_bound_nm2",
        ],
        &prow,
    )?;
    let pts: Vec<[f64; 2]> = (0..5)
        .map(|i| {
            let x = l * i as f64 / 4.0;
            [x, factors[i] * ei0.eval(x)]
        })
        .collect();
    let line = |i: usize| -> Vec<[f64; 2]> { prow.iter().map(|r| [r[0], r[i]]).collect() };
    runner.save_figure(
        "profile",
        &Figure::new(
            "E4 bending stiffness profile",
            vec![Panel::xy(
                "optimal against original (bounds 50 % and 200 %)",
                "distance from the butt [m]",
                "EI [N m^2]",
                vec![
                    Series::line("original", line(1)),
                    Series::line("optimal (cubic fit)", line(2)),
                    Series::line("50 %", line(3)),
                    Series::line("200 %", line(4)),
                    Series::markers("optimal points", pts),
                ],
            )],
        ),
    )?;
    let summary = json!({
        "factors": factors,
        "ei_polynomial_nm2": coeffs,
        "default_carry_m": a[names.iter().position(|n| *n == "carry_m").unwrap_or(0)],
        "optimised_carry_m": b[names.iter().position(|n| *n == "carry_m").unwrap_or(0)],
        "evaluations": r.evaluations,
        "drives_this_session": match form {
            Form::Joint => r.evaluations,
            Form::Nested { .. } => nested.drives.load(std::sync::atomic::Ordering::Relaxed),
        },
        "search": form_json,
        "stiffness_sensitivity_default_swing": sensitivity,
        "drive_shaft": golfer_shaft,
        "ei_enters_drive": ei_enters_drive,
        "note": if ei_enters_drive {
            Value::Null
        } else {
            json!("drive.shaft is rigid: the golfer swings a rigid club, EI does not enter the drive and the profile found is arbitrary (docs/experiments/shaft-profile.md)")
        },
        "timings": super::timings_json(&timings),
    });
    runner.write_json("results.json", &summary)?;
    Ok((Status::Complete, summary))
}
