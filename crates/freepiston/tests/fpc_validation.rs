//! Scenario validation of the free piston compressor: a burned start's initial pressure
//! `P_e0` must be above atmospheric, as `analyze fpc` requires, instead of running a shot
//! that goes nowhere.

use freepiston::evaluate::set_field;
use freepiston::scenario::presets::{find, PRESETS};
use freepiston::{Scenario, ScenarioError};

/// The `riofrio-barth` preset (a burned start at 3548 kPa) with `path` set to `value`.
fn riofrio_barth_with(path: &str, value: &str) -> Result<Scenario, ScenarioError> {
    preset_with("riofrio-barth", path, value)
}

/// A preset with one field set to a string value, read and validated.
fn preset_with(preset: &str, path: &str, value: &str) -> Result<Scenario, ScenarioError> {
    let base = find(preset).expect("preset").toml;
    let text = set_field(base, path, toml::Value::String(value.into()))?;
    Scenario::from_toml(&text)
}

#[test]
fn a_burned_start_below_atmospheric_is_refused() {
    let e = riofrio_barth_with("combustion.initial_pressure", "50 kPa").unwrap_err();
    match &e {
        ScenarioError::Invalid {
            path,
            value,
            allowed,
        } => {
            assert_eq!(path, "combustion.initial_pressure");
            assert_eq!(value, "50 kPa");
            assert!(
                allowed.contains("above the ambient pressure") && allowed.contains("101.3"),
                "{allowed}"
            );
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    }
    // exactly atmospheric is refused too; just above it is accepted
    assert!(riofrio_barth_with("combustion.initial_pressure", "101.325 kPa").is_err());
    assert!(riofrio_barth_with("combustion.initial_pressure", "102 kPa").is_ok());
}

#[test]
fn the_bound_follows_the_ambient_pressure() {
    let base = find("riofrio-barth").expect("preset").toml;
    let text = set_field(
        base,
        "combustion.initial_pressure",
        toml::Value::String("90 kPa".into()),
    )
    .unwrap();
    let text = set_field(
        &text,
        "ambient.pressure",
        toml::Value::String("80 kPa".into()),
    )
    .unwrap();
    assert!(Scenario::from_toml(&text).is_ok());
    let text = set_field(
        &text,
        "ambient.pressure",
        toml::Value::String("95 kPa".into()),
    )
    .unwrap();
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("combustion.initial_pressure") && e.contains("95 kPa"),
        "{e}"
    );
}

#[test]
fn every_preset_still_loads() {
    for p in PRESETS {
        Scenario::from_toml(p.toml).unwrap_or_else(|e| panic!("{}: {e}", p.name));
    }
}

/// A reservoir below the ambient pressure is refused by name (it ran, and printed a negative
/// stored energy and η_sys = −31 %); at the ambient pressure it is accepted with a given start
/// position (the shot then pumps into the atmosphere).
#[test]
fn a_reservoir_below_the_ambient_pressure_is_refused() {
    let e = riofrio_barth_with("reservoir.pressure", "50 kPa")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("reservoir.pressure") && e.contains("at least the ambient pressure"),
        "{e}"
    );
    let given = set_field(
        find("riofrio-barth").expect("preset").toml,
        "piston.initial_position",
        toml::Value::String("5 mm".into()),
    )
    .unwrap();
    let at_ambient = set_field(
        &given,
        "reservoir.pressure",
        toml::Value::String("101.325 kPa".into()),
    )
    .unwrap();
    assert!(Scenario::from_toml(&at_ambient).is_ok());
}

