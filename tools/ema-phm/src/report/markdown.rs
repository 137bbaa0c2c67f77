//! report.md of the study, section by section (each a function writing into the Markdown
//! text and rendering its figures into `figures/`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::figures::{figure_lines, figure_trend, spectrum_figure};
use crate::faults::FaultKind;
use crate::format::{f3, seq, seq_levels};
use crate::plots::Figure;
use crate::precursors::Quantity;
use crate::results::StudyResults;
use crate::scenario::{Scenario, StdCommand};
use crate::signals::{short_label, CURRENT_REFERENCE, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION};

/// A section writer: the Markdown text, the results, the figures folder, the map scenarios.
type Section = fn(&mut String, &StudyResults, &Path, &[Scenario]) -> Result<()>;

/// The sections in report order.
const SECTIONS: [Section; 9] = [
    header_and_method,
    findings_table,
    time_responses,
    spectra,
    single_fault,
    fault_maps,
    fig18_identification,
    super::three_fault::three_fault_identification,
    candidates_and_pairs,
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
fn md_escape(s: &str) -> String {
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
        located f_M.",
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
        has the same sign (steps below 2e-5 for C, below 0.5 % of the \
        largest value for spectral amplitudes, count as no change). A \
        usable precursor is monotonic with a relative span of at least \
        1 %; a spectral line must also reach 1 % of the nominal \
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

/// The findings table and the agreement count.
fn findings_table(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    // findings
    writeln!(md, "## Findings\n")?;
    writeln!(md, "| # | paper | this implementation | agrees | why |\n|---|---|---|---|---|")?;
    for f in &r.findings {
        let a = match f.agrees {
            Some(true) => "yes",
            Some(false) => "**no**",
            None => "n/a",
        };
        writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            f.id,
            md_escape(&f.paper),
            md_escape(&f.this_implementation),
            a,
            md_escape(&f.why)
        )?;
    }
    let agree = r.findings.iter().filter(|f| f.agrees == Some(true)).count();
    writeln!(md, "\n{} of {} findings agree.\n", agree, r.findings.len())?;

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

/// Single-fault trends: figures, tables, ranked precursors.
fn single_fault(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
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

/// The default fault maps with the Fig. 18 bands.
fn fault_maps(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    // fault maps
    writeln!(md, "## Fault maps: friction x coil short\n")?;
    let fig18 = r.fig18.as_ref();
    for (k, m) in r.default_maps.iter().enumerate() {
        let name = format!("map_{}.svg", k + 1);
        let mut fig = Figure::new(
            &format!("fault map {}: {}", k + 1, m.param.label()),
            FaultKind::Friction.label(),
            &m.param.label(),
        );
        for (j, lv) in m.map.g2_levels.iter().enumerate() {
            fig = fig.line_points(&format!("coil short {}", f3(*lv)), &m.map.g1_levels, &m.map.values[j], j);
        }
        if let Some(f) = fig18 {
            let st = &f.identification.stages[k];
            fig.hband = Some((st.measured - st.dispersion, st.measured + st.dispersion, "measured P +- 5 %".into()));
            if let (Some(a), Some(b)) = (f.identification.g1.low, f.identification.g1.high) {
                fig.vband = Some((a, b, "identified friction interval".into()));
            }
            fig.crosses.push((r.config.fig18_friction, st.measured, " X (Fig. 18 case)".into()));
        }
        fig.render_svg(&figs.join(&name))?;
        writeln!(md, "![map {}](figures/{name})\n", k + 1)?;
        writeln!(
            md,
            "{}: non-intersecting {}, monotonic in friction {}, spread {}, usable {}{}\n",
            m.param.label(),
            m.quality.non_intersecting,
            m.quality.monotonic_g1,
            f3(m.quality.spread),
            m.quality.usable,
            if m.quality.reason.is_empty() { String::new() } else { format!(" ({})", m.quality.reason) }
        )?;
    }
    Ok(())
}

/// The Fig. 18 identification: stages, result, region.
fn fig18_identification(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    let fig18 = r.fig18.as_ref();
    if let Some(f) = fig18 {
        let id = &f.identification;
        // identified region in the (friction, coil) plane
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (j, row) in id.mask.iter().enumerate() {
            for (i, ok) in row.chars().map(|c| c == '1').enumerate() {
                if ok && (i % 4 == 0) && (j % 4 == 0) {
                    xs.push(id.grid_g1[i]);
                    ys.push(id.grid_g2[j]);
                }
            }
        }
        let mut fig = Figure::new(
            "identified region (friction x coil short)",
            FaultKind::Friction.label(),
            FaultKind::CoilShort.label(),
        );
        fig = fig.scatter("feasible region (every 4th grid point)", &xs, &ys, 2);
        fig.x_range = Some((id.grid_g1[0], *id.grid_g1.last().unwrap()));
        fig.crosses.push((r.config.fig18_friction, r.config.fig18_coil, " truth".into()));
        fig.crosses.push((id.g1.estimate, id.g2.estimate, " estimate".into()));
        fig.render_svg(&figs.join("identified_region.svg"))?;
        writeln!(md, "## Fig. 18 case: identification\n")?;
        writeln!(
            md,
            "Truth (not seen by the identification): {}. Measured: {}.\n",
            f.truth.iter().map(|(k, v)| format!("{k} = {}", f3(*v))).collect::<Vec<_>>().join(", "),
            f.measured.iter().map(|(k, v)| format!("{k} = {:.6}", v)).collect::<Vec<_>>().join(", ")
        )?;
        writeln!(
            md,
            "| after map | P measured | dispersion | friction interval | \
            coil interval | area left |\n|---|---|---|---|---|---|"
        )?;
        for s in &id.stages {
            let iv =
                |b: Option<(f64, f64)>| b.map(|(a, b)| format!("[{}, {}]", f3(a), f3(b))).unwrap_or("empty".into());
            writeln!(
                md,
                "| {} | {:.6} | {:.2e} | {} | {} | {:.1} % |",
                s.parameter,
                s.measured,
                s.dispersion,
                iv(s.g1),
                iv(s.g2),
                100.0 * s.area_fraction
            )?;
        }
        writeln!(
            md,
            "\nResult: friction factor {:?} (estimate {}), coil short {:?} \
            (estimate {}), region empty: {}. True values inside: friction \
            {}, coil {}.\n",
            (id.g1.low, id.g1.high),
            f3(id.g1.estimate),
            (id.g2.low, id.g2.high),
            f3(id.g2.estimate),
            id.empty,
            f.friction_in_interval,
            f.coil_in_interval
        )?;
        writeln!(md, "![identified region](figures/identified_region.svg)\n")?;
    }
    Ok(())
}

/// All friction x coil short candidate maps and the pair search.
fn candidates_and_pairs(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    writeln!(
        md,
        "## All friction x coil short candidate maps\n\n| parameter | \
        non-intersecting | monotonic in G1 | spread | usable | reason \
        |\n|---|---|---|---|---|---|"
    )?;
    for m in &r.friction_coil_candidates {
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            m.param.label(),
            m.quality.non_intersecting,
            m.quality.monotonic_g1,
            f3(m.quality.spread),
            m.quality.usable,
            md_escape(&m.quality.reason)
        )?;
    }
    writeln!(
        md,
        "\n## Pair search: usable maps per fault pair\n\n| G1 | G2 | \
        usable maps | independent commands | three independent \
        |\n|---|---|---|---|---|"
    )?;
    for p in &r.pairs {
        writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            p.g1.key(),
            p.g2.key(),
            if p.usable.is_empty() { "none".into() } else { p.usable.join(", ") },
            p.independent,
            p.three_independent
        )?;
    }
    Ok(())
}
