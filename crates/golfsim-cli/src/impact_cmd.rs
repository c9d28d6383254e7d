//! `golfsim impact`: a clubhead delivery to launch conditions (one, a CSV of many, or a face
//! map), optionally flown.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use golfsim::flight::{FlightModel, FlightOutcome};
use golfsim::impact::batch;
use golfsim::impact::facemap::{face_map, FaceMapQuantity};
use golfsim::impact::full_club::{
    hosel_figure, write_hosel_csv, FullClubImpact, FullClubShaft, GripCondition,
};
use golfsim::impact::outcome::{fly, outcome_json, write_history_csv};
use golfsim::impact::{Delivery, FreeBodyImpact, ImpactOutcome, ImpactRecording};
use golfsim::output::write_atomic;
use golfsim::params::Scenario;
use golfsim::units::{radps_to_rpm, Quantity, Speed, Yards};

use crate::{quantity, Common};

/// The club's boundary condition during contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ClubModel {
    /// The clubhead alone, a free rigid body.
    FreeBody,
    /// The head on its flexible shaft, the grip free or loaded (`impact.full_club`).
    FullClub,
}

/// The shaft's discretisation for `--club full-club`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShaftArg {
    /// The Ritz beam (`club.shaft.coordinates`).
    Ritz,
    /// The segment chain (`impact.full_club.chain_segments` spans).
    Chain,
    /// A rigid shaft.
    Rigid,
}

/// The grip's boundary condition for `--club full-club`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GripArg {
    /// A constant pull along the shaft axis (`--grip-force`, or estimated from the delivery).
    Loaded,
    /// No grip force (a free club).
    Free,
}

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct ImpactArgs {
    #[command(flatten)]
    common: Common,
    /// Club (CG) speed (m/s unless a unit is given: 50.5, 113mph). Default 50.5 m/s.
    #[arg(long, value_parser = quantity(Quantity::Speed), allow_hyphen_values = true)]
    club_speed: Option<f64>,
    /// Attack angle, positive upwards (deg). Default -1.3.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    attack_angle: Option<f64>,
    /// Club path, positive right of target (deg). Default 0.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    club_path: Option<f64>,
    /// Face angle, positive open (deg). Default 0.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    face_angle: Option<f64>,
    /// Dynamic loft (deg). Default 12.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    dynamic_loft: Option<f64>,
    /// Dynamic lie, toe up positive (deg). Default: the head's static lie (58).
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    dynamic_lie: Option<f64>,
    /// Closure rate, head angular velocity about world +Z (rpm). Default 0.
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true)]
    closure_rate: Option<f64>,
    /// Loft rate, about world +Y (rpm). Default 0.
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true)]
    loft_rate: Option<f64>,
    /// Lie rate, about world +X (rpm). Default 0.
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true)]
    lie_rate: Option<f64>,
    /// Impact location from CF towards the heel (mm unless a unit is given). Default 0.
    #[arg(long, value_parser = face_length, allow_hyphen_values = true)]
    impact_heel_toe: Option<f64>,
    /// Impact location from CF upwards (mm unless a unit is given). Default 0.
    #[arg(long, value_parser = face_length, allow_hyphen_values = true)]
    impact_vertical: Option<f64>,
    /// The club's boundary condition during contact.
    #[arg(long, value_enum, default_value = "free-body")]
    club: ClubModel,
    /// With --club full-club: the shaft's discretisation (default: the scenario's
    /// impact.full_club.shaft, ritz).
    #[arg(long, value_enum)]
    shaft_model: Option<ShaftArg>,
    /// With --club full-club and the Ritz shaft: coordinates per direction, uABCD or four
    /// counts such as [0,12,12,12] (default: the scenario's impact.full_club.ritz_coordinates,
    /// u0666).
    #[arg(long, value_name = "uABCD")]
    shaft_coordinates: Option<String>,
    /// With --club full-club: the grip through the contact (default: the scenario's
    /// impact.full_club.grip, loaded).
    #[arg(long, value_enum)]
    grip: Option<GripArg>,
    /// With --club full-club and a loaded grip: the pull along the shaft axis (N). Default:
    /// estimated from the delivery (docs/impact.md).
    #[arg(long, value_name = "N")]
    grip_force: Option<f64>,
    /// With --club full-club: write the hosel reaction force and torque histories (CSV).
    #[arg(long, value_name = "FILE.csv")]
    hosel: Option<PathBuf>,
    /// With --club full-club: plot the hosel reaction histories (SVG or PNG).
    #[arg(long, value_name = "FILE.svg|.png")]
    hosel_plot: Option<PathBuf>,
    /// Fly the ball after the impact (flight model of the scenario).
    #[arg(long)]
    fly: bool,
    /// Write the normal force, friction and cover/core spin histories (CSV).
    #[arg(long, value_name = "FILE.csv")]
    history: Option<PathBuf>,
    /// A CSV of deliveries, one a row (columns club_speed_mps|_mph|_kmh, attack_angle_deg,
    /// club_path_deg, face_angle_deg, dynamic_loft_deg, dynamic_lie_deg, closure_rate_rpm,
    /// loft_rate_rpm, lie_rate_rpm, impact_heel_toe_mm, impact_vertical_mm; omitted columns
    /// take the defaults); writes one result a row to stdout (CSV, or JSON lines with --json)
    /// or to --output.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["history", "face_map"])]
    deliveries: Option<PathBuf>,
    /// Batch mode: write the results to this file instead of stdout.
    #[arg(long, value_name = "FILE", requires = "deliveries")]
    output: Option<PathBuf>,
    /// Map a launch quantity over a 75 x 37.5 mm grid of the face for this delivery: writes
    /// DIR/face_map.csv, .svg and .png.
    #[arg(long, value_name = "QUANTITY", num_args = 0..=1, default_missing_value = "ball-speed", conflicts_with = "history")]
    face_map: Option<String>,
    /// Face map grid points heel-toe x vertical.
    #[arg(long, num_args = 2, value_names = ["NX", "NZ"], default_values_t = [31, 16])]
    face_map_grid: Vec<usize>,
    /// Directory for the face map's files.
    #[arg(long, value_name = "DIR", default_value = ".")]
    out: PathBuf,
}

