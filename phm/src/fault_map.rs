//! Fault maps (paper section 6): for a pair of faults (G1, G2) and a parameter P, the curves
//! P = f(G1), one per level of G2, tabulated on a grid; the checks that make a map usable
//! (curves do not intersect, P depends on both faults), the dispersion band used in
//! identification, and bilinear evaluation between the grid points.

use serde::{Deserialize, Serialize};

/// Fraction of the map's largest variation used as the measurement dispersion (paper: 5 %).
pub const DISPERSION_FRACTION: f64 = 0.05;

/// Two readings of the paper's "maximum variation between the curves of each map".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DispersionRule {
    /// max - min of P over the whole map (default)
    MapRange,
    /// largest separation between the curves at one G1 level (the G2 effect only)
    CurveSeparation,
}

/// One fault map (paper section 6, figures 15-17): a parameter P tabulated over a grid of two
/// fault levels, read as the curves P = f(G1), one per level of G2.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultMap {
    /// FMU variable name of G1 (x axis)
    pub g1: String,
    /// levels of G1 at which P is tabulated, increasing, in the unit of the FMU variable (e.g.
    /// `fault.friction_factor`, dry friction as a multiple of nominal, 1..10); at least one
    pub g1_levels: Vec<f64>,
    /// FMU variable name of G2 (one curve per level)
    pub g2: String,
    /// levels of G2, one curve each, increasing, in the unit of the FMU variable (e.g.
    /// `fault.coil_short_a`, the fraction of shorted turns in phase a, 0..0.3); at least one
    pub g2_levels: Vec<f64>,
    /// e.g. "C control.current_reference / sine"
    pub parameter: String,
    /// `values[j][i] = P(g1_levels[i], g2_levels[j])`
    pub values: Vec<Vec<f64>>,
}

/// Usability assessment of one map.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapQuality {
    /// no two curves cross (their difference keeps one sign over all G1 levels)
    pub non_intersecting: bool,
    /// every curve is monotonic in G1
    pub monotonic_g1: bool,
    /// overall max - min of P on the map
    pub spread: f64,
    /// largest change of P along G1 on one curve
    pub sensitivity_g1: f64,
    /// largest separation between the curves at one G1 level
    pub sensitivity_g2: f64,
    /// the map passes all checks
    pub usable: bool,
    /// why it is not usable (empty if usable)
    pub reason: String,
}

/// `x >= min`, false when either is NaN (a NaN sensitivity is not enough).
fn at_least(x: f64, min: f64) -> bool {
    matches!(x.partial_cmp(&min), Some(std::cmp::Ordering::Greater | std::cmp::Ordering::Equal))
}

impl FaultMap {
    /// First and last G1 level, the map's domain along G1 (panics on an empty level list).
    pub fn g1_range(&self) -> (f64, f64) {
        (self.g1_levels[0], *self.g1_levels.last().unwrap())
    }
    /// First and last G2 level, the map's domain along G2 (panics on an empty level list).
    pub fn g2_range(&self) -> (f64, f64) {
        (self.g2_levels[0], *self.g2_levels.last().unwrap())
    }

    /// The curve P = f(G1) at the G2 level `g2_levels[j]`: P at each of `g1_levels`. Panics if
    /// `j` is not a G2 level index.
    pub fn curve(&self, j: usize) -> &[f64] {
        &self.values[j]
    }

