//! The golfer and club as a [`MultibodyDescription`] for the engine (02-golfer.md "Topology",
//! "The torso loop, exactly"), and the joint-torque force element.
//!
//! ## Bodies, joints and frames (world `W`: `+X` to the target, `+Z` up, golfer on `+Y`)
//! | body | parent, joint | joint axis (in the parent frame at the joint) | body frame at zero |
//! |---|---|---|---|
//! | `pelvis` | world, `pelvis_rotation` revolute at `(0, 0, h_p H)` (the hip centre) | `+Z` | world-aligned |
//! | `lumbar` (massless) | pelvis, `lumbar_universal` at the lumbar point `L`, the pelvis length above the hip | first `+X` (horizontal, normal to the spine-tilt plane), second `+Y` | world-aligned |
//! | `torso` | lumbar, `torso_rotation` revolute at `L`, frame turned by `R_x(tilt)` | own `+z` = the torso axis `a_T = (0, -sin tilt, cos tilt)` (towards the ball) | `x = +X`, `z = a_T` |
//! | `shoulder` (massless) | torso, `shoulder_horizontal` at `(d_s, 0, l_T)` (level with the suprasternale, `d_s` = 0.20 m towards the target) | `+z` (parallel to `a_T`) | torso axes |
//! | `upper_arm` | shoulder, `shoulder_vertical` at the shoulder | `+x` (normal to `a_T` and the arm) | arm along `-y`, thumb `+z` |
//! | `forearm` | upper arm, `forearm_rotation` at the elbow `(0, -l_ua, 0)` | `+y` (the arm axis, towards the shoulder) | as the arm |
//! | `hand` | forearm, `wrist_deviation` at the wrist `(0, -l_fa, 0)` | `+x` (normal to the plane of forearm and shaft) | hand along `-y`, thumb `+z` |
//! | `club` | hand, `grip` fixed at `(0, -f l_h, 0)` | | the grip frame `G` ([`super::club`]) |
//!
//! Signs: every joint's positive rotation is its downswing direction. Pelvis and torso about
//! `+Z`/`+a_T` turn the chest (facing `-Y`) towards `+X`. The horizontal shoulder about `+a_T`
//! swings the arm from straight out of the chest (`-y`) towards the target side (`+x`,
//! horizontal abduction). The vertical shoulder about `+x` turns `-y` towards `-z` (down
//! towards the torso axis). Forearm rotation about the proximal arm axis turns the thumb
//! (`+z`) towards `+x`: supination of a left forearm. The wrist about `+x` turns the hand
//! (`-y`) towards `-z`, away from the thumb: ulnar deviation. These are the directions
//! `golfer::passive` assumes (`docs/golfer.md`), so its sign mapping applies unchanged.
//!
//! Zeros: pelvis square; the universal joint and `q_T` zero with the torso axis at its address
//! tilt and the torso square to the pelvis (the X-factor is `q_T`); the arm pointing straight
//! out of the chest, perpendicular to the torso axis and the shoulder line; forearm neutral
//! (thumb along `+a_T` there, palm towards the body's midline); the hand in line with the
//! forearm. With the arm hanging vertically at address, `q_Sv = 90 deg - tilt`.
//!
//! The loop: the torso's suprasternale `(0, 0, l_T)` coincides with its address position in the
//! world (three equations, rank two; the engine's pseudo-inverse handles the redundancy).
//!
//! Segment frames (`golfer::segments`: `z_S` towards the first-named endpoint, `x_S` anterior,
//! `y_S = z_S x x_S`) sit in the body frames with `R_BS = [x_S = -y_B, y_S = x_B, z_S = z_B]` for
//! pelvis and torso (anterior is `-Y` at address) and `R_BS = [x_S = z_B, y_S = x_B, z_S = y_B]` for
//! the arm, forearm and hand (the thumb side is anterior for the neutral hanging arm).

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::club::{attach_club, rigid_club, ClubHandle, RigidClub};
use super::segments::SegmentProperties;
use super::timing::{TIMING_LOWER, TIMING_UPPER};
use super::{Dof, GolferParams, GolferTorques, PassiveJoint, SwitchTimes};
use crate::club::assembly::{ClubAssembly, ShaftModel};
use crate::club::{ClubParams, Clubhead};
use crate::error::{ValidationError, Validator};
use crate::multibody::{
    BodyDescription, ConstraintDescription, FlexibleBodySpec, ForceContext, ForceElement,
    ForceOutput, JointDescription, JointKind, Multibody, MultibodyDescription, MultibodyError,
    Scratch, State, WORLD,
};

