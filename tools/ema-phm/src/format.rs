//! Number formatting shared by the findings and the report: one style for every table.

use crate::precursors::TrendRow;

/// A value with 4 decimals, or 3 significant digits in exponent form when very small or
/// large; "n/a" when not finite.
pub fn f3(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

pub fn seq(t: &TrendRow) -> String {
    t.values.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", ")
}

pub fn seq_levels(t: &TrendRow) -> String {
    t.levels.iter().map(|v| f3(*v)).collect::<Vec<_>>().join(", ")
}
