//! Bounce and roll on flat, archetypal fairway turf, after Penner (2002), "The run of a golf
//! ball", Can. J. Phys. 80, 931-940.
//!
//! Model (equations, sources and approximations in `docs/run-model.md`):
//! 1. **Impact.** The turf is a rigid plane tilted towards the incoming ball by an effective
//!    crater angle `theta_c = theta_ref (|v| / v_ref) (theta_i / theta_i_ref)`, `theta_i` the
//!    impact angle below the horizontal, capped so that the impact angle on the tilted plane
//!    stays <= 90 deg (a vertical drop sees a level surface). On that plane: Newton restitution
//!    `e(v_n)` (Penner's quadratic in the normal speed, constant above 20 m/s) and Coulomb
//!    friction `mu`: the ball leaves rolling if the friction impulse needed to stop the
//!    contact-point slip is within `mu` times the normal impulse, else it slides throughout.
//!    Written in 3-D vector form (side spin and lateral velocity included).
//! 2. **Hops** between contacts are drag-free, lift-free parabolas with constant spin.
//! 3. **Bouncing ends** when a rebound would rise less than `min_bounce_height_m` (Penner: 5 mm)
//!    or after `max_bounces` hops; the vertical velocity is then dropped.
//! 4. **Slide** with kinetic friction `mu` until the contact point sticks, then **roll** to rest
//!    with constant deceleration `rho g / (1 + k)` (`(5/7) rho g` for a uniform sphere), `rho`
//!    the rolling-resistance coefficient (ground firmness).
//!
//! Every phase is closed-form, so the run always terminates.

use serde::{Deserialize, Serialize};

use super::aero::ParamViolation;

/// Moment of inertia factor `I / (m r^2)` of a uniform solid sphere (08-data.md).
pub const UNIFORM_SPHERE_INERTIA_FACTOR: f64 = 0.4;

/// Bounce and roll parameters, flat fairway turf.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RunParams {
    /// Compute bounce and roll at all. Default false: carry only (`golfsim flight --run`
    /// turns it on); carry is the same either way.
    pub enabled: bool,
    /// Kinetic friction coefficient ball-turf during impacts and sliding [-]. Default 0.40:
    /// Penner 2002 (p. 933, as reported by secondary sources; see docs/run-model.md).
    pub friction_coefficient: f64,
    /// Constant term of the normal restitution `e = c0 + c1 v_n + c2 v_n^2` [-]. Default 0.510:
    /// Penner 2002, eq. 5 (turf fit).
    pub restitution_constant: f64,
    /// Linear term `c1` of the restitution [s/m]. Default -0.0375: Penner 2002, eq. 5.
    pub restitution_linear_spm: f64,
    /// Quadratic term `c2` of the restitution [s^2/m^2]. Default 0.000903: Penner 2002, eq. 5.
    pub restitution_quadratic_s2pm2: f64,
    /// Normal speed above which the restitution is constant [m/s]. Default 20.0: Penner 2002.
    pub restitution_speed_limit_mps: f64,
    /// Restitution above `restitution_speed_limit_mps` [-]. Default 0.120: Penner 2002.
    pub restitution_high_speed: f64,
    /// Crater angle at the reference impact [deg]. Default 15.4: Penner 2002 (fitted to a 5-iron
    /// impact on a green measured by Haake).
    pub crater_reference_angle_deg: f64,
    /// Impact speed of the reference impact [m/s]. Default 18.6: Penner 2002.
    pub crater_reference_speed_mps: f64,
    /// Impact angle below the horizontal of the reference impact [deg]. Default 44.4: Penner 2002.
    pub crater_reference_impact_angle_deg: f64,
    /// Rolling-resistance coefficient `rho` (ground firmness) [-]: rolling deceleration
    /// `rho g / (1 + k)`. Default 0.131: the value Penner 2002 (p. 935) used for his runs,
    /// measured on a green (Penner 2002, "The physics of putting", range 0.065-0.196); Penner
    /// notes a fairway should be somewhat larger.
    pub rolling_resistance: f64,
    /// Bouncing ends when the next rebound would rise less than this [m]. Default 0.005:
    /// Penner 2002 (p. 935).
    pub min_bounce_height_m: f64,
    /// Most hops before the ball is put on the ground regardless [-]. Default 50 (a safeguard;
    /// the height rule ends typical runs after fewer than 10).
    pub max_bounces: usize,
    /// Time between path samples during hops, slide and roll [s], within `[1e-4, 1]`; 0
    /// keeps only the contact, phase-change and rest points. Default 0.02.
    pub path_sample_interval_s: f64,
}