/// Errors of building and simulating the golfer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GolferError {
    /// Invalid parameters (field path, value, rule).
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The engine rejected the model or failed in an evaluation.
    #[error(transparent)]
    Multibody(#[from] MultibodyError),
    /// The integrator failed (time and state reached).
    #[error(transparent)]
    Solver(#[from] crate::ode::SolverError),
    /// The address inverse kinematics did not converge.
    #[error("address inverse kinematics did not converge after {iterations} iterations: residuals {residuals:?} (sole height [m], face angle, shaft lean, shaft angle [rad])")]
    Address {
        /// Iterations used.
        iterations: usize,
        /// Residuals reached.
        residuals: [f64; 4],
    },
}

/// Engine indices of one scalar joint coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Coordinate {
    /// Index in `q`.
    pub q: usize,
    /// Index in `v`.
    pub v: usize,
}

/// Engine body indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GolferBodies {
    /// Pelvis.
    pub pelvis: usize,
    /// Massless output body of the universal joint.
    pub lumbar: usize,
    /// Torso.
    pub torso: usize,
    /// Massless body between the two shoulder revolutes.
    pub shoulder: usize,
    /// Upper arm.
    pub upper_arm: usize,
    /// Forearm.
    pub forearm: usize,
    /// Hand.
    pub hand: usize,
}

/// Fixed geometry of the model [m, rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GolferGeometry {
    /// Hip-joint centre on the pelvis axis, world.
    pub hip_W: Vector3<f64>,
    /// Lumbar point `L` (universal joint), world, at address.
    pub lumbar_W: Vector3<f64>,
    /// Suprasternale, world (fixed by the loop).
    pub suprasternale_W: Vector3<f64>,
    /// Unit torso axis `a_T` (lumbar point to suprasternale), world (fixed by the loop).
    pub torso_axis_W: Vector3<f64>,
    /// Spine tilt from the vertical [rad].
    pub spine_tilt_rad: f64,
    /// Pelvis length (hip centre to `L`).
    pub pelvis_length_m: f64,
    /// Torso length (`L` to suprasternale).
    pub torso_length_m: f64,
    /// Shoulder offset from the torso axis.
    pub shoulder_offset_m: f64,
    /// Upper-arm length (shoulder to elbow).
    pub upper_arm_length_m: f64,
    /// Forearm length (elbow to wrist).
    pub forearm_length_m: f64,
    /// Wrist to the grip point along the hand's axis.
    pub wrist_to_grip_m: f64,
    /// Fixed hand-shaft angle (radial deviation of the shaft from the hand axis) [rad].
    pub hand_shaft_angle_rad: f64,
}

