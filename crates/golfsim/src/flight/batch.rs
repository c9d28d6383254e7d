//! Batch flights from a launch-monitor style CSV: one launch a row, columns named like the
//! command-line options with a unit suffix (`ball_speed_mps` or `ball_speed_mph` or
//! `ball_speed_kmh`, `launch_angle_deg`, `azimuth_deg`, `backspin_rpm`, `sidespin_rpm`, or
//! `spin_rpm` with `spin_axis_deg`, optionally `launch_height_m`, `rifle_spin_rpm`), evaluated
//! in parallel. A bad row is reported with its line number and does not stop the others.

use std::io::Read;

use nalgebra::Vector3;
use serde_json::json;

use super::{FlightModel, FlightOutcome, Launch, LaunchState, Sampling};
use crate::parallel::{par_map, BatchControl, Interrupted};
use crate::units::{column_suffix_factor, Quantity, M_PER_YD};

/// One input row: its line number in the file (1 is the header) and the launch it describes
/// or why it could not be read.
#[derive(Clone, Debug, PartialEq)]
pub struct LaunchRow {
    /// Line number in the file (the header is line 1).
    pub line: usize,
    /// The value of an `id`, `shot` or `name` column, passed through to the output.
    pub id: Option<String>,
    /// The launch and the ball centre's height above the ground [m], or the error.
    pub launch: Result<(Launch, Option<f64>), String>,
}

/// A problem with the file as a whole (unreadable, no usable header).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The CSV could not be parsed at all.
    #[error("launch file: {0}")]
    Csv(#[from] csv::Error),
    /// The header lacks a required column or has conflicting ones.
    #[error("launch file header: {0}")]
    Header(String),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    BallSpeed,
    LaunchAngle,
    Azimuth,
    Backspin,
    Sidespin,
    RifleSpin,
    Spin,
    SpinAxis,
    LaunchHeight,
}

impl Field {
    fn from_stem(stem: &str) -> Option<(Field, Quantity)> {
        Some(match stem {
            "ball_speed" => (Field::BallSpeed, Quantity::Speed),
            "launch_angle" => (Field::LaunchAngle, Quantity::AngleDeg),
            "azimuth" => (Field::Azimuth, Quantity::AngleDeg),
            "backspin" => (Field::Backspin, Quantity::SpinRpm),
            "sidespin" => (Field::Sidespin, Quantity::SpinRpm),
            "rifle_spin" => (Field::RifleSpin, Quantity::SpinRpm),
            "spin" => (Field::Spin, Quantity::SpinRpm),
            "spin_axis" => (Field::SpinAxis, Quantity::AngleDeg),
            "launch_height" => (Field::LaunchHeight, Quantity::Length),
            _ => return None,
        })
    }
}

/// The columns a header maps to, and warnings about the columns it ignores.
struct Columns {
    fields: Vec<(usize, Field, f64, String)>,
    id: Option<usize>,
    ignored: Vec<String>,
}

fn map_header(header: &csv::StringRecord) -> Result<Columns, BatchError> {
    let mut fields: Vec<(usize, Field, f64, String)> = Vec::new();
    let mut id = None;
    let mut ignored = Vec::new();
    for (i, name) in header.iter().enumerate() {
        let name = name.trim();
        let lower = name.to_ascii_lowercase();
        if matches!(lower.as_str(), "id" | "shot" | "name") {
            id = Some(i);
            continue;
        }
        let parsed = lower.rsplit_once('_').and_then(|(stem, suffix)| {
            let (field, quantity) = Field::from_stem(stem)?;
            let (unit_quantity, factor) = column_suffix_factor(suffix)?;
            (unit_quantity == quantity).then_some((field, factor))
        });
        match parsed {
            Some((field, factor)) => {
                if let Some((_, _, _, other)) = fields.iter().find(|f| f.1 == field) {
                    return Err(BatchError::Header(format!(
                        "columns {other:?} and {name:?} give the same quantity"
                    )));
                }
                fields.push((i, field, factor, name.to_string()));
            }
            None => ignored.push(name.to_string()),
        }
    }
    let has = |f: Field| fields.iter().any(|c| c.1 == f);
    let mut missing = Vec::new();
    if !has(Field::BallSpeed) {
        missing.push("ball_speed_mps (or _mph, _kmh)");
    }
    if !has(Field::LaunchAngle) {
        missing.push("launch_angle_deg");
    }
    if !has(Field::Backspin) && !has(Field::Spin) {
        missing.push("backspin_rpm (or spin_rpm with spin_axis_deg)");
    }
    if !missing.is_empty() {
        return Err(BatchError::Header(format!(
            "missing column(s): {}",
            missing.join(", ")
        )));
    }
    if has(Field::Spin) && (has(Field::Backspin) || has(Field::Sidespin)) {
        return Err(BatchError::Header(
            "give either backspin/sidespin or spin with spin_axis, not both".into(),
        ));
    }
    Ok(Columns {
        fields,
        id,
        ignored,
    })
}

