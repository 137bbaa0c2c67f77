//! Packages the FMUs once per test binary, for this machine's platform only, into a
//! directory of the target dir (not the repository's dist/, which other tools read while
//! tests run). Builds the libraries first, so a test never runs against a missing or stale
//! FMU: packaging failures fail the test. The other platforms are the Python suite's
//! (tests/test_platforms.py), which runs their binaries under wine and qemu.

use std::path::PathBuf;
use std::sync::OnceLock;

use fmu_pack::{Options, Packaged, Platform};

pub fn native() -> Platform {
    fmu_pack::platform::parse_list("native").expect("the tests run on one of the packaged platforms")[0]
}

pub fn packaged() -> &'static (PathBuf, Packaged) {
    static P: OnceLock<(PathBuf, Packaged)> = OnceLock::new();
    P.get_or_init(|| {
        let root = fmu_pack::workspace_root();
        let out = fmu_pack::target_dir(&root).join("fmu-pack-tests").join(format!("dist-{}", std::process::id()));
        let packaged =
            fmu_pack::run(&Options::new(&out, &[native()])).expect("packaging the FMUs (cargo build + zip) failed");
        (out, packaged)
    })
}
