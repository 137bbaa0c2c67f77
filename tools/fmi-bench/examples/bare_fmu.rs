//! The FMI layer alone as an FMI 2.0 library: `fmi_bench::BareFmu` (a minimal model that
//! stores values) exported through fmi2-cs; `target/release/examples/libbare_fmu.so`.

fmi2_cs::export_fmi2!(fmi_bench::BareFmu);
