//! Grip-driven swings (03-club.md, "Three ways to drive the club", 2): the flexible club's
//! grip frame `G` follows a prescribed 6-DOF motion (cubic splines through a
//! [`GripKinematics`] series); the shaft first settles under gravity with the grip held at the
//! first pose; outputs are the deflections at the hosel relative to `G`, the clubhead delivery
//! and the grip force and torque that impose the motion (inverse dynamics).
//!
//! The club is [`ClubAssembly::alone`] on a prescribed grip joint: the Ritz beam, the segment
//! chain or the rigid shaft (any [`crate::club::assembly::ShaftModel`]), so the deflection
//! definitions below are the same for every discretisation:
//!
//! - **lead** and **droop**: the hosel point `K` (where the shaft axis enters the head) in
//!   `G`, minus its undeflected position: lead along `X_G` (forward, the swing direction),
//!   droop along `Y_G` (towards toe-down);
//! - **twist**: the rotation of the head relative to `G` (against its undeflected
//!   orientation) decomposed into a swing and a twist about `Z_G` (swing-twist decomposition
//!   of the relative quaternion), positive by the right-hand rule about `Z_G` (up the shaft):
//!   for a right-hander's club a positive twist opens the face;
//! - **grip force and torque**: the spatial force that the prescribed joint (the hand)
//!   exerts on the club, about the grip point, in world and in `G` components, from the
//!   engine's joint reactions after forward dynamics (the inverse dynamics of the imposed
//!   motion).

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use std::sync::Arc;

use nalgebra::{DVector, Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::chain::ChainJoints;
use super::grip_kinematics::GripKinematics;
use crate::club::assembly::{
    static_equilibrium, AttachedClub, ClubAssembly, ShaftModel, StaticsError,
};
use crate::impact::{Delivery, HeadState};
use crate::multibody::{
    Inputs, JointKind, Multibody, MultibodyError, MultibodySystem, PoseSample, PoseSpline,
    PoseTrajectory, PrescribedMotion, Scratch, State,
};
use crate::ode::{
    integrate, MethodChoice, OdeSystem, Record, Solution, SolverError, SolverOptions,
};
use crate::search::brent_maximise;

/// Options of a grip-driven run.
#[derive(Clone, Debug, PartialEq)]
pub struct GripDrivenOptions {
    /// Relative tolerance of the integration. Default 1e-4 (converged: halving it and `atol`
    /// moves the example swing's delivery by under 0.01 km/h and 0.01 deg, docs/shaft.md).
    pub rtol: f64,
    /// Absolute tolerance (elastic coordinates in m and rad, their rates). Default 1e-8.
    pub atol: f64,
    /// Integration method. Default `auto`: SDIRK4 when the shaft has a stiff mode
    /// ([`ClubAssembly::stiffest_elastic_rate_per_s`] above [`crate::ode::STIFF_RATE_PER_S`]:
    /// `u0222` and up, the chain), else Dormand-Prince 5(4). The stiffness-proportional damping makes the
    /// higher shaft modes overdamped and stiff (docs/shaft.md).
    pub method: MethodChoice,
    /// Spacing of the recorded history [s]. Default 2e-3 (500 Hz, the rate of a motion
    /// capture). The extremes and peak loads are located on the continuous solution around
    /// their samples, so they do not depend on it while it resolves which local extreme is
    /// the global one (10 ms and finer on the example swing); the delivery is bracketed on
    /// the history and then located on the continuous solution.
    pub sample_dt_s: f64,
    /// When the delivery is taken.
    pub delivery_at: DeliveryAt,
    /// Gravity in the world [m/s^2]. Default `(0, 0, -9.81)`.
    pub gravity_mps2: [f64; 3],
}

impl Default for GripDrivenOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-4,
            atol: 1e-8,
            method: MethodChoice::Auto,
            sample_dt_s: 2e-3,
            delivery_at: DeliveryAt::LowestPoint,
            gravity_mps2: [0.0, 0.0, -9.81],
        }
    }
}

/// When the delivery is taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DeliveryAt {
    /// Where the head CG is lowest after its highest point (the downswing's lowest point),
    /// located as the upward zero of its vertical velocity on the continuous solution; the
    /// end of the motion if the head is still descending there.
    LowestPoint,
    /// At this time [s] (inside the motion's time span).
    Time(f64),
}

/// The most history samples a run records (about 50 MB of samples; a 1 s motion at 5 us):
/// a finer `sample_dt_s` is an error, not an allocation that fails.
pub const MAX_HISTORY_SAMPLES: usize = 200_000;

