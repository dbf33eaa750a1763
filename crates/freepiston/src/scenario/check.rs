//! Checks shared by both kinds of scenario: every number finite, and the ranges of the fields
//! both kinds have; and the scenario field behind a network element's parameter, for the
//! errors the network's own checks raise.

use std::fmt::Display;

use serde::Serialize;

use super::ScenarioError;
use crate::error::SimError;

/// What a non-finite value (NaN, ±∞) of any field is told, whether it was read from TOML
/// (`nan`, `inf`) or set in code.
pub const NOT_FINITE: &str = "must be a finite number";

/// A non-finite value of field `path`, shown as `shown` (`"NaN N/m"`, `"inf"`).
pub fn not_finite(path: impl Into<String>, shown: impl Display) -> ScenarioError {
    ScenarioError::invalid(path, shown, NOT_FINITE)
}

/// `v` must be finite; `shown` is the value as the message gives it (with its unit).
pub fn finite(path: &str, v: f64, shown: impl Display) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(not_finite(path, shown))
    }
}

/// Fields that hold text, not numbers (a name such as `"inf m"` is not a quantity).
const TEXT_FIELDS: &[&str] = &["kind", "name", "description", "air", "fuel", "source"];

/// The first field of `scenario` (in the order it is written) whose number is not finite: a
/// plain number that is NaN or ±∞, or a quantity that writes itself as one (`"NaN N/m"`, as
/// [`freepiston_units::format_si`] gives a non-finite value). Both kinds of scenario run it
/// first in their `validate`, so that every field, whatever the range checks that follow, is
/// refused with [`NOT_FINITE`] when it is not a number (`None` when every number is finite,
/// or when the scenario cannot be written as TOML, which leaves it to the range checks).
pub fn first_non_finite(scenario: &impl Serialize) -> Option<ScenarioError> {
    fn walk(path: &str, v: &toml::Value) -> Option<ScenarioError> {
        match v {
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
                if TEXT_FIELDS.contains(&k.as_str()) {
                    return None;
                }
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                walk(&p, v)
            }),
            toml::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, v)| walk(&format!("{path}[{i}]"), v)),
            toml::Value::Float(x) if !x.is_finite() => Some(not_finite(path, x)),
            toml::Value::String(s) => {
                let (number, unit) = s.split_once(' ')?;
                let x: f64 = number.parse().ok()?;
                let unit_ok = freepiston_units::parse_quantity(&format!("1 {unit}")).is_ok();
                (!x.is_finite() && unit_ok).then(|| not_finite(path, s))
            }
            _ => None,
        }
    }
    walk("", &toml::Value::try_from(scenario).ok()?)
}

/// Which scenario field a network element's parameter comes from: `(element, parameter,
/// field, unit)`, the element as its [`crate::error::ParameterError`] names it (`body
/// "piston"`), `"*"` for any parameter (the field is then a table, and the parameter is
/// appended), the unit that of the field's SI value.
pub type FieldOf = (&'static str, &'static str, &'static str, &'static str);

/// The compressor's check valves, the same fields in both kinds of scenario.
pub const COMPRESSOR_VALVES: &[FieldOf] = &[
    (
        "check valve \"inlet\"",
        "opening_pressure_range",
        "compressor.inlet_valve.opening_range",
        "Pa",
    ),
    ("check valve \"inlet\"", "*", "compressor.inlet_valve", ""),
    (
        "check valve \"delivery\"",
        "opening_pressure_range",
        "compressor.delivery_valve.opening_range",
        "Pa",
    ),
    (
        "check valve \"delivery\"",
        "*",
        "compressor.delivery_valve",
        "",
    ),
];

