//! The assembled club on the multibody engine (03-club.md, "Grip and the clubhead-shaft
//! joint"): the grip frame on the shaft axis at the lead hand, the shaft clamped there, the
//! head fixed at the hosel. Data for the engine: [`ClubAssembly::attach`] yields the body
//! descriptions, the spring-dampers (segment chain) and the [`FlexibleBodySpec`]s (Ritz beam)
//! to add to any host description, parented to a given body at a given grip pose, and the
//! same [`ClubHandle`] the golfer uses.
//!
//! ## Frames
//! - `G`, the grip frame ([`crate::golfer::club`]): origin at the grip point, `z_G` up the
//!   shaft towards the butt, `x_G = x_H`.
//! - `F`, the beam's floating frame (the clamp, [`crate::shaft::flexible`]): origin at the
//!   grip point, `e1 = -z_G` (down the shaft towards the head), `e2 = x_G` (lead: the swing
//!   direction), `e3 = e1 x e2 = -y_G` (so droop along `y_G` is `-w`). These are the frequency
//!   test's beam axes ([`crate::shaft::ratings`]). The segment chain's bodies use the same
//!   axes. `R_GF = [e1 e2 e3] = [(0,0,-1) (1,0,0) (0,-1,0)]`.
//! - The head's body frame: origin at the head's CG, axes of `H` (as in the free-body impact,
//!   so [`crate::impact::freebody::FaceBallContact`] serves every variant).
//!
//! ## Variants ([`ShaftModel`])
//! - `Rigid`: two bodies, `club` (the shaft and grip, frame `G`) and `clubhead` fixed on it.
//! - `Ritz`: `grip` (massless, frame `G`, on the grip joint), `shaft` on it by a fixed joint
//!   (its frame is `F`), a massless engine body made flexible by a
//!   [`RitzFlexibleBody`] (its frame is `F`; it carries the butt stub above the clamp, the
//!   beam and the 25.4 mm hosel stub), and `clubhead` fixed on its hosel attachment
//!   ([`HOSEL_ATTACHMENT`], the section frame at the hosel entry `K`).
//! - `Chain`: `grip` as above, the segment chain of [`crate::shaft::chain`] on it (root body
//!   rigid with the clamp, frame `F`) and `clubhead` fixed on its tip segment at the hosel entry.
//!
//! Undeflected, every variant has exactly the rigid club's mass properties and landmarks
//! (tests/club_assembly.rs).

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};

use super::Clubhead;
use crate::error::{ValidationError, Validator};
use crate::golfer::club::{rigid_club, ClubHandle, ClubPoints, RigidClub};
use crate::multibody::{
    BodyDescription, FlexibleBodySpec, ForceElement, ForceElementDescription, Inputs,
    JointDescription, JointKind, Multibody, MultibodyDescription, MultibodyError, Scratch, State,
};
use crate::shaft::chain::{ChainJoints, ChainOptions, SegmentChain};
use crate::shaft::flexible::{RitzFlexibleBody, HOSEL_ATTACHMENT};
use crate::shaft::ritz::{BeamMount, RitzBeam, ShapeBasis};
use crate::shaft::{RitzCounts, Shaft};

/// Name of the rigid club's shaft body.
pub const RIGID_SHAFT_BODY: &str = "club";
/// Name of the Ritz shaft's (flexible) body.
pub const RITZ_SHAFT_BODY: &str = "shaft";
/// Prefix of the segment chain's bodies and joints (`shaft_root`, `shaft_seg3`, ...).
pub const CHAIN_PREFIX: &str = "shaft_";
/// Name of the flexible variants' grip body (massless, frame `G`).
pub const GRIP_BODY: &str = "grip";
/// Name of the clubhead's body (frame at its CG, axes of `H`).
pub const HEAD_BODY: &str = "clubhead";
/// Name of the head's fixed joint.
pub const HEAD_JOINT: &str = "hosel";

/// How the shaft is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaftModel {
    /// A rigid shaft.
    Rigid,
    /// The Ritz Rayleigh beam as a flexible body.
    Ritz {
        /// Coordinates per direction (`uABCD`).
        counts: RitzCounts,
        /// Shape family (the spec's Taylor monomials by default).
        basis: ShapeBasis,
    },
    /// The segment chain (the independent discretisation).
    Chain {
        /// Number of spans.
        segments: usize,
        /// Which joints.
        joints: ChainJoints,
    },
}

