//! Reader for the `species:` list of Cantera YAML input files.
//!
//! Format (Cantera 3 "YAML input file" reference, section *Species*):
//!
//! ```yaml
//! species:
//! - name: CO2
//!   composition: {C: 1, O: 2}
//!   thermo:
//!     model: NASA7
//!     temperature-ranges: [200.0, 1000.0, 3500.0]
//!     data:
//!     - [a1, a2, a3, a4, a5, a6, a7]   # 200 … 1000 K
//!     - [a1, a2, a3, a4, a5, a6, a7]   # 1000 … 3500 K
//! ```
//!
//! A single range (`temperature-ranges: [Tmin, Tmax]` with one `data` row) is accepted too.
//! Other fields (`transport`, `note`, `equation-of-state`, …) and the `phases:`/`reactions:`
//! sections are ignored. NASA-7 coefficients are dimensionless, so the file's `units:` block
//! does not matter. A YAML document that is itself a list of species entries is also accepted.

use serde_yaml_ng::{Mapping, Value};

use crate::{GasError, Nasa7, Species, P_REF};

/// Thermo models this reader can build.
const SUPPORTED_THERMO: &str = "NASA7";

/// Parse every species entry of a Cantera YAML document, in file order.
pub(crate) fn parse_species(text: &str) -> Result<Vec<Species>, GasError> {
    let doc: Value = serde_yaml_ng::from_str(text).map_err(|e| GasError::Yaml {
        message: e.to_string(),
    })?;
    let list = match &doc {
        Value::Sequence(seq) => seq,
        Value::Mapping(map) => match map.get("species") {
            Some(Value::Sequence(seq)) => seq,
            Some(_) => {
                return Err(GasError::Yaml {
                    message: "top-level `species` must be a list of species entries".to_string(),
                })
            }
            None => {
                return Err(GasError::Yaml {
                    message: "no top-level `species:` list found".to_string(),
                })
            }
        },
        _ => {
            return Err(GasError::Yaml {
                message: "expected a mapping with a `species:` list".to_string(),
            })
        }
    };
    list.iter()
        .enumerate()
        .map(|(i, entry)| parse_one(i, entry))
        .collect()
}

fn invalid(species: &str, field: &str, problem: impl Into<String>) -> GasError {
    GasError::InvalidSpeciesData {
        species: species.to_string(),
        field: field.to_string(),
        problem: problem.into(),
    }
}

