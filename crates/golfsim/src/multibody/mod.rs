//! The general multibody dynamics engine.
//!
//! A model is data ([`MultibodyDescription`]: bodies with mass, centre of mass and full inertia
//! tensor; joints on a tree; point loop constraints; spring-damper elements) compiled into an
//! immutable [`Multibody`]. A [`State`] holds `(t, q, v)`; a per-thread [`Scratch`] holds every
//! computed number so that evaluations never allocate.
//!
//! Algorithms (Featherstone, *Rigid Body Dynamics Algorithms*, 2008), as methods on the model:
//! - [`Multibody::mass_matrix`] (CRBA), [`Multibody::inverse_dynamics`] (RNEA),
//! - [`Multibody::forward_dynamics`] (CRBA + RNEA + Cholesky, then Lagrange multipliers of the
//!   loop constraints by a pseudo-inverse of `J M^-1 J^T`, so redundant equations work),
//! - [`Multibody::forward_dynamics_aba`] (ABA, tree only, an independent cross-check),
//! - flexible bodies ([`FlexibleBody`], [`Multibody::with_flexible_bodies`]): elastic
//!   coordinates with mass elements and attachment frames, differentiated by [`Dual2`],
//! - [`Multibody::joint_reactions`], [`Multibody::project`] (drift control),
//!   [`Multibody::energy`], [`Multibody::momentum`].
//!
//! [`MultibodySystem`] adapts a model to [`crate::ode::OdeSystem`]. [`export`] writes URDF and
//! MJCF. See `docs/multibody.md` for the design and the flexible-body interface.

mod description;
pub mod dual;
mod dynamics;
pub mod export;
mod flexible;
mod forces;
mod linalg;
mod model;
pub mod models;
pub mod spatial;
mod spline;
mod system;

pub use description::{
    diagonal_inertia, BodyDescription, ConstraintDescription, ConstraintOptions,
    ForceElementDescription, JointDescription, JointKind, MultibodyDescription, PrescribedMotion,
    WORLD,
};
pub use dual::{Dual2, DualPose};
pub use dynamics::{
    ConstraintResidual, Energy, Inputs, Kinematics, ProjectionReport, Scratch, State,
};
pub use flexible::{
    FlexibleBody, FlexibleBodySpec, FlexibleInfo, FlexibleTerms, MassElement, PoseKinematics,
};
pub use forces::{
    ForceContext, ForceElement, ForceOutput, JointSpringDamper, JointTorque, JointTorqueLaw,
    LinearSpringDamper, PointForce, PointForceLaw, PointPair, RotationalSpringDamper,
};
pub(crate) use linalg::generalized_symmetric_eigen;
pub use model::{Body, JointKinematics, JointModel, Multibody, PointConstraint};
pub use spatial::{Force, Inertia, Motion, Transform};
pub use spline::{CubicSpline, PoseSample, PoseSpline, PoseSplineDescription, PoseTrajectory};
pub(crate) use system::DenseW;
pub use system::{DriftReport, MultibodyEvent, MultibodyEventFn, MultibodySystem};

/// Errors of the multibody engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MultibodyError {
    /// Invalid input: names the field, the value and the rule.
    #[error("{field} = {value}: {rule}")]
    Invalid {
        /// The field, with its path.
        field: String,
        /// The offending value.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A singular matrix met during an evaluation.
    #[error("singular {what} at t = {t} s, q = {q:?}")]
    Singular {
        /// Which matrix.
        what: String,
        /// Time [s].
        t: f64,
        /// Configuration reached.
        q: Vec<f64>,
    },
    /// A model feature that an operation does not support.
    #[error("{0}")]
    Unsupported(String),
}

impl MultibodyError {
    /// An [`MultibodyError::Invalid`] error.
    pub fn invalid(
        field: &str,
        value: impl std::fmt::Display,
        rule: impl std::fmt::Display,
    ) -> Self {
        MultibodyError::Invalid {
            field: field.to_string(),
            value: value.to_string(),
            rule: rule.to_string(),
        }
    }
}
