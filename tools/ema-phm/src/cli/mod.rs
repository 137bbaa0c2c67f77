//! The command line: the arguments every subcommand shares (FMU paths, fault levels, output
//! format), the subcommand list, and the dispatch to one module per subcommand.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Parser, Subcommand, ValueEnum};
use ema_phm::sweep::Pair;

mod bench;
mod commands;
mod identify;
mod maps;
mod run;
mod standard;
mod study;
mod track;

#[derive(Parser)]
#[command(
    name = "ema-phm",
    version,
    about = "Fault detection and identification for the EMA FMUs (correlation coefficient, FFT, fault maps)"
)]
pub struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
pub struct Fmus {
    /// EMA FMU
    #[arg(long, default_value = "dist/ema.fmu")]
    ema: PathBuf,
    /// monitor FMU
    #[arg(long, default_value = "dist/ema_monitor.fmu")]
    monitor: PathBuf,
}

impl Fmus {
    pub fn open(&self) -> Result<Pair> {
        Pair::open(&self.ema, &self.monitor)
    }
}

#[derive(Args, Clone, Default)]
pub struct FaultArgs {
    /// friction factor (multiple of nominal)
    #[arg(long)]
    friction_factor: Option<f64>,
    /// backlash [rad]
    #[arg(long)]
    backlash: Option<f64>,
    /// coil short ratio of phase a (`--coil-short` is the same flag, kept for scripts)
    #[arg(long, visible_alias = "coil-short")]
    coil_short_a: Option<f64>,
    /// coil short ratio of phase b
    #[arg(long)]
    coil_short_b: Option<f64>,
    /// coil short ratio of phase c
    #[arg(long)]
    coil_short_c: Option<f64>,
    /// static eccentricity ratio
    #[arg(long)]
    eccentricity: Option<f64>,
}

impl FaultArgs {
    /// The given levels as (FMU variable, value).
    pub fn list(&self) -> Vec<(String, f64)> {
        [
            ("fault.friction_factor", self.friction_factor),
            ("fault.backlash", self.backlash),
            ("fault.coil_short_a", self.coil_short_a),
            ("fault.coil_short_b", self.coil_short_b),
            ("fault.coil_short_c", self.coil_short_c),
            ("fault.eccentricity", self.eccentricity),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n.to_string(), v)))
        .collect()
    }
}

/// How a subcommand prints its result on stdout.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    /// lines for a terminal
    #[default]
    Text,
    /// one JSON object
    Json,
}

#[derive(Args, Clone, Copy)]
pub struct FormatArg {
    /// output format on stdout
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// Print one JSON value on stdout.
pub fn print_json(v: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string(v)?);
    Ok(())
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the standard commands (sine, ramp, open-loop step, closed-loop step) on both FMUs:
    /// CSV of the time responses, SVG figures EMA vs monitor, summary table
    Standard(standard::StandardArgs),
    /// Reproduce sections 5 and 6 of the paper: report folder with figures, JSON, CSV, findings
    Study(study::StudyArgs),
    /// Identify friction and coil short of a measured case with the three fault maps
    Identify(identify::IdentifyArgs),
    /// Build the default fault maps (friction x coil short) and write them as maps.json in a folder
    Maps(maps::MapsArgs),
    /// Run one command on both FMUs and print C and the spectral lines
    Run(run::RunArgs),
    /// Print the wall time of the default three-map campaign and of the whole study
    Bench(bench::BenchArgs),
    /// Print the standard commands (the table of ema_physics::command) and the windows the
    /// tool runs them over
    Commands(commands::CommandsArgs),
    /// Fly histories of flights with a wearing friction factor, identify it after each
    /// pre-flight test, predict the remaining useful life with its band and score it
    Track(track::TrackArgs),
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Standard(a) => standard::run(a),
        Cmd::Study(a) => study::run(a),
        Cmd::Identify(a) => identify::run(a),
        Cmd::Maps(a) => maps::run(a),
        Cmd::Run(a) => run::run(a),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Commands(a) => commands::run(a),
        Cmd::Track(a) => track::run(a),
    }
}
