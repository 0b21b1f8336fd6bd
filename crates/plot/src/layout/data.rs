//! From data to axes: the finite ranges of a figure's charts (checked, naming the chart and
//! axis), the ticks of each axis, and the finite runs of a series as decimated pixel points.

use super::{AxisMap, Rect};
use crate::decimate;
use crate::ticks::{self, Ticks};
use crate::{Chart, Figure, PlotError, Style};

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((f64::min(a, v), f64::max(b, v))),
        })
}

pub(super) fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Data range of the finite points (both coordinates finite) of a chart along one axis.
pub(super) fn data_range(chart: &Chart, along_x: bool) -> Option<(f64, f64)> {
    chart.series.iter().fold(None, |acc, s| {
        let pts = s.x.iter().zip(&s.y).filter_map(|(&x, &y)| {
            (x.is_finite() && y.is_finite()).then_some(if along_x { x } else { y })
        });
        union(acc, finite_range(pts))
    })
}

pub(super) fn has_markers(c: &Chart) -> bool {
    c.series
        .iter()
        .any(|s| matches!(s.style, Style::Markers | Style::LineMarkers))
}

fn check_range(chart: &Chart, axis: &'static str, r: Option<(f64, f64)>) -> Result<(), PlotError> {
    if let Some((lo, hi)) = r
        && !(lo.is_finite() && hi.is_finite() && lo < hi)
    {
        return Err(PlotError::Range {
            chart: chart.title.clone(),
            axis,
            lo,
            hi,
        });
    }
    Ok(())
}

pub(super) fn validate(fig: &Figure) -> Result<(), PlotError> {
    if !(200..=8000).contains(&fig.width) || !(200..=8000).contains(&fig.height) {
        return Err(PlotError::Size {
            width: fig.width,
            height: fig.height,
        });
    }
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if fig.columns == 0 {
        return Err(PlotError::Columns {
            columns: fig.columns,
        });
    }
    for c in &fig.panels {
        check_range(c, "x", c.x.range)?;
        check_range(c, "y", c.y.range)?;
        for s in &c.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    chart: c.title.clone(),
                    series: s.name.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
        }
    }
    Ok(())
}

/// Ticks of one axis: inside a fixed range, else covering the data. With `pad`, data that
/// would touch an end of the axis (a line running along the frame) is first widened by 2 %
/// each side. Charts with markers are not padded: markers are not clipped at the frame.
pub(super) fn axis_ticks(
    fixed: Option<(f64, f64)>,
    data: Option<(f64, f64)>,
    intervals: usize,
    pad: bool,
) -> Ticks {
    match (fixed, data) {
        (Some((lo, hi)), _) => ticks::within(lo, hi, intervals),
        (None, Some((lo, hi))) => {
            let t = ticks::covering(lo, hi, intervals);
            let room = 0.005 * (t.hi - t.lo);
            if pad && hi > lo && (lo - t.lo < room || t.hi - hi < room) {
                let d = 0.02 * (hi - lo);
                ticks::covering(lo - d, hi + d, intervals)
            } else {
                t
            }
        }
        (None, None) => ticks::covering(0.0, 1.0, intervals),
    }
}

/// Ticks of a categorical axis of `n` categories: one at each of 0 … n − 1, half a step of
/// room at both ends.
pub(super) fn category_ticks(n: usize) -> Ticks {
    Ticks {
        lo: -0.5,
        hi: n as f64 - 0.5,
        step: 1.0,
        values: (0..n).map(|k| k as f64).collect(),
    }
}

pub(super) fn inside(r: &Rect, p: &[f64; 2]) -> bool {
    let e = 1e-6;
    p[0] >= r.x - e && p[0] <= r.right() + e && p[1] >= r.y - e && p[1] <= r.bottom() + e
}

/// Index ranges of the maximal runs of points with both coordinates finite.
pub(super) fn finite_runs(x: &[f64], y: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut runs = Vec::new();
    let mut start = None;
    for i in 0..x.len().min(y.len()) {
        let ok = x[i].is_finite() && y[i].is_finite();
        match (ok, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push(s..x.len().min(y.len()));
    }
    runs
}

/// Pixel points of one finite run, decimated when it has more than 4 points per pixel column.
pub(super) fn line_points(
    x: &[f64],
    y: &[f64],
    xm: &AxisMap,
    ym: &AxisMap,
    columns: usize,
) -> Vec<[f64; 2]> {
    if x.len() > 4 * columns {
        if decimate::is_non_decreasing(x) {
            return decimate::min_max_per_column(x, y, xm.lo, xm.hi, columns)
                .into_iter()
                .map(|i| [xm.px(x[i]), ym.px(y[i])])
                .collect();
        }
        let all: Vec<[f64; 2]> = x
            .iter()
            .zip(y)
            .map(|(&a, &b)| [xm.px(a), ym.px(b)])
            .collect();
        return decimate::simplify(&all, 0.25)
            .into_iter()
            .map(|i| all[i])
            .collect();
    }
    x.iter()
        .zip(y)
        .map(|(&a, &b)| [xm.px(a), ym.px(b)])
        .collect()
}
