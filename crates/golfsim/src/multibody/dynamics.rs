//! The algorithms: kinematics, CRBA (mass matrix), RNEA (inverse dynamics and bias forces),
//! ABA (an independent route to tree accelerations), forward dynamics with loop constraints
//! (Lagrange multipliers, pseudo-inverse for redundant equations), joint reactions, drift
//! projection, energy and momentum. All work in a preallocated [`Scratch`]; none allocates.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

use super::flexible::FlexibleTerms;
use super::forces::{ForceContext, ForceElement, ForceOutput};
use super::linalg::{
    ltl_factor, ltl_solve_in_place, ltl_solve_l_in_place, ltl_solve_lt_in_place,
    pivoted_cholesky_in_place, pivoted_cholesky_min_norm_solve, pseudo_inverse_solve,
    symmetric_eigen_in_place,
};
use super::model::{JointModel, Multibody};
use super::spatial::{Force, Inertia, Motion, Transform};
use super::MultibodyError;

/// The state of a model: time, position coordinates `q` (length `nq`) and velocity
/// coordinates `v` (length `nv`).
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time [s] (used by prescribed joints and time-dependent force elements).
    pub t: f64,
    /// Position coordinates.
    pub q: DVector<f64>,
    /// Velocity coordinates.
    pub v: DVector<f64>,
}

/// Body kinematics of one evaluation: poses, velocities, motion subspaces, bias accelerations.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// `body_X_parent` for each body.
    pub x_parent: Vec<Transform>,
    /// `body_X_world` for each body.
    pub x_world: Vec<Transform>,
    /// Motion subspace columns of each body's joint, body coordinates.
    pub subspace: Vec<[Motion; 6]>,
    /// Spatial velocity of each body, body coordinates.
    pub velocity: Vec<Motion>,
    /// Joint velocity-product term `c_J + v x v_J`, body coordinates.
    pub joint_bias: Vec<Motion>,
    /// Spatial acceleration at zero joint accelerations and without gravity, body coordinates.
    pub bias_acceleration: Vec<Motion>,
    /// The rotation part of a free joint's transform (`R^T`, `R` the joint quaternion's
    /// rotation), kept for [`Multibody::configuration_rate_at`]; unused for other joints.
    pub free_rotation: Vec<Matrix3<f64>>,
}

impl Kinematics {
    fn new(n: usize) -> Self {
        Self {
            x_parent: vec![Transform::identity(); n],
            x_world: vec![Transform::identity(); n],
            subspace: vec![[Motion::zero(); 6]; n],
            velocity: vec![Motion::zero(); n],
            joint_bias: vec![Motion::zero(); n],
            bias_acceleration: vec![Motion::zero(); n],
            free_rotation: vec![Matrix3::identity(); n],
        }
    }
    /// World position of a point given in a body's frame (`None`: the world frame).
    pub fn point_position(&self, body: Option<usize>, p: &Vector3<f64>) -> Vector3<f64> {
        match body {
            None => *p,
            Some(b) => self.x_world[b].point_to_parent(p),
        }
    }
    /// World velocity of a point fixed in a body.
    pub fn point_velocity(&self, body: Option<usize>, p: &Vector3<f64>) -> Vector3<f64> {
        match body {
            None => Vector3::zeros(),
            Some(b) => {
                let v = &self.velocity[b];
                self.x_world[b]
                    .rotation
                    .tr_mul(&(v.linear + v.angular.cross(p)))
            }
        }
    }
    /// World acceleration of a point fixed in a body at zero joint accelerations, without
    /// gravity (the `J' v` term of a point constraint).
    pub fn point_bias_acceleration(&self, body: Option<usize>, p: &Vector3<f64>) -> Vector3<f64> {
        match body {
            None => Vector3::zeros(),
            Some(b) => {
                let v = &self.velocity[b];
                let a = &self.bias_acceleration[b];
                let vp = v.linear + v.angular.cross(p);
                let ap = a.linear + a.angular.cross(p) + v.angular.cross(&vp);
                self.x_world[b].rotation.tr_mul(&ap)
            }
        }
    }
    /// Orientation `R_WB`.
    pub fn body_rotation(&self, body: Option<usize>) -> Matrix3<f64> {
        match body {
            None => Matrix3::identity(),
            Some(b) => self.x_world[b].pose_rotation(),
        }
    }
    /// World angular velocity.
    pub fn body_angular_velocity(&self, body: Option<usize>) -> Vector3<f64> {
        match body {
            None => Vector3::zeros(),
            Some(b) => self.x_world[b].rotation.tr_mul(&self.velocity[b].angular),
        }
    }
}

/// Inputs to forward dynamics beyond the model's own force elements.
#[derive(Default, Clone, Copy)]
pub struct Inputs<'a> {
    /// Applied generalised forces (length `nv`), if any.
    pub joint_forces: Option<&'a [f64]>,
    /// Extra force elements for this evaluation (per-worker elements such as a swing's muscle
    /// timings).
    pub elements: &'a [Box<dyn ForceElement>],
}

/// Per-thread working memory: every number an evaluation computes lives here, preallocated.
#[derive(Clone, Debug)]
pub struct Scratch {
    /// Body kinematics of the last evaluation.
    pub kinematics: Kinematics,
    /// The force elements' reports of the last evaluation ([`ForceOutput::reports`]): the
    /// model's elements in order, then the call's extra elements.
    element_reports: Vec<f64>,
    acceleration: Vec<Motion>,
    body_force: Vec<Force>,
    external_world: Vec<Force>,
    has_external: bool,
    composite: Vec<Inertia>,
    element_forces: DVector<f64>,
    mass_matrix: DMatrix<f64>,
    cholesky: DMatrix<f64>,
    bias_forces: DVector<f64>,
    vdot: DVector<f64>,
    tau: DVector<f64>,
    work_nv: DVector<f64>,
    delta: DVector<f64>,
    // Constraints (m rows).
    jacobian: DMatrix<f64>,
    jdot_v: DVector<f64>,
    residual: DVector<f64>,
    residual_rate: DVector<f64>,
    /// `Y = L^-T J^T` (`M = L^T L`), so that `J M^-1 J^T = Y^T Y` and `M^-1 J^T = L^-1 Y`.
    lt_jt: DMatrix<f64>,
    delassus: DMatrix<f64>,
    /// The pivoted Cholesky factor of `J M^-1 J^T`, its pivot order and rank.
    delassus_factor: DMatrix<f64>,
    delassus_perm: Vec<usize>,
    delassus_rank: usize,
    /// Whether the pivoted factor is used (else the eigen-decomposition: more than three
    /// dependent rows).
    delassus_cholesky: bool,
    pivot_work: Vec<f64>,
    eigenvectors: DMatrix<f64>,
    eigenvalues: DVector<f64>,
    multipliers: DVector<f64>,
    rhs_m: DVector<f64>,
    work_m: DVector<f64>,
    rank: usize,
    force_eigen: bool,
    // ABA.
    aba_inertia: Vec<Matrix6<f64>>,
    aba_bias: Vec<Vector6<f64>>,
    aba_u: Vec<Matrix6<f64>>,
    aba_dinv: Vec<Matrix6<f64>>,
    aba_uu: Vec<Vector6<f64>>,
    reactions: Vec<Force>,
    /// Terms of each flexible body (model order of `Multibody::flexible`).
    flex: Vec<FlexibleTerms>,
}

/// The largest constraint violations.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ConstraintResidual {
    /// Largest absolute position residual [m].
    pub position_m: f64,
    /// Largest absolute velocity residual [m/s].
    pub velocity_mps: f64,
}

/// What a projection onto the constraint manifold did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ProjectionReport {
    /// Residuals before the projection.
    pub before: ConstraintResidual,
    /// Residuals after it.
    pub after: ConstraintResidual,
    /// Gauss-Newton iterations of the position projection.
    pub iterations: usize,
    /// Whether the state changed.
    pub changed: bool,
}

/// Energy of a state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Energy {
    /// Kinetic energy [J].
    pub kinetic_j: f64,
    /// Gravitational potential energy relative to the world origin [J].
    pub gravitational_j: f64,
    /// Potential energy of the force elements [J].
    pub elastic_j: f64,
}

