//! Remaining useful life (issue 11): how a fault level grows from flight to flight (linear,
//! exponential or seeded random-walk wear), the trend fitted to the level estimated after each
//! flight, and the remaining useful life (RUL) to a failure threshold with its band.
//!
//! Why these estimators:
//! - Linear and exponential wear are a straight line in the level or in its logarithm, so the
//!   trend is a weighted least-squares line, weights from the estimates' errors. The
//!   identification's intervals are conservative bounds (a joint region, the largest
//!   interpolation miss of the maps), so they serve as relative weights only and the scale
//!   comes from the residual scatter (the textbook "unknown variance factor"), with Student's
//!   t on n - 2 degrees of freedom. The band is the exact inverse-regression (Fieller) set:
//!   the flights at which the threshold lies inside the line's confidence band. It needs no
//!   linearisation, and it opens up (to infinity) when the slope is not significant, which
//!   the delta method would hide.
//! - A random walk has no trend to extrapolate: its future is uncertain even with the
//!   parameters known. Drift and volatility come from the increments; the band is the spread
//!   of first-passage times of walks drawn from those parameters (drawn from their sampling
//!   distributions too) and started at the current estimate: a small Monte Carlo with a
//!   seeded generator, so the same data give the same band. Its point prediction is the
//!   median passage time (the predictive median minimises the expected absolute error).
//!
//! Flights are counted from 0 (the first flight, at the start level); times are in flights
//! and may be fractional (the threshold is crossed between two flights).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal, StudentsT};

/// What can be wrong with a law, a history or the data of a prediction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RulError {
    /// the threshold must lie above the start level (wear only grows)
    #[error("the failure threshold {threshold} must be above the start level {start}")]
    ThresholdBelowStart {
        /// the failure threshold
        threshold: f64,
        /// the level at flight 0
        start: f64,
    },
    /// a law parameter is not finite or not positive
    #[error("{name} must be finite and > 0 (got {value})")]
    BadParameter {
        /// the parameter's name
        name: &'static str,
        /// its value
        value: f64,
    },
    /// a negative volatility
    #[error("the random walk's volatility must be finite and >= 0 (got {0})")]
    BadVolatility(f64),
    /// not enough flights for the law's fit
    #[error("the {law:?} fit needs at least {needed} flights, got {found}")]
    TooFewFlights {
        /// the law being fitted
        law: LawKind,
        /// flights needed
        needed: usize,
        /// flights given
        found: usize,
    },
    /// an observation with a non-finite value or a non-positive error
    #[error(
        "observation {0}: flight and value must be finite, the error finite and > 0 \
         (and the value > 0 for the exponential law)"
    )]
    BadObservation(usize),
    /// flights not strictly increasing
    #[error("the flights must be strictly increasing (observation {0})")]
    Unordered(usize),
    /// a confidence outside (0, 1)
    #[error("the band's confidence must be in (0, 1), got {0}")]
    BadConfidence(f64),
    /// no Monte Carlo draws asked for
    #[error("the random-walk band needs at least 10 draws, got {0}")]
    TooFewDraws(usize),
    /// the law never reaches the threshold within the allowed flights
    #[error("the level does not reach the threshold {threshold} within {flights} flights")]
    NoFailure {
        /// the failure threshold
        threshold: f64,
        /// the flights simulated
        flights: usize,
    },
}

/// The family of a degradation law, which is also the trend the prediction fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// level = start + rate * flight
    Linear,
    /// level = start * exp(rate * flight)
    Exponential,
    /// level(k) = level(k - 1) + drift + volatility * N(0, 1)
    RandomWalk,
}

impl LawKind {
    /// All three, in the order the tool cycles through them.
    pub const ALL: [LawKind; 3] = [LawKind::Linear, LawKind::Exponential, LawKind::RandomWalk];

    /// The name on the command line and in the files.
    pub fn name(self) -> &'static str {
        match self {
            LawKind::Linear => "linear",
            LawKind::Exponential => "exponential",
            LawKind::RandomWalk => "random-walk",
        }
    }

    /// Observations the fit needs: a line and its scatter (3), or two increments (3).
    pub fn min_flights(self) -> usize {
        3
    }
}

