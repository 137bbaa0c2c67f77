//! Findings under the high-slope ramp (F1-F6): the fundamental, its multiples and the C
//! trends with friction and backlash.

use crate::faults::FaultKind::*;
use crate::format::{f3, seq, seq_levels};
use crate::precursors::{Quantity as Q, Side, TrendRow};
use crate::results::{Finding, StudyResults};
use crate::scenario::StdCommand::*;
use crate::signals::*;
use crate::spectrum::LineId as L;
use crate::trend::{relative_span, Trend};

/// F1: the nominal fundamental near 2040 Hz.
pub(super) fn f1_nominal_fundamental(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F1: nominal fundamental
    if let Some(t) = tr(Friction, Ramp, Q::FundamentalFreq) {
        let f0 = t.values[0];
        let ok = (f0 - 2040.0).abs() / 2040.0 < 0.05;
        out.push(
            Finding::new(
                "F1",
                "Nominal high-slope ramp: fundamental of the velocity spectrum near 2040 Hz",
                format!(
                    "{} Hz (motor velocity, resolution {} Hz)",
                    f3(f0),
                    f3(r.single
                        .iter()
                        .filter(|s| s.command == Ramp)
                        .find_map(|s| s.run.motor_lines.as_ref().map(|l| l.resolution))
                        .unwrap_or(f64::NAN))
                ),
                Some(ok),
                if ok {
                    "within 5 % of 2040 Hz: the motor runs at its speed limit, f_M = 2 p n f_wM (eq. 7)".into()
                } else {
                    "more than 5 % from 2040 Hz: the model's speed limit differs from the paper's calibration".into()
                },
            )
            .by_construction(
                "the back-EMF constant K_e is calibrated so that the speed limit puts f_M at 2040 Hz \
            (ema-reference.md), so the line's place is an input, not a prediction",
            ),
        );
    }
}

/// F2a, F2b: f_M falls slightly with friction, its amplitude rises.
pub(super) fn f2_fundamental_vs_friction(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F2: f_M falls slightly with friction, amplitude rises
    if let (Some(tf), Some(ta)) = (tr(Friction, Ramp, Q::FundamentalFreq), tr(Friction, Ramp, Q::motor(L::Fundamental)))
    {
        let drop = (tf.values[0] - tf.values.last().unwrap()) / tf.values[0];
        // every step down by more than the noise threshold, and slight (under 15 %)
        let ok_f = drop > 0.0 && drop < 0.15 && tf.trend == Trend::Decreasing;
        out.push(Finding::new(
            "F2a",
            "Ramp: the fundamental slightly decreases as friction grows",
            format!(
                "f_M over friction {}: {} Hz ({}; drop {:.2} %)",
                seq_levels(tf),
                seq(tf),
                tf.trend.label(),
                100.0 * drop
            ),
            Some(ok_f),
            if ok_f {
                "friction lowers the saturated motor speed, so f_M = 2 p n f_wM falls a little at every step".into()
            } else if tf.trend != Trend::Decreasing {
                format!("f_M does not fall at every step ({}, steps under {} Hz count as none)", tf.trend.label(), f3(tf.tolerance))
            } else {
                "f_M falls by 15 % or more: not slightly".into()
            },
        )
        .stricter("every step must fall by more than the noise threshold (before: any trend with the last below the first)"));
        let ok_a = ta.trend == Trend::Increasing;
        out.push(Finding::new(
            "F2b",
            "Ramp: the amplitude of the fundamental increases monotonically with friction",
            format!("amplitude of f_M: {} rad/s ({})", seq(ta), ta.trend.label()),
            Some(ok_a),
            if ok_a {
                "more friction, larger torque ripple at the commutation frequency".into()
            } else {
                format!(
                    "trend is {}: the ripple amplitude here is set by the relay \
                current band, which friction does not widen monotonically",
                    ta.trend.label()
                )
            },
        ));
    }
}

