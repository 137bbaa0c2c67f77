//! The system as an SSP 1.0 package: `ema_system.ssp`, the EMA, its monitor and (when it is
//! packaged) the health FMU wired together, with the parameter set of the paper's Fig. 18 case
//! and a default experiment.
//!
//! This module owns:
//! - reading what an FMU declares (variables, base types, units) from its `modelDescription.xml`
//!   ([`Description`]), so the connectors are those of the archives actually packaged;
//! - the system definition ([`ema_system`]): components, connections, the parameter set, the
//!   experiment;
//! - the checks that every reference resolves ([`System::check`]): a connection joins an
//!   output connector to an input connector of the same type and unit, a parameter names a
//!   parameter of its component's FMU with the value's type;
//! - the `SystemStructure.ssd` and `.ssv` writers (SSP 1.0 schemas, elements in their
//!   `xs:sequence` order) and the archive, reproducible like the `.fmu` ones (fixed dates,
//!   order and compression).
//!
//! What the two SSP engines the tests use (libcosim, ecos) read decides some choices, because
//! both parse by the literal prefixed names: the prefixes are exactly `ssd:`, `ssc:`, `ssv:`
//! and `osp:`; every connector is typed `ssc:Real`, `ssc:Integer` or `ssc:Boolean` (libcosim
//! aborts on an `ssc:Enumeration` connector); parameter sets are bound per component from a
//! `.ssv` file (neither engine reads system-level bindings with a prefix); the fixed step is
//! given as the OSP annotation libcosim reads (ecos takes it from its caller).
//!
//! The command: both engines ignore FMI 2.0 Enumeration variables altogether (libcosim drops
//! them from the model with a warning, ecos's description reader skips them), so the EMA's
//! `command.builtin` cannot be set through either, and nothing in the system outputs a
//! command. `command.position` and `load.torque` of each component are therefore connectors
//! the host drives (libcosim: an override manipulator; ecos: `set_real`), the same value into
//! every component, which is what "shared by the EMA and the monitor" means here. SSP's
//! system-level input connectors would say this in the file, but neither engine accepts a
//! connection without a `startElement`.

use std::collections::BTreeSet;
use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context, Result};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::{Reader, Writer};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The package's file name in the output folder.
pub const SSP_FILE: &str = "ema_system.ssp";
/// The system structure description at the archive's root (the name both engines look for).
pub const SSD_FILE: &str = "SystemStructure.ssd";
/// The name of the Fig. 18 parameter set (the name ecos selects it by at initialisation;
/// libcosim applies a component's first set by default).
pub const FIG18_SET: &str = "fig18";
/// The fixed communication step of the default experiment \[s\]: the step every test of the
/// repository runs with.
pub const STEP: f64 = 1e-4;
/// The default experiment's stop time \[s\]: the duration of the standard sine command
/// (`ema_physics::command::StandardCommand::Sine`), the command the paper's correlation
/// coefficients of Fig. 18 are computed on.
pub const STOP: f64 = 0.21;

/// The faults of the paper's Fig. 18 case (section 6): "a friction torque equal to four times
/// the nominal value (4 NC), a 4% of the coil fault ratio and a rotor static eccentricity
/// ratio equal to 0.05". The coil short is put in phase a; the other faults stay nominal.
pub const FIG18: [(&str, f64); 3] =
    [("fault.friction_factor", 4.0), ("fault.coil_short_a", 0.04), ("fault.eccentricity", 0.05)];

/// The six signals both actuator models output, same names and meaning in both (README,
/// "FMU interface").
pub const COMMON_SIGNALS: [&str; 6] =
    ["user.position", "user.velocity", "motor.position", "motor.velocity", "motor.torque", "control.current_reference"];

/// An FMI 2.0 base type, as the variable's type element names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    /// `<Real>`: `ssc:Real`.
    Real,
    /// `<Integer>`: `ssc:Integer`.
    Integer,
    /// `<Boolean>`: `ssc:Boolean`.
    Boolean,
    /// `<String>`: `ssc:String`.
    String,
    /// `<Enumeration>`: no connector (see the module comment).
    Enumeration,
}

impl BaseType {
    fn from_element(name: &[u8]) -> Option<BaseType> {
        Some(match name {
            b"Real" => BaseType::Real,
            b"Integer" => BaseType::Integer,
            b"Boolean" => BaseType::Boolean,
            b"String" => BaseType::String,
            b"Enumeration" => BaseType::Enumeration,
            _ => return None,
        })
    }

    /// The element name in the SSP namespaces (`ssc:<name>`, `ssv:<name>`).
    pub fn ssp_name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
            BaseType::Enumeration => "Enumeration",
        }
    }
}

