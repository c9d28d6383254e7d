//! The clubhead delivery (01-conventions.md): the head's state at the first instant of
//! contact, as golfers and launch monitors state it, and its conversion to and from the
//! bodies' world states.
//!
//! Orientation. The face frame's axes in the world follow from the delivery angles: face
//! angle `phi`, dynamic loft `lambda` and the toe-up tilt `tau = dynamic lie - static lie`.
//!
//! ```text
//! X_C = (cos lambda cos phi, -cos lambda sin phi, sin lambda)
//! Y_C = sign(X_C.x) (m x X_C) / |m x X_C|,   m = (0, sin tau, cos tau)
//! Z_C = X_C x Y_C,   R_WC = [X_C Y_C Z_C],   R_WH = R_WC R_HC^T
//! ```
//!
//! `X_C` reproduces the face angle (`atan2(-X_C.y, X_C.x)`) and the loft (`asin X_C.z`) by
//! construction. `Y_C` is normal to `X_C` and to `m`, which makes
//! `atan2(-Y_C.z, Y_C.y) = tau` exactly (`Y_C . (0, cos tau, -sin tau) = |X_C.x| / |m x X_C| > 0`).
//! The same rotation as a sequence: `R_WC = R_x(-tau) R_z(-phi') R_y(-lambda')`, where
//! `phi'`, `lambda'` are the face angle and loft of `R_x(tau) X_C` (the tilt about `-X` comes
//! last, in the world, so `Y_C` before it is horizontal). A toe-up head with loft therefore
//! points left: its face angle is that of the tilted normal, as 01-conventions.md defines it.
//!
//! Velocities. CG velocity `speed (cos gamma cos psi, -cos gamma sin psi, sin gamma)` for
//! attack angle `gamma` and path `psi`; angular velocity (world) `(lie rate, loft rate,
//! closure rate)`.
//!
//! Position. The ball rests at a given centre, touching the face sphere at the impact location
//! `(y_c, z_c)`: the face point `(sqrt(R^2 - y^2 - z^2) - R, y_c, z_c)` in `C`, the ball centre
//! `r_b` beyond it along the local normal.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::{BallState, HeadState};
use crate::club::Clubhead;
use crate::error::Validator;
use crate::units::{radps_to_rpm, rpm_to_radps};

/// The clubhead delivery, as the user describes it (01-conventions.md for every definition).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Delivery {
    /// Club speed: magnitude of the CG velocity [m/s]. Default 50.5 (113 mph, the PGA Tour
    /// average as TrackMan publishes it; quoted from memory of their tables, not checked).
    pub club_speed_mps: f64,
    /// Attack angle: elevation of the CG velocity [deg], positive upwards. Default -1.3 (the
    /// same TrackMan tour average).
    pub attack_angle_deg: f64,
    /// Club path: horizontal direction of the CG velocity [deg], positive right of the target
    /// (in-to-out for a right-hander). Default 0.
    pub club_path_deg: f64,
    /// Face angle: horizontal direction of `X_C` [deg], positive open. Default 0.
    pub face_angle_deg: f64,
    /// Dynamic loft: elevation of `X_C` [deg]. Default 12.0: an estimate, the 9 deg head with
    /// about 3 deg added by shaft bend and lean at impact (no source).
    pub dynamic_loft_deg: f64,
    /// Dynamic lie: static lie + `atan2(-Y_C.z, Y_C.y)` [deg], positive toe up. Default 58.0,
    /// the default head's static lie (a level sole).
    pub dynamic_lie_deg: f64,
    /// Closure rate: head angular velocity about world `+Z` [rpm], positive closing. Default 0.
    pub closure_rate_rpm: f64,
    /// Loft rate: head angular velocity about world `+Y` [rpm], positive when the face normal
    /// turns downwards. Default 0.
    pub loft_rate_rpm: f64,
    /// Lie rate: head angular velocity about world `+X` [rpm], positive when the heel rises.
    /// Default 0.
    pub lie_rate_rpm: f64,
    /// Impact location `y_c` on the face from CF [mm], positive towards the heel. Default 0.
    pub impact_heel_toe_mm: f64,
    /// Impact location `z_c` on the face from CF [mm], positive above CF. Default 0.
    pub impact_vertical_mm: f64,
}

