//! Drawing primitives in pixel coordinates over any plotters backend: clipped polylines,
//! dashes, polygons, markers and consistently aligned text; colours, palette and colour map;
//! the embedded font.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::{BitMapElement, Circle, PathElement, Polygon, Rectangle, Text};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{
    FontFamily, FontStyle, FontTransform, IntoFont, RGBAColor, ShapeStyle, TextStyle,
};

use super::PlotError;

/// DejaVu Sans, shipped with the crate (licence: `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family name the font is registered under. SVG files name it too, and every SVG
/// viewer maps `sans-serif` to a font it has.
const FAMILY: &str = "sans-serif";

/// Register the embedded font with plotters, once per process.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_BYTES)
                .map_err(|_| "not a valid TrueType font".to_string())
        })
        .clone()
        .map_err(PlotError::Font)
}

/// An opaque colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// From `0xRRGGBB`.
    pub const fn hex(v: u32) -> Rgb {
        Rgb((v >> 16) as u8, (v >> 8) as u8, v as u8)
    }
    /// Linear blend: `t = 0` is `self`, `t = 1` is `other`.
    pub fn mix(self, other: Rgb, t: f64) -> Rgb {
        let t = t.clamp(0.0, 1.0);
        let f = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
        Rgb(f(self.0, other.0), f(self.1, other.1), f(self.2, other.2))
    }
    /// Relative luminance in [0, 1] (Rec. 709 weights on the sRGB values).
    pub fn luminance(self) -> f64 {
        (0.2126 * self.0 as f64 + 0.7152 * self.1 as f64 + 0.0722 * self.2 as f64) / 255.0
    }
    pub(crate) fn rgba(self, alpha: f64) -> RGBAColor {
        RGBAColor(self.0, self.1, self.2, alpha)
    }
}

/// The default series colours: Okabe & Ito (2008), distinguishable with the common colour
/// vision deficiencies; yellow is left out (too faint on white).
pub const PALETTE: [Rgb; 7] = [
    Rgb::hex(0x0072B2), // blue
    Rgb::hex(0xD55E00), // vermillion
    Rgb::hex(0x009E73), // bluish green
    Rgb::hex(0xCC79A7), // reddish purple
    Rgb::hex(0xE69F00), // orange
    Rgb::hex(0x56B4E9), // sky blue
    Rgb::hex(0x000000), // black
];

/// The default palette colour of series number `i`.
pub(crate) fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// Viridis (van der Walt & Smith, matplotlib; perceptually uniform, colour-blind safe),
/// sampled at 11 equidistant points and interpolated linearly. `t` in [0, 1].
pub(crate) fn viridis(t: f64) -> Rgb {
    const V: [u32; 11] = [
        0x440154, 0x482475, 0x414487, 0x355F8D, 0x2A788E, 0x21918C, 0x22A884, 0x44BF70, 0x7AD151,
        0xBDDF26, 0xFDE725,
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (V.len() - 1) as f64;
    let k = (s.floor() as usize).min(V.len() - 2);
    Rgb::hex(V[k]).mix(Rgb::hex(V[k + 1]), s - k as f64)
}

/// Text colour.
pub(crate) const TEXT: Rgb = Rgb::hex(0x1A1A1A);
/// Secondary text (tick labels, reference-line labels).
pub(crate) const TEXT2: Rgb = Rgb::hex(0x404040);
/// Axis frame colour.
pub(crate) const FRAME: Rgb = Rgb::hex(0x4D4D4D);
/// Grid line colour.
pub(crate) const GRID: Rgb = Rgb::hex(0xE3E3E3);

/// An axis-aligned pixel rectangle, `x0 < x1`, `y0 < y1` (y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Rect {
        Rect { x0, y0, x1, y1 }
    }
    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    pub fn h(&self) -> f64 {
        self.y1 - self.y0
    }
    pub fn inset(&self, left: f64, top: f64, right: f64, bottom: f64) -> Rect {
        Rect::new(
            self.x0 + left,
            self.y0 + top,
            self.x1 - right,
            self.y1 - bottom,
        )
    }
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

/// Font sizes [px] for one figure cell.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fonts {
    pub figure_title: f64,
    pub title: f64,
    pub label: f64,
    pub tick: f64,
    pub legend: f64,
}

