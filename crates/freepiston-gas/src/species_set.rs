//! An ordered set of species with a name index, and conversions between mole and mass
//! fractions.
//!
//! Conversions (mass fraction `Y_k`, mole fraction `X_k`, molar mass `M_k`):
//!
//! ```text
//! Y_k = X_k M_k / Σ_j X_j M_j        X_k = (Y_k/M_k) / Σ_j (Y_j/M_j)        M = 1 / Σ_k (Y_k/M_k)
//! ```

use std::collections::HashMap;
use std::sync::OnceLock;

use crate::cantera_yaml;
use crate::{GasError, Species};

/// Alias groups for names that mechanisms spell differently. A name in a group (compared in
/// lower case) finds a species named by any other member of the same group.
const ALIASES: &[&[&str]] = &[
    &["nc7h16", "n-c7h16", "c7h16", "n-heptane", "heptane"],
    &["nc12h26", "n-c12h26", "c12h26", "n-dodecane", "dodecane"],
    &["c3h8", "propane"],
    &["ch4", "methane"],
    &["ar", "argon"],
];

/// The built-in species file, embedded at compile time.
const BUILTIN_YAML: &str = include_str!("../data/species.yaml");

/// An ordered list of species plus a name index. The order defines the meaning of every
/// per-species slice (mass fractions `y`, mass coefficients, …) used with this set.
#[derive(Clone, Debug)]
pub struct SpeciesSet {
    species: Vec<Species>,
    exact: HashMap<String, usize>,
    lower: HashMap<String, usize>,
}

impl SpeciesSet {
    /// Build a set from species in the given order.
    ///
    /// Errors: [`GasError::DuplicateSpecies`] if two species share a name (exact match).
    pub fn new(species: Vec<Species>) -> Result<SpeciesSet, GasError> {
        let mut exact = HashMap::with_capacity(species.len());
        let mut lower = HashMap::with_capacity(species.len());
        for (k, sp) in species.iter().enumerate() {
            if exact.insert(sp.name.clone(), k).is_some() {
                return Err(GasError::DuplicateSpecies {
                    name: sp.name.clone(),
                });
            }
            // First species wins a case-insensitive tie; exact matches are tried first anyway.
            lower.entry(sp.name.to_lowercase()).or_insert(k);
        }
        Ok(SpeciesSet {
            species,
            exact,
            lower,
        })
    }

    /// Read the top-level `species:` list of a Cantera YAML file (see [`crate::cantera_yaml`]
    /// for the accepted format). Molar masses come from the built-in atomic-weight table.
    ///
    /// Errors: [`GasError::Yaml`], [`GasError::InvalidSpeciesData`],
    /// [`GasError::UnsupportedThermo`] (names the species and lists the supported models),
    /// [`GasError::UnknownElement`], [`GasError::DuplicateSpecies`].
    pub fn from_cantera_yaml(text: &str) -> Result<SpeciesSet, GasError> {
        SpeciesSet::new(cantera_yaml::parse_species(text)?)
    }

    /// The built-in species (`data/species.yaml`): N2, O2, AR, CO2, H2O, C3H8, CO, H2, OH,
    /// CH4 (GRI-Mech 3.0), NC7H16 (LLNL) and NC12H26 (Reitz/LLNL), in that order.
    pub fn builtin() -> SpeciesSet {
        static BUILTIN: OnceLock<SpeciesSet> = OnceLock::new();
        BUILTIN
            .get_or_init(|| {
                // The embedded file is part of the crate and is parsed by a unit test, so a
                // failure here is a build defect, not a user-input error.
                SpeciesSet::from_cantera_yaml(BUILTIN_YAML)
                    .expect("embedded data/species.yaml must parse (checked by tests)")
            })
            .clone()
    }

    /// A new set holding the named species, in the order given (names resolved as by
    /// [`SpeciesSet::index`]).
    ///
    /// Errors: [`GasError::UnknownSpecies`], [`GasError::DuplicateSpecies`] if two names
    /// resolve to the same species.
    pub fn subset(&self, names: &[&str]) -> Result<SpeciesSet, GasError> {
        let mut out = Vec::with_capacity(names.len());
        for name in names {
            let k = self.require(name)?;
            out.push(self.species[k].clone());
        }
        SpeciesSet::new(out)
    }

    /// Number of species.
    pub fn len(&self) -> usize {
        self.species.len()
    }

