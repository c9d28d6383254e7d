//! The full-club impact from a clubhead delivery alone (04-impact.md, "Club boundary
//! conditions during contact", "Full club"): the head on its flexible shaft, the grip free or
//! loaded by a prescribed force and torque, no golfer.
//!
//! Initialisation (the spec's defaults, no measured shaft deflections): the head's pose and
//! twist from the delivery; an **unbent** shaft along the head's shaft axis; every point of
//! the club moving with the head's rigid-body twist (so the grip's orientation and angular
//! velocity are the head's, its position and velocity follow from the unbent shaft); elastic
//! rates zero. The grip is a free joint; by default it is loaded through the contact by a
//! constant force along the shaft axis towards the butt (the centripetal pull), no torque,
//! held in the grip frame.
//!
//! The default pull is an estimate, not a measurement: the club taken as swinging about a
//! fixed swing centre `swing_centre_to_grip_m` beyond the grip on the shaft's line (the lead
//! shoulder, about an arm's length), at the rate that gives the head's CG its delivered
//! speed: `F = w^2 * sum(m_i r_i)`, `w = v_head / r_head`, with `r` measured from the swing
//! centre. For the default club at 50.5 m/s that is about 380 N (docs/impact.md).

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

use std::sync::Arc;

use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::attached::{AttachedImpact, AttachedImpactOutcome, FaceLocation};
use super::delivery::Delivery;
use super::freebody::{ImpactError, ImpactParams, ImpactRecording};
use crate::ball::BallParams;
use crate::club::assembly::{AttachedClub, ClubAssembly, ShaftModel};
use crate::club::{ClubParams, Clubhead};
use crate::error::{ValidationError, Validator};
use crate::multibody::{
    ForceContext, ForceElement, ForceOutput, JointKind, MultibodyDescription, State,
};
use crate::shaft::chain::ChainJoints;
use crate::shaft::ritz::ShapeBasis;
use crate::shaft::RitzCounts;

/// The shaft's discretisation in a full-club impact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FullClubShaft {
    /// The Ritz beam with `ritz_coordinates` (scaled-Legendre shapes).
    #[default]
    Ritz,
    /// The segment chain with `chain_segments` spans (bending and torsion joints).
    Chain,
    /// A rigid shaft.
    Rigid,
}

/// The grip's boundary condition through the contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripCondition {
    /// Loaded by a constant force along the shaft axis (the centripetal pull).
    #[default]
    Loaded,
    /// Free (a "free club": no grip force at all).
    Free,
}

/// Options of the full-club impact (`impact.full_club`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FullClubParams {
    /// The shaft's discretisation. Default `ritz`.
    pub shaft: FullClubShaft,
    /// Ritz coordinates per direction for the full-club impact (scaled-Legendre shapes).
    /// Default `u0666`: the launch conditions converge to within the 04-impact.md criterion
    /// (0.01 km/h, 1 rpm) from u0666 on (u0666 vs u0888: 1e-4 km/h, 0.01 rpm), while the
    /// swing's default u0333 is 0.43 km/h and 23 rpm off (docs/impact.md).
    pub ritz_coordinates: RitzCounts,
    /// Spans of the segment chain (with `shaft = "chain"`). Default 20.
    pub chain_segments: usize,
    /// The grip's boundary condition. Default `loaded`.
    pub grip: GripCondition,
    /// Grip point below the butt [m] (the beam's clamp). Default 0.050, the golfer's lead-hand
    /// grip point (03-club.md).
    pub grip_from_butt_m: f64,
    /// The pull along the shaft axis with `grip = "loaded"` [N], towards the butt, at most
    /// [`MAX_GRIP_FORCE_N`]. Default negative: estimated from the delivery (module
    /// documentation).
    pub grip_force_n: f64,
    /// Distance from the grip to the swing centre for the estimated pull [m]. Default 0.60:
    /// about a lead arm's length (an estimate; no source).
    pub swing_centre_to_grip_m: f64,
}

impl Default for FullClubParams {
    fn default() -> Self {
        Self {
            shaft: FullClubShaft::Ritz,
            ritz_coordinates: RitzCounts::uniform(6),
            chain_segments: 20,
            grip: GripCondition::Loaded,
            grip_from_butt_m: 0.050,
            grip_force_n: -1.0,
            swing_centre_to_grip_m: 0.60,
        }
    }
}