/// The compiled golfer-and-club model for one pelvis height. Immutable; share it between
/// swings with different timings (the torques are per-swing force elements).
#[derive(Clone)]
pub struct GolferModel {
    /// The engine model (gravity included; no force elements: add [`GolferJointTorques`] per
    /// swing).
    pub multibody: Multibody,
    /// The description `multibody` was compiled from (a host for attached impacts).
    pub description: MultibodyDescription,
    /// The flexible bodies `multibody` was compiled with (the Ritz shaft; else empty).
    pub flexible: Vec<FlexibleBodySpec>,
    /// `(q, v)` indices of the shaft's elastic coordinates (empty for a rigid club).
    pub elastic: Vec<(usize, usize)>,
    /// The golfer's parameters.
    pub params: GolferParams,
    /// Pelvis height / body height.
    pub h_p: f64,
    /// The compiled clubhead.
    pub head: Clubhead,
    /// The rigid club's mass properties.
    pub club: RigidClub,
    /// Where the club sits in the engine.
    pub club_handle: ClubHandle,
    /// Body indices.
    pub bodies: GolferBodies,
    /// The six actuated coordinates, `[dof.index()]`.
    pub dofs: [Coordinate; 6],
    /// The universal joint's two coordinates.
    pub universal: [Coordinate; 2],
    /// Fixed geometry.
    pub geometry: GolferGeometry,
    /// The shaft's stiffest elastic rate [1/s]
    /// ([`ClubAssembly::stiffest_elastic_rate_per_s`]; 0 for a rigid club): decides the
    /// swing's integrator.
    pub stiffest_elastic_rate_per_s: f64,
    /// The shaft's flexible length, clamp to hosel entry ([`ClubAssembly::flexible_length_m`];
    /// 0 for a rigid club) [m].
    pub flexible_length_m: f64,
}

impl std::fmt::Debug for GolferModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GolferModel")
            .field("multibody", &self.multibody)
            .field("h_p", &self.h_p)
            .field("flexible_bodies", &self.flexible.len())
            .field("elastic", &self.elastic)
            .field("club_handle", &self.club_handle)
            .field("bodies", &self.bodies)
            .finish()
    }
}

/// The joint names of the six actuated degrees of freedom, `[dof.index()]`.
pub const DOF_JOINTS: [&str; 6] = [
    "pelvis_rotation",
    "torso_rotation",
    "shoulder_horizontal",
    "shoulder_vertical",
    "forearm_rotation",
    "wrist_deviation",
];

fn inertia_array(i: &Matrix3<f64>) -> [[f64; 3]; 3] {
    let s = 0.5 * (i + i.transpose());
    [
        [s[(0, 0)], s[(0, 1)], s[(0, 2)]],
        [s[(1, 0)], s[(1, 1)], s[(1, 2)]],
        [s[(2, 0)], s[(2, 1)], s[(2, 2)]],
    ]
}

fn body(
    name: &str,
    parent: &str,
    joint: JointDescription,
    seg: Option<(&SegmentProperties, Vector3<f64>, Matrix3<f64>)>,
) -> BodyDescription {
    match seg {
        Some((s, p_BS, R_BS)) => {
            let (com, inertia) = s.in_frame(&p_BS, &R_BS);
            BodyDescription::new(
                name,
                parent,
                joint,
                s.mass_kg,
                [com.x, com.y, com.z],
                inertia_array(&inertia),
            )
        }
        None => BodyDescription::new(name, parent, joint, 0.0, [0.0; 3], [[0.0; 3]; 3]),
    }
}

fn revolute(name: &str, axis: [f64; 3], at: Vector3<f64>) -> JointDescription {
    JointDescription::new(name, JointKind::Revolute { axis }, [at.x, at.y, at.z])
}

impl GolferModel {
    /// Validates the golfer (path `golfer`), the club (`club`) and `h_p`
    /// (`swing.timings.h_p`, within its bounds) and builds the model.
    pub fn new(params: &GolferParams, club: &ClubParams, h_p: f64) -> Result<Self, GolferError> {
        Self::with_shaft(params, club, h_p, None)
    }

