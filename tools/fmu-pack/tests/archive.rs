//! The archives: entry names and order, the stamped generation date, the icon and the
//! licenses, and byte-identical output for the same inputs.

mod common;

use std::io::Read;

use fmu_pack::{Options, PlatformStatus};

fn read_entry(z: &mut zip::ZipArchive<std::io::Cursor<Vec<u8>>>, name: &str) -> Vec<u8> {
    let mut v = Vec::new();
    z.by_name(name).unwrap_or_else(|_| panic!("no entry {name}")).read_to_end(&mut v).unwrap();
    v
}

#[test]
fn archives_are_byte_identical_and_well_formed() {
    let (out, packaged) = common::packaged();
    let native = common::native();
    assert_eq!(packaged.files.len(), 3);
    assert!(
        matches!(packaged.platforms.get(native.folder()), Some(PlatformStatus::Built { .. })),
        "{:?}",
        packaged.platforms
    );
    let root = fmu_pack::workspace_root();
    // Package again from the same libraries into another directory (this re-zips; that a
    // clean rebuild gives the same libraries is checked by tests/test_platforms.py).
    let again_dir = out.join("again");
    let again = fmu_pack::run(&Options { build: false, ..Options::new(&again_dir, &[native]) }).unwrap();
    for spec in fmu_pack::FMUS {
        let name = format!("{}.fmu", spec.model_identifier);
        let first = std::fs::read(out.join(&name)).unwrap();
        assert_eq!(first, std::fs::read(again_dir.join(&name)).unwrap(), "{name} is not reproducible");

        let mut z = zip::ZipArchive::new(std::io::Cursor::new(first)).unwrap();
        let lib = format!("binaries/{}/{}", native.folder(), native.library_name(spec.model_identifier));
        let binaries_dir = format!("binaries/{}/", native.folder());
        let head = [
            "modelDescription.xml",
            "model.png",
            "binaries/",
            binaries_dir.as_str(),
            lib.as_str(),
            "documentation/",
            "documentation/index.html",
            "documentation/licenses/",
        ];
        let mut in_order = Vec::new();
        for i in 0..z.len() {
            let f = z.by_index(i).unwrap();
            let n = f.name().to_string();
            assert!(!n.starts_with("./") && !n.starts_with('/') && !n.contains('\\'), "bad entry name {n:?}");
            let mode = f.unix_mode().unwrap() & 0o777;
            assert!(mode == 0o644 || mode == 0o755, "{n}: mode {mode:o}");
            in_order.push(n);
        }
        assert_eq!(&in_order[..head.len()], head, "{name}: entries");
        // the licenses, then (for an FMU that reads files) resources/ last
        let rest = &in_order[head.len()..];
        let licenses = rest.iter().take_while(|n| n.starts_with("documentation/licenses/")).count();
        let expected_resources: Vec<String> = match spec.resources {
            fmu_pack::Resources::None => vec![],
            fmu_pack::Resources::HealthMaps => vec!["resources/".into(), "resources/health_maps.json".into()],
        };
        assert_eq!(&rest[licenses..], expected_resources, "{name}: {in_order:?}");

        let xml = String::from_utf8(read_entry(&mut z, "modelDescription.xml")).unwrap();
        let committed = std::fs::read_to_string(
            root.join("modelDescription/generated").join(format!("{}.xml", spec.model_identifier)),
        )
        .unwrap();
        let date = fmu_pack::source_date(&root).unwrap().expect("the tests run in a git checkout");
        assert_eq!(xml, model_description::insert_generation_date_and_time(&committed, &date).unwrap());
        let html = String::from_utf8(read_entry(&mut z, "documentation/index.html")).unwrap();
        assert!(html.contains("command.position") && html.contains("Standard commands"));
        assert_eq!(read_entry(&mut z, "model.png"), fmu_pack::icon::model_png(spec.carries_faults).unwrap());

        let index = String::from_utf8(read_entry(&mut z, "documentation/licenses/README.txt")).unwrap();
        // Crates every FMU links (the physics' serde, the layer's postcard) are listed with
        // their license and their license files are present.
        for krate in ["serde ", "postcard ", "fmi2-cs ", "ema-physics "] {
            assert!(index.lines().any(|l| l.starts_with(krate)), "{krate} missing from the license index:\n{index}");
        }
        assert!(index.contains("Rust standard library"));
        let names: Vec<&String> = in_order.iter().filter(|n| n.starts_with("documentation/licenses/serde-")).collect();
        assert!(
            names.iter().any(|n| n.ends_with("LICENSE-MIT")) && names.iter().any(|n| n.ends_with("LICENSE-APACHE")),
            "{names:?}"
        );
        assert!(in_order.contains(&"documentation/licenses/project/LICENSE-MIT".to_string()));
        // Build-only and dev-only crates are not linked, so not listed.
        for not_linked in ["cc ", "cbindgen ", "pytest"] {
            assert!(
                !index.lines().any(|l| l.starts_with(not_linked)),
                "{not_linked} is listed but not linked:\n{index}"
            );
        }
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("platforms.json")).unwrap()).unwrap();
    assert_eq!(manifest["platforms"][native.folder()]["status"], "built");
    drop(again);
}
