//! The packager: builds the FMU libraries for every platform it is asked for and writes each
//! `.fmu` archive, reproducibly.
//!
//! What lives where:
//! - [`platform`]: the platform folders, their Rust targets, and which toolchains this
//!   machine has (and why a platform cannot be built when one is missing).
//! - [`compile`]: the cross builds (zig for Linux, MinGW-w64 for Windows, lld for macOS).
//! - [`inspect`]: what each built library exports, imports and requires, and what of that a
//!   host could trip over; an archive is only written when no library has a problem.
//! - [`licenses`]: the license texts of the project and of every crate linked in.
//! - [`icon`] draws `model.png`.
//! - [`ssp`]: `ema_system.ssp`, the FMI 2.0 FMUs wired as one system (SSP 1.0), written after them.
//!
//! An archive holds, in this order: `modelDescription.xml` (the committed, test-checked
//! `modelDescription/generated/<id>.xml` with `generationDateAndTime` set to the commit
//! date), `model.png`, `binaries/<platform>/<id>.<ext>` for each platform built,
//! `documentation/index.html` and `documentation/licenses/`, then `resources/` for an FMU
//! that reads files (the health FMU's fault maps, see [`Resources`]), plus their folder
//! entries.
//! Entries have fixed timestamps (1980-01-01), permissions, order and compression level,
//! and names use '/' with no leading "./", so the same inputs give a byte-identical archive.
//!
//! Beside the archives the packager writes `platforms.json`: which platforms each archive
//! holds, and for each one left out, why (its toolchain is missing on this machine), so
//! that tests report those platforms as skipped with the reason instead of passing.
//!
//! The packager does not link the FMU crates: both export the same fmi2 symbols, so it
//! works from the files they produce.

pub mod compile;
pub mod fmi3;
pub mod icon;
pub mod inspect;
pub mod licenses;
pub mod platform;
pub mod ssp;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, ensure, Context, Result};
use serde::Serialize;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

pub use platform::Platform;
use platform::Toolchains;

/// One FMU to package: its modelIdentifier (also its crate's library name), the cargo
/// package that builds its library, whether it is the model that carries faults (its icon
/// shows a fault mark), the stem of its archive's name and of its files in
/// `modelDescription/generated/`, and what its `resources/` folder holds.
#[derive(Debug, Clone, Copy)]
pub struct FmuSpec {
    pub model_identifier: &'static str,
    pub package: &'static str,
    pub carries_faults: bool,
    pub name: &'static str,
    pub resources: Resources,
}

/// What an archive's `resources/` folder holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resources {
    /// No `resources/` folder.
    None,
    /// `health_maps.json`, the health FMU's fault maps, written by `ema-phm maps --health`
    /// from the EMA and monitor archives of the same run (so they come first in [`FMUS`]).
    HealthMaps,
}

/// The FMI 2.0 FMUs, in packaging order: the health FMU's maps are computed from the first two.
pub const FMUS: [FmuSpec; 3] = [
    FmuSpec {
        model_identifier: "ema",
        package: "fmu-ema",
        carries_faults: true,
        name: "ema",
        resources: Resources::None,
    },
    FmuSpec {
        model_identifier: "ema_monitor",
        package: "fmu-monitor",
        carries_faults: false,
        name: "ema_monitor",
        resources: Resources::None,
    },
    FmuSpec {
        model_identifier: "ema_health",
        package: "fmu-health",
        carries_faults: false,
        name: "ema_health",
        resources: Resources::HealthMaps,
    },
];

/// What differs between the archives of one FMI version and another; the packaging loop
/// (in [`run`]) is the same for both.
#[derive(Debug, Clone, Copy)]
pub struct Flavour {
    /// For messages: "FMI 2", "FMI 3".
    pub name: &'static str,
    pub fmus: &'static [FmuSpec],
    /// The description's file in `modelDescription/generated/` is `<name><suffix>`.
    pub description_suffix: &'static str,
    /// The archives' folder under the output folder ("" for the output folder itself).
    pub subfolder: &'static str,
    /// The platform folders a platform's library goes into.
    pub folders: fn(Platform) -> Vec<&'static str>,
    /// Why a library's exports are not exactly the version's functions, or None.
    pub exports_problem: fn(&[String]) -> Option<String>,
    /// Whether the library is asked (or, when it cannot be loaded here, searched) for the
    /// description's GUID before it is packaged.
    pub checks_guid: bool,
}

