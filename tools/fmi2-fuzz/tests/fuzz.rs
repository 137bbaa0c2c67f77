//! The bounded conformance fuzz run of the test command: builds both FMU libraries (cdylib
//! artifacts in target/release), then 20 000 random sequences against each in child
//! processes. `scripts/fuzz.sh` runs a million.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn guid_of(model_identifier: &str) -> String {
    let xml = std::fs::read_to_string(root().join("modelDescription/generated").join(format!("{model_identifier}.xml"))).unwrap();
    let start = xml.find("guid=\"").expect("guid attribute") + 6;
    xml[start..start + xml[start..].find('"').unwrap()].to_string()
}

#[test]
fn random_call_sequences_conform_to_the_standard() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let st = Command::new(cargo).current_dir(root()).args(["build", "--release", "-p", "fmu-ema", "-p", "fmu-monitor", "--lib"]).status().unwrap();
    assert!(st.success(), "building the FMU libraries");
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"));
    let n = std::env::var("FMI2_FUZZ_SEQUENCES").unwrap_or_else(|_| "20000".into());
    for id in ["ema", "ema_monitor"] {
        let lib = target.join("release").join(format!("lib{id}.so"));
        let out = Command::new(env!("CARGO_BIN_EXE_fmi2-fuzz"))
            .args(["run", "--lib", lib.to_str().unwrap(), "--guid", &guid_of(id), "--sequences", &n])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        println!("{text}{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success(), "{id}: {text}");
        assert!(text.contains(" 0 failing sequences"), "{text}");
    }
}
