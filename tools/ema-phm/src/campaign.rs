//! Fault-map campaigns: the map parameters (C of a signal under a command), the jobs of a
//! campaign over a pair of faults, the maps built from its runs, the default friction x coil
//! short campaign, and the measurement of a case (one parameter per map).

use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

use crate::analysis::{analyse, RunAnalysis};
use crate::config::StudyConfig;
use crate::fault_map::{FaultMap, MapQuality};
use crate::faults::FaultKind;
use crate::levels::{fault_set, map_levels, nominal_faults};
use crate::scenario::StdCommand;
use crate::signals::{short_label, COMMON_OUTPUTS, CURRENT_REFERENCE, USER_POSITION, USER_VELOCITY};
use crate::sweep::{run_jobs, run_pool, Job, Pair};
use crate::trace::Trace;

/// The fault-map parameter: C of a signal under a command.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct MapParam {
    pub command: StdCommand,
    pub signal: String,
}

impl MapParam {
    pub fn new(command: StdCommand, signal: &str) -> MapParam {
        MapParam { command, signal: signal.into() }
    }
    pub fn label(&self) -> String {
        format!("C {} / {}", short_label(&self.signal), self.command.name())
    }
    /// The paper's three maps for friction x coil short (Figs. 15-17).
    pub fn paper_default() -> [MapParam; 3] {
        [
            MapParam::new(StdCommand::Sine, CURRENT_REFERENCE),
            MapParam::new(StdCommand::OlStep, USER_POSITION),
            MapParam::new(StdCommand::Ramp, USER_VELOCITY),
        ]
    }
}

/// Scenarios of the map commands, index = position in `StdCommand::MAP_COMMANDS`.
pub use crate::scenario::map_scenarios;

pub fn cmd_index(c: StdCommand) -> usize {
    StdCommand::MAP_COMMANDS.iter().position(|&x| x == c).expect("map command")
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapResult {
    pub param: MapParam,
    pub map: FaultMap,
    pub quality: MapQuality,
}

/// Build the maps of a pair from campaign runs (one per grid point and command).
pub fn build_maps(
    g1: FaultKind,
    g1_levels: &[f64],
    g2: FaultKind,
    g2_levels: &[f64],
    runs: &[RunAnalysis],
    params: &[MapParam],
    min_spread: f64,
) -> Result<Vec<MapResult>> {
    let mut out = Vec::new();
    for p in params {
        let mut values = vec![vec![f64::NAN; g1_levels.len()]; g2_levels.len()];
        for r in runs.iter().filter(|r| r.scenario == p.command.name()) {
            let (a, b) = (r.fault(g1.var()), r.fault(g2.var()));
            let (Some(a), Some(b)) = (a, b) else { continue };
            let i = g1_levels.iter().position(|&x| (x - a).abs() <= 1e-12 * x.abs().max(1.0));
            let j = g2_levels.iter().position(|&x| (x - b).abs() <= 1e-12 * x.abs().max(1.0));
            if let (Some(i), Some(j)) = (i, j) {
                values[j][i] = r.c(&p.signal);
            }
        }
        if values.iter().flatten().any(|v| v.is_nan()) {
            bail!("map {} has grid points without a run", p.label());
        }
        let map = FaultMap {
            g1: g1.var().into(),
            g1_levels: g1_levels.to_vec(),
            g2: g2.var().into(),
            g2_levels: g2_levels.to_vec(),
            parameter: p.label(),
            values,
        };
        let quality = map.quality(min_spread);
        out.push(MapResult { param: p.clone(), map, quality });
    }
    Ok(out)
}

/// All candidate parameters: C of every common signal under every map command.
pub fn all_params() -> Vec<MapParam> {
    StdCommand::MAP_COMMANDS.iter().flat_map(|&c| COMMON_OUTPUTS.iter().map(move |s| MapParam::new(c, s))).collect()
}

/// Jobs of a map campaign for pair (g1, g2): every grid point under every map command.
pub fn campaign_jobs(nominal: &[(FaultKind, f64)], g1: FaultKind, l1: &[f64], g2: FaultKind, l2: &[f64]) -> Vec<Job> {
    let mut jobs = Vec::new();
    for (ci, _) in StdCommand::MAP_COMMANDS.iter().enumerate() {
        for &b in l2 {
            for &a in l1 {
                jobs.push(Job { scenario: ci, faults: fault_set(nominal, &[(g1, a), (g2, b)]) });
            }
        }
    }
    jobs
}

/// The default three-map campaign (friction x coil short), returning the runs, levels and all
/// 18 candidate maps (the paper's three first).
pub struct Campaign {
    pub g1_levels: Vec<f64>,
    pub g2_levels: Vec<f64>,
    pub runs: Vec<RunAnalysis>,
    pub default_maps: Vec<MapResult>,
    pub candidates: Vec<MapResult>,
}

pub fn default_campaign(pair: &Pair, monitors: &[Trace], cfg: &StudyConfig) -> Result<Campaign> {
    let nominal = nominal_faults(pair)?;
    let l1 = map_levels(pair, FaultKind::Friction, cfg.map_g1_levels)?;
    let l2 = map_levels(pair, FaultKind::CoilShort, cfg.map_g2_levels)?;
    let jobs = campaign_jobs(&nominal, FaultKind::Friction, &l1, FaultKind::CoilShort, &l2);
    let runs = run_jobs(pair, &map_scenarios(), monitors, &jobs, "fault-map campaign")?;
    let default_maps = build_maps(
        FaultKind::Friction,
        &l1,
        FaultKind::CoilShort,
        &l2,
        &runs,
        &MapParam::paper_default(),
        cfg.min_map_sensitivity,
    )?;
    let candidates =
        build_maps(FaultKind::Friction, &l1, FaultKind::CoilShort, &l2, &runs, &all_params(), cfg.min_map_sensitivity)?;
    Ok(Campaign { g1_levels: l1, g2_levels: l2, runs, default_maps, candidates })
}

/// EMA traces by map-command index (position in `StdCommand::MAP_COMMANDS`).
pub type IndexedTraces = Vec<(usize, Trace)>;

/// Measured parameters of an EMA case (faults unknown to the identification), one per map.
pub fn measure_case(
    pair: &Pair,
    monitors: &[Trace],
    faults: &[(String, f64)],
    params: &[MapParam],
) -> Result<(Vec<f64>, IndexedTraces)> {
    let scenarios = map_scenarios();
    let outs = pair.ema_outputs();
    let traces = run_pool(pair, scenarios.len(), "measured case", |w, i| w.ema.simulate(&scenarios[i], faults, &outs))?;
    let mut values = Vec::new();
    for p in params {
        let ci = cmd_index(p.command);
        let a = analyse(&scenarios[ci], faults, &traces[ci], &monitors[ci], pair.motor)?;
        values.push(a.c(&p.signal));
    }
    Ok((values, traces.into_iter().enumerate().collect()))
}
