//! The study's noise: the model's own numerical noise (reruns of the nominal case that differ
//! imperceptibly, whose spread sets the step a trend must exceed) and the study's parts
//! repeated with realistic sensor noise (`SensorNoise::REALISTIC`): what that noise does to C,
//! to the trends' verdicts, to the paper's three maps and to the Fig. 18 identification.

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use crate::campaign::{build_maps, campaign_jobs, measure_case, MapParam, MapResult};
use crate::config::StudyConfig;
use crate::fault_map::FaultMap;
use crate::faults::FaultKind;
use crate::identify::{identify, Identification};
use crate::levels::{fault_set, map_levels};
use crate::multi_fault::SensorNoise;
use crate::precursors::{group_trends, NoiseFloor, Quantity, SingleRow, Tolerance};
use crate::scenario::{Scenario, StdCommand};
use crate::sweep::{run_jobs, Job, Pair};
use crate::trace::Trace;
use crate::trend::Trend;

/// Relative change of the friction factor between the numerical-noise reruns: a million
/// times below the sweep's step, far below anything a measurement could see.
pub const PERTURBATION: f64 = 1e-6;

/// Noise seeds of the sensor-noise study, apart from the three-fault study's.
const RERUN_SEEDS: u32 = 400_000;
const MAP_SEEDS: u32 = 500_000;
const CASE_SEED: u32 = 600_000;

/// The reruns of the nominal case under every map command: `reruns` runs each, the k-th with
/// the friction factor nominal x (1 + k PERTURBATION) (`noise` None) or nominal with the k-th
/// sensor-noise draw.
fn rerun_jobs(nominal: &[(FaultKind, f64)], reruns: usize, noise: Option<SensorNoise>) -> Vec<Job> {
    let friction = nominal.iter().find(|(f, _)| *f == FaultKind::Friction).map_or(1.0, |p| p.1);
    let mut jobs = Vec::new();
    for k in 1..=reruns {
        for ci in 0..StdCommand::MAP_COMMANDS.len() {
            let mut faults = match noise {
                None => fault_set(nominal, &[(FaultKind::Friction, friction * (1.0 + k as f64 * PERTURBATION))]),
                Some(_) => fault_set(nominal, &[]),
            };
            if let Some(n) = noise {
                faults.extend(n.params(RERUN_SEEDS + k as u32));
            }
            jobs.push(Job { scenario: ci, faults });
        }
    }
    jobs
}

/// The spread of every quantity over reruns of the nominal case: `reruns` under each map
/// command, the k-th with the friction factor x (1 + k PERTURBATION) (`noise` None) or with
/// the k-th sensor-noise draw.
pub fn noise_floor(
    pair: &Pair,
    scenarios: &[Scenario],
    monitors: &[Trace],
    nominal: &[(FaultKind, f64)],
    reruns: usize,
    noise: Option<SensorNoise>,
) -> Result<NoiseFloor> {
    let jobs = rerun_jobs(nominal, reruns, noise);
    let runs = run_jobs(pair, scenarios, monitors, &jobs, "noise reruns")?;
    let labelled: Vec<(StdCommand, _)> =
        jobs.iter().zip(runs).map(|(j, r)| (StdCommand::MAP_COMMANDS[j.scenario], r)).collect();
    let source = match noise {
        None => format!(
            "{reruns} reruns of the nominal case, ideal sensors, friction factor x (1 + k {PERTURBATION:e}), k = 1..{reruns}"
        ),
        Some(n) => format!(
            "{reruns} reruns of the nominal case with sensor noise (position {:e} rad, speed {} rad/s, \
            phase currents {} A), seeds {}..{}",
            n.position,
            n.speed,
            n.current,
            RERUN_SEEDS + 1,
            RERUN_SEEDS + reruns as u32
        ),
    };
    Ok(NoiseFloor::from_runs(&source, &labelled))
}

/// A C trend whose verdict the sensor noise changes.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendChange {
    /// the fault swept
    pub fault: FaultKind,
    /// the command
    pub command: StdCommand,
    /// the quantity (a C)
    pub quantity: Quantity,
    /// its trend against the numerical-noise threshold
    pub ideal: Trend,
    /// its trend against 3 sigma of the sensor noise
    pub noisy: Trend,
}

