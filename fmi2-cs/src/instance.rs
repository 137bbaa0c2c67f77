//! Per-instance data and logging. Everything an instance needs is here, owned by the boxed
//! [`Instance`] the importer holds as `fmi2Component`: no static mutable state, so
//! instances in one process and in several threads are independent.

use std::ffi::CString;

use model_description::LOG_CATEGORIES;

use crate::ffi::*;
use crate::states::State;
use crate::Model;

/// Marks a live instance; checked before every use so that a freed or foreign pointer is
/// caught in the common cases instead of being used as an instance.
pub const INSTANCE_MAGIC: u64 = 0x464d_4932_4353_494e; // "FMI2CSIN"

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
    /// The next expected communication point (the last one plus its step size).
    pub time: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock { start_time: 0.0, stop_time: None, time: 0.0 }
    }
}

/// One FMU instance.
#[repr(C)]
pub struct Instance<M: Model> {
    /// First field, so the magic can be read before anything else.
    pub(crate) magic: u64,
    /// Second field, also before anything model-specific: the address of the model's GUID
    /// string. An instance of another model built on this layer (say, an `ema` instance
    /// passed to `ema_monitor`'s functions in the same process) has the same magic but a
    /// different tag, and is refused.
    pub(crate) model_tag: *const u8,
    pub(crate) name: CString,
    pub(crate) callbacks: fmi2CallbackFunctions,
    pub(crate) logging_on: bool,
    pub(crate) categories: [bool; 5],
    pub(crate) state: State,
    pub(crate) clock: Clock,
    pub(crate) model: M,
}

/// Turns text into a C string, replacing interior NULs so the text is never cut short.
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

/// Sends one message to an importer's logger, always as `("%s", text)` so a '%' in the text
/// is printed, not interpreted.
///
/// # Safety
/// `callbacks.logger`, if set, must be a valid fmi2CallbackLogger.
pub unsafe fn send_log(
    callbacks: &fmi2CallbackFunctions,
    instance_name: &CString,
    status: fmi2Status,
    category: Category,
    text: &str,
) {
    if let Some(logger) = callbacks.logger {
        let cat = c_text(category.name());
        let msg = c_text(text);
        logger(
            callbacks.componentEnvironment,
            instance_name.as_ptr(),
            status,
            cat.as_ptr(),
            c"%s".as_ptr(),
            msg.as_ptr(),
        );
    }
}

impl<M: Model> Instance<M> {
    pub(crate) fn new(name: CString, callbacks: fmi2CallbackFunctions, logging_on: bool) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
            model_tag: M::description().guid.as_ptr(),
            name,
            callbacks,
            logging_on,
            categories: [logging_on; 5],
            state: State::Instantiated,
            clock: Clock::default(),
            model: M::new(),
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

    pub fn log(&self, status: fmi2Status, cat: Category, text: &str) {
        if self.enabled(cat) {
            // SAFETY: the callbacks were supplied by the importer at fmi2Instantiate and
            // must stay valid for the instance's lifetime (FMI 2.0, 2.1.5).
            unsafe { send_log(&self.callbacks, &self.name, status, cat, text) }
        }
    }

    pub fn log_error(&self, text: &str) {
        self.log(FMI2_ERROR, Category::Error, text);
    }

    pub fn log_call(&self, text: impl FnOnce() -> String) {
        if self.enabled(Category::Calls) {
            self.log(FMI2_OK, Category::Calls, &text());
        }
    }

    pub fn log_model(&self, text: &str) {
        self.log(FMI2_OK, Category::Model, text);
    }
}
