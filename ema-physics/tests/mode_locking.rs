//! The hysteresis relays' mode locking under the high-slope ramp, and the current-sensor noise
//! that breaks it (README, "Three faults at once").
//!
//! At the speed limit the reference current is saturated and two phases' relays stay on; the
//! relay of the phase whose Table 1 reference is zero chatters inside its band. Without noise
//! that chatter locks to the commutation (a whole number of relay cycles per sector), and the
//! locked pattern changes in jumps as a fault moves the back-EMFs: the steady speed rises
//! smoothly with a coil short and drops by about 10 rad/s where the pattern changes (friction
//! 4, short in phase a: 529.2 rad/s at 0.0225, 519.6 at 0.02375). The jump does not depend on
//! the internal step (the same figures at 2, 1 and 0.5 us), so it is the model's, not the
//! integrator's. Noise on the current measurements (`sensor.current_noise`) unlocks it.

use ema_physics::*;

/// Mean motor speed over the steady part (0.14-0.42 s) of the high-slope ramp at friction 4
/// with a short `s` in phase a.
fn steady_speed(s: f64, current_noise: f64) -> f64 {
    let mut p = Params::reference();
    p.current_noise = current_noise;
    let mut m = Ema::new(p).unwrap();
    m.set_fault(Fault::FrictionFactor, 4.0).unwrap();
    m.set_fault(Fault::CoilShortA, s).unwrap();
    m.set_closed_loop(true);
    let cmd = StandardCommand::Ramp.command();
    let dt = 2e-5;
    let (start, end) = ((0.14 / dt) as usize, (0.42 / dt) as usize);
    let mut sum = 0.0;
    for j in 0..end {
        m.set_inputs(Inputs { command_position: cmd.value(j as f64 * dt), load_torque: 0.0 }).unwrap();
        m.advance_to((j + 1) as f64 * dt);
        if j >= start {
            sum += m.outputs().motor_velocity;
        }
    }
    sum / (end - start) as f64
}

/// Largest change of the steady speed between neighbouring shorts of 0.018..0.028.
fn largest_jump(current_noise: f64) -> f64 {
    let w: Vec<f64> = (0..=16).map(|k| steady_speed(0.018 + 0.000625 * k as f64, current_noise)).collect();
    w.windows(2).map(|p| (p[1] - p[0]).abs()).fold(0.0, f64::max)
}

#[test]
fn without_current_noise_the_locked_chatter_makes_the_ramp_speed_jump() {
    // Measured: 9.6 rad/s at the pattern change, against 0.3-0.4 rad/s between other neighbours.
    let jump = largest_jump(0.0);
    assert!(jump > 5.0, "largest neighbour change {jump} rad/s");
}

#[test]
fn current_noise_unlocks_the_chatter_and_the_ramp_speed_follows_the_short_smoothly() {
    // Measured: 0.75 rad/s (the trend, about 0.35 rad/s per neighbour, plus the noise's own
    // scatter of the steady mean); the bound is twice that, far below the 9.6 rad/s jump.
    let jump = largest_jump(0.2);
    assert!(jump < 1.5, "largest neighbour change {jump} rad/s");
}