/// What realistic sensor noise does to the study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoiseStudy {
    /// the noise, and where its levels come from
    pub noise: SensorNoise,
    /// the spread of every quantity over reruns with other noise draws
    pub floor: NoiseFloor,
    /// the C trends of the single-fault sweeps whose verdict changes when a step must exceed
    /// 3 sigma of the sensor noise instead of the numerical noise (over the paper's range)
    pub trend_changes: Vec<TrendChange>,
    /// the number of C trends judged
    pub c_trends: usize,
    /// the paper's three maps built from noisy runs (each node its own draw)
    pub maps: Vec<MapResult>,
    /// the Fig. 18 case measured with noise and identified with the noisy maps
    pub fig18: Identification,
    /// its measured parameters
    pub fig18_measured: Vec<f64>,
}

/// The C trends whose verdict changes with the noisy threshold.
fn trend_changes(single: &[SingleRow], ideal: &NoiseFloor, noisy: &NoiseFloor) -> (Vec<TrendChange>, usize) {
    let keep = |f: FaultKind, lv: f64| f.in_paper_range(lv);
    let a = group_trends(single, Tolerance::Noise(ideal), keep);
    let b = group_trends(single, Tolerance::Noise(noisy), keep);
    let mut out = Vec::new();
    let mut n = 0;
    for (x, y) in a.iter().zip(&b).filter(|(x, _)| matches!(x.quantity, Quantity::C(_))) {
        n += 1;
        if x.trend != y.trend {
            out.push(TrendChange {
                fault: x.fault,
                command: x.command,
                quantity: x.quantity,
                ideal: x.trend,
                noisy: y.trend,
            });
        }
    }
    (out, n)
}

/// Everything the study needs to repeat its parts with noise.
pub struct NoiseInputs<'a> {
    /// the FMUs
    pub pair: &'a Pair,
    /// the settings
    pub cfg: &'a StudyConfig,
    /// the map scenarios and the monitor's runs of them
    pub scenarios: &'a [Scenario],
    /// the monitor's runs
    pub monitors: &'a [Trace],
    /// the nominal faults
    pub nominal: &'a [(FaultKind, f64)],
    /// the single-fault sweeps (ideal sensors)
    pub single: &'a [SingleRow],
    /// the numerical noise floor
    pub ideal: &'a NoiseFloor,
}

/// The study's parts with realistic sensor noise.
pub fn noise_study(x: &NoiseInputs, noise: SensorNoise, reruns: usize) -> Result<NoiseStudy> {
    let floor = noise_floor(x.pair, x.scenarios, x.monitors, x.nominal, reruns, Some(noise))?;
    let (changes, c_trends) = trend_changes(x.single, x.ideal, &floor);
    let l1 = map_levels(x.pair, FaultKind::Friction, x.cfg.map_g1_levels)?;
    let l2 = map_levels(x.pair, FaultKind::CoilShort, x.cfg.map_g2_levels)?;
    let mut jobs = campaign_jobs(x.nominal, FaultKind::Friction, &l1, FaultKind::CoilShort, &l2);
    for (k, j) in jobs.iter_mut().enumerate() {
        j.faults.extend(noise.params(MAP_SEEDS + k as u32));
    }
    let runs = run_jobs(x.pair, x.scenarios, x.monitors, &jobs, "noisy fault-map campaign")?;
    let params = MapParam::paper_default();
    let maps =
        build_maps(FaultKind::Friction, &l1, FaultKind::CoilShort, &l2, &runs, &params, x.cfg.min_map_sensitivity)?;
    let truth = [
        (FaultKind::Friction, x.cfg.fig18_friction),
        (FaultKind::CoilShort, x.cfg.fig18_coil),
        (FaultKind::Eccentricity, x.cfg.fig18_eccentricity),
    ];
    let mut set = fault_set(x.nominal, &truth);
    set.extend(noise.params(CASE_SEED));
    let (measured, _) = measure_case(x.pair, x.monitors, &set, &params)?;
    let fmaps: Vec<FaultMap> = maps.iter().map(|m| m.map.clone()).collect();
    let fig18 = identify(&fmaps, &measured, x.cfg.identify_resolution).map_err(|e| anyhow!("identification: {e}"))?;
    Ok(NoiseStudy { noise, floor, trend_changes: changes, c_trends, maps, fig18, fig18_measured: measured })
}
