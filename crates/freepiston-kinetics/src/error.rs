//! Errors of the kinetics crate: each names the field, reaction or parameter at fault and what
//! is supported.

use freepiston_gas::GasError;

/// Everything that can go wrong reading a mechanism or running a reactor.
#[derive(Debug, thiserror::Error)]
pub enum KineticsError {
    /// The text is not YAML, or a top-level section has the wrong shape.
    #[error("mechanism YAML: {message}")]
    Yaml {
        /// What is wrong.
        message: String,
    },
    /// Species data (names, NASA-7 thermo, elements) could not be read.
    #[error("species data: {0}")]
    Gas(#[from] GasError),
    /// The requested phase is not in the file.
    #[error("phase `{phase}` is not in the file; phases there: {available}")]
    UnknownPhase {
        /// Requested name.
        phase: String,
        /// Names of the phases in the file.
        available: String,
    },
    /// The text is not a Cantera YAML mechanism: not YAML (a TOML file, say), or YAML without
    /// the `phases:` list of one.
    #[error("not a Cantera YAML mechanism: {reason}")]
    NotAMechanism {
        /// Why: the YAML parser's message, or the section that is missing.
        reason: String,
    },
    /// The chosen phase is not an ideal gas (e.g. a Redlich–Kwong phase); the file's ideal-gas
    /// phases are named.
    #[error(
        "phase `{phase}`: thermo = `{thermo}` is not supported (supported: ideal-gas); {}",
        ideal_gas_choice(.ideal_gas_phases)
    )]
    NotIdealGas {
        /// Phase name.
        phase: String,
        /// Its `thermo:` model.
        thermo: String,
        /// The names of the file's ideal-gas phases, in file order (possibly none).
        ideal_gas_phases: Vec<String>,
    },
    /// A phase field has a value this crate does not handle.
    #[error("phase `{phase}`: {field} = `{value}` is not supported (supported: {supported})")]
    UnsupportedPhase {
        /// Phase name.
        phase: String,
        /// Field (`thermo`, `kinetics`, `species`, `reactions`).
        field: String,
        /// Value found.
        value: String,
        /// What is supported.
        supported: &'static str,
    },
    /// A `units:` entry has a unit this crate does not know.
    #[error("units: {field} = `{value}` is not supported (supported: {supported})")]
    UnsupportedUnit {
        /// Key of the units block (or the field carrying a unit string).
        field: String,
        /// Unit found.
        value: String,
        /// Units understood.
        supported: &'static str,
    },
    /// A reaction entry is malformed.
    #[error("reaction {index} (0-based) `{equation}`: {field}: {problem}")]
    InvalidReaction {
        /// Index of the reaction in the phase's list, 0-based as Cantera counts.
        index: usize,
        /// Its equation as written.
        equation: String,
        /// Field at fault.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// A reaction type or rate parameterisation this crate does not implement.
    #[error(
        "reaction {index} (0-based) `{equation}`: {field} `{value}` is not supported (supported: {supported})"
    )]
    UnsupportedReaction {
        /// Index of the reaction, 0-based.
        index: usize,
        /// Equation.
        equation: String,
        /// Field (`type`, a falloff form, …).
        field: String,
        /// Value found.
        value: String,
        /// What is supported.
        supported: &'static str,
    },
    /// A mixture (fuel, oxidizer, equivalence ratio) cannot be formed.
    #[error("mixture: {problem}")]
    Mixture {
        /// What is wrong.
        problem: String,
    },
    /// A numeric parameter is out of range.
    #[error("{parameter} = {value} is invalid: {allowed}")]
    InvalidParameter {
        /// Parameter name.
        parameter: &'static str,
        /// Value given.
        value: f64,
        /// Allowed range.
        allowed: &'static str,
    },
    /// A point of a speed study failed: the speed, and what went wrong there (the other speeds
    /// are kept; see [`crate::ignition::ignition_curve`]).
    #[error("at {:.0} rpm: {source}", .frequency * 60.0)]
    AtSpeed {
        /// Engine frequency \[Hz\] (one cycle per revolution).
        frequency: f64,
        /// What went wrong at that speed.
        source: Box<KineticsError>,
    },
    /// The stiff integrator gave up.
    #[error("integration failed at t = {time:.6e} s (T = {temperature:.1} K): {message}")]
    Solver {
        /// Time reached \[s\].
        time: f64,
        /// Temperature there \[K\].
        temperature: f64,
        /// Solver message.
        message: String,
    },
}

/// The ideal-gas phases of a file, as [`KineticsError::NotIdealGas`] offers them.
fn ideal_gas_choice(phases: &[String]) -> String {
    match phases {
        [] => "the file has no ideal-gas phase".to_string(),
        [one] => format!("the file's ideal-gas phase is `{one}` (choose it with --phase {one})"),
        many => format!(
            "the file's ideal-gas phases are {} (choose one with --phase)",
            many.iter()
                .map(|p| format!("`{p}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
