//! Trends of a quantity against a fault level: monotonic or not, relative sensitivity, and the
//! ranking of precursors used in the single-fault study.

use serde::{Deserialize, Serialize};

/// The shape of a quantity's sequence over increasing fault levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Trend {
    /// total variation below the noise floor
    Constant,
    /// no step down beyond the tolerance, and a rise beyond it
    Increasing,
    /// no step up beyond the tolerance, and a fall beyond it
    Decreasing,
    /// steps beyond the tolerance both ways, or a bump that ends where it started
    NonMonotonic,
    /// some values are undefined (e.g. a spectral line that is not resolved)
    Undefined,
}

impl Trend {
    /// Increasing or decreasing.
    pub fn is_monotonic(self) -> bool {
        matches!(self, Trend::Increasing | Trend::Decreasing)
    }
    /// The trend's name in reports ("increasing", "non-monotonic", ...).
    pub fn label(self) -> &'static str {
        match self {
            Trend::Constant => "constant",
            Trend::Increasing => "increasing",
            Trend::Decreasing => "decreasing",
            Trend::NonMonotonic => "non-monotonic",
            Trend::Undefined => "undefined",
        }
    }
}

/// Classify a sequence ordered by increasing fault level. Steps smaller than `tol` (absolute)
/// are ignored; a sequence whose max - min is below `tol` is constant. It is increasing if no
/// step falls by more than `tol` and its last value exceeds its first by more than `tol` (a
/// slow drift whose every step is within the noise counts), decreasing likewise, and
/// non-monotonic otherwise (steps beyond `tol` both ways, a step one way against a drift the
/// other, or a bump that ends where it started).
pub fn classify(values: &[f64], tol: f64) -> Trend {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.len() != values.len() {
        return Trend::Undefined;
    }
    if finite.len() < 2 {
        return Trend::NonMonotonic;
    }
    let (mn, mx) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if mx - mn <= tol {
        return Trend::Constant;
    }
    let (mut up, mut down) = (false, false);
    for w in finite.windows(2) {
        let d = w[1] - w[0];
        if d > tol {
            up = true;
        } else if d < -tol {
            down = true;
        }
    }
    let drift = finite[finite.len() - 1] - finite[0];
    if !down && drift > tol {
        Trend::Increasing
    } else if !up && drift < -tol {
        Trend::Decreasing
    } else {
        Trend::NonMonotonic
    }
}

/// Relative span (max - min) / max |v| of a sequence (0 for an empty or zero sequence).
pub fn relative_span(values: &[f64]) -> f64 {
    let (mn, mx) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if scale > 0.0 && mx.is_finite() {
        (mx - mn) / scale
    } else {
        0.0
    }
}

/// Span max - min.
pub fn span(values: &[f64]) -> f64 {
    let (mn, mx) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if mx.is_finite() {
        mx - mn
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classification() {
        assert_eq!(classify(&[1.0, 1.0, 1.0], 1e-6), Trend::Constant);
        assert_eq!(classify(&[1.0, 0.9, 0.8], 1e-6), Trend::Decreasing);
        assert_eq!(classify(&[1.0, 1.1, 1.1, 1.3], 1e-6), Trend::Increasing);
        assert_eq!(classify(&[1.0, 1.1, 1.0], 1e-6), Trend::NonMonotonic);
        assert_eq!(classify(&[1.0, f64::NAN], 1e-6), Trend::Undefined);
        // every step within the tolerance, the drift beyond it: monotonic
        assert_eq!(classify(&[1.0, 1.5, 2.0], 0.6), Trend::Increasing);
        assert_eq!(classify(&[2.0, 1.5, 1.0], 0.6), Trend::Decreasing);
        // a bump beyond the tolerance that ends where it started: not monotonic
        assert_eq!(classify(&[1.0, 1.5, 2.0, 1.5, 1.0], 0.6), Trend::NonMonotonic);
        // one step down beyond the tolerance against a drift up: not monotonic
        assert_eq!(classify(&[1.0, 1.5, 0.8, 1.3, 1.8], 0.6), Trend::NonMonotonic);
        assert!((relative_span(&[1.0, 0.5]) - 0.5).abs() < 1e-12);
    }
}
