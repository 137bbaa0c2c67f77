//! The study report: the paper's findings checked one by one against the results
//! (`findings`), and the report folder (`write_study`): report.md with the SVG figures, the
//! findings table (also as index.html), study.json with every number, and CSV tables (single-fault sweeps, trends,
//! fault maps, findings).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::plots::Figure;
use crate::signals::{short_label, StdCommand, COMMON_OUTPUTS, CURRENT_REFERENCE, MOTOR_POSITION, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION, USER_VELOCITY};
use crate::spectrum::LINE_NAMES;
use crate::study::{map_scenarios, FaultKind, Finding, StudyResults, TrendRow};
use crate::sweep::steady_spectrum;
use crate::trend::Trend;

fn f3(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

fn seq(t: &TrendRow) -> String {
    t.values.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", ")
}

fn fin(id: &str, paper: &str, this: String, agrees: Option<bool>, why: String) -> Finding {
    Finding { id: id.into(), paper: paper.into(), this_implementation: this, agrees, why }
}

/// Levels above a threshold where a line dominates the other sub-harmonics.
fn dominance(r: &StudyResults, f: FaultKind, line: &str, others: &[&str], above: f64) -> (Vec<f64>, Vec<bool>) {
    let mut levels = Vec::new();
    let mut dom = Vec::new();
    let Some(t) = r.trend(f, StdCommand::Ramp, &format!("motor {line} amp")) else { return (levels, dom) };
    for (k, &lv) in t.levels.iter().enumerate() {
        if lv <= above + 1e-12 {
            continue;
        }
        let a = t.values[k];
        let ok = others.iter().all(|o| r.trend(f, StdCommand::Ramp, &format!("motor {o} amp")).map(|x| a > x.values[k]).unwrap_or(false));
        levels.push(lv);
        dom.push(ok);
    }
    (levels, dom)
}