impl FullClubParams {
    /// Checks the options; `path` names them (`impact.full_club`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        self.ritz_coordinates
            .validate(&format!("{path}.ritz_coordinates"), v);
        let max = crate::club::assembly::MAX_CHAIN_SEGMENTS;
        if !(1..=max).contains(&self.chain_segments) {
            v.push(
                format!("{path}.chain_segments"),
                self.chain_segments,
                format!("must be within [1, {max}]"),
            );
        }
        v.within(
            &format!("{path}.grip_from_butt_m"),
            self.grip_from_butt_m,
            0.0,
            0.5,
        );
        let f = self.grip_force_n;
        v.satisfies(
            &format!("{path}.grip_force_n"),
            f,
            f <= MAX_GRIP_FORCE_N,
            format!(
                "must be at most {MAX_GRIP_FORCE_N} N (negative: estimated from the delivery, \
                 386.5 N at 50.5 m/s and about 740 N at 70 m/s)"
            ),
        );
        v.within(
            &format!("{path}.swing_centre_to_grip_m"),
            self.swing_centre_to_grip_m,
            0.0,
            5.0,
        );
    }
}

/// A constant force and moment on a body, given in the body's frame, the force acting at a
/// point of the body: a follower load (the grip load through the contact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFixedLoad {
    /// The body.
    pub body: usize,
    /// Point of application in the body's frame [m].
    pub point_B: Vector3<f64>,
    /// Force, body axes [N].
    pub force_B: Vector3<f64>,
    /// Moment, body axes [N m].
    pub torque_B: Vector3<f64>,
}

impl ForceElement for BodyFixedLoad {
    fn apply(&self, c: &ForceContext, out: &mut ForceOutput) {
        let R = c.body_rotation(Some(self.body));
        let p = c.point_position(Some(self.body), &self.point_B);
        out.add_point_force(Some(self.body), &p, &(R * self.force_B));
        out.add_moment(Some(self.body), &(R * self.torque_B));
    }
}

/// The compiled full-club impact. Immutable; share one between threads.
#[derive(Clone)]
pub struct FullClubImpact {
    assembly: ClubAssembly,
    club: AttachedClub,
    impact: AttachedImpact,
    params: FullClubParams,
    tee_height_m: f64,
}

/// The largest grip pull accepted [N]: about seven times the pull this module estimates for
/// a 70 m/s delivery (the centripetal pull grows with the square of the club speed).
pub const MAX_GRIP_FORCE_N: f64 = 5000.0;

/// A full-club impact's outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct FullClubOutcome {
    /// The impact and hosel outputs.
    pub attached: AttachedImpactOutcome,
    /// The grip pull applied through the contact [N] (0 for a free grip).
    pub grip_force_n: f64,
}

impl FullClubImpact {
    /// Validates and compiles: the club of `club` (head, shaft), the ball, the impact section
    /// (contact, solver, `full_club` options), gravity `gravity_mps2` along `-Z`.
    pub fn new(
        club: &ClubParams,
        ball: &BallParams,
        impact: &ImpactParams,
        gravity_mps2: f64,
    ) -> Result<Self, ImpactError> {
        let mut v = Validator::new();
        club.validate("club", &mut v);
        ball.validate("ball", &mut v);
        impact.validate("impact", &mut v);
        v.finite("environment.gravity_mps2", gravity_mps2);
        v.finish()?;
        let p = &impact.full_club;
        let head = Clubhead::new(&club.head, "club.head")?;
        let shaft = club.shaft.compile()?;
        let model = match p.shaft {
            FullClubShaft::Ritz => ShaftModel::Ritz {
                counts: p.ritz_coordinates,
                basis: ShapeBasis::ScaledLegendre,
            },
            FullClubShaft::Chain => ShaftModel::Chain {
                segments: p.chain_segments,
                joints: ChainJoints::BendingTorsion,
            },
            FullClubShaft::Rigid => ShaftModel::Rigid,
        };
        let assembly = ClubAssembly::new(&head, &shaft, p.grip_from_butt_m, model)?;
        Self::from_assembly(assembly, ball, impact, gravity_mps2)
    }

