//! Benchmark (not a timed test): wall time of the default three-map campaign (8 friction x 6
//! coil-short levels x 3 commands) and of the whole study (its three-fault phase apart), on
//! the FMUs in dist/ (or EMA_DIST).

use std::path::PathBuf;
use std::time::Instant;

use ema_phm::campaign::{default_campaign, map_scenarios};
use ema_phm::config::StudyConfig;
use ema_phm::study::run_study;
use ema_phm::sweep::{monitor_traces, Pair};

fn main() {
    ema_phm::fmu_log::install();
    let d = std::env::var_os("EMA_DIST")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../dist"));
    let pair = match Pair::open(&d.join("ema.fmu"), &d.join("ema_monitor.fmu")) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("campaign bench: {e:#}");
            std::process::exit(1);
        }
    };
    let cfg = StudyConfig::default();
    let t = Instant::now();
    let monitors = monitor_traces(&pair, &map_scenarios()).expect("monitor runs");
    let c = default_campaign(&pair, &monitors, &cfg).expect("campaign");
    println!(
        "default three-map campaign ({} x {} levels x 3 commands = {} EMA runs + 3 monitor runs, {} threads): {:.2} s",
        c.g1_levels.len(),
        c.g2_levels.len(),
        c.runs.len(),
        rayon::current_num_threads(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let r = run_study(&pair, &cfg).expect("study");
    let whole = t.elapsed().as_secs_f64();
    println!(
        "whole study ({} runs): {whole:.2} s; three-fault identification {:.2} s, the paper's phases {:.2} s",
        r.timings.runs,
        r.timings.three_fault_s,
        whole - r.timings.three_fault_s
    );
}