    /// `true` if the set has no species.
    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }

    /// All species, in set order.
    pub fn species(&self) -> &[Species] {
        &self.species
    }

    /// Species `k`.
    ///
    /// # Panics
    /// If `k >= self.len()`; use `species().get(k)` for a checked access.
    pub fn get(&self, k: usize) -> &Species {
        &self.species[k]
    }

    /// Index of a species by name: exact match first, then case-insensitive, then through the
    /// alias groups (`"n-C7H16"`, `"C7H16"`, `"NC7H16"`, `"nc7h16"`, `"n-heptane"` all find
    /// n-heptane; likewise `"n-C12H26"`, `"C12H26"`, `"NC12H26"`, `"c12h26"` for n-dodecane,
    /// `"propane"` for C3H8, `"methane"` for CH4, `"Ar"`/`"AR"`/`"argon"` for argon).
    pub fn index(&self, name: &str) -> Option<usize> {
        let name = name.trim();
        if let Some(&k) = self.exact.get(name) {
            return Some(k);
        }
        let lower = name.to_lowercase();
        if let Some(&k) = self.lower.get(&lower) {
            return Some(k);
        }
        ALIASES
            .iter()
            .find(|group| group.contains(&lower.as_str()))
            .and_then(|group| {
                group
                    .iter()
                    .find_map(|alias| self.lower.get(*alias).copied())
            })
    }

    /// Like [`SpeciesSet::index`], but an unknown name is an error
    /// ([`GasError::UnknownSpecies`]) listing the three nearest names (edit distance).
    pub fn require(&self, name: &str) -> Result<usize, GasError> {
        self.index(name).ok_or_else(|| GasError::UnknownSpecies {
            name: name.to_string(),
            nearest: self.nearest_names(name, 3),
        })
    }

    /// Species names, in set order.
    pub fn names(&self) -> Vec<&str> {
        self.species.iter().map(|s| s.name.as_str()).collect()
    }

    /// Mass fractions over the set from `(name, mole fraction or amount)` pairs, normalised to
    /// sum to 1. Species not listed get 0; a name listed twice is summed.
    ///
    /// Errors: [`GasError::UnknownSpecies`], [`GasError::InvalidFraction`] (negative or not
    /// finite), [`GasError::ZeroComposition`].
    pub fn mass_fractions_from_moles(&self, x: &[(String, f64)]) -> Result<Vec<f64>, GasError> {
        self.normalised(x, true)
    }

    /// Mass fractions over the set from `(name, mass fraction or mass)` pairs, normalised to
    /// sum to 1. Errors as [`SpeciesSet::mass_fractions_from_moles`].
    pub fn mass_fractions_from_masses(&self, y: &[(String, f64)]) -> Result<Vec<f64>, GasError> {
        self.normalised(y, false)
    }

    fn normalised(&self, pairs: &[(String, f64)], moles: bool) -> Result<Vec<f64>, GasError> {
        let mut y = vec![0.0; self.len()];
        for (name, value) in pairs {
            let k = self.require(name)?;
            if !(value.is_finite() && *value >= 0.0) {
                return Err(GasError::InvalidFraction {
                    species: name.clone(),
                    value: *value,
                });
            }
            y[k] += if moles {
                value * self.species[k].molar_mass
            } else {
                *value
            };
        }
        let total: f64 = y.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(GasError::ZeroComposition);
        }
        y.iter_mut().for_each(|v| *v /= total);
        Ok(y)
    }

    /// Mole fractions from mass fractions `y` (one per species, extra entries ignored).
    /// All zeros if `y` has no positive entry.
    pub fn mole_fractions(&self, y: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = self
            .species
            .iter()
            .zip(y)
            .map(|(s, yk)| yk / s.molar_mass)
            .collect();
        x.resize(self.len(), 0.0);
        let total: f64 = x.iter().sum();
        if total > 0.0 {
            x.iter_mut().for_each(|v| *v /= total);
        }
        x
    }

    /// Mean molar mass `M = 1/Σ(Y_k/M_k)` [kg/mol] of mass fractions `y`.
    pub fn mean_molar_mass(&self, y: &[f64]) -> f64 {
        let n: f64 = self
            .species
            .iter()
            .zip(y)
            .map(|(s, yk)| yk / s.molar_mass)
            .sum();
        1.0 / n
    }

    /// Up to `n` species names nearest to `name` (case-insensitive Levenshtein distance).
    fn nearest_names(&self, name: &str, n: usize) -> Vec<String> {
        let target = name.to_lowercase();
        let mut scored: Vec<(usize, usize)> = self
            .species
            .iter()
            .enumerate()
            .map(|(k, s)| (levenshtein(&target, &s.name.to_lowercase()), k))
            .collect();
        scored.sort();
        // only names close enough to be a misspelling (at most half the longer name's length
        // away, or 2 edits): "gasoline" is far from every species, and N2, O2, AR would mislead
        scored
            .into_iter()
            .filter(|&(d, k)| {
                d <= (target
                    .chars()
                    .count()
                    .max(self.species[k].name.chars().count())
                    / 2)
                .max(2)
            })
            .take(n)
            .map(|(_, k)| self.species[k].name.clone())
            .collect()
    }
}

