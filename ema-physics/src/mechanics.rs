//! Mechanics of the detailed model: two bodies (motor with gear; user surface) coupled by the
//! transmission shaft (stiffness and structural damping) behind a backlash downstream of the
//! reducer, viscous damping, Borello dry friction on both bodies, hard stops on the surface.
//!
//! Backlash is the paper's (section 5, after Borello & Dalla Vedova 2014): Simulink's
//! "Backlash" block, a play operator on the position passed to the shaft. Its input is the
//! motor angle at the user side, theta_M / tau; its output theta_B stays put while the input
//! moves inside the free play and follows the input from the band's edge (theta_B = input -+
//! half the play) once the input pushes on it. The shaft then twists between theta_B and the
//! surface: T_reaz = K_tr (theta_B - theta_U) + C_tr (omega_B - omega_U), with omega_B the
//! output's velocity (omega_M / tau while it follows, 0 while it holds). Giving omega_B its
//! mean over the step of a pick-up (so the damping's jump would not snap to the step grid) was
//! tried: it did not reduce the spread between step sizes (cl_step torque in 100 us means
//! 1.11 % against 1.13 % for h against h/10) and moved the other commands' figures either way.
//!
//! As in the paper's block diagram (Fig. 8) the motor always feels T_reaz / tau, inside the
//! band too: the load path stays whole (a load on the surface is always the motor's to hold).
//! Letting the motor turn free inside the band was tried: the held output then carried any load
//! on its own, so a motor drifting into the band held a hinge moment with no torque (the hinge
//! test's mean torque fell to 14 % of K_h theta / tau). The price of the paper's form: while
//! the output holds, the motor's shaft work T_reaz omega_M / tau is not the shaft's input power
//! T_reaz omega_B = 0, so energy is not conserved across the band. It shows when a wound-up
//! shaft sends the motor back across a large play: the surface arriving at a stop at full speed
//! with a 1 mrad play is pulled off it again and again (test
//! `pushing_into_the_hard_stop_with_every_fault_at_its_maximum`).
//!
//! Integration is semi-implicit (symplectic) Euler: velocities first, positions with the new
//! velocities, then the play operator on the new motor position. At h = 1 us the fastest
//! mechanical mode (the surface on the transmission, about 1000 rad/s) has omega h = 1e-3, so
//! the scheme is accurate and its energy error bounded.

use crate::bldc::StepTorque;
use crate::friction::{borello_step, borello_step_range};
use serde::{Deserialize, Serialize};

/// The play operator (Simulink's "Backlash" block) of half width `half` on input `x`, from
/// output `y`: the new output, and whether the input drives it (at an edge of the band, moving
/// outward or at rest there). With `half = 0` the output is the input, always driven.
#[inline(always)]
pub fn play(x: f64, y: f64, half: f64) -> (f64, bool) {
    let lo = x - half;
    let hi = x + half;
    if y <= lo {
        (lo, true)
    } else if y >= hi {
        (hi, true)
    } else {
        (y, false)
    }
}

