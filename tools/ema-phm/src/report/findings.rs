//! The report's findings: the table of judgements (over the paper's fault range, the FMU's
//! whole range beside) and the table of findings that changed against the previous study.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::markdown::md_escape;
use crate::results::StudyResults;
use crate::scenario::Scenario;

/// The findings table: the judgement over the paper's fault range, the whole range beside.
pub(super) fn findings_table(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    writeln!(md, "## Findings\n")?;
    writeln!(
        md,
        "Each finding is judged over the fault range of the paper's figures (friction to 8 x nominal, \
        coil short and eccentricity to 0.1; backlash over the FMU's range) and, beside, over the \
        FMU's whole range. A trend step counts only if it exceeds 3 sigma of the model's numerical \
        noise (section \"Noise\"). A finding that holds by construction of the model or the method \
        is listed as such, not as an agreement.\n"
    )?;
    writeln!(
        md,
        "| # | paper | this implementation (paper's range) | judgement | why | FMU's whole range |\n\
        |---|---|---|---|---|---|"
    )?;
    for f in &r.findings {
        let v = match f.verdict() {
            "agrees" => "agrees".to_string(),
            "by construction" => "by construction".to_string(),
            other => format!("**{other}**"),
        };
        let why = match &f.by_construction {
            Some(b) => format!("{} (holds by construction: {b})", f.why),
            None => f.why.clone(),
        };
        let full = f.full_range.as_ref().map_or("-".to_string(), |g| {
            let w = match g.agrees {
                Some(true) => "passes",
                Some(false) => "fails",
                None => "n/a",
            };
            format!("{w}: {}", g.this_implementation)
        });
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            f.id,
            md_escape(&f.paper),
            md_escape(&f.this_implementation),
            v,
            md_escape(&why),
            md_escape(&full)
        )?;
    }
    let count = |v: &str| r.findings.iter().filter(|f| f.verdict() == v).count();
    writeln!(
        md,
        "\n{} of {} findings agree, {} disagree, {} hold by construction{}.\n",
        count("agrees"),
        r.findings.len(),
        count("disagrees"),
        count("by construction"),
        match count("fails by construction") {
            0 => String::new(),
            n => format!(", {n} FAIL a check that should hold by construction"),
        }
    )?;
    Ok(())
}

/// The findings whose judgement changed against the previous study, with the causes.
pub(super) fn changes_table(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    writeln!(md, "## Findings changed against the previous study\n")?;
    let Some(commit) = r.changes.first().map(|c| c.commit.clone()) else {
        writeln!(md, "No finding's judgement differs from the previous study's (findings/baseline.json).\n")?;
        return Ok(());
    };
    writeln!(
        md,
        "Against the study at commit {commit} (its verdicts in `tools/ema-phm/src/findings/baseline.json`); \
        the causes are computed: the check run over the whole range, and with the previous fixed tolerance, \
        tells the fault range and the noise threshold apart; what remains is a stricter check or the \
        numbers (the 0.42 s ramp window, the refined line amplitudes, the model).\n"
    )?;
    writeln!(md, "| # | before | now | why |\n|---|---|---|---|")?;
    for c in &r.changes {
        writeln!(md, "| {} | {} | {} | {} |", c.id, c.before, c.after, md_escape(&c.why.join("; ")))?;
    }
    writeln!(md, "\n{} of {} findings changed.\n", r.changes.len(), r.findings.len())?;
    Ok(())
}
