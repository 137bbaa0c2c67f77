//! `ema-phm` command line: a thin layer over the `ema_phm` library (one module per
//! subcommand in `cli/`).

use std::process::ExitCode;

use clap::Parser;

mod cli;

fn main() -> ExitCode {
    // behave like a Unix filter when the reader goes away (`ema-phm run | head`)
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // the application owns the global logger: it keeps the FMUs' messages for error reports
    ema_phm::fmu_log::install();
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ema-phm: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
