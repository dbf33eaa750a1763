//! Running cases in parallel (rayon), with progress, into a sweep folder that can be resumed.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::cases::{generate, Case, Sampling};
use crate::results::{
    read_journal, read_manifest, write_csv, write_manifest, write_parquet, CaseResult, Journal,
    JournalRead, Manifest, Status, FORMAT, MANIFEST, RESULTS_CSV, RESULTS_PARQUET, SCENARIO,
};
use crate::spec::{Base, Variable};
use crate::SweepError;

/// The largest sweep whose cases [`Sweep::refused_cases`] checks ahead of the run (a field
/// check takes some 0.15 ms a case on one core).
pub const PRECHECK_MAX_CASES: usize = 100_000;

/// Runs one case: builds its scenario, validates it and evaluates it. Never fails: an invalid
/// design, a solver failure or even a panic is recorded as a failed case with its reason.
pub fn run_case(base: &Base, vars: &[Variable], case: &Case) -> CaseResult {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let text = base.case_text(vars, &case.values)?;
        let s = freepiston::Scenario::from_toml(&text)?;
        freepiston::evaluate::evaluate(&s)
    }));
    let (status, error, metrics, unmeasured) = match outcome {
        Ok(Ok(e)) => {
            let mut unmeasured = e.unmeasured;
            let mut metrics = BTreeMap::new();
            for (k, v) in e.metrics {
                if v.is_finite() {
                    metrics.insert(k, v);
                } else {
                    unmeasured.insert(k);
                }
            }
            (
                if e.failure.is_some() {
                    Status::Failed
                } else {
                    Status::Ok
                },
                e.failure,
                metrics,
                unmeasured,
            )
        }
        Ok(Err(e)) => (
            Status::Failed,
            Some(e.to_string()),
            Default::default(),
            Default::default(),
        ),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            (
                Status::Failed,
                Some(format!("internal error (panic): {msg}")),
                Default::default(),
                Default::default(),
            )
        }
    };
    CaseResult {
        case: case.index,
        inputs: case.values.clone(),
        status,
        error,
        metrics,
        unmeasured,
    }
}

/// How progress is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    /// A bar with ETA if standard error is a terminal, plain lines otherwise.
    #[default]
    Auto,
    /// Always the bar (indicatif).
    Bar,
    /// Always plain lines on standard error.
    Lines,
    /// Nothing.
    Quiet,
}

/// Progress reporting shared by the worker threads.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    lines: bool,
    total: usize,
    already: usize,
    start: Instant,
    state: Mutex<(usize, usize, Instant)>, // done, failed, last line printed
}

impl Reporter {
    fn new(mode: Progress, total: usize, already: usize) -> Self {
        let mode = match mode {
            Progress::Auto if std::io::stderr().is_terminal() => Progress::Bar,
            Progress::Auto => Progress::Lines,
            m => m,
        };
        let todo = (total - already) as u64;
        let bar = (mode == Progress::Bar).then(|| {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(todo),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} cases ({rate}, ETA {eta}) {msg}",
            ) {
                b.set_style(style.with_key(
                    "rate",
                    |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{:.1} cases/s", s.per_sec());
                    },
                ));
            }
            b.enable_steady_tick(Duration::from_millis(200));
            b
        });
        Reporter {
            bar,
            lines: mode == Progress::Lines,
            total,
            already,
            start: Instant::now(),
            state: Mutex::new((0, 0, Instant::now())),
        }
    }

    fn case_done(&self, failed: bool) {
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        st.0 += 1;
        st.1 += failed as usize;
        let (done, nfailed) = (st.0, st.1);
        if let Some(b) = &self.bar {
            b.inc(1);
            if nfailed > 0 {
                b.set_message(format!("{nfailed} failed"));
            }
        } else if self.lines {
            let todo = self.total - self.already;
            let step = (todo / 10).max(1);
            let now = Instant::now();
            if done == todo || done % step == 0 || now.duration_since(st.2) > Duration::from_secs(5)
            {
                st.2 = now;
                let el = self.start.elapsed().as_secs_f64();
                let eta = el / done as f64 * (todo - done) as f64;
                eprintln!(
                    "sweep: {}/{} cases done ({:.0} %), {nfailed} failed, {:.1} s elapsed, ETA {:.1} s",
                    done + self.already,
                    self.total,
                    100.0 * (done + self.already) as f64 / self.total as f64,
                    el,
                    eta
                );
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Runs `cases` on a pool of `threads` workers (all cores if `None`) and hands every result to
/// `sink` as it finishes (from the worker threads). Returns the first error of `sink`, if any;
/// the other cases still run.
pub fn run_cases<F>(
    base: &Base,
    vars: &[Variable],
    cases: &[Case],
    threads: Option<usize>,
    sink: F,
) -> Result<(), SweepError>
where
    F: Fn(CaseResult) -> Result<(), SweepError> + Sync,
{
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n.max(1));
    }
    let pool = b
        .build()
        .map_err(|e| SweepError::Options(format!("cannot start the worker threads: {e}")))?;
    let first_error = Mutex::new(None);
    pool.install(|| {
        cases.par_iter().with_max_len(1).for_each(|c| {
            if let Err(e) = sink(run_case(base, vars, c)) {
                if let Ok(mut fe) = first_error.lock() {
                    fe.get_or_insert(e);
                }
            }
        })
    });
    match first_error.into_inner() {
        Ok(Some(e)) => Err(e),
        _ => Ok(()),
    }
}

/// Another command's output folder, known by its files ([`other_run`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OtherRun {
    /// A `simulate` run's: `summary.json`, `restart.toml`.
    Simulate,
    /// An `optimize` (or `design hcci`) run's: `optimum.json`, `optimum.toml`, `history.csv`.
    Optimize,
}

