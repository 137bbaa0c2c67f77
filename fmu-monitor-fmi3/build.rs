//! Derives the FMI 3 instantiation token from fmu-monitor's variable table (compiled here as a
//! module, as fmu-monitor's build script does for the GUID) and writes it to
//! `$OUT_DIR/guid.txt`, which `src/lib.rs` includes as the constant `GUID`.

use fmu_common as common;
#[path = "../fmu-monitor/src/table.rs"]
#[allow(dead_code)]
mod table;

fn main() {
    println!("cargo:rerun-if-changed=../fmu-monitor/src/table.rs");
    println!("cargo:rerun-if-changed=build.rs");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let md = fmu_monitor_fmi3_description(table::model_description());
    std::fs::write(out.join("guid.txt"), md.fmi3_instantiation_token()).expect("writing guid.txt");
}

include!("src/identifier.rs");