/// One scalar variable of an FMU, as far as the system needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The variable's name (structured naming, e.g. `user.position`).
    pub name: String,
    /// FMI 2.0 causality (`local` when the attribute is absent, as the standard defaults it).
    pub causality: String,
    /// FMI 2.0 variability (`continuous` when absent).
    pub variability: String,
    /// The base type.
    pub base: BaseType,
    /// The unit of a Real variable, if it declares one.
    pub unit: Option<String>,
}

/// A unit definition: its name and the `BaseUnit` exponents, factor and offset, as attribute
/// pairs in the order the description writes them (FMI 2.0 and SSP 1.0 use the same names).
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The unit's name, e.g. `N.m`.
    pub name: String,
    /// The `BaseUnit` attributes, e.g. `[("kg", "1"), ("m", "2"), ("s", "-2")]`.
    pub base: Vec<(String, String)>,
}

/// What an FMU's `modelDescription.xml` declares that the system uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    /// The scalar variables, in description order.
    pub variables: Vec<Variable>,
    /// The unit definitions.
    pub units: Vec<Unit>,
}

fn attribute(e: &BytesStart, key: &str) -> Result<Option<String>> {
    for a in e.attributes() {
        let a = a.context("malformed attribute")?;
        if a.key.as_ref() == key.as_bytes() {
            return Ok(Some(a.unescape_value().context("malformed attribute value")?.into_owned()));
        }
    }
    Ok(None)
}

fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>> {
    e.attributes()
        .map(|a| {
            let a = a.context("malformed attribute")?;
            let key = String::from_utf8(a.key.as_ref().to_vec()).context("attribute name is not UTF-8")?;
            Ok((key, a.unescape_value().context("malformed attribute value")?.into_owned()))
        })
        .collect()
}

impl Description {
    /// Reads the variables and units of an FMI 2.0 `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Description> {
        let mut reader = Reader::from_str(xml);
        let mut variables = Vec::new();
        let mut units: Vec<Unit> = Vec::new();
        let mut pending: Option<Variable> = None;
        loop {
            let event = reader.read_event().context("modelDescription.xml is not well-formed XML")?;
            let (e, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) if e.name().as_ref() == b"ScalarVariable" => {
                    let v = pending.take().context("</ScalarVariable> without its start")?;
                    ensure!(v.base != BaseType::Enumeration || v.unit.is_none(), "{}: unit on an enumeration", v.name);
                    variables.push(v);
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            match e.name().as_ref() {
                b"Unit" => {
                    units.push(Unit { name: attribute(e, "name")?.context("<Unit> without a name")?, base: Vec::new() })
                }
                b"BaseUnit" => units.last_mut().context("<BaseUnit> outside a <Unit>")?.base = attributes(e)?,
                b"ScalarVariable" => {
                    ensure!(!empty, "a <ScalarVariable/> without its type element");
                    pending = Some(Variable {
                        name: attribute(e, "name")?.context("<ScalarVariable> without a name")?,
                        causality: attribute(e, "causality")?.unwrap_or_else(|| "local".into()),
                        variability: attribute(e, "variability")?.unwrap_or_else(|| "continuous".into()),
                        base: BaseType::Real,
                        unit: None,
                    });
                }
                name => {
                    if let (Some(v), Some(base)) = (pending.as_mut(), BaseType::from_element(name)) {
                        v.base = base;
                        v.unit = attribute(e, "unit")?;
                    }
                }
            }
        }
        ensure!(pending.is_none(), "unterminated <ScalarVariable>");
        ensure!(!variables.is_empty(), "modelDescription.xml declares no variable");
        Ok(Description { variables, units })
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// A connector's kind (SSP 1.0 `kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An FMU input.
    Input,
    /// An FMU output.
    Output,
    /// An FMU parameter (bound by a parameter set).
    Parameter,
}

impl Kind {
    /// The attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
            Kind::Parameter => "parameter",
        }
    }
}

/// A typed connector of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// The FMU variable's name.
    pub name: String,
    /// Input, output or parameter.
    pub kind: Kind,
    /// The type element.
    pub base: BaseType,
    /// The unit (Real only), one of the system's `ssc:Units`.
    pub unit: Option<String>,
}

/// A parameter value of a parameter set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// `ssv:Real`.
    Real(f64),
    /// `ssv:Integer`.
    Integer(i32),
    /// `ssv:Boolean`.
    Boolean(bool),
}

impl Value {
    fn base(self) -> BaseType {
        match self {
            Value::Real(_) => BaseType::Real,
            Value::Integer(_) => BaseType::Integer,
            Value::Boolean(_) => BaseType::Boolean,
        }
    }

    /// The `value` attribute: Reals in Rust's shortest round-trip form (so the engines read
    /// back the same double), Booleans as `true`/`false`.
    fn text(self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
        }
    }
}

/// A parameter set bound to one component, written as its own `.ssv` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    /// The set's name (`ssv:ParameterSet name`).
    pub name: String,
    /// The `.ssv` file's path in the archive, relative to the `.ssd`.
    pub file: String,
    /// The values, by FMU variable name.
    pub parameters: Vec<(String, Value)>,
}

