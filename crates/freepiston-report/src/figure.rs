//! Figures: panels of x–y series, written as PNG and SVG.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

use crate::error::ReportError;
use crate::font;
use crate::raster::Raster;
use crate::ticks::{self, TickFormat};

/// Width used when [`Figure::width`] is 0.
pub const DEFAULT_WIDTH: u32 = 1600;
/// Height used when [`Figure::height`] is 0 (for up to two rows of panels;
/// more rows get 420 px each).
pub const DEFAULT_HEIGHT: u32 = 1000;
/// Smallest width and height drawn; smaller requests are raised to these.
pub const MIN_SIZE: (u32, u32) = (320, 240);
/// Largest width or height drawn; larger requests are lowered to this.
pub const MAX_SIDE: u32 = 8_192;

/// The PNG is drawn at this many times its size and then averaged down,
/// which anti-aliases lines and markers (plotters' bitmap backend draws them
/// without anti-aliasing).
const SUPERSAMPLE: u32 = 2;
/// Images with more pixels than this are drawn without supersampling.
const SUPERSAMPLE_MAX_PIXELS: u64 = 16_000_000;

/// The Okabe–Ito colour-blind-safe palette, ordered so that the first
/// colours are the most distinct on white (yellow, weak on white, is last).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (204, 121, 167), // reddish purple
    (230, 159, 0),   // orange
    (86, 180, 233),  // sky blue
    (0, 0, 0),       // black
    (240, 228, 66),  // yellow
];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SeriesStyle {
    /// A solid line through the points (broken where a point is not finite).
    #[default]
    Line,
    /// A filled circle at every point, no line.
    Points,
    /// An open circle at every point, no line: a second kind of marker beside [`Self::Points`]
    /// in the same colour (e.g. the points of one curve left off it for two reasons).
    OpenPoints,
    /// An open circle of twice a marker's size around every point, no line: marks chosen
    /// points of another series, which it rings instead of covering (a filled marker on a
    /// sparse line's square hid the square and read as a square itself).
    Rings,
    /// A dashed line (broken where a point is not finite).
    Dashed,
}

impl SeriesStyle {
    /// Markers at the points rather than a line through them.
    pub fn is_markers(self) -> bool {
        matches!(
            self,
            SeriesStyle::Points | SeriesStyle::OpenPoints | SeriesStyle::Rings
        )
    }
}

/// One x–y data series.
///
/// `x` and `y` must have the same length ([`write_figure`] returns
/// [`ReportError::LengthMismatch`] otherwise). Points where `x` or `y` is NaN
/// or infinite (or not positive, on a log axis) are left out; lines are
/// broken there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Legend text; may be empty (a panel with several series then shows
    /// "series N").
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Line, points or dashed line.
    pub style: SeriesStyle,
    /// Colour as an index into [`PALETTE`] (taken modulo its length); `None`: the series'
    /// place in its panel. Series that belong together (measured points and their fit, one
    /// kind of marker in several panels) share one.
    pub color: Option<usize>,
    /// A line style drawn with a filled square at each of its points as well (see
    /// [`Series::with_markers`]); ignored by the marker styles.
    pub marked: bool,
}

impl Series {
    /// A solid-line series.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: SeriesStyle::Line,
            color: None,
            marked: false,
        }
    }

    /// The same line with a filled square at each point, so that its points are markers of
    /// their own beside other marker series (e.g. the points left off a curve). A point with
    /// no valid neighbour to join is drawn as its square alone, and the legend shows the line
    /// in the icon only if some line is drawn.
    pub fn with_markers(mut self) -> Self {
        self.marked = true;
        self
    }

    /// The same series in the palette's colour `index` (see [`Series::color`]).
    pub fn with_color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }

    /// A series drawn as points.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y).with_style(SeriesStyle::Points)
    }

    /// A dashed-line series.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y).with_style(SeriesStyle::Dashed)
    }

    /// The same series with another style.
    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
}

/// One plot: axes, series and horizontal reference lines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Panel title (drawn above the plot; may be empty).
    pub title: String,
    /// x-axis label with unit, e.g. `"time [ms]"` (may be empty).
    pub x_label: String,
    /// y-axis label with unit, e.g. `"pressure [bar]"` (may be empty).
    pub y_label: String,
    /// The data; each series gets the next palette colour.
    pub series: Vec<Series>,
    /// Logarithmic x axis (non-positive x values are left out).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y values are left out).
    pub log_y: bool,
    /// Horizontal reference lines `(y, label)`, e.g. atmospheric pressure,
    /// drawn dashed grey across the panel and listed in the legend when the
    /// label is not empty. They are included in the y range.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines `(x, label)`, e.g. where a case failed, drawn dotted grey
    /// from the bottom to the top of the panel; the legend lists each distinct non-empty label
    /// once. They are included in the x range.
    pub vlines: Vec<(f64, String)>,
    /// A range of x the axis covers even where no point lies, e.g. the same range for every
    /// panel of a figure over one abscissa; `None`: the data's range alone.
    pub x_span: Option<(f64, f64)>,
    /// The x axis counts something (cycles, shots): its ticks fall on whole numbers only, so
    /// that a run of one or two cycles is not labelled 1.2, 1.4, …
    pub integer_x: bool,
}

impl Panel {
    /// A panel with a title and axis labels and no data yet.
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

    /// Adds a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Makes the x axis cover `[lo, hi]` as well as the data (see [`Panel::x_span`]).
    pub fn with_x_span(mut self, lo: f64, hi: f64) -> Self {
        self.x_span = Some((lo, hi));
        self
    }

    /// Puts the x ticks on whole numbers only (see [`Panel::integer_x`]).
    pub fn with_integer_x(mut self) -> Self {
        self.integer_x = true;
        self
    }

    /// Adds a horizontal reference line.
    pub fn with_hline(mut self, y: f64, label: impl Into<String>) -> Self {
        self.hlines.push((y, label.into()));
        self
    }

    /// Adds a vertical reference line (see [`Panel::vlines`]).
    pub fn with_vline(mut self, x: f64, label: impl Into<String>) -> Self {
        self.vlines.push((x, label.into()));
        self
    }
}

/// A figure: an optional title above one or more panels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    /// Figure title (drawn centred at the top; may be empty).
    pub title: String,
    /// The panels, filled into the grid row by row.
    pub panels: Vec<Panel>,
    /// Panels per row: 1 (or 0) stacks them vertically, 2 makes a grid of
    /// two columns, and so on.
    pub columns: usize,
    /// Image width in pixels; 0 means [`DEFAULT_WIDTH`]. Font sizes and line
    /// widths scale with `width / 1600`.
    pub width: u32,
    /// Image height in pixels; 0 means [`DEFAULT_HEIGHT`] (or 420 px per row
    /// for more than two rows).
    pub height: u32,
}

impl Figure {
    /// An empty figure of default size with one column.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            columns: 1,
            ..Self::default()
        }
    }

    /// Adds a panel.
    pub fn with_panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Number of (columns, rows) of the panel grid.
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = self.columns.clamp(1, n);
        (cols, n.div_ceil(cols))
    }

    /// The pixel size actually drawn.
    fn size(&self) -> (u32, u32) {
        let (_, rows) = self.grid();
        let w = if self.width == 0 {
            DEFAULT_WIDTH
        } else {
            self.width
        };
        let h = if self.height == 0 {
            DEFAULT_HEIGHT.max(420 * rows as u32)
        } else {
            self.height
        };
        (w.clamp(MIN_SIZE.0, MAX_SIDE), h.clamp(MIN_SIZE.1, MAX_SIDE))
    }
}

/// Draws `fig` and writes it as `stem.png` and `stem.svg` (a `.png` or
/// `.svg` extension on `stem` is dropped first; missing parent folders are
/// created). Returns the two paths, PNG first.
///
/// Text uses the embedded DejaVu Sans, so no system font is needed. Points
/// that are not finite (or not positive on a log axis) are skipped; a series
/// without any point left is skipped, a panel without data is drawn empty
/// with a "no finite data" note, and if no panel has data nothing is
/// written and [`ReportError::EmptyData`] is returned. Series whose `x` and
/// `y` differ in length give [`ReportError::LengthMismatch`].
pub fn write_figure(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let (png, svg) = output_paths(stem);
    font::ensure_registered().map_err(|message| ReportError::Plot {
        path: png.clone(),
        message,
    })?;
    let what = || {
        if fig.title.is_empty() {
            format!("figure {}", stem.display())
        } else {
            format!("figure \"{}\"", fig.title)
        }
    };
    let prepared = fig
        .panels
        .iter()
        .map(prepare_panel)
        .collect::<Result<Vec<_>, _>>()?;
    if !prepared.iter().any(|p| p.has_data) {
        return Err(ReportError::EmptyData { what: what() });
    }
    crate::create_parent(&png)?;
    let size = fig.size();
    let plot_err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: String| ReportError::Plot { path, message: e }
    };
    write_png(&png, size, fig, &prepared).map_err(plot_err(&png))?;
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        render(&root, fig, &prepared)
            .and_then(|()| root.present())
            .map_err(|e| e.to_string())
            .map_err(plot_err(&svg))?;
    }
    crate::name_svg_font(&svg)?;
    Ok(vec![png, svg])
}

