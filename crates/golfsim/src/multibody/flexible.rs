//! Flexible bodies: a body of the tree that adds its own elastic coordinates.
//!
//! A flexible body describes itself at position level only, as a set of rigid mass elements
//! (a beam's Gauss points: mass, rotary inertia) and attachment frames (where child bodies sit,
//! such as the hosel), whose poses in the body's floating frame `F` are functions of the
//! elastic coordinates `eta`, evaluated in dual numbers ([`Dual2`]). The engine derives
//! everything else exactly by forward-mode differentiation: the partial velocities of every
//! element and attachment, their velocity-product accelerations (including the quadratic
//! foreshortening terms of a beam, which carry its geometric stiffening), and from them the
//! floating-frame inertia `I_F(eta)`, the frame-elastic coupling `C(eta)`, the elastic mass
//! matrix `M_ee(eta)` and the velocity-product forces `b_F`, `b_e` (Kane's equations with each
//! element treated as a rigid body on a "joint" driven by `eta`). The body supplies its elastic
//! and damping generalised forces and its strain energy. See `docs/multibody.md`.

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::dual::{Dual2, DualPose};
use super::spatial::{Force, Inertia, Motion, Transform};

/// The constant mass properties of one rigid mass element of a flexible body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassElement {
    /// Mass [kg], >= 0.
    pub mass_kg: f64,
    /// Inertia about the element's own origin (its centre of mass), element axes [kg m^2].
    pub inertia_kgm2: Matrix3<f64>,
}

/// A flexible body: `n_e` elastic coordinates appended to its joint's coordinates in `q` and
/// `v` (`eta` and `eta' = d eta/dt`), described by mass elements and attachment frames whose
/// poses in the floating frame depend on `eta`.
///
/// Contract: [`poses`](Self::poses) is a smooth function of `eta` only (no time, no
/// velocities), every rotation it returns is orthonormal, and it is evaluated with arbitrary
/// derivative seeds, so it must use the dual arithmetic throughout (no branches on derivative
/// parts). [`generalized_forces`](Self::generalized_forces) must not depend on accelerations;
/// its conservative part must be minus the gradient of
/// [`strain_energy`](Self::strain_energy) for energy balances to hold.
pub trait FlexibleBody: Send + Sync {
    /// Number of elastic coordinates `n_e` (>= 1).
    fn coordinate_count(&self) -> usize;
    /// The mass elements (constant mass properties).
    fn mass_elements(&self) -> &[MassElement];
    /// Number of attachment frames (child bodies can sit on them).
    fn attachment_count(&self) -> usize;
    /// Poses in the floating frame of the mass elements (first `mass_elements().len()`
    /// entries, element origin = its centre of mass) and of the attachment frames (the next
    /// `attachment_count()` entries), at `eta`. `out` has exactly that length.
    fn poses(&self, eta: &[Dual2], out: &mut [DualPose]);
    /// Elastic and damping generalised forces on the elastic coordinates, added to the
    /// equations of motion like applied forces: for a linear body with stiffness-proportional
    /// damping, `out = -(K eta + beta K eta')`. `out` has length `n_e`.
    fn generalized_forces(&self, eta: &[f64], eta_dot: &[f64], out: &mut [f64]);
    /// Elastic strain energy [J] (`eta^T K eta / 2` for a linear body).
    fn strain_energy(&self, eta: &[f64]) -> f64;
    /// Optional closed-form kinematics of every pose at `(eta, eta')`, into `out` (see
    /// [`PoseKinematics`] for what each field holds). Returns false (the default) if the body
    /// does not provide them: the engine then differentiates [`poses`](Self::poses) in dual
    /// numbers ([`PoseKinematics::differentiate`]), `n_e + 1` passes over the poses. A body
    /// that overrides this must agree with that path (test it against
    /// [`PoseKinematics::differentiate`]).
    fn kinematics(&self, _eta: &[f64], _eta_dot: &[f64], _out: &mut PoseKinematics) -> bool {
        false
    }
}

