//! Heat maps with contour lines: a value `z` over a grid of `x` and `y`, written as PNG and
//! SVG.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::ReportError;
use crate::figure::{
    output_paths, text_style, write_png_with, Draw, DrawResult, Ticked, DEFAULT_WIDTH, MAX_SIDE,
    MIN_SIZE,
};
use crate::font;
use crate::ticks::{self, TickFormat};

/// Which contour lines are drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum Contours {
    /// About this many levels at round values between the smallest and largest `z`.
    Auto(usize),
    /// These levels.
    Levels(Vec<f64>),
    /// No contour lines.
    None,
}

impl Default for Contours {
    fn default() -> Self {
        Contours::Auto(8)
    }
}

/// A heat map of `z` over the grid `x × y`, with contour lines.
///
/// `z[j * x.len() + i]` is the value at `(x[i], y[j])`. `x` and `y` may come in any order
/// (they are sorted) but must not repeat a value. Each grid point is drawn as a cell reaching
/// half-way to its neighbours; cells whose `z` is not finite are drawn light grey ("no
/// data"), and contour lines avoid them. Colours follow the perceptually uniform,
/// colour-blind-safe viridis map from the smallest to the largest `z`, shown in a colour bar
/// on the right that also marks the contour levels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeatMap {
    /// Title above the map (may be empty).
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Label of the colour bar (the quantity `z`, with unit).
    pub z_label: String,
    /// Grid values along x.
    pub x: Vec<f64>,
    /// Grid values along y.
    pub y: Vec<f64>,
    /// Values, `x.len() * y.len()` of them, x fastest.
    pub z: Vec<f64>,
    /// Contour levels.
    pub contours: Contours,
    /// Logarithmic x axis (all x must be positive).
    pub log_x: bool,
    /// Logarithmic y axis (all y must be positive).
    pub log_y: bool,
    /// Marked points `(x, y, label)`, e.g. an optimum.
    pub markers: Vec<(f64, f64, String)>,
    /// Image width in pixels; 0 means 1600.
    pub width: u32,
    /// Image height in pixels; 0 means 1100.
    pub height: u32,
}

impl HeatMap {
    /// A heat map of `z` over `x × y` with default contours.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        z_label: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        z: Vec<f64>,
    ) -> Self {
        HeatMap {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            z_label: z_label.into(),
            x,
            y,
            z,
            ..Default::default()
        }
    }

    /// The same map with other contour levels.
    pub fn with_contours(mut self, c: Contours) -> Self {
        self.contours = c;
        self
    }

    /// Adds a marked point.
    pub fn with_marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.markers.push((x, y, label.into()));
        self
    }

    fn size(&self) -> (u32, u32) {
        let w = if self.width == 0 {
            DEFAULT_WIDTH
        } else {
            self.width
        };
        let h = if self.height == 0 { 1100 } else { self.height };
        (w.clamp(MIN_SIZE.0, MAX_SIDE), h.clamp(MIN_SIZE.1, MAX_SIDE))
    }
}

