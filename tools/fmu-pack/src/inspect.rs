//! What a built library shows a host before it runs any code: its file format and
//! architectures, the symbols it exports, the libraries it imports, the glibc versions it
//! needs (ELF), and the install name, minimum macOS and signature of each Mach-O slice.
//!
//! [`inspect`] reads that out of the bytes (goblin parses ELF, PE and Mach-O alike);
//! [`problems`] says what in it a host of that platform could trip over. The packager
//! refuses to write an archive with a problem, and `fmu-pack inspect` prints the report.

use anyhow::{bail, Context, Result};
use goblin::mach::load_command::CommandVariant;
use goblin::mach::{Mach, MachO, SingleArch};
use goblin::Object;
use serde::Serialize;

use crate::platform::{Platform, GLIBC_BASELINE, MACOS_MINIMUM};

/// The functions of the FMI 2.0 common and Co-Simulation interfaces (FMI 2.0.4, sections 2.1
/// and 4.2): a library must export all of them, and this project's export nothing else.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Shared libraries a Linux host always has (glibc's own and the GCC unwinder).
const LINUX_SYSTEM_LIBRARIES: [&str; 7] =
    ["libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1", "libgcc_s.so.1", "ld-linux-x86-64.so.2"];

/// DLLs every 64-bit Windows since 8 has (Rust's std imports these; the api-ms-win sets are
/// forwarders into kernel32 and are resolved by the loader itself).
const WINDOWS_SYSTEM_DLLS: [&str; 9] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "advapi32.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// One library file, as a host sees it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Report {
    /// "ELF", "PE" or "Mach-O universal".
    pub format: String,
    /// One entry per architecture (two for a universal Mach-O).
    pub slices: Vec<Slice>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Slice {
    /// "x86_64" or "aarch64".
    pub arch: String,
    /// Exported symbol names, sorted, without the Mach-O leading underscore.
    pub exports: Vec<String>,
    /// Libraries the loader must find (DT_NEEDED, PE import DLLs, LC_LOAD_DYLIB).
    pub imports: Vec<String>,
    /// ELF only: the newest `GLIBC_x.y` version any imported symbol needs.
    pub glibc_needed: Option<String>,
    /// Mach-O only: LC_ID_DYLIB.
    pub install_name: Option<String>,
    /// Mach-O only: LC_BUILD_VERSION's minimum OS, "major.minor".
    pub minimum_os: Option<String>,
    /// Mach-O only: whether an LC_CODE_SIGNATURE is present.
    pub signed: Option<bool>,
}

/// Reads the report out of a library's bytes.
pub fn inspect(bytes: &[u8]) -> Result<Report> {
    match Object::parse(bytes).context("not a library goblin can read")? {
        Object::Elf(elf) => {
            let arch = match elf.header.e_machine {
                goblin::elf::header::EM_X86_64 => "x86_64",
                goblin::elf::header::EM_AARCH64 => "aarch64",
                other => bail!("ELF machine {other} is neither x86_64 nor aarch64"),
            };
            let mut exports: Vec<String> = elf
                .dynsyms
                .iter()
                .filter(|s| s.st_shndx != 0 && s.st_bind() != goblin::elf::sym::STB_LOCAL && s.st_name != 0)
                .filter_map(|s| elf.dynstrtab.get_at(s.st_name).map(String::from))
                .collect();
            exports.sort();
            exports.dedup();
            let mut versions = Vec::new();
            if let Some(verneed) = &elf.verneed {
                for need in verneed.iter() {
                    for aux in need.iter() {
                        if let Some(name) = elf.dynstrtab.get_at(aux.vna_name) {
                            versions.push(name.to_string());
                        }
                    }
                }
            }
            let glibc_needed =
                versions.iter().filter_map(|v| glibc_version(v).map(|n| (n, v.clone()))).max().map(|(_, v)| v);
            Ok(Report {
                format: "ELF".into(),
                slices: vec![Slice {
                    arch: arch.into(),
                    exports,
                    imports: elf.libraries.iter().map(|s| s.to_string()).collect(),
                    glibc_needed,
                    install_name: None,
                    minimum_os: None,
                    signed: None,
                }],
            })
        }
        Object::PE(pe) => {
            let arch = match pe.header.coff_header.machine {
                goblin::pe::header::COFF_MACHINE_X86_64 => "x86_64",
                goblin::pe::header::COFF_MACHINE_ARM64 => "aarch64",
                other => bail!("PE machine {other:#x} is neither x86_64 nor arm64"),
            };
            let mut exports: Vec<String> = pe.exports.iter().filter_map(|e| e.name.map(String::from)).collect();
            exports.sort();
            let mut imports: Vec<String> = pe.libraries.iter().map(|s| s.to_string()).collect();
            imports.sort();
            Ok(Report {
                format: "PE".into(),
                slices: vec![Slice {
                    arch: arch.into(),
                    exports,
                    imports,
                    glibc_needed: None,
                    install_name: None,
                    minimum_os: None,
                    signed: None,
                }],
            })
        }
        Object::Mach(Mach::Fat(fat)) => {
            let mut slices = Vec::new();
            for i in 0..fat.narches {
                match fat.get(i).with_context(|| format!("slice {i} of the universal file"))? {
                    SingleArch::MachO(m) => slices.push(macho_slice(&m)?),
                    SingleArch::Archive(_) => bail!("slice {i} is a static archive, not a dylib"),
                }
            }
            Ok(Report { format: "Mach-O universal".into(), slices })
        }
        Object::Mach(Mach::Binary(m)) => Ok(Report { format: "Mach-O".into(), slices: vec![macho_slice(&m)?] }),
        _ => bail!("not an ELF, PE or Mach-O library"),
    }
}

