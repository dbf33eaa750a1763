//! The plots of a free-piston-compressor run, in engineering units (ms, kPa, mL, mm).

use std::path::{Path, PathBuf};

use freepiston::fpc::{FpcRun, ShotMetrics};
use freepiston::timeseries::Columns;
use freepiston_report::{write_figure, Figure, Panel, ReportError, Series};

/// The figures [`write_all`] can write into its folder (each as `.png` and `.svg`).
pub const FIGURES: &[&str] = &[
    "pressures",
    "pv_combustion",
    "pv_compressor",
    "piston",
    "reservoir",
];

fn col(c: &Columns, name: &str, scale: f64) -> Vec<f64> {
    c.get(name)
        .map(|v| v.iter().map(|x| x * scale).collect())
        .unwrap_or_default()
}

/// The highest pressure the compressor can deliver against: adiabatic compression of the whole
/// compressor volume into its dead volume, `p_atm ((V_dead + V_swept)/V_dead)^γ` [Pa].
pub fn reservoir_limit(run: &FpcRun) -> f64 {
    let m = &run.model;
    let s = &m.scenario;
    let t = s.ambient.temperature.si;
    let g = m.air_medium.gamma(&m.air, t);
    let swept = m.a_c * (m.stroke - m.x0);
    s.ambient.pressure.si * ((m.dead_c + swept) / m.dead_c).powf(g)
}

/// Write every plot of the run into `dir`; returns the files written.
pub fn write_all(run: &FpcRun, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    let Some((c, _)) = &run.first else {
        return Ok(files);
    };
    let name = &run.model.scenario.name;
    let p_atm = run.model.scenario.ambient.pressure.si;
    let t = col(c, "time", 1e3);
    let chambers: Vec<&str> = ["combustion", "compressor", "reservoir"]
        .into_iter()
        .filter(|n| c.get(&format!("chamber.{n}.pressure")).is_some())
        .collect();

    let mut p =
        Panel::new("", "time [ms]", "pressure [kPa]").with_hline(p_atm * 1e-3, "atmosphere");
    for n in &chambers {
        p = p.with_series(Series::new(
            *n,
            t.clone(),
            col(c, &format!("chamber.{n}.pressure"), 1e-3),
        ));
    }
    files.extend(write_figure(
        &Figure::new(format!("{name}: chamber pressures")).with_panel(p),
        &dir.join("pressures"),
    )?);

    for n in ["combustion", "compressor"] {
        if !chambers.contains(&n) {
            continue;
        }
        let v = col(c, &format!("chamber.{n}.volume"), 1e6);
        let pr = col(c, &format!("chamber.{n}.pressure"), 1e-3);
        let mut panel = Panel::new("", "volume [mL]", "pressure [kPa]")
            .with_series(Series::new("simulated", v.clone(), pr.clone()))
            .with_hline(p_atm * 1e-3, "atmosphere");
        // The adiabat through the initial state, p V^γ = const with the initial γ (Fig. 11).
        if let (Some(&v0), Some(&p0), Some(g)) = (
            v.first(),
            pr.first(),
            c.get(&format!("chamber.{n}.gamma"))
                .and_then(|g| g.first().copied()),
        ) {
            let (lo, hi) = v
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            if hi > lo && lo > 0.0 {
                let xs: Vec<f64> = (0..=200)
                    .map(|i| lo + (hi - lo) * i as f64 / 200.0)
                    .collect();
                let ys: Vec<f64> = xs.iter().map(|x| p0 * (v0 / x).powf(g)).collect();
                panel =
                    panel.with_series(Series::dashed(format!("adiabat pV^{g:.3} = const"), xs, ys));
            }
        }
        files.extend(write_figure(
            &Figure::new(format!("{name}: P-V diagram, {n} side")).with_panel(panel),
            &dir.join(format!("pv_{n}")),
        )?);
    }

    let fig = Figure::new(format!("{name}: piston motion"))
        .with_panel(
            Panel::new("", "time [ms]", "position [mm]").with_series(Series::new(
                "",
                t.clone(),
                col(c, "body.piston.position", 1e3),
            )),
        )
        .with_panel(
            Panel::new("", "time [ms]", "velocity [m/s]").with_series(Series::new(
                "",
                t.clone(),
                col(c, "body.piston.velocity", 1.0),
            )),
        );
    files.extend(write_figure(&fig, &dir.join("piston"))?);

    if run.shots.len() > 1 {
        let n: Vec<f64> = run.shots.iter().map(|s| s.shot as f64).collect();
        let pc: Vec<f64> = run
            .shots
            .iter()
            .map(|s| s.reservoir_pressure_cooled * 1e-3)
            .collect();
        let fig = Figure::new(format!("{name}: reservoir pressure over repeated shots"))
            .with_panel(
                Panel::new("", "shot", "reservoir pressure after cooling [kPa]")
                    .with_series(Series::points("simulated", n.clone(), pc))
                    .with_hline(
                        reservoir_limit(run) * 1e-3,
                        "dead-volume limit p_atm (V_total/V_dead)^gamma",
                    ),
            )
            .with_panel(
                Panel::new("", "shot", "eta_total [%]").with_series(Series::points(
                    "",
                    n,
                    run.shots
                        .iter()
                        .map(|s: &ShotMetrics| s.eta_total * 100.0)
                        .collect(),
                )),
            );
        files.extend(write_figure(&fig, &dir.join("reservoir"))?);
    } else if chambers.contains(&"reservoir") {
        let fig = Figure::new(format!("{name}: reservoir pressure")).with_panel(
            Panel::new("", "time [ms]", "pressure [kPa]").with_series(Series::new(
                "",
                t,
                col(c, "chamber.reservoir.pressure", 1e-3),
            )),
        );
        files.extend(write_figure(&fig, &dir.join("reservoir"))?);
    } else {
        // A held reservoir: show the air delivered into it.
        let fig = Figure::new(format!("{name}: air delivered to the reservoir")).with_panel(
            Panel::new("", "time [ms]", "delivered mass [mg]").with_series(Series::new(
                "",
                t,
                col(c, "state.flow.delivery.mass", 1e6),
            )),
        );
        files.extend(write_figure(&fig, &dir.join("reservoir"))?);
    }
    Ok(files)
}
