//! Figures (SVG and PNG) drawn with plotters and a shipped font.
//!
//! A small, general figure library: plain data in, file out. A [`Figure`] is a grid of
//! [`Panel`]s; each panel is one of
//! - [`XyPanel`]: 2D line / marker series, reference lines, outline shapes, optional equal
//!   aspect ratio (1 m in x drawn as long as 1 m in y, for trajectory side and top views);
//! - [`Line3dPanel`]: [x, y, z] polylines in an orthographic 3D view, +Z up, with a labelled
//!   ground plane, back walls and an optional ground shadow of each series;
//! - [`ContourPanel`]: a filled heat map over a regular grid with contour lines, a colour bar
//!   and overlay shapes (circles, ellipses) and series (for clubhead face maps).
//!
//! Text uses DejaVu Sans, embedded in the library (`assets/fonts/`, licence alongside) and
//! registered with plotters' `ab_glyph` support once, so no system font library is needed.
//!
//! Degenerate data never panics: non-finite points are skipped (a polyline is broken at
//! them), empty series draw nothing, all-equal values get a small symmetric range. Bad
//! figure descriptions (zero columns, an unsorted grid, a mismatched matrix, an inverted
//! axis range) are errors naming the field, the value and the rule.
//!
//! ```no_run
//! use golfsim::plot::{Figure, Panel, Series};
//! let pts: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, (i as f64 / 10.0).sin()]).collect();
//! let fig = Figure::new(
//!     "Demo",
//!     vec![Panel::xy("sine", "x [m]", "y [m]", vec![Series::line("sin", pts)])],
//! );
//! fig.save(std::path::Path::new("demo.png")).unwrap();
//! ```

mod axes;
mod canvas;
mod contour;
mod line3d;
mod xy;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, DrawingBackend, IntoDrawingArea, SVGBackend};

pub use canvas::{Rgb, PALETTE};

/// Errors from building or saving a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output path does not end in a supported extension.
    #[error(
        "cannot save figure to '{path}': unsupported file extension; the name must end in .svg or .png"
    )]
    UnsupportedFormat {
        /// The rejected path.
        path: PathBuf,
    },
    /// A field of the figure description breaks a rule.
    #[error("invalid figure: {field} = {value}: {rule}")]
    Invalid {
        /// The field, e.g. `panels[2].grid.x`.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("embedded font DejaVuSans.ttf could not be registered: {0}")]
    Font(String),
    /// plotters failed while drawing.
    #[error("drawing figure '{path}' failed: {message}")]
    Draw {
        /// Output path.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// Writing or renaming the output file failed.
    #[error("writing figure '{path}' failed: {source}")]
    Io {
        /// The path that could not be written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A solid polyline through the points (broken at non-finite points).
    #[default]
    Line,
    /// A dashed polyline.
    Dashed,
    /// A marker at every point, no line. The marker shape cycles with the series index
    /// (circle, square, triangle, diamond) so series differ by more than colour.
    Markers,
    /// A solid polyline with a marker at every point.
    LineMarkers,
}

/// A 2D series: a named polyline or point set.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend entry; an empty name keeps the series out of the legend (use that for the many
    /// segments of a stick figure).
    pub name: String,
    /// Points `[x, y]` in data units. Non-finite points are skipped.
    pub points: Vec<[f64; 2]>,
    /// Line or markers.
    pub style: SeriesStyle,
    /// Colour; `None` takes the next colour of the default palette [`PALETTE`].
    pub color: Option<Rgb>,
}

impl Series {
    /// A solid line series in the default colour.
    pub fn line(name: impl Into<String>, points: Vec<[f64; 2]>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Line,
            color: None,
        }
    }
    /// A marker series in the default colour.
    pub fn markers(name: impl Into<String>, points: Vec<[f64; 2]>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Markers,
            color: None,
        }
    }
    /// The same series with another style.
    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
    /// The same series with a fixed colour.
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A 3D series: a named polyline or point set in [x, y, z].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series3 {
    /// Legend entry; empty keeps it out of the legend.
    pub name: String,
    /// Points `[x, y, z]` in data units. Non-finite points are skipped.
    pub points: Vec<[f64; 3]>,
    /// Line or markers.
    pub style: SeriesStyle,
    /// Colour; `None` takes the default palette.
    pub color: Option<Rgb>,
}

