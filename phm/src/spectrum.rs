//! Amplitude spectra with rustfft and the spectral lines of the paper: the fundamental f_M,
//! its 2nd and 3rd multiples and the sub-harmonics f_M/6, f_M/3, f_M/2, 2 f_M/3, each located
//! as the largest peak near its expected frequency.
//!
//! The signal's mean is removed, a Hann window applied and the single-sided amplitude is
//! corrected by the window's coherent gain, so a sine of amplitude A centred on a bin reads A.
//! No zero padding: the bin spacing equals the frequency resolution 1/T of the window length T.

use rustfft::{num_complex::Complex, FftPlanner};
use serde::{Deserialize, Serialize};

/// Single-sided amplitude spectrum of one signal window, as computed by [`amplitude_spectrum`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Spectrum {
    /// bin frequencies (Hz), 0 .. Nyquist
    pub freq: Vec<f64>,
    /// single-sided amplitude, same unit as the signal
    pub amp: Vec<f64>,
    /// frequency resolution = bin spacing = 1 / (N dt) (Hz)
    pub resolution: f64,
    /// name of the window applied before the transform; always `"hann"` here, stored so
    /// that serialized spectra say how their amplitudes were corrected
    pub window: String,
}

/// A spectral line found near an expected frequency.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Line {
    /// frequency the line was searched near (Hz): the guess, or a ratio of the located
    /// fundamental for the multiples and sub-harmonics
    pub expected: f64,
    /// peak frequency, refined by parabolic interpolation (Hz)
    pub freq: f64,
    /// amplitude of the peak bin (or, from [`refined_line`], of the windowed transform at its
    /// peak), same unit as the signal; NaN when the line is not resolved
    pub amp: f64,
}

/// The seven lines of the paper for one signal.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Lines {
    /// the fundamental f_M, the largest peak within +-8 % of the guess; the other six lines
    /// are searched at ratios of its located frequency
    pub fundamental: Line,
    /// second multiple, near 2 f_M
    pub h2: Line,
    /// third multiple, near 3 f_M
    pub h3: Line,
    /// sub-harmonic near f_M/6, which the paper relates to the number of polar couples: with
    /// f_M/2, the mark of rotor static eccentricity
    pub sub6: Line,
    /// sub-harmonic near f_M/3, one of the i/n f_M lines (i = 1, 2) that phase differences such
    /// as a coil short raise
    pub sub3: Line,
    /// sub-harmonic near f_M/2, the paper's mark of eccentricity acting on one polar couple
    pub sub2: Line,
    /// sub-harmonic near 2 f_M/3, the other i/n f_M line of coil faults
    pub sub23: Line,
    /// frequency resolution of the spectrum the lines were read from (Hz): lines closer than
    /// about 2 of it are not told apart
    pub resolution: f64,
}

/// Names and ratio to f_M of the lines, in table order.
pub const LINE_NAMES: [(&str, f64); 7] = [
    ("f_M", 1.0),
    ("2f_M", 2.0),
    ("3f_M", 3.0),
    ("f_M/6", 1.0 / 6.0),
    ("f_M/3", 1.0 / 3.0),
    ("f_M/2", 0.5),
    ("2f_M/3", 2.0 / 3.0),
];

/// One of the seven lines, in `LINE_NAMES` order (so that reports name lines by type, not
/// by string).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LineId {
    /// the fundamental f_M ([`Lines::fundamental`])
    Fundamental,
    /// 2 f_M ([`Lines::h2`])
    H2,
    /// 3 f_M ([`Lines::h3`])
    H3,
    /// f_M/6 ([`Lines::sub6`])
    Sub6,
    /// f_M/3 ([`Lines::sub3`])
    Sub3,
    /// f_M/2 ([`Lines::sub2`])
    Sub2,
    /// 2 f_M/3 ([`Lines::sub23`])
    Sub23,
}

impl LineId {
    /// The seven lines in [`LINE_NAMES`] order, for iterating over every line of a table.
    pub const ALL: [LineId; 7] =
        [LineId::Fundamental, LineId::H2, LineId::H3, LineId::Sub6, LineId::Sub3, LineId::Sub2, LineId::Sub23];

