//! Which findings changed against the study before issue 10 (its verdicts saved in
//! `baseline.json`, from the study at commit f85a5ff) and why, from what the checks record:
//! a reclassification as holding by construction, the paper's fault range against the FMU's
//! whole range, the noise threshold against the fixed tolerance, the lines read at their
//! peaks against the bins, a stricter check, the model (a fault the finding reads whose C of
//! the reference current under the sine, a command whose window stayed, moved against the
//! previous study's by more than the rounding and the noise threshold) and, what remains, the
//! longer ramp window; the numbers before and after are shown with it.

use anyhow::{Context, Result};
use serde::Deserialize;

use crate::faults::FaultKind;
use crate::precursors::Quantity;
use crate::results::{Change, Finding, StudyResults};
use crate::scenario::StdCommand;
use crate::signals::CURRENT_REFERENCE;

/// The previous study's verdicts.
const BASELINE: &str = include_str!("baseline.json");

#[derive(Deserialize)]
struct Baseline {
    commit: String,
    findings: Vec<BaselineFinding>,
    /// C of the reference current under the sine over each fault's levels, by fault key
    sine_current_reference_c: std::collections::BTreeMap<String, Recorded>,
}

/// C over a fault's levels as the previous study recorded it.
#[derive(Deserialize)]
struct Recorded {
    levels: Vec<f64>,
    c: Vec<f64>,
}

#[derive(Deserialize)]
struct BaselineFinding {
    id: String,
    agrees: Option<bool>,
    measured: String,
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

/// The rounding of the C values `baseline.json` records (4 decimals).
const BASELINE_ROUNDING: f64 = 5e-5;

/// A model change against the previous study, seen in C of the reference current under the
/// sine (window unchanged): at nominal faults (`fault` None: every run changed), or in a
/// fault's own effect (C at a level minus C at its nominal), by `moved` at `level`, more than
/// `threshold` (the baseline's rounding plus the noise threshold of that C).
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModelChange {
    fault: Option<FaultKind>,
    moved: f64,
    level: f64,
    threshold: f64,
}

/// The model changes against `baseline.json`'s record, compared at the levels both studies ran.
fn model_changes(r: &StudyResults, base: &Baseline) -> Vec<ModelChange> {
    let q = Quantity::C(CURRENT_REFERENCE);
    let threshold = 2.0 * BASELINE_ROUNDING + r.noise_floor.threshold(StdCommand::Sine, q);
    let mut out = Vec::new();
    let mut nominal = None;
    for f in FaultKind::ALL {
        let (Some(before), Some(t)) = (base.sine_current_reference_c.get(f.key()), r.trend(f, StdCommand::Sine, q))
        else {
            continue;
        };
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-12);
        let pairs: Vec<(f64, f64, f64)> = t
            .levels
            .iter()
            .zip(&t.values)
            .filter_map(|(l, v)| before.levels.iter().position(|b| same(*b, *l)).map(|k| (*l, *v, before.c[k])))
            .collect();
        let Some(&(_, now0, before0)) = pairs.first() else { continue };
        nominal.get_or_insert(ModelChange { fault: None, moved: (now0 - before0).abs(), level: pairs[0].0, threshold });
        let worst = pairs
            .iter()
            .map(|&(l, now, was)| (l, ((now - now0) - (was - before0)).abs()))
            .fold((0.0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
        if worst.1 > threshold {
            out.push(ModelChange { fault: Some(f), moved: worst.1, level: worst.0, threshold });
        }
    }
    out.extend(nominal.filter(|n| n.moved > threshold));
    out
}

/// The faults a finding's checks read (the sweeps its numbers come from).
fn reads(id: &str) -> &'static [FaultKind] {
    use FaultKind::*;
    match id {
        "F3" | "F7b" => &[Backlash],
        "F8" => &[Friction, Backlash],
        "F9a" | "F9b" | "F11" => &[CoilShort],
        "F10a" | "F10b" => &[Eccentricity],
        "F12" | "F16" | "F14b" => &[CoilShort, Eccentricity],
        "F13" => &[Friction, CoilShort],
        "F14a" | "F15" => &[Friction, CoilShort, Eccentricity],
        _ => &[Friction],
    }
}

/// The causes of a change of `f`'s verdict from `b`'s (`model`: the faults whose model changed;
/// those `f` reads are its cause).
fn causes(f: &Finding, b: &BaselineFinding, model: &[ModelChange]) -> Vec<String> {
    let changed: Vec<&ModelChange> =
        model.iter().filter(|m| m.fault.is_none_or(|k| reads(&f.id).contains(&k))).collect();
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
        for m in &changed {
            why.push(match m.fault {
                Some(k) => format!(
                    "model: the {0} sweep's runs changed: its own effect on C of the reference current under the \
                    sine (window unchanged; C at the level minus C at its nominal) moved by {1:.4} at {0} {2}, \
                    against {3:.1e} of rounding and noise",
                    k.key(),
                    m.moved,
                    crate::format::f3(m.level),
                    m.threshold
                ),
                None => format!(
                    "model: the nominal actuator changed (every run): C of the reference current under the sine at \
                    nominal faults moved by {:.4}, against {:.1e} of rounding and noise",
                    m.moved, m.threshold
                ),
            });
        }
        if changed.is_empty() && f.stricter.is_none() {
            why.push(
                "window: the ramp's spectrum now spans 0.14-0.42 s (3.57 Hz bins) instead of 0.06-0.26 s (5 Hz); \
                neither the refinement nor the tolerance explains the change, and the faults it reads have the \
                previous study's model (their C of the reference current under the sine within the rounding)"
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
    let model = model_changes(r, &base);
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
                why: causes(f, b, &model),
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
        let c6 = causes(&f, b, &[]);
        assert_eq!(c6.len(), 1, "{c6:?}");
        assert!(c6[0].starts_with("fault range"));
        // the same flip made by the refinement on a changed friction model
        let m = ModelChange { fault: Some(FaultKind::Friction), moved: 1e-3, level: 4.0, threshold: 1e-4 };
        (f.full_range.as_mut().unwrap().agrees, f.legacy_tolerance_agrees) = (Some(true), Some(true));
        let c6 = causes(&f, b, &[m]);
        assert!(c6[0].starts_with("refinement") && c6.len() == 1, "{c6:?}");
        // and by the numbers alone: the model of a fault F6 reads
        f.binned_agrees = Some(true);
        let c6 = causes(&f, b, &[m]);
        assert!(c6[0].starts_with("model: the friction_factor sweep") && c6[1].starts_with("before"), "{c6:?}");
        // a changed model of a fault F6 does not read is not its cause: the window is
        let c6 = causes(&f, b, &[ModelChange { fault: Some(FaultKind::CoilShort), ..m }]);
        assert!(c6[0].starts_with("window") && c6.len() == 2, "{c6:?}");
        // a changed nominal actuator is the cause of every finding
        let c6 = causes(&f, b, &[ModelChange { fault: None, ..m }]);
        assert!(c6[0].starts_with("model: the nominal") && c6.len() == 2, "{c6:?}");
        // the recorded C: nominal 0.9118 for every fault, nine coil-short levels
        let coil = &base.sine_current_reference_c["coil_short"];
        assert_eq!((coil.levels.len(), coil.c.len()), (9, 9));
        assert!(base.sine_current_reference_c.values().all(|v| v.c[0] == 0.9118 && v.levels.len() == v.c.len()));
    }
}
