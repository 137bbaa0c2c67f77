//! The platforms an FMU archive can carry: their FMI folder names, the Rust targets that
//! build them, the file name of the library inside the folder, and whether this machine has
//! the toolchain to build each one (and if not, why not).
//!
//! The folder names are FMI 2.0's (`linux64`, `win64`, `darwin64`), except ARM Linux, which
//! FMI 2.0 does not name: `linux64` is taken by x86_64 and is where FMI 2 importers such as
//! fmpy and FMI Library look on every 64-bit Linux, so the ARM library goes to
//! `aarch64-linux`, the FMI 3.0 platform tuple, which FMI 3-aware importers already know.

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Result};

/// One platform folder of the archive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Platform {
    /// x86_64 Linux, built against the glibc [`GLIBC_BASELINE`].
    Linux64,
    /// x86_64 Windows (MinGW-w64 toolchain; the DLL imports only system DLLs).
    Win64,
    /// macOS, one universal x86_64 + arm64 dylib.
    Darwin64,
    /// 64-bit ARM Linux, against the same glibc baseline.
    Aarch64Linux,
}

/// The oldest glibc the Linux libraries need: every versioned glibc symbol they import is at
/// most this version (zig links against stubs of exactly this release).
pub const GLIBC_BASELINE: (u32, u32) = (2, 17);

/// The oldest macOS the dylib loads on (both slices), written into LC_BUILD_VERSION.
pub const MACOS_MINIMUM: &str = "11.0";

impl Platform {
    pub const ALL: [Platform; 4] = [Platform::Linux64, Platform::Win64, Platform::Darwin64, Platform::Aarch64Linux];

    /// The folder under `binaries/`.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    pub fn from_folder(name: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.folder() == name)
    }

    /// The Rust target triples compiled for this platform (two for the universal dylib).
    pub fn rust_targets(self) -> &'static [&'static str] {
        match self {
            Platform::Linux64 => &["x86_64-unknown-linux-gnu"],
            Platform::Win64 => &["x86_64-pc-windows-gnu"],
            Platform::Darwin64 => &["x86_64-apple-darwin", "aarch64-apple-darwin"],
            Platform::Aarch64Linux => &["aarch64-unknown-linux-gnu"],
        }
    }

    /// The library's file name inside the folder, as FMI requires: `<modelIdentifier>.<ext>`.
    pub fn library_name(self, model_identifier: &str) -> String {
        format!("{model_identifier}.{}", self.extension())
    }

    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// The name cargo gives the cdylib of crate library `lib_name` on this platform's targets.
    pub fn cargo_artifact(self, lib_name: &str) -> String {
        match self {
            Platform::Win64 => format!("{lib_name}.dll"),
            _ => format!("lib{lib_name}.{}", self.extension()),
        }
    }

    /// Whether libraries of this platform can be loaded by this very process (used to ask
    /// the library itself whether it accepts the committed GUID).
    pub fn is_native(self) -> bool {
        matches!(
            (self, std::env::consts::OS, std::env::consts::ARCH),
            (Platform::Linux64, "linux", "x86_64")
                | (Platform::Aarch64Linux, "linux", "aarch64")
                | (Platform::Win64, "windows", "x86_64")
                | (Platform::Darwin64, "macos", _)
        )
    }
}

impl fmt::Display for Platform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.folder())
    }
}

