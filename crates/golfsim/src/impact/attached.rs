//! The generic attached impact (04-impact.md, club boundary conditions): any host multibody
//! system that carries a clubhead (the free head alone, the club on a free, prescribed or
//! loaded grip, or the whole golfer with the club) strikes the two-layer ball.
//!
//! [`AttachedImpact::new`] appends the ball to the host description (the core on a free
//! joint, the cover on a spherical joint at the core's centre, as in [`super::freebody`]), adds
//! the face-ball contact and the cover-core spring ([`FaceBallContact`], [`CoverCoreSpring`])
//! and compiles the whole with the host's flexible bodies. [`AttachedImpact::simulate_from`]
//! starts from a state of the host (all its coordinates and velocities), puts the ball at
//! rest touching the face at a face location, adds any extra host force elements (the
//! golfer's joint torques, a grip load) and integrates to separation with the free body's
//! quadratures, events and outcome ([`ImpactOutcome`]); the free-body impact is the special
//! case whose host is the head alone on a free joint ([`super::freebody::FreeBodyImpact`]).
//!
//! The hosel reaction: when the head's body hangs on a fixed joint (the hosel of
//! [`crate::club::assembly`]), the force and the moment that the shaft exerts on the head,
//! about the hosel point `K` (world components), from the engine's joint reactions.

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;

use super::contact::contact_force_velocity_jacobian;
use super::freebody::{
    ball_state, head_state, CoverCoreSpring, EnergyBalance, FaceBallContact, ImpactBodies,
    ImpactError, ImpactOutcome, ImpactRecording, ImpactSample, ImpactSolverParams,
    CONTACT_REPORT_FRICTION_W, CONTACT_REPORT_HYSTERESIS_W, CONTACT_REPORT_NORMAL_N,
};
use super::{ContactModel, ContactParams, TwoLayerBall};
use crate::ball::BallParams;
use crate::club::Clubhead;
use crate::error::Validator;
use crate::flight::Launch;
use crate::golfer::club::ClubHandle;
use crate::multibody::{
    diagonal_inertia, BodyDescription, DenseW, FlexibleBodySpec, ForceContext, ForceElement,
    ForceOutput, Inputs, JointDescription, JointKind, JointModel, Kinematics, Multibody,
    MultibodyDescription, MultibodyError, MultibodySystem, Scratch, State, WORLD,
};
use crate::ode::{self, OdeSystem, Record, SolverOptions, StopReason};

/// Names of the ball's bodies added to the host (the host must not use them).
pub const BALL_BODIES: [&str; 2] = ["core", "cover"];
/// Name of the massless body added on the head's body when that body's frame is not the
/// head's CG with the axes of `H` (the frame the contact element works in).
pub const CONTACT_HEAD_BODY: &str = "contact_head";

/// Where on the face the ball starts, from CF in the face frame `C` [m]: the same numbers
/// (and signs) as a delivery's `impact_heel_toe_mm` and `impact_vertical_mm`, in metres.
/// Default CF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FaceLocation {
    /// Heel-toe offset along `y_C` [m].
    pub heel_toe_m: f64,
    /// Vertical offset along `z_C`, up positive [m].
    pub vertical_m: f64,
}

impl FaceLocation {
    /// The face centre CF.
    pub const CENTRE: FaceLocation = FaceLocation {
        heel_toe_m: 0.0,
        vertical_m: 0.0,
    };
}

/// One sample of the hosel reaction (world components).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HoselSample {
    /// Time since first contact [s].
    pub t_s: f64,
    /// Force of the shaft on the head [N].
    pub force_n: [f64; 3],
    /// Moment of the shaft on the head about the hosel point `K` [N m].
    pub torque_nm: [f64; 3],
}

/// An attached impact's outputs: the impact outcome and the hosel reaction history.
#[derive(Clone, Debug, PartialEq)]
pub struct AttachedImpactOutcome {
    /// Launch, contact and head outputs (histories if recorded).
    pub outcome: ImpactOutcome,
    /// The hosel reaction at every history sample (every [`HISTORY_SPACING_S`] and at
    /// separation; recorded with the history; empty without a hosel).
    pub hosel_history: Vec<HoselSample>,
}

/// The hosel joint: the head's body on a fixed joint.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Hosel {
    body: usize,
    p_B_K: Vector3<f64>,
}

/// The compiled attached impact: host plus ball, contact and cover spring. Immutable; share
/// one between threads.
#[derive(Clone)]
pub struct AttachedImpact {
    head: Clubhead,
    ball: TwoLayerBall,
    contact: ContactModel,
    multibody: Multibody,
    element: FaceBallContact,
    spring: CoverCoreSpring,
    solver: ImpactSolverParams,
    hosel: Option<Hosel>,
    host_nq: usize,
    host_nv: usize,
    /// The flexible bodies' elastic damping for the Rosenbrock-W solver and the exponential
    /// integrator's stiff modes
    /// ([`Multibody::elastic_damping`], `nv x nv`); `None` for a rigid host.
    elastic_damping: Option<DMatrix<f64>>,
    /// Where the contact element's reports start (`Scratch::element_reports`).
    contact_report: usize,
}

impl std::fmt::Debug for AttachedImpact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AttachedImpact")
            .field("multibody", &self.multibody)
            .field("bodies", &self.element.bodies)
            .field("hosel", &self.hosel)
            .finish()
    }
}

/// A shared force element handed to one integration.
struct Shared(Arc<dyn ForceElement>);

impl ForceElement for Shared {
    fn apply(&self, context: &ForceContext, output: &mut ForceOutput) {
        self.0.apply(context, output)
    }
    fn potential_energy(&self, context: &ForceContext) -> f64 {
        self.0.potential_energy(context)
    }
    fn report_count(&self) -> usize {
        self.0.report_count()
    }
}

fn boxed(elements: &[Arc<dyn ForceElement>]) -> Vec<Box<dyn ForceElement>> {
    elements
        .iter()
        .map(|e| Box::new(Shared(e.clone())) as Box<dyn ForceElement>)
        .collect()
}

fn quaternion_wxyz(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    [q.w, q.i, q.j, q.k]
}

