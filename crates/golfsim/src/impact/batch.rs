//! Batch impacts from a CSV of deliveries: one delivery a row, columns named like the
//! command-line options with a unit suffix (`club_speed_mps|_mph|_kmh`, `attack_angle_deg`,
//! `club_path_deg`, `face_angle_deg`, `dynamic_loft_deg`, `dynamic_lie_deg`,
//! `closure_rate_rpm`, `loft_rate_rpm`, `lie_rate_rpm`, `impact_heel_toe_mm`,
//! `impact_vertical_mm`), evaluated in parallel (rayon). `club_speed` is required; an omitted
//! column or an empty cell takes the [`Delivery`] default. A bad row is reported with its line
//! number and does not stop the others.

use std::io::Read;

use serde_json::json;

use super::freebody::{FreeBodyImpact, ImpactOutcome, ImpactRecording};
use super::outcome::{fly, outcome_json};
use super::Delivery;
use crate::flight::{FlightModel, FlightOutcome};
use crate::parallel::{par_map, BatchControl, Interrupted};
use crate::units::{column_suffix_factor, radps_to_rpm, Quantity};

/// One input row.
#[derive(Clone, Debug, PartialEq)]
pub struct DeliveryRow {
    /// Line number in the file (the header is line 1).
    pub line: usize,
    /// The value of an `id`, `shot` or `name` column, passed through.
    pub id: Option<String>,
    /// The delivery, or why the row could not be read.
    pub delivery: Result<Delivery, String>,
}

/// A problem with the file as a whole.
#[derive(Debug, thiserror::Error)]
pub enum DeliveryFileError {
    /// The CSV could not be parsed.
    #[error("delivery file: {0}")]
    Csv(#[from] csv::Error),
    /// The header lacks `club_speed` or repeats a quantity.
    #[error("delivery file header: {0}")]
    Header(String),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    ClubSpeed,
    AttackAngle,
    ClubPath,
    FaceAngle,
    DynamicLoft,
    DynamicLie,
    ClosureRate,
    LoftRate,
    LieRate,
    HeelToe,
    Vertical,
}

fn field(stem: &str) -> Option<(Field, Quantity)> {
    Some(match stem {
        "club_speed" => (Field::ClubSpeed, Quantity::Speed),
        "attack_angle" => (Field::AttackAngle, Quantity::AngleDeg),
        "club_path" => (Field::ClubPath, Quantity::AngleDeg),
        "face_angle" => (Field::FaceAngle, Quantity::AngleDeg),
        "dynamic_loft" => (Field::DynamicLoft, Quantity::AngleDeg),
        "dynamic_lie" => (Field::DynamicLie, Quantity::AngleDeg),
        "closure_rate" => (Field::ClosureRate, Quantity::SpinRpm),
        "loft_rate" => (Field::LoftRate, Quantity::SpinRpm),
        "lie_rate" => (Field::LieRate, Quantity::SpinRpm),
        "impact_heel_toe" => (Field::HeelToe, Quantity::Length),
        "impact_vertical" => (Field::Vertical, Quantity::Length),
        _ => return None,
    })
}

/// Reads every row; returns the rows and warnings about ignored columns.
pub fn read_deliveries<R: Read>(
    reader: R,
) -> Result<(Vec<DeliveryRow>, Vec<String>), DeliveryFileError> {
    let mut csv = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let header = csv.headers()?.clone();
    let mut columns: Vec<(usize, Field, f64, String)> = Vec::new();
    let mut id = None;
    let mut warnings = Vec::new();
    for (i, name) in header.iter().enumerate() {
        let lower = name.trim().to_ascii_lowercase();
        if matches!(lower.as_str(), "id" | "shot" | "name") {
            id = Some(i);
            continue;
        }
        let parsed = lower.rsplit_once('_').and_then(|(stem, suffix)| {
            let (f, q) = field(stem)?;
            let (unit_q, factor) = column_suffix_factor(suffix)?;
            (unit_q == q).then_some((f, factor))
        });
        match parsed {
            Some((f, factor)) => {
                if let Some((_, _, _, other)) = columns.iter().find(|c| c.1 == f) {
                    return Err(DeliveryFileError::Header(format!(
                        "columns {other:?} and {name:?} give the same quantity"
                    )));
                }
                columns.push((i, f, factor, name.trim().to_string()));
            }
            None => warnings.push(format!(
                "delivery file: column {name:?} is not a delivery quantity; ignored"
            )),
        }
    }
    if !columns.iter().any(|c| c.1 == Field::ClubSpeed) {
        return Err(DeliveryFileError::Header(
            "missing column club_speed_mps (or _mph, _kmh)".into(),
        ));
    }
    let mut rows = Vec::new();
    for record in csv.records() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize);
                rows.push(DeliveryRow {
                    line,
                    id: None,
                    delivery: Err(e.to_string()),
                });
                continue;
            }
        };
        let line = record.position().map_or(0, |p| p.line() as usize);
        let id = id.and_then(|i| record.get(i)).map(str::to_string);
        let delivery = if record.len() > header.len() {
            Err(extra_values(record.len(), header.len()))
        } else {
            parse_row(&record, &columns)
        };
        rows.push(DeliveryRow { line, id, delivery });
    }
    Ok((rows, warnings))
}

