//! What both FMU crates share: the value references and rows of the signals both models
//! have (inputs, common outputs, the closed-loop switch, the physical parameters), the
//! parameter values held until initialization, the part of the binding that handles those
//! signals ([`Binding`]), and the documentation sections.
//!
//! A crate of its own (not a module of `fmu-ema`) because a dependency on the other cdylib
//! crate would link its exported fmi2 symbols twice.

use ema_physics::{Ema, Inputs, Monitor, Outputs, Params, StandardCommand, PARAMS};
use fmi2_cs::ModelError;
use model_description::html::DocSection;
use model_description::units::fmi_unit;
use model_description::{CoSimulation, DefaultExperiment, ModelDescription, Variability, Variable, LOG_CATEGORIES};

pub const VR_COMMAND_POSITION: u32 = 1;
pub const VR_LOAD_TORQUE: u32 = 2;
pub const VR_USER_POSITION: u32 = 10;
pub const VR_USER_VELOCITY: u32 = 11;
pub const VR_MOTOR_POSITION: u32 = 12;
pub const VR_MOTOR_VELOCITY: u32 = 13;
pub const VR_MOTOR_TORQUE: u32 = 14;
pub const VR_CURRENT_REFERENCE: u32 = 15;
pub const VR_CLOSED_LOOP: u32 = 100;
/// `fault.*` parameters: `VR_FAULT0 + index in Fault::ALL`.
pub const VR_FAULT0: u32 = 200;
/// Physical parameters: `VR_PARAM0 + index in PARAMS`.
pub const VR_PARAM0: u32 = 1000;

/// The two inputs.
pub fn inputs() -> Vec<Variable> {
    vec![
        Variable::real_input("command.position", VR_COMMAND_POSITION, Some("rad"), "Position command theta_c at the user (surface)", 0.0),
        Variable::real_input(
            "load.torque",
            VR_LOAD_TORQUE,
            Some("N.m"),
            "Aerodynamic hinge moment on the surface; positive opposes positive motion",
            0.0,
        ),
    ]
}

/// The outputs both models have, same names and value references.
pub fn common_outputs() -> Vec<Variable> {
    vec![
        Variable::real_output("user.position", VR_USER_POSITION, Some("rad"), "Surface (user) position theta_U"),
        Variable::real_output("user.velocity", VR_USER_VELOCITY, Some("rad/s"), "Surface (user) angular velocity omega_U"),
        Variable::real_output("motor.position", VR_MOTOR_POSITION, Some("rad"), "Motor shaft position theta_M"),
        Variable::real_output("motor.velocity", VR_MOTOR_VELOCITY, Some("rad/s"), "Motor shaft angular velocity omega_M"),
        Variable::real_output(
            "motor.torque",
            VR_MOTOR_TORQUE,
            Some("N.m"),
            "Electromagnetic motor torque T_M after saturation, mean over the last communication step",
        ),
        Variable::real_output(
            "control.current_reference",
            VR_CURRENT_REFERENCE,
            Some("A"),
            "Reference current I_ref of the actuator control electronics, mean over the last communication step",
        ),
    ]
}

/// The value of a common output, or None if `vr` is not one.
pub fn common_output(o: &Outputs, vr: u32) -> Option<f64> {
    Some(match vr {
        VR_USER_POSITION => o.user_position,
        VR_USER_VELOCITY => o.user_velocity,
        VR_MOTOR_POSITION => o.motor_position,
        VR_MOTOR_VELOCITY => o.motor_velocity,
        VR_MOTOR_TORQUE => o.motor_torque,
        VR_CURRENT_REFERENCE => o.current_reference,
        _ => return None,
    })
}

pub fn closed_loop() -> Variable {
    Variable::boolean_parameter(
        "control.closed_loop",
        VR_CLOSED_LOOP,
        Variability::Fixed,
        "Position loop closed (true) or the open-loop configuration with the position feedback removed (false)",
        true,
    )
}

/// Every row of `PARAMS` as a fixed parameter.
pub fn parameters() -> Vec<Variable> {
    PARAMS
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Variable::real_parameter(
                p.name,
                VR_PARAM0 + i as u32,
                Variability::Fixed,
                fmi_unit(p.unit),
                p.description,
                p.reference,
                p.min,
                p.max,
            )
        })
        .collect()
}

/// The description skeleton both FMUs share; the caller supplies its variables.
pub fn description(model_identifier: &str, description: &str, variables: Vec<Variable>) -> ModelDescription {
    ModelDescription {
        model_name: model_identifier.into(),
        description: description.into(),
        author: "EMA prognostics project".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        license: "MIT OR Apache-2.0".into(),
        generation_tool: "fmi2-cs (Rust)".into(),
        co_simulation: CoSimulation::fmi2_cs(model_identifier),
        log_categories: LOG_CATEGORIES.to_vec(),
        // The longest standard command (slow ramp) runs 0.5 s; 0.1 ms sampling resolves the
        // ~2 kHz commutation line.
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 0.5, tolerance: None, step_size: 1e-4 },
        variables,
    }
}

