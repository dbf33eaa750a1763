//! `sweep`, `optimize` and `figures`: design-space exploration on top of
//! [`freepiston_sweep`], for any machine kind (everything goes through
//! `freepiston::evaluate`).

mod figures;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use freepiston_sweep::optimize::{self as opt, Sense, Settings, Trial};
use freepiston_sweep::results::{
    case_metrics_json, metric_cell, metric_json, metric_keys, metric_unit_text, Status,
};
use freepiston_sweep::{
    parse_vary, plot, run_case, Base, Progress, RunOptions, Sampling, Sweep, SweepError,
};

use crate::Failure;

/// Arguments of `sweep`.
#[derive(Args, Debug)]
#[command(group(crate::scenario_group()))]
pub struct SweepArgs {
    /// A scenario file (TOML).
    file: Option<PathBuf>,
    /// A built-in scenario (see `freepiston presets`).
    #[arg(long)]
    preset: Option<String>,
    /// A field to vary: PATH=START..END:STEPS, e.g. piston.mass=200g..300g:5; add :log for
    /// log spacing; a bare number is SI. Repeat for a grid (the Cartesian product).
    #[arg(long, value_name = "PATH=START..END:STEPS", required = true)]
    vary: Vec<String>,
    /// Sample N cases from a Latin hypercube instead of the full grid (:STEPS not needed).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    lhs: Option<usize>,
    /// Seed of the Latin hypercube.
    #[arg(long, default_value_t = 1, requires = "lhs")]
    seed: u64,
    /// Output folder: sweep.json, journal.jsonl, results.csv, results.parquet, plots.
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    threads: Option<usize>,
    /// Continue the interrupted sweep in --out without recomputing its finished cases.
    #[arg(long)]
    resume: bool,
    /// HCCI engine: run the base scenario from its documented start to its limit cycle first,
    /// and start every case from that running engine's state (the restart.toml the base's run
    /// would write) instead of from rest; for designs next to a running one that have a limit
    /// cycle but do not start from rest (docs/presets/tian2009.md, "Start-up").
    #[arg(long)]
    warm_start: bool,
    /// A metric to plot (repeatable; default: eta_sys, energy_stored, peak_piston_speed, ...).
    #[arg(long, value_name = "KEY")]
    plot: Vec<String>,
    /// Write no plots.
    #[arg(long)]
    no_plots: bool,
    /// Print only errors (no progress).
    #[arg(long)]
    quiet: bool,
}

/// Arguments of `optimize`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("sense").required(true).args(["maximize", "minimize"])))]
#[command(group(crate::scenario_group()))]
pub struct OptimizeArgs {
    /// A scenario file (TOML).
    file: Option<PathBuf>,
    /// A built-in scenario (see `freepiston presets`).
    #[arg(long)]
    preset: Option<String>,
    /// The summary metric to optimise (a key of summary.json, nested keys joined by `.`).
    #[arg(long, value_name = "KEY")]
    objective: String,
    /// Look for the largest value.
    #[arg(long)]
    maximize: bool,
    /// Look for the smallest value.
    #[arg(long)]
    minimize: bool,
    /// A field and its bounds: PATH=LO..HI, e.g. piston.mass=200g..300g (:log for a log
    /// scale). Repeatable.
    #[arg(long, value_name = "PATH=LO..HI", required = true)]
    vary: Vec<String>,
    /// A constraint on a metric, KEY>=VALUE or KEY<=VALUE, e.g. 'frequency_hz>=290 Hz' (units
    /// allowed; quote it for the shell). Repeatable.
    #[arg(long, value_name = "CONSTRAINT")]
    constraint: Vec<String>,
    /// Most simulations to run.
    #[arg(long, default_value_t = 200, value_parser = crate::count)]
    max_evals: usize,
    /// Stop when the merits over the simplex vary by less than this (relative).
    #[arg(long, default_value = "1e-7")]
    tolerance: f64,
    /// Output folder: history.csv, optimum.toml, optimum.json, optimum/ (the optimum's run).
    #[arg(long)]
    out: PathBuf,
    /// HCCI engine: run the base scenario from its documented start to its limit cycle first,
    /// and start every design from that running engine's state instead of from rest (as
    /// `sweep --warm-start`).
    #[arg(long)]
    warm_start: bool,
    /// Print only errors.
    #[arg(long)]
    quiet: bool,
    /// Run by `design hcci`, which has its own advice on designs that do not start (and no
    /// `--warm-start`).
    #[arg(skip)]
    for_design: bool,
}

impl OptimizeArgs {
    /// The arguments `design hcci` runs: maximise `objective` of the scenario in `file`.
    pub fn for_design(
        file: PathBuf,
        objective: String,
        vary: Vec<String>,
        constraint: Vec<String>,
        max_evals: usize,
        out: PathBuf,
        quiet: bool,
    ) -> Self {
        OptimizeArgs {
            file: Some(file),
            preset: None,
            objective,
            maximize: true,
            minimize: false,
            vary,
            constraint,
            max_evals,
            tolerance: 1e-4,
            out,
            warm_start: false,
            quiet,
            for_design: true,
        }
    }
}

/// Arguments of `figures`.
#[derive(Args, Debug)]
pub struct FiguresArgs {
    /// Output folder: the figures (PNG + SVG), their data and figures.md.
    #[arg(long, required_unless_present = "list")]
    out: Option<PathBuf>,
    /// Only these figures (repeatable), e.g. riofrio-barth-fig3; see --list.
    #[arg(long, value_name = "ID")]
    only: Vec<String>,
    /// List the figures and exit.
    #[arg(long)]
    list: bool,
    /// Worker threads for the sweeps (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    threads: Option<usize>,
    /// Print only errors.
    #[arg(long)]
    quiet: bool,
}

fn fail(e: SweepError) -> Failure {
    if e.is_input() {
        Failure::input(e)
    } else {
        Failure::run(e)
    }
}

/// The base scenario from a file or a preset.
fn base(file: &Option<PathBuf>, preset: &Option<String>) -> Result<Base, Failure> {
    match (file, preset) {
        (Some(f), None) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| Failure::input(format!("cannot read {}: {e}", f.display())))?;
            Base::new(f.display().to_string(), text).map_err(fail)
        }
        (None, Some(p)) => Base::preset(p).map_err(fail),
        _ => Err(Failure::input(crate::NO_SCENARIO)),
    }
}

