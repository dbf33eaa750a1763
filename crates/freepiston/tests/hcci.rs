//! Checks of the miniature HCCI engine (Tian et al. 2009) and of its sub-models.

use std::sync::Arc;

use freepiston::evaluate::set_field;
use freepiston::hcci::{simulate, summarize, RunStatus};
use freepiston::network::*;
use freepiston::scenario::presets;
use freepiston::solver::{run, SolverOptions};
use freepiston::Scenario;
use freepiston_gas::{dry_air_mole_fractions, Medium, PerfectGas, SpeciesSet};

fn tian(edits: &[(&str, toml::Value)]) -> Box<freepiston::scenario::HcciScenario> {
    let mut text = presets::find("tian2009").unwrap().toml.to_string();
    for (p, v) in edits {
        text = set_field(&text, p, v.clone()).unwrap();
    }
    match Scenario::from_toml(&text).unwrap() {
        Scenario::Hcci(s) => s,
        _ => unreachable!(),
    }
}

/// The error message of the preset with `field` set to `value`, which it must refuse.
fn refused(field: &str, value: toml::Value) -> String {
    let text = presets::find("tian2009").unwrap().toml;
    let bad = set_field(text, field, value).unwrap();
    Scenario::from_toml(&bad).unwrap_err().to_string()
}

/// Right-hand-side evaluations per engine cycle of a run.
fn per_cycle(s: &freepiston::hcci::HcciSummary) -> f64 {
    s.rhs_evaluations as f64 / s.cycles as f64
}

/// `simulation.max_cycles` is a promise also to a run that converges within it: no cycle beyond
/// it is reported or counted (the preset converged with `max_cycles = 23` reported 24 cycles,
/// the last segment's extra one), and the cycles it does report are the full run's.
#[test]
fn a_converged_run_reports_no_cycle_beyond_its_limit() {
    let full = simulate(&tian(&[])).unwrap();
    let n = full.cycles.len();
    assert!(full.converged && n > 20, "{n} cycles");
    let cut = simulate(&tian(&[(
        "simulation.max_cycles",
        toml::Value::Integer(n as i64 - 1),
    )]))
    .unwrap();
    assert!(cut.converged, "{:?}", cut.status);
    assert_eq!(cut.status, RunStatus::Converged);
    assert_eq!(cut.cycles.len(), n - 1);
    // the same run up to there: the same cycles, to the bit
    for (a, b) in cut.cycles.iter().zip(&full.cycles) {
        assert_eq!(a.indicated_work, b.indicated_work, "cycle {}", a.cycle);
    }
    let sm = summarize(&cut, &cut.model.network().unwrap());
    assert_eq!(sm.cycles, n - 1);
    assert!(sm.frequency_hz.is_some());
}

/// The preset starts, settles into its limit cycle and runs at 300 Hz within 5 % (the issue's
/// calibration target). Every cycle's energy audit closes to 1e-6 (the integration runs at
/// rtol 1e-7 and the audit terms are state integrals, so this is a real check of the
/// bookkeeping), and mass is conserved to round-off.
#[test]
fn tian2009_converges_to_a_300_hz_limit_cycle_whose_audit_closes() {
    let s = tian(&[]);
    let r = simulate(&s).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert_eq!(r.status, RunStatus::Converged, "status {:?}", r.status);
    let net = r.model.network().unwrap();
    let sm = summarize(&r, &net);
    assert!(
        (sm.frequency_hz.unwrap() / 300.0 - 1.0).abs() < 0.05,
        "f = {} Hz",
        sm.frequency_hz.unwrap()
    );
    assert!(
        sm.cycle_energy_residual.unwrap() < 1e-6,
        "{}",
        sm.cycle_energy_residual.unwrap()
    );
    assert!(
        sm.energy_balance_residual < 1e-6,
        "{}",
        sm.energy_balance_residual
    );
    assert!(
        sm.mass_balance_residual < 1e-10,
        "{}",
        sm.mass_balance_residual
    );
    assert!(
        sm.head_impacts.is_empty() || *sm.head_impacts.last().unwrap() < sm.reported_cycle.unwrap()
    );
    // physically sensible ranges around the paper's design point
    assert!(
        sm.indicated_power.unwrap() > 5.0 && sm.indicated_power.unwrap() < 60.0,
        "{}",
        sm.indicated_power.unwrap()
    );
    assert!(
        sm.fuel_retention.unwrap() > 0.3 && sm.fuel_retention.unwrap() <= 1.0 + 1e-9,
        "{}",
        sm.fuel_retention.unwrap()
    );
    assert!(sm.delivery_ratio.unwrap() > 0.1 && sm.delivery_ratio.unwrap() < 2.0);
    // The fitted n-dodecane ignition integral needs a compression ratio of ~22–30 on a
    // sinusoidal compression and more on the free piston's sharper top dead centre, with leakage
    // and heat loss taking their share (docs/presets/tian2009.md): 20–60 is the sensible band.
    assert!(
        sm.compression_ratio_geometric.unwrap() > 20.0
            && sm.compression_ratio_geometric.unwrap() < 60.0,
        "{}",
        sm.compression_ratio_geometric.unwrap()
    );
    // The calibrated design lands near the paper's design point (24.4 % indicated, 30 W); the
    // band is wide because the paper omits most of the engine's dimensions (the preset's docs
    // list every choice), so this checks the physics is in the right regime, not a match.
    assert!(
        sm.indicated_efficiency.unwrap() > 0.15 && sm.indicated_efficiency.unwrap() < 0.35,
        "{}",
        sm.indicated_efficiency.unwrap()
    );
    // the piston turns round short of the head (no strike in the limit cycle)
    assert!(sm.x_tdc.unwrap() > 0.0, "{}", sm.x_tdc.unwrap());
    // frequency is emergent: far above the spring-mass value √(k/m)/2π = 95.5 Hz
    assert!(sm.frequency_hz.unwrap() > 2.5 * 95.5);
    // the work is counted: tsit5 evaluates the right-hand side 6 times per accepted step
    // (first-same-as-last) and as often per rejected one
    assert!(
        sm.rhs_evaluations >= 6 * (sm.steps + sm.rejected_steps),
        "{} RHS for {} + {} steps",
        sm.rhs_evaluations,
        sm.steps,
        sm.rejected_steps
    );
    // The run stops soon after it converges: after its first 20-period segment each segment
    // is only as long as the convergence streak still needs (plus a cycle whose frequency
    // waits for the next TDC and a period of margin), so at most three cycles follow the
    // streak's last one.
    let streak_end = r.converged_at.unwrap() + s.simulation.converged_cycles - 1;
    assert!(
        r.cycles.len() <= streak_end + 3,
        "{} cycles for a streak ending at cycle {streak_end}",
        r.cycles.len()
    );
    // The cycles were analysed segment by segment, each once; a fresh analysis of the whole
    // record gives the same metrics, bit for bit.
    let (fresh, status) = freepiston::hcci::analyse(&r.model, &net, &r.output);
    assert!(status.is_none());
    assert_eq!(fresh.len(), r.cycles.len());
    for (a, b) in fresh.iter().zip(&r.cycles) {
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "cycle {}", a.cycle);
    }
}

/// The port relaxation (`simulation.port_relaxation_time`, network/relaxation.rs) replaces the
/// microsecond pressure equalisation of the open ports by a relaxation over `τ`; it must
/// converge to the plain laws as `τ → 0` and save work. Measured against the plain laws
/// (relative change of the indicated power, the largest of the metrics'): 1.0e-4 at 2.5 µs,
/// 1.7e-4 at 5 µs (the default), 3.1e-4 at 10 µs, 6.7e-4 at 20 µs, with 32 to 37 % fewer
/// right-hand-side evaluations. (Below ~1e-4 the change drowns in the scatter of the reported
/// cycle itself, which moves by about that much with where a run, converged to 1e-3, stops, so
/// the test does not ask for more than that it shrinks from 10 µs.) The default must stay within
/// 1e-3 of the plain laws on every metric (6× the largest change measured, and a tenth of the
/// 1 % the π_l regularisation is held to below), the changes in power at 2.5 and at 5 µs must
/// both be smaller than at 10 µs, and the default must save at least a quarter of the
/// evaluations.
#[test]
fn relaxing_the_port_flows_converges_to_the_plain_laws_and_saves_work() {
    let run = |tau: f64| {
        let r = simulate(&tian(&[(
            "simulation.port_relaxation_time",
            toml::Value::Float(tau),
        )]))
        .unwrap();
        let net = r.model.network().unwrap();
        summarize(&r, &net)
    };
    let plain = run(0.0);
    let [quarter, half, full] = [2.5e-6, 5e-6, 1e-5].map(run);
    assert_eq!(half.status, "converged");
    let metrics = |s: &freepiston::hcci::HcciSummary| {
        [
            ("frequency", s.frequency_hz.unwrap()),
            ("indicated power", s.indicated_power.unwrap()),
            ("indicated efficiency", s.indicated_efficiency.unwrap()),
            ("delivery ratio", s.delivery_ratio.unwrap()),
            ("fuel retention", s.fuel_retention.unwrap()),
            ("overall efficiency", s.overall_efficiency.tian.unwrap()),
        ]
    };
    for ((name, x), (_, y)) in metrics(&plain).into_iter().zip(metrics(&half)) {
        assert!(
            (y / x - 1.0).abs() < 1e-3,
            "{name}: {x} plain vs {y} relaxed"
        );
    }
    let dev = |s: &freepiston::hcci::HcciSummary| {
        (s.indicated_power.unwrap() / plain.indicated_power.unwrap() - 1.0).abs()
    };
    assert!(
        dev(&quarter) < dev(&full) && dev(&half) < dev(&full),
        "not converging: {:.2e}, {:.2e}, {:.2e} at 2.5, 5, 10 us",
        dev(&quarter),
        dev(&half),
        dev(&full)
    );
    assert!(
        half.cycle_energy_residual.unwrap() < 1e-6,
        "{}",
        half.cycle_energy_residual.unwrap()
    );
    assert!(
        per_cycle(&half) < 0.75 * per_cycle(&plain),
        "{} relaxed vs {} plain RHS per cycle",
        per_cycle(&half),
        per_cycle(&plain)
    );
    // and the setting is checked, by name, with its range
    let e = refused(
        "simulation.port_relaxation_time",
        toml::Value::String("1 ms".into()),
    );
    assert!(
        e.contains("simulation.port_relaxation_time") && e.contains("50 us"),
        "{e}"
    );
}