/// Draws the figure into an RGB buffer (supersampled if not too large),
/// averages it down to `size` and encodes it as PNG.
fn write_png(
    path: &Path,
    (w, h): (u32, u32),
    fig: &Figure,
    prepared: &[PreparedPanel<'_>],
) -> Result<(), String> {
    let k = if u64::from(w) * u64::from(h) <= SUPERSAMPLE_MAX_PIXELS {
        SUPERSAMPLE
    } else {
        1
    };
    let (bw, bh) = (w * k, h * k);
    let mut big = vec![255u8; bw as usize * bh as usize * 3];
    {
        let root = Raster(BitMapBackend::with_buffer(&mut big, (bw, bh))).into_drawing_area();
        render(&root, fig, prepared)
            .and_then(|()| root.present())
            .map_err(|e| e.to_string())?;
    }
    let small = downsample(&big, (bw, bh), k);
    let mut backend = BitMapBackend::new(path, (w, h));
    backend
        .blit_bitmap((0, 0), (w, h), &small)
        .map_err(|e| e.to_string())?;
    backend.present().map_err(|e| e.to_string())
}

/// Something that draws itself on any plotters backend (used by [`write_png_with`]).
pub(crate) trait Draw {
    /// Draws onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Like [`write_png`], for anything that implements [`Draw`]: draws supersampled, averages
/// down and encodes as PNG.
pub(crate) fn write_png_with<T: Draw>(
    path: &Path,
    (w, h): (u32, u32),
    what: &T,
) -> Result<(), String> {
    let k = if u64::from(w) * u64::from(h) <= SUPERSAMPLE_MAX_PIXELS {
        SUPERSAMPLE
    } else {
        1
    };
    let (bw, bh) = (w * k, h * k);
    let mut big = vec![255u8; bw as usize * bh as usize * 3];
    {
        let root = Raster(BitMapBackend::with_buffer(&mut big, (bw, bh))).into_drawing_area();
        what.draw(&root)
            .and_then(|()| root.present())
            .map_err(|e| e.to_string())?;
    }
    let small = downsample(&big, (bw, bh), k);
    let mut backend = BitMapBackend::new(path, (w, h));
    backend
        .blit_bitmap((0, 0), (w, h), &small)
        .map_err(|e| e.to_string())?;
    backend.present().map_err(|e| e.to_string())
}

/// Averages `k`×`k` blocks of an RGB image of size `(bw, bh)`, rounding to nearest.
///
/// Row by row: each output row's `k` source rows are summed into one `u32` row per channel,
/// then each output pixel sums `k` neighbouring entries of it. Contiguous slices throughout, so
/// the compiler drops the bounds checks and vectorises the row sums (an image of the supersampled
/// size is several million bytes, and a pixel-by-pixel loop cost more than a run of the engine).
fn downsample(src: &[u8], (bw, bh): (u32, u32), k: u32) -> Vec<u8> {
    if k == 1 {
        return src.to_vec();
    }
    let (w, h, k, bw) = (
        (bw / k) as usize,
        (bh / k) as usize,
        k as usize,
        bw as usize,
    );
    let n = (k * k) as u32;
    let mut out = vec![0u8; w * h * 3];
    let mut sums = vec![0u32; w * k * 3];
    for (y, out_row) in out.chunks_exact_mut(w * 3).enumerate() {
        sums.fill(0);
        for dy in 0..k {
            let start = (y * k + dy) * bw * 3;
            let row = &src[start..start + w * k * 3];
            for (s, &v) in sums.iter_mut().zip(row) {
                *s += u32::from(v);
            }
        }
        for (px, block) in out_row.chunks_exact_mut(3).zip(sums.chunks_exact(k * 3)) {
            let mut acc = [0u32; 3];
            for p in block.chunks_exact(3) {
                acc[0] += p[0];
                acc[1] += p[1];
                acc[2] += p[2];
            }
            for (o, a) in px.iter_mut().zip(acc) {
                *o = ((a + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// `stem.png` and `stem.svg`; an existing `.png`/`.svg` extension is
/// replaced, any other one (`run.1`) is kept.
pub(crate) fn output_paths(stem: &Path) -> (PathBuf, PathBuf) {
    let base = match stem.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg") => {
            stem.with_extension("")
        }
        _ => stem.to_path_buf(),
    };
    let with = |ext: &str| {
        let mut s: OsString = base.clone().into_os_string();
        s.push(ext);
        PathBuf::from(s)
    };
    (with(".png"), with(".svg"))
}

/// One axis as drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    /// Ticks on whole numbers only (a linear axis that counts).
    integer: bool,
}

impl Axis {
    fn from_data(minmax: Option<(f64, f64)>, log: bool) -> Self {
        let (lo, hi) = match (minmax, log) {
            (Some((a, b)), false) => ticks::linear_range(a, b),
            (Some((a, b)), true) => ticks::log_range(a, b),
            (None, false) => (0.0, 1.0),
            (None, true) => (1.0, 10.0),
        };
        Self {
            lo,
            hi,
            log,
            integer: false,
        }
    }

    fn mid(&self) -> f64 {
        if self.log {
            (self.lo * self.hi).sqrt()
        } else {
            0.5 * self.lo + 0.5 * self.hi
        }
    }

    /// At most `max_points` ticks and the format of their labels.
    fn ticks(&self, max_points: usize) -> (Vec<f64>, TickFormat) {
        if self.log {
            let t = ticks::log_ticks(self.lo, self.hi, max_points);
            let fmt = TickFormat::log(&t);
            (t, fmt)
        } else {
            let (t, step) = ticks::linear_ticks(self.lo, self.hi, max_points);
            if self.integer && step < 1.0 {
                // a step below one would label fractions of a count: every whole number
                // in the range instead (an axis that needs a finer step holds few of them)
                let t: Vec<f64> = (self.lo.ceil() as i64..=self.hi.floor() as i64)
                    .map(|i| i as f64)
                    .collect();
                return (t, TickFormat::linear(self.lo, self.hi, 1.0));
            }
            (t, TickFormat::linear(self.lo, self.hi, step))
        }
    }
}

/// A series reduced to what is drawn.
/// How a solid line is drawn among the panel's other solid lines, so that they can be told
/// apart in greyscale as well as by colour (a journal's printed figure): the first solid, the
/// second dotted, the third in long dashes, then again (a panel's explicitly dashed series keep
/// their shorter dashes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum LinePattern {
    #[default]
    Solid,
    Dotted,
    LongDash,
}

/// A solid line with at most this many points, and at least three, is drawn with a square at
/// each (the computed points of a speed study or a small sweep, told from the straight lines
/// between them).
const SPARSE_POINTS: usize = 12;

struct PreparedSeries {
    label: Option<String>,
    style: SeriesStyle,
    /// A square at each point as well as the line ([`Series::marked`], or a sparse line).
    marked: bool,
    /// The dash pattern of a solid line among others of its panel ([`LinePattern`]).
    pattern: LinePattern,
    color: RGBColor,
    /// Runs of consecutive valid points.
    segments: Vec<Vec<(f64, f64)>>,
}

/// A panel reduced to what is drawn.
struct PreparedPanel<'a> {
    panel: &'a Panel,
    series: Vec<PreparedSeries>,
    hlines: Vec<(f64, &'a str)>,
    vlines: Vec<(f64, &'a str)>,
    x: Axis,
    y: Axis,
    has_data: bool,
}

fn prepare_panel(panel: &Panel) -> Result<PreparedPanel<'_>, ReportError> {
    let valid = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!panel.log_x || x > 0.0) && (!panel.log_y || y > 0.0)
    };
    let mut series = Vec::new();
    for (i, s) in panel.series.iter().enumerate() {
        if s.x.len() != s.y.len() {
            return Err(ReportError::LengthMismatch {
                column: format!("y of series \"{}\" in panel \"{}\"", s.label, panel.title),
                expected: s.x.len(),
                found: s.y.len(),
            });
        }
        let mut segments: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut current = Vec::new();
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if valid(x, y) {
                current.push((x, y));
            } else if !s.style.is_markers() && !current.is_empty() {
                segments.push(std::mem::take(&mut current));
            }
        }
        if !current.is_empty() {
            segments.push(current);
        }
        if segments.is_empty() {
            continue;
        }
        let (r, g, b) = PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
        let n_points: usize = segments.iter().map(Vec::len).sum();
        let sparse = s.style == SeriesStyle::Line && (3..=SPARSE_POINTS).contains(&n_points);
        series.push(PreparedSeries {
            label: (!s.label.trim().is_empty()).then(|| s.label.clone()),
            style: s.style,
            marked: (s.marked || sparse) && !s.style.is_markers(),
            pattern: LinePattern::Solid,
            color: RGBColor(r, g, b),
            segments,
        });
    }
    // the solid lines' patterns, when there are several
    let solid = |s: &PreparedSeries| {
        s.style == SeriesStyle::Line && s.segments.iter().any(|seg| seg.len() > 1)
    };
    if series.iter().filter(|s| solid(s)).count() > 1 {
        const CYCLE: [LinePattern; 3] = [
            LinePattern::Solid,
            LinePattern::Dotted,
            LinePattern::LongDash,
        ];
        for (k, s) in series.iter_mut().filter(|s| solid(s)).enumerate() {
            s.pattern = CYCLE[k % CYCLE.len()];
        }
    }
    let has_data = !series.is_empty();
    if series.len() > 1 {
        for (n, s) in series.iter_mut().enumerate() {
            if s.label.is_none() {
                s.label = Some(format!("series {}", n + 1));
            }
        }
    }
    let hlines: Vec<(f64, &str)> = panel
        .hlines
        .iter()
        .filter(|(y, _)| y.is_finite() && (!panel.log_y || *y > 0.0))
        .map(|(y, l)| (*y, l.as_str()))
        .collect();
    let vlines: Vec<(f64, &str)> = panel
        .vlines
        .iter()
        .filter(|(x, _)| x.is_finite() && (!panel.log_x || *x > 0.0))
        .map(|(x, l)| (*x, l.as_str()))
        .collect();
    let points = || series.iter().flat_map(|s| s.segments.iter().flatten());
    let span = panel
        .x_span
        .into_iter()
        .flat_map(|(a, b)| [a, b])
        .filter(|x| !panel.log_x || *x > 0.0);
    let mut x = Axis::from_data(
        ticks::finite_min_max(
            points()
                .map(|p| p.0)
                .chain(span)
                .chain(vlines.iter().map(|v| v.0)),
        ),
        panel.log_x,
    );
    x.integer = panel.integer_x && !panel.log_x;
    let y = Axis::from_data(
        ticks::finite_min_max(points().map(|p| p.1).chain(hlines.iter().map(|h| h.0))),
        panel.log_y,
    );
    Ok(PreparedPanel {
        panel,
        series,
        hlines,
        vlines,
        x,
        y,
        has_data,
    })
}

/// plotters' font "size" is about 1.2 em (the SVG backend writes
/// `font-size = size / 1.24`; the bitmap backend scales the font so that
/// ascent + descent, 1.16 em for DejaVu Sans, equals the size).
const PLOTTERS_SIZE_PER_EM: f64 = 1.2;

/// The text style of the embedded font with an em size of `px` pixels.
pub(crate) fn text_style(px: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::Name(font::FAMILY),
        (px * PLOTTERS_SIZE_PER_EM).max(6.0),
        FontStyle::Normal,
    ))
    .color(&BLACK)
}

pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws the whole figure.
fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    panels: &[PreparedPanel<'_>],
) -> DrawResult<DB> {
    let (w, h) = root.dim_in_pixel();
    let s = f64::from(w) / 1600.0;
    root.fill(&WHITE)?;
    let body = if fig.title.trim().is_empty() {
        root.clone()
    } else {
        let style = text_style(32.0 * s);
        let (_, th) = root.estimate_text_size(&fig.title, &style)?;
        let band = (f64::from(th) + 36.0 * s).round() as u32;
        let (top, rest) = root.split_vertically(band.min(h / 3));
        let centred = style.pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&fig.title, &centred, ((w / 2) as i32, (band / 2) as i32))?;
        rest
    };
    let (cols, rows) = fig.grid();
    let areas = body.split_evenly((rows, cols));
    // The panels of one column share the width of their y-label area and of a legend strip
    // right of the plot, so that their plots line up over a common abscissa (a frequency's
    // "300" and a pressure's "11000" otherwise shift one plot against the other, and so would
    // one panel's legend strip): measuring passes find each column's widths, a last pass draws.
    // (A column's strip makes its plots narrower, which can move another panel's legend into
    // the strip or change its ticks: measure again until the widths stop growing; they only
    // grow, so this ends, and in practice after the second pass.)
    let cols = cols.max(1);
    let mut widths = vec![PanelWidths::default(); cols];
    for _ in 0..4 {
        let mut next = widths.clone();
        for (i, (panel, area)) in panels.iter().zip(&areas).enumerate() {
            let c = i % cols;
            let w = draw_panel(area, panel, s, widths[c], false)?;
            next[c].y_area = next[c].y_area.max(w.y_area);
            next[c].strip = next[c].strip.max(w.strip);
        }
        if next == widths {
            break;
        }
        widths = next;
    }
    for (i, (panel, area)) in panels.iter().zip(&areas).enumerate() {
        draw_panel(area, panel, s, widths[i % cols], true)?;
    }
    Ok(())
}

