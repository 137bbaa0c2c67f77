//! Findings on the BLDC faults (F9, F10, F12, F16): the sub-harmonics of coil short and
//! eccentricity and the C trends they give.

use crate::faults::FaultKind::*;
use crate::format::{f3, seq, seq_levels};
use crate::precursors::Quantity as Q;
use crate::results::{Finding, StudyResults};
use crate::scenario::StdCommand::*;
use crate::signals::*;
use crate::spectrum::LineId as L;
use crate::trend::Trend;

/// F9a, F9b: coil short brings f_M/3 and 2 f_M/3, f_M/3 dominant above 0.02.
pub(super) fn f9_coil_short_sub_harmonics(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F9: coil short, f/3 and 2f/3, f/3 dominant above 0.02
    if let (Some(s3), Some(s23)) = (tr(CoilShort, Ramp, Q::motor(L::Sub3)), tr(CoilShort, Ramp, Q::motor(L::Sub23))) {
        let rise = s3.values.last() > s3.values.first() && s23.values.last() > s23.values.first();
        let (lv, dom) = dominance(r, CoilShort, L::Sub3, &[L::Sub6, L::Sub2, L::Sub23], 0.02);
        let dom_ok = !dom.is_empty() && dom.iter().all(|d| *d);
        out.push(
            Finding::new(
                "F9a",
                "Coil short brings the f_M/3 and 2 f_M/3 sub-harmonics (monotonic)",
                format!(
                    "f_M/3: {} ({}); 2f_M/3: {} ({}) over coil short {}",
                    seq(s3),
                    s3.trend.label(),
                    seq(s23),
                    s23.trend.label(),
                    seq_levels(s3)
                ),
                Some(rise && s3.trend == Trend::Increasing && s23.trend == Trend::Increasing),
                if rise && s3.trend == Trend::Increasing && s23.trend == Trend::Increasing {
                    "the weaker phase lowers the torque in the two of six \
                commutation sectors per electrical period where it conducts: \
                ripple at 2 f_e = f_M/3 and its multiple 2 f_M/3, both growing at every step"
                        .into()
                } else if rise {
                    format!(
                        "both lines are larger at the largest short, but not both at every step (f_M/3 {}, 2f_M/3 \
                        {}): with the per-phase coil model (the shorted turns' loop brakes the motor and lowers R, L \
                        and K_e of the phase) the ramp's lines are not smooth in the short: they jump at some \
                        shorts, where the ramp's ripple changes pattern (measured at friction 4: f_M/3 0.054 at a 0.022 short, \
                        0.043 at 0.023, then rising again; C of the user velocity jumps there too, see F13)",
                        s3.trend.label(),
                        s23.trend.label()
                    )
                } else {
                    "the sub-harmonics do not rise".into()
                },
            )
            .stricter(
                "both lines must grow at every step (before: f_M/3 at every step, 2f_M/3 only last against first)",
            ),
        );
        out.push(
            Finding::new(
                "F9b",
                "Coil short: f_M/3 is the dominant sub-harmonic above a 0.02 fault ratio",
                format!(
                    "f_M/3 largest of the sub-harmonics at levels {}: {}",
                    lv.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", "),
                    dom.iter().map(|d| if *d { "yes" } else { "no" }).collect::<Vec<_>>().join(", ")
                ),
                Some(dom_ok),
                if dom_ok {
                    "as in the paper's Fig. 13".into()
                } else {
                    "f_M/3 is not the largest sub-harmonic at every level above 0.02".into()
                },
            )
            .by_construction(
                "at first order in the short ratio the coil short modulates the torque at f_M/3 and its \
            multiples only, so its own line dominates whatever the model's numbers",
            ),
        );
    }
}

/// F10a, F10b: eccentricity brings f_M/6 and f_M/2, f_M/6 dominant above 1 %.
pub(super) fn f10_eccentricity_sub_harmonics(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F10: eccentricity f/6, f/2, f/6 dominant above 1 %
    if let (Some(s6), Some(s2)) = (tr(Eccentricity, Ramp, Q::motor(L::Sub6)), tr(Eccentricity, Ramp, Q::motor(L::Sub2)))
    {
        let rise = s6.values.last() > s6.values.first() && s2.values.last() > s2.values.first();
        let (lv, dom) = dominance(r, Eccentricity, L::Sub6, &[L::Sub3, L::Sub2, L::Sub23], 0.01);
        let dom_ok = !dom.is_empty() && dom.iter().all(|d| *d);
        out.push(Finding::new(
            "F10a",
            "Eccentricity brings the f_M/6 and f_M/2 sub-harmonics (monotonic)",
            format!(
                "f_M/6: {} ({}); f_M/2: {} ({}) over eccentricity {}",
                seq(s6),
                s6.trend.label(),
                seq(s2),
                s2.trend.label(),
                seq_levels(s6)
            ),
            Some(rise && s6.trend == Trend::Increasing && s2.trend == Trend::Increasing),
            if rise && s6.trend == Trend::Increasing && s2.trend == Trend::Increasing {
                "k_e modulated by (1 + zeta cos theta_r) puts lines at f_M/6 and \
                f_M/2, both growing with zeta"
                    .into()
            } else if s6.trend == Trend::Increasing {
                let ratio = s6.values.last().unwrap() / s2.values.last().unwrap().max(1e-300);
                format!(
                    "f_M/6 grows monotonically, but f_M/2 does not ({}; about {:.0} times smaller than f_M/6 \
                    at the largest level): Eq. 6 puts one factor (1 + zeta cos theta_r) on the back-EMF of \
                    the three phases, which modulates the torque at the mechanical frequency f_M/6 at first \
                    order in zeta; an f_M/2 line needs the three phases to differ and appears only at \
                    third order, in the noise. Reading the factor per phase angle would make f_M/2 but \
                    remove f_M/6; this model keeps the reading that follows the paper's equation, so F10a \
                    cannot agree",
                    s2.trend.label(),
                    ratio
                )
            } else {
                "the sub-harmonics do not rise".into()
            },
        ));
        out.push(
            Finding::new(
                "F10b",
                "Eccentricity: f_M/6 is the dominant sub-harmonic above 1 %",
                format!(
                    "f_M/6 largest of the sub-harmonics at levels {}: {}",
                    lv.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", "),
                    dom.iter().map(|d| if *d { "yes" } else { "no" }).collect::<Vec<_>>().join(", ")
                ),
                Some(dom_ok),
                if dom_ok {
                    "as in the paper's Fig. 14".into()
                } else {
                    "f_M/6 is not the largest sub-harmonic at every level above 1 %".into()
                },
            )
            .by_construction(
                "at first order in zeta the eccentricity of Eq. 6 modulates the torque at f_M/6 only, so \
            its own line dominates whatever the model's numbers",
            ),
        );
    }
}

