//! The compiled, immutable multibody model and its joint models.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::description::{
    ConstraintDescription, ConstraintOptions, ForceElementDescription, JointKind,
    MultibodyDescription, PrescribedMotion, WORLD,
};
use super::flexible::{FlexibleBodySpec, FlexibleInfo, FlexibleTerms};
use super::forces::{ForceElement, JointSpringDamper, LinearSpringDamper, RotationalSpringDamper};
use super::spatial::{axis_angle, quaternion_matrix, Inertia, Motion, Transform};
use super::spline::{PoseSpline, PoseTrajectory};
use super::MultibodyError;

/// A compiled joint model.
#[derive(Clone, Debug)]
pub enum JointModel {
    /// Rotation about a unit axis.
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Translation along a unit axis.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Two rotations, `R(a0, q0) R(a1, q1)`.
    Universal {
        /// First unit axis.
        first: Vector3<f64>,
        /// Second unit axis.
        second: Vector3<f64>,
    },
    /// Rigid connection.
    Fixed,
    /// Three rotations with a quaternion (a ball joint), angular velocity in child
    /// coordinates.
    Spherical,
    /// Three rotations with a quaternion, angular velocity in joint-frame (parent-side)
    /// coordinates ([`JointKind::SphericalParentFrame`](super::JointKind::SphericalParentFrame)).
    SphericalParentFrame,
    /// Six degrees of freedom with a quaternion.
    Free,
    /// A pose given as a function of time.
    Prescribed(Arc<dyn PoseTrajectory>),
}

impl JointModel {
    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointModel::Revolute { .. } | JointModel::Prismatic { .. } => 1,
            JointModel::Universal { .. } => 2,
            JointModel::Spherical | JointModel::SphericalParentFrame => 4,
            JointModel::Fixed | JointModel::Prescribed(_) => 0,
            JointModel::Free => 7,
        }
    }
    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        match self {
            JointModel::Free => 6,
            JointModel::Spherical | JointModel::SphericalParentFrame => 3,
            _ => self.nq(),
        }
    }
}

/// The output of the joint calculation (Featherstone's `jcalc`).
#[derive(Clone, Copy, Debug)]
pub struct JointKinematics {
    /// Transform from the joint frame to the child body frame.
    pub transform: Transform,
    /// Motion subspace columns in child coordinates (first `nv` used).
    pub subspace: [Motion; 6],
    /// Joint velocity in child coordinates.
    pub velocity: Motion,
    /// Velocity-product (and prescribed) acceleration term in child coordinates.
    pub bias: Motion,
}

impl JointModel {
    /// Joint kinematics for coordinates `q`, `v` at time `t`.
    pub fn calc(&self, q: &[f64], v: &[f64], t: f64) -> JointKinematics {
        let mut subspace = [Motion::zero(); 6];
        let (transform, velocity, bias) = self.calc_into(q, v, t, &mut subspace);
        JointKinematics {
            transform,
            subspace,
            velocity,
            bias,
        }
    }

    /// Joint kinematics, writing the first `nv` motion-subspace columns into `subspace`
    /// (the rest are left untouched); returns `(transform, velocity, bias)`.
    #[inline]
    pub fn calc_into(
        &self,
        q: &[f64],
        v: &[f64],
        t: f64,
        subspace: &mut [Motion; 6],
    ) -> (Transform, Motion, Motion) {
        self.constant_subspace_into(subspace);
        self.calc_varying_into(q, v, t, subspace)
    }

    /// Writes the motion subspace of a joint whose subspace does not depend on `q` (revolute,
    /// prismatic, fixed, spherical, free) into `subspace`; writes nothing for the others
    /// (universal, spherical in the parent frame, prescribed), whose columns
    /// [`Self::calc_varying_into`] writes. A scratch holds these columns from its creation
    /// on, so the kinematics need not rewrite them at every evaluation.
    pub fn constant_subspace_into(&self, subspace: &mut [Motion; 6]) {
        match self {
            JointModel::Revolute { axis } => subspace[0] = Motion::new(*axis, Vector3::zeros()),
            JointModel::Prismatic { axis } => subspace[0] = Motion::new(Vector3::zeros(), *axis),
            JointModel::Fixed => {}
            JointModel::Spherical | JointModel::Free => {
                let nv = self.nv();
                for (k, col) in subspace.iter_mut().take(nv).enumerate() {
                    *col = Motion::zero();
                    if k < 3 {
                        col.angular[k] = 1.0;
                    } else {
                        col.linear[k - 3] = 1.0;
                    }
                }
            }
            JointModel::Universal { .. }
            | JointModel::SphericalParentFrame
            | JointModel::Prescribed(_) => {}
        }
    }

