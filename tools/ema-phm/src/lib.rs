//! `ema-phm`: prognostics toolkit for the EMA FMUs.
//!
//! Implements the fault detection and identification method of Maggiore, Dalla Vedova et al.
//! (sections 2b, 5 and 6): the EMA FMU and the ideal monitor FMU are driven through FMI 2.0
//! Co-Simulation on the same command and sampling grid; their responses are compared with the
//! correlation coefficient C (eq. 2) and with FFT spectra; single-fault sweeps rank the
//! precursors; fault maps built from pairs of faults identify a measured case.
//!
//! The analysis modules (`signals`, `correlation`, `spectrum`, `trend`, `fault_map`,
//! `identify`) are pure Rust and unit-tested on synthetic data. `fmu_runner` and `sweep` drive
//! the FMUs; `study`, `report` and `plots` produce the report folder.

pub mod correlation;
pub mod fault_map;
pub mod fmu_runner;
pub mod identify;
pub mod plots;
pub mod report;
pub mod signals;
pub mod spectrum;
pub mod standard;
pub mod study;
pub mod sweep;
pub mod trend;