/// Why a grip-driven run failed.
#[derive(Debug, thiserror::Error)]
pub enum GripDrivenError {
    /// The model could not be built or evaluated.
    #[error("grip-driven: {0}")]
    Model(#[from] MultibodyError),
    /// The shaft did not settle.
    #[error("grip-driven: settling under gravity at the first pose: {0}")]
    Statics(#[from] StaticsError),
    /// The integration failed.
    #[error("grip-driven: {0}")]
    Solver(#[from] SolverError),
    /// A bad option.
    #[error("grip-driven: {field} = {value}: {rule}")]
    Invalid {
        /// The option.
        field: String,
        /// Its value.
        value: String,
        /// The rule.
        rule: String,
    },
}

/// The grip's motion: held at the first pose (zero rates) before the first time, the splines
/// from then on.
#[derive(Clone, Debug)]
pub struct HeldSpline {
    spline: PoseSpline,
    t0_s: f64,
}

impl HeldSpline {
    /// The motion of `kinematics`' splines, held before its first time.
    pub fn new(kinematics: &GripKinematics) -> Result<Self, MultibodyError> {
        Ok(Self {
            spline: kinematics.spline()?,
            t0_s: kinematics.times_s[0],
        })
    }
}

impl PoseTrajectory for HeldSpline {
    fn sample(&self, t_s: f64) -> PoseSample {
        if t_s < self.t0_s {
            let s = self.spline.sample(self.t0_s);
            PoseSample {
                velocity_mps: Vector3::zeros(),
                acceleration_mps2: Vector3::zeros(),
                angular_velocity_radps: Vector3::zeros(),
                angular_acceleration_radps2: Vector3::zeros(),
                ..s
            }
        } else {
            self.spline.sample(t_s)
        }
    }
}

/// The engine system with a progress report after every accepted step.
struct Reporting<'m, 'p> {
    inner: MultibodySystem<'m>,
    progress: &'p dyn Fn(f64),
}

impl OdeSystem for Reporting<'_, '_> {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.inner.rhs(t, y, dydt);
    }
    fn prepare_w(&mut self, t: f64, y: &[f64]) -> bool {
        self.inner.prepare_w(t, y)
    }
    fn solve_w(&mut self, h_gamma: f64, b: &mut [f64]) {
        self.inner.solve_w(h_gamma, b);
    }
    fn after_step(&mut self, t: f64, y: &mut [f64]) -> bool {
        let changed = self.inner.after_step(t, y);
        (self.progress)(t);
        changed
    }
}

/// A compiled grip-driven club: the assembled club on a prescribed grip joint.
pub struct GripDrivenClub {
    assembly: ClubAssembly,
    model: Multibody,
    club: AttachedClub,
    elastic: Vec<(usize, usize)>,
    t_span_s: (f64, f64),
    /// Undeflected hosel point in `G` [m].
    p_G_hosel0: Vector3<f64>,
    /// Undeflected head orientation in `G`.
    R_GH0: Matrix3<f64>,
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct GripDrivenSample {
    /// Time [s].
    pub t_s: f64,
    /// Lead at the hosel, along `X_G` [m].
    pub lead_m: f64,
    /// Droop at the hosel, along `Y_G` [m].
    pub droop_m: f64,
    /// Twist of the head about `Z_G` [rad].
    pub twist_rad: f64,
    /// Grip point in the world [m].
    pub grip_m: [f64; 3],
    /// Force of the hand on the club, world components [N].
    pub grip_force_world_n: [f64; 3],
    /// Torque of the hand on the club about the grip point, world components [N m].
    pub grip_torque_world_nm: [f64; 3],
    /// The same force in `G` components [N].
    pub grip_force_grip_n: [f64; 3],
    /// The same torque in `G` components [N m].
    pub grip_torque_grip_nm: [f64; 3],
    /// Power of the hand on the club, `F . v_grip + M . w_G` [W].
    pub grip_power_w: f64,
    /// Head CG in the world [m].
    pub head_cg_m: [f64; 3],
    /// Head CG velocity [m/s].
    pub head_cg_velocity_mps: [f64; 3],
    /// Kinetic energy of the club [J].
    pub kinetic_j: f64,
    /// Gravitational potential energy of the club [J].
    pub gravitational_j: f64,
    /// Strain energy of the shaft [J].
    pub strain_j: f64,
}

/// Where the delivery was taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DeliveryInstant {
    /// The downswing's lowest point of the head CG [s].
    LowestPoint(f64),
    /// The end of the motion, the head still descending [s].
    EndOfMotion(f64),
    /// The requested time [s].
    Requested(f64),
}

impl DeliveryInstant {
    /// The time [s].
    pub fn time_s(&self) -> f64 {
        match *self {
            DeliveryInstant::LowestPoint(t)
            | DeliveryInstant::EndOfMotion(t)
            | DeliveryInstant::Requested(t) => t,
        }
    }
    /// A short description.
    pub fn describe(&self) -> &'static str {
        match self {
            DeliveryInstant::LowestPoint(_) => "lowest point of the head CG",
            DeliveryInstant::EndOfMotion(_) => "end of the motion (head still descending)",
            DeliveryInstant::Requested(_) => "requested time",
        }
    }
}

/// Extremes of a history: `(min, time, max, time)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// Smallest value.
    pub min: f64,
    /// Its time [s].
    pub min_t_s: f64,
    /// Largest value.
    pub max: f64,
    /// Its time [s].
    pub max_t_s: f64,
}

impl Extremes {
    /// The indices of the smallest and the largest `f` over `samples` (the first of equals).
    fn sample_indices(
        samples: &[GripDrivenSample],
        f: impl Fn(&GripDrivenSample) -> f64,
    ) -> (usize, usize) {
        let first = f(&samples[0]);
        let ((mut lo, mut lo_v), (mut hi, mut hi_v)) = ((0, first), (0, first));
        for (i, s) in samples.iter().enumerate().skip(1) {
            let x = f(s);
            if x < lo_v {
                (lo, lo_v) = (i, x);
            }
            if x > hi_v {
                (hi, hi_v) = (i, x);
            }
        }
        (lo, hi)
    }
    /// The larger magnitude of the two.
    pub fn peak_abs(&self) -> f64 {
        self.min.abs().max(self.max.abs())
    }
}

/// A grip-driven run.
#[derive(Clone, Debug)]
pub struct GripDrivenRun {
    /// The history at the sample spacing, from the first time to the last (or to the
    /// requested delivery time if later samples are not needed: always the whole motion).
    pub samples: Vec<GripDrivenSample>,
    /// The settled state at the first pose: deflections under gravity.
    pub settled: GripDrivenSample,
    /// Newton iterations of the settling.
    pub settle_iterations: usize,
    /// The delivery's instant.
    pub delivery_instant: DeliveryInstant,
    /// The sample at the delivery.
    pub at_delivery: GripDrivenSample,
    /// The clubhead delivery (impact location: a ball touching the face at CF; it has no
    /// meaning without a ball).
    pub delivery: Delivery,
    /// Extremes of lead, droop and twist over the run.
    pub lead: Extremes,
    /// Droop extremes.
    pub droop: Extremes,
    /// Twist extremes.
    pub twist: Extremes,
    /// Peak magnitude of the grip force [N] and its time [s] (world frame; the grip
    /// frame's is the same magnitude).
    pub peak_grip_force_n: (f64, f64),
    /// Peak magnitude of the grip torque about the grip point [N m] and its time [s].
    pub peak_grip_torque_nm: (f64, f64),
    /// Accepted, rejected steps and work of the integrator.
    pub stats: crate::ode::SolverStats,
    /// The shaft's flexible length (clamp to hosel entry) [m].
    pub flexible_length_m: f64,
    /// Grip speed and angular speed at the first time `(m/s, rad/s)`: the shaft starts
    /// settled with zero elastic rates, exact only for a motion that starts at rest.
    pub initial_grip_rates: (f64, f64),
}

