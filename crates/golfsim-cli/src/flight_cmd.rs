//! `golfsim flight`.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use golfsim::flight::aero::AeroParams;
use golfsim::flight::batch;
use golfsim::flight::figure::trajectory_figure;
use golfsim::flight::wind::WindProfile;
use golfsim::flight::{
    write_trajectory_csv, FlightModel, FlightOutcome, Launch, LaunchState, Sampling,
};
use golfsim::output::write_atomic;
use golfsim::params::Scenario;
use golfsim::units::{Quantity, Speed, Yards, MPS_PER_MPH};
use nalgebra::Vector3;
use serde_json::json;

use crate::{quantity, Common};

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct FlightArgs {
    #[command(flatten)]
    common: Common,
    /// Ball speed (m/s unless a unit is given: 67.2, 150mph, 242km/h). Default 167 mph, the
    /// PGA Tour average driver ball speed (TrackMan).
    #[arg(long, value_parser = quantity(Quantity::Speed), allow_hyphen_values = true)]
    ball_speed: Option<f64>,
    /// Launch angle above horizontal (deg). Default 10.9, the PGA Tour average.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    launch_angle: Option<f64>,
    /// Horizontal launch direction, positive right of target (deg).
    #[arg(long, default_value = "0", value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    azimuth: f64,
    /// Back spin (rpm). Default 2686, the PGA Tour average.
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true, conflicts_with = "spin")]
    backspin: Option<f64>,
    /// Side spin, positive for fade (rpm).
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true, conflicts_with = "spin")]
    sidespin: Option<f64>,
    /// Total spin (rpm), with --spin-axis instead of --backspin/--sidespin.
    #[arg(long, value_parser = quantity(Quantity::SpinRpm), allow_hyphen_values = true)]
    spin: Option<f64>,
    /// Spin axis tilt, positive for fade (deg), with --spin.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true, requires = "spin")]
    spin_axis: Option<f64>,
    /// Ball centre height above the ground at launch (m unless a unit is given). Default one
    /// ball radius (a ball on the ground).
    #[arg(long, value_parser = quantity(Quantity::Length))]
    launch_height: Option<f64>,
    /// Air temperature (C unless a unit is given: 59F, 288K).
    #[arg(long, value_parser = quantity(Quantity::TemperatureC), allow_hyphen_values = true)]
    temperature: Option<f64>,
    /// Air pressure (Pa unless a unit is given: 1013hPa, 29.92inHg).
    #[arg(long, value_parser = quantity(Quantity::Pressure))]
    pressure: Option<f64>,
    /// Altitude above sea level (m unless a unit is given); implies the standard atmosphere's
    /// pressure and temperature there unless they are given.
    #[arg(long, value_parser = quantity(Quantity::Length), allow_hyphen_values = true)]
    altitude: Option<f64>,
    /// Relative humidity (%).
    #[arg(long, value_parser = quantity(Quantity::HumidityPercent))]
    humidity: Option<f64>,
    /// Wind speed (m/s unless a unit is given: 5m/s, 10mph).
    #[arg(long, value_parser = quantity(Quantity::Speed))]
    wind: Option<f64>,
    /// Direction the wind blows from, clockwise from above (deg): 0 headwind, 90 from the
    /// golfer's right, 180 tailwind.
    #[arg(long, value_parser = quantity(Quantity::AngleDeg), allow_hyphen_values = true)]
    wind_from: Option<f64>,
    /// Wind profile with height: constant, or logarithmic (speed given at 10 m).
    #[arg(long, value_enum)]
    wind_profile: Option<WindProfileArg>,
    /// Aerodynamic model.
    #[arg(long, value_name = "MODEL")]
    aero: Option<String>,
    /// Add bounce and roll on a flat fairway (total distance).
    #[arg(long)]
    run: bool,
    /// Write the trajectory (CSV).
    #[arg(long, value_name = "FILE.csv")]
    trajectory: Option<PathBuf>,
    /// Draw the trajectory: side, top and 3D views (SVG or PNG by the extension).
    #[arg(long, value_name = "FILE.svg|.png")]
    plot: Option<PathBuf>,
    /// A CSV of launches, one a row (columns ball_speed_mps|_mph|_kmh, launch_angle_deg,
    /// azimuth_deg, backspin_rpm, sidespin_rpm, or spin_rpm with spin_axis_deg); writes one
    /// result a row to stdout (CSV, or JSON lines with --json) or to --output.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["ball_speed", "launch_angle", "backspin", "sidespin", "spin", "trajectory", "plot"])]
    launches: Option<PathBuf>,
    /// Batch mode: write the results to this file instead of stdout.
    #[arg(long, value_name = "FILE", requires = "launches")]
    output: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum WindProfileArg {
    Constant,
    Logarithmic,
}