/// The time series' `energy.balance_residual` closes over the recorded span. The record of an
/// HCCI run starts late (the run keeps only its last cycles) while the audit's accumulators
/// count from the run's start, so the balance must be taken from the first recorded state's
/// stored energy *and* accumulated input (it used to read a constant −0.098 J, about one
/// cycle's indicated work). Bound: 1e-6 of one cycle's fuel energy at every row (each cycle's
/// audit closes to ~1e-8 of its terms; measured below 1e-9 J here).
#[test]
fn the_time_series_energy_balance_closes_over_the_recorded_cycles() {
    let r = simulate(&tian(&[])).unwrap();
    let net = r.model.network().unwrap();
    // the last five cycles, as `simulate` writes them to timeseries.csv
    let t_from = r.cycles[r.cycles.len() - 5].t_start;
    let mut tail = r.output.clone();
    let first = tail.times.iter().position(|&t| t >= t_from).unwrap();
    tail.times.drain(..first);
    tail.states.drain(..first);
    tail.modes.drain(..first);
    let cols = freepiston::timeseries::columns(&net, &tail);
    let res = cols.get("energy.balance_residual").expect("column");
    let fuel = r.cycles.last().unwrap().audit.fuel_energy;
    let worst = res.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        worst < 1e-6 * fuel,
        "worst residual {worst:.3e} J, fuel energy {fuel:.3e} J"
    );
}

/// Charging efficiency counts the fresh charge delivered in the cycle and trapped, so it never
/// exceeds the delivery ratio (Heywood §7.2: CE = DR × TE for a pure charge). Without a spring
/// the engine misfires and stalls with its unburned charge in the cylinder; that carry-over used
/// to be reported as a charging efficiency of 1.08 beside a delivery ratio of 0.
#[test]
fn charging_efficiency_never_exceeds_the_delivery_ratio() {
    let stalled = simulate(&tian(&[(
        "spring.stiffness",
        toml::Value::String("0 N/m".into()),
    )]))
    .unwrap();
    assert_eq!(stalled.status, RunStatus::Stalled, "{:?}", stalled.status);
    let preset = simulate(&tian(&[])).unwrap();
    for c in stalled.cycles.iter().chain(&preset.cycles) {
        assert!(
            c.charging_efficiency <= c.delivery_ratio * (1.0 + 1e-12),
            "cycle {}: charging {} > delivery {}",
            c.cycle,
            c.charging_efficiency,
            c.delivery_ratio
        );
    }
    assert!(!stalled.cycles.is_empty());
}

/// The loosest tolerance an HCCI scenario accepts (`RTOL_RANGE`, 1e-6) still converges the
/// preset's limit cycle and closes every cycle's energy audit to 1e-6 (measured: 21 cycles,
/// worst audit 2.9e-7; docs/performance.md, "The tolerance"), with the converged figures within
/// 1e-3 of the default's (measured: 3e-4 at most, the overall efficiency). Looser ones, which
/// no longer converge (1e-5: 70 cycles, then a negative fuel mass), are refused by name.
#[test]
fn the_loosest_accepted_tolerance_still_converges_and_closes_the_audit() {
    let (lo, hi) = freepiston::scenario::hcci::RTOL_RANGE;
    assert_eq!((lo, hi), (1e-12, 1e-6));
    let loose = simulate(&tian(&[("simulation.rtol", toml::Value::Float(hi))])).unwrap();
    let base = simulate(&tian(&[])).unwrap();
    assert_eq!(loose.status, RunStatus::Converged, "{:?}", loose.status);
    for c in &loose.cycles {
        assert!(
            c.audit.relative_residual < 1e-6,
            "cycle {}: audit {:.2e}",
            c.cycle,
            c.audit.relative_residual
        );
    }
    let (nl, nb) = (
        loose.model.network().unwrap(),
        base.model.network().unwrap(),
    );
    let (a, b) = (&summarize(&loose, &nl), &summarize(&base, &nb));
    for (name, x, y) in [
        (
            "frequency",
            a.frequency_hz.unwrap(),
            b.frequency_hz.unwrap(),
        ),
        (
            "indicated power",
            a.indicated_power.unwrap(),
            b.indicated_power.unwrap(),
        ),
        (
            "indicated efficiency",
            a.indicated_efficiency.unwrap(),
            b.indicated_efficiency.unwrap(),
        ),
        (
            "delivery ratio",
            a.delivery_ratio.unwrap(),
            b.delivery_ratio.unwrap(),
        ),
        (
            "fuel retention",
            a.fuel_retention.unwrap(),
            b.fuel_retention.unwrap(),
        ),
    ] {
        assert!(
            (x / y - 1.0).abs() < 1e-3,
            "{name}: {x} at rtol 1e-6, {y} at 1e-7"
        );
    }
    let e = refused("simulation.rtol", toml::Value::Float(1e-5));
    assert!(
        e.contains("simulation.rtol")
            && e.contains("0.00001")
            && e.contains("[1e-12, 1e-6]")
            && !e.contains("  "),
        "{e}"
    );
}

/// At every recorded state of a converged cycle where both ports are on their linear branch,
/// the flows the network uses satisfy the relaxation law `d(Δp)/dt = −(Δp − ṁ/G)/τ` for each
/// port. The rate of `Δp` is taken independently of the network's own formula: by central
/// differences of the chambers' pressures along the derivative, `p(y ± h ẏ)`, h = 0.1 µs
/// (the pressures' round-off, ~2e-11 Pa, then adds ~2e-4 Pa/s; at 1 ns it would add 2e-2 Pa/s).
/// Measured: the law holds to 1.1e-6 of the terms' scale at the 43 relaxed states of the
/// preset's last cycle (6.5e-7 at 106 states with a perfect gas); the bound is 1e-5, which a
/// missing term of the pressure rate exceeds by orders of magnitude (without the short-circuited
/// share the transfer port is off by 30 %; with the species' gas constants in a perfect gas, by
/// 1e-3).
#[test]
fn relaxed_port_flows_follow_the_relaxation_law() {
    // the NASA-7 mixture of the preset, and a calorically perfect gas (one gas constant for
    // every species), whose pressure rate the relaxation must take from the medium, not from
    // the species
    for gas in ["nasa7", "perfect"] {
        check_relaxation_law(
            &tian(&[("cylinder.gas", toml::Value::String(gas.into()))]),
            gas,
        );
    }
}

fn check_relaxation_law(s: &freepiston::scenario::HcciScenario, gas: &str) {
    let tau = s.simulation.port_relaxation_time.si;
    let r = simulate(s).unwrap();
    let net = r.model.network().unwrap();
    let last = r.cycles.last().unwrap();
    let o = &r.output;
    let find = |name: &str| net.flows.iter().position(|f| f.name == name).unwrap();
    let ports = [find("transfer"), find("exhaust")];
    let nc = net.chambers.len();
    let node = |n: Node| match n {
        Node::Chamber(i) => i,
        Node::Boundary(j) => nc + j,
    };
    let mut dy = vec![0.0; o.states[0].len()];
    let mut checked = 0;
    for i in (0..o.times.len()).filter(|&i| o.times[i] >= last.t_start) {
        let (t, y) = (o.times[i], &o.states[i]);
        assert!(net.rhs(t, y, &o.modes[i], &mut dy).is_none());
        let e = net.last_eval();
        let kin = Kinematics { x: &e.x, v: &e.v };
        let g: Vec<Option<f64>> = ports
            .iter()
            .map(|&f| {
                let fc = &net.flows[f];
                fc.element
                    .linear_conductance(&e.ports[node(fc.a)], &e.ports[node(fc.b)], &kin)
            })
            .collect();
        if g.iter().any(Option::is_none) {
            continue;
        }
        let h = 1e-7;
        let pressure_at = |n: Node, sign: f64| match n {
            Node::Boundary(j) => net.boundaries[j].state.pressure,
            Node::Chamber(c) => {
                let yh: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + sign * h * b).collect();
                let mut ce = ChamberEval::default();
                net.chamber_state(c, t, &yh, &mut ce).unwrap();
                ce.pressure
            }
        };
        for (k, &f) in ports.iter().enumerate() {
            let fc = &net.flows[f];
            let dp = e.ports[node(fc.a)].p - e.ports[node(fc.b)].p;
            let rate = ((pressure_at(fc.a, 1.0) - pressure_at(fc.b, 1.0))
                - (pressure_at(fc.a, -1.0) - pressure_at(fc.b, -1.0)))
                / (2.0 * h);
            let pull = -(dp - e.mass_flow[f] / g[k].unwrap()) / tau;
            let scale = rate.abs() + pull.abs() + 1e-3 * dp.abs() / tau + 1.0;
            assert!(
                (rate - pull).abs() <= 1e-5 * scale,
                "{gas}: {} at t = {t}: dΔp/dt = {rate:.6e} Pa/s, the law asks {pull:.6e}",
                fc.name
            );
        }
        checked += 1;
    }
    // (the dwell of a converged cycle has several dozen recorded states)
    assert!(
        checked >= 10,
        "{gas}: only {checked} states with both ports relaxed"
    );
}

