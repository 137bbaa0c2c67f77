//! Fault levels read from the FMU's modelDescription (start value = nominal, min/max =
//! range): the single-fault sweep levels, the map domains (capped to the region the paper's
//! maps show, never beyond the FMU's range) and full fault sets.

use anyhow::{bail, Result};

use crate::faults::{linspace, FaultKind};
use crate::sweep::Pair;

/// Nominal values of all study faults, as the FMU declares them.
pub fn nominal_faults(pair: &Pair) -> Result<Vec<(FaultKind, f64)>> {
    FaultKind::ALL.iter().map(|&f| Ok((f, pair.ema.start(f.var())?))).collect()
}

/// Single-fault levels: `n` from nominal to the paper's range (the map cap, e.g. 8 x nominal
/// friction, a 0.1 coil short), two more on to the FMU's max when it lies beyond (the findings
/// are judged over the paper's range and reported over the FMU's beside), plus extra small
/// levels inside the range.
pub fn single_levels(pair: &Pair, f: FaultKind, n: usize) -> Result<Vec<f64>> {
    let nom = pair.ema.start(f.var())?;
    let (_, hi) = pair.ema.range(f.var())?;
    if !hi.is_finite() {
        bail!("{} of {} has no max: cannot sweep it over its range", f.var(), pair.ema.path.display());
    }
    let cap = hi.min(f.map_cap());
    let mut v = linspace(nom, cap, n);
    if hi > cap {
        v.extend(linspace(cap, hi, 3).into_iter().skip(1));
    }
    v.extend(f.extra_levels().iter().copied().filter(|&x| x > nom && x < hi));
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    Ok(v)
}

/// Map levels of a fault: nominal .. min(FMU max, cap).
pub fn map_levels(pair: &Pair, f: FaultKind, n: usize) -> Result<Vec<f64>> {
    let nom = pair.ema.start(f.var())?;
    let (_, hi) = pair.ema.range(f.var())?;
    Ok(linspace(nom, hi.min(f.map_cap()), n))
}

/// Fault set: every study fault at its nominal value except the ones given.
pub fn fault_set(nominal: &[(FaultKind, f64)], set: &[(FaultKind, f64)]) -> Vec<(String, f64)> {
    nominal
        .iter()
        .map(|(f, v)| {
            let v = set.iter().find(|(g, _)| g == f).map(|p| p.1).unwrap_or(*v);
            (f.var().to_string(), v)
        })
        .collect()
}