impl OtherRun {
    /// The files by which the folder is known (a `simulate` run by its summary: a
    /// `restart.toml` alone may be a user's base scenario kept there, which a sweep of it may
    /// well be sent beside).
    pub fn files(self) -> &'static [&'static str] {
        match self {
            OtherRun::Simulate => &["summary.json"],
            OtherRun::Optimize => &["optimum.json", "optimum.toml", "history.csv"],
        }
    }

    /// What the folder holds, for messages (`a \`simulate\` run`).
    pub fn what(self) -> &'static str {
        match self {
            OtherRun::Simulate => "a `simulate` run",
            OtherRun::Optimize => "an optimisation",
        }
    }
}

/// What `dir` holds if it is another command's output folder, with the files of it found
/// there. `None` for a folder without them (or one that does not exist).
pub fn other_run(dir: &Path) -> Option<(OtherRun, Vec<&'static str>)> {
    [OtherRun::Simulate, OtherRun::Optimize]
        .into_iter()
        .find_map(|kind| {
            let found: Vec<&str> = kind
                .files()
                .iter()
                .copied()
                .filter(|f| dir.join(f).exists())
                .collect();
            (!found.is_empty()).then_some((kind, found))
        })
}

/// Whether a sweep can run into `dir` (resumed or not), as far as can be told without its
/// manifest: the refusals of [`Sweep::run`] that do not depend on the sweep (nothing to
/// resume, a sweep there already, another command's files or files of a sweep's names), for a
/// caller that has work to do before it knows its sweep (`sweep --warm-start` runs its base
/// first) and should refuse the folder before that work.
pub fn check_folder(dir: &Path, resume: bool) -> Result<(), SweepError> {
    match (dir.join(MANIFEST).exists(), resume) {
        (false, true) => Err(nothing_to_resume(dir)),
        (true, false) => Err(holds_a_sweep(dir)),
        (false, false) => others_files(dir).map_or(Ok(()), Err),
        (true, true) => Ok(()),
    }
}

fn nothing_to_resume(dir: &Path) -> SweepError {
    SweepError::Resume(format!(
        "nothing to resume in {}: it has no {MANIFEST} (start the sweep without --resume)",
        dir.display()
    ))
}

fn holds_a_sweep(dir: &Path) -> SweepError {
    SweepError::Resume(format!(
        "{} already holds a sweep ({MANIFEST}); add --resume to continue it, or choose another --out folder",
        dir.display()
    ))
}

/// A folder without a manifest that holds files of the names a sweep writes (someone's own,
/// that the sweep would overwrite) or another command's results (the sweep's files would mix
/// with them).
fn others_files(dir: &Path) -> Option<SweepError> {
    let clash: Vec<&str> = [RESULTS_CSV, RESULTS_PARQUET, SCENARIO]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !clash.is_empty() {
        return Some(SweepError::Resume(format!(
            "{} already has {} but no {MANIFEST}, so they are not a sweep's: the sweep would overwrite them; choose another --out folder",
            dir.display(),
            clash.join(", ")
        )));
    }
    other_run(dir).map(|(kind, files)| {
        SweepError::Resume(format!(
            "{} holds {} ({}), not a sweep (no {MANIFEST}): the sweep's tables and plots would mix with its files; choose another --out folder",
            dir.display(),
            kind.what(),
            files.join(", ")
        ))
    })
}

/// A sweep: the base scenario, what is varied and how the cases are chosen.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The base scenario.
    pub base: Base,
    /// The varied fields (checked with [`Base::check`] by [`Sweep::new`]).
    pub vars: Vec<Variable>,
    /// Grid or Latin hypercube.
    pub sampling: Sampling,
}

/// Options of [`Sweep::run`].
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (all cores if `None`).
    pub threads: Option<usize>,
    /// Continue the sweep already in the folder.
    pub resume: bool,
    /// How progress is shown.
    pub progress: Progress,
}