/// `--warm-start`: `base` (an HCCI engine without `[restart]`) run from its documented start
/// to its limit cycle, and replaced by the scenario started from the state at the end of that
/// run's last complete cycle (the `restart.toml` that `simulate` would write), so that every
/// case starts from a running engine. Designs next to a running one often have a limit cycle
/// that a start from rest does not reach (docs/presets/tian2009.md, "Start-up"); started from
/// the base's, a case says whether the design runs, not whether it starts.
fn warm_base(
    base: Base,
    vars: &[freepiston_sweep::Variable],
    quiet: bool,
) -> Result<Base, Failure> {
    let s = freepiston::Scenario::from_toml(&base.text).map_err(Failure::input)?;
    let freepiston::Scenario::Hcci(h) = s else {
        return Err(Failure::input(format!(
            "--warm-start: {} is a free-piston compressor, whose shots start from their set \
             state; --warm-start is for the HCCI engine, whose cases it starts from the base's limit \
             cycle",
            base.source
        )));
    };
    if h.restart.is_some() {
        return Err(Failure::input(format!(
            "--warm-start: {} starts from its [restart] state already, and so does every case of it; \
             drop --warm-start, or give the scenario without its [restart] tables",
            base.source
        )));
    }
    // (refused before the base's run, as the check of the warm base would after it)
    if let Some((v, why)) = vars
        .iter()
        .find_map(|v| h.unused_from_a_state(&v.path).map(|why| (v, why)))
    {
        return Err(warm_fail(SweepError::UnusedByRestart {
            path: v.path.clone(),
            why: why.to_string(),
        }));
    }
    if !quiet {
        eprintln!(
            "warm start: running {} from its documented start to its limit cycle ...",
            base.source
        );
    }
    let run = freepiston::hcci::simulate(&h).map_err(Failure::input)?;
    let net = run
        .model
        .network()
        .map_err(|e| Failure::input(freepiston::scenario::hcci::network_error(&e)))?;
    let at = run
        .status_cycle
        .map_or(String::new(), |c| format!(" at cycle {c}"));
    let Some(text) = crate::hcci_report::restart_text(&run, &net)? else {
        let why = match &run.failure {
            Some(e) => format!("its run failed{at}: {e}"),
            None if run.cycles.is_empty() => "no cycle of its run completed".to_string(),
            None => format!("its engine stopped running ({}{at})", run.status.as_str()),
        };
        return Err(Failure::run(format!(
            "--warm-start: {} has no running engine to start the cases from: {why}; run `freepiston \
             simulate` of it to see why, or sweep the restart.toml of a running engine near it",
            base.source
        )));
    };
    let last = run.cycles.last().map_or(0, |c| c.cycle);
    if !quiet {
        let reached = match run.converged_at {
            Some(c) if run.converged => format!("converged at cycle {c}"),
            _ => format!(
                "did not converge ({}; its last cycle is still changing)",
                run.status.as_str()
            ),
        };
        let hz = run
            .cycles
            .iter()
            .rev()
            .find_map(|c| c.frequency_hz)
            .map_or(String::new(), |f| format!(", {f:.1} Hz"));
        eprintln!(
            "warm start: the base {reached}{hz}; every case starts from its state at the end \
             of cycle {last} ({:.2} s)",
            run.wall_time
        );
    }
    Base::new(
        format!("{} (warm start from its cycle {last})", base.source),
        text,
    )
    .map_err(fail)
}

/// A check of the fields against a `--warm-start` base failed: a field that sets the documented
/// start is told so in the flag's terms (the scenario as given has no `[restart]`).
fn warm_fail(e: SweepError) -> Failure {
    match e {
        SweepError::UnusedByRestart { path, why } => Failure::input(format!(
            "--vary {path}: with --warm-start every case starts from the base's limit cycle, so \
             its runs do not use this field ({why}) and every case would run the same engine; \
             drop --warm-start to vary the documented start, or vary a field of the design"
        )),
        e => fail(e),
    }
}

/// The note after a sweep or an optimisation from rest of an HCCI engine in which `stalled`
/// cases (or trials) stopped in their first three cycles: they did not start, which says
/// little of whether they have a limit cycle.
fn start_up_note(base: &Base, results: &[freepiston_sweep::CaseResult], what: &str) {
    let from_rest = matches!(
        freepiston::Scenario::from_toml(&base.text),
        Ok(freepiston::Scenario::Hcci(h)) if h.restart.is_none()
    );
    let early = |e: &str| {
        ["stalled at cycle ", "misfire at cycle "].iter().any(|p| {
            e.strip_prefix(p)
                .and_then(|c| c.parse::<usize>().ok())
                .is_some_and(|c| c <= 3)
        })
    };
    let n = results
        .iter()
        .filter(|r| r.status == Status::Failed && r.error.as_deref().is_some_and(early))
        .count();
    if from_rest && n > 0 {
        println!(
            "  note: {n} {what} did not start from rest (stalled or misfired by cycle 3), which \
             does not mean they have no limit cycle: --warm-start starts each from the base's \
             limit cycle instead (docs/presets/tian2009.md, \"Start-up\")"
        );
    }
}

fn threads_ok(t: Option<usize>) -> Result<(), Failure> {
    if t == Some(0) {
        return Err(Failure::input(
            "--threads = 0: must be 1 or more (worker threads)",
        ));
    }
    Ok(())
}

