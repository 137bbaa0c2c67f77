//! `fmu-pack [--out DIR] [--no-build] [--update-generated]`: builds the FMU libraries in release and writes
//! `DIR/ema.fmu` and `DIR/ema_monitor.fmu` (default DIR: `dist`, relative to the current
//! directory).

use std::path::PathBuf;

use anyhow::{bail, Result};

fn main() -> Result<()> {
    let mut out = PathBuf::from("dist");
    let mut build = true;
    let mut regenerate = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => bail!("--out needs a directory"),
            },
            "--no-build" => build = false,
            "--update-generated" => regenerate = true,
            "-h" | "--help" => {
                println!("usage: fmu-pack [--out DIR] [--no-build] [--update-generated]\n  builds the FMU cdylibs (release) and writes DIR/ema.fmu, DIR/ema_monitor.fmu\n  --update-generated  first rewrite modelDescription/generated/ from the variable tables");
                return Ok(());
            }
            other => bail!("unknown argument {other:?} (see --help)"),
        }
    }
    for p in fmu_pack::run_with(&out, build, regenerate)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
