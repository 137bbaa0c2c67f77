//! The do-nothing model as an FMI 2.0 library, exported exactly as `fmu-ema` exports the EMA
//! (binding and export in one crate): `cargo build --release -p fmi-bench --example null_fmu`
//! writes `target/release/examples/libnull_fmu.so`, which `scripts/bench-fmi.sh` drives with
//! the C host.

#[path = "../src/null.rs"]
mod null;

fmi2_cs::export_fmi2!(null::NullFmu);
