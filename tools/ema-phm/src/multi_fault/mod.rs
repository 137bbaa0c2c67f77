//! Identification of friction, coil short (level and phase) and eccentricity together, beyond
//! the paper's two-fault maps (issue 10): the features of a case, their maps over the three
//! faults for each shorted phase, the error model, the identification and its off-grid
//! validation with sensor noise.
//!
//! Features (all from the three map commands, EMA against the monitor):
//! - the paper's map parameters, C of the current reference under the sine, of the user
//!   position under the open-loop step and of the user velocity under the ramp, plus C of the
//!   motor torque under the ramp;
//! - the precursor lines the paper names for the BLDC faults, f_M/3 (coil short) and f_M/6
//!   (eccentricity), in the motor-velocity spectrum of the ramp;
//! - the balance of the three phase currents (rms of a and b against the mean of the three):
//!   a shorted phase draws more current;
//! - the torque ripple at twice the electrical angle (real and imaginary part of its phasor
//!   against p theta_M, over the ramp's steady part). Each phase conducts in four of the six
//!   commutation sectors; a weak phase lowers the torque there and leaves the two sectors,
//!   half an electrical period apart, where it is off: the pattern repeats every half period,
//!   and a short in b or c puts this phasor 120 or 240 degrees from a short in a, so it tells
//!   which phase is shorted (measured with the per-phase coil model, no noise, friction 4: 43,
//!   163 and -77 degrees for a 0.01 short in a, b, c). With the current-sensor noise of
//!   `SensorNoise::REALISTIC` it turns smoothly with the short; without it, it jumps where the
//!   relays' locked chatter changes pattern (86 to 105 degrees between shorts 0.022 and 0.023
//!   in a), as do the other ramp features (`ema-physics/tests/mode_locking.rs`).
//!
//! The maps are tabulated for a short in each phase (the eccentricity breaks the symmetry
//! between phases, so one phase's maps cannot stand for the others); the phase whose maps
//! explain the case best (smallest chi^2) is the identified one.
//!
//! Split by job: `features` (a case's features from its runs), `maps` (the maps of each phase
//! and the error model), `validation` (the off-grid validation and the study's phase), `cache`
//! (the maps kept in a file for `ema-phm identify`).

use anyhow::{anyhow, Result};
use phm::estimate::{estimate, ErrorModel, Estimate, EstimateOptions, FaultEstimate, FeatureMaps, Interpolation};
use serde::{Deserialize, Serialize};

use crate::sweep::Pair;
use crate::trace::Trace;

mod cache;
mod features;
mod maps;
mod validation;

pub use cache::{load_or_build, CacheKey, MapsCache, Source as MapsSource};
pub use features::features;
pub use maps::build_maps;
pub use validation::{study, validate, ThreeFaultStudy, Validation, ValidationCase};

use maps::{nominal, run_cases};

/// The friction factor's FMU variable.
pub const FRICTION: &str = "fault.friction_factor";

/// Noise seeds of the map nodes, the noise reruns, the interpolation checks and the
/// validation cases: apart, so that no two runs share a noise sequence.
const NODE_SEEDS: u32 = 1;
const RERUN_SEEDS: u32 = 100_000;
const CHECK_SEEDS: u32 = 200_000;
const VALIDATION_SEEDS: u32 = 300_000;
/// The noise seed of the Fig. 18 case in the study, and of a case `ema-phm identify` simulates.
pub const CASE_SEED: u32 = VALIDATION_SEEDS - 1;
/// The eccentricity's FMU variable.
pub const ECCENTRICITY: &str = "fault.eccentricity";
/// The backlash's FMU variable.
pub const BACKLASH: &str = "fault.backlash";
/// The shorted phase's label and its FMU variable.
pub const PHASES: [(&str, &str); 3] =
    [("a", "fault.coil_short_a"), ("b", "fault.coil_short_b"), ("c", "fault.coil_short_c")];

/// Feature names, in the order of [`features`].
pub const FEATURES: [&str; 10] = [
    "C current_reference / sine",
    "C user.position / ol_step",
    "C user.velocity / ramp",
    "C motor.torque / ramp",
    "motor velocity f_M/3 / ramp [rad/s]",
    "motor velocity f_M/6 / ramp [rad/s]",
    "torque 2 theta_e phasor, real / ramp [N.m]",
    "torque 2 theta_e phasor, imaginary / ramp [N.m]",
    "phase a rms current / mean of the three - 1 / ramp",
    "phase b rms current / mean of the three - 1 / ramp",
];

/// Sensor noise of the loops, as FMU parameters (the seed chosen per run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorNoise {
    /// `sensor.position_noise`, rad
    pub position: f64,
    /// `sensor.speed_noise`, rad/s
    pub speed: f64,
    /// `sensor.current_noise`, A (on each phase-current measurement the relays compare)
    #[serde(default)]
    pub current: f64,
}

impl SensorNoise {
    pub const NONE: SensorNoise = SensorNoise { position: 0.0, speed: 0.0, current: 0.0 };

    /// The noise the study identifies under, an assumption stated with its basis (the paper
    /// names ADC, electrical noise and offset but gives no levels): the surface position from
    /// an RVDT read by a 16-bit converter over its +-0.5 rad stroke, 1 LSB = 1.5e-5 rad, with
    /// noise of about 1.3 LSB (2e-5 rad); the motor speed from a resolver-to-digital
    /// converter, noise 0.1 % of the 530 rad/s the ramp reaches (0.5 rad/s); the phase currents
    /// from Hall-effect transducers read by 12-bit converters over +-25 A (1 LSB 12 mA), noise
    /// about 0.5 % of the 20 A full scale rms, 0.2 A (0.12 A rms) at the relays' 2 us sampling.
    /// All uniform in +-amplitude, drawn afresh at every internal step of the model's loops.
    /// The current channel matters most: without it the relays' chatter locks to the
    /// commutation and the ramp's features jump with the faults (`ema-physics/tests/mode_locking.rs`).
    pub const REALISTIC: SensorNoise = SensorNoise { position: 2e-5, speed: 0.5, current: 0.2 };

