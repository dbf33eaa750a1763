//! The error type of this crate.

/// Errors of the closed-form analyses.
///
/// Every variant names the model (the type or function that rejected the input) and the
/// parameter, so a front end can tell the user which field to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A parameter is NaN or infinite.
    #[error("`{model}`: parameter `{parameter}` must be finite, got {value}")]
    NotFinite {
        /// The model or type that checked the parameter, e.g. `FpcDesign`.
        model: &'static str,
        /// The parameter (field) name, e.g. `pe0`.
        parameter: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is finite but outside the range the model accepts.
    #[error(
        "`{model}`: parameter `{parameter}` = {value} {unit} is out of range; allowed: {allowed}"
    )]
    OutOfRange {
        /// The model or type that checked the parameter, e.g. `FpcDesign`.
        model: &'static str,
        /// The parameter (field) name, e.g. `ps`.
        parameter: &'static str,
        /// The value given, in SI units.
        value: f64,
        /// The SI unit of the value (`"Pa"`, `"K"`, `"-"` for dimensionless, ...).
        unit: &'static str,
        /// The allowed range in words, e.g. `"> patm = 101325 Pa"`.
        allowed: String,
    },
    /// The inputs passed their checks but a derived quantity came out NaN or infinite.
    #[error("`{model}`: computed `{quantity}` is not finite ({value}); check the inputs")]
    NonFiniteResult {
        /// The model that produced the result.
        model: &'static str,
        /// The derived quantity, e.g. `eta_sys`.
        quantity: &'static str,
        /// The value computed.
        value: f64,
    },
}

/// Returns `NotFinite` unless `value` is finite.
pub(crate) fn check_finite(
    model: &'static str,
    parameter: &'static str,
    value: f64,
) -> Result<(), AnalysisError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(AnalysisError::NotFinite {
            model,
            parameter,
            value,
        })
    }
}

/// Returns `OutOfRange` unless `value > bound`. `allowed` describes the bound for the message.
pub(crate) fn check_greater(
    model: &'static str,
    parameter: &'static str,
    value: f64,
    unit: &'static str,
    bound: f64,
    allowed: impl FnOnce() -> String,
) -> Result<(), AnalysisError> {
    check_finite(model, parameter, value)?;
    if value > bound {
        Ok(())
    } else {
        Err(AnalysisError::OutOfRange {
            model,
            parameter,
            value,
            unit,
            allowed: allowed(),
        })
    }
}

/// Returns `NonFiniteResult` unless `value` is finite; otherwise passes `value` through.
pub(crate) fn check_result(
    model: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<f64, AnalysisError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(AnalysisError::NonFiniteResult {
            model,
            quantity,
            value,
        })
    }
}
