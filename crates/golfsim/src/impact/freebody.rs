//! The free-body impact (04-impact.md, club boundary conditions: "free body"): the clubhead
//! alone as a free rigid body strikes the two-layer ball, from a clubhead delivery to launch
//! conditions and the impact outputs.
//!
//! Everything is a multibody model of [`crate::multibody`], integrated by [`crate::ode`]:
//!
//! - bodies: the head (free joint, body frame at its CG with the axes of `H`), the ball's core
//!   (free joint, frame at the ball's centre) and its cover (a spherical joint at the core's
//!   centre, so the cover translates with the core and rotates relative to it in 3D);
//! - force elements: [`FaceBallContact`] (the volumetric normal force and the tanh friction,
//!   at the contact point, on the cover and the opposite on the head, from
//!   [`super::contact::contact_kinematics`] and [`super::contact::contact_force`]) and [`CoverCoreSpring`] (the cover-core rotational
//!   spring-damper of [`super::contact::cover_core_moment`], on a rotation vector).
//!
//! The same elements serve the head on its flexible shaft and inside a full drive: they only
//! need the body indices of the head, the core and the cover.
//!
//! Numerics. The ODE state is the multibody state `(q, v)` followed by four quadratures
//! integrated with it (extra ODE states, error-controlled like the rest): the work dissipated
//! by the hysteresis term `-(F_n - k_v V) v_n`, by friction `-F_f . v_t`, by the cover
//! damping `c_b |w_cover - w_core|^2`, and the normal impulse `int F_n dt`. Start of contact
//! is the first instant (the ball touching the face at the impact location, at rest; the head
//! as delivered); the end of contact is a terminal event, the interference depth
//! `R_f + r_b - d` falling through zero (the volume and the normal force vanish with it),
//! located on the continuous solution. The peak normal force is the vertex of a parabola
//! through the three accepted steps around the largest sampled force.

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub use super::attached::AttachedImpact;
use super::contact::{contact_force, contact_kinematics, ContactForce, ContactKinematics};
use super::delivery::Delivery;
use super::{BallState, ContactModel, ContactParams, HeadState, TwoLayerBall};
use crate::ball::BallParams;
use crate::club::{Clubhead, HeadParams};
use crate::error::{ValidationError, Validator};
use crate::flight::Launch;
use crate::golfer::club::{ClubHandle, ClubPoints};
use crate::multibody::{
    BodyDescription, ForceContext, ForceElement, ForceOutput, JointDescription, JointKind,
    Kinematics, Multibody, MultibodyDescription, MultibodyError, State, WORLD,
};
use crate::ode::{self, Method, SolverStats};