    /// The line's name in tables ("f_M", "2f_M", ..., "2f_M/3").
    pub fn name(self) -> &'static str {
        LINE_NAMES[self as usize].0
    }

    /// The line whose table name is `name` (exact match, e.g. `"f_M/6"`), the inverse of
    /// [`LineId::name`]; None for any other string.
    pub fn from_name(name: &str) -> Option<LineId> {
        LineId::ALL.into_iter().find(|l| l.name() == name)
    }
}

impl Lines {
    /// The seven lines as an array in [`LINE_NAMES`] (and [`LineId::ALL`]) order.
    pub fn all(&self) -> [Line; 7] {
        [self.fundamental, self.h2, self.h3, self.sub6, self.sub3, self.sub2, self.sub23]
    }
    /// The line `id` names, e.g. `get(LineId::Sub2)` is [`Lines::sub2`].
    pub fn get(&self, id: LineId) -> Line {
        self.all()[id as usize]
    }
}

/// Amplitude spectrum of x sampled at dt (Hann window, mean removed).
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Spectrum {
    let n = x.len();
    if n < 4 {
        return Spectrum { freq: vec![], amp: vec![], resolution: f64::NAN, window: "hann".into() };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos()).collect();
    let gain: f64 = w.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x.iter().zip(&w).map(|(v, w)| Complex::new((v - mean) * w, 0.0)).collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    let res = 1.0 / (n as f64 * dt);
    let freq: Vec<f64> = (0..=half).map(|k| k as f64 * res).collect();
    let amp: Vec<f64> = (0..=half)
        .map(|k| {
            let a = buf[k].norm() / (n as f64 * gain);
            if k == 0 || (n.is_multiple_of(2) && k == half) {
                a
            } else {
                2.0 * a
            }
        })
        .collect();
    Spectrum { freq, amp, resolution: res, window: "hann".into() }
}

impl Spectrum {
    /// Largest peak in [f (1 - rel_tol), f (1 + rel_tol)], the band widened to at least
    /// +-2 bins; frequency refined by a parabola through the peak bin and its neighbours.
    pub fn line_near(&self, f: f64, rel_tol: f64) -> Option<Line> {
        if self.amp.len() < 3 || !f.is_finite() || f <= 0.0 {
            return None;
        }
        let half = (f * rel_tol).max(2.0 * self.resolution);
        let lo = (((f - half) / self.resolution).floor().max(1.0)) as usize;
        let hi = (((f + half) / self.resolution).ceil() as usize).min(self.amp.len() - 2);
        self.peak_in_bins(f, lo, hi)
    }

    /// Largest peak above f_min (Hz).
    pub fn dominant(&self, f_min: f64) -> Option<Line> {
        let k0 = ((f_min / self.resolution).ceil() as usize).max(1);
        if k0 + 1 >= self.amp.len() {
            return None;
        }
        let k = (k0..self.amp.len() - 1).max_by(|&a, &b| self.amp[a].total_cmp(&self.amp[b]))?;
        self.line_near(k as f64 * self.resolution, 0.0)
    }

    /// Largest peak within +-half (Hz) of f (no widening); None if the band is empty.
    pub fn line_within(&self, f: f64, half: f64) -> Option<Line> {
        if self.amp.len() < 3 {
            return None;
        }
        let lo = (((f - half) / self.resolution).ceil().max(1.0)) as usize;
        let hi = (((f + half) / self.resolution).floor() as usize).min(self.amp.len() - 2);
        self.peak_in_bins(f, lo, hi)
    }