/// One FMU instance of the system.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// The instance name (the engines' `<name>::<variable>` / `<name>.<variable>` prefix).
    pub name: String,
    /// The `.fmu` file's name, stored as `resources/<fmu>`.
    pub fmu: String,
    /// What the FMU declares.
    pub description: Description,
    /// The connectors: every input and output that is not an Enumeration, then the
    /// parameters the component's parameter sets bind.
    pub connectors: Vec<Connector>,
    /// The parameter sets bound to this component.
    pub parameter_sets: Vec<ParameterSet>,
}

impl Component {
    /// A component with a connector for every non-Enumeration input and output of `description`.
    pub fn new(name: &str, fmu: &str, description: Description) -> Component {
        let connectors = description
            .variables
            .iter()
            .filter(|v| v.base != BaseType::Enumeration)
            .filter_map(|v| {
                let kind = match v.causality.as_str() {
                    "input" => Kind::Input,
                    "output" => Kind::Output,
                    _ => return None,
                };
                Some(Connector { name: v.name.clone(), kind, base: v.base, unit: v.unit.clone() })
            })
            .collect();
        Component { name: name.into(), fmu: fmu.into(), description, connectors, parameter_sets: Vec::new() }
    }

    /// Binds a parameter set, adding a parameter connector for each value it sets (that the
    /// FMU has such a parameter is checked by [`System::check`]).
    pub fn bind(&mut self, set: ParameterSet) {
        for (name, value) in &set.parameters {
            if !self.connectors.iter().any(|c| &c.name == name) {
                let unit = self.description.variable(name).and_then(|v| v.unit.clone());
                self.connectors.push(Connector { name: name.clone(), kind: Kind::Parameter, base: value.base(), unit });
            }
        }
        self.parameter_sets.push(set);
    }

    /// The archive path of the component's FMU.
    pub fn source(&self) -> String {
        format!("resources/{}", self.fmu)
    }

    fn connector(&self, name: &str) -> Option<&Connector> {
        self.connectors.iter().find(|c| c.name == name)
    }
}

/// A connection from an output connector to an input connector (SSP 1.0 `ssd:Connection`).
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    /// The source component's name.
    pub start_element: String,
    /// The source connector (an output).
    pub start_connector: String,
    /// The sink component's name.
    pub end_element: String,
    /// The sink connector (an input).
    pub end_connector: String,
}

/// A whole system: what `SystemStructure.ssd` describes.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The SSD's and the system's name.
    pub name: String,
    /// The system's description (says where the command comes from).
    pub description: String,
    /// The FMU instances.
    pub components: Vec<Component>,
    /// Output-to-input connections.
    pub connections: Vec<Connection>,
    /// Default experiment start and stop times \[s\].
    pub start: f64,
    /// See `start`.
    pub stop: f64,
    /// The fixed step of the default experiment \[s\] (OSP annotation).
    pub step: f64,
}

impl System {
    /// The component named `name`.
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// Checks that every reference resolves: unique names, each connector a variable of its
    /// FMU with that causality and type, each connection from an output to an input of the
    /// same type and unit (each input fed at most once), each parameter value a parameter of
    /// its FMU of the value's type, each unit defined, the experiment well ordered.
    pub fn check(&self) -> Result<()> {
        let mut names = BTreeSet::new();
        for c in &self.components {
            ensure!(names.insert(&c.name), "two components named {:?}", c.name);
            check_component(c)?;
        }
        let mut fed = BTreeSet::new();
        for k in &self.connections {
            let end = self.check_connection(k)?;
            ensure!(fed.insert((&k.end_element, &k.end_connector)), "{}.{} is fed twice", k.end_element, end.name);
        }
        ensure!(self.start >= 0.0 && self.stop > self.start, "experiment [{}, {}] s", self.start, self.stop);
        ensure!(self.step > 0.0 && self.step <= self.stop - self.start, "experiment step {} s", self.step);
        Ok(())
    }

    fn check_connection(&self, k: &Connection) -> Result<&Connector> {
        let end_of = |element: &str, connector: &str| -> Result<&Connector> {
            let c = self.component(element).with_context(|| format!("connection names no component {element:?}"))?;
            c.connector(connector).with_context(|| format!("component {element} has no connector {connector:?}"))
        };
        let start = end_of(&k.start_element, &k.start_connector)?;
        let end = end_of(&k.end_element, &k.end_connector)?;
        let what = format!("{}.{} -> {}.{}", k.start_element, start.name, k.end_element, end.name);
        ensure!(start.kind == Kind::Output, "{what}: the start is not an output");
        ensure!(end.kind == Kind::Input, "{what}: the end is not an input");
        ensure!(start.base == end.base, "{what}: {:?} into {:?}", start.base, end.base);
        ensure!(start.unit == end.unit, "{what}: unit {:?} into {:?}", start.unit, end.unit);
        Ok(end)
    }