/// Options of the impact solver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImpactSolverParams {
    /// Relative tolerance. Default 7e-5 (with the default `exp_rk4`; 5e-5 until the step
    /// across the end of contact was redone, 2026-12-25): on 60 deliveries spread over the
    /// usable range the launch is within 3.2e-4 km/h and 0.17 rpm of Dormand-Prince at rtol
    /// 1e-11 (free head; rigid club 4.9e-4 km/h, 0.29 rpm), and halving both tolerances moves
    /// it by at most 1.9e-4 km/h and 0.10 rpm (the criterion of 04-impact.md is 0.01 km/h and
    /// 1 rpm; tests/impact_freebody.rs, tests/impact_exprk.rs, docs/impact.md, "The terminal
    /// step redone").
    pub rtol: f64,
    /// Absolute tolerance (state units: m, rad, m/s, rad/s, J, N s). Default 3e-5 (1e-6
    /// until 2026-12-25).
    pub atol: f64,
    /// The longest contact accepted [s]; a contact that lasts longer is an error. Default
    /// 0.003 (six times the literature's longest, 04-impact.md).
    pub max_contact_time_s: f64,
    /// Project the state onto the cover-core constraint (and normalise quaternions) after
    /// every step. Default false: over one contact the constraint drifts by under 1e-12 m
    /// without it (reported by each impact as `constraint_drift_m`), and projecting costs an
    /// extra evaluation per step.
    pub projection: bool,
    /// Integration method of models without flexible bodies (the free head, the rigid
    /// club): `exp_rk4`, `dormand_prince45`, `sdirk4` or `ros34pw2`. Default `exp_rk4`, the
    /// exponential Runge-Kutta method of stiff order 4 that integrates the contact's
    /// velocity-dependent force (the sticking friction: rates near 1.7e6 1/s) exactly and
    /// the rest explicitly: 1.65 times fewer instructions per free-body impact than
    /// Dormand-Prince at its converged tolerance (1e-6), which the friction holds at its
    /// stability limit (steps of about 2 us while the cover rolls on the face). Measured
    /// comparison in docs/impact.md and docs/integrators.md.
    pub method: Method,
    /// Integration method when the model has flexible bodies (the Ritz shaft: full-club
    /// impacts, the drive's strikes with `drive.shaft = "ritz"`). The shaft's overdamped
    /// torsion modes (rates up to 1.7e7 1/s for u0666) hold an explicit method to steps of
    /// well under a microsecond. Default `exp_rk4` (since 2026-12-25): the exponential method
    /// with the contact and the shaft's stiff elastic modes in its linear part; on the four
    /// deliveries of the convergence test, loaded grip, u0666, it takes 582 evaluations
    /// against the Rosenbrock-W `ros34pw2`'s 1,070 (the default before, which carries the
    /// shaft's elastic damping and the contact in its `W`) and is closer to the reference
    /// (docs/impact.md, "The flexible club on the exponential method";
    /// tests/ode_impact_implicit.rs). Models without flexible bodies use `method`.
    pub flexible_method: Method,
    /// Relative tolerance with flexible bodies. Default 7e-5, as `rtol` (5e-5 until
    /// 2026-12-25; `ros34pw2` was run at 1e-5). On 20 deliveries spread over the usable range
    /// the launch is within 8.2e-5 km/h and 0.12 rpm of Dormand-Prince at rtol 1e-9 (u0666;
    /// u0333 8.3e-5 km/h, 0.16 rpm; u0111 2.4e-4 km/h, 0.20 rpm), and halving both tolerances
    /// moves it by at most 6.9e-5 km/h and 0.14 rpm; with 36 % (u0666) fewer evaluations than
    /// at 5e-5 / 1e-6 (docs/impact.md, "The terminal step redone").
    pub flexible_rtol: f64,
    /// Absolute tolerance with flexible bodies. Default 3e-5, as `atol` (1e-6 until
    /// 2026-12-25; 1e-5 with `ros34pw2`).
    pub flexible_atol: f64,
}

impl Default for ImpactSolverParams {
    fn default() -> Self {
        Self {
            rtol: 7e-5,
            atol: 3e-5,
            max_contact_time_s: 0.003,
            projection: false,
            method: Method::ExpRk4,
            flexible_method: Method::ExpRk4,
            flexible_rtol: 7e-5,
            flexible_atol: 3e-5,
        }
    }
}

impl ImpactSolverParams {
    /// Checks the options; `path` names them (`impact.solver`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        v.strictly_within(&format!("{path}.rtol"), self.rtol, 1e-14, 1e-2);
        v.strictly_within(&format!("{path}.atol"), self.atol, 0.0, 1.0);
        v.strictly_within(
            &format!("{path}.flexible_rtol"),
            self.flexible_rtol,
            1e-14,
            1e-2,
        );
        v.strictly_within(
            &format!("{path}.flexible_atol"),
            self.flexible_atol,
            0.0,
            1.0,
        );
        v.strictly_within(
            &format!("{path}.max_contact_time_s"),
            self.max_contact_time_s,
            0.0,
            1.0,
        );
    }
}