fn macho_slice(m: &MachO) -> Result<Slice> {
    let arch = match m.header.cputype {
        goblin::mach::cputype::CPU_TYPE_X86_64 => "x86_64",
        goblin::mach::cputype::CPU_TYPE_ARM64 => "aarch64",
        other => bail!("Mach-O CPU type {other} is neither x86_64 nor arm64"),
    };
    let mut exports: Vec<String> = m
        .exports()
        .context("reading the Mach-O export trie")?
        .into_iter()
        .map(|e| e.name.strip_prefix('_').unwrap_or(&e.name).to_string())
        .collect();
    exports.sort();
    let mut minimum_os = None;
    let mut signed = false;
    for lc in &m.load_commands {
        match &lc.command {
            CommandVariant::BuildVersion(b) => {
                minimum_os = Some(format!("{}.{}", b.minos >> 16, (b.minos >> 8) & 0xff))
            }
            CommandVariant::VersionMinMacosx(v) => {
                minimum_os = Some(format!("{}.{}", v.version >> 16, (v.version >> 8) & 0xff))
            }
            CommandVariant::CodeSignature(_) => signed = true,
            _ => {}
        }
    }
    Ok(Slice {
        arch: arch.into(),
        exports,
        // goblin lists the dylib itself among its libraries (as "self" or by its own name).
        imports: m.libs.iter().filter(|l| **l != "self" && Some(**l) != m.name).map(|s| s.to_string()).collect(),
        glibc_needed: None,
        install_name: m.name.map(String::from),
        minimum_os,
        signed: Some(signed),
    })
}

/// `GLIBC_2.14` -> (2, 14); `GLIBC_PRIVATE` and other names -> None.
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let v = name.strip_prefix("GLIBC_")?;
    let mut parts = v.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next().map_or(Some(0), |p| p.parse().ok())?;
    Some((major, minor))
}

fn version_at_most(text: &str, limit: (u32, u32)) -> bool {
    let mut p = text.split('.').map(|x| x.parse::<u32>().unwrap_or(u32::MAX));
    let v = (p.next().unwrap_or(u32::MAX), p.next().unwrap_or(0));
    v <= limit
}

/// What a host of `platform` could trip over in this FMI 2 library; empty when none.
pub fn problems(platform: Platform, report: &Report) -> Vec<String> {
    problems_with(platform, report, fmi2_exports_problem)
}

/// Why a list of exports is not exactly the 34 fmi2 functions, or None.
pub fn fmi2_exports_problem(exports: &[String]) -> Option<String> {
    let mut expected: Vec<&str> = FMI2_CS_FUNCTIONS.to_vec();
    expected.sort_unstable();
    let exports: Vec<&str> = exports.iter().map(String::as_str).collect();
    if exports == expected {
        return None;
    }
    let extra: Vec<&&str> = exports.iter().filter(|e| !expected.contains(e)).take(5).collect();
    let missing: Vec<&&str> = expected.iter().filter(|e| !exports.contains(e)).collect();
    Some(format!(
        "exports {} symbols, expected the 34 fmi2 functions; missing {missing:?}, extra (first 5) {extra:?}",
        exports.len()
    ))
}