/// What [`Sweep::run`] did.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// All cases of the sweep.
    pub total: usize,
    /// Cases found finished in the folder (resume).
    pub already_done: usize,
    /// Journal lines dropped on resume (cut short by a kill).
    pub dropped_lines: usize,
    /// Journal lines on resume that are readable but not a case of this sweep (a case number
    /// it does not have, or other inputs for it: a journal edited or copied by hand). They
    /// stay in the journal and are left out of the tables; the sweep's own cases are run
    /// (once: its own line for a case is read on later resumes).
    pub foreign_lines: usize,
    /// Cases run now.
    pub computed: usize,
    /// Failed cases among all.
    pub failed: usize,
    /// Wall time of this run \[s\].
    pub elapsed: f64,
    /// Every result, sorted by case number.
    pub results: Vec<CaseResult>,
    /// The tables written.
    pub files: Vec<PathBuf>,
}

impl Sweep {
    /// A sweep; checks the variables against the scenario and the sampling.
    pub fn new(
        base: Base,
        mut vars: Vec<Variable>,
        sampling: Sampling,
    ) -> Result<Self, SweepError> {
        base.check(&mut vars)?;
        let s = Sweep {
            base,
            vars,
            sampling,
        };
        s.cases()?;
        Ok(s)
    }

    /// The cases, in order.
    pub fn cases(&self) -> Result<Vec<Case>, SweepError> {
        generate(&self.vars, &self.sampling)
    }

    /// The cases whose scenario the field checks refuse (a negative mass at one end of a
    /// range, a bore too large for the crankcase), as `(case, reason)`, found without running
    /// any: these cases will be recorded as failed. Only the field checks that need no gas
    /// model are made ([`freepiston::scenario::HcciScenario::validate`] and its FPC
    /// counterpart), so a case can still fail when it runs. `None` for a sweep of more than
    /// [`PRECHECK_MAX_CASES`] cases, which are not checked ahead.
    ///
    /// The cases are checked in parallel (rayon), and a panic in a check is reported as the
    /// case's reason, as [`run_case`] records one, rather than stop the sweep.
    pub fn refused_cases(&self) -> Result<Option<Vec<(usize, String)>>, SweepError> {
        let cases = self.cases()?;
        if cases.len() > PRECHECK_MAX_CASES {
            return Ok(None);
        }
        // (`Scenario::from_toml` validates the fields)
        let check = |c: &Case| -> Option<String> {
            match catch_unwind(AssertUnwindSafe(|| {
                let text = self.base.case_text(&self.vars, &c.values)?;
                freepiston::Scenario::from_toml(&text).map(|_| ())
            })) {
                Ok(Ok(())) => None,
                Ok(Err(e)) => Some(e.to_string()),
                Err(_) => Some("internal error (panic) in the field checks".into()),
            }
        };
        let mut refused: Vec<(usize, String)> = cases
            .par_iter()
            .filter_map(|c| check(c).map(|e| (c.index, e)))
            .collect();
        refused.sort_by_key(|(i, _)| *i);
        Ok(Some(refused))
    }

    /// The manifest of this sweep.
    pub fn manifest(&self) -> Result<Manifest, SweepError> {
        Ok(Manifest {
            format: FORMAT.into(),
            scenario: self.base.source.clone(),
            scenario_hash: self.base.hash(),
            variables: self.vars.clone(),
            sampling: self.sampling.clone(),
            cases: self.cases()?.len(),
            freepiston_version: env!("CARGO_PKG_VERSION").into(),
        })
    }

    /// Runs the sweep into `dir`: writes the manifest and the base scenario, appends each
    /// result to the journal as it finishes, then rebuilds `results.csv` and
    /// `results.parquet`. With `resume`, continues the sweep in `dir` (refusing a folder made
    /// by a different sweep) and runs only the cases not in its journal. Without it, refuses a
    /// folder that already holds a sweep.
    pub fn run(&self, dir: &Path, opts: &RunOptions) -> Result<SweepOutcome, SweepError> {
        self.run_when_ready(dir, opts, || {})
    }