/// Edit distance (insertions, deletions, substitutions) between two strings, by characters.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_composition;

    #[test]
    fn builtin_set_has_the_canonical_names_in_order() {
        let set = SpeciesSet::builtin();
        assert_eq!(
            set.names(),
            [
                "N2", "O2", "AR", "CO2", "H2O", "C3H8", "CO", "H2", "OH", "CH4", "NC7H16",
                "NC12H26"
            ]
        );
        assert!(!set.is_empty());
        assert_eq!(set.len(), 12);
    }

    #[test]
    fn aliases_and_case() {
        let set = SpeciesSet::builtin();
        let hept = set.index("NC7H16");
        assert!(hept.is_some());
        for n in ["n-C7H16", "C7H16", "nc7h16", "n-heptane"] {
            assert_eq!(set.index(n), hept, "{n}");
        }
        let dod = set.index("NC12H26");
        for n in ["n-C12H26", "C12H26", "c12h26"] {
            assert_eq!(set.index(n), dod, "{n}");
        }
        assert_eq!(set.index("Ar"), set.index("AR"));
        assert_eq!(set.index("co2"), Some(3));
        assert_eq!(set.index("XYZ"), None);
    }

    #[test]
    fn aliases_work_for_other_spellings_in_the_file() {
        // nDodecane_Reitz.yaml spells n-dodecane `c12h26`; the canonical name must find it.
        let text = include_str!("../data/species.yaml").replace("name: NC12H26", "name: c12h26");
        let set = SpeciesSet::from_cantera_yaml(&text).unwrap();
        assert_eq!(set.index("NC12H26"), set.index("c12h26"));
        assert!(set.index("n-C12H26").is_some());
    }

    #[test]
    fn unknown_species_error_lists_nearest_names() {
        let set = SpeciesSet::builtin();
        match set.require("C02") {
            Err(GasError::UnknownSpecies { name, nearest }) => {
                assert_eq!(name, "C02");
                assert_eq!(nearest.len(), 3);
                assert!(nearest.contains(&"CO2".to_string()), "{nearest:?}");
            }
            other => panic!("{other:?}"),
        }
        // a word far from every species gets no "nearest" list (N2, O2, AR for "gasoline")
        match set.require("gasoline") {
            Err(GasError::UnknownSpecies { nearest, .. }) => {
                assert!(nearest.is_empty(), "{nearest:?}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn subset_keeps_order_and_refuses_duplicates() {
        let set = SpeciesSet::builtin();
        let sub = set.subset(&["O2", "n2", "n-C7H16"]).unwrap();
        assert_eq!(sub.names(), ["O2", "N2", "NC7H16"]);
        assert!(matches!(
            set.subset(&["N2", "n2"]),
            Err(GasError::DuplicateSpecies { .. })
        ));
        assert!(matches!(
            set.subset(&["N2", "Q"]),
            Err(GasError::UnknownSpecies { .. })
        ));
    }

    #[test]
    fn mole_mass_round_trip() {
        let set = SpeciesSet::builtin();
        let x = parse_composition("N2:0.79, O2:0.21").unwrap();
        let y = set.mass_fractions_from_moles(&x).unwrap();
        // Sums to 1 up to round-off of 12 divisions.
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let x2 = set.mole_fractions(&y);
        assert!((x2[0] - 0.79).abs() < 1e-14 && (x2[1] - 0.21).abs() < 1e-14);
        let m = set.mean_molar_mass(&y);
        let m_expected = 0.79 * 28.014e-3 + 0.21 * 31.998e-3;
        assert!((m - m_expected).abs() < 1e-15);
        // Masses given directly are only normalised.
        let y2 = set
            .mass_fractions_from_masses(&[("O2".into(), 2.0), ("N2".into(), 6.0)])
            .unwrap();
        assert_eq!((y2[0], y2[1]), (0.75, 0.25));
    }

    #[test]
    fn bad_fractions_are_errors() {
        let set = SpeciesSet::builtin();
        assert!(matches!(
            set.mass_fractions_from_moles(&[("N2".into(), -0.1), ("O2".into(), 1.0)]),
            Err(GasError::InvalidFraction { species, value }) if species == "N2" && value == -0.1
        ));
        assert!(matches!(
            set.mass_fractions_from_moles(&[("N2".into(), f64::NAN)]),
            Err(GasError::InvalidFraction { .. })
        ));
        assert!(matches!(
            set.mass_fractions_from_masses(&[("N2".into(), 0.0)]),
            Err(GasError::ZeroComposition)
        ));
        assert!(matches!(
            set.mass_fractions_from_masses(&[]),
            Err(GasError::ZeroComposition)
        ));
        assert!(matches!(
            set.mass_fractions_from_moles(&[("Nitrogen".into(), 1.0)]),
            Err(GasError::UnknownSpecies { .. })
        ));
    }

    #[test]
    fn levenshtein_basics() {
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("co2", "co2"), 0);
    }
}
