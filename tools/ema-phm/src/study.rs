//! The study that reproduces sections 5 and 6 of the paper: single-fault sweeps under the
//! standard commands (C per signal, spectral lines, trends, precursor ranking), the fault-map
//! campaign for friction x coil short (the default three maps and all other candidates), the
//! search over all fault pairs for three independent usable maps, the identification of the
//! Fig. 18 case, and the findings checked one by one against the paper.
//!
//! Fault levels and map domains come from the FMU's modelDescription (start value = nominal,
//! min/max = range); the map domains are capped (friction factor <= 8, coil short and
//! eccentricity <= 0.1) to the region the paper's maps show, never beyond the FMU's range.

use std::collections::BTreeMap;
use std::time::Instant;

use std::path::Path;

use anyhow::{anyhow, bail, Result};

use crate::correlation::correlation;
use crate::fmu_runner::FmuInstance;
use crate::signals::{interp, COMMAND};
use serde::{Deserialize, Serialize};

use crate::fault_map::{FaultMap, MapQuality};
use crate::fault_map::DispersionRule;
use crate::identify::{identify, identify_with, Identification};
use crate::signals::{short_label, Scenario, StdCommand, Trace, COMMON_OUTPUTS, CURRENT_REFERENCE, USER_POSITION, USER_VELOCITY};
use crate::spectrum::LINE_NAMES;
use crate::sweep::{monitor_traces, run_jobs, run_pool, Job, Pair, RunAnalysis};
use crate::trend::{classify, relative_span, span, Trend};

/// A progressive fault of the study: its key in reports/JSON and its FMU variable.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FaultKind {
    Friction,
    Backlash,
    CoilShort,
    Eccentricity,
}

impl FaultKind {
    pub const ALL: [FaultKind; 4] = [FaultKind::Friction, FaultKind::Backlash, FaultKind::CoilShort, FaultKind::Eccentricity];
    pub fn key(self) -> &'static str {
        match self {
            FaultKind::Friction => "friction_factor",
            FaultKind::Backlash => "backlash",
            FaultKind::CoilShort => "coil_short",
            FaultKind::Eccentricity => "eccentricity",
        }
    }
    pub fn var(self) -> &'static str {
        match self {
            FaultKind::Friction => "fault.friction_factor",
            FaultKind::Backlash => "fault.backlash",
            FaultKind::CoilShort => "fault.coil_short_a",
            FaultKind::Eccentricity => "fault.eccentricity",
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            FaultKind::Friction => "friction factor [x nominal]",
            FaultKind::Backlash => "backlash [rad]",
            FaultKind::CoilShort => "coil short ratio, phase a",
            FaultKind::Eccentricity => "static eccentricity ratio",
        }
    }
    /// Cap of the map domain (the paper's maps span small BLDC fault ratios).
    fn map_cap(self) -> f64 {
        match self {
            FaultKind::Friction => 8.0,
            FaultKind::Backlash => f64::INFINITY,
            FaultKind::CoilShort | FaultKind::Eccentricity => 0.1,
        }
    }
    /// Extra small levels in the single-fault sweep (to see the paper's 0.02 / 1 % thresholds).
    fn extra_levels(self) -> &'static [f64] {
        match self {
            FaultKind::CoilShort => &[0.01, 0.02, 0.03],
            FaultKind::Eccentricity => &[0.005, 0.01, 0.02],
            _ => &[],
        }
    }
    pub fn from_var(v: &str) -> Option<FaultKind> {
        FaultKind::ALL.into_iter().find(|f| f.var() == v)
    }
}

pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![a];
    }
    (0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect()
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyConfig {
    /// levels per fault in the single-fault sweep (plus the extra small BLDC levels)
    pub single_levels: usize,
    /// friction levels x coil levels of the default map campaign
    pub map_g1_levels: usize,
    pub map_g2_levels: usize,
    /// levels per fault for the other pairs of the pair search (0: skip the search)
    pub pair_g1_levels: usize,
    pub pair_g2_levels: usize,
    /// the Fig. 18 case
    pub fig18_friction: f64,
    pub fig18_coil: f64,
    pub fig18_eccentricity: f64,
    /// fine-grid resolution of the identification
    pub identify_resolution: usize,
    /// smallest change of C that counts as measurable: each fault of a usable map must move
    /// C by at least this much over the map (0.1 % of C)
    pub min_map_sensitivity: f64,
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig {
            single_levels: 6,
            map_g1_levels: 8,
            map_g2_levels: 6,
            pair_g1_levels: 5,
            pair_g2_levels: 4,
            fig18_friction: 4.0,
            fig18_coil: 0.04,
            fig18_eccentricity: 0.05,
            identify_resolution: 241,
            min_map_sensitivity: 1e-3,
        }
    }
}

