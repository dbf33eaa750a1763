//! Checks of the free-piston-compressor simulation against Riofrio & Barth's closed forms.

use freepiston::fpc::{simulate, ShotMetrics};
use freepiston::scenario::presets;
use freepiston::Scenario;
use freepiston_analysis::riofrio_barth as rb;

fn fpc(text: &str) -> Box<freepiston::scenario::FpcScenario> {
    let Scenario::Fpc(s) = Scenario::from_toml(text).unwrap() else {
        panic!("not a free-piston-compressor scenario")
    };
    s
}

/// A purely inertial load: no compressor, no valves, no magnets, no friction; the atmosphere
/// acts on the back of the piston. `gas` selects the medium of the products.
fn inertial(gas: &str) -> String {
    format!(
        r#"
kind = "free-piston-compressor"
name = "inertial"
[ambient]
pressure = "101.325 kPa"
temperature = "298.15 K"
[piston]
mass = "250 g"
stroke = "200 mm"
initial_position = "2.48 mm"
[combustion]
area = "5.07 cm^2"
{gas}
fuel = "C3H8"
start = "burned"
initial_pressure = "3548 kPa"
initial_temperature = "2903 K"
[combustion.intake_valve]
enabled = false
area = "30 mm^2"
[compressor]
enabled = false
dead_volume = "1 mL"
[compressor.inlet_valve]
area = "30 mm^2"
[compressor.delivery_valve]
area = "30 mm^2"
[reservoir]
model = "held"
pressure = "653 kPa"
[simulation]
end_time = "30 ms"
until = "end-time"
rtol = 1e-10
"#
    )
}

fn one_shot(
    text: &str,
) -> (
    Box<freepiston::scenario::FpcScenario>,
    ShotMetrics,
    freepiston::fpc::FpcRun,
) {
    let s = fpc(text);
    let run = simulate(&s).unwrap();
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let m = run.shots[0].clone();
    (s, m, run)
}

/// With the calorically perfect gas (γ_e = 1.249) the kinetic energy at full expansion equals
/// Eq. 1, and the simulated η_KE equals Eq. 2. Both are the same integral evaluated two ways
/// (a 10⁻¹⁰ integration against a closed form), so the issue's 0.1 % bound is loose; the event
/// time of full expansion is found to ~1e-12 s.
#[test]
fn inertial_load_kinetic_energy_equals_eq1_and_eta_ke_equals_eq2() {
    let (_, m, run) = one_shot(&inertial("gas = \"perfect\"\ngamma = 1.249"));
    assert!(m.full_expansion_reached);
    let md = &run.model;
    let ve0 = md.a_e * md.x0;
    let pe0 = 3548e3;
    let patm = 101_325.0;
    let w1 = rb::expansion_work_full(pe0, ve0, 1.249, patm);
    let ke = m
        .kinetic_energy_at_full_expansion
        .expect("full expansion was reached");
    assert!((ke / w1 - 1.0).abs() < 1e-3, "KE {ke} J vs Eq. 1 {w1} J");
    assert!(
        (ke / w1 - 1.0).abs() < 1e-6,
        "tighter: KE {ke} J vs Eq. 1 {w1} J"
    );
    // Eq. 2 with this run's own gas constant, flame temperature and e = m_fuel LHV / m_e0
    let r_e = md.combustion_medium.gas_constant(&md.products);
    let e = m.fuel_energy / m.charge_mass;
    let eta2 = rb::eta_ke(pe0, patm, 1.249, r_e, 2903.0, e);
    assert!(
        (m.eta_ke.unwrap() / eta2 - 1.0).abs() < 1e-3,
        "eta_ke {} vs Eq. 2 {}",
        m.eta_ke.unwrap(),
        eta2
    );
    assert!(
        m.energy_balance_residual < 1e-6,
        "{}",
        m.energy_balance_residual
    );
    assert!(m.mass_balance_residual < 1e-12);
    // V_ef/V_e0 = (P_e0/P_atm)^(1/γ_e) = 17.23 (models.md §10 prints 17.24, the rounding of 17.2347)
    assert!((m.expansion_ratio.unwrap() - (pe0 / patm).powf(1.0 / 1.249)).abs() < 1e-6);
}