/// Scalar → string, so that names such as `NO` or `1` survive whatever YAML type they parse as.
fn scalar_string(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

fn parse_one(index: usize, entry: &Value) -> Result<Species, GasError> {
    let placeholder = format!("#{index}");
    let Some(map) = entry.as_mapping() else {
        return Err(invalid(&placeholder, "", "species entry must be a mapping"));
    };
    let name = match map.get("name") {
        Some(v) => {
            scalar_string(v).ok_or_else(|| invalid(&placeholder, "name", "must be a string"))?
        }
        None => return Err(invalid(&placeholder, "name", "is missing")),
    };
    let composition = parse_composition_map(&name, map)?;
    let thermo = parse_thermo(&name, map)?;
    let comp: Vec<(&str, f64)> = composition.iter().map(|(s, n)| (s.as_str(), *n)).collect();
    Species::new(&name, &comp, thermo)
}

fn parse_composition_map(name: &str, map: &Mapping) -> Result<Vec<(String, f64)>, GasError> {
    let Some(comp) = map.get("composition") else {
        return Err(invalid(name, "composition", "is missing"));
    };
    let Some(comp) = comp.as_mapping() else {
        return Err(invalid(
            name,
            "composition",
            "must be a mapping such as {C: 1, O: 2}",
        ));
    };
    let mut out = Vec::with_capacity(comp.len());
    for (k, v) in comp {
        let symbol = scalar_string(k)
            .ok_or_else(|| invalid(name, "composition", "element keys must be symbols"))?;
        let count = v
            .as_f64()
            .ok_or_else(|| invalid(name, &format!("composition.{symbol}"), "must be a number"))?;
        out.push((symbol, count));
    }
    Ok(out)
}

fn parse_thermo(name: &str, map: &Mapping) -> Result<Nasa7, GasError> {
    let Some(thermo) = map.get("thermo") else {
        return Err(invalid(name, "thermo", "is missing"));
    };
    let Some(thermo) = thermo.as_mapping() else {
        return Err(invalid(name, "thermo", "must be a mapping"));
    };
    let model = thermo
        .get("model")
        .and_then(scalar_string)
        .ok_or_else(|| invalid(name, "thermo.model", "is missing"))?;
    if !model.eq_ignore_ascii_case("NASA7") {
        return Err(GasError::UnsupportedThermo {
            species: name.to_string(),
            model,
            supported: SUPPORTED_THERMO,
        });
    }
    check_reference_pressure(name, thermo)?;

    let ranges = number_list(
        name,
        "thermo.temperature-ranges",
        thermo.get("temperature-ranges"),
    )?;
    let Some(Value::Sequence(rows)) = thermo.get("data") else {
        return Err(invalid(
            name,
            "thermo.data",
            "must be a list of 7-coefficient lists",
        ));
    };
    let mut data = Vec::with_capacity(rows.len());
    for row in rows {
        let a = number_list(name, "thermo.data", Some(row))?;
        let a: [f64; 7] = a.try_into().map_err(|a: Vec<f64>| {
            invalid(
                name,
                "thermo.data",
                format!("row has {} coefficients; NASA7 needs 7", a.len()),
            )
        })?;
        data.push(a);
    }
    if ranges.windows(2).any(|w| w[1] <= w[0]) || ranges.iter().any(|t| *t <= 0.0) {
        return Err(invalid(
            name,
            "thermo.temperature-ranges",
            format!("{ranges:?} must be positive and increasing"),
        ));
    }
    match (ranges.as_slice(), data.as_slice()) {
        ([t_min, t_max], [a]) => Ok(Nasa7::single_range(*t_min, *t_max, *a)),
        ([t_min, t_mid, t_max], [low, high]) => Ok(Nasa7 {
            t_min: *t_min,
            t_mid: *t_mid,
            t_max: *t_max,
            low: *low,
            high: *high,
        }),
        _ => Err(invalid(
            name,
            "thermo",
            format!(
                "has {} temperature-ranges and {} data rows; NASA7 needs 3 and 2 (or 2 and 1)",
                ranges.len(),
                data.len()
            ),
        )),
    }
}

/// A list of finite numbers.
fn number_list(name: &str, field: &str, v: Option<&Value>) -> Result<Vec<f64>, GasError> {
    let Some(Value::Sequence(seq)) = v else {
        return Err(invalid(name, field, "must be a list of numbers"));
    };
    seq.iter()
        .map(|x| match x.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(invalid(
                name,
                field,
                format!("has a non-numeric entry {x:?}"),
            )),
        })
        .collect()
}

