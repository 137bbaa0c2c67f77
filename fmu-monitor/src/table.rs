//! The monitor's variable table and documentation sections: the single source of the XML,
//! the GUID and `documentation/index.html`.
//!
//! Compiled twice: into the library, and by `build.rs`, which derives the GUID from it and
//! compiles the GUID into the binary as a constant (`crate::GUID`).

use crate::common::*;
use ema_physics::UsedBy;
use model_description::html::DocSection;
use model_description::ModelDescription;

pub const MODEL_IDENTIFIER: &str = "ema_monitor";
pub const VR_CURRENT: u32 = 19;

/// The monitor's model description: the single source of the XML, the GUID and the docs.
pub fn model_description() -> ModelDescription {
    let mut vars = inputs();
    vars.extend(common_outputs());
    vars.push(output("motor.current", VR_CURRENT, "A", "Equivalent single-phase motor current of the monitor model"));
    vars.push(closed_loop());
    vars.push(builtin_command());
    vars.extend(parameters(UsedBy::monitor));
    description(
        MODEL_IDENTIFIER,
        "Ideal monitoring model of the electromechanical actuator: simplified single-phase motor, ideal \
         transmission, no faults; the reference against which the detailed EMA is compared",
        vars,
    )
}

pub fn doc_sections() -> Vec<DocSection> {
    vec![standard_commands_section(), usage_section()]
}

/// The `documentation/index.html` text.
pub fn documentation_html() -> String {
    model_description::html::render(&model_description(), &doc_sections())
}