impl Energy {
    /// The sum [J].
    pub fn total_j(&self) -> f64 {
        self.kinetic_j + self.gravitational_j + self.elastic_j
    }
}

impl Multibody {
    /// The neutral state at rest at `t = 0`.
    pub fn state(&self) -> State {
        State {
            t: 0.0,
            q: self.neutral_configuration(),
            v: DVector::zeros(self.nv),
        }
    }

    /// Preallocated working memory for this model (and its clones): it holds the model's
    /// constant mass-matrix blocks and motion subspaces, so a scratch of another model must
    /// not be used with this one.
    pub fn scratch(&self) -> Scratch {
        let n = self.bodies.len();
        let nv = self.nv;
        let m = self.constraint_rows();
        // The constant blocks of the mass matrix and their factors, from the model.
        let mass_matrix = self.constant_mass.clone();
        let cholesky = self.constant_factor.clone();
        // The constant motion subspaces once (the kinematics write only the varying ones).
        let mut kinematics = Kinematics::new(n);
        for (b, s) in self.bodies.iter().zip(kinematics.subspace.iter_mut()) {
            b.joint.constant_subspace_into(s);
        }
        Scratch {
            kinematics,
            acceleration: vec![Motion::zero(); n],
            body_force: vec![Force::zero(); n],
            external_world: vec![Force::zero(); n],
            has_external: false,
            composite: vec![Inertia::zero(); n],
            element_forces: DVector::zeros(nv),
            element_reports: Vec::new(),
            mass_matrix,
            cholesky,
            bias_forces: DVector::zeros(nv),
            vdot: DVector::zeros(nv),
            tau: DVector::zeros(nv),
            work_nv: DVector::zeros(nv),
            delta: DVector::zeros(nv),
            jacobian: DMatrix::zeros(m, nv),
            jdot_v: DVector::zeros(m),
            residual: DVector::zeros(m),
            residual_rate: DVector::zeros(m),
            lt_jt: DMatrix::zeros(nv, m),
            delassus: DMatrix::zeros(m, m),
            delassus_factor: DMatrix::zeros(m, m),
            delassus_perm: vec![0; m],
            delassus_rank: 0,
            delassus_cholesky: false,
            pivot_work: vec![0.0; 4 * m],
            eigenvectors: DMatrix::zeros(m, m),
            eigenvalues: DVector::zeros(m),
            multipliers: DVector::zeros(m),
            rhs_m: DVector::zeros(m),
            work_m: DVector::zeros(m),
            rank: 0,
            force_eigen: false,
            aba_inertia: vec![Matrix6::zeros(); n],
            aba_bias: vec![Vector6::zeros(); n],
            aba_u: vec![Matrix6::zeros(); n],
            aba_dinv: vec![Matrix6::zeros(); n],
            aba_uu: vec![Vector6::zeros(); n],
            reactions: vec![Force::zero(); n],
            flex: self
                .flexible
                .iter()
                .map(|&i| {
                    FlexibleTerms::new(self.bodies[i].flexible.as_ref().unwrap().model.as_ref())
                })
                .collect(),
        }
    }

    fn check_state(&self, state: &State) -> Result<(), MultibodyError> {
        if state.q.len() != self.nq || state.v.len() != self.nv {
            return Err(MultibodyError::invalid(
                "state (q, v) lengths",
                format!("({}, {})", state.q.len(), state.v.len()),
                format!("must be (nq, nv) = ({}, {})", self.nq, self.nv),
            ));
        }
        Ok(())
    }

    /// Body kinematics at `state` into `scratch.kinematics`.
    pub fn kinematics(&self, state: &State, scratch: &mut Scratch) {
        if self.flexible.is_empty() {
            return self.kinematics_rigid(state, scratch);
        }
        let k = &mut scratch.kinematics;
        let flex = &mut scratch.flex;
        let q = state.q.as_slice();
        let v = state.v.as_slice();
        for (i, b) in self.bodies.iter().enumerate() {
            let (nq, nv) = (b.joint.nq(), b.joint.nv());
            let (xj, vj, cj) = b.joint.calc_varying_into(
                &q[b.q_offset..b.q_offset + nq],
                &v[b.v_offset..b.v_offset + nv],
                state.t,
                &mut k.subspace[i],
            );
            if let JointModel::Free = b.joint {
                k.free_rotation[i] = xj.rotation;
            }
            let mut xp = xj.compose(&b.placement);
            match b.parent {
                Some(p) => {
                    let (vi, ci) = match b.attachment {
                        None => {
                            let vi = xp.apply_motion(&k.velocity[p]) + vj;
                            (vi, cj + vi.cross_motion(&vj))
                        }
                        Some(a) => {
                            // The joint sits on an attachment frame A of a flexible parent:
                            // A moves relative to the parent's frame with S_a eta' and has
                            // the velocity-product acceleration c_a.
                            let ft = &flex[self.bodies[p].flexible.as_ref().unwrap().index];
                            xp = xp.compose(&ft.attachment_transform[a]);
                            let va = k.velocity[p] + *ft.attachment_velocity(a);
                            let vi = xp.apply_motion(&va) + vj;
                            let ci =
                                cj + vi.cross_motion(&vj) + xp.apply_motion(&ft.attachment_bias[a]);
                            (vi, ci)
                        }
                    };
                    k.x_parent[i] = xp;
                    k.x_world[i] = xp.compose(&k.x_world[p]);
                    k.bias_acceleration[i] = xp.apply_motion(&k.bias_acceleration[p]) + ci;
                    k.velocity[i] = vi;
                    k.joint_bias[i] = ci;
                }
                None => {
                    let vi = vj;
                    let ci = cj + vi.cross_motion(&vj);
                    k.x_parent[i] = xp;
                    k.x_world[i] = xp;
                    k.bias_acceleration[i] = ci;
                    k.velocity[i] = vi;
                    k.joint_bias[i] = ci;
                }
            }
            if let Some(f) = &b.flexible {
                flex[f.index].compute(
                    f.model.as_ref(),
                    &q[f.q_offset..f.q_offset + f.n_e],
                    &v[f.v_offset..f.v_offset + f.n_e],
                    &k.velocity[i],
                );
            }
        }
    }

    /// Evaluate the force elements (model and extra) into `external_world` and
    /// `element_forces`. Needs kinematics.
    fn apply_elements(&self, state: &State, extra: &[Box<dyn ForceElement>], s: &mut Scratch) {
        s.element_forces.as_mut_slice().fill(0.0);
        for &i in &self.flexible {
            let f = self.bodies[i].flexible.as_ref().unwrap();
            for (j, x) in s.flex[f.index].applied.iter().enumerate() {
                s.element_forces[f.v_offset + j] = *x;
            }
        }
        // Each element appends its zeroed report slots (no allocation once the capacity is
        // there).
        s.element_reports.clear();
        s.has_external = !(self.elements.is_empty() && extra.is_empty());
        if !s.has_external {
            return;
        }
        for f in s.external_world.iter_mut() {
            *f = Force::zero();
        }
        let ctx = ForceContext {
            model: self,
            t: state.t,
            q: state.q.as_slice(),
            v: state.v.as_slice(),
            kinematics: &s.kinematics,
        };
        let all = self
            .elements
            .iter()
            .map(|e| e.as_ref())
            .chain(extra.iter().map(|e| e.as_ref()));
        for e in all {
            let offset = s.element_reports.len();
            s.element_reports.resize(offset + e.report_count(), 0.0);
            let mut out = ForceOutput {
                generalized: &mut s.element_forces,
                body_forces_world: &mut s.external_world,
                reports: &mut s.element_reports[offset..],
            };
            e.apply(&ctx, &mut out);
        }
    }

    fn gravity_motion(&self) -> Motion {
        Motion::new(Vector3::zeros(), -self.gravity)
    }

