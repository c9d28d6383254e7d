//! `golfsim shaft`: the club builder's view of a shaft.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use golfsim::shaft::figure::profile_figure;
use golfsim::shaft::ratings::{frequency_test_with, torque_rating_deg, TipBody, RATING_COUNTS};
use golfsim::shaft::ritz::ShapeBasis;
use golfsim::units::M_PER_IN;
use serde_json::json;

use crate::Common;

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct ShaftArgs {
    #[command(flatten)]
    common: Common,
    /// Draw the EI/GJ and mass profiles (SVG or PNG by the extension).
    #[arg(long, value_name = "FILE.svg|.png")]
    plot: Option<PathBuf>,
}

pub fn run(args: &ShaftArgs) -> Result<ExitCode> {
    let scenario = args.common.load_scenario()?;
    let params = scenario.club.shaft.clone();
    let shaft = params.compile()?;
    let head = TipBody::default_driver_head();
    let frequency = frequency_test_with(&shaft, &head, RATING_COUNTS, ShapeBasis::ScaledLegendre);
    let torque = torque_rating_deg(&shaft);
    let mass = shaft.mass_kg();
    let balance = shaft.balance_point_from_butt_m();
    if let Some(path) = &args.plot {
        profile_figure("golfsim shaft: stiffness and mass profiles", &shaft).save(path)?;
    }
    if args.common.json {
        let v = json!({"shaft": {
            "frequency_cpm": frequency.swing_plane_cpm,
            "cross_plane_frequency_cpm": frequency.cross_plane_cpm,
            "first_mode_damping_ratio": frequency.swing_plane_damping_ratio,
            "torque_rating_deg": torque,
            "mass_kg": mass,
            "grip_mass_kg": params.grip.mass_kg,
            "balance_point_from_butt_m": balance,
            "length_m": shaft.length_m(),
        }});
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("Shaft");
        println!(
            "  length                 {:.3} m ({:.2} in)",
            shaft.length_m(),
            shaft.length_m() / M_PER_IN
        );
        println!(
            "  mass                   {:.1} g (grip {:.1} g extra)",
            1e3 * mass,
            1e3 * params.grip.mass_kg
        );
        println!("  balance point          {:.3} m from the butt", balance);
        println!(
            "  frequency              {:.1} cpm (assembled driver, 200 g head, 5 in butt clamp, swing plane; cross plane {:.1} cpm)",
            frequency.swing_plane_cpm, frequency.cross_plane_cpm
        );
        println!(
            "  first-mode damping     {:.1} % of critical",
            100.0 * frequency.swing_plane_damping_ratio
        );
        println!("  torque rating          {torque:.2} deg under 1 ft-lb");
    }
    Ok(ExitCode::SUCCESS)
}
