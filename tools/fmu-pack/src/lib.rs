//! The packager: builds the FMU cdylibs (release) and writes each `.fmu` archive.
//!
//! An archive holds, in this order: `modelDescription.xml` (the committed, test-checked
//! `modelDescription/generated/<id>.xml`), `binaries/linux64/<id>.so` and
//! `documentation/index.html` (`modelDescription/generated/<id>.html`), plus their folder
//! entries. Entries have fixed timestamps (1980-01-01), fixed permissions, a fixed order
//! and a fixed compression level, and names use '/' with no leading "./", so the same
//! inputs always give a byte-identical archive.
//!
//! The packager does not link the FMU crates: both export the same fmi2 symbols, so it
//! works from the files they produce.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, ensure, Context, Result};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One FMU to package: its modelIdentifier and the cargo package that builds its library.
#[derive(Debug, Clone, Copy)]
pub struct FmuSpec {
    pub model_identifier: &'static str,
    pub package: &'static str,
}

pub const FMUS: [FmuSpec; 2] = [
    FmuSpec { model_identifier: "ema", package: "fmu-ema" },
    FmuSpec { model_identifier: "ema_monitor", package: "fmu-monitor" },
];

/// The platform folder of this build (FMI 2.0 names).
pub fn platform() -> Result<&'static str> {
    Ok(match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("windows", "x86_64") => "win64",
        ("macos", _) => "darwin64",
        (os, arch) => bail!("no FMI 2.0 platform folder for {os}/{arch}"),
    })
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap_or_else(|_| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// Target directory: `CARGO_TARGET_DIR` if set, else `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"))
}

/// Runs `cargo build --release` for the FMU crates.
pub fn build_libraries(root: &Path) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--release"]);
    for f in FMUS {
        cmd.args(["-p", f.package]);
    }
    let status = cmd.status().context("running cargo build for the FMU crates")?;
    ensure!(status.success(), "cargo build --release of the FMU crates failed ({status})");
    Ok(())
}

/// Where cargo puts the shared library of an FMU crate.
pub fn library_path(target: &Path, spec: &FmuSpec) -> PathBuf {
    target.join("release").join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        spec.model_identifier,
        std::env::consts::DLL_SUFFIX
    ))
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("reading {}", path.display()))
}

/// The archive's bytes for one FMU.
pub fn archive(spec: &FmuSpec, xml: &[u8], library: &[u8], html: &[u8]) -> Result<Vec<u8>> {
    let text = std::str::from_utf8(xml).context("modelDescription.xml is not UTF-8")?;
    let needle = format!("modelIdentifier=\"{}\"", spec.model_identifier);
    ensure!(text.contains(&needle), "modelDescription.xml does not declare {needle}");
    let plat = platform()?;
    let base = SimpleFileOptions::default()
        .last_modified_time(DateTime::default())
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(6));
    let file = base.unix_permissions(0o644);
    let exe = base.unix_permissions(0o755);
    let dir = SimpleFileOptions::default().last_modified_time(DateTime::default()).unix_permissions(0o755);

    let mut z = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    z.start_file("modelDescription.xml", file)?;
    z.write_all(xml)?;
    z.add_directory("binaries/", dir)?;
    z.add_directory(format!("binaries/{plat}/"), dir)?;
    z.start_file(format!("binaries/{plat}/{}{}", spec.model_identifier, std::env::consts::DLL_SUFFIX), exe)?;
    z.write_all(library)?;
    z.add_directory("documentation/", dir)?;
    z.start_file("documentation/index.html", file)?;
    z.write_all(html)?;
    Ok(z.finish()?.into_inner())
}

/// The `guid` attribute of a modelDescription.xml text.
pub fn guid_of(xml: &str) -> Result<&str> {
    let start = xml.find(" guid=\"").context("modelDescription.xml has no guid attribute")? + 7;
    let len = xml[start..].find('"').context("unterminated guid attribute")?;
    Ok(&xml[start..start + len])
}

