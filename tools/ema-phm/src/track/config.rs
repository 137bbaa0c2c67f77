//! What a track flies ([`TrackConfig`]): the law, the histories and their lives, the
//! threshold, the noise, the identification's search and the RUL band; and the checks of
//! those that need no FMU.

use anyhow::{bail, Result};
use phm::estimate::EstimateOptions;
use phm::rul::{LawKind, RulOptions};
use serde::{Deserialize, Serialize};

use crate::multi_fault::{MultiFaultConfig, SensorNoise};

/// What a track flies.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrackConfig {
    /// the degradation law of every history; `None`: linear, exponential, random walk in turn
    pub law: Option<LawKind>,
    /// number of histories
    pub histories: usize,
    /// nominal life in flights (the mean path reaches the threshold there)
    pub life: f64,
    /// each history's life is drawn uniformly in life * (1 +- spread)
    pub life_spread: f64,
    /// friction factor at flight 0
    pub start: f64,
    /// friction factor at which the actuator has failed
    pub threshold: f64,
    /// random walk: volatility per flight as a multiple of the drift
    pub volatility_ratio: f64,
    /// at most this many flights per history (flights 0 .. n-1); `None`: to the end of life
    pub flights: Option<usize>,
    /// the fraction of life the figures are taken at
    pub at_life: f64,
    /// seed of the histories (lives and walks)
    pub seed: u64,
    /// sensor noise of the pre-flight tests
    pub noise: SensorNoise,
    /// the identification's search (`multi_fault`'s default: resolution 41)
    pub identify: EstimateOptions,
    /// the RUL band
    pub rul: RulOptions,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig {
            law: None,
            histories: 1,
            life: 20.0,
            life_spread: 0.25,
            start: 1.0,
            threshold: 6.0,
            volatility_ratio: 0.5,
            flights: None,
            at_life: 0.5,
            seed: 2026,
            noise: SensorNoise::REALISTIC,
            identify: MultiFaultConfig::default().options,
            // the identification's errors as a floor on the scatter: its systematic part (the
            // maps' miss, nearly the same from one flight to the next) moves every estimate
            // alike, which the scatter cannot see. Measured without the floor on seed 2026:
            // the 7 linear histories all over-predicted (by 0.05-0.17 flights, the estimates
            // about 0.5 % low) and only 3 of 7 had the truth in a band 2 % of the RUL wide.
            rul: RulOptions { sigma_floor: true, ..RulOptions::default() },
        }
    }
}

impl TrackConfig {
    /// The checks that need no FMU: at least one history and one flight, a threshold above
    /// the start, a positive life, a fraction of life in (0, 1).
    pub fn check(&self) -> Result<()> {
        if self.histories == 0 {
            bail!("--histories must be at least 1");
        }
        if self.flights == Some(0) {
            bail!("--flights 0: a track needs at least one flight");
        }
        if !(self.threshold.is_finite() && self.threshold > self.start) {
            bail!(
                "the failure threshold {} must be above the start level {} (the friction factor only grows)",
                self.threshold,
                self.start
            );
        }
        if !(self.life.is_finite() && self.life >= 1.0) {
            bail!("--life must be at least 1 flight (got {})", self.life);
        }
        if !(0.0..1.0).contains(&self.life_spread) {
            bail!("the life spread must be in [0, 1) (got {})", self.life_spread);
        }
        if !(self.at_life > 0.0 && self.at_life < 1.0) {
            bail!("the fraction of life must be in (0, 1) (got {})", self.at_life);
        }
        Ok(())
    }

    /// The law of history `i`.
    pub(super) fn kind(&self, i: usize) -> LawKind {
        self.law.unwrap_or(LawKind::ALL[i % LawKind::ALL.len()])
    }
}
