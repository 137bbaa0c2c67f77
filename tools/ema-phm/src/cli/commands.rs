//! `ema-phm commands`: the standard commands as the tool runs them (command, loop
//! configuration, duration, sampling, steady part).

use anyhow::Result;
use clap::Args;
use ema_phm::scenario::StdCommand;
use serde_json::json;

use super::{print_json, Format, FormatArg};

#[derive(Args)]
pub struct CommandsArgs {
    #[command(flatten)]
    format: FormatArg,
}

pub fn run(a: CommandsArgs) -> Result<()> {
    let rows: Vec<_> = StdCommand::ALL.iter().map(|c| (c, c.scenario())).collect();
    match a.format.format {
        Format::Text => {
            for (c, s) in &rows {
                println!("{:<10} {:<28} {:<6} {:>5} s  steady from {} s", c.name(), c.label(), if s.closed_loop { "closed" } else { "open" }, s.duration, s.steady_from);
            }
            Ok(())
        }
        Format::Json => print_json(&json!({ "tool": rows.iter().map(|(c, s)| json!({"name": c.name(), "scenario": s})).collect::<Vec<_>>() })),
    }
}
