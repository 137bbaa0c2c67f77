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
#[cfg(test)] // the reference form of the backlash reaction's branches (tested against it)
pub fn dead_band(delta: f64, half_backlash: f64) -> f64 {
    delta - crate::bldc::clamp(delta, -half_backlash, half_backlash)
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
    ///
    /// The value is, bit for bit, `stiffness * db + contact * transmission_damping * dv` with
    /// `db = dead_band(delta, half_backlash)` and `contact = 1` where `db != 0` (test
    /// `reaction_is_the_dead_band_formula_bit_for_bit`), but written as one branch per flank:
    /// the torque feeds the next step's velocities, so its dependency chain is the
    /// integration loop's, and the clamp (two dependent min/max), the subtraction after it and
    /// the contact test on the result lengthened that chain; which flank is in contact changes
    /// rarely, so the branches cost nothing. Per case: beyond the upper flank
    /// `delta - clamp = delta - b` with `db > 0` (exact subtraction of unequal values is never
    /// zero); beyond the lower flank `delta - (-b)`; inside the play `delta - delta = +0`, and
    /// with `contact = 0` the sum is `+0 + (+-0) = +0` (NaN stays NaN in every form).
    #[inline(always)]
    #[allow(clippy::eq_op)] // `delta - delta`: the clamp's result inside the play, NaN included
    pub fn reaction(&self, s: &MechState) -> f64 {
        let delta = s.motor_position * self.inv_ratio - s.user_position;
        let b = self.half_backlash;
        let dv = s.motor_velocity * self.inv_ratio - s.user_velocity;
        // Structural damping acts only while the flanks are in contact.
        if delta > b {
            self.stiffness * (delta - b) + self.transmission_damping * dv
        } else if delta < -b {
            self.stiffness * (delta - -b) + self.transmission_damping * dv
        } else {
            self.stiffness * (delta - delta) + 0.0 * self.transmission_damping * dv
        }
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
        let (wu, stuck_u) =
            borello_step(s.user_velocity, s.user_stuck, act_u, self.user_fs, self.user_fd, self.user_h_over_j);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bldc::StepTorque;

    fn coeffs(backlash: f64) -> MechCoeffs {
        MechCoeffs {
            h: 1e-6,
            inv_ratio: 1.0 / 500.0,
            motor_h_over_j: 1e-6 / 5e-5,
            motor_damping: 1e-5,
            motor_fs: 0.0,
            motor_fd: 0.0,
            user_h_over_j: 1e-6 / 1.0,
            user_damping: 10.0,
            user_fs: 0.0,
            user_fd: 0.0,
            stiffness: 1e6,
            transmission_damping: 100.0,
            half_backlash: 0.5 * backlash,
            stop_min: -0.5,
            stop_max: 0.5,
            hinge_stiffness: 0.0,
        }
    }

    fn torque(t: f64) -> StepTorque {
        StepTorque { mean: t, lo: t, hi: t }
    }

    /// The form `reaction` had before its branches (see there).
    fn reaction_by_dead_band(c: &MechCoeffs, s: &MechState) -> f64 {
        let delta = s.motor_position * c.inv_ratio - s.user_position;
        let db = dead_band(delta, c.half_backlash);
        let contact = if db != 0.0 { 1.0 } else { 0.0 };
        c.stiffness * db + contact * c.transmission_damping * (s.motor_velocity * c.inv_ratio - s.user_velocity)
    }

    #[test]
    fn reaction_is_the_dead_band_formula_bit_for_bit() {
        let mut rng = crate::sensors::Rng::new(11);
        let mut u = |scale: f64| scale * rng.symmetric();
        let mut cases = 0;
        for backlash in [0.0, 1e-5, 1e-3] {
            let c = coeffs(backlash);
            let b = c.half_backlash;
            for k in 0..200_000 {
                let user = u(0.5);
                // Around the flanks: inside the play, beyond either flank, exactly on one, and
                // the motor exactly at the surface (delta = 0).
                let delta = match k % 5 {
                    0 => u(b),
                    1 => b + u(3.0 * b + 1e-9),
                    2 => -b + u(3.0 * b + 1e-9),
                    3 => [b, -b][k % 2],
                    _ => 0.0,
                };
                let s = MechState {
                    motor_position: (user + delta) * 500.0,
                    motor_velocity: u(600.0),
                    user_position: user,
                    user_velocity: u(1.2),
                    ..MechState::default()
                };
                let (fast, plain) = (c.reaction(&s), reaction_by_dead_band(&c, &s));
                assert_eq!(fast.to_bits(), plain.to_bits(), "{s:?}, backlash {backlash}: {fast} vs {plain}");
                cases += 1;
            }
        }
        assert_eq!(cases, 600_000);
        // NaN in, NaN out in both forms.
        let s = MechState { motor_position: f64::NAN, ..MechState::default() };
        assert!(coeffs(1e-5).reaction(&s).is_nan() && reaction_by_dead_band(&coeffs(1e-5), &s).is_nan());
    }

    #[test]
    fn dead_band_has_the_full_free_play() {
        assert_eq!(dead_band(0.4e-3, 0.5e-3), 0.0);
        assert_eq!(dead_band(-0.5e-3, 0.5e-3), 0.0);
        assert!((dead_band(0.7e-3, 0.5e-3) - 0.2e-3).abs() < 1e-15);
        assert!((dead_band(-0.7e-3, 0.5e-3) + 0.2e-3).abs() < 1e-15);
        assert_eq!(dead_band(1e-4, 0.0), 1e-4);
    }

    #[test]
    fn backlash_decouples_the_motor_inside_the_free_play() {
        // Motor turned by 0.4 mrad at the user side inside a 1 mrad free play: no reaction,
        // the surface does not move.
        let c = coeffs(1e-3);
        let mut s = MechState { motor_position: 0.4e-3 * 500.0, ..MechState::default() };
        assert_eq!(c.reaction(&s), 0.0);
        for _ in 0..1000 {
            c.step(&mut s, torque(0.0), 0.0);
        }
        assert_eq!(s.user_position, 0.0);
        // Beyond the free play the transmission pulls the surface along.
        let mut s = MechState { motor_position: 0.6e-3 * 500.0, ..MechState::default() };
        assert!((c.reaction(&s) - 1e6 * 0.1e-3).abs() < 1e-9);
        for _ in 0..1000 {
            c.step(&mut s, torque(0.0), 0.0);
        }
        assert!(s.user_position > 0.0);
    }

    #[test]
    fn hard_stop_holds_the_surface_and_releases_it() {
        let mut c = coeffs(0.0);
        c.user_fs = 5.0;
        c.user_fd = 3.0;
        // Start 1 mrad below the upper stop and push gently into it.
        let x0 = c.stop_max - 1e-3;
        let mut s = MechState { motor_position: x0 * 500.0, user_position: x0, ..MechState::default() };
        for _ in 0..300_000 {
            c.step(&mut s, torque(0.05), 0.0);
            assert!(s.user_position <= c.stop_max);
        }
        assert_eq!(s.user_position, c.stop_max, "held at the stop");
        assert_eq!(s.user_velocity, 0.0);
        // The transmission winds up against the stop: the motor oscillates, lightly damped,
        // about T tau / K_tr = 25 urad ahead of the surface.
        let wind = s.motor_position / 500.0 - s.user_position;
        assert!(wind > 0.0 && wind < 4.0 * 0.05 * 500.0 / 1e6, "wind-up {wind}");
        // Reverse the torque: the surface leaves the stop.
        for _ in 0..300_000 {
            c.step(&mut s, torque(-0.05), 0.0);
        }
        assert!(s.user_position < c.stop_max - 1e-4, "left the stop: {}", s.user_position);
    }

    #[test]
    fn surface_reaching_a_stop_at_speed_is_stopped_inelastically() {
        // The user's velocity into the stop is zeroed; the motor rebounds on the elastic
        // transmission (its energy is returned by the shaft spring), never passing the stop.
        let c = coeffs(0.0);
        let mut s = MechState::default();
        let mut impact = None; // (step, surface speed just before the stop)
        for i in 0..300_000 {
            let before = s.user_velocity;
            c.step(&mut s, torque(1.5), 0.0);
            assert!(s.user_position <= c.stop_max && s.user_position >= c.stop_min);
            assert!(s.user_position < c.stop_max || s.user_velocity <= 0.0);
            if impact.is_none() && s.user_position == c.stop_max {
                impact = Some((i, before));
            }
        }
        let (i, speed) = impact.expect("the surface never reached the stop");
        // At speed, not creeping: 1.5 N.m x 500 accelerates the 1 kg.m2 surface to the stop
        // 0.5 rad away in 0.137 s (step 137 014), arriving at 7.15 rad/s.
        assert!(speed > 1.0, "the surface crept into the stop ({speed} rad/s at step {i})");
    }

    #[test]
    fn stuck_surface_with_friction_holds_against_a_small_load() {
        let mut c = coeffs(0.0);
        c.user_fs = 20.0;
        c.user_fd = 10.0;
        c.motor_fs = 0.03;
        c.motor_fd = 0.02;
        let mut s = MechState::default();
        for _ in 0..10_000 {
            c.step(&mut s, torque(0.0), 15.0);
        }
        assert_eq!((s.user_position, s.user_velocity, s.user_stuck), (0.0, 0.0, true));
        // A load beyond the break-away torque moves it.
        for _ in 0..10_000 {
            c.step(&mut s, torque(0.0), 60.0);
        }
        assert!(s.user_position < 0.0);
    }
}