/// F2c: the 2nd and 3rd multiples grow with friction.
pub(super) fn f2c_multiples_vs_friction(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    if let (Some(h2), Some(h3)) = (tr(Friction, Ramp, Q::motor(L::H2)), tr(Friction, Ramp, Q::motor(L::H3))) {
        let up = |t: &TrendRow| t.values.last().unwrap() > t.values.first().unwrap();
        // the paper's words: increasing overall, and non-monotonic
        let ok = up(h2) && up(h3) && h2.trend == Trend::NonMonotonic && h3.trend == Trend::NonMonotonic;
        out.push(
            Finding::new(
                "F2c",
                "Ramp: increasing, non-monotonic 2nd and 3rd multiples arise with friction",
                format!("2f_M: {} ({}); 3f_M: {} ({})", seq(h2), h2.trend.label(), seq(h3), h3.trend.label()),
                Some(ok),
                if ok {
                    "both multiples are larger at the highest friction than at nominal and go up and down on the way"
                        .into()
                } else if up(h2) && up(h3) {
                    format!(
                        "both multiples grow with friction, but not both non-monotonically as the paper says \
                    (2f_M {}, 3f_M {}; steps under 3 sigma of the numerical noise count as none)",
                        h2.trend.label(),
                        h3.trend.label()
                    )
                } else {
                    "the multiples do not grow with friction here".into()
                },
            )
            .stricter("both multiples must be non-monotonic, as the paper says (before: only larger at the end)"),
        );
    }
}

/// F3: backlash invisible to the FFT (motor and user velocity).
pub(super) fn f3_backlash_invisible_to_fft(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F3: backlash invisible to the FFT (ramp, motor and user velocity)
    if let Some(tf) = tr(Backlash, Ramp, Q::FundamentalFreq) {
        let df = relative_span(&tf.values);
        // largest change of any of the seven lines, relative to the nominal f_M line of the
        // same spectrum
        let change = |sig: Side| -> (f64, String) {
            let Some(reference) = tr(Backlash, Ramp, Q::LineAmp(sig, L::Fundamental)).map(|t| t.values[0]) else {
                return (f64::NAN, String::new());
            };
            let mut worst = (0.0, String::new());
            for l in L::ALL {
                let n = l.name();
                if let Some(t) = tr(Backlash, Ramp, Q::LineAmp(sig, l)) {
                    for (k, v) in t.values.iter().enumerate() {
                        let c = (v - t.values[0]).abs() / reference;
                        if c > worst.0 {
                            worst = (
                                c,
                                format!(
                                    "{n} at backlash {} ({} vs {} nominal)",
                                    f3(t.levels[k]),
                                    f3(*v),
                                    f3(t.values[0])
                                ),
                            );
                        }
                    }
                }
            }
            worst
        };
        let (cm, wm) = change(Side::Motor);
        let (cu, wu) = change(Side::User);
        let ok = df < 0.01 && cm < 0.1 && cu < 0.1;
        out.push(Finding::new(
            "F3",
            "Backlash is not detected by the FFT",
            format!(
                "over backlash {}: f_M changes by {:.2} %; largest line change \
                    relative to the nominal f_M line: motor velocity {:.1} %{}, \
                    user velocity {:.1} %{}",
                seq_levels(tf),
                100.0 * df,
                100.0 * cm,
                if wm.is_empty() { String::new() } else { format!(" ({wm})") },
                100.0 * cu,
                if wu.is_empty() { String::new() } else { format!(" ({wu})") }
            ),
            Some(ok),
            if ok {
                "the free play, downstream of the reducer, is taken up once at \
                the start of the ramp and leaves the steady spectra unchanged"
                    .into()
            } else if cm < 0.1 && df < 0.01 {
                format!(
                    "the motor-velocity spectrum is blind to backlash as in the \
                paper, but in the user-velocity spectrum a sub-harmonic line \
                grows past the f_M line at large backlash: {wu}; these \
                user-side lines are tiny in absolute terms (the user f_M line \
                is {} rad/s)",
                    f3(tr(Backlash, Ramp, Q::user(L::Fundamental)).map(|t| t.values[0]).unwrap_or(f64::NAN))
                )
            } else {
                "backlash changes the steady motor-velocity spectrum noticeably in this model".into()
            },
        ));
    }
}