impl Default for RunParams {
    fn default() -> Self {
        Self {
            enabled: false,
            friction_coefficient: 0.40,
            restitution_constant: 0.510,
            restitution_linear_spm: -0.0375,
            restitution_quadratic_s2pm2: 0.000903,
            restitution_speed_limit_mps: 20.0,
            restitution_high_speed: 0.120,
            crater_reference_angle_deg: 15.4,
            crater_reference_speed_mps: 18.6,
            crater_reference_impact_angle_deg: 44.4,
            rolling_resistance: 0.131,
            min_bounce_height_m: 0.005,
            max_bounces: 50,
            path_sample_interval_s: 0.02,
        }
    }
}

impl RunParams {
    /// Checks every field; `path` is the field path used in messages (e.g. `flight.run`).
    pub fn validate(&self, path: &str) -> Result<(), Vec<ParamViolation>> {
        let mut errors = Vec::new();
        let mut check = |name: &str, value: f64, ok: bool, rule: &str| {
            if !(value.is_finite() && ok) {
                errors.push(ParamViolation::new(format!("{path}.{name}"), value, rule));
            }
        };
        let p = self;
        check(
            "friction_coefficient",
            p.friction_coefficient,
            p.friction_coefficient > 0.0,
            "must be finite and > 0 (a frictionless ball would slide for ever)",
        );
        check(
            "restitution_constant",
            p.restitution_constant,
            true,
            "must be finite",
        );
        check(
            "restitution_linear_spm",
            p.restitution_linear_spm,
            true,
            "must be finite",
        );
        check(
            "restitution_quadratic_s2pm2",
            p.restitution_quadratic_s2pm2,
            true,
            "must be finite",
        );
        check(
            "restitution_speed_limit_mps",
            p.restitution_speed_limit_mps,
            p.restitution_speed_limit_mps >= 0.0,
            "must be finite and >= 0",
        );
        check(
            "restitution_high_speed",
            p.restitution_high_speed,
            (0.0..=1.0).contains(&p.restitution_high_speed),
            "must lie in [0, 1]",
        );
        check(
            "crater_reference_angle_deg",
            p.crater_reference_angle_deg,
            (0.0..90.0).contains(&p.crater_reference_angle_deg),
            "must lie in [0, 90) deg",
        );
        check(
            "crater_reference_speed_mps",
            p.crater_reference_speed_mps,
            p.crater_reference_speed_mps > 0.0,
            "must be finite and > 0",
        );
        check(
            "crater_reference_impact_angle_deg",
            p.crater_reference_impact_angle_deg,
            p.crater_reference_impact_angle_deg > 0.0
                && p.crater_reference_impact_angle_deg <= 90.0,
            "must lie in (0, 90] deg",
        );
        check(
            "rolling_resistance",
            p.rolling_resistance,
            p.rolling_resistance > 0.0,
            "must be finite and > 0 (the ball must come to rest)",
        );
        check(
            "min_bounce_height_m",
            p.min_bounce_height_m,
            p.min_bounce_height_m >= 0.0,
            "must be finite and >= 0",
        );
        check(
            "path_sample_interval_s",
            p.path_sample_interval_s,
            p.path_sample_interval_s == 0.0 || (1e-4..=1.0).contains(&p.path_sample_interval_s),
            "must be 0 (no samples) or within [1e-4, 1] s, as flight.trajectory_interval_s",
        );
        // The restitution curve must stay in [0, 1] on [0, limit]: check the ends and the vertex.
        let all_finite = [
            p.restitution_constant,
            p.restitution_linear_spm,
            p.restitution_quadratic_s2pm2,
            p.restitution_speed_limit_mps,
        ]
        .iter()
        .all(|x| x.is_finite());
        if all_finite && p.restitution_speed_limit_mps >= 0.0 {
            let mut probes = vec![0.0, p.restitution_speed_limit_mps];
            if p.restitution_quadratic_s2pm2 != 0.0 {
                let vertex = -p.restitution_linear_spm / (2.0 * p.restitution_quadratic_s2pm2);
                if vertex > 0.0 && vertex < p.restitution_speed_limit_mps {
                    probes.push(vertex);
                }
            }
            for v in probes {
                let e = p.restitution(v);
                if !(0.0..=1.0).contains(&e) {
                    errors.push(ParamViolation::new(
                        format!("{path}.restitution_constant"),
                        p.restitution_constant,
                        format!(
                            "with the linear and quadratic terms the restitution is {e:.4} at a normal \
                             speed of {v:.3} m/s; it must lie in [0, 1] for all speeds"
                        ),
                    ));
                    break;
                }
            }
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors)
        }
    }

    /// Normal coefficient of restitution at normal impact speed `v_n` [m/s] (Penner 2002, eq. 5).
    pub fn restitution(&self, normal_speed_mps: f64) -> f64 {
        let v = normal_speed_mps.abs();
        if v <= self.restitution_speed_limit_mps {
            self.restitution_constant
                + (self.restitution_linear_spm + self.restitution_quadratic_s2pm2 * v) * v
        } else {
            self.restitution_high_speed
        }
    }

    /// Effective crater (surface tilt) angle [rad] for impact speed [m/s] and impact angle below
    /// the horizontal [rad], before the cap at `90 deg - impact angle`.
    pub fn crater_angle_rad(&self, speed_mps: f64, impact_angle_rad: f64) -> f64 {
        self.crater_reference_angle_deg.to_radians()
            * (speed_mps / self.crater_reference_speed_mps)
            * (impact_angle_rad / self.crater_reference_impact_angle_deg.to_radians())
    }
}