impl Default for Delivery {
    fn default() -> Self {
        Self {
            club_speed_mps: 50.5,
            attack_angle_deg: -1.3,
            club_path_deg: 0.0,
            face_angle_deg: 0.0,
            dynamic_loft_deg: 12.0,
            dynamic_lie_deg: 58.0,
            closure_rate_rpm: 0.0,
            loft_rate_rpm: 0.0,
            lie_rate_rpm: 0.0,
            impact_heel_toe_mm: 0.0,
            impact_vertical_mm: 0.0,
        }
    }
}

/// The bodies' states at the first instant of contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactStart {
    /// The head.
    pub head: HeadState,
    /// The ball, at rest, touching the face.
    pub ball: BallState,
}

impl Delivery {
    /// Checks the delivery for `head`; `path` names it (`impact.delivery`).
    pub fn validate(&self, path: &str, head: &Clubhead, v: &mut Validator) {
        let p = |f: &str| format!("{path}.{f}");
        let speed = self.club_speed_mps;
        v.satisfies(
            &p("club_speed_mps"),
            speed,
            speed > 0.0 && speed <= 90.0,
            "must be > 0 and at most 90 m/s (201 mph; the fastest drives are near 70)",
        );
        v.within(&p("attack_angle_deg"), self.attack_angle_deg, -45.0, 45.0);
        v.within(&p("club_path_deg"), self.club_path_deg, -45.0, 45.0);
        v.within(&p("face_angle_deg"), self.face_angle_deg, -45.0, 45.0);
        v.within(&p("dynamic_loft_deg"), self.dynamic_loft_deg, -30.0, 75.0);
        v.within(&p("dynamic_lie_deg"), self.dynamic_lie_deg, 10.0, 100.0);
        for (name, value) in [
            ("closure_rate_rpm", self.closure_rate_rpm),
            ("loft_rate_rpm", self.loft_rate_rpm),
            ("lie_rate_rpm", self.lie_rate_rpm),
        ] {
            v.within(&p(name), value, -3000.0, 3000.0);
        }
        let y = self.impact_heel_toe_mm;
        let z = self.impact_vertical_mm;
        let finite = v.finite(&p("impact_heel_toe_mm"), y) & v.finite(&p("impact_vertical_mm"), z);
        if finite {
            let measure = head.face_outline_measure(y * 1e-3, z * 1e-3);
            if measure > 1.0 {
                let [a, b] = head.face_semi_axes_m;
                v.push(
                    p("impact_heel_toe_mm, impact_vertical_mm"),
                    format!("({y}, {z})"),
                    format!(
                        "must lie on the face outline, an ellipse {:.0} x {:.0} mm about CF: \
                         (y/{:.1})^2 + (z/{:.1})^2 = {measure:.3} > 1",
                        2e3 * a,
                        2e3 * b,
                        a * 1e3,
                        b * 1e3
                    ),
                );
            }
        }
    }

    /// The head's orientation `R_WH` for this delivery (module documentation).
    pub fn head_orientation(&self, head: &Clubhead) -> Rotation3<f64> {
        let phi = self.face_angle_deg.to_radians();
        let lambda = self.dynamic_loft_deg.to_radians();
        let tau = self.dynamic_lie_deg.to_radians() - head.static_lie_rad;
        let x = Vector3::new(
            lambda.cos() * phi.cos(),
            -lambda.cos() * phi.sin(),
            lambda.sin(),
        );
        let m = Vector3::new(0.0, tau.sin(), tau.cos());
        let y = m.cross(&x);
        let y = y * (x.x.signum() / y.norm());
        let z = x.cross(&y);
        let R_WC = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        R_WC * head.R_HC.inverse()
    }

    /// The CG velocity [m/s].
    pub fn cg_velocity(&self) -> Vector3<f64> {
        let g = self.attack_angle_deg.to_radians();
        let p = self.club_path_deg.to_radians();
        self.club_speed_mps * Vector3::new(g.cos() * p.cos(), -g.cos() * p.sin(), g.sin())
    }

    /// The head's angular velocity, world components [rad/s].
    pub fn angular_velocity(&self) -> Vector3<f64> {
        Vector3::new(
            rpm_to_radps(self.lie_rate_rpm),
            rpm_to_radps(self.loft_rate_rpm),
            rpm_to_radps(self.closure_rate_rpm),
        )
    }