    /// The full-club impact of an assembled club (any shaft model).
    pub fn from_assembly(
        assembly: ClubAssembly,
        ball: &BallParams,
        impact: &ImpactParams,
        gravity_mps2: f64,
    ) -> Result<Self, ImpactError> {
        let (host, club) = assembly.alone(
            JointKind::Free,
            &Vector3::zeros(),
            &Matrix3::identity(),
            [0.0, 0.0, -gravity_mps2],
        );
        let attached = AttachedImpact::new(
            &host,
            &club.flexible,
            &club.handle,
            assembly.head(),
            ball,
            &impact.contact,
            &impact.solver,
        )?;
        Ok(Self {
            assembly,
            club,
            impact: attached,
            params: impact.full_club.clone(),
            tee_height_m: impact.ball_position.tee_height_mm * 1e-3,
        })
    }

    /// The assembled club.
    pub fn assembly(&self) -> &ClubAssembly {
        &self.assembly
    }
    /// The club's pieces in the host (handle, names, elastic coordinates).
    pub fn club(&self) -> &AttachedClub {
        &self.club
    }
    /// The generic impact (host: the club alone on a free grip joint).
    pub fn attached(&self) -> &AttachedImpact {
        &self.impact
    }
    /// The options.
    pub fn params(&self) -> &FullClubParams {
        &self.params
    }
    /// A copy with other solver options.
    pub fn with_solver(&self, solver: super::ImpactSolverParams) -> Self {
        Self {
            impact: self.impact.with_solver(solver),
            ..self.clone()
        }
    }
    /// A copy with other options of the grip (the shaft model stays).
    pub fn with_grip(&self, grip: GripCondition, grip_force_n: f64) -> Self {
        let mut c = self.clone();
        c.params.grip = grip;
        c.params.grip_force_n = grip_force_n;
        c
    }

    /// The ball's centre at rest before the strike: on the tee at the world origin.
    pub fn rest_position(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.tee_height_m + self.impact.ball().radius_m)
    }

    /// The host state at first contact (module documentation): head from the delivery, the
    /// shaft unbent, the whole club on the head's rigid twist.
    pub fn host_state(&self, delivery: &Delivery) -> State {
        let head = self.assembly.head();
        let start = delivery.to_state(head, self.impact.ball().radius_m, &self.rest_position());
        let hs = start.head;
        let r = self.assembly.rigid();
        let R_WG = hs.R_WH.matrix() * r.R_GH.transpose();
        let p_W_grip = hs.p_WG - R_WG * r.points.head_cg;
        let v_grip = hs.v_WG + hs.w_WH.cross(&(p_W_grip - hs.p_WG));
        let mb = self.impact.multibody();
        let (nq, nv) = (self.impact.host_nq(), self.impact.host_nv());
        let mut q = DVector::zeros(nq);
        let mut v = DVector::zeros(nv);
        // The free grip joint is the first body's: q = (p, quaternion), v = (w, v) in G.
        let g = &mb.bodies()[self.club.handle.grip_body];
        let quat =
            UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(R_WG));
        q.as_mut_slice()[g.q_offset..g.q_offset + 3].copy_from_slice(p_W_grip.as_slice());
        q.as_mut_slice()[g.q_offset + 3..g.q_offset + 7]
            .copy_from_slice(&[quat.w, quat.i, quat.j, quat.k]);
        let w_G = R_WG.transpose() * hs.w_WH;
        let v_G = R_WG.transpose() * v_grip;
        v.as_mut_slice()[g.v_offset..g.v_offset + 3].copy_from_slice(w_G.as_slice());
        v.as_mut_slice()[g.v_offset + 3..g.v_offset + 6].copy_from_slice(v_G.as_slice());
        State { t: 0.0, q, v }
    }

    /// The grip pull for a delivery [N]: the given one, or the estimate (module
    /// documentation); 0 for a free grip.
    pub fn grip_force_n(&self, delivery: &Delivery) -> f64 {
        if self.params.grip == GripCondition::Free {
            return 0.0;
        }
        if self.params.grip_force_n >= 0.0 {
            return self.params.grip_force_n;
        }
        // Distances from the swing centre, on the shaft's line: the grip point is at
        // `d`, a point at z_G (towards the butt) at `d - z_G`.
        let r = self.assembly.rigid();
        let d = self.params.swing_centre_to_grip_m;
        let r_head = d - r.points.head_cg.z;
        let w = delivery.club_speed_mps / r_head;
        w * w * r.mass_kg * (d - r.com_G.z)
    }

    /// Checks a delivery for this head; `path` names it in messages.
    pub fn validate_delivery(
        &self,
        delivery: &Delivery,
        path: &str,
    ) -> Result<(), ValidationError> {
        let mut v = Validator::new();
        delivery.validate(path, self.assembly.head(), &mut v);
        v.finish()
    }

    /// Simulates the impact of `delivery` (validated here; `path` names it in messages).
    pub fn simulate(
        &self,
        delivery: &Delivery,
        path: &str,
        recording: ImpactRecording,
    ) -> Result<FullClubOutcome, ImpactError> {
        self.validate_delivery(delivery, path)?;
        let host = self.host_state(delivery);
        let force = self.grip_force_n(delivery);
        let mut elements: Vec<Arc<dyn ForceElement>> = Vec::new();
        if force != 0.0 {
            elements.push(Arc::new(BodyFixedLoad {
                body: self.club.handle.grip_body,
                point_B: self.club.handle.p_B_grip,
                force_B: self.club.handle.R_BG * Vector3::new(0.0, 0.0, force),
                torque_B: Vector3::zeros(),
            }));
        }
        let location = FaceLocation {
            heel_toe_m: delivery.impact_heel_toe_mm * 1e-3,
            vertical_m: delivery.impact_vertical_mm * 1e-3,
        };
        let mut attached = self
            .impact
            .simulate_from(&host, &elements, location, recording)?;
        attached.outcome.smash_factor =
            attached.outcome.launch.ball_speed_mps / delivery.club_speed_mps;
        Ok(FullClubOutcome {
            attached,
            grip_force_n: force,
        })
    }

    /// The host description and the club (for export or other hosts).
    pub fn host(&self) -> (MultibodyDescription, AttachedClub) {
        self.assembly.alone(
            JointKind::Free,
            &Vector3::zeros(),
            &Matrix3::identity(),
            self.impact.multibody().gravity().into(),
        )
    }
}