/// The same shot with NASA-7 products: the temperature-dependent γ changes the work. Measured:
/// η_KE = 0.4820 against Eq. 2's 0.4814 with γ_e = 1.249, a shift of +0.11 % — the paper's
/// γ_e is an apt effective exponent for an expansion from 2903 K to 1 atm. The bound (2 %)
/// catches a regression of the gas model; the audit must still close.
#[test]
fn inertial_load_with_nasa7_products_moves_eta_ke_by_about_a_tenth_of_a_percent() {
    let (_, m, run) = one_shot(&inertial("gas = \"nasa7\""));
    let md = &run.model;
    let r_e = md.combustion_medium.gas_constant(&md.products);
    let e = m.fuel_energy / m.charge_mass;
    let eta2 = rb::eta_ke(3548e3, 101_325.0, 1.249, r_e, 2903.0, e);
    let shift = m.eta_ke.unwrap() / eta2 - 1.0;
    eprintln!(
        "NASA-7 eta_ke = {:.4}, Eq. 2 (gamma_e 1.249) = {:.4}, shift {:+.2} %",
        m.eta_ke.unwrap(),
        eta2,
        shift * 100.0
    );
    assert!(shift.abs() < 0.02, "{shift}");
    let ke = m
        .kinetic_energy_at_full_expansion
        .expect("full expansion was reached");
    assert!((ke / m.expansion_work.unwrap() - 1.0).abs() < 1e-6);
    assert!(m.energy_balance_residual < 1e-6);
}

/// The matched design (Eq. 9 with the actual initial compressor volume) uses up its kinetic
/// energy on the compressor: it reaches the far end of its travel with almost no speed. The
/// breathe-in and delivery valves cost a little work, so the piston stops just short of the
/// end (or arrives slowly); both are "almost no speed" against a peak of ~7 m/s.
#[test]
fn matched_design_arrives_with_almost_no_speed() {
    let Scenario::Fpc(s) = presets::load("riofrio-barth").unwrap() else {
        panic!("not a free-piston-compressor scenario")
    };
    let run = simulate(&s).unwrap();
    let m = &run.shots[0];
    assert!(run.failure.is_none());
    assert!(
        m.stroke_fraction > 0.97,
        "stopped at {:.3} of the travel",
        m.stroke_fraction
    );
    // (it stops short of the end, or arrives there at a crawl; a speed only if it arrived)
    assert_eq!(m.reached_end, m.arrival_speed.is_some());
    assert!(
        m.arrival_speed
            .is_none_or(|v| v < 0.05 * m.peak_piston_speed),
        "arrived at {:?} m/s",
        m.arrival_speed
    );
    assert!(
        m.energy_balance_residual < 1e-6,
        "{}",
        m.energy_balance_residual
    );
    assert!(m.mass_balance_residual < 1e-12);
    // published ranges (models.md §10): η_KE 0.38–0.48 and η_sys 13.1–17.3 % over
    // T_AFT = 2300–2903 K; the NASA-7 run sits at the hot end.
    assert!(
        m.eta_ke.unwrap() > 0.38 && m.eta_ke.unwrap() < 0.50,
        "{}",
        m.eta_ke.unwrap()
    );
    assert!(
        m.eta_sys.unwrap() > 0.12 && m.eta_sys.unwrap() < 0.18,
        "{}",
        m.eta_sys.unwrap()
    );
    // A mismatched start (V_c0 = A_c l_c, the common mistake models.md warns of) arrives fast.
    let mut wrong = s.clone();
    wrong.piston.initial_position = freepiston::scenario::quantity::Auto::Given(
        freepiston::scenario::quantity::Q::new(run.model.x0 * 1.3),
    );
    let w = simulate(&wrong).unwrap();
    assert!(
        w.shots[0].reached_end
            && w.shots[0]
                .arrival_speed
                .is_some_and(|v| v > 0.2 * w.shots[0].peak_piston_speed)
    );
}

