//! The plots of a free-piston-compressor run, in engineering units (ms, kPa, mL, mm).

use freepiston::fpc::{FpcRun, ShotMetrics};
use freepiston::refine::refined;
use freepiston::solver::RunOutput;
use freepiston::timeseries::{columns, Columns};
use freepiston_report::{Figure, Panel, Series};

use crate::simulate::Outputs;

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
/// compressor volume into its dead volume with the compressor's gas model,
/// `p_atm ((V_dead + V_swept)/V_dead)^γ` for a perfect gas \[Pa\]
/// ([`freepiston::fpc::FpcModel::compressor_limit`], which the warnings use too).
pub fn reservoir_limit(run: &FpcRun) -> f64 {
    run.model.compressor_limit()
}

/// The reference adiabat `p V^γ = const` of a P-V diagram (Riofrio & Barth Fig. 11), as
/// (volumes, pressures, γ) in the units of `v` and `p`: on the compressor side through the
/// initial state (an ideal closed compression), on the combustion side (`through_peak`) through
/// the peak-pressure state and towards larger volumes (the burned gas's ideal expansion; a shot
/// that starts unburned would otherwise put it through the fresh charge). It is drawn only up
/// to 1.5 times the simulated peak, so that its rise where the delivery valve opens does not
/// set the plot's scale. `None` without a usable γ or volume range.
fn adiabat_reference(
    v: &[f64],
    p: &[f64],
    gamma: Option<&[f64]>,
    through_peak: bool,
) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let i = if through_peak {
        p.iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))?
            .0
    } else {
        0
    };
    let (v0, p0, g) = (*v.get(i)?, *p.get(i)?, *gamma?.get(i)?);
    let (lo, hi) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let p_max = p
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(p0, f64::max);
    let cap = 1.5 * p_max;
    // the smallest volume at which the adiabat stays below the cap
    let mut v_from = (v0 * (p0 / cap).powf(1.0 / g)).max(lo);
    if through_peak {
        v_from = v_from.max(v0);
    }
    if !(g > 1.0 && v_from > 0.0 && hi > v_from && p0 > 0.0) {
        return None;
    }
    let xs: Vec<f64> = (0..=200)
        .map(|k| v_from + (hi - v_from) * k as f64 / 200.0)
        .collect();
    let ys = xs.iter().map(|x| p0 * (v0 / x).powf(g)).collect();
    Some((xs, ys, g))
}

/// Points per solver step in the compressor's figures: each step's cubic Hermite interpolant
/// ([`freepiston::refine`]) sampled seven times inside it (the first shot's steps are up to
/// ~1 ms long, and its pressure rise after the spark was drawn in straight segments).
const POINTS_PER_STEP: usize = 8;

/// The columns of a shot's record `o` of `run` with `per_step` points per step
/// ([`freepiston::refine`]), from a network of the run's model built with its first shot's
/// reservoir ([`freepiston::fpc::FpcModel::initial_reservoir`]: it evaluates any shot's
/// states); `None` if that network cannot be built, for the caller to draw the steps alone.
pub fn refined_columns(run: &FpcRun, o: &RunOutput, per_step: usize) -> Option<Columns> {
    let net = run.model.network(run.model.initial_reservoir()).ok()?;
    Some(columns(&net, &refined(&net, o, per_step)))
}

