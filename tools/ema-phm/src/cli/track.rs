//! `ema-phm track`: histories of flights with a wearing friction factor, identified after each
//! pre-flight test, with the remaining useful life predicted and scored against the truth.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use clap::{Args, ValueEnum};
use ema_phm::campaign::map_scenarios;
use ema_phm::multi_fault::{build_maps, MultiFaultConfig, MultiFaultMaps};
use ema_phm::sweep::monitor_traces;
use ema_phm::track::output::write_track;
use ema_phm::track::{run_track, TrackConfig, TrackResult, TARGET_COVERAGE, TARGET_MEDIAN_ERROR};
use phm::rul::LawKind;
use serde_json::json;

use super::{print_json, Fmus, Format, FormatArg};

/// The degradation law on the command line.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LawArg {
    /// friction grows by the same amount every flight
    Linear,
    /// friction grows by the same factor every flight
    Exponential,
    /// friction grows by a drift plus a seeded normal step every flight
    RandomWalk,
    /// the three in turn, history by history
    Mixed,
}

#[derive(Args)]
pub struct TrackArgs {
    #[command(flatten)]
    fmus: Fmus,
    /// folder for track.csv, track.json, the SVG figures (and maps.json when built)
    #[arg(long, default_value = "report/track")]
    out: PathBuf,
    /// degradation law of the friction factor
    #[arg(long, value_enum, default_value_t = LawArg::Mixed)]
    law: LawArg,
    /// number of histories (20 gives the validation figures)
    #[arg(long, default_value_t = 1)]
    histories: usize,
    /// nominal life in flights (each history's drawn within +-25 % of it)
    #[arg(long, default_value_t = 20.0)]
    life: f64,
    /// friction factor at flight 0
    #[arg(long, default_value_t = 1.0)]
    start: f64,
    /// friction factor at which the actuator has failed
    #[arg(long, default_value_t = 6.0)]
    threshold: f64,
    /// fly at most this many flights per history (default: to the end of life)
    #[arg(long)]
    flights: Option<usize>,
    /// seed of the histories (lives, random walks)
    #[arg(long, default_value_t = 2026)]
    seed: u64,
    /// probability content of the RUL band
    #[arg(long, default_value_t = 0.9)]
    confidence: f64,
    /// points per fault axis of the identification's search (multi_fault's default 41; the
    /// search's cost grows with its cube)
    #[arg(long)]
    resolution: Option<usize>,
    /// three-fault maps written by an earlier track (maps.json; default: build them, ~12 s)
    #[arg(long)]
    maps: Option<PathBuf>,
    #[command(flatten)]
    format: FormatArg,
}

fn config(a: &TrackArgs) -> Result<TrackConfig> {
    let law = match a.law {
        LawArg::Linear => Some(LawKind::Linear),
        LawArg::Exponential => Some(LawKind::Exponential),
        LawArg::RandomWalk => Some(LawKind::RandomWalk),
        LawArg::Mixed => None,
    };
    let mut cfg = TrackConfig {
        law,
        histories: a.histories,
        life: a.life,
        start: a.start,
        threshold: a.threshold,
        flights: a.flights,
        seed: a.seed,
        ..TrackConfig::default()
    };
    if !(a.confidence > 0.0 && a.confidence < 1.0) {
        return Err(anyhow!("--confidence must be in (0, 1), got {}", a.confidence));
    }
    cfg.rul.confidence = a.confidence;
    if let Some(r) = a.resolution {
        if r < 3 {
            return Err(anyhow!("--resolution must be at least 3, got {r}"));
        }
        cfg.identify.resolution = r;
    }
    cfg.check()?;
    Ok(cfg)
}

/// The maps from `--maps`, or built now and saved as `<out>/maps.json` for the next track.
fn maps(a: &TrackArgs, pair: &ema_phm::sweep::Pair, monitors: &[ema_phm::trace::Trace]) -> Result<MultiFaultMaps> {
    if let Some(p) = &a.maps {
        let text = std::fs::read_to_string(p).with_context(|| format!("cannot read the maps {}", p.display()))?;
        return serde_json::from_str(&text)
            .with_context(|| format!("{} is not a maps.json written by `ema-phm track`", p.display()));
    }
    let m = build_maps(pair, monitors, &MultiFaultConfig::default())?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let file = a.out.join("maps.json");
    std::fs::write(&file, serde_json::to_string(&m)?).with_context(|| format!("cannot write {}", file.display()))?;
    Ok(m)
}

fn show(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        format!("{v}")
    }
}

fn print_text(r: &TrackResult, maps_s: f64) {
    for h in &r.histories {
        let at = h.at_life.map_or("not flown to half of life".to_string(), |a| {
            format!(
                "at flight {}: RUL {} [{}, {}], true {:.2}, error {:.1} %{}",
                a.flight,
                show(a.rul),
                show(a.low),
                show(a.high),
                a.true_rul,
                100.0 * a.error,
                if a.inside { "" } else { ", truth outside the band" }
            )
        });
        println!("history {:>2} {:<12} end of life {:>5.2} flights; {at}", h.index, h.law.kind().name(), h.end_of_life);
    }
    for f in &r.figures {
        println!(
            "{:<12} {:>2} histories: median RUL error {:.1} % of the true RUL, truth in the {:.0} % band in {:.0} %, \
             median band {:.0} % of the true RUL",
            f.group,
            f.histories,
            100.0 * f.median_error,
            100.0 * r.config.rul.confidence,
            100.0 * f.coverage,
            100.0 * f.median_band
        );
    }
    println!(
        "targets (median error <= {:.0} %, coverage >= {:.0} %): {}; {} EMA runs, maps {maps_s:.1} s, flights {:.1} s",
        100.0 * TARGET_MEDIAN_ERROR,
        100.0 * TARGET_COVERAGE,
        if r.targets_met { "met" } else { "NOT met" },
        r.runs,
        r.seconds
    );
}

/// Run the subcommand.
pub fn run(a: TrackArgs) -> Result<()> {
    let cfg = config(&a)?;
    let pair = a.fmus.open()?;
    let t0 = Instant::now();
    let monitors = monitor_traces(&pair, &map_scenarios())?;
    let maps = maps(&a, &pair, &monitors)?;
    let maps_s = t0.elapsed().as_secs_f64();
    let r = run_track(&pair, &monitors, &maps, &cfg)?;
    write_track(&r, &a.out)?;
    match a.format.format {
        Format::Text => {
            print_text(&r, maps_s);
            println!("wrote {}", a.out.display());
            Ok(())
        }
        Format::Json => print_json(&json!({
            "out": a.out, "figures": r.figures, "targets_met": r.targets_met, "runs": r.runs,
            "maps_s": maps_s, "flights_s": r.seconds,
            "at_life": r.histories.iter().map(|h| json!({
                "history": h.index, "law": h.law.kind().name(), "end_of_life": h.end_of_life, "at_life": h.at_life,
            })).collect::<Vec<_>>(),
        })),
    }
}
