//! The serde description of a multibody model: bodies on a tree of joints, loop constraints,
//! data-only force elements and solver options. Compiled into an immutable
//! [`Multibody`](super::Multibody) by [`Multibody::new`](super::Multibody::new).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::spline::{PoseSplineDescription, PoseTrajectory};

/// The parent name that denotes the fixed world frame.
pub const WORLD: &str = "world";

/// A whole model.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MultibodyDescription {
    /// Gravitational acceleration in the world frame [m/s^2]. Default `(0, 0, -9.81)`
    /// (01-conventions.md: `+Z` up, g = 9.81 m/s^2).
    pub gravity_mps2: [f64; 3],
    /// Bodies, each with the joint to its parent. A parent must be declared before its
    /// children (or be `"world"`).
    pub bodies: Vec<BodyDescription>,
    /// Holonomic loop constraints.
    pub constraints: Vec<ConstraintDescription>,
    /// Force elements that are pure data (springs, dampers). Closures plug in through
    /// [`ForceElement`](super::ForceElement) instead.
    pub force_elements: Vec<ForceElementDescription>,
    /// Constraint solver and drift control options.
    pub constraint_options: ConstraintOptions,
}

impl Default for MultibodyDescription {
    fn default() -> Self {
        Self {
            gravity_mps2: [0.0, 0.0, -9.81],
            bodies: Vec::new(),
            constraints: Vec::new(),
            force_elements: Vec::new(),
            constraint_options: ConstraintOptions::default(),
        }
    }
}

/// A rigid body and the joint that connects it to its parent.
///
/// The body frame coincides with the joint's child frame: the joint's placement locates it in
/// the parent's body frame, and the mass properties are given in it.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDescription {
    /// Unique body name.
    pub name: String,
    /// Parent body name, or `"world"`.
    pub parent: String,
    /// The joint to the parent.
    pub joint: JointDescription,
    /// Mass [kg], >= 0 (a zero-mass body is allowed if the tree below it has mass).
    pub mass_kg: f64,
    /// Centre of mass in the body frame [m].
    pub com_m: [f64; 3],
    /// Inertia tensor about the centre of mass, body-frame axes [kg m^2]; symmetric, positive
    /// semi-definite and satisfying the triangle inequality.
    pub inertia_kgm2: [[f64; 3]; 3],
}

/// A joint: its kind and the pose of its frame in the parent body's frame.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    /// Unique joint name.
    pub name: String,
    /// The kind of joint and its axes (in the joint frame).
    pub kind: JointKind,
    /// Origin of the joint frame in the parent's body frame [m].
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Orientation of the joint frame in the parent's body frame, a quaternion `(w, x, y, z)`
    /// (normalised on compile). Default identity.
    #[serde(default = "identity_quaternion")]
    pub orientation_wxyz: [f64; 4],
}

fn identity_quaternion() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

/// Joint kinds. Axes are in the joint frame; they are normalised on compile.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum JointKind {
    /// One rotation `q` [rad] about `axis`.
    Revolute {
        /// Rotation axis.
        axis: [f64; 3],
    },
    /// One translation `q` [m] along `axis`.
    Prismatic {
        /// Translation axis.
        axis: [f64; 3],
    },
    /// Two rotations: `R = R(first_axis, q0) R(second_axis, q1)`; the second axis is carried by
    /// the first rotation (a Cardan joint).
    Universal {
        /// First axis, fixed in the parent.
        first_axis: [f64; 3],
        /// Second axis, fixed in the child.
        second_axis: [f64; 3],
    },
    /// Three rotations (a ball joint): `q = quaternion (w, x, y, z)` of the child relative to
    /// the joint frame, `v = angular velocity` in child coordinates.
    Spherical,
    /// A ball joint like [`Spherical`](Self::Spherical), with `v` the angular velocity of the
    /// child relative to the parent in *joint-frame* (parent-side) coordinates. The same
    /// freedoms; the mass matrix differs: for a child whose centre of mass is at the joint and
    /// whose rotational inertia is isotropic (a uniform spherical shell turning about its
    /// centre), its kinetic energy `(w_p + v)^T J (w_p + v) / 2` does not depend on `q` in these
    /// coordinates, so the engine computes and factors that block once (see
    /// `Multibody::constant_body`).
    SphericalParentFrame,
    /// No relative motion.
    Fixed,
    /// Six degrees of freedom. `q = (position [m] in the joint frame, quaternion w, x, y, z)`,
    /// `v = (angular velocity, velocity of the body origin)`, both in body coordinates.
    Free,
    /// Zero degrees of freedom: the child's pose relative to the joint frame is a given smooth
    /// function of time.
    Prescribed {
        /// The motion.
        motion: PrescribedMotion,
    },
}

/// The motion of a prescribed joint.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PrescribedMotion {
    /// Natural cubic splines through positions and Y-X-Z Euler angles.
    Spline(PoseSplineDescription),
    /// Any smooth trajectory given in code (not serialisable).
    #[serde(skip)]
    Custom(Arc<dyn PoseTrajectory>),
}

