//! The features of a case from its three EMA runs against the monitor's (see the parent
//! module for what each feature is and why).

use anyhow::{anyhow, bail, Result};

use crate::analysis::{fundamental_guess, steady_spectrum, MotorData};
use crate::correlation::correlation;
use crate::scenario::Scenario;
use crate::signals::{
    CURRENTS, CURRENT_REFERENCE, MOTOR_POSITION, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION, USER_VELOCITY,
};
use crate::spectrum::{refined_line, LineId};
use crate::trace::Trace;

/// The features of a case from its three EMA runs (sine, open-loop step, ramp; the order of
/// `map_scenarios`) and the monitor's runs on the same scenarios.
pub fn features(scenarios: &[Scenario], ema: &[Trace], monitor: &[Trace], motor: MotorData) -> Result<Vec<f64>> {
    let c = |k: usize, signal: &str| -> Result<f64> {
        let (a, b) = (ema[k].get(signal), monitor[k].get(signal));
        let (a, b) = a.zip(b).ok_or_else(|| anyhow!("`{signal}` was not recorded"))?;
        correlation(a, b, &ema[k].time).map_err(|e| anyhow!("C of {signal} under {}: {e}", scenarios[k].name))
    };
    let (sine, ol_step, ramp) = (0, 1, 2);
    let (sc, tr) = (&scenarios[ramp], &ema[ramp]);
    let (guess, _) = fundamental_guess(sc, tr, motor);
    let spectrum = steady_spectrum(sc, tr, MOTOR_VELOCITY);
    let lines = spectrum
        .as_ref()
        .and_then(|s| s.lines(guess))
        .ok_or_else(|| anyhow!("no f_M line in the ramp's motor-velocity spectrum"))?;
    // the located lines' amplitudes read at their peaks, not at a bin (see refined_line)
    let w = tr.get(MOTOR_VELOCITY).expect("the spectrum had it");
    let steady = &w[sc.steady_index().min(w.len())..w.len().saturating_sub(1)];
    let resolution = lines.resolution;
    let refined = |id: LineId| {
        let l = lines.get(id);
        refined_line(steady, tr.dt(), l.freq, resolution).map_or(f64::NAN, |r| r.amp)
    };
    let (re, im) = angle_phasor(sc, tr, MOTOR_TORQUE, 2.0 * motor.pole_pairs)?;
    let [ia, ib] = phase_current_balance(sc, tr)?;
    Ok(vec![
        c(sine, CURRENT_REFERENCE)?,
        c(ol_step, USER_POSITION)?,
        c(ramp, USER_VELOCITY)?,
        c(ramp, MOTOR_TORQUE)?,
        refined(LineId::Sub3),
        refined(LineId::Sub6),
        re,
        im,
        ia,
        ib,
    ])
}

/// The rms current of phases a and b over the steady part, relative to the mean rms of the
/// three, minus one (phase c's follows: the three sum to zero). The pattern of the three tells
/// the shorted phase (a short in b gives a short in a's pattern shifted by one phase), not its
/// sign: with the per-phase coil model a 0.01 short in a gives -4.9 %, -1.7 % and +6.6 % in
/// a, b, c, a 0.03 short +7.6 %, -1.5 % and -6.1 % (measured at friction 4, no noise).
fn phase_current_balance(sc: &Scenario, tr: &Trace) -> Result<[f64; 2]> {
    let i0 = sc.steady_index();
    let rms = CURRENTS
        .map(|name| {
            let x = tr.get(name).ok_or_else(|| anyhow!("`{name}` was not recorded"))?;
            let x = &x[i0.min(x.len())..];
            Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt())
        })
        .into_iter()
        .collect::<Result<Vec<f64>>>()?;
    let mean = rms.iter().sum::<f64>() / 3.0;
    if mean.is_nan() || mean <= 0.0 {
        bail!("no phase current flows in the steady part of {}", sc.name);
    }
    Ok([rms[0] / mean - 1.0, rms[1] / mean - 1.0])
}

/// Phasor of `signal` (mean removed) at `order` times the motor angle, over the scenario's
/// steady part: 2/N sum x e^(-j order theta_M).
fn angle_phasor(sc: &Scenario, tr: &Trace, signal: &str, order: f64) -> Result<(f64, f64)> {
    let (x, th) = tr.get(signal).zip(tr.get(MOTOR_POSITION)).ok_or_else(|| anyhow!("`{signal}` not recorded"))?;
    let i0 = sc.steady_index().min(x.len());
    let (x, th) = (&x[i0..], &th[i0..]);
    if x.len() < 16 {
        bail!("the steady part of {} is too short for the torque phasor", sc.name);
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (v, t) in x.iter().zip(th) {
        let (s, c) = (order * t).sin_cos();
        re += (v - mean) * c;
        im -= (v - mean) * s;
    }
    let n = x.len() as f64;
    Ok((2.0 * re / n, 2.0 * im / n))
}
