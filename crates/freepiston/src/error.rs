//! Errors of the simulation library.
//!
//! Each variant carries structured fields (what element, which parameter, the value and what is
//! allowed) so that front ends can print one precise message. Nothing in the library panics on
//! user input.

use thiserror::Error;

/// An invalid model parameter, found when a network element is constructed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{element}: `{parameter}` = {value} is not allowed; {allowed}")]
pub struct ParameterError {
    /// The element (e.g. `orifice "intake"`).
    pub element: String,
    /// The parameter name.
    pub parameter: String,
    /// The offending value, in SI units.
    pub value: f64,
    /// What would be allowed.
    pub allowed: String,
}

impl ParameterError {
    /// Build a parameter error.
    pub fn new(
        element: impl Into<String>,
        parameter: impl Into<String>,
        value: f64,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            element: element.into(),
            parameter: parameter.into(),
            value,
            allowed: allowed.into(),
        }
    }
}

/// Check that `value` is finite and strictly positive.
pub fn positive(element: &str, parameter: &str, value: f64) -> Result<f64, ParameterError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParameterError::new(
            element,
            parameter,
            value,
            "it must be a finite number greater than zero",
        ))
    }
}

/// Check that `value` is finite and not negative.
pub fn non_negative(element: &str, parameter: &str, value: f64) -> Result<f64, ParameterError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParameterError::new(
            element,
            parameter,
            value,
            "it must be a finite number, zero or greater",
        ))
    }
}

/// Check that `value` is finite and within `[lo, hi]`.
pub fn within(
    element: &str,
    parameter: &str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<f64, ParameterError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(ParameterError::new(
            element,
            parameter,
            value,
            format!("it must lie between {lo} and {hi}"),
        ))
    }
}

/// Errors raised while building or running a simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A parameter of a network element is invalid.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The network refers to an element that does not exist.
    #[error("{element} refers to {kind} \"{name}\", which does not exist")]
    UnknownReference {
        /// The referring element.
        element: String,
        /// What kind of thing was referred to (chamber, body, ...).
        kind: String,
        /// The missing name.
        name: String,
    },
    /// The gas model failed (e.g. a temperature outside the data range).
    #[error("gas model in {element} at t = {time:.6e} s: {message}")]
    Gas {
        /// Chamber or element name.
        element: String,
        /// Simulated time \[s\].
        time: f64,
        /// The gas model's message.
        message: String,
    },
    /// The solver ran into a state that is not physical.
    #[error("non-physical state in {element} at t = {time:.6e} s: {detail}")]
    NonPhysical {
        /// The element in which it happened.
        element: String,
        /// Simulated time \[s\].
        time: f64,
        /// What was wrong (negative mass, volume, ...).
        detail: String,
    },
    /// The ODE solver itself failed.
    #[error("ODE solver failed at t = {time:.6e} s: {message}")]
    Solver {
        /// Simulated time \[s\].
        time: f64,
        /// The solver's message.
        message: String,
    },
    /// The integration used up its step limit before the run ended.
    #[error(
        "ODE solver stopped at t = {time:.6e} s: it reached its limit of {max_steps} integration steps{}",
        setting.as_ref().map(|s| format!("; raise {s} (now {max_steps}) to let the run go on")).unwrap_or_default()
    )]
    StepLimit {
        /// Simulated time \[s\].
        time: f64,
        /// The limit \[steps\].
        max_steps: usize,
        /// The scenario field that sets it, if the user can.
        setting: Option<String>,
    },
    /// The run's energy balance does not close: its results cannot be trusted.
    #[error(
        "the energy balance does not close: its relative residual is {residual:.2e}, above the \
         {limit:e} a run's results are trusted to; the metrics were computed but are not \
         reliable (tighten {setting}, or check the inputs for a degenerate start)"
    )]
    EnergyBalance {
        /// The relative energy-balance residual \[-\].
        residual: f64,
        /// The largest one accepted \[-\].
        limit: f64,
        /// The scenario field that sets the integration tolerance.
        setting: String,
    },
    /// A gas-model error outside the running simulation (set-up, analysis).
    #[error("gas model: {0}")]
    GasSetup(String),
}

impl From<freepiston_gas::GasError> for SimError {
    fn from(e: freepiston_gas::GasError) -> Self {
        SimError::GasSetup(e.to_string())
    }
}
