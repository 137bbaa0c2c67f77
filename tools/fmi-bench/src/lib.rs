//! A model that does no work, bound to the FMI layer the way the real FMUs are: the same
//! variable rows (`fmu_common`'s inputs, common outputs, closed-loop switch, built-in command
//! and the monitor's parameters), the same `fmu_common::Binding` get/set and stepping path,
//! and the same finite-output check after each step; only the physics is replaced by
//! [`null::Idle`], which holds its inputs and time and computes nothing. What a host measures on
//! it per call is the layer's and the binding's cost (issue 12), with the C do-nothing FMU
//! (`c/null_fmu.c`) as the floor.
//!
//! [`bare::BareFmu`] is the layer alone: a minimal `Model` over the same inputs and outputs that
//! stores what is set and returns it, with no binding in between (example `bare_fmu`).
//!
//! Each model is a file of its own that the library and its example both compile, so the
//! example exports a model of its own crate, as the FMU crates do (which lets the compiler
//! inline the model's small functions into the exported ones there, as it does in `fmu-ema`).

pub mod bare;
pub mod null;

pub use bare::{BareFmu, BARE_GUID};
pub use null::{Idle, NullFmu, GUID, MODEL_IDENTIFIER};
