//! Medians and 95th percentiles of per-frame samples, computed in one place
//! for `render`, `view` and `bench`.

/// Median of `v` (the mean of the two middle values for an even count; 0 when empty).
pub fn median(v: &[f64]) -> f64 {
    median_p95(v).0
}

/// Median and 95th percentile (nearest rank) of `v`; (0, 0) when empty.
pub fn median_p95(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    let p95 = s[((n as f64 * 0.95).ceil() as usize).clamp(1, n) - 1];
    (median, p95)
}

/// Median of counts (the lower middle for an even count; 0 when empty).
pub fn median_u32(v: &[u32]) -> u32 {
    let mut s = v.to_vec();
    s.sort_unstable();
    s.get(s.len().saturating_sub(1) / 2).copied().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_percentiles() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median(&[]), 0.0);
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(median_p95(&v), (50.5, 95.0));
        assert_eq!(median_p95(&[7.0]), (7.0, 7.0));
        assert_eq!(median_u32(&[5, 1, 3, 2]), 2);
    }
}