/// Reads every row; returns the rows and warnings about ignored columns.
pub fn read_launches<R: Read>(reader: R) -> Result<(Vec<LaunchRow>, Vec<String>), BatchError> {
    let mut csv = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let header = csv.headers()?.clone();
    let columns = map_header(&header)?;
    let warnings = columns
        .ignored
        .iter()
        .map(|c| format!("launch file: column {c:?} is not a launch quantity; ignored"))
        .collect();
    let mut rows = Vec::new();
    for record in csv.records() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize);
                rows.push(LaunchRow {
                    line,
                    id: None,
                    launch: Err(e.to_string()),
                });
                continue;
            }
        };
        let line = record.position().map_or(0, |p| p.line() as usize);
        let id = columns
            .id
            .and_then(|i| record.get(i))
            .map(|s| s.to_string());
        let launch = if record.len() > header.len() {
            Err(crate::impact::batch::extra_values(
                record.len(),
                header.len(),
            ))
        } else {
            parse_row(&record, &columns)
        };
        rows.push(LaunchRow { line, id, launch });
    }
    Ok((rows, warnings))
}

fn parse_row(
    record: &csv::StringRecord,
    columns: &Columns,
) -> Result<(Launch, Option<f64>), String> {
    let mut launch = Launch::straight(0.0, 0.0, 0.0);
    let mut spin = None;
    let mut axis = 0.0;
    let mut height = None;
    let mut problems = Vec::new();
    for (i, field, factor, name) in &columns.fields {
        let text = record.get(*i).unwrap_or("").trim();
        let value = if text.is_empty() {
            if matches!(
                field,
                Field::Azimuth
                    | Field::Sidespin
                    | Field::RifleSpin
                    | Field::SpinAxis
                    | Field::LaunchHeight
            ) {
                continue;
            }
            problems.push(format!("{name} is empty"));
            continue;
        } else {
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => v * factor,
                _ => {
                    problems.push(format!("{name} = {text:?}: not a finite number"));
                    continue;
                }
            }
        };
        match field {
            Field::BallSpeed => launch.ball_speed_mps = value,
            Field::LaunchAngle => launch.launch_angle_deg = value,
            Field::Azimuth => launch.azimuth_deg = value,
            Field::Backspin => launch.backspin_rpm = value,
            Field::Sidespin => launch.sidespin_rpm = value,
            Field::RifleSpin => launch.rifle_spin_rpm = value,
            Field::Spin => spin = Some(value),
            Field::SpinAxis => axis = value,
            Field::LaunchHeight => height = Some(value),
        }
    }
    if let Some(total) = spin {
        launch.backspin_rpm = total * axis.to_radians().cos();
        launch.sidespin_rpm = total * axis.to_radians().sin();
    }
    if problems.is_empty() {
        if let Err(e) = launch.validate("") {
            problems.extend(e.violations.iter().map(|v| v.to_string()));
        }
    }
    if problems.is_empty() {
        Ok((launch, height))
    } else {
        Err(problems.join("; "))
    }
}

/// One flown row.
#[derive(Clone, Debug)]
pub struct RowResult {
    /// The input row.
    pub row: LaunchRow,
    /// The flight, or why it failed.
    pub outcome: Result<FlightOutcome, String>,
}