    /// [`Self::calc_into`] for a `subspace` that already holds the constant columns
    /// ([`Self::constant_subspace_into`]): writes only the columns that depend on `q`.
    #[inline]
    pub fn calc_varying_into(
        &self,
        q: &[f64],
        v: &[f64],
        t: f64,
        subspace: &mut [Motion; 6],
    ) -> (Transform, Motion, Motion) {
        let mut transform = Transform::identity();
        let mut velocity = Motion::zero();
        let mut bias = Motion::zero();
        match self {
            JointModel::Revolute { axis } => {
                transform.rotation = axis_angle(axis, q[0]).transpose();
                velocity = Motion::new(axis * v[0], Vector3::zeros());
            }
            JointModel::Prismatic { axis } => {
                transform.translation = axis * q[0];
                velocity = Motion::new(Vector3::zeros(), axis * v[0]);
            }
            JointModel::Universal { first, second } => {
                let r0 = axis_angle(first, q[0]);
                let r1 = axis_angle(second, q[1]);
                transform.rotation = (r0 * r1).transpose();
                let s0 = r1.tr_mul(first);
                subspace[0] = Motion::new(s0, Vector3::zeros());
                subspace[1] = Motion::new(*second, Vector3::zeros());
                velocity = subspace[0] * v[0] + subspace[1] * v[1];
                bias = Motion::new(s0.cross(second) * (v[0] * v[1]), Vector3::zeros());
            }
            JointModel::Fixed => {}
            JointModel::Spherical => {
                transform.rotation = quaternion_matrix(q[0], q[1], q[2], q[3]).transpose();
                velocity = Motion::new(Vector3::new(v[0], v[1], v[2]), Vector3::zeros());
            }
            JointModel::SphericalParentFrame => {
                // Child coordinates of the joint-frame axes: the columns of R^T, so the child's
                // relative angular velocity is R^T v. Its apparent derivative in the child,
                // d(R^T)/dt v = -w_c x (R^T v) = -w_c x w_c, is zero: no velocity-product term.
                let rt = quaternion_matrix(q[0], q[1], q[2], q[3]).transpose();
                transform.rotation = rt;
                for (k, col) in subspace.iter_mut().take(3).enumerate() {
                    *col = Motion::new(rt.column(k).into_owned(), Vector3::zeros());
                }
                velocity = Motion::new(rt * Vector3::new(v[0], v[1], v[2]), Vector3::zeros());
            }
            JointModel::Free => {
                let r = quaternion_matrix(q[3], q[4], q[5], q[6]);
                transform = Transform::from_pose(&r, &Vector3::new(q[0], q[1], q[2]));
                velocity = Motion::new(
                    Vector3::new(v[0], v[1], v[2]),
                    Vector3::new(v[3], v[4], v[5]),
                );
            }
            JointModel::Prescribed(motion) => {
                let s = motion.sample(t);
                transform = Transform::from_pose(&s.rotation, &s.position_m);
                let w_b = s.rotation.tr_mul(&s.angular_velocity_radps);
                let v_b = s.rotation.tr_mul(&s.velocity_mps);
                velocity = Motion::new(w_b, v_b);
                bias = Motion::new(
                    s.rotation.tr_mul(&s.angular_acceleration_radps2),
                    s.rotation.tr_mul(&s.acceleration_mps2) - w_b.cross(&v_b),
                );
            }
        }
        (transform, velocity, bias)
    }
}

/// A compiled body with its parent joint.
#[derive(Clone, Debug)]
pub struct Body {
    /// Body name.
    pub name: String,
    /// Parent body index (`None` for the world).
    pub parent: Option<usize>,
    /// Joint name.
    pub joint_name: String,
    /// Joint model.
    pub joint: JointModel,
    /// Placement of the joint frame in the parent body frame (`joint_X_parent`).
    pub placement: Transform,
    /// Offset of the joint's coordinates in `q`.
    pub q_offset: usize,
    /// Offset of the joint's coordinates in `v`.
    pub v_offset: usize,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass in the body frame [m].
    pub com_m: Vector3<f64>,
    /// Inertia about the centre of mass [kg m^2].
    pub inertia_com_kgm2: Matrix3<f64>,
    /// Spatial inertia about the body origin (the rigid part of a flexible body).
    pub inertia: Inertia,
    /// The flexible-body model, if the body is flexible (its elastic coordinates follow the
    /// joint's in `q` and `v`).
    pub flexible: Option<FlexibleInfo>,
    /// The parent's attachment frame this body's joint sits on (flexible parents only;
    /// `None`: the parent's body frame).
    pub attachment: Option<usize>,
}

/// A compiled point-coincidence constraint (three equations `p_a - p_b = 0`, world frame).
#[derive(Clone, Debug)]
pub struct PointConstraint {
    /// Name.
    pub name: String,
    /// Body a (`None`: world).
    pub body_a: Option<usize>,
    /// Point on a, body-a frame [m].
    pub point_a: Vector3<f64>,
    /// Body b (`None`: world).
    pub body_b: Option<usize>,
    /// Point on b, body-b frame [m].
    pub point_b: Vector3<f64>,
}

