//! The biomechanical golfer of 02-golfer.md, as data for the multibody engine: parameters
//! ([`GolferParams`]), scaled body segments ([`segments`]), the twelve muscle torque
//! generators ([`muscles`]), passive joint torques ([`passive`]) and the thirteen swing
//! timing variables with the switching schedule they imply ([`timing`]).
//!
//! Degrees of freedom ([`Dof`]), each positive in its downswing direction: pelvis rotation,
//! torso rotation (relative to the pelvis: the X-factor), shoulder horizontal, shoulder
//! vertical, forearm rotation, wrist. [`GolferTorques`] compiles the generators and passive
//! torques into one allocation-free joint-torque law per degree of freedom, ready to wrap in
//! the engine's `JointTorque` force element. See `docs/golfer.md`.

pub mod address;
pub mod club;
pub mod figures;
pub mod model;
pub mod muscles;
pub mod passive;
pub mod segments;
pub mod swing;
pub mod timing;

use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, Validator};
use crate::multibody::JointTorqueLaw;

pub use muscles::{GeneratorParams, GeneratorSet, GeneratorTable, MuscleGenerator};
pub use passive::{PassiveCurve, PassiveJoint, PassiveJointParams, PassiveParams};
pub use segments::{SegmentProperties, SegmentTable, Segments};
pub use timing::{SwingTimings, SwitchTimes, SwitchingSchedule};

/// The golfer's actuated degrees of freedom, in the order of every `[_; 6]` array here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dof {
    /// Pelvis rotation `q_P` about world `Z`; + towards the target.
    Pelvis,
    /// Torso rotation `q_T` about its own axis relative to the pelvis; + towards the target.
    Torso,
    /// Shoulder horizontal `q_Sh`; + horizontal abduction (lead arm towards the target side).
    ShoulderHorizontal,
    /// Shoulder vertical `q_Sv`; + the arm moves down towards the torso axis.
    ShoulderVertical,
    /// Forearm rotation `q_A`; + supination.
    Forearm,
    /// Wrist `q_W`; + ulnar deviation (release).
    Wrist,
}

impl Dof {
    /// All six, in array order.
    pub const ALL: [Dof; 6] = [
        Dof::Pelvis,
        Dof::Torso,
        Dof::ShoulderHorizontal,
        Dof::ShoulderVertical,
        Dof::Forearm,
        Dof::Wrist,
    ];

    /// Position in `[_; 6]` arrays.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Field name (in parameter paths).
    pub const fn name(self) -> &'static str {
        match self {
            Dof::Pelvis => "pelvis",
            Dof::Torso => "torso",
            Dof::ShoulderHorizontal => "shoulder_horizontal",
            Dof::ShoulderVertical => "shoulder_vertical",
            Dof::Forearm => "forearm",
            Dof::Wrist => "wrist",
        }
    }
}

/// Which generator of a degree of freedom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Drives the joint negative.
    Backswing,
    /// Drives the joint positive.
    Downswing,
}

impl Phase {
    /// Position in `[_; 2]` arrays.
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// How the lead hand holds the club.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GripParams {
    /// Grip point on the shaft, measured from the butt along the shaft [m]. Default 0.050
    /// (02-golfer.md / 03-club.md: the lead hand's grip point 50 mm below the butt).
    pub point_from_butt_m: f64,
    /// Where the grip point sits on the hand's long axis, as a fraction of the hand length
    /// from the wrist joint centre [-]. Default 1.0: de Leva's distal hand landmark (the
    /// third metacarpale, at the knuckles), where a finger grip wraps the shaft.
    pub point_on_hand_fraction: f64,
    /// Fixed angle between the hand's long axis (wrist towards third metacarpale) and the
    /// shaft (grip towards head), a radial deviation of the shaft in the wrist's plane [deg].
    /// Default 32 = 90 - 58 (the default static lie): with the wrist neutral and the lead arm
    /// hanging vertically in the plane normal to the target line, the shaft then meets the
    /// ground at the lie angle, so the address solution needs no wrist deviation to keep the
    /// arm near vertical (02-golfer.md asks for a near-vertical lead arm at address). A choice
    /// of this model, not a measured value.
    pub hand_shaft_angle_deg: f64,
}

impl Default for GripParams {
    fn default() -> Self {
        Self {
            point_from_butt_m: 0.050,
            point_on_hand_fraction: 1.0,
            hand_shaft_angle_deg: 32.0,
        }
    }
}

/// Every parameter of the golfer (02-golfer.md, 08-data.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GolferParams {
    /// Body height `H` [m], within [1.2, 2.3] (a child's to the tallest players'; de Leva's
    /// adult proportions are scaled, not extrapolated further). Default 1.74 (de Leva's
    /// reference subject, 1.741 m).
    pub height_m: f64,
    /// Body mass `m` [kg], within [25, 250]. Default 73.0 (de Leva's reference subject).
    pub mass_kg: f64,
    /// Body segment parameters. Default de Leva 1996 (08-data.md).
    pub segment_table: SegmentTable,
    /// Distance of the lead shoulder joint from the torso axis, level with the suprasternale
    /// [m]. Default 0.20 (08-data.md).
    pub shoulder_offset_m: f64,
    /// Forward tilt of the torso axis (lumbar point to suprasternale) from the vertical at
    /// address [deg], in (0, 90). Default 40: the middle of the 35-45 deg range of published
    /// driver address kinematics (08-data.md), close to the thorax forward tilt at address of
    /// skilled male golfers reported by Horan et al. 2010 (J. Biomech. 43:1456).
    pub spine_tilt_deg: f64,
    /// The grip.
    pub grip: GripParams,
    /// Clearance of the clubhead's sole above the ground at address [m]. Default 0.003
    /// ("a few millimetres", 02-golfer.md).
    pub address_sole_clearance_m: f64,
    /// Shaft angle with the ground at address [deg]; `None` (default) = the club's static lie.
    pub address_shaft_angle_deg: Option<f64>,
    /// The muscle torque generators.
    pub generators: GeneratorTable,
    /// Passive joint torques.
    pub passive: PassiveParams,
}

