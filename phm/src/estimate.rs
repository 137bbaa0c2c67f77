//! Identification of several faults at once, beyond the paper's two-fault maps: features
//! (correlation coefficients, spectral line amplitudes) tabulated on a grid over n faults, an
//! error model per feature instead of a flat +-5 % band, the weighted least-squares estimate,
//! a joint confidence region and its projection on each fault, and a consistency figure.
//!
//! - The maps are tabulated at the nodes of a rectangular grid and read between them by
//!   multilinear interpolation ([`FeatureMaps::eval`]).
//! - The error of a feature ([`ErrorModel`]) adds in quadrature: measurement noise (the spread
//!   of the feature over reruns that differ only in the noise), interpolation error of the
//!   maps ([`FeatureMaps::interpolation_error`]) and the effect of faults the maps leave out.
//! - The misfit is chi^2(x) = sum_i ((P_i - f_i(x)) / sigma_i)^2. The estimate is its minimum;
//!   the region is chi^2 <= chi^2_min + q, q the `confidence` quantile of chi^2 with one degree
//!   of freedom per fault (a joint region, so each interval is conservative on its own); the
//!   consistency figure is the probability of a chi^2_min at least as large under the error
//!   model, with (features - faults) degrees of freedom: a case the maps cannot explain (an
//!   unmodelled fault, a wrong error model) gets a small one.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// One fault axis of the grid: the fault's name and its levels, strictly increasing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// FMU variable name of the fault (e.g. `fault.friction_factor`)
    pub name: String,
    /// fault levels of the grid along this axis, in the unit of the FMU variable; at least two,
    /// finite, strictly increasing ([`FeatureMaps::new`] checks)
    pub levels: Vec<f64>,
}

/// One feature tabulated at every node; `values[flat(node)]`, the last axis varying fastest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feature {
    /// name of the feature (e.g. the signal and input of a correlation coefficient, or a line)
    pub name: String,
    /// the feature at each node, as many as the grid has nodes, in the feature's own unit
    /// (dimensionless for C, the signal's unit for a line amplitude)
    pub values: Vec<f64>,
}

/// Features over a grid of fault levels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureMaps {
    /// the fault axes, one per fault, in the order of the levels in a node and of
    /// [`Estimate::faults`]
    pub axes: Vec<Axis>,
    /// the features, in the order of the measured values given to [`estimate`]
    pub features: Vec<Feature>,
    /// how the maps are read between the nodes
    #[serde(default)]
    pub interpolation: Interpolation,
}

/// How [`FeatureMaps`] are read between the nodes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interpolation {
    /// multilinear: the 2^n nodes of the cell
    #[default]
    Linear,
    /// tensor-product cubic Lagrange through the 4 nearest levels of each axis (3 or 2 where
    /// the axis has fewer): exact for cubic features, where multilinear is exact only for
    /// linear ones, so smooth but bent maps are read with a far smaller error
    Cubic,
}

/// Why [`FeatureMaps::new`] or [`estimate`] refuses its inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    /// The grid has no fault axis.
    #[error("no fault axis")]
    NoAxis,
    /// The named axis has fewer than two levels, a non-finite level or levels not strictly
    /// increasing: cells could not be located on it.
    #[error("axis `{0}` needs at least two strictly increasing, finite levels")]
    BadAxis(String),
    /// A feature's value count differs from the grid's node count.
    #[error("feature `{name}` has {found} values, the grid has {expected} nodes")]
    FeatureSize {
        /// the feature's name
        name: String,
        /// number of values it has
        found: usize,
        /// number of nodes of the grid (product of the axes' level counts)
        expected: usize,
    },
    /// The named feature has a NaN or infinite value at a node (a failed run, typically).
    #[error("feature `{0}` has a non-finite value at a node")]
    NonFiniteMap(String),
    /// The number of measured values differs from the number of features.
    #[error("{found} measured values for {expected} features")]
    Count {
        /// number of measured values given
        found: usize,
        /// number of features of the maps
        expected: usize,
    },
    /// The measured value of the named feature is NaN or infinite.
    #[error("measured `{0}` is not finite")]
    NonFiniteMeasured(String),
    /// The error model gives the named feature a sigma that is zero, negative or not finite:
    /// its residual could not be weighted.
    #[error("the error of feature `{0}` must be finite and > 0")]
    BadSigma(String),
    /// No more features than faults: the consistency test has no degree of freedom left.
    #[error("{features} features cannot test {faults} faults for consistency (need more features than faults)")]
    TooFewFeatures {
        /// number of features
        features: usize,
        /// number of faults (axes)
        faults: usize,
    },
    /// The confidence of [`EstimateOptions`] is not strictly between 0 and 1.
    #[error("confidence {0} must be in (0, 1)")]
    BadConfidence(f64),
}