/// Check the paper's findings on the study's numbers.
pub fn findings(r: &StudyResults) -> Vec<Finding> {
    let mut out = Vec::new();
    let tr = |f, c, q: &str| r.trend(f, c, q);
    use FaultKind::*;
    use StdCommand::*;

    // F1: nominal fundamental
    if let Some(t) = tr(Friction, Ramp, "motor f_M freq") {
        let f0 = t.values[0];
        let ok = (f0 - 2040.0).abs() / 2040.0 < 0.05;
        out.push(fin(
            "F1",
            "Nominal high-slope ramp: fundamental of the velocity spectrum near 2040 Hz",
            format!("{} Hz (motor velocity, resolution {} Hz)", f3(f0), f3(r.single.iter().filter(|s| s.command == Ramp).find_map(|s| s.run.motor_lines.as_ref().map(|l| l.resolution)).unwrap_or(f64::NAN))),
            Some(ok),
            if ok { "within 5 % of 2040 Hz: the motor runs at its speed limit, f_M = 2 p n f_wM (eq. 7)".into() } else { "more than 5 % from 2040 Hz: the model's speed limit differs from the paper's calibration".into() },
        ));
    }
    // F2: f_M falls slightly with friction, amplitude rises
    if let (Some(tf), Some(ta)) = (tr(Friction, Ramp, "motor f_M freq"), tr(Friction, Ramp, "motor f_M amp")) {
        let drop = (tf.values[0] - tf.values.last().unwrap()) / tf.values[0];
        let ok_f = drop > 0.0 && drop < 0.15 && matches!(tf.trend, Trend::Decreasing | Trend::Constant | Trend::NonMonotonic) && tf.values.last() < tf.values.first();
        out.push(fin(
            "F2a",
            "Ramp: the fundamental slightly decreases as friction grows",
            format!("f_M over friction {}: {} Hz ({}; drop {:.2} %)", seq_levels(tf), seq(tf), tf.trend.label(), 100.0 * drop),
            Some(ok_f),
            if ok_f { "friction lowers the saturated motor speed, so f_M = 2 p n f_wM falls a little".into() } else { "f_M does not fall slightly with friction in this model".into() },
        ));
        let ok_a = ta.trend == Trend::Increasing;
        out.push(fin(
            "F2b",
            "Ramp: the amplitude of the fundamental increases monotonically with friction",
            format!("amplitude of f_M: {} rad/s ({})", seq(ta), ta.trend.label()),
            Some(ok_a),
            if ok_a { "more friction, larger torque ripple at the commutation frequency".into() } else { format!("trend is {}: the ripple amplitude here is set by the relay current band, which friction does not widen monotonically", ta.trend.label()) },
        ));
    }
    if let (Some(h2), Some(h3)) = (tr(Friction, Ramp, "motor 2f_M amp"), tr(Friction, Ramp, "motor 3f_M amp")) {
        let up = |t: &TrendRow| t.values.last().unwrap() > t.values.first().unwrap();
        let ok = up(h2) && up(h3);
        out.push(fin(
            "F2c",
            "Ramp: increasing, non-monotonic 2nd and 3rd multiples arise with friction",
            format!("2f_M: {} ({}); 3f_M: {} ({})", seq(h2), h2.trend.label(), seq(h3), h3.trend.label()),
            Some(ok),
            if ok {
                if h2.trend == Trend::Increasing && h3.trend == Trend::Increasing { "both multiples grow with friction; here they grow monotonically, where the paper calls them non-monotonic".into() }
                else { "both multiples are larger at the highest friction than at nominal".into() }
            } else { "the multiples do not grow with friction here".into() },
        ));
    }
    // F3: backlash invisible to the FFT (ramp, motor and user velocity)
    if let Some(tf) = tr(Backlash, Ramp, "motor f_M freq") {
        let df = crate::trend::relative_span(&tf.values);
        // largest change of any of the seven lines, relative to the nominal f_M line of the
        // same spectrum
        let change = |sig: &str| -> (f64, String) {
            let Some(reference) = tr(Backlash, Ramp, &format!("{sig} f_M amp")).map(|t| t.values[0]) else { return (f64::NAN, String::new()) };
            let mut worst = (0.0, String::new());
            for (n, _) in LINE_NAMES {
                if let Some(t) = tr(Backlash, Ramp, &format!("{sig} {n} amp")) {
                    for (k, v) in t.values.iter().enumerate() {
                        let c = (v - t.values[0]).abs() / reference;
                        if c > worst.0 {
                            worst = (c, format!("{n} at backlash {} ({} vs {} nominal)", f3(t.levels[k]), f3(*v), f3(t.values[0])));
                        }
                    }
                }
            }
            worst
        };
        let (cm, wm) = change("motor");
        let (cu, wu) = change("user");
        let ok = df < 0.01 && cm < 0.1 && cu < 0.1;
        out.push(fin(
            "F3",
            "Backlash is not detected by the FFT",
            format!(
                "over backlash {}: f_M changes by {:.2} %; largest line change relative to the nominal f_M line: motor velocity {:.1} %{}, user velocity {:.1} %{}",
                seq_levels(tf), 100.0 * df, 100.0 * cm, if wm.is_empty() { String::new() } else { format!(" ({wm})") }, 100.0 * cu, if wu.is_empty() { String::new() } else { format!(" ({wu})") }
            ),
            Some(ok),
            if ok { "the free play, downstream of the reducer, is taken up once at the start of the ramp and leaves the steady spectra unchanged".into() }
            else if cm < 0.1 && df < 0.01 { format!("the motor-velocity spectrum is blind to backlash as in the paper, but in the user-velocity spectrum a sub-harmonic line grows past the f_M line at large backlash: {wu}; these user-side lines are tiny in absolute terms (the user f_M line is {} rad/s)", f3(tr(Backlash, Ramp, "user f_M amp").map(|t| t.values[0]).unwrap_or(f64::NAN))) }
            else { "backlash changes the steady motor-velocity spectrum noticeably in this model".into() },
        ));
    }
    // F4: ramp, C motor torque decreasing with friction; F5: C current ref = 1
    if let Some(t) = tr(Friction, Ramp, &format!("C {MOTOR_TORQUE}")) {
        let ok = t.trend == Trend::Decreasing;
        out.push(fin("F4", "Ramp: C of motor torque falls monotonically with friction", format!("{} ({})", seq(t), t.trend.label()), Some(ok),
            if ok { "the EMA needs more torque than the frictionless monitor: x_T grows, C = int x_T x_M / int x_T^2 falls".into() } else { format!("trend is {}", t.trend.label()) }));
    }
    if let Some(t) = tr(Friction, Ramp, &format!("C {CURRENT_REFERENCE}")) {
        let dev = t.values.iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
        let ok = dev < 1e-3;
        out.push(fin("F5", "Ramp: C of reference current is always 1", format!("max |C - 1| = {} over friction {}", f3(dev), seq_levels(t)), Some(ok),
            if ok { "both controllers saturate the current reference at I_max during the ramp (velocity regime)".into() } else { "the current reference is not saturated for the whole run in both models: the start transient and the approach to saturation differ".into() }));
    }
    // F6: ramp, user position/velocity negligible change with friction
    if let (Some(p), Some(v)) = (tr(Friction, Ramp, &format!("C {USER_POSITION}")), tr(Friction, Ramp, &format!("C {USER_VELOCITY}"))) {
        let dp = p.values.last().unwrap() - p.values[0];
        let dv = v.values.last().unwrap() - v.values[0];
        let ok = dp >= -1e-4 && dv >= -1e-4 && dp.abs() < 0.05 && dv.abs() < 0.05;
        out.push(fin("F6", "Ramp: C of user position and velocity shows a negligible increase with friction",
            format!("change over the friction range: user position {:+.4}, user velocity {:+.4}", dp, dv), Some(ok),
            if ok { "friction slows the surface slightly: x_T shrinks and C rises a little".into() }
            else if dp > 0.0 && dv > 0.0 { format!("C does rise with friction, but by more than a negligible amount over this FMU's friction range (up to {} x nominal): the saturated speed falls with friction (see F2a), so the EMA lags the monitor more and more during the ramp", f3(*p.levels.last().unwrap())) }
            else { "C does not rise with friction in this model".into() }));
    }
    // F7: sine, only motor torque and ref current move with friction
    {
        let kin: Vec<(String, f64)> = [USER_POSITION, USER_VELOCITY, MOTOR_POSITION, MOTOR_VELOCITY]
            .iter()
            .filter_map(|s| tr(Friction, Sine, &format!("C {s}")).map(|t| (short_label(s).to_string(), t.relative_span)))
            .collect();
        let mt = tr(Friction, Sine, &format!("C {MOTOR_TORQUE}"));
        let cr = tr(Friction, Sine, &format!("C {CURRENT_REFERENCE}"));
        if let (Some(mt), Some(cr)) = (mt, cr) {
            let kin_ok = kin.iter().all(|(_, s)| *s <= 0.01);
            let mov = |t: &TrendRow| t.trend == Trend::Decreasing && t.relative_span > 0.01;
            let ok = kin_ok && mov(mt) && mov(cr);
            out.push(fin("F7", "Sine: only motor torque and reference current C move with friction (monotonic decrease); others vary <= 1 %",
                format!("relative spans: {}; motor torque {} ({}), reference current {} ({})",
                    kin.iter().map(|(n, s)| format!("{n} {:.2} %", 100.0 * s)).collect::<Vec<_>>().join(", "),
                    seq(mt), mt.trend.label(), seq(cr), cr.trend.label()),
                Some(ok),
                if ok { "the position loop follows the small sine in both models; the EMA needs more torque (and current) to overcome friction".into() }
                else {
                    let big: Vec<String> = kin.iter().filter(|(_, s)| *s > 0.01).map(|(n, s)| format!("{n} ({:.1} %)", 100.0 * s)).collect();
                    if !big.is_empty() && mov(mt) && mov(cr) {
                        format!("motor torque and reference current do fall monotonically, but {} also move by more than 1 %: with the 0.001 rad sine the motion is small and friction (up to {} x nominal here) delays the reversals of the surface, which changes its velocity waveform against the frictionless monitor", big.join(", "), f3(*mt.levels.last().unwrap()))
                    } else {
                        "motor torque or reference current C is not monotonic decreasing with friction".into()
                    }
                }));
        }
    }
    // F7b: sine, backlash acts like friction on motor torque and reference current
    if let (Some(mt), Some(cr), Some(fmt)) = (tr(Backlash, Sine, &format!("C {MOTOR_TORQUE}")), tr(Backlash, Sine, &format!("C {CURRENT_REFERENCE}")), tr(Friction, Sine, &format!("C {MOTOR_TORQUE}"))) {
        let ok = mt.trend == Trend::Decreasing && cr.trend == Trend::Decreasing;
        let weaker = mt.relative_span < fmt.relative_span;
        out.push(fin("F7b", "Sine: backlash gives the same monotonic decrease of motor torque and reference current C as friction, less marked",
            format!("backlash {}: motor torque {} ({}), reference current {} ({}); span {:.1} % against {:.1} % for friction", seq_levels(mt), seq(mt), mt.trend.label(), seq(cr), cr.trend.label(), 100.0 * mt.relative_span, 100.0 * fmt.relative_span),
            Some(ok && weaker),
            if ok && weaker { "same direction as friction, smaller effect over the FMU's ranges".into() }
            else if ok { format!("the trends are monotonic decreasing as in the paper, but over this FMU's backlash range (up to {} rad, as large as the 0.001 rad sine amplitude) the effect is stronger than friction's, not weaker", f3(*mt.levels.last().unwrap())) }
            else { "motor torque or reference current C is not monotonic decreasing with backlash".into() }));
    }
    // F8: sine FFT shows only the command frequency
    {
        let rows: Vec<_> = r.single.iter().filter(|s| (s.fault == Friction || s.fault == Backlash) && s.command == Sine).collect();
        if !rows.is_empty() {
            let res = rows.iter().find_map(|s| s.run.user_lines.as_ref().map(|l| l.resolution)).unwrap_or(f64::NAN);
            let at_cmd = |l: &Option<crate::spectrum::Line>| l.map(|l| (l.freq - 20.0).abs() <= 1.5 * res).unwrap_or(false);
            let bad: Vec<String> = rows
                .iter()
                .filter(|s| !(at_cmd(&s.run.user_dominant) && at_cmd(&s.run.motor_dominant)))
                .map(|s| {
                    let d = |l: &Option<crate::spectrum::Line>| l.map(|l| format!("{:.0} Hz", l.freq)).unwrap_or("none".into());
                    format!("{} {} (user {}, motor {})", s.fault.key(), f3(s.level), d(&s.run.user_dominant), d(&s.run.motor_dominant))
                })
                .collect();
            let ok = bad.is_empty();
            out.push(fin("F8", "Sine: the FFT cannot detect friction or backlash, the command frequency prevails",
                format!("dominant line of the user- and motor-velocity spectra (resolution {} Hz) at the 20 Hz command for every friction and backlash level: {}", f3(res), if ok { "yes".to_string() } else { format!("no, at {}", bad.join(", ")) }), Some(ok),
                if ok { "the command frequency is the largest line at every level".into() } else { "in this model the position loop with that much free play falls into a limit cycle (user velocity oscillating at about 100-120 Hz, growing through the run, see the time responses of `ema-phm run --command sine --backlash 4e-4`), a line that is not a multiple of the command overtakes the 20 Hz line: backlash is visible in the user-velocity spectrum, unlike in the paper; the motor-velocity spectrum keeps its 20 Hz line".into() }));
        }
    }
    // F9: coil short, f/3 and 2f/3, f/3 dominant above 0.02
    if let (Some(s3), Some(s23)) = (tr(CoilShort, Ramp, "motor f_M/3 amp"), tr(CoilShort, Ramp, "motor 2f_M/3 amp")) {
        let rise = s3.values.last() > s3.values.first() && s23.values.last() > s23.values.first();
        let (lv, dom) = dominance(r, CoilShort, "f_M/3", &["f_M/6", "f_M/2", "2f_M/3"], 0.02);
        let dom_ok = !dom.is_empty() && dom.iter().all(|d| *d);
        out.push(fin("F9a", "Coil short brings the f_M/3 and 2 f_M/3 sub-harmonics (monotonic)",
            format!("f_M/3: {} ({}); 2f_M/3: {} ({}) over coil short {}", seq(s3), s3.trend.label(), seq(s23), s23.trend.label(), seq_levels(s3)),
            Some(rise && s3.trend == Trend::Increasing),
            if rise { "the weaker phase lowers the torque in the two of six commutation sectors per electrical period where it conducts: ripple at 2 f_e = f_M/3 and its multiple 2 f_M/3".into() } else { "the sub-harmonics do not rise".into() }));
        out.push(fin("F9b", "Coil short: f_M/3 is the dominant sub-harmonic above a 0.02 fault ratio",
            format!("f_M/3 largest of the sub-harmonics at levels {}: {}", lv.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", "), dom.iter().map(|d| if *d { "yes" } else { "no" }).collect::<Vec<_>>().join(", ")),
            Some(dom_ok), if dom_ok { "as in the paper's Fig. 13".into() } else { "f_M/3 is not the largest sub-harmonic at every level above 0.02".into() }));
    }
    // F10: eccentricity f/6, f/2, f/6 dominant above 1 %
    if let (Some(s6), Some(s2)) = (tr(Eccentricity, Ramp, "motor f_M/6 amp"), tr(Eccentricity, Ramp, "motor f_M/2 amp")) {
        let rise = s6.values.last() > s6.values.first() && s2.values.last() > s2.values.first();
        let (lv, dom) = dominance(r, Eccentricity, "f_M/6", &["f_M/3", "f_M/2", "2f_M/3"], 0.01);
        let dom_ok = !dom.is_empty() && dom.iter().all(|d| *d);
        out.push(fin("F10a", "Eccentricity brings the f_M/6 and f_M/2 sub-harmonics (monotonic)",
            format!("f_M/6: {} ({}); f_M/2: {} ({}) over eccentricity {}", seq(s6), s6.trend.label(), seq(s2), s2.trend.label(), seq_levels(s6)),
            Some(rise && s6.trend == Trend::Increasing && s2.trend == Trend::Increasing),
            if rise && s6.trend == Trend::Increasing && s2.trend == Trend::Increasing { "k_e modulated by (1 + zeta cos theta_r) puts lines at f_M/6 and f_M/2, both growing with zeta".into() }
            else if rise && s6.trend == Trend::Increasing {
                let ratio = s6.values.last().unwrap() / s2.values.last().unwrap().max(1e-300);
                format!("f_M/6 grows monotonically, but f_M/2 only grows overall ({}): in this model it stays about {:.0} times smaller than f_M/6, a weak line whose amplitude does not follow the fault level step by step", s2.trend.label(), ratio)
            }
            else { "the sub-harmonics do not rise".into() }));
        out.push(fin("F10b", "Eccentricity: f_M/6 is the dominant sub-harmonic above 1 %",
            format!("f_M/6 largest of the sub-harmonics at levels {}: {}", lv.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", "), dom.iter().map(|d| if *d { "yes" } else { "no" }).collect::<Vec<_>>().join(", ")),
            Some(dom_ok), if dom_ok { "as in the paper's Fig. 14".into() } else { "f_M/6 is not the largest sub-harmonic at every level above 1 %".into() }));
    }
    // F11: sine, C ref current decreasing with coil short
    if let Some(t) = tr(CoilShort, Sine, &format!("C {CURRENT_REFERENCE}")) {
        let ok = t.trend == Trend::Decreasing;
        out.push(fin("F11", "Sine: C of reference current falls monotonically with coil short", format!("{} ({}, span {:.2} %)", seq(t), t.trend.label(), 100.0 * t.relative_span), Some(ok),
            if ok { "a shorted phase gives less torque per ampere: the loop asks for more current than the monitor".into() } else { format!("trend is {}", t.trend.label()) }));
    }
    // F12: ramp, only motor torque C monotonic for both BLDC faults
    {
        let mono: Vec<String> = [CoilShort, Eccentricity]
            .iter()
            .map(|&f| {
                let m: Vec<&str> = COMMON_OUTPUTS.iter().filter(|s| tr(f, Ramp, &format!("C {s}")).map(|t| t.trend.is_monotonic()).unwrap_or(false)).map(|s| short_label(s)).collect();
                format!("{}: {}", f.key(), if m.is_empty() { "none".to_string() } else { m.join(", ") })
            })
            .collect();
        let torque_mono = [CoilShort, Eccentricity].iter().all(|&f| tr(f, Ramp, &format!("C {MOTOR_TORQUE}")).map(|t| t.trend.is_monotonic()).unwrap_or(false));
        // "only": the other signals' C must be no usable precursor (not monotonic or span < 1 %)
        let others_usable: Vec<String> = [CoilShort, Eccentricity]
            .iter()
            .flat_map(|&f| COMMON_OUTPUTS.iter().filter(|s| **s != MOTOR_TORQUE).filter_map(move |s| tr(f, Ramp, &format!("C {s}")).filter(|t| t.usable_precursor).map(|t| format!("{} under {} ({:.1} %)", short_label(s), f.key(), 100.0 * t.relative_span))))
            .collect();
        let ok = torque_mono && others_usable.is_empty();
        out.push(fin("F12", "Ramp, BLDC faults: in terms of C, only motor torque shows monotonic trends for both faults", format!("monotonic C: {}", mono.join("; ")), Some(ok),
            if ok { "the torque ripple of the faulty motor is what the monitor cannot reproduce; the other C move by less than 1 %".into() }
            else if torque_mono { format!("motor torque C is monotonic for both faults, but so are other signals with a span of 1 % or more: {}; the BLDC faults lower the mean torque constant, so the saturated speed and with it the kinematic C change too", others_usable.join(", ")) }
            else { "motor torque C is not monotonic for both BLDC faults".into() }));
    }
    // F16: open-loop step, BLDC faults: monotonic but not significant
    {
        let mut all_mono = true;
        let mut max_span: f64 = 0.0;
        let mut desc = Vec::new();
        for f in [CoilShort, Eccentricity] {
            for s in COMMON_OUTPUTS {
                if let Some(t) = tr(f, OlStep, &format!("C {s}")) {
                    all_mono &= t.trend.is_monotonic() || t.trend == Trend::Constant;
                    max_span = max_span.max(t.relative_span);
                    if !t.trend.is_monotonic() {
                        desc.push(format!("{} / {} {}", short_label(s), f.key(), t.trend.label()));
                    }
                }
            }
        }
        let small = max_span < 0.1;
        out.push(fin("F16", "Open-loop step, BLDC faults: all C show monotonic trends, but the variations are too small for prognostics",
            format!("largest relative span {:.2} %; not monotonic: {}", 100.0 * max_span, if desc.is_empty() { "none".into() } else { desc.join(", ") }),
            Some(all_mono && small),
            if all_mono && small { "the open-loop response changes only slightly with the BLDC faults".into() }
            else if !all_mono { "some C are not monotonic with the BLDC fault under the open-loop step".into() }
            else { "some C vary by 10 % or more".into() }));
    }
    // F13: default maps usable
    if !r.default_maps.is_empty() {
        let ok = r.default_maps.iter().all(|m| m.quality.non_intersecting);
        let usable = r.default_maps.iter().all(|m| m.quality.usable);
        out.push(fin("F13", "Friction x coil short: the three maps (Figs. 15-17) have non-intersecting curves",
            r.default_maps.iter().map(|m| format!("{}: {}{}", m.param.label(), if m.quality.non_intersecting { "non-intersecting" } else { "curves intersect" }, if m.quality.usable { ", usable" } else { "" }.to_string() + &if m.quality.usable { String::new() } else { format!(", not usable ({})", m.quality.reason) })).collect::<Vec<_>>().join("; "),
            Some(ok), if usable { "all three maps pass every check".into() } else if ok { "the curves do not cross but a map fails a sensitivity check".into() } else { "at least one map has crossing curves in this model".into() }));
    }
    // F14: pair search
    if r.pairs.len() > 1 {
        let fc = r.pairs.iter().find(|p| p.g1 == Friction && p.g2 == CoilShort).map(|p| p.three_independent).unwrap_or(false);
        let ce = r.pairs.iter().find(|p| p.g1 == CoilShort && p.g2 == Eccentricity);
        let three: Vec<String> = r.pairs.iter().filter(|p| p.three_independent).map(|p| format!("{} x {}", p.g1.key(), p.g2.key())).collect();
        out.push(fin("F14a", "Friction x coil short has (at least) three independent usable maps", format!("pairs with three independent usable maps: {}", if three.is_empty() { "none".into() } else { three.join(", ") }), Some(fc),
            if fc { "usable maps exist under all three commands".into() } else { "fewer than three commands give a usable friction x coil map".into() }));
        if let Some(ce) = ce {
            let ok = ce.independent == 2;
            out.push(fin("F14b", "Coil short x eccentricity has only two employable maps", format!("{} usable candidate maps over {} independent commands", ce.usable.len(), ce.independent), Some(ok),
                if ok { "as in the paper".into() } else { "the number of independent usable maps differs from the paper's two".into() }));
        }
    }
    // F15: Fig. 18
    if let Some(f) = &r.fig18 {
        let id = &f.identification;
        let iv = |i: &crate::identify::Interval| match (i.low, i.high) {
            (Some(a), Some(b)) => format!("[{}, {}], estimate {}", f3(a), f3(b), f3(i.estimate)),
            _ => format!("empty, estimate {}", f3(i.estimate)),
        };
        let ok = f.friction_in_interval && f.coil_in_interval;
        let alt = &f.alternative;
        let alt_txt = format!("; with the dispersion read as 5 % of the curve separation: friction {}, coil {}", iv(&alt.g1), iv(&alt.g2));
        let ctl = &f.control;
        let alt_txt = format!("{alt_txt}; control case without eccentricity (friction 4, coil 0.04, eccentricity 0): friction {}, coil {}", iv(&ctl.g1), iv(&ctl.g2));
        out.push(fin("F15", "Fig. 18: friction 4 x nominal, coil short 4 %, eccentricity 0.05 identified within intervals that contain it",
            format!("friction factor {}; coil short {}{}", iv(&id.g1), iv(&id.g2), alt_txt), Some(ok),
            if ok { "the three maps intersect in a region containing the true levels; the eccentricity the maps do not model shifts P by less than the 5 % dispersion".into() }
            else if id.empty { "the three bands have no common point: the unmodelled eccentricity (or map non-linearity) shifts a parameter by more than its 5 % dispersion".into() }
            else { "the region misses the true level: a parameter is shifted by the unmodelled eccentricity".into() }));
    }
    out
}

