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
/// `motor.short_current_a` .. `_c`: the shorted turns' loop currents.
pub const VR_SHORT_CURRENT_A: u32 = 19;
pub const VR_SHORT_CURRENT_B: u32 = 20;
pub const VR_SHORT_CURRENT_C: u32 = 21;
pub const VR_SHORT_TORQUE: u32 = 22;
pub const VR_SHORT_HEAT_POWER: u32 = 23;
pub const VR_SHORT_HEAT_ENERGY: u32 = 24;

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
    for (name, vr, phase) in [
        ("motor.short_current_a", VR_SHORT_CURRENT_A, 'a'),
        ("motor.short_current_b", VR_SHORT_CURRENT_B, 'b'),
        ("motor.short_current_c", VR_SHORT_CURRENT_C, 'c'),
    ] {
        let what = format!(
            "Current circulating in the shorted turns of phase {phase} (a closed loop coupled with the phase's \
             healthy turns; 0 without a short)"
        );
        vars.push(output(name, vr, "A", &what));
    }
    vars.push(output(
        "motor.short_torque",
        VR_SHORT_TORQUE,
        "N.m",
        "Braking torque of the shorted loops at the motor shaft (part of motor.torque): sum of K_e s_i f_i I_short,i",
    ));
    vars.push(output(
        "motor.short_heat_power",
        VR_SHORT_HEAT_POWER,
        "W",
        "Heat released in the shorted loops, sum of (s_i R + R_c) I_short,i^2",
    ));
    vars.push(output(
        "motor.short_heat_energy",
        VR_SHORT_HEAT_ENERGY,
        "J",
        "Heat released in the shorted loops since the start of the run",
    ));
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
