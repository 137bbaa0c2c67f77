//! Derives the FMI 3 instantiation token from fmu-ema's variable table (compiled here as a
//! module, as fmu-ema's build script does for the GUID) and writes it to
//! `$OUT_DIR/guid.txt`, which `src/lib.rs` includes as the constant `GUID`.

use fmu_common as common;
#[path = "../fmu-ema/src/table.rs"]
#[allow(dead_code)]
mod table;

fn main() {
    println!("cargo:rerun-if-changed=../fmu-ema/src/table.rs");
    println!("cargo:rerun-if-changed=build.rs");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let md = fmu_ema_fmi3_description(table::model_description());
    std::fs::write(out.join("guid.txt"), md.fmi3_instantiation_token()).expect("writing guid.txt");
}

include!("src/identifier.rs");
