//! Driving one FMI 2.0 Co-Simulation instance with the `fmi` crate, as an integrator's tool
//! would: parameters are set before initialisation, the command is fed through
//! `command.position` at every communication step and the outputs are read back on the same
//! grid. The instance is created with logging off (the debug categories cost 3.6-4x in
//! campaigns); fmi2-cs still delivers its error messages, which a failing call reports.

use std::sync::Arc;

use anyhow::{anyhow, bail, Result};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};

use crate::fmu_log;
use crate::model_description::FmuSpec;
use crate::scenario::Scenario;
use crate::signals::{CLOSED_LOOP, COMMAND, LOAD};
use crate::trace::Trace;

/// One live FMU instance (owned by one worker thread).
pub struct FmuInstance {
    // field order: the instance is dropped before the extracted archive
    inst: Option<InstanceCS>,
    import: Fmi2Import,
    spec: Arc<FmuSpec>,
    used: bool,
}

fn fmi_err(spec: &FmuSpec, what: &str, e: impl std::fmt::Display) -> anyhow::Error {
    let msgs = fmu_log::take();
    if msgs.is_empty() {
        anyhow!("{what} failed on FMU {}: {e} (the FMU logged no message)", spec.path.display())
    } else {
        anyhow!("{what} failed on FMU {}: {e}; the FMU said: {}", spec.path.display(), msgs.join(" | "))
    }
}

impl FmuInstance {
    pub fn new(spec: Arc<FmuSpec>) -> Result<FmuInstance> {
        let import: Fmi2Import =
            fmi::import::from_path(&spec.path).map_err(|e| anyhow!("cannot open FMU {}: {e}", spec.path.display()))?;
        let mut me = FmuInstance { inst: None, import, spec, used: false };
        me.instantiate()?;
        Ok(me)
    }

    fn instantiate(&mut self) -> Result<()> {
        self.inst = None;
        let inst = self
            .import
            // loggingOn = false: the debug categories cost 3.6-4x in campaigns (issue 12), and
            // fmi2-cs delivers logStatusError and logStatusFatal whatever loggingOn says, so a
            // failing call still reports the FMU's message (tests/cli.rs checks it)
            .instantiate_cs(&self.spec.model_identifier, false, false)
            .map_err(|e| fmi_err(&self.spec, "fmi2Instantiate", e))?;
        self.inst = Some(inst);
        self.used = false;
        Ok(())
    }

    pub fn spec(&self) -> &FmuSpec {
        &self.spec
    }

    /// Run one scenario: set `params` (validated against the FMU's ranges) and
    /// `control.closed_loop`, feed the command at every communication step and record
    /// `outputs` on the scenario's grid (the first row is the state after initialisation).
    pub fn simulate(&mut self, sc: &Scenario, params: &[(String, f64)], outputs: &[String]) -> Result<Trace> {
        let spec = self.spec.clone();
        for (name, v) in params {
            spec.check_value(name, *v)?;
        }
        let out_vrs: Vec<u32> = outputs.iter().map(|n| spec.var(n).map(|v| v.vr)).collect::<Result<_>>()?;
        let cmd_vr = spec.var(COMMAND)?.vr;
        let load_vr = spec.vars.get(LOAD).map(|v| v.vr);
        let cl = match spec.vars.get(CLOSED_LOOP) {
            Some(v) => Some(v.vr),
            None if !sc.closed_loop => bail!(
                "scenario `{}` needs the open-loop configuration but {} has no `{CLOSED_LOOP}` parameter",
                sc.name,
                spec.path.display()
            ),
            None => None,
        };
        if self.used {
            let ok = self.inst.as_mut().map(|i| Common::reset(i).is_ok()).unwrap_or(false);
            if !ok {
                self.instantiate()?;
            }
        }
        self.used = true;
        fmu_log::take();
        let inst = self.inst.as_mut().ok_or_else(|| anyhow!("no FMU instance"))?;
        let n = sc.steps();
        let dt = sc.dt;
        let t_end = n as f64 * dt;
        Common::setup_experiment(inst, None, 0.0, Some(t_end + 0.5 * dt))
            .map_err(|e| fmi_err(&spec, "fmi2SetupExperiment", e))?;
        if !params.is_empty() {
            let vrs: Vec<u32> = params.iter().map(|(n, _)| spec.vars[n].vr).collect();
            let vals: Vec<f64> = params.iter().map(|p| p.1).collect();
            Common::set_real(inst, &vrs, &vals).map_err(|e| fmi_err(&spec, "fmi2SetReal (parameters)", e))?;
        }
        if let Some(vr) = cl {
            Common::set_boolean(inst, &[vr], &[sc.closed_loop as i32])
                .map_err(|e| fmi_err(&spec, "fmi2SetBoolean (control.closed_loop)", e))?;
        }
        Common::enter_initialization_mode(inst).map_err(|e| fmi_err(&spec, "fmi2EnterInitializationMode", e))?;
        Common::set_real(inst, &[cmd_vr], &[sc.command.at(0.0)])
            .map_err(|e| fmi_err(&spec, "fmi2SetReal (command)", e))?;
        if let Some(vr) = load_vr {
            Common::set_real(inst, &[vr], &[0.0]).map_err(|e| fmi_err(&spec, "fmi2SetReal (load)", e))?;
        }
        Common::exit_initialization_mode(inst).map_err(|e| fmi_err(&spec, "fmi2ExitInitializationMode", e))?;
        let mut trace = Trace::with_capacity(outputs, n + 1);
        let mut row = vec![0.0; outputs.len()];
        Common::get_real(inst, &out_vrs, &mut row).map_err(|e| fmi_err(&spec, "fmi2GetReal", e))?;
        trace.push(0.0, &row);
        for k in 0..n {
            let t = k as f64 * dt;
            Common::set_real(inst, &[cmd_vr], &[sc.command.at(t)])
                .map_err(|e| fmi_err(&spec, &format!("fmi2SetReal (command) at t = {t}"), e))?;
            inst.do_step(t, dt, true).map_err(|e| fmi_err(&spec, &format!("fmi2DoStep at t = {t:.6} s"), e))?;
            Common::get_real(inst, &out_vrs, &mut row).map_err(|e| fmi_err(&spec, "fmi2GetReal", e))?;
            if let Some(bad) = row.iter().position(|v| !v.is_finite()) {
                bail!("FMU {} returned a non-finite `{}` at t = {:.6} s", spec.path.display(), outputs[bad], t + dt);
            }
            trace.push((k + 1) as f64 * dt, &row);
        }
        let _ = Common::terminate(inst);
        Ok(trace)
    }
}
