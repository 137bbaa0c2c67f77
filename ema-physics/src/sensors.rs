//! Sensors closing the loops of the detailed model: ADC quantisation, additive electrical noise
//! from a seeded generator (on the position, the speed and the three phase currents the
//! hysteresis relays compare), and the position transducer offset.
//!
//! The generator (xorshift64*) lives in the model state, so copying or restoring the model also
//! restores the noise sequence: the same seed gives the same run, bit for bit. With the default
//! zero noise amplitudes the generator is not even drawn, so the standard runs are
//! deterministic and noise-free.

use crate::params::Params;
use serde::{Deserialize, Serialize};

/// xorshift64* generator (Vigna): small, fast, good enough for sensor noise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rng {
    pub state: u64,
}

impl Rng {
    /// Seeds through splitmix64 so that small seeds (0, 1, 2) still give unrelated streams
    /// and the state is never zero.
    pub fn new(seed: u64) -> Rng {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Rng { state: if z == 0 { 0x2545_F491_4F6C_DD1D } else { z } }
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [-1, 1).
    #[inline]
    pub fn symmetric(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64) * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}

/// Rounds `x` to the nearest multiple of `q` (ties to even); `q = 0` passes `x` through.
/// Adding and subtracting 1.5 * 2^52 rounds to an integer in the default rounding mode with two
/// additions, where `f64::round` would be a libm call on baseline x86-64; beyond 2^51 levels
/// the value is already an integer number of levels.
///
/// The many-levels case is an out-of-line call so that the compiler keeps a branch (always
/// predicted: the model's signals are far below 2^51 levels) rather than computing both
/// values and selecting: the measured speed feeds the relay test of the detailed model's
/// step, whose mispredictions cost the length of that chain.
#[inline(always)]
pub fn quantise(x: f64, q: f64, inv_q: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    if q > 0.0 {
        let y = x * inv_q;
        let r = if y.abs() < 2_251_799_813_685_248.0 { (y + MAGIC) - MAGIC } else { already_integral(y) };
        r * q
    } else {
        x
    }
}

/// A level count of 2^51 or more: already an integer (see `quantise`).
#[cold]
#[inline(never)]
fn already_integral(y: f64) -> f64 {
    y
}

/// Sensor configuration derived from the parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    pub position_quantum: f64,
    pub inv_position_quantum: f64,
    pub speed_quantum: f64,
    pub inv_speed_quantum: f64,
    pub position_noise: f64,
    pub speed_noise: f64,
    pub position_offset: f64,
    pub current_noise: f64,
}

fn inv(q: f64) -> f64 {
    if q > 0.0 {
        1.0 / q
    } else {
        0.0
    }
}

impl Sensors {
    pub fn new(p: &Params) -> Sensors {
        Sensors {
            position_quantum: p.position_quantum,
            inv_position_quantum: inv(p.position_quantum),
            speed_quantum: p.speed_quantum,
            inv_speed_quantum: inv(p.speed_quantum),
            position_noise: p.position_noise,
            speed_noise: p.speed_noise,
            position_offset: p.position_offset,
            current_noise: p.current_noise,
        }
    }

    /// Measured user position: transducer offset, then noise, then ADC.
    #[inline(always)]
    pub fn position(&self, x: f64, rng: &mut Rng) -> f64 {
        let mut m = x + self.position_offset;
        if self.position_noise != 0.0 {
            m += self.position_noise * rng.symmetric();
        }
        quantise(m, self.position_quantum, self.inv_position_quantum)
    }

    /// `position` where `NOISY` says whether any sensor noise is on (false: the generator is
    /// not drawn, as `position` does with a zero amplitude; the same value bit for bit). The
    /// detailed model's loop is monomorphised on it, so the noise-free loop has no noise test.
    #[inline(always)]
    pub fn position_with<const NOISY: bool>(&self, x: f64, rng: &mut Rng) -> f64 {
        if NOISY {
            self.position(x, rng)
        } else {
            quantise(x + self.position_offset, self.position_quantum, self.inv_position_quantum)
        }
    }

    /// `speed` with the `NOISY` switch of `position_with`.
    #[inline(always)]
    pub fn speed_with<const NOISY: bool>(&self, w: f64, rng: &mut Rng) -> f64 {
        if NOISY {
            self.speed(w, rng)
        } else {
            quantise(w, self.speed_quantum, self.inv_speed_quantum)
        }
    }