/// The nozzle laws' linear branch is a regularisation near `Δp → 0` (models.md §7): moving its
/// start from the default `π_l = 0.999` to the faster 0.995 (the other end of the ISO 6358
/// practice) must leave the limit cycle nearly unchanged. Measured on the plain laws (the port
/// relaxation off, so that the branch's width sets the ports' stiffness): −0.45 % indicated
/// power, +0.06 % frequency, −0.6 % delivery ratio, +0.4 % overall efficiency, 25 % fewer
/// right-hand-side evaluations (and narrowing it to 0.9999 moves every metric by about 0.1 % at
/// most). The bound of 1 % on each is twice the largest measured change: a wider change would
/// mean the equalising flows depend on the regularisation, not on the physics.
#[test]
fn widening_the_linear_branch_leaves_the_limit_cycle_and_saves_work() {
    let plain = ("simulation.port_relaxation_time", toml::Value::Float(0.0));
    let base = simulate(&tian(std::slice::from_ref(&plain))).unwrap();
    let wide = simulate(&tian(&[
        plain,
        (
            "simulation.laminar_pressure_ratio",
            toml::Value::Float(0.995),
        ),
    ]))
    .unwrap();
    let (nb, nw) = (base.model.network().unwrap(), wide.model.network().unwrap());
    let (b, w) = (summarize(&base, &nb), summarize(&wide, &nw));
    assert_eq!(w.status, "converged");
    for (name, x, y) in [
        (
            "frequency",
            b.frequency_hz.unwrap(),
            w.frequency_hz.unwrap(),
        ),
        (
            "indicated power",
            b.indicated_power.unwrap(),
            w.indicated_power.unwrap(),
        ),
        (
            "delivery ratio",
            b.delivery_ratio.unwrap(),
            w.delivery_ratio.unwrap(),
        ),
        (
            "fuel retention",
            b.fuel_retention.unwrap(),
            w.fuel_retention.unwrap(),
        ),
        (
            "overall efficiency",
            b.overall_efficiency.tian.unwrap(),
            w.overall_efficiency.tian.unwrap(),
        ),
    ] {
        assert!((y / x - 1.0).abs() < 0.01, "{name}: {x} vs {y}");
    }
    assert!(
        w.cycle_energy_residual.unwrap() < 1e-6,
        "{}",
        w.cycle_energy_residual.unwrap()
    );
    assert!(
        per_cycle(&w) < 0.9 * per_cycle(&b),
        "{} vs {} RHS per cycle",
        per_cycle(&w),
        per_cycle(&b)
    );
    // and the setting is checked
    let e = refused("simulation.laminar_pressure_ratio", toml::Value::Float(0.9));
    assert!(
        e.contains("simulation.laminar_pressure_ratio")
            && e.contains("= 0.9:")
            && e.contains("[0.99, 0.9999]"),
        "{e}"
    );
}

/// An ignition threshold that is never reached: the engine misfires and stops; the run says
/// so, with the cycle, instead of failing.
#[test]
fn a_charge_that_never_ignites_is_reported_not_a_crash() {
    let s = tian(&[("combustion.ignition.threshold", toml::Value::Float(1e6))]);
    let r = simulate(&s).unwrap();
    assert!(r.failure.is_none());
    assert!(
        matches!(r.status, RunStatus::Misfire | RunStatus::Stalled),
        "{:?}",
        r.status
    );
    assert!(r.status_cycle.is_some());
}

/// An unignited charge stays trapped: the piston keeps oscillating on its gas spring short of
/// the ports (0.2 mm about 1.6 mm from the head; it still turns twice a period) but never
/// completes another cycle. That engine has stopped: the run says "stalled" at cycle 1 about
/// 20 nominal periods later, instead of integrating the oscillation to its end time (1 s).
#[test]
fn a_piston_oscillating_short_of_the_ports_is_a_stalled_engine() {
    let s = tian(&[("combustion.ignition.threshold", toml::Value::Float(1e6))]);
    let r = simulate(&s).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert_eq!(r.status, RunStatus::Stalled);
    assert_eq!(r.status_cycle, Some(1));
    assert!(r.cycles.is_empty());
    let o = &r.output;
    let t_last = *o.times.last().unwrap();
    let period = 1.0 / s.simulation.nominal_frequency.si;
    // still turning at the end, so a rule that waits for the turns to stop would not end it
    let late_turns = o
        .events
        .iter()
        .filter(|e| e.element == "turn" && e.time > t_last - 20.0 * period)
        .count();
    assert!(
        late_turns >= 10,
        "{late_turns} turns in the last 20 periods"
    );
    // stopped after 20 periods without a cycle plus at most one 20-period segment
    assert!(t_last <= 41.0 * period + 1e-9, "ran to {t_last} s");
}

/// What a run did not measure is absent from the metrics sweeps and optimisers read (and
/// `null` in `summary.json`), never a zero: an engine that stops in its first cycle has no
/// frequency, power or audit; the one that runs has them, and no misfire.
#[test]
fn a_stalled_engine_reports_no_metrics_it_did_not_measure() {
    let stalled = tian(&[("combustion.ignition.threshold", toml::Value::Float(1e6))]);
    let e = freepiston::evaluate::evaluate(&Scenario::Hcci(stalled)).unwrap();
    assert!(
        e.failure.as_deref().unwrap_or("").contains("stalled"),
        "{e:?}"
    );
    for k in [
        "frequency_hz",
        "indicated_power",
        "indicated_efficiency",
        "air_power.tian",
        "overall_efficiency.riofrio_eq5",
        "peak_pressure",
        "energy_audit.residual",
        "cycle_energy_residual",
        "reported_cycle",
    ] {
        assert!(!e.metrics.contains_key(k), "{k} = {:?}", e.metrics.get(k));
        assert!(e.unmeasured.contains(k), "{k} not listed as unmeasured");
    }
    // what it did give: the status and the whole run's balances
    assert_eq!(e.metrics["converged"], 0.0);
    assert_eq!(e.metrics["status_cycle"], 1.0);
    assert!(e.metrics["mass_balance_residual"] < 1e-9);
    assert!(!e.unmeasured.contains("failure"));

    let ok = freepiston::evaluate::evaluate(&Scenario::Hcci(tian(&[]))).unwrap();
    assert!(ok.failure.is_none());
    assert!((285.0..315.0).contains(&ok.metrics["frequency_hz"]));
    assert!(ok.metrics.contains_key("energy_audit.residual"));
    assert!(ok.unmeasured.contains("first_misfire"));
    assert!(!ok.unmeasured.contains("frequency_hz"));
}

/// A cycle that delivered no fresh charge (a 4 g piston turns at 5.4 mm, short of the transfer
/// port at 5.9 mm) has no trapping efficiency (0/0): `None`, `null` in the summary, not a 0
/// that reads as "everything delivered was lost"; its charging efficiency is a true 0.
#[test]
fn a_cycle_that_delivers_nothing_has_no_trapping_efficiency() {
    let s = tian(&[("piston.mass", toml::Value::String("4 g".into()))]);
    let r = simulate(&s).unwrap();
    let c = r.cycles.first().expect("one cycle");
    assert_eq!(c.delivery_ratio, 0.0, "{c:?}");
    assert_eq!(c.trapping_efficiency, None);
    assert_eq!(c.charging_efficiency, 0.0);
    // nor did it ignite, and the run stalls before its next TDC: no frequency, so no powers
    // and no ignition timing, each `None` rather than a 0 that reads as a measurement
    assert!(!c.ignited);
    assert_eq!(c.frequency_hz, None);
    assert_eq!(c.indicated_power, None);
    assert_eq!((c.air_power_tian, c.air_power_eq5), (None, None));
    assert_eq!(c.ignition_minus_tdc, None);
    let net = r.model.network().unwrap();
    let v = summarize(&r, &net).to_json();
    assert!(
        v["trapping_efficiency"].is_null(),
        "{}",
        v["trapping_efficiency"]
    );
    // the preset's cycles deliver and trap: a fraction
    let r = simulate(&tian(&[])).unwrap();
    let te = r.cycles.last().unwrap().trapping_efficiency.unwrap();
    assert!(te > 0.0 && te <= 1.0, "{te}");
    // ... and every one of them but the last (the run stops at the end of a cycle, before its
    // next TDC) has a frequency and the powers made from it; ignition timing iff ignited
    let n = r.cycles.len();
    for (i, c) in r.cycles.iter().enumerate() {
        assert_eq!(c.ignition_minus_tdc.is_some(), c.ignited, "{c:?}");
        let Some(f) = c.frequency_hz else {
            assert_eq!(i + 1, n, "cycle {} has no frequency", c.cycle);
            assert_eq!(c.indicated_power, None);
            continue;
        };
        assert_eq!(c.indicated_power, Some(c.indicated_work * f));
        assert_eq!(c.air_power_tian, Some(c.energy_stored_tian * f));
    }
}

