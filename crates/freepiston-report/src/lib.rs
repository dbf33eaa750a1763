//! Reports for freepiston: publication-quality plots (PNG and SVG) and CSV
//! tables.
//!
//! * [`write_figure`] draws a [`Figure`] of one or more [`Panel`]s, each with
//!   any number of [`Series`], and writes `stem.png` and `stem.svg`. Text is
//!   set in DejaVu Sans, which is embedded in the crate (see
//!   `assets/LICENSE-DejaVuSans.txt`), so plots render the same on a machine
//!   without any font installed. Colours come from the colour-blind-safe
//!   Okabe–Ito [`PALETTE`]. Non-finite values are skipped, never plotted.
//! * [`Table`] writes numeric columns as CSV that `pandas.read_csv` loads
//!   directly (full round-trip precision, NaN as an empty field);
//!   [`write_csv_rows`] writes tables with text cells.
//! * [`write_heatmap`] draws a [`HeatMap`]: a value over a grid of two parameters, in the
//!   viridis colour map with a colour bar and labelled contour lines.
//!
//! ```no_run
//! use freepiston_report::{write_figure, Figure, Panel, Series};
//! let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-4).collect();
//! let p: Vec<f64> = t.iter().map(|t| 1e5 + 4e5 * (6e2 * t).sin().abs()).collect();
//! let fig = Figure::new("Cylinder pressure").with_panel(
//!     Panel::new("", "time [s]", "pressure [Pa]")
//!         .with_series(Series::new("cylinder 1", t, p))
//!         .with_hline(101_325.0, "atmosphere"),
//! );
//! let files = write_figure(&fig, std::path::Path::new("out/pressure"))?;
//! # Ok::<(), freepiston_report::ReportError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod figure;
mod font;
mod heatmap;
mod raster;
mod table;
mod ticks;

pub use error::ReportError;
pub use figure::{
    write_figure, Figure, Panel, Series, SeriesStyle, DEFAULT_HEIGHT, DEFAULT_WIDTH, MAX_SIDE,
    MIN_SIZE, PALETTE,
};
pub use heatmap::{contour_segments, viridis, write_heatmap, Contours, HeatMap, Segment};
pub use table::{format_csv_f64, write_csv_rows, Table};

/// Creates the parent folder of `path` if it has one and it is missing.
/// Names the embedded font in an SVG written by plotters, whose text says only
/// `font-family="sans-serif"`: the layout was measured with DejaVu Sans, so a viewer that has it
/// draws the text as the PNG does, and one without it falls back to its sans-serif (the SVG
/// does not embed the font: that would add some 700 kB to every figure).
pub(crate) fn name_svg_font(path: &std::path::Path) -> Result<(), ReportError> {
    let io = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let text = std::fs::read_to_string(path).map_err(io)?;
    let named = text.replace(
        "font-family=\"sans-serif\"",
        "font-family=\"DejaVu Sans, sans-serif\"",
    );
    if named != text {
        std::fs::write(path, named).map_err(io)?;
    }
    Ok(())
}

pub(crate) fn create_parent(path: &std::path::Path) -> Result<(), ReportError> {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => {
            std::fs::create_dir_all(parent).map_err(|source| ReportError::Io {
                path: parent.to_path_buf(),
                source,
            })
        }
        _ => Ok(()),
    }
}
