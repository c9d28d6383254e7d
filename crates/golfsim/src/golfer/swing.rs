//! The swing (02-golfer.md, 06-drive-and-optimization.md step 3): from the address at rest
//! (generators from zero, gravity from `t = 0`) through the backswing and the downswing with
//! the twelve generators switched by the timings, until the clubhead's CG passes its lowest
//! point in the downswing or a time limit, with projection drift control of the torso loop.
//!
//! Events on the continuous solution:
//! - **top of the backswing**: the club's angular velocity about the torso axis changes sign
//!   (09-interface.md), negative to positive. It is armed once the club has turned back faster
//!   than [`SwingOptions::top_arming_radps`], so the first instants at rest cannot trigger it;
//! - **lowest point**: after the top, the head CG's vertical velocity crosses zero upwards
//!   (terminal).
//!
//! The tempo is `t_top / (t_lowest - t_top)` (the lowest point stands in for the impact
//! candidate until the ball is placed by the drive).

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use nalgebra::{DVector, Matrix3, Vector3};

use super::address::AddressPose;
use super::model::{GolferError, GolferJointTorques, GolferModel, Skeleton};
use super::{Dof, GolferTorques};
use crate::multibody::{DriftReport, MultibodySystem, Scratch, State};
use crate::ode::{integrate, EventDirection, OdeSystem, Record, SolverOptions, SolverStats};

/// Integration options of a swing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingOptions {
    /// Relative tolerance. Default 1e-9.
    pub rtol: f64,
    /// Absolute tolerance (radians and rad/s). Default 1e-9.
    pub atol: f64,
    /// Largest step [s] (also the coarsest history spacing). Default 1e-3.
    pub max_step_s: f64,
    /// The swing stops here if the clubhead has not passed its lowest point [s]. Default 2.0.
    pub time_limit_s: f64,
    /// The top-of-backswing event is armed once the club turns back (about `-a_T`) faster
    /// than this [rad/s]. Default 0.5.
    pub top_arming_radps: f64,
}

impl Default for SwingOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-9,
            max_step_s: 1e-3,
            time_limit_s: 2.0,
            top_arming_radps: 0.5,
        }
    }
}

/// Why the swing stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SwingStop {
    /// The head CG passed its lowest point in the downswing.
    LowestPoint {
        /// [s]
        t_s: f64,
    },
    /// The time limit was reached first.
    TimeLimit {
        /// [s]
        t_s: f64,
    },
}

/// One recorded instant (every accepted step, and the events).
#[derive(Clone, Debug, PartialEq)]
pub struct SwingSample {
    /// Time [s].
    pub t_s: f64,
    /// Engine configuration.
    pub q: Vec<f64>,
    /// Engine velocities.
    pub v: Vec<f64>,
    /// The six joint angles [rad], `[dof.index()]`.
    pub angles_rad: [f64; 6],
    /// The six joint velocities [rad/s].
    pub velocities_radps: [f64; 6],
    /// Active (generator) torques [N m].
    pub active_nm: [f64; 6],
    /// Passive torques [N m].
    pub passive_nm: [f64; 6],
    /// X-factor: torso relative to pelvis, `q_T` [rad].
    pub x_factor_rad: f64,
    /// Grip point [m].
    pub grip_m: [f64; 3],
    /// Grip frame's Y-X-Z Euler angles `R_WG = R_Y(a) R_X(b) R_Z(c)` [rad].
    pub grip_euler_yxz_rad: [f64; 3],
    /// Head CG [m].
    pub head_cg_m: [f64; 3],
    /// Head CG velocity [m/s].
    pub head_cg_velocity_mps: [f64; 3],
    /// Lowest sole point height above the ground [m].
    pub sole_height_m: f64,
    /// Club angular velocity about the torso axis [rad/s].
    pub club_rate_about_torso_axis_radps: f64,
    /// Torso-loop position residual [m].
    pub constraint_residual_m: f64,
    /// The stick figure.
    pub skeleton: Skeleton,
}

impl SwingSample {
    /// Head CG speed [m/s].
    pub fn club_speed_mps(&self) -> f64 {
        Vector3::from(self.head_cg_velocity_mps).norm()
    }
}