    /// Largest bin in lo..=hi (1 <= lo, hi <= len - 2), frequency refined by a parabola
    /// through it and its neighbours; None if the range is empty.
    fn peak_in_bins(&self, expected: f64, lo: usize, hi: usize) -> Option<Line> {
        if lo > hi {
            return None;
        }
        let k = (lo..=hi).max_by(|&a, &b| self.amp[a].total_cmp(&self.amp[b]))?;
        let (a, b, c) = (self.amp[k - 1], self.amp[k], self.amp[k + 1]);
        let den = a - 2.0 * b + c;
        let delta = if den.abs() > 0.0 { (0.5 * (a - c) / den).clamp(-0.5, 0.5) } else { 0.0 };
        Some(Line { expected, freq: (k as f64 + delta) * self.resolution, amp: b })
    }

    /// The seven lines, given a first guess of the fundamental (searched within +-8 %);
    /// the multiples and sub-harmonics are searched near ratios of the located fundamental,
    /// within +-3 % widened to at least 1 bin but never past half the distance to the nearest
    /// other line. A line whose neighbours are closer than 2 bins, or which lies within 2 bins
    /// of DC, is not resolved: its frequency and amplitude are NaN.
    pub fn lines(&self, f_guess: f64) -> Option<Lines> {
        let fundamental = self.line_near(f_guess, 0.08)?;
        let f = fundamental.freq;
        let ratios: Vec<f64> = LINE_NAMES.iter().map(|p| p.1).collect();
        let get = |r: f64| {
            let unresolved = Line { expected: f * r, freq: f64::NAN, amp: f64::NAN };
            let spacing = ratios.iter().filter(|&&q| q != r).map(|q| (q - r).abs() * f).fold(f64::INFINITY, f64::min);
            let half = (0.03 * f * r).max(self.resolution).min(0.5 * spacing);
            if f * r < 2.0 * self.resolution || half < self.resolution {
                return unresolved;
            }
            self.line_within(f * r, half).unwrap_or(unresolved)
        };
        Some(Lines {
            fundamental,
            h2: get(2.0),
            h3: get(3.0),
            sub6: get(1.0 / 6.0),
            sub3: get(1.0 / 3.0),
            sub2: get(0.5),
            sub23: get(2.0 / 3.0),
            resolution: self.resolution,
        })
    }
}

/// The amplitude and frequency of the line of `x` (sampled at `dt`) nearest `f`, read off the
/// Hann-windowed discrete-time Fourier transform at its peak rather than at an FFT bin: the
/// bins of a spectrum read a line between two of them low by up to 15 % (the Hann window's
/// scalloping loss, 1.42 dB), and by an amount that changes with the line's frequency, so
/// amplitudes compared across runs whose speed differs would carry that error. The peak is
/// searched within +-`half` Hz of `f` by golden section (40 steps: the frequency to 1e-8 of
/// the band, the amplitude of an isolated sinusoid to rounding, as the test shows).
pub fn refined_line(x: &[f64], dt: f64, f: f64, half: f64) -> Option<Line> {
    if x.len() < 4 || !(f > 0.0 && half > 0.0 && dt > 0.0) {
        return None;
    }
    Some(Windowed::new(x).peak(dt, f, half))
}

/// A signal with its mean removed and the Hann window applied, ready to be read at any
/// frequency (computed once for the several lines of one spectrum).
struct Windowed {
    y: Vec<f64>,
    /// n times the window's coherent gain: the divisor of a single-sided amplitude
    norm: f64,
}

impl Windowed {
    fn new(x: &[f64]) -> Windowed {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let w = |k: usize| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos();
        let gain: f64 = (0..n).map(w).sum::<f64>() / n as f64;
        Windowed { y: x.iter().enumerate().map(|(k, v)| (v - mean) * w(k)).collect(), norm: n as f64 * gain }
    }

    /// Single-sided amplitude of the windowed DTFT at `freq` (Hz).
    fn amp(&self, dt: f64, freq: f64) -> f64 {
        let (s, c) = (2.0 * std::f64::consts::PI * freq * dt).sin_cos();
        // the phasor e^(-j w k) by recurrence: one complex multiply per sample
        let (mut re, mut im, mut pr, mut pi) = (0.0, 0.0, 1.0, 0.0);
        for y in &self.y {
            re += y * pr;
            im += y * pi;
            (pr, pi) = (pr * c + pi * s, pi * c - pr * s);
        }
        2.0 * (re * re + im * im).sqrt() / self.norm
    }