/// Widths of a panel's parts beside its plot, in pixels, that the panels of one column share.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PanelWidths {
    /// The y-label area (tick labels and axis name) left of the plot.
    y_area: f64,
    /// The strip right of the plot that holds a legend placed outside it (the gap, the box
    /// and a margin); 0 where no panel of the column has one.
    strip: f64,
}

/// Pixel sizes and ticks of one panel, worked out before drawing it.
struct Layout {
    /// `width / 1600`: the scale of every size.
    s: f64,
    tick_style: TextStyle<'static>,
    label_style: TextStyle<'static>,
    legend_style: TextStyle<'static>,
    margins: [i32; 4],
    x_area: i32,
    y_area: i32,
    tick_mark: i32,
    x_ticks: Vec<f64>,
    x_fmt: TickFormat,
    y_ticks: Vec<f64>,
    y_fmt: TickFormat,
    /// The legend goes in the strip right of the plot (see [`legend_room`]), not inside.
    legend_outside: bool,
    /// The y axis's name as it is set ([`YLabel::fit`]).
    y_label: YLabel,
}

/// A y axis's name as set beside its plot: typeset ([`ticks::typeset_label`]), on one line at
/// the size of every axis name where it fits the plot's height, else broken at a space onto two
/// lines at that size, and only where even its longer line does not fit set smaller (down to
/// 60 %), the y name alone. (It used to be set smaller on one line, and the panel's x name with
/// it, as plotters sets both in one style: "delivery ratio x rpm [rpm]" and "indicated power
/// density [W/cm³]" in a short panel were smaller than their neighbours' names.)
#[derive(Clone)]
struct YLabel {
    /// The lines, outermost first (empty: no name).
    lines: Vec<String>,
    /// Their style.
    style: TextStyle<'static>,
    /// The distance in pixels from one line's top to the next's (a line's height and some
    /// leading).
    line_h: f64,
}

impl YLabel {
    /// The name `label` set for a plot `plot_h` pixels high, at `size` (the axis names' em
    /// size in pixels) where it fits.
    fn fit<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        label: &str,
        size: f64,
        plot_h: f64,
    ) -> Result<Self, DrawingAreaErrorKind<DB::ErrorType>> {
        let text = ticks::typeset_label(label);
        let style = text_style(size);
        let height = |st: &TextStyle<'_>| -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
            Ok(1.15 * f64::from(area.estimate_text_size("Ag", st)?.1))
        };
        if text.trim().is_empty() {
            let line_h = height(&style)?;
            return Ok(Self {
                lines: Vec::new(),
                style,
                line_h,
            });
        }
        let width = |t: &str| -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
            Ok(f64::from(area.estimate_text_size(t, &style)?.0))
        };
        let room = 0.95 * plot_h.max(1.0);
        let whole = width(&text)?;
        let mut lines = vec![text.clone()];
        let mut widest = whole;
        if whole > room {
            // the break whose longer line is the shortest
            for (left, right) in label_breaks(&text) {
                let w = width(left)?.max(width(right)?);
                if w < widest {
                    widest = w;
                    lines = vec![left.to_string(), right.to_string()];
                }
            }
        }
        let style = if widest > room {
            text_style(size * (room / widest).max(0.6))
        } else {
            style
        };
        let line_h = height(&style)?;
        Ok(Self {
            lines,
            style,
            line_h,
        })
    }

    /// The width it takes left of the tick labels, with `gap` pixels between it and them (0
    /// without a name).
    fn thickness(&self, gap: f64) -> f64 {
        match self.lines.len() {
            0 => 0.0,
            // (the last line without its leading, as one line was always measured)
            n => (n as f64 - 1.0) * self.line_h + self.line_h / 1.15 + gap,
        }
    }
}

/// The ways to break an axis name onto two lines: at each space outside a unit's brackets
/// (`"delivery ratio x rpm [rpm]"` → `("delivery ratio x", "rpm [rpm]")`, …), the two parts
/// trimmed, neither empty.
fn label_breaks(text: &str) -> Vec<(&str, &str)> {
    let mut depth = 0i32;
    let mut out = Vec::new();
    for (i, c) in text.char_indices() {
        match c {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ' ' if depth <= 0 => {
                let (l, r) = (text[..i].trim(), text[i + 1..].trim());
                if !l.is_empty() && !r.is_empty() {
                    out.push((l, r));
                }
            }
            _ => {}
        }
    }
    out
}

impl Layout {
    /// `v` pixels at 1600 px image width, scaled, at least 1.
    fn px(&self, v: f64) -> f64 {
        (v * self.s).round().max(1.0)
    }
}

/// The width in pixels of the widest of these tick labels.
fn widest_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ticks: &[f64],
    fmt: &TickFormat,
    style: &TextStyle<'_>,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut widest = 0;
    for &v in ticks {
        widest = widest.max(area.estimate_text_size(&fmt.format(v), style)?.0);
    }
    Ok(f64::from(widest))
}

/// Draws a panel: its title band, then the chart below it, with a y-label area and a legend
/// strip at least as wide as `min` (the column's); returns the widths it used. With `draw`
/// false it only measures.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    s: f64,
    min: PanelWidths,
    draw: bool,
) -> Result<PanelWidths, DrawingAreaErrorKind<DB::ErrorType>> {
    let px = |v: f64| (v * s).round().max(1.0);
    let tick_style = text_style(22.0 * s);
    let label_style = text_style(26.0 * s);
    let title_style = text_style(28.0 * s);
    let legend_style = text_style(22.0 * s);

    let title = p.panel.title.trim();
    let chart_area = if title.is_empty() {
        area.clone()
    } else {
        let (aw, ah) = area.dim_in_pixel();
        let (_, th) = area.estimate_text_size(title, &title_style)?;
        let band = (f64::from(th) + px(22.0)).min(f64::from(ah) / 3.0) as u32;
        let (top, rest) = area.split_vertically(band);
        let centred = title_style.pos(Pos::new(HPos::Center, VPos::Center));
        if draw {
            top.draw_text(
                title,
                &centred,
                ((aw / 2) as i32, (band / 2 + band / 8) as i32),
            )?;
        }
        rest
    };
    let area = &chart_area;

    let (aw, ah) = area.dim_in_pixel();
    let (aw, ah) = (f64::from(aw), f64::from(ah));
    let (_, tick_h) = area.estimate_text_size("0.9", &tick_style)?;
    let (_, desc_h) = area.estimate_text_size("Ag", &label_style)?;
    let (tick_h, desc_h) = (f64::from(tick_h), f64::from(desc_h));
    let tick_mark = px(8.0);
    let label_dist = 2.0 * tick_mark; // plotters puts tick labels there
    let gap = px(14.0);
    let (m_left, m_right, m_top, m_bottom) = (px(12.0), px(36.0), px(14.0), px(18.0));
    let desc = |label: &str| if label.is_empty() { 0.0 } else { desc_h + gap };
    let x_area = label_dist + tick_h + desc(&p.panel.x_label) + px(8.0);
    let plot_h = (ah - x_area - m_top - m_bottom).max(20.0);
    let n_y = ((plot_h / (tick_h * 2.6)) as usize).clamp(2, 10);
    let y_label = YLabel::fit(area, &p.panel.y_label, 26.0 * s, plot_h)?;
    let y_desc = y_label.thickness(gap);
    let y_area_of = |y: &Axis| -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
        let (t, f) = y.ticks(n_y);
        let w = widest_label(area, &t, &f, &tick_style)?;
        Ok((label_dist + w + y_desc + px(8.0)).max(min.y_area))
    };
    // room above the data, or a strip right of the plot, for a legend that would cover data
    // wherever it went inside
    let legend = legend_box(area, p, s, &legend_style)?;
    let plot_w0 = (aw - y_area_of(&p.y)? - m_left - m_right.max(min.strip)).max(20.0);
    let room = legend_room(p, legend, (plot_w0, plot_h), aw, min.strip, s);
    let y_axis = room.y;
    let (y_ticks, y_fmt) = y_axis.ticks(n_y);
    let widths = PanelWidths {
        y_area: y_area_of(&y_axis)?,
        strip: room.strip,
    };
    if !draw {
        return Ok(widths);
    }
    let y_area = widths.y_area;
    let m_right = m_right.max(min.strip).max(room.strip);
    let plot_w = (aw - y_area - m_left - m_right).max(20.0);
    // As many x ticks as fit side by side with some space between labels.
    let mut n_x = 10;
    let (x_ticks, x_fmt) = loop {
        let (t, fmt) = p.x.ticks(n_x);
        let widest = widest_label(area, &t, &fmt, &tick_style)?;
        if n_x <= 2 || t.len() as f64 * (widest + 1.5 * tick_h) <= plot_w {
            break (t, fmt);
        }
        n_x -= 1;
    };
    let layout = Layout {
        s,
        tick_style,
        label_style,
        legend_style,
        margins: [m_left, m_right, m_top, m_bottom].map(|m| m as i32),
        x_area: x_area as i32,
        y_area: y_area as i32,
        tick_mark: tick_mark as i32,
        x_ticks,
        x_fmt,
        y_ticks,
        y_fmt,
        legend_outside: room.strip > 0.0,
        y_label,
    };

    let xr = p.x.lo..p.x.hi;
    let yr = y_axis.lo..y_axis.hi;
    let xk = layout.x_ticks.clone();
    let yk = layout.y_ticks.clone();
    let lin = |r: std::ops::Range<f64>, t| Ticked::new(RangedCoordf64::from(r), t);
    let log = |r: std::ops::Range<f64>, t| Ticked::new(LogCoord::from(r.log_scale()), t);
    match (p.x.log, y_axis.log) {
        (false, false) => draw_chart(area, p, y_axis, &layout, lin(xr, xk), lin(yr, yk)),
        (true, false) => draw_chart(area, p, y_axis, &layout, log(xr, xk), lin(yr, yk)),
        (false, true) => draw_chart(area, p, y_axis, &layout, lin(xr, xk), log(yr, yk)),
        (true, true) => draw_chart(area, p, y_axis, &layout, log(xr, xk), log(yr, yk)),
    }?;
    Ok(widths)
}

/// An axis (linear or log) with our own tick positions. plotters'
/// `with_key_points` would do, but loses the default value formatter that
/// `MeshStyle::draw` requires even when label formatters are given.
pub(crate) struct Ticked<R> {
    inner: R,
    ticks: Vec<f64>,
}

