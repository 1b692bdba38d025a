//! SVG figures in the style of Perdereau, Passi and Drouin (2002).
//!
//! Every function here is pure: it takes plain data and returns a complete SVG document as a
//! [`String`]. Nothing is written to disk (the command-line program does that) and nothing is printed.
//! Text (title, axis labels, tick labels, legend) is emitted as SVG `<text>` elements, so no font
//! file is needed to build the figures; the viewer picks a `sans-serif` font.
//!
//! # Figures
//!
//! * [`configurations_svg`] — *successive configurations* (the paper's Figs. 12, 14, 16, 18, 19, 21,
//!   24 and 25). Equal-aspect axes in metres (`x [m]`, `y [m]`), the desired path as a black line,
//!   each arm configuration as a polyline from the base through every joint origin to the tip with a
//!   dot at each joint and its link bodies (capsules with their radii) lightly shaded, the colour going from blue (first time) to red (last time) and the opacity
//!   increasing with time. An obstacle outline that moves is drawn at each time in the hue of the arm
//!   configuration of that time (so a moving obstacle appears several times); an outline that is the
//!   same at every time is drawn once, in grey; true shapes are solid lines, constraint boundaries
//!   (the margins) dashed. A side panel explains the styles and lists the times
//!   (e.g. `t = 0.00 … 3.00 s, every 0.25 s`) with their colours.
//! * [`time_series_svg`] — one or more curves against time: joint torques (Figs. 13, 15, 17,
//!   `torque [N·m]`), end-effector error (Fig. 26, `error [m]`, usually with a logarithmic y axis),
//!   clearance (`clearance [m]`)… The axis labels are given by the caller and should carry the unit.
//! * [`panels_svg`] — one panel per curve, stacked over a common time axis, each with its allowed
//!   range shaded (joint positions with their ranges, joint velocities with their limits).
//! * [`step_series_svg`] — integer-valued data per sample, such as the number of iterations of the
//!   inverse geometric model at each point of the path (Figs. 22, 23, `iterations`), drawn as a
//!   staircase with a dot at each sample, the y axis including zero.
//!
//! # Robustness
//!
//! Non-finite coordinates (and coordinates beyond ±1e100, which cannot be mapped to pixels) are
//! skipped: a curve or polyline is broken where they occur. Empty inputs, a single point and constant
//! values give a figure with a sensible default range instead of an error or a panic.
//!
//! # Errors
//!
//! A failure of the drawing backend is reported as an [`Error::Parameter`] named `figure`.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Size of the configuration figure in pixels (plot and side panel).
const CONFIG_SIZE: (u32, u32) = (960, 760);
/// Width of the side panel of the configuration figure.
const PANEL_WIDTH: u32 = 210;
/// Size of the time-series figures in pixels.
const SERIES_SIZE: (u32, u32) = (860, 500);
/// Largest magnitude of a coordinate that is drawn.
const MAX_COORD: f64 = 1e100;
/// Floor used on a logarithmic axis when no value is positive.
const LOG_FLOOR: f64 = 1e-16;
/// Largest number of entries in the side panel of the configuration figure.
const MAX_PANEL_ENTRIES: usize = 14;
/// Distinguishable line colours for time series (colour-blind friendly "tab10" palette).
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// A polyline in the plane, in metres: an obstacle outline or any extra curve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polyline {
    /// The vertices, in order.
    pub points: Vec<[f64; 2]>,
    /// Whether the last vertex joins the first (an outline).
    pub closed: bool,
    /// Drawn dashed (a constraint boundary, where the true shape is solid).
    pub dashed: bool,
}

/// A capsule in the plane: the segment `a`–`b` dilated by `radius` (an arm link's body seen along an
/// axis; the orthogonal projection of a 3-D capsule is this, exactly), in metres.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Capsule2d {
    /// First end.
    pub a: [f64; 2],
    /// Second end.
    pub b: [f64; 2],
    /// Radius.
    pub radius: f64,
}