/// The impact section of a scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImpactParams {
    /// The seven contact parameters.
    pub contact: ContactParams,
    /// The solver's options.
    pub solver: ImpactSolverParams,
    /// Where the ball rests before the strike.
    pub ball_position: BallRestParams,
    /// The full-club impact's options (`golfsim impact --club full-club`).
    pub full_club: super::full_club::FullClubParams,
}

/// The ball's rest position before a strike (01-conventions.md: tee height is the height of
/// the ball's lowest point above the ground).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallRestParams {
    /// Tee height: the ball's lowest point above the ground [mm]. Default 25.4 (1 in): an
    /// estimate of a common driver tee height; no source. At most 101.6, the rules' longest
    /// tee (Rules of Golf, Equipment Rules, tees: 4 in).
    pub tee_height_mm: f64,
}

impl Default for BallRestParams {
    fn default() -> Self {
        Self {
            tee_height_mm: 25.4,
        }
    }
}

impl ImpactParams {
    /// Checks the section; `path` names it (`impact`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        self.contact.validate(&format!("{path}.contact"), v);
        self.solver.validate(&format!("{path}.solver"), v);
        self.full_club.validate(&format!("{path}.full_club"), v);
        // The rules' longest tee (4 in) bounds the ball's lowest point from above.
        v.within(
            &format!("{path}.ball_position.tee_height_mm"),
            self.ball_position.tee_height_mm,
            0.0,
            crate::drive::LONGEST_LEGAL_TEE_M * 1e3,
        );
    }
}

/// The body indices and geometry a contact element needs.
#[derive(Clone, Debug)]
pub struct ImpactBodies {
    /// The head's body (frame at the CG, axes of `H`).
    pub head: usize,
    /// The ball's core (frame at the ball's centre).
    pub core: usize,
    /// The ball's cover (frame at the ball's centre).
    pub cover: usize,
}

/// The face-ball contact as a multibody force element: normal force and friction at the
/// contact point, on the cover and (opposite) on the head.
#[derive(Clone, Debug)]
pub struct FaceBallContact {
    /// The contact law.
    pub model: ContactModel,
    /// The head's geometry (face sphere).
    pub head: Clubhead,
    /// Ball radius [m].
    pub ball_radius_m: f64,
    /// Where the bodies are.
    pub bodies: ImpactBodies,
}

/// The contact at one state, with the powers the bookkeeping needs.
#[derive(Clone, Copy, Debug)]
pub struct ContactEvaluation {
    /// Geometry and relative velocities at the contact point.
    pub kinematics: ContactKinematics,
    /// Normal force and friction on the ball.
    pub force: ContactForce,
    /// Power dissipated by the hysteresis term, `(k_v V - F_n) v_n = -k_v V a v_n^2` [W]
    /// (>= 0; the clamp at zero force included).
    pub hysteresis_power_w: f64,
    /// Power dissipated by friction, `-F_f . v_t` [W] (>= 0).
    pub friction_power_w: f64,
}

/// The head's state from body kinematics.
pub fn head_state(k: &Kinematics, head: usize) -> HeadState {
    let zero = Vector3::zeros();
    HeadState {
        p_WG: k.point_position(Some(head), &zero),
        v_WG: k.point_velocity(Some(head), &zero),
        R_WH: Rotation3::from_matrix_unchecked(k.body_rotation(Some(head))),
        w_WH: k.body_angular_velocity(Some(head)),
    }
}

/// The ball's state from body kinematics (centre and its velocity from the cover).
pub fn ball_state(k: &Kinematics, core: usize, cover: usize) -> BallState {
    let zero = Vector3::zeros();
    let rot = |b| {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            k.body_rotation(Some(b)),
        ))
    };
    BallState {
        p_WB: k.point_position(Some(cover), &zero),
        v_WB: k.point_velocity(Some(cover), &zero),
        q_W_core: rot(core),
        w_W_core: k.body_angular_velocity(Some(core)),
        q_W_cover: rot(cover),
        w_W_cover: k.body_angular_velocity(Some(cover)),
    }
}

