//! What the tool knows of an FMU before running it: its FMI version, the variables of its
//! modelDescription.xml found by name (value references, causality, the min/max ranges that
//! bound fault levels, start values that give the nominal levels), and the checks of a
//! parameter value against them. FMI 2.0 and FMI 3.0 descriptions give the same `VarInfo`s, so
//! everything above this module is the same for both versions. Nothing here knows the model
//! behind the FMU, so another vendor's EMA FMU with the same variable names works as well.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use std::io::Read;

/// The FMI version of an FMU, from the `fmiVersion` of its description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl FmiVersion {
    /// Prefix of the function names in this version's C API ("fmi2", "fmi3"), for messages.
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::V2 => "fmi2",
            FmiVersion::V3 => "fmi3",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    Other,
}

#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub causality: String,
    pub variability: String,
    pub kind: VarType,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub start: Option<f64>,
    pub unit: Option<String>,
}

/// What the tool knows of an FMU file: its path and its variables.
#[derive(Debug, Clone)]
pub struct FmuSpec {
    pub path: PathBuf,
    pub fmi_version: FmiVersion,
    pub model_name: String,
    pub model_identifier: String,
    pub vars: HashMap<String, VarInfo>,
}

/// min, max and unit of a declared type.
type DeclaredType = (Option<f64>, Option<f64>, Option<String>);

fn attr_f64(node: &roxmltree::Node, name: &str) -> Option<f64> {
    node.attribute(name).and_then(|s| s.trim().parse::<f64>().ok())
}

/// A parsed modelDescription.xml: what [`FmuSpec`] holds besides the path.
#[derive(Debug, Clone)]
pub struct Description {
    pub fmi_version: FmiVersion,
    pub model_name: String,
    pub model_identifier: String,
    pub vars: HashMap<String, VarInfo>,
}

/// Parse the variables of an FMI 2.0 or FMI 3.0 modelDescription.xml (min/max from the
/// variable or its declared type). The version is read from `fmiVersion`.
pub fn parse_model_description(xml: &str) -> Result<Description> {
    let doc = roxmltree::Document::parse(xml).context("modelDescription.xml is not valid XML")?;
    let root = doc.root_element();
    let fmi_version = match root.attribute("fmiVersion") {
        Some("2.0") => FmiVersion::V2,
        Some(v) if v.starts_with("3.") => FmiVersion::V3,
        Some(v) => bail!("fmiVersion \"{v}\" is not supported (FMI 2.0 and 3.x are)"),
        None => bail!("modelDescription.xml has no fmiVersion attribute"),
    };
    let model_name = root.attribute("modelName").unwrap_or("").to_string();
    let model_identifier = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation"))
        .and_then(|n| n.attribute("modelIdentifier"))
        .ok_or_else(|| anyhow!("the FMU has no CoSimulation interface"))?
        .to_string();
    let mv = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .ok_or_else(|| anyhow!("modelDescription.xml has no ModelVariables"))?;
    let types = declared_types(&root);
    let vars = match fmi_version {
        FmiVersion::V2 => fmi2_variables(&mv, &types)?,
        FmiVersion::V3 => fmi3_variables(&mv, &types)?,
    };
    Ok(Description { fmi_version, model_name, model_identifier, vars })
}

/// The min, max and unit of every declared type: FMI 2 `<SimpleType name><Real .../>`, FMI 3
/// `<Float64Type name .../>` (and the other `...Type` elements).
fn declared_types(root: &roxmltree::Node) -> HashMap<String, DeclaredType> {
    let mut types = HashMap::new();
    let Some(td) = root.children().find(|n| n.has_tag_name("TypeDefinitions")) else {
        return types;
    };
    for t in td.children().filter(|n| n.is_element()) {
        let attrs = if t.has_tag_name("SimpleType") { t.children().find(|n| n.is_element()) } else { Some(t) };
        if let (Some(name), Some(a)) = (t.attribute("name"), attrs) {
            types.insert(
                name.to_string(),
                (attr_f64(&a, "min"), attr_f64(&a, "max"), a.attribute("unit").map(String::from)),
            );
        }
    }
    types
}

