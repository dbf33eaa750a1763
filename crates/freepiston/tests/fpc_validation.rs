//! Scenario validation of the free piston compressor: a burned start's initial pressure
//! `P_e0` must be above atmospheric, as `analyze fpc` requires, instead of running a shot
//! that goes nowhere.

use freepiston::evaluate::set_field;
use freepiston::scenario::presets::{find, PRESETS};
use freepiston::{Scenario, ScenarioError};

/// The `riofrio-barth` preset (a burned start at 3548 kPa) with `path` set to `value`.
fn riofrio_barth_with(path: &str, value: &str) -> Result<Scenario, ScenarioError> {
    let base = find("riofrio-barth").expect("preset").toml;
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
