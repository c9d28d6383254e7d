//! Cubic splines for prescribed motions (grip kinematics, the spin-up hub, test motions).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::spatial::axis_angle;
use super::MultibodyError;

/// A natural cubic spline through `(t_k, y_k)`: second derivative zero at both ends, so
/// position, velocity and acceleration are continuous; linear extrapolation of the end slopes.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    times: Vec<f64>,
    values: Vec<f64>,
    /// Second derivatives at the knots.
    second: Vec<f64>,
}

impl CubicSpline {
    /// Build the spline. `field` names the data in error messages.
    pub fn new(field: &str, times: &[f64], values: &[f64]) -> Result<Self, MultibodyError> {
        if times.len() < 2 {
            return Err(MultibodyError::invalid(
                field,
                times.len(),
                "a spline needs at least 2 knots",
            ));
        }
        if values.len() != times.len() {
            return Err(MultibodyError::invalid(
                field,
                values.len(),
                format!("must have as many values as times ({})", times.len()),
            ));
        }
        for k in 0..times.len() {
            if !times[k].is_finite() || !values[k].is_finite() {
                return Err(MultibodyError::invalid(
                    &format!("{field}[{k}]"),
                    format!("({}, {})", times[k], values[k]),
                    "must be finite",
                ));
            }
            if k > 0 && times[k] <= times[k - 1] {
                return Err(MultibodyError::invalid(
                    &format!("{field}.times_s[{k}]"),
                    times[k],
                    format!("must be greater than the previous time {}", times[k - 1]),
                ));
            }
        }
        let n = times.len();
        let mut second = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm).
            let mut c_prime = vec![0.0; n];
            let mut d_prime = vec![0.0; n];
            for i in 1..n - 1 {
                let h0 = times[i] - times[i - 1];
                let h1 = times[i + 1] - times[i];
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let c = h1 / 6.0;
                let d = (values[i + 1] - values[i]) / h1 - (values[i] - values[i - 1]) / h0;
                let denom = b - a * c_prime[i - 1];
                c_prime[i] = c / denom;
                d_prime[i] = (d - a * d_prime[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                second[i] = d_prime[i] - c_prime[i] * second[i + 1];
            }
        }
        Ok(Self {
            times: times.to_vec(),
            values: values.to_vec(),
            second,
        })
    }

    /// Value, first and second derivative at `t`.
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        self.evaluate_at(self.locate(t), t)
    }

    /// Where `t` falls: before the first knot, after the last, or in segment `k`
    /// (`t_k <= t < t_{k+1}`, by bisection). Splines on the same knots share it.
    fn locate(&self, t: f64) -> Place {
        let n = self.times.len();
        if t <= self.times[0] {
            return Place::Before;
        }
        if t >= self.times[n - 1] {
            return Place::After;
        }
        let k = match self
            .times
            .binary_search_by(|probe| probe.partial_cmp(&t).expect("finite"))
        {
            Ok(i) => i.min(n - 2),
            Err(i) => i - 1,
        };
        Place::Segment(k, self.weights(k, t))
    }

    /// [`evaluate`](Self::evaluate) at a place found by [`locate`](Self::locate) on these
    /// knots.
    fn evaluate_at(&self, place: Place, t: f64) -> (f64, f64, f64) {
        let n = self.times.len();
        let (k, tk, yk) = match place {
            Place::Segment(k, w) => return self.segment(k, &w),
            Place::Before => (0, self.times[0], self.values[0]),
            Place::After => (n - 2, self.times[n - 1], self.values[n - 1]),
        };
        let (_, slope, _) = self.segment(k, &self.weights(k, tk));
        (yk + slope * (t - tk), slope, 0.0)
    }

    /// The weights of segment `k` at `t`: they depend on the knots and `t`, not on the
    /// values, so every spline on these knots can use them.
    fn weights(&self, k: usize, t: f64) -> Weights {
        let h = self.times[k + 1] - self.times[k];
        let a = (self.times[k + 1] - t) / h;
        let b = (t - self.times[k]) / h;
        Weights {
            h,
            a,
            b,
            c0: a * a * a - a,
            c1: b * b * b - b,
            d0: (3.0 * a * a - 1.0) / 6.0 * h,
            d1: (3.0 * b * b - 1.0) / 6.0 * h,
        }
    }

    fn segment(&self, k: usize, w: &Weights) -> (f64, f64, f64) {
        let (y0, y1) = (self.values[k], self.values[k + 1]);
        let (m0, m1) = (self.second[k], self.second[k + 1]);
        let h = w.h;
        let y = w.a * y0 + w.b * y1 + (w.c0 * m0 + w.c1 * m1) * h * h / 6.0;
        let dy = (y1 - y0) / h - w.d0 * m0 + w.d1 * m1;
        let ddy = w.a * m0 + w.b * m1;
        (y, dy, ddy)
    }
}

