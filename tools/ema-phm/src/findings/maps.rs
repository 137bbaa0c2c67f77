//! Findings on the fault maps (F13-F15): the default maps, the pair search and the Fig. 18
//! identification.

use crate::faults::FaultKind::*;
use crate::format::f3;
use crate::precursors::Quantity as Q;
use crate::results::{Finding, StudyResults};

/// F13: the three default maps have non-intersecting curves; a crossing is given with its
/// depth against the noise threshold of its parameter (a crossing within the noise is not
/// told from none, but is still reported as one).
pub(super) fn f13_default_maps(r: &StudyResults, out: &mut Vec<Finding>) {
    if r.default_maps.is_empty() {
        return;
    }
    let ok = r.default_maps.iter().all(|m| m.quality.non_intersecting);
    let usable = r.default_maps.iter().all(|m| m.quality.usable);
    let describe = |m: &crate::campaign::MapResult| {
        let state = if m.quality.non_intersecting {
            "non-intersecting".to_string()
        } else {
            let signal = crate::signals::COMMON_OUTPUTS.iter().find(|s| **s == m.param.signal);
            let noise = signal.map_or(f64::NAN, |s| r.noise_floor.threshold(m.param.command, Q::C(s)));
            format!(
                "curves intersect by {} ({:.1} % of the map's spread {}; noise threshold {})",
                f3(m.map.crossing_depth()),
                100.0 * m.map.crossing_depth() / m.quality.spread.max(1e-300),
                f3(m.quality.spread),
                f3(noise)
            )
        };
        let use_txt =
            if m.quality.usable { ", usable".to_string() } else { format!(", not usable ({})", m.quality.reason) };
        format!("{}: {state}{use_txt}", m.param.label())
    };
    out.push(Finding::new(
        "F13",
        "Friction x coil short: the three maps (Figs. 15-17) have non-intersecting curves",
        r.default_maps.iter().map(describe).collect::<Vec<_>>().join("; "),
        Some(ok),
        if usable {
            "all three maps pass every check".into()
        } else if ok {
            "the curves do not cross but a map fails a sensitivity check".into()
        } else {
            "a map's curves cross in this model, by more than the noise where the depth exceeds the threshold: \
            with the per-phase coil model (the short lowers R, L and K_e of the phase, the shorted turns' loop \
            brakes the motor) C of the user velocity under the ramp is not smooth in the short but jumps where \
            the ramp's ripple changes pattern, at a short that moves with friction (measured: from 1.027 to 1.045 \
            between shorts 0.022 and 0.023 at friction 4, from 1.011 to 1.015 between 0.025 and 0.026 at \
            friction 2), so the curves of neighbouring shorts swap order; the previous coil model gave curves \
            that did not cross (baseline.json)"
                .into()
        },
    ));
}

/// F14a, F14b: three independent maps for friction x coil short, two for coil x eccentricity.
pub(super) fn f14_pair_search(r: &StudyResults, out: &mut Vec<Finding>) {
    // F14: pair search
    if r.pairs.len() > 1 {
        let fc = r
            .pairs
            .iter()
            .find(|p| p.g1 == Friction && p.g2 == CoilShort)
            .map(|p| p.three_independent)
            .unwrap_or(false);
        let ce = r.pairs.iter().find(|p| p.g1 == CoilShort && p.g2 == Eccentricity);
        let three: Vec<String> = r
            .pairs
            .iter()
            .filter(|p| p.three_independent)
            .map(|p| format!("{} x {}", p.g1.key(), p.g2.key()))
            .collect();
        out.push(Finding::new(
            "F14a",
            "Friction x coil short has (at least) three independent usable maps",
            format!(
                "pairs with three independent usable maps: {}",
                if three.is_empty() { "none".into() } else { three.join(", ") }
            ),
            Some(fc),
            if fc {
                "usable maps exist under all three commands".into()
            } else {
                "fewer than three commands give a usable friction x coil map: the ramp's user-velocity map crosses \
                with the per-phase coil model (F13)"
                    .into()
            },
        ));
        if let Some(ce) = ce {
            let ok = ce.independent == 2;
            out.push(Finding::new(
                "F14b",
                "Coil short x eccentricity has only two employable maps",
                format!("{} usable candidate maps over {} independent commands", ce.usable.len(), ce.independent),
                Some(ok),
                if ok {
                    "as in the paper".into()
                } else {
                    "the number of independent usable maps differs from the paper's two".into()
                },
            ));
        }
    }
}

/// F15: the Fig. 18 case is identified within intervals that contain it.
pub(super) fn f15_fig18(r: &StudyResults, out: &mut Vec<Finding>) {
    // F15: Fig. 18
    if let Some(f) = &r.fig18 {
        let id = &f.identification;
        let iv = |i: &crate::identify::Interval| match (i.low, i.high) {
            (Some(a), Some(b)) => format!("[{}, {}], estimate {}", f3(a), f3(b), f3(i.estimate)),
            _ => format!("empty, estimate {}", f3(i.estimate)),
        };
        let ok = f.friction_in_interval && f.coil_in_interval;
        let alt = &f.alternative;
        let alt_txt = format!(
            "; with the dispersion read as 5 % of the curve separation: friction {}, coil {}",
            iv(&alt.g1),
            iv(&alt.g2)
        );
        let ctl = &f.control;
        let alt_txt = format!(
            "{alt_txt}; control case without eccentricity (friction 4, coil \
            0.04, eccentricity 0): friction {}, coil {}",
            iv(&ctl.g1),
            iv(&ctl.g2)
        );
        out.push(Finding::new(
            "F15",
            "Fig. 18: friction 4 x nominal, coil short 4 %, eccentricity \
            0.05 identified within intervals that contain it",
            format!("friction factor {}; coil short {}{}", iv(&id.g1), iv(&id.g2), alt_txt),
            Some(ok),
            if ok {
                "the three maps intersect in a region containing the true \
                levels; the eccentricity the maps do not model shifts P by less \
                than the 5 % dispersion"
                    .into()
            } else if id.empty {
                "the three bands have no common point: the unmodelled \
                eccentricity (or map non-linearity) shifts a parameter by more \
                than its 5 % dispersion"
                    .into()
            } else {
                "the region misses the true level: a parameter is shifted by the unmodelled eccentricity".into()
            },
        ));
    }
}
