//! Errors as values. Every rejection names the offending parameter (or input/fault), the value
//! that was refused and the valid range, so a user of the FMU sees at once what to fix.

use std::fmt;

/// Why a value was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The value is NaN, infinite, or outside `[min, max]`.
    OutOfRange,
    /// No parameter, fault or input has that name.
    UnknownName,
}

/// A refused value: parameter/fault/input name, the value, and the valid range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ModelError {
    name: String,
    value: f64,
    min: f64,
    max: f64,
    kind: ErrorKind,
}

impl ModelError {
    /// `value` of `name` outside [min, max] (or not finite).
    pub fn out_of_range(name: &str, value: f64, min: f64, max: f64) -> ModelError {
        ModelError { name: name.to_string(), value, min, max, kind: ErrorKind::OutOfRange }
    }
    /// No parameter or fault is called `name`.
    pub fn unknown(name: &str, value: f64) -> ModelError {
        ModelError { name: name.to_string(), value, min: f64::NAN, max: f64::NAN, kind: ErrorKind::UnknownName }
    }
    /// The parameter, fault or input concerned.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The value refused.
    pub fn value(&self) -> f64 {
        self.value
    }
    /// The valid range (NaN for an unknown name).
    pub fn range(&self) -> (f64, f64) {
        (self.min, self.max)
    }
    /// What was wrong.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            ErrorKind::OutOfRange => write!(
                f,
                "{} = {} is invalid: it must be a finite value in [{:e}, {:e}]",
                self.name, self.value, self.min, self.max
            ),
            ErrorKind::UnknownName => write!(f, "{} = {}: no such parameter", self.name, self.value),
        }
    }
}

/// Checks `v` is finite and within `[min, max]`.
pub(crate) fn check(name: &str, v: f64, min: f64, max: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= min && v <= max {
        Ok(())
    } else {
        Err(ModelError::out_of_range(name, v, min, max))
    }
}
