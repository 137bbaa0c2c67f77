//! `phm`: the prognostic method of Maggiore, Dalla Vedova et al. as plain Rust, no FFI, no I/O
//! and no FMI, so that the same code serves the offline tool (`ema-phm`), the Python package
//! and an online health function: whatever drives the actuator hands sampled signals in and
//! gets numbers back.
//!
//! - [`correlation`]: the correlation coefficient C of eq. 2 between an actual and a monitor
//!   response;
//! - [`spectrum`]: amplitude spectra and the lines the paper reads (f_M and its fractions);
//! - [`trend`]: how a quantity moves over increasing fault levels (monotonic, span);
//! - [`fault_map`]: curves P = f(G1) for levels of G2, their checks and dispersion bands;
//! - [`identify`]: fault levels from measured P by intersecting the maps' bands (the paper's
//!   two-fault method);
//! - [`estimate`]: several faults at once from many features, with an error model, intervals
//!   and a consistency figure (beyond the paper);
//! - [`rul`]: degradation laws over flights (linear, exponential, seeded random walk), the
//!   trend fitted to the estimated levels and the remaining useful life with its band.
//! - [`online`]: the same quantities online, sample by sample: C over a sliding window by
//!   running sums, precursor lines by Goertzel filters, the estimate and health state from
//!   maps built for a periodic command (the health FMU's model).

#![warn(missing_docs)]

pub mod correlation;
pub mod estimate;
pub mod fault_map;
pub mod identify;
pub mod online;
pub mod rul;
pub mod spectrum;
pub mod trend;