/// A Boolean start value in either version's spelling.
fn bool_start(s: &str) -> f64 {
    if s == "true" || s == "1" {
        1.0
    } else {
        0.0
    }
}

/// The variable described by `attrs` (the element carrying type, start, min, max, unit:
/// FMI 2's `<Real>` child, FMI 3's variable element itself) on `sv` (the element carrying
/// name, valueReference, causality, variability).
fn var_info(
    sv: &roxmltree::Node,
    attrs: Option<roxmltree::Node>,
    kind: VarType,
    types: &HashMap<String, DeclaredType>,
) -> Result<VarInfo> {
    let name = sv.attribute("name").unwrap_or("").to_string();
    let vr: u32 = sv
        .attribute("valueReference")
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| anyhow!("variable `{name}` has no valid valueReference"))?;
    let (mut min, mut max, start, mut unit) = match attrs {
        Some(e) => {
            let start = match kind {
                VarType::Boolean => e.attribute("start").map(bool_start),
                _ => attr_f64(&e, "start"),
            };
            (attr_f64(&e, "min"), attr_f64(&e, "max"), start, e.attribute("unit").map(String::from))
        }
        None => (None, None, None, None),
    };
    if let Some((tmin, tmax, tunit)) = attrs.and_then(|e| e.attribute("declaredType")).and_then(|dt| types.get(dt)) {
        min = min.or(*tmin);
        max = max.or(*tmax);
        unit = unit.or(tunit.clone());
    }
    Ok(VarInfo {
        name,
        vr,
        causality: sv.attribute("causality").unwrap_or("local").to_string(),
        variability: sv.attribute("variability").unwrap_or("continuous").to_string(),
        kind,
        min,
        max,
        start,
        unit,
    })
}

fn fmi2_variables(mv: &roxmltree::Node, types: &HashMap<String, DeclaredType>) -> Result<HashMap<String, VarInfo>> {
    let mut vars = HashMap::new();
    for sv in mv.children().filter(|n| n.has_tag_name("ScalarVariable")) {
        let elem = sv.children().find(|n| n.is_element());
        let kind = match elem.map(|e| e.tag_name().name()) {
            Some("Real") => VarType::Real,
            Some("Integer") => VarType::Integer,
            Some("Boolean") => VarType::Boolean,
            _ => VarType::Other,
        };
        let v = var_info(&sv, elem, kind, types)?;
        vars.insert(v.name.clone(), v);
    }
    Ok(vars)
}

/// FMI 3 variables are elements named by their type. Float64 plays FMI 2's Real; the integer
/// types play Integer (the EMA's are Int32/UInt32). An array variable (a `<Dimension>` child)
/// has no scalar value this tool could set or read, so it is kept as `Other`.
fn fmi3_variables(mv: &roxmltree::Node, types: &HashMap<String, DeclaredType>) -> Result<HashMap<String, VarInfo>> {
    let mut vars = HashMap::new();
    for sv in mv.children().filter(|n| n.is_element()) {
        let array = sv.children().any(|n| n.has_tag_name("Dimension"));
        let kind = match sv.tag_name().name() {
            _ if array => VarType::Other,
            "Float64" => VarType::Real,
            "Int8" | "Int16" | "Int32" | "Int64" | "UInt8" | "UInt16" | "UInt32" | "UInt64" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            _ => VarType::Other,
        };
        let v = var_info(&sv, Some(sv), kind, types)?;
        vars.insert(v.name.clone(), v);
    }
    Ok(vars)
}

/// The text of `modelDescription.xml` in the FMU archive at `path`.
fn read_model_description(path: &Path) -> Result<String> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot open FMU {}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("FMU {} is not a zip archive", path.display()))?;
    let mut entry = zip
        .by_name("modelDescription.xml")
        .with_context(|| format!("FMU {} has no modelDescription.xml", path.display()))?;
    let mut xml = String::new();
    entry
        .read_to_string(&mut xml)
        .with_context(|| format!("cannot read modelDescription.xml of {}", path.display()))?;
    Ok(xml)
}

