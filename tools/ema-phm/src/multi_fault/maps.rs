//! The three-fault maps: the fault sets of the nodes, their runs (features in parallel), the
//! maps of each shorted phase and the error model (noise, interpolation, unmodelled backlash).

use anyhow::{anyhow, Result};
use phm::estimate::{Axis, ErrorModel, Feature, FeatureMaps};

use super::validation::draw_cases;
use super::{
    features, MultiFaultConfig, MultiFaultMaps, SensorNoise, BACKLASH, CHECK_SEEDS, ECCENTRICITY, FEATURES, FRICTION,
    NODE_SEEDS, PHASES, RERUN_SEEDS,
};
use crate::levels::nominal_faults;
use crate::scenario::map_scenarios;
use crate::sweep::{run_pool, Pair};
use crate::trace::Trace;

/// A fault set: the nominal faults with friction, a short in `phase` and eccentricity set.
pub(super) fn fault_set(
    nominal: &[(String, f64)],
    phase: usize,
    x: [f64; 3],
    extra: &[(String, f64)],
) -> Vec<(String, f64)> {
    let mut set: Vec<(String, f64)> = nominal.to_vec();
    let mut put = |n: &str, v: f64| match set.iter_mut().find(|(m, _)| m == n) {
        Some(p) => p.1 = v,
        None => set.push((n.to_string(), v)),
    };
    put(FRICTION, x[0]);
    put(PHASES[phase].1, x[1]);
    put(ECCENTRICITY, x[2]);
    for (n, v) in extra {
        put(n, *v);
    }
    set
}

/// The features of several fault sets (one task per set: its three runs), in parallel.
pub(super) fn run_cases(
    pair: &Pair,
    monitors: &[Trace],
    sets: &[Vec<(String, f64)>],
    label: &str,
) -> Result<Vec<Vec<f64>>> {
    let scenarios = map_scenarios();
    for set in sets {
        for (n, v) in set {
            pair.ema.check_value(n, *v)?;
        }
    }
    let outs = pair.ema_outputs();
    run_pool(pair, sets.len(), label, |w, i| {
        let traces = scenarios.iter().map(|sc| w.ema.simulate(sc, &sets[i], &outs)).collect::<Result<Vec<_>>>()?;
        features(&scenarios, &traces, monitors, pair.motor)
    })
}

pub(super) fn nominal(pair: &Pair) -> Result<Vec<(String, f64)>> {
    Ok(nominal_faults(pair)?.into_iter().map(|(f, v)| (f.var().to_string(), v)).collect())
}

/// Build the maps of the three phases (the coil-short-free nodes are run once and shared) and
/// the error model. `monitors` are the monitor's runs of `map_scenarios`.
pub fn build_maps(pair: &Pair, monitors: &[Trace], cfg: &MultiFaultConfig) -> Result<MultiFaultMaps> {
    let nom = nominal(pair)?;
    let axes = |phase: usize| {
        vec![
            Axis { name: FRICTION.into(), levels: cfg.friction_levels.clone() },
            Axis { name: PHASES[phase].1.into(), levels: cfg.coil_levels.clone() },
            Axis { name: ECCENTRICITY.into(), levels: cfg.eccentricity_levels.clone() },
        ]
    };
    let probe = FeatureMaps::new(axes(0), vec![]).map_err(|e| anyhow!("fault-map grid: {e}"))?;
    // nodes to run: every node for phase a, the nodes with a short for phases b and c
    let mut sets = Vec::new();
    let mut slot = vec![vec![usize::MAX; probe.nodes()]; 3];
    for (phase, slots) in slot.iter_mut().enumerate() {
        for (flat, s) in slots.iter_mut().enumerate() {
            let x = probe.node(flat);
            if phase > 0 && x[1] == 0.0 {
                continue;
            }
            *s = sets.len();
            // each node its own noise draw: the maps are the noisy actuator's features
            let noise = cfg.noise.params(NODE_SEEDS + sets.len() as u32);
            sets.push(fault_set(&nom, phase, [x[0], x[1], x[2]], &noise));
        }
    }
    let values = run_cases(pair, monitors, &sets, "three-fault maps")?;
    let phases = (0..3)
        .map(|phase| {
            let pick = |flat: usize| if slot[phase][flat] == usize::MAX { slot[0][flat] } else { slot[phase][flat] };
            let features = FEATURES
                .iter()
                .enumerate()
                .map(|(i, name)| Feature {
                    name: name.to_string(),
                    values: (0..probe.nodes()).map(|flat| values[pick(flat)][i]).collect(),
                })
                .collect();
            let maps = FeatureMaps::new(axes(phase), features).map_err(|e| anyhow!("three-fault maps: {e}"))?;
            Ok(FeatureMaps { interpolation: cfg.interpolation, ..maps })
        })
        .collect::<Result<Vec<_>>>()?;
    let (errors, error_runs) = error_model(pair, monitors, cfg, &nom, &phases)?;
    Ok(MultiFaultMaps { phases, errors, runs: 3 * (sets.len() + error_runs) })
}

/// Noise: the standard deviation of each feature over reruns at `noise_case` with other
/// noise seeds. Interpolation: the largest miss of the maps at random points between the
/// nodes (run with noise, like the nodes). Unmodelled: the change of each feature when the
/// backlash goes from nominal to `tolerated_backlash`.
fn error_model(
    pair: &Pair,
    monitors: &[Trace],
    cfg: &MultiFaultConfig,
    nom: &[(String, f64)],
    maps: &[FeatureMaps],
) -> Result<(ErrorModel, usize)> {
    let x = cfg.noise_case;
    let mut sets: Vec<Vec<(String, f64)>> =
        vec![fault_set(nom, 0, x, &[]), fault_set(nom, 0, x, &[(BACKLASH.to_string(), cfg.tolerated_backlash)])];
    let noisy = cfg.noise != SensorNoise::NONE && cfg.noise_reruns >= 2;
    if noisy {
        sets.extend((0..cfg.noise_reruns).map(|k| fault_set(nom, 0, x, &cfg.noise.params(RERUN_SEEDS + k as u32))));
    }
    let v = run_cases(pair, monitors, &sets, "error model")?;
    let nf = FEATURES.len();
    let noise = (0..nf)
        .map(|i| {
            if !noisy {
                return 0.0;
            }
            let xs: Vec<f64> = v[2..].iter().map(|r| r[i]).collect();
            let m = xs.iter().sum::<f64>() / xs.len() as f64;
            (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
        })
        .collect();
    // the maps' miss at noise-free points between the nodes (seed apart from the validation's)
    let checks = draw_cases(cfg, cfg.interpolation_checks, cfg.validation_seed ^ 0x5eed);
    let check_sets: Vec<_> =
        checks.iter().map(|(x, p, k)| fault_set(nom, *p, *x, &cfg.noise.params(CHECK_SEEDS + k))).collect();
    let at_checks = run_cases(pair, monitors, &check_sets, "interpolation checks")?;
    // the largest miss, not the rms: the misses are heavy-tailed (largest where a feature
    // bends most), and a band that holds only on average would not hold where it matters
    let interpolation = (0..nf)
        .map(|i| {
            checks.iter().zip(&at_checks).map(|((x, p, _), v)| (v[i] - maps[*p].eval(i, x)).abs()).fold(0.0, f64::max)
        })
        .collect();
    let unmodelled = (0..nf).map(|i| (v[1][i] - v[0][i]).abs()).collect();
    Ok((ErrorModel { noise, interpolation, unmodelled }, sets.len() + check_sets.len()))
}
