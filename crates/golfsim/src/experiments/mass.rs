//! E3: optimal clubhead mass (07-experiments.md). The head mass runs from 100 to 280 g in
//! 10 g steps (inertia scaled with mass); the swing is re-optimised for every mass, warm
//! started from the neighbouring mass, outwards from the default solution at 200 g (which
//! is the scenario's swing, not re-optimised): 190 and 210 g start from it, 180 from 190,
//! and so on. Quick: 190, 200, 210 g.
//!
//! Reported: clubhead speed and carry against mass with quadratic least-squares fits (the
//! carry fit's vertex is the best mass if it lies inside the range), the smash factor and the
//! head's linear momentum at impact against mass, and the normal impulse of an idealised
//! one-dimensional free-body impact ([`normal_impulse_1d`]) for each mass at the speed the
//! mass-speed fit gives. Checkpointed after every mass; `--resume` continues.

use serde_json::{json, Value};

use super::sweep::{run_sequence, write_points, PointResult, SequencePoint};
use super::{polyfit, polyval, scenario_swing, ExperimentError, Runner, Size, Status};
use crate::drive::{DriveModel, PhaseTimes};
use crate::impact::geometry::intersection_volume;
use crate::impact::ContactModel;
use crate::params::Scenario;
use crate::plot::{Figure, Panel, Series, XyPanel};

/// The masses in processing order [g]: the start mass, then downwards, then upwards.
pub fn masses_in_order(size: Size) -> Vec<f64> {
    let (lo, hi) = match size {
        Size::Quick => (190.0, 210.0),
        Size::Full => (100.0, 280.0),
    };
    let mut m = vec![200.0];
    let mut x = 190.0;
    while x >= lo - 1e-9 {
        m.push(x);
        x -= 10.0;
    }
    let mut x = 210.0;
    while x <= hi + 1e-9 {
        m.push(x);
        x += 10.0;
    }
    m
}