/// Summary numbers of a swing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingSummary {
    /// Top of the backswing [s], if reached.
    pub top_of_backswing_time_s: Option<f64>,
    /// The head's lowest point in the downswing [s], if reached.
    pub lowest_point_time_s: Option<f64>,
    /// `t_top / (t_lowest - t_top)`.
    pub tempo: Option<f64>,
    /// Largest head CG speed up to the stop [m/s].
    pub peak_club_speed_mps: f64,
    /// When it occurs [s].
    pub peak_club_speed_time_s: f64,
    /// Head CG speed at the stop [m/s].
    pub final_club_speed_mps: f64,
    /// Head CG height at the stop [m].
    pub final_head_cg_height_m: f64,
    /// Lowest sole point's height at the stop [m].
    pub final_sole_height_m: f64,
    /// Largest torso-loop residual over the recorded samples (after projection) [m].
    pub max_constraint_residual_m: f64,
    /// Largest residual seen before projection [m].
    pub max_drift_before_projection_m: f64,
}

/// A simulated swing.
#[derive(Clone, Debug, PartialEq)]
pub struct Swing {
    /// Every accepted step and the events, in time order.
    pub samples: Vec<SwingSample>,
    /// Why it stopped.
    pub stop: SwingStop,
    /// The summary.
    pub summary: SwingSummary,
    /// Projection statistics.
    pub drift: DriftReport,
    /// Integrator work.
    pub stats: SolverStats,
}

/// The swing as an ODE system: the engine system plus the top and lowest-point gates.
struct SwingSystem<'m> {
    inner: MultibodySystem<'m>,
    model: &'m GolferModel,
    state: State,
    scratch: Scratch,
    arming_radps: f64,
    armed: bool,
    downswing: bool,
}

impl SwingSystem<'_> {
    /// `(club rate about the torso axis, head CG vertical velocity)`.
    fn rates(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        let nq = self.model.multibody.nq();
        self.state.t = t;
        self.state.q.as_mut_slice().copy_from_slice(&y[..nq]);
        self.state.v.as_mut_slice().copy_from_slice(&y[nq..]);
        let c = self.model.club_kinematics(&self.state, &mut self.scratch);
        (
            c.club_angular_velocity_W
                .dot(&self.model.geometry.torso_axis_W),
            c.head_cg_velocity_W.z,
        )
    }
}

impl OdeSystem for SwingSystem<'_> {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.inner.rhs(t, y, dydt);
    }
    fn event_count(&self) -> usize {
        2
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        let (w, vz) = self.rates(t, y);
        g[0] = if self.downswing {
            1.0
        } else if self.armed {
            w
        } else {
            -1.0
        };
        g[1] = if self.downswing { vz } else { -1.0 };
    }
    fn event_direction(&self, _index: usize) -> EventDirection {
        EventDirection::Rising
    }
    fn event_terminal(&self, index: usize) -> bool {
        index == 1
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> bool {
        let changed = self.inner.after_step(t, y);
        let (w, _) = self.rates(t, y);
        if !self.armed && w < -self.arming_radps {
            self.armed = true;
        } else if self.armed && !self.downswing && w > 0.0 {
            self.downswing = true;
        }
        changed
    }
}

/// Y-X-Z Euler angles of `R = R_Y(a) R_X(b) R_Z(c)` [rad].
pub fn euler_yxz(r: &Matrix3<f64>) -> [f64; 3] {
    [
        r[(0, 2)].atan2(r[(2, 2)]),
        (-r[(1, 2)]).clamp(-1.0, 1.0).asin(),
        r[(1, 0)].atan2(r[(1, 1)]),
    ]
}

impl GolferModel {
    /// Everything recorded about one instant.
    pub fn sample(
        &self,
        torques: &GolferTorques,
        state: &State,
        scratch: &mut Scratch,
    ) -> SwingSample {
        let residual = self
            .multibody
            .constraint_residual(state, scratch)
            .position_m;
        let c = self.club_kinematics(state, scratch);
        let skeleton = self.skeleton_from(scratch);
        let q = state.q.as_slice();
        let v = state.v.as_slice();
        let angles = self.dof_angles(q);
        let rates = self.dof_velocities(v);
        let active = Dof::ALL.map(|d| torques.active_torque_nm(d, state.t, rates[d.index()]));
        let passive =
            Dof::ALL.map(|d| torques.passive_torque_nm(d, angles[d.index()], rates[d.index()]));
        SwingSample {
            t_s: state.t,
            q: q.to_vec(),
            v: v.to_vec(),
            angles_rad: angles,
            velocities_radps: rates,
            active_nm: active,
            passive_nm: passive,
            x_factor_rad: angles[Dof::Torso.index()],
            grip_m: c.grip_W.into(),
            grip_euler_yxz_rad: euler_yxz(&c.R_WG),
            head_cg_m: c.head_cg_W.into(),
            head_cg_velocity_mps: c.head_cg_velocity_W.into(),
            sole_height_m: c.lowest_sole_W.z,
            club_rate_about_torso_axis_radps: c
                .club_angular_velocity_W
                .dot(&self.geometry.torso_axis_W),
            constraint_residual_m: residual,
            skeleton,
        }
    }