impl ShaftModel {
    /// The Ritz beam with the spec's Taylor shapes, or Legendre shapes of the same span
    /// above five coordinates in a direction ([`ShapeBasis::for_counts`]).
    pub fn ritz(counts: RitzCounts) -> Self {
        ShaftModel::Ritz {
            counts,
            basis: ShapeBasis::for_counts(counts),
        }
    }
    /// The chain with bending and torsion joints.
    pub fn chain(segments: usize) -> Self {
        ShaftModel::Chain {
            segments,
            joints: ChainJoints::BendingTorsion,
        }
    }
}

/// The compiled club assembly: head, shaft, grip point and shaft model. Immutable.
#[derive(Clone)]
pub struct ClubAssembly {
    head: Clubhead,
    shaft: Shaft,
    model: ShaftModel,
    mount: BeamMount,
    rigid: RigidClub,
    ritz: Option<Arc<RitzFlexibleBody>>,
    /// [`ClubAssembly::stiffest_elastic_rate_per_s`], computed once.
    stiffest_rate_per_s: f64,
}

impl std::fmt::Debug for ClubAssembly {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClubAssembly")
            .field("model", &self.model)
            .field("mount", &self.mount)
            .field("mass_kg", &self.rigid.mass_kg)
            .finish()
    }
}

/// The most segments a chain shaft may have: 400 spans of 2.6 mm on the default shaft, twenty
/// times the default 20 (`impact.full_club.chain_segments`, `grip-driven --segments`);
/// 100,000 did not build in a minute.
pub const MAX_CHAIN_SEGMENTS: usize = 400;

/// The stiffest elastic rate of a shaft model (see
/// [`ClubAssembly::stiffest_elastic_rate_per_s`]).
fn stiffest_rate_per_s(model: ShaftModel, ritz: Option<&RitzFlexibleBody>) -> f64 {
    match (model, ritz) {
        (_, Some(body)) => {
            let tip = crate::shaft::TipBody::default_driver_head();
            let modes = crate::shaft::ratings::modes(body.beam(), Some(&tip), None);
            modes
                .omega_radps
                .iter()
                .zip(&modes.damping_ratio)
                .map(|(&w, &zeta)| {
                    if zeta <= 1.0 {
                        w
                    } else {
                        w * (zeta + (zeta * zeta - 1.0).sqrt())
                    }
                })
                .fold(0.0, f64::max)
        }
        (ShaftModel::Rigid, None) => 0.0,
        (_, None) => f64::INFINITY,
    }
}

/// The club's pieces for a host description (see [`ClubAssembly::attach`]).
#[derive(Clone)]
pub struct AttachedClub {
    /// Bodies, parents first: append them to the host's bodies in this order.
    pub bodies: Vec<BodyDescription>,
    /// Spring-dampers of the chain's joints (empty otherwise).
    pub force_elements: Vec<ForceElementDescription>,
    /// The flexible bodies (the Ritz shaft; empty otherwise), for
    /// [`Multibody::with_flexible_bodies`].
    pub flexible: Vec<FlexibleBodySpec>,
    /// Where the engine carries the club.
    pub handle: ClubHandle,
    /// Name of the grip body.
    pub grip_body: String,
    /// Name of the head body.
    pub head_body: String,
    /// Name of the grip joint (the club's joint to its parent).
    pub grip_joint: String,
    /// The shaft's elastic degrees of freedom.
    pub elastic: ElasticDofs,
}

/// Where the shaft's elastic coordinates live.
#[derive(Clone, Debug, PartialEq)]
pub enum ElasticDofs {
    /// None (rigid shaft).
    None,
    /// The elastic coordinates of this flexible body.
    Flexible {
        /// The body's name.
        body: String,
        /// Number of coordinates.
        count: usize,
    },
    /// Scalar joint coordinates: `(joint name, coordinate)`.
    Joints(Vec<(String, usize)>),
}

impl AttachedClub {
    /// `(q index, v index)` of every elastic coordinate of the shaft in a compiled model that
    /// contains this club.
    pub fn elastic_indices(
        &self,
        model: &Multibody,
    ) -> Result<Vec<(usize, usize)>, MultibodyError> {
        match &self.elastic {
            ElasticDofs::None => Ok(vec![]),
            ElasticDofs::Flexible { body, count } => (0..*count)
                .map(|k| model.elastic_coordinate(body, k))
                .collect(),
            ElasticDofs::Joints(list) => list
                .iter()
                .map(|(j, k)| model.joint_coordinate(j, *k))
                .collect(),
        }
    }

