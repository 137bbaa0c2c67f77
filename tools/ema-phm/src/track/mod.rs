//! `ema-phm track` (issue 11): fleet-style sequences of flights with a friction factor that
//! wears by a degradation law, the three-fault identification after each flight's pre-flight
//! test, and the remaining useful life predicted from the identified levels (`phm::rul`),
//! scored against the known end of life. Output files are in [`output`].
//!
//! A flight's pre-flight test is the three map commands (sine, open-loop step, ramp) run on the
//! EMA FMU at that flight's friction with realistic sensor noise (its own seed), against the
//! monitor's runs; the features and the identification are `multi_fault`'s, so the estimate
//! scatters the way that identification does. All flights of all histories are known before
//! any is flown (the laws are seeded), so they run as one parallel campaign.

mod config;
pub mod output;

pub use config::TrackConfig;

use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use phm::estimate::FaultEstimate;
use phm::rul::{predict, History, Law, LawKind, Observation, RulEstimate, RulOptions};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::campaign::map_scenarios;
use crate::levels::nominal_faults;
use crate::multi_fault::{features, identify, MultiFaultMaps, SensorNoise, FRICTION};
use crate::sweep::{run_pool, Pair};
use crate::trace::Trace;

/// Noise seeds of the flights, apart from those `multi_fault` gives its maps (1..), reruns
/// (100 000..), checks (200 000..) and validation cases (300 000..): flight k of history h has
/// `FLIGHT_SEEDS + 1000 h + k`.
const FLIGHT_SEEDS: u32 = 400_000;

/// The targets at half of life: median RUL error at most this fraction of the true RUL.
pub const TARGET_MEDIAN_ERROR: f64 = 0.15;
/// The targets at half of life: at least this fraction of histories with the truth in
/// the band.
pub const TARGET_COVERAGE: f64 = 0.8;

/// One history before it is flown: its law, its true levels and how many flights it flies.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Planned {
    /// the degradation law
    pub law: Law,
    /// the true levels up to the end of life
    pub history: History,
    /// flights flown (flights 0 .. flown-1)
    pub flown: usize,
}

/// One flight: the truth, the identified friction and the RUL predicted after it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FlightRecord {
    /// flight number (0 = the first)
    pub flight: usize,
    /// true friction factor
    pub truth: f64,
    /// identified friction factor and its interval
    pub friction: FaultEstimate,
    /// identified coil short (in `coil_phase`) and eccentricity: nominal in truth
    pub coil_short: f64,
    /// the phase the identification named
    pub coil_phase: String,
    /// identified eccentricity
    pub eccentricity: f64,
    /// the RUL predicted from flights 0 ..= this one (from the law's minimum number of flights on)
    pub rul: Option<RulEstimate>,
    /// the true RUL after this flight
    pub true_rul: f64,
}

/// The figures of one history at the chosen fraction of life.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct AtLife {
    /// the flight: the last at or before that fraction of the end of life
    pub flight: usize,
    /// predicted RUL and band
    pub rul: f64,
    /// lower end of the band
    pub low: f64,
    /// upper end of the band
    pub high: f64,
    /// true RUL
    pub true_rul: f64,
    /// |predicted - true| / true
    pub error: f64,
    /// the truth in the band
    pub inside: bool,
}

/// One flown history.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrackHistory {
    /// index in the track
    pub index: usize,
    /// the degradation law
    pub law: Law,
    /// true end of life, in flights
    pub end_of_life: f64,
    /// the flights flown
    pub flights: Vec<FlightRecord>,
    /// the figures at the chosen fraction of life (absent if not flown that far)
    pub at_life: Option<AtLife>,
}

/// The figures the issue asks, over all histories and per law.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Figures {
    /// "all" or a law's name
    pub group: String,
    /// histories with a prediction at the chosen fraction of life
    pub histories: usize,
    /// median of |predicted - true| / true RUL
    pub median_error: f64,
    /// fraction of histories with the true RUL in the band
    pub coverage: f64,
    /// median band width / true RUL
    pub median_band: f64,
}

/// A flown track.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrackResult {
    /// what was flown
    pub config: TrackConfig,
    /// the histories
    pub histories: Vec<TrackHistory>,
    /// the figures over all histories first, then per law
    pub figures: Vec<Figures>,
    /// all histories meet the targets (median error, coverage)
    pub targets_met: bool,
    /// EMA runs (three per flight)
    pub runs: usize,
    /// wall time of the flights and predictions, in seconds
    pub seconds: f64,
}