/// Flies every readable row in parallel (rayon), in input order. `control` ticks once a row
/// and stops the batch when its flag is raised ([`Interrupted`]: no partial result).
pub fn fly_all(
    model: &FlightModel,
    rows: Vec<LaunchRow>,
    control: BatchControl<'_>,
) -> Result<Vec<RowResult>, Interrupted> {
    par_map(rows, control, |row| {
        let outcome = match &row.launch {
            Err(e) => Err(e.clone()),
            Ok((launch, height)) => {
                let z = height.unwrap_or(model.ball_radius_m());
                let state = LaunchState::new(launch, Vector3::new(0.0, 0.0, z));
                model
                    .fly(&state, Sampling::OutcomesOnly)
                    .map_err(|e| e.to_string())
            }
        };
        RowResult { row, outcome }
    })
}

/// The columns of the CSV output.
pub const OUTPUT_COLUMNS: [&str; 13] = [
    "line",
    "id",
    "carry_m",
    "carry_yd",
    "offline_m",
    "apex_m",
    "flight_time_s",
    "descent_angle_deg",
    "landing_speed_mps",
    "total_m",
    "roll_m",
    "warnings",
    "error",
];

/// Writes results as CSV (one row per input row, in order).
pub fn write_csv<W: std::io::Write>(out: W, results: &[RowResult]) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(OUTPUT_COLUMNS)?;
    for r in results {
        let id = r.row.id.clone().unwrap_or_default();
        let line = r.row.line.to_string();
        match &r.outcome {
            Ok(f) => {
                let (total, roll) = f
                    .run
                    .as_ref()
                    .map_or((String::new(), String::new()), |run| {
                        (format!("{:.4}", run.total_m), format!("{:.4}", run.roll_m))
                    });
                w.write_record([
                    line,
                    id,
                    format!("{:.4}", f.carry_m),
                    format!("{:.3}", f.carry_m / M_PER_YD),
                    format!("{:.4}", f.offline_m),
                    format!("{:.4}", f.apex_m),
                    format!("{:.5}", f.flight_time_s),
                    format!("{:.3}", f.descent_angle_deg),
                    format!("{:.4}", f.landing_speed_mps),
                    total,
                    roll,
                    f.warnings.join("; "),
                    String::new(),
                ])?;
            }
            Err(e) => {
                let mut record = vec![line, id];
                record.extend(std::iter::repeat_n(String::new(), OUTPUT_COLUMNS.len() - 3));
                record.push(e.clone());
                w.write_record(record)?;
            }
        }
    }
    w.flush()?;
    Ok(())
}

/// The `"launch"` object of 09-interface.md.
pub fn launch_json(l: &Launch) -> serde_json::Value {
    json!({
        "ball_speed_mps": l.ball_speed_mps,
        "launch_angle_deg": l.launch_angle_deg,
        "azimuth_deg": l.azimuth_deg,
        "backspin_rpm": l.backspin_rpm,
        "sidespin_rpm": l.sidespin_rpm,
        "rifle_spin_rpm": l.rifle_spin_rpm,
        "total_spin_rpm": l.total_spin_rpm(),
        "spin_axis_deg": l.spin_axis_deg(),
    })
}

/// The JSON object of one flight outcome (`{"carry_m", ...}`), as `golfsim flight --json`.
pub fn flight_json(f: &FlightOutcome) -> serde_json::Value {
    let mut v = json!({
        "carry_m": f.carry_m,
        "offline_m": f.offline_m,
        "apex_m": f.apex_m,
        "flight_time_s": f.flight_time_s,
        "descent_angle_deg": f.descent_angle_deg,
        "landing_speed_mps": f.landing_speed_mps,
    });
    if let Some(run) = &f.run {
        v["total_m"] = json!(run.total_m);
        v["roll_m"] = json!(run.roll_m);
        v["total_offline_m"] = json!(run.total_offline_m);
        v["bounces"] = json!(run.bounces);
    }
    v
}