    /// RNEA: `tau = M vdot + C(q, v) + G(q) - (element spatial forces)` into `s.tau`, with
    /// `vdot = None` meaning zero (bias forces). Element generalised forces are NOT included.
    /// Needs kinematics and elements.
    fn rnea(&self, vdot: Option<&DVector<f64>>, s: &mut Scratch) {
        if self.flexible.is_empty() {
            return self.rnea_rigid(vdot, s);
        }
        let g = self.gravity_motion();
        for (i, b) in self.bodies.iter().enumerate() {
            let k = &s.kinematics;
            let xp = &k.x_parent[i];
            let mut a = match b.parent {
                Some(p) => xp.apply_motion(&s.acceleration[p]),
                None => xp.apply_motion(&g),
            } + k.joint_bias[i];
            if let Some(vd) = vdot {
                for c in 0..b.joint.nv() {
                    a += k.subspace[i][c] * vd[b.v_offset + c];
                }
                if let (Some(at), Some(p)) = (b.attachment, b.parent) {
                    // The attachment frame's acceleration relative to the parent: S_a eta''.
                    let f = self.bodies[p].flexible.as_ref().unwrap();
                    let ft = &s.flex[f.index];
                    let mut rel = Motion::zero();
                    for j in 0..f.n_e {
                        rel += *ft.attachment_partial(at, j) * vd[f.v_offset + j];
                    }
                    a += xp.apply_motion(&rel);
                }
            }
            s.acceleration[i] = a;
            let iv = b.inertia.mul_motion(&k.velocity[i]);
            s.body_force[i] = b.inertia.mul_motion(&a) + k.velocity[i].cross_force(&iv);
            if let Some(f) = &b.flexible {
                // f_F = I_F a_F + C eta'' + b_F; tau_e = C^T a_F + M_ee eta'' + b_e.
                let ft = &mut s.flex[f.index];
                let mut force = ft.inertia.mul_motion(&a) + ft.bias_force;
                for j in 0..f.n_e {
                    let mut tj = a.dot(&ft.coupling[j]) + ft.bias_e[j];
                    if let Some(vd) = vdot {
                        force += ft.coupling[j] * vd[f.v_offset + j];
                        for l in 0..f.n_e {
                            tj += ft.mass_ee[(j, l)] * vd[f.v_offset + l];
                        }
                    }
                    ft.tau_e[j] = tj;
                }
                s.body_force[i] += force;
            }
            if s.has_external {
                s.body_force[i] -= k.x_world[i].apply_force(&s.external_world[i]);
            }
        }
        for i in (0..self.bodies.len()).rev() {
            let b = &self.bodies[i];
            for c in 0..b.joint.nv() {
                s.tau[b.v_offset + c] = s.kinematics.subspace[i][c].dot(&s.body_force[i]);
            }
            if let Some(f) = &b.flexible {
                let ft = &s.flex[f.index];
                for j in 0..f.n_e {
                    s.tau[f.v_offset + j] = ft.tau_e[j];
                }
            }
            if let Some(p) = b.parent {
                let fp = s.kinematics.x_parent[i].inverse_apply_force(&s.body_force[i]);
                s.body_force[p] += fp;
                if let Some(at) = b.attachment {
                    let ft = &mut s.flex[self.bodies[p].flexible.as_ref().unwrap().index];
                    for j in 0..ft.n_e {
                        let t = ft.attachment_partial(at, j).dot(&fp);
                        ft.tau_e[j] += t;
                    }
                }
            }
        }
    }

    /// CRBA: the joint-space mass matrix into `s.mass_matrix`. Needs kinematics.
    fn crba(&self, s: &mut Scratch) {
        if self.flexible.is_empty() {
            return self.crba_rigid(s);
        }
        let n = self.bodies.len();
        for i in 0..n {
            s.composite[i] = self.bodies[i].inertia;
        }
        for &i in &self.flexible {
            let ft = &mut s.flex[self.bodies[i].flexible.as_ref().unwrap().index];
            s.composite[i] += ft.inertia;
            for c in ft.attachment_composite.iter_mut() {
                *c = Inertia::zero();
            }
        }
        for i in (0..n).rev() {
            if self.constant_body[i] {
                continue;
            }
            if let Some(p) = self.bodies[i].parent {
                let ic = s.composite[i].transform_to_parent(&s.kinematics.x_parent[i]);
                s.composite[p] += ic;
                if let Some(a) = self.bodies[i].attachment {
                    let f = self.bodies[p].flexible.as_ref().unwrap();
                    s.flex[f.index].attachment_composite[a] += ic;
                }
            }
        }
        let m = &mut s.mass_matrix;
        for i in 0..n {
            let bi = &self.bodies[i];
            if self.constant_body[i] {
                // Its block was set once (Multibody::scratch) and nothing couples to it.
                continue;
            }
            for c in 0..bi.joint.nv() {
                let col = bi.v_offset + c;
                let f = s.composite[i].mul_motion(&s.kinematics.subspace[i][c]);
                for r in 0..bi.joint.nv() {
                    m[(bi.v_offset + r, col)] = s.kinematics.subspace[i][r].dot(&f);
                }
                self.crba_up(i, f, col, &s.kinematics, &s.flex, m);
            }
            if let Some(fl) = &bi.flexible {
                // Elastic columns: the momentum about F per unit eta'_j of the elements and of
                // the subtrees carried by the attachments.
                let ft = &mut s.flex[fl.index];
                for j in 0..fl.n_e {
                    let mut h = ft.coupling[j];
                    for a in 0..ft.n_att {
                        h += ft.attachment_composite[a].mul_motion(ft.attachment_partial(a, j));
                    }
                    ft.momentum[j] = h;
                }
                for j in 0..fl.n_e {
                    let col = fl.v_offset + j;
                    for l in 0..fl.n_e {
                        let mut val = ft.mass_ee[(l, j)];
                        for a in 0..ft.n_att {
                            let fa =
                                ft.attachment_composite[a].mul_motion(ft.attachment_partial(a, j));
                            val += ft.attachment_partial(a, l).dot(&fa);
                        }
                        m[(fl.v_offset + l, col)] = val;
                    }
                    let h = ft.momentum[j];
                    for r in 0..bi.joint.nv() {
                        let val = s.kinematics.subspace[i][r].dot(&h);
                        m[(bi.v_offset + r, col)] = val;
                        m[(col, bi.v_offset + r)] = val;
                    }
                }
                let ft = &s.flex[fl.index];
                for j in 0..fl.n_e {
                    self.crba_up(
                        i,
                        ft.momentum[j],
                        fl.v_offset + j,
                        &s.kinematics,
                        &s.flex,
                        m,
                    );
                }
            }
        }
    }

    /// CRBA: carry the force column `f` of body `i` (column `col`) to the root, filling the
    /// rows of every ancestor's joint coordinates and, across an attachment frame, of the
    /// flexible parent's elastic coordinates (`S_a^T f`).
    #[inline]
    fn crba_up(
        &self,
        i: usize,
        mut f: Force,
        col: usize,
        kin: &Kinematics,
        flex: &[FlexibleTerms],
        m: &mut DMatrix<f64>,
    ) {
        let mut j = i;
        while let Some(p) = self.bodies[j].parent {
            f = kin.x_parent[j].inverse_apply_force(&f);
            if let Some(a) = self.bodies[j].attachment {
                let fl = self.bodies[p].flexible.as_ref().unwrap();
                let ft = &flex[fl.index];
                for e in 0..fl.n_e {
                    let val = ft.attachment_partial(a, e).dot(&f);
                    m[(fl.v_offset + e, col)] = val;
                    m[(col, fl.v_offset + e)] = val;
                }
            }
            j = p;
            let bj = &self.bodies[j];
            for r in 0..bj.joint.nv() {
                let val = kin.subspace[j][r].dot(&f);
                m[(bj.v_offset + r, col)] = val;
                m[(col, bj.v_offset + r)] = val;
            }
        }
    }

    /// [`Self::kinematics`] for a model without flexible bodies (the rigid fast path).
    fn kinematics_rigid(&self, state: &State, scratch: &mut Scratch) {
        let k = &mut scratch.kinematics;
        let q = state.q.as_slice();
        let v = state.v.as_slice();
        for (i, b) in self.bodies.iter().enumerate() {
            let (nq, nv) = (b.joint.nq(), b.joint.nv());
            let (xj, vj, cj) = b.joint.calc_varying_into(
                &q[b.q_offset..b.q_offset + nq],
                &v[b.v_offset..b.v_offset + nv],
                state.t,
                &mut k.subspace[i],
            );
            if let JointModel::Free = b.joint {
                k.free_rotation[i] = xj.rotation;
            }
            let xp = if self.placement_identity[i] {
                xj
            } else {
                xj.compose(&b.placement)
            };
            k.x_parent[i] = xp;
            match b.parent {
                Some(p) => {
                    let vi = xp.apply_motion(&k.velocity[p]) + vj;
                    let ci = cj + vi.cross_motion(&vj);
                    k.x_world[i] = xp.compose(&k.x_world[p]);
                    k.bias_acceleration[i] = xp.apply_motion(&k.bias_acceleration[p]) + ci;
                    k.velocity[i] = vi;
                    k.joint_bias[i] = ci;
                }
                None => {
                    let vi = vj;
                    let ci = cj + vi.cross_motion(&vj);
                    k.x_world[i] = xp;
                    k.bias_acceleration[i] = ci;
                    k.velocity[i] = vi;
                    k.joint_bias[i] = ci;
                }
            }
        }
    }