/// First- and second-order kinematics of a flexible body's poses (mass elements, then
/// attachments) relative to its floating frame `F`, all in `F` coordinates. For pose `k` and
/// elastic coordinate `j`:
/// - `rotation[k]`, `position[k]`: the pose at `eta`;
/// - `partial_angular[k n_e + j]`, `partial_linear[k n_e + j]`: `d omega_k / d eta'_j` and
///   `d p_k / d eta_j` (the partial velocities, `p_k` the pose origin);
/// - `angular_velocity[k]`, `linear_velocity[k]`: `omega_k` and `p_k'` at `eta'`;
/// - `angular_bias[k]`, `linear_bias[k]`: the angular and linear accelerations of the pose
///   relative to `F` at `eta'' = 0` (the velocity-product terms).
#[derive(Clone, Debug)]
pub struct PoseKinematics {
    /// Number of elastic coordinates.
    pub n_e: usize,
    /// Pose rotations.
    pub rotation: Vec<Matrix3<f64>>,
    /// Pose origins.
    pub position: Vec<Vector3<f64>>,
    /// Partial angular velocities, row-major by pose.
    pub partial_angular: Vec<Vector3<f64>>,
    /// Partial linear velocities of the origins, row-major by pose.
    pub partial_linear: Vec<Vector3<f64>>,
    /// Angular velocities.
    pub angular_velocity: Vec<Vector3<f64>>,
    /// Origin velocities.
    pub linear_velocity: Vec<Vector3<f64>>,
    /// Velocity-product angular accelerations.
    pub angular_bias: Vec<Vector3<f64>>,
    /// Velocity-product origin accelerations.
    pub linear_bias: Vec<Vector3<f64>>,
    /// Scratch of `2 n_e` numbers for the body's own closed-form kinematics (the Ritz beam's
    /// per-section gradients), so that it needs neither an allocation nor a large zeroed
    /// array per section.
    pub work: Vec<f64>,
    eta: Vec<Dual2>,
    poses: Vec<DualPose>,
}

impl PoseKinematics {
    /// Storage for `body`'s poses.
    pub fn new(body: &dyn FlexibleBody) -> Self {
        let n_e = body.coordinate_count();
        let np = body.mass_elements().len() + body.attachment_count();
        let z = Vector3::zeros();
        Self {
            n_e,
            rotation: vec![Matrix3::identity(); np],
            position: vec![z; np],
            partial_angular: vec![z; np * n_e],
            partial_linear: vec![z; np * n_e],
            angular_velocity: vec![z; np],
            linear_velocity: vec![z; np],
            angular_bias: vec![z; np],
            linear_bias: vec![z; np],
            eta: vec![Dual2::default(); n_e],
            work: vec![0.0; 2 * n_e],
            poses: vec![DualPose::default(); np],
        }
    }

    /// Number of poses.
    pub fn pose_count(&self) -> usize {
        self.position.len()
    }

    /// The generic path: every field by forward-mode differentiation of `body.poses` in dual
    /// numbers (exact to rounding).
    pub fn differentiate(&mut self, body: &dyn FlexibleBody, eta: &[f64], eta_dot: &[f64]) {
        let n_e = self.n_e;
        let np = self.pose_count();
        for j in 0..n_e {
            for (i, d) in self.eta.iter_mut().enumerate() {
                *d = Dual2::variable(eta[i], if i == j { 1.0 } else { 0.0 });
            }
            body.poses(&self.eta, &mut self.poses);
            for k in 0..np {
                if j == 0 {
                    let (r, p) = pose_parts(&self.poses[k], 0);
                    self.rotation[k] = r;
                    self.position[k] = p;
                }
                let (dr, dp) = pose_parts(&self.poses[k], 1);
                self.partial_angular[k * n_e + j] =
                    axial_skew(&(dr * self.rotation[k].transpose()));
                self.partial_linear[k * n_e + j] = dp;
            }
        }
        for (i, d) in self.eta.iter_mut().enumerate() {
            *d = Dual2::variable(eta[i], eta_dot[i]);
        }
        body.poses(&self.eta, &mut self.poses);
        for k in 0..np {
            let (dr, dp) = pose_parts(&self.poses[k], 1);
            let (ddr, ddp) = pose_parts(&self.poses[k], 2);
            let rt = self.rotation[k].transpose();
            self.angular_velocity[k] = axial_skew(&(dr * rt));
            self.linear_velocity[k] = dp;
            self.angular_bias[k] = axial_skew(&(ddr * rt));
            self.linear_bias[k] = ddp;
        }
    }
}

