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
    /// `logStatusError`: errors (illegal calls, invalid arguments, rejected values); always
    /// delivered.
    Error = 0,
    /// `logStatusFatal`: fatal errors (a caught panic); always delivered.
    Fatal = 1,
    /// `logStatusWarning`: warnings, e.g. a call that failed with a status below Error.
    Warning = 2,
    /// `logCalls`: the trace of every call with its arguments; off unless asked for by name.
    Calls = 3,
    /// `logModel`: model events (initialization, reset, state restore).
    Model = 4,
}

impl Category {
    /// The category's name as declared in the model description and passed to the logger.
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
    /// The experiment's start time, in `s` (`startTime` of fmi2SetupExperiment /
    /// fmi3EnterInitializationMode); 0 before the experiment is set up.
    pub start_time: f64,
    /// The experiment's stop time, in `s`, if the importer gave one: no step may end past it
    /// (within the communication-point tolerance).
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
    /// The low part of the compensated sum: the rounding error of `elapsed`, so that the model time
    /// is `elapsed + elapsed_error` to far better than an ulp of `elapsed`.
    pub elapsed_error: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock { start_time: 0.0, stop_time: None, time: 0.0, last_step: 0.0, elapsed: 0.0, elapsed_error: 0.0 }
    }
}

impl Clock {
    /// The clock of an experiment set up with this start and stop time, before its first step: the
    /// next communication point is `start_time`.
    pub fn new(start_time: f64, stop_time: Option<f64>) -> Clock {
        Clock { start_time, stop_time, time: start_time, ..Clock::default() }
    }

    /// The model time after a step of `h`: `elapsed + h` with its exact rounding error,
    /// carried in `elapsed_error`.
    ///
    /// The sum runs from step to step, so its chain of dependent additions bounds how fast
    /// steps can follow each other (about 10 ns of a do-nothing step with Knuth's two-sum,
    /// 6 additions deep). Once `|elapsed| >= |h|` (every step of a run after its first, at a
    /// constant step) Dekker's fast two-sum gives the same exact error in 2 additions; both
    /// are exact, so the bits are the same ([`Clock::elapsed_after_two_sum`], the tests).
    #[inline]
    pub fn elapsed_after(&self, h: f64) -> (f64, f64) {
        let s = self.elapsed + h;
        let err =
            if self.elapsed.abs() >= h.abs() { h - (s - self.elapsed) } else { two_sum_error(self.elapsed, h, s) };
        let total = self.elapsed_error + err;
        let hi = s + total;
        (hi, total - (hi - s))
    }

    /// [`Clock::elapsed_after`] with Knuth's two-sum for every step: the reference.
    pub fn elapsed_after_two_sum(&self, h: f64) -> (f64, f64) {
        let s = self.elapsed + h;
        let err = two_sum_error(self.elapsed, h, s);
        let total = self.elapsed_error + err;
        let hi = s + total;
        (hi, total - (hi - s))
    }
}

/// The exact error of `s = a + b` by Knuth's two-sum (any magnitudes).
#[inline]
fn two_sum_error(a: f64, b: f64, s: f64) -> f64 {
    let bp = s - a;
    (a - (s - bp)) + (b - bp)
}

/// Everything that makes up an instance's FMU state: the state machine's state, the clock
/// and the model value.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound(
    serialize = "M: serde::Serialize, S: serde::Serialize",
    deserialize = "M: serde::de::DeserializeOwned, S: serde::de::DeserializeOwned"
))]
pub struct Snapshot<M, S> {
    /// The state-machine state when the snapshot was taken; restoring it puts the instance back in
    /// this state.
    pub state: S,
    /// The experiment clock when the snapshot was taken.
    pub clock: Clock,
    /// A clone of the model binding when the snapshot was taken.
    pub model: M,
}

/// One log message waiting for delivery.
#[derive(Debug, Clone)]
pub struct Message {
    /// The status the message is logged with (a [`crate::status`] code).
    pub status: i32,
    /// The log category, which names it to the logger.
    pub category: Category,
    /// The message, without the instance name (the logger is given that separately).
    pub text: String,
}

/// One FMU instance of layer `L`. The fields are the layers' to use; an importer only ever
/// holds the registry handle.
pub struct Instance<M: Model, L: Layer> {
    /// `M::description()`, at hand for the per-value lookups of the get and set calls.
    pub description: &'static Description,
    /// The instance name the importer gave, passed back to its logger.
    pub name: CString,
    /// The importer's callbacks ([`Layer::Callbacks`]: its logger among them), copied at
    /// instantiation.
    pub callbacks: L::Callbacks,
    /// Whether any log category is on; kept equal to `categories.iter().any(..)` by
    /// [`Instance::new`] and [`Instance::set_logging`], so a disabled logger costs one load.
    pub logging_on: bool,
    /// Which of the [`LOG_CATEGORIES`] are on, indexed by [`Category`]. Error and Fatal messages
    /// are delivered whatever these say (see [`Instance::enabled`]).
    pub categories: [bool; 5],
    /// The state-machine state, which the state table checks every call against.
    pub state: L::State,
    /// The experiment clock (start, stop, next communication point), saved with FMU states.
    pub clock: Clock,
    /// The model binding's value.
    pub model: M,
    /// The FMU states handed out by the get/deserialize functions, by handle. Owned here,
    /// so freeing the instance frees the ones the importer never freed, and a state handle
    /// is looked up, never dereferenced.
    pub saved: HashMap<usize, Snapshot<M, L::State>>,
    /// The log messages of the call under way, delivered to the logger when the layer has let go of
    /// the instance.
    pub pending: Vec<Message>,
    /// The resource location given at instantiation, handed to the model again on reset.
    pub resource_location: Option<String>,
}

