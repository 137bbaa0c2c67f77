//! The monitor FMU for FMI 3.0 Co-Simulation (modelIdentifier `ema_monitor_fmi3`, archive
//! `dist/fmi3/ema_monitor.fmu`): fmu-monitor's binding and variable table, compiled in from its
//! sources, exported through the generic FMI 3.0 layer `fmi3-cs`. Nothing is declared
//! here: the variables, their checks and the stepping are the ones the FMI 2 FMU serves.

pub use fmu_common as common;
#[path = "../../fmu-monitor/src/binding.rs"]
pub mod binding;
#[path = "../../fmu-monitor/src/table.rs"]
pub mod table;
include!("identifier.rs");

pub use binding::*;

/// The FMI 3 instantiation token of this build, derived by `build.rs` from the table.
pub const GUID: &str = include_str!(concat!(env!("OUT_DIR"), "/guid.txt"));

fmi3_cs::export_fmi3!(MonitorFmu);

/// The FMI 3.0 modelDescription.xml text of this FMU.
pub fn fmi3_xml() -> String {
    fmu_monitor_fmi3_description(table::model_description()).to_fmi3_xml()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiled_token_is_the_tables() {
        assert_eq!(GUID, fmu_monitor_fmi3_description(table::model_description()).fmi3_instantiation_token());
    }

    /// `modelDescription/generated/ema_monitor.fmi3.xml` is what the table generates now
    /// (`UPDATE_GENERATED=1` rewrites it), like the FMI 2 files.
    #[test]
    fn generated_fmi3_description_is_fresh() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/generated/ema_monitor.fmi3.xml");
        model_description::check_generated(&path, &fmi3_xml()).unwrap();
    }
}
