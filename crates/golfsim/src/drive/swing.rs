//! The swing of a drive (06-drive-and-optimization.md step 3): from the address at rest
//! through the backswing and the downswing until the clubhead has passed the tee band (the
//! heights at which a ball touching the face at CF can sit on a legal tee), with dense output
//! so that the ball placement can evaluate any instant.
//!
//! Events on the continuous solution (like `golfer::swing`, with the same top-of-backswing
//! definition of 09-interface.md):
//! 0. top of the backswing: the club's angular velocity about the torso axis crosses zero
//!    upwards (armed once the club turns back faster than 0.5 rad/s);
//! 1. passed the tee band (terminal): after the head has brought the ball-bottom height `b`
//!    (the lowest point of a ball touching the face at CF) below the highest tee, `b` rises
//!    through it again;
//! 2. lowest point above the band (terminal): the head CG's vertical velocity crosses zero
//!    upwards in the downswing while `b` has stayed above the highest tee (the swing cannot
//!    strike).
//!
//! The gates only switch between negative values of their event functions, so they create no
//! crossings of their own.

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use nalgebra::Vector3;

use crate::golfer::address::AddressPose;
use crate::golfer::model::{ClubKinematics, GolferError, GolferModel};
use crate::golfer::GolferTorques;
use crate::multibody::{DriftReport, MultibodySystem, Scratch, State};
use crate::ode::{integrate, EventDirection, OdeSystem, Record, Solution, SolverOptions};

/// Club rate that arms the top-of-backswing event [rad/s] (as `golfer::swing`).
const TOP_ARMING_RADPS: f64 = 0.5;

/// Why the drive's swing stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SwingEnd {
    /// The head came down into the tee band and rose out of it again.
    PassedTee,
    /// The head passed its lowest point without bringing the ball into the band.
    LowestPointAboveTee,
    /// The time limit came first.
    TimeLimit,
}

/// The integrated swing of one drive.
pub struct DriveSwing {
    /// The continuous solution (`Record::Dense`).
    pub solution: Solution,
    /// Top of the backswing [s].
    pub top_s: Option<f64>,
    /// Why it stopped.
    pub end: SwingEnd,
    /// Projection statistics of the torso loop.
    pub drift: DriftReport,
}

/// The ball a candidate strike would place: touching the face at CF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallAtFace {
    /// Ball centre [m].
    pub centre_W: Vector3<f64>,
    /// Height of the ball's lowest point above the ground [m].
    pub bottom_m: f64,
}

/// The ball touching the face at CF (outward face normal at CF = `x_C`).
pub fn ball_at_face(model: &GolferModel, c: &ClubKinematics, ball_radius_m: f64) -> BallAtFace {
    let n = c.R_WH * (model.head.R_HC * Vector3::x());
    let centre = c.face_centre_W + ball_radius_m * n;
    BallAtFace {
        centre_W: centre,
        bottom_m: centre.z - ball_radius_m,
    }
}

struct DriveSwingSystem<'m> {
    inner: MultibodySystem<'m>,
    model: &'m GolferModel,
    state: State,
    scratch: Scratch,
    ball_radius_m: f64,
    max_tee_m: f64,
    armed: bool,
    downswing: bool,
    falling: bool,
    below_tee: bool,
}

impl DriveSwingSystem<'_> {
    /// `(club rate about the torso axis, vertical velocity of the head CG as carried by the
    /// grip (the undeflected club: the shaft's vibration does not make a lowest point),
    /// ball-bottom height)`.
    fn measures(&mut self, t: f64, y: &[f64]) -> (f64, f64, f64) {
        // At a step's end the last stage's kinematics are usually those of (t, y).
        let c = match self.inner.scratch_at(t, y) {
            Some(fresh) => self.model.club_kinematics_from(fresh),
            None => {
                let nq = self.model.multibody.nq();
                self.state.t = t;
                self.state.q.as_mut_slice().copy_from_slice(&y[..nq]);
                self.state.v.as_mut_slice().copy_from_slice(&y[nq..]);
                self.model.club_kinematics(&self.state, &mut self.scratch)
            }
        };
        let b = ball_at_face(self.model, &c, self.ball_radius_m).bottom_m;
        (
            c.club_angular_velocity_W
                .dot(&self.model.geometry.torso_axis_W),
            c.carried_head_cg_velocity_W.z,
            b,
        )
    }
}