    /// [`GolferModel::new`] with the club of `club::assembly` (`Some(model)`: rigid, the Ritz
    /// beam or the segment chain, [`GolferModel::flexible`] and [`GolferModel::elastic`] then
    /// name the shaft's flexible bodies and elastic coordinates), or the one-body rigid club
    /// (`None`).
    pub fn with_shaft(
        params: &GolferParams,
        club: &ClubParams,
        h_p: f64,
        shaft_model: Option<ShaftModel>,
    ) -> Result<Self, GolferError> {
        let mut v = Validator::new();
        params.validate("golfer", &mut v);
        club.validate("club", &mut v);
        v.within("swing.timings.h_p", h_p, TIMING_LOWER[1], TIMING_UPPER[1]);
        v.finish()?;
        let head = Clubhead::new(&club.head, "club.head")?;
        let shaft = club.shaft.compile()?;
        let rigid = rigid_club(&head, &shaft, params.grip.point_from_butt_m);
        let assembly = match shaft_model {
            Some(m) => Some(ClubAssembly::new(
                &head,
                &shaft,
                params.grip.point_from_butt_m,
                m,
            )?),
            None => None,
        };
        Self::build(params, head, rigid, assembly.as_ref(), h_p)
    }

    fn build(
        params: &GolferParams,
        head: Clubhead,
        rigid: RigidClub,
        assembly: Option<&ClubAssembly>,
        h_p: f64,
    ) -> Result<Self, GolferError> {
        let seg = params.segments();
        let tilt = params.spine_tilt_deg.to_radians();
        let l_p = seg.pelvis.length_m;
        let l_t = seg.torso.length_m;
        let d_s = params.shoulder_offset_m;
        let l_ua = seg.upper_arm.length_m;
        let l_fa = seg.forearm.length_m;
        let wrist_to_grip = params.grip.point_on_hand_fraction * seg.hand.length_m;
        let alpha = params.grip.hand_shaft_angle_deg.to_radians();

        let hip = Vector3::new(0.0, 0.0, h_p * params.height_m);
        let trunk_frame = Matrix3::from_columns(&[-Vector3::y(), Vector3::x(), Vector3::z()]);
        let limb_frame = Matrix3::from_columns(&[Vector3::z(), Vector3::x(), Vector3::y()]);
        let tilt_rot = Rotation3::from_axis_angle(&Vector3::x_axis(), tilt);
        let tq = nalgebra::UnitQuaternion::from_rotation_matrix(&tilt_rot);

        let mut bodies = vec![
            body(
                "pelvis",
                WORLD,
                revolute("pelvis_rotation", [0.0, 0.0, 1.0], hip),
                Some((&seg.pelvis, Vector3::new(0.0, 0.0, l_p), trunk_frame)),
            ),
            body(
                "lumbar",
                "pelvis",
                JointDescription::new(
                    "lumbar_universal",
                    JointKind::Universal {
                        first_axis: [1.0, 0.0, 0.0],
                        second_axis: [0.0, 1.0, 0.0],
                    },
                    [0.0, 0.0, l_p],
                ),
                None,
            ),
            body(
                "torso",
                "lumbar",
                JointDescription {
                    name: "torso_rotation".into(),
                    kind: JointKind::Revolute {
                        axis: [0.0, 0.0, 1.0],
                    },
                    position_m: [0.0; 3],
                    orientation_wxyz: [tq.w, tq.i, tq.j, tq.k],
                },
                Some((&seg.torso, Vector3::new(0.0, 0.0, l_t), trunk_frame)),
            ),
            body(
                "shoulder",
                "torso",
                revolute(
                    "shoulder_horizontal",
                    [0.0, 0.0, 1.0],
                    Vector3::new(d_s, 0.0, l_t),
                ),
                None,
            ),
            body(
                "upper_arm",
                "shoulder",
                revolute("shoulder_vertical", [1.0, 0.0, 0.0], Vector3::zeros()),
                Some((&seg.upper_arm, Vector3::zeros(), limb_frame)),
            ),
            body(
                "forearm",
                "upper_arm",
                revolute(
                    "forearm_rotation",
                    [0.0, 1.0, 0.0],
                    Vector3::new(0.0, -l_ua, 0.0),
                ),
                Some((&seg.forearm, Vector3::zeros(), limb_frame)),
            ),
            body(
                "hand",
                "forearm",
                revolute(
                    "wrist_deviation",
                    [1.0, 0.0, 0.0],
                    Vector3::new(0.0, -l_fa, 0.0),
                ),
                Some((&seg.hand, Vector3::zeros(), limb_frame)),
            ),
        ];
        // The grip frame in the hand: origin at the grip point on the hand's axis; the shaft
        // (grip towards head) is the hand axis `-y` turned by the hand-shaft angle towards the
        // thumb (`+z`, radial deviation): `u = (0, -cos a, sin a)`, `z_G = -u`, `x_G = x_hand`.
        let z_G = Vector3::new(0.0, alpha.cos(), -alpha.sin());
        let x_G = Vector3::x();
        let R_hand_G = Matrix3::from_columns(&[x_G, z_G.cross(&x_G), z_G]);
        let first = bodies.len();
        let p_hand_grip = Vector3::new(0.0, -wrist_to_grip, 0.0);
        let mut club_elements = Vec::new();
        let mut flexible = Vec::new();
        let mut attached = None;
        let club_handle = match assembly {
            None => {
                let (club_bodies, handle) =
                    attach_club(&rigid, "hand", &p_hand_grip, &R_hand_G, first);
                bodies.extend(club_bodies);
                handle
            }
            Some(a) => {
                let c = a.attach(
                    "hand",
                    "grip",
                    JointKind::Fixed,
                    &p_hand_grip,
                    &R_hand_G,
                    first,
                );
                bodies.extend(c.bodies.iter().cloned());
                club_elements.extend(c.force_elements.iter().cloned());
                flexible = c.flexible.clone();
                let handle = c.handle;
                attached = Some(c);
                handle
            }
        };

        let lumbar_W = hip + Vector3::new(0.0, 0.0, l_p);
        let torso_axis_W = tilt_rot * Vector3::z();
        let suprasternale_W = lumbar_W + l_t * torso_axis_W;
        let description = MultibodyDescription {
            bodies,
            constraints: vec![ConstraintDescription::PointCoincident {
                name: "suprasternale_fixed".into(),
                body_a: "torso".into(),
                point_a_m: [0.0, 0.0, l_t],
                body_b: WORLD.into(),
                point_b_m: [suprasternale_W.x, suprasternale_W.y, suprasternale_W.z],
            }],
            force_elements: club_elements,
            ..Default::default()
        };
        let multibody = Multibody::with_flexible_bodies(&description, &flexible)?;
        let elastic = match &attached {
            Some(c) => c.elastic_indices(&multibody)?,
            None => Vec::new(),
        };
        let coordinate = |joint: &str, k: usize| -> Result<Coordinate, MultibodyError> {
            let (q, v) = multibody.joint_coordinate(joint, k)?;
            Ok(Coordinate { q, v })
        };
        let mut dofs = [Coordinate { q: 0, v: 0 }; 6];
        for (d, name) in dofs.iter_mut().zip(DOF_JOINTS) {
            *d = coordinate(name, 0)?;
        }
        let universal = [
            coordinate("lumbar_universal", 0)?,
            coordinate("lumbar_universal", 1)?,
        ];
        let index = |name: &str| {
            multibody
                .body_index(name)
                .ok_or_else(|| MultibodyError::invalid("bodies", name, "missing body"))
        };
        let bodies = GolferBodies {
            pelvis: index("pelvis")?,
            lumbar: index("lumbar")?,
            torso: index("torso")?,
            shoulder: index("shoulder")?,
            upper_arm: index("upper_arm")?,
            forearm: index("forearm")?,
            hand: index("hand")?,
        };
        Ok(Self {
            multibody,
            description,
            flexible,
            elastic,
            params: params.clone(),
            h_p,
            head,
            club: rigid,
            club_handle,
            bodies,
            dofs,
            universal,
            stiffest_elastic_rate_per_s: assembly
                .map_or(0.0, ClubAssembly::stiffest_elastic_rate_per_s),
            flexible_length_m: assembly.map_or(0.0, ClubAssembly::flexible_length_m),
            geometry: GolferGeometry {
                hip_W: hip,
                lumbar_W,
                suprasternale_W,
                torso_axis_W,
                spine_tilt_rad: tilt,
                pelvis_length_m: l_p,
                torso_length_m: l_t,
                shoulder_offset_m: d_s,
                upper_arm_length_m: l_ua,
                forearm_length_m: l_fa,
                wrist_to_grip_m: wrist_to_grip,
                hand_shaft_angle_rad: alpha,
            },
        })
    }

