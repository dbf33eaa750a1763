//! Plots of a sweep, written next to its table: line plots of a 1-D sweep (one line per value
//! of the second variable for a 2-D grid), heat maps with contours of a 2-D grid, and scatter
//! plots of Latin hypercube samples and grids of more than two variables.
//!
//! Axes are in engineering units chosen from the values (`MPa`, `g`, `mL`). Metrics carry no
//! unit in the results; their axis label is the SI unit implied by the name where the name is
//! unambiguous (see [`metric_unit`]), else `[SI]`, and efficiencies are drawn in % as the
//! console prints them ([`in_percent`]). Metrics are named readably where they have an obvious
//! name ([`metric_name`] in titles, the shorter [`metric_axis_name`] on axes), else by their
//! `results.csv` key.

use std::path::{Path, PathBuf};

use freepiston_report::{write_figure, write_heatmap, Figure, HeatMap, Panel, Series};
use freepiston_units::{format_si, parse_quantity, Dimension};

use crate::cases::Sampling;
use crate::results::{metric_keys, CaseResult};
use crate::spec::Variable;
use crate::SweepError;

/// The metrics plotted when none are asked for, those the results have, in this order.
pub const DEFAULT_METRICS: &[&str] = &[
    "eta_sys",
    "energy_stored",
    "peak_piston_speed",
    "eta_ke",
    "eta_total",
    "delivered_mass",
    // the HCCI engine's
    "indicated_power",
    "frequency_hz",
    "indicated_efficiency",
    "overall_efficiency.tian",
];

/// At most this many default metrics are plotted.
pub const MAX_DEFAULT_METRICS: usize = 4;

/// At most this many lines per panel for the second variable of a 2-D grid.
const MAX_LINES: usize = 8;

/// The metrics to plot: `asked` if given (each must be in the results, with a suggestion
/// otherwise), else the first [`MAX_DEFAULT_METRICS`] of the [`DEFAULT_METRICS`] present
/// that vary over the cases (of one case, or of none measured, any), else the first four
/// metrics.
pub fn choose_metrics(asked: &[String], results: &[CaseResult]) -> Result<Vec<String>, SweepError> {
    let keys = metric_keys(results);
    if !asked.is_empty() {
        for a in asked {
            if !keys.contains(a) && !results.is_empty() {
                let hint = freepiston::scenario::nearest(a, keys.iter().map(String::as_str))
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                return Err(SweepError::Options(format!(
                    "--plot {a}: no case has this metric{hint}; the metrics are: {}",
                    keys.join(", ")
                )));
            }
        }
        return Ok(asked.to_vec());
    }
    // A default metric the cases share one value of is left out (a flat line, a one-colour
    // map): the compressor's η_KE (Eq. 2) depends on the charge alone, so a sweep of the
    // piston's mass or the reservoir plotted it as 48.25 % in every case. (Asked for, it is
    // plotted.)
    let varies = |m: &str| {
        let v: Vec<f64> = results
            .iter()
            .filter_map(|r| r.metric(m))
            .filter(|v| v.is_finite())
            .collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        v.len() < 2 || hi - lo > 1e-9 * hi.abs().max(lo.abs())
    };
    let d: Vec<String> = DEFAULT_METRICS
        .iter()
        .filter(|m| keys.iter().any(|k| k == *m))
        .filter(|m| varies(m))
        .take(MAX_DEFAULT_METRICS)
        .map(|s| s.to_string())
        .collect();
    if d.is_empty() {
        Ok(keys.into_iter().take(4).collect())
    } else {
        Ok(d)
    }
}

/// Metrics that are counts or flags (`0`/`1`): dimensionless.
const COUNTS: &[&str] = &[
    "shot",
    "steps",
    "rejected_steps",
    "rhs_evaluations",
    "cycles",
    "reported_cycle",
    "converged_at",
    "oscillations_per_cycle",
    "status_cycle",
    "first_misfire",
    "head_impact_count",
    "end_impact_count",
    "converged",
    "full_expansion_reached",
    "reached_end",
];