/// A matched start against a reservoir at the ambient pressure, held or finite, is refused by
/// name with the value and the ambient pressure: compressing air to the ambient pressure takes
/// no work, so the match has no root, and the shot ran from x0 = 0 to η_invest = −4.5e17 %
/// with status "ok". Just above the ambient pressure the match has its root and is accepted.
#[test]
fn a_matched_start_into_the_atmosphere_is_refused() {
    let check = |e: ScenarioError| match e {
        ScenarioError::Invalid {
            path,
            value,
            allowed,
        } => {
            assert_eq!(path, "reservoir.pressure");
            assert_eq!(value, "101.3 kPa");
            assert!(
                allowed.contains("above the ambient pressure (ambient.pressure = 101.3 kPa)")
                    && allowed.contains("matched start"),
                "{allowed}"
            );
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    };
    check(riofrio_barth_with("reservoir.pressure", "101.325 kPa").unwrap_err());
    let base = find("riofrio-barth").expect("preset").toml;
    let finite = set_field(
        base,
        "reservoir.model",
        toml::Value::String("finite".into()),
    )
    .unwrap();
    let finite = set_field(
        &finite,
        "reservoir.volume",
        toml::Value::String("1 L".into()),
    )
    .unwrap();
    let at_ambient = set_field(
        &finite,
        "reservoir.pressure",
        toml::Value::String("101.325 kPa".into()),
    )
    .unwrap();
    check(Scenario::from_toml(&at_ambient).unwrap_err());
    // the bound is the scenario's own ambient pressure
    let text = set_field(
        &at_ambient,
        "ambient.pressure",
        toml::Value::String("95 kPa".into()),
    )
    .unwrap();
    assert!(Scenario::from_toml(&text).is_ok());
    // just above the atmosphere the match solves and the shot's energy audit closes
    let Scenario::Fpc(s) = riofrio_barth_with("reservoir.pressure", "102 kPa").unwrap() else {
        panic!()
    };
    let run = freepiston::fpc::simulate(&s).unwrap();
    assert!(run.failure.is_none(), "{:?}", run.failure);
    assert!(run.model.x0 > 1e-6, "x0 = {}", run.model.x0);
    assert!(run.shots[0].energy_balance_residual < 1e-6);
    // without a compressor there is nothing to match: that is what the refusal names, not the
    // reservoir's pressure
    let no_compressor = set_field(
        &at_ambient,
        "compressor.enabled",
        toml::Value::Boolean(false),
    )
    .unwrap();
    let e = Scenario::from_toml(&no_compressor)
        .and_then(|s| match s {
            Scenario::Fpc(s) => freepiston::fpc::FpcModel::new(&s).map(|_| ()),
            _ => panic!(),
        })
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("compressor") && !e.contains("reservoir.pressure"),
        "{e}"
    );
}

/// Each keyword belongs to its field: `"flame"` for the start position, or `"matched"` for
/// the temperature, ran as the other field's keyword. They are refused, naming what the field
/// takes; the preset's own keywords still read, and a misspelt one names the right keyword.
#[test]
fn a_keyword_of_another_field_is_refused() {
    for (path, word, takes) in [
        (
            "piston.initial_position",
            "flame",
            "a length (e.g. \"7 mm\") or \"matched\"",
        ),
        ("piston.initial_position", "eq20", "or \"matched\""),
        ("combustion.initial_temperature", "matched", "or \"flame\""),
        ("combustion.initial_pressure", "flame", "or \"eq20\""),
    ] {
        let e = riofrio_barth_with(path, word).unwrap_err().to_string();
        assert!(
            e.contains(path) && e.contains("another field's keyword") && e.contains(takes),
            "{path} = {word}: {e}"
        );
    }
    assert!(riofrio_barth_with("piston.initial_position", "matched").is_ok());
    assert!(riofrio_barth_with("combustion.initial_temperature", "flame").is_ok());
    let e = riofrio_barth_with("piston.initial_position", "match")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("(expected e.g. \"7 mm\")")
            && e.contains("or \"matched\"")
            && !e.contains("eq20"),
        "{e}"
    );
}

