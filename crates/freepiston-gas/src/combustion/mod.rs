//! Combustion chemistry without kinetics: oxygen demand, complete-combustion stoichiometry,
//! stoichiometric air–fuel ratio, lower heating value, complete-combustion products and the
//! adiabatic flame temperature ([`adiabatic_flame_temperature`]).
//!
//! Complete combustion of a fuel `C_c H_h O_o N_n` (Turns, *Introduction to Combustion*,
//! §2.3):
//!
//! ```text
//! C_c H_h O_o N_n + (c + h/4 − o/2) O2  →  c CO2 + (h/2) H2O + (n/2) N2
//! ```
//!
//! No dissociation, no CO or H2 in the products: lean mixtures keep their excess O2, rich ones
//! their unburned fuel.

mod flame;

pub use flame::{adiabatic_flame_temperature, Constraint, FlameResult};

use crate::{GasError, Species, SpeciesSet, T_REF};

/// Elements a fuel may contain (their complete-combustion products are CO2, H2O, N2).
const FUEL_ELEMENTS: [&str; 4] = ["C", "H", "O", "N"];

/// Oxygen demand of a species for complete combustion, `C + H/4 − O/2` [mol O2 / mol].
/// Positive for fuels, zero for CO2, H2O and N2, negative for oxygen carriers (O2: −1).
pub fn oxygen_demand(sp: &Species) -> f64 {
    sp.atoms("C") + sp.atoms("H") / 4.0 - sp.atoms("O") / 2.0
}

/// `true` if `sp` burns: it contains C or H, only the elements C, H, O, N, and has a positive
/// [`oxygen_demand`]. So C3H8, CH4, CO, H2 and the alkanes are fuels; CO2, H2O, OH, O2, N2 and
/// Ar are not.
pub fn is_fuel(sp: &Species) -> bool {
    only_fuel_elements(sp).is_ok()
        && (sp.atoms("C") > 0.0 || sp.atoms("H") > 0.0)
        && oxygen_demand(sp) > 0.0
}

/// The first element of `sp` (with a positive count) that is not C, H, O or N.
fn only_fuel_elements(sp: &Species) -> Result<(), String> {
    match sp
        .elements
        .iter()
        .find(|(el, &n)| n > 0.0 && !FUEL_ELEMENTS.iter().any(|f| f.eq_ignore_ascii_case(el)))
    {
        Some((el, _)) => Err(el.clone()),
        None => Ok(()),
    }
}

/// Index of a species needed by a reaction, or [`GasError::MissingSpecies`].
fn needed(
    set: &SpeciesSet,
    name: &'static str,
    needed_for: &'static str,
) -> Result<usize, GasError> {
    set.index(name).ok_or(GasError::MissingSpecies {
        species: name,
        needed_for,
    })
}

/// Checked species index.
fn checked(set: &SpeciesSet, k: usize) -> Result<&Species, GasError> {
    set.species().get(k).ok_or(GasError::IndexOutOfRange {
        index: k,
        len: set.len(),
    })
}

/// Checked mass-fraction slice: right length, every entry finite and `>= 0`.
fn check_fractions(set: &SpeciesSet, y: &[f64]) -> Result<(), GasError> {
    if y.len() != set.len() {
        return Err(GasError::LengthMismatch {
            what: "mass fractions",
            expected: set.len(),
            found: y.len(),
        });
    }
    match set
        .species()
        .iter()
        .zip(y)
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    {
        Some((sp, &v)) => Err(GasError::InvalidFraction {
            species: sp.name.clone(),
            value: v,
        }),
        None => Ok(()),
    }
}

