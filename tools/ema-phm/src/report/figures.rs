//! The study's and the standard runs' figures built from results: C against a fault level,
//! line amplitudes against a fault level, and a spectrum EMA against monitor with the seven
//! lines marked.

use std::path::Path;

use anyhow::Result;

use crate::analysis::{fundamental_guess, steady_spectrum};
use crate::faults::FaultKind;
use crate::format::f3;
use crate::plots::Figure;
use crate::precursors::Quantity;
use crate::results::StudyResults;
use crate::scenario::{Scenario, StdCommand};
use crate::signals::{short_label, COMMON_OUTPUTS};
use crate::spectrum::{LineId, LINE_NAMES};
use crate::trace::Trace;

pub fn figure_trend(r: &StudyResults, f: FaultKind, c: StdCommand, path: &Path) -> Result<()> {
    let mut fig = Figure::new(&format!("C vs {} ({})", f.key(), c.label()), f.label(), "correlation coefficient C");
    for (k, s) in COMMON_OUTPUTS.iter().enumerate() {
        if let Some(t) = r.trend(f, c, Quantity::C(s)) {
            fig = fig.line_points(short_label(s), &t.levels, &t.values, k);
        }
    }
    fig.render_svg(path)
}

pub fn figure_lines(r: &StudyResults, f: FaultKind, path: &Path) -> Result<()> {
    let mut fig =
        Figure::new(&format!("motor velocity lines vs {} (ramp)", f.key()), f.label(), "line amplitude [rad/s]");
    fig.log_y = true;
    for (k, l) in LineId::ALL.into_iter().enumerate() {
        if let Some(t) = r.trend(f, StdCommand::Ramp, Quantity::motor(l)) {
            fig = fig.line_points(l.name(), &t.levels, &t.values, k);
        }
    }
    fig.render_svg(path)
}

/// Spectrum of `signal` over the steady part, EMA against monitor, with the seven lines marked;
/// false if the run has no steady part or no fundamental to mark.
pub fn spectrum_figure(
    sc: &Scenario,
    ema: &Trace,
    mon: &Trace,
    signal: &str,
    label: &str,
    path: &Path,
) -> Result<bool> {
    let Some(spec) = steady_spectrum(sc, ema, signal) else { return Ok(false) };
    let (guess, _) = fundamental_guess(sc, ema, Default::default());
    let Some(lines) = spec.lines(guess) else { return Ok(false) };
    let f = lines.fundamental.freq;
    let mut fig = Figure::new(
        &format!("{} spectrum - {label} (resolution {} Hz)", short_label(signal), f3(spec.resolution)),
        "frequency [Hz]",
        "amplitude",
    );
    fig = fig.line("EMA", &spec.freq, &spec.amp, 1);
    if let Some(ms) = steady_spectrum(sc, mon, signal) {
        fig = fig.line("monitor", &ms.freq, &ms.amp, 0);
    }
    fig.log_y = true;
    fig.x_range = Some((0.0, 3.4 * f));
    for (n, ratio) in LINE_NAMES {
        if f * ratio >= 2.0 * spec.resolution {
            fig.vlines.push((f * ratio, n.to_string()));
        }
    }
    fig.render_svg(path)?;
    Ok(true)
}
