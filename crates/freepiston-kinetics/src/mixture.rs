//! Fuel–oxidizer mixtures at an equivalence ratio, in a mechanism's species.
//!
//! With the fuel's oxygen demand per mole `o_f = Σ x_k (C_k + H_k/4 − O_k/2)` and the
//! oxidizer's supply `o_o = Σ x_k (O_k/2 − C_k − H_k/4)` (moles of O₂), the mixture is
//! `φ (o_o/o_f) · fuel + oxidizer` on a mole basis (Cantera's `set_equivalence_ratio`).

use freepiston_gas::{parse_composition, GasError};

use crate::{KineticsError, Mechanism};

/// A Cantera-style composition, `"CH4:1, O2:2"` (through
/// [`freepiston_gas::parse_composition`]), or a bare species name alone, `"CH4"`, taken as
/// amount 1 (as Cantera takes it). A bare name among several items is refused, naming it.
pub fn parse_amounts(spec: &str) -> Result<Vec<(String, f64)>, GasError> {
    let body = spec.trim();
    let body = body
        .strip_prefix('{')
        .and_then(|b| b.strip_suffix('}'))
        .unwrap_or(body)
        .trim();
    let single = !body.is_empty()
        && !body.contains(':')
        && !body.contains(|c: char| c == ',' || c == ';' || c.is_whitespace());
    if single {
        return Ok(vec![(body.to_string(), 1.0)]);
    }
    parse_composition(spec).map_err(|e| match e {
        GasError::MalformedComposition { spec, problem } if problem.ends_with("is not `name:value`") => {
            GasError::MalformedComposition {
                spec,
                problem: format!(
                    "{problem}: give each item of a list as `name:amount` (a bare species name is taken alone only, as amount 1)"
                ),
            }
        }
        e => e,
    })
}

/// The species (indices into `mech`) and amounts of the composition `spec` ([`parse_amounts`]),
/// each name as the mechanism spells it or in another case or a common alias; `what` names the
/// composition in errors (`"fuel"`). An unknown name is refused with the nearest names of the
/// mechanism.
pub fn species_amounts(
    mech: &Mechanism,
    spec: &str,
    what: &str,
) -> Result<Vec<(usize, f64)>, KineticsError> {
    let pairs = parse_amounts(spec).map_err(|e| KineticsError::Mixture {
        problem: format!("{what} `{spec}`: {e}"),
    })?;
    pairs
        .into_iter()
        .map(|(name, v)| {
            let k = match mech.species_index(&name) {
                Some(k) => k,
                None => mech
                    .species
                    .require(&name)
                    .map_err(|e| KineticsError::Mixture {
                        problem: format!("{what}: {e}"),
                    })?,
            };
            Ok((k, v))
        })
        .collect()
}

fn mole_vector(mech: &Mechanism, spec: &str, what: &str) -> Result<Vec<f64>, KineticsError> {
    let mut x = vec![0.0; mech.n_species()];
    for (k, v) in species_amounts(mech, spec, what)? {
        x[k] += v;
    }
    let s: f64 = x.iter().sum();
    if s <= 0.0 {
        return Err(KineticsError::Mixture {
            problem: format!("{what} `{spec}` has no positive amount"),
        });
    }
    x.iter_mut().for_each(|v| *v /= s);
    Ok(x)
}

fn oxygen_demand(mech: &Mechanism, x: &[f64]) -> f64 {
    mech.species
        .species()
        .iter()
        .zip(x)
        .map(|(sp, xk)| {
            xk * (sp.atoms("C") + sp.atoms("H") / 4.0 + sp.atoms("S") - sp.atoms("O") / 2.0)
        })
        .sum()
}

