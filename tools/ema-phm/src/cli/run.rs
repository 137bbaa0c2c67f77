//! `ema-phm run`: one command (standard, or a command table from CSV) on both FMUs: C per
//! signal and the spectral lines, optionally the traces and figures in a folder.

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::Args;
use ema_phm::analysis::RunAnalysis;
use ema_phm::scenario::{Scenario, StdCommand, DEFAULT_DT};
use ema_phm::signals::{short_label, COMMAND, COMMON_OUTPUTS};
use ema_phm::spectrum::LINE_NAMES;
use ema_phm::standard::{run_pairs, time_figures};
use ema_phm::trace::Trace;
use serde_json::json;

use super::{print_json, FaultArgs, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    fmus: Fmus,
    #[command(flatten)]
    faults: FaultArgs,
    /// standard command: sine, ramp, ol_step, cl_step
    #[arg(long, default_value = "ramp")]
    command: String,
    /// command table (CSV with columns time, command.position) instead of a standard command
    #[arg(long)]
    command_csv: Option<PathBuf>,
    /// open-loop configuration for the --command-csv table (a standard command brings its own)
    #[arg(long, requires = "command_csv")]
    open_loop: bool,
    /// folder for ema.csv, monitor.csv and the figures
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
}

fn scenario(a: &RunArgs) -> Result<Scenario> {
    match &a.command_csv {
        Some(p) => {
            let t = Trace::read_csv(p, &[COMMAND])?;
            let t0 = t.time[0];
            let values = t.get(COMMAND).expect("column checked by read_csv").to_vec();
            Ok(Scenario::from_table("csv", t.time.iter().map(|x| x - t0).collect(), values, !a.open_loop, DEFAULT_DT))
        }
        None => {
            let known = StdCommand::ALL.map(|c| c.name()).join(", ");
            Ok(StdCommand::from_name(&a.command)
                .ok_or_else(|| anyhow!("unknown command `{}` ({known})", a.command))?
                .scenario())
        }
    }
}

fn print_text(a: &RunAnalysis) {
    for s in COMMON_OUTPUTS {
        println!("C {:<20} {:.6}", short_label(s), a.c(s));
    }
    for (name, l) in [("motor velocity", &a.motor_lines), ("user velocity", &a.user_lines)] {
        if let Some(l) = l {
            println!("{name} spectrum (resolution {:.3} Hz):", l.resolution);
            for ((n, _), line) in LINE_NAMES.iter().zip(l.all()) {
                println!("  {n:<7} {:>10.2} Hz  amplitude {:.4e}", line.freq, line.amp);
            }
        }
    }
}

pub fn run(a: RunArgs) -> Result<()> {
    let pair = a.fmus.open()?;
    let sc = scenario(&a)?;
    let res = run_pairs(&pair, std::slice::from_ref(&sc), &a.faults.list())?;
    let (e, m, an) = &res[0];
    if a.format.format == Format::Text {
        print_text(an);
    }
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out)?;
        e.write_csv(&out.join("ema.csv"))?;
        m.write_csv(&out.join("monitor.csv"))?;
        time_figures(&sc, &sc.name, e, m, out)?;
        if a.format.format == Format::Text {
            println!("wrote {}", out.display());
        }
    }
    match a.format.format {
        Format::Text => Ok(()),
        Format::Json => {
            print_json(&json!({ "scenario": sc.name, "closed_loop": sc.closed_loop, "analysis": an, "out": a.out }))
        }
    }
}
