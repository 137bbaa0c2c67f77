//! Packages the FMUs once per test binary into a directory of the target dir (not the
//! repository's dist/, which other tools read while tests run). Builds the libraries first,
//! so a test never runs against a missing or stale FMU: packaging failures fail the test.

use std::path::PathBuf;
use std::sync::OnceLock;

pub fn packaged() -> &'static (PathBuf, Vec<PathBuf>) {
    static P: OnceLock<(PathBuf, Vec<PathBuf>)> = OnceLock::new();
    P.get_or_init(|| {
        let root = fmu_pack::workspace_root();
        let out = fmu_pack::target_dir(&root).join("fmu-pack-tests").join(format!("dist-{}", std::process::id()));
        let files = fmu_pack::run(&out, true).expect("packaging the FMUs (cargo build + zip) failed");
        (out, files)
    })
}
