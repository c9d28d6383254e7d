//! The clubhead-ball impact (04-impact.md): everything the seven-parameter volumetric contact
//! needs that does not depend on the multibody engine which integrates it.
//!
//! - [`ContactParams`] (the seven identified parameters) compiled into [`ContactModel`];
//! - [`ball::TwoLayerBall`]: core and cover masses and inertias;
//! - [`geometry`]: the lens-shaped intersection of the face sphere and the ball;
//! - [`contact`]: relative kinematics at the contact point, the normal and friction forces, the
//!   cover-core spring-damper;
//! - [`delivery`]: the clubhead delivery (01-conventions.md) and the bodies' states at first
//!   contact;
//! - [`freebody`]: the free-body impact on the multibody engine (contact and cover-core spring as
//!   force elements), [`outcome`] (JSON, history CSV, the flight after it), [`batch`] (CSV of
//!   deliveries in parallel), [`facemap`] (a launch quantity over the face).
//!
//! Monogram notation as in [`crate::club::head`]: `W` the world, `H` the head frame, `G` the
//! head's CG, `B` the ball's centre.

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

pub mod attached;
pub mod ball;
pub mod batch;
pub mod contact;
pub mod delivery;
pub mod facemap;
pub mod freebody;
pub mod full_club;
pub mod geometry;
pub mod outcome;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, Validator};

pub use ball::TwoLayerBall;
pub use delivery::Delivery;
pub use freebody::{
    FreeBodyImpact, ImpactError, ImpactOutcome, ImpactParams, ImpactRecording, ImpactSolverParams,
};

/// The largest cover-core rotational stiffness `k_b` accepted [N m/rad]: at 1e6 (5.6e4 times
/// the identified 17.96) the cover already turns with the core (the default strike's backspin
/// is 2752 rpm from 1e6 to 1e12), and above it only the solve slows (1.2 s an impact at 1e12)
/// until it fails (1e30: the step size falls to rounding at the first step).
pub const MAX_COVER_STIFFNESS_NM_PER_RAD: f64 = 1e6;

/// The largest cover-core rotational damping `c_b` accepted [N m s/rad]: at 10 (about 5,000
/// times the identified 2.03e-3) the cover turns with the core (the same 2752 rpm as the
/// stiffest spring); above it the solve slows (0.8 s an impact at 1e3) until it fails (1e12).
pub const MAX_COVER_DAMPING_NMS_PER_RAD: f64 = 10.0;

/// The seven parameters of the contact model, as the user describes them. Defaults are the
/// values identified by the reference work against launch-monitor data for strikes within
/// 12 mm of CF with a spherical face (04-impact.md); `mu` and `v_tr` were fixed, the rest
/// fitted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    /// Volumetric stiffness `k_v` [N/m^3]. Default 5.234e9 (04-impact.md, identified).
    pub volumetric_stiffness_n_per_m3: f64,
    /// Hysteretic damping `a` [s/m], negative: `F_n = k_v V (1 + a v_n)`. Default -7.315e-3
    /// (04-impact.md, identified).
    pub hysteretic_damping_s_per_m: f64,
    /// Friction coefficient `mu` between cover and face. Default 0.3 (04-impact.md, fixed).
    pub friction_coefficient: f64,
    /// Friction transition velocity `v_tr` [m/s]. Default 1.0 (04-impact.md, fixed).
    pub transition_velocity_mps: f64,
    /// Cover-core rotational stiffness `k_b` [N m/rad], at most
    /// [`MAX_COVER_STIFFNESS_NM_PER_RAD`]. Default 17.96 (04-impact.md, identified).
    pub cover_stiffness_nm_per_rad: f64,
    /// Cover-core rotational damping `c_b` [N m s/rad], at most
    /// [`MAX_COVER_DAMPING_NMS_PER_RAD`]. Default 2.030e-3 (04-impact.md, identified).
    pub cover_damping_nms_per_rad: f64,
    /// Cover thickness `t_c` [mm]. Default 2.016 (04-impact.md, identified).
    pub cover_thickness_mm: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            volumetric_stiffness_n_per_m3: 5.234e9,
            hysteretic_damping_s_per_m: -7.315e-3,
            friction_coefficient: 0.3,
            transition_velocity_mps: 1.0,
            cover_stiffness_nm_per_rad: 17.96,
            cover_damping_nms_per_rad: 2.030e-3,
            cover_thickness_mm: 2.016,
        }
    }
}

