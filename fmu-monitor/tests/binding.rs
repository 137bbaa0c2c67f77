//! The monitor binding through its exported functions: no faults, and the grid discipline
//! both FMU crates share (`harness::shared`: communication steps of any size, sub-grid steps,
//! states saved between grid points, instances in threads).

use ema_monitor::common::*;
use ema_monitor::fmi2_exports as exports;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::shared::Subject;
use harness::Slave;

fn guid() -> String {
    ema_monitor::MonitorFmu::description().guid.clone()
}

#[test]
fn the_monitor_has_no_fault_parameters() {
    let s = Slave::new(&guid());
    assert_eq!(s.set(VR_FAULT0, 1.0), FMI2_ERROR);
    assert!(s.last_log().contains("unknown value reference"), "{}", s.last_log());
    assert_eq!(unsafe { exports::fmi2SetupExperiment(s.c, 0, 0.0, 0.0, 0, 0.0) }, FMI2_OK);
}

fn subject(guid: &str) -> Subject<'_> {
    Subject {
        guid,
        command_vr: VR_COMMAND_POSITION,
        state_vrs: &[VR_USER_POSITION, VR_USER_VELOCITY, VR_MOTOR_POSITION, VR_MOTOR_VELOCITY],
        command: 0.005,
    }
}

shared_grid_tests!(subject(&guid()));
