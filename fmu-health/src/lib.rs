//! The health FMU (modelIdentifier `ema_health`): binds `phm::online::HealthMonitor` to the
//! generic FMI 2.0 Co-Simulation layer `fmi2-cs`.
//!
//! Inputs: the command flown and the six common signals of an EMA and of its monitor.
//! Outputs, updated at every step: C of the six signals over a sliding window (the
//! definition of `ema-phm`, by `phm::online::sliding`); at every update period the precursor
//! lines f_M, f_M/3, f_M/6 of the motor speed (Goertzel filters) and the fault estimates with
//! intervals and consistency from the maps in `resources/health_maps.json`, and the health
//! state. Why and when the estimate is valid: `phm::online`'s documentation. Checks, state
//! machine, logging and FMU state are the layer's.

pub use fmu_common as common;
pub mod binding;
pub mod resources;
pub mod table;

pub use binding::*;
pub use table::*;

/// The GUID of this build, derived by `build.rs` from the variable table (`table.rs`).
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

fmi2_cs::export_fmi2!(HealthFmu);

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
        assert_eq!(SIGNAL_NAMES, phm::online::SIGNALS);
        let outputs = md.variables.iter().filter(|v| v.causality == model_description::Causality::Output);
        assert!(outputs.clone().all(|v| v.dependencies == model_description::Dependencies::none()));
        assert_eq!(outputs.count(), 6 + 4 + 9 + 1 + 5);
    }

    #[test]
    fn generated_files_are_fresh() {
        common::check_generated_files(&model_description(), &documentation_html()).unwrap();
    }
}