impl Capsule2d {
    /// The outline: a half circle round each end joined by the two sides (a circle when `a = b`).
    pub fn outline(&self, per_half: usize) -> Vec<[f64; 2]> {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let len = dx.hypot(dy);
        let start = if len > 0.0 { dy.atan2(dx) - std::f64::consts::FRAC_PI_2 } else { 0.0 };
        let mut pts = Vec::with_capacity(2 * per_half + 2);
        for (centre, offset) in [(self.b, 0.0), (self.a, std::f64::consts::PI)] {
            for i in 0..=per_half {
                let th = start + offset + std::f64::consts::PI * i as f64 / per_half as f64;
                pts.push([centre[0] + self.radius * th.cos(), centre[1] + self.radius * th.sin()]);
            }
        }
        pts
    }
}

/// One arm configuration at one time, with the obstacle outlines at that time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmFrame {
    /// The time in seconds.
    pub t: f64,
    /// The base, each joint origin and the tip, in order, in metres.
    pub joints: Vec<[f64; 2]>,
    /// The obstacle outlines at time `t`, in metres.
    pub obstacles: Vec<Polyline>,
    /// The arm's bodies (link capsules with their radii), shaded lightly in the frame's colour.
    pub capsules: Vec<Capsule2d>,
}

/// A named curve of `(x, y)` points.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The name shown in the legend (when there is more than one series).
    pub name: String,
    /// The points, in order of x.
    pub points: Vec<[f64; 2]>,
}

/// Maps a drawing error to the library's error type.
fn figure_error(e: impl std::fmt::Display) -> Error {
    Error::parameter("figure", e, "data the SVG backend can draw")
}

/// Whether a coordinate can be drawn.
fn drawable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_COORD
}

/// Splits points into runs of drawable points (a non-drawable point breaks the curve).
fn runs(points: impl IntoIterator<Item = Option<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for p in points {
        match p {
            Some(p) => current.push(p),
            None if !current.is_empty() => out.push(std::mem::take(&mut current)),
            None => {}
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// A point as a tuple when both coordinates are drawable.
fn point(p: &[f64; 2]) -> Option<(f64, f64)> {
    (drawable(p[0]) && drawable(p[1])).then_some((p[0], p[1]))
}

/// Running bounds of a set of points.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn empty() -> Self {
        Bounds { x: (f64::INFINITY, f64::NEG_INFINITY), y: (f64::INFINITY, f64::NEG_INFINITY) }
    }

    fn add(&mut self, (x, y): (f64, f64)) {
        self.x = (self.x.0.min(x), self.x.1.max(x));
        self.y = (self.y.0.min(y), self.y.1.max(y));
    }

    fn is_empty(&self) -> bool {
        self.x.0 > self.x.1 || self.y.0 > self.y.1
    }
}

/// Widens a degenerate interval so that it has a positive width.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo > 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        (lo, hi)
    } else {
        let d = (0.1 * lo.abs()).max(0.5);
        (lo - d, hi + d)
    }
}

/// A colour progressing with time: blue for the first configuration, red for the last.
fn time_color(i: usize, n: usize) -> (RGBColor, f64) {
    let s = if n > 1 { i as f64 / (n - 1) as f64 } else { 1.0 };
    let hsl = HSLColor((240.0 - 240.0 * s) / 360.0, 0.85, 0.42);
    let (r, g, b) = hsl.rgb();
    (RGBColor(r, g, b), 0.4 + 0.6 * s)
}

/// Whether two outlines are the same (to draw a fixed obstacle once).
fn same_outline(a: &Polyline, b: &Polyline) -> bool {
    a.closed == b.closed
        && a.points.len() == b.points.len()
        && a.points
            .iter()
            .zip(&b.points)
            .all(|(p, q)| (p[0] - q[0]).abs() <= 1e-12 && (p[1] - q[1]).abs() <= 1e-12)
}

/// The drawable points of an outline, closed if asked.
fn outline_runs(poly: &Polyline) -> Vec<Vec<(f64, f64)>> {
    let mut pts: Vec<Option<(f64, f64)>> = poly.points.iter().map(point).collect();
    if poly.closed
        && let Some(first) = pts.first().copied()
    {
        pts.push(first);
    }
    runs(pts)
}

/// Formats a time compactly.
fn fmt_time(t: f64) -> String {
    format!("{t:.2}")
}

