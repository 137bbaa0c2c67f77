//! The online health function: what the health FMU computes at every communication step
//! from the signals of an EMA and of its monitor, as plain Rust (no FFI, no I/O).
//!
//! - [`sliding`]: C of eq. 2 over a sliding window of the last n samples, by compensated
//!   running sums, equal to [`crate::correlation::correlation`] on the same samples;
//! - [`goertzel`]: the amplitude of one spectral line by the Goertzel recursion, equal to
//!   [`crate::spectrum`]'s Hann-windowed amplitude at that frequency;
//! - [`HealthMaps`]: the fault maps the estimate reads, with the command they were built
//!   for, the sampling, the window and the error model;
//! - [`HealthMonitor`]: the window, the precursor lines (f_M, f_M/3, f_M/6, with f_M from
//!   the mean motor speed by eq. 7), the fault estimate with intervals and consistency
//!   ([`crate::estimate::estimate`] on the maps), and the health state.
//!
//! # What makes the estimate meaningful online
//!
//! The paper's maps relate C (and line amplitudes) under *standard test commands* to fault
//! levels; online the window sees whatever is flown. The estimate is therefore tied to a
//! periodic command that the health function is told about, and is only claimed while the
//! window sees what the maps were built from:
//! - the maps ([`HealthMaps`]) are built (by `ema-phm maps --health`) for one periodic
//!   command (the standard sine, 20 Hz), from the EMA and monitor sampled at the health
//!   function's sample period, with C over a window of a whole number of periods taken in
//!   the steady periodic regime. Over whole periods of a steady periodic response, C does
//!   not depend on where the window starts, so the value the maps tabulate is what the
//!   sliding window reads at any step;
//! - the host names the command it flies (`HealthConfig::command`); an estimate is made
//!   ([`HealthOutputs::estimate_valid`]) only when that is the maps' command, the window is
//!   full, sampled uniformly at the maps' sample period, has the maps' length, and starts
//!   after the maps' settling time. Otherwise the C and line outputs still run, and the
//!   estimate outputs keep their last valid values, flagged not valid;
//! - a fault that grows during the run (friction 1 to 6) is followed window by window: each
//!   update reads the C of the last window, which sees the friction of the last few periods.

pub mod goertzel;
pub mod sliding;

use serde::{Deserialize, Serialize};

use crate::estimate::{estimate, ErrorModel, Estimate, EstimateOptions, FeatureMaps};
use sliding::{SampleError, SlidingCorrelation};

/// Number of signal pairs whose C is tracked.
pub const CHANNELS: usize = 6;

/// The signals whose C is tracked, in channel order: the outputs both actuator FMUs have,
/// in `ema-phm`'s table order.
pub const SIGNALS: [&str; CHANNELS] =
    ["user.position", "user.velocity", "motor.position", "motor.velocity", "motor.torque", "control.current_reference"];

/// The channel of the motor velocity, the signal the precursor lines are read from.
pub const MOTOR_VELOCITY: usize = 3;

/// The precursor lines, as ratios to f_M: f_M (commutation), f_M/3 (coil short), f_M/6
/// (eccentricity), the paper's names.
pub const PRECURSORS: [(&str, f64); 3] = [("f_M", 1.0), ("f_M/3", 1.0 / 3.0), ("f_M/6", 1.0 / 6.0)];

/// The fault axes the health function reports, in output order.
pub const FAULTS: [&str; 3] = ["fault.friction_factor", "fault.coil_short_a", "fault.eccentricity"];

/// Where a feature of the maps comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FeatureSource {
    /// C of channel k ([`SIGNALS`])
    Correlation(usize),
    /// the amplitude of precursor line k ([`PRECURSORS`]) of the motor velocity
    Line(usize),
}

/// Fault maps for the online estimate, with what they were built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthMaps {
    /// the periodic command the maps were built for (a standard command's name, "sine")
    pub command: String,
    /// sample period of the signals (s): the health function's communication step
    pub sample_period: f64,
    /// samples in the window (a whole number of the command's periods, plus one)
    pub window_samples: usize,
    /// a window that starts before this time (s from the experiment's start) is not in
    /// the steady regime the maps tabulate
    pub settle: f64,
    /// the source of each feature of `maps`, in order
    pub sources: Vec<FeatureSource>,
    /// the features over the fault grid; its axes are [`FAULTS`], in that order
    pub maps: FeatureMaps,
    /// the error of each feature
    pub errors: ErrorModel,
    /// how the estimate searches
    pub options: EstimateOptions,
}

