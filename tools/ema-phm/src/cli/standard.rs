//! `ema-phm standard`: the standard commands on both FMUs, written to a report folder.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use super::{print_json, FaultArgs, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct StandardArgs {
    #[command(flatten)]
    fmus: Fmus,
    #[command(flatten)]
    faults: FaultArgs,
    /// report folder
    #[arg(long, default_value = "report/standard")]
    out: PathBuf,
    #[command(flatten)]
    format: FormatArg,
}

pub fn run(a: StandardArgs) -> Result<()> {
    let pair = a.fmus.open()?;
    let (table, rows) = ema_phm::standard::run_standard(&pair, &a.faults.list(), &a.out)?;
    match a.format.format {
        Format::Text => {
            print!("{table}");
            println!("wrote {}", a.out.display());
            Ok(())
        }
        Format::Json => print_json(&json!({ "out": a.out, "rows": rows })),
    }
}
