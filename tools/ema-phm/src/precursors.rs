//! The single-fault study's precursors: every run reduced to named quantities (`Quantity`: C
//! of a signal, the located fundamental, a line amplitude), their trends over the fault
//! levels (`TrendRow`) and the ranking of the usable precursors per fault.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::analysis::RunAnalysis;
use crate::faults::FaultKind;
use crate::scenario::StdCommand;
use crate::signals::COMMON_OUTPUTS;
use crate::spectrum::LineId;
use crate::trend::{classify, relative_span, Trend};

/// Which velocity spectrum a line belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Motor,
    User,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Motor => "motor",
            Side::User => "user",
        }
    }
}

/// A quantity tabulated per run. Written in tables and JSON as its label ("C motor.torque",
/// "motor f_M freq", "user f_M/3 amp").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// C of eq. 2 of a common output (one of `COMMON_OUTPUTS`)
    C(&'static str),
    /// frequency of the located fundamental of the motor velocity
    FundamentalFreq,
    /// amplitude of a line of the motor or user velocity spectrum
    LineAmp(Side, LineId),
}

impl Quantity {
    pub fn motor(l: LineId) -> Quantity {
        Quantity::LineAmp(Side::Motor, l)
    }
    pub fn user(l: LineId) -> Quantity {
        Quantity::LineAmp(Side::User, l)
    }

    /// Every quantity, in table order.
    pub fn all() -> Vec<Quantity> {
        let mut q: Vec<Quantity> = COMMON_OUTPUTS.iter().map(|s| Quantity::C(s)).collect();
        q.push(Quantity::FundamentalFreq);
        q.extend(LineId::ALL.iter().map(|&l| Quantity::motor(l)));
        q.extend(LineId::ALL.iter().map(|&l| Quantity::user(l)));
        q
    }

    /// Value of the quantity in a run (NaN where the run has none).
    pub fn of(self, run: &RunAnalysis) -> f64 {
        match self {
            Quantity::C(sig) => run.c(sig),
            Quantity::FundamentalFreq => run.motor_lines.as_ref().map(|l| l.fundamental.freq).unwrap_or(f64::NAN),
            Quantity::LineAmp(side, l) => {
                let lines = if side == Side::Motor { &run.motor_lines } else { &run.user_lines };
                lines.as_ref().map(|x| x.get(l).amp).unwrap_or(f64::NAN)
            }
        }
    }

    /// The fixed tolerance the study used before issue 10 (2e-5 for C, 0.5 % of the largest
    /// value for the rest), kept to show which verdicts the noise threshold changes.
    pub fn legacy_tolerance(self, values: &[f64]) -> f64 {
        match self {
            Quantity::C(_) => 2e-5,
            _ => 5e-3 * values.iter().fold(0.0f64, |a, v| a.max(v.abs())),
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Quantity::C(sig) => write!(f, "C {sig}"),
            Quantity::FundamentalFreq => write!(f, "motor f_M freq"),
            Quantity::LineAmp(side, l) => write!(f, "{} {} amp", side.name(), l.name()),
        }
    }
}

impl FromStr for Quantity {
    type Err = String;
    fn from_str(s: &str) -> Result<Quantity, String> {
        Quantity::all().into_iter().find(|q| q.to_string() == s).ok_or_else(|| format!("unknown quantity `{s}`"))
    }
}

impl Serialize for Quantity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Quantity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Quantity, D::Error> {
        String::deserialize(d)?.parse().map_err(serde::de::Error::custom)
    }
}

/// The spread of one quantity under one command over reruns that differ imperceptibly (the
/// model's own numerical noise) or by their sensor-noise draw.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoiseRow {
    /// the command
    pub command: StdCommand,
    /// the quantity
    pub quantity: Quantity,
    /// mean over the reruns
    pub mean: f64,
    /// sample standard deviation over the reruns
    pub sigma: f64,
}

/// The noise floor of every quantity: what a step between fault levels must exceed to count.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// how the reruns differ, for the report
    pub source: String,
    /// number of reruns per command
    pub reruns: usize,
    /// one row per command and quantity
    pub rows: Vec<NoiseRow>,
}

/// How many standard deviations of the noise a step must exceed to count as a change.
pub const NOISE_SIGMAS: f64 = 3.0;

