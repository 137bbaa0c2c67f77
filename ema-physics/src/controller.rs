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

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// K_p tau: motor speed reference per rad of user position error [1/s].
    pub position_gain_motor: f64,
    /// K_v [A.s/rad].
    pub speed_gain: f64,
    /// I_max [A].
    pub current_max: f64,
}

impl Controller {
    pub fn new(p: &Params) -> Controller {
        Controller {
            position_gain_motor: p.position_gain * p.gear_ratio,
            speed_gain: p.speed_gain,
            current_max: p.current_max,
        }
    }

    /// Reference current I_ref [A]. `feedback` is 1.0 in closed loop and 0.0 in open loop: a
    /// multiplier rather than a branch keeps the inner loop straight-line code.
    #[inline(always)]
    pub fn reference_current(&self, command: f64, user_position: f64, motor_speed: f64, feedback: f64) -> f64 {
        let speed_ref = self.position_gain_motor * (command - feedback * user_position);
        (self.speed_gain * (speed_ref - motor_speed)).clamp(-self.current_max, self.current_max)
    }
}
