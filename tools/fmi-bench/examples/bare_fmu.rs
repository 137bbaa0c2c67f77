//! The FMI layer alone as an FMI 2.0 library: the minimal model of `src/bare.rs` exported
//! through fmi2-cs from this crate; `target/release/examples/libbare_fmu.so`.

#[path = "../src/bare.rs"]
mod bare;

fmi2_cs::export_fmi2!(bare::BareFmu);