    /// Whether any sensor noise is on (see `position_with`).
    pub fn noisy(&self) -> bool {
        self.position_noise != 0.0 || self.speed_noise != 0.0 || self.current_noise != 0.0
    }

    /// Noise of the three phase-current measurements (a, b, c) the relays compare: the relays
    /// see I_i + n_i. Zero, without drawing, when the amplitude is zero, so that the noise
    /// sequence of the position and speed channels is the one it was without this channel.
    #[inline(always)]
    pub fn current_noise(&self, rng: &mut Rng) -> [f64; 3] {
        if self.current_noise != 0.0 {
            let a = self.current_noise;
            [a * rng.symmetric(), a * rng.symmetric(), a * rng.symmetric()]
        } else {
            [0.0; 3]
        }
    }

    /// `current_noise` with the `NOISY` switch of `position_with`.
    #[inline(always)]
    pub fn current_noise_with<const NOISY: bool>(&self, rng: &mut Rng) -> [f64; 3] {
        if NOISY {
            self.current_noise(rng)
        } else {
            [0.0; 3]
        }
    }

    /// Measured motor speed: noise, then ADC.
    #[inline(always)]
    pub fn speed(&self, w: f64, rng: &mut Rng) -> f64 {
        let mut m = w;
        if self.speed_noise != 0.0 {
            m += self.speed_noise * rng.symmetric();
        }
        quantise(m, self.speed_quantum, self.inv_speed_quantum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_rounds_to_the_nearest_level() {
        assert!((quantise(0.26, 0.1, 10.0) - 0.3).abs() < 1e-15);
        assert_eq!(quantise(2.5, 1.0, 1.0), 2.0, "ties to even");
        assert_eq!(quantise(3.5, 1.0, 1.0), 4.0, "ties to even");
        assert_eq!(quantise(-2.5, 1.0, 1.0), -2.0, "ties to even");
        assert_eq!(quantise(2.4999, 1.0, 1.0), 2.0);
        assert_eq!(quantise(1e20, 1.0, 1.0), 1e20, "beyond 2^51 levels already an integer");
        assert!((quantise(0.24, 0.1, 10.0) - 0.2).abs() < 1e-15);
        assert!((quantise(-0.26, 0.1, 10.0) + 0.3).abs() < 1e-15);
        assert_eq!(quantise(0.123456, 0.0, 0.0), 0.123456);
    }

    #[test]
    fn same_seed_same_noise_and_seeds_differ() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let va: Vec<f64> = (0..100).map(|_| a.symmetric()).collect();
        let vb: Vec<f64> = (0..100).map(|_| b.symmetric()).collect();
        let vc: Vec<f64> = (0..100).map(|_| c.symmetric()).collect();
        assert_eq!(va, vb);
        assert_ne!(va, vc);
        let mut r = Rng::new(0);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| r.symmetric()).collect();
        assert!(xs.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| x * x).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0 / 3.0).abs() < 0.01, "variance of U(-1,1) is 1/3: {var}");
    }

    #[test]
    fn offset_noise_and_adc_in_the_measurement() {
        let mut p = crate::Params::reference();
        p.position_offset = 1e-3;
        p.position_quantum = 1e-4;
        p.speed_noise = 0.5;
        p.speed_quantum = 0.0;
        let s = Sensors::new(&p);
        let mut rng = Rng::new(3);
        assert!((s.position(0.01234, &mut rng) - 0.0133).abs() < 1e-12);
        let before = rng;
        let w: Vec<f64> = (0..1000).map(|_| s.speed(10.0, &mut rng)).collect();
        assert!(w.iter().all(|v| (v - 10.0).abs() <= 0.5));
        assert!(w.iter().any(|v| (v - 10.0).abs() > 0.1));
        assert_ne!(rng, before, "noise draws advance the generator");
        // Zero noise does not touch the generator.
        let q = Sensors::new(&crate::Params::reference());
        let r0 = rng;
        q.speed(1.0, &mut rng);
        q.position(1.0, &mut rng);
        assert_eq!(rng, r0);
    }
}