impl<R: Ranged<ValueType = f64>> Ticked<R> {
    pub(crate) fn new(inner: R, ticks: Vec<f64>) -> Self {
        Self { inner, ticks }
    }
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticked<R> {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            // No light grid lines.
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

/// Where a legend box may go, as its top-left corner in plot pixels for a box that fits at
/// `(right, bottom)`: the four corners first (upper right on a tie), then the edges' middles
/// and a grid inside.
fn legend_places(right: i32, bottom: i32, inset: i32) -> Vec<(i32, i32)> {
    let mut places = vec![
        (right, inset),
        (inset, inset),
        (right, bottom),
        (inset, bottom),
        (right / 2, inset),
        (right / 2, bottom),
        (inset, bottom / 2),
        (right, bottom / 2),
    ];
    for i in 1..4 {
        for j in 1..4 {
            places.push((right * i / 4, bottom * j / 4));
        }
    }
    places
}

/// The legend box's size in pixels (as `draw_chart` draws it: the widest label, the icon
/// area and margins; one text line per entry), or `None` without a legend.
fn legend_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    s: f64,
    style: &TextStyle<'_>,
) -> Result<Option<(i32, i32)>, DrawingAreaErrorKind<DB::ErrorType>> {
    let px = |v: f64| (v * s).round().max(1.0) as i32;
    let labels: Vec<&str> = p
        .series
        .iter()
        .filter_map(|s| s.label.as_deref())
        .chain(p.hlines.iter().map(|h| h.1).filter(|l| !l.is_empty()))
        .chain(vline_labels(&p.vlines))
        .collect();
    if labels.is_empty() {
        return Ok(None);
    }
    let (margin, icon_area) = (px(12.0), px(44.0) + px(12.0));
    let (mut w, mut h) = (0, 0);
    for l in &labels {
        let (a, b) = area.estimate_text_size(l, style)?;
        w = w.max(a);
        h = h.max(b);
    }
    Ok(Some((
        w as i32 + icon_area + 2 * margin,
        labels.len() as i32 * (h as i32 + margin) + margin,
    )))
}

/// Largest share of the y axis's span that room above the data for a legend may add; a legend
/// that needs more goes in a strip beside the plot instead. A quarter: a legend of a line or
/// two over a wide plot needs less, and the axis then ends a tick or so above the data, as in a
/// figure drawn by hand; more makes an axis whose upper part reads as a range the data reach
/// and do not (an efficiency axis to 175 % over data that end at 85 %), and gives the legend a
/// fifth of the plot's height or more, about what a strip beside it takes of its width.
const MAX_HEADROOM: f64 = 0.25;

/// Largest share of a panel's width that a legend strip beside the plot may take. A legend
/// wider than that (long labels in a panel of a grid) keeps its room above the data: the plot
/// left beside it would be too narrow to read.
const MAX_STRIP: f64 = 0.45;

/// Pixels between the plot's frame and a legend in the strip beside it, at 1600 px width.
const STRIP_GAP: f64 = 16.0;

/// Pixels between a legend in the strip and the panel's right edge, at 1600 px width.
const STRIP_MARGIN: f64 = 12.0;

/// The width of the strip right of the plot that holds a legend box `box_w` pixels wide.
fn strip_width(box_w: i32, s: f64) -> f64 {
    let px = |v: f64| (v * s).round().max(1.0);
    px(STRIP_GAP) + f64::from(box_w) + px(STRIP_MARGIN)
}

/// How a panel makes room for its legend.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LegendRoom {
    /// The y axis drawn: the data's, or grown at its top so that the legend sits above them.
    y: Axis,
    /// The width of the strip right of the plot that the legend goes in; 0: it goes inside.
    strip: f64,
}

/// Where the legend of `p` goes and the y axis that leaves room for it, for a plot of
/// `plot_w` × `plot_h` pixels in a panel `panel_w` wide whose column has a legend strip
/// `column_strip` wide (0: none).
///
/// Inside the plot where some place covers no data (the y axis is the data's); else, with the
/// range grown upwards by the box's height so that the box sits above the data, if that adds
/// at most [`MAX_HEADROOM`] of the range; else in a corner, the range grown at its top or
/// bottom by what the data under that corner need ([`corner_room`]), again if that adds at most
/// [`MAX_HEADROOM`]; else in a strip right of the plot, the y axis staying
/// the data's, if the box is no taller than the plot and the strip no wider than [`MAX_STRIP`]
/// of the panel. Where neither fits, the room above the data for a box less than half the
/// plot's height, or (taller) inside over the data, drawn translucent. A panel in a column that
/// has a strip puts its legend there whenever it fits: the plot is narrowed for the strip
/// anyway, and a legend beside the plot hides nothing.
fn legend_room(
    p: &PreparedPanel<'_>,
    legend: Option<(i32, i32)>,
    (plot_w, plot_h): (f64, f64),
    panel_w: f64,
    column_strip: f64,
    s: f64,
) -> LegendRoom {
    let inside = |y: Axis| LegendRoom { y, strip: 0.0 };
    let y = p.y;
    let Some((box_w, box_h)) = legend else {
        return inside(y);
    };
    if !p.has_data {
        return inside(y);
    }
    let strip = strip_width(box_w, s);
    let beside = LegendRoom { y, strip };
    let fits_strip = f64::from(box_h) <= plot_h && strip <= MAX_STRIP * panel_w;
    if column_strip > 0.0 && fits_strip {
        return beside;
    }
    let inset = (10.0 * s).round().max(1.0) as i32;
    if !covers_data_everywhere(p, (box_w, box_h), (plot_w, plot_h), inset) {
        return inside(y);
    }
    let f = f64::from(box_h + 2 * inset) / plot_h;
    // the share of the range to add so that the box's height (and its insets) is free above
    // the data: the box takes f of the plot, the data the rest
    let grow = f / (1.0 - f);
    let grown = || {
        let hi = if y.log {
            (y.hi.ln() + (y.hi.ln() - y.lo.ln()) * grow).exp()
        } else {
            y.hi + (y.hi - y.lo) * grow
        };
        Axis { hi, ..y }
    };
    if f < 0.5 && grow <= MAX_HEADROOM {
        inside(grown())
    } else if let Some(y) = corner_room(p, (box_w, box_h), (plot_w, plot_h), inset) {
        inside(y)
    } else if fits_strip {
        beside
    } else if f < 0.5 {
        inside(grown())
    } else {
        inside(y)
    }
}

/// Where the data of `p` are drawn in a plot of `(plot_w, plot_h)` pixels over the data's own
/// axes, in plot pixels from its top left: its lines sampled every few pixels, its points, its
/// reference lines.
fn data_pixels(p: &PreparedPanel<'_>, (plot_w, plot_h): (f64, f64)) -> Vec<(i32, i32)> {
    let y = p.y;
    let frac = |a: &Axis, v: f64| {
        if a.log {
            (v.ln() - a.lo.ln()) / (a.hi.ln() - a.lo.ln())
        } else {
            (v - a.lo) / (a.hi - a.lo)
        }
    };
    let to_px = |(x, v): (f64, f64)| {
        (
            (frac(&p.x, x) * plot_w) as i32,
            ((1.0 - frac(&y, v)) * plot_h) as i32,
        )
    };
    let mut pts: Vec<(i32, i32)> = Vec::new();
    let mut sample = |a: (i32, i32), b: (i32, i32)| {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 4).clamp(1, 512);
        for k in 0..=n {
            let t = f64::from(k) / f64::from(n);
            pts.push((
                a.0 + (t * f64::from(b.0 - a.0)) as i32,
                a.1 + (t * f64::from(b.1 - a.1)) as i32,
            ));
        }
    };
    for ser in &p.series {
        for seg in &ser.segments {
            // (every vertex of a long trajectory would be slow and add nothing at this scale)
            let stride = (seg.len() / 4096).max(1);
            let v: Vec<(i32, i32)> = seg.iter().step_by(stride).map(|&q| to_px(q)).collect();
            match v.as_slice() {
                [one] => sample(*one, *one),
                many => many.windows(2).for_each(|w| sample(w[0], w[1])),
            }
        }
    }
    for (h, _) in &p.hlines {
        sample(to_px((p.x.lo, *h)), to_px((p.x.hi, *h)));
    }
    pts
}

/// Whether a legend box of `(box_w, box_h)` pixels would cover data (its lines sampled every
/// few pixels, its points, its reference lines) at every place [`legend_places`] offers in a
/// plot of `(plot_w, plot_h)` pixels over the data's own axes.
fn covers_data_everywhere(
    p: &PreparedPanel<'_>,
    (box_w, box_h): (i32, i32),
    (plot_w, plot_h): (f64, f64),
    inset: i32,
) -> bool {
    let pts = data_pixels(p, (plot_w, plot_h));
    let (w, h) = (plot_w as i32, plot_h as i32);
    let right = (w - box_w - inset).max(0);
    let bottom = (h - box_h - inset).max(0);
    !legend_places(right, bottom, inset).iter().any(|&(x, yy)| {
        !pts.iter()
            .any(|&(u, v)| u >= x && u <= x + box_w && v >= yy && v <= yy + box_h)
    })
}

/// The y axis grown the least, at its top or its bottom, so that a legend box of
/// `(box_w, box_h)` pixels fits into one corner of the plot clear of the data, if that adds at
/// most [`MAX_HEADROOM`] of the range: only the data under the box's own columns must clear it,
/// so where the data leave a corner nearly free (the needed compression ratio low at high
/// speed, below a curve and a reference line that span the top) a sliver of range makes room
/// that the whole width's headroom could not.
fn corner_room(
    p: &PreparedPanel<'_>,
    (box_w, box_h): (i32, i32),
    (plot_w, plot_h): (f64, f64),
    inset: i32,
) -> Option<Axis> {
    let pts = data_pixels(p, (plot_w, plot_h));
    // (a few pixels spare, for the tick labels of the grown axis changing the plot's width)
    let spare = 4;
    let w = plot_w as i32;
    let columns = [
        (inset - spare, inset + box_w + spare),
        (w - inset - box_w - spare, w - inset + spare),
    ];
    // the box's share of the plot's height, with its insets
    let b = f64::from(box_h + 2 * inset + spare) / plot_h;
    if b >= 0.5 {
        return None;
    }
    let mut best: Option<(f64, bool)> = None;
    for (x0, x1) in columns {
        // the data's highest and lowest place under the box, as shares of the height from the
        // bottom (none: the columns hold no data)
        let under: Vec<f64> = pts
            .iter()
            .filter(|&&(u, _)| u >= x0 && u <= x1)
            .map(|&(_, v)| 1.0 - f64::from(v) / plot_h)
            .collect();
        let top = under.iter().copied().fold(0.0, f64::max);
        let low = under.iter().copied().fold(1.0, f64::min);
        // grown by g of the range at the top, a share s sits at s/(1 + g): the box's bottom
        // edge must clear the highest; at the bottom, (s + g)/(1 + g) must clear its top edge
        for (g, at_top) in [
            (((top - 1.0 + b) / (1.0 - b)).max(0.0), true),
            (((b - low) / (1.0 - b)).max(0.0), false),
        ] {
            if best.is_none_or(|(bg, _)| g < bg) {
                best = Some((g, at_top));
            }
        }
    }
    let (g, at_top) = best?;
    if g > MAX_HEADROOM {
        return None;
    }
    let y = p.y;
    let grow = |a: f64, b: f64, by: f64| a + (a - b) * by;
    Some(match (y.log, at_top) {
        (false, true) => Axis {
            hi: grow(y.hi, y.lo, g),
            ..y
        },
        (false, false) => Axis {
            lo: grow(y.lo, y.hi, g),
            ..y
        },
        (true, true) => Axis {
            hi: grow(y.hi.ln(), y.lo.ln(), g).exp(),
            ..y
        },
        (true, false) => Axis {
            lo: grow(y.lo.ln(), y.hi.ln(), g).exp(),
            ..y
        },
    })
}

