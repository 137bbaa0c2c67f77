//! Collection of the FMUs' log messages, so that a failing FMI call can say what the FMU
//! reported. The `fmi` crate forwards the FMU's logger callback to the `log` facade; the
//! collector here keeps the last warnings and errors of each thread.
//!
//! The library never installs it itself: the global logger belongs to the application. The
//! `ema-phm` binary (and the tests and bench) call [`install`]; another application can
//! forward records to [`collect`] from its own logger instead.

use std::cell::RefCell;

/// How many messages are kept per thread: enough for the error of one call and its context.
const KEPT: usize = 8;

thread_local! {
    /// Messages the FMU sent to the logger callback on this thread (warnings and errors).
    static FMU_MESSAGES: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

/// The `log` logger that keeps the FMU's warnings and errors for [`take`].
struct Collector;

impl log::Log for Collector {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            collect(r);
        }
    }
    fn flush(&self) {}
}

static COLLECTOR: Collector = Collector;

/// Install the collector as the process's `log` logger (once; a no-op if the application
/// already installed a logger, in which case FMU messages go to that one).
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&COLLECTOR).is_ok() {
            log::set_max_level(log::LevelFilter::Warn);
        }
    });
}

/// Keep one record for [`take`] (for applications with their own logger).
pub fn collect(r: &log::Record) {
    let msg = format!("[{} {}] {}", r.target(), r.level(), r.args());
    FMU_MESSAGES.with(|m| {
        let mut m = m.borrow_mut();
        m.push(msg);
        let n = m.len();
        if n > KEPT {
            m.drain(..n - KEPT);
        }
    });
}

/// The messages collected on this thread since the last call.
pub fn take() -> Vec<String> {
    FMU_MESSAGES.with(|m| std::mem::take(&mut *m.borrow_mut()))
}