impl HealthMaps {
    /// Checks what the estimate relies on: the axes, one source and one error per feature.
    pub fn check(&self) -> Result<(), String> {
        let axes: Vec<&str> = self.maps.axes.iter().map(|a| a.name.as_str()).collect();
        if axes != FAULTS {
            return Err(format!("maps over {axes:?}; the health function reads {FAULTS:?}"));
        }
        FeatureMaps::new(self.maps.axes.clone(), self.maps.features.clone()).map_err(|e| e.to_string())?;
        let nf = self.maps.features.len();
        let e = &self.errors;
        if self.sources.len() != nf || e.noise.len() != nf || e.interpolation.len() != nf || e.unmodelled.len() != nf {
            return Err(format!("{nf} features, but sources or error terms of another length"));
        }
        for s in &self.sources {
            match *s {
                FeatureSource::Correlation(k) if k < CHANNELS => {}
                FeatureSource::Line(k) if k < PRECURSORS.len() => {}
                other => return Err(format!("feature source {other:?} out of range")),
            }
        }
        if !(self.sample_period > 0.0 && self.sample_period.is_finite() && self.settle >= 0.0) {
            return Err(format!("sample period {} or settling time {} invalid", self.sample_period, self.settle));
        }
        if self.window_samples < 4 {
            return Err(format!("window of {} samples; at least 4", self.window_samples));
        }
        Ok(())
    }

    /// The features from the C of the channels and the line amplitudes, in map order.
    pub fn measured(&self, c: &[f64; CHANNELS], lines: &[f64; 3]) -> Vec<f64> {
        self.sources
            .iter()
            .map(|s| match *s {
                FeatureSource::Correlation(k) => c[k],
                FeatureSource::Line(k) => lines[k],
            })
            .collect()
    }

    /// The estimate from measured features.
    pub fn estimate(&self, measured: &[f64]) -> Result<Estimate, crate::estimate::EstimateError> {
        estimate(&self.maps, measured, &self.errors, &self.options)
    }
}

/// The health state the fault estimates are classed into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum HealthState {
    /// no valid estimate yet
    #[default]
    Unknown = 0,
    /// no fault's interval lies at or above its degraded threshold, and the maps explain
    /// the signals
    Nominal = 1,
    /// a fault's interval lies at or above its degraded threshold (none at its fault
    /// threshold), or the maps cannot explain the signals (consistency below the maps'
    /// threshold)
    Degraded = 2,
    /// a fault's interval lies at or above its fault threshold
    Fault = 3,
}

/// Thresholds of the health state, per fault of [`FAULTS`]. A fault counts as reaching a
/// threshold when its whole interval does (its lower end is at or above it): a fault the
/// maps barely see (eccentricity under the sine) has a wide interval whose point estimate
/// wanders, and must not raise the state on its own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// a fault estimate at or above this is degraded
    pub degraded: [f64; 3],
    /// a fault estimate at or above this is a fault
    pub fault: [f64; 3],
}

impl Thresholds {
    /// The state of a set of fault intervals' lower ends (in [`FAULTS`] order).
    pub fn classify(&self, lows: &[f64; 3], consistent: bool) -> HealthState {
        if lows.iter().zip(&self.fault).any(|(e, t)| e >= t) {
            HealthState::Fault
        } else if !consistent || lows.iter().zip(&self.degraded).any(|(e, t)| e >= t) {
            HealthState::Degraded
        } else {
            HealthState::Nominal
        }
    }
}

/// How the health function runs (its parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthConfig {
    /// samples in the sliding window
    pub window_samples: usize,
    /// samples between two updates of the lines and the estimate, once the window is full
    pub update_samples: usize,
    /// motor pole pairs p, for f_M = 2 p n f_wM (n = 3 phases)
    pub pole_pairs: f64,
    /// the command the host flies, by name, or None
    pub command: Option<String>,
    /// the health state's thresholds
    pub thresholds: Thresholds,
}

/// A fault's estimate with its interval.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultReading {
    /// the point estimate
    pub estimate: f64,
    /// the interval's lower end
    pub low: f64,
    /// the interval's upper end
    pub high: f64,
}