impl Fonts {
    /// Sizes from the figure size: readable at 100 % for the usual 800 - 1600 px figures.
    pub fn for_figure(w: f64, h: f64) -> Fonts {
        let base = (w.min(h) / 40.0).clamp(13.0, 24.0);
        Fonts {
            figure_title: base * 1.45,
            title: base * 1.15,
            label: base,
            tick: base * 0.9,
            legend: base * 0.9,
        }
    }
    /// Shrink for small cells so that labels keep fitting.
    pub fn for_cell(self, w: f64, h: f64) -> Fonts {
        let limit = (w.min(h) / 21.0).max(10.0);
        let k = (limit / self.label).min(1.0);
        Fonts {
            figure_title: self.figure_title,
            title: self.title * k,
            label: self.label * k,
            tick: self.tick * k,
            legend: self.legend * k,
        }
    }
}

/// Horizontal text alignment relative to the anchor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HAlign {
    Left,
    Centre,
    Right,
}

/// Vertical text alignment relative to the anchor, on the capital letters and digits (what
/// the eye aligns on): `Top` puts the cap line at the anchor, `Middle` its middle, `Bottom`
/// the baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VAlign {
    Top,
    Middle,
    Bottom,
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct TextOpts {
    pub size: f64,
    pub h: HAlign,
    pub v: VAlign,
    /// Rotated a quarter turn counter-clockwise (reads bottom to top).
    pub rotated: bool,
    pub color: Rgb,
}

impl TextOpts {
    pub fn new(size: f64, h: HAlign, v: VAlign) -> TextOpts {
        TextOpts {
            size,
            h,
            v,
            rotated: false,
            color: TEXT,
        }
    }
    pub fn centred(size: f64) -> TextOpts {
        TextOpts::new(size, HAlign::Centre, VAlign::Middle)
    }
    pub fn color(mut self, c: Rgb) -> TextOpts {
        self.color = c;
        self
    }
    pub fn rotated(mut self) -> TextOpts {
        self.rotated = true;
        self
    }
}

/// Device pixel for plotters, kept far from i32 overflow.
fn px(v: f64) -> i32 {
    if v.is_finite() {
        v.round().clamp(-1.0e6, 1.0e6) as i32
    } else {
        0
    }
}

pub(crate) type DrawResult = Result<(), String>;

/// A drawing surface in logical pixel coordinates (the figure's `width_px` x `height_px`);
/// `scale` device pixels per logical pixel (2 when a PNG is supersampled).
pub(crate) struct Canvas<'a, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    /// true for the bitmap backend: text metrics differ from SVG's.
    bitmap: bool,
    scale: f64,
}

impl<'a, DB: DrawingBackend> Canvas<'a, DB> {
    pub fn new(area: &'a DrawingArea<DB, Shift>, bitmap: bool, scale: f64) -> Self {
        Canvas {
            area,
            bitmap,
            scale,
        }
    }

    /// Pixels per logical pixel of rasters passed to [`Canvas::image`]: the device scale
    /// for bitmaps; 1 for SVG, whose rasters are stretched to the device size afterwards
    /// (see `svg_fix_up`).
    pub fn raster_scale(&self) -> f64 {
        if self.bitmap {
            self.scale
        } else {
            1.0
        }
    }

    /// An RGB raster (`w * h * 3` bytes at [`Canvas::raster_scale`]) with its top-left
    /// corner at `at` (logical). SVG embeds it as one PNG image.
    pub fn image(&self, at: (f64, f64), (w, h): (u32, u32), rgb: Vec<u8>) -> DrawResult {
        let el = BitMapElement::with_owned_buffer(self.pt(at), (w, h), rgb)
            .ok_or_else(|| format!("raster buffer does not hold {w} x {h} RGB pixels"))?;
        self.area.draw(&el).map_err(|e| e.to_string())
    }

    fn pt(&self, (x, y): (f64, f64)) -> (i32, i32) {
        (px(x * self.scale), px(y * self.scale))
    }

    fn style(&self, color: Rgb, width: f64, filled: bool) -> ShapeStyle {
        ShapeStyle {
            color: color.rgba(1.0),
            filled,
            stroke_width: (width * self.scale).round().max(1.0) as u32,
        }
    }

    pub fn fill_rect(&self, r: Rect, color: Rgb) -> DrawResult {
        self.area
            .draw(&Rectangle::new(
                [self.pt((r.x0, r.y0)), self.pt((r.x1, r.y1))],
                self.style(color, 1.0, true),
            ))
            .map_err(|e| e.to_string())
    }