/// Declares that a body of a [`MultibodyDescription`](super::MultibodyDescription) is
/// flexible, and which of its children sit on which of its attachment frames (a child not
/// listed sits on the floating frame itself). Given to
/// [`Multibody::with_flexible_bodies`](super::Multibody::with_flexible_bodies).
#[derive(Clone)]
pub struct FlexibleBodySpec {
    /// The body's name.
    pub body: String,
    /// Its model.
    pub model: Arc<dyn FlexibleBody>,
    /// `(child body name, attachment index)`: the child's joint frame is placed relative to
    /// that attachment frame (its `position_m`/`orientation_wxyz` are read in it).
    pub children: Vec<(String, usize)>,
}

/// A compiled flexible body: its model and where its coordinates are.
#[derive(Clone)]
pub struct FlexibleInfo {
    /// The model.
    pub model: Arc<dyn FlexibleBody>,
    /// Index among the flexible bodies (into the scratch's flexible data).
    pub index: usize,
    /// Number of elastic coordinates.
    pub n_e: usize,
    /// Offset of `eta` in `q`.
    pub q_offset: usize,
    /// Offset of `eta'` in `v`.
    pub v_offset: usize,
}

impl std::fmt::Debug for FlexibleInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FlexibleInfo")
            .field("index", &self.index)
            .field("n_e", &self.n_e)
            .field("q_offset", &self.q_offset)
            .field("v_offset", &self.v_offset)
            .finish()
    }
}

/// Per-thread numbers of one flexible body at the current state (all in floating-frame `F`
/// coordinates, about `F`'s origin). Filled by [`Multibody::kinematics`](super::Multibody::kinematics).
#[derive(Clone, Debug)]
pub struct FlexibleTerms {
    pub(crate) n_e: usize,
    pub(crate) n_el: usize,
    pub(crate) n_att: usize,
    kin: PoseKinematics,
    /// The attachments' partial velocities `S_a` as spatial motions at `F`'s origin,
    /// `n_att x n_e`, row-major by attachment (the element sums need none: they work with
    /// the centres' partial velocities).
    phi: Vec<Motion>,
    /// Velocity relative to `F` of each pose (spatial, at `F`'s origin).
    pub(crate) vel_rel: Vec<Motion>,
    /// Spatial inertia of each element about `F`.
    pub(crate) element_inertia: Vec<Inertia>,
    /// `(j_r, j_a - j_r)` of each element whose inertia is `diag(j_a, j_r, j_r)` in its
    /// axes (a beam section: symmetric about its `e1`), so that in `F` it is
    /// `j_r 1 + (j_a - j_r) e e^T` with `e` the rotated `e1`; `None` for any other.
    axisymmetric: Vec<Option<(f64, f64)>>,
    work_force: Vec<Force>,
    /// `I_F(eta)`: the elements' inertia about `F` (the body's rigid part excluded).
    pub inertia: Inertia,
    /// `C(eta)`: the momentum about `F` per unit `eta'_j`, one column per coordinate.
    pub coupling: Vec<Force>,
    /// `M_ee(eta)`.
    pub mass_ee: DMatrix<f64>,
    /// `b_F`: velocity-product spatial force of the elements on `F`.
    pub bias_force: Force,
    /// `b_e`: velocity-product generalised forces on `eta`.
    pub bias_e: Vec<f64>,
    /// `A_X_F(eta)` of each attachment.
    pub attachment_transform: Vec<Transform>,
    /// Attachment velocity-product acceleration `c_a = S_a' eta' + V x (S_a eta')`.
    pub attachment_bias: Vec<Motion>,
    /// Composite inertia of the subtrees on each attachment, about `F` (CRBA).
    pub(crate) attachment_composite: Vec<Inertia>,
    /// Momentum columns including the subtrees (CRBA).
    pub(crate) momentum: Vec<Force>,
    /// Elastic generalised forces accumulated by RNEA.
    pub(crate) tau_e: Vec<f64>,
    /// `generalized_forces` output.
    pub(crate) applied: Vec<f64>,
}

fn axial_skew(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (a[(2, 1)] - a[(1, 2)]),
        0.5 * (a[(0, 2)] - a[(2, 0)]),
        0.5 * (a[(1, 0)] - a[(0, 1)]),
    )
}

fn pose_parts(p: &DualPose, part: usize) -> (Matrix3<f64>, Vector3<f64>) {
    let pick = |d: &Dual2| match part {
        0 => d.re,
        1 => d.d1,
        _ => d.d2,
    };
    (
        Matrix3::from_fn(|r, c| pick(&p.rotation[r][c])),
        Vector3::new(
            pick(&p.position[0]),
            pick(&p.position[1]),
            pick(&p.position[2]),
        ),
    )
}

