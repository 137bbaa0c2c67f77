//! What one EMA run against the monitor reduces to (`RunAnalysis`): the correlation
//! coefficient of every common output and the spectral lines of the motor and user
//! velocities over the steady part, each line located at an FFT bin and then read at its peak
//! (`phm::spectrum::Lines::refined`: a bin reads a line between bins up to 15 % low, by an
//! amount that moves with the motor's speed, which would add a spurious trend). Pure: works on any pair of traces on one grid (FMU runs
//! or CSV recordings).

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use crate::correlation::correlation;
use crate::scenario::Scenario;
use crate::signals::{COMMON_OUTPUTS, MOTOR_VELOCITY, USER_VELOCITY};
use crate::spectrum::{amplitude_spectrum, expected_fundamental, Line, Lines, Spectrum};
use crate::trace::Trace;

/// Motor data used to place the fundamental (eq. 7).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct MotorData {
    pub pole_pairs: f64,
    pub phases: f64,
}

impl Default for MotorData {
    fn default() -> Self {
        MotorData { pole_pairs: 4.0, phases: 3.0 }
    }
}

/// What one EMA run against the monitor reduces to.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunAnalysis {
    pub scenario: String,
    pub faults: Vec<(String, f64)>,
    /// C of eq. 2 per common output (NaN where undefined)
    pub corr: Vec<(String, f64)>,
    pub mean_motor_speed: f64,
    /// the lines read at their peaks
    pub motor_lines: Option<Lines>,
    pub user_lines: Option<Lines>,
    /// the lines as the FFT bins read them (the report's amplitude error, and the findings
    /// checked on them to tell what the refinement changed)
    #[serde(default)]
    pub motor_lines_binned: Option<Lines>,
    #[serde(default)]
    pub user_lines_binned: Option<Lines>,
    /// largest line of the whole steady spectrum (above 2 bins)
    pub motor_dominant: Option<Line>,
    pub user_dominant: Option<Line>,
}

impl RunAnalysis {
    pub fn c(&self, signal: &str) -> f64 {
        self.corr.iter().find(|(n, _)| n == signal).map(|p| p.1).unwrap_or(f64::NAN)
    }
    pub fn fault(&self, name: &str) -> Option<f64> {
        self.faults.iter().find(|(n, _)| n == name).map(|p| p.1)
    }
}

/// The samples of a signal over the scenario's steady part, the spectra's window.
pub fn steady_part<'a>(sc: &Scenario, tr: &'a Trace, signal: &str) -> Option<&'a [f64]> {
    let x = tr.get(signal)?;
    // window [steady_from, duration): a whole number of samples, so that the resolution is
    // exactly 1 / (duration - steady_from)
    let end = x.len().saturating_sub(1);
    let i0 = sc.steady_index().min(end);
    if end - i0 < 16 {
        return None;
    }
    Some(&x[i0..end])
}

/// Spectrum of a signal over the scenario's steady part.
pub fn steady_spectrum(sc: &Scenario, tr: &Trace, signal: &str) -> Option<Spectrum> {
    Some(amplitude_spectrum(steady_part(sc, tr, signal)?, tr.dt()))
}

/// The guess of the fundamental: the command frequency for a periodic command, else the
/// electrical frequency 2 p n f_wM from the mean motor speed over the steady part (eq. 7).
pub fn fundamental_guess(sc: &Scenario, tr: &Trace, motor: MotorData) -> (f64, f64) {
    let w = tr.get(MOTOR_VELOCITY).unwrap_or(&[]);
    let i0 = sc.steady_index().min(w.len());
    let part = &w[i0..];
    let mean = if part.is_empty() { 0.0 } else { part.iter().sum::<f64>() / part.len() as f64 };
    let guess = match sc.command_frequency() {
        Some(f) => f,
        None => expected_fundamental(mean, motor.pole_pairs, motor.phases),
    };
    (guess, mean)
}

