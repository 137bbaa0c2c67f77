//! Compiles the C variadic logger shared with fmi2-cs's tests (a logger must be variadic).
fn main() {
    let logger = "../../fmi2-cs/tests/c/logger.c";
    println!("cargo:rerun-if-changed={logger}");
    cc::Build::new().file(logger).warnings(true).compile("fmi2cs_test_logger");
}