/// The problem of a row with more values than the header has columns (a misplaced comma, or
/// a decimal comma): its values cannot be assigned to quantities.
pub(crate) fn extra_values(values: usize, columns: usize) -> String {
    format!("{values} values for the header's {columns} columns (a misplaced or decimal comma?)")
}

fn parse_row(
    record: &csv::StringRecord,
    columns: &[(usize, Field, f64, String)],
) -> Result<Delivery, String> {
    let mut d = Delivery::default();
    let mut problems = Vec::new();
    for (i, f, factor, name) in columns {
        let text = record.get(*i).unwrap_or("").trim();
        if text.is_empty() {
            if *f == Field::ClubSpeed {
                problems.push(format!("{name} is empty"));
            }
            continue;
        }
        let value = match text.parse::<f64>() {
            Ok(v) if v.is_finite() => v * factor,
            _ => {
                problems.push(format!("{name} = {text:?}: not a finite number"));
                continue;
            }
        };
        match f {
            Field::ClubSpeed => d.club_speed_mps = value,
            Field::AttackAngle => d.attack_angle_deg = value,
            Field::ClubPath => d.club_path_deg = value,
            Field::FaceAngle => d.face_angle_deg = value,
            Field::DynamicLoft => d.dynamic_loft_deg = value,
            Field::DynamicLie => d.dynamic_lie_deg = value,
            Field::ClosureRate => d.closure_rate_rpm = value,
            Field::LoftRate => d.loft_rate_rpm = value,
            Field::LieRate => d.lie_rate_rpm = value,
            // Lengths arrive in metres; the delivery holds millimetres.
            Field::HeelToe => d.impact_heel_toe_mm = value * 1e3,
            Field::Vertical => d.impact_vertical_mm = value * 1e3,
        }
    }
    if problems.is_empty() {
        Ok(d)
    } else {
        Err(problems.join("; "))
    }
}

/// One simulated row.
#[derive(Clone, Debug)]
pub struct ImpactRowResult {
    /// The input row.
    pub row: DeliveryRow,
    /// The impact (and flight), or why it failed.
    pub outcome: Result<(ImpactOutcome, Option<FlightOutcome>), String>,
}