    /// Total mass of the golfer's segments in the engine model (the club excluded) [kg].
    pub fn segment_mass_kg(&self) -> f64 {
        let club = [self.club_handle.grip_body, self.club_handle.head_body];
        self.multibody
            .bodies()
            .iter()
            .enumerate()
            .filter(|(i, _)| !club.contains(i))
            .map(|(_, b)| b.mass_kg)
            .sum()
    }

    /// Joint angles of the six degrees of freedom at `q` [rad].
    pub fn dof_angles(&self, q: &[f64]) -> [f64; 6] {
        self.dofs.map(|c| q[c.q])
    }

    /// Joint velocities of the six degrees of freedom at `v` [rad/s].
    pub fn dof_velocities(&self, v: &[f64]) -> [f64; 6] {
        self.dofs.map(|c| v[c.v])
    }

    /// Club and body kinematics at `state` (computes `scratch.kinematics`).
    pub fn club_kinematics(&self, state: &State, scratch: &mut Scratch) -> ClubKinematics {
        self.multibody.kinematics(state, scratch);
        self.club_kinematics_from(scratch)
    }

    /// [`GolferModel::club_kinematics`] from kinematics already in `scratch`.
    pub fn club_kinematics_from(&self, scratch: &Scratch) -> ClubKinematics {
        let k = &scratch.kinematics;
        let h = &self.club_handle;
        let gb = Some(h.grip_body);
        let hb = Some(h.head_body);
        let R_WH = k.body_rotation(hb) * h.R_BH;
        let p_WG = k.point_position(hb, &h.points.head_cg);
        let c = &self.club.points;
        let carried_cg_B = h.p_B_grip + h.R_BG * (c.head_cg - c.grip);
        ClubKinematics {
            R_WG: k.body_rotation(gb) * h.R_BG,
            grip_W: k.point_position(gb, &h.p_B_grip),
            butt_W: k.point_position(gb, &h.points.butt),
            R_WH,
            face_centre_W: k.point_position(hb, &h.points.face_centre),
            head_cg_W: p_WG,
            head_cg_velocity_W: k.point_velocity(hb, &h.points.head_cg),
            carried_head_cg_velocity_W: k.point_velocity(gb, &carried_cg_B),
            hosel_W: k.point_position(hb, &h.points.hosel),
            club_angular_velocity_W: k.body_angular_velocity(gb),
            lowest_sole_W: self
                .head
                .lowest_sole_point_W(&p_WG, &Rotation3::from_matrix_unchecked(R_WH)),
        }
    }