/// The ball's state at the instant of landing (first ground contact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// Ball centre at landing, world frame (+X target, +Z up, +Y left of target) [m]. The ground
    /// is the horizontal plane one ball radius below it.
    pub position_m: [f64; 3],
    /// Ball velocity at landing, world frame [m/s].
    pub velocity_mps: [f64; 3],
    /// Ball angular velocity at landing, world frame [rad/s] (backspin of a ball moving along +X
    /// points along -Y).
    pub spin_radps: [f64; 3],
}

/// Where and how the ball came to rest.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Ball centre at rest, world frame [m].
    pub rest_position_m: [f64; 3],
    /// Horizontal distance from the landing point to the rest point [m] (always >= 0; a ball
    /// that spins back also has a positive roll: compare `rest_position_m` for the direction).
    pub roll_m: f64,
    /// Number of hops (times the ball left the ground after landing) [-].
    pub bounces: usize,
    /// Ball-centre positions from landing to rest, for plots [m].
    pub path: Vec<[f64; 3]>,
}

/// Bad input to [`try_run_out`].
#[derive(Clone, Debug, PartialEq)]
pub struct RunInputError(pub ParamViolation);

impl std::fmt::Display for RunInputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "run_out: {}", self.0)
    }
}

impl std::error::Error for RunInputError {}

/// Bounce and roll from `landing` to rest on flat turf, uniform-sphere ball (`I = 0.4 m r^2`).
///
/// `params` must have passed [`RunParams::validate`]. Panics with a message naming the field if
/// the landing or ball data are not finite or not physical; use [`try_run_out`] to get an error.
pub fn run_out(
    params: &RunParams,
    landing: &Landing,
    ball_radius_m: f64,
    ball_mass_kg: f64,
    gravity_mps2: f64,
) -> RunOutcome {
    match try_run_out(
        params,
        landing,
        ball_radius_m,
        ball_mass_kg,
        gravity_mps2,
        UNIFORM_SPHERE_INERTIA_FACTOR,
    ) {
        Ok(outcome) => outcome,
        Err(e) => panic!("{e}"),
    }
}