    /// The units the connectors use, with their definitions from the FMUs (which must agree
    /// where two FMUs define the same unit), in order of first use.
    pub fn units(&self) -> Result<Vec<Unit>> {
        let mut out: Vec<Unit> = Vec::new();
        for c in &self.components {
            for name in c.connectors.iter().filter_map(|k| k.unit.as_ref()) {
                let def = c
                    .description
                    .units
                    .iter()
                    .find(|u| &u.name == name)
                    .with_context(|| format!("{}: unit {name:?} is not defined in {}", c.name, c.fmu))?;
                match out.iter().find(|u| &u.name == name) {
                    Some(seen) => ensure!(seen == def, "unit {name:?} is defined differently in two FMUs"),
                    None => out.push(def.clone()),
                }
            }
        }
        Ok(out)
    }
}

fn check_component(c: &Component) -> Result<()> {
    let mut names = BTreeSet::new();
    for k in &c.connectors {
        ensure!(names.insert(&k.name), "{}: two connectors named {:?}", c.name, k.name);
        let v =
            c.description.variable(&k.name).with_context(|| format!("{}: {} has no {:?}", c.name, c.fmu, k.name))?;
        ensure!(
            v.causality == k.kind.as_str(),
            "{}.{}: causality {} for a {} connector",
            c.name,
            k.name,
            v.causality,
            k.kind.as_str()
        );
        ensure!(
            v.base == k.base && k.base != BaseType::Enumeration,
            "{}.{}: type {:?} for {:?}",
            c.name,
            k.name,
            v.base,
            k.base
        );
        ensure!(v.unit == k.unit, "{}.{}: unit {:?} for {:?}", c.name, k.name, v.unit, k.unit);
    }
    for set in &c.parameter_sets {
        ensure!(set.file.starts_with("resources/") && set.file.ends_with(".ssv"), "parameter file {:?}", set.file);
        for (name, value) in &set.parameters {
            let k = c
                .connector(name)
                .with_context(|| format!("{}: set {} binds {name:?}, not a connector", c.name, set.name))?;
            ensure!(k.kind == Kind::Parameter, "{}.{name}: set {} binds a non-parameter", c.name, set.name);
            let v = c.description.variable(name).with_context(|| format!("{}: no variable {name:?}", c.name))?;
            ensure!(v.variability != "constant", "{}.{name} is a constant", c.name);
            if let Value::Real(x) = value {
                ensure!(x.is_finite(), "{}.{name} = {x}", c.name);
            }
        }
    }
    Ok(())
}

/// SSP 1.0 namespaces, and OSP's for the step annotation.
const NS: [(&str, &str); 4] = [
    ("xmlns:ssd", "http://ssp-standard.org/SSP1/SystemStructureDescription"),
    ("xmlns:ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
    ("xmlns:ssv", "http://ssp-standard.org/SSP1/SystemStructureParameterValues"),
    ("xmlns:osp", "http://opensimulationplatform.com/SSP/OSPAnnotations"),
];

/// An indented XML writer with the declaration written, and the helpers the writers share.
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn new() -> Result<Xml> {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        Ok(Xml(w))
    }

    fn element(name: &str, attrs: &[(&str, &str)]) -> BytesStart<'static> {
        let mut e = BytesStart::new(name.to_string());
        for &a in attrs {
            e.push_attribute(a);
        }
        e
    }

    fn open(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        Ok(self.0.write_event(Event::Start(Xml::element(name, attrs)))?)
    }

    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        Ok(self.0.write_event(Event::Empty(Xml::element(name, attrs)))?)
    }

    fn close(&mut self, name: &str) -> Result<()> {
        Ok(self.0.write_event(Event::End(BytesEnd::new(name.to_string())))?)
    }

    fn finish(self) -> Vec<u8> {
        let mut bytes = self.0.into_inner();
        bytes.push(b'\n');
        bytes
    }
}

/// The `.ssv` file of a parameter set (`SystemStructureParameterValues.xsd`).
pub fn ssv_xml(set: &ParameterSet) -> Result<Vec<u8>> {
    let mut x = Xml::new()?;
    x.open("ssv:ParameterSet", &[NS[2], ("version", "1.0"), ("name", &set.name)])?;
    x.open("ssv:Parameters", &[])?;
    for (name, value) in &set.parameters {
        x.open("ssv:Parameter", &[("name", name)])?;
        x.empty(&format!("ssv:{}", value.base().ssp_name()), &[("value", &value.text())])?;
        x.close("ssv:Parameter")?;
    }
    x.close("ssv:Parameters")?;
    x.close("ssv:ParameterSet")?;
    Ok(x.finish())
}