/// Columns of the hosel reaction CSV.
pub const HOSEL_COLUMNS: [&str; 7] = [
    "t_s",
    "force_x_n",
    "force_y_n",
    "force_z_n",
    "torque_x_nm",
    "torque_y_nm",
    "torque_z_nm",
];

/// Writes the hosel reaction history (the shaft's force on the head and its moment about the
/// hosel point `K`, world components) as CSV.
pub fn write_hosel_csv<W: std::io::Write>(
    out: W,
    history: &[super::attached::HoselSample],
) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(HOSEL_COLUMNS)?;
    for s in history {
        let mut row = vec![format!("{:.9e}", s.t_s)];
        row.extend(s.force_n.iter().map(|f| format!("{f:.6}")));
        row.extend(s.torque_nm.iter().map(|m| format!("{m:.6}")));
        w.write_record(row)?;
    }
    w.flush()?;
    Ok(())
}

/// The hosel reaction force and torque against time (two panels, world components).
pub fn hosel_figure(title: &str, history: &[super::attached::HoselSample]) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series, SeriesStyle, XyPanel};
    let styles = [SeriesStyle::Line, SeriesStyle::Dashed, SeriesStyle::Line];
    let panel =
        |name: &str, unit: &str, pick: &dyn Fn(&super::attached::HoselSample) -> [f64; 3]| {
            XyPanel {
                series: ["x", "y", "z"]
                    .iter()
                    .enumerate()
                    .map(|(k, axis)| {
                        Series::line(
                            format!("{name} {axis}"),
                            history.iter().map(|s| [s.t_s * 1e6, pick(s)[k]]).collect(),
                        )
                        .with_style(styles[k])
                    })
                    .collect(),
                ..XyPanel::new(
                    format!("Hosel {name} (shaft on head, world axes)"),
                    "time since first contact [us]",
                    unit,
                )
            }
        };
    Figure::new(
        title,
        vec![
            Panel::from(panel("force", "force [N]", &|s| s.force_n)),
            Panel::from(panel("torque", "torque about K [N m]", &|s| s.torque_nm)),
        ],
    )
    .with_columns(2)
    .with_size(1500, 600)
}