/// Mass of each species produced per kg of `fuel` burned completely [kg/kg]:
/// `ν_k M_k / M_fuel` with the molar coefficients of the module's reaction. The fuel entry is
/// −1, O2 is negative, CO2 and H2O (and N2 for N-containing fuels) are positive; the entries
/// sum to zero (mass conservation, to round-off).
///
/// Errors: [`GasError::IndexOutOfRange`], [`GasError::UnsupportedFuelElement`],
/// [`GasError::NotAFuel`], [`GasError::MissingSpecies`] if O2 or a needed product (CO2 for a
/// fuel with carbon, H2O with hydrogen, N2 with nitrogen) is not in the set.
pub fn reaction_mass_coefficients(set: &SpeciesSet, fuel: usize) -> Result<Vec<f64>, GasError> {
    let sp = checked(set, fuel)?;
    if let Err(element) = only_fuel_elements(sp) {
        return Err(GasError::UnsupportedFuelElement {
            species: sp.name.clone(),
            element,
        });
    }
    if !is_fuel(sp) {
        return Err(GasError::NotAFuel {
            species: sp.name.clone(),
            oxygen_demand: oxygen_demand(sp),
        });
    }
    const WHAT: &str = "complete combustion";
    let mut nu = vec![0.0; set.len()];
    nu[fuel] = -1.0;
    // (species, mol per mol fuel); the fuel itself is never one of these (not a fuel).
    let terms = [
        ("O2", -oxygen_demand(sp)),
        ("CO2", sp.atoms("C")),
        ("H2O", sp.atoms("H") / 2.0),
        ("N2", sp.atoms("N") / 2.0),
    ];
    for (name, moles) in terms {
        if moles != 0.0 {
            let k = needed(set, name, WHAT)?;
            nu[k] += moles * set.get(k).molar_mass / sp.molar_mass;
        }
    }
    Ok(nu)
}

/// O2 needed per kg of species `k` [kg O2 / kg]; 0 for non-fuels.
fn o2_per_kg(set: &SpeciesSet, k: usize, m_o2: f64) -> f64 {
    let sp = set.get(k);
    if is_fuel(sp) {
        oxygen_demand(sp) * m_o2 / sp.molar_mass
    } else {
        0.0
    }
}

/// Stoichiometric air–fuel ratio [kg air / kg fuel]: the mass of oxidiser of composition
/// `air_y` (mass fractions over `set`) that supplies exactly the O2 for complete combustion
/// of 1 kg of `fuel`. Fuels contained in `air_y` itself are accounted for:
/// `AFR = m_O2,fuel / (Y_O2,air − Σ_fuels Y_k,air m_O2,k)`.
///
/// With dry air ([`crate::dry_air_mole_fractions`]) this gives 15.67 for propane, 15.18 for
/// n-heptane and 15.02 for n-dodecane (models.md §12).
///
/// Errors: those of [`reaction_mass_coefficients`], [`GasError::LengthMismatch`],
/// [`GasError::InvalidFraction`], [`GasError::NoOxygen`] if the oxidiser has no net O2.
pub fn stoichiometric_air_fuel_ratio(
    set: &SpeciesSet,
    fuel: usize,
    air_y: &[f64],
) -> Result<f64, GasError> {
    check_fractions(set, air_y)?;
    let nu = reaction_mass_coefficients(set, fuel)?;
    let o2 = needed(set, "O2", "the air-fuel ratio")?;
    let m_o2 = set.get(o2).molar_mass;
    let fuels_in_air: f64 = (0..set.len())
        .map(|k| air_y[k] * o2_per_kg(set, k, m_o2))
        .sum();
    let net_o2 = air_y[o2] - fuels_in_air;
    if net_o2.is_nan() || net_o2 <= 0.0 {
        return Err(GasError::NoOxygen { net_o2 });
    }
    Ok(-nu[o2] / net_o2)
}

/// Lower heating value of `fuel` [J/kg]: `−Σ_k ν_k h_k(T_REF)` with the mass coefficients of
/// [`reaction_mass_coefficients`] and NASA-7 enthalpies at 298.15 K, water as vapour, fuel as
/// gas. Propane 46.35 MJ/kg, n-heptane 44.91, n-dodecane 44.46 (models.md §12). For a liquid
/// fuel subtract its latent heat (≈ 0.365 MJ/kg n-heptane, 0.36 MJ/kg n-dodecane).
///
/// Errors: those of [`reaction_mass_coefficients`].
pub fn lower_heating_value(set: &SpeciesSet, fuel: usize) -> Result<f64, GasError> {
    let nu = reaction_mass_coefficients(set, fuel)?;
    Ok(-set
        .species()
        .iter()
        .zip(&nu)
        .map(|(s, n)| n * s.h_mass(T_REF))
        .sum::<f64>())
}

