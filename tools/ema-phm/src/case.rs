//! Identification of one case: with the paper's three friction x coil short maps (built now,
//! or read from a file written by `ema-phm maps`; the reproduction of section 6), and, for an
//! EMA FMU run, with the three-fault method of `multi_fault` (friction, coil short with its
//! phase, eccentricity; its maps built once into a cache file). The measured parameters come
//! from an EMA FMU run at given fault levels or from recorded CSV signals.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

use crate::campaign::{default_campaign, map_scenarios, measure_case, MapParam};
use crate::config::StudyConfig;
use crate::fault_map::FaultMap;
use crate::identify::{identify, Identification};
use crate::levels::{fault_set, nominal_faults};
use crate::measured::measured_from_csv;
use crate::multi_fault::{self, MapsSource, MultiFaultConfig, MultiFaultResult, SensorNoise};
use crate::sweep::{monitor_traces, Pair};
use crate::trace::Trace;

/// Values labelled by fault variable or map parameter.
pub type Labelled = Vec<(String, f64)>;

/// Where the measured case comes from.
pub enum Source {
    /// an EMA FMU run at these fault levels (the others nominal)
    Faults(Vec<(String, f64)>),
    /// recorded EMA signals under the sine, the open-loop step and the ramp
    Csv { sine: PathBuf, ol_step: PathBuf, ramp: PathBuf },
}

/// The three-fault identification of a case simulated with the EMA FMU.
pub struct ThreeFaultCase {
    /// friction, coil short (level in the shorted phase), the phase, eccentricity, consistency
    pub result: MultiFaultResult,
    /// the sensor noise the case was simulated with (that of the maps) and its seed
    pub noise: SensorNoise,
    /// the noise seed
    pub seed: u32,
    /// whether the maps were read from the cache file or built now
    pub maps: MapsSource,
}

/// The identification of a case with what it was computed from.
pub struct Case {
    /// the paper's two-fault identification (friction, coil short in phase a)
    pub identification: Identification,
    /// the three-fault identification (None for recorded signals: see `three_fault_unavailable`)
    pub three_fault: Option<ThreeFaultCase>,
    /// why there is no three-fault identification
    pub three_fault_unavailable: Option<String>,
    /// the measured parameter of each map, labelled
    pub measured: Labelled,
    /// the fault levels of an FMU run (empty for recorded signals)
    pub truth: Labelled,
}

/// Read the three maps of a file written by `ema-phm maps` (the file, or the folder holding
/// maps.json).
pub fn load_maps(path: &Path) -> Result<Vec<FaultMap>> {
    let file = if path.is_dir() { path.join("maps.json") } else { path.to_path_buf() };
    let s = std::fs::read_to_string(&file).with_context(|| format!("cannot read fault maps {}", file.display()))?;
    let maps: Vec<FaultMap> = serde_json::from_str(&s)
        .with_context(|| format!("{} is not a fault-map file written by `ema-phm maps`", file.display()))?;
    if maps.len() != 3 {
        bail!("{} holds {} maps, expected the 3 default maps", file.display(), maps.len());
    }
    Ok(maps)
}

/// Check the case before the (long) map campaign: fault values in the FMU's ranges, the
/// files present, friction and coil short given for an FMU run.
fn check_source(pair: &Pair, source: &Source) -> Result<()> {
    match source {
        Source::Faults(f) => {
            for (n, v) in f {
                pair.ema.check_value(n, *v)?;
            }
            let has = |n: &str| f.iter().any(|(m, _)| m == n);
            if !has("fault.friction_factor") || !has("fault.coil_short_a") {
                bail!(
                    "identify needs --friction-factor and --coil-short-a (the \
                    measured case), or \
                    --measured-sine/--measured-ol-step/--measured-ramp CSV files"
                );
            }
        }
        Source::Csv { sine, ol_step, ramp } => {
            for p in [sine, ol_step, ramp] {
                if !p.is_file() {
                    bail!("measured CSV not found: {}", p.display());
                }
            }
        }
    }
    Ok(())
}

/// The measured parameters of the case, one per map of `params`, and its truth.
fn measure(pair: &Pair, monitors: &[Trace], source: &Source, params: &[MapParam; 3]) -> Result<(Vec<f64>, Labelled)> {
    match source {
        Source::Csv { sine, ol_step, ramp } => {
            let v = [sine, ol_step, ramp]
                .iter()
                .zip(params)
                .map(|(p, m)| measured_from_csv(pair, m, p))
                .collect::<Result<Vec<f64>>>()?;
            Ok((v, Vec::new()))
        }
        Source::Faults(given) => {
            let mut set = fault_set(&nominal_faults(pair)?, &[]);
            for (n, v) in given {
                match set.iter_mut().find(|(m, _)| m == n) {
                    Some(p) => p.1 = *v,
                    None => set.push((n.clone(), *v)),
                }
            }
            for (n, v) in &set {
                pair.ema.check_value(n, *v)?;
            }
            let (v, _) = measure_case(pair, monitors, &set, params)?;
            Ok((v, given.clone()))
        }
    }
}

/// The three-fault identification of an FMU run at `given` (the others nominal), simulated
/// with the maps' sensor noise and the seed of the study's Fig. 18 case.
fn three_fault(
    pair: &Pair,
    monitors: &[Trace],
    given: &[(String, f64)],
    cache: Option<&Path>,
) -> Result<ThreeFaultCase> {
    let cfg = MultiFaultConfig::default();
    let (maps, source) = multi_fault::load_or_build(pair, monitors, &cfg, cache)?;
    let seed = multi_fault::CASE_SEED;
    let measured = multi_fault::measure(pair, monitors, given, cfg.noise, seed)?;
    let result = multi_fault::identify(&maps, &measured, &cfg.options)?;
    Ok(ThreeFaultCase { result, noise: cfg.noise, seed, maps: source })
}

/// Identify a case: friction and coil short with the paper's maps (from `maps`, or built now
/// with the default campaign), and for an FMU run the three faults with the three-fault maps
/// (read from `three_fault_maps` if it holds them, else built and written there).
pub fn identify_case(
    pair: &Pair,
    source: &Source,
    maps: Option<&Path>,
    three_fault_maps: Option<&Path>,
) -> Result<Case> {
    check_source(pair, source)?;
    let params = MapParam::paper_default();
    let cfg = StudyConfig::default();
    let monitors = monitor_traces(pair, &map_scenarios())?;
    let maps = match maps {
        Some(p) => load_maps(p)?,
        None => default_campaign(pair, &monitors, &cfg)?.default_maps.into_iter().map(|m| m.map).collect(),
    };
    let (values, truth) = measure(pair, &monitors, source, &params)?;
    let identification =
        identify(&maps, &values, cfg.identify_resolution).map_err(|e| anyhow!("identification: {e}"))?;
    let measured = params.iter().map(|p| p.label()).zip(values).collect();
    let (three_fault, three_fault_unavailable) = match source {
        Source::Faults(given) => (Some(three_fault(pair, &monitors, given, three_fault_maps)?), None),
        Source::Csv { .. } => (
            None,
            Some(
                "the three-fault method reads the motor torque, motor position and phase currents under the \
                ramp, which the recorded files do not hold; only the paper's two-fault identification is made"
                    .to_string(),
            ),
        ),
    };
    Ok(Case { identification, three_fault, three_fault_unavailable, measured, truth })
}
