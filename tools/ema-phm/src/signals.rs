//! The variable names shared by the EMA and monitor FMUs (docs/architecture.md) and their
//! short labels for tables and figures: the only place the tool spells an FMU variable.

pub const TIME: &str = "time";
pub const COMMAND: &str = "command.position";
pub const LOAD: &str = "load.torque";
pub const CLOSED_LOOP: &str = "control.closed_loop";
pub const USER_POSITION: &str = "user.position";
pub const USER_VELOCITY: &str = "user.velocity";
pub const MOTOR_POSITION: &str = "motor.position";
pub const MOTOR_VELOCITY: &str = "motor.velocity";
pub const MOTOR_TORQUE: &str = "motor.torque";
pub const CURRENT_REFERENCE: &str = "control.current_reference";
pub const CURRENTS: [&str; 3] = ["motor.current_a", "motor.current_b", "motor.current_c"];

/// The outputs both FMUs have, in the order used in tables.
pub const COMMON_OUTPUTS: [&str; 6] =
    [USER_POSITION, USER_VELOCITY, MOTOR_POSITION, MOTOR_VELOCITY, MOTOR_TORQUE, CURRENT_REFERENCE];

/// Short label of a signal for tables and figures.
pub fn short_label(name: &str) -> &str {
    match name {
        USER_POSITION => "user position",
        USER_VELOCITY => "user velocity",
        MOTOR_POSITION => "motor position",
        MOTOR_VELOCITY => "motor velocity",
        MOTOR_TORQUE => "motor torque",
        CURRENT_REFERENCE => "reference current",
        other => other,
    }
}