/// The matched start with compressor dead volume (Eq. 4b with `V_cf = V_dead`): the air of
/// the dead volume is never delivered, so the match must not count its delivery work. Counted
/// (the old start), the start grew with the dead volume (2.49 → 2.83 mm at 4.1 mL) and the
/// piston struck the compressor head at 4 m/s; matched by Eq. 4b it turns back just short of
/// the head as the nearly ideal 0.1 mL design does, whatever the dead volume.
#[test]
fn the_matched_start_does_not_deliver_the_dead_volume() {
    let Scenario::Fpc(base) = presets::load("riofrio-barth").unwrap() else {
        panic!("not a free-piston-compressor scenario")
    };
    let mut x0s = Vec::new();
    for dead in [0.1e-6, 1.7e-6, 4.1e-6, 8e-6] {
        let mut s = base.clone();
        s.compressor.dead_volume = freepiston::scenario::quantity::Q::new(dead);
        let run = simulate(&s).unwrap();
        assert!(run.failure.is_none());
        let m = &run.shots[0];
        assert!(
            !m.reached_end && m.stroke_fraction > 0.97,
            "{dead} m³: at {:.4} of the travel, arrival {:?} m/s",
            m.stroke_fraction,
            m.arrival_speed
        );
        // the start satisfies the energy match V_e0 w_e = W_c (Eqs 1, 4a, 4b)
        let md = &run.model;
        let t = s.ambient.temperature.si;
        let p_atm = s.ambient.pressure.si;
        let w_e = freepiston::fpc::expansion_work_per_volume(
            md.combustion_medium.as_ref(),
            &md.products,
            md.combustion_initial.temperature,
            md.target_pressure,
            p_atm,
        ) * (md.dead_e + md.a_e * md.x0);
        let w_c = freepiston::fpc::compressor_work(
            md.air_medium.as_ref(),
            &md.air,
            t,
            p_atm,
            s.reservoir.pressure.si,
            md.compressor_volume_initial(),
            md.dead_c,
        );
        assert!((w_e / w_c - 1.0).abs() < 1e-9, "{w_e} J vs {w_c} J");
        x0s.push(md.x0);
    }
    // more dead volume: less air to deliver, so a smaller charge
    assert!(x0s.windows(2).all(|w| w[1] < w[0]), "{x0s:?}");
}

/// The compressor work of Eqs 4a/4b with a perfect gas: `γ/(γ−1) P_atm V_c0 (x − 1)` less the
/// delivery work the dead volume keeps, `(P_s − P_atm) V_dead`; and a compressor whose
/// compression ratio cannot reach `P_s` compresses into its dead volume only (Eq. 4a to
/// `V_dead`), reaching `P_atm (V_c0/V_dead)^γ`.
#[test]
fn the_compressor_work_keeps_the_dead_volume() {
    use freepiston_gas::{PerfectGas, SpeciesSet};
    let set = SpeciesSet::builtin().subset(&["N2"]).unwrap();
    let g: f64 = 1.4;
    let gas = PerfectGas::new(set, g, 287.0).unwrap();
    let y = [1.0];
    let (t, pa, ps, vc0): (f64, f64, f64, f64) = (298.15, 101_325.0, 653e3, 28.25e-6);
    let x = (ps / pa).powf((g - 1.0) / g);
    for vd in [0.0, 0.1e-6, 4.1e-6] {
        let w = freepiston::fpc::compressor_work(&gas, &y, t, pa, ps, vc0, vd);
        let closed = g / (g - 1.0) * pa * vc0 * (x - 1.0) - (ps - pa) * vd;
        assert!((w / closed - 1.0).abs() < 1e-8, "{vd}: {w} vs {closed}");
    }
    let vd = 20e-6;
    let w = freepiston::fpc::compressor_work(&gas, &y, t, pa, ps, vc0, vd);
    let pd = pa * (vc0 / vd).powf(g);
    let closed = (pd * vd - pa * vc0) / (g - 1.0) - pa * (vc0 - vd);
    assert!((w / closed - 1.0).abs() < 1e-8, "{w} vs {closed}");
    let p = freepiston::fpc::compressor_peak_pressure(&gas, &y, t, pa, vc0, vd);
    assert!((p / pd - 1.0).abs() < 1e-8, "{p} vs {pd}");
}

