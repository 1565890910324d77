//! Order statistics for the experiments' tables, and rounding that keeps JSON bytes stable.

/// The q-quantile (0 ≤ q ≤ 1) of `values` by linear interpolation between order statistics
/// (NumPy's default); `None` for no values. NaNs are left out.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let t = pos - lo as f64;
    Some(v[lo] + t * (v[hi] - v[lo]))
}

/// The median (`quantile(values, 0.5)`).
pub fn median(values: &[f64]) -> Option<f64> {
    quantile(values, 0.5)
}

/// `v` rounded to `decimals` decimals (and −0 to 0), for stable JSON text.
pub fn round_to(v: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    let r = (v * k).round() / k;
    if r == 0.0 { 0.0 } else { r }
}

/// `count` of `runs` as "43 (86.0 %)".
pub fn count_with_share(count: usize, runs: usize) -> String {
    if runs == 0 {
        return format!("{count}");
    }
    format!("{count} ({:.1} %)", 100.0 * count as f64 / runs as f64)
}

/// The two-sided normal quantile of the 95 % intervals.
const Z_95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval `[low, high]` of a rate of `k` successes in `n` trials, as
/// shares in [0, 1]; `[0, 1]` for no trials. Unlike the normal approximation it stays inside
/// [0, 1] and is not empty at 0 or n successes (20 of 20: [0.839, 1]).
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k.min(n) as f64, n as f64);
    let p = k / n;
    let z2 = Z_95 * Z_95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z_95 / (1.0 + z2 / n) * libm::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// [`wilson`] in percent, rounded to 0.1, for the JSON (`…_ci95_pct: [low, high]`).
pub fn wilson_pct(k: usize, n: usize) -> [f64; 2] {
    let [lo, hi] = wilson(k, n);
    [round_to(100.0 * lo, 1), round_to(100.0 * hi, 1)]
}

/// `count` of `runs` with its share and 95 % Wilson interval: "43 (86.0 %, [73.8, 93.0])".
pub fn count_with_interval(count: usize, runs: usize) -> String {
    if runs == 0 {
        return format!("{count}");
    }
    let [lo, hi] = wilson(count, runs);
    format!(
        "{count} ({:.1} %, [{:.1}, {:.1}])",
        100.0 * count as f64 / runs as f64,
        100.0 * lo,
        100.0 * hi
    )
}

/// A share (0–1) with the 95 % Wilson interval of `k` of `n`: "90.0 % [80.2, 95.3]".
pub fn share_with_interval(k: usize, n: usize) -> String {
    let [lo, hi] = wilson(k, n);
    let share = if n == 0 { 0.0 } else { k as f64 / n as f64 };
    format!(
        "{:.1} % [{:.1}, {:.1}]",
        100.0 * share,
        100.0 * lo,
        100.0 * hi
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [3.0, 1.0, 2.0, 4.0];
        assert_eq!(median(&v), Some(2.5));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        assert!((quantile(&v, 0.95).unwrap() - 3.85).abs() < 1e-12);
        assert_eq!(median(&[]), None);
        assert_eq!(round_to(-0.0000001, 3), 0.0);
        assert_eq!(count_with_share(43, 50), "43 (86.0 %)");
    }

    #[test]
    fn wilson_intervals_match_published_values() {
        // Newcombe (1998), table I: 81 of 263 gives [0.2553, 0.3662]; 15 of 148 [0.0624, 0.1605].
        let [lo, hi] = wilson(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson(15, 148);
        assert!(
            (lo - 0.0624).abs() < 5e-4 && (hi - 0.1605).abs() < 5e-4,
            "{lo} {hi}"
        );
        // All or nothing: never an empty interval, never outside [0, 1].
        let [lo, hi] = wilson(20, 20);
        assert!((lo - 0.8389).abs() < 5e-4 && hi == 1.0, "{lo} {hi}");
        let [lo, hi] = wilson(0, 20);
        assert!(lo == 0.0 && (hi - 0.1611).abs() < 5e-4, "{lo} {hi}");
        assert_eq!(wilson(0, 0), [0.0, 1.0]);
        assert_eq!(wilson_pct(43, 50), [73.8, 93.0]);
        assert_eq!(count_with_interval(43, 50), "43 (86.0 %, [73.8, 93.0])");
    }
}
