//! Grip kinematics: the grip's 6-DOF motion as a time series (03-club.md, "By grip
//! kinematics"), its CSV format, validation and the cubic-spline trajectory built from it.
//!
//! ## The CSV format
//! One row per instant; a header row names the columns with a unit suffix, as the other CSV
//! inputs of the tool do. Lines starting with `#` are comments (provenance). Columns, in any
//! order:
//!
//! | column | meaning | units accepted |
//! |---|---|---|
//! | `t_s` | time | `_s`, `_ms` |
//! | `x_m`, `y_m`, `z_m` | the grip point (lead hand, on the shaft axis) in the world frame | `_m`, `_mm`, `_in` |
//! | `rot_y_deg`, `rot_x_deg`, `rot_z_deg` | the grip frame's orientation `R_WG = R_Y(rot_y) R_X(rot_x) R_Z(rot_z)` (Y-X-Z Euler angles, 01-conventions.md) | `_deg`, `_rad` |
//!
//! The grip frame `G`: origin at the grip point, `Z_G` along the shaft towards the butt,
//! `X_G` in the plane of `X_C` and `Z_C` of a square head (`golfer::club`). Other columns are
//! ignored with a warning.
//!
//! Rules (each breach names the line, the column and the value): every cell of a required
//! column present, a number and finite; time strictly increasing; no gap: consecutive times
//! at most [`KinematicsRules::max_time_step_s`] apart (default 10 ms); no angle jumping by
//! more than [`KinematicsRules::max_angle_jump_rad`] between rows (90 deg: a wrapped angle,
//! unwrap it); the grip point no faster than [`KinematicsRules::max_speed_mps`] (50 m/s) and
//! the grip frame turning no faster than [`KinematicsRules::max_rotation_rate_radps`]
//! (300 rad/s) between rows (a unit mistake otherwise); at least [`MIN_ROWS`] rows.

use std::io::{Read, Write};
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use crate::error::{ValidationError, Violation};
use crate::multibody::spatial::axis_angle;
use crate::multibody::{MultibodyError, PoseSpline, PoseSplineDescription, PoseTrajectory};
use crate::units::M_PER_IN;

/// The fewest rows a grip-kinematics file may have (a cubic spline through fewer points is
/// not a motion worth simulating).
pub const MIN_ROWS: usize = 4;

/// The canonical column names, in file order.
pub const COLUMNS: [&str; 7] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "rot_y_deg",
    "rot_x_deg",
    "rot_z_deg",
];

/// Limits a grip-kinematics series must respect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicsRules {
    /// Largest time step between consecutive rows [s]; a larger one is a gap. Default 0.01:
    /// a swing's grip turns at up to about 40 rad/s, so 10 ms is 0.4 rad per knot, where a
    /// cubic spline still follows it (spline error `~ h^4` of the motion's fourth derivative).
    pub max_time_step_s: f64,
    /// Largest change of an Euler angle between consecutive rows [rad]. Default `pi/2`: more
    /// is a wrap-around (-179 deg to +179 deg), which the spline would turn into a spin.
    pub max_angle_jump_rad: f64,
    /// Largest mean speed of the grip point between consecutive rows [m/s]. Default 50:
    /// more than three times the 14.8 m/s of the shipped example, itself the grip of a swing
    /// faster than any golfer's (docs/shaft.md); a faster grip is a unit mistake (millimetres
    /// in a `_m` column) or a typing error.
    pub max_speed_mps: f64,
    /// Largest mean rotation rate of the grip frame between consecutive rows [rad/s] (the
    /// angle of the relative rotation over the time step, free of the Euler angles'
    /// singularity). Default 300: more than four times the example's 65 rad/s.
    pub max_rotation_rate_radps: f64,
}

impl Default for KinematicsRules {
    fn default() -> Self {
        Self {
            max_time_step_s: 0.01,
            max_angle_jump_rad: std::f64::consts::FRAC_PI_2,
            max_speed_mps: 50.0,
            max_rotation_rate_radps: 300.0,
        }
    }
}