fn seq_levels(t: &TrendRow) -> String {
    t.levels.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", ")
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

fn figure_trend(r: &StudyResults, f: FaultKind, c: StdCommand, path: &Path) -> Result<()> {
    let mut fig = Figure::new(&format!("C vs {} ({})", f.key(), c.label()), f.label(), "correlation coefficient C");
    for (k, s) in COMMON_OUTPUTS.iter().enumerate() {
        if let Some(t) = r.trend(f, c, &format!("C {s}")) {
            fig = fig.line_points(short_label(s), &t.levels, &t.values, k);
        }
    }
    fig.render_svg(path)
}

fn figure_lines(r: &StudyResults, f: FaultKind, path: &Path) -> Result<()> {
    let mut fig = Figure::new(&format!("motor velocity lines vs {} (ramp)", f.key()), f.label(), "line amplitude [rad/s]");
    fig.log_y = true;
    for (k, (n, _)) in LINE_NAMES.iter().enumerate() {
        if let Some(t) = r.trend(f, StdCommand::Ramp, &format!("motor {n} amp")) {
            fig = fig.line_points(n, &t.levels, &t.values, k);
        }
    }
    fig.render_svg(path)
}

/// Spectrum of `signal` over the steady part, EMA against monitor, with the seven lines marked;
/// false if the run has no steady part or no fundamental to mark.
pub fn spectrum_figure(sc: &crate::signals::Scenario, ema: &crate::signals::Trace, mon: &crate::signals::Trace, signal: &str, label: &str, path: &Path) -> Result<bool> {
    let Some(spec) = steady_spectrum(sc, ema, signal) else { return Ok(false) };
    let (guess, _) = crate::sweep::fundamental_guess(sc, ema, Default::default());
    let Some(lines) = spec.lines(guess) else { return Ok(false) };
    let f = lines.fundamental.freq;
    let mut fig = Figure::new(&format!("{} spectrum - {label} (resolution {} Hz)", short_label(signal), f3(spec.resolution)), "frequency [Hz]", "amplitude");
    fig = fig.line("EMA", &spec.freq, &spec.amp, 1);
    if let Some(ms) = steady_spectrum(sc, mon, signal) {
        fig = fig.line("monitor", &ms.freq, &ms.amp, 0);
    }
    fig.log_y = true;
    fig.x_range = Some((0.0, 3.4 * f));
    for (n, ratio) in LINE_NAMES {
        if f * ratio >= 2.0 * spec.resolution {
            fig.vlines.push((f * ratio, n.to_string()));
        }
    }
    fig.render_svg(path)?;
    Ok(true)
}

