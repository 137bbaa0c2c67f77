//! Writes the `export_fmi2!` macro from `src/shims.rs` (so the macro body is the shims file,
//! which cbindgen also reads for the C header), and compiles the C variadic logger the
//! layer's tests log through.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=src/shims.rs");
    println!("cargo:rerun-if-changed=tests/c/logger.c");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let shims = std::fs::read_to_string("src/shims.rs").expect("reading src/shims.rs");
    assert!(!shims.contains('$'), "src/shims.rs must not contain '$': it becomes a macro body");
    let body = shims.replace("::fmi2_cs::", "$crate::");
    let text = format!(
        "/// Exports the FMI 2.0 functions of a model from the invoking cdylib crate: expands\n\
         /// to a module `fmi2_exports` holding the `#[no_mangle] extern \"C\"` shims of\n\
         /// `fmi2-cs/src/shims.rs` with `Model` bound to the given type. Self-contained, so a\n\
         /// crate anywhere (inside this workspace or not) can export an FMU with the layer.\n\
         #[macro_export]\n\
         macro_rules! export_fmi2 {{\n    ($model:ty) => {{\n\
         #[doc(hidden)]\n\
         #[allow(non_snake_case, clippy::missing_safety_doc)]\n\
         #[deny(unsafe_op_in_unsafe_fn)]\n\
         pub mod fmi2_exports {{\n\
         #[allow(unused_imports)]\n\
         use super::*;\n\
         type Model = $model;\n\
         {body}\n\
         }}\n    }};\n}}\n"
    );
    std::fs::write(out.join("export_fmi2.rs"), text).expect("writing export_fmi2.rs");

    // The tests' logger is C, because a logger must be variadic and stable Rust cannot
    // define one; the library itself links nothing of it (only the test module declares it).
    // Tests only run on the build machine, so a cross build (fmu-pack's win64, darwin64,
    // aarch64-linux libraries) compiles no C: the target's C compiler may not even exist.
    let native = std::env::var("TARGET").ok() == std::env::var("HOST").ok();
    if native && std::env::var_os("CARGO_CFG_MIRI").is_none() {
        // No link directive for the library: only the test module's `#[link]` pulls it in.
        cc::Build::new().file("tests/c/logger.c").warnings(true).cargo_metadata(false).compile("fmi2cs_test_logger");
        println!("cargo:rustc-link-search=native={}", out.display());
    }
}
