//! Built-in scenarios, embedded as commented TOML files (`crates/freepiston/presets/`).

use super::{nearest, Scenario, ScenarioError};

/// A built-in scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Preset {
    /// Name (`--preset NAME`).
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// All presets.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "riofrio-barth",
        summary: "Riofrio & Barth's simulated design: M = 250 g, Pe0 = 3548 kPa, Ps = 653 kPa, matched by Eq. 9",
        toml: include_str!("../../presets/riofrio-barth.toml"),
    },
    Preset {
        name: "riofrio-barth-experiment",
        summary: "The bench-top prototype, one efficient shot into the 187 mL reservoir at 222.75 kPa",
        toml: include_str!("../../presets/riofrio-barth-experiment.toml"),
    },
    Preset {
        name: "riofrio-barth-experiment-run",
        summary: "The prototype fired repeatedly from atmospheric pressure: the reservoir climbs to its limit",
        toml: include_str!("../../presets/riofrio-barth-experiment-run.toml"),
    },
    Preset {
        name: "tian2009",
        summary: "Tian, Kittelson & Durfee's miniature HCCI free-piston engine compressor: 7 mm bore, 5 g, 1800 N/m, ~300 Hz",
        toml: include_str!("../../presets/tian2009.toml"),
    },
];

/// Look a preset up by name.
pub fn find(name: &str) -> Result<&'static Preset, ScenarioError> {
    PRESETS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| ScenarioError::UnknownPreset {
            name: name.to_string(),
            suggestion: nearest(name, PRESETS.iter().map(|p| p.name)),
            available: PRESETS.iter().map(|p| p.name.to_string()).collect(),
        })
}

/// Load and validate a preset.
pub fn load(name: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(find(name)?.toml)
}