/// The reported cycle of a run that stopped before the next TDC has no frequency, hence no
/// powers (work times frequency); without inducted fuel it has no efficiencies: `null` in the
/// JSON, both entries of a pair, while its work and stroke stay.
#[test]
fn a_cycle_without_its_next_tdc_has_no_powers_in_the_summary() {
    let s = freepiston::hcci::HcciSummary {
        cycles: 2,
        reported_cycle: Some(2),
        frequency_hz: None,
        indicated_work: Some(0.1),
        stroke: Some(8e-3),
        fuel_per_cycle: Some(0.0),
        energy_audit: Some(Default::default()),
        ..Default::default()
    };
    let v = s.to_json();
    for k in [
        "frequency_hz",
        "indicated_power",
        "indicated_efficiency",
        "fuel_retention",
    ] {
        assert!(v[k].is_null(), "{k}: {}", v[k]);
    }
    for pair in ["air_power", "overall_efficiency"] {
        assert!(
            v[pair]["tian"].is_null() && v[pair]["riofrio_eq5"].is_null(),
            "{pair}"
        );
    }
    assert_eq!(v["indicated_work"], 0.1);
    assert_eq!(v["stroke"], 8e-3);
    assert!(v["energy_audit"]["residual"].is_number());
    // without a complete cycle the audit is unknown, yet keeps its keys (each null), so a
    // sweep's table has the same columns for every case
    let none = freepiston::hcci::HcciSummary::default().to_json();
    let audit = none["energy_audit"].as_object().expect("an object");
    // (the balance block keeps its keys too, each null)
    let null_leaves = |x: &serde_json::Value| {
        x.is_null()
            || x.as_object()
                .is_some_and(|o| o.values().all(|v| v.is_null()))
    };
    assert!(
        audit.contains_key("residual")
            && audit["balance"]
                .as_object()
                .is_some_and(|b| b.contains_key("enthalpy_in"))
            && audit.values().all(null_leaves),
        "{audit:?}"
    );
    assert!(none["reported_cycle"].is_null() && none["cycle_energy_residual"].is_null());
}

/// Geometry that cannot be built is refused with the field, value and range.
#[test]
fn impossible_engine_geometry_is_refused() {
    let text = presets::find("tian2009").unwrap().toml;
    let bad = set_field(
        text,
        "cylinder.exhaust_port.width",
        toml::Value::String("30 mm".into()),
    )
    .unwrap();
    let e = Scenario::from_toml(&bad).unwrap_err().to_string();
    assert!(
        e.contains("cylinder.exhaust_port.width") && e.contains("circumference"),
        "{e}"
    );
    let bad = set_field(
        text,
        "crankcase.volume_at_head",
        toml::Value::String("0.2 cm^3".into()),
    )
    .unwrap();
    let e = Scenario::from_toml(&bad).unwrap_err().to_string();
    assert!(
        e.contains("crankcase.volume_at_head") && e.contains("swept"),
        "{e}"
    );
    let bad = set_field(
        text,
        "piston.initial_position",
        toml::Value::String("12 mm".into()),
    )
    .unwrap();
    let e = Scenario::from_toml(&bad).unwrap_err().to_string();
    assert!(e.contains("piston.initial_position"), "{e}");
    // a bore ten times too large (cm for mm) is reported at the crankcase, whose volume it
    // outgrows first: the message names the bore and travel it computed the swept volume from
    // a wall no metal survives
    // a reed port longer than the reed is refused by its own field (it was named port_width)
    let e = refused(
        "crankcase.reed.port_length",
        toml::Value::String("9 mm".into()),
    );
    assert!(
        e.contains("`crankcase.reed.port_length` = 9 mm")
            && e.contains("at most the reed's length"),
        "{e}"
    );
    let e = refused(
        "piston.initial_velocity",
        toml::Value::String("1e6 m/s".into()),
    );
    assert!(
        e.contains("piston.initial_velocity") && e.contains("at most 100 m/s"),
        "{e}"
    );
    // values that ran into a non-physical state at t = 0, refused by name with the range
    let e = refused("cylinder.heat_transfer.b", toml::Value::Float(5.0));
    assert!(
        e.contains("cylinder.heat_transfer.b") && e.contains("between 0 and 1"),
        "{e}"
    );
    let e = refused("carburettor.lhv", toml::Value::String("1e12 J/kg".into()));
    assert!(
        e.contains("carburettor.lhv") && e.contains("at most 150 MJ/kg"),
        "{e}"
    );
    // a spring relaxed a kilometre from the head (a unit typo) ran for hours and gigabytes
    let e = refused("spring.free_position", toml::Value::String("1e6 mm".into()));
    assert!(
        e.contains("spring.free_position") && e.contains("= 1 km") && e.contains("within 1 m"),
        "{e}"
    );
    for t in ["5000 K", "7000 K"] {
        let e = refused("cylinder.wall_temperature", toml::Value::String(t.into()));
        assert!(
            e.contains("cylinder.wall_temperature") && e.contains("between 200 K and 1500 K"),
            "{e}"
        );
    }
    let e = refused("piston.bore", toml::Value::String("7 cm".into()));
    assert!(
        e.contains("crankcase.volume_at_head")
            && e.contains("with the bore 70 mm and the travel 9 mm")
            && e.contains("check the bore's and the travel's units"),
        "{e}"
    );
}

/// The reed's density is a plain number in kg/m³: one written in g/cm³ (7.85 for steel) would
/// make the reed a thousand times lighter and its first mode √1000 times faster; it is refused
/// with the conversion, while a composite's 1900 kg/m³ is accepted.
#[test]
fn a_reed_density_in_the_wrong_unit_is_refused() {
    let e = refused("crankcase.reed.density", toml::Value::Float(7.85));
    assert!(
        e.contains("crankcase.reed.density") && e.contains("7.85 g/cm^3 is 7850 kg/m^3"),
        "{e}"
    );
    let text = presets::find("tian2009").unwrap().toml;
    let ok = set_field(text, "crankcase.reed.density", toml::Value::Float(1900.0)).unwrap();
    assert!(Scenario::from_toml(&ok).is_ok());
}

fn air() -> (SpeciesSet, Vec<f64>) {
    let set = SpeciesSet::builtin()
        .subset(&["N2", "O2", "AR", "CO2"])
        .unwrap();
    let y = set
        .mass_fractions_from_moles(&dry_air_mole_fractions())
        .unwrap();
    (set, y)
}

fn frequency_of(net: &Network, t_end: f64) -> f64 {
    let out = run(
        net,
        &SolverOptions {
            t_end,
            rtol: 1e-11,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(out.failure.is_none());
    let tps: Vec<f64> = out
        .events
        .iter()
        .filter(|e| e.element == "tp")
        .map(|e| e.time)
        .collect();
    assert!(tps.len() >= 5);
    let half = (tps[tps.len() - 1] - tps[0]) / (tps.len() - 1) as f64;
    1.0 / (2.0 * half)
}

/// A piston between two sealed chambers of perfect gas, on a spring, oscillating with a small
/// amplitude, runs at the linearised frequency `√((k + γ p A² (1/V₁ + 1/V₂))/m)/2π` (adiabatic
/// gas springs). The amplitude is 1e-4 of the chamber length, so the nonlinear correction is
/// ~1e-8; the event times are resolved to ~1e-11, so 1e-4 is a safe bound (issue: 0.1 %).
#[test]
fn sealed_chambers_at_small_amplitude_give_the_linearised_gas_spring_frequency() {
    let (set, y) = air();
    let gas: Arc<dyn Medium> = Arc::new(PerfectGas::new(set.clone(), 1.4, 287.0).unwrap());
    let mut net = Network::new(set);
    let (m, k, a, v1, v2, p) = (5e-3, 1800.0, 38.5e-6, 0.2e-6, 0.6e-6, 2e5);
    let b = net.add_body(Body::new("piston", m, 1e-7, 0.0).unwrap());
    for (name, v, sign) in [("above", v1, 1.0), ("below", v2, -1.0)] {
        net.add_chamber(
            Chamber::new(
                name,
                gas.clone(),
                VolumeLaw {
                    v0: v,
                    terms: vec![(b, sign * a)],
                },
                GasState {
                    pressure: p,
                    temperature: 300.0,
                    mass_fractions: y.clone(),
                },
            )
            .unwrap(),
        );
    }
    net.add_force("spring", b, LinearSpring::new("spring", k, 0.0).unwrap());
    net.observers.push(Observer::TurningPoint {
        name: "tp".into(),
        body: b,
    });
    net.finalize().unwrap();
    let k_gas = 1.4 * p * a * a * (1.0 / v1 + 1.0 / v2);
    let f_lin = ((k + k_gas) / m).sqrt() / (2.0 * std::f64::consts::PI);
    let f = frequency_of(&net, 6.0 / f_lin);
    assert!(
        (f / f_lin - 1.0).abs() < 1e-4,
        "f = {f}, linearised {f_lin}"
    );
}

/// The reed's first-mode frequency, and the reed tip body's free vibration at it.
///
/// Two checks. The model's first natural frequency `beam.omega1()/2π` is compared with an
/// Euler–Bernoulli computation written out here, independently of the model's constant
/// (`β₁L = 1.8751`, the cantilever's first root of `cos βL cosh βL = −1`):
/// `f₁ = (1.8751² / (2π L²)) √(E I / (ρ A))`, `I = w t³/12`, `A = w t`, for the models.md §6
/// steel reed (L = 8 mm, w = 6 mm, t = 0.1 mm, E = 200 GPa, ρ = 7850 kg/m³): 1274.03 Hz.
/// Tolerance 1e-4: both sides round the same constant to five significant digits (1.8751 is
/// within 5e-5 of the exact 1.875104, i.e. 5.3e-5 relative in its square; the model's
/// (β₁L)² = 3.5160 within 5e-5, 1.4e-5 relative), so correct roundings agree within 7e-5
/// (measured: 3e-9).
///
/// Then the tip body (mass `m_eq`, spring `k_eq = 3EI/L³`) is simulated in free vibration and
/// its frequency measured from its turning points. The model sets `m_eq = k_eq/ω₁²`, so the
/// body oscillates at ω₁ by construction: this part checks the body–spring dynamics and the
/// turning-point events (to their resolution, 1e-6), not the beam theory; against the
/// independent f₁ it is held to the two tolerances together.
#[test]
fn reed_free_vibration_is_at_its_first_mode_frequency() {
    let (length, width, thickness, youngs, density): (f64, f64, f64, f64, f64) =
        (8e-3, 6e-3, 0.1e-3, 200e9, 7850.0);
    // Euler–Bernoulli, written out here
    let second_moment = width * thickness.powi(3) / 12.0;
    let area = width * thickness;
    let f_eb = 1.8751_f64.powi(2) / (2.0 * std::f64::consts::PI * length * length)
        * (youngs * second_moment / (density * area)).sqrt();
    let (set, _) = air();
    let beam = ReedBeam::new(length, width, thickness, youngs, density).unwrap();
    let f1 = beam.omega1() / (2.0 * std::f64::consts::PI);
    assert!(
        (f1 / f_eb - 1.0).abs() < 1e-4,
        "model {f1} Hz, Euler–Bernoulli {f_eb} Hz"
    );
    assert!((f_eb - 1274.03).abs() < 0.01, "{f_eb}");
    let mut net = Network::new(set);
    let b = net.add_body(Body::new("reed", beam.equivalent_mass(), 1e-4, 0.0).unwrap());
    net.add_force(
        "stiffness",
        b,
        LinearSpring::new("reed", beam.stiffness(), 0.0).unwrap(),
    );
    net.observers.push(Observer::TurningPoint {
        name: "tp".into(),
        body: b,
    });
    net.finalize().unwrap();
    let f = frequency_of(&net, 6.0 / f1);
    assert!((f / f1 - 1.0).abs() < 1e-6, "{f} vs {f1}");
    assert!(
        (f / f_eb - 1.0).abs() < 1e-4 + 1e-6,
        "simulated {f} Hz, Euler–Bernoulli {f_eb} Hz"
    );
}

/// A fuel that is a mixture, given by its common name, is answered with the species to write
/// (`"diesel"` → `"NC12H26"`); an unknown name still lists the engine's fuels; the species,
/// and a species' common name, load.
#[test]
fn a_fuel_by_its_common_name_is_answered_with_its_species() {
    // (the ignition block's source cleared: it names n-dodecane, and another fuel would be
    // refused for that, which is the next test's)
    let model = |fuel: &str| {
        let mut s = tian(&[("carburettor.fuel", toml::Value::String(fuel.into()))]);
        s.combustion.ignition.source = String::new();
        freepiston::hcci::HcciModel::new(&s)
    };
    for (name, species) in [
        ("diesel", "NC12H26"),
        ("Kerosene", "NC12H26"),
        ("natural gas", "CH4"),
    ] {
        let e = model(name).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            e.contains("carburettor.fuel") && e.contains(&format!("write \"{species}\"")),
            "{name}: {e}"
        );
        assert!(model(species).is_ok(), "{species}");
    }
    let e = model("unobtainium")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("unknown species") && e.contains("NC12H26 (n-dodecane"),
        "{e}"
    );
    // a species' own common name is an alias of it
    assert!(model("n-heptane").is_ok() && model("propane").is_ok());
}

