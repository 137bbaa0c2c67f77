//! `ema-phm commands`: the standard commands of the one table
//! (`ema_physics::command::StandardCommand`: command, loop configuration, duration, sampling)
//! and the windows this tool runs them over. tests/test_commands_table.py checks the Python
//! suite's copy against this output.

use anyhow::Result;
use clap::Args;
use ema_phm::scenario::StdCommand;
use ema_physics::{Command, StandardCommand};
use serde_json::{json, Value};

use super::{print_json, Format, FormatArg};

#[derive(Args)]
pub struct CommandsArgs {
    #[command(flatten)]
    format: FormatArg,
}

/// One row of the table as flat JSON: kind, amplitude (the slope for a ramp), frequency,
/// start, loop, duration, suggested sampling interval.
fn row(c: StandardCommand) -> Value {
    let (kind, amplitude, frequency, start) = match c.command() {
        Command::Constant { value } => ("constant", value, 0.0, 0.0),
        Command::Step { amplitude, start } => ("step", amplitude, 0.0, start),
        Command::Ramp { slope, start } => ("ramp", slope, 0.0, start),
        Command::Sine { amplitude, frequency, start } => ("sine", amplitude, frequency, start),
    };
    json!({
        "name": c.name(), "kind": kind, "amplitude": amplitude, "frequency": frequency, "start": start,
        "closed_loop": c.closed_loop(), "duration": c.duration(), "sample_interval": c.sample_interval(),
    })
}

/// The tool's runs of a command: its window, communication step and steady part.
fn tool_row(c: StdCommand) -> Value {
    let s = c.scenario();
    json!({ "name": c.name(), "label": c.label(), "window": s.duration, "dt": s.dt, "steady_from": s.steady_from })
}

pub fn run(a: CommandsArgs) -> Result<()> {
    let standard: Vec<Value> = StandardCommand::ALL.into_iter().map(row).collect();
    let tool: Vec<Value> = StdCommand::ALL.into_iter().map(tool_row).collect();
    match a.format.format {
        Format::Json => print_json(&json!({ "standard": standard, "tool": tool })),
        Format::Text => {
            println!(
                "{:<10} {:<6} {:>10} {:>9} {:>7} {:<6} {:>8}   ema-phm window",
                "name", "kind", "amplitude", "freq [Hz]", "start", "loop", "duration"
            );
            for r in &standard {
                let window = tool
                    .iter()
                    .find(|t| t["name"] == r["name"])
                    .map(|t| format!("{} s", t["window"].as_f64().unwrap_or(f64::NAN)))
                    .unwrap_or_else(|| "-".into());
                let lp = if r["closed_loop"] == true { "closed" } else { "open" };
                let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
                println!(
                    "{:<10} {:<6} {:>10} {:>9} {:>7} {:<6} {:>6} s   {window}",
                    r["name"].as_str().unwrap_or(""),
                    r["kind"].as_str().unwrap_or(""),
                    f("amplitude"),
                    f("frequency"),
                    f("start"),
                    lp,
                    f("duration")
                );
            }
            Ok(())
        }
    }
}