/// A degradation law: the fault level as a function of the flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum Law {
    /// level = start + rate * flight
    Linear {
        /// level at flight 0
        start: f64,
        /// growth per flight
        rate: f64,
    },
    /// level = start * exp(rate * flight)
    Exponential {
        /// level at flight 0
        start: f64,
        /// growth rate per flight
        rate: f64,
    },
    /// level(k) = max(start, level(k - 1) + drift + volatility * z_k), z_k standard normal
    /// from ChaCha8 seeded with `seed`. The level is held at `start` from below: a fault does
    /// not heal past its as-new value (and the FMU's range ends there).
    RandomWalk {
        /// level at flight 0
        start: f64,
        /// mean growth per flight
        drift: f64,
        /// standard deviation of the growth per flight
        volatility: f64,
        /// seed of the increments
        seed: u64,
    },
}

/// A generated history: the true level of each flight up to the first at or above the
/// threshold, and the true end of life.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// true level at flights 0, 1, ..., the last one the first at or above the threshold
    pub levels: Vec<f64>,
    /// flight at which the level reaches the threshold: exact for the linear and exponential
    /// laws, linearly interpolated between the two flights around the crossing for the walk
    pub end_of_life: f64,
}

impl History {
    /// The true RUL at `flight`: flights left until the end of life.
    pub fn true_rul(&self, flight: f64) -> f64 {
        self.end_of_life - flight
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64, RulError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RulError::BadParameter { name, value })
    }
}

/// A standard normal draw by inversion of a uniform draw in the open interval (0, 1).
fn std_normal(rng: &mut ChaCha8Rng, n: &Normal) -> f64 {
    n.inverse_cdf(open_uniform(rng))
}

/// A uniform draw in (0, 1), never 0 nor 1 (the inverse CDFs are infinite there).
fn open_uniform(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.random::<u64>() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

fn unit_normal() -> Normal {
    Normal::new(0.0, 1.0).expect("mean 0, sd 1 is a valid normal")
}

impl Law {
    /// The law of `kind` whose mean path reaches `threshold` from `start` at flight `life`;
    /// for the random walk, `volatility_ratio` times the drift is its volatility.
    pub fn with_life(
        kind: LawKind,
        start: f64,
        threshold: f64,
        life: f64,
        volatility_ratio: f64,
        seed: u64,
    ) -> Result<Law, RulError> {
        positive("start", start)?;
        positive("life", life)?;
        if !(threshold.is_finite() && threshold > start) {
            return Err(RulError::ThresholdBelowStart { threshold, start });
        }
        let law = match kind {
            LawKind::Linear => Law::Linear { start, rate: (threshold - start) / life },
            LawKind::Exponential => Law::Exponential { start, rate: (threshold / start).ln() / life },
            LawKind::RandomWalk => {
                let drift = (threshold - start) / life;
                Law::RandomWalk { start, drift, volatility: volatility_ratio * drift, seed }
            }
        };
        law.check()?;
        Ok(law)
    }

    /// The law's family.
    pub fn kind(&self) -> LawKind {
        match self {
            Law::Linear { .. } => LawKind::Linear,
            Law::Exponential { .. } => LawKind::Exponential,
            Law::RandomWalk { .. } => LawKind::RandomWalk,
        }
    }

    /// The level at flight 0.
    pub fn start(&self) -> f64 {
        match *self {
            Law::Linear { start, .. } | Law::Exponential { start, .. } | Law::RandomWalk { start, .. } => start,
        }
    }

    fn check(&self) -> Result<(), RulError> {
        match *self {
            Law::Linear { start, rate } | Law::Exponential { start, rate } => {
                positive("start", start)?;
                positive("rate", rate)?;
            }
            Law::RandomWalk { start, drift, volatility, .. } => {
                positive("start", start)?;
                positive("drift", drift)?;
                if !(volatility.is_finite() && volatility >= 0.0) {
                    return Err(RulError::BadVolatility(volatility));
                }
            }
        }
        Ok(())
    }

    /// The true levels from flight 0 up to the first flight at or above `threshold` (at most
    /// `max_flights` flights after flight 0) and the end of life.
    pub fn history(&self, threshold: f64, max_flights: usize) -> Result<History, RulError> {
        self.check()?;
        let start = self.start();
        if !(threshold.is_finite() && threshold > start) {
            return Err(RulError::ThresholdBelowStart { threshold, start });
        }
        let no_failure = RulError::NoFailure { threshold, flights: max_flights };
        let exact = |eol: f64, level: &dyn Fn(f64) -> f64| {
            let last = eol.ceil();
            if last > max_flights as f64 {
                return Err(no_failure.clone());
            }
            let levels = (0..=last as usize).map(|k| level(k as f64)).collect();
            Ok(History { levels, end_of_life: eol })
        };
        match *self {
            Law::Linear { rate, .. } => exact((threshold - start) / rate, &|t| start + rate * t),
            Law::Exponential { rate, .. } => exact((threshold / start).ln() / rate, &|t| start * (rate * t).exp()),
            Law::RandomWalk { drift, volatility, seed, .. } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let n = unit_normal();
                let mut levels = vec![start];
                for k in 1..=max_flights {
                    let prev = levels[k - 1];
                    let next = (prev + drift + volatility * std_normal(&mut rng, &n)).max(start);
                    levels.push(next);
                    if next >= threshold {
                        let eol = (k - 1) as f64 + (threshold - prev) / (next - prev);
                        return Ok(History { levels, end_of_life: eol });
                    }
                }
                Err(no_failure)
            }
        }
    }
}

