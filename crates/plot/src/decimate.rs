//! Fewer points for drawing, with nothing visible lost.

/// Indices of the points to draw of a curve with non-decreasing `x` (non-finite values
/// allowed anywhere: skip them before or after, they are never selected) spread over `columns`
/// pixel columns that span `[x_lo, x_hi]`: for each column the first, the lowest, the highest
/// and the last point in it (M4 decimation), ascending and without repeats. The polyline
/// through them covers exactly the pixels of the full polyline's vertical extent per column,
/// so peaks and troughs (and the global extremes) are kept exactly. Points left or right of the
/// span fall in the first or last column.
pub fn min_max_per_column(
    x: &[f64],
    y: &[f64],
    x_lo: f64,
    x_hi: f64,
    columns: usize,
) -> Vec<usize> {
    let n = x.len().min(y.len());
    let columns = columns.max(1);
    let span = x_hi - x_lo;
    let column = |v: f64| -> usize {
        if span.is_nan() || span <= 0.0 {
            return 0;
        }
        let c = ((v - x_lo) / span * columns as f64).floor();
        if c < 0.0 {
            0
        } else {
            (c as usize).min(columns - 1)
        }
    };
    let mut out = Vec::with_capacity(4 * columns + 4);
    // Current column: (column, first, min, max, last).
    let mut cur: Option<(usize, usize, usize, usize, usize)> = None;
    let flush = |out: &mut Vec<usize>, c: (usize, usize, usize, usize, usize)| {
        let mut four = [c.1, c.2, c.3, c.4];
        four.sort_unstable();
        for i in four {
            if out.last() != Some(&i) {
                out.push(i);
            }
        }
    };
    for i in 0..n {
        if !(x[i].is_finite() && y[i].is_finite()) {
            continue;
        }
        let c = column(x[i]);
        match cur {
            Some((cc, first, lo, hi, _)) if cc == c => {
                let lo = if y[i] < y[lo] { i } else { lo };
                let hi = if y[i] > y[hi] { i } else { hi };
                cur = Some((cc, first, lo, hi, i));
            }
            _ => {
                if let Some(prev) = cur {
                    flush(&mut out, prev);
                }
                cur = Some((c, i, i, i, i));
            }
        }
    }
    if let Some(prev) = cur {
        flush(&mut out, prev);
    }
    out
}

/// Indices of the points of a pixel-space curve (any shape, e.g. a locus) to draw: the first,
/// then each point at least `tolerance` px from the last one kept, and the last. What is
/// dropped lies within `tolerance` of the drawn polyline's vertices.
pub fn by_distance(points: &[[f64; 2]], tolerance: f64) -> Vec<usize> {
    let mut out = Vec::new();
    let t2 = tolerance * tolerance;
    for (i, p) in points.iter().enumerate() {
        match out.last() {
            None => out.push(i),
            Some(&k) => {
                let q: [f64; 2] = points[k];
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                if d2 >= t2 {
                    out.push(i);
                }
            }
        }
    }
    if let (Some(&k), Some(last)) = (out.last(), points.len().checked_sub(1))
        && k != last
    {
        out.push(last);
    }
    out
}

/// Indices of the vertices of a pixel-space polyline (any shape, e.g. a locus) that
/// Douglas–Peucker simplification keeps: no dropped point lies farther than `tolerance` px
/// from the simplified polyline. Smooth stretches need few points however long the trace.
pub fn simplify(points: &[[f64; 2]], tolerance: f64) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (p, q) = (points[a], points[b]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let len2 = dx * dx + dy * dy;
        let mut worst = (0.0f64, a);
        for (i, r) in points.iter().enumerate().take(b).skip(a + 1) {
            let (ex, ey) = (r[0] - p[0], r[1] - p[1]);
            // Distance to the segment (to p when the segment is a point).
            let t = if len2 > 0.0 {
                ((ex * dx + ey * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d2 = (ex - t * dx).powi(2) + (ey - t * dy).powi(2);
            if d2 > worst.0 {
                worst = (d2, i);
            }
        }
        if worst.0 > tolerance * tolerance {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Whether `x` is non-decreasing over its finite values.
pub fn is_non_decreasing(x: &[f64]) -> bool {
    let mut prev = f64::NEG_INFINITY;
    for &v in x.iter().filter(|v| v.is_finite()) {
        if v < prev {
            return false;
        }
        prev = v;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m4_keeps_order_and_ends() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (v * 0.7).sin()).collect();
        let k = min_max_per_column(&x, &y, 0.0, 100.0, 10);
        assert!(k.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(k.first(), Some(&0));
        assert_eq!(k.last(), Some(&99));
        assert!(k.len() <= 40);
    }

    #[test]
    fn distance_keeps_last() {
        let p: Vec<[f64; 2]> = (0..10).map(|i| [i as f64 * 0.1, 0.0]).collect();
        assert_eq!(by_distance(&p, 0.5), vec![0, 5, 9]);
    }

    #[test]
    fn simplify_keeps_corners_only() {
        let p = [[0.0, 0.0], [1.0, 0.01], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]];
        assert_eq!(simplify(&p, 0.1), vec![0, 2, 4]);
    }
}
