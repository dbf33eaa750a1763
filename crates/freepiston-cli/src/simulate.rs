//! `freepiston simulate`: run a scenario and write `summary.json`, `timeseries.csv`,
//! `events.csv`, `shots.csv` (repeated shots) and PNG/SVG plots into the output folder.
//!
//! Before it writes, it removes the files of an earlier `simulate` into the same folder (only
//! the names it writes itself, see [`OUTPUT_TABLES`], [`plots::FIGURES`] and
//! [`crate::hcci_report::FIGURES`]; other files and the folder stay), so that no result of an
//! earlier run is left beside the new ones.
//!
//! It writes the small, valuable files first (`summary.json`, `shots.csv`, `cycles.csv`,
//! `events.csv`, `restart.toml`), then prints the console report, then the time series and the
//! plots ([`Outputs`]): a file that cannot be written is named with why at the end, what it
//! left of itself removed, and costs itself alone (exit 1). A span of more than [`THIN_ABOVE`]
//! recorded steps is written thinned ([`thinned`]) unless `--every-step`.

use std::path::{Path, PathBuf};

use clap::Args as ClapArgs;
use freepiston::fpc::{self, FpcRun, ShotMetrics};
use freepiston::network::EventRecord;
use freepiston::scenario::{presets, ScenarioError};
use freepiston::solver::RunOutput;
use freepiston::timeseries::Columns;
use freepiston::Scenario;
use freepiston_analysis::riofrio_barth::{FpcAnalysis, FpcDesign};
use freepiston_report::{write_csv_rows, write_figure, Figure, ReportError, Table};
use serde_json::{json, Value};

use crate::hcci_analyses::bad;
use crate::{plots, Failure};

/// Arguments of `simulate`.
#[derive(ClapArgs, Debug)]
// one of FILE and --preset, as the usage line shows (`<FILE|--preset <PRESET>>`); neither is
// told `crate::NO_SCENARIO`
#[command(group(crate::scenario_group()))]
pub struct Args {
    /// A scenario file (TOML).
    file: Option<PathBuf>,
    /// A built-in scenario (see `freepiston presets`).
    #[arg(long)]
    preset: Option<String>,
    /// Output folder (created if missing; files of an earlier run into it are replaced).
    /// Required, except with --print-scenario.
    #[arg(long, value_name = "DIR", required_unless_present = "print_scenario")]
    out: Option<PathBuf>,
    /// Print the scenario as an editable TOML file and exit (to save it, redirect:
    /// `> my.toml`; it writes no folder, so it takes no --out).
    #[arg(long, conflicts_with_all = ["out", "shots"])]
    print_scenario: bool,
    /// Override the number of shots.
    #[arg(long, value_parser = crate::count)]
    shots: Option<usize>,
    /// Write the whole HCCI run, from its start, to timeseries.csv and the piston and reed
    /// plots (by default the last five cycles, the limit cycle; the start-up is the fragile
    /// part of a design, worth seeing). The preset's whole run is ~5300 rows, ~9 MB of CSV.
    #[arg(long)]
    whole_run: bool,
    /// Rows per solver step in timeseries.csv: the step's own and N − 1 points inside it, on
    /// the step's cubic Hermite interpolant from its end states and derivatives (as the
    /// figures are drawn), for a trace or a ∮p dV finer than the steps (up to 64)
    /// [default: 1, the steps alone].
    #[arg(long, value_name = "N", value_parser = crate::count)]
    points_per_step: Option<usize>,
    /// Write every recorded step to timeseries.csv, however many: by default a run of more
    /// than 200 000 steps in the written span (a run that used up its simulation.max_steps,
    /// say) writes every n-th step, about 50 000 rows with the first, the last and every
    /// event's state (summary.json's timeseries_stride is n). The plots are drawn from those
    /// rows either way.
    #[arg(long)]
    every_step: bool,
    /// Print only errors.
    #[arg(long)]
    quiet: bool,
}

/// The tables `simulate` writes, over both kinds of scenario (the figures are listed by their
/// writers).
pub const OUTPUT_TABLES: &[&str] = &[
    "summary.json",
    "timeseries.csv",
    "events.csv",
    "shots.csv",
    "cycles.csv",
];

/// Every file name `simulate` may write into its output folder, for either kind of scenario.
pub fn output_files() -> Vec<String> {
    let mut names: Vec<String> = OUTPUT_TABLES
        .iter()
        .chain(crate::hcci_report::TABLES)
        .map(|t| t.to_string())
        .collect();
    for f in plots::FIGURES.iter().chain(crate::hcci_report::FIGURES) {
        names.push(format!("{f}.png"));
        names.push(format!("{f}.svg"));
    }
    names.sort();
    names.dedup();
    names
}

/// An output of an earlier run that could not be removed.
#[derive(Debug, thiserror::Error)]
#[error("cannot remove {} (written by an earlier run): {source}", path.display())]
pub struct StaleOutputError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: std::io::Error,
}

/// Remove from `out` the files an earlier `simulate` wrote there ([`output_files`]; a
/// directory of such a name, other files and the folder itself are left alone), except
/// `keep`, the file this run reads its scenario from (`simulate DIR/restart.toml --out DIR`
/// must not lose its input when the run writes no new one). Returns the names removed,
/// sorted.
pub fn remove_earlier_outputs(
    out: &Path,
    keep: Option<&Path>,
) -> Result<Vec<String>, StaleOutputError> {
    let keep = keep.and_then(|k| k.canonicalize().ok());
    let mut removed = Vec::new();
    for name in output_files() {
        let path = out.join(&name);
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.is_dir() || (keep.is_some() && path.canonicalize().ok() == keep) {
            continue;
        }
        match std::fs::remove_file(&path) {
            Ok(()) => removed.push(name),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => return Err(StaleOutputError { path, source }),
        }
    }
    Ok(removed)
}

/// The files in `out` that look like another command's results (tables, figures, JSON: an
/// analysis's `leakage_trace.csv`, an optimisation's `optimum.json`) and are none of the
/// names `simulate` writes ([`output_files`]), sorted. A scenario file kept there (`.toml`)
/// is not counted.
fn other_outputs(out: &Path) -> Vec<String> {
    let ours = output_files();
    let mut found: Vec<String> = std::fs::read_dir(out)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| {
            let ext = n.rsplit_once('.').map_or("", |(_, e)| e);
            matches!(ext, "csv" | "png" | "svg" | "json" | "parquet") && !ours.contains(n)
        })
        .collect();
    found.sort();
    found
}

/// Remove the earlier run's files just before this run writes its own; after writing, report
/// (unless quiet) those of them this run did not write again.
struct Fresh<'a> {
    out: &'a Path,
    removed: Vec<String>,
    /// The run's scenario file, when it is one of the names this run writes in `out` (a
    /// `restart.toml` continued in its own folder), with its text as read.
    input: Option<(PathBuf, String)>,
}

impl<'a> Fresh<'a> {
    fn clear(out: &'a Path, file: Option<&Path>, text: &str) -> Result<Self, Failure> {
        let removed = remove_earlier_outputs(out, file).map_err(Failure::run)?;
        let input = file.filter(|f| {
            let ours = output_files();
            f.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| ours.iter().any(|o| o == n))
                && f.canonicalize().ok()
                    == f.file_name().and_then(|n| out.join(n).canonicalize().ok())
        });
        Ok(Self {
            out,
            removed,
            input: input.map(|f| (f.to_path_buf(), text.to_string())),
        })
    }

    /// The removed files that this run has not written again.
    fn gone(&self) -> Vec<&str> {
        self.removed
            .iter()
            .filter(|n| !self.out.join(n).exists())
            .map(String::as_str)
            .collect()
    }

    fn note(&self, quiet: bool) {
        if quiet {
            return;
        }
        if let Some((file, text)) = &self.input {
            let now = std::fs::read_to_string(file).ok();
            if now.as_deref() == Some(text.as_str()) {
                eprintln!(
                    "note: {}, this run's scenario, is kept as it was (the run wrote no new one)",
                    file.display()
                );
            } else {
                eprintln!(
                    "note: {}, this run's scenario, is replaced by this run's own (its state where this run left off)",
                    file.display()
                );
            }
        }
        let gone = self.gone();
        if !gone.is_empty() {
            eprintln!(
                "note: removed {} file{} of an earlier run from {} that this run does not write: {}",
                gone.len(),
                if gone.len() == 1 { "" } else { "s" },
                self.out.display(),
                gone.join(", ")
            );
        }
        let others = other_outputs(self.out);
        if !others.is_empty() {
            const SHOWN: usize = 6;
            let more = others.len().saturating_sub(SHOWN);
            eprintln!(
                "note: {} also holds {} result file{} this run did not write (another command's; left as they are): {}{}",
                self.out.display(),
                others.len(),
                if others.len() == 1 { "" } else { "s" },
                others[..others.len().min(SHOWN)].join(", "),
                if more > 0 { format!(" and {more} more") } else { String::new() }
            );
        }
    }
}

fn scenario_text(a: &Args) -> Result<(String, String), Failure> {
    match (&a.file, &a.preset) {
        (Some(f), None) => std::fs::read_to_string(f)
            .map(|t| (t, f.display().to_string()))
            .map_err(|e| Failure::input(format!("cannot read {}: {e}", f.display()))),
        (None, Some(p)) => presets::find(p)
            .map(|p| (p.toml.to_string(), format!("preset {}", p.name)))
            .map_err(Failure::input),
        _ => Err(Failure::input(crate::NO_SCENARIO)),
    }
}

/// The most rows per step `--points-per-step` takes: 64 make the preset's five cycles of
/// timeseries.csv some 70 000 rows (~120 MB), past which a finer trace is better had from the
/// solver's tolerance than from more interpolated points.
pub const MAX_POINTS_PER_STEP: usize = 64;

/// Recorded steps of a written span above which `timeseries.csv` is thinned (unless
/// `--every-step`) and the plots are drawn from the thinned rows: the normal runs record a few
/// hundred to a few thousand (the `tian2009` preset's whole run ~5300), while a run that used
/// up the compressor's default `simulation.max_steps` (2 000 000) wrote 1.58 GB of CSV and a
/// 15 MB SVG, and took 14.7 GB of memory to draw it.
pub const THIN_ABOVE: usize = 200_000;

/// About the rows a thinned time series keeps (every n-th step, n = steps / this, rounded up),
/// besides the first and last and every event's state.
pub const THIN_TO: usize = 50_000;

/// The rows of a long time series that are kept ([`thinned`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Thinning {
    /// Every `stride`-th recorded step is kept.
    pub stride: usize,
    /// The recorded steps of the span.
    pub steps: usize,
    /// The indices kept, ascending: every `stride`-th, the first and the last, and each
    /// event's state (of every `event_stride`-th event).
    pub rows: Vec<usize>,
    /// Every `event_stride`-th event's state is kept (and the last's): 1 but for a span of
    /// more events than [`THIN_TO`], such as a piston chattering on its stop, whose event rows
    /// would otherwise be the whole series (a spring typo's 250 000 impacts in 0.2 µs wrote
    /// half a million rows and 780 MB).
    pub event_stride: usize,
}

/// The rows kept of a span of `times.len()` recorded steps, or `None` when it has at most
/// [`THIN_ABOVE`]: every n-th (n = steps / [`THIN_TO`], rounded up), the first and the last,
/// and the records at each event's time (the event's state, or the two steps either side of
/// an event between them).
pub(crate) fn thinned(times: &[f64], events: &[EventRecord]) -> Option<Thinning> {
    let n = times.len();
    if n <= THIN_ABOVE {
        return None;
    }
    let stride = n.div_ceil(THIN_TO);
    let mut rows: Vec<usize> = (0..n).step_by(stride).collect();
    rows.push(n - 1);
    let event_stride = events.len().div_ceil(THIN_TO).max(1);
    let kept = events
        .iter()
        .step_by(event_stride)
        .chain(events.last().filter(|_| event_stride > 1));
    for e in kept {
        let i = times.partition_point(|&t| t < e.time);
        let mut j = i;
        while j < n && times[j] == e.time {
            rows.push(j);
            j += 1;
        }
        if j == i {
            // (an event between two records: both)
            rows.extend([i.saturating_sub(1), i.min(n - 1)]);
        }
    }
    rows.sort_unstable();
    rows.dedup();
    Some(Thinning {
        stride,
        steps: n,
        rows,
        event_stride,
    })
}

/// The rows `rows` of the columns `c`.
pub(crate) fn pick_rows(c: &Columns, rows: &[usize]) -> Columns {
    Columns {
        names: c.names.clone(),
        data: c
            .data
            .iter()
            .map(|d| rows.iter().map(|&i| d[i]).collect())
            .collect(),
    }
}

