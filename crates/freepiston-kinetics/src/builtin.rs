//! Mechanism files shipped with the crate (Cantera 3.2's data files, BSD-3 licence, "for
//! illustration purposes only"; headers kept), so commands and tests run without a path.

/// `h2o2.yaml`: hydrogen–oxygen submechanism of GRI-Mech 3.0 with N2 (10 species, 29 reactions).
pub const H2O2: &str = include_str!("../data/h2o2.yaml");
/// `gri30.yaml`: GRI-Mech 3.0 (53 species, 325 reactions).
pub const GRI30: &str = include_str!("../data/gri30.yaml");
/// `nDodecane_Reitz.yaml`: Wang, Ra, Jia & Reitz (2014) n-dodecane–PAH mechanism (100 species,
/// 432 reactions); use its ideal-gas phase [`N_DODECANE_PHASE`].
pub const N_DODECANE_REITZ: &str = include_str!("../data/nDodecane_Reitz.yaml");
/// The ideal-gas phase of [`N_DODECANE_REITZ`].
pub const N_DODECANE_PHASE: &str = "nDodecane_IG";
