//! The contact force law (04-impact.md) and the kinematics it needs.
//!
//! ```text
//! F_n = k_v V (1 + a v_n),  clamped at >= 0         (along n, on the ball)
//! F_f = -mu F_n tanh(4 |v_t| / v_tr) v_t / |v_t|     (on the ball's cover, at the contact point)
//! M_cover = -k_b theta - c_b (w_cover - w_core)      (theta: rotation vector of cover w.r.t. core)
//! ```
//!
//! `n` points from the face into the ball, `v_n` is the ball's velocity relative to the face
//! along `n` (positive separating), `v_t` the tangential velocity of the ball's cover surface
//! relative to the face, both at the contact point. The head receives the opposite forces at
//! the same point. Pure functions on fixed-size types; nothing allocates.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::geometry::{sphere_contact, SphereContact};
use super::{BallState, ContactModel, HeadState};
use crate::club::Clubhead;

/// Relative kinematics at the contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactKinematics {
    /// The interference geometry (volume, contact point, normal).
    pub geometry: SphereContact,
    /// Velocity of the ball relative to the face along the normal [m/s], positive when they
    /// separate. Equals the rate of change of the centre distance, so
    /// `dV/dt = geometry.dvolume_dd_m2 * normal_velocity_mps`.
    pub normal_velocity_mps: f64,
    /// Velocity of the ball's cover surface relative to the face at the contact point,
    /// tangential part (normal to `n`), world [m/s].
    pub tangential_velocity_W: Vector3<f64>,
}

/// The relative kinematics of `ball` (radius `ball_radius_m`) against the face of `head` in
/// state `head_state`, or `None` without contact.
pub fn contact_kinematics(
    head: &Clubhead,
    head_state: &HeadState,
    ball_radius_m: f64,
    ball: &BallState,
) -> Option<ContactKinematics> {
    let p_WS = head_state.p_WG + head_state.R_WH * head.p_GS_H;
    let geometry = sphere_contact(&p_WS, head.face_radius_m, &ball.p_WB, ball_radius_m)?;
    let p = geometry.point_W;
    let v_face = head_state.v_WG + head_state.w_WH.cross(&(p - head_state.p_WG));
    let v_cover = ball.v_WB + ball.w_W_cover.cross(&(p - ball.p_WB));
    let v = v_cover - v_face;
    let n = geometry.normal_W;
    let v_n = v.dot(&n);
    Some(ContactKinematics {
        geometry,
        normal_velocity_mps: v_n,
        tangential_velocity_W: v - v_n * n,
    })
}

/// `tanh(4 s / v_tr) / s` for a slip speed `s >= 0`, smooth through `s = 0` (`4 / v_tr`).
pub fn friction_shape(slip_speed_mps: f64, v_tr: f64) -> f64 {
    let x = 4.0 * slip_speed_mps / v_tr;
    if x < 1e-4 {
        // tanh(x)/x = 1 - x^2/3 + O(x^4): error below 1e-17 here.
        4.0 / v_tr * (1.0 - x * x / 3.0)
    } else {
        x.tanh() / slip_speed_mps
    }
}

/// The forces on the ball at the contact point, world components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Normal force magnitude `F_n` [N] (>= 0).
    pub normal_force_n: f64,
    /// Normal force on the ball, `F_n n` [N].
    pub normal_W: Vector3<f64>,
    /// Friction force on the ball's cover [N].
    pub friction_W: Vector3<f64>,
}

impl ContactForce {
    /// Total force on the ball [N]; the head gets its negative, at the same point.
    pub fn on_ball_W(&self) -> Vector3<f64> {
        self.normal_W + self.friction_W
    }
}

/// The normal force magnitude `k_v V (1 + a v_n)`, clamped at 0 [N].
pub fn normal_force(model: &ContactModel, volume_m3: f64, normal_velocity_mps: f64) -> f64 {
    (model.k_v * volume_m3 * (1.0 + model.a * normal_velocity_mps)).max(0.0)
}