/// The immutable multibody model: topology, mass properties, joints, constraints and force
/// elements. Share one `&Multibody` between threads; each thread owns a [`Scratch`](super::Scratch).
#[derive(Clone)]
pub struct Multibody {
    pub(crate) bodies: Vec<Body>,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) constraints: Vec<PointConstraint>,
    pub(crate) options: ConstraintOptions,
    pub(crate) elements: Vec<Arc<dyn ForceElement>>,
    /// For each velocity index, the body that owns it.
    pub(crate) dof_body: Vec<usize>,
    /// The sparsity of the mass matrix and its constant coordinates.
    pub(crate) mass_tree: super::linalg::MassTree,
    /// For each body, whether its rows of the mass matrix never change ([`constant_bodies`]):
    /// CRBA skips them and their factor is computed once, when the model is built.
    pub(crate) constant_body: Vec<bool>,
    /// The mass matrix's constant entries (zero elsewhere), `nv x nv`.
    pub(crate) constant_mass: nalgebra::DMatrix<f64>,
    /// Their `L^T L` factor (zero elsewhere), `nv x nv`.
    pub(crate) constant_factor: nalgebra::DMatrix<f64>,
    /// For each body, whether its joint placement is the identity (the joint transform is
    /// then the body's transform from its parent, no composition).
    pub(crate) placement_identity: Vec<bool>,
    /// Indices of the flexible bodies, in tree order.
    pub(crate) flexible: Vec<usize>,
    pub(crate) description: MultibodyDescription,
}

impl std::fmt::Debug for Multibody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multibody")
            .field("bodies", &self.bodies.len())
            .field("nq", &self.nq)
            .field("nv", &self.nv)
            .field("constraints", &self.constraints.len())
            .field("force_elements", &self.elements.len())
            .finish()
    }
}

fn find_body(bodies: &[Body], field: &str, name: &str) -> Result<Option<usize>, MultibodyError> {
    if name == WORLD {
        return Ok(None);
    }
    bodies
        .iter()
        .position(|b| b.name == name)
        .map(Some)
        .ok_or_else(|| MultibodyError::invalid(field, name, "must be \"world\" or a body name"))
}

fn finite3(field: &str, v: &[f64; 3]) -> Result<Vector3<f64>, MultibodyError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(MultibodyError::invalid(
            field,
            format!("{v:?}"),
            "must be finite",
        ))
    }
}

fn unit_axis(field: &str, v: &[f64; 3]) -> Result<Vector3<f64>, MultibodyError> {
    let a = finite3(field, v)?;
    let n = a.norm();
    if n < 1e-12 {
        return Err(MultibodyError::invalid(
            field,
            format!("{v:?}"),
            "must be a non-zero vector (it is normalised)",
        ));
    }
    Ok(a / n)
}

fn non_negative(field: &str, x: f64) -> Result<f64, MultibodyError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(MultibodyError::invalid(field, x, "must be finite and >= 0"))
    }
}

impl Multibody {
    /// Validate and compile a description (all bodies rigid).
    pub fn new(description: &MultibodyDescription) -> Result<Self, MultibodyError> {
        Self::with_flexible_bodies(description, &[])
    }