fn face_length(s: &str) -> Result<f64, String> {
    // Lengths on the face default to millimetres (09-interface.md).
    let has_unit = s.trim_end().ends_with(|c: char| c.is_ascii_alphabetic());
    if has_unit {
        golfsim::units::parse(s, Quantity::Length)
            .map(|m| m * 1e3)
            .map_err(|e| e.to_string())
    } else {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("{s:?}: not a number (mm, or give a unit: 10mm, 0.4in)"))
    }
}

impl ImpactArgs {
    fn delivery(&self, static_lie_deg: f64) -> Delivery {
        let d = Delivery {
            dynamic_lie_deg: static_lie_deg,
            ..Delivery::default()
        };
        Delivery {
            club_speed_mps: self.club_speed.unwrap_or(d.club_speed_mps),
            attack_angle_deg: self.attack_angle.unwrap_or(d.attack_angle_deg),
            club_path_deg: self.club_path.unwrap_or(d.club_path_deg),
            face_angle_deg: self.face_angle.unwrap_or(d.face_angle_deg),
            dynamic_loft_deg: self.dynamic_loft.unwrap_or(d.dynamic_loft_deg),
            dynamic_lie_deg: self.dynamic_lie.unwrap_or(d.dynamic_lie_deg),
            closure_rate_rpm: self.closure_rate.unwrap_or(d.closure_rate_rpm),
            loft_rate_rpm: self.loft_rate.unwrap_or(d.loft_rate_rpm),
            lie_rate_rpm: self.lie_rate.unwrap_or(d.lie_rate_rpm),
            impact_heel_toe_mm: self.impact_heel_toe.unwrap_or(d.impact_heel_toe_mm),
            impact_vertical_mm: self.impact_vertical.unwrap_or(d.impact_vertical_mm),
        }
    }
}

/// Validation messages name the options: `delivery.club_speed_mps` -> `--club-speed`.
fn option_names(message: &str) -> String {
    let names: Vec<(String, &str)> = [
        ("club_speed_mps", "--club-speed [m/s]"),
        ("attack_angle_deg", "--attack-angle [deg]"),
        ("club_path_deg", "--club-path [deg]"),
        ("face_angle_deg", "--face-angle [deg]"),
        ("dynamic_loft_deg", "--dynamic-loft [deg]"),
        ("dynamic_lie_deg", "--dynamic-lie [deg]"),
        ("closure_rate_rpm", "--closure-rate [rpm]"),
        ("loft_rate_rpm", "--loft-rate [rpm]"),
        ("lie_rate_rpm", "--lie-rate [rpm]"),
        ("impact_heel_toe_mm", "--impact-heel-toe [mm]"),
        ("impact_vertical_mm", "--impact-vertical [mm]"),
    ]
    .into_iter()
    // The path ("delivery.x") first, then the bare field.
    .flat_map(|(f, o)| [(format!("delivery.{f}"), o), (f.to_string(), o)])
    .collect();
    crate::name_options(message, &names)
}