/// A value of the wrong TOML type is explained in a designer's words (a number in quotes, a
/// fraction where a count is wanted), naming the field and the value, never Rust's `f64`.
#[test]
fn a_value_of_the_wrong_type_is_explained_without_rust_type_names() {
    let base = find("tian2009").unwrap().toml;
    for (from, to, path, want) in [
        (
            "equivalence_ratio = 0.75",
            "equivalence_ratio = \"1.0\"",
            "`carburettor.equivalence_ratio` = \"1.0\"",
            "expected a plain number, without quotes (e.g. equivalence_ratio = 1)",
        ),
        // a plain-number field given its own unit, or a percentage: the bare number it means
        (
            "density = 7850.0",
            "density = \"7850 kg/m^3\"",
            "`crankcase.reed.density` = \"7850 kg/m^3\"",
            "expected a plain number in kg/m^3, without quotes (e.g. density = 7850)",
        ),
        (
            "oil_sealing = 0.3",
            "oil_sealing = \"30 %\"",
            "`cylinder.leakage.oil_sealing` = \"30 %\"",
            "expected a plain number, without quotes (e.g. oil_sealing = 0.3)",
        ),
        (
            "max_cycles = 200",
            "max_cycles = \"20\"",
            "`simulation.max_cycles` = \"20\"",
            "expected a whole number, without quotes",
        ),
        (
            "max_cycles = 200",
            "max_cycles = 20.5",
            "`simulation.max_cycles` = 20.5",
            "expected a whole number (e.g. 20)",
        ),
    ] {
        assert!(base.contains(from), "the preset no longer has {from}");
        let e = Scenario::from_toml(&base.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(path) && e.contains(want), "{to}: {e}");
        assert!(
            !e.contains("f64") && !e.contains("u32") && !e.contains("usize"),
            "{e}"
        );
    }
    // a number or a boolean for a named choice: its names (toml said only "wanted string or
    // table")
    let rb = find("riofrio-barth").unwrap().toml;
    for (text, from, to, want) in [
        (
            rb,
            "model = \"held\"",
            "model = 1.0",
            "`reservoir.model`: expected one of held, finite, in quotes (e.g. model = \"held\")",
        ),
        (
            rb,
            "until = \"stroke-end\"",
            "until = true",
            "`simulation.until`: expected one of stroke-end, end-time, in quotes",
        ),
        (
            base,
            "gas = \"nasa7\"",
            "gas = 7",
            "expected one of nasa7, perfect, in quotes (e.g. gas = \"nasa7\")",
        ),
    ] {
        assert!(text.contains(from), "the preset no longer has {from}");
        let e = Scenario::from_toml(&text.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{to}: {e}");
    }
}

/// A gas temperature beyond the thermodynamic data (NASA-7 to 6000 K) is refused by name with
/// the limit, instead of failing at t = 0 with an all-zero summary; an infinite pressure is
/// refused as not finite.
#[test]
fn a_temperature_beyond_the_gas_data_and_an_infinite_pressure_are_refused() {
    let e = riofrio_barth_with("combustion.initial_temperature", "10000 K")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("combustion.initial_temperature")
            && e.contains("10000 K")
            && e.contains("between 200 K and 6000 K"),
        "{e}"
    );
    assert!(riofrio_barth_with("combustion.initial_temperature", "2906 K").is_ok());
    // a burned charge colder than the NASA-7 fits expanded below its data (at 20–50 K it ran
    // into the temperature solve's 20 K floor and then a negative volume)
    let e = riofrio_barth_with("combustion.initial_temperature", "50 K")
        .unwrap_err()
        .to_string();
    assert!(e.contains("between 200 K and 6000 K"), "{e}");
    assert!(riofrio_barth_with("combustion.initial_temperature", "200 K").is_ok());
    // the air, an unburned charge and a reservoir's gas are at rest before the run: an
    // ambient of 10 K failed at t = 0 naming a chamber, one of 6000 K as a flame temperature
    // out of the gas data; both are refused by name with the range
    for (path, value, range) in [
        ("ambient.temperature", "10 K", "between 200 K and 1000 K"),
        ("ambient.temperature", "6000 K", "between 200 K and 1000 K"),
        (
            "reservoir.temperature",
            "6000 K",
            "between 200 K and 1500 K",
        ),
        // (just beyond the limit, shown with every digit, not rounded onto it)
        (
            "ambient.temperature",
            "1000.1 K",
            "= 1000.1 K: must lie between 200 K and 1000 K",
        ),
    ] {
        let e = riofrio_barth_with(path, value).unwrap_err().to_string();
        assert!(e.contains(path) && e.contains(range), "{path} {value}: {e}");
    }
    let e = preset_with(
        "riofrio-barth-experiment",
        "combustion.charge_temperature",
        "10 K",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("combustion.charge_temperature") && e.contains("between 200 K and 1000 K"),
        "{e}"
    );
    let base = find("riofrio-barth").expect("preset").toml;
    let text = set_field(
        base,
        "combustion.initial_pressure",
        toml::Value::Float(f64::INFINITY),
    )
    .unwrap();
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("finite"), "{e}");
}