/// The FMI 2.0 archives: `<out>/ema.fmu`, `<out>/ema_monitor.fmu`, `<out>/ema_health.fmu`.
pub const FMI2: Flavour = Flavour {
    name: "FMI 2",
    fmus: &FMUS,
    description_suffix: ".xml",
    subfolder: "",
    folders: |p| vec![p.folder()],
    exports_problem: inspect::fmi2_exports_problem,
    checks_guid: true,
};

/// What to package.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    pub platforms: Vec<Platform>,
    /// Build the libraries first (otherwise they must already be in the target dir).
    pub build: bool,
    /// Rewrite `modelDescription/generated/` from the variable tables first.
    pub regenerate: bool,
}

impl Options {
    pub fn new(out: impl Into<PathBuf>, platforms: &[Platform]) -> Options {
        Options { out: out.into(), platforms: platforms.to_vec(), build: true, regenerate: false }
    }
}

/// The outcome: the archives written, and per requested platform whether it is in them.
#[derive(Debug, Clone, Serialize)]
pub struct Packaged {
    #[serde(skip)]
    pub files: Vec<PathBuf>,
    /// The FMI 3.0 archives, in `fmi3/` (see [`fmi3`]).
    #[serde(skip)]
    pub fmi3_files: Vec<PathBuf>,
    /// The SSP system of the FMI 2.0 archives (see [`ssp`]).
    #[serde(skip)]
    pub system: PathBuf,
    pub platforms: BTreeMap<String, PlatformStatus>,
}

/// Whether a platform is in the archives. In `platforms.json`: `{"status": "built"}`, with
/// `"glibc_baseline": "2.17"` (zig's stubs) or `"glibc": "build machine"` for the Linux
/// platforms, or `{"status": "skipped", "reason": ...}`.
#[derive(Debug, Clone, PartialEq)]
pub enum PlatformStatus {
    /// In every archive; `glibc` is set for the Linux platforms.
    Built { glibc: Option<Glibc> },
    /// Left out, and why.
    Skipped { reason: String },
}

/// Which glibc a Linux platform's libraries were linked against, so which they need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Glibc {
    /// zig's stubs of [`platform::GLIBC_BASELINE`]: the libraries load on that glibc or newer.
    Baseline,
    /// This machine's own toolchain (zig is missing): the libraries need this machine's glibc
    /// or newer, so the baseline check is waived for them.
    BuildMachine,
}

impl Serialize for PlatformStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        match self {
            PlatformStatus::Built { glibc } => {
                m.serialize_entry("status", "built")?;
                match glibc {
                    Some(Glibc::Baseline) => {
                        let (major, minor) = platform::GLIBC_BASELINE;
                        m.serialize_entry("glibc_baseline", &format!("{major}.{minor}"))?
                    }
                    Some(Glibc::BuildMachine) => m.serialize_entry("glibc", "build machine")?,
                    None => {}
                }
            }
            PlatformStatus::Skipped { reason } => {
                m.serialize_entry("status", "skipped")?;
                m.serialize_entry("reason", reason)?;
            }
        }
        m.end()
    }
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    here.canonicalize().unwrap_or(here)
}

/// Target directory: `CARGO_TARGET_DIR` if set, else `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"))
}

/// Runs `cargo build --release` of the FMI 2 FMU crates for this machine (`target/release`),
/// as the workspace's tests load them.
pub fn build_libraries(root: &Path) -> Result<()> {
    build_natively(root, &FMUS)
}

/// `cargo build --release` of the crates of `fmus` with this machine's own toolchain.
fn build_natively(root: &Path, fmus: &[FmuSpec]) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--release"]);
    for f in fmus {
        cmd.args(["-p", f.package]);
    }
    let status = cmd.status().context("running cargo build for the FMU crates")?;
    ensure!(status.success(), "cargo build --release of the FMU crates failed ({status})");
    Ok(())
}

