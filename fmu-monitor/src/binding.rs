//! The monitor binding: the one `Model` implementation both FMI layers serve. Compiled
//! into `fmu-monitor` (exported through fmi2-cs) and, by `#[path]`, into `fmu-monitor-fmi3`
//! (exported through fmi3-cs); each crate supplies `crate::GUID` (its description's GUID or
//! instantiation token) and `crate::table`.

use std::sync::OnceLock;

use crate::common::*;
use crate::table::*;
use crate::GUID;
use ema_physics::Monitor;
use fmi_layer_common::{Description, Model, ModelError};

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
        check_finite_outputs(&[
            o.user_position,
            o.user_velocity,
            o.motor_position,
            o.motor_velocity,
            o.motor_torque,
            o.current_reference,
            m.current(),
        ])
    }

    fn internal_step(&self) -> Option<f64> {
        self.base.model().map(Actuator::step_size)
    }
}