/// A quoted number without a unit is refused for a dimensional field (`mass = "250"` was
/// read as 250 kg where grams were likely meant), pointing to the unit or to the bare SI
/// number; the bare number is still read in SI.
#[test]
fn a_quoted_number_without_a_unit_is_refused() {
    let e = riofrio_barth_with("piston.mass", "250")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("piston.mass")
            && e.contains("\"250\" has no unit")
            && e.contains("(e.g. \"250 g\")")
            && e.contains("or write a bare number (without quotes) in kg: 0.25 for \"250 g\""),
        "{e}"
    );
    // the same for a field that also takes a keyword
    let e = riofrio_barth_with("piston.initial_position", "0.0025")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("has no unit") && e.contains("or \"matched\""),
        "{e}"
    );
    let base = find("riofrio-barth").expect("preset").toml;
    let text = set_field(base, "piston.mass", toml::Value::Float(0.25)).unwrap();
    assert!(Scenario::from_toml(&text).is_ok());
}

/// A spark set at or after the end of the shot is refused: the shot would end unburned, with
/// every result zero.
#[test]
fn a_spark_after_the_end_time_is_refused() {
    let e = preset_with("riofrio-barth-experiment", "combustion.spark_time", "1 s")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("combustion.spark_time")
            && e.contains("1 s")
            && e.contains("simulation.end_time"),
        "{e}"
    );
}

/// A charge whose flame temperature leaves the gas data (pure oxygen as the oxidiser) is
/// refused with the cause and what to change, not only the temperature solve's message.
#[test]
fn a_charge_burning_beyond_the_gas_data_is_explained() {
    let s = riofrio_barth_with("ambient.air", "O2:1.0").unwrap();
    let Scenario::Fpc(f) = s else { unreachable!() };
    let e = freepiston::fpc::FpcModel::new(&f)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("ambient.air = \"O2:1.0\"")
            && e.contains("adiabatic flame temperature")
            && e.contains("dilute the air with N2"),
        "{e}"
    );
}

/// `combustion.initial_temperature` on a spark start was silently ignored; it is refused with
/// the field a spark start does use.
#[test]
fn an_initial_temperature_on_a_spark_start_is_refused() {
    let e = preset_with(
        "riofrio-barth-experiment",
        "combustion.initial_temperature",
        "300 K",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("combustion.initial_temperature")
            && e.contains("burned start only")
            && e.contains("combustion.charge_temperature"),
        "{e}"
    );
}

/// The model of a preset with one field set (the scenario reads, the model may refuse it).
fn model_with(preset: &str, path: &str, value: &str) -> Result<(), ScenarioError> {
    match preset_with(preset, path, value)? {
        Scenario::Fpc(f) => freepiston::fpc::FpcModel::new(&f).map(|_| ()),
        Scenario::Hcci(h) => freepiston::hcci::HcciModel::new(&h).map(|_| ()),
    }
}

/// A pressure unit typo (`"3548 MPa"`) ran silently; chamber, charge and reservoir pressures
/// above 100 MPa (the limit of `analyze fpc`, where the ideal gas fails) are refused by name.
#[test]
fn pressures_above_100_mpa_are_refused() {
    for (preset, path) in [
        ("riofrio-barth", "combustion.initial_pressure"),
        ("riofrio-barth-experiment", "combustion.target_pressure"),
        ("riofrio-barth", "reservoir.pressure"),
    ] {
        let e = preset_with(preset, path, "3548 MPa")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(path) && e.contains("3.548 GPa") && e.contains("at most 100 MPa"),
            "{e}"
        );
    }
    // 100 MPa itself is allowed
    assert!(riofrio_barth_with("combustion.initial_pressure", "100 MPa").is_ok());
    // a valve's cracking pressure, and the HCCI compressor's pressures, likewise
    for (preset, path) in [
        ("riofrio-barth", "combustion.intake_valve.cracking_pressure"),
        ("tian2009", "reservoir.pressure"),
        ("tian2009", "compressor.initial_pressure"),
    ] {
        let e = preset_with(preset, path, "2.3 GPa")
            .unwrap_err()
            .to_string();
        assert!(e.contains(path) && e.contains("at most 100 MPa"), "{e}");
    }
}

