//! Gas media for freepiston.
//!
//! - [`Nasa7`] polynomials and [`Species`] read from Cantera YAML ([`SpeciesSet::from_cantera_yaml`])
//!   or the built-in set ([`SpeciesSet::builtin`]: GRI-Mech 3.0 N2, O2, AR, CO2, H2O, C3H8, CO,
//!   H2, OH, CH4; LLNL n-heptane `NC7H16`; Reitz/LLNL n-dodecane `NC12H26`).
//! - The [`Medium`] trait: per-mass properties of a mixture given mass fractions `y`, and the
//!   inverse `T(u)`, `T(h)`. Two media: [`IdealGasMixture`] (NASA-7 per species) and
//!   [`PerfectGas`] (constant γ and R, formation enthalpies kept).
//! - [`combustion`]: oxygen demand, stoichiometric air–fuel ratio, lower heating value,
//!   complete-combustion products and the adiabatic flame temperature.
//!
//! SI units throughout (kg, mol, J, K, Pa). Enthalpies and internal energies are
//! formation-inclusive (elements in their reference state at 298.15 K have h = 0), so burning
//! at constant `u` releases the heat of reaction without a separate source term
//! (models.md §8). The crate does no I/O beyond parsing text it is given.
//!
//! ```
//! use freepiston_gas::*;
//! let set = SpeciesSet::builtin();
//! let air = set.mass_fractions_from_moles(&dry_air_mole_fractions())?;
//! let gas = IdealGasMixture::new(set);
//! let g = gas.gamma(&air, 300.0);
//! assert!((g - 1.400).abs() < 1e-3); // dry air at 300 K
//! # Ok::<(), GasError>(())
//! ```

#![warn(missing_docs)]

pub mod cantera_yaml;
pub mod combustion;
pub mod composition;
pub mod elements;
pub mod error;
pub mod ideal_gas;
pub mod medium;
pub mod nasa7;
pub mod perfect_gas;
pub mod species;
pub mod species_set;

pub use combustion::{
    adiabatic_flame_temperature, complete_combustion, is_fuel, lower_heating_value, oxygen_demand,
    reaction_mass_coefficients, stoichiometric_air_fuel_ratio, Constraint, FlameResult,
};
pub use composition::{dry_air_mole_fractions, parse_composition};
pub use error::GasError;
pub use ideal_gas::IdealGasMixture;
pub use medium::{Medium, Props, T_SOLVE_MAX, T_SOLVE_MIN};
pub use nasa7::Nasa7;
pub use perfect_gas::PerfectGas;
pub use species::Species;
pub use species_set::SpeciesSet;

/// Universal gas constant `R_U` [J/(mol K)] (CODATA 2018, exact since the 2019 SI).
pub const R_U: f64 = 8.314462618;

/// Reference temperature of the formation enthalpies in the NASA polynomials \[K\].
pub const T_REF: f64 = 298.15;

/// Reference (standard-state) pressure of the NASA polynomials' entropy, 1 atm \[Pa\].
pub const P_REF: f64 = 101_325.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_yaml_parses_and_media_are_object_safe() {
        let set = SpeciesSet::builtin();
        let media: Vec<Box<dyn Medium>> = vec![
            Box::new(IdealGasMixture::new(set.clone())),
            Box::new(PerfectGas::new(set, 1.4, 287.0).unwrap()),
        ];
        for m in &media {
            assert_eq!(m.species_set().len(), 12);
        }
    }

    #[test]
    fn dry_air_mean_molar_mass_and_o2_ratio() {
        // models.md §12: M = 28.965 g/mol (quoted to 5 digits: ±0.0005 plus margin), 4.773
        // mol air per mol O2.
        let set = SpeciesSet::builtin();
        let y = set
            .mass_fractions_from_moles(&dry_air_mole_fractions())
            .unwrap();
        let m = set.mean_molar_mass(&y) * 1e3;
        assert!((m - 28.965).abs() < 1e-3, "{m}");
        let x = set.mole_fractions(&y);
        assert!((1.0 / x[1] - 4.773).abs() < 2e-3);
    }

    #[test]
    fn shared_mechanism_files_parse_when_present() {
        // The Cantera files of /work/shared are not part of the crate; check them when the
        // workspace has them (developer machines), skip silently elsewhere.
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mechanisms");
        for (file, n) in [
            ("gri30.yaml", 53),
            ("air.yaml", 8),
            ("nDodecane_Reitz.yaml", 100),
        ] {
            let Ok(text) = std::fs::read_to_string(dir.join(file)) else {
                continue;
            };
            let set = SpeciesSet::from_cantera_yaml(&text).unwrap();
            assert_eq!(set.len(), n, "{file}");
            if file == "nDodecane_Reitz.yaml" {
                // The builtin NC12H26 is this file's c12h26.
                let k = set.require("NC12H26").unwrap();
                let b = SpeciesSet::builtin();
                let kb = b.require("NC12H26").unwrap();
                assert_eq!(set.get(k).thermo, b.get(kb).thermo);
                assert_eq!(set.get(k).molar_mass, b.get(kb).molar_mass);
            }
            if file == "gri30.yaml" {
                let b = SpeciesSet::builtin();
                for sp in b.species().iter().take(10) {
                    let k = set.require(&sp.name).unwrap();
                    assert_eq!(&set.get(k).thermo, &sp.thermo, "{}", sp.name);
                }
            }
        }
    }
}
