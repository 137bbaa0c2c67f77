//! The ACE (actuator control electronics), shared by the detailed model and the monitor.
//!
//! Outer proportional position loop on the measured user position, inner proportional speed
//! loop on the measured motor speed, reference current saturated at +-I_max. Proportional-only
//! loops are deliberate: with dry friction they leave the steady friction position error and
//! the stick-slip the paper shows in section 5a; an integrator would hide both.
//! In the open-loop configuration the position feedback is removed and the command acts as a
//! speed demand (K_p tau theta_c); the inner loops stay.

use crate::params::Params;
use serde::{Deserialize, Serialize};

/// The ACE (section 3): position loop, speed loop and current limit, shared by both models.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// K_p tau: motor speed reference per rad of user position error [1/s].
    pub position_gain_motor: f64,
    /// K_v [A.s/rad].
    pub speed_gain: f64,
    /// I_max \[A\].
    pub current_max: f64,
}

impl Controller {
    /// The gains and limit of the parameter set.
    pub fn new(p: &Params) -> Controller {
        Controller {
            position_gain_motor: p.position_gain * p.gear_ratio,
            speed_gain: p.speed_gain,
            current_max: p.current_max,
        }
    }

    /// Reference current I_ref \[A\]. `feedback` is 1.0 in closed loop and 0.0 in open loop: a
    /// multiplier rather than a branch keeps the inner loop straight-line code.
    #[inline(always)]
    pub fn reference_current(&self, command: f64, user_position: f64, motor_speed: f64, feedback: f64) -> f64 {
        let speed_ref = self.position_gain_motor * (command - feedback * user_position);
        self.saturate(self.speed_gain * (speed_ref - motor_speed))
    }

    /// The I_max saturation of the reference current.
    #[inline(always)]
    pub fn saturate(&self, raw: f64) -> f64 {
        crate::bldc::clamp(raw, -self.current_max, self.current_max)
    }

    /// The same control law before saturation, as coefficients of (command, user position,
    /// motor speed): raw I_ref = a_c theta_c - a_x theta_U - a_w omega_M. The monitor uses this
    /// form to discretise its linear regime exactly; a test checks it against
    /// `reference_current`.
    pub fn linear_law(&self, feedback: f64) -> LinearLaw {
        LinearLaw {
            per_command: self.speed_gain * self.position_gain_motor,
            per_user_position: self.speed_gain * self.position_gain_motor * feedback,
            per_motor_speed: self.speed_gain,
        }
    }
}

/// Coefficients of the unsaturated control law (see `Controller::linear_law`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearLaw {
    pub per_command: f64,
    pub per_user_position: f64,
    pub per_motor_speed: f64,
}

impl LinearLaw {
    #[inline(always)]
    pub fn raw(&self, command: f64, user_position: f64, motor_speed: f64) -> f64 {
        self.per_command * command - self.per_user_position * user_position - self.per_motor_speed * motor_speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_law_is_the_controller_before_saturation() {
        let c = Controller::new(&Params::reference());
        for fb in [0.0, 1.0] {
            let l = c.linear_law(fb);
            for (cmd, x, w) in [(1e-4, 0.0, 0.0), (0.01, 0.004, 30.0), (-0.002, 0.001, -5.0), (0.5, 0.0, 0.0)] {
                let a = c.reference_current(cmd, x, w, fb);
                let b = c.saturate(l.raw(cmd, x, w));
                assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "{a} vs {b}");
            }
        }
        // Saturation at I_max, and the open-loop law ignores the position.
        assert_eq!(c.reference_current(1.0, 0.0, 0.0, 1.0), c.current_max);
        assert_eq!(c.reference_current(1e-5, 0.3, 0.0, 0.0), c.reference_current(1e-5, 0.0, 0.0, 0.0));
    }
}
