//! The license texts an FMU archive must carry, because its binaries redistribute the
//! project's code and every Rust crate linked into them.
//!
//! The crates are read from `cargo metadata`: the packages the FMU crate depends on through
//! normal (linked) dependencies, on every target platform the archive holds; build and dev
//! dependencies are not linked and are left out. Each crate's own license files (LICENSE*,
//! LICENCE*, COPYING*, NOTICE*, as published in its source package) are copied verbatim;
//! a crate without such a file gets a note with its SPDX expression. The Rust standard
//! library, linked into every binary, is listed as well.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::platform::{run_text, Platform, Toolchains};

/// One file of `documentation/licenses/`: its name there and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LicenseFile {
    pub name: String,
    pub text: Vec<u8>,
}

#[derive(Debug, Clone)]
struct Crate {
    name: String,
    version: String,
    license: String,
    dir: PathBuf,
    workspace_member: bool,
}

/// The license files for the archive of cargo package `package` holding `platforms`.
pub fn collect(root: &Path, tools: &Toolchains, package: &str, platforms: &[Platform]) -> Result<Vec<LicenseFile>> {
    let mut crates: BTreeMap<String, Crate> = BTreeMap::new();
    let mut triples: BTreeSet<&str> = BTreeSet::new();
    for p in platforms {
        triples.extend(p.rust_targets());
    }
    for triple in triples {
        for c in linked_crates(root, tools, package, triple)? {
            crates.insert(format!("{}-{}", c.name, c.version), c);
        }
    }
    let mut files = Vec::new();
    let mut index = String::from(
        "Licenses of the software in this FMU's binaries\n\
         ================================================\n\n\
         The binaries under binaries/ are built from this project's source and link the Rust\n\
         crates below, and the Rust standard library. Each crate's license files are in the\n\
         folder named after it. The project's own crates are licensed as the project is\n\
         (project/).\n\n",
    );
    let project = project_files(root)?;
    index.push_str(&format!("{:<40} {:<12} {}\n", "crate", "version", "license"));
    for c in crates.values() {
        index.push_str(&format!("{:<40} {:<12} {}\n", c.name, c.version, c.license));
        if c.workspace_member {
            continue;
        }
        let folder = format!("{}-{}", c.name, c.version);
        let found = license_files_in(&c.dir)?;
        if found.is_empty() {
            files.push(LicenseFile {
                name: format!("{folder}/LICENSE-NOTE.txt"),
                text: format!(
                    "{} {} is published under the SPDX license expression `{}` and its source package\n\
                     carries no license file; the standard text of that license applies.\n",
                    c.name, c.version, c.license
                )
                .into_bytes(),
            });
        }
        for (name, text) in found {
            files.push(LicenseFile { name: format!("{folder}/{name}"), text });
        }
    }
    index.push_str(&format!("{:<40} {:<12} {}\n", "Rust standard library", rustc_version(tools), "MIT OR Apache-2.0"));
    index.push_str(
        "\nThe Rust standard library (std, core, alloc and the crates they include) is\n\
         Copyright (c) The Rust Project Contributors, dual-licensed under the MIT license and\n\
         the Apache License 2.0, whose texts are in project/ (the same licenses this project\n\
         uses).\n",
    );
    if platforms.contains(&Platform::Win64) {
        index.push_str(
            "\nThe win64 DLL also contains the MinGW-w64 runtime start-up code and libgcc's\n\
             unwinder, linked statically by the windows-gnu toolchain; libgcc is distributed\n\
             under the GCC Runtime Library Exception, which places no condition on the DLL,\n\
             and the MinGW-w64 runtime is in the public domain or under the ZPL 2.1.\n",
        );
    }
    for (name, text) in project {
        files.push(LicenseFile { name: format!("project/{name}"), text });
    }
    files.push(LicenseFile { name: "README.txt".into(), text: index.into_bytes() });
    files.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(files)
}

fn rustc_version(tools: &Toolchains) -> String {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    run_text(tools.command(rustc).arg("--version"))
        .ok()
        .and_then(|v| v.split_whitespace().nth(1).map(String::from))
        .unwrap_or_else(|| "unknown".into())
}

/// The project's license files at the workspace root.
fn project_files(root: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let found = license_files_in(root)?;
    if found.is_empty() {
        bail!("the workspace root {} has no LICENSE file", root.display());
    }
    Ok(found)
}

/// LICENSE*, LICENCE*, COPYING*, NOTICE* files of a folder, sorted by name.
fn license_files_in(dir: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let mut out = Vec::new();
    let entries = std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))?;
    for e in entries {
        let e = e?;
        let name = e.file_name().to_string_lossy().to_string();
        let upper = name.to_ascii_uppercase();
        let is_license = ["LICENSE", "LICENCE", "COPYING", "NOTICE", "UNLICENSE"].iter().any(|p| upper.starts_with(p));
        if is_license && e.file_type()?.is_file() {
            out.push((name, std::fs::read(e.path())?));
        }
    }
    out.sort();
    Ok(out)
}

/// The packages linked into `package`'s library on `triple`: its normal dependencies,
/// transitively, itself included.
fn linked_crates(root: &Path, tools: &Toolchains, package: &str, triple: &str) -> Result<Vec<Crate>> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let text = run_text(tools.command(cargo).current_dir(root).args([
        "metadata",
        "--format-version",
        "1",
        "--locked",
        "--filter-platform",
        triple,
    ]))
    .context("cargo metadata")?;
    let meta: serde_json::Value = serde_json::from_str(&text).context("parsing cargo metadata")?;
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .context("no workspace_members")?
        .iter()
        .filter_map(|v| v.as_str())
        .collect();
    let mut packages = BTreeMap::new();
    for p in meta["packages"].as_array().context("no packages")? {
        packages.insert(p["id"].as_str().unwrap_or_default().to_string(), p);
    }
    let mut deps: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for node in meta["resolve"]["nodes"].as_array().context("no resolve graph")? {
        let id = node["id"].as_str().unwrap_or_default();
        let linked = node["deps"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|d| d["dep_kinds"].as_array().into_iter().flatten().any(|k| k["kind"].is_null()))
            .filter_map(|d| d["pkg"].as_str());
        deps.insert(id, linked.collect());
    }
    let start = packages
        .iter()
        .find(|(id, p)| p["name"] == package && members.contains(id.as_str()))
        .map(|(id, _)| id.clone())
        .with_context(|| format!("cargo metadata knows no workspace package {package}"))?;
    let mut seen = BTreeSet::new();
    let mut todo = vec![start];
    while let Some(id) = todo.pop() {
        if !seen.insert(id.clone()) {
            continue;
        }
        for d in deps.get(id.as_str()).into_iter().flatten() {
            todo.push(d.to_string());
        }
    }
    let mut out = Vec::new();
    for id in seen {
        let p = packages.get(&id).with_context(|| format!("package {id} missing from cargo metadata"))?;
        let manifest = PathBuf::from(p["manifest_path"].as_str().unwrap_or_default());
        out.push(Crate {
            name: p["name"].as_str().unwrap_or_default().to_string(),
            version: p["version"].as_str().unwrap_or_default().to_string(),
            license: p["license"].as_str().unwrap_or("(none declared)").to_string(),
            dir: manifest.parent().map(Path::to_path_buf).unwrap_or_default(),
            workspace_member: members.contains(id.as_str()),
        });
    }
    Ok(out)
}
