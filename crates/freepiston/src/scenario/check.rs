//! Checks shared by both kinds of scenario: every number finite, and the ranges of the fields
//! both kinds have; and the scenario field behind a network element's parameter, for the
//! errors the network's own checks raise.

use std::fmt::Display;

use serde::Serialize;

use super::quantity::Dim;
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

/// The smallest discharge coefficient any flow element of the network takes [-]: the ports,
/// the reed, the orifices and the check valves each refuse one below it
/// (`network/flow.rs`, `ports.rs`, `reed.rs`: `within(…, 1e-6, 1.0)`), so the scenario
/// refuses it up front, by its field, with the same bound. Below it a valve or port is all but
/// shut (a millionth of its area).
pub const MIN_DISCHARGE_COEFFICIENT: f64 = 1e-6;

/// A plain number as a message shows it: as Rust writes it, every digit (`0.7`, `1.0000001`),
/// but with an exponent far from 1, below 1e-4 or from 1e15 on (Rust writes `1e-30` as
/// `0.000…001`, with 30 zeros).
pub fn plain_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// A discharge coefficient [-] of field `path` (every valve, port and reed of both kinds), in
/// [[`MIN_DISCHARGE_COEFFICIENT`], 1]: an effective area cannot exceed the geometric one, and
/// one below a millionth of it is a valve or port shut, which the network's elements refuse.
pub fn discharge_coefficient(path: &str, cd: f64) -> Result<f64, ScenarioError> {
    finite(path, cd, cd)?;
    if (MIN_DISCHARGE_COEFFICIENT..=1.0).contains(&cd) {
        Ok(cd)
    } else {
        Err(ScenarioError::invalid(
            path,
            plain_number(cd),
            format!(
                "must lie between {MIN_DISCHARGE_COEFFICIENT:e} and 1 (the effective area over \
                 the geometric one: it cannot exceed it, and below a millionth of it the \
                 opening is all but shut, which the flow model refuses; 0.6 to 0.9 is usual)"
            ),
        ))
    }
}

/// A quantity `v` \[SI\] of field `path` that must lie in `[lo, hi]`, refused with the value
/// (every digit it needs, [`freepiston_units::format_exact`], so that one just past a bound
/// does not read as the bound), the range in readable units, and `why` (what the bounds are).
/// Where the value a thousand times smaller or larger lies in the range, and the other does
/// not, the message asks whether that was meant (a length in m for mm, a volume in cm³ for
/// mm³ is the typo such bounds catch).
pub fn within<D: Dim>(
    path: &str,
    v: f64,
    (lo, hi): (f64, f64),
    why: &str,
) -> Result<f64, ScenarioError> {
    let shown = |x: f64| freepiston_units::format_exact(x, D::DIM);
    finite(path, v, shown(v))?;
    if (lo..=hi).contains(&v) {
        return Ok(v);
    }
    let fits = |x: f64| (lo..=hi).contains(&x);
    let typo = match (fits(v * 1e-3), fits(v * 1e3)) {
        _ if v <= 0.0 => None,
        (true, false) => Some(v * 1e-3),
        (false, true) => Some(v * 1e3),
        _ => None,
    };
    let range = |x: f64| freepiston_units::format_si(x, D::DIM);
    Err(ScenarioError::invalid(
        path,
        shown(v),
        format!(
            "must lie between {} and {} ({why}){}",
            range(lo),
            range(hi),
            typo.map_or_else(String::new, |x| format!(
                "; a unit typo, {} meant?",
                range(x)
            ))
        ),
    ))
}

/// A quantity `v` \[SI\] of field `path` that must be at least `lo` (`why`: what the bound
/// is), refused as [`within`] refuses one.
pub fn at_least<D: Dim>(path: &str, v: f64, lo: f64, why: &str) -> Result<f64, ScenarioError> {
    let shown = |x: f64| freepiston_units::format_exact(x, D::DIM);
    finite(path, v, shown(v))?;
    if v >= lo {
        return Ok(v);
    }
    let typo = (v > 0.0 && v * 1e3 >= lo).then(|| {
        format!(
            "; a unit typo, {} meant?",
            freepiston_units::format_si(v * 1e3, D::DIM)
        )
    });
    Err(ScenarioError::invalid(
        path,
        shown(v),
        format!(
            "must be at least {} ({why}){}",
            freepiston_units::format_si(lo, D::DIM),
            typo.unwrap_or_default()
        ),
    ))
}