/// A network's error as a scenario error: a [`SimError::Parameter`] names the scenario field
/// its element and parameter come from (`fields`) and keeps the value, in the field's SI
/// unit; an element no field maps to is named `(network)`, with its value. Validation and
/// [`super::Scenario::check`] refuse every such value first, so this is a backstop: the message
/// still points to the field.
pub fn network_error(e: &SimError, fields: &[FieldOf]) -> ScenarioError {
    let SimError::Parameter(p) = e else {
        return ScenarioError::invalid("(network)", "", e.to_string());
    };
    let field = fields.iter().find_map(|&(el, par, field, unit)| {
        (el == p.element && (par == p.parameter || par == "*")).then(|| {
            let path = if par == "*" {
                format!("{field}.{}", p.parameter)
            } else {
                field.to_string()
            };
            (path, unit)
        })
    });
    match field {
        Some((path, unit)) => {
            let shown = if unit.is_empty() {
                p.value.to_string()
            } else {
                format!("{} {unit}", p.value)
            };
            ScenarioError::invalid(
                path,
                shown,
                format!("{} (`{}` of {})", p.allowed, p.parameter, p.element),
            )
        }
        None => ScenarioError::invalid("(network)", p.value, e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ParameterError;

    /// A network parameter error names the scenario field and keeps its value; an element
    /// that no field maps to keeps its value under `(network)`.
    #[test]
    fn a_network_parameter_error_names_its_field() {
        let fields: &[FieldOf] = &[
            ("Wiebe burn", "a", "combustion.burn.a", ""),
            ("reed", "*", "crankcase.reed", ""),
            ("body \"piston\"", "mass", "piston.mass", "kg"),
        ];
        let e = |el: &str, par: &str, v: f64| {
            network_error(
                &SimError::Parameter(ParameterError::new(el, par, v, "it must be positive")),
                fields,
            )
        };
        let ScenarioError::Invalid {
            path,
            value,
            allowed,
        } = e("Wiebe burn", "a", -1.0)
        else {
            panic!()
        };
        assert_eq!((path.as_str(), value.as_str()), ("combustion.burn.a", "-1"));
        assert!(allowed.contains("it must be positive"), "{allowed}");
        let ScenarioError::Invalid { path, .. } = e("reed", "density", 0.0) else {
            panic!()
        };
        assert_eq!(path, "crankcase.reed.density");
        let ScenarioError::Invalid { path, value, .. } = e("body \"piston\"", "mass", 0.0) else {
            panic!()
        };
        assert_eq!((path.as_str(), value.as_str()), ("piston.mass", "0 kg"));
        let ScenarioError::Invalid { path, value, .. } = e("magnet \"x\"", "hold_force", -2.0)
        else {
            panic!()
        };
        assert_eq!((path.as_str(), value.as_str()), ("(network)", "-2"));
    }

    fn preset(name: &str) -> super::super::Scenario {
        super::super::presets::load(name).unwrap()
    }

    fn invalid(e: ScenarioError) -> (String, String, String) {
        match e {
            ScenarioError::Invalid {
                path,
                value,
                allowed,
            } => (path, value, allowed),
            other => panic!("{other:?}"),
        }
    }

    /// A NaN or ±∞ is told "must be a finite number", with the value, whether it was read
    /// from TOML (`nan`) or set in code; before, a NaN set in code read "= NaN N/m: must be
    /// zero or greater", and one read from TOML had no value ("the value must be finite").
    #[test]
    fn a_non_finite_value_is_told_so_with_its_value() {
        use super::super::quantity::{Auto, Q};
        use super::super::Scenario;
        let text = super::super::presets::find("tian2009").unwrap().toml;
        let from_toml = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            invalid(Scenario::from_toml(&text.replacen(from, to, 1)).unwrap_err())
        };
        let want =
            |path: &str, value: &str| (path.to_string(), value.to_string(), NOT_FINITE.to_string());
        // a quantity, from TOML and set in code: the same error
        assert_eq!(
            from_toml("stiffness = \"1800 N/m\"", "stiffness = nan"),
            want("spring.stiffness", "NaN N/m")
        );
        let Scenario::Hcci(mut s) = preset("tian2009") else {
            panic!()
        };
        s.spring.stiffness = Q::new(f64::NAN);
        assert_eq!(
            invalid(s.validate().unwrap_err()),
            want("spring.stiffness", "NaN N/m")
        );
        // a plain number
        assert_eq!(
            from_toml("a = 1.1496", "a = -inf"),
            want("combustion.ignition.a", "-inf")
        );
        let Scenario::Hcci(mut s) = preset("tian2009") else {
            panic!()
        };
        s.crankcase.reed.damping_ratio = Some(f64::INFINITY);
        assert_eq!(
            invalid(s.validate().unwrap_err()),
            want("crankcase.reed.damping_ratio", "inf")
        );
        s.crankcase.reed.damping_ratio = None;
        s.piston.initial_velocity = Some(Q::new(f64::NEG_INFINITY));
        assert_eq!(
            invalid(s.validate().unwrap_err()),
            want("piston.initial_velocity", "-inf m/s")
        );
        // a field that is a quantity or a keyword
        let fpc = super::super::presets::find("riofrio-barth").unwrap().toml;
        let e = Scenario::from_toml(&fpc.replacen(
            "initial_position = \"matched\"",
            "initial_position = nan",
            1,
        ))
        .unwrap_err();
        assert_eq!(invalid(e), want("piston.initial_position", "NaN m"));
        let Scenario::Fpc(mut s) = preset("riofrio-barth") else {
            panic!()
        };
        s.piston.initial_position = Auto::Given(Q::new(f64::NAN));
        assert_eq!(
            invalid(s.validate().unwrap_err()),
            want("piston.initial_position", "NaN m")
        );
        // the text fields are not numbers, whatever they read
        let named = text.replacen("name = \"tian2009\"", "name = \"inf m\"", 1);
        assert!(Scenario::from_toml(&named).is_ok());
    }

    /// A scenario of the wrong `kind`, set in code or read from JSON (which does not go
    /// through [`super::super::Scenario::from_toml`]'s dispatch on the kind), is refused by
    /// `validate`; it ran before.
    #[test]
    fn validate_refuses_a_wrong_kind() {
        use super::super::{FpcScenario, HcciScenario, Scenario};
        let Scenario::Fpc(mut f) = preset("riofrio-barth") else {
            panic!()
        };
        f.kind = "banana".into();
        let (path, value, allowed) = invalid(f.validate().unwrap_err());
        assert_eq!((path.as_str(), value.as_str()), ("kind", "\"banana\""));
        assert!(allowed.contains("\"free-piston-compressor\""), "{allowed}");
        let mut json = serde_json::to_value(&*f).unwrap();
        json["kind"] = "hcci-free-piston-engine".into();
        let read: FpcScenario = serde_json::from_value(json).unwrap();
        assert_eq!(invalid(read.validate().unwrap_err()).0, "kind");
        assert!(Scenario::Fpc(Box::new(read)).check().is_err());
        let Scenario::Hcci(h) = preset("tian2009") else {
            panic!()
        };
        let mut json = serde_json::to_value(&*h).unwrap();
        json["kind"] = "free-piston-compressor".into();
        let read: HcciScenario = serde_json::from_value(json).unwrap();
        let (path, _, allowed) = invalid(read.validate().unwrap_err());
        assert_eq!(path, "kind");
        assert!(allowed.contains("\"hcci-free-piston-engine\""), "{allowed}");
    }

    /// The HCCI engine's network elements, given a value validation would refuse (set on the
    /// model's copy of the scenario, past `validate`), are named by their scenario fields, and
    /// the value is kept: the error was `(network)` with no value.
    #[test]
    fn the_hcci_network_names_the_scenario_field() {
        use super::super::quantity::Q;
        use super::super::Scenario;
        let Scenario::Hcci(s) = preset("tian2009") else {
            panic!()
        };
        let model = crate::hcci::HcciModel::new(&s).unwrap();
        type Edit = fn(&mut super::super::HcciScenario);
        let cases: [(Edit, &str, &str); 6] = [
            (
                |s| s.crankcase.reed.density = Some(-1.0),
                "crankcase.reed.density",
                "-1",
            ),
            (
                |s| s.combustion.burn.a = Some(0.0),
                "combustion.burn.a",
                "0",
            ),
            (
                |s| s.crankcase.reed.restitution = Some(2.0),
                "crankcase.reed.restitution",
                "2",
            ),
            (
                |s| s.carburettor.pressure = Some(Q::new(-1.0)),
                "carburettor.pressure",
                "-1 Pa",
            ),
            (
                |s| s.cylinder.exhaust_port.height = Q::new(0.0),
                "cylinder.exhaust_port.height",
                "0",
            ),
            (
                |s| s.compressor.delivery_valve.opening_range = Some(Q::new(-5.0)),
                "compressor.delivery_valve.opening_range",
                "-5 Pa",
            ),
        ];
        for (edit, path, value) in cases {
            let mut m = model.clone();
            edit(&mut m.scenario);
            let e = super::super::hcci::network_error(&m.network().unwrap_err());
            let (p, v, _) = invalid(e);
            assert_eq!((p.as_str(), v.as_str()), (path, value));
        }
    }

    /// The free piston compressor's network names its fields too.
    #[test]
    fn the_fpc_network_names_the_scenario_field() {
        use super::super::Scenario;
        let Scenario::Fpc(s) = preset("riofrio-barth") else {
            panic!()
        };
        let mut model = crate::fpc::FpcModel::new(&s).unwrap();
        model.scenario.piston.restitution = 2.0;
        let e = super::super::fpc::network_error(&model.network((653e3, 298.15)).unwrap_err());
        assert_eq!(invalid(e).0, "piston.restitution");
        model.scenario.piston.restitution = 0.0;
        model.scenario.combustion.intake_valve.discharge_coefficient = 0.0;
        let e = super::super::fpc::network_error(&model.network((653e3, 298.15)).unwrap_err());
        let (path, value, _) = invalid(e);
        assert_eq!(
            (path.as_str(), value.as_str()),
            ("combustion.intake_valve.discharge_coefficient", "0")
        );
    }
}
