//! The FMI 3.0 archives, `dist/fmi3/ema.fmu` and `dist/fmi3/ema_monitor.fmu`: the FMI 3
//! cdylibs (`fmu-ema-fmi3`, `fmu-monitor-fmi3`) built for the same platforms as the FMI 2
//! ones, the committed `modelDescription/generated/<id>.fmi3.xml`, and the same icon,
//! documentation and licenses, in the FMI 3.0 platform folders (`x86_64-linux`,
//! `aarch64-linux`, `x86_64-windows`; the universal macOS dylib in both `x86_64-darwin`
//! and `aarch64-darwin`). Kept apart from the FMI 2 packaging, which it only calls into.

use std::path::{Path, PathBuf};

use anyhow::{ensure, Context, Result};

use crate::platform::{Platform, Toolchains};
use crate::{archive_with_folders, compile, icon, licenses, read, write_atomically, Contents, FmuSpec, Options};

/// The FMI 3 FMUs: modelIdentifier (= the crate's library name), package, faults, and the
/// archive's file name in `fmi3/`.
pub const FMI3_FMUS: [(FmuSpec, &str); 2] = [
    (FmuSpec { model_identifier: "ema_fmi3", package: "fmu-ema-fmi3", carries_faults: true }, "ema"),
    (
        FmuSpec { model_identifier: "ema_monitor_fmi3", package: "fmu-monitor-fmi3", carries_faults: false },
        "ema_monitor",
    ),
];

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

fn specs() -> Vec<FmuSpec> {
    FMI3_FMUS.iter().map(|(s, _)| *s).collect()
}

/// Builds the FMI 3 libraries for `platforms` (each as the FMI 2 ones were built: `native`
/// platforms with this machine's toolchain, the others cross) and writes the archives to
/// `<out>/fmi3/`.
pub fn package(
    opts: &Options,
    root: &Path,
    target: &Path,
    tools: &Toolchains,
    platforms: &[(Platform, bool)],
    date: Option<&str>,
) -> Result<Vec<PathBuf>> {
    let specs = specs();
    let mut built: Vec<(Platform, Vec<PathBuf>)> = Vec::new();
    for &(p, native_build) in platforms {
        let files = if native_build {
            if opts.build {
                let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
                let mut cmd = std::process::Command::new(cargo);
                cmd.current_dir(root).args(["build", "--release"]);
                for s in &specs {
                    cmd.args(["-p", s.package]);
                }
                let status = cmd.status().context("running cargo build for the FMI 3 FMU crates")?;
                ensure!(status.success(), "cargo build --release of the FMI 3 FMU crates failed ({status})");
            }
            specs.iter().map(|s| crate::library_path(target, s)).collect()
        } else if opts.build {
            compile::build(root, target, tools, p, &specs)?
        } else {
            compile::expected_outputs(target, p, &specs)
        };
        built.push((p, files));
    }
    let generated = root.join("modelDescription/generated");
    let mut written = Vec::new();
    for (i, (spec, file_name)) in FMI3_FMUS.iter().enumerate() {
        let committed = read(&generated.join(format!("{file_name}.fmi3.xml")))?;
        let text = std::str::from_utf8(&committed).context("the FMI 3 modelDescription.xml is not UTF-8")?;
        let xml = match date {
            Some(d) => model_description::insert_generation_date_and_time(text, d).map_err(anyhow::Error::msg)?,
            None => text.to_string(),
        };
        let html = read(&generated.join(format!("{file_name}.html")))?;
        let mut libraries = Vec::new();
        for (p, files) in &built {
            let bytes = read(&files[i]).with_context(|| format!("the {p} FMI 3 library of {file_name} is missing"))?;
            let report =
                crate::inspect::inspect(&bytes).with_context(|| format!("inspecting {}", files[i].display()))?;
            let problems = crate::inspect::problems_with(*p, &report, exports_problem);
            ensure!(problems.is_empty(), "{} is not fit to ship:\n  {}", files[i].display(), problems.join("\n  "));
            libraries.push((*p, bytes));
        }
        let platforms: Vec<Platform> = built.iter().map(|(p, _)| *p).collect();
        let license_files = licenses::collect(root, tools, spec.package, &platforms)?;
        let icon = icon::model_png(spec.carries_faults)?;
        let contents =
            Contents { xml: xml.as_bytes(), icon: &icon, libraries: &libraries, html: &html, licenses: &license_files };
        let bytes = archive_with_folders(spec, &contents, |p| folders(p).iter().map(|f| f.to_string()).collect())?;
        written.push(write_atomically(&opts.out.join("fmi3"), &format!("{file_name}.fmu"), &bytes)?);
    }
    Ok(written)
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
