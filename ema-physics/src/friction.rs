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
#[allow(clippy::too_many_arguments)]
pub fn borello_step_range(
    v: f64,
    stuck: bool,
    active: f64,
    lo: f64,
    hi: f64,
    fs: f64,
    fd: f64,
    h_over_j: f64,
) -> (f64, bool) {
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
#[cfg(test)] // the reference form the integrator's friction is tested against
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

#[cfg(test)]
mod tests {
    use super::*;
    const H_J: f64 = 1e-6 / 5e-5;

    #[test]
    fn stays_stuck_within_static_friction() {
        for a in [0.0, 0.03, -0.03, 0.034, -0.034] {
            assert_eq!(borello_step(0.0, true, a, 0.034, 0.02, H_J), (0.0, true));
            assert!((friction_torque(0.0, true, a, 0.034, 0.02) + a).abs() < 1e-15);
        }
    }

    #[test]
    fn breaks_away_beyond_static_friction() {
        let (v, stuck) = borello_step(0.0, true, 0.05, 0.034, 0.02, H_J);
        assert!(!stuck);
        assert!((v - H_J * (0.05 - 0.02)).abs() < 1e-15, "accelerates against the dynamic friction");
        let (v, stuck) = borello_step(0.0, true, -0.05, 0.034, 0.02, H_J);
        assert!(!stuck && v < 0.0);
    }

    #[test]
    fn keeps_sliding_with_dynamic_friction() {
        // Active torque between dynamic and static friction: a moving body keeps moving and
        // accelerates (this is what makes stick-slip possible).
        let (v, stuck) = borello_step(1.0, false, 0.025, 0.034, 0.02, H_J);
        assert!(!stuck && v > 1.0);
        // Below the dynamic friction it decelerates but does not stop within the step.
        let (v, stuck) = borello_step(1.0, false, 0.0, 0.034, 0.02, H_J);
        assert!(!stuck && v < 1.0 && v > 0.0);
        assert_eq!(friction_torque(1.0, false, 0.0, 0.034, 0.02), -0.02);
    }

    #[test]
    fn stops_exactly_at_a_velocity_reversal() {
        // The step would carry the velocity through zero: the body stops exactly.
        let (v, stuck) = borello_step(1e-4, false, -0.5, 0.034, 0.02, H_J);
        assert_eq!((v, stuck), (0.0, true));
        let (v, stuck) = borello_step(-1e-4, false, 0.5, 0.034, 0.02, H_J);
        assert_eq!((v, stuck), (0.0, true));
        // And the static test applies at the next step: the large torque breaks it away in the
        // new direction.
        let (v, stuck) = borello_step(0.0, true, 0.5, 0.034, 0.02, H_J);
        assert!(!stuck && v > 0.0);
    }

    #[test]
    fn ripple_peak_breaks_away_a_stuck_body() {
        // Mean torque below the static friction, but the in-step peak above it.
        let (v, stuck) = borello_step_range(0.0, true, 0.03, 0.025, 0.036, 0.034, 0.02, H_J);
        assert!(!stuck && v > 0.0);
        // Peak above static but mean below dynamic: it cannot keep moving.
        assert_eq!(borello_step_range(0.0, true, 0.015, 0.0, 0.036, 0.034, 0.02, H_J), (0.0, true));
        // All within the static friction.
        assert_eq!(borello_step_range(0.0, true, 0.0, -0.03, 0.03, 0.034, 0.02, H_J), (0.0, true));
    }
}
