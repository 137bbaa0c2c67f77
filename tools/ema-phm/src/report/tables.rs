//! The study's CSV tables: single-fault sweeps, trends, fault maps, findings, changed findings.

use std::path::Path;

use anyhow::Result;

use crate::precursors::Quantity;
use crate::results::StudyResults;

/// Write single_fault.csv, trends.csv, fault_maps.csv, findings.csv and changes.csv into `out`.
pub fn write_tables(r: &StudyResults, out: &Path) -> Result<()> {
    // CSV: single-fault sweeps
    let mut w = csv::Writer::from_path(out.join("single_fault.csv"))?;
    let qs = Quantity::all();
    let mut h = vec!["fault".to_string(), "level".into(), "command".into()];
    h.extend(qs.iter().map(|q| q.to_string()));
    w.write_record(&h)?;
    for s in &r.single {
        let mut rec = vec![s.fault.key().to_string(), format!("{}", s.level), s.command.name().into()];
        rec.extend(qs.iter().map(|q| format!("{}", q.of(&s.run))));
        w.write_record(&rec)?;
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("trends.csv"))?;
    w.write_record(["fault", "command", "quantity", "trend", "relative_span", "usable_precursor", "levels", "values"])?;
    for t in &r.trends {
        w.write_record([
            t.fault.key().to_string(),
            t.command.name().into(),
            t.quantity.to_string(),
            t.trend.label().into(),
            format!("{}", t.relative_span),
            format!("{}", t.usable_precursor),
            t.levels.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" "),
            t.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" "),
        ])?;
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("fault_maps.csv"))?;
    w.write_record(["parameter", "g1", "g1_level", "g2", "g2_level", "value"])?;
    for m in &r.friction_coil_candidates {
        for (j, b) in m.map.g2_levels.iter().enumerate() {
            for (i, a) in m.map.g1_levels.iter().enumerate() {
                w.write_record([
                    m.param.label(),
                    m.map.g1.clone(),
                    a.to_string(),
                    m.map.g2.clone(),
                    b.to_string(),
                    m.map.values[j][i].to_string(),
                ])?;
            }
        }
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("findings.csv"))?;
    w.write_record(["id", "paper", "this_implementation", "agrees", "verdict", "full_range_agrees", "why"])?;
    for f in &r.findings {
        w.write_record([
            f.id.clone(),
            f.paper.clone(),
            f.this_implementation.clone(),
            f.agrees.map(|a| a.to_string()).unwrap_or("n/a".into()),
            f.verdict().into(),
            f.full_range.as_ref().and_then(|g| g.agrees).map(|a| a.to_string()).unwrap_or("n/a".into()),
            f.why.clone(),
        ])?;
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("changes.csv"))?;
    w.write_record(["id", "before", "now", "why"])?;
    for c in &r.changes {
        w.write_record([c.id.clone(), c.before.clone(), c.after.clone(), c.why.join("; ")])?;
    }
    w.flush()?;
    Ok(())
}