/// Write every plot of the run into `files`' folder, drawn through the first shot's `steps`
/// and, with `refine` (its record), [`POINTS_PER_STEP`] points per step; a figure that cannot
/// be written is left to `files` to tell, and the others are still written.
pub fn write_all(run: &FpcRun, steps: &Columns, refine: Option<&RunOutput>, files: &mut Outputs) {
    let fine = refine.and_then(|o| refined_columns(run, o, POINTS_PER_STEP));
    let c = fine.as_ref().unwrap_or(steps);
    // of a repeated run the traces are its first shot's: the titles say so (the first shot of
    // riofrio-barth-experiment-run compresses into an atmospheric reservoir, the last into
    // 1.1 MPa)
    let name = &run.model.scenario.name;
    let trace = &if run.shots.len() > 1 {
        format!("{}, shot 1 of {}", run.model.scenario.name, run.shots.len())
    } else {
        run.model.scenario.name.clone()
    };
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
    files.figure(
        "pressures",
        &Figure::new(format!("{trace}: chamber pressures")).with_panel(p),
    );

    for n in ["combustion", "compressor"] {
        if !chambers.contains(&n) {
            continue;
        }
        let v = col(c, &format!("chamber.{n}.volume"), 1e6);
        let pr = col(c, &format!("chamber.{n}.pressure"), 1e-3);
        let mut panel = Panel::new("", "volume [mL]", "pressure [kPa]")
            .with_series(Series::new("simulated", v.clone(), pr.clone()))
            .with_hline(p_atm * 1e-3, "atmosphere");
        if let Some((xs, ys, g)) = adiabat_reference(
            &v,
            &pr,
            c.get(&format!("chamber.{n}.gamma")),
            n == "combustion",
        ) {
            // γ is the gas's own c_p/c_v where the line starts (not `analyze fpc`'s γ_e, the
            // constant exponent that gives the real gas's expansion work from P_e0 to P_atm)
            let at = if n == "combustion" {
                "the peak"
            } else {
                "the start"
            };
            panel = panel.with_series(Series::dashed(
                format!("isentrope, γ = {g:.3} (the gas's cp/cv at {at})"),
                xs,
                ys,
            ));
        }
        files.figure(
            &format!("pv_{n}"),
            &Figure::new(format!("{trace}: P-V diagram, {n} side")).with_panel(panel),
        );
    }

    let fig = Figure::new(format!("{trace}: piston motion"))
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
    files.figure("piston", &fig);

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
                    .with_integer_x()
                    .with_series(Series::points("simulated", n.clone(), pc))
                    .with_hline(
                        reservoir_limit(run) * 1e-3,
                        "dead-volume limit (isentropic compression into V_dead)",
                    ),
            )
            .with_panel(
                Panel::new("", "shot", "η_total [%]")
                    .with_integer_x()
                    .with_series(Series::points(
                        "",
                        n,
                        run.shots
                            .iter()
                            .map(|s: &ShotMetrics| s.eta_total.map_or(f64::NAN, |e| e * 100.0))
                            .collect(),
                    )),
            );
        files.figure("reservoir", &fig);
    } else if chambers.contains(&"reservoir") {
        let fig = Figure::new(format!("{name}: reservoir pressure")).with_panel(
            Panel::new("", "time [ms]", "pressure [kPa]").with_series(Series::new(
                "",
                t,
                col(c, "chamber.reservoir.pressure", 1e-3),
            )),
        );
        files.figure("reservoir", &fig);
    } else if c.get("state.flow.delivery.mass").is_some() {
        // A held reservoir: show the air delivered into it (none without a compressor or a
        // delivery valve: no plot then).
        let fig = Figure::new(format!("{name}: air delivered to the reservoir")).with_panel(
            Panel::new("", "time [ms]", "delivered mass [mg]").with_series(Series::new(
                "",
                t,
                col(c, "state.flow.delivery.mass", 1e6),
            )),
        );
        files.figure("reservoir", &fig);
    }
}

#[cfg(test)]
mod tests {
    use super::adiabat_reference;

    /// The compressor's reference passes through the initial state and stops at 1.5 times the
    /// simulated peak (a delivery valve holding 650 kPa must not let it climb to 35 MPa); the
    /// combustion side's passes through the peak-pressure state, not an unburned start, and
    /// only towards larger volumes.
    #[test]
    fn the_reference_adiabat_follows_the_right_state_and_stays_near_the_data() {
        let g = 1.4;
        // compressor: adiabatic from (28 mL, 100 kPa) up to a delivery valve at 650 kPa
        let v: Vec<f64> = (0..=100).map(|k| 28.0 - 0.275 * k as f64).collect();
        let p: Vec<f64> = v
            .iter()
            .map(|x| (100.0 * (28.0 / x).powf(g)).min(650.0))
            .collect();
        let gam = vec![g; v.len()];
        let (xs, ys, gr) = adiabat_reference(&v, &p, Some(&gam), false).unwrap();
        assert_eq!(gr, g);
        let peak = ys.iter().copied().fold(0.0, f64::max);
        // equal to the cap at the first point, to rounding
        assert!((peak / (1.5 * 650.0) - 1.0).abs() < 1e-12, "{peak}");
        let last = xs.len() - 1;
        assert!((xs[last] - 28.0).abs() < 1e-12 && (ys[last] - 100.0).abs() < 1e-9);
        // combustion: unburned at 200 kPa, burned to 2 MPa at 6.5 mL, then adiabatic expansion
        let mut v = vec![6.4, 6.45];
        let mut p = vec![200.0, 1000.0];
        for k in 0..=100 {
            let x = 6.5 + 0.3 * k as f64;
            v.push(x);
            p.push(2000.0 * (6.5 / x).powf(1.25));
        }
        let gam = vec![1.25; v.len()];
        let (xs, ys, _) = adiabat_reference(&v, &p, Some(&gam), true).unwrap();
        assert!((xs[0] - 6.5).abs() < 1e-12 && (ys[0] - 2000.0).abs() < 1e-9);
        let i = p.len() - 1;
        assert!((ys[ys.len() - 1] / p[i] - 1.0).abs() < 1e-12);
        // no γ, or a single volume: no reference
        assert!(adiabat_reference(&v, &p, None, true).is_none());
        assert!(adiabat_reference(&[5.0], &[100.0], Some(&[1.4]), false).is_none());
    }
}