    /// World positions of the stick figure's joints at the kinematics in `scratch`.
    pub fn skeleton_from(&self, scratch: &Scratch) -> Skeleton {
        let k = &scratch.kinematics;
        let b = &self.bodies;
        let g = &self.geometry;
        let half_pelvis = 0.5 * g.shoulder_offset_m;
        let c = self.club_kinematics_from(scratch);
        Skeleton {
            hip: g.hip_W,
            pelvis_lead: k.point_position(
                Some(b.pelvis),
                &Vector3::new(half_pelvis, 0.0, g.pelvis_length_m),
            ),
            pelvis_trail: k.point_position(
                Some(b.pelvis),
                &Vector3::new(-half_pelvis, 0.0, g.pelvis_length_m),
            ),
            lumbar: k.point_position(Some(b.torso), &Vector3::zeros()),
            suprasternale: k
                .point_position(Some(b.torso), &Vector3::new(0.0, 0.0, g.torso_length_m)),
            lead_shoulder: k.point_position(Some(b.upper_arm), &Vector3::zeros()),
            trail_shoulder: k.point_position(
                Some(b.torso),
                &Vector3::new(-g.shoulder_offset_m, 0.0, g.torso_length_m),
            ),
            elbow: k.point_position(Some(b.forearm), &Vector3::zeros()),
            wrist: k.point_position(Some(b.hand), &Vector3::zeros()),
            grip: c.grip_W,
            butt: c.butt_W,
            hosel: c.hosel_W,
            head_cg: c.head_cg_W,
            face_centre: c.face_centre_W,
        }
    }
}

