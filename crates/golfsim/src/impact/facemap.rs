//! A face map: one launch quantity (ball speed by default) over a grid of impact locations on
//! the face for a given delivery, as CSV and as a contour plot with the 12 mm circle of the
//! contact parameters' identification range (04-impact.md) marked.

use super::freebody::{FreeBodyImpact, ImpactOutcome, ImpactRecording};
use super::outcome::fly;
use super::Delivery;
use crate::flight::FlightModel;
use crate::parallel::{par_map, BatchControl, Interrupted};
use crate::plot::{ContourPanel, Figure, Grid, Panel, Shape};
use crate::units::MPS_PER_KMH;

/// Width of the face map [mm] (heel-toe). 75 mm (issue 4).
pub const FACE_MAP_WIDTH_MM: f64 = 75.0;
/// Height of the face map [mm]. 37.5 mm (issue 4).
pub const FACE_MAP_HEIGHT_MM: f64 = 37.5;
/// Radius of the circle within which the contact parameters were identified [mm].
pub const IDENTIFIED_RADIUS_MM: f64 = 12.0;

/// The quantity mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FaceMapQuantity {
    /// Ball speed.
    #[default]
    BallSpeed,
    /// Launch angle.
    LaunchAngle,
    /// Azimuth.
    Azimuth,
    /// Back spin.
    Backspin,
    /// Side spin.
    Sidespin,
    /// Total spin.
    TotalSpin,
    /// Spin axis.
    SpinAxis,
    /// Smash factor.
    SmashFactor,
    /// Carry (needs a flight model).
    Carry,
    /// Offline (needs a flight model).
    Offline,
}

impl FaceMapQuantity {
    /// Every quantity, with its name on the command line.
    pub const ALL: [(&'static str, FaceMapQuantity); 10] = [
        ("ball-speed", FaceMapQuantity::BallSpeed),
        ("launch-angle", FaceMapQuantity::LaunchAngle),
        ("azimuth", FaceMapQuantity::Azimuth),
        ("backspin", FaceMapQuantity::Backspin),
        ("sidespin", FaceMapQuantity::Sidespin),
        ("total-spin", FaceMapQuantity::TotalSpin),
        ("spin-axis", FaceMapQuantity::SpinAxis),
        ("smash-factor", FaceMapQuantity::SmashFactor),
        ("carry", FaceMapQuantity::Carry),
        ("offline", FaceMapQuantity::Offline),
    ];

    /// The quantity named `name` (as in [`Self::ALL`]).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, q)| *q)
    }

    /// The CSV column (SI, unit suffix).
    pub fn column(self) -> &'static str {
        match self {
            Self::BallSpeed => "ball_speed_mps",
            Self::LaunchAngle => "launch_angle_deg",
            Self::Azimuth => "azimuth_deg",
            Self::Backspin => "backspin_rpm",
            Self::Sidespin => "sidespin_rpm",
            Self::TotalSpin => "total_spin_rpm",
            Self::SpinAxis => "spin_axis_deg",
            Self::SmashFactor => "smash_factor",
            Self::Carry => "carry_m",
            Self::Offline => "offline_m",
        }
    }

    /// Whether it needs the flight.
    pub fn needs_flight(self) -> bool {
        matches!(self, Self::Carry | Self::Offline)
    }

    /// The plot's label and the factor from the CSV's unit to the plotted one (golfers'
    /// units: km/h, yards).
    pub fn display(self) -> (&'static str, f64) {
        match self {
            Self::BallSpeed => ("ball speed [km/h]", 1.0 / MPS_PER_KMH),
            Self::LaunchAngle => ("launch angle [deg]", 1.0),
            Self::Azimuth => ("azimuth [deg], + right", 1.0),
            Self::Backspin => ("back spin [rpm]", 1.0),
            Self::Sidespin => ("side spin [rpm], + fade", 1.0),
            Self::TotalSpin => ("total spin [rpm]", 1.0),
            Self::SpinAxis => ("spin axis [deg], + fade", 1.0),
            Self::SmashFactor => ("smash factor", 1.0),
            Self::Carry => ("carry [yd]", 1.0 / crate::units::M_PER_YD),
            Self::Offline => ("offline [yd], + right", 1.0 / crate::units::M_PER_YD),
        }
    }

    fn value(self, o: &ImpactOutcome, flight: Option<&crate::flight::FlightOutcome>) -> f64 {
        let l = &o.launch;
        match self {
            Self::BallSpeed => l.ball_speed_mps,
            Self::LaunchAngle => l.launch_angle_deg,
            Self::Azimuth => l.azimuth_deg,
            Self::Backspin => l.backspin_rpm,
            Self::Sidespin => l.sidespin_rpm,
            Self::TotalSpin => l.total_spin_rpm(),
            Self::SpinAxis => l.spin_axis_deg(),
            Self::SmashFactor => o.smash_factor,
            Self::Carry => flight.map_or(f64::NAN, |f| f.carry_m),
            Self::Offline => flight.map_or(f64::NAN, |f| f.offline_m),
        }
    }
}

/// A computed face map.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceMap {
    /// The quantity.
    pub quantity: FaceMapQuantity,
    /// Heel-toe locations `y_c` [mm], increasing (heel positive).
    pub heel_toe_mm: Vec<f64>,
    /// Vertical locations `z_c` [mm], increasing.
    pub vertical_mm: Vec<f64>,
    /// Values in the CSV unit, row-major by vertical location: `values[j * nx + i]` at
    /// `(heel_toe_mm[i], vertical_mm[j])`; NaN where the impact failed.
    pub values: Vec<f64>,
    /// Errors of failed points: `(y_c, z_c, message)`.
    pub failures: Vec<(f64, f64, String)>,
}

