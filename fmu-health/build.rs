//! Derives the GUID from the variable table and compiles it into the binary: the table
//! sources are compiled here as modules of the build script, the description is written
//! out and hashed exactly as at run time, and the GUID goes to `$OUT_DIR/guid.txt`, which
//! `src/lib.rs` includes as the constant `GUID`.

use fmu_common as common;
#[path = "src/table.rs"]
#[allow(dead_code)]
mod table;

fn main() {
    common::write_guid_for_build(&table::model_description());
}