fn write_component(x: &mut Xml, c: &Component) -> Result<()> {
    let source = c.source();
    x.open("ssd:Component", &[("name", &c.name), ("type", "application/x-fmu-sharedlibrary"), ("source", &source)])?;
    x.open("ssd:Connectors", &[])?;
    for k in &c.connectors {
        x.open("ssd:Connector", &[("name", &k.name), ("kind", k.kind.as_str())])?;
        let ty = format!("ssc:{}", k.base.ssp_name());
        match &k.unit {
            Some(u) => x.empty(&ty, &[("unit", u)])?,
            None => x.empty(&ty, &[])?,
        }
        x.close("ssd:Connector")?;
    }
    x.close("ssd:Connectors")?;
    if !c.parameter_sets.is_empty() {
        x.open("ssd:ParameterBindings", &[])?;
        for set in &c.parameter_sets {
            x.empty("ssd:ParameterBinding", &[("type", "application/x-ssp-parameter-set"), ("source", &set.file)])?;
        }
        x.close("ssd:ParameterBindings")?;
    }
    x.close("ssd:Component")
}

fn write_units(x: &mut Xml, units: &[Unit]) -> Result<()> {
    if units.is_empty() {
        return Ok(());
    }
    x.open("ssd:Units", &[])?;
    for u in units {
        x.open("ssc:Unit", &[("name", &u.name)])?;
        let base: Vec<(&str, &str)> = u.base.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        x.empty("ssc:BaseUnit", &base)?;
        x.close("ssc:Unit")?;
    }
    x.close("ssd:Units")
}

fn write_experiment(x: &mut Xml, s: &System) -> Result<()> {
    let (start, stop, step) = (format!("{:?}", s.start), format!("{:?}", s.stop), format!("{:?}", s.step));
    x.open("ssd:DefaultExperiment", &[("startTime", &start), ("stopTime", &stop)])?;
    x.open("ssd:Annotations", &[])?;
    x.open("ssc:Annotation", &[("type", "com.opensimulationplatform")])?;
    x.open("osp:Algorithm", &[])?;
    x.empty("osp:FixedStepAlgorithm", &[("baseStepSize", &step)])?;
    x.close("osp:Algorithm")?;
    x.close("ssc:Annotation")?;
    x.close("ssd:Annotations")?;
    x.close("ssd:DefaultExperiment")
}

/// The `SystemStructure.ssd` of a checked system (`SystemStructureDescription.xsd`, elements
/// in its sequence order: System, Units, DefaultExperiment). `date` is the
/// `generationDateAndTime` to stamp (the packager's source date, so the file is reproducible).
pub fn ssd_xml(s: &System, date: Option<&str>) -> Result<Vec<u8>> {
    s.check()?;
    let units = s.units()?;
    let tool = format!("fmu-pack {}", env!("CARGO_PKG_VERSION"));
    let mut x = Xml::new()?;
    let mut root: Vec<(&str, &str)> = NS.to_vec();
    root.extend([("version", "1.0"), ("name", s.name.as_str()), ("generationTool", tool.as_str())]);
    if let Some(d) = date {
        root.push(("generationDateAndTime", d));
    }
    x.open("ssd:SystemStructureDescription", &root)?;
    x.open("ssd:System", &[("name", &s.name), ("description", &s.description)])?;
    x.open("ssd:Elements", &[])?;
    for c in &s.components {
        write_component(&mut x, c)?;
    }
    x.close("ssd:Elements")?;
    if !s.connections.is_empty() {
        x.open("ssd:Connections", &[])?;
        for k in &s.connections {
            x.empty(
                "ssd:Connection",
                &[
                    ("startElement", &k.start_element),
                    ("startConnector", &k.start_connector),
                    ("endElement", &k.end_element),
                    ("endConnector", &k.end_connector),
                ],
            )?;
        }
        x.close("ssd:Connections")?;
    }
    x.close("ssd:System")?;
    write_units(&mut x, &units)?;
    write_experiment(&mut x, s)?;
    x.close("ssd:SystemStructureDescription")?;
    Ok(x.finish())
}

/// The `.ssp` archive's bytes: `SystemStructure.ssd`, then `resources/` with each parameter
/// set's `.ssv` and each component's FMU (`fmus`: file name and bytes; one file however many
/// components use it). Fixed dates (1980-01-01), permissions and order, as the `.fmu`
/// archives; the FMUs are stored, not deflated again (they are zip archives already).
pub fn archive(s: &System, date: Option<&str>, fmus: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    let ssd = ssd_xml(s, date)?;
    let base = SimpleFileOptions::default().last_modified_time(DateTime::default()).unix_permissions(0o644);
    let deflated = base.compression_method(CompressionMethod::Deflated).compression_level(Some(6));
    let stored = base.compression_method(CompressionMethod::Stored);
    let dir = SimpleFileOptions::default().last_modified_time(DateTime::default()).unix_permissions(0o755);
    let mut z = ZipWriter::new(Cursor::new(Vec::new()));
    z.start_file(SSD_FILE, deflated)?;
    z.write_all(&ssd)?;
    z.add_directory("resources/", dir)?;
    let mut written = BTreeSet::new();
    for set in s.components.iter().flat_map(|c| &c.parameter_sets) {
        ensure!(written.insert(set.file.clone()), "two parameter sets in {}", set.file);
        z.start_file(set.file.as_str(), deflated)?;
        z.write_all(&ssv_xml(set)?)?;
    }
    for c in &s.components {
        let source = c.source();
        if !written.insert(source.clone()) {
            continue;
        }
        let (_, bytes) = fmus.iter().find(|(n, _)| n == &c.fmu).with_context(|| format!("no bytes for {}", c.fmu))?;
        z.start_file(source.as_str(), stored)?;
        z.write_all(bytes)?;
    }
    Ok(z.finish()?.into_inner())
}