impl Series3 {
    /// A solid line series in the default colour.
    pub fn line(name: impl Into<String>, points: Vec<[f64; 3]>) -> Self {
        Self {
            name: name.into(),
            points,
            style: SeriesStyle::Line,
            color: None,
        }
    }
    /// The same series with another style.
    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
    /// The same series with a fixed colour.
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A horizontal (`y = value`) or vertical (`x = value`) dashed reference line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RefLine {
    /// Position in data units.
    pub value: f64,
    /// Text drawn next to the line (may be empty).
    pub label: String,
}

impl RefLine {
    /// A reference line at `value` with a label.
    pub fn new(value: f64, label: impl Into<String>) -> Self {
        Self {
            value,
            label: label.into(),
        }
    }
}

/// The geometry of an outline shape, in data units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outline {
    /// A circle.
    Circle {
        /// Centre `[x, y]`.
        centre: [f64; 2],
        /// Radius (>= 0).
        radius: f64,
    },
    /// An ellipse.
    Ellipse {
        /// Centre `[x, y]`.
        centre: [f64; 2],
        /// Semi-axes `[a, b]` (>= 0), `a` along the rotated x direction.
        semi_axes: [f64; 2],
        /// Rotation of the `a` axis from +x, counter-clockwise [deg].
        rotation_deg: f64,
    },
}

/// An outline overlay (circle or ellipse), drawn with a white halo so that it shows on any
/// background.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Geometry.
    pub outline: Outline,
    /// Legend entry (empty: not in the legend).
    pub label: String,
    /// Colour; `None` is black.
    pub color: Option<Rgb>,
}

impl Shape {
    /// A circle of `radius` about `centre`.
    pub fn circle(centre: [f64; 2], radius: f64, label: impl Into<String>) -> Self {
        Self {
            outline: Outline::Circle { centre, radius },
            label: label.into(),
            color: None,
        }
    }
    /// An ellipse with semi-axes `[a, b]`, the `a` axis rotated by `rotation_deg` from +x.
    pub fn ellipse(
        centre: [f64; 2],
        semi_axes: [f64; 2],
        rotation_deg: f64,
        label: impl Into<String>,
    ) -> Self {
        Self {
            outline: Outline::Ellipse {
                centre,
                semi_axes,
                rotation_deg,
            },
            label: label.into(),
            color: None,
        }
    }
    /// The same shape with a fixed colour.
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
    /// The outline as a closed polyline of `n` segments.
    pub(crate) fn polyline(&self, n: usize) -> Vec<[f64; 2]> {
        let (c, a, b, rot) = match self.outline {
            Outline::Circle { centre, radius } => (centre, radius, radius, 0.0),
            Outline::Ellipse {
                centre,
                semi_axes,
                rotation_deg,
            } => (
                centre,
                semi_axes[0],
                semi_axes[1],
                rotation_deg.to_radians(),
            ),
        };
        let (s, co) = rot.sin_cos();
        (0..=n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                let (x, y) = (a * t.cos(), b * t.sin());
                [c[0] + co * x - s * y, c[1] + s * x + co * y]
            })
            .collect()
    }
}

/// A 2D line / marker panel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct XyPanel {
    /// Panel title.
    pub title: String,
    /// x axis label, with unit, e.g. `"downrange x [m]"`.
    pub x_label: String,
    /// y axis label, with unit.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Draw one data unit in x as long as one data unit in y (the ranges are widened to fill
    /// the panel).
    pub equal_aspect: bool,
    /// Horizontal reference lines `y = value`.
    pub h_lines: Vec<RefLine>,
    /// Vertical reference lines `x = value`.
    pub v_lines: Vec<RefLine>,
    /// Outline overlays.
    pub shapes: Vec<Shape>,
    /// Fixed x range `[min, max]`; `None` fits the data with a 4 % margin.
    pub x_range: Option<[f64; 2]>,
    /// Fixed y range `[min, max]`; `None` fits the data with a 4 % margin.
    pub y_range: Option<[f64; 2]>,
}

