//! Muscle torque generators (02-golfer.md): a smoothed MacKenzie-Sprigings isometric
//! activation times a continuous torque-velocity scaling (Hill's concentric branch, van Soest's
//! eccentric branch in the same parameters).
//!
//! Isometric torque (magnitude):
//!
//! ```text
//! T_iso(t) = T_max [ (1 - exp(-(t - t_on)/tau_act))^n H(t - t_on)
//!                  - (1 - exp(-(t - t_off)/tau_deact))^n H(t - t_off) ]
//! ```
//!
//! Torque-velocity factor `f(w)`, `w` the generator's rate of shortening (the joint velocity
//! in the generator's own direction):
//!
//! ```text
//! f(w) = (w_max - w) / (w_max + G w)                                         w >= 0
//! f(w) = ((1 - Tr) w_max + S w Tr (G + 1)) / ((1 - Tr) w_max + S w (G + 1))   w <  0
//! ```
//!
//! Properties (tested): `f(0) = 1` from both sides; the slopes at `w = 0` are
//! `-(1 + G)/w_max` (concentric) and `-S (1 + G)/w_max` (eccentric), so the slope is
//! continuous only for `S = 1` (S is by definition their ratio); `f(w_max) = 0`;
//! `f -> Tr` as `w -> -inf`; the eccentric denominator is negative for every `w < 0` when
//! `Tr > 1`, `S > 0`, `G > -1` (no singularity). For `w > w_max` the concentric branch is
//! negative (the generator brakes) unless clamping is enabled.
//!
//! The joint torque of a generator with direction `d` (`+1` downswing, `-1` backswing) is
//! `d T_iso(t) f(d dq/dt)`.
//!
//! A generator whose switch-off time is not later than its switch-on time never switches on
//! and produces no torque at all (some timing bounds overlap, e.g. `a_on_down_s` and
//! `a_off_down_s`).
//!
//! With `tau_act <= tau_deact` (validated) the isometric torque is never negative: for
//! `t > t_off`, `(t - t_off)/tau_deact < (t - t_on)/tau_act`, so the release term never
//! exceeds the onset term.
//!
//! Everything here is allocation-free; the functions run inside the integrator.

use serde::{Deserialize, Serialize};

use super::timing::{SwitchTimes, SwitchingSchedule};
use super::{Dof, Phase};
use crate::error::Validator;
use crate::multibody::JointTorqueLaw;

/// Parameters of one degree of freedom's downswing generator (the backswing generator uses
/// the same values scaled by [`GeneratorTable`]'s backswing factors).
///
/// In a file, a row that is given must name `max_torque_nm` and `max_velocity_radps` (they
/// differ between rows); the other columns default to the values common to every row of
/// 02-golfer.md's table. (A row-wide default would silently take another row's values.)
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorParams {
    /// Maximum isometric torque `T_max` [N m], > 0. Required in a given row.
    pub max_torque_nm: f64,
    /// Activation time constant `tau_act` [ms], > 0 and <= `tau_deact_ms`. Default 20.
    #[serde(default = "default_tau_act_ms")]
    pub tau_act_ms: f64,
    /// Deactivation time constant `tau_deact` [ms], > 0. Default 40.
    #[serde(default = "default_tau_deact_ms")]
    pub tau_deact_ms: f64,
    /// Maximum angular velocity `w_max` [rad/s], > 0. Required in a given row.
    pub max_velocity_radps: f64,
    /// Exponent `n` of the smoothed exponentials [-], >= 1. Default 3.
    #[serde(default = "default_exponent")]
    pub activation_exponent: f64,
    /// Hill shape factor `G` (Gamma) [-], > 0. Default 3.
    #[serde(default = "default_shape_factor")]
    pub shape_factor: f64,
    /// Slope factor `S` [-]: eccentric to concentric slope at `w = 0`, > 0. Default 2.
    #[serde(default = "default_slope_factor")]
    pub slope_factor: f64,
    /// Ratio `Tr` of the maximum eccentric to the isometric torque [-], > 1 (the eccentric
    /// branch is singularity-free only then). Default 1.5.
    #[serde(default = "default_eccentric_ratio")]
    pub eccentric_ratio: f64,
}

const fn default_tau_act_ms() -> f64 {
    20.0
}
const fn default_tau_deact_ms() -> f64 {
    40.0
}
const fn default_exponent() -> f64 {
    3.0
}
const fn default_shape_factor() -> f64 {
    3.0
}
const fn default_slope_factor() -> f64 {
    2.0
}
const fn default_eccentric_ratio() -> f64 {
    1.5
}