    /// The bodies' states at first contact: the ball (radius `ball_radius_m`) at rest with
    /// its centre at `p_WB`, touching the face at the impact location; the head moving as
    /// delivered. Call on a validated delivery.
    pub fn to_state(
        &self,
        head: &Clubhead,
        ball_radius_m: f64,
        p_WB: &Vector3<f64>,
    ) -> ImpactStart {
        let R_WH = self.head_orientation(head);
        let R_WC = R_WH * head.R_HC;
        let (face_point_C, normal_C) = head.face_point_C(
            self.impact_heel_toe_mm * 1e-3,
            self.impact_vertical_mm * 1e-3,
        );
        // CF (the origin of H) in the world, then the CG.
        let p_WH = p_WB - R_WC * (face_point_C + ball_radius_m * normal_C);
        ImpactStart {
            head: HeadState {
                p_WG: p_WH + R_WH * head.p_HG,
                v_WG: self.cg_velocity(),
                R_WH,
                w_WH: self.angular_velocity(),
            },
            ball: BallState::at_rest(*p_WB),
        }
    }

    /// The delivery of a head state, with the impact location where the line from the face
    /// sphere's centre to the ball's centre `p_WB` pierces the face.
    pub fn from_state(head: &Clubhead, state: &HeadState, p_WB: &Vector3<f64>) -> Self {
        let R_WC = state.R_WH * head.R_HC;
        let x = R_WC * Vector3::x();
        let y = R_WC * Vector3::y();
        let v = state.v_WG;
        let p_WS = state.p_WG + state.R_WH * head.p_GS_H;
        let u_C = R_WC.inverse() * (p_WB - p_WS).normalize();
        Self {
            club_speed_mps: v.norm(),
            attack_angle_deg: v.z.atan2(v.xy().norm()).to_degrees(),
            club_path_deg: (-v.y).atan2(v.x).to_degrees(),
            face_angle_deg: (-x.y).atan2(x.x).to_degrees(),
            dynamic_loft_deg: x.z.atan2(x.xy().norm()).to_degrees(),
            dynamic_lie_deg: (head.static_lie_rad + (-y.z).atan2(y.y)).to_degrees(),
            closure_rate_rpm: radps_to_rpm(state.w_WH.z),
            loft_rate_rpm: radps_to_rpm(state.w_WH.y),
            lie_rate_rpm: radps_to_rpm(state.w_WH.x),
            impact_heel_toe_mm: head.face_radius_m * u_C.y * 1e3,
            impact_vertical_mm: head.face_radius_m * u_C.z * 1e3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::club::HeadParams;

    fn head() -> Clubhead {
        Clubhead::new(&HeadParams::default(), "club.head").unwrap()
    }

    #[test]
    fn default_round_trips_and_validates() {
        let d = Delivery::default();
        let back: Delivery = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        let mut v = Validator::new();
        d.validate("impact.delivery", &head(), &mut v);
        assert!(v.finish().is_ok());
        assert!(toml::from_str::<Delivery>("club_speed_mph = 100").is_err());
    }

    #[test]
    fn off_face_and_bad_speeds_are_errors_naming_field_value_and_rule() {
        let d = Delivery {
            club_speed_mps: 0.0,
            dynamic_loft_deg: f64::NAN,
            impact_heel_toe_mm: 50.0,
            impact_vertical_mm: 15.0,
            ..Delivery::default()
        };
        let mut v = Validator::new();
        d.validate("impact.delivery", &head(), &mut v);
        let e = v.finish().unwrap_err().to_string();
        assert!(
            e.contains("impact.delivery.club_speed_mps = 0: must be > 0"),
            "{e}"
        );
        assert!(e.contains("impact.delivery.dynamic_loft_deg = NaN"), "{e}");
        // (50/55)^2 + (15/27.5)^2 = 1.124 > 1.
        assert!(
            e.contains(
                "impact.delivery.impact_heel_toe_mm, impact_vertical_mm = (50, 15): must lie on \
                 the face outline, an ellipse 110 x 55 mm about CF: (y/55.0)^2 + (z/27.5)^2 = \
                 1.124 > 1"
            ),
            "{e}"
        );
        // On the outline's edge is on the face.
        let edge = Delivery {
            impact_heel_toe_mm: 55.0,
            ..Delivery::default()
        };
        let mut v = Validator::new();
        edge.validate("d", &head(), &mut v);
        assert!(v.is_clean());
    }

    #[test]
    fn square_delivery_has_the_head_at_its_address_orientation() {
        let h = head();
        let d = Delivery {
            dynamic_loft_deg: 9.0,
            ..Delivery::default()
        };
        let r = d.head_orientation(&h);
        assert!((r.matrix() - Matrix3::identity()).norm() < 1e-15, "{r}");
    }

    #[test]
    fn single_rotations_give_the_01_conventions_angles() {
        let h = head();
        let p_WB = Vector3::zeros();
        let state = |r: Rotation3<f64>| HeadState {
            p_WG: Vector3::new(-0.05, 0.0, 0.0),
            v_WG: Vector3::new(40.0, 0.0, 0.0),
            R_WH: r,
            w_WH: Vector3::zeros(),
        };
        let deg = f64::to_radians;
        // Turned 3 deg about -Z: open 3 deg, loft and lie unchanged (1e-12 deg).
        let d = Delivery::from_state(
            &h,
            &state(Rotation3::from_axis_angle(&-Vector3::z_axis(), deg(3.0))),
            &p_WB,
        );
        assert!((d.face_angle_deg - 3.0).abs() < 1e-12 && (d.dynamic_loft_deg - 9.0).abs() < 1e-12);
        assert!((d.dynamic_lie_deg - 58.0).abs() < 1e-12);
        // Tilted back 2 deg about -Y: 11 deg of loft.
        let d = Delivery::from_state(
            &h,
            &state(Rotation3::from_axis_angle(&-Vector3::y_axis(), deg(2.0))),
            &p_WB,
        );
        assert!((d.dynamic_loft_deg - 11.0).abs() < 1e-12 && d.face_angle_deg.abs() < 1e-12);
        // Toe up 4 deg (about -X, heel down): lie 62, and the lofted face points left by
        // atan(sin 9 sin 4 / cos 9) = 0.6261 deg.
        let d = Delivery::from_state(
            &h,
            &state(Rotation3::from_axis_angle(&-Vector3::x_axis(), deg(4.0))),
            &p_WB,
        );
        assert!(
            (d.dynamic_lie_deg - 62.0).abs() < 1e-12,
            "{}",
            d.dynamic_lie_deg
        );
        let closed = (deg(9.0).sin() * deg(4.0).sin() / deg(9.0).cos())
            .atan()
            .to_degrees();
        assert!(
            (d.face_angle_deg + closed).abs() < 1e-12,
            "{} vs -{closed}",
            d.face_angle_deg
        );
        // Velocity and rates: signs of 01-conventions.md.
        let d = Delivery {
            attack_angle_deg: 5.0,
            club_path_deg: 3.0,
            closure_rate_rpm: 100.0,
            loft_rate_rpm: -50.0,
            lie_rate_rpm: 20.0,
            ..Delivery::default()
        };
        let v = d.cg_velocity();
        assert!(v.z > 0.0 && v.y < 0.0, "up and to the right: {v}");
        assert!((v.norm() - 50.5).abs() < 1e-12);
        let w = d.angular_velocity();
        assert!(
            (w - Vector3::new(20.0, -50.0, 100.0) * std::f64::consts::PI / 30.0).norm() < 1e-13
        );
    }

    #[test]
    fn ball_touches_the_face_sphere_at_the_impact_location_with_zero_interference() {
        let h = head();
        let r_b = 0.021335;
        let d = Delivery {
            impact_heel_toe_mm: -20.0,
            impact_vertical_mm: 8.0,
            face_angle_deg: 2.0,
            dynamic_lie_deg: 55.0,
            ..Delivery::default()
        };
        let p_WB = Vector3::new(0.0, 0.0, 0.03);
        let s = d.to_state(&h, r_b, &p_WB);
        let p_WS = s.head.p_WG + s.head.R_WH * h.p_GS_H;
        let dist = (p_WB - p_WS).norm();
        assert!((dist - (h.face_radius_m + r_b)).abs() < 1e-15, "{dist}");
        // The touching point, in C, is at (y_c, z_c) = (-20, 8) mm.
        let p_WH = s.head.p_WG - s.head.R_WH * h.p_HG;
        let touch = p_WS + (p_WB - p_WS) * (h.face_radius_m / dist);
        let touch_C = (s.head.R_WH * h.R_HC).inverse() * (touch - p_WH);
        assert!((touch_C.y + 0.020).abs() < 1e-15 && (touch_C.z - 0.008).abs() < 1e-15);
        assert_eq!(s.ball.v_WB, Vector3::zeros());
    }
}
