//! Findings under the sine (F7, F7b, F8, F11): the C trends and the spectrum with friction,
//! backlash and coil short.

use crate::faults::FaultKind::*;
use crate::format::{f3, seq, seq_levels};
use crate::precursors::{Quantity as Q, TrendRow};
use crate::results::{Finding, StudyResults};
use crate::scenario::StdCommand::*;
use crate::signals::*;
use crate::trend::Trend;

/// F7: only motor torque and reference current C move with friction.
pub(super) fn f7_sine_torque_and_current_only(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F7: sine, only motor torque and ref current move with friction
    {
        let kin: Vec<(String, f64)> = [USER_POSITION, USER_VELOCITY, MOTOR_POSITION, MOTOR_VELOCITY]
            .iter()
            .filter_map(|s| tr(Friction, Sine, Q::C(s)).map(|t| (short_label(s).to_string(), t.relative_span)))
            .collect();
        let mt = tr(Friction, Sine, Q::C(MOTOR_TORQUE));
        let cr = tr(Friction, Sine, Q::C(CURRENT_REFERENCE));
        if let (Some(mt), Some(cr)) = (mt, cr) {
            let kin_ok = kin.iter().all(|(_, s)| *s <= 0.01);
            let mov = |t: &TrendRow| t.trend == Trend::Decreasing && t.relative_span > 0.01;
            let ok = kin_ok && mov(mt) && mov(cr);
            out.push(Finding::new(
                "F7",
                "Sine: only motor torque and reference current C move with \
                friction (monotonic decrease); others vary <= 1 %",
                format!(
                    "relative spans: {}; motor torque {} ({}), reference current {} ({})",
                    kin.iter().map(|(n, s)| format!("{n} {:.2} %", 100.0 * s)).collect::<Vec<_>>().join(", "),
                    seq(mt),
                    mt.trend.label(),
                    seq(cr),
                    cr.trend.label()
                ),
                Some(ok),
                if ok {
                    "the position loop follows the small sine in both models; the \
                    EMA needs more torque (and current) to overcome friction"
                        .into()
                } else {
                    let big: Vec<String> = kin
                        .iter()
                        .filter(|(_, s)| *s > 0.01)
                        .map(|(n, s)| format!("{n} ({:.1} %)", 100.0 * s))
                        .collect();
                    if !big.is_empty() && mov(mt) && mov(cr) {
                        format!(
                            "motor torque and reference current do fall monotonically, but \
                            {} also move by more than 1 %: with the 0.001 rad sine the \
                            motion is small and friction (up to {} x nominal here) delays \
                            the reversals of the surface, which changes its velocity \
                            waveform against the frictionless monitor",
                            big.join(", "),
                            f3(*mt.levels.last().unwrap())
                        )
                    } else {
                        "motor torque or reference current C is not monotonic decreasing with friction".into()
                    }
                },
            ));
        }
    }
}

/// F7b: backlash acts like friction on motor torque and reference current.
pub(super) fn f7b_sine_backlash_like_friction(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F7b: sine, backlash acts like friction on motor torque and reference current
    if let (Some(mt), Some(cr), Some(fmt)) = (
        tr(Backlash, Sine, Q::C(MOTOR_TORQUE)),
        tr(Backlash, Sine, Q::C(CURRENT_REFERENCE)),
        tr(Friction, Sine, Q::C(MOTOR_TORQUE)),
    ) {
        let ok = mt.trend == Trend::Decreasing && cr.trend == Trend::Decreasing;
        let weaker = mt.relative_span < fmt.relative_span;
        out.push(Finding::new(
            "F7b",
            "Sine: backlash gives the same monotonic decrease of motor \
            torque and reference current C as friction, less marked",
            format!(
                "backlash {}: motor torque {} ({}), reference current {} ({}); \
                span {:.1} % against {:.1} % for friction",
                seq_levels(mt),
                seq(mt),
                mt.trend.label(),
                seq(cr),
                cr.trend.label(),
                100.0 * mt.relative_span,
                100.0 * fmt.relative_span
            ),
            Some(ok && weaker),
            if ok && weaker {
                "same direction as friction, smaller effect over the FMU's ranges".into()
            } else if ok {
                format!(
                    "the trends are monotonic decreasing as in the paper, but over \
                this FMU's backlash range (up to {} rad, as large as the 0.001 \
                rad sine amplitude) the effect is stronger than friction's, not \
                weaker",
                    f3(*mt.levels.last().unwrap())
                )
            } else {
                "motor torque or reference current C is not monotonic decreasing with backlash".into()
            },
        ));
    }
}

/// F8: the command frequency prevails in the spectra.
pub(super) fn f8_sine_command_frequency_prevails(r: &StudyResults, out: &mut Vec<Finding>) {
    // F8: sine FFT shows only the command frequency
    {
        let rows: Vec<_> =
            r.single.iter().filter(|s| (s.fault == Friction || s.fault == Backlash) && s.command == Sine).collect();
        if !rows.is_empty() {
            let res = rows.iter().find_map(|s| s.run.user_lines.as_ref().map(|l| l.resolution)).unwrap_or(f64::NAN);
            let at_cmd =
                |l: &Option<crate::spectrum::Line>| l.map(|l| (l.freq - 20.0).abs() <= 1.5 * res).unwrap_or(false);
            let bad: Vec<String> = rows
                .iter()
                .filter(|s| !(at_cmd(&s.run.user_dominant) && at_cmd(&s.run.motor_dominant)))
                .map(|s| {
                    let d = |l: &Option<crate::spectrum::Line>| {
                        l.map(|l| format!("{:.0} Hz", l.freq)).unwrap_or("none".into())
                    };
                    format!(
                        "{} {} (user {}, motor {})",
                        s.fault.key(),
                        f3(s.level),
                        d(&s.run.user_dominant),
                        d(&s.run.motor_dominant)
                    )
                })
                .collect();
            let ok = bad.is_empty();
            out.push(Finding::new(
                "F8",
                "Sine: the FFT cannot detect friction or backlash, the command \
                frequency prevails",
                format!(
                    "dominant line of the user- and motor-velocity spectra \
                    (resolution {} Hz) at the 20 Hz command for every friction and \
                    backlash level: {}",
                    f3(res),
                    if ok { "yes".to_string() } else { format!("no, at {}", bad.join(", ")) }
                ),
                Some(ok),
                if ok {
                    "the command frequency is the largest line at every level".into()
                } else {
                    "in this model the position loop with that much free play falls \
                    into a limit cycle (user velocity oscillating at about 100-120 \
                    Hz, growing through the run, see the time responses of `ema-phm \
                    run --command sine --backlash 4e-4`), a line that is not a \
                    multiple of the command overtakes the 20 Hz line: backlash is \
                    visible in the user-velocity spectrum, unlike in the paper; the \
                    motor-velocity spectrum keeps its 20 Hz line"
                        .into()
                },
            ));
        }
    }
}

/// F11: C of the reference current falls with coil short.
pub(super) fn f11_sine_current_vs_coil_short(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F11: sine, C ref current decreasing with coil short
    if let Some(t) = tr(CoilShort, Sine, Q::C(CURRENT_REFERENCE)) {
        let ok = t.trend == Trend::Decreasing;
        out.push(Finding::new(
            "F11",
            "Sine: C of reference current falls monotonically with coil short",
            format!("{} ({}, span {:.2} %)", seq(t), t.trend.label(), 100.0 * t.relative_span),
            Some(ok),
            if ok {
                "a shorted phase gives less torque per ampere: the loop asks for more current than the monitor".into()
            } else {
                format!("trend is {}", t.trend.label())
            },
        ));
    }
}