/// Write the study report folder.
pub fn write_study(r: &StudyResults, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let figs = out.join("figures");
    std::fs::create_dir_all(&figs)?;
    let scen = map_scenarios();
    let mut md = String::new();
    writeln!(md, "# EMA prognostics study: reproduction of sections 5 and 6\n")?;
    writeln!(md, "EMA FMU `{}`, monitor FMU `{}`. Every number below was computed by `ema-phm study` through FMI 2.0 Co-Simulation; the model was not tuned to the paper.\n", r.ema_fmu, r.monitor_fmu)?;
    writeln!(md, "Runs: {} FMU simulations in {:.1} s (monitor {:.1} s, single-fault sweeps {:.1} s, three-map campaign {:.1} s, pair search {:.1} s, Fig. 18 case {:.1} s).\n",
        r.timings.runs, r.timings.total_s, r.timings.monitor_s, r.timings.single_fault_s, r.timings.campaign_s, r.timings.pair_search_s, r.timings.fig18_s)?;
    writeln!(md, "## Method\n")?;
    writeln!(md, "- Commands (one time grid, communication step 2e-5 s, command fed through `command.position` every step): {}.", scen.iter().map(|s| format!("{} ({} s, steady part from {} s)", s.name, s.duration, s.steady_from)).collect::<Vec<_>>().join(", "))?;
    writeln!(md, "- C of eq. 2, C = int x_T x_M dt / int x_T^2 dt over the whole run (trapezoidal rule), x_T the EMA, x_M the monitor.")?;
    writeln!(md, "- Spectra: mean removed, Hann window, over the steady part; frequency resolution 1/T = {} Hz for the ramp. f_M is located within +-8 % of 2 p n f_wM (eq. 7, p = 4, n = 3, f_wM from the mean motor speed) or at the command frequency for the sine; the multiples and sub-harmonics within +-3 % of their ratio to the located f_M.",
        f3(1.0 / (scen[2].duration - scen[2].steady_from)))?;
    writeln!(md, "- Fault levels from the FMU's modelDescription: nominal = start value, range = min/max. {}.", r.ranges.iter().zip(&r.nominal).map(|((k, a, b), (_, n))| format!("{k}: nominal {}, range [{}, {}]", f3(*n), f3(*a), f3(*b))).collect::<Vec<_>>().join("; "))?;
    writeln!(md, "- A trend is monotonic if every step between successive levels has the same sign (steps below 2e-5 for C, below 0.5 % of the largest value for spectral amplitudes, count as no change). A usable precursor is monotonic with a relative span of at least 1 %; a spectral line must also reach 1 % of the nominal fundamental of its spectrum (lines below that are noise-floor).")?;
    writeln!(md, "- Fault maps: curves P = f(G1), one per G2 level; usable if the curves do not cross, every curve is monotonic in G1 and each fault moves P by at least {} over the map (the smallest change of C we count as measurable). Dispersion = 5 % of the map's largest variation (max - min of P over the map, our reading of the paper's \"maximum variation between the curves\"). Identification intersects the bands on a {}x{} grid with bilinear interpolation; the interval of each fault is the region's extent (widened by half a fine-grid cell); the point estimate minimises the sum of squared band-normalised residuals over the region.\n",
        r.config.min_map_sensitivity, r.config.identify_resolution, r.config.identify_resolution)?;

    // findings
    writeln!(md, "## Findings\n")?;
    writeln!(md, "| # | paper | this implementation | agrees | why |\n|---|---|---|---|---|")?;
    for f in &r.findings {
        let a = match f.agrees { Some(true) => "yes", Some(false) => "**no**", None => "n/a" };
        writeln!(md, "| {} | {} | {} | {} | {} |", f.id, md_escape(&f.paper), md_escape(&f.this_implementation), a, md_escape(&f.why))?;
    }
    let agree = r.findings.iter().filter(|f| f.agrees == Some(true)).count();
    writeln!(md, "\n{} of {} findings agree.\n", agree, r.findings.len())?;

    // time responses
    writeln!(md, "## Time responses, EMA against monitor\n")?;
    for (ci, sc) in scen.iter().enumerate() {
        for (label, _, tr) in r.traces.iter().filter(|(l, s, _)| *s == ci && (l.starts_with("nominal") || l.starts_with("fig18"))) {
            for sig in [USER_POSITION, MOTOR_VELOCITY, MOTOR_TORQUE, CURRENT_REFERENCE] {
                let name = format!("time_{}_{}_{}.svg", label.replace(' ', "_"), sc.name, sig.replace('.', "_"));
                let (Some(e), Some(m)) = (tr.get(sig), r.monitors[ci].get(sig)) else { continue };
                Figure::new(&format!("{} - {} ({})", short_label(sig), label, sc.name), "time [s]", sig)
                    .line("EMA", &tr.time, e, 1)
                    .line("monitor", &r.monitors[ci].time, m, 0)
                    .render_svg(&figs.join(&name))?;
                writeln!(md, "![{label} {sig}](figures/{name})")?;
            }
        }
    }
    // spectra
    writeln!(md, "\n## Spectra (ramp, motor velocity, harmonics marked)\n")?;
    let ri = 2usize;
    for (label, _, tr) in r.traces.iter().filter(|(_, s, _)| *s == ri) {
        let name = format!("spectrum_{}.svg", label.replace(' ', "_"));
        if spectrum_figure(&scen[ri], tr, &r.monitors[ri], MOTOR_VELOCITY, label, &figs.join(&name))? {
            writeln!(md, "![{label}](figures/{name})")?;
        }
    }
    // single-fault trends
    writeln!(md, "\n## Single-fault study\n")?;
    for f in FaultKind::ALL {
        writeln!(md, "### {}\n", f.key())?;
        for c in StdCommand::MAP_COMMANDS {
            let name = format!("trend_{}_{}.svg", f.key(), c.name());
            figure_trend(r, f, c, &figs.join(&name))?;
            writeln!(md, "![C vs {} {}](figures/{name})", f.key(), c.name())?;
        }
        let name = format!("lines_{}_ramp.svg", f.key());
        figure_lines(r, f, &figs.join(&name))?;
        writeln!(md, "![lines vs {}](figures/{name})\n", f.key())?;
        writeln!(md, "| command | quantity | values over levels {} | trend | rel. span |\n|---|---|---|---|---|",
            r.trend(f, StdCommand::Sine, &format!("C {USER_POSITION}")).map(seq_levels).unwrap_or_default())?;
        for t in r.trends.iter().filter(|t| t.fault == f) {
            writeln!(md, "| {} | {} | {} | {} | {:.2} % |", t.command.name(), t.quantity, seq(t), t.trend.label(), 100.0 * t.relative_span)?;
        }
        writeln!(md, "\nUsable precursors of {} (monotonic, span >= 1 %, spectral lines above 1 % of the nominal fundamental), best first: {}\n", f.key(),
            r.rankings.get(f.key()).map(|v| if v.is_empty() { "none".to_string() } else { v.iter().take(8).map(|t| format!("{} / {} ({:.1} %, {})", t.quantity, t.command.name(), 100.0 * t.relative_span, t.trend.label())).collect::<Vec<_>>().join("; ") }).unwrap_or_default())?;
    }
    // fault maps
    writeln!(md, "## Fault maps: friction x coil short\n")?;
    let fig18 = r.fig18.as_ref();
    for (k, m) in r.default_maps.iter().enumerate() {
        let name = format!("map_{}.svg", k + 1);
        let mut fig = Figure::new(&format!("fault map {}: {}", k + 1, m.param.label()), FaultKind::Friction.label(), &m.param.label());
        for (j, lv) in m.map.g2_levels.iter().enumerate() {
            fig = fig.line_points(&format!("coil short {}", f3(*lv)), &m.map.g1_levels, &m.map.values[j], j);
        }
        if let Some(f) = fig18 {
            let st = &f.identification.stages[k];
            fig.hband = Some((st.measured - st.dispersion, st.measured + st.dispersion, "measured P +- 5 %".into()));
            if let (Some(a), Some(b)) = (f.identification.g1.low, f.identification.g1.high) {
                fig.vband = Some((a, b, "identified friction interval".into()));
            }
            fig.crosses.push((r.config.fig18_friction, st.measured, " X (Fig. 18 case)".into()));
        }
        fig.render_svg(&figs.join(&name))?;
        writeln!(md, "![map {}](figures/{name})\n", k + 1)?;
        writeln!(md, "{}: non-intersecting {}, monotonic in friction {}, spread {}, usable {}{}\n", m.param.label(), m.quality.non_intersecting, m.quality.monotonic_g1, f3(m.quality.spread), m.quality.usable,
            if m.quality.reason.is_empty() { String::new() } else { format!(" ({})", m.quality.reason) })?;
    }
    if let Some(f) = fig18 {
        let id = &f.identification;
        // identified region in the (friction, coil) plane
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (j, row) in id.mask.iter().enumerate() {
            for (i, ok) in row.chars().map(|c| c == '1').enumerate() {
                if ok && (i % 4 == 0) && (j % 4 == 0) {
                    xs.push(id.grid_g1[i]);
                    ys.push(id.grid_g2[j]);
                }
            }
        }
        let mut fig = Figure::new("identified region (friction x coil short)", FaultKind::Friction.label(), FaultKind::CoilShort.label());
        fig = fig.scatter("feasible region (every 4th grid point)", &xs, &ys, 2);
        fig.x_range = Some((id.grid_g1[0], *id.grid_g1.last().unwrap()));
        fig.crosses.push((r.config.fig18_friction, r.config.fig18_coil, " truth".into()));
        fig.crosses.push((id.g1.estimate, id.g2.estimate, " estimate".into()));
        fig.render_svg(&figs.join("identified_region.svg"))?;
        writeln!(md, "## Fig. 18 case: identification\n")?;
        writeln!(md, "Truth (not seen by the identification): {}. Measured: {}.\n", f.truth.iter().map(|(k, v)| format!("{k} = {}", f3(*v))).collect::<Vec<_>>().join(", "), f.measured.iter().map(|(k, v)| format!("{k} = {:.6}", v)).collect::<Vec<_>>().join(", "))?;
        writeln!(md, "| after map | P measured | dispersion | friction interval | coil interval | area left |\n|---|---|---|---|---|---|")?;
        for s in &id.stages {
            let iv = |b: Option<(f64, f64)>| b.map(|(a, b)| format!("[{}, {}]", f3(a), f3(b))).unwrap_or("empty".into());
            writeln!(md, "| {} | {:.6} | {:.2e} | {} | {} | {:.1} % |", s.parameter, s.measured, s.dispersion, iv(s.g1), iv(s.g2), 100.0 * s.area_fraction)?;
        }
        writeln!(md, "\nResult: friction factor {:?} (estimate {}), coil short {:?} (estimate {}), region empty: {}. True values inside: friction {}, coil {}.\n",
            (id.g1.low, id.g1.high), f3(id.g1.estimate), (id.g2.low, id.g2.high), f3(id.g2.estimate), id.empty, f.friction_in_interval, f.coil_in_interval)?;
        writeln!(md, "![identified region](figures/identified_region.svg)\n")?;
    }
    writeln!(md, "## All friction x coil short candidate maps\n\n| parameter | non-intersecting | monotonic in G1 | spread | usable | reason |\n|---|---|---|---|---|---|")?;
    for m in &r.friction_coil_candidates {
        writeln!(md, "| {} | {} | {} | {} | {} | {} |", m.param.label(), m.quality.non_intersecting, m.quality.monotonic_g1, f3(m.quality.spread), m.quality.usable, md_escape(&m.quality.reason))?;
    }
    writeln!(md, "\n## Pair search: usable maps per fault pair\n\n| G1 | G2 | usable maps | independent commands | three independent |\n|---|---|---|---|---|")?;
    for p in &r.pairs {
        writeln!(md, "| {} | {} | {} | {} | {} |", p.g1.key(), p.g2.key(), if p.usable.is_empty() { "none".into() } else { p.usable.join(", ") }, p.independent, p.three_independent)?;
    }
    std::fs::write(out.join("index.html"), markdown_to_html(&md, "EMA prognostics study"))?;
    std::fs::write(out.join("report.md"), md)?;

    // JSON
    std::fs::write(out.join("study.json"), serde_json::to_string_pretty(r)?)?;
    // CSV: single-fault sweeps
    let mut w = csv::Writer::from_path(out.join("single_fault.csv"))?;
    let qs = crate::study::quantity_names();
    let mut h = vec!["fault".to_string(), "level".into(), "command".into()];
    h.extend(qs.iter().cloned());
    w.write_record(&h)?;
    for s in &r.single {
        let mut rec = vec![s.fault.key().to_string(), format!("{}", s.level), s.command.name().into()];
        rec.extend(qs.iter().map(|q| format!("{}", crate::study::quantity(&s.run, q))));
        w.write_record(&rec)?;
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("trends.csv"))?;
    w.write_record(["fault", "command", "quantity", "trend", "relative_span", "usable_precursor", "levels", "values"])?;
    for t in &r.trends {
        w.write_record([t.fault.key().to_string(), t.command.name().into(), t.quantity.clone(), t.trend.label().into(), format!("{}", t.relative_span), format!("{}", t.usable_precursor),
            t.levels.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" "), t.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ")])?;
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("fault_maps.csv"))?;
    w.write_record(["parameter", "g1", "g1_level", "g2", "g2_level", "value"])?;
    for m in &r.friction_coil_candidates {
        for (j, b) in m.map.g2_levels.iter().enumerate() {
            for (i, a) in m.map.g1_levels.iter().enumerate() {
                w.write_record([m.param.label(), m.map.g1.clone(), a.to_string(), m.map.g2.clone(), b.to_string(), m.map.values[j][i].to_string()])?;
            }
        }
    }
    w.flush()?;
    let mut w = csv::Writer::from_path(out.join("findings.csv"))?;
    w.write_record(["id", "paper", "this_implementation", "agrees", "why"])?;
    for f in &r.findings {
        w.write_record([f.id.clone(), f.paper.clone(), f.this_implementation.clone(), f.agrees.map(|a| a.to_string()).unwrap_or("n/a".into()), f.why.clone()])?;
    }
    w.flush()?;
    Ok(())
}

/// Findings table as plain text for the terminal.
pub fn findings_text(r: &StudyResults) -> String {
    let mut s = String::new();
    for f in &r.findings {
        let a = match f.agrees { Some(true) => "agrees", Some(false) => "DISAGREES", None => "n/a" };
        let _ = writeln!(s, "{:<5} {:<10} {}\n      -> {}", f.id, a, f.paper, f.this_implementation);
    }
    s
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Inline markdown of our own reports: `code`, **bold**, images.
fn html_inline(s: &str) -> String {
    let mut out = String::new();
    let e = html_escape(s);
    let mut code = false;
    let mut bold = false;
    let mut rest = e.as_str();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = r;
        } else if let Some(r) = rest.strip_prefix("**") {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest = r;
        } else if let Some(r) = rest.strip_prefix("\\|") {
            out.push('|');
            rest = r;
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Split a markdown table row on unescaped pipes.
fn table_cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    let mut cells = Vec::new();
    let mut cur = String::new();
    let mut prev = ' ';
    for c in inner.chars() {
        if c == '|' && prev != '\\' {
            cells.push(cur.trim().to_string());
            cur.clear();
        } else {
            cur.push(c);
        }
        prev = c;
    }
    cells.push(cur.trim().to_string());
    cells
}

/// Render the markdown this module writes (headings, lists, tables, images, code blocks,
/// paragraphs) as a standalone HTML page.
pub fn markdown_to_html(md: &str, title: &str) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title><style>body{{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}}table{{border-collapse:collapse;font-size:0.85em}}td,th{{border:1px solid #bbb;padding:3px 6px;vertical-align:top}}img{{max-width:100%}}code{{background:#f3f3f3}}pre{{background:#f3f3f3;padding:0.5em;overflow-x:auto}}</style></head><body>\n",
        html_escape(title)
    );
    let mut in_table = false;
    let mut in_list = false;
    let mut in_code = false;
    let mut header_row = false;
    for line in md.lines() {
        if line.starts_with("```") {
            h.push_str(if in_code { "</pre>\n" } else { "<pre>" });
            in_code = !in_code;
            continue;
        }
        if in_code {
            h.push_str(&html_escape(line));
            h.push('\n');
            continue;
        }
        let is_table = line.starts_with('|');
        if in_table && !is_table {
            h.push_str("</table>\n");
            in_table = false;
        }
        let is_list = line.starts_with("- ");
        if in_list && !is_list {
            h.push_str("</ul>\n");
            in_list = false;
        }
        if is_table {
            let cells = table_cells(line);
            if cells.iter().all(|c| c.chars().all(|ch| ch == '-' || ch == ':') && !c.is_empty()) {
                continue;
            }
            if !in_table {
                h.push_str("<table>\n");
                in_table = true;
                header_row = true;
            }
            let tag = if header_row { "th" } else { "td" };
            header_row = false;
            h.push_str("<tr>");
            for c in cells {
                h.push_str(&format!("<{tag}>{}</{tag}>", html_inline(&c)));
            }
            h.push_str("</tr>\n");
        } else if let Some(t) = line.strip_prefix("### ") {
            h.push_str(&format!("<h3>{}</h3>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("## ") {
            h.push_str(&format!("<h2>{}</h2>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("# ") {
            h.push_str(&format!("<h1>{}</h1>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("- ") {
            if !in_list {
                h.push_str("<ul>\n");
                in_list = true;
            }
            h.push_str(&format!("<li>{}</li>\n", html_inline(t)));
        } else if line.starts_with("![") {
            if let (Some(a), Some(b)) = (line.find("]("), line.rfind(')')) {
                let alt = &line[2..a];
                let src = &line[a + 2..b];
                h.push_str(&format!("<img src=\"{}\" alt=\"{}\">\n", html_escape(src), html_escape(alt)));
            }
        } else if !line.trim().is_empty() {
            h.push_str(&format!("<p>{}</p>\n", html_inline(line)));
        }
    }
    if in_table {
        h.push_str("</table>\n");
    }
    if in_list {
        h.push_str("</ul>\n");
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_of_our_markdown() {
        let md = "# T\n\n- a `x`\n\n| a | b \\| c |\n|---|---|\n| 1 | **2** |\n\n![f](figures/f.svg)\n```\nA < B\n```\n";
        let h = markdown_to_html(md, "t");
        assert!(h.contains("<h1>T</h1>") && h.contains("<li>a <code>x</code></li>"));
        assert!(h.contains("<th>b | c</th>") && h.contains("<td><b>2</b></td>"));
        assert!(h.contains("<img src=\"figures/f.svg\"") && h.contains("A &lt; B"));
    }
}
