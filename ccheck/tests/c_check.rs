//! Generates the C header with cbindgen (and fails if the committed one is stale), then
//! compiles `c/check.c` against the official FMI 2.0 headers with -Werror and runs it
//! against each FMU library.

use std::process::Command;

fn guid_of(xml: &str) -> String {
    let start = xml.find("guid=\"").expect("guid attribute") + 6;
    let end = start + xml[start..].find('"').unwrap();
    xml[start..end].to_string()
}

#[test]
fn header_is_fresh_and_matches_the_standard() {
    let root = fmi2_ccheck::workspace_root();
    let header = fmi2_ccheck::generate_header(&root.join("fmi2-cs/src/shims.rs")).unwrap();
    let header_path = root.join("ccheck/fmi2_exports.h");
    model_description::check_generated(&header_path, &header).unwrap();
    let n = header.matches("fmi2").count();
    assert!(n > 34, "header declares too little:\n{header}");
    for f in ["fmi2DoStep(", "fmi2Instantiate(", "fmi2DeSerializeFMUstate(", "fmi2GetStringStatus("] {
        assert!(header.contains(f), "{f} missing from the header");
    }

    let official = fmi2_ccheck::official_headers().unwrap();
    // The libraries must exist and be current.
    fmu_pack::build_libraries(&fmu_pack::workspace_root()).unwrap();
    let target = fmu_pack::target_dir(&fmu_pack::workspace_root());
    let lib_dir = target.join("release");
    // Per process: several people or CI jobs may run this test in one checkout at once.
    let out_dir = target.join("ccheck").join(std::process::id().to_string());
    std::fs::create_dir_all(&out_dir).unwrap();
    for spec in fmu_pack::FMUS {
        let exe = out_dir.join(format!("check_{}", spec.model_identifier));
        let status = Command::new("cc")
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-Wconversion",
                "-Wstrict-prototypes",
                "-Wmissing-prototypes",
            ])
            .arg("-I")
            .arg(&official)
            .arg("-I")
            .arg(root.join("ccheck"))
            .arg(root.join("ccheck/c/check.c"))
            .arg("-o")
            .arg(&exe)
            .arg(format!("-L{}", lib_dir.display()))
            .arg(format!("-l{}", spec.model_identifier))
            .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
            .arg("-lm")
            .status()
            .expect("running cc");
        assert!(
            status.success(),
            "C check failed to compile/link for {} (headers from {})",
            spec.model_identifier,
            official.display()
        );
        let xml = std::fs::read_to_string(
            root.join("modelDescription/generated").join(format!("{}.xml", spec.model_identifier)),
        )
        .unwrap();
        let mut cmd = Command::new(&exe);
        cmd.arg(guid_of(&xml));
        if spec.resources != fmu_pack::Resources::None {
            // what an importer passes: the URI of the unpacked resources/ folder; fmu-pack
            // keeps the files it put there in target/health-resources
            let dir = target.join("health-resources");
            assert!(
                dir.join("health_maps.json").is_file(),
                "{} reads resources/ that fmu-pack writes to {}: package first (cargo run --release -p fmu-pack)",
                spec.model_identifier,
                dir.display()
            );
            cmd.arg(format!("file://{}", dir.display()));
        }
        let run = cmd.output().unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{}: {stdout}\n{}", exe.display(), String::from_utf8_lossy(&run.stderr));
        assert!(stdout.contains("C check OK"), "{stdout}");
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}
