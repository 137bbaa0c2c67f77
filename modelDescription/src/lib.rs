//! FMI 2.0 modelDescription as Rust types, the variable table type, the XML writer and the
//! GUID derivation.
//!
//! This crate owns the one format that turns a model's variable table (built by each FMU
//! crate from the physics tables) into `modelDescription.xml`. The same table is what the
//! generic FMI layer (`fmi2-cs`) checks value references, types, causality and ranges
//! against, so the XML and the binary cannot disagree.
//!
//! The writer emits elements and attributes in the order of the FMI 2.0 XSD
//! (`fmi2ModelDescription.xsd`, `fmi2ScalarVariable.xsd`, `fmi2Unit.xsd`), because some
//! importers validate against the schema and the schema uses `xs:sequence`.

#![warn(missing_docs)]

pub mod fmi3;
pub mod html;
pub mod units;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use sha2::{Digest, Sha256};

/// FMI 2.0 causality of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`: an independent parameter, set by the importer before or during initialization
    /// (and, if `tunable`, between steps); variability `fixed` or `tunable`, initial `exact`.
    Parameter,
    /// `calculatedParameter`: a parameter the model computes from other parameters during
    /// initialization; variability `fixed` or `tunable`, never set by the importer.
    CalculatedParameter,
    /// `input`: set by the importer (from a connection) before initialization and between steps; it
    /// has a start value and no `initial` attribute.
    Input,
    /// `output`: computed by the model and readable for connections; its dependencies are declared
    /// in `<ModelStructure>` (see [`Variable::dependencies`]).
    Output,
    /// `local`: computed by the model for inspection only; not part of `<ModelStructure>` and never
    /// set by the importer.
    Local,
    /// `independent`: the independent variable (time). FMI 2.0 allows at most one, Real, without a
    /// start value (the FMI 3.0 writer adds its own `time`, see [`fmi3::TIME_VALUE_REFERENCE`]).
    Independent,
}

impl Causality {
    /// The attribute value as the XSD spells it (`calculatedParameter`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// FMI 2.0 variability of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// `constant`: never changes; only with causality `output` or `local`, and always with a start
    /// value.
    Constant,
    /// `fixed`: set only before the end of initialization (`fmi2ExitInitializationMode`), constant
    /// afterwards.
    Fixed,
    /// `tunable`: constant during a step, but unlike `fixed` the importer may change it between
    /// steps, after initialization.
    Tunable,
    /// `discrete`: in Co-Simulation, changes only at communication points.
    Discrete,
    /// `continuous`: may change at any time, including inside a step; Real variables only.
    Continuous,
}

impl Variability {
    /// The attribute value as the XSD spells it (`constant`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: the start value is the initial value.
    Exact,
    /// `approx`: the start value is a guess for an iteration the model runs during initialization.
    Approx,
    /// `calculated`: the model computes the initial value from other variables; no start value
    /// allowed.
    Calculated,
}

impl Initial {
    /// The attribute value as the XSD spells it (`exact`, `approx`, `calculated`).
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The type-specific part of a scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// `<Real>` (FMI 3.0 `<Float64>`), read and written with the Real/Float64 get and set
    /// functions. `min`, `max` and `start` are in `unit`, not in the display unit; the layer
    /// refuses a set value that is NaN, infinite or outside `[min, max]`.
    Real {
        /// FMI unit name; `None` for dimensionless quantities.
        unit: Option<&'static str>,
        /// The `displayUnit` attribute: the unit an importer shows by default, one of the
        /// `<DisplayUnit>`s of `unit` in [`units::UNITS`] (checked by [`ModelDescription::check`]).
        /// The constructors set it with [`units::display_unit_for`], so angles show in `deg`.
        display_unit: Option<&'static str>,
        /// Lower bound, inclusive; `None` for no `min` attribute (unbounded).
        min: Option<f64>,
        /// Upper bound, inclusive; `None` for no `max` attribute (unbounded).
        max: Option<f64>,
        /// The `start` attribute: the initial value of inputs and of `exact` parameters; `None` for
        /// calculated outputs, which must not have one. Must lie in `[min, max]`.
        start: Option<f64>,
    },
    /// `<Integer>` (FMI 3.0 `<Int32>`), read and written with the Integer/Int32 functions; the
    /// layer refuses a set value outside `[min, max]`.
    Integer {
        /// Lower bound, inclusive; `None` for no `min` attribute (`i32::MIN`).
        min: Option<i32>,
        /// Upper bound, inclusive; `None` for no `max` attribute (`i32::MAX`).
        max: Option<i32>,
        /// The `start` attribute; `None` where the variable has none (calculated).
        start: Option<i32>,
    },
    /// `<Boolean>`, read and written with the Boolean functions (`fmi2Boolean` is an `int`,
    /// `fmi3Boolean` a `bool`).
    Boolean {
        /// The `start` attribute, written `true`/`false`.
        start: Option<bool>,
    },
    /// `<String>`, read and written with the String functions.
    String {
        /// The start value: an attribute in FMI 2.0, a `<Start value=..>` child element in FMI 3.0.
        start: Option<String>,
    },
    /// An FMI 2.0 Enumeration: read and written with fmi2Get/SetInteger, its values are the
    /// items of its declared type (written once under `<TypeDefinitions>`).
    Enumeration {
        /// The declared type, referenced by its name in the `declaredType` attribute; every
        /// variable naming the same type must carry the same items
        /// ([`TableError::ConflictingType`]).
        declared_type: EnumerationType,
        /// The start value, which must be the value of one of the type's items
        /// ([`TableError::StartNotAnItem`]).
        start: Option<i32>,
    },
}

/// A declared Enumeration type: `<SimpleType name=..><Enumeration><Item ../>..`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationType {
    /// The type's name, as `declaredType` references it; unique among the declared types.
    pub name: String,
    /// The `description` attribute of the type; omitted when empty.
    pub description: String,
    /// The items, in the order they are written (the order of declaration, not necessarily of
    /// value).
    pub items: Vec<EnumerationItem>,
}

/// One `<Item>` of a declared Enumeration type.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    /// The item's name, unique within its type (e.g. `sine`); shown with the value in messages and
    /// in the HTML documentation.
    pub name: String,
    /// The integer value that the get and set functions read and write for this item.
    pub value: i32,
    /// The `description` attribute of the item; omitted when empty.
    pub description: String,
}

impl EnumerationType {
    /// The item with this value, `None` if `value` is not one of the type's items.
    pub fn item(&self, value: i32) -> Option<&EnumerationItem> {
        self.items.iter().find(|i| i.value == value)
    }