/// The caption summarising the times of the configurations.
fn times_caption(frames: &[ArmFrame]) -> String {
    let times: Vec<f64> = frames.iter().map(|f| f.t).filter(|t| t.is_finite()).collect();
    match times.as_slice() {
        [] => "no configuration".to_string(),
        [t] => format!("t = {} s", fmt_time(*t)),
        [first, .., last] => {
            let n = times.len();
            let step = (last - first) / (n - 1) as f64;
            let uniform = step > 0.0
                && times.windows(2).all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step.abs().max(1e-9));
            if uniform {
                format!("t = {} … {} s, every {} s", fmt_time(*first), fmt_time(*last), fmt_time(step))
            } else {
                format!("t = {} … {} s, {n} configurations", fmt_time(*first), fmt_time(*last))
            }
        }
    }
}

/// Indices of the frames listed in the side panel (all of them when there are few).
fn panel_indices(n: usize) -> Vec<usize> {
    if n <= MAX_PANEL_ENTRIES {
        return (0..n).collect();
    }
    let k = MAX_PANEL_ENTRIES;
    let mut idx: Vec<usize> =
        (0..k).map(|j| ((j * (n - 1)) as f64 / (k - 1) as f64).round() as usize).collect();
    idx.dedup();
    idx
}

/// Builds the Cartesian chart of the configuration figure on `area`.
fn config_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    ChartBuilder::on(area)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(figure_error)
}

/// The "successive configurations" figure: the arm at several times, the obstacles at those times
/// and the desired path, on equal-aspect axes in metres.
///
/// * `frames` — the configurations in order of time; each is drawn as a polyline through
///   [`ArmFrame::joints`] with a dot at each joint (a larger black dot at the base), coloured from
///   blue (first) to red (last) with increasing opacity. The outlines in [`ArmFrame::obstacles`] are
///   matched by index across frames: an outline identical at every time is drawn once in grey;
///   otherwise each frame's outline is drawn in that frame's colour (skipping an outline identical
///   to the previous frame's).
/// * `path` — the desired end-effector path, drawn as a black line.
/// * `extra` — further curves (security zones, reference shapes…), drawn as thin dashed grey lines.
///
/// The bounds include every drawable point with a margin of 6 % of the larger extent. A side panel
/// gives the times (e.g. `t = 0.00 … 3.00 s, every 0.25 s`) and the colour of each listed time.
///
/// # Errors
///
/// [`Error::Parameter`] named `figure` if the drawing backend fails.
pub fn configurations_svg(
    title: &str,
    frames: &[ArmFrame],
    path: &[[f64; 2]],
    extra: &[Polyline],
) -> Result<String> {
    configurations_svg_axes(title, frames, path, extra, ("x [m]", "y [m]"))
}

