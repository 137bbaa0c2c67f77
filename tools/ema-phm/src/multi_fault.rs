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
//!   and phases 120 electrical degrees apart put this phasor 240 degrees apart, so it tells
//!   which phase is shorted (measured: 130, -110 and 10 degrees for a 0.02 short in a, b, c).
//!
//! The maps are tabulated for a short in each phase (the eccentricity breaks the symmetry
//! between phases, so one phase's maps cannot stand for the others); the phase whose maps
//! explain the case best (smallest chi^2) is the identified one.

use anyhow::{anyhow, bail, Result};
use phm::estimate::{
    estimate, Axis, ErrorModel, Estimate, EstimateOptions, FaultEstimate, Feature, FeatureMaps, Interpolation,
};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::analysis::{fundamental_guess, steady_spectrum, MotorData};
use crate::campaign::map_scenarios;
use crate::correlation::correlation;
use crate::levels::nominal_faults;
use crate::scenario::Scenario;
use crate::signals::{
    CURRENTS, CURRENT_REFERENCE, MOTOR_POSITION, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION, USER_VELOCITY,
};
use crate::spectrum::{refined_line, LineId};
use crate::sweep::{run_pool, Pair};
use crate::trace::Trace;

pub const FRICTION: &str = "fault.friction_factor";

/// Noise seeds of the map nodes, the noise reruns, the interpolation checks and the
/// validation cases: apart, so that no two runs share a noise sequence.
const NODE_SEEDS: u32 = 1;
const RERUN_SEEDS: u32 = 100_000;
const CHECK_SEEDS: u32 = 200_000;
const VALIDATION_SEEDS: u32 = 300_000;
pub const ECCENTRICITY: &str = "fault.eccentricity";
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
}

impl SensorNoise {
    pub const NONE: SensorNoise = SensorNoise { position: 0.0, speed: 0.0 };

    /// The noise the study identifies under, an assumption stated with its basis (the paper
    /// names ADC, electrical noise and offset but gives no levels): the surface position from
    /// an RVDT read by a 16-bit converter over its +-0.5 rad stroke, 1 LSB = 1.5e-5 rad, with
    /// noise of about 1.3 LSB (2e-5 rad); the motor speed from a resolver-to-digital
    /// converter, noise 0.1 % of the 530 rad/s the ramp reaches (0.5 rad/s). Both uniform in
    /// +-amplitude, drawn afresh at every internal step of the model's loops.
    pub const REALISTIC: SensorNoise = SensorNoise { position: 2e-5, speed: 0.5 };

