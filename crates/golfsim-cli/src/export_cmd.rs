//! `golfsim export --format urdf|mjcf`: the golfer and club as a model file for other tools
//! (Pinocchio, MuJoCo, viewers), the shaft as a segment chain (default) or rigid. The chain's
//! joints are exported; their bending and torsion springs are not (the engine's exporter
//! writes bodies, joints and loop constraints only).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, ValueEnum};
use golfsim::club::assembly::ShaftModel;
use golfsim::golfer::model::GolferModel;
use golfsim::multibody::export::{to_mjcf, to_urdf};
use golfsim::output::write_atomic;

use crate::Common;

/// The shaft in the exported model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportShaft {
    /// The segment chain (rigid segments on bending and torsion joints).
    Chain,
    /// One rigid club body.
    Rigid,
}

/// The file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// URDF (no loops: the torso loop becomes a comment).
    Urdf,
    /// MJCF (the torso loop becomes a `connect` equality).
    Mjcf,
}

#[derive(Args, Debug)]
// A negative number is a value to check, not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct ExportArgs {
    #[command(flatten)]
    common: Common,
    /// The format.
    #[arg(long, value_enum)]
    format: Format,
    /// The shaft: a segment chain or rigid.
    #[arg(long, value_enum, default_value = "chain")]
    shaft: ExportShaft,
    /// Spans of the segment chain.
    #[arg(long, default_value_t = 20)]
    chain_segments: usize,
    /// Write to this file (default stdout).
    #[arg(long, value_name = "FILE")]
    output: Option<PathBuf>,
}

pub fn run(args: &ExportArgs) -> Result<ExitCode> {
    let scenario = args.common.load_scenario()?;
    let h_p = scenario.swing.timings.unwrap_or_default().h_p;
    let shaft = match args.shaft {
        ExportShaft::Chain => Some(ShaftModel::chain(args.chain_segments)),
        ExportShaft::Rigid => None,
    };
    let model = GolferModel::with_shaft(&scenario.golfer, &scenario.club, h_p, shaft)?;
    let text = match args.format {
        Format::Urdf => to_urdf(&model.multibody, "golfsim_golfer")?,
        Format::Mjcf => to_mjcf(&model.multibody, "golfsim_golfer")?,
    };
    match &args.output {
        Some(path) => write_atomic(path, |w| w.write_all(text.as_bytes()))?,
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