/// Parses `--platforms`: a comma-separated list of folder names, `all`, or `native` (the one
/// platform of the machine running the packager).
pub fn parse_list(text: &str) -> Result<Vec<Platform>> {
    let mut out = Vec::new();
    for word in text.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        match word {
            "all" => out.extend(Platform::ALL),
            "native" => match Platform::ALL.into_iter().find(|p| p.is_native()) {
                Some(p) => out.push(p),
                None => bail!(
                    "this machine ({}/{}) is none of the packaged platforms",
                    std::env::consts::OS,
                    std::env::consts::ARCH
                ),
            },
            other => match Platform::from_folder(other) {
                Some(p) => out.push(p),
                None => bail!(
                    "unknown platform {other:?}: expected a comma-separated list of {}, or `all`, or `native`",
                    Platform::ALL.map(|p| p.folder()).join(", ")
                ),
            },
        }
    }
    if out.is_empty() {
        bail!("--platforms is empty");
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// The tools of this machine that the builds use, found once.
#[derive(Debug, Clone)]
pub struct Toolchains {
    /// `PATH` for the child processes: the project's `.venv/bin` (ziglang, cargo-zigbuild)
    /// first, then the caller's.
    pub path: std::ffi::OsString,
    pub sysroot: PathBuf,
    pub host: String,
}

impl Toolchains {
    pub fn discover(root: &Path) -> Result<Toolchains> {
        let mut dirs = vec![root.join(".venv/bin")];
        if let Some(p) = std::env::var_os("PATH") {
            dirs.extend(std::env::split_paths(&p));
        }
        let path = std::env::join_paths(dirs)?;
        let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
        let sysroot = run_text(Command::new(&rustc).args(["--print", "sysroot"]))
            .map_err(|e| anyhow::anyhow!("cannot ask rustc for its sysroot: {e}"))?;
        let version = run_text(Command::new(&rustc).arg("-vV")).map_err(|e| anyhow::anyhow!("rustc -vV: {e}"))?;
        let host = version
            .lines()
            .find_map(|l| l.strip_prefix("host: "))
            .ok_or_else(|| anyhow::anyhow!("rustc -vV printed no host line"))?
            .to_string();
        Ok(Toolchains { path, sysroot: PathBuf::from(sysroot), host })
    }

    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new(program);
        c.env("PATH", &self.path);
        c
    }

    /// Why this platform cannot be built here, or `None` when it can.
    pub fn missing(&self, platform: Platform) -> Option<String> {
        let mut why = Vec::new();
        for t in platform.rust_targets() {
            if !self.sysroot.join("lib/rustlib").join(t).join("lib").is_dir() {
                why.push(format!("the Rust standard library for {t} is not installed (`rustup target add {t}`)"));
            }
        }
        let needs_zig = matches!(platform, Platform::Linux64 | Platform::Aarch64Linux | Platform::Darwin64);
        if needs_zig && self.zig_lib_dir().is_err() {
            why.push("zig is missing (PyPI package `ziglang` in .venv: `bash scripts/setup.sh`)".into());
        }
        match platform {
            Platform::Linux64 | Platform::Aarch64Linux => {
                if run_text(self.command("cargo-zigbuild").arg("--version")).is_err() {
                    why.push(
                        "cargo-zigbuild is missing (PyPI package `cargo-zigbuild` in .venv: `bash scripts/setup.sh`)"
                            .into(),
                    );
                }
            }
            Platform::Win64 => {
                if run_text(self.command("x86_64-w64-mingw32-gcc").arg("--version")).is_err() {
                    why.push("x86_64-w64-mingw32-gcc is missing (Debian package `mingw-w64`)".into());
                }
            }
            Platform::Darwin64 => {
                if !self.rust_lld().is_file() {
                    why.push(format!("rust-lld is missing from the Rust toolchain ({})", self.rust_lld().display()));
                }
            }
        }
        (!why.is_empty()).then(|| why.join("; "))
    }

    /// The linker for the Mach-O slices: the LLVM lld that ships with every rustup toolchain.
    /// zig's own Mach-O linker ignores `-exported_symbols_list` and would export every Rust
    /// symbol; lld honours it, writes the ad-hoc signature and takes a relative install name.
    pub fn rust_lld(&self) -> PathBuf {
        self.sysroot.join("lib/rustlib").join(&self.host).join("bin/rust-lld")
    }

    /// zig's library folder (it holds the macOS libSystem stubs the Mach-O link needs).
    pub fn zig_lib_dir(&self) -> Result<PathBuf> {
        let env = run_text(self.command("python3").args(["-m", "ziglang", "env"]))
            .or_else(|_| run_text(self.command("zig").arg("env")))?;
        lib_dir_of_zig_env(&env).ok_or_else(|| anyhow::anyhow!("`zig env` printed no lib_dir:\n{env}"))
    }
}

