//! What both FMU crates share: the value references and rows of the signals both models
//! have (inputs, common outputs, the closed-loop switch, the built-in test command, the
//! physical parameters), the description's header (copyright, generation tool), the
//! parameter values held until initialization, the part of the binding that handles those
//! signals ([`Binding`]), and the documentation sections.
//!
//! A crate of its own (not a module of `fmu-ema`) because a dependency on the other cdylib
//! crate would link its exported fmi2 symbols twice.

use ema_physics::{Inputs, Outputs, Params, StandardCommand, UsedBy, PARAMS};
use fmi2_cs::ModelError;
use model_description::html::DocSection;
use model_description::units::fmi_unit;
use model_description::{
    CoSimulation, DefaultExperiment, Dependencies, EnumerationItem, EnumerationType, ModelDescription, Variability,
    Variable, LOG_CATEGORIES,
};

pub const VR_COMMAND_POSITION: u32 = 1;
pub const VR_LOAD_TORQUE: u32 = 2;
pub const VR_USER_POSITION: u32 = 10;
pub const VR_USER_VELOCITY: u32 = 11;
pub const VR_MOTOR_POSITION: u32 = 12;
pub const VR_MOTOR_VELOCITY: u32 = 13;
pub const VR_MOTOR_TORQUE: u32 = 14;
pub const VR_CURRENT_REFERENCE: u32 = 15;
pub const VR_CLOSED_LOOP: u32 = 100;
/// `command.builtin` (Enumeration, read and written as Integer).
pub const VR_BUILTIN_COMMAND: u32 = 101;
/// `fault.*` parameters: `VR_FAULT0 + index in Fault::ALL`.
pub const VR_FAULT0: u32 = 200;
/// Physical parameters: `VR_PARAM0 + index in PARAMS`.
pub const VR_PARAM0: u32 = 1000;

/// The two inputs.
pub fn inputs() -> Vec<Variable> {
    vec![
        Variable::real_input(
            "command.position",
            VR_COMMAND_POSITION,
            Some("rad"),
            "Position command theta_c at the user (surface)",
            0.0,
        ),
        Variable::real_input(
            "load.torque",
            VR_LOAD_TORQUE,
            Some("N.m"),
            "Aerodynamic hinge moment on the surface; positive opposes positive motion",
            0.0,
        ),
    ]
}

/// An output of either model. None has direct feedthrough: at a communication point each
/// is a state at the end of the last step (positions, velocities, currents) or a mean over
/// that step (torque, current reference), so an input set after the step changes it only
/// through the next step; and before the first step each is the rest value 0 whatever the
/// parameters and inputs. Hence empty dependencies in `<Outputs>` and `<InitialUnknowns>`.
pub fn output(name: &str, vr: u32, unit: &'static str, description: &str) -> Variable {
    Variable::real_output(name, vr, Some(unit), description).with_dependencies(Dependencies::none())
}