/// The contact forces on the ball for an interference volume, the relative velocities and the
/// normal `n` (unit, face to ball).
pub fn contact_force(
    model: &ContactModel,
    volume_m3: f64,
    normal_velocity_mps: f64,
    tangential_velocity_W: &Vector3<f64>,
    normal_W: &Vector3<f64>,
) -> ContactForce {
    let f_n = normal_force(model, volume_m3, normal_velocity_mps);
    let shape = friction_shape(tangential_velocity_W.norm(), model.v_tr);
    ContactForce {
        normal_force_n: f_n,
        normal_W: f_n * normal_W,
        friction_W: (-model.mu * f_n * shape) * tangential_velocity_W,
    }
}

/// `d(phi(s) v_t)/d v_t = phi I + (phi'(s) / s) v_t v_t^T` needs `phi'(s) / s` for
/// `phi(s) = tanh(4 s / v_tr) / s`; smooth through `s = 0` (`-(2/3) (4 / v_tr)^3`).
fn friction_shape_slope_over_s(slip_speed_mps: f64, v_tr: f64) -> f64 {
    let k = 4.0 / v_tr;
    let x = k * slip_speed_mps;
    if x < 1e-2 {
        // (x sech^2 x - tanh x) / s^3 = k^3 (-2/3 + 8/15 x^2 + O(x^4)): error below 1e-8.
        k * k * k * (-2.0 / 3.0 + 8.0 / 15.0 * x * x)
    } else {
        let t = x.tanh();
        let sech2 = 1.0 - t * t;
        let s = slip_speed_mps;
        (x * sech2 - t) / (s * s * s)
    }
}

/// `dF/dv`: the derivative of the total contact force on the ball ([`ContactForce::on_ball_W`])
/// with respect to the relative velocity `v = v_n n + v_t` of the cover's contact point
/// against the face, at a fixed geometry (volume, normal) [N s/m]. Zero where the normal
/// force is clamped at zero. This is the stiff part of the impact's dynamics: the viscous
/// regime of the `tanh` friction acting on the cover's small inertia (docs/impact.md).
pub fn contact_force_velocity_jacobian(
    model: &ContactModel,
    volume_m3: f64,
    normal_velocity_mps: f64,
    tangential_velocity_W: &Vector3<f64>,
    normal_W: &Vector3<f64>,
) -> Matrix3<f64> {
    let f_n = normal_force(model, volume_m3, normal_velocity_mps);
    if f_n <= 0.0 {
        return Matrix3::zeros();
    }
    let n = normal_W;
    let v_t = tangential_velocity_W;
    let s = v_t.norm();
    let phi = friction_shape(s, model.v_tr);
    // dF_n/dv = k_v V a n^T.
    let dfn = (model.k_v * volume_m3 * model.a) * n.transpose();
    // F_f = -mu F_n phi(s) v_t with v_t = P v, P = I - n n^T (and v_t^T P = v_t^T).
    let p = Matrix3::identity() - n * n.transpose();
    let shape = phi * p + friction_shape_slope_over_s(s, model.v_tr) * (v_t * v_t.transpose());
    n * dfn - model.mu * phi * v_t * dfn - (model.mu * f_n) * shape
}

/// The contact's loads on the bodies, world components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactWrenches {
    /// The forces on the ball.
    pub force: ContactForce,
    /// Where they act [m].
    pub point_W: Vector3<f64>,
    /// Total force on the ball's centre [N] (core and cover translate together).
    pub force_on_ball_W: Vector3<f64>,
    /// Moment about the ball's centre, on the cover [N m]: from friction only (the normal
    /// force passes through the centre).
    pub moment_on_cover_W: Vector3<f64>,
    /// Force on the head [N].
    pub force_on_head_W: Vector3<f64>,
    /// Moment on the head about its CG [N m] (the normal force's share is the gear effect).
    pub moment_on_head_W: Vector3<f64>,
}