impl GripDrivenRun {
    /// Warnings about the run's validity: hosel deflections beyond 10 % of the flexible
    /// length leave the moderate-deflection range of the Ritz kinematics (second order in the
    /// slopes; docs/shaft.md).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let (v, w) = self.initial_grip_rates;
        if v > 0.01 || w > 0.1 {
            out.push(format!(
                "the grip moves at the first time ({v:.3} m/s, {w:.3} rad/s): the shaft starts \
                 from its static shape with zero elastic rates, as if the motion started at rest"
            ));
        }
        let peak = self.lead.peak_abs().max(self.droop.peak_abs());
        let ratio = peak / self.flexible_length_m;
        if ratio > 0.1 {
            out.push(format!(
                "peak hosel deflection {peak:.3} m is {:.0} % of the shaft's flexible length \
                 {:.3} m: beyond the moderate-deflection range of the beam model (10 %); \
                 the grip motion may be too violent for a real shaft",
                100.0 * ratio,
                self.flexible_length_m
            ));
        }
        out
    }
}

impl GripDrivenClub {
    /// The club of `assembly` driven by `kinematics` (splines held before the first time).
    pub fn new(
        assembly: &ClubAssembly,
        kinematics: &GripKinematics,
        gravity_mps2: [f64; 3],
    ) -> Result<Self, GripDrivenError> {
        Self::with_trajectory(
            assembly,
            Arc::new(HeldSpline::new(kinematics)?),
            kinematics.time_span_s(),
            gravity_mps2,
        )
    }

    /// The club of `assembly` with its grip frame on any smooth `trajectory` (world pose of
    /// `G`), run over `t_span_s`; the shaft settles with the grip held at the pose of
    /// `trajectory` one second before the start (a trajectory at rest before its start, as
    /// [`HeldSpline`] and [`SwingLikeGrip`] are).
    pub fn with_trajectory(
        assembly: &ClubAssembly,
        trajectory: Arc<dyn PoseTrajectory>,
        t_span_s: (f64, f64),
        gravity_mps2: [f64; 3],
    ) -> Result<Self, GripDrivenError> {
        let (d, club) = assembly.alone(
            JointKind::Prescribed {
                motion: PrescribedMotion::Custom(trajectory),
            },
            &Vector3::zeros(),
            &Matrix3::identity(),
            gravity_mps2,
        );
        let model = Multibody::with_flexible_bodies(&d, &club.flexible)?;
        let elastic = club.elastic_indices(&model)?;
        let rigid = assembly.rigid();
        Ok(Self {
            assembly: assembly.clone(),
            model,
            elastic,
            t_span_s,
            p_G_hosel0: rigid.points.hosel - rigid.points.grip,
            R_GH0: rigid.R_GH,
            club,
        })
    }

    /// The compiled multibody model.
    pub fn model(&self) -> &Multibody {
        &self.model
    }

    /// The motion's time span [s].
    pub fn time_span_s(&self) -> (f64, f64) {
        self.t_span_s
    }

    /// `(q, v)` indices of the shaft's elastic coordinates.
    pub fn elastic_indices(&self) -> &[(usize, usize)] {
        &self.elastic
    }

    /// The settled state at the first pose: the grip held still (zero rates), gravity, the
    /// elastic coordinates at static equilibrium.
    pub fn settle(&self) -> Result<(State, usize), GripDrivenError> {
        let probe = State {
            t: self.t_span_s.0 - 1.0,
            q: self.model.neutral_configuration(),
            v: DVector::zeros(self.model.nv()),
        };
        let eq = static_equilibrium(&self.model, &probe, &self.elastic, &[])?;
        let mut st = eq.state;
        st.t = self.t_span_s.0;
        Ok((st, eq.iterations))
    }

    /// Everything recorded at `state` (forward dynamics, joint reactions, energy).
    pub fn sample(
        &self,
        state: &State,
        scratch: &mut Scratch,
    ) -> Result<GripDrivenSample, GripDrivenError> {
        let h = &self.club.handle;
        let inputs = Inputs {
            joint_forces: None,
            elements: &[],
        };
        self.model.forward_dynamics(state, &inputs, scratch)?;
        let reaction = self.model.joint_reactions(state, &inputs, scratch)?[h.grip_body];
        let kin = &scratch.kinematics;
        let gb = Some(h.grip_body);
        let R_WG = kin.body_rotation(gb) * h.R_BG;
        let p_W_grip = kin.point_position(gb, &h.p_B_grip);
        let v_W_grip = kin.point_velocity(gb, &h.p_B_grip);
        let w_W_G = kin.body_angular_velocity(gb);
        let origin = kin.point_position(gb, &Vector3::zeros());
        // The reaction is about the grip body's origin: shift it to the grip point.
        let force = reaction.force;
        let torque = reaction.moment - (p_W_grip - origin).cross(&force);
        let hb = Some(h.head_body);
        let p_W_cg = kin.point_position(hb, &h.points.head_cg);
        let v_W_cg = kin.point_velocity(hb, &h.points.head_cg);
        let [lead, droop, twist] = self.deflections(scratch);
        let power = force.dot(&v_W_grip) + torque.dot(&w_W_G);
        let energy = self.model.energy_at_kinematics(state, scratch);
        Ok(GripDrivenSample {
            t_s: state.t,
            lead_m: lead,
            droop_m: droop,
            twist_rad: twist,
            grip_m: p_W_grip.into(),
            grip_force_world_n: force.into(),
            grip_torque_world_nm: torque.into(),
            grip_force_grip_n: (R_WG.transpose() * force).into(),
            grip_torque_grip_nm: (R_WG.transpose() * torque).into(),
            grip_power_w: power,
            head_cg_m: p_W_cg.into(),
            head_cg_velocity_mps: v_W_cg.into(),
            kinetic_j: energy.kinetic_j,
            gravitational_j: energy.gravitational_j,
            strain_j: energy.elastic_j,
        })
    }

