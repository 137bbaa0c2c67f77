//! `ema-phm maps`: the default fault maps (friction x coil short) written as
//! `<out>/maps.json`, reusable by `identify --maps`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use ema_phm::campaign::{default_campaign, map_scenarios};
use ema_phm::config::StudyConfig;
use ema_phm::fault_map::FaultMap;
use ema_phm::sweep::monitor_traces;
use serde_json::json;

use super::{print_json, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct MapsArgs {
    #[command(flatten)]
    fmus: Fmus,
    /// folder for maps.json (a folder, as for every other subcommand)
    #[arg(long, default_value = "report/maps")]
    out: PathBuf,
    #[arg(long, default_value_t = 8)]
    friction_levels: usize,
    #[arg(long, default_value_t = 6)]
    coil_levels: usize,
    #[command(flatten)]
    format: FormatArg,
}

/// `--out` used to be the file itself: refuse a .json path rather than make a folder of it.
fn maps_file(out: &Path) -> Result<PathBuf> {
    if out.extension().is_some_and(|e| e == "json") {
        bail!(
            "--out is the folder that receives maps.json, not the file: give `--out {}`",
            out.parent().map(|p| p.display().to_string()).filter(|s| !s.is_empty()).unwrap_or_else(|| ".".into())
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    Ok(out.join("maps.json"))
}

pub fn run(a: MapsArgs) -> Result<()> {
    let file = maps_file(&a.out)?;
    let pair = a.fmus.open()?;
    let cfg = StudyConfig { map_g1_levels: a.friction_levels, map_g2_levels: a.coil_levels, ..Default::default() };
    let monitors = monitor_traces(&pair, &map_scenarios())?;
    let c = default_campaign(&pair, &monitors, &cfg)?;
    let maps: Vec<&FaultMap> = c.default_maps.iter().map(|m| &m.map).collect();
    std::fs::write(&file, serde_json::to_string_pretty(&maps)?)
        .with_context(|| format!("cannot write {}", file.display()))?;
    match a.format.format {
        Format::Text => {
            for m in &c.default_maps {
                println!(
                    "{:<40} usable {:<5} non-intersecting {:<5} spread {:.3e} {}",
                    m.param.label(),
                    m.quality.usable,
                    m.quality.non_intersecting,
                    m.quality.spread,
                    m.quality.reason
                );
            }
            println!("wrote {}", file.display());
            Ok(())
        }
        Format::Json => {
            let q: Vec<_> =
                c.default_maps.iter().map(|m| json!({"parameter": m.param.label(), "quality": m.quality})).collect();
            print_json(&json!({ "out": a.out, "file": file, "maps": q }))
        }
    }
}