/// The fault level estimated after one flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// the flight (0 = the first)
    pub flight: f64,
    /// the estimated level
    pub value: f64,
    /// the estimate's standard error (> 0): relative weights for the trend laws, taken as is
    /// for the walk's current level
    pub sigma: f64,
}

impl Observation {
    /// The standard error behind an interval of probability content `confidence`, read as
    /// a normal one: its half-width over the normal quantile.
    pub fn sigma_of_interval(low: f64, high: f64, confidence: f64) -> f64 {
        0.5 * (high - low) / unit_normal().inverse_cdf(0.5 + 0.5 * confidence)
    }
}

/// How the band is computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RulOptions {
    /// probability content of the band
    pub confidence: f64,
    /// Monte Carlo draws of the random-walk band
    pub draws: usize,
    /// seed of those draws
    pub seed: u64,
    /// a draw that has not failed after this many flights counts as never failing
    pub horizon: f64,
    /// trend laws: the given errors are a floor on the residual scatter (`true`: the band
    /// is never narrower than they make it; for estimates whose error is partly the same
    /// from flight to flight, which the scatter cannot see), or only relative weights
    /// (`false`: the scale is the scatter's alone)
    pub sigma_floor: bool,
}

impl Default for RulOptions {
    fn default() -> Self {
        // 4000 draws: the 5 % and 95 % quantiles then move by about 1 % of the band's width
        // between seeds (binomial standard error of a tail count of 200), well inside it
        RulOptions { confidence: 0.9, draws: 4000, seed: 0, horizon: 1000.0, sigma_floor: false }
    }
}

/// The fitted trend, at the last observed flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrendFit {
    /// the law fitted
    pub law: LawKind,
    /// the level at the last flight (fitted for the trend laws, the estimate for the walk)
    pub level: f64,
    /// growth per flight: of the level (linear, walk) or of its logarithm (exponential)
    pub rate: f64,
    /// standard error of `rate`
    pub rate_sigma: f64,
    /// the walk's volatility per flight (0 for the trend laws)
    pub volatility: f64,
    /// the scale of the errors: the residual scatter relative to the given errors (sqrt of
    /// chi^2 / dof), 1 where they were taken as known (floor, walk)
    pub scatter: f64,
    /// degrees of freedom of the scale (0: the given errors taken as known)
    pub dof: usize,
}

/// The RUL predicted at a flight, with its band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RulEstimate {
    /// the flight of the prediction (the last observation's)
    pub flight: f64,
    /// predicted flights left (infinite when the trend does not grow)
    pub rul: f64,
    /// lower end of the band (may be -inf: no information)
    pub low: f64,
    /// upper end of the band (may be +inf: failure not assured)
    pub high: f64,
    /// the band's probability content
    pub confidence: f64,
    /// the trend behind it
    pub fit: TrendFit,
}

impl RulEstimate {
    /// Whether `rul` lies in the band.
    pub fn contains(&self, rul: f64) -> bool {
        self.low <= rul && rul <= self.high
    }
}

