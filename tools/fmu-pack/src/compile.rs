//! Cross-compiling the FMU libraries for each platform, from this one Linux machine.
//!
//! - Linux (x86_64 and aarch64): `cargo zigbuild` with a glibc-versioned target
//!   (`x86_64-unknown-linux-gnu.2.17`), so zig links against glibc 2.17 stubs and the
//!   library loads on any glibc from 2.17 on (RHEL 7 and later).
//! - Windows: cargo with Debian's MinGW-w64 gcc as linker; Rust's windows-gnu target links
//!   its runtime statically, so the DLL imports only DLLs every Windows has.
//! - macOS: `cargo rustc` per slice with the toolchain's own lld and the libSystem stubs
//!   that zig ships, then the two slices are joined into one universal (fat) file.
//!
//! Every build gets the same `--remap-path-prefix` flags, so that the binaries do not
//! depend on where the checkout or the cargo home is: two clones build identical archives.
//! All builds go to one target directory of their own (`target/fmu-pack`), so they never
//! wait on, or invalidate, the workspace's ordinary release build.

use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context, Result};

use crate::platform::{Platform, Toolchains, MACOS_MINIMUM};
use crate::FmuSpec;

/// Where the cross builds live.
pub fn cross_target_dir(target: &Path) -> PathBuf {
    target.join("fmu-pack")
}

/// The flags every cross build shares: paths in panic messages and debug info written
/// relative to fixed names instead of this machine's folders (the checkout, the target
/// directory, where build scripts generate code, and the cargo home).
fn rustflags(root: &Path, target: &Path) -> Vec<String> {
    // The target directory after the checkout: it usually lies inside it, and the last
    // matching prefix wins.
    let mut flags = vec![
        format!("--remap-path-prefix={}=/ema-prognostics", root.display()),
        format!("--remap-path-prefix={}=/target", target.display()),
    ];
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = cargo_home {
        flags.push(format!("--remap-path-prefix={}=/cargo", home.display()));
    }
    flags
}

