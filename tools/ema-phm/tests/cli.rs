//! The command line's flags and output formats, against the packaged FMUs: `--format json` on
//! every subcommand, `--coil-short-a` (and its old spelling `--coil-short`), `--open-loop`
//! only with a command table, `maps --out` a folder, and FMU errors reported with the
//! instances' logging off.

use std::path::Path;

use ema_phm::fmu_runner::FmuInstance;
use ema_phm::scenario::StdCommand;
use serde_json::Value;

mod common;
use common::{cli, pair, three_fault_cache};

/// `--format json` prints exactly one JSON object on stdout.
fn json(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    let s = cli(&a).unwrap_or_else(|e| panic!("{args:?}: {e}"));
    let v: Value =
        serde_json::from_str(s.trim()).unwrap_or_else(|e| panic!("{args:?}: not one JSON object ({e}): {s}"));
    assert!(v.is_object(), "{v}");
    v
}

fn c_of(v: &Value, signal: &str) -> f64 {
    let corr = v["analysis"]["corr"].as_array().unwrap();
    corr.iter().find(|p| p[0] == signal).unwrap()[1].as_f64().unwrap()
}

#[test]
fn coil_short_a_and_its_old_spelling_are_the_same_flag() {
    let a = json(&["run", "--command", "sine", "--coil-short-a", "0.1"]);
    let b = json(&["run", "--command", "sine", "--coil-short", "0.1"]);
    let nominal = json(&["run", "--command", "sine"]);
    assert_eq!(a["analysis"], b["analysis"]);
    assert_eq!(a["analysis"]["faults"][0][0], "fault.coil_short_a");
    assert_ne!(c_of(&a, "control.current_reference"), c_of(&nominal, "control.current_reference"));
    let e = cli(&["run", "--coil-short-a", "0.1", "--coil-short", "0.1"]).unwrap_err();
    assert!(e.contains("--coil-short-a"), "{e}");
}

#[test]
fn open_loop_needs_a_command_table() {
    let e = cli(&["run", "--command", "cl_step", "--open-loop"]).unwrap_err();
    assert!(e.contains("--command-csv"), "{e}");
    // with a table it is honoured: the same table in both configurations differs
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("cmd.csv");
    std::fs::write(&table, "time,command.position\n0,0\n0.0099,0\n0.01,0.005\n0.05,0.005\n").unwrap();
    let t = table.to_str().unwrap();
    let open = json(&["run", "--command-csv", t, "--open-loop"]);
    let closed = json(&["run", "--command-csv", t]);
    assert_eq!((open["closed_loop"].as_bool(), closed["closed_loop"].as_bool()), (Some(false), Some(true)));
    assert_ne!(c_of(&open, "user.position"), c_of(&closed, "user.position"));
}

#[test]
fn maps_out_is_a_folder_and_json_formats() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    let m = maps.to_str().unwrap();
    let v = json(&["maps", "--out", m, "--friction-levels", "3", "--coil-levels", "2"]);
    assert_eq!(v["maps"].as_array().unwrap().len(), 3);
    assert!(v["maps"][0]["quality"]["usable"].is_boolean(), "{v}");
    assert!(Path::new(m).join("maps.json").is_file());
    let e = cli(&["maps", "--out", dir.path().join("x.json").to_str().unwrap()]).unwrap_err();
    assert!(e.contains("folder") && e.contains("maps.json"), "{e}");

    let cache = three_fault_cache();
    let id = json(&[
        "identify",
        "--friction-factor",
        "4",
        "--coil-short-a",
        "0.04",
        "--maps",
        m,
        "--three-fault-maps",
        &cache,
    ]);
    assert!(id["friction_factor"]["estimate"].is_f64() && id["region_empty"].is_boolean(), "{id}");
    assert!(id["paper_two_fault"]["coil_short"]["estimate"].is_f64() && id["coil_phase"].is_string(), "{id}");
    assert_eq!(id["truth"]["fault.coil_short_a"], 0.04);
}

#[test]
fn standard_study_commands_and_bench_print_json() {
    let dir = tempfile::tempdir().unwrap();
    let std_out = dir.path().join("standard");
    let v = json(&["standard", "--out", std_out.to_str().unwrap()]);
    let names: Vec<&str> = v["rows"].as_array().unwrap().iter().map(|r| r["command"].as_str().unwrap()).collect();
    assert_eq!(names, StdCommand::ALL.map(|c| c.name()));

    let study_out = dir.path().join("study");
    let v = json(&["study", "--quick", "--out", study_out.to_str().unwrap()]);
    let n = v["findings"].as_array().unwrap().len();
    assert!(n >= 20 && v["agree"].as_u64().unwrap() <= n as u64, "{v}");
    assert!(study_out.join("study.json").is_file());

    let v = json(&["commands"]);
    assert_eq!(v["standard"].as_array().unwrap().len(), 5, "{v}");

    let v = json(&["bench"]);
    assert_eq!(v["campaign"]["ema_runs"], 8 * 6 * 3);
    assert!(v["study"]["wall_s"].as_f64().unwrap() > 0.0, "{v}");
}

#[test]
fn fmu_errors_are_reported_with_logging_off() {
    // a step longer than the FMU's limit (10^7 internal steps) is refused by the FMU itself,
    // past every check of the tool: its message must reach the error
    let p = pair();
    let mut sc = StdCommand::ClStep.scenario();
    sc.dt = 30.0;
    sc.duration = 30.0;
    let mut ema = FmuInstance::new(p.ema.clone()).unwrap();
    let e = ema.simulate(&sc, &[], &p.ema_outputs()).unwrap_err().to_string();
    assert!(e.contains("fmi2DoStep") && e.contains("the FMU said") && e.contains("internal steps"), "{e}");
}
