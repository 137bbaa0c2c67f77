//! Driving one FMI 2.0 or FMI 3.0 Co-Simulation instance with the `fmi` crate, as an
//! integrator's tool would: parameters are set before initialisation, the command is fed
//! through `command.position` at every communication step and the outputs are read back on the
//! same grid. The instance is created with logging off (the debug categories cost 3.6-4x in
//! campaigns); the layers still deliver their error messages, which a failing call reports.
//!
//! The two FMI versions differ here only in the calls' names and signatures, so the run itself
//! is written once, over `Cs`, the few Co-Simulation calls a run needs; `Fmi2Cs` and
//! `Fmi3Cs` map them onto the versions' APIs.

use std::sync::Arc;

use anyhow::{anyhow, bail, Result};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS as Instance2};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::instance::InstanceCS as Instance3;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};

use crate::fmu_log;
use crate::model_description::{FmiVersion, FmuSpec, VarType};
use crate::scenario::Scenario;
use crate::signals::{CLOSED_LOOP, COMMAND, LOAD};
use crate::trace::Trace;

/// The Co-Simulation calls a run makes, in terms both FMI versions have. Each error is the
/// `fmi` crate's, as text; the caller adds the function name and the FMU's messages.
trait Cs {
    /// A new instance in place of the current one (dropped first, so one lives at a time).
    fn instantiate(&mut self, model_identifier: &str) -> Result<(), String>;
    /// fmi2Reset / fmi3Reset; false if the FMU refused (the caller instantiates again).
    fn reset(&mut self) -> bool;
    /// fmi2SetupExperiment + fmi2EnterInitializationMode / fmi3EnterInitializationMode.
    fn enter_initialization(&mut self, stop_time: f64) -> Result<(), String>;
    fn exit_initialization(&mut self) -> Result<(), String>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String>;
    fn do_step(&mut self, t: f64, dt: f64) -> Result<(), String>;
    fn terminate(&mut self);
}

struct Fmi2Cs {
    // field order: the instance is dropped before the extracted archive
    inst: Option<Instance2>,
    import: Fmi2Import,
}

struct Fmi3Cs {
    inst: Option<Instance3>,
    import: Fmi3Import,
}

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl Fmi2Cs {
    fn inst(&mut self) -> Result<&mut Instance2, String> {
        self.inst.as_mut().ok_or_else(|| "no FMU instance".to_string())
    }
}

impl Fmi3Cs {
    fn inst(&mut self) -> Result<&mut Instance3, String> {
        self.inst.as_mut().ok_or_else(|| "no FMU instance".to_string())
    }
}

impl Cs for Fmi2Cs {
    fn instantiate(&mut self, model_identifier: &str) -> Result<(), String> {
        self.inst = None;
        self.inst = Some(self.import.instantiate_cs(model_identifier, false, false).map_err(text)?);
        Ok(())
    }
    fn reset(&mut self) -> bool {
        self.inst().map(|i| i.reset().is_ok()).unwrap_or(false)
    }
    fn enter_initialization(&mut self, stop_time: f64) -> Result<(), String> {
        let i = self.inst()?;
        i.setup_experiment(None, 0.0, Some(stop_time)).map_err(text)?;
        i.enter_initialization_mode().map(drop).map_err(text)
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        self.inst()?.exit_initialization_mode().map(drop).map_err(text)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.inst()?.set_real(vrs, values).map(drop).map_err(text)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        self.inst()?.set_boolean(&[vr], &[value as i32]).map(drop).map_err(text)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        self.inst()?.set_integer(vrs, values).map(drop).map_err(text)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        self.inst()?.get_real(vrs, values).map(drop).map_err(text)
    }
    fn do_step(&mut self, t: f64, dt: f64) -> Result<(), String> {
        self.inst()?.do_step(t, dt, true).map(drop).map_err(text)
    }
    fn terminate(&mut self) {
        if let Ok(i) = self.inst() {
            let _ = i.terminate();
        }
    }
}