/// [`configurations_svg`] with the axis descriptions `axes` (horizontal, vertical), e.g.
/// `("x [m]", "z [m]")` for a projection onto the base's xz plane.
///
/// # Errors
///
/// As [`configurations_svg`].
pub fn configurations_svg_axes(
    title: &str,
    frames: &[ArmFrame],
    path: &[[f64; 2]],
    extra: &[Polyline],
    axes: (&str, &str),
) -> Result<String> {
    // Bounds of everything drawn.
    let mut b = Bounds::empty();
    let all_points = frames
        .iter()
        .flat_map(|f| f.joints.iter().chain(f.obstacles.iter().flat_map(|o| o.points.iter())))
        .chain(path.iter())
        .chain(extra.iter().flat_map(|e| e.points.iter()));
    for p in all_points.filter_map(point) {
        b.add(p);
    }
    for c in frames.iter().flat_map(|f| &f.capsules) {
        for p in [c.a, c.b] {
            if let Some((x, y)) = point(&p)
                && drawable(c.radius)
            {
                b.add((x - c.radius, y - c.radius));
                b.add((x + c.radius, y + c.radius));
            }
        }
    }
    if b.is_empty() {
        b = Bounds { x: (-1.0, 1.0), y: (-1.0, 1.0) };
    }
    let span = (b.x.1 - b.x.0).max(b.y.1 - b.y.0);
    let span = if span > 1e-9 { span } else { 1.0 };
    let margin = 0.06 * span;
    let (sx, sy) = (b.x.1 - b.x.0 + 2.0 * margin, b.y.1 - b.y.0 + 2.0 * margin);
    let (cx, cy) = (0.5 * (b.x.0 + b.x.1), 0.5 * (b.y.0 + b.y.1));

    // Equal aspect: measure the plotting area on a scratch backend, then fit the ranges to it.
    let (pw, ph) = {
        let mut scratch = String::new();
        let root = SVGBackend::with_string(&mut scratch, CONFIG_SIZE).into_drawing_area();
        let (left, _) = root.split_horizontally(CONFIG_SIZE.0 - PANEL_WIDTH);
        let chart = config_chart(&left, title, (0.0, 1.0), (0.0, 1.0))?;
        let (w, h) = chart.plotting_area().dim_in_pixel();
        (f64::from(w.max(1)), f64::from(h.max(1)))
    };
    let scale = (sx / pw).max(sy / ph);
    let x_range = (cx - 0.5 * scale * pw, cx + 0.5 * scale * pw);
    let y_range = (cy - 0.5 * scale * ph, cy + 0.5 * scale * ph);

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, CONFIG_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(figure_error)?;
        let (left, panel) = root.split_horizontally(CONFIG_SIZE.0 - PANEL_WIDTH);
        let mut chart = config_chart(&left, title, x_range, y_range)?;
        chart
            .configure_mesh()
            .x_desc(axes.0)
            .y_desc(axes.1)
            .axis_desc_style(("sans-serif", 18))
            .label_style(("sans-serif", 14))
            .light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(figure_error)?;

        // Obstacles: fixed ones once in grey, moving ones per frame in the frame's hue.
        let n_obst = frames.iter().map(|f| f.obstacles.len()).max().unwrap_or(0);
        let grey = RGBColor(90, 90, 90);
        for k in 0..n_obst {
            let fixed = frames.iter().all(|f| f.obstacles.get(k).is_some())
                && frames.windows(2).all(|w| match (w[0].obstacles.get(k), w[1].obstacles.get(k)) {
                    (Some(a), Some(b)) => same_outline(a, b),
                    _ => false,
                });
            let mut previous: Option<&Polyline> = None;
            for (i, f) in frames.iter().enumerate() {
                let Some(o) = f.obstacles.get(k) else {
                    previous = None;
                    continue;
                };
                if previous.is_some_and(|p| same_outline(p, o)) {
                    continue;
                }
                previous = Some(o);
                let (color, alpha) = if fixed { (grey, 1.0) } else { time_color(i, frames.len()) };
                draw_outline(&mut chart, o, color, alpha)?;
                if fixed {
                    break;
                }
            }
        }

        // Extra curves.
        for e in extra {
            for run in outline_runs(e) {
                chart
                    .draw_series(DashedLineSeries::new(run, 6, 4, RGBColor(110, 110, 110).stroke_width(1)))
                    .map_err(figure_error)?;
            }
        }

        // Desired path.
        for run in runs(path.iter().map(point)) {
            chart.draw_series(LineSeries::new(run, BLACK.stroke_width(2))).map_err(figure_error)?;
        }

        // The arm's bodies: each capsule shaded lightly, outlined thinly, in the frame's colour.
        for (i, f) in frames.iter().enumerate() {
            let (color, alpha) = time_color(i, frames.len());
            for c in &f.capsules {
                let pts: Vec<(f64, f64)> = c.outline(12).iter().filter_map(point).collect();
                if pts.len() >= 3 && drawable(c.radius) && c.radius > 0.0 {
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            pts.clone(),
                            color.mix(0.07 * alpha).filled(),
                        )))
                        .map_err(figure_error)?;
                    let mut ring = pts;
                    ring.push(ring[0]);
                    chart
                        .draw_series(LineSeries::new(ring, color.mix(0.35 * alpha).stroke_width(1)))
                        .map_err(figure_error)?;
                }
            }
        }

        // Arm configurations.
        for (i, f) in frames.iter().enumerate() {
            let (color, alpha) = time_color(i, frames.len());
            let style = color.mix(alpha).stroke_width(2);
            for run in runs(f.joints.iter().map(point)) {
                chart.draw_series(LineSeries::new(run, style)).map_err(figure_error)?;
            }
            let dots = f.joints.iter().filter_map(point).collect::<Vec<_>>();
            if let Some((&base, rest)) = dots.split_first() {
                chart
                    .draw_series(rest.iter().map(|&p| Circle::new(p, 3, color.mix(alpha).filled())))
                    .map_err(figure_error)?;
                chart
                    .draw_series(std::iter::once(Circle::new(base, 5, BLACK.filled())))
                    .map_err(figure_error)?;
            }
        }

        let key = Key {
            path: !path.is_empty(),
            capsules: frames.iter().any(|f| !f.capsules.is_empty()),
            solid: frames.iter().any(|f| f.obstacles.iter().any(|o| !o.dashed)),
            dashed: frames.iter().any(|f| f.obstacles.iter().any(|o| o.dashed)),
        };
        draw_panel(&panel, frames, key)?;
        root.present().map_err(figure_error)?;
    }
    Ok(svg)
}