/// Refuses an `--out` of `optimize` (and `design hcci`, which optimises into it) that is
/// another command's folder, before anything runs or is written: a sweep's (its tables would
/// read the optimisation's history and optimum as part of it, and a resumed sweep would not
/// know them) or a `simulate` run's (its `summary.json` would be left beside `optimum/` and
/// read as the optimum's). An earlier optimisation's folder is accepted: its files are
/// written again.
/// Refuse an `--out` of `optimize` or `design hcci` (`writes`: what the command writes there,
/// for the refusal) that holds a sweep or a `simulate` run; return the files of an earlier
/// optimisation there, which the command replaces (empty if none), for its note.
pub(crate) fn check_optimize_out(dir: &Path, writes: &str) -> Result<Vec<&'static str>, Failure> {
    // every way the folder cannot be used, before the search: the folder itself is made only
    // once the search has run (a refusal by its first run leaves none behind)
    crate::out_folder_probe(dir)?;
    if dir.join(freepiston_sweep::results::MANIFEST).exists() {
        return Err(Failure::input(format!(
            "--out {}: holds a sweep ({}); {writes}, so give it a folder of its own",
            dir.display(),
            freepiston_sweep::results::MANIFEST
        )));
    }
    match freepiston_sweep::run::other_run(dir) {
        Some((freepiston_sweep::run::OtherRun::Optimize, files)) => Ok(files),
        Some((kind, files)) => Err(Failure::input(format!(
            "--out {}: holds {} ({}); {writes}, and the run's files would be left beside them, so give it a folder of its own",
            dir.display(),
            kind.what(),
            files.join(", ")
        ))),
        None => Ok(Vec::new()),
    }
}

/// The note of a command that replaces an earlier optimisation in `dir` (`files`: its files
/// found there, from [`check_optimize_out`]).
pub(crate) fn note_replaced_optimisation(dir: &Path, files: &[&str], quiet: bool) {
    if !quiet && !files.is_empty() {
        eprintln!(
            "note: {} holds an earlier optimisation ({}); this run replaces it",
            dir.display(),
            files.join(", ")
        );
    }
}

