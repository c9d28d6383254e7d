//! Figures of a swing (SVG and PNG through [`crate::plot`]): joint angles, active and passive
//! torques, X-factor, grip position and Y-X-Z Euler angles, the clubhead path in three views,
//! and stick-figure snapshots from the front and down the line.

use std::path::{Path, PathBuf};

use super::model::Skeleton;
use super::swing::{Swing, SwingSample};
use super::Dof;
use crate::plot::{
    Figure, Panel, PlotError, RefLine, Rgb, Series, Series3, SeriesStyle, XyPanel, PALETTE,
};

const DOF_LABELS: [&str; 6] = [
    "pelvis q_P",
    "torso q_T (X-factor)",
    "shoulder horizontal q_Sh",
    "shoulder vertical q_Sv",
    "forearm q_A",
    "wrist q_W",
];

fn series_of(swing: &Swing, name: &str, f: impl Fn(&SwingSample) -> f64) -> Series {
    Series::line(name, swing.samples.iter().map(|s| [s.t_s, f(s)]).collect())
}

/// An angle series [deg] with a gap (a NaN point) wherever it wraps, i.e. jumps by more
/// than `half_turn` between samples, so the plot does not draw the jump as a line.
fn break_at_wraps(points: &[[f64; 2]], half_turn: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(points.len() + 4);
    for (k, &p) in points.iter().enumerate() {
        if k > 0 && (p[1] - points[k - 1][1]).abs() > half_turn {
            out.push([0.5 * (p[0] + points[k - 1][0]), f64::NAN]);
        }
        out.push(p);
    }
    out
}

fn event_lines(swing: &Swing) -> Vec<RefLine> {
    let mut v = Vec::new();
    if let Some(t) = swing.summary.top_of_backswing_time_s {
        v.push(RefLine::new(t, "top"));
    }
    if let Some(t) = swing.summary.lowest_point_time_s {
        v.push(RefLine::new(t, "lowest point"));
    }
    v
}

fn time_panel(swing: &Swing, title: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel::from(XyPanel {
        series,
        v_lines: event_lines(swing),
        ..XyPanel::new(title, "time t [s]", y_label)
    })
}

/// Joint angles and the X-factor.
pub fn joint_angle_figure(swing: &Swing) -> Figure {
    let angles: Vec<Series> = Dof::ALL
        .iter()
        .map(|d| {
            series_of(swing, DOF_LABELS[d.index()], |s| {
                s.angles_rad[d.index()].to_degrees()
            })
        })
        .collect();
    let rates: Vec<Series> = Dof::ALL
        .iter()
        .map(|d| {
            series_of(swing, DOF_LABELS[d.index()], |s| {
                s.velocities_radps[d.index()]
            })
        })
        .collect();
    let x = vec![series_of(
        swing,
        "X-factor (torso relative to pelvis)",
        |s| s.x_factor_rad.to_degrees(),
    )];
    Figure::new(
        "Joint angles (positive = downswing direction)",
        vec![
            time_panel(swing, "Joint angles", "angle [deg]", angles),
            time_panel(swing, "Joint velocities", "velocity [rad/s]", rates),
            time_panel(swing, "X-factor", "angle [deg]", x),
        ],
    )
    .with_size(1200, 1300)
}

/// Active (generator) and passive torques.
pub fn torque_figure(swing: &Swing) -> Figure {
    let make = |passive: bool| -> Vec<Series> {
        Dof::ALL
            .iter()
            .map(|d| {
                series_of(swing, DOF_LABELS[d.index()], |s| {
                    if passive {
                        s.passive_nm[d.index()]
                    } else {
                        s.active_nm[d.index()]
                    }
                })
            })
            .collect()
    };
    Figure::new(
        "Joint torques (positive = downswing direction)",
        vec![
            time_panel(
                swing,
                "Active (muscle generators)",
                "torque [N m]",
                make(false),
            ),
            time_panel(
                swing,
                "Passive (tissue and damping)",
                "torque [N m]",
                make(true),
            ),
        ],
    )
    .with_size(1200, 1000)
}

/// Grip position and Y-X-Z Euler angles.
pub fn grip_figure(swing: &Swing) -> Figure {
    let pos = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, n)| series_of(swing, n, |s| s.grip_m[k]))
        .collect();
    let euler = ["a (about Y)", "b (about X')", "c (about Z'')"]
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let mut s = series_of(swing, n, |s| s.grip_euler_yxz_rad[k].to_degrees());
            s.points = break_at_wraps(&s.points, 180.0);
            s
        })
        .collect();
    Figure::new(
        "Grip kinematics",
        vec![
            time_panel(swing, "Grip point position (world)", "position [m]", pos),
            time_panel(
                swing,
                "Grip frame Y-X-Z Euler angles, R_WG = R_Y(a) R_X(b) R_Z(c)",
                "angle [deg]",
                euler,
            ),
        ],
    )
    .with_size(1200, 1000)
}