    /// Validate and compile a description in which the bodies named in `flexible` are
    /// flexible (see [`FlexibleBody`](super::FlexibleBody)).
    pub fn with_flexible_bodies(
        description: &MultibodyDescription,
        flexible: &[FlexibleBodySpec],
    ) -> Result<Self, MultibodyError> {
        for (k, spec) in flexible.iter().enumerate() {
            let f = |s: &str| format!("flexible[{k}] ({}).{s}", spec.body);
            if !description.bodies.iter().any(|b| b.name == spec.body) {
                return Err(MultibodyError::invalid(
                    &f("body"),
                    &spec.body,
                    "must name a body of the description",
                ));
            }
            if flexible[..k].iter().any(|o| o.body == spec.body) {
                return Err(MultibodyError::invalid(
                    &f("body"),
                    &spec.body,
                    "must be declared flexible only once",
                ));
            }
            validate_flexible(&f(""), spec)?;
            for (child, a) in &spec.children {
                match description.bodies.iter().find(|b| &b.name == child) {
                    Some(c) if c.parent == spec.body => {}
                    _ => {
                        return Err(MultibodyError::invalid(
                            &f("children"),
                            child,
                            "must name a body whose parent is this flexible body",
                        ))
                    }
                }
                if *a >= spec.model.attachment_count() {
                    return Err(MultibodyError::invalid(
                        &f(&format!("children ({child})")),
                        a,
                        format!(
                            "attachment index must be < attachment_count() = {}",
                            spec.model.attachment_count()
                        ),
                    ));
                }
                if flexible
                    .iter()
                    .flat_map(|o| o.children.iter())
                    .filter(|(c, _)| c == child)
                    .count()
                    > 1
                {
                    return Err(MultibodyError::invalid(
                        &f("children"),
                        child,
                        "must be attached only once",
                    ));
                }
            }
        }
        let mut flexible_bodies = Vec::new();
        let gravity = finite3("gravity_mps2", &description.gravity_mps2)?;
        let mut bodies: Vec<Body> = Vec::with_capacity(description.bodies.len());
        let mut nq = 0;
        let mut nv = 0;
        let mut dof_body = Vec::new();
        let mut joint_names: Vec<&str> = Vec::new();
        for (i, b) in description.bodies.iter().enumerate() {
            let f = |s: &str| format!("bodies[{i}] ({}).{s}", b.name);
            if b.name.is_empty() || b.name == WORLD {
                return Err(MultibodyError::invalid(
                    &format!("bodies[{i}].name"),
                    format!("{:?}", b.name),
                    "must be non-empty and not \"world\"",
                ));
            }
            if bodies.iter().any(|o| o.name == b.name) {
                return Err(MultibodyError::invalid(
                    &f("name"),
                    &b.name,
                    "must be unique among bodies",
                ));
            }
            if joint_names.contains(&b.joint.name.as_str()) || b.joint.name.is_empty() {
                return Err(MultibodyError::invalid(
                    &f("joint.name"),
                    format!("{:?}", b.joint.name),
                    "must be non-empty and unique among joints",
                ));
            }
            joint_names.push(&b.joint.name);
            let parent = if b.parent == WORLD {
                None
            } else {
                match bodies.iter().position(|o| o.name == b.parent) {
                    Some(p) => Some(p),
                    None => {
                        return Err(MultibodyError::invalid(
                            &f("parent"),
                            &b.parent,
                            "must be \"world\" or the name of a body declared earlier",
                        ))
                    }
                }
            };
            let mass = non_negative(&f("mass_kg"), b.mass_kg)?;
            let com = finite3(&f("com_m"), &b.com_m)?;
            let ic = Matrix3::from_fn(|r, c| b.inertia_kgm2[r][c]);
            validate_inertia(&f("inertia_kgm2"), &ic)?;
            let joint = match &b.joint.kind {
                JointKind::Revolute { axis } => JointModel::Revolute {
                    axis: unit_axis(&f("joint.kind.axis"), axis)?,
                },
                JointKind::Prismatic { axis } => JointModel::Prismatic {
                    axis: unit_axis(&f("joint.kind.axis"), axis)?,
                },
                JointKind::Universal {
                    first_axis,
                    second_axis,
                } => {
                    let a0 = unit_axis(&f("joint.kind.first_axis"), first_axis)?;
                    let a1 = unit_axis(&f("joint.kind.second_axis"), second_axis)?;
                    if a0.cross(&a1).norm() < 1e-6 {
                        return Err(MultibodyError::invalid(
                            &f("joint.kind.second_axis"),
                            format!("{second_axis:?}"),
                            "must not be parallel to first_axis",
                        ));
                    }
                    JointModel::Universal {
                        first: a0,
                        second: a1,
                    }
                }
                JointKind::Fixed => JointModel::Fixed,
                JointKind::Spherical => JointModel::Spherical,
                JointKind::SphericalParentFrame => JointModel::SphericalParentFrame,
                JointKind::Free => JointModel::Free,
                JointKind::Prescribed { motion } => match motion {
                    PrescribedMotion::Spline(s) => JointModel::Prescribed(Arc::new(
                        PoseSpline::new(&f("joint.kind.motion"), s)?,
                    )),
                    PrescribedMotion::Custom(m) => JointModel::Prescribed(m.clone()),
                },
            };
            let pos = finite3(&f("joint.position_m"), &b.joint.position_m)?;
            let qw = b.joint.orientation_wxyz;
            let qn = qw.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !qn.is_finite() || qn < 1e-12 {
                return Err(MultibodyError::invalid(
                    &f("joint.orientation_wxyz"),
                    format!("{qw:?}"),
                    "must be a finite, non-zero quaternion",
                ));
            }
            let placement =
                Transform::from_pose(&quaternion_matrix(qw[0], qw[1], qw[2], qw[3]), &pos);
            let (jq, jv) = (joint.nq(), joint.nv());
            let flex = flexible
                .iter()
                .find(|s| s.body == b.name)
                .map(|s| FlexibleInfo {
                    model: s.model.clone(),
                    index: flexible_bodies.len(),
                    n_e: s.model.coordinate_count(),
                    q_offset: nq + jq,
                    v_offset: nv + jv,
                });
            let n_e = flex.as_ref().map_or(0, |f| f.n_e);
            if flex.is_some() {
                flexible_bodies.push(i);
            }
            let attachment = flexible
                .iter()
                .flat_map(|s| s.children.iter())
                .find(|(c, _)| c == &b.name)
                .map(|(_, a)| *a);
            for _ in 0..jv + n_e {
                dof_body.push(i);
            }
            bodies.push(Body {
                name: b.name.clone(),
                parent,
                joint_name: b.joint.name.clone(),
                joint,
                placement,
                q_offset: nq,
                v_offset: nv,
                mass_kg: mass,
                com_m: com,
                inertia_com_kgm2: ic,
                inertia: Inertia::from_com(mass, &com, &ic),
                flexible: flex,
                attachment,
            });
            nq += jq + n_e;
            nv += jv + n_e;
        }
        let mut constraints = Vec::new();
        for (k, c) in description.constraints.iter().enumerate() {
            match c {
                ConstraintDescription::PointCoincident {
                    name,
                    body_a,
                    point_a_m,
                    body_b,
                    point_b_m,
                } => {
                    let f = |s: &str| format!("constraints[{k}] ({name}).{s}");
                    let a = find_body(&bodies, &f("body_a"), body_a)?;
                    let b = find_body(&bodies, &f("body_b"), body_b)?;
                    if a == b {
                        return Err(MultibodyError::invalid(
                            &f("body_b"),
                            body_b,
                            "must differ from body_a",
                        ));
                    }
                    constraints.push(PointConstraint {
                        name: name.clone(),
                        body_a: a,
                        point_a: finite3(&f("point_a_m"), point_a_m)?,
                        body_b: b,
                        point_b: finite3(&f("point_b_m"), point_b_m)?,
                    });
                }
            }
        }
        let o = &description.constraint_options;
        if let Some(tc) = o.baumgarte_time_constant_s {
            if !(tc.is_finite() && tc > 0.0) {
                return Err(MultibodyError::invalid(
                    "constraint_options.baumgarte_time_constant_s",
                    tc,
                    "must be > 0 (or null to disable)",
                ));
            }
        }
        if !(o.rank_tolerance > 0.0 && o.rank_tolerance < 1.0) {
            return Err(MultibodyError::invalid(
                "constraint_options.rank_tolerance",
                o.rank_tolerance,
                "must be in (0, 1)",
            ));
        }
        if !(o.projection_tolerance_m > 0.0 && o.projection_tolerance_m.is_finite()) {
            return Err(MultibodyError::invalid(
                "constraint_options.projection_tolerance_m",
                o.projection_tolerance_m,
                "must be > 0",
            ));
        }
        // For each velocity index, the one just above it in the tree (`NO_PARENT` at a root):
        // the previous coordinate of the same body, else the last coordinate of the nearest
        // ancestor that has any.
        let mut dof_parent = vec![super::linalg::NO_PARENT; nv];
        for (i, b) in bodies.iter().enumerate() {
            let count = b.joint.nv() + b.flexible.as_ref().map_or(0, |f| f.n_e);
            if count == 0 {
                continue;
            }
            let mut above = super::linalg::NO_PARENT;
            let mut p = bodies[i].parent;
            while let Some(j) = p {
                let cj = bodies[j].joint.nv() + bodies[j].flexible.as_ref().map_or(0, |f| f.n_e);
                if cj > 0 {
                    above = bodies[j].v_offset + cj - 1;
                    break;
                }
                p = bodies[j].parent;
            }
            dof_parent[b.v_offset] = above;
            for k in 1..count {
                dof_parent[b.v_offset + k] = b.v_offset + k - 1;
            }
        }
        let constant_body = constant_bodies(&bodies);
        let placement_identity = bodies
            .iter()
            .map(|b| b.placement == Transform::identity())
            .collect();
        let mut constant_dof = vec![false; nv];
        for (b, &c) in bodies.iter().zip(&constant_body) {
            if c {
                constant_dof[b.v_offset..b.v_offset + b.joint.nv()].fill(true);
            }
        }
        let mut model = Multibody {
            bodies,
            nq,
            nv,
            gravity,
            constraints,
            options: o.clone(),
            elements: Vec::new(),
            dof_body,
            mass_tree: super::linalg::MassTree::new(dof_parent, &constant_dof),
            constant_body,
            constant_mass: nalgebra::DMatrix::zeros(nv, nv),
            constant_factor: nalgebra::DMatrix::zeros(nv, nv),
            placement_identity,
            flexible: flexible_bodies,
            description: description.clone(),
        };
        model.set_constant_blocks(&constant_dof);
        for (k, e) in description.force_elements.iter().enumerate() {
            let element: Arc<dyn ForceElement> = match e {
                ForceElementDescription::LinearSpringDamper {
                    name,
                    body_a,
                    point_a_m,
                    body_b,
                    point_b_m,
                    stiffness_n_per_m,
                    damping_n_s_per_m,
                    rest_length_m,
                } => {
                    let f = |s: &str| format!("force_elements[{k}] ({name}).{s}");
                    Arc::new(LinearSpringDamper {
                        body_a: find_body(&model.bodies, &f("body_a"), body_a)?,
                        point_a: finite3(&f("point_a_m"), point_a_m)?,
                        body_b: find_body(&model.bodies, &f("body_b"), body_b)?,
                        point_b: finite3(&f("point_b_m"), point_b_m)?,
                        stiffness: non_negative(&f("stiffness_n_per_m"), *stiffness_n_per_m)?,
                        damping: non_negative(&f("damping_n_s_per_m"), *damping_n_s_per_m)?,
                        rest_length: non_negative(&f("rest_length_m"), *rest_length_m)?,
                    })
                }
                ForceElementDescription::RotationalSpringDamper {
                    name,
                    body_a,
                    body_b,
                    stiffness_n_m_per_rad,
                    damping_n_m_s_per_rad,
                } => {
                    let f = |s: &str| format!("force_elements[{k}] ({name}).{s}");
                    let a = find_body(&model.bodies, &f("body_a"), body_a)?;
                    let b = find_body(&model.bodies, &f("body_b"), body_b)?.ok_or_else(|| {
                        MultibodyError::invalid(&f("body_b"), WORLD, "must be a body")
                    })?;
                    let q0 = model.neutral_configuration();
                    let r_a0 = a.map(|a| model.body_pose_at(&q0, a).0);
                    let r_b0 = model.body_pose_at(&q0, b).0;
                    let rest = r_a0.unwrap_or_else(Matrix3::identity).transpose() * r_b0;
                    Arc::new(RotationalSpringDamper {
                        body_a: a,
                        body_b: b,
                        rest_rotation_ab: rest,
                        stiffness: non_negative(
                            &f("stiffness_n_m_per_rad"),
                            *stiffness_n_m_per_rad,
                        )?,
                        damping: non_negative(&f("damping_n_m_s_per_rad"), *damping_n_m_s_per_rad)?,
                    })
                }
                ForceElementDescription::JointSpringDamper {
                    name,
                    joint,
                    coordinate,
                    stiffness,
                    damping,
                    rest_position,
                } => {
                    let f = |s: &str| format!("force_elements[{k}] ({name}).{s}");
                    let (qi, vi) = model.joint_coordinate(joint, *coordinate).map_err(|_| {
                        MultibodyError::invalid(
                            &f("joint/coordinate"),
                            format!("{joint}/{coordinate}"),
                            "must name a joint and one of its scalar coordinates (not a free joint)",
                        )
                    })?;
                    Arc::new(JointSpringDamper {
                        q_index: qi,
                        v_index: vi,
                        stiffness: non_negative(&f("stiffness"), *stiffness)?,
                        damping: non_negative(&f("damping"), *damping)?,
                        rest_position: *rest_position,
                    })
                }
            };
            model.elements.push(element);
        }
        Ok(model)
    }