/// `ambient.air` takes mole fractions: parts that do not sum to 1 (within 1e-3) are refused
/// with their sum, for both kinds of scenario; a sum within rounding is accepted.
#[test]
fn air_fractions_that_do_not_sum_to_one_are_refused() {
    for preset in ["riofrio-barth", "tian2009"] {
        let e = model_with(preset, "ambient.air", "N2:0.79, O2:0.20")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ambient.air") && e.contains("sum to 0.990000") && e.contains("mole"),
            "{preset}: {e}"
        );
    }
    assert!(model_with("riofrio-barth", "ambient.air", "N2:0.7905, O2:0.2100").is_ok());
    // relative amounts, Cantera's convention, are normalised
    assert!(model_with("riofrio-barth", "ambient.air", "O2:1, N2:3.76").is_ok());
    // an air without oxygen is the air's fault, not the fuel's
    for preset in ["riofrio-barth", "tian2009"] {
        let e = model_with(preset, "ambient.air", "N2:1")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ambient.air") && e.contains("no O2"),
            "{preset}: {e}"
        );
    }
    assert!(model_with("riofrio-barth", "ambient.air", "dry-air").is_ok());
}

/// Messages give lengths to 4 significant digits (`19.05 mm`, not `19.049999999999997 mm`),
/// and a viscous friction of the wrong kind names its own unit (N·s/m), not the mass flow
/// rate that shares its dimension.
#[test]
fn messages_name_lengths_and_the_damping_unit_readably() {
    let base = find("riofrio-barth").expect("preset").toml;
    let text = base.replace(
        "area = \"2.85 cm^2\"",
        "bore = \"0.75 in\"\nrod_diameter = \"0.75 in\"",
    );
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("= 19.05 mm") && e.contains("smaller than the bore (19.05 mm)"),
        "{e}"
    );
    let e = riofrio_barth_with("piston.viscous_friction", "5 N")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"5 N\" is a force, expected a damping coefficient in N·s/m"),
        "{e}"
    );
    assert!(!e.contains("mass flow"), "{e}");
    // a quoted bare number: the bare-number reading is named in the field's own unit
    let e = riofrio_barth_with("piston.viscous_friction", "1.5")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("or write a bare number (without quotes) in N·s/m")
            && !e.contains("kg/s")
            && !e.contains("1.5 for"),
        "{e}"
    );
}

/// A Celsius temperature below absolute zero is refused as written ("-300 degC", which is
/// -26.85 K), not as the kelvin value it converts to ("-26.85 K: must be greater than zero",
/// an input nobody gave).
#[test]
fn a_celsius_temperature_below_absolute_zero_is_refused_as_written() {
    let e = riofrio_barth_with("ambient.temperature", "-300 degC").unwrap_err();
    let t = e.to_string();
    assert!(
        t.contains("ambient.temperature")
            && t.contains("\"-300 degC\" is -26.85 K, below absolute zero"),
        "{t}"
    );
    assert!(!t.contains("-26.85 K: must be"), "{t}");
}

/// A shot whose energy balance does not close (above `ENERGY_RESIDUAL_LIMIT`) fails with
/// `SimError::EnergyBalance`, its metrics kept: the degenerate start a matched solve against
/// the atmosphere converged to (x0 = 5e-14 m, given) closed only to 1.2e-2 and was reported
/// as a run without failure. The preset itself closes far below the limit.
#[test]
fn a_shot_whose_energy_balance_does_not_close_fails() {
    let text = set_field(
        find("riofrio-barth").expect("preset").toml,
        "piston.initial_position",
        toml::Value::String("5e-14 m".into()),
    )
    .unwrap();
    let text = set_field(
        &text,
        "reservoir.pressure",
        toml::Value::String("101.325 kPa".into()),
    )
    .unwrap();
    let Scenario::Fpc(s) = Scenario::from_toml(&text).unwrap() else {
        panic!()
    };
    let run = freepiston::fpc::simulate(&s).unwrap();
    let r = run.shots[0].energy_balance_residual;
    assert!(r > freepiston::fpc::ENERGY_RESIDUAL_LIMIT, "{r}");
    match &run.failure {
        Some(freepiston::SimError::EnergyBalance { residual, .. }) => assert_eq!(*residual, r),
        other => panic!("expected an energy-balance failure, got {other:?}"),
    }
    let Scenario::Fpc(s) = Scenario::from_toml(find("riofrio-barth").unwrap().toml).unwrap() else {
        panic!()
    };
    let run = freepiston::fpc::simulate(&s).unwrap();
    assert!(run.failure.is_none(), "{:?}", run.failure);
}

