//! Identification with fault maps (paper section 6): for measured parameters P1..Pn, each
//! map's band P_i +- delta_i (delta_i = 5 % of the map's largest variation) selects a region of
//! the (G1, G2) plane; the maps are intersected one after the other and the interval of each
//! fault is the extent of the region. Beyond the paper: a point estimate (weighted
//! least-squares over the region, or over the whole domain if the region is empty) and the
//! flag `empty`.
//!
//! The plane is sampled on a fine grid (default 241 x 241 points) over the common domain of
//! the maps; P between the map's grid points is bilinear.

use serde::{Deserialize, Serialize};

use crate::fault_map::{DispersionRule, FaultMap};

/// What the identification says about one fault, in the unit of its FMU variable.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Interval {
    /// lower end of the feasible region along this fault, widened by half a fine-grid cell
    /// and clamped to the domain; None when the region is empty
    pub low: Option<f64>,
    /// upper end, likewise; None when the region is empty
    pub high: Option<f64>,
    /// least-squares point estimate: the fine-grid point of the region (of the whole domain if
    /// the region is empty) with the smallest sum of ((P_i - map_i) / delta_i)^2
    pub estimate: f64,
}

/// Region after applying one more map.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Stage {
    /// the map's parameter name ([`FaultMap::parameter`])
    pub parameter: String,
    /// measured value of that parameter, in the unit of P
    pub measured: f64,
    /// half-width delta of the band P +- delta the map admits, in the unit of P (at least 1e-12,
    /// so a flat map does not divide by zero)
    pub dispersion: f64,
    /// (low, high) of G1 over the region left after this map and those before it, widened
    /// by half a fine-grid cell; None once the region is empty
    pub g1: Option<(f64, f64)>,
    /// (low, high) of G2, likewise
    pub g2: Option<(f64, f64)>,
    /// fraction of the domain still feasible
    pub area_fraction: f64,
}

/// The result of [`identify`]: an interval and an estimate per fault, how each map narrowed
/// the region, and the final region itself.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Identification {
    /// FMU variable name of G1, shared by all the maps
    pub g1_name: String,
    /// FMU variable name of G2
    pub g2_name: String,
    /// interval and estimate of G1
    pub g1: Interval,
    /// interval and estimate of G2
    pub g2: Interval,
    /// no fine-grid point lies in every band: the measurements are inconsistent with the maps
    /// (or the bands too narrow); the intervals are then None and the estimate is taken over
    /// the whole domain
    pub empty: bool,
    /// the region after each map, one stage per map in the order applied
    pub stages: Vec<Stage>,
    /// G1 coordinates of the fine grid, evenly spaced over the maps' common domain
    pub grid_g1: Vec<f64>,
    /// G2 coordinates of the fine grid, likewise
    pub grid_g2: Vec<f64>,
    /// feasible region on the fine grid: one string per G2 level (row j), '1' where the
    /// point `(grid_g1[i], grid_g2[j])` is feasible, '0' elsewhere
    pub mask: Vec<String>,
}

/// Why [`identify`] refuses its inputs.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// The list of maps is empty: there is no region to narrow.
    #[error("no fault map given")]
    NoMaps,
    /// The number of maps and of measured values differ (maps, values); each map needs its
    /// own measured parameter.
    #[error("{0} maps but {1} measured values")]
    Count(usize, usize),
    /// A map is over another fault pair than the first: its (G1, G2) names after the first
    /// map's. Regions of different planes cannot be intersected.
    #[error("maps are over different fault pairs ({0} x {1} vs {2} x {3})")]
    Pair(String, String, String, String),
    /// The measured value for the named parameter is NaN or infinite.
    #[error("measured value for `{0}` is not finite")]
    NonFinite(String),
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect()
}

/// Identify (G1, G2) from measured values, one per map, maps applied in the given order,
/// with the default dispersion rule (5 % of the map's range).
pub fn identify(maps: &[FaultMap], measured: &[f64], resolution: usize) -> Result<Identification, IdentifyError> {
    identify_with(maps, measured, resolution, DispersionRule::MapRange)
}