impl NoiseFloor {
    /// The spread of every quantity over reruns of the same case (each run with its command).
    pub fn from_runs(source: &str, runs: &[(StdCommand, RunAnalysis)]) -> NoiseFloor {
        let mut rows = Vec::new();
        let mut reruns = usize::MAX;
        for c in StdCommand::MAP_COMMANDS {
            let of_c: Vec<&RunAnalysis> = runs.iter().filter(|(k, _)| *k == c).map(|(_, r)| r).collect();
            if of_c.len() < 2 {
                continue;
            }
            reruns = reruns.min(of_c.len());
            for q in Quantity::all() {
                let x: Vec<f64> = of_c.iter().map(|r| q.of(r)).collect();
                let n = x.len() as f64;
                let mean = x.iter().sum::<f64>() / n;
                let sigma = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
                rows.push(NoiseRow { command: c, quantity: q, mean, sigma });
            }
        }
        NoiseFloor { source: source.into(), reruns: if rows.is_empty() { 0 } else { reruns }, rows }
    }

    /// The standard deviation of a quantity under a command (NaN if not measured).
    pub fn sigma(&self, c: StdCommand, q: Quantity) -> f64 {
        self.rows.iter().find(|r| r.command == c && r.quantity == q).map_or(f64::NAN, |r| r.sigma)
    }

    /// The step a trend must exceed: `NOISE_SIGMAS` standard deviations (0 where the reruns
    /// agree to the bit: then any change is the fault's).
    pub fn threshold(&self, c: StdCommand, q: Quantity) -> f64 {
        let s = self.sigma(c, q);
        if s.is_finite() {
            NOISE_SIGMAS * s
        } else {
            0.0
        }
    }
}

/// Which tolerance the trends are classified with.
#[derive(Debug, Clone, Copy)]
pub enum Tolerance<'a> {
    /// 3 sigma of the quantity over the reruns
    Noise(&'a NoiseFloor),
    /// the fixed tolerance of the study before issue 10 ([`Quantity::legacy_tolerance`])
    Legacy,
}

impl Tolerance<'_> {
    fn of(self, c: StdCommand, q: Quantity, values: &[f64]) -> f64 {
        match self {
            Tolerance::Noise(floor) => floor.threshold(c, q),
            Tolerance::Legacy => q.legacy_tolerance(values),
        }
    }
}

/// A single-fault sweep result row.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SingleRow {
    pub fault: FaultKind,
    pub level: f64,
    pub command: StdCommand,
    pub run: RunAnalysis,
}

/// The trend of one quantity of one fault under one command.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendRow {
    pub fault: FaultKind,
    pub command: StdCommand,
    pub quantity: Quantity,
    pub levels: Vec<f64>,
    pub values: Vec<f64>,
    pub trend: Trend,
    /// the step below which a change between levels counts as none
    #[serde(default)]
    pub tolerance: f64,
    pub relative_span: f64,
    /// a spectral line that reaches at least 1 % of the nominal fundamental of its spectrum
    /// (always true for C and frequencies)
    pub significant: bool,
    /// monotonic, relative span >= 1 % and significant
    pub usable_precursor: bool,
}

/// The trend of one quantity over the sorted levels of one fault under one command.
fn trend_row(fault: FaultKind, command: StdCommand, rows: &[&SingleRow], q: Quantity, tol: Tolerance) -> TrendRow {
    let levels: Vec<f64> = rows.iter().map(|r| r.level).collect();
    let values: Vec<f64> = rows.iter().map(|r| q.of(&r.run)).collect();
    let tolerance = tol.of(command, q, &values);
    let trend = classify(&values, tolerance);
    let rs = relative_span(&values);
    // a line below 1 % of its spectrum's nominal fundamental is noise floor
    let significant = match q {
        Quantity::LineAmp(side, _) => {
            let reference = Quantity::LineAmp(side, LineId::Fundamental).of(&rows[0].run);
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max) >= 0.01 * reference
        }
        _ => true,
    };
    TrendRow {
        fault,
        command,
        quantity: q,
        levels,
        values,
        trend,
        tolerance,
        relative_span: rs,
        significant,
        usable_precursor: trend.is_monotonic() && rs >= 0.01 && significant,
    }
}