impl Cs for Fmi3Cs {
    fn instantiate(&mut self, model_identifier: &str) -> Result<(), String> {
        self.inst = None;
        // no event mode, no early return, no intermediate variables: a plain stepping run
        let inst = self.import.instantiate_cs(model_identifier, false, false, false, false, &[]).map_err(text)?;
        self.inst = Some(inst);
        Ok(())
    }
    fn reset(&mut self) -> bool {
        self.inst().map(|i| i.reset().is_ok()).unwrap_or(false)
    }
    fn enter_initialization(&mut self, stop_time: f64) -> Result<(), String> {
        self.inst()?.enter_initialization_mode(None, 0.0, Some(stop_time)).map(drop).map_err(text)
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        self.inst()?.exit_initialization_mode().map(drop).map_err(text)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.inst()?.set_float64(vrs, values).map(drop).map_err(text)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        self.inst()?.set_boolean(&[vr], &[value]).map(drop).map_err(text)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        self.inst()?.set_int32(vrs, values).map(drop).map_err(text)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        self.inst()?.get_float64(vrs, values).map(drop).map_err(text)
    }
    fn do_step(&mut self, t: f64, dt: f64) -> Result<(), String> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
        self.inst()?.do_step(t, dt, true, &mut event, &mut terminate, &mut early, &mut last).map(drop).map_err(text)?;
        // the FMUs declare no events and no early return: either flag means a broken FMU
        if terminate || early {
            return Err(format!("the FMU asked to terminate ({terminate}) or returned early ({early}) at t = {last}"));
        }
        Ok(())
    }
    fn terminate(&mut self) {
        if let Ok(i) = self.inst() {
            let _ = i.terminate();
        }
    }
}

/// One live FMU instance (owned by one worker thread).
pub struct FmuInstance {
    cs: Box<dyn Cs>,
    spec: Arc<FmuSpec>,
    used: bool,
}

/// The names of the calls in the FMU's own version, for messages ("fmi2SetReal", "fmi3SetFloat64").
struct CallNames {
    set_real: &'static str,
    get_real: &'static str,
    set_boolean: &'static str,
    set_integer: &'static str,
    instantiate: &'static str,
}

fn call_names(v: FmiVersion) -> CallNames {
    match v {
        FmiVersion::V2 => CallNames {
            set_real: "fmi2SetReal",
            get_real: "fmi2GetReal",
            set_boolean: "fmi2SetBoolean",
            set_integer: "fmi2SetInteger",
            instantiate: "fmi2Instantiate",
        },
        FmiVersion::V3 => CallNames {
            set_real: "fmi3SetFloat64",
            get_real: "fmi3GetFloat64",
            set_boolean: "fmi3SetBoolean",
            set_integer: "fmi3SetInt32",
            instantiate: "fmi3InstantiateCoSimulation",
        },
    }
}

fn fmi_err(spec: &FmuSpec, what: &str, e: impl std::fmt::Display) -> anyhow::Error {
    let msgs = fmu_log::take();
    if msgs.is_empty() {
        anyhow!("{what} failed on FMU {}: {e} (the FMU logged no message)", spec.path.display())
    } else {
        anyhow!("{what} failed on FMU {}: {e}; the FMU said: {}", spec.path.display(), msgs.join(" | "))
    }
}

/// Unpacks an FMI 3 archive for the `fmi` crate and hands the crate a reduced description.
/// fmi-schema 0.8.0 parses FMI 3 descriptions strictly against an incomplete schema: it
/// rejects attributes the FMI 3.0 standard defines and these FMUs use (`unit`, `nominal` on
/// `Float64`; `BaseUnit`'s `A` and `K`, which it spells `a` and `k`), so a valid description
/// fails with "unknown field". What the crate needs to load the library and instantiate is the
/// model identifier and the instantiation token; this tool reads everything else from the
/// original description (model_description.rs), so nothing it reports depends on the reduction.
fn import_fmi3(path: &std::path::Path) -> Result<Fmi3Import> {
    use fmi::traits::FmiImport as _;
    let dir = tempfile::Builder::new().prefix("ema-phm-fmi3-").tempdir()?;
    let file = std::fs::File::open(path)?;
    zip::ZipArchive::new(file)?.extract(dir.path())?;
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))?;
    Ok(Fmi3Import::new(dir, &description_for_fmi_crate(&xml)?)?)
}