/// The components of the EMA system: instance name and FMU file, in the order the engines
/// add them. The health FMU is in the system when it is packaged.
pub const COMPONENTS: [(&str, &str); 3] =
    [("ema", "ema.fmu"), ("monitor", "ema_monitor.fmu"), ("health", "ema_health.fmu")];

/// The inputs the host drives, the same value into every component that has them.
pub const HOST_INPUTS: [&str; 2] = ["command.position", "load.torque"];

const DESCRIPTION: &str = "The EMA with the Fig. 18 faults (parameter set fig18), its ideal monitor model and, when \
    packaged, the health FMU, which receives both models' outputs. command.position and load.torque of every \
    component are driven by the host with the same value (FMI 2 enumerations such as the EMA's command.builtin are \
    not settable in libcosim or ecos, so the system has no command source of its own)";

/// The health FMU's parameter saying that its `command.position` receives the command flown
/// (the host writes it, see the module comment), so that an estimate also checks the command
/// against the maps' own; set in the health FMU's part of the `fig18` set.
pub const HEALTH_COMMAND_WIRED: &str = "health.command_wired";

/// The health FMU's inputs fed by the other components: an input named
/// `<instance>.<output>` (e.g. `ema.user.position`) takes that component's output. Any other
/// input must be one of [`HOST_INPUTS`]; an input that is neither is an error, so that a
/// renamed signal cannot leave the health FMU silently unwired.
fn wire_health(health: &Component, others: &[Component]) -> Result<Vec<Connection>> {
    let mut out = Vec::new();
    for input in health.connectors.iter().filter(|k| k.kind == Kind::Input) {
        let source = others.iter().find_map(|c| {
            let signal = input.name.strip_prefix(&format!("{}.", c.name))?;
            c.connector(signal).filter(|k| k.kind == Kind::Output).map(|k| (c, k))
        });
        match source {
            Some((c, k)) => out.push(Connection {
                start_element: c.name.clone(),
                start_connector: k.name.clone(),
                end_element: health.name.clone(),
                end_connector: input.name.clone(),
            }),
            None if HOST_INPUTS.contains(&input.name.as_str()) => {}
            None => bail!(
                "health FMU input {:?} is neither <component>.<output> of {} nor a host input ({})",
                input.name,
                others.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
                HOST_INPUTS.join(", ")
            ),
        }
    }
    Ok(out)
}

/// The EMA system from the descriptions of the packaged FMUs (by file name): the EMA (with
/// the Fig. 18 parameter set) and the monitor, required; the health FMU, wired to both when
/// present. Checked before it is returned.
pub fn ema_system(fmus: &[(String, Description)]) -> Result<System> {
    let description_of = |file: &str| fmus.iter().find(|(n, _)| n == file).map(|(_, d)| d.clone());
    let mut components = Vec::new();
    let mut health = None;
    for (name, file) in COMPONENTS {
        match (description_of(file), name) {
            (Some(d), "health") => health = Some(Component::new(name, file, d)),
            (Some(d), _) => components.push(Component::new(name, file, d)),
            (None, "health") => {}
            (None, _) => bail!("the system needs {file}, which was not packaged"),
        }
    }
    let fig18 = ParameterSet {
        name: FIG18_SET.into(),
        file: format!("resources/{FIG18_SET}.ssv"),
        parameters: FIG18.iter().map(|&(n, v)| (n.to_string(), Value::Real(v))).collect(),
    };
    components[0].bind(fig18);
    let mut connections = Vec::new();
    if let Some(mut h) = health {
        connections = wire_health(&h, &components)?;
        h.bind(ParameterSet {
            name: FIG18_SET.into(),
            file: format!("resources/{FIG18_SET}_health.ssv"),
            parameters: vec![(HEALTH_COMMAND_WIRED.into(), Value::Boolean(true))],
        });
        components.push(h);
    }
    let system = System {
        name: "ema_system".into(),
        description: DESCRIPTION.into(),
        components,
        connections,
        start: 0.0,
        stop: STOP,
        step: STEP,
    };
    system.check()?;
    Ok(system)
}