impl AttachedImpact {
    /// Validates and compiles: `host` with its `flexible` bodies, the head on
    /// `handle.head_body` (its frame `H` and landmarks from the handle), the ball of `ball`
    /// and `contact`, the solver options.
    pub fn new(
        host: &MultibodyDescription,
        flexible: &[FlexibleBodySpec],
        handle: &ClubHandle,
        head: &Clubhead,
        ball: &BallParams,
        contact: &ContactParams,
        solver: &ImpactSolverParams,
    ) -> Result<Self, ImpactError> {
        let mut v = Validator::new();
        ball.validate("ball", &mut v);
        contact.validate("impact.contact", &mut v);
        solver.validate("impact.solver", &mut v);
        v.finish()?;
        let ball_model = TwoLayerBall::new(ball, contact, "ball", "impact.contact")?;
        let contact_model = ContactModel::new(contact, "impact.contact")?;
        if handle.head_body >= host.bodies.len() {
            return Err(MultibodyError::invalid(
                "handle.head_body",
                handle.head_body,
                format!(
                    "must index a body of the host ({} bodies)",
                    host.bodies.len()
                ),
            )
            .into());
        }
        for name in BALL_BODIES.iter().chain(&[CONTACT_HEAD_BODY]) {
            if host.bodies.iter().any(|b| b.name == *name) {
                return Err(MultibodyError::invalid(
                    "host.bodies",
                    name,
                    "is a name the impact adds (core, cover, contact_head)",
                )
                .into());
            }
        }
        let mut description = host.clone();
        let host_body = &host.bodies[handle.head_body];
        let hosel = (matches!(host_body.joint.kind, JointKind::Fixed) && host_body.parent != WORLD)
            .then_some(Hosel {
                body: handle.head_body,
                p_B_K: handle.points.hosel,
            });
        let free = |name: &str| JointDescription::new(name, JointKind::Free, [0.0; 3]);
        let (ci, vi) = (
            ball_model.core_inertia_kg_m2,
            ball_model.cover_inertia_kg_m2,
        );
        description.bodies.extend([
            BodyDescription::new(
                "core",
                WORLD,
                free("core_free"),
                ball_model.core_mass_kg,
                [0.0; 3],
                diagonal_inertia(ci, ci, ci),
            ),
            // The cover turns about the core's centre with three rotational freedoms: a
            // spherical (ball) joint, quaternion coordinates, no singularity and no loop
            // constraint. (A universal joint into a massless gimbal and a revolute gave the
            // same launch conditions with one more body per evaluation.) Its angular velocity
            // in the core's coordinates: the uniform shell turns about its centre of mass, so
            // the ball's block of the mass matrix is then constant, computed and factored
            // once (Multibody's constant bodies); in the cover's own coordinates it would
            // change with the cover's turn and be rebuilt and factored at every evaluation.
            BodyDescription::new(
                "cover",
                "core",
                JointDescription::new("cover_ball", JointKind::SphericalParentFrame, [0.0; 3]),
                ball_model.cover_mass_kg,
                [0.0; 3],
                diagonal_inertia(vi, vi, vi),
            ),
        ]);
        let at_cg_with_H_axes = handle.points.head_cg.norm() == 0.0
            && (handle.R_BH - Matrix3::identity()).abs().max() == 0.0;
        if !at_cg_with_H_axes {
            description.bodies.push(BodyDescription::new(
                CONTACT_HEAD_BODY,
                &host.bodies[handle.head_body].name,
                JointDescription {
                    name: CONTACT_HEAD_BODY.into(),
                    kind: JointKind::Fixed,
                    position_m: handle.points.head_cg.into(),
                    orientation_wxyz: quaternion_wxyz(&handle.R_BH),
                },
                0.0,
                [0.0; 3],
                [[0.0; 3]; 3],
            ));
        }
        let mut multibody = Multibody::with_flexible_bodies(&description, flexible)?;
        let host_model_nq = host_nq(&multibody, host.bodies.len());
        let index = |name: &str| {
            multibody
                .body_index(name)
                .ok_or_else(|| MultibodyError::Unsupported(format!("no body {name}")))
        };
        let bodies = ImpactBodies {
            head: if at_cg_with_H_axes {
                handle.head_body
            } else {
                index(CONTACT_HEAD_BODY)?
            },
            core: index("core")?,
            cover: index("cover")?,
        };
        let element = FaceBallContact {
            model: contact_model,
            head: head.clone(),
            ball_radius_m: ball_model.radius_m,
            bodies: bodies.clone(),
        };
        let cover_body = &multibody.bodies()[bodies.cover];
        // The spring reads the cover joint's quaternion and rates (CoverCoreSpring).
        debug_assert!(matches!(
            cover_body.joint,
            JointModel::SphericalParentFrame | JointModel::Spherical
        ));
        let spring = CoverCoreSpring {
            model: contact_model,
            core: bodies.core,
            cover: bodies.cover,
            q_index: cover_body.q_offset,
            v_index: cover_body.v_offset,
        };
        let contact_report = multibody.report_offset(multibody.force_element_count());
        multibody.add_force_element(Arc::new(element.clone()));
        multibody.add_force_element(Arc::new(spring.clone()));
        let elastic_damping = multibody.elastic_damping();
        Ok(Self {
            head: head.clone(),
            ball: ball_model,
            contact: contact_model,
            element,
            spring,
            solver: solver.clone(),
            hosel,
            host_nq: host_model_nq.0,
            host_nv: host_model_nq.1,
            multibody,
            elastic_damping,
            contact_report,
        })
    }

    /// The compiled head.
    pub fn head(&self) -> &Clubhead {
        &self.head
    }
    /// The compiled two-layer ball.
    pub fn ball(&self) -> &TwoLayerBall {
        &self.ball
    }
    /// The contact law.
    pub fn contact(&self) -> &ContactModel {
        &self.contact
    }
    /// The multibody model (host, core, cover).
    pub fn multibody(&self) -> &Multibody {
        &self.multibody
    }
    /// The contact element.
    pub fn contact_element(&self) -> &FaceBallContact {
        &self.element
    }
    /// The cover-core spring.
    pub fn cover_spring(&self) -> &CoverCoreSpring {
        &self.spring
    }
    /// The solver options.
    pub fn solver(&self) -> &ImpactSolverParams {
        &self.solver
    }
    /// A copy with other solver options (for convergence studies).
    pub fn with_solver(&self, solver: ImpactSolverParams) -> Self {
        Self {
            solver,
            ..self.clone()
        }
    }
    /// Number of host position coordinates (the first ones of the state).
    pub fn host_nq(&self) -> usize {
        self.host_nq
    }
    /// Number of host velocity coordinates.
    pub fn host_nv(&self) -> usize {
        self.host_nv
    }
    /// Whether the head hangs on a hosel joint (hosel reactions available).
    pub fn has_hosel(&self) -> bool {
        self.hosel.is_some()
    }