/// What the health function outputs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HealthOutputs {
    /// C per channel over the window (0 where undefined)
    pub correlation: [f64; CHANNELS],
    /// the window is full and every C is defined
    pub correlation_valid: bool,
    /// f_M from the mean motor speed over the window (Hz), at the last update
    pub line_frequency: f64,
    /// amplitudes of the precursor lines at the last update (rad/s)
    pub line_amplitude: [f64; 3],
    /// the lines were read from a steady speed (spread of the motor speed below
    /// [`STEADY_SPEED`] of its mean) on a uniform full window, below Nyquist
    pub lines_valid: bool,
    /// the last valid fault estimates, in [`FAULTS`] order
    pub faults: [FaultReading; 3],
    /// the consistency figure of the last valid estimate
    pub consistency: f64,
    /// the last update made an estimate (see the module documentation)
    pub estimate_valid: bool,
    /// the state of the last valid estimate
    pub state: HealthState,
    /// estimates made so far
    pub estimates: u64,
}

/// The largest standard deviation of the motor speed over the window, relative to its
/// mean, at which the lines are read as those of a steady speed: the paper reads them under
/// the high-slope ramp, at the speed limit, where the measured spread is below 1 %.
pub const STEADY_SPEED: f64 = 0.05;

/// Relative tolerance on sample intervals: within it the sampling counts as uniform (a host
/// accumulating t += h is a few ulps off h).
const UNIFORM: f64 = 1e-6;

/// The online health function's state: a plain value (serialisable as the FMU state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthMonitor {
    config: HealthConfig,
    maps: Option<HealthMaps>,
    window: SlidingCorrelation,
    /// samples pushed so far
    pushes: u64,
    /// the first sample interval, the reference of uniform sampling
    interval: Option<f64>,
    /// value of `pushes` at the last sample whose interval was not `interval`, or which
    /// the host marked as off the command
    last_irregular: u64,
    /// value of `pushes` at the last sample whose interval was not `interval`
    last_irregular_interval: u64,
    /// samples since the last update
    since_update: usize,
    outputs: HealthOutputs,
}

