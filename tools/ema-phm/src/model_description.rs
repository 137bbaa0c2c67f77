//! What the tool knows of an FMU before running it: the variables of its
//! modelDescription.xml found by name (value references, causality, the min/max ranges that
//! bound fault levels, start values that give the nominal levels), and the checks of a
//! parameter value against them. Nothing here knows the model behind the FMU, so another
//! vendor's EMA FMU with the same variable names works as well.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;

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
    pub model_name: String,
    pub model_identifier: String,
    pub vars: HashMap<String, VarInfo>,
}

/// min, max and unit of a declared type.
type DeclaredType = (Option<f64>, Option<f64>, Option<String>);

fn attr_f64(node: &roxmltree::Node, name: &str) -> Option<f64> {
    node.attribute(name).and_then(|s| s.trim().parse::<f64>().ok())
}

/// Parse the variables of an FMI 2.0 modelDescription.xml (min/max from the variable or its
/// declared type).
pub fn parse_model_description(xml: &str) -> Result<(String, String, HashMap<String, VarInfo>)> {
    let doc = roxmltree::Document::parse(xml).context("modelDescription.xml is not valid XML")?;
    let root = doc.root_element();
    let model_name = root.attribute("modelName").unwrap_or("").to_string();
    let ident = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation"))
        .and_then(|n| n.attribute("modelIdentifier"))
        .ok_or_else(|| anyhow!("the FMU has no CoSimulation interface"))?
        .to_string();
    let mut types: HashMap<String, DeclaredType> = HashMap::new();
    if let Some(td) = root.children().find(|n| n.has_tag_name("TypeDefinitions")) {
        for st in td.children().filter(|n| n.has_tag_name("SimpleType")) {
            if let (Some(name), Some(real)) = (st.attribute("name"), st.children().find(|n| n.is_element())) {
                types.insert(
                    name.to_string(),
                    (attr_f64(&real, "min"), attr_f64(&real, "max"), real.attribute("unit").map(String::from)),
                );
            }
        }
    }
    let mut vars = HashMap::new();
    let mv = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .ok_or_else(|| anyhow!("modelDescription.xml has no ModelVariables"))?;
    for sv in mv.children().filter(|n| n.has_tag_name("ScalarVariable")) {
        let name = sv.attribute("name").unwrap_or("").to_string();
        let vr: u32 = sv
            .attribute("valueReference")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| anyhow!("variable `{name}` has no valid valueReference"))?;
        let elem = sv.children().find(|n| n.is_element());
        let (kind, mut min, mut max, start, mut unit) = match elem {
            Some(e) => {
                let kind = match e.tag_name().name() {
                    "Real" => VarType::Real,
                    "Integer" => VarType::Integer,
                    "Boolean" => VarType::Boolean,
                    _ => VarType::Other,
                };
                let start = match kind {
                    VarType::Boolean => e.attribute("start").map(|s| if s == "true" || s == "1" { 1.0 } else { 0.0 }),
                    _ => attr_f64(&e, "start"),
                };
                (kind, attr_f64(&e, "min"), attr_f64(&e, "max"), start, e.attribute("unit").map(String::from))
            }
            None => (VarType::Other, None, None, None, None),
        };
        if let Some(dt) = elem.and_then(|e| e.attribute("declaredType")) {
            if let Some((tmin, tmax, tunit)) = types.get(dt) {
                min = min.or(*tmin);
                max = max.or(*tmax);
                unit = unit.or(tunit.clone());
            }
        }
        vars.insert(
            name.clone(),
            VarInfo {
                name,
                vr,
                causality: sv.attribute("causality").unwrap_or("local").to_string(),
                variability: sv.attribute("variability").unwrap_or("continuous").to_string(),
                kind,
                min,
                max,
                start,
                unit,
            },
        );
    }
    Ok((model_name, ident, vars))
}

impl FmuSpec {
    /// Open an FMU file and read its variables.
    pub fn open(path: &Path) -> Result<FmuSpec> {
        if !path.is_file() {
            bail!(
                "FMU not found: {} (package the FMUs first with `cargo run --release -p fmu-pack`, \
                 or give the path with --ema / --monitor)",
                path.display()
            );
        }
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|e| anyhow!("cannot open FMU {}: {e}", path.display()))?;
        let xml_path = import.archive_path().join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .with_context(|| format!("cannot read modelDescription.xml of {}", path.display()))?;
        let (model_name, model_identifier, vars) =
            parse_model_description(&xml).with_context(|| format!("in FMU {}", path.display()))?;
        Ok(FmuSpec { path: path.to_path_buf(), model_name, model_identifier, vars })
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

    /// Check that `v` is a valid value of parameter `name` (exists, is a Real parameter, is
    /// finite, lies in the FMU's [min, max]).
    pub fn check_value(&self, name: &str, v: f64) -> Result<()> {
        let info = self.var(name)?;
        if info.kind != VarType::Real {
            bail!("variable `{name}` of {} is not a Real", self.path.display());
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
    <ScalarVariable name="fault.coil_short_a" valueReference="7" causality="parameter" variability="tunable"><Real declaredType="Ratio" start="0"/></ScalarVariable>
    <ScalarVariable name="fault.friction_factor" valueReference="5" causality="parameter" variability="tunable"><Real min="0" max="10" start="1"/></ScalarVariable>
    <ScalarVariable name="control.closed_loop" valueReference="9" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="user.position" valueReference="20" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    #[test]
    fn variables_and_ranges_from_model_description() {
        let (name, ident, vars) = parse_model_description(XML).unwrap();
        assert_eq!((name.as_str(), ident.as_str()), ("vendor_ema", "vendor_ema"));
        let spec = FmuSpec { path: "vendor.fmu".into(), model_name: name, model_identifier: ident, vars };
        // range from the variable, and from its declared type
        assert_eq!(spec.range("fault.friction_factor").unwrap(), (0.0, 10.0));
        assert_eq!(spec.range("fault.coil_short_a").unwrap(), (0.0, 0.25));
        assert_eq!(spec.start("fault.friction_factor").unwrap(), 1.0);
        assert_eq!(spec.var("control.closed_loop").unwrap().kind, VarType::Boolean);
        assert_eq!(spec.var("control.closed_loop").unwrap().start, Some(1.0));
        let e = spec.check_value("fault.coil_short_a", 0.3).unwrap_err().to_string();
        assert!(e.contains("[0, 0.25]") && e.contains("vendor.fmu"), "{e}");
        assert!(spec.check_value("user.position", 0.0).unwrap_err().to_string().contains("not a parameter"));
        assert!(spec.var("fault.backlash").unwrap_err().to_string().contains("no variable `fault.backlash`"));
        assert!(parse_model_description("<fmiModelDescription/>").is_err());
    }
}