/// Where the ordinary (this machine's) release build puts an FMU crate's library.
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

/// Everything one archive holds besides its fixed layout.
pub struct Contents<'a> {
    pub xml: &'a [u8],
    pub icon: &'a [u8],
    /// Per platform folder, the library bytes; written in the order given.
    pub libraries: &'a [(Platform, Vec<u8>)],
    pub html: &'a [u8],
    pub licenses: &'a [licenses::LicenseFile],
    /// Files of `resources/` (name inside it, bytes), in the order given.
    pub resources: &'a [(String, Vec<u8>)],
}

/// The archive's bytes for one FMU, each library in the platform folders `folders` gives
/// (FMI 3.0 names them differently, see [`fmi3`]).
pub fn archive(spec: &FmuSpec, c: &Contents, folders: fn(Platform) -> Vec<&'static str>) -> Result<Vec<u8>> {
    let text = std::str::from_utf8(c.xml).context("modelDescription.xml is not UTF-8")?;
    let needle = format!("modelIdentifier=\"{}\"", spec.model_identifier);
    ensure!(text.contains(&needle), "modelDescription.xml does not declare {needle}");
    ensure!(!c.libraries.is_empty(), "no binary to package for {}", spec.model_identifier);
    let base = SimpleFileOptions::default()
        .last_modified_time(DateTime::default())
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(6));
    let file = base.unix_permissions(0o644);
    let exe = base.unix_permissions(0o755);
    let dir = SimpleFileOptions::default().last_modified_time(DateTime::default()).unix_permissions(0o755);

    let mut z = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    z.start_file("modelDescription.xml", file)?;
    z.write_all(c.xml)?;
    z.start_file("model.png", file)?;
    z.write_all(c.icon)?;
    z.add_directory("binaries/", dir)?;
    for (platform, bytes) in c.libraries {
        for folder in folders(*platform) {
            z.add_directory(format!("binaries/{folder}/"), dir)?;
            z.start_file(format!("binaries/{folder}/{}", platform.library_name(spec.model_identifier)), exe)?;
            z.write_all(bytes)?;
        }
    }
    z.add_directory("documentation/", dir)?;
    z.start_file("documentation/index.html", file)?;
    z.write_all(c.html)?;
    z.add_directory("documentation/licenses/", dir)?;
    let mut folders_done = std::collections::BTreeSet::new();
    for l in c.licenses {
        if let Some((folder, _)) = l.name.rsplit_once('/') {
            if folders_done.insert(folder.to_string()) {
                z.add_directory(format!("documentation/licenses/{folder}/"), dir)?;
            }
        }
        z.start_file(format!("documentation/licenses/{}", l.name), file)?;
        z.write_all(&l.text)?;
    }
    if !c.resources.is_empty() {
        z.add_directory("resources/", dir)?;
        for (name, bytes) in c.resources {
            z.start_file(format!("resources/{name}"), file)?;
            z.write_all(bytes)?;
        }
    }
    Ok(z.finish()?.into_inner())
}

/// The `guid` attribute of a modelDescription.xml text.
pub fn guid_of(xml: &str) -> Result<&str> {
    let start = xml.find(" guid=\"").context("modelDescription.xml has no guid attribute")? + 7;
    let len = xml[start..].find('"').context("unterminated guid attribute")?;
    Ok(&xml[start..start + len])
}

fn stale_guid_message(library: &Path, guid: &str) -> String {
    format!(
        "{} does not accept GUID {guid} of the committed modelDescription.xml: the generated files are stale. \
         Regenerate them with `UPDATE_GENERATED=1 cargo test --release -p fmu-ema -p fmu-monitor -p fmu-health --lib` \
         (or run fmu-pack with --update-generated) and commit modelDescription/generated/",
        library.display()
    )
}

