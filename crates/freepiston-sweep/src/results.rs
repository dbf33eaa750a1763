//! Case results, the journal they are appended to as they finish, the manifest that names
//! the sweep, and the results tables (CSV and Parquet) rebuilt from the journal.
//!
//! A sweep folder holds:
//!
//! * `sweep.json`, the manifest: the scenario's source and hash, the variables and the
//!   sampling. `--resume` refuses a folder whose manifest differs from the sweep asked for.
//! * `scenario.toml`, the base scenario text.
//! * `journal.jsonl`, one JSON object per finished case, appended and flushed as each case
//!   finishes (a kill loses only the cases in flight; a line cut short by the kill is dropped
//!   on resume).
//! * `results.csv` and `results.parquet`, rebuilt from the journal when the sweep ends: one
//!   row per case, sorted by case number.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::cases::Sampling;
use crate::spec::Variable;
use crate::SweepError;

/// The manifest file name.
pub const MANIFEST: &str = "sweep.json";
/// The journal file name.
pub const JOURNAL: &str = "journal.jsonl";
/// The CSV table.
pub const RESULTS_CSV: &str = "results.csv";
/// The Parquet table.
pub const RESULTS_PARQUET: &str = "results.parquet";
/// The base scenario, as run.
pub const SCENARIO: &str = "scenario.toml";
/// The unit of every column of the results table.
pub const RESULTS_UNITS: &str = "results_units.json";
/// The unit of every column of an optimisation's `history.csv`.
pub const HISTORY_UNITS: &str = "history_units.json";

/// Whether a case ran to the end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The run finished.
    Ok,
    /// The design was refused or the run failed; `error` says why.
    Failed,
}

impl Status {
    /// `ok` or `failed`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Failed => "failed",
        }
    }
}

/// The result of one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case number.
    pub case: usize,
    /// The value of each variable \[SI\].
    pub inputs: Vec<f64>,
    /// ok or failed.
    pub status: Status,
    /// Why the case failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The summary metrics (finite values only; a failed run keeps what it computed).
    #[serde(default)]
    pub metrics: BTreeMap<String, f64>,
    /// Metric keys the run has no value for (unmeasured, `null` in `summary.json`, or not
    /// finite): empty cells in `results.csv`, nulls in `results.parquet`.
    #[serde(default, skip_serializing_if = "BTreeSet::is_empty")]
    pub unmeasured: BTreeSet<String>,
}

impl CaseResult {
    /// A metric, if the case has it.
    pub fn metric(&self, key: &str) -> Option<f64> {
        self.metrics.get(key).copied()
    }

    /// Whether `key` names one of the run's metrics, measured or not.
    pub fn knows(&self, key: &str) -> bool {
        self.metrics.contains_key(key) || self.unmeasured.contains(key)
    }
}

/// What names a sweep; stored as `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`FORMAT`], e.g. `freepiston-sweep/2`.
    pub format: String,
    /// Where the scenario came from.
    pub scenario: String,
    /// FNV-1a hash of the scenario text.
    pub scenario_hash: String,
    /// The varied fields.
    pub variables: Vec<Variable>,
    /// Grid or Latin hypercube.
    pub sampling: Sampling,
    /// Number of cases.
    pub cases: usize,
    /// Version of freepiston that started the sweep.
    pub freepiston_version: String,
}

/// The manifest format tag. It names what the folder's metrics mean as well as how they are
/// stored, so that a resume never mixes two meanings in one table: `/2` since the HCCI energy
/// audit's `friction_loss` became the piston's friction alone (the reed's damping and the gas's
/// work on it, netted into it under `/1`, are `reed_damping_loss` and `reed_gas_work`); a `/1`
/// folder is refused on resume, to be run anew.
pub const FORMAT: &str = "freepiston-sweep/2";

