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
//! Modules: [`params`] (the one parameter table), [`command`] (generators and the standard
//! commands), [`faults`], [`controller`] (the ACE, shared by both models), [`bldc`] (back-EMF,
//! Table 1, relays, R-L lines, torque), [`friction`] (Borello), [`mechanics`] (2-DOF, backlash,
//! stops), [`sensors`] (ADC, seeded noise, offset), [`ema`] (the detailed model), [`monitor`],
//! [`sim`] (driving a model through a command, signal measures).
//!
//! See `README.md` in the crate for the parameter table with the reason for each value, the
//! calibration and the accuracy figures.

pub mod bldc;
pub mod command;
pub mod controller;
pub mod ema;
pub mod error;
pub mod faults;
pub mod friction;
pub mod mechanics;
pub mod monitor;
pub mod params;
pub mod sensors;
pub mod sim;

pub use command::{Command, StandardCommand};
pub use controller::Controller;
pub use ema::{Ema, EmaState, Inputs, Outputs};
pub use error::{ErrorKind, ModelError};
pub use faults::{Fault, Faults};
pub use monitor::{Monitor, MonitorState};
pub use params::{ParamInfo, Params, UsedBy, PARAMS};
