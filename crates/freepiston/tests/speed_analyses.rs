//! The speed studies of Tian et al. (2009): operating range (Figs 7–8), reed valve (Fig. 11)
//! and the crank-driven speed map (Fig. 12). Each test checks a physical outcome.

use freepiston::crank_driven::{crank_network, simulate_crank, CrankDrive, CrankError};
use freepiston::hcci::HcciModel;
use freepiston::motored::MotoredEngine;
use freepiston::operating_range::{
    integral_needed_ratio, operating_range, viable_windows, FreshCharge,
};
use freepiston::scenario::HcciScenario;
use freepiston::{Scenario, SimError};

fn tian2009() -> HcciScenario {
    let text = freepiston::scenario::presets::find("tian2009")
        .unwrap()
        .toml;
    match Scenario::from_toml(text).unwrap() {
        Scenario::Hcci(s) => *s,
        _ => unreachable!(),
    }
}

/// A leaky 7 mm engine (4 µm dry gap, compression ratio 40 over the stroke, 36.1 trapped —
/// the trapped ratio of the tian2009 limit cycle is 41.4): at 1 000 rpm 65 % of the charge leaks
/// away before TDC, at 100 000 rpm 6 %. (The 7 µm gap of docs/speed-analyses.md leaks 87 %
/// and 20 % and ignites nowhere.)
fn leaky_engine() -> MotoredEngine {
    MotoredEngine {
        bore: 7e-3,
        stroke: 7e-3,
        compression_ratio: 40.0,
        speed: 1.0,
        gap_tdc: 4e-6,
        gap_bdc: 4e-6,
        land_length: 4e-3,
        oil_sealing: 0.0,
        wall_temperature: 450.0,
        heat_transfer: true,
        ambient_pressure: 101_325.0,
        ambient_temperature: 298.15,
        cycles: 3,
    }
}

fn rpm(n: f64) -> f64 {
    n / 60.0
}

/// Over 1 000–100 000 rpm: the fuel retention lies in (0, 1] and rises with speed (less time
/// to leak), the needed ratio rises with speed (less time for the chemistry), the actual
/// ratio rises with speed, and the engine ignites in a window that the chemistry closes at the
/// top. (With the ignition integral fitted to n-dodecane kinetics the needed ratio falls so
/// fast at low speed — 9 at 1 000 rpm — that leakage does not close the window's low end: a
/// leakier engine loses it from the top, and the 7 µm gap ignites nowhere;
/// docs/speed-analyses.md.)
#[test]
fn operating_range_of_a_leaky_engine_is_closed_by_the_chemistry_at_high_speed() {
    let s = tian2009();
    let c = s.combustion.ignition.coefficients();
    let charge = FreshCharge::new("NC12H26", s.carburettor.equivalence_ratio).unwrap();
    let speeds: Vec<f64> = (0..12).map(|i| rpm(1000.0 + 9000.0 * i as f64)).collect();
    let pts = operating_range(&leaky_engine(), &speeds, |f, _, _| {
        Ok(integral_needed_ratio(&c, &charge, f, 101_325.0, 298.15))
    })
    .unwrap();
    for w in pts.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        // retention is a smooth integral of the gap flow; it must rise strictly
        assert!(a.fuel_retention > 0.0 && b.fuel_retention <= 1.0);
        // the motored runs integrate at rtol 1e-8: their energy balance closes far below 1e-6
        assert!(a.energy_residual < 1e-6, "{a:?}");
        assert!(b.fuel_retention > a.fuel_retention, "{a:?} {b:?}");
        // the needed ratio comes from a bisection to 1e-4 relative: strict rise
        assert!(
            b.compression_ratio_needed.unwrap() > a.compression_ratio_needed.unwrap(),
            "{a:?} {b:?}"
        );
        // the actual ratio is read from the peak pressure sampled at the integration steps and
        // jitters by up to ~3 % from speed to speed at this ratio (measured: 25.6 → 24.8 between
        // 55 000 and 64 000 rpm); it may not fall by more than 4 %
        assert!(
            b.compression_ratio_actual > 0.96 * a.compression_ratio_actual,
            "{a:?} {b:?}"
        );
    }
    let (first, last) = (&pts[0], &pts[pts.len() - 1]);
    // over the whole range the rise is large against that jitter (10.3 to 31.5)
    assert!(last.compression_ratio_actual > first.compression_ratio_actual + 5.0);
    assert!(last.compression_ratio_actual < last.compression_ratio_geometric);
    // slow: plenty of time for the chemistry; fast: too little (needed 57 against 31)
    assert!(first.ignites && !last.ignites, "{first:?} {last:?}");
    let windows = viable_windows(&pts);
    assert!(!windows.is_empty(), "{pts:?}");
    for w in &windows {
        assert!(w.high_bounded, "{w:?}");
        assert!(w.high < speeds[speeds.len() - 1]);
        assert!(w.high > w.low);
    }
}