impl Manifest {
    /// What differs between the sweep in a folder (`self`) and the one asked for, in words;
    /// empty if they are the same sweep.
    pub fn differences(&self, asked: &Manifest) -> Vec<String> {
        let mut d = Vec::new();
        if self.format != asked.format {
            d.push(format!(
                "the folder's format is {:?}, this freepiston writes {:?}",
                self.format, asked.format
            ));
        }
        if self.scenario_hash != asked.scenario_hash {
            // a sweep started from its base's limit cycle (`sweep --warm-start`) is named so
            let warm = |s: &str| s.contains("(warm start from its cycle");
            let flag = match (warm(&self.scenario), warm(&asked.scenario)) {
                (true, false) => {
                    "; the folder's sweep started its cases from the base's limit \
                                  cycle: add --warm-start"
                }
                (false, true) => {
                    "; the folder's sweep started its cases from rest: drop \
                                  --warm-start"
                }
                _ => "",
            };
            d.push(format!(
                "the scenario differs (folder: {} with hash {}, asked: {} with hash {}){flag}",
                self.scenario, self.scenario_hash, asked.scenario, asked.scenario_hash
            ));
        }
        let describe = |v: &[Variable]| {
            v.iter()
                .map(|v| format!("--vary {}", v.describe()))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let same_vars = self.variables.len() == asked.variables.len()
            && self
                .variables
                .iter()
                .zip(&asked.variables)
                .all(|(a, b)| same_variable(a, b));
        if !same_vars {
            let (folder, asked_text) = (describe(&self.variables), describe(&asked.variables));
            // ranges that print alike but differ beyond the printed digits: their SI ends
            let exact = if folder == asked_text {
                let si = |v: &[Variable]| {
                    v.iter()
                        .map(|v| format!("{}={:?}..{:?}", v.path, v.start, v.end))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                format!(
                    "; in SI, folder: {}; asked: {}",
                    si(&self.variables),
                    si(&asked.variables)
                )
            } else {
                String::new()
            };
            d.push(format!(
                "the varied fields differ (folder: {folder}; asked: {asked_text}{exact})"
            ));
        }
        if self.sampling != asked.sampling {
            let s = |s: &Sampling| match s {
                Sampling::Grid => "a full grid".to_string(),
                Sampling::Lhs { samples, seed } => format!("--lhs {samples} --seed {seed}"),
            };
            d.push(format!(
                "the sampling differs (folder: {}; asked: {})",
                s(&self.sampling),
                s(&asked.sampling)
            ));
        }
        d
    }
}

/// Relative tolerance of the ends of two ranges that are the same range: the ends are read
/// from text with units, and `1.5 cm^2` and `150 mm^2` differ in the last bit \[-\].
pub const RANGE_RTOL: f64 = 1e-12;

/// Whether two ends \[SI\] are the same value, within [`RANGE_RTOL`].
pub fn same_end(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= RANGE_RTOL * a.abs().max(b.abs())
}

/// Whether two variables are the same range: path, steps and spacing alike and the ends the
/// same within [`RANGE_RTOL`] (the unit, a name of the column, is not compared).
pub fn same_variable(a: &Variable, b: &Variable) -> bool {
    a.path == b.path
        && same_end(a.start, b.start)
        && same_end(a.end, b.end)
        && a.steps == b.steps
        && a.spacing == b.spacing
}

/// Reads the manifest of a folder, if it has one.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>, SweepError> {
    let p = dir.join(MANIFEST);
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| SweepError::io(&p, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| SweepError::Resume(format!("{}: not a sweep manifest ({e})", p.display())))
}

/// Writes the manifest.
pub fn write_manifest(dir: &Path, m: &Manifest) -> Result<(), SweepError> {
    let p = dir.join(MANIFEST);
    let text = serde_json::to_string_pretty(m).map_err(|e| SweepError::io(&p, e))?;
    std::fs::write(&p, text + "\n").map_err(|e| SweepError::io(&p, e))
}

/// What [`read_journal`] found.
#[derive(Clone, Debug, Default)]
pub struct JournalRead {
    /// The finished cases of the sweep, one per case number.
    pub cases: Vec<CaseResult>,
    /// Lines dropped: cut short by a kill, unreadable, or repeating a case already read.
    pub dropped: usize,
    /// Readable lines that are not cases of the sweep (`accept` refused them): kept in the
    /// journal as they are, but not read as cases.
    pub foreign: usize,
}

/// The finished cases of a journal that `accept` takes as cases of the sweep, and how many
/// lines were dropped or foreign. The journal is rewritten without the dropped lines, so that
/// appending to it continues cleanly. A foreign line does not take a case number's place: a
/// line for case 3 with other inputs, followed by the sweep's own line for case 3, reads as
/// one foreign line and case 3.
pub fn read_journal(
    dir: &Path,
    accept: impl Fn(&CaseResult) -> bool,
) -> Result<JournalRead, SweepError> {
    let p = dir.join(JOURNAL);
    if !p.exists() {
        return Ok(JournalRead::default());
    }
    let f = File::open(&p).map_err(|e| SweepError::io(&p, e))?;
    let mut seen = BTreeSet::new();
    let mut read = JournalRead::default();
    let mut kept: Vec<u8> = Vec::new();
    for line in BufReader::new(f).split(b'\n') {
        let line = line.map_err(|e| SweepError::io(&p, e))?;
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        match serde_json::from_slice::<CaseResult>(&line) {
            Ok(r) if !accept(&r) => read.foreign += 1,
            Ok(r) if seen.insert(r.case) => read.cases.push(r),
            _ => {
                read.dropped += 1;
                continue;
            }
        }
        kept.extend_from_slice(&line);
        kept.push(b'\n');
    }
    if read.dropped > 0 {
        // keep the other lines byte for byte
        std::fs::write(&p, kept).map_err(|e| SweepError::io(&p, e))?;
    }
    Ok(read)
}

/// The journal, open for appending.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Opens (creating) the journal of `dir` for appending, and locks it for as long as it is
    /// open (an advisory lock of the operating system's, released when the process ends, even
    /// by a kill): a second sweep into the same folder, such as a `--resume` started while the
    /// first still runs, is refused instead of appending a second copy of the cases. Where
    /// the file system cannot lock, the journal is used without one.
    pub fn open(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(JOURNAL);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| SweepError::io(&path, e))?;
        Self::locked(dir, path, file)
    }

    /// Creates the journal of a fresh sweep in `dir` and locks it, before the sweep writes
    /// anything else there. Creating is exclusive (one of two sweeps started into the same new
    /// folder at the same instant creates it; the other is refused), so a second sweep cannot
    /// overwrite the first one's manifest.
    pub fn create(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(JOURNAL);
        let file = match OpenOptions::new().create_new(true).append(true).open(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                return Err(SweepError::Resume(format!(
                    "{} is in use by another sweep started there (its {JOURNAL} has just appeared): choose another --out folder",
                    dir.display()
                )))
            }
            Err(e) => return Err(SweepError::io(&path, e)),
        };
        Self::locked(dir, path, file)
    }

    fn locked(dir: &Path, path: PathBuf, file: File) -> Result<Self, SweepError> {
        match file.try_lock() {
            Ok(()) | Err(std::fs::TryLockError::Error(_)) => Ok(Journal { path, file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(SweepError::Resume(format!(
                "{} is in use by another sweep (its {JOURNAL} is locked): wait for that sweep to end, or choose another --out folder",
                dir.display()
            ))),
        }
    }

    /// Appends one result as one line, written with a single `write` and flushed.
    pub fn append(&mut self, r: &CaseResult) -> Result<(), SweepError> {
        let mut line = serde_json::to_vec(r).map_err(|e| SweepError::io(&self.path, e))?;
        line.push(b'\n');
        self.file
            .write_all(&line)
            .and_then(|()| self.file.flush())
            .map_err(|e| SweepError::io(&self.path, e))
    }
}

/// Whether a metric's value is a whole number written as an integer (a count, a flag such as
/// `converged`: 1 for true, 0 for false).
fn whole(x: f64) -> bool {
    x.is_finite() && x.fract() == 0.0 && x.abs() < 9e15
}

/// A metric's cell: a whole number (a count, a flag, `converged`) as an integer (`781`, `1`),
/// anything else in full precision (`{:?}`, which reads back to the same `f64`). The
/// convention of every table of a sweep or an optimisation: a flag is `1` (true) or `0`.
pub fn metric_cell(x: f64) -> String {
    if whole(x) {
        format!("{}", x as i64)
    } else {
        format!("{x:?}")
    }
}

/// A case's input cell for variable `var`, as every table of a sweep writes it: a whole-number
/// field (shots, steps) as the integer the case ran with (`3`), any other value in full
/// (`{:?}`, which reads back to the same `f64`; `Variable::at` places the grid's and the
/// samples' values on 12 significant digits: 0.3, not 0.30000000000000004).
pub fn input_cell(x: f64, var: &Variable) -> String {
    if var.integer && whole(x) {
        format!("{}", x as i64)
    } else {
        format!("{x:?}")
    }
}

/// A metric as a JSON number, with [`metric_cell`]'s convention: a whole number (`steps`,
/// `shot`, a flag such as `full_expansion_reached`) an integer (`1920`, `1`), not `1920.0`.
pub fn metric_json(x: f64) -> serde_json::Value {
    if whole(x) {
        serde_json::Value::from(x as i64)
    } else {
        serde_json::Value::from(x)
    }
}

/// [`metric_json`] of every metric, by key.
pub fn metrics_json(metrics: &BTreeMap<String, f64>) -> serde_json::Value {
    serde_json::Value::Object(
        metrics
            .iter()
            .map(|(k, &v)| (k.clone(), metric_json(v)))
            .collect(),
    )
}

/// A case's metrics as a JSON object, the measured ones with their values (as
/// [`metrics_json`]) and the unmeasured ones ([`CaseResult::unmeasured`]) as `null`: the keys of
/// its row in a results table, so that a reader finds every column there.
pub fn case_metrics_json(result: &CaseResult) -> serde_json::Value {
    let mut m = match metrics_json(&result.metrics) {
        serde_json::Value::Object(m) => m,
        _ => serde_json::Map::new(),
    };
    for k in &result.unmeasured {
        m.entry(k.clone()).or_insert(serde_json::Value::Null);
    }
    serde_json::Value::Object(m)
}

/// The columns of a results table: case, the inputs, status, error and the union of the
/// metric keys, measured or not (sorted).
pub fn metric_keys(results: &[CaseResult]) -> Vec<String> {
    let mut keys = BTreeSet::new();
    for r in results {
        keys.extend(r.metrics.keys().cloned());
        keys.extend(r.unmeasured.iter().cloned());
    }
    keys.into_iter().collect()
}

/// Writes `results.csv`: `case`, one column per variable (`piston.mass [kg]`), `status`,
/// `error`, then every metric (SI units, as in `summary.json`); a missing value is empty.
pub fn write_csv(path: &Path, vars: &[Variable], results: &[CaseResult]) -> Result<(), SweepError> {
    let keys = metric_keys(results);
    let mut w = csv::Writer::from_path(path).map_err(|e| SweepError::io(path, e))?;
    let mut header = vec!["case".to_string()];
    header.extend(vars.iter().map(Variable::column));
    header.push("status".into());
    header.push("error".into());
    header.extend(keys.iter().cloned());
    w.write_record(&header)
        .map_err(|e| SweepError::io(path, e))?;
    for r in results {
        let mut row = vec![r.case.to_string()];
        row.extend(r.inputs.iter().zip(vars).map(|(&x, v)| input_cell(x, v)));
        row.push(r.status.as_str().into());
        row.push(r.error.clone().unwrap_or_default());
        row.extend(
            keys.iter()
                .map(|k| r.metric(k).map(metric_cell).unwrap_or_default()),
        );
        w.write_record(&row).map_err(|e| SweepError::io(path, e))?;
    }
    w.flush().map_err(|e| SweepError::io(path, e))
}

/// The SI unit of a metric column, as [`write_units`] writes it: `-` for a dimensionless
/// one (an efficiency as a fraction, a count, a flag), `null` where its name does not say,
/// and [`crate::plot::WALL_CLOCK_UNIT`] for a rate of wall-clock time (`cycles_per_second`).
pub fn metric_unit_text(key: &str) -> Option<String> {
    if crate::plot::WALL_CLOCK_RATES.contains(&key) {
        return Some(crate::plot::WALL_CLOCK_UNIT.to_string());
    }
    crate::plot::metric_unit(key).map(|d| {
        if d == freepiston_units::Dimension::DIMENSIONLESS {
            "-".to_string()
        } else {
            d.si_unit()
        }
    })
}

/// Writes `results_units.json`: every column of `results.csv` (and `results.parquet`) and its
/// SI unit (the keys sorted). The varied fields' units are those of their column names
/// (`"piston.mass [kg]": "kg"`, `"-"` dimensionless, `"SI"` unstated); a metric's is the one
/// its name implies (`"eta_sys": "-"`, `"energy_stored": "J"`, `null` where the name does
/// not say); `case`, `status` and `error` are `null`.
pub fn write_units(
    path: &Path,
    vars: &[Variable],
    results: &[CaseResult],
) -> Result<(), SweepError> {
    let mut m = units_of(vars, results);
    m.insert("case".into(), serde_json::Value::Null);
    write_json_map(path, m)
}

/// Writes `history_units.json`: every column of an optimisation's `history.csv` and its SI
/// unit, as [`write_units`] does for `results.csv`; the objective's column (`objective (KEY)`)
/// takes its metric's unit, `violation` (a sum of relative violations) and `feasible` (a flag)
/// are `"-"`, and `eval` and `merit` (the search's own scale) are `null`.
pub fn write_history_units(
    path: &Path,
    vars: &[Variable],
    objective: &str,
    results: &[CaseResult],
) -> Result<(), SweepError> {
    let mut m = units_of(vars, results);
    let unit = |u: Option<String>| u.map_or(serde_json::Value::Null, Into::into);
    m.insert("eval".into(), serde_json::Value::Null);
    m.insert(
        format!("objective ({objective})"),
        unit(metric_unit_text(objective)),
    );
    m.insert("violation".into(), "-".into());
    m.insert("feasible".into(), "-".into());
    m.insert("merit".into(), serde_json::Value::Null);
    write_json_map(path, m)
}

/// The units of the columns a results table and a history share: the varied fields', `status`
/// and `error` (`null`), and the metrics'.
fn units_of(
    vars: &[Variable],
    results: &[CaseResult],
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    for v in vars {
        let u = match v.unit.as_deref() {
            Some("") => "-".to_string(),
            Some(u) => u.to_string(),
            None => "SI".to_string(),
        };
        m.insert(v.column(), u.into());
    }
    m.insert("status".into(), serde_json::Value::Null);
    m.insert("error".into(), serde_json::Value::Null);
    for k in metric_keys(results) {
        let u = metric_unit_text(&k);
        m.insert(k, u.map_or(serde_json::Value::Null, Into::into));
    }
    m
}

fn write_json_map(
    path: &Path,
    m: serde_json::Map<String, serde_json::Value>,
) -> Result<(), SweepError> {
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(m))
        .map_err(|e| SweepError::io(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| SweepError::io(path, e))
}

/// Writes `results.parquet` with the same columns as the CSV: `case` INT64, inputs DOUBLE,
/// `status` and `error` UTF-8 strings, metrics optional DOUBLE (null where missing).
/// Uncompressed, one row group.
pub fn write_parquet(
    path: &Path,
    vars: &[Variable],
    results: &[CaseResult],
) -> Result<(), SweepError> {
    use parquet::basic::{LogicalType, Repetition, Type as Physical};
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;

    let err = |e: parquet::errors::ParquetError| SweepError::io(path, e);
    let keys = metric_keys(results);
    let prim = |name: &str, t: Physical, rep: Repetition| {
        Type::primitive_type_builder(name, t)
            .with_repetition(rep)
            .build()
            .map(Arc::new)
    };
    let text = |name: &str, rep: Repetition| {
        Type::primitive_type_builder(name, Physical::BYTE_ARRAY)
            .with_repetition(rep)
            .with_logical_type(Some(LogicalType::String))
            .build()
            .map(Arc::new)
    };
    let mut fields = vec![prim("case", Physical::INT64, Repetition::REQUIRED).map_err(err)?];
    for v in vars {
        fields.push(prim(&v.column(), Physical::DOUBLE, Repetition::REQUIRED).map_err(err)?);
    }
    fields.push(text("status", Repetition::REQUIRED).map_err(err)?);
    fields.push(text("error", Repetition::OPTIONAL).map_err(err)?);
    for k in &keys {
        fields.push(prim(k, Physical::DOUBLE, Repetition::OPTIONAL).map_err(err)?);
    }
    let schema = Arc::new(
        Type::group_type_builder("freepiston_sweep")
            .with_fields(fields)
            .build()
            .map_err(err)?,
    );
    let file = File::create(path).map_err(|e| SweepError::io(path, e))?;
    let props = Arc::new(WriterProperties::builder().build());
    let mut writer = SerializedFileWriter::new(file, schema, props).map_err(err)?;
    let mut rg = writer.next_row_group().map_err(err)?;
    let mut column = 0usize;
    while let Some(mut col) = rg.next_column().map_err(err)? {
        let nv = vars.len();
        if column == 0 {
            let v: Vec<i64> = results.iter().map(|r| r.case as i64).collect();
            col.typed::<Int64Type>()
                .write_batch(&v, None, None)
                .map_err(err)?;
        } else if column <= nv {
            let v: Vec<f64> = results.iter().map(|r| r.inputs[column - 1]).collect();
            col.typed::<DoubleType>()
                .write_batch(&v, None, None)
                .map_err(err)?;
        } else if column == nv + 1 {
            let v: Vec<ByteArray> = results
                .iter()
                .map(|r| ByteArray::from(r.status.as_str()))
                .collect();
            col.typed::<ByteArrayType>()
                .write_batch(&v, None, None)
                .map_err(err)?;
        } else if column == nv + 2 {
            let v: Vec<ByteArray> = results
                .iter()
                .filter_map(|r| r.error.as_deref().map(ByteArray::from))
                .collect();
            let def: Vec<i16> = results.iter().map(|r| r.error.is_some() as i16).collect();
            col.typed::<ByteArrayType>()
                .write_batch(&v, Some(&def), None)
                .map_err(err)?;
        } else {
            let k = &keys[column - nv - 3];
            let v: Vec<f64> = results.iter().filter_map(|r| r.metric(k)).collect();
            let def: Vec<i16> = results
                .iter()
                .map(|r| r.metric(k).is_some() as i16)
                .collect();
            col.typed::<DoubleType>()
                .write_batch(&v, Some(&def), None)
                .map_err(err)?;
        }
        col.close().map_err(err)?;
        column += 1;
    }
    rg.close().map_err(err)?;
    writer.close().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::parse_vary;

    /// An input cell: a whole-number field's whole value as an integer, anything else in full
    /// (the one function results.csv and the figures' case tables share).
    #[test]
    fn input_cells_write_whole_fields_as_integers_and_the_rest_in_full() {
        let var = |integer| Variable {
            path: "simulation.shots".into(),
            start: 1.0,
            end: 3.0,
            steps: Some(3),
            spacing: crate::Spacing::Linear,
            unit: Some(String::new()),
            integer,
        };
        assert_eq!(input_cell(3.0, &var(true)), "3");
        assert_eq!(input_cell(3.0, &var(false)), "3.0");
        assert_eq!(input_cell(2.5, &var(true)), "2.5");
        assert_eq!(input_cell(0.1 + 0.2, &var(false)), "0.30000000000000004");
        assert_eq!(input_cell(f64::NAN, &var(true)), "NaN");
        assert_eq!(input_cell(1e20, &var(true)), "1e20");
    }

    /// A case's metrics in JSON carry every key of its table row: the unmeasured one as null
    /// (optimum.json left it out, where history.csv has its column).
    #[test]
    fn case_metrics_json_writes_the_unmeasured_as_null() {
        let (_, results) = sample();
        let j = case_metrics_json(&results[1]);
        assert_eq!(j, serde_json::json!({"eta_sys": 0.1, "a.b": null}));
        let keys: Vec<&String> = j.as_object().unwrap().keys().collect();
        assert_eq!(
            keys,
            metric_keys(std::slice::from_ref(&results[1]))
                .iter()
                .collect::<Vec<_>>()
        );
        assert_eq!(
            case_metrics_json(&results[0]),
            serde_json::json!({"eta_sys": 0.16, "a.b": 1.5})
        );
    }

    fn sample() -> (Vec<Variable>, Vec<CaseResult>) {
        let vars = vec![parse_vary("piston.mass=200g..300g:2", true).unwrap()];
        let results = vec![
            CaseResult {
                case: 0,
                inputs: vec![0.2],
                status: Status::Ok,
                error: None,
                metrics: [("eta_sys".to_string(), 0.16), ("a.b".to_string(), 1.5)].into(),
                unmeasured: BTreeSet::new(),
            },
            CaseResult {
                case: 1,
                inputs: vec![0.3],
                status: Status::Failed,
                error: Some("non-physical state, \"quoted\"".into()),
                metrics: [("eta_sys".to_string(), 0.1)].into(),
                unmeasured: ["a.b".to_string()].into(),
            },
        ];
        (vars, results)
    }

    fn manifest_of(vars: &[&str]) -> Manifest {
        Manifest {
            format: FORMAT.into(),
            scenario: "preset riofrio-barth".into(),
            scenario_hash: "0".into(),
            variables: vars.iter().map(|v| parse_vary(v, true).unwrap()).collect(),
            sampling: Sampling::Grid,
            cases: 2,
            freepiston_version: "0".into(),
        }
    }

    /// A folder of the format before (whose HCCI `friction_loss` meant another thing) is not
    /// resumed into: the difference names both formats.
    #[test]
    fn a_folder_of_an_older_format_is_another_sweep() {
        let mut folder = manifest_of(&["piston.mass=200g..300g:2"]);
        folder.format = "freepiston-sweep/1".into();
        let asked = manifest_of(&["piston.mass=200g..300g:2"]);
        let d = folder.differences(&asked).join("; ");
        assert!(
            d.contains("\"freepiston-sweep/1\"") && d.contains("\"freepiston-sweep/2\""),
            "{d}"
        );
    }

    /// The same range typed in other units is the same sweep (its ends differ in the last
    /// bit); a range that differs beyond the printed digits is refused with its SI ends.
    #[test]
    fn ranges_are_compared_within_a_relative_tolerance() {
        // (0.3 in² is 0.3 × 0.0254², a bit below the 193.548 mm² read correctly rounded)
        let folder = manifest_of(&["compressor.area=0.3in^2..0.6in^2:2"]);
        let asked = manifest_of(&["compressor.area=193.548mm^2..387.096mm^2:2"]);
        let (a, b) = (&folder.variables[0], &asked.variables[0]);
        assert!(
            a.start != b.start || a.end != b.end,
            "the test needs ends that differ"
        );
        assert!(folder.differences(&asked).is_empty());
        let asked = manifest_of(&["compressor.area=0.3in^2..0.60001in^2:2"]);
        let d = folder.differences(&asked).join("; ");
        assert!(d.contains("the varied fields differ"), "{d}");
        assert!(d.contains("in SI") && d.contains("0.0003871024516"), "{d}");
        // a difference the printed ranges show needs no SI ends
        let asked = manifest_of(&["compressor.area=0.3in^2..0.8in^2:2"]);
        let d = folder.differences(&asked).join("; ");
        assert!(
            d.contains("the varied fields differ") && !d.contains("in SI"),
            "{d}"
        );
    }

    /// Whole-number metrics are JSON integers (`optimum.json` wrote `"steps": 1920.0` and the
    /// flag `"full_expansion_reached": 1.0`), as they are integer cells in the tables.
    #[test]
    fn whole_number_metrics_are_integers() {
        let m: BTreeMap<String, f64> = [
            ("steps".to_string(), 1920.0),
            ("full_expansion_reached".to_string(), 1.0),
            ("eta_sys".to_string(), 0.16),
        ]
        .into();
        assert_eq!(
            serde_json::to_string(&metrics_json(&m)).unwrap(),
            r#"{"eta_sys":0.16,"full_expansion_reached":1,"steps":1920}"#
        );
        assert_eq!(metric_cell(1.0), "1");
        assert_eq!(metric_cell(0.0), "0");
        assert_eq!(metric_cell(0.25), "0.25");
        assert_eq!(metric_json(f64::NAN), serde_json::Value::Null);
    }

    /// `results_units.json` names the unit of every column of the table, the metrics' too
    /// (their column names carry none).
    #[test]
    fn units_file_names_every_column() {
        let (vars, results) = sample();
        let dir = std::env::temp_dir().join(format!("fp-sweep-units-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(RESULTS_UNITS);
        write_units(&p, &vars, &results).unwrap();
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        let csv = dir.join(RESULTS_CSV);
        write_csv(&csv, &vars, &results).unwrap();
        let header = std::fs::read_to_string(&csv).unwrap();
        let header = header.lines().next().unwrap();
        let cols: BTreeSet<&str> = j.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(cols, header.split(',').collect::<BTreeSet<_>>());
        assert_eq!(j["piston.mass [kg]"], "kg");
        assert_eq!(j["eta_sys"], "-");
        // every metric a compressor reports has a unit (peak_gas_force had none)
        for k in freepiston::evaluate::fpc_metric_names() {
            assert!(metric_unit_text(&k).is_some(), "{k}");
        }
        for k in freepiston::evaluate::hcci_metric_names() {
            assert!(metric_unit_text(&k).is_some(), "{k}");
        }
        assert!(j["case"].is_null());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn parquet_round_trip() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        use parquet::record::Field;
        let (vars, results) = sample();
        let dir = std::env::temp_dir().join(format!("fp-sweep-pq-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("r.parquet");
        write_parquet(&p, &vars, &results).unwrap();
        let reader = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
        assert_eq!(reader.metadata().file_metadata().num_rows(), 2);
        let rows: Vec<Vec<(String, Field)>> = reader
            .get_row_iter(None)
            .unwrap()
            .map(|r| {
                r.unwrap()
                    .get_column_iter()
                    .map(|(n, f)| (n.clone(), f.clone()))
                    .collect()
            })
            .collect();
        let names: Vec<&str> = rows[0].iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "case",
                "piston.mass [kg]",
                "status",
                "error",
                "a.b",
                "eta_sys"
            ]
        );
        assert_eq!(rows[0][0].1, Field::Long(0));
        assert_eq!(rows[0][1].1, Field::Double(0.2));
        assert_eq!(rows[0][2].1, Field::Str("ok".into()));
        assert_eq!(rows[0][3].1, Field::Null);
        assert_eq!(rows[0][4].1, Field::Double(1.5));
        assert_eq!(rows[1][2].1, Field::Str("failed".into()));
        assert_eq!(
            rows[1][3].1,
            Field::Str("non-physical state, \"quoted\"".into())
        );
        assert_eq!(rows[1][4].1, Field::Null);
        assert_eq!(rows[1][5].1, Field::Double(0.1));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn csv_has_units_and_empty_missing_values() {
        let (vars, results) = sample();
        let dir = std::env::temp_dir().join(format!("fp-sweep-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("r.csv");
        write_csv(&p, &vars, &results).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[0], "case,piston.mass [kg],status,error,a.b,eta_sys");
        assert_eq!(lines[1], "0,0.2,ok,,1.5,0.16");
        assert_eq!(
            lines[2],
            "1,0.3,failed,\"non-physical state, \"\"quoted\"\"\",,0.1"
        );
        // a whole-number field is written as an integer, not "3.0"
        let mut counted = vars.clone();
        counted[0].integer = true;
        let mut rs = results.clone();
        rs[0].inputs = vec![3.0];
        write_csv(&p, &counted, &rs).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        assert!(t.lines().nth(1).unwrap().starts_with("0,3,ok,"), "{t}");
        // an input is written in full, as the case ran with it (the grid's values lie on 12
        // significant digits, spec.rs): a value off them is not rounded away
        let mut rs = results.clone();
        rs[0].inputs = vec![2884499.1406148183];
        write_csv(&p, &vars, &rs).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        assert!(
            t.lines()
                .nth(1)
                .unwrap()
                .starts_with("0,2884499.1406148183,ok,"),
            "{t}"
        );
        // a whole-number metric (a count, a flag) likewise, and -0.0 as 0
        let mut rs = results.clone();
        rs[0].metrics.insert("eta_sys".into(), 781.0);
        rs[0].metrics.insert("a.b".into(), -0.0);
        write_csv(&p, &vars, &rs).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        assert_eq!(t.lines().nth(1).unwrap(), "0,0.2,ok,,0,781", "{t}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A metric no case measured (every run stopped before it) still has its column, empty,
    /// so a sweep's tables keep their columns whatever its cases did.
    #[test]
    fn a_metric_no_case_measured_keeps_its_empty_column() {
        let (vars, mut results) = sample();
        for r in &mut results {
            r.unmeasured.insert("frequency_hz".into());
        }
        let dir = std::env::temp_dir().join(format!("fp-sweep-um-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("r.csv");
        write_csv(&p, &vars, &results).unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(
            lines[0],
            "case,piston.mass [kg],status,error,a.b,eta_sys,frequency_hz"
        );
        assert_eq!(lines[1], "0,0.2,ok,,1.5,0.16,");
        // the journal keeps what was unmeasured, for a resumed sweep's tables
        let line = serde_json::to_string(&results[1]).unwrap();
        let back: CaseResult = serde_json::from_str(&line).unwrap();
        assert_eq!(back, results[1]);
        // and a journal line of an earlier release, without the field, still reads
        let old = r#"{"case":3,"inputs":[0.25],"status":"ok","metrics":{"eta_sys":0.2}}"#;
        let back: CaseResult = serde_json::from_str(old).unwrap();
        assert!(back.unmeasured.is_empty() && back.metric("eta_sys") == Some(0.2));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn journal_drops_a_line_cut_short() {
        let (_, results) = sample();
        let dir = std::env::temp_dir().join(format!("fp-sweep-j-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::remove_file(dir.join(JOURNAL)).ok();
        let mut j = Journal::open(&dir).unwrap();
        j.append(&results[0]).unwrap();
        j.append(&results[1]).unwrap();
        j.append(&results[0]).unwrap(); // a repeat is dropped
        drop(j);
        let mut f = OpenOptions::new()
            .append(true)
            .open(dir.join(JOURNAL))
            .unwrap();
        f.write_all(b"{\"case\":7,\"inp").unwrap();
        drop(f);
        let r = read_journal(&dir, |_| true).unwrap();
        assert_eq!(r.cases, results);
        assert_eq!((r.dropped, r.foreign), (2, 0));
        // rewritten clean: appending continues on a fresh line
        let again = read_journal(&dir, |_| true).unwrap();
        assert_eq!((again.cases.len(), again.dropped), (2, 0));
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A journal open for a running sweep is locked: a second sweep into the folder is
    /// refused while the first holds it, and may go on once it is closed.
    #[test]
    fn a_journal_in_use_is_refused_to_a_second_sweep() {
        let dir = std::env::temp_dir().join(format!("fp-sweep-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = Journal::open(&dir).unwrap();
        let e = Journal::open(&dir)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("in use by another sweep"), "{e}");
        drop(first);
        assert!(Journal::open(&dir).is_ok());
        // a fresh sweep creates its journal exclusively: the second of two is refused
        std::fs::remove_file(dir.join(JOURNAL)).unwrap();
        let first = Journal::create(&dir).unwrap();
        let e = Journal::create(&dir)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("in use by another sweep"), "{e}");
        drop(first);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A line for a case with other inputs (a journal edited by hand) is foreign: it stays in
    /// the journal but does not take the case's place, so the sweep's own line for that case,
    /// appended after it, is the one read, on this resume and every later one.
    #[test]
    fn a_foreign_line_does_not_hide_the_case_it_names() {
        let (_, results) = sample();
        let dir = std::env::temp_dir().join(format!("fp-sweep-jf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::remove_file(dir.join(JOURNAL)).ok();
        let mut other = results[0].clone();
        other.inputs = vec![9.0; other.inputs.len()];
        let mut j = Journal::open(&dir).unwrap();
        j.append(&other).unwrap();
        j.append(&results[0]).unwrap();
        j.append(&results[1]).unwrap();
        drop(j);
        let ours = |r: &CaseResult| {
            results
                .iter()
                .any(|c| c.case == r.case && c.inputs == r.inputs)
        };
        for _ in 0..2 {
            let r = read_journal(&dir, ours).unwrap();
            assert_eq!(r.cases, results);
            assert_eq!((r.dropped, r.foreign), (0, 1));
        }
        let text = std::fs::read_to_string(dir.join(JOURNAL)).unwrap();
        assert_eq!(text.lines().count(), 3, "the foreign line is kept: {text}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