/// Asks the built library itself whether it accepts the XML's GUID, through the standard
/// fmi2Instantiate: the binary derives its GUID from the variable table it was compiled
/// with, so a committed XML that no longer matches the table (say, after a physics
/// parameter changed) is caught here instead of in the importer.
pub fn check_guid(library: &Path, guid: &str) -> Result<()> {
    #[repr(C)]
    struct Callbacks {
        logger: *const std::ffi::c_void,
        allocate: *const std::ffi::c_void,
        free: *const std::ffi::c_void,
        step_finished: *const std::ffi::c_void,
        env: *const std::ffi::c_void,
    }
    type Instantiate = unsafe extern "C" fn(
        *const std::ffi::c_char,
        i32,
        *const std::ffi::c_char,
        *const std::ffi::c_char,
        *const Callbacks,
        i32,
        i32,
    ) -> *mut std::ffi::c_void;
    type Free = unsafe extern "C" fn(*mut std::ffi::c_void);
    let cb = Callbacks {
        logger: std::ptr::null(),
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: std::ptr::null(),
    };
    let g = std::ffi::CString::new(guid).context("GUID with a NUL byte")?;
    // SAFETY: the library is one of this project's FMU binaries, which export the FMI 2.0
    // functions with the standard signatures (checked by the ccheck test). A NULL logger is
    // accepted by the layer.
    unsafe {
        let lib = libloading::Library::new(library).with_context(|| format!("loading {}", library.display()))?;
        let inst: libloading::Symbol<Instantiate> = lib.get(b"fmi2Instantiate\0").context("fmi2Instantiate not exported")?;
        let free: libloading::Symbol<Free> = lib.get(b"fmi2FreeInstance\0").context("fmi2FreeInstance not exported")?;
        let c = inst(c"fmu-pack".as_ptr(), 1, g.as_ptr(), std::ptr::null(), &cb, 0, 0);
        if c.is_null() {
            bail!(
                "{} refuses GUID {guid} of the committed modelDescription.xml: the generated files are stale. \
                 Regenerate them with `UPDATE_GENERATED=1 cargo test --release -p fmu-ema -p fmu-monitor --lib` \
                 (or run fmu-pack with --update-generated) and commit modelDescription/generated/",
                library.display()
            );
        }
        free(c);
    }
    Ok(())
}

/// Rewrites the committed generated files from the current variable tables by running the
/// FMU crates' freshness tests with `UPDATE_GENERATED=1`.
pub fn update_generated(root: &Path) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).env("UPDATE_GENERATED", "1").args(["test", "--release", "--lib"]);
    for f in FMUS {
        cmd.args(["-p", f.package]);
    }
    cmd.args(["--", "generated_"]);
    let status = cmd.status().context("running the generated-file tests")?;
    ensure!(status.success(), "regenerating modelDescription/generated failed ({status})");
    Ok(())
}

/// Packages one FMU from the repository's generated files and a built library; returns the
/// path written.
pub fn package(root: &Path, target: &Path, out: &Path, spec: &FmuSpec) -> Result<PathBuf> {
    let generated = root.join("modelDescription/generated");
    let xml = read(&generated.join(format!("{}.xml", spec.model_identifier)))?;
    let html = read(&generated.join(format!("{}.html", spec.model_identifier)))?;
    let lib_path = library_path(target, spec);
    let lib = read(&lib_path).with_context(|| {
        format!("the library of {} is missing: run `cargo build --release -p {}` (or fmu-pack without --no-build)", spec.model_identifier, spec.package)
    })?;
    let text = std::str::from_utf8(&xml).context("modelDescription.xml is not UTF-8")?;
    check_guid(&lib_path, guid_of(text)?)?;
    let bytes = archive(spec, &xml, &lib, &html)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let dest = out.join(format!("{}.fmu", spec.model_identifier));
    // Write then rename, so a reader never sees a half-written archive.
    let tmp = out.join(format!(".{}.fmu.{}.tmp", spec.model_identifier, std::process::id()));
    std::fs::write(&tmp, &bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &dest).with_context(|| format!("renaming to {}", dest.display()))?;
    Ok(dest)
}

/// Builds (unless `build` is false) and packages every FMU into `out`.
pub fn run(out: &Path, build: bool) -> Result<Vec<PathBuf>> {
    run_with(out, build, false)
}

/// As [`run`], optionally regenerating the committed files first.
pub fn run_with(out: &Path, build: bool, regenerate: bool) -> Result<Vec<PathBuf>> {
    let root = workspace_root();
    if regenerate {
        update_generated(&root)?;
    }
    if build {
        build_libraries(&root)?;
    }
    let target = target_dir(&root);
    FMUS.iter().map(|s| package(&root, &target, out, s)).collect()
}
