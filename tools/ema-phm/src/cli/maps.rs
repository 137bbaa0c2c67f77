//! `ema-phm maps`: the default fault maps (friction x coil short) written as
//! `<out>/maps.json`, reusable by `identify --maps`; with `--health`, the health FMU's maps
//! (`<out>/health_maps.json`, `phm::online::HealthMaps`), which `fmu-pack` puts into
//! `ema_health.fmu`'s `resources/`.
//!
//! The health maps tabulate what the health FMU reads online: C of the six common signals
//! over a window of whole periods of the standard sine, sampled at the health FMU's step,
//! taken once the response is periodic, on a grid over friction x coil short (phase a) x
//! eccentricity. The window is the run's last `window` seconds, starting at `settle`: over
//! whole periods of a periodic response C does not depend on where the window starts, which
//! is why the online window may read them at any step (`phm::online`'s documentation).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use ema_phm::campaign::{default_campaign, map_scenarios};
use ema_phm::config::StudyConfig;
use ema_phm::fault_map::FaultMap;
use ema_phm::sweep::monitor_traces;
use serde_json::json;

use super::{print_json, Fmus, Format, FormatArg};

#[derive(Args)]
pub struct MapsArgs {
    #[command(flatten)]
    fmus: Fmus,
    /// folder for maps.json (a folder, as for every other subcommand)
    #[arg(long, default_value = "report/maps")]
    out: PathBuf,
    #[arg(long, default_value_t = 8)]
    friction_levels: usize,
    #[arg(long, default_value_t = 6)]
    coil_levels: usize,
    #[command(flatten)]
    format: FormatArg,
    /// write the health FMU's maps (health_maps.json) instead of the default maps
    #[arg(long)]
    health: bool,
    /// health maps: the sample period, the health FMU's communication step (s)
    #[arg(long, default_value_t = 1e-4)]
    health_step: f64,
    /// health maps: the window (s), a whole number of the sine's 50 ms periods
    #[arg(long, default_value_t = 0.1)]
    health_window: f64,
    /// health maps: the window's start (s), once the sine's response is periodic
    #[arg(long, default_value_t = 0.2)]
    health_settle: f64,
    /// health maps: points per axis of the estimate's search grid (the estimate's cost grows
    /// with its cube: 9 costs about 0.5 ms per estimate, 21 about 15 ms)
    #[arg(long, default_value_t = 9)]
    health_resolution: usize,
}