    /// RNEA for a model without flexible bodies (the rigid fast path).
    fn rnea_rigid(&self, vdot: Option<&DVector<f64>>, s: &mut Scratch) {
        let g = self.gravity_motion();
        for (i, b) in self.bodies.iter().enumerate() {
            let k = &s.kinematics;
            let xp = &k.x_parent[i];
            let mut a = match b.parent {
                Some(p) => xp.apply_motion(&s.acceleration[p]),
                // Gravity is a pure linear motion: X g = (0, R g).
                None => Motion::new(Vector3::zeros(), xp.rotation * g.linear),
            } + k.joint_bias[i];
            if let Some(vd) = vdot {
                for c in 0..b.joint.nv() {
                    a += k.subspace[i][c] * vd[b.v_offset + c];
                }
            }
            s.acceleration[i] = a;
            let iv = b.inertia.mul_motion(&k.velocity[i]);
            s.body_force[i] = b.inertia.mul_motion(&a) + k.velocity[i].cross_force(&iv);
            let ext = &s.external_world[i];
            if s.has_external && *ext != Force::zero() {
                s.body_force[i] -= k.x_world[i].apply_force(ext);
            }
        }
        for i in (0..self.bodies.len()).rev() {
            let b = &self.bodies[i];
            if let JointModel::Free = b.joint {
                // S = identity: the joint forces are the body force's components.
                let f = &s.body_force[i];
                let o = b.v_offset;
                s.tau.as_mut_slice()[o..o + 6].copy_from_slice(&[
                    f.moment.x, f.moment.y, f.moment.z, f.force.x, f.force.y, f.force.z,
                ]);
            } else {
                for c in 0..b.joint.nv() {
                    s.tau[b.v_offset + c] = s.kinematics.subspace[i][c].dot(&s.body_force[i]);
                }
            }
            if let Some(p) = b.parent {
                let fp = s.kinematics.x_parent[i].inverse_apply_force(&s.body_force[i]);
                s.body_force[p] += fp;
            }
        }
    }

    /// CRBA for a model without flexible bodies (the rigid fast path).
    fn crba_rigid(&self, s: &mut Scratch) {
        if self.constant_body.iter().all(|&c| c) {
            // Every block was set once (Multibody::scratch): nothing to compute.
            return;
        }
        let n = self.bodies.len();
        for i in 0..n {
            s.composite[i] = self.bodies[i].inertia;
        }
        for i in (0..n).rev() {
            if self.constant_body[i] {
                continue;
            }
            if let Some(p) = self.bodies[i].parent {
                let ic = s.composite[i].transform_to_parent(&s.kinematics.x_parent[i]);
                s.composite[p] += ic;
            }
        }
        let m = &mut s.mass_matrix;
        for i in 0..n {
            let bi = &self.bodies[i];
            if self.constant_body[i] {
                // Its block was set once (Multibody::scratch) and nothing couples to it.
                continue;
            }
            if let JointModel::Free = bi.joint {
                // S = identity: the block is the composite inertia itself.
                let block = s.composite[i].matrix();
                let o = bi.v_offset;
                for c in 0..6 {
                    for r in 0..6 {
                        m[(o + r, o + c)] = block[(r, c)];
                    }
                }
            }
            for c in 0..bi.joint.nv() {
                let col = bi.v_offset + c;
                let mut f = s.composite[i].mul_motion(&s.kinematics.subspace[i][c]);
                if !matches!(bi.joint, JointModel::Free) {
                    for r in 0..bi.joint.nv() {
                        m[(bi.v_offset + r, col)] = s.kinematics.subspace[i][r].dot(&f);
                    }
                }
                let mut j = i;
                while let Some(p) = self.bodies[j].parent {
                    f = s.kinematics.x_parent[j].inverse_apply_force(&f);
                    j = p;
                    let bj = &self.bodies[j];
                    if let JointModel::Free = bj.joint {
                        let o = bj.v_offset;
                        let v = [
                            f.moment.x, f.moment.y, f.moment.z, f.force.x, f.force.y, f.force.z,
                        ];
                        for (r, val) in v.into_iter().enumerate() {
                            m[(o + r, col)] = val;
                            m[(col, o + r)] = val;
                        }
                        continue;
                    }
                    for r in 0..bj.joint.nv() {
                        let val = s.kinematics.subspace[j][r].dot(&f);
                        m[(bj.v_offset + r, col)] = val;
                        m[(col, bj.v_offset + r)] = val;
                    }
                }
            }
        }
    }