/// The SI unit of a metric, from its name (the last segment of a dotted key):
/// counts and flags (`steps`, `cycles`, `reached_end`, …), `eta_*`, `*_residual`,
/// `*_fraction`, `*_ratio`, `*_ratio_*`, `*efficiency*`, `*retention*` are dimensionless; `*energy*`,
/// `*enthalpy*`, `*_work`, `*_loss`, `heat_released` J; `*_mass`, `*_per_cycle` kg;
/// `*pressure*` Pa; `*_speed`/`*velocity*` m/s; `*_time`, `t_start`, `t_end` s;
/// `*_position`/`*_length`, `stroke`, `x_tdc`, `x_bdc` m; `*temperature*` K; `*power*` W;
/// `*frequency*` Hz; `*_force` N. A segment that names none of these takes the unit of
/// its parent (`air_power.tian` W, `energy_audit.residual` J); otherwise unknown. A
/// [`WALL_CLOCK_RATES`] metric (`cycles_per_second`) has no physical unit: it is the
/// simulator's speed, not the engine's frequency ([`WALL_CLOCK_UNIT`]).
pub fn metric_unit(key: &str) -> Option<Dimension> {
    let (parent, k) = match key.rsplit_once('.') {
        Some((p, k)) => (Some(p), k),
        None => (None, key),
    };
    if WALL_CLOCK_RATES.contains(&key) {
        return None;
    }
    let has = |s: &str| k.contains(s);
    let ends = |s: &str| k.ends_with(s);
    Some(
        if COUNTS.contains(&k)
            || k.starts_with("eta_")
            || ends("_residual")
            || ends("_fraction")
            || ends("_ratio")
            || has("_ratio_")
            || has("efficiency")
            || has("retention")
        {
            Dimension::DIMENSIONLESS
        } else if has("energy")
            || has("enthalpy")
            || ends("_work")
            || ends("_loss")
            || k == "heat_released"
        {
            Dimension::ENERGY
        } else if ends("_mass") || ends("_per_cycle") {
            Dimension::MASS
        } else if has("pressure") {
            Dimension::PRESSURE
        } else if ends("_speed") || has("velocity") {
            Dimension::VELOCITY
        } else if ends("_time") || k == "t_start" || k == "t_end" {
            Dimension::TIME
        } else if ends("_position") || ends("_length") || ["stroke", "x_tdc", "x_bdc"].contains(&k)
        {
            Dimension::LENGTH
        } else if has("temperature") {
            Dimension::TEMPERATURE
        } else if has("power") {
            Dimension::POWER
        } else if has("frequency") {
            Dimension::FREQUENCY
        } else if ends("_force") {
            Dimension::FORCE
        } else {
            return parent.and_then(metric_unit);
        },
    )
}

/// Metrics that count per second of wall-clock time (the simulator's speed: the HCCI engine's
/// `cycles_per_second` is engine cycles simulated per second of computing), which a unit of
/// frequency would pass off as the engine's own (that is `frequency_hz`).
pub const WALL_CLOCK_RATES: &[&str] = &["cycles_per_second"];

/// The unit of a [`WALL_CLOCK_RATES`] metric, in `results_units.json` and on plot axes.
pub const WALL_CLOCK_UNIT: &str = "1/s (wall clock)";

/// A display unit for values of dimension `d`: the factor to multiply SI values by and the
/// unit text (`(1e-3, "kPa")`), chosen from the largest magnitude.
pub fn display_unit(d: Option<Dimension>, values: &[f64]) -> (f64, String) {
    let Some(d) = d else {
        return (1.0, "SI".into());
    };
    if d == Dimension::DIMENSIONLESS {
        return (1.0, "-".into());
    }
    let big = values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    if big == 0.0 {
        return (1.0, d.si_unit());
    }
    let text = format_si(big, d);
    let unit = text
        .split_once(' ')
        .map(|(_, u)| u.to_string())
        .unwrap_or_default();
    match parse_quantity(&format!("1 {unit}")) {
        Ok(q) if q.value > 0.0 && q.dimension == d => (1.0 / q.value, unit),
        _ => (1.0, d.si_unit()),
    }
}

/// Whether a metric is shown in percent, as the console prints it: a dimensionless
/// efficiency (`eta_sys`, `indicated_efficiency`, `overall_efficiency.tian`). Ratios and
/// fractions (`delivery_ratio`, `fuel_retention`, and the scavenging's
/// `trapping_efficiency` and `charging_efficiency`) stay as they are, as `simulate` prints them.
pub fn in_percent(key: &str) -> bool {
    metric_unit(key) == Some(Dimension::DIMENSIONLESS)
        && !matches!(key, "trapping_efficiency" | "charging_efficiency")
        && key
            .split('.')
            .any(|k| k.starts_with("eta") || k.contains("efficiency"))
}