/// The outputs both models have, same names and value references.
pub fn common_outputs() -> Vec<Variable> {
    vec![
        output("user.position", VR_USER_POSITION, "rad", "Surface (user) position theta_U"),
        output("user.velocity", VR_USER_VELOCITY, "rad/s", "Surface (user) angular velocity omega_U"),
        output("motor.position", VR_MOTOR_POSITION, "rad", "Motor shaft position theta_M"),
        output("motor.velocity", VR_MOTOR_VELOCITY, "rad/s", "Motor shaft angular velocity omega_M"),
        output(
            "motor.torque",
            VR_MOTOR_TORQUE,
            "N.m",
            "Electromagnetic motor torque T_M after saturation, mean over the last communication step",
        ),
        output(
            "control.current_reference",
            VR_CURRENT_REFERENCE,
            "A",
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
        "Position loop closed (true) or the open-loop configuration with the position feedback removed (false); \
         ignored while command.builtin selects a test command, which brings its own configuration",
        true,
    )
}

/// `command.builtin` value of "no built-in command"; standard command k of
/// `StandardCommand::ALL` has the value k + 1.
pub const BUILTIN_NONE: i32 = 0;

/// One line on a standard command: what it commands, in which loop configuration, how long.
pub fn standard_command_summary(c: StandardCommand) -> String {
    let what = match c.command() {
        ema_physics::Command::Constant { value } => format!("constant {value} rad"),
        ema_physics::Command::Step { amplitude, start } => format!("step of {amplitude} rad at {start} s"),
        ema_physics::Command::Ramp { slope, start } => format!("ramp of {slope} rad/s from {start} s"),
        ema_physics::Command::Sine { amplitude, frequency, start } => {
            format!("sine {amplitude} rad, {frequency} Hz from {start} s")
        }
    };
    let lp =
        if c.closed_loop() { "closed loop" } else { "open loop (the configuration of control.closed_loop = false)" };
    format!("{what}, {lp}, duration {} s", c.duration())
}

/// The Enumeration type of `command.builtin`: none, then the standard commands.
pub fn builtin_command_type() -> EnumerationType {
    let none = EnumerationItem {
        name: "none".into(),
        value: BUILTIN_NONE,
        description: "no built-in command: the input command.position drives the actuator".into(),
    };
    let commands = StandardCommand::ALL.iter().zip(1..).map(|(&c, value)| EnumerationItem {
        name: c.name().into(),
        value,
        description: standard_command_summary(c),
    });
    EnumerationType {
        name: "BuiltinCommand".into(),
        description: "A built-in position command: none, or one of the standard commands of the paper".into(),
        items: std::iter::once(none).chain(commands).collect(),
    }
}

/// The standard command a `command.builtin` value selects (None for `none`), or an error
/// naming the variable and its items.
pub fn builtin_command_of(value: i32) -> Result<Option<StandardCommand>, ModelError> {
    match value {
        BUILTIN_NONE => Ok(None),
        k => usize::try_from(k - 1).ok().and_then(|i| StandardCommand::ALL.get(i)).map(|&c| Some(c)).ok_or_else(|| {
            ModelError(format!(
                "command.builtin = {value} is not one of its items ({}) (value not applied)",
                builtin_command_type().item_list()
            ))
        }),
    }
}

/// The `command.builtin` parameter: why an Enumeration is said in docs/architecture.md.
pub fn builtin_command() -> Variable {
    Variable::enumeration_parameter(
        "command.builtin",
        VR_BUILTIN_COMMAND,
        Variability::Fixed,
        "Built-in test command for a stand-alone run with nothing connected. none (default): the input \
         command.position drives the actuator. Any other item: that standard command of the paper replaces \
         command.position (which is then ignored), sampled at the start of each communication step with the time \
         counted from the experiment's start, and sets the loop configuration it is defined with (open loop for \
         ol_step, closed otherwise; control.closed_loop is then ignored); load.torque still applies",
        builtin_command_type(),
        BUILTIN_NONE,
    )
}

/// The rows of `PARAMS` the model reads (`used(row.used_by)`), as fixed parameters; whole-
/// number rows as Integer. Value references stay `VR_PARAM0 + index in PARAMS`, so a row
/// left out leaves a gap instead of renumbering the others.
pub fn parameters(used: fn(UsedBy) -> bool) -> Vec<Variable> {
    PARAMS
        .iter()
        .enumerate()
        .filter(|(_, p)| used(p.used_by))
        .map(|(i, p)| {
            let vr = VR_PARAM0 + i as u32;
            if p.integer {
                Variable::integer_parameter(
                    p.name,
                    vr,
                    Variability::Fixed,
                    p.description,
                    p.reference as i32,
                    p.min as i32,
                    p.max as i32,
                )
            } else {
                Variable::real_parameter(
                    p.name,
                    vr,
                    Variability::Fixed,
                    fmi_unit(p.unit),
                    p.description,
                    p.reference,
                    p.min,
                    p.max,
                )
            }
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
        copyright: "Copyright 2026 the EMA prognostics project contributors".into(),
        license: env!("CARGO_PKG_LICENSE").into(),
        // The workspace version (every crate inherits it), so a tool reading the FMU knows
        // which release of the project wrote it. generationDateAndTime is not written here:
        // the packager adds the commit date (model_description::insert_generation_date_and_time).
        generation_tool: format!("EMA prognostics {} (model-description, fmi2-cs)", env!("CARGO_PKG_VERSION")),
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

    /// Index into `PARAMS` of an Integer parameter's value reference.
    pub fn integer_index(vr: u32) -> Option<usize> {
        Self::index(vr).filter(|&i| PARAMS[i].integer)
    }

    /// Builds the physics parameters. Values are applied in passes until none is left, so
    /// the order in which the importer set them does not matter; a value that still cannot
    /// be applied is reported with the physics' message (name, value, range).
    pub fn build(&self) -> Result<Params, ema_physics::ModelError> {
        let mut params = Params::reference();
        let mut pending: Vec<usize> =
            (0..PARAMS.len()).filter(|&i| params.get(PARAMS[i].name) != Some(self.0[i])).collect();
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
        intro: "The commands of the paper's studies, from t = 10 ms: either applied by the master to the input \
                command.position, or built in, selected by the parameter command.builtin (see the type \
                BuiltinCommand), for a stand-alone run. Suggested communication step: 0.1 ms or less."
            .into(),
        rows: StandardCommand::ALL.iter().map(|&c| (c.name().to_string(), standard_command_summary(c))).collect(),
    }
}

/// The documentation section on calling conventions.
pub fn usage_section() -> DocSection {
    DocSection {
        title: "Use".into(),
        intro:
            "Fixed parameters are set before fmi2ExitInitializationMode; tunable parameters and inputs also between \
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
/// instead of handing NaN to the master. One branch for all values (no early exit: the
/// outputs are finite on every step but a failing one).
#[inline]
pub fn check_finite_outputs(values: &[f64]) -> Result<(), ModelError> {
    if !values.iter().fold(true, |all, x| all & x.is_finite()) {
        return Err(diverged());
    }
    Ok(())
}

#[cold]
#[inline(never)]
fn diverged() -> ModelError {
    ModelError("the model diverged (non-finite output)".into())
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

#[cold]
#[inline(never)]
fn phys_cold(e: ema_physics::ModelError) -> ModelError {
    phys(e)
}

/// What the binding needs of a physics model: `ema_physics::sim::Model`, the one definition
/// of a model's interface (`Ema` and `Monitor` implement it), under the name the binding uses
/// (this crate's `Model` is the FMI layers' trait).
pub use ema_physics::sim::Model as Actuator;

/// The signals both FMUs have: what the importer set (physical parameters, closed-loop
/// switch, built-in command, inputs) and the physics model, built at
/// fmi2ExitInitializationMode. Each FMU crate wraps it with what only its model has.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Binding<M> {
    params: ParamValues,
    closed_loop: bool,
    builtin: Option<StandardCommand>,
    /// Start of the next communication step [s from the experiment's start]: where the
    /// built-in command is sampled.
    step_start: f64,
    inputs: Inputs,
    model: Option<M>,
}

/// The most internal steps one fmi2DoStep may take: about 0.3 s of computing for the EMA
/// (measured: about 30 ns per 2 us step), so a host never waits unboundedly for a step.
pub const MAX_INTERNAL_STEPS: f64 = 1e7;

impl<M: Actuator> Default for Binding<M> {
    fn default() -> Self {
        Binding {
            params: ParamValues::reference(),
            closed_loop: true,
            builtin: None,
            step_start: 0.0,
            inputs: Inputs::default(),
            model: None,
        }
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
    /// not one. Before initialization the model is at rest. The model's outputs are
    /// computed only for an output's value reference.
    #[inline]
    pub fn get_real(&self, vr: u32) -> Option<f64> {
        match vr {
            VR_USER_POSITION..=VR_CURRENT_REFERENCE => {
                common_output(&self.model.as_ref().map(|m| m.outputs()).unwrap_or_default(), vr)
            }
            VR_COMMAND_POSITION => Some(self.inputs.command_position),
            VR_LOAD_TORQUE => Some(self.inputs.load_torque),
            _ => ParamValues::index(vr).map(|k| self.params.0[k]),
        }
    }

    /// Sets a common Real variable, or returns None if `vr` is not one. An input refused by
    /// the model is not kept.
    #[inline]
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
                return Some(Err(phys_cold(e)));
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

    /// The built-in command selection or an Integer parameter. The layer has checked that
    /// `vr` is an Integer (or Enumeration) of the table.
    pub fn get_integer(&self, vr: u32) -> Result<i32, ModelError> {
        match vr {
            VR_BUILTIN_COMMAND => Ok(self.builtin.map_or(BUILTIN_NONE, |c| {
                1 + StandardCommand::ALL.iter().position(|&x| x == c).expect("in ALL") as i32
            })),
            // Stored as f64 for the physics; the layer only let whole numbers in range through.
            _ => ParamValues::integer_index(vr)
                .map(|k| self.params.0[k] as i32)
                .ok_or_else(|| ModelError(format!("no Integer variable with value reference {vr}"))),
        }
    }

    /// Sets `command.builtin` (refused unless one of its items: the layer checks Integer
    /// ranges but not Enumeration items) or an Integer parameter (range checked by the layer).
    pub fn set_integer(&mut self, vr: u32, v: i32) -> Result<(), ModelError> {
        match vr {
            VR_BUILTIN_COMMAND => {
                self.builtin = builtin_command_of(v)?;
                Ok(())
            }
            _ => {
                let k = ParamValues::integer_index(vr)
                    .ok_or_else(|| ModelError(format!("no Integer variable with value reference {vr}")))?;
                self.params.0[k] = f64::from(v);
                Ok(())
            }
        }
    }

    /// Builds the model from the parameters, lets the FMU crate apply what only its model
    /// has (`configure`), then the loop configuration and the inputs (those of the built-in
    /// command, if one is selected). On error nothing is kept, so the importer can correct a
    /// parameter and try again.
    pub fn initialize(
        &mut self,
        configure: impl FnOnce(&mut M) -> Result<(), ema_physics::ModelError>,
    ) -> Result<(), ModelError> {
        let params = self.params.build().map_err(phys)?;
        let mut m = M::from_params(params).map_err(phys)?;
        configure(&mut m).map_err(phys)?;
        m.set_closed_loop(self.loop_closed());
        m.set_inputs(self.model_inputs(0.0)).map_err(phys)?;
        self.model = Some(m);
        self.step_start = 0.0;
        Ok(())
    }

    /// The inputs the model sees at `t`: the importer's, with the built-in command's value
    /// in place of command.position when one is selected.
    fn model_inputs(&self, t: f64) -> Inputs {
        match self.builtin {
            Some(c) => Inputs { command_position: c.command().value(t), ..self.inputs },
            None => self.inputs,
        }
    }

    /// Call before advancing to `t_end`: with a built-in command selected, holds its value
    /// at the start of the step over the step (the zero-order hold a master applies when it
    /// sets an input at each communication point, so a stand-alone run equals a run with the
    /// same command supplied through command.position); the step's end is the next one's start.
    #[inline]
    pub fn hold_builtin_command(&mut self, t_end: f64) -> Result<(), ModelError> {
        if self.builtin.is_some() {
            self.hold_builtin_value(t_end)?;
        }
        self.step_start = t_end;
        Ok(())
    }

    /// The part of [`Binding::hold_builtin_command`] a run with no built-in command skips.
    /// Cold: a run with a built-in command spends microseconds of physics per step beside
    /// this call, and the hint keeps a step without one from saving its values around it.
    #[cold]
    #[inline(never)]
    fn hold_builtin_value(&mut self, t_end: f64) -> Result<(), ModelError> {
        // Every standard command starts at START, the step's jump included. A master
        // that accumulates t += h reaches 10 ms as 0.009999999999999995: a step start
        // within a millionth of the step of START counts as START, so the jump is not
        // put off by a whole communication step (the continuous commands are 0 there).
        let t = self.step_start;
        let t =
            if (t - ema_physics::command::START).abs() <= 1e-6 * (t_end - t) { ema_physics::command::START } else { t };
        let inputs = self.model_inputs(t);
        let m = self.model.as_mut().ok_or_else(not_initialized)?;
        m.set_inputs(inputs).map_err(phys)?;
        Ok(())
    }

    /// The model's loop configuration: the built-in command's if one is selected, else
    /// `control.closed_loop`.
    fn loop_closed(&self) -> bool {
        self.builtin.map_or(self.closed_loop, |c| c.closed_loop())
    }

    /// Checks a binding decoded from a serialised FMU state before any value is read from
    /// it: one value per parameter, and a built model that is valid and is the one these
    /// values and switch build. (The layer then checks each variable's value.)
    pub fn check_restored(&self) -> Result<(), ModelError> {
        if self.params.0.len() != PARAMS.len() {
            return Err(ModelError(format!("{} parameter values, this FMU has {}", self.params.0.len(), PARAMS.len())));
        }
        if let Some(m) = &self.model {
            m.check_restored().map_err(phys)?;
            let built = self.params.build().map_err(phys)?;
            if built != *m.params() || m.closed_loop() != self.loop_closed() {
                return Err(ModelError(
                    "the model's parameters or loop switch differ from the variables' values".into(),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a step to `t_end` that would take more than [`MAX_INTERNAL_STEPS`].
    #[inline]
    pub fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        let Some(m) = &self.model else { return Ok(()) };
        let h = m.step_size();
        let span = t_end - m.time();
        // The division only for a step near the limit: half the limit's span is far below
        // the rounding of either form, and the refusal is the quotient's.
        if span > 0.5 * MAX_INTERNAL_STEPS * h {
            let n = span / h;
            if n > MAX_INTERNAL_STEPS {
                return Err(too_long(n, h));
            }
        }
        Ok(())
    }

    /// Advances the model to `t_end` and hands it back for the FMU crate's output check.
    #[inline]
    pub fn advance(&mut self, t_end: f64) -> Result<&M, ModelError> {
        let m = self.model.as_mut().ok_or_else(not_initialized)?;
        m.advance_to(t_end);
        Ok(m)
    }
}

#[cold]
#[inline(never)]
fn not_initialized() -> ModelError {
    ModelError("model not initialized".into())
}

#[cold]
#[inline(never)]
fn too_long(n: f64, h: f64) -> ModelError {
    ModelError(format!(
        "it needs {n:.3e} internal steps of {h:e} s; at most \
            {MAX_INTERNAL_STEPS:e} per fmi2DoStep ({:e} s of model time)",
        MAX_INTERNAL_STEPS * h
    ))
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

#[cfg(test)]
mod tests {
    use super::*;
    use ema_physics::{Ema, Monitor};

    const DT: f64 = 1e-4;

    fn vr_of(name: &str) -> u32 {
        VR_PARAM0 + PARAMS.iter().position(|p| p.name == name).expect("known parameter") as u32
    }

    /// Outputs after each of `n` steps of DT, the built-in command set to `builtin`, and
    /// `command` (if any) applied to command.position at each step start as a master would.
    fn run<M: Actuator>(builtin: i32, command: Option<StandardCommand>, closed_loop: bool, n: usize) -> Vec<[u64; 6]> {
        let mut b = Binding::<M>::default();
        b.set_integer(VR_BUILTIN_COMMAND, builtin).unwrap();
        b.set_boolean(VR_CLOSED_LOOP, closed_loop).unwrap();
        b.initialize(|_| Ok(())).unwrap();
        (0..n)
            .map(|k| {
                let (t, t_end) = (k as f64 * DT, (k + 1) as f64 * DT);
                if let Some(c) = command {
                    b.set_real(VR_COMMAND_POSITION, c.command().value(t)).unwrap().unwrap();
                }
                b.hold_builtin_command(t_end).unwrap();
                let o = b.advance(t_end).unwrap().outputs();
                [
                    o.user_position,
                    o.user_velocity,
                    o.motor_position,
                    o.motor_velocity,
                    o.motor_torque,
                    o.current_reference,
                ]
                .map(f64::to_bits)
            })
            .collect()
    }

    #[test]
    fn builtin_command_equals_the_same_command_through_the_input() {
        // ol_step also checks that the built-in selection brings the open loop with it.
        for (value, c) in [(1, StandardCommand::Sine), (3, StandardCommand::OlStep)] {
            let n = 300; // 30 ms: 20 ms past the command's start
            let builtin = run::<Ema>(value, None, true, n);
            assert_eq!(builtin, run::<Ema>(BUILTIN_NONE, Some(c), c.closed_loop(), n), "{}", c.name());
            assert_ne!(builtin, run::<Ema>(BUILTIN_NONE, None, true, n), "{} moves the actuator", c.name());
            // The input command.position is ignored while a built-in command is selected.
            assert_eq!(builtin, run::<Ema>(value, Some(StandardCommand::Ramp), true, n));
        }
        let c = StandardCommand::ClStep;
        assert_eq!(run::<Monitor>(4, None, false, 300), run::<Monitor>(BUILTIN_NONE, Some(c), true, 300));
    }

    #[test]
    fn builtin_step_is_not_delayed_by_an_accumulated_master_time() {
        let mut b = Binding::<Ema>::default();
        b.set_integer(VR_BUILTIN_COMMAND, 4).unwrap();
        b.initialize(|_| Ok(())).unwrap();
        let mut t = 0.0;
        for _ in 0..100 {
            b.hold_builtin_command(t + DT).unwrap();
            t += DT;
        }
        assert!(t < ema_physics::command::START, "the accumulated time {t} falls short of 10 ms");
        b.hold_builtin_command(t + DT).unwrap();
        let cmd = b.model().unwrap().inputs().command_position;
        assert_eq!(
            cmd,
            StandardCommand::ClStep.command().value(ema_physics::command::START),
            "the step applies from 10 ms"
        );
    }

    #[test]
    fn builtin_command_values_are_the_items() {
        let t = builtin_command_type();
        assert_eq!(t.item_list(), "0 none, 1 sine, 2 ramp, 3 ol_step, 4 cl_step, 5 slow_ramp");
        let mut b = Binding::<Ema>::default();
        for item in &t.items {
            b.set_integer(VR_BUILTIN_COMMAND, item.value).unwrap();
            assert_eq!(b.get_integer(VR_BUILTIN_COMMAND).unwrap(), item.value);
            let selected = builtin_command_of(item.value).unwrap();
            assert_eq!(selected.map_or("none", |c| c.name()), item.name);
        }
        let e = b.set_integer(VR_BUILTIN_COMMAND, 6).unwrap_err().to_string();
        assert!(e.contains("command.builtin = 6") && e.contains("0 none, 1 sine"), "{e}");
        assert!(b.set_integer(VR_BUILTIN_COMMAND, -1).is_err());
        assert_eq!(b.get_integer(VR_BUILTIN_COMMAND).unwrap(), 5, "a refused value is not applied");
    }

    #[test]
    fn integer_parameters_reach_the_physics() {
        let mut b = Binding::<Ema>::default();
        assert_eq!(b.get_integer(vr_of("motor.pole_pairs")).unwrap(), 4);
        b.set_integer(vr_of("motor.pole_pairs"), 2).unwrap();
        b.set_integer(vr_of("sensor.noise_seed"), i32::MAX).unwrap();
        assert!(b.set_integer(vr_of("gear.ratio"), 3).is_err(), "a Real parameter is not an Integer");
        assert_eq!(b.params.build().unwrap().pole_pairs, 2.0);
        assert_eq!(b.params.build().unwrap().noise_seed, i32::MAX as f64);
    }

    #[test]
    fn each_model_exports_its_own_solver_step_and_integer_rows_as_integer() {
        let names = |used: fn(UsedBy) -> bool| {
            parameters(used).into_iter().filter(|v| v.name.starts_with("solver.")).map(|v| v.name).collect::<Vec<_>>()
        };
        assert_eq!(names(UsedBy::ema), ["solver.step"]);
        assert_eq!(names(UsedBy::monitor), ["solver.monitor_step"]);
        for v in parameters(UsedBy::ema) {
            let integer = PARAMS.iter().find(|p| p.name == v.name).unwrap().integer;
            assert_eq!(v.base_type() == model_description::BaseType::Integer, integer, "{}", v.name);
        }
    }

    #[test]
    fn outputs_declare_no_dependencies() {
        for v in common_outputs() {
            assert_eq!(v.dependencies, Dependencies::none(), "{}", v.name);
        }
    }
}