    /// Lead, droop [m] and twist [rad] of the hosel relative to the grip frame from the
    /// kinematics in `scratch` (after [`Multibody::kinematics`] or the forward dynamics).
    fn deflections(&self, scratch: &Scratch) -> [f64; 3] {
        let h = &self.club.handle;
        let kin = &scratch.kinematics;
        let gb = Some(h.grip_body);
        let R_WG = kin.body_rotation(gb) * h.R_BG;
        let p_W_grip = kin.point_position(gb, &h.p_B_grip);
        let hb = Some(h.head_body);
        let p_W_hosel = kin.point_position(hb, &h.points.hosel);
        let R_WH = kin.body_rotation(hb) * h.R_BH;
        let d_G = R_WG.transpose() * (p_W_hosel - p_W_grip) - self.p_G_hosel0;
        let R_rel = R_WG.transpose() * R_WH * self.R_GH0.transpose();
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(R_rel));
        let twist = 2.0 * q.k.atan2(q.w);
        let twist = if twist > std::f64::consts::PI {
            twist - 2.0 * std::f64::consts::PI
        } else if twist < -std::f64::consts::PI {
            twist + 2.0 * std::f64::consts::PI
        } else {
            twist
        };
        [d_G.x, d_G.y, twist]
    }

    /// The extremes of lead, droop and twist on the continuous solution, and the peak
    /// magnitudes of the grip force and torque: each sampled extreme refined by
    /// [`refine_max`] between its neighbouring samples (kinematics only for the
    /// deflections, the inverse dynamics for the loads), so they do not depend on the
    /// history's spacing.
    fn refined_extremes(
        &self,
        sol: &Solution,
        samples: &[GripDrivenSample],
        y: &mut [f64],
        scratch: &mut Scratch,
    ) -> Result<RefinedExtremes, GripDrivenError> {
        // Sample `i` of an extreme and its neighbours (the history's ends stand in for a
        // missing neighbour), as (time, value) under `f`.
        let around = |i: usize, f: &dyn Fn(&GripDrivenSample) -> f64| {
            let at = |s: &GripDrivenSample| (s.t_s, f(s));
            (
                at(&samples[i.saturating_sub(1)]),
                at(&samples[i]),
                at(&samples[(i + 1).min(samples.len() - 1)]),
            )
        };
        let pick = |s: &GripDrivenSample, which: usize| [s.lead_m, s.droop_m, s.twist_rad][which];
        let mut out = [Extremes {
            min: 0.0,
            min_t_s: 0.0,
            max: 0.0,
            max_t_s: 0.0,
        }; 3];
        for (which, e) in out.iter_mut().enumerate() {
            let (lo, hi) = Extremes::sample_indices(samples, |s| pick(s, which));
            for (sign, i) in [(1.0, hi), (-1.0, lo)] {
                let (a, x, b) = around(i, &|s| sign * pick(s, which));
                let (t, f) = refine_max(a, x, b, |t| {
                    let st = self.state_at(sol, t, y)?;
                    self.model.kinematics(&st, scratch);
                    Ok(sign * self.deflections(scratch)[which])
                })?;
                if sign > 0.0 {
                    (e.max, e.max_t_s) = (f, t);
                } else {
                    (e.min, e.min_t_s) = (-f, t);
                }
            }
        }
        let mut loads = [(0.0, 0.0); 2];
        for (which, peak) in loads.iter_mut().enumerate() {
            let norm = |s: &GripDrivenSample| {
                Vector3::from([s.grip_force_world_n, s.grip_torque_world_nm][which]).norm()
            };
            let (_, i) = Extremes::sample_indices(samples, norm);
            let (a, x, b) = around(i, &norm);
            let (t, f) = refine_max(a, x, b, |t| {
                let st = self.state_at(sol, t, y)?;
                Ok(norm(&self.sample(&st, scratch)?))
            })?;
            *peak = (f, t);
        }
        Ok((out, loads))
    }

    /// The shaft's elastic torsion at the hosel entry about `Z_G` [rad] (right-hand rule up
    /// the shaft, the sign of [`GripDrivenSample::twist_rad`]), from the torsion coordinates
    /// themselves rather than from the head's orientation: the Ritz beam's `-phi(L)` (its
    /// section rotation is `R_e3(v') R_e2(-w') R_e1(phi)`, `e1 = -Z_G`), the chain's minus the
    /// sum of its torsion-joint angles (each about its own segment's `e1`); 0 for a rigid
    /// shaft or a chain without torsion joints. The twist of the head's orientation differs
    /// from it by the geometric twist of the bent axis (docs/shaft.md).
    pub fn elastic_twist_rad(&self, state: &State) -> f64 {
        match (self.assembly.model(), self.assembly.ritz_body()) {
            (ShaftModel::Ritz { .. }, Some(body)) => {
                let eta: Vec<f64> = self.elastic.iter().map(|&(iq, _)| state.q[iq]).collect();
                -body.tip(&eta).twist_rad
            }
            (
                ShaftModel::Chain {
                    segments,
                    joints: ChainJoints::BendingTorsion,
                },
                _,
            ) => {
                // The torsion joints' coordinates come last (ClubAssembly's ElasticDofs).
                let n = self.elastic.len();
                -self.elastic[n - segments..]
                    .iter()
                    .map(|&(iq, _)| state.q[iq])
                    .sum::<f64>()
            }
            _ => 0.0,
        }
    }

    /// For the Ritz beam, `I = int_0^L w' v'' ds` at the hosel entry
    /// ([`super::ritz::RitzBeam::bend_twist_coupling_rad`]); 0 for other shaft models. The
    /// Ritz beam's head twist about `Z_G` plus `I` is the twist of a beam whose torsion strain
    /// is the exact `e1` curvature of its sections (docs/shaft.md).
    pub fn bend_twist_coupling_rad(&self, state: &State) -> f64 {
        self.assembly.ritz_body().map_or(0.0, |body| {
            let eta: Vec<f64> = self.elastic.iter().map(|&(iq, _)| state.q[iq]).collect();
            let beam = body.beam();
            beam.bend_twist_coupling_rad(beam.length_m(), &eta)
        })
    }

    /// The head's state at `state` (for [`Delivery::from_state`]).
    pub fn head_state(&self, state: &State, scratch: &mut Scratch) -> HeadState {
        let h = &self.club.handle;
        self.model.kinematics(state, scratch);
        let kin = &scratch.kinematics;
        let hb = Some(h.head_body);
        let R_WH = kin.body_rotation(hb) * h.R_BH;
        HeadState {
            p_WG: kin.point_position(hb, &h.points.head_cg),
            v_WG: kin.point_velocity(hb, &h.points.head_cg),
            R_WH: Rotation3::from_matrix_unchecked(R_WH),
            w_WH: kin.body_angular_velocity(hb),
        }
    }

    /// The clubhead delivery at `state`, with a ball touching the face at CF along the face
    /// normal (the impact location is then zero).
    pub fn delivery(&self, state: &State, scratch: &mut Scratch) -> Delivery {
        let head = self.assembly.head();
        let hs = self.head_state(state, scratch);
        let R_WC = hs.R_WH * head.R_HC;
        let p_W_cf = hs.p_WG - hs.R_WH * head.p_HG;
        let p_WB = p_W_cf + R_WC * Vector3::x() * crate::ball::BallParams::default().radius_m();
        Delivery::from_state(head, &hs, &p_WB)
    }

    /// The integrated solution (dense) from the settled state over the motion's span, and the
    /// settled state with its Newton iterations.
    pub fn integrate(
        &self,
        options: &GripDrivenOptions,
        progress: &dyn Fn(f64),
    ) -> Result<(Solution, State, usize), GripDrivenError> {
        let (start, iterations) = self.settle()?;
        let mut sys = Reporting {
            inner: MultibodySystem::new(&self.model),
            progress,
        };
        let y0 = sys.inner.y_from_state(&start);
        let solver = SolverOptions {
            rtol: options.rtol,
            atol: options.atol,
            method: options
                .method
                .resolve(self.assembly.stiffest_elastic_rate_per_s()),
            record: Record::Dense,
            ..Default::default()
        };
        let sol = integrate(&mut sys, self.t_span_s.0, &y0, self.t_span_s.1, &solver);
        if let Some(e) = sys.inner.error() {
            return Err(e.clone().into());
        }
        Ok((sol?, start, iterations))
    }

    /// The state of the dense solution `sol` (from [`Self::integrate`]) at time `t`; `y` is
    /// scratch of length `nq + nv`.
    pub fn state_at(
        &self,
        sol: &Solution,
        t: f64,
        y: &mut [f64],
    ) -> Result<State, GripDrivenError> {
        sol.interpolate(t, y)?;
        let nq = self.model.nq();
        Ok(State {
            t,
            q: DVector::from_column_slice(&y[..nq]),
            v: DVector::from_column_slice(&y[nq..]),
        })
    }

    /// Runs the motion: settle, integrate, record, find the delivery.
    pub fn simulate(&self, options: &GripDrivenOptions) -> Result<GripDrivenRun, GripDrivenError> {
        self.simulate_with_progress(options, &|_| {})
    }

    /// [`Self::simulate`], calling `progress(t)` after every accepted integration step.
    pub fn simulate_with_progress(
        &self,
        options: &GripDrivenOptions,
        progress: &dyn Fn(f64),
    ) -> Result<GripDrivenRun, GripDrivenError> {
        let (t0, t1) = self.t_span_s;
        let invalid = |field: &str, value: String, rule: String| GripDrivenError::Invalid {
            field: field.into(),
            value,
            rule,
        };
        if !(options.sample_dt_s > 0.0 && options.sample_dt_s.is_finite()) {
            let rule = "must be finite and > 0".into();
            return Err(invalid(
                "sample_dt_s",
                options.sample_dt_s.to_string(),
                rule,
            ));
        }
        let samples = (t1 - t0) / options.sample_dt_s;
        if samples > MAX_HISTORY_SAMPLES as f64 {
            return Err(invalid(
                "sample_dt_s",
                format!("{:e} s", options.sample_dt_s),
                format!(
                    "gives {samples:.3e} history samples over the motion's {:.4} s; at most \
                     {MAX_HISTORY_SAMPLES} (a spacing of at least {:.3e} s)",
                    t1 - t0,
                    (t1 - t0) / MAX_HISTORY_SAMPLES as f64
                ),
            ));
        }
        // rtol in the impact solver's range (`impact.solver.rtol`), atol below 1e-2: looser
        // tolerances give no solution worth the name.
        if !(options.rtol > 1e-14 && options.rtol < 1e-2) {
            let rule = "must be within (1e-14, 1e-2)".into();
            return Err(invalid("rtol", options.rtol.to_string(), rule));
        }
        if !(options.atol >= 0.0 && options.atol < 1e-2) {
            let rule = "must be within [0, 1e-2)".into();
            return Err(invalid("atol", options.atol.to_string(), rule));
        }
        if let DeliveryAt::Time(t) = options.delivery_at {
            if !(t >= t0 && t <= t1) {
                return Err(GripDrivenError::Invalid {
                    field: "--at".into(),
                    value: format!("{t} s"),
                    rule: format!("must lie inside the motion's time span [{t0}, {t1}] s"),
                });
            }
        }
        let (sol, start, settle_iterations) = self.integrate(options, progress)?;
        let mut scratch = self.model.scratch();
        let settled = self.sample(&start, &mut scratch)?;
        let initial_grip_rates = {
            let h = &self.club.handle;
            let kin = &scratch.kinematics;
            (
                kin.point_velocity(Some(h.grip_body), &h.p_B_grip).norm(),
                kin.body_angular_velocity(Some(h.grip_body)).norm(),
            )
        };
        let n = ((t1 - t0) / options.sample_dt_s).ceil() as usize;
        let mut y = vec![0.0; self.model.nq() + self.model.nv()];
        let mut samples = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = (t0 + k as f64 * options.sample_dt_s).min(t1);
            let st = self.state_at(&sol, t, &mut y)?;
            samples.push(self.sample(&st, &mut scratch)?);
            if t >= t1 {
                break;
            }
        }
        let instant = match options.delivery_at {
            DeliveryAt::Time(t) => DeliveryInstant::Requested(t),
            DeliveryAt::LowestPoint => self.lowest_point(&sol, &samples, &mut y, &mut scratch)?,
        };
        let st = self.state_at(&sol, instant.time_s(), &mut y)?;
        let at_delivery = self.sample(&st, &mut scratch)?;
        let delivery = self.delivery(&st, &mut scratch);
        let ([lead, droop, twist], [peak_force, peak_torque]) =
            self.refined_extremes(&sol, &samples, &mut y, &mut scratch)?;
        Ok(GripDrivenRun {
            lead,
            droop,
            twist,
            peak_grip_force_n: peak_force,
            peak_grip_torque_nm: peak_torque,
            samples,
            settled,
            settle_iterations,
            delivery_instant: instant,
            at_delivery,
            delivery,
            stats: sol.stats,
            initial_grip_rates,
            flexible_length_m: self.assembly.flexible_length_m(),
        })
    }

    /// The head CG's lowest point after its highest point: bracketed on the samples, located
    /// by bisection on the vertical velocity of the continuous solution (to 1e-9 s).
    fn lowest_point(
        &self,
        sol: &Solution,
        samples: &[GripDrivenSample],
        y: &mut [f64],
        scratch: &mut Scratch,
    ) -> Result<DeliveryInstant, GripDrivenError> {
        let z = |s: &GripDrivenSample| s.head_cg_m[2];
        let top = (0..samples.len())
            .max_by(|&a, &b| z(&samples[a]).total_cmp(&z(&samples[b])))
            .expect("at least one sample");
        let low = (top..samples.len())
            .min_by(|&a, &b| z(&samples[a]).total_cmp(&z(&samples[b])))
            .expect("top is a sample");
        let last = samples.len() - 1;
        if low == last {
            return Ok(DeliveryInstant::EndOfMotion(samples[last].t_s));
        }
        if low == top {
            return Ok(DeliveryInstant::LowestPoint(samples[low].t_s));
        }
        let (mut a, mut b) = (samples[low - 1].t_s, samples[low + 1].t_s);
        let h = &self.club.handle;
        let vz = |t: f64, y: &mut [f64], s: &mut Scratch| -> Result<f64, GripDrivenError> {
            let st = self.state_at(sol, t, y)?;
            self.model.kinematics(&st, s);
            Ok(s.kinematics
                .point_velocity(Some(h.head_body), &h.points.head_cg)
                .z)
        };
        let fa = vz(a, y, scratch)?;
        if fa >= 0.0 {
            return Ok(DeliveryInstant::LowestPoint(samples[low].t_s));
        }
        while b - a > 1e-9 {
            let m = 0.5 * (a + b);
            if vz(m, y, scratch)? < 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        Ok(DeliveryInstant::LowestPoint(0.5 * (a + b)))
    }
}