impl FaceBallContact {
    /// The contact at these kinematics, or `None` without interference.
    pub fn evaluate(&self, k: &Kinematics) -> Option<ContactEvaluation> {
        let hs = head_state(k, self.bodies.head);
        let zero = Vector3::zeros();
        // Only the centre and the cover's spin enter the contact law.
        let ball = BallState {
            p_WB: k.point_position(Some(self.bodies.cover), &zero),
            v_WB: k.point_velocity(Some(self.bodies.cover), &zero),
            q_W_core: UnitQuaternion::identity(),
            w_W_core: Vector3::zeros(),
            q_W_cover: UnitQuaternion::identity(),
            w_W_cover: k.body_angular_velocity(Some(self.bodies.cover)),
        };
        let kin = contact_kinematics(&self.head, &hs, self.ball_radius_m, &ball)?;
        let force = contact_force(
            &self.model,
            kin.geometry.volume_m3,
            kin.normal_velocity_mps,
            &kin.tangential_velocity_W,
            &kin.geometry.normal_W,
        );
        let elastic = self.model.k_v * kin.geometry.volume_m3;
        Some(ContactEvaluation {
            kinematics: kin,
            force,
            hysteresis_power_w: (elastic - force.normal_force_n) * kin.normal_velocity_mps,
            friction_power_w: -force.friction_W.dot(&kin.tangential_velocity_W),
        })
    }

    /// Interference depth `R_f + r_b - d` [m] (negative apart).
    pub fn depth_m(&self, k: &Kinematics) -> f64 {
        let zero = Vector3::zeros();
        let p_WG = k.point_position(Some(self.bodies.head), &zero);
        let R_WH = k.body_rotation(Some(self.bodies.head));
        let p_WS = p_WG + R_WH * self.head.p_GS_H;
        let p_WB = k.point_position(Some(self.bodies.cover), &zero);
        self.head.face_radius_m + self.ball_radius_m - (p_WB - p_WS).norm()
    }

    /// Relative normal velocity `d(d)/dt` of the ball's centre from the face sphere's centre
    /// [m/s], positive separating; defined with or without interference.
    pub fn normal_velocity_mps(&self, k: &Kinematics) -> f64 {
        let hs = head_state(k, self.bodies.head);
        let zero = Vector3::zeros();
        let p_WS = hs.p_WG + hs.R_WH * self.head.p_GS_H;
        let v_WS = hs.v_WG + hs.w_WH.cross(&(p_WS - hs.p_WG));
        let p_WB = k.point_position(Some(self.bodies.cover), &zero);
        let v_WB = k.point_velocity(Some(self.bodies.cover), &zero);
        (v_WB - v_WS).dot(&(p_WB - p_WS).normalize())
    }
}

impl ForceElement for FaceBallContact {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        if let Some(w) = self.evaluate(c.kinematics) {
            let f = w.force.on_ball_W();
            let p = w.kinematics.geometry.point_W;
            out.add_point_force(Some(self.bodies.cover), &p, &f);
            out.add_point_force(Some(self.bodies.head), &p, &(-f));
            out.reports[CONTACT_REPORT_HYSTERESIS_W] = w.hysteresis_power_w;
            out.reports[CONTACT_REPORT_FRICTION_W] = w.friction_power_w;
            out.reports[CONTACT_REPORT_NORMAL_N] = w.force.normal_force_n;
        }
    }
    /// The hysteresis and friction powers and the normal force (zero apart), for the
    /// impact's dissipation and impulse quadratures.
    fn report_count(&self) -> usize {
        3
    }
}

/// Report slot of [`FaceBallContact`]: the hysteresis term's power [W].
pub const CONTACT_REPORT_HYSTERESIS_W: usize = 0;
/// Report slot of [`FaceBallContact`]: the friction's power [W].
pub const CONTACT_REPORT_FRICTION_W: usize = 1;
/// Report slot of [`FaceBallContact`]: the normal force [N].
pub const CONTACT_REPORT_NORMAL_N: usize = 2;