impl HealthMonitor {
    /// A health function with its configuration and (if any) maps.
    pub fn new(config: HealthConfig, maps: Option<HealthMaps>) -> Result<HealthMonitor, String> {
        if let Some(m) = &maps {
            m.check()?;
        }
        if config.window_samples < 4 || config.update_samples == 0 {
            return Err(format!(
                "window of {} samples (at least 4) or update every {} samples (at least 1)",
                config.window_samples, config.update_samples
            ));
        }
        Ok(HealthMonitor {
            window: SlidingCorrelation::new(CHANNELS, config.window_samples),
            config,
            maps,
            pushes: 0,
            interval: None,
            last_irregular: 0,
            last_irregular_interval: 0,
            since_update: 0,
            outputs: HealthOutputs::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &HealthConfig {
        &self.config
    }

    /// Changes the thresholds (tunable between steps); the state follows at the next update.
    pub fn set_thresholds(&mut self, t: Thresholds) {
        self.config.thresholds = t;
    }

    /// The maps, if any.
    pub fn maps(&self) -> Option<&HealthMaps> {
        self.maps.as_ref()
    }

    /// The outputs after the last sample.
    pub fn outputs(&self) -> &HealthOutputs {
        &self.outputs
    }

    /// The window.
    pub fn window(&self) -> &SlidingCorrelation {
        &self.window
    }

    /// Takes one sample of the EMA's and the monitor's signals at time `t`, updates C, and
    /// every `update_samples` samples (window full) the lines and the estimate. `on_command`
    /// false says the command flown at this sample is not the configured one: no estimate
    /// until the sample has left the window.
    pub fn push(
        &mut self,
        t: f64,
        ema: [f64; CHANNELS],
        monitor: [f64; CHANNELS],
        on_command: bool,
    ) -> Result<(), SampleError> {
        let previous = self.window.last_time();
        self.window.push(t, &ema, &monitor)?;
        self.pushes += 1;
        if !on_command {
            self.last_irregular = self.pushes;
        }
        if let Some(p) = previous {
            let dt = t - p;
            match self.interval {
                None => self.interval = Some(dt),
                Some(h) if (dt - h).abs() > UNIFORM * h => {
                    self.last_irregular = self.pushes;
                    self.last_irregular_interval = self.pushes;
                }
                Some(_) => {}
            }
        }
        self.update_correlation();
        // an estimate stops being current as soon as the window leaves the maps' conditions.
        // Of those, only uniform sampling and C's validity can change once an estimate is
        // valid: the command, the maps, the sample interval and the window's length are
        // fixed, a full window stays full, and its start only moves on past the settling time
        if self.outputs.estimate_valid && !(self.outputs.correlation_valid && self.uniform()) {
            self.outputs.estimate_valid = false;
        }
        debug_assert!(
            !self.outputs.estimate_valid || self.estimate_applies(self.interval.unwrap_or(f64::NAN)),
            "an estimate flagged valid outside the maps' conditions"
        );
        if self.window.is_full() {
            self.since_update += 1;
            if self.since_update >= self.config.update_samples {
                self.since_update = 0;
                self.update_lines_and_estimate();
            }
        }
        Ok(())
    }

    fn update_correlation(&mut self) {
        let mut all = self.window.is_full();
        for c in 0..CHANNELS {
            let v = self.window.correlation(c).ok();
            all &= v.is_some();
            self.outputs.correlation[c] = v.unwrap_or(0.0);
        }
        self.outputs.correlation_valid = all;
    }

    /// No irregular interval and no sample off the command is left in the window.
    fn uniform(&self) -> bool {
        self.pushes - self.last_irregular >= self.window.len() as u64 && self.interval.is_some()
    }

    /// No irregular interval is left in the window (samples off the command may be: the
    /// lines are read from whatever speed the window holds).
    fn uniform_sampling(&self) -> bool {
        self.pushes - self.last_irregular_interval >= self.window.len() as u64 && self.interval.is_some()
    }

    fn update_lines_and_estimate(&mut self) {
        let dt = self.interval.unwrap_or(f64::NAN);
        let w: Vec<f64> = self.window.actual(MOTOR_VELOCITY).collect();
        let n = w.len() as f64;
        let mean = w.iter().sum::<f64>() / n;
        let spread = (w.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt();
        let f_m = crate::spectrum::expected_fundamental(mean, self.config.pole_pairs, 3.0);
        let uniform = self.uniform_sampling();
        let o = &mut self.outputs;
        o.line_frequency = f_m;
        for (k, (_, ratio)) in PRECURSORS.iter().enumerate() {
            let a = goertzel::line_amplitude(&w, dt, f_m * ratio);
            o.line_amplitude[k] = if a.is_finite() { a } else { 0.0 };
        }
        o.lines_valid = self.window.is_full() && spread <= STEADY_SPEED * mean.abs() && f_m * dt < 0.5 && uniform;
        self.outputs.estimate_valid = false;
        if self.estimate_applies(dt) {
            self.update_estimate();
        }
    }

    /// The maps' conditions hold for the window (see the module documentation).
    fn estimate_applies(&self, dt: f64) -> bool {
        let Some(m) = &self.maps else { return false };
        self.config.command.as_deref() == Some(m.command.as_str())
            && self.window.is_full()
            && self.uniform()
            && m.window_samples == self.window.len()
            && (dt - m.sample_period).abs() <= UNIFORM * m.sample_period
            && self.window.time(0).is_some_and(|t0| t0 >= m.settle - UNIFORM * m.sample_period)
            && self.outputs.correlation_valid
    }

    fn update_estimate(&mut self) {
        let Some(m) = &self.maps else { return };
        let measured = m.measured(&self.outputs.correlation, &self.outputs.line_amplitude);
        let Ok(e) = m.estimate(&measured) else { return };
        let o = &mut self.outputs;
        for (k, f) in e.faults.iter().enumerate().take(3) {
            o.faults[k] = FaultReading { estimate: f.estimate, low: f.low, high: f.high };
        }
        o.consistency = e.consistency;
        o.estimate_valid = true;
        o.estimates += 1;
        let lows = [o.faults[0].low, o.faults[1].low, o.faults[2].low];
        o.state = self.config.thresholds.classify(&lows, e.consistent);
    }

    /// Checks a value decoded from a saved state: the window, the maps and the counters.
    pub fn check(&self) -> Result<(), String> {
        self.window.check()?;
        if self.window.capacity() != self.config.window_samples {
            return Err("the window's capacity is not the configured window".into());
        }
        if let Some(m) = &self.maps {
            m.check()?;
        }
        if self.last_irregular > self.pushes
            || self.last_irregular_interval > self.last_irregular
            || self.since_update > self.config.update_samples
        {
            return Err("sample counters inconsistent".into());
        }
        // what `push` relies on to check only the conditions that can change
        if self.outputs.estimate_valid && !self.estimate_applies(self.interval.unwrap_or(f64::NAN)) {
            return Err("an estimate flagged valid outside the maps' conditions".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