    /// The peak within +-half of f by golden section (40 steps).
    fn peak(&self, dt: f64, f: f64, half: f64) -> Line {
        let golden = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = ((f - half).max(0.0), f + half);
        let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
        let (mut fc, mut fd) = (self.amp(dt, c), self.amp(dt, d));
        for _ in 0..40 {
            if fc > fd {
                (b, d, fd) = (d, c, fc);
                c = b - golden * (b - a);
                fc = self.amp(dt, c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + golden * (b - a);
                fd = self.amp(dt, d);
            }
        }
        let freq = 0.5 * (a + b);
        Line { expected: f, freq, amp: self.amp(dt, freq) }
    }
}

impl Lines {
    /// The same lines with frequency and amplitude read at each line's peak (the DTFT within
    /// one bin of the located bin, as [`refined_line`]) instead of at the bin, from the
    /// signal `x` (sampled at `dt`) the spectrum was computed from. Unresolved (NaN) lines
    /// stay unresolved; `expected` is kept.
    pub fn refined(&self, x: &[f64], dt: f64) -> Lines {
        if x.len() < 4 || dt <= 0.0 {
            return self.clone();
        }
        let w = Windowed::new(x);
        let r = |l: Line| {
            if l.freq.is_finite() {
                Line { expected: l.expected, ..w.peak(dt, l.freq, self.resolution) }
            } else {
                l
            }
        };
        Lines {
            fundamental: r(self.fundamental),
            h2: r(self.h2),
            h3: r(self.h3),
            sub6: r(self.sub6),
            sub3: r(self.sub3),
            sub2: r(self.sub2),
            sub23: r(self.sub23),
            resolution: self.resolution,
        }
    }
}

/// Expected electrical fundamental of the motor velocity ripple from eq. 7:
/// f_M = 2 p n f_wM, with f_wM the mean motor speed in Hz.
pub fn expected_fundamental(mean_motor_speed: f64, pole_pairs: f64, phases: f64) -> f64 {
    2.0 * pole_pairs * phases * mean_motor_speed.abs() / (2.0 * std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn refined_line_reads_the_amplitude_between_bins() {
        // a 0.01 line at 2/5 of the way between two 5 Hz bins, beside a 100x larger one
        let (dt, n) = (1e-4, 2000);
        let (f1, f2) = (680.0 + 2.0, 2040.0);
        let x: Vec<f64> = (0..n)
            .map(|k| k as f64 * dt)
            .map(|t| 0.01 * (2.0 * PI * f1 * t).sin() + (2.0 * PI * f2 * t).cos())
            .collect();
        let bins = amplitude_spectrum(&x, dt);
        let binned = bins.line_near(f1, 0.03).unwrap();
        let fine = refined_line(&x, dt, binned.freq, bins.resolution).unwrap();
        assert!((fine.freq - f1).abs() < 1e-3, "{fine:?}");
        // the other line's Hann leakage at 1360 Hz away is below 1e-9 of it
        assert!((fine.amp - 0.01).abs() < 1e-7, "{fine:?}");
        // the bins read it low: what the refinement is for (the measured scalloping loss)
        assert!(binned.amp < 0.01 * 0.97, "{binned:?}");
        assert!(refined_line(&x, dt, 0.0, 5.0).is_none() && refined_line(&x[..3], dt, f1, 5.0).is_none());
    }

    #[test]
    fn refined_lines_read_the_study_window_between_bins() {
        // the ramp's window (0.28 s at 2e-5 s: 3.57 Hz bins) with f_M between two bins
        let (dt, n, f0) = (2e-5, 14000, 2036.3);
        let comps = [
            (1.0, 0.02),
            (2.0, 0.006),
            (3.0, 0.003),
            (1.0 / 6.0, 0.1),
            (1.0 / 3.0, 0.05),
            (0.5, 0.002),
            (2.0 / 3.0, 0.01),
        ];
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                530.0 + comps.iter().map(|(r, a)| a * (2.0 * PI * f0 * r * t + r).sin()).sum::<f64>()
            })
            .collect();
        let binned = amplitude_spectrum(&x, dt).lines(2040.0).unwrap();
        let fine = binned.refined(&x, dt);
        let mut worst_bin: f64 = 0.0;
        for ((b, l), (r, a)) in binned.all().iter().zip(fine.all()).zip(comps) {
            // the neighbours' Hann leakage at >= 339 Hz (95 bins) is below 1e-6 of the largest
            // line; the weakest line is 1/50 of it: 1e-4 relative bounds the refined reading
            assert!((l.amp - a).abs() < 1e-4 * a, "{l:?} vs {a}");
            assert!((l.freq - f0 * r).abs() < 1e-3, "{l:?} vs {}", f0 * r);
            worst_bin = worst_bin.max((a - b.amp) / a);
        }
        // the bins read some line several % low: the scalloping the refinement removes
        assert!(worst_bin > 0.03, "{worst_bin}");
        // an unresolved line stays unresolved
        let mut gap = binned.clone();
        gap.sub2 = Line { expected: gap.sub2.expected, freq: f64::NAN, amp: f64::NAN };
        let g = gap.refined(&x, dt).sub2;
        assert!(g.amp.is_nan() && g.freq.is_nan());
    }