/// The reduced FMI 3 description of [`import_fmi3`]: root, `CoSimulation` with the model
/// identifier, no variables.
fn description_for_fmi_crate(xml: &str) -> Result<String> {
    let doc = roxmltree::Document::parse(xml)?;
    let root = doc.root_element();
    let attr = |n: roxmltree::Node, a: &str| {
        n.attribute(a).map(xml_escape).ok_or_else(|| anyhow!("modelDescription.xml has no `{a}`"))
    };
    let cs = root.children().find(|n| n.has_tag_name("CoSimulation")).ok_or_else(|| anyhow!("no CoSimulation"))?;
    Ok(format!(
        concat!(
            r#"<?xml version="1.0" encoding="UTF-8"?>"#,
            r#"<fmiModelDescription fmiVersion="{}" modelName="{}" instantiationToken="{}">"#,
            r#"<CoSimulation modelIdentifier="{}"/><ModelVariables/><ModelStructure/></fmiModelDescription>"#,
        ),
        attr(root, "fmiVersion")?,
        attr(root, "modelName")?,
        attr(root, "instantiationToken")?,
        attr(cs, "modelIdentifier")?,
    ))
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;")
}

impl FmuInstance {
    /// Unpack the FMU and instantiate it, in the FMI version its description declares.
    pub fn new(spec: Arc<FmuSpec>) -> Result<FmuInstance> {
        let cs: Box<dyn Cs> = match spec.fmi_version {
            FmiVersion::V2 => {
                let import: Fmi2Import = fmi::import::from_path(&spec.path)
                    .map_err(|e| anyhow!("cannot open FMU {}: {e}", spec.path.display()))?;
                Box::new(Fmi2Cs { inst: None, import })
            }
            FmiVersion::V3 => {
                let import =
                    import_fmi3(&spec.path).map_err(|e| anyhow!("cannot open FMU {}: {e:#}", spec.path.display()))?;
                Box::new(Fmi3Cs { inst: None, import })
            }
        };
        let mut me = FmuInstance { cs, spec, used: false };
        me.instantiate()?;
        Ok(me)
    }

    fn instantiate(&mut self) -> Result<()> {
        // loggingOn = false: the debug categories cost 3.6-4x in campaigns (issue 12), and the
        // layers deliver error and fatal messages whatever loggingOn says, so a failing call
        // still reports the FMU's message (tests/cli.rs checks it)
        let spec = &self.spec;
        self.cs
            .instantiate(&spec.model_identifier)
            .map_err(|e| fmi_err(spec, call_names(spec.fmi_version).instantiate, e))?;
        self.used = false;
        Ok(())
    }

    pub fn spec(&self) -> &FmuSpec {
        &self.spec
    }

