//! Reports of an HCCI engine run: `summary.json`, `cycles.csv`, `timeseries.csv` (the last
//! cycles), and plots (the pressure trace of one converged cycle, P-V, piston motion, reed lift,
//! cycle-by-cycle frequency and peak pressure).
//!
//! A value the run could not measure is written as unknown, never as 0: `null` in
//! `summary.json`, an empty cell in `cycles.csv`, "–" on the console. Unknown are the frequency
//! of a cycle without a next TDC (the last one: the run does not analyse the TDC after it, the
//! cycle after it being incomplete) and the powers made from it, the
//! ignition timing of a cycle that did not ignite (or has no TDC), and the efficiencies and fuel
//! retention of a cycle that inducted no fuel.

use std::path::Path;

use freepiston::hcci::{summarize, CycleMetrics, HcciRun, RunStatus};
use freepiston::network::{EventKind, Network};
use freepiston::refine::refined;
use freepiston::solver::RunOutput;
use freepiston::timeseries::{columns, Columns};
use freepiston_report::{write_csv_rows, Figure, Panel, Series, SeriesStyle, Table};
use serde_json::{json, Value};

use crate::simulate::{pick_records, thinned, Outputs, Thinning};
use crate::Failure;

/// The tables this report writes into its folder.
pub const TABLES: &[&str] = &[
    "summary.json",
    "cycles.csv",
    "timeseries.csv",
    "events.csv",
    RESTART,
];

/// The figures this report writes into its folder (each as `.png` and `.svg`).
pub const FIGURES: &[&str] = &["pressure_cycle", "pv_cylinder", "piston", "reed", "cycles"];

fn io<E: std::fmt::Display>(e: E) -> Failure {
    Failure::run(e)
}

fn col(c: &Columns, name: &str, scale: f64) -> Vec<f64> {
    c.get(name)
        .map(|v| v.iter().map(|x| x * scale).collect())
        .unwrap_or_default()
}

/// A CSV cell: the value, or an empty cell when it is unknown.
fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, freepiston_report::format_csv_f64)
}

/// One row of `cycles.csv`, with empty cells for what the cycle could not measure: the
/// frequency and the powers made from it without a next TDC, the ignition timing without an
/// ignition (or a TDC), and the trapping efficiency without a delivered charge (each `None` in
/// the library), and the efficiencies and the fuel retention without inducted fuel (also
/// `None`).
fn cycle_row(c: &CycleMetrics) -> Vec<String> {
    let f = |v: f64| freepiston_report::format_csv_f64(v);
    let ignition = c.ignition_minus_tdc;
    vec![
        c.cycle.to_string(),
        f(c.t_start),
        cell(c.frequency_hz),
        f(c.stroke),
        c.oscillations.to_string(),
        f(c.x_tdc),
        f(c.x_bdc),
        f(c.compression_ratio_geometric),
        f(c.compression_ratio_actual),
        f(c.peak_pressure),
        f(c.peak_temperature),
        u8::from(c.ignited).to_string(),
        cell(ignition),
        f(c.indicated_work),
        cell(c.indicated_power),
        cell(c.indicated_efficiency),
        f(c.fuel_inducted),
        f(c.fuel_burned),
        cell(c.fuel_retention),
        f(c.delivery_ratio),
        f(c.intake_ratio),
        cell(c.trapping_efficiency),
        f(c.charging_efficiency),
        f(c.delivered_air),
        f(c.delivery_pressure),
        cell(c.air_power_tian),
        cell(c.air_power_eq5),
        cell(c.overall_efficiency_tian),
        cell(c.overall_efficiency_eq5),
        f(c.audit.heat_loss),
        f(c.audit.leakage_enthalpy),
        f(c.audit.exhaust_enthalpy),
        f(c.audit.compressor_work),
        f(c.audit.relative_residual),
    ]
}

/// The columns of `cycles.csv`, one per [`cycle_row`] cell.
const CYCLES_HEADERS: &[&str] = &[
    "cycle",
    "t_start [s]",
    "frequency [Hz]",
    "stroke [m]",
    // a count, as the analyses' `cycles [-]`; the row's index `cycle` has no unit, as
    // shots.csv's `shot` and results.csv's `case`
    "oscillations [-]",
    "x_tdc [m]",
    "x_bdc [m]",
    "compression_ratio_geometric [-]",
    "compression_ratio_actual [-]",
    "peak_pressure [Pa]",
    "peak_temperature [K]",
    // 1 or 0, as every flag of the other tables (speed_map.csv, a sweep's results.csv)
    "ignited [0/1]",
    "ignition_minus_tdc [s]",
    "indicated_work [J]",
    "indicated_power [W]",
    "indicated_efficiency [-]",
    "fuel_inducted [kg]",
    "fuel_burned [kg]",
    "fuel_retention [-]",
    "delivery_ratio [-]",
    "intake_ratio [-]",
    "trapping_efficiency [-]",
    "charging_efficiency [-]",
    "delivered_air [kg]",
    "delivery_pressure [Pa]",
    "air_power_tian [W]",
    "air_power_eq5 [W]",
    "overall_efficiency_tian [-]",
    "overall_efficiency_eq5 [-]",
    "heat_loss [J]",
    "leakage_enthalpy [J]",
    "exhaust_enthalpy [J]",
    "compressor_work [J]",
    "energy_residual_relative [-]",
];

/// The cycle the report shows: the summary's reported cycle.
fn shown(run: &HcciRun, n: Option<usize>) -> Option<&CycleMetrics> {
    run.cycles
        .iter()
        .find(|c| Some(c.cycle) == n)
        .or(run.cycles.last())
}

/// What [`write_results`] leaves for [`write_series`]: the summary, and the span of the run
/// the time series keeps.
pub struct Results {
    /// The summary, as `summary.json` has it.
    pub summary: Value,
    /// The reported cycle.
    reported: Option<usize>,
    /// The records `timeseries.csv` and the piston and reed plots show (none when the run
    /// recorded no state).
    tail: Option<RunOutput>,
    /// Of a long span, the rows kept.
    thinning: Option<Thinning>,
    /// Whether the span is the whole run (`--whole-run`).
    whole: bool,
}

impl Results {
    /// Of a long span, the rows kept.
    pub fn thinning(&self) -> Option<&Thinning> {
        self.thinning.as_ref()
    }
}