/// The bench-top prototype's efficient shot: the reservoir pressure rise and efficiencies land
/// near the paper's (222.75 → 235 kPa, η_total 5.10 %, η_invest 39 %, η_sys 1.99 %). The model
/// has no heat loss or leakage, so it is not expected to match closely; the bands below are
/// ±25 % of the published values.
#[test]
fn prototype_shot_is_near_the_published_measurement() {
    let Scenario::Fpc(s) = presets::load("riofrio-barth-experiment").unwrap() else {
        panic!("not a free-piston-compressor scenario")
    };
    let run = simulate(&s).unwrap();
    assert!(run.failure.is_none());
    let m = &run.shots[0];
    // 1.05e-6 kg of propane (Eq. 23 with the Eq. 20 injection pressure)
    assert!(
        (m.fuel_mass / 1.05e-6 - 1.0).abs() < 0.01,
        "{}",
        m.fuel_mass
    );
    let rise = m.reservoir_pressure_cooled - 222.75e3;
    assert!((rise / 12.25e3 - 1.0).abs() < 0.25, "rise {rise} Pa");
    assert!(
        (m.eta_total.unwrap() / 0.0510 - 1.0).abs() < 0.25,
        "{}",
        m.eta_total.unwrap()
    );
    assert!(
        (m.eta_invest.unwrap() / 0.39 - 1.0).abs() < 0.25,
        "{}",
        m.eta_invest.unwrap()
    );
    assert!(m.energy_balance_residual < 1e-6);
}

/// Each event of a shot is recorded once. The full-expansion observer (the combustion chamber's
/// pressure crossing the atmosphere's) changes no state, so the state placed on its root left the
/// root function at round-off of the wrong sign and the next steps found the same root again:
/// the preset's first shot listed 11 full-expansion crossings within 1e-15 s. Now one, and the
/// stroke end's turning point once.
#[test]
fn an_observed_crossing_is_recorded_once() {
    let Scenario::Fpc(s) = presets::load("riofrio-barth").unwrap() else {
        unreachable!()
    };
    let r = simulate(&s).unwrap();
    let (_, o) = r.first.as_ref().expect("a first shot");
    let count = |name: &str| o.events.iter().filter(|e| e.element == name).count();
    assert_eq!(count("full-expansion"), 1, "{:?}", o.events);
    assert_eq!(count("stroke-end"), 1, "{:?}", o.events);
}

/// A spark charge injected below the atmosphere (the prototype at 50 kPa) crosses the
/// atmosphere's pressure upwards as it burns, before the piston is released: that crossing is
/// no full expansion. Full expansion is the first crossing after the peak pressure, so the
/// shot's η_KE · η_PE is its η_total again (Eqs 2, 7 and 24: W_e cancels), as for the preset;
/// taking the upward crossing gave η_KE = 0, no η_PE and η_total 22.9 %.
#[test]
fn full_expansion_is_the_crossing_after_the_peak_pressure() {
    let base = presets::find("riofrio-barth-experiment").unwrap().toml;
    assert!(base.contains("initial_pressure = \"eq20\""));
    let text = base.replacen(
        "initial_pressure = \"eq20\"",
        "initial_pressure = \"50 kPa\"",
        1,
    );
    let (_, m, _) = one_shot(&text);
    let t_fe = m.full_expansion_time.expect("full expansion reached");
    // (the piston is released at 2.59 ms; the charge crosses the atmosphere's pressure upwards
    // at 1.61 ms)
    assert!(t_fe > 2.6e-3, "{t_fe} s");
    let (ke, pe, total) = (m.eta_ke.unwrap(), m.eta_pe.unwrap(), m.eta_total.unwrap());
    // (the same three numbers of one shot: to round-off)
    assert!((ke * pe - total).abs() < 1e-9 * total, "{ke} {pe} {total}");
    assert!(ke > 0.1 && pe > 0.5 && pe <= 1.0, "{ke} {pe}");
}

