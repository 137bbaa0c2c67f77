//! The ideal monitor FMU (modelIdentifier `ema_monitor`): binds `ema_physics::Monitor` to
//! the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! Same inputs, common outputs, closed-loop switch and physical parameters as the EMA, with
//! the same names and value references, so a master can drive both with one signal table;
//! no faults and no phase currents. The monitor's equivalent single-phase current is an
//! extra output, `motor.current`.

pub use fmu_common as common;
pub mod table;

use std::sync::OnceLock;

use common::*;
use ema_physics::{Inputs, Monitor};
use fmi2_cs::{Description, Model, ModelError};
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

/// The binding: what the importer set, and the monitor model once initialized.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct MonitorFmu {
    params: ParamValues,
    closed_loop: bool,
    inputs: Inputs,
    model: Option<Monitor>,
}

fn phys(e: ema_physics::ModelError) -> ModelError {
    ModelError(e.to_string())
}

impl Model for MonitorFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        MonitorFmu { params: ParamValues::reference(), closed_loop: true, inputs: Inputs::default(), model: None }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        let o = self.model.as_ref().map(|m| m.outputs()).unwrap_or_default();
        if let Some(v) = common_output(&o, vr) {
            return Ok(v);
        }
        Ok(match vr {
            VR_COMMAND_POSITION => self.inputs.command_position,
            VR_LOAD_TORQUE => self.inputs.load_torque,
            VR_CURRENT => self.model.as_ref().map(|m| m.current()).unwrap_or(0.0),
            _ => match ParamValues::index(vr) {
                Some(k) => self.params.0[k],
                None => return Err(ModelError(format!("no Real variable with value reference {vr}"))),
            },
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
            _ => match ParamValues::index(vr) {
                Some(k) => self.params.0[k] = v,
                None => return Err(ModelError(format!("value reference {vr} is not settable"))),
            },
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
        let mut m = Monitor::new(params).map_err(phys)?;
        m.set_closed_loop(self.closed_loop);
        m.set_inputs(self.inputs).map_err(phys)?;
        self.model = Some(m);
        Ok(())
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        let m = self.model.as_mut().ok_or_else(|| ModelError("model not initialized".into()))?;
        m.advance_to(t_end);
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
        model_description().check().unwrap();
    }

    #[test]
    fn generated_files_are_fresh() {
        check_generated_files(&model_description(), &documentation_html()).unwrap();
    }
}