/// The cover-core rotational spring-damper as a multibody force element.
///
/// It acts on the cover's own joint (a spherical joint at the core's centre), so it is
/// evaluated from that joint's coordinates: the joint quaternion is the cover's rotation
/// relative to the core, whose rotation vector `theta` (core coordinates) is the spring's
/// deflection, and the joint rates are the relative angular velocity in core coordinates.
/// The moment pair `m` on the cover, `-m` on the core is then the generalised force
/// `-k_b theta - c_b w_rel` on the joint's three rates alone (its virtual power is
/// `m . (w_cover - w_core)`), with no body forces to carry through the tree.
/// [`Self::evaluate`] gives the same moment from the bodies' world rotations (the energy
/// balance's independent route, tested against this one).
#[derive(Clone, Debug)]
pub struct CoverCoreSpring {
    /// Its stiffness and damping (`k_b`, `c_b`).
    pub model: ContactModel,
    /// The core's body.
    pub core: usize,
    /// The cover's body.
    pub cover: usize,
    /// Index of the cover joint's quaternion (`w, x, y, z`) in `q`.
    pub q_index: usize,
    /// Index of the cover joint's three rates in `v`.
    pub v_index: usize,
}

impl CoverCoreSpring {
    /// The damping's dissipated power `c_b |w_cover - w_core|^2` [W] from the joint rates
    /// `v` (the whole velocity vector).
    pub fn damping_power_w(&self, v: &[f64]) -> f64 {
        let w = &v[self.v_index..self.v_index + 3];
        self.model.c_b * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    }

    /// The cover's rotation vector relative to the core (core coordinates) from `q`.
    fn deflection(&self, q: &[f64]) -> Vector3<f64> {
        super::contact::rotation_vector_of_coordinates(&q[self.q_index..self.q_index + 4])
    }

    /// The generalised force on the cover joint's rates [N m] (core coordinates), the
    /// elastic energy [J] and the damping's dissipated power [W], from the coordinates.
    pub fn evaluate_joint(&self, q: &[f64], v: &[f64]) -> (Vector3<f64>, f64, f64) {
        let theta = self.deflection(q);
        (
            self.joint_force(&theta, v),
            0.5 * self.model.k_b * theta.norm_squared(),
            self.damping_power_w(v),
        )
    }

    /// `-k_b theta - c_b w_rel` for the deflection `theta` and the velocities `v`.
    fn joint_force(&self, theta: &Vector3<f64>, v: &[f64]) -> Vector3<f64> {
        let w = Vector3::from_column_slice(&v[self.v_index..self.v_index + 3]);
        -self.model.k_b * theta - self.model.c_b * w
    }

    /// Moment on the cover [N m] (world components; the core gets its negative), the elastic
    /// energy [J] and the damping's dissipated power [W], from the bodies' world rotations
    /// and angular velocities.
    pub fn evaluate(&self, k: &Kinematics) -> (Vector3<f64>, f64, f64) {
        // The relative rotation `R_W_cover R_W_core^T` straight from the body rotations (one
        // quaternion conversion instead of two and a product; the same rotation vector as
        // `cover_core_moment` on the body quaternions).
        let r_rel =
            k.body_rotation(Some(self.cover)) * k.body_rotation(Some(self.core)).transpose();
        let q_rel = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_rel));
        let theta = super::contact::rotation_vector(&q_rel);
        let w_rel =
            k.body_angular_velocity(Some(self.cover)) - k.body_angular_velocity(Some(self.core));
        let m = -self.model.k_b * theta - self.model.c_b * w_rel;
        (
            m,
            0.5 * self.model.k_b * theta.norm_squared(),
            self.model.c_b * w_rel.norm_squared(),
        )
    }
}