/// Whether a scenario named `name` (a [`FpcScenario`](super::FpcScenario) or an
/// [`HcciScenario`](super::HcciScenario)) carries the name of a built-in preset but differs
/// from it: an edited copy of the preset's file, whose name and description still claim to be
/// the preset's. Compared as parsed, field by field, so comments and layout do not count; a
/// name that is no preset's is no copy.
pub fn is_edited_copy(name: &str, scenario: &impl serde::Serialize) -> bool {
    let Ok(preset) = load(name) else {
        return false;
    };
    let shipped = match &preset {
        Scenario::Fpc(p) => serde_json::to_value(p),
        Scenario::Hcci(p) => serde_json::to_value(p),
    };
    match (serde_json::to_value(scenario), shipped) {
        (Ok(a), Ok(b)) => a != b,
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_validates() {
        for p in PRESETS {
            let s = Scenario::from_toml(p.toml).unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert_eq!(s.name(), p.name);
            s.check().unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
        // an unknown fuel reads (each field is fine) but does not pass the model's check
        let text = find("riofrio-barth").unwrap().toml;
        assert!(text.contains("fuel = \"C3H8\""));
        let s =
            Scenario::from_toml(&text.replacen("fuel = \"C3H8\"", "fuel = \"XYZ\"", 1)).unwrap();
        let e = s.check().unwrap_err().to_string();
        assert!(e.contains("combustion.fuel"), "{e}");
    }

    /// A preset as it ships is not an edited copy, nor is its text with other comments; the
    /// same text with one value changed is, as is a scenario of the other kind under its name.
    #[test]
    fn an_edited_copy_of_a_preset_is_told_from_the_preset() {
        let edited = |s: &Scenario| match s {
            Scenario::Fpc(f) => is_edited_copy(&f.name, f),
            Scenario::Hcci(h) => is_edited_copy(&h.name, h),
        };
        for p in PRESETS {
            assert!(!edited(&load(p.name).unwrap()), "{}", p.name);
            let recommented = p.toml.replace("# ", "#  ");
            assert!(
                !edited(&Scenario::from_toml(&recommented).unwrap()),
                "{}",
                p.name
            );
        }
        let text = find("tian2009").unwrap().toml;
        assert!(text.contains("mass = \"5 g\""));
        let changed =
            Scenario::from_toml(&text.replacen("mass = \"5 g\"", "mass = \"6 g\"", 1)).unwrap();
        assert!(edited(&changed));
        let fpc = find("riofrio-barth").unwrap().toml;
        let renamed = fpc.replacen("name = \"riofrio-barth\"", "name = \"tian2009\"", 1);
        assert!(edited(&Scenario::from_toml(&renamed).unwrap()));
        let own = fpc.replacen("name = \"riofrio-barth\"", "name = \"mine\"", 1);
        assert!(!edited(&Scenario::from_toml(&own).unwrap()));
    }

    /// A scenario written back (TOML) reads back as the same scenario, to the last bit (its
    /// quantities keep every digit they need), so an edit in the fifth digit is an edit.
    #[test]
    fn a_saved_scenario_reads_back_exactly() {
        for p in PRESETS {
            let s = Scenario::from_toml(p.toml).unwrap();
            let (text, before) = match &s {
                Scenario::Fpc(f) => (
                    toml::to_string(f).unwrap(),
                    serde_json::to_value(f).unwrap(),
                ),
                Scenario::Hcci(h) => (
                    toml::to_string(h).unwrap(),
                    serde_json::to_value(h).unwrap(),
                ),
            };
            let after = match Scenario::from_toml(&text).unwrap() {
                Scenario::Fpc(f) => serde_json::to_value(f).unwrap(),
                Scenario::Hcci(h) => serde_json::to_value(h).unwrap(),
            };
            assert_eq!(before, after, "{}", p.name);
            // and reads as it was written: no quantity of a preset comes back with all of a
            // double's digits (`"0.75 in"`, not `"19.049999999999997 mm"`; the presets
            // give at most 6 significant digits), and a damping coefficient in N s/m
            for line in text.lines() {
                let Some((_, value)) = line.split_once(" = \"") else {
                    continue;
                };
                let mantissa = value.split(' ').next().unwrap_or("");
                if mantissa.parse::<f64>().is_ok() {
                    let digits = mantissa
                        .trim_start_matches(['-', '0', '.'])
                        .chars()
                        .filter(char::is_ascii_digit)
                        .count();
                    assert!(digits <= 6, "{}: {line}", p.name);
                }
                if line.starts_with("viscous_friction") {
                    assert!(line.ends_with(" N s/m\""), "{}: {line}", p.name);
                }
            }
        }
        let text =
            find("tian2009")
                .unwrap()
                .toml
                .replacen("mass = \"5 g\"", "mass = \"5.0004 g\"", 1);
        match Scenario::from_toml(&text).unwrap() {
            Scenario::Hcci(h) => {
                assert!(is_edited_copy(&h.name, &h));
                assert_eq!(format!("{:?}", h.piston.mass), "5.0004 g");
            }
            Scenario::Fpc(_) => unreachable!(),
        }
    }

    /// The presets write every dimensional value with its unit; a bare number in a field that
    /// has one is reported with its path and what it was read as (the unitless fields and the
    /// quoted values are not).
    #[test]
    fn bare_numbers_in_dimensional_fields_are_reported() {
        for p in PRESETS {
            let s = Scenario::from_toml(p.toml).unwrap();
            assert_eq!(super::super::bare_numbers(p.toml, &s), vec![], "{}", p.name);
        }
        let text = find("tian2009")
            .unwrap()
            .toml
            .replacen("mass = \"5 g\"", "mass = 0.005", 1);
        let s = Scenario::from_toml(&text).unwrap();
        let found = super::super::bare_numbers(&text, &s);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].path, "piston.mass");
        assert_eq!(found[0].read_as, "5 g");
        let line = found[0].to_string();
        assert!(
            line.contains("`piston.mass` = 0.005 has no unit") && line.contains("as 5 g"),
            "{line}"
        );
    }

    #[test]
    fn unknown_preset_suggests_the_nearest() {
        match find("riofrio-bart") {
            Err(ScenarioError::UnknownPreset { suggestion, .. }) => {
                assert_eq!(suggestion.as_deref(), Some("riofrio-barth"))
            }
            other => panic!("{other:?}"),
        }
    }
}