/// Asks the built library itself whether it accepts the XML's GUID, through the standard
/// fmi2Instantiate: the binary derives its GUID from the variable table it was compiled
/// with, so a committed XML that no longer matches the table (say, after a physics
/// parameter changed) is caught here instead of in the importer.
pub fn check_guid(library: &Path, guid: &str) -> Result<()> {
    use fmi2_cs::ffi::{fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2String, fmi2Type};
    // The standard's signatures, spelled with the layer's own C types.
    type Instantiate = unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component;
    type Free = unsafe extern "C" fn(fmi2Component);
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let g = std::ffi::CString::new(guid).context("GUID with a NUL byte")?;
    // SAFETY: the library is one of this project's FMU binaries for this machine, which
    // export the FMI 2.0 functions with the standard signatures (the ccheck test compiles
    // them against the standard's headers). A NULL logger is accepted by the layer.
    unsafe {
        let lib = libloading::Library::new(library).with_context(|| format!("loading {}", library.display()))?;
        let inst: libloading::Symbol<Instantiate> =
            lib.get(b"fmi2Instantiate\0").context("fmi2Instantiate not exported")?;
        let free: libloading::Symbol<Free> = lib.get(b"fmi2FreeInstance\0").context("fmi2FreeInstance not exported")?;
        let c = inst(c"fmu-pack".as_ptr(), 1, g.as_ptr(), std::ptr::null(), &cb, 0, 0);
        if c.is_null() {
            bail!("{}", stale_guid_message(library, guid));
        }
        free(c);
    }
    Ok(())
}

/// For a library this machine cannot load: the GUID the binary compares against is a
/// string constant in it, so the committed GUID must occur in its bytes.
fn check_guid_in_bytes(library: &Path, bytes: &[u8], guid: &str) -> Result<()> {
    let found = bytes.windows(guid.len()).any(|w| w == guid.as_bytes());
    ensure!(found, "{}", stale_guid_message(library, guid));
    Ok(())
}

/// Rewrites the committed generated files from the current variable tables by running the
/// FMU crates' freshness tests with `UPDATE_GENERATED=1` (the FMI 3 crates write their
/// `.fmi3.xml`).
pub fn update_generated(root: &Path) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).env("UPDATE_GENERATED", "1").args(["test", "--release", "--lib"]);
    for f in FMI2.fmus.iter().chain(fmi3::FMI3.fmus) {
        cmd.args(["-p", f.package]);
    }
    cmd.args(["--", "generated_"]);
    let status = cmd.status().context("running the generated-file tests")?;
    ensure!(status.success(), "regenerating modelDescription/generated failed ({status})");
    Ok(())
}

/// The source date of this checkout as an xs:dateTime in UTC: `SOURCE_DATE_EPOCH` when set
/// (the reproducible-builds convention), else the date of the last commit. `None` outside a
/// git checkout; the archive then has no generationDateAndTime.
pub fn source_date(root: &Path) -> Result<Option<String>> {
    let epoch = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(v) => Some(
            v.trim().parse::<i64>().with_context(|| format!("SOURCE_DATE_EPOCH={v:?} is not a number of seconds"))?,
        ),
        Err(_) => platform::run_text(Command::new("git").arg("-C").arg(root).args(["log", "-1", "--format=%ct"]))
            .ok()
            .and_then(|s| s.parse::<i64>().ok()),
    };
    let Some(epoch) = epoch else { return Ok(None) };
    let t = time::OffsetDateTime::from_unix_timestamp(epoch).with_context(|| format!("date {epoch} out of range"))?;
    let f = time::macros::format_description!("[year]-[month]-[day]T[hour]:[minute]:[second]Z");
    Ok(Some(t.format(&f)?))
}

/// How a platform's libraries are built.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Build {
    /// With the project's toolchains (zig, MinGW-w64, lld), to the platform's baseline.
    Project,
    /// linux64 with this machine's own toolchain, zig being missing.
    BuildMachine,
}

