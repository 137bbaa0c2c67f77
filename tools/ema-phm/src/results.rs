//! The study's results as one serialisable value (`StudyResults`, written as study.json) and
//! its parts: pair search, Fig. 18 case, findings, timings.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::campaign::MapResult;
use crate::config::StudyConfig;
use crate::faults::FaultKind;
use crate::identify::Identification;
use crate::precursors::{Quantity, SingleRow, TrendRow};
use crate::scenario::StdCommand;
use crate::trace::Trace;
use crate::trend::span;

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

/// One of the paper's findings checked against the study's numbers.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Finding {
    /// "F1", "F2a", ...
    pub id: String,
    /// the paper's claim
    pub paper: String,
    /// what this implementation measures (over the paper's fault range)
    pub this_implementation: String,
    /// whether the check passes over the paper's fault range (None: could not be evaluated)
    pub agrees: Option<bool>,
    /// why it agrees or not
    pub why: String,
    /// Some(reason): the check holds by construction of the model or the method, so passing
    /// it is no agreement with the paper
    #[serde(default)]
    pub by_construction: Option<String>,
    /// what the check now demands beyond the study before issue 10, if it was made stricter
    #[serde(default)]
    pub stricter: Option<String>,
    /// the same check over the FMU's whole fault range
    #[serde(default)]
    pub full_range: Option<RangeCheck>,
    /// the check over the whole range with the fixed tolerance of the study before issue 10
    /// (2e-5 for C), to tell in the change table what the noise threshold changed
    #[serde(default)]
    pub legacy_tolerance_agrees: Option<bool>,
    /// the same with the spectral lines read at the FFT bins instead of at their peaks (what
    /// the refinement changed)
    #[serde(default)]
    pub binned_agrees: Option<bool>,
}

/// A finding's check over another range of fault levels.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RangeCheck {
    /// whether the check passes there
    pub agrees: Option<bool>,
    /// what is measured there
    pub this_implementation: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Timings {
    pub monitor_s: f64,
    pub single_fault_s: f64,
    pub campaign_s: f64,
    pub pair_search_s: f64,
    pub fig18_s: f64,
    #[serde(default)]
    pub three_fault_s: f64,
    /// the sensor-noise repetition (its noise floor, maps and Fig. 18 case)
    #[serde(default)]
    pub noise_s: f64,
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
    /// the three-fault identification and its off-grid validation (beyond the paper)
    #[serde(default)]
    pub three_fault: Option<crate::multi_fault::ThreeFaultStudy>,
    pub findings: Vec<Finding>,
    /// the findings whose verdict differs from the study before issue 10, and why
    #[serde(default)]
    pub changes: Vec<Change>,
    /// the model's numerical noise: the spread of every quantity over reruns of the nominal
    /// case that differ imperceptibly; 3 sigma of it is the step a trend must exceed
    pub noise_floor: crate::precursors::NoiseFloor,
    /// the study's parts repeated with realistic sensor noise (None: skipped)
    #[serde(default)]
    pub sensor_noise: Option<crate::noise::NoiseStudy>,
    pub timings: Timings,
    /// traces kept for the figures: (label, scenario index in map_scenarios(), EMA trace)
    #[serde(skip)]
    pub traces: Vec<(String, usize, Trace)>,
    #[serde(skip)]
    pub monitors: Vec<Trace>,
}

impl StudyResults {
    /// The trend of a quantity of a fault under a command.
    pub fn trend(&self, f: FaultKind, c: StdCommand, q: Quantity) -> Option<&TrendRow> {
        self.trends.iter().find(|t| t.fault == f && t.command == c && t.quantity == q)
    }
    pub fn span_of(&self, f: FaultKind, c: StdCommand, q: Quantity) -> f64 {
        self.trend(f, c, q).map(|t| span(&t.values)).unwrap_or(f64::NAN)
    }
}

impl Finding {
    /// A finding with its check's outcome.
    pub fn new(id: &str, paper: &str, this: String, agrees: Option<bool>, why: String) -> Finding {
        Finding {
            id: id.into(),
            paper: paper.into(),
            this_implementation: this,
            agrees,
            why,
            by_construction: None,
            stricter: None,
            full_range: None,
            legacy_tolerance_agrees: None,
            binned_agrees: None,
        }
    }

    /// Mark the finding as holding by construction, with the reason.
    pub fn by_construction(mut self, reason: &str) -> Finding {
        self.by_construction = Some(reason.into());
        self
    }

    /// Say what the check demands beyond the previous study's.
    pub fn stricter(mut self, what: &str) -> Finding {
        self.stricter = Some(what.into());
        self
    }

    /// The judgement in one word: "agrees", "disagrees", "by construction" (the check passes
    /// but shows no agreement), "fails by construction" (a check that should hold by
    /// construction fails: a bug) or "n/a".
    pub fn verdict(&self) -> &'static str {
        match (self.by_construction.is_some(), self.agrees) {
            (true, Some(true)) => "by construction",
            (true, Some(false)) => "fails by construction",
            (false, Some(true)) => "agrees",
            (false, Some(false)) => "disagrees",
            (_, None) => "n/a",
        }
    }
}

/// A finding whose verdict differs from the previous study's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Change {
    /// the finding
    pub id: String,
    /// its verdict in the previous study (at `commit`)
    pub before: String,
    /// its verdict now
    pub after: String,
    /// the previous study's commit
    pub commit: String,
    /// what changed it, each cause with its data
    pub why: Vec<String>,
}