/// Write the run's small, valuable outputs, before the time series and the plots
/// ([`write_series`]): `cycles.csv`, `events.csv`, `restart.toml` and `summary.json`. A file
/// that cannot be written is left to `files` to tell, and the others are still written.
pub fn write_results(
    run: &HcciRun,
    net: &Network,
    files: &mut Outputs,
    whole: bool,
    every_step: bool,
) -> Result<Results, Failure> {
    let m = &run.model;
    let sm = summarize(run, net);
    // what no cycle measured is unknown, not zero: null in the JSON (a run that stalls in its
    // first cycle has no cycle metrics; one without a second TDC has no frequency)
    let mut summary = sm.to_json();
    summary["kind"] = json!(m.scenario.kind);
    summary["freepiston_version"] = json!(env!("CARGO_PKG_VERSION"));
    summary["units"] = json!("SI (Pa, K, m, m^3, kg, J, W, s, Hz); efficiencies are fractions");
    summary["design"] = json!({
        "engine_area": m.a_e,
        "compressor_area": m.a_c,
        "travel": m.travel,
        "lhv": m.lhv,
        "lhv_of_the_surrogate_species": m.lhv_species,
        "stoichiometric_afr": m.afr_stoich,
        "mean_piston_speed_for_annand": m.mean_piston_speed(),
        "spring_mass_frequency": (m.scenario.spring.stiffness.si / m.scenario.piston.mass.si).sqrt() / (2.0 * std::f64::consts::PI),
    });
    // the paper's figures belong beside the paper's engine only: the preset as it ships, not
    // an edited copy that still carries its name
    if is_the_paper_preset(&m.scenario) {
        summary["paper"] = json!({
            "frequency_hz": 300.0, "indicated_power": 30.0, "indicated_efficiency": 0.244,
            "overall_efficiency_tian": 0.059,
        });
    }
    summary["warnings"] = json!(warnings(run, &summary));
    // cycles.csv
    let headers: Vec<String> = CYCLES_HEADERS.iter().map(|s| s.to_string()).collect();
    // written even when no cycle completed (a stall in the first one): the header alone, so
    // that a script reading the folder finds the file and its columns
    let rows: Vec<Vec<String>> = run.cycles.iter().map(cycle_row).collect();
    files.table("cycles.csv", |p| write_csv_rows(p, &headers, &rows));
    let o = &run.output;
    if o.times.is_empty() {
        files.summary(&summary);
        return Ok(Results {
            summary,
            reported: sm.reported_cycle,
            tail: None,
            thinning: None,
            whole,
        });
    }
    // the last five cycles as a time series (or the whole run, asked for)
    let t_last = *o.times.last().unwrap_or(&0.0);
    let t_from = if whole {
        o.times[0]
    } else {
        run.cycles
            .iter()
            .rev()
            .nth(4)
            .map_or(o.times[0], |c| c.t_start)
    };
    let tail = o.between(t_from, t_last);
    let thinning = thinned(&tail.times, &tail.events);
    // every event of the whole run (tens per cycle: the turning points, trapping, ignition,
    // the ports' opening, the reed on its seat and retainer), whichever part the time series
    // keeps
    files.table("events.csv", |p| {
        crate::simulate::write_events_csv(p, &o.events)
    });
    summary["timeseries_from"] = json!(t_from);
    if let Some(t) = thinning.as_ref().filter(|_| !every_step) {
        summary["timeseries_stride"] = json!(t.stride);
    }
    if write_restart(run, net, files)? {
        summary["restart"] = json!(RESTART);
    }
    files.summary(&summary);
    Ok(Results {
        summary,
        reported: sm.reported_cycle,
        tail: Some(tail),
        thinning,
        whole,
    })
}

/// Write the time series and the plots after [`write_results`]: `timeseries.csv` with
/// `points_per_step` rows per solver step (1: the steps alone; more: the points between them
/// too, [`freepiston::refine`]), of a long span every `stride`-th step (unless `every_step`,
/// and then without the points between), and the plots (drawn from the thinned rows of a long
/// span). A file that cannot be written is left to `files` to tell, and the others are still
/// written.
pub fn write_series(
    run: &HcciRun,
    net: &Network,
    r: &Results,
    files: &mut Outputs,
    every_step: bool,
    points_per_step: usize,
    quiet: bool,
) {
    let Some(tail) = &r.tail else {
        return;
    };
    let thin = r.thinning.as_ref().map(|t| pick_records(tail, &t.rows));
    {
        // (the file's rows: the steps, or with --points-per-step the points between them too)
        let tc = match (&thin, every_step) {
            (Some(t), false) => columns(net, t),
            (Some(_), true) => columns(net, tail),
            (None, _) if points_per_step > 1 => columns(net, &refined(net, tail, points_per_step)),
            (None, _) => columns(net, tail),
        };
        if !quiet && thin.is_some() && every_step {
            eprintln!(
                "writing timeseries.csv: {} rows (--every-step) ...",
                tc.data.first().map_or(0, Vec::len)
            );
        }
        files.table("timeseries.csv", |p| {
            let mut t = Table::new();
            for (n, d) in tc.names.iter().zip(&tc.data) {
                t.push(n.clone(), d.clone())?;
            }
            t.write_csv(p)
        });
    }
    // a plot that cannot be drawn (a run that stalls before its first cycle has no cycle to
    // show) must not hide the results already written, nor the other plots
    plots(run, net, r.reported, thin.as_ref(), tail, files, r.whole);
}

/// The scenario started from where this run left off ([`HcciRun::restart`]).
pub const RESTART: &str = "restart.toml";

/// Write [`RESTART`]: the run's scenario with a `[restart]` table holding its state at the
/// trapping that ends its last complete cycle, so that `freepiston simulate DIR/restart.toml`
/// (or a sweep of it) starts from the limit cycle instead of the documented start. Returns
/// whether it was written: not when no cycle completed, nor for an engine that stopped
/// running (misfired, struck the head, failed to return, stalled) or a failed run, nor when
/// the file could not be written (which `files` tells).
fn write_restart(run: &HcciRun, net: &Network, files: &mut Outputs) -> Result<bool, Failure> {
    Ok(match restart_text(run, net)? {
        Some(text) => files.text(RESTART, &text),
        None => false,
    })
}

/// The text of [`RESTART`] (also the base of a `sweep --warm-start`), or `None` when the run
/// has no cycle worth continuing from: no cycle completed, or the engine stopped running
/// (misfired, struck the head, failed to return, stalled) or the run failed.
pub(crate) fn restart_text(run: &HcciRun, net: &Network) -> Result<Option<String>, Failure> {
    // an engine that stopped running has no cycle worth continuing from
    use freepiston::hcci::RunStatus as St;
    if matches!(
        run.status,
        St::Misfire | St::HitHead | St::FailedToReturn | St::Stalled | St::Failed
    ) {
        return Ok(None);
    }
    let Some(restart) = run.restart(net) else {
        return Ok(None);
    };
    let mut s = run.model.scenario.clone();
    s.restart = Some(restart);
    let body = s.to_toml().map_err(io)?;
    let text = format!(
        "# {} started from the state at the end of its run's last complete cycle\n\
         # (written by freepiston {}; the [restart] table is that state in SI: kg, J, m, m/s).\n\
         # Run it with `freepiston simulate restart.toml --out DIR`, or sweep it; delete the [restart]\n\
         # and [restart.state] tables to start from piston.initial_position again (which a\n\
         # restarted run does not use).\n\n{body}",
        s.name,
        env!("CARGO_PKG_VERSION"),
    );
    Ok(Some(text))
}

/// Points per solver step in the figures of one cycle (pressures, P-V): each step's cubic
/// Hermite interpolant ([`freepiston::refine`]) sampled seven times inside it, so the peak near
/// TDC, 8–9 µs steps apart, is a curve rather than a spike of three points (1620 points per
/// cycle of the preset).
const CYCLE_POINTS_PER_STEP: usize = 8;
/// Points per solver step in the figures of the last cycles (piston, reed): the reed's 1.3 kHz
/// bounces take 35–50 µs steps.
const TAIL_POINTS_PER_STEP: usize = 4;