impl StudyConfig {
    /// A reduced but meaningful study for the test suite.
    pub fn quick() -> StudyConfig {
        StudyConfig { single_levels: 4, map_g1_levels: 5, map_g2_levels: 4, pair_g1_levels: 0, pair_g2_levels: 0, ..Default::default() }
    }
}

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

/// Nominal values of all study faults, as the FMU declares them.
pub fn nominal_faults(pair: &Pair) -> Result<Vec<(FaultKind, f64)>> {
    FaultKind::ALL.iter().map(|&f| Ok((f, pair.ema.start(f.var())?))).collect()
}

/// Single-fault levels: nominal .. FMU max, plus extra small levels inside the range.
pub fn single_levels(pair: &Pair, f: FaultKind, n: usize) -> Result<Vec<f64>> {
    let nom = pair.ema.start(f.var())?;
    let (_, hi) = pair.ema.range(f.var())?;
    if !hi.is_finite() {
        bail!("{} of {} has no max: cannot sweep it over its range", f.var(), pair.ema.path.display());
    }
    let mut v = linspace(nom, hi, n);
    v.extend(f.extra_levels().iter().copied().filter(|&x| x > nom && x < hi));
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    Ok(v)
}

/// Map levels of a fault: nominal .. min(FMU max, cap).
pub fn map_levels(pair: &Pair, f: FaultKind, n: usize) -> Result<Vec<f64>> {
    let nom = pair.ema.start(f.var())?;
    let (_, hi) = pair.ema.range(f.var())?;
    Ok(linspace(nom, hi.min(f.map_cap()), n))
}

/// Fault set: every study fault at its nominal value except the ones given.
pub fn fault_set(nominal: &[(FaultKind, f64)], set: &[(FaultKind, f64)]) -> Vec<(String, f64)> {
    nominal
        .iter()
        .map(|(f, v)| {
            let v = set.iter().find(|(g, _)| g == f).map(|p| p.1).unwrap_or(*v);
            (f.var().to_string(), v)
        })
        .collect()
}

/// Scenarios of the map commands, index = position in `StdCommand::MAP_COMMANDS`.
pub fn map_scenarios() -> Vec<Scenario> {
    StdCommand::MAP_COMMANDS.iter().map(|c| c.scenario()).collect()
}

fn cmd_index(c: StdCommand) -> usize {
    StdCommand::MAP_COMMANDS.iter().position(|&x| x == c).expect("map command")
}

/// A single-fault sweep result row.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SingleRow {
    pub fault: FaultKind,
    pub level: f64,
    pub command: StdCommand,
    pub run: RunAnalysis,
}

/// Quantities tabulated per run.
pub fn quantity_names() -> Vec<String> {
    let mut q: Vec<String> = COMMON_OUTPUTS.iter().map(|s| format!("C {s}")).collect();
    q.push("motor f_M freq".into());
    for (n, _) in LINE_NAMES {
        q.push(format!("motor {n} amp"));
    }
    for (n, _) in LINE_NAMES {
        q.push(format!("user {n} amp"));
    }
    q
}

/// Value of a named quantity in a run.
pub fn quantity(run: &RunAnalysis, q: &str) -> f64 {
    if let Some(sig) = q.strip_prefix("C ") {
        return run.c(sig);
    }
    if q == "motor f_M freq" {
        return run.motor_lines.as_ref().map(|l| l.fundamental.freq).unwrap_or(f64::NAN);
    }
    let parts: Vec<&str> = q.split(' ').collect();
    if parts.len() == 3 && parts[2] == "amp" {
        let lines = if parts[0] == "motor" { &run.motor_lines } else { &run.user_lines };
        return lines.as_ref().and_then(|l| l.by_name(parts[1])).map(|l| l.amp).unwrap_or(f64::NAN);
    }
    f64::NAN
}