fn check_data(law: LawKind, obs: &[Observation], threshold: f64, opts: &RulOptions) -> Result<(), RulError> {
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(RulError::BadConfidence(opts.confidence));
    }
    if obs.len() < law.min_flights() {
        return Err(RulError::TooFewFlights { law, needed: law.min_flights(), found: obs.len() });
    }
    for (i, o) in obs.iter().enumerate() {
        let ok = o.flight.is_finite()
            && o.value.is_finite()
            && o.sigma.is_finite()
            && o.sigma > 0.0
            && (law != LawKind::Exponential || o.value > 0.0);
        if !ok {
            return Err(RulError::BadObservation(i));
        }
        if i > 0 && o.flight <= obs[i - 1].flight {
            return Err(RulError::Unordered(i));
        }
    }
    if !threshold.is_finite() || (law == LawKind::Exponential && threshold <= 0.0) {
        return Err(RulError::BadParameter { name: "threshold", value: threshold });
    }
    Ok(())
}

/// Predict the RUL to `threshold` from the levels estimated so far, with the law's trend.
pub fn predict(law: LawKind, obs: &[Observation], threshold: f64, opts: &RulOptions) -> Result<RulEstimate, RulError> {
    check_data(law, obs, threshold, opts)?;
    match law {
        LawKind::Linear => Ok(trend_rul(law, obs, threshold, opts)),
        LawKind::Exponential => {
            // ln y has the error sigma / y to first order
            let logs: Vec<Observation> = obs
                .iter()
                .map(|o| Observation { flight: o.flight, value: o.value.ln(), sigma: o.sigma / o.value })
                .collect();
            let mut r = trend_rul(law, &logs, threshold.ln(), opts);
            r.fit.level = r.fit.level.exp();
            Ok(r)
        }
        LawKind::RandomWalk => walk_rul(obs, threshold, opts),
    }
}

/// A weighted least-squares line y = a + b (t - t_last) with its covariance, scaled by the
/// residual scatter.
struct Line {
    a: f64,
    b: f64,
    vaa: f64,
    vab: f64,
    vbb: f64,
    s2: f64,
    /// degrees of freedom of `s2`; 0: the given errors taken as known (scale 1)
    dof: usize,
}

fn fit_line(obs: &[Observation], floor: bool) -> Line {
    let t0 = obs[obs.len() - 1].flight;
    let (mut s, mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for o in obs {
        let (w, x) = (1.0 / (o.sigma * o.sigma), o.flight - t0);
        s += w;
        sx += w * x;
        sxx += w * x * x;
        sy += w * o.value;
        sxy += w * x * o.value;
    }
    let d = s * sxx - sx * sx;
    let b = (s * sxy - sx * sy) / d;
    let a = (sxx * sy - sx * sxy) / d;
    let chi2: f64 = obs.iter().map(|o| ((o.value - a - b * (o.flight - t0)) / o.sigma).powi(2)).sum();
    let dof = obs.len() - 2;
    let s2 = chi2 / dof as f64;
    // below the floor the errors are taken as known: scale 1 and no dof lost to the scatter
    let (s2, dof) = if floor && s2 < 1.0 { (1.0, 0) } else { (s2, dof) };
    Line { a, b, vaa: s2 * sxx / d, vab: -s2 * sx / d, vbb: s2 * s / d, s2, dof }
}

/// The RUL of a straight-line trend, with the Fieller band: the flights tau (from the last)
/// where (a + b tau - F)^2 <= q^2 var(a + b tau), q Student's t quantile on n - 2 dof.
fn trend_rul(law: LawKind, obs: &[Observation], threshold: f64, opts: &RulOptions) -> RulEstimate {
    let confidence = opts.confidence;
    let l = fit_line(obs, opts.sigma_floor);
    let p = 0.5 + 0.5 * confidence;
    let q = if l.dof == 0 {
        unit_normal().inverse_cdf(p)
    } else {
        StudentsT::new(0.0, 1.0, l.dof as f64).expect("dof >= 1").inverse_cdf(p)
    };
    let gap = l.a - threshold;
    let rul = if l.b > 0.0 { -gap / l.b } else { f64::INFINITY };
    let (qa, qb, qc) = (l.b * l.b - q * q * l.vbb, 2.0 * (l.b * gap - q * q * l.vab), gap * gap - q * q * l.vaa);
    let disc = qb * qb - 4.0 * qa * qc;
    let (low, high) = if qa > 0.0 && l.b > 0.0 {
        // a bounded band; it holds the point (where the left side is 0), so disc >= 0 up to
        // rounding, which the clamp absorbs (a noiseless history gives a zero-width band)
        let r = disc.max(0.0).sqrt();
        ((-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa))
    } else {
        // the slope is not significantly positive at this confidence: no finite band
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    let fit = TrendFit {
        law,
        level: l.a,
        rate: l.b,
        rate_sigma: l.vbb.sqrt(),
        volatility: 0.0,
        scatter: l.s2.sqrt(),
        dof: l.dof,
    };
    RulEstimate { flight: obs[obs.len() - 1].flight, rul, low, high, confidence, fit }
}

/// The quantile `p` of sorted values (linear between order statistics).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 >= sorted.len() {
        return sorted[sorted.len() - 1];
    }
    if f == 0.0 || sorted[i + 1].is_infinite() {
        return sorted[i];
    }
    sorted[i] + f * (sorted[i + 1] - sorted[i])
}