    /// The whole state at first contact: the host at `host` (its `t`, `q`, `v`), the ball at
    /// rest touching the face at `location`, both layers unrotated.
    pub fn initial_state(
        &self,
        host: &State,
        location: FaceLocation,
    ) -> Result<State, ImpactError> {
        let mb = &self.multibody;
        if host.q.len() != self.host_nq || host.v.len() != self.host_nv {
            return Err(MultibodyError::invalid(
                "host_state",
                format!("nq = {}, nv = {}", host.q.len(), host.v.len()),
                format!("must have nq = {}, nv = {}", self.host_nq, self.host_nv),
            )
            .into());
        }
        let mut v = Validator::new();
        for (k, x) in host.q.iter().chain(host.v.iter()).enumerate() {
            if !x.is_finite() {
                v.push(format!("host_state[{k}]"), x, "must be finite");
                break;
            }
        }
        v.finite("face_location.heel_toe_m", location.heel_toe_m);
        v.finite("face_location.vertical_m", location.vertical_m);
        let [a, b] = self.head.face_semi_axes_m;
        if v.is_clean()
            && (location.heel_toe_m / a).powi(2) + (location.vertical_m / b).powi(2) > 1.0
        {
            v.push(
                "face_location",
                format!(
                    "({:.1}, {:.1}) mm",
                    location.heel_toe_m * 1e3,
                    location.vertical_m * 1e3
                ),
                format!(
                    "must lie on the face (an ellipse of semi-axes {:.1} x {:.1} mm)",
                    a * 1e3,
                    b * 1e3
                ),
            );
        }
        v.finish()?;
        let mut state = mb.state();
        state.t = host.t;
        state.q.as_mut_slice()[..self.host_nq].copy_from_slice(host.q.as_slice());
        state.v.as_mut_slice()[..self.host_nv].copy_from_slice(host.v.as_slice());
        let core = &mb.bodies()[self.element.bodies.core];
        state.q[core.q_offset + 3] = 1.0;
        let mut scratch = mb.scratch();
        mb.kinematics(&state, &mut scratch);
        let hs = head_state(&scratch.kinematics, self.element.bodies.head);
        let R_WC = hs.R_WH * self.head.R_HC;
        let (face_point_C, normal_C) = self
            .head
            .face_point_C(location.heel_toe_m, location.vertical_m);
        let p_WH = hs.p_WG - hs.R_WH * self.head.p_HG;
        let p_WB = p_WH + R_WC * (face_point_C + self.ball.radius_m * normal_C);
        state.q.as_mut_slice()[core.q_offset..core.q_offset + 3].copy_from_slice(p_WB.as_slice());
        Ok(state)
    }

    /// Simulates the impact from the host state `host` (ball at rest on the face at
    /// `location`) with the extra host force elements `host_elements`, to separation. The
    /// smash factor uses the head CG's speed at first contact.
    pub fn simulate_from(
        &self,
        host: &State,
        host_elements: &[Arc<dyn ForceElement>],
        location: FaceLocation,
        recording: ImpactRecording,
    ) -> Result<AttachedImpactOutcome, ImpactError> {
        let initial = self.initial_state(host, location)?;
        let mut scratch = self.multibody.scratch();
        self.multibody.kinematics(&initial, &mut scratch);
        let speed = head_state(&scratch.kinematics, self.element.bodies.head)
            .v_WG
            .norm();
        self.simulate_state(&initial, speed, host_elements, recording)
    }

    /// The integration method and tolerances (rtol, atol) this model uses: the solver's
    /// `flexible_*` ones if the host has flexible bodies, else `method`, `rtol`, `atol`.
    pub fn integration(&self) -> (ode::Method, f64, f64) {
        let s = &self.solver;
        if self.elastic_damping.is_none() {
            (s.method, s.rtol, s.atol)
        } else {
            (s.flexible_method, s.flexible_rtol, s.flexible_atol)
        }
    }

