//! The faulty EMA FMU (modelIdentifier `ema`): binds `ema_physics::Ema` and its variable
//! table to the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! This crate owns the EMA's variable table (inputs, outputs, closed-loop switch, the six
//! tunable fault parameters, the physical parameters) and the mapping from value
//! references to the physics. Everything else — checks, state machine, logging, FMU
//! state — is the layer's.

pub use fmu_common as common;
pub mod table;

use std::sync::OnceLock;

use common::*;
use ema_physics::{Ema, Faults, Inputs, Outputs};
use fmi2_cs::{Description, Model, ModelError};
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

/// The binding: what the importer set, and the physics model once initialized.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct EmaFmu {
    params: ParamValues,
    faults: Faults,
    closed_loop: bool,
    inputs: Inputs,
    /// Built at fmi2ExitInitializationMode.
    model: Option<Ema>,
}

fn phys(e: ema_physics::ModelError) -> ModelError {
    ModelError(e.to_string())
}

impl EmaFmu {
    fn outputs(&self) -> (Outputs, [f64; 3]) {
        match &self.model {
            Some(m) => (m.outputs(), m.phase_currents()),
            // Before initialization the model is at rest.
            None => (Outputs::default(), [0.0; 3]),
        }
    }
}

impl Model for EmaFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        EmaFmu {
            params: ParamValues::reference(),
            faults: Faults::nominal(),
            closed_loop: true,
            inputs: Inputs::default(),
            model: None,
        }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        let (o, i) = self.outputs();
        if let Some(v) = common_output(&o, vr) {
            return Ok(v);
        }
        Ok(match vr {
            VR_COMMAND_POSITION => self.inputs.command_position,
            VR_LOAD_TORQUE => self.inputs.load_torque,
            VR_CURRENT_A => i[0],
            VR_CURRENT_B => i[1],
            VR_CURRENT_C => i[2],
            _ => {
                if let Some(f) = fault_of(vr) {
                    self.faults.get(f)
                } else if let Some(k) = ParamValues::index(vr) {
                    self.params.0[k]
                } else {
                    return Err(ModelError(format!("no Real variable with value reference {vr}")));
                }
            }
        })
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        match vr {
            VR_COMMAND_POSITION | VR_LOAD_TORQUE => {
                let mut inputs = self.inputs;
                if vr == VR_COMMAND_POSITION {
                    inputs.command_position = v;
                } else {
                    inputs.load_torque = v;
                }
                if let Some(m) = &mut self.model {
                    m.set_inputs(inputs).map_err(phys)?;
                }
                self.inputs = inputs;
            }
            _ => {
                if let Some(f) = fault_of(vr) {
                    // Faults grow during a run: applied to the live model at once.
                    if let Some(m) = &mut self.model {
                        m.set_fault(f, v).map_err(phys)?;
                    }
                    self.faults.set(f, v).map_err(phys)?;
                } else if let Some(k) = ParamValues::index(vr) {
                    self.params.0[k] = v;
                } else {
                    return Err(ModelError(format!("value reference {vr} is not settable")));
                }
            }
        }
        Ok(())
    }

    fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        match vr {
            VR_CLOSED_LOOP => Ok(self.closed_loop),
            _ => Err(ModelError(format!("no Boolean variable with value reference {vr}"))),
        }
    }

    fn set_boolean(&mut self, vr: u32, v: bool) -> Result<(), ModelError> {
        match vr {
            VR_CLOSED_LOOP => {
                self.closed_loop = v;
                Ok(())
            }
            _ => Err(ModelError(format!("no Boolean variable with value reference {vr}"))),
        }
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        let params = self.params.build().map_err(phys)?;
        let mut m = Ema::new(params).map_err(phys)?;
        m.set_faults(&self.faults).map_err(phys)?;
        m.set_closed_loop(self.closed_loop);
        m.set_inputs(self.inputs).map_err(phys)?;
        self.model = Some(m);
        Ok(())
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        let m = self.model.as_mut().ok_or_else(|| ModelError("model not initialized".into()))?;
        m.advance_to(t_end);
        let o = m.outputs();
        let i = m.phase_currents();
        check_finite_outputs(&[o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference, i[0], i[1], i[2]])
    }
}

fmi2_cs::export_fmi2!(EmaFmu);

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
        assert_eq!(md.variables.iter().filter(|v| v.name.starts_with("fault.")).count(), 6);
    }

    #[test]
    fn generated_files_are_fresh() {
        check_generated_files(&model_description(), &documentation_html()).unwrap();
    }

    #[test]
    fn parameters_apply_in_any_order() {
        let mut p = ParamValues::reference();
        let i = ema_physics::PARAMS.iter().position(|x| x.name == "motor.friction_dynamic").unwrap();
        let j = ema_physics::PARAMS.iter().position(|x| x.name == "motor.friction_static").unwrap();
        // Raise both: dynamic above the old static only works once static is raised too.
        p.0[j] = ema_physics::PARAMS[j].max;
        p.0[i] = ema_physics::PARAMS[j].max * 0.9;
        let built = p.build().unwrap();
        assert_eq!(built.motor_friction_static, ema_physics::PARAMS[j].max);
        p.0[j] = ema_physics::PARAMS[j].min;
        assert!(p.build().is_err());
    }
}