/// Everything the contact does to the head and the ball in these states, or `None` without
/// contact.
pub fn contact_wrenches(
    model: &ContactModel,
    head: &Clubhead,
    head_state: &HeadState,
    ball_radius_m: f64,
    ball: &BallState,
) -> Option<ContactWrenches> {
    let k = contact_kinematics(head, head_state, ball_radius_m, ball)?;
    let force = contact_force(
        model,
        k.geometry.volume_m3,
        k.normal_velocity_mps,
        &k.tangential_velocity_W,
        &k.geometry.normal_W,
    );
    let p = k.geometry.point_W;
    let f = force.on_ball_W();
    Some(ContactWrenches {
        force,
        point_W: p,
        force_on_ball_W: f,
        moment_on_cover_W: (p - ball.p_WB).cross(&force.friction_W),
        force_on_head_W: -f,
        moment_on_head_W: (p - head_state.p_WG).cross(&(-f)),
    })
}

/// The rotation vector (axis times angle in [0, pi]) of a unit quaternion; smooth at zero.
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s < 1e-6 {
        // 2 atan(s/w)/s = (2/w)(1 - s^2/(3 w^2)) + O(s^4).
        v * (2.0 / w * (1.0 - s * s / (3.0 * w * w)))
    } else {
        v * (2.0 * s.atan2(w) / s)
    }
}

/// `1 / (2k + 1)`, `k = 0 ..= 6`: the series `atan(x) / x = sum_k (-1)^k x^(2k) / (2k + 1)`
/// through `x^12`, as [`rotation_vector_of_coordinates`] uses it.
const ATAN_SERIES: [f64; 7] = [
    1.0,
    1.0 / 3.0,
    1.0 / 5.0,
    1.0 / 7.0,
    1.0 / 9.0,
    1.0 / 11.0,
    1.0 / 13.0,
];

/// The largest `x^2 = tan^2(angle / 2)` of the series (`x <= 1/16`, angles up to 7.15 deg).
const ATAN_SERIES_MAX_X2: f64 = 1.0 / 256.0;

/// The rotation vector of the rotation whose quaternion coordinates are `q = (w, x, y, z)`,
/// of any positive norm (the joint coordinates of an integration, which drift off the unit
/// sphere): the angle and axis do not depend on the norm, so nothing is normalised.
///
/// `2 atan2(s, w) / s` times the vector part (`s` its length, both signs of `q` giving the
/// same rotation) is, for `w > 0` and `x = s / w`, `(2 / w) atan(x) / x` times it, and
/// `atan(x) / x = sum_k (-1)^k x^(2k) / (2k + 1)`. For `x^2 <= 1/256` the series through `k = 6`
/// leaves out less than `(1/256)^7 / 15 < 1e-18` of the value, and needs neither the square
/// root nor `atan2` (serial chains of tens of cycles). Beyond it, `atan2`. The ball's cover
/// turns on its core by up to about 7.25 deg in the default impact, just past the switch:
/// 42 of its 392 evaluations, around the peak, take the `atan2` branch. That branch
/// repeats [`rotation_vector`]'s on the unnormalised coordinates; `rotation_vector` is kept
/// apart as the normalising reference (the tests' and the energy balance's). Tests:
/// `rotation_vector_of_coordinates_agrees_with_the_library_route_to_4_ulp` (the whole
/// function) and `the_atan_series_leaves_out_under_1e_18_of_its_value` (the truncation).
#[inline]
pub fn rotation_vector_of_coordinates(q: &[f64]) -> Vector3<f64> {
    let (w, v) = if q[0] < 0.0 {
        (-q[0], Vector3::new(-q[1], -q[2], -q[3]))
    } else {
        (q[0], Vector3::new(q[1], q[2], q[3]))
    };
    let s2 = v.norm_squared();
    if s2 <= w * w * ATAN_SERIES_MAX_X2 {
        let x2 = s2 / (w * w);
        // Horner on 1 - x^2/3 + x^4/5 - .. + x^12/13.
        let (last, rest) = ATAN_SERIES.split_last().expect("terms");
        let mut series = *last;
        for c in rest.iter().rev() {
            series = c - x2 * series;
        }
        v * (2.0 / w * series)
    } else {
        let s = s2.sqrt();
        v * (2.0 * s.atan2(w) / s)
    }
}