    /// Simulates from a whole state at first contact (host and ball); `club_speed_mps` for the
    /// smash factor.
    pub fn simulate_state(
        &self,
        initial: &State,
        club_speed_mps: f64,
        host_elements: &[Arc<dyn ForceElement>],
        recording: ImpactRecording,
    ) -> Result<AttachedImpactOutcome, ImpactError> {
        let mb = &self.multibody;
        let n = mb.nq() + mb.nv();
        // The exponential integrator with flexible bodies: their stiff elastic modes at the
        // first state, part of its linear part.
        let modes = match (&self.elastic_damping, self.integration().0) {
            (Some(c), ode::Method::ExpRk4) => {
                let mut scratch = mb.scratch();
                let m = mb.mass_matrix(initial, &mut scratch)?;
                let modes = StiffModes::new(c, m, STIFF_ELASTIC_RATE_PER_S).ok_or_else(|| {
                    MultibodyError::Singular {
                        what: "mass matrix (the stiff elastic modes)".into(),
                        t: initial.t,
                        q: initial.q.iter().copied().collect(),
                    }
                })?;
                Some(modes)
            }
            _ => None,
        };
        let mut system = ImpactSystem::new(self, boxed(host_elements), modes);
        let mut y0 = vec![0.0; n + QUADRATURES];
        y0[..mb.nq()].copy_from_slice(initial.q.as_slice());
        y0[mb.nq()..n].copy_from_slice(initial.v.as_slice());
        let (method, rtol, atol) = self.integration();
        let options = SolverOptions {
            rtol,
            atol,
            // The continuous solution, for the peak force's refinement and the history's
            // samples.
            record: Record::Interpolant,
            method,
            ..SolverOptions::default()
        };
        // Scale of the problem: the first step from the heuristic is far too large for a
        // contact that stiffens from zero; start at 1 us.
        let options = SolverOptions {
            initial_step_s: Some(1e-6),
            ..options
        };
        let t0 = initial.t;
        let solution = ode::integrate(
            &mut system,
            t0,
            &y0,
            t0 + self.solver.max_contact_time_s,
            &options,
        );
        if let Some(e) = system.inner.error() {
            return Err(ImpactError::Dynamics(e.clone()));
        }
        let solution = solution?;
        if solution.stop == StopReason::EndTime {
            let s = system.load(solution.t, &solution.y);
            let depth = self.element.depth_m(&s.kinematics);
            let f = self
                .element
                .evaluate(&s.kinematics)
                .map_or(0.0, |e| e.force.normal_force_n);
            return Err(ImpactError::NoSeparation {
                limit_s: self.solver.max_contact_time_s,
                depth_m: depth,
                normal_force_n: f,
            });
        }
        let t_end = solution.t;
        let y_end = &solution.y;

        // Before.
        let mut scratch = mb.scratch();
        mb.kinematics(initial, &mut scratch);
        let v_n_before = self.element.normal_velocity_mps(&scratch.kinematics);
        let energy_before = mb.energy(initial, &mut scratch);
        let (_, spring_before, _) = self.spring.evaluate(&scratch.kinematics);
        // After.
        let final_state = State {
            t: t_end,
            q: DVector::from_column_slice(&y_end[..mb.nq()]),
            v: DVector::from_column_slice(&y_end[mb.nq()..n]),
        };
        let energy_after = mb.energy(&final_state, &mut scratch);
        mb.kinematics(&final_state, &mut scratch);
        let k = &scratch.kinematics;
        let v_n_after = self.element.normal_velocity_mps(k);
        let head_after = head_state(k, self.element.bodies.head);
        let ball_after = ball_state(k, self.element.bodies.core, self.element.bodies.cover);
        let (_, spring_energy, _) = self.spring.evaluate(k);
        let spin = self
            .ball
            .launch_spin(&ball_after.w_W_core, &ball_after.w_W_cover);
        let launch = Launch::from_state(&ball_after.v_WB, &spin);
        let drift = mb
            .constraint_residual(&final_state, &mut scratch)
            .position_m;
        let peak = system.peak;
        let (peak_t, peak_f) = refine_peak(&mut system, &solution, &peak)?;
        let mut hosel_history = Vec::new();
        let samples = match recording {
            ImpactRecording::OutcomesOnly => Vec::new(),
            ImpactRecording::History => history_times(t0, t_end),
        };
        let mut history = Vec::with_capacity(samples.len());
        let mut y = vec![0.0; y_end.len()];
        for &t in &samples {
            solution.interpolate(t, &mut y)?;
            let t = &t;
            let y = &y;
            let s = system.load(*t, y);
            let k = &s.kinematics;
            let e = self.element.evaluate(k);
            let ball = ball_state(k, self.element.bodies.core, self.element.bodies.cover);
            history.push(ImpactSample {
                t_s: *t - t0,
                normal_force_n: e.map_or(0.0, |e| e.force.normal_force_n),
                friction_n: e.map_or([0.0; 3], |e| e.force.friction_W.into()),
                cover_spin_radps: ball.w_W_cover.into(),
                core_spin_radps: ball.w_W_core.into(),
                volume_m3: e.map_or(0.0, |e| e.kinematics.geometry.volume_m3),
            });
            if let Some(h) = system.hosel_reaction(*t, y)? {
                hosel_history.push(HoselSample { t_s: *t - t0, ..h });
            }
        }
        let q = &y_end[n..];
        Ok(AttachedImpactOutcome {
            outcome: ImpactOutcome {
                launch,
                ball_velocity_W: ball_after.v_WB,
                ball_spin_W: spin,
                core_spin_W: ball_after.w_W_core,
                cover_spin_W: ball_after.w_W_cover,
                ball_position_W: ball_after.p_WB,
                rest_position_W: initial_ball_centre(mb, initial, self.element.bodies.core),
                smash_factor: launch.ball_speed_mps / club_speed_mps,
                contact_time_s: t_end - t0,
                peak_normal_force_n: peak_f,
                peak_time_s: peak_t - t0,
                normal_impulse_ns: q[3],
                normal_cor: -v_n_after / v_n_before,
                head_velocity_after_W: head_after.v_WG,
                head_angular_velocity_after_W: head_after.w_WH,
                energy: EnergyBalance {
                    kinetic_before_j: energy_before.kinetic_j,
                    kinetic_after_j: energy_after.kinetic_j,
                    cover_spring_after_j: spring_energy,
                    hysteresis_j: q[0],
                    friction_j: q[1],
                    cover_damping_j: q[2],
                    gravitational_change_j: energy_after.gravitational_j
                        - energy_before.gravitational_j,
                    // The engine's elastic energy includes the cover spring (a force element
                    // of `mb`), counted on its own above.
                    host_elastic_change_j: (energy_after.elastic_j - energy_before.elastic_j)
                        - (spring_energy - spring_before),
                },
                constraint_drift_m: drift
                    .max(system.inner.drift().max_before_projection.position_m),
                stats: solution.stats,
                history,
                final_state,
                initial_state: initial.clone(),
            },
            hosel_history,
        })
    }

    /// The hosel reaction at a whole state with the host elements (forward dynamics, then the
    /// joint reactions), or `None` without a hosel joint.
    pub fn hosel_reaction(
        &self,
        state: &State,
        host_elements: &[Arc<dyn ForceElement>],
        scratch: &mut Scratch,
    ) -> Result<Option<HoselSample>, ImpactError> {
        let elements = boxed(host_elements);
        hosel_reaction(self, state, &elements, scratch)
    }
}

fn hosel_reaction(
    impact: &AttachedImpact,
    state: &State,
    elements: &[Box<dyn ForceElement>],
    scratch: &mut Scratch,
) -> Result<Option<HoselSample>, ImpactError> {
    let Some(h) = impact.hosel else {
        return Ok(None);
    };
    let mb = &impact.multibody;
    let inputs = Inputs {
        joint_forces: None,
        elements,
    };
    mb.forward_dynamics(state, &inputs, scratch)?;
    let r = mb.joint_reactions(state, &inputs, scratch)?[h.body];
    let k = &scratch.kinematics;
    let p_O = k.point_position(Some(h.body), &Vector3::zeros());
    let p_K = k.point_position(Some(h.body), &h.p_B_K);
    let torque = r.moment + (p_O - p_K).cross(&r.force);
    Ok(Some(HoselSample {
        t_s: state.t,
        force_n: r.force.into(),
        torque_nm: torque.into(),
    }))
}

