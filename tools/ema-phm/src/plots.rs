//! SVG figures (plotters, SVG backend, no system fonts needed): time responses EMA against
//! monitor, spectra with the harmonics marked, single-fault trends, and fault maps with the
//! measured band and the identified region. One generic `Figure` covers them all.

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::prelude::*;

pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub color: usize,
    /// draw points as well as the line
    pub points: bool,
    /// draw the line (false: scatter only)
    pub line: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub log_y: bool,
    /// vertical marker lines (x, label)
    pub vlines: Vec<(f64, String)>,
    /// horizontal band (low, high, label)
    pub hband: Option<(f64, f64, String)>,
    /// vertical band (low, high, label)
    pub vband: Option<(f64, f64, String)>,
    /// cross markers (x, y, label)
    pub crosses: Vec<(f64, f64, String)>,
    pub x_range: Option<(f64, f64)>,
    pub size: (u32, u32),
}

/// Reduce a long series to at most ~2 * buckets points keeping each bucket's min and max, so
/// that chatter stays visible.
pub fn decimate(x: &[f64], y: &[f64], buckets: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    if n <= 2 * buckets || buckets == 0 {
        return (x[..n].to_vec(), y[..n].to_vec());
    }
    let mut ox = Vec::with_capacity(2 * buckets);
    let mut oy = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let i0 = b * n / buckets;
        let i1 = ((b + 1) * n / buckets).max(i0 + 1);
        let (mut imin, mut imax) = (i0, i0);
        for i in i0..i1 {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        for i in if imin <= imax { [imin, imax] } else { [imax, imin] } {
            ox.push(x[i]);
            oy.push(y[i]);
        }
    }
    (ox, oy)
}

/// Compact tick label: scientific notation for very small or large magnitudes, otherwise
/// up to 6 decimals with trailing zeros trimmed.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    if !(1e-4..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn finite_range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1e-6, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        let lo = lo.max(hi * 1e-7);
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.05 * hi.abs().max(1e-9) };
        (lo - pad, hi + pad)
    }
}

/// Draw a figure's mesh, bands, series, marks and legend on a chart (a macro, not a function:
/// the linear and the logarithmic charts are different types). `?` returns from the caller.
macro_rules! draw_all {
    ($fig:expr, $chart:expr, $extent:expr) => {{
        let fig = $fig;
        let (x0, x1, y0, y1) = $extent;
        let mut chart = $chart;
        chart
            .configure_mesh()
            .x_desc(&fig.x_label)
            .y_desc(&fig.y_label)
            .x_label_formatter(&|v: &f64| tick(*v))
            .y_label_formatter(&|v: &f64| tick(*v))
            .draw()?;
        if let Some((a, b, label)) = &fig.vband {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(*a, y0), (*b, y1)],
                    RGBColor(255, 200, 0).mix(0.25).filled(),
                )))?
                .label(label.as_str())
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], RGBColor(255, 200, 0).mix(0.4).filled())
                });
        }
        if let Some((a, b, label)) = &fig.hband {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, *a), (x1, *b)],
                    RGBColor(120, 120, 120).mix(0.2).filled(),
                )))?
                .label(label.as_str())
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], RGBColor(120, 120, 120).mix(0.3).filled())
                });
        }
        for s in &fig.series {
            let c = PALETTE[s.color % PALETTE.len()];
            let pts = fig.drawable(s);
            if s.line {
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                    .label(s.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            }
            if s.points {
                let a = chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, c.filled())))?;
                if !s.line {
                    a.label(s.label.as_str()).legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
                }
            }
        }
        for (x, label) in &fig.vlines {
            if *x >= x0 && *x <= x1 {
                chart.draw_series(std::iter::once(PathElement::new(vec![(*x, y0), (*x, y1)], BLACK.mix(0.35))))?;
                chart.draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*x, y1),
                    ("sans-serif", 13).into_font(),
                )))?;
            }
        }
        for (x, y, label) in &fig.crosses {
            chart.draw_series(std::iter::once(Cross::new((*x, *y), 8, BLACK.stroke_width(3))))?;
            chart.draw_series(std::iter::once(Text::new(label.clone(), (*x, *y), ("sans-serif", 14).into_font())))?;
        }
        chart
            .configure_series_labels()
            .position(fig.legend_position((x0, x1), (y0, y1)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 13))
            .draw()?;
    }};
}

