//! Which findings changed against the study before issue 10 (its verdicts saved in
//! `baseline.json`, from the study at commit f85a5ff) and why, from what the checks record:
//! a reclassification as holding by construction, the paper's fault range against the FMU's
//! whole range, the noise threshold against the fixed tolerance, the lines read at their
//! peaks against the bins, a stricter check, the model (C at nominal faults under the commands
//! whose window stayed, against the previous study's) and, what remains, the longer ramp
//! window; the numbers before and after are shown with it.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use crate::faults::FaultKind;
use crate::results::{Finding, StudyResults};
use crate::scenario::StdCommand;

/// The previous study's verdicts.
const BASELINE: &str = include_str!("baseline.json");

#[derive(Deserialize)]
struct Baseline {
    commit: String,
    findings: Vec<BaselineFinding>,
    /// C of each signal at nominal faults, by command name
    nominal_c: std::collections::BTreeMap<String, std::collections::BTreeMap<String, f64>>,
}

#[derive(Deserialize)]
struct BaselineFinding {
    id: String,
    agrees: Option<bool>,
    measured: String,
}

/// A finding whose verdict differs from the previous study's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Change {
    /// the finding
    pub id: String,
    /// its verdict in the previous study (at `commit`)
    pub before: String,
    /// its verdict now
    pub after: String,
    /// the previous study's commit
    pub commit: String,
    /// what changed it, each cause with its data
    pub why: Vec<String>,
}

/// The check's outcome as a verb: "passes", "fails", "cannot be evaluated".
fn outcome(agrees: Option<bool>) -> &'static str {
    match agrees {
        Some(true) => "passes",
        Some(false) => "fails",
        None => "cannot be evaluated",
    }
}

fn word(agrees: Option<bool>) -> &'static str {
    match agrees {
        Some(true) => "agrees",
        Some(false) => "disagrees",
        None => "n/a",
    }
}

/// The largest change of C at nominal faults under the sine and the open-loop step (whose
/// windows issue 10 left alone) against the previous study: nonzero only if the model changed.
fn model_change(r: &StudyResults, base: &Baseline) -> f64 {
    let mut worst: f64 = 0.0;
    for s in r
        .single
        .iter()
        .filter(|s| s.fault == FaultKind::Friction && matches!(s.command, StdCommand::Sine | StdCommand::OlStep))
    {
        let nominal = r.nominal.iter().find(|(k, _)| k == FaultKind::Friction.key()).map(|p| p.1);
        if Some(s.level) != nominal {
            continue;
        }
        if let Some(before) = base.nominal_c.get(s.command.name()) {
            for (signal, c) in before {
                worst = worst.max((s.run.c(signal) - c).abs());
            }
        }
    }
    worst
}

/// The causes of a change of `f`'s verdict from `b`'s (`model`: the largest change of C at
/// nominal faults where the window stayed).
fn causes(f: &Finding, b: &BaselineFinding, model: f64) -> Vec<String> {
    let mut why = Vec::new();
    if let Some(reason) = &f.by_construction {
        why.push(format!("listed as holding by construction, not as an agreement: {reason}"));
    }
    let full = f.full_range.as_ref();
    let full_agrees = full.and_then(|g| g.agrees);
    if full.is_some() && full_agrees != f.agrees {
        why.push(format!(
            "fault range: judged over the paper's range it {}; over the FMU's whole range (the previous study's) it {}",
            outcome(f.agrees),
            outcome(full_agrees)
        ));
    }
    if f.legacy_tolerance_agrees != full_agrees {
        why.push(format!(
            "noise threshold: with steps judged against 3 sigma of the numerical noise it {}; with the fixed \
            tolerance (2e-5 for C) it {}",
            outcome(full_agrees),
            outcome(f.legacy_tolerance_agrees)
        ));
    }
    if f.binned_agrees != f.legacy_tolerance_agrees {
        why.push(format!(
            "refinement: with the lines read at their peaks it {}; read at the FFT bins it {}",
            outcome(f.legacy_tolerance_agrees),
            outcome(f.binned_agrees)
        ));
    }
    if f.binned_agrees != b.agrees {
        if let Some(s) = &f.stricter {
            why.push(format!("strictness: {s}"));
        }
        if model > 0.0 {
            why.push(format!(
                "model: C at nominal faults under the sine and the open-loop step (windows unchanged) moved by up \
                to {model:.2e}"
            ));
        } else if f.stricter.is_none() {
            why.push(
                "window: the ramp's spectrum now spans 0.14-0.42 s (3.57 Hz bins) instead of 0.06-0.26 s (5 Hz); \
                neither the refinement nor the tolerance explains the change, and the model is unchanged (C at \
                nominal faults under the sine and the open-loop step equal the previous study's to the bit)"
                    .into(),
            );
        }
        why.push(format!(
            "before: \"{}\"; now, over the whole range: \"{}\"",
            b.measured,
            full.map_or("-", |g| g.this_implementation.as_str())
        ));
    }
    why
}

/// The findings of `r` whose verdict changed against `baseline.json`, with their causes.
pub fn changes(r: &StudyResults) -> Result<Vec<Change>> {
    let base: Baseline = serde_json::from_str(BASELINE).context("findings/baseline.json")?;
    let model = model_change(r, &base);
    let findings = &r.findings;
    let mut out = Vec::new();
    for f in findings {
        let Some(b) = base.findings.iter().find(|b| b.id == f.id) else {
            out.push(Change {
                id: f.id.clone(),
                before: "-".into(),
                after: f.verdict().into(),
                commit: base.commit.clone(),
                why: vec!["a finding the previous study did not check".into()],
            });
            continue;
        };
        let before = word(b.agrees);
        if before != f.verdict() {
            out.push(Change {
                id: f.id.clone(),
                before: before.into(),
                after: f.verdict().into(),
                commit: base.commit.clone(),
                why: causes(f, b, model),
            });
        }
    }
    for b in base.findings.iter().filter(|b| !findings.iter().any(|f| f.id == b.id)) {
        out.push(Change {
            id: b.id.clone(),
            before: word(b.agrees).into(),
            after: "-".into(),
            commit: base.commit.clone(),
            why: vec!["no longer checked".into()],
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::RangeCheck;

    #[test]
    fn baseline_parses_and_a_flip_is_attributed() {
        let base: Baseline = serde_json::from_str(BASELINE).unwrap();
        assert_eq!(base.findings.len(), 22);
        let b = base.findings.iter().find(|b| b.id == "F6").unwrap();
        assert_eq!(b.agrees, Some(false));
        // F6 agreeing over the paper's range only, same verdict with either tolerance and reading
        let mut f = Finding::new("F6", "p", "x".into(), Some(true), "w".into());
        f.full_range = Some(RangeCheck { agrees: Some(false), this_implementation: "y".into() });
        (f.legacy_tolerance_agrees, f.binned_agrees) = (Some(false), Some(false));
        let c6 = causes(&f, b, 0.0);
        assert_eq!(c6.len(), 1, "{c6:?}");
        assert!(c6[0].starts_with("fault range"));
        // the same flip made by the refinement on a changed model
        (f.full_range.as_mut().unwrap().agrees, f.legacy_tolerance_agrees) = (Some(true), Some(true));
        let c6 = causes(&f, b, 1e-3);
        assert!(c6[0].starts_with("refinement") && c6.len() == 1, "{c6:?}");
        // and by the numbers alone
        f.binned_agrees = Some(true);
        let c6 = causes(&f, b, 1e-3);
        assert!(c6[0].starts_with("model") && c6[1].starts_with("before"), "{c6:?}");
    }
}
