//! Link mass model (stage2-jump.md §2): piecewise-linear interpolation in the measured
//! length → mass table `models/link_mass_table.csv` (150–350 mm, 1 mm step), exactly as the
//! reference uses SciPy's `interp1d(kind='linear', fill_value='extrapolate')`.

use std::sync::OnceLock;

/// The table: lengths [m] (mm/1000) and masses [kg], sorted by length.
struct Table {
    len_m: Vec<f64>,
    mass_kg: Vec<f64>,
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let text = include_str!("../models/link_mass_table.csv");
        let mut rows: Vec<(f64, f64)> = text
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let (a, b) = l
                    .split_once(',')
                    .expect("two columns in link_mass_table.csv");
                (
                    a.trim()
                        .parse::<f64>()
                        .expect("the compiled-in link table holds a length in mm"),
                    b.trim()
                        .parse::<f64>()
                        .expect("the compiled-in link table holds a mass in kg"),
                )
            })
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Table {
            len_m: rows.iter().map(|r| r.0 / 1000.0).collect(),
            mass_kg: rows.iter().map(|r| r.1).collect(),
        }
    })
}

/// Mass \[kg\] of a link of length `length_m` \[m\]. Linear interpolation between table rows;
/// outside 0.15–0.35 m the end segments are extrapolated (the search bounds keep lengths inside).
pub(crate) fn link_mass(length_m: f64) -> f64 {
    let t = table();
    let n = t.len_m.len();
    // First index with x_i >= L (left-side binary search), clamped to [1, n-1].
    let i = t.len_m.partition_point(|&x| x < length_m).clamp(1, n - 1);
    let (x0, x1) = (t.len_m[i - 1], t.len_m[i]);
    let (y0, y1) = (t.mass_kg[i - 1], t.mass_kg[i]);
    let slope = (y1 - y0) / (x1 - x0);
    slope * (length_m - x0) + y0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_has_201_rows_from_150_to_350_mm() {
        assert_eq!(table().len_m.len(), 201);
        let t = table();
        assert_eq!((t.len_m[0], t.len_m[t.len_m.len() - 1]), (0.15, 0.35));
    }

    #[test]
    fn spec_examples() {
        // stage2-jump.md §2: m(0.297) = 0.481, m(0.302) = 0.4851.
        assert!((link_mass(0.297) - 0.481).abs() < 1e-12);
        assert!((link_mass(0.302) - 0.4851).abs() < 1e-12);
        assert!((link_mass(0.15) - 0.3577).abs() < 1e-12);
        assert!((link_mass(0.35) - 0.5239).abs() < 1e-12);
    }

    #[test]
    fn interpolates_between_rows() {
        // Half-way between 297 mm (0.481) and 298 mm.
        let a = link_mass(0.297);
        let b = link_mass(0.298);
        assert!((link_mass(0.2975) - 0.5 * (a + b)).abs() < 1e-9);
    }

    #[test]
    fn close_to_the_linear_fit() {
        // stage2-jump.md §2: m ≈ 0.827944·L + 0.235012 within 1.5 g.
        for k in 0..=200 {
            let l = 0.15 + 0.001 * k as f64;
            assert!(
                (link_mass(l) - (0.827944 * l + 0.235012)).abs() < 1.6e-3,
                "{l}"
            );
        }
    }

    #[test]
    fn least_squares_fit_of_the_table() {
        // stage2-jump.md §2: over all 201 rows m(L) ≈ 0.827944·L + 0.235012 (6 decimals), max
        // |residual| 1.50 g at the ends and RMS 0.51 g (2 decimals of a gram).
        let t = table();
        let n = t.len_m.len() as f64;
        let mx = t.len_m.iter().sum::<f64>() / n;
        let my = t.mass_kg.iter().sum::<f64>() / n;
        let sxy: f64 = t
            .len_m
            .iter()
            .zip(&t.mass_kg)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum();
        let sxx: f64 = t.len_m.iter().map(|x| (x - mx) * (x - mx)).sum();
        let slope = sxy / sxx;
        let intercept = my - slope * mx;
        assert!((slope - 0.827944).abs() < 5e-7, "slope {slope}");
        assert!((intercept - 0.235012).abs() < 5e-7, "intercept {intercept}");
        let res_g: Vec<f64> = t
            .len_m
            .iter()
            .zip(&t.mass_kg)
            .map(|(x, y)| 1000.0 * (y - (slope * x + intercept)))
            .collect();
        let (imax, max) = res_g
            .iter()
            .map(|r| r.abs())
            .enumerate()
            .fold((0, 0.0), |a, (i, r)| if r > a.1 { (i, r) } else { a });
        let rms = (res_g.iter().map(|r| r * r).sum::<f64>() / n).sqrt();
        assert!((max - 1.50).abs() < 0.005, "max |residual| {max} g");
        assert!(imax == 0 || imax == res_g.len() - 1, "max at row {imax}");
        assert!((rms - 0.51).abs() < 0.005, "RMS {rms} g");
    }
}
