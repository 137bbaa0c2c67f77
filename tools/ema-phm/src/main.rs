//! `ema-phm` command line: a thin layer over the `ema_phm` library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use serde_json::json;

use ema_phm::fault_map::FaultMap;
use ema_phm::identify::{identify, Identification, Interval};
use ema_phm::signals::{short_label, Scenario, StdCommand, Trace, COMMAND, COMMON_OUTPUTS};
use ema_phm::study::{self, MapParam, StudyConfig};
use ema_phm::sweep::{self, Pair};

#[derive(Parser)]
#[command(name = "ema-phm", version, about = "Fault detection and identification for the EMA FMUs (correlation coefficient, FFT, fault maps)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
struct Fmus {
    /// EMA FMU
    #[arg(long, default_value = "dist/ema.fmu")]
    ema: PathBuf,
    /// monitor FMU
    #[arg(long, default_value = "dist/ema_monitor.fmu")]
    monitor: PathBuf,
}

#[derive(Args, Clone, Default)]
struct FaultArgs {
    /// friction factor (multiple of nominal)
    #[arg(long)]
    friction_factor: Option<f64>,
    /// backlash [rad]
    #[arg(long)]
    backlash: Option<f64>,
    /// coil short ratio of phase a
    #[arg(long)]
    coil_short: Option<f64>,
    /// coil short ratio of phase b
    #[arg(long)]
    coil_short_b: Option<f64>,
    /// coil short ratio of phase c
    #[arg(long)]
    coil_short_c: Option<f64>,
    /// static eccentricity ratio
    #[arg(long)]
    eccentricity: Option<f64>,
}

