//! A missing field is named with the form it takes: the field as the preset of its kind writes
//! it (with its unit), a missing table as that preset's table, and a field that another field
//! makes required with that condition.

use freepiston::scenario::presets::find;
use freepiston::Scenario;

/// The error of `preset` with the field at the dotted `path` removed (and `set` applied).
fn without(preset: &str, path: &str, set: &[(&str, toml::Value)]) -> String {
    let mut doc: toml::Table = find(preset).unwrap().toml.parse().unwrap();
    for (p, v) in set {
        let (parent, leaf) = p.rsplit_once('.').unwrap();
        let mut t = &mut doc;
        for k in parent.split('.') {
            t = t.get_mut(k).and_then(toml::Value::as_table_mut).unwrap();
        }
        t.insert(leaf.to_string(), v.clone());
    }
    let (parent, leaf) = path.rsplit_once('.').unwrap_or(("", path));
    let mut t = &mut doc;
    for k in parent.split('.').filter(|k| !k.is_empty()) {
        t = t.get_mut(k).and_then(toml::Value::as_table_mut).unwrap();
    }
    assert!(t.remove(leaf).is_some(), "{path} is in {preset}");
    Scenario::from_toml(&toml::to_string(&doc).unwrap())
        .unwrap_err()
        .to_string()
}

#[test]
fn a_missing_field_shows_the_form_it_takes() {
    assert_eq!(
        without("tian2009", "piston.mass", &[]),
        "missing field `piston.mass` (e.g. mass = \"5 g\" in the tian2009 preset)"
    );
    assert_eq!(
        without("tian2009", "crankcase.reed", &[]),
        "missing field `crankcase.reed` (e.g. a [crankcase.reed] table as in the tian2009 preset)"
    );
    assert!(without("tian2009", "combustion.ignition", &[])
        .contains("or one that `freepiston fit-ignition` writes"));
}

#[test]
fn a_conditionally_required_field_names_its_condition() {
    let mut doc: toml::Table = find("tian2009").unwrap().toml.parse().unwrap();
    let r = doc
        .get_mut("reservoir")
        .and_then(toml::Value::as_table_mut)
        .unwrap();
    r.insert("model".into(), toml::Value::String("finite".into()));
    r.remove("volume");
    let e = Scenario::from_toml(&toml::to_string(&doc).unwrap())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "missing field `reservoir.volume` (e.g. volume = \"187 mL\", which model = \"finite\" needs (or model = \"held\"))"
    );
    let e = without(
        "riofrio-barth-experiment",
        "combustion.target_pressure",
        &[],
    );
    assert!(
        e.contains("target_pressure = \"2.33 MPa\", the P_e0 that initial_pressure = \"eq20\""),
        "{e}"
    );
}