impl OdeSystem for DriveSwingSystem<'_> {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.inner.rhs(t, y, dydt);
    }
    fn event_count(&self) -> usize {
        3
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        let (w, vz, b) = self.measures(t, y);
        g[0] = if self.downswing {
            1.0
        } else if self.armed {
            w
        } else {
            -1.0
        };
        g[1] = if self.below_tee {
            b - self.max_tee_m
        } else {
            -1.0
        };
        g[2] = if self.falling && !self.below_tee {
            vz
        } else {
            -1.0
        };
    }
    fn event_direction(&self, _index: usize) -> EventDirection {
        EventDirection::Rising
    }
    fn event_terminal(&self, index: usize) -> bool {
        index > 0
    }
    fn prepare_w(&mut self, t: f64, y: &[f64]) -> bool {
        self.inner.prepare_w(t, y)
    }
    fn solve_w(&mut self, h_gamma: f64, b: &mut [f64]) {
        self.inner.solve_w(h_gamma, b);
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> bool {
        let changed = self.inner.after_step(t, y);
        let (w, vz, b) = self.measures(t, y);
        if !self.armed && w < -TOP_ARMING_RADPS {
            self.armed = true;
        } else if self.armed && !self.downswing && w > 0.0 {
            self.downswing = true;
        }
        if self.downswing && vz < 0.0 {
            self.falling = true;
        }
        if self.downswing && b < self.max_tee_m {
            self.below_tee = true;
        }
        changed
    }
}

/// Integration settings of the drive's swing.
#[derive(Clone, Copy, Debug)]
pub struct SwingSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step [s].
    pub max_step_s: f64,
    /// Time limit [s].
    pub time_limit_s: f64,
    /// Ball radius [m].
    pub ball_radius_m: f64,
    /// Highest tee (ball-bottom height) [m].
    pub max_tee_m: f64,
    /// Integration method.
    pub method: crate::ode::Method,
    /// Project the loop only past these residuals (`MultibodySystem::projection_trigger`).
    pub projection_trigger: crate::multibody::ConstraintResidual,
}

/// Integrates the swing from `address` at rest.
pub fn run_swing(
    model: &GolferModel,
    torques: &GolferTorques,
    address: &AddressPose,
    settings: &SwingSettings,
) -> Result<DriveSwing, GolferError> {
    let mb = &model.multibody;
    let (mut inner, y0) = model.swing_start(torques, address)?;
    inner.projection_trigger = settings.projection_trigger;
    let mut system = DriveSwingSystem {
        inner,
        model,
        state: mb.state(),
        scratch: mb.scratch(),
        ball_radius_m: settings.ball_radius_m,
        max_tee_m: settings.max_tee_m,
        armed: false,
        downswing: false,
        falling: false,
        below_tee: false,
    };
    let options = SolverOptions {
        rtol: settings.rtol,
        atol: settings.atol,
        max_step_s: settings.max_step_s,
        method: settings.method,
        record: Record::Dense,
        ..Default::default()
    };
    let solution = integrate(&mut system, 0.0, &y0, settings.time_limit_s, &options);
    if let Some(e) = system.inner.error() {
        return Err(e.clone().into());
    }
    let solution = solution?;
    let top_s = solution.events.iter().find(|e| e.index == 0).map(|e| e.t);
    let end = match solution.events.iter().find(|e| e.index > 0) {
        Some(e) if e.index == 1 => SwingEnd::PassedTee,
        Some(_) => SwingEnd::LowestPointAboveTee,
        None => SwingEnd::TimeLimit,
    };
    Ok(DriveSwing {
        solution,
        top_s,
        end,
        drift: system.inner.drift(),
    })
}

impl DriveSwing {
    /// The engine state at `t` (dense output), into `state`.
    pub fn state_at(&self, model: &GolferModel, t: f64, state: &mut State, y: &mut [f64]) {
        let nq = model.multibody.nq();
        self.solution
            .interpolate(t.clamp(0.0, self.solution.t), y)
            .expect("t inside the integrated span");
        state.t = t;
        state.q.as_mut_slice().copy_from_slice(&y[..nq]);
        state.v.as_mut_slice().copy_from_slice(&y[nq..]);
    }
}
