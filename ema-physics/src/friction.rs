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