/// The viridis colour map at `t` in [0, 1] (interpolated between 9 anchors of matplotlib's
/// table).
pub fn viridis(t: f64) -> (u8, u8, u8) {
    const A: [(f64, f64, f64); 9] = [
        (68.0, 1.0, 84.0),
        (71.0, 44.0, 122.0),
        (59.0, 81.0, 139.0),
        (44.0, 113.0, 142.0),
        (33.0, 144.0, 141.0),
        (39.0, 173.0, 129.0),
        (92.0, 200.0, 99.0),
        (170.0, 220.0, 50.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * (A.len() - 1) as f64;
    let i = (f.floor() as usize).min(A.len() - 2);
    let w = f - i as f64;
    let mix = |a: f64, b: f64| (a + w * (b - a)).round().clamp(0.0, 255.0) as u8;
    (
        mix(A[i].0, A[i + 1].0),
        mix(A[i].1, A[i + 1].1),
        mix(A[i].2, A[i + 1].2),
    )
}

/// One straight piece of a contour line, in data coordinates (after the log transform).
pub type Segment = ((f64, f64), (f64, f64));

/// Marching squares: the pieces of the contour `level` of `z` over the grid `gx × gy`
/// (`z[j * gx.len() + i]`). Squares with a non-finite corner are skipped; saddles are
/// resolved by the mean of the four corners.
pub fn contour_segments(gx: &[f64], gy: &[f64], z: &[f64], level: f64) -> Vec<Segment> {
    let nx = gx.len();
    let mut out = Vec::new();
    if nx < 2 || gy.len() < 2 || z.len() != nx * gy.len() {
        return out;
    }
    let at = |i: usize, j: usize| z[j * nx + i];
    for j in 0..gy.len() - 1 {
        for i in 0..nx - 1 {
            // corners counter-clockwise from bottom left
            let c = [
                (gx[i], gy[j], at(i, j)),
                (gx[i + 1], gy[j], at(i + 1, j)),
                (gx[i + 1], gy[j + 1], at(i + 1, j + 1)),
                (gx[i], gy[j + 1], at(i, j + 1)),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let above: Vec<bool> = c.iter().map(|p| p.2 >= level).collect();
            // crossing point on edge k (between corner k and k+1)
            let cross = |k: usize| {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                let t = if (b.2 - a.2).abs() > 0.0 {
                    ((level - a.2) / (b.2 - a.2)).clamp(0.0, 1.0)
                } else {
                    0.5
                };
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            };
            let edges: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            match edges.len() {
                2 => out.push((cross(edges[0]), cross(edges[1]))),
                4 => {
                    let mean = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    // corners 0 and 2 are on the same side; join around the ones that
                    // differ from the centre
                    if (mean >= level) == above[0] {
                        out.push((cross(0), cross(1)));
                        out.push((cross(2), cross(3)));
                    } else {
                        out.push((cross(3), cross(0)));
                        out.push((cross(1), cross(2)));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The contour levels for `z` in `[lo, hi]`.
fn levels(c: &Contours, lo: f64, hi: f64) -> Vec<f64> {
    match c {
        Contours::None => Vec::new(),
        Contours::Levels(v) => v.iter().copied().filter(|x| x.is_finite()).collect(),
        Contours::Auto(n) => {
            if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || *n == 0 {
                return Vec::new();
            }
            let (t, _) = ticks::linear_ticks(lo, hi, (*n).max(2));
            t.into_iter().filter(|&v| v > lo && v < hi).collect()
        }
    }
}

/// Sorted grid values with the permutation that sorts them; `None` if a value repeats or is
/// not finite (or not positive on a log axis).
fn sorted_axis(v: &[f64], log: bool) -> Option<(Vec<f64>, Vec<usize>)> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    if v.iter().any(|x| !x.is_finite() || (log && *x <= 0.0)) {
        return None;
    }
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let s: Vec<f64> = idx
        .iter()
        .map(|&i| if log { v[i].log10() } else { v[i] })
        .collect();
    if s.windows(2).any(|w| w[0] >= w[1]) {
        return None;
    }
    Some((s, idx))
}

/// Cell edges around sorted grid values: half-way between neighbours, and as far again
/// beyond the ends.
fn edges(g: &[f64]) -> Vec<f64> {
    if g.len() == 1 {
        let d = if g[0] == 0.0 { 0.5 } else { 0.05 * g[0].abs() };
        return vec![g[0] - d, g[0] + d];
    }
    let mut e = Vec::with_capacity(g.len() + 1);
    e.push(g[0] - 0.5 * (g[1] - g[0]));
    for w in g.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = g.len();
    e.push(g[n - 1] + 0.5 * (g[n - 1] - g[n - 2]));
    e
}

/// Everything needed to draw, in drawing coordinates (log10 on a log axis).
struct Prepared<'a> {
    hm: &'a HeatMap,
    gx: Vec<f64>,
    gy: Vec<f64>,
    z: Vec<f64>,
    zlo: f64,
    zhi: f64,
    levels: Vec<f64>,
}

fn prepare(hm: &HeatMap) -> Result<Prepared<'_>, ReportError> {
    let (nx, ny) = (hm.x.len(), hm.y.len());
    if hm.z.len() != nx * ny {
        return Err(ReportError::LengthMismatch {
            column: format!("z of heat map \"{}\" (x.len() * y.len())", hm.title),
            expected: nx * ny,
            found: hm.z.len(),
        });
    }
    let what = || format!("heat map \"{}\"", hm.title);
    let bad_axis = |name: &str| ReportError::Plot {
        path: PathBuf::from(&hm.title),
        message: format!(
            "the {name} values of {} repeat or are not finite{}",
            what(),
            if (name == "x" && hm.log_x) || (name == "y" && hm.log_y) {
                " (or not positive on a log axis)"
            } else {
                ""
            }
        ),
    };
    if nx == 0 || ny == 0 {
        return Err(ReportError::EmptyData { what: what() });
    }
    let (gx, px) = sorted_axis(&hm.x, hm.log_x).ok_or_else(|| bad_axis("x"))?;
    let (gy, py) = sorted_axis(&hm.y, hm.log_y).ok_or_else(|| bad_axis("y"))?;
    let mut z = vec![f64::NAN; nx * ny];
    for (jj, &j) in py.iter().enumerate() {
        for (ii, &i) in px.iter().enumerate() {
            z[jj * nx + ii] = hm.z[j * nx + i];
        }
    }
    let Some((zlo, zhi)) = ticks::finite_min_max(z.iter().copied()) else {
        return Err(ReportError::EmptyData { what: what() });
    };
    // a spread within round-off of the values (a sweep's η_KE constant to 8e-9 of itself, its
    // solver noise) is drawn as the constant it is, one colour and no contours, as the line
    // plots draw it flat (ticks::MIN_REL_SPAN): its full colour range made a structure of noise,
    // with contour labels and colour-bar ticks of ten digits
    let (zlo, zhi) = if zhi - zlo <= ticks::MIN_REL_SPAN * zlo.abs().max(zhi.abs()) {
        let centre = 0.5 * zlo + 0.5 * zhi;
        (centre, centre)
    } else {
        (zlo, zhi)
    };
    let levels = levels(&hm.contours, zlo, zhi);
    Ok(Prepared {
        hm,
        gx,
        gy,
        z,
        zlo,
        zhi,
        levels,
    })
}

/// Draws `hm` and writes `stem.png` and `stem.svg` (see [`crate::write_figure`] for the file
/// names). Returns the two paths, PNG first. Errors: [`ReportError::LengthMismatch`] if
/// `z.len() != x.len() * y.len()`, [`ReportError::EmptyData`] if no `z` is finite,
/// [`ReportError::Plot`] if a grid value repeats or is not finite.
pub fn write_heatmap(hm: &HeatMap, stem: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let (png, svg) = output_paths(stem);
    font::ensure_registered().map_err(|message| ReportError::Plot {
        path: png.clone(),
        message,
    })?;
    let p = prepare(hm)?;
    crate::create_parent(&png)?;
    let size = hm.size();
    write_png_with(&png, size, &p).map_err(|message| ReportError::Plot {
        path: png.clone(),
        message,
    })?;
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        render(&root, &p)
            .and_then(|()| root.present())
            .map_err(|e| ReportError::Plot {
                path: svg.clone(),
                message: e.to_string(),
            })?;
    }
    crate::name_svg_font(&svg)?;
    Ok(vec![png, svg])
}

impl Draw for Prepared<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        render(root, self)
    }
}

/// Ticks and their format for an axis over `[lo, hi]` in drawing coordinates.
fn axis_ticks(lo: f64, hi: f64, log: bool, n: usize) -> (Vec<f64>, TickFormat) {
    if log {
        let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
        let t = ticks::log_ticks(a, b, n);
        let fmt = TickFormat::log(&t);
        (t.into_iter().map(f64::log10).collect(), fmt)
    } else {
        let (t, step) = ticks::linear_ticks(lo, hi, n);
        (t, TickFormat::linear(lo, hi, step))
    }
}

/// The title's font size \[px\]: `full` where its width at that size, `width`, fits in
/// `room`, else shrunk in proportion to fit, but to no less than two thirds of `full` (beyond
/// that the title goes onto two lines, [`split_near_middle`]).
fn title_size(full: f64, width: f64, room: f64) -> f64 {
    (full * room / width.max(1.0)).clamp(full * 2.0 / 3.0, full)
}

/// `title` as two lines, broken at the space nearest its middle (one line if it has none).
fn split_near_middle(title: &str) -> Vec<&str> {
    let mid = title.len() / 2;
    match title
        .char_indices()
        .filter(|&(_, c)| c == ' ')
        .min_by_key(|&(i, _)| i.abs_diff(mid))
    {
        Some((i, _)) => vec![&title[..i], &title[i + 1..]],
        None => vec![title],
    }
}

fn render<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &Prepared<'_>) -> DrawResult<DB> {
    let hm = p.hm;
    let (w, h) = root.dim_in_pixel();
    let s = f64::from(w) / 1600.0;
    let px = |v: f64| (v * s).round().max(1.0);
    root.fill(&WHITE)?;
    let body = if hm.title.trim().is_empty() {
        root.clone()
    } else {
        // A title wider than the figure (a long scenario name and a count of missing cells)
        // was cut off at both edges: it shrinks to fit, down to two thirds of its size, and
        // beyond that goes onto two lines, broken at the space nearest its middle.
        let room = 0.96 * f64::from(w);
        let full = 32.0 * s;
        let (tw, _) = root.estimate_text_size(&hm.title, &text_style(full))?;
        let size = title_size(full, f64::from(tw), room);
        let style = text_style(size);
        let lines: Vec<&str> = if f64::from(root.estimate_text_size(&hm.title, &style)?.0) > room {
            split_near_middle(&hm.title)
        } else {
            vec![hm.title.as_str()]
        };
        let (_, th) = root.estimate_text_size(&hm.title, &style)?;
        let line_h = f64::from(th) * 1.2;
        let band = (line_h * lines.len() as f64 + 36.0 * s).round() as u32;
        let (top, rest) = root.split_vertically(band.min(h / 3));
        let centred = style.pos(Pos::new(HPos::Center, VPos::Center));
        let first = f64::from(band) / 2.0 - line_h * (lines.len() as f64 - 1.0) / 2.0;
        for (k, line) in lines.iter().enumerate() {
            let y = (first + line_h * k as f64).round() as i32;
            top.draw_text(line, &centred, ((w / 2) as i32, y))?;
        }
        rest
    };
    let (bw, _) = body.dim_in_pixel();
    let bar_w = px(260.0) as u32;
    let (main, bar) = body.split_horizontally(bw.saturating_sub(bar_w).max(bw / 2));

    let tick_style = text_style(22.0 * s);
    let label_style = text_style(26.0 * s);
    let ex = edges(&p.gx);
    let ey = edges(&p.gy);
    let (xlo, xhi) = (ex[0], ex[ex.len() - 1]);
    let (ylo, yhi) = (ey[0], ey[ey.len() - 1]);
    let (xt, xf) = axis_ticks(xlo, xhi, hm.log_x, 8);
    let (yt, yf) = axis_ticks(ylo, yhi, hm.log_y, 8);
    let mut widest = 0u32;
    for &v in &yt {
        widest = widest.max(
            main.estimate_text_size(&yf.format(tick_value(v, hm.log_y)), &tick_style)?
                .0,
        );
    }
    let (_, tick_h) = main.estimate_text_size("0.9", &tick_style)?;
    let (_, desc_h) = main.estimate_text_size("Ag", &label_style)?;
    let tick_mark = px(8.0);
    let x_area = 2.0 * tick_mark + f64::from(tick_h) + f64::from(desc_h) + px(30.0);
    let y_area = 2.0 * tick_mark + f64::from(widest) + f64::from(desc_h) + px(30.0);
    let mut builder = ChartBuilder::on(&main);
    builder
        .margin_left(px(12.0) as i32)
        .margin_right(px(24.0) as i32)
        .margin_top(px(14.0) as i32)
        .margin_bottom(px(18.0) as i32)
        .x_label_area_size(x_area as i32)
        .y_label_area_size(y_area as i32);
    let mut chart = builder.build_cartesian_2d(
        Ticked::new(
            plotters::coord::types::RangedCoordf64::from(xlo..xhi),
            xt.clone(),
        ),
        Ticked::new(
            plotters::coord::types::RangedCoordf64::from(ylo..yhi),
            yt.clone(),
        ),
    )?;
    let axis_style = ShapeStyle {
        color: BLACK.to_rgba(),
        filled: false,
        stroke_width: px(1.5) as u32,
    };
    let (log_x, log_y) = (hm.log_x, hm.log_y);
    let xfmt = move |v: &f64| xf.format(tick_value(*v, log_x));
    let yfmt = move |v: &f64| yf.format(tick_value(*v, log_y));
    // cells
    let nx = p.gx.len();
    let span = p.zhi - p.zlo;
    let no_data = RGBColor(215, 215, 215);
    chart.draw_series((0..p.gy.len()).flat_map(|j| {
        let ex = &ex;
        let ey = &ey;
        (0..nx).map(move |i| {
            let z = p.z[j * nx + i];
            let color = if z.is_finite() {
                let t = if span > 0.0 { (z - p.zlo) / span } else { 0.5 };
                let (r, g, b) = viridis(t);
                RGBColor(r, g, b)
            } else {
                no_data
            };
            Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], color.filled())
        })
    }))?;
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(xt.len())
            .y_labels(yt.len())
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .label_style(tick_style.clone())
            .axis_desc_style(label_style.clone())
            .disable_mesh()
            .axis_style(axis_style)
            .set_all_tick_mark_size(tick_mark as i32);
        if !hm.x_label.is_empty() {
            mesh.x_desc(ticks::typeset_label(&hm.x_label));
        }
        if !hm.y_label.is_empty() {
            mesh.y_desc(ticks::typeset_label(&hm.y_label));
        }
        mesh.draw()?;
    }
    chart.draw_series(std::iter::once(Rectangle::new(
        [(xlo, ylo), (xhi, yhi)],
        axis_style,
    )))?;
    // contours, with a label on one piece of each
    let line = ShapeStyle {
        color: BLACK.mix(0.85),
        filled: false,
        stroke_width: px(2.0) as u32,
    };
    let (_, zstep) = ticks::linear_ticks(p.zlo, p.zhi, 8);
    let zfmt = TickFormat::linear(p.zlo, p.zhi, level_step(&p.levels).unwrap_or(zstep));
    let label = text_style(19.0 * s).pos(Pos::new(HPos::Center, VPos::Center));
    for &level in &p.levels {
        let segs = contour_segments(&p.gx, &p.gy, &p.z, level);
        if segs.is_empty() {
            continue;
        }
        chart.draw_series(
            segs.iter()
                .map(|&(a, b)| PathElement::new(vec![a, b], line)),
        )?;
        let (a, b) = segs[segs.len() / 2];
        let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        let text = zfmt.format(level);
        let (tw, th) = main.estimate_text_size(&text, &label)?;
        let (hw, hh) = (
            tw as i32 / 2 + px(4.0) as i32,
            th as i32 / 2 + px(2.0) as i32,
        );
        let tag = EmptyElement::at(mid)
            + Rectangle::new([(-hw, -hh), (hw, hh)], WHITE.mix(0.8).filled())
            + Text::new(text, (0, 0), label.clone());
        chart.draw_series(std::iter::once(tag))?;
    }
    // markers
    let r = px(9.0) as i32;
    let ring = ShapeStyle {
        color: BLACK.to_rgba(),
        filled: false,
        stroke_width: px(3.0) as u32,
    };
    let mark_style = text_style(22.0 * s).pos(Pos::new(HPos::Left, VPos::Center));
    for (x, y, text) in &hm.markers {
        let x = if hm.log_x { x.log10() } else { *x };
        let y = if hm.log_y { y.log10() } else { *y };
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let m = EmptyElement::at((x, y))
            + Circle::new((0, 0), r, WHITE.filled())
            + Circle::new((0, 0), r, ring)
            + Text::new(text.clone(), (2 * r, 0), mark_style.clone());
        chart.draw_series(std::iter::once(m))?;
    }
    draw_colour_bar(&bar, p, s)
}

