//! The do-nothing model bound through `fmu_common::Binding` (see the crate documentation).
//! Compiled into the library (for the tests) and, by `#[path]`, into the example `null_fmu`
//! that exports it, so that the export and the binding are one crate, as in `fmu-ema`.

use std::sync::OnceLock;

use ema_physics::{Inputs, Outputs, Params, UsedBy};
use fmi_layer_common::{Description, Model, ModelError};
use fmu_common::*;
use model_description::ModelDescription;

/// Fixed, so that the benchmark script passes it without reading a generated file.
pub const GUID: &str = "{fmi-bench-null-fmu-1}";
pub const MODEL_IDENTIFIER: &str = "null_fmu";

/// The do-nothing physics: what the binding hands it is kept, nothing is integrated.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Idle {
    params: Params,
    closed_loop: bool,
    inputs: Inputs,
    time: f64,
}

impl Actuator for Idle {
    fn from_params(params: Params) -> Result<Self, ema_physics::ModelError> {
        Ok(Idle { params, closed_loop: true, inputs: Inputs::default(), time: 0.0 })
    }
    fn params(&self) -> &Params {
        &self.params
    }
    fn check_restored(&self) -> Result<(), ema_physics::ModelError> {
        Ok(())
    }
    fn set_closed_loop(&mut self, on: bool) {
        self.closed_loop = on;
    }
    fn closed_loop(&self) -> bool {
        self.closed_loop
    }
    fn inputs(&self) -> Inputs {
        self.inputs
    }
    fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ema_physics::ModelError> {
        self.inputs = inputs;
        Ok(())
    }
    fn advance_to(&mut self, t_end: f64) {
        // An earlier t_end is a no-op (the contract of advance_to); one comparison, where
        // f64::max would also sort out NaN, which the layer never passes.
        if t_end > self.time {
            self.time = t_end;
        }
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step_size(&self) -> f64 {
        self.params.monitor_step
    }
    fn outputs(&self) -> Outputs {
        Outputs::default()
    }
}

/// The monitor's rows without the monitor-only output: the table shape of a real FMU.
pub fn model_description() -> ModelDescription {
    let mut vars = inputs();
    vars.extend(common_outputs());
    vars.push(closed_loop());
    vars.push(builtin_command());
    vars.extend(parameters(UsedBy::monitor));
    description(MODEL_IDENTIFIER, "A model that does nothing: measures the FMI layer's cost per call", vars)
}

/// The binding: `fmu_common::Binding` over the idle physics, as `fmu-monitor` binds the monitor.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct NullFmu {
    base: Binding<Idle>,
}

impl Model for NullFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        NullFmu { base: Binding::default() }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        self.base.get_real(vr).ok_or_else(|| ModelError(format!("no Real variable with value reference {vr}")))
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
        let o = self.base.advance(t_end)?.outputs();
        check_finite_outputs(&[
            o.user_position,
            o.user_velocity,
            o.motor_position,
            o.motor_velocity,
            o.motor_torque,
            o.current_reference,
        ])
    }

    fn internal_step(&self) -> Option<f64> {
        self.base.model().map(Actuator::step_size)
    }
}
