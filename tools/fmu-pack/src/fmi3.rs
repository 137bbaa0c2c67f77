//! The FMI 3.0 archives, `dist/fmi3/ema.fmu` and `dist/fmi3/ema_monitor.fmu`: the FMI 3
//! cdylibs (`fmu-ema-fmi3`, `fmu-monitor-fmi3`) built for the same platforms as the FMI 2
//! ones, the committed `modelDescription/generated/<id>.fmi3.xml`, and the same icon,
//! documentation and licenses, in the FMI 3.0 platform folders (`x86_64-linux`,
//! `aarch64-linux`, `x86_64-windows`; the universal macOS dylib in both `x86_64-darwin`
//! and `aarch64-darwin`). This module holds what differs from FMI 2.0 ([`FMI3`]: the FMUs,
//! description files, folders, export rule); the packaging loop is the crate's one.

use crate::platform::Platform;
use crate::{Flavour, FmuSpec};

/// The FMI 3 FMUs: modelIdentifier (= the crate's library name), package, faults, and the
/// archive's name in `fmi3/` (also the stem of the description, `<name>.fmi3.xml`).
pub const FMI3_FMUS: [FmuSpec; 2] = [
    FmuSpec {
        model_identifier: "ema_fmi3",
        package: "fmu-ema-fmi3",
        carries_faults: true,
        name: "ema",
        resources: crate::Resources::None,
    },
    FmuSpec {
        model_identifier: "ema_monitor_fmi3",
        package: "fmu-monitor-fmi3",
        carries_faults: false,
        name: "ema_monitor",
        resources: crate::Resources::None,
    },
];

/// The FMI 3.0 archives: `<out>/fmi3/ema.fmu`, `<out>/fmi3/ema_monitor.fmu`. The FMI 3
/// binaries take their instantiation token from the same table, but the packager has no
/// FMI 3 instantiation of its own to ask them, so only the FMI 2 ones are checked for it.
pub const FMI3: Flavour = Flavour {
    name: "FMI 3",
    fmus: &FMI3_FMUS,
    description_suffix: ".fmi3.xml",
    subfolder: "fmi3",
    folders: |p| folders(p).to_vec(),
    exports_problem,
    checks_guid: false,
};

/// How many functions fmi3Functions.h declares: each FMI 3 binary exports exactly these.
pub const FMI3_FUNCTIONS: usize = 75;

/// The FMI 3.0 platform tuples of a platform's binary.
pub fn folders(p: Platform) -> &'static [&'static str] {
    match p {
        Platform::Linux64 => &["x86_64-linux"],
        Platform::Aarch64Linux => &["aarch64-linux"],
        Platform::Win64 => &["x86_64-windows"],
        Platform::Darwin64 => &["x86_64-darwin", "aarch64-darwin"],
    }
}

/// Why a list of exports is not exactly the fmi3 functions, or None.
pub fn exports_problem(exports: &[String]) -> Option<String> {
    let fmi3 = exports.iter().filter(|e| e.starts_with("fmi3")).count();
    (fmi3 != FMI3_FUNCTIONS || fmi3 != exports.len()).then(|| {
        let extra: Vec<&String> = exports.iter().filter(|e| !e.starts_with("fmi3")).take(5).collect();
        format!(
            "exports {} symbols, {fmi3} of them fmi3 functions, expected exactly the {FMI3_FUNCTIONS}; \
             others (first 5) {extra:?}",
            exports.len()
        )
    })
}

/// The platform whose binary goes into an FMI 3 platform folder.
pub fn platform_of_folder(folder: &str) -> Option<Platform> {
    Platform::ALL.into_iter().find(|p| folders(*p).contains(&folder))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi3_folders_are_the_standard_tuples() {
        assert_eq!(folders(Platform::Linux64), ["x86_64-linux"]);
        assert_eq!(folders(Platform::Win64), ["x86_64-windows"]);
        assert_eq!(folders(Platform::Darwin64), ["x86_64-darwin", "aarch64-darwin"]);
        assert_eq!(platform_of_folder("aarch64-darwin"), Some(Platform::Darwin64));
        assert_eq!(platform_of_folder("linux64"), None);
    }

    #[test]
    fn fmi3_exports_must_be_exactly_the_fmi3_functions() {
        let mut ok: Vec<String> = (0..FMI3_FUNCTIONS).map(|i| format!("fmi3F{i}")).collect();
        assert_eq!(exports_problem(&ok), None);
        ok.push("rust_eh_personality".into());
        assert!(exports_problem(&ok).unwrap().contains("rust_eh_personality"));
        ok.truncate(10);
        assert!(exports_problem(&ok).is_some());
    }
}