/// Mass fractions after complete combustion of the mixture `y` [kg/kg]: every fuel (see
/// [`is_fuel`]) is burned to CO2 + H2O as far as the O2 allows. Lean or stoichiometric: all
/// fuel burns, the excess O2 stays. Rich: all O2 is used and every fuel burns the same
/// fraction `φ = Y_O2 / Σ_f Y_f m_O2,f` of itself, the rest staying unburned. Non-fuels
/// (N2, Ar, OH, …) are untouched. Mass is conserved; negative round-off residues are set to 0.
///
/// Errors: [`GasError::LengthMismatch`], [`GasError::InvalidFraction`], and those of
/// [`reaction_mass_coefficients`] for a fuel present in `y`.
pub fn complete_combustion(set: &SpeciesSet, y: &[f64]) -> Result<Vec<f64>, GasError> {
    check_fractions(set, y)?;
    let mut out = y.to_vec();
    let fuels: Vec<usize> = (0..set.len())
        .filter(|&k| y[k] > 0.0 && is_fuel(set.get(k)))
        .collect();
    if fuels.is_empty() {
        return Ok(out);
    }
    let o2 = needed(set, "O2", "complete combustion")?;
    let m_o2 = set.get(o2).molar_mass;
    let need: f64 = fuels.iter().map(|&k| y[k] * o2_per_kg(set, k, m_o2)).sum();
    let burned = (y[o2] / need).min(1.0);
    if burned <= 0.0 {
        return Ok(out);
    }
    for &f in &fuels {
        let nu = reaction_mass_coefficients(set, f)?;
        let m = burned * y[f];
        out.iter_mut().zip(&nu).for_each(|(o, n)| *o += m * n);
    }
    if burned < 1.0 {
        out[o2] = 0.0;
    } else {
        for &f in &fuels {
            out[f] = 0.0;
        }
    }
    out.iter_mut().for_each(|v| *v = v.max(0.0));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dry_air_mole_fractions;

    fn set_and_air() -> (SpeciesSet, Vec<f64>) {
        let set = SpeciesSet::builtin();
        let air = set
            .mass_fractions_from_moles(&dry_air_mole_fractions())
            .unwrap();
        (set, air)
    }

    #[test]
    fn oxygen_demand_and_fuel_classification() {
        let set = SpeciesSet::builtin();
        let sp = |n: &str| set.get(set.require(n).unwrap());
        assert_eq!(oxygen_demand(sp("C3H8")), 5.0);
        assert_eq!(oxygen_demand(sp("NC7H16")), 11.0);
        assert_eq!(oxygen_demand(sp("NC12H26")), 18.5);
        assert_eq!(oxygen_demand(sp("O2")), -1.0);
        assert_eq!(oxygen_demand(sp("CO2")), 0.0);
        for f in ["C3H8", "CH4", "CO", "H2", "NC7H16", "NC12H26"] {
            assert!(is_fuel(sp(f)), "{f}");
        }
        for n in ["N2", "O2", "AR", "CO2", "H2O", "OH"] {
            assert!(!is_fuel(sp(n)), "{n}");
        }
    }

    #[test]
    fn mass_coefficients_conserve_mass() {
        let set = SpeciesSet::builtin();
        for f in ["C3H8", "CH4", "CO", "H2", "NC7H16", "NC12H26"] {
            let k = set.require(f).unwrap();
            let nu = reaction_mass_coefficients(&set, k).unwrap();
            // Molar masses come from the same atomic weights: zero to round-off.
            assert!(nu.iter().sum::<f64>().abs() < 1e-14, "{f}");
            assert_eq!(nu[k], -1.0);
            assert!(nu[set.require("O2").unwrap()] < 0.0);
        }
    }

    #[test]
    fn lower_heating_values_match_models_md() {
        // models.md §12: C3H8 46.35, n-C7H16 44.91, n-C12H26 44.46 MJ/kg (vapour); the brief
        // asks for 0.5 %, but the polynomials are the same as those used there, so the values
        // must agree to the 4 quoted digits (±0.005 MJ/kg plus margin: 0.01 MJ/kg).
        let set = SpeciesSet::builtin();
        for (f, lhv) in [("C3H8", 46.35), ("NC7H16", 44.91), ("NC12H26", 44.46)] {
            let got = lower_heating_value(&set, set.require(f).unwrap()).unwrap() / 1e6;
            assert!((got - lhv).abs() < 0.01, "{f}: {got}");
            assert!((got - lhv).abs() < 0.005 * lhv);
        }
    }

    #[test]
    fn stoichiometric_afr_with_dry_air_matches_models_md() {
        // models.md §12: 15.67, 15.18, 15.02 (4 digits, dry air M = 28.965): 0.3 % tolerance
        // as the brief asks; the molar masses differ from those behind the table only in the
        // 5th digit.
        let (set, air) = set_and_air();
        for (f, afr) in [("C3H8", 15.67), ("NC7H16", 15.18), ("NC12H26", 15.02)] {
            let got = stoichiometric_air_fuel_ratio(&set, set.require(f).unwrap(), &air).unwrap();
            assert!((got - afr).abs() < 0.003 * afr, "{f}: {got}");
        }
    }

    #[test]
    fn afr_with_o2_plus_3_76_n2() {
        // models.md §12: propane with "O2 + 3.76 N2" gives 15.57 (to 4 digits: ±0.01).
        let set = SpeciesSet::builtin();
        let air = set
            .mass_fractions_from_moles(&[("O2".into(), 1.0), ("N2".into(), 3.76)])
            .unwrap();
        let got = stoichiometric_air_fuel_ratio(&set, set.require("C3H8").unwrap(), &air).unwrap();
        assert!((got - 15.57).abs() < 0.01, "{got}");
    }

    #[test]
    fn complete_combustion_lean_stoichiometric_and_rich() {
        let (set, air) = set_and_air();
        let c3 = set.require("C3H8").unwrap();
        let (o2, co2, h2o) = (1, 3, 4);
        let afr = stoichiometric_air_fuel_ratio(&set, c3, &air).unwrap();
        let mix = |phi: f64| -> Vec<f64> {
            let mf = phi / (phi + afr);
            let mut y: Vec<f64> = air.iter().map(|a| a * (1.0 - mf)).collect();
            y[c3] += mf;
            y
        };
        // Stoichiometric: no fuel and (to round-off) no O2 left.
        let p = complete_combustion(&set, &mix(1.0)).unwrap();
        assert_eq!(p[c3], 0.0);
        assert!(p[o2] < 1e-15);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        // Molar ratio CO2/H2O = 3/4; the air's own CO2 (0.036 % of 23.9 mol air per mol fuel
        // = 0.009 mol) raises it by 0.3 %, hence the 0.005 tolerance.
        let x = set.mole_fractions(&p);
        assert!((x[co2] / x[h2o] - 0.75).abs() < 0.005);
        // Lean: O2 left, fuel gone.
        let p = complete_combustion(&set, &mix(0.5)).unwrap();
        assert_eq!(p[c3], 0.0);
        assert!(p[o2] > 0.05);
        // Rich: O2 gone, half of the fuel left at φ = 2.
        let y = mix(2.0);
        let p = complete_combustion(&set, &y).unwrap();
        assert_eq!(p[o2], 0.0);
        assert!((p[c3] - 0.5 * y[c3]).abs() < 1e-12);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        // No fuel: unchanged.
        assert_eq!(complete_combustion(&set, &air).unwrap(), air);
    }

    #[test]
    fn errors_name_the_problem() {
        let set = SpeciesSet::builtin();
        assert!(matches!(
            reaction_mass_coefficients(&set, 3),
            Err(GasError::NotAFuel { species, .. }) if species == "CO2"
        ));
        assert!(matches!(
            reaction_mass_coefficients(&set, 99),
            Err(GasError::IndexOutOfRange { index: 99, .. })
        ));
        let no_co2 = set.subset(&["N2", "O2", "H2O", "C3H8"]).unwrap();
        assert!(matches!(
            reaction_mass_coefficients(&no_co2, 3),
            Err(GasError::MissingSpecies { species: "CO2", .. })
        ));
        assert!(matches!(
            lower_heating_value(&no_co2, 3),
            Err(GasError::MissingSpecies { species: "CO2", .. })
        ));
        let n2_only = set.subset(&["N2", "O2", "CO2", "H2O", "C3H8"]).unwrap();
        let mut y = vec![0.0; 5];
        y[0] = 1.0;
        assert!(matches!(
            stoichiometric_air_fuel_ratio(&n2_only, 4, &y),
            Err(GasError::NoOxygen { .. })
        ));
        assert!(matches!(
            complete_combustion(&n2_only, &[0.5, 0.5]),
            Err(GasError::LengthMismatch { .. })
        ));
        assert!(matches!(
            complete_combustion(&n2_only, &[1.1, -0.1, 0.0, 0.0, 0.0]),
            Err(GasError::InvalidFraction { species, .. }) if species == "O2"
        ));
        // A fuel with an unsupported element.
        let hcl =
            Species::new("HCl", &[("H", 1.0), ("Cl", 1.0)], set.get(0).thermo.clone()).unwrap();
        let mut list = set.species().to_vec();
        list.push(hcl);
        let with_hcl = SpeciesSet::new(list).unwrap();
        assert!(!is_fuel(with_hcl.get(12)));
        assert!(matches!(
            reaction_mass_coefficients(&with_hcl, 12),
            Err(GasError::UnsupportedFuelElement { element, .. }) if element == "Cl"
        ));
    }
}
