//! Errors of the gas crate.
//!
//! One enum, [`GasError`], with structured fields (species, parameter, value, allowed range)
//! so that callers can react to the cause and the binary can print a message that suggests
//! the fix.

use thiserror::Error;

/// Everything that can go wrong while reading species data, building compositions, or
/// evaluating gas media.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GasError {
    /// The YAML text could not be read (syntax error or wrong top-level shape).
    #[error("species YAML: {message}")]
    Yaml {
        /// What the YAML reader reported, with its line/column if known.
        message: String,
    },

    /// A species entry in the YAML lacks a field or has a field of the wrong shape.
    #[error("species `{species}`: field `{field}` {problem}")]
    InvalidSpeciesData {
        /// Species name (or `#<index>` if the entry has no name).
        species: String,
        /// The offending field, e.g. `thermo.data`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },

    /// A species uses a thermodynamic model other than the supported ones.
    #[error(
        "species `{species}`: thermo model `{model}` is not supported (supported: {supported})"
    )]
    UnsupportedThermo {
        /// Species name.
        species: String,
        /// The model found in the input.
        model: String,
        /// The models this crate can evaluate.
        supported: &'static str,
    },

    /// A species composition names an element missing from the atomic-weight table.
    #[error(
        "species `{species}`: unknown element `{element}` (atomic weights known for: {known})"
    )]
    UnknownElement {
        /// Species name.
        species: String,
        /// The element symbol as written.
        element: String,
        /// The element symbols this crate knows.
        known: &'static str,
    },

    /// Two species in one set share a name.
    #[error("duplicate species `{name}` in species set")]
    DuplicateSpecies {
        /// The repeated name.
        name: String,
    },

    /// A species name is not in the set.
    #[error("unknown species `{name}`{}", nearest_list(nearest))]
    UnknownSpecies {
        /// The name asked for.
        name: String,
        /// The nearest names in the set (edit distance), best first.
        nearest: Vec<String>,
    },

    /// A composition string such as `"N2:0.79, O2:0.21"` could not be parsed.
    #[error("composition `{spec}`: {problem}")]
    MalformedComposition {
        /// The whole specification.
        spec: String,
        /// What is wrong (names the offending item).
        problem: String,
    },

    /// A mole or mass fraction (or amount) is negative or not finite.
    #[error("fraction of `{species}` is {value}; allowed: finite and >= 0")]
    InvalidFraction {
        /// Species name.
        species: String,
        /// The value given.
        value: f64,
    },

    /// A composition has no positive entry, so it cannot be normalised.
    #[error("composition is empty or all zero; give at least one positive fraction")]
    ZeroComposition,

    /// A slice of per-species values has the wrong length.
    #[error("{what}: expected {expected} values (one per species), found {found}")]
    LengthMismatch {
        /// What the slice holds, e.g. `mass fractions`.
        what: &'static str,
        /// Number of species in the set.
        expected: usize,
        /// Length found.
        found: usize,
    },

    /// A species index is outside the set.
    #[error("species index {index} is out of range (set has {len} species)")]
    IndexOutOfRange {
        /// The index given.
        index: usize,
        /// Number of species in the set.
        len: usize,
    },

    /// A model parameter is outside its allowed range.
    #[error("`{model}`: parameter `{parameter}` = {value} is invalid; allowed: {allowed}")]
    InvalidParameter {
        /// The model or function, e.g. `PerfectGas`.
        model: &'static str,
        /// Parameter name, e.g. `gamma`.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },

    /// No temperature inside the solver bracket reproduces the given energy.
    #[error(
        "no temperature in [{t_min}, {t_max}] K gives {quantity} = {target} J/kg \
         (at the bound {quantity} = {bound_value} J/kg)"
    )]
    TemperatureOutOfRange {
        /// `"u"` (internal energy) or `"h"` (enthalpy).
        quantity: &'static str,
        /// Target value [J/kg].
        target: f64,
        /// Lower end of the bracket \[K\].
        t_min: f64,
        /// Upper end of the bracket \[K\].
        t_max: f64,
        /// The value at the bound that was exceeded [J/kg].
        bound_value: f64,
    },

    /// The temperature inversion did not converge.
    #[error(
        "temperature from {quantity} = {target} J/kg did not converge in {iterations} \
         iterations (last T = {last_t} K)"
    )]
    NoConvergence {
        /// `"u"` or `"h"`.
        quantity: &'static str,
        /// Target value [J/kg].
        target: f64,
        /// Iterations done.
        iterations: usize,
        /// Last temperature iterate \[K\].
        last_t: f64,
    },

    /// A species needed by a calculation is not in the set.
    #[error("species `{species}` is required for {needed_for} but is not in the species set")]
    MissingSpecies {
        /// The species needed, e.g. `CO2`.
        species: &'static str,
        /// What needs it.
        needed_for: &'static str,
    },

    /// A species used as fuel has no positive oxygen demand (e.g. CO2, H2O, N2, O2).
    #[error(
        "species `{species}` is not a fuel (oxygen demand {oxygen_demand} mol O2/mol; \
         a fuel contains C or H and needs > 0)"
    )]
    NotAFuel {
        /// Species name.
        species: String,
        /// Its oxygen demand C + H/4 - O/2 [mol O2 / mol].
        oxygen_demand: f64,
    },

    /// A fuel contains an element whose combustion product is not modelled.
    #[error(
        "fuel `{species}` contains element `{element}`; complete combustion handles C, H, O, N only"
    )]
    UnsupportedFuelElement {
        /// Species name.
        species: String,
        /// The element symbol.
        element: String,
    },

    /// The oxidiser has no net oxygen available.
    #[error("oxidiser has no net O2 available (net O2 mass fraction {net_o2}); cannot burn fuel")]
    NoOxygen {
        /// O2 mass fraction minus the O2 its own fuels need [kg O2 / kg].
        net_o2: f64,
    },
}

fn nearest_list(nearest: &[String]) -> String {
    if nearest.is_empty() {
        String::new()
    } else {
        format!("; nearest: {}", nearest.join(", "))
    }
}