impl GeneratorParams {
    /// A row of 02-golfer.md's table with the common columns (tau 20/40 ms, n 3, G 3, S 2,
    /// Tr 1.5).
    pub const fn row(max_torque_nm: f64, max_velocity_radps: f64) -> Self {
        Self {
            max_torque_nm,
            tau_act_ms: default_tau_act_ms(),
            tau_deact_ms: default_tau_deact_ms(),
            max_velocity_radps,
            activation_exponent: default_exponent(),
            shape_factor: default_shape_factor(),
            slope_factor: default_slope_factor(),
            eccentric_ratio: default_eccentric_ratio(),
        }
    }

    /// Checks the ranges named in the field docs.
    pub fn validate(&self, path: &str, v: &mut Validator) {
        v.greater(&format!("{path}.max_torque_nm"), self.max_torque_nm, 0.0);
        v.greater(&format!("{path}.tau_act_ms"), self.tau_act_ms, 0.0);
        v.greater(&format!("{path}.tau_deact_ms"), self.tau_deact_ms, 0.0);
        if self.tau_act_ms.is_finite()
            && self.tau_deact_ms.is_finite()
            && self.tau_act_ms > self.tau_deact_ms
        {
            v.push(
                format!("{path}.tau_act_ms"),
                self.tau_act_ms,
                format!(
                    "must be <= tau_deact_ms = {} (else the isometric torque turns negative \
                     after switch-off)",
                    self.tau_deact_ms
                ),
            );
        }
        v.greater(
            &format!("{path}.max_velocity_radps"),
            self.max_velocity_radps,
            0.0,
        );
        v.at_least(
            &format!("{path}.activation_exponent"),
            self.activation_exponent,
            1.0,
        );
        v.greater(&format!("{path}.shape_factor"), self.shape_factor, 0.0);
        v.greater(&format!("{path}.slope_factor"), self.slope_factor, 0.0);
        v.greater(
            &format!("{path}.eccentric_ratio"),
            self.eccentric_ratio,
            1.0,
        );
    }
}

/// The five generator rows and the backswing scaling (02-golfer.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorTable {
    /// Pelvis rotation. Default T_max 250 N m, w_max 30 rad/s.
    pub pelvis: GeneratorParams,
    /// Torso rotation. Default T_max 200 N m, w_max 30 rad/s.
    pub torso: GeneratorParams,
    /// Shoulder: `T_max` is the total `T_s`, split between the horizontal and vertical
    /// components by the timing variable `r`. Default T_max 160 N m, w_max 60 rad/s.
    pub shoulder: GeneratorParams,
    /// Arm (forearm rotation). Default T_max 60 N m, w_max 60 rad/s.
    pub arm: GeneratorParams,
    /// Wrist. Default T_max 90 N m, w_max 60 rad/s.
    pub wrist: GeneratorParams,
    /// Backswing generators' torque as a fraction of the downswing's [-]. Default 0.65
    /// (02-golfer.md: gives the 3:1 tempo with the velocity factor).
    pub backswing_torque_factor: f64,
    /// Backswing generators' `w_max` as a fraction of the downswing's [-]. Default 0.07.
    pub backswing_velocity_factor: f64,
    /// Clamp the concentric branch at zero for `w > w_max` (a muscle cannot push backwards).
    /// Default false: the reference's formula as written (the generator brakes).
    pub clamp_concentric_at_zero: bool,
}

impl Default for GeneratorTable {
    fn default() -> Self {
        Self {
            pelvis: GeneratorParams::row(250.0, 30.0),
            torso: GeneratorParams::row(200.0, 30.0),
            shoulder: GeneratorParams::row(160.0, 60.0),
            arm: GeneratorParams::row(60.0, 60.0),
            wrist: GeneratorParams::row(90.0, 60.0),
            backswing_torque_factor: 0.65,
            backswing_velocity_factor: 0.07,
            clamp_concentric_at_zero: false,
        }
    }
}

impl GeneratorTable {
    /// Checks every row and the factors (> 0).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        self.pelvis.validate(&format!("{path}.pelvis"), v);
        self.torso.validate(&format!("{path}.torso"), v);
        self.shoulder.validate(&format!("{path}.shoulder"), v);
        self.arm.validate(&format!("{path}.arm"), v);
        self.wrist.validate(&format!("{path}.wrist"), v);
        v.greater(
            &format!("{path}.backswing_torque_factor"),
            self.backswing_torque_factor,
            0.0,
        );
        v.greater(
            &format!("{path}.backswing_velocity_factor"),
            self.backswing_velocity_factor,
            0.0,
        );
    }

    /// The row that drives `dof` (both shoulder components use the shoulder row).
    pub fn row(&self, dof: Dof) -> &GeneratorParams {
        match dof {
            Dof::Pelvis => &self.pelvis,
            Dof::Torso => &self.torso,
            Dof::ShoulderHorizontal | Dof::ShoulderVertical => &self.shoulder,
            Dof::Forearm => &self.arm,
            Dof::Wrist => &self.wrist,
        }
    }
}