/// `R_WG = R_Y(a) R_X(b) R_Z(c)` of Y-X-Z Euler angles `[a, b, c]`, with the elementary
/// rotations of the pose spline that will follow the motion ([`axis_angle`]).
fn rotation_yxz(e: &[f64; 3]) -> Matrix3<f64> {
    axis_angle(&Vector3::y(), e[0])
        * axis_angle(&Vector3::x(), e[1])
        * axis_angle(&Vector3::z(), e[2])
}

/// Why a grip-kinematics file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The file could not be opened or read.
    #[error("{file}: {source}")]
    Io {
        /// The file's name.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The CSV is malformed.
    #[error("{file}: {source}")]
    Csv {
        /// The file's name.
        file: String,
        /// The cause.
        source: csv::Error,
    },
    /// The content breaks a rule (every breach found is listed).
    #[error("{0}")]
    Invalid(#[from] ValidationError),
}

/// A grip-kinematics time series, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct GripKinematics {
    /// Times [s], strictly increasing.
    pub times_s: Vec<f64>,
    /// Grip point in the world [m].
    pub positions_m: Vec<[f64; 3]>,
    /// `R_WG` as Y-X-Z Euler angles `(rot_y, rot_x, rot_z)` [rad], continuous (unwrapped).
    pub euler_yxz_rad: Vec<[f64; 3]>,
}

/// The quantity a column gives and the factor from its unit to SI.
fn column_kind(name: &str) -> Option<(usize, f64)> {
    let (base, suffix) = name.rsplit_once('_')?;
    let index = match base {
        "t" => 0,
        "x" => 1,
        "y" => 2,
        "z" => 3,
        "rot_y" => 4,
        "rot_x" => 5,
        "rot_z" => 6,
        _ => return None,
    };
    let factor = match (index, suffix) {
        (0, "s") => 1.0,
        (0, "ms") => 1e-3,
        (1..=3, "m") => 1.0,
        (1..=3, "mm") => 1e-3,
        (1..=3, "in") => M_PER_IN,
        (4..=6, "deg") => std::f64::consts::PI / 180.0,
        (4..=6, "rad") => 1.0,
        _ => return None,
    };
    Some((index, factor))
}

impl GripKinematics {
    /// Reads and validates a CSV file (format in the module documentation). Returns the
    /// series and warnings (ignored columns).
    pub fn from_csv_path(
        path: &Path,
        rules: &KinematicsRules,
    ) -> Result<(Self, Vec<String>), KinematicsError> {
        let file = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|source| KinematicsError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_csv_reader(std::io::BufReader::new(f), &file, rules)
    }

