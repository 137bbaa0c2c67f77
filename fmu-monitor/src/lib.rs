//! The ideal monitor FMU (modelIdentifier `ema_monitor`): binds `ema_physics::Monitor` to
//! the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! Same inputs, common outputs, closed-loop switch and physical parameters as the EMA, with
//! the same names and value references (`fmu_common::Binding`), so a master can drive both
//! with one signal table; no faults and no phase currents. The monitor's equivalent
//! single-phase current is an extra output, `motor.current`.

pub use fmu_common as common;
pub mod table;

use std::sync::OnceLock;

use common::*;
use ema_physics::Monitor;
use fmi2_cs::{Description, Model, ModelError};
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

/// The binding: the monitor has only the common signals, plus its single-phase current.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct MonitorFmu {
    base: Binding<Monitor>,
}

impl Model for MonitorFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        MonitorFmu { base: Binding::default() }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        match (self.base.get_real(vr), vr) {
            (Some(v), _) => Ok(v),
            (None, VR_CURRENT) => Ok(self.base.model().map(|m| m.current()).unwrap_or(0.0)),
            _ => Err(ModelError(format!("no Real variable with value reference {vr}"))),
        }
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        self.base.set_real(vr, v).unwrap_or_else(|| Err(ModelError(format!("value reference {vr} is not settable"))))
    }

    fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        self.base.get_boolean(vr)
    }

    fn set_boolean(&mut self, vr: u32, v: bool) -> Result<(), ModelError> {
        self.base.set_boolean(vr, v)
    }

    fn get_integer(&self, vr: u32) -> Result<i32, ModelError> {
        self.base.get_integer(vr)
    }

    fn set_integer(&mut self, vr: u32, v: i32) -> Result<(), ModelError> {
        self.base.set_integer(vr, v)
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        self.base.initialize(|_| Ok(()))
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        self.base.check_step(t_end)
    }

    fn check_restored(&mut self) -> Result<(), ModelError> {
        self.base.check_restored()
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        self.base.hold_builtin_command(t_end)?;
        let m = self.base.advance(t_end)?;
        let o = m.outputs();
        check_finite_outputs(&[o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference, m.current()])
    }
}

fmi2_cs::export_fmi2!(MonitorFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiled_guid_is_the_tables() {
        assert_eq!(GUID, model_description().guid());
    }

    #[test]
    fn table_is_consistent() {
        let md = model_description();
        md.check().unwrap();
        let solver: Vec<&str> = md.variables.iter().filter(|v| v.name.starts_with("solver.")).map(|v| v.name.as_str()).collect();
        assert_eq!(solver, ["solver.monitor_step"]);
        let outputs = md.variables.iter().filter(|v| v.causality == model_description::Causality::Output);
        assert!(outputs.clone().count() == 7 && outputs.clone().all(|v| v.dependencies == model_description::Dependencies::none()));
    }

    #[test]
    fn generated_files_are_fresh() {
        check_generated_files(&model_description(), &documentation_html()).unwrap();
    }
}