/// The random walk's RUL: drift and volatility from the increments, first passages of walks
/// drawn with parameters from their sampling distributions (volatility^2 scaled by
/// (m - 1) / chi^2_{m-1}, drift normal around its estimate with that volatility over the
/// observed span), started at the last estimate drawn with its error.
fn walk_rul(obs: &[Observation], threshold: f64, opts: &RulOptions) -> Result<RulEstimate, RulError> {
    if opts.draws < 10 {
        return Err(RulError::TooFewDraws(opts.draws));
    }
    let (first, last) = (obs[0], obs[obs.len() - 1]);
    let span = last.flight - first.flight;
    let m = obs.len() - 1;
    let drift = (last.value - first.value) / span;
    let var: f64 = obs
        .windows(2)
        .map(|w| {
            let dt = w[1].flight - w[0].flight;
            (w[1].value - w[0].value - drift * dt).powi(2) / dt
        })
        .sum::<f64>()
        / (m - 1) as f64;
    let vol = var.sqrt();
    let n = unit_normal();
    let chi = ChiSquared::new((m - 1) as f64).expect("m >= 2 was checked");
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut passages: Vec<f64> = (0..opts.draws)
        .map(|_| {
            let v = vol * ((m - 1) as f64 / chi.inverse_cdf(open_uniform(&mut rng))).sqrt();
            let mu = drift + v / span.sqrt() * std_normal(&mut rng, &n);
            let mut x = last.value + last.sigma * std_normal(&mut rng, &n);
            if x >= threshold {
                return 0.0;
            }
            let mut k = 0.0;
            while k < opts.horizon {
                let next = x + mu + v * std_normal(&mut rng, &n);
                if next >= threshold {
                    return k + (threshold - x) / (next - x);
                }
                x = next;
                k += 1.0;
            }
            f64::INFINITY
        })
        .collect();
    passages.sort_by(f64::total_cmp);
    let tail = 0.5 - 0.5 * opts.confidence;
    let fit = TrendFit {
        law: LawKind::RandomWalk,
        level: last.value,
        rate: drift,
        rate_sigma: vol / span.sqrt(),
        volatility: vol,
        scatter: 1.0,
        dof: 0,
    };
    Ok(RulEstimate {
        flight: last.flight,
        rul: quantile(&passages, 0.5),
        low: quantile(&passages, tail),
        high: quantile(&passages, 1.0 - tail),
        confidence: opts.confidence,
        fit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn observe(h: &History, upto: usize, noise: f64, rng: &mut ChaCha8Rng) -> Vec<Observation> {
        let n = unit_normal();
        (0..=upto)
            .map(|k| Observation {
                flight: k as f64,
                value: h.levels[k] + noise * std_normal(rng, &n),
                sigma: noise.max(1e-9),
            })
            .collect()
    }

    #[test]
    fn noiseless_linear_history_gives_the_exact_rul() {
        let law = Law::Linear { start: 1.0, rate: 0.25 };
        let h = law.history(6.0, 100).unwrap();
        assert_eq!(h.end_of_life, 20.0);
        assert_eq!(h.levels.len(), 21);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for upto in [2, 5, 10, 19] {
            let obs = observe(&h, upto, 0.0, &mut rng);
            let r = predict(LawKind::Linear, &obs, 6.0, &RulOptions::default()).unwrap();
            let truth = h.true_rul(upto as f64);
            // exact up to rounding of the sums (1e-12 relative)
            assert!((r.rul - truth).abs() < 1e-9, "at {upto}: {} against {truth}", r.rul);
            assert!((r.low - truth).abs() < 1e-6 && (r.high - truth).abs() < 1e-6, "{r:?}");
            assert!((r.fit.rate - 0.25).abs() < 1e-12 && (r.fit.level - h.levels[upto]).abs() < 1e-12);
        }
    }

    #[test]
    fn noiseless_exponential_history_gives_the_exact_rul() {
        let law = Law::Exponential { start: 1.0, rate: 0.1 };
        let h = law.history(6.0, 100).unwrap();
        assert!((h.end_of_life - 6f64.ln() / 0.1).abs() < 1e-12);
        let obs = observe(&h, 8, 0.0, &mut ChaCha8Rng::seed_from_u64(2));
        let r = predict(LawKind::Exponential, &obs, 6.0, &RulOptions::default()).unwrap();
        assert!((r.rul - h.true_rul(8.0)).abs() < 1e-9, "{r:?}");
        // the linear law on the same data: late (the line under-reads a convex growth)
        let lin = predict(LawKind::Linear, &obs, 6.0, &RulOptions::default()).unwrap();
        assert!(lin.rul > r.rul + 1.0, "{lin:?}");
    }

    #[test]
    fn a_noiseless_walk_without_volatility_gives_the_exact_rul() {
        let law = Law::RandomWalk { start: 1.0, drift: 0.25, volatility: 0.0, seed: 3 };
        let h = law.history(6.0, 100).unwrap();
        assert!((h.end_of_life - 20.0).abs() < 1e-9, "{}", h.end_of_life);
        let obs = observe(&h, 10, 0.0, &mut ChaCha8Rng::seed_from_u64(3));
        let r = predict(LawKind::RandomWalk, &obs, 6.0, &RulOptions::default()).unwrap();
        // the start level is drawn with sigma 1e-9: the passage moves by 1e-9 / 0.25 flights
        assert!((r.rul - 10.0).abs() < 1e-6 && r.high - r.low < 1e-6, "{r:?}");
    }

    #[test]
    fn walks_are_seeded() {
        let law = |seed| Law::RandomWalk { start: 1.0, drift: 0.25, volatility: 0.125, seed };
        let (a, b, c) = (law(7).history(6.0, 200), law(7).history(6.0, 200), law(8).history(6.0, 200));
        assert_eq!(a, b);
        assert_ne!(a, c);
        let a = a.unwrap();
        let (k, l) = (a.levels.len() - 1, &a.levels);
        assert!(l[k] >= 6.0 && l[k - 1] < 6.0 && a.end_of_life > (k - 1) as f64 && a.end_of_life <= k as f64);
        assert!(l.iter().all(|&v| v >= 1.0));
    }

    /// Coverage of the 90 % band over many seeded histories. The bound: with N histories the
    /// count inside is binomial, standard deviation sqrt(0.9 * 0.1 / N) = 1.5 % at N = 400;
    /// +-5 % is more than 3 of those.
    fn coverage(kind: LawKind, noise: f64, n: usize, sigma_floor: bool) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(kind as u64 + 10);
        let mut inside = 0;
        for i in 0..n {
            let law = Law::with_life(kind, 1.0, 6.0, 20.0, 0.5, 1000 + i as u64).unwrap();
            let h = law.history(6.0, 200).unwrap();
            let now = (h.end_of_life / 2.0).floor() as usize;
            let obs = observe(&h, now, noise, &mut rng);
            let opts = RulOptions { seed: i as u64, draws: 1000, sigma_floor, ..RulOptions::default() };
            let r = predict(kind, &obs, 6.0, &opts).unwrap();
            inside += r.contains(h.true_rul(now as f64)) as usize;
        }
        inside as f64 / n as f64
    }

    #[test]
    fn the_trend_band_holds_its_confidence() {
        for kind in [LawKind::Linear, LawKind::Exponential] {
            let c = coverage(kind, 0.1, 400, false);
            assert!((c - 0.9).abs() < 0.05, "{kind:?}: {c}");
            // with the true errors as a floor the band can only widen: at least 90 % (the
            // scatter exceeds the truth in about half the histories, so not 100 %)
            let c = coverage(kind, 0.1, 400, true);
            assert!((0.9..0.99).contains(&c), "{kind:?} with the floor: {c}");
        }
    }

    #[test]
    fn the_walk_band_holds_its_confidence() {
        let c = coverage(LawKind::RandomWalk, 0.02, 400, false);
        assert!((c - 0.9).abs() < 0.05, "{c}");
    }

    /// The identification's measured bias (estimates 0.5 % low, with an interval half-width of
    /// about 0.1, sigma 0.05): a scatter-free but biased history. With the floor the band is
    /// the errors' and holds the truth; from the scatter alone it has no width and misses it.
    #[test]
    fn the_floor_covers_an_error_the_scatter_cannot_see() {
        let h = Law::Linear { start: 1.0, rate: 0.25 }.history(6.0, 100).unwrap();
        let obs: Vec<Observation> =
            (0..=10).map(|k| Observation { flight: k as f64, value: 0.995 * h.levels[k], sigma: 0.05 }).collect();
        let truth = h.true_rul(10.0);
        let floor = RulOptions { sigma_floor: true, ..RulOptions::default() };
        let r = predict(LawKind::Linear, &obs, 6.0, &floor).unwrap();
        assert!(r.contains(truth) && r.fit.dof == 0 && r.fit.scatter == 1.0, "{r:?} against {truth}");
        let r = predict(LawKind::Linear, &obs, 6.0, &RulOptions::default()).unwrap();
        assert!(!r.contains(truth) && r.rul > truth, "{r:?} against {truth}");
    }

    #[test]
    fn a_falling_or_flat_trend_gives_no_finite_rul() {
        let obs: Vec<Observation> =
            (0..6).map(|k| Observation { flight: k as f64, value: 3.0 - 0.1 * k as f64, sigma: 0.01 }).collect();
        let r = predict(LawKind::Linear, &obs, 6.0, &RulOptions::default()).unwrap();
        assert!(r.rul.is_infinite() && r.low.is_infinite() && r.high.is_infinite(), "{r:?}");
    }

    #[test]
    fn a_95_percent_interval_is_four_sigma_wide() {
        // 1.959964 is the normal 97.5 % quantile (tables); 1e-6 is its last printed digit
        assert!((Observation::sigma_of_interval(1.0, 1.0 + 2.0 * 1.959964, 0.95) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_input_is_an_error() {
        let ok = Observation { flight: 0.0, value: 1.0, sigma: 0.1 };
        let o = RulOptions::default();
        assert!(matches!(
            Law::Linear { start: 2.0, rate: 0.1 }.history(1.5, 10),
            Err(RulError::ThresholdBelowStart { .. })
        ));
        assert!(matches!(
            Law::with_life(LawKind::Linear, 1.0, 6.0, 0.0, 0.0, 0),
            Err(RulError::BadParameter { name: "life", .. })
        ));
        assert!(matches!(Law::Linear { start: 1.0, rate: 0.1 }.history(6.0, 10), Err(RulError::NoFailure { .. })));
        assert!(matches!(predict(LawKind::Linear, &[ok, ok], 6.0, &o), Err(RulError::TooFewFlights { .. })));
        let obs = [ok, Observation { flight: 1.0, ..ok }, Observation { flight: 1.0, ..ok }];
        assert_eq!(predict(LawKind::Linear, &obs, 6.0, &o), Err(RulError::Unordered(2)));
        let obs = [ok, Observation { flight: 1.0, sigma: 0.0, ..ok }, Observation { flight: 2.0, ..ok }];
        assert_eq!(predict(LawKind::Linear, &obs, 6.0, &o), Err(RulError::BadObservation(1)));
        let obs = [ok, Observation { flight: 1.0, value: -1.0, ..ok }, Observation { flight: 2.0, ..ok }];
        assert_eq!(predict(LawKind::Exponential, &obs, 6.0, &o), Err(RulError::BadObservation(1)));
        let o = RulOptions { confidence: 1.0, ..o };
        assert_eq!(predict(LawKind::Linear, &obs, 6.0, &o), Err(RulError::BadConfidence(1.0)));
    }
}