/// Draws the chart of one panel with the given axis kinds.
fn draw_chart<DB, XR, YR>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    y_axis: Axis,
    l: &Layout,
    x_spec: Ticked<XR>,
    y_spec: Ticked<YR>,
) -> DrawResult<DB>
where
    DB: DrawingBackend,
    XR: Ranged<ValueType = f64>,
    YR: Ranged<ValueType = f64>,
{
    let px = |v: f64| l.px(v);
    let [m_left, m_right, m_top, m_bottom] = l.margins;
    let (x_fmt, y_fmt) = (l.x_fmt, l.y_fmt);
    let (tick_style, label_style, legend_style) =
        (&l.tick_style, &l.label_style, l.legend_style.clone());
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_left(m_left)
        .margin_right(m_right)
        .margin_top(m_top)
        .margin_bottom(m_bottom)
        .x_label_area_size(l.x_area)
        .y_label_area_size(l.y_area);
    let mut chart = builder.build_cartesian_2d(x_spec, y_spec)?;

    let axis_style = ShapeStyle {
        color: BLACK.to_rgba(),
        filled: false,
        stroke_width: px(1.5) as u32,
    };
    let grid_style = ShapeStyle {
        color: BLACK.mix(0.12),
        filled: false,
        stroke_width: px(1.0) as u32,
    };
    let xf = |v: &f64| x_fmt.format(*v);
    let yf = |v: &f64| y_fmt.format(*v);
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(l.x_ticks.len())
            .y_labels(l.y_ticks.len())
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(tick_style.clone())
            .axis_desc_style(label_style.clone())
            .bold_line_style(grid_style)
            .light_line_style(TRANSPARENT)
            .axis_style(axis_style)
            .set_all_tick_mark_size(l.tick_mark);
        if !p.panel.x_label.is_empty() {
            mesh.x_desc(ticks::typeset_label(&p.panel.x_label));
        }
        mesh.draw()?;
    }
    // the y name: as plotters sets an axis name (rotated, its top at the left of the label
    // area, centred on the plot's height), a line after another
    if !l.y_label.lines.is_empty() {
        let (_, ay) = area.get_base_pixel();
        let (_, oy) = chart.plotting_area().get_base_pixel();
        let (_, plot_h) = chart.plotting_area().dim_in_pixel();
        let centre = oy - ay + plot_h as i32 / 2;
        let style = l
            .y_label
            .style
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (k, line) in l.y_label.lines.iter().enumerate() {
            let x = m_left + (k as f64 * l.y_label.line_h).round() as i32;
            area.draw_text(line, &style, (x, centre))?;
        }
    }
    // Close the frame (top and right edges).
    chart.draw_series(std::iter::once(Rectangle::new(
        [(p.x.lo, y_axis.lo), (p.x.hi, y_axis.hi)],
        axis_style,
    )))?;

    let stroke = px(3.0) as u32;
    let icon = px(44.0) as i32;
    let dash = px(14.0) as i32;
    let dash_gap = px(9.0) as i32;
    let long_dash = px(30.0) as i32;
    // a dotted line's dots: as long as the line is wide, square-ish
    let (dot, dot_gap) = (px(3.0) as i32, px(6.0) as i32);
    let radius = px(5.0) as i32;
    let geom = IconGeom {
        width: icon,
        radius,
        dot: px(3.0) as i32,
        dot_gap: px(6.0) as i32,
    };
    // the legend's entries, in order: label and icon
    let mut legend_labels: Vec<(&str, Icon)> = Vec::new();
    // where the data is drawn, in backend pixels (lines sampled between their vertices), for
    // placing the legend where it covers the least of it
    let mut drawn: Vec<(i32, i32)> = Vec::new();
    let mut mark = |a: (i32, i32), b: (i32, i32)| {
        // every ~4 px along the segment, so a long straight run crossing a corner is seen
        let len = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        let n = (len / 4).clamp(1, 512);
        for k in 0..n {
            let f = k as f64 / n as f64;
            drawn.push((
                a.0 + (f * (b.0 - a.0) as f64) as i32,
                a.1 + (f * (b.1 - a.1) as f64) as i32,
            ));
        }
    };
    for ps in &p.series {
        let style = ShapeStyle {
            color: ps.color.to_rgba(),
            filled: false,
            stroke_width: stroke,
        };
        let fill = style.filled();
        // a marked line's squares are drawn under its line, and alone where it has no line
        let square = |pt: (f64, f64)| {
            EmptyElement::at(pt) + Rectangle::new([(-radius, -radius), (radius, radius)], fill)
        };
        let has_line = ps.segments.iter().any(|seg| seg.len() > 1);
        for (k, seg) in ps.segments.iter().enumerate() {
            let anno = if ps.marked && seg.len() == 1 {
                for pt in seg {
                    let b = chart.backend_coord(pt);
                    mark(b, b);
                }
                chart.draw_series(seg.iter().map(|&pt| square(pt)))?
            } else if ps.style.is_markers() || seg.len() == 1 {
                for pt in seg {
                    let b = chart.backend_coord(pt);
                    mark(b, b);
                }
                let (shape, r) = match ps.style {
                    SeriesStyle::OpenPoints => (style, radius),
                    SeriesStyle::Rings => (style, 2 * radius),
                    _ => (fill, radius),
                };
                chart.draw_series(seg.iter().map(|&pt| Circle::new(pt, r, shape)))?
            } else {
                // Both backends draw at whole pixels: drop points that land
                // on the pixel of the previous one (keeps the SVG of a
                // million-step trajectory small).
                let mut pts: Vec<(f64, f64)> = Vec::with_capacity(seg.len().min(1 << 16));
                let mut last = None;
                for &pt in seg {
                    let b = chart.backend_coord(&pt);
                    if last != Some(b) {
                        pts.push(pt);
                        last = Some(b);
                    }
                }
                if let Some(&end) = seg.last() {
                    if pts.last() != Some(&end) {
                        pts.push(end);
                    }
                }
                for w in pts.windows(2) {
                    mark(chart.backend_coord(&w[0]), chart.backend_coord(&w[1]));
                }
                // (the squares before the line, which holds the series' legend entry)
                if ps.marked {
                    chart.draw_series(seg.iter().map(|&pt| square(pt)))?;
                }
                match (ps.style, ps.pattern) {
                    (SeriesStyle::Dashed, _) => {
                        chart.draw_series(DashedLineSeries::new(pts, dash, dash_gap, style))?
                    }
                    (_, LinePattern::Dotted) => {
                        chart.draw_series(DashedLineSeries::new(pts, dot, dot_gap, style))?
                    }
                    (_, LinePattern::LongDash) => {
                        chart.draw_series(DashedLineSeries::new(pts, long_dash, dash_gap, style))?
                    }
                    _ => chart.draw_series(LineSeries::new(pts, style))?,
                }
            };
            let Some(label) = ps.label.as_deref().filter(|_| k == 0) else {
                continue;
            };
            let patterned = |p: LinePattern| match p {
                LinePattern::Dotted => Some((dot, dot_gap)),
                LinePattern::LongDash => Some((long_dash, dash_gap)),
                LinePattern::Solid => None,
            };
            let icon = match ps.style {
                _ if ps.marked && !has_line => Icon::Square(fill),
                SeriesStyle::Line if patterned(ps.pattern).is_some() => {
                    let (d, g) = patterned(ps.pattern).unwrap_or((dash, dash_gap));
                    Icon::Pattern(style, d, g, ps.marked.then_some(fill))
                }
                SeriesStyle::Line if ps.marked => Icon::MarkedLine(style, fill),
                SeriesStyle::Dashed if ps.marked => Icon::MarkedDashed(style, fill),
                SeriesStyle::Line => Icon::Line(style),
                SeriesStyle::Dashed => Icon::Dashed(style),
                SeriesStyle::Points => Icon::Circle(fill),
                SeriesStyle::OpenPoints | SeriesStyle::Rings => Icon::Circle(style),
            };
            legend_labels.push((label, icon));
            anno.label(label)
                .legend(move |c| icon_element(icon, geom, c));
        }
    }

    let ref_style = ShapeStyle {
        color: RGBColor(90, 90, 90).to_rgba(),
        filled: false,
        stroke_width: px(2.0) as u32,
    };
    // each reference line of a panel its own dashes (the atmosphere's and the delivery's lines,
    // or two ports' edges, read the same in one grey dash)
    let short_dash = px(6.0) as i32;
    let ref_patterns = [
        (dash, dash_gap),
        (long_dash, dash_gap),
        (short_dash, short_dash),
    ];
    for (i, &(y, label)) in p.hlines.iter().enumerate() {
        let (d, g) = ref_patterns[i % ref_patterns.len()];
        // a reference line is data the legend must not hide either
        mark(
            chart.backend_coord(&(p.x.lo, y)),
            chart.backend_coord(&(p.x.hi, y)),
        );
        let anno = chart.draw_series(DashedLineSeries::new(
            [(p.x.lo, y), (p.x.hi, y)],
            d,
            g,
            ref_style,
        ))?;
        if !label.trim().is_empty() {
            let icon = if i % ref_patterns.len() == 0 {
                Icon::Dashed(ref_style)
            } else {
                Icon::Pattern(ref_style, d, g, None)
            };
            legend_labels.push((label, icon));
            anno.label(label)
                .legend(move |c| icon_element(icon, geom, c));
        }
    }
    let (dot, dot_gap) = (geom.dot, geom.dot_gap);
    let mut named: Vec<&str> = Vec::new();
    for &(x, label) in &p.vlines {
        // (the legend goes clear of it where it can; there is no room to make above it)
        mark(
            chart.backend_coord(&(x, y_axis.lo)),
            chart.backend_coord(&(x, y_axis.hi)),
        );
        let anno = chart.draw_series(DashedLineSeries::new(
            [(x, y_axis.lo), (x, y_axis.hi)],
            dot,
            dot_gap,
            ref_style,
        ))?;
        if !label.trim().is_empty() && !named.contains(&label) {
            named.push(label);
            let icon = Icon::Dotted(ref_style);
            legend_labels.push((label, icon));
            anno.label(label)
                .legend(move |c| icon_element(icon, geom, c));
        }
    }

    if !p.has_data {
        let note = text_style(26.0 * l.s)
            .color(&RGBColor(120, 120, 120))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart.draw_series(std::iter::once(Text::new(
            "no finite data",
            (p.x.mid(), y_axis.mid()),
            note,
        )))?;
    }

    if !legend_labels.is_empty() {
        // In the corner of the plot that covers the least of the data (upper right on a
        // tie), inset from the frame, or in the strip beside the plot (see `legend_room`). plotters' own corners put the box flush against the
        // frame, so compute its size (as plotters does: widest label + icon area + 2 margins;
        // one text line per entry) and place it.
        let margin = px(12.0) as i32;
        let icon_area = icon + px(12.0) as i32;
        // (the same labels and sizes as the headroom was made for)
        let (box_w, box_h) = legend_box(area, p, l.s, &legend_style)?.unwrap_or((0, 0));
        let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
        let (ox, oy) = chart.plotting_area().get_base_pixel();
        let inset = px(10.0) as i32;
        let right = (plot_w as i32 - box_w - inset).max(0);
        let bottom = (plot_h as i32 - box_h - inset).max(0);
        let covered = |(x, y): (i32, i32)| {
            drawn
                .iter()
                .filter(|&&(px_, py)| {
                    let (u, v) = (px_ - ox, py - oy);
                    u >= x && u <= x + box_w && v >= y && v <= y + box_h
                })
                .count()
        };
        let border = ShapeStyle {
            color: RGBColor(90, 90, 90).to_rgba(),
            filled: false,
            stroke_width: px(1.0) as u32,
        };
        if l.legend_outside {
            // in the strip right of the plot, level with its top (the strip is as wide as
            // the box with its gap and margin, and the box no taller than the plot, so it
            // stays clear of the tick labels below and of the panel beside)
            let (ax, ay) = area.get_base_pixel();
            let at = (ox - ax + plot_w as i32 + px(STRIP_GAP) as i32, oy - ay);
            return draw_legend_beside(
                area,
                &legend_labels,
                at,
                (box_w, box_h),
                (margin, icon_area),
                geom,
                &legend_style,
                border,
            );
        }
        // the four corners first (upper right on a tie), then the edges' middles and a grid
        // of positions inside, so that a panel whose corners all hold data still finds a
        // clear place if it has one
        let (x, y, least) = legend_places(right, bottom, inset)
            .iter()
            .map(|&(x, y)| (x, y, covered((x, y))))
            .min_by_key(|c| c.2)
            .unwrap_or((right, inset, 0));
        // where every place covers some data, the box lets it show through
        let background = if least == 0 {
            WHITE.to_rgba()
        } else {
            WHITE.mix(0.7)
        };
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::Coordinate(x, y))
            .margin(margin)
            .legend_area_size(icon_area)
            .label_font(legend_style)
            .background_style(background)
            .border_style(border)
            .draw()?;
    }
    Ok(())
}