/// Draws one obstacle outline (filled lightly when closed).
fn draw_outline<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    o: &Polyline,
    color: RGBColor,
    alpha: f64,
) -> Result<()> {
    if o.closed {
        let pts: Vec<(f64, f64)> = o.points.iter().filter_map(point).collect();
        let fill = if o.dashed { 0.04 } else { 0.12 };
        if pts.len() >= 3 {
            chart
                .draw_series(std::iter::once(Polygon::new(pts, color.mix(fill * alpha).filled())))
                .map_err(figure_error)?;
        }
    }
    for run in outline_runs(o) {
        if o.dashed {
            chart
                .draw_series(DashedLineSeries::new(run, 7, 5, color.mix(alpha).stroke_width(2)))
                .map_err(figure_error)?;
        } else {
            chart
                .draw_series(LineSeries::new(run, color.mix(alpha).stroke_width(2)))
                .map_err(figure_error)?;
        }
    }
    Ok(())
}

/// What the side panel explains besides the times.
#[derive(Debug, Clone, Copy)]
struct Key {
    path: bool,
    capsules: bool,
    solid: bool,
    dashed: bool,
}

/// Draws the side panel of the configuration figure: what the line styles mean, the times and their
/// colours.
fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    frames: &[ArmFrame],
    key: Key,
) -> Result<()> {
    let small = ("sans-serif", 14).into_font();
    let mut y = 60;
    let line = 22;
    let caption = times_caption(frames);
    // The caption may be long: break it after the comma.
    for part in caption.split_inclusive(", ") {
        panel.draw(&Text::new(part.trim_end().to_string(), (8, y), small.clone())).map_err(figure_error)?;
        y += line;
    }
    y += 8;
    if key.path {
        panel.draw(&PathElement::new(vec![(10, y), (40, y)], BLACK.stroke_width(2))).map_err(figure_error)?;
        panel.draw(&Text::new("desired path", (48, y - 7), small.clone())).map_err(figure_error)?;
        y += line;
    }
    let grey = RGBColor(90, 90, 90);
    if key.solid {
        panel.draw(&PathElement::new(vec![(10, y), (40, y)], grey.stroke_width(2))).map_err(figure_error)?;
        panel.draw(&Text::new("obstacle (true shape)", (48, y - 7), small.clone())).map_err(figure_error)?;
        y += line;
    }
    if key.dashed {
        for x in [10, 22, 34] {
            panel
                .draw(&PathElement::new(vec![(x, y), (x + 7, y)], grey.stroke_width(2)))
                .map_err(figure_error)?;
        }
        panel
            .draw(&Text::new("constraint boundary (margin)", (48, y - 7), small.clone()))
            .map_err(figure_error)?;
        y += line;
    }
    if key.capsules {
        panel
            .draw(&Rectangle::new([(10, y - 5), (40, y + 5)], RGBColor(60, 60, 200).mix(0.15).filled()))
            .map_err(figure_error)?;
        panel.draw(&Text::new("link bodies (radius)", (48, y - 7), small.clone())).map_err(figure_error)?;
        y += line;
    }
    let indices = panel_indices(frames.len());
    for &i in &indices {
        let (color, alpha) = time_color(i, frames.len());
        let label =
            if frames[i].t.is_finite() { format!("t = {} s", fmt_time(frames[i].t)) } else { "t = ?".into() };
        panel
            .draw(&PathElement::new(vec![(10, y), (40, y)], color.mix(alpha).stroke_width(3)))
            .map_err(figure_error)?;
        panel.draw(&Text::new(label, (48, y - 7), small.clone())).map_err(figure_error)?;
        y += line;
    }
    if indices.len() < frames.len() {
        let note = format!("({} of {} shown)", indices.len(), frames.len());
        panel.draw(&Text::new(note, (8, y), small.clone())).map_err(figure_error)?;
    }
    Ok(())
}

