//! The study that reproduces sections 5 and 6 of the paper, phase by phase: single-fault
//! sweeps under the map commands (trends and precursor ranking), the fault-map campaign for
//! friction x coil short, the search over all fault pairs for three independent usable maps,
//! the identification of the Fig. 18 case, the three-fault identification with its off-grid
//! validation (beyond the paper), the traces kept for the figures, and the findings checked
//! against the paper.

use std::time::Instant;

use anyhow::{anyhow, Result};

use crate::campaign::{
    all_params, build_maps, campaign_jobs, cmd_index, default_campaign, map_scenarios, measure_case, Campaign,
    MapParam, MapResult,
};
use crate::config::StudyConfig;
use crate::fault_map::{DispersionRule, FaultMap};
use crate::faults::FaultKind;
use crate::findings::findings;
use crate::identify::{identify, identify_with};
use crate::levels::{fault_set, map_levels, nominal_faults, single_levels};
use crate::multi_fault::ThreeFaultStudy;
use crate::noise::{noise_floor, noise_study, NoiseInputs, NoiseStudy};
use crate::precursors::{group_trends, rank, NoiseFloor, SingleRow, Tolerance};
use crate::results::{Fig18, PairResult, StudyResults, Timings};
use crate::scenario::{Scenario, StdCommand};
use crate::sweep::{monitor_traces, run_jobs, run_pool, Job, Pair};
use crate::trace::Trace;

/// What every phase needs: the FMUs, the settings, the map scenarios, their monitor runs and
/// the nominal fault levels.
struct Ctx<'a> {
    pair: &'a Pair,
    cfg: &'a StudyConfig,
    scenarios: Vec<Scenario>,
    monitors: Vec<Trace>,
    nominal: Vec<(FaultKind, f64)>,
}

fn single_fault_sweeps(x: &Ctx) -> Result<Vec<SingleRow>> {
    let mut jobs = Vec::new();
    let mut meta = Vec::new();
    for f in FaultKind::ALL {
        for lv in single_levels(x.pair, f, x.cfg.single_levels)? {
            for (ci, &c) in StdCommand::MAP_COMMANDS.iter().enumerate() {
                jobs.push(Job { scenario: ci, faults: fault_set(&x.nominal, &[(f, lv)]) });
                meta.push((f, lv, c));
            }
        }
    }
    let res = run_jobs(x.pair, &x.scenarios, &x.monitors, &jobs, "single-fault sweeps")?;
    Ok(meta
        .into_iter()
        .zip(res)
        .map(|((fault, level, command), run)| SingleRow { fault, level, command, run })
        .collect())
}

/// Usable maps of a pair and the number of distinct commands among them (independent maps).
fn pair_result(g1: FaultKind, g2: FaultKind, maps: &[MapResult]) -> PairResult {
    let usable: Vec<&MapResult> = maps.iter().filter(|m| m.quality.usable).collect();
    let mut cmds: Vec<StdCommand> = usable.iter().map(|m| m.param.command).collect();
    cmds.sort();
    cmds.dedup();
    let independent = cmds.len();
    PairResult {
        g1,
        g2,
        candidates: maps.len(),
        usable: usable.iter().map(|m| m.param.label()).collect(),
        independent,
        three_independent: independent >= 3,
    }
}

/// Friction x coil short from the default campaign, then every other pair on a coarser grid.
/// Returns the pairs and the number of runs.
fn pair_search(x: &Ctx, camp: &Campaign) -> Result<(Vec<PairResult>, usize)> {
    let mut pairs = vec![pair_result(FaultKind::Friction, FaultKind::CoilShort, &camp.candidates)];
    if x.cfg.pair_g1_levels < 2 || x.cfg.pair_g2_levels < 2 {
        return Ok((pairs, 0));
    }
    let mut all_jobs = Vec::new();
    let mut spans = Vec::new();
    let mut pair_levels = Vec::new();
    for (i, &g1) in FaultKind::ALL.iter().enumerate() {
        for &g2 in &FaultKind::ALL[i + 1..] {
            if (g1, g2) == (FaultKind::Friction, FaultKind::CoilShort) {
                continue;
            }
            let l1 = map_levels(x.pair, g1, x.cfg.pair_g1_levels)?;
            let l2 = map_levels(x.pair, g2, x.cfg.pair_g2_levels)?;
            let j = campaign_jobs(&x.nominal, g1, &l1, g2, &l2);
            spans.push((all_jobs.len(), all_jobs.len() + j.len()));
            all_jobs.extend(j);
            pair_levels.push((g1, l1, g2, l2));
        }
    }
    let res = run_jobs(x.pair, &x.scenarios, &x.monitors, &all_jobs, "pair search")?;
    for ((a, b), (g1, l1, g2, l2)) in spans.into_iter().zip(pair_levels) {
        let maps = build_maps(g1, &l1, g2, &l2, &res[a..b], &all_params(), x.cfg.min_map_sensitivity)?;
        pairs.push(pair_result(g1, g2, &maps));
    }
    Ok((pairs, res.len()))
}