    /// The joint-space mass matrix `M(q)` (CRBA).
    pub fn mass_matrix<'s>(
        &self,
        state: &State,
        scratch: &'s mut Scratch,
    ) -> Result<&'s DMatrix<f64>, MultibodyError> {
        self.check_state(state)?;
        self.kinematics(state, scratch);
        self.crba(scratch);
        Ok(&scratch.mass_matrix)
    }

    /// Inverse dynamics (RNEA): the generalised forces `tau` that, together with the model's
    /// force elements and `inputs.elements`, produce accelerations `vdot` in the tree:
    /// `tau = M vdot + h - Q_elements`. For a model with loop constraints the constraint
    /// forces `J^T lambda` are part of `tau` (subtract [`Self::constraint_generalized_forces`]).
    pub fn inverse_dynamics<'s>(
        &self,
        state: &State,
        vdot: &DVector<f64>,
        inputs: &Inputs,
        scratch: &'s mut Scratch,
    ) -> Result<&'s DVector<f64>, MultibodyError> {
        self.check_state(state)?;
        self.kinematics(state, scratch);
        self.apply_elements(state, inputs.elements, scratch);
        self.rnea(Some(vdot), scratch);
        scratch.tau -= &scratch.element_forces;
        Ok(&scratch.tau)
    }

    /// The constant rows of the mass matrix and their factor, once (when the model is built):
    /// CRBA with nothing skipped at the neutral configuration, then `L^T L` of the constant
    /// coordinates. A constant block that is not positive definite is left to the
    /// per-evaluation path (which reports it with the state).
    pub(crate) fn set_constant_blocks(&mut self, constant_dof: &[bool]) {
        if !constant_dof.iter().any(|&c| c) {
            return;
        }
        let flags = std::mem::replace(&mut self.constant_body, vec![false; self.bodies.len()]);
        let mut s = self.scratch();
        let state = self.state();
        self.kinematics(&state, &mut s);
        self.crba(&mut s);
        // A tree that factors exactly the constant coordinates (the others marked constant).
        let variable: Vec<bool> = constant_dof.iter().map(|c| !c).collect();
        let once = super::linalg::MassTree::new(self.mass_tree.parent.clone(), &variable);
        let mut factor = DMatrix::zeros(self.nv, self.nv);
        if ltl_factor(&s.mass_matrix, &mut factor, &once).is_err() {
            self.mass_tree =
                super::linalg::MassTree::new(self.mass_tree.parent.clone(), &vec![false; self.nv]);
            return;
        }
        for k in (0..self.nv).filter(|&k| constant_dof[k]) {
            for j in 0..self.nv {
                self.constant_mass[(k, j)] = s.mass_matrix[(k, j)];
                self.constant_mass[(j, k)] = s.mass_matrix[(j, k)];
                self.constant_factor[(k, j)] = factor[(k, j)];
            }
        }
        self.constant_body = flags;
        self.mass_tree.set_constant_inverses(&self.constant_factor);
    }

    fn factor_mass_matrix(&self, state: &State, s: &mut Scratch) -> Result<(), MultibodyError> {
        ltl_factor(&s.mass_matrix, &mut s.cholesky, &self.mass_tree).map_err(|k| {
            MultibodyError::Singular {
                what: format!(
                    "mass matrix (pivot {k}, velocity coordinate of body {:?})",
                    self.bodies[self.dof_body[k]].name
                ),
                t: state.t,
                q: state.q.as_slice().to_vec(),
            }
        })
    }

    /// Constraint terms at the current kinematics: Jacobian, `J' v`, residual, residual rate.
    fn constraint_terms(&self, state: &State, s: &mut Scratch) {
        s.jacobian.as_mut_slice().fill(0.0);
        for (k, c) in self.constraints.iter().enumerate() {
            let row = 3 * k;
            let kin = &s.kinematics;
            let pa = kin.point_position(c.body_a, &c.point_a);
            let pb = kin.point_position(c.body_b, &c.point_b);
            let acc = kin.point_bias_acceleration(c.body_a, &c.point_a)
                - kin.point_bias_acceleration(c.body_b, &c.point_b);
            for r in 0..3 {
                s.residual[row + r] = pa[r] - pb[r];
                s.jdot_v[row + r] = acc[r];
            }
            for (body, p, sign) in [(c.body_a, pa, 1.0), (c.body_b, pb, -1.0)] {
                let jac = &mut s.jacobian;
                self.point_columns(body, &p, &s.kinematics, &s.flex, |col, _, lin| {
                    for r in 0..3 {
                        jac[(row + r, col)] += sign * lin[r];
                    }
                });
            }
        }
        let m = self.constraint_rows();
        for r in 0..m {
            let mut sum = 0.0;
            for c in 0..self.nv {
                sum += s.jacobian[(r, c)] * state.v[c];
            }
            s.residual_rate[r] = sum;
        }
    }

    /// Call `column(v index, angular, linear)` with the world angular velocity and the world
    /// velocity of the world point `p_world` moving with `body`, per unit of each velocity
    /// coordinate that moves it (joints up the tree, and the elastic coordinates of flexible
    /// ancestors whose attachment frames carry the path).
    fn point_columns(
        &self,
        body: Option<usize>,
        p_world: &Vector3<f64>,
        kin: &Kinematics,
        flex: &[FlexibleTerms],
        mut column: impl FnMut(usize, &Vector3<f64>, &Vector3<f64>),
    ) {
        let mut j = body;
        while let Some(b) = j {
            let bd = &self.bodies[b];
            for c in 0..bd.joint.nv() {
                let sw = kin.x_world[b].inverse_apply_motion(&kin.subspace[b][c]);
                let lin = sw.linear + sw.angular.cross(p_world);
                column(bd.v_offset + c, &sw.angular, &lin);
            }
            if let (Some(a), Some(p)) = (bd.attachment, bd.parent) {
                let fl = self.bodies[p].flexible.as_ref().unwrap();
                let ft = &flex[fl.index];
                for e in 0..fl.n_e {
                    let sw = kin.x_world[p].inverse_apply_motion(ft.attachment_partial(a, e));
                    let lin = sw.linear + sw.angular.cross(p_world);
                    column(fl.v_offset + e, &sw.angular, &lin);
                }
            }
            j = bd.parent;
        }
    }

    /// The 3 x nv Jacobian (row-major into `out`) of the relative velocity `v_a - v_b` of the
    /// points of `body_a` and `body_b` that are at the world point `p_world` now (a contact
    /// point's slip velocity): the linear rows of the two point Jacobians, subtracted, without
    /// forming them. Needs [`Self::kinematics`] first.
    pub fn relative_point_jacobian(
        &self,
        scratch: &Scratch,
        body_a: usize,
        body_b: usize,
        p_world: &Vector3<f64>,
        out: &mut [f64],
    ) {
        let nv = self.nv;
        out[..3 * nv].fill(0.0);
        for (body, sign) in [(body_a, 1.0), (body_b, -1.0)] {
            self.point_columns(
                Some(body),
                p_world,
                &scratch.kinematics,
                &scratch.flex,
                |col, _, lin| {
                    for r in 0..3 {
                        out[r * nv + col] += sign * lin[r];
                    }
                },
            );
        }
    }

    /// The 6 x nv world Jacobian of a point fixed in `body` (rows: angular velocity, then the
    /// point's linear velocity, world coordinates). Needs [`Self::kinematics`] first.
    pub fn point_jacobian(
        &self,
        scratch: &Scratch,
        body: usize,
        p_body: &Vector3<f64>,
        out: &mut DMatrix<f64>,
    ) {
        out.fill(0.0);
        let kin = &scratch.kinematics;
        let p_world = kin.point_position(Some(body), p_body);
        self.point_columns(Some(body), &p_world, kin, &scratch.flex, |col, w, lin| {
            for r in 0..3 {
                out[(r, col)] = w[r];
                out[(r + 3, col)] = lin[r];
            }
        });
    }

    /// Whether the full mass-matrix solves multiply the constant blocks (a free body with
    /// rotation-invariant leaves, whose rows never change) by their precomputed inverses
    /// instead of substituting through them (docs/multibody.md, "Formulation and why").
    pub fn uses_constant_block_inverses(&self) -> bool {
        self.mass_tree.has_constant_inverses()
    }

    /// `x <- M^-1 x` with the mass matrix factorised by the last [`Self::forward_dynamics`]
    /// on `scratch` (tree dynamics: loop constraints are not applied). For structured
    /// Jacobians of implicit integrators (`impact::attached`).
    pub fn solve_mass_matrix(&self, scratch: &Scratch, x: &mut [f64]) {
        ltl_solve_in_place(&scratch.cholesky, &self.mass_tree, x);
    }

    /// `Y = L^-T J^T` (half solves, `M = L^T L`), `A = J M^-1 J^T = Y^T Y`, and its factor:
    /// Cholesky with diagonal pivoting, which finds the rank of redundant rows (the torso
    /// loop's three equations have rank two) where the pivots fall to round-off. Needs the
    /// factored mass matrix and the constraint terms.
    ///
    /// A pivot counts when it exceeds `rank_tolerance` times the largest diagonal entry of
    /// `A` (the role the eigenvalues had in the pseudo-inverse). The multipliers are the
    /// minimum-norm solution, as the pseudo-inverse's (test
    /// `pivoted_cholesky_and_pseudo_inverse_give_the_same_multipliers_1e_12` on the golfer's
    /// loop). More than three dependent rows go to the eigen-decomposition (the pseudo-inverse).
    fn constraint_matrices(&self, s: &mut Scratch) {
        let m = self.constraint_rows();
        let nv = self.nv;
        for r in 0..m {
            for c in 0..nv {
                s.work_nv[c] = s.jacobian[(r, c)];
            }
            ltl_solve_lt_in_place(
                &s.cholesky,
                &self.mass_tree.parent,
                s.work_nv.as_mut_slice(),
            );
            for c in 0..nv {
                s.lt_jt[(c, r)] = s.work_nv[c];
            }
        }
        let mut max_diag = 0.0f64;
        for r in 0..m {
            for c in 0..=r {
                let (yr, yc) = (s.lt_jt.column(r), s.lt_jt.column(c));
                let a = yr.dot(&yc);
                s.delassus[(r, c)] = a;
                s.delassus[(c, r)] = a;
            }
            max_diag = max_diag.max(s.delassus[(r, r)]);
        }
        s.delassus_factor
            .as_mut_slice()
            .copy_from_slice(s.delassus.as_slice());
        let floor = self.options.rank_tolerance * max_diag;
        s.delassus_rank =
            pivoted_cholesky_in_place(&mut s.delassus_factor, m, floor, &mut s.delassus_perm);
        s.delassus_cholesky = m - s.delassus_rank <= 3 && !s.force_eigen;
        if !s.delassus_cholesky {
            symmetric_eigen_in_place(&mut s.delassus, m, &mut s.eigenvalues, &mut s.eigenvectors);
        }
    }

    /// Solve `A lambda = rhs_m` into `multipliers` (minimum norm for dependent rows); returns
    /// the rank.
    fn solve_multipliers(&self, s: &mut Scratch) -> usize {
        let m = self.constraint_rows();
        let rank = if s.delassus_cholesky {
            pivoted_cholesky_min_norm_solve(
                &s.delassus_factor,
                m,
                s.delassus_rank,
                &s.delassus_perm,
                s.rhs_m.as_slice(),
                s.multipliers.as_mut_slice(),
                &mut s.pivot_work,
            );
            s.delassus_rank
        } else {
            pseudo_inverse_solve(
                &s.eigenvalues,
                &s.eigenvectors,
                m,
                self.options.rank_tolerance,
                s.rhs_m.as_slice(),
                s.multipliers.as_mut_slice(),
                s.work_m.as_mut_slice(),
            )
        };
        s.rank = rank;
        rank
    }

    /// `out <- Y multipliers` (`Y = L^-T J^T`, so `L^-1 out = M^-1 J^T lambda`).
    fn lt_jt_times_multipliers(&self, s: &Scratch, out: &mut [f64]) {
        let m = self.constraint_rows();
        for (c, o) in out.iter_mut().enumerate().take(self.nv) {
            let mut sum = 0.0;
            for r in 0..m {
                sum += s.lt_jt[(c, r)] * s.multipliers[r];
            }
            *o = sum;
        }
    }

    /// Forward dynamics: the accelerations `vdot` for `state` and `inputs`, with loop
    /// constraints enforced at acceleration level (plus Baumgarte stabilisation if enabled).
    /// Multipliers are available from [`Scratch::multipliers`] afterwards.
    pub fn forward_dynamics<'s>(
        &self,
        state: &State,
        inputs: &Inputs,
        scratch: &'s mut Scratch,
    ) -> Result<&'s DVector<f64>, MultibodyError> {
        self.check_state(state)?;
        let s = scratch;
        self.kinematics(state, s);
        self.apply_elements(state, inputs.elements, s);
        self.rnea(None, s);
        self.crba(s);
        self.factor_mass_matrix(state, s)?;
        let (element, tau) = (s.element_forces.as_slice(), s.tau.as_slice());
        let vdot = &mut s.vdot.as_mut_slice()[..self.nv];
        match inputs.joint_forces {
            Some(f) => {
                for (((o, a), e), t) in vdot.iter_mut().zip(&f[..self.nv]).zip(element).zip(tau) {
                    *o = a + e - t;
                }
            }
            None => {
                for ((o, e), t) in vdot.iter_mut().zip(element).zip(tau) {
                    *o = e - t;
                }
            }
        }
        s.bias_forces.as_mut_slice().copy_from_slice(tau);
        let m = self.constraint_rows();
        if m == 0 {
            ltl_solve_in_place(&s.cholesky, &self.mass_tree, s.vdot.as_mut_slice());
            return Ok(&s.vdot);
        }
        // vdot = M^-1 (f + J^T lambda) = L^-1 (z + Y lambda) with z = L^-T f, Y = L^-T J^T:
        // the tree acceleration's J vdot_0 = J L^-1 z = Y^T z needs no second half solve.
        ltl_solve_lt_in_place(&s.cholesky, &self.mass_tree.parent, s.vdot.as_mut_slice());
        self.constraint_terms(state, s);
        self.constraint_matrices(s);
        let (kp, kd) = match self.options.baumgarte_time_constant_s {
            Some(tc) => (1.0 / (tc * tc), 2.0 / tc),
            None => (0.0, 0.0),
        };
        for r in 0..m {
            let jv = s.lt_jt.column(r).dot(&s.vdot);
            s.rhs_m[r] = -s.jdot_v[r] - kd * s.residual_rate[r] - kp * s.residual[r] - jv;
        }
        self.solve_multipliers(s);
        let mut w = std::mem::replace(&mut s.work_nv, DVector::zeros(0));
        self.lt_jt_times_multipliers(s, w.as_mut_slice());
        s.vdot += &w;
        s.work_nv = w;
        ltl_solve_l_in_place(&s.cholesky, &self.mass_tree.parent, s.vdot.as_mut_slice());
        Ok(&s.vdot)
    }

    /// ABA (Featherstone's articulated-body algorithm): tree accelerations, ignoring loop
    /// constraints. An independent route to the same accelerations as CRBA + RNEA.
    pub fn forward_dynamics_aba<'s>(
        &self,
        state: &State,
        inputs: &Inputs,
        scratch: &'s mut Scratch,
    ) -> Result<&'s DVector<f64>, MultibodyError> {
        self.check_state(state)?;
        if self.has_flexible_bodies() {
            return Err(MultibodyError::Unsupported(
                "forward_dynamics_aba: flexible bodies are not supported (use forward_dynamics)"
                    .to_string(),
            ));
        }
        let s = scratch;
        self.kinematics(state, s);
        self.apply_elements(state, inputs.elements, s);
        let n = self.bodies.len();
        for i in 0..n {
            let b = &self.bodies[i];
            let v = s.kinematics.velocity[i];
            s.aba_inertia[i] = b.inertia.matrix();
            let mut p = v.cross_force(&b.inertia.mul_motion(&v));
            if s.has_external {
                p -= s.kinematics.x_world[i].apply_force(&s.external_world[i]);
            }
            s.aba_bias[i] = p.to_vector();
        }
        for i in (0..n).rev() {
            let b = &self.bodies[i];
            let nv = b.joint.nv();
            let ia = s.aba_inertia[i];
            let mut u_mat = Matrix6::zeros();
            let mut d = Matrix6::identity();
            let mut uu = Vector6::zeros();
            for c in 0..nv {
                let sc = s.kinematics.subspace[i][c].to_vector();
                u_mat.set_column(c, &(ia * sc));
            }
            for r in 0..nv {
                let sr = s.kinematics.subspace[i][r].to_vector();
                for c in 0..nv {
                    d[(r, c)] = sr.dot(&u_mat.column(c));
                }
                let applied = inputs.joint_forces.map_or(0.0, |f| f[b.v_offset + r]);
                uu[r] = applied + s.element_forces[b.v_offset + r] - sr.dot(&s.aba_bias[i]);
            }
            let dinv = match d.try_inverse() {
                Some(x) => x,
                None => {
                    return Err(MultibodyError::Singular {
                        what: format!("articulated inertia of joint {:?}", b.joint_name),
                        t: state.t,
                        q: state.q.as_slice().to_vec(),
                    })
                }
            };
            s.aba_u[i] = u_mat;
            s.aba_dinv[i] = dinv;
            s.aba_uu[i] = uu;
            if let Some(p) = b.parent {
                let ia_a = ia - u_mat * dinv * u_mat.transpose();
                let c = s.kinematics.joint_bias[i].to_vector();
                let pa = s.aba_bias[i] + ia_a * c + u_mat * (dinv * uu);
                let x = s.kinematics.x_parent[i].motion_matrix();
                s.aba_inertia[p] += x.transpose() * ia_a * x;
                s.aba_bias[p] += x.transpose() * pa;
            }
        }
        let g = self.gravity_motion();
        for i in 0..n {
            let b = &self.bodies[i];
            let xp = s.kinematics.x_parent[i];
            let mut a = match b.parent {
                Some(p) => xp.apply_motion(&s.acceleration[p]),
                None => xp.apply_motion(&g),
            } + s.kinematics.joint_bias[i];
            let nv = b.joint.nv();
            if nv > 0 {
                let av = a.to_vector();
                let rhs = s.aba_uu[i] - s.aba_u[i].transpose() * av;
                let qdd = s.aba_dinv[i] * rhs;
                for c in 0..nv {
                    s.vdot[b.v_offset + c] = qdd[c];
                    a += s.kinematics.subspace[i][c] * qdd[c];
                }
            }
            s.acceleration[i] = a;
        }
        Ok(&s.vdot)
    }

    /// Joint reaction forces for the last [`Self::forward_dynamics`] on `scratch` (same
    /// state): the spatial force that each body's parent joint exerts on the body, in world
    /// coordinates about the joint origin (the body frame origin). Includes the actuated
    /// component along the joint's free directions.
    pub fn joint_reactions<'s>(
        &self,
        state: &State,
        inputs: &Inputs,
        scratch: &'s mut Scratch,
    ) -> Result<&'s [Force], MultibodyError> {
        self.check_state(state)?;
        let s = scratch;
        // The kinematics of `state` are in `s` from the forward dynamics. Constraint forces
        // become external forces on the bodies: remember them, since apply_elements resets
        // external_world.
        self.apply_elements(state, inputs.elements, s);
        if !s.has_external {
            for f in s.external_world.iter_mut() {
                *f = Force::zero();
            }
            s.has_external = true;
        }
        for (k, c) in self.constraints.iter().enumerate() {
            let lam = Vector3::new(
                s.multipliers[3 * k],
                s.multipliers[3 * k + 1],
                s.multipliers[3 * k + 2],
            );
            if let Some(a) = c.body_a {
                let pa = s.kinematics.point_position(Some(a), &c.point_a);
                s.external_world[a] += Force::at_point(&pa, &lam);
            }
            if let Some(b) = c.body_b {
                let pb = s.kinematics.point_position(Some(b), &c.point_b);
                s.external_world[b] += Force::at_point(&pb, &(-lam));
            }
        }
        let vdot = std::mem::replace(&mut s.vdot, DVector::zeros(0));
        self.rnea(Some(&vdot), s);
        s.vdot = vdot;
        for i in 0..self.bodies.len() {
            // body_force[i] now holds the force transmitted from the parent (body coords).
            let xw = &s.kinematics.x_world[i];
            let f_world_origin = xw.inverse_apply_force(&s.body_force[i]);
            // Shift the moment to the joint origin (body origin) in world coordinates.
            let p = xw.translation;
            s.reactions[i] = Force::new(
                f_world_origin.moment - p.cross(&f_world_origin.force),
                f_world_origin.force,
            );
        }
        Ok(&s.reactions)
    }

    /// Generalised constraint forces `J^T lambda` of the last forward dynamics into `out`.
    pub fn constraint_generalized_forces(&self, scratch: &Scratch, out: &mut DVector<f64>) {
        out.fill(0.0);
        for c in 0..self.nv {
            let mut sum = 0.0;
            for r in 0..self.constraint_rows() {
                sum += scratch.jacobian[(r, c)] * scratch.multipliers[r];
            }
            out[c] = sum;
        }
    }

    /// Largest position and velocity constraint residuals at `state`.
    pub fn constraint_residual(&self, state: &State, scratch: &mut Scratch) -> ConstraintResidual {
        if self.constraints.is_empty() {
            return ConstraintResidual::default();
        }
        self.kinematics(state, scratch);
        self.constraint_terms(state, scratch);
        ConstraintResidual {
            position_m: scratch.residual.amax(),
            velocity_mps: scratch.residual_rate.amax(),
        }
    }

    /// Project `state` onto the position and velocity constraint manifolds (mass-weighted
    /// least-change Gauss-Newton steps, pseudo-inverse for redundant equations), and normalise
    /// free-joint quaternions.
    pub fn project(
        &self,
        state: &mut State,
        scratch: &mut Scratch,
    ) -> Result<ProjectionReport, MultibodyError> {
        self.check_state(state)?;
        let mut changed = false;
        for b in &self.bodies {
            let first = match b.joint {
                JointModel::Free => Some(3),
                JointModel::Spherical | JointModel::SphericalParentFrame => Some(0),
                _ => None,
            };
            if let Some(first) = first {
                let q = &mut state.q.as_mut_slice()[b.q_offset + first..b.q_offset + first + 4];
                let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
                if (n - 1.0).abs() > 0.0 {
                    changed = true;
                    for x in q.iter_mut() {
                        *x /= n;
                    }
                }
            }
        }
        let mut report = ProjectionReport::default();
        if self.constraints.is_empty() {
            report.changed = changed;
            return Ok(report);
        }
        let m = self.constraint_rows();
        let tol = self.options.projection_tolerance_m;
        report.before = self.constraint_residual(state, scratch);
        let mut delta = std::mem::replace(&mut scratch.delta, DVector::zeros(0));
        let result = (|| {
            for iter in 0..=self.options.projection_max_iterations {
                self.kinematics(state, scratch);
                self.constraint_terms(state, scratch);
                if scratch.residual.amax() <= tol {
                    report.iterations = iter;
                    break;
                }
                if iter == self.options.projection_max_iterations {
                    report.iterations = iter;
                    break;
                }
                self.crba(scratch);
                self.factor_mass_matrix(state, scratch)?;
                self.constraint_matrices(scratch);
                for r in 0..m {
                    scratch.rhs_m[r] = -scratch.residual[r];
                }
                self.solve_multipliers(scratch);
                self.lt_jt_times_multipliers(scratch, delta.as_mut_slice());
                ltl_solve_l_in_place(
                    &scratch.cholesky,
                    &self.mass_tree.parent,
                    delta.as_mut_slice(),
                );
                self.integrate_configuration_in_place(&mut state.q, &delta);
                changed = true;
            }
            // Velocity projection at the projected configuration.
            self.kinematics(state, scratch);
            self.constraint_terms(state, scratch);
            if scratch.residual_rate.amax() > 0.0 {
                self.crba(scratch);
                self.factor_mass_matrix(state, scratch)?;
                self.constraint_matrices(scratch);
                for r in 0..m {
                    scratch.rhs_m[r] = -scratch.residual_rate[r];
                }
                self.solve_multipliers(scratch);
                self.lt_jt_times_multipliers(scratch, delta.as_mut_slice());
                ltl_solve_l_in_place(
                    &scratch.cholesky,
                    &self.mass_tree.parent,
                    delta.as_mut_slice(),
                );
                state.v += &delta;
                changed = true;
            }
            Ok(())
        })();
        scratch.delta = delta;
        result?;
        report.after = self.constraint_residual(state, scratch);
        report.changed = changed;
        Ok(report)
    }

    /// `q <- q (+) delta` for a velocity-space increment `delta` (quaternions by the
    /// exponential map, body-frame increments).
    pub fn integrate_configuration_in_place(&self, q: &mut DVector<f64>, delta: &DVector<f64>) {
        for b in &self.bodies {
            let (qo, vo) = (b.q_offset, b.v_offset);
            match b.joint {
                JointModel::Free => {
                    let quat = nalgebra::UnitQuaternion::from_quaternion(
                        nalgebra::Quaternion::new(q[qo + 3], q[qo + 4], q[qo + 5], q[qo + 6]),
                    );
                    let dp = quat * Vector3::new(delta[vo + 3], delta[vo + 4], delta[vo + 5]);
                    let dr = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(
                        delta[vo],
                        delta[vo + 1],
                        delta[vo + 2],
                    ));
                    let nq = quat * dr;
                    for k in 0..3 {
                        q[qo + k] += dp[k];
                    }
                    q[qo + 3] = nq.w;
                    q[qo + 4] = nq.i;
                    q[qo + 5] = nq.j;
                    q[qo + 6] = nq.k;
                }
                JointModel::Spherical | JointModel::SphericalParentFrame => {
                    let quat = nalgebra::UnitQuaternion::from_quaternion(
                        nalgebra::Quaternion::new(q[qo], q[qo + 1], q[qo + 2], q[qo + 3]),
                    );
                    let dr = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(
                        delta[vo],
                        delta[vo + 1],
                        delta[vo + 2],
                    ));
                    // A child-frame increment multiplies from the right, a joint-frame one
                    // from the left.
                    let nq = if matches!(b.joint, JointModel::Spherical) {
                        quat * dr
                    } else {
                        dr * quat
                    };
                    q[qo] = nq.w;
                    q[qo + 1] = nq.i;
                    q[qo + 2] = nq.j;
                    q[qo + 3] = nq.k;
                }
                _ => {
                    for k in 0..b.joint.nv() {
                        q[qo + k] += delta[vo + k];
                    }
                }
            }
            if let Some(f) = &b.flexible {
                for k in 0..f.n_e {
                    q[f.q_offset + k] += delta[f.v_offset + k];
                }
            }
        }
    }

    /// `dq/dt` from `(q, v)` into `qdot` (length `nq`).
    pub fn configuration_rate(&self, q: &[f64], v: &[f64], qdot: &mut [f64]) {
        self.configuration_rate_with(q, v, qdot, |_, q| {
            super::spatial::quaternion_matrix(q[3], q[4], q[5], q[6])
        });
    }

    /// [`Self::configuration_rate`] with the free joints' rotations taken from `kin`, which
    /// must be the kinematics at the same `q` (as a right-hand side has them after the
    /// dynamics): the same numbers without converting the quaternions a second time (test
    /// `configuration_rate_at_the_kinematics_equals_the_rate_from_q_to_the_bit`).
    pub fn configuration_rate_at(&self, kin: &Kinematics, q: &[f64], v: &[f64], qdot: &mut [f64]) {
        self.configuration_rate_with(q, v, qdot, |i, _| kin.free_rotation[i].transpose());
    }

    /// The configuration rate with `rotation(body, q_joint)` the rotation of a free joint.
    #[inline]
    fn configuration_rate_with(
        &self,
        q: &[f64],
        v: &[f64],
        qdot: &mut [f64],
        rotation: impl Fn(usize, &[f64]) -> Matrix3<f64>,
    ) {
        for (i, b) in self.bodies.iter().enumerate() {
            let (qo, vo) = (b.q_offset, b.v_offset);
            match b.joint {
                JointModel::Free => {
                    let (q, v) = (&q[qo..qo + 7], &v[vo..vo + 6]);
                    let qdot = &mut qdot[qo..qo + 7];
                    let (w, x, y, z) = (q[3], q[4], q[5], q[6]);
                    let r = rotation(i, q);
                    let p = r * Vector3::new(v[3], v[4], v[5]);
                    qdot[..3].copy_from_slice(p.as_slice());
                    let (ox, oy, oz) = (v[0], v[1], v[2]);
                    // q' = q (x) (0, w_body) / 2
                    qdot[3] = 0.5 * (-x * ox - y * oy - z * oz);
                    qdot[4] = 0.5 * (w * ox + y * oz - z * oy);
                    qdot[5] = 0.5 * (w * oy + z * ox - x * oz);
                    qdot[6] = 0.5 * (w * oz + x * oy - y * ox);
                }
                JointModel::Spherical => {
                    let (q, v) = (&q[qo..qo + 4], &v[vo..vo + 3]);
                    let qdot = &mut qdot[qo..qo + 4];
                    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
                    let (ox, oy, oz) = (v[0], v[1], v[2]);
                    qdot[0] = 0.5 * (-x * ox - y * oy - z * oz);
                    qdot[1] = 0.5 * (w * ox + y * oz - z * oy);
                    qdot[2] = 0.5 * (w * oy + z * ox - x * oz);
                    qdot[3] = 0.5 * (w * oz + x * oy - y * ox);
                }
                JointModel::SphericalParentFrame => {
                    // q' = (0, w_joint) (x) q / 2
                    let (q, v) = (&q[qo..qo + 4], &v[vo..vo + 3]);
                    let qdot = &mut qdot[qo..qo + 4];
                    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
                    let (ox, oy, oz) = (v[0], v[1], v[2]);
                    qdot[0] = 0.5 * (-x * ox - y * oy - z * oz);
                    qdot[1] = 0.5 * (w * ox - y * oz + z * oy);
                    qdot[2] = 0.5 * (w * oy - z * ox + x * oz);
                    qdot[3] = 0.5 * (w * oz - x * oy + y * ox);
                }
                _ => {
                    let n = b.joint.nv();
                    qdot[qo..qo + n].copy_from_slice(&v[vo..vo + n]);
                }
            }
            if let Some(f) = &b.flexible {
                qdot[f.q_offset..f.q_offset + f.n_e]
                    .copy_from_slice(&v[f.v_offset..f.v_offset + f.n_e]);
            }
        }
    }

    /// Kinetic, gravitational and element potential energy at `state`.
    pub fn energy(&self, state: &State, scratch: &mut Scratch) -> Energy {
        self.kinematics(state, scratch);
        self.energy_at_kinematics(state, scratch)
    }

    /// [`Self::energy`] with the kinematics of `state` already in `scratch` (after
    /// [`Self::kinematics`] or [`Self::forward_dynamics`] on the same state): saves the
    /// kinematics pass, the dearest part for a flexible body.
    pub fn energy_at_kinematics(&self, state: &State, scratch: &Scratch) -> Energy {
        let mut e = Energy::default();
        for (i, b) in self.bodies.iter().enumerate() {
            let v = &scratch.kinematics.velocity[i];
            e.kinetic_j += 0.5 * v.dot(&b.inertia.mul_motion(v));
            let com = scratch.kinematics.point_position(Some(i), &b.com_m);
            e.gravitational_j -= b.mass_kg * self.gravity.dot(&com);
            if let Some(f) = &b.flexible {
                // Element by element: kinetic energy, weight, and the strain energy.
                let ft = &scratch.flex[f.index];
                e.kinetic_j += ft.kinetic_energy(v);
                for ik in &ft.element_inertia {
                    let first_world = scratch.kinematics.x_world[i].translation * ik.mass
                        + scratch.kinematics.x_world[i]
                            .rotation
                            .tr_mul(&ik.first_moment);
                    e.gravitational_j -= self.gravity.dot(&first_world);
                }
                let eta = &state.q.as_slice()[f.q_offset..f.q_offset + f.n_e];
                e.elastic_j += f.model.strain_energy(eta);
            }
        }
        let ctx = ForceContext {
            model: self,
            t: state.t,
            q: state.q.as_slice(),
            v: state.v.as_slice(),
            kinematics: &scratch.kinematics,
        };
        for el in &self.elements {
            e.elastic_j += el.potential_energy(&ctx);
        }
        e
    }

    /// Total spatial momentum in world coordinates about the world origin:
    /// `(angular momentum [N m s], linear momentum [N s])`.
    pub fn momentum(&self, state: &State, scratch: &mut Scratch) -> Force {
        self.kinematics(state, scratch);
        let mut h = Force::zero();
        for (i, b) in self.bodies.iter().enumerate() {
            let v = &scratch.kinematics.velocity[i];
            let mut hi = b.inertia.mul_motion(v);
            if let Some(f) = &b.flexible {
                hi += scratch.flex[f.index].momentum(v);
            }
            h += scratch.kinematics.x_world[i].inverse_apply_force(&hi);
        }
        h
    }
}