    /// Appends the club to `host` (bodies and force elements) and returns the flexible
    /// bodies to compile it with. The handle's indices assume that `first_index` given to
    /// [`ClubAssembly::attach`] was `host.bodies.len()` before the call.
    pub fn add_to(&self, host: &mut MultibodyDescription) -> Vec<FlexibleBodySpec> {
        host.bodies.extend(self.bodies.iter().cloned());
        host.force_elements
            .extend(self.force_elements.iter().cloned());
        self.flexible.clone()
    }
}

fn inertia_rows(i: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
        [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
        [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
    ]
}

fn quaternion_wxyz(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    [q.w, q.i, q.j, q.k]
}

/// `R_GF`: the beam frame's axes in the grip frame (columns `e1 = -z_G`, `e2 = x_G`,
/// `e3 = -y_G`).
pub fn beam_axes_in_grip() -> Matrix3<f64> {
    Matrix3::from_columns(&[-Vector3::z(), Vector3::x(), -Vector3::y()])
}

impl ClubAssembly {
    /// The club of a compiled head and shaft, the grip point `grip_from_butt_m` below the
    /// butt (the beam's clamp), the last `head.hosel_bore_depth_m` of the shaft inside the
    /// hosel. Errors name the rule broken (the mount must leave a flexible length; Ritz counts
    /// and chain segments valid).
    pub fn new(
        head: &Clubhead,
        shaft: &Shaft,
        grip_from_butt_m: f64,
        model: ShaftModel,
    ) -> Result<Self, ValidationError> {
        let mut v = Validator::new();
        v.within(
            "golfer.grip.point_from_butt_m",
            grip_from_butt_m,
            0.0,
            shaft.length_m(),
        );
        if let ShaftModel::Chain { segments, .. } = model {
            if !(1..=MAX_CHAIN_SEGMENTS).contains(&segments) {
                v.push(
                    "club.chain.segments",
                    segments,
                    format!("must be within [1, {MAX_CHAIN_SEGMENTS}]"),
                );
            }
        }
        v.finish()?;
        let mount = BeamMount {
            clamp_from_butt_m: grip_from_butt_m,
            hosel_insertion_m: head.hosel_bore_depth_m,
        };
        let ritz = match model {
            ShaftModel::Ritz { counts, basis } => {
                let beam = RitzBeam::from_shaft_with_basis(shaft, mount, counts, basis)?;
                Some(Arc::new(RitzFlexibleBody::new(&beam)))
            }
            ShaftModel::Chain { .. } | ShaftModel::Rigid => {
                // Same mount checks as the beam's.
                RitzBeam::from_shaft(shaft, mount, RitzCounts::REFERENCE_U0111)?;
                None
            }
        };
        Ok(Self {
            head: head.clone(),
            shaft: shaft.clone(),
            model,
            mount,
            rigid: rigid_club(head, shaft, grip_from_butt_m),
            stiffest_rate_per_s: stiffest_rate_per_s(model, ritz.as_deref()),
            ritz,
        })
    }

    /// The compiled head.
    pub fn head(&self) -> &Clubhead {
        &self.head
    }
    /// The compiled shaft.
    pub fn shaft(&self) -> &Shaft {
        &self.shaft
    }
    /// The shaft model.
    pub fn model(&self) -> ShaftModel {
        self.model
    }
    /// Clamp and hosel insertion.
    pub fn mount(&self) -> BeamMount {
        self.mount
    }
    /// The shaft's flexible length, clamp (grip point) to hosel entry [m].
    pub fn flexible_length_m(&self) -> f64 {
        self.shaft.length_m() - self.mount.clamp_from_butt_m - self.mount.hosel_insertion_m
    }
    /// The rigid club's mass properties and landmarks in `G` (every variant's undeflected
    /// values).
    pub fn rigid(&self) -> &RigidClub {
        &self.rigid
    }
    /// The Ritz flexible body (for the `Ritz` model).
    pub fn ritz_body(&self) -> Option<&Arc<RitzFlexibleBody>> {
        self.ritz.as_ref()
    }

    /// The largest decay or oscillation rate `|lambda|` [1/s] among the shaft's elastic
    /// modes, an indicator of how stiff the equations of a swing are: 0 for the rigid shaft,
    /// infinite for the segment chain (its short segments make it stiff), and for the Ritz
    /// beam the clamped-club modes ([`crate::shaft::ratings::modes`], with the frequency
    /// test's default 200 g head as the tip body) with stiffness-proportional damping: an
    /// underdamped mode decays at `omega`-scale rates (`|lambda| = omega`), an overdamped one
    /// (`beta omega / 2 > 1`) has the fast root `omega (zeta + sqrt(zeta^2 - 1))`, about
    /// `beta omega^2`. Default shaft: `u0111` 236 1/s (not stiff), `u0222` 5.3e5, `u0333`
    /// 1.6e6 (the second torsion mode is overdamped).
    pub fn stiffest_elastic_rate_per_s(&self) -> f64 {
        self.stiffest_rate_per_s
    }

    /// Head CG frame (CG, axes of `H`) in the beam-axes frame at the hosel entry `K`:
    /// `(R_AH, p_A_cg)`.
    fn head_in_hosel_frame(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let R_FG = beam_axes_in_grip().transpose();
        let pts = &self.rigid.points;
        (R_FG * self.rigid.R_GH, R_FG * (pts.head_cg - pts.hosel))
    }

    fn head_body(&self, parent: &str, p: Vector3<f64>, R: &Matrix3<f64>) -> BodyDescription {
        let joint = JointDescription {
            name: HEAD_JOINT.into(),
            kind: JointKind::Fixed,
            position_m: p.into(),
            orientation_wxyz: quaternion_wxyz(R),
        };
        BodyDescription::new(
            HEAD_BODY,
            parent,
            joint,
            self.head.mass_kg,
            [0.0; 3],
            inertia_rows(&self.head.I_G_H),
        )
    }

    /// The club's pieces: its grip body (frame `G`) on `parent` by a joint of `grip_kind`
    /// named `grip_joint`, whose frame is at `p_parent_grip` with orientation `R_parent_G` in
    /// the parent's frame (`Fixed` on a hand; `Free` or `Prescribed` for the club alone: the
    /// joint's coordinates or its prescribed motion are then those of `G`). For the flexible
    /// variants the grip body is a massless body `grip` carrying the shaft's root (frame `F`)
    /// on a fixed joint. `first_index` is the engine index the first club body will get (the
    /// number of bodies declared before it).
    pub fn attach(
        &self,
        parent: &str,
        grip_joint: &str,
        grip_kind: JointKind,
        p_parent_grip: &Vector3<f64>,
        R_parent_G: &Matrix3<f64>,
        first_index: usize,
    ) -> AttachedClub {
        let R_GF = beam_axes_in_grip();
        let joint = JointDescription {
            name: grip_joint.into(),
            kind: grip_kind,
            position_m: (*p_parent_grip).into(),
            orientation_wxyz: quaternion_wxyz(R_parent_G),
        };
        let root_joint = |name: &str| JointDescription {
            name: name.into(),
            kind: JointKind::Fixed,
            position_m: [0.0; 3],
            orientation_wxyz: quaternion_wxyz(&R_GF),
        };
        let grip_body = |name: &str| {
            BodyDescription::new(name, parent, joint.clone(), 0.0, [0.0; 3], [[0.0; 3]; 3])
        };
        let (bodies, force_elements, flexible, elastic) = match self.model {
            ShaftModel::Rigid => {
                let r = &self.rigid;
                // The shaft alone in G: the club minus the head.
                let m_h = self.head.mass_kg;
                let m_s = r.shaft_mass_kg;
                let c_h = r.points.head_cg;
                let c_s = (r.com_G * r.mass_kg - c_h * m_h) / m_s;
                let shift = |mass: f64, c: &Vector3<f64>, about: &Vector3<f64>| {
                    let d = c - about;
                    mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
                };
                let head_I_G = r.R_GH * self.head.I_G_H * r.R_GH.transpose();
                let I_s = r.inertia_com_G
                    - shift(m_h, &c_h, &r.com_G)
                    - shift(m_s, &c_s, &r.com_G)
                    - head_I_G;
                let I_s = 0.5 * (I_s + I_s.transpose());
                let shaft = BodyDescription::new(
                    RIGID_SHAFT_BODY,
                    parent,
                    joint.clone(),
                    m_s,
                    c_s.into(),
                    inertia_rows(&I_s),
                );
                let head = self.head_body(RIGID_SHAFT_BODY, c_h, &r.R_GH);
                (vec![shaft, head], vec![], vec![], ElasticDofs::None)
            }
            ShaftModel::Ritz { .. } => {
                let body = self.ritz.clone().expect("Ritz model has its body");
                let shaft = BodyDescription::new(
                    RITZ_SHAFT_BODY,
                    GRIP_BODY,
                    root_joint("clamp"),
                    0.0,
                    [0.0; 3],
                    [[0.0; 3]; 3],
                );
                let (R_AH, p_A) = self.head_in_hosel_frame();
                let head = self.head_body(RITZ_SHAFT_BODY, p_A, &R_AH);
                let n = body.beam().n_coordinates();
                (
                    vec![grip_body(GRIP_BODY), shaft, head],
                    vec![],
                    vec![FlexibleBodySpec {
                        body: RITZ_SHAFT_BODY.into(),
                        model: body,
                        children: vec![(HEAD_BODY.into(), HOSEL_ATTACHMENT)],
                    }],
                    ElasticDofs::Flexible {
                        body: RITZ_SHAFT_BODY.into(),
                        count: n,
                    },
                )
            }
            ShaftModel::Chain { segments, joints } => {
                let chain = SegmentChain::new(
                    &self.shaft,
                    self.mount,
                    self.shaft.params().damping_beta_s,
                    &ChainOptions {
                        segments,
                        joints,
                        prefix: CHAIN_PREFIX.into(),
                    },
                    GRIP_BODY,
                    root_joint("clamp"),
                )
                .expect("mount and segments validated in ClubAssembly::new");
                let (R_AH, p_A) = self.head_in_hosel_frame();
                let tip = Vector3::from(chain.tip_position_m);
                let mut bodies = vec![grip_body(GRIP_BODY)];
                bodies.extend(chain.bodies.iter().cloned());
                bodies.push(self.head_body(&chain.tip_body, tip + p_A, &R_AH));
                let mut dofs = Vec::new();
                for j in &chain.bending_joints {
                    dofs.push((j.clone(), 0));
                    if joints != ChainJoints::Planar {
                        dofs.push((j.clone(), 1));
                    }
                }
                for j in &chain.torsion_joints {
                    dofs.push((j.clone(), 0));
                }
                (
                    bodies,
                    chain.force_elements.clone(),
                    vec![],
                    ElasticDofs::Joints(dofs),
                )
            }
        };
        let h = &self.head;
        let head_index = first_index + bodies.len() - 1;
        let grip_name = bodies[0].name.clone();
        AttachedClub {
            bodies,
            force_elements,
            flexible,
            handle: ClubHandle {
                grip_body: first_index,
                R_BG: Matrix3::identity(),
                p_B_grip: Vector3::zeros(),
                head_body: head_index,
                R_BH: Matrix3::identity(),
                points: ClubPoints {
                    face_centre: -h.p_HG,
                    head_cg: Vector3::zeros(),
                    hosel: h.p_HK - h.p_HG,
                    tip: h.p_HT - h.p_HG,
                    butt: self.rigid.points.butt,
                    grip: Vector3::zeros(),
                },
            },
            grip_body: grip_name,
            head_body: HEAD_BODY.into(),
            grip_joint: grip_joint.into(),
            elastic,
        }
    }

    /// The club alone on `world`: a description with gravity `gravity_mps2` (world vector),
    /// its grip on a joint `grip_joint` of `grip_kind` at the world pose `(p_W_grip, R_WG)`, and the
    /// club's pieces.
    pub fn alone(
        &self,
        grip_kind: JointKind,
        p_W_grip: &Vector3<f64>,
        R_WG: &Matrix3<f64>,
        gravity_mps2: [f64; 3],
    ) -> (MultibodyDescription, AttachedClub) {
        let club = self.attach(
            crate::multibody::WORLD,
            "grip_joint",
            grip_kind,
            p_W_grip,
            R_WG,
            0,
        );
        let mut d = MultibodyDescription {
            gravity_mps2,
            ..Default::default()
        };
        club.add_to(&mut d);
        (d, club)
    }
}

/// Why a static equilibrium was not found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// The model could not be evaluated.
    #[error("shaft statics: {0}")]
    Dynamics(#[from] MultibodyError),
    /// Newton did not converge.
    #[error(
        "shaft statics: Newton did not converge in {iterations} iterations at t = {t_s} s \
         (largest elastic generalised force {residual:.3e}, last step {step:.3e})"
    )]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Time of the state [s].
        t_s: f64,
        /// Largest residual generalised force [N or N m].
        residual: f64,
        /// Largest coordinate change of the last step.
        step: f64,
    },
}

