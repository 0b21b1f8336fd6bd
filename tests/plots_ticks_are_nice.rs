//! TEST GOAL: axis ticks are "nice" — the step is 1, 2 or 5 × 10^k, every tick a multiple of
//! it — and the axis range they span covers the data range without more than one spare step
//! at either end; over decades from 1e-7 (locus, m) to 1e9 (stress, Pa), both signs, zero-width
//! and reversed ranges. Tolerances: 1e-9 relative (floating-point rounding only).

use gearbox_twin::plot::ticks::{self, Ticks};
use gearbox_twin::plot::{Chart, Figure, Series};

fn mantissa(step: f64) -> f64 {
    step / 10f64.powf(step.log10().floor())
}

fn assert_nice(t: &Ticks, lo: f64, hi: f64, max_intervals: usize) {
    let m = mantissa(t.step);
    assert!(
        [1.0, 2.0, 5.0, 10.0]
            .iter()
            .any(|n| (m - n).abs() < 1e-9 * n),
        "step {} (mantissa {m}) for [{lo}, {hi}]",
        t.step
    );
    for v in &t.values {
        let q = v / t.step;
        assert!(
            (q - q.round()).abs() < 1e-6,
            "tick {v} not a multiple of {}",
            t.step
        );
    }
    assert!(t.values.windows(2).all(|w| w[1] > w[0]));
    let (dlo, dhi) = (lo.min(hi), lo.max(hi));
    let eps = 1e-9 * dlo.abs().max(dhi.abs()).max(t.step);
    assert!(
        t.lo <= dlo + eps && t.hi >= dhi - eps,
        "[{}, {}] misses [{dlo}, {dhi}]",
        t.lo,
        t.hi
    );
    if dhi > dlo {
        assert!(
            t.lo > dlo - t.step - eps && t.hi < dhi + t.step + eps,
            "range too wide"
        );
    }
    // Ends are ticks, and there are 1..=max_intervals intervals.
    let first = t.values.first().copied().unwrap_or(f64::NAN);
    let last = t.values.last().copied().unwrap_or(f64::NAN);
    assert!((first - t.lo).abs() <= eps && (last - t.hi).abs() <= eps);
    let intervals = t.values.len() - 1;
    assert!(
        (1..=max_intervals).contains(&intervals),
        "{intervals} intervals"
    );
    // Labels are distinct (enough decimals).
    let (labels, _) = ticks::labels(t);
    let mut sorted = labels.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), labels.len(), "duplicate labels {labels:?}");
}

#[test]
fn ticks_are_one_two_five_and_cover_the_data() {
    // Deterministic pseudo-random ranges (LCG), plus hand-picked edge cases.
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cases = vec![
        (0.0, 1.0),
        (0.0, 0.3),
        (-2.1e-5, 1.9e-5),
        (14_000.0, 14_000.0),
        (0.0, 0.0),
        (5.0, -3.0),
        (0.2499, 0.2501),
        (1.2e8, 4.7e8),
        (-1e-7, 0.0),
        (0.0, 1620.0),
    ];
    for _ in 0..500 {
        let decade = (next() * 16.0 - 7.0).floor();
        let a = (next() - 0.5) * 10f64.powf(decade) * 10.0;
        let b = a + next() * 10f64.powf(decade) * 10.0;
        cases.push((a, b));
    }
    for (lo, hi) in cases {
        for max_intervals in [2, 4, 6, 10] {
            let t = ticks::covering(lo, hi, max_intervals);
            assert_nice(&t, lo, hi, max_intervals);
        }
    }
}

#[test]
fn fixed_range_ticks_lie_inside_and_are_nice() {
    for (lo, hi) in [(0.0, 10.0), (-2.0, 2.0), (0.013, 0.029), (-3.3e-5, 1.7e-5)] {
        let t = ticks::within(lo, hi, 6);
        assert_eq!((t.lo, t.hi), (lo, hi));
        assert!(t.values.len() >= 2);
        assert!(
            t.values
                .iter()
                .all(|v| *v >= lo - 1e-12 && *v <= hi + 1e-12)
        );
        assert!(
            [1.0, 2.0, 5.0, 10.0]
                .iter()
                .any(|n| (mantissa(t.step) - n).abs() < 1e-9)
        );
    }
}

#[test]
fn chart_axes_cover_the_series() {
    let x: Vec<f64> = (0..1000).map(|i| 0.0137 + i as f64 * 1e-4).collect();
    let y: Vec<f64> = x
        .iter()
        .map(|t| 9_000.0 + 4_321.0 * (t * 300.0).sin())
        .collect();
    let fig = Figure::single(
        Chart::new("cover", "Time [s]", "Bearing force [N]").with(Series::line("p1", &x, &y)),
    );
    let p = &fig.layout().expect("layout")[0];
    let (ymin, ymax) = y
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!(p.x_ticks[0] <= x[0] && *p.x_ticks.last().expect("ticks") >= x[999]);
    assert!(p.y_ticks[0] <= ymin && *p.y_ticks.last().expect("ticks") >= ymax);
    assert_eq!(
        (p.y.lo, p.y.hi),
        (p.y_ticks[0], *p.y_ticks.last().expect("ticks"))
    );
}