/// Parameter values as set by the importer, kept apart from the physics `Params` until
/// initialization: the physics checks relations between parameters (e.g. static friction
/// not below dynamic), and an importer sets parameters in any order.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamValues(pub Vec<f64>);

impl ParamValues {
    pub fn reference() -> Self {
        ParamValues(PARAMS.iter().map(|p| p.reference).collect())
    }

    /// Index into `PARAMS` of a parameter value reference.
    pub fn index(vr: u32) -> Option<usize> {
        vr.checked_sub(VR_PARAM0).map(|i| i as usize).filter(|&i| i < PARAMS.len())
    }

    /// Builds the physics parameters. Values are applied in passes until none is left, so
    /// the order in which the importer set them does not matter; a value that still cannot
    /// be applied is reported with the physics' message (name, value, range).
    pub fn build(&self) -> Result<Params, ema_physics::ModelError> {
        let mut params = Params::reference();
        let mut pending: Vec<usize> = (0..PARAMS.len()).filter(|&i| params.get(PARAMS[i].name) != Some(self.0[i])).collect();
        while !pending.is_empty() {
            let mut left = Vec::new();
            let mut first_err = None;
            for &i in &pending {
                if let Err(e) = params.set(PARAMS[i].name, self.0[i]) {
                    first_err.get_or_insert(e);
                    left.push(i);
                }
            }
            if left.len() == pending.len() {
                return Err(first_err.expect("a pass without progress has an error"));
            }
            pending = left;
        }
        params.validate()?;
        Ok(params)
    }
}

/// The documentation sections beyond the variable tables: the standard commands.
pub fn standard_commands_section() -> DocSection {
    DocSection {
        title: "Standard commands".into(),
        intro: "The commands of the paper's studies, applied to the input command.position from t = 10 ms. \
                Suggested communication step: 0.1 ms or less."
            .into(),
        rows: StandardCommand::ALL
            .iter()
            .map(|c| {
                let what = match c.command() {
                    ema_physics::Command::Constant { value } => format!("constant {value} rad"),
                    ema_physics::Command::Step { amplitude, start } => format!("step of {amplitude} rad at {start} s"),
                    ema_physics::Command::Ramp { slope, start } => format!("ramp of {slope} rad/s from {start} s"),
                    ema_physics::Command::Sine { amplitude, frequency, start } => {
                        format!("sine {amplitude} rad, {frequency} Hz from {start} s")
                    }
                };
                let lp = if c.closed_loop() { "closed loop" } else { "open loop (control.closed_loop = false)" };
                (c.name().to_string(), format!("{what}, {lp}, duration {} s", c.duration()))
            })
            .collect(),
    }
}

/// The documentation section on calling conventions.
pub fn usage_section() -> DocSection {
    DocSection {
        title: "Use".into(),
        intro: "Fixed parameters are set before fmi2ExitInitializationMode; tunable parameters and inputs also between \
                steps. A NaN or a value outside [min, max] is refused with fmi2Error and a log message naming the \
                variable, and is not applied. The FMU state can be saved, restored and serialised; restoring and \
                stepping on reproduces a run bit for bit."
            .into(),
        rows: vec![
            ("log categories".into(), LOG_CATEGORIES.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")),
            ("platform".into(), "binaries/linux64".into()),
        ],
    }
}

/// Refuses a step whose outputs are not finite, so a diverged model reports fmi2Error
/// instead of handing NaN to the master.
pub fn check_finite_outputs(values: &[f64]) -> Result<(), ModelError> {
    if values.iter().any(|x| !x.is_finite()) {
        return Err(ModelError("the model diverged (non-finite output)".into()));
    }
    Ok(())
}

/// Checks that the committed `modelDescription/generated/<modelIdentifier>.xml` and `.html`
/// are what the variable table generates now (`UPDATE_GENERATED=1` rewrites them).
pub fn check_generated_files(md: &ModelDescription, documentation_html: &str) -> Result<(), String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/generated");
    let id = &md.co_simulation.model_identifier;
    model_description::check_generated(&dir.join(format!("{id}.xml")), &md.to_xml())?;
    model_description::check_generated(&dir.join(format!("{id}.html")), documentation_html)
}

/// A physics error as the layer's error; its text already names the parameter, value and range.
pub fn phys(e: ema_physics::ModelError) -> ModelError {
    ModelError(e.to_string())
}

/// What the binding needs of a physics model; both `Ema` and `Monitor` offer it.
pub trait Actuator: Clone + serde::Serialize + serde::de::DeserializeOwned {
    fn from_params(params: Params) -> Result<Self, ema_physics::ModelError>;
    fn set_closed_loop(&mut self, on: bool);
    fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ema_physics::ModelError>;
    fn advance_to(&mut self, t_end: f64);
    fn outputs(&self) -> Outputs;
}