/// Mechanical state of the two bodies and of the backlash between them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MechState {
    pub motor_position: f64,
    pub motor_velocity: f64,
    pub motor_stuck: bool,
    pub user_position: f64,
    pub user_velocity: f64,
    pub user_stuck: bool,
    /// theta_B, the play operator's output at the user side \[rad\]: the shaft's input end.
    pub backlash_position: f64,
    /// Whether the motor drives theta_B (at an edge of the free play) rather than leaving it
    /// held inside the band.
    pub backlash_engaged: bool,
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
            // At rest in the middle of the free play (at its edge when there is none: the
            // first step's play operator engages it).
            backlash_position: 0.0,
            backlash_engaged: false,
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
    /// Transmission reaction torque T_reaz at the user side: the shaft's twist between the
    /// play operator's output and the surface, with its damping on their velocity difference.
    #[inline(always)]
    pub fn reaction(&self, s: &MechState) -> f64 {
        // omega_B: the output follows the motor while driven, holds (0) inside the band.
        let wb = if s.backlash_engaged { s.motor_velocity * self.inv_ratio } else { 0.0 };
        self.stiffness * (s.backlash_position - s.user_position) + self.transmission_damping * (wb - s.user_velocity)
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
        (s.backlash_position, s.backlash_engaged) =
            play(s.motor_position * self.inv_ratio, s.backlash_position, self.half_backlash);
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

    #[test]
    fn play_output_is_the_clamp_of_the_held_output_to_the_band() {
        // The play operator's value is clamp(y, x - b, x + b), bit for bit; it is driven
        // exactly when the clamp acts or the input rests on an edge.
        let mut rng = crate::sensors::Rng::new(5);
        let mut u = |scale: f64| scale * rng.symmetric();
        for half in [0.0, 5e-6, 5e-4] {
            for k in 0..100_000 {
                let x = u(0.5);
                let y = match k % 3 {
                    0 => x + u(3.0 * half + 1e-9),
                    1 => x - half,
                    _ => x + half,
                };
                let (out, driven) = play(x, y, half);
                assert_eq!(out.to_bits(), crate::bldc::clamp(y, x - half, x + half).to_bits(), "{x} {y} {half}");
                assert_eq!(driven, y <= x - half || y >= x + half);
            }
        }
    }

    /// The input travel between a reversal of the input and the output's first move, and the
    /// output's travel over the reversal (which must be none).
    fn lost_motion_at_reversal(half: f64, dx: f64) -> (f64, f64) {
        let (mut x, mut y) = (0.0, 0.0);
        // Forward well past the band: the output follows at x - half.
        while x < 2.0 * half + 1000.0 * dx {
            x += dx;
            let (o, driven) = play(x, y, half);
            y = o;
            assert!(driven || x < half + dx, "driven forward at {x}");
        }
        assert!((y - (x - half)).abs() <= 1e-15, "follows at the lower side of the band: {y} vs {}", x - half);
        // Reverse: the output holds until the input has crossed the whole free play.
        let (x_rev, y_rev) = (x, y);
        loop {
            x -= dx;
            let (o, driven) = play(x, y, half);
            if o != y {
                assert!(driven);
                // Moving, it follows at the other side of the band.
                assert_eq!(o.to_bits(), (x + half).to_bits());
                return (x_rev - x, y_rev - y);
            }
            assert!(!driven || half == 0.0);
            y = o;
        }
    }

    #[test]
    fn play_holds_for_exactly_the_free_play_at_a_reversal_then_follows() {
        for (backlash, dx) in [(1e-3, 1e-7), (2e-5, 3e-9), (5e-4, 1.7e-6)] {
            let (lost, moved) = lost_motion_at_reversal(0.5 * backlash, dx);
            assert_eq!(moved, 0.0, "the output held still");
            // The output starts following at the first input step past the far edge: the lost
            // motion is the free play, rounded up to the input's step.
            assert!(lost >= backlash && lost <= backlash + dx * (1.0 + 1e-6), "lost {lost} vs {backlash}");
        }
        // No free play: the output moves with the input's first step back.
        let (lost, _) = lost_motion_at_reversal(0.0, 1e-7);
        assert!((lost - 1e-7).abs() < 1e-18, "{lost}");
    }

    /// The rigid link (no backlash): T_reaz = K (theta_M / tau - theta_U) + C (omega_M / tau -
    /// omega_U), always felt by the motor; the step otherwise as `MechCoeffs::step`.
    fn rigid_step(c: &MechCoeffs, s: &mut MechState, tm: StepTorque, load: f64) {
        let t = c.stiffness * (s.motor_position * c.inv_ratio - s.user_position)
            + c.transmission_damping * (s.motor_velocity * c.inv_ratio - s.user_velocity);
        let rest = -c.motor_damping * s.motor_velocity - t * c.inv_ratio;
        let (wm, stuck_m) = borello_step_range(
            s.motor_velocity,
            s.motor_stuck,
            tm.mean + rest,
            tm.lo + rest,
            tm.hi + rest,
            c.motor_fs,
            c.motor_fd,
            c.motor_h_over_j,
        );
        let act_u = t - c.user_damping * s.user_velocity - load - c.hinge_stiffness * s.user_position;
        let (wu, stuck_u) = borello_step(s.user_velocity, s.user_stuck, act_u, c.user_fs, c.user_fd, c.user_h_over_j);
        (s.motor_velocity, s.motor_stuck) = (wm, stuck_m);
        s.motor_position += wm * c.h;
        (s.user_velocity, s.user_stuck) = (wu, stuck_u);
        s.user_position = clamp_stop(c, s.user_position + wu * c.h, &mut s.user_velocity, &mut s.user_stuck);
    }

    fn clamp_stop(c: &MechCoeffs, xu: f64, wu: &mut f64, stuck: &mut bool) -> f64 {
        if xu >= c.stop_max {
            if *wu > 0.0 {
                (*wu, *stuck) = (0.0, true);
            }
            c.stop_max
        } else if xu <= c.stop_min {
            if *wu < 0.0 {
                (*wu, *stuck) = (0.0, true);
            }
            c.stop_min
        } else {
            xu
        }
    }

    #[test]
    fn zero_backlash_is_the_rigid_link_bit_for_bit() {
        let mut c = coeffs(0.0);
        (c.motor_fs, c.motor_fd, c.user_fs, c.user_fd) = (0.03, 0.02, 20.0, 10.0);
        let mut rng = crate::sensors::Rng::new(3);
        // Engaged from the start (the default state engages on its first step).
        let mut s = MechState { backlash_engaged: true, ..MechState::default() };
        let mut r = s;
        let mut tm = 0.0;
        for k in 0..400_000 {
            if k % 2000 == 0 {
                tm = 1.2 * rng.symmetric();
            }
            let load = 50.0 * (k as f64 * 1e-5).sin();
            c.step(&mut s, torque(tm), load);
            rigid_step(&c, &mut r, torque(tm), load);
            assert!(s.backlash_engaged);
            assert_eq!(s.backlash_position.to_bits(), (s.motor_position * c.inv_ratio).to_bits());
            let pair = |m: &MechState| [m.motor_position, m.motor_velocity, m.user_position, m.user_velocity];
            assert_eq!(pair(&s).map(f64::to_bits), pair(&r).map(f64::to_bits), "step {k}");
        }
        assert!(s.user_position.abs() > 1e-4, "the surface moved: {}", s.user_position);
    }

    #[test]
    fn inside_the_free_play_the_shaft_output_holds() {
        // Motor turned by 0.4 mrad at the user side inside a 1 mrad free play (the output in
        // the band's middle): the output holds, no shaft torque, the surface does not move.
        let c = coeffs(1e-3);
        let mut s = MechState { motor_position: 0.4e-3 * 500.0, ..MechState::default() };
        assert_eq!(c.reaction(&s), 0.0);
        for _ in 0..1000 {
            c.step(&mut s, torque(0.0), 0.0);
        }
        assert_eq!((s.user_position, s.backlash_position, s.backlash_engaged), (0.0, 0.0, false));
        // Beyond the free play the output moves to the band's edge and the shaft pulls the
        // surface along.
        let mut s = MechState { motor_position: 0.6e-3 * 500.0, ..MechState::default() };
        c.step(&mut s, torque(0.0), 0.0);
        assert!(s.backlash_engaged && (s.backlash_position - 0.1e-3).abs() < 1e-12);
        assert!((c.reaction(&s) - 1e6 * (s.backlash_position - s.user_position)).abs() < 1e-3);
        for _ in 0..1000 {
            c.step(&mut s, torque(0.0), 0.0);
        }
        assert!(s.user_position > 0.0);
        // A wound-up shaft keeps its twist while the motor backs off inside the band: the
        // output holds, its velocity counts as zero in the damping, the surface is pulled
        // toward it, and the motor feels the shaft's torque (the paper's load path).
        let mut s = MechState {
            motor_position: 0.6e-3 * 500.0,
            backlash_position: 0.1e-3,
            motor_velocity: -100.0,
            motor_stuck: false,
            ..MechState::default()
        };
        let (w0, t) = (s.motor_velocity, c.reaction(&s));
        assert_eq!(t, 1e6 * 0.1e-3);
        c.step(&mut s, torque(0.0), 0.0);
        assert!(!s.backlash_engaged && s.backlash_position == 0.1e-3);
        let expect = w0 + c.motor_h_over_j * (-c.motor_damping * w0 - t * c.inv_ratio);
        assert_eq!(s.motor_velocity, expect);
        assert!(s.user_velocity > 0.0);
        assert_eq!(c.reaction(&s), 1e6 * (0.1e-3 - s.user_position) + 100.0 * (0.0 - s.user_velocity));
    }

    #[test]
    fn hard_stop_holds_the_surface_and_releases_it() {
        let mut c = coeffs(0.0);
        c.user_fs = 5.0;
        c.user_fd = 3.0;
        // Start 1 mrad below the upper stop and push gently into it.
        let x0 = c.stop_max - 1e-3;
        let mut s = MechState {
            motor_position: x0 * 500.0,
            user_position: x0,
            backlash_position: x0,
            backlash_engaged: true,
            ..MechState::default()
        };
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
