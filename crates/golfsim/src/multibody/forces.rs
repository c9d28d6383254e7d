//! Force elements: the plug-in point for joint torques (muscles, passive torques), springs and
//! dampers, and point forces between bodies (the ball-face contact).

use nalgebra::{DVector, Matrix3, Vector3};

use super::dynamics::Kinematics;
use super::model::Multibody;
use super::spatial::Force;

/// What a force element sees: time, state and the body kinematics of the current evaluation.
pub struct ForceContext<'a> {
    /// The model.
    pub model: &'a Multibody,
    /// Time [s].
    pub t: f64,
    /// Position coordinates.
    pub q: &'a [f64],
    /// Velocity coordinates.
    pub v: &'a [f64],
    /// Body kinematics (poses and velocities) at `(t, q, v)`.
    pub kinematics: &'a Kinematics,
}

impl ForceContext<'_> {
    /// World position of a point given in a body's frame (`None`: the world).
    pub fn point_position(&self, body: Option<usize>, p_body: &Vector3<f64>) -> Vector3<f64> {
        self.kinematics.point_position(body, p_body)
    }
    /// World velocity of a point fixed in a body.
    pub fn point_velocity(&self, body: Option<usize>, p_body: &Vector3<f64>) -> Vector3<f64> {
        self.kinematics.point_velocity(body, p_body)
    }
    /// World orientation `R_WB` of a body (identity for the world).
    pub fn body_rotation(&self, body: Option<usize>) -> Matrix3<f64> {
        self.kinematics.body_rotation(body)
    }
    /// World angular velocity of a body.
    pub fn body_angular_velocity(&self, body: Option<usize>) -> Vector3<f64> {
        self.kinematics.body_angular_velocity(body)
    }
}

/// Where a force element adds its forces.
pub struct ForceOutput<'a> {
    /// Generalised forces (length `nv`), added directly to the joint equations.
    pub generalized: &'a mut DVector<f64>,
    /// Spatial forces on each body, in world coordinates about the world origin.
    pub body_forces_world: &'a mut [Force],
    /// The element's own report slots ([`ForceElement::report_count`] of them, zero on
    /// entry): numbers it computes anyway and its owner needs at the same state (the
    /// dissipated powers of an energy balance), read back from the scratch
    /// (`Scratch::element_reports`) instead of evaluated a second time.
    pub reports: &'a mut [f64],
}

impl ForceOutput<'_> {
    /// Add a force `f_world` acting at world point `p_world` on `body` (ignored for the world).
    pub fn add_point_force(
        &mut self,
        body: Option<usize>,
        p_world: &Vector3<f64>,
        f_world: &Vector3<f64>,
    ) {
        if let Some(b) = body {
            self.body_forces_world[b] += Force::at_point(p_world, f_world);
        }
    }
    /// Add a pure moment (world components) on `body`.
    pub fn add_moment(&mut self, body: Option<usize>, m_world: &Vector3<f64>) {
        if let Some(b) = body {
            self.body_forces_world[b].moment += m_world;
        }
    }
    /// Add a generalised force to velocity coordinate `v_index`.
    pub fn add_generalized(&mut self, v_index: usize, value: f64) {
        self.generalized[v_index] += value;
    }
}

/// A force element. It must not depend on accelerations. Elements are shared between
/// threads (`&self`); one that needs scratch space keeps it per thread itself.
pub trait ForceElement: Send + Sync {
    /// Add this element's forces.
    fn apply(&self, context: &ForceContext, output: &mut ForceOutput);
    /// Potential energy stored in the element [J] (0 for non-conservative elements), for
    /// energy balances.
    fn potential_energy(&self, _context: &ForceContext) -> f64 {
        0.0
    }
    /// Number of numbers the element writes into [`ForceOutput::reports`] at each evaluation
    /// (0 by default).
    fn report_count(&self) -> usize {
        0
    }
}

/// A linear spring-damper between two points (see
/// [`ForceElementDescription::LinearSpringDamper`](super::ForceElementDescription)).
#[derive(Clone, Debug)]
pub struct LinearSpringDamper {
    /// Body a (`None`: world).
    pub body_a: Option<usize>,
    /// Point on a [m].
    pub point_a: Vector3<f64>,
    /// Body b (`None`: world).
    pub body_b: Option<usize>,
    /// Point on b [m].
    pub point_b: Vector3<f64>,
    /// [N/m].
    pub stiffness: f64,
    /// [N s/m].
    pub damping: f64,
    /// [m].
    pub rest_length: f64,
}

impl ForceElement for LinearSpringDamper {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let pa = c.point_position(self.body_a, &self.point_a);
        let pb = c.point_position(self.body_b, &self.point_b);
        let d = pb - pa;
        let length = d.norm();
        if length < 1e-15 {
            return;
        }
        let u = d / length;
        let rate = u.dot(
            &(c.point_velocity(self.body_b, &self.point_b)
                - c.point_velocity(self.body_a, &self.point_a)),
        );
        let tension = self.stiffness * (length - self.rest_length) + self.damping * rate;
        out.add_point_force(self.body_a, &pa, &(u * tension));
        out.add_point_force(self.body_b, &pb, &(-u * tension));
    }
    fn potential_energy(&self, c: &ForceContext) -> f64 {
        let d = c.point_position(self.body_b, &self.point_b)
            - c.point_position(self.body_a, &self.point_a);
        0.5 * self.stiffness * (d.norm() - self.rest_length).powi(2)
    }
}

