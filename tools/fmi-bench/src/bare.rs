//! The layer alone over a minimal model (see the crate documentation). Compiled into the
//! library and, by `#[path]`, into the example `bare_fmu`, as `null.rs` is.

use std::sync::OnceLock;

use fmi_layer_common::{Description, Model, ModelError};
use fmu_common::{common_outputs, description, inputs};

/// Fixed, as the do-nothing model's.
pub const BARE_GUID: &str = "{fmi-bench-bare-fmu-1}";

/// The layer alone: the two inputs and six common outputs, values kept in an array.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct BareFmu {
    values: [f64; 16],
}

impl Model for BareFmu {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            let mut vars = inputs();
            vars.extend(common_outputs());
            Description::with_guid(
                description("bare_fmu", "The FMI layer over a model that stores values", vars),
                BARE_GUID,
            )
        })
    }

    fn new() -> Self {
        BareFmu { values: [0.0; 16] }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        // The layer has checked `vr` against the table: inputs 1, 2 and outputs 10..=15.
        Ok(self.values[vr as usize & 15])
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        self.values[vr as usize & 15] = v;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        Ok(())
    }

    fn do_step(&mut self, _t_end: f64) -> Result<(), ModelError> {
        Ok(())
    }
}
