//! The correlation coefficient of the paper's eq. 2:
//! C = int_0^T x_T x_M dt / int_0^T x_T^2 dt, with x_T the actual (EMA) signal and x_M the
//! monitor's, both sampled on one time grid; integrals by the trapezoidal rule.

use thiserror::Error;

/// Why [`correlation`] cannot compute C: the inputs are refused rather than giving a NaN or
/// infinite coefficient that would pass silently into a fault map.
#[derive(Debug, Error, PartialEq)]
pub enum CorrelationError {
    /// The three slices differ in length: the EMA signal's, the monitor's and the time grid's
    /// sample counts, in that order. Both signals must be sampled on the one grid `t`.
    #[error("signals have different lengths ({0} EMA, {1} monitor, {2} time samples)")]
    Length(usize, usize, usize),
    /// Fewer than 2 samples: the trapezoidal integrals need at least one interval.
    #[error("need at least 2 samples")]
    TooShort,
    /// The EMA signal x_T is zero at every sample (or its energy integral is not positive),
    /// so the denominator of eq. 2 vanishes.
    #[error("the EMA signal is identically zero over the window: C is undefined")]
    ZeroEnergy,
    /// A NaN or infinite sample in the EMA or the monitor signal (a failed simulation step,
    /// typically); checked before integrating so it cannot hide in the ratio.
    #[error("non-finite value in a signal")]
    NonFinite,
}

/// Trapezoidal integral of f(k) over the grid t.
fn trapz(t: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    let mut s = 0.0;
    for k in 1..t.len() {
        s += 0.5 * (f(k - 1) + f(k)) * (t[k] - t[k - 1]);
    }
    s
}

/// C of eq. 2 over the whole grid: the trapezoidal integral of `x_t * x_m` divided by that
/// of `x_t^2`, with `x_t` the actual (EMA) signal, `x_m` the monitor's and `t` the sample
/// times (`s`, increasing, not necessarily uniform). C is dimensionless as long as both signals
/// share one unit; it is 1 when the monitor reproduces the EMA exactly, the ratio k for a
/// monitor reading k times the EMA, and is not symmetric in its two arguments.
///
/// Refuses slices of different lengths ([`CorrelationError::Length`]), fewer than 2 samples
/// ([`CorrelationError::TooShort`]), non-finite samples ([`CorrelationError::NonFinite`]) and an
/// EMA signal that is zero throughout ([`CorrelationError::ZeroEnergy`]).
pub fn correlation(x_t: &[f64], x_m: &[f64], t: &[f64]) -> Result<f64, CorrelationError> {
    if x_t.len() != x_m.len() || x_t.len() != t.len() {
        return Err(CorrelationError::Length(x_t.len(), x_m.len(), t.len()));
    }
    if t.len() < 2 {
        return Err(CorrelationError::TooShort);
    }
    if x_t.iter().chain(x_m).any(|v| !v.is_finite()) {
        return Err(CorrelationError::NonFinite);
    }
    let num = trapz(t, |k| x_t[k] * x_m[k]);
    let den = trapz(t, |k| x_t[k] * x_t[k]);
    let scale = x_t.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if den <= 0.0 || scale == 0.0 || den <= 1e-300 {
        return Err(CorrelationError::ZeroEnergy);
    }
    Ok(num / den)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn grid(n: usize, t_end: f64) -> Vec<f64> {
        (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
    }

    #[test]
    fn self_correlation_is_one() {
        let t = grid(1000, 0.3);
        let x: Vec<f64> = t.iter().map(|t| (37.0 * t).sin() + 0.3 * t).collect();
        assert!((correlation(&x, &x, &t).unwrap() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn scaled_copy_gives_the_scale() {
        let t = grid(1000, 1.0);
        let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * 3.0 * t).sin()).collect();
        let y: Vec<f64> = x.iter().map(|v| 0.8 * v).collect();
        assert!((correlation(&x, &y, &t).unwrap() - 0.8).abs() < 1e-12);
        // C is not symmetric: monitor/EMA swapped gives 1/0.8
        assert!((correlation(&y, &x, &t).unwrap() - 1.25).abs() < 1e-12);
    }

    #[test]
    fn analytic_cases() {
        // sin vs cos over whole periods: int sin cos = 0
        let t = grid(20000, 1.0);
        let s: Vec<f64> = t.iter().map(|t| (2.0 * PI * 5.0 * t).sin()).collect();
        let c: Vec<f64> = t.iter().map(|t| (2.0 * PI * 5.0 * t).cos()).collect();
        assert!(correlation(&s, &c, &t).unwrap().abs() < 1e-9);
        // x_T = t, x_M = 1 on [0,1]: (1/2)/(1/3) = 1.5
        let x: Vec<f64> = t.clone();
        let one = vec![1.0; t.len()];
        assert!((correlation(&x, &one, &t).unwrap() - 1.5).abs() < 1e-6);
        // sin vs sin shifted by phi: cos(phi)
        let phi = 0.7;
        let d: Vec<f64> = t.iter().map(|t| (2.0 * PI * 5.0 * t + phi).sin()).collect();
        assert!((correlation(&s, &d, &t).unwrap() - phi.cos()).abs() < 1e-6);
    }

    #[test]
    fn errors() {
        let t = grid(10, 1.0);
        let z = vec![0.0; 11];
        assert_eq!(correlation(&z, &z, &t), Err(CorrelationError::ZeroEnergy));
        assert_eq!(correlation(&z[..5], &z, &t), Err(CorrelationError::Length(5, 11, 11)));
        let mut n = vec![1.0; 11];
        n[3] = f64::NAN;
        assert_eq!(correlation(&n, &n, &t), Err(CorrelationError::NonFinite));
    }
}