impl FmuSpec {
    /// Open an FMU file (FMI 2.0 or 3.0) and read its variables. Only modelDescription.xml is
    /// read from the archive; the instances unpack it again, each for itself.
    pub fn open(path: &Path) -> Result<FmuSpec> {
        if !path.is_file() {
            bail!(
                "FMU not found: {} (package the FMUs first with `cargo run --release -p fmu-pack`, \
                 or give the path with --ema / --monitor)",
                path.display()
            );
        }
        let xml = read_model_description(path)?;
        let d = parse_model_description(&xml).with_context(|| format!("in FMU {}", path.display()))?;
        Ok(FmuSpec {
            path: path.to_path_buf(),
            fmi_version: d.fmi_version,
            model_name: d.model_name,
            model_identifier: d.model_identifier,
            vars: d.vars,
        })
    }

    pub fn var(&self, name: &str) -> Result<&VarInfo> {
        self.vars.get(name).ok_or_else(|| anyhow!("the FMU {} has no variable `{name}`", self.path.display()))
    }

    pub fn has(&self, name: &str) -> bool {
        self.vars.contains_key(name)
    }

    /// The (min, max) range of a variable as declared by the FMU.
    pub fn range(&self, name: &str) -> Result<(f64, f64)> {
        let v = self.var(name)?;
        Ok((v.min.unwrap_or(f64::NEG_INFINITY), v.max.unwrap_or(f64::INFINITY)))
    }

    /// The start (nominal) value of a variable.
    pub fn start(&self, name: &str) -> Result<f64> {
        self.var(name)?.start.ok_or_else(|| anyhow!("variable `{name}` of {} has no start value", self.path.display()))
    }