/// The prototype fired 150 times into its 187 mL reservoir: every shot closes its energy audit
/// below 1e-6 of its energy scale (the issue's bound). With the solver's default accumulator
/// tolerance, scaled by the whole gas mass and so by the large reservoir, the worst shot closed
/// only to 5.3e-6; the compressor's accumulators are now integrated a thousand times tighter
/// (`fpc::ACCUMULATOR_ATOL_FACTOR`; worst shot measured 3.3e-7, and 1.2e-7 since the scale
/// counts the fuel energy each shot's burn released, `fpc::balance`). Every shot keeps its
/// mass too.
#[test]
fn every_shot_of_the_repeated_run_closes_its_audit() {
    let run = simulate(&fpc(presets::find("riofrio-barth-experiment-run")
        .unwrap()
        .toml))
    .unwrap();
    assert!(run.failure.is_none(), "{:?}", run.failure);
    assert_eq!(run.shots.len(), 150);
    for m in &run.shots {
        assert!(
            m.energy_balance_residual < 1e-6,
            "shot {}: {}",
            m.shot,
            m.energy_balance_residual
        );
        // the mass is conserved to the round-off of the accumulated flows
        assert!(m.mass_balance_residual < 1e-12, "shot {}", m.shot);
    }
}

/// The first shot of `preset` with each `(from, to)` line replaced once.
fn edited(preset: &str, edits: &[(&str, &str)]) -> freepiston::fpc::FpcRun {
    let mut text = presets::find(preset).unwrap().toml.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{preset} has no {from:?}");
        text = text.replacen(from, to, 1);
    }
    simulate(&fpc(&text)).unwrap()
}

/// A shot that did not finish reports no efficiency and, without full expansion, no expansion
/// work (`None`, `null` in the summary), and keeps what it measured: a 10 t piston that
/// `simulation.end_time` cut off at 0.8 % of its stroke (it gave η_KE 8.11 %, η_PE and
/// η_total 0 %: the work and the (no) delivery of its first millimetre), and the prototype
/// sparked 1 ms before its end time (7.5 % of its fuel burned; it gave η_KE 1.8e-6 and 0 %).
/// A piston the magnets hold at its start with the charge burned has finished: nothing more
/// can happen, and its 0 % is measured.
#[test]
fn a_shot_that_did_not_finish_reports_no_efficiencies() {
    use freepiston::fpc::Unfinished;
    let unmeasured = |m: &ShotMetrics| {
        [m.eta_ke, m.eta_pe, m.eta_total, m.eta_invest, m.eta_sys]
            .iter()
            .all(Option::is_none)
    };
    let heavy = edited(
        "riofrio-barth",
        &[("mass = \"250 g\"", "mass = \"10000 kg\"")],
    );
    assert!(heavy.failure.is_none(), "{:?}", heavy.failure);
    let m = &heavy.shots[0];
    assert_eq!(m.end_reason, "end-time");
    assert_eq!(heavy.model.unfinished(m), Some(Unfinished::CutOff));
    assert!(unmeasured(m), "{m:?}");
    assert!(!m.full_expansion_reached);
    assert_eq!((m.expansion_work, m.expansion_ratio), (None, None));
    // what it measured is kept: how far it got, the peaks, its (no) delivery, its audit
    assert!(
        m.stroke_fraction > 0.005 && m.stroke_fraction < 0.01,
        "{}",
        m.stroke_fraction
    );
    assert!(m.peak_piston_speed > 0.0 && m.peak_combustion_pressure > 3e6);
    assert_eq!(m.delivered_mass, 0.0);
    assert!(m.energy_audit.combustion_work > 1.0, "{:?}", m.energy_audit);
    assert!(m.energy_balance_residual < 1e-6);

    let late = edited(
        "riofrio-barth-experiment",
        &[("spark_time = \"1 ms\"", "spark_time = \"299 ms\"")],
    );
    assert!(late.failure.is_none(), "{:?}", late.failure);
    let m = &late.shots[0];
    match late.model.unfinished(m) {
        // (the Wiebe burn's first 1 ms of its 4 ms: 1 − exp(−5 (1/4)³) = 7.5 %)
        Some(Unfinished::Unburned { burned }) => {
            assert!((burned - 0.0752).abs() < 1e-3, "{burned}")
        }
        other => panic!("{other:?}"),
    }
    assert!(unmeasured(m), "{m:?}");
    assert_eq!(m.expansion_work, None);

    // held by magnets stronger than the gas: finished, with measured zeros
    let held = edited(
        "riofrio-barth-experiment",
        &[("hold_force = \"40 N\"", "hold_force = \"4000 N\"")],
    );
    let m = &held.shots[0];
    assert_eq!(m.end_reason, "end-time");
    assert_eq!(held.model.unfinished(m), None);
    assert_eq!((m.eta_ke, m.eta_total), (Some(0.0), Some(0.0)));
    assert_eq!(m.expansion_work, Some(0.0));
    // (Eq. 7 without expansion work, Eq. 8 without delivery: undefined, as before)
    assert_eq!((m.eta_pe, m.eta_invest, m.eta_sys), (None, None, None));
}