/// One impact on the (tilted) turf: the state just after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactResult {
    /// Velocity after the impact, world frame [m/s].
    pub velocity_mps: [f64; 3],
    /// Angular velocity after the impact, world frame [rad/s].
    pub spin_radps: [f64; 3],
    /// Crater angle used [rad].
    pub crater_angle_rad: f64,
    /// Normal restitution used [-].
    pub restitution: f64,
    /// True if the contact point stopped slipping (the ball left rolling on the tilted plane).
    pub rolled: bool,
}

type V3 = nalgebra::Vector3<f64>;

/// One ball-turf impact (Penner 2002), `inertia_factor = I / (m r^2)`. The incoming velocity must
/// point into the ground (`velocity_mps[2] < 0`); otherwise the state is returned unchanged.
pub fn turf_impact(
    params: &RunParams,
    velocity_mps: [f64; 3],
    spin_radps: [f64; 3],
    ball_radius_m: f64,
    inertia_factor: f64,
) -> ImpactResult {
    let v = V3::from(velocity_mps);
    let w = V3::from(spin_radps);
    let r = ball_radius_m;
    let k = inertia_factor;
    let unchanged = ImpactResult {
        velocity_mps,
        spin_radps,
        crater_angle_rad: 0.0,
        restitution: params.restitution(0.0),
        rolled: false,
    };
    if v.z >= 0.0 {
        return unchanged;
    }
    let up = V3::z();
    let horizontal = V3::new(v.x, v.y, 0.0);
    let h = horizontal.norm();
    let speed = v.norm();
    let impact_angle = (-v.z).atan2(h);
    // Tilt towards the incoming ball; none without a horizontal direction. Capped so the impact
    // angle on the tilted plane stays <= 90 deg (the ball never meets the back of the crater).
    let (normal, crater) = if h > 0.0 {
        let t = horizontal / h;
        let crater = params
            .crater_angle_rad(speed, impact_angle)
            .clamp(0.0, std::f64::consts::FRAC_PI_2 - impact_angle);
        (crater.cos() * up - crater.sin() * t, crater)
    } else {
        (up, 0.0)
    };
    let vn = v.dot(&normal); // < 0
    if vn >= 0.0 {
        return unchanged;
    }
    let e = params.restitution(-vn).clamp(0.0, 1.0);
    // Normal impulse per unit mass.
    let jn = -(1.0 + e) * vn * normal;
    // Slip of the contact point (at -r n from the centre), tangential part.
    let contact = v + w.cross(&(-r * normal));
    let slip = contact - contact.dot(&normal) * normal;
    let stick = -slip * (k / (1.0 + k));
    let limit = params.friction_coefficient * jn.norm();
    let (jt, rolled) = if stick.norm() <= limit {
        (stick, true)
    } else {
        (-limit * slip / slip.norm(), false)
    };
    let v_out = v + jn + jt;
    // Angular impulse of the friction at -r n: dw = (-r n x J) / (k r^2) per unit mass.
    let w_out = w - normal.cross(&jt) / (k * r);
    ImpactResult {
        velocity_mps: v_out.into(),
        spin_radps: w_out.into(),
        crater_angle_rad: crater,
        restitution: e,
        rolled,
    }
}