/// The records `rows` of `o`, with its events (for a time series that keeps some of them).
pub(crate) fn pick_records(o: &RunOutput, rows: &[usize]) -> RunOutput {
    RunOutput {
        times: rows.iter().map(|&i| o.times[i]).collect(),
        states: rows.iter().map(|&i| o.states[i].clone()).collect(),
        modes: rows.iter().map(|&i| o.modes[i].clone()).collect(),
        events: o.events.clone(),
        stop_reason: o.stop_reason.clone(),
        failure: None,
        stats: Default::default(),
        wall_time: 0.0,
        samples: Vec::new(),
    }
}

/// What the console and `summary.json` say of a thinned `timeseries.csv`.
pub(crate) fn thinning_note(t: &Thinning, what: &str, every_step: bool) -> String {
    if every_step {
        format!(
            "{what} recorded {} steps: timeseries.csv has every one of them (--every-step), the plots are drawn from every {} (about {} points)",
            t.steps,
            ordinal(t.stride),
            t.rows.len()
        )
    } else {
        let events = if t.event_stride > 1 {
            format!(
                "every {} event's state (of so many events; events.csv lists them all)",
                ordinal(t.event_stride)
            )
        } else {
            "every event's state".to_string()
        };
        format!(
            "{what} recorded {} steps: timeseries.csv has every {} of them, {} rows with the first, the last and {events} (summary.json's timeseries_stride), and the plots are drawn from those; --every-step writes them all",
            t.steps,
            ordinal(t.stride),
            t.rows.len()
        )
    }
}

/// `n` as an ordinal ("2nd", "40th", "101st").
pub(crate) fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// The files of one run, written one at a time into its folder: a file that cannot be written
/// is named with the reason, what it left of itself is removed (an incomplete file must not
/// pass for a result), and the others are still written; [`Outputs::error`] names every file
/// that failed at the end.
pub(crate) struct Outputs<'a> {
    out: &'a Path,
    /// The files written, in order.
    written: Vec<String>,
    /// The files that could not be written, with why.
    failed: Vec<(String, String)>,
}

impl<'a> Outputs<'a> {
    pub(crate) fn new(out: &'a Path) -> Self {
        Self {
            out,
            written: Vec::new(),
            failed: Vec::new(),
        }
    }

    /// Write the file `name` with `write` (given its path); returns whether it was written.
    pub(crate) fn file<E: std::fmt::Display>(
        &mut self,
        name: &str,
        write: impl FnOnce(&Path) -> Result<(), E>,
    ) -> bool {
        let path = self.out.join(name);
        match write(&path) {
            Ok(()) => {
                self.written.push(name.to_string());
                true
            }
            Err(e) => {
                let why = format!("{e}{}", remove_incomplete(&path));
                self.failed.push((name.to_string(), why));
                false
            }
        }
    }

    /// Write a table with [`freepiston_report`]'s writers (the reason told without the path,
    /// which the list of failures names).
    pub(crate) fn table(
        &mut self,
        name: &str,
        write: impl FnOnce(&Path) -> Result<(), ReportError>,
    ) -> bool {
        self.file(name, |p| write(p).map_err(|e| report_reason(&e)))
    }

    /// Write `text` to the file `name`.
    pub(crate) fn text(&mut self, name: &str, text: &str) -> bool {
        self.file(name, |p| std::fs::write(p, text))
    }

    /// Write `summary` as `summary.json`.
    pub(crate) fn summary(&mut self, summary: &Value) -> bool {
        match serde_json::to_string_pretty(summary) {
            Ok(text) => self.text("summary.json", &text),
            Err(e) => {
                self.failed.push(("summary.json".into(), e.to_string()));
                false
            }
        }
    }

    /// Write the figure `fig` as `stem.png` and `stem.svg`.
    pub(crate) fn figure(&mut self, stem: &str, fig: &Figure) -> bool {
        let (png, svg) = (format!("{stem}.png"), format!("{stem}.svg"));
        match write_figure(fig, &self.out.join(stem)) {
            Ok(_) => {
                self.written.extend([png, svg]);
                true
            }
            // (nothing to draw, as the figure of a span without a finite value: no file is
            // missing, none is left)
            Err(e @ ReportError::EmptyData { .. }) => {
                eprintln!("warning: {png} and {svg} are not drawn: {e}");
                false
            }
            Err(e) => {
                // the file the error is of (the PNG is written first: an SVG that failed
                // leaves a complete PNG, which is kept); an error of no file of its own (no
                // data to draw) is told of both
                let at = match &e {
                    ReportError::Io { path, .. } | ReportError::Plot { path, .. } => path
                        .file_name()
                        .and_then(|n| n.to_str())
                        .map(str::to_string),
                    _ => None,
                };
                match at {
                    Some(name) if name == svg => {
                        self.written.push(png);
                        let why = format!(
                            "{}{}",
                            report_reason(&e),
                            remove_incomplete(&self.out.join(&svg))
                        );
                        self.failed.push((svg, why));
                    }
                    Some(name) if name == png => {
                        let why = format!(
                            "{}{}",
                            report_reason(&e),
                            remove_incomplete(&self.out.join(&png))
                        );
                        self.failed.push((format!("{png} and {svg}"), why));
                    }
                    _ => self
                        .failed
                        .push((format!("{png} and {svg}"), report_reason(&e))),
                }
                false
            }
        }
    }

    /// Whether `name` was written.
    pub(crate) fn wrote(&self, name: &str) -> bool {
        self.written.iter().any(|w| w == name)
    }

    /// The console's line of what was written and what was not, when some file was not.
    pub(crate) fn wrote_line(&self) -> String {
        let failed: Vec<&str> = self.failed.iter().map(|(f, _)| f.as_str()).collect();
        if self.written.is_empty() {
            format!(
                "  wrote nothing into {}; not written: {} (see the error below)",
                self.out.display(),
                failed.join(", ")
            )
        } else {
            format!(
                "  wrote {}: {}; not written: {} (see the error below)",
                self.out.display(),
                self.written.join(", "),
                failed.join(", ")
            )
        }
    }

    /// Whether every file was written.
    pub(crate) fn all_written(&self) -> bool {
        self.failed.is_empty()
    }

    /// When some file could not be written: `summary.json` written again (if it was written)
    /// with them in `unwritten_files`, so that the folder says what it lacks.
    pub(crate) fn record_in_summary(&mut self, summary: &mut Value) {
        if self.failed.is_empty() {
            return;
        }
        summary["unwritten_files"] = Value::Array(
            self.failed
                .iter()
                .map(|(file, why)| json!({ "file": file, "error": why }))
                .collect(),
        );
        if !self.wrote("summary.json") {
            return;
        }
        // (through a file beside it, renamed over it: a failure leaves the first one whole)
        let path = self.out.join("summary.json");
        let part = self.out.join(".summary.json.part");
        let rewritten = serde_json::to_string_pretty(summary)
            .map_err(std::io::Error::other)
            .and_then(|text| std::fs::write(&part, text))
            .and_then(|()| std::fs::rename(&part, &path));
        if let Err(e) = rewritten {
            let _ = std::fs::remove_file(&part);
            eprintln!(
                "warning: {} could not be written again with the files that could not be written (unwritten_files): {e}; it is the one written first, without them",
                path.display()
            );
        }
    }

    /// The error naming every file that could not be written and why, and what was written;
    /// `None` if all were.
    pub(crate) fn error(&self) -> Option<String> {
        if self.failed.is_empty() {
            return None;
        }
        let n = self.failed.len();
        let mut msg = format!(
            "{n} output{} could not be written into {}:",
            if n == 1 { "" } else { "s" },
            self.out.display()
        );
        for (file, why) in &self.failed {
            msg.push_str(&format!("\n  {file}: {why}"));
        }
        msg.push_str(&if self.written.is_empty() {
            "\n  (nothing else was written either)".to_string()
        } else {
            format!("\n  (written: {})", self.written.join(", "))
        });
        Some(msg)
    }
}

/// A writer's error without the path it names (the list of failures names the file).
fn report_reason(e: &ReportError) -> String {
    match e {
        ReportError::Io { source, .. } => source.to_string(),
        ReportError::Csv { source, .. } => source.to_string(),
        ReportError::Plot { message, .. } => message.clone(),
        e => e.to_string(),
    }
}

/// Remove what a failed write left at `path` (an incomplete file; a folder of that name, which
/// the run did not make, is left alone), and say so.
fn remove_incomplete(path: &Path) -> String {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => match std::fs::remove_file(path) {
            Ok(()) => " (the incomplete file was removed)".to_string(),
            Err(e) => format!(
                " (an incomplete file is left there, which could not be removed: {e}; do not use it)"
            ),
        },
        _ => String::new(),
    }
}

/// The error of a run: its failure (`failed`, with where the results are) and the files it
/// could not write, in one message; `None` when neither.
fn run_error(failed: Option<String>, files: &Outputs) -> Option<Failure> {
    match (failed, files.error()) {
        (None, None) => None,
        (Some(f), None) => Some(Failure::run(f)),
        (None, Some(w)) => Some(Failure::run(w)),
        (Some(f), Some(w)) => Some(Failure::run(format!("{f}\nerror: {w}"))),
    }
}