/// One panel of [`panels_svg`]: a curve against time with an optional band of allowed values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// The panel's name, written in its top left corner (e.g. `1 (shoulder)`).
    pub name: String,
    /// The y axis label with its unit, e.g. `q [rad]`.
    pub y_label: String,
    /// The curve's points `(t, y)`, in order of t.
    pub points: Vec<[f64; 2]>,
    /// The allowed range `(lo, hi)`: shaded green, its bounds drawn as red dashed lines.
    pub band: Option<(f64, f64)>,
}

/// Height in pixels of one panel of [`panels_svg`].
const PANEL_HEIGHT: u32 = 150;

/// Panels stacked vertically with a common x axis (e.g. each joint's position over time with its
/// range as a band). Each panel's y range covers its curve and its band, padded by 8 %; a panel
/// without drawable data spans its band or `[0, 1]`. A point outside the band is a broken limit, and
/// shows as the curve leaving the shaded region.
///
/// # Errors
///
/// [`Error::Parameter`] named `figure` if the drawing backend fails.
pub fn panels_svg(title: &str, x_label: &str, panels: &[Panel]) -> Result<String> {
    let n = panels.len().max(1) as u32;
    let size = (SERIES_SIZE.0, 50 + n * PANEL_HEIGHT + 30);
    let mut x = Bounds::empty();
    for p in panels.iter().flat_map(|p| p.points.iter()).filter_map(point) {
        x.add(p);
    }
    let (x0, x1) = if x.is_empty() { (0.0, 1.0) } else { widen(x.x.0, x.x.1) };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(figure_error)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(figure_error)?;
        let (body, foot) = root.split_vertically(n * PANEL_HEIGHT);
        let areas = body.split_evenly((n as usize, 1));
        let green = RGBColor(44, 160, 44);
        let red = RGBColor(214, 39, 40);
        for (panel, area) in panels.iter().zip(&areas) {
            let pts: Vec<(f64, f64)> = panel.points.iter().filter_map(point).collect();
            let mut y = Bounds::empty();
            for &(px, py) in &pts {
                y.add((px, py));
            }
            let band = panel.band.filter(|(lo, hi)| drawable(*lo) && drawable(*hi) && lo <= hi);
            if let Some((lo, hi)) = band {
                y.add((x0, lo));
                y.add((x0, hi));
            }
            let (lo, hi) = if y.is_empty() { (0.0, 1.0) } else { widen(y.y.0, y.y.1) };
            let pad = 0.08 * (hi - lo);
            let mut chart = ChartBuilder::on(area)
                .margin_left(14)
                .margin_right(14)
                .margin_top(6)
                .margin_bottom(4)
                .x_label_area_size(22)
                .y_label_area_size(76)
                .build_cartesian_2d(x0..x1, lo - pad..hi + pad)
                .map_err(figure_error)?;
            let span = hi - lo + 2.0 * pad;
            let y_fmt = |v: &f64| format_linear(*v, span);
            let x_fmt = |v: &f64| format_linear(*v, x1 - x0);
            chart
                .configure_mesh()
                .y_desc(panel.y_label.as_str())
                .axis_desc_style(("sans-serif", 14))
                .label_style(("sans-serif", 12))
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .y_labels(5)
                .light_line_style(BLACK.mix(0.03))
                .bold_line_style(BLACK.mix(0.1))
                .draw()
                .map_err(figure_error)?;
            if let Some((blo, bhi)) = band {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, blo), (x1, bhi)],
                        green.mix(0.12).filled(),
                    )))
                    .map_err(figure_error)?;
                for v in [blo, bhi] {
                    chart
                        .draw_series(DashedLineSeries::new(
                            vec![(x0, v), (x1, v)],
                            6,
                            4,
                            red.mix(0.8).stroke_width(1),
                        ))
                        .map_err(figure_error)?;
                }
            }
            for run in runs(panel.points.iter().map(point)) {
                let (r, g, b) = PALETTE[0];
                chart
                    .draw_series(LineSeries::new(run, RGBColor(r, g, b).stroke_width(2)))
                    .map_err(figure_error)?;
            }
            area.draw(&Text::new(panel.name.clone(), (100, 10), ("sans-serif", 13).into_font()))
                .map_err(figure_error)?;
        }
        foot.draw(&Text::new(x_label.to_string(), ((size.0 / 2) as i32, 4), ("sans-serif", 14).into_font()))
            .map_err(figure_error)?;
        root.present().map_err(figure_error)?;
    }
    Ok(svg)
}