/// Cantera allows `reference-pressure` in a NASA7 block (default 1 atm). The polynomials'
/// entropy is relative to it, and this crate assumes `P_REF`, so anything else is refused.
fn check_reference_pressure(name: &str, thermo: &Mapping) -> Result<(), GasError> {
    let Some(v) = thermo.get("reference-pressure") else {
        return Ok(());
    };
    let pa = match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => {
            let s = s.trim();
            if let Some(x) = s.strip_suffix("atm") {
                x.trim().parse::<f64>().ok().map(|x| x * P_REF)
            } else if let Some(x) = s.strip_suffix("Pa") {
                x.trim().parse::<f64>().ok()
            } else {
                None
            }
        }
        _ => None,
    };
    match pa {
        Some(p) if (p - P_REF).abs() <= 1e-6 * P_REF => Ok(()),
        _ => Err(GasError::UnsupportedThermo {
            species: name.to_string(),
            model: format!("NASA7 with reference-pressure {v:?}"),
            supported: "NASA7 with reference-pressure 1 atm (101325 Pa)",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_RANGE: &str = "
species:
- name: NO
  composition: {N: 1, O: 1}
  thermo:
    model: NASA7
    temperature-ranges: [200.0, 1000.0, 6000.0]
    data:
    - [4.2184763, -4.638976e-03, 1.1041022e-05, -9.3361354e-09, 2.803577e-12,
      9844.623, 2.2808464]
    - [3.2606056, 1.1911043e-03, -4.2917048e-07, 6.9457669e-11, -4.0336099e-15,
      9920.9746, 6.3693027]
  transport: {model: gas, geometry: linear, well-depth: 97.53, diameter: 3.621}
";

    #[test]
    fn reads_two_range_nasa7_and_keeps_name_no() {
        // `NO` must stay a name (YAML 1.2 core schema has no yes/no booleans).
        let sp = parse_species(TWO_RANGE).unwrap();
        assert_eq!(sp.len(), 1);
        assert_eq!(sp[0].name, "NO");
        assert_eq!(sp[0].thermo.t_mid, 1000.0);
        assert_eq!(sp[0].thermo.high[5], 9920.9746);
        // M(NO) = 14.007 + 15.999 g/mol, exact sum of table entries.
        assert!((sp[0].molar_mass - 30.006e-3).abs() < 1e-15);
    }

    #[test]
    fn reads_single_range_and_bare_list() {
        let text = "
- name: AR
  composition: {Ar: 1}
  thermo: {model: NASA7, temperature-ranges: [200.0, 6000.0],
           data: [[2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366]]}
";
        let sp = parse_species(text).unwrap();
        assert_eq!(sp[0].thermo.t_mid, 6000.0);
        assert_eq!(sp[0].thermo.low, sp[0].thermo.high);
    }

    #[test]
    fn unsupported_thermo_names_species_and_model() {
        let text = "
species:
- name: H2O(L)
  composition: {H: 2, O: 1}
  thermo: {model: constant-cp, T0: 298.15, h0: -285.83 kJ/mol, s0: 69.95 J/mol/K, cp0: 75.3 J/mol/K}
";
        match parse_species(text) {
            Err(GasError::UnsupportedThermo { species, model, .. }) => {
                assert_eq!(species, "H2O(L)");
                assert_eq!(model, "constant-cp");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn malformed_entries_are_reported() {
        let bad_row = TWO_RANGE.replace("9844.623, 2.2808464]", "9844.623]");
        assert!(matches!(
            parse_species(&bad_row),
            Err(GasError::InvalidSpeciesData { field, .. }) if field == "thermo.data"
        ));
        let no_comp = "species:\n- name: X\n  thermo: {model: NASA7}\n";
        assert!(matches!(
            parse_species(no_comp),
            Err(GasError::InvalidSpeciesData { field, .. }) if field == "composition"
        ));
        assert!(matches!(
            parse_species("species: [a"),
            Err(GasError::Yaml { .. })
        ));
        assert!(matches!(
            parse_species("phases: []"),
            Err(GasError::Yaml { .. })
        ));
        let unknown_el = TWO_RANGE.replace("{N: 1, O: 1}", "{Q: 1, O: 1}");
        assert!(matches!(
            parse_species(&unknown_el),
            Err(GasError::UnknownElement { element, .. }) if element == "Q"
        ));
    }

    #[test]
    fn reference_pressure_other_than_one_atm_is_refused() {
        let ok = TWO_RANGE.replace(
            "model: NASA7",
            "model: NASA7\n    reference-pressure: 1 atm",
        );
        assert!(parse_species(&ok).is_ok());
        let bar = TWO_RANGE.replace("model: NASA7", "model: NASA7\n    reference-pressure: 1e5");
        assert!(matches!(
            parse_species(&bar),
            Err(GasError::UnsupportedThermo { .. })
        ));
    }
}
