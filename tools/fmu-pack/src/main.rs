//! `fmu-pack`: builds the FMU libraries for the chosen platforms and writes
//! `DIR/ema.fmu`, `DIR/ema_monitor.fmu`, `DIR/ema_health.fmu` (with its maps in
//! `resources/`) and `DIR/platforms.json`; `fmu-pack inspect` prints
//! what a host sees in each binary of an archive.

use std::io::Read;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use fmu_pack::{fmi3, inspect, platform, Options, Platform};

#[derive(Parser)]
#[command(name = "fmu-pack", version, about = "Builds the EMA FMUs for every platform and writes the .fmu archives")]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
    /// Output directory of the archives.
    #[arg(long, default_value = "dist")]
    out: PathBuf,
    /// Comma-separated platform folders (linux64, win64, darwin64, aarch64-linux), `all`, or
    /// `native` (this machine's only). A platform whose toolchain is missing is left out with
    /// a warning and recorded, with the reason, in platforms.json.
    #[arg(long, default_value = "all")]
    platforms: String,
    /// Package libraries built earlier instead of building them.
    #[arg(long)]
    no_build: bool,
    /// First rewrite modelDescription/generated/ from the variable tables.
    #[arg(long)]
    update_generated: bool,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print, as JSON, what each binary of the archives exports, imports and requires, and
    /// any problem a host of its platform could trip over; exits 1 if there is one.
    Inspect {
        /// .fmu archives.
        #[arg(required = true)]
        fmus: Vec<PathBuf>,
    },
}

fn inspect_archives(fmus: &[PathBuf]) -> Result<bool> {
    let mut all_clean = true;
    let mut out = serde_json::Map::new();
    for path in fmus {
        let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
        let mut z = zip::ZipArchive::new(file).with_context(|| format!("{} is not a zip archive", path.display()))?;
        let mut description = String::new();
        z.by_name("modelDescription.xml")
            .with_context(|| format!("{} has no modelDescription.xml", path.display()))?
            .read_to_string(&mut description)?;
        let fmi3_archive = description.contains("fmiVersion=\"3.0\"");
        let mut binaries = serde_json::Map::new();
        for i in 0..z.len() {
            let mut entry = z.by_index(i)?;
            let name = entry.name().to_string();
            let Some(rest) = name.strip_prefix("binaries/") else { continue };
            let Some((folder, file)) = rest.split_once('/') else { continue };
            if file.is_empty() {
                continue;
            }
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes)?;
            let report = inspect::inspect(&bytes).with_context(|| format!("{}: {name}", path.display()))?;
            // The archive's FMI version decides the folder names and the functions exported.
            let platform = if fmi3_archive { fmi3::platform_of_folder(folder) } else { Platform::from_folder(folder) };
            let problems = match platform {
                Some(p) if fmi3_archive => inspect::problems_with(p, &report, fmi3::exports_problem),
                Some(p) => inspect::problems(p, &report),
                None => vec![format!(
                    "binaries/{folder} is not an FMI {} platform folder this project knows",
                    if fmi3_archive { 3 } else { 2 }
                )],
            };
            all_clean &= problems.is_empty();
            let mut v = serde_json::to_value(&report)?;
            v["problems"] = serde_json::to_value(&problems)?;
            binaries.insert(name, v);
        }
        out.insert(path.display().to_string(), serde_json::Value::Object(binaries));
    }
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(all_clean)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Cmd::Inspect { fmus }) => {
            inspect_archives(fmus).map(|clean| if clean { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
        None => platform::parse_list(&cli.platforms).and_then(|platforms| {
            let opts =
                Options { out: cli.out.clone(), platforms, build: !cli.no_build, regenerate: cli.update_generated };
            let packaged = fmu_pack::run(&opts)?;
            for f in packaged.files.iter().chain(&packaged.fmi3_files).chain([&packaged.system]) {
                println!("wrote {}", f.display());
            }
            for (p, s) in &packaged.platforms {
                println!("  {p}: {}", serde_json::to_string(s)?);
            }
            Ok(ExitCode::SUCCESS)
        }),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("fmu-pack: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
