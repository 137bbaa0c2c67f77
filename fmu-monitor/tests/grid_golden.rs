//! On-grid trajectories (communication points that are multiples of the 10 us internal
//! step) are bit-identical to those recorded in `tests/grid_golden.txt` before the model
//! learned to end a step between grid points.

use ema_monitor::common::*;
use ema_monitor::fmi2_exports as exports;
use ema_physics::StandardCommand;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::{check_golden, fingerprint, Slave};

fn run(cmd: StandardCommand, h: f64, duration: f64) -> u64 {
    let mut s = Slave::new(&ema_monitor::MonitorFmu::description().guid);
    s.enter_init();
    assert_eq!(s.set_bool(VR_CLOSED_LOOP, cmd.closed_loop()), FMI2_OK);
    s.exit_init();
    let c = cmd.command();
    let n = (duration / h).round() as usize;
    let mut values = Vec::new();
    for k in 0..n {
        assert_eq!(s.set(VR_COMMAND_POSITION, c.value(k as f64 * h)), FMI2_OK);
        assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        for vr in [
            VR_USER_POSITION,
            VR_USER_VELOCITY,
            VR_MOTOR_POSITION,
            VR_MOTOR_VELOCITY,
            VR_MOTOR_TORQUE,
            VR_CURRENT_REFERENCE,
        ] {
            values.push(s.get(vr));
        }
    }
    fingerprint(values)
}

#[test]
fn on_grid_trajectories_are_unchanged() {
    let lines = vec![
        ("sine_h1e-4".to_string(), run(StandardCommand::Sine, 1e-4, 0.05)),
        ("cl_step_h1e-5".to_string(), run(StandardCommand::ClStep, 1e-5, 0.02)),
        ("ol_step_h1e-5".to_string(), run(StandardCommand::OlStep, 1e-5, 0.012)),
        ("ramp_h1e-3".to_string(), run(StandardCommand::Ramp, 1e-3, 0.05)),
    ];
    check_golden("tests/grid_golden.txt", &lines);
}