    /// Run one scenario: set `params` (Real or Integer, validated against the FMU's ranges) and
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
        if self.used && !self.cs.reset() {
            self.instantiate()?;
        }
        self.used = true;
        fmu_log::take();
        let (cs, names, fmi) = (&mut self.cs, call_names(spec.fmi_version), spec.fmi_version.prefix());
        let n = sc.steps();
        let dt = sc.dt;
        let t_end = n as f64 * dt;
        cs.enter_initialization(t_end + 0.5 * dt)
            .map_err(|e| fmi_err(&spec, &format!("{fmi}EnterInitializationMode"), e))?;
        let (ints, reals): (Vec<_>, Vec<_>) = params.iter().partition(|(n, _)| spec.vars[n].kind == VarType::Integer);
        if !reals.is_empty() {
            let vrs: Vec<u32> = reals.iter().map(|(n, _)| spec.vars[n].vr).collect();
            let vals: Vec<f64> = reals.iter().map(|p| p.1).collect();
            cs.set_real(&vrs, &vals).map_err(|e| fmi_err(&spec, &format!("{} (parameters)", names.set_real), e))?;
        }
        if !ints.is_empty() {
            // whole numbers within i32: check_value made sure
            let vrs: Vec<u32> = ints.iter().map(|(n, _)| spec.vars[n].vr).collect();
            let vals: Vec<i32> = ints.iter().map(|p| p.1 as i32).collect();
            cs.set_integer(&vrs, &vals)
                .map_err(|e| fmi_err(&spec, &format!("{} (parameters)", names.set_integer), e))?;
        }
        if let Some(vr) = cl {
            cs.set_boolean(vr, sc.closed_loop)
                .map_err(|e| fmi_err(&spec, &format!("{} (control.closed_loop)", names.set_boolean), e))?;
        }
        cs.set_real(&[cmd_vr], &[sc.command.at(0.0)])
            .map_err(|e| fmi_err(&spec, &format!("{} (command)", names.set_real), e))?;
        if let Some(vr) = load_vr {
            cs.set_real(&[vr], &[0.0]).map_err(|e| fmi_err(&spec, &format!("{} (load)", names.set_real), e))?;
        }
        cs.exit_initialization().map_err(|e| fmi_err(&spec, &format!("{fmi}ExitInitializationMode"), e))?;
        let mut trace = Trace::with_capacity(outputs, n + 1);
        let mut row = vec![0.0; outputs.len()];
        cs.get_real(&out_vrs, &mut row).map_err(|e| fmi_err(&spec, names.get_real, e))?;
        trace.push(0.0, &row);
        for k in 0..n {
            let t = k as f64 * dt;
            cs.set_real(&[cmd_vr], &[sc.command.at(t)])
                .map_err(|e| fmi_err(&spec, &format!("{} (command) at t = {t}", names.set_real), e))?;
            cs.do_step(t, dt).map_err(|e| fmi_err(&spec, &format!("{fmi}DoStep at t = {t:.6} s"), e))?;
            cs.get_real(&out_vrs, &mut row).map_err(|e| fmi_err(&spec, names.get_real, e))?;
            if let Some(bad) = row.iter().position(|v| !v.is_finite()) {
                bail!("FMU {} returned a non-finite `{}` at t = {:.6} s", spec.path.display(), outputs[bad], t + dt);
            }
            trace.push((k + 1) as f64 * dt, &row);
        }
        cs.terminate();
        Ok(trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fmi_crate_gets_identifier_and_token() {
        let xml = concat!(
            r#"<?xml version="1.0"?>"#,
            r#"<fmiModelDescription fmiVersion="3.0" modelName="e&amp;m" instantiationToken="{1-2}">"#,
            r#"<UnitDefinitions><Unit name="A"><BaseUnit A="1"/></Unit></UnitDefinitions>"#,
            r#"<CoSimulation modelIdentifier="ema_fmi3" hasEventMode="false"/>"#,
            r#"<ModelVariables><Float64 name="x" valueReference="1" unit="A"/></ModelVariables></fmiModelDescription>"#,
        );
        let d = description_for_fmi_crate(xml).unwrap();
        assert!(
            d.contains(r#"modelName="e&amp;m" instantiationToken="{1-2}"><CoSimulation modelIdentifier="ema_fmi3"/>"#),
            "{d}"
        );
        assert!(!d.contains("BaseUnit") && !d.contains("Float64"), "{d}");
        let e = description_for_fmi_crate(&xml.replace(r#" instantiationToken="{1-2}""#, "")).unwrap_err();
        assert!(e.to_string().contains("no `instantiationToken`"), "{e}");
    }
}