impl Figure {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Figure {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            size: (900, 520),
            ..Default::default()
        }
    }

    pub fn line(mut self, label: &str, x: &[f64], y: &[f64], color: usize) -> Figure {
        let (x, y) = decimate(x, y, 1500);
        self.series.push(Series { label: label.into(), x, y, color, points: false, line: true });
        self
    }

    pub fn line_points(mut self, label: &str, x: &[f64], y: &[f64], color: usize) -> Figure {
        self.series.push(Series { label: label.into(), x: x.to_vec(), y: y.to_vec(), color, points: true, line: true });
        self
    }

    pub fn scatter(mut self, label: &str, x: &[f64], y: &[f64], color: usize) -> Figure {
        self.series.push(Series {
            label: label.into(),
            x: x.to_vec(),
            y: y.to_vec(),
            color,
            points: true,
            line: false,
        });
        self
    }

    /// The x extent: the given range, or the data's without the padding `finite_range` adds.
    fn x_extent(&self) -> (f64, f64) {
        let (x0, x1) = self.x_range.unwrap_or_else(|| {
            let r = finite_range(self.series.iter().flat_map(|s| s.x.iter().copied()), false);
            let pad = 0.06 * (r.1 - r.0) / 1.12;
            (r.0 + pad, r.1 - pad)
        });
        if x1 > x0 {
            (x0, x1)
        } else {
            (x0 - 0.5, x0 + 0.5)
        }
    }

    /// The y extent of what is drawn within [x0, x1]: data, band and crosses.
    fn y_extent(&self, x0: f64, x1: f64) -> (f64, f64) {
        let in_x = |s: &Series, i: usize| s.x[i] >= x0 && s.x[i] <= x1;
        let mut ys: Vec<f64> =
            self.series.iter().flat_map(|s| (0..s.y.len()).filter(move |&i| in_x(s, i)).map(move |i| s.y[i])).collect();
        if let Some((a, b, _)) = &self.hband {
            ys.push(*a);
            ys.push(*b);
        }
        ys.extend(self.crosses.iter().map(|c| c.1));
        finite_range(ys.into_iter(), self.log_y)
    }

    /// The points of a series that can be drawn (finite, positive on a log axis).
    fn drawable(&self, s: &Series) -> Vec<(f64, f64)> {
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_y || **y > 0.0))
            .map(|(x, y)| (*x, *y))
            .collect()
    }

    /// The legend goes in the right-hand corner the data leave free.
    fn legend_position(&self, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
        let (mut above, mut total) = (0usize, 0usize);
        let ymid = 0.5 * (y0 + y1);
        let ymid = if self.log_y { (y0.ln() * 0.5 + y1.ln() * 0.5).exp() } else { ymid };
        for s in &self.series {
            for (x, y) in s.x.iter().zip(&s.y) {
                if *x >= x0 + 0.6 * (x1 - x0) && *x <= x1 && y.is_finite() {
                    total += 1;
                    if *y > ymid {
                        above += 1;
                    }
                }
            }
        }
        if total > 0 && 2 * above > total {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        }
    }

    pub fn render_svg(&self, path: &Path) -> Result<()> {
        self.render(path).map_err(|e| anyhow!("cannot draw {}: {e}", path.display()))
    }

    fn render(&self, path: &Path) -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, self.size).into_drawing_area();
        root.fill(&WHITE)?;
        let (x0, x1) = self.x_extent();
        let (y0, y1) = self.y_extent(x0, x1);
        let mut cb = ChartBuilder::on(&root);
        cb.caption(&self.title, ("sans-serif", 20)).margin(12).x_label_area_size(45).y_label_area_size(80);
        if self.log_y {
            draw_all!(self, cb.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?, (x0, x1, y0, y1));
        } else {
            draw_all!(self, cb.build_cartesian_2d(x0..x1, y0..y1)?, (x0, x1, y0, y1));
        }
        root.present()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_svg_with_text() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.svg");
        let x: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = x.iter().map(|t| (30.0 * t).sin()).collect();
        let mut f =
            Figure::new("test figure", "time [s]", "y").line("a", &x, &y, 0).line_points("b", &x[..10], &y[..10], 1);
        f.vlines.push((1.0, "f_M".into()));
        f.hband = Some((-0.1, 0.1, "band".into()));
        f.vband = Some((2.0, 3.0, "region".into()));
        f.crosses.push((2.5, 0.0, "X".into()));
        f.render_svg(&p).unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("<svg") && s.contains("test figure") && s.contains("f_M"));
        let mut g =
            Figure::new("log", "f", "A").line("s", &x, &y.iter().map(|v| v.abs() + 1e-3).collect::<Vec<_>>(), 2);
        g.log_y = true;
        g.render_svg(&dir.path().join("g.svg")).unwrap();
        assert_eq!(tick(0.0002), "0.0002");
        assert_eq!(tick(1e-5), "1.0e-5");
        assert_eq!(tick(2040.0), "2040");
        let (dx, _) = decimate(&x, &y, 100);
        assert!(dx.len() <= 200);
    }
}