fn initial_ball_centre(mb: &Multibody, state: &State, core: usize) -> Vector3<f64> {
    let o = mb.bodies()[core].q_offset;
    Vector3::new(state.q[o], state.q[o + 1], state.q[o + 2])
}

/// `(nq, nv)` of the first `n_host` bodies (the host's coordinates come first).
fn host_nq(mb: &Multibody, n_host: usize) -> (usize, usize) {
    match mb.bodies().get(n_host) {
        Some(b) => (b.q_offset, b.v_offset),
        None => (mb.nq(), mb.nv()),
    }
}

/// Number of quadratures appended to the multibody state.
const QUADRATURES: usize = 4;

/// Spacing of the recorded history [s] (samples of the continuous solution, both ends
/// included).
pub const HISTORY_SPACING_S: f64 = 1e-6;

/// The sample times of a history from `t0` to `t_end`: every [`HISTORY_SPACING_S`] and the
/// end.
fn history_times(t0: f64, t_end: f64) -> Vec<f64> {
    let count = ((t_end - t0) / HISTORY_SPACING_S).floor() as usize;
    let mut times: Vec<f64> = (0..=count)
        .map(|i| t0 + i as f64 * HISTORY_SPACING_S)
        .filter(|&t| t < t_end)
        .collect();
    times.push(t_end);
    times
}

/// The peak normal force and its time on the continuous solution: Brent's search
/// ([`crate::search::brent_maximise`]) between the accepted steps around the largest sampled
/// force, started at that sample (its first step is the parabola through the three), to
/// 1e-12 s: the force then varies by far less than its round-off. The largest sample itself
/// where it has no accepted step on both sides.
fn refine_peak(
    system: &mut ImpactSystem<'_>,
    solution: &ode::Solution,
    peak: &PeakTracker,
) -> Result<(f64, f64), ImpactError> {
    let (t_largest, f_largest) = peak.largest;
    let Some((lo, hi)) = peak.bracket else {
        return Ok((t_largest, f_largest));
    };
    let impact = system.impact;
    let mut y = vec![0.0; solution.y.len()];
    let mut failure = None;
    // Brent keeps the best point it evaluated, so the result is never below the sample.
    let (t, f) = crate::search::brent_maximise(
        |t| {
            if let Err(e) = solution.interpolate(t, &mut y) {
                failure = Some(e);
                return f64::NEG_INFINITY;
            }
            let k = system.kinematics_at(t, &y);
            impact
                .element
                .evaluate(k)
                .map_or(0.0, |e| e.force.normal_force_n)
        },
        lo,
        hi,
        t_largest,
        1e-12,
    );
    match failure {
        Some(e) => Err(e.into()),
        None => Ok((t, f)),
    }
}

/// The largest normal force at the accepted steps and the accepted steps on both sides of it
/// (for [`refine_peak`]).
#[derive(Clone, Copy, Debug, Default)]
struct PeakTracker {
    /// The last accepted step's time, if any.
    last_t: Option<f64>,
    /// The largest sample `(t, f)` so far, and the step before it.
    largest: (f64, f64),
    before_largest: Option<f64>,
    /// The steps before and after the largest sample, once the one after is known.
    bracket: Option<(f64, f64)>,
}

impl PeakTracker {
    fn push(&mut self, t: f64, f: f64) {
        let previous = self.last_t;
        if previous.is_some() && previous == Some(self.largest.0) {
            self.bracket = self.before_largest.map(|t0| (t0, t));
        }
        if previous.is_none() || f > self.largest.1 {
            self.largest = (t, f);
            self.before_largest = previous;
            self.bracket = None;
        }
        self.last_t = Some(t);
    }
}

/// The ODE system of one impact: the multibody system plus the quadratures.
struct ImpactSystem<'m> {
    inner: MultibodySystem<'m>,
    impact: &'m AttachedImpact,
    n: usize,
    state: State,
    scratch: Scratch,
    /// Whether `scratch` holds the kinematics of `state`.
    loaded: bool,
    /// `(t, q, v)` of the last right-hand side, whose kinematics the inner system's scratch
    /// holds (the event function and the post-step hook are called at the state of the last
    /// stage, so they reuse it).
    rhs_t: f64,
    rhs_y: Vec<f64>,
    rhs_valid: bool,
    peak: PeakTracker,
    w: WSolver,
}

/// The structured solver of `(I - h gamma J) x = b` for the Rosenbrock-W method. `J` holds
/// only the stiff part of the impact: the contact force's dependence on the relative
/// velocity of the cover's contact point, `dvdot/dv = M^-1 G^T D G` (`G`: the 3 x nv Jacobian
/// of that relative velocity, `D = dF/dv` of [`contact_force_velocity_jacobian`]); every other
/// block is zero (allowed by a W-method). Its inverse is a rank-3 update of the identity
/// (Sherman-Morrison-Woodbury): `x_v = b_v + h gamma U (I - h gamma D A)^-1 D G b_v` with
/// `U = M^-1 G^T` and `A = G U` (the contact's inverse effective mass), so a step needs
/// three solves with the factorised mass matrix and 3 x 3 algebra, no n x n matrix.
///
/// With flexible bodies and the exponential integrator, its low-rank form also holds their
/// stiff elastic modes ([`StiffModes`]). With flexible bodies and a W-method the stiff
/// part also holds their elastic damping, `-M^-1 C` on the
/// elastic rates (`C` of [`Multibody::elastic_damping`], constant): then `W = M^-1 (M + h gamma S)` with
/// `S = C - G^T D G`, solved densely (`x_v = (M + h gamma S)^-1 M b_v`, one LU of the
/// `nv x nv` matrix per step, reused by the stages, which share `h gamma`).
struct WSolver {
    active: bool,
    /// Whether the contact's rank-3 part is in `J` at this step.
    contact: bool,
    /// The dense path (flexible bodies): `M`, `S` and the LU of `M + h gamma S`.
    dense: Option<DenseW>,
    /// `G`, row-major (3 x nv).
    g: Vec<f64>,
    /// `U = M^-1 G^T`, column-major (nv x 3), then the stiff modes' columns `M^-1 y_i`: the
    /// exponential integrator's `P`.
    u: Vec<f64>,
    /// `D G`, row-major (3 x nv), then the stiff modes' constant rows `-lambda_i y_i^T`: the
    /// exponential integrator's `Q`, and the dense path's `G^T D G`.
    dg: Vec<f64>,
    d: Matrix3<f64>,
    da: Matrix3<f64>,
    dydt: Vec<f64>,
    /// The exponential integrator with flexible bodies: the stiff elastic damping as `n_s`
    /// more rank-one terms of `J = P Q` after the contact's three (see [`StiffModes`]).
    modes: Option<StiffModes>,
}