impl Default for GolferParams {
    fn default() -> Self {
        Self {
            height_m: 1.74,
            mass_kg: 73.0,
            segment_table: SegmentTable::default(),
            shoulder_offset_m: 0.20,
            spine_tilt_deg: 40.0,
            grip: GripParams::default(),
            address_sole_clearance_m: 0.003,
            address_shaft_angle_deg: None,
            generators: GeneratorTable::default(),
            passive: PassiveParams::default(),
        }
    }
}

impl GolferParams {
    /// Checks every field; violations are named `path.field`.
    pub fn validate(&self, path: &str, v: &mut Validator) {
        let p = |f: &str| {
            if path.is_empty() {
                f.to_string()
            } else {
                format!("{path}.{f}")
            }
        };
        // Human bodies: the scaled segment table means nothing for a 1e6 m golfer (the address
        // pose then fails deep in its inverse kinematics instead of here).
        v.within(&p("height_m"), self.height_m, 1.2, 2.3);
        v.within(&p("mass_kg"), self.mass_kg, 25.0, 250.0);
        self.segment_table.validate(&p("segment_table"), v);
        v.greater(&p("shoulder_offset_m"), self.shoulder_offset_m, 0.0);
        v.strictly_within(&p("spine_tilt_deg"), self.spine_tilt_deg, 0.0, 90.0);
        v.at_least(
            &p("grip.point_from_butt_m"),
            self.grip.point_from_butt_m,
            0.0,
        );
        v.within(
            &p("grip.point_on_hand_fraction"),
            self.grip.point_on_hand_fraction,
            0.0,
            1.0,
        );
        v.strictly_within(
            &p("grip.hand_shaft_angle_deg"),
            self.grip.hand_shaft_angle_deg,
            -90.0,
            90.0,
        );
        v.at_least(
            &p("address_sole_clearance_m"),
            self.address_sole_clearance_m,
            0.0,
        );
        if let Some(a) = self.address_shaft_angle_deg {
            v.strictly_within(&p("address_shaft_angle_deg"), a, 0.0, 90.0);
        }
        self.generators.validate(&p("generators"), v);
        self.passive.validate(&p("passive"), v);
    }

    /// [`GolferParams::validate`] as a result.
    pub fn check(&self, path: &str) -> Result<(), ValidationError> {
        let mut v = Validator::new();
        self.validate(path, &mut v);
        v.finish()
    }

    /// The golfer's scaled segments.
    pub fn segments(&self) -> Segments {
        Segments::new(&self.segment_table, self.height_m, self.mass_kg)
    }
}

/// The compiled joint torques of one swing: the twelve generators switched by the timings,
/// and the six passive torques. Immutable, `Copy`, allocation-free to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GolferTorques {
    /// The generators.
    pub generators: GeneratorSet,
    /// The passive torques, `[dof.index()]`.
    pub passive: [PassiveJoint; 6],
}

impl GolferTorques {
    /// Validates `params` (path `golfer`) and `timings` (path `swing.timings`) and compiles.
    pub fn new(params: &GolferParams, timings: &SwingTimings) -> Result<Self, ValidationError> {
        let mut v = Validator::new();
        params.validate("golfer", &mut v);
        timings.validate("swing.timings", &mut v);
        v.finish()?;
        let schedule = timings.schedule(&params.generators);
        Ok(Self {
            generators: GeneratorSet::new(&params.generators, &schedule, timings.r),
            passive: Dof::ALL.map(|d| PassiveJoint::new(&params.passive, d)),
        })
    }

    /// Active (generator) torque on `dof` [N m].
    #[inline]
    pub fn active_torque_nm(&self, dof: Dof, t_s: f64, dq_radps: f64) -> f64 {
        self.generators.torque_nm(dof, t_s, dq_radps)
    }

    /// Passive torque on `dof` [N m].
    #[inline]
    pub fn passive_torque_nm(&self, dof: Dof, q_rad: f64, dq_radps: f64) -> f64 {
        self.passive[dof.index()].torque_nm(q_rad, dq_radps)
    }

    /// Total joint torque on `dof` [N m] (positive = downswing direction).
    #[inline]
    pub fn joint_torque_nm(&self, dof: Dof, t_s: f64, q_rad: f64, dq_radps: f64) -> f64 {
        self.active_torque_nm(dof, t_s, dq_radps) + self.passive_torque_nm(dof, q_rad, dq_radps)
    }

    /// The total torque on `dof` as a law `(t, q, dq/dt) -> torque` for the engine's
    /// `JointTorque::new(model, joint, 0, law)`.
    pub fn joint_torque_law(&self, dof: Dof) -> Box<JointTorqueLaw> {
        let this = *self;
        Box::new(move |t, q, dq| this.joint_torque_nm(dof, t, q, dq))
    }
}