    /// Add a force element given in code (muscles, contact). The model stays immutable once
    /// shared; add elements before sharing it.
    pub fn add_force_element(&mut self, element: Arc<dyn ForceElement>) {
        self.elements.push(element);
    }

    /// Where the reports of model element `index` (in the order added) start in
    /// `Scratch::element_reports`.
    pub fn report_offset(&self, index: usize) -> usize {
        self.elements[..index]
            .iter()
            .map(|e| e.report_count())
            .sum()
    }

    /// Number of force elements of the model (not counting a call's extra elements).
    pub fn force_element_count(&self) -> usize {
        self.elements.len()
    }

    /// The description this model was compiled from.
    pub fn description(&self) -> &MultibodyDescription {
        &self.description
    }
    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Number of velocity coordinates (degrees of freedom of the tree).
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Number of bodies.
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }
    /// The bodies, in tree order (parents first).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// Gravity [m/s^2].
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// Number of constraint equations (three per point constraint).
    pub fn constraint_rows(&self) -> usize {
        3 * self.constraints.len()
    }
    /// The loop constraints.
    pub fn constraints(&self) -> &[PointConstraint] {
        &self.constraints
    }
    /// The constraint options.
    pub fn constraint_options(&self) -> &ConstraintOptions {
        &self.options
    }
    /// The force elements.
    pub fn force_elements(&self) -> &[Arc<dyn ForceElement>] {
        &self.elements
    }
    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
    /// Index of the body whose parent joint has this name.
    pub fn joint_body(&self, joint: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.joint_name == joint)
    }
    /// `(q index, v index)` of scalar coordinate `k` of a joint (not for free joints).
    pub fn joint_coordinate(
        &self,
        joint: &str,
        k: usize,
    ) -> Result<(usize, usize), MultibodyError> {
        let i = self.joint_body(joint).ok_or_else(|| {
            MultibodyError::invalid("joint", joint, "must be the name of a joint")
        })?;
        let b = &self.bodies[i];
        if b.joint.kind_is_free() || k >= b.joint.nv() {
            return Err(MultibodyError::invalid(
                "coordinate",
                k,
                format!("must be < {} and the joint must not be free", b.joint.nv()),
            ));
        }
        Ok((b.q_offset + k, b.v_offset + k))
    }
    /// The flexible bodies' elastic damping `C = -dQ/d eta'` of their generalised forces,
    /// `nv x nv` (each body's `n_e x n_e` block at its velocity offset, zero elsewhere), by
    /// unit differences at rest; `None` without flexible bodies. Exact when the forces are
    /// linear in the rates (the Ritz beam's `-(K eta + beta K eta')`), otherwise a Jacobian
    /// approximation, as the Rosenbrock-W solvers that use it allow
    /// ([`MultibodySystem`](super::MultibodySystem), the attached impact). The stiff part of
    /// a flexible club: its overdamped torsion modes relax at about `beta omega^2`.
    pub fn elastic_damping(&self) -> Option<DMatrix<f64>> {
        if !self.has_flexible_bodies() {
            return None;
        }
        let mut c = DMatrix::zeros(self.nv(), self.nv());
        for f in self.bodies.iter().filter_map(|b| b.flexible.as_ref()) {
            let (n, o) = (f.n_e, f.v_offset);
            let eta = vec![0.0; n];
            let mut rate = vec![0.0; n];
            let (mut base, mut out) = (vec![0.0; n], vec![0.0; n]);
            f.model.generalized_forces(&eta, &rate, &mut base);
            for j in 0..n {
                rate[j] = 1.0;
                f.model.generalized_forces(&eta, &rate, &mut out);
                rate[j] = 0.0;
                for i in 0..n {
                    c[(o + i, o + j)] = -(out[i] - base[i]);
                }
            }
        }
        Some(c)
    }

    /// Whether any body is flexible.
    pub fn has_flexible_bodies(&self) -> bool {
        !self.flexible.is_empty()
    }
    /// `(q index, v index)` of elastic coordinate `k` of a flexible body.
    pub fn elastic_coordinate(
        &self,
        body: &str,
        k: usize,
    ) -> Result<(usize, usize), MultibodyError> {
        let i = self
            .body_index(body)
            .ok_or_else(|| MultibodyError::invalid("body", body, "must be a body name"))?;
        match &self.bodies[i].flexible {
            Some(f) if k < f.n_e => Ok((f.q_offset + k, f.v_offset + k)),
            Some(f) => Err(MultibodyError::invalid(
                "coordinate",
                k,
                format!("must be < n_e = {}", f.n_e),
            )),
            None => Err(MultibodyError::invalid("body", body, "must be flexible")),
        }
    }
    /// The neutral configuration: all joint angles zero, quaternions identity.
    pub fn neutral_configuration(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.nq);
        for b in &self.bodies {
            match b.joint {
                JointModel::Free => q[b.q_offset + 3] = 1.0,
                JointModel::Spherical | JointModel::SphericalParentFrame => q[b.q_offset] = 1.0,
                _ => {}
            }
        }
        q
    }

    /// World pose `(R_WB, p_WB)` of body `i` at configuration `q` (time 0 for prescribed
    /// joints). Allocation-free but not fast: for setup code.
    pub fn body_pose_at(&self, q: &DVector<f64>, i: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let mut chain = Vec::new();
        let mut k = Some(i);
        while let Some(j) = k {
            chain.push(j);
            k = self.bodies[j].parent;
        }
        let mut x = Transform::identity();
        for &j in chain.iter().rev() {
            let b = &self.bodies[j];
            let jq = &q.as_slice()[b.q_offset..b.q_offset + b.joint.nq()];
            let zero = [0.0; 6];
            let jk = b.joint.calc(jq, &zero[..b.joint.nv()], 0.0);
            let mut xp = jk.transform.compose(&b.placement);
            if let (Some(a), Some(p)) = (b.attachment, b.parent) {
                let f = self.bodies[p]
                    .flexible
                    .as_ref()
                    .expect("attachment on flexible");
                let mut terms = FlexibleTerms::new(f.model.as_ref());
                terms.attachment_poses(
                    f.model.as_ref(),
                    &q.as_slice()[f.q_offset..f.q_offset + f.n_e],
                );
                xp = xp.compose(&terms.attachment_transform[a]);
            }
            x = xp.compose(&x);
        }
        (x.pose_rotation(), x.translation)
    }
}