    /// Reads and validates CSV text from `reader`; `file` names it in messages.
    pub fn from_csv_reader<R: Read>(
        reader: R,
        file: &str,
        rules: &KinematicsRules,
    ) -> Result<(Self, Vec<String>), KinematicsError> {
        let csv_err = |source| KinematicsError::Csv {
            file: file.to_string(),
            source,
        };
        let mut csv = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(reader);
        let header = csv.headers().map_err(csv_err)?.clone();
        let header_line = csv.position().line();
        let mut warnings = Vec::new();
        let mut violations = Vec::new();
        // columns[k] = (index in the record, factor, name as written)
        let mut columns: [Option<(usize, f64, String)>; 7] = Default::default();
        for (i, name) in header.iter().enumerate() {
            match column_kind(name) {
                Some((k, factor)) => {
                    if let Some((_, _, other)) = &columns[k] {
                        violations.push(Violation::new(
                            format!("{file} header, column {name}"),
                            name,
                            format!("gives the same quantity as column {other}"),
                        ));
                    } else {
                        columns[k] = Some((i, factor, name.to_string()));
                    }
                }
                None => warnings.push(format!(
                    "{file}: column {name:?} is not a grip-kinematics quantity; ignored"
                )),
            }
        }
        let missing: Vec<&str> = (0..7)
            .filter(|&k| columns[k].is_none())
            .map(|k| COLUMNS[k])
            .collect();
        if !missing.is_empty() {
            violations.push(Violation::new(
                format!("{file} header (line {header_line})"),
                header.iter().collect::<Vec<_>>().join(","),
                format!(
                    "missing column(s) {} (other units: t_ms, x_mm, x_in, rot_y_rad, ...)",
                    missing.join(", ")
                ),
            ));
            return Err(ValidationError { violations }.into());
        }
        let columns: Vec<(usize, f64, String)> = columns.into_iter().flatten().collect();
        let mut out = GripKinematics {
            times_s: Vec::new(),
            positions_m: Vec::new(),
            euler_yxz_rad: Vec::new(),
        };
        let mut lines = Vec::new();
        for record in csv.records() {
            let record = record.map_err(csv_err)?;
            let line = record.position().map_or(0, |p| p.line());
            let mut row = [0.0; 7];
            let mut ok = true;
            for (k, (i, factor, name)) in columns.iter().enumerate() {
                let at = format!("{file} line {line}, column {name}");
                match record.get(*i).filter(|s| !s.is_empty()) {
                    None => {
                        violations.push(Violation::new(at, "(empty)", "a value is missing"));
                        ok = false;
                    }
                    Some(cell) => match cell.parse::<f64>() {
                        Ok(x) if x.is_finite() => row[k] = x * factor,
                        Ok(x) => {
                            violations.push(Violation::new(at, x, "must be finite"));
                            ok = false;
                        }
                        Err(_) => {
                            violations.push(Violation::new(at, cell, "is not a number"));
                            ok = false;
                        }
                    },
                }
            }
            if !ok {
                continue;
            }
            if let (Some(&t_prev), Some(&prev_line)) = (out.times_s.last(), lines.last()) {
                let at = format!("{file} line {line}, column {}", columns[0].2);
                let (t, f) = (row[0], columns[0].1);
                if t <= t_prev {
                    violations.push(Violation::new(
                        at,
                        t / f,
                        format!(
                            "time must increase: the previous row (line {prev_line}) has {}",
                            t_prev / f
                        ),
                    ));
                } else if t - t_prev > rules.max_time_step_s {
                    violations.push(Violation::new(
                        at,
                        t / f,
                        format!(
                            "a gap of {:.6} s after line {prev_line} ({}): the largest time step \
                             allowed is {} s",
                            t - t_prev,
                            t_prev / f,
                            rules.max_time_step_s
                        ),
                    ));
                }
                let prev = out.euler_yxz_rad.last().expect("rows are pushed together");
                let dt = t - t_prev;
                if dt > 0.0 {
                    let p0 = out.positions_m.last().expect("rows are pushed together");
                    let dp = [row[1] - p0[0], row[2] - p0[1], row[3] - p0[2]];
                    let speed = dp.iter().map(|d| d * d).sum::<f64>().sqrt() / dt;
                    if speed > rules.max_speed_mps {
                        violations.push(Violation::new(
                            format!("{file} line {line}, columns x, y, z"),
                            format!("{:?}", [row[1], row[2], row[3]]),
                            format!(
                                "the grip moves at {speed:.4e} m/s from line {prev_line} (more \
                                 than {} m/s): millimetres in a _m column, or a typing error?",
                                rules.max_speed_mps
                            ),
                        ));
                    }
                    let e = [row[4], row[5], row[6]];
                    let relative = rotation_yxz(prev).transpose() * rotation_yxz(&e);
                    let turn = ((relative.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
                    if turn / dt > rules.max_rotation_rate_radps {
                        violations.push(Violation::new(
                            format!("{file} line {line}, columns rot_y, rot_x, rot_z"),
                            format!("{:?} deg", e.map(f64::to_degrees)),
                            format!(
                                "the grip frame turns at {:.4e} rad/s from line {prev_line} \
                                 (more than {} rad/s): degrees in a _rad column, or a typing \
                                 error?",
                                turn / dt,
                                rules.max_rotation_rate_radps
                            ),
                        ));
                    }
                }
                for a in 0..3 {
                    let jump = row[4 + a] - prev[a];
                    if jump.abs() > rules.max_angle_jump_rad {
                        let f = columns[4 + a].1;
                        violations.push(Violation::new(
                            format!("{file} line {line}, column {}", columns[4 + a].2),
                            row[4 + a] / f,
                            format!(
                                "jumps by {:.1} deg from line {prev_line} (more than {:.1} deg): \
                                 a wrapped angle? give a continuous (unwrapped) series",
                                jump.to_degrees(),
                                rules.max_angle_jump_rad.to_degrees()
                            ),
                        ));
                    }
                }
            }
            out.times_s.push(row[0]);
            out.positions_m.push([row[1], row[2], row[3]]);
            out.euler_yxz_rad.push([row[4], row[5], row[6]]);
            lines.push(line);
        }
        if violations.is_empty() && out.times_s.len() < MIN_ROWS {
            violations.push(Violation::new(
                file.to_string(),
                format!("{} data rows", out.times_s.len()),
                format!("at least {MIN_ROWS} rows are needed"),
            ));
        }
        if !violations.is_empty() {
            return Err(ValidationError { violations }.into());
        }
        Ok((out, warnings))
    }

    /// Writes the series as CSV in the canonical columns (`t_s, x_m, ..., rot_z_deg`), after
    /// `comment` lines (each prefixed by `# `). Values to 1e-12 relative (17 significant
    /// digits are not needed; 13 keep round trips well below spline errors).
    pub fn write_csv(&self, out: &mut dyn Write, comment: &[&str]) -> std::io::Result<()> {
        for c in comment {
            writeln!(out, "# {c}")?;
        }
        writeln!(out, "{}", COLUMNS.join(","))?;
        for k in 0..self.times_s.len() {
            let p = self.positions_m[k];
            let e = self.euler_yxz_rad[k].map(f64::to_degrees);
            writeln!(
                out,
                "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
                self.times_s[k], p[0], p[1], p[2], e[0], e[1], e[2]
            )?;
        }
        Ok(())
    }

    /// A series from samples `(t, position, Euler angles)`: skips samples whose time does
    /// not exceed the previous one (duplicated event instants) and unwraps the angles
    /// (adds multiples of `2 pi` so that consecutive values differ by less than `pi`).
    pub fn from_samples(samples: impl IntoIterator<Item = (f64, [f64; 3], [f64; 3])>) -> Self {
        let mut out = GripKinematics {
            times_s: Vec::new(),
            positions_m: Vec::new(),
            euler_yxz_rad: Vec::new(),
        };
        let two_pi = 2.0 * std::f64::consts::PI;
        for (t, p, mut e) in samples {
            if out.times_s.last().is_some_and(|&last| t <= last) {
                continue;
            }
            if let Some(prev) = out.euler_yxz_rad.last() {
                for a in 0..3 {
                    e[a] -= two_pi * ((e[a] - prev[a]) / two_pi).round();
                }
            }
            out.times_s.push(t);
            out.positions_m.push(p);
            out.euler_yxz_rad.push(e);
        }
        out
    }

    /// The grip motion of a simulated golfer swing (`golfer::swing`): the grip point and
    /// `R_WG` of every recorded sample, angles unwrapped.
    pub fn from_swing(swing: &crate::golfer::swing::Swing) -> Self {
        Self::from_samples(
            swing
                .samples
                .iter()
                .map(|s| (s.t_s, s.grip_m, s.grip_euler_yxz_rad)),
        )
    }

    /// Samples a smooth trajectory (of the grip frame in the world) at `t0, t0 + dt, ...,
    /// t1`.
    pub fn from_trajectory(trajectory: &dyn PoseTrajectory, t0: f64, t1: f64, dt: f64) -> Self {
        let n = ((t1 - t0) / dt).round().max(1.0) as usize;
        Self::from_samples((0..=n).map(|k| {
            let t = t0 + (t1 - t0) * k as f64 / n as f64;
            let s = trajectory.sample(t);
            (
                t,
                s.position_m.into(),
                crate::golfer::swing::euler_yxz(&s.rotation),
            )
        }))
    }

    /// First and last time [s].
    pub fn time_span_s(&self) -> (f64, f64) {
        (
            self.times_s[0],
            *self.times_s.last().expect("validated: >= MIN_ROWS rows"),
        )
    }

    /// The spline description (for a serialisable prescribed joint).
    pub fn spline_description(&self) -> PoseSplineDescription {
        PoseSplineDescription {
            times_s: self.times_s.clone(),
            positions_m: self.positions_m.clone(),
            euler_yxz_rad: self.euler_yxz_rad.clone(),
        }
    }

    /// Natural cubic splines through the positions and Euler angles: continuous
    /// accelerations (03-club.md).
    pub fn spline(&self) -> Result<PoseSpline, MultibodyError> {
        PoseSpline::new("grip_kinematics", &self.spline_description())
    }
}