impl XyPanel {
    /// An empty panel with a title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// A 3D polyline panel, orthographic projection, +Z drawn up.
#[derive(Debug, Clone, PartialEq)]
pub struct Line3dPanel {
    /// Panel title.
    pub title: String,
    /// Axis labels with units, `[x, y, z]`.
    pub labels: [String; 3],
    /// The series.
    pub series: Vec<Series3>,
    /// Same length per data unit on all three axes; otherwise the box has the fixed
    /// proportions x : y : z = 1 : 0.5 : 0.45.
    pub equal_aspect: bool,
    /// Direction from the scene to the viewer, in the ground plane, measured from +X towards
    /// +Y [deg]. Default -120: in front of and to the right of a right-handed golfer (on the
    /// -Y side), looking across the target line, so a drive runs left to right.
    pub azimuth_deg: f64,
    /// Elevation of the viewer above the ground plane [deg]. Default 25.
    pub elevation_deg: f64,
    /// Draw each line series' projection onto the ground plane, lighter. Default true.
    pub ground_shadow: bool,
    /// Fixed axis ranges `[min, max]` (x, y, z); `None` fits the data.
    pub ranges: [Option<[f64; 2]>; 3],
}

impl Line3dPanel {
    /// A panel with defaults (see the field docs).
    pub fn new(title: impl Into<String>, labels: [&str; 3], series: Vec<Series3>) -> Self {
        Self {
            title: title.into(),
            labels: labels.map(str::to_string),
            series,
            equal_aspect: false,
            azimuth_deg: -120.0,
            elevation_deg: 25.0,
            ground_shadow: true,
            ranges: [None; 3],
        }
    }
}

/// Values on a regular (rectilinear) grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Grid {
    /// Node x coordinates, strictly increasing, finite.
    pub x: Vec<f64>,
    /// Node y coordinates, strictly increasing, finite.
    pub y: Vec<f64>,
    /// Values, row-major: `z[j * x.len() + i]` is the value at `(x[i], y[j])`. Non-finite
    /// values are drawn blank.
    pub z: Vec<f64>,
}

impl Grid {
    /// Tabulate `f(x, y)` on the nodes.
    pub fn from_fn(x: Vec<f64>, y: Vec<f64>, f: impl Fn(f64, f64) -> f64) -> Self {
        let z = y
            .iter()
            .flat_map(|&yj| x.iter().map(move |&xi| (xi, yj)))
            .map(|(xi, yj)| f(xi, yj))
            .collect();
        Self { x, y, z }
    }
    /// `n` equally spaced values from `lo` to `hi` inclusive (a helper for grid axes).
    pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        match n {
            0 => vec![],
            1 => vec![lo],
            _ => (0..n)
                .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
                .collect(),
        }
    }
}

/// Which contour lines to draw over the heat map.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Levels {
    /// At the colour bar's tick values (about 6 round numbers).
    #[default]
    Auto,
    /// No contour lines.
    None,
    /// At these values.
    Values(Vec<f64>),
}

/// A filled heat map with contour lines and a colour bar (viridis colour map).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContourPanel {
    /// Panel title.
    pub title: String,
    /// x axis label, with unit.
    pub x_label: String,
    /// y axis label, with unit.
    pub y_label: String,
    /// Colour bar label: the quantity and its unit.
    pub z_label: String,
    /// The data. Each node is drawn as a cell reaching half way to its neighbours.
    pub grid: Grid,
    /// Contour lines, also marked on the colour bar.
    pub levels: Levels,
    /// Fixed colour range `[min, max]`; `None` uses the finite data range.
    pub z_range: Option<[f64; 2]>,
    /// Draw one data unit in x as long as one in y (face maps).
    pub equal_aspect: bool,
    /// Outline overlays.
    pub shapes: Vec<Shape>,
    /// Series drawn over the map (for example measured impact points).
    pub series: Vec<Series>,
}