/// The value shown for a tick in drawing coordinates.
fn tick_value(v: f64, log: bool) -> f64 {
    if log {
        10f64.powf(v)
    } else {
        v
    }
}

/// The spacing of evenly spaced levels, if they are.
fn level_step(levels: &[f64]) -> Option<f64> {
    (levels.len() >= 2)
        .then(|| levels[1] - levels[0])
        .filter(|d| *d > 0.0)
}

/// The step whose decimals the colour bar's numbers show: its ticks' `step`, or the contour
/// levels' spacing where that is finer, so that the bar and the contour labels write a value
/// alike.
fn bar_label_step(step: f64, levels: &[f64]) -> f64 {
    level_step(levels).map_or(step, |d| d.min(step))
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared<'_>,
    s: f64,
) -> DrawResult<DB> {
    let px = |v: f64| (v * s).round().max(1.0);
    let tick_style = text_style(22.0 * s);
    let label_style = text_style(26.0 * s);
    let (zlo, zhi) = if p.zhi > p.zlo {
        (p.zlo, p.zhi)
    } else {
        ticks::linear_range(p.zlo, p.zhi)
    };
    let (zt, step) = ticks::linear_ticks(zlo, zhi, 8);
    // the bar's numbers carry as many decimals as the contour labels where the levels lie
    // closer than the ticks (levels 0.05 apart are labelled "2.90" on the map, so the bar says
    // "2.90" too, not "2.9")
    let fmt = TickFormat::linear(zlo, zhi, bar_label_step(step, &p.levels));
    let (_, tick_h) = area.estimate_text_size("0.9", &tick_style)?;
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_left(px(10.0) as i32)
        .margin_right(px(10.0) as i32)
        .margin_top(px(14.0) as i32)
        .margin_bottom((px(18.0) + 2.0 * px(8.0) + f64::from(tick_h) + px(56.0)) as i32)
        .right_y_label_area_size(px(130.0) as i32);
    let mut chart = builder.build_cartesian_2d(
        0.0..1.0,
        Ticked::new(
            plotters::coord::types::RangedCoordf64::from(zlo..zhi),
            zt.clone(),
        ),
    )?;
    let n = 128;
    chart.draw_series((0..n).map(|k| {
        let a = zlo + (zhi - zlo) * k as f64 / n as f64;
        let b = zlo + (zhi - zlo) * (k + 1) as f64 / n as f64;
        let t = if p.zhi > p.zlo {
            (0.5 * (a + b) - p.zlo) / (p.zhi - p.zlo)
        } else {
            0.5
        };
        let (r, g, bl) = viridis(t);
        Rectangle::new([(0.0, a), (1.0, b)], RGBColor(r, g, bl).filled())
    }))?;
    let f = move |v: &f64| fmt.format(*v);
    {
        let mut mesh = chart.configure_mesh();
        mesh.disable_x_axis()
            .disable_mesh()
            .y_labels(zt.len())
            .y_label_formatter(&f)
            .label_style(tick_style)
            .axis_desc_style(label_style)
            .axis_style(ShapeStyle {
                color: BLACK.to_rgba(),
                filled: false,
                stroke_width: px(1.5) as u32,
            })
            .set_all_tick_mark_size(px(8.0) as i32);
        if !p.hm.z_label.is_empty() {
            mesh.y_desc(ticks::typeset_label(&p.hm.z_label));
        }
        mesh.draw()?;
    }
    let line = ShapeStyle {
        color: BLACK.to_rgba(),
        filled: false,
        stroke_width: px(2.0) as u32,
    };
    chart.draw_series(
        p.levels
            .iter()
            .filter(|l| **l >= zlo && **l <= zhi)
            .map(|&l| PathElement::new(vec![(0.0, l), (1.0, l)], line)),
    )?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, zlo), (1.0, zhi)],
        line,
    )))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A title too long for the figure at its size is drawn smaller, down to two thirds of its
    /// size, then on two lines broken near the middle (it was cut off at both edges); the
    /// figure is still written.
    #[test]
    fn a_long_title_shrinks_then_breaks_and_is_written() {
        assert_eq!(title_size(32.0, 1000.0, 1536.0), 32.0);
        assert!((title_size(32.0, 1920.0, 1536.0) - 25.6).abs() < 1e-12);
        assert!((title_size(32.0, 5000.0, 1536.0) - 32.0 * 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(split_near_middle("aa bb cc dd"), ["aa bb", "cc dd"]);
        assert_eq!(split_near_middle("one"), ["one"]);
        let dir = std::env::temp_dir().join(format!("fp-heatmap-title-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for words in [12, 40] {
            let title = vec!["sweep"; words].join(" ");
            let hm = HeatMap::new(
                title,
                "x",
                "y",
                "z",
                vec![0.0, 1.0],
                vec![0.0, 1.0],
                vec![0.0, 1.0, 1.0, 2.0],
            );
            let files = write_heatmap(&hm, &dir.join(format!("t{words}"))).unwrap();
            assert!(files.iter().all(|f| f.metadata().unwrap().len() > 0));
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(f64::NAN), (68, 1, 84));
    }

    #[test]
    fn the_colour_bar_writes_values_as_the_contour_labels_do() {
        // levels 0.05 apart, ticks 0.1 apart: both "2.90"
        let levels = [2.85, 2.9, 2.95, 3.0];
        let step = bar_label_step(0.1, &levels);
        let bar = TickFormat::linear(2.8, 3.1, step);
        let contour = TickFormat::linear(2.8, 3.1, level_step(&levels).unwrap());
        assert_eq!(bar.format(2.9), "2.90");
        assert_eq!(bar.format(2.9), contour.format(2.9));
        // levels coarser than the ticks leave the ticks' own format
        assert_eq!(bar_label_step(0.1, &[2.8, 3.0]), 0.1);
        assert_eq!(bar_label_step(0.1, &[]), 0.1);
    }

    #[test]
    fn contour_of_a_plane_is_a_straight_line() {
        // z = x + y on a 3x3 grid; the level 1 runs from (0, 1) to (1, 0)
        let g = [0.0, 0.5, 1.0];
        let z: Vec<f64> = (0..3)
            .flat_map(|j| (0..3).map(move |i| g[i] + g[j]))
            .collect();
        let segs = contour_segments(&g, &g, &z, 1.0);
        assert!(!segs.is_empty());
        for (a, b) in &segs {
            assert!((a.0 + a.1 - 1.0).abs() < 1e-12 && (b.0 + b.1 - 1.0).abs() < 1e-12);
        }
        // a NaN corner removes the squares around it
        let mut z2 = z.clone();
        z2[4] = f64::NAN;
        assert!(contour_segments(&g, &g, &z2, 1.0).is_empty());
    }

    #[test]
    fn auto_levels_are_round_and_inside() {
        let l = levels(&Contours::Auto(5), 0.13, 0.21);
        assert!(
            !l.is_empty() && l.iter().all(|&v| v > 0.13 && v < 0.21),
            "{l:?}"
        );
        assert!(levels(&Contours::Auto(5), 1.0, 1.0).is_empty());
        assert!(levels(&Contours::None, 0.0, 1.0).is_empty());
    }

    /// A spread within round-off of the values (a sweep's η_KE, 48.2509229 … 48.2509232 %) is
    /// a constant: one colour and no contours, not noise stretched over the colour map.
    #[test]
    fn a_numerically_constant_map_is_drawn_as_a_constant() {
        let g = [0.0, 1.0];
        let noise = [48.250_922_9, 48.250_923_2, 48.250_923_0, 48.250_923_1];
        let hm = HeatMap::new("", "x", "y", "z", g.to_vec(), g.to_vec(), noise.to_vec());
        let p = prepare(&hm).unwrap();
        assert_eq!(p.zlo, p.zhi);
        assert!(p.levels.is_empty(), "{:?}", p.levels);
        // a real spread keeps its range and contours
        let hm = HeatMap::new(
            "",
            "x",
            "y",
            "z",
            g.to_vec(),
            g.to_vec(),
            vec![1.0, 2.0, 3.0, 4.0],
        );
        let p = prepare(&hm).unwrap();
        assert_eq!((p.zlo, p.zhi), (1.0, 4.0));
        assert!(!p.levels.is_empty());
        let dir = std::env::temp_dir().join(format!("fp-hm-const-{}", std::process::id()));
        let hm = HeatMap::new("", "x", "y", "z", g.to_vec(), g.to_vec(), noise.to_vec());
        let files = write_heatmap(&hm, &dir.join("h")).unwrap();
        assert!(files.iter().all(|f| f.exists()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn edges_are_half_way() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0]), vec![1.9, 2.1]);
    }
}
