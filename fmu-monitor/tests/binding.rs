//! The monitor binding through its exported functions: shared signals, no faults, state
//! restore bit for bit, step-size independence of the trajectory.

use ema_monitor::common::*;
use ema_monitor::fmi2_exports as exports;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::Slave;

fn guid() -> String {
    ema_monitor::MonitorFmu::description().guid.clone()
}

fn states(s: &Slave) -> Vec<u64> {
    [VR_USER_POSITION, VR_USER_VELOCITY, VR_MOTOR_POSITION, VR_MOTOR_VELOCITY]
        .iter()
        .map(|&vr| s.get(vr).to_bits())
        .collect()
}

#[test]
fn trajectory_independent_of_communication_steps_and_state_restore_exact() {
    let run = |steps: &[f64]| {
        let mut s = Slave::new(&guid());
        s.init();
        s.set(VR_COMMAND_POSITION, 0.003);
        for &h in steps {
            assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        }
        states(&s)
    };
    assert_eq!(run(&[0.004]), run(&[1e-4; 40]));

    let mut a = Slave::new(&guid());
    a.init();
    a.set(VR_COMMAND_POSITION, 0.002);
    a.step(0.001);
    let saved = a.get_state();
    let t0 = a.t;
    a.step(0.003);
    let reference = states(&a);
    let mut b = Slave::new(&guid());
    assert_eq!(b.set_state(&saved), FMI2_OK);
    b.t = t0;
    assert_eq!(b.step(0.003), FMI2_OK);
    assert_eq!(states(&b), reference);
}

#[test]
fn the_monitor_has_no_fault_parameters() {
    let s = Slave::new(&guid());
    assert_eq!(s.set(VR_FAULT0, 1.0), FMI2_ERROR);
    assert!(s.last_log().contains("unknown value reference"), "{}", s.last_log());
    assert_eq!(unsafe { exports::fmi2SetupExperiment(s.c, 0, 0.0, 0.0, 0, 0.0) }, FMI2_OK);
}

#[test]
fn steps_shorter_than_the_internal_step_are_accepted() {
    let mut s = Slave::new(&guid());
    s.init();
    s.set(VR_COMMAND_POSITION, 0.003);
    assert_eq!(s.step(1e-4), FMI2_OK);
    for _ in 0..50 {
        assert_eq!(s.step(1e-9), FMI2_OK, "{}", s.last_log());
        for vr in [VR_USER_POSITION, VR_MOTOR_TORQUE, VR_CURRENT_REFERENCE] {
            assert!(s.get(vr).is_finite());
        }
    }
}
