//! Commands on a time grid: the command signals, the standard commands of the paper as
//! sampled scenarios (`StdCommand::scenario`), and scenarios replaying a command table.
//!
//! The standard commands (amplitudes, slopes, frequency, start time, loop configuration,
//! durations) are those of the one table, `ema_physics::command::StandardCommand`; this
//! module adds only how the tool samples and analyses them:
//! - communication step 2e-5 s (Nyquist 25 kHz: the 3rd multiple of ~2040 Hz is resolved);
//! - the sine and the open-loop step run over shorter windows than the table's durations, so
//!   that the map campaigns stay within their time budget: sine 0.16 s (3 periods), open-loop
//!   step 0.16 s; the high-slope ramp runs 0.42 s (issue 10): its start-up transient ends
//!   before its spectrum window, 0.14-0.42 s (0.28 s: 3.57 Hz resolution), and the surface,
//!   at about 1.07 rad/s, stays clear of the +-0.5 rad stop (the study measures both and its
//!   report states them); the closed-loop step runs over the table's duration;
//! - spectra use the steady part: from 0.06 s for the sine and the steps (one sine period
//!   after the start), from 0.14 s for the ramp.
//!
//! The samples are computed here with the platform's `sin` (as an importer feeding the input
//! would); the FMU's built-in commands use `libm`, which differs by at most 2 ulps on some
//! sine samples (a unit test checks the agreement).

use ema_physics::StandardCommand;
use serde::{Deserialize, Serialize};

/// Default communication step (s).
pub const DEFAULT_DT: f64 = 2e-5;

/// Start time of every standard command (s) (the table's).
pub const START: f64 = ema_physics::command::START;

/// A command signal.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Command {
    /// amp * sin(2 pi f (t - start)) for t >= start, 0 before.
    Sine { freq: f64, amp: f64, start: f64 },
    /// slope * (t - start) for t >= start, 0 before.
    Ramp { slope: f64, start: f64 },
    /// amp for t >= start, 0 before.
    Step { amp: f64, start: f64 },
    /// Piecewise-linear table (held constant outside).
    Table { time: Vec<f64>, value: Vec<f64> },
}

impl Command {
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Command::Sine { freq, amp, start } => {
                if t < *start {
                    0.0
                } else {
                    amp * (2.0 * std::f64::consts::PI * freq * (t - start)).sin()
                }
            }
            Command::Ramp { slope, start } => {
                if t < *start {
                    0.0
                } else {
                    slope * (t - start)
                }
            }
            Command::Step { amp, start } => {
                // half a sample of margin so a step "at" a grid point is applied there
                if t + 1e-12 < *start {
                    0.0
                } else {
                    *amp
                }
            }
            Command::Table { time, value } => interp(time, value, t),
        }
    }
}

impl From<ema_physics::Command> for Command {
    fn from(c: ema_physics::Command) -> Command {
        match c {
            ema_physics::Command::Constant { value } => Command::Table { time: vec![0.0], value: vec![value] },
            ema_physics::Command::Step { amplitude, start } => Command::Step { amp: amplitude, start },
            ema_physics::Command::Ramp { slope, start } => Command::Ramp { slope, start },
            ema_physics::Command::Sine { amplitude, frequency, start } => {
                Command::Sine { freq: frequency, amp: amplitude, start }
            }
        }
    }
}

/// Linear interpolation in a sorted table, constant outside.
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[xs.len() - 1] {
        return ys[ys.len() - 1];
    }
    let i = xs.partition_point(|&v| v <= x) - 1;
    let (x0, x1, y0, y1) = (xs[i], xs[i + 1], ys[i], ys[i + 1]);
    if x1 == x0 {
        y0
    } else {
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }
}

/// The standard commands of the paper (section 6) plus the closed-loop step of section 5a.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum StdCommand {
    Sine,
    Ramp,
    OlStep,
    ClStep,
}

impl StdCommand {
    pub const MAP_COMMANDS: [StdCommand; 3] = [StdCommand::Sine, StdCommand::OlStep, StdCommand::Ramp];
    pub const ALL: [StdCommand; 4] = [StdCommand::Sine, StdCommand::Ramp, StdCommand::OlStep, StdCommand::ClStep];