/// Builds (unless `opts.build` is false) and packages every FMU for `opts.platforms`, the
/// FMI 2.0 archives and the FMI 3.0 ones (see [`fmi3`]).
pub fn run(opts: &Options) -> Result<Packaged> {
    let root = workspace_root();
    if opts.regenerate {
        update_generated(&root)?;
    }
    let target = target_dir(&root);
    let tools = Toolchains::discover(&root)?;
    let mut status = BTreeMap::new();
    let mut platforms: Vec<(Platform, Build)> = Vec::new();
    for &p in &opts.platforms {
        let (build, glibc) = match tools.missing(p) {
            None => {
                (Build::Project, matches!(p, Platform::Linux64 | Platform::Aarch64Linux).then_some(Glibc::Baseline))
            }
            Some(reason) if p == Platform::Linux64 && p.is_native() => {
                // Without zig, the archive still gets a linux64 library: this machine's own
                // build, which needs this machine's glibc (stated in platforms.json).
                let (major, minor) = platform::GLIBC_BASELINE;
                eprintln!("fmu-pack: warning: linux64 built without the glibc {major}.{minor} baseline: {reason}");
                (Build::BuildMachine, Some(Glibc::BuildMachine))
            }
            Some(reason) => {
                eprintln!("fmu-pack: warning: {p} left out: {reason}");
                status.insert(p.folder().to_string(), PlatformStatus::Skipped { reason });
                continue;
            }
        };
        status.insert(p.folder().to_string(), PlatformStatus::Built { glibc });
        platforms.push((p, build));
    }
    ensure!(!platforms.is_empty(), "no platform could be built: {status:?}");
    let date = source_date(&root)?;
    let run = Run { opts, root: &root, target: &target, tools: &tools, date: date.as_deref() };
    let files = package(&run, &FMI2, &platforms)?;
    let fmi3_files = package(&run, &fmi3::FMI3, &platforms)?;
    let system = ssp::write(&opts.out, &files, date.as_deref())?;
    let packaged = Packaged { files, fmi3_files, system, platforms: status };
    let manifest = serde_json::to_string_pretty(&packaged)? + "\n";
    write_atomically(&opts.out, "platforms.json", manifest.as_bytes())?;
    Ok(packaged)
}

/// What every packaging run of [`run`] shares.
struct Run<'a> {
    opts: &'a Options,
    root: &'a Path,
    target: &'a Path,
    tools: &'a Toolchains,
    /// The generationDateAndTime to stamp, if any.
    date: Option<&'a str>,
}

/// Builds the libraries of one FMI version's FMUs for `platforms` and writes their archives.
fn package(cx: &Run, flavour: &Flavour, platforms: &[(Platform, Build)]) -> Result<Vec<PathBuf>> {
    // Per platform, per FMU (in `flavour.fmus` order), the library file.
    let mut built: Vec<(Platform, Build, Vec<PathBuf>)> = Vec::new();
    for &(p, build) in platforms {
        let files = match (build, cx.opts.build) {
            (Build::BuildMachine, build_first) => {
                if build_first {
                    build_natively(cx.root, flavour.fmus)?;
                }
                flavour.fmus.iter().map(|f| library_path(cx.target, f)).collect()
            }
            (Build::Project, true) => {
                eprintln!("fmu-pack: building {} {p} ({})", flavour.name, p.rust_targets().join(" + "));
                compile::build(cx.root, cx.target, cx.tools, p, flavour.fmus)?
            }
            (Build::Project, false) => compile::expected_outputs(cx.target, p, flavour.fmus),
        };
        built.push((p, build, files));
    }
    let generated = cx.root.join("modelDescription/generated");
    let mut written = Vec::new();
    for (i, spec) in flavour.fmus.iter().enumerate() {
        let committed = read(&generated.join(format!("{}{}", spec.name, flavour.description_suffix)))?;
        let text = std::str::from_utf8(&committed).context("modelDescription.xml is not UTF-8")?;
        let xml = match cx.date {
            Some(d) => model_description::insert_generation_date_and_time(text, d).map_err(anyhow::Error::msg)?,
            None => text.to_string(),
        };
        let html = read(&generated.join(format!("{}.html", spec.name)))?;
        let mut libraries = Vec::new();
        for (p, build, files) in &built {
            let path = &files[i];
            let bytes = read(path).with_context(|| {
                format!(
                    "the {p} {} library of {} is missing (build it, or drop --no-build)",
                    flavour.name, spec.model_identifier
                )
            })?;
            let report = inspect::inspect(&bytes).with_context(|| format!("inspecting {}", path.display()))?;
            let mut problems = inspect::problems_with(*p, &report, flavour.exports_problem);
            if *build == Build::BuildMachine {
                problems.retain(|m| !m.contains("newer than the baseline"));
            }
            if !problems.is_empty() {
                bail!("{} is not fit to ship:\n  {}", path.display(), problems.join("\n  "));
            }
            if flavour.checks_guid {
                let guid = guid_of(text)?;
                if p.is_native() {
                    check_guid(path, guid)?;
                } else {
                    check_guid_in_bytes(path, &bytes, guid)?;
                }
            }
            libraries.push((*p, bytes));
        }
        let platforms: Vec<Platform> = built.iter().map(|(p, _, _)| *p).collect();
        let license_files = licenses::collect(cx.root, cx.tools, spec.package, &platforms)?;
        let icon = icon::model_png(spec.carries_faults)?;
        let resources = resources(cx, spec, &written, &platforms)?;
        let contents = Contents {
            xml: xml.as_bytes(),
            icon: &icon,
            libraries: &libraries,
            html: &html,
            licenses: &license_files,
            resources: &resources,
        };
        let bytes = archive(spec, &contents, flavour.folders)?;
        written.push(write_atomically(&cx.opts.out.join(flavour.subfolder), &format!("{}.fmu", spec.name), &bytes)?);
    }
    Ok(written)
}

