//! Numbers as the reference's Python code prints them: `round(x, 3)` and `repr`, so that the
//! per-type CSVs compare textually with the published files.

/// Python's `round(x, 3)`: the double nearest to x rounded to 3 decimals.
pub(crate) fn round3(x: f64) -> f64 {
    format!("{x:.3}").parse().expect("formatted float parses")
}

/// Python `repr` of a float: the shortest round-trip digits, `4.0` not `4`, fixed notation
/// for 1e-4 ≤ |x| < 1e16 and otherwise an exponent with a sign and at least two digits
/// (`1e-05`, `1.5e+16`), `nan` and `inf`. Rust's `{:?}` has the same digits and the same fixed
/// range, so only the exponent and NaN need rewriting.
pub(crate) fn py_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_string();
    }
    let s = format!("{x:?}");
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let (sign, digits) = match exp.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', exp),
            };
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round3_is_pythons_round() {
        assert_eq!(round3(0.5240811943933281), 0.524);
        assert_eq!(round3(8.324953038253039), 8.325);
        assert_eq!(round3(-0.0004), -0.0);
        assert_eq!(py_float(4.0), "4.0");
        assert_eq!(py_float(0.1), "0.1");
        // Python 3: repr of each of these.
        for (x, py) in [
            (1e-5, "1e-05"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (-2.5e-7, "-2.5e-07"),
            (1e-4, "0.0001"),
            (1e15, "1000000000000000.0"),
            (1.2345e-100, "1.2345e-100"),
            (-0.0, "-0.0"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "nan"),
        ] {
            assert_eq!(py_float(x), py, "{x:e}");
        }
    }
}