/// Mole fractions of fuel and oxidizer (Cantera-style composition strings in the mechanism's
/// species names) mixed at equivalence ratio `phi`.
///
/// Errors: [`KineticsError::Mixture`] for unknown species, an empty composition, a fuel that
/// needs no oxygen or an oxidizer that supplies none; [`KineticsError::InvalidParameter`] for
/// `phi` not finite or negative.
pub fn mole_fractions_at_phi(
    mech: &Mechanism,
    fuel: &str,
    oxidizer: &str,
    phi: f64,
) -> Result<Vec<f64>, KineticsError> {
    if !(phi.is_finite() && phi >= 0.0) {
        return Err(KineticsError::InvalidParameter {
            parameter: "phi",
            value: phi,
            allowed: "finite and >= 0",
        });
    }
    let xf = mole_vector(mech, fuel, "fuel")?;
    let xo = mole_vector(mech, oxidizer, "oxidizer")?;
    let of = oxygen_demand(mech, &xf);
    let oo = -oxygen_demand(mech, &xo);
    if of <= 0.0 {
        return Err(KineticsError::Mixture {
            problem: format!("fuel `{fuel}` needs no oxygen (C + H/4 − O/2 = {of})"),
        });
    }
    if oo <= 0.0 {
        return Err(KineticsError::Mixture {
            problem: format!("oxidizer `{oxidizer}` supplies no oxygen"),
        });
    }
    let ratio = phi * oo / of;
    let mut x: Vec<f64> = xf.iter().zip(&xo).map(|(f, o)| ratio * f + o).collect();
    let s: f64 = x.iter().sum();
    x.iter_mut().for_each(|v| *v /= s);
    Ok(x)
}

/// Mass fractions from mole fractions.
pub fn mass_fractions(mech: &Mechanism, x: &[f64]) -> Vec<f64> {
    let mut y: Vec<f64> = x
        .iter()
        .zip(&mech.molar_masses)
        .map(|(x, m)| x * m)
        .collect();
    let s: f64 = y.iter().sum();
    y.iter_mut().for_each(|v| *v /= s);
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stoichiometric_hydrogen_air() {
        let m = Mechanism::from_yaml(include_str!("../data/h2o2.yaml"), None).unwrap();
        let x = mole_fractions_at_phi(&m, "H2:1", "O2:1, N2:3.76", 1.0).unwrap();
        let h2 = m.species_index("H2").unwrap();
        let o2 = m.species_index("O2").unwrap();
        // 2 H2 + (O2 + 3.76 N2): x_H2 = 2/6.76
        assert!((x[h2] - 2.0 / 6.76).abs() < 1e-12);
        assert!((x[o2] - 1.0 / 6.76).abs() < 1e-12);
        assert!(mole_fractions_at_phi(&m, "Q:1", "O2:1", 1.0).is_err());
        assert!(mole_fractions_at_phi(&m, "N2:1", "O2:1", 1.0).is_err());
        assert!(mole_fractions_at_phi(&m, "H2:1", "O2:1", -1.0).is_err());
    }

    /// A bare species name alone is amount 1, as Cantera takes it (`--fuel CH4`, the aliases
    /// the docs present); a bare name among several items is refused, naming it, and so is a
    /// malformed value.
    #[test]
    fn a_bare_species_name_is_one_mole_of_it() {
        let m = Mechanism::from_yaml(include_str!("../data/h2o2.yaml"), None).unwrap();
        for bare in ["H2", " H2 ", "{H2}", "h2"] {
            let x = mole_fractions_at_phi(&m, bare, "O2:1, N2:3.76", 1.0).unwrap();
            let y = mole_fractions_at_phi(&m, "H2:1", "O2:1, N2:3.76", 1.0).unwrap();
            assert_eq!(x, y, "{bare}");
        }
        assert_eq!(parse_amounts("CH4").unwrap(), [("CH4".to_string(), 1.0)]);
        assert_eq!(
            parse_amounts("n-dodecane").unwrap(),
            [("n-dodecane".to_string(), 1.0)]
        );
        assert_eq!(
            parse_amounts("O2:1, N2:3.76").unwrap(),
            [("O2".to_string(), 1.0), ("N2".to_string(), 3.76)]
        );
        let e = parse_amounts("O2, N2:3.76").unwrap_err().to_string();
        assert!(
            e.contains("item `O2` is not `name:value`")
                && e.contains("a bare species name is taken alone only"),
            "{e}"
        );
        let e = parse_amounts("H2:x").unwrap_err().to_string();
        assert!(e.contains("value `x` of `H2` is not a number"), "{e}");
        assert!(parse_amounts("").is_err());
        // an unknown bare name is answered with the nearest names
        let e = mole_fractions_at_phi(&m, "H3", "O2:1", 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown species `H3`; nearest:"), "{e}");
    }
}