impl ForceElement for CoverCoreSpring {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let tau = self.joint_force(&self.deflection(c.q), c.v);
        for (i, t) in tau.iter().enumerate() {
            out.add_generalized(self.v_index + i, *t);
        }
    }
    fn potential_energy(&self, c: &ForceContext) -> f64 {
        self.evaluate_joint(c.q, c.v).1
    }
}

/// A failed impact.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImpactError {
    /// Invalid parameters or delivery.
    #[error("{0}")]
    Invalid(#[from] ValidationError),
    /// The multibody model could not be built or evaluated.
    #[error("impact dynamics: {0}")]
    Dynamics(#[from] MultibodyError),
    /// The integrator failed (its message carries the time and the state reached).
    #[error("impact: {0}")]
    Solver(#[from] ode::SolverError),
    /// The ball had not left the face within the time limit.
    #[error(
        "impact: the ball had not left the face after {limit_s} s (interference depth \
         {depth_m:.3e} m, normal force {normal_force_n:.1} N)"
    )]
    NoSeparation {
        /// The limit [s].
        limit_s: f64,
        /// Interference depth reached [m].
        depth_m: f64,
        /// Normal force reached [N].
        normal_force_n: f64,
    },
}

/// The compiled free-body impact: immutable, share one between threads. The special case of
/// [`AttachedImpact`] whose host is the head alone on a free joint.
#[derive(Clone)]
pub struct FreeBodyImpact {
    core: AttachedImpact,
    tee_height_m: f64,
}

/// What to record besides the outcomes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ImpactRecording {
    /// Outcomes only (the fast path).
    #[default]
    OutcomesOnly,
    /// Also the force and spin histories, sampled every 1 us on the continuous solution
    /// (`attached::HISTORY_SPACING_S`) and at separation.
    History,
}

/// One sample of the contact's history (world components).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactSample {
    /// Time since first contact [s].
    pub t_s: f64,
    /// Normal force [N].
    pub normal_force_n: f64,
    /// Friction force on the ball [N].
    pub friction_n: [f64; 3],
    /// Cover angular velocity [rad/s].
    pub cover_spin_radps: [f64; 3],
    /// Core angular velocity [rad/s].
    pub core_spin_radps: [f64; 3],
    /// Intersection volume [m^3].
    pub volume_m3: f64,
}

/// The energy bookkeeping of one impact [J].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBalance {
    /// Kinetic energy of head and ball before contact.
    pub kinetic_before_j: f64,
    /// Kinetic energy at separation.
    pub kinetic_after_j: f64,
    /// Elastic energy left in the cover-core spring at separation.
    pub cover_spring_after_j: f64,
    /// Work dissipated by the hysteresis term.
    pub hysteresis_j: f64,
    /// Work dissipated by friction.
    pub friction_j: f64,
    /// Work dissipated by the cover-core damping.
    pub cover_damping_j: f64,
    /// Change of gravitational potential energy over the contact.
    pub gravitational_change_j: f64,
    /// Change of the host's elastic energy over the contact (a flexible shaft's strain
    /// energy, a segment chain's springs; 0 for the free body) [J].
    pub host_elastic_change_j: f64,
}

impl EnergyBalance {
    /// `E_before - E_after - dissipated`, which closes to zero [J] when nothing else does
    /// work (a host's damping, a prescribed grip load and the golfer's torques are not counted).
    pub fn residual_j(&self) -> f64 {
        self.kinetic_before_j
            - self.kinetic_after_j
            - self.cover_spring_after_j
            - self.gravitational_change_j
            - self.host_elastic_change_j
            - self.hysteresis_j
            - self.friction_j
            - self.cover_damping_j
    }
}

