/// The FMI 3 description: fmu-monitor's table under the modelIdentifier `ema_monitor_fmi3` (the
/// name of this crate's library; a second cdylib named `ema_monitor` in the workspace would
/// collide with fmu-monitor's in the target directory). Shared by build.rs and the library.
pub fn fmu_monitor_fmi3_description(
    mut md: model_description::ModelDescription,
) -> model_description::ModelDescription {
    md.co_simulation.model_identifier = "ema_monitor_fmi3".into();
    md
}
