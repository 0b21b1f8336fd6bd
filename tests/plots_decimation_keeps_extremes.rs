//! TEST GOAL: min/max-per-pixel-column decimation of a 100 000-point signal keeps its global
//! extremes (a one-sample spike up and one down) exactly, and per column the drawn points span
//! exactly the column's minimum and maximum; the SVG of such a trace stays small while its
//! polyline still reaches the spike's pixel (0.006 px: 2-decimal coordinates). A 100 000-point
//! locus (x not monotonic) is simplified to within 0.25 px.

use gearbox_twin::plot::{decimate, paper};

fn signal(n: usize) -> (Vec<f64>, Vec<f64>, usize, usize) {
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let mut y: Vec<f64> = x
        .iter()
        .map(|t| {
            10_000.0
                + 800.0 * (t * 2.0 * std::f64::consts::PI * 27.0).sin()
                + 150.0 * (t * 977.0).sin()
        })
        .collect();
    let (up, down) = (61_234, 12_345);
    y[up] = 14_321.0;
    y[down] = 5_432.0;
    (x, y, up, down)
}

#[test]
fn min_max_per_column_keeps_the_extremes_of_100k_points() {
    let (x, y, up, down) = signal(100_000);
    let columns = 1000;
    let (lo, hi) = (x[0], x[x.len() - 1]);
    let keep = decimate::min_max_per_column(&x, &y, lo, hi, columns);
    assert!(keep.len() <= 4 * columns, "{} points kept", keep.len());
    assert!(keep.windows(2).all(|w| w[0] < w[1]), "not ascending");
    assert!(keep.contains(&up) && keep.contains(&down));
    assert_eq!(keep.first(), Some(&0));
    assert_eq!(keep.last(), Some(&(x.len() - 1)));
    // Per column: the kept points' min and max are the column's min and max.
    let col = |v: f64| (((v - lo) / (hi - lo) * columns as f64).floor() as usize).min(columns - 1);
    let mut all = vec![(f64::MAX, f64::MIN); columns];
    let mut kept = vec![(f64::MAX, f64::MIN); columns];
    for i in 0..x.len() {
        let c = &mut all[col(x[i])];
        *c = (c.0.min(y[i]), c.1.max(y[i]));
    }
    for &i in &keep {
        let c = &mut kept[col(x[i])];
        *c = (c.0.min(y[i]), c.1.max(y[i]));
    }
    assert_eq!(all, kept);
}

#[test]
fn a_100k_point_figure_is_small_and_still_shows_the_spikes() {
    let (x, y, up, down) = signal(100_000);
    let fig = paper::bearing_forces_figure("Planet bearing", &x, &[("p1", &y)]);
    let svg = fig.to_svg().expect("svg");
    assert!(svg.len() < 150_000, "SVG is {} bytes", svg.len());
    let p = &fig.layout().expect("layout")[0];
    let pts: Vec<[f64; 2]> = svg
        .lines()
        .find(|l| l.contains("data-name=\"p1\"") && l.starts_with("<polyline"))
        .and_then(|l| l.split("points=\"").nth(1))
        .and_then(|l| l.split('"').next())
        .expect("p1 polyline")
        .split_whitespace()
        .map(|s| {
            let (a, b) = s.split_once(',').expect("pair");
            [a.parse().expect("x"), b.parse().expect("y")]
        })
        .collect();
    assert!(pts.len() < 5_000, "{} points drawn", pts.len());
    let top = pts.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
    let bottom = pts.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
    assert!(
        (top - p.y.px(y[up])).abs() < 0.006,
        "peak {top} vs {}",
        p.y.px(y[up])
    );
    assert!((bottom - p.y.px(y[down])).abs() < 0.006);
    let png = fig.to_png(None).expect("png");
    assert!(png.len() < 200_000, "PNG is {} bytes", png.len());
}

#[test]
fn a_100k_point_locus_is_simplified_within_a_quarter_pixel() {
    let n = 100_000;
    let th: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let x: Vec<f64> = th
        .iter()
        .map(|t| 2e-5 * t.cos() + 1e-6 * (t * 27.0).cos())
        .collect();
    let y: Vec<f64> = th
        .iter()
        .map(|t| 2e-5 * t.sin() + 1e-6 * (t * 27.0).sin())
        .collect();
    let fig = paper::locus_figure("Locus", "p1", &x, &y);
    let svg = fig.to_svg().expect("svg");
    assert!(svg.len() < 200_000, "SVG is {} bytes", svg.len());
    // The same simplification on the pixel points: every dropped point lies within 0.25 px of
    // the segment between the kept points around it.
    // The locus is given in m and drawn in µm.
    let p = &fig.layout().expect("layout")[0];
    let px: Vec<[f64; 2]> = x
        .iter()
        .zip(&y)
        .map(|(a, b)| [p.x.px(*a * 1e6), p.y.px(*b * 1e6)])
        .collect();
    let keep = decimate::simplify(&px, 0.25);
    assert!(keep.len() < n / 10, "{} of {n} points kept", keep.len());
    for w in keep.windows(2) {
        let (a, b) = (px[w[0]], px[w[1]]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        for q in &px[w[0] + 1..w[1]] {
            let t = if len2 > 0.0 {
                (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = ((q[0] - a[0] - t * dx).powi(2) + (q[1] - a[1] - t * dy).powi(2)).sqrt();
            assert!(d <= 0.25 + 1e-9, "dropped point {d} px off the drawn line");
        }
    }
}