impl FeatureMaps {
    /// Checks the axes (two or more increasing finite levels), the feature sizes and values.
    pub fn new(axes: Vec<Axis>, features: Vec<Feature>) -> Result<FeatureMaps, EstimateError> {
        if axes.is_empty() {
            return Err(EstimateError::NoAxis);
        }
        for a in &axes {
            let ok = a.levels.len() >= 2
                && a.levels.iter().all(|v| v.is_finite())
                && a.levels.windows(2).all(|w| w[1] > w[0]);
            if !ok {
                return Err(EstimateError::BadAxis(a.name.clone()));
            }
        }
        let nodes: usize = axes.iter().map(|a| a.levels.len()).product();
        for f in &features {
            if f.values.len() != nodes {
                return Err(EstimateError::FeatureSize {
                    name: f.name.clone(),
                    found: f.values.len(),
                    expected: nodes,
                });
            }
            if f.values.iter().any(|v| !v.is_finite()) {
                return Err(EstimateError::NonFiniteMap(f.name.clone()));
            }
        }
        Ok(FeatureMaps { axes, features, interpolation: Interpolation::Linear })
    }

    /// Number of grid nodes.
    pub fn nodes(&self) -> usize {
        self.axes.iter().map(|a| a.levels.len()).product()
    }

    /// The fault levels of node `flat` (the inverse of [`FeatureMaps::flat`]).
    pub fn node(&self, mut flat: usize) -> Vec<f64> {
        let mut x = vec![0.0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            x[k] = a.levels[flat % a.levels.len()];
            flat /= a.levels.len();
        }
        x
    }

    /// Flat index of the node with level indices `idx`.
    pub fn flat(&self, idx: &[usize]) -> usize {
        self.axes.iter().zip(idx).fold(0, |acc, (a, &i)| acc * a.levels.len() + i)
    }

    /// Feature `f` at fault levels `x` (clamped to the grid), read between the nodes as
    /// [`FeatureMaps::interpolation`] says (multilinear by default).
    pub fn eval(&self, f: usize, x: &[f64]) -> f64 {
        let mut corners = Vec::new();
        self.corners(x, &mut corners);
        corners.iter().map(|&(idx, w)| w * self.features[f].values[idx]).sum()
    }

    /// The nodes around `x` with non-zero weight and their interpolation weights (they sum to
    /// 1), into `out`: computed once, they serve every feature at that point.
    pub fn corners(&self, x: &[f64], out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.push((0, 1.0));
        let mut axis_weights = Vec::with_capacity(4);
        for (a, &v) in self.axes.iter().zip(x) {
            axis_weights.clear();
            match self.interpolation {
                Interpolation::Linear => {
                    let (i, t) = locate(&a.levels, v);
                    axis_weights.push((i, 1.0 - t));
                    if t != 0.0 {
                        axis_weights.push((i + 1, t));
                    }
                }
                Interpolation::Cubic => lagrange_weights(&a.levels, v, &mut axis_weights),
            }
            let m = a.levels.len();
            let len = out.len();
            for c in 0..len {
                let (idx, w) = out[c];
                for (k, &(i, wi)) in axis_weights.iter().enumerate() {
                    if k == 0 {
                        out[c] = (idx * m + i, w * wi);
                    } else {
                        out.push((idx * m + i, w * wi));
                    }
                }
            }
        }
    }

