//! Per-instance data and logging. Everything an instance needs is here, owned by the boxed
//! [`Instance`] behind the handle the importer holds: no static mutable state besides the
//! handle registry, so instances in one process and in several threads are independent.
//!
//! Log messages are collected while a call runs and handed to the importer's logger after
//! the layer has let go of the instance: a logger that calls back into the FMU (even into
//! the same instance, or frees it) then finds no live Rust reference to alias.

use std::collections::HashMap;
use std::ffi::{CStr, CString};

use model_description::LOG_CATEGORIES;

use crate::ffi::*;
use crate::states::State;
use crate::Model;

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
#[serde(bound = "")]
pub struct Snapshot<M: Model> {
    pub state: State,
    pub clock: Clock,
    pub model: M,
}

/// One log message waiting for delivery.
#[derive(Debug, Clone)]
pub struct Message {
    pub status: fmi2Status,
    pub category: Category,
    pub text: String,
}

/// One FMU instance.
pub struct Instance<M: Model> {
    pub(crate) name: CString,
    pub(crate) callbacks: fmi2CallbackFunctions,
    pub(crate) logging_on: bool,
    pub(crate) categories: [bool; 5],
    pub(crate) state: State,
    pub(crate) clock: Clock,
    pub(crate) model: M,
    /// The FMU states handed out by fmi2GetFMUstate / fmi2DeSerializeFMUstate, by handle.
    /// Owned here, so fmi2FreeInstance frees the ones the importer never freed, and a
    /// state handle is looked up, never dereferenced.
    pub(crate) saved: HashMap<usize, Snapshot<M>>,
    pub(crate) pending: Vec<Message>,
}

/// Turns text into a C string, replacing interior NULs so the text is never cut short.
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

/// Sends messages to an importer's logger, always as `("%s", text)` so a '%' in the text
/// is printed, not interpreted.
///
/// # Safety
/// `callbacks.logger`, if set, must be a valid fmi2CallbackLogger, and
/// `callbacks.componentEnvironment` what it expects.
pub unsafe fn deliver(callbacks: &fmi2CallbackFunctions, instance_name: &CStr, messages: Vec<Message>) {
    let Some(logger) = callbacks.logger else { return };
    for m in messages {
        let cat = c_text(m.category.name());
        let msg = c_text(&m.text);
        // SAFETY: the importer's logger, called with the argument types fmi2CallbackLogger
        // declares and one variadic `char*` that "%s" consumes; every string is
        // NUL-terminated and outlives the call.
        unsafe {
            logger(callbacks.componentEnvironment, instance_name.as_ptr(), m.status, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr());
        }
    }
}

impl<M: Model> Instance<M> {
    pub(crate) fn new(name: CString, callbacks: fmi2CallbackFunctions, logging_on: bool) -> Self {
        Instance {
            name,
            callbacks,
            logging_on,
            categories: [logging_on; 5],
            state: State::Instantiated,
            clock: Clock::default(),
            model: M::new(),
            saved: HashMap::new(),
            pending: Vec::new(),
        }
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    /// Whether a message of this category reaches the logger. Errors and fatal errors are
    /// not debug output: they are always passed on, so a failing call is never silent.
    pub fn enabled(&self, cat: Category) -> bool {
        match cat {
            Category::Error | Category::Fatal => true,
            _ => self.logging_on && self.categories[cat as usize],
        }
    }

    pub fn log(&mut self, status: fmi2Status, category: Category, text: &str) {
        if self.enabled(category) {
            self.pending.push(Message { status, category, text: text.to_string() });
        }
    }

    pub fn log_error(&mut self, text: &str) {
        self.log(FMI2_ERROR, Category::Error, text);
    }

    pub fn log_call(&mut self, text: impl FnOnce() -> String) {
        if self.enabled(Category::Calls) {
            self.log(FMI2_OK, Category::Calls, &text());
        }
    }

    pub fn log_model(&mut self, text: &str) {
        self.log(FMI2_OK, Category::Model, text);
    }

    /// The messages of this call with what delivering them needs, so that the caller can
    /// let go of the instance first.
    pub(crate) fn take_messages(&mut self) -> Option<(fmi2CallbackFunctions, CString, Vec<Message>)> {
        if self.pending.is_empty() {
            return None;
        }
        Some((self.callbacks, self.name.clone(), std::mem::take(&mut self.pending)))
    }
}