impl ContourPanel {
    /// A panel over `grid` with default options.
    pub fn new(
        title: impl Into<String>,
        [x_label, y_label, z_label]: [&str; 3],
        grid: Grid,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            z_label: z_label.into(),
            grid,
            ..Self::default()
        }
    }
}

/// One panel of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// 2D lines and markers.
    Xy(XyPanel),
    /// 3D polylines.
    Line3d(Line3dPanel),
    /// Heat map with contour lines.
    Contour(ContourPanel),
}

impl Panel {
    /// A 2D panel with default options (build an [`XyPanel`] for more).
    pub fn xy(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
        Panel::Xy(XyPanel {
            series,
            ..XyPanel::new(title, x_label, y_label)
        })
    }
    /// A 3D panel with default view (build a [`Line3dPanel`] for more).
    pub fn line3d(title: &str, labels: [&str; 3], series: Vec<Series3>) -> Panel {
        Panel::Line3d(Line3dPanel::new(title, labels, series))
    }
    /// A heat-map panel with default options (build a [`ContourPanel`] for more);
    /// `labels` are `[x, y, z]`.
    pub fn contour(title: &str, labels: [&str; 3], grid: Grid) -> Panel {
        Panel::Contour(ContourPanel::new(title, labels, grid))
    }
    fn title(&self) -> &str {
        match self {
            Panel::Xy(p) => &p.title,
            Panel::Line3d(p) => &p.title,
            Panel::Contour(p) => &p.title,
        }
    }
}

impl From<XyPanel> for Panel {
    fn from(p: XyPanel) -> Self {
        Panel::Xy(p)
    }
}
impl From<Line3dPanel> for Panel {
    fn from(p: Line3dPanel) -> Self {
        Panel::Line3d(p)
    }
}
impl From<ContourPanel> for Panel {
    fn from(p: ContourPanel) -> Self {
        Panel::Contour(p)
    }
}

/// Smallest accepted figure side [px].
pub const MIN_SIDE_PX: u32 = 100;
/// Largest accepted figure side [px].
pub const MAX_SIDE_PX: u32 = 16_384;

/// PNGs are drawn at twice the resolution and averaged down when that takes at most this
/// many device pixels.
pub const SUPERSAMPLE_MAX_PX: usize = 64 << 20;

/// A figure: a title over a grid of panels, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (empty: none).
    pub title: String,
    /// Panels, row-major.
    pub panels: Vec<Panel>,
    /// Panels per row (>= 1). Rows follow from the panel count.
    pub columns: usize,
    /// Width [px], in [`MIN_SIDE_PX`, `MAX_SIDE_PX`]. Default 1200.
    pub width_px: u32,
    /// Height [px], in [`MIN_SIDE_PX`, `MAX_SIDE_PX`]. Default 800.
    pub height_px: u32,
}

impl Figure {
    /// A one-column figure of 1200 x 800 px.
    pub fn new(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Self {
            title: title.into(),
            panels,
            columns: 1,
            width_px: 1200,
            height_px: 800,
        }
    }

    /// The same figure with `columns` panels per row.
    pub fn with_columns(mut self, columns: usize) -> Self {
        self.columns = columns;
        self
    }

    /// The same figure with another size [px].
    pub fn with_size(mut self, width_px: u32, height_px: u32) -> Self {
        self.width_px = width_px;
        self.height_px = height_px;
        self
    }