/// An ignition block fitted to one fuel (its `source` says so, as `fit-ignition` writes it) is
/// refused for another fuel, as `design hcci --fuel` refuses it: it would ignite the charge by
/// the other fuel's chemistry. The preset's own fuel, under another of its names, passes.
#[test]
fn an_ignition_block_fitted_to_another_fuel_is_refused() {
    let model = |fuel: &str| {
        freepiston::hcci::HcciModel::new(&tian(&[(
            "carburettor.fuel",
            toml::Value::String(fuel.into()),
        )]))
    };
    let e = model("NC7H16")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("combustion.ignition")
            && e.contains("fitted to c12h26")
            && e.contains("carburettor.fuel is NC7H16")
            && e.contains("fit-ignition"),
        "{e}"
    );
    assert!(model("n-dodecane").is_ok());
    // without a source naming a fuel the block is taken as given
    let mut s = tian(&[("carburettor.fuel", toml::Value::String("NC7H16".into()))]);
    s.combustion.ignition.source = String::new();
    assert!(freepiston::hcci::HcciModel::new(&s).is_ok());
}

/// Heat-transfer settings that would pump heat into the gas or give no Reynolds number are
/// refused by name before the run (a negative mean piston speed made the first step's
/// derivative infinite); a negative gap's message reads in µm, not as a bare SI number.
#[test]
fn negative_heat_transfer_settings_are_refused_by_name() {
    let e = refused(
        "cylinder.heat_transfer.mean_piston_speed",
        toml::Value::String("-3 m/s".into()),
    );
    assert!(
        e.contains("cylinder.heat_transfer.mean_piston_speed") && e.contains("-3 m/s"),
        "{e}"
    );
    let e = refused("cylinder.heat_transfer.a", toml::Value::Float(-0.49));
    assert!(
        e.contains("cylinder.heat_transfer.a") && e.contains("zero or greater"),
        "{e}"
    );
    let e = refused("piston.mass", toml::Value::String("-250 g".into()));
    assert!(e.contains("-250 g"), "{e}");
    let e = refused(
        "cylinder.leakage.gap_tdc",
        toml::Value::String("-3 um".into()),
    );
    assert!(e.contains("-3 µm") && e.contains("[0, 1 mm)"), "{e}");
}

/// The status names of the console and the plots are those `summary.json` writes.
#[test]
fn run_status_names_are_the_summary_s() {
    use freepiston::hcci::RunStatus as S;
    for s in [
        S::Converged,
        S::CycleLimit,
        S::EndTime,
        S::Misfire,
        S::HitHead,
        S::FailedToReturn,
        S::Stalled,
        S::Failed,
    ] {
        assert_eq!(serde_json::to_value(&s).unwrap(), s.as_str(), "{s:?}");
    }
}

/// A finite reservoir fills as the engine runs: each cycle delivers into its rising pressure
/// (the stored energy was once taken at the initial pressure, so a 5 mL reservoir at 1.1 MPa
/// reported the air power of 400 kPa), and a run whose reservoir is still filling has not
/// converged, because the load keeps changing. A held reservoir delivers at its set pressure.
///
/// A finite reservoir's stored energies are those of its whole contents, cooled to ambient
/// (models.md §9, as for the compressor's shot). Tian's `(p − p_a) V` then changes by exactly
/// `Δm R T_a`, and the air delivered through the valve must be that `Δm` (the flow's
/// accumulator against the reservoir's own mass: round-off, 1e-12 asked). Eq. 5's
/// `E(p, V) = m R T_a/(γ − 1) [1 − (p_a/p)^k]`, `k = (γ − 1)/γ`, grows at fixed volume by
/// `dE/dm = e(p) + (R T_a/γ)(p_a/p)^k` per kilogram added, more than the parcel's own
/// `e(p) = R T_a/(γ − 1) [1 − (p_a/p)^k]` because the air already there is recompressed; over
/// a cycle's rise of about 1 % of the pressure that holds at the mean pressure to second order
/// in the rise (~1e-4; 1e-3 asked).
#[test]
fn a_finite_reservoir_is_charged_at_its_own_rising_pressure() {
    let s = tian(&[
        ("reservoir.model", "finite".into()),
        ("reservoir.volume", "5 mL".into()),
        ("simulation.max_cycles", 12.into()),
    ]);
    let r = simulate(&s).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!(!r.converged, "converged while the reservoir fills");
    let fired: Vec<_> = r.cycles.iter().filter(|c| c.delivered_air > 0.0).collect();
    assert!(fired.len() >= 5, "{} delivering cycles", fired.len());
    for w in fired.windows(2) {
        assert!(
            w[1].delivery_pressure > w[0].delivery_pressure,
            "cycle {}: {} then {} Pa",
            w[1].cycle,
            w[0].delivery_pressure,
            w[1].delivery_pressure
        );
    }
    let last = fired[fired.len() - 1];
    assert!(last.delivery_pressure > 420e3, "{}", last.delivery_pressure);
    let m = &r.model;
    let r_air = m.air_medium.gas_constant(&m.air);
    let (t_a, p_a) = (s.ambient.temperature.si, s.ambient.pressure.si);
    let gamma = m.air_medium.gamma(&m.air, t_a);
    let k = (gamma - 1.0) / gamma;
    let v = s.reservoir.volume.unwrap().si;
    for c in &fired {
        let dm = c.delivered_air;
        let tian = dm * r_air * t_a;
        assert!(
            (c.energy_stored_tian / tian - 1.0).abs() < 1e-12,
            "cycle {}: {} against Δm R T_a = {tian}",
            c.cycle,
            c.energy_stored_tian
        );
    }
    // Eq. 5 against its marginal form at the cycle's mean cooled pressure, the reservoir's
    // mass read from the recorded states at the cycle's ends
    let net = r.model.network().unwrap();
    let (l, o) = (net.layout(), &r.output);
    let off = l.chamber[freepiston::hcci::ix::RESERVOIR];
    let mass_at = |t: f64| {
        let i = o.times.iter().position(|&x| x >= t).unwrap();
        o.states[i][off..off + l.species].iter().sum::<f64>()
    };
    for c in &fired {
        let (m0, m1) = (mass_at(c.t_start), mass_at(c.t_end));
        let p = 0.5 * (m0 + m1) * r_air * t_a / v;
        let x = (p_a / p).powf(k);
        let marginal = r_air * t_a / (gamma - 1.0) * (1.0 - x) + r_air * t_a / gamma * x;
        let expected = (m1 - m0) * marginal;
        assert!(
            (c.energy_stored_eq5 / expected - 1.0).abs() < 1e-3,
            "cycle {}: {} against {expected}",
            c.cycle,
            c.energy_stored_eq5
        );
        // and more than the delivered parcel's own Eq. 5 energy
        assert!(c.energy_stored_eq5 > (m1 - m0) * r_air * t_a / (gamma - 1.0) * (1.0 - x));
    }
    // held: the set pressure, every cycle
    let held = simulate(&tian(&[("simulation.max_cycles", 4.into())])).unwrap();
    assert!(held
        .cycles
        .iter()
        .all(|c| c.delivery_pressure == s.reservoir.pressure.si));
}

