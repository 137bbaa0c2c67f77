//! The ideal monitor FMU (modelIdentifier `ema_monitor`): binds `ema_physics::Monitor` to
//! the generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! Same inputs, common outputs, closed-loop switch and physical parameters as the EMA, with
//! the same names and value references (`fmu_common::Binding`), so a master can drive both
//! with one signal table; no faults and no phase currents. The monitor's equivalent
//! single-phase current is an extra output, `motor.current`.

pub use fmu_common as common;
pub mod binding;
pub mod table;

pub use binding::*;
#[allow(unused_imports)]
use common::*;
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

fmi2_cs::export_fmi2!(MonitorFmu);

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
        let solver: Vec<&str> =
            md.variables.iter().filter(|v| v.name.starts_with("solver.")).map(|v| v.name.as_str()).collect();
        assert_eq!(solver, ["solver.monitor_step"]);
        let outputs = md.variables.iter().filter(|v| v.causality == model_description::Causality::Output);
        assert!(
            outputs.clone().count() == 7
                && outputs.clone().all(|v| v.dependencies == model_description::Dependencies::none())
        );
    }

    #[test]
    fn generated_files_are_fresh() {
        check_generated_files(&model_description(), &documentation_html()).unwrap();
    }
}