/// Simulates every readable row in parallel, in input order; flies each ball if `flight` is
/// given. `control` ticks once a row and stops the batch when its flag is raised
/// ([`Interrupted`]: no partial result).
pub fn simulate_all(
    model: &FreeBodyImpact,
    flight: Option<&FlightModel>,
    rows: Vec<DeliveryRow>,
    control: BatchControl<'_>,
) -> Result<Vec<ImpactRowResult>, Interrupted> {
    par_map(rows, control, |row| {
        let outcome = match &row.delivery {
            Err(e) => Err(e.clone()),
            Ok(d) => model
                .simulate(d, "delivery", ImpactRecording::OutcomesOnly)
                .map_err(|e| e.to_string())
                .and_then(|o| match flight {
                    None => Ok((o, None)),
                    Some(f) => fly(f, &o)
                        .map(|fo| (o, Some(fo)))
                        .map_err(|e| e.to_string()),
                }),
        };
        ImpactRowResult { row, outcome }
    })
}

/// The columns of the CSV output (the flight's only with a flight).
pub fn output_columns(with_flight: bool) -> Vec<&'static str> {
    let mut c = vec![
        "line",
        "id",
        "ball_speed_mps",
        "launch_angle_deg",
        "azimuth_deg",
        "backspin_rpm",
        "sidespin_rpm",
        "rifle_spin_rpm",
        "total_spin_rpm",
        "spin_axis_deg",
        "smash_factor",
        "contact_time_s",
        "peak_normal_force_n",
        "normal_impulse_ns",
        "normal_cor",
        "head_angular_velocity_after_x_rpm",
        "head_angular_velocity_after_y_rpm",
        "head_angular_velocity_after_z_rpm",
    ];
    if with_flight {
        c.extend([
            "carry_m",
            "offline_m",
            "apex_m",
            "flight_time_s",
            "descent_angle_deg",
        ]);
    }
    c.push("error");
    c
}

/// Writes results as CSV, one row per input row, in order.
pub fn write_csv<W: std::io::Write>(
    out: W,
    results: &[ImpactRowResult],
    with_flight: bool,
) -> Result<(), csv::Error> {
    let columns = output_columns(with_flight);
    let mut w = csv::Writer::from_writer(out);
    w.write_record(&columns)?;
    for r in results {
        let mut record = vec![r.row.line.to_string(), r.row.id.clone().unwrap_or_default()];
        match &r.outcome {
            Ok((o, f)) => {
                let l = &o.launch;
                let hw = o.head_angular_velocity_after_W.map(radps_to_rpm);
                record.extend([
                    format!("{:.6}", l.ball_speed_mps),
                    format!("{:.5}", l.launch_angle_deg),
                    format!("{:.5}", l.azimuth_deg),
                    format!("{:.3}", l.backspin_rpm),
                    format!("{:.3}", l.sidespin_rpm),
                    format!("{:.3}", l.rifle_spin_rpm),
                    format!("{:.3}", l.total_spin_rpm()),
                    format!("{:.5}", l.spin_axis_deg()),
                    format!("{:.6}", o.smash_factor),
                    format!("{:.9}", o.contact_time_s),
                    format!("{:.3}", o.peak_normal_force_n),
                    format!("{:.6}", o.normal_impulse_ns),
                    format!("{:.6}", o.normal_cor),
                    format!("{:.3}", hw.x),
                    format!("{:.3}", hw.y),
                    format!("{:.3}", hw.z),
                ]);
                if let Some(f) = f {
                    record.extend([
                        format!("{:.4}", f.carry_m),
                        format!("{:.4}", f.offline_m),
                        format!("{:.4}", f.apex_m),
                        format!("{:.5}", f.flight_time_s),
                        format!("{:.3}", f.descent_angle_deg),
                    ]);
                } else if with_flight {
                    record.extend(std::iter::repeat_n(String::new(), 5));
                }
                record.push(String::new());
            }
            Err(e) => {
                record.extend(std::iter::repeat_n(String::new(), columns.len() - 3));
                record.push(e.clone());
            }
        }
        w.write_record(record)?;
    }
    w.flush()?;
    Ok(())
}

