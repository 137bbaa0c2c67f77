//! # ema-physics
//!
//! Simulation core of an aircraft flight-control electromechanical actuator (EMA) with
//! progressive faults, after Maggiore, Dalla Vedova et al., "Evaluation of the Correlation
//! Coefficient as a Prognostic Indicator for Electromechanical Servomechanism Failures"
//! (sections 3 to 5), and of its ideal monitoring model (section 4).
//!
//! Plain Rust: no FFI, no I/O, deterministic. Both models are plain values (`Clone`, serde)
//! so the FMU layer can save and restore them bit-exactly.
//!
//! Public: the modules [`command`] (generators and the standard commands) and [`sim`]
//! (driving a model through a command, the model trait, signal measures), and the items
//! re-exported at the root: the contract of docs/architecture.md. Inside, free to change:
//! `params` (the one parameter table), `faults`, `controller` (the ACE, shared by both
//! models), `bldc` (back-EMF, Table 1, relays, R-L lines, torque), `coil_short` (the per-phase
//! coil model with the shorted turns' loops), `friction` (Borello),
//! `mechanics` (2-DOF, backlash, stops), `sensors` (ADC, seeded noise, offset), `ema` (the
//! detailed model), `monitor`.
//!
//! See `README.md` in the crate for the parameter table with the reason for each value, the
//! calibration and the accuracy figures.

#![warn(missing_docs)]

// The contract (docs/architecture.md) is what the crate root re-exports, plus `command` and
// `sim`; the model's parts stay inside, free to change.
mod bldc;
mod coil_short;
pub mod command;
mod controller;
mod ema;
mod error;
mod faults;
mod friction;
mod mechanics;
mod monitor;
mod params;
mod sensors;
pub mod sim;

pub use command::{Command, StandardCommand};
pub use controller::Controller;
pub use ema::{Ema, EmaState, Inputs, Outputs};
pub use error::{ErrorKind, ModelError};
pub use faults::{Fault, Faults};
pub use monitor::{Monitor, MonitorState};
pub use params::{ParamInfo, Params, UsedBy, PARAMS};