/// The figures, drawn through the recorded steps and the points between them
/// ([`freepiston::refine`]; `timeseries.csv` keeps the steps alone), or, of a long span (`thin`,
/// its kept rows), through those rows alone. A figure that cannot be written is left to
/// `files` to tell, and the others are still written.
fn plots(
    run: &HcciRun,
    net: &Network,
    reported: Option<usize>,
    thin: Option<&RunOutput>,
    tail: &RunOutput,
    files: &mut Outputs,
    whole: bool,
) {
    let span = if whole { "whole run" } else { "last cycles" };
    let name = &run.model.scenario.name;
    let p_atm = run.model.scenario.ambient.pressure.si;
    if let Some(c) = shown(run, reported) {
        let cycle = run.output.between(c.t_start, c.t_end);
        // (a cycle of more steps than a long run keeps: its kept rows alone)
        let cyc = match thinned(&cycle.times, &cycle.events) {
            Some(t) => columns(net, &pick_records(&cycle, &t.rows)),
            None => columns(net, &refined(net, &cycle, CYCLE_POINTS_PER_STEP)),
        };
        drop(cycle);
        let t: Vec<f64> = col(&cyc, "time", 1e3)
            .iter()
            .map(|x| x - c.t_start * 1e3)
            .collect();
        let mut p = Panel::new("", "time from trapping [ms]", "pressure [kPa]")
            .with_hline(
                p_atm * 1e-3,
                format!("atmosphere ({:.0} kPa)", p_atm * 1e-3),
            )
            .with_hline(
                c.delivery_pressure * 1e-3,
                format!("delivery ({:.0} kPa)", c.delivery_pressure * 1e-3),
            );
        p.log_y = true;
        for (n, lbl) in [
            ("cylinder", "combustion chamber"),
            ("crankcase", "crankcase"),
            ("compressor", "compressor"),
        ] {
            p = p.with_series(Series::new(
                lbl,
                t.clone(),
                col(&cyc, &format!("chamber.{n}.pressure"), 1e-3),
            ));
        }
        files.figure(
            "pressure_cycle",
            &Figure::new(format!(
                "{name}: pressures over cycle {} (cf. Tian et al. Fig. 15)",
                c.cycle
            ))
            .with_panel(p),
        );
        let (v, p) = (
            col(&cyc, "chamber.cylinder.volume", 1e9),
            col(&cyc, "chamber.cylinder.pressure", 1e-3),
        );
        let mut pv = Panel::new("", "volume [mm^3]", "pressure [kPa]").with_series(Series::new(
            "combustion chamber",
            v.clone(),
            p.clone(),
        ));
        // the cycle's events where they lie on the loop (each is a recorded state): the
        // ignition, and the exhaust port's opening that ends the cycle's closed part
        let times = col(&cyc, "time", 1.0);
        for (kind, label, color) in [
            (EventKind::Ignition, "ignition", 2),
            (EventKind::Opened, "exhaust port opens", 3),
        ] {
            let at: Vec<usize> = run
                .output
                .events
                .iter()
                .filter(|e| e.kind == kind && e.time >= c.t_start && e.time <= c.t_end)
                .filter_map(|e| times.iter().position(|&t| t == e.time))
                .collect();
            if !at.is_empty() {
                pv = pv.with_series(
                    Series::new(
                        label,
                        at.iter().map(|&i| v[i]).collect(),
                        at.iter().map(|&i| p[i]).collect(),
                    )
                    .with_style(SeriesStyle::OpenPoints)
                    .with_color(color),
                );
            }
        }
        pv.log_x = true;
        pv.log_y = true;
        files.figure(
            "pv_cylinder",
            &Figure::new(format!(
                "{name}: P-V of the combustion chamber, cycle {}",
                c.cycle
            ))
            .with_panel(pv),
        );
    }
    let tail = &match thin {
        Some(t) => columns(net, t),
        None => columns(net, &refined(net, tail, TAIL_POINTS_PER_STEP)),
    };
    let t = col(tail, "time", 1e3);
    let cyl = &run.model.scenario.cylinder;
    let fig = Figure::new(format!("{name}: piston motion ({span})"))
        .with_panel(
            Panel::new("", "time [ms]", "position from head [mm]")
                .with_series(Series::new(
                    "",
                    t.clone(),
                    col(tail, "body.piston.position", 1e3),
                ))
                // the ports open beyond these positions (their order as the scenario sets it)
                .with_hline(
                    cyl.exhaust_port.open_position.si * 1e3,
                    format!(
                        "exhaust port opens ({:.2} mm)",
                        cyl.exhaust_port.open_position.si * 1e3
                    ),
                )
                .with_hline(
                    cyl.transfer_port.open_position.si * 1e3,
                    format!(
                        "transfer port opens ({:.2} mm)",
                        cyl.transfer_port.open_position.si * 1e3
                    ),
                ),
        )
        .with_panel(
            Panel::new("", "time [ms]", "velocity [m/s]").with_series(Series::new(
                "",
                t.clone(),
                col(tail, "body.piston.velocity", 1.0),
            )),
        );
    files.figure("piston", &fig);
    let fig = Figure::new(format!("{name}: reed valve lift ({span})")).with_panel(
        Panel::new("", "time [ms]", "lift [mm]").with_series(Series::new(
            "",
            t,
            col(tail, "body.reed.position", 1e3),
        )),
    );
    files.figure("reed", &fig);
    if let Some(fig) = cycles_figure(run) {
        files.figure("cycles", &fig);
    }
}

/// The cycle-by-cycle figure from the start (frequency and peak pressure over the cycle
/// number); `None` for a run without a cycle.
fn cycles_figure(run: &HcciRun) -> Option<Figure> {
    if run.cycles.is_empty() {
        return None;
    }
    let name = &run.model.scenario.name;
    let n: Vec<f64> = run.cycles.iter().map(|c| c.cycle as f64).collect();
    // one cycle axis for both panels (the last cycle has no frequency, having no next TDC)
    let (first, last) = (n[0], n[n.len() - 1]);
    // the title says how the run ended: a limit cycle only if it reached one
    let from = if run.model.scenario.restart.is_some() {
        "from the restart state"
    } else {
        "from start"
    };
    let ending = if run.converged {
        format!("{from} to limit cycle")
    } else {
        let status = run.status.as_str();
        match run.status_cycle {
            Some(c) => format!("{from}, {status} at cycle {c}"),
            None => format!("{from}, {status}"),
        }
    };
    // A run from rest counts the start-up's bounces before the first firing as its cycle 1;
    // that cycle's "frequency" (one over tens of milliseconds of bouncing) is no engine
    // frequency and would squash the panel's scale to a tenth, so the frequency panel leaves it
    // out and says so, and the pressure panel marks it as the start-up.
    let startup = run
        .cycles
        .first()
        .filter(|c| run.model.scenario.restart.is_none() && c.oscillations > 1);
    let mut frequency = cycles_panel(run, "frequency [Hz]", |c| c.frequency_hz, first, last);
    if let Some(c) = startup {
        frequency.series = cycles_series(run, |c| c.frequency_hz, false);
        frequency.title = match c.frequency_hz {
            Some(f) => format!(
                "cycle {} (the start-up: {} bounces, {:.1} ms, {f:.1} Hz) not shown",
                c.cycle,
                c.oscillations,
                1e3 / f
            ),
            None => format!(
                "cycle {} (the start-up: {} bounces) not shown",
                c.cycle, c.oscillations
            ),
        };
    }
    let mut pressure = cycles_panel(
        run,
        "peak cylinder pressure [kPa]",
        |c| Some(c.peak_pressure * 1e-3),
        first,
        last,
    );
    if let Some(c) = startup {
        pressure.series = cycles_series(run, |c| Some(c.peak_pressure * 1e-3), false);
        // beside the start-up's own entry, the other cycles need a name in the legend
        for s in pressure.series.iter_mut().filter(|s| s.label.is_empty()) {
            s.label = "fired".into();
        }
        pressure = pressure.with_series(
            Series::new(
                format!("start-up ({} bounces)", c.oscillations),
                vec![c.cycle as f64],
                vec![c.peak_pressure * 1e-3],
            )
            .with_style(SeriesStyle::OpenPoints)
            .with_color(2),
        );
    }
    // the paper's figure beside the preset as it ships (as the console quotes it)
    if is_the_paper_preset(&run.model.scenario) {
        frequency = frequency.with_hline(300.0, "Tian et al.: 300 Hz");
    }
    Some(
        Figure::new(format!("{name}: {ending}"))
            .with_panel(frequency)
            .with_panel(pressure),
    )
}

