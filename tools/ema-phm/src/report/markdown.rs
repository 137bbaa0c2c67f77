//! report.md of the study, section by section (each a function writing into the Markdown
//! text and rendering its figures into `figures/`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::figures::spectrum_figure;
use crate::format::f3;
use crate::plots::Figure;
use crate::results::StudyResults;
use crate::scenario::Scenario;
use crate::signals::{short_label, CURRENT_REFERENCE, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION};

/// A section writer: the Markdown text, the results, the figures folder, the map scenarios.
type Section = fn(&mut String, &StudyResults, &Path, &[Scenario]) -> Result<()>;

/// The sections in report order.
const SECTIONS: [Section; 12] = [
    header_and_method,
    super::findings::findings_table,
    super::findings::changes_table,
    super::noise::windows_and_lines,
    time_responses,
    spectra,
    super::single_fault::single_fault,
    super::noise::noise_section,
    super::maps::fault_maps,
    super::maps::fig18_identification,
    super::three_fault::three_fault_identification,
    super::maps::candidates_and_pairs,
];

/// The whole report.md text (figures written to `figs` on the way).
pub fn study_markdown(r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<String> {
    let mut md = String::new();
    for s in SECTIONS {
        s(&mut md, r, figs, scen)?;
    }
    Ok(md)
}

/// Escape the pipes of a table cell.
pub(super) fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// Title, run summary and the method.
fn header_and_method(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    writeln!(md, "# EMA prognostics study: reproduction of sections 5 and 6\n")?;
    writeln!(
        md,
        "EMA FMU `{}`, monitor FMU `{}`. Every number below was computed \
        by `ema-phm study` through FMI 2.0 Co-Simulation; the model was \
        not tuned to the paper.\n",
        r.ema_fmu, r.monitor_fmu
    )?;
    writeln!(
        md,
        "Runs: {} FMU simulations in {:.1} s (monitor {:.1} s, \
        single-fault sweeps {:.1} s, three-map campaign {:.1} s, pair \
        search {:.1} s, Fig. 18 case {:.1} s).\n",
        r.timings.runs,
        r.timings.total_s,
        r.timings.monitor_s,
        r.timings.single_fault_s,
        r.timings.campaign_s,
        r.timings.pair_search_s,
        r.timings.fig18_s
    )?;
    method(md, r, scen)
}

/// The method: commands, C, spectra, fault levels, trends, maps.
fn method(md: &mut String, r: &StudyResults, scen: &[Scenario]) -> Result<()> {
    writeln!(md, "## Method\n")?;
    writeln!(
        md,
        "- Commands (one time grid, communication step 2e-5 s, command fed through `command.position` every step): {}.",
        scen.iter()
            .map(|s| format!("{} ({} s, steady part from {} s)", s.name, s.duration, s.steady_from))
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    writeln!(
        md,
        "- C of eq. 2, C = int x_T x_M dt / int x_T^2 dt over the whole \
        run (trapezoidal rule), x_T the EMA, x_M the monitor."
    )?;
    writeln!(
        md,
        "- Spectra: mean removed, Hann window, over the steady part; \
        frequency resolution 1/T = {} Hz for the ramp. f_M is located \
        within +-8 % of 2 p n f_wM (eq. 7, p = 4, n = 3, f_wM from the \
        mean motor speed) or at the command frequency for the sine; the \
        multiples and sub-harmonics within +-3 % of their ratio to the \
        located f_M; each line's frequency and amplitude then read at its \
        peak (section \"Windows and line amplitudes\").",
        f3(1.0 / (scen[2].duration - scen[2].steady_from))
    )?;
    writeln!(
        md,
        "- Fault levels from the FMU's modelDescription: nominal = start value, range = min/max. {}.",
        r.ranges
            .iter()
            .zip(&r.nominal)
            .map(|((k, a, b), (_, n))| format!("{k}: nominal {}, range [{}, {}]", f3(*n), f3(*a), f3(*b)))
            .collect::<Vec<_>>()
            .join("; ")
    )?;
    writeln!(
        md,
        "- A trend is monotonic if every step between successive levels \
        has the same sign; a step within 3 sigma of the model's numerical \
        noise for that quantity and command (section \"Noise\") counts as \
        no change. A usable precursor is monotonic with a relative span of \
        at least 1 %; a spectral line must also reach 1 % of the nominal \
        fundamental of its spectrum (lines below that are noise-floor)."
    )?;
    writeln!(
        md,
        "- Fault maps: curves P = f(G1), one per G2 level; usable if the \
        curves do not cross, every curve is monotonic in G1 and each \
        fault moves P by at least {} over the map (the smallest change \
        of C we count as measurable). Dispersion = 5 % of the map's \
        largest variation (max - min of P over the map, our reading of \
        the paper's \"maximum variation between the curves\"). \
        Identification intersects the bands on a {}x{} grid with \
        bilinear interpolation; the interval of each fault is the \
        region's extent (widened by half a fine-grid cell); the point \
        estimate minimises the sum of squared band-normalised residuals \
        over the region.\n",
        r.config.min_map_sensitivity, r.config.identify_resolution, r.config.identify_resolution
    )?;

    Ok(())
}

/// Time responses EMA against monitor (nominal and the Fig. 18 case).
fn time_responses(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    // time responses
    writeln!(md, "## Time responses, EMA against monitor\n")?;
    for (ci, sc) in scen.iter().enumerate() {
        for (label, _, tr) in
            r.traces.iter().filter(|(l, s, _)| *s == ci && (l.starts_with("nominal") || l.starts_with("fig18")))
        {
            for sig in [USER_POSITION, MOTOR_VELOCITY, MOTOR_TORQUE, CURRENT_REFERENCE] {
                let name = format!("time_{}_{}_{}.svg", label.replace(' ', "_"), sc.name, sig.replace('.', "_"));
                let (Some(e), Some(m)) = (tr.get(sig), r.monitors[ci].get(sig)) else { continue };
                Figure::new(&format!("{} - {} ({})", short_label(sig), label, sc.name), "time [s]", sig)
                    .line("EMA", &tr.time, e, 1)
                    .line("monitor", &r.monitors[ci].time, m, 0)
                    .render_svg(&figs.join(&name))?;
                writeln!(md, "![{label} {sig}](figures/{name})")?;
            }
        }
    }
    Ok(())
}

/// Spectra of the motor velocity under the ramp, lines marked.
fn spectra(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    // spectra
    writeln!(md, "\n## Spectra (ramp, motor velocity, harmonics marked)\n")?;
    let ri = 2usize;
    for (label, _, tr) in r.traces.iter().filter(|(_, s, _)| *s == ri) {
        let name = format!("spectrum_{}.svg", label.replace(' ', "_"));
        if spectrum_figure(&scen[ri], tr, &r.monitors[ri], MOTOR_VELOCITY, label, &figs.join(&name))? {
            writeln!(md, "![{label}](figures/{name})")?;
        }
    }
    Ok(())
}
