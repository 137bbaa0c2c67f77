//! The correlation coefficient C of eq. 2 over a sliding window of the last `n` samples,
//! kept up to date with running sums: each new sample adds the trapezoid of its interval to
//! the numerator and denominator integrals, and the interval that leaves the window is taken
//! off again.
//!
//! Adding and removing terms in plain floating point lets the rounding errors of every term
//! that ever passed through the window pile up, and a window whose energy has fallen far
//! below what it held before (a transient, then a quiet regime) would read them as a large
//! relative error (cancellation). Two measures keep the sums sound: the running sums are
//! compensated (Neumaier's variant of Kahan summation, so a sum carries its own rounding
//! error to second order), and every `n` samples they are recomputed from the window's
//! samples, so no error is older than two windows.

use serde::{Deserialize, Serialize};

use crate::correlation::CorrelationError;

/// A sum with Neumaier compensation: `value()` is the exact sum of the terms to about one
/// rounding of the result plus n eps^2 times the sum of their magnitudes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CompensatedSum {
    sum: f64,
    compensation: f64,
}

impl CompensatedSum {
    /// Adds one term (a negative one removes it). The rounding error of the addition is
    /// found by Knuth's branch-free TwoSum, which gives it exactly, as Neumaier's test of
    /// the larger operand does: the same compensation, bit for bit, without the branch.
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        let b = t - self.sum;
        self.compensation += (self.sum - (t - b)) + (x - b);
        self.sum = t;
    }

    /// The compensated value of the sum.
    #[inline]
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}

/// C of eq. 2 for a number of channel pairs (actual, monitor) over the last `capacity`
/// samples of one time grid: equal to [`crate::correlation::correlation`] on the same samples.
/// The samples are kept in a ring of `capacity` slots, `channels` values per slot (a
/// `VecDeque` per value cost a third of the health FMU's step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlidingCorrelation {
    channels: usize,
    capacity: usize,
    /// slot of the oldest sample
    head: usize,
    /// samples in the window
    len: usize,
    time: Vec<f64>,
    actual: Vec<f64>,
    monitor: Vec<f64>,
    num: Vec<CompensatedSum>,
    den: Vec<CompensatedSum>,
    /// samples of the actual signal in the window that are not zero, per channel: an exact
    /// count, so an all-zero window is recognised whatever the sums' rounding left in them
    nonzero: Vec<usize>,
    /// the trapezoids of the interval that ends at each slot (from the sample before it),
    /// `2 channels` per slot: numerator then denominator of each channel. Kept so that an
    /// interval leaves the sums as the very value it entered them with, and the recompute
    /// adds them up again without a multiplication.
    terms: Vec<f64>,
    /// samples pushed since the sums were last recomputed from the window
    since_recompute: usize,
}

/// Why a sample was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// A value of the sample is NaN or infinite.
    #[error("non-finite value in the sample at t = {0}")]
    NonFinite(f64),
    /// The sample's time is not after the previous one.
    #[error("sample time {t} is not after the previous sample's {previous}")]
    TimeOrder {
        /// the refused sample's time
        t: f64,
        /// the last accepted sample's time
        previous: f64,
    },
    /// The sample has another number of channels than the window.
    #[error("sample of {found} values per signal, the window has {expected} channels")]
    Channels {
        /// values given
        found: usize,
        /// the window's channels
        expected: usize,
    },
}

/// The trapezoid of `f` over one interval, written as `phm::correlation`'s rule writes it.
#[inline]
fn trapezoid(f0: f64, f1: f64, dt: f64) -> f64 {
    0.5 * (f0 + f1) * dt
}

impl SlidingCorrelation {
    /// An empty window of `capacity` samples (at least 2: C needs one interval) of
    /// `channels` signal pairs.
    pub fn new(channels: usize, capacity: usize) -> SlidingCorrelation {
        let capacity = capacity.max(2);
        SlidingCorrelation {
            channels,
            capacity,
            head: 0,
            len: 0,
            time: vec![0.0; capacity],
            actual: vec![0.0; channels * capacity],
            monitor: vec![0.0; channels * capacity],
            num: vec![CompensatedSum::default(); channels],
            den: vec![CompensatedSum::default(); channels],
            nonzero: vec![0; channels],
            terms: vec![0.0; 2 * channels * capacity],
            since_recompute: 0,
        }
    }

