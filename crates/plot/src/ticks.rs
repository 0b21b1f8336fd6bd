//! "Nice" linear ticks: steps of 1, 2 or 5 × 10^k, and their labels.

/// Ticks of one axis: the axis range and the tick values inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    pub lo: f64,
    pub hi: f64,
    /// 1, 2 or 5 × 10^k.
    pub step: f64,
    /// Multiples of `step` in `[lo, hi]`, ascending.
    pub values: Vec<f64>,
}

/// The smallest step of the form {1, 2, 5} × 10^k that is at least `raw` (> 0, finite).
pub fn nice_step(raw: f64) -> f64 {
    let k = raw.log10().floor();
    let base = 10f64.powf(k);
    for m in [1.0, 2.0, 5.0, 10.0] {
        // Tolerance: raw = 0.3 / 3 must give 0.1, not 0.2.
        if m * base >= raw * (1.0 - 1e-9) {
            return m * base;
        }
    }
    10.0 * base
}

/// A data range `[lo, hi]` made usable: non-finite or reversed inputs are ordered, an empty or
/// zero-width range is widened (by 10 % of its magnitude, or ±1 around 0).
pub fn usable_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo),
        (false, true) => (hi, hi),
        (false, false) => (0.0, 1.0),
    };
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if span <= mag * 1e-12 || span == 0.0 {
        let pad = if mag > 0.0 { 0.1 * mag } else { 1.0 };
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    }
}

/// Ticks covering the data range `[lo, hi]`: the axis range is widened to the enclosing
/// multiples of a nice step, with at most `max_intervals` (≥ 1) intervals.
pub fn covering(lo: f64, hi: f64, max_intervals: usize) -> Ticks {
    let (lo, hi) = usable_range(lo, hi);
    let n = max_intervals.max(1) as f64;
    let mut step = nice_step((hi - lo) / n);
    loop {
        let a = (lo / step + 1e-9).floor();
        let b = (hi / step - 1e-9).ceil();
        if b - a <= n {
            let values = multiples(a, b, step);
            return Ticks {
                lo: a * step,
                hi: b * step,
                step,
                values,
            };
        }
        step = nice_step(step * 1.5);
    }
}

/// Ticks inside a fixed range `[lo, hi]` (lo < hi), at most `max_intervals` steps apart in all.
pub fn within(lo: f64, hi: f64, max_intervals: usize) -> Ticks {
    let (lo, hi) = usable_range(lo, hi);
    let n = max_intervals.max(1) as f64;
    let step = nice_step((hi - lo) / n);
    let a = (lo / step - 1e-9).ceil();
    let b = (hi / step + 1e-9).floor();
    Ticks {
        lo,
        hi,
        step,
        values: multiples(a, b, step),
    }
}

fn multiples(a: f64, b: f64, step: f64) -> Vec<f64> {
    let (a, b) = (a as i64, b as i64);
    (a..=b)
        .map(|i| {
            let v = i as f64 * step;
            // Round away the representation noise of i·step (0.1·3 → 0.30000000000000004).
            let digits = (-step.log10().floor()).max(0.0) as i32 + 1;
            let scale = 10f64.powi(digits);
            let r = (v * scale).round() / scale;
            if r == 0.0 { 0.0 } else { r }
        })
        .collect()
}

/// Tick labels and the common power of ten factored out of them: `Some(e)` means the labels
/// show value / 10^e (drawn as "×1e{e}" at the axis end). Values of magnitude ≥ 1e5 or < 1e-2
/// are factored by an engineering exponent (a multiple of 3), e.g. 2e-5 m → "20" ×1e-6.
pub fn labels(ticks: &Ticks) -> (Vec<String>, Option<i32>) {
    let max = ticks.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let exponent = if max >= 1e5 || (max > 0.0 && max < 1e-2) {
        Some(3 * (max.log10() / 3.0).floor() as i32)
    } else {
        None
    };
    let scale = 10f64.powi(exponent.unwrap_or(0));
    let step = ticks.step / scale;
    let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    let text = ticks
        .values
        .iter()
        .map(|v| {
            let s = format!("{:.*}", decimals, v / scale);
            // "-0" and "-0.0" read as zero.
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        })
        .collect();
    (text, exponent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps() {
        assert_eq!(nice_step(0.1), 0.1);
        assert_eq!(nice_step(0.11), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(6.0), 10.0);
        assert_eq!(nice_step(1500.0), 2000.0);
    }

    #[test]
    fn label_text() {
        let t = covering(0.0, 1.0, 5);
        assert_eq!(labels(&t).0, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let t = covering(-2.1e-5, 1.9e-5, 6);
        let (l, e) = labels(&t);
        assert_eq!(e, Some(-6));
        assert_eq!(l, ["-30", "-20", "-10", "0", "10", "20"]);
        let t = covering(0.0, 12_345.0, 6);
        assert_eq!(
            labels(&t),
            (
                vec!["0", "5000", "10000", "15000"]
                    .into_iter()
                    .map(String::from)
                    .collect(),
                None
            )
        );
    }
}