/// Run the command.
pub fn run(a: Args) -> Result<(), Failure> {
    let points_per_step = match a.points_per_step {
        None => 1,
        Some(n) if (1..=MAX_POINTS_PER_STEP).contains(&n) => n,
        Some(n) => {
            return Err(bad(
                "points-per-step",
                n,
                format!("must lie in [1, {MAX_POINTS_PER_STEP}]"),
            ))
        }
    };
    let (text, source) = scenario_text(&a)?;
    if a.print_scenario {
        print!("{text}");
        return Ok(());
    }
    let scenario =
        Scenario::from_toml(&text).map_err(|e| Failure::input(format!("{source}: {e}")))?;
    // an edited copy of a preset, as written (before the command line's own settings such as
    // --shots, which leave the preset the preset)
    let edited = Origin {
        edited: match &scenario {
            Scenario::Fpc(s) => presets::is_edited_copy(&s.name, s),
            Scenario::Hcci(s) => is_edited_hcci_copy(s),
        },
        described_as: described_as(&scenario),
    };
    if !a.quiet {
        for b in freepiston::scenario::bare_numbers(&text, &scenario) {
            eprintln!("note: {b}");
        }
        for (field, why) in scenario.ignored_fields() {
            eprintln!("note: `{field}` is given but not used: {why}");
        }
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out"));
    // An --out that is a file is refused at once; the folder itself is created only once the
    // scenario has been checked in full (its model built), so bad input leaves nothing behind.
    if out.exists() {
        crate::out_folder(&out)?;
        // a sweep's folder holds its cases' results and is resumed from its journal: a run
        // written among them would be neither, and its files could be taken for the sweep's
        if out.join(freepiston_sweep::results::MANIFEST).exists() {
            return Err(Failure::input(format!(
                "--out {}: holds a sweep ({} is there); write the run into a folder of its own, e.g. --out {}",
                out.display(),
                freepiston_sweep::results::MANIFEST,
                out.join("run").display()
            )));
        }
    }
    match scenario {
        Scenario::Fpc(mut s) => {
            if a.whole_run {
                return Err(Failure::input(
                    "--whole-run applies to HCCI engine scenarios (a compressor's shot is \
                     written whole)",
                ));
            }
            if let Some(n) = a.shots {
                s.simulation.shots = n;
                // the field's refusal told as the option's: `--shots = 0: must lie in …`
                s.validate().map_err(|e| match e {
                    ScenarioError::Invalid { path, allowed, .. } if path == "simulation.shots" => {
                        bad("shots", n, allowed)
                    }
                    e => bad("shots", n, e.to_string()),
                })?;
            }
            let model =
                fpc::FpcModel::new(&s).map_err(|e| Failure::input(format!("{source}: {e}")))?;
            crate::out_folder(&out)?;
            if !a.quiet {
                eprintln!(
                    "running {} ({} shot{}) ...",
                    s.name,
                    s.simulation.shots,
                    if s.simulation.shots == 1 { "" } else { "s" }
                );
            }
            let run = fpc::simulate_model(&model);
            let fresh = Fresh::clear(&out, a.file.as_deref(), &text)?;
            // the small, valuable files first, then the console's report, then the time
            // series and the plots: a file that cannot be written costs itself alone
            let mut files = Outputs::new(&out);
            let thinning = run
                .first
                .as_ref()
                .and_then(|(_, o)| thinned(&o.times, &o.events));
            let mut summary = write_fpc_results(&run, &mut files, thinning.as_ref(), a.every_step)?;
            if !a.quiet {
                print_fpc(&run, &summary, edited);
                if let Some(t) = &thinning {
                    eprintln!("note: {}", thinning_note(t, "the shot", a.every_step));
                    if points_per_step > 1 {
                        eprintln!(
                            "note: --points-per-step is not applied to a shot of more than {THIN_ABOVE} steps"
                        );
                    }
                }
            }
            write_fpc_series(
                &run,
                &mut files,
                thinning.as_ref(),
                a.every_step,
                points_per_step,
                a.quiet,
            );
            files.record_in_summary(&mut summary);
            if !a.quiet {
                println!("{}", fpc_wrote_line(&summary, &out, &files));
            }
            fresh.note(a.quiet);
            let failed = run.failure.as_ref().map(|e| {
                format!(
                    "the simulation failed: {e}\n  (the results computed before the failure are in {})",
                    out.display()
                )
            });
            if let Some(f) = run_error(failed, &files) {
                return Err(f);
            }
        }
        Scenario::Hcci(s) => {
            if a.shots.is_some() {
                return Err(Failure::input(
                    "--shots applies to free-piston-compressor scenarios",
                ));
            }
            // the model first (it checks every input), then the folder, then the run: bad input
            // leaves nothing behind, and a folder that cannot be made is known before the run
            freepiston::hcci::HcciModel::new(&s)
                .map_err(|e| Failure::input(format!("{source}: {e}")))?;
            crate::out_folder(&out)?;
            if !a.quiet {
                eprintln!(
                    "running {} from its {} to the limit cycle (at most {} cycles) ...",
                    s.name,
                    if s.restart.is_some() {
                        "[restart] state"
                    } else {
                        "start"
                    },
                    s.simulation.max_cycles
                );
            }
            let run = freepiston::hcci::simulate(&s)
                .map_err(|e| Failure::input(format!("{source}: {e}")))?;
            let net = run
                .model
                .network()
                .map_err(|e| Failure::input(format!("{source}: {e}")))?;
            let fresh = Fresh::clear(&out, a.file.as_deref(), &text)?;
            // the small, valuable files first, then the console's report, then the time
            // series and the plots: a file that cannot be written costs itself alone
            let mut files = Outputs::new(&out);
            let mut results = crate::hcci_report::write_results(
                &run,
                &net,
                &mut files,
                a.whole_run,
                a.every_step,
            )?;
            if !a.quiet {
                crate::hcci_report::print(&run, &results.summary, edited);
                if let Some(t) = results.thinning() {
                    let span = if a.whole_run {
                        "the run"
                    } else {
                        "the span from timeseries_from"
                    };
                    eprintln!("note: {}", thinning_note(t, span, a.every_step));
                    if points_per_step > 1 {
                        eprintln!(
                            "note: --points-per-step is not applied to a span of more than {THIN_ABOVE} steps"
                        );
                    }
                }
            }
            crate::hcci_report::write_series(
                &run,
                &net,
                &results,
                &mut files,
                a.every_step,
                points_per_step,
                a.quiet,
            );
            files.record_in_summary(&mut results.summary);
            if !a.quiet {
                println!(
                    "{}",
                    crate::hcci_report::wrote_line(
                        &run,
                        &results.summary,
                        &out,
                        a.whole_run,
                        &files
                    )
                );
            }
            fresh.note(a.quiet);
            // an engine that stopped running has no operating point to report: exit 1, as a
            // sweep counts such a case failed (a run cut off by its limits is a result, exit 0,
            // once it has completed a cycle)
            use freepiston::hcci::RunStatus as St;
            let failed = match &run.failure {
                Some(e) => Some(format!(
                    "the simulation failed: {e}\n  (the results computed before the failure are in {})",
                    out.display()
                )),
                None if matches!(
                    run.status,
                    St::Misfire | St::HitHead | St::FailedToReturn | St::Stalled
                ) =>
                {
                    let at = run
                        .status_cycle
                        .map_or(String::new(), |c| format!(" at cycle {c}"));
                    Some(format!(
                        "the engine did not reach a limit cycle: {}{at}\n  (the run up to there is in {})",
                        run.status.as_str(),
                        out.display()
                    ))
                }
                // no cycle completed before the run's limit: no operating point either (its
                // warning, in summary.json and above, says what is written and what to raise)
                None if crate::hcci_report::no_cycle_completed(&run) => Some(format!(
                    "no engine cycle completed before {} ended the run ({} simulated), so it has \
                     no cycle metrics (null in summary.json); raise it\n  (the run up to there, \
                     its time series and events, is in {})",
                    match run.status {
                        St::CycleLimit => "simulation.max_cycles",
                        _ => "simulation.end_time",
                    },
                    freepiston_units::format_si(
                        run.simulated_time,
                        freepiston_units::Dimension::TIME
                    ),
                    out.display()
                )),
                None => None,
            };
            if let Some(f) = run_error(failed, &files) {
                return Err(f);
            }
        }
    }
    Ok(())
}

/// Where a scenario's name and description come from, for the console's first line
/// ([`print_header`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Origin {
    /// Named like a preset, and differs from it.
    pub edited: bool,
    /// The preset whose description this scenario, named otherwise, kept while it differs
    /// from that preset ([`described_as`]).
    pub described_as: Option<&'static str>,
}

/// The preset whose description a scenario named otherwise kept while differing from the
/// preset in its design: a copy made with `--print-scenario`, renamed and edited, still
/// described itself as "M = 250 g, Ae = 5.07 cm^2 … Ps = 653 kPa" at 33 mm bores and 900 kPa.
/// (A renamed copy that changed nothing else is described rightly, and `None`.)
pub fn described_as(scenario: &Scenario) -> Option<&'static str> {
    let (name, description) = match scenario {
        Scenario::Fpc(s) => (&s.name, &s.description),
        Scenario::Hcci(s) => (&s.name, &s.description),
    };
    if description.trim().is_empty() {
        return None;
    }
    presets::PRESETS
        .iter()
        .filter(|p| p.name != name.as_str())
        .find(|p| match (presets::load(p.name), scenario) {
            (Ok(Scenario::Fpc(ps)), Scenario::Fpc(s)) if &ps.description == description => {
                let mut renamed = s.clone();
                renamed.name = p.name.to_string();
                presets::is_edited_copy(p.name, &renamed)
            }
            (Ok(Scenario::Hcci(ps)), Scenario::Hcci(s)) if &ps.description == description => {
                let mut renamed = s.clone();
                renamed.name = p.name.to_string();
                is_edited_hcci_copy(&renamed)
            }
            _ => false,
        })
        .map(|p| p.name)
}

/// Whether an HCCI scenario named like a preset differs from it in its engine: a `[restart]`
/// table starts the same engine elsewhere and is no edit of it.
pub fn is_edited_hcci_copy(s: &freepiston::scenario::HcciScenario) -> bool {
    let mut engine = s.clone();
    engine.restart = None;
    presets::is_edited_copy(&engine.name, &engine)
}

fn io<E: std::fmt::Display>(e: E) -> Failure {
    Failure::run(e)
}

/// The closed forms evaluated with this model's gas values, for comparison with the simulation,
/// with the warnings of those of their efficiencies that fall outside [0, 1]
/// ([`closed_form_range_warnings`]).
fn closed_form(run: &FpcRun) -> Option<(Value, Vec<String>)> {
    let m = &run.model;
    let s = &m.scenario;
    let t_amb = s.ambient.temperature.si;
    let gamma = m.air_medium.gamma(&m.air, t_amb);
    let r_e = m.combustion_medium.gas_constant(&m.products);
    // T_AFT of the closed forms is the temperature of the burned charge at the start of the
    // expansion (m_e0 = P_e0 V_e0/(R_e T_AFT)): a burned start's given initial_temperature,
    // else the flame temperature the charge burns to
    let t_aft = t_aft_of(m);
    // the constant gamma_e that gives the gas model's expansion work in Eq. 1
    let g_e = fpc::work_equivalent_exponent(
        m.combustion_medium.as_ref(),
        &m.products,
        t_aft.0,
        m.target_pressure,
        s.ambient.pressure.si,
    );
    // The supply pressure: the held one, or the mean over the first shot of a finite reservoir.
    let ps = match s.reservoir.model {
        freepiston::scenario::fpc::ReservoirModel::Held => s.reservoir.pressure.si,
        freepiston::scenario::fpc::ReservoirModel::Finite => {
            let sh = run.shots.first()?;
            0.5 * (sh.reservoir_pressure_start + sh.reservoir_pressure_cooled)
        }
    };
    if ps < 1.05 * s.ambient.pressure.si {
        return None;
    }
    let design = FpcDesign {
        pe0: m.target_pressure,
        ps,
        patm: s.ambient.pressure.si,
        t_amb,
        gamma,
        gamma_e: g_e,
        r_air: m.air_medium.gas_constant(&m.air),
        r_e,
        r_mix: m.combustion_medium.gas_constant(&m.charge),
        t_aft: t_aft.0,
        e: m.lhv / (1.0 + m.afr_stoich / s.combustion.equivalence_ratio),
        k: 1.0 - m.fuel_fraction(),
    };
    let a = design.analyze().ok()?;
    let mut v = serde_json::to_value(&a).ok()?;
    v["inputs"] = serde_json::to_value(&design).ok()?;
    v["inputs"]["t_aft_source"] = json!(t_aft.1);
    v["inputs"]["ps_source"] = json!(match s.reservoir.model {
        freepiston::scenario::fpc::ReservoirModel::Held => "reservoir.pressure",
        freepiston::scenario::fpc::ReservoirModel::Finite =>
            "mean of the first shot's start and cooled reservoir pressures",
    });
    v["assumptions"] = json!([
        "Eq. 9 match (all kinetic energy into compression and delivery)",
        "full expansion to p_atm"
    ]);
    v["violated_by_shot"] = json!(run
        .shots
        .first()
        .map(|sh| closed_form_violations(run, sh, a.expansion_ratio))
        .unwrap_or_default());
    Some((v, closed_form_range_warnings(CLOSED_FORM, &design, &a)))
}

/// How `simulate` labels the warnings of the closed forms' efficiencies in `warnings` (and
/// prints them under the closed forms' line).
const CLOSED_FORM: &str = "closed-form ";

