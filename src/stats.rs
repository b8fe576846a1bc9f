//! Small statistics used by several outputs: medians and quantiles of samples.

/// The median of the non-NaN values of `v` (the mean of the two middle values for an even
/// count), or `None` if there are none.
pub(crate) fn median(v: &[f64]) -> Option<f64> {
    let s = sorted(v);
    let n = s.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(s[n / 2]),
        _ => Some(0.5 * (s[n / 2 - 1] + s[n / 2])),
    }
}

/// The non-NaN values of `v`, sorted.
fn sorted(v: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
    s.sort_by(f64::total_cmp);
    s
}

/// The `q`-quantile (0 ≤ q ≤ 1) of the non-NaN values of `v` with linear interpolation between
/// order statistics (NumPy's default, "linear": position q·(n − 1)), or `None` if there are none.
pub(crate) fn quantile(v: &[f64], q: f64) -> Option<f64> {
    let s = sorted(v);
    if s.is_empty() {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let t = pos - lo as f64;
    Some(if lo == hi {
        s[lo]
    } else {
        s[lo] + t * (s[hi] - s[lo])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_quantiles() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[f64::NAN, 1.0]), Some(1.0));
        assert_eq!(median(&[]), None);
        // NumPy: np.percentile([1, 2, 3, 4, 5], 10) = 1.4, 95 → 4.8.
        let v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert!((quantile(&v, 0.10).unwrap() - 1.4).abs() < 1e-12);
        assert!((quantile(&v, 0.95).unwrap() - 4.8).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(5.0));
    }
}
