//! The experiment clock at work: the start and stop time of an experiment, the acceptance
//! of a communication step (step size, communication point, stop time, the model's work
//! limit) and the advance of the clock after it. The same rules for every FMI version.

use crate::call::{fail, CallResult, Fail};
use crate::instance::{Clock, Instance};
use crate::{status, Layer, Model};

/// The accepted offset of a communication point, as a fraction of the last step size (see
/// the README, "Communication points"): importers that accumulate `t += h` give the
/// expected point exactly, those that compute `t0 + n h` are a few ulps off, and an offset
/// of 1 % of the step is a different point, refused at any time magnitude.
pub const COMMUNICATION_POINT_TOLERANCE: f64 = 0.01;

/// Sets up the experiment's clock (fmi2SetupExperiment, fmi3EnterInitializationMode).
pub fn setup<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Result<(), Fail> {
    if !start_time.is_finite() {
        return Err(fail(format!("startTime = {start_time} is not finite")));
    }
    // An infinite stopTime is what some importers pass for "no stop time".
    let stop = if stop_time_defined && stop_time != f64::INFINITY {
        if !(stop_time.is_finite() && stop_time >= start_time) {
            return Err(fail(format!(
                "stopTime = {stop_time}, expected a finite value >= startTime = {start_time} (or +inf for none)"
            )));
        }
        Some(stop_time)
    } else {
        None
    };
    inst.clock = Clock::new(start_time, stop);
    Ok(())
}

/// An accepted step: where it ends, for the importer and for the model.
#[derive(Debug, Clone, Copy)]
pub struct Accepted {
    /// The step size, in `s`: the clock's `last_step` once the step is done.
    pub h: f64,
    /// The communication point at the step's end, as the importer computes it.
    pub t_end: f64,
    /// Model time at the step's end (since the start time), compensated sum.
    pub elapsed: f64,
    /// The low part of `elapsed`'s compensated sum (see [`Clock::elapsed`]).
    pub elapsed_error: f64,
}

/// Checks a step of `h` from `current` against the clock and the model's work limit.
#[inline(always)]
pub fn accept<M: Model, L: Layer>(inst: &Instance<M, L>, current: f64, h: f64) -> Result<Accepted, Fail> {
    if !positive_finite(h) {
        return Err(bad_step_size(h));
    }
    let clock = &inst.clock;
    let expected = clock.time;
    let unit = if clock.last_step > 0.0 { clock.last_step } else { h };
    let tol = COMMUNICATION_POINT_TOLERANCE * unit;
    let offset = (current - expected).abs();
    // One comparison: NaN fails it.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // the negation is the point: NaN is refused
    if !(offset < tol) {
        return Err(bad_point(current, expected, tol, unit));
    }
    let t_end = current + h;
    if let Some(stop) = clock.stop_time {
        if t_end > stop + tol {
            return Err(past_stop(t_end, stop));
        }
    }
    let (elapsed, elapsed_error) = clock.elapsed_after(h);
    if let Err(e) = inst.model.check_step(elapsed) {
        return Err(refused(h, e));
    }
    Ok(Accepted { h, t_end, elapsed, elapsed_error })
}

/// `h > 0.0 && h < f64::INFINITY` (NaN fails) as one integer comparison: the bits of the
/// positive finite non-zero doubles are exactly 1 ..= the largest finite's, and subtracting
/// 1 wraps +0 above that range (negative values, infinities and NaN are above it already).
#[inline(always)]
pub fn positive_finite(h: f64) -> bool {
    h.to_bits().wrapping_sub(1) < f64::MAX.to_bits()
}

#[cold]
#[inline(never)]
fn bad_step_size(h: f64) -> Fail {
    fail(format!("communicationStepSize = {h}, expected a finite value > 0"))
}

#[cold]
#[inline(never)]
fn bad_point(current: f64, expected: f64, tol: f64, unit: f64) -> Fail {
    fail(format!(
        "currentCommunicationPoint = {current}, expected {expected} (the \
            last point plus its step; accepted within {tol:e} s, 1 % of the \
            step {unit:e} s)"
    ))
}

#[cold]
#[inline(never)]
fn past_stop(t_end: f64, stop: f64) -> Fail {
    fail(format!("step to {t_end} goes past stopTime = {stop}"))
}

#[cold]
#[inline(never)]
fn refused(h: f64, e: crate::ModelError) -> Fail {
    fail(format!("communicationStepSize = {h} refused: {e}"))
}

/// Advances the model to `t` (model time) within the accepted step `a`. A model error puts
/// the instance into the layer's Error state: the model may be half-way through the step,
/// so only a reset or restoring a saved state can make it consistent again.
#[inline(always)]
pub fn advance<M: Model, L: Layer>(inst: &mut Instance<M, L>, a: &Accepted, t: f64) -> Result<(), Fail> {
    match inst.model.do_step(t) {
        Ok(()) => Ok(()),
        Err(e) => Err(step_failed(inst, a.t_end, e)),
    }
}

#[cold]
#[inline(never)]
fn step_failed<M: Model, L: Layer>(inst: &mut Instance<M, L>, t_end: f64, e: crate::ModelError) -> Fail {
    inst.state = L::ERROR;
    fail(format!(
        "{e} at t = {t_end}; the instance is in state {} ({}Reset or restoring an FMU state to continue)",
        L::name(L::ERROR),
        L::PREFIX
    ))
}

/// The clock after the accepted step `a` completed.
#[inline(always)]
pub fn complete<M: Model, L: Layer>(inst: &mut Instance<M, L>, a: &Accepted) {
    inst.clock.time = a.t_end;
    inst.clock.last_step = a.h;
    inst.clock.elapsed = a.elapsed;
    inst.clock.elapsed_error = a.elapsed_error;
}

/// A whole step at once: accept, advance to its end, complete.
#[inline(always)]
pub fn run<M: Model, L: Layer>(inst: &mut Instance<M, L>, current: f64, h: f64) -> CallResult {
    let a = accept(inst, current, h)?;
    advance(inst, &a, a.elapsed)?;
    complete(inst, &a);
    Ok(status::OK)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-comparison test answers what the two comparisons answer: on the special
    /// values, their neighbours and random bit patterns of every sign and exponent.
    #[test]
    fn positive_finite_is_the_two_comparisons() {
        let slow = |h: f64| h > 0.0 && h < f64::INFINITY;
        let mut probes = vec![0.0, -0.0, f64::MIN_POSITIVE, f64::MAX, f64::MIN, f64::INFINITY, f64::NEG_INFINITY];
        probes.extend([f64::NAN, -f64::NAN, f64::from_bits(1), f64::from_bits(0x7ff0_0000_0000_0001), 1e-3, -1e-3]);
        for p in probes.clone() {
            probes.extend([f64::from_bits(p.to_bits().wrapping_add(1)), f64::from_bits(p.to_bits().wrapping_sub(1))]);
        }
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..if cfg!(miri) { 1_000 } else { 1_000_000 } {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            probes.push(f64::from_bits(x));
        }
        for h in probes {
            assert_eq!(positive_finite(h), slow(h), "{h:e} ({:#x})", h.to_bits());
        }
    }
}