/// A charge that burns while the piston is all but still (the prototype sparked 1 ms before its
/// end time, at the loosest accepted rtol, 1e-6) closes its audit against the energy its burn
/// released: its closing error of 7.6e-7 J was measured against the 1.9e-4 J of the balance's
/// terms alone (the burn moves its 3.66 J inside the formation-inclusive internal energy) and
/// failed the shot with 4.1e-3; with the released energy in the scale it is 2.1e-7, and the
/// shot is reported (as unfinished: cut off before its charge had burned). The bound, 1e-6, is
/// the one the tests hold every shot's audit to.
#[test]
fn a_burn_with_the_piston_at_rest_closes_against_the_energy_it_released() {
    let text = find("riofrio-barth-experiment").unwrap().toml;
    let text = set_field(
        text,
        "combustion.spark_time",
        toml::Value::String("299 ms".into()),
    )
    .unwrap();
    let text = set_field(&text, "simulation.rtol", toml::Value::Float(1e-6)).unwrap();
    let Scenario::Fpc(s) = Scenario::from_toml(&text).unwrap() else {
        panic!()
    };
    let run = freepiston::fpc::simulate(&s).unwrap();
    assert!(run.failure.is_none(), "{:?}", run.failure);
    let m = &run.shots[0];
    let a = &m.energy_audit;
    assert!(a.fuel_energy_released > 3.0, "{a:?}");
    assert!(
        m.energy_balance_residual < 1e-6,
        "{}",
        m.energy_balance_residual
    );
    // (the closing error itself is as small against the released energy)
    assert!(a.residual.abs() < 1e-6 * a.fuel_energy_released, "{a:?}");
    assert!(matches!(
        run.model.unfinished(m),
        Some(freepiston::fpc::Unfinished::Unburned { .. })
    ));
}

/// `simulation.rtol` is accepted up to 1e-6 (`RTOL_RANGE`): at 1e-3 the preset's shot reached
/// the compressor head (η_sys 17.32 % against 15.96 %), at 1e-5 η_sys was already 0.19 % off.
/// At the limit the preset's η_sys stays within 1e-4 of the default's and its audit within
/// 1e-6; above it the field is refused by name, with the range.
#[test]
fn simulation_rtol_is_accepted_up_to_where_the_results_hold() {
    assert_eq!(freepiston::scenario::fpc::RTOL_RANGE, (1e-13, 1e-6));
    let run = |rtol: f64| {
        let text = set_field(
            find("riofrio-barth").unwrap().toml,
            "simulation.rtol",
            toml::Value::Float(rtol),
        )?;
        match Scenario::from_toml(&text)? {
            Scenario::Fpc(s) => Ok(freepiston::fpc::simulate(&s).unwrap()),
            _ => unreachable!(),
        }
    };
    let default = run(1e-9).unwrap();
    let loose = run(1e-6).unwrap();
    assert!(loose.failure.is_none(), "{:?}", loose.failure);
    let eta = |r: &freepiston::fpc::FpcRun| r.shots[0].eta_sys.unwrap();
    assert!(
        (eta(&loose) / eta(&default) - 1.0).abs() < 1e-4,
        "{} vs {}",
        eta(&loose),
        eta(&default)
    );
    assert!(loose.shots[0].energy_balance_residual < 1e-6);
    for refused in [3e-6, 1e-5, 1e-3] {
        match run(refused).unwrap_err() {
            ScenarioError::Invalid { path, allowed, .. } => {
                assert_eq!(path, "simulation.rtol");
                assert!(allowed.contains("must lie in [1e-13, 1e-6]"), "{allowed}");
            }
            other => panic!("{other:?}"),
        }
    }
}