/// Where a time falls on a spline's knots.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Place {
    Before,
    After,
    /// In segment `k`, with its weights at the time (the same for every spline on these
    /// knots, so a pose's six splines compute them once).
    Segment(usize, Weights),
}

/// The cubic segment's weights at a time: `h = t_k+1 - t_k`, `a = (t_k+1 - t) / h`,
/// `b = (t - t_k) / h`, `c0 = a^3 - a`, `c1 = b^3 - b`, `d0 = (3 a^2 - 1) h / 6`,
/// `d1 = (3 b^2 - 1) h / 6` (each in the order the segment's formulas had them, so the
/// values are the same).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Weights {
    h: f64,
    a: f64,
    b: f64,
    c0: f64,
    c1: f64,
    d0: f64,
    d1: f64,
}

/// A pose as a smooth function of time: position, orientation and their first two derivatives,
/// of a child frame relative to its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSample {
    /// Position of the child origin in the parent frame [m].
    pub position_m: Vector3<f64>,
    /// Velocity [m/s].
    pub velocity_mps: Vector3<f64>,
    /// Acceleration [m/s^2].
    pub acceleration_mps2: Vector3<f64>,
    /// Orientation `R_parent_child`.
    pub rotation: Matrix3<f64>,
    /// Angular velocity in parent coordinates [rad/s].
    pub angular_velocity_radps: Vector3<f64>,
    /// Angular acceleration in parent coordinates [rad/s^2].
    pub angular_acceleration_radps2: Vector3<f64>,
}

/// A prescribed pose trajectory. Implementations must be smooth (continuous acceleration).
pub trait PoseTrajectory: Send + Sync + std::fmt::Debug {
    /// The pose and its derivatives at time `t_s`.
    fn sample(&self, t_s: f64) -> PoseSample;
}

/// Serde description of a pose spline: knots in time with positions and Y-X-Z Euler angles
/// (`R = R_Y(a) R_X(b) R_Z(c)`, 01-conventions.md), interpolated by natural cubic splines.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSplineDescription {
    /// Knot times [s], strictly increasing.
    pub times_s: Vec<f64>,
    /// Positions of the child origin in the parent frame at the knots [m].
    pub positions_m: Vec<[f64; 3]>,
    /// Y-X-Z Euler angles `(a, b, c)` at the knots [rad].
    pub euler_yxz_rad: Vec<[f64; 3]>,
}

/// A compiled pose spline.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseSpline {
    position: [CubicSpline; 3],
    euler: [CubicSpline; 3],
}

impl PoseSpline {
    /// Compile a spline description; `field` names it in errors.
    pub fn new(field: &str, d: &PoseSplineDescription) -> Result<Self, MultibodyError> {
        let n = d.times_s.len();
        if d.positions_m.len() != n || d.euler_yxz_rad.len() != n {
            return Err(MultibodyError::invalid(
                &format!("{field}.positions_m/euler_yxz_rad"),
                format!("{}/{}", d.positions_m.len(), d.euler_yxz_rad.len()),
                format!("must have one entry per time ({n})"),
            ));
        }
        let col = |v: &[[f64; 3]], k: usize| v.iter().map(|x| x[k]).collect::<Vec<_>>();
        let mk = |name: &str, v: &[[f64; 3]], k: usize| {
            CubicSpline::new(&format!("{field}.{name}[..][{k}]"), &d.times_s, &col(v, k))
        };
        Ok(Self {
            position: [
                mk("positions_m", &d.positions_m, 0)?,
                mk("positions_m", &d.positions_m, 1)?,
                mk("positions_m", &d.positions_m, 2)?,
            ],
            euler: [
                mk("euler_yxz_rad", &d.euler_yxz_rad, 0)?,
                mk("euler_yxz_rad", &d.euler_yxz_rad, 1)?,
                mk("euler_yxz_rad", &d.euler_yxz_rad, 2)?,
            ],
        })
    }
}