/// The `modelDescription.xml` of an `.fmu` archive's bytes.
pub fn model_description_of(fmu: &[u8]) -> Result<String> {
    let mut z = zip::ZipArchive::new(Cursor::new(fmu)).context("not a zip archive")?;
    let mut xml = String::new();
    z.by_name("modelDescription.xml").context("no modelDescription.xml")?.read_to_string(&mut xml)?;
    Ok(xml)
}

/// Writes `<out>/ema_system.ssp` from the FMI 2.0 archives just packaged (`fmus`, their
/// paths), stamping `date` as `generationDateAndTime`.
pub fn write(out: &Path, fmus: &[PathBuf], date: Option<&str>) -> Result<PathBuf> {
    let mut bytes = Vec::new();
    let mut descriptions = Vec::new();
    for path in fmus {
        let name = path.file_name().and_then(|n| n.to_str()).context("archive path without a file name")?;
        let b = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let xml = model_description_of(&b).with_context(|| format!("{}", path.display()))?;
        descriptions.push((name.to_string(), Description::parse(&xml).with_context(|| format!("{}", path.display()))?));
        bytes.push((name.to_string(), b));
    }
    let system = ema_system(&descriptions)?;
    let ssp = archive(&system, date, &bytes)?;
    super::write_atomically(out, SSP_FILE, &ssp)
}

#[cfg(test)]
mod tests {
    use super::*;

    const EMA_XML: &str = include_str!("../../../modelDescription/generated/ema.xml");
    const MONITOR_XML: &str = include_str!("../../../modelDescription/generated/ema_monitor.xml");

    fn descriptions() -> Vec<(String, Description)> {
        vec![
            ("ema.fmu".into(), Description::parse(EMA_XML).unwrap()),
            ("ema_monitor.fmu".into(), Description::parse(MONITOR_XML).unwrap()),
        ]
    }

    /// A health FMU description: inputs named `<instance>.<signal>` for the two models' six
    /// signals and the host's command, with the units the models declare.
    fn health(extra_input: Option<&str>) -> Description {
        let ema = Description::parse(EMA_XML).unwrap();
        let mut variables = Vec::new();
        for instance in ["ema", "monitor"] {
            for s in COMMON_SIGNALS {
                let unit = ema.variable(s).unwrap().unit.clone();
                let name = format!("{instance}.{s}");
                variables.push(Variable {
                    name,
                    causality: "input".into(),
                    variability: "continuous".into(),
                    base: BaseType::Real,
                    unit,
                });
            }
        }
        for name in ["command.position"].into_iter().chain(extra_input) {
            let unit = Some("rad".to_string());
            variables.push(Variable {
                name: name.into(),
                causality: "input".into(),
                variability: "continuous".into(),
                base: BaseType::Real,
                unit,
            });
        }
        variables.push(Variable {
            name: HEALTH_COMMAND_WIRED.into(),
            causality: "parameter".into(),
            variability: "fixed".into(),
            base: BaseType::Boolean,
            unit: None,
        });
        variables.push(Variable {
            name: "health.friction".into(),
            causality: "output".into(),
            variability: "continuous".into(),
            base: BaseType::Real,
            unit: Some("1".into()),
        });
        Description { variables, units: ema.units }
    }

    #[test]
    fn reads_the_committed_descriptions() {
        let d = Description::parse(EMA_XML).unwrap();
        let v = d.variable("motor.torque").unwrap();
        assert_eq!((v.causality.as_str(), v.base, v.unit.as_deref()), ("output", BaseType::Real, Some("N.m")));
        assert_eq!(d.variable("command.builtin").unwrap().base, BaseType::Enumeration);
        assert_eq!(d.variable("control.closed_loop").unwrap().base, BaseType::Boolean);
        let nm = d.units.iter().find(|u| u.name == "N.m").unwrap();
        assert_eq!(nm.base, [("kg".into(), "1".into()), ("m".into(), "2".into()), ("s".into(), "-2".into())]);
        assert!(Description::parse("<fmiModelDescription><ModelVariables><ScalarVariable name='x'>").is_err());
    }

