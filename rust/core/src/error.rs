//! The one error type of the core.
//!
//! Every fallible function in the core returns [`CoreError`]; the Python binding
//! converts it into `ValueError` (invalid input) or `RuntimeError` (a failure
//! of the computation itself). Messages start with the function or class that
//! refused the input, name the parameter, say what is accepted and show the
//! value that was given.

use std::fmt;

/// Errors raised by the encoder_ctrl core.
#[derive(Debug, Clone, PartialEq)]
pub enum CoreError {
    /// A parameter or input value outside its accepted range.
    InvalidParameter {
        /// Function or type that refused the value, e.g. `"Encoder"`.
        context: &'static str,
        /// Parameter name as the user wrote it, e.g. `"pulses_per_rev"`.
        name: &'static str,
        /// What is accepted, e.g. `"an integer >= 1"`.
        expected: String,
        /// The offending value, already formatted.
        got: String,
    },
    /// A computation that could not complete (not the caller's fault in the
    /// usual sense; e.g. an integration that failed to converge).
    Numerical {
        context: &'static str,
        message: String,
    },
}

impl CoreError {
    /// Shorthand for [`CoreError::InvalidParameter`].
    pub fn invalid(
        context: &'static str,
        name: &'static str,
        expected: impl Into<String>,
        got: impl fmt::Display,
    ) -> Self {
        CoreError::InvalidParameter {
            context,
            name,
            expected: expected.into(),
            got: got.to_string(),
        }
    }

    /// True for errors caused by invalid input (mapped to `ValueError`).
    pub fn is_invalid_input(&self) -> bool {
        matches!(self, CoreError::InvalidParameter { .. })
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::InvalidParameter {
                context,
                name,
                expected,
                got,
            } => write!(f, "{context}: {name} must be {expected}, got {got}"),
            CoreError::Numerical { context, message } => write!(f, "{context}: {message}"),
        }
    }
}

impl std::error::Error for CoreError {}

/// Result alias used across the core.
pub type CoreResult<T> = Result<T, CoreError>;

/// Check that `value` is finite and strictly positive.
pub(crate) fn require_positive_finite(
    context: &'static str,
    name: &'static str,
    value: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            "a finite number > 0",
            value,
        ))
    }
}

/// Check that `value` is finite.
pub(crate) fn require_finite(
    context: &'static str,
    name: &'static str,
    value: f64,
) -> CoreResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(context, name, "a finite number", value))
    }
}

/// Check that `value` is finite and `>= 0`.
pub(crate) fn require_nonnegative(
    context: &'static str,
    name: &'static str,
    value: f64,
) -> CoreResult<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            "a finite number >= 0",
            value,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_context_parameter_and_value() {
        let e = CoreError::invalid("Encoder", "pulses_per_rev", "an integer >= 1", 0);
        assert_eq!(
            e.to_string(),
            "Encoder: pulses_per_rev must be an integer >= 1, got 0"
        );
        assert!(e.is_invalid_input());
    }

    #[test]
    fn positive_finite_rejects_zero_nan_inf() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(require_positive_finite("f", "period", bad).is_err());
        }
        assert_eq!(require_positive_finite("f", "period", 1e-3), Ok(1e-3));
        assert!(require_finite("f", "x", f64::NEG_INFINITY).is_err());
        assert_eq!(require_nonnegative("f", "x", 0.0), Ok(0.0));
        assert!(require_nonnegative("f", "x", -1e-300).is_err());
    }
}