impl FaultArgs {
    fn list(&self) -> Vec<(String, f64)> {
        [
            ("fault.friction_factor", self.friction_factor),
            ("fault.backlash", self.backlash),
            ("fault.coil_short_a", self.coil_short),
            ("fault.coil_short_b", self.coil_short_b),
            ("fault.coil_short_c", self.coil_short_c),
            ("fault.eccentricity", self.eccentricity),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n.to_string(), v)))
        .collect()
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the standard commands (sine, ramp, open-loop step, closed-loop step) on both FMUs:
    /// CSV of the time responses, SVG figures EMA vs monitor, summary table
    Standard {
        #[command(flatten)]
        fmus: Fmus,
        #[command(flatten)]
        faults: FaultArgs,
        #[arg(long, default_value = "report/standard")]
        out: PathBuf,
    },
    /// Reproduce sections 5 and 6 of the paper: report folder with figures, JSON, CSV, findings
    Study {
        #[command(flatten)]
        fmus: Fmus,
        #[arg(long, default_value = "report/study")]
        out: PathBuf,
        /// reduced sweeps (for a quick look)
        #[arg(long)]
        quick: bool,
        /// levels per fault in the single-fault sweeps
        #[arg(long)]
        single_levels: Option<usize>,
        /// friction levels of the fault-map campaign
        #[arg(long)]
        friction_levels: Option<usize>,
        /// coil-short levels of the fault-map campaign
        #[arg(long)]
        coil_levels: Option<usize>,
    },
    /// Identify friction and coil short of a measured case with the three fault maps
    Identify {
        #[command(flatten)]
        fmus: Fmus,
        #[command(flatten)]
        faults: FaultArgs,
        /// fault maps from `ema-phm maps` (default: build them now)
        #[arg(long)]
        maps: Option<PathBuf>,
        /// recorded EMA signals under the sine (CSV: time, control.current_reference[, command.position])
        #[arg(long, requires_all = ["measured_ol_step", "measured_ramp"])]
        measured_sine: Option<PathBuf>,
        /// recorded EMA signals under the open-loop step (CSV: time, user.position[, command.position])
        #[arg(long)]
        measured_ol_step: Option<PathBuf>,
        /// recorded EMA signals under the high-slope ramp (CSV: time, user.velocity[, command.position])
        #[arg(long)]
        measured_ramp: Option<PathBuf>,
        /// print one JSON object
        #[arg(long)]
        json: bool,
    },
    /// Build the default fault maps (friction x coil short) and write them as JSON
    Maps {
        #[command(flatten)]
        fmus: Fmus,
        #[arg(long, default_value = "report/maps.json")]
        out: PathBuf,
        #[arg(long, default_value_t = 8)]
        friction_levels: usize,
        #[arg(long, default_value_t = 6)]
        coil_levels: usize,
    },
    /// Run one command on both FMUs and print C and the spectral lines
    Run {
        #[command(flatten)]
        fmus: Fmus,
        #[command(flatten)]
        faults: FaultArgs,
        /// standard command: sine, ramp, ol_step, cl_step
        #[arg(long, default_value = "ramp")]
        command: String,
        /// command table (CSV with columns time, command.position) instead of a standard command
        #[arg(long)]
        command_csv: Option<PathBuf>,
        /// with --command-csv: open-loop configuration
        #[arg(long)]
        open_loop: bool,
        /// write ema.csv, monitor.csv and figures here
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print the wall time of the default three-map campaign and of the whole study
    Bench {
        #[command(flatten)]
        fmus: Fmus,
        /// also write the study report here
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn interval_json(i: &Interval) -> serde_json::Value {
    json!({"low": i.low, "high": i.high, "estimate": i.estimate})
}

fn load_maps(path: &Path) -> Result<Vec<FaultMap>> {
    let s = std::fs::read_to_string(path).with_context(|| format!("cannot read fault maps {}", path.display()))?;
    let maps: Vec<FaultMap> = serde_json::from_str(&s).with_context(|| format!("{} is not a fault-map file written by `ema-phm maps`", path.display()))?;
    if maps.len() != 3 {
        bail!("{} holds {} maps, expected the 3 default maps", path.display(), maps.len());
    }
    Ok(maps)
}

fn print_identification(id: &Identification, measured: &[(String, f64)], truth: &[(String, f64)], as_json: bool) -> Result<()> {
    if as_json {
        let v = json!({
            "friction_factor": interval_json(&id.g1),
            "coil_short": interval_json(&id.g2),
            "region_empty": id.empty,
            "measured": measured.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "dispersion": id.stages.iter().map(|s| (s.parameter.clone(), json!(s.dispersion))).collect::<serde_json::Map<_, _>>(),
            "stages": id.stages,
            "truth": truth.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        });
        println!("{}", serde_json::to_string(&v)?);
    } else {
        for (k, v) in measured {
            println!("measured {k} = {v:.6}");
        }
        let iv = |b: Option<(f64, f64)>| b.map(|(a, b)| format!("[{a:.4}, {b:.4}]")).unwrap_or_else(|| "empty".into());
        for s in &id.stages {
            println!(
                "after {:<30} (P {:.6} +- {:.2e}): friction {:<18} coil {:<18} {:.1} % of the plane left",
                s.parameter, s.measured, s.dispersion, iv(s.g1), iv(s.g2), 100.0 * s.area_fraction
            );
        }
        let show = |n: &str, i: &Interval| match (i.low, i.high) {
            (Some(a), Some(b)) => println!("{n:<16} [{a:.4}, {b:.4}]  estimate {:.4}", i.estimate),
            _ => println!("{n:<16} region empty  estimate {:.4}", i.estimate),
        };
        show("friction_factor", &id.g1);
        show("coil_short", &id.g2);
        if !truth.is_empty() {
            println!("truth: {}", truth.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "));
        }
    }
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Standard { fmus, faults, out } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            let table = ema_phm::standard::run_standard(&pair, &faults.list(), &out)?;
            print!("{table}");
            println!("wrote {}", out.display());
        }
        Cmd::Study { fmus, out, quick, single_levels, friction_levels, coil_levels } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            let mut cfg = if quick { StudyConfig::quick() } else { StudyConfig::default() };
            for (v, slot) in [(single_levels, &mut cfg.single_levels), (friction_levels, &mut cfg.map_g1_levels), (coil_levels, &mut cfg.map_g2_levels)] {
                if let Some(v) = v {
                    if v < 2 {
                        bail!("a sweep needs at least 2 levels (got {v})");
                    }
                    *slot = v;
                }
            }
            let r = study::run_study(&pair, &cfg)?;
            ema_phm::report::write_study(&r, &out)?;
            print!("{}", ema_phm::report::findings_text(&r));
            let agree = r.findings.iter().filter(|f| f.agrees == Some(true)).count();
            println!("{agree} of {} findings agree; {} runs in {:.1} s; report in {}", r.findings.len(), r.timings.runs, r.timings.total_s, out.join("report.md").display());
        }
        Cmd::Identify { fmus, faults, maps, measured_sine, measured_ol_step, measured_ramp, json } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            // validate the measured case before building the maps
            for (n, v) in faults.list() {
                pair.ema.check_value(&n, v)?;
            }
            for p in [&measured_sine, &measured_ol_step, &measured_ramp].into_iter().flatten() {
                if !p.is_file() {
                    bail!("measured CSV not found: {}", p.display());
                }
            }
            let params = MapParam::paper_default();
            let cfg = StudyConfig::default();
            let scen = study::map_scenarios();
            let monitors = sweep::monitor_traces(&pair, &scen)?;
            let maps = match maps {
                Some(p) => load_maps(&p)?,
                None => study::default_campaign(&pair, &monitors, &cfg)?.default_maps.into_iter().map(|m| m.map).collect(),
            };
            let (values, truth) = if let (Some(s), Some(o), Some(r)) = (&measured_sine, &measured_ol_step, &measured_ramp) {
                if !faults.list().is_empty() {
                    bail!("give either fault levels (an EMA FMU run) or --measured-* CSV files, not both");
                }
                let v = vec![study::measured_from_csv(&pair, &params[0], s)?, study::measured_from_csv(&pair, &params[1], o)?, study::measured_from_csv(&pair, &params[2], r)?];
                (v, Vec::new())
            } else {
                if faults.friction_factor.is_none() || faults.coil_short.is_none() {
                    bail!("identify needs --friction-factor and --coil-short (the measured case), or --measured-sine/--measured-ol-step/--measured-ramp CSV files");
                }
                let nominal = study::nominal_faults(&pair)?;
                let mut set: Vec<(String, f64)> = study::fault_set(&nominal, &[]);
                for (n, v) in faults.list() {
                    match set.iter_mut().find(|(m, _)| *m == n) {
                        Some(p) => p.1 = v,
                        None => set.push((n, v)),
                    }
                }
                for (n, v) in &set {
                    pair.ema.check_value(n, *v)?;
                }
                let (v, _) = study::measure_case(&pair, &monitors, &set, &params)?;
                (v, faults.list())
            };
            let id = identify(&maps, &values, cfg.identify_resolution).map_err(|e| anyhow!("identification: {e}"))?;
            let measured: Vec<(String, f64)> = params.iter().map(|p| p.label()).zip(values).collect();
            print_identification(&id, &measured, &truth, json)?;
        }
        Cmd::Maps { fmus, out, friction_levels, coil_levels } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            let cfg = StudyConfig { map_g1_levels: friction_levels, map_g2_levels: coil_levels, ..Default::default() };
            let monitors = sweep::monitor_traces(&pair, &study::map_scenarios())?;
            let c = study::default_campaign(&pair, &monitors, &cfg)?;
            if let Some(d) = out.parent() {
                std::fs::create_dir_all(d).ok();
            }
            let maps: Vec<&FaultMap> = c.default_maps.iter().map(|m| &m.map).collect();
            std::fs::write(&out, serde_json::to_string_pretty(&maps)?).with_context(|| format!("cannot write {}", out.display()))?;
            for m in &c.default_maps {
                println!("{:<40} usable {:<5} non-intersecting {:<5} spread {:.3e} {}", m.param.label(), m.quality.usable, m.quality.non_intersecting, m.quality.spread, m.quality.reason);
            }
            println!("wrote {}", out.display());
        }
        Cmd::Run { fmus, faults, command, command_csv, open_loop, out } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            let sc = match command_csv {
                Some(p) => {
                    let t = Trace::read_csv(&p, &[COMMAND])?;
                    let t0 = t.time[0];
                    Scenario::from_table("csv", t.time.iter().map(|x| x - t0).collect(), t.get(COMMAND).unwrap().to_vec(), !open_loop, ema_phm::signals::DEFAULT_DT)
                }
                None => StdCommand::from_name(&command).ok_or_else(|| anyhow!("unknown command `{command}` (sine, ramp, ol_step, cl_step)"))?.scenario(),
            };
            let res = ema_phm::standard::run_pairs(&pair, std::slice::from_ref(&sc), &faults.list())?;
            let (e, m, a) = &res[0];
            for s in COMMON_OUTPUTS {
                println!("C {:<20} {:.6}", short_label(s), a.c(s));
            }
            for (name, l) in [("motor velocity", &a.motor_lines), ("user velocity", &a.user_lines)] {
                if let Some(l) = l {
                    println!("{name} spectrum (resolution {:.3} Hz):", l.resolution);
                    for ((n, _), line) in ema_phm::spectrum::LINE_NAMES.iter().zip(l.all()) {
                        println!("  {n:<7} {:>10.2} Hz  amplitude {:.4e}", line.freq, line.amp);
                    }
                }
            }
            if let Some(out) = out {
                std::fs::create_dir_all(&out)?;
                e.write_csv(&out.join("ema.csv"))?;
                m.write_csv(&out.join("monitor.csv"))?;
                ema_phm::standard::time_figures(&sc, &sc.name, e, m, &out)?;
                println!("wrote {}", out.display());
            }
        }
        Cmd::Bench { fmus, out } => {
            let pair = Pair::open(&fmus.ema, &fmus.monitor)?;
            let cfg = StudyConfig::default();
            let t = Instant::now();
            let monitors = sweep::monitor_traces(&pair, &study::map_scenarios())?;
            let c = study::default_campaign(&pair, &monitors, &cfg)?;
            let campaign = t.elapsed().as_secs_f64();
            println!(
                "default three-map campaign: {} x {} fault levels x 3 commands = {} EMA runs + 3 monitor runs: {:.2} s wall ({} threads)",
                c.g1_levels.len(), c.g2_levels.len(), c.runs.len(), campaign, rayon::current_num_threads()
            );
            let t = Instant::now();
            let r = study::run_study(&pair, &cfg)?;
            if let Some(out) = out {
                ema_phm::report::write_study(&r, &out)?;
            }
            println!("whole study: {} runs: {:.2} s wall", r.timings.runs, t.elapsed().as_secs_f64());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    // behave like a Unix filter when the reader goes away (`ema-phm run | head`)
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ema-phm: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