/// [`identify`] with the dispersion band chosen by `rule`. Each map's band P_i +- delta_i
/// removes from a `resolution` x `resolution` grid (at least 3 x 3) over the maps' common
/// domain the points where the bilinear map lies outside it; the intervals are the extent of
/// the points left after all maps.
///
/// Refuses no maps ([`IdentifyError::NoMaps`]), a count of values other than of maps
/// ([`IdentifyError::Count`]), maps over different fault pairs ([`IdentifyError::Pair`]) and
/// non-finite measured values ([`IdentifyError::NonFinite`]).
pub fn identify_with(
    maps: &[FaultMap],
    measured: &[f64],
    resolution: usize,
    rule: DispersionRule,
) -> Result<Identification, IdentifyError> {
    if maps.is_empty() {
        return Err(IdentifyError::NoMaps);
    }
    if maps.len() != measured.len() {
        return Err(IdentifyError::Count(maps.len(), measured.len()));
    }
    for (m, v) in maps.iter().zip(measured) {
        if m.g1 != maps[0].g1 || m.g2 != maps[0].g2 {
            return Err(IdentifyError::Pair(maps[0].g1.clone(), maps[0].g2.clone(), m.g1.clone(), m.g2.clone()));
        }
        if !v.is_finite() {
            return Err(IdentifyError::NonFinite(m.parameter.clone()));
        }
    }
    // common domain
    let lo1 = maps.iter().map(|m| m.g1_range().0).fold(f64::NEG_INFINITY, f64::max);
    let hi1 = maps.iter().map(|m| m.g1_range().1).fold(f64::INFINITY, f64::min);
    let lo2 = maps.iter().map(|m| m.g2_range().0).fold(f64::NEG_INFINITY, f64::max);
    let hi2 = maps.iter().map(|m| m.g2_range().1).fold(f64::INFINITY, f64::min);
    let n = resolution.max(3);
    let gx = linspace(lo1, hi1, n);
    let gy = linspace(lo2, hi2, n);
    let mut mask = vec![vec![true; n]; n];
    let mut stages = Vec::new();
    let deltas: Vec<f64> = maps.iter().map(|m| m.dispersion_with(rule).max(1e-12)).collect();
    let mut cost = vec![vec![0.0f64; n]; n];
    for ((m, &p), &d) in maps.iter().zip(measured).zip(&deltas) {
        for (j, &y) in gy.iter().enumerate() {
            for (i, &x) in gx.iter().enumerate() {
                let v = m.eval(x, y);
                let r = (v - p) / d;
                cost[j][i] += r * r;
                if r.abs() > 1.0 {
                    mask[j][i] = false;
                }
            }
        }
        let (b1, b2, frac) = bbox(&mask, &gx, &gy);
        stages.push(Stage {
            parameter: m.parameter.clone(),
            measured: p,
            dispersion: d,
            g1: b1,
            g2: b2,
            area_fraction: frac,
        });
    }
    let (b1, b2, _) = bbox(&mask, &gx, &gy);
    let empty = b1.is_none();
    // point estimate: least squares, restricted to the region when it is not empty
    let mut best = (f64::INFINITY, 0usize, 0usize);
    for j in 0..n {
        for i in 0..n {
            if (empty || mask[j][i]) && cost[j][i] < best.0 {
                best = (cost[j][i], j, i);
            }
        }
    }
    let est1 = gx[best.2];
    let est2 = gy[best.1];
    Ok(Identification {
        g1_name: maps[0].g1.clone(),
        g2_name: maps[0].g2.clone(),
        g1: Interval { low: b1.map(|b| b.0), high: b1.map(|b| b.1), estimate: est1 },
        g2: Interval { low: b2.map(|b| b.0), high: b2.map(|b| b.1), estimate: est2 },
        empty,
        stages,
        grid_g1: gx,
        grid_g2: gy,
        mask: mask.iter().map(|row| row.iter().map(|&m| if m { '1' } else { '0' }).collect()).collect(),
    })
}