    /// Interpolation error of each feature, estimated from the maps themselves: at every node
    /// inside an axis, the value predicted linearly from its two neighbours along that axis
    /// misses the node by d. Linear interpolation across one cell of a smooth map errs by at
    /// most a quarter of that (the error grows with the square of the span, and the prediction
    /// spans two cells), so the estimate is the rms over the nodes of d / 4, the axes added in
    /// quadrature. An axis with two levels contributes nothing: its error is not observable.
    pub fn interpolation_error(&self) -> Vec<f64> {
        let n = self.axes.len();
        let dims: Vec<usize> = self.axes.iter().map(|a| a.levels.len()).collect();
        self.features
            .iter()
            .map(|feat| {
                let mut total = 0.0;
                for k in 0..n {
                    let (mut sum, mut count) = (0.0, 0usize);
                    for flat in 0..self.nodes() {
                        let idx = unflatten(flat, &dims);
                        let i = idx[k];
                        if i == 0 || i + 1 >= dims[k] {
                            continue;
                        }
                        let lv = &self.axes[k].levels;
                        let t = (lv[i] - lv[i - 1]) / (lv[i + 1] - lv[i - 1]);
                        let mut lo = idx.clone();
                        lo[k] = i - 1;
                        let mut hi = idx.clone();
                        hi[k] = i + 1;
                        let pred = (1.0 - t) * feat.values[self.flat(&lo)] + t * feat.values[self.flat(&hi)];
                        let d = feat.values[flat] - pred;
                        sum += (d / 4.0) * (d / 4.0);
                        count += 1;
                    }
                    if count > 0 {
                        total += sum / count as f64;
                    }
                }
                total.sqrt()
            })
            .collect()
    }
}

fn unflatten(mut flat: usize, dims: &[usize]) -> Vec<usize> {
    let mut idx = vec![0; dims.len()];
    for k in (0..dims.len()).rev() {
        idx[k] = flat % dims[k];
        flat /= dims[k];
    }
    idx
}

/// Lagrange weights at `v` (clamped to the grid) over the 4 levels nearest its cell: the
/// cell's two and one on each side, shifted inwards at the ends (fewer when the axis is short).
fn lagrange_weights(levels: &[f64], v: f64, out: &mut Vec<(usize, f64)>) {
    let m = levels.len();
    let (i, t) = locate(levels, v);
    let v = levels[i] + t * (levels[i + 1] - levels[i]);
    let n = m.min(4);
    let first = i.saturating_sub(1).min(m - n);
    for j in first..first + n {
        let w: f64 =
            (first..first + n).filter(|&k| k != j).map(|k| (v - levels[k]) / (levels[j] - levels[k])).product();
        out.push((j, w));
    }
}

/// The cell of `levels` holding `v` (clamped to the grid) and the weight of its upper node.
fn locate(levels: &[f64], v: f64) -> (usize, f64) {
    let last = levels.len() - 1;
    if v.is_nan() || v <= levels[0] {
        return (0, 0.0);
    }
    if v >= levels[last] {
        return (last - 1, 1.0);
    }
    let i = levels.partition_point(|&l| l <= v) - 1;
    (i, (v - levels[i]) / (levels[i + 1] - levels[i]))
}

/// The error of each feature, by source; they add in quadrature ([`ErrorModel::sigma`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorModel {
    /// spread (standard deviation) of the feature from measurement noise
    pub noise: Vec<f64>,
    /// interpolation error of the maps ([`FeatureMaps::interpolation_error`])
    pub interpolation: Vec<f64>,
    /// change of the feature caused by the faults the maps leave out, at the level the
    /// identification must tolerate
    pub unmodelled: Vec<f64>,
}

impl ErrorModel {
    /// Total error (standard deviation) of feature `i`, in the feature's unit: noise,
    /// interpolation and unmodelled errors added in quadrature, as independent sources.
    /// Panics if `i` is beyond any of the three lists.
    pub fn sigma(&self, i: usize) -> f64 {
        (self.noise[i].powi(2) + self.interpolation[i].powi(2) + self.unmodelled[i].powi(2)).sqrt()
    }
}