/// The audit's `balance` closes from its own terms, as `summary.json` writes them: the changes
/// of stored energy equal the inputs to the residual the run reports (round-off of the sum, 1e-15
/// of the largest term), and that residual is below 1e-6 of the scale (the integration's
/// tolerance is 1e-7). The terms a reader would add up first (heat released, indicated work,
/// heat loss, exhaust) do not close by themselves, which is why the balance is there.
#[test]
fn the_energy_balance_closes_from_the_terms_summary_json_gives() {
    let s = tian(&[]);
    let r = simulate(&s).unwrap();
    let net = r.model.network().unwrap();
    let j = summarize(&r, &net).to_json();
    let a = &j["energy_audit"];
    let b = &a["balance"];
    let g = |k: &str| b[k].as_f64().unwrap_or_else(|| panic!("no {k} in {b}"));
    let changes =
        g("internal_energy_change") + g("kinetic_energy_change") + g("potential_energy_change");
    let inputs = g("enthalpy_in")
        + g("face_work")
        + g("wall_heat_in")
        + g("heating_value_adjustment")
        + g("reed_gas_work")
        - g("friction_loss")
        - g("reed_damping_loss")
        - g("impact_loss");
    let residual = a["residual"].as_f64().unwrap();
    let largest = [
        "internal_energy_change",
        "enthalpy_in",
        "wall_heat_in",
        "face_work",
    ]
    .iter()
    .map(|k| g(k).abs())
    .fold(0.0, f64::max);
    assert!(
        (changes - inputs - residual).abs() < 1e-15 * largest.max(1.0),
        "{changes} − {inputs} against {residual}"
    );
    assert!(a["relative_residual"].as_f64().unwrap() < 1e-6, "{a}");
    // the wall heat is the audit's heat loss, and the heat loss is a real loss
    assert!((g("wall_heat_in") + a["heat_loss"].as_f64().unwrap()).abs() < 1e-15);
    assert!(g("wall_heat_in") < 0.0);
    // `friction_loss` is the piston's viscous friction alone, `c ∫ v² dt` over the reported
    // cycle (here by the trapezoidal rule over the recorded steps, ~200 per cycle, whose
    // quadrature error is a few 1e-4 of it: hence 2e-3); the reed's damping and the gas's work
    // on the reed are terms of their own (they were netted into `friction_loss`, which came
    // out 0.6 % low)
    let k = j["reported_cycle"].as_u64().unwrap() as usize;
    let c = &r.cycles[k - 1];
    let coefficient = s.piston.viscous_friction.as_ref().unwrap().si;
    let o = &r.output;
    let v = r.model.network().unwrap().layout().body[freepiston::hcci::ix::PISTON] + 1;
    let mut quadrature = 0.0;
    for i in 1..o.times.len() {
        let (t0, t1) = (o.times[i - 1], o.times[i]);
        if t0 >= c.t_start && t1 <= c.t_end {
            let (v0, v1) = (o.states[i - 1][v], o.states[i][v]);
            quadrature += coefficient * 0.5 * (v0 * v0 + v1 * v1) * (t1 - t0);
        }
    }
    let friction = a["friction_loss"].as_f64().unwrap();
    assert!(
        (friction / quadrature - 1.0).abs() < 2e-3,
        "{friction} against c ∫ v² dt = {quadrature}"
    );
    assert_eq!(friction, g("friction_loss"));
    // the gas drives the reed, which gives that work up to its damping and its seat impacts
    // (its kinetic and spring energy nearly the same at both ends of a converged cycle)
    let (damping, gas) = (
        a["reed_damping_loss"].as_f64().unwrap(),
        a["reed_gas_work"].as_f64().unwrap(),
    );
    assert_eq!((damping, gas), (g("reed_damping_loss"), g("reed_gas_work")));
    assert!(damping > 0.0 && gas > damping, "{damping} {gas}");
    assert!(
        (gas - damping - g("impact_loss")).abs() < 0.05 * gas,
        "{gas} − {damping} against the impacts {}",
        g("impact_loss")
    );
}

/// A held reservoir with a volume is refused, as the compressor's scenario refuses it (the
/// volume was silently unused, where the user had meant a finite reservoir), showing the
/// volume given and the two ways out.
#[test]
fn a_held_reservoir_with_a_volume_is_refused() {
    let e = refused("reservoir.volume", "100 mL".into());
    assert_eq!(
        e,
        "`reservoir.volume` = 100 mL: a held reservoir has no volume (remove it, or set \
         reservoir.model = \"finite\")"
    );
}

/// Writing a default keyword out is no edit: `mean_piston_speed = "auto"` (the default) in a copy
/// of the preset reads as the preset, so its paper figures are still quoted beside it (it was
/// flagged "differs from the preset"), while a given speed is an edit.
#[test]
fn a_default_keyword_written_out_is_no_edit_of_the_preset() {
    let auto = tian(&[("cylinder.heat_transfer.mean_piston_speed", "auto".into())]);
    assert!(auto
        .cylinder
        .heat_transfer
        .as_ref()
        .unwrap()
        .mean_piston_speed
        .is_none());
    assert!(!presets::is_edited_copy("tian2009", &*auto));
    let given = tian(&[(
        "cylinder.heat_transfer.mean_piston_speed",
        "3.18 m/s".into(),
    )]);
    assert!(presets::is_edited_copy("tian2009", &*given));
}

/// The default port relaxation time is the value the preset writes (`"5 us"`, which the units
/// parser reads correctly rounded as 5e-6), so a scenario that leaves the field out runs the
/// preset's engine to the last bit (one bit apart changed 40 581 evaluations to 40 215).
#[test]
fn the_default_port_relaxation_time_is_the_presets() {
    let text = presets::find("tian2009").unwrap().toml;
    assert!(text.contains("port_relaxation_time = \"5 us\""));
    let Scenario::Hcci(given) = Scenario::from_toml(text).unwrap() else {
        unreachable!()
    };
    let left_out = text.replacen("port_relaxation_time = \"5 us\"", "", 1);
    let Scenario::Hcci(default) = Scenario::from_toml(&left_out).unwrap() else {
        unreachable!()
    };
    assert_eq!(
        given.simulation.port_relaxation_time.si.to_bits(),
        default.simulation.port_relaxation_time.si.to_bits()
    );
    assert_eq!(given.simulation.port_relaxation_time.si, 5e-6);
}

/// The intake ratio (Heywood's delivery ratio: the reed's net intake over `ρ_amb A_e ×
/// stroke`) and the delivery ratio (the transfer port's mass over the same) differ by what the
/// crankcase's mass balance says: the gas leaked past the piston into the crankcase leaves
/// through the transfer port too, and the crankcase's own mass change. Checked on every cycle
/// of the preset from its recorded accumulators, to 1e-9 of the transfer mass (the
/// accumulators are integrated states whose sum the network conserves to round-off; the
/// cycle's mass residual is 4e-15). Over the converged cycles the intake is the smaller, by
/// the leaked share of the crankcase's gas (measured 4.9 %: 0.540 against 0.568). Both are
/// over the fresh charge's density at the ambient state (Heywood §7.2 for an engine that
/// delivers mixture): checked against `p M / (R_u T)` with `M` the charge's molar mass from
/// its mass fractions and the species' molar masses, independently of the gas model's `R`.
#[test]
fn the_intake_ratio_is_the_crankcase_balance_away_from_the_delivery_ratio() {
    use freepiston::hcci::ix;
    let run = simulate(&tian(&[])).unwrap();
    assert!(run.converged, "{:?}", run.status);
    let net = run.model.network().unwrap();
    let l = net.layout();
    let out = &run.output;
    let at = |t: f64| {
        let i = out
            .times
            .iter()
            .position(|&x| x == t)
            .expect("a cycle bound is recorded");
        &out.states[i]
    };
    let occ = l.chamber[ix::CRANKCASE];
    let ns = l.species;
    // the charge's density from its molar mass, 1/M = Σ y_k / M_k [kg/mol]
    let m = &run.model;
    let inv_molar: f64 = (0..m.species.len())
        .map(|k| m.charge[k] / m.species.get(k).molar_mass)
        .sum();
    let sc = &m.scenario;
    let rho_charge =
        sc.ambient.pressure.si / (inv_molar * 8.314_462_618 * sc.ambient.temperature.si);
    // n-dodecane vapour at φ 0.75 makes the charge 4.1 % denser than the ambient air
    let rho_air = sc.ambient.pressure.si / (287.05 * sc.ambient.temperature.si);
    assert!(
        (rho_charge / rho_air - 1.041).abs() < 0.002,
        "{rho_charge} against the air's {rho_air}"
    );
    for c in &run.cycles {
        let (ya, yb) = (at(c.t_start), at(c.t_end));
        let d = |o: usize| yb[o] - ya[o];
        let dm_cc: f64 = (occ..occ + ns).map(d).sum();
        let transfer = d(l.flow[ix::TRANSFER]);
        // every flow into the crankcase but the transfer port's, signed as it enters
        let mut inflow = 0.0;
        for (f, fc) in net.flows.iter().enumerate() {
            if f == ix::TRANSFER {
                continue;
            }
            if fc.b == Node::Chamber(ix::CRANKCASE) {
                inflow += d(l.flow[f]);
            } else if fc.a == Node::Chamber(ix::CRANKCASE) {
                inflow -= d(l.flow[f]);
            }
        }
        assert!(
            (inflow - transfer - dm_cc).abs() < 1e-9 * transfer,
            "cycle {}: crankcase in {inflow:e}, transfer {transfer:e}, change {dm_cc:e}",
            c.cycle
        );
        let reed = d(l.flow[ix::REED_FLOW]);
        // (to 1e-12: the same quotient, formed another way)
        let swept = run.model.a_e * c.stroke;
        assert!(
            (transfer / (rho_charge * swept) / c.delivery_ratio - 1.0).abs() < 1e-12,
            "cycle {}: delivery ratio {} against {}",
            c.cycle,
            c.delivery_ratio,
            transfer / (rho_charge * swept)
        );
        assert!(
            (c.intake_ratio / c.delivery_ratio - reed / transfer).abs() < 1e-12,
            "cycle {}: intake {} against delivery {}",
            c.cycle,
            c.intake_ratio,
            c.delivery_ratio
        );
    }
    let last = run.cycles.last().unwrap();
    assert!(
        last.intake_ratio < last.delivery_ratio && last.intake_ratio > 0.9 * last.delivery_ratio,
        "{} against {}",
        last.intake_ratio,
        last.delivery_ratio
    );
    let sm = summarize(&run, &net);
    let reported = &run.cycles[sm.reported_cycle.unwrap() - 1];
    assert_eq!(sm.intake_ratio, Some(reported.intake_ratio));
}