impl Scratch {
    /// Accelerations of the last forward dynamics.
    pub fn accelerations(&self) -> &DVector<f64> {
        &self.vdot
    }
    /// Constraint multipliers of the last forward dynamics: for each point constraint the world
    /// force [N] on `body_a` at its point (pseudo-inverse, minimum norm for redundant rows).
    pub fn multipliers(&self) -> &DVector<f64> {
        &self.multipliers
    }
    /// The force elements' reports of the last evaluation (the model's elements in order, each
    /// its [`ForceElement::report_count`] numbers, then the extra elements'); see
    /// [`Multibody::report_offset`].
    pub fn element_reports(&self) -> &[f64] {
        &self.element_reports
    }
    /// The joint-space mass matrix of the last forward dynamics (both triangles; zero where
    /// branch-induced sparsity puts zeros).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }
    /// Rank of the constraint equations found by the last solve.
    pub fn constraint_rank(&self) -> usize {
        self.rank
    }
    /// Solve the constraint equations by the reference path, the pseudo-inverse from a
    /// Jacobi eigen-decomposition of `J M^-1 J^T`, instead of the pivoted Cholesky factor
    /// (default `false`). For verification: the two give the same accelerations and
    /// multipliers to round-off (tests/multibody_loops.rs).
    pub fn set_reference_constraint_solver(&mut self, on: bool) {
        self.force_eigen = on;
    }
    /// The bias forces `h = C v + G - Q_spatial` of the last forward dynamics.
    pub fn bias_forces(&self) -> &DVector<f64> {
        &self.bias_forces
    }
    /// The terms of each flexible body at the last kinematics (in the order the bodies appear
    /// in the tree; `Body::flexible.index` indexes it).
    pub fn flexible_terms(&self) -> &[FlexibleTerms] {
        &self.flex
    }
    /// The constraint Jacobian of the last evaluation (rows: 3 per point constraint).
    pub fn constraint_jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }
    /// The largest loop-constraint residuals of the last forward dynamics (or
    /// [`Multibody::constraint_residual`]): the same numbers as `constraint_residual` at that
    /// state, without recomputing the kinematics.
    pub fn last_constraint_residual(&self) -> ConstraintResidual {
        ConstraintResidual {
            position_m: self.residual.amax(),
            velocity_mps: self.residual_rate.amax(),
        }
    }
}