/// A holonomic loop constraint.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ConstraintDescription {
    /// Point `point_a_m` of `body_a` coincides with point `point_b_m` of `body_b` (three
    /// equations). With `body_b = "world"` the point is fixed in the world at `point_b_m`.
    /// The multiplier is the world-frame force on `body_a` at its point.
    PointCoincident {
        /// Constraint name.
        name: String,
        /// First body.
        body_a: String,
        /// The point in `body_a`'s frame [m].
        point_a_m: [f64; 3],
        /// Second body, or `"world"`.
        body_b: String,
        /// The point in `body_b`'s frame (the world if `"world"`) [m].
        point_b_m: [f64; 3],
    },
}

/// Force elements that are pure data.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceElementDescription {
    /// A spring-damper along the line between two points:
    /// `F = k (L - L0) + c dL/dt`, pulling the points together when positive.
    LinearSpringDamper {
        /// Element name.
        name: String,
        /// First body (or `"world"`).
        body_a: String,
        /// Attachment point in `body_a`'s frame [m].
        point_a_m: [f64; 3],
        /// Second body (or `"world"`).
        body_b: String,
        /// Attachment point in `body_b`'s frame [m].
        point_b_m: [f64; 3],
        /// Stiffness [N/m], >= 0.
        stiffness_n_per_m: f64,
        /// Damping [N s/m], >= 0.
        damping_n_s_per_m: f64,
        /// Rest length [m], >= 0.
        rest_length_m: f64,
    },
    /// A rotational spring-damper between two bodies' frames: moment on `body_b`
    /// `-k theta - c (w_b - w_a)`, with `theta` the rotation vector of `R_a^T R_b` (in `body_a`
    /// coordinates) relative to the orientation they have at `q = 0`; the opposite moment acts
    /// on `body_a`. Isotropic, so the moment is the exact gradient of `k |theta|^2 / 2`.
    RotationalSpringDamper {
        /// Element name.
        name: String,
        /// First body (or `"world"`).
        body_a: String,
        /// Second body.
        body_b: String,
        /// Stiffness [N m/rad], >= 0.
        stiffness_n_m_per_rad: f64,
        /// Damping [N m s/rad], >= 0.
        damping_n_m_s_per_rad: f64,
    },
    /// A spring-damper on one coordinate of a joint: `tau = -k (q - q0) - c dq/dt`.
    JointSpringDamper {
        /// Element name.
        name: String,
        /// Joint name.
        joint: String,
        /// Which of the joint's coordinates (0 for a one-DOF joint).
        coordinate: usize,
        /// Stiffness [N m/rad or N/m], >= 0.
        stiffness: f64,
        /// Damping [N m s/rad or N s/m], >= 0.
        damping: f64,
        /// Rest position [rad or m].
        rest_position: f64,
    },
}

/// Constraint solver and drift control.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ConstraintOptions {
    /// Baumgarte time constant [s]: the acceleration-level constraint is
    /// `c'' + (2/T) c' + (1/T^2) c = 0` (critically damped). `None` disables it. Default `None`:
    /// the projection of [`MultibodySystem`](super::MultibodySystem) keeps residuals near
    /// 1e-13 m by itself, while Baumgarte adds eigenvalues `-1/T` that cost steps at tight
    /// tolerances (measured on the torso loop at rtol 1e-11: 239 steps without, 2444 with
    /// T = 0.02 s). Use it (e.g. 0.02 s) when integrating without projection.
    pub baumgarte_time_constant_s: Option<f64>,
    /// Relative eigenvalue threshold below which a direction of `J M^-1 J^T` is treated as
    /// redundant (pseudo-inverse). Default 1e-10.
    pub rank_tolerance: f64,
    /// Position projection stops when the constraint residual is below this [m].
    /// Default 1e-13 m.
    pub projection_tolerance_m: f64,
    /// Maximum Gauss-Newton iterations of the position projection. Default 10.
    pub projection_max_iterations: usize,
}

impl Default for ConstraintOptions {
    fn default() -> Self {
        Self {
            baumgarte_time_constant_s: None,
            rank_tolerance: 1e-10,
            projection_tolerance_m: 1e-13,
            projection_max_iterations: 10,
        }
    }
}

impl BodyDescription {
    /// A convenience constructor.
    pub fn new(
        name: &str,
        parent: &str,
        joint: JointDescription,
        mass_kg: f64,
        com_m: [f64; 3],
        inertia_kgm2: [[f64; 3]; 3],
    ) -> Self {
        Self {
            name: name.to_string(),
            parent: parent.to_string(),
            joint,
            mass_kg,
            com_m,
            inertia_kgm2,
        }
    }
}

impl JointDescription {
    /// A joint at `position_m` with identity orientation.
    pub fn new(name: &str, kind: JointKind, position_m: [f64; 3]) -> Self {
        Self {
            name: name.to_string(),
            kind,
            position_m,
            orientation_wxyz: identity_quaternion(),
        }
    }
}

/// A diagonal inertia tensor.
pub fn diagonal_inertia(ixx: f64, iyy: f64, izz: f64) -> [[f64; 3]; 3] {
    [[ixx, 0.0, 0.0], [0.0, iyy, 0.0], [0.0, 0.0, izz]]
}
