//! What the FMU tests share: the packaged FMUs (dist/, or the folder in EMA_DIST; missing
//! FMUs fail the test, CI packages them first) and the CLI binary.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

use ema_phm::sweep::Pair;

pub fn dist() -> PathBuf {
    match std::env::var_os("EMA_DIST") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../dist"),
    }
}

pub fn fmus() -> (PathBuf, PathBuf) {
    let d = dist();
    let (e, m) = (d.join("ema.fmu"), d.join("ema_monitor.fmu"));
    assert!(
        e.is_file() && m.is_file(),
        "the FMUs are missing: expected {} and {} (package them with \
            `cargo run --release -p fmu-pack -- --out dist`, or set \
            EMA_DIST)",
        e.display(),
        m.display()
    );
    (e, m)
}

pub fn pair() -> Pair {
    ema_phm::fmu_log::install();
    let (e, m) = fmus();
    Pair::open(&e, &m).expect("open the FMUs")
}

pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ema-phm"));
    c.env("EMA_PHM_NO_PROGRESS", "1");
    c
}

/// Run the CLI with `args` and, for the subcommands that run FMUs, `--ema` and `--monitor`
/// the packaged ones: stdout of a success, or the failure's stderr as Err.
pub fn cli(args: &[&str]) -> Result<String, String> {
    let mut c = bin();
    c.args(args);
    if args[0] != "commands" {
        let (e, m) = fmus();
        c.arg("--ema").arg(&e).arg("--monitor").arg(&m);
    }
    let out: Output = c.output().unwrap();
    if out.status.success() {
        Ok(String::from_utf8(out.stdout).unwrap())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

/// The three-fault maps' cache file the tests share (in the target's test folder; a file
/// built from other FMUs is rebuilt by the CLI, never used).
pub fn three_fault_cache() -> String {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("three_fault_maps.json").to_string_lossy().into_owned()
}