    #[test]
    fn finds_known_lines_at_stated_resolution() {
        let dt = 2e-5;
        let n = 10000; // 0.2 s -> 5 Hz
        let f0 = 2040.0;
        let comps =
            [(1.0, 1.0), (2.0, 0.3), (3.0, 0.2), (1.0 / 6.0, 0.05), (1.0 / 3.0, 0.08), (0.5, 0.04), (2.0 / 3.0, 0.06)];
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                500.0 + comps.iter().map(|(r, a)| a * (2.0 * PI * f0 * r * t).sin()).sum::<f64>()
            })
            .collect();
        let s = amplitude_spectrum(&x, dt);
        assert!((s.resolution - 5.0).abs() < 1e-9);
        let l = s.lines(2000.0).unwrap();
        for (line, (r, a)) in l.all().iter().zip(comps.iter()) {
            assert!((line.freq - f0 * r).abs() <= s.resolution, "{line:?} vs {}", f0 * r);
            assert!((line.amp - a).abs() < 0.02 * a + 1e-3, "{line:?} amp {a}");
        }
        // DC removed
        assert!(s.amp[0] < 1e-9);
        // a 20 Hz fundamental at 5 Hz resolution: f/6 and f/3 are not resolved
        let y: Vec<f64> = (0..n).map(|k| (2.0 * PI * 20.0 * k as f64 * dt).sin()).collect();
        let l = amplitude_spectrum(&y, dt).lines(20.0).unwrap();
        assert!(l.sub6.amp.is_nan() && l.sub3.amp.is_nan() && l.sub2.amp.is_nan());
        // the multiples are resolved and do not pick up the fundamental
        assert!((l.h2.freq - 40.0).abs() <= 10.0 && l.h2.amp < 0.01, "{:?}", l.h2);
    }

    #[test]
    fn off_bin_line_within_half_bin() {
        let dt = 1e-4;
        let n = 4000; // 2.5 Hz resolution
        let f = 123.4;
        let x: Vec<f64> = (0..n).map(|k| (2.0 * PI * f * k as f64 * dt).sin()).collect();
        let s = amplitude_spectrum(&x, dt);
        let l = s.dominant(1.0).unwrap();
        assert!((l.freq - f).abs() < 0.5 * s.resolution, "{l:?}");
        // Hann scalloping loss is at most 1.42 dB
        assert!(l.amp > 0.84 && l.amp <= 1.0 + 1e-9, "{l:?}");
    }

    #[test]
    fn electrical_fundamental() {
        let w = 2040.0 / 24.0 * 2.0 * PI;
        assert!((expected_fundamental(w, 4.0, 3.0) - 2040.0).abs() < 1e-9);
    }
}