    #[test]
    fn the_system_without_health() {
        let s = ema_system(&descriptions()).unwrap();
        let names: Vec<&str> = s.components.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["ema", "monitor"]);
        assert!(s.connections.is_empty());
        let ema = &s.components[0];
        assert_eq!(ema.parameter_sets.len(), 1);
        for (name, value) in FIG18 {
            assert_eq!(ema.connector(name).unwrap().kind, Kind::Parameter);
            assert!(ema.parameter_sets[0].parameters.contains(&(name.to_string(), Value::Real(value))));
        }
        assert!(ema.connector("command.builtin").is_none(), "no Enumeration connector");
        for c in &s.components {
            for input in HOST_INPUTS {
                assert_eq!(c.connector(input).unwrap().kind, Kind::Input);
            }
        }
        assert!(ssd_xml(&s, None).is_ok());
        let ssv = String::from_utf8(ssv_xml(&ema.parameter_sets[0]).unwrap()).unwrap();
        assert!(ssv.contains("<ssv:Parameter name=\"fault.coil_short_a\">\n      <ssv:Real value=\"0.04\"/>"), "{ssv}");
    }

    #[test]
    fn health_is_wired_to_both_models() {
        let mut d = descriptions();
        d.push(("ema_health.fmu".into(), health(None)));
        let s = ema_system(&d).unwrap();
        assert_eq!(s.connections.len(), 12);
        for from in ["ema", "monitor"] {
            for signal in COMMON_SIGNALS {
                let k = Connection {
                    start_element: from.into(),
                    start_connector: signal.into(),
                    end_element: "health".into(),
                    end_connector: format!("{from}.{signal}"),
                };
                assert!(s.connections.contains(&k), "{k:?}");
            }
        }
        let ssd = String::from_utf8(ssd_xml(&s, None).unwrap()).unwrap();
        assert!(ssd.contains(r#"<ssd:Connection startElement="monitor" startConnector="motor.torque" endElement="health" endConnector="monitor.motor.torque"/>"#));
        let h = s.component("health").unwrap();
        let ssv = String::from_utf8(ssv_xml(&h.parameter_sets[0]).unwrap()).unwrap();
        assert!(ssv.contains("name=\"fig18\"") && ssv.contains("<ssv:Boolean value=\"true\"/>"), "{ssv}");
        let mut d = descriptions();
        d.push(("ema_health.fmu".into(), health(Some("ema.no_such_signal"))));
        let e = ema_system(&d).unwrap_err().to_string();
        assert!(e.contains("ema.no_such_signal"), "{e}");
    }

    #[test]
    fn check_refuses_what_does_not_resolve() {
        let good = ema_system(&descriptions()).unwrap();
        let connect = |a: &str, ka: &str, b: &str, kb: &str| {
            let mut s = good.clone();
            s.connections.push(Connection {
                start_element: a.into(),
                start_connector: ka.into(),
                end_element: b.into(),
                end_connector: kb.into(),
            });
            s.check().map_err(|e| e.to_string())
        };
        assert!(connect("ema", "user.position", "monitor", "command.position").is_ok());
        assert!(connect("ema", "user.position", "nobody", "command.position").unwrap_err().contains("no component"));
        assert!(connect("ema", "user.speed", "monitor", "command.position").unwrap_err().contains("no connector"));
        assert!(connect("ema", "user.position", "monitor", "user.position").unwrap_err().contains("not an input"));
        assert!(connect("ema", "motor.torque", "monitor", "command.position").unwrap_err().contains("unit"));
        let mut s = good.clone();
        s.components[0].parameter_sets[0].parameters.push(("fault.friction".into(), Value::Real(4.0)));
        assert!(s.check().unwrap_err().to_string().contains("not a connector"));
        let mut s = good.clone();
        s.components[0].bind(ParameterSet {
            name: "x".into(),
            file: "resources/x.ssv".into(),
            parameters: vec![("fault.friction".into(), Value::Real(4.0))],
        });
        assert!(s.check().unwrap_err().to_string().contains("has no"));
        let mut s = good.clone();
        s.components[1].connectors[0].unit = Some("V".into());
        assert!(s.check().is_err());
    }

    #[test]
    fn the_archive_is_reproducible_and_ordered() {
        let s = ema_system(&descriptions()).unwrap();
        let fmus =
            vec![("ema.fmu".to_string(), b"ema bytes".to_vec()), ("ema_monitor.fmu".to_string(), b"mon".to_vec())];
        let a = archive(&s, Some("2026-01-01T00:00:00Z"), &fmus).unwrap();
        assert_eq!(a, archive(&s, Some("2026-01-01T00:00:00Z"), &fmus).unwrap());
        assert_ne!(a, archive(&s, Some("2026-01-02T00:00:00Z"), &fmus).unwrap());
        let mut z = zip::ZipArchive::new(Cursor::new(&a)).unwrap();
        let names: Vec<String> = z.file_names().map(String::from).collect();
        let order: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().to_string()).collect();
        assert_eq!(
            order,
            [
                "SystemStructure.ssd",
                "resources/",
                "resources/fig18.ssv",
                "resources/ema.fmu",
                "resources/ema_monitor.fmu"
            ]
        );
        assert_eq!(names.len(), 5);
        let mut fmu = Vec::new();
        z.by_name("resources/ema.fmu").unwrap().read_to_end(&mut fmu).unwrap();
        assert_eq!(fmu, b"ema bytes");
        assert!(archive(&s, None, &fmus[..1]).unwrap_err().to_string().contains("ema_monitor.fmu"));
    }
}
