//! CSV tables.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::ReportError;

/// A table of numeric columns, written as CSV with one header row.
///
/// Header names should carry units, e.g. `"time [s]"`. Every column has the
/// same number of rows (checked by [`Table::push`] and again by
/// [`Table::write_csv`], since `columns` is public).
///
/// ```
/// # use freepiston_report::Table;
/// let mut t = Table::new();
/// t.push("time [s]", vec![0.0, 0.1])?
///     .push("pressure [Pa]", vec![101325.0, f64::NAN])?;
/// assert_eq!(t.len(), 2);
/// # Ok::<(), freepiston_report::ReportError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// `(header, values)` pairs, in output order.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Table {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a column. Its length must equal that of the columns already
    /// there, else [`ReportError::LengthMismatch`] (and the table is left
    /// unchanged).
    pub fn push(
        &mut self,
        name: impl Into<String>,
        values: Vec<f64>,
    ) -> Result<&mut Self, ReportError> {
        let name = name.into();
        if let Some((_, first)) = self.columns.first() {
            if first.len() != values.len() {
                return Err(ReportError::LengthMismatch {
                    column: name,
                    expected: first.len(),
                    found: values.len(),
                });
            }
        }
        self.columns.push((name, values));
        Ok(self)
    }

    /// Number of rows (the length of the first column; 0 without columns).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |(_, v)| v.len())
    }

    /// True if the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of the column with this header, if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// Writes the table as CSV (comma-separated, one header row, `\n` line
    /// ends), creating missing parent folders. Numbers are written by
    /// [`format_csv_f64`]: shortest round-trip representation, NaN as an
    /// empty field (pandas reads it back as NaN), infinities as `inf` and
    /// `-inf`.
    ///
    /// Errors: [`ReportError::EmptyData`] for a table without columns,
    /// [`ReportError::LengthMismatch`] if the columns differ in length, and
    /// I/O or CSV errors.
    pub fn write_csv(&self, path: &Path) -> Result<(), ReportError> {
        if self.columns.is_empty() {
            return Err(ReportError::EmptyData {
                what: format!("table for {}", path.display()),
            });
        }
        let rows = self.len();
        for (name, values) in &self.columns {
            if values.len() != rows {
                return Err(ReportError::LengthMismatch {
                    column: name.clone(),
                    expected: rows,
                    found: values.len(),
                });
            }
        }
        let mut w = open_writer(path)?;
        let csv_err = |source| ReportError::Csv {
            path: path.to_path_buf(),
            source,
        };
        w.write_record(self.columns.iter().map(|(n, _)| n.as_str()))
            .map_err(csv_err)?;
        let mut record = Vec::with_capacity(self.columns.len());
        for i in 0..rows {
            record.clear();
            record.extend(self.columns.iter().map(|(_, v)| format_csv_f64(v[i])));
            w.write_record(&record).map_err(csv_err)?;
        }
        finish(w, path)
    }
}

/// Writes a CSV file from text cells: one header row, then `rows`, each of
/// which must have as many cells as `headers` (else
/// [`ReportError::LengthMismatch`] naming the row, counted from 1 after the
/// header). Cells are quoted where CSV needs it. Use [`format_csv_f64`] for
/// numeric cells so they match [`Table::write_csv`]. Missing parent folders
/// are created.
pub fn write_csv_rows(
    path: &Path,
    headers: &[String],
    rows: &[Vec<String>],
) -> Result<(), ReportError> {
    if headers.is_empty() {
        return Err(ReportError::EmptyData {
            what: format!("header for {}", path.display()),
        });
    }
    for (i, row) in rows.iter().enumerate() {
        if row.len() != headers.len() {
            return Err(ReportError::LengthMismatch {
                column: format!("row {}", i + 1),
                expected: headers.len(),
                found: row.len(),
            });
        }
    }
    let mut w = open_writer(path)?;
    let csv_err = |source| ReportError::Csv {
        path: path.to_path_buf(),
        source,
    };
    w.write_record(headers).map_err(csv_err)?;
    for row in rows {
        w.write_record(row).map_err(csv_err)?;
    }
    finish(w, path)
}

/// The CSV text of one number: Rust's shortest round-trip representation
/// (`0.1`, `101325`, `-0.00012`), switching to exponent form (`1e-9`,
/// `6.02e23`) below 1e-5 and from 1e16 on so that no field is a long run of
/// zeros; NaN as an empty field; `inf` / `-inf` for infinities (pandas reads
/// all of these as floats).
pub fn format_csv_f64(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn open_writer(path: &Path) -> Result<csv::Writer<BufWriter<File>>, ReportError> {
    crate::create_parent(path)?;
    let file = File::create(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(BufWriter::new(file)))
}

fn finish(w: csv::Writer<BufWriter<File>>, path: &Path) -> Result<(), ReportError> {
    let io_err = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut inner = w
        .into_inner()
        .map_err(|e| io_err(std::io::Error::other(e.to_string())))?;
    inner.flush().map_err(io_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_format_round_trips() {
        for v in [
            0.1,
            1.0 / 3.0,
            101325.0,
            -2.5e-12,
            6.02214076e23,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e-5,
            9.999e15,
            -0.0,
        ] {
            let s = format_csv_f64(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(format_csv_f64(f64::NAN), "");
        assert_eq!(format_csv_f64(f64::INFINITY), "inf");
        assert_eq!(format_csv_f64(f64::NEG_INFINITY), "-inf");
        assert_eq!(format_csv_f64(1e-9), "1e-9");
        assert_eq!(format_csv_f64(101325.0), "101325");
    }
}