pub fn run(args: &ImpactArgs) -> Result<ExitCode> {
    if args.club == ClubModel::FreeBody {
        for (set, flag) in [
            (args.hosel.is_some(), "--hosel"),
            (args.hosel_plot.is_some(), "--hosel-plot"),
            (args.shaft_model.is_some(), "--shaft-model"),
            (args.shaft_coordinates.is_some(), "--shaft-coordinates"),
            (args.grip.is_some(), "--grip"),
            (args.grip_force.is_some(), "--grip-force"),
        ] {
            if set {
                bail!("{flag} needs --club full-club (the free body has no shaft)");
            }
        }
    }
    let mut scenario: Scenario = args.common.load_scenario()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    if args.club == ClubModel::FullClub {
        return run_full_club(args, &mut scenario);
    }
    let model = FreeBodyImpact::new(
        &scenario.club.head,
        &scenario.ball,
        &scenario.impact,
        scenario.environment.gravity_mps2,
    )?;
    let needs_flight = args.fly
        || args
            .face_map
            .as_deref()
            .and_then(FaceMapQuantity::parse)
            .is_some_and(FaceMapQuantity::needs_flight);
    let flight = if needs_flight {
        Some(FlightModel::new(
            &scenario.environment,
            &scenario.ball,
            &scenario.flight,
        )?)
    } else {
        None
    };
    if let Some(path) = &args.deliveries {
        return run_batch(args, &model, flight.as_ref(), path);
    }
    let delivery = args.delivery(scenario.club.head.static_lie_deg);
    model
        .validate_delivery(&delivery, "delivery")
        .map_err(|e| anyhow::anyhow!("{}", option_names(&e.to_string())))?;
    if let Some(name) = &args.face_map {
        return run_face_map(args, &model, flight.as_ref(), &delivery, name);
    }
    let recording = if args.history.is_some() {
        ImpactRecording::History
    } else {
        ImpactRecording::OutcomesOnly
    };
    let outcome = model.simulate(&delivery, "delivery", recording)?;
    if let Some(path) = &args.history {
        write_atomic(path, |w| {
            write_history_csv(w, &outcome.history).map_err(std::io::Error::other)
        })?;
    }
    let flown = match &flight {
        Some(f) => Some(fly(f, &outcome)?),
        None => None,
    };
    if args.common.json {
        let v = outcome_json(&outcome, flown.as_ref());
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_summary(&delivery, &outcome, flown.as_ref());
    }
    Ok(ExitCode::SUCCESS)
}