/// The trends of every quantity, per fault and map command, over the levels `keep` accepts.
pub fn group_trends(single: &[SingleRow], tol: Tolerance, keep: impl Fn(FaultKind, f64) -> bool) -> Vec<TrendRow> {
    let mut out = Vec::new();
    for f in FaultKind::ALL {
        for c in StdCommand::MAP_COMMANDS {
            let mut rows: Vec<&SingleRow> =
                single.iter().filter(|r| r.fault == f && r.command == c && keep(f, r.level)).collect();
            rows.sort_by(|a, b| a.level.total_cmp(&b.level));
            if rows.is_empty() {
                continue;
            }
            out.extend(Quantity::all().into_iter().map(|q| trend_row(f, c, &rows, q, tol)));
        }
    }
    out
}

/// The usable precursors of each fault, largest relative span first.
pub fn rank(trends: &[TrendRow]) -> BTreeMap<String, Vec<TrendRow>> {
    let mut m = BTreeMap::new();
    for f in FaultKind::ALL {
        let mut v: Vec<TrendRow> = trends
            .iter()
            .filter(|t| t.fault == f && t.usable_precursor && t.quantity != Quantity::FundamentalFreq)
            .cloned()
            .collect();
        v.sort_by(|a, b| b.relative_span.total_cmp(&a.relative_span));
        m.insert(f.key().to_string(), v);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(c: [f64; 6]) -> RunAnalysis {
        RunAnalysis {
            scenario: "ramp".into(),
            faults: vec![],
            corr: COMMON_OUTPUTS.iter().zip(c).map(|(s, v)| (s.to_string(), v)).collect(),
            mean_motor_speed: 0.0,
            motor_lines: None,
            user_lines: None,
            motor_lines_binned: None,
            user_lines_binned: None,
            motor_dominant: None,
            user_dominant: None,
        }
    }

    #[test]
    fn noise_floor_is_three_sigma_of_the_reruns_and_sets_the_trend_tolerance() {
        // C of user.position 1, 1.002, 1.004 over three reruns: sample sigma 0.002; the other
        // C the same in every rerun
        let runs: Vec<(StdCommand, RunAnalysis)> =
            [1.0, 1.002, 1.004].iter().map(|&v| (StdCommand::Ramp, run([v, 1.0, 1.0, 1.0, 1.0, 1.0]))).collect();
        let f = NoiseFloor::from_runs("test", &runs);
        assert_eq!(f.reruns, 3);
        let q = Quantity::C(COMMON_OUTPUTS[0]);
        assert!((f.sigma(StdCommand::Ramp, q) - 0.002).abs() < 1e-15, "{}", f.sigma(StdCommand::Ramp, q));
        assert!((f.threshold(StdCommand::Ramp, q) - 0.006).abs() < 1e-15);
        assert_eq!(f.threshold(StdCommand::Ramp, Quantity::C(COMMON_OUTPUTS[1])), 0.0);
        // not measured under the sine: no threshold
        assert_eq!(f.threshold(StdCommand::Sine, q), 0.0);
        // a sweep that wanders within 3 sigma (0.006) is constant; the legacy 2e-5 calls it
        // non-monotonic
        let rows: Vec<SingleRow> = [1.0, 1.003, 1.001, 1.004]
            .iter()
            .enumerate()
            .map(|(k, &v)| SingleRow {
                fault: FaultKind::Friction,
                level: 1.0 + k as f64,
                command: StdCommand::Ramp,
                run: run([v, 1.0, 1.0, 1.0, 1.0, 1.0]),
            })
            .collect();
        let t = |tol| group_trends(&rows, tol, |_, _| true).into_iter().find(|t| t.quantity == q).unwrap().trend;
        assert_eq!(t(Tolerance::Noise(&f)), Trend::Constant);
        assert_eq!(t(Tolerance::Legacy), Trend::NonMonotonic);
        // the paper's range keeps the first two levels only
        let kept = group_trends(&rows, Tolerance::Legacy, |_, lv| lv <= 2.0);
        assert_eq!(kept.iter().find(|t| t.quantity == q).unwrap().levels, [1.0, 2.0]);
    }

    #[test]
    fn quantity_labels_round_trip() {
        let all = Quantity::all();
        assert_eq!(all.len(), 6 + 1 + 7 + 7);
        assert_eq!(Quantity::C("motor.torque").to_string(), "C motor.torque");
        assert_eq!(Quantity::motor(LineId::Sub3).to_string(), "motor f_M/3 amp");
        assert_eq!(Quantity::FundamentalFreq.to_string(), "motor f_M freq");
        for q in all {
            assert_eq!(q.to_string().parse::<Quantity>(), Ok(q));
        }
        assert!("C nothing".parse::<Quantity>().is_err());
    }
}
