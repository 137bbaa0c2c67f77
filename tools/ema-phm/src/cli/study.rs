//! `ema-phm study`: sections 5 and 6 of the paper, written to a report folder.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use ema_phm::config::StudyConfig;
use ema_phm::findings::findings_text;
use ema_phm::report::write_study;
use ema_phm::study::run_study;
use serde_json::json;

use super::{print_json, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct StudyArgs {
    #[command(flatten)]
    fmus: Fmus,
    /// report folder
    #[arg(long, default_value = "report/study")]
    out: PathBuf,
    /// reduced sweeps (for a quick look)
    #[arg(long)]
    quick: bool,
    /// levels per fault in the single-fault sweeps
    #[arg(long)]
    single_levels: Option<usize>,
    /// friction levels of the fault-map campaign
    #[arg(long)]
    friction_levels: Option<usize>,
    /// coil-short levels of the fault-map campaign
    #[arg(long)]
    coil_levels: Option<usize>,
    /// seed that draws the three-fault validation's random cases (default 2026)
    #[arg(long)]
    validation_seed: Option<u64>,
    #[command(flatten)]
    format: FormatArg,
}

/// The study settings with the levels given on the command line (at least 2 each).
fn config(a: &StudyArgs) -> Result<StudyConfig> {
    let mut cfg = if a.quick { StudyConfig::quick() } else { StudyConfig::default() };
    for (v, slot) in [
        (a.single_levels, &mut cfg.single_levels),
        (a.friction_levels, &mut cfg.map_g1_levels),
        (a.coil_levels, &mut cfg.map_g2_levels),
    ] {
        if let Some(v) = v {
            if v < 2 {
                bail!("a sweep needs at least 2 levels (got {v})");
            }
            *slot = v;
        }
    }
    if let Some(seed) = a.validation_seed {
        match cfg.three_fault.as_mut() {
            Some(t) => t.validation_seed = seed,
            None => bail!("--validation-seed needs the three-fault phase, which --quick leaves out"),
        }
    }
    Ok(cfg)
}

pub fn run(a: StudyArgs) -> Result<()> {
    let cfg = config(&a)?;
    let pair = a.fmus.open()?;
    let r = run_study(&pair, &cfg)?;
    write_study(&r, &a.out)?;
    let count = |v: &str| r.findings.iter().filter(|f| f.verdict() == v).count();
    let (agree, construction) = (count("agrees"), count("by construction"));
    let report = a.out.join("report.md");
    match a.format.format {
        Format::Text => {
            print!("{}", findings_text(&r));
            println!(
                "{agree} of {} findings agree, {construction} hold by construction, {} changed against the \
                previous study; {} runs in {:.1} s; report in {}",
                r.findings.len(),
                r.changes.len(),
                r.timings.runs,
                r.timings.total_s,
                report.display()
            );
            Ok(())
        }
        Format::Json => print_json(&json!({
            "out": a.out, "report": report, "findings": r.findings, "agree": agree,
            "by_construction": construction, "changes": r.changes,
            "runs": r.timings.runs, "total_s": r.timings.total_s,
        })),
    }
}