fn run_full_club(args: &ImpactArgs, scenario: &mut Scenario) -> Result<ExitCode> {
    if args.deliveries.is_some() || args.face_map.is_some() {
        bail!(
            "--club full-club runs one delivery at a time (--deliveries and --face-map take \
             the free body)"
        );
    }
    let fc = &mut scenario.impact.full_club;
    if let Some(m) = args.shaft_model {
        fc.shaft = match m {
            ShaftArg::Ritz => FullClubShaft::Ritz,
            ShaftArg::Chain => FullClubShaft::Chain,
            ShaftArg::Rigid => FullClubShaft::Rigid,
        };
    }
    if let Some(c) = &args.shaft_coordinates {
        fc.ritz_coordinates = golfsim::shaft::RitzCounts::parse(c)
            .map_err(|e| anyhow::anyhow!("--shaft-coordinates {c:?}: {e}"))?;
    }
    if let Some(g) = args.grip {
        fc.grip = match g {
            GripArg::Loaded => GripCondition::Loaded,
            GripArg::Free => GripCondition::Free,
        };
    }
    if let Some(f) = args.grip_force {
        let max = golfsim::impact::full_club::MAX_GRIP_FORCE_N;
        if !(f.is_finite() && (0.0..=max).contains(&f)) {
            bail!(
                "--grip-force = {}: must be within [0, {max}] (N, a pull towards the butt)",
                golfsim::error::shown(f)
            );
        }
        if fc.grip == GripCondition::Free {
            bail!("--grip-force {f} contradicts --grip free");
        }
        fc.grip_force_n = f;
    }
    let model = FullClubImpact::new(
        &scenario.club,
        &scenario.ball,
        &scenario.impact,
        scenario.environment.gravity_mps2,
    )?;
    let flight = if args.fly {
        Some(FlightModel::new(
            &scenario.environment,
            &scenario.ball,
            &scenario.flight,
        )?)
    } else {
        None
    };
    let delivery = args.delivery(scenario.club.head.static_lie_deg);
    model
        .validate_delivery(&delivery, "delivery")
        .map_err(|e| anyhow::anyhow!("{}", option_names(&e.to_string())))?;
    let recording = if args.history.is_some() || args.hosel.is_some() || args.hosel_plot.is_some() {
        ImpactRecording::History
    } else {
        ImpactRecording::OutcomesOnly
    };
    let result = model.simulate(&delivery, "delivery", recording)?;
    let outcome = &result.attached.outcome;
    let flown = match &flight {
        Some(f) => Some(fly(f, outcome)?),
        None => None,
    };
    if let Some(path) = &args.history {
        write_atomic(path, |w| {
            write_history_csv(w, &outcome.history).map_err(std::io::Error::other)
        })?;
    }
    if let Some(path) = &args.hosel {
        write_atomic(path, |w| {
            write_hosel_csv(w, &result.attached.hosel_history).map_err(std::io::Error::other)
        })?;
    }
    if let Some(path) = &args.hosel_plot {
        hosel_figure(
            "golfsim impact --club full-club: hosel reaction",
            &result.attached.hosel_history,
        )
        .save(path)?;
    }
    if args.common.json {
        let mut v = outcome_json(outcome, flown.as_ref());
        v["impact"]["grip_force_n"] = serde_json::json!(result.grip_force_n);
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_summary(&delivery, outcome, flown.as_ref());
        let p = model.params();
        println!(
            "  club            full club ({:?} shaft, grip {:?}, pull {:.0} N; shaft unbent \
             at first contact)",
            p.shaft, p.grip, result.grip_force_n
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(d: &Delivery, o: &ImpactOutcome, f: Option<&FlightOutcome>) {
    let l = &o.launch;
    println!(
        "Delivery          {} , attack {:+.1} deg, path {:+.1} deg, face {:+.1} deg, loft {:.1} \
         deg, at ({:+.1}, {:+.1}) mm from CF",
        Speed(d.club_speed_mps),
        d.attack_angle_deg,
        d.club_path_deg,
        d.face_angle_deg,
        d.dynamic_loft_deg,
        d.impact_heel_toe_mm,
        d.impact_vertical_mm
    );
    println!("Launch");
    println!("  ball speed      {}", Speed(l.ball_speed_mps));
    println!("  launch angle    {:.2} deg", l.launch_angle_deg);
    println!("  azimuth         {:+.2} deg", l.azimuth_deg + 0.0);
    println!(
        "  spin            {:.0} rpm (back {:.0}, side {:+.0}, rifle {:+.0}, axis {:+.1} deg)",
        l.total_spin_rpm(),
        l.backspin_rpm,
        l.sidespin_rpm + 0.0,
        l.rifle_spin_rpm + 0.0,
        l.spin_axis_deg() + 0.0
    );
    println!("Impact");
    println!("  smash factor    {:.3}", o.smash_factor);
    println!("  contact time    {}", contact_time(o.contact_time_s));
    println!("  peak force      {:.2} kN", o.peak_normal_force_n * 1e-3);
    println!("  normal impulse  {:.4} N s", o.normal_impulse_ns);
    println!("  normal COR      {:.4}", o.normal_cor);
    let w = o.head_angular_velocity_after_W.map(radps_to_rpm);
    println!(
        "  head spin after ({:+.0}, {:+.0}, {:+.0}) rpm (world X, Y, Z)",
        w.x, w.y, w.z
    );
    if let Some(f) = f {
        println!("Flight");
        println!("  carry           {}", Yards(f.carry_m));
        let side = if f.offline_m >= 0.0 { "right" } else { "left" };
        println!("  offline         {} {side}", Yards(f.offline_m.abs()));
        println!("  apex            {}", Yards(f.apex_m));
        println!("  flight time     {:.2} s", f.flight_time_s);
    }
}

/// A contact time for people: 0.1 us resolution as usual, three significant digits below
/// 10 us (a very stiff ball's contact lasts nanoseconds and must not print as 0.0 us).
fn contact_time(t_s: f64) -> String {
    let us = t_s * 1e6;
    // The format follows the value rounded to three significant digits, so that 9.9996 us
    // prints as 10.0 us, not 10.00.
    let rounded: f64 = format!("{us:.2e}").parse().unwrap_or(us);
    if rounded >= 10.0 || !rounded.is_finite() {
        format!("{us:.1} us")
    } else if rounded >= 1e-3 {
        let decimals = (2.0 - rounded.log10().floor()).max(0.0) as usize;
        format!("{us:.decimals$} us")
    } else {
        format!("{us:.2e} us")
    }
}

fn run_batch(
    args: &ImpactArgs,
    model: &FreeBodyImpact,
    flight: Option<&FlightModel>,
    path: &PathBuf,
) -> Result<ExitCode> {
    let interrupt = crate::interrupt_flag("stopping; nothing will be written")?;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let (rows, warnings) = batch::read_deliveries(file)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if rows.is_empty() {
        bail!("{}: no deliveries", path.display());
    }
    let results = match crate::interruptible(&interrupt, rows.len(), "deliveries", |c| {
        batch::simulate_all(model, flight, rows, c)
    }) {
        Ok(r) => r,
        Err(code) => return Ok(code),
    };
    let mut failed = 0;
    for r in &results {
        if let Err(e) = &r.outcome {
            failed += 1;
            eprintln!("error: {} line {}: {e}", path.display(), r.row.line);
        }
    }
    let write = |w: &mut dyn Write| -> std::io::Result<()> {
        if args.common.json {
            batch::write_json_lines(w, &results)
        } else {
            batch::write_csv(w, &results, flight.is_some()).map_err(std::io::Error::other)
        }
    };
    crate::finish_batch(
        args.output.as_deref(),
        write,
        failed,
        results.len(),
        "deliveries",
    )
}

fn run_face_map(
    args: &ImpactArgs,
    model: &FreeBodyImpact,
    flight: Option<&FlightModel>,
    delivery: &Delivery,
    name: &str,
) -> Result<ExitCode> {
    let Some(q) = FaceMapQuantity::parse(name) else {
        let names: Vec<&str> = FaceMapQuantity::ALL.iter().map(|(n, _)| *n).collect();
        bail!(
            "--face-map {name:?}: unknown quantity; one of {}",
            names.join(", ")
        );
    };
    let [nx, nz] = [args.face_map_grid[0], args.face_map_grid[1]];
    if !(2..=401).contains(&nx) || !(2..=401).contains(&nz) {
        bail!("--face-map-grid {nx} {nz}: each count must be within [2, 401]");
    }
    let interrupt = crate::interrupt_flag("stopping; nothing will be written")?;
    // Made before the map (a directory that cannot be made fails at once), removed again if
    // the map is interrupted and the directory was new.
    let created = !args.out.exists();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let map = match crate::interruptible(&interrupt, nx * nz, "face points", |c| {
        face_map(model, flight, delivery, q, [nx, nz], c)
    }) {
        Ok(m) => m,
        Err(code) => {
            if created {
                let _ = std::fs::remove_dir(&args.out);
            }
            return Ok(code);
        }
    };
    for (y, z, e) in &map.failures {
        eprintln!("error: face point ({y:.2}, {z:.2}) mm: {e}");
    }
    let csv = args.out.join("face_map.csv");
    write_atomic(&csv, |w| map.write_csv(w).map_err(std::io::Error::other))?;
    let title = format!(
        "{} over the face: {:.1} m/s, attack {:+.1} deg, loft {:.1} deg",
        q.display().0,
        delivery.club_speed_mps,
        delivery.attack_angle_deg,
        delivery.dynamic_loft_deg
    );
    let fig = map.figure(&title);
    for ext in ["svg", "png"] {
        fig.save(&args.out.join(format!("face_map.{ext}")))?;
    }
    if args.common.json {
        let v = serde_json::json!({
            "face_map": {
                "quantity": q.column(),
                "csv": csv.display().to_string(),
                "points": nx * nz,
                "failed": map.failures.len(),
            }
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        eprintln!(
            "face map of {} ({} points) written to {}/face_map.csv, .svg, .png",
            q.column(),
            nx * nz,
            args.out.display()
        );
    }
    Ok(if map.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

#[cfg(test)]
mod tests {
    use super::contact_time;

    #[test]
    fn contact_times_keep_three_significant_digits_below_10_us() {
        assert_eq!(contact_time(455.72e-6), "455.7 us");
        assert_eq!(contact_time(3.5612e-6), "3.56 us");
        assert_eq!(contact_time(1.6521e-7), "0.165 us");
        // Values that round up to the next decade keep three digits.
        assert_eq!(contact_time(9.9996e-6), "10.0 us");
        assert_eq!(contact_time(0.99996e-6), "1.00 us");
        // A ball stiffened to the rigid limit (k_v = 1e30) touches for 77 ps.
        assert_eq!(contact_time(7.678e-11), "7.68e-5 us");
    }
}