    pub fn stroke_rect(&self, r: Rect, color: Rgb, width: f64) -> DrawResult {
        let p = [
            (r.x0, r.y0),
            (r.x1, r.y0),
            (r.x1, r.y1),
            (r.x0, r.y1),
            (r.x0, r.y0),
        ];
        self.polyline(&p, color, width)
    }

    /// A polyline in pixels (no clipping).
    pub fn polyline(&self, p: &[(f64, f64)], color: Rgb, width: f64) -> DrawResult {
        self.polyline_alpha(p, color, 1.0, width)
    }

    pub fn polyline_alpha(
        &self,
        p: &[(f64, f64)],
        color: Rgb,
        alpha: f64,
        width: f64,
    ) -> DrawResult {
        if p.len() < 2 {
            return Ok(());
        }
        let mut style = self.style(color, width, false);
        style.color = color.rgba(alpha);
        let points: Vec<(i32, i32)> = p.iter().map(|&q| self.pt(q)).collect();
        for run in split_at_sharp_turns(&points) {
            self.area
                .draw(&PathElement::new(run, style))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// A polyline clipped to `clip`.
    pub fn polyline_clipped(
        &self,
        p: &[(f64, f64)],
        clip: Rect,
        color: Rgb,
        width: f64,
    ) -> DrawResult {
        for run in clip_polyline(p, clip) {
            self.polyline(&run, color, width)?;
        }
        Ok(())
    }

    /// A dashed polyline clipped to `clip`; dash and gap lengths in pixels.
    pub fn dashed_clipped(
        &self,
        p: &[(f64, f64)],
        clip: Rect,
        color: Rgb,
        width: f64,
        dash: f64,
        gap: f64,
    ) -> DrawResult {
        for run in clip_polyline(p, clip) {
            for d in dashes(&run, dash, gap) {
                self.polyline(&d, color, width)?;
            }
        }
        Ok(())
    }

    pub fn polygon(&self, p: &[(f64, f64)], color: Rgb) -> DrawResult {
        if p.len() < 3 {
            return Ok(());
        }
        self.area
            .draw(&Polygon::new(
                p.iter().map(|&q| self.pt(q)).collect::<Vec<_>>(),
                self.style(color, 1.0, true),
            ))
            .map_err(|e| e.to_string())
    }

    pub fn circle(
        &self,
        c: (f64, f64),
        r: f64,
        color: Rgb,
        filled: bool,
        width: f64,
    ) -> DrawResult {
        self.area
            .draw(&Circle::new(
                self.pt(c),
                (r * self.scale).round().max(1.0) as i32,
                self.style(color, width, filled),
            ))
            .map_err(|e| e.to_string())
    }

    /// A filled marker of "radius" `r` px; the shape by index: circle, square, triangle,
    /// diamond.
    /// Light colours get a dark outline so that they show on white.
    pub fn marker(&self, c: (f64, f64), r: f64, shape: usize, color: Rgb) -> DrawResult {
        let (x, y) = c;
        let outline: Vec<(f64, f64)> = match shape % 4 {
            0 => {
                self.circle(c, r, color, true, 1.0)?;
                if color.luminance() > 0.7 {
                    self.circle(c, r, Rgb::hex(0x333333), false, 1.0)?;
                }
                return Ok(());
            }
            1 => {
                let s = r * 0.85;
                vec![
                    (x - s, y - s),
                    (x + s, y - s),
                    (x + s, y + s),
                    (x - s, y + s),
                ]
            }
            2 => {
                let s = r * 1.25;
                vec![
                    (x, y - s),
                    (x + s * 0.87, y + s * 0.5),
                    (x - s * 0.87, y + s * 0.5),
                ]
            }
            _ => {
                let s = r * 1.2;
                vec![(x, y - s), (x + s, y), (x, y + s), (x - s, y)]
            }
        };
        self.polygon(&outline, color)?;
        if color.luminance() > 0.7 {
            let mut closed = outline.clone();
            closed.push(outline[0]);
            self.polyline(&closed, Rgb::hex(0x333333), 1.0)?;
        }
        Ok(())
    }

    fn text_style(&self, size: f64) -> TextStyle<'static> {
        (FontFamily::Name(FAMILY), size * self.scale)
            .into_font()
            .into()
    }

    /// The advance width of `s` at `size` px (logical).
    pub fn text_width(&self, s: &str, size: f64) -> f64 {
        if s.is_empty() {
            return 0.0;
        }
        self.area
            .estimate_text_size(s, &self.text_style(size))
            .map(|(w, _)| w as f64 / self.scale)
            .unwrap_or(0.6 * size * s.chars().count() as f64)
    }

    /// Draw `s` at the anchor `at` (pixels).
    pub fn text(&self, s: &str, at: (f64, f64), o: &TextOpts) -> DrawResult {
        if s.is_empty() {
            return Ok(());
        }
        let size = o.size;
        // Baseline offset of plotters' VPos::Top placement, and the cap height, per backend:
        // the bitmap backend draws ab_glyph outlines with the baseline half a size below the
        // anchor; the SVG backend writes dy = 0.76 em with em = size / 1.24. DejaVu Sans'
        // cap height is 0.729 em (0.626 size at ab_glyph's scale, 0.588 size in SVG).
        let (base_off, cap) = if self.bitmap {
            (0.5 * size, 0.626 * size)
        } else {
            (0.76 / 1.24 * size, 0.588 * size)
        };
        let d = match o.v {
            VAlign::Top => cap,
            VAlign::Middle => cap / 2.0,
            VAlign::Bottom => 0.0,
        } - base_off;
        let hpos = match o.h {
            HAlign::Left => HPos::Left,
            HAlign::Centre => HPos::Center,
            HAlign::Right => HPos::Right,
        };
        let color = o.color.rgba(1.0);
        let mut style = self
            .text_style(size)
            .pos(Pos::new(hpos, VPos::Top))
            .color(&color);
        let anchor = if o.rotated {
            style = style.transform(FontTransform::Rotate270);
            (at.0 + d, at.1)
        } else {
            (at.0, at.1 + d)
        };
        self.area
            .draw(&Text::new(s.to_string(), self.pt(anchor), style))
            .map_err(|e| e.to_string())
    }
}

/// Splits a pixel polyline at the vertices where a wide stroke's miter join would be longer
/// than four line widths (SVG's default `stroke-miterlimit`: the segments meet at less than
/// 29 deg). plotters' bitmap backend joins wide strokes by unlimited miters, so a reversal
/// (a wrapped angle, a noisy series) would draw a spike across the figure; at a split the
/// two runs end with butt caps instead. Repeated points are dropped first.
fn split_at_sharp_turns(p: &[(i32, i32)]) -> Vec<Vec<(i32, i32)>> {
    let mut q: Vec<(i32, i32)> = Vec::with_capacity(p.len());
    for &v in p {
        if q.last() != Some(&v) {
            q.push(v);
        }
    }
    let dir = |a: (i32, i32), b: (i32, i32)| {
        let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
        let n = dx.hypot(dy);
        (dx / n, dy / n)
    };
    let mut runs = Vec::new();
    let mut run = Vec::with_capacity(q.len());
    for (k, &v) in q.iter().enumerate() {
        run.push(v);
        if k > 0 && k + 1 < q.len() {
            let (a, b) = (dir(q[k - 1], v), dir(v, q[k + 1]));
            // Miter length / width = 1 / sin(theta / 2), theta the angle between the
            // segments; sin^2(theta / 2) = (1 + d1 . d2) / 2 < 1/16 past the limit of 4.
            if (1.0 + a.0 * b.0 + a.1 * b.1) / 2.0 < 1.0 / 16.0 {
                runs.push(std::mem::replace(&mut run, vec![v]));
            }
        }
    }
    if run.len() >= 2 {
        runs.push(run);
    }
    runs
}

/// Clip the segment `a`-`b` to `r` (Liang-Barsky); `None` when it lies outside.
fn clip_segment(a: (f64, f64), b: (f64, f64), r: Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Clip a polyline to `r`, returning the visible runs. Non-finite points break the line.
pub(crate) fn clip_polyline(p: &[(f64, f64)], r: Rect) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let finite = |q: &(f64, f64)| q.0.is_finite() && q.1.is_finite();
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        let seg = if finite(&a) && finite(&b) {
            clip_segment(a, b, r)
        } else {
            None
        };
        match seg {
            Some((ca, cb)) => {
                let joined = cur
                    .last()
                    .is_some_and(|l| (l.0 - ca.0).abs() < 1e-9 && (l.1 - ca.1).abs() < 1e-9);
                if !joined {
                    if cur.len() > 1 {
                        runs.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(ca);
                }
                cur.push(cb);
            }
            None => {
                if cur.len() > 1 {
                    runs.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        runs.push(cur);
    }
    runs
}

/// Split a polyline into dashes of length `dash` separated by `gap` (pixels); a dash may
/// turn a corner.
fn dashes(p: &[(f64, f64)], dash: f64, gap: f64) -> Vec<Vec<(f64, f64)>> {
    let period = dash + gap;
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut s = 0.0; // arc length at the start of the current segment
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        if len <= 0.0 || !len.is_finite() {
            continue;
        }
        let at = |t: f64| (a.0 + (b.0 - a.0) * t / len, a.1 + (b.1 - a.1) * t / len);
        let mut t = 0.0;
        while t < len {
            let phase = (s + t) % period;
            if phase < dash {
                if cur.is_empty() {
                    cur.push(at(t));
                }
                let dash_end = t + (dash - phase);
                let end = dash_end.min(len);
                cur.push(at(end));
                if dash_end <= len {
                    out.push(std::mem::take(&mut cur));
                }
                t = end;
            } else {
                t = (t + (period - phase)).min(len);
            }
        }
        s += len;
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out.retain(|d| d.len() > 1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sharp_turns_split_a_polyline_and_gentle_ones_do_not() {
        // A reversal (a wrapped angle: up, jump down, up again) splits at both turns.
        let zigzag = [(0, 0), (10, -50), (11, 50), (20, 0)];
        let runs = split_at_sharp_turns(&zigzag);
        assert_eq!(
            runs,
            vec![
                vec![(0, 0), (10, -50)],
                vec![(10, -50), (11, 50)],
                vec![(11, 50), (20, 0)]
            ]
        );
        // A right angle (miter ratio 1.41) and a straight line stay one run; repeated points go.
        let gentle = [(0, 0), (10, 0), (10, 0), (10, 10), (20, 20)];
        assert_eq!(
            split_at_sharp_turns(&gentle),
            vec![vec![(0, 0), (10, 0), (10, 10), (20, 20)]]
        );
        // 30 deg between the segments (ratio 3.86) joins, 20 deg (5.76) splits.
        let v = |deg: f64| {
            let r = (180.0 - deg).to_radians();
            (
                (1000.0 * (1.0 + r.cos())).round() as i32,
                (1000.0 * r.sin()).round() as i32,
            )
        };
        assert_eq!(split_at_sharp_turns(&[(0, 0), (1000, 0), v(30.0)]).len(), 1);
        assert_eq!(split_at_sharp_turns(&[(0, 0), (1000, 0), v(20.0)]).len(), 2);
    }

    #[test]
    fn clip_segment_through_rect_is_cut_at_the_edges() {
        let r = Rect::new(0.0, 0.0, 10.0, 10.0);
        let (a, b) = clip_segment((-5.0, 5.0), (15.0, 5.0), r).unwrap();
        assert_eq!((a, b), ((0.0, 5.0), (10.0, 5.0)));
        assert!(clip_segment((-5.0, -1.0), (15.0, -1.0), r).is_none());
    }

    #[test]
    fn clip_polyline_breaks_at_nan_and_outside() {
        let r = Rect::new(0.0, 0.0, 10.0, 10.0);
        let p = [
            (1.0, 1.0),
            (2.0, 2.0),
            (f64::NAN, 0.0),
            (3.0, 3.0),
            (4.0, 4.0),
            (20.0, 4.0),
            (20.0, 5.0),
            (5.0, 5.0),
        ];
        let runs = clip_polyline(&p, r);
        assert_eq!(runs.len(), 3, "{runs:?}");
        assert_eq!(runs[0], vec![(1.0, 1.0), (2.0, 2.0)]);
        assert_eq!(runs[1], vec![(3.0, 3.0), (4.0, 4.0), (10.0, 4.0)]);
        assert_eq!(runs[2], vec![(10.0, 5.0), (5.0, 5.0)]);
    }

    #[test]
    fn dashes_cover_dash_fraction_of_length() {
        let p = [(0.0, 0.0), (35.0, 0.0), (35.0, 35.0)];
        let d = dashes(&p, 6.0, 4.0);
        let drawn: f64 = d
            .iter()
            .flat_map(|s| {
                s.windows(2)
                    .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
            })
            .sum();
        // 70 px = 7 periods of 10 px, 6 px drawn in each
        assert!((drawn - 42.0).abs() < 1e-9, "drawn {drawn}");
    }

    #[test]
    fn viridis_end_points() {
        assert_eq!(viridis(0.0), Rgb::hex(0x440154));
        assert_eq!(viridis(1.0), Rgb::hex(0xFDE725));
        assert_eq!(viridis(f64::NAN), Rgb::hex(0x440154));
    }
}