impl ContactParams {
    /// Checks the description; `path` names it (`impact.contact`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        let p = |f: &str| format!("{path}.{f}");
        v.greater(
            &p("volumetric_stiffness_n_per_m3"),
            self.volumetric_stiffness_n_per_m3,
            0.0,
        );
        let a = self.hysteretic_damping_s_per_m;
        v.satisfies(
            &p("hysteretic_damping_s_per_m"),
            a,
            (-1.0..=0.0).contains(&a),
            "must be within [-1, 0] (a <= 0: the ball loses energy; -1 s/m would double the \
             force at 1 m/s of compression)",
        );
        v.within(
            &p("friction_coefficient"),
            self.friction_coefficient,
            0.0,
            2.0,
        );
        v.greater(
            &p("transition_velocity_mps"),
            self.transition_velocity_mps,
            0.0,
        );
        let k_b = self.cover_stiffness_nm_per_rad;
        v.satisfies(
            &p("cover_stiffness_nm_per_rad"),
            k_b,
            k_b > 0.0 && k_b <= MAX_COVER_STIFFNESS_NM_PER_RAD,
            format!(
                "must be > 0 and at most {MAX_COVER_STIFFNESS_NM_PER_RAD:e} N m/rad (the \
                 identified value is 17.96; from there on the cover turns with the core and the \
                 launch no longer changes, a stiffer spring only slows the solve until it fails)"
            ),
        );
        let c_b = self.cover_damping_nms_per_rad;
        v.satisfies(
            &p("cover_damping_nms_per_rad"),
            c_b,
            (0.0..=MAX_COVER_DAMPING_NMS_PER_RAD).contains(&c_b),
            format!(
                "must be within [0, {MAX_COVER_DAMPING_NMS_PER_RAD}] N m s/rad (the identified \
                 value is 2.03e-3; from there on the cover turns with the core, a larger damping \
                 only slows the solve until it fails)"
            ),
        );
        v.strictly_within(&p("cover_thickness_mm"), self.cover_thickness_mm, 0.0, 10.0);
    }
}

/// The compiled contact law: the seven parameters in SI, with the symbols of 04-impact.md.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactModel {
    /// Volumetric stiffness [N/m^3].
    pub k_v: f64,
    /// Hysteretic damping [s/m] (<= 0).
    pub a: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Friction transition velocity [m/s].
    pub v_tr: f64,
    /// Cover-core rotational stiffness [N m/rad].
    pub k_b: f64,
    /// Cover-core rotational damping [N m s/rad].
    pub c_b: f64,
    /// Cover thickness [m].
    pub t_c: f64,
}

impl ContactModel {
    /// Validates and compiles; `path` names the parameters in messages.
    pub fn new(params: &ContactParams, path: &str) -> Result<Self, ValidationError> {
        let mut v = Validator::new();
        params.validate(path, &mut v);
        v.finish()?;
        Ok(Self {
            k_v: params.volumetric_stiffness_n_per_m3,
            a: params.hysteretic_damping_s_per_m,
            mu: params.friction_coefficient,
            v_tr: params.transition_velocity_mps,
            k_b: params.cover_stiffness_nm_per_rad,
            c_b: params.cover_damping_nms_per_rad,
            t_c: params.cover_thickness_mm * 1e-3,
        })
    }
}

/// The clubhead's state in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadState {
    /// CG position [m].
    pub p_WG: Vector3<f64>,
    /// CG velocity [m/s].
    pub v_WG: Vector3<f64>,
    /// Orientation of the head frame `H`.
    pub R_WH: Rotation3<f64>,
    /// Angular velocity, world components [rad/s].
    pub w_WH: Vector3<f64>,
}

/// The two-layer ball's state in the world: core and cover share the centre and its
/// velocity, and rotate separately.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallState {
    /// Centre position [m].
    pub p_WB: Vector3<f64>,
    /// Centre velocity [m/s].
    pub v_WB: Vector3<f64>,
    /// Orientation of the core.
    pub q_W_core: UnitQuaternion<f64>,
    /// Angular velocity of the core, world components [rad/s].
    pub w_W_core: Vector3<f64>,
    /// Orientation of the cover.
    pub q_W_cover: UnitQuaternion<f64>,
    /// Angular velocity of the cover, world components [rad/s].
    pub w_W_cover: Vector3<f64>,
}

impl BallState {
    /// A ball at rest at `p_WB`, both layers unrotated.
    pub fn at_rest(p_WB: Vector3<f64>) -> Self {
        Self {
            p_WB,
            v_WB: Vector3::zeros(),
            q_W_core: UnitQuaternion::identity(),
            w_W_core: Vector3::zeros(),
            q_W_cover: UnitQuaternion::identity(),
            w_W_cover: Vector3::zeros(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seven_identified_values_of_04_impact_and_round_trip() {
        let m = ContactModel::new(&ContactParams::default(), "impact.contact").unwrap();
        assert_eq!(
            [m.k_v, m.a, m.mu, m.v_tr, m.k_b, m.c_b],
            [5.234e9, -7.315e-3, 0.3, 1.0, 17.96, 2.030e-3]
        );
        assert!((m.t_c - 2.016e-3).abs() < 1e-18);
        let d = ContactParams::default();
        let back: ContactParams = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        assert!(toml::from_str::<ContactParams>("mu = 0.3").is_err());
    }

    #[test]
    fn invalid_contact_parameters_name_field_value_and_rule() {
        let p = ContactParams {
            volumetric_stiffness_n_per_m3: 0.0,
            hysteretic_damping_s_per_m: 0.01,
            transition_velocity_mps: f64::NAN,
            ..ContactParams::default()
        };
        let e = ContactModel::new(&p, "impact.contact")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("impact.contact.volumetric_stiffness_n_per_m3 = 0: must be > 0"),
            "{e}"
        );
        assert!(
            e.contains("impact.contact.hysteretic_damping_s_per_m = 0.01: must be within [-1, 0]"),
            "{e}"
        );
        assert!(
            e.contains("impact.contact.transition_velocity_mps = NaN: must be a finite number"),
            "{e}"
        );
    }
}