/// Writes results as JSON lines: `{"line", "id", "flight": {...}, "warnings"}` or
/// `{"line", "id", "error"}`.
pub fn write_json_lines<W: std::io::Write>(
    mut out: W,
    results: &[RowResult],
) -> std::io::Result<()> {
    for r in results {
        let mut v = json!({ "line": r.row.line });
        if let Some(id) = &r.row.id {
            v["id"] = json!(id);
        }
        match &r.outcome {
            Ok(f) => {
                v["flight"] = flight_json(f);
                v["warnings"] = json!(f.warnings);
            }
            Err(e) => v["error"] = json!(e),
        }
        writeln!(out, "{v}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallParams;
    use crate::flight::{EnvironmentParams, FlightParams};

    const FILE: &str = "\
shot,ball_speed_mph,launch_angle_deg,backspin_rpm,sidespin_rpm,club_speed_mph
1,167,10.9,2686,0,113
2,140,13.2,2611,-300,94
3,-5,10,2500,0,100
4,150,abc,2500,0,100
5,150,12
6,160,12,2500,300,105
";

    #[test]
    fn bad_rows_are_reported_with_line_numbers_and_good_rows_still_fly() {
        let (rows, warnings) = read_launches(FILE.as_bytes()).unwrap();
        assert_eq!(warnings.len(), 1, "club_speed_mph is ignored: {warnings:?}");
        assert_eq!(rows.len(), 6);
        let model = FlightModel::new(
            &EnvironmentParams::default(),
            &BallParams::default(),
            &FlightParams::default(),
        )
        .unwrap();
        let results = fly_all(&model, rows, BatchControl::silent()).unwrap();
        let lines: Vec<usize> = results.iter().map(|r| r.row.line).collect();
        assert_eq!(lines, [2, 3, 4, 5, 6, 7]);
        let ok: Vec<bool> = results.iter().map(|r| r.outcome.is_ok()).collect();
        assert_eq!(ok, [true, true, false, false, false, true]);
        let e = results[2].outcome.as_ref().unwrap_err();
        assert!(e.contains("ball_speed_mps"), "{e}");
        let e = results[3].outcome.as_ref().unwrap_err();
        assert!(e.contains("launch_angle_deg") && e.contains("abc"), "{e}");
        let e = results[4].outcome.as_ref().unwrap_err();
        assert!(e.contains("backspin_rpm"), "{e}");
        let mut out = Vec::new();
        write_csv(&mut out, &results).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.lines().count(), 7);
        let mut out = Vec::new();
        write_json_lines(&mut out, &results).unwrap();
        let text = String::from_utf8(out).unwrap();
        for line in text.lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            assert!(v.get("flight").is_some() != v.get("error").is_some());
        }
    }

    #[test]
    fn a_row_with_more_values_than_columns_is_a_bad_row() {
        let text = "ball_speed_mps,launch_angle_deg,backspin_rpm\n70,10,9,2500\n70,10,2500\n";
        let (rows, _) = read_launches(text.as_bytes()).unwrap();
        assert_eq!(
            rows[0].launch.as_ref().unwrap_err(),
            "4 values for the header's 3 columns (a misplaced or decimal comma?)"
        );
        assert!(rows[1].launch.is_ok());
    }

    #[test]
    fn a_header_without_ball_speed_is_an_error() {
        let e = read_launches("launch_angle_deg,backspin_rpm\n10,2500\n".as_bytes()).unwrap_err();
        assert!(e.to_string().contains("ball_speed_mps"), "{e}");
    }

    #[test]
    fn spin_and_axis_columns_resolve_to_back_and_side_spin() {
        let (rows, _) = read_launches(
            "ball_speed_mps,launch_angle_deg,spin_rpm,spin_axis_deg\n70,12,3000,10\n".as_bytes(),
        )
        .unwrap();
        let (launch, _) = rows[0].launch.clone().unwrap();
        assert!((launch.backspin_rpm - 3000.0 * 10f64.to_radians().cos()).abs() < 1e-9);
        assert!((launch.sidespin_rpm - 3000.0 * 10f64.to_radians().sin()).abs() < 1e-9);
    }
}
