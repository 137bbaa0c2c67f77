//! `ema-phm identify`: the faults of a measured case. For an FMU run, friction, coil short
//! (its level in the shorted phase, and the phase) and eccentricity with the three-fault maps
//! (`multi_fault`); always, the paper's two-fault identification (friction, coil short) with
//! the three friction x coil short maps, under its own key `paper_two_fault` and in the
//! top-level `region_empty`, `measured`, `dispersion` and `stages` as before.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use ema_phm::case::{identify_case, Case, Source, ThreeFaultCase};
use ema_phm::identify::Interval;
use ema_phm::multi_fault::{FaultEstimateExt, MapsSource};
use phm::estimate::FaultEstimate;
use serde_json::{json, Map, Value};

use super::{print_json, FaultArgs, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct IdentifyArgs {
    #[command(flatten)]
    fmus: Fmus,
    #[command(flatten)]
    faults: FaultArgs,
    /// fault maps from `ema-phm maps` (its folder or maps.json; default: build them now)
    #[arg(long)]
    maps: Option<PathBuf>,
    /// the three-fault maps' cache file: read if it holds the maps of these FMUs, else built
    /// (about 2400 runs) and written there (default: built now, not kept)
    #[arg(long)]
    three_fault_maps: Option<PathBuf>,
    /// recorded EMA signals under the sine (CSV: time, control.current_reference[, command.position])
    #[arg(long, requires_all = ["measured_ol_step", "measured_ramp"])]
    measured_sine: Option<PathBuf>,
    /// recorded EMA signals under the open-loop step (CSV: time, user.position[, command.position])
    #[arg(long, requires_all = ["measured_sine", "measured_ramp"])]
    measured_ol_step: Option<PathBuf>,
    /// recorded EMA signals under the high-slope ramp (CSV: time, user.velocity[, command.position])
    #[arg(long, requires_all = ["measured_sine", "measured_ol_step"])]
    measured_ramp: Option<PathBuf>,
    /// the same as `--format json` (kept for scripts)
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    format: FormatArg,
}

fn source(a: &IdentifyArgs) -> Result<Source> {
    match (&a.measured_sine, &a.measured_ol_step, &a.measured_ramp) {
        (Some(s), Some(o), Some(r)) => {
            if !a.faults.list().is_empty() {
                bail!("give either fault levels (an EMA FMU run) or --measured-* CSV files, not both");
            }
            Ok(Source::Csv { sine: s.clone(), ol_step: o.clone(), ramp: r.clone() })
        }
        _ => Ok(Source::Faults(a.faults.list())),
    }
}

fn interval_json(i: &Interval) -> Value {
    json!({"low": i.low, "high": i.high, "estimate": i.estimate})
}

fn pairs_json(v: &[(String, f64)]) -> Map<String, Value> {
    v.iter().map(|(k, x)| (k.clone(), json!(x))).collect()
}

fn estimate_json(e: &FaultEstimate) -> Value {
    json!({"low": e.low, "high": e.high, "estimate": e.estimate})
}

fn three_fault_json(t: &ThreeFaultCase) -> Value {
    let r = &t.result;
    json!({
        "friction_factor": estimate_json(&r.friction),
        "coil_short": estimate_json(&r.coil_short),
        "coil_phase": r.coil_phase,
        "eccentricity": estimate_json(&r.eccentricity),
        "consistency": r.best.consistency,
        "consistent": r.best.consistent,
        "chi2_by_phase": pairs_json(&r.chi2_by_phase),
        "sensor_noise": {"position": t.noise.position, "speed": t.noise.speed, "seed": t.seed},
        "maps": if t.maps == MapsSource::Read { "read from the cache file" } else { "built now" },
    })
}

fn case_json(c: &Case) -> Value {
    let id = &c.identification;
    let paper = json!({
        "friction_factor": interval_json(&id.g1),
        "coil_short": interval_json(&id.g2),
        "region_empty": id.empty,
    });
    // the top-level friction_factor and coil_short: the three-fault result when there is one
    let (friction, coil, method) = match &c.three_fault {
        Some(t) => (estimate_json(&t.result.friction), estimate_json(&t.result.coil_short), "three-fault"),
        None => (interval_json(&id.g1), interval_json(&id.g2), "paper two-fault"),
    };
    let t = c.three_fault.as_ref();
    json!({
        "method": method,
        "friction_factor": friction,
        "coil_short": coil,
        "coil_phase": t.map(|t| t.result.coil_phase.clone()),
        "eccentricity": t.map(|t| estimate_json(&t.result.eccentricity)),
        "consistency": t.map(|t| t.result.best.consistency),
        "three_fault": t.map(three_fault_json),
        "three_fault_unavailable": c.three_fault_unavailable,
        "paper_two_fault": paper,
        "region_empty": id.empty,
        "measured": pairs_json(&c.measured),
        "dispersion": id.stages.iter().map(|s| (s.parameter.clone(), json!(s.dispersion))).collect::<Map<_, _>>(),
        "stages": id.stages,
        "truth": pairs_json(&c.truth),
    })
}

fn print_text(c: &Case) {
    let id = &c.identification;
    for (k, v) in &c.measured {
        println!("measured {k} = {v:.6}");
    }
    let iv = |b: Option<(f64, f64)>| b.map(|(a, b)| format!("[{a:.4}, {b:.4}]")).unwrap_or_else(|| "empty".into());
    for s in &id.stages {
        println!(
            "after {:<30} (P {:.6} +- {:.2e}): friction {:<18} coil {:<18} {:.1} % of the plane left",
            s.parameter,
            s.measured,
            s.dispersion,
            iv(s.g1),
            iv(s.g2),
            100.0 * s.area_fraction
        );
    }
    let show = |n: &str, i: &Interval| match (i.low, i.high) {
        (Some(a), Some(b)) => println!("{n:<16} [{a:.4}, {b:.4}]  estimate {:.4}", i.estimate),
        _ => println!("{n:<16} region empty  estimate {:.4}", i.estimate),
    };
    println!("paper's two-fault identification:");
    show("friction_factor", &id.g1);
    show("coil_short", &id.g2);
    match &c.three_fault {
        Some(t) => {
            let r = &t.result;
            println!("three-fault identification (sensor noise as the maps', seed {}):", t.seed);
            println!("{:<16} {}", "friction_factor", r.friction.show());
            println!("{:<16} {} in phase {}", "coil_short", r.coil_short.show(), r.coil_phase);
            println!("{:<16} {}", "eccentricity", r.eccentricity.show());
            println!("consistency P(chi2 >= {:.2}) = {:.3}", r.best.chi2, r.best.consistency);
        }
        None => println!("no three-fault identification: {}", c.three_fault_unavailable.as_deref().unwrap_or("-")),
    }
    if !c.truth.is_empty() {
        println!("truth: {}", c.truth.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "));
    }
}

pub fn run(a: IdentifyArgs) -> Result<()> {
    let pair = a.fmus.open()?;
    let case = identify_case(&pair, &source(&a)?, a.maps.as_deref(), a.three_fault_maps.as_deref())?;
    if a.json || a.format.format == Format::Json {
        print_json(&case_json(&case))
    } else {
        print_text(&case);
        Ok(())
    }
}