/// Which bodies have constant rows of the mass matrix: a rigid body on a free joint from the
/// world whose children, if any, are all *rotation-invariant leaves*, and those leaves. A
/// rotation-invariant leaf has no children, is rigid, turns on a
/// [`SphericalParentFrame`](JointModel::SphericalParentFrame) joint, has its centre of mass at
/// its origin (the joint centre) and an isotropic rotational inertia (exactly `j 1`: a uniform
/// spherical shell or sphere). In the free body's own coordinates its block is then constant
/// whatever the configuration: the free body's is its spatial inertia in its own frame plus
/// each leaf's, which turning about its centre of mass leaves unchanged, and a leaf's coupling
/// to it and its own block are `j 1` in joint-frame coordinates. (With child-frame
/// coordinates, [`Spherical`](JointModel::Spherical), the coupling is `j R` and changes.)
fn constant_bodies(bodies: &[Body]) -> Vec<bool> {
    let children = |i: usize| {
        bodies
            .iter()
            .enumerate()
            .filter(move |(_, o)| o.parent == Some(i))
    };
    let invariant_leaf = |c: usize| {
        let b = &bodies[c];
        let j = &b.inertia.rotational;
        matches!(b.joint, JointModel::SphericalParentFrame)
            && b.flexible.is_none()
            && children(c).next().is_none()
            && b.inertia.first_moment == Vector3::zeros()
            && (0..3).all(|r| {
                (0..3).all(|k| {
                    if r == k {
                        j[(r, k)] == j[(0, 0)]
                    } else {
                        j[(r, k)] == 0.0
                    }
                })
            })
    };
    let root = |i: usize| {
        let b = &bodies[i];
        b.parent.is_none()
            && matches!(b.joint, JointModel::Free)
            && b.flexible.is_none()
            && children(i).all(|(c, _)| invariant_leaf(c))
    };
    (0..bodies.len())
        .map(|i| match bodies[i].parent {
            None => root(i),
            Some(p) => root(p),
        })
        .collect()
}