/// Draw the histories: each its law, its life and (random walk) its seed, from `cfg.seed`.
pub fn plan(cfg: &TrackConfig) -> Result<Vec<Planned>> {
    cfg.check()?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed);
    (0..cfg.histories)
        .map(|i| {
            let life = cfg.life * (1.0 + cfg.life_spread * (2.0 * rng.random::<f64>() - 1.0));
            let walk_seed = rng.random::<u64>();
            let law = Law::with_life(cfg.kind(i), cfg.start, cfg.threshold, life, cfg.volatility_ratio, walk_seed)?;
            // a walk may wander: allow ten times the mean life before calling it a non-failure
            let history = law.history(cfg.threshold, (10.0 * life).ceil() as usize)?;
            let flown = cfg.flights.unwrap_or(usize::MAX).min(history.levels.len());
            Ok(Planned { law, history, flown })
        })
        .collect()
}

/// The pre-flight test's EMA parameters: the nominal faults, this friction, the noise.
fn flight_set(nominal: &[(String, f64)], friction: f64, noise: SensorNoise, seed: u32) -> Vec<(String, f64)> {
    let mut set: Vec<(String, f64)> =
        nominal.iter().filter(|(n, _)| n != FRICTION).cloned().chain([(FRICTION.to_string(), friction)]).collect();
    set.extend(noise.params(seed));
    set
}

/// The friction range the maps can identify: a threshold outside it could never be seen.
fn check_against_maps(cfg: &TrackConfig, maps: &MultiFaultMaps) -> Result<()> {
    let axis = maps
        .phases
        .first()
        .and_then(|m| m.axes.iter().find(|a| a.name == FRICTION))
        .ok_or_else(|| anyhow!("the maps have no `{FRICTION}` axis"))?;
    let (lo, hi) = (axis.levels[0], axis.levels[axis.levels.len() - 1]);
    if cfg.start < lo || cfg.threshold > hi {
        bail!(
            "start {} and threshold {} must lie in the maps' friction range [{lo}, {hi}]: \
             the identification cannot read a level outside it",
            cfg.start,
            cfg.threshold
        );
    }
    Ok(())
}

/// The standard error behind a fault interval: its half-width over the normal quantile of its
/// confidence. The interval is the projection of a joint region, wider than a one-fault one,
/// so this is an upper figure; `phm::rul` takes it as a relative weight.
fn sigma_of(f: &FaultEstimate, confidence: f64) -> f64 {
    // a zero-width interval (the grid search's floor) still needs a positive weight: a
    // thousandth of the friction factor, far below the scatter seen (see README)
    Observation::sigma_of_interval(f.low, f.high, confidence).max(1e-3)
}

/// Identify the friction of every flight of `plan`, in parallel.
fn fly(
    pair: &Pair,
    monitors: &[Trace],
    maps: &MultiFaultMaps,
    cfg: &TrackConfig,
    plan: &[Planned],
) -> Result<Vec<Vec<FlightRecord>>> {
    let nominal: Vec<(String, f64)> =
        nominal_faults(pair)?.into_iter().map(|(f, v)| (f.var().to_string(), v)).collect();
    let cases: Vec<(usize, usize)> =
        plan.iter().enumerate().flat_map(|(h, p)| (0..p.flown).map(move |k| (h, k))).collect();
    for &(h, k) in &cases {
        pair.ema.check_value(FRICTION, plan[h].history.levels[k])?;
    }
    let scenarios = map_scenarios();
    let outs = pair.ema_outputs();
    let records = run_pool(pair, cases.len(), "track flights", |w, j| {
        let (h, k) = cases[j];
        let truth = plan[h].history.levels[k];
        let set = flight_set(&nominal, truth, cfg.noise, FLIGHT_SEEDS + 1000 * h as u32 + k as u32);
        let traces = scenarios.iter().map(|sc| w.ema.simulate(sc, &set, &outs)).collect::<Result<Vec<_>>>()?;
        let f = features(&scenarios, &traces, monitors, pair.motor)?;
        let id = identify(maps, &f, &cfg.identify).with_context(|| format!("history {h}, flight {k}"))?;
        Ok(FlightRecord {
            flight: k,
            truth,
            friction: id.friction,
            coil_short: id.coil_short.estimate,
            coil_phase: id.coil_phase,
            eccentricity: id.eccentricity.estimate,
            rul: None,
            true_rul: plan[h].history.true_rul(k as f64),
        })
    })?;
    let mut by_history: Vec<Vec<FlightRecord>> = plan.iter().map(|_| Vec::new()).collect();
    for (&(h, _), r) in cases.iter().zip(records) {
        by_history[h].push(r);
    }
    Ok(by_history)
}