/// How a time series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Straight segments between samples.
    Line,
    /// A staircase holding each value until the next sample, with a dot at each sample.
    Step,
}

/// A line plot of one or more series against x, with labelled axes.
///
/// Put the unit in the labels: `"t [s]"`, `"torque [N·m]"`, `"error [m]"`, `"clearance [m]"`… A legend
/// (upper right) names the series when there is more than one. Points with a non-finite (or beyond
/// ±1e100) coordinate are skipped and break the curve; an isolated point is drawn as a dot.
///
/// With `log_y`, the y axis is logarithmic and extends to whole decades; values ≤ 0 cannot be shown
/// on it and are **clamped to a floor**: the smallest positive finite y of all series, or `1e-16` when
/// no value is positive. Without data the axes span `[0, 1]`; a constant range is widened.
///
/// # Errors
///
/// [`Error::Parameter`] named `figure` if the drawing backend fails.
pub fn time_series_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> Result<String> {
    series_svg(title, x_label, y_label, series, log_y, Kind::Line)
}

/// A staircase plot for integer data per sample, such as the number of iterations of the inverse
/// geometric model at each point of the path (`y_label` e.g. `"iterations"`).
///
/// Each value is held until the next sample (a step after each point) and each sample is marked
/// with a dot. The y axis always includes zero and its labels are integers when the ticks are.
/// Non-finite values are skipped; a legend appears when there is more than one series.
///
/// # Errors
///
/// [`Error::Parameter`] named `figure` if the drawing backend fails.
pub fn step_series_svg(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<String> {
    series_svg(title, x_label, y_label, series, false, Kind::Step)
}

/// The drawable runs of one series, with y clamped to `floor` when given (log axis).
fn series_runs(s: &Series, floor: Option<f64>) -> Vec<Vec<(f64, f64)>> {
    runs(s.points.iter().map(|p| {
        let (x, y) = point(p)?;
        Some(match floor {
            Some(f) => (x, y.max(f)),
            None => (x, y),
        })
    }))
}

/// Shared implementation of the time-series figures.
fn series_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
    kind: Kind,
) -> Result<String> {
    let floor = if log_y {
        let min_pos = series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter_map(point)
            .map(|(_, y)| y)
            .filter(|&y| y > 0.0)
            .fold(f64::INFINITY, f64::min);
        Some(if min_pos.is_finite() { min_pos } else { LOG_FLOOR })
    } else {
        None
    };
    let data: Vec<Vec<Vec<(f64, f64)>>> = series.iter().map(|s| series_runs(s, floor)).collect();

    let mut b = Bounds::empty();
    for p in data.iter().flatten().flatten() {
        b.add(*p);
    }
    if b.is_empty() {
        b = Bounds { x: (0.0, 1.0), y: if log_y { (0.1, 1.0) } else { (0.0, 1.0) } };
    }
    if kind == Kind::Step {
        b.y = (b.y.0.min(0.0), b.y.1.max(0.0));
    }
    let x = widen(b.x.0, b.x.1);

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SERIES_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(figure_error)?;
        if log_y {
            // Whole decades, so that the axis always has labelled ticks.
            // Slightly beyond the decades, so that rounding in plotters keeps the end ticks.
            let lo = 10f64.powf(b.y.0.log10().floor()) * (1.0 - 1e-9);
            let hi = 10f64.powf(b.y.1.log10().ceil()) * (1.0 + 1e-9);
            let hi = if hi > lo { hi } else { lo * 10.0 };
            let fmt = |v: &f64| format!("{v:.0e}");
            render(&root, title, x_label, y_label, series, &data, kind, x, (lo..hi).log_scale(), 10, &fmt)?;
        } else {
            let (lo, hi) = widen(b.y.0, b.y.1);
            let pad = 0.05 * (hi - lo);
            let lo = if kind == Kind::Step && lo >= 0.0 { lo } else { lo - pad };
            let integer = kind == Kind::Step;
            let fmt = |v: &f64| {
                // Integer data: no label between integers.
                if integer && (v - v.round()).abs() > 1e-9 {
                    String::new()
                } else {
                    format_linear(*v, hi - lo)
                }
            };
            // For integer data, few enough ticks that the step between them is at least one.
            let n_labels = if integer { ((hi - lo).floor() as usize + 1).clamp(2, 10) } else { 10 };
            render(&root, title, x_label, y_label, series, &data, kind, x, lo..hi + pad, n_labels, &fmt)?;
        }
        root.present().map_err(figure_error)?;
    }
    Ok(svg)
}

