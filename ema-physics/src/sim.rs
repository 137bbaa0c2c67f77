//! Driving either model through a command the way a co-simulation master does (inputs held
//! over each communication interval), plus the small signal measures the tests and the
//! benchmark use (RMS relative error, windowed single-frequency DFT).

use crate::command::{Command, StandardCommand};
use crate::ema::{Ema, Inputs, Outputs};
use crate::error::ModelError;
use crate::monitor::Monitor;
use crate::params::Params;

/// What both models offer to whoever drives them: a co-simulation master (`run`), the FMU
/// binding (`fmu-common`, which also saves and restores them, hence the serde bounds) and the
/// benchmarks. The one definition of a model's interface.
pub trait Model: Clone + Send + serde::Serialize + serde::de::DeserializeOwned {
    /// A model in its initial state (checks the parameters).
    fn from_params(params: Params) -> Result<Self, ModelError>;
    /// The parameter set the model was built with.
    fn params(&self) -> &Params;
    /// Checks a state restored from outside (its parameters, its grid position).
    fn check_restored(&self) -> Result<(), ModelError>;
    /// Sets the inputs (refused if not finite), held from the next grid point.
    fn set_inputs(&mut self, i: Inputs) -> Result<(), ModelError>;
    /// The inputs in force.
    fn inputs(&self) -> Inputs;
    /// Advances to exactly `t_end` (the grid discipline of docs/architecture.md).
    fn advance_to(&mut self, t_end: f64);
    /// The model's time, in seconds.
    fn time(&self) -> f64;
    /// The internal step, in seconds.
    fn step_size(&self) -> f64;
    /// The outputs at `time()`.
    fn outputs(&self) -> Outputs;
    /// Closes or opens the position loop.
    fn set_closed_loop(&mut self, on: bool);
    /// Whether the position loop is closed.
    fn closed_loop(&self) -> bool;
}

/// The trait by the models' inherent methods of the same names.
macro_rules! model_by_inherent_methods {
    ($t:ty) => {
        impl Model for $t {
            fn from_params(params: Params) -> Result<Self, ModelError> {
                <$t>::new(params)
            }
            fn params(&self) -> &Params {
                <$t>::params(self)
            }
            fn check_restored(&self) -> Result<(), ModelError> {
                <$t>::check_restored(self)
            }
            fn set_inputs(&mut self, i: Inputs) -> Result<(), ModelError> {
                <$t>::set_inputs(self, i)
            }
            fn inputs(&self) -> Inputs {
                <$t>::inputs(self)
            }
            fn advance_to(&mut self, t_end: f64) {
                <$t>::advance_to(self, t_end)
            }
            fn time(&self) -> f64 {
                <$t>::time(self)
            }
            fn step_size(&self) -> f64 {
                <$t>::step_size(self)
            }
            fn outputs(&self) -> Outputs {
                <$t>::outputs(self)
            }
            fn set_closed_loop(&mut self, on: bool) {
                <$t>::set_closed_loop(self, on)
            }
            fn closed_loop(&self) -> bool {
                <$t>::closed_loop(self)
            }
        }
    };
}
model_by_inherent_methods!(Ema);
model_by_inherent_methods!(Monitor);

/// Sampled outputs: `t[k]` and `y[k]`, k = 0 is the initial state.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Sample times, in seconds.
    pub t: Vec<f64>,
    /// The outputs at each sample time.
    pub y: Vec<Outputs>,
}

/// The output signals by name, in `Outputs` order.
pub const SIGNALS: [&str; 6] =
    ["user_position", "user_velocity", "motor_position", "motor_velocity", "motor_torque", "current_reference"];

impl Trace {
    /// One signal by its `SIGNALS` index.
    pub fn signal(&self, k: usize) -> Vec<f64> {
        self.y
            .iter()
            .map(|o| match k {
                0 => o.user_position,
                1 => o.user_velocity,
                2 => o.motor_position,
                3 => o.motor_velocity,
                4 => o.motor_torque,
                _ => o.current_reference,
            })
            .collect()
    }
}

/// Runs `m` from its current time for `duration` with communication interval `dt`; the
/// command (and `load_torque`) are sampled at the start of each interval and held.
pub fn run<M: Model>(m: &mut M, cmd: &Command, load_torque: f64, duration: f64, dt: f64) -> Trace {
    let t0 = m.time();
    let n = (duration / dt).round() as usize;
    let mut tr = Trace { t: Vec::with_capacity(n + 1), y: Vec::with_capacity(n + 1) };
    tr.t.push(t0);
    tr.y.push(m.outputs());
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        m.set_inputs(Inputs { command_position: cmd.value(t), load_torque }).expect("finite command");
        let te = t0 + (k + 1) as f64 * dt;
        m.advance_to(te);
        tr.t.push(te);
        tr.y.push(m.outputs());
    }
    tr
}

/// Runs a standard command from rest, in its loop configuration, at its sampling interval.
pub fn run_standard<M: Model>(m: &mut M, c: StandardCommand) -> Trace {
    m.set_closed_loop(c.closed_loop());
    run(m, &c.command(), 0.0, c.duration(), c.sample_interval())
}

/// RMS of (a - b) over RMS of b (b is the reference); 0 when both are identically zero.
pub fn rms_relative_error(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (mut e, mut r) = (0.0, 0.0);
    for k in 0..n {
        e += (a[k] - b[k]).powi(2);
        r += b[k].powi(2);
    }
    if r == 0.0 {
        if e == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (e / r).sqrt()
    }
}

/// Amplitude of the component at frequency `f` \[Hz\] of `x` sampled at `dt`, mean removed,
/// Hann window (amplitude-corrected).
pub fn dft_amplitude(x: &[f64], dt: f64, f: f64) -> f64 {
    Windowed::new(x).amplitude(dt, f)
}

/// A mean-removed, Hann-windowed copy of a signal, for repeated single-frequency DFTs.
pub struct Windowed {
    y: Vec<f64>,
    wsum: f64,
}

impl Windowed {
    /// The windowed copy of `x`.
    pub fn new(x: &[f64]) -> Windowed {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n.max(1) as f64;
        let mut wsum = 0.0;
        let y = x
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let w = if n > 1 {
                    0.5 - 0.5 * libm::cos(2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64)
                } else {
                    1.0
                };
                wsum += w;
                (v - mean) * w
            })
            .collect();
        Windowed { y, wsum }
    }

    /// Amplitude at `f` \[Hz\]: Goertzel recurrence, O(n) without a trig call per sample.
    pub fn amplitude(&self, dt: f64, f: f64) -> f64 {
        if self.wsum == 0.0 {
            return 0.0;
        }
        let w = 2.0 * std::f64::consts::PI * f * dt;
        let coeff = 2.0 * libm::cos(w);
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for &v in &self.y {
            let s0 = v + coeff * s1 - s2;
            s2 = s1;
            s1 = s0;
        }
        let p = s1 * s1 + s2 * s2 - coeff * s1 * s2;
        2.0 * p.max(0.0).sqrt() / self.wsum
    }
}

/// Frequency \[Hz\] and amplitude of the largest DFT amplitude of `x` in [f_lo, f_hi], scanned
/// at `df`.
pub fn peak_frequency(x: &[f64], dt: f64, f_lo: f64, f_hi: f64, df: f64) -> (f64, f64) {
    let wx = Windowed::new(x);
    let mut best = (f_lo, 0.0);
    let n = ((f_hi - f_lo) / df).floor() as usize;
    for k in 0..=n {
        let f = f_lo + k as f64 * df;
        let a = wx.amplitude(dt, f);
        if a > best.1 {
            best = (f, a);
        }
    }
    best
}