/// The closed forms' efficiencies that fall outside [0, 1], each with its value and why
/// (`label` before its name: `simulate` says "closed-form ", `analyze fpc` nothing): η_KE
/// (Eq. 2) above 1 where Eq. 1's expansion of the burned charge does more work than the fuel of
/// the charge supplies (a charge too lean to do work, or a given `P_e0` and `T_AFT` hotter than
/// its fuel burns to), and η_conversion and η_sys above 1 with it; η_invest (Eq. 8) below 0
/// where the compressor Eq. 9 matches to that expansion pumps less air than the charge holds
/// (the expansion's work per kilogram of charge, against the work a kilogram of air takes to
/// pump to `P_s`: a `P_e0` near `P_atm`, too lean a charge, a high `P_s`), and η_sys below 0
/// with it. Any other value outside [0, 1] (none the inputs `FpcDesign::analyze` accepts
/// give: η_PE lies in (0, 1/γ)) is named as inconsistent inputs. Empty when all lie within
/// [0, 1].
pub(crate) fn closed_form_range_warnings(
    label: &str,
    d: &FpcDesign,
    a: &FpcAnalysis,
) -> Vec<String> {
    let p = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::PRESSURE);
    // four significant digits, whatever the magnitude (a lean charge's e is a few J/kg)
    let sig = |v: f64| {
        if v != 0.0 && !(1e-3..1e7).contains(&v.abs()) {
            return format!("{v:.3e}");
        }
        let digits = 3 - v.abs().log10().floor().clamp(-3.0, 3.0) as i32;
        format!("{v:.*}", digits.max(0) as usize)
    };
    // Eq. 1's full-expansion work per kilogram of burned charge, Eqs 4a/4b's compression and
    // delivery work per kilogram of air, and the air the matched compressor pumps per
    // kilogram of charge (Eq. 9: m_e0 W = m_c C)
    let work = a.work_per_ve0 / a.charge_density;
    let pump = a.compression_work_per_vc0 * d.r_air * d.t_amb / d.patm;
    let high_ke = format!(
        "Eq. 1's full expansion of the burned charge from P_e0 = {} at T_AFT = {:.0} K does {} J per kilogram of charge, more than the chemical energy its fuel supplies (e = {} J/kg, Eq. 3): the work comes from the charge's own pressure and temperature, not from its fuel (a charge too lean to do work, or a P_e0 and T_AFT above what its fuel burns to)",
        p(d.pe0),
        d.t_aft,
        sig(work),
        sig(d.e)
    );
    let low_invest = format!(
        "the expansion does {} J per kilogram of charge (Eq. 1, from P_e0 = {}) and pumping a kilogram of air to P_s = {} takes {} J (Eqs 4a/4b), so the compressor Eq. 9 matches to it pumps {} kg of air per kilogram of charge, less than the k = {} kg of air the charge holds (Eq. 8: m_c < k m_e0; a P_e0 close to P_atm = {} or a charge too lean to do work does little work, a high P_s costs much): as an air compressor the design is a net consumer",
        sig(work),
        p(d.pe0),
        p(d.ps),
        sig(pump),
        sig(work / pump),
        sig(d.k),
        p(d.patm)
    );
    let checks: [(&str, &str, f64, String, String); 5] = [
        ("eta_ke", "Eq. 2", a.eta_ke, high_ke, String::new()),
        ("eta_pe", "Eq. 7", a.eta_pe, String::new(), String::new()),
        (
            "eta_invest",
            "Eq. 8",
            a.eta_invest,
            String::new(),
            low_invest,
        ),
        (
            "eta_sys",
            "Eq. 10, eta_ke · eta_pe · eta_invest",
            a.eta_sys,
            "with eta_ke above 100 %".to_string(),
            "with eta_invest below 0 %".to_string(),
        ),
        (
            "eta_conversion",
            "eta_ke · eta_pe",
            a.eta_conversion,
            "with eta_ke above 100 %".to_string(),
            String::new(),
        ),
    ];
    checks
        .into_iter()
        .filter(|(_, _, v, _, _)| !(0.0..=1.0).contains(v))
        .map(|(name, eq, v, high, low)| {
            let why = match (v > 1.0, v < 0.0) {
                (true, _) if !high.is_empty() => high,
                (_, true) if !low.is_empty() => low,
                _ => "the closed forms' inputs are inconsistent".to_string(),
            };
            let bound = if v < 0.0 { "below 0 %" } else { "above 100 %" };
            format!("{label}{name} ({eq}) = {:.2} %, {bound}: {why}", v * 100.0)
        })
        .collect()
}

/// How a shot departs from the closed forms' assumptions (Eq. 9's match and full expansion to
/// `p_atm`, Eq. 10): it never reached full expansion (its volume ratio against the
/// closed form's `(P_e0/P_atm)^(1/γ_e)`), it ended short of the compressor head (at under 97 %
/// of the travel: it turned back, the compression taking more than the expansion gave, or
/// `simulation.end_time` or the solver's failure ended it there, [`short_of_the_head`]), or it
/// struck the head with more than 5 % of its peak speed left (the surplus lost at the stop).
/// Empty for a shot the closed forms describe.
fn closed_form_violations(run: &FpcRun, sh: &ShotMetrics, full_ratio: f64) -> Vec<String> {
    let mut v = Vec::new();
    if sh.peak_piston_speed <= AT_REST {
        return vec!["its piston never left its start".to_string()];
    }
    if !sh.full_expansion_reached {
        v.push(match sh.expansion_ratio {
            Some(ratio) => format!(
                "it never reached full expansion (V/V0 = {ratio:.2}; full expansion needs {full_ratio:.2})"
            ),
            // (a shot that ended part-way: its last volume ratio is of part of an expansion)
            None => format!(
                "it had not reached full expansion when it ended (full expansion needs V/V0 = {full_ratio:.2})"
            ),
        });
    }
    match sh.arrival_speed {
        Some(speed) if speed > 0.05 * sh.peak_piston_speed => v.push(format!(
            "it struck the compressor head at {speed:.2} m/s (not matched: the surplus is lost at the stop)"
        )),
        None if sh.stroke_fraction < 0.97 => v.push(short_of_the_head(run, sh)),
        _ => {}
    }
    v
}

/// How a shot that did not reach the compressor head ended, for the closed forms' line (their
/// Eq. 9 match ends the stroke at the head): it turned back at its end position (not matched),
/// or `simulation.end_time` cut it off there (with the setting to raise), or the solver failed
/// there (with the failure), or, with `simulation.until = "end-time"`, the end time found it
/// there (the piston may have turned back before).
fn short_of_the_head(run: &FpcRun, sh: &ShotMetrics) -> String {
    let at = sh.stroke_fraction * 100.0;
    let sim = &run.model.scenario.simulation;
    let end_time =
        || freepiston_units::format_si(sim.end_time_s(), freepiston_units::Dimension::TIME);
    match sh.end_reason.as_str() {
        fpc::END_TIME if sim.until == freepiston::scenario::fpc::Until::StrokeEnd => {
            match run.model.unfinished(sh) {
                Some(fpc::Unfinished::Unburned { burned }) => format!(
                    "it was cut off by simulation.end_time = {} at {at:.1} % of the travel, with {:.0} % of its fuel burned (raise simulation.end_time past the burn)",
                    end_time(),
                    burned * 100.0
                ),
                _ => format!(
                    "it was cut off by simulation.end_time = {} at {at:.1} % of the travel, before its stroke ended (raise simulation.end_time)",
                    end_time()
                ),
            }
        }
        fpc::END_TIME => format!(
            "it was at {at:.1} % of the travel, short of the compressor head, when simulation.end_time = {} ended the shot (simulation.until = \"end-time\")",
            end_time()
        ),
        fpc::END_FAILED => format!(
            "the solver failed at {at:.1} % of the travel, before its stroke ended ({})",
            // (the failed shot is the run's last: its failure is the run's)
            run.failure
                .as_ref()
                .map_or_else(|| "the failure is not known".to_string(), |e| e.to_string())
        ),
        _ => format!("it turned back at {at:.1} % of the travel (not matched)"),
    }
}

/// The start-of-expansion temperature the closed forms take as `T_AFT` [K], with where it
/// comes from: a burned start's given `combustion.initial_temperature`, else the
/// constant-volume adiabatic flame temperature of the charge (`"flame"`).
fn t_aft_of(m: &fpc::FpcModel) -> (f64, &'static str) {
    let given = matches!(
        m.scenario.combustion.initial_temperature,
        Some(freepiston::scenario::quantity::Auto::Given(_))
    );
    if m.burned_start && given {
        (
            m.combustion_initial.temperature,
            "combustion.initial_temperature",
        )
    } else {
        (m.flame_temperature, "flame")
    }
}

/// The run's small, valuable outputs, before the time series and the plots: `summary.json`
/// (with `timeseries_stride` when `thinning` thins the time series), `shots.csv` of repeated
/// shots and the first shot's `events.csv`. A file that cannot be written is left to `files`
/// to tell; returns the summary.
fn write_fpc_results(
    run: &FpcRun,
    files: &mut Outputs,
    thinning: Option<&Thinning>,
    every_step: bool,
) -> Result<Value, Failure> {
    let m = &run.model;
    let mut summary = json!({
        "scenario": m.scenario.name,
        "kind": m.scenario.kind,
        "freepiston_version": env!("CARGO_PKG_VERSION"),
        "status": if run.failure.is_some() { "failed" } else { "ok" },
        "failure": run.failure.as_ref().map(|e| e.to_string()),
        "design": {
            "initial_position": m.x0,
            "combustion_area": m.a_e,
            "compressor_area": m.a_c,
            "stroke": m.stroke,
            "combustion_volume_initial": m.dead_e + m.a_e * m.x0,
            "compressor_volume_initial": m.dead_c + m.a_c * (m.stroke - m.x0),
            "initial_combustion_pressure": m.combustion_initial.pressure,
            "initial_combustion_temperature": m.combustion_initial.temperature,
            "target_pressure": m.target_pressure,
            "flame_temperature": m.flame_temperature,
            "lhv": m.lhv,
            "stoichiometric_afr": m.afr_stoich,
            "reservoir_limit": plots::reservoir_limit(run),
        },
        "units": "SI (Pa, K, m, m^3, kg, J, s); efficiencies are fractions",
    });
    let first = run.shots.first().cloned().unwrap_or_default();
    let top: &ShotMetrics = &first;
    if let Value::Object(o) = serde_json::to_value(top).map_err(io)? {
        for (k, v) in o {
            summary[k] = v;
        }
    }
    summary["warnings"] = json!(fpc_warnings(run));
    if run.shots.len() > 1 {
        let fuel: f64 = run.shots.iter().map(|s| s.fuel_energy).sum();
        let stored: f64 = run.shots.iter().map(|s| s.energy_stored).sum();
        let last = run.shots.last().cloned().unwrap_or_default();
        summary["run"] = json!({
            "shots": run.shots.len(),
            "reservoir_pressure_initial": first.reservoir_pressure_start,
            "reservoir_pressure_final": last.reservoir_pressure_cooled,
            "fuel_energy": fuel,
            "energy_stored": stored,
            // (unmeasured where a shot's own `eta_total` is, a shot that did not finish, or
            // without fuel energy: null)
            "eta_total": run.eta_total(),
            "energy_balance_residual": run.shots.iter().map(|s| s.energy_balance_residual).fold(0.0, f64::max),
            "mass_balance_residual": run.shots.iter().map(|s| s.mass_balance_residual).fold(0.0, f64::max),
            "simulated_time": run.shots.iter().map(|s| s.simulated_time).sum::<f64>(),
            "wall_time": run.shots.iter().map(|s| s.wall_time).sum::<f64>(),
            "steps": run.shots.iter().map(|s| s.steps).sum::<usize>(),
            "rejected_steps": run.shots.iter().map(|s| s.rejected_steps).sum::<usize>(),
            "rhs_evaluations": run.shots.iter().map(|s| s.rhs_evaluations).sum::<usize>(),
        });
        summary["shots"] = serde_json::to_value(&run.shots).map_err(io)?;
        let headers: Vec<String> = [
            "shot",
            "fuel_energy [J]",
            "delivered_mass [kg]",
            "energy_stored [J]",
            "eta_total [-]",
            "eta_invest [-]",
            "eta_sys [-]",
            "reservoir_pressure_start [Pa]",
            "reservoir_pressure_cooled [Pa]",
            "arrival_speed [m/s]",
            // 1 or 0, as every flag of the other tables (cycles.csv, a sweep's results.csv)
            "reached_end [0/1]",
            "end_reason",
            "energy_balance_residual [-]",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let rows: Vec<Vec<String>> = run
            .shots
            .iter()
            .map(|s| {
                vec![
                    s.shot.to_string(),
                    s.fuel_energy.to_string(),
                    s.delivered_mass.to_string(),
                    s.energy_stored.to_string(),
                    s.eta_total
                        .map_or_else(String::new, freepiston_report::format_csv_f64),
                    s.eta_invest
                        .map_or_else(String::new, freepiston_report::format_csv_f64),
                    s.eta_sys
                        .map_or_else(String::new, freepiston_report::format_csv_f64),
                    s.reservoir_pressure_start.to_string(),
                    s.reservoir_pressure_cooled.to_string(),
                    s.arrival_speed.map_or_else(String::new, |v| v.to_string()),
                    u8::from(s.reached_end).to_string(),
                    s.end_reason.clone(),
                    s.energy_balance_residual.to_string(),
                ]
            })
            .collect();
        files.table("shots.csv", |p| write_csv_rows(p, &headers, &rows));
    }
    if let Some((cf, warnings)) = closed_form(run) {
        summary["closed_form"] = cf;
        // (as a shot's efficiencies outside [0, 1] are, in the same list)
        if let Some(w) = summary["warnings"].as_array_mut() {
            w.extend(warnings.into_iter().map(Value::from));
        }
    }
    if let Some(t) = thinning.filter(|_| !every_step) {
        summary["timeseries_stride"] = json!(t.stride);
    }
    if let Some((_, o)) = &run.first {
        summary["events"] = events_json(&o.events);
        files.table("events.csv", |p| write_events_csv(p, &o.events));
    }
    files.summary(&summary);
    Ok(summary)
}

/// The first shot's time series, `timeseries.csv` (`points_per_step` rows per step,
/// [`plots::refined_columns`]; of a long shot every `thinning.stride`-th step, unless
/// `every_step`), and the plots (drawn from the thinned rows of a long shot).
fn write_fpc_series(
    run: &FpcRun,
    files: &mut Outputs,
    thinning: Option<&Thinning>,
    every_step: bool,
    points_per_step: usize,
    quiet: bool,
) {
    let Some((c, o)) = &run.first else {
        return;
    };
    let thin = thinning.map(|t| pick_rows(c, &t.rows));
    let fine = (points_per_step > 1 && thinning.is_none())
        .then(|| plots::refined_columns(run, o, points_per_step))
        .flatten();
    let rows: &Columns = match (&thin, every_step) {
        (Some(t), false) => t,
        _ => fine.as_ref().unwrap_or(c),
    };
    if !quiet && thinning.is_some() && every_step {
        eprintln!(
            "writing timeseries.csv: {} rows (--every-step) ...",
            rows.data.first().map_or(0, Vec::len)
        );
    }
    files.table("timeseries.csv", |p| {
        let mut t = Table::new();
        for (n, d) in rows.names.iter().zip(&rows.data) {
            t.push(n.clone(), d.clone())?;
        }
        t.write_csv(p)
    });
    drop(fine);
    match &thin {
        // (a thinned shot's plots are drawn through its rows alone: a step's interpolant
        // spans one step, not the many between two kept rows)
        Some(t) => plots::write_all(run, t, None, files),
        None => plots::write_all(run, c, Some(o), files),
    }
}

/// Events as `summary.json` lists them: each with its value's unit beside it, and an unused
/// value (a turning point's, a release's) null rather than a 0 a reader could take for one.
pub(crate) fn events_json(events: &[EventRecord]) -> Value {
    Value::Array(
        events
            .iter()
            .map(|e| {
                let unit = event_unit(e.kind);
                json!({
                    "time": e.time,
                    "element": e.element,
                    "kind": e.kind,
                    "value": (!unit.is_empty()).then_some(e.value),
                    "unit": (!unit.is_empty()).then_some(unit),
                })
            })
            .collect(),
    )
}

/// `events.csv`: one row per event, `time [s]`, `element`, `kind`, `value` and its `unit`; an
/// unused value (a turning point's, an ignored combustion's) is an empty cell, as the docs
/// say, not a 0 a reader could take for a speed. (Both kinds of scenario write it.)
pub(crate) fn write_events_csv(path: &Path, events: &[EventRecord]) -> Result<(), ReportError> {
    let rows: Vec<Vec<String>> = events
        .iter()
        .map(|e| {
            let unit = event_unit(e.kind);
            vec![
                e.time.to_string(),
                e.element.clone(),
                serde_json::to_value(e.kind)
                    .map(|v| v.as_str().unwrap_or("").to_string())
                    .unwrap_or_default(),
                if unit.is_empty() {
                    String::new()
                } else {
                    e.value.to_string()
                },
                unit.to_string(),
            ]
        })
        .collect();
    write_csv_rows(
        path,
        &[
            "time [s]".into(),
            "element".into(),
            "kind".into(),
            "value".into(),
            "unit".into(),
        ],
        &rows,
    )
}

/// The unit of an event's value in `events.csv` (the kinds carry different quantities): the
/// body's speed at an end stop, the fuel mass ignited, the level a pressure crossed, a 0/1
/// flag for a port's trapping and opening, none where the value is unused (`Ignored` carries a
/// speed at a stop and nothing at a combustion).
fn event_unit(kind: freepiston::network::EventKind) -> &'static str {
    use freepiston::network::EventKind as K;
    match kind {
        K::Impact | K::Latch => "m/s",
        K::Ignition => "kg",
        K::Crossing => "Pa",
        K::Trapped | K::Opened => "-",
        _ => "",
    }
}