/// The outputs of one impact (04-impact.md).
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactOutcome {
    /// Launch conditions (01-conventions.md).
    pub launch: Launch,
    /// Ball centre velocity at separation, world [m/s].
    pub ball_velocity_W: Vector3<f64>,
    /// Ball spin at separation (total angular momentum / total inertia), world [rad/s].
    pub ball_spin_W: Vector3<f64>,
    /// Core and cover angular velocities at separation, world [rad/s].
    pub core_spin_W: Vector3<f64>,
    /// Cover angular velocity at separation, world [rad/s].
    pub cover_spin_W: Vector3<f64>,
    /// Ball centre at separation, world [m].
    pub ball_position_W: Vector3<f64>,
    /// Ball centre at rest before the strike, world [m].
    pub rest_position_W: Vector3<f64>,
    /// Ball speed / club speed.
    pub smash_factor: f64,
    /// Contact duration [s].
    pub contact_time_s: f64,
    /// Peak normal force [N].
    pub peak_normal_force_n: f64,
    /// Time of the peak normal force [s].
    pub peak_time_s: f64,
    /// Normal impulse `int F_n dt` [N s].
    pub normal_impulse_ns: f64,
    /// Coefficient of restitution along the normal: `-v_n(after) / v_n(before)` of the ball's
    /// centre relative to the face sphere's centre.
    pub normal_cor: f64,
    /// Head CG velocity at separation, world [m/s].
    pub head_velocity_after_W: Vector3<f64>,
    /// Head angular velocity at separation, world [rad/s].
    pub head_angular_velocity_after_W: Vector3<f64>,
    /// Energy bookkeeping.
    pub energy: EnergyBalance,
    /// Largest cover-core constraint residual seen after a step [m].
    pub constraint_drift_m: f64,
    /// Integrator work.
    pub stats: SolverStats,
    /// The history, if recorded.
    pub history: Vec<ImpactSample>,
    /// The multibody state at separation (head, core, cover).
    pub final_state: State,
    /// The multibody state at first contact.
    pub initial_state: State,
}

impl FreeBodyImpact {
    /// Validates and compiles. `gravity_mps2` is the magnitude of gravity (along `-Z`).
    pub fn new(
        head: &HeadParams,
        ball: &BallParams,
        impact: &ImpactParams,
        gravity_mps2: f64,
    ) -> Result<Self, ImpactError> {
        let mut v = Validator::new();
        head.validate("club.head", &mut v);
        ball.validate("ball", &mut v);
        impact.validate("impact", &mut v);
        v.finite("environment.gravity_mps2", gravity_mps2);
        v.finish()?;
        let head = Clubhead::new(head, "club.head")?;
        let I = head.I_G_H;
        let inertia = [
            [I[(0, 0)], I[(0, 1)], I[(0, 2)]],
            [I[(1, 0)], I[(1, 1)], I[(1, 2)]],
            [I[(2, 0)], I[(2, 1)], I[(2, 2)]],
        ];
        // The host: the head alone on a free joint, its frame at the CG with the axes of H.
        let host = MultibodyDescription {
            gravity_mps2: [0.0, 0.0, -gravity_mps2],
            bodies: vec![BodyDescription::new(
                "head",
                WORLD,
                JointDescription::new("head_free", JointKind::Free, [0.0; 3]),
                head.mass_kg,
                [0.0; 3],
                inertia,
            )],
            ..Default::default()
        };
        let handle = ClubHandle {
            grip_body: 0,
            R_BG: Matrix3::identity(),
            p_B_grip: Vector3::zeros(),
            head_body: 0,
            R_BH: Matrix3::identity(),
            points: ClubPoints {
                face_centre: -head.p_HG,
                head_cg: Vector3::zeros(),
                hosel: head.p_HK - head.p_HG,
                tip: head.p_HT - head.p_HG,
                butt: head.p_HT - head.p_HG,
                grip: head.p_HT - head.p_HG,
            },
        };
        let core = AttachedImpact::new(
            &host,
            &[],
            &handle,
            &head,
            ball,
            &impact.contact,
            &impact.solver,
        )?;
        Ok(Self {
            core,
            tee_height_m: impact.ball_position.tee_height_mm * 1e-3,
        })
    }