/// A quantity `v` \[SI\] of field `path` that must be at most `hi` (`why`: what the bound
/// is), refused as [`within`] refuses one.
pub fn at_most<D: Dim>(path: &str, v: f64, hi: f64, why: &str) -> Result<f64, ScenarioError> {
    let shown = |x: f64| freepiston_units::format_exact(x, D::DIM);
    finite(path, v, shown(v))?;
    if v <= hi {
        return Ok(v);
    }
    let typo = (v * 1e-3 <= hi).then(|| {
        format!(
            "; a unit typo, {} meant?",
            freepiston_units::format_si(v * 1e-3, D::DIM)
        )
    });
    Err(ScenarioError::invalid(
        path,
        shown(v),
        format!(
            "must be at most {} ({why}){}",
            freepiston_units::format_si(hi, D::DIM),
            typo.unwrap_or_default()
        ),
    ))
}

/// What a count field takes, as a message gives it: `"must lie in [3, 100000] (a whole
/// number)"`, or `"must be a whole number, at least 10"` without an upper bound (`hi =
/// usize::MAX`).
pub fn count_range(lo: usize, hi: usize) -> String {
    if hi == usize::MAX {
        format!("must be a whole number, at least {lo}")
    } else {
        format!("must lie in [{lo}, {hi}] (a whole number)")
    }
}

/// A count `v` of field `path` that must lie in `[lo, hi]` (`hi = usize::MAX`: no upper
/// bound), refused in the words a negative one read from TOML is refused in
/// ([`super::quantity::count`]).
pub fn count(path: &str, v: usize, (lo, hi): (usize, usize)) -> Result<usize, ScenarioError> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(path, v, count_range(lo, hi)))
    }
}

