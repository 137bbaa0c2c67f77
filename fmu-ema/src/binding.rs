//! The EMA binding: the one `Model` implementation both FMI layers serve. Compiled
//! into `fmu-ema` (exported through fmi2-cs) and, by `#[path]`, into `fmu-ema-fmi3`
//! (exported through fmi3-cs); each crate supplies `crate::GUID` (its description's GUID or
//! instantiation token) and `crate::table`.

use std::sync::OnceLock;

use crate::common::*;
use crate::table::*;
use crate::GUID;
use ema_physics::{Ema, Faults};
use fmi_layer_common::{Description, Model, ModelError};

/// The binding: the common signals and model, plus the fault levels the importer set.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct EmaFmu {
    base: Binding<Ema>,
    faults: Faults,
}

impl Model for EmaFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        EmaFmu { base: Binding::default(), faults: Faults::nominal() }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        if let Some(v) = self.base.get_real(vr) {
            return Ok(v);
        }
        // Before initialization the model is at rest.
        let currents = self.base.model().map(|m| m.phase_currents()).unwrap_or([0.0; 3]);
        let m = self.base.model();
        let short = |f: fn(&Ema) -> f64| m.map_or(0.0, f);
        let loops = m.map(|m| m.short_currents()).unwrap_or([0.0; 3]);
        Ok(match vr {
            VR_CURRENT_A => currents[0],
            VR_CURRENT_B => currents[1],
            VR_CURRENT_C => currents[2],
            VR_SHORT_CURRENT_A => loops[0],
            VR_SHORT_CURRENT_B => loops[1],
            VR_SHORT_CURRENT_C => loops[2],
            VR_SHORT_TORQUE => short(Ema::short_torque),
            VR_SHORT_HEAT_POWER => short(Ema::short_heat_power),
            VR_SHORT_HEAT_ENERGY => short(Ema::short_heat_energy),
            _ => match (fault_of(vr), fault_rate_of(vr)) {
                (Some(f), _) => self.faults.get(f),
                (_, Some(f)) => self.faults.rate(f),
                _ => return Err(ModelError(format!("no Real variable with value reference {vr}"))),
            },
        })
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        if let Some(r) = self.base.set_real(vr, v) {
            return r;
        }
        // Faults grow during a run: applied to the live model at once (from its next grid
        // point), the level set (or rate) counting from the model's time; the binding keeps
        // the model's fault set, so a saved state holds one copy of it.
        let m = self.base.model_mut();
        match (fault_of(vr), fault_rate_of(vr), m) {
            (Some(f), _, Some(m)) => m.set_fault(f, v).map_err(phys)?,
            (_, Some(f), Some(m)) => m.set_fault_rate(f, v).map_err(phys)?,
            (Some(f), _, None) => return self.faults.set(f, v).map_err(phys),
            (_, Some(f), None) => return self.faults.set_rate(f, v).map_err(phys),
            _ => return Err(ModelError(format!("value reference {vr} is not settable"))),
        }
        if let Some(m) = self.base.model() {
            self.faults = m.faults().clone();
        }
        Ok(())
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
        let faults = &self.faults;
        self.base.initialize(|m| m.set_faults(faults))?;
        if let Some(m) = self.base.model() {
            self.faults = m.faults().clone();
        }
        Ok(())
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        self.base.check_step(t_end)
    }

    fn check_restored(&mut self) -> Result<(), ModelError> {
        self.base.check_restored()?;
        match self.base.model() {
            Some(m) if *m.faults() != self.faults => {
                Err(ModelError("the model's fault levels differ from the fault parameters".into()))
            }
            _ => Ok(()),
        }
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        self.base.hold_builtin_command(t_end)?;
        let m = self.base.advance(t_end)?;
        let o = m.outputs();
        let i = m.phase_currents();
        let l = m.short_currents();
        check_finite_outputs(&[
            o.user_position,
            o.user_velocity,
            o.motor_position,
            o.motor_velocity,
            o.motor_torque,
            o.current_reference,
            i[0],
            i[1],
            i[2],
            l[0],
            l[1],
            l[2],
            m.short_heat_energy(),
        ])
    }

    fn internal_step(&self) -> Option<f64> {
        self.base.model().map(Actuator::step_size)
    }
}
