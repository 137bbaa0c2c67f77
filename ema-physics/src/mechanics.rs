//! Mechanics of the detailed model: two bodies (motor with gear; user surface) coupled by the
//! transmission stiffness through a backlash dead band downstream of the reducer, viscous
//! damping, Borello dry friction on both bodies, hard stops on the surface.
//!
//! Integration is semi-implicit (symplectic) Euler: velocities first, positions with the new
//! velocities. At h = 1 us the fastest mechanical mode (the surface on the transmission, about
//! 1000 rad/s) has omega h = 1e-3, so the scheme is accurate and its energy error bounded.

use crate::bldc::StepTorque;
use crate::friction::{borello_step, borello_step_range};
use serde::{Deserialize, Serialize};

/// Dead band of total width `backlash` (free play +-backlash/2 around zero).
#[inline(always)]
pub fn dead_band(delta: f64, half_backlash: f64) -> f64 {
    delta - delta.clamp(-half_backlash, half_backlash)
}

/// Mechanical state of the two bodies.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MechState {
    pub motor_position: f64,
    pub motor_velocity: f64,
    pub motor_stuck: bool,
    pub user_position: f64,
    pub user_velocity: f64,
    pub user_stuck: bool,
}

impl Default for MechState {
    fn default() -> MechState {
        MechState {
            motor_position: 0.0,
            motor_velocity: 0.0,
            motor_stuck: true,
            user_position: 0.0,
            user_velocity: 0.0,
            user_stuck: true,
        }
    }
}

/// Mechanical coefficients, with friction and backlash already including the faults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MechCoeffs {
    pub h: f64,
    pub inv_ratio: f64,
    pub motor_h_over_j: f64,
    pub motor_damping: f64,
    pub motor_fs: f64,
    pub motor_fd: f64,
    pub user_h_over_j: f64,
    pub user_damping: f64,
    pub user_fs: f64,
    pub user_fd: f64,
    pub stiffness: f64,
    pub transmission_damping: f64,
    pub half_backlash: f64,
    pub stop_min: f64,
    pub stop_max: f64,
    pub hinge_stiffness: f64,
}

impl MechCoeffs {
    /// Transmission reaction torque T_reaz at the user side.
    #[inline(always)]
    pub fn reaction(&self, s: &MechState) -> f64 {
        let delta = s.motor_position * self.inv_ratio - s.user_position;
        let db = dead_band(delta, self.half_backlash);
        // Structural damping acts only while the flanks are in contact.
        let contact = if db != 0.0 { 1.0 } else { 0.0 };
        self.stiffness * db + contact * self.transmission_damping * (s.motor_velocity * self.inv_ratio - s.user_velocity)
    }

    /// One step under motor torque `tm` and external load torque `load` (positive load opposes
    /// positive surface motion). Returns the reaction torque used.
    #[inline(always)]
    pub fn step(&self, s: &mut MechState, tm: StepTorque, load: f64) -> f64 {
        let t_reaz = self.reaction(s);
        let rest = -self.motor_damping * s.motor_velocity - t_reaz * self.inv_ratio;
        let (wm, stuck_m) = borello_step_range(
            s.motor_velocity,
            s.motor_stuck,
            tm.mean + rest,
            tm.lo + rest,
            tm.hi + rest,
            self.motor_fs,
            self.motor_fd,
            self.motor_h_over_j,
        );
        let act_u = t_reaz - self.user_damping * s.user_velocity - load - self.hinge_stiffness * s.user_position;
        let (wu, stuck_u) = borello_step(s.user_velocity, s.user_stuck, act_u, self.user_fs, self.user_fd, self.user_h_over_j);
        s.motor_velocity = wm;
        s.motor_stuck = stuck_m;
        s.motor_position += wm * self.h;
        let mut wu = wu;
        let mut stuck_u = stuck_u;
        let mut xu = s.user_position + wu * self.h;
        // Hard stops: the surface is held at the stop and its velocity into the stop zeroed;
        // the friction logic then sees it at rest, so leaving the stop needs a break-away.
        if xu >= self.stop_max {
            xu = self.stop_max;
            if wu > 0.0 {
                wu = 0.0;
                stuck_u = true;
            }
        } else if xu <= self.stop_min {
            xu = self.stop_min;
            if wu < 0.0 {
                wu = 0.0;
                stuck_u = true;
            }
        }
        s.user_position = xu;
        s.user_velocity = wu;
        s.user_stuck = stuck_u;
        t_reaz
    }
}
