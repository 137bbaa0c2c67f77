//! Derives the GUID from the variable table and compiles it into the binary: the table
//! sources are compiled here as modules of the build script, the description is written
//! out and hashed exactly as at run time, and the GUID goes to `$OUT_DIR/guid.txt`, which
//! `src/lib.rs` includes as the constant `GUID`.

use fmu_common as common;
#[path = "src/table.rs"]
#[allow(dead_code)]
mod table;

fn main() {
    for f in ["build.rs", "src/table.rs"] {
        println!("cargo:rerun-if-changed={f}");
    }
    let guid = table::model_description().guid();
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("guid.txt"), guid).expect("writing guid.txt");
}
