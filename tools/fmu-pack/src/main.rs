//! `fmu-pack [--out DIR] [--no-build]`: builds the FMU libraries in release and writes
//! `DIR/ema.fmu` and `DIR/ema_monitor.fmu` (default DIR: `dist`, relative to the current
//! directory).

use std::path::PathBuf;

use anyhow::{bail, Result};

fn main() -> Result<()> {
    let mut out = PathBuf::from("dist");
    let mut build = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => bail!("--out needs a directory"),
            },
            "--no-build" => build = false,
            "-h" | "--help" => {
                println!("usage: fmu-pack [--out DIR] [--no-build]\n  builds the FMU cdylibs (release) and writes DIR/ema.fmu, DIR/ema_monitor.fmu");
                return Ok(());
            }
            other => bail!("unknown argument {other:?} (see --help)"),
        }
    }
    for p in fmu_pack::run(&out, build)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