/// [`run_out`] with a general moment-of-inertia factor `I / (m r^2)`, returning an error for
/// non-finite or unphysical input instead of panicking.
pub fn try_run_out(
    params: &RunParams,
    landing: &Landing,
    ball_radius_m: f64,
    ball_mass_kg: f64,
    gravity_mps2: f64,
    inertia_factor: f64,
) -> Result<RunOutcome, RunInputError> {
    let bad = |field: &str, value: f64, rule: &str| {
        Err(RunInputError(ParamViolation::new(field, value, rule)))
    };
    for (name, x) in [
        ("position_m", landing.position_m),
        ("velocity_mps", landing.velocity_mps),
        ("spin_radps", landing.spin_radps),
    ] {
        for (i, c) in x.iter().enumerate() {
            if !c.is_finite() {
                return bad(&format!("landing.{name}[{i}]"), *c, "must be finite");
            }
        }
    }
    if landing.velocity_mps[2] > 0.0 {
        return bad(
            "landing.velocity_mps[2]",
            landing.velocity_mps[2],
            "must be <= 0 (the ball must be moving down or level at landing)",
        );
    }
    for (name, x, rule) in [
        ("ball_radius_m", ball_radius_m, "must be finite and > 0"),
        ("ball_mass_kg", ball_mass_kg, "must be finite and > 0"),
        ("gravity_mps2", gravity_mps2, "must be finite and > 0"),
        ("inertia_factor", inertia_factor, "must be finite and > 0"),
    ] {
        if !(x.is_finite() && x > 0.0) {
            return bad(name, x, rule);
        }
    }
    let start = V3::from(landing.position_m);
    if !params.enabled {
        return Ok(RunOutcome {
            rest_position_m: landing.position_m,
            roll_m: 0.0,
            bounces: 0,
            path: vec![landing.position_m],
        });
    }
    let g = gravity_mps2;
    let r = ball_radius_m;
    let k = inertia_factor;
    let dt = params.path_sample_interval_s;
    let mut path = vec![landing.position_m];
    let mut p = start;
    let mut v = V3::from(landing.velocity_mps);
    let mut w = V3::from(landing.spin_radps);
    let mut bounces = 0;

    // Bounces: impact, then a drag-free hop back to the same height.
    if v.z < 0.0 {
        loop {
            let hit = turf_impact(params, v.into(), w.into(), r, k);
            v = V3::from(hit.velocity_mps);
            w = V3::from(hit.spin_radps);
            let rise = v.z.max(0.0).powi(2) / (2.0 * g);
            if v.z <= 0.0 || rise < params.min_bounce_height_m || bounces >= params.max_bounces {
                v.z = 0.0;
                break;
            }
            let t_hop = 2.0 * v.z / g;
            if dt > 0.0 {
                let n = (t_hop / dt).ceil() as usize;
                for i in 1..n {
                    let t = i as f64 * dt;
                    let q = p + v * t - 0.5 * g * t * t * V3::z();
                    path.push(q.into());
                }
            }
            p += V3::new(v.x, v.y, 0.0) * t_hop;
            path.push(p.into());
            v.z = -v.z;
            bounces += 1;
        }
    }

    // Slide: friction mu m g opposes the contact-point slip s = v - r w x z (horizontal); the
    // slip keeps its direction and shrinks at mu g (1 + 1/k) until the ball rolls.
    let contact_slip = |v: &V3, w: &V3| {
        let s = v - r * w.cross(&V3::z());
        V3::new(s.x, s.y, 0.0)
    };
    let slip = contact_slip(&v, &w);
    let slip_speed = slip.norm();
    let mu = params.friction_coefficient;
    if slip_speed > 0.0 {
        let dir = slip / slip_speed;
        let t_slide = slip_speed / (mu * g * (1.0 + 1.0 / k));
        let a = -mu * g * dir;
        sample_straight(&mut path, p, v, a, t_slide, dt);
        p += v * t_slide + 0.5 * a * t_slide * t_slide;
        v += a * t_slide;
        w += (mu * g / (k * r)) * V3::z().cross(&dir) * t_slide;
        path.push(p.into());
    }

    // Roll: constant deceleration rho g / (1 + k) along the velocity.
    let speed = v.norm();
    if speed > 0.0 {
        let decel = params.rolling_resistance * g / (1.0 + k);
        let t_roll = speed / decel;
        let a = -decel * v / speed;
        sample_straight(&mut path, p, v, a, t_roll, dt);
        p += v * t_roll + 0.5 * a * t_roll * t_roll;
        path.push(p.into());
    }
    let roll = V3::new(p.x - start.x, p.y - start.y, 0.0).norm();
    Ok(RunOutcome {
        rest_position_m: p.into(),
        roll_m: roll,
        bounces,
        path,
    })
}

