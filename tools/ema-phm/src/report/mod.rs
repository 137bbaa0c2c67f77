//! The study report folder: report.md with the SVG figures (also as index.html), study.json
//! with every number, and the CSV tables.

use std::path::Path;

use anyhow::{Context, Result};

use crate::campaign::map_scenarios;
use crate::results::StudyResults;

pub mod figures;
mod findings;
pub mod html;
mod maps;
mod markdown;
mod noise;
mod single_fault;
mod tables;
mod three_fault;

/// Write the study report folder.
pub fn write_study(r: &StudyResults, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let figs = out.join("figures");
    std::fs::create_dir_all(&figs)?;
    let md = markdown::study_markdown(r, &figs, &map_scenarios())?;
    std::fs::write(out.join("index.html"), html::markdown_to_html(&md, "EMA prognostics study"))?;
    std::fs::write(out.join("report.md"), md)?;
    std::fs::write(out.join("study.json"), serde_json::to_string_pretty(r)?)?;
    tables::write_tables(r, out)
}