/// Turns text into a C string, replacing interior NULs so the text is never cut short.
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

impl<M: Model, L: Layer> Instance<M, L> {
    /// A new instance in the instantiated state, with the model at its start values, a default
    /// clock, and logging of every category but `logCalls` on if `logging_on`.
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
            resource_location: None,
        }
    }

    /// Keeps the resource location and hands it to the model.
    pub fn set_resource_location(&mut self, location: Option<String>) {
        self.model.set_resource_location(location.as_deref());
        self.resource_location = location;
    }

    /// The current state-machine state.
    pub fn state(&self) -> L::State {
        self.state
    }

    /// The model binding's value, read-only.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Back to the instantiated state with start values (the reset functions).
    pub fn reset(&mut self) {
        self.model = M::new();
        self.model.set_resource_location(self.resource_location.as_deref());
        self.clock = Clock::default();
        self.state = L::INSTANTIATED;
        self.log_model("reset to the instantiated state with start values");
    }

    /// Whether a message of this category reaches the logger. Errors and fatal errors are
    /// not debug output: they are always passed on, so a failing call is never silent.
    ///
    /// One load for a debug category: `logging_on` is true exactly when some category is on
    /// (`new` and `set_logging` keep it so), so a category that is on implies it.
    #[inline]
    pub fn enabled(&self, cat: Category) -> bool {
        match cat {
            Category::Error | Category::Fatal => true,
            _ => self.categories[cat as usize],
        }
    }

    /// Queues a message of this status and category for the logger, if the category is on
    /// ([`Instance::enabled`]).
    pub fn log(&mut self, status: i32, category: Category, text: &str) {
        if self.enabled(category) {
            self.pending.push(Message { status, category, text: text.to_string() });
        }
    }

    /// Queues an Error message in `logStatusError` (always delivered).
    pub fn log_error(&mut self, text: &str) {
        self.log(status::ERROR, Category::Error, text);
    }

    #[inline]
    /// Queues a `logCalls` trace message, built by `text` only when that category is on, so the
    /// trace costs nothing when off.
    pub fn log_call(&mut self, text: impl FnOnce() -> String) {
        if self.enabled(Category::Calls) {
            self.log(status::OK, Category::Calls, &text());
        }
    }

    /// Queues an OK message in `logModel` (initialization, reset, restore).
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift64*), so the test needs no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        /// A positive value of random mantissa over 2^-60 .. 2^20.
        fn magnitude(&mut self) -> f64 {
            let m = 1.0 + (self.next() >> 11) as f64 / (1u64 << 53) as f64;
            m * 2f64.powi((self.next() % 81) as i32 - 60)
        }
    }

    /// The fast path gives the two-sum's bits: on runs of constant and varying steps from
    /// 0 and from large elapsed times, and on random pairs of every relative magnitude
    /// (both branches, equal magnitudes, elapsed far below and far above the step).
    #[test]
    fn elapsed_after_gives_the_two_sums_bits() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let bits = |(a, b): (f64, f64)| (a.to_bits(), b.to_bits());
        // Interpreted, Miri checks fewer (the arithmetic is the same).
        let (steps, pairs) = if cfg!(miri) { (200, 2_000) } else { (20_000, 200_000) };
        for h in [1e-3, 1e-4, 1e-5, 2e-6, 0.1, 1.0 / 3.0] {
            for start in [0.0, 1e-9, 12345.678] {
                let mut c = Clock { elapsed: start, ..Clock::default() };
                for _ in 0..steps {
                    let next = c.elapsed_after(h);
                    assert_eq!(bits(next), bits(c.elapsed_after_two_sum(h)), "h {h}, at {}", c.elapsed);
                    (c.elapsed, c.elapsed_error) = next;
                }
            }
        }
        let mut fast = 0;
        for _ in 0..pairs {
            let c = Clock { elapsed: rng.magnitude(), elapsed_error: rng.magnitude() * 1e-17, ..Clock::default() };
            let h = if rng.next() & 7 == 0 { c.elapsed } else { rng.magnitude() };
            fast += usize::from(c.elapsed >= h);
            assert_eq!(bits(c.elapsed_after(h)), bits(c.elapsed_after_two_sum(h)), "{} + {h}", c.elapsed);
        }
        assert!(fast > pairs / 4 && fast < pairs * 3 / 4, "both branches are exercised ({fast} of {pairs} fast)");
    }
}