/// Readable names of the metrics that have an obvious one (see [`metric_name`]).
const METRIC_NAMES: &[(&str, &str)] = &[
    ("frequency_hz", "frequency"),
    ("indicated_power", "indicated power"),
    ("indicated_work", "indicated work"),
    ("indicated_efficiency", "indicated efficiency"),
    ("air_power.tian", "air power, Tian"),
    ("air_power.riofrio_eq5", "air power, Eq. 5"),
    ("overall_efficiency.tian", "overall efficiency, Tian"),
    (
        "overall_efficiency.riofrio_eq5",
        "overall efficiency, Eq. 5",
    ),
    ("delivery_ratio", "delivery ratio"),
    ("intake_ratio", "intake ratio"),
    ("trapping_efficiency", "trapping efficiency"),
    ("charging_efficiency", "charging efficiency"),
    ("fuel_retention", "fuel retention"),
    ("peak_pressure", "peak pressure"),
    ("eta_sys", "system efficiency η_sys"),
    ("eta_ke", "kinetic-energy efficiency η_KE"),
    ("eta_total", "total efficiency η_total"),
    ("energy_stored", "energy stored"),
    ("delivered_mass", "delivered mass"),
    ("peak_piston_speed", "peak piston speed"),
    (
        "cycles_per_second",
        "simulation speed (cycles per wall-clock second)",
    ),
];

/// Short names for the y axis of the metrics whose [`metric_name`] is too long for a panel's
/// height (a title has the width of the panel, an axis label only its height).
const AXIS_NAMES: &[(&str, &str)] = &[
    ("indicated_efficiency", "η_i"),
    ("overall_efficiency.tian", "η, Tian"),
    ("overall_efficiency.riofrio_eq5", "η, Eq. 5"),
    ("eta_sys", "η_sys"),
    ("eta_ke", "η_KE"),
    ("eta_total", "η_total"),
];

/// A metric's name for a y axis: a short one where the readable name is too long for a
/// panel's height (`eta_ke`: "η_KE", `overall_efficiency.tian`: "η, Tian"), else [`metric_name`].
pub fn metric_axis_name(key: &str) -> &str {
    AXIS_NAMES
        .iter()
        .find(|(k, _)| *k == key)
        .map_or_else(|| metric_name(key), |(_, name)| name)
}

/// A metric's name for a plot: the readable one where it has an obvious one
/// (`frequency_hz`: "frequency", `overall_efficiency.tian`: "overall efficiency, Tian"),
/// else the key itself, so that it can be found in `results.csv`.
pub fn metric_name(key: &str) -> &str {
    METRIC_NAMES
        .iter()
        .find(|(k, _)| *k == key)
        .map_or(key, |(_, name)| name)
}

/// The factor and unit a metric is drawn in: percent for an efficiency (see [`in_percent`]),
/// else the engineering unit of its dimension chosen from `values` (see [`display_unit`]).
fn metric_display(key: &str, values: &[f64]) -> (f64, String) {
    if in_percent(key) {
        (100.0, "%".into())
    } else if WALL_CLOCK_RATES.contains(&key) {
        (1.0, WALL_CLOCK_UNIT.into())
    } else {
        display_unit(metric_unit(key), values)
    }
}

/// The title of a metric's line panel: what it shows, and, where some cases give no value for
/// it, how many as a short note after it (`frequency (1 of 5 cases: no value)`; a long title
/// is cut at the figure's edge in the right-hand column).
fn panel_title(key: &str, values: &[f64]) -> String {
    let missing = values.iter().filter(|v| !v.is_finite()).count();
    if missing == 0 {
        metric_name(key).to_string()
    } else {
        format!(
            "{} ({missing} of {} cases: no value)",
            metric_name(key),
            values.len()
        )
    }
}

/// The legend entry of the dotted lines marking where a case failed.
const FAILED: &str = "failed case";