/// How the search runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimateOptions {
    /// points per axis of the search grid (the estimate is then refined around its minimum
    /// on a grid as fine again)
    pub resolution: usize,
    /// probability content of the joint region the intervals are projected from
    pub confidence: f64,
    /// below this consistency figure the case is flagged as one the maps cannot explain
    pub consistency_threshold: f64,
}

impl Default for EstimateOptions {
    fn default() -> Self {
        EstimateOptions { resolution: 41, confidence: 0.95, consistency_threshold: 0.01 }
    }
}

/// One fault's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultEstimate {
    /// the fault's axis name ([`Axis::name`])
    pub name: String,
    /// lower end of the fault's interval: the projection of the joint confidence region,
    /// half a search-grid step beyond its outermost point, clamped to the axis; in the unit of
    /// the axis levels
    pub low: f64,
    /// upper end of the interval, likewise
    pub high: f64,
    /// the least-squares estimate: the fault's level at the minimum of chi^2
    pub estimate: f64,
}

impl FaultEstimate {
    /// Whether `v` lies in `low..=high`, ends included.
    pub fn contains(&self, v: f64) -> bool {
        self.low <= v && v <= self.high
    }
}

/// The result of [`estimate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// one result per fault, in the order of [`FeatureMaps::axes`]
    pub faults: Vec<FaultEstimate>,
    /// chi^2 at the estimate
    pub chi2: f64,
    /// degrees of freedom of the consistency test: features - faults
    pub dof: usize,
    /// P(chi^2 >= chi2) under the error model: the consistency figure
    pub consistency: f64,
    /// consistency >= the threshold: the maps explain the case
    pub consistent: bool,
    /// (feature, (measured - map at the estimate) / sigma)
    pub residuals: Vec<(String, f64)>,
}

