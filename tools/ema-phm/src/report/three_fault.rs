//! The report section on the three-fault identification (beyond the paper): the features, the
//! error model by source, the off-grid validation against the targets, each validation case,
//! and the Fig. 18 case identified with all three faults.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use crate::multi_fault::{FaultEstimateExt, ThreeFaultStudy};
use crate::results::StudyResults;
use crate::scenario::Scenario;

/// The section (nothing when the study skipped the three-fault phase).
pub(super) fn three_fault_identification(md: &mut String, r: &StudyResults, _: &Path, _: &[Scenario]) -> Result<()> {
    let Some(t) = &r.three_fault else { return Ok(()) };
    method(md, t)?;
    validation(md, t)?;
    let f = &t.fig18;
    writeln!(
        md,
        "\nThe Fig. 18 case (friction 4, coil short 0.04 in phase a, eccentricity 0.05), with the same noise: \
         friction {}, coil short {} in phase {}, eccentricity {}; chi^2 {:.2} on {} degrees of freedom, \
         consistency {:.3} (chi^2 by phase: {}).\n",
        f.friction.show(),
        f.coil_short.show(),
        f.coil_phase,
        f.eccentricity.show(),
        f.best.chi2,
        f.best.dof,
        f.best.consistency,
        f.chi2_by_phase.iter().map(|(p, c)| format!("{p} {c:.2}")).collect::<Vec<_>>().join(", ")
    )?;
    Ok(())
}

fn method(md: &mut String, t: &ThreeFaultStudy) -> Result<()> {
    let c = &t.config;
    writeln!(md, "## Identification of friction, coil short (and its phase) and eccentricity together\n")?;
    writeln!(
        md,
        "Beyond the paper: features tabulated over friction {:?} x coil short {:?} x eccentricity {:?} for a \
         short in each phase ({} runs), read between the nodes by trilinear interpolation; the misfit \
         chi^2 = sum ((P - f(x)) / sigma)^2, the estimate at its minimum, the intervals the projection of the \
         joint {:.0} % region (chi^2 <= chi^2_min + the chi^2 quantile with 3 degrees of freedom), the phase \
         whose maps fit best, and the consistency figure P(chi^2 >= chi^2_min) with (features - 3) degrees \
         of freedom. Sensor noise: position {:e} rad, speed {:e} rad/s, each phase current {:e} A (uniform, \
         every internal step; the levels and their basis are in `SensorNoise::REALISTIC`); every map node, \
         check and case has its own noise draw. The current noise is what makes the ramp's features smooth \
         in the faults: without it the relays' chatter locks to the commutation and the features jump \
         between modes (`ema-physics/tests/mode_locking.rs`).\n",
        c.friction_levels,
        c.coil_levels,
        c.eccentricity_levels,
        t.map_runs,
        100.0 * c.options.confidence,
        c.noise.position,
        c.noise.speed,
        c.noise.current
    )?;
    writeln!(md, "| feature | noise | interpolation | unmodelled (backlash {:e} rad) | sigma |", c.tolerated_backlash)?;
    writeln!(md, "|---|---|---|---|---|")?;
    for (i, f) in t.features.iter().enumerate() {
        let e = &t.errors;
        writeln!(
            md,
            "| {f} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            e.noise[i],
            e.interpolation[i],
            e.unmodelled[i],
            e.sigma(i)
        )?;
    }
    writeln!(
        md,
        "\nNoise: standard deviation over {} reruns with other seeds at friction {}, coil short {} (a), \
         eccentricity {}. Interpolation: the largest miss of the maps at {} random points between the nodes. \
         Unmodelled: the change when the backlash the maps hold at nominal grows to the tolerated one.\n",
        c.noise_reruns, c.noise_case[0], c.noise_case[1], c.noise_case[2], c.interpolation_checks
    )?;
    Ok(())
}

fn validation(md: &mut String, t: &ThreeFaultStudy) -> Result<()> {
    let v = &t.validation;
    let within = |err: &dyn Fn(usize) -> f64, target: f64| (0..v.cases.len()).filter(|&k| err(k) <= target).count();
    let range = |l: &[f64]| l[l.len() - 1] - l[0];
    let c = &t.config;
    let (rf, rc, re) = (range(&c.friction_levels), range(&c.coil_levels), range(&c.eccentricity_levels));
    let ef = |k: usize| (v.cases[k].result.friction.estimate - v.cases[k].friction).abs() / rf;
    let ec = |k: usize| (v.cases[k].result.coil_short.estimate - v.cases[k].coil_short).abs() / rc;
    let ee = |k: usize| (v.cases[k].result.eccentricity.estimate - v.cases[k].eccentricity).abs() / re;
    let n = v.cases.len();
    writeln!(
        md,
        "Off-grid validation: {n} random cases (seed {}), none on a node, with the noise above.\n",
        c.validation_seed
    )?;
    writeln!(md, "| figure | target | this implementation |\n|---|---|---|")?;
    writeln!(md, "| truth inside all three intervals | >= 95 % of cases | {:.0} % |", 100.0 * v.coverage)?;
    writeln!(
        md,
        "| friction error, % of range | <= 5 | max {:.1}; {} of {n} within |",
        100.0 * v.max_error_friction,
        within(&ef, 0.05)
    )?;
    writeln!(
        md,
        "| coil short error, % of range | <= 5 | max {:.1}; {} of {n} within |",
        100.0 * v.max_error_coil,
        within(&ec, 0.05)
    )?;
    writeln!(
        md,
        "| eccentricity error, % of range | <= 10 | max {:.1}; {} of {n} within |",
        100.0 * v.max_error_eccentricity,
        within(&ee, 0.10)
    )?;
    writeln!(md, "| phase right, coil short > 0.02 | every case | {} of {} |", v.phase_right, v.phase_cases)?;
    writeln!(md, "| flagged inconsistent | - | {} of {n} |\n", v.inconsistent)?;
    writeln!(
        md,
        "| friction | estimate [interval] | coil short | estimate [interval], phase | eccentricity \
         | estimate [interval] | consistency |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for k in &v.cases {
        let r = &k.result;
        writeln!(
            md,
            "| {:.3} | {} | {:.4} ({}) | {}, {} | {:.4} | {} | {:.3} |",
            k.friction,
            r.friction.show(),
            k.coil_short,
            k.coil_phase,
            r.coil_short.show(),
            r.coil_phase,
            k.eccentricity,
            r.eccentricity.show(),
            r.best.consistency
        )?;
    }
    Ok(())
}
