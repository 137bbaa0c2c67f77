//! Per-instance data and logging. Everything an instance needs is here, owned by the boxed
//! [`Instance`] behind the handle the importer holds: no static mutable state besides the
//! handle registry, so instances in one process and in several threads are independent.
//!
//! Log messages are collected while a call runs and handed to the importer's logger after
//! the layer has let go of the instance: a logger that calls back into the FMU (even into
//! the same instance, or frees it) then finds no live Rust reference to alias.

use std::collections::HashMap;
use std::ffi::CString;

use model_description::LOG_CATEGORIES;

use crate::status;
use crate::{Description, Layer, Model};

/// Index of a log category in [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Error = 0,
    Fatal = 1,
    Warning = 2,
    Calls = 3,
    Model = 4,
}

impl Category {
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].name
    }
}

/// The categories on when logging is switched on without naming any (at instantiation with
/// loggingOn, or SetDebugLogging with no categories): all but the per-call trace
/// (`logCalls`), which a host must ask for by name. Tools commonly instantiate with logging
/// on; a trace message built for every call would cost them 1.3 us a call, several times a
/// small step's own cost.
const DEFAULT_ON: [bool; 5] = [true, true, true, false, true];

/// The layer-owned part of an instance that is saved with an FMU state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Clock {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The next expected communication point: the last one plus its step size, computed
    /// the way an importer computes it.
    pub time: f64,
    /// The size of the last step (0 before the first): the unit of the tolerance on the
    /// next communication point.
    pub last_step: f64,
    /// Time since `start_time` as a compensated sum of the step sizes (`elapsed` +
    /// `elapsed_error`): the time the model is advanced to, exact to far below an internal
    /// step at any `start_time` and after any number of steps.
    pub elapsed: f64,
    pub elapsed_error: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock { start_time: 0.0, stop_time: None, time: 0.0, last_step: 0.0, elapsed: 0.0, elapsed_error: 0.0 }
    }
}

impl Clock {
    pub fn new(start_time: f64, stop_time: Option<f64>) -> Clock {
        Clock { start_time, stop_time, time: start_time, ..Clock::default() }
    }

    /// The model time after a step of `h`: `elapsed + h` by Knuth's two-sum, the rounding
    /// error carried in `elapsed_error`.
    #[inline]
    pub fn elapsed_after(&self, h: f64) -> (f64, f64) {
        let s = self.elapsed + h;
        let bp = s - self.elapsed;
        let err = (self.elapsed - (s - bp)) + (h - bp);
        let total = self.elapsed_error + err;
        let hi = s + total;
        (hi, total - (hi - s))
    }
}

/// Everything that makes up an instance's FMU state: the state machine's state, the clock
/// and the model value.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound(
    serialize = "M: serde::Serialize, S: serde::Serialize",
    deserialize = "M: serde::de::DeserializeOwned, S: serde::de::DeserializeOwned"
))]
pub struct Snapshot<M, S> {
    pub state: S,
    pub clock: Clock,
    pub model: M,
}

/// One log message waiting for delivery.
#[derive(Debug, Clone)]
pub struct Message {
    pub status: i32,
    pub category: Category,
    pub text: String,
}

/// One FMU instance of layer `L`. The fields are the layers' to use; an importer only ever
/// holds the registry handle.
pub struct Instance<M: Model, L: Layer> {
    /// `M::description()`, at hand for the per-value lookups of the get and set calls.
    pub description: &'static Description,
    pub name: CString,
    pub callbacks: L::Callbacks,
    pub logging_on: bool,
    pub categories: [bool; 5],
    pub state: L::State,
    pub clock: Clock,
    pub model: M,
    /// The FMU states handed out by the get/deserialize functions, by handle. Owned here,
    /// so freeing the instance frees the ones the importer never freed, and a state handle
    /// is looked up, never dereferenced.
    pub saved: HashMap<usize, Snapshot<M, L::State>>,
    pub pending: Vec<Message>,
}

/// Turns text into a C string, replacing interior NULs so the text is never cut short.
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

impl<M: Model, L: Layer> Instance<M, L> {
    pub fn new(name: CString, callbacks: L::Callbacks, logging_on: bool) -> Self {
        Instance {
            description: M::description(),
            name,
            callbacks,
            logging_on,
            categories: if logging_on { DEFAULT_ON } else { [false; 5] },
            state: L::INSTANTIATED,
            clock: Clock::default(),
            model: M::new(),
            saved: HashMap::new(),
            pending: Vec::new(),
        }
    }

    pub fn state(&self) -> L::State {
        self.state
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    /// Back to the instantiated state with start values (the reset functions).
    pub fn reset(&mut self) {
        self.model = M::new();
        self.clock = Clock::default();
        self.state = L::INSTANTIATED;
        self.log_model("reset to the instantiated state with start values");
    }

    /// Whether a message of this category reaches the logger. Errors and fatal errors are
    /// not debug output: they are always passed on, so a failing call is never silent.
    #[inline]
    pub fn enabled(&self, cat: Category) -> bool {
        match cat {
            Category::Error | Category::Fatal => true,
            _ => self.logging_on && self.categories[cat as usize],
        }
    }

    pub fn log(&mut self, status: i32, category: Category, text: &str) {
        if self.enabled(category) {
            self.pending.push(Message { status, category, text: text.to_string() });
        }
    }

    pub fn log_error(&mut self, text: &str) {
        self.log(status::ERROR, Category::Error, text);
    }

    #[inline]
    pub fn log_call(&mut self, text: impl FnOnce() -> String) {
        if self.enabled(Category::Calls) {
            self.log(status::OK, Category::Calls, &text());
        }
    }

    pub fn log_model(&mut self, text: &str) {
        self.log(status::OK, Category::Model, text);
    }

    /// Switches log categories by name (the SetDebugLogging functions): no names switches
    /// all off, or all but the per-call trace on (`DEFAULT_ON`); otherwise the listed
    /// ones. Every name is checked before anything changes.
    pub fn set_logging(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        let mut idx = Vec::with_capacity(names.len());
        for name in names {
            match LOG_CATEGORIES.iter().position(|c| c.name == name) {
                Some(k) => idx.push(k),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!("unknown log category {name:?}; declared: {}", known.join(", ")));
                }
            }
        }
        if idx.is_empty() {
            self.categories = if on { DEFAULT_ON } else { [false; 5] };
        } else {
            for k in idx {
                self.categories[k] = on;
            }
        }
        self.logging_on = self.categories.iter().any(|&c| c);
        Ok(())
    }

    /// The messages of this call with what delivering them needs, so that the caller can
    /// let go of the instance first.
    #[inline]
    pub fn take_messages(&mut self) -> Option<(L::Callbacks, CString, Vec<Message>)> {
        if self.pending.is_empty() {
            return None;
        }
        Some((self.callbacks, self.name.clone(), std::mem::take(&mut self.pending)))
    }
}