/// The smallest and largest finite value, or `None` if there is none.
fn finite_span(values: &[f64]) -> Option<(f64, f64)> {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// The distinct values of the first variable (display units) at which some case failed.
fn failed_at(results: &[CaseResult], factor: f64) -> Vec<f64> {
    let mut xs: Vec<f64> = Vec::new();
    for r in results {
        if r.status == crate::results::Status::Failed {
            let x = r.inputs[0] * factor;
            if x.is_finite() && !xs.contains(&x) {
                xs.push(x);
            }
        }
    }
    xs
}

fn var_dimension(v: &Variable) -> Option<Dimension> {
    match v.unit.as_deref() {
        Some("") => Some(Dimension::DIMENSIONLESS),
        Some(u) => parse_quantity(&format!("1 {u}")).ok().map(|q| q.dimension),
        None => None,
    }
}

/// Up to 4 significant digits, no trailing zeros.
fn sig4(x: f64) -> String {
    format_si(x, Dimension::DIMENSIONLESS)
}

fn label(name: &str, unit: &str) -> String {
    format!("{name} [{unit}]")
}

fn file_stem(metric: &str) -> String {
    metric
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One metric over all results (NaN where missing), in case order.
fn column(results: &[CaseResult], key: &str) -> Vec<f64> {
    results.iter().map(|r| plotted(r, key)).collect()
}

/// The value a plot draws for a case: its metric if the case ran to its end, NaN (left out)
/// if it failed, even where the failed run kept what it computed before failing (those values
/// stay in `results.csv`, beside the error; a plot would show them as if they were results).
fn plotted(r: &CaseResult, key: &str) -> f64 {
    match r.status {
        crate::results::Status::Ok => r.metric(key).unwrap_or(f64::NAN),
        crate::results::Status::Failed => f64::NAN,
    }
}

/// A panel's title when some cases give no value for its metric (they failed, or their run did
/// not measure it): the plot leaves them out, and says how many so that a gap in a line or a
/// short axis is not read as the whole sweep. Empty when every case has a value.
fn gaps_note(values: &[f64]) -> String {
    let missing = values.iter().filter(|v| !v.is_finite()).count();
    if missing == 0 {
        String::new()
    } else {
        format!(
            "no value for {missing} of {} cases (failed or not measured)",
            values.len()
        )
    }
}

/// Remove the plots an earlier run of the sweep in `dir` wrote (`lines`, `map_*`, `scatter_*`,
/// PNG and SVG), so that a resumed sweep plotting other metrics leaves no stale ones beside its
/// new tables. `dir` is the sweep's own folder (the run refuses any other), so these names are
/// its files.
fn remove_earlier_plots(dir: &Path) -> Result<(), SweepError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let plot = name.ends_with(".png") || name.ends_with(".svg");
        let ours =
            name.starts_with("lines.") || name.starts_with("map_") || name.starts_with("scatter_");
        if plot && ours {
            let path = entry.path();
            std::fs::remove_file(&path).map_err(|e| SweepError::io(path.as_path(), e))?;
        }
    }
    Ok(())
}

/// The scatter panel of metric `m` (its values `all`, drawn times `fm` in `um`) against the
/// varied field `v` (each case's value `x`). Its x axis spans the field's whole sampled range,
/// the range's ends and every case's value (as the line panels span every case), so that the
/// cases without a value (failed, or not measured) are seen missing, rather than the axis
/// shrinking to the cases that have one.
fn scatter_panel(m: &str, v: &Variable, x: &[f64], all: &[f64], fm: f64, um: &str) -> Panel {
    let (fx, ux) = display_unit(var_dimension(v), x);
    let sampled: Vec<f64> = x.iter().chain([&v.start, &v.end]).map(|x| x * fx).collect();
    let mut panel = Panel::new(
        gaps_note(all),
        label(&v.path, &ux),
        label(metric_axis_name(m), um),
    )
    .with_series(Series::points(
        "",
        x.iter().map(|x| x * fx).collect(),
        all.iter().map(|y| y * fm).collect(),
    ));
    if let Some((lo, hi)) = finite_span(&sampled) {
        panel = panel.with_x_span(lo, hi);
    }
    panel.log_x = v.spacing == crate::Spacing::Log;
    panel
}

/// The metrics of `metrics` for which no case has a value to plot (every case failed, or
/// none that ran measured it: `arrival_speed` is empty where the piston turned back before the
/// compressor end), which [`write_sweep_plots`] leaves out.
pub fn without_values<'a>(metrics: &'a [String], results: &[CaseResult]) -> Vec<&'a str> {
    metrics
        .iter()
        .filter(|m| !results.iter().any(|r| plotted(r, m).is_finite()))
        .map(String::as_str)
        .collect()
}

/// A note for each metric of `asked` (`--plot`) that [`write_sweep_plots`] leaves out because
/// no case has a value for it, naming it and why: it was drawn nowhere, silently.
pub fn unplotted_notes(asked: &[String], results: &[CaseResult]) -> Vec<String> {
    let ran = results
        .iter()
        .filter(|r| r.status == crate::results::Status::Ok)
        .count();
    let failed = results.len() - ran;
    let why = match (ran, failed) {
        (0, _) => "every case failed, and a plot leaves failed cases out".to_string(),
        (_, 0) => format!(
            "none of the {ran} case{} measured it: its cells in results.csv are empty",
            if ran == 1 { "" } else { "s" }
        ),
        _ => format!(
            "none of the {ran} case{} that ran measured it (its cells in results.csv are \
             empty), and the other {failed} failed",
            if ran == 1 { "" } else { "s" }
        ),
    };
    without_values(asked, results)
        .into_iter()
        .map(|m| format!("--plot {m}: no case has a value to plot ({why}), so it is not plotted"))
        .collect()
}

