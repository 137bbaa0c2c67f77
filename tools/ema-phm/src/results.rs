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

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Finding {
    pub id: String,
    pub paper: String,
    pub this_implementation: String,
    /// None: could not be evaluated (data missing)
    pub agrees: Option<bool>,
    pub why: String,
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
    pub fn new(id: &str, paper: &str, this: String, agrees: Option<bool>, why: String) -> Finding {
        Finding { id: id.into(), paper: paper.into(), this_implementation: this, agrees, why }
    }
}