/// What a reader of the shot's figures must know: first, a piston faster than the model holds
/// for ([`fast_piston`]) and an energy audit that does not close ([`open_energy_audit`]), which
/// make every figure of the shot untrustworthy; a shot whose piston never left its start
/// (held by the magnets, [`held_at_start`]); a shot that `simulation.end_time` cut off before
/// its stroke ended (`simulation.until = "stroke-end"`) or before its charge had burned
/// ([`fpc::FpcModel::unfinished`]) has metrics of a partial shot (no delivery yet) and no
/// efficiencies (null); a compressor that
/// cannot reach its delivery pressure ([`unreachable_delivery`]); a shot that delivered no
/// air or very little ([`little_delivery`]).
fn fpc_warnings(run: &FpcRun) -> Vec<String> {
    let sim = &run.model.scenario.simulation;
    let stroke_end = sim.until == freepiston::scenario::fpc::Until::StrokeEnd;
    // (kind, shot, what happened): one line per kind, naming the first shot and how many
    // shots share it, as the efficiency warnings do
    let mut found: Vec<(u8, usize, String)> = Vec::new();
    for s in &run.shots {
        if let Some((why, text)) = held_at_start(run, s) {
            let kind = if why == HeldAtStart::CutOff { 0 } else { 1 };
            found.push((kind, s.shot, text));
            continue;
        }
        // (a failed shot is told by its failure)
        let cut_off = run.model.cut_off(s);
        match run.model.unfinished(s) {
            Some(fpc::Unfinished::CutOff) => found.push((
                2,
                s.shot,
                format!(
                    "{}: its metrics are of a partial shot, and {}; {}",
                    cut_off.as_ref().map_or("", |c| c.0.as_str()),
                    // (past full expansion Eq. 2's eta_ke, which needs nothing after it, is
                    // kept with its expansion work)
                    if s.expansion_work.is_none() {
                        "its efficiencies are not measured (null), nor its expansion work"
                    } else if s.eta_ke.is_some() {
                        "its efficiencies but eta_ke (taken at full expansion, which it reached) are not measured (null)"
                    } else {
                        "its efficiencies are not measured (null)"
                    },
                    cut_off.as_ref().map_or("", |c| c.1)
                ),
            )),
            Some(fpc::Unfinished::Unburned { .. }) => found.push((
                3,
                s.shot,
                format!(
                    "{}: its metrics are of a partial shot, and its efficiencies are not measured (null){}; {}",
                    cut_off.as_ref().map_or("", |c| c.0.as_str()),
                    if s.expansion_work.is_none() {
                        ", nor its expansion work"
                    } else {
                        ""
                    },
                    cut_off.as_ref().map_or("", |c| c.1)
                ),
            )),
            // a stroke that ended by itself (turned back, or at the head) before its charge
            // had burned: its efficiencies are measured, with the fuel left unburned counted
            // as lost, which the reader should know
            None if s.end_reason != fpc::END_TIME
                && run.model.burned_fraction(s) < fpc::BURNED =>
            {
                found.push((
                    5,
                    s.shot,
                    format!(
                        "ended its stroke (end_reason \"{}\") with {:.0} % of its burnable fuel burned: its efficiencies count the rest as lost (a burn slower than the stroke, or a spark late in it: a shorter combustion.burn_duration or an earlier combustion.spark_time burns it in time)",
                        s.end_reason,
                        run.model.burned_fraction(s) * 100.0
                    ),
                ));
            }
            _ => {}
        }
    }
    let compressor = run.model.scenario.compressor.enabled && run.model.a_c > 0.0;
    if compressor {
        for s in &run.shots {
            let warned = found.iter().any(|f| f.1 == s.shot) || s.end_reason == fpc::END_FAILED;
            if !warned {
                if let Some(text) = little_delivery(run, s) {
                    found.push((4, s.shot, text));
                }
            }
        }
    }
    // (first what makes every figure of the shot untrustworthy)
    let mut w: Vec<String> = fast_piston(run).into_iter().collect();
    w.extend(open_energy_audit(
        &run.shots,
        sim.rtol,
        freepiston::scenario::fpc::RTOL_RANGE.0,
        run.failure.is_some(),
    ));
    if compressor {
        w.extend(unreachable_delivery(run));
    }
    for kind in 0..6u8 {
        let hits: Vec<&(u8, usize, String)> = found.iter().filter(|f| f.0 == kind).collect();
        let Some((_, first, text)) = hits.first() else {
            continue;
        };
        let sep = if kind >= 2 { " " } else { ": " };
        w.push(if hits.len() == 1 {
            format!("shot {first}{sep}{text}")
        } else {
            format!(
                "{} of {} shots, first shot {first}{sep}{text}",
                hits.len(),
                run.shots.len()
            )
        });
    }
    if stroke_end {
        w.extend(efficiency_warnings(&run.shots));
    }
    w
}

/// The largest relative energy-balance residual of a shot, or of the HCCI engine's worst
/// cycle, whose figures are trusted \[-\]: the bound the docs and the tests hold the presets to
/// (a sound run closes far below it: `riofrio-barth` 1.5e-10, 8.9e-8 at the loosest
/// `simulation.rtol`; the `tian2009` preset's worst cycle 5e-8, 2.9e-7 at the loosest). A
/// compressor's shot above [`fpc::ENERGY_RESIDUAL_LIMIT`] fails; between the two it is warned
/// of.
pub const TRUSTED_ENERGY_RESIDUAL: f64 = 1e-6;

/// The peak piston speed above which the model's chambers no longer describe the gas \[m/s\]
/// (as a restart state refuses a body faster than it): each chamber is one uniform pressure,
/// quasi-static, which needs a piston slow against the gas's speed of sound (air at ambient,
/// 346 m/s: 100 m/s is Mach 0.3 already); the presets' pistons peak at 4–8 m/s.
pub const PISTON_SPEED_LIMIT: f64 = 100.0;

/// A shot whose piston peaked faster than [`PISTON_SPEED_LIMIT`] (the first such, with how
/// many shots share it, and the fastest of them): the model does not hold there.
fn fast_piston(run: &FpcRun) -> Option<String> {
    let fast: Vec<&ShotMetrics> = run
        .shots
        .iter()
        .filter(|s| s.peak_piston_speed > PISTON_SPEED_LIMIT)
        .collect();
    let first = fast.first()?;
    let fastest = fast.iter().map(|s| s.peak_piston_speed).fold(0.0, f64::max);
    let m = &run.model;
    let t_amb = m.scenario.ambient.temperature.si;
    let sound =
        (m.air_medium.gamma(&m.air, t_amb) * m.air_medium.gas_constant(&m.air) * t_amb).sqrt();
    let which = if run.shots.len() == 1 {
        format!("shot {}'s piston reached {fastest:.0} m/s", first.shot)
    } else {
        format!(
            "{} of {} shots' pistons were faster than {PISTON_SPEED_LIMIT:.0} m/s, first shot {}'s, the fastest at {fastest:.0} m/s",
            fast.len(),
            run.shots.len(),
            first.shot
        )
    };
    Some(format!(
        "{which}: above {PISTON_SPEED_LIMIT:.0} m/s (the ambient air's speed of sound is {sound:.0} m/s) the model does not hold, its chambers being quasi-static, each at one uniform pressure, while a piston this fast outruns the gas it pushes (pressure waves, flow at the speed of sound): the shot's figures are not to be trusted; check piston.mass (now {}), the forces and the chambers' sizes for a unit slip",
        freepiston_units::format_si(m.scenario.piston.mass.si, freepiston_units::Dimension::MASS)
    ))
}

/// Shots whose energy audit closes only above [`TRUSTED_ENERGY_RESIDUAL`] (and at most
/// [`fpc::ENERGY_RESIDUAL_LIMIT`], above which the run fails and says so): their figures are
/// not to be trusted, with the tolerance to tighten (`rtol`, the scenario's; `rtol_min`, the
/// tightest accepted). `failed`: the run failed, so its last shot's residual is of the steps
/// before the failure.
fn open_energy_audit(
    shots: &[ShotMetrics],
    rtol: f64,
    rtol_min: f64,
    failed: bool,
) -> Option<String> {
    let open: Vec<&ShotMetrics> = shots
        .iter()
        .filter(|s| {
            s.energy_balance_residual > TRUSTED_ENERGY_RESIDUAL
                && s.energy_balance_residual <= fpc::ENERGY_RESIDUAL_LIMIT
        })
        .collect();
    let worst = open.iter().max_by(|a, b| {
        a.energy_balance_residual
            .total_cmp(&b.energy_balance_residual)
    })?;
    let before = if failed && worst.shot == shots.last().map_or(0, |s| s.shot) {
        " over the steps before the failure"
    } else {
        ""
    };
    let which = if shots.len() == 1 {
        format!(
            "shot {}'s energy audit does not close: its relative residual (energy_balance_residual) is {:.1e}{before}",
            worst.shot, worst.energy_balance_residual
        )
    } else {
        format!(
            "the energy audits of {} of {} shots do not close, the worst shot {}'s to a relative residual (energy_balance_residual) of {:.1e}{before}",
            open.len(),
            shots.len(),
            worst.shot,
            worst.energy_balance_residual
        )
    };
    Some(format!(
        "{which}, above the {TRUSTED_ENERGY_RESIDUAL:.0e} a run's figures are trusted to: the efficiencies, works and delivered air are not to be trusted; try a tighter simulation.rtol (now {rtol:e}, it goes down to {rtol_min:e}), and check the inputs for a size, mass or force far from a real machine's"
    ))
}