/// Bad input is an error naming the parameter, not a panic.
#[test]
fn operating_range_rejects_bad_input() {
    let none = |_: f64, _: f64, _: f64| Ok(None);
    let mut e = leaky_engine();
    e.bore = -7e-3;
    match operating_range(&e, &[100.0, 200.0], none) {
        Err(SimError::Parameter(p)) => assert_eq!(p.parameter, "bore"),
        other => panic!("{other:?}"),
    }
    match operating_range(&leaky_engine(), &[300.0, 200.0], none) {
        Err(SimError::Parameter(p)) => {
            assert_eq!(p.parameter, "speed");
            assert!(p.allowed.contains("increase"), "{p}");
        }
        other => panic!("{other:?}"),
    }
}

/// A speed whose needed ratio fails is kept as a failed point, with its error, and the other
/// speeds keep their results (one failure used to lose every finished speed); the windows are
/// found from the speeds that worked. Only if every speed fails is the study an error.
#[test]
fn a_failing_speed_keeps_the_others() {
    let s = tian2009();
    let c = s.combustion.ignition.coefficients();
    let charge = FreshCharge::new("NC12H26", s.carburettor.equivalence_ratio).unwrap();
    let speeds = [rpm(5000.0), rpm(10_000.0), rpm(15_000.0)];
    let (c, charge) = (&c, &charge);
    let fails_at = |bad: f64| {
        move |f: f64, _: f64, _: f64| {
            if f == bad {
                Err(SimError::GasSetup("no ratio here".into()))
            } else {
                Ok(integral_needed_ratio(c, charge, f, 101_325.0, 298.15))
            }
        }
    };
    let pts = operating_range(&leaky_engine(), &speeds, fails_at(speeds[1])).unwrap();
    assert_eq!(pts.len(), 3);
    assert!(pts[1].failure.as_deref().unwrap().contains("no ratio here"));
    assert!(pts[1].compression_ratio_actual.is_nan() && !pts[1].ignites);
    assert_eq!(pts[1].speed, speeds[1]);
    for p in [&pts[0], &pts[2]] {
        assert!(p.failure.is_none(), "{p:?}");
        assert!(p.compression_ratio_actual > 1.0 && p.compression_ratio_needed.is_some());
    }
    // the same speeds without the failure: the kept points are the same
    let all = operating_range(&leaky_engine(), &speeds, fails_at(-1.0)).unwrap();
    assert_eq!(
        all[0].compression_ratio_actual,
        pts[0].compression_ratio_actual
    );
    assert_eq!(
        all[2].compression_ratio_needed,
        pts[2].compression_ratio_needed
    );
    // the failed point does not enter the windows: they are those of the other two speeds
    let two = [all[0].clone(), all[2].clone()];
    assert_eq!(viable_windows(&pts), viable_windows(&two));
    // every speed failing is the study's error
    match operating_range(&leaky_engine(), &speeds[..1], fails_at(speeds[0])) {
        Err(SimError::GasSetup(m)) => assert_eq!(m, "no ratio here"),
        other => panic!("{other:?}"),
    }
}