/// The fresh charge delivered through the transfer port (the trapping and charging
/// efficiencies' denominator) is the flow-weighted quadrature `hcci::fresh_carried`; the
/// crankcase's fresh-charge mass, an integrated state, checks it: over every cycle its change
/// is the fresh charge the reed, the gap leakage and the transfer port carried in and out,
/// each by the same quadrature. Tolerance 5e-4 of the transfer's fresh charge: the
/// quadrature's error, from the steps in which a flow reverses (the whole step's mass is given
/// the share of its net direction's upstream side; measured: 1.1e-4 at worst over the 24
/// cycles, 3e-5 on the reported one, where 16 points per step move the transfer's fresh charge
/// by 3e-5), far below the three digits the efficiencies are reported to. Without the rule for
/// a step ending in the ignition (which empties the cylinder's fresh charge) it was 1.2e-3.
/// The crankcase's purity at the cycle's start, which the efficiencies used before, is off by
/// far more (0.943 on the preset's converged cycles against the net flow-weighted 0.980: the
/// burned gas blown back into the crankcase as the port opens returns almost no fresh charge
/// to it, so the trapping efficiency was 4 % high, 0.727 against 0.699).
#[test]
fn the_delivered_fresh_charge_closes_the_crankcases_fresh_balance() {
    use freepiston::hcci::{fresh_carried, ix};
    let run = simulate(&tian(&[])).unwrap();
    assert!(run.converged, "{:?}", run.status);
    let net = run.model.network().unwrap();
    let l = net.layout();
    let out = &run.output;
    let at = |t: f64| {
        out.times
            .iter()
            .position(|&x| x == t)
            .expect("a cycle bound is recorded")
    };
    let occ = l.chamber[ix::CRANKCASE];
    let ns = l.species;
    let mut worst: f64 = 0.0;
    for c in &run.cycles {
        let (ia, ib) = (at(c.t_start), at(c.t_end));
        let fresh_cc = |i: usize| out.states[i][occ + ns + 1];
        let transfer = fresh_carried(&net, out, ix::TRANSFER, ia, ib);
        let mut inflow = 0.0;
        for (f, fc) in net.flows.iter().enumerate() {
            if f == ix::TRANSFER {
                continue;
            }
            if fc.b == Node::Chamber(ix::CRANKCASE) {
                inflow += fresh_carried(&net, out, f, ia, ib);
            } else if fc.a == Node::Chamber(ix::CRANKCASE) {
                inflow -= fresh_carried(&net, out, f, ia, ib);
            }
        }
        let closing = (inflow - transfer - (fresh_cc(ib) - fresh_cc(ia))) / transfer;
        worst = worst.max(closing.abs());
        // the efficiencies use it: trapped over delivered fresh charge
        let trapped = out.states[ib][l.chamber[ix::CYLINDER] + ns + 1];
        if let Some(te) = c.trapping_efficiency {
            assert!(
                (te - (trapped / transfer).min(1.0)).abs() < 1e-12,
                "cycle {}",
                c.cycle
            );
        }
        // against the purity at the cycle's start
        let purity_start = fresh_cc(ia) / (occ..occ + ns).map(|k| out.states[ia][k]).sum::<f64>();
        let whole = out.states[ib][l.flow[ix::TRANSFER]] - out.states[ia][l.flow[ix::TRANSFER]];
        if c.cycle > 10 {
            let weighted = transfer / whole;
            assert!(
                weighted > purity_start + 0.02 && weighted < 1.0,
                "cycle {}: {weighted} against {purity_start}",
                c.cycle
            );
        }
    }
    assert!(
        worst < 5e-4,
        "the crankcase's fresh balance closes to {worst:e}"
    );
}

/// The figures' points between steps (`refine::refined`) on the preset's reported cycle: every
/// one a state the model evaluates (no NaN in any column), the steps with an event at their
/// end left straight and all others filled in, and the pressure peak, 8–9 µs steps apart,
/// found between the records no more than 1 % above the sampled one (an interpolant that
/// overshot would show a peak the gas never had; measured: 10.9406 MPa against the steps'
/// 10.9271, +0.12 %; 11 of the cycle's 212 steps left straight).
#[test]
fn points_between_the_steps_of_a_cycle_are_states_of_the_engine() {
    let run = simulate(&tian(&[])).unwrap();
    let net = run.model.network().unwrap();
    let c = &run.cycles[run.cycles.len() - 2];
    let o = &run.output;
    let cycle = o.between(c.t_start, c.t_end);
    let r = freepiston::refine::refined(&net, &cycle, 8);
    let steps = cycle.times.len() - 1;
    // the steps ending in an event that acts on the state or the modes, or across which the
    // modes differ
    use freepiston::network::EventKind;
    let straight = (0..steps)
        .filter(|&i| {
            cycle.modes[i] != cycle.modes[i + 1]
                || cycle.events.iter().any(|e| {
                    e.time == cycle.times[i + 1]
                        && !matches!(
                            e.kind,
                            EventKind::TurningPoint | EventKind::Crossing | EventKind::Ignored
                        )
                })
        })
        .count();
    assert!(
        straight > 0 && straight < steps / 10,
        "{straight} of {steps}"
    );
    assert_eq!(r.times.len(), cycle.times.len() + 7 * (steps - straight));
    let cols = freepiston::timeseries::columns(&net, &r);
    for (n, d) in cols.names.iter().zip(&cols.data) {
        assert!(d.iter().all(|v| v.is_finite()), "{n}");
    }
    let p = cols.get("chamber.cylinder.pressure").unwrap();
    let peak = p.iter().cloned().fold(0.0, f64::max);
    let sampled = freepiston::timeseries::columns(&net, &cycle)
        .get("chamber.cylinder.pressure")
        .unwrap()
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert!(
        peak >= sampled && peak < 1.01 * sampled,
        "{peak} against {sampled}"
    );
    // the cycle's reported peak is taken from the same interpolant, twice as finely sampled
    // on the steps either side of the recorded peak
    assert!(
        c.peak_pressure >= sampled && (c.peak_pressure / peak - 1.0).abs() < 1e-4,
        "reported {} against {peak}",
        c.peak_pressure
    );
}

/// A Wiebe burn shorter than the solver's steps is not stepped over: with a 10 µs burn the
/// ignition event was logged, no fuel burned, and the engine "stalled at cycle 1" (every stage
/// of the step after the ignition fell past the burn's end, where its rate is zero again).
/// The step after an ignition is now capped at the burn's duration
/// (`Network::burn_step_limit`): the engine runs on the short burn (measured: 30.0 W, 25.6 %,
/// against the preset's 0.15 ms burn's 31.3 W and 24.0 %), every cycle that ignites burns
/// what it trapped, and the preset's own steps are left as they were.
#[test]
fn a_burn_shorter_than_a_step_still_burns() {
    let run = simulate(&tian(&[(
        "combustion.burn.duration",
        toml::Value::String("10 us".into()),
    )]))
    .unwrap();
    assert!(run.converged, "{:?}", run.status);
    let burning: Vec<_> = run.cycles.iter().filter(|c| c.ignited).collect();
    assert!(burning.len() > 10, "{} cycles ignited", burning.len());
    for c in burning {
        assert!(c.fuel_burned > 0.0, "cycle {}: nothing burned", c.cycle);
    }
    let net = run.model.network().unwrap();
    let sm = summarize(&run, &net);
    assert!(
        sm.indicated_power.is_some_and(|p| p > 25.0 && p < 35.0),
        "{:?}",
        sm.indicated_power
    );
}

/// The error of the preset with `field` set to the string `value`, which it must refuse.
fn refused_str(field: &str, value: &str) -> String {
    refused(field, toml::Value::String(value.into()))
}

/// The preset with `field` set to `value` reads and passes [`Scenario::check`] (its network
/// builds).
fn accepted(field: &str, value: toml::Value) {
    let text = presets::find("tian2009").unwrap().toml;
    let ok = set_field(text, field, value).unwrap();
    let s = Scenario::from_toml(&ok).unwrap_or_else(|e| panic!("{field}: {e}"));
    s.check().unwrap_or_else(|e| panic!("{field}: {e}"));
}

