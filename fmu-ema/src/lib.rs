//! The faulty EMA FMU (modelIdentifier `ema`): binds `ema_physics::Ema` and its variable
//! table to the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! This crate owns the EMA's variable table (inputs, outputs, closed-loop switch, the six
//! tunable fault parameters, the physical parameters) and what only the EMA has: the fault
//! parameters and the phase currents. The signals both FMUs have are `fmu_common::Binding`'s;
//! checks, state machine, logging and FMU state are the layer's.

pub use fmu_common as common;
pub mod binding;
pub mod table;

pub use binding::*;
#[allow(unused_imports)]
use common::*;
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

fmi2_cs::export_fmi2!(EmaFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiled_guid_is_the_tables() {
        assert_eq!(GUID, model_description().guid());
    }

    #[test]
    fn table_is_consistent() {
        let md = model_description();
        md.check().unwrap();
        assert_eq!(md.variables.iter().filter(|v| v.name.starts_with("fault.")).count(), 12);
        for f in ema_physics::Fault::ALL {
            let rate = md.variables.iter().find(|v| v.name == f.rate_name()).expect("a rate per fault");
            assert_eq!(rate.value_reference, fault_rate_vr(f));
            assert_eq!(fault_rate_of(rate.value_reference), Some(f));
            assert_eq!(fault_of(rate.value_reference), None);
        }
        let solver: Vec<&str> =
            md.variables.iter().filter(|v| v.name.starts_with("solver.")).map(|v| v.name.as_str()).collect();
        assert_eq!(solver, ["solver.step"]);
        let outputs = md.variables.iter().filter(|v| v.causality == model_description::Causality::Output);
        assert!(
            outputs.clone().count() == 15
                && outputs.clone().all(|v| v.dependencies == model_description::Dependencies::none())
        );
    }

    #[test]
    fn generated_files_are_fresh() {
        check_generated_files(&model_description(), &documentation_html()).unwrap();
    }

    #[test]
    fn parameters_apply_in_any_order() {
        let mut p = ParamValues::reference();
        let i = ema_physics::PARAMS.iter().position(|x| x.name == "motor.friction_dynamic").unwrap();
        let j = ema_physics::PARAMS.iter().position(|x| x.name == "motor.friction_static").unwrap();
        // Raise both: dynamic above the old static only works once static is raised too.
        p.0[j] = ema_physics::PARAMS[j].max;
        p.0[i] = ema_physics::PARAMS[j].max * 0.9;
        let built = p.build().unwrap();
        assert_eq!(built.motor_friction_static, ema_physics::PARAMS[j].max);
        p.0[j] = ema_physics::PARAMS[j].min;
        assert!(p.build().is_err());
    }
}
