//! `ema-phm`: prognostics toolkit for the EMA FMUs.
//!
//! Implements the fault detection and identification method of Maggiore, Dalla Vedova et al.
//! (sections 2b, 5 and 6): the EMA FMU and the ideal monitor FMU are driven through FMI 2.0
//! Co-Simulation on the same command and sampling grid; their responses are compared with the
//! correlation coefficient C (eq. 2) and with FFT spectra; single-fault sweeps rank the
//! precursors; fault maps built from pairs of faults identify a measured case.
//!
//! Modules by layer (each uses only the layers above it):
//! - signals and data: `signals` (FMU variable names), `scenario` (commands on a grid),
//!   `trace` (sampled columns, CSV);
//! - pure analysis: `correlation`, `spectrum`, `trend`, `fault_map`, `identify` (from the
//!   `phm` crate), `analysis` (one run pair's C and lines);
//! - FMI: `model_description` (reading the FMU's variables), `fmu_runner` (driving one
//!   instance), `fmu_log` (the FMU's messages), `sweep` (parallel campaigns);
//! - the study: `faults`, `levels`, `config`, `precursors`, `campaign`, `noise`, `results`,
//!   `findings`, `measured`, `case`, `study`;
//! - output: `format`, `plots`, `report`, `standard`.

// The pure analysis lives in the `phm` crate (shared with the Python package and the health
// FMU); re-exported under its old paths so `ema_phm::spectrum::...` keeps working.
pub use phm::{correlation, fault_map, identify, spectrum, trend};

pub mod analysis;
pub mod campaign;
pub mod case;
pub mod config;
pub mod faults;
pub mod findings;
pub mod fmu_log;
pub mod fmu_runner;
pub mod format;
pub mod levels;
pub mod measured;
pub mod model_description;
pub mod multi_fault;
pub mod noise;
pub mod plots;
pub mod precursors;
pub mod report;
pub mod results;
pub mod scenario;
pub mod signals;
pub mod standard;
pub mod study;
pub mod sweep;
pub mod trace;
pub mod track;