/// Interior samples of uniformly accelerated motion on the ground, every `dt` over `(0, t_end)`.
fn sample_straight(path: &mut Vec<[f64; 3]>, p: V3, v: V3, a: V3, t_end: f64, dt: f64) {
    if dt > 0.0 {
        let n = (t_end / dt).ceil() as usize;
        for i in 1..n {
            let t = i as f64 * dt;
            path.push((p + v * t + 0.5 * a * t * t).into());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enabled_params() -> RunParams {
        RunParams {
            enabled: true,
            ..RunParams::default()
        }
    }
    use proptest::prelude::*;

    const R: f64 = 0.021335;
    const M: f64 = 0.04593;
    const G: f64 = 9.81;
    const K: f64 = UNIFORM_SPHERE_INERTIA_FACTOR;

    fn energy(v: [f64; 3], w: [f64; 3]) -> f64 {
        let v = V3::from(v);
        let w = V3::from(w);
        0.5 * M * v.norm_squared() + 0.5 * K * M * R * R * w.norm_squared()
    }

    fn landing(speed: f64, descent_deg: f64, backspin_rpm: f64) -> Landing {
        let a = descent_deg.to_radians();
        Landing {
            position_m: [250.0, 0.0, R],
            velocity_mps: [speed * a.cos(), 0.0, -speed * a.sin()],
            spin_radps: [0.0, -backspin_rpm * std::f64::consts::PI / 30.0, 0.0],
        }
    }

    #[test]
    fn default_params_validate_and_round_trip_through_toml() {
        let p = enabled_params();
        p.validate("flight.run").unwrap();
        let text = toml::to_string(&p).unwrap();
        assert_eq!(toml::from_str::<RunParams>(&text).unwrap(), p);
        // Partial files work, typos fail.
        let partial: RunParams = toml::from_str("rolling_resistance = 0.2\n").unwrap();
        assert_eq!(partial.rolling_resistance, 0.2);
        assert_eq!(partial.friction_coefficient, 0.40);
        assert!(toml::from_str::<RunParams>("rolling_resistence = 0.2\n").is_err());
    }

    #[test]
    fn bad_params_are_rejected_naming_field_value_and_rule() {
        let p = RunParams {
            friction_coefficient: -1.0,
            rolling_resistance: 0.0,
            restitution_constant: 1.2,
            min_bounce_height_m: f64::NAN,
            ..enabled_params()
        };
        let m: Vec<String> = p
            .validate("flight.run")
            .unwrap_err()
            .iter()
            .map(|v| v.to_string())
            .collect();
        assert!(
            m.iter()
                .any(|s| s
                    .starts_with("flight.run.friction_coefficient = -1: must be finite and > 0")),
            "{m:?}"
        );
        assert!(m.iter().any(|s| s.starts_with("flight.run.rolling_resistance = 0: must be finite and > 0")), "{m:?}");
        assert!(
            m.iter()
                .any(|s| s.starts_with("flight.run.min_bounce_height_m = NaN")),
            "{m:?}"
        );
        assert!(
            m.iter().any(|s| s.starts_with("flight.run.restitution_constant = 1.2: with the linear and quadratic terms the restitution is 1.2000 at a normal speed of 0.000 m/s")),
            "{m:?}"
        );
    }

    #[test]
    fn restitution_follows_penner_eq5_at_check_points() {
        let p = enabled_params();
        // Hand values of 0.510 - 0.0375 v + 0.000903 v^2.
        assert!((p.restitution(0.0) - 0.510).abs() < 1e-15);
        assert!((p.restitution(5.0) - 0.345075).abs() < 1e-12);
        assert!((p.restitution(10.0) - 0.2253).abs() < 1e-12);
        assert!((p.restitution(20.0) - 0.1212).abs() < 1e-12);
        assert_eq!(p.restitution(25.0), 0.120);
        // Penner's reference impact: theta_c = 15.4 deg exactly.
        let c = p.crater_angle_rad(18.6, 44.4f64.to_radians());
        assert!((c.to_degrees() - 15.4).abs() < 1e-12);
    }

    #[test]
    fn zero_spin_vertical_drop_bounces_straight_up_with_penner_restitution() {
        let p = enabled_params();
        let drop = Landing {
            position_m: [3.0, -2.0, R],
            velocity_mps: [0.0, 0.0, -5.0],
            spin_radps: [0.0; 3],
        };
        let hit = turf_impact(&p, drop.velocity_mps, drop.spin_radps, R, K);
        let e = 0.510 - 0.0375 * 5.0 + 0.000903 * 25.0;
        assert_eq!(hit.crater_angle_rad, 0.0);
        assert!(
            (hit.velocity_mps[2] - e * 5.0).abs() < 1e-12,
            "rebound {:?}",
            hit.velocity_mps
        );
        assert_eq!((hit.velocity_mps[0], hit.velocity_mps[1]), (0.0, 0.0));
        assert_eq!(hit.spin_radps, [0.0; 3]);
        let out = run_out(&p, &drop, R, M, G);
        // Rebound speeds 1.725, 0.773, 0.372 m/s rise 152, 30, 7 mm; the fourth (0.184 m/s, 1.7 mm)
        // is below Penner's 5 mm: three hops.
        assert_eq!(out.bounces, 3);
        assert_eq!(out.roll_m, 0.0);
        assert!(
            out.path.iter().all(|q| q[0] == 3.0 && q[1] == -2.0),
            "straight up and down"
        );
        let apex = out.path.iter().map(|q| q[2]).fold(f64::MIN, f64::max) - R;
        let expected = (e * 5.0f64).powi(2) / (2.0 * G);
        assert!(
            apex <= expected + 1e-12 && apex > expected - 0.002,
            "apex {apex} vs {expected}"
        );
        assert_eq!(out.rest_position_m, drop.position_m);
    }

    #[test]
    fn steep_fast_landing_rolls_less_than_shallow_one_on_default_turf() {
        // Signed run along the target line (a steep landing may spin back behind its pitch mark).
        let p = enabled_params();
        let run = |l: Landing| run_out(&p, &l, R, M, G).rest_position_m[0] - l.position_m[0];
        let shallow = run(landing(22.0, 25.0, 2400.0));
        let tour = run(landing(26.0, 38.0, 2400.0));
        let steep = run(landing(30.0, 55.0, 2400.0));
        assert!(
            steep < tour && tour < shallow,
            "run along +X: steep {steep} tour {tour} shallow {shallow}"
        );
        // Same speed, steeper angle: less run.
        let a = run(landing(26.0, 30.0, 2400.0));
        let b = run(landing(26.0, 45.0, 2400.0));
        assert!(b < a, "45 deg {b} vs 30 deg {a}");
    }

    #[test]
    fn tour_driver_landing_run_reported() {
        // 26 m/s at 38 deg descent, 2400 rpm backspin: the brief expects roughly 10-30 m on a
        // medium fairway. Printed, and only checked to be a finite forward run; the value is
        // reported, not tuned (see docs/run-model.md).
        let p = enabled_params();
        let l = landing(26.0, 38.0, 2400.0);
        let out = run_out(&p, &l, R, M, G);
        let first = turf_impact(&p, l.velocity_mps, l.spin_radps, R, K);
        println!(
            "tour landing: roll {:.2} m, {} hops, rest x = {:.2} m; first impact crater {:.2} deg, \
             e {:.3}, rolled {}, out {:?}",
            out.roll_m,
            out.bounces,
            out.rest_position_m[0],
            first.crater_angle_rad.to_degrees(),
            first.restitution,
            first.rolled,
            first.velocity_mps
        );
        assert!(out.roll_m.is_finite() && out.rest_position_m[0] > l.position_m[0]);
        assert!(out.bounces > 0 && out.bounces < p.max_bounces);
        // Straight landing stays on the line; rest on the ground.
        assert!(out.rest_position_m[1].abs() < 1e-12);
        assert!((out.rest_position_m[2] - R).abs() < 1e-12);
        for q in &out.path {
            assert!(q[2] >= R - 1e-12, "path below the ground: {q:?}");
        }
    }

    #[test]
    fn heavy_backspin_wedge_checks_up_or_spins_back() {
        // Haake/Penner: a high-spin short iron on firm turf stops quickly or comes back.
        let p = enabled_params();
        let l = landing(18.0, 50.0, 9000.0);
        let out = run_out(&p, &l, R, M, G);
        assert!(out.roll_m < 5.0, "wedge ran {} m", out.roll_m);
    }

    #[test]
    fn disabled_run_rests_at_landing() {
        let p = RunParams {
            enabled: false,
            ..enabled_params()
        };
        let l = landing(26.0, 38.0, 2400.0);
        let out = run_out(&p, &l, R, M, G);
        assert_eq!(
            (out.rest_position_m, out.roll_m, out.bounces),
            (l.position_m, 0.0, 0)
        );
    }

    #[test]
    fn bad_landing_is_an_error_naming_the_field() {
        let p = enabled_params();
        let mut l = landing(26.0, 38.0, 2400.0);
        l.spin_radps[1] = f64::NAN;
        let e = try_run_out(&p, &l, R, M, G, K).unwrap_err();
        assert_eq!(
            e.to_string(),
            "run_out: landing.spin_radps[1] = NaN: must be finite"
        );
        let mut up = landing(26.0, 38.0, 2400.0);
        up.velocity_mps[2] = 1.0;
        let e = try_run_out(&p, &up, R, M, G, K).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("run_out: landing.velocity_mps[2] = 1: must be <= 0"));
        let e = try_run_out(&p, &landing(26.0, 38.0, 0.0), -R, M, G, K).unwrap_err();
        assert!(e.to_string().contains("ball_radius_m = -0.021335"));
    }

    #[test]
    fn grazing_landing_with_level_velocity_only_slides_and_rolls() {
        let p = enabled_params();
        let l = Landing {
            position_m: [0.0, 0.0, R],
            velocity_mps: [5.0, 0.0, 0.0],
            spin_radps: [0.0, 5.0 / R, 0.0], // already rolling (topspin along +Y for +X motion)
        };
        let out = run_out(&p, &l, R, M, G);
        // Pure roll: v^2 / (2 (5/7) rho g).
        let expected = 25.0 / (2.0 * (5.0 / 7.0) * 0.131 * G);
        assert_eq!(out.bounces, 0);
        assert!(
            (out.roll_m - expected).abs() < 1e-9,
            "{} vs {expected}",
            out.roll_m
        );
    }

    fn finite_landing() -> impl Strategy<Value = Landing> {
        (
            -80.0..80.0f64,
            -80.0..80.0f64,
            -80.0..0.0f64,
            -1500.0..1500.0f64,
            -1500.0..1500.0f64,
            -1500.0..1500.0f64,
        )
            .prop_map(|(vx, vy, vz, wx, wy, wz)| Landing {
                position_m: [0.0, 0.0, R],
                velocity_mps: [vx, vy, vz],
                spin_radps: [wx, wy, wz],
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn energy_never_increases_through_an_impact(l in finite_landing()) {
            let p = enabled_params();
            let hit = turf_impact(&p, l.velocity_mps, l.spin_radps, R, K);
            let before = energy(l.velocity_mps, l.spin_radps);
            let after = energy(hit.velocity_mps, hit.spin_radps);
            prop_assert!(after <= before * (1.0 + 1e-12) + 1e-15, "energy {} -> {}", before, after);
        }

        #[test]
        fn every_finite_landing_comes_to_rest_on_the_ground(l in finite_landing()) {
            let p = enabled_params();
            let out = run_out(&p, &l, R, M, G);
            prop_assert!(out.bounces <= p.max_bounces);
            prop_assert!(out.rest_position_m.iter().all(|x| x.is_finite()));
            prop_assert!((out.rest_position_m[2] - R).abs() < 1e-9);
            prop_assert!(out.roll_m.is_finite() && out.roll_m >= 0.0);
            prop_assert!(out.path.len() < 1_000_000);
        }
    }
}