/// Extremes of lead, droop and twist; peak grip force and torque magnitudes with their
/// times.
type RefinedExtremes = ([Extremes; 3], [(f64, f64); 2]);

/// The maximum of `f` on `[a, b]` around the sample `x` (its value `fx`; the ends' values
/// `fa`, `fb`, all three already known from the history) by Brent's search
/// ([`brent_maximise`]) down to a bracket of 1e-7 s, as `(t, f)`; `f` unimodal there (between
/// the samples either side of a sampled extreme). Never below `fx`: the search keeps its
/// best point. The first error of `f` is returned.
fn refine_max(
    (a, fa): (f64, f64),
    (x, fx): (f64, f64),
    (b, fb): (f64, f64),
    mut f: impl FnMut(f64) -> Result<f64, GripDrivenError>,
) -> Result<(f64, f64), GripDrivenError> {
    let mut error = None;
    let best = brent_maximise(
        |t| {
            if t == x {
                return fx;
            }
            if t == a {
                return fa;
            }
            if t == b {
                return fb;
            }
            match f(t) {
                Ok(v) => v,
                Err(e) => {
                    error.get_or_insert(e);
                    f64::NEG_INFINITY
                }
            }
        },
        a,
        b,
        x,
        1e-7,
    );
    match error {
        Some(e) => Err(e),
        None => Ok(best),
    }
}