/// As [`problems`], with the rule for the exported symbols given (FMI 3 libraries export
/// the fmi3 functions instead); everything else a host checks is the same.
pub fn problems_with(
    platform: Platform,
    report: &Report,
    exports_problem: impl Fn(&[String]) -> Option<String>,
) -> Vec<String> {
    let mut out = Vec::new();
    let (format, arches): (&str, &[&str]) = match platform {
        Platform::Linux64 => ("ELF", &["x86_64"]),
        Platform::Aarch64Linux => ("ELF", &["aarch64"]),
        Platform::Win64 => ("PE", &["x86_64"]),
        Platform::Darwin64 => ("Mach-O universal", &["x86_64", "aarch64"]),
    };
    if report.format != format {
        out.push(format!("{platform}: format is {}, expected {format}", report.format));
    }
    let got: Vec<&str> = report.slices.iter().map(|s| s.arch.as_str()).collect();
    if got != arches {
        out.push(format!("{platform}: architectures {got:?}, expected {arches:?}"));
    }
    for s in &report.slices {
        let at = format!("{platform} ({})", s.arch);
        if let Some(p) = exports_problem(&s.exports) {
            out.push(format!("{at}: {p}"));
        }
        match platform {
            Platform::Linux64 | Platform::Aarch64Linux => {
                for lib in &s.imports {
                    if !LINUX_SYSTEM_LIBRARIES.contains(&lib.as_str()) && !lib.starts_with("ld-linux") {
                        out.push(format!("{at}: needs {lib}, which is not part of glibc"));
                    }
                }
                let (major, minor) = GLIBC_BASELINE;
                match &s.glibc_needed {
                    Some(v) if glibc_version(v).is_some_and(|n| n > GLIBC_BASELINE) => {
                        out.push(format!("{at}: needs {v}, newer than the baseline GLIBC_{major}.{minor}"))
                    }
                    _ => {}
                }
            }
            Platform::Win64 => {
                for dll in &s.imports {
                    if !WINDOWS_SYSTEM_DLLS.contains(&dll.to_ascii_lowercase().as_str()) {
                        out.push(format!("{at}: imports {dll}, which is not a Windows system DLL"));
                    }
                }
            }
            Platform::Darwin64 => {
                match &s.install_name {
                    Some(n) if n.starts_with("@rpath/") || n.starts_with("@loader_path/") || !n.contains('/') => {}
                    other => out.push(format!("{at}: install name {other:?} is not relative (@rpath/...)")),
                }
                match &s.minimum_os {
                    Some(v) if version_at_most(v, (11, 0)) => {}
                    other => out.push(format!("{at}: minimum macOS {other:?}, expected {MACOS_MINIMUM} or lower")),
                }
                if s.signed != Some(true) {
                    out.push(format!("{at}: no code signature (arm64 macOS refuses to load unsigned code)"));
                }
                for lib in &s.imports {
                    if !lib.starts_with("/usr/lib/") && !lib.starts_with("/System/Library/") {
                        out.push(format!("{at}: links {lib}, which is not part of macOS"));
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glibc_versions_compare_numerically() {
        assert_eq!(glibc_version("GLIBC_2.2.5"), Some((2, 2)));
        assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
        assert!(glibc_version("GLIBC_2.17") > glibc_version("GLIBC_2.3"));
        assert_eq!(glibc_version("GLIBC_PRIVATE"), None);
        assert!(
            version_at_most("10.12", (11, 0)) && version_at_most("11.0", (11, 0)) && !version_at_most("15.0", (11, 0))
        );
    }

    fn slice(arch: &str, exports: &[&str]) -> Slice {
        Slice {
            arch: arch.into(),
            exports: exports.iter().map(|s| s.to_string()).collect(),
            imports: vec!["libc.so.6".into()],
            glibc_needed: Some("GLIBC_2.14".into()),
            install_name: None,
            minimum_os: None,
            signed: None,
        }
    }

    #[test]
    fn a_clean_linux_report_has_no_problem_and_each_defect_is_named() {
        let mut all: Vec<&str> = FMI2_CS_FUNCTIONS.to_vec();
        all.sort_unstable();
        let good = Report { format: "ELF".into(), slices: vec![slice("x86_64", &all)] };
        assert_eq!(problems(Platform::Linux64, &good), Vec::<String>::new());

        let mut extra = all.clone();
        extra.push("rust_eh_personality");
        extra.sort_unstable();
        let mut bad = Report { format: "ELF".into(), slices: vec![slice("x86_64", &extra)] };
        bad.slices[0].glibc_needed = Some("GLIBC_2.34".into());
        bad.slices[0].imports.push("libssl.so.3".into());
        let p = problems(Platform::Linux64, &bad).join("\n");
        assert!(p.contains("rust_eh_personality"), "{p}");
        assert!(p.contains("GLIBC_2.34"), "{p}");
        assert!(p.contains("libssl.so.3"), "{p}");
        assert!(problems(Platform::Aarch64Linux, &good).iter().any(|m| m.contains("architectures")));
    }
}
