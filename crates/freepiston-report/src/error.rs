//! The error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while writing a plot or a table.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Creating a folder, or creating, writing or flushing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The plotting library failed while drawing or encoding an image.
    #[error("plotting {path} failed: {message}")]
    Plot {
        /// The image file being written.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// The CSV writer failed.
    #[error("CSV error on {path}: {source}")]
    Csv {
        /// The CSV file being written.
        path: PathBuf,
        /// The underlying error.
        source: csv::Error,
    },
    /// There is nothing to write: no panel of a figure has a finite data
    /// point, or a table has no column.
    #[error("nothing to write: {what} has no data")]
    EmptyData {
        /// What was empty (a figure title, "table", ...).
        what: String,
    },
    /// Two things that must have the same length do not: the columns of a
    /// [`Table`](crate::Table), the `x` and `y` of a
    /// [`Series`](crate::Series), or a CSV row and the header.
    #[error("length mismatch in {column}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// The column, series or row that has the wrong length.
        column: String,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
}