impl JointModel {
    fn kind_is_free(&self) -> bool {
        matches!(
            self,
            JointModel::Free | JointModel::Spherical | JointModel::SphericalParentFrame
        )
    }
}

fn validate_inertia(field: &str, i: &Matrix3<f64>) -> Result<(), MultibodyError> {
    if i.iter().any(|x| !x.is_finite()) {
        return Err(MultibodyError::invalid(
            field,
            format!("{i:?}"),
            "must be finite",
        ));
    }
    let scale = i.abs().max().max(1e-300);
    if (i - i.transpose()).abs().max() > 1e-12 * scale {
        return Err(MultibodyError::invalid(
            field,
            format!("{:?}", i.as_slice()),
            "must be symmetric",
        ));
    }
    let e = i.symmetric_eigenvalues();
    let tol = 1e-12 * scale;
    if e.iter().any(|&x| x < -tol) {
        return Err(MultibodyError::invalid(
            field,
            format!("eigenvalues {:?}", e.as_slice()),
            "must be positive semi-definite",
        ));
    }
    let (a, b, c) = (e[0], e[1], e[2]);
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(MultibodyError::invalid(
            field,
            format!("principal moments {:?}", e.as_slice()),
            "must satisfy the triangle inequality (each <= sum of the other two)",
        ));
    }
    Ok(())
}

