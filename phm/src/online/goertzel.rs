//! The amplitude of one spectral line of a window of samples by the Goertzel recursion: the
//! same quantity [`crate::spectrum`] reads (mean removed, Hann window, single-sided amplitude
//! corrected by the window's coherent gain), evaluated at one frequency in O(n) with two
//! multiplications per sample, instead of a whole FFT. At a bin frequency k / (n dt) it is
//! the FFT's bin k; between bins it is the windowed DTFT that `spectrum::refined_line`
//! maximises, so a tracker that knows where its line is reads it without scalloping loss.

/// Hann-windowed, mean-removed single-sided amplitude of `x` (sampled at `dt`) at `f` Hz;
/// NaN for fewer than 4 samples or a frequency that is not finite and >= 0.
pub fn line_amplitude(x: &[f64], dt: f64, f: f64) -> f64 {
    let n = x.len();
    if n < 4 || !(f.is_finite() && f >= 0.0 && dt > 0.0) {
        return f64::NAN;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    // the Hann weights 0.5 - 0.5 cos(2 pi k / n) by a rotation recurrence (its error grows
    // by about one rounding per sample, 1e-13 over 1e3 samples: far below the tolerances of
    // the comparisons with the FFT), the Goertzel state (s1, s2) at the line's frequency
    let (sn, cn) = (2.0 * std::f64::consts::PI / n as f64).sin_cos();
    let (mut rc, mut rs) = (1.0, 0.0);
    let coeff = 2.0 * (2.0 * std::f64::consts::PI * f * dt).cos();
    let (mut s1, mut s2, mut gain) = (0.0, 0.0, 0.0);
    for &v in x {
        let w = 0.5 - 0.5 * rc;
        gain += w;
        let s0 = (v - mean) * w + coeff * s1 - s2;
        (s2, s1) = (s1, s0);
        (rc, rs) = (rc * cn - rs * sn, rs * cn + rc * sn);
    }
    // |X(f)|^2 from the last two states
    let power = (s1 * s1 + s2 * s2 - coeff * s1 * s2).max(0.0);
    let a = power.sqrt() / gain;
    // single-sided: twice the two-sided amplitude, except at DC and Nyquist
    let bin = f * dt * n as f64;
    if f == 0.0 || (n.is_multiple_of(2) && (bin - (n / 2) as f64).abs() < 1e-9) {
        a
    } else {
        2.0 * a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{amplitude_spectrum, refined_line};
    use std::f64::consts::PI;

    /// A motor-speed-like signal: a mean, the f_M ripple and its two precursor lines.
    fn ripple(n: usize, dt: f64, f_m: f64) -> Vec<f64> {
        (0..n)
            .map(|k| k as f64 * dt)
            .map(|t| {
                530.0
                    + 4.0 * (2.0 * PI * f_m * t).sin()
                    + 0.05 * (2.0 * PI * f_m / 3.0 * t + 0.3).sin()
                    + 0.01 * (2.0 * PI * f_m / 6.0 * t + 1.1).cos()
            })
            .collect()
    }

    #[test]
    fn equals_the_fft_bins_at_bin_frequencies() {
        let (n, dt) = (2000, 1e-4);
        let x = ripple(n, dt, 2037.0);
        let s = amplitude_spectrum(&x, dt);
        let mut worst: f64 = 0.0;
        for k in 0..=n / 2 {
            let g = line_amplitude(&x, dt, k as f64 * s.resolution);
            worst = worst.max((g - s.amp[k]).abs());
        }
        // measured: 2.5e-13 (signal mean 530, ripple 4): the FFT's and the recursion's rounding
        assert!(worst < 2e-12, "worst absolute difference {worst:e}");
    }

    #[test]
    fn equals_the_refined_line_between_bins() {
        let (n, dt, f_m) = (2000, 1e-4, 2037.0);
        let x = ripple(n, dt, f_m);
        for (f, a) in [(f_m, 4.0), (f_m / 3.0, 0.05), (f_m / 6.0, 0.01)] {
            let r = refined_line(&x, dt, f, 5.0).unwrap();
            let g = line_amplitude(&x, dt, r.freq);
            // measured: below 1e-13 relative (the two recurrences' rounding)
            assert!((g - r.amp).abs() < 1e-10 * r.amp, "{f} Hz: {g} vs {}", r.amp);
            // and the tracker at the true frequency reads the line's amplitude: leakage of the
            // other lines through the Hann window is below 1 % of the 0.01 line
            assert!((line_amplitude(&x, dt, f) - a).abs() < 0.01 * a, "{f} Hz");
        }
        assert!(line_amplitude(&x[..3], dt, 100.0).is_nan() && line_amplitude(&x, dt, -1.0).is_nan());
    }
}