/// Writes the plots of a sweep into `dir`; returns the files written. Metrics that no case
/// has a value for are skipped ([`without_values`]).
pub fn write_sweep_plots(
    dir: &Path,
    title: &str,
    vars: &[Variable],
    sampling: &Sampling,
    results: &[CaseResult],
    metrics: &[String],
) -> Result<Vec<PathBuf>, SweepError> {
    let mut files = Vec::new();
    remove_earlier_plots(dir)?;
    let mut results: Vec<CaseResult> = results.to_vec();
    results.sort_by_key(|r| r.case);
    let io = |e: freepiston_report::ReportError| SweepError::io(dir, e);
    let skipped = without_values(metrics, &results);
    let metrics: Vec<&String> = metrics
        .iter()
        .filter(|m| !skipped.contains(&m.as_str()))
        .collect();
    if metrics.is_empty() || vars.is_empty() {
        return Ok(files);
    }
    let xs = |k: usize| -> Vec<f64> { results.iter().map(|r| r.inputs[k]).collect() };
    let (fx0, ux0) = display_unit(var_dimension(&vars[0]), &xs(0));
    let grid = *sampling == Sampling::Grid;
    if grid && vars.len() <= 2 {
        // lines: x = first variable, one line per value of the second
        let mut fig = Figure::new(if vars.len() == 2 {
            format!("{title}: one line per {}", vars[1].path)
        } else {
            title.to_string()
        });
        fig.columns = if metrics.len() > 1 { 2 } else { 1 };
        let second: Vec<f64> = if vars.len() == 2 {
            vars[1].grid()
        } else {
            vec![f64::NAN]
        };
        let pick: Vec<usize> = if second.len() <= MAX_LINES {
            (0..second.len()).collect()
        } else {
            (0..MAX_LINES)
                .map(|i| i * (second.len() - 1) / (MAX_LINES - 1))
                .collect()
        };
        let (fy1, uy1) = if vars.len() == 2 {
            display_unit(var_dimension(&vars[1]), &second)
        } else {
            (1.0, String::new())
        };
        // every panel covers the whole sweep, the failed cases too (marked where they are)
        let x_all: Vec<f64> = xs(0).iter().map(|x| x * fx0).collect();
        let span = finite_span(&x_all);
        // (a 2-D sweep's lines each have their own failures: a line across the panel would
        // cross the lines that have a value there, so only a 1-D sweep marks them)
        let failed = if vars.len() == 1 {
            failed_at(&results, fx0)
        } else {
            Vec::new()
        };
        for m in &metrics {
            let all = column(&results, m);
            let (fm, um) = metric_display(m, &all);
            let mut panel = Panel::new(
                panel_title(m, &all),
                label(&vars[0].path, &ux0),
                label(metric_axis_name(m), &um),
            );
            if let Some((lo, hi)) = span {
                panel = panel.with_x_span(lo, hi);
            }
            for &x in &failed {
                panel = panel.with_vline(x, FAILED);
            }
            for &j in &pick {
                // by case index (a grid's case is i * ny + j), not by the value: a resumed
                // sweep runs the folder's values, which equal the typed ones only to rounding
                let ny = second.len();
                let rows: Vec<&CaseResult> = results
                    .iter()
                    .filter(|r| vars.len() == 1 || r.case % ny == j)
                    .collect();
                let x: Vec<f64> = rows.iter().map(|r| r.inputs[0] * fx0).collect();
                let y: Vec<f64> = rows.iter().map(|r| plotted(r, m) * fm).collect();
                let name = if vars.len() == 2 {
                    let unit = if uy1 == "-" { "" } else { uy1.as_str() };
                    format!("{} {unit}", sig4(second[j] * fy1))
                        .trim_end()
                        .to_string()
                } else {
                    String::new()
                };
                panel = panel.with_series(Series::new(name, x, y));
            }
            fig = fig.with_panel(panel);
        }
        match write_figure(&fig, &dir.join("lines")) {
            Ok(f) => files.extend(f),
            Err(freepiston_report::ReportError::EmptyData { .. }) => {}
            Err(e) => return Err(io(e)),
        }
        if vars.len() == 2 && vars[0].grid().len() >= 2 && second.len() >= 2 {
            let gx = vars[0].grid();
            let (fy, uy) = display_unit(var_dimension(&vars[1]), &second);
            for m in &metrics {
                let all = column(&results, m);
                let (fm, um) = metric_display(m, &all);
                // z[j * nx + i] at (x_i, y_j); the case index is i * ny + j
                let (nx, ny) = (gx.len(), second.len());
                let mut z = vec![f64::NAN; nx * ny];
                for r in &results {
                    let (i, j) = (r.case / ny, r.case % ny);
                    if i < nx {
                        z[j * nx + i] = plotted(r, m) * fm;
                    }
                }
                // the grey cells counted in the title, as the line panels count their gaps
                let note = gaps_note(&all);
                let mut hm = HeatMap::new(
                    if note.is_empty() {
                        format!("{title}: {}", metric_name(m))
                    } else {
                        format!("{title}: {} ({note}, grey)", metric_name(m))
                    },
                    label(&vars[0].path, &ux0),
                    label(&vars[1].path, &uy),
                    label(metric_axis_name(m), &um),
                    gx.iter().map(|x| x * fx0).collect(),
                    second.iter().map(|y| y * fy).collect(),
                    z,
                );
                hm.log_x = vars[0].spacing == crate::Spacing::Log;
                hm.log_y = vars[1].spacing == crate::Spacing::Log;
                match write_heatmap(&hm, &dir.join(format!("map_{}", file_stem(m)))) {
                    Ok(f) => files.extend(f),
                    Err(freepiston_report::ReportError::EmptyData { .. }) => {}
                    Err(e) => return Err(io(e)),
                }
            }
        }
    } else {
        // scatter: each metric against each variable
        for m in &metrics {
            let all = column(&results, m);
            let (fm, um) = metric_display(m, &all);
            let mut fig = Figure::new(format!("{title}: {}", metric_name(m)));
            fig.columns = vars.len().min(2);
            for (k, v) in vars.iter().enumerate() {
                fig = fig.with_panel(scatter_panel(m, v, &xs(k), &all, fm, &um));
            }
            match write_figure(&fig, &dir.join(format!("scatter_{}", file_stem(m)))) {
                Ok(f) => files.extend(f),
                Err(freepiston_report::ReportError::EmptyData { .. }) => {}
                Err(e) => return Err(io(e)),
            }
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default plots leave out a metric every case shares (the compressor's η_KE, 48.25 %
    /// in a sweep of the piston's mass), take the next default instead, and plot it when
    /// asked for; one case plots its defaults as they are.
    #[test]
    fn a_default_metric_that_does_not_vary_is_not_plotted() {
        let case = |i: usize, eta_sys: f64| CaseResult {
            case: i,
            inputs: vec![i as f64],
            status: crate::results::Status::Ok,
            error: None,
            metrics: [
                ("eta_sys", eta_sys),
                ("energy_stored", 5.0 + eta_sys),
                ("peak_piston_speed", 10.0 - eta_sys),
                ("eta_ke", 0.4825),
                ("eta_total", 0.3 * eta_sys),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
            unmeasured: Default::default(),
        };
        let rs = [case(0, 0.13), case(1, 0.15), case(2, 0.14)];
        assert_eq!(
            choose_metrics(&[], &rs).unwrap(),
            ["eta_sys", "energy_stored", "peak_piston_speed", "eta_total"]
        );
        assert_eq!(
            choose_metrics(&["eta_ke".to_string()], &rs).unwrap(),
            ["eta_ke"]
        );
        assert_eq!(
            choose_metrics(&[], &rs[..1]).unwrap(),
            ["eta_sys", "energy_stored", "peak_piston_speed", "eta_ke"]
        );
    }

    /// An asked metric no case has a value for is named with why (not measured, or every case
    /// failed); one that some case has is not.
    #[test]
    fn an_asked_metric_without_values_is_noted() {
        use crate::results::Status;
        let case = |status, arrival: f64| CaseResult {
            case: 0,
            inputs: vec![1.0],
            status,
            error: None,
            metrics: [("eta_sys", 0.15), ("arrival_speed", arrival)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            unmeasured: Default::default(),
        };
        let asked = ["arrival_speed".to_string(), "eta_sys".to_string()];
        let rs = [case(Status::Ok, f64::NAN), case(Status::Ok, f64::NAN)];
        assert_eq!(without_values(&asked, &rs), ["arrival_speed"]);
        assert_eq!(
            unplotted_notes(&asked, &rs),
            ["--plot arrival_speed: no case has a value to plot (none of the 2 cases measured it: its cells in results.csv are empty), so it is not plotted"]
        );
        let rs = [case(Status::Ok, f64::NAN), case(Status::Failed, 3.0)];
        assert!(
            unplotted_notes(&asked, &rs)[0].contains("none of the 1 case that ran measured it"),
            "{:?}",
            unplotted_notes(&asked, &rs)
        );
        let rs = [case(Status::Failed, 3.0)];
        assert_eq!(without_values(&asked, &rs), asked);
        assert!(unplotted_notes(&asked, &rs)[1].contains("every case failed"));
        let rs = [case(Status::Ok, f64::NAN), case(Status::Ok, 3.0)];
        assert!(unplotted_notes(&asked, &rs).is_empty());
    }

    /// A failed case keeps what its run computed (in `results.csv`, beside its error), but a
    /// plot leaves it out like a case without a value, rather than draw it as a result.
    #[test]
    fn a_failed_case_is_left_out_of_the_plots() {
        let case = |status, eta: f64| CaseResult {
            case: 0,
            inputs: vec![1.0],
            status,
            error: None,
            metrics: [("eta_sys".to_string(), eta)].into_iter().collect(),
            unmeasured: Default::default(),
        };
        use crate::results::Status;
        let rs = [case(Status::Ok, 0.2), case(Status::Failed, 0.9)];
        let col = column(&rs, "eta_sys");
        assert_eq!(col[0], 0.2);
        assert!(col[1].is_nan());
        assert_eq!(
            gaps_note(&col),
            "no value for 1 of 2 cases (failed or not measured)"
        );
        assert!(plotted(&rs[0], "not_a_metric").is_nan());
    }

    #[test]
    fn a_panel_says_how_many_cases_it_leaves_out() {
        assert_eq!(gaps_note(&[1.0, 2.0]), "");
        assert_eq!(
            gaps_note(&[f64::NAN, 2.0, f64::NAN, 3.0]),
            "no value for 2 of 4 cases (failed or not measured)"
        );
    }

    /// `cycles_per_second` is the simulator's speed (engine cycles per second of wall-clock
    /// time): it was given the unit Hz, as if it were the engine's frequency (`frequency_hz`).
    /// Its unit says wall clock, in results_units.json and on a plot's axis.
    #[test]
    fn the_simulation_speed_is_not_a_frequency_of_the_engine() {
        assert_eq!(metric_unit("cycles_per_second"), None);
        assert_eq!(
            crate::results::metric_unit_text("cycles_per_second").as_deref(),
            Some("1/s (wall clock)")
        );
        assert_eq!(
            metric_display("cycles_per_second", &[60.0]),
            (1.0, "1/s (wall clock)".into())
        );
        assert_eq!(
            metric_name("cycles_per_second"),
            "simulation speed (cycles per wall-clock second)"
        );
        assert_eq!(metric_unit("frequency_hz"), Some(Dimension::FREQUENCY));
        assert_eq!(
            crate::results::metric_unit_text("frequency_hz").as_deref(),
            Some("Hz")
        );
    }

    /// A line panel is titled by its metric, with the missing cases as a note after it; its
    /// axis names the metric readably where it has an obvious name (else by its key), and an
    /// efficiency is drawn in percent as the console prints it, a ratio or fraction as is.
    #[test]
    fn panels_name_their_metric_readably() {
        assert_eq!(panel_title("frequency_hz", &[300.0, 301.0]), "frequency");
        assert_eq!(
            panel_title("overall_efficiency.tian", &[f64::NAN, 0.05, 0.06]),
            "overall efficiency, Tian (1 of 3 cases: no value)"
        );
        assert_eq!(metric_name("indicated_power"), "indicated power");
        assert_eq!(metric_name("delivery_ratio"), "delivery ratio");
        assert_eq!(metric_name("fuel_retention"), "fuel retention");
        assert_eq!(
            metric_name("energy_audit.residual"),
            "energy_audit.residual"
        );
        assert_eq!(
            metric_display("indicated_efficiency", &[0.2]),
            (100.0, "%".into())
        );
        assert_eq!(metric_display("overall_efficiency.tian", &[0.05]).1, "%");
        assert_eq!(metric_display("eta_sys", &[0.3]).1, "%");
        assert_eq!(metric_display("delivery_ratio", &[0.8]), (1.0, "-".into()));
        assert_eq!(metric_display("fuel_retention", &[0.9]).1, "-");
        assert_eq!(metric_display("frequency_hz", &[300.0]).1, "Hz");
        // the scavenging's efficiencies are fractions, as `simulate` prints them
        assert_eq!(metric_display("trapping_efficiency", &[0.8]).1, "-");
        assert_eq!(metric_display("charging_efficiency", &[0.5]).1, "-");
        // an axis (the panel's height) takes the short name, the title the long one
        assert_eq!(metric_axis_name("eta_ke"), "η_KE");
        assert_eq!(metric_name("eta_ke"), "kinetic-energy efficiency η_KE");
        assert_eq!(metric_axis_name("frequency_hz"), "frequency");
        assert_eq!(
            metric_axis_name("energy_audit.residual"),
            "energy_audit.residual"
        );
    }

    /// A scatter panel's x axis spans the varied field's sampled range, not only the cases
    /// with a value: an LHS sweep whose cases at the ends of a range failed drew its axis over
    /// the successful ones, so the failures were not seen missing.
    #[test]
    fn a_scatter_spans_the_sampled_range() {
        let v = crate::spec::parse_vary("compressor.bore=9mm..11mm", false).unwrap();
        let x = [9.1e-3, 9.9e-3, 10.2e-3, 10.9e-3];
        let all = [f64::NAN, 0.2, 0.3, f64::NAN];
        let close = |p: &Panel, lo: f64, hi: f64| {
            let (a, b) = p.x_span.unwrap();
            assert!((a - lo).abs() < 1e-9 && (b - hi).abs() < 1e-9, "{a}..{b}");
        };
        let p = scatter_panel("eta_sys", &v, &x, &all, 100.0, "%");
        close(&p, 9.0, 11.0);
        assert_eq!(p.x_label, "compressor.bore [mm]");
        assert!(p.title.contains("no value for 2 of 4 cases"), "{}", p.title);
        // a case outside the range (a resumed sweep's values are the folder's) is covered too
        let p = scatter_panel("eta_sys", &v, &[8.5e-3, 10e-3], &[0.1, 0.2], 100.0, "%");
        close(&p, 8.5, 11.0);
    }

    /// The failed cases are marked once per value of the first variable, in display units.
    #[test]
    fn failed_cases_are_marked_where_they_are() {
        use crate::results::Status;
        let case = |case, x, status| CaseResult {
            case,
            inputs: vec![x, 0.0],
            status,
            error: None,
            metrics: Default::default(),
            unmeasured: Default::default(),
        };
        let rs = [
            case(0, 1600.0, Status::Failed),
            case(1, 1600.0, Status::Failed),
            case(2, 1700.0, Status::Ok),
            case(3, 2000.0, Status::Failed),
        ];
        assert_eq!(failed_at(&rs, 0.5), vec![800.0, 1000.0]);
        assert_eq!(finite_span(&[f64::NAN, 2.0, 1.0]), Some((1.0, 2.0)));
        assert_eq!(finite_span(&[f64::NAN]), None);
    }

    #[test]
    fn units_of_metrics_and_display_units() {
        assert_eq!(metric_unit("eta_sys"), Some(Dimension::DIMENSIONLESS));
        assert_eq!(metric_unit("energy_stored"), Some(Dimension::ENERGY));
        assert_eq!(
            metric_unit("energy_audit.combustion_work"),
            Some(Dimension::ENERGY)
        );
        assert_eq!(metric_unit("delivered_mass"), Some(Dimension::MASS));
        assert_eq!(metric_unit("peak_piston_speed"), Some(Dimension::VELOCITY));
        assert_eq!(metric_unit("steps"), Some(Dimension::DIMENSIONLESS));
        assert_eq!(metric_unit("frequency_hz"), Some(Dimension::FREQUENCY));
        assert_eq!(metric_unit("x_tdc"), Some(Dimension::LENGTH));
        assert_eq!(
            metric_unit("compression_ratio_actual"),
            Some(Dimension::DIMENSIONLESS)
        );
        assert_eq!(metric_unit("fuel_per_cycle"), Some(Dimension::MASS));
        assert_eq!(metric_unit("air_power.tian"), Some(Dimension::POWER));
        assert_eq!(
            metric_unit("overall_efficiency.riofrio_barth"),
            Some(Dimension::DIMENSIONLESS)
        );
        assert_eq!(
            metric_unit("energy_audit.residual"),
            Some(Dimension::ENERGY)
        );
        assert_eq!(
            metric_unit("energy_audit.relative_residual"),
            Some(Dimension::DIMENSIONLESS)
        );
        assert_eq!(metric_unit("no_such_metric"), None);
        let (f, u) = display_unit(Some(Dimension::PRESSURE), &[2e6, 3.5e6]);
        assert_eq!(u, "MPa");
        assert!((f - 1e-6).abs() < 1e-20);
        let (f, u) = display_unit(Some(Dimension::MASS), &[3e-5]);
        assert_eq!(u, "mg");
        assert!((3e-5 * f - 30.0).abs() < 1e-9);
        assert_eq!(display_unit(None, &[1.0]).1, "SI");
    }
}