/// The club's pose and motion in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClubKinematics {
    /// Grip frame orientation.
    pub R_WG: Matrix3<f64>,
    /// Grip point [m].
    pub grip_W: Vector3<f64>,
    /// Butt [m].
    pub butt_W: Vector3<f64>,
    /// Head frame orientation.
    pub R_WH: Matrix3<f64>,
    /// Face centre CF [m].
    pub face_centre_W: Vector3<f64>,
    /// Head CG [m].
    pub head_cg_W: Vector3<f64>,
    /// Head CG velocity [m/s].
    pub head_cg_velocity_W: Vector3<f64>,
    /// Velocity of the point where the head CG would be on the undeflected club carried by
    /// the grip [m/s] (= `head_cg_velocity_W` for the rigid club): the swing arc without the
    /// shaft's vibration.
    pub carried_head_cg_velocity_W: Vector3<f64>,
    /// Hosel point [m].
    pub hosel_W: Vector3<f64>,
    /// Angular velocity of the grip body [rad/s].
    pub club_angular_velocity_W: Vector3<f64>,
    /// Lowest point of the sole [m].
    pub lowest_sole_W: Vector3<f64>,
}

impl ClubKinematics {
    /// Unit shaft direction from the hosel towards the grip (`z_G`).
    pub fn shaft_direction_W(&self) -> Vector3<f64> {
        self.R_WG.column(2).into_owned()
    }

    /// Face angle (01-conventions.md: `X_C` about `-Z` from `X`, positive open) [rad].
    pub fn face_angle_rad(&self, head: &Clubhead) -> f64 {
        let x_c = self.R_WH * (head.R_HC * Vector3::x());
        (-x_c.y).atan2(x_c.x)
    }
}

/// Joint positions of the stick figure [m, world].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Skeleton {
    /// Hip centre.
    pub hip: Vector3<f64>,
    /// A point on the pelvis's lead side at the lumbar height (shows the pelvis turn).
    pub pelvis_lead: Vector3<f64>,
    /// Trail side of the pelvis.
    pub pelvis_trail: Vector3<f64>,
    /// Lumbar point.
    pub lumbar: Vector3<f64>,
    /// Suprasternale.
    pub suprasternale: Vector3<f64>,
    /// Lead shoulder joint.
    pub lead_shoulder: Vector3<f64>,
    /// Mirror point of the lead shoulder (shows the torso turn; no trail arm is modelled).
    pub trail_shoulder: Vector3<f64>,
    /// Elbow.
    pub elbow: Vector3<f64>,
    /// Wrist.
    pub wrist: Vector3<f64>,
    /// Grip point.
    pub grip: Vector3<f64>,
    /// Butt.
    pub butt: Vector3<f64>,
    /// Hosel.
    pub hosel: Vector3<f64>,
    /// Head CG.
    pub head_cg: Vector3<f64>,
    /// Face centre.
    pub face_centre: Vector3<f64>,
}

