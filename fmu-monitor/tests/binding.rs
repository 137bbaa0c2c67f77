//! The monitor binding through its exported functions: no faults, and the grid discipline
//! both FMU crates share (`harness::shared`: communication steps of any size, sub-grid steps,
//! states saved between grid points, instances in threads).

use ema_monitor::common::*;
use ema_monitor::fmi2_exports as exports;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::shared::{self, Subject};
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

#[test]
fn communication_steps_do_not_change_the_trajectory() {
    shared::communication_steps_do_not_change_the_trajectory(&subject(&guid()));
}

#[test]
fn sub_grid_steps_give_the_bits_of_1_ms_steps() {
    shared::sub_grid_steps_give_the_bits_of_1_ms_steps(&subject(&guid()));
}

#[test]
fn a_state_saved_between_grid_points_continues_bit_for_bit() {
    shared::a_state_saved_between_grid_points_continues_bit_for_bit(&subject(&guid()));
}

#[test]
fn instances_in_threads_are_independent() {
    shared::instances_in_threads_are_independent(&subject(&guid()));
}
