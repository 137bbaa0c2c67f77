//! The report's single-fault section: trend figures and tables, ranked precursors.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::figures::{figure_lines, figure_trend};
use crate::faults::FaultKind;
use crate::format::{seq, seq_levels};
use crate::precursors::Quantity;
use crate::results::StudyResults;
use crate::scenario::{Scenario, StdCommand};
use crate::signals::USER_POSITION;

/// Single-fault trends: figures, tables, ranked precursors.
pub(super) fn single_fault(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    // single-fault trends
    writeln!(md, "\n## Single-fault study\n")?;
    for f in FaultKind::ALL {
        writeln!(md, "### {}\n", f.key())?;
        for c in StdCommand::MAP_COMMANDS {
            let name = format!("trend_{}_{}.svg", f.key(), c.name());
            figure_trend(r, f, c, &figs.join(&name))?;
            writeln!(md, "![C vs {} {}](figures/{name})", f.key(), c.name())?;
        }
        let name = format!("lines_{}_ramp.svg", f.key());
        figure_lines(r, f, &figs.join(&name))?;
        writeln!(md, "![lines vs {}](figures/{name})\n", f.key())?;
        writeln!(
            md,
            "| command | quantity | values over levels {} | trend | rel. span |\n|---|---|---|---|---|",
            r.trend(f, StdCommand::Sine, Quantity::C(USER_POSITION)).map(seq_levels).unwrap_or_default()
        )?;
        for t in r.trends.iter().filter(|t| t.fault == f) {
            writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} % |",
                t.command.name(),
                t.quantity,
                seq(t),
                t.trend.label(),
                100.0 * t.relative_span
            )?;
        }
        writeln!(
            md,
            "\nUsable precursors of {} (monotonic, span >= 1 %, spectral \
            lines above 1 % of the nominal fundamental), best first: {}\n",
            f.key(),
            r.rankings
                .get(f.key())
                .map(|v| if v.is_empty() {
                    "none".to_string()
                } else {
                    v.iter()
                        .take(8)
                        .map(|t| {
                            format!(
                                "{} / {} ({:.1} %, {})",
                                t.quantity,
                                t.command.name(),
                                100.0 * t.relative_span,
                                t.trend.label()
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("; ")
                })
                .unwrap_or_default()
        )?;
    }
    Ok(())
}