fn validate_flexible(field: &str, spec: &FlexibleBodySpec) -> Result<(), MultibodyError> {
    let m = spec.model.as_ref();
    let n_e = m.coordinate_count();
    if n_e == 0 {
        return Err(MultibodyError::invalid(
            &format!("{field}coordinate_count"),
            0,
            "must be >= 1 (a body without elastic coordinates is rigid)",
        ));
    }
    for (k, e) in m.mass_elements().iter().enumerate() {
        non_negative(&format!("{field}mass_elements[{k}].mass_kg"), e.mass_kg)?;
        validate_inertia(
            &format!("{field}mass_elements[{k}].inertia_kgm2"),
            &e.inertia_kgm2,
        )?;
    }
    let np = m.mass_elements().len() + m.attachment_count();
    let eta = vec![super::dual::Dual2::default(); n_e];
    let mut poses = vec![super::dual::DualPose::default(); np];
    m.poses(&eta, &mut poses);
    for (k, p) in poses.iter().enumerate() {
        let r = Matrix3::from_fn(|i, j| p.rotation[i][j].re);
        let pos = Vector3::new(p.position[0].re, p.position[1].re, p.position[2].re);
        let err = (r.transpose() * r - Matrix3::identity()).abs().max();
        if !pos.iter().all(|x| x.is_finite())
            || err.is_nan()
            || err > 1e-12
            || r.determinant() <= 0.0
        {
            return Err(MultibodyError::invalid(
                &format!("{field}poses(eta = 0)[{k}]"),
                format!("position {:?}, |R^T R - I| = {err:e}", pos.as_slice()),
                "must be finite with a proper rotation (orthonormal to 1e-12, det +1)",
            ));
        }
    }
    let mut fz = vec![0.0; n_e];
    let z = vec![0.0; n_e];
    m.generalized_forces(&z, &z, &mut fz);
    let e0 = m.strain_energy(&z);
    if !fz.iter().all(|x| x.is_finite()) || !e0.is_finite() {
        return Err(MultibodyError::invalid(
            &format!("{field}generalized_forces/strain_energy(0)"),
            format!("{fz:?}, {e0}"),
            "must be finite",
        ));
    }
    Ok(())
}