/// One panel of the cycle-by-cycle figure: `value` of every cycle over its number, the cycles
/// that misfired as open circles of their own (only when some did), and a dotted line at the
/// cycle from which the run counted as converged.
fn cycles_panel(
    run: &HcciRun,
    y_name: &str,
    value: impl Fn(&CycleMetrics) -> Option<f64>,
    first: f64,
    last: f64,
) -> Panel {
    let mut p = Panel::new("", "cycle", y_name);
    p.series = cycles_series(run, value, true);
    if let Some(c) = run.converged_at {
        p = p.with_vline(c as f64, format!("converged from cycle {c}"));
    }
    p.with_x_span(first, last).with_integer_x()
}

/// The series of [`cycles_panel`]: `value` of the cycles that fired as points, and of those
/// that misfired as open circles of their own (only when some did); with `with_first` false,
/// the run's first cycle (the start-up's bounces) left out of both.
fn cycles_series(
    run: &HcciRun,
    value: impl Fn(&CycleMetrics) -> Option<f64>,
    with_first: bool,
) -> Vec<Series> {
    let pick = |ignited: bool| -> (Vec<f64>, Vec<f64>) {
        run.cycles
            .iter()
            .skip(usize::from(!with_first))
            .filter(|c| c.ignited == ignited)
            .filter_map(|c| Some((c.cycle as f64, value(c)?)))
            .unzip()
    };
    let (fx, fy) = pick(true);
    let (mx, my) = pick(false);
    if mx.is_empty() {
        vec![Series::points("", fx, fy)]
    } else {
        vec![
            Series::points("fired", fx, fy),
            Series::new("misfired", mx, my)
                .with_style(SeriesStyle::OpenPoints)
                .with_color(1),
        ]
    }
}