/// The scenario's `name`, which names its runs and titles its plots (`running <name> from its
/// start…`): refused when empty or only whitespace (`name = ""` ran as `running  from its
/// start…`, with empty plot titles).
pub fn name(name: &str) -> Result<(), ScenarioError> {
    if name.trim().is_empty() {
        return Err(ScenarioError::invalid(
            "name",
            format!("{name:?}"),
            "must not be empty or only spaces: it names the runs and titles the plots (e.g. \
             name = \"my-engine\")",
        ));
    }
    Ok(())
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

    /// The scenario's least discharge coefficient is the network's: every flow element that
    /// has one takes [`MIN_DISCHARGE_COEFFICIENT`] and refuses anything below it, so a value the
    /// scenario passes builds, and one the model would refuse is refused up front.
    #[test]
    fn the_least_discharge_coefficient_is_the_networks() {
        use crate::network::{CheckValve, IsentropicOrifice, ReedFlow, UncoveredPort};
        let build = |cd: f64| {
            [
                CheckValve::new("v", 1e-5, cd, 0.0, 1e3, 0.0).is_ok(),
                IsentropicOrifice::new("o", 1e-5, cd).is_ok(),
                UncoveredPort::new("p", 0, 1e-3, 1e-3, 1e-3, cd).is_ok(),
                ReedFlow::new(0, 1e-3, 1e-3, cd).is_ok(),
            ]
        };
        let least = MIN_DISCHARGE_COEFFICIENT;
        assert_eq!(build(least), [true; 4]);
        assert_eq!(build(least * (1.0 - 1e-12)), [false; 4]);
        assert!(discharge_coefficient("x", least).is_ok());
        let (path, value, allowed) =
            invalid(discharge_coefficient("x", least * (1.0 - 1e-12)).unwrap_err());
        assert!(path == "x" && value.starts_with("9.9999"), "{value}");
        assert!(
            allowed.starts_with("must lie between 1e-6 and 1"),
            "{allowed}"
        );
        let (_, value, _) = invalid(discharge_coefficient("x", 1e-30).unwrap_err());
        assert_eq!(value, "1e-30");
        let (_, value, _) = invalid(discharge_coefficient("x", 1.0000001).unwrap_err());
        assert_eq!(value, "1.0000001");
    }

    /// A negative count read from TOML is refused with its field, its value and its range,
    /// in the words of one out of range (`check::count`); serde's own "expected usize" for a
    /// count read without [`super::super::quantity::count`] is said in words too.
    #[test]
    fn a_negative_count_is_told_its_range() {
        let e = super::super::classify(
            "simulation.max_cycles",
            "invalid value: integer `-200`, expected must lie in [3, 100000] (a whole number)",
        );
        assert_eq!(
            e.to_string(),
            "`simulation.max_cycles` = -200: must lie in [3, 100000] (a whole number)"
        );
        assert_eq!(
            count("simulation.max_cycles", 2, (3, 100_000))
                .unwrap_err()
                .to_string(),
            "`simulation.max_cycles` = 2: must lie in [3, 100000] (a whole number)"
        );
        let e = super::super::classify("a.n", "invalid value: integer `-1`, expected usize");
        assert_eq!(
            e.to_string(),
            "`a.n` = -1: must be a whole number, 0 or more"
        );
        assert_eq!(
            count_range(10, usize::MAX),
            "must be a whole number, at least 10"
        );
    }

    /// A bounded quantity names its range in readable units and asks about a unit typo only
    /// where the value a thousand times smaller or larger would lie in the range.
    #[test]
    fn a_bounded_quantity_asks_about_a_unit_typo_only_where_it_fits() {
        use super::super::quantity::Length;
        let e = |v: f64| {
            within::<Length>("r.length", v, (1e-4, 0.2), "why")
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(8.0),
            "`r.length` = 8 m: must lie between 100 µm and 200 mm (why); a unit typo, 8 mm meant?"
        );
        assert_eq!(
            e(1e-33),
            "`r.length` = 1e-33 m: must lie between 100 µm and 200 mm (why)"
        );
        assert_eq!(
            e(-1.0),
            "`r.length` = -1 m: must lie between 100 µm and 200 mm (why)"
        );
        assert_eq!(
            within::<Length>("r.length", 0.2, (1e-4, 0.2), "why"),
            Ok(0.2)
        );
        let e = at_least::<Length>("p.width", 1e-6, 1e-5, "why").unwrap_err();
        assert_eq!(
            e.to_string(),
            "`p.width` = 1 µm: must be at least 10 µm (why); a unit typo, 1 mm meant?"
        );
        let e = at_most::<Length>("p.width", 5.0, 1e-3, "why").unwrap_err();
        assert_eq!(e.to_string(), "`p.width` = 5 m: must be at most 1 mm (why)");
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

    /// An empty or blank `name` (it ran as `running  from its start…`, with empty plot titles)
    /// is refused by name in both kinds of scenario; any other text is a name.
    #[test]
    fn validate_refuses_an_empty_name() {
        use super::super::Scenario;
        for (preset, name) in [("riofrio-barth", "riofrio-barth"), ("tian2009", "tian2009")] {
            let text = super::super::presets::find(preset).unwrap().toml;
            let line = format!("name = \"{name}\"");
            assert!(text.contains(&line), "{preset}");
            // (as written in TOML, and as read: a tab is written `\t`)
            for (written, read) in [("", ""), ("   ", "   "), ("\\t", "\t")] {
                let blank = text.replacen(&line, &format!("name = \"{written}\""), 1);
                let (path, value, allowed) = invalid(Scenario::from_toml(&blank).unwrap_err());
                assert_eq!((path.as_str(), value), ("name", format!("{read:?}")));
                assert!(allowed.starts_with("must not be empty"), "{allowed}");
            }
            assert!(Scenario::from_toml(&text.replacen(&line, "name = \" x \"", 1)).is_ok());
        }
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

    /// The compressor's model checks its first shot's network itself (`FpcModel::new` calls
    /// `check_network`), and a value the network refuses is bad input named by its field, as
    /// the HCCI engine's run names it, not a run failure that names only the element.
    #[test]
    fn the_fpc_model_refuses_a_network_value_by_its_field() {
        use super::super::quantity::Q;
        use super::super::Scenario;
        let Scenario::Fpc(s) = preset("riofrio-barth") else {
            panic!()
        };
        let model = crate::fpc::FpcModel::new(&s).unwrap();
        model.check_network().unwrap();
        type Edit = fn(&mut super::super::FpcScenario);
        let cases: &[(Edit, &str, &str, &str)] = &[
            (
                |s| s.magnets.decay_length = Some(Q::new(0.0)),
                "magnets.decay_length",
                "0",
                "magnet \"magnet_start\"",
            ),
            (
                |s| s.compressor.delivery_valve.opening_range = Some(Q::new(0.0)),
                "compressor.delivery_valve.opening_range",
                "0 Pa",
                "check valve \"delivery\"",
            ),
        ];
        for (edit, path, value, element) in cases {
            let mut m = model.clone();
            edit(&mut m.scenario);
            let (p, v, allowed) = invalid(m.check_network().unwrap_err());
            assert_eq!((p.as_str(), v.as_str()), (*path, *value));
            assert!(allowed.contains(element), "{allowed}");
        }
    }
}