/// Computes `quantity` over a `nx` x `nz` grid spanning [`FACE_MAP_WIDTH_MM`] x
/// [`FACE_MAP_HEIGHT_MM`] about CF for `delivery` (its impact location is replaced), in
/// parallel. `flight` is needed for carry and offline. `control` ticks once a point and stops
/// the map when its flag is raised ([`Interrupted`]: no partial map).
pub fn face_map(
    model: &FreeBodyImpact,
    flight: Option<&FlightModel>,
    delivery: &Delivery,
    quantity: FaceMapQuantity,
    [nx, nz]: [usize; 2],
    control: BatchControl<'_>,
) -> Result<FaceMap, Interrupted> {
    let heel_toe_mm = Grid::linspace(-0.5 * FACE_MAP_WIDTH_MM, 0.5 * FACE_MAP_WIDTH_MM, nx);
    let vertical_mm = Grid::linspace(-0.5 * FACE_MAP_HEIGHT_MM, 0.5 * FACE_MAP_HEIGHT_MM, nz);
    let points: Vec<(f64, f64)> = vertical_mm
        .iter()
        .flat_map(|&z| heel_toe_mm.iter().map(move |&y| (y, z)))
        .collect();
    let results: Vec<Result<f64, String>> = par_map(&points[..], control, |&(y, z)| {
        let d = Delivery {
            impact_heel_toe_mm: y,
            impact_vertical_mm: z,
            ..delivery.clone()
        };
        model
            .simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
            .map_err(|e| e.to_string())
            .and_then(|o| {
                let f = match (quantity.needs_flight(), flight) {
                    (true, Some(fm)) => Some(fly(fm, &o).map_err(|e| e.to_string())?),
                    (true, None) => return Err("carry and offline need a flight model".into()),
                    _ => None,
                };
                Ok(quantity.value(&o, f.as_ref()))
            })
    })?;
    let mut failures = Vec::new();
    let values = results
        .into_iter()
        .zip(&points)
        .map(|(r, &(y, z))| match r {
            Ok(v) => v,
            Err(e) => {
                failures.push((y, z, e));
                f64::NAN
            }
        })
        .collect();
    Ok(FaceMap {
        quantity,
        heel_toe_mm,
        vertical_mm,
        values,
        failures,
    })
}

impl FaceMap {
    /// Writes `impact_heel_toe_mm, impact_vertical_mm, <quantity column>`, one point a row.
    pub fn write_csv<W: std::io::Write>(&self, out: W) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record([
            "impact_heel_toe_mm",
            "impact_vertical_mm",
            self.quantity.column(),
        ])?;
        let nx = self.heel_toe_mm.len();
        for (j, z) in self.vertical_mm.iter().enumerate() {
            for (i, y) in self.heel_toe_mm.iter().enumerate() {
                let v = self.values[j * nx + i];
                let text = if v.is_finite() {
                    format!("{v:.6}")
                } else {
                    String::new()
                };
                w.write_record([format!("{y:.4}"), format!("{z:.4}"), text])?;
            }
        }
        w.flush()?;
        Ok(())
    }

    /// The contour figure (golfers' units), the face seen from the front with the heel on the
    /// right for a right-hander's club (`y_c` positive to the right), and the 12 mm circle.
    pub fn figure(&self, title: &str) -> Figure {
        let (label, factor) = self.quantity.display();
        let grid = Grid {
            x: self.heel_toe_mm.clone(),
            y: self.vertical_mm.clone(),
            z: self.values.iter().map(|v| v * factor).collect(),
        };
        let panel = ContourPanel {
            equal_aspect: true,
            shapes: vec![Shape::circle(
                [0.0, 0.0],
                IDENTIFIED_RADIUS_MM,
                "12 mm from CF (parameters identified inside)",
            )],
            ..ContourPanel::new(
                title,
                [
                    "impact location heel-toe y_c [mm] (+ heel)",
                    "vertical z_c [mm] (+ up)",
                    label,
                ],
                grid,
            )
        };
        Figure::new("", vec![Panel::Contour(panel)]).with_size(1100, 700)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::BallParams;
    use crate::club::HeadParams;
    use crate::impact::ImpactParams;

    #[test]
    fn ball_speed_map_peaks_near_cf_and_is_symmetric_heel_toe_to_1e_6() {
        let m = FreeBodyImpact::new(
            &HeadParams::default(),
            &BallParams::default(),
            &ImpactParams::default(),
            9.81,
        )
        .unwrap();
        let map = face_map(
            &m,
            None,
            &Delivery::default(),
            FaceMapQuantity::BallSpeed,
            [5, 3],
            BatchControl::silent(),
        )
        .unwrap();
        assert!(map.failures.is_empty(), "{:?}", map.failures);
        let v = |i: usize, j: usize| map.values[j * 5 + i];
        // The default head is symmetric heel-toe about its CG: mirrored points match.
        for j in 0..3 {
            for i in 0..2 {
                assert!(
                    (v(i, j) - v(4 - i, j)).abs() < 1e-6,
                    "{} vs {}",
                    v(i, j),
                    v(4 - i, j)
                );
            }
        }
        // Off-centre heel-toe strikes lose ball speed (the head twists).
        assert!(v(2, 1) > v(1, 1) && v(1, 1) > v(0, 1));
        let mut csv = Vec::new();
        map.write_csv(&mut csv).unwrap();
        assert_eq!(String::from_utf8(csv).unwrap().lines().count(), 16);
        assert!(map.figure("t").validate().is_ok());
    }
}