/// The reed's dimensions have bounds both ways, with the reason: a lift of 1e-30 mm ran at
/// 1390 Hz with a delivery ratio of 67, and a reed 1e30 mm long or wide ran with a broken
/// energy audit. A length written in metres for millimetres is asked about.
#[test]
fn the_reeds_dimensions_are_bounded_both_ways() {
    let e = refused_str("crankcase.reed.max_lift", "1e-30 mm");
    assert!(
        e.starts_with("`crankcase.reed.max_lift` = 1e-33 m: must lie between 1 µm and 8 mm")
            && e.contains("below 1 µm the reed cannot open"),
        "{e}"
    );
    let e = refused_str("crankcase.reed.max_lift", "10 mm");
    assert!(e.contains("cannot rise by more than its length"), "{e}");
    for f in ["length", "width"] {
        let e = refused_str(&format!("crankcase.reed.{f}"), "1e30 mm");
        assert!(
            e.starts_with(&format!(
                "`crankcase.reed.{f}` = 1e27 m: must lie between 100 µm and 200 mm"
            )) && !e.contains("meant"),
            "{e}"
        );
    }
    let e = refused_str("crankcase.reed.length", "8 m");
    assert!(e.contains("a unit typo, 8 mm meant?"), "{e}");
    let e = refused_str("crankcase.reed.thickness", "0.1 m");
    assert!(
        e.contains("crankcase.reed.thickness")
            && e.contains("thin plate")
            && e.contains("100 µm meant?"),
        "{e}"
    );
    let e = refused_str("crankcase.reed.port_width", "1 um");
    assert!(
        e.starts_with("`crankcase.reed.port_width` = 1 µm: must be at least 10 µm"),
        "{e}"
    );
    let e = refused_str("crankcase.reed.youngs_modulus", "200 MPa");
    assert!(
        e.contains("crankcase.reed.youngs_modulus") && e.contains("200 GPa meant?"),
        "{e}"
    );
    // the bounds' ends are accepted, and build
    accepted(
        "crankcase.reed.max_lift",
        toml::Value::String("1 um".into()),
    );
    accepted(
        "crankcase.reed.thickness",
        toml::Value::String("5 mm".into()),
    );
}

/// The engine's other geometric fields that had only a lower bound have an upper one too (and
/// a lower bound that catches a unit typo), relative to the swept volumes where they are volumes.
#[test]
fn the_engines_geometry_is_bounded_both_ways() {
    let cases: &[(&str, &str, &str)] = &[
        ("piston.bore", "0.7 mm", "must lie between 1 mm and 100 mm"),
        ("piston.travel", "9 m", "a unit typo, 9 mm meant?"),
        (
            "piston.travel",
            "9 um",
            "must lie between 100 µm and 200 mm",
        ),
        (
            "cylinder.exhaust_port.height",
            "3 m",
            "at most piston.travel",
        ),
        (
            "cylinder.transfer_port.width",
            "1 um",
            "must be at least 10 µm",
        ),
        (
            "cylinder.clearance_volume",
            "0.0015 mm^3",
            "times the swept volume π/4 · piston.bore² · piston.travel = 0.3464 mL",
        ),
        ("cylinder.clearance_volume", "1.5 cm^3", "0.0015 mL meant?"),
        ("crankcase.volume_at_head", "1 m^3", "at most 100 times it"),
        ("cylinder.leakage.length", "4 m", "a piston land's length"),
        ("compressor.bore", "10 m", "a unit typo, 10 mm meant?"),
        (
            "compressor.clearance_volume",
            "10 cm^3",
            "the compressor cannot deliver",
        ),
        ("combustion.burn.duration", "0.15 s", "150 µs meant?"),
    ];
    for &(field, value, want) in cases {
        let e = refused_str(field, value);
        assert!(
            e.starts_with(&format!("`{field}` = ")) && e.contains(want),
            "{e}"
        );
    }
}

/// Every discharge coefficient is refused below the model's own bound, 1e-6, up front and by
/// its field (1e-30 passed the scenario's (0, 1] and was refused from inside the model); the
/// bound itself builds.
#[test]
fn a_discharge_coefficient_below_the_models_bound_is_refused_by_its_field() {
    for field in [
        "cylinder.exhaust_port.discharge_coefficient",
        "cylinder.transfer_port.discharge_coefficient",
        "crankcase.reed.discharge_coefficient",
        "compressor.inlet_valve.discharge_coefficient",
        "compressor.delivery_valve.discharge_coefficient",
    ] {
        let e = refused(field, toml::Value::Float(1e-30));
        assert!(
            e.starts_with(&format!("`{field}` = 1e-30: must lie between 1e-6 and 1")),
            "{e}"
        );
        accepted(field, toml::Value::Float(1e-6));
    }
}

/// The end time must cover a nominal period: 1e-30 s passed and failed inside the solver, and
/// 1 µs ran to 0 cycles without a word.
#[test]
fn an_end_time_shorter_than_a_nominal_period_is_refused() {
    for t in ["1e-30 s", "1 us", "3 ms"] {
        let e = refused_str("simulation.end_time", t);
        assert!(
            e.starts_with("`simulation.end_time` = ")
                && e.contains("must be at least one nominal period, 1/simulation.nominal_frequency = 3.333 ms"),
            "{e}"
        );
    }
    tian(&[("simulation.end_time", "3.4 ms".into())]);
    // the period is the nominal frequency's
    tian(&[
        ("simulation.nominal_frequency", "1 kHz".into()),
        ("simulation.end_time", "1 ms".into()),
    ]);
}

/// The nominal frequency is bounded to what these engines run at: 1 MHz was reported as a
/// stall and 1 Hz set Annand's mean piston speed to 0.01 m/s. One in Hz that reads as rpm is
/// asked about.
#[test]
fn the_nominal_frequency_is_bounded_to_the_engines() {
    for f in ["1 MHz", "1 Hz", "-300 Hz", "0 Hz"] {
        let e = refused_str("simulation.nominal_frequency", f);
        assert!(
            e.starts_with("`simulation.nominal_frequency` = ")
                && e.contains("must lie between 10 Hz and 5 kHz"),
            "{e}"
        );
    }
    let e = refused_str("simulation.nominal_frequency", "18000 Hz");
    assert!(e.contains("\"18000 rpm\" (300 Hz) meant?"), "{e}");
    tian(&[("simulation.nominal_frequency", "18000 rpm".into())]);
}

/// A negative count names the field, the value and the range, as one out of range does (it was
/// serde's "invalid value: integer `-200`, expected usize").
#[test]
fn a_negative_count_is_refused_with_its_range() {
    for (field, v, want) in [
        (
            "simulation.max_cycles",
            -200,
            "must lie in [3, 100000] (a whole number)",
        ),
        (
            "simulation.converged_cycles",
            -5,
            "must lie in [1, 100000] (a whole number)",
        ),
        (
            "simulation.max_steps",
            -5,
            "must lie in [1000, 100000000] (a whole number)",
        ),
    ] {
        let e = refused(field, toml::Value::Integer(v));
        assert_eq!(e, format!("`{field}` = {v}: {want}"));
        // (out of range the other way: the same words)
        let e = refused(field, toml::Value::Integer(0));
        assert_eq!(e, format!("`{field}` = 0: {want}"));
    }
    // a fraction keeps the words of a wrong type
    let e = refused("simulation.max_cycles", toml::Value::Float(2.5));
    assert!(e.contains("expected a whole number"), "{e}");
}

/// A table given for a named choice is said to be one (it was shown as the name of its key:
/// `= "x": one of annand, adiabatic`).
#[test]
fn a_table_for_a_named_choice_is_said_to_be_one() {
    let mut t = toml::Table::new();
    t.insert("x".into(), toml::Value::Integer(1));
    for (field, names) in [
        ("cylinder.heat_transfer.model", "one of annand, adiabatic"),
        ("cylinder.gas", "one of nasa7, perfect"),
        ("compressor.gas", "one of nasa7, perfect"),
        ("reservoir.model", "one of held, finite"),
    ] {
        let e = refused(field, toml::Value::Table(t.clone()));
        assert!(
            e.starts_with(&format!(
                "`{field}` = {{ x = 1 }}: a table was given where a name is expected: {names}"
            )),
            "{e}"
        );
    }
    let e = refused("reservoir.model", toml::Value::Table(toml::Table::new()));
    assert!(
        e.starts_with("`reservoir.model` = {}: a table was given where a name is expected"),
        "{e}"
    );
    // a name it does not have is still a name
    let e = refused_str("reservoir.model", "x");
    assert!(e.contains("= \"x\": one of held, finite"), "{e}");
}

/// A pressure far out of range is written plainly in Pa, without a unit typo it could not be
/// (it was "= 1e9 YPa: … a unit typo, 1000000 YPa meant?").
#[test]
fn a_huge_pressure_is_written_plainly() {
    let e = refused_str("ambient.pressure", "1e30 kPa");
    assert!(
        e.starts_with("`ambient.pressure` = 1e33 Pa: must be at most 100 MPa")
            && !e.contains("meant"),
        "{e}"
    );
    let e = refused_str("ambient.pressure", "3548 MPa");
    assert!(e.contains("3.548 MPa meant?"), "{e}");
    // and a vacuum (1e-27 Pa ran into the step limit within 1.4 µs)
    let e = refused_str("ambient.pressure", "1e-30 kPa");
    assert!(
        e.starts_with("`ambient.pressure` = 1e-27 Pa: must be at least 1 kPa (the atmosphere's"),
        "{e}"
    );
    let e = refused_str("ambient.pressure", "101.325 Pa");
    assert!(e.contains("a unit typo, 101.3 kPa meant?"), "{e}");
}