/// What a reader of the run's results must know, as `summary.json`'s `warnings` lists them
/// and the console prints them (`s` is the summary without them): head impacts, misfires,
/// skip-fire, an engine that stopped running, a limit reached before the cycle repeated (with
/// why: impacts every cycle, a reservoir still filling), and an energy audit that does not
/// close ([`open_audit`], printed under the residuals' line).
fn warnings(run: &HcciRun, s: &Value) -> Vec<String> {
    let mut w = Vec::new();
    let n_cycles = s["cycles"].as_u64().unwrap_or(0);
    if let Some(h) = s["head_impacts"].as_array().filter(|a| !a.is_empty()) {
        w.push(format!(
            "the piston struck the head in {} cycle(s), first in cycle {}",
            h.len(),
            h[0]
        ));
    }
    if let Some(c) = s["first_misfire"].as_u64() {
        w.push(format!("first misfire in cycle {c}"));
    }
    let sc = &run.model.scenario;
    let travel = sc.piston.travel.si;
    let reported_no = s["reported_cycle"].as_u64().map(|c| c as usize);
    let reported = reported_no.and_then(|c| run.cycles.iter().find(|m| m.cycle == c));
    // (striking it in each of the last cycles of a run on its limits has its own warning below)
    let on_limits = matches!(s["status"].as_str(), Some("cycle-limit" | "end-time"));
    let last_two_struck = {
        let n = run.cycles.len();
        on_limits && n >= 2 && run.end_impacts.contains(&n) && run.end_impacts.contains(&(n - 1))
    };
    if !run.end_impacts.is_empty() && !last_two_struck {
        // only before the reported cycle of a converged run: the start-up's, not the cycle's
        let start_up_only =
            run.converged && reported_no.is_some_and(|r| run.end_impacts.iter().all(|&c| c < r));
        w.push(format!(
            "the piston struck its end stop (piston.travel, {}) in {} cycle(s), first in cycle {}: {}",
            freepiston_units::format_si(travel, freepiston_units::Dimension::LENGTH),
            run.end_impacts.len(),
            run.end_impacts[0],
            if start_up_only {
                "during the start-up (the limit cycle is clear of it; the impacts' loss is in those cycles' energy audits)"
            } else {
                "the stop's impact loss is in the energy audit, and an engine that needs its stop to turn is not the design's free piston"
            }
        ));
    }
    if let Some(c) = reported.filter(|c| !run.end_impacts.contains(&c.cycle)) {
        // turning within 0.5 % of the travel of the stop: a slightly larger expansion (more
        // fuel, a lighter load) strikes it (and within a nanometre it is on it)
        let gap = travel - c.x_bdc;
        if gap.is_finite() && gap < 1e-9 {
            w.push(format!(
                "at BDC the piston reaches its end stop (piston.travel {}) in the reported cycle",
                freepiston_units::format_si(travel, freepiston_units::Dimension::LENGTH)
            ));
        } else if gap.is_finite() && gap < 5e-3 * travel {
            w.push(format!(
                "at BDC the piston turns {} short of its end stop (piston.travel {}) in the reported cycle: a slightly larger expansion strikes it; a larger compressor.bore or reservoir.pressure turns it back earlier",
                freepiston_units::format_si(gap.max(0.0), freepiston_units::Dimension::LENGTH),
                freepiston_units::format_si(travel, freepiston_units::Dimension::LENGTH)
            ));
        }
        // Annand's automatic mean piston speed is built from the nominal frequency, not the
        // engine's own (models.md §5; docs/presets/tian2009.md)
        // (only where Annand's correlation is used: no heat_transfer table means Annand)
        let ht = sc.cylinder.heat_transfer.as_ref();
        let annand = ht.is_none_or(|h| h.model == freepiston::scenario::hcci::HeatModel::Annand);
        let auto = annand
            && !matches!(
                ht.and_then(|h| h.mean_piston_speed),
                Some(freepiston::scenario::quantity::Auto::Given(_))
            );
        let b = ht.and_then(|h| h.b).unwrap_or(0.7);
        let f_nominal = sc.simulation.nominal_frequency.si;
        // the piston's own oscillation: a skip-fire cycle spans several
        let oscillation = c.frequency_hz.map(|f| f * c.oscillations.max(1) as f64);
        if let Some(f) =
            oscillation.filter(|f| run.converged && auto && (f / f_nominal - 1.0).abs() > 0.1)
        {
            w.push(format!(
                "the piston oscillates at {f:.1} Hz, {:+.0} % from simulation.nominal_frequency ({f_nominal:.1} Hz), from which Annand's automatic mean piston speed is taken (2 × exhaust port edge × nominal frequency = {:.2} m/s; the heat loss goes as its {b}th power): set simulation.nominal_frequency near {f:.0} Hz, or cylinder.heat_transfer.mean_piston_speed, for a heat loss consistent with the cycle",
                100.0 * (f / f_nominal - 1.0),
                run.model.mean_piston_speed()
            ));
        }
    }
    // (cycle 1 of a run from rest is the start-up, whose bounces are no skip-fire)
    let start_up = run.model.scenario.restart.is_none() && s["reported_cycle"].as_u64() == Some(1);
    if let Some(n) = s["oscillations_per_cycle"]
        .as_u64()
        .filter(|&n| n > 1 && !start_up)
    {
        w.push(format!(
            "skip-fire: the piston oscillates {n} times per cycle: the fired expansion turns back short of the exhaust port, and the burned charge is recompressed without firing before a rebound scavenges it; the reported frequency and powers are of the whole cycle (the piston oscillates about {n}x as fast)"
        ));
    }
    // a run that stopped on its limits before the cycle repeated reports a start-up cycle
    let limit = match s["status"].as_str() {
        Some("cycle-limit") => Some("simulation.max_cycles"),
        Some("end-time") => Some("simulation.end_time"),
        _ => None,
    };
    // a finite reservoir still filling: its pressure, not the start-up, keeps the cycle changing
    let filling = match run.cycles.as_slice() {
        [.., a, b] if b.delivery_pressure > a.delivery_pressure * (1.0 + 1e-6) => {
            Some((a.delivery_pressure, b.delivery_pressure))
        }
        _ => None,
    };
    // a run its limit ended before its first cycle did has nothing to report per cycle: said
    // so, and `simulate` exits 1 on it (an engine that stopped in its first cycle says its
    // status)
    if let Some(limit) = limit.filter(|_| no_cycle_completed(run)) {
        w.push(no_cycle_warning(run, limit));
    }
    if n_cycles > 0
        && matches!(
            run.status,
            RunStatus::Misfire
                | RunStatus::HitHead
                | RunStatus::FailedToReturn
                | RunStatus::Stalled
        )
    {
        w.push(format!(
            "the engine stopped running ({}), so the reported cycle is the last one it completed, not an operating point",
            run.status.as_str()
        ));
    }
    // An engine that stops within its first cycles from rest did not start, which says little
    // of whether the design has a limit cycle (designs next to running ones often fail to start:
    // docs/presets/tian2009.md, "Start-up")
    let early = s["status_cycle"].as_u64().is_some_and(|c| c <= 3);
    if early
        && sc.restart.is_none()
        && matches!(run.status, RunStatus::Misfire | RunStatus::Stalled)
    {
        w.push(
            "the engine did not start from rest (typically its first compressions fall short of the ratio the charge needs to ignite); that does not mean the design has no limit cycle: start it from a running engine's state, the restart.toml a run of a neighbouring design writes (docs/scenario.md, \"[restart]\"), or give it more rebound energy (a larger spring preload, spring.free_position)".to_string(),
        );
    }
    // a piston on a stop every cycle: the convergence test excludes cycles with an impact, so
    // no number of cycles converges it
    let impacts_every_cycle = |list: &[usize]| {
        let n = run.cycles.len();
        n >= 2 && list.contains(&n) && list.contains(&(n - 1))
    };
    let on_stop = if impacts_every_cycle(&run.end_impacts) {
        Some("its end stop (the compressor absorbs too little of the expansion: a larger compressor.bore or reservoir.pressure, or less fuel, turns it back earlier)")
    } else if impacts_every_cycle(&run.head_impacts) {
        Some("the head (the compression overshoots: less rebound energy or a larger clearance volume keeps it off)")
    } else {
        None
    };
    if let (Some(limit), Some(why)) = (limit.filter(|_| n_cycles > 0), on_stop) {
        w.push(format!(
            "{limit} was reached with the piston striking {why}, in each of the last cycles; a cycle with an impact never counts as converged, so raising {limit} does not help: the reported cycle is a repeating cycle with impacts, not a limit cycle of the engine as designed"
        ));
    } else if let Some(limit) = limit.filter(|_| n_cycles > 0) {
        match filling {
            Some((pa, pb)) => w.push(format!(
                "{limit} was reached while the reservoir was still filling (its mean pressure {:.2} kPa in the last cycle but one, {:.2} kPa in the last), so the reported cycle is one on the way, at that cycle's pressure; the cycle repeats once the pressure changes by less than simulation.convergence_tolerance per cycle (raise {limit}, or use a held reservoir for the engine at a set delivery pressure)",
                pa * 1e-3,
                pb * 1e-3
            )),
            None => w.push(format!(
                "{limit} was reached before the cycle repeated, so the reported cycle is of the start-up, not the limit cycle; raise {limit} to let it converge"
            )),
        }
    }
    w.extend(open_audit(run));
    // (last: what the figures rest on, not what happened in the run)
    w.extend(outside_the_ignition_fit(run, reported));
    w
}

/// The warnings of an ignition block used outside what it was fitted at (`fit-ignition`
/// records it in the block's `source`): the piston's speed in the `reported` cycle and the
/// charge's equivalence ratio, as `analyze operating-range` warns of them. (The intake state
/// a fit compresses from is no state of a fired engine's trapped charge, which holds residual
/// gas: not compared.) The tian2009 preset's own block, fitted at φ 0.5 and run at 0.75, says
/// where it is checked against the kinetics.
fn outside_the_ignition_fit(run: &HcciRun, reported: Option<&CycleMetrics>) -> Vec<String> {
    let sc = &run.model.scenario;
    let Some(fit) = freepiston_kinetics::ignition_integral::FitRange::from_source(
        &sc.combustion.ignition.source,
    ) else {
        return Vec::new();
    };
    let rpm: Vec<f64> = reported
        .and_then(|c| {
            c.frequency_hz
                .map(|f| 60.0 * f * c.oscillations.max(1) as f64)
        })
        .into_iter()
        .collect();
    let phi = sc.carburettor.equivalence_ratio;
    let outside = fit.outside(&rpm, Some(phi), None, None);
    let checked = match freepiston::scenario::presets::load(PAPER_PRESET) {
        Ok(freepiston::Scenario::Hcci(p)) => p.combustion.ignition == sc.combustion.ignition,
        _ => false,
    };
    crate::hcci_analyses::fit_warnings(&outside, 1, "intake", "the ignition it predicts")
        .into_iter()
        .map(|t| {
            format!(
                "{t}; `freepiston fit-ignition` fits a block at this engine's {} (docs/kinetics.md){}",
                if outside.iter().any(|o| o.quantity == "speed") {
                    "speeds (--speeds) and equivalence ratio (--phis)"
                } else {
                    "equivalence ratio (--phis)"
                },
                if checked {
                    " (this block, tian2009's, ignites the preset's own compressed charge 56 µs after the n-dodecane kinetics do: docs/presets/tian2009.md)"
                } else {
                    ""
                }
            )
        })
        .collect()
}

/// How the HCCI engine's warning of an energy audit that does not close begins (the console
/// prints it under the residuals' line).
const OPEN_AUDIT: &str = "the energy audit does not close";