    /// The multibody system of a swing driven by `torques` (generators and passive) and its
    /// initial ODE state: `address` at rest, projected onto the constraints (shared with
    /// `drive::swing`).
    pub(crate) fn swing_start(
        &self,
        torques: &GolferTorques,
        address: &AddressPose,
    ) -> Result<(MultibodySystem<'_>, Vec<f64>), GolferError> {
        let mb = &self.multibody;
        let mut inner = MultibodySystem::new(mb);
        inner
            .elements
            .push(Box::new(GolferJointTorques::new(self, *torques)));
        let mut start = State {
            t: 0.0,
            q: address.q.clone(),
            v: DVector::zeros(mb.nv()),
        };
        mb.project(&mut start, &mut mb.scratch())?;
        let y0 = inner.y_from_state(&start);
        Ok((inner, y0))
    }

    /// Simulates a swing from `address` at rest with `torques` (generators and passive).
    pub fn simulate_swing(
        &self,
        torques: &GolferTorques,
        address: &AddressPose,
        options: &SwingOptions,
    ) -> Result<Swing, GolferError> {
        let mb = &self.multibody;
        let (inner, y0) = self.swing_start(torques, address)?;
        let mut system = SwingSystem {
            inner,
            model: self,
            state: mb.state(),
            scratch: mb.scratch(),
            arming_radps: options.top_arming_radps,
            armed: false,
            downswing: false,
        };
        let solver = SolverOptions {
            rtol: options.rtol,
            atol: options.atol,
            max_step_s: options.max_step_s,
            record: Record::Steps,
            ..Default::default()
        };
        let solution = integrate(&mut system, 0.0, &y0, options.time_limit_s, &solver);
        if let Some(e) = system.inner.error() {
            return Err(e.clone().into());
        }
        let solution = solution?;
        let drift = system.inner.drift();
        let top = solution.events.iter().find(|e| e.index == 0);
        let lowest = solution.events.iter().find(|e| e.index == 1);
        let mut scratch = mb.scratch();
        let mut points: Vec<(f64, &[f64])> = solution
            .samples
            .iter()
            .map(|(t, y)| (*t, y.as_slice()))
            .collect();
        if let Some(e) = top {
            let at = points.partition_point(|(t, _)| *t < e.t);
            points.insert(at, (e.t, e.y.as_slice()));
        }
        let samples: Vec<SwingSample> = points
            .iter()
            .map(|(t, y)| {
                let s = system.inner.state_from_y(*t, y);
                self.sample(torques, &s, &mut scratch)
            })
            .collect();
        let stop = match lowest {
            Some(e) => SwingStop::LowestPoint { t_s: e.t },
            None => SwingStop::TimeLimit { t_s: solution.t },
        };
        let (peak_i, peak) = samples
            .iter()
            .enumerate()
            .map(|(i, s)| (i, s.club_speed_mps()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let last = samples.last().expect("at least the initial sample");
        let top_t = top.map(|e| e.t);
        let low_t = lowest.map(|e| e.t);
        let summary = SwingSummary {
            top_of_backswing_time_s: top_t,
            lowest_point_time_s: low_t,
            tempo: match (top_t, low_t) {
                (Some(a), Some(b)) => Some(a / (b - a)),
                _ => None,
            },
            peak_club_speed_mps: peak,
            peak_club_speed_time_s: samples[peak_i].t_s,
            final_club_speed_mps: last.club_speed_mps(),
            final_head_cg_height_m: last.head_cg_m[2],
            final_sole_height_m: last.sole_height_m,
            max_constraint_residual_m: samples
                .iter()
                .fold(0.0f64, |m, s| m.max(s.constraint_residual_m)),
            max_drift_before_projection_m: drift.max_before_projection.position_m,
        };
        Ok(Swing {
            samples,
            stop,
            summary,
            drift,
            stats: solution.stats,
        })
    }
}