/// The RUL after each flight of a history (from the law's minimum flights on) and the figures
/// at the chosen fraction of life.
fn predict_history(
    cfg: &TrackConfig,
    index: usize,
    p: &Planned,
    mut flights: Vec<FlightRecord>,
) -> Result<TrackHistory> {
    let id_conf = cfg.identify.confidence;
    let obs: Vec<Observation> = flights
        .iter()
        .map(|r| Observation {
            flight: r.flight as f64,
            value: r.friction.estimate,
            sigma: sigma_of(&r.friction, id_conf),
        })
        .collect();
    let kind = p.law.kind();
    for k in kind.min_flights().saturating_sub(1)..flights.len() {
        let opts = RulOptions { seed: cfg.seed ^ ((index as u64) << 32 | k as u64), ..cfg.rul };
        let r =
            predict(kind, &obs[..=k], cfg.threshold, &opts).with_context(|| format!("history {index}, flight {k}"))?;
        flights[k].rul = Some(r);
    }
    let k = (cfg.at_life * p.history.end_of_life).floor() as usize;
    let at_life = flights.get(k).and_then(|f| f.rul.map(|r| (f, r))).map(|(f, r)| AtLife {
        flight: k,
        rul: r.rul,
        low: r.low,
        high: r.high,
        true_rul: f.true_rul,
        error: (r.rul - f.true_rul).abs() / f.true_rul,
        inside: r.contains(f.true_rul),
    });
    Ok(TrackHistory { index, law: p.law, end_of_life: p.history.end_of_life, flights, at_life })
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The figures of the histories `keep` selects.
fn figures(group: &str, histories: &[TrackHistory], keep: impl Fn(&TrackHistory) -> bool) -> Figures {
    let at: Vec<AtLife> = histories.iter().filter(|h| keep(h)).filter_map(|h| h.at_life).collect();
    let n = at.len();
    Figures {
        group: group.to_string(),
        histories: n,
        median_error: median(at.iter().map(|a| a.error).collect()),
        coverage: if n == 0 { f64::NAN } else { at.iter().filter(|a| a.inside).count() as f64 / n as f64 },
        median_band: median(at.iter().map(|a| (a.high - a.low) / a.true_rul).collect()),
    }
}

/// Fly the track: plan, pre-flight tests, identification, RUL, figures. `monitors` are the
/// monitor's runs of `map_scenarios`.
pub fn run_track(pair: &Pair, monitors: &[Trace], maps: &MultiFaultMaps, cfg: &TrackConfig) -> Result<TrackResult> {
    let t0 = Instant::now();
    check_against_maps(cfg, maps)?;
    let plan = plan(cfg)?;
    let flown = fly(pair, monitors, maps, cfg, &plan)?;
    let runs = 3 * flown.iter().map(Vec::len).sum::<usize>();
    let histories = plan
        .iter()
        .zip(flown)
        .enumerate()
        .map(|(i, (p, f))| predict_history(cfg, i, p, f))
        .collect::<Result<Vec<_>>>()?;
    let mut figs = vec![figures("all", &histories, |_| true)];
    for kind in LawKind::ALL {
        if histories.iter().any(|h| h.law.kind() == kind) {
            figs.push(figures(kind.name(), &histories, |h| h.law.kind() == kind));
        }
    }
    let all = &figs[0];
    let targets_met =
        all.histories == histories.len() && all.median_error <= TARGET_MEDIAN_ERROR && all.coverage >= TARGET_COVERAGE;
    Ok(TrackResult {
        config: cfg.clone(),
        histories,
        figures: figs,
        targets_met,
        runs,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_is_seeded_and_cycles_the_laws() {
        let cfg = TrackConfig { histories: 6, ..TrackConfig::default() };
        let (a, b) = (plan(&cfg).unwrap(), plan(&cfg).unwrap());
        assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
        let other = plan(&TrackConfig { seed: cfg.seed + 1, ..cfg.clone() }).unwrap();
        assert_ne!(a[0].history.end_of_life, other[0].history.end_of_life);
        for (i, p) in a.iter().enumerate() {
            assert_eq!(p.law.kind(), LawKind::ALL[i % 3]);
            let l = p.history.levels.len();
            assert_eq!(p.flown, l, "flown to the end of life");
            assert!(p.history.levels[l - 1] >= cfg.threshold && p.history.levels[l - 2] < cfg.threshold);
            if p.law.kind() != LawKind::RandomWalk {
                // the mean path's life is drawn within +-25 % of 20 flights
                assert!((15.0..=25.0).contains(&p.history.end_of_life), "{p:?}");
            }
        }
        let capped = plan(&TrackConfig { flights: Some(4), ..cfg.clone() }).unwrap();
        assert!(capped.iter().all(|p| p.flown == 4));
    }

    #[test]
    fn bad_configurations_are_refused() {
        let ok = TrackConfig::default();
        for (bad, what) in [
            (TrackConfig { flights: Some(0), ..ok.clone() }, "at least one flight"),
            (TrackConfig { threshold: 0.5, ..ok.clone() }, "above the start level"),
            (TrackConfig { histories: 0, ..ok.clone() }, "--histories"),
            (TrackConfig { life: 0.0, ..ok.clone() }, "--life"),
        ] {
            let e = plan(&bad).unwrap_err().to_string();
            assert!(e.contains(what), "{e}");
        }
    }
}
