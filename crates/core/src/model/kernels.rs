//! The model's two innermost loops, the superposition of fillet stresses and their extremes
//! (about a third of a real-time step), compiled twice: for the baseline target and, chosen
//! at run time, with AVX2 (four doubles per instruction instead of two). The sums do the same
//! element-wise operations in the same order (no fused multiply-add), and a max or min is exact
//! in any order, so both versions give the same results bit for bit.

/// out[i] += a·lo[i] + b·hi[i] (`lo` and `hi` at least as long as `out`).
pub(super) fn add_blend(out: &mut [f64], lo: &[f64], hi: &[f64], a: f64, b: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { add_blend_avx2(out, lo, hi, a, b) };
    }
    add_blend_portable(out, lo, hi, a, b)
}

#[inline(always)]
fn add_blend_portable(out: &mut [f64], lo: &[f64], hi: &[f64], a: f64, b: f64) {
    let n = out.len();
    let (lo, hi) = (&lo[..n], &hi[..n]);
    for i in 0..n {
        out[i] += a * lo[i] + b * hi[i];
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn add_blend_avx2(out: &mut [f64], lo: &[f64], hi: &[f64], a: f64, b: f64) {
    add_blend_portable(out, lo, hi, a, b)
}

/// Largest and smallest value of `row` (not empty; finite values: the step quarantines
/// non-finite states).
pub(super) fn max_min(row: &[f64]) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { max_min_avx2(row) };
    }
    max_min_portable(row)
}

#[inline(always)]
fn max_min_portable(row: &[f64]) -> (f64, f64) {
    row.iter().fold((f64::MIN, f64::MAX), |(a, b), &v| {
        (if v > a { v } else { a }, if v < b { v } else { b })
    })
}

/// Packed max / min over four lanes (exact for finite values, as the comparisons are).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn max_min_avx2(row: &[f64]) -> (f64, f64) {
    use std::arch::x86_64::{
        _mm256_loadu_pd, _mm256_max_pd, _mm256_min_pd, _mm256_set1_pd, _mm256_storeu_pd,
    };
    let mut chunks = row.chunks_exact(4);
    let (mut hi, mut lo) = (_mm256_set1_pd(f64::MIN), _mm256_set1_pd(f64::MAX));
    for c in &mut chunks {
        // SAFETY: `c` holds four f64 (an unaligned load reads exactly those).
        let v = unsafe { _mm256_loadu_pd(c.as_ptr()) };
        hi = _mm256_max_pd(hi, v);
        lo = _mm256_min_pd(lo, v);
    }
    let (mut h, mut l) = ([0.0; 4], [0.0; 4]);
    // SAFETY: each array holds four f64.
    unsafe {
        _mm256_storeu_pd(h.as_mut_ptr(), hi);
        _mm256_storeu_pd(l.as_mut_ptr(), lo);
    }
    // The four lanes and the last values that fill no lane.
    let rest = chunks.remainder();
    let max = h
        .iter()
        .chain(rest)
        .fold(f64::MIN, |a, &v| if v > a { v } else { a });
    let min = l
        .iter()
        .chain(rest)
        .fold(f64::MAX, |a, &v| if v < a { v } else { a });
    (max, min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the plain sequential loops these replace, on rows of every length the
    /// model uses and odd ones (remainders of the four lanes), both code paths.
    #[test]
    fn kernels_match_plain_loops_bit_for_bit() {
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in [1, 2, 3, 4, 5, 7, 21, 42, 210] {
            let (lo, hi): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (next(), next())).unzip();
            let base: Vec<f64> = (0..n).map(|_| next() * 1e8).collect();
            let (a, b) = (next() * 3e4, next() * 3e4);
            let expected: Vec<f64> = (0..n).map(|i| base[i] + (a * lo[i] + b * hi[i])).collect();
            let (mut fast, mut plain) = (base.clone(), base.clone());
            add_blend(&mut fast, &lo, &hi, a, b);
            add_blend_portable(&mut plain, &lo, &hi, a, b);
            assert_eq!(fast, expected, "n = {n}");
            assert_eq!(plain, expected, "n = {n}");
            let max = base.iter().copied().fold(f64::MIN, f64::max);
            let min = base.iter().copied().fold(f64::MAX, f64::min);
            assert_eq!(max_min(&base), (max, min), "n = {n}");
            assert_eq!(max_min_portable(&base), (max, min), "n = {n}");
        }
    }
}