/// The motored crank engine pumps less per cycle as the reed lags at high speed: the delivery
/// ratio falls from ~0.8 at 10 000 rpm, and delivery ratio × rpm (the paper's power-density
/// index) peaks inside 20 000–70 000 rpm and falls above. The reed never lifts past its
/// retainer, and reaches it at high speed.
#[test]
fn reed_delivery_falls_at_high_speed() {
    let s = tian2009();
    let run = |n: f64| {
        let mut d = CrankDrive::tian2009(rpm(n));
        d.fired = false;
        simulate_crank(&s, &d).unwrap()
    };
    let runs: Vec<_> = [10_000.0, 20_000.0, 40_000.0, 60_000.0, 80_000.0]
        .iter()
        .map(|&n| (n, run(n)))
        .collect();
    let dr: Vec<f64> = runs
        .iter()
        .map(|(_, r)| r.last().unwrap().delivery_ratio)
        .collect();
    for w in dr.windows(2) {
        assert!(w[1] < w[0], "{dr:?}");
    }
    assert!(dr[0] > 0.6 && dr[0] < 1.2, "{dr:?}");
    let index: Vec<f64> = runs.iter().zip(&dr).map(|((n, _), d)| n * d).collect();
    let (k, _) = index
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    assert!(k > 0 && k < index.len() - 1, "peak at an end: {index:?}");
    assert!(index[4] < index[k], "{index:?}");
    let max_lift = s.crankcase.reed.max_lift.si;
    for (_, r) in &runs {
        assert!(r.converged);
        // the retainer is an event: the lift may overshoot it by the event tolerance only
        assert!(
            r.peak_reed_lift <= max_lift * (1.0 + 1e-6),
            "{}",
            r.peak_reed_lift
        );
    }
    assert!((runs[4].1.peak_reed_lift - max_lift).abs() < 1e-6 * max_lift);
}

/// The fired crank engine at 15 000 and 22 000 rpm (the preset's free stroke; above ~30 000 rpm
/// the crank's longer dwell is not enough and it stops igniting): it ignites, does positive
/// work at 22 000 rpm, stays below the ideal Otto efficiency of its trapped ratio
/// (1 − r^(1−γ), γ = 1.3 a generous low value for the burned charge), and every cycle's energy
/// audit closes. The audit sums integrals the solver carries at rtol 1e-7 over a cycle of ~10³
/// steps; 1e-5 of the sum of the magnitudes is an order above what the runs show (≤ 1e-6) and
/// far below any missing term (a percent or more).
#[test]
fn speed_map_energy_balance_closes() {
    let s = tian2009();
    for n in [15_000.0, 22_000.0] {
        let r = simulate_crank(&s, &CrankDrive::tian2009(rpm(n))).unwrap();
        assert!(r.converged, "{n} rpm did not converge");
        for c in &r.cycles {
            assert!(
                c.audit.relative_residual < 1e-5,
                "{n} rpm cycle {}: {:?}",
                c.cycle,
                c.audit
            );
        }
        let c = r.last().unwrap();
        assert!(c.ignited);
        // the crank sets the frequency, so even the last cycle (no next TDC in the record)
        // has it, and its powers
        assert_eq!(c.frequency_hz, Some(rpm(n)));
        assert_eq!(c.indicated_power, Some(c.indicated_work * rpm(n)));
        let otto = 1.0 - c.compression_ratio_geometric.powf(-0.3);
        assert!(c.indicated_efficiency.unwrap() < otto, "{c:?}");
        if n == 22_000.0 {
            assert!(
                c.indicated_work > 0.0 && c.indicated_efficiency.unwrap() > 0.05,
                "{c:?}"
            );
        }
    }
}

/// The crank network keeps the free engine's parts but drives the piston and drops its stops;
/// a bottom dead centre beyond the travel is refused, naming the parameter.
#[test]
fn crank_network_drives_the_piston() {
    let s = tian2009();
    let m = HcciModel::new(&s).unwrap();
    let free = m.network().unwrap();
    let d = CrankDrive::tian2009(300.0);
    let net = crank_network(&m, &d).unwrap();
    assert_eq!(net.chambers.len(), free.chambers.len());
    assert_eq!(net.flows.len(), free.flows.len());
    assert!(net.bodies[0].motion.is_some());
    assert!(net.stops.iter().all(|st| st.body != 0));
    assert!((net.bodies[0].x0 - d.x_bdc).abs() < 1e-12);
    let mut bad = d.clone();
    bad.x_bdc = 10e-3;
    match simulate_crank(&s, &bad) {
        Err(CrankError::Drive(p)) => assert_eq!(p.parameter, "x_bdc"),
        other => panic!("{other:?}"),
    }
}