    /// Check the description: sizes, columns, ranges, grids and shapes.
    pub fn validate(&self) -> Result<(), PlotError> {
        let inv = |field: String, value: String, rule: &str| PlotError::Invalid {
            field,
            value,
            rule: rule.to_string(),
        };
        for (name, v) in [("width_px", self.width_px), ("height_px", self.height_px)] {
            if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v) {
                return Err(inv(
                    name.into(),
                    v.to_string(),
                    &format!("must be in [{MIN_SIDE_PX}, {MAX_SIDE_PX}] px"),
                ));
            }
        }
        if self.columns == 0 {
            return Err(inv("columns".into(), "0".into(), "must be at least 1"));
        }
        let check_range = |field: String, r: &Option<[f64; 2]>| match r {
            Some([a, b]) if !(a.is_finite() && b.is_finite() && a < b) => Err(inv(
                field,
                format!("[{a}, {b}]"),
                "must be finite with min < max",
            )),
            _ => Ok(()),
        };
        let check_shapes = |field: &str, shapes: &[Shape]| {
            for (k, s) in shapes.iter().enumerate() {
                let (c, ok) = match s.outline {
                    Outline::Circle { centre, radius } => {
                        (centre, radius.is_finite() && radius >= 0.0)
                    }
                    Outline::Ellipse {
                        centre,
                        semi_axes: [a, b],
                        rotation_deg,
                    } => (
                        centre,
                        a.is_finite()
                            && b.is_finite()
                            && a >= 0.0
                            && b >= 0.0
                            && rotation_deg.is_finite(),
                    ),
                };
                if !ok || !c.iter().all(|v| v.is_finite()) {
                    return Err(inv(
                        format!("{field}.shapes[{k}]"),
                        format!("{:?}", s.outline),
                        "centre, rotation must be finite and radius / semi-axes finite and >= 0",
                    ));
                }
            }
            Ok(())
        };
        for (i, p) in self.panels.iter().enumerate() {
            let f = format!("panels[{i}]");
            match p {
                Panel::Xy(p) => {
                    check_range(format!("{f}.x_range"), &p.x_range)?;
                    check_range(format!("{f}.y_range"), &p.y_range)?;
                    check_shapes(&f, &p.shapes)?;
                }
                Panel::Line3d(p) => {
                    for (k, r) in p.ranges.iter().enumerate() {
                        check_range(format!("{f}.ranges[{k}]"), r)?;
                    }
                    for (name, v) in [
                        ("azimuth_deg", p.azimuth_deg),
                        ("elevation_deg", p.elevation_deg),
                    ] {
                        if !v.is_finite() {
                            return Err(inv(
                                format!("{f}.{name}"),
                                v.to_string(),
                                "must be finite",
                            ));
                        }
                    }
                    if !(-90.0..=90.0).contains(&p.elevation_deg) {
                        return Err(inv(
                            format!("{f}.elevation_deg"),
                            p.elevation_deg.to_string(),
                            "must be in [-90, 90] deg",
                        ));
                    }
                }
                Panel::Contour(p) => {
                    check_range(format!("{f}.z_range"), &p.z_range)?;
                    check_shapes(&f, &p.shapes)?;
                    let g = &p.grid;
                    for (name, axis) in [("x", &g.x), ("y", &g.y)] {
                        if let Some(k) = axis
                            .windows(2)
                            .position(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] < w[1]))
                        {
                            return Err(inv(
                                format!("{f}.grid.{name}[{}..={}]", k, k + 1),
                                format!("[{}, {}]", axis[k], axis[k + 1]),
                                "grid coordinates must be finite and strictly increasing",
                            ));
                        }
                        if axis.len() == 1 && !axis[0].is_finite() {
                            return Err(inv(
                                format!("{f}.grid.{name}[0]"),
                                axis[0].to_string(),
                                "grid coordinates must be finite",
                            ));
                        }
                    }
                    if g.z.len() != g.x.len() * g.y.len() {
                        return Err(inv(
                            format!("{f}.grid.z.len()"),
                            g.z.len().to_string(),
                            &format!(
                                "must equal x.len() * y.len() = {} * {} = {}",
                                g.x.len(),
                                g.y.len(),
                                g.x.len() * g.y.len()
                            ),
                        ));
                    }
                    if let Levels::Values(v) = &p.levels {
                        if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                            return Err(inv(
                                format!("{f}.levels"),
                                bad.to_string(),
                                "levels must be finite",
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Render and write the figure. The format follows the extension, `.svg` or `.png`
    /// (case-insensitive); anything else is [`PlotError::UnsupportedFormat`]. The file is
    /// rendered to a temporary file in the same directory and renamed into place, so a
    /// half-written figure never exists under `path`.
    pub fn save(&self, path: &Path) -> Result<(), PlotError> {
        let format = Format::of(path)?;
        self.validate()?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                // Said before drawing: the PNG encoder would report it as an image error.
                return Err(PlotError::Io {
                    path: path.to_path_buf(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        format!("no directory {}", dir.display()),
                    ),
                });
            }
        }
        canvas::ensure_font()?;
        let tmp = temp_path(path, format);
        let result = self.write_to(&tmp, format, path);
        match result {
            Ok(()) => std::fs::rename(&tmp, path).map_err(|source| {
                let _ = std::fs::remove_file(&tmp);
                PlotError::Io {
                    path: path.to_path_buf(),
                    source,
                }
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        }
    }

    fn write_to(&self, tmp: &Path, format: Format, path: &Path) -> Result<(), PlotError> {
        let size = (self.width_px, self.height_px);
        let draw_err = |message: String| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        };
        match format {
            Format::Svg => {
                let mut text = String::new();
                {
                    let device = (self.width_px * SVG_SCALE, self.height_px * SVG_SCALE);
                    let root = SVGBackend::with_string(&mut text, device).into_drawing_area();
                    self.render(&root, false, SVG_SCALE as f64)
                        .map_err(draw_err)?;
                    root.present().map_err(|e| draw_err(e.to_string()))?;
                }
                let text = svg_fix_up(&text, self.width_px, self.height_px);
                // Named by the figure's path: the temporary name is ours, not the user's.
                std::fs::write(tmp, text).map_err(|source| PlotError::Io {
                    path: path.to_path_buf(),
                    source,
                })
            }
            Format::Png => {
                let rgb = self.render_png_rgb().map_err(draw_err)?;
                // The bitmap backend encodes by extension: the temporary name ends in .png.
                let mut backend = BitMapBackend::new(tmp, size);
                backend
                    .blit_bitmap((0, 0), size, &rgb)
                    .map_err(|e| draw_err(format!("copying the image: {e}")))?;
                backend
                    .present()
                    .map_err(|e| draw_err(format!("encoding PNG: {e}")))
            }
        }
    }

    /// Render for a PNG: an RGB buffer of `width_px * height_px * 3` bytes, drawn at twice
    /// the resolution and averaged down (anti-aliased lines), unless that would exceed
    /// [`SUPERSAMPLE_MAX_PX`] device pixels.
    pub(crate) fn render_png_rgb(&self) -> Result<Vec<u8>, String> {
        let (w, h) = (self.width_px as usize, self.height_px as usize);
        let ss = if 4 * w * h <= SUPERSAMPLE_MAX_PX {
            2
        } else {
            1
        };
        let (bw, bh) = (w * ss, h * ss);
        let mut big = vec![255u8; bw * bh * 3];
        {
            let root =
                BitMapBackend::with_buffer(&mut big, (bw as u32, bh as u32)).into_drawing_area();
            self.render(&root, true, ss as f64)?;
            root.present().map_err(|e| e.to_string())?;
        }
        if ss == 1 {
            return Ok(big);
        }
        let mut out = vec![0u8; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let at =
                        |dx: usize, dy: usize| big[((2 * y + dy) * bw + 2 * x + dx) * 3 + c] as u32;
                    out[(y * w + x) * 3 + c] =
                        ((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8;
                }
            }
        }
        Ok(out)
    }

    /// Render into an RGB buffer as the PNG would be (tests).
    #[cfg(test)]
    pub(crate) fn render_rgb(&self) -> Result<Vec<u8>, PlotError> {
        self.validate()?;
        canvas::ensure_font()?;
        self.render_png_rgb().map_err(|message| PlotError::Draw {
            path: PathBuf::from("<buffer>"),
            message,
        })
    }

    fn render<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bitmap: bool,
        scale: f64,
    ) -> Result<(), String> {
        let cv = canvas::Canvas::new(root, bitmap, scale);
        let (w, h) = (self.width_px as f64, self.height_px as f64);
        cv.fill_rect(canvas::Rect::new(0.0, 0.0, w, h), Rgb::WHITE)?;
        let fonts = canvas::Fonts::for_figure(w, h);
        let mut top = 0.0;
        if !self.title.is_empty() {
            let th = fonts.figure_title * 1.9;
            cv.text(
                &self.title,
                (w / 2.0, th / 2.0),
                &canvas::TextOpts::centred(fonts.figure_title),
            )?;
            top = th;
        }
        if self.panels.is_empty() {
            return Ok(());
        }
        let cols = self.columns.min(self.panels.len()).max(1);
        let rows = self.panels.len().div_ceil(cols);
        let cell_w = w / cols as f64;
        let cell_h = (h - top) / rows as f64;
        let fonts = fonts.for_cell(cell_w, cell_h);
        for (k, panel) in self.panels.iter().enumerate() {
            let (r, c) = (k / cols, k % cols);
            let rect = canvas::Rect::new(
                c as f64 * cell_w,
                top + r as f64 * cell_h,
                (c + 1) as f64 * cell_w,
                top + (r + 1) as f64 * cell_h,
            );
            let res = match panel {
                Panel::Xy(p) => xy::draw(&cv, rect, &fonts, p),
                Panel::Line3d(p) => line3d::draw(&cv, rect, &fonts, p),
                Panel::Contour(p) => contour::draw(&cv, rect, &fonts, p),
            };
            res.map_err(|e| format!("panel {k} ('{}'): {e}", panel.title()))?;
        }
        Ok(())
    }
}

/// SVG coordinates are written in 1/`SVG_SCALE` pixels (plotters writes integers), and the
/// `viewBox` maps them back to the figure size: smooth curves without file-size cost.
const SVG_SCALE: u32 = 4;

/// Post-process plotters' SVG: the outer size back to `w` x `h` px (the viewBox keeps the
/// fine coordinates); embedded rasters, drawn at logical resolution, displayed at the
/// device size; and their MIME type, which plotters-svg 0.3.7 writes as "data:png".
fn svg_fix_up(text: &str, w: u32, h: u32) -> String {
    let s = SVG_SCALE;
    let head_from = format!("<svg width=\"{}\" height=\"{}\"", w * s, h * s);
    let head_to = format!("<svg width=\"{w}\" height=\"{h}\"");
    let mut out = String::with_capacity(text.len());
    for (k, line) in text.split_inclusive('\n').enumerate() {
        if k == 0 {
            out.push_str(&line.replacen(&head_from, &head_to, 1));
        } else if line.starts_with("<image ") {
            let l = scale_attr(line, "width", s);
            let l = scale_attr(&l, "height", s);
            out.push_str(&l.replacen(
                "href=\"data:png;base64,",
                "href=\"data:image/png;base64,",
                1,
            ));
        } else {
            out.push_str(line);
        }
    }
    out
}

/// Multiply the integer attribute `name="..."` of an SVG tag by `s`.
fn scale_attr(line: &str, name: &str, s: u32) -> String {
    let key = format!(" {name}=\"");
    let Some(start) = line.find(&key).map(|i| i + key.len()) else {
        return line.to_string();
    };
    let end = line[start..].find('"').map_or(start, |e| start + e);
    match line[start..end].parse::<u64>() {
        Ok(v) => format!("{}{}{}", &line[..start], v * s as u64, &line[end..]),
        Err(_) => line.to_string(),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

impl Format {
    fn of(path: &Path) -> Result<Format, PlotError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
    fn ext(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// A unique hidden temporary name next to `path`, ending in the format's extension.
fn temp_path(path: &Path, format: Format) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "figure".into());
    let tmp_name = format!(".{name}.tmp-{}-{n}.{}", std::process::id(), format.ext());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}

#[cfg(test)]
mod tests;