/// Tolerance below which a step of a quantity counts as no change.
pub fn trend_tolerance(q: &str, values: &[f64]) -> f64 {
    if q.starts_with("C ") {
        2e-5
    } else {
        let m = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        5e-3 * m
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendRow {
    pub fault: FaultKind,
    pub command: StdCommand,
    pub quantity: String,
    pub levels: Vec<f64>,
    pub values: Vec<f64>,
    pub trend: Trend,
    pub relative_span: f64,
    /// a spectral line that reaches at least 1 % of the nominal fundamental of its spectrum
    /// (always true for C and frequencies)
    pub significant: bool,
    /// monotonic, relative span >= 1 % and significant
    pub usable_precursor: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapResult {
    pub param: MapParam,
    pub map: FaultMap,
    pub quality: MapQuality,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairResult {
    pub g1: FaultKind,
    pub g2: FaultKind,
    pub candidates: usize,
    pub usable: Vec<String>,
    /// number of distinct commands among the usable maps (independent maps)
    pub independent: usize,
    pub three_independent: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Fig18 {
    pub truth: Vec<(String, f64)>,
    pub measured: Vec<(String, f64)>,
    pub identification: Identification,
    pub friction_in_interval: bool,
    pub coil_in_interval: bool,
    /// the same case with the other reading of the dispersion (5 % of the curve separation)
    pub alternative: Identification,
    /// control: the same friction and coil short without the eccentricity the maps ignore
    pub control: Identification,
    pub control_measured: Vec<(String, f64)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Finding {
    pub id: String,
    pub paper: String,
    pub this_implementation: String,
    /// None: could not be evaluated (data missing)
    pub agrees: Option<bool>,
    pub why: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Timings {
    pub monitor_s: f64,
    pub single_fault_s: f64,
    pub campaign_s: f64,
    pub pair_search_s: f64,
    pub fig18_s: f64,
    pub total_s: f64,
    pub runs: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyResults {
    pub config: StudyConfig,
    pub ema_fmu: String,
    pub monitor_fmu: String,
    pub nominal: Vec<(String, f64)>,
    pub ranges: Vec<(String, f64, f64)>,
    pub single: Vec<SingleRow>,
    pub trends: Vec<TrendRow>,
    pub rankings: BTreeMap<String, Vec<TrendRow>>,
    pub default_maps: Vec<MapResult>,
    pub friction_coil_candidates: Vec<MapResult>,
    pub pairs: Vec<PairResult>,
    pub fig18: Option<Fig18>,
    pub findings: Vec<Finding>,
    pub timings: Timings,
    /// traces kept for the figures: (label, scenario index in map_scenarios(), EMA trace)
    #[serde(skip)]
    pub traces: Vec<(String, usize, Trace)>,
    #[serde(skip)]
    pub monitors: Vec<Trace>,
}

/// Build the maps of a pair from campaign runs (one per grid point and command).
pub fn build_maps(g1: FaultKind, g1_levels: &[f64], g2: FaultKind, g2_levels: &[f64], runs: &[RunAnalysis], params: &[MapParam], min_spread: f64) -> Result<Vec<MapResult>> {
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
    StdCommand::MAP_COMMANDS
        .iter()
        .flat_map(|&c| COMMON_OUTPUTS.iter().map(move |s| MapParam::new(c, s)))
        .collect()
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
    let default_maps = build_maps(FaultKind::Friction, &l1, FaultKind::CoilShort, &l2, &runs, &MapParam::paper_default(), cfg.min_map_sensitivity)?;
    let candidates = build_maps(FaultKind::Friction, &l1, FaultKind::CoilShort, &l2, &runs, &all_params(), cfg.min_map_sensitivity)?;
    Ok(Campaign { g1_levels: l1, g2_levels: l2, runs, default_maps, candidates })
}

/// Measured parameters of an EMA case (faults unknown to the identification), one per map.
pub fn measure_case(pair: &Pair, monitors: &[Trace], faults: &[(String, f64)], params: &[MapParam]) -> Result<(Vec<f64>, Vec<(usize, Trace)>)> {
    let scenarios = map_scenarios();
    let outs = pair.ema_outputs();
    let traces = run_pool(pair, scenarios.len(), "measured case", |w, i| w.ema.simulate(&scenarios[i], faults, &outs))?;
    let mut values = Vec::new();
    for p in params {
        let ci = cmd_index(p.command);
        let a = crate::sweep::analyse(&scenarios[ci], faults, &traces[ci], &monitors[ci], pair.motor)?;
        values.push(a.c(&p.signal));
    }
    Ok((values, traces.into_iter().enumerate().collect()))
}

fn group_trends(single: &[SingleRow]) -> Vec<TrendRow> {
    let mut out = Vec::new();
    for f in FaultKind::ALL {
        for c in StdCommand::MAP_COMMANDS {
            let mut rows: Vec<&SingleRow> = single.iter().filter(|r| r.fault == f && r.command == c).collect();
            rows.sort_by(|a, b| a.level.total_cmp(&b.level));
            if rows.is_empty() {
                continue;
            }
            let levels: Vec<f64> = rows.iter().map(|r| r.level).collect();
            for q in quantity_names() {
                let values: Vec<f64> = rows.iter().map(|r| quantity(&r.run, &q)).collect();
                let tol = trend_tolerance(&q, &values);
                let trend = classify(&values, tol);
                let rs = relative_span(&values);
                let significant = match q.split(' ').collect::<Vec<_>>().as_slice() {
                    [sig, _, "amp"] => {
                        let reference = quantity(&rows[0].run, &format!("{sig} f_M amp"));
                        let top = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        top >= 0.01 * reference
                    }
                    _ => true,
                };
                out.push(TrendRow {
                    fault: f,
                    command: c,
                    quantity: q.clone(),
                    levels: levels.clone(),
                    values,
                    trend,
                    relative_span: rs,
                    significant,
                    usable_precursor: trend.is_monotonic() && rs >= 0.01 && significant,
                });
            }
        }
    }
    out
}

fn rank(trends: &[TrendRow]) -> BTreeMap<String, Vec<TrendRow>> {
    let mut m = BTreeMap::new();
    for f in FaultKind::ALL {
        let mut v: Vec<TrendRow> = trends.iter().filter(|t| t.fault == f && t.usable_precursor && t.quantity != "motor f_M freq").cloned().collect();
        v.sort_by(|a, b| b.relative_span.total_cmp(&a.relative_span));
        m.insert(f.key().to_string(), v);
    }
    m
}

/// Run the whole study.
pub fn run_study(pair: &Pair, cfg: &StudyConfig) -> Result<StudyResults> {
    let t_all = Instant::now();
    let scenarios = map_scenarios();
    let nominal = nominal_faults(pair)?;
    let mut runs_count = 0usize;

    let t0 = Instant::now();
    let monitors = monitor_traces(pair, &scenarios)?;
    runs_count += monitors.len();
    let monitor_s = t0.elapsed().as_secs_f64();

    // single-fault sweeps
    let t0 = Instant::now();
    let mut jobs = Vec::new();
    let mut meta = Vec::new();
    for f in FaultKind::ALL {
        for lv in single_levels(pair, f, cfg.single_levels)? {
            for (ci, &c) in StdCommand::MAP_COMMANDS.iter().enumerate() {
                jobs.push(Job { scenario: ci, faults: fault_set(&nominal, &[(f, lv)]) });
                meta.push((f, lv, c));
            }
        }
    }
    let res = run_jobs(pair, &scenarios, &monitors, &jobs, "single-fault sweeps")?;
    runs_count += res.len();
    let single: Vec<SingleRow> = meta.into_iter().zip(res).map(|((fault, level, command), run)| SingleRow { fault, level, command, run }).collect();
    let single_fault_s = t0.elapsed().as_secs_f64();
    let trends = group_trends(&single);
    let rankings = rank(&trends);

    // default campaign
    let t0 = Instant::now();
    let camp = default_campaign(pair, &monitors, cfg)?;
    runs_count += camp.runs.len();
    let campaign_s = t0.elapsed().as_secs_f64();

    // pair search
    let t0 = Instant::now();
    let mut pairs = Vec::new();
    let fc_usable = |maps: &[MapResult]| -> (Vec<String>, usize) {
        let usable: Vec<&MapResult> = maps.iter().filter(|m| m.quality.usable).collect();
        let mut cmds: Vec<StdCommand> = usable.iter().map(|m| m.param.command).collect();
        cmds.sort();
        cmds.dedup();
        (usable.iter().map(|m| m.param.label()).collect(), cmds.len())
    };
    let (u, ind) = fc_usable(&camp.candidates);
    pairs.push(PairResult { g1: FaultKind::Friction, g2: FaultKind::CoilShort, candidates: camp.candidates.len(), usable: u, independent: ind, three_independent: ind >= 3 });
    if cfg.pair_g1_levels >= 2 && cfg.pair_g2_levels >= 2 {
        let mut all_jobs = Vec::new();
        let mut spans = Vec::new();
        let mut pair_levels = Vec::new();
        for (i, &g1) in FaultKind::ALL.iter().enumerate() {
            for &g2 in &FaultKind::ALL[i + 1..] {
                if (g1, g2) == (FaultKind::Friction, FaultKind::CoilShort) {
                    continue;
                }
                let l1 = map_levels(pair, g1, cfg.pair_g1_levels)?;
                let l2 = map_levels(pair, g2, cfg.pair_g2_levels)?;
                let j = campaign_jobs(&nominal, g1, &l1, g2, &l2);
                spans.push((all_jobs.len(), all_jobs.len() + j.len()));
                all_jobs.extend(j);
                pair_levels.push((g1, l1, g2, l2));
            }
        }
        let res = run_jobs(pair, &scenarios, &monitors, &all_jobs, "pair search")?;
        runs_count += res.len();
        for ((a, b), (g1, l1, g2, l2)) in spans.into_iter().zip(pair_levels) {
            let maps = build_maps(g1, &l1, g2, &l2, &res[a..b], &all_params(), cfg.min_map_sensitivity)?;
            let (u, ind) = fc_usable(&maps);
            pairs.push(PairResult { g1, g2, candidates: maps.len(), usable: u, independent: ind, three_independent: ind >= 3 });
        }
    }
    let pair_search_s = t0.elapsed().as_secs_f64();

    // Fig. 18 case
    let t0 = Instant::now();
    let truth = vec![
        (FaultKind::Friction, cfg.fig18_friction),
        (FaultKind::CoilShort, cfg.fig18_coil),
        (FaultKind::Eccentricity, cfg.fig18_eccentricity),
    ];
    let faults = fault_set(&nominal, &truth);
    let (measured, mut traces) = measure_case(pair, &monitors, &faults, &MapParam::paper_default())?;
    runs_count += 3;
    let maps: Vec<FaultMap> = camp.default_maps.iter().map(|m| m.map.clone()).collect();
    let id = identify(&maps, &measured, cfg.identify_resolution).map_err(|e| anyhow!("identification: {e}"))?;
    let alternative = identify_with(&maps, &measured, cfg.identify_resolution, DispersionRule::CurveSeparation).map_err(|e| anyhow!("identification: {e}"))?;
    let control_faults = fault_set(&nominal, &truth[..2]);
    let (control_measured, _) = measure_case(pair, &monitors, &control_faults, &MapParam::paper_default())?;
    runs_count += 3;
    let control = identify(&maps, &control_measured, cfg.identify_resolution).map_err(|e| anyhow!("identification: {e}"))?;
    let fig18 = Fig18 {
        alternative,
        control,
        control_measured: MapParam::paper_default().iter().map(|p| p.label()).zip(control_measured.iter().copied()).collect(),
        truth: truth.iter().map(|(f, v)| (f.key().to_string(), *v)).collect(),
        measured: MapParam::paper_default().iter().map(|p| p.label()).zip(measured.iter().copied()).collect(),
        friction_in_interval: id.g1.contains(cfg.fig18_friction),
        coil_in_interval: id.g2.contains(cfg.fig18_coil),
        identification: id,
    };
    let fig18_s = t0.elapsed().as_secs_f64();

    // traces for the figures: nominal and a few single faults under each command
    let mut fig_jobs = Vec::new();
    let mut labels = Vec::new();
    let fmax = map_levels(pair, FaultKind::Friction, 2)?[1];
    for (ci, c) in StdCommand::MAP_COMMANDS.iter().enumerate() {
        fig_jobs.push(Job { scenario: ci, faults: fault_set(&nominal, &[]) });
        labels.push(format!("nominal {}", c.name()));
    }
    let ri = cmd_index(StdCommand::Ramp);
    for (f, v) in [(FaultKind::Friction, fmax), (FaultKind::CoilShort, 0.05), (FaultKind::Eccentricity, 0.05)] {
        fig_jobs.push(Job { scenario: ri, faults: fault_set(&nominal, &[(f, v)]) });
        labels.push(format!("{} {} ramp", f.key(), v));
    }
    let outs = pair.ema_outputs();
    let fig_traces = run_pool(pair, fig_jobs.len(), "figure runs", |w, i| w.ema.simulate(&scenarios[fig_jobs[i].scenario], &fig_jobs[i].faults, &outs))?;
    runs_count += fig_traces.len();
    let mut kept: Vec<(String, usize, Trace)> = labels.into_iter().zip(fig_jobs.iter()).zip(fig_traces).map(|((l, j), t)| (l, j.scenario, t)).collect();
    for (ci, t) in traces.drain(..) {
        kept.push((format!("fig18 {}", StdCommand::MAP_COMMANDS[ci].name()), ci, t));
    }

    let mut results = StudyResults {
        config: cfg.clone(),
        ema_fmu: pair.ema.path.display().to_string(),
        monitor_fmu: pair.monitor.path.display().to_string(),
        nominal: nominal.iter().map(|(f, v)| (f.key().to_string(), *v)).collect(),
        ranges: FaultKind::ALL
            .iter()
            .map(|f| {
                let (a, b) = pair.ema.range(f.var()).unwrap_or((f64::NAN, f64::NAN));
                (f.key().to_string(), a, b)
            })
            .collect(),
        single,
        trends,
        rankings,
        default_maps: camp.default_maps,
        friction_coil_candidates: camp.candidates,
        pairs,
        fig18: Some(fig18),
        findings: Vec::new(),
        timings: Timings { monitor_s, single_fault_s, campaign_s, pair_search_s, fig18_s, total_s: 0.0, runs: runs_count },
        traces: kept,
        monitors,
    };
    results.findings = crate::report::findings(&results);
    results.timings.total_s = t_all.elapsed().as_secs_f64();
    Ok(results)
}

impl StudyResults {
    pub fn trend(&self, f: FaultKind, c: StdCommand, q: &str) -> Option<&TrendRow> {
        self.trends.iter().find(|t| t.fault == f && t.command == c && t.quantity == q)
    }
    pub fn span_of(&self, f: FaultKind, c: StdCommand, q: &str) -> f64 {
        self.trend(f, c, q).map(|t| span(&t.values)).unwrap_or(f64::NAN)
    }
}

/// C of a recorded signal (CSV) against the monitor run on the same command and grid.
pub fn measured_from_csv(pair: &Pair, p: &MapParam, path: &Path) -> Result<f64> {
    let tr = Trace::read_csv(path, &[p.signal.as_str()])?;
    let cmd = Trace::read_csv(path, &[COMMAND]).ok();
    let std = p.command.scenario();
    let dt = tr.dt();
    let t0 = tr.time[0];
    if tr.time.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 1e-3 * dt) {
        bail!("{}: the time column is not uniformly sampled", path.display());
    }
    let duration = tr.time[tr.len() - 1] - t0;
    let sc = match cmd {
        Some(c) => {
            let times: Vec<f64> = c.time.iter().map(|t| t - t0).collect();
            Scenario::from_table(&std.name, times, c.get(COMMAND).unwrap().to_vec(), std.closed_loop, dt)
        }
        None => Scenario { duration, dt, ..std },
    };
    let mut mon = FmuInstance::new(pair.monitor.clone())?;
    let m = mon.simulate(&sc, &[], &[p.signal.clone()])?;
    let xs: Vec<f64> = tr.time.iter().map(|t| t - t0).collect();
    let x = tr.get(&p.signal).unwrap();
    let x_t: Vec<f64> = m.time.iter().map(|&t| interp(&xs, x, t)).collect();
    correlation(&x_t, m.get(&p.signal).unwrap(), &m.time).map_err(|e| anyhow!("{}: C of {}: {e}", path.display(), p.signal))
}