/// F12: only motor torque C is monotonic for both BLDC faults.
pub(super) fn f12_ramp_only_torque_for_bldc(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F12: ramp, only motor torque C monotonic for both BLDC faults
    {
        let mono: Vec<String> = [CoilShort, Eccentricity]
            .iter()
            .map(|&f| {
                let m: Vec<&str> = COMMON_OUTPUTS
                    .iter()
                    .filter(|s| tr(f, Ramp, Q::C(s)).map(|t| t.trend.is_monotonic()).unwrap_or(false))
                    .map(|s| short_label(s))
                    .collect();
                format!("{}: {}", f.key(), if m.is_empty() { "none".to_string() } else { m.join(", ") })
            })
            .collect();
        let torque_mono = [CoilShort, Eccentricity]
            .iter()
            .all(|&f| tr(f, Ramp, Q::C(MOTOR_TORQUE)).map(|t| t.trend.is_monotonic()).unwrap_or(false));
        // "only": the other signals' C must be no usable precursor (not monotonic or span < 1 %)
        let others_usable: Vec<String> = [CoilShort, Eccentricity]
            .iter()
            .flat_map(|&f| {
                COMMON_OUTPUTS.iter().filter(|s| **s != MOTOR_TORQUE).filter_map(move |s| {
                    tr(f, Ramp, Q::C(s))
                        .filter(|t| t.usable_precursor)
                        .map(|t| format!("{} under {} ({:.1} %)", short_label(s), f.key(), 100.0 * t.relative_span))
                })
            })
            .collect();
        let ok = torque_mono && others_usable.is_empty();
        out.push(Finding::new(
            "F12",
            "Ramp, BLDC faults: in terms of C, only motor torque shows \
            monotonic trends for both faults",
            format!("monotonic C: {}", mono.join("; ")),
            Some(ok),
            if ok {
                "the torque ripple of the faulty motor is what the monitor \
                cannot reproduce; the other C move by less than 1 %"
                    .into()
            } else if torque_mono {
                format!(
                    "motor torque C is monotonic for both faults, but so are other \
                signals with a span of 1 % or more: {}; the BLDC faults lower \
                the mean torque constant, so the saturated speed and with it \
                the kinematic C change too",
                    others_usable.join(", ")
                )
            } else {
                "motor torque C is not monotonic for both BLDC faults".into()
            },
        ));
    }
}

/// F16: open-loop step, BLDC faults: monotonic but too small.
pub(super) fn f16_ol_step_bldc_too_small(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F16: open-loop step, BLDC faults: monotonic but not significant
    {
        let mut all_mono = true;
        let mut max_span: f64 = 0.0;
        let mut desc = Vec::new();
        for f in [CoilShort, Eccentricity] {
            for s in COMMON_OUTPUTS {
                if let Some(t) = tr(f, OlStep, Q::C(s)) {
                    all_mono &= t.trend.is_monotonic() || t.trend == Trend::Constant;
                    max_span = max_span.max(t.relative_span);
                    if !t.trend.is_monotonic() {
                        desc.push(format!("{} / {} {}", short_label(s), f.key(), t.trend.label()));
                    }
                }
            }
        }
        let small = max_span < 0.1;
        out.push(Finding::new(
            "F16",
            "Open-loop step, BLDC faults: all C show monotonic trends, but \
            the variations are too small for prognostics",
            format!(
                "largest relative span {:.2} %; not monotonic: {}",
                100.0 * max_span,
                if desc.is_empty() { "none".into() } else { desc.join(", ") }
            ),
            Some(all_mono && small),
            if all_mono && small {
                "the open-loop response changes only slightly with the BLDC faults".into()
            } else if !all_mono {
                "some C are not monotonic with the BLDC fault under the open-loop step".into()
            } else {
                "some C vary by 10 % or more".into()
            },
        ));
    }
}

/// The levels above `above` and, at each, whether `line` is larger than every one of
/// `others` in the motor-velocity spectrum under the ramp.
fn dominance(
    r: &StudyResults,
    f: crate::faults::FaultKind,
    line: L,
    others: &[L],
    above: f64,
) -> (Vec<f64>, Vec<bool>) {
    let mut levels = Vec::new();
    let mut dom = Vec::new();
    let Some(t) = r.trend(f, Ramp, Q::motor(line)) else { return (levels, dom) };
    for (k, &lv) in t.levels.iter().enumerate() {
        if lv <= above + 1e-12 {
            continue;
        }
        let a = t.values[k];
        let ok = others.iter().all(|&o| r.trend(f, Ramp, Q::motor(o)).map(|x| a > x.values[k]).unwrap_or(false));
        levels.push(lv);
        dom.push(ok);
    }
    (levels, dom)
}
