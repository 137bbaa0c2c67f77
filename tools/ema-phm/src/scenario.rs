//! Commands on a time grid: the command signals, the standard commands of the paper as
//! sampled scenarios (`StdCommand::scenario`), and scenarios replaying a command table.
//!
//! Durations and sampling (documented choices, see `StdCommand::scenario`):
//! - communication step 2e-5 s (Nyquist 25 kHz: the 3rd multiple of ~2040 Hz is resolved);
//! - every command starts at t = 0.01 s (`START`);
//! - sine 20 Hz, 0.001 rad, closed loop, 0.16 s (3 periods), steady part from 0.06 s;
//! - high-slope ramp 10 rad/s, closed loop, 0.26 s, steady part from 0.06 s (FFT window
//!   0.2 s: frequency resolution 5 Hz; the surface travels about 0.25 rad, clear of its stops);
//! - open-loop step 0.005 rad, `control.closed_loop` = false, 0.16 s, steady from 0.06 s;
//! - closed-loop step 0.05 rad, 0.15 s (used by `standard` only).
//!
//! These are shorter than the physics crate's own standard runs so that the default three-map
//! campaign (8 x 6 fault levels x 3 commands) stays within its time budget.

use serde::{Deserialize, Serialize};

/// Default communication step [s].
pub const DEFAULT_DT: f64 = 2e-5;

/// Start time of every standard command [s].
pub const START: f64 = 0.01;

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

    pub fn label(self) -> &'static str {
        match self {
            StdCommand::Sine => "sine 20 Hz 0.001 rad",
            StdCommand::Ramp => "high-slope ramp 10 rad/s",
            StdCommand::OlStep => "open-loop step 0.005 rad",
            StdCommand::ClStep => "closed-loop step 0.05 rad",
        }
    }

    pub fn from_name(s: &str) -> Option<StdCommand> {
        StdCommand::ALL.into_iter().find(|c| c.name() == s)
    }

    pub fn scenario(self) -> Scenario {
        let dt = DEFAULT_DT;
        match self {
            StdCommand::Sine => Scenario {
                name: self.name().into(),
                command: Command::Sine { freq: 20.0, amp: 0.001, start: START },
                closed_loop: true,
                duration: 0.16,
                dt,
                steady_from: 0.06,
            },
            StdCommand::Ramp => Scenario {
                name: self.name().into(),
                command: Command::Ramp { slope: 10.0, start: START },
                closed_loop: true,
                duration: 0.26,
                dt,
                steady_from: 0.06,
            },
            StdCommand::OlStep => Scenario {
                name: self.name().into(),
                command: Command::Step { amp: 0.005, start: START },
                closed_loop: false,
                duration: 0.16,
                dt,
                steady_from: 0.06,
            },
            StdCommand::ClStep => Scenario {
                name: self.name().into(),
                command: Command::Step { amp: 0.05, start: START },
                closed_loop: true,
                duration: 0.15,
                dt,
                steady_from: 0.06,
            },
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
    /// communication step [s]
    pub dt: f64,
    /// start of the steady part used for spectra [s]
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
        assert!((r.grid()[r.steps()] - 0.26).abs() < 1e-12);
        // 0.2 s steady window at 2e-5 s: 5 Hz resolution
        assert_eq!(r.steps() - r.steady_index(), 10000);
    }

    #[test]
    fn table_interpolates() {
        let c = Command::Table { time: vec![0.0, 1.0, 2.0], value: vec![0.0, 2.0, 0.0] };
        assert_eq!(c.at(0.5), 1.0);
        assert_eq!(c.at(1.5), 1.0);
        assert_eq!(c.at(5.0), 0.0);
    }

}