/// Elastic damping rates above which a mode of `-M^-1 C` goes into the exponential
/// integrator's linear part [1/s]. Slower ones are integrated explicitly: the impact's steps
/// reach about 20 us, so `|lambda h| < 0.4` for them. Measured on the default u0666 club
/// (docs/impact.md, "The flexible club on the exponential method"): 5e4 keeps 9 modes and
/// takes 100 steps, 2e4 keeps 11 and takes 84, all 18 take 80.
pub(crate) const STIFF_ELASTIC_RATE_PER_S: f64 = 2e4;

/// The flexible bodies' stiff elastic damping in the exponential integrator's low-rank form
/// `J = P Q`: after the contact's three columns `M^-1 G^T` and rows `D G` (zero while the
/// ball is not touching), one column `M^-1 y_i` and row `-lambda_i y_i^T` per stiff mode.
///
/// The modes: `M_0^-1 C x_i = lambda_i x_i` with `x_i^T M_0 x_j = delta_ij` at the impact's
/// first state (`multibody::generalized_symmetric_eigen`), `y_i = M_0 x_i`, so `C = sum_i
/// lambda_i y_i y_i^T`. The stiff ones (`lambda_i >` [`STIFF_ELASTIC_RATE_PER_S`]) give
/// `-M^-1 C_s`, `C_s` their part of `C`, with the mass matrix `M` of each step; the rest of
/// the damping stays in the explicit part. For the default club on its loaded grip: 1 mode
/// of 3 for u0111, 4 of 9 for u0333, 11 of 18 for u0666 (rates up to 1.7e7 1/s).
struct StiffModes {
    /// `y_i`, row after row (`nv` each).
    y: Vec<f64>,
    /// `lambda_i` [1/s].
    rates: Vec<f64>,
}

impl StiffModes {
    /// The modes of `C` (`nv x nv`) at the mass matrix `m0` with rates above
    /// `threshold_per_s`; `None` if `m0` is not positive definite.
    fn new(c: &DMatrix<f64>, m0: &DMatrix<f64>, threshold_per_s: f64) -> Option<Self> {
        let (values, shapes) = crate::multibody::generalized_symmetric_eigen(m0, c)?;
        let (mut y, mut rates) = (Vec::new(), Vec::new());
        for (lambda, x) in values.iter().zip(shapes.column_iter()) {
            if *lambda > threshold_per_s {
                y.extend((m0 * x).iter());
                rates.push(*lambda);
            }
        }
        Some(Self { y, rates })
    }

    /// The number of stiff modes.
    fn count(&self) -> usize {
        self.rates.len()
    }
}

impl WSolver {
    /// With `modes`, the rows of `Q` after the contact's are written once.
    fn new(nv: usize, n: usize, dense: bool, modes: Option<StiffModes>) -> Self {
        let rank = 3 + modes.as_ref().map_or(0, StiffModes::count);
        let mut dg = vec![0.0; rank * nv];
        if let Some(m) = &modes {
            for ((row, yi), lambda) in dg[3 * nv..]
                .chunks_exact_mut(nv)
                .zip(m.y.chunks_exact(nv))
                .zip(&m.rates)
            {
                for (q, y) in row.iter_mut().zip(yi) {
                    *q = -lambda * y;
                }
            }
        }
        Self {
            active: false,
            contact: false,
            dense: dense.then(|| DenseW::new(nv)),
            g: vec![0.0; 3 * nv],
            u: vec![0.0; rank * nv],
            dg,
            d: Matrix3::zeros(),
            da: Matrix3::zeros(),
            dydt: vec![0.0; n],
            modes,
        }
    }

    /// The rank of the low-rank form: 3, plus the stiff modes.
    fn rank(&self) -> usize {
        3 + self.modes.as_ref().map_or(0, StiffModes::count)
    }
}

impl<'m> ImpactSystem<'m> {
    /// With `modes` (the exponential integrator with flexible bodies) the stiff elastic modes
    /// join the contact in the low-rank form; without, a flexible model gets the dense `W`.
    fn new(
        impact: &'m AttachedImpact,
        elements: Vec<Box<dyn ForceElement>>,
        modes: Option<StiffModes>,
    ) -> Self {
        let mb = &impact.multibody;
        let mut inner = MultibodySystem::new(mb);
        inner.projection = impact.solver.projection;
        inner.elements = elements;
        Self {
            inner,
            impact,
            n: mb.nq() + mb.nv(),
            state: mb.state(),
            scratch: mb.scratch(),
            loaded: false,
            rhs_t: 0.0,
            rhs_y: vec![0.0; mb.nq() + mb.nv()],
            rhs_valid: false,
            peak: PeakTracker::default(),
            w: WSolver::new(
                mb.nv(),
                mb.nq() + mb.nv() + QUADRATURES,
                impact.elastic_damping.is_some() && modes.is_none(),
                modes,
            ),
        }
    }

    /// Whether `(t, y)` is the state of the last right-hand side (and it succeeded).
    fn at_last_rhs(&self, t: f64, y: &[f64]) -> bool {
        self.rhs_valid && t == self.rhs_t && y[..self.n] == self.rhs_y[..]
    }

    /// Body kinematics at `(t, y)`: those of the last right-hand side or of the last load if
    /// the state is the same, else computed into the own scratch.
    fn kinematics_at(&mut self, t: f64, y: &[f64]) -> &Kinematics {
        let n = self.n;
        if self.at_last_rhs(t, y) {
            return &self.inner.scratch().kinematics;
        }
        let nq = self.impact.multibody.nq();
        let same = self.loaded
            && t == self.state.t
            && y[..nq] == *self.state.q.as_slice()
            && y[nq..n] == *self.state.v.as_slice();
        if same {
            &self.scratch.kinematics
        } else {
            &self.load(t, y).kinematics
        }
    }