/// The head CG path in three views and its speed.
pub fn clubhead_path_figure(swing: &Swing) -> Figure {
    let view = |title: &str, xl: &str, yl: &str, i: usize, j: usize| {
        let mut p = XyPanel {
            series: vec![Series::line(
                "head CG",
                swing
                    .samples
                    .iter()
                    .map(|s| [s.head_cg_m[i], s.head_cg_m[j]])
                    .collect(),
            )],
            equal_aspect: true,
            ..XyPanel::new(title, xl, yl)
        };
        if j == 2 {
            p.h_lines.push(RefLine::new(0.0, "ground"));
        }
        Panel::from(p)
    };
    let speed = vec![series_of(swing, "head CG speed", |s| {
        s.club_speed_mps() * 3.6
    })];
    Figure::new(
        "Clubhead path",
        vec![
            view(
                "Face-on (from the front)",
                "x, to target [m]",
                "z, up [m]",
                0,
                2,
            ),
            view(
                "Down the line (from behind)",
                "y, towards golfer [m]",
                "z, up [m]",
                1,
                2,
            ),
            view(
                "From above",
                "x, to target [m]",
                "y, towards golfer [m]",
                0,
                1,
            ),
            time_panel(swing, "Head CG speed", "speed [km/h]", speed),
        ],
    )
    .with_columns(2)
    .with_size(1400, 1100)
}

fn stick(s: &Skeleton, i: usize, j: usize, color: Rgb) -> Vec<Series> {
    let p = |v: &nalgebra::Vector3<f64>| [v[i], v[j]];
    let line = |pts: Vec<[f64; 2]>| Series::line("", pts).with_color(color);
    vec![
        line(vec![p(&s.hip), p(&s.lumbar), p(&s.suprasternale)]),
        line(vec![p(&s.pelvis_trail), p(&s.pelvis_lead)]),
        line(vec![
            p(&s.trail_shoulder),
            p(&s.suprasternale),
            p(&s.lead_shoulder),
        ]),
        line(vec![
            p(&s.lead_shoulder),
            p(&s.elbow),
            p(&s.wrist),
            p(&s.grip),
        ]),
        line(vec![p(&s.butt), p(&s.hosel), p(&s.head_cg)]).with_style(SeriesStyle::LineMarkers),
    ]
}

/// Stick figures at `snapshots` instants (nearest samples) from the front and down the line.
pub fn stick_figure(swing: &Swing, snapshots: usize) -> Figure {
    let end = swing.samples.last().map_or(0.0, |s| s.t_s);
    let mut times: Vec<f64> = (0..snapshots)
        .map(|k| end * k as f64 / (snapshots.max(2) - 1) as f64)
        .collect();
    times.extend(swing.summary.top_of_backswing_time_s);
    let picks: Vec<&SwingSample> = times
        .iter()
        .map(|t| {
            let i = swing.samples.partition_point(|s| s.t_s < *t);
            &swing.samples[i.min(swing.samples.len() - 1)]
        })
        .collect();
    let view = |title: &str, xl: &str, yl: &str, i: usize, j: usize| {
        let series = picks
            .iter()
            .enumerate()
            .flat_map(|(k, s)| {
                let mut v = stick(&s.skeleton, i, j, PALETTE[k % PALETTE.len()]);
                v[0].name = format!("t = {:.3} s", s.t_s);
                v
            })
            .collect();
        Panel::from(XyPanel {
            series,
            equal_aspect: true,
            h_lines: vec![RefLine::new(0.0, "ground")],
            ..XyPanel::new(title, xl, yl)
        })
    };
    Figure::new(
        format!(
            "Stick figures at {} instants (0 to {:.3} s) and the top",
            snapshots, end
        ),
        vec![
            view("Front (face-on)", "x, to target [m]", "z, up [m]", 0, 2),
            view("Down the line", "y, towards golfer [m]", "z, up [m]", 1, 2),
        ],
    )
    .with_columns(2)
    .with_size(1600, 900)
}

/// A 3D view of the head and grip paths.
pub fn path_3d_figure(swing: &Swing) -> Figure {
    let path = |f: &dyn Fn(&SwingSample) -> [f64; 3]| swing.samples.iter().map(f).collect();
    Figure::new(
        "Clubhead and grip paths",
        vec![Panel::line3d(
            "3D",
            ["x [m]", "y [m]", "z [m]"],
            vec![
                Series3::line("head CG", path(&|s| s.head_cg_m)),
                Series3::line("grip", path(&|s| s.grip_m)),
            ],
        )],
    )
}

/// Writes every figure as `stem.svg` and `stem.png` into `dir`; returns the paths.
pub fn save_swing_figures(swing: &Swing, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let figures = [
        ("swing_joint_angles", joint_angle_figure(swing)),
        ("swing_torques", torque_figure(swing)),
        ("swing_grip", grip_figure(swing)),
        ("swing_clubhead_path", clubhead_path_figure(swing)),
        ("swing_paths_3d", path_3d_figure(swing)),
        ("swing_stick_figures", stick_figure(swing, 6)),
    ];
    let mut out = Vec::new();
    for (stem, fig) in figures {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{stem}.{ext}"));
            fig.save(&p)?;
            out.push(p);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::break_at_wraps;

    #[test]
    fn a_wrapped_angle_series_gets_one_gap_per_wrap_and_keeps_every_sample() {
        let p = [
            [0.0, 170.0],
            [1.0, 179.0],
            [2.0, -179.0],
            [3.0, -170.0],
            [4.0, 10.0],
        ];
        let out = break_at_wraps(&p, 180.0);
        assert_eq!(out.len(), 6);
        assert_eq!(out[2][0], 1.5);
        assert!(out[2][1].is_nan());
        assert_eq!(out.iter().filter(|q| q[1].is_nan()).count(), 1);
        assert_eq!(out.iter().filter(|q| !q[1].is_nan()).count(), p.len());
    }
}