    /// The items as `value name` pairs, for messages and documentation: "0 none, 1 sine".
    pub fn item_list(&self) -> String {
        self.items.iter().map(|i| format!("{} {}", i.value, i.name)).collect::<Vec<_>>().join(", ")
    }
}

/// How a known enters an unknown (FMI 2.0 `dependenciesKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DependencyKind {
    /// No particular structure.
    Dependent,
    /// Linearly, with a constant factor.
    Constant,
    /// Linearly, with a factor that depends only on fixed parameters.
    Fixed,
    /// Linearly, with a factor that depends on tunable parameters.
    Tunable,
    /// Linearly, with a factor that changes only at events.
    Discrete,
}

impl DependencyKind {
    /// The `dependenciesKind` token as the XSD spells it (`dependent`, `constant`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            DependencyKind::Dependent => "dependent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
            DependencyKind::Discrete => "discrete",
        }
    }
}

/// One known an unknown depends on, by variable name (the writer turns it into the index).
#[derive(Debug, Clone, PartialEq)]
pub struct Dependency {
    /// The name of the known (an input, or in initialization mode also an `exact` parameter);
    /// [`ModelDescription::check`] refuses a name that is not a known there.
    pub known: String,
    /// How the known enters the unknown.
    pub kind: DependencyKind,
}

/// Which dependency list of a variable a ModelStructure element lists (at communication
/// points, or at initialization).
pub(crate) type DependencyList = fn(&Dependencies) -> &Option<Vec<Dependency>>;

/// What an output depends on, as `<ModelStructure>` declares it. `None` in a list means
/// "not declared": an importer must then assume the output depends on every known. The
/// default declares nothing in either list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dependencies {
    /// At communication points (`<Outputs>`): the inputs with direct feedthrough.
    pub at_communication_points: Option<Vec<Dependency>>,
    /// In initialization mode (`<InitialUnknowns>`): the inputs and exact parameters the
    /// initial value is computed from.
    pub at_initialization: Option<Vec<Dependency>>,
}

impl Dependencies {
    /// No known at all: the output is a state at the end of the last step (or a mean over
    /// it), and its initial value is a constant.
    pub fn none() -> Self {
        Dependencies { at_communication_points: Some(Vec::new()), at_initialization: Some(Vec::new()) }
    }
}

/// The base type of a variable, as the fmi2Get/Set function families see it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// Real (FMI 3.0 Float64): `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// Integer (FMI 3.0 Int32), also Enumeration in FMI 2.0: `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// Boolean: `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// String: `fmi2GetString`/`fmi2SetString`.
    String,
}

impl BaseType {
    /// The type's name as the FMI 2.0 function names and XML elements spell it (`Real`, ...), for
    /// messages.
    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// One row of a model's variable table: everything the XML, the documentation and the
/// runtime checks need to know about a variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The variable's name, unique in the table; hierarchical with dots (e.g. `u.x`), as the
    /// description declares `variableNamingConvention="structured"`.
    pub name: String,
    /// The handle the importer uses in get and set calls. [`ModelDescription::check`] refuses two
    /// variables of the same base type with the same value reference (FMI 2.0 lets different base
    /// types share one); 0 is left free for FMI 3.0's `time`.
    pub value_reference: u32,
    /// The `description` attribute: what the variable means, shown by importers and in the HTML
    /// documentation.
    pub description: String,
    /// Who sets and who reads the variable (see [`Causality`]).
    pub causality: Causality,
    /// When its value may change (see [`Variability`]); with the causality and the state it decides
    /// whether the layer accepts a set call.
    pub variability: Variability,
    /// The `initial` attribute; `None` omits it, and the standard's default for the causality and
    /// variability applies (inputs must not have one).
    pub initial: Option<Initial>,
    /// The base type with its unit, range and start value.
    pub kind: Kind,
    /// For outputs: what `<ModelStructure>` declares it depends on.
    pub dependencies: Dependencies,
}

impl Variable {
    /// The base type the get and set functions use for this variable; an Enumeration is `Integer`,
    /// as FMI 2.0 reads and writes it with the Integer functions.
    pub fn base_type(&self) -> BaseType {
        match self.kind {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
            // FMI 2.0 reads and writes enumerations with the Integer functions.
            Kind::Enumeration { .. } => BaseType::Integer,
        }
    }

    /// A real input with a start value.
    pub fn real_input(name: &str, vr: u32, unit: Option<&'static str>, desc: &str, start: f64) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            kind: Kind::Real {
                unit,
                display_unit: units::display_unit_for(unit),
                min: None,
                max: None,
                start: Some(start),
            },
            dependencies: Dependencies::default(),
        }
    }

    /// A real output computed by the model (initial = calculated, so no start value). Its
    /// dependencies are undeclared (on every known) until [`Variable::with_dependencies`].
    pub fn real_output(name: &str, vr: u32, unit: Option<&'static str>, desc: &str) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: Some(Initial::Calculated),
            kind: Kind::Real { unit, display_unit: units::display_unit_for(unit), min: None, max: None, start: None },
            dependencies: Dependencies::default(),
        }
    }

    /// The same variable with what it depends on declared (for outputs).
    pub fn with_dependencies(mut self, dependencies: Dependencies) -> Self {
        self.dependencies = dependencies;
        self
    }

    /// A real parameter with start value and range.
    #[allow(clippy::too_many_arguments)]
    pub fn real_parameter(
        name: &str,
        vr: u32,
        variability: Variability,
        unit: Option<&'static str>,
        desc: &str,
        start: f64,
        min: f64,
        max: f64,
    ) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Parameter,
            variability,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit,
                display_unit: units::display_unit_for(unit),
                min: Some(min),
                max: Some(max),
                start: Some(start),
            },
            dependencies: Dependencies::default(),
        }
    }

    /// An Integer parameter with start value and range.
    pub fn integer_parameter(
        name: &str,
        vr: u32,
        variability: Variability,
        desc: &str,
        start: i32,
        min: i32,
        max: i32,
    ) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Parameter,
            variability,
            initial: Some(Initial::Exact),
            kind: Kind::Integer { min: Some(min), max: Some(max), start: Some(start) },
            dependencies: Dependencies::default(),
        }
    }

    /// An Enumeration parameter whose start value is one of the type's items.
    pub fn enumeration_parameter(
        name: &str,
        vr: u32,
        variability: Variability,
        desc: &str,
        declared_type: EnumerationType,
        start: i32,
    ) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Parameter,
            variability,
            initial: Some(Initial::Exact),
            kind: Kind::Enumeration { declared_type, start: Some(start) },
            dependencies: Dependencies::default(),
        }
    }

    /// A Boolean parameter with a start value.
    pub fn boolean_parameter(name: &str, vr: u32, variability: Variability, desc: &str, start: bool) -> Self {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: desc.into(),
            causality: Causality::Parameter,
            variability,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean { start: Some(start) },
            dependencies: Dependencies::default(),
        }
    }

    /// Range of a real variable, `(-inf, inf)` where unbounded.
    pub fn real_range(&self) -> (f64, f64) {
        match self.kind {
            Kind::Real { min, max, .. } => (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY)),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The unit of a Real variable; `None` for every other type and for a Real without a unit.
    pub fn unit(&self) -> Option<&'static str> {
        match self.kind {
            Kind::Real { unit, .. } => unit,
            _ => None,
        }
    }
}