/// A held reservoir with a volume is refused showing the volume given and the two ways out
/// (the HCCI scenario says the same, `tests/hcci.rs`).
#[test]
fn a_held_reservoir_with_a_volume_shows_it() {
    let e = riofrio_barth_with("reservoir.volume", "100 mL")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "`reservoir.volume` = 100 mL: a held reservoir has no volume (remove it, or set \
         reservoir.model = \"finite\")"
    );
}

/// A perfect gas's constants on a NASA-7 gas are refused, as `combustion.gamma` is: they
/// were accepted and silently ignored (the results were the preset's).
#[test]
fn perfect_gas_constants_on_a_nasa7_gas_are_refused() {
    let e = riofrio_barth_with("combustion.gas_constant", "100 J/(kg K)")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("combustion.gas_constant") && e.contains("only with gas = \"perfect\""),
        "{e}"
    );
    let base = find("riofrio-barth").expect("preset").toml;
    let text = set_field(base, "compressor.gamma", toml::Value::Float(1.3)).unwrap();
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("compressor.gamma") && e.contains("only with gas = \"perfect\""),
        "{e}"
    );
    // with the perfect gas they are taken
    let text = set_field(
        base,
        "compressor.gas",
        toml::Value::String("perfect".into()),
    )
    .unwrap();
    let text = set_field(&text, "compressor.gamma", toml::Value::Float(1.3)).unwrap();
    assert!(Scenario::from_toml(&text).is_ok());
}

/// A damping coefficient out of range is shown in N s/m, its documented unit (the compressor
/// showed the `kg/s` of its dimension; the HCCI engine already said N s/m).
#[test]
fn a_negative_viscous_friction_is_shown_in_its_unit() {
    let e = riofrio_barth_with("piston.viscous_friction", "-0.001 N s/m")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`piston.viscous_friction` = -0.001 N s/m: must be zero or greater"),
        "{e}"
    );
}

/// A preset with one field set to any TOML value, read and validated: the error's text.
fn refused_with(preset: &str, path: &str, value: toml::Value) -> String {
    let base = find(preset).expect("preset").toml;
    let text = set_field(base, path, value).unwrap();
    Scenario::from_toml(&text)
        .err()
        .unwrap_or_else(|| panic!("{preset}: {path} was accepted"))
        .to_string()
}

/// A discharge coefficient below the flow model's bound (1e-6) is refused up front by its
/// field: 1e-30 passed the scenario's (0, 1] and failed the run from inside the model, without
/// the field ("check valve \"intake\": `discharge_coefficient` = 0.000…001 is not allowed").
#[test]
fn a_discharge_coefficient_below_the_models_bound_is_refused_by_its_field() {
    for path in [
        "combustion.intake_valve.discharge_coefficient",
        "compressor.inlet_valve.discharge_coefficient",
        "compressor.delivery_valve.discharge_coefficient",
    ] {
        let e = refused_with("riofrio-barth", path, toml::Value::Float(1e-30));
        assert!(
            e.starts_with(&format!("`{path}` = 1e-30: must lie between 1e-6 and 1")),
            "{e}"
        );
        // the bound itself builds the network
        let base = find("riofrio-barth").unwrap().toml;
        let ok = set_field(base, path, toml::Value::Float(1e-6)).unwrap();
        Scenario::from_toml(&ok).unwrap().check().unwrap();
    }
}

/// The end time has a lower bound: 1e-30 s passed and failed inside the solver ("Stop time is
/// at the current state time"); one in µs for ms is asked about. A spark still must come
/// before it.
#[test]
fn an_end_time_too_short_for_a_shot_is_refused() {
    let e = riofrio_barth_with("simulation.end_time", "1e-30 s")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "`simulation.end_time` = 1e-30 s: must be at least 100 µs (a shot takes milliseconds"
        ) && !e.contains("meant"),
        "{e}"
    );
    let e = riofrio_barth_with("simulation.end_time", "5 us")
        .unwrap_err()
        .to_string();
    assert!(e.contains("a unit typo, 5 ms meant?"), "{e}");
    assert!(riofrio_barth_with("simulation.end_time", "100 us").is_ok());
    let e = preset_with("riofrio-barth-experiment", "simulation.end_time", "0.5 ms")
        .unwrap_err()
        .to_string();
    assert!(e.contains("combustion.spark_time"), "{e}");
}