/// Share of the swept air mass below which a shot counts as having delivered (almost) nothing.
const LITTLE_DELIVERY: f64 = 0.01;

/// The delivery pressure a run's compressor must reach \[Pa\]: the held supply's, or a finite
/// reservoir's at the start of the first shot.
fn delivery_pressure(run: &FpcRun) -> f64 {
    run.shots
        .first()
        .map_or(run.model.scenario.reservoir.pressure.si, |s| {
            s.reservoir_pressure_start
        })
}

/// A compressor whose own compression ratio `V_c0/V_dead = (V_swept + V_dead)/V_dead` cannot
/// reach the delivery pressure by isentropic compression (the gas model's; a perfect gas
/// reaches `p_atm (V_c0/V_dead)^γ`): it delivers nothing, whatever the combustion side does.
/// `None` if it can.
fn unreachable_delivery(run: &FpcRun) -> Option<String> {
    let m = &run.model;
    let p_s = delivery_pressure(run);
    let limit = m.compressor_limit();
    if limit > p_s {
        return None;
    }
    let v_c0 = m.compressor_volume_initial();
    let needed = m.compression_ratio_needed(p_s);
    let swept = v_c0 - m.dead_c;
    let volume = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::VOLUME);
    let kpa = |p: f64| format!("{:.1} kPa", p * 1e-3);
    Some(format!(
        "the compressor cannot reach the delivery pressure ({}): its compression ratio (V_swept + V_dead)/V_dead = ({} + {})/{} = {:.3} compresses the air isentropically to at most {}, and {} needs a ratio of {:.3} (gamma = {:.3} at ambient), so no air is delivered; reduce compressor.dead_volume below {} or lower reservoir.pressure below {}",
        kpa(p_s),
        volume(swept),
        volume(m.dead_c),
        volume(m.dead_c),
        v_c0 / m.dead_c,
        kpa(limit),
        kpa(p_s),
        needed,
        m.air_medium.gamma(&m.air, m.scenario.ambient.temperature.si),
        volume(swept / (needed - 1.0)),
        kpa(limit)
    ))
}

/// A shot that delivered no air, or less than [`LITTLE_DELIVERY`] of its swept air mass
/// `p_atm A_c (L − x0)/(R T_amb)`, and why: the delivery valve disabled, a reservoir at or
/// above what the compressor's compression ratio reaches, or a stroke that turned back (or, with
/// `simulation.until = "end-time"`, was ended by the end time) before (or just as) the
/// compressor reached the reservoir's pressure. Without the shot's number.
fn little_delivery(run: &FpcRun, s: &ShotMetrics) -> Option<String> {
    let m = &run.model;
    let swept = m.swept_air_mass();
    if swept.is_nan() || swept <= 0.0 || s.delivered_mass >= LITTLE_DELIVERY * swept {
        return None;
    }
    let kpa = |p: f64| format!("{:.1} kPa", p * 1e-3);
    let what = format!(
        "delivered {:.4} mg of air, {:.2} % of the {:.3} mg its compressor sweeps",
        s.delivered_mass * 1e6,
        s.delivered_mass / swept * 100.0,
        swept * 1e6
    );
    let p_res = s.reservoir_pressure_start;
    let limit = m.compressor_limit();
    let why = if !m.scenario.compressor.delivery_valve.enabled {
        "compressor.delivery_valve.enabled = false: the compressor has no way into the reservoir"
            .to_string()
    } else if p_res >= limit {
        format!(
            "the reservoir at the shot's start ({}) is at or above the highest pressure the compressor reaches by its compression ratio ({}, compressor.dead_volume = {})",
            kpa(p_res),
            kpa(limit),
            freepiston_units::format_si(m.dead_c, freepiston_units::Dimension::VOLUME)
        )
    } else if s.peak_compressor_pressure < p_res
        && s.end_reason != fpc::END_TIME
        && -s.energy_audit.atmosphere_work > s.energy_audit.compressor_work
    {
        // the atmosphere, not the compressor, stopped the piston: the combustion chamber
        // expanded far below ambient (a 300 mm bore on a 30 mm² intake valve fell to 12 kPa,
        // and the atmosphere took 25.6 J of the 25.8 J of combustion work, the compressor 0.18 J)
        let a = &s.energy_audit;
        format!(
            "the piston turned back at {:.1} % of its travel with the compressor at only {} (the reservoir at {}): of the combustion work ({:.3} J) the atmosphere on the piston's other faces took {:.3} J and the compressor {:.3} J, so the combustion chamber, over-expanded below ambient pressure, and not the compressor, stopped the piston; the breathe-in valve (combustion.intake_valve) refills it, so a larger one, or a smaller piston.bore for the charge, lets the piston on",
            s.stroke_fraction * 100.0,
            kpa(s.peak_compressor_pressure),
            kpa(p_res),
            a.combustion_work,
            -a.atmosphere_work,
            a.compressor_work
        )
    } else if s.peak_compressor_pressure < p_res && s.end_reason != fpc::END_TIME {
        format!(
            "the piston turned back at {:.1} % of its travel with the compressor at only {} (the reservoir at {}): the expansion work ({}) was too small to compress the air to the delivery pressure; raise the combustion pressure, start further out (piston.initial_position) or use a smaller compressor.area",
            s.stroke_fraction * 100.0,
            kpa(s.peak_compressor_pressure),
            kpa(p_res),
            s.expansion_work
                .map_or_else(|| "–".to_string(), |w| format!("{w:.3} J"))
        )
    } else if s.peak_compressor_pressure < p_res {
        // (simulation.until = "end-time": the end time, not a turning point, ended the shot;
        // a stroke cut off before its end is warned of as such, and not here)
        format!(
            "the compressor reached only {} (the reservoir at {}) before simulation.end_time ended the shot with the piston at {:.1} % of its travel (simulation.until = \"end-time\")",
            kpa(s.peak_compressor_pressure),
            kpa(p_res),
            s.stroke_fraction * 100.0
        )
    } else {
        format!(
            "the compressor reached the reservoir's {} only at the end of the stroke (the piston at {:.1} % of its travel, the compressor's peak {}), too late to deliver much",
            kpa(p_res),
            s.stroke_fraction * 100.0,
            kpa(s.peak_compressor_pressure)
        )
    };
    Some(format!("{what}: {why}"))
}

/// Speed below which the piston counts as never having moved [m/s] ([`fpc::AT_REST`]).
const AT_REST: f64 = fpc::AT_REST;

/// Why a shot's piston never left its start, as [`held_at_start`] tells it.
#[derive(Clone, Copy, PartialEq)]
enum HeldAtStart {
    /// `simulation.end_time` came before the charge had burned.
    CutOff,
    /// The charge burned, and a hold force, friction or too weak a charge kept the piston.
    Held,
}

/// Why a shot whose piston never left its start did not move, without the shot's number:
/// `simulation.end_time` before the charge had burned, the magnets' hold force or the
/// friction above the largest net force the gases exerted (both named), or too weak a charge.
/// `None` if the piston moved.
fn held_at_start(run: &FpcRun, s: &ShotMetrics) -> Option<(HeldAtStart, String)> {
    if s.peak_piston_speed > AT_REST || s.end_reason == fpc::END_FAILED {
        return None;
    }
    let force = |f: f64| freepiston_units::format_si(f, freepiston_units::Dimension::FORCE);
    let hold = run.model.scenario.magnets.hold_force.map_or(0.0, |q| q.si);
    let friction = run
        .model
        .scenario
        .piston
        .coulomb_friction
        .map_or(0.0, |q| q.si);
    // a shot cut off before its charge had burned says nothing of the magnets: the gas force
    // had not yet reached its peak. A burned start has no combustion to wait for (its charge
    // is products from the first instant, so `fuel_energy_released` stays 0): it has burned.
    if let Some(fpc::Unfinished::Unburned { burned }) = run.model.unfinished(s) {
        return Some((HeldAtStart::CutOff, format!(
            "the piston had not left its start when simulation.end_time cut the shot off, with {:.0} % of the fuel burned (the largest net gas force so far {}): its efficiencies are not measured (null); raise simulation.end_time past the burn",
            burned * 100.0,
            force(s.peak_gas_force)
        )));
    }
    // (a spark start's charge is burned by now too; a gas force that never pushed the piston
    // outwards, at most zero, is no force a smaller hold force could be set below)
    let charge = if run.model.burned_start {
        "the burned charge"
    } else {
        "the charge, burned,"
    };
    let pushed = s.peak_gas_force > 0.0;
    let lower = |field: &str| {
        if pushed {
            format!("lower {field} below {}", force(s.peak_gas_force))
        } else {
            "the gas never pushed the piston outwards: raise the charge's pressure (the combustion side must exceed the compressor side and the atmosphere)".to_string()
        }
    };
    Some((
        HeldAtStart::Held,
        if hold > 0.0 && hold >= s.peak_gas_force {
            format!(
            "the piston never left its start: the magnets' hold force (magnets.hold_force = {}) exceeds the largest net force the gas exerted on the piston ({}), so {charge} did no work and nothing was delivered; {} (raising simulation.end_time does not help)",
            force(hold),
            force(s.peak_gas_force),
            lower("magnets.hold_force")
        )
        } else if friction > 0.0 && friction >= s.peak_gas_force {
            format!(
            "the piston never left its start: its Coulomb friction (piston.coulomb_friction = {}) exceeds the largest net force the gas exerted on it ({}), so {charge} did no work and nothing was delivered; {} (raising simulation.end_time does not help)",
            force(friction),
            force(s.peak_gas_force),
            lower("piston.coulomb_friction")
        )
        } else {
            format!(
            "the piston never left its start: the largest net force the gas exerted on it was {}, so {charge} did no work and nothing was delivered (raising simulation.end_time does not help)",
            force(s.peak_gas_force)
        )
        },
    ))
}

/// An efficiency to check: its name, how to read it, what is out of the ordinary, and why it
/// happens.
type EfficiencyCheck = (
    &'static str,
    fn(&ShotMetrics) -> Option<f64>,
    fn(f64) -> bool,
    &'static str,
);

/// Efficiencies outside [0, 1], which the definitions allow but a reader would not expect:
/// one line per kind, naming the first shot and how many shots share it.
fn efficiency_warnings(shots: &[ShotMetrics]) -> Vec<String> {
    const NEGATIVE_STORED: &str = "the energy stored (Eq. 5) is negative: the reservoir, its gas cooled to ambient, holds less energy after the shot than before it (a reservoir.temperature above ambient.temperature cools from a pressure the shot's delivery does not make up)";
    let kinds: [EfficiencyCheck; 5] = [
        (
            "eta_ke",
            |s| s.eta_ke,
            |v| v > 1.0,
            "the piston gained more kinetic energy than the fuel released: the shot's starting state (a burned start's given pressure and temperature, or a charge started above the atmosphere) holds energy the charge's fuel (set by the equivalence ratio) did not supply",
        ),
        (
            "eta_total",
            |s| s.eta_total,
            |v| v > 1.0,
            "more energy was stored than the fuel released: the shot's starting state (a burned start's, or a charge started above the atmosphere) holds energy the charge's fuel did not supply",
        ),
        ("eta_pe", |s| s.eta_pe, |v| v < 0.0, NEGATIVE_STORED),
        ("eta_total", |s| s.eta_total, |v| v < 0.0, NEGATIVE_STORED),
        (
            "eta_invest",
            |s| s.eta_invest,
            |v| v < 0.0,
            "the shot delivered less air than its charge consumed (Eq. 8: m_c < k m_e0), so as an air compressor it is a net consumer, and eta_sys is negative too",
        ),
    ];
    kinds
        .iter()
        .filter_map(|(name, get, odd, why)| {
            let value = |s: &ShotMetrics| get(s).unwrap_or(f64::NAN);
            let hits: Vec<&ShotMetrics> = shots.iter().filter(|s| odd(value(s))).collect();
            let first = hits.first()?;
            if shots.len() == 1 {
                return Some(format!("{name} = {:.2} %: {why}", value(first) * 100.0));
            }
            let bound = if odd(-1.0) {
                "below 0 %"
            } else {
                "above 100 %"
            };
            Some(format!(
                "{name} {bound} in {} of {} shots, first in shot {} ({:.2} %): {why}",
                hits.len(),
                shots.len(),
                first.shot,
                value(first) * 100.0
            ))
        })
        .collect()
}