/// A sweep's or an optimisation's evaluation of a shot that did not finish is a failed case
/// that says why and what to raise (a heavy piston cut off at a quarter of its travel was an
/// "ok" case, and an optimiser minimising the peak speed took it as its feasible optimum);
/// what the shot measured stays in the metrics. A held piston, which has finished, and the
/// preset are not failures.
#[test]
fn an_evaluation_of_an_unfinished_shot_is_a_failed_case() {
    use freepiston::evaluate::evaluate;
    let scenario = |preset: &str, from: &str, to: &str| {
        let text = presets::find(preset).unwrap().toml.to_string();
        assert!(text.contains(from), "{preset} has no {from:?}");
        Scenario::Fpc(fpc(&text.replacen(from, to, 1)))
    };
    let heavy = evaluate(&scenario(
        "riofrio-barth",
        "mass = \"250 g\"",
        "mass = \"10000 kg\"",
    ))
    .unwrap();
    let why = heavy.failure.expect("a cut-off shot is a failed case");
    assert!(
        why.starts_with("shot 1 was cut off by simulation.end_time = 100 ms before its stroke ended (the piston at 0.")
            && why.ends_with("% of the travel), so its figures are of a partial shot; raise simulation.end_time"),
        "{why}"
    );
    assert!(heavy.metrics["peak_piston_speed"] > 0.0);
    assert!(heavy.unmeasured.contains("eta_sys"));
    let late = evaluate(&scenario(
        "riofrio-barth-experiment",
        "spark_time = \"1 ms\"",
        "spark_time = \"299 ms\"",
    ))
    .unwrap();
    let why = late.failure.expect("an unburned shot is a failed case");
    assert!(
        why.contains("with 8 % of its fuel burned") && why.ends_with("past the burn"),
        "{why}"
    );
    let held = evaluate(&scenario(
        "riofrio-barth-experiment",
        "hold_force = \"40 N\"",
        "hold_force = \"4000 N\"",
    ))
    .unwrap();
    assert_eq!(held.failure, None);
    let ok = evaluate(&scenario("riofrio-barth", "", "")).unwrap();
    assert_eq!(ok.failure, None);
}