/// The warning of a run whose worst cycle's relative energy residual (`cycle_energy_residual`)
/// exceeds [`crate::simulate::TRUSTED_ENERGY_RESIDUAL`]: the cycle's figures are not to be
/// trusted, converged or not. `None` if it closes (or no cycle completed).
fn open_audit(run: &HcciRun) -> Option<String> {
    let limit = crate::simulate::TRUSTED_ENERGY_RESIDUAL;
    // (a residual that is not a number closes nothing)
    let open = |r: f64| r > limit || r.is_nan();
    let worst = run
        .cycles
        .iter()
        .filter(|c| open(c.audit.relative_residual))
        .max_by(|a, b| {
            a.audit
                .relative_residual
                .total_cmp(&b.audit.relative_residual)
        })?;
    let n = run
        .cycles
        .iter()
        .filter(|c| open(c.audit.relative_residual))
        .count();
    let sim = &run.model.scenario.simulation;
    Some(format!(
        "{OPEN_AUDIT}: the worst cycle's relative residual (cycle_energy_residual) is {:.1e}, in cycle {} ({n} of {} cycles are above {limit:.0e}, the bound a run's figures are trusted to): the cycles' works, powers and efficiencies are not to be trusted{}; try a tighter simulation.rtol (now {:e}, it goes down to {:e}), and check the inputs for a size, mass or stiffness far from a real engine's",
        worst.audit.relative_residual,
        worst.cycle,
        run.cycles.len(),
        if run.converged { ", though the run converged" } else { "" },
        sim.rtol,
        freepiston::scenario::hcci::RTOL_RANGE.0
    ))
}

/// Whether a run ended on its limits (`simulation.end_time`, `simulation.max_cycles`) before
/// its first cycle completed, without a failure or an engine that stopped: a run with no
/// operating point, whose cycle metrics are all null (`simulate` exits 1 on it).
pub fn no_cycle_completed(run: &HcciRun) -> bool {
    run.cycles.is_empty()
        && run.failure.is_none()
        && matches!(run.status, RunStatus::EndTime | RunStatus::CycleLimit)
}

/// The warning of a run that [`no_cycle_completed`], ended by `limit` (the setting's path).
fn no_cycle_warning(run: &HcciRun, limit: &str) -> String {
    let sim = &run.model.scenario.simulation;
    let t = run.simulated_time;
    let periods = t * sim.nominal_frequency.si;
    // (a restart's first cycle is a whole cycle; a start from rest's spans the start-up)
    let why = if run.model.scenario.restart.is_some() {
        "A restarted engine completes its first cycle after about one period"
    } else {
        "A start from rest completes its first cycle only after several nominal periods (the \
         tian2009 preset's ends at 25.5 ms, 7.6 periods of its 300 Hz)"
    };
    format!(
        "no engine cycle completed (trapping to trapping) in the {} simulated before {limit} \
         ended the run ({periods:.1} nominal periods of {}): there is no reported cycle, so the \
         cycle metrics (frequency, stroke, powers, efficiencies, the cycle's audit) are null and \
         cycles.csv has its header only; the time series and events of the run are written. \
         {why}: raise {limit}",
        freepiston_units::format_si(t, freepiston_units::Dimension::TIME),
        freepiston_units::format_si(
            sim.nominal_frequency.si,
            freepiston_units::Dimension::FREQUENCY
        ),
    )
}

/// Print the summary for a person.
pub fn print(run: &HcciRun, s: &Value, edited: crate::simulate::Origin) {
    let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    let m = &run.model.scenario;
    crate::simulate::print_header(
        &m.name,
        &m.description,
        edited,
        if m.name == PAPER_PRESET {
            ", so the paper's figures are not quoted beside it"
        } else {
            ""
        },
    );
    let n_cycles = s["cycles"].as_u64().unwrap_or(0);
    println!(
        "  status {}{}; {} cycle{}, converged {}{}",
        s["status"].as_str().unwrap_or(""),
        s["status_cycle"]
            .as_u64()
            .map(|c| format!(" at cycle {c}"))
            .unwrap_or_default(),
        n_cycles,
        if n_cycles == 1 { "" } else { "s" },
        s["converged"],
        s["converged_at"]
            .as_u64()
            .map(|c| format!(" (from cycle {c})"))
            .unwrap_or_default()
    );
    for w in s["warnings"].as_array().into_iter().flatten() {
        let w = w.as_str().unwrap_or_default();
        if !w.starts_with(OPEN_AUDIT) {
            println!("  warning: {w}");
        }
    }
    if run.cycles.is_empty() {
        println!("  no complete cycle (trapping to trapping): nothing to report per cycle");
    } else {
        print!("{}", cycle_lines(s));
    }
    println!(
        "  energy residual: run {:.1e}, worst cycle {}; mass residual {:.1e}",
        f("energy_balance_residual"),
        s["cycle_energy_residual"]
            .as_f64()
            .map_or("–".to_string(), |v| format!("{v:.1e}")),
        f("mass_balance_residual")
    );
    for w in s["warnings"].as_array().into_iter().flatten() {
        let w = w.as_str().unwrap_or_default();
        if w.starts_with(OPEN_AUDIT) {
            println!("  warning: {w}");
        }
    }
    println!(
        "  {} simulated in {:.2} s ({:.0} cycles/s, {} steps, {} right-hand-side evaluations)",
        freepiston_units::format_si(f("simulated_time"), freepiston_units::Dimension::TIME),
        f("wall_time"),
        f("cycles_per_second"),
        s["steps"],
        s["rhs_evaluations"]
    );
    // A run that used up its steps: first the likeliest cause when the design is sound, a
    // limit too low for the run's length (the steps a millisecond and a cycle, and what the
    // run's length would take at that rate), then the design's: a motion far faster than the
    // engine's makes the steps short.
    if let (Some(freepiston::SimError::StepLimit { max_steps, .. }), Some(steps)) =
        (&run.failure, s["steps"].as_u64().filter(|&n| n > 0))
    {
        use freepiston_units::{format_si, Dimension};
        let m = &run.model.scenario;
        let sim = &m.simulation;
        let t = f("simulated_time");
        let n = steps as f64;
        // (the last measured cycle's frequency, or the nominal one before any)
        let freq = run
            .cycles
            .iter()
            .rev()
            .find_map(|c| c.frequency_hz)
            .unwrap_or(sim.nominal_frequency.si);
        let length = (sim.max_cycles as f64 / freq).min(sim.end_time.map_or(2.0, |q| q.si));
        println!(
            "  it used its {max_steps} steps (simulation.max_steps) in {}: {} steps a \
             millisecond, about {} a cycle at {}. The limit may simply be too low for the \
             run's length: at this rate its at most {} cycles (simulation.max_cycles) take \
             some {} steps; raise simulation.max_steps",
            format_si(t, Dimension::TIME),
            round2(n / (t * 1e3)),
            round2(n / (t * freq)),
            format_si(freq, Dimension::FREQUENCY),
            sim.max_cycles,
            round2(n / t * length)
        );
        let spring =
            (m.spring.stiffness.si / m.piston.mass.si).sqrt() / (2.0 * std::f64::consts::PI);
        println!(
            "  if instead its steps are far shorter than the engine's should be (they averaged \
             {}; the spring alone, sqrt(k/m)/2π, would oscillate at {}): a stiffness, mass or \
             volume far from the engine's, or a unit typo, makes a motion too fast to follow",
            format_si(t / n, Dimension::TIME),
            format_si(spring, Dimension::FREQUENCY)
        );
    }
}

