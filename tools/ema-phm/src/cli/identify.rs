//! `ema-phm identify`: friction and coil short of a measured case from the three fault maps.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use ema_phm::case::{identify_case, Case, Source};
use ema_phm::identify::Interval;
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

fn case_json(c: &Case) -> Value {
    let id = &c.identification;
    json!({
        "friction_factor": interval_json(&id.g1),
        "coil_short": interval_json(&id.g2),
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
    show("friction_factor", &id.g1);
    show("coil_short", &id.g2);
    if !c.truth.is_empty() {
        println!("truth: {}", c.truth.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "));
    }
}

pub fn run(a: IdentifyArgs) -> Result<()> {
    let pair = a.fmus.open()?;
    let case = identify_case(&pair, &source(&a)?, a.maps.as_deref())?;
    if a.json || a.format.format == Format::Json {
        print_json(&case_json(&case))
    } else {
        print_text(&case);
        Ok(())
    }
}
