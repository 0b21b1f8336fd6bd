//! Statistics of sampled signals shared by the stages that compare them: the study's phase
//! findings and the comparison of predicted with measured loads use one correlation, so a
//! constant signal means the same to both (undefined, not "uncorrelated").

/// Pearson correlation of finite pairs (two-pass); `None` with fewer than 3 pairs or when
/// either side is constant to round-off (its spread below 1e-12 of its magnitude).
pub fn pearson(pairs: impl Iterator<Item = (f64, f64)> + Clone) -> Option<f64> {
    let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
    for (x, y) in pairs.clone() {
        n += 1;
        sx += x;
        sy += y;
    }
    if n < 3 {
        return None;
    }
    let (mx, my) = (sx / n as f64, sy / n as f64);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (x, y) in pairs {
        let (dx, dy) = (x - mx, y - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let flat = |s: f64, m: f64| s <= n as f64 * (1e-12 * m.abs()).powi(2);
    if flat(sxx, mx) || flat(syy, my) {
        return None;
    }
    Some((sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// Pearson correlation of two equally long series (the shorter one's length); `None` as for
/// [`pearson`].
pub fn correlation(a: &[f64], b: &[f64]) -> Option<f64> {
    pearson(a.iter().copied().zip(b.iter().copied()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_is_one_for_a_linear_relation_and_undefined_for_a_constant() {
        let x = [1.0, 2.0, 4.0, 8.0];
        let r = pearson(x.iter().map(|&v| (v, 3.0 * v - 7.0))).unwrap();
        assert!((r - 1.0).abs() < 1e-15, "{r}");
        let r = pearson(x.iter().map(|&v| (v, -v))).unwrap();
        assert!((r + 1.0).abs() < 1e-15, "{r}");
        assert_eq!(pearson(x.iter().map(|&v| (v, 3000.0))), None);
        assert_eq!(
            pearson([(1.0, 2.0), (2.0, 3.0)].into_iter()),
            None,
            "< 3 pairs"
        );
    }

    /// The slice form is the pair form: a sampled sine against its shifted copy gives the
    /// closed form cos(shift).
    #[test]
    fn correlation_of_a_sine_and_its_shift_is_the_cosine_of_the_shift() {
        let n = 1000;
        let shift = 0.7;
        let a: Vec<f64> = (0..n)
            .map(|i| (std::f64::consts::TAU * i as f64 / n as f64).sin())
            .collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (std::f64::consts::TAU * i as f64 / n as f64 + shift).sin())
            .collect();
        let r = correlation(&a, &b).unwrap();
        // Whole periods: the sampled sums are exact to round-off.
        assert!((r - shift.cos()).abs() < 1e-12, "{r}");
        assert_eq!(correlation(&a, &vec![2.0; n]), None);
    }
}