impl FlightArgs {
    fn scenario(&self) -> Result<Scenario> {
        let mut s = self.common.load_scenario()?;
        let air = &mut s.environment.air;
        if let Some(a) = self.altitude {
            air.altitude_m = a;
        }
        if let Some(t) = self.temperature {
            air.temperature_c = Some(t);
        }
        if let Some(p) = self.pressure {
            air.pressure_pa = Some(p);
        }
        if let Some(h) = self.humidity {
            air.relative_humidity_percent = h;
        }
        let wind = &mut s.environment.wind;
        if let Some(w) = self.wind {
            wind.speed_mps = w;
        }
        if let Some(d) = self.wind_from {
            wind.from_deg = d;
        }
        if let Some(p) = self.wind_profile {
            wind.profile = match p {
                WindProfileArg::Constant => WindProfile::Constant,
                WindProfileArg::Logarithmic => WindProfile::Logarithmic,
            };
        }
        if let Some(name) = &self.aero {
            s.flight.aero = parse_aero(name)?;
        }
        if self.run {
            s.flight.run.enabled = true;
        }
        if let Err(e) = s.validate() {
            // Name the option beside the field it set (a value from the scenario file keeps
            // the field alone).
            let names: Vec<(&str, String)> = [
                (
                    self.altitude.is_some(),
                    "environment.air.altitude_m",
                    "--altitude [m]",
                ),
                (
                    self.temperature.is_some(),
                    "environment.air.temperature_c",
                    "--temperature [C]",
                ),
                (
                    self.pressure.is_some(),
                    "environment.air.pressure_pa",
                    "--pressure [Pa]",
                ),
                (
                    self.humidity.is_some(),
                    "environment.air.relative_humidity_percent",
                    "--humidity [%]",
                ),
                (
                    self.wind.is_some(),
                    "environment.wind.speed_mps",
                    "--wind [m/s]",
                ),
                (
                    self.wind_from.is_some(),
                    "environment.wind.from_deg",
                    "--wind-from [deg]",
                ),
            ]
            .into_iter()
            .filter(|(given, _, _)| *given)
            .map(|(_, field, option)| (field, format!("{option} ({field})")))
            .collect();
            let m = crate::name_options(&e.to_string(), &names);
            bail!("invalid options: {m}");
        }
        Ok(s)
    }

    /// The launch options' names for the fields of [`Launch::validate`]'s messages (with
    /// `--spin`, the back- and sidespin it gives are named as such).
    fn launch_option_names(&self, message: &str) -> String {
        let names: Vec<(&str, String)> = [
            ("ball_speed_mps", "--ball-speed [m/s]"),
            ("launch_angle_deg", "--launch-angle [deg]"),
            ("azimuth_deg", "--azimuth [deg]"),
            ("backspin_rpm", "--backspin [rpm]"),
            ("sidespin_rpm", "--sidespin [rpm]"),
        ]
        .into_iter()
        .map(|(field, option)| {
            let named = if self.spin.is_some() && field.ends_with("spin_rpm") {
                format!("--spin, --spin-axis [rpm, deg] give {field}")
            } else {
                option.to_string()
            };
            (field, named)
        })
        .collect();
        crate::name_options(message, &names)
    }

    fn launch(&self) -> Launch {
        let (backspin, sidespin) = match self.spin {
            Some(total) => {
                let axis = self.spin_axis.unwrap_or(0.0).to_radians();
                (total * axis.cos(), total * axis.sin())
            }
            None => (
                self.backspin.unwrap_or(2686.0),
                self.sidespin.unwrap_or(0.0),
            ),
        };
        Launch {
            ball_speed_mps: self.ball_speed.unwrap_or(167.0 * MPS_PER_MPH),
            launch_angle_deg: self.launch_angle.unwrap_or(10.9),
            azimuth_deg: self.azimuth,
            backspin_rpm: backspin,
            sidespin_rpm: sidespin,
            rifle_spin_rpm: 0.0,
        }
    }
}

