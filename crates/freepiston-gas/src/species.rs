//! One ideal-gas species: elemental composition, molar mass and NASA-7 thermodynamics.
//!
//! Molar quantities follow from the polynomials of [`Nasa7`]:
//! `cp = R_U (cp/R)`, `h = R_U T (h/RT)` (formation-inclusive, reference 298.15 K),
//! `u = h − R_U T`, `s° = R_U (s°/R)`. Mass quantities divide by the molar mass `M` [kg/mol].

use std::collections::BTreeMap;

use crate::elements::{self, KNOWN_ELEMENTS};
use crate::{GasError, Nasa7, R_U};

/// An ideal-gas species.
#[derive(Clone, Debug, PartialEq)]
pub struct Species {
    /// Name as given in the input (e.g. `"CO2"`).
    pub name: String,
    /// Atoms per molecule by canonical element symbol (`"C"`, `"H"`, `"O"`, `"N"`, `"Ar"`, …).
    pub elements: BTreeMap<String, f64>,
    /// Molar mass [kg/mol].
    pub molar_mass: f64,
    /// NASA-7 thermodynamic polynomials.
    pub thermo: Nasa7,
}

impl Species {
    /// Build a species, computing its molar mass [kg/mol] from the standard atomic weights
    /// of [`crate::elements`]. Element symbols are matched case-insensitively and stored in
    /// canonical spelling (`"AR"` → `"Ar"`).
    ///
    /// Errors: [`GasError::UnknownElement`] for an element without an atomic weight,
    /// [`GasError::InvalidSpeciesData`] for a negative or non-finite atom count or an empty
    /// composition.
    pub fn new(
        name: &str,
        composition: &[(&str, f64)],
        thermo: Nasa7,
    ) -> Result<Species, GasError> {
        let mut elements_map = BTreeMap::new();
        let mut molar_mass = 0.0;
        for &(symbol, count) in composition {
            let Some((canonical, weight)) = elements::lookup(symbol) else {
                return Err(GasError::UnknownElement {
                    species: name.to_string(),
                    element: symbol.to_string(),
                    known: KNOWN_ELEMENTS,
                });
            };
            if !(count.is_finite() && count >= 0.0) {
                return Err(GasError::InvalidSpeciesData {
                    species: name.to_string(),
                    field: format!("composition.{symbol}"),
                    problem: format!("is {count}; allowed: finite and >= 0"),
                });
            }
            *elements_map.entry(canonical.to_string()).or_insert(0.0) += count;
            molar_mass += count * weight;
        }
        if molar_mass <= 0.0 {
            return Err(GasError::InvalidSpeciesData {
                species: name.to_string(),
                field: "composition".to_string(),
                problem: "has no atoms".to_string(),
            });
        }
        Ok(Species {
            name: name.to_string(),
            elements: elements_map,
            molar_mass,
            thermo,
        })
    }

    /// Atoms of `element` per molecule (symbol matched case-insensitively); 0 if absent.
    pub fn atoms(&self, element: &str) -> f64 {
        self.elements
            .iter()
            .find(|(s, _)| s.eq_ignore_ascii_case(element))
            .map_or(0.0, |(_, &n)| n)
    }

    /// Specific gas constant `R = R_U / M` [J/(kg K)].
    pub fn gas_constant(&self) -> f64 {
        R_U / self.molar_mass
    }

    /// Molar heat capacity at constant pressure `cp(T)` [J/(mol K)].
    pub fn cp_molar(&self, t: f64) -> f64 {
        R_U * self.thermo.cp_over_r(t)
    }

    /// Molar enthalpy `h(T)` [J/mol], including the enthalpy of formation at 298.15 K.
    pub fn h_molar(&self, t: f64) -> f64 {
        R_U * self.thermo.h_over_r(t)
    }

    /// Molar internal energy `u = h − R_U T` [J/mol].
    pub fn u_molar(&self, t: f64) -> f64 {
        R_U * (self.thermo.h_over_r(t) - t)
    }

    /// Molar standard entropy `s°(T)` at `P_REF` [J/(mol K)].
    pub fn s0_molar(&self, t: f64) -> f64 {
        R_U * self.thermo.s_over_r(t)
    }

    /// Specific heat capacity at constant pressure [J/(kg K)].
    pub fn cp_mass(&self, t: f64) -> f64 {
        self.cp_molar(t) / self.molar_mass
    }

    /// Specific enthalpy [J/kg], formation-inclusive.
    pub fn h_mass(&self, t: f64) -> f64 {
        self.h_molar(t) / self.molar_mass
    }

    /// Specific internal energy [J/kg], formation-inclusive.
    pub fn u_mass(&self, t: f64) -> f64 {
        self.u_molar(t) / self.molar_mass
    }

    /// Specific standard entropy at `P_REF` [J/(kg K)].
    pub fn s0_mass(&self, t: f64) -> f64 {
        self.s0_molar(t) / self.molar_mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn argon() -> Species {
        let a = [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366];
        Species::new("AR", &[("AR", 1.0)], Nasa7::single_range(300.0, 5000.0, a)).unwrap()
    }

    #[test]
    fn molar_mass_and_canonical_symbols() {
        let ar = argon();
        assert_eq!(ar.molar_mass, 39.95e-3);
        assert_eq!(ar.elements.get("Ar"), Some(&1.0));
        assert_eq!(ar.atoms("ar"), 1.0);
        assert_eq!(ar.atoms("C"), 0.0);
    }

    #[test]
    fn monatomic_gas_has_cp_five_halves_r() {
        let ar = argon();
        // Exact up to round-off: cp/R = 2.5 for all T.
        assert!((ar.cp_molar(1234.0) - 2.5 * R_U).abs() < 1e-12);
        assert!((ar.cp_mass(500.0) * ar.molar_mass - 2.5 * R_U).abs() < 1e-10);
        // h(T_REF) ~ 0 for an element in its reference state: a1*298.15 + a6 = -0.0 (a6 is
        // -745.375 = -2.5*298.15): round-off of the 7-digit coefficient.
        assert!(ar.h_molar(crate::T_REF).abs() < 1e-6);
    }

    #[test]
    fn unknown_element_and_bad_count_are_errors() {
        let p = argon().thermo;
        assert!(matches!(
            Species::new("X", &[("Zz", 1.0)], p.clone()),
            Err(GasError::UnknownElement { .. })
        ));
        assert!(matches!(
            Species::new("X", &[("C", -1.0)], p.clone()),
            Err(GasError::InvalidSpeciesData { .. })
        ));
        assert!(matches!(
            Species::new("X", &[], p),
            Err(GasError::InvalidSpeciesData { .. })
        ));
    }
}