/// The `<CoSimulation>` element's capability flags.
#[derive(Debug, Clone, PartialEq)]
pub struct CoSimulation {
    /// The `modelIdentifier` attribute: the name of the shared library in `binaries/<platform>/`
    /// and the prefix the importer would use for statically linked functions.
    pub model_identifier: String,
    /// `needsExecutionTool`: whether the FMU needs the tool that generated it to run;
    /// [`CoSimulation::fmi2_cs`] sets `false`, the FMUs are self-contained.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`: whether consecutive `fmi2DoStep` calls may use
    /// different step sizes (FMI 2.0 only, FMI 3.0 takes it from [`fmi3::Capabilities`]).
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`: whether the FMU interpolates inputs given with
    /// `fmi2SetRealInputDerivatives` (FMI 2.0 only, not written in FMI 3.0).
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`: the highest order `fmi2GetRealOutputDerivatives` provides; 0 for
    /// none (FMI 2.0 only, FMI 3.0 takes it from [`fmi3::Capabilities`]).
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (the standard's spelling): whether `fmi2DoStep` may return
    /// `fmi2Pending` and finish in the background (FMI 2.0 only; FMI 3.0 has no such flag).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`: whether only one instance may exist in a process at a
    /// time; `false` when the FMU keeps no global state.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`: whether the FMU ignores the importer's
    /// `allocateMemory`/`freeMemory` callbacks and allocates on its own (FMI 2.0 only).
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`: whether `fmi2GetFMUstate`, `fmi2SetFMUstate` and `fmi2FreeFMUstate`
    /// work (FMI 2.0 only, FMI 3.0 takes it from [`fmi3::Capabilities`]).
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`: whether FMU states can be serialized to bytes and back (FMI 2.0
    /// only, as above).
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`: whether `fmi2GetDirectionalDerivative` is implemented (FMI
    /// 2.0 only, as above).
    pub provides_directional_derivative: bool,
}

impl CoSimulation {
    /// The capabilities of every FMU built on `fmi2-cs`.
    pub fn fmi2_cs(model_identifier: &str) -> Self {
        CoSimulation {
            model_identifier: model_identifier.into(),
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        }
    }
}

/// `<DefaultExperiment>`: the experiment an importer runs unless told otherwise (times in `s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`, in `s`: the simulation start the importer should use by default.
    pub start_time: f64,
    /// `stopTime`, in `s`: the default end of the simulation.
    pub stop_time: f64,
    /// `tolerance`: a relative tolerance for the importer's solver; `None` omits the attribute.
    pub tolerance: Option<f64>,
    /// `stepSize`, in `s`: the communication step size the FMU is designed and validated for.
    pub step_size: f64,
}

/// A log category declared under `<LogCategories>`: a name the importer may pass to
/// SetDebugLogging, and the category its messages reach the logger with.
#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    /// The category name, passed to the logger as `category` and accepted by `fmi2SetDebugLogging`.
    pub name: &'static str,
    /// The `description` attribute: what the category's messages are.
    pub description: &'static str,
}

/// The whole model description. `guid` is derived, see [`ModelDescription::guid`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// The `modelName` attribute: the model's name for the user (the `modelIdentifier` is in
    /// [`CoSimulation`]).
    pub model_name: String,
    /// The `description` attribute of the model: a summary for the user, also the introduction
    /// of the HTML documentation.
    pub description: String,
    /// The `author` attribute: who wrote the model.
    pub author: String,
    /// The `version` attribute: the version of the model (not of FMI), usually the crate's version.
    pub version: String,
    /// `copyright` attribute; omitted when empty.
    pub copyright: String,
    /// The `license` attribute: the model's license, e.g. an SPDX expression (`MIT OR Apache-2.0`).
    pub license: String,
    /// The `generationTool` attribute: what wrote the description (name and version).
    pub generation_tool: String,
    /// The `<CoSimulation>` element: the model identifier and the capability flags (FMI 3.0 takes
    /// only some of them from here, the rest from [`fmi3::Capabilities`]).
    pub co_simulation: CoSimulation,
    /// The `<LogCategories>` the FMU declares; normally [`LOG_CATEGORIES`].
    pub log_categories: Vec<LogCategory>,
    /// The `<DefaultExperiment>` element: the start, stop and step size an importer uses unless
    /// told otherwise.
    pub default_experiment: DefaultExperiment,
    /// The variable table, in the order of `<ModelVariables>`: a variable's position plus one is
    /// its index in `<ModelStructure>`, so reordering changes the GUID.
    pub variables: Vec<Variable>,
}

/// Errors found when checking a variable table for consistency.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TableError {
    /// Two variables have this name; names must be unique in the whole table, whatever the type.
    #[error("duplicate variable name {0:?}")]
    DuplicateName(String),
    /// Two variables of the same base type have the same value reference, so a get or set
    /// call could not tell them apart.
    #[error("duplicate value reference {vr} ({first} and {second})")]
    DuplicateValueReference {
        /// The shared value reference.
        vr: u32,
        /// The variable that had it first, in table order.
        first: String,
        /// The later variable that has it too.
        second: String,
    },
    /// A Real's unit is not in [`units::UNITS`], or its display unit is not a display unit of
    /// that unit; the XML would name a unit that `<UnitDefinitions>` does not define.
    #[error("unit {unit:?} of {name} has no definition in the unit table")]
    UnknownUnit {
        /// The name of the variable at fault.
        name: String,
        /// The unit or display unit name that is not defined.
        unit: String,
    },
    /// A Real's start value lies outside its `[min, max]`.
    #[error("start value {start} of {name} is outside [{min}, {max}]")]
    StartOutOfRange {
        /// The name of the variable at fault.
        name: String,
        /// Its start value.
        start: f64,
        /// Its lower bound (`-inf` when it has none).
        min: f64,
        /// Its upper bound (`inf` when it has none).
        max: f64,
    },
    /// An Enumeration's start value is the value of none of its type's items.
    #[error("start value {start} of {name} is not an item of {declared_type} ({items})")]
    StartNotAnItem {
        /// The name of the variable at fault.
        name: String,
        /// Its start value.
        start: i32,
        /// The name of its declared type.
        declared_type: String,
        /// The type's items as [`EnumerationType::item_list`] writes them ("0 none, 1 sine").
        items: String,
    },
    /// Two variables use a declared type of the same name with different items or
    /// description; the XML has one `<SimpleType>` per name, so one of them would be wrong.
    #[error("{name} declares the type {declared_type} differently from an earlier variable")]
    ConflictingType {
        /// The later variable, whose type differs from the first use.
        name: String,
        /// The name of the type.
        declared_type: String,
    },
    /// A dependency that FMI 2.0 section 3.4.8 does not allow: on a variable that is not a
    /// known at that point (at communication points only inputs, in initialization mode also
    /// `exact` parameters), on no variable at all, or declared by a variable that is not an
    /// output.
    #[error("{name} declares a dependency on {known}, which is not a known there ({why})")]
    BadDependency {
        /// The variable declaring the dependency.
        name: String,
        /// The name of the known it declares (`-` when the declaring variable is the fault).
        known: String,
        /// Which rule the dependency breaks.
        why: &'static str,
    },
}

fn fmt_real(v: f64) -> String {
    // Rust's shortest round-trip formatting: parsing the text gives back the same f64.
    if v.is_infinite() {
        if v > 0.0 {
            "INF".into()
        } else {
            "-INF".into()
        }
    } else {
        format!("{v:?}")
    }
}

impl ModelDescription {
    /// Checks names and value references are unique, every unit is defined and every start
    /// value lies in its range. The FMU crates call this from a test; the writer does not
    /// need it to succeed.
    pub fn check(&self) -> Result<(), TableError> {
        let mut names = std::collections::HashMap::new();
        let mut vrs: std::collections::HashMap<(BaseType, u32), &str> = std::collections::HashMap::new();
        for v in &self.variables {
            if names.insert(v.name.as_str(), ()).is_some() {
                return Err(TableError::DuplicateName(v.name.clone()));
            }
            if let Some(first) = vrs.insert((v.base_type(), v.value_reference), &v.name) {
                return Err(TableError::DuplicateValueReference {
                    vr: v.value_reference,
                    first: first.to_string(),
                    second: v.name.clone(),
                });
            }
            if let Kind::Real { unit, display_unit, min, max, start } = &v.kind {
                if let Some(u) = unit {
                    if units::lookup(u).is_none() {
                        return Err(TableError::UnknownUnit { name: v.name.clone(), unit: u.to_string() });
                    }
                }
                if let Some(d) = display_unit {
                    let declared = unit.and_then(units::lookup).is_some_and(|u| u.display.iter().any(|x| x.name == *d));
                    if !declared {
                        return Err(TableError::UnknownUnit { name: v.name.clone(), unit: d.to_string() });
                    }
                }
                if let Some(s) = start {
                    let (lo, hi) = (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY));
                    if !(lo..=hi).contains(s) {
                        return Err(TableError::StartOutOfRange { name: v.name.clone(), start: *s, min: lo, max: hi });
                    }
                }
            }
            if let Kind::Enumeration { declared_type, .. } = &v.kind {
                // The writer emits one SimpleType per name: all uses must agree.
                if self.declared_types().iter().any(|t| t.name == declared_type.name && *t != declared_type) {
                    return Err(TableError::ConflictingType {
                        name: v.name.clone(),
                        declared_type: declared_type.name.clone(),
                    });
                }
            }
            if let Kind::Enumeration { declared_type, start: Some(s) } = &v.kind {
                if declared_type.item(*s).is_none() {
                    return Err(TableError::StartNotAnItem {
                        name: v.name.clone(),
                        start: *s,
                        declared_type: declared_type.name.clone(),
                        items: declared_type.item_list(),
                    });
                }
            }
            self.check_dependencies(v)?;
        }
        Ok(())
    }

    /// The knowns of FMI 2.0 section 3.4.8: at communication points the inputs; in
    /// initialization mode also the parameters with initial = exact.
    fn check_dependencies(&self, v: &Variable) -> Result<(), TableError> {
        let d = &v.dependencies;
        let bad = |known: &str, why| TableError::BadDependency { name: v.name.clone(), known: known.to_string(), why };
        if v.causality != Causality::Output && (d.at_communication_points.is_some() || d.at_initialization.is_some()) {
            return Err(bad("-", "only outputs declare dependencies here"));
        }
        let find = |known: &str| self.variables.iter().find(|k| k.name == known);
        for dep in d.at_communication_points.iter().flatten() {
            match find(&dep.known) {
                Some(k) if k.causality == Causality::Input => {}
                Some(_) => return Err(bad(&dep.known, "at communication points only inputs are knowns")),
                None => return Err(bad(&dep.known, "no such variable")),
            }
        }
        for dep in d.at_initialization.iter().flatten() {
            match find(&dep.known) {
                Some(k) if k.causality == Causality::Input || k.initial == Some(Initial::Exact) => {}
                Some(_) => {
                    return Err(bad(&dep.known, "in initialization mode only inputs and exact parameters are knowns"))
                }
                None => return Err(bad(&dep.known, "no such variable")),
            }
        }
        Ok(())
    }

    /// The declared Enumeration types, in first-use order, without duplicates.
    pub fn declared_types(&self) -> Vec<&EnumerationType> {
        let mut out: Vec<&EnumerationType> = Vec::new();
        for v in &self.variables {
            if let Kind::Enumeration { declared_type, .. } = &v.kind {
                if !out.iter().any(|t| t.name == declared_type.name) {
                    out.push(declared_type);
                }
            }
        }
        out
    }

    /// The `dependencies` and `dependenciesKind` attribute values: 1-based indices of the
    /// knowns in increasing order (as the standard asks), with their kinds in the same order.
    /// A known missing from the table (which `check()` reports) is left out.
    fn dependency_lists(&self, deps: &[Dependency]) -> (String, String) {
        let mut pairs: Vec<(usize, DependencyKind)> = deps
            .iter()
            .filter_map(|d| self.variables.iter().position(|v| v.name == d.known).map(|i| (i + 1, d.kind)))
            .collect();
        pairs.sort_by_key(|p| p.0);
        let on = pairs.iter().map(|p| p.0.to_string()).collect::<Vec<_>>().join(" ");
        let kinds = pairs.iter().map(|p| p.1.as_str()).collect::<Vec<_>>().join(" ");
        (on, kinds)
    }

    /// Units used by the variables, in first-use order, without duplicates.
    pub fn used_units(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = Vec::new();
        for v in &self.variables {
            if let Some(u) = v.unit() {
                if !out.contains(&u) {
                    out.push(u);
                }
            }
        }
        out
    }

    /// 1-based indices (as ModelStructure counts them) of the outputs.
    pub fn output_indices(&self) -> Vec<usize> {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, _)| i + 1)
            .collect()
    }

    /// 1-based indices of the InitialUnknowns: in Co-Simulation these are the outputs with
    /// initial approx or calculated and the calculated parameters.
    pub fn initial_unknown_indices(&self) -> Vec<usize> {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| {
                (v.causality == Causality::Output && v.initial != Some(Initial::Exact))
                    || v.causality == Causality::CalculatedParameter
            })
            .map(|(i, _)| i + 1)
            .collect()
    }

    /// The GUID: a UUID-shaped SHA-256 digest of the XML written without the guid and the
    /// generationDateAndTime attributes. Any change to the interface changes the GUID, the
    /// same description always gives the same GUID (no clock, no randomness), and a packager
    /// may add the date later without touching the GUID compiled into the binary.
    pub fn guid(&self) -> String {
        digest_token(&self.write_xml(None, None))
    }

    /// The complete modelDescription.xml text, GUID included, without generationDateAndTime
    /// (so the committed copy stays stable from build to build).
    pub fn to_xml(&self) -> String {
        self.to_xml_with_generation_date(None)
    }

    /// The same text with `generationDateAndTime` (xs:dateTime, e.g. "2026-12-14T10:00:00Z")
    /// when given: the hook for a packager that stamps the archive with the commit date. The
    /// result equals [`insert_generation_date_and_time`] applied to [`Self::to_xml`].
    pub fn to_xml_with_generation_date(&self, generation_date_and_time: Option<&str>) -> String {
        let guid = self.guid();
        self.write_xml(Some(&guid), generation_date_and_time)
    }

    /// `<UnitDefinitions>`: the same element in FMI 2.0 and 3.0.
    pub(crate) fn write_unit_definitions(&self, w: &mut Writer<Vec<u8>>) {
        let io = "writing XML into memory";
        let used = self.used_units();
        if !used.is_empty() {
            w.write_event(Event::Start(BytesStart::new("UnitDefinitions"))).expect(io);
            for name in &used {
                let mut u = BytesStart::new("Unit");
                u.push_attribute(("name", *name));
                w.write_event(Event::Start(u)).expect(io);
                // The unit table is checked by `check()`; an unknown unit is written without
                // a BaseUnit so the XML stays valid.
                if let Some(def) = units::lookup(name) {
                    let mut bu = BytesStart::new("BaseUnit");
                    for (attr, exp) in def.exponents() {
                        bu.push_attribute((attr, exp.to_string().as_str()));
                    }
                    w.write_event(Event::Empty(bu)).expect(io);
                    for d in def.display {
                        let mut du = BytesStart::new("DisplayUnit");
                        du.push_attribute(("name", d.name));
                        du.push_attribute(("factor", fmt_real(d.factor).as_str()));
                        w.write_event(Event::Empty(du)).expect(io);
                    }
                }
                w.write_event(Event::End(BytesEnd::new("Unit"))).expect(io);
            }
            w.write_event(Event::End(BytesEnd::new("UnitDefinitions"))).expect(io);
        }
    }

    /// `<LogCategories>`: the same element in FMI 2.0 and 3.0.
    pub(crate) fn write_log_categories(&self, w: &mut Writer<Vec<u8>>) {
        let io = "writing XML into memory";
        if !self.log_categories.is_empty() {
            w.write_event(Event::Start(BytesStart::new("LogCategories"))).expect(io);
            for c in &self.log_categories {
                let mut e = BytesStart::new("Category");
                e.push_attribute(("name", c.name));
                e.push_attribute(("description", c.description));
                w.write_event(Event::Empty(e)).expect(io);
            }
            w.write_event(Event::End(BytesEnd::new("LogCategories"))).expect(io);
        }
    }

    /// `<DefaultExperiment>`: the same element in FMI 2.0 and 3.0.
    pub(crate) fn write_default_experiment(&self, w: &mut Writer<Vec<u8>>) {
        let io = "writing XML into memory";
        let de = &self.default_experiment;
        let mut e = BytesStart::new("DefaultExperiment");
        e.push_attribute(("startTime", fmt_real(de.start_time).as_str()));
        e.push_attribute(("stopTime", fmt_real(de.stop_time).as_str()));
        if let Some(t) = de.tolerance {
            e.push_attribute(("tolerance", fmt_real(t).as_str()));
        }
        e.push_attribute(("stepSize", fmt_real(de.step_size).as_str()));
        w.write_event(Event::Empty(e)).expect(io);
    }

    /// `<fmiModelDescription>` with the attributes both versions have, in the order both XSDs
    /// give them; `id` is the version's identity attribute (FMI 2 `guid`, FMI 3
    /// `instantiationToken`) when written.
    pub(crate) fn root_element(
        &self,
        fmi_version: &str,
        id: Option<(&str, &str)>,
        generation_date_and_time: Option<&str>,
    ) -> BytesStart<'static> {
        let mut root = BytesStart::new("fmiModelDescription");
        root.push_attribute(("fmiVersion", fmi_version));
        root.push_attribute(("modelName", self.model_name.as_str()));
        if let Some(id) = id {
            root.push_attribute(id);
        }
        root.push_attribute(("description", self.description.as_str()));
        root.push_attribute(("author", self.author.as_str()));
        root.push_attribute(("version", self.version.as_str()));
        if !self.copyright.is_empty() {
            root.push_attribute(("copyright", self.copyright.as_str()));
        }
        root.push_attribute(("license", self.license.as_str()));
        root.push_attribute(("generationTool", self.generation_tool.as_str()));
        if let Some(d) = generation_date_and_time {
            root.push_attribute((GENERATION_DATE_AND_TIME, d));
        }
        root.push_attribute(("variableNamingConvention", "structured"));
        root
    }

    /// The `<Item>`s of a declared Enumeration type: the same element in FMI 2.0 and 3.0.
    pub(crate) fn write_enumeration_items(w: &mut Writer<Vec<u8>>, t: &EnumerationType) {
        for i in &t.items {
            let mut it = BytesStart::new("Item");
            it.push_attribute(("name", i.name.as_str()));
            it.push_attribute(("value", i.value.to_string().as_str()));
            if !i.description.is_empty() {
                it.push_attribute(("description", i.description.as_str()));
            }
            w.write_event(Event::Empty(it)).expect("writing XML into memory");
        }
    }

    fn write_xml(&self, guid: Option<&str>, generation_date_and_time: Option<&str>) -> String {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        // Writing into a Vec cannot fail; the expect documents that.
        let io = "writing XML into memory";
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).expect(io);

        let mut root = self.root_element("2.0", guid.map(|g| ("guid", g)), generation_date_and_time);
        root.push_attribute(("numberOfEventIndicators", "0"));
        w.write_event(Event::Start(root)).expect(io);

        // XSD order: ModelExchange?, CoSimulation?, UnitDefinitions?, TypeDefinitions?,
        // LogCategories?, DefaultExperiment?, VendorAnnotations?, ModelVariables, ModelStructure.
        let cs = &self.co_simulation;
        let b = |x: bool| if x { "true" } else { "false" };
        let mut e = BytesStart::new("CoSimulation");
        e.push_attribute(("modelIdentifier", cs.model_identifier.as_str()));
        e.push_attribute(("needsExecutionTool", b(cs.needs_execution_tool)));
        e.push_attribute(("canHandleVariableCommunicationStepSize", b(cs.can_handle_variable_communication_step_size)));
        e.push_attribute(("canInterpolateInputs", b(cs.can_interpolate_inputs)));
        e.push_attribute(("maxOutputDerivativeOrder", cs.max_output_derivative_order.to_string().as_str()));
        e.push_attribute(("canRunAsynchronuously", b(cs.can_run_asynchronuously)));
        e.push_attribute(("canBeInstantiatedOnlyOncePerProcess", b(cs.can_be_instantiated_only_once_per_process)));
        e.push_attribute(("canNotUseMemoryManagementFunctions", b(cs.can_not_use_memory_management_functions)));
        e.push_attribute(("canGetAndSetFMUstate", b(cs.can_get_and_set_fmu_state)));
        e.push_attribute(("canSerializeFMUstate", b(cs.can_serialize_fmu_state)));
        e.push_attribute(("providesDirectionalDerivative", b(cs.provides_directional_derivative)));
        w.write_event(Event::Empty(e)).expect(io);

        self.write_unit_definitions(&mut w);

        let types = self.declared_types();
        if !types.is_empty() {
            w.write_event(Event::Start(BytesStart::new("TypeDefinitions"))).expect(io);
            for t in types {
                let mut st = BytesStart::new("SimpleType");
                st.push_attribute(("name", t.name.as_str()));
                if !t.description.is_empty() {
                    st.push_attribute(("description", t.description.as_str()));
                }
                w.write_event(Event::Start(st)).expect(io);
                w.write_event(Event::Start(BytesStart::new("Enumeration"))).expect(io);
                Self::write_enumeration_items(&mut w, t);
                w.write_event(Event::End(BytesEnd::new("Enumeration"))).expect(io);
                w.write_event(Event::End(BytesEnd::new("SimpleType"))).expect(io);
            }
            w.write_event(Event::End(BytesEnd::new("TypeDefinitions"))).expect(io);
        }

        self.write_log_categories(&mut w);
        self.write_default_experiment(&mut w);

        w.write_event(Event::Start(BytesStart::new("ModelVariables"))).expect(io);
        for (i, v) in self.variables.iter().enumerate() {
            w.write_event(Event::Comment(quick_xml::events::BytesText::new(&format!(" Index {} ", i + 1)))).expect(io);
            let mut sv = BytesStart::new("ScalarVariable");
            push_variable_attributes(&mut sv, v);
            if let Some(init) = v.initial {
                sv.push_attribute(("initial", init.as_str()));
            }
            w.write_event(Event::Start(sv)).expect(io);
            let element = match &v.kind {
                Kind::Real { .. } => "Real",
                Kind::Integer { .. } => "Integer",
                Kind::Boolean { .. } => "Boolean",
                Kind::Enumeration { .. } => "Enumeration",
                Kind::String { .. } => "String",
            };
            let mut t = BytesStart::new(element);
            // FMI 2.0 gives a String's start value as an attribute like the others.
            if let Some(s) = push_type_attributes(&mut t, &v.kind) {
                t.push_attribute(("start", s));
            }
            w.write_event(Event::Empty(t)).expect(io);
            w.write_event(Event::End(BytesEnd::new("ScalarVariable"))).expect(io);
        }
        w.write_event(Event::End(BytesEnd::new("ModelVariables"))).expect(io);

        // ModelStructure order: Outputs?, Derivatives?, InitialUnknowns?
        w.write_event(Event::Start(BytesStart::new("ModelStructure"))).expect(io);
        let lists: [(&str, Vec<usize>, DependencyList); 2] = [
            ("Outputs", self.output_indices(), |d| &d.at_communication_points),
            ("InitialUnknowns", self.initial_unknown_indices(), |d| &d.at_initialization),
        ];
        for (tag, indices, pick) in lists {
            if indices.is_empty() {
                continue;
            }
            w.write_event(Event::Start(BytesStart::new(tag))).expect(io);
            for i in indices {
                let mut u = BytesStart::new("Unknown");
                u.push_attribute(("index", i.to_string().as_str()));
                if let Some(deps) = pick(&self.variables[i - 1].dependencies) {
                    let (on, kinds) = self.dependency_lists(deps);
                    u.push_attribute(("dependencies", on.as_str()));
                    u.push_attribute(("dependenciesKind", kinds.as_str()));
                }
                w.write_event(Event::Empty(u)).expect(io);
            }
            w.write_event(Event::End(BytesEnd::new(tag))).expect(io);
        }
        w.write_event(Event::End(BytesEnd::new("ModelStructure"))).expect(io);
        w.write_event(Event::End(BytesEnd::new("fmiModelDescription"))).expect(io);
        let mut s = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }
}

/// The attributes both versions give every variable first, in their XSDs' order: name, value
/// reference, description, causality, variability.
pub(crate) fn push_variable_attributes(e: &mut BytesStart, v: &Variable) {
    e.push_attribute(("name", v.name.as_str()));
    e.push_attribute(("valueReference", v.value_reference.to_string().as_str()));
    e.push_attribute(("description", v.description.as_str()));
    e.push_attribute(("causality", v.causality.as_str()));
    e.push_attribute(("variability", v.variability.as_str()));
}

/// The type's attributes, the same in both versions (unit, display unit, range, start, the
/// declared type of an Enumeration); a String's start value is returned instead, as the
/// versions write it differently.
pub(crate) fn push_type_attributes<'k>(e: &mut BytesStart, kind: &'k Kind) -> Option<&'k str> {
    let b = |x: bool| if x { "true" } else { "false" };
    match kind {
        Kind::Real { unit, display_unit, min, max, start } => {
            if let Some(u) = unit {
                e.push_attribute(("unit", *u));
            }
            if let Some(d) = display_unit {
                e.push_attribute(("displayUnit", *d));
            }
            for (a, x) in [("min", min), ("max", max), ("start", start)] {
                if let Some(x) = x {
                    e.push_attribute((a, fmt_real(*x).as_str()));
                }
            }
        }
        Kind::Integer { min, max, start } => {
            for (a, x) in [("min", min), ("max", max), ("start", start)] {
                if let Some(x) = x {
                    e.push_attribute((a, x.to_string().as_str()));
                }
            }
        }
        Kind::Boolean { start } => {
            if let Some(s) = start {
                e.push_attribute(("start", b(*s)));
            }
        }
        Kind::Enumeration { declared_type, start } => {
            e.push_attribute(("declaredType", declared_type.name.as_str()));
            if let Some(s) = start {
                e.push_attribute(("start", s.to_string().as_str()));
            }
        }
        Kind::String { start } => return start.as_deref(),
    }
    None
}

/// A UUID-shaped SHA-256 digest of a description's text: the FMI 2 GUID and the FMI 3
/// instantiation token.
fn digest_token(xml: &str) -> String {
    let d = Sha256::digest(xml.as_bytes());
    let h: String = d.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}

/// Standard log categories of every FMU built on `fmi2-cs`. Their names are the ones the
/// layer passes to the logger; keep both in sync through this table.
pub const LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory { name: "logStatusError", description: "Errors: illegal calls, invalid arguments, rejected values" },
    LogCategory { name: "logStatusFatal", description: "Fatal errors: internal failures (a caught panic)" },
    LogCategory { name: "logStatusWarning", description: "Warnings" },
    LogCategory { name: "logCalls", description: "Trace of the fmi2 calls (debug)" },
    LogCategory { name: "logModel", description: "Model events: initialization, reset, state restore (debug)" },
];

/// The attribute a packager adds at packaging time (see [`insert_generation_date_and_time`]).
pub const GENERATION_DATE_AND_TIME: &str = "generationDateAndTime";

/// Adds `generationDateAndTime="<date>"` to a modelDescription.xml text written by this crate
/// (after `generationTool`, where the writer puts it), e.g. the commit date at packaging time,
/// so that the committed XML stays free of dates. The GUID does not cover the date, so the
/// binary's GUID still matches. `date` must be an xs:dateTime in UTC, "YYYY-MM-DDThh:mm:ssZ".
pub fn insert_generation_date_and_time(xml: &str, date: &str) -> Result<String, String> {
    let shape_ok = date.len() == 20
        && date.bytes().enumerate().all(|(i, c)| match i {
            4 | 7 => c == b'-',
            10 => c == b'T',
            13 | 16 => c == b':',
            19 => c == b'Z',
            _ => c.is_ascii_digit(),
        });
    if !shape_ok {
        return Err(format!("generationDateAndTime {date:?} is not of the form YYYY-MM-DDThh:mm:ssZ"));
    }
    if xml.contains(&format!(" {GENERATION_DATE_AND_TIME}=")) {
        return Err(format!("the modelDescription already has a {GENERATION_DATE_AND_TIME} attribute"));
    }
    let tool = xml.find(" generationTool=\"").ok_or("the modelDescription has no generationTool attribute")?;
    let value_start = tool + " generationTool=\"".len();
    let end = value_start + xml[value_start..].find('"').ok_or("unterminated generationTool attribute")? + 1;
    Ok(format!("{} {GENERATION_DATE_AND_TIME}=\"{date}\"{}", &xml[..end], &xml[end..]))
}

/// Compares a generated text with its committed copy. With the environment variable
/// `UPDATE_GENERATED=1` the committed file is rewritten instead; otherwise a difference is
/// an error that says how to refresh it. Used by the FMU crates' freshness tests.
pub fn check_generated(path: &std::path::Path, generated: &str) -> Result<(), String> {
    if std::env::var("UPDATE_GENERATED").as_deref() == Ok("1") {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        std::fs::write(path, generated).map_err(|e| format!("{}: {e}", path.display()))?;
        return Ok(());
    }
    let committed = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: {e} (run the test with UPDATE_GENERATED=1 to create it)", path.display()))?;
    if committed != generated {
        return Err(format!(
            "{} is stale: it differs from what the variable table generates; \
             rerun the test with UPDATE_GENERATED=1 and commit the result",
            path.display()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ModelDescription {
        ModelDescription {
            model_name: "m".into(),
            description: "d".into(),
            author: "a".into(),
            version: "1".into(),
            copyright: "c".into(),
            license: "MIT".into(),
            generation_tool: "t".into(),
            co_simulation: CoSimulation::fmi2_cs("m"),
            log_categories: LOG_CATEGORIES.to_vec(),
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, tolerance: None, step_size: 1e-3 },
            variables: vec![
                Variable::real_input("u.x", 1, Some("rad"), "in", 0.0),
                Variable::real_output("y", 2, Some("N.m"), "out"),
                Variable::real_parameter("p", 3, Variability::Fixed, None, "gain", 2.0, 0.0, 10.0),
                Variable::boolean_parameter("b", 1, Variability::Fixed, "flag", true),
                Variable::integer_parameter("n", 4, Variability::Fixed, "count", 4, 1, 16),
                Variable::enumeration_parameter("e", 5, Variability::Fixed, "choice", mode_type(), 0),
                Variable::real_output("z", 6, None, "state").with_dependencies(Dependencies::none()),
            ],
        }
    }

    fn mode_type() -> EnumerationType {
        let item =
            |name: &str, value| EnumerationItem { name: name.into(), value, description: format!("mode {name}") };
        EnumerationType { name: "Mode".into(), description: "modes".into(), items: vec![item("off", 0), item("on", 3)] }
    }

    #[test]
    fn model_structure_writes_declared_dependencies_only() {
        let mut m = sample();
        // y: undeclared (depends on every known); z: depends on nothing.
        let x = m.to_xml();
        assert!(x.contains(r#"<Unknown index="2"/>"#), "{x}");
        assert!(x.contains(r#"<Unknown index="7" dependencies="" dependenciesKind=""/>"#), "{x}");
        // Knowns are written as increasing indices, kinds in the same order.
        m.variables[1].dependencies = Dependencies {
            at_communication_points: Some(vec![Dependency { known: "u.x".into(), kind: DependencyKind::Constant }]),
            at_initialization: Some(vec![
                Dependency { known: "p".into(), kind: DependencyKind::Dependent },
                Dependency { known: "u.x".into(), kind: DependencyKind::Fixed },
            ]),
        };
        m.check().unwrap();
        let x = m.to_xml();
        let outputs = &x[x.find("<Outputs>").unwrap()..x.find("</Outputs>").unwrap()];
        assert!(outputs.contains(r#"<Unknown index="2" dependencies="1" dependenciesKind="constant"/>"#), "{outputs}");
        let initial = &x[x.find("<InitialUnknowns>").unwrap()..];
        assert!(
            initial.contains(r#"<Unknown index="2" dependencies="1 3" dependenciesKind="fixed dependent"/>"#),
            "{initial}"
        );
    }

    #[test]
    fn check_refuses_dependencies_on_what_is_not_a_known() {
        let with = |on: &str, initial: bool| {
            let mut m = sample();
            let deps = Some(vec![Dependency { known: on.into(), kind: DependencyKind::Dependent }]);
            m.variables[1].dependencies = if initial {
                Dependencies { at_initialization: deps, ..Default::default() }
            } else {
                Dependencies { at_communication_points: deps, ..Default::default() }
            };
            m.check()
        };
        assert_eq!(with("u.x", false), Ok(()));
        // A parameter is a known only in initialization mode, an output never.
        assert!(matches!(with("p", false), Err(TableError::BadDependency { .. })));
        assert_eq!(with("p", true), Ok(()));
        assert!(matches!(with("z", true), Err(TableError::BadDependency { .. })));
        assert!(matches!(with("nothing", false), Err(TableError::BadDependency { .. })));
        let mut m = sample();
        m.variables[2].dependencies = Dependencies::none();
        assert!(matches!(m.check(), Err(TableError::BadDependency { .. })), "only outputs declare dependencies");
    }

    #[test]
    fn integers_and_enumerations() {
        let x = sample().to_xml();
        assert!(x.contains(r#"<Integer min="1" max="16" start="4"/>"#), "{x}");
        assert!(x.contains(r#"<Enumeration declaredType="Mode" start="0"/>"#), "{x}");
        let pos = |s: &str| x.find(s).unwrap_or_else(|| panic!("{s} missing"));
        assert!(pos("<UnitDefinitions") < pos("<TypeDefinitions") && pos("<TypeDefinitions") < pos("<LogCategories"));
        assert!(x.contains(r#"<SimpleType name="Mode" description="modes">"#), "{x}");
        assert!(x.contains(r#"<Item name="on" value="3" description="mode on"/>"#), "{x}");
        assert_eq!(x.matches("<SimpleType").count(), 1);
        let e = &sample().variables[4];
        assert_eq!(e.base_type(), BaseType::Integer, "enumerations use the Integer functions");
        let mut m = sample();
        m.variables[4] = Variable::enumeration_parameter("e", 5, Variability::Fixed, "choice", mode_type(), 2);
        let err = m.check().unwrap_err();
        assert!(matches!(err, TableError::StartNotAnItem { .. }), "{err}");
        assert!(err.to_string().contains("0 off, 3 on"), "{err}");
        let mut m = sample();
        let mut other = mode_type();
        other.items.pop();
        m.variables.push(Variable::enumeration_parameter("e2", 7, Variability::Fixed, "other", other, 0));
        assert!(matches!(m.check(), Err(TableError::ConflictingType { .. })));
        let html = crate::html::render(&sample(), &[]);
        assert!(html.contains("<h2>Type Mode</h2>") && html.contains("<td>0 (off)</td>"), "{html}");
    }

    #[test]
    fn generation_date_is_a_hook_outside_the_guid() {
        let m = sample();
        let date = "2026-12-14T10:20:30Z";
        let dated = m.to_xml_with_generation_date(Some(date));
        assert_eq!(insert_generation_date_and_time(&m.to_xml(), date).unwrap(), dated);
        assert!(
            dated.contains(
                r#"generationTool="t" generationDateAndTime="2026-12-14T10:20:30Z" variableNamingConvention"#
            ),
            "{dated}"
        );
        assert!(dated.contains(&m.guid()), "the date does not change the GUID");
        assert!(!m.to_xml().contains("generationDateAndTime"));
        assert!(insert_generation_date_and_time(&m.to_xml(), "2026-12-14").is_err());
        assert!(insert_generation_date_and_time(&dated, date).is_err(), "a second date is refused");
        assert!(m.to_xml().contains(r#"version="1" copyright="c" license="MIT""#));
    }

    #[test]
    fn guid_is_deterministic_and_changes_with_the_table() {
        let a = sample();
        assert_eq!(a.guid(), sample().guid());
        assert_eq!(a.guid().len(), 38);
        let mut b = sample();
        b.variables[2].description = "other".into();
        assert_ne!(a.guid(), b.guid());
        assert!(a.to_xml().contains(&a.guid()));
    }

    #[test]
    fn xml_has_xsd_order_and_structure() {
        let x = sample().to_xml();
        let pos = |s: &str| x.find(s).unwrap_or_else(|| panic!("{s} missing"));
        assert!(pos("<CoSimulation") < pos("<UnitDefinitions"));
        assert!(pos("<UnitDefinitions") < pos("<LogCategories"));
        assert!(pos("<LogCategories") < pos("<DefaultExperiment"));
        assert!(pos("<DefaultExperiment") < pos("<ModelVariables"));
        assert!(pos("<ModelVariables") < pos("<ModelStructure"));
        assert!(pos("<Outputs>") < pos("<InitialUnknowns>"));
        assert!(x.contains(r#"<DisplayUnit name="deg""#));
        assert!(x.contains(r#"<Unknown index="2"/>"#));
    }

    #[test]
    fn check_finds_errors() {
        assert_eq!(sample().check(), Ok(()));
        let mut m = sample();
        m.variables[1].value_reference = 1;
        assert!(matches!(m.check(), Err(TableError::DuplicateValueReference { .. })));
        let mut m = sample();
        m.variables[2] = Variable::real_parameter("p", 3, Variability::Fixed, Some("furlong"), "x", 20.0, 0.0, 10.0);
        assert!(matches!(m.check(), Err(TableError::UnknownUnit { .. })));
        let mut m = sample();
        m.variables[2] = Variable::real_parameter("p", 3, Variability::Fixed, None, "x", 20.0, 0.0, 10.0);
        assert!(matches!(m.check(), Err(TableError::StartOutOfRange { .. })));
    }

    #[test]
    fn reals_round_trip_through_text() {
        for v in [0.1, 1e-4, 57.29577951308232, 1e5, -3.0, 2.5e-10] {
            assert_eq!(fmt_real(v).parse::<f64>().unwrap(), v);
        }
    }
}