    /// Samples in a full window.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Samples in the window now.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No sample yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The window holds `capacity` samples.
    pub fn is_full(&self) -> bool {
        self.len == self.capacity
    }

    /// The slot of the `i`-th oldest sample.
    #[inline]
    fn slot(&self, i: usize) -> usize {
        let s = self.head + i;
        if s >= self.capacity {
            s - self.capacity
        } else {
            s
        }
    }

    /// The time of the `i`-th oldest sample in the window.
    pub fn time(&self, i: usize) -> Option<f64> {
        (i < self.len).then(|| self.time[self.slot(i)])
    }

    /// The time of the newest sample.
    pub fn last_time(&self) -> Option<f64> {
        self.len.checked_sub(1).and_then(|i| self.time(i))
    }

    /// The actual (EMA) samples of channel `c` in the window, oldest first.
    pub fn actual(&self, c: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.len).map(move |i| self.actual[self.slot(i) * self.channels + c])
    }

    /// The monitor samples of channel `c` in the window, oldest first.
    pub fn monitor(&self, c: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.len).map(move |i| self.monitor[self.slot(i) * self.channels + c])
    }

    /// Appends a sample; the oldest leaves once the window is full. A refused sample leaves
    /// the window as it was.
    pub fn push(&mut self, t: f64, actual: &[f64], monitor: &[f64]) -> Result<(), SampleError> {
        let ch = self.channels;
        if actual.len() != ch || monitor.len() != ch {
            return Err(SampleError::Channels { found: actual.len().min(monitor.len()), expected: ch });
        }
        // x * 0 is 0 for a finite x and NaN otherwise: one sum without branches finds any
        // value that is not finite
        let probe = actual.iter().zip(monitor).fold(t * 0.0, |s, (&a, &m)| s + a * 0.0 + m * 0.0);
        if probe.is_nan() {
            return Err(SampleError::NonFinite(t));
        }
        let previous = self.last_time();
        if let Some(previous) = previous {
            if t <= previous {
                return Err(SampleError::TimeOrder { t, previous });
            }
        }
        self.update_sums(t, previous, actual, monitor);
        let slot = self.slot(self.len);
        self.time[slot] = t;
        let stored =
            self.actual[slot * ch..(slot + 1) * ch].iter_mut().zip(&mut self.monitor[slot * ch..(slot + 1) * ch]);
        for (((sa, sm), count), (&a, &m)) in stored.zip(self.nonzero.iter_mut()).zip(actual.iter().zip(monitor)) {
            (*sa, *sm) = (a, m);
            *count += usize::from(a != 0.0);
        }
        self.len += 1;
        self.since_recompute += 1;
        if self.since_recompute >= self.capacity {
            self.recompute();
        }
        Ok(())
    }

    /// Adds the new interval (from the newest sample at `previous` to the sample at `t`) to
    /// the sums and, in a full window, takes the oldest interval out, as one compensated
    /// addition of their difference per sum (one rounding more than two additions would
    /// make, far below the compensation's bound, at half the cost). The new interval's
    /// trapezoids are kept in the new sample's slot; the oldest interval's are read back
    /// from its end's slot, the values that entered the sums.
    fn update_sums(&mut self, t: f64, previous: Option<f64>, actual: &[f64], monitor: &[f64]) {
        let ch = self.channels;
        let full = self.len == self.capacity;
        let new_slot = if full { self.head } else { self.slot(self.len) };
        let Some(p) = previous else {
            self.terms[new_slot * 2 * ch..(new_slot + 1) * 2 * ch].fill(0.0);
            return;
        };
        let dt = t - p;
        let b = self.slot(self.len - 1) * ch;
        let (a_prev, m_prev) = (&self.actual[b..b + ch], &self.monitor[b..b + ch]);
        // the new interval's terms, then (full window) the oldest's, from disjoint slots
        let old_slot = if full { self.slot(1) } else { new_slot };
        let (new_terms, old_terms) = if old_slot > new_slot {
            let (lo, hi) = self.terms.split_at_mut(old_slot * 2 * ch);
            (&mut lo[new_slot * 2 * ch..(new_slot + 1) * 2 * ch], &hi[..2 * ch])
        } else if old_slot < new_slot {
            let (lo, hi) = self.terms.split_at_mut(new_slot * 2 * ch);
            (&mut hi[..2 * ch], &lo[old_slot * 2 * ch..(old_slot + 1) * 2 * ch])
        } else {
            (&mut self.terms[new_slot * 2 * ch..(new_slot + 1) * 2 * ch], &[][..])
        };
        let fresh = new_terms.chunks_exact_mut(2).zip(a_prev.iter().zip(m_prev)).zip(actual.iter().zip(monitor));
        for ((term, (&a0, &m0)), (&a1, &m1)) in fresh {
            term[0] = trapezoid(a0 * m0, a1 * m1, dt);
            term[1] = trapezoid(a0 * a0, a1 * a1, dt);
        }
        let sums = self.num.iter_mut().zip(self.den.iter_mut());
        if full {
            let b0 = self.head * ch;
            let leaving = &self.actual[b0..b0 + ch];
            let olds = new_terms.chunks_exact(2).zip(old_terms.chunks_exact(2));
            for (((new, old), (num, den)), (count, &a0)) in olds.zip(sums).zip(self.nonzero.iter_mut().zip(leaving)) {
                num.add(new[0] - old[0]);
                den.add(new[1] - old[1]);
                *count -= usize::from(a0 != 0.0);
            }
            self.head = old_slot;
            self.len -= 1;
        } else {
            for (new, (num, den)) in new_terms.chunks_exact(2).zip(sums) {
                num.add(new[0]);
                den.add(new[1]);
            }
        }
    }

    /// The trapezoids of the interval from slot `s0` to slot `s1`, channel `c`.
    fn interval_terms(&self, s0: usize, s1: usize, c: usize) -> (f64, f64) {
        let ch = self.channels;
        let dt = self.time[s1] - self.time[s0];
        let (a0, m0) = (self.actual[s0 * ch + c], self.monitor[s0 * ch + c]);
        let (a1, m1) = (self.actual[s1 * ch + c], self.monitor[s1 * ch + c]);
        (trapezoid(a0 * m0, a1 * m1, dt), trapezoid(a0 * a0, a1 * a1, dt))
    }

    /// The sums computed afresh from the window's samples (their intervals' trapezoids).
    pub fn recompute(&mut self) {
        let ch = self.channels;
        self.num.iter_mut().for_each(|s| *s = CompensatedSum::default());
        self.den.iter_mut().for_each(|s| *s = CompensatedSum::default());
        for k in 1..self.len {
            let s1 = self.slot(k);
            let terms = &self.terms[s1 * 2 * ch..(s1 + 1) * 2 * ch];
            for c in 0..ch {
                self.num[c].add(terms[2 * c]);
                self.den[c].add(terms[2 * c + 1]);
            }
        }
        self.since_recompute = 0;
    }

    /// C of channel `c` over the window, with the errors of `phm::correlation`.
    pub fn correlation(&self, c: usize) -> Result<f64, CorrelationError> {
        if self.len < 2 {
            return Err(CorrelationError::TooShort);
        }
        let den = self.den[c].value();
        // phm::correlation's tests: an identically zero actual signal, or an energy below
        // 1e-300 (the same threshold, so both give an error on the same windows)
        if self.nonzero[c] == 0 || den <= 1e-300 {
            return Err(CorrelationError::ZeroEnergy);
        }
        Ok(self.num[c].value() / den)
    }

    /// Checks a window decoded from a saved state: the ring's sizes, the samples in
    /// increasing time, and the counts are the samples'.
    pub fn check(&self) -> Result<(), String> {
        let (n, ch, cap) = (self.len, self.channels, self.capacity);
        let sizes = self.time.len() == cap
            && self.actual.len() == ch * cap
            && self.monitor.len() == ch * cap
            && self.num.len() == ch
            && self.den.len() == ch
            && self.nonzero.len() == ch
            && self.terms.len() == 2 * ch * cap;
        if cap < 2 || n > cap || self.head >= cap || !sizes {
            return Err(format!("window of {n} samples inconsistent with its capacity {cap} or channels"));
        }
        if (1..n).any(|i| self.time[self.slot(i)] <= self.time[self.slot(i - 1)]) {
            return Err("window sample times are not increasing".into());
        }
        for c in 0..ch {
            if self.nonzero[c] != self.actual(c).filter(|&a| a != 0.0).count() {
                return Err(format!("window count of non-zero samples of channel {c} is not the samples'"));
            }
        }
        for k in 1..n {
            let (s0, s1) = (self.slot(k - 1), self.slot(k));
            for c in 0..ch {
                let (tn, td) = self.interval_terms(s0, s1, c);
                let kept = &self.terms[s1 * 2 * ch + 2 * c..s1 * 2 * ch + 2 * c + 2];
                if tn.to_bits() != kept[0].to_bits() || td.to_bits() != kept[1].to_bits() {
                    return Err(format!("window interval {k} of channel {c}: kept trapezoids are not the samples'"));
                }
            }
        }
        if self.since_recompute > cap {
            return Err("window recompute counter beyond its capacity".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::correlation::correlation;
    use std::collections::VecDeque;

    /// The batch C of the last `n` samples of (t, a, m), channel c.
    fn batch(t: &[f64], a: &[[f64; 2]], m: &[[f64; 2]], n: usize, c: usize) -> Result<f64, CorrelationError> {
        let k0 = t.len().saturating_sub(n);
        let x: Vec<f64> = a[k0..].iter().map(|r| r[c]).collect();
        let y: Vec<f64> = m[k0..].iter().map(|r| r[c]).collect();
        correlation(&x, &y, &t[k0..])
    }

    #[test]
    fn equals_the_batch_form_over_a_long_run_with_a_transient() {
        // 400 000 samples, a window of 1000: a large transient (amplitude 1e6) decaying to a
        // ripple of 1e-3, so the window's energy falls by 1e18 from what the sums once held,
        // the cancellation a plain running sum cannot survive. Irregular steps, as a master
        // with a variable communication step gives.
        let n = 1000;
        let mut w = SlidingCorrelation::new(2, n);
        let (mut t, mut tv, mut av, mut mv) = (0.0, Vec::new(), Vec::new(), Vec::new());
        let mut worst: f64 = 0.0;
        for k in 0..400_000usize {
            t += 1e-4 * (1.0 + 0.3 * ((k as f64) * 0.37).sin());
            let env = 1e6 * (-t / 2.0).exp() + 1e-3;
            let a = [env * (2.0 * std::f64::consts::PI * 20.0 * t).sin(), 1.0 + (3.0 * t).cos()];
            let m = [0.9 * a[0] + 1e-4 * env * (150.0 * t).cos(), a[1] * 1.01];
            w.push(t, &a, &m).unwrap();
            tv.push(t);
            av.push(a);
            mv.push(m);
            if k % 997 == 1 || k > 399_000 {
                for c in 0..2 {
                    let (s, b) = (w.correlation(c).unwrap(), batch(&tv, &av, &mv, n, c).unwrap());
                    worst = worst.max((s - b).abs() / b.abs().max(1.0));
                }
            }
        }
        // measured: 4.8e-15 at worst (the batch form's own rounding over 1000 terms); a plain
        // running sum misses such a run by far more (next test)
        assert!(worst < 1e-13, "worst relative difference {worst:e}");
        assert_eq!(w.len(), n);
        w.check().unwrap();
    }

    #[test]
    fn plain_running_sums_fail_on_that_run() {
        // what the compensation and recompute are for: the same kind of run with plain sums
        let n = 1000;
        let (mut num, mut den) = (0.0f64, 0.0f64);
        let mut q: VecDeque<(f64, f64)> = VecDeque::new();
        let dt = 1e-4;
        let mut last = 0.0;
        for k in 0..100_000usize {
            let t = k as f64 * dt;
            let env = 1e6 * (-t / 0.5).exp() + 1e-3;
            let a = env * (2.0 * std::f64::consts::PI * 20.0 * t + 0.1).sin();
            if let Some(&(a0, _)) = q.back() {
                num += trapezoid(a0 * a0 * 0.9, a * a * 0.9, dt);
                den += trapezoid(a0 * a0, a * a, dt);
            }
            q.push_back((a, 0.9 * a));
            if q.len() > n {
                let (a0, _) = q.pop_front().unwrap();
                let a1 = q[0].0;
                num -= trapezoid(a0 * a0 * 0.9, a1 * a1 * 0.9, dt);
                den -= trapezoid(a0 * a0, a1 * a1, dt);
            }
            last = num / den;
        }
        assert!((last - 0.9).abs() > 1e-6, "plain sums happened to survive: {last}");
    }

    #[test]
    fn twosum_compensation_is_neumaiers_bit_for_bit() {
        // Neumaier's compensated addition (the branch on the larger operand), as it was
        let neumaier = |(sum, comp): (f64, f64), x: f64| {
            let t = sum + x;
            let e = if sum.abs() >= x.abs() { (sum - t) + x } else { (x - t) + sum };
            (t, comp + e)
        };
        let (mut state, mut s) = ((0.0, 0.0), CompensatedSum::default());
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for k in 0..200_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // terms over 40 decades, both signs, and exact cancellations
            let mag = 10f64.powi((seed % 41) as i32 - 20);
            let x = if k % 97 == 0 { -s.sum } else { mag * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) };
            state = neumaier(state, x);
            s.add(x);
            assert_eq!((s.sum.to_bits(), s.compensation.to_bits()), (state.0.to_bits(), state.1.to_bits()), "term {k}");
        }
    }

    #[test]
    fn a_restored_window_with_other_terms_is_refused() {
        let mut w = SlidingCorrelation::new(2, 8);
        for k in 0..20 {
            let t = 0.1 * k as f64;
            w.push(t, &[t.sin(), 1.0 + t], &[t.cos(), 2.0]).unwrap();
        }
        w.check().unwrap();
        let s3 = w.slot(3);
        w.terms[2 * 2 * s3 + 1] += 1e-12;
        assert!(w.check().unwrap_err().contains("kept trapezoids"));
    }

    #[test]
    fn errors_as_the_batch_form() {
        let mut w = SlidingCorrelation::new(1, 4);
        assert_eq!(w.correlation(0), Err(CorrelationError::TooShort));
        w.push(0.0, &[0.0], &[1.0]).unwrap();
        w.push(0.1, &[0.0], &[1.0]).unwrap();
        assert_eq!(w.correlation(0), Err(CorrelationError::ZeroEnergy));
        w.push(0.2, &[2.0], &[1.0]).unwrap();
        assert!((w.correlation(0).unwrap() - 0.5).abs() < 1e-15);
        // the non-zero sample leaves the window: zero energy again, exactly
        for k in 3..8 {
            w.push(0.1 * k as f64, &[0.0], &[1.0]).unwrap();
        }
        assert_eq!(w.correlation(0), Err(CorrelationError::ZeroEnergy));
        assert!(matches!(w.push(0.7, &[1.0], &[1.0]), Err(SampleError::TimeOrder { .. })));
        assert_eq!(w.push(0.8, &[f64::NAN], &[1.0]), Err(SampleError::NonFinite(0.8)));
        assert_eq!(w.len(), 4, "refused samples are not kept");
    }
}
