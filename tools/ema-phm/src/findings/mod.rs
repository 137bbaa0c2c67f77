//! The paper's findings checked one by one against the study's numbers: one function per
//! finding (grouped by command in the submodules), each giving the paper's claim, what this
//! implementation finds, whether they agree and why. Each check runs on three views of the
//! results: the paper's fault range (the verdict), the FMU's whole range (reported beside),
//! and, to attribute the changes against the previous study (`changes`), the whole range with
//! the pre-issue-10 fixed tolerance, with the lines read at the bins or at their peaks.

use std::fmt::Write as _;

use crate::precursors::{group_trends, Tolerance};
use crate::results::{Finding, RangeCheck, StudyResults};

mod bldc;
mod changes;
mod maps;
mod ramp;
mod sine;

pub use crate::results::Change;
pub use changes::changes;

/// How the results are seen by one run of the checks.
#[derive(Clone, Copy)]
struct View<'a> {
    tol: Tolerance<'a>,
    /// the paper's fault range only (else the FMU's whole range)
    paper_range: bool,
    /// the lines as the FFT bins read them (else at their peaks)
    binned: bool,
}

/// The results seen over a range of levels with a tolerance: the single-fault rows outside
/// the range dropped, the lines read at the bins if asked, and the trends classified again
/// (the traces are not needed).
fn view(r: &StudyResults, v: View) -> StudyResults {
    let keep = |f: crate::faults::FaultKind, lv: f64| !v.paper_range || f.in_paper_range(lv);
    let single: Vec<_> = r
        .single
        .iter()
        .filter(|s| keep(s.fault, s.level))
        .cloned()
        .map(|mut s| {
            if v.binned {
                s.run.motor_lines = s.run.motor_lines_binned.clone();
                s.run.user_lines = s.run.user_lines_binned.clone();
            }
            s
        })
        .collect();
    let tol = v.tol;
    let trends = group_trends(&single, tol, keep);
    StudyResults {
        config: r.config.clone(),
        ema_fmu: r.ema_fmu.clone(),
        monitor_fmu: r.monitor_fmu.clone(),
        nominal: r.nominal.clone(),
        ranges: r.ranges.clone(),
        single,
        trends,
        rankings: Default::default(),
        default_maps: r.default_maps.clone(),
        friction_coil_candidates: Vec::new(),
        pairs: r.pairs.clone(),
        fig18: r.fig18.clone(),
        three_fault: None,
        findings: Vec::new(),
        changes: Vec::new(),
        noise_floor: r.noise_floor.clone(),
        sensor_noise: None,
        timings: r.timings.clone(),
        traces: Vec::new(),
        monitors: Vec::new(),
    }
}

/// Check the paper's findings: the verdict over the paper's fault range, with the FMU's whole
/// range and the legacy tolerance beside.
pub fn findings(r: &StudyResults) -> Vec<Finding> {
    let noise = Tolerance::Noise(&r.noise_floor);
    let paper = checks(&view(r, View { tol: noise, paper_range: true, binned: false }));
    let full = checks(&view(r, View { tol: noise, paper_range: false, binned: false }));
    let legacy = checks(&view(r, View { tol: Tolerance::Legacy, paper_range: false, binned: false }));
    let binned = checks(&view(r, View { tol: Tolerance::Legacy, paper_range: false, binned: true }));
    paper
        .into_iter()
        .map(|mut f| {
            if let Some(g) = full.iter().find(|g| g.id == f.id) {
                f.full_range =
                    Some(RangeCheck { agrees: g.agrees, this_implementation: g.this_implementation.clone() });
            }
            f.legacy_tolerance_agrees = legacy.iter().find(|g| g.id == f.id).and_then(|g| g.agrees);
            f.binned_agrees = binned.iter().find(|g| g.id == f.id).and_then(|g| g.agrees);
            f
        })
        .collect()
}

/// The checks on one view, in report order.
fn checks(r: &StudyResults) -> Vec<Finding> {
    let checks: [fn(&StudyResults, &mut Vec<Finding>); 18] = [
        ramp::f1_nominal_fundamental,
        ramp::f2_fundamental_vs_friction,
        ramp::f2c_multiples_vs_friction,
        ramp::f3_backlash_invisible_to_fft,
        ramp::f4_torque_c_vs_friction,
        ramp::f5_current_reference_c_is_one,
        ramp::f6_kinematic_c_vs_friction,
        sine::f7_sine_torque_and_current_only,
        sine::f7b_sine_backlash_like_friction,
        sine::f8_sine_command_frequency_prevails,
        bldc::f9_coil_short_sub_harmonics,
        bldc::f10_eccentricity_sub_harmonics,
        sine::f11_sine_current_vs_coil_short,
        bldc::f12_ramp_only_torque_for_bldc,
        bldc::f16_ol_step_bldc_too_small,
        maps::f13_default_maps,
        maps::f14_pair_search,
        maps::f15_fig18,
    ];
    let mut out = Vec::new();
    for check in checks {
        check(r, &mut out);
    }
    out
}

/// Findings table as plain text for the terminal.
pub fn findings_text(r: &StudyResults) -> String {
    let mut s = String::new();
    for f in &r.findings {
        let _ = writeln!(s, "{:<5} {:<22} {}\n      -> {}", f.id, f.verdict(), f.paper, f.this_implementation);
    }
    s
}