/// The columns of the history CSV.
pub const HISTORY_COLUMNS: [&str; 29] = [
    "t_s",
    "lead_m",
    "droop_m",
    "twist_deg",
    "grip_x_m",
    "grip_y_m",
    "grip_z_m",
    "grip_force_world_x_n",
    "grip_force_world_y_n",
    "grip_force_world_z_n",
    "grip_torque_world_x_nm",
    "grip_torque_world_y_nm",
    "grip_torque_world_z_nm",
    "grip_force_grip_x_n",
    "grip_force_grip_y_n",
    "grip_force_grip_z_n",
    "grip_torque_grip_x_nm",
    "grip_torque_grip_y_nm",
    "grip_torque_grip_z_nm",
    "grip_power_w",
    "head_cg_x_m",
    "head_cg_y_m",
    "head_cg_z_m",
    "head_cg_vx_mps",
    "head_cg_vy_mps",
    "head_cg_vz_mps",
    "kinetic_j",
    "gravitational_j",
    "strain_j",
];

fn sample_values(s: &GripDrivenSample) -> Vec<f64> {
    let mut v = vec![s.t_s, s.lead_m, s.droop_m, s.twist_rad.to_degrees()];
    for a in [
        s.grip_m,
        s.grip_force_world_n,
        s.grip_torque_world_nm,
        s.grip_force_grip_n,
        s.grip_torque_grip_nm,
    ] {
        v.extend_from_slice(&a);
    }
    v.push(s.grip_power_w);
    v.extend_from_slice(&s.head_cg_m);
    v.extend_from_slice(&s.head_cg_velocity_mps);
    v.extend_from_slice(&[s.kinetic_j, s.gravitational_j, s.strain_j]);
    v
}

