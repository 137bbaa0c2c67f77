//! `ema-phm bench`: wall time of the default three-map campaign and of the whole study, the
//! study's phases apart (the three-fault identification is new work beyond the paper: the
//! paper's phases alone are what compares with earlier figures).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use ema_phm::campaign::{default_campaign, map_scenarios};
use ema_phm::config::StudyConfig;
use ema_phm::report::write_study;
use ema_phm::study::run_study;
use ema_phm::sweep::monitor_traces;
use serde_json::json;

use super::{print_json, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    fmus: Fmus,
    /// also write the study report in this folder
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let pair = a.fmus.open()?;
    let cfg = StudyConfig::default();
    let threads = rayon::current_num_threads();
    let t = Instant::now();
    let monitors = monitor_traces(&pair, &map_scenarios())?;
    let c = default_campaign(&pair, &monitors, &cfg)?;
    let campaign_s = t.elapsed().as_secs_f64();
    if a.format.format == Format::Text {
        println!(
            "default three-map campaign: {} x {} fault levels x 3 commands = \
                {} EMA runs + 3 monitor runs: {campaign_s:.2} s wall ({threads} \
                threads)",
            c.g1_levels.len(),
            c.g2_levels.len(),
            c.runs.len()
        );
    }
    let t = Instant::now();
    let r = run_study(&pair, &cfg)?;
    if let Some(out) = &a.out {
        write_study(&r, out)?;
    }
    let study_s = t.elapsed().as_secs_f64();
    let three_fault_s = r.timings.three_fault_s;
    match a.format.format {
        Format::Text => {
            println!(
                "whole study: {} runs: {study_s:.2} s wall; of it the three-fault identification {three_fault_s:.2} s, \
                 the paper's phases {:.2} s",
                r.timings.runs,
                study_s - three_fault_s
            );
            Ok(())
        }
        Format::Json => print_json(&json!({
            "campaign": {
                "friction_levels": c.g1_levels.len(),
                "coil_levels": c.g2_levels.len(),
                "ema_runs": c.runs.len(),
                "monitor_runs": 3,
                "wall_s": campaign_s,
            },
            "study": {
                "runs": r.timings.runs,
                "wall_s": study_s,
                "three_fault_s": three_fault_s,
                "paper_phases_s": study_s - three_fault_s,
            },
            "threads": threads,
        })),
    }
}