    /// Check that `v` is a valid value of parameter `name` (exists, is a Real or Integer
    /// parameter, is finite, a whole number for an Integer, lies in the FMU's [min, max]).
    pub fn check_value(&self, name: &str, v: f64) -> Result<()> {
        let info = self.var(name)?;
        if !matches!(info.kind, VarType::Real | VarType::Integer) {
            bail!("variable `{name}` of {} is neither a Real nor an Integer", self.path.display());
        }
        if info.kind == VarType::Integer && (v.fract() != 0.0 || v.abs() > i32::MAX as f64) {
            bail!("{name} = {v} is not a whole number (it is an Integer parameter of {})", self.path.display());
        }
        if info.causality != "parameter" && info.causality != "input" {
            bail!("variable `{name}` of {} is not a parameter (causality {})", self.path.display(), info.causality);
        }
        if !v.is_finite() {
            bail!("{name} = {v} is not a finite number");
        }
        let (lo, hi) = self.range(name)?;
        if v < lo || v > hi {
            bail!(
                "{name} = {v} is outside the FMU's range [{lo}, {hi}] (min/max of modelDescription.xml in {})",
                self.path.display()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="vendor_ema" guid="{x}">
  <CoSimulation modelIdentifier="vendor_ema"/>
  <TypeDefinitions>
    <SimpleType name="Ratio"><Real unit="1" min="0" max="0.25"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="command.position" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="fault.coil_short_a" valueReference="7"
        causality="parameter" variability="tunable"><Real declaredType="Ratio" start="0"/></ScalarVariable>
    <ScalarVariable name="fault.friction_factor" valueReference="5"
        causality="parameter" variability="tunable"><Real min="0" max="10" start="1"/></ScalarVariable>
    <ScalarVariable name="control.closed_loop" valueReference="9"
        causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="user.position" valueReference="20" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    fn spec_of(d: Description) -> FmuSpec {
        FmuSpec {
            path: "vendor.fmu".into(),
            fmi_version: d.fmi_version,
            model_name: d.model_name,
            model_identifier: d.model_identifier,
            vars: d.vars,
        }
    }

    /// The same variables as [`XML`], written as FMI 3.0 writes them.
    const XML3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="vendor_ema" instantiationToken="{x}">
  <CoSimulation modelIdentifier="vendor_ema_fmi3"/>
  <TypeDefinitions>
    <Float64Type name="Ratio" unit="1" min="0" max="0.25"/>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="command.position" valueReference="1" causality="input" start="0"/>
    <Float64 name="fault.coil_short_a" valueReference="7"
        causality="parameter" variability="tunable" declaredType="Ratio" start="0"/>
    <Float64 name="fault.friction_factor" valueReference="5"
        causality="parameter" variability="tunable" min="0" max="10" start="1"/>
    <UInt32 name="sensor.adc_bits" valueReference="11" causality="parameter" variability="fixed" start="0" max="24"/>
    <Boolean name="control.closed_loop" valueReference="9" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="user.position" valueReference="20" causality="output"/>
    <Float64 name="motor.current" valueReference="30" causality="output"><Dimension start="3"/></Float64>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    #[test]
    fn fmi3_description_gives_the_same_variables_as_fmi2() {
        let d3 = parse_model_description(XML3).unwrap();
        assert_eq!(d3.fmi_version, FmiVersion::V3);
        assert_eq!(d3.model_identifier, "vendor_ema_fmi3");
        let (s2, s3) = (spec_of(parse_model_description(XML).unwrap()), spec_of(d3));
        for name in
            ["command.position", "fault.coil_short_a", "fault.friction_factor", "control.closed_loop", "user.position"]
        {
            let (a, b) = (s2.var(name).unwrap(), s3.var(name).unwrap());
            assert_eq!(
                (a.vr, &a.causality, &a.variability, a.kind, a.min, a.max, a.start),
                (b.vr, &b.causality, &b.variability, b.kind, b.min, b.max, b.start),
                "{name}"
            );
        }
        assert_eq!(s3.range("fault.coil_short_a").unwrap(), (0.0, 0.25), "min/max from the Float64Type");
        assert_eq!(s3.var("sensor.adc_bits").unwrap().kind, VarType::Integer);
        assert_eq!(s3.var("motor.current").unwrap().kind, VarType::Other, "an array is no scalar Real");
        let e = parse_model_description(&XML3.replace("fmiVersion=\"3.0\"", "fmiVersion=\"1.0\"")).unwrap_err();
        assert!(e.to_string().contains("fmiVersion \"1.0\" is not supported"), "{e}");
    }

    #[test]
    fn variables_and_ranges_from_model_description() {
        let d = parse_model_description(XML).unwrap();
        assert_eq!((d.model_name.as_str(), d.model_identifier.as_str()), ("vendor_ema", "vendor_ema"));
        assert_eq!(d.fmi_version, FmiVersion::V2);
        let spec = spec_of(d);
        // range from the variable, and from its declared type
        assert_eq!(spec.range("fault.friction_factor").unwrap(), (0.0, 10.0));
        assert_eq!(spec.range("fault.coil_short_a").unwrap(), (0.0, 0.25));
        assert_eq!(spec.start("fault.friction_factor").unwrap(), 1.0);
        assert_eq!(spec.var("control.closed_loop").unwrap().kind, VarType::Boolean);
        assert_eq!(spec.var("control.closed_loop").unwrap().start, Some(1.0));
        let e = spec.check_value("fault.coil_short_a", 0.3).unwrap_err().to_string();
        assert!(e.contains("[0, 0.25]") && e.contains("vendor.fmu"), "{e}");
        assert!(spec.check_value("user.position", 0.0).unwrap_err().to_string().contains("not a parameter"));
        let e = spec.check_value("control.closed_loop", 1.0).unwrap_err().to_string();
        assert!(e.contains("neither a Real nor an Integer"), "{e}");
        assert!(spec.var("fault.backlash").unwrap_err().to_string().contains("no variable `fault.backlash`"));
        assert!(parse_model_description("<fmiModelDescription/>").is_err());
    }
}
