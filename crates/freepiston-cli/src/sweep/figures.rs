//! `freepiston figures`: the papers' figures regenerated from the simulator, each written as
//! PNG + SVG with its data (CSV), and `figures.md` putting each beside the numbers the paper
//! reports.
//!
//! **Extension point**: [`FIGURES`] is the list of figures. A figure is an id, the paper, a
//! caption and a function that makes it in a [`Context`] and returns its files and the
//! markdown section for `figures.md`. Tian, Kittelson & Durfee (2009) Figs 3, 5, 12 and 15
//! are to be added there once the HCCI engine (kind `hcci-free-piston-engine`, preset
//! `tian2009`) exists; [`sweep_cases`] runs any scenario over explicit cases in parallel.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use freepiston::evaluate::set_field;
use freepiston::fpc::{self, FpcModel, FpcRun};
use freepiston::scenario::presets;
use freepiston::scenario::FpcScenario;
use freepiston::Scenario;
use freepiston_analysis::riofrio_barth::FpcDesign;
use freepiston_report::{write_csv_rows, write_figure, Figure, Panel, Series, SeriesStyle};
use freepiston_sweep::results::{input_cell, metric_cell, metric_keys, metric_unit_text};
use freepiston_sweep::toml;
use freepiston_sweep::{parse_vary, run_cases, Base, Case, CaseResult, Status, Variable};

use super::FiguresArgs;
use crate::Failure;

/// Where and how figures are made.
pub struct Context<'a> {
    /// The output folder.
    pub out: &'a Path,
    /// Worker threads for sweeps.
    pub threads: Option<usize>,
    /// Print nothing but errors.
    pub quiet: bool,
}

/// A figure made: its files and its section of `figures.md`.
pub struct Made {
    /// Files written (figures first).
    pub files: Vec<PathBuf>,
    /// Markdown: the figure, and a table of the paper's numbers beside ours.
    pub section: String,
}