    pub fn name(self) -> &'static str {
        match self {
            StdCommand::Sine => "sine",
            StdCommand::Ramp => "ramp",
            StdCommand::OlStep => "ol_step",
            StdCommand::ClStep => "cl_step",
        }
    }

    /// The command in the one table of standard commands.
    pub fn standard(self) -> StandardCommand {
        match self {
            StdCommand::Sine => StandardCommand::Sine,
            StdCommand::Ramp => StandardCommand::Ramp,
            StdCommand::OlStep => StandardCommand::OlStep,
            StdCommand::ClStep => StandardCommand::ClStep,
        }
    }

    /// Label for titles, from the table's values ("sine 20 Hz 0.001 rad").
    pub fn label(self) -> String {
        match (self, self.standard().command()) {
            (_, ema_physics::Command::Sine { amplitude, frequency, .. }) => {
                format!("sine {frequency} Hz {amplitude} rad")
            }
            (_, ema_physics::Command::Ramp { slope, .. }) => format!("high-slope ramp {slope} rad/s"),
            (StdCommand::OlStep, ema_physics::Command::Step { amplitude, .. }) => {
                format!("open-loop step {amplitude} rad")
            }
            (_, ema_physics::Command::Step { amplitude, .. }) => format!("closed-loop step {amplitude} rad"),
            (_, ema_physics::Command::Constant { value }) => format!("constant {value} rad"),
        }
    }

    pub fn from_name(s: &str) -> Option<StdCommand> {
        StdCommand::ALL.into_iter().find(|c| c.name() == s)
    }

    /// The window the tool runs the command over (s) (see the module comment).
    pub fn window(self) -> f64 {
        match self {
            StdCommand::Sine | StdCommand::OlStep => 0.16,
            StdCommand::Ramp => 0.42,
            StdCommand::ClStep => self.standard().duration(),
        }
    }

    /// Start of the steady part the spectra use (s) (see the module comment).
    pub fn steady_from(self) -> f64 {
        match self {
            StdCommand::Ramp => 0.14,
            _ => 0.06,
        }
    }

    /// What the spectrum window of the command holds, for the report.
    pub fn window_contents(self) -> &'static str {
        match self {
            StdCommand::Sine => "periods 2 and 3 of the 20 Hz sine, after the first period's transient",
            StdCommand::Ramp => "the motor at its speed limit only, the start-up transient before it",
            StdCommand::OlStep => "the open-loop constant-speed regime, after the step's transient",
            StdCommand::ClStep => "the settling and the friction-held position after the step",
        }
    }

    /// The sampled scenario of the command.
    pub fn scenario(self) -> Scenario {
        let c = self.standard();
        Scenario {
            name: self.name().into(),
            command: c.command().into(),
            closed_loop: c.closed_loop(),
            duration: self.window(),
            dt: DEFAULT_DT,
            steady_from: self.steady_from(),
        }
    }
}

/// A command on a time grid, with the loop configuration and the start of its steady part.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scenario {
    pub name: String,
    pub command: Command,
    pub closed_loop: bool,
    pub duration: f64,
    /// communication step (s)
    pub dt: f64,
    /// start of the steady part used for spectra (s)
    pub steady_from: f64,
}

impl Scenario {
    /// Number of communication steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The sampling grid t_k = k dt, k = 0..=steps.
    pub fn grid(&self) -> Vec<f64> {
        (0..=self.steps()).map(|k| k as f64 * self.dt).collect()
    }

    /// Index of the first sample of the steady part.
    pub fn steady_index(&self) -> usize {
        ((self.steady_from / self.dt - 1e-9).ceil() as usize).min(self.steps())
    }

    /// Frequency of the command if it is periodic.
    pub fn command_frequency(&self) -> Option<f64> {
        match self.command {
            Command::Sine { freq, .. } => Some(freq),
            _ => None,
        }
    }

    /// A scenario that replays a command table (e.g. from CSV) on a uniform grid.
    pub fn from_table(name: &str, time: Vec<f64>, value: Vec<f64>, closed_loop: bool, dt: f64) -> Scenario {
        let duration = time.last().copied().unwrap_or(0.0) - time.first().copied().unwrap_or(0.0);
        Scenario {
            name: name.into(),
            command: Command::Table { time, value },
            closed_loop,
            duration,
            dt,
            steady_from: duration / 3.0,
        }
    }
}

/// The scenarios of the three map commands, in the order of `StdCommand::MAP_COMMANDS`.
pub fn map_scenarios() -> Vec<Scenario> {
    StdCommand::MAP_COMMANDS.iter().map(|c| c.scenario()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_sample_as_defined() {
        let s = StdCommand::Sine.scenario();
        assert!((s.command.at(0.0225) - 0.001).abs() < 1e-12);
        let r = StdCommand::Ramp.scenario();
        assert!((r.command.at(0.11) - 1.0).abs() < 1e-12);
        let st = StdCommand::OlStep.scenario();
        assert_eq!(st.command.at(0.009), 0.0);
        assert_eq!(st.command.at(0.01), 0.005);
        assert!(!st.closed_loop);
        assert_eq!(r.grid().len(), r.steps() + 1);
        assert!((r.grid()[r.steps()] - 0.42).abs() < 1e-12);
        // 0.28 s steady window at 2e-5 s: 3.57 Hz resolution
        assert_eq!(r.steps() - r.steady_index(), 14000);
    }

    #[test]
    fn table_interpolates() {
        let c = Command::Table { time: vec![0.0, 1.0, 2.0], value: vec![0.0, 2.0, 0.0] };
        assert_eq!(c.at(0.5), 1.0);
        assert_eq!(c.at(1.5), 1.0);
        assert_eq!(c.at(5.0), 0.0);
    }

    #[test]
    fn samples_as_the_table_defines_them() {
        for c in StdCommand::ALL {
            let s = c.scenario();
            let table = c.standard();
            assert_eq!((s.name.as_str(), s.closed_loop), (table.name(), table.closed_loop()));
            for t in s.grid() {
                let (a, b) = (s.command.at(t), table.command().value(t));
                // the platform sin against libm: at most 2 ulps apart
                assert!((a - b).abs() <= 2.0 * f64::EPSILON * b.abs(), "{} at {t}: {a} vs {b}", c.name());
                if !matches!(c, StdCommand::Sine) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{} at {t}", c.name());
                }
            }
        }
        assert_eq!(StdCommand::ClStep.scenario().duration, StandardCommand::ClStep.duration());
        assert_eq!(StdCommand::Sine.label(), "sine 20 Hz 0.001 rad");
        assert_eq!(StdCommand::OlStep.label(), "open-loop step 0.005 rad");
    }
}
