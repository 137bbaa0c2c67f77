//! Sub-grid steps of the monitor through its exported functions: a run of 1e-7 s steps gives
//! the bits of a run of 1 ms steps at every ms (the discrete parts act on the 10 us grid
//! only), and a state saved between grid points continues bit for bit.

use ema_monitor::common::*;
use ema_monitor::fmi2_exports as exports;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::Slave;

fn slave() -> Slave {
    let s = Slave::new(&ema_monitor::MonitorFmu::description().guid);
    s.init();
    assert_eq!(s.set(VR_COMMAND_POSITION, 0.05), FMI2_OK);
    s
}

fn outputs(s: &Slave) -> Vec<u64> {
    [VR_USER_POSITION, VR_USER_VELOCITY, VR_MOTOR_POSITION, VR_MOTOR_VELOCITY, VR_MOTOR_TORQUE, VR_CURRENT_REFERENCE]
        .map(|vr| s.get(vr).to_bits())
        .to_vec()
}

#[test]
fn a_run_of_1e7_steps_gives_the_bits_of_a_run_of_1_ms_steps() {
    let run = |h: f64| {
        let mut s = slave();
        let per_ms = (1e-3 / h).round() as usize;
        (0..40)
            .map(|_| {
                for _ in 0..per_ms {
                    assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
                }
                // The state outputs (the means are over different intervals).
                outputs(&s)[..4].to_vec()
            })
            .collect::<Vec<_>>()
    };
    let coarse = run(1e-3);
    // About 1.07 rad/s at the speed limit: 0.04 rad in 40 ms at most.
    assert!(f64::from_bits(coarse[39][0]) > 0.02, "the step command must move the surface");
    assert_eq!(run(1e-7), coarse);
}

#[test]
fn a_state_saved_between_grid_points_continues_bit_for_bit() {
    let mut a = slave();
    a.step(1e-3);
    a.step(3.3e-6);
    a.set(VR_COMMAND_POSITION, 0.02);
    let saved = a.get_state();
    let t0 = a.t;
    let go_on = |s: &mut Slave| {
        (0..200)
            .map(|k| {
                assert_eq!(s.step(if k % 4 == 0 { 1.7e-5 } else { 2.1e-6 }), FMI2_OK, "{}", s.last_log());
                outputs(s)
            })
            .collect::<Vec<_>>()
    };
    let reference = go_on(&mut a);
    let mut b = Slave::new(&ema_monitor::MonitorFmu::description().guid);
    assert_eq!(b.set_state(&saved), FMI2_OK, "{}", b.last_log());
    b.t = t0;
    assert_eq!(go_on(&mut b), reference);
}
