//! The EMA's variable table and documentation sections: the single source of the XML, the
//! GUID and `documentation/index.html`.
//!
//! Compiled twice: into the library, and by `build.rs`, which derives the GUID from it and
//! compiles the GUID into the binary as a constant (`crate::GUID`).

use crate::common::*;
use ema_physics::{Fault, UsedBy};
use model_description::html::DocSection;
use model_description::units::fmi_unit;
use model_description::{ModelDescription, Variability, Variable};

pub const MODEL_IDENTIFIER: &str = "ema";
pub const VR_CURRENT_A: u32 = 16;
pub const VR_CURRENT_B: u32 = 17;
pub const VR_CURRENT_C: u32 = 18;

pub fn fault_vr(f: Fault) -> u32 {
    VR_FAULT0 + Fault::ALL.iter().position(|&g| g == f).expect("fault in ALL") as u32
}

pub fn fault_of(vr: u32) -> Option<Fault> {
    vr.checked_sub(VR_FAULT0).and_then(|i| Fault::ALL.get(i as usize).copied())
}

/// The EMA's model description: the single source of the XML, the GUID and the docs.
pub fn model_description() -> ModelDescription {
    let mut vars = inputs();
    vars.extend(common_outputs());
    vars.push(output("motor.current_a", VR_CURRENT_A, "A", "Phase a current I_a"));
    vars.push(output("motor.current_b", VR_CURRENT_B, "A", "Phase b current I_b"));
    vars.push(output("motor.current_c", VR_CURRENT_C, "A", "Phase c current I_c"));
    vars.push(closed_loop());
    vars.push(builtin_command());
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
    vars.extend(parameters(UsedBy::ema));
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