/// Reduce an EMA trace and a monitor trace on the same grid to C and spectral lines.
pub fn analyse(
    sc: &Scenario,
    faults: &[(String, f64)],
    ema: &Trace,
    mon: &Trace,
    motor: MotorData,
) -> Result<RunAnalysis> {
    if ema.len() != mon.len() {
        return Err(anyhow!("EMA and monitor traces have different lengths ({} vs {})", ema.len(), mon.len()));
    }
    let mut corr = Vec::new();
    for s in COMMON_OUTPUTS {
        let c = match (ema.get(s), mon.get(s)) {
            (Some(a), Some(b)) => correlation(a, b, &ema.time).unwrap_or(f64::NAN),
            _ => f64::NAN,
        };
        corr.push((s.to_string(), c));
    }
    let (guess, mean) = fundamental_guess(sc, ema, motor);
    let binned = |sig: &str| -> Option<Lines> {
        let spec = steady_spectrum(sc, ema, sig)?;
        if guess < 2.0 * spec.resolution {
            // the motor is (nearly) at rest: take the dominant line above 2 bins
            let d = spec.dominant(2.0 * spec.resolution)?;
            spec.lines(d.freq)
        } else {
            spec.lines(guess)
        }
    };
    let refined = |sig: &str, lines: &Option<Lines>| -> Option<Lines> {
        let x = steady_part(sc, ema, sig)?;
        lines.as_ref().map(|l| l.refined(x, ema.dt()))
    };
    let (motor_binned, user_binned) = (binned(MOTOR_VELOCITY), binned(USER_VELOCITY));
    Ok(RunAnalysis {
        scenario: sc.name.clone(),
        faults: faults.to_vec(),
        corr,
        mean_motor_speed: mean,
        motor_lines: refined(MOTOR_VELOCITY, &motor_binned),
        user_lines: refined(USER_VELOCITY, &user_binned),
        motor_lines_binned: motor_binned,
        user_lines_binned: user_binned,
        motor_dominant: steady_spectrum(sc, ema, MOTOR_VELOCITY).and_then(|s| s.dominant(2.0 * s.resolution)),
        user_dominant: steady_spectrum(sc, ema, USER_VELOCITY).and_then(|s| s.dominant(2.0 * s.resolution)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::StdCommand;

    #[test]
    fn analysis_of_synthetic_traces() {
        let sc = StdCommand::Ramp.scenario();
        let names: Vec<String> = COMMON_OUTPUTS.iter().map(|s| s.to_string()).collect();
        let mut ema = Trace::new(&names);
        let mut mon = Trace::new(&names);
        let w = 2040.0 / 24.0 * 2.0 * std::f64::consts::PI;
        for (k, t) in sc.grid().into_iter().enumerate() {
            let _ = k;
            let ripple = 5.0 * (2.0 * std::f64::consts::PI * 2040.0 * t).sin()
                + 2.0 * (2.0 * std::f64::consts::PI * 680.0 * t).sin();
            let m = [w * t / 500.0, w / 500.0, w * t, w, 0.5, 20.0];
            let e = [0.98 * w * t / 500.0, (w + ripple) / 500.0, 0.98 * w * t, w + ripple, 0.6, 20.0];
            mon.push(t, &m);
            ema.push(t, &e);
        }
        let a = analyse(&sc, &[], &ema, &mon, MotorData::default()).unwrap();
        assert!((a.c(crate::signals::CURRENT_REFERENCE) - 1.0).abs() < 1e-12);
        assert!((a.c(crate::signals::MOTOR_TORQUE) - 0.5 / 0.6).abs() < 1e-12);
        assert!((a.c(crate::signals::USER_POSITION) - 1.0 / 0.98).abs() < 1e-9);
        let l = a.motor_lines.unwrap();
        assert!((l.fundamental.freq - 2040.0).abs() < 5.0);
        assert!((l.sub3.amp - 2.0).abs() < 0.1, "{:?}", l.sub3);
        assert!(l.sub6.amp < 0.1);
    }
}