/// The first line of a run's console summary: the scenario's name and description, and, for
/// an edited copy of a preset (`edited`), that its name is the preset's although the scenario
/// is not (`why` adds what follows). An edited copy that kept the preset's description is
/// shown without it, since the description states the preset's values ("M = 250 g …"), which
/// the copy may have changed; so is a renamed and edited copy's that kept its preset's
/// description ([`Origin::described_as`]); an empty description leaves the name alone.
pub(crate) fn print_header(name: &str, description: &str, origin: Origin, why: &str) {
    let edited = origin.edited;
    let preset_description = || match presets::load(name) {
        Ok(Scenario::Fpc(p)) => Some(p.description),
        Ok(Scenario::Hcci(p)) => Some(p.description),
        Err(_) => None,
    };
    let kept = edited && preset_description().as_deref() == Some(description);
    if kept || origin.described_as.is_some() || description.trim().is_empty() {
        println!("{name}");
    } else {
        println!("{name} — {description}");
    }
    if let Some(p) = origin.described_as.filter(|_| !edited) {
        println!(
            "  (its description is the preset {p}'s, which gives that preset's values, and this \
             scenario differs from {p}: left out here; give the scenario a `description` of its own)"
        );
    }
    if edited {
        let what = if kept {
            "its name and description are the preset's, and the description, which gives the \
             preset's values, is left out here"
        } else {
            "its name is the preset's"
        };
        println!("  (this scenario differs from the preset {name}{why}; {what})");
    }
}