    /// The FMU parameters of this noise with the given seed (none for no noise).
    pub fn params(&self, seed: u32) -> Vec<(String, f64)> {
        if *self == SensorNoise::NONE {
            return Vec::new();
        }
        vec![
            ("sensor.position_noise".into(), self.position),
            ("sensor.speed_noise".into(), self.speed),
            ("sensor.current_noise".into(), self.current),
            ("sensor.noise_seed".into(), seed as f64),
        ]
    }
}

/// What the identification is built from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiFaultConfig {
    pub friction_levels: Vec<f64>,
    pub coil_levels: Vec<f64>,
    pub eccentricity_levels: Vec<f64>,
    /// the sensor noise of the measured cases and of the maps' runs (each node its own draw)
    pub noise: SensorNoise,
    /// reruns with other noise seeds that give the noise part of the error model
    pub noise_reruns: usize,
    /// the case the noise spread is measured at (friction, coil short in phase a, eccentricity)
    pub noise_case: [f64; 3],
    /// the backlash the identification must tolerate (the maps hold the nominal one): its
    /// effect on each feature at `noise_case` is the unmodelled part of the error model
    pub tolerated_backlash: f64,
    /// noise-free runs at random points between the nodes: the maps' miss there is the
    /// interpolation part of the error model (a measured figure, not an assumption)
    pub interpolation_checks: usize,
    pub options: EstimateOptions,
    /// how the maps are read between the nodes
    pub interpolation: Interpolation,
    /// the off-grid validation: number of random cases and the seed that draws them
    pub validation_cases: usize,
    pub validation_seed: u64,
}

impl Default for MultiFaultConfig {
    fn default() -> Self {
        MultiFaultConfig {
            // Six friction levels, nine coil-short levels and five eccentricity levels meet the
            // issue's targets with the realistic noise (validation seeds 2026 and 7: largest
            // errors 0.6 %, 1.6 % and 1.5 % of the ranges).
            friction_levels: (0..6).map(|k| 1.0 + 1.4 * k as f64).collect(),
            coil_levels: (0..9).map(|k| 0.0125 * k as f64).collect(),
            eccentricity_levels: vec![0.0, 0.025, 0.05, 0.075, 0.1],
            noise: SensorNoise::REALISTIC,
            noise_reruns: 10,
            noise_case: [4.0, 0.04, 0.05],
            tolerated_backlash: 2e-5,
            interpolation_checks: 24,
            options: EstimateOptions::default(),
            interpolation: Interpolation::Linear,
            validation_cases: 20,
            validation_seed: 2026,
        }
    }
}

/// The maps of each shorted phase and the error model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiFaultMaps {
    /// per phase of [`PHASES`]: axes friction, coil short in that phase, eccentricity
    pub phases: Vec<FeatureMaps>,
    pub errors: ErrorModel,
    pub runs: usize,
}

/// The identification of one case.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiFaultResult {
    /// "a", "b" or "c": the phase whose maps explain the case best
    pub coil_phase: String,
    /// friction, coil short (in `coil_phase`), eccentricity
    pub friction: FaultEstimate,
    pub coil_short: FaultEstimate,
    pub eccentricity: FaultEstimate,
    /// chi^2 at the estimate with each phase's maps
    pub chi2_by_phase: Vec<(String, f64)>,
    pub best: Estimate,
}

/// Identify a case from its features: each phase's maps, the best explanation kept.
pub fn identify(maps: &MultiFaultMaps, measured: &[f64], opts: &EstimateOptions) -> Result<MultiFaultResult> {
    let mut by_phase = Vec::new();
    for m in &maps.phases {
        by_phase.push(estimate(m, measured, &maps.errors, opts).map_err(|e| anyhow!("identification: {e}"))?);
    }
    let k = (0..by_phase.len()).min_by(|&a, &b| by_phase[a].chi2.total_cmp(&by_phase[b].chi2)).expect("3 phases");
    let best = by_phase[k].clone();
    Ok(MultiFaultResult {
        coil_phase: PHASES[k].0.to_string(),
        friction: best.faults[0].clone(),
        coil_short: best.faults[1].clone(),
        eccentricity: best.faults[2].clone(),
        chi2_by_phase: PHASES.iter().zip(&by_phase).map(|((p, _), e)| (p.to_string(), e.chi2)).collect(),
        best,
    })
}

/// The features of an EMA run at `faults` (any fault variables; the rest nominal) with the
/// given noise and seed.
pub fn measure(
    pair: &Pair,
    monitors: &[Trace],
    faults: &[(String, f64)],
    noise: SensorNoise,
    seed: u32,
) -> Result<Vec<f64>> {
    let mut set = nominal(pair)?;
    for (n, v) in faults.iter().cloned().chain(noise.params(seed)) {
        match set.iter_mut().find(|(m, _)| *m == n) {
            Some(p) => p.1 = v,
            None => set.push((n, v)),
        }
    }
    Ok(run_cases(pair, monitors, &[set], "measured case")?.remove(0))
}

/// How a fault estimate reads in the report: "0.0412 [0.0301, 0.0498]".
pub trait FaultEstimateExt {
    fn show(&self) -> String;
}

impl FaultEstimateExt for FaultEstimate {
    fn show(&self) -> String {
        format!("{:.4} [{:.4}, {:.4}]", self.estimate, self.low, self.high)
    }
}