/// Past this many time constants `1 - exp(-x/tau)` is 1 in double precision
/// (`exp(-40) = 4.2e-18`, below half an ulp of 1), so the onset term is exactly 1.
const SATURATED_TIME_CONSTANTS: f64 = 40.0;

/// The onset term `(1 - exp(-x/tau))^n H(x)`.
#[inline]
fn onset(x_s: f64, tau_s: f64, n: f64) -> f64 {
    if x_s <= 0.0 {
        0.0
    } else if x_s > SATURATED_TIME_CONSTANTS * tau_s {
        // The value the formula gives there, without the exponential.
        1.0
    } else {
        let base = -(-x_s / tau_s).exp_m1();
        // An integer exponent (the default 3) by multiplication: the same value to an ulp
        // or two, about a tenth of the cost of `powf` (called 24 times an evaluation).
        if n.fract() == 0.0 && (1.0..=16.0).contains(&n) {
            base.powi(n as i32)
        } else {
            base.powf(n)
        }
    }
}

/// The isometric activation `T_iso(t) / T_max` [-]: 0 before `on_s`, rising towards 1,
/// falling back towards 0 after `off_s`. Identically 0 when `off_s <= on_s` (the generator
/// never switches on).
#[inline]
pub fn activation(
    t_s: f64,
    switch: &SwitchTimes,
    tau_act_s: f64,
    tau_deact_s: f64,
    exponent: f64,
) -> f64 {
    if switch.off_s <= switch.on_s {
        return 0.0;
    }
    onset(t_s - switch.on_s, tau_act_s, exponent) - onset(t_s - switch.off_s, tau_deact_s, exponent)
}

/// The torque-velocity law's parameters, in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueVelocity {
    /// `w_max` [rad/s].
    pub max_velocity_radps: f64,
    /// `G` [-].
    pub shape_factor: f64,
    /// `S` [-].
    pub slope_factor: f64,
    /// `Tr` [-].
    pub eccentric_ratio: f64,
    /// Clamp the concentric branch at zero.
    pub clamp_concentric_at_zero: bool,
}

impl TorqueVelocity {
    /// The scaling factor `f(w)` for a rate of shortening `w` [rad/s] (see the module docs).
    #[inline]
    pub fn factor(&self, w_radps: f64) -> f64 {
        let wm = self.max_velocity_radps;
        let g = self.shape_factor;
        if w_radps >= 0.0 {
            let f = (wm - w_radps) / (wm + g * w_radps);
            if self.clamp_concentric_at_zero {
                f.max(0.0)
            } else {
                f
            }
        } else {
            let tr = self.eccentric_ratio;
            let a = (1.0 - tr) * wm;
            let c = self.slope_factor * w_radps * (g + 1.0);
            (a + c * tr) / (a + c)
        }
    }
}

/// The shoulder split: `T_s,h = sqrt(T_s^2 / (1 + r^2))`, `T_s,v = r T_s,h` (magnitudes;
/// `T_s,h^2 + T_s,v^2 = T_s^2`). Returns `(horizontal, vertical)` [N m].
#[inline]
pub fn shoulder_split(total_nm: f64, ratio: f64) -> (f64, f64) {
    let horizontal = (total_nm * total_nm / (1.0 + ratio * ratio)).sqrt();
    (horizontal, ratio * horizontal)
}

/// One compiled generator: a joint-torque law of time and joint velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleGenerator {
    /// `+1` for a downswing generator, `-1` for a backswing one.
    pub direction: f64,
    /// Maximum isometric torque magnitude [N m] (after backswing scaling and the shoulder
    /// split).
    pub max_torque_nm: f64,
    /// [s].
    pub tau_act_s: f64,
    /// [s].
    pub tau_deact_s: f64,
    /// `n` [-].
    pub exponent: f64,
    /// Torque-velocity law (after backswing scaling of `w_max`).
    pub torque_velocity: TorqueVelocity,
    /// Switching times.
    pub switch: SwitchTimes,
}