/// The `lib_dir` entry of `zig env`, which older zig prints as JSON (`"lib_dir": "..."`) and
/// newer zig as ZON (`.lib_dir = "..."`).
fn lib_dir_of_zig_env(text: &str) -> Option<PathBuf> {
    text.lines().find_map(|line| {
        let rest = line.trim().strip_prefix("\"lib_dir\":").or_else(|| line.trim().strip_prefix(".lib_dir ="))?;
        let value = rest.trim().trim_end_matches(',').trim();
        Some(PathBuf::from(value.strip_prefix('"')?.strip_suffix('"')?))
    })
}

/// Runs a command and returns its trimmed standard output, or why it failed.
pub fn run_text(cmd: &mut Command) -> Result<String> {
    let out = cmd.output().map_err(|e| anyhow::anyhow!("cannot run {:?}: {e}", cmd.get_program()))?;
    if !out.status.success() {
        bail!("{:?} failed ({}): {}", cmd.get_program(), out.status, String::from_utf8_lossy(&out.stderr).trim());
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platform_lists_parse_and_refuse_unknown_names() {
        assert_eq!(parse_list("all").unwrap(), Platform::ALL.to_vec());
        assert_eq!(parse_list("win64, linux64,win64").unwrap(), vec![Platform::Linux64, Platform::Win64]);
        let e = parse_list("linux64,win32").unwrap_err().to_string();
        assert!(e.contains("\"win32\"") && e.contains("aarch64-linux"), "{e}");
        assert!(parse_list(" , ").is_err());
    }

    #[test]
    fn a_missing_toolchain_is_named_with_its_package() {
        let empty = std::env::temp_dir().join(format!("fmu-pack-empty-path-{}", std::process::id()));
        std::fs::create_dir_all(&empty).unwrap();
        let tools = Toolchains {
            path: empty.clone().into_os_string(),
            sysroot: empty.clone(),
            host: "x86_64-unknown-linux-gnu".into(),
        };
        let win = tools.missing(Platform::Win64).expect("no toolchain on an empty PATH");
        assert!(win.contains("rustup target add x86_64-pc-windows-gnu") && win.contains("mingw-w64"), "{win}");
        let linux = tools.missing(Platform::Linux64).unwrap();
        assert!(linux.contains("cargo-zigbuild") && linux.contains("ziglang"), "{linux}");
        let mac = tools.missing(Platform::Darwin64).unwrap();
        assert!(mac.contains("rust-lld") && mac.contains("aarch64-apple-darwin"), "{mac}");
        std::fs::remove_dir_all(&empty).unwrap();
    }

    #[test]
    fn zig_env_lib_dir_in_both_formats() {
        let zon = ".{\n    .zig_exe = \"/z/zig\",\n    .lib_dir = \"/z/lib\",\n}";
        let json = "{\n \"zig_exe\": \"/z/zig\",\n \"lib_dir\": \"/y/lib\",\n}";
        assert_eq!(lib_dir_of_zig_env(zon), Some(PathBuf::from("/z/lib")));
        assert_eq!(lib_dir_of_zig_env(json), Some(PathBuf::from("/y/lib")));
        assert_eq!(lib_dir_of_zig_env("nothing"), None);
    }

    #[test]
    fn library_names_follow_the_fmi_rule() {
        assert_eq!(Platform::Win64.library_name("ema"), "ema.dll");
        assert_eq!(Platform::Darwin64.library_name("ema_monitor"), "ema_monitor.dylib");
        assert_eq!(Platform::Aarch64Linux.cargo_artifact("ema"), "libema.so");
        assert_eq!(Platform::Win64.cargo_artifact("ema"), "ema.dll");
    }
}