/// The result of [`static_equilibrium`].
#[derive(Clone, Debug, PartialEq)]
pub struct StaticEquilibrium {
    /// The state with the elastic coordinates at equilibrium (velocities zero).
    pub state: State,
    /// Newton iterations.
    pub iterations: usize,
    /// Largest remaining elastic generalised force [N or N m].
    pub residual: f64,
}

/// The static equilibrium of the elastic coordinates `elastic` (`(q index, v index)` pairs,
/// scalar coordinates) of `model` with every other coordinate held at `state` (its time
/// places prescribed joints): Newton on the elastic rows of inverse dynamics with `v = 0`,
/// `vdot = 0` (gravity, the model's force elements and `elements`), a central-difference
/// tangent stiffness. Converged when the Newton step is below `1e-13` (m or rad) or the
/// residual below `1e-11` times its initial size.
pub fn static_equilibrium(
    model: &Multibody,
    state: &State,
    elastic: &[(usize, usize)],
    elements: &[Box<dyn ForceElement>],
) -> Result<StaticEquilibrium, StaticsError> {
    let n = elastic.len();
    let mut st = State {
        t: state.t,
        q: state.q.clone(),
        v: DVector::zeros(model.nv()),
    };
    if n == 0 {
        return Ok(StaticEquilibrium {
            state: st,
            iterations: 0,
            residual: 0.0,
        });
    }
    let mut scratch: Scratch = model.scratch();
    let zero = DVector::zeros(model.nv());
    let inputs = Inputs {
        joint_forces: None,
        elements,
    };
    let residual = |st: &State, out: &mut DVector<f64>, s: &mut Scratch| {
        let tau = model.inverse_dynamics(st, &zero, &inputs, s)?;
        for (k, &(_, vi)) in elastic.iter().enumerate() {
            out[k] = tau[vi];
        }
        Ok::<(), MultibodyError>(())
    };
    let mut r = DVector::zeros(n);
    let mut rp = DVector::zeros(n);
    let mut rm = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n);
    residual(&st, &mut r, &mut scratch)?;
    let r0 = r.amax().max(1e-300);
    let h = 1e-6;
    let max_iterations = 30;
    let mut step_norm = f64::INFINITY;
    for it in 0..max_iterations {
        if r.amax() <= 1e-11 * r0 || step_norm < 1e-13 {
            return Ok(StaticEquilibrium {
                state: st,
                iterations: it,
                residual: r.amax(),
            });
        }
        for (c, &(qi, _)) in elastic.iter().enumerate() {
            let x = st.q[qi];
            st.q[qi] = x + h;
            residual(&st, &mut rp, &mut scratch)?;
            st.q[qi] = x - h;
            residual(&st, &mut rm, &mut scratch)?;
            st.q[qi] = x;
            for row in 0..n {
                jac[(row, c)] = (rp[row] - rm[row]) / (2.0 * h);
            }
        }
        let lu = jac.clone().lu();
        let dx = lu.solve(&r).ok_or(StaticsError::NotConverged {
            iterations: it,
            t_s: st.t,
            residual: r.amax(),
            step: f64::NAN,
        })?;
        // tau = -(stiffness) ...: tau(x + dx) ~ tau + J dx = 0.
        step_norm = dx.amax();
        for (k, &(qi, _)) in elastic.iter().enumerate() {
            st.q[qi] -= dx[k];
        }
        residual(&st, &mut r, &mut scratch)?;
    }
    if r.amax() <= 1e-11 * r0 || step_norm < 1e-13 {
        return Ok(StaticEquilibrium {
            state: st,
            iterations: max_iterations,
            residual: r.amax(),
        });
    }
    Err(StaticsError::NotConverged {
        iterations: max_iterations,
        t_s: st.t,
        residual: r.amax(),
        step: step_norm,
    })
}
