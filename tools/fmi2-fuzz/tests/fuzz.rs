//! The bounded conformance fuzz run of the test command: builds the four FMU libraries
//! (cdylib artifacts in target/release: FMI 2 `ema`, `ema_monitor`, FMI 3 `ema_fmi3`,
//! `ema_monitor_fmi3`), then 20 000 random sequences against each in child processes
//! (about a second in all). `scripts/fuzz.sh` runs a million.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The value of `attr` in a generated model description (guid, instantiationToken).
fn attribute(file: &str, attr: &str) -> String {
    let xml = std::fs::read_to_string(root().join("modelDescription/generated").join(file)).unwrap();
    let key = format!("{attr}=\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("{attr} in {file}")) + key.len();
    xml[start..start + xml[start..].find('"').unwrap()].to_string()
}

#[test]
fn random_call_sequences_conform_to_the_standard() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let st = Command::new(cargo)
        .current_dir(root())
        .args([
            "build",
            "--release",
            "-p",
            "fmu-ema",
            "-p",
            "fmu-monitor",
            "-p",
            "fmu-ema-fmi3",
            "-p",
            "fmu-monitor-fmi3",
            "--lib",
        ])
        .status()
        .unwrap();
    assert!(st.success(), "building the FMU libraries");
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"));
    let n = std::env::var("FMI2_FUZZ_SEQUENCES").unwrap_or_else(|_| "20000".into());
    let runs = [
        ("2", "ema", "ema.xml", "guid"),
        ("2", "ema_monitor", "ema_monitor.xml", "guid"),
        ("3", "ema_fmi3", "ema.fmi3.xml", "instantiationToken"),
        ("3", "ema_monitor_fmi3", "ema_monitor.fmi3.xml", "instantiationToken"),
    ];
    for (fmi, lib, xml, attr) in runs {
        let lib = target.join("release").join(format!("lib{lib}.so"));
        let out = Command::new(env!("CARGO_BIN_EXE_fmi2-fuzz"))
            .args([
                "run",
                "--fmi",
                fmi,
                "--lib",
                lib.to_str().unwrap(),
                "--guid",
                &attribute(xml, attr),
                "--sequences",
                &n,
            ])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        println!("{text}{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success(), "{lib:?}: {text}");
        assert!(text.contains(&format!("fmi2-fuzz (FMI {fmi})")) && text.contains(&format!("{n} sequences")), "{text}");
        assert!(text.contains(" 0 failing sequences"), "{text}");
    }
}