/// Potential of a passive joint's elastic torque, `V(q) = -int T_elastic dq`, zero-free
/// constant: `k1/k2 exp(-k2 (x - q1)) + k3/k4 exp(-k4 (q2 - x))`, `x = s (q - n)` (a zero rate
/// `k` makes its term linear).
pub fn passive_potential_j(p: &PassiveJoint, q_rad: f64) -> f64 {
    let c = &p.curve;
    let x = p.table_angle_rad(q_rad);
    let a = if c.k2_per_rad > 0.0 {
        c.k1_nm / c.k2_per_rad * (-c.k2_per_rad * (x - c.q1_rad)).exp()
    } else {
        -c.k1_nm * x
    };
    let b = if c.k4_per_rad > 0.0 {
        c.k3_nm / c.k4_per_rad * (-c.k4_per_rad * (c.q2_rad - x)).exp()
    } else {
        c.k3_nm * x
    };
    a + b
}

/// The six joint torques (generators + passive) as one force element, with the passive
/// elastic potential for energy balances. Evaluates [`GolferTorques::joint_torque_nm`], the
/// same law as [`GolferTorques::joint_torque_law`], to the last bit, but computes each
/// distinct activation once per evaluation: generators that switch together with the same
/// time constants (the torso and the two shoulder components, by the "TS" assumption of
/// 02-golfer.md) share it. Allocation-free.
#[derive(Clone, Copy, Debug)]
pub struct GolferJointTorques {
    torques: GolferTorques,
    dofs: [Coordinate; 6],
    /// `[dof][phase]` -> the `(dof, phase)` of the first generator (in `Dof::ALL`, backswing
    /// first) with the same activation at every instant.
    activation_source: [[(usize, usize); 2]; 6],
}

impl GolferJointTorques {
    /// For `model` with `torques`.
    pub fn new(model: &GolferModel, torques: GolferTorques) -> Self {
        let g = &torques.generators.generators;
        let mut activation_source = [[(0, 0); 2]; 6];
        for d in 0..6 {
            for p in 0..2 {
                activation_source[d][p] = (0..=d)
                    .flat_map(|e| (0..2).map(move |q| (e, q)))
                    .find(|&(e, q)| g[e][q].shares_activation_with(&g[d][p]))
                    .expect("a generator shares its own activation");
            }
        }
        Self {
            torques,
            dofs: model.dofs,
            activation_source,
        }
    }

    /// The torques.
    pub fn torques(&self) -> &GolferTorques {
        &self.torques
    }
}

impl ForceElement for GolferJointTorques {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let g = &self.torques.generators.generators;
        let mut activation = [[0.0; 2]; 6];
        for d in 0..6 {
            for p in 0..2 {
                let (e, q) = self.activation_source[d][p];
                activation[d][p] = if (e, q) == (d, p) {
                    g[d][p].activation(c.t)
                } else {
                    activation[e][q]
                };
            }
        }
        for dof in Dof::ALL {
            let d = dof.index();
            let k = self.dofs[d];
            let (q, dq) = (c.q[k.q], c.v[k.v]);
            let active = g[d][0].torque_at_activation_nm(activation[d][0], dq)
                + g[d][1].torque_at_activation_nm(activation[d][1], dq);
            let tau = active + self.torques.passive_torque_nm(dof, q, dq);
            out.add_generalized(k.v, tau);
        }
    }
    fn potential_energy(&self, c: &ForceContext) -> f64 {
        Dof::ALL
            .iter()
            .map(|d| {
                passive_potential_j(
                    &self.torques.passive[d.index()],
                    c.q[self.dofs[d.index()].q],
                )
            })
            .sum()
    }
}

/// `torques` with every generator switched off (never on).
pub fn without_generators(mut torques: GolferTorques) -> GolferTorques {
    for pair in torques.generators.generators.iter_mut() {
        for g in pair.iter_mut() {
            g.switch = SwitchTimes::NEVER;
        }
    }
    torques
}

/// `torques` without joint damping.
pub fn without_damping(mut torques: GolferTorques) -> GolferTorques {
    for p in torques.passive.iter_mut() {
        p.damping_nms_per_rad = 0.0;
    }
    torques
}
