//! Each packaged library exports exactly the 34 functions of the FMI 2.0 common and
//! Co-Simulation interfaces, and nothing else: read by the packager's own inspector, and
//! cross-checked with binutils' `nm -D --defined-only` for this machine's ELF library.

mod common;

use fmu_pack::inspect::{self, FMI2_CS_FUNCTIONS};
use fmu_pack::platform::Platform;

#[test]
fn libraries_export_exactly_the_fmi2_functions() {
    let (out, _) = common::packaged();
    let native = common::native();
    let mut expected = FMI2_CS_FUNCTIONS.to_vec();
    expected.sort_unstable();
    for spec in fmu_pack::FMUS {
        let file = std::fs::File::open(out.join(format!("{}.fmu", spec.model_identifier))).unwrap();
        let mut z = zip::ZipArchive::new(file).unwrap();
        let entry = format!("binaries/{}/{}", native.folder(), native.library_name(spec.model_identifier));
        let lib = out.join(format!("extracted-{}", native.library_name(spec.model_identifier)));
        std::io::copy(&mut z.by_name(&entry).unwrap(), &mut std::fs::File::create(&lib).unwrap()).unwrap();

        let report = inspect::inspect(&std::fs::read(&lib).unwrap()).unwrap();
        assert_eq!(inspect::problems(native, &report), Vec::<String>::new());
        assert_eq!(report.slices[0].exports, expected);

        if !matches!(native, Platform::Linux64 | Platform::Aarch64Linux) {
            continue;
        }
        let nm = std::process::Command::new("nm")
            .args(["-D", "--defined-only"])
            .arg(&lib)
            .output()
            .expect("running nm (binutils)");
        assert!(nm.status.success(), "nm failed on {}", lib.display());
        let text = String::from_utf8_lossy(&nm.stdout);
        let mut names: Vec<&str> = text
            .lines()
            .filter_map(|l| {
                let mut f = l.split_whitespace();
                let (_addr, kind, name) = (f.next()?, f.next()?, f.next()?);
                (kind == "T").then_some(name)
            })
            .collect();
        names.sort_unstable();
        assert_eq!(names, expected, "exported functions of {}", lib.display());
        assert_eq!(text.lines().count(), 34, "{} exports other symbols too:\n{text}", lib.display());
    }
}