/// Writes the history as CSV ([`HISTORY_COLUMNS`]).
pub fn write_history_csv(
    out: &mut dyn std::io::Write,
    samples: &[GripDrivenSample],
) -> std::io::Result<()> {
    writeln!(out, "{}", HISTORY_COLUMNS.join(","))?;
    for s in samples {
        let row: Vec<String> = sample_values(s)
            .iter()
            .map(|x| format!("{x:.9e}"))
            .collect();
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

/// The history as JSON: one array per column of [`HISTORY_COLUMNS`].
pub fn history_json(samples: &[GripDrivenSample]) -> serde_json::Value {
    let rows: Vec<Vec<f64>> = samples.iter().map(sample_values).collect();
    let mut m = serde_json::Map::new();
    for (c, name) in HISTORY_COLUMNS.iter().enumerate() {
        m.insert(
            name.to_string(),
            serde_json::Value::from(rows.iter().map(|r| r[c]).collect::<Vec<f64>>()),
        );
    }
    serde_json::Value::Object(m)
}

fn sample_json(s: &GripDrivenSample) -> serde_json::Value {
    serde_json::json!({
        "t_s": s.t_s,
        "lead_m": s.lead_m,
        "droop_m": s.droop_m,
        "twist_rad": s.twist_rad,
        "grip_force_world_n": s.grip_force_world_n,
        "grip_torque_world_nm": s.grip_torque_world_nm,
        "grip_force_grip_n": s.grip_force_grip_n,
        "grip_torque_grip_nm": s.grip_torque_grip_nm,
        "head_cg_m": s.head_cg_m,
        "head_cg_velocity_mps": s.head_cg_velocity_mps,
    })
}

fn extremes_json(e: &Extremes) -> serde_json::Value {
    serde_json::json!({"min": e.min, "min_t_s": e.min_t_s, "max": e.max, "max_t_s": e.max_t_s})
}

/// The run's summary as JSON (SI units, unit-suffixed keys).
pub fn run_json(run: &GripDrivenRun) -> serde_json::Value {
    serde_json::json!({
        "grip_driven": {
            "settled": sample_json(&run.settled),
            "settle_iterations": run.settle_iterations,
            "lead_m": extremes_json(&run.lead),
            "droop_m": extremes_json(&run.droop),
            "twist_rad": extremes_json(&run.twist),
            "peak_grip_force_n": run.peak_grip_force_n.0,
            "peak_grip_force_t_s": run.peak_grip_force_n.1,
            "peak_grip_torque_nm": run.peak_grip_torque_nm.0,
            "peak_grip_torque_t_s": run.peak_grip_torque_nm.1,
            "delivery_time_s": run.delivery_instant.time_s(),
            "delivery_instant": run.delivery_instant.describe(),
            "at_delivery": sample_json(&run.at_delivery),
            "delivery": serde_json::to_value(&run.delivery).expect("a delivery serialises"),
            "warnings": run.warnings(),
            "steps": run.stats.accepted_steps,
            "rejected_steps": run.stats.rejected_steps,
        }
    })
}

fn delivery_line(run: &GripDrivenRun) -> Vec<crate::plot::RefLine> {
    vec![crate::plot::RefLine::new(
        run.delivery_instant.time_s(),
        "delivery",
    )]
}

/// Lead, droop (mm) and twist (deg) against time.
pub fn deflection_figure(title: &str, run: &GripDrivenRun) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series, SeriesStyle, XyPanel};
    let pts = |f: &dyn Fn(&GripDrivenSample) -> f64| -> Vec<[f64; 2]> {
        run.samples.iter().map(|s| [s.t_s, f(s)]).collect()
    };
    let bend = XyPanel {
        series: vec![
            Series::line("lead (along X_G)", pts(&|s| 1e3 * s.lead_m)),
            Series::line("droop (along Y_G)", pts(&|s| 1e3 * s.droop_m))
                .with_style(SeriesStyle::Dashed),
        ],
        v_lines: delivery_line(run),
        ..XyPanel::new("Deflection at the hosel", "time t [s]", "deflection [mm]")
    };
    let twist = XyPanel {
        series: vec![Series::line(
            "twist about Z_G",
            pts(&|s| s.twist_rad.to_degrees()),
        )],
        v_lines: delivery_line(run),
        ..XyPanel::new("Twist of the head", "time t [s]", "twist [deg]")
    };
    Figure::new(title, vec![Panel::from(bend), Panel::from(twist)])
        .with_columns(2)
        .with_size(1500, 600)
}