impl FlexibleTerms {
    pub(crate) fn new(body: &dyn FlexibleBody) -> Self {
        let n_e = body.coordinate_count();
        let n_el = body.mass_elements().len();
        let n_att = body.attachment_count();
        let np = n_el + n_att;
        Self {
            n_e,
            n_el,
            n_att,
            kin: PoseKinematics::new(body),
            phi: vec![Motion::zero(); n_att * n_e],
            vel_rel: vec![Motion::zero(); np],
            element_inertia: vec![Inertia::zero(); n_el],
            axisymmetric: body
                .mass_elements()
                .iter()
                .map(|e| {
                    let j = &e.inertia_kgm2;
                    let diagonal = (0..3).all(|r| (0..3).all(|c| r == c || j[(r, c)] == 0.0));
                    (diagonal && j[(1, 1)] == j[(2, 2)]).then(|| (j[(1, 1)], j[(0, 0)] - j[(1, 1)]))
                })
                .collect(),
            work_force: vec![Force::zero(); n_e],
            inertia: Inertia::zero(),
            coupling: vec![Force::zero(); n_e],
            mass_ee: DMatrix::zeros(n_e, n_e),
            bias_force: Force::zero(),
            bias_e: vec![0.0; n_e],
            attachment_transform: vec![Transform::identity(); n_att],
            attachment_bias: vec![Motion::zero(); n_att],
            attachment_composite: vec![Inertia::zero(); n_att],
            momentum: vec![Force::zero(); n_e],
            tau_e: vec![0.0; n_e],
            applied: vec![0.0; n_e],
        }
    }

    /// `S_a` column `j` of attachment `a`.
    #[inline]
    pub fn attachment_partial(&self, a: usize, j: usize) -> &Motion {
        &self.phi[a * self.n_e + j]
    }
    /// Velocity of attachment `a` relative to `F` (`S_a eta'`).
    #[inline]
    pub fn attachment_velocity(&self, a: usize) -> &Motion {
        &self.vel_rel[self.n_el + a]
    }

    /// Pose values only (for setup code): fills `attachment_transform` at `eta`.
    pub(crate) fn attachment_poses(&mut self, body: &dyn FlexibleBody, eta: &[f64]) {
        for (d, &e) in self.kin.eta.iter_mut().zip(eta) {
            *d = Dual2::constant(e);
        }
        body.poses(&self.kin.eta, &mut self.kin.poses);
        for a in 0..self.n_att {
            let (r, p) = pose_parts(&self.kin.poses[self.n_el + a], 0);
            self.attachment_transform[a] = Transform::from_pose(&r, &p);
        }
    }

