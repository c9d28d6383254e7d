//! golfsim: a predictive, forward-dynamic simulation of a golf drive.
//!
//! The library is organised by sub-model (see `ARCHITECTURE.md` at the repository root):
//! [`params`] (the serde scenario description), [`ode`] (time integration behind our own
//! trait), [`flight`] (ball flight, atmosphere, wind, aerodynamics, bounce and roll),
//! [`multibody`] (the general multibody engine), [`plot`] (SVG/PNG figures).

pub mod ball;
pub mod club;
pub mod drive;
pub mod error;
pub mod experiments;
pub mod flight;
pub mod golfer;
pub mod impact;
pub mod multibody;
pub mod ode;
pub mod optimize;
pub mod output;
pub mod parallel;
pub mod params;
pub mod plot;
pub mod search;
pub mod shaft;
pub mod units;
