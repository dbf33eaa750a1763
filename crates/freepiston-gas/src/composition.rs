//! Composition strings (Cantera style) and the standard composition of dry air.

use crate::GasError;

/// Parse a Cantera-style composition string such as `"N2:0.79, O2:0.21"` into
/// `(name, value)` pairs, in the order written.
///
/// Items are `name:value`, separated by commas, semicolons or white space; space around the
/// colon is allowed (`"CH4: 1, O2: 2"`), and so are surrounding braces (`"{N2: 0.79}"`).
/// Values are not normalised here (see [`crate::SpeciesSet::mass_fractions_from_moles`]).
///
/// Errors: [`GasError::MalformedComposition`] for an empty string, an item without `:`, an
/// empty name, a value that is not a number, or a name given twice;
/// [`GasError::InvalidFraction`] for a negative or non-finite value.
pub fn parse_composition(spec: &str) -> Result<Vec<(String, f64)>, GasError> {
    let malformed = |problem: String| GasError::MalformedComposition {
        spec: spec.to_string(),
        problem,
    };
    let mut body = spec.trim();
    if let Some(inner) = body.strip_prefix('{').and_then(|b| b.strip_suffix('}')) {
        body = inner;
    }
    // Glue "name : value" into "name:value" so that white space can separate items.
    let mut glued = String::with_capacity(body.len());
    let mut chars = body.chars().peekable();
    while let Some(c) = chars.next() {
        if c == ':' {
            while glued.ends_with(char::is_whitespace) {
                glued.pop();
            }
            glued.push(':');
            while chars.peek().is_some_and(|c| c.is_whitespace()) {
                chars.next();
            }
        } else {
            glued.push(c);
        }
    }
    let mut out: Vec<(String, f64)> = Vec::new();
    for item in glued
        .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|s| !s.is_empty())
    {
        let Some((name, value)) = item.rsplit_once(':') else {
            return Err(malformed(format!("item `{item}` is not `name:value`")));
        };
        if name.is_empty() {
            return Err(malformed(format!("item `{item}` has no species name")));
        }
        let value: f64 = value
            .parse()
            .map_err(|_| malformed(format!("value `{value}` of `{name}` is not a number")))?;
        if !(value.is_finite() && value >= 0.0) {
            return Err(GasError::InvalidFraction {
                species: name.to_string(),
                value,
            });
        }
        if out.iter().any(|(n, _)| n == name) {
            return Err(malformed(format!("species `{name}` is given twice")));
        }
        out.push((name.to_string(), value));
    }
    if out.is_empty() {
        return Err(malformed("no `name:value` items".to_string()));
    }
    Ok(out)
}

/// Mole fractions of dry air (standard atmosphere): N2 0.78084, O2 0.20946, AR 0.00934,
/// CO2 0.00036 (sum 1.00000). Mean molar mass ≈ 28.965 g/mol; 1/0.20946 = 4.774 mol of air per
/// mol of O2 (models.md §12 quotes 4.773). Names are the built-in set's (`"AR"`, not `"Ar"`).
pub fn dry_air_mole_fractions() -> Vec<(String, f64)> {
    [
        ("N2", 0.78084),
        ("O2", 0.20946),
        ("AR", 0.00934),
        ("CO2", 0.00036),
    ]
    .into_iter()
    .map(|(n, x)| (n.to_string(), x))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_cantera_style_strings() {
        let c = parse_composition("N2:0.79, O2:0.21").unwrap();
        assert_eq!(c, vec![("N2".into(), 0.79), ("O2".into(), 0.21)]);
        let c = parse_composition(" CH4 : 1  O2: 2;N2:7.52 ").unwrap();
        assert_eq!(c.len(), 3);
        assert_eq!(c[2], ("N2".into(), 7.52));
        let c = parse_composition("{n-C7H16: 1e-2}").unwrap();
        assert_eq!(c, vec![("n-C7H16".into(), 0.01)]);
    }

    #[test]
    fn malformed_specs_are_errors() {
        for bad in ["", "N2", "N2:abc", ":0.5", "N2:0.5, N2:0.5", "  ,  "] {
            assert!(
                matches!(
                    parse_composition(bad),
                    Err(GasError::MalformedComposition { .. })
                ),
                "{bad:?}"
            );
        }
        assert!(matches!(
            parse_composition("N2:0.8, O2:-0.2"),
            Err(GasError::InvalidFraction { species, value }) if species == "O2" && value == -0.2
        ));
        assert!(matches!(
            parse_composition("N2:inf"),
            Err(GasError::InvalidFraction { .. })
        ));
    }

    #[test]
    fn dry_air_sums_to_one() {
        let s: f64 = dry_air_mole_fractions().iter().map(|(_, x)| x).sum();
        // The four fractions are given to 5 decimals and add to exactly 1.00000.
        assert!((s - 1.0).abs() < 1e-12);
    }
}