/// The legend entries of vertical reference lines: each distinct non-empty label once, in
/// the order first given.
fn vline_labels<'a>(vlines: &[(f64, &'a str)]) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for &(_, l) in vlines {
        if !l.trim().is_empty() && !out.contains(&l) {
            out.push(l);
        }
    }
    out
}

/// Sizes of legend icons in pixels.
#[derive(Clone, Copy, Debug)]
struct IconGeom {
    /// The icon area's width (a line's length).
    width: i32,
    /// A marker's half-size.
    radius: i32,
    /// A dotted line's dots and gaps.
    dot: i32,
    dot_gap: i32,
}

/// A legend entry's icon (the same whether plotters draws the legend inside the plot or
/// [`draw_legend_beside`] draws it in the strip beside it).
#[derive(Clone, Copy, Debug)]
enum Icon {
    Line(ShapeStyle),
    Dashed(ShapeStyle),
    /// A line with a square at its middle.
    MarkedLine(ShapeStyle, ShapeStyle),
    /// A dashed line with a square at its middle.
    MarkedDashed(ShapeStyle, ShapeStyle),
    /// A square alone (a marked line of which no line is drawn).
    Square(ShapeStyle),
    /// A circle, filled or open as its style.
    Circle(ShapeStyle),
    /// Three dots (a vertical reference line).
    Dotted(ShapeStyle),
    /// A line in dashes of the given length and gap \[px\] ([`LinePattern`]), with a square
    /// at its middle if its series is marked.
    Pattern(ShapeStyle, i32, i32, Option<ShapeStyle>),
}

/// The element of `icon` with its left end at `(x, y)`.
fn icon_element(icon: Icon, geom: IconGeom, at: (i32, i32)) -> IconElement {
    IconElement { icon, geom, at }
}

