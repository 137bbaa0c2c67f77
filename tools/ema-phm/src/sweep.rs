//! Campaigns of FMU runs: the EMA under a list of (scenario, fault levels) jobs against the
//! monitor on the same scenario, in parallel on all cores (rayon; one EMA and one monitor FMU
//! instance per worker), with a progress bar (indicatif). Each run is reduced to its
//! `RunAnalysis`.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::analysis::{analyse, MotorData, RunAnalysis};
use crate::fmu_runner::FmuInstance;
use crate::model_description::FmuSpec;
use crate::scenario::Scenario;
use crate::signals::{COMMON_OUTPUTS, CURRENTS};
use crate::trace::Trace;

/// The EMA and monitor FMUs of a campaign.
#[derive(Clone)]
pub struct Pair {
    pub ema: Arc<FmuSpec>,
    pub monitor: Arc<FmuSpec>,
    pub motor: MotorData,
}

impl Pair {
    pub fn open(ema: &std::path::Path, monitor: &std::path::Path) -> Result<Pair> {
        let ema = Arc::new(FmuSpec::open(ema)?);
        let monitor = Arc::new(FmuSpec::open(monitor)?);
        for s in COMMON_OUTPUTS {
            ema.var(s)?;
            monitor.var(s)?;
        }
        let mut motor = MotorData::default();
        if let Some(p) = ema.vars.get("motor.pole_pairs").and_then(|v| v.start) {
            motor.pole_pairs = p;
        }
        Ok(Pair { ema, monitor, motor })
    }

    /// Outputs recorded from the EMA: the common ones plus the phase currents it has.
    pub fn ema_outputs(&self) -> Vec<String> {
        let mut v: Vec<String> = COMMON_OUTPUTS.iter().map(|s| s.to_string()).collect();
        v.extend(CURRENTS.iter().filter(|c| self.ema.has(c)).map(|s| s.to_string()));
        v
    }

    pub fn monitor_outputs(&self) -> Vec<String> {
        COMMON_OUTPUTS.iter().map(|s| s.to_string()).collect()
    }
}

/// A job: one EMA run with these fault levels under scenario `scenario` (index).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    pub scenario: usize,
    pub faults: Vec<(String, f64)>,
}

/// The per-worker FMU instances.
pub struct Worker {
    pub ema: FmuInstance,
    pub monitor: FmuInstance,
}

fn progress(len: usize, label: &str) -> ProgressBar {
    let pb = if std::env::var_os("EMA_PHM_NO_PROGRESS").is_some() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(len as u64)
    };
    pb.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}")
            .unwrap()
            .progress_chars("=> "),
    );
    pb.set_message(label.to_string());
    pb
}

/// Run `n` tasks on a pool of workers (one FMU instance of each kind per worker).
pub fn run_pool<T: Send>(
    pair: &Pair,
    n: usize,
    label: &str,
    task: impl Fn(&mut Worker, usize) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let pb = progress(n, label);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..n).map(|_| None).collect());
    let workers = rayon::current_num_threads().min(n).max(1);
    let failed = std::sync::atomic::AtomicBool::new(false);
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| {
                let mut worker = match FmuInstance::new(pair.ema.clone())
                    .and_then(|ema| Ok(Worker { ema, monitor: FmuInstance::new(pair.monitor.clone())? }))
                {
                    Ok(w) => w,
                    Err(e) => {
                        let i = next.fetch_add(1, Ordering::SeqCst);
                        if i < n {
                            results.lock().unwrap()[i] = Some(Err(e));
                        }
                        failed.store(true, Ordering::SeqCst);
                        return;
                    }
                };
                loop {
                    if failed.load(Ordering::SeqCst) {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= n {
                        return;
                    }
                    let r = task(&mut worker, i);
                    if r.is_err() {
                        failed.store(true, Ordering::SeqCst);
                    }
                    results.lock().unwrap()[i] = Some(r);
                    pb.inc(1);
                }
            });
        }
    });
    pb.finish_and_clear();
    let results = results.into_inner().unwrap();
    let mut out = Vec::with_capacity(n);
    // report the first error in job order
    for r in results.iter() {
        if let Some(Err(e)) = r {
            return Err(anyhow!("{e:#}"));
        }
    }
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Some(Ok(v)) => out.push(v),
            _ => return Err(anyhow!("run {i} of `{label}` did not complete")),
        }
    }
    Ok(out)
}

/// Monitor traces for each scenario (the monitor has no faults: one run per scenario).
pub fn monitor_traces(pair: &Pair, scenarios: &[Scenario]) -> Result<Vec<Trace>> {
    let outs = pair.monitor_outputs();
    run_pool(pair, scenarios.len(), "monitor runs", |w, i| w.monitor.simulate(&scenarios[i], &[], &outs))
}

/// Run a list of EMA jobs against the monitor and reduce each.
pub fn run_jobs(
    pair: &Pair,
    scenarios: &[Scenario],
    monitors: &[Trace],
    jobs: &[Job],
    label: &str,
) -> Result<Vec<RunAnalysis>> {
    for j in jobs {
        for (name, v) in &j.faults {
            pair.ema.check_value(name, *v)?;
        }
    }
    let outs = pair.ema_outputs();
    run_pool(pair, jobs.len(), label, |w, i| {
        let job = &jobs[i];
        let sc = &scenarios[job.scenario];
        let tr = w.ema.simulate(sc, &job.faults, &outs)?;
        analyse(sc, &job.faults, &tr, &monitors[job.scenario], pair.motor)
    })
}
