use std::path::{Path, PathBuf};

use plotters::prelude::{BitMapBackend, IntoDrawingArea};

use super::axes::{layout, Aspect, AxesSpec};
use super::canvas::{ensure_font, Canvas, Fonts, Rect};
use super::*;

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("golfsim-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn files_in(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn xy_panel() -> Panel {
    let pts: Vec<[f64; 2]> = (0..=60)
        .map(|i| {
            let x = i as f64 * 4.0;
            [x, x * (240.0 - x) / 400.0]
        })
        .collect();
    XyPanel {
        series: vec![
            Series::line("trajectory", pts.clone()),
            Series::markers("samples", pts.iter().step_by(10).copied().collect()),
        ],
        equal_aspect: true,
        h_lines: vec![RefLine::new(0.0, "ground")],
        v_lines: vec![RefLine::new(200.0, "200 m")],
        ..XyPanel::new(
            "Side view XY-PANEL-TITLE",
            "downrange x [m]",
            "height z [m]",
        )
    }
    .into()
}

fn line3d_panel() -> Panel {
    let pts: Vec<[f64; 3]> = (0..=60)
        .map(|i| {
            let t = i as f64 / 60.0;
            [250.0 * t, -15.0 * t * t, 35.0 * 4.0 * t * (1.0 - t)]
        })
        .collect();
    Panel::line3d(
        "Flight 3D-PANEL-TITLE",
        ["x [m]", "y [m]", "z [m]"],
        vec![Series3::line("drive", pts)],
    )
}

fn contour_panel() -> Panel {
    let g = Grid::from_fn(
        Grid::linspace(-37.5, 37.5, 31),
        Grid::linspace(-18.75, 18.75, 16),
        |y, z| 70.0 - 0.004 * y * y - 0.01 * z * z,
    );
    ContourPanel {
        equal_aspect: true,
        shapes: vec![
            Shape::circle([0.0, 0.0], 6.0, "12 mm circle"),
            Shape::ellipse([0.0, 0.0], [25.0, 10.0], 10.0, ""),
        ],
        ..ContourPanel::new(
            "Face map CONTOUR-PANEL-TITLE",
            ["y_c [mm]", "z_c [mm]", "ball speed [m/s]"],
            g,
        )
    }
    .into()
}

fn check_svg(path: &Path, titles: &[&str]) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(
        s.trim_start().starts_with("<svg"),
        "{} does not start with <svg",
        path.display()
    );
    assert!(
        s.trim_end().ends_with("</svg>"),
        "{} is not closed",
        path.display()
    );
    for t in titles {
        assert!(s.contains(t), "{} lacks the text {t:?}", path.display());
    }
}

/// Width and height from the PNG signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert!(b.len() > 33, "{} too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "PNG signature of {}",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR", "first chunk of {}", path.display());
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}

fn save_both(fig: &Figure, dir: &Path, stem: &str, titles: &[&str]) {
    let svg = dir.join(format!("{stem}.svg"));
    fig.save(&svg).unwrap();
    check_svg(&svg, titles);
    let png = dir.join(format!("{stem}.png"));
    fig.save(&png).unwrap();
    assert_eq!(png_size(&png), (fig.width_px, fig.height_px));
}