macro_rules! actuator {
    ($t:ty) => {
        impl Actuator for $t {
            fn from_params(params: Params) -> Result<Self, ema_physics::ModelError> {
                <$t>::new(params)
            }
            fn set_closed_loop(&mut self, on: bool) {
                <$t>::set_closed_loop(self, on)
            }
            fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ema_physics::ModelError> {
                <$t>::set_inputs(self, inputs)
            }
            fn advance_to(&mut self, t_end: f64) {
                <$t>::advance_to(self, t_end)
            }
            fn outputs(&self) -> Outputs {
                <$t>::outputs(self)
            }
        }
    };
}
actuator!(Ema);
actuator!(Monitor);

/// The signals both FMUs have: what the importer set (physical parameters, closed-loop
/// switch, inputs) and the physics model, built at fmi2ExitInitializationMode. Each FMU
/// crate wraps it with what only its model has.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Binding<M> {
    params: ParamValues,
    closed_loop: bool,
    inputs: Inputs,
    model: Option<M>,
}

impl<M: Actuator> Default for Binding<M> {
    fn default() -> Self {
        Binding { params: ParamValues::reference(), closed_loop: true, inputs: Inputs::default(), model: None }
    }
}

impl<M: Actuator> Binding<M> {
    /// The model once initialized.
    pub fn model(&self) -> Option<&M> {
        self.model.as_ref()
    }

    pub fn model_mut(&mut self) -> Option<&mut M> {
        self.model.as_mut()
    }

    /// A common Real variable (output, input or physical parameter), or None if `vr` is
    /// not one. Before initialization the model is at rest.
    pub fn get_real(&self, vr: u32) -> Option<f64> {
        let o = self.model.as_ref().map(|m| m.outputs()).unwrap_or_default();
        if let Some(v) = common_output(&o, vr) {
            return Some(v);
        }
        match vr {
            VR_COMMAND_POSITION => Some(self.inputs.command_position),
            VR_LOAD_TORQUE => Some(self.inputs.load_torque),
            _ => ParamValues::index(vr).map(|k| self.params.0[k]),
        }
    }

    /// Sets a common Real variable, or returns None if `vr` is not one. An input refused by
    /// the model is not kept.
    pub fn set_real(&mut self, vr: u32, v: f64) -> Option<Result<(), ModelError>> {
        let mut inputs = self.inputs;
        match vr {
            VR_COMMAND_POSITION => inputs.command_position = v,
            VR_LOAD_TORQUE => inputs.load_torque = v,
            _ => {
                let k = ParamValues::index(vr)?;
                self.params.0[k] = v;
                return Some(Ok(()));
            }
        }
        if let Some(m) = &mut self.model {
            if let Err(e) = m.set_inputs(inputs) {
                return Some(Err(phys(e)));
            }
        }
        self.inputs = inputs;
        Some(Ok(()))
    }

    pub fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        match vr {
            VR_CLOSED_LOOP => Ok(self.closed_loop),
            _ => Err(ModelError(format!("no Boolean variable with value reference {vr}"))),
        }
    }

    pub fn set_boolean(&mut self, vr: u32, v: bool) -> Result<(), ModelError> {
        match vr {
            VR_CLOSED_LOOP => {
                self.closed_loop = v;
                Ok(())
            }
            _ => Err(ModelError(format!("no Boolean variable with value reference {vr}"))),
        }
    }

    /// Builds the model from the parameters, lets the FMU crate apply what only its model
    /// has (`configure`), then the closed-loop switch and the inputs. On error nothing is
    /// kept, so the importer can correct a parameter and try again.
    pub fn initialize(&mut self, configure: impl FnOnce(&mut M) -> Result<(), ema_physics::ModelError>) -> Result<(), ModelError> {
        let params = self.params.build().map_err(phys)?;
        let mut m = M::from_params(params).map_err(phys)?;
        configure(&mut m).map_err(phys)?;
        m.set_closed_loop(self.closed_loop);
        m.set_inputs(self.inputs).map_err(phys)?;
        self.model = Some(m);
        Ok(())
    }

    /// Advances the model to `t_end` and hands it back for the FMU crate's output check.
    pub fn advance(&mut self, t_end: f64) -> Result<&M, ModelError> {
        let m = self.model.as_mut().ok_or_else(|| ModelError("model not initialized".into()))?;
        m.advance_to(t_end);
        Ok(m)
    }
}

/// For an FMU crate's build script: writes the GUID of `md` to `$OUT_DIR/guid.txt`, which
/// the crate includes as its `GUID` constant, so the binary carries the table's GUID.
pub fn write_guid_for_build(md: &ModelDescription) {
    for f in ["build.rs", "src/table.rs"] {
        println!("cargo:rerun-if-changed={f}");
    }
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("guid.txt"), md.guid()).expect("writing guid.txt");
}