/// The Fig. 18 case (friction, coil short and the eccentricity the maps ignore) identified
/// with the default maps, with the other dispersion reading and a control case without
/// eccentricity. Returns the case and its EMA traces (by map-command index).
fn fig18_case(x: &Ctx, camp: &Campaign) -> Result<(Fig18, Vec<(usize, Trace)>)> {
    let cfg = x.cfg;
    let truth = vec![
        (FaultKind::Friction, cfg.fig18_friction),
        (FaultKind::CoilShort, cfg.fig18_coil),
        (FaultKind::Eccentricity, cfg.fig18_eccentricity),
    ];
    let params = MapParam::paper_default();
    let labelled =
        |v: &[f64]| -> Vec<(String, f64)> { params.iter().map(|p| p.label()).zip(v.iter().copied()).collect() };
    let (measured, traces) = measure_case(x.pair, &x.monitors, &fault_set(&x.nominal, &truth), &params)?;
    let maps: Vec<FaultMap> = camp.default_maps.iter().map(|m| m.map.clone()).collect();
    let err = |e| anyhow!("identification: {e}");
    let id = identify(&maps, &measured, cfg.identify_resolution).map_err(err)?;
    let alternative =
        identify_with(&maps, &measured, cfg.identify_resolution, DispersionRule::CurveSeparation).map_err(err)?;
    let (control_measured, _) = measure_case(x.pair, &x.monitors, &fault_set(&x.nominal, &truth[..2]), &params)?;
    let control = identify(&maps, &control_measured, cfg.identify_resolution).map_err(err)?;
    let fig18 = Fig18 {
        alternative,
        control,
        control_measured: labelled(&control_measured),
        truth: truth.iter().map(|(f, v)| (f.key().to_string(), *v)).collect(),
        measured: labelled(&measured),
        friction_in_interval: id.g1.contains(cfg.fig18_friction),
        coil_in_interval: id.g2.contains(cfg.fig18_coil),
        identification: id,
    };
    Ok((fig18, traces))
}

/// Traces for the figures: nominal under each map command and a few single faults under the
/// ramp, labelled.
fn figure_traces(x: &Ctx) -> Result<Vec<(String, usize, Trace)>> {
    let mut jobs = Vec::new();
    let mut labels = Vec::new();
    let fmax = map_levels(x.pair, FaultKind::Friction, 2)?[1];
    for (ci, c) in StdCommand::MAP_COMMANDS.iter().enumerate() {
        jobs.push(Job { scenario: ci, faults: fault_set(&x.nominal, &[]) });
        labels.push(format!("nominal {}", c.name()));
    }
    let ri = cmd_index(StdCommand::Ramp);
    for (f, v) in [(FaultKind::Friction, fmax), (FaultKind::CoilShort, 0.05), (FaultKind::Eccentricity, 0.05)] {
        jobs.push(Job { scenario: ri, faults: fault_set(&x.nominal, &[(f, v)]) });
        labels.push(format!("{} {} ramp", f.key(), v));
    }
    let outs = x.pair.ema_outputs();
    let traces = run_pool(x.pair, jobs.len(), "figure runs", |w, i| {
        w.ema.simulate(&x.scenarios[jobs[i].scenario], &jobs[i].faults, &outs)
    })?;
    Ok(labels.into_iter().zip(jobs.iter()).zip(traces).map(|((l, j), t)| (l, j.scenario, t)).collect())
}

/// The study's parts repeated with the configured sensor noise (None: not configured), and
/// the runs of both noise floors (the numerical one run before) and of the repetition.
fn sensor_noise_phase(x: &Ctx, single: &[SingleRow], floor: &NoiseFloor) -> Result<(Option<NoiseStudy>, usize)> {
    let floor_runs = 3 * x.cfg.noise_reruns;
    let Some(n) = x.cfg.sensor_noise else { return Ok((None, floor_runs)) };
    let inputs = NoiseInputs {
        pair: x.pair,
        cfg: x.cfg,
        scenarios: &x.scenarios,
        monitors: &x.monitors,
        nominal: &x.nominal,
        single,
        ideal: floor,
    };
    let runs = 2 * floor_runs + 3 * x.cfg.map_g1_levels * x.cfg.map_g2_levels + 3;
    Ok((Some(noise_study(&inputs, n, x.cfg.noise_reruns)?), runs))
}