impl MuscleGenerator {
    /// The generator for `dof` in `phase` from its table row, with `max_torque_nm` the
    /// downswing magnitude already split for the shoulder.
    pub fn new(
        table: &GeneratorTable,
        dof: Dof,
        phase: Phase,
        downswing_max_torque_nm: f64,
        switch: SwitchTimes,
    ) -> Self {
        let row = table.row(dof);
        let (direction, torque_factor, velocity_factor) = match phase {
            Phase::Backswing => (
                -1.0,
                table.backswing_torque_factor,
                table.backswing_velocity_factor,
            ),
            Phase::Downswing => (1.0, 1.0, 1.0),
        };
        Self {
            direction,
            max_torque_nm: downswing_max_torque_nm * torque_factor,
            tau_act_s: row.tau_act_ms * 1e-3,
            tau_deact_s: row.tau_deact_ms * 1e-3,
            exponent: row.activation_exponent,
            torque_velocity: TorqueVelocity {
                max_velocity_radps: row.max_velocity_radps * velocity_factor,
                shape_factor: row.shape_factor,
                slope_factor: row.slope_factor,
                eccentric_ratio: row.eccentric_ratio,
                clamp_concentric_at_zero: table.clamp_concentric_at_zero,
            },
            switch,
        }
    }

    /// Isometric torque magnitude `T_iso(t)` [N m] (>= 0).
    #[inline]
    pub fn isometric_torque_nm(&self, t_s: f64) -> f64 {
        self.max_torque_nm * self.activation(t_s)
    }

    /// Signed joint torque [N m] at time `t_s` and joint velocity `dq_radps` (positive =
    /// downswing direction).
    #[inline]
    pub fn torque_nm(&self, t_s: f64, dq_radps: f64) -> f64 {
        self.torque_at_activation_nm(self.activation(t_s), dq_radps)
    }

    /// The activation `T_iso(t) / T_max` [-] at `t_s`.
    #[inline]
    pub fn activation(&self, t_s: f64) -> f64 {
        activation(
            t_s,
            &self.switch,
            self.tau_act_s,
            self.tau_deact_s,
            self.exponent,
        )
    }

    /// Whether `other` has the same activation at every instant (the same switching times,
    /// time constants and exponent), so that one evaluation serves both.
    pub fn shares_activation_with(&self, other: &MuscleGenerator) -> bool {
        self.switch == other.switch
            && self.tau_act_s == other.tau_act_s
            && self.tau_deact_s == other.tau_deact_s
            && self.exponent == other.exponent
    }

    /// [`MuscleGenerator::torque_nm`] from the activation `a` [-] at that instant.
    #[inline]
    pub fn torque_at_activation_nm(&self, a: f64, dq_radps: f64) -> f64 {
        let iso = self.max_torque_nm * a;
        if iso == 0.0 {
            return 0.0;
        }
        self.direction * iso * self.torque_velocity.factor(self.direction * dq_radps)
    }

    /// The generator as a joint-torque law `(t, q, dq/dt) -> torque` for the multibody
    /// engine's `JointTorque` force element.
    pub fn joint_torque_law(&self) -> Box<JointTorqueLaw> {
        let g = *self;
        Box::new(move |t, _q, dq| g.torque_nm(t, dq))
    }
}

/// The twelve generators, indexed `[dof][phase]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeneratorSet {
    /// `generators[dof.index()][phase.index()]`.
    pub generators: [[MuscleGenerator; 2]; 6],
}

impl GeneratorSet {
    /// Compiles the table with a switching schedule and the shoulder torque ratio `r`.
    pub fn new(table: &GeneratorTable, schedule: &SwitchingSchedule, shoulder_ratio: f64) -> Self {
        let (sh, sv) = shoulder_split(table.shoulder.max_torque_nm, shoulder_ratio);
        let make = |dof: Dof, phase: Phase| {
            let t_max = match dof {
                Dof::ShoulderHorizontal => sh,
                Dof::ShoulderVertical => sv,
                _ => table.row(dof).max_torque_nm,
            };
            MuscleGenerator::new(table, dof, phase, t_max, schedule.get(dof, phase))
        };
        let generators = Dof::ALL.map(|d| [make(d, Phase::Backswing), make(d, Phase::Downswing)]);
        Self { generators }
    }

    /// One generator.
    pub fn get(&self, dof: Dof, phase: Phase) -> &MuscleGenerator {
        &self.generators[dof.index()][phase.index()]
    }

    /// The sum of the two generators of `dof` [N m].
    #[inline]
    pub fn torque_nm(&self, dof: Dof, t_s: f64, dq_radps: f64) -> f64 {
        let [back, down] = &self.generators[dof.index()];
        back.torque_nm(t_s, dq_radps) + down.torque_nm(t_s, dq_radps)
    }
}