fn file_list(dir: &Path, files: &[PathBuf]) -> String {
    files
        .iter()
        .map(|f| f.strip_prefix(dir).unwrap_or(f).display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A note on stderr for each range written without a unit (`bare`, as parsed) on a field that
/// has one: its bare numbers are read in SI, as `simulate` says of a scenario's bare numbers
/// (`piston.mass=4..6` is 4 kg to 6 kg).
fn bare_range_notes(texts: &[String], bare: &[bool], vars: &[freepiston_sweep::Variable]) {
    for ((text, &bare), v) in texts.iter().zip(bare).zip(vars) {
        let dimensional = v
            .unit
            .as_deref()
            .is_some_and(|u| !u.is_empty() && u != "-" && u != "SI");
        if bare && dimensional {
            eprintln!(
                "note: --vary {text} has no unit and is read in SI, as {} to {}",
                v.display(v.start),
                v.display(v.end)
            );
        }
    }
}

/// Run `sweep`.
pub fn sweep(a: SweepArgs) -> Result<(), Failure> {
    threads_ok(a.threads)?;
    let base = base(&a.file, &a.preset)?;
    let vars = a
        .vary
        .iter()
        .map(|v| parse_vary(v, a.lhs.is_none()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(fail)?;
    // a Latin hypercube draws its own values from each range: a number of steps would be ignored
    if let Some(n) = a.lhs {
        if let Some((text, v)) = a.vary.iter().zip(&vars).find(|(_, v)| v.steps.is_some()) {
            return Err(Failure::input(format!(
                "--vary {text}: with --lhs {n} the cases sample the whole range, so it takes no number of steps (:{}); give {}=LO..HI (with :log for a log scale), or drop --lhs for a grid",
                v.steps.unwrap_or_default(),
                v.path
            )));
        }
    }
    let sampling = match a.lhs {
        Some(n) => Sampling::Lhs {
            samples: n,
            seed: a.seed,
        },
        None => Sampling::Grid,
    };
    for k in &a.plot {
        base.check_metric("--plot", k, &vars).map_err(fail)?;
    }
    let bare: Vec<bool> = vars.iter().map(|v| v.unit.is_none()).collect();
    let sweep = Sweep::new(base, vars, sampling).map_err(fail)?;
    if !a.quiet {
        bare_range_notes(&a.vary, &bare, &sweep.vars);
    }
    // (every input checked on the base as given, then its limit cycle: its fields that set the
    // documented start are refused again, as for any base with a [restart] state)
    let sweep = if a.warm_start {
        // (an --out that cannot be used is refused before the base runs, as before any case)
        if !(a.resume && a.out.symlink_metadata().is_err()) {
            crate::out_folder_probe(&a.out)?;
        }
        freepiston_sweep::run::check_folder(&a.out, a.resume).map_err(fail)?;
        let warm = warm_base(sweep.base.clone(), &sweep.vars, a.quiet)?;
        Sweep::new(warm, sweep.vars, sweep.sampling).map_err(warm_fail)?
    } else {
        sweep
    };
    let total = sweep.cases().map_err(fail)?.len();
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let opts = RunOptions {
        threads: a.threads,
        resume: a.resume,
        progress: if a.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        },
    };
    // every input is checked: the folder is made (or, existing, probed) before the first case,
    // so that an --out that cannot be used is bad input told with the system's reason, as every
    // command's; a missing folder to --resume is left to the refusal below ("nothing to
    // resume"), which makes none
    if !(a.resume && a.out.symlink_metadata().is_err()) {
        crate::out_folder(&a.out)?;
    }
    // announced once the folder is this sweep's: a sweep refused there prints only its refusal
    let announce = || {
        if !a.quiet {
            let how = match &sweep.sampling {
                Sampling::Grid => "full grid".to_string(),
                Sampling::Lhs { samples, seed } => {
                    format!("Latin hypercube of {samples}, seed {seed}")
                }
            };
            println!(
                "sweep of {}: {} case{} ({how}) on {threads} thread{} into {}",
                sweep.base.source,
                total,
                if total == 1 { "" } else { "s" },
                if threads == 1 { "" } else { "s" },
                a.out.display()
            );
            for v in &sweep.vars {
                println!("  {}", v.describe());
            }
            // (checked once the folder is this sweep's, and only to be told)
            if let Ok(Some(refused)) = sweep.refused_cases() {
                if let Some((case, why)) = refused.first() {
                    eprintln!(
                        "warning: {} of {total} case{} refused by the scenario's field checks \
                         (recorded as failed, not run); the first, case {case}: {why}",
                        refused.len(),
                        match (total == 1, refused.len() == 1) {
                            (true, _) => " is",
                            (false, true) => "s is",
                            (false, false) => "s are",
                        }
                    );
                }
            }
        }
    };
    let out = sweep
        .run_when_ready(&a.out, &opts, announce)
        .map_err(fail)?;
    let mut files = out.files.clone();
    if !a.no_plots {
        let metrics = plot::choose_metrics(&a.plot, &out.results).map_err(fail)?;
        if !a.quiet {
            for n in plot::unplotted_notes(&a.plot, &out.results) {
                eprintln!("note: {n}");
            }
        }
        let title = format!("{} sweep", sweep.base.source.trim_start_matches("preset "));
        files.extend(
            plot::write_sweep_plots(
                &a.out,
                &title,
                &sweep.vars,
                &sweep.sampling,
                &out.results,
                &metrics,
            )
            .map_err(fail)?,
        );
    }
    if !a.quiet {
        if a.resume {
            println!(
                "resumed: {} of {} cases were already done; computed the other {}",
                out.already_done, out.total, out.computed
            );
        }
        println!(
            "done: {} case{} computed in {:.2} s ({:.1} cases/s), {} of {} failed",
            out.computed,
            if out.computed == 1 { "" } else { "s" },
            out.elapsed,
            out.computed as f64 / out.elapsed.max(1e-9),
            out.failed,
            out.total
        );
        if out.dropped_lines > 0 {
            println!(
                "  ({} unreadable journal line(s), such as one cut short by an interruption, were dropped and their cases recomputed)",
                out.dropped_lines
            );
        }
        if out.foreign_lines > 0 {
            println!(
                "  ({} journal line(s) are not cases of this sweep (a case number it does not have, or other inputs): left out of the tables, and the sweep's own cases run)",
                out.foreign_lines
            );
        }
        print_best(&sweep, &out.results);
        if let Some(r) = out.results.iter().find(|r| r.status == Status::Failed) {
            println!(
                "  first failed case {}: {}",
                r.case,
                r.error.as_deref().unwrap_or("")
            );
        }
        start_up_note(&sweep.base, &out.results, "case(s)");
        println!("wrote {}/{}", a.out.display(), file_list(&a.out, &files));
    }
    if out.failed == out.total && out.total > 0 {
        let why = out
            .results
            .first()
            .and_then(|r| r.error.clone())
            .unwrap_or_default();
        return Err(Failure::run(format!(
            "every case of the sweep failed; the first: {why}"
        )));
    }
    Ok(())
}

/// Prints the range of the main metrics and where the best eta_sys is.
fn print_best(sweep: &Sweep, results: &[freepiston_sweep::CaseResult]) {
    let keys = metric_keys(results);
    // an HCCI case that ran out of cycles before its cycle repeated reports a cycle still
    // changing: said so, and left out of "largest at" while some case did converge
    let unconverged = |r: &freepiston_sweep::CaseResult| r.metric("converged") == Some(0.0);
    let ran = results.iter().filter(|r| r.status == Status::Ok);
    let n_unconverged = ran.clone().filter(|r| unconverged(r)).count();
    let all_unconverged = n_unconverged == ran.count();
    if n_unconverged > 0 {
        // a piston that strikes its head or end stop in (nearly) every cycle never converges:
        // a cycle with an impact does not count, so more cycles do not help (`simulate` says
        // so of one run; here the impact counts against the cycles tell it)
        let strikes = |r: &freepiston_sweep::CaseResult| {
            let n = r.metric("cycles").unwrap_or(0.0);
            let most = |k: &str| r.metric(k).is_some_and(|c| n >= 2.0 && c >= 0.9 * n);
            most("head_impact_count") || most("end_impact_count")
        };
        let n_strikes = results
            .iter()
            .filter(|r| r.status == Status::Ok && unconverged(r) && strikes(r))
            .count();
        let why = match (n_strikes, n_unconverged - n_strikes) {
            (0, _) => "raise simulation.max_cycles, or simulation.end_time".to_string(),
            (k, 0) => format!(
                "{} in (nearly) every cycle, and a cycle with an impact never counts as \
                 converged, so more cycles do not help (head_impact_count, end_impact_count; \
                 `simulate` of one says which stop)",
                if k == 1 {
                    "it strikes the head or the end stop"
                } else {
                    "they strike the head or the end stop"
                }
            ),
            (k, m) => format!(
                "{k} of them strike the head or the end stop in (nearly) every cycle, and a \
                 cycle with an impact never counts as converged (head_impact_count, \
                 end_impact_count); the other {m} may with a higher simulation.max_cycles or \
                 simulation.end_time"
            ),
        };
        println!(
            "  note: {n_unconverged} case(s) did not converge (converged = 0 in results.csv): their metrics are of a cycle still changing, not of a limit cycle ({why}){}",
            if all_unconverged {
                ""
            } else {
                "; the ranges below leave them out"
            }
        );
    }
    // skip-fire: the piston turns back short of the ports after a firing and recompresses
    // the burned charge; the cycle spans several of its oscillations (`simulate` warns of it)
    let skip_fire = results
        .iter()
        .filter(|r| r.status == Status::Ok)
        .filter(|r| r.metric("oscillations_per_cycle").is_some_and(|n| n > 1.0))
        .count();
    if skip_fire > 0 {
        println!(
            "  note: {skip_fire} case(s) skip-fire (oscillations_per_cycle above 1 in results.csv): the piston oscillates several times per fired cycle, and their frequency_hz and powers are of the whole cycle, not of the piston's oscillation"
        );
    }
    for k in plot::DEFAULT_METRICS
        .iter()
        .filter(|k| keys.iter().any(|x| x == *k))
        .take(3)
    {
        let ok: Vec<&freepiston_sweep::CaseResult> = results
            .iter()
            .filter(|r| r.status == Status::Ok && r.metric(k).is_some())
            .filter(|r| all_unconverged || !unconverged(r))
            .collect();
        let Some(best) = ok.iter().max_by(|a, b| {
            a.metric(k)
                .unwrap_or(0.0)
                .total_cmp(&b.metric(k).unwrap_or(0.0))
        }) else {
            continue;
        };
        let lo = ok
            .iter()
            .filter_map(|r| r.metric(k))
            .fold(f64::INFINITY, f64::min);
        let at: Vec<String> = sweep
            .vars
            .iter()
            .zip(&best.inputs)
            .map(|(v, &x)| format!("{} = {}", v.path, v.display(x)))
            .collect();
        println!(
            "  {k}: {} .. {} (largest at case {}: {})",
            fmt_metric(k, lo),
            fmt_metric(k, best.metric(k).unwrap_or(f64::NAN)),
            best.case,
            at.join(", ")
        );
    }
}

fn fmt_metric(key: &str, x: f64) -> String {
    match plot::metric_unit(key) {
        // an efficiency in % (eta_sys, indicated_efficiency, overall_efficiency.tian), as the
        // plots draw it
        Some(_) if plot::in_percent(key) => format!("{:.2} %", 100.0 * x),
        // a count (steps, evaluations, cycles) in full, not rounded to four digits
        Some(d)
            if d == freepiston_units::Dimension::DIMENSIONLESS
                && x.fract() == 0.0
                && x.abs() < 1e15 =>
        {
            format!("{x:.0}")
        }
        Some(d) => freepiston_units::format_si(x, d),
        // the simulator's speed, not the engine's frequency
        None if plot::WALL_CLOCK_RATES.contains(&key) => {
            format!("{x:.1} {}", plot::WALL_CLOCK_UNIT)
        }
        None => format!("{x:.6}"),
    }
}

/// `  constraint x_tdc>=0.02mm: x_tdc = 90.98 µm (bound 20 µm)`: the optimum's value of a
/// constraint's metric in the unit [`fmt_metric`] picks, and the bound in the same unit where
/// the constraint was written in another one, so the two read side by side.
fn constraint_line(c: &freepiston_sweep::optimize::Constraint, value: f64) -> String {
    let bound = fmt_metric(&c.key, c.bound);
    let as_written = c.text.replace(' ', "").contains(&bound.replace(' ', ""));
    // within 0.1 % of its bound the value's four digits can read as the bound itself
    // (`x_bdc = 8.7 mm` for 8.69992 mm against x_bdc<=8.7mm): the slack is given
    let scale = c.bound.abs().max(1e-300);
    let slack = match c.relation {
        freepiston_sweep::optimize::Relation::AtLeast => (value - c.bound) / scale,
        freepiston_sweep::optimize::Relation::AtMost => (c.bound - value) / scale,
    };
    let slack = if value != c.bound && slack.is_finite() && slack.abs() < 1e-3 {
        format!(
            ", relative {} {:.1e}",
            if slack >= 0.0 { "slack" } else { "violation" },
            slack.abs()
        )
    } else {
        String::new()
    };
    format!(
        "  constraint {}: {} = {}{}{slack}",
        c.text,
        c.key,
        fmt_metric(&c.key, value),
        if as_written {
            String::new()
        } else {
            format!(" (bound {bound})")
        }
    )
}

/// Warn of a search box's end that the scenario's field checks refuse (`piston.mass=-200g..300g`:
/// the search would spend evaluations there, each a failed design), as `sweep` warns of its
/// refused cases. Each variable's ends are checked with the others at their centres.
fn refused_bounds(
    base: &freepiston_sweep::Base,
    vars: &[freepiston_sweep::Variable],
    texts: &[String],
) {
    let centre: Vec<f64> = vars.iter().map(|v| v.at(0.5)).collect();
    for (i, (v, text)) in vars.iter().zip(texts).enumerate() {
        for x in [v.start, v.end] {
            let mut values = centre.clone();
            values[i] = x;
            let refused = base
                .case_text(vars, &values)
                .map_err(|e| e.to_string())
                .and_then(|t| freepiston::Scenario::from_toml(&t).map_err(|e| e.to_string()));
            if let Err(why) = refused {
                eprintln!(
                    "warning: --vary {text}: the bound {} is refused by the scenario's field checks ({why}); designs there are failed evaluations: narrow the range to the allowed values",
                    v.display(x)
                );
            }
        }
    }
}

/// Writes the optimisation history as CSV, and its columns' units as `history_units.json`
/// beside it.
fn write_history(
    path: &Path,
    vars: &[freepiston_sweep::Variable],
    objective: &str,
    history: &[Trial],
) -> Result<(), Failure> {
    let results: Vec<freepiston_sweep::CaseResult> =
        history.iter().map(|t| t.result.clone()).collect();
    let keys = metric_keys(&results);
    let mut header = vec!["eval".to_string()];
    header.extend(vars.iter().map(|v| v.column()));
    header.extend(
        [
            "status",
            "error",
            &format!("objective ({objective})"),
            "violation",
            "feasible",
            "merit",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    header.extend(keys.iter().cloned());
    let rows: Vec<Vec<String>> = history
        .iter()
        .map(|t| {
            let mut row = vec![t.eval.to_string()];
            row.extend(t.result.inputs.iter().map(|x| format!("{x:?}")));
            row.push(t.result.status.as_str().into());
            row.push(t.result.error.clone().unwrap_or_default());
            // empty for a failed evaluation, whose value the search does not compare (a run
            // that stalled reports figures of an incomplete cycle; they stay in the metric
            // columns, flagged by the status)
            row.push(if t.result.status == Status::Ok {
                t.objective.map(metric_cell).unwrap_or_default()
            } else {
                String::new()
            });
            // empty when a constraint's metric is unknown (a failed or unmeasured case)
            row.push(t.violation.map(|x| format!("{x:?}")).unwrap_or_default());
            // a flag is 1 or 0, as the flags among the metrics here and in results.csv
            row.push(u8::from(t.feasible).to_string());
            row.push(format!("{:?}", t.merit));
            row.extend(
                keys.iter()
                    .map(|k| t.result.metric(k).map(metric_cell).unwrap_or_default()),
            );
            row
        })
        .collect();
    freepiston_report::write_csv_rows(path, &header, &rows).map_err(Failure::run)?;
    let units = path.with_file_name(freepiston_sweep::results::HISTORY_UNITS);
    freepiston_sweep::results::write_history_units(&units, vars, objective, &results).map_err(fail)
}

/// `simulate FILE --out DIR --quiet`, in this process.
fn simulate_into(file: &Path, out: &Path) -> Result<(), Failure> {
    use clap::Parser;
    #[derive(Parser)]
    struct Simulate {
        #[command(flatten)]
        args: crate::simulate::Args,
    }
    let parsed = Simulate::try_parse_from([
        std::ffi::OsStr::new("simulate"),
        file.as_os_str(),
        std::ffi::OsStr::new("--out"),
        out.as_os_str(),
        std::ffi::OsStr::new("--quiet"),
    ])
    .map_err(|e| Failure::run(format!("internal: {e}")))?;
    crate::simulate::run(parsed.args)
}

/// Run `optimize`.
pub fn optimize(a: OptimizeArgs) -> Result<(), Failure> {
    let base = base(&a.file, &a.preset)?;
    let mut vars = a
        .vary
        .iter()
        .map(|v| parse_vary(v, false))
        .collect::<Result<Vec<_>, _>>()
        .map_err(fail)?;
    // the search moves continuously between the bounds: a number of steps would be ignored
    if let Some((text, v)) = a.vary.iter().zip(&vars).find(|(_, v)| v.steps.is_some()) {
        return Err(Failure::input(format!(
            "--vary {text}: optimize searches the whole range between the bounds, so it takes no number of steps (:{}); give {}=LO..HI, with :log for a log scale",
            v.steps.unwrap_or_default(),
            v.path
        )));
    }
    let bare: Vec<bool> = vars.iter().map(|v| v.unit.is_none()).collect();
    base.check(&mut vars).map_err(fail)?;
    if !a.quiet {
        bare_range_notes(&a.vary, &bare, &vars);
    }
    // `=<` / `=>` written for `<=` / `>=` made the key `peak_piston_speed=`, an unknown metric
    if let Some(c) = a
        .constraint
        .iter()
        .find(|c| c.contains("=<") || c.contains("=>"))
    {
        return Err(Failure::input(format!(
            "--constraint {c}: write the comparison as `<=` or `>=` (e.g. {})",
            c.replacen("=<", "<=", 1).replacen("=>", ">=", 1)
        )));
    }
    // an unknown key first: its bound's unit cannot be checked against a metric it is not
    for c in &a.constraint {
        if let Some(key) = opt::constraint_key(c) {
            base.check_metric("--constraint", key, &vars)
                .map_err(fail)?;
        }
    }
    let constraints = a
        .constraint
        .iter()
        .map(|c| opt::parse_constraint(c))
        .collect::<Result<Vec<_>, _>>()
        .map_err(fail)?;
    base.check_metric("--objective", &a.objective, &vars)
        .map_err(fail)?;
    for c in &constraints {
        base.check_metric("--constraint", &c.key, &vars)
            .map_err(fail)?;
    }
    let sense = if a.maximize {
        Sense::Maximize
    } else {
        Sense::Minimize
    };
    let earlier = check_optimize_out(
        &a.out,
        "optimize writes history.csv, history_units.json, optimum.toml, optimum.json and optimum/",
    )?;
    note_replaced_optimisation(&a.out, &earlier, a.quiet);
    let settings = Settings {
        max_evals: a.max_evals,
        tolerance: a.tolerance,
    };
    // the problem is checked before it is announced: a refusal prints only itself
    opt::check_problem(&vars, &settings).map_err(fail)?;
    // (as `sweep --warm-start`: the fields checked on the base as given, then on its limit
    // cycle's scenario)
    let base = if a.warm_start {
        let warm = warm_base(base, &vars, a.quiet)?;
        warm.check(&mut vars).map_err(warm_fail)?;
        warm
    } else {
        base
    };
    refused_bounds(&base, &vars, &a.vary);
    if !a.quiet {
        println!(
            "optimize {} of {}: {} {} over {}{}",
            a.objective,
            base.source,
            if a.maximize { "maximize" } else { "minimize" },
            a.objective,
            vars.iter()
                .map(|v| v.describe())
                .collect::<Vec<_>>()
                .join(", "),
            if constraints.is_empty() {
                String::new()
            } else {
                format!(
                    " subject to {}",
                    constraints
                        .iter()
                        .map(|c| c.text.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
    }
    let start = Instant::now();
    let mut best: Option<f64> = None;
    let mut last_line = String::new();
    let quiet = a.quiet;
    let objective = a.objective.clone();
    let vars_ref = &vars;
    let base_ref = &base;
    let constraints_ref = &constraints;
    let report = opt::optimize(&vars, &a.objective, sense, &constraints, &settings, |c| {
        let r = run_case(base_ref, vars_ref, c);
        if !quiet {
            let f = r.metric(&objective);
            let feasible = r.status == Status::Ok
                && constraints_ref
                    .iter()
                    .all(|k| r.metric(&k.key).is_some_and(|v| k.violation(v) == 0.0));
            if let (Some(f), true) = (f, feasible) {
                // print clear improvements only
                let step = 1e-6 * f.abs().max(1e-300);
                let better = match (best, sense) {
                    (None, _) => true,
                    (Some(b), Sense::Maximize) => f > b + step,
                    (Some(b), Sense::Minimize) => f < b - step,
                };
                if better {
                    best = Some(f);
                    let at: Vec<String> = vars_ref
                        .iter()
                        .zip(&c.values)
                        .map(|(v, &x)| format!("{} = {}", v.path, v.display(x)))
                        .collect();
                    // an improvement below the printed digits would repeat the last line
                    let line = format!("{} at {}", fmt_metric(&objective, f), at.join(", "));
                    if line != last_line {
                        eprintln!("  eval {:>3}: {objective} = {line}", c.index);
                        last_line = line;
                    }
                }
            }
        }
        r
    })
    .map_err(fail)?;
    let elapsed = start.elapsed().as_secs_f64();
    // created once the search has run: a refusal (an input found wrong by the first run)
    // leaves no folder behind
    crate::out_folder(&a.out)?;
    let hist = a.out.join("history.csv");
    write_history(&hist, &vars, &a.objective, &report.history)?;
    if !a.quiet && !a.for_design {
        let results: Vec<_> = report.history.iter().map(|t| t.result.clone()).collect();
        start_up_note(&base, &results, "design(s) tried");
    }
    let Some(optimum) = report.optimum() else {
        let why = report
            .no_optimum(&a.objective)
            .map_or_else(|| "no optimum".to_string(), |w| w.to_string());
        // the design that came closest, and which constraints it missed by how much (a bare
        // "none satisfies" left the user to dig the blocker out of history.csv)
        let closest = report
            .history
            .iter()
            .filter(|t| t.result.status == Status::Ok && t.objective.is_some())
            .filter_map(|t| Some((t, t.violation?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(t, _)| {
                let missed: Vec<String> = constraints
                    .iter()
                    .filter_map(|c| {
                        let v = t.result.metric(&c.key)?;
                        (c.violation(v) > 0.0).then(|| {
                            format!("{} = {} against {}", c.key, fmt_metric(&c.key, v), c.text)
                        })
                    })
                    .collect();
                // a closest design on the edge of the searched box may lie beyond it
                let edges: Vec<String> = vars
                    .iter()
                    .zip(&t.result.inputs)
                    .filter_map(|(v, &x)| {
                        let (lo, hi) = (v.start.min(v.end), v.start.max(v.end));
                        // within a thousandth of the range, in the search's own scale
                        let log =
                            v.spacing == freepiston_sweep::Spacing::Log && lo > 0.0 && x > 0.0;
                        let near = |b: f64| {
                            if log {
                                (x.ln() - b.ln()).abs() <= 1e-3 * (hi.ln() - lo.ln())
                            } else {
                                (x - b).abs() <= 1e-3 * (hi - lo)
                            }
                        };
                        let edge = if near(hi) {
                            "upper"
                        } else if near(lo) {
                            "lower"
                        } else {
                            return None;
                        };
                        // in a readable unit (`16.33 g`, not `0.016327 kg`)
                        let unit = v.unit.as_deref().unwrap_or("");
                        let shown = freepiston_units::parse_quantity(&format!("{x} {unit}"))
                            .map_or_else(
                                |_| format!("{x} {unit}"),
                                |q| freepiston_units::format_si(q.value, q.dimension),
                            );
                        Some(format!(
                            "{} = {} on the {edge} end of its range",
                            v.path,
                            shown.trim()
                        ))
                    })
                    .collect();
                let edges = if edges.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (with {}: the constraints may be met beyond it; widen the range)",
                        edges.join(" and ")
                    )
                };
                format!(
                    "; the closest, eval {}, missed {}{edges}",
                    t.eval,
                    missed.join(" and ")
                )
            })
            .unwrap_or_default();
        return Err(Failure::run(format!(
            "no optimum: {why}; {} evaluations, {}{closest}; see {}",
            report.history.len(),
            report.stop,
            hist.display()
        )));
    };
    let text = base
        .saved_case_text(&vars, &optimum.result.inputs)
        .map_err(|e| Failure::run(format!("internal: {e}")))?;
    let values = vars
        .iter()
        .zip(&optimum.result.inputs)
        .map(|(v, &x)| format!("{} = {}", v.path, v.display(x)))
        .collect::<Vec<_>>()
        .join(", ");
    let what = format!(
        "{} {} of {}",
        if a.maximize { "maximize" } else { "minimize" },
        a.objective,
        base.source
    );
    let header = format!("# The optimum found by `freepiston optimize` ({what}).\n# {values}\n");
    // the base's description gives the base's values ("M = 250 g …"), which the optimum
    // changed: the optimum's says what it is, and quotes the base's as the base's
    let base_description = base
        .text
        .parse::<freepiston_sweep::toml::Table>()
        .ok()
        .and_then(|t| t.get("description")?.as_str().map(str::to_string))
        .filter(|d| !d.trim().is_empty())
        .map_or_else(String::new, |d| format!("; the base: {d}"));
    let text = freepiston::evaluate::set_field(
        &text,
        "description",
        freepiston_sweep::toml::Value::String(format!(
            "the optimum of `freepiston optimize` ({what}): {values}{base_description}"
        )),
    )
    .unwrap_or(text);
    let toml_path = a.out.join("optimum.toml");
    std::fs::write(&toml_path, header + &text)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", toml_path.display())))?;
    let summary = serde_json::json!({
        "scenario": base.source,
        "objective": a.objective,
        "sense": sense,
        "optimum": vars.iter().zip(&optimum.result.inputs).map(|(v, &x)| (v.column(), if v.integer { metric_json(x) } else { serde_json::Value::from(x) })).collect::<serde_json::Map<_, _>>(),
        "objective_value": optimum.objective.map(metric_json),
        "objective_unit": metric_unit_text(&a.objective),
        "constraints": constraints.iter().map(|c| serde_json::json!({
            "constraint": c.text,
            "value": optimum.result.metric(&c.key).map(metric_json),
            "unit": metric_unit_text(&c.key),
            "satisfied": optimum.result.metric(&c.key).is_some_and(|v| c.violation(v) == 0.0),
        })).collect::<Vec<_>>(),
        "at_bound": vars.iter().zip(&optimum.result.inputs).filter(|(v, &x)| {
            let u = opt::unit_position(v, x);
            !(1e-6..=1.0 - 1e-6).contains(&u)
        }).map(|(v, _)| v.path.clone()).collect::<Vec<_>>(),
        "evaluations": report.history.len(),
        "stop": report.stop,
        "wall_time": elapsed,
        // the metrics history.csv has columns for, a value the optimum did not measure (an
        // arrival speed where the piston turned back) as null rather than left out
        "metrics": case_metrics_json(&optimum.result),
        // every metric's SI unit, as results_units.json gives them ("-" dimensionless, null
        // where the name does not say)
        "metric_units": metric_keys(std::slice::from_ref(&optimum.result)).iter().map(|k| (k.clone(), metric_unit_text(k).into())).collect::<serde_json::Map<_, _>>(),
    });
    let json_path = a.out.join("optimum.json");
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n",
    )
    .map_err(|e| Failure::run(format!("cannot write {}: {e}", json_path.display())))?;
    let run_dir = a.out.join("optimum");
    let run = simulate_into(&toml_path, &run_dir);
    if optimum.result.metric("converged") == Some(0.0) {
        eprintln!(
            "warning: the optimum's run did not converge (converged = 0): its metrics are of a cycle still changing; raise simulation.max_cycles, or add --constraint \"converged>=1\""
        );
    }
    if !a.quiet {
        let at: Vec<String> = vars
            .iter()
            .zip(&optimum.result.inputs)
            .map(|(v, &x)| format!("{} = {}", v.path, v.display(x)))
            .collect();
        println!(
            "optimum after {} evaluations ({:.2} s; {}): {} = {} at {}",
            report.history.len(),
            elapsed,
            report.stop,
            a.objective,
            fmt_metric(&a.objective, optimum.objective.unwrap_or(f64::NAN)),
            at.join(", ")
        );
        for c in &constraints {
            if let Some(v) = optimum.result.metric(&c.key) {
                println!("{}", constraint_line(c, v));
            }
        }

        if let Some(b) = summary["at_bound"].as_array().filter(|b| !b.is_empty()) {
            println!(
                "  note: the optimum is at the bound of {} — widen the range to look further",
                b.iter()
                    .filter_map(|x| x.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        // the optimum's own run's warnings (its summary.json), which the search's lines do
        // not show
        let warnings: Vec<String> = std::fs::read_to_string(run_dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["warnings"].as_array().cloned())
            .unwrap_or_default()
            .iter()
            .filter_map(|w| w.as_str().map(str::to_string))
            .collect();
        for w in &warnings {
            println!("  warning (the optimum's run, optimum/summary.json): {w}");
        }
        // a search from the base's limit cycle: whether its optimum starts from rest too
        if a.warm_start {
            if let Ok(freepiston::Scenario::Hcci(h)) = freepiston::Scenario::from_toml(&text) {
                println!(
                    "  {}",
                    crate::design::from_rest_line(
                        &h,
                        "every run of the search started from the base's limit cycle \
                         (--warm-start)"
                    )
                );
            }
        }
        println!(
            "wrote {}/history.csv (its units in history_units.json), optimum.toml, optimum.json and the optimum's run in optimum/",
            a.out.display()
        );
    }
    run
}

/// Run `figures`.
pub fn figures(a: FiguresArgs) -> Result<(), Failure> {
    figures::run(a)
}

#[cfg(test)]
mod tests {
    use super::{constraint_line, fmt_metric, write_history};
    use freepiston_sweep::optimize::{parse_constraint, Trial};
    use freepiston_sweep::{CaseResult, Status};

    /// A failed evaluation's objective cell is empty (the search compares only successful
    /// ones), while its metric columns keep what its run reported; `history_units.json` names
    /// the unit of every column.
    #[test]
    fn a_failed_evaluation_has_no_objective_in_the_history() {
        let trial = |eval: usize, status: Status, x: f64| Trial {
            eval,
            result: CaseResult {
                case: eval,
                inputs: vec![],
                status,
                error: (status == Status::Failed).then(|| "stalled at cycle 4".into()),
                metrics: [("x".to_string(), x)].into_iter().collect(),
                unmeasured: Default::default(),
            },
            objective: Some(x),
            violation: Some(0.0),
            feasible: status == Status::Ok,
            merit: -x,
        };
        let dir = std::env::temp_dir().join(format!("fp-history-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("history.csv");
        let history = [trial(0, Status::Ok, 0.07), trial(1, Status::Failed, 0.38)];
        write_history(&path, &[], "x", &history).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        // history_units.json, written beside it, names every column of it
        let units = dir.join(freepiston_sweep::results::HISTORY_UNITS);
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&units).unwrap()).unwrap();
        let named: std::collections::BTreeSet<&str> =
            j.as_object().unwrap().keys().map(String::as_str).collect();
        let header: std::collections::BTreeSet<&str> =
            text.lines().next().unwrap().split(',').collect();
        assert_eq!(named, header);
        std::fs::remove_dir_all(&dir).ok();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        let at = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
        let (objective, metric) = (at("objective (x)"), at("x"));
        assert_eq!(rows[1][objective], "0.07", "{text}");
        assert_eq!(rows[2][objective], "", "{text}");
        assert_eq!(rows[2][metric], "0.38", "{text}");
    }

    /// Counts print in full (35945 steps, not a 4-digit 35950), efficiencies in %, other
    /// dimensionless values as before.
    #[test]
    fn counts_print_in_full_and_efficiencies_in_percent() {
        assert_eq!(fmt_metric("rhs_evaluations", 35945.0), "35945");
        assert_eq!(fmt_metric("steps", 4761.0), "4761");
        assert_eq!(fmt_metric("eta_sys", 0.1523), "15.23 %");
        assert_eq!(fmt_metric("eta_sys", 0.0), "0.00 %");
        assert_eq!(fmt_metric("indicated_efficiency", 0.2445), "24.45 %");
        assert_eq!(fmt_metric("overall_efficiency.tian", 0.0713), "7.13 %");
    }

    /// A bound written in another unit than the value prints in is repeated in the value's unit;
    /// one written as it prints is not repeated.
    #[test]
    fn a_constraint_line_shows_the_bound_in_the_values_unit() {
        let c = parse_constraint("x_tdc>=0.02mm").unwrap();
        assert_eq!(
            constraint_line(&c, 90.98e-6),
            "  constraint x_tdc>=0.02mm: x_tdc = 90.98 µm (bound 20 µm)"
        );
        let c = parse_constraint("frequency_hz>=297Hz").unwrap();
        assert_eq!(
            constraint_line(&c, 300.0),
            "  constraint frequency_hz>=297Hz: frequency_hz = 300 Hz"
        );
        // on the bound to four digits: the slack is given
        let c = parse_constraint("x_bdc<=8.7mm").unwrap();
        assert_eq!(
            constraint_line(&c, 8.69992e-3),
            "  constraint x_bdc<=8.7mm: x_bdc = 8.7 mm, relative slack 9.2e-6"
        );
        let c = parse_constraint("converged>=1").unwrap();
        assert_eq!(
            constraint_line(&c, 1.0),
            "  constraint converged>=1: converged = 1"
        );
    }
}