type Bbox = (Option<(f64, f64)>, Option<(f64, f64)>, f64);

/// Extent of the feasible cells, widened by half a grid cell on each side (clamped to the
/// domain) so that an interval covers the true value between two grid points.
fn bbox(mask: &[Vec<bool>], gx: &[f64], gy: &[f64]) -> Bbox {
    let (mut i0, mut i1, mut j0, mut j1, mut count) = (usize::MAX, 0, usize::MAX, 0, 0usize);
    for (j, row) in mask.iter().enumerate() {
        for (i, &m) in row.iter().enumerate() {
            if m {
                i0 = i0.min(i);
                i1 = i1.max(i);
                j0 = j0.min(j);
                j1 = j1.max(j);
                count += 1;
            }
        }
    }
    let total = (mask.len() * gx.len()) as f64;
    if count == 0 {
        return (None, None, 0.0);
    }
    let hx = 0.5 * (gx[1] - gx[0]);
    let hy = 0.5 * (gy[1] - gy[0]);
    let cl = |v: f64, a: f64, b: f64| v.clamp(a, b);
    let (ax, bx) = (gx[0], gx[gx.len() - 1]);
    let (ay, by) = (gy[0], gy[gy.len() - 1]);
    (
        Some((cl(gx[i0] - hx, ax, bx), cl(gx[i1] + hx, ax, bx))),
        Some((cl(gy[j0] - hy, ay, by), cl(gy[j1] + hy, ay, by))),
        count as f64 / total,
    )
}

impl Interval {
    /// Whether `v` lies in `low..=high`, ends included; false when the region is empty.
    pub fn contains(&self, v: f64) -> bool {
        matches!((self.low, self.high), (Some(a), Some(b)) if a <= v && v <= b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fault_map::tests::synthetic;

    #[test]
    fn round_trip_on_synthetic_maps() {
        // three independent parameters of (friction factor a, coil short b)
        let m1 = synthetic("P1", |a, b| 1.0 - 0.02 * a - 1.5 * b);
        let m2 = synthetic("P2", |a, b| 0.9 - 0.005 * a * a + 0.8 * b);
        let m3 = synthetic("P3", |a, b| 0.95 + 0.01 * a - 3.0 * b * b - 0.4 * b);
        let maps = [m1, m2, m3];
        for &(a, b) in &[(4.0, 0.04), (1.5, 0.0), (7.3, 0.09), (2.2, 0.07)] {
            let meas: Vec<f64> = maps.iter().map(|m| m.eval(a, b)).collect();
            let id = identify(&maps, &meas, 241).unwrap();
            assert!(!id.empty);
            assert!(id.g1.contains(a), "{a} not in {:?}", id.g1);
            assert!(id.g2.contains(b), "{b} not in {:?}", id.g2);
            assert!((id.g1.estimate - a).abs() < 0.1, "{:?}", id.g1);
            assert!((id.g2.estimate - b).abs() < 0.003, "{:?}", id.g2);
            // each stage narrows (or keeps) the region
            for w in id.stages.windows(2) {
                assert!(w[1].area_fraction <= w[0].area_fraction);
            }
            // intervals are narrower than the domain
            let (l, h) = (id.g1.low.unwrap(), id.g1.high.unwrap());
            assert!(h - l < 7.0 * 0.6, "{l}..{h}");
        }
    }

    #[test]
    fn inconsistent_measurements_give_an_empty_region() {
        let m1 = synthetic("P1", |a, b| 1.0 - 0.02 * a - 1.5 * b);
        let m2 = synthetic("P2", |a, b| 1.0 - 0.02 * a - 1.5 * b);
        let id = identify(&[m1.clone(), m2], &[m1.eval(2.0, 0.02), m1.eval(7.0, 0.09)], 101).unwrap();
        assert!(id.empty);
        assert!(id.g1.low.is_none());
        assert!(identify(&[m1], &[1.0, 2.0], 10).is_err());
    }
}