/// The console's last line of the run: what it wrote (as every run did before the files were
/// written one by one, when all were), or, when some file could not be written, the files
/// written and those not (the error names why).
pub fn wrote_line(run: &HcciRun, s: &Value, out: &Path, whole: bool, files: &Outputs) -> String {
    if !files.all_written() {
        return files.wrote_line();
    }
    if !files.wrote("timeseries.csv") {
        return format!(
            "  wrote {}/summary.json, cycles.csv (no time series, events or plots: the run recorded no state)",
            out.display()
        );
    }
    let stride = s["timeseries_stride"]
        .as_u64()
        .map(|n| format!(", every {} step", crate::simulate::ordinal(n as usize)))
        .unwrap_or_default();
    format!(
        "  wrote {}/summary.json, cycles.csv{}, timeseries.csv ({}{stride}), events.csv{} and plots (PNG + SVG)",
        out.display(),
        if run.cycles.is_empty() {
            " (no cycle completed: its header only)"
        } else {
            ""
        },
        // (a run of fewer than five cycles writes all of it, `write_results`'s span)
        match (whole || run.cycles.len() < 5, run.model.scenario.restart.is_some()) {
            (true, _) => "the whole run",
            (false, false) => "last cycles; --whole-run for the start-up",
            (false, true) => "last cycles; --whole-run for the whole run",
        },
        if s["restart"].is_string() {
            format!(", {RESTART} (to continue from where this run ended)")
        } else {
            String::new()
        }
    )
}

/// `v` rounded to two significant digits, as a whole number when it is one (`2934.7` →
/// `2900`, `0.0123` → `0.012`).
fn round2(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let mut digits = 1 - v.log10().floor() as i32;
    let mut r = (v * 10f64.powi(digits)).round() / 10f64.powi(digits);
    if r >= 10f64.powi(2 - digits) {
        // rounding carried into a new leading digit (9.96 → 10): one decimal fewer
        digits -= 1;
        r = (v * 10f64.powi(digits)).round() / 10f64.powi(digits);
    }
    if digits <= 0 {
        format!("{r:.0}")
    } else {
        format!("{r:.*}", digits as usize)
    }
}

/// The preset built after Tian, Kittelson & Durfee (2009), whose figures the report quotes.
const PAPER_PRESET: &str = "tian2009";

/// Whether a scenario is the paper's preset as it ships (compared field by field through its
/// serialised form, so an edited copy that keeps the name is not).
fn is_the_paper_preset(scenario: &freepiston::scenario::HcciScenario) -> bool {
    scenario.name == PAPER_PRESET && !crate::simulate::is_edited_hcci_copy(scenario)
}

