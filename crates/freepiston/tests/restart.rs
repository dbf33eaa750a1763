//! Starting the HCCI engine from a saved state (`[restart]`): a run started from the state at
//! the end of a converged run continues the same limit cycle, and a design that stalls from the
//! documented start can reach its own limit cycle from a neighbouring design's state.

use freepiston::evaluate::set_field;
use freepiston::hcci::{simulate, summarize, HcciRun, RunStatus};
use freepiston::scenario::hcci::Restart;
use freepiston::scenario::{presets, HcciScenario};
use freepiston::Scenario;

fn tian(edits: &[(&str, toml::Value)]) -> HcciScenario {
    let mut text = presets::find("tian2009").unwrap().toml.to_string();
    for (p, v) in edits {
        text = set_field(&text, p, v.clone()).unwrap();
    }
    match Scenario::from_toml(&text).unwrap() {
        Scenario::Hcci(s) => *s,
        _ => unreachable!(),
    }
}

/// The preset's converged run and its `[restart]` table.
fn converged_preset() -> (HcciRun, Restart) {
    let r = simulate(&tian(&[])).unwrap();
    assert_eq!(r.status, RunStatus::Converged);
    let net = r.model.network().unwrap();
    let restart = r.restart(&net).expect("a complete cycle");
    (r, restart)
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Restarted from the state that ends the preset's run, the engine is already on its limit
/// cycle: it converges in the shortest run the convergence test allows (five repeating cycles
/// and the last one's next TDC), its figures agree with the original run's, and its audit still
/// closes (the accounting states start from zero, the modes follow from the state).
///
/// Tolerance: both runs report a cycle that passed the convergence test (a change below 1e-3
/// per cycle), and the restarted one is a few cycles further on. The difference is mostly the
/// original run's remaining drift, not integration noise: its last cycles' indicated work
/// still fell by 1.5e-4 per cycle (0.103268, 0.103257, 0.103237 J), and the restart's settles
/// at 0.103231 J (measured: 4.7e-6 on frequency, 4.7e-5 on indicated power). 1e-3 bounds a few
/// cycles of drift below the test's per-cycle tolerance.
#[test]
fn a_restart_from_the_limit_cycle_continues_it() {
    let (r, restart) = converged_preset();
    let net = r.model.network().unwrap();
    let original = summarize(&r, &net);
    let mut s = tian(&[]);
    s.restart = Some(restart);
    let again = simulate(&s).unwrap();
    assert_eq!(again.status, RunStatus::Converged, "{:?}", again.status);
    // cycle 1 already repeats: converged from cycle 2, within the streak and two cycles
    assert_eq!(again.converged_at, Some(2));
    assert!(again.cycles.len() <= s.simulation.converged_cycles + 3);
    assert!(again.cycles.iter().all(|c| c.ignited));
    let sm = summarize(&again, &again.model.network().unwrap());
    for (name, a, b) in [
        ("frequency", sm.frequency_hz, original.frequency_hz),
        (
            "indicated power",
            sm.indicated_power,
            original.indicated_power,
        ),
        ("delivery ratio", sm.delivery_ratio, original.delivery_ratio),
        ("fuel retention", sm.fuel_retention, original.fuel_retention),
    ] {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!(
            rel(a, b) < 1e-3,
            "{name}: {a} after the restart, {b} before"
        );
    }
    assert!(sm.cycle_energy_residual.unwrap() < 1e-6);
    assert!(sm.energy_balance_residual < 1e-6);
    assert!(sm.mass_balance_residual < 1e-10);
    // far fewer evaluations than a start from rest (the start-up and the settling are skipped)
    assert!(again.rhs_evaluations * 2 < r.rhs_evaluations);
}

/// The restart table is part of the scenario: written as TOML it reads back to the same
/// scenario, every state value exactly (the run's state to the last bit).
#[test]
fn a_restart_scenario_reads_back_exactly() {
    let (_, restart) = converged_preset();
    let mut s = tian(&[]);
    s.restart = Some(restart);
    let text = s.to_toml().unwrap();
    let Scenario::Hcci(back) = Scenario::from_toml(&text).unwrap() else {
        panic!("an HCCI scenario");
    };
    assert_eq!(*back, s);
    // and reads: the state's small masses and the tolerance in scientific notation
    // (`1e-7`, not `0.0000001`)
    assert!(!text.contains("0.0000"), "{text}");
    assert!(text.contains("rtol = 1e-7"), "{text}");
}

/// The preset's Annand coefficient uses a mean piston speed of 3.18 m/s from the design
/// (docs/presets/tian2009.md); with the limit cycle's own 2·S·f = 4.83 m/s the heat loss is
/// ~1.34× and the documented start stalls. From the preset's limit-cycle state the same design
/// runs: more heat loss means less work and a lower indicated efficiency than the preset's.
#[test]
fn a_design_that_stalls_from_rest_runs_from_a_neighbours_limit_cycle() {
    let fast = [(
        "cylinder.heat_transfer.mean_piston_speed",
        toml::Value::String("4.83 m/s".into()),
    )];
    let from_rest = simulate(&tian(&fast)).unwrap();
    assert!(
        matches!(from_rest.status, RunStatus::Stalled | RunStatus::Misfire),
        "{:?}",
        from_rest.status
    );
    let (r, restart) = converged_preset();
    let base = summarize(&r, &r.model.network().unwrap());
    let mut s = tian(&fast);
    s.restart = Some(restart);
    let run = simulate(&s).unwrap();
    assert_eq!(run.status, RunStatus::Converged, "{:?}", run.status);
    let sm = summarize(&run, &run.model.network().unwrap());
    assert!(sm.indicated_efficiency.unwrap() < base.indicated_efficiency.unwrap());
    assert!(sm.indicated_power.unwrap() < base.indicated_power.unwrap());
    assert!(sm.cycle_energy_residual.unwrap() < 1e-6);
}

/// A restart table that does not fit the engine, or holds a state its models cannot evaluate,
/// is refused before the run, naming the table and what is wrong.
#[test]
fn a_restart_that_does_not_fit_the_engine_is_refused() {
    let (_, restart) = converged_preset();
    let with = |edit: &dyn Fn(&mut Restart)| {
        let mut r = restart.clone();
        edit(&mut r);
        let mut s = tian(&[]);
        s.restart = Some(r);
        freepiston::hcci::HcciModel::new(&s)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = with(&|r| {
        r.state.remove("body.piston.velocity");
    });
    assert!(
        e.contains("restart.state") && e.contains("lacks body.piston.velocity"),
        "{e}"
    );
    let e = with(&|r| {
        r.state.insert("body.rod.position".into(), 0.0);
    });
    assert!(e.contains("body.rod.position"), "{e}");
    let e = with(&|r| {
        r.state.insert("chamber.cylinder.mass.N2".into(), -1e-9);
    });
    assert!(
        e.contains("restart.state.chamber.cylinder.mass.N2") && e.contains("zero or more"),
        "{e}"
    );
    let e = with(&|r| {
        r.state.insert("body.piston.position".into(), 0.02);
    });
    assert!(e.contains("inside the travel"), "{e}");
    let e = with(&|r| {
        r.state.insert("chamber.crankcase.fresh_mass".into(), 1e-3);
    });
    assert!(
        e.contains("restart.state.chamber.crankcase.fresh_mass") && e.contains("cannot exceed"),
        "{e}"
    );
    let e = with(&|r| {
        r.state.insert("body.reed.position".into(), 0.01);
    });
    assert!(
        e.contains("body.reed.position") && e.contains("retainer"),
        "{e}"
    );
    // on its retainer and moving into it: the impact would be missed at the start
    let e = with(&|r| {
        r.state.insert("body.reed.position".into(), 0.4e-3);
        r.state.insert("body.reed.velocity".into(), 0.5);
    });
    assert!(
        e.contains("restart.state.body.reed.velocity") && e.contains("moving into it"),
        "{e}"
    );
    let e = with(&|r| {
        r.state.insert("body.piston.velocity".into(), 1e6);
    });
    assert!(e.contains("at most 100 m/s"), "{e}");
    // a kilogram of nitrogen in a fraction of a millilitre
    let e = with(&|r| {
        r.state.insert("chamber.cylinder.mass.N2".into(), 1.0);
    });
    assert!(
        e.contains("restart.state.chamber.cylinder.mass.*") && e.contains("100 MPa"),
        "{e}"
    );
    // every species mass zero: no gas to evaluate
    let e = with(&|r| {
        for (k, v) in r.state.iter_mut() {
            if k.starts_with("chamber.cylinder.mass.") || k == "chamber.cylinder.fresh_mass" {
                *v = 0.0;
            }
        }
    });
    assert!(
        e.contains("cannot start from") || e.contains("not positive"),
        "{e}"
    );
    // a held reservoir's engine has no reservoir chamber: a finite one's state does not fit
    let mut finite = tian(&[
        ("reservoir.model", toml::Value::String("finite".into())),
        ("reservoir.volume", toml::Value::String("100 mL".into())),
    ]);
    finite.restart = Some(restart.clone());
    let e = freepiston::hcci::HcciModel::new(&finite)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("lacks chamber.reservoir"), "{e}");
}

/// A skip-fire limit cycle is named as one: with Annand's mean piston speed at 5.5 m/s the
/// engine restarted from the preset's limit cycle settles into a cycle of two oscillations:
/// the fired expansion turns back short of the exhaust port, the burned charge is recompressed
/// without firing, and the rebound from that scavenges. The cycle (trapping to trapping) then
/// spans both oscillations, so its frequency is about half the piston's (measured 163.1 Hz,
/// i.e. ~326 Hz per oscillation: the shorter strokes of the lower-energy cycle are quicker than
/// the preset's 302.9 Hz), and the summary says how many oscillations it holds. The preset's
/// own limit cycle holds one.
#[test]
fn a_skip_fire_cycle_reports_its_two_oscillations() {
    let (r, restart) = converged_preset();
    let base = summarize(&r, &r.model.network().unwrap());
    assert_eq!(base.oscillations_per_cycle, Some(1));
    // the start from rest: several bounces before the first firing, all in cycle 1
    assert!(r.cycles[0].oscillations > 1, "{}", r.cycles[0].oscillations);
    let mut s = tian(&[(
        "cylinder.heat_transfer.mean_piston_speed",
        toml::Value::String("5.5 m/s".into()),
    )]);
    s.restart = Some(restart);
    let run = simulate(&s).unwrap();
    let sm = summarize(&run, &run.model.network().unwrap());
    assert_eq!(sm.oscillations_per_cycle, Some(2), "{:?}", sm.status);
    let f = sm.frequency_hz.unwrap();
    // two oscillations of a piston at 280-340 Hz, the band of the converged designs around the
    // preset (docs/presets/tian2009.md: 293-331 Hz)
    assert!((140.0..170.0).contains(&f), "{f} Hz");
}

/// A state exactly on the exhaust port's edge, moving to close it, is the trapping itself: its
/// charge is armed from the start (the edge's root function is zero there, so no later crossing
/// would arm it) and the engine runs on.
#[test]
fn a_restart_exactly_on_the_port_edge_is_trapped() {
    let (_, mut restart) = converged_preset();
    let s0 = tian(&[]);
    restart.state.insert(
        "body.piston.position".into(),
        s0.cylinder.exhaust_port.open_position.si,
    );
    assert!(restart.state["body.piston.velocity"] < 0.0);
    let mut s = s0;
    s.restart = Some(restart);
    let run = simulate(&s).unwrap();
    assert_eq!(run.status, RunStatus::Converged, "{:?}", run.status);
    assert!(run.cycles[0].ignited);
}

/// The fields a restarted run does not use, as `docs/scenario.md` lists them: the start
/// position and velocity, the compressor's starting pressure, and a finite reservoir's
/// pressure (a held reservoir's pressure is used: it is held); none without `[restart]`.
#[test]
fn the_fields_a_restart_does_not_use_are_named() {
    use freepiston::scenario::fpc::ReservoirModel;
    let mut s = tian(&[]);
    let fields = [
        "piston.initial_position",
        "piston.initial_velocity",
        "compressor.initial_pressure",
        "reservoir.pressure",
        "piston.mass",
        "compressor.bore",
    ];
    assert!(fields.iter().all(|f| s.unused_by_restart(f).is_none()));
    s.restart = Some(Restart {
        source: String::new(),
        state: Default::default(),
    });
    let unused = |s: &HcciScenario| {
        fields
            .iter()
            .filter(|f| s.unused_by_restart(f).is_some())
            .copied()
            .collect::<Vec<_>>()
    };
    assert_eq!(s.reservoir.model, ReservoirModel::Held);
    assert_eq!(unused(&s), &fields[..3]);
    s.reservoir.model = ReservoirModel::Finite;
    assert_eq!(unused(&s), &fields[..4]);
    assert!(s
        .unused_by_restart("reservoir.pressure")
        .unwrap()
        .contains("chamber.reservoir"));
}

/// The preset's documented start as a `[restart]` table (a state every check passes, with no
/// run needed).
fn start_as_restart() -> (HcciScenario, Restart) {
    let s = tian(&[]);
    let net = freepiston::hcci::HcciModel::new(&s)
        .unwrap()
        .network()
        .unwrap();
    let (y, _) = net.initial_state().unwrap();
    let r = Restart {
        source: "the documented start".into(),
        state: net.physical_state(&y),
    };
    (s, r)
}

/// A `[restart]` table lacking one of a chamber's species masses is refused as lacking that
/// state, with the list of the engine's states, not by the value checks that sum the
/// chamber's masses (its fresh charge would then seem to exceed its gas): the names are
/// checked first.
#[test]
fn a_restart_missing_a_species_mass_is_refused_as_missing() {
    let (mut s, mut r) = start_as_restart();
    r.state.remove("chamber.cylinder.mass.O2").unwrap();
    // (without O2 the cylinder's fresh charge is more than its remaining gas: the value check
    // would refuse it, were it run first)
    let gas: f64 = r
        .state
        .iter()
        .filter(|(k, _)| k.starts_with("chamber.cylinder.mass."))
        .map(|(_, v)| v)
        .sum();
    assert!(r.state["chamber.cylinder.fresh_mass"] > gas * (1.0 + 1e-9));
    s.restart = Some(r);
    let e = freepiston::hcci::HcciModel::new(&s)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("`restart.state`: must name exactly this engine's physical state")
            && e.contains("lacks chamber.cylinder.mass.O2 (this engine's state: ")
            && e.contains("chamber.cylinder.fresh_mass, ")
            && !e.contains("cannot exceed"),
        "{e}"
    );
}

/// A chamber energy that gives no temperature is refused naming the field alone in
/// backticks; the masses, which set the energy per unit mass with it, are named in the reason.
#[test]
fn a_restart_energy_without_a_temperature_names_the_field_alone() {
    let (mut s, mut r) = start_as_restart();
    r.state
        .insert("chamber.cylinder.internal_energy".into(), 1e3);
    s.restart = Some(r);
    let e = freepiston::hcci::HcciModel::new(&s)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "`restart.state.chamber.cylinder.internal_energy`: is not a state this engine can \
             start from (or its `restart.state.chamber.cylinder.mass.*`: the energy per unit \
             mass sets the temperature): "
        ),
        "{e}"
    );
}