/// Print the summary for a person. With repeated shots the per-shot lines are the first
/// shot's (so labelled), and the balances and the solver's figures are the run's: the worst
/// shot's residuals, the totals of time, steps and evaluations.
fn print_fpc(run: &FpcRun, summary: &Value, edited: Origin) {
    let s = &run.model.scenario;
    let f = |k: &str| summary[k].as_f64().unwrap_or(f64::NAN);
    print_header(&s.name, &s.description, edited, "");
    if let Some(n) = summary["run"]["shots"].as_u64() {
        println!("  shot 1 of {n}:");
    }
    println!(
        "  start x0 = {:.3} mm, P = {:.1} kPa, T = {:.0} K; charge {:.4} mg with {:.4} mg fuel ({:.2} J)",
        run.model.x0 * 1e3,
        run.model.combustion_initial.pressure * 1e-3,
        run.model.combustion_initial.temperature,
        f("charge_mass") * 1e6,
        f("fuel_mass") * 1e6,
        f("fuel_energy")
    );
    // (the time of full expansion exists only if it was reached; the work without it only
    // for a shot that finished)
    match summary["full_expansion_time"].as_f64() {
        Some(t) if summary["full_expansion_reached"].as_bool() == Some(true) => println!(
            "  full expansion reached: W_e = {:.4} J at V/V0 = {:.2}, t = {:.3} ms",
            f("expansion_work"),
            f("expansion_ratio"),
            t * 1e3
        ),
        _ if summary["expansion_work"].is_null() => println!(
            "  full expansion not reached before the shot ended part-way: W_e – (its work so far is of part of an expansion), t = –"
        ),
        _ => println!(
            "  full expansion not reached (work to the end of the shot): W_e = {:.4} J at V/V0 = {:.2}, t = –",
            f("expansion_work"),
            f("expansion_ratio"),
        ),
    }
    println!(
        "  peak piston speed {:.3} m/s; ended at {:.3} mm ({:.1} % of the travel), {}",
        f("peak_piston_speed"),
        f("end_position") * 1e3,
        f("stroke_fraction") * 100.0,
        summary["end_reason"].as_str().unwrap_or("")
    );
    if let Some(line) = impact_line(summary) {
        println!("{line}");
    }
    // a single shot's warnings go with its lines; repeated shots' after the run's totals,
    // since they are about the shots as a whole
    // (the closed forms' own go under their line)
    let warnings = || {
        for w in summary["warnings"].as_array().into_iter().flatten() {
            let w = w.as_str().unwrap_or_default();
            if !w.starts_with(CLOSED_FORM) {
                println!("  warning: {w}");
            }
        }
    };
    let repeated = summary["run"]["shots"].as_u64().is_some();
    if !repeated {
        warnings();
    }
    println!(
        "  delivered {:.4} mg of air; energy stored (Eq. 5) {:.4} J",
        f("delivered_mass") * 1e6,
        f("energy_stored")
    );
    // (a value the shot could not measure, e.g. eta_invest without delivered air, is "–")
    let pct = |k: &str| {
        let v = f(k);
        if v.is_finite() {
            format!("{:.2} %", v * 100.0)
        } else {
            "–".to_string()
        }
    };
    println!(
        "  eta_ke {}  eta_pe {}  eta_total {}  eta_invest {}  eta_sys {}",
        pct("eta_ke"),
        pct("eta_pe"),
        pct("eta_total"),
        pct("eta_invest"),
        pct("eta_sys")
    );
    if let Some(cf) = summary.get("closed_form") {
        // (from a burned start's given temperature, say which T_AFT the closed forms took)
        let from = match cf["inputs"]["t_aft_source"].as_str() {
            Some("combustion.initial_temperature") => format!(
                ", T_AFT = {:.0} K from combustion.initial_temperature",
                cf["inputs"]["t_aft"].as_f64().unwrap_or(f64::NAN)
            ),
            _ => String::new(),
        };
        // (a finite reservoir has no single Ps: say which the closed forms took)
        let ps = match cf["inputs"]["ps_source"].as_str() {
            Some("reservoir.pressure") | None => String::new(),
            Some(_) => format!(
                ", Ps = {:.1} kPa, the mean of the first shot's start and cooled reservoir pressures",
                cf["inputs"]["ps"].as_f64().unwrap_or(f64::NAN) * 1e-3
            ),
        };
        println!(
            "  closed forms (Eqs 2, 7, 8, 10{from}{ps}; they assume the Eq. 9 match and full expansion): eta_ke {:.2} %  eta_pe {:.2} %  eta_invest {:.2} %  eta_sys {:.2} %",
            cf["eta_ke"].as_f64().unwrap_or(f64::NAN) * 100.0,
            cf["eta_pe"].as_f64().unwrap_or(f64::NAN) * 100.0,
            cf["eta_invest"].as_f64().unwrap_or(f64::NAN) * 100.0,
            cf["eta_sys"].as_f64().unwrap_or(f64::NAN) * 100.0
        );
        let broken: Vec<&str> = cf["violated_by_shot"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
            .collect();
        if !broken.is_empty() {
            println!(
                "    (this shot breaks those assumptions: {}; the closed forms are the ideal of a matched, fully expanding design, not a prediction of this one)",
                broken.join("; ")
            );
        }
        for w in summary["warnings"].as_array().into_iter().flatten() {
            let w = w.as_str().unwrap_or_default();
            if w.starts_with(CLOSED_FORM) {
                println!("    warning: {w}");
            }
        }
    }
    if let Some(r) = summary.get("run") {
        println!(
            "  {} shots: reservoir {:.1} → {:.1} kPa, {:.3} J stored of {:.2} J fuel ({})",
            r["shots"],
            r["reservoir_pressure_initial"].as_f64().unwrap_or(0.0) * 1e-3,
            r["reservoir_pressure_final"].as_f64().unwrap_or(0.0) * 1e-3,
            r["energy_stored"].as_f64().unwrap_or(0.0),
            r["fuel_energy"].as_f64().unwrap_or(0.0),
            // (unmeasured where a shot did not finish: "–", as a shot's own efficiencies)
            r["eta_total"].as_f64().map_or_else(
                || "eta_total –: not every shot's is measured".to_string(),
                |e| format!("{:.2} %", e * 100.0)
            )
        );
    } else if run.model.scenario.reservoir.model
        == freepiston::scenario::fpc::ReservoirModel::Finite
    {
        println!(
            "  reservoir {:.2} → {:.2} kPa (cooled to ambient)",
            f("reservoir_pressure_start") * 1e-3,
            f("reservoir_pressure_cooled") * 1e-3
        );
    }
    if let Some(line) = end_reasons_line(&run.shots) {
        println!("{line}");
    }
    if repeated {
        warnings();
    }
    println!("{}", solver_line(summary));
}

/// The console's last line of a compressor run: what it wrote (as every run did before the
/// files were written one by one, when all were), or, when some file could not be written,
/// the files written and those not (the error names why).
fn fpc_wrote_line(summary: &Value, out: &Path, files: &Outputs) -> String {
    if !files.all_written() {
        return files.wrote_line();
    }
    if !files.wrote("timeseries.csv") {
        return format!(
            "  wrote {}/summary.json{} (no time series, events or plots: the solver could not start the shot)",
            out.display(),
            if files.wrote("shots.csv") { ", shots.csv" } else { "" }
        );
    }
    let series = match summary["timeseries_stride"].as_u64() {
        Some(n) => format!("timeseries.csv (every {} step)", ordinal(n as usize)),
        None => "timeseries.csv".to_string(),
    };
    format!(
        "  wrote {}/summary.json, {} and plots (PNG + SVG)",
        out.display(),
        if summary.get("run").is_some() {
            format!("shots.csv, {series}, events.csv (the first shot)")
        } else {
            format!("{series}, events.csv")
        }
    )
}

/// The end stop's toll, when the piston struck a stop: the arrival speed at the compressor
/// head, whether it was held there, and the kinetic energy the impacts took, in J and as a
/// share of the fuel energy. `None` without an impact loss.
fn impact_line(summary: &Value) -> Option<String> {
    let loss = summary["energy_audit"]["impact_loss"].as_f64()?;
    if loss <= 0.0 {
        return None;
    }
    let fuel = summary["fuel_energy"].as_f64().filter(|&e| e > 0.0);
    let speed = summary["arrival_speed"]
        .as_f64()
        .map_or_else(|| "–".to_string(), |v| format!("{v:.2} m/s"));
    // what the end reasons of the far stop mean (docs/scenario.md, Outputs)
    let how = match summary["end_reason"].as_str() {
        Some("end (latch)") => " and was caught and held there (latch)",
        Some("end (impact)") => {
            " and was not held there (impact: it rebounded, or the gas pushed it back off the stop)"
        }
        _ => "",
    };
    Some(format!(
        "  end stop: arrived at {speed}{how}; impact loss {loss:.2} J ({} of the fuel energy)",
        fuel.map_or_else(|| "–".to_string(), |e| format!("{:.1} %", loss / e * 100.0))
    ))
}

/// Which shots ended how, when the end reason changes over repeated shots (`shots 1–27 end
/// (latch), shots 28–150 end (impact)`), with what the far stop's two reasons mean. `None` if
/// every shot ended the same way.
fn end_reasons_line(shots: &[ShotMetrics]) -> Option<String> {
    let mut spans: Vec<(usize, usize, &str)> = Vec::new();
    for s in shots {
        match spans.last_mut() {
            Some((_, last, reason)) if *reason == s.end_reason => *last = s.shot,
            _ => spans.push((s.shot, s.shot, &s.end_reason)),
        }
    }
    if spans.len() < 2 {
        return None;
    }
    let list: Vec<String> = spans
        .iter()
        .map(|(a, b, r)| {
            if a == b {
                format!("shot {a} {r}")
            } else {
                format!("shots {a}–{b} {r}")
            }
        })
        .collect();
    // what the far stop's reasons mean, for those that occur
    let meaning: Vec<&str> = [
        (
            "end (latch)",
            "end (latch): caught and held at the compressor head",
        ),
        (
            "end (impact)",
            "end (impact): not held there, it rebounded or the gas pushed it back off the stop",
        ),
    ]
    .iter()
    .filter(|(r, _)| spans.iter().any(|s| s.2 == *r))
    .map(|(_, m)| *m)
    .collect();
    Some(format!(
        "  end reasons: {}{}",
        list.join(", "),
        if meaning.is_empty() {
            String::new()
        } else {
            format!(" ({})", meaning.join("; "))
        }
    ))
}

/// A duration [s] in ms below a second, else in s.
fn duration(t: f64, ms_digits: usize) -> String {
    if t < 1.0 {
        format!("{:.*} ms", ms_digits, t * 1e3)
    } else {
        format!("{t:.2} s")
    }
}

/// The balances and the solver's work: of the whole run with repeated shots (the worst
/// shot's residuals; time, steps and evaluations summed over the shots), else of the shot.
fn solver_line(summary: &Value) -> String {
    let (of, what) = match summary.get("run") {
        Some(r) => (r, format!("all {} shots: ", r["shots"])),
        None => (summary, String::new()),
    };
    let f = |k: &str| of[k].as_f64().unwrap_or(f64::NAN);
    // a failed run's balances are of the steps before the failure (often exact, before any
    // valve opened), as in summary.json: said so, rather than passed off as the shot's
    // (a run that failed for its energy balance ran to its end: the residual is the failure)
    let before = match summary["failure"].as_str() {
        Some(f) if f.starts_with("the energy balance does not close") => " (the failure)",
        _ if summary["status"] == "failed" => " over the steps before the failure",
        _ => "",
    };
    format!(
        "  {what}energy balance residual {:.2e}, mass balance residual {:.2e}{}{before}; {} simulated in {} ({} steps, {} right-hand-side evaluations)",
        f("energy_balance_residual"),
        f("mass_balance_residual"),
        if what.is_empty() { "" } else { " (worst shot)" },
        duration(f("simulated_time"), 2),
        duration(f("wall_time"), 1),
        of["steps"],
        of["rhs_evaluations"]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A span of more events than the thinned series keeps rows (a piston chattering on its
    /// stop) keeps every n-th event's state and the last, so the series stays near its
    /// [`THIN_TO`] rows; a span of few events keeps each.
    #[test]
    fn dense_events_are_thinned_too() {
        use freepiston::network::EventKind;
        let impact = |time: f64| EventRecord {
            time,
            element: "head".into(),
            kind: EventKind::Impact,
            value: 1.0,
        };
        let n = 400_000;
        let times: Vec<f64> = (0..n).map(|i| i as f64).collect();
        // an event at every second record, and one between two records at the end
        let mut events: Vec<EventRecord> = (0..n / 2).map(|i| impact((2 * i) as f64)).collect();
        events.push(impact(n as f64 - 1.5));
        let t = thinned(&times, &events).expect("thinned");
        assert_eq!(t.event_stride, 5);
        assert!(t.rows.len() <= 3 * THIN_TO, "{} rows", t.rows.len());
        // the last event's records, either side of it
        assert!(
            t.rows.ends_with(&[n - 2, n - 1]),
            "{:?}",
            &t.rows[t.rows.len() - 3..]
        );
        assert!(thinning_note(&t, "the run", false).contains("every 5th event's state"));
        let few = &events[..10];
        let t = thinned(&times, few).expect("thinned");
        assert_eq!(t.event_stride, 1);
        assert!(few.iter().all(|e| t.rows.contains(&(e.time as usize))));
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "freepiston-simulate-unit-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn simulate(preset: &str, out: &Path) {
        run(Args {
            file: None,
            preset: Some(preset.into()),
            out: Some(out.to_path_buf()),
            print_scenario: false,
            shots: None,
            whole_run: false,
            points_per_step: None,
            every_step: false,
            quiet: true,
        })
        .map_err(|f| f.message)
        .unwrap();
    }

    /// Every file `simulate` writes, for either kind of scenario, is one of the names it
    /// removes before writing (else an earlier run's copy of it could survive).
    #[test]
    fn every_file_written_is_a_known_output() {
        let known = output_files();
        for preset in ["tian2009", "riofrio-barth", "riofrio-barth-experiment-run"] {
            let d = tmp(preset);
            simulate(preset, &d);
            for e in std::fs::read_dir(&d).unwrap() {
                let name = e.unwrap().file_name().to_string_lossy().to_string();
                assert!(
                    known.contains(&name),
                    "{preset}: {name} is not in {known:?}"
                );
            }
            let _ = std::fs::remove_dir_all(&d);
        }
    }

    /// A long span keeps every n-th record (n = steps / 50 000, rounded up), the first and the
    /// last, and each event's state (the records at its time, or the two either side of an
    /// event between records); a span of at most 200 000 records is kept whole (`None`).
    #[test]
    fn a_long_time_series_keeps_every_nth_step_the_ends_and_the_events() {
        let event = |time: f64| EventRecord {
            time,
            element: "piston".into(),
            kind: freepiston::network::EventKind::Impact,
            value: 1.0,
        };
        let times: Vec<f64> = (0..THIN_ABOVE).map(|i| i as f64).collect();
        assert!(thinned(&times, &[event(3.0)]).is_none());
        let n = 250_004;
        let mut times: Vec<f64> = (0..n).map(|i| i as f64).collect();
        // (an event's state is recorded twice, before and after it acts)
        times[1001] = 1000.0;
        let t = thinned(&times, &[event(1000.0), event(77.5)]).unwrap();
        assert_eq!((t.stride, t.steps), (6, n));
        assert_eq!(t.rows[0], 0);
        assert_eq!(*t.rows.last().unwrap(), n - 1);
        for i in [1000, 1001, 77, 78, 6, 12, 250_002] {
            assert!(t.rows.contains(&i), "{i}");
        }
        assert!(!t.rows.contains(&999) && !t.rows.contains(&79));
        assert!(t.rows.windows(2).all(|w| w[0] < w[1]));
        // every 6th, the last, and 1000, 1001 and 77 (78 is a 6th)
        assert_eq!(t.rows.len(), n.div_ceil(6) + 1 + 3);
        assert_eq!(
            [1, 2, 3, 4, 11, 12, 13, 21, 41, 102, 111].map(ordinal),
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "41st", "102nd",
                "111th"
            ]
        );
    }

    /// A file whose writer fails part-way is removed, not left to pass for a result, and named
    /// with why; a folder of its name is left alone; the other files are still written, and
    /// the error names every one that failed and those written.
    #[test]
    fn a_file_that_fails_part_way_is_removed_and_named() {
        let d = tmp("outputs");
        std::fs::create_dir_all(d.join("b.csv")).unwrap();
        let mut files = Outputs::new(&d);
        assert!(!files.file("a.csv", |p| {
            std::fs::write(p, "half a ta")?;
            Err(std::io::Error::other("disk full"))
        }));
        assert!(!d.join("a.csv").exists());
        assert!(!files.text("b.csv", "x"));
        assert!(files.text("c.csv", "x"));
        let mut summary = json!({"status": "ok"});
        assert!(files.summary(&summary));
        files.record_in_summary(&mut summary);
        let e = files.error().unwrap();
        assert!(e.starts_with("2 outputs could not be written into"), "{e}");
        assert!(
            e.contains("\n  a.csv: disk full (the incomplete file was removed)"),
            "{e}"
        );
        assert!(e.contains("\n  b.csv: Is a directory"), "{e}");
        assert!(e.ends_with("(written: c.csv, summary.json)"), "{e}");
        assert!(d.join("b.csv").is_dir());
        let written: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(written["unwritten_files"][0]["file"], "a.csv");
        assert_eq!(written["unwritten_files"][1]["file"], "b.csv");
        let _ = std::fs::remove_dir_all(&d);
    }

    /// Only known output names are removed: other files, sub-folders (even of a known name)
    /// and the folder stay.
    #[test]
    fn removing_earlier_outputs_keeps_other_files() {
        let d = tmp("keep");
        std::fs::create_dir_all(d.join("cycles.png")).unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        std::fs::write(d.join("cycles.csv"), "old").unwrap();
        std::fs::write(d.join("pressures.svg"), "old").unwrap();
        std::fs::write(d.join("restart.toml"), "the input").unwrap();
        let removed = remove_earlier_outputs(&d, Some(&d.join("restart.toml"))).unwrap();
        assert_eq!(removed, ["cycles.csv", "pressures.svg"]);
        assert!(d.join("notes.txt").exists() && d.join("cycles.png").is_dir());
        // (the run's own scenario file is kept, though of a name the run writes)
        assert!(d.join("restart.toml").exists());
        assert_eq!(remove_earlier_outputs(&d, None).unwrap(), ["restart.toml"]);
        assert!(remove_earlier_outputs(&d.join("missing"), None)
            .unwrap()
            .is_empty());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A shot that ended short of the compressor head is told by how it ended: turned back
    /// (not matched), cut off by the end time (with the setting to raise, past the burn for a
    /// charge that had not burned), failed (with the failure), or found there by the end time
    /// of a `simulation.until = "end-time"` scenario; only a turning point "turned back".
    #[test]
    fn a_shot_short_of_the_head_is_told_how_it_ended() {
        let Ok(Scenario::Fpc(s)) = presets::load("riofrio-barth") else {
            panic!("riofrio-barth is a compressor")
        };
        let model = fpc::FpcModel::new(&s).unwrap();
        let mut run = FpcRun {
            model,
            shots: Vec::new(),
            first: None,
            last: None,
            failure: Some(freepiston::SimError::Solver {
                time: 3e-4,
                message: "it reached its limit of 10 integration steps".into(),
            }),
        };
        let shot = |reason: &str| ShotMetrics {
            end_reason: reason.into(),
            stroke_fraction: 0.5,
            peak_piston_speed: 1.0,
            ..Default::default()
        };
        let told = |run: &FpcRun, reason: &str| short_of_the_head(run, &shot(reason));
        assert_eq!(
            told(&run, "stroke-end (turning-point)"),
            "it turned back at 50.0 % of the travel (not matched)"
        );
        assert_eq!(
            told(&run, "end-time"),
            "it was cut off by simulation.end_time = 100 ms at 50.0 % of the travel, before its stroke ended (raise simulation.end_time)"
        );
        let failed = told(&run, "failed");
        assert!(
            failed.starts_with(
                "the solver failed at 50.0 % of the travel, before its stroke ended ("
            ) && failed.contains("limit of 10 integration steps"),
            "{failed}"
        );
        run.model.scenario.simulation.until = freepiston::scenario::fpc::Until::EndTime;
        assert_eq!(
            told(&run, "end-time"),
            "it was at 50.0 % of the travel, short of the compressor head, when simulation.end_time = 100 ms ended the shot (simulation.until = \"end-time\")"
        );
        for reason in ["end-time", "failed"] {
            assert!(!told(&run, reason).contains("turned back"), "{reason}");
        }
    }

    /// The closed forms' range warnings: none for the paper's design; a charge whose fuel
    /// supplies a thousandth of its energy has η_KE, η_conversion and η_sys above 100 %, each
    /// named with the label; a P_e0 just above P_atm a negative η_invest and η_sys. η_PE never
    /// leaves (0, 1/γ).
    #[test]
    fn closed_form_efficiencies_outside_zero_to_one_are_named() {
        let paper = FpcDesign::default();
        let a = paper.analyze().unwrap();
        assert!(closed_form_range_warnings("closed-form ", &paper, &a).is_empty());
        let lean = FpcDesign {
            e: paper.e * 1e-3,
            ..paper.clone()
        };
        let w = closed_form_range_warnings("closed-form ", &lean, &lean.analyze().unwrap());
        let names: Vec<&str> = w
            .iter()
            .map(|w| w.split(' ').nth(1).unwrap_or_default())
            .collect();
        assert_eq!(names, ["eta_ke", "eta_sys", "eta_conversion"], "{w:?}");
        assert!(w.iter().all(|w| w.contains("above 100 %")), "{w:?}");
        let weak = FpcDesign {
            pe0: 101.4e3,
            ..paper
        };
        let w = closed_form_range_warnings("", &weak, &weak.analyze().unwrap());
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].starts_with("eta_invest (Eq. 8) = -") && w[0].contains("net consumer"),
            "{w:?}"
        );
        assert!(w[1].starts_with("eta_sys (Eq. 10"), "{w:?}");
    }

    /// With repeated shots the solver line gives the run's totals, labelled; a single shot's
    /// line is unchanged.
    #[test]
    fn the_solver_line_of_repeated_shots_gives_the_totals() {
        let one = json!({
            "energy_balance_residual": 1e-8, "mass_balance_residual": 1e-16,
            "simulated_time": 0.0358, "wall_time": 0.0006, "steps": 85, "rhs_evaluations": 689,
        });
        let t = solver_line(&one);
        assert!(
            t.contains("35.80 ms simulated") && t.contains("(85 steps, 689 right"),
            "{t}"
        );
        assert!(!t.contains("shots"), "{t}");
        let mut many = one.clone();
        many["run"] = json!({
            "shots": 150, "energy_balance_residual": 3e-8, "mass_balance_residual": 4e-16,
            "simulated_time": 5.37, "wall_time": 0.09, "steps": 12750, "rhs_evaluations": 103350,
        });
        let t = solver_line(&many);
        assert!(
            t.starts_with("  all 150 shots: energy balance residual 3.00e-8"),
            "{t}"
        );
        assert!(
            t.contains("(worst shot); 5.37 s simulated in 90.0 ms"),
            "{t}"
        );
        assert!(t.contains("(12750 steps, 103350 right"), "{t}");
    }
}