/// The cover-core spring-damper's moment on the cover [N m] (the core gets its negative):
/// `-k_b theta - c_b (w_cover - w_core)`, with `theta` the rotation vector of the cover
/// relative to the core in world components (that of `q_W_cover q_W_core^-1`).
pub fn cover_core_moment(model: &ContactModel, ball: &BallState) -> Vector3<f64> {
    let theta = rotation_vector(&(ball.q_W_cover * ball.q_W_core.inverse()));
    -model.k_b * theta - model.c_b * (ball.w_W_cover - ball.w_W_core)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::club::HeadParams;
    use crate::impact::ContactParams;
    use nalgebra::Rotation3;

    fn model() -> ContactModel {
        ContactModel::new(&ContactParams::default(), "c").unwrap()
    }

    #[test]
    fn friction_is_within_0p1_percent_of_mu_fn_once_slip_exceeds_v_tr() {
        let m = model();
        let n = Vector3::x();
        let v = 1e-6;
        let f_n = normal_force(&m, v, 0.0);
        for s in [1.0, 1.0001, 2.0, 10.0, 50.0] {
            let vt = Vector3::new(0.0, 0.6, -0.8) * s;
            let f = contact_force(&m, v, 0.0, &vt, &n);
            let rel = 1.0 - f.friction_W.norm() / (0.3 * f_n);
            // tanh(4) = 0.99933: 6.7e-4 below mu F_n at |v_t| = v_tr.
            // (Rounding may put it 1 ulp above mu F_n where tanh rounds to 1.)
            assert!((-1e-15..1e-3).contains(&rel), "|v_t| {s}: {rel:.3e}");
            assert!((f.friction_W.normalize() + vt.normalize()).norm() < 1e-15);
        }
        let at_vtr = contact_force(&m, v, 0.0, &Vector3::new(1.0, 0.0, 0.0), &n);
        assert!((at_vtr.friction_W.norm() / (0.3 * f_n) - 4f64.tanh()).abs() < 1e-15);
    }

    #[test]
    fn friction_is_zero_at_zero_slip_and_smooth_through_the_series_switch() {
        let m = model();
        let f = contact_force(&m, 1e-6, 0.0, &Vector3::zeros(), &Vector3::x());
        assert_eq!(f.friction_W, Vector3::zeros());
        let tiny = contact_force(
            &m,
            1e-6,
            0.0,
            &Vector3::new(0.0, 1e-300, 0.0),
            &Vector3::x(),
        );
        assert!(tiny.friction_W.iter().all(|x| x.is_finite()));
        // The two branches of tanh(x)/s agree at the switch x = 1e-4 to 1e-15 relative.
        let s = 1e-4 * m.v_tr / 4.0;
        let series = friction_shape(s * (1.0 - 1e-12), m.v_tr);
        let direct = (4.0 * s / m.v_tr).tanh() / s;
        assert!(
            (series - direct).abs() < 1e-15 * direct,
            "{series} vs {direct}"
        );
        // Linear (viscous) near zero: slope mu F_n 4 / v_tr.
        assert!((friction_shape(0.0, m.v_tr) - 4.0).abs() < 1e-15);
    }

    #[test]
    fn normal_force_compression_exceeds_restitution_and_clamps_at_zero() {
        let m = model();
        let v = 2e-7;
        let elastic = m.k_v * v;
        let comp = normal_force(&m, v, -40.0);
        let rest = normal_force(&m, v, 40.0);
        // (1 + 7.315e-3 * 40) = 1.2926 and 0.7074, 1e-12 relative.
        assert!(
            (comp / elastic - 1.2926).abs() < 1e-12,
            "{}",
            comp / elastic
        );
        assert!(
            (rest / elastic - 0.7074).abs() < 1e-12,
            "{}",
            rest / elastic
        );
        assert!(comp > elastic && elastic > rest);
        // Separating faster than 1/|a| = 136.7 m/s: clamped at 0, never pulling.
        assert_eq!(normal_force(&m, v, 150.0), 0.0);
        assert_eq!(normal_force(&m, 0.0, -40.0), 0.0);
    }

    fn head() -> Clubhead {
        Clubhead::new(&HeadParams::default(), "h").unwrap()
    }

    /// A head and ball in contact at a random-ish pose with every velocity nonzero.
    fn states() -> (Clubhead, HeadState, BallState) {
        let head = head();
        let r_b = 0.021335;
        let R_WH = Rotation3::from_euler_angles(0.05, -0.1, 0.08);
        let p_WG = Vector3::new(0.01, -0.02, 0.03);
        let p_WS = p_WG + R_WH * head.p_GS_H;
        let dir = (R_WH * head.R_HC * Vector3::new(1.0, 0.05, -0.03)).normalize();
        let hs = HeadState {
            p_WG,
            v_WG: Vector3::new(45.0, 2.0, -1.0),
            R_WH,
            w_WH: Vector3::new(5.0, -12.0, 20.0),
        };
        let ball = BallState {
            p_WB: p_WS + dir * (head.face_radius_m + r_b - 0.004),
            v_WB: Vector3::new(20.0, -1.0, 3.0),
            q_W_core: UnitQuaternion::identity(),
            w_W_core: Vector3::new(0.0, -100.0, 0.0),
            q_W_cover: UnitQuaternion::from_euler_angles(0.01, 0.02, -0.01),
            w_W_cover: Vector3::new(10.0, -250.0, 30.0),
        };
        (head, hs, ball)
    }

    #[test]
    fn relative_velocities_match_finite_differences_of_material_points_to_1e_7() {
        let (head, hs, ball) = states();
        let r_b = 0.021335;
        let k = contact_kinematics(&head, &hs, r_b, &ball).unwrap();
        let p = k.geometry.point_W;
        // Advance both rigid motions by +-dt and difference the material points that sit at
        // the contact point now, and the centre distance (independent of the formulas used).
        let dt = 1e-7;
        let moved = |t: f64| {
            let r_head = Rotation3::new(hs.w_WH * t);
            let r_cover = Rotation3::new(ball.w_W_cover * t);
            let g = hs.p_WG + hs.v_WG * t;
            let b = ball.p_WB + ball.v_WB * t;
            let face_point = g + r_head * (p - hs.p_WG);
            let cover_point = b + r_cover * (p - ball.p_WB);
            let s = g + r_head * hs.R_WH * head.p_GS_H;
            (cover_point - face_point, (b - s).norm())
        };
        let (rel_plus, d_plus) = moved(dt);
        let (rel_minus, d_minus) = moved(-dt);
        let rel_v = (rel_plus - rel_minus) / (2.0 * dt);
        let n = k.geometry.normal_W;
        let vt_fd = rel_v - rel_v.dot(&n) * n;
        let d_dot = (d_plus - d_minus) / (2.0 * dt);
        let scale = 50.0;
        assert!((rel_v.dot(&n) - k.normal_velocity_mps).abs() < 1e-7 * scale);
        assert!(
            (d_dot - k.normal_velocity_mps).abs() < 1e-7 * scale,
            "{d_dot} vs {}",
            k.normal_velocity_mps
        );
        assert!((vt_fd - k.tangential_velocity_W).norm() < 1e-7 * scale);
        assert!(
            k.normal_velocity_mps < 0.0,
            "approaching: {}",
            k.normal_velocity_mps
        );
    }

    #[test]
    fn wrenches_are_equal_and_opposite_and_the_normal_force_passes_through_the_ball_centre() {
        let (head, hs, ball) = states();
        let m = model();
        let w = contact_wrenches(&m, &head, &hs, 0.021335, &ball).unwrap();
        assert!(
            w.force.normal_force_n > 1000.0,
            "{}",
            w.force.normal_force_n
        );
        assert_eq!(w.force_on_ball_W + w.force_on_head_W, Vector3::zeros());
        // The normal force's moment about the ball centre vanishes (1e-12 of F r).
        let m_n = (w.point_W - ball.p_WB).cross(&w.force.normal_W);
        assert!(
            m_n.norm() < 1e-12 * w.force.normal_force_n * 0.021335,
            "{m_n}"
        );
    }

    #[test]
    fn centred_strike_twists_the_default_head_loft_up_by_2p43_mm_lever() {
        // Square head at rest, ball pressed on CF along X_C: the normal force on the head acts
        // 2.43 mm above the CG in the face frame (08-data.md), so the moment about Y_C is
        // -2.43e-3 F_n (rotation about -Y_C: the face turns upwards, the vertical gear effect).
        let head = head();
        let m = model();
        let r_b = 0.021335;
        let hs = HeadState {
            p_WG: head.p_HG,
            v_WG: Vector3::zeros(),
            R_WH: Rotation3::identity(),
            w_WH: Vector3::zeros(),
        };
        let x_c = head.R_HC * Vector3::x();
        let ball = BallState::at_rest(head.p_HS + x_c * (head.face_radius_m + r_b - 0.003));
        let w = contact_wrenches(&m, &head, &hs, r_b, &ball).unwrap();
        let moment_C = head.R_HC.inverse() * w.moment_on_head_W;
        let f = w.force.normal_force_n;
        // The force is along X_C through a point on the CF normal: the lever is z_C of the CG.
        assert!(
            (moment_C.y - head.p_CG_C.z * f).abs() < 1e-12 * f,
            "{moment_C}"
        );
        assert!(moment_C.y < 0.0 && (moment_C.y / f + 2.4263e-3).abs() < 1e-7);
        assert!(moment_C.x.abs() < 1e-12 * f && moment_C.z.abs() < 1e-12 * f);
    }

    #[test]
    fn rotation_vector_of_coordinates_agrees_with_the_library_route_to_4_ulp() {
        // Reference: normalise, then atan2 (`rotation_vector`). Both routes round to within
        // about 2 ulp of the exact value, so they may differ by up to 4 ulp of |theta|
        // (norm-wise); both signs of the coordinates, norms off 1 as an integration leaves
        // them, both sides of the switch to atan2 at tan(angle / 2) = 1/16.
        let axes = [
            Vector3::new(0.2, -0.9, 0.4).normalize(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(-0.3, 0.1, 0.95).normalize(),
        ];
        let switch = 2.0 * ATAN_SERIES_MAX_X2.sqrt().atan();
        let mut angles: Vec<f64> = vec![1e-300, 1e-12, 1e-6, 1e-3, 0.05, 1.0, 2.5, 3.1];
        angles.extend((-2_000..=2_000).map(|i| switch * (1.0 + i as f64 * 1e-5)));
        angles.extend((1..=2_000).map(|i| i as f64 * 1.5e-3));
        let mut worst = 0.0_f64;
        for axis in &axes {
            for &angle in &angles {
                let u = UnitQuaternion::from_scaled_axis(axis * angle);
                for (sign, norm) in [(1.0, 1.0), (-1.0, 1.0), (1.0, 1.0 + 3e-9), (-1.0, 0.97)] {
                    let c = [u.w, u.i, u.j, u.k].map(|x| sign * norm * x);
                    let got = rotation_vector_of_coordinates(&c);
                    let reference = rotation_vector(&UnitQuaternion::new_normalize(
                        nalgebra::Quaternion::new(c[0], c[1], c[2], c[3]),
                    ));
                    let ulps = (got - reference).norm() / (f64::EPSILON * reference.norm());
                    worst = worst.max(ulps);
                }
            }
        }
        eprintln!("rotation_vector_of_coordinates: {worst} ulp of |theta| from the library route");
        assert!(worst <= 4.0, "{worst} ulp (limit 4)");
        assert_eq!(
            rotation_vector_of_coordinates(&[1.0, 0.0, 0.0, 0.0]),
            Vector3::zeros()
        );
    }

    #[test]
    fn the_atan_series_leaves_out_under_1e_18_of_its_value() {
        // The coefficients are 1 / (2k + 1), and at the largest x^2 the terms from the
        // first one left out on (alternating, decreasing: the first bounds the tail) are
        // below 1e-18 of atan(x) / x. With a term fewer it would be 2.7e-16 (1.2 ulp).
        for (k, c) in ATAN_SERIES.iter().enumerate() {
            assert_eq!(*c, 1.0 / (2 * k + 1) as f64, "coefficient {k}");
        }
        let x2 = ATAN_SERIES_MAX_X2;
        let x = x2.sqrt();
        let first_left_out = ATAN_SERIES.len() as i32;
        let tail = x2.powi(first_left_out) / (2 * first_left_out + 1) as f64;
        let value = x.atan() / x;
        assert!(tail / value < 1e-18, "tail {:e} of the value", tail / value);
    }

    #[test]
    fn cover_spring_restores_with_k_b_theta_and_damps_with_c_b() {
        let m = model();
        let core = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        let axis = Vector3::new(0.2, -0.9, 0.4).normalize();
        for angle in [1e-9, 1e-3, 0.1, 1.0, 3.0] {
            let rel = UnitQuaternion::from_scaled_axis(axis * angle);
            let ball = BallState {
                q_W_core: core,
                q_W_cover: rel * core,
                ..BallState::at_rest(Vector3::zeros())
            };
            let mo = cover_core_moment(&m, &ball);
            // Exact rotation vector: the moment is -k_b angle axis, to 1e-12 relative plus the
            // 1e-15 rad floor of composing and inverting the quaternions.
            let expect = -17.96 * angle * axis;
            let tol = 17.96 * (1e-12 * angle + 1e-15);
            assert!((mo - expect).norm() < tol, "{angle}: {mo} vs {expect}");
            assert!(mo.dot(&axis) < 0.0, "restoring");
        }
        // Small-angle closed form from the quaternion's vector part: theta ~ 2 q_v.
        let rel = UnitQuaternion::from_scaled_axis(axis * 1e-4);
        let ball = BallState {
            q_W_cover: rel,
            ..BallState::at_rest(Vector3::zeros())
        };
        let small = -17.96 * 2.0 * rel.imag();
        assert!((cover_core_moment(&m, &ball) - small).norm() < 1e-8 * small.norm());
        // q and -q are the same rotation.
        let neg = UnitQuaternion::new_unchecked(-*rel.quaternion());
        assert!((rotation_vector(&neg) - rotation_vector(&rel)).norm() < 1e-20);
        // Damping on the relative angular velocity.
        let ball = BallState {
            w_W_cover: Vector3::new(0.0, -300.0, 0.0),
            w_W_core: Vector3::new(0.0, -250.0, 10.0),
            ..BallState::at_rest(Vector3::zeros())
        };
        let mo = cover_core_moment(&m, &ball);
        assert!((mo - Vector3::new(0.0, 50.0, 10.0) * 2.030e-3).norm() < 1e-15);
    }

    #[test]
    fn contact_force_velocity_jacobian_matches_central_differences_to_1e_6() {
        let m = model();
        let n = Vector3::new(0.6, 0.0, 0.8);
        let volume = 3e-7;
        // Deep in the viscous regime, in the transition, and sliding; and zero slip.
        for (v_n, v_t) in [
            (-10.0, Vector3::new(0.8, 0.3, -0.6) * 1e-3),
            (-3.0, Vector3::new(0.8, 0.3, -0.6) * 0.05),
            (5.0, Vector3::new(0.0, 2.0, 0.0)),
            (-1.0, Vector3::zeros()),
        ] {
            let v = v_n * n + v_t;
            let jac = contact_force_velocity_jacobian(&m, volume, v_n, &v_t, &n);
            let force = |v: Vector3<f64>| {
                let vn = v.dot(&n);
                contact_force(&m, volume, vn, &(v - vn * n), &n).on_ball_W()
            };
            let scale = jac.abs().max();
            for c in 0..3 {
                let mut dv = Vector3::zeros();
                dv[c] = 1e-7 * (1.0 + v_t.norm());
                let fd = (force(v + dv) - force(v - dv)) / (2.0 * dv[c]);
                for r in 0..3 {
                    let err = (fd[r] - jac[(r, c)]).abs();
                    assert!(
                        err < 1e-6 * scale,
                        "v_n {v_n}, |v_t| {:.1e}: dF[{r}]/dv[{c}] {} vs difference {} \
                         (bound 1e-6 of {scale:.3e})",
                        v_t.norm(),
                        jac[(r, c)],
                        fd[r]
                    );
                }
            }
        }
        // Clamped normal force: no force, no derivative.
        let z = contact_force_velocity_jacobian(&m, volume, 200.0, &Vector3::zeros(), &n);
        assert_eq!(z, Matrix3::zeros());
    }
}