/// Writes results as JSON lines: `{"line", "id", "launch", "impact", "flight"}` or
/// `{"line", "id", "error"}`.
pub fn write_json_lines<W: std::io::Write>(
    mut out: W,
    results: &[ImpactRowResult],
) -> std::io::Result<()> {
    for r in results {
        let mut v = match &r.outcome {
            Ok((o, f)) => outcome_json(o, f.as_ref()),
            Err(e) => json!({ "error": e }),
        };
        v["line"] = json!(r.row.line);
        if let Some(id) = &r.row.id {
            v["id"] = json!(id);
        }
        writeln!(out, "{v}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallParams;
    use crate::club::HeadParams;
    use crate::impact::ImpactParams;

    const FILE: &str = "\
shot,club_speed_mph,attack_angle_deg,dynamic_loft_deg,impact_heel_toe_mm,swing_tempo
1,113,-1.3,12,0,3
2,-5,0,12,0,3
3,100,abc,12,0,3
4,100,0,12,80,3
5,,0,12,0,3
6,95,2,14,-10,3
";

    #[test]
    fn bad_rows_are_reported_with_line_numbers_and_good_rows_still_run() {
        let (rows, warnings) = read_deliveries(FILE.as_bytes()).unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        let model = FreeBodyImpact::new(
            &HeadParams::default(),
            &BallParams::default(),
            &ImpactParams::default(),
            9.81,
        )
        .unwrap();
        let results = simulate_all(&model, None, rows, BatchControl::silent()).unwrap();
        let lines: Vec<usize> = results.iter().map(|r| r.row.line).collect();
        assert_eq!(lines, [2, 3, 4, 5, 6, 7]);
        let ok: Vec<bool> = results.iter().map(|r| r.outcome.is_ok()).collect();
        assert_eq!(ok, [true, false, false, false, false, true]);
        let err = |i: usize| results[i].outcome.as_ref().unwrap_err().clone();
        assert!(
            err(1).contains("delivery.club_speed_mps = -2.2352: must be > 0"),
            "{}",
            err(1)
        );
        assert!(err(2).contains("attack_angle_deg = \"abc\""), "{}", err(2));
        assert!(
            err(3).contains("must lie on the face outline"),
            "{}",
            err(3)
        );
        assert!(err(4).contains("club_speed_mph is empty"), "{}", err(4));
        // The first row: 113 mph and the defaults elsewhere, as a single impact gives.
        let single = model
            .simulate(
                &Delivery {
                    club_speed_mps: 113.0 * crate::units::MPS_PER_MPH,
                    ..Delivery::default()
                },
                "d",
                ImpactRecording::OutcomesOnly,
            )
            .unwrap();
        let (first, _) = results[0].outcome.as_ref().unwrap();
        assert_eq!(first.launch, single.launch);
        let mut out = Vec::new();
        write_csv(&mut out, &results, false).unwrap();
        assert_eq!(String::from_utf8(out).unwrap().lines().count(), 7);
        let mut out = Vec::new();
        write_json_lines(&mut out, &results).unwrap();
        for line in String::from_utf8(out).unwrap().lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            assert!(v.get("launch").is_some() != v.get("error").is_some());
        }
    }

    #[test]
    fn a_header_without_club_speed_is_an_error() {
        let e = read_deliveries("attack_angle_deg\n2\n".as_bytes()).unwrap_err();
        assert!(e.to_string().contains("club_speed_mps"), "{e}");
    }

    #[test]
    fn a_row_with_more_values_than_columns_is_a_bad_row_not_a_silent_shift() {
        // "12,5" with a decimal comma: three values under two columns.
        let text = "club_speed_mps,dynamic_loft_deg\n50,12,5\n50,12\n50\n";
        let (rows, _) = read_deliveries(text.as_bytes()).unwrap();
        assert_eq!(
            rows[0].delivery.as_ref().unwrap_err(),
            "3 values for the header's 2 columns (a misplaced or decimal comma?)"
        );
        assert_eq!(rows[1].delivery.as_ref().unwrap().dynamic_loft_deg, 12.0);
        // A shorter row keeps the defaults of its missing cells.
        let d = rows[2].delivery.as_ref().unwrap();
        assert_eq!(d.dynamic_loft_deg, Delivery::default().dynamic_loft_deg);
    }
}
