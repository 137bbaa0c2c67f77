//! The do-nothing model as an FMI 2.0 library, exported exactly as `fmu-ema` exports the EMA:
//! `cargo build --release -p fmi-bench --example null_fmu` writes
//! `target/release/examples/libnull_fmu.so`, which `scripts/bench-fmi.sh` drives with the C host.

fmi2_cs::export_fmi2!(fmi_bench::NullFmu);