/// The faults behind `measured` (one value per feature of `maps`) under `errors`.
pub fn estimate(
    maps: &FeatureMaps,
    measured: &[f64],
    errors: &ErrorModel,
    opts: &EstimateOptions,
) -> Result<Estimate, EstimateError> {
    let nf = maps.features.len();
    if measured.len() != nf {
        return Err(EstimateError::Count { found: measured.len(), expected: nf });
    }
    for (f, v) in maps.features.iter().zip(measured) {
        if !v.is_finite() {
            return Err(EstimateError::NonFiniteMeasured(f.name.clone()));
        }
    }
    let sigma: Vec<f64> = (0..nf).map(|i| errors.sigma(i)).collect();
    for (f, s) in maps.features.iter().zip(&sigma) {
        if !(s.is_finite() && *s > 0.0) {
            return Err(EstimateError::BadSigma(f.name.clone()));
        }
    }
    let n = maps.axes.len();
    if nf <= n {
        return Err(EstimateError::TooFewFeatures { features: nf, faults: n });
    }
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(EstimateError::BadConfidence(opts.confidence));
    }
    let buffer = std::cell::RefCell::new(Vec::with_capacity(1 << n));
    let chi2 = |x: &[f64]| -> f64 {
        let mut corners = buffer.borrow_mut();
        maps.corners(x, &mut corners);
        (0..nf)
            .map(|i| {
                let v: f64 = corners.iter().map(|&(idx, w)| w * maps.features[i].values[idx]).sum();
                ((measured[i] - v) / sigma[i]).powi(2)
            })
            .sum()
    };
    let res = opts.resolution.max(3);
    let bounds: Vec<(f64, f64)> = maps.axes.iter().map(|a| (a.levels[0], a.levels[a.levels.len() - 1])).collect();
    let q = ChiSquared::new(n as f64).expect("n > 0").inverse_cdf(opts.confidence);
    // the minimum on a coarse grid over the whole domain
    let (mut best_x, mut best) = minimum(&search_grid(&bounds, res), &chi2);
    // The region is read from a grid over a box around the minimum, `res` points per axis;
    // the misfit can be steep (a sensitive feature, small errors), so the box starts at two
    // coarse cells on each side and grows on each side the region still touches, until it
    // no longer does or reaches the domain's edge. Points of the box grid refine the minimum.
    let coarse: Vec<f64> = bounds.iter().map(|(a, b)| (b - a) / (res - 1) as f64).collect();
    let mut half: Vec<(f64, f64)> = coarse.iter().map(|&h| (2.0 * h, 2.0 * h)).collect();
    let mut region: Vec<Vec<f64>>;
    let mut boxed: Vec<(f64, f64)>;
    let mut rounds = 0;
    loop {
        boxed = (0..n)
            .map(|k| ((best_x[k] - half[k].0).max(bounds[k].0), (best_x[k] + half[k].1).min(bounds[k].1)))
            .collect();
        let points: Vec<(Vec<f64>, f64)> = search_grid(&boxed, res)
            .into_iter()
            .map(|x| {
                let c = chi2(&x);
                (x, c)
            })
            .collect();
        if let Some((x, c)) = points.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
            if *c < best {
                (best_x, best) = (x.clone(), *c);
            }
        }
        region = points.into_iter().filter(|(_, c)| *c <= best + q).map(|(x, _)| x).collect();
        let mut grew = false;
        for k in 0..n {
            let step = (boxed[k].1 - boxed[k].0) / (res - 1) as f64;
            let lo = region.iter().map(|x| x[k]).fold(f64::INFINITY, f64::min);
            let hi = region.iter().map(|x| x[k]).fold(f64::NEG_INFINITY, f64::max);
            if lo <= boxed[k].0 + 0.5 * step && boxed[k].0 > bounds[k].0 {
                half[k].0 *= 2.0;
                grew = true;
            }
            if hi >= boxed[k].1 - 0.5 * step && boxed[k].1 < bounds[k].1 {
                half[k].1 *= 2.0;
                grew = true;
            }
        }
        rounds += 1;
        if !grew || rounds >= 12 {
            break;
        }
    }
    let faults = (0..n)
        .map(|k| {
            let step = (boxed[k].1 - boxed[k].0) / (res - 1) as f64;
            let (lo, hi) = region.iter().map(|x| x[k]).fold((best_x[k], best_x[k]), |(a, b), v| (a.min(v), b.max(v)));
            // half a grid step beyond the outermost point inside: the region's edge lies
            // between it and the next point, which is outside
            let (a, b) = bounds[k];
            FaultEstimate {
                name: maps.axes[k].name.clone(),
                low: (lo - 0.5 * step).max(a),
                high: (hi + 0.5 * step).min(b),
                estimate: best_x[k],
            }
        })
        .collect();
    let dof = nf - n;
    let consistency = 1.0 - ChiSquared::new(dof as f64).expect("dof > 0").cdf(best);
    let residuals =
        (0..nf).map(|i| (maps.features[i].name.clone(), (measured[i] - maps.eval(i, &best_x)) / sigma[i])).collect();
    Ok(Estimate {
        faults,
        chi2: best,
        dof,
        consistency,
        consistent: consistency >= opts.consistency_threshold,
        residuals,
    })
}

