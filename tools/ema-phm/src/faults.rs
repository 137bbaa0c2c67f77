//! The progressive faults of the study (`FaultKind`): their keys in reports and JSON, their
//! FMU variables and labels, and the caps of the fault-map domains.

use serde::{Deserialize, Serialize};

/// A progressive fault of the study: its key in reports/JSON and its FMU variable.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FaultKind {
    Friction,
    Backlash,
    CoilShort,
    Eccentricity,
}

impl FaultKind {
    pub const ALL: [FaultKind; 4] =
        [FaultKind::Friction, FaultKind::Backlash, FaultKind::CoilShort, FaultKind::Eccentricity];
    pub fn key(self) -> &'static str {
        match self {
            FaultKind::Friction => "friction_factor",
            FaultKind::Backlash => "backlash",
            FaultKind::CoilShort => "coil_short",
            FaultKind::Eccentricity => "eccentricity",
        }
    }
    pub fn var(self) -> &'static str {
        match self {
            FaultKind::Friction => "fault.friction_factor",
            FaultKind::Backlash => "fault.backlash",
            FaultKind::CoilShort => "fault.coil_short_a",
            FaultKind::Eccentricity => "fault.eccentricity",
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            FaultKind::Friction => "friction factor [x nominal]",
            FaultKind::Backlash => "backlash [rad]",
            FaultKind::CoilShort => "coil short ratio, phase a",
            FaultKind::Eccentricity => "static eccentricity ratio",
        }
    }
    /// Cap of the map domain and of the paper's range the findings are judged over (the
    /// paper's maps span friction to 8 x nominal and small BLDC fault ratios, to 0.1).
    pub fn map_cap(self) -> f64 {
        match self {
            FaultKind::Friction => 8.0,
            FaultKind::Backlash => f64::INFINITY,
            FaultKind::CoilShort | FaultKind::Eccentricity => 0.1,
        }
    }
    /// Extra small levels in the single-fault sweep (to see the paper's 0.02 / 1 % thresholds).
    pub fn extra_levels(self) -> &'static [f64] {
        match self {
            FaultKind::CoilShort => &[0.01, 0.02, 0.03],
            FaultKind::Eccentricity => &[0.005, 0.01, 0.02],
            _ => &[],
        }
    }
    /// Whether a level lies in the paper's range (at most the map cap).
    pub fn in_paper_range(self, level: f64) -> bool {
        level <= self.map_cap() * (1.0 + 1e-12)
    }
    pub fn from_var(v: &str) -> Option<FaultKind> {
        FaultKind::ALL.into_iter().find(|f| f.var() == v)
    }
}

pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![a];
    }
    (0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect()
}
