//! Standard atomic weights of the elements that occur in combustion-gas species.
//!
//! Values [kg/mol] are the IUPAC conventional/abridged standard atomic weights, the same numbers
//! Cantera uses (`src/thermo/Elements.cpp`): H 1.008, C 12.011, N 14.007, O 15.999, Ar 39.95 g/mol
//! (IUPAC, "Standard atomic weights of the elements 2021", Pure Appl. Chem. 2022).
//! Using the same table as Cantera makes species molar masses, and therefore every
//! per-mass quantity, match Cantera to round-off.

/// `(symbol, atomic weight [kg/mol])`, symbols in their canonical spelling.
const ATOMIC_WEIGHTS: [(&str, f64); 12] = [
    ("H", 1.008e-3),
    ("He", 4.002602e-3),
    ("C", 12.011e-3),
    ("N", 14.007e-3),
    ("O", 15.999e-3),
    ("F", 18.998403163e-3),
    ("Ne", 20.1797e-3),
    ("S", 32.06e-3),
    ("Cl", 35.45e-3),
    ("Ar", 39.95e-3),
    ("Kr", 83.798e-3),
    ("Xe", 131.293e-3),
];

/// Element symbols with a known atomic weight, for error messages.
pub const KNOWN_ELEMENTS: &str = "H, He, C, N, O, F, Ne, S, Cl, Ar, Kr, Xe";

/// Canonical symbol and atomic weight [kg/mol] of an element, matched case-insensitively
/// (`"AR"`, `"ar"` and `"Ar"` all give `("Ar", 0.03995)`). `None` if unknown.
pub fn lookup(symbol: &str) -> Option<(&'static str, f64)> {
    ATOMIC_WEIGHTS
        .iter()
        .find(|(s, _)| s.eq_ignore_ascii_case(symbol.trim()))
        .copied()
}

/// Atomic weight [kg/mol] of an element, matched case-insensitively; `None` if unknown.
pub fn atomic_weight(symbol: &str) -> Option<f64> {
    lookup(symbol).map(|(_, w)| w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_is_case_insensitive() {
        assert_eq!(lookup("AR"), Some(("Ar", 39.95e-3)));
        assert_eq!(lookup("o"), Some(("O", 15.999e-3)));
        assert_eq!(lookup("Xx"), None);
    }

    #[test]
    fn every_table_entry_is_listed_in_known_elements() {
        for (s, w) in ATOMIC_WEIGHTS {
            assert!(KNOWN_ELEMENTS.split(", ").any(|k| k == s), "{s}");
            assert!(w > 0.0);
        }
    }
}