/// The normal impulse [N s] of a head-on, frictionless, one-dimensional impact of a head of
/// mass `head_kg` at `speed_mps` on a ball of mass `ball_kg` at rest, with the volumetric
/// normal force `k_v V (1 + a v_n)` of the contact model (`V` the lens of the face sphere of
/// radius `face_radius_m` and the ball of radius `ball_radius_m`, `v_n` the rate of change of
/// their centre distance). Classical RK4 with 20 000 steps over the contact's natural time
/// scale, until the bodies separate.
pub fn normal_impulse_1d(
    contact: &ContactModel,
    head_kg: f64,
    ball_kg: f64,
    face_radius_m: f64,
    ball_radius_m: f64,
    speed_mps: f64,
) -> f64 {
    let d0 = face_radius_m + ball_radius_m;
    let inv_mu = 1.0 / head_kg + 1.0 / ball_kg;
    let force = |d: f64, dd: f64| {
        let v = intersection_volume(face_radius_m, ball_radius_m, d);
        (contact.k_v * v * (1.0 + contact.a * dd)).max(0.0)
    };
    // y = (d, dd/dt, impulse).
    let rhs = |y: [f64; 3]| {
        let f = force(y[0], y[1]);
        [y[1], f * inv_mu, f]
    };
    let mut y = [d0, -speed_mps, 0.0];
    // Time scale: a few ms covers every driver impact (about 0.5 ms); the step is refined
    // with the speed so the penetration per step stays small.
    let dt = 2.0e-3 / 20_000.0;
    for _ in 0..200_000 {
        let k1 = rhs(y);
        let a = |k: [f64; 3], s: f64| [y[0] + s * k[0], y[1] + s * k[1], y[2] + s * k[2]];
        let k2 = rhs(a(k1, 0.5 * dt));
        let k3 = rhs(a(k2, 0.5 * dt));
        let k4 = rhs(a(k3, dt));
        for i in 0..3 {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if y[0] >= d0 && y[1] > 0.0 {
            break;
        }
    }
    y[2]
}

/// The scenario with a head of `mass_g` grams, its inertia tensor scaled by the mass ratio
/// (validated).
pub fn scenario_with_mass(scenario: &Scenario, mass_g: f64) -> Result<Scenario, ExperimentError> {
    let mut sc = scenario.clone();
    let f = mass_g * 1e-3 / scenario.club.head.mass_kg;
    let h = &mut sc.club.head;
    h.mass_kg = mass_g * 1e-3;
    for x in [
        &mut h.inertia_xx_kg_m2,
        &mut h.inertia_yy_kg_m2,
        &mut h.inertia_zz_kg_m2,
        &mut h.inertia_xy_kg_m2,
        &mut h.inertia_xz_kg_m2,
        &mut h.inertia_yz_kg_m2,
    ] {
        *x *= f;
    }
    sc.validate()?;
    Ok(sc)
}

/// The masses whose clubhead paths are drawn: the lightest, the heaviest, 200 g and two
/// between (those of the completed points nearest to 140 and 240 g), each once.
fn trace_masses(masses: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for target in [f64::NEG_INFINITY, 140.0, 200.0, 240.0, f64::INFINITY] {
        let near = masses.iter().copied().min_by(|a, b| {
            let d = |x: f64| {
                if target.is_finite() {
                    (x - target).abs()
                } else if target > 0.0 {
                    -x
                } else {
                    x
                }
            };
            d(*a).total_cmp(&d(*b))
        });
        if let Some(m) = near {
            if !out.iter().any(|x| (x - m).abs() < 1e-9) {
                out.push(m);
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The clubhead (CG) path of each point's swing for a few masses ([`trace_masses`]), from
/// the start to the strike: `path_traces.csv` (mass, time, position, speed) and
/// `path_traces.svg/png` (face-on, down the line from above, and the speed against time
/// before impact).
fn path_traces(runner: &Runner, results: &[&PointResult]) -> Result<Vec<f64>, ExperimentError> {
    let feasible: Vec<&PointResult> = results
        .iter()
        .copied()
        .filter(|p| p.discard.is_none())
        .collect();
    let masses = trace_masses(&feasible.iter().map(|p| p.value).collect::<Vec<_>>());
    let mut rows = Vec::new();
    let mut face_on = Vec::new();
    let mut top = Vec::new();
    let mut speed = Vec::new();
    for &m in &masses {
        let Some(p) = feasible.iter().find(|p| (p.value - m).abs() < 1e-9) else {
            continue;
        };
        let sc = scenario_with_mass(&runner.scenario, m)?;
        let model = DriveModel::new(&sc)?;
        let mut times = PhaseTimes::default();
        let run = model
            .run(&p.timings, &mut times)
            .map_err(|d| ExperimentError::Simulation(format!("{}: {d}", p.label)))?;
        let Ok(outcome) = &run.result else {
            continue;
        };
        let t_imp = outcome.impact_time_s;
        let swing = model.swing_history(&run, t_imp);
        let name = format!("{m:.0} g");
        let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
        for s in &swing.samples {
            let x = s.head_cg_m;
            let v = s.head_cg_velocity_mps;
            let sp = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            rows.push(vec![m, s.t_s, x[0], x[1], x[2], sp]);
            a.push([x[0], x[2]]);
            b.push([x[0], x[1]]);
            c.push([s.t_s - t_imp, sp]);
        }
        face_on.push(Series::line(name.clone(), a));
        top.push(Series::line(name.clone(), b));
        speed.push(Series::line(name, c));
    }
    runner.write_csv(
        "path_traces.csv",
        &[
            "mass_g",
            "t_s",
            "head_cg_x_m",
            "head_cg_y_m",
            "head_cg_z_m",
            "head_cg_speed_mps",
        ],
        &rows,
    )?;
    let view = |title: &str, yl: &str, series: Vec<Series>| {
        Panel::from(XyPanel {
            series,
            equal_aspect: true,
            ..XyPanel::new(title, "x (to the target) [m]", yl)
        })
    };
    let fig = Figure::new(
        "E3 clubhead (CG) paths, each mass's optimised swing, start to impact",
        vec![
            view("face-on", "z (up) [m]", face_on),
            view("from above", "y (towards the golfer) [m]", top),
            Panel::xy(
                "head CG speed",
                "time before impact [s]",
                "speed [m/s]",
                speed,
            ),
        ],
    )
    .with_columns(3)
    .with_size(1800, 650);
    runner.save_figure("path_traces", &fig)?;
    Ok(masses)
}

/// Runs E3.
pub fn run(runner: &Runner) -> Result<(Status, Value), ExperimentError> {
    let s = &runner.scenario;
    let m0_g = s.club.head.mass_kg * 1e3;
    let order = masses_in_order(runner.options.size);
    let mut points = Vec::new();
    for (i, &m) in order.iter().enumerate() {
        let sc = scenario_with_mass(s, m)?;
        // Warm start: the neighbour towards 200 g (already done: processing order).
        let warm_from = if i == 0 {
            None
        } else {
            let target = if m < 200.0 { m + 10.0 } else { m - 10.0 };
            order.iter().position(|x| (x - target).abs() < 1e-9)
        };
        points.push(SequencePoint {
            label: format!("mass_{m:.0}g"),
            value: m,
            scenario: sc,
            optimise: i != 0,
            warm_from,
        });
    }
    runner.set("masses_g", json!(order));
    runner.set("scenario_head_mass_g", json!(m0_g));
    runner.set("inertia", json!("scaled with mass"));
    runner.set(
        "optimize",
        serde_json::to_value(runner.optimize_params()).unwrap_or(Value::Null),
    );
    let plan = json!({"masses_g": order, "budget": runner.optimize_params().budget_evaluations});
    let (status, results) = run_sequence(runner, plan, &points, scenario_swing(s))?;
    write_points(runner, "mass.csv", "mass_g", &results)?;
    if status == Status::Interrupted {
        return Ok((
            status,
            json!({"completed_masses": results.len(), "planned": order.len()}),
        ));
    }
    let summary = analyse(runner, &results)?;
    runner.write_json("results.json", &summary)?;
    Ok((status, summary))
}

fn analyse(runner: &Runner, results: &[PointResult]) -> Result<Value, ExperimentError> {
    let s = &runner.scenario;
    let mut r: Vec<&PointResult> = results.iter().collect();
    r.sort_by(|a, b| a.value.total_cmp(&b.value));
    let m: Vec<f64> = r.iter().map(|p| p.value).collect();
    let speed: Vec<f64> = r.iter().map(|p| p.column("club_speed_mps")).collect();
    let carry: Vec<f64> = r.iter().map(|p| p.column("carry_m")).collect();
    let smash: Vec<f64> = r.iter().map(|p| p.column("smash_factor")).collect();
    let momentum: Vec<f64> = m.iter().zip(&speed).map(|(m, v)| m * 1e-3 * v).collect();
    let speed_fit = polyfit(&m, &speed, 2);
    let carry_fit = polyfit(&m, &carry, 2);
    let best = carry_fit.as_ref().and_then(|c| {
        (c[2] < 0.0)
            .then(|| -c[1] / (2.0 * c[2]))
            .filter(|x| *x >= m[0] && *x <= m[m.len() - 1])
    });
    let contact = ContactModel::new(&s.impact.contact, "impact.contact")?;
    let face_r = s.club.head.face_radius_mm * 1e-3;
    let ball_r = 0.5 * s.ball.diameter_m;
    let impulse: Vec<f64> = m
        .iter()
        .map(|&mg| {
            let v = speed_fit.as_ref().map_or(f64::NAN, |c| polyval(c, mg));
            normal_impulse_1d(&contact, mg * 1e-3, s.ball.mass_kg, face_r, ball_r, v)
        })
        .collect();
    let rows: Vec<Vec<f64>> = (0..m.len())
        .map(|i| {
            vec![
                m[i],
                speed[i],
                speed_fit.as_ref().map_or(f64::NAN, |c| polyval(c, m[i])),
                carry[i],
                carry_fit.as_ref().map_or(f64::NAN, |c| polyval(c, m[i])),
                smash[i],
                momentum[i],
                impulse[i],
            ]
        })
        .collect();
    runner.write_csv(
        "mass_curves.csv",
        &[
            "mass_g",
            "club_speed_mps",
            "club_speed_fit_mps",
            "carry_m",
            "carry_fit_m",
            "smash_factor",
            "head_momentum_kg_mps",
            "normal_impulse_1d_ns",
        ],
        &rows,
    )?;
    let fine: Vec<f64> = (0..=50)
        .map(|k| m[0] + (m[m.len() - 1] - m[0]) * k as f64 / 50.0)
        .collect();
    let fit_line = |c: &Option<Vec<f64>>| -> Vec<[f64; 2]> {
        c.as_ref().map_or(Vec::new(), |c| {
            fine.iter().map(|&x| [x, polyval(c, x)]).collect()
        })
    };
    let col = |i: usize| -> Vec<[f64; 2]> { rows.iter().map(|r| [r[0], r[i]]).collect() };
    let fig = Figure::new(
        "E3 head mass (swing re-optimised per mass)",
        vec![
            Panel::xy(
                "clubhead speed",
                "head mass [g]",
                "club speed [m/s]",
                vec![
                    Series::markers("simulated", col(1)),
                    Series::line("quadratic fit", fit_line(&speed_fit)),
                ],
            ),
            Panel::xy(
                "carry",
                "head mass [g]",
                "carry [m]",
                vec![
                    Series::markers("simulated", col(3)),
                    Series::line("quadratic fit", fit_line(&carry_fit)),
                ],
            ),
            Panel::xy(
                "smash factor",
                "head mass [g]",
                "ball speed / club speed [-]",
                vec![Series::line("smash", col(5))],
            ),
            Panel::xy(
                "head momentum at impact",
                "head mass [g]",
                "m v [kg m/s]",
                vec![Series::line("momentum", col(6))],
            ),
            Panel::xy(
                "normal impulse, idealised 1D impact at the fitted speed",
                "head mass [g]",
                "impulse [N s]",
                vec![Series::line("impulse", col(7))],
            ),
        ],
    )
    .with_columns(2)
    .with_size(1400, 1500);
    runner.save_figure("mass", &fig)?;
    runner.reporter.stage("path traces", 1);
    let traced = path_traces(runner, &r)?;
    runner.reporter.advance(1);
    Ok(json!({
        "path_trace_masses_g": traced,
        "masses_g": m,
        "club_speed_fit": speed_fit,
        "carry_fit": carry_fit,
        "best_mass_g_from_carry_fit": best,
        "carry_m": carry,
        "club_speed_mps": speed,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impact::ContactParams;

    #[test]
    fn masses_go_outwards_from_200_g() {
        assert_eq!(masses_in_order(Size::Quick), vec![200.0, 190.0, 210.0]);
        let full = masses_in_order(Size::Full);
        assert_eq!(full.len(), 19);
        assert_eq!(full[1], 190.0);
        assert_eq!(full[10], 100.0);
        assert_eq!(full[11], 210.0);
        assert_eq!(*full.last().expect("masses"), 280.0);
    }

    #[test]
    fn path_traces_take_the_ends_200_g_and_two_between() {
        let full: Vec<f64> = (10..=28).map(|k| 10.0 * k as f64).collect();
        assert_eq!(trace_masses(&full), vec![100.0, 140.0, 200.0, 240.0, 280.0]);
        assert_eq!(
            trace_masses(&[190.0, 200.0, 210.0]),
            vec![190.0, 200.0, 210.0]
        );
    }

    #[test]
    fn elastic_1d_impulse_is_twice_the_reduced_mass_times_speed_to_1e_4() {
        // With a = 0 the force is conservative: J = 2 mu v exactly.
        let mut contact =
            ContactModel::new(&ContactParams::default(), "c").expect("default contact");
        contact.a = 0.0;
        let (m1, m2, v) = (0.2, 0.0459, 50.0);
        let j = normal_impulse_1d(&contact, m1, m2, 0.3, 0.02135, v);
        let exact = 2.0 * m1 * m2 / (m1 + m2) * v;
        assert!(
            (j / exact - 1.0).abs() < 1e-4,
            "J = {j}, 2 mu v = {exact} (tolerance 1e-4)"
        );
    }
}