    /// [`Sweep::run`], calling `ready` once the folder is the sweep's (its journal locked, its
    /// manifest in place) and before the first case: a sweep refused for its folder (another
    /// sweep's, or one still running there) returns its error without calling it, so a caller
    /// can announce the sweep there and not above a refusal.
    pub fn run_when_ready(
        &self,
        dir: &Path,
        opts: &RunOptions,
        ready: impl FnOnce(),
    ) -> Result<SweepOutcome, SweepError> {
        let start = Instant::now();
        let manifest = self.manifest()?;
        // (the folder is created only for a fresh sweep that is to run there: a refused one,
        // such as a --resume into a folder that does not exist, leaves none behind)
        let existing = read_manifest(dir)?;
        // A resumed sweep runs the folder's ranges, which its asked ones equal within
        // `RANGE_RTOL` (`150mm^2` for `1.5cm^2`): its cases are then the journal's, bit for bit.
        let resumed;
        let this = match (&existing, opts.resume) {
            (Some(m), true) if m.differences(&manifest).is_empty() => {
                let mut s = self.clone();
                for (v, f) in s.vars.iter_mut().zip(&m.variables) {
                    v.start = f.start;
                    v.end = f.end;
                }
                resumed = s;
                &resumed
            }
            _ => self,
        };
        let cases = this.cases()?;
        // The journal is locked before anything is read or written: a resumed sweep's before it
        // reads (and may rewrite) it, a fresh sweep's before its manifest.
        let (held, journal_read) = match (&existing, opts.resume) {
            (Some(m), true) => {
                let d = m.differences(&manifest);
                if !d.is_empty() {
                    return Err(SweepError::Resume(format!(
                        "cannot resume into {}: it holds a different sweep ({}). Resume with the same scenario and options, or choose another --out folder",
                        dir.display(),
                        d.join("; ")
                    )));
                }
                let held = Journal::open(dir)?;
                // only lines that are cases of this sweep with the same inputs are cases (a
                // journal of a release before the interior values were placed on 12 significant
                // digits, `Variable::at`, holds them unrounded: the same cases)
                let read = read_journal(dir, |r| {
                    cases.get(r.case).is_some_and(|c| {
                        c.values.len() == r.inputs.len()
                            && c.values.iter().zip(&r.inputs).all(|(&x, &y)| {
                                x == y || format!("{y:.11e}").parse::<f64>().ok() == Some(x)
                            })
                    })
                })?;
                (held, read)
            }
            (None, true) => return Err(nothing_to_resume(dir)),
            (Some(_), false) => {
                // a sweep still running there (its journal locked) is named as such: the
                // advice to resume would only meet its lock
                drop(Journal::open(dir)?);
                return Err(holds_a_sweep(dir));
            }
            (None, false) => {
                if dir.join(crate::results::JOURNAL).exists() {
                    // a sweep started there a moment ago holds it locked, before its manifest
                    drop(Journal::open(dir)?);
                    return Err(SweepError::Resume(format!(
                        "{} has a journal but no {MANIFEST}; choose another --out folder",
                        dir.display()
                    )));
                }
                if let Some(e) = others_files(dir) {
                    return Err(e);
                }
                // the journal first, created and locked, so that of two sweeps started into
                // this folder at once only one writes its manifest
                std::fs::create_dir_all(dir).map_err(|e| SweepError::io(dir, e))?;
                let held = Journal::create(dir)?;
                write_manifest(dir, &manifest)?;
                let sp = dir.join(SCENARIO);
                std::fs::write(&sp, &self.base.text).map_err(|e| SweepError::io(&sp, e))?;
                (held, JournalRead::default())
            }
        };
        ready();
        let JournalRead {
            cases: done,
            dropped,
            foreign,
        } = journal_read;
        let finished: std::collections::BTreeSet<usize> = done.iter().map(|r| r.case).collect();
        let todo: Vec<Case> = cases
            .iter()
            .filter(|c| !finished.contains(&c.index))
            .cloned()
            .collect();
        let reporter = Reporter::new(opts.progress, cases.len(), done.len());
        let journal = Mutex::new(held);
        let fresh = Mutex::new(Vec::with_capacity(todo.len()));
        run_cases(&this.base, &this.vars, &todo, opts.threads, |r| {
            reporter.case_done(r.status == Status::Failed);
            let res = journal
                .lock()
                .map_err(|_| SweepError::io(dir, "journal lock poisoned"))?
                .append(&r);
            if let Ok(mut f) = fresh.lock() {
                f.push(r);
            }
            res
        })?;
        reporter.finish();
        let computed = todo.len();
        let mut results = done;
        results.extend(fresh.into_inner().unwrap_or_default());
        results.sort_by_key(|r| r.case);
        let csv = dir.join(RESULTS_CSV);
        write_csv(&csv, &this.vars, &results)?;
        let pq = dir.join(RESULTS_PARQUET);
        write_parquet(&pq, &this.vars, &results)?;
        let units = dir.join(crate::results::RESULTS_UNITS);
        crate::results::write_units(&units, &this.vars, &results)?;
        Ok(SweepOutcome {
            total: cases.len(),
            already_done: cases.len() - computed,
            dropped_lines: dropped,
            foreign_lines: foreign,
            computed,
            failed: results
                .iter()
                .filter(|r| r.status == Status::Failed)
                .count(),
            elapsed: start.elapsed().as_secs_f64(),
            results,
            files: vec![csv, pq, units],
        })
    }
}