/// The files of an FMU's `resources/`. The health FMU's maps come from running the EMA and
/// monitor archives just written (`written`, in [`FMUS`] order) with `ema-phm maps --health`
/// (built first unless `--no-build`), so they need this machine's platform in the archives.
fn resources(cx: &Run, spec: &FmuSpec, written: &[PathBuf], platforms: &[Platform]) -> Result<Vec<(String, Vec<u8>)>> {
    if spec.resources == Resources::None {
        return Ok(Vec::new());
    }
    ensure!(
        platforms.iter().any(|p| p.is_native()) && written.len() >= 2,
        "the maps of {} are computed by running the EMA and monitor archives on this machine: include its platform",
        spec.model_identifier
    );
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    if cx.opts.build {
        let status = Command::new(&cargo)
            .current_dir(cx.root)
            .args(["build", "--release", "-p", "ema-phm", "--bin", "ema-phm"])
            .status()
            .context("running cargo build -p ema-phm")?;
        ensure!(status.success(), "cargo build --release -p ema-phm failed ({status})");
    }
    let out = cx.target.join("health-resources");
    let exe = cx.target.join("release").join(format!("ema-phm{}", std::env::consts::EXE_SUFFIX));
    eprintln!("fmu-pack: computing the maps of {} (ema-phm maps --health)", spec.model_identifier);
    let status = Command::new(&exe)
        .current_dir(cx.root)
        .env("EMA_PHM_NO_PROGRESS", "1")
        .arg("maps")
        .arg("--health")
        .arg("--ema")
        .arg(&written[0])
        .arg("--monitor")
        .arg(&written[1])
        .arg("--out")
        .arg(&out)
        .status()
        .with_context(|| format!("running {}", exe.display()))?;
    ensure!(status.success(), "{} maps --health failed ({status})", exe.display());
    Ok(vec![("health_maps.json".to_string(), read(&out.join("health_maps.json"))?)])
}

/// Writes then renames, so a reader never sees a half-written file.
fn write_atomically(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let dest = dir.join(name);
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &dest).with_context(|| format!("renaming to {}", dest.display()))?;
    Ok(dest)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shape `tests/test_platforms.py` and the README rely on.
    #[test]
    fn platform_status_json() {
        let json = |s: PlatformStatus| serde_json::to_string(&s).unwrap();
        assert_eq!(json(PlatformStatus::Built { glibc: None }), r#"{"status":"built"}"#);
        assert_eq!(
            json(PlatformStatus::Built { glibc: Some(Glibc::Baseline) }),
            r#"{"status":"built","glibc_baseline":"2.17"}"#
        );
        assert_eq!(
            json(PlatformStatus::Built { glibc: Some(Glibc::BuildMachine) }),
            r#"{"status":"built","glibc":"build machine"}"#
        );
        assert_eq!(
            json(PlatformStatus::Skipped { reason: "no zig".into() }),
            r#"{"status":"skipped","reason":"no zig"}"#
        );
    }
}