/// A tick label on a linear axis: integers without decimals, others with enough digits for the span.
fn format_linear(v: f64, span: f64) -> String {
    if v.abs() < 1e-12 * span.max(1e-300) {
        return "0".into();
    }
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        return format!("{v:.2e}");
    }
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        return format!("{}", v.round());
    }
    let digits = (3.0 - span.log10().floor()).clamp(0.0, 10.0) as usize;
    let text = format!("{v:.digits$}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.') } else { &text };
    text.to_string()
}

/// Draws the axes, the series and the legend on `root`, for any y coordinate type.
#[allow(clippy::too_many_arguments)]
fn render<DB, Y>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    data: &[Vec<Vec<(f64, f64)>>],
    kind: Kind,
    x: (f64, f64),
    y_spec: Y,
    y_labels: usize,
    y_fmt: &dyn Fn(&f64) -> String,
) -> Result<()>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(76)
        .build_cartesian_2d(x.0..x.1, y_spec)
        .map_err(figure_error)?;
    let x_fmt = |v: &f64| format_linear(*v, x.1 - x.0);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 14))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(y_fmt)
        .y_labels(y_labels)
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(figure_error)?;

    for (k, (s, segments)) in series.iter().zip(data).enumerate() {
        let (r, g, b) = PALETTE[k % PALETTE.len()];
        let color = RGBColor(r, g, b);
        let style = color.stroke_width(2);
        let mut labelled = false;
        for run in segments {
            let anno = match kind {
                Kind::Line if run.len() == 1 => chart
                    .draw_series(run.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(figure_error)?,
                Kind::Line => {
                    chart.draw_series(LineSeries::new(run.iter().copied(), style)).map_err(figure_error)?
                }
                Kind::Step => {
                    let mut stairs = Vec::with_capacity(2 * run.len());
                    for (i, &(px, py)) in run.iter().enumerate() {
                        stairs.push((px, py));
                        if let Some(&(nx, _)) = run.get(i + 1) {
                            stairs.push((nx, py));
                        }
                    }
                    chart
                        .draw_series(run.iter().map(|&p| Circle::new(p, 2, color.filled())))
                        .map_err(figure_error)?;
                    chart.draw_series(LineSeries::new(stairs, color.stroke_width(1))).map_err(figure_error)?
                }
            };
            if !labelled {
                labelled = true;
                anno.label(s.name.clone()).legend(move |(lx, ly)| {
                    PathElement::new(vec![(lx, ly), (lx + 22, ly)], color.stroke_width(3))
                });
            }
        }
    }
    if series.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(figure_error)?;
    }
    Ok(())
}