fn cargo(tools: &Toolchains) -> std::process::Command {
    tools.command(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

/// Builds the libraries of `fmus` for `platform`; returns, per FMU, the path of the file to
/// put into `binaries/<folder>/`.
pub fn build(
    root: &Path,
    target: &Path,
    tools: &Toolchains,
    platform: Platform,
    fmus: &[FmuSpec],
) -> Result<Vec<PathBuf>> {
    let dir = cross_target_dir(target);
    match platform {
        Platform::Linux64 | Platform::Aarch64Linux => {
            let (major, minor) = crate::platform::GLIBC_BASELINE;
            let triple = platform.rust_targets()[0];
            let mut flags = rustflags(root, target);
            flags.push("-Cstrip=symbols".into());
            let mut cmd = cargo(tools);
            cmd.current_dir(root)
                .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"))
                .args(["zigbuild", "--release", "--target"])
                .arg(format!("{triple}.{major}.{minor}"))
                .arg("--target-dir")
                .arg(&dir);
            for f in fmus {
                cmd.args(["-p", f.package]);
            }
            run(&mut cmd, platform)?;
            Ok(expected_outputs(target, platform, fmus))
        }
        Platform::Win64 => {
            let triple = platform.rust_targets()[0];
            let mut flags = rustflags(root, target);
            // GNU ld stamps PE files with the link time unless told not to.
            flags.extend(["-Clink-arg=-Wl,--no-insert-timestamp".to_string(), "-Cstrip=symbols".to_string()]);
            let mut cmd = cargo(tools);
            cmd.current_dir(root)
                .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"))
                .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", "x86_64-w64-mingw32-gcc")
                .args(["build", "--release", "--target", triple, "--target-dir"])
                .arg(&dir);
            for f in fmus {
                cmd.args(["-p", f.package]);
            }
            run(&mut cmd, platform)?;
            Ok(expected_outputs(target, platform, fmus))
        }
        Platform::Darwin64 => {
            build_darwin(root, target, tools, fmus)?;
            Ok(expected_outputs(target, platform, fmus))
        }
    }
}

/// Where [`build`] leaves the library of each FMU for `platform`.
pub fn expected_outputs(target: &Path, platform: Platform, fmus: &[FmuSpec]) -> Vec<PathBuf> {
    let dir = cross_target_dir(target);
    fmus.iter()
        .map(|f| match platform {
            Platform::Darwin64 => universal_path(&dir, f),
            _ => dir.join(platform.rust_targets()[0]).join("release").join(platform.cargo_artifact(f.model_identifier)),
        })
        .collect()
}

fn universal_path(dir: &Path, f: &FmuSpec) -> PathBuf {
    dir.join("universal-apple-darwin").join(Platform::Darwin64.library_name(f.model_identifier))
}

fn run(cmd: &mut std::process::Command, platform: Platform) -> Result<()> {
    let status = cmd.status().with_context(|| format!("running {:?} for {platform}", cmd.get_program()))?;
    ensure!(status.success(), "the {platform} build failed ({status}): {:?}", cmd);
    Ok(())
}

/// A folder laid out like the few parts of a macOS SDK a dylib link needs: `usr/lib` with
/// libSystem (and libc, libm, which are libSystem on macOS), from zig's stubs. lld does not
/// know the `arm64e.x1` target names of zig's stub file, so those entries are left out.
fn macos_sdk(dir: &Path, tools: &Toolchains) -> Result<PathBuf> {
    let zig = tools.zig_lib_dir()?;
    let stub = zig.join("libc/darwin/libSystem.tbd");
    let text = std::fs::read_to_string(&stub).with_context(|| format!("reading zig's {}", stub.display()))?;
    let sdk = dir.join("macos-sdk");
    let lib = sdk.join("usr/lib");
    std::fs::create_dir_all(&lib)?;
    let filtered = without_unknown_targets(&text);
    for name in ["libSystem.tbd", "libc.tbd", "libm.tbd"] {
        std::fs::write(lib.join(name), &filtered)?;
    }
    let settings = zig.join("libc/darwin/SDKSettings.json");
    if settings.is_file() {
        std::fs::copy(&settings, sdk.join("SDKSettings.json"))?;
    }
    Ok(sdk)
}

/// Removes `arm64e.x1-*` entries from the target lists of a TAPI stub.
fn without_unknown_targets(tbd: &str) -> String {
    let mut out = String::with_capacity(tbd.len());
    let mut rest = tbd;
    while let Some(open) = rest.find('[') {
        out.push_str(&rest[..=open]);
        rest = &rest[open + 1..];
        let Some(close) = rest.find(']') else { break };
        let list = &rest[..close];
        if list.contains("-macos") || list.contains("-maccatalyst") {
            let items: Vec<&str> =
                list.split(',').map(str::trim).filter(|s| !s.is_empty() && !s.contains("arm64e.x1")).collect();
            out.push(' ');
            out.push_str(&items.join(", "));
            out.push(' ');
        } else {
            out.push_str(list);
        }
        rest = &rest[close..];
    }
    out.push_str(rest);
    out
}

fn build_darwin(root: &Path, target: &Path, tools: &Toolchains, fmus: &[FmuSpec]) -> Result<()> {
    let dir = &cross_target_dir(target);
    let sdk = macos_sdk(dir, tools)?;
    let lld = tools.rust_lld();
    let flags = rustflags(root, target).join("\x1f");
    for f in fmus {
        let mut slices = Vec::new();
        for triple in Platform::Darwin64.rust_targets() {
            let mut cmd = cargo(tools);
            cmd.current_dir(root)
                .env("CARGO_ENCODED_RUSTFLAGS", &flags)
                .env("SDKROOT", &sdk)
                .env("MACOSX_DEPLOYMENT_TARGET", MACOS_MINIMUM)
                .args([
                    "rustc",
                    "--release",
                    "--lib",
                    "--crate-type",
                    "cdylib",
                    "-p",
                    f.package,
                    "--target",
                    triple,
                    "--target-dir",
                ])
                .arg(dir)
                .arg("--")
                .arg(format!("-Clinker={}", lld.display()))
                .arg("-Clinker-flavor=ld64.lld")
                // A relative install name: the host loads the file by path, and nothing
                // that links against it should look for it at a build machine's path.
                .args([
                    "-Clink-arg=-install_name",
                    &format!("-Clink-arg=@rpath/{}", Platform::Darwin64.library_name(f.model_identifier)),
                ])
                // arm64 requires a signature; x86_64 gets the same ad-hoc one.
                .arg("-Clink-arg=-adhoc_codesign");
            run(&mut cmd, Platform::Darwin64)?;
            let slice = dir.join(triple).join("release").join(Platform::Darwin64.cargo_artifact(f.model_identifier));
            slices.push(std::fs::read(&slice).with_context(|| format!("reading {}", slice.display()))?);
        }
        let mut fat = fat_macho::FatWriter::new();
        for s in &slices {
            fat.add(s.clone())
                .map_err(|e| anyhow::anyhow!("adding a slice of {} to the universal dylib: {e}", f.model_identifier))?;
        }
        let universal = universal_path(dir, f);
        std::fs::create_dir_all(universal.parent().unwrap())?;
        let mut bytes = Vec::new();
        fat.write_to(&mut bytes).map_err(|e| anyhow::anyhow!("writing the universal dylib: {e}"))?;
        if bytes.is_empty() {
            bail!("the universal dylib of {} is empty", f.model_identifier);
        }
        std::fs::write(&universal, bytes)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stub_filter_drops_only_the_targets_lld_cannot_read() {
        let tbd = "targets: [ x86_64-macos, arm64e.x1-macos,\n  arm64-macos ]\nsymbols: [ _a, _b ]\n";
        let out = without_unknown_targets(tbd);
        assert_eq!(out, "targets: [ x86_64-macos, arm64-macos ]\nsymbols: [ _a, _b ]\n");
    }
}