/// One figure of a paper.
pub struct PaperFigure {
    /// Id (`riofrio-barth-fig3`), also the file stem.
    pub id: &'static str,
    /// The paper and figure number.
    pub paper: &'static str,
    /// What it shows.
    pub caption: &'static str,
    /// Makes it.
    pub make: fn(&Context<'_>) -> Result<Made, Failure>,
}

/// The figures `freepiston figures` regenerates, in order.
pub const FIGURES: &[PaperFigure] = &[
    PaperFigure {
        id: "riofrio-barth-fig3",
        paper: "Riofrio & Barth, Fig. 3",
        caption:
            "System efficiency against initial combustion pressure for several reservoir pressures",
        make: rb_fig3,
    },
    PaperFigure {
        id: "riofrio-barth-fig4",
        paper: "Riofrio & Barth, Fig. 4",
        caption: "Pressure drop in the combustion chamber right after combustion",
        make: rb_fig4,
    },
    PaperFigure {
        id: "riofrio-barth-fig11",
        paper: "Riofrio & Barth, Fig. 11",
        caption: "P-V curve of the combustion chamber of the prototype, with the adiabat",
        make: rb_fig11,
    },
    PaperFigure {
        id: "tian-fig3",
        paper: "Tian et al. 2009, Fig. 3",
        caption: "Speed, compression ratio and bore for 30 W (aspect ratio 1)",
        make: tian_fig3,
    },
    PaperFigure {
        id: "tian-fig5",
        paper: "Tian et al. 2009, Fig. 5",
        caption: "Actual compression ratio over speed for one geometric ratio, motored, with leakage",
        make: tian_fig5,
    },
    PaperFigure {
        id: "tian-fig8",
        paper: "Tian et al. 2009, Figs 7-8",
        caption: "Operating range over speed: fuel retention, actual and needed compression ratio",
        make: tian_fig8,
    },
    PaperFigure {
        id: "tian-fig11",
        paper: "Tian et al. 2009, Fig. 11",
        caption: "Reed valve response over speed: delivery ratio and delivery ratio x rpm",
        make: tian_fig11,
    },
    PaperFigure {
        id: "tian-fig12-crank",
        paper: "Tian et al. 2009, Fig. 12",
        caption: "Power density and efficiency over speed (crank-driven, as in the paper)",
        make: tian_fig12_crank,
    },
    PaperFigure {
        id: "tian-fig12",
        paper: "Tian et al. 2009, Fig. 12",
        caption: "Power density and efficiency over speed (the free engine's speed set by its piston mass)",
        make: tian_fig12,
    },
    PaperFigure {
        id: "tian-fig15",
        paper: "Tian et al. 2009, Fig. 15",
        caption: "Pressure trace of one cycle at 300 Hz (the tian2009 preset's converged cycle)",
        make: tian_fig15,
    },
];

/// Tian Fig. 3 from the corrected Aichlmayr estimate (models.md §1).
fn tian_fig3(cx: &Context<'_>) -> Result<Made, Failure> {
    use freepiston_analysis::tian::{bore_for_power, PerformanceInputs};
    let id = "tian-fig3";
    let speeds: Vec<f64> = (0..60)
        .map(|i| 50.0 * (20.0f64).powf(i as f64 / 59.0))
        .collect();
    let mut panel = Panel::new("", "speed [Hz]", "bore for 30 W [mm]");
    panel.log_x = true;
    panel.log_y = true;
    let ratios = [6.0, 8.0, 10.0, 15.0, 20.0];
    let mut bores = Vec::new();
    for r in ratios {
        let base = PerformanceInputs::tian_design_point(r);
        let b: Vec<f64> = speeds
            .iter()
            .map(|&f| bore_for_power(30.0, f, r, &base) * 1e3)
            .collect();
        panel = panel.with_series(Series::new(format!("r = {r}"), speeds.clone(), b.clone()));
        bores.push(b);
    }
    let mut files = write_figure(
        &Figure::new("Tian et al. Fig. 3: bore for 30 W over speed and compression ratio")
            .with_panel(panel),
        &cx.out.join(id),
    )
    .map_err(run_err)?;
    let csv = cx.out.join(format!("{id}.csv"));
    let mut headers = vec!["speed [Hz]".to_string()];
    headers.extend(ratios.iter().map(|r| format!("bore r={r} [mm]")));
    let rows: Vec<Vec<String>> = speeds
        .iter()
        .enumerate()
        .map(|(i, f)| {
            std::iter::once(*f)
                .chain(bores.iter().map(|b| b[i]))
                .map(freepiston_report::format_csv_f64)
                .collect()
        })
        .collect();
    write_csv_rows(&csv, &headers, &rows).map_err(run_err)?;
    files.push(csv);
    let b7 = bore_for_power(
        30.0,
        1e6 / 3000.0,
        10.0,
        &PerformanceInputs::tian_design_point(10.0),
    ) * 1e3;
    let section = format!(
        "The corrected performance estimate (`(π/4)^(1/3)`, docs/models.md §1) with kerosene, Φ = 1, \
         η_fc,i = 0.244, η_m = 1 and Taylor's charging efficiency.\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | bore for 30 W at 20 000 rpm, r = 10 | about 7 mm | {b7:.2} mm |\n"
    );
    Ok(Made { files, section })
}

/// Tian Fig. 5 from the motored engine (prescribed sinusoidal piston motion, leakage, Annand).
/// The paper plots the actual ratio against the geometric one, a curve per speed; this plots
/// the actual ratio over speed for the one geometric ratio of the engine, a curve per gap.
fn tian_fig5(cx: &Context<'_>) -> Result<Made, Failure> {
    use freepiston::motored::{motored_cycle, MotoredEngine};
    let id = "tian-fig5";
    let rpm: Vec<f64> = (0..8).map(|i| 5000.0 + 5000.0 * i as f64).collect();
    let mut panel = Panel::new("", "speed [rpm]", "compression ratio [-]");
    let mut rows = Vec::new();
    let mut geometric = 0.0;
    for gap in [3e-6, 5e-6, 8e-6] {
        let mut actual = Vec::new();
        for &n in &rpm {
            let e = MotoredEngine {
                bore: 7e-3,
                stroke: 7e-3,
                compression_ratio: 15.0,
                speed: n / 60.0,
                gap_tdc: gap,
                gap_bdc: gap,
                land_length: 4e-3,
                oil_sealing: 0.0,
                wall_temperature: 400.0,
                heat_transfer: true,
                ambient_pressure: 101_325.0,
                ambient_temperature: 298.15,
                cycles: 3,
            };
            let c = motored_cycle(&e).map_err(run_err)?;
            geometric = c.compression_ratio_geometric;
            actual.push(c.compression_ratio_actual);
            rows.push(vec![
                freepiston_report::format_csv_f64(gap),
                format!("{n}"),
                format!("{}", c.compression_ratio_geometric),
                format!("{}", c.compression_ratio_actual),
                format!("{}", c.leaked_fraction),
            ]);
        }
        panel = panel.with_series(Series::new(
            format!("actual, gap {:.0} µm", gap * 1e6),
            rpm.clone(),
            actual,
        ));
    }
    panel = panel.with_hline(geometric, format!("geometric (trapped), {geometric:.1}"));
    let mut files = write_figure(
        &Figure::new(
            "Actual compression ratio over speed, motored 7 mm engine (cf. Tian et al. Fig. 5)",
        )
        .with_panel(panel),
        &cx.out.join(id),
    )
    .map_err(run_err)?;
    let csv = cx.out.join(format!("{id}.csv"));
    write_csv_rows(
        &csv,
        &[
            "gap [m]".into(),
            "speed [rpm]".into(),
            "compression_ratio_geometric [-]".into(),
            "compression_ratio_actual [-]".into(),
            "leaked_fraction [-]".into(),
        ],
        &rows,
    )
    .map_err(run_err)?;
    files.push(csv);
    let section = format!(
        "A motored 7 mm bore, 7 mm stroke engine (geometric ratio 15 with the piston at TDC; \
         trapped when a port over the last 10 % of the stroke closes), with Annand heat transfer \
         and the gap leakage of docs/models.md §2. The paper's trend holds: the actual ratio falls \
         below the geometric one, more at low speed (more time per cycle to leak and lose heat). \
         The axes differ from the paper's: its Fig. 5 plots the actual ratio against the \
         geometric ratio, a curve per speed; here the actual ratio is plotted over speed for this \
         engine's one geometric ratio (the dashed line, {geometric:.1} trapped), a curve per gap. \
         The paper gives no numbers for this figure.\n"
    );
    Ok(Made { files, section })
}

/// Tian Fig. 12, for the free-piston engine: its speed is emergent, so the speed is varied
/// through the piston mass (3–9 g) of the `tian2009` preset, and each converged limit cycle gives
/// the indicated power density (per cm³ swept) and the indicated and overall efficiencies. A
/// design that reaches no limit cycle (it stalls, or runs on unconverged) has its row in the
/// CSV with its status and empty result cells: the last cycle of such a run (a misfire before
/// the stall, say) is no operating point, and its efficiencies are no result.
fn tian_fig12(cx: &Context<'_>) -> Result<Made, Failure> {
    let id = "tian-fig12";
    let base = freepiston::scenario::presets::find("tian2009")
        .map_err(Failure::input)?
        .toml;
    let mut rows = Vec::new();
    let (mut f, mut dens, mut eta_i, mut eta_o) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut unconverged: Vec<String> = Vec::new();
    let mut statuses: Vec<String> = Vec::new();
    let masses = [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    for grams in masses {
        let text =
            freepiston::evaluate::set_field(base, "piston.mass", toml::Value::Float(grams * 1e-3))
                .map_err(Failure::input)?;
        let point = fig12_point(&text)?;
        rows.push(point.row(grams));
        match point.limit_cycle {
            Some(c) => {
                f.push(c.frequency * 60.0);
                dens.push(c.power_density);
                eta_i.push(c.indicated_efficiency * 100.0);
                eta_o.push(c.overall_efficiency * 100.0);
            }
            None => {
                unconverged.push(format!("{grams} g"));
                if !statuses.contains(&point.status) {
                    statuses.push(point.status.clone());
                }
            }
        }
    }
    // what this run found, in numbers (the plot alone does not say what it left out)
    let mut found = String::new();
    let span = f.iter().copied().fold(None, |a: Option<(f64, f64)>, x| {
        Some(a.map_or((x, x), |(l, h)| (l.min(x), h.max(x))))
    });
    found.push_str(&format!(
        "\n{} of the {} masses reach a limit cycle{}.",
        masses.len() - unconverged.len(),
        masses.len(),
        if unconverged.is_empty() {
            String::new()
        } else {
            format!(
                " ({} do not: {})",
                unconverged.join(", "),
                statuses.join(", ")
            )
        }
    ));
    // (the masses run from light to heavy, so the first point is the fastest)
    if let (Some((lo, hi)), Some(fast), Some(slow)) = (span, dens.first(), dens.last()) {
        let band = if hi < 20_000.0 {
            " below the paper's optimum band of 20 000–40 000 rpm, which this form does not reach"
        } else {
            ""
        };
        found.push_str(&format!(
            " Their speeds span {lo:.0}–{hi:.0} rpm,{band}; the power density is {fast:.1} W/cm³ at the fastest and {slow:.1} W/cm³ at the slowest.\n"
        ));
    } else {
        found.push('\n');
    }
    let fig = Figure::new(
        "Tian et al. Fig. 12 (free-piston form): power density and efficiency over speed",
    )
    .with_panel(
        Panel::new("", "speed [rpm]", "indicated power density [W/cm^3]")
            .with_series(Series::points("", f.clone(), dens)),
    )
    .with_panel(
        // (from zero: the efficiencies on their true scale, and room below the overall one
        // for the legend, which would cover a point in every corner otherwise)
        Panel::new("", "speed [rpm]", "efficiency [%]")
            .with_series(Series::points("indicated", f.clone(), eta_i))
            .with_series(Series::points("overall (Tian)", f, eta_o))
            .with_hline(0.0, ""),
    );
    let mut files = write_figure(&fig, &cx.out.join(id)).map_err(run_err)?;
    let csv = cx.out.join(format!("{id}.csv"));
    write_csv_rows(
        &csv,
        &[
            "piston mass [g]".into(),
            "frequency [Hz]".into(),
            "indicated_power [W]".into(),
            "power_density [W/cm^3]".into(),
            "indicated_efficiency [-]".into(),
            "overall_efficiency_tian [-]".into(),
            "converged [0/1]".into(),
            "status".into(),
        ],
        &rows,
    )
    .map_err(run_err)?;
    files.push(csv);
    let mut section = "The paper's Fig. 12 combines its leakage, kinetics and reed results over the speed \
        of a crank-like engine and finds the optimum between 20 000 and 40 000 rpm. In the free-piston \
        engine the speed is emergent, so here it is varied through the piston mass of the `tian2009` \
        preset (3–9 g) and each point is a converged limit cycle of the full model (designs that do \
        not converge are listed in the CSV with their status and empty result cells, and left out \
        of the plot).\n"
        .to_string();
    section.push_str(&found);

    Ok(Made { files, section })
}

/// One design of [`tian_fig12`]: how its run ended and, if it reached one, its limit cycle.
struct Fig12Point {
    /// The run's status as `summary.json` writes it (`converged`, `stalled`, `cycle-limit`, …).
    status: String,
    /// The converged cycle's results; `None` for a run that reached no limit cycle.
    limit_cycle: Option<Fig12Cycle>,
}

/// The results of a converged limit cycle, as [`tian_fig12`] plots them.
#[derive(Clone, Copy)]
struct Fig12Cycle {
    /// \[Hz\]
    frequency: f64,
    /// \[W\]
    indicated_power: f64,
    /// Indicated power per cm³ swept \[W/cm³\].
    power_density: f64,
    /// [-]
    indicated_efficiency: f64,
    /// Overall efficiency, Tian's stored energy [-].
    overall_efficiency: f64,
}

impl Fig12Point {
    /// The CSV row: a run without a limit cycle has empty result cells (never a number of its
    /// last, unconverged cycle), a flag 0 and its status.
    fn row(&self, grams: f64) -> Vec<String> {
        let cell = freepiston_report::format_csv_f64;
        let mut row = vec![format!("{grams}")];
        match self.limit_cycle {
            Some(c) => row.extend(
                [
                    c.frequency,
                    c.indicated_power,
                    c.power_density,
                    c.indicated_efficiency,
                    c.overall_efficiency,
                ]
                .map(cell),
            ),
            None => row.extend(std::iter::repeat_n(String::new(), 5)),
        }
        row.push(if self.limit_cycle.is_some() { "1" } else { "0" }.into());
        row.push(self.status.clone());
        row
    }
}

/// Runs one design of [`tian_fig12`] (an HCCI scenario's TOML text).
fn fig12_point(text: &str) -> Result<Fig12Point, Failure> {
    let Scenario::Hcci(s) = Scenario::from_toml(text).map_err(Failure::input)? else {
        return Err(Failure::run("tian2009 is not an HCCI scenario"));
    };
    let run = freepiston::hcci::simulate(&s).map_err(Failure::input)?;
    let net = run.model.network().map_err(run_err)?;
    let sm = freepiston::hcci::summarize(&run, &net);
    Ok(fig12_point_of(&sm, s.piston.bore.si))
}

/// [`Fig12Point`] of a run's summary, for an engine of bore `bore` \[m\]: a limit cycle only
/// where the run converged and every result of the cycle was measured.
fn fig12_point_of(sm: &freepiston::hcci::HcciSummary, bore: f64) -> Fig12Point {
    let limit_cycle = if sm.converged {
        match (
            sm.frequency_hz,
            sm.indicated_power,
            sm.stroke,
            sm.indicated_efficiency,
            sm.overall_efficiency.tian,
        ) {
            (Some(frequency), Some(p), Some(stroke), Some(eta_i), Some(eta_o))
                if frequency > 0.0 =>
            {
                let swept = std::f64::consts::FRAC_PI_4 * bore * bore * stroke;
                Some(Fig12Cycle {
                    frequency,
                    indicated_power: p,
                    power_density: p / (swept * 1e6),
                    indicated_efficiency: eta_i,
                    overall_efficiency: eta_o,
                })
            }
            _ => None,
        }
    } else {
        None
    };
    Fig12Point {
        status: sm.status.clone(),
        limit_cycle,
    }
}

/// Tian Figs 7–8: `analyze operating-range`.
fn tian_fig8(cx: &Context<'_>) -> Result<Made, Failure> {
    let (files, section) = crate::hcci_analyses::figure_operating_range(cx.out, "tian-fig8")?;
    Ok(Made { files, section })
}

/// Tian Fig. 11: `analyze reed-valve`.
fn tian_fig11(cx: &Context<'_>) -> Result<Made, Failure> {
    let (files, section) = crate::hcci_analyses::figure_reed_valve(cx.out, "tian-fig11")?;
    Ok(Made { files, section })
}

/// Tian Fig. 12 in the paper's crank form: `analyze speed-map`.
fn tian_fig12_crank(cx: &Context<'_>) -> Result<Made, Failure> {
    let (files, section) = crate::hcci_analyses::figure_speed_map(cx.out, "tian-fig12-crank")?;
    Ok(Made { files, section })
}

/// Tian Fig. 15: the tian2009 preset's converged cycle.
fn tian_fig15(cx: &Context<'_>) -> Result<Made, Failure> {
    let id = "tian-fig15";
    let text = freepiston::scenario::presets::find("tian2009")
        .map_err(Failure::input)?
        .toml;
    let Scenario::Hcci(s) = Scenario::from_toml(text).map_err(Failure::input)? else {
        return Err(Failure::run("tian2009 is not an HCCI scenario"));
    };
    let run = freepiston::hcci::simulate(&s).map_err(Failure::input)?;
    let net = run.model.network().map_err(run_err)?;
    let sm = freepiston::hcci::summarize(&run, &net);
    let c = run
        .cycles
        .iter()
        .find(|c| Some(c.cycle) == sm.reported_cycle)
        .ok_or_else(|| Failure::run("the run has no complete cycle"))?;
    let (Some(frequency), Some(indicated_power), Some(eta_i), Some(eta_o)) = (
        c.frequency_hz,
        c.indicated_power,
        c.indicated_efficiency,
        c.overall_efficiency_tian,
    ) else {
        return Err(Failure::run(format!(
            "cycle {} of the run has no frequency (no next TDC) or inducted no fuel",
            c.cycle
        )));
    };
    let i0 = run
        .output
        .times
        .iter()
        .position(|&t| t >= c.t_start)
        .unwrap_or(0);
    let i1 = run
        .output
        .times
        .iter()
        .rposition(|&t| t <= c.t_end)
        .unwrap_or(i0);
    let mut t = Vec::new();
    let mut p = [Vec::new(), Vec::new(), Vec::new()];
    for i in i0..=i1 {
        if net
            .eval(
                run.output.times[i],
                &run.output.states[i],
                &run.output.modes[i],
                None,
            )
            .is_ok()
        {
            let e = net.last_eval();
            t.push((run.output.times[i] - c.t_start) * 1e3);
            for (k, pk) in p.iter_mut().enumerate() {
                pk.push(e.chambers[k].pressure * 1e-3);
            }
        }
    }
    let mut panel = Panel::new("", "time from trapping [ms]", "pressure [kPa]");
    panel.log_y = true;
    for (k, label) in ["combustion chamber", "crankcase", "compressor"]
        .iter()
        .enumerate()
    {
        panel = panel.with_series(Series::new(*label, t.clone(), p[k].clone()));
    }
    let mut files = write_figure(
        &Figure::new(format!(
            "Tian et al. Fig. 15: one converged cycle at {frequency:.0} Hz"
        ))
        .with_panel(panel),
        &cx.out.join(id),
    )
    .map_err(run_err)?;
    let csv = cx.out.join(format!("{id}.csv"));
    let rows: Vec<Vec<String>> = (0..t.len())
        .map(|i| {
            [t[i], p[0][i], p[1][i], p[2][i]]
                .into_iter()
                .map(freepiston_report::format_csv_f64)
                .collect()
        })
        .collect();
    write_csv_rows(
        &csv,
        &[
            "time from trapping [ms]".into(),
            "combustion chamber [kPa]".into(),
            "crankcase [kPa]".into(),
            "compressor [kPa]".into(),
        ],
        &rows,
    )
    .map_err(run_err)?;
    files.push(csv);
    let section = format!(
        "The `tian2009` preset from its start to its limit cycle (cycle {}).\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | frequency | 300 Hz | {:.1} Hz |\n\
         | indicated power | 30 W | {:.1} W |\n\
         | indicated efficiency | 24.4 % | {:.1} % |\n\
         | overall efficiency (Tian's stored energy) | 5.9 % | {:.2} % |\n\n\
         The ignition integral is the one fitted to n-dodecane kinetics (`fit-ignition`); every \
         difference is explained in docs/presets/tian2009.md.\n",
        c.cycle,
        frequency,
        indicated_power,
        eta_i * 100.0,
        eta_o * 100.0
    );
    Ok(Made { files, section })
}

/// The free piston compressor of a scenario, if it is one.
#[allow(unreachable_patterns)] // more machine kinds are coming
fn as_fpc(s: Scenario) -> Option<Box<FpcScenario>> {
    match s {
        Scenario::Fpc(f) => Some(f),
        _ => None,
    }
}

fn run_err(e: impl std::fmt::Display) -> Failure {
    Failure::run(e)
}

/// Runs `cases` of `base` (with `vars` naming the inputs) on all cores through the sweep
/// machinery, writes them as `out/<id>.csv` ([`write_cases_csv`]) and returns them sorted by
/// case.
pub fn sweep_cases(
    cx: &Context<'_>,
    id: &str,
    base: &Base,
    vars: &[Variable],
    cases: &[Case],
) -> Result<Vec<CaseResult>, Failure> {
    let results = Mutex::new(Vec::with_capacity(cases.len()));
    run_cases(base, vars, cases, cx.threads, |r| {
        if let Ok(mut v) = results.lock() {
            v.push(r);
        }
        Ok(())
    })
    .map_err(run_err)?;
    let mut results = results.into_inner().unwrap_or_default();
    results.sort_by_key(|r| r.case);
    write_cases_csv(&cx.out.join(format!("{id}.csv")), vars, &results)?;
    Ok(results)
}

/// The metrics that are flags (a `bool` of a run's summary, a metric of `0` or `1`): the
/// boolean leaves of both kinds' summaries (`full_expansion_reached`, `converged`, …).
fn flag_metrics() -> BTreeSet<String> {
    fn leaves(prefix: &str, v: &serde_json::Value, out: &mut BTreeSet<String>) {
        match v {
            serde_json::Value::Bool(_) => {
                out.insert(prefix.to_string());
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    leaves(&key, x, out);
                }
            }
            _ => {}
        }
    }
    let mut out = BTreeSet::new();
    if let Ok(v) = serde_json::to_value(fpc::ShotMetrics::default()) {
        leaves("", &v, &mut out);
    }
    leaves(
        "",
        &freepiston::hcci::HcciSummary::default().to_json(),
        &mut out,
    );
    out
}

/// The header of a metric's column, `name [unit]` as in every CSV of the figures: `[0/1]`
/// for a flag, `[-]` for a dimensionless metric, its SI unit from its name otherwise, and
/// `[SI]` where the name does not say (as a varied field's column).
fn metric_column(key: &str, flags: &BTreeSet<String>) -> String {
    let unit = if flags.contains(key) {
        "0/1".to_string()
    } else {
        metric_unit_text(key).unwrap_or_else(|| "SI".to_string())
    };
    format!("{key} [{unit}]")
}

/// Whether a metric is an efficiency (`eta_sys`, `run.eta_total`, `indicated_efficiency`,
/// `overall_efficiency.tian`): a result only of a run that finished.
fn is_efficiency(key: &str) -> bool {
    let last = key.rsplit('.').next().unwrap_or(key);
    last.starts_with("eta_") || key.contains("efficiency")
}

/// Writes the cases as a figure's CSV: the sweep's `results.csv` (`case`, the varied fields,
/// `status`, `error`, every metric), with each metric's unit in its header ([`metric_column`]),
/// as the figures' other tables have them, and no efficiency of a failed case (what a run that
/// failed part-way computed is kept to say how far it got, but its efficiency is no result).
fn write_cases_csv(path: &Path, vars: &[Variable], results: &[CaseResult]) -> Result<(), Failure> {
    let keys = metric_keys(results);
    let flags = flag_metrics();
    let mut headers = vec!["case".to_string()];
    headers.extend(vars.iter().map(Variable::column));
    headers.extend(["status".to_string(), "error".to_string()]);
    headers.extend(keys.iter().map(|k| metric_column(k, &flags)));
    let rows: Vec<Vec<String>> = results
        .iter()
        .map(|r| {
            let mut row = vec![r.case.to_string()];
            row.extend(r.inputs.iter().zip(vars).map(|(&x, v)| input_cell(x, v)));
            row.push(r.status.as_str().into());
            row.push(r.error.clone().unwrap_or_default());
            row.extend(keys.iter().map(|k| {
                if r.status != Status::Ok && is_efficiency(k) {
                    return String::new();
                }
                r.metric(k).map(metric_cell).unwrap_or_default()
            }));
            row
        })
        .collect();
    write_csv_rows(path, &headers, &rows).map_err(run_err)
}

/// Eq. 10 with the gas model's values for this design (as `simulate` reports it under
/// `closed_form`): γ of air at ambient, R_e of the products, the work-equivalent γ_e of the
/// expansion from P_e0 to P_atm, T_AFT of the charge.
fn eq10(m: &FpcModel) -> Option<f64> {
    let s = &m.scenario;
    let t_amb = s.ambient.temperature.si;
    let patm = s.ambient.pressure.si;
    let design = FpcDesign {
        pe0: m.target_pressure,
        ps: s.reservoir.pressure.si,
        patm,
        t_amb,
        gamma: m.air_medium.gamma(&m.air, t_amb),
        gamma_e: fpc::work_equivalent_exponent(
            m.combustion_medium.as_ref(),
            &m.products,
            m.flame_temperature,
            m.target_pressure,
            patm,
        ),
        r_air: m.air_medium.gas_constant(&m.air),
        r_e: m.combustion_medium.gas_constant(&m.products),
        r_mix: m.combustion_medium.gas_constant(&m.charge),
        t_aft: m.flame_temperature,
        e: m.lhv / (1.0 + m.afr_stoich / s.combustion.equivalence_ratio),
        k: 1.0 - m.fuel_fraction(),
    };
    design.analyze().ok().map(|a| a.eta_sys)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{:.1} %", 100.0 * v))
}

/// Fig. 3: η_sys over P_e0 for several P_s, simulated (matched start, Eq. 9) and Eq. 10.
fn rb_fig3(cx: &Context<'_>) -> Result<Made, Failure> {
    let id = "riofrio-barth-fig3";
    let preset = presets::find("riofrio-barth").map_err(run_err)?;
    let text = set_field(
        preset.toml,
        "piston.initial_position",
        toml::Value::String("matched".into()),
    )
    .map_err(run_err)?;
    let base = Base::new(
        "preset riofrio-barth (initial_position = \"matched\")",
        text,
    )
    .map_err(run_err)?;
    let mut vars = vec![
        parse_vary("combustion.initial_pressure=1MPa..7MPa:2", true).map_err(run_err)?,
        parse_vary("reservoir.pressure=300kPa..1000kPa:2", true).map_err(run_err)?,
    ];
    base.check(&mut vars).map_err(run_err)?;
    let design_pe0 = 3.548e6;
    let mut pe0: Vec<f64> = (0..=12).map(|i| 1e6 + 0.5e6 * i as f64).collect();
    pe0.push(design_pe0);
    pe0.sort_by(f64::total_cmp);
    let ps = [300e3, 500e3, 653e3, 800e3, 1000e3];
    let mut cases = Vec::new();
    for &s in &ps {
        for &p in &pe0 {
            cases.push(Case {
                index: cases.len(),
                values: vec![p, s],
            });
        }
    }
    if !cx.quiet {
        eprintln!("{id}: {} simulations ...", cases.len());
    }
    let results = sweep_cases(cx, id, &base, &vars, &cases)?;
    let sim = |p: f64, s: f64| -> Option<f64> {
        results
            .iter()
            .find(|r| r.inputs == [p, s] && r.status == Status::Ok)
            .and_then(|r| r.metric("eta_sys"))
    };
    // Eq. 10 on a finer grid of P_e0, with the gas model's values of each design
    let fine: Vec<f64> = (0..=48).map(|i| 1e6 + 0.125e6 * i as f64).collect();
    let closed = |p: f64, s: f64| -> Option<f64> {
        let t = base.case_text(&vars, &[p, s]).ok()?;
        let sc = as_fpc(Scenario::from_toml(&t).ok()?)?;
        eq10(&FpcModel::new(&sc).ok()?)
    };
    let mut panel = Panel::new(
        "",
        "initial combustion pressure P_e0 [MPa]",
        "system efficiency eta_sys [%]",
    );
    let mut closed_rows = Vec::new();
    for &s in &ps {
        let (x, y): (Vec<f64>, Vec<f64>) = pe0
            .iter()
            .map(|&p| (p * 1e-6, sim(p, s).map_or(f64::NAN, |v| 100.0 * v)))
            .unzip();
        panel = panel.with_series(Series::new(
            format!("simulated, P_s = {:.0} kPa", s * 1e-3),
            x,
            y,
        ));
    }
    // The palette follows the series index: three empty series (skipped when drawn) put each
    // closed form in the colour of its simulation, eight series on.
    for _ in ps.len()..8 {
        panel = panel.with_series(Series::new("", vec![], vec![]));
    }
    for &s in &ps {
        let y: Vec<f64> = fine
            .iter()
            .map(|&p| {
                let v = closed(p, s);
                closed_rows.push(vec![
                    format!("{p:?}"),
                    format!("{s:?}"),
                    v.map(|v| format!("{v:?}")).unwrap_or_default(),
                ]);
                v.map_or(f64::NAN, |v| 100.0 * v)
            })
            .collect();
        panel = panel.with_series(Series::dashed(
            format!("Eq. 10, P_s = {:.0} kPa", s * 1e-3),
            fine.iter().map(|p| p * 1e-6).collect(),
            y,
        ));
    }
    write_csv_rows(
        &cx.out.join(format!("{id}-eq10.csv")),
        &[
            "combustion.initial_pressure [Pa]".into(),
            "reservoir.pressure [Pa]".into(),
            "eta_sys_eq10 [-]".into(),
        ],
        &closed_rows,
    )
    .map_err(run_err)?;
    let mut fig = Figure::new(
        "Riofrio & Barth Fig. 3: system efficiency vs initial combustion pressure (matched start)",
    )
    .with_panel(panel);
    fig.height = 1100;
    let mut files = write_figure(&fig, &cx.out.join(id)).map_err(run_err)?;
    files.push(cx.out.join(format!("{id}.csv")));
    files.push(cx.out.join(format!("{id}-eq10.csv")));

    let failed = results
        .iter()
        .filter(|r| r.status == Status::Failed)
        .count();
    let max_sim = results
        .iter()
        .filter(|r| r.status == Status::Ok)
        .filter_map(|r| r.metric("eta_sys").map(|v| (v, r.inputs.clone())))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let mut md = String::new();
    md.push_str(
        "The `riofrio-barth` preset (M = 250 g, A_e = 5.07 cm², A_c = 2.85 cm², NASA-7 gases, \
         start matched by Eq. 9) run at every (P_e0, P_s) through the sweep machinery \
         (solid), against the closed form Eq. 10 with the same gas model's values (dashed). \
         The paper plots Eq. 10 only.\n\n",
    );
    md.push_str("| P_s | η_sys at P_e0 = 3.548 MPa: simulated / Eq. 10 | at 7 MPa: simulated / Eq. 10 |\n|---|---|---|\n");
    for &s in &ps {
        md.push_str(&format!(
            "| {:.0} kPa | {} / {} | {} / {} |\n",
            s * 1e-3,
            pct(sim(design_pe0, s)),
            pct(closed(design_pe0, s)),
            pct(sim(7e6, s)),
            pct(closed(7e6, s))
        ));
    }
    md.push_str("\n| quantity | paper / docs/models.md §10 | freepiston |\n|---|---|---|\n");
    md.push_str(&format!(
        "| η_sys at the design point (P_e0 = 3548 kPa, P_s = 653 kPa) | 13.1–17.3 % (Eq. 10, T_AFT 2300–2903 K) | {} simulated, {} Eq. 10 (T_AFT {:.0} K) |\n",
        pct(sim(design_pe0, 653e3)),
        pct(closed(design_pe0, 653e3)),
        design_flame_temperature(&base, &vars).unwrap_or(f64::NAN)
    ));
    md.push_str(&format!(
        "| η_sys at high P_e0 | \"up to 20 %\" (text); 19–21 % for P_e0 up to 5–7 MPa (docs/models.md) | {} simulated, {} Eq. 10 at 7 MPa and 653 kPa |\n",
        pct(sim(7e6, 653e3)),
        pct(closed(7e6, 653e3))
    ));
    if let Some((v, at)) = max_sim {
        md.push_str(&format!(
            "| largest simulated η_sys in the sweep | – | {} at P_e0 = {:.2} MPa, P_s = {:.0} kPa |\n",
            pct(Some(v)),
            at[0] * 1e-6,
            at[1] * 1e-3
        ));
    }
    md.push_str(&format!(
        "\nη_sys rises with P_e0 and falls with P_s, as in the paper. The simulation stays a \
         little below Eq. 10 because the valves and the breathe-in cost work that the closed \
         form ignores. {} of {} simulations failed{}.\n",
        failed,
        results.len(),
        if failed > 0 {
            " (gaps in the solid lines; see the CSV for the reasons)"
        } else {
            ""
        }
    ));
    Ok(Made { files, section: md })
}

fn design_flame_temperature(base: &Base, vars: &[Variable]) -> Option<f64> {
    let t = base.case_text(vars, &[3.548e6, 653e3]).ok()?;
    let s = as_fpc(Scenario::from_toml(&t).ok()?)?;
    FpcModel::new(&s).ok().map(|m| m.flame_temperature)
}

/// Runs a preset of the free piston compressor.
fn run_preset(name: &str) -> Result<FpcRun, Failure> {
    let s = as_fpc(presets::load(name).map_err(run_err)?)
        .ok_or_else(|| Failure::run(format!("{name} is not a free piston compressor")))?;
    let run = fpc::simulate(&s).map_err(run_err)?;
    if let Some(e) = &run.failure {
        return Err(Failure::run(format!("{name}: the simulation failed: {e}")));
    }
    Ok(run)
}

fn column(run: &FpcRun, name: &str, scale: f64) -> Result<Vec<f64>, Failure> {
    let (c, _) = run
        .first
        .as_ref()
        .ok_or_else(|| Failure::run("the run recorded no time series"))?;
    c.get(name)
        .map(|v| v.iter().map(|x| x * scale).collect())
        .ok_or_else(|| Failure::run(format!("the run has no column {name}")))
}

/// Fig. 4: the combustion pressure after combustion, from the `riofrio-barth` run.
fn rb_fig4(cx: &Context<'_>) -> Result<Made, Failure> {
    let id = "riofrio-barth-fig4";
    let run = run_preset("riofrio-barth")?;
    let sh = run.shots.first().cloned().unwrap_or_default();
    let t = column(&run, "time", 1e3)?;
    let p = column(&run, "chamber.combustion.pressure", 1e-3)?;
    let s = &run.model.scenario;
    let patm = s.ambient.pressure.si * 1e-3;
    let crack = s
        .combustion
        .intake_valve
        .cracking_pressure
        .map_or(0.0, |q| q.si)
        * 1e-3;
    // full expansion is marked where it was reached (a shot that never reaches it has no time)
    let tfe = sh.full_expansion_time.map(|t| t * 1e3);
    let mark = || {
        tfe.map(|tfe| {
            Series::points(
                format!(
                    "full expansion, V/V0 = {:.2} at {:.2} ms",
                    sh.expansion_ratio.unwrap_or(f64::NAN),
                    tfe
                ),
                vec![tfe],
                vec![patm],
            )
        })
    };
    let mut lin = Panel::new("", "time [ms]", "combustion pressure [kPa]")
        .with_series(Series::new("simulated", t.clone(), p.clone()));
    let mut log = Panel::new("log scale", "time [ms]", "combustion pressure [kPa]")
        .with_series(Series::new("simulated", t.clone(), p.clone()));
    if let Some(m) = mark() {
        lin = lin.with_series(m);
    }
    if let Some(m) = mark() {
        log = log.with_series(m);
    }
    let lin = lin.with_hline(patm, "atmosphere");
    let mut log = log.with_hline(patm, "atmosphere");
    log.log_y = true;
    // The breathe-in, which the figure is about, is a few kPa below the atmosphere: on the
    // scales above it cannot be seen. A third panel shows the states near the atmosphere
    // (within 10 kPa above it, from full expansion on, where the intake valve can open), with
    // the valve's cracking level in its own colour.
    let t_near = tfe.unwrap_or(f64::INFINITY);
    let (tz, pz): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(&p)
        .filter(|&(&ti, &pi)| ti >= t_near && pi <= patm + 10.0)
        .map(|(&ti, &pi)| (ti, pi))
        .unzip();
    let mut panels = vec![lin, log];
    if tz.len() >= 2 {
        let span = (tz[0], tz[tz.len() - 1]);
        panels.push(
            Panel::new(
                "near the atmosphere: the breathe-in",
                "time [ms]",
                "combustion pressure [kPa]",
            )
            .with_series(Series::new("simulated", tz, pz))
            .with_series(
                Series::new(
                    "intake valve cracks (P_atm − P_cvd)",
                    vec![span.0, span.1],
                    vec![patm - crack; 2],
                )
                .with_style(SeriesStyle::Dashed)
                .with_color(2),
            )
            .with_hline(patm, "atmosphere"),
        );
    }
    let mut fig = Figure::new(
        "Riofrio & Barth Fig. 4: pressure drop in the combustion chamber after combustion",
    );
    for panel in panels {
        fig = fig.with_panel(panel);
    }
    let mut files = write_figure(&fig, &cx.out.join(id)).map_err(run_err)?;
    let rows: Vec<Vec<String>> = t
        .iter()
        .zip(&p)
        .map(|(a, b)| vec![format!("{:?}", a * 1e-3), format!("{:?}", b * 1e3)])
        .collect();
    let csv = cx.out.join(format!("{id}.csv"));
    write_csv_rows(
        &csv,
        &["time [s]".into(), "chamber.combustion.pressure [Pa]".into()],
        &rows,
    )
    .map_err(run_err)?;
    files.push(csv);
    let pmin = p.iter().copied().fold(f64::INFINITY, f64::min);
    let tfe_text = tfe.map_or_else(|| "– (not reached)".to_string(), |t| format!("{t:.2}"));
    let md = format!(
        "The combustion-side pressure of the `riofrio-barth` preset (P_e0 = 3548 kPa burned \
         charge, M = 250 g, P_cvd = 2.3 kPa, P_s = 653 kPa).\n\n\
         | quantity | paper / docs/models.md §10 | freepiston |\n|---|---|---|\n\
         | initial pressure | 3548 kPa | {:.0} kPa |\n\
         | expansion | \"all the way down to atmospheric pressure, whereupon the intake check valve opens\" | reaches {:.1} kPa at {} ms, lowest {:.1} kPa (P_atm − P_cvd = {:.1} kPa), then breathes in |\n\
         | full-expansion volume ratio V_ef/V_e0 | 17.24 (closed form, γ_e = 1.249) | {:.2} (NASA-7 products) |\n\
         | expansion work W_e | Eq. 1 | {:.3} J |\n\
         | duration | \"a very short duration of time\" | {} ms to full expansion; stroke ends at {:.2} ms |\n",
        p.first().copied().unwrap_or(f64::NAN),
        patm,
        tfe_text,
        pmin,
        patm - crack,
        sh.expansion_ratio.unwrap_or(f64::NAN),
        sh.expansion_work.unwrap_or(f64::NAN),
        tfe_text,
        sh.simulated_time * 1e3,
    );
    Ok(Made { files, section: md })
}

/// Fig. 11: the P-V curve of the prototype's combustion chamber with the adiabat.
fn rb_fig11(cx: &Context<'_>) -> Result<Made, Failure> {
    let id = "riofrio-barth-fig11";
    let run = run_preset("riofrio-barth-experiment")?;
    let sh = run.shots.first().cloned().unwrap_or_default();
    let v = column(&run, "chamber.combustion.volume", 1e6)?;
    let p = column(&run, "chamber.combustion.pressure", 1e-3)?;
    let g = column(&run, "chamber.combustion.gamma", 1.0)?;
    let patm = run.model.scenario.ambient.pressure.si * 1e-3;
    // the adiabat p V^γ = const through the peak (end of the burn), γ of the gas there
    let k = p
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let (v0, p0, g0) = (v[k], p[k], g[k]);
    let vmax = v.iter().copied().fold(f64::MIN, f64::max);
    let va: Vec<f64> = (0..=200)
        .map(|i| v0 + (vmax - v0) * i as f64 / 200.0)
        .collect();
    let pa: Vec<f64> = va.iter().map(|x| p0 * (v0 / x).powf(g0)).collect();
    let adiabat = format!("adiabat pV^{g0:.3} = const through the peak");
    let lin = Panel::new("", "volume [cm^3]", "combustion pressure [kPa]")
        .with_series(Series::new("simulated", v.clone(), p.clone()))
        .with_series(Series::dashed(adiabat.clone(), va.clone(), pa.clone()))
        .with_hline(patm, "atmosphere");
    let mut log = Panel::new("", "volume [cm^3] (log)", "combustion pressure [kPa] (log)")
        .with_series(Series::new("simulated", v.clone(), p.clone()))
        .with_series(Series::dashed(adiabat, va, pa))
        .with_hline(patm, "atmosphere");
    log.log_x = true;
    log.log_y = true;
    let mut fig = Figure::new(
        "Riofrio & Barth Fig. 11: P-V curve in the combustion chamber (prototype shot)",
    )
    .with_panel(lin)
    .with_panel(log);
    fig.columns = 2;
    fig.height = 800;
    let mut files = write_figure(&fig, &cx.out.join(id)).map_err(run_err)?;
    let rows: Vec<Vec<String>> = v
        .iter()
        .zip(&p)
        .map(|(a, b)| vec![format!("{:?}", a * 1e-6), format!("{:?}", b * 1e3)])
        .collect();
    let csv = cx.out.join(format!("{id}.csv"));
    write_csv_rows(
        &csv,
        &[
            "chamber.combustion.volume [m^3]".into(),
            "chamber.combustion.pressure [Pa]".into(),
        ],
        &rows,
    )
    .map_err(run_err)?;
    files.push(csv);
    let p_end = p.last().copied().unwrap_or(f64::NAN);
    let md = format!(
        "The `riofrio-barth-experiment` preset: the bench-top prototype's efficient shot \
         (6.4 mL combustion volume, spark ignition with a Wiebe burn, magnets, 187 mL reservoir \
         at 222.75 kPa). No heat loss or leakage is modelled, so the simulated expansion follows \
         the adiabat through the peak; with a volume ratio of only {:.1} over the 4 in stroke \
         it cannot reach atmospheric pressure. The paper's measured curve (the cold first \
         firing) falls below the adiabat and flattens at atmospheric pressure: heat loss and \
         leakage, which the paper calls non-negligible, make that difference.\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | expansion | below PV^γ, \"becomes flat at atmospheric pressure\" | on the adiabat pV^{:.3}: peak {:.0} kPa at {:.2} cm³, {:.1} kPa at the end of the stroke ({:.1} cm³; P_atm = {:.1} kPa) |\n\
         | reservoir | 222.75 → 235 kPa | {:.2} → {:.1} kPa (cooled) |\n\
         | energy stored (Eq. 5) | 2.48 J | {:.2} J |\n\
         | η_total (Eq. 24) | 5.10 % | {:.2} % |\n\
         | η_invest (Eq. 25) | 39 % | {:.0} % |\n\
         | η_sys | 1.99 % | {:.2} % |\n",
        vmax / v0,
        g0,
        p0,
        v0,
        p_end,
        vmax,
        patm,
        sh.reservoir_pressure_start * 1e-3,
        sh.reservoir_pressure_cooled * 1e-3,
        sh.energy_stored,
        sh.eta_total.map_or(f64::NAN, |e| e * 100.0),
        sh.eta_invest.map_or(f64::NAN, |e| e * 100.0),
        sh.eta_sys.map_or(f64::NAN, |e| e * 100.0),
    );
    Ok(Made { files, section: md })
}

/// Run `figures`.
pub fn run(a: FiguresArgs) -> Result<(), Failure> {
    for o in &a.only {
        if !FIGURES.iter().any(|f| f.id == o) {
            let hint = freepiston::scenario::nearest(o, FIGURES.iter().map(|f| f.id))
                .map(|s| format!(" (did you mean {s}?)"))
                .unwrap_or_default();
            return Err(Failure::input(format!(
                "--only {o}: no such figure{hint}; the figures are: {}",
                FIGURES.iter().map(|f| f.id).collect::<Vec<_>>().join(", ")
            )));
        }
    }
    let chosen = |f: &PaperFigure| a.only.is_empty() || a.only.iter().any(|o| o == f.id);
    if a.list {
        // with --only, the list is of those figures (checked above), e.g. to see their captions
        for f in FIGURES.iter().filter(|f| chosen(f)) {
            println!("  {:<24} {}: {}", f.id, f.paper, f.caption);
        }
        return Ok(());
    }
    if a.threads == Some(0) {
        return Err(Failure::input(
            "--threads = 0: must be 1 or more (worker threads)",
        ));
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("figures"));
    crate::out_folder(&out)?;
    let cx = Context {
        out: &out,
        threads: a.threads,
        quiet: a.quiet,
    };
    let mut md = String::from(
        "# The papers' figures, regenerated by freepiston\n\n\
         Made by `freepiston figures --out DIR` from the simulator itself (nothing is digitised \
         from the papers); each figure is written as PNG and SVG with its data as CSV. The \
         tables put the numbers the papers report (and the checks of `docs/models.md` §10) beside \
         freepiston's.\n\n",
    );
    let p = out.join("figures.md");
    // With --only, the sections of the other figures are kept from an earlier figures.md in
    // the folder (their files are there too), so that it still describes every figure made.
    let earlier = if a.only.is_empty() {
        String::new()
    } else {
        std::fs::read_to_string(&p).unwrap_or_default()
    };
    let mut sections: Vec<Option<String>> = FIGURES
        .iter()
        .map(|f| earlier_section(&earlier, f))
        .collect();
    let kept = sections.iter().filter(|s| s.is_some()).count();
    let mut all = Vec::new();
    let mut remade = 0;
    for (i, f) in FIGURES.iter().enumerate().filter(|(_, f)| chosen(f)) {
        let start = std::time::Instant::now();
        let made = (f.make)(&cx).map_err(|e| Failure {
            code: e.code,
            message: format!("{}: {}", f.id, e.message),
        })?;
        if !a.quiet {
            println!(
                "{:<22} {} ({:.1} s): {}",
                f.id,
                f.paper,
                start.elapsed().as_secs_f64(),
                made.files
                    .iter()
                    .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().to_string()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if sections[i].is_some() {
            remade += 1;
        }
        sections[i] = Some(format!(
            "{}{}\n\n![{}]({}.png)\n\n{}\n",
            section_marker(f),
            section_heading(f),
            f.paper,
            f.id,
            made.section
        ));
        all.extend(made.files);
    }
    for s in sections.iter().flatten() {
        md.push_str(s);
    }
    std::fs::write(&p, md)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", p.display())))?;
    if !a.quiet {
        let kept = kept - remade;
        let others = if kept > 0 {
            format!(
                " (keeping the section{} of {kept} other figure{} made before)",
                if kept == 1 { "" } else { "s" },
                if kept == 1 { "" } else { "s" }
            )
        } else {
            String::new()
        };
        println!("wrote {}{others} and {} files", p.display(), all.len());
    }
    Ok(())
}

/// The line that starts a figure's section of `figures.md` (an HTML comment, not shown),
/// by which a later `--only` run finds the section to replace.
fn section_marker(f: &PaperFigure) -> String {
    format!("<!-- figure: {} -->\n", f.id)
}

/// A figure's section heading in `figures.md`.
fn section_heading(f: &PaperFigure) -> String {
    format!("## {} — {}", f.paper, f.caption)
}

/// The section of figure `f` in an earlier `figures.md` (from its marker line, or its heading
/// line in a file written before the markers, to the next section's marker or `## ` heading),
/// if it has one. The line after a marker is taken as the heading whatever it says (a caption
/// may have changed since), and lines are matched whole, from their start.
fn earlier_section(md: &str, f: &PaperFigure) -> Option<String> {
    // the byte offset of a line equal to `line` (which ends in '\n')
    let find_line = |line: &str| {
        if md.starts_with(line) {
            Some(0)
        } else {
            md.find(&format!("\n{line}")).map(|i| i + 1)
        }
    };
    let marker = section_marker(f);
    let heading = format!("{}\n", section_heading(f));
    let (start, body) = match find_line(&marker) {
        Some(i) => {
            let a = i + marker.len();
            (i, md[a..].find('\n').map_or(md.len(), |j| a + j + 1))
        }
        None => {
            let i = find_line(&heading)?;
            (i, i + heading.len())
        }
    };
    // search from the newline that ends the heading, so that a next section starting right
    // after it is found ('\n' is one byte, so these offsets are character boundaries)
    let from = if body > 0 && md.as_bytes()[body - 1] == b'\n' {
        body - 1
    } else {
        body
    };
    let end = [md[from..].find("\n<!-- figure: "), md[from..].find("\n## ")]
        .into_iter()
        .flatten()
        .min()
        .map_or(md.len(), |j| from + j + 1);
    let text = &md[start..end];
    // a section read from a file without markers gets one, so the next run finds it the same
    Some(if text.starts_with(&marker) {
        text.to_string()
    } else {
        format!("{marker}{text}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use freepiston::hcci::{EnergyPair, HcciSummary};

    /// A run of Fig. 12 that stalled reports no result: its last cycle (a misfire, with a
    /// negative indicated efficiency and no frequency) leaves every result cell empty, with
    /// the flag 0 and the status; a converged run's row holds its cycle's numbers and a 1.
    #[test]
    fn a_stalled_fig12_row_has_no_efficiency() {
        let stalled = HcciSummary {
            status: "stalled".into(),
            converged: false,
            frequency_hz: None,
            stroke: Some(5e-3),
            indicated_power: None,
            indicated_efficiency: Some(-0.036),
            overall_efficiency: EnergyPair {
                tian: Some(0.0),
                riofrio_eq5: Some(0.0),
            },
            ..Default::default()
        };
        let p = fig12_point_of(&stalled, 7e-3);
        assert!(p.limit_cycle.is_none());
        assert_eq!(p.row(3.0), ["3", "", "", "", "", "", "0", "stalled"]);
        // a run that ran on unconverged, with every number of its last cycle: still none
        let ran_on = HcciSummary {
            status: "cycle-limit".into(),
            frequency_hz: Some(250.0),
            indicated_power: Some(20.0),
            indicated_efficiency: Some(0.2),
            overall_efficiency: EnergyPair {
                tian: Some(0.05),
                riofrio_eq5: None,
            },
            ..stalled.clone()
        };
        let row = fig12_point_of(&ran_on, 7e-3).row(4.0);
        assert_eq!(row, ["4", "", "", "", "", "", "0", "cycle-limit"]);
        // converged: the cycle's numbers (power density per cm³ swept)
        let converged = HcciSummary {
            status: "converged".into(),
            converged: true,
            ..ran_on
        };
        let row = fig12_point_of(&converged, 7e-3).row(5.0);
        let swept_cm3 = std::f64::consts::FRAC_PI_4 * 49e-6 * 5e-3 * 1e6;
        assert_eq!(
            row,
            [
                "5".to_string(),
                "250".into(),
                "20".into(),
                freepiston_report::format_csv_f64(20.0 / swept_cm3),
                "0.2".into(),
                "0.05".into(),
                "1".into(),
                "converged".into(),
            ]
        );
    }

    /// The sweep's table as a figure writes it: a unit in every metric's header (`[0/1]` for a
    /// flag), and no efficiency of a failed case (its other numbers stay).
    #[test]
    fn a_figures_sweep_table_has_units_and_no_failed_efficiency() {
        let flags = flag_metrics();
        for k in ["full_expansion_reached", "reached_end", "converged"] {
            assert!(flags.contains(k), "{k}: {flags:?}");
        }
        assert!(!flags.contains("eta_sys"));
        assert_eq!(metric_column("reached_end", &flags), "reached_end [0/1]");
        assert_eq!(metric_column("eta_sys", &flags), "eta_sys [-]");
        assert_eq!(
            metric_column("peak_combustion_pressure", &flags),
            "peak_combustion_pressure [Pa]"
        );
        assert_eq!(metric_column("mystery", &flags), "mystery [SI]");
        for (k, yes) in [
            ("eta_sys", true),
            ("run.eta_total", true),
            ("overall_efficiency.tian", true),
            ("indicated_efficiency", true),
            ("energy_stored", false),
            ("theta_max", false),
        ] {
            assert_eq!(is_efficiency(k), yes, "{k}");
        }
        let dir = std::env::temp_dir().join(format!("fp-figures-cases-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("cases.csv");
        let vars = [parse_vary("piston.mass=200g..300g:2", true).unwrap()];
        let case = |case: usize, status: Status, error: Option<&str>| CaseResult {
            case,
            inputs: vec![[0.2, 0.3][case]],
            status,
            error: error.map(str::to_string),
            metrics: [
                ("eta_sys".to_string(), -0.05),
                ("energy_stored".to_string(), 1.5),
                ("reached_end".to_string(), 0.0),
            ]
            .into_iter()
            .collect(),
            unmeasured: Default::default(),
        };
        let results = [
            case(0, Status::Ok, None),
            case(1, Status::Failed, Some("the solver failed")),
        ];
        write_cases_csv(&path, &vars, &results).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(
            text,
            "case,piston.mass [kg],status,error,energy_stored [J],eta_sys [-],reached_end [0/1]\n\
             0,0.2,ok,,1.5,-0.05,0\n\
             1,0.3,failed,the solver failed,1.5,,0\n"
        );
    }

    /// Sections are cut at the next section's marker or heading, whatever the text between
    /// holds (non-ASCII, a caption changed since, an empty body), and a heading is matched
    /// only as a whole line.
    #[test]
    fn earlier_sections_are_cut_at_the_next_one() {
        let (a, b) = (&FIGURES[0], &FIGURES[1]);
        let (ma, mb) = (section_marker(a), section_marker(b));
        let hb = section_heading(b);
        // a changed caption after a's marker, non-ASCII text, then b's section
        let md = format!(
            "# title\n\n{ma}## an older caption — µ η °\n\nbody of a: 5 µm\n\n{mb}{hb}\n\nbody of b\n"
        );
        let got = earlier_section(&md, a).unwrap();
        assert_eq!(
            got,
            format!("{ma}## an older caption — µ η °\n\nbody of a: 5 µm\n\n")
        );
        assert_eq!(
            earlier_section(&md, b).unwrap(),
            format!("{mb}{hb}\n\nbody of b\n")
        );
        // an empty section followed at once by the next marker
        let md = format!("{ma}## a\n{mb}{hb}\nb\n");
        assert_eq!(earlier_section(&md, a).unwrap(), format!("{ma}## a\n"));
        // a file without markers: found by heading, given its marker; `### ` does not match
        let md = format!("intro\n{hb}\n\nbody — of b\n## next\n");
        assert_eq!(
            earlier_section(&md, b).unwrap(),
            format!("{mb}{hb}\n\nbody — of b\n")
        );
        assert!(earlier_section(&format!("#{hb}\nx\n"), b).is_none());
        // a marker on the file's last line, with no heading after it
        assert_eq!(earlier_section(&ma, a).unwrap(), ma);
    }
}
