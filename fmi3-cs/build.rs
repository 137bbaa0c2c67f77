//! Writes the `export_fmi3!` macro from `src/shims.rs`, so the macro body is the shims file
//! (as in fmi2-cs).

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=src/shims.rs");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let shims = std::fs::read_to_string("src/shims.rs").expect("reading src/shims.rs");
    assert!(!shims.contains('$'), "src/shims.rs must not contain '$': it becomes a macro body");
    let body = shims.replace("::fmi3_cs::", "$crate::");
    let text = format!(
        "/// Exports the FMI 3.0 functions of a model from the invoking cdylib crate: expands\n\
         /// to a module `fmi3_exports` holding the `#[no_mangle] extern \"C\"` shims of\n\
         /// `fmi3-cs/src/shims.rs` with `Model` bound to the given type.\n\
         #[macro_export]\n\
         macro_rules! export_fmi3 {{\n    ($model:ty) => {{\n\
         #[doc(hidden)]\n\
         #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]\n\
         #[deny(unsafe_op_in_unsafe_fn)]\n\
         pub mod fmi3_exports {{\n\
         #[allow(unused_imports)]\n\
         use super::*;\n\
         type Model = $model;\n\
         {body}\n\
         }}\n    }};\n}}\n"
    );
    std::fs::write(out.join("export_fmi3.rs"), text).expect("writing export_fmi3.rs");
}
