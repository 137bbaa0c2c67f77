//! What `ema-phm track` writes: `track.csv` (one row per flight), `track.json` (the whole
//! result) and three SVG figures drawn with the house `plots::Figure`: the precursor history
//! (identified friction against the truth), the RUL estimate with its band for one history,
//! and every prediction against the true RUL.

use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use super::{TrackHistory, TrackResult};
use crate::plots::Figure;

/// One row of `track.csv`.
#[derive(Serialize)]
struct Row<'a> {
    history: usize,
    law: &'a str,
    flight: usize,
    truth: f64,
    estimate: f64,
    low: f64,
    high: f64,
    rul: Option<f64>,
    rul_low: Option<f64>,
    rul_high: Option<f64>,
    true_rul: f64,
    coil_short: f64,
    coil_phase: &'a str,
    eccentricity: f64,
}

/// Write `track.csv`, `track.json` and the figures into `out` (created if needed).
pub fn write_track(r: &TrackResult, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let csv = out.join("track.csv");
    let mut w = csv::Writer::from_path(&csv).with_context(|| format!("cannot write {}", csv.display()))?;
    for h in &r.histories {
        for f in &h.flights {
            w.serialize(Row {
                history: h.index,
                law: h.law.kind().name(),
                flight: f.flight,
                truth: f.truth,
                estimate: f.friction.estimate,
                low: f.friction.low,
                high: f.friction.high,
                rul: f.rul.map(|x| x.rul),
                rul_low: f.rul.map(|x| x.low),
                rul_high: f.rul.map(|x| x.high),
                true_rul: f.true_rul,
                coil_short: f.coil_short,
                coil_phase: &f.coil_phase,
                eccentricity: f.eccentricity,
            })?;
        }
    }
    w.flush()?;
    let json = out.join("track.json");
    std::fs::write(&json, serde_json::to_string_pretty(r)?)
        .with_context(|| format!("cannot write {}", json.display()))?;
    precursor_figure(r).render_svg(&out.join("precursor.svg"))?;
    if let Some(h) = r.histories.first() {
        rul_figure(h).render_svg(&out.join("rul.svg"))?;
    }
    truth_figure(r).render_svg(&out.join("rul_vs_truth.svg"))?;
    Ok(())
}

fn flights(h: &TrackHistory) -> Vec<f64> {
    h.flights.iter().map(|f| f.flight as f64).collect()
}

/// Histories drawn in the precursor figure (more would crowd it; the CSV has them all).
const DRAWN: usize = 6;

/// The identified friction (points) on the true path (line) of the first histories, the
/// first one's interval as two thin lines, the threshold.
fn precursor_figure(r: &TrackResult) -> Figure {
    let n = r.histories.len();
    let title = if n > DRAWN {
        format!("Friction factor identified after each flight (histories 0-{} of {n})", DRAWN - 1)
    } else {
        "Friction factor identified after each flight".to_string()
    };
    let mut fig = Figure::new(&title, "flight", "friction factor [-]");
    let last = r.histories.iter().map(|h| h.flights.len()).max().unwrap_or(1).max(1) as f64;
    fig = fig.line(&format!("threshold {}", r.config.threshold), &[0.0, last], &[r.config.threshold; 2], 1);
    for (i, h) in r.histories.iter().take(DRAWN).enumerate() {
        let x = flights(h);
        let truth: Vec<f64> = h.flights.iter().map(|f| f.truth).collect();
        let est: Vec<f64> = h.flights.iter().map(|f| f.friction.estimate).collect();
        let color = if i == 0 { 0 } else { 1 + i };
        let law = h.law.kind().name();
        fig = fig.line(&format!("{i} ({law}) truth"), &x, &truth, color).scatter(
            &format!("{i} identified"),
            &x,
            &est,
            color,
        );
        if i == 0 {
            let low: Vec<f64> = h.flights.iter().map(|f| f.friction.low).collect();
            let high: Vec<f64> = h.flights.iter().map(|f| f.friction.high).collect();
            fig = fig.line("history 0: interval low", &x, &low, 7).line("history 0: interval high", &x, &high, 7);
        }
    }
    fig
}

/// The first history's predicted RUL after each flight, its band and the true RUL.
fn rul_figure(h: &TrackHistory) -> Figure {
    let title =
        format!("RUL of history {} ({}), end of life {:.1} flights", h.index, h.law.kind().name(), h.end_of_life);
    let with: Vec<_> = h.flights.iter().filter_map(|f| f.rul.map(|r| (f.flight as f64, r))).collect();
    let x: Vec<f64> = with.iter().map(|p| p.0).collect();
    let pick = |g: fn(&phm::rul::RulEstimate) -> f64| with.iter().map(|p| g(&p.1)).collect::<Vec<f64>>();
    let mut fig = Figure::new(&title, "flight", "remaining useful life [flights]")
        .line("true RUL", &flights(h), &h.flights.iter().map(|f| f.true_rul).collect::<Vec<_>>(), 1)
        .line_points("predicted", &x, &pick(|r| r.rul), 0)
        .line("band low", &x, &pick(|r| r.low), 2)
        .line("band high", &x, &pick(|r| r.high), 2);
    if let Some(a) = h.at_life {
        fig.vlines.push((a.flight as f64, "half of life".into()));
    }
    fig
}

/// Every prediction against the true RUL, the figures' flights marked, the diagonal.
fn truth_figure(r: &TrackResult) -> Figure {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    let (mut xa, mut ya) = (Vec::new(), Vec::new());
    for h in &r.histories {
        for f in &h.flights {
            if let Some(p) = f.rul.filter(|p| p.rul.is_finite()) {
                x.push(f.true_rul);
                y.push(p.rul);
            }
        }
        if let Some(a) = h.at_life.filter(|a| a.rul.is_finite()) {
            xa.push(a.true_rul);
            ya.push(a.rul);
        }
    }
    let top = x.iter().chain(&y).copied().fold(1.0, f64::max);
    Figure::new("Predicted against true RUL", "true RUL [flights]", "predicted RUL [flights]")
        .line("exact", &[0.0, top], &[0.0, top], 1)
        .scatter("after each flight", &x, &y, 0)
        .scatter("at half of life", &xa, &ya, 2)
}
