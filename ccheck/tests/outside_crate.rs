//! `export_fmi2!` from a crate outside this workspace: a tiny model crate in a temporary
//! directory, depending on fmi2-cs by path, builds a cdylib that exports exactly the 34
//! fmi2 functions (the macro no longer `include!`s a path relative to the caller).

use std::process::Command;

#[test]
fn a_crate_outside_the_workspace_exports_an_fmu() {
    let root = fmi2_ccheck::workspace_root().canonicalize().unwrap();
    let dir = std::env::temp_dir().join(format!("fmi2-outside-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let manifest = format!(
        "[package]\nname = \"outside-fmu\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n\
         [workspace]\n\n[lib]\ncrate-type = [\"cdylib\"]\n\n\
         [dependencies]\nfmi2-cs = {{ path = \"{}\" }}\nserde = {{ version = \"1\", features = [\"derive\"] }}\n",
        root.join("fmi2-cs").display()
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    // The workspace's lock file pins the same (already downloaded) versions.
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::write(
        dir.join("src/lib.rs"),
        r#"
use fmi2_cs::model_description::{CoSimulation, DefaultExperiment, ModelDescription, Variable, LOG_CATEGORIES};
use fmi2_cs::{Description, Model, ModelError};

#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Zero;

impl Model for Zero {
    fn description() -> &'static Description {
        static D: std::sync::OnceLock<Description> = std::sync::OnceLock::new();
        D.get_or_init(|| {
            Description::new(ModelDescription {
                model_name: "zero".into(),
                description: "a model outside the workspace".into(),
                author: String::new(),
                version: "1".into(),
                copyright: String::new(),
                license: "MIT".into(),
                generation_tool: "outside".into(),
                co_simulation: CoSimulation::fmi2_cs("zero"),
                log_categories: LOG_CATEGORIES.to_vec(),
                default_experiment: DefaultExperiment {
                    start_time: 0.0,
                    stop_time: 1.0,
                    tolerance: None,
                    step_size: 0.1,
                },
                variables: vec![Variable::real_output("y", 1, None, "zero")],
            })
        })
    }
    fn new() -> Self { Zero }
    fn get_real(&self, _: u32) -> Result<f64, ModelError> { Ok(0.0) }
    fn set_real(&mut self, vr: u32, _: f64) -> Result<(), ModelError> { Err(ModelError::new(format!("{vr}"))) }
    fn exit_initialization(&mut self) -> Result<(), ModelError> { Ok(()) }
    fn do_step(&mut self, _: f64) -> Result<(), ModelError> { Ok(()) }
}

fmi2_cs::export_fmi2!(Zero);
"#,
    )
    .unwrap();
    let target = root.join("target/outside-crate");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(&dir)
        .args(["build", "--release", "--offline"])
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let nm = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(target.join("release/liboutside_fmu.so"))
        .output()
        .unwrap();
    let symbols: Vec<String> = String::from_utf8_lossy(&nm.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().last().map(str::to_string))
        .filter(|s| s.starts_with("fmi2"))
        .collect();
    assert_eq!(symbols.len(), 34, "{symbols:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