/// F4: C of motor torque falls with friction.
pub(super) fn f4_torque_c_vs_friction(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F4: ramp, C motor torque decreasing with friction; F5: C current ref = 1
    if let Some(t) = tr(Friction, Ramp, Q::C(MOTOR_TORQUE)) {
        let ok = t.trend == Trend::Decreasing;
        out.push(Finding::new(
            "F4",
            "Ramp: C of motor torque falls monotonically with friction",
            format!("{} ({})", seq(t), t.trend.label()),
            Some(ok),
            if ok {
                "the EMA needs more torque than the frictionless monitor: x_T grows, C = int x_T x_M / int x_T^2 falls"
                    .into()
            } else {
                format!("trend is {}", t.trend.label())
            },
        ));
    }
}

/// F5: C of the reference current stays 1 (saturated).
pub(super) fn f5_current_reference_c_is_one(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    if let Some(t) = tr(Friction, Ramp, Q::C(CURRENT_REFERENCE)) {
        let dev = t.values.iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
        let ok = dev < 1e-3;
        out.push(
            Finding::new(
                "F5",
                "Ramp: C of reference current is always 1",
                format!("max |C - 1| = {} over friction {}", f3(dev), seq_levels(t)),
                Some(ok),
                if ok {
                    "both controllers saturate the current reference at I_max during \
                the ramp (velocity regime)"
                        .into()
                } else {
                    "the current reference is not saturated for the whole run in \
                both models: the start transient and the approach to saturation \
                differ"
                        .into()
                },
            )
            .by_construction(
                "EMA and monitor share the controller and its current limit I_max, and the ramp asks for more \
            speed than either can give, so both references sit at I_max: C = 1 follows from the set-up",
            ),
        );
    }
}

/// F6: C of user position and velocity barely move with friction.
pub(super) fn f6_kinematic_c_vs_friction(r: &StudyResults, out: &mut Vec<Finding>) {
    let tr = |f, c, q| r.trend(f, c, q);
    // F6: ramp, user position/velocity negligible change with friction
    if let (Some(p), Some(v)) = (tr(Friction, Ramp, Q::C(USER_POSITION)), tr(Friction, Ramp, Q::C(USER_VELOCITY))) {
        let dp = p.values.last().unwrap() - p.values[0];
        let dv = v.values.last().unwrap() - v.values[0];
        // an increase (no fall beyond the noise threshold) that stays negligible: a relative span
        // under 1 %, the bound below which the study calls a C no usable precursor
        let ok = dp >= -p.tolerance && dv >= -v.tolerance && p.relative_span < 0.01 && v.relative_span < 0.01;
        out.push(
            Finding::new(
                "F6",
                "Ramp: C of user position and velocity shows a negligible increase with friction",
                format!(
                "change over friction {}: user position {:+.4} (span {:.2} %), user velocity {:+.4} (span {:.2} %); \
                3 sigma of the numerical noise {} and {}",
                seq_levels(p),
                dp,
                100.0 * p.relative_span,
                dv,
                100.0 * v.relative_span,
                f3(p.tolerance),
                f3(v.tolerance)
            ),
                Some(ok),
                if ok {
                    "friction slows the surface slightly: x_T shrinks and C rises a little".into()
                } else if dp > 0.0 && dv > 0.0 {
                    format!(
                        "C does rise with friction, but by more than a negligible amount \
                over the friction range judged (up to {} x nominal): the \
                saturated speed falls with friction (see F2a), so the EMA lags \
                the monitor more and more during the ramp",
                        f3(*p.levels.last().unwrap())
                    )
                } else {
                    "C does not rise with friction in this model".into()
                },
            )
            .stricter("negligible: a relative span under 1 % and no fall beyond 3 sigma (before: a change under 0.05)"),
        );
    }
}