/// The three-fault identification and its validation, if configured, and its runs.
fn three_fault_phase(x: &Ctx) -> Result<(Option<ThreeFaultStudy>, usize)> {
    let cfg = x.cfg;
    let case = [cfg.fig18_friction, cfg.fig18_coil, cfg.fig18_eccentricity];
    let Some(c) = cfg.three_fault.as_ref() else { return Ok((None, 0)) };
    let t = crate::multi_fault::study(x.pair, &x.monitors, c, case)?;
    let runs = t.map_runs + 3 * (t.validation.cases.len() + 1);
    Ok((Some(t), runs))
}

/// Each fault's range as the FMU declares it (NaN where it declares none).
fn fault_ranges(pair: &Pair) -> Vec<(String, f64, f64)> {
    FaultKind::ALL
        .iter()
        .map(|f| {
            let (a, b) = pair.ema.range(f.var()).unwrap_or((f64::NAN, f64::NAN));
            (f.key().to_string(), a, b)
        })
        .collect()
}

/// Seconds since `t0`.
fn secs(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64()
}

/// Run the whole study.
pub fn run_study(pair: &Pair, cfg: &StudyConfig) -> Result<StudyResults> {
    let t_all = Instant::now();
    let scenarios = map_scenarios();
    let nominal = nominal_faults(pair)?;
    let t0 = Instant::now();
    let monitors = monitor_traces(pair, &scenarios)?;
    let monitor_s = secs(t0);
    let x = Ctx { pair, cfg, scenarios, monitors, nominal };

    let t0 = Instant::now();
    let floor = noise_floor(pair, &x.scenarios, &x.monitors, &x.nominal, cfg.noise_reruns, None)?;
    let single = single_fault_sweeps(&x)?;
    let single_fault_s = secs(t0);
    // the tables over every level; the findings judge the paper's range apart
    let trends = group_trends(&single, Tolerance::Noise(&floor), |_, _| true);
    let rankings = rank(&trends);
    let t0 = Instant::now();
    let (sensor_noise, noise_runs) = sensor_noise_phase(&x, &single, &floor)?;
    let noise_s = secs(t0);

    let t0 = Instant::now();
    let camp = default_campaign(pair, &x.monitors, cfg)?;
    let campaign_s = secs(t0);

    let t0 = Instant::now();
    let (pairs, pair_runs) = pair_search(&x, &camp)?;
    let pair_search_s = secs(t0);

    let t0 = Instant::now();
    let (fig18, fig18_traces) = fig18_case(&x, &camp)?;
    let fig18_s = secs(t0);

    let t0 = Instant::now();
    let (three_fault, three_fault_runs) = three_fault_phase(&x)?;
    let three_fault_s = secs(t0);

    let mut kept = figure_traces(&x)?;
    let runs =
        x.monitors.len() + single.len() + camp.runs.len() + pair_runs + 6 + kept.len() + three_fault_runs + noise_runs;
    kept.extend(
        fig18_traces.into_iter().map(|(ci, t)| (format!("fig18 {}", StdCommand::MAP_COMMANDS[ci].name()), ci, t)),
    );

    let mut results = StudyResults {
        config: cfg.clone(),
        ema_fmu: pair.ema.path.display().to_string(),
        monitor_fmu: pair.monitor.path.display().to_string(),
        nominal: x.nominal.iter().map(|(f, v)| (f.key().to_string(), *v)).collect(),
        ranges: fault_ranges(pair),
        single,
        trends,
        rankings,
        default_maps: camp.default_maps,
        friction_coil_candidates: camp.candidates,
        pairs,
        fig18: Some(fig18),
        three_fault,
        findings: Vec::new(),
        changes: Vec::new(),
        noise_floor: floor,
        sensor_noise,
        timings: Timings {
            monitor_s,
            single_fault_s,
            campaign_s,
            pair_search_s,
            fig18_s,
            three_fault_s,
            noise_s,
            total_s: 0.0,
            runs,
        },
        traces: kept,
        monitors: x.monitors,
    };
    results.findings = findings(&results);
    results.changes = crate::findings::changes(&results)?;
    results.timings.total_s = t_all.elapsed().as_secs_f64();
    Ok(results)
}