    /// Kinematics at `(t, y)` into the own scratch.
    fn load(&mut self, t: f64, y: &[f64]) -> &Scratch {
        let nq = self.impact.multibody.nq();
        self.state.t = t;
        self.state.q.as_mut_slice().copy_from_slice(&y[..nq]);
        self.state.v.as_mut_slice().copy_from_slice(&y[nq..self.n]);
        self.impact
            .multibody
            .kinematics(&self.state, &mut self.scratch);
        self.loaded = true;
        &self.scratch
    }

    /// The hosel reaction at `(t, y)`.
    fn hosel_reaction(&mut self, t: f64, y: &[f64]) -> Result<Option<HoselSample>, ImpactError> {
        if self.impact.hosel.is_none() {
            return Ok(None);
        }
        self.load(t, y);
        hosel_reaction(
            self.impact,
            &self.state,
            &self.inner.elements,
            &mut self.scratch,
        )
    }
}

impl OdeSystem for ImpactSystem<'_> {
    fn dimension(&self) -> usize {
        self.n + QUADRATURES
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.n;
        self.inner.rhs(t, &y[..n], &mut dydt[..n]);
        self.rhs_t = t;
        self.rhs_y.copy_from_slice(&y[..n]);
        self.rhs_valid = self.inner.error().is_none();
        let scratch = self.inner.scratch();
        // The contact element's own numbers of this evaluation (its reports), not a second
        // evaluation of the contact.
        let r = &scratch.element_reports()[self.impact.contact_report..];
        dydt[n] = r[CONTACT_REPORT_HYSTERESIS_W];
        dydt[n + 1] = r[CONTACT_REPORT_FRICTION_W];
        dydt[n + 2] = self
            .impact
            .spring
            .damping_power_w(&y[self.impact.multibody.nq()..n]);
        dydt[n + 3] = r[CONTACT_REPORT_NORMAL_N];
    }

    fn prepare_w(&mut self, t: f64, y: &[f64]) -> bool {
        if !self.at_last_rhs(t, y) {
            let mut dydt = std::mem::take(&mut self.w.dydt);
            self.rhs(t, y, &mut dydt);
            self.w.dydt = dydt;
        }
        self.w.active = false;
        self.w.contact = false;
        if !self.rhs_valid {
            return true;
        }
        let impact = self.impact;
        let mb = &impact.multibody;
        let nv = mb.nv();
        let scratch = self.inner.scratch();
        let k = &scratch.kinematics;
        let w = &mut self.w;
        if let Some(e) = impact.element.evaluate(k) {
            let ck = &e.kinematics;
            w.d = contact_force_velocity_jacobian(
                &impact.contact,
                ck.geometry.volume_m3,
                ck.normal_velocity_mps,
                &ck.tangential_velocity_W,
                &ck.geometry.normal_W,
            );
            let bodies = &impact.element.bodies;
            mb.relative_point_jacobian(
                scratch,
                bodies.cover,
                bodies.head,
                &ck.geometry.point_W,
                &mut w.g,
            );
            w.u[..3 * nv].copy_from_slice(&w.g);
            if w.dense.is_none() {
                for r in 0..3 {
                    mb.solve_mass_matrix(scratch, &mut w.u[r * nv..(r + 1) * nv]);
                }
            }
            // D G (3 x nv): the rows of Q in J = U (D G) for the exponential integrator, and
            // the dense path's G^T (D G).
            let (g0, g12) = w.g[..3 * nv].split_at(nv);
            let (g1, g2) = g12.split_at(nv);
            for (r, dg) in w.dg[..3 * nv].chunks_exact_mut(nv).enumerate() {
                let (d0, d1, d2) = (w.d[(r, 0)], w.d[(r, 1)], w.d[(r, 2)]);
                for (((o, a), b), c) in dg.iter_mut().zip(g0).zip(g1).zip(g2) {
                    *o = d0 * a + d1 * b + d2 * c;
                }
            }
            if w.dense.is_none() {
                let mut a = Matrix3::zeros();
                for (i, gi) in w.g[..3 * nv].chunks_exact(nv).enumerate() {
                    for (j, uj) in w.u[..3 * nv].chunks_exact(nv).enumerate() {
                        a[(i, j)] = gi.iter().zip(uj).map(|(x, y)| x * y).sum();
                    }
                }
                w.da = w.d * a;
            }
            w.contact = true;
        }
        if let Some(modes) = &w.modes {
            // P = [M^-1 G^T | M^-1 y_i], Q = [D G | -lambda_i y_i^T] (the modes' rows are
            // constant); the contact's zero while the ball is not touching.
            if !w.contact {
                w.u[..3 * nv].fill(0.0);
                w.dg[..3 * nv].fill(0.0);
            }
            for (col, yi) in w.u[3 * nv..]
                .chunks_exact_mut(nv)
                .zip(modes.y.chunks_exact(nv))
            {
                col.copy_from_slice(yi);
                mb.solve_mass_matrix(scratch, col);
            }
            w.active = true;
            return true;
        }
        if let (Some(dw), Some(c)) = (w.dense.as_mut(), impact.elastic_damping.as_ref()) {
            // S = C (elastic rates) - G^T D G (contact), M from the last evaluation.
            dw.mass.copy_from(scratch.mass_matrix());
            dw.stiff.copy_from(c);
            if w.contact {
                for i in 0..nv {
                    for j in 0..nv {
                        let mut gdg = 0.0;
                        for r in 0..3 {
                            gdg += w.g[r * nv + i] * w.dg[r * nv + j];
                        }
                        dw.stiff[(i, j)] -= gdg;
                    }
                }
            }
            dw.invalidate();
            w.active = true;
        } else {
            w.active = w.contact;
        }
        true
    }

    fn solve_w(&mut self, h_gamma: f64, b: &mut [f64]) {
        let w = &mut self.w;
        if !w.active {
            return;
        }
        let mb = &self.impact.multibody;
        let (nq, nv) = (mb.nq(), mb.nv());
        let bv = &mut b[nq..nq + nv];
        if let Some(dw) = w.dense.as_mut() {
            dw.solve(h_gamma, bv);
            return;
        }
        let mut gb = Vector3::zeros();
        for r in 0..3 {
            gb[r] = (0..nv).map(|c| w.g[r * nv + c] * bv[c]).sum();
        }
        let m = Matrix3::identity() - h_gamma * w.da;
        let Some(inv) = m.try_inverse() else {
            return;
        };
        let z = h_gamma * (inv * (w.d * gb));
        for (c, x) in bv.iter_mut().enumerate() {
            *x += w.u[c] * z[0] + w.u[nv + c] * z[1] + w.u[2 * nv + c] * z[2];
        }
    }

    fn low_rank_w(&self) -> Option<ode::LowRankW<'_>> {
        let w = &self.w;
        if w.dense.is_some() {
            return None;
        }
        let mb = &self.impact.multibody;
        Some(ode::LowRankW {
            offset: mb.nq(),
            len: mb.nv(),
            rank: if w.active { w.rank() } else { 0 },
            p: &w.u,
            q: &w.dg,
        })
    }

    fn max_low_rank(&self) -> usize {
        self.w.rank()
    }

    fn event_count(&self) -> usize {
        1
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        let impact = self.impact;
        let k = self.kinematics_at(t, y);
        g[0] = impact.element.depth_m(k);
    }

    fn event_direction(&self, _index: usize) -> ode::EventDirection {
        ode::EventDirection::Falling
    }

    fn after_step(&mut self, t: f64, y: &mut [f64]) -> bool {
        let n = self.n;
        let changed = self.inner.after_step(t, &mut y[..n]);
        // The steppers evaluate the right-hand side at the accepted state: its contact
        // report, still in the inner scratch, is the normal force there.
        let f = if self.at_last_rhs(t, y) {
            self.inner.scratch().element_reports()
                [self.impact.contact_report + CONTACT_REPORT_NORMAL_N]
        } else {
            let impact = self.impact;
            let k = self.kinematics_at(t, y);
            impact
                .element
                .evaluate(k)
                .map_or(0.0, |e| e.force.normal_force_n)
        };
        self.peak.push(t, f);
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impact::full_club::FullClubImpact;
    use crate::impact::ImpactParams;
    use crate::shaft::RitzCounts;

    /// The default club's full-club impact model with the Ritz shaft of `counts`: its mass
    /// matrix at the model's neutral state, and `C`.
    fn club(counts: RitzCounts) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut impact = ImpactParams::default();
        impact.full_club.ritz_coordinates = counts;
        let full = FullClubImpact::new(
            &crate::club::ClubParams::default(),
            &crate::ball::BallParams::default(),
            &impact,
            9.81,
        )
        .unwrap();
        let mb = &full.attached().multibody;
        let mut scratch = mb.scratch();
        let m = mb.mass_matrix(&mb.state(), &mut scratch).unwrap().clone();
        (m, full.attached().elastic_damping.clone().unwrap())
    }

    #[test]
    fn all_elastic_modes_rebuild_c_and_m_inv_y_are_eigenvectors_of_m_inv_c_to_1e_9() {
        // With every mode (threshold 0) sum_i lambda_i y_i y_i^T = C, and C M^-1 y_i =
        // lambda_i y_i (M^-1 C x_i = lambda_i x_i for x_i = M^-1 y_i), relative to the
        // largest entry of C; the solver's rows of Q are -lambda_i y_i^T after the contact's
        // three, which are zero before a step.
        let (m, c) = club(RitzCounts::uniform(3));
        let nv = m.nrows();
        let modes = StiffModes::new(&c, &m, 0.0).unwrap();
        let scale = c.amax();
        let mut rebuilt = DMatrix::<f64>::zeros(nv, nv);
        let minv = m.clone().try_inverse().unwrap();
        for (yi, &lambda) in modes.y.chunks_exact(nv).zip(&modes.rates) {
            let yi = DVector::from_column_slice(yi);
            rebuilt += &yi * yi.transpose() * lambda;
            let r = &c * (&minv * &yi) - &yi * lambda;
            assert!(
                r.amax() < 1e-9 * scale,
                "rate {lambda:e}: eigen-residual {:e} of {scale:e}",
                r.amax()
            );
        }
        let e = (&rebuilt - &c).amax();
        assert!(e < 1e-9 * scale, "C rebuilt to {e:e} of {scale:e}");
        let (y, rates) = (modes.y.clone(), modes.rates.clone());
        let w = WSolver::new(nv, 1, false, Some(modes));
        assert_eq!(w.rank(), 3 + rates.len());
        assert_eq!((w.dg.len(), w.u.len()), (w.rank() * nv, w.rank() * nv));
        assert!(w.dg[..3 * nv].iter().all(|&x| x == 0.0));
        for (i, (yi, &lambda)) in y.chunks_exact(nv).zip(&rates).enumerate() {
            for (j, &yij) in yi.iter().enumerate() {
                assert_eq!(w.dg[(3 + i) * nv + j], -lambda * yij, "Q[{}, {j}]", 3 + i);
            }
        }
    }

    #[test]
    fn the_stiff_elastic_modes_are_those_above_the_threshold_and_the_rest_of_m_inv_c_is_slower() {
        // u0666: the kept rates exceed STIFF_ELASTIC_RATE_PER_S, and M^-1 (C - C_s), what the
        // explicit part carries, has no rate above it (its eigenvalues, 1e-6 slack).
        let (m, c) = club(RitzCounts::uniform(6));
        let nv = m.nrows();
        let modes = StiffModes::new(&c, &m, STIFF_ELASTIC_RATE_PER_S).unwrap();
        let kept = modes.count();
        assert!(
            (1..18).contains(&kept),
            "u0666 keeps {kept} of its 18 elastic modes"
        );
        assert!(modes.rates.iter().all(|&r| r > STIFF_ELASTIC_RATE_PER_S));
        let mut rest = c.clone();
        for (yi, &lambda) in modes.y.chunks_exact(nv).zip(&modes.rates) {
            let yi = DVector::from_column_slice(yi);
            rest -= &yi * yi.transpose() * lambda;
        }
        let minv = m.clone().try_inverse().unwrap();
        let fastest = (&minv * &rest)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(0.0, f64::max);
        println!(
            "u0666: {kept} stiff modes {:?}; fastest left {fastest:e} 1/s",
            modes.rates
        );
        assert!(
            fastest < STIFF_ELASTIC_RATE_PER_S * (1.0 + 1e-6),
            "the explicit part keeps a rate {fastest:e} above {STIFF_ELASTIC_RATE_PER_S:e}"
        );
    }
}
