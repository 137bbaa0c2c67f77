//! On-grid trajectories (communication points that are multiples of the 2 us internal
//! step) are bit-identical to those recorded in `tests/grid_golden.txt`: first recorded before
//! the model learned to end a step between grid points, re-recorded (`RECORD_GOLDEN=1`) at
//! each deliberate model change since (the backlash as a play operator).

use ema::common::*;
use ema::fmi2_exports as exports;
use ema::VR_CURRENT_A;
use ema_physics::StandardCommand;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

mod harness;
use harness::{check_golden, fingerprint, Slave};

fn run(cmd: StandardCommand, friction: f64, h: f64, duration: f64, rates_set_to_zero: bool) -> u64 {
    let mut s = Slave::new(&ema::EmaFmu::description().guid);
    s.enter_init();
    assert_eq!(s.set_bool(VR_CLOSED_LOOP, cmd.closed_loop()), FMI2_OK);
    assert_eq!(s.set(VR_FAULT0, friction), FMI2_OK);
    if rates_set_to_zero {
        for f in ema_physics::Fault::ALL {
            assert_eq!(s.set(ema::fault_rate_vr(f), 0.0), FMI2_OK);
        }
    }
    s.exit_init();
    let c = cmd.command();
    let n = (duration / h).round() as usize;
    let mut values = Vec::new();
    for k in 0..n {
        if rates_set_to_zero && k == n / 2 {
            // Again during the run (setting a rate re-anchors its fault's level at the
            // model's time).
            for f in ema_physics::Fault::ALL {
                assert_eq!(s.set(ema::fault_rate_vr(f), 0.0), FMI2_OK);
            }
        }
        assert_eq!(s.set(VR_COMMAND_POSITION, c.value(k as f64 * h)), FMI2_OK);
        assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        for vr in [
            VR_USER_POSITION,
            VR_USER_VELOCITY,
            VR_MOTOR_POSITION,
            VR_MOTOR_VELOCITY,
            VR_MOTOR_TORQUE,
            VR_CURRENT_REFERENCE,
            VR_CURRENT_A,
        ] {
            values.push(s.get(vr));
        }
    }
    fingerprint(values)
}

fn lines(rates_set_to_zero: bool) -> Vec<(String, u64)> {
    let z = rates_set_to_zero;
    vec![
        ("sine_friction4_h1e-4".to_string(), run(StandardCommand::Sine, 4.0, 1e-4, 0.05, z)),
        ("cl_step_h1e-5".to_string(), run(StandardCommand::ClStep, 1.0, 1e-5, 0.02, z)),
        ("ol_step_h2e-6".to_string(), run(StandardCommand::OlStep, 1.0, 2e-6, 0.012, z)),
        ("ramp_h1e-3".to_string(), run(StandardCommand::Ramp, 2.0, 1e-3, 0.05, z)),
    ]
}

#[test]
fn on_grid_trajectories_are_unchanged() {
    check_golden("tests/grid_golden.txt", &lines(false));
}

#[test]
fn fault_rates_set_to_zero_change_no_bit() {
    // The golden file was recorded before the fault rates existed.
    check_golden("tests/grid_golden.txt", &lines(true));
}