/// An isotropic rotational spring-damper between two bodies' frames.
#[derive(Clone, Debug)]
pub struct RotationalSpringDamper {
    /// Body a (`None`: world).
    pub body_a: Option<usize>,
    /// Body b.
    pub body_b: usize,
    /// `R_a^T R_b` at rest.
    pub rest_rotation_ab: Matrix3<f64>,
    /// [N m/rad].
    pub stiffness: f64,
    /// [N m s/rad].
    pub damping: f64,
}

impl RotationalSpringDamper {
    fn rotation_vector_world(&self, c: &ForceContext) -> Vector3<f64> {
        let ra = c.body_rotation(self.body_a);
        let rb = c.body_rotation(Some(self.body_b));
        // Deviation R_dev = R_a^T R_b R_rest^T, rotation vector in a's coordinates.
        let dev = ra.transpose() * rb * self.rest_rotation_ab.transpose();
        let rot = nalgebra::Rotation3::from_matrix_unchecked(dev);
        ra * rot.scaled_axis()
    }
}

impl ForceElement for RotationalSpringDamper {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let theta = self.rotation_vector_world(c);
        let w_rel =
            c.body_angular_velocity(Some(self.body_b)) - c.body_angular_velocity(self.body_a);
        let m = -theta * self.stiffness - w_rel * self.damping;
        out.add_moment(Some(self.body_b), &m);
        out.add_moment(self.body_a, &(-m));
    }
    fn potential_energy(&self, c: &ForceContext) -> f64 {
        0.5 * self.stiffness * self.rotation_vector_world(c).norm_squared()
    }
}

/// A spring-damper on one scalar joint coordinate.
#[derive(Clone, Debug)]
pub struct JointSpringDamper {
    /// Index in `q`.
    pub q_index: usize,
    /// Index in `v`.
    pub v_index: usize,
    /// Stiffness.
    pub stiffness: f64,
    /// Damping.
    pub damping: f64,
    /// Rest position.
    pub rest_position: f64,
}

impl ForceElement for JointSpringDamper {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let tau = -self.stiffness * (c.q[self.q_index] - self.rest_position)
            - self.damping * c.v[self.v_index];
        out.add_generalized(self.v_index, tau);
    }
    fn potential_energy(&self, c: &ForceContext) -> f64 {
        0.5 * self.stiffness * (c.q[self.q_index] - self.rest_position).powi(2)
    }
}

/// The signature of a joint torque law: `(t [s], q, dq/dt) -> generalised force`.
pub type JointTorqueLaw = dyn Fn(f64, f64, f64) -> f64 + Send + Sync;

/// A joint torque as a function of time, joint position and joint velocity (the muscle torque
/// generators and passive torques plug in here).
pub struct JointTorque {
    q_index: usize,
    v_index: usize,
    law: Box<JointTorqueLaw>,
}

impl JointTorque {
    /// A torque on scalar coordinate `coordinate` of `joint`.
    pub fn new(
        model: &Multibody,
        joint: &str,
        coordinate: usize,
        law: Box<JointTorqueLaw>,
    ) -> Result<Self, super::MultibodyError> {
        let (q_index, v_index) = model.joint_coordinate(joint, coordinate)?;
        Ok(Self {
            q_index,
            v_index,
            law,
        })
    }
}

impl ForceElement for JointTorque {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let tau = (self.law)(c.t, c.q[self.q_index], c.v[self.v_index]);
        out.add_generalized(self.v_index, tau);
    }
}

/// What a point-force law sees: the two points' world positions and velocities.
#[derive(Clone, Copy, Debug)]
pub struct PointPair {
    /// Time [s].
    pub t: f64,
    /// World position of the point on body a [m].
    pub position_a: Vector3<f64>,
    /// World velocity of the point on body a [m/s].
    pub velocity_a: Vector3<f64>,
    /// World position of the point on body b [m].
    pub position_b: Vector3<f64>,
    /// World velocity of the point on body b [m/s].
    pub velocity_b: Vector3<f64>,
}

/// The signature of a point-force law: returns the world force on body b (and its point of
/// application); body a receives the opposite force at the same point.
pub type PointForceLaw = dyn Fn(&PointPair) -> (Vector3<f64>, Vector3<f64>) + Send + Sync;

/// Equal and opposite point forces between two bodies (the ball-face contact plugs in here).
pub struct PointForce {
    body_a: Option<usize>,
    point_a: Vector3<f64>,
    body_b: Option<usize>,
    point_b: Vector3<f64>,
    law: Box<PointForceLaw>,
}

impl PointForce {
    /// Between point `point_a` of `body_a` and `point_b` of `body_b` (`None`: the world).
    /// `law` returns `(force on b [N], application point [m])`, both in world coordinates.
    pub fn new(
        body_a: Option<usize>,
        point_a: Vector3<f64>,
        body_b: Option<usize>,
        point_b: Vector3<f64>,
        law: Box<PointForceLaw>,
    ) -> Self {
        Self {
            body_a,
            point_a,
            body_b,
            point_b,
            law,
        }
    }
}

impl ForceElement for PointForce {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let pair = PointPair {
            t: c.t,
            position_a: c.point_position(self.body_a, &self.point_a),
            velocity_a: c.point_velocity(self.body_a, &self.point_a),
            position_b: c.point_position(self.body_b, &self.point_b),
            velocity_b: c.point_velocity(self.body_b, &self.point_b),
        };
        let (f, at) = (self.law)(&pair);
        out.add_point_force(self.body_b, &at, &f);
        out.add_point_force(self.body_a, &at, &(-f));
    }
}