fn parse_aero(name: &str) -> Result<AeroParams> {
    let text = format!("model = {name:?}");
    toml::from_str(&text).map_err(|_| {
        anyhow::anyhow!(
            "--aero {name:?}: unknown aerodynamic model (see `golfsim defaults` for the models)"
        )
    })
}

pub fn run(args: &FlightArgs) -> Result<ExitCode> {
    let scenario = args.scenario()?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let model = FlightModel::new(&scenario.environment, &scenario.ball, &scenario.flight)?;
    if let Some(path) = &args.launches {
        return run_batch(args, &model, path);
    }
    let launch = args.launch();
    launch
        .validate("")
        .map_err(|e| anyhow::anyhow!("{}", args.launch_option_names(&e.to_string())))?;
    let z = args.launch_height.unwrap_or(model.ball_radius_m());
    let state = LaunchState::new(&launch, Vector3::new(0.0, 0.0, z));
    let sampling = if args.trajectory.is_some() || args.plot.is_some() {
        Sampling::Trajectory
    } else {
        Sampling::OutcomesOnly
    };
    let outcome = model.fly(&state, sampling)?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(path) = &args.trajectory {
        write_atomic(path, |w| {
            write_trajectory_csv(w, &outcome.trajectory).map_err(std::io::Error::other)
        })?;
    }
    if let Some(path) = &args.plot {
        let title = format!(
            "golfsim flight: {:.1} mph, {:.1} deg, {:.0} rpm",
            launch.ball_speed_mps / MPS_PER_MPH,
            launch.launch_angle_deg,
            launch.total_spin_rpm()
        );
        trajectory_figure(&title, &[("flight".to_string(), &outcome)]).save(path)?;
    }
    if args.common.json {
        let mut v = json!({
            "launch": batch::launch_json(&launch),
            "flight": batch::flight_json(&outcome),
        });
        if !outcome.warnings.is_empty() {
            v["warnings"] = json!(outcome.warnings);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_summary(&launch, &model, &outcome);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(l: &Launch, model: &FlightModel, f: &FlightOutcome) {
    let air = model.air();
    println!("Launch");
    println!("  ball speed      {}", Speed(l.ball_speed_mps));
    println!("  launch angle    {:.1} deg", l.launch_angle_deg);
    println!("  azimuth         {:+.1} deg", l.azimuth_deg);
    println!(
        "  spin            {:.0} rpm (back {:.0}, side {:+.0}, axis {:+.1} deg)",
        l.total_spin_rpm(),
        l.backspin_rpm,
        l.sidespin_rpm,
        l.spin_axis_deg()
    );
    println!(
        "Air               {:.3} kg/m^3 ({:.1} C, {:.0} Pa), model {}",
        air.density_kg_m3,
        air.temperature_k - 273.15,
        air.pressure_pa,
        model.aero().name()
    );
    println!("Flight");
    println!("  carry           {}", Yards(f.carry_m));
    let side = if f.offline_m >= 0.0 { "right" } else { "left" };
    println!("  offline         {} {side}", Yards(f.offline_m.abs()));
    println!("  apex            {}", Yards(f.apex_m));
    println!("  flight time     {:.2} s", f.flight_time_s);
    println!("  descent angle   {:.1} deg", f.descent_angle_deg);
    println!("  landing speed   {}", Speed(f.landing_speed_mps));
    if let Some(run) = &f.run {
        println!("  roll            {}", Yards(run.roll_m));
        println!("  total           {}", Yards(run.total_m));
    }
}

fn run_batch(args: &FlightArgs, model: &FlightModel, path: &PathBuf) -> Result<ExitCode> {
    let interrupt = crate::interrupt_flag("stopping; nothing will be written")?;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let (rows, warnings) = batch::read_launches(file)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if rows.is_empty() {
        bail!("{}: no launches", path.display());
    }
    let results = match crate::interruptible(&interrupt, rows.len(), "launches", |c| {
        batch::fly_all(model, rows, c)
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
            batch::write_csv(w, &results).map_err(std::io::Error::other)
        }
    };
    crate::finish_batch(
        args.output.as_deref(),
        write,
        failed,
        results.len(),
        "launches",
    )
}