/// A negative count names the field, the value and the range (it was serde's "invalid value:
/// integer `-1`, expected usize").
#[test]
fn a_negative_count_is_refused_with_its_range() {
    let e = refused_with(
        "riofrio-barth",
        "simulation.shots",
        toml::Value::Integer(-1),
    );
    assert_eq!(
        e,
        "`simulation.shots` = -1: must lie in [1, 10000] (a whole number)"
    );
    let e = refused_with(
        "riofrio-barth",
        "simulation.max_steps",
        toml::Value::Integer(-5),
    );
    assert_eq!(
        e,
        "`simulation.max_steps` = -5: must be a whole number, at least 10"
    );
    let e = refused_with(
        "riofrio-barth",
        "simulation.max_steps",
        toml::Value::Integer(5),
    );
    assert_eq!(
        e,
        "`simulation.max_steps` = 5: must be a whole number, at least 10"
    );
}

/// The compressor's geometric fields that had only a lower bound have an upper one too, and a
/// unit typo is asked about.
#[test]
fn the_compressors_geometry_is_bounded_both_ways() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "riofrio-barth",
            "piston.stroke",
            "101.6 m",
            "101.6 mm meant?",
        ),
        (
            "riofrio-barth",
            "piston.stroke",
            "0.1 mm",
            "must lie between 1 mm and 2 m",
        ),
        (
            "riofrio-barth",
            "combustion.area",
            "5.07 m^2",
            "must lie between 1 mm^2 and 1 m^2",
        ),
        (
            "riofrio-barth-experiment",
            "combustion.bore",
            "0.75 mm",
            "must lie between 1 mm and 1 m",
        ),
        (
            "riofrio-barth-experiment",
            "compressor.bore",
            "19 m",
            "19 mm meant?",
        ),
        (
            "riofrio-barth",
            "combustion.dead_volume",
            "1 L",
            "must be at most 515.1 mL (10 times the swept volume A_e · piston.stroke = 51.51 mL",
        ),
        (
            "riofrio-barth",
            "compressor.dead_volume",
            "1 uL",
            "1 mL meant?",
        ),
        (
            "riofrio-barth",
            "compressor.dead_volume",
            "1 L",
            "cannot deliver",
        ),
        (
            "riofrio-barth",
            "combustion.intake_valve.area",
            "30 m^2",
            "the presets' are 2 to 100 mm^2",
        ),
        (
            "riofrio-barth-experiment",
            "reservoir.volume",
            "186.6 m^3",
            "186.6 L meant?",
        ),
        (
            "riofrio-barth-experiment",
            "reservoir.volume",
            "1 uL",
            "model = \"held\"",
        ),
        (
            "riofrio-barth",
            "magnets.decay_length",
            "2 m",
            "must lie between 1 µm and 1 m",
        ),
        (
            "riofrio-barth",
            "magnets.decay_length",
            "1 km",
            "1 m meant?",
        ),
    ];
    for &(preset, path, value, want) in cases {
        let e = preset_with(preset, path, value).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("`{path}` = ")) && e.contains(want),
            "{preset}: {e}"
        );
    }
}

/// A table given for a named choice is said to be one (it was shown as the name of its key).
#[test]
fn a_table_for_a_named_choice_is_said_to_be_one() {
    let mut t = toml::Table::new();
    t.insert("x".into(), toml::Value::Integer(1));
    for (path, names) in [
        ("reservoir.model", "one of held, finite"),
        ("combustion.gas", "one of nasa7, perfect"),
        ("combustion.start", "one of burned, spark"),
        ("simulation.until", "one of stroke-end, end-time"),
    ] {
        let e = refused_with("riofrio-barth", path, toml::Value::Table(t.clone()));
        assert!(
            e.starts_with(&format!(
                "`{path}` = {{ x = 1 }}: a table was given where a name is expected: {names}"
            )),
            "{e}"
        );
    }
}