/// A shot cut off after its full expansion keeps Eq. 2's η_KE, which needs nothing after it:
/// the preset cut off at 10 ms (full expansion at 6.36 ms, stroke end at 20.2 ms) has the
/// preset's W_e and η_KE (to 1e-9: the end time changes no step before full expansion, and the
/// integration's scatter is far below that), and no other efficiency.
#[test]
fn a_shot_cut_off_after_full_expansion_keeps_eta_ke() {
    let full = edited("riofrio-barth", &[]);
    let cut = edited(
        "riofrio-barth",
        &[("end_time = \"100 ms\"", "end_time = \"10 ms\"")],
    );
    let (f, c) = (&full.shots[0], &cut.shots[0]);
    assert_eq!(
        cut.model.unfinished(c),
        Some(freepiston::fpc::Unfinished::CutOff)
    );
    assert!(c.full_expansion_reached);
    let close = |a: Option<f64>, b: Option<f64>| (a.unwrap() / b.unwrap() - 1.0).abs() < 1e-9;
    assert!(close(c.expansion_work, f.expansion_work), "{c:?}");
    assert!(
        close(c.eta_ke, f.eta_ke),
        "{:?} vs {:?}",
        c.eta_ke,
        f.eta_ke
    );
    assert_eq!(
        (c.eta_pe, c.eta_total, c.eta_invest, c.eta_sys),
        (None, None, None, None)
    );
}

/// The run's η_total (Eq. 24 over all shots) is unmeasured where a shot's is: five prototype
/// shots each sparked 1 ms before the end time. Over shots that finished it is
/// `Σ energy_stored / Σ fuel_energy`.
#[test]
fn the_runs_eta_total_is_unmeasured_where_a_shots_is() {
    let late = edited(
        "riofrio-barth-experiment-run",
        &[
            ("spark_time = \"1 ms\"", "spark_time = \"299 ms\""),
            ("shots = 150", "shots = 5"),
        ],
    );
    assert_eq!(late.shots.len(), 5);
    assert!(late.shots.iter().all(|s| s.eta_total.is_none()));
    assert_eq!(late.eta_total(), None);
    let run = edited(
        "riofrio-barth-experiment-run",
        &[("shots = 150", "shots = 3")],
    );
    let fuel: f64 = run.shots.iter().map(|s| s.fuel_energy).sum();
    let stored: f64 = run.shots.iter().map(|s| s.energy_stored).sum();
    assert_eq!(run.eta_total(), Some(stored / fuel));
}

/// A rich charge burns out at `1/φ` of its fuel (the oxygen is used up first): measured against
/// the fuel its oxygen can burn, it counts as burned and its shot as finished. The prototype at
/// φ = 1.3, run to its end time (`until = "end-time"`, 100 ms, past its stroke) reaches the
/// head and stores energy: its efficiencies are measured, its burned share is 1 to the Wiebe
/// burn's completeness (the share measured against all its fuel, 1/1.3 = 0.77, read as an
/// unburned charge and left every efficiency null).
#[test]
fn a_rich_charge_that_burned_out_has_finished() {
    let rich = edited(
        "riofrio-barth-experiment",
        &[
            ("equivalence_ratio = 1.0", "equivalence_ratio = 1.3"),
            ("end_time = \"300 ms\"", "end_time = \"100 ms\""),
            ("until = \"stroke-end\"", "until = \"end-time\""),
        ],
    );
    assert!(rich.failure.is_none(), "{:?}", rich.failure);
    let m = &rich.shots[0];
    let burned = rich.model.burned_fraction(m);
    assert!((burned - 1.0).abs() < 1e-4, "{burned}");
    assert_eq!(rich.model.unfinished(m), None);
    assert!(m.delivered_mass > 0.0 && m.energy_stored > 0.0, "{m:?}");
    assert!(m.eta_total.is_some_and(|e| e > 0.0), "{m:?}");
}

