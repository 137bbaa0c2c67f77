//! Each FMU library exports exactly the 34 functions of the FMI 2.0 common and
//! Co-Simulation interfaces, and nothing else (checked with `nm -D --defined-only`).

mod common;

const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
];

#[test]
fn libraries_export_exactly_the_fmi2_functions() {
    common::packaged();
    let root = fmu_pack::workspace_root();
    let target = fmu_pack::target_dir(&root);
    for spec in fmu_pack::FMUS {
        let lib = fmu_pack::library_path(&target, &spec);
        let out = std::process::Command::new("nm")
            .args(["-D", "--defined-only"])
            .arg(&lib)
            .output()
            .expect("running nm (binutils)");
        assert!(out.status.success(), "nm failed on {}", lib.display());
        let text = String::from_utf8_lossy(&out.stdout);
        let mut names: Vec<&str> = text
            .lines()
            .filter_map(|l| {
                let mut f = l.split_whitespace();
                let (_addr, kind, name) = (f.next()?, f.next()?, f.next()?);
                (kind == "T").then_some(name)
            })
            .collect();
        names.sort_unstable();
        let mut expected = FMI2_CS_FUNCTIONS.to_vec();
        expected.sort_unstable();
        assert_eq!(names, expected, "exported functions of {}", lib.display());
        let all_defined = text.lines().count();
        assert_eq!(all_defined, 34, "{} exports other symbols too:\n{text}", lib.display());
    }
}
