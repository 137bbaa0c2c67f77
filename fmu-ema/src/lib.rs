//! The faulty EMA FMU (modelIdentifier `ema`): binds `ema_physics::Ema` and its variable
//! table to the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! This crate owns the EMA's variable table (inputs, outputs, closed-loop switch, the six
//! tunable fault parameters, the physical parameters) and the mapping from value
//! references to the physics. Everything else — checks, state machine, logging, FMU
//! state — is the layer's.

pub mod common;

use std::sync::OnceLock;

use common::*;
use ema_physics::{Ema, Fault, Faults, Inputs, Outputs};
use fmi2_cs::{Description, Model, ModelError};
use model_description::html::DocSection;
use model_description::units::fmi_unit;
use model_description::{ModelDescription, Variability, Variable};

pub const MODEL_IDENTIFIER: &str = "ema";
pub const VR_CURRENT_A: u32 = 16;
pub const VR_CURRENT_B: u32 = 17;
pub const VR_CURRENT_C: u32 = 18;

fn fault_vr(f: Fault) -> u32 {
    VR_FAULT0 + Fault::ALL.iter().position(|&g| g == f).expect("fault in ALL") as u32
}

fn fault_of(vr: u32) -> Option<Fault> {
    vr.checked_sub(VR_FAULT0).and_then(|i| Fault::ALL.get(i as usize).copied())
}

/// The EMA's model description: the single source of the XML, the GUID and the docs.
pub fn model_description() -> ModelDescription {
    let mut vars = inputs();
    vars.extend(common_outputs());
    vars.push(Variable::real_output("motor.current_a", VR_CURRENT_A, Some("A"), "Phase a current I_a"));
    vars.push(Variable::real_output("motor.current_b", VR_CURRENT_B, Some("A"), "Phase b current I_b"));
    vars.push(Variable::real_output("motor.current_c", VR_CURRENT_C, Some("A"), "Phase c current I_c"));
    vars.push(closed_loop());
    for f in Fault::ALL {
        let (lo, hi) = f.range();
        vars.push(Variable::real_parameter(
            f.name(),
            fault_vr(f),
            Variability::Tunable,
            fmi_unit(f.unit()),
            f.description(),
            f.nominal(),
            lo,
            hi,
        ));
    }
    vars.extend(parameters());
    description(
        MODEL_IDENTIFIER,
        "Electromechanical actuator of a primary flight control with progressive faults (dry friction, backlash, \
         coil short per phase, rotor static eccentricity): BLDC motor, control electronics, reducer and surface",
        vars,
    )
}

/// The documentation sections of the EMA beyond the variable tables.
pub fn doc_sections() -> Vec<DocSection> {
    vec![
        DocSection {
            title: "Faults".into(),
            intro: "Tunable parameters: a master may grow them between steps. The start values are the nominal \
                    conditions."
                .into(),
            rows: Fault::ALL
                .iter()
                .map(|f| {
                    let (lo, hi) = f.range();
                    (
                        f.name().to_string(),
                        format!("{} [{}], nominal {}, range [{lo}, {hi}]", f.description(), f.unit(), f.nominal()),
                    )
                })
                .collect(),
        },
        standard_commands_section(),
        usage_section(),
    ]
}

/// The `documentation/index.html` text.
pub fn documentation_html() -> String {
    model_description::html::render(&model_description(), &doc_sections())
}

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
        D.get_or_init(|| Description::new(model_description()))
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
        let all = [o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference, i[0], i[1], i[2]];
        if all.iter().any(|x| !x.is_finite()) {
            return Err(ModelError("the model diverged (non-finite output)".into()));
        }
        Ok(())
    }
}

fmi2_cs::export_fmi2!(EmaFmu);

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn generated(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/generated").join(name)
    }

    #[test]
    fn table_is_consistent() {
        let md = model_description();
        md.check().unwrap();
        assert_eq!(md.variables.iter().filter(|v| v.name.starts_with("fault.")).count(), 6);
    }

    #[test]
    fn generated_model_description_is_fresh() {
        model_description::check_generated(&generated("ema.xml"), &model_description().to_xml()).unwrap();
    }

    #[test]
    fn generated_documentation_is_fresh() {
        model_description::check_generated(&generated("ema.html"), &documentation_html()).unwrap();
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
