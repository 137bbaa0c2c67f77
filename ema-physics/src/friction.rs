//! Dry friction by Borello's algorithm, for one rigid body over one fixed step.
//!
//! A body at rest stays at rest while the net active torque is within the static friction
//! (the friction then balances it exactly); otherwise it breaks away against the dynamic
//! friction. A moving body feels the dynamic friction against its velocity; when the velocity
//! would change sign (or reach zero) within the step, the body stops exactly at zero and the
//! static test applies on the next step. This is what produces the break-away, the exact stop at
//! a velocity reversal and stick-slip without the chattering of a smoothed friction law.

/// One Borello step. `active` is every torque on the body except dry friction, `fs`/`fd` the
/// static/dynamic friction magnitudes, `h_over_j` the step over the inertia.
/// Returns the new velocity and whether the body is stuck.
#[inline(always)]
pub fn borello_step(v: f64, stuck: bool, active: f64, fs: f64, fd: f64, h_over_j: f64) -> (f64, bool) {
    if stuck {
        if active.abs() <= fs {
            (0.0, true)
        } else {
            (h_over_j * (active - fd.copysign(active)), false)
        }
    } else {
        let vn = v + h_over_j * (active - fd.copysign(v));
        if vn * v <= 0.0 {
            (0.0, true)
        } else {
            (vn, false)
        }
    }
}

/// Borello step where the active torque varies within the step between `lo` and `hi` (relay
/// ripple of the motor torque) around its mean `active`. A body at rest breaks away as soon as
/// the instantaneous torque exceeds the static friction anywhere in the step, so the
/// break-away instant does not depend on how the step averages the ripple; the motion itself
/// is driven by the mean. A moving body is as in `borello_step`.
#[inline(always)]
pub fn borello_step_range(v: f64, stuck: bool, active: f64, lo: f64, hi: f64, fs: f64, fd: f64, h_over_j: f64) -> (f64, bool) {
    if stuck {
        let up = hi - fs;
        let down = -fs - lo;
        if up <= 0.0 && down <= 0.0 {
            (0.0, true)
        } else {
            // Break in the direction of the larger exceedance; dynamic friction may stop the
            // body again within the same step if the mean torque cannot keep it moving.
            let dir = if up >= down { 1.0 } else { -1.0 };
            let vn = h_over_j * (active - fd * dir);
            if vn * dir > 0.0 {
                (vn, false)
            } else {
                (0.0, true)
            }
        }
    } else {
        borello_step(v, false, active, fs, fd, h_over_j)
    }
}

/// Friction torque the body feels in the state `(v, stuck)` under `active` (for outputs and
/// tests): it balances the active torque while stuck, otherwise opposes the motion.
pub fn friction_torque(v: f64, stuck: bool, active: f64, fs: f64, fd: f64) -> f64 {
    if stuck {
        if active.abs() <= fs {
            -active
        } else {
            -fd.copysign(active)
        }
    } else {
        -fd.copysign(v)
    }
}