/// A burn shorter than the solver's step is not stepped over. The prototype's 4 ms burn is
/// sparked 1 ms into the shot; burned in 0.1 ms, every stage of the steps around it fell before
/// or after the burn, the error estimate saw nothing and none of the fuel burned (the piston
/// stayed on its magnets; `Network::burn_step_limit` now caps the step after an ignition at the
/// burn's duration). Burned at once (no duration: constant-volume combustion at the spark), the
/// pressure jumps at the spark event, past the magnets' hold, with no sign change of the
/// release root for the root finder to see, and the piston stayed held at 635 N against 40 N
/// (`Network::releases_due`). Both now make the prototype's shot: all the fuel burns and the
/// piston leaves at the 4 ms burn's speed, within 1 % (measured 4.104 against 4.099 m/s: a
/// faster burn does a little more work before the piston moves).
#[test]
fn a_burn_shorter_than_a_step_still_burns_and_releases_the_piston() {
    let base = edited("riofrio-barth-experiment", &[]);
    let v0 = base.shots[0].peak_piston_speed;
    for duration in ["burn_duration = \"0.1 ms\"", "burn_duration = \"0 ms\""] {
        let run = edited(
            "riofrio-barth-experiment",
            &[("burn_duration = \"4 ms\"", duration)],
        );
        assert!(run.failure.is_none(), "{duration}: {:?}", run.failure);
        let m = &run.shots[0];
        let burned = run.model.burned_fraction(m);
        assert!(burned > 0.999, "{duration}: burned {burned}");
        assert!(
            (m.peak_piston_speed / v0 - 1.0).abs() < 0.01,
            "{duration}: {} against {v0} m/s",
            m.peak_piston_speed
        );
        assert!(
            m.eta_ke.is_some_and(|e| e > 0.3),
            "{duration}: {:?}",
            m.eta_ke
        );
    }
}

/// A spark at the start with no burn duration (`spark_time` and `burn_duration` both at their
/// default 0) burns the charge before the first record: the shot's fuel is the fuel that
/// burned then as well (it read 0 mg, with every efficiency null), the audit counts its
/// release, and a piston the magnets hold is released at once (it stayed held at 635 N
/// against 40 N for the whole end time). The shot equals one sparked 10 µs later to the
/// change 10 µs of an all but still piston makes: the same fuel to round-off, the same
/// peak speed within 0.1 % (measured 4.104 m/s both) and η_sys of the burned-start preset's
/// design sparked within 1e-3 (24.25 % both).
#[test]
fn a_spark_at_the_start_with_no_burn_duration_burns_the_fuel_and_releases_the_piston() {
    let late = edited(
        "riofrio-barth-experiment",
        &[
            ("spark_time = \"1 ms\"", "spark_time = \"0.01 ms\""),
            ("burn_duration = \"4 ms\"", "burn_duration = 0"),
        ],
    );
    let now = edited(
        "riofrio-barth-experiment",
        &[
            ("spark_time = \"1 ms\"", "spark_time = \"0 ms\""),
            ("burn_duration = \"4 ms\"", "burn_duration = 0"),
        ],
    );
    let (a, b) = (&late.shots[0], &now.shots[0]);
    assert!(now.failure.is_none(), "{:?}", now.failure);
    assert!(a.fuel_mass > 0.0 && (b.fuel_mass / a.fuel_mass - 1.0).abs() < 1e-12);
    assert!(
        (b.peak_piston_speed / a.peak_piston_speed - 1.0).abs() < 1e-3,
        "{} against {} m/s",
        b.peak_piston_speed,
        a.peak_piston_speed
    );
    assert!(now.model.burned_fraction(b) > 0.999);
    assert!(b.energy_audit.fuel_energy_released > 0.99 * b.fuel_energy);
    assert!(
        b.energy_balance_residual < 1e-6,
        "{}",
        b.energy_balance_residual
    );
    // the burned-start preset sparked at once instead: its fuel counted, its efficiencies
    // measured
    let text = presets::find("riofrio-barth").unwrap().toml;
    let sparked = text.replacen("start = \"burned\"", "start = \"spark\"", 1);
    assert_ne!(sparked, text);
    let run = simulate(&fpc(&sparked)).unwrap();
    let m = &run.shots[0];
    assert!(m.fuel_mass > 2e-7, "{}", m.fuel_mass);
    let eta = m.eta_sys.expect("measured");
    assert!((0.2..0.3).contains(&eta), "{eta}");
}
