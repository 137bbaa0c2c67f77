//! The off-grid validation of the three-fault identification (random cases between the nodes,
//! measured with noise) and the study's three-fault phase.

use anyhow::Result;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::maps::{fault_set, nominal, run_cases};
use super::{
    build_maps, identify, measure, MultiFaultConfig, MultiFaultMaps, MultiFaultResult, SensorNoise, CASE_SEED,
    ECCENTRICITY, FEATURES, FRICTION, PHASES, VALIDATION_SEEDS,
};
use crate::sweep::Pair;
use crate::trace::Trace;
use phm::estimate::ErrorModel;

/// One case of the off-grid validation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ValidationCase {
    pub friction: f64,
    pub coil_phase: String,
    pub coil_short: f64,
    pub eccentricity: f64,
    pub noise_seed: u32,
    pub result: MultiFaultResult,
    /// the three truths inside their intervals
    pub inside: bool,
}

/// The validation's figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Validation {
    pub noise: SensorNoise,
    pub cases: Vec<ValidationCase>,
    /// fraction of cases with every truth inside its interval
    pub coverage: f64,
    /// largest point-estimate error as a fraction of each fault's range
    pub max_error_friction: f64,
    pub max_error_coil: f64,
    pub max_error_eccentricity: f64,
    /// cases with a short above 0.02, and how many of them got the phase right
    pub phase_cases: usize,
    pub phase_right: usize,
    /// cases flagged inconsistent (the maps could not explain them)
    pub inconsistent: usize,
}

/// First and last level of an axis.
fn span(levels: &[f64]) -> (f64, f64) {
    (levels[0], levels[levels.len() - 1])
}

/// `n` points drawn uniformly in the maps' domain, none within 0.1 % of the range of a node
/// level on any axis, each with a phase and a noise seed.
pub(super) fn draw_cases(cfg: &MultiFaultConfig, n: usize, seed: u64) -> Vec<([f64; 3], usize, u32)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let axes = [&cfg.friction_levels, &cfg.coil_levels, &cfg.eccentricity_levels];
    let off_node = |v: f64, levels: &[f64]| {
        let (a, b) = span(levels);
        levels.iter().all(|l| (v - l).abs() > 1e-3 * (b - a))
    };
    let mut drawn = Vec::new();
    while drawn.len() < n {
        let x = axes.map(|l| {
            let (a, b) = span(l);
            rng.random_range(a..b)
        });
        let phase = rng.random_range(0..3usize);
        if x.iter().zip(axes).all(|(&v, l)| off_node(v, l)) {
            drawn.push((x, phase, drawn.len() as u32));
        }
    }
    drawn
}

/// Random cases inside the maps' domain (never on a node), measured with noise and identified.
pub fn validate(pair: &Pair, monitors: &[Trace], maps: &MultiFaultMaps, cfg: &MultiFaultConfig) -> Result<Validation> {
    let (f, c, e) = (span(&cfg.friction_levels), span(&cfg.coil_levels), span(&cfg.eccentricity_levels));
    let drawn = draw_cases(cfg, cfg.validation_cases, cfg.validation_seed);
    let nom = nominal(pair)?;
    let sets: Vec<_> =
        drawn.iter().map(|(x, p, s)| fault_set(&nom, *p, *x, &cfg.noise.params(VALIDATION_SEEDS + s))).collect();
    let measured = run_cases(pair, monitors, &sets, "validation cases")?;
    let mut cases = Vec::new();
    for ((x, phase, seed), m) in drawn.iter().zip(&measured) {
        let result = identify(maps, m, &cfg.options)?;
        let inside =
            result.friction.contains(x[0]) && result.coil_short.contains(x[1]) && result.eccentricity.contains(x[2]);
        cases.push(ValidationCase {
            friction: x[0],
            coil_phase: PHASES[*phase].0.to_string(),
            coil_short: x[1],
            eccentricity: x[2],
            noise_seed: VALIDATION_SEEDS + seed,
            result,
            inside,
        });
    }
    let n = cases.len() as f64;
    let err = |g: &dyn Fn(&ValidationCase) -> f64, range: (f64, f64)| {
        cases.iter().map(|k| g(k) / (range.1 - range.0)).fold(0.0, f64::max)
    };
    let phase_cases: Vec<&ValidationCase> = cases.iter().filter(|k| k.coil_short > 0.02).collect();
    Ok(Validation {
        noise: cfg.noise,
        coverage: cases.iter().filter(|k| k.inside).count() as f64 / n,
        max_error_friction: err(&|k| (k.result.friction.estimate - k.friction).abs(), f),
        max_error_coil: err(&|k| (k.result.coil_short.estimate - k.coil_short).abs(), c),
        max_error_eccentricity: err(&|k| (k.result.eccentricity.estimate - k.eccentricity).abs(), e),
        phase_cases: phase_cases.len(),
        phase_right: phase_cases.iter().filter(|k| k.result.coil_phase == k.coil_phase).count(),
        inconsistent: cases.iter().filter(|k| !k.result.best.consistent).count(),
        cases,
    })
}

/// What the study reports of the three-fault identification.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ThreeFaultStudy {
    pub config: MultiFaultConfig,
    pub features: Vec<String>,
    pub errors: ErrorModel,
    pub map_runs: usize,
    pub validation: Validation,
    /// the Fig. 18 case (friction 4, coil short 0.04 in phase a, eccentricity 0.05) with noise
    pub fig18: MultiFaultResult,
}

/// Maps, validation and the Fig. 18 case: the study's three-fault phase.
pub fn study(pair: &Pair, monitors: &[Trace], cfg: &MultiFaultConfig, fig18: [f64; 3]) -> Result<ThreeFaultStudy> {
    let maps = build_maps(pair, monitors, cfg)?;
    let validation = validate(pair, monitors, &maps, cfg)?;
    let case =
        [(FRICTION.to_string(), fig18[0]), (PHASES[0].1.to_string(), fig18[1]), (ECCENTRICITY.to_string(), fig18[2])];
    let measured = measure(pair, monitors, &case, cfg.noise, CASE_SEED)?;
    Ok(ThreeFaultStudy {
        config: cfg.clone(),
        features: FEATURES.iter().map(|f| f.to_string()).collect(),
        errors: maps.errors.clone(),
        map_runs: maps.runs,
        fig18: identify(&maps, &measured, &cfg.options)?,
        validation,
    })
}