/// The point of `points` with the smallest misfit, and the misfit.
fn minimum(points: &[Vec<f64>], chi2: &impl Fn(&[f64]) -> f64) -> (Vec<f64>, f64) {
    points
        .iter()
        .map(|x| (x, chi2(x)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(x, c)| (x.clone(), c))
        .expect("a grid has points")
}

/// All points of a grid with `res` points per axis over `bounds`.
fn search_grid(bounds: &[(f64, f64)], res: usize) -> Vec<Vec<f64>> {
    let axes: Vec<Vec<f64>> =
        bounds.iter().map(|&(a, b)| (0..res).map(|k| a + (b - a) * k as f64 / (res - 1) as f64).collect()).collect();
    let total = res.pow(bounds.len() as u32);
    (0..total)
        .map(|mut flat| {
            let mut x = vec![0.0; bounds.len()];
            for k in (0..bounds.len()).rev() {
                x[k] = axes[k][flat % res];
                flat /= res;
            }
            x
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three faults, four features of known form: two linear, one quadratic, one bilinear.
    fn truth(x: &[f64]) -> [f64; 4] {
        [
            1.0 - 0.02 * x[0] - 0.5 * x[1],
            0.3 * x[1] + 2.0 * x[2],
            0.01 * x[0] * x[0] + x[2],
            1.0 - 0.1 * x[1] * x[0] - 0.2 * x[2],
        ]
    }

    fn maps() -> FeatureMaps {
        let axes = vec![
            Axis { name: "friction".into(), levels: (1..=8).map(f64::from).collect() },
            Axis { name: "coil".into(), levels: (0..=5).map(|k| 0.02 * k as f64).collect() },
            Axis { name: "ecc".into(), levels: (0..=4).map(|k| 0.025 * k as f64).collect() },
        ];
        let mut feats: Vec<Feature> = (0..4).map(|i| Feature { name: format!("P{i}"), values: Vec::new() }).collect();
        let probe = FeatureMaps { axes: axes.clone(), features: vec![], interpolation: Interpolation::Linear };
        for flat in 0..probe.nodes() {
            let v = truth(&probe.node(flat));
            for (f, v) in feats.iter_mut().zip(v) {
                f.values.push(v);
            }
        }
        FeatureMaps::new(axes, feats).unwrap()
    }

    fn errors(m: &FeatureMaps, noise: f64) -> ErrorModel {
        ErrorModel { noise: vec![noise; 4], interpolation: m.interpolation_error(), unmodelled: vec![0.0; 4] }
    }

    #[test]
    fn multilinear_evaluation_is_exact_on_nodes_and_on_multilinear_features() {
        let m = maps();
        for flat in [0, 17, 101, m.nodes() - 1] {
            let x = m.node(flat);
            assert_eq!(m.eval(0, &x), m.features[0].values[flat]);
        }
        // features 0 and 1 are linear: exact anywhere (to rounding, 1e-15 relative)
        let x = [3.3, 0.051, 0.061];
        assert!((m.eval(0, &x) - truth(&x)[0]).abs() < 1e-14);
        assert!((m.eval(1, &x) - truth(&x)[1]).abs() < 1e-14);
        // the quadratic one errs between nodes by at most h^2/8 * f'' = 1/8 * 0.02 = 2.5e-3
        let e = (m.eval(2, &x) - truth(&x)[2]).abs();
        assert!(e > 0.0 && e <= 2.5e-3 + 1e-15, "{e}");
        // clamped outside the grid
        assert_eq!(m.eval(1, &[0.0, -1.0, 9.0]), m.eval(1, &[1.0, 0.0, 0.1]));
        assert_eq!(m.flat(&[7, 5, 4]), m.nodes() - 1);
        assert_eq!(m.node(m.flat(&[2, 3, 1])), vec![3.0, 0.06, 0.025]);
    }

    #[test]
    fn cubic_interpolation_is_exact_for_cubic_features() {
        let mut m = maps();
        m.interpolation = Interpolation::Cubic;
        for x in [[3.3, 0.051, 0.061], [1.2, 0.001, 0.099], [7.9, 0.099, 0.0]] {
            for (i, want) in truth(&x).iter().enumerate() {
                assert!((m.eval(i, &x) - want).abs() < 1e-12, "feature {i} at {x:?}");
            }
        }
        // and still exact on the nodes, clamped outside
        assert_eq!(m.eval(2, &m.node(17)), m.features[2].values[17]);
        assert!((m.eval(1, &[0.0, -1.0, 9.0]) - m.eval(1, &[1.0, 0.0, 0.1])).abs() < 1e-15);
    }

    #[test]
    fn interpolation_error_sees_curvature_only() {
        let e = maps().interpolation_error();
        // linear features interpolate exactly, to the rounding of values of order 1
        assert!(e[0] < 1e-15 && e[1] < 1e-15, "{e:?}");
        // feature 2, 0.01 x^2 along friction (h = 1): every interior node misses the mean of
        // its neighbours by 0.01 h^2; a quarter of it, 2.5e-3, is exactly the largest error of
        // linear interpolation in a cell (h^2 / 8 * f'' = 0.02 / 8)
        assert!((e[2] - 0.0025).abs() < 1e-12, "{}", e[2]);
        // feature 3 couples friction and coil bilinearly: multilinear, so exact as well
        assert!(e[3] < 1e-15, "{}", e[3]);
    }

    #[test]
    fn an_off_grid_case_is_found_within_its_intervals() {
        let m = maps();
        let noise = 1e-3;
        let err = errors(&m, noise);
        let x = [4.4, 0.037, 0.071];
        let mut p = truth(&x).to_vec();
        // a noise draw of about one sigma on each feature
        for (i, v) in p.iter_mut().enumerate() {
            *v += noise * [0.8, -1.1, 0.5, -0.3][i];
        }
        let e = estimate(&m, &p, &err, &EstimateOptions::default()).unwrap();
        for (f, &t) in e.faults.iter().zip(&x) {
            assert!(f.contains(t), "{f:?} must contain {t}");
            assert!(f.low < f.estimate && f.estimate < f.high, "{f:?}");
        }
        // the friction estimate is within 5 % of its range (7)
        assert!((e.faults[0].estimate - x[0]).abs() < 0.35, "{:?}", e.faults[0]);
        assert!(e.consistent && e.consistency > 0.01, "{e:?}");
        assert_eq!(e.dof, 1);
    }

    #[test]
    fn a_case_the_maps_cannot_explain_is_flagged() {
        let m = maps();
        let err = errors(&m, 1e-3);
        let mut p = truth(&[4.4, 0.037, 0.071]).to_vec();
        // an unmodelled fault that moves one feature by 30 sigma
        p[0] += 0.03;
        let e = estimate(&m, &p, &err, &EstimateOptions::default()).unwrap();
        assert!(!e.consistent && e.consistency < 1e-6, "{e:?}");
        assert!(e.chi2 > 50.0, "{}", e.chi2);
    }

    #[test]
    fn larger_errors_give_wider_intervals() {
        let m = maps();
        let p = truth(&[4.4, 0.037, 0.071]).to_vec();
        let width = |noise| {
            let e = estimate(&m, &p, &errors(&m, noise), &EstimateOptions::default()).unwrap();
            e.faults[1].high - e.faults[1].low
        };
        assert!(width(1e-2) > 2.0 * width(1e-3), "{} vs {}", width(1e-2), width(1e-3));
    }

    #[test]
    fn bad_input_is_an_error() {
        let m = maps();
        let err = errors(&m, 1e-3);
        let o = EstimateOptions::default();
        assert_eq!(estimate(&m, &[0.0; 3], &err, &o), Err(EstimateError::Count { found: 3, expected: 4 }));
        assert_eq!(
            estimate(&m, &[0.0, f64::NAN, 0.0, 0.0], &err, &o),
            Err(EstimateError::NonFiniteMeasured("P1".into()))
        );
        let zero = ErrorModel { noise: vec![0.0; 4], interpolation: vec![0.0; 4], unmodelled: vec![0.0; 4] };
        assert_eq!(estimate(&m, &[0.0; 4], &zero, &o), Err(EstimateError::BadSigma("P0".into())));
        let bad = EstimateOptions { confidence: 1.0, ..o };
        assert_eq!(estimate(&m, &[0.0; 4], &err, &bad), Err(EstimateError::BadConfidence(1.0)));
        let three = FeatureMaps::new(m.axes.clone(), m.features[..3].to_vec()).unwrap();
        assert!(matches!(estimate(&three, &[0.0; 3], &err, &o), Err(EstimateError::TooFewFeatures { .. })));
        let axis = Axis { name: "x".into(), levels: vec![1.0, 1.0] };
        assert_eq!(FeatureMaps::new(vec![axis], vec![]), Err(EstimateError::BadAxis("x".into())));
        let short = Feature { name: "s".into(), values: vec![1.0] };
        assert!(matches!(FeatureMaps::new(m.axes.clone(), vec![short]), Err(EstimateError::FeatureSize { .. })));
    }
}