    fn all(&self) -> impl Iterator<Item = f64> + '_ {
        self.values.iter().flatten().copied()
    }

    /// Overall max - min of P over the map.
    pub fn spread(&self) -> f64 {
        let (mn, mx) = self.all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        mx - mn
    }

    /// Half-width of the dispersion band: 5 % of the largest variation of P on the map.
    pub fn dispersion(&self) -> f64 {
        self.dispersion_with(DispersionRule::MapRange)
    }

    /// Half-width of the dispersion band, [`DISPERSION_FRACTION`] of the variation `rule`
    /// measures: the whole map's range of P, or the largest separation of the curves at one G1
    /// level. In the unit of P.
    pub fn dispersion_with(&self, rule: DispersionRule) -> f64 {
        match rule {
            DispersionRule::MapRange => DISPERSION_FRACTION * self.spread(),
            DispersionRule::CurveSeparation => DISPERSION_FRACTION * self.sensitivity_g2(),
        }
    }

    /// Largest change of P along G1 on one curve.
    pub fn sensitivity_g1(&self) -> f64 {
        self.values.iter().map(|c| crate::trend::span(c)).fold(0.0, f64::max)
    }

    /// Largest separation between the curves at one G1 level.
    pub fn sensitivity_g2(&self) -> f64 {
        (0..self.g1_levels.len())
            .map(|i| crate::trend::span(&self.values.iter().map(|c| c[i]).collect::<Vec<_>>()))
            .fold(0.0, f64::max)
    }

    /// Whether curves j and k cross: their difference changes sign by more than `tol`.
    fn cross(&self, j: usize, k: usize, tol: f64) -> bool {
        let (mut pos, mut neg) = (false, false);
        for i in 0..self.g1_levels.len() {
            let d = self.values[j][i] - self.values[k][i];
            if d > tol {
                pos = true;
            } else if d < -tol {
                neg = true;
            }
        }
        pos && neg
    }

    /// How deep the curves cross: over the pairs of curves, the largest of the smaller of
    /// their two excursions (the most one is above the other and the other above the one); 0
    /// for curves that do not cross. A crossing shallower than the parameter's noise is not
    /// told from none.
    pub fn crossing_depth(&self) -> f64 {
        let n = self.g2_levels.len();
        let mut depth: f64 = 0.0;
        for j in 0..n {
            for k in j + 1..n {
                let (mut up, mut down) = (0.0f64, 0.0f64);
                for i in 0..self.g1_levels.len() {
                    let d = self.values[j][i] - self.values[k][i];
                    (up, down) = (up.max(d), down.max(-d));
                }
                depth = depth.max(up.min(down));
            }
        }
        depth
    }

    /// Whether any two curves cross, so that a value of P no longer selects a G2 level once G1
    /// is known. Curves cross when their difference takes both signs by more than 1e-9 of the
    /// map's spread, so rounding where they touch does not count; see
    /// [`FaultMap::crossing_depth`] for how deep a crossing is.
    pub fn curves_intersect(&self) -> bool {
        let tol = 1e-9 * self.spread().max(1e-12);
        let n = self.g2_levels.len();
        (0..n).any(|j| (j + 1..n).any(|k| self.cross(j, k, tol)))
    }

    /// Assess the map; `min_sensitivity` is the smallest change of P that counts as
    /// measurable: each fault must move P by at least that much over the map.
    pub fn quality(&self, min_sensitivity: f64) -> MapQuality {
        let spread = self.spread();
        let tol = 1e-9 * spread.max(1e-12);
        let non_intersecting = !self.curves_intersect();
        let monotonic_g1 =
            self.values.iter().all(|c| crate::trend::classify(c, tol).is_monotonic() || crate::trend::span(c) <= tol);
        let sensitivity_g1 = self.sensitivity_g1();
        let sensitivity_g2 = self.sensitivity_g2();
        let finite = self.all().all(f64::is_finite);
        let mut reasons = Vec::new();
        if !finite {
            reasons.push("non-finite values".to_string());
        }
        if !non_intersecting {
            reasons.push("curves intersect".to_string());
        }
        if !monotonic_g1 {
            reasons.push("a curve is not monotonic in G1".to_string());
        }
        if !at_least(sensitivity_g1, min_sensitivity) {
            reasons.push(format!("insensitive to G1 ({sensitivity_g1:.1e} < {min_sensitivity:.0e})"));
        }
        if !at_least(sensitivity_g2, min_sensitivity) {
            reasons.push(format!("insensitive to G2 ({sensitivity_g2:.1e} < {min_sensitivity:.0e})"));
        }
        MapQuality {
            non_intersecting,
            monotonic_g1,
            spread,
            sensitivity_g1,
            sensitivity_g2,
            usable: reasons.is_empty(),
            reason: reasons.join("; "),
        }
    }

    /// Bilinear interpolation of P at (g1, g2), clamped to the map's domain.
    pub fn eval(&self, g1: f64, g2: f64) -> f64 {
        let (i, u) = locate(&self.g1_levels, g1);
        let (j, v) = locate(&self.g2_levels, g2);
        let p = |jj: usize, ii: usize| self.values[jj][ii];
        let i1 = (i + 1).min(self.g1_levels.len() - 1);
        let j1 = (j + 1).min(self.g2_levels.len() - 1);
        (1.0 - v) * ((1.0 - u) * p(j, i) + u * p(j, i1)) + v * ((1.0 - u) * p(j1, i) + u * p(j1, i1))
    }
}

/// Cell index and fraction of x in sorted levels (clamped).
fn locate(levels: &[f64], x: f64) -> (usize, f64) {
    let n = levels.len();
    if n == 1 || x <= levels[0] {
        return (0, 0.0);
    }
    if x >= levels[n - 1] {
        return (n - 2, 1.0);
    }
    let i = levels.partition_point(|&l| l <= x) - 1;
    let w = levels[i + 1] - levels[i];
    (i, if w > 0.0 { (x - levels[i]) / w } else { 0.0 })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub fn synthetic(param: &str, f: impl Fn(f64, f64) -> f64) -> FaultMap {
        let g1: Vec<f64> = (0..8).map(|i| 1.0 + i as f64).collect();
        let g2: Vec<f64> = (0..6).map(|j| 0.02 * j as f64).collect();
        let values = g2.iter().map(|&b| g1.iter().map(|&a| f(a, b)).collect()).collect();
        FaultMap {
            g1: "fault.friction_factor".into(),
            g1_levels: g1,
            g2: "fault.coil_short_a".into(),
            g2_levels: g2,
            parameter: param.into(),
            values,
        }
    }

    #[test]
    fn quality_and_eval() {
        let m = synthetic("P", |a, b| 1.0 - 0.01 * a - 2.0 * b);
        let q = m.quality(1e-3);
        assert!(q.usable, "{q:?}");
        assert!((m.eval(2.5, 0.03) - (1.0 - 0.025 - 0.06)).abs() < 1e-12);
        assert!((m.dispersion() - 0.05 * (0.07 + 0.2)).abs() < 1e-12);

        // crossing curves: slope in G1 depends on G2 sign
        let x = synthetic("X", |a, b| (b - 0.05) * (a - 4.5));
        assert!(x.curves_intersect());
        // curves 0 and 5 are furthest apart: (-0.05 vs +0.05) x (a - 4.5), a in 1..8
        assert!((x.crossing_depth() - 0.1 * 3.5).abs() < 1e-12, "{}", x.crossing_depth());
        assert_eq!(m.crossing_depth(), 0.0);
        assert!(!x.quality(1e-3).usable);

        // insensitive to G2
        let y = synthetic("Y", |a, b| 1.0 - 0.01 * a - 1e-3 * b);
        let q = y.quality(1e-3);
        assert!(!q.usable && q.reason.contains("G2"), "{q:?}");
        assert!((y.dispersion_with(DispersionRule::CurveSeparation) - 0.05 * 1e-4).abs() < 1e-12);
    }
}
