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
}