/// Grip force and torque in the grip frame against time.
pub fn grip_load_figure(title: &str, run: &GripDrivenRun) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series, SeriesStyle, XyPanel};
    let comp = |f: &dyn Fn(&GripDrivenSample) -> [f64; 3], k: usize| -> Vec<[f64; 2]> {
        run.samples.iter().map(|s| [s.t_s, f(s)[k]]).collect()
    };
    let styles = [SeriesStyle::Line, SeriesStyle::Dashed, SeriesStyle::Line];
    let names = ["X_G", "Y_G", "Z_G"];
    let force = XyPanel {
        series: (0..3)
            .map(|k| {
                Series::line(names[k], comp(&|s| s.grip_force_grip_n, k)).with_style(styles[k])
            })
            .collect(),
        v_lines: delivery_line(run),
        ..XyPanel::new(
            "Grip force on the club (grip frame)",
            "time t [s]",
            "force [N]",
        )
    };
    let torque = XyPanel {
        series: (0..3)
            .map(|k| {
                Series::line(names[k], comp(&|s| s.grip_torque_grip_nm, k)).with_style(styles[k])
            })
            .collect(),
        v_lines: delivery_line(run),
        ..XyPanel::new(
            "Grip torque on the club about the grip point (grip frame)",
            "time t [s]",
            "torque [N m]",
        )
    };
    Figure::new(title, vec![Panel::from(force), Panel::from(torque)])
        .with_columns(2)
        .with_size(1500, 600)
}

/// An analytic, swing-like grip motion for tests and benchmarks: a planar double pendulum
/// downswing from rest. The arm (hub to grip, radius `arm_m`) turns by `arm_sweep_rad` in a
/// plane inclined `plane_deg` from the horizontal through the target line `X`, the club
/// releases its wrist cock `cock_rad` (the angle between arm and shaft goes to zero), and the
/// shaft rotates about its own axis by `roll_rad` (the face squaring up), each with the
/// profile `g(tau) = 2 tau^3 - tau^4`, `tau = t / T`: at rest with zero acceleration at
/// `t = 0` and zero angular acceleration at `t = T`; constant rates after `T`, at rest before
/// 0. At `T` the shaft points down the plane with `X_G = X`. Velocities and accelerations are
/// exact (analytic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingLikeGrip {
    /// Duration `T` [s].
    pub duration_s: f64,
    /// Hub (the arm's centre) in the world [m].
    pub hub_m: [f64; 3],
    /// Arm radius [m].
    pub arm_m: f64,
    /// Inclination of the swing plane from the horizontal [deg].
    pub plane_deg: f64,
    /// Arm sweep (from the top to the bottom) [rad].
    pub arm_sweep_rad: f64,
    /// Wrist cock released [rad].
    pub cock_rad: f64,
    /// Roll of the shaft about its axis [rad].
    pub roll_rad: f64,
}

impl Default for SwingLikeGrip {
    /// 0.3 s, hub 1.5 m high, arm 0.65 m, plane 60 deg, sweep 150 deg, cock 90 deg, roll
    /// 45 deg: about 40 m/s at the head at `T`.
    fn default() -> Self {
        Self {
            duration_s: 0.3,
            hub_m: [0.0, 0.0, 1.5],
            arm_m: 0.65,
            plane_deg: 60.0,
            arm_sweep_rad: 150f64.to_radians(),
            cock_rad: 90f64.to_radians(),
            roll_rad: 45f64.to_radians(),
        }
    }
}

impl SwingLikeGrip {
    /// A half-speed swing: 0.4 s, sweep 120 deg, cock 60 deg, roll 30 deg (about 20 m/s at
    /// the head, hosel deflections of a few centimetres, the range of measured swings).
    pub fn half_speed() -> Self {
        Self {
            duration_s: 0.4,
            arm_sweep_rad: 120f64.to_radians(),
            cock_rad: 60f64.to_radians(),
            roll_rad: 30f64.to_radians(),
            ..Self::default()
        }
    }

    /// `(g, g', g'')` with respect to time.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        let tt = self.duration_s;
        let tau = t / tt;
        if tau <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if tau >= 1.0 {
            (1.0 + 2.0 * (tau - 1.0), 2.0 / tt, 0.0)
        } else {
            (
                2.0 * tau.powi(3) - tau.powi(4),
                (6.0 * tau * tau - 4.0 * tau.powi(3)) / tt,
                (12.0 * tau - 12.0 * tau * tau) / (tt * tt),
            )
        }
    }
}

impl PoseTrajectory for SwingLikeGrip {
    fn sample(&self, t_s: f64) -> PoseSample {
        let (g, dg, ddg) = self.profile(t_s);
        let psi = self.plane_deg.to_radians();
        let x = Vector3::x();
        // Down the plane, away from the hub (towards +Y and down).
        let e_down = Vector3::new(0.0, psi.cos(), -psi.sin());
        let n = e_down.cross(&x);
        let rot =
            |a: f64| nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(n), a);
        // Arm angle and club angle from the bottom (negative before it).
        let (a, da, dda) = (
            self.arm_sweep_rad * (g - 1.0),
            self.arm_sweep_rad * dg,
            self.arm_sweep_rad * ddg,
        );
        let th = a + self.cock_rad * (g - 1.0);
        let (dth, ddth) = (da + self.cock_rad * dg, dda + self.cock_rad * ddg);
        let (ga, dga, ddga) = (
            self.roll_rad * (g - 1.0),
            self.roll_rad * dg,
            self.roll_rad * ddg,
        );
        let u = rot(a) * e_down;
        let nu = n.cross(&u);
        let hub = Vector3::from(self.hub_m);
        let r = self.arm_m;
        // Grip frame at the bottom: Z_G up the shaft (-e_down), X_G = X.
        let z0 = -e_down;
        let r0 = Matrix3::from_columns(&[x, z0.cross(&x), z0]);
        let r_wg = rot(th).matrix()
            * r0
            * nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), ga).matrix();
        let z_g = r_wg.column(2).into_owned();
        let w = n * dth + z_g * dga;
        PoseSample {
            position_m: hub + r * u,
            velocity_mps: r * da * nu,
            acceleration_mps2: r * (dda * nu - da * da * u),
            rotation: r_wg,
            angular_velocity_radps: w,
            angular_acceleration_radps2: n * ddth + z_g * ddga + (n * dth).cross(&z_g) * dga,
        }
    }
}