/// `--out` used to be the file itself: refuse a .json path rather than make a folder of it.
fn maps_file(out: &Path) -> Result<PathBuf> {
    if out.extension().is_some_and(|e| e == "json") {
        bail!(
            "--out is the folder that receives maps.json, not the file: give `--out {}`",
            out.parent().map(|p| p.display().to_string()).filter(|s| !s.is_empty()).unwrap_or_else(|| ".".into())
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    Ok(out.join("maps.json"))
}

pub fn run(a: MapsArgs) -> Result<()> {
    if a.health {
        return health::run(&a);
    }
    let file = maps_file(&a.out)?;
    let pair = a.fmus.open()?;
    let cfg = StudyConfig { map_g1_levels: a.friction_levels, map_g2_levels: a.coil_levels, ..Default::default() };
    let monitors = monitor_traces(&pair, &map_scenarios())?;
    let c = default_campaign(&pair, &monitors, &cfg)?;
    let maps: Vec<&FaultMap> = c.default_maps.iter().map(|m| &m.map).collect();
    std::fs::write(&file, serde_json::to_string_pretty(&maps)?)
        .with_context(|| format!("cannot write {}", file.display()))?;
    match a.format.format {
        Format::Text => {
            for m in &c.default_maps {
                println!(
                    "{:<40} usable {:<5} non-intersecting {:<5} spread {:.3e} {}",
                    m.param.label(),
                    m.quality.usable,
                    m.quality.non_intersecting,
                    m.quality.spread,
                    m.quality.reason
                );
            }
            println!("wrote {}", file.display());
            Ok(())
        }
        Format::Json => {
            let q: Vec<_> =
                c.default_maps.iter().map(|m| json!({"parameter": m.param.label(), "quality": m.quality})).collect();
            print_json(&json!({ "out": a.out, "file": file, "maps": q }))
        }
    }
}

/// The health FMU's maps.
mod health {
    use anyhow::{bail, Context, Result};
    use ema_phm::correlation::correlation;
    use ema_phm::faults::linspace;
    use ema_phm::scenario::{Scenario, StdCommand};
    use ema_phm::signals::COMMON_OUTPUTS;
    use ema_phm::sweep::run_pool;
    use ema_phm::trace::Trace;
    use phm::estimate::{Axis, ErrorModel, EstimateOptions, Feature, FeatureMaps};
    use phm::online::{FeatureSource, HealthMaps, CHANNELS, FAULTS};

    use super::{print_json, Format, MapsArgs};

    /// The grid: friction 1..8 by 0.5, coil short 0..0.1 by 0.02, eccentricity 0..0.1 by 1/30.
    fn axes() -> Vec<Axis> {
        let levels = [linspace(1.0, 8.0, 15), linspace(0.0, 0.1, 6), linspace(0.0, 0.1, 4)];
        FAULTS.iter().zip(levels).map(|(n, l)| Axis { name: n.to_string(), levels: l }).collect()
    }

    /// The unmodelled fault the error model tolerates: a backlash of 2e-5 rad (twice the
    /// nominal), as the three-fault identification does.
    const UNMODELLED_BACKLASH: f64 = 2e-5;

    fn scenario(a: &MapsArgs) -> Scenario {
        let mut sc = StdCommand::Sine.scenario();
        sc.duration = a.health_settle + a.health_window;
        sc.dt = a.health_step;
        sc.steady_from = a.health_settle;
        sc
    }

    /// C of the six signals over the last `n` samples of an EMA trace against the monitor's.
    fn features(ema: &Trace, mon: &Trace, n: usize) -> Result<[f64; CHANNELS]> {
        let k0 = ema.len() - n;
        let mut c = [0.0; CHANNELS];
        for (k, s) in COMMON_OUTPUTS.iter().enumerate() {
            let (x, y) = (ema.get(s).context("EMA signal")?, mon.get(s).context("monitor signal")?);
            c[k] = correlation(&x[k0..], &y[k0..], &ema.time[k0..])
                .with_context(|| format!("C of {s} over the health window"))?;
        }
        Ok(c)
    }

    pub fn run(a: &MapsArgs) -> Result<()> {
        let periods = a.health_window * 20.0;
        if (periods - periods.round()).abs() > 1e-9 || periods < 1.0 {
            bail!("--health-window {} s is not a whole number of the sine's 0.05 s periods", a.health_window);
        }
        let pair = a.fmus.open()?;
        let sc = scenario(a);
        let n = (a.health_window / a.health_step).round() as usize + 1;
        let outs: Vec<String> = COMMON_OUTPUTS.iter().map(|s| s.to_string()).collect();
        let mon = run_pool(&pair, 1, "monitor run", |w, _| w.monitor.simulate(&sc, &[], &outs))?.remove(0);
        let probe = FeatureMaps::new(axes(), vec![])?;
        let nominal = pair.ema.start("fault.backlash")?;
        let fault_set = |x: &[f64], backlash: f64| -> Vec<(String, f64)> {
            let mut v: Vec<(String, f64)> = FAULTS.iter().zip(x).map(|(n, v)| (n.to_string(), *v)).collect();
            v.push(("fault.backlash".into(), backlash));
            v
        };
        // the nodes, then the nominal case with the unmodelled backlash
        let mut jobs: Vec<Vec<(String, f64)>> =
            (0..probe.nodes()).map(|i| fault_set(&probe.node(i), nominal)).collect();
        jobs.push(fault_set(&[1.0, 0.0, 0.0], UNMODELLED_BACKLASH));
        let runs = run_pool(&pair, jobs.len(), "health maps", |w, i| {
            let tr = w.ema.simulate(&sc, &jobs[i], &outs)?;
            features(&tr, &mon, n)
        })?;
        let (nodes, extra) = runs.split_at(probe.nodes());
        let feature = |k: usize| Feature {
            name: format!("C {} / sine, window {} s", COMMON_OUTPUTS[k], a.health_window),
            values: nodes.iter().map(|c| c[k]).collect(),
        };
        let maps = FeatureMaps::new(axes(), (0..CHANNELS).map(feature).collect())?;
        let health = HealthMaps {
            command: StdCommand::Sine.name().into(),
            sample_period: a.health_step,
            window_samples: n,
            settle: a.health_settle,
            sources: (0..CHANNELS).map(FeatureSource::Correlation).collect(),
            errors: error_model(&maps, &nodes[0], &extra[0]),
            maps,
            options: EstimateOptions { resolution: a.health_resolution, ..EstimateOptions::default() },
        };
        health.check().map_err(anyhow::Error::msg)?;
        write(a, &health)
    }

    /// The error of each feature: the maps' interpolation error and the unmodelled backlash's
    /// effect at nominal, in quadrature. The FMU's sensors are noise-free by default
    /// (`sensor.*_noise` = 0), so the noise term is 0: a run with noise on is then flagged
    /// by the consistency figure rather than hidden by a noise term made up here.
    fn error_model(maps: &FeatureMaps, nominal: &[f64; CHANNELS], backlash: &[f64; CHANNELS]) -> ErrorModel {
        ErrorModel {
            noise: vec![0.0; CHANNELS],
            interpolation: maps.interpolation_error(),
            unmodelled: (0..CHANNELS).map(|k| (backlash[k] - nominal[k]).abs()).collect(),
        }
    }

    fn write(a: &MapsArgs, health: &HealthMaps) -> Result<()> {
        std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
        let file = a.out.join("health_maps.json");
        std::fs::write(&file, serde_json::to_string_pretty(health)? + "\n")
            .with_context(|| format!("cannot write {}", file.display()))?;
        let sigma: Vec<f64> = (0..CHANNELS).map(|i| health.errors.sigma(i)).collect();
        match a.format.format {
            Format::Text => {
                for (f, s) in health.maps.features.iter().zip(&sigma) {
                    let (lo, hi) =
                        f.values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
                    println!("{:<50} range [{lo:.6}, {hi:.6}] sigma {s:.3e}", f.name);
                }
                println!("wrote {}", file.display());
                Ok(())
            }
            Format::Json => print_json(&serde_json::json!({ "file": file, "sigma": sigma })),
        }
    }
}