#[test]
fn xy_panel_writes_svg_and_png() {
    let d = scratch("xy");
    let fig = Figure::new("FIGURE-TITLE", vec![xy_panel()]).with_size(900, 500);
    save_both(
        &fig,
        &d,
        "xy",
        &[
            "FIGURE-TITLE",
            "XY-PANEL-TITLE",
            "downrange x [m]",
            "ground",
        ],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn line3d_panel_writes_svg_and_png() {
    let d = scratch("l3");
    let fig = Figure::new("FIGURE-TITLE", vec![line3d_panel()]).with_size(800, 600);
    save_both(
        &fig,
        &d,
        "l3",
        &["FIGURE-TITLE", "3D-PANEL-TITLE", "z [m]", "drive"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn contour_panel_writes_svg_and_png() {
    let d = scratch("ct");
    let fig = Figure::new("FIGURE-TITLE", vec![contour_panel()]).with_size(1000, 560);
    save_both(
        &fig,
        &d,
        "ct",
        &[
            "FIGURE-TITLE",
            "CONTOUR-PANEL-TITLE",
            "ball speed [m/s]",
            "12 mm circle",
        ],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn multi_panel_grid_and_uppercase_extension() {
    let d = scratch("grid");
    let fig = Figure::new("", vec![xy_panel(), line3d_panel(), contour_panel()])
        .with_columns(2)
        .with_size(1400, 900);
    let p = d.join("all.PNG");
    fig.save(&p).unwrap();
    assert_eq!(png_size(&p), (1400, 900));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn atomic_write_leaves_only_the_target() {
    let d = scratch("atomic");
    let fig = Figure::new("t", vec![xy_panel()]).with_size(400, 300);
    let p = d.join("out.svg");
    std::fs::write(&p, "old").unwrap();
    fig.save(&p).unwrap();
    fig.save(&d.join("out.png")).unwrap();
    assert_eq!(files_in(&d), vec!["out.png", "out.svg"]);
    assert!(
        std::fs::read_to_string(&p).unwrap().starts_with("<svg"),
        "old file replaced"
    );
    // a failing save leaves neither a temporary file nor a half-written target
    let bad = Figure {
        columns: 0,
        ..fig.clone()
    };
    assert!(bad.save(&d.join("bad.png")).is_err());
    // a directory that does not exist: an I/O error naming the figure's path (not our
    // temporary name) and the directory, for both formats; nothing written
    for name in ["x.svg", "x.png"] {
        let target = d.join("missing").join(name);
        let e = fig.save(&target).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, PlotError::Io { .. }), "{msg}");
        assert!(
            msg.contains(&format!("'{}'", target.display())) && msg.contains("no directory"),
            "{msg}"
        );
        assert!(!msg.contains(".tmp-"), "{msg}");
    }
    assert_eq!(files_in(&d), vec!["out.png", "out.svg"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn unknown_extension_is_an_error_naming_path_and_rule() {
    let d = scratch("ext");
    let fig = Figure::new("t", vec![xy_panel()]);
    for name in ["fig.pdf", "fig", "fig.svg.bak"] {
        let p = d.join(name);
        let e = fig.save(&p).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, PlotError::UnsupportedFormat { .. }), "{msg}");
        assert!(msg.contains(name) && msg.contains(".svg or .png"), "{msg}");
    }
    assert!(files_in(&d).is_empty());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn invalid_descriptions_name_the_field() {
    let cases: Vec<(Figure, &str)> = vec![
        (Figure::new("t", vec![]).with_columns(0), "columns"),
        (Figure::new("t", vec![]).with_size(50, 400), "width_px"),
        (
            Figure::new(
                "t",
                vec![XyPanel {
                    x_range: Some([1.0, 1.0]),
                    ..XyPanel::new("a", "b", "c")
                }
                .into()],
            ),
            "panels[0].x_range",
        ),
        (
            Figure::new(
                "t",
                vec![Panel::contour(
                    "c",
                    ["x", "y", "z"],
                    Grid {
                        x: vec![0.0, 2.0, 1.0],
                        y: vec![0.0],
                        z: vec![0.0; 3],
                    },
                )],
            ),
            "panels[0].grid.x[1..=2]",
        ),
        (
            Figure::new(
                "t",
                vec![Panel::contour(
                    "c",
                    ["x", "y", "z"],
                    Grid {
                        x: vec![0.0, 1.0],
                        y: vec![0.0, 1.0],
                        z: vec![0.0; 3],
                    },
                )],
            ),
            "panels[0].grid.z.len()",
        ),
        (
            Figure::new(
                "t",
                vec![XyPanel {
                    shapes: vec![Shape::circle([0.0, 0.0], -1.0, "")],
                    ..XyPanel::new("a", "b", "c")
                }
                .into()],
            ),
            "panels[0].shapes[0]",
        ),
    ];
    for (fig, field) in cases {
        let e = fig.validate().unwrap_err();
        assert!(
            e.to_string().contains(field),
            "expected field {field} in: {e}"
        );
    }
}

#[test]
fn degenerate_data_does_not_panic() {
    let d = scratch("degenerate");
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let panels = vec![
        Panel::xy("empty", "x", "y", vec![Series::line("none", vec![])]),
        Panel::xy("no series", "", "", vec![]),
        Panel::xy(
            "one point",
            "x",
            "y",
            vec![Series::line("p", vec![[1.0, 2.0]])],
        ),
        Panel::xy(
            "all equal",
            "x",
            "y",
            vec![Series::markers("c", vec![[3.0, 3.0]; 5])],
        ),
        XyPanel {
            equal_aspect: true,
            series: vec![
                Series::line("nan", vec![[nan, nan], [0.0, inf], [nan, 1.0]]),
                Series::line("gap", vec![[0.0, 0.0], [1.0, nan], [2.0, 2.0], [3.0, 1.0]])
                    .with_style(SeriesStyle::Dashed),
                Series::markers("huge", vec![[1e300, -1e300], [-1e300, 1e300]]),
            ],
            h_lines: vec![RefLine::new(nan, "nan line")],
            ..XyPanel::new("nan", "x", "y")
        }
        .into(),
        Panel::line3d("empty 3d", ["x", "y", "z"], vec![]),
        Panel::line3d(
            "one point 3d",
            ["x", "y", "z"],
            vec![
                Series3::line("p", vec![[1.0, 1.0, 1.0]]),
                Series3::line("q", vec![[nan, 0.0, 0.0], [2.0, 2.0, inf]])
                    .with_style(SeriesStyle::LineMarkers),
            ],
        ),
        Line3dPanel {
            equal_aspect: true,
            elevation_deg: 90.0,
            ..Line3dPanel::new(
                "flat",
                ["x", "y", "z"],
                vec![Series3::line("f", vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])],
            )
        }
        .into(),
        Panel::contour("empty grid", ["x", "y", "z"], Grid::default()),
        Panel::contour(
            "1x1",
            ["x", "y", "z"],
            Grid {
                x: vec![1.0],
                y: vec![2.0],
                z: vec![3.0],
            },
        ),
        Panel::contour(
            "constant",
            ["x", "y", "z"],
            Grid::from_fn(
                Grid::linspace(0.0, 1.0, 5),
                Grid::linspace(0.0, 1.0, 4),
                |_, _| 7.0,
            ),
        ),
        Panel::contour(
            "all nan",
            ["x", "y", "z"],
            Grid::from_fn(
                Grid::linspace(0.0, 1.0, 3),
                Grid::linspace(0.0, 1.0, 3),
                |_, _| nan,
            ),
        ),
        ContourPanel {
            levels: Levels::Values(vec![-1e9, 0.5, 1e9]),
            shapes: vec![Shape::circle([0.5, 0.5], 0.0, "zero radius")],
            series: vec![Series::markers("pts", vec![[nan, 0.0], [0.2, 0.3]])],
            ..ContourPanel::new(
                "some nan",
                ["x", "y", "z"],
                Grid::from_fn(
                    Grid::linspace(0.0, 1.0, 6),
                    Grid::linspace(0.0, 1.0, 6),
                    |x, y| {
                        if x > 0.5 && y > 0.5 {
                            nan
                        } else {
                            x + y
                        }
                    },
                ),
            )
        }
        .into(),
    ];
    let fig = Figure::new("degenerate", panels)
        .with_columns(4)
        .with_size(1600, 1000);
    fig.save(&d.join("deg.svg")).unwrap();
    fig.save(&d.join("deg.png")).unwrap();
    // the smallest figure with all panels crammed in, and no panels at all
    let tiny = Figure {
        width_px: MIN_SIDE_PX,
        height_px: MIN_SIDE_PX,
        ..fig
    };
    tiny.save(&d.join("tiny.png")).unwrap();
    tiny.save(&d.join("tiny.svg")).unwrap();
    Figure::new("nothing", vec![])
        .save(&d.join("none.png"))
        .unwrap();
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn png_title_text_is_rendered_with_the_embedded_font() {
    // A title-only figure: the title band must hold dark (text) pixels, the same band of an
    // untitled figure none. This fails if no glyph is drawn.
    let dark = |fig: &Figure| {
        let buf = fig.render_rgb().unwrap();
        let w = fig.width_px as usize;
        (0..40 * w)
            .filter(|&i| buf[3 * i] < 128 && buf[3 * i + 1] < 128 && buf[3 * i + 2] < 128)
            .count()
    };
    let titled = Figure::new("Ball flight WWW", vec![]).with_size(600, 300);
    let untitled = Figure::new("", vec![]).with_size(600, 300);
    let n = dark(&titled);
    assert!(n > 200, "only {n} dark pixels in the title band");
    assert_eq!(dark(&untitled), 0);
}

#[test]
fn equal_aspect_gives_equal_scales() {
    ensure_font().unwrap();
    let mut buf = vec![0u8; 900 * 500 * 3];
    let root = BitMapBackend::with_buffer(&mut buf, (900, 500)).into_drawing_area();
    let cv = Canvas::new(&root, true, 1.0);
    let fonts = Fonts::for_figure(900.0, 500.0);
    for aspect in [Aspect::WidenRanges, Aspect::ShrinkRect] {
        let spec = AxesSpec {
            title: "t",
            x_label: "x [m]",
            y_label: "y [m]",
            x: (0.0, 250.0),
            y: (0.0, 30.0),
            aspect,
            right_reserve: 0.0,
        };
        let ax = layout(&cv, Rect::new(0.0, 0.0, 900.0, 500.0), &fonts, &spec);
        let f = ax.frame;
        let sx = (f.x.1 - f.x.0) / f.plot.w();
        let sy = (f.y.1 - f.y.0) / f.plot.h();
        assert!(
            (sx / sy - 1.0).abs() < 1e-9,
            "{aspect:?}: {sx} m/px in x, {sy} in y"
        );
        assert!(
            f.x.0 <= 0.0 && f.x.1 >= 250.0 && f.y.0 <= 0.0 && f.y.1 >= 30.0,
            "data inside"
        );
    }
}