    /// The generic impact this one is a case of.
    pub fn attached(&self) -> &AttachedImpact {
        &self.core
    }
    /// The compiled head.
    pub fn head(&self) -> &Clubhead {
        self.core.head()
    }
    /// The compiled two-layer ball.
    pub fn ball(&self) -> &TwoLayerBall {
        self.core.ball()
    }
    /// The contact law.
    pub fn contact(&self) -> &ContactModel {
        self.core.contact()
    }
    /// The multibody model (head, core, cover).
    pub fn multibody(&self) -> &Multibody {
        self.core.multibody()
    }
    /// The contact element.
    pub fn contact_element(&self) -> &FaceBallContact {
        self.core.contact_element()
    }
    /// The solver options.
    pub fn solver(&self) -> &ImpactSolverParams {
        self.core.solver()
    }
    /// A copy with other solver options (for convergence studies).
    pub fn with_solver(&self, solver: ImpactSolverParams) -> Self {
        Self {
            core: self.core.with_solver(solver),
            ..self.clone()
        }
    }

    /// The ball's centre at rest before the strike: on the tee at the world origin.
    pub fn rest_position(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.tee_height_m + self.ball().radius_m)
    }

    /// Checks a delivery for this head; `path` names it in messages.
    pub fn validate_delivery(
        &self,
        delivery: &Delivery,
        path: &str,
    ) -> Result<(), ValidationError> {
        let mut v = Validator::new();
        delivery.validate(path, self.head(), &mut v);
        v.finish()
    }

    /// The multibody state at first contact for a (validated) delivery.
    pub fn initial_state(&self, delivery: &Delivery) -> State {
        let start = delivery.to_state(self.head(), self.ball().radius_m, &self.rest_position());
        let mb = self.multibody();
        let mut state = mb.state();
        let b = mb.bodies();
        let bodies = &self.contact_element().bodies;
        let hs = &start.head;
        let R_HW = hs.R_WH.inverse();
        let quat = UnitQuaternion::from_rotation_matrix(&hs.R_WH);
        let (qo, vo) = (b[bodies.head].q_offset, b[bodies.head].v_offset);
        state.q.as_mut_slice()[qo..qo + 3].copy_from_slice(hs.p_WG.as_slice());
        state.q.as_mut_slice()[qo + 3..qo + 7].copy_from_slice(&[quat.w, quat.i, quat.j, quat.k]);
        let w_body = R_HW * hs.w_WH;
        let v_body = R_HW * hs.v_WG;
        state.v.as_mut_slice()[vo..vo + 3].copy_from_slice(w_body.as_slice());
        state.v.as_mut_slice()[vo + 3..vo + 6].copy_from_slice(v_body.as_slice());
        {
            // The cover's joint starts at the identity (neutral configuration): aligned with
            // the core, at rest.
            let qo = b[bodies.core].q_offset;
            state.q.as_mut_slice()[qo..qo + 3].copy_from_slice(start.ball.p_WB.as_slice());
            state.q.as_mut_slice()[qo + 3..qo + 7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
        }
        state
    }

    /// Simulates the impact of `delivery` (validated here; `path` names it in messages).
    pub fn simulate(
        &self,
        delivery: &Delivery,
        path: &str,
        recording: ImpactRecording,
    ) -> Result<ImpactOutcome, ImpactError> {
        self.validate_delivery(delivery, path)?;
        let initial = self.initial_state(delivery);
        self.simulate_from(&initial, delivery.club_speed_mps, recording)
    }

    /// Simulates from a multibody state at first contact; `club_speed_mps` for the smash
    /// factor.
    pub fn simulate_from(
        &self,
        initial: &State,
        club_speed_mps: f64,
        recording: ImpactRecording,
    ) -> Result<ImpactOutcome, ImpactError> {
        self.core
            .simulate_state(initial, club_speed_mps, &[], recording)
            .map(|o| o.outcome)
    }
}