    fn params(&self, seed: u32) -> Vec<(String, f64)> {
        if self.position == 0.0 && self.speed == 0.0 {
            return Vec::new();
        }
        vec![
            ("sensor.position_noise".into(), self.position),
            ("sensor.speed_noise".into(), self.speed),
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
            // Six friction levels suffice (its estimate errs by 0.5 % of the range); the coil
            // short gets nine: on 20 validation cases its largest error was 4.9 % of the range
            // with these levels and 7.5 % with 8 x 5 x 5 (seed 2026), 9.8 % and 13.4 % with
            // another draw (seed 7), at the same number of runs within 40 %.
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

/// The features of a case from its three EMA runs (sine, open-loop step, ramp; the order of
/// `map_scenarios`) and the monitor's runs on the same scenarios.
pub fn features(scenarios: &[Scenario], ema: &[Trace], monitor: &[Trace], motor: MotorData) -> Result<Vec<f64>> {
    let c = |k: usize, signal: &str| -> Result<f64> {
        let (a, b) = (ema[k].get(signal), monitor[k].get(signal));
        let (a, b) = a.zip(b).ok_or_else(|| anyhow!("`{signal}` was not recorded"))?;
        correlation(a, b, &ema[k].time).map_err(|e| anyhow!("C of {signal} under {}: {e}", scenarios[k].name))
    };
    let (sine, ol_step, ramp) = (0, 1, 2);
    let (sc, tr) = (&scenarios[ramp], &ema[ramp]);
    let (guess, _) = fundamental_guess(sc, tr, motor);
    let spectrum = steady_spectrum(sc, tr, MOTOR_VELOCITY);
    let lines = spectrum
        .as_ref()
        .and_then(|s| s.lines(guess))
        .ok_or_else(|| anyhow!("no f_M line in the ramp's motor-velocity spectrum"))?;
    // the located lines' amplitudes read at their peaks, not at a bin (see refined_line)
    let w = tr.get(MOTOR_VELOCITY).expect("the spectrum had it");
    let steady = &w[sc.steady_index().min(w.len())..w.len().saturating_sub(1)];
    let resolution = lines.resolution;
    let refined = |id: LineId| {
        let l = lines.get(id);
        refined_line(steady, tr.dt(), l.freq, resolution).map_or(f64::NAN, |r| r.amp)
    };
    let (re, im) = angle_phasor(sc, tr, MOTOR_TORQUE, 2.0 * motor.pole_pairs)?;
    let [ia, ib] = phase_current_balance(sc, tr)?;
    Ok(vec![
        c(sine, CURRENT_REFERENCE)?,
        c(ol_step, USER_POSITION)?,
        c(ramp, USER_VELOCITY)?,
        c(ramp, MOTOR_TORQUE)?,
        refined(LineId::Sub3),
        refined(LineId::Sub6),
        re,
        im,
        ia,
        ib,
    ])
}

/// The rms current of phases a and b over the steady part, relative to the mean rms of the
/// three, minus one (phase c's follows: the three sum to zero). A shorted phase draws more
/// (measured +3.4 % for a 0.01 short, the other two less).
fn phase_current_balance(sc: &Scenario, tr: &Trace) -> Result<[f64; 2]> {
    let i0 = sc.steady_index();
    let rms = CURRENTS
        .map(|name| {
            let x = tr.get(name).ok_or_else(|| anyhow!("`{name}` was not recorded"))?;
            let x = &x[i0.min(x.len())..];
            Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt())
        })
        .into_iter()
        .collect::<Result<Vec<f64>>>()?;
    let mean = rms.iter().sum::<f64>() / 3.0;
    if mean.is_nan() || mean <= 0.0 {
        bail!("no phase current flows in the steady part of {}", sc.name);
    }
    Ok([rms[0] / mean - 1.0, rms[1] / mean - 1.0])
}

/// Phasor of `signal` (mean removed) at `order` times the motor angle, over the scenario's
/// steady part: 2/N sum x e^(-j order theta_M).
fn angle_phasor(sc: &Scenario, tr: &Trace, signal: &str, order: f64) -> Result<(f64, f64)> {
    let (x, th) = tr.get(signal).zip(tr.get(MOTOR_POSITION)).ok_or_else(|| anyhow!("`{signal}` not recorded"))?;
    let i0 = sc.steady_index().min(x.len());
    let (x, th) = (&x[i0..], &th[i0..]);
    if x.len() < 16 {
        bail!("the steady part of {} is too short for the torque phasor", sc.name);
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (v, t) in x.iter().zip(th) {
        let (s, c) = (order * t).sin_cos();
        re += (v - mean) * c;
        im -= (v - mean) * s;
    }
    let n = x.len() as f64;
    Ok((2.0 * re / n, 2.0 * im / n))
}

/// A fault set: the nominal faults with friction, a short in `phase` and eccentricity set.
fn fault_set(nominal: &[(String, f64)], phase: usize, x: [f64; 3], extra: &[(String, f64)]) -> Vec<(String, f64)> {
    let mut set: Vec<(String, f64)> = nominal.to_vec();
    let mut put = |n: &str, v: f64| match set.iter_mut().find(|(m, _)| m == n) {
        Some(p) => p.1 = v,
        None => set.push((n.to_string(), v)),
    };
    put(FRICTION, x[0]);
    put(PHASES[phase].1, x[1]);
    put(ECCENTRICITY, x[2]);
    for (n, v) in extra {
        put(n, *v);
    }
    set
}

/// The features of several fault sets (one task per set: its three runs), in parallel.
fn run_cases(pair: &Pair, monitors: &[Trace], sets: &[Vec<(String, f64)>], label: &str) -> Result<Vec<Vec<f64>>> {
    let scenarios = map_scenarios();
    for set in sets {
        for (n, v) in set {
            pair.ema.check_value(n, *v)?;
        }
    }
    let outs = pair.ema_outputs();
    run_pool(pair, sets.len(), label, |w, i| {
        let traces = scenarios.iter().map(|sc| w.ema.simulate(sc, &sets[i], &outs)).collect::<Result<Vec<_>>>()?;
        features(&scenarios, &traces, monitors, pair.motor)
    })
}

fn nominal(pair: &Pair) -> Result<Vec<(String, f64)>> {
    Ok(nominal_faults(pair)?.into_iter().map(|(f, v)| (f.var().to_string(), v)).collect())
}

/// Build the maps of the three phases (the coil-short-free nodes are run once and shared) and
/// the error model. `monitors` are the monitor's runs of `map_scenarios`.
pub fn build_maps(pair: &Pair, monitors: &[Trace], cfg: &MultiFaultConfig) -> Result<MultiFaultMaps> {
    let nom = nominal(pair)?;
    let axes = |phase: usize| {
        vec![
            Axis { name: FRICTION.into(), levels: cfg.friction_levels.clone() },
            Axis { name: PHASES[phase].1.into(), levels: cfg.coil_levels.clone() },
            Axis { name: ECCENTRICITY.into(), levels: cfg.eccentricity_levels.clone() },
        ]
    };
    let probe = FeatureMaps::new(axes(0), vec![]).map_err(|e| anyhow!("fault-map grid: {e}"))?;
    // nodes to run: every node for phase a, the nodes with a short for phases b and c
    let mut sets = Vec::new();
    let mut slot = vec![vec![usize::MAX; probe.nodes()]; 3];
    for (phase, slots) in slot.iter_mut().enumerate() {
        for (flat, s) in slots.iter_mut().enumerate() {
            let x = probe.node(flat);
            if phase > 0 && x[1] == 0.0 {
                continue;
            }
            *s = sets.len();
            // each node its own noise draw: the maps are the noisy actuator's features
            let noise = cfg.noise.params(NODE_SEEDS + sets.len() as u32);
            sets.push(fault_set(&nom, phase, [x[0], x[1], x[2]], &noise));
        }
    }
    let values = run_cases(pair, monitors, &sets, "three-fault maps")?;
    let phases = (0..3)
        .map(|phase| {
            let pick = |flat: usize| if slot[phase][flat] == usize::MAX { slot[0][flat] } else { slot[phase][flat] };
            let features = FEATURES
                .iter()
                .enumerate()
                .map(|(i, name)| Feature {
                    name: name.to_string(),
                    values: (0..probe.nodes()).map(|flat| values[pick(flat)][i]).collect(),
                })
                .collect();
            let maps = FeatureMaps::new(axes(phase), features).map_err(|e| anyhow!("three-fault maps: {e}"))?;
            Ok(FeatureMaps { interpolation: cfg.interpolation, ..maps })
        })
        .collect::<Result<Vec<_>>>()?;
    let (errors, error_runs) = error_model(pair, monitors, cfg, &nom, &phases)?;
    Ok(MultiFaultMaps { phases, errors, runs: 3 * (sets.len() + error_runs) })
}

/// Noise: the standard deviation of each feature over reruns at `noise_case` with other
/// noise seeds. Interpolation: the largest miss of the maps at random points between the
/// nodes (run with noise, like the nodes). Unmodelled: the change of each feature when the
/// backlash goes from nominal to `tolerated_backlash`.
fn error_model(
    pair: &Pair,
    monitors: &[Trace],
    cfg: &MultiFaultConfig,
    nom: &[(String, f64)],
    maps: &[FeatureMaps],
) -> Result<(ErrorModel, usize)> {
    let x = cfg.noise_case;
    let mut sets: Vec<Vec<(String, f64)>> =
        vec![fault_set(nom, 0, x, &[]), fault_set(nom, 0, x, &[(BACKLASH.to_string(), cfg.tolerated_backlash)])];
    let noisy = cfg.noise != SensorNoise::NONE && cfg.noise_reruns >= 2;
    if noisy {
        sets.extend((0..cfg.noise_reruns).map(|k| fault_set(nom, 0, x, &cfg.noise.params(RERUN_SEEDS + k as u32))));
    }
    let v = run_cases(pair, monitors, &sets, "error model")?;
    let nf = FEATURES.len();
    let noise = (0..nf)
        .map(|i| {
            if !noisy {
                return 0.0;
            }
            let xs: Vec<f64> = v[2..].iter().map(|r| r[i]).collect();
            let m = xs.iter().sum::<f64>() / xs.len() as f64;
            (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
        })
        .collect();
    // the maps' miss at noise-free points between the nodes (seed apart from the validation's)
    let checks = draw_cases(cfg, cfg.interpolation_checks, cfg.validation_seed ^ 0x5eed);
    let check_sets: Vec<_> =
        checks.iter().map(|(x, p, k)| fault_set(nom, *p, *x, &cfg.noise.params(CHECK_SEEDS + k))).collect();
    let at_checks = run_cases(pair, monitors, &check_sets, "interpolation checks")?;
    // the largest miss, not the rms: the misses are heavy-tailed (largest where a feature
    // bends most), and a band that holds only on average would not hold where it matters
    let interpolation = (0..nf)
        .map(|i| {
            checks.iter().zip(&at_checks).map(|((x, p, _), v)| (v[i] - maps[*p].eval(i, x)).abs()).fold(0.0, f64::max)
        })
        .collect();
    let unmodelled = (0..nf).map(|i| (v[1][i] - v[0][i]).abs()).collect();
    Ok((ErrorModel { noise, interpolation, unmodelled }, sets.len() + check_sets.len()))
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

fn span(levels: &[f64]) -> (f64, f64) {
    (levels[0], levels[levels.len() - 1])
}

/// `n` points drawn uniformly in the maps' domain, none within 0.1 % of the range of a node
/// level on any axis, each with a phase and a noise seed.
fn draw_cases(cfg: &MultiFaultConfig, n: usize, seed: u64) -> Vec<([f64; 3], usize, u32)> {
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
    let measured = measure(pair, monitors, &case, cfg.noise, VALIDATION_SEEDS - 1)?;
    Ok(ThreeFaultStudy {
        config: cfg.clone(),
        features: FEATURES.iter().map(|f| f.to_string()).collect(),
        errors: maps.errors.clone(),
        map_runs: maps.runs,
        fig18: identify(&maps, &measured, &cfg.options)?,
        validation,
    })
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
