//! Position commands: the generic step, ramp and sine generators with a start time, and the
//! standard commands of the paper (sections 5a and 6) with the durations the project fixes.
//!
//! The command is an input of both models (`Inputs::command_position`); these generators only
//! produce its values for tests, benchmarks and tools.

use serde::{Deserialize, Serialize};

/// A position command theta_c(t) \[rad\] at the user.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// theta_c = value for all t.
    Constant {
        /// \[rad\]
        value: f64,
    },
    /// theta_c = amplitude for t >= start, 0 before.
    Step {
        /// \[rad\]
        amplitude: f64,
        /// \[s\]
        start: f64,
    },
    /// theta_c = slope (t - start) for t >= start, 0 before.
    Ramp {
        /// \[rad/s\]
        slope: f64,
        /// \[s\]
        start: f64,
    },
    /// theta_c = amplitude sin(2 pi frequency (t - start)) for t >= start, 0 before.
    Sine {
        /// \[rad\]
        amplitude: f64,
        /// \[Hz\]
        frequency: f64,
        /// \[s\]
        start: f64,
    },
}

impl Command {
    /// Command value at time `t` \[s\].
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Command::Constant { value } => value,
            Command::Step { amplitude, start } => {
                if t >= start {
                    amplitude
                } else {
                    0.0
                }
            }
            Command::Ramp { slope, start } => slope * (t - start).max(0.0),
            Command::Sine { amplitude, frequency, start } => {
                if t >= start {
                    amplitude * libm::sin(2.0 * std::f64::consts::PI * frequency * (t - start))
                } else {
                    0.0
                }
            }
        }
    }
}

/// The standard commands. All start at `START` = 10 ms so the runs begin from rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum StandardCommand {
    /// 20 Hz, 0.001 rad sine, closed loop (paper section 6).
    Sine,
    /// High-slope ramp 10 rad/s, closed loop, beyond the speed limit (paper 5a, 5b, 6).
    Ramp,
    /// 0.005 rad step in the open-loop configuration (paper section 6).
    OlStep,
    /// 0.05 rad closed-loop step: transient, saturations, friction position error (paper 5a).
    ClStep,
    /// Very-low-slope ramp 2e-4 rad/s, closed loop: stick-slip (paper 5a).
    SlowRamp,
}

/// Start time of every standard command \[s\].
pub const START: f64 = 0.01;

impl StandardCommand {
    /// Every standard command, in the order of the tables and reports.
    pub const ALL: [StandardCommand; 5] = [
        StandardCommand::Sine,
        StandardCommand::Ramp,
        StandardCommand::OlStep,
        StandardCommand::ClStep,
        StandardCommand::SlowRamp,
    ];

    /// The command's name in tables, CLIs and the FMU's `command.builtin` items ("sine", ...).
    pub fn name(self) -> &'static str {
        match self {
            StandardCommand::Sine => "sine",
            StandardCommand::Ramp => "ramp",
            StandardCommand::OlStep => "ol_step",
            StandardCommand::ClStep => "cl_step",
            StandardCommand::SlowRamp => "slow_ramp",
        }
    }

    /// The command of that name, if any.
    pub fn from_name(name: &str) -> Option<StandardCommand> {
        StandardCommand::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The position command theta_c(t) itself.
    pub fn command(self) -> Command {
        match self {
            StandardCommand::Sine => Command::Sine { amplitude: 0.001, frequency: 20.0, start: START },
            StandardCommand::Ramp => Command::Ramp { slope: 10.0, start: START },
            StandardCommand::OlStep => Command::Step { amplitude: 0.005, start: START },
            StandardCommand::ClStep => Command::Step { amplitude: 0.05, start: START },
            StandardCommand::SlowRamp => Command::Ramp { slope: 2e-4, start: START },
        }
    }

    /// Simulated duration \[s\] of the standard run, start included.
    ///
    /// sine: 0.21 s = 4 periods after the start; ramp: 0.4 s, of which more than 0.3 s at the
    /// saturated speed (3 Hz FFT resolution) while the surface stays clear of the 0.5 rad stop;
    /// ol_step: 0.2 s at constant speed; cl_step: 0.2 s, settled and stuck by friction for the
    /// last 30 ms or more; slow_ramp: 0.5 s,
    /// several stick-slip cycles.
    pub fn duration(self) -> f64 {
        match self {
            StandardCommand::Sine => 0.21,
            StandardCommand::Ramp => 0.4,
            StandardCommand::OlStep => 0.2,
            StandardCommand::ClStep => 0.2,
            StandardCommand::SlowRamp => 0.5,
        }
    }

    /// Whether the position loop is closed (false only for the open-loop step).
    pub fn closed_loop(self) -> bool {
        !matches!(self, StandardCommand::OlStep)
    }

    /// Suggested communication (sampling) interval \[s\]: 10 us resolves the 2 kHz velocity
    /// fundamental and its harmonics for the FFT studies.
    pub fn sample_interval(self) -> f64 {
        1e-5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generators() {
        let s = Command::Step { amplitude: 0.1, start: 0.5 };
        assert_eq!((s.value(0.49), s.value(0.5), s.value(3.0)), (0.0, 0.1, 0.1));
        let r = Command::Ramp { slope: 2.0, start: 1.0 };
        assert_eq!((r.value(0.0), r.value(1.0)), (0.0, 0.0));
        assert!((r.value(1.25) - 0.5).abs() < 1e-15);
        let w = Command::Sine { amplitude: 0.001, frequency: 20.0, start: 0.01 };
        assert_eq!(w.value(0.0), 0.0);
        assert!((w.value(0.01 + 0.0125) - 0.001).abs() < 1e-12);
        assert_eq!(Command::Constant { value: 3.0 }.value(-5.0), 3.0);
    }

    #[test]
    fn standard_commands() {
        let names: Vec<&str> = StandardCommand::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names, ["sine", "ramp", "ol_step", "cl_step", "slow_ramp"]);
        for c in StandardCommand::ALL {
            assert_eq!(StandardCommand::from_name(c.name()), Some(c));
            assert!(c.duration() > START);
            assert_eq!(c.closed_loop(), c != StandardCommand::OlStep);
            assert_eq!(c.command().value(0.0), 0.0, "{} starts from rest", c.name());
        }
        assert_eq!(StandardCommand::Sine.command(), Command::Sine { amplitude: 0.001, frequency: 20.0, start: START });
        assert_eq!(StandardCommand::Ramp.command(), Command::Ramp { slope: 10.0, start: START });
        assert_eq!(StandardCommand::OlStep.command(), Command::Step { amplitude: 0.005, start: START });
    }
}
