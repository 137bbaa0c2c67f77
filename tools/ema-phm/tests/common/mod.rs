//! What the FMU tests share: the packaged FMUs (dist/, or the folder in EMA_DIST; missing
//! FMUs fail the test, CI packages them first) and the CLI binary.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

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