impl PoseTrajectory for PoseSpline {
    fn sample(&self, t_s: f64) -> PoseSample {
        // All six splines are on the same knots (`new`): locate once.
        let place = self.position[0].locate(t_s);
        let p = self.position.each_ref().map(|s| s.evaluate_at(place, t_s));
        let (a, da, dda) = self.euler[0].evaluate_at(place, t_s);
        let (b, db, ddb) = self.euler[1].evaluate_at(place, t_s);
        let (c, dc, ddc) = self.euler[2].evaluate_at(place, t_s);
        let ex = Vector3::x();
        let ey = Vector3::y();
        let ez = Vector3::z();
        let ry = axis_angle(&ey, a);
        let rx = axis_angle(&ex, b);
        let rz = axis_angle(&ez, c);
        let axis_b = ry * ex;
        let axis_c = ry * rx * ez;
        let w_ab = ey * da + axis_b * db;
        let w = w_ab + axis_c * dc;
        let alpha = ey * dda
            + axis_b * ddb
            + (ey * da).cross(&axis_b) * db
            + axis_c * ddc
            + w_ab.cross(&axis_c) * dc;
        PoseSample {
            position_m: Vector3::new(p[0].0, p[1].0, p[2].0),
            velocity_mps: Vector3::new(p[0].1, p[1].1, p[2].1),
            acceleration_mps2: Vector3::new(p[0].2, p[1].2, p[2].2),
            rotation: ry * rx * rz,
            angular_velocity_radps: w,
            angular_acceleration_radps2: alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_spline_reproduces_knots_and_a_line_exactly_1e_14() {
        let t = [0.0, 0.3, 0.5, 1.2, 2.0];
        let y: Vec<f64> = t.iter().map(|x| 2.0 * x - 1.0).collect();
        let s = CubicSpline::new("test", &t, &y).unwrap();
        for x in [0.0, 0.1, 0.45, 1.0, 1.9, 2.0] {
            let (v, d, dd) = s.evaluate(x);
            assert!((v - (2.0 * x - 1.0)).abs() < 1e-14);
            assert!((d - 2.0).abs() < 1e-13);
            assert!(dd.abs() < 1e-12);
        }
        let y2 = [0.0, 1.0, -1.0, 0.5, 0.2];
        let s2 = CubicSpline::new("test", &t, &y2).unwrap();
        for k in 0..t.len() {
            assert!((s2.evaluate(t[k]).0 - y2[k]).abs() < 1e-14);
        }
        // Derivatives against central finite differences (h = 1e-5, error ~1e-9).
        let h = 1e-5;
        for x in [0.2, 0.7, 1.5] {
            let (_, d, dd) = s2.evaluate(x);
            let fd = (s2.evaluate(x + h).0 - s2.evaluate(x - h).0) / (2.0 * h);
            let fdd = (s2.evaluate(x + h).1 - s2.evaluate(x - h).1) / (2.0 * h);
            assert!((d - fd).abs() < 1e-8, "dy {d} vs fd {fd}");
            assert!((dd - fdd).abs() < 1e-6, "ddy {dd} vs fd {fdd}");
        }
    }

    #[test]
    fn non_increasing_times_are_rejected_with_field_and_value() {
        let e = CubicSpline::new("grip", &[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("grip.times_s[2]") && msg.contains("must be greater"),
            "{msg}"
        );
    }

    #[test]
    fn pose_spline_angular_velocity_matches_rotation_derivative_1e_7() {
        let d = PoseSplineDescription {
            times_s: vec![0.0, 0.5, 1.0, 1.5],
            positions_m: vec![[0.0; 3], [0.1, 0.2, 0.0], [0.3, 0.1, -0.2], [0.0, 0.0, 0.1]],
            euler_yxz_rad: vec![[0.0; 3], [0.3, -0.2, 0.5], [0.6, 0.1, 1.0], [0.2, 0.4, 0.3]],
        };
        let s = PoseSpline::new("motion", &d).unwrap();
        let h = 1e-6;
        for t in [0.2, 0.8, 1.3] {
            let p = s.sample(t);
            let dr = (s.sample(t + h).rotation - s.sample(t - h).rotation) / (2.0 * h);
            let wx = dr * p.rotation.transpose();
            let w_fd = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
            assert!((w_fd - p.angular_velocity_radps).norm() < 1e-7);
            let alpha_fd = (s.sample(t + h).angular_velocity_radps
                - s.sample(t - h).angular_velocity_radps)
                / (2.0 * h);
            assert!((alpha_fd - p.angular_acceleration_radps2).norm() < 1e-6);
        }
    }
}
