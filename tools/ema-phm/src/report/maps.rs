//! The report's fault-map sections: the paper's three maps, the Fig. 18 identification, all
//! candidate maps and the pair search.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::markdown::md_escape;
use crate::faults::FaultKind;
use crate::format::f3;
use crate::plots::Figure;
use crate::results::StudyResults;
use crate::scenario::Scenario;

/// The default fault maps with the Fig. 18 bands.
pub(super) fn fault_maps(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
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
pub(super) fn fig18_identification(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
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
pub(super) fn candidates_and_pairs(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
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