    /// Every term at `(eta, eta')` with floating-frame velocity `v_frame` (F coordinates).
    pub(crate) fn compute(
        &mut self,
        body: &dyn FlexibleBody,
        eta: &[f64],
        eta_dot: &[f64],
        v_frame: &Motion,
    ) {
        let (n_e, n_el) = (self.n_e, self.n_el);
        if !body.kinematics(eta, eta_dot, &mut self.kin) {
            self.kin.differentiate(body, eta, eta_dot);
        }
        // Attachments (the tree's child bodies sit on them): pose, partial velocities,
        // relative velocity and the velocity-product acceleration
        // `c_a = S_a' eta' + V x (S_a eta')`, as spatial motions at F's origin.
        let kin = &self.kin;
        for a in 0..self.n_att {
            let k = n_el + a;
            let p = kin.position[k];
            for j in 0..n_e {
                let w = kin.partial_angular[k * n_e + j];
                self.phi[a * n_e + j] =
                    Motion::new(w, kin.partial_linear[k * n_e + j] - w.cross(&p));
            }
            let (w, dp) = (kin.angular_velocity[k], kin.linear_velocity[k]);
            let wd = kin.angular_bias[k];
            let vel_rel = Motion::new(w, dp - w.cross(&p));
            let phidot = Motion::new(wd, kin.linear_bias[k] - wd.cross(&p) - w.cross(&dp));
            self.vel_rel[k] = vel_rel;
            self.attachment_transform[a] = Transform::from_pose(&kin.rotation[k], &p);
            self.attachment_bias[a] = phidot + v_frame.cross_motion(&vel_rel);
        }
        // Element sums, each element a rigid body at its centre of mass `p` (its pose origin)
        // with rotational inertia `J = R J_e R^T` about it. In these terms (docs/multibody.md,
        // "Flexible bodies"): the element's momentum per unit `eta'_j` is
        // `(J w_j + p x m l_j, m l_j)` with `w_j`, `l_j` its partial angular and centre
        // velocities; `M_ee[l][j] = sum m l_l . l_j + w_l . J w_j`; the velocity-product force
        // is `F = m a`, `N = J alpha + omega x J omega + p x F` with the centre's acceleration
        // `a = l'' + 2 W x p' + W x (W x p) + W x V_0` and `alpha = w' + W x w` at zero frame
        // acceleration (`(W, V_0)` the frame's velocity, `omega = W + w`), and
        // `b_e[j] = w_j . (J alpha + omega x J omega) + l_j . F`. The same as the spatial
        // `I c + v x* (I v)` and `phi_j . f` (the cross terms cancel), with fewer operations.
        self.inertia = Inertia::zero();
        self.bias_force = Force::zero();
        self.mass_ee.as_mut_slice().fill(0.0);
        for j in 0..n_e {
            self.coupling[j] = Force::zero();
            self.bias_e[j] = 0.0;
        }
        let (big_w, v0) = (v_frame.angular, v_frame.linear);
        let frame_accel = big_w.cross(&v0);
        let elements = body.mass_elements();
        let mass_ee = self.mass_ee.as_mut_slice();
        for (k, e) in elements.iter().enumerate() {
            let r = &kin.rotation[k];
            let p = kin.position[k];
            let m = e.mass_kg;
            let jw = match self.axisymmetric[k] {
                Some((j_r, j_d)) => {
                    let axis = r.column(0);
                    Matrix3::from_diagonal_element(j_r) + axis * axis.transpose() * j_d
                }
                None => r * e.inertia_kgm2 * r.transpose(),
            };
            let ik = Inertia::from_com(m, &p, &jw);
            self.element_inertia[k] = ik;
            self.inertia += ik;
            let (w, dp) = (kin.angular_velocity[k], kin.linear_velocity[k]);
            self.vel_rel[k] = Motion::new(w, dp - w.cross(&p));
            let omega = big_w + w;
            let alpha = kin.angular_bias[k] + big_w.cross(&w);
            let accel =
                kin.linear_bias[k] + big_w.cross(&(dp * 2.0 + big_w.cross(&p))) + frame_accel;
            let force = accel * m;
            let spin = jw * alpha + omega.cross(&(jw * omega));
            self.bias_force += Force::new(spin + p.cross(&force), force);
            let wk = &kin.partial_angular[k * n_e..(k + 1) * n_e];
            let lk = &kin.partial_linear[k * n_e..(k + 1) * n_e];
            for (j, ((wj, lj), wf)) in wk
                .iter()
                .zip(lk)
                .zip(self.work_force.iter_mut())
                .enumerate()
            {
                let jwj = jw * wj;
                let mlj = lj * m;
                *wf = Force::new(jwj, mlj);
                self.coupling[j] += Force::new(jwj + p.cross(&mlj), mlj);
                self.bias_e[j] += wj.dot(&spin) + lj.dot(&force);
            }
            for (j, wf) in self.work_force[..n_e].iter().enumerate() {
                let col = &mut mass_ee[j * n_e..j * n_e + j + 1];
                for ((mlj, wl), ll) in col.iter_mut().zip(wk).zip(lk) {
                    *mlj += wl.dot(&wf.moment) + ll.dot(&wf.force);
                }
            }
        }
        for j in 0..n_e {
            for l in 0..j {
                self.mass_ee[(j, l)] = self.mass_ee[(l, j)];
            }
        }
        body.generalized_forces(eta, eta_dot, &mut self.applied);
    }

    /// Kinetic energy of the elements for a floating-frame velocity `v_frame`.
    pub(crate) fn kinetic_energy(&self, v_frame: &Motion) -> f64 {
        let mut e = 0.0;
        for k in 0..self.n_el {
            let v = *v_frame + self.vel_rel[k];
            e += 0.5 * v.dot(&self.element_inertia[k].mul_motion(&v));
        }
        e
    }

    /// Momentum of the elements about `F` (F coordinates).
    pub(crate) fn momentum(&self, v_frame: &Motion) -> Force {
        let mut h = Force::zero();
        for k in 0..self.n_el {
            let v = *v_frame + self.vel_rel[k];
            h += self.element_inertia[k].mul_motion(&v);
        }
        h
    }
}
