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

/// `fault.*_rate` parameters: `VR_FAULT_RATE0 + index in Fault::ALL`.
pub const VR_FAULT_RATE0: u32 = 210;

pub fn fault_rate_vr(f: Fault) -> u32 {
    VR_FAULT_RATE0 + f.index() as u32
}

pub fn fault_rate_of(vr: u32) -> Option<Fault> {
    vr.checked_sub(VR_FAULT_RATE0).and_then(|i| Fault::ALL.get(i as usize).copied())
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
    for f in Fault::ALL {
        let (lo, hi) = f.rate_range();
        vars.push(Variable::real_parameter(
            f.rate_name(),
            fault_rate_vr(f),
            Variability::Tunable,
            fmi_unit(f.rate_unit()),
            &f.rate_description(),
            0.0,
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
            intro: "Tunable parameters: a master may change them between steps, or let each grow by itself at \
                    its rate (fault.*_rate, per simulated second, default 0): the level in force is then the \
                    level set + rate * time since the level or the rate was set, clamped to the fault's range, \
                    sampled at each internal grid point like the inputs. The start values are the nominal \
                    conditions."
                .into(),
            rows: Fault::ALL
                .iter()
                .flat_map(|f| {
                    let (lo, hi) = f.range();
                    let (rlo, rhi) = f.rate_range();
                    [
                        (
                            f.name().to_string(),
                            format!("{} [{}], nominal {}, range [{lo}, {hi}]", f.description(), f.unit(), f.nominal()),
                        ),
                        (
                            f.rate_name().to_string(),
                            format!("{} [{}], default 0, range [{rlo}, {rhi}]", f.rate_description(), f.rate_unit()),
                        ),
                    ]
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