/// A legend icon as a plotters element. (Its own type rather than a composition of plotters'
/// elements, which differ in type from icon to icon; a boxed `DynElement` would need a
/// `'static` backend.)
struct IconElement {
    icon: Icon,
    geom: IconGeom,
    /// The icon's left end.
    at: (i32, i32),
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a IconElement {
    type Point = &'a (i32, i32);
    type IntoIter = std::iter::Once<&'a (i32, i32)>;

    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for IconElement {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let g = self.geom;
        let (w, r, mid) = (g.width, g.radius, g.width / 2);
        let d = w * 2 / 5;
        let mut line =
            |a: i32, b: i32, style: &ShapeStyle| backend.draw_path([(x + a, y), (x + b, y)], style);
        match self.icon {
            Icon::Line(style) => line(0, w, &style),
            Icon::Dashed(style) => {
                line(0, d, &style)?;
                line(w - d, w, &style)
            }
            Icon::MarkedLine(style, fill) => {
                line(0, w, &style)?;
                let c = (x + mid, y);
                backend.draw_rect((c.0 - r, c.1 - r), (c.0 + r, c.1 + r), &fill, true)
            }
            Icon::MarkedDashed(style, fill) => {
                // two dashes either side of the square, with a gap between them: the one dash
                // per side of a plain dashed icon would run into the square and read as a
                // solid line with a marker (the speed map's dashed delivery ratio did)
                let h = mid - r;
                for (a, b) in [(0, h / 3), (2 * h / 3, h)] {
                    line(a, b, &style)?;
                    line(w - b, w - a, &style)?;
                }
                let c = (x + mid, y);
                backend.draw_rect((c.0 - r, c.1 - r), (c.0 + r, c.1 + r), &fill, true)
            }
            Icon::Square(fill) => {
                let c = (x + mid, y);
                backend.draw_rect((c.0 - r, c.1 - r), (c.0 + r, c.1 + r), &fill, true)
            }
            Icon::Circle(style) => {
                backend.draw_circle((x + mid, y), r as u32, &style, style.filled)
            }
            Icon::Dotted(style) => {
                let (dot, gap) = (g.dot, g.dot_gap);
                line(0, dot, &style)?;
                line(dot + gap, 2 * dot + gap, &style)?;
                line(2 * (dot + gap), 3 * dot + 2 * gap, &style)
            }
            Icon::Pattern(style, d, gap, square) => {
                let mut a = 0;
                while a < w {
                    line(a, (a + d).min(w), &style)?;
                    a += d + gap.max(1);
                }
                match square {
                    Some(fill) => {
                        let c = (x + mid, y);
                        backend.draw_rect((c.0 - r, c.1 - r), (c.0 + r, c.1 + r), &fill, true)
                    }
                    None => Ok(()),
                }
            }
        }
    }
}

/// Draws a legend box with its top-left corner at `(x, y)` of `area`, laid out as plotters
/// lays out its own (and as [`legend_box`] measures it): a margin, then one row per entry of
/// the icon area and the label, each row as high as the tallest label plus a margin. (plotters'
/// legend cannot leave the plotting area: it clamps every coordinate to it.)
#[allow(clippy::too_many_arguments)]
fn draw_legend_beside<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(&str, Icon)],
    (x, y): (i32, i32),
    (box_w, box_h): (i32, i32),
    (margin, icon_area): (i32, i32),
    geom: IconGeom,
    style: &TextStyle<'_>,
    border: ShapeStyle,
) -> DrawResult<DB> {
    let mut row = 0;
    for (l, _) in entries {
        row = row.max(area.estimate_text_size(l, style)?.1 as i32);
    }
    let corners = [(x, y), (x + box_w, y + box_h)];
    area.draw(&Rectangle::new(corners, WHITE.filled()))?;
    area.draw(&Rectangle::new(corners, border))?;
    let text = style.pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (label, icon)) in entries.iter().enumerate() {
        let cy = y + margin + k as i32 * (row + margin) + row / 2;
        area.draw(&icon_element(*icon, geom, (x + margin, cy)))?;
        area.draw_text(label, &text, (x + margin + icon_area, cy))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stem_extensions() {
        let (p, s) = output_paths(Path::new("out/pv"));
        assert_eq!(p, PathBuf::from("out/pv.png"));
        assert_eq!(s, PathBuf::from("out/pv.svg"));
        let (p, s) = output_paths(Path::new("out/pv.PNG"));
        assert_eq!((p, s), ("out/pv.png".into(), "out/pv.svg".into()));
        let (p, _) = output_paths(Path::new("out/run.1"));
        assert_eq!(p, PathBuf::from("out/run.1.png"));
    }

    #[test]
    fn downsampling_averages_each_block_rounding_to_nearest() {
        // Against the definition, pixel by pixel: the mean of each k×k block per channel,
        // rounded half up, exactly (integer arithmetic, so no tolerance).
        for (k, w, h) in [(2usize, 5usize, 3usize), (3, 4, 2), (1, 3, 3)] {
            let (bw, bh) = (w * k, h * k);
            let src: Vec<u8> = (0..bw * bh * 3)
                .map(|i| ((i * 7919 + i / 5 * 104_729) % 256) as u8)
                .collect();
            let out = downsample(&src, (bw as u32, bh as u32), k as u32);
            assert_eq!(out.len(), w * h * 3);
            for y in 0..h {
                for x in 0..w {
                    for c in 0..3 {
                        let mut sum = 0u32;
                        for dy in 0..k {
                            for dx in 0..k {
                                sum += u32::from(src[((y * k + dy) * bw + x * k + dx) * 3 + c]);
                            }
                        }
                        let n = (k * k) as u32;
                        assert_eq!(u32::from(out[(y * w + x) * 3 + c]), (sum + n / 2) / n);
                    }
                }
            }
        }
    }

    #[test]
    fn segments_break_at_nan_and_colours_follow_series_index() {
        let panel = Panel::new("t", "x", "y")
            .with_series(Series::new("", vec![], vec![]))
            .with_series(Series::new(
                "",
                vec![0.0, 1.0, 2.0, 3.0, 4.0],
                vec![1.0, f64::NAN, 2.0, 3.0, f64::INFINITY],
            ))
            .with_series(Series::points("p", vec![0.0, 1.0], vec![f64::NAN, 5.0]));
        let p = prepare_panel(&panel).unwrap();
        assert!(p.has_data);
        assert_eq!(p.series.len(), 2);
        assert_eq!(p.series[0].segments.len(), 2);
        assert_eq!(p.series[0].label.as_deref(), Some("series 1"));
        assert_eq!(p.series[0].color, {
            let (r, g, b) = PALETTE[1];
            RGBColor(r, g, b)
        });
        assert_eq!(p.series[1].segments, vec![vec![(1.0, 5.0)]]);
        assert!(p.y.lo < 1.0 && p.y.hi > 5.0);
        // a colour given to a series overrides its place in the panel
        let panel = Panel::new("t", "x", "y")
            .with_series(Series::points("a", vec![1.0], vec![1.0]).with_color(6));
        let p = prepare_panel(&panel).unwrap();
        assert_eq!(p.series[0].color, {
            let (r, g, b) = PALETTE[6];
            RGBColor(r, g, b)
        });
    }

    /// The SVG that [`write_figure`] writes for `fig` (in a temporary folder named by `tag`).
    fn svg_of(fig: &Figure, tag: &str) -> String {
        let dir = std::env::temp_dir().join(format!("fp-legend-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("f");
        write_figure(fig, &stem).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        svg
    }

    /// The number in attribute `k` of an SVG element's text `r` (` x="12"`).
    fn svg_number(r: &str, k: &str) -> f64 {
        let i = r.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
        r[i..].split('"').next().unwrap().parse().unwrap()
    }

    /// The x values 0…40 and a panel whose line zig-zags between 0 and 10 over the whole plot,
    /// so that no corner is clear for a legend.
    fn zigzag() -> (Vec<f64>, Panel) {
        let x: Vec<f64> = (0..=40).map(f64::from).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| if (*v as i32) % 2 == 0 { 0.0 } else { 10.0 })
            .collect();
        let busy = Panel::new("", "x", "y").with_series(Series::new("data", x.clone(), y));
        (x, busy)
    }

    /// A legend that would cover data wherever it went gets room above the data: the y range
    /// grows by the box's share of the plot; where a corner is clear, the range stays.
    #[test]
    fn a_legend_with_no_clear_place_gets_headroom() {
        let (x, busy) = zigzag();
        let p = prepare_panel(&busy).unwrap();
        let (plot, legend) = ((1000.0, 600.0), Some((300, 90)));
        let room = |p: &PreparedPanel<'_>, legend| legend_room(p, legend, plot, 1200.0, 0.0, 1.0);
        let grown = room(&p, legend);
        assert_eq!(grown.strip, 0.0);
        let f = f64::from(90 + 2 * 10) / 600.0;
        let want = p.y.hi + (p.y.hi - p.y.lo) * f / (1.0 - f);
        assert!(
            (grown.y.hi - want).abs() < 1e-9 * want,
            "{} vs {want}",
            grown.y.hi
        );
        assert_eq!(grown.y.lo, p.y.lo);
        // no legend, or a corner that is clear: unchanged
        assert_eq!(room(&p, None).y, p.y);
        let rising = Panel::new("", "x", "y").with_series(Series::new("data", x.clone(), x));
        let p = prepare_panel(&rising).unwrap();
        assert_eq!(room(&p, legend), LegendRoom { y: p.y, strip: 0.0 });
    }

    /// A legend that would need room above the data of more than a quarter of its range goes
    /// in a strip beside the plot instead, the y range staying the data's; where the strip
    /// would leave too narrow a plot, it keeps the room above. In a column that has a strip,
    /// a legend that fits goes there even if a corner is clear.
    #[test]
    fn a_tall_legend_goes_beside_the_plot() {
        let (x, busy) = zigzag();
        let p = prepare_panel(&busy).unwrap();
        let plot = (1000.0, 600.0);
        // a box of 200 px in a plot of 600 px would need the range grown by a half
        let tall = Some((300, 200));
        let room = legend_room(&p, tall, plot, 1600.0, 0.0, 1.0);
        assert_eq!(room.y, p.y, "the y range stays the data's");
        assert_eq!(room.strip, strip_width(300, 1.0));
        assert!(room.strip > 300.0);
        // a panel too narrow for the strip keeps the room above the data
        let narrow = legend_room(&p, tall, plot, 600.0, 0.0, 1.0);
        assert_eq!(narrow.strip, 0.0);
        assert!(narrow.y.hi > p.y.hi + 0.4 * (p.y.hi - p.y.lo));
        // a box taller than the plot does not go beside it either
        let taller = legend_room(&p, Some((300, 700)), plot, 1600.0, 0.0, 1.0);
        assert_eq!(taller, LegendRoom { y: p.y, strip: 0.0 });
        // a clear corner keeps the legend inside, unless the column has a strip
        let rising = Panel::new("", "x", "y").with_series(Series::new("data", x.clone(), x));
        let p = prepare_panel(&rising).unwrap();
        assert_eq!(legend_room(&p, tall, plot, 1600.0, 0.0, 1.0).strip, 0.0);
        let in_strip = legend_room(&p, tall, plot, 1600.0, 400.0, 1.0);
        assert_eq!(
            in_strip,
            LegendRoom {
                y: p.y,
                strip: strip_width(300, 1.0)
            }
        );
    }

    /// Drawn: a panel whose tall legend has no clear place keeps the data's y range (its top
    /// tick is no higher than the data's padded maximum) and draws the legend's box right of
    /// the plot's frame, inside the image; a panel below shares the narrower plot.
    #[test]
    fn a_tall_legend_is_drawn_beside_the_plot() {
        let x: Vec<f64> = (0..=40).map(f64::from).collect();
        let zigzag = |a: f64| -> Vec<f64> {
            x.iter()
                .map(|v| if (*v as i32) % 2 == 0 { a } else { a + 10.0 })
                .collect()
        };
        let mut busy = Panel::new("busy", "x", "y");
        for k in 0..5 {
            busy = busy.with_series(Series::new(
                format!("series number {k}"),
                x.clone(),
                zigzag(f64::from(k)),
            ));
        }
        let other =
            Panel::new("other", "x", "y").with_series(Series::new("rising", x.clone(), x.clone()));
        let fig = Figure::new("t").with_panel(busy).with_panel(other);
        let svg = svg_of(&fig, "strip");
        let num = svg_number;
        let rects: Vec<&str> = svg.split("<rect").skip(1).collect();
        let frames: Vec<&&str> = rects
            .iter()
            .filter(|r| r.contains("fill=\"none\" stroke=\"#000000\""))
            .collect();
        assert_eq!(frames.len(), 2);
        let legends: Vec<&&str> = rects
            .iter()
            .filter(|r| r.contains("fill=\"#FFFFFF\"") && num(r, "width") < 1000.0)
            .collect();
        assert_eq!(legends.len(), 2, "both legends drawn opaque");
        let right = |r: &str| num(r, "x") + num(r, "width");
        for (frame, legend) in frames.iter().zip(&legends) {
            // the panel below moved its legend into the column's strip as well
            assert!(num(legend, "x") > right(frame), "legend beside the frame");
            assert!(right(legend) < f64::from(DEFAULT_WIDTH));
            assert!(num(legend, "y") >= num(frame, "y"));
            assert!(
                num(legend, "y") + num(legend, "height") <= num(frame, "y") + num(frame, "height")
            );
        }
        // the two plots line up
        assert_eq!(num(frames[0], "x"), num(frames[1], "x"));
        assert_eq!(num(frames[0], "width"), num(frames[1], "width"));
        // the y axis of the busy panel ends where the data's padded range does: no tick label
        // above 15 (data up to 14, padded to 14.7)
        assert!(!svg.contains(">16<") && !svg.contains(">18<") && !svg.contains(">20<"));
    }

    /// Rings are open circles twice a marker's size, centred on the points they mark, so that
    /// the marked line's squares show inside them (filled circles the squares' size hid them).
    #[test]
    fn rings_encircle_the_points_they_mark() {
        let x: Vec<f64> = (0..6).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v * v).collect();
        let chosen: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, v)| if i < 3 { *v } else { f64::NAN })
            .collect();
        let panel = Panel::new("", "x", "y")
            .with_series(Series::new("line", x.clone(), y.clone()))
            .with_series(Series::points("open", x.clone(), y).with_style(SeriesStyle::OpenPoints))
            .with_series(Series::points("chosen", x, chosen).with_style(SeriesStyle::Rings));
        let svg = svg_of(&Figure::new("t").with_panel(panel), "rings");
        let circles: Vec<&str> = svg
            .split("<circle")
            .skip(1)
            .map(|c| c.split("/>").next().unwrap())
            .collect();
        let of = |colour: &str| -> Vec<&str> {
            circles
                .iter()
                .copied()
                .filter(|c| c.contains(colour))
                .collect()
        };
        // palette: the open points are vermillion, the rings bluish green (legend icons too)
        let (open, rings) = (of("#D55E00"), of("#009E73"));
        assert!(open.len() >= 6 && rings.len() >= 3, "{open:?} {rings:?}");
        let r = |c: &str| svg_number(c, "r");
        let r_open = open.iter().map(|c| r(c)).fold(0.0, f64::max);
        let r_ring = rings.iter().map(|c| r(c)).fold(0.0, f64::max);
        assert!((r_ring - 2.0 * r_open).abs() <= 1.0, "{r_ring} {r_open}");
        assert!(
            rings.iter().all(|c| c.contains("fill=\"none\"")),
            "{rings:?}"
        );
        // each ring sits on an open point (the same data point)
        for c in rings.iter().filter(|c| (r(c) - r_ring).abs() < 0.5) {
            let at = (svg_number(c, "cx"), svg_number(c, "cy"));
            assert!(
                open.iter().any(|o| (svg_number(o, "cx") - at.0).abs() < 1.0
                    && (svg_number(o, "cy") - at.1).abs() < 1.0),
                "{c}"
            );
        }
    }

    /// An axis name breaks only at a space outside a unit's brackets.
    #[test]
    fn axis_names_break_outside_brackets() {
        assert_eq!(
            label_breaks("delivery ratio x rpm [rpm]"),
            vec![
                ("delivery", "ratio x rpm [rpm]"),
                ("delivery ratio", "x rpm [rpm]"),
                ("delivery ratio x", "rpm [rpm]"),
                ("delivery ratio x rpm", "[rpm]"),
            ]
        );
        assert_eq!(label_breaks("p [k Pa]"), vec![("p", "[k Pa]")]);
        assert!(label_breaks("pressure").is_empty());
        assert!(label_breaks(" x ").is_empty());
    }

    /// The font sizes of the texts of an SVG that read `text` exactly.
    fn sizes_of(svg: &str, text: &str) -> Vec<f64> {
        svg.split("<text")
            .skip(1)
            .filter(|t| {
                t.split_once('>').is_some_and(|(_, rest)| {
                    rest.trim_start().starts_with(&format!("{text}\n"))
                        || rest.trim_start().starts_with(&format!("{text}<"))
                })
            })
            .map(|t| svg_number(t, "font-size"))
            .collect()
    }

    /// Every axis name of a figure is set at one size: a y name too long for its short panel
    /// breaks onto two lines at that size, and the panel's x name keeps it (both were set
    /// smaller on one line, as the middle panel of reed_valve.png and speed_map.png showed).
    #[test]
    fn a_long_y_name_breaks_onto_two_lines_at_the_common_size() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let panel = |y: &str| {
            Panel::new("", "speed [rpm]", y).with_series(Series::new("", x.clone(), x.clone()))
        };
        let mut fig = Figure::new("t")
            .with_panel(panel("ratio [-]"))
            .with_panel(panel("delivery ratio x rpm [rpm]"))
            .with_panel(panel("lift [mm]"));
        fig.height = 1100;
        let svg = svg_of(&fig, "ylabel");
        let x_sizes = sizes_of(&svg, "speed [rpm]");
        assert_eq!(x_sizes.len(), 3, "{svg}");
        let size = x_sizes[0];
        assert!(
            x_sizes.iter().all(|s| (s - size).abs() < 1e-9),
            "{x_sizes:?}"
        );
        for y in ["ratio [-]", "lift [mm]"] {
            assert_eq!(sizes_of(&svg, y), vec![size], "{y}");
        }
        // the long one is not there whole, but as two lines at the same size
        assert!(sizes_of(&svg, "delivery ratio x rpm [rpm]").is_empty());
        let lines: Vec<(&str, &str)> = label_breaks("delivery ratio x rpm [rpm]")
            .into_iter()
            .filter(|(a, b)| !sizes_of(&svg, a).is_empty() && !sizes_of(&svg, b).is_empty())
            .collect();
        assert_eq!(lines.len(), 1, "{lines:?}");
        let (a, b) = lines[0];
        assert_eq!(
            (sizes_of(&svg, a), sizes_of(&svg, b)),
            (vec![size], vec![size])
        );
    }

    /// A legend with no clear place whose room above the data would be too much, but one of
    /// whose corners the data nearly leave free, gets that corner with the range grown there
    /// (at the bottom here: zig-zags fill the plot but for the lowest fifth at its right), not
    /// a strip beside the plot (as operating_range.png at --points 25 --intake-temperature
    /// 400K had).
    #[test]
    fn a_nearly_free_corner_gets_a_sliver_of_range() {
        let zig = |from: i32, to: i32, lo: f64| {
            let x: Vec<f64> = (from..=to).map(f64::from).collect();
            let y = x
                .iter()
                .map(|v| if (*v as i32) % 2 == 0 { lo } else { 10.0 })
                .collect();
            Series::new("", x, y)
        };
        let panel = Panel::new("", "x", "y")
            .with_series(zig(0, 26, 0.0))
            .with_series(zig(26, 40, 2.0));
        let p = prepare_panel(&panel).unwrap();
        let (plot, legend) = ((1000.0, 600.0), Some((300, 150)));
        let inset = 10;
        assert!(covers_data_everywhere(&p, legend.unwrap(), plot, inset));
        let room = legend_room(&p, legend, plot, 1600.0, 0.0, 1.0);
        assert_eq!(room.strip, 0.0, "{room:?}");
        assert_eq!(room.y.hi, p.y.hi);
        let span = p.y.hi - p.y.lo;
        assert!(
            room.y.lo < p.y.lo && p.y.lo - room.y.lo <= MAX_HEADROOM * span,
            "{:?} from {:?}",
            room.y,
            p.y
        );
        // on the grown axis the box fits the lower right corner clear of the data
        let mut grown = prepare_panel(&panel).unwrap();
        grown.y = room.y;
        let pts = data_pixels(&grown, plot);
        let (x0, y0) = (1000 - 300 - inset, 600 - 150 - inset);
        assert!(!pts
            .iter()
            .any(|&(u, v)| u >= x0 && u <= x0 + 300 && v >= y0 && v <= y0 + 150));
        // where the corner holds data down to the bottom, nothing is grown: the strip
        let full = Panel::new("", "x", "y").with_series(zig(0, 40, 0.0));
        let p = prepare_panel(&full).unwrap();
        assert!(corner_room(&p, legend.unwrap(), plot, inset).is_none());
    }

    /// A reference line counts as data for the legend's place: with points along the bottom
    /// and a reference line along the top, the legend goes between them, not over the line
    /// (before, the top-right corner looked clear and the box hid the line).
    #[test]
    fn a_legend_is_not_placed_over_a_reference_line() {
        let x: Vec<f64> = (0..=20).map(f64::from).collect();
        let panel = Panel::new("", "x", "y")
            .with_series(Series::points("data", x.clone(), vec![0.0; x.len()]))
            .with_hline(10.0, "limit");
        let svg = svg_of(&Figure::new("t").with_panel(panel), "hline");
        // the frame (no fill) and the legend's box (a white rect smaller than the page)
        let num = svg_number;
        let rects: Vec<&str> = svg.split("<rect").skip(1).collect();
        let frame = rects
            .iter()
            .find(|r| r.contains("fill=\"none\" stroke=\"#000000\""))
            .unwrap();
        let legend = rects
            .iter()
            .find(|r| r.contains("fill=\"#FFFFFF\"") && num(r, "width") < 1000.0)
            .unwrap();
        let (top, bottom) = (num(frame, "y"), num(frame, "y") + num(frame, "height"));
        let (l_top, l_bottom) = (num(legend, "y"), num(legend, "y") + num(legend, "height"));
        // the line lies at the top of the data range, the points at its bottom: the legend
        // must sit strictly between them, clear of both
        let span = bottom - top;
        assert!(
            l_top > top + 0.1 * span && l_bottom < bottom - 0.1 * span,
            "legend {l_top}..{l_bottom} in a frame {top}..{bottom}"
        );
    }

    /// Several solid lines in a panel are told apart in greyscale too (solid, dotted, long
    /// dashes, then again), a lone one stays solid, an explicitly dashed one keeps its dashes;
    /// a line of 3–12 points gets a square at each point, a denser one none.
    #[test]
    fn solid_lines_get_patterns_and_sparse_lines_markers() {
        let x: Vec<f64> = (0..50).map(f64::from).collect();
        let line = |k: f64| Series::new("", x.clone(), x.iter().map(|v| v + k).collect());
        let p = Panel::new("", "x", "y")
            .with_series(line(0.0))
            .with_series(Series::dashed("d", x.clone(), x.clone()))
            .with_series(line(1.0))
            .with_series(line(2.0))
            .with_series(line(3.0));
        let pp = prepare_panel(&p).unwrap();
        let patterns: Vec<LinePattern> = pp.series.iter().map(|s| s.pattern).collect();
        use LinePattern::*;
        assert_eq!(patterns, [Solid, Solid, Dotted, LongDash, Solid]);
        assert_eq!(pp.series[1].style, SeriesStyle::Dashed);
        assert!(pp.series.iter().all(|s| !s.marked));
        let lone = Panel::new("", "x", "y").with_series(line(0.0));
        let alone = prepare_panel(&lone).unwrap();
        assert_eq!(alone.series[0].pattern, Solid);
        let sparse = Series::new("s", vec![1.0, 2.0, 3.0, 4.0], vec![1.0, 3.0, 2.0, 4.0]);
        let two = Series::new("t", vec![1.0, 2.0], vec![1.0, 3.0]);
        let few = Panel::new("", "x", "y")
            .with_series(sparse)
            .with_series(two);
        let pp = prepare_panel(&few).unwrap();
        assert!(pp.series[0].marked && !pp.series[1].marked);
        let dir = std::env::temp_dir().join(format!("fp-patterns-{}", std::process::id()));
        let files = write_figure(&Figure::new("").with_panel(p), &dir.join("f")).unwrap();
        assert!(files.iter().all(|f| f.exists()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A vertical reference line widens the x range to reach it, the legend lists its label
    /// once however many lines carry it, and a figure with one and with a marked line whose
    /// only point has no neighbour is written.
    #[test]
    fn vertical_lines_and_marked_lines() {
        let p = Panel::new("", "x", "y")
            .with_series(Series::new("fired", vec![2.0, 3.0], vec![1.0, f64::NAN]).with_markers())
            .with_series(Series::points("misfired", vec![3.0], vec![0.5]))
            .with_vline(0.0, "failed")
            .with_vline(1.0, "failed");
        let pp = prepare_panel(&p).unwrap();
        assert!(pp.x.lo <= 0.0 && pp.x.hi >= 3.0);
        assert!(pp.series[0].marked && !pp.series[1].marked);
        assert_eq!(vline_labels(&pp.vlines), ["failed"]);
        let dir = std::env::temp_dir().join(format!("fp-vline-{}", std::process::id()));
        let files = write_figure(&Figure::new("").with_panel(p), &dir.join("f")).unwrap();
        assert!(files.iter().all(|f| f.exists()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Panels over one abscissa with data over different ranges (the last cycle without a
    /// frequency) get the same x axis from a shared span.
    #[test]
    fn an_x_span_aligns_panels_whose_data_differ() {
        let a = Panel::new("", "cycle", "f")
            .with_series(Series::points("", vec![1.0, 20.0], vec![1.0, 2.0]))
            .with_x_span(1.0, 21.0);
        let b = Panel::new("", "cycle", "p")
            .with_series(Series::points("", vec![1.0, 21.0], vec![1.0, 2.0]))
            .with_x_span(1.0, 21.0);
        let (pa, pb) = (prepare_panel(&a).unwrap(), prepare_panel(&b).unwrap());
        assert_eq!(pa.x, pb.x);
        assert!(pa.x.lo < 1.0 && pa.x.hi > 21.0);
        // without the span the first would end at 20
        let mut c = a.clone();
        c.x_span = None;
        assert!(prepare_panel(&c).unwrap().x.hi < pa.x.hi);
    }

    /// A counting axis over one or two cycles is labelled with whole numbers only, and a long
    /// one keeps its 1-2-5 spacing.
    #[test]
    fn an_integer_axis_has_whole_number_ticks() {
        for (n, expected) in [
            (1, vec![1.0]),
            (2, vec![1.0, 2.0]),
            (3, vec![1.0, 2.0, 3.0]),
        ] {
            let x: Vec<f64> = (1..=n).map(f64::from).collect();
            let panel = Panel::new("", "cycle", "f")
                .with_series(Series::points("", x.clone(), x))
                .with_integer_x();
            let p = prepare_panel(&panel).unwrap();
            let (t, _) = p.x.ticks(10);
            assert_eq!(t, expected, "{n} cycles");
        }
        let x: Vec<f64> = (1..=40).map(f64::from).collect();
        let panel = Panel::new("", "cycle", "f")
            .with_series(Series::points("", x.clone(), x))
            .with_integer_x();
        let (t, _) = prepare_panel(&panel).unwrap().x.ticks(10);
        assert!(t.len() <= 11 && t.iter().all(|v| v.fract() == 0.0), "{t:?}");
        // the plain axis over the same two cycles labels fractions
        let plain = Panel::new("", "cycle", "f").with_series(Series::points(
            "",
            vec![1.0, 2.0],
            vec![1.0, 2.0],
        ));
        let (t, _) = prepare_panel(&plain).unwrap().x.ticks(10);
        assert!(t.iter().any(|v| v.fract() != 0.0), "{t:?}");
    }

    #[test]
    fn log_axes_drop_non_positive_values() {
        let mut panel = Panel::new("", "", "").with_series(Series::new(
            "a",
            vec![-1.0, 0.0, 1.0, 10.0],
            vec![1.0, 1.0, 100.0, 1000.0],
        ));
        panel.log_x = true;
        let p = prepare_panel(&panel).unwrap();
        assert_eq!(
            p.series[0].segments,
            vec![vec![(1.0, 100.0), (10.0, 1000.0)]]
        );
        assert!(p.x.lo > 0.0);
    }
}
