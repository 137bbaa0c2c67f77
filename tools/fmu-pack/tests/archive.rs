//! The archives: entry names and order, and byte-identical output for the same inputs.

mod common;

use std::io::Read;

#[test]
fn archives_are_byte_identical_and_well_formed() {
    let (out, files) = common::packaged();
    assert_eq!(files.len(), 2);
    for spec in fmu_pack::FMUS {
        let path = out.join(format!("{}.fmu", spec.model_identifier));
        let first = std::fs::read(&path).unwrap();
        // Package again from the same inputs into another directory.
        let again_dir = out.join("again");
        let root = fmu_pack::workspace_root();
        let again = fmu_pack::package(&root, &fmu_pack::target_dir(&root), &again_dir, &spec).unwrap();
        assert_eq!(first, std::fs::read(&again).unwrap(), "{} is not reproducible", spec.model_identifier);

        let mut z = zip::ZipArchive::new(std::io::Cursor::new(first)).unwrap();
        let names: Vec<String> = z.file_names().map(String::from).collect();
        let lib = format!("binaries/linux64/{}.so", spec.model_identifier);
        let expected = ["modelDescription.xml", "binaries/", "binaries/linux64/", lib.as_str(), "documentation/", "documentation/index.html"];
        let mut in_order = Vec::new();
        for i in 0..z.len() {
            let f = z.by_index(i).unwrap();
            let n = f.name().to_string();
            assert!(!n.starts_with("./") && !n.starts_with('/') && !n.contains('\\'), "bad entry name {n:?}");
            let mode = f.unix_mode().unwrap() & 0o777;
            assert!(mode == 0o644 || mode == 0o755, "{n}: mode {mode:o}");
            in_order.push(n);
        }
        assert_eq!(in_order, expected);
        assert_eq!(names.len(), expected.len());
        let mut xml = String::new();
        z.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
        let committed = std::fs::read_to_string(root.join("modelDescription/generated").join(format!("{}.xml", spec.model_identifier))).unwrap();
        assert_eq!(xml, committed);
        let mut html = String::new();
        z.by_name("documentation/index.html").unwrap().read_to_string(&mut html).unwrap();
        assert!(html.contains("command.position") && html.contains("Standard commands"));
    }
}