/// The reported cycle's lines of [`print`]. A metric the run could not measure (the frequency
/// of a cycle without a next TDC, say) prints as "–", never as NaN; the paper's figures are
/// quoted only beside the `tian2009` preset as it ships (`summary.json` then has its `paper`
/// block).
fn cycle_lines(s: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let num = |k: &str, scale: f64, prec: usize| match s[k].as_f64() {
        Some(v) if v.is_finite() => format!("{:.*}", prec, v * scale),
        _ => "–".to_string(),
    };
    let quote_paper = s["paper"].is_object();
    let paper = |text: &str| {
        if quote_paper {
            format!(" (paper {text})")
        } else {
            String::new()
        }
    };
    let _ = writeln!(
        o,
        "  cycle {}: {} Hz{}, stroke {} mm, TDC {} mm from the head, CR {} geometric / {} actual, peak {} MPa",
        s["reported_cycle"],
        num("frequency_hz", 1.0, 1),
        paper("300"),
        num("stroke", 1e3, 3),
        num("x_tdc", 1e3, 3),
        num("compression_ratio_geometric", 1.0, 1),
        num("compression_ratio_actual", 1.0, 1),
        num("peak_pressure", 1e-6, 2)
    );
    // A cycle without a next TDC (the engine stopped after it, or the run ended) has no power;
    // its efficiencies are printed as summary.json holds them, said to be of a cycle the
    // engine did not repeat (a stalled start-up read "= – W, efficiency -4.1 %" with nothing
    // to say why; then "–" where summary.json held a number)
    let repeated = s["frequency_hz"].as_f64().is_some_and(f64::is_finite);
    let unrepeated = if repeated {
        ""
    } else {
        " (of a cycle the engine did not repeat)"
    };
    let _ = writeln!(
        o,
        "  indicated {} J/cycle = {} W{}, efficiency {} %{}{unrepeated}",
        num("indicated_work", 1.0, 4),
        num("indicated_power", 1.0, 1),
        paper("30 W"),
        num("indicated_efficiency", 100.0, 1),
        paper("24.4 %")
    );
    let pair = |k: &str, scale: f64| {
        let one = |q: &str| match s[k][q].as_f64() {
            Some(v) if v.is_finite() => format!("{:.2}", v * scale),
            _ => "–".to_string(),
        };
        (one("tian"), one("riofrio_eq5"))
    };
    let (air_t, air_e) = pair("air_power", 1.0);
    let (eff_t, eff_e) = pair("overall_efficiency", 100.0);
    let at = s["delivery_pressure"]
        .as_f64()
        .map_or(String::new(), |p| format!(" into {:.1} kPa", p * 1e-3));
    let _ = writeln!(
        o,
        "  air power {air_t} W (Tian) / {air_e} W (Eq. 5){at}; overall efficiency {eff_t} % (Tian{}) / {eff_e} % (Eq. 5){}",
        if quote_paper { ", paper 5.9 %" } else { "" },
        if eff_t == "–" { "" } else { unrepeated }
    );
    let _ = writeln!(
        o,
        "  delivery ratio {} (intake {}), trapping {}, charging {}, fuel retention {}",
        num("delivery_ratio", 1.0, 3),
        num("intake_ratio", 1.0, 3),
        num("trapping_efficiency", 1.0, 3),
        num("charging_efficiency", 1.0, 3),
        num("fuel_retention", 1.0, 3)
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two significant digits, also where rounding carries into a new leading digit.
    #[test]
    fn round2_keeps_two_significant_digits() {
        for (v, shown) in [
            (2934.7, "2900"),
            (0.0123, "0.012"),
            (9.96, "10"),
            (99.7, "100"),
            (0.0996, "0.10"),
            (1.04, "1.0"),
            (12.0, "12"),
        ] {
            assert_eq!(round2(v), shown, "{v}");
        }
    }

    /// The preset's start-up (its first cycle, eight bounces before the first firing, 40 Hz)
    /// is left out of the frequency panel, which would otherwise span 40–305 Hz and flatten the
    /// settling of the engine's own cycles (295–305 Hz) into a line; the panel's title names
    /// it, and the pressure panel shows it as the start-up.
    #[test]
    fn the_start_up_is_named_and_kept_off_the_frequency_scale() {
        let Ok(freepiston::Scenario::Hcci(s)) = freepiston::scenario::presets::load("tian2009")
        else {
            panic!("tian2009 is an HCCI preset");
        };
        let run = freepiston::hcci::simulate(&s).expect("the preset runs");
        let first = &run.cycles[0];
        assert!(first.oscillations > 1, "{}", first.oscillations);
        let fig = cycles_figure(&run).expect("a figure");
        let [frequency, pressure] = &fig.panels[..] else {
            panic!("two panels");
        };
        let f: Vec<f64> = frequency
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .collect();
        assert_eq!(
            f.len(),
            run.cycles.len() - 2,
            "every cycle but the first and the last"
        );
        // the engine's own cycles lie within 10 % of the preset's 300 Hz
        assert!(f.iter().all(|&v| (270.0..330.0).contains(&v)), "{f:?}");
        assert!(
            frequency.title.contains("start-up")
                && frequency
                    .title
                    .contains(&format!("{} bounces", first.oscillations)),
            "{}",
            frequency.title
        );
        let startup: Vec<_> = pressure
            .series
            .iter()
            .filter(|s| s.label.starts_with("start-up"))
            .collect();
        assert_eq!(startup.len(), 1);
        assert_eq!(startup[0].x, vec![1.0]);
        assert!(pressure.series.iter().all(|s| !s.label.is_empty()));
    }

    /// A run whose worst cycle's energy audit closes only to 5.8e-2 is warned of, converged or
    /// not, naming the cycle, the bound and the tolerance to tighten; the preset's (5e-8) is
    /// not, and its `warnings` hold only its ignition block's fit range.
    #[test]
    fn a_cycle_whose_energy_audit_does_not_close_is_warned_of() {
        let Ok(freepiston::Scenario::Hcci(s)) = freepiston::scenario::presets::load("tian2009")
        else {
            panic!("tian2009 is an HCCI preset");
        };
        let mut run = freepiston::hcci::simulate(&s).expect("the preset runs");
        let net = run.model.network().unwrap();
        assert!(run.converged);
        let summary = summarize(&run, &net).to_json();
        // (the preset's one warning: its block's φ, last)
        let fit = "equivalence ratio 0.75 lies outside the ignition block's fit range";
        let w = warnings(&run, &summary);
        assert!(w.len() == 1 && w[0].starts_with(fit), "{w:?}");
        run.cycles[6].audit.relative_residual = 5.8e-2;
        run.cycles[9].audit.relative_residual = 2e-6;
        let w = warnings(&run, &summarize(&run, &net).to_json());
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[1].starts_with(fit), "{w:?}");
        let cycle = run.cycles[6].cycle;
        assert!(
            w[0].starts_with(&format!(
                "the energy audit does not close: the worst cycle's relative residual (cycle_energy_residual) is 5.8e-2, in cycle {cycle} (2 of {} cycles are above 1e-6",
                run.cycles.len()
            )),
            "{}",
            w[0]
        );
        assert!(
            w[0].contains("not to be trusted, though the run converged")
                && w[0].contains("simulation.rtol (now 1e-7, it goes down to 1e-12)"),
            "{}",
            w[0]
        );
    }

    /// A reported cycle whose frequency (and so its powers) could not be measured, as in a run
    /// that stalls after its first cycle, prints a dash where the value would be, never NaN;
    /// the paper's figures are quoted beside the `tian2009` preset only.
    #[test]
    fn unmeasured_metrics_print_as_a_dash_and_the_paper_only_beside_its_preset() {
        let mut s = serde_json::json!({
            "scenario": "design-hcci",
            "reported_cycle": 1,
            "frequency_hz": null,
            "stroke": 5.556e-3,
            "x_tdc": 1.54e-4,
            "compression_ratio_geometric": 27.7,
            "compression_ratio_actual": 26.4,
            "peak_pressure": 8.65e6,
            "indicated_work": -0.024,
            "indicated_power": null,
            "indicated_efficiency": -0.043,
            "air_power": {"tian": null, "riofrio_eq5": null},
            "overall_efficiency": {"tian": null, "riofrio_eq5": null},
            "delivery_ratio": 0.0,
            "trapping_efficiency": 0.0,
            "charging_efficiency": 0.969,
            "fuel_retention": 0.0
        });
        let text = cycle_lines(&s);
        assert!(!text.contains("NaN"), "{text}");
        assert!(text.contains("cycle 1: – Hz, stroke 5.556 mm"), "{text}");
        assert!(text.contains("= – W"), "{text}");
        assert!(!text.contains("paper"), "{text}");
        // the name alone does not bring the paper's figures: an edited copy keeps it
        s["scenario"] = "tian2009".into();
        assert!(!cycle_lines(&s).contains("paper"));
        s["paper"] = serde_json::json!({"frequency_hz": 300.0});
        s["frequency_hz"] = 301.6.into();
        let text = cycle_lines(&s);
        assert!(text.contains("301.6 Hz (paper 300)"), "{text}");
        assert!(text.contains("(Tian, paper 5.9 %)"), "{text}");
    }

    /// What a cycle did not measure (`None` in the library) is an empty cell of
    /// `cycles.csv`: the frequency and the powers of a cycle without a next TDC, the ignition
    /// timing of one that did not ignite, the efficiencies of one that inducted no fuel; the
    /// measured values beside them are written.
    #[test]
    fn unmeasured_cycle_values_are_empty_cells_not_zeros() {
        let c = CycleMetrics {
            cycle: 21,
            t_start: 0.086,
            stroke: 8.0e-3,
            peak_pressure: 1.1e7,
            ignited: false,
            indicated_work: 0.1068,
            fuel_inducted: 0.0,
            ..Default::default()
        };
        let row = cycle_row(&c);
        let col = |name: &str| {
            [
                "cycle",
                "t_start",
                "frequency",
                "stroke",
                "oscillations",
                "x_tdc",
                "x_bdc",
                "compression_ratio_geometric",
                "compression_ratio_actual",
                "peak_pressure",
                "peak_temperature",
                "ignited",
                "ignition_minus_tdc",
                "indicated_work",
                "indicated_power",
                "indicated_efficiency",
                "fuel_inducted",
                "fuel_burned",
                "fuel_retention",
                "delivery_ratio",
                "intake_ratio",
                "trapping_efficiency",
                "charging_efficiency",
                "delivered_air",
                "delivery_pressure",
                "air_power_tian",
                "air_power_eq5",
                "overall_efficiency_tian",
                "overall_efficiency_eq5",
            ]
            .iter()
            .position(|n| *n == name)
            .unwrap()
        };
        let at = |name: &str| row[col(name)].as_str();
        for k in [
            "frequency",
            "indicated_power",
            "air_power_tian",
            "air_power_eq5",
            "ignition_minus_tdc",
            "indicated_efficiency",
            "fuel_retention",
            "overall_efficiency_tian",
            "overall_efficiency_eq5",
        ] {
            assert_eq!(at(k), "", "{k}: {row:?}");
        }
        assert_eq!(at("indicated_work"), "0.1068");
        assert_eq!(at("stroke"), "0.008");
        assert_eq!(at("ignited"), "0");
        // measured, the same columns are written
        let c = CycleMetrics {
            frequency_hz: Some(301.5),
            indicated_power: Some(32.2),
            air_power_tian: Some(9.4),
            ignited: true,
            ignition_minus_tdc: Some(1.4e-5),
            fuel_inducted: 9.8e-9,
            indicated_efficiency: Some(0.245),
            ..c
        };
        let row = cycle_row(&c);
        let at = |name: &str| row[col(name)].as_str();
        assert_eq!(at("frequency"), "301.5");
        assert_eq!(at("ignition_minus_tdc"), "0.000014");
        assert_eq!(at("indicated_power"), "32.2");
        assert_eq!(at("indicated_efficiency"), "0.245");
        assert_eq!(at("air_power_tian"), "9.4");
    }
}
