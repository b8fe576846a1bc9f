//! The common gear-mesh model of stage1-actuators.md §3: standard involute gears with zero
//! profile shift, the reference code's approximate working pressure angle, contact ratios, mesh
//! efficiency and the MIT bending face-width factor. Lengths in mm.

use std::f64::consts::PI;
use std::sync::OnceLock;

use super::data::data;

/// Pressure angle α \[rad\], computed as 20·π/180.
pub(crate) fn alpha() -> f64 {
    data().pressure_angle_deg * PI / 180.0
}

/// Involute function inv(x) = tan x − x.
fn inv(x: f64) -> f64 {
    x.tan() - x
}

/// The reference's series inverse of the involute function (§3.1).
fn inv_inverse(v: f64) -> f64 {
    let c3: f64 = 3.0;
    (3.0 * v).powf(1.0 / 3.0) - 2.0 * v / 5.0
        + (9.0 / 175.0) * c3.powf(2.0 / 3.0) * v.powf(5.0 / 3.0)
        - (2.0 / 175.0) * c3.powf(1.0 / 3.0) * v.powf(7.0 / 3.0)
        - (144.0 / 67375.0) * v.powi(3)
        + (3258.0 / 3128125.0) * c3.powf(2.0 / 3.0) * v.powf(11.0 / 3.0)
        - (49711.0 / 153278125.0) * c3.powf(1.0 / 3.0) * v.powf(13.0 / 3.0)
}

/// Constants of the mesh model, computed once.
#[derive(Debug, Clone, Copy)]
pub struct MeshConsts {
    /// Pressure angle α \[rad\].
    pub alpha: f64,
    /// Working pressure angle α_w \[rad\] (approximate inverse involute of inv(α)).
    pub alpha_w: f64,
    /// tan α_w.
    pub tan_alpha_w: f64,
    /// cos α.
    pub cos_alpha: f64,
    /// Centre-distance coefficient per tooth c = cos α / cos α_w − 1.
    pub c: f64,
}

/// The mesh constants.
pub(crate) fn consts() -> &'static MeshConsts {
    static C: OnceLock<MeshConsts> = OnceLock::new();
    C.get_or_init(|| {
        let a = alpha();
        let v = inv(a);
        let aw = inv_inverse(v);
        MeshConsts {
            alpha: a,
            alpha_w: aw,
            tan_alpha_w: aw.tan(),
            cos_alpha: a.cos(),
            c: a.cos() / aw.cos() - 1.0,
        }
    })
}

/// Centre-distance modification coefficient y = (ΣN/2)·c of a mesh with tooth sum (external) or
/// difference (internal) `sum_teeth`.
pub(crate) fn y_coeff(sum_teeth: i64) -> f64 {
    (sum_teeth as f64 / 2.0) * consts().c
}

/// Smooth minimum qmin(a, b) = (a + b − sqrt((a − b)² + 0.01²))/2 (§3.2).
pub(crate) fn qmin(a: f64, b: f64) -> f64 {
    (a + b - ((a - b).powi(2) + 0.01f64.powi(2)).sqrt()) / 2.0
}

/// Tip diameter of a sun (external gear driving planets): m·N + 2m·(1 + y).
pub(crate) fn tip_sun(m: f64, n: u32, y: f64) -> f64 {
    m * n as f64 + 2.0 * m * (1.0 + y)
}

/// Tip diameter of a planet with the smooth-min addendum: m·N + 2m·(1 + qmin(y, 0)).
pub(crate) fn tip_planet(m: f64, n: u32, y: f64) -> f64 {
    m * n as f64 + 2.0 * m * (1.0 + qmin(y, 0.0))
}

/// Tip diameter with the full addendum: m·N + 2m.
pub(crate) fn tip_full(m: f64, n: u32) -> f64 {
    m * n as f64 + 2.0 * m
}

/// Tip diameter of a ring (internal gear): m·N − 2m.
pub(crate) fn tip_ring(m: f64, n: u32) -> f64 {
    m * n as f64 - 2.0 * m
}

/// tan of the tip pressure angle, α_a = arccos(d_b/d_a) with d_b = m·N·cos α.
fn tan_tip(m: f64, n: u32, d_a: f64) -> f64 {
    let d_b = m * n as f64 * consts().cos_alpha;
    (d_b / d_a).acos().tan()
}

/// Partial contact ratios of one mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Approach contact ratio ε_A.
    pub eps_a: f64,
    /// Recess contact ratio ε_R.
    pub eps_r: f64,
}

impl Contact {
    /// Total contact ratio CR = ε_A + ε_R.
    pub(crate) fn ratio(&self) -> f64 {
        self.eps_a + self.eps_r
    }

    /// Contact-ratio factor E = ε_A² + ε_R² − ε_A − ε_R + 1.
    pub(crate) fn factor(&self) -> f64 {
        self.eps_a.powi(2) + self.eps_r.powi(2) - self.eps_a - self.eps_r + 1.0
    }
}

/// External mesh sun (`n_sun`, tip `da_sun`) – planet (`n_pl`, tip `da_pl`) at module `m`.
pub(crate) fn external(m: f64, n_sun: u32, da_sun: f64, n_pl: u32, da_pl: f64) -> Contact {
    let taw = consts().tan_alpha_w;
    Contact {
        eps_a: n_pl as f64 / (2.0 * PI) * (tan_tip(m, n_pl, da_pl) - taw),
        eps_r: n_sun as f64 / (2.0 * PI) * (tan_tip(m, n_sun, da_sun) - taw),
    }
}

/// Internal mesh planet (`n_pl`, tip `da_pl`) – ring (`n_ring`, tip m·N − 2m) at module `m`.
pub(crate) fn internal(m: f64, n_pl: u32, da_pl: f64, n_ring: u32) -> Contact {
    let taw = consts().tan_alpha_w;
    Contact {
        eps_a: -(n_ring as f64 / (2.0 * PI)) * (tan_tip(m, n_ring, tip_ring(m, n_ring)) - taw),
        eps_r: n_pl as f64 / (2.0 * PI) * (tan_tip(m, n_pl, da_pl) - taw),
    }
}

/// Efficiency of an external mesh: 1 − μπ·(1/N1 + 1/N2)·E.
pub(crate) fn eff_external(n1: u32, n2: u32, c: &Contact) -> f64 {
    1.0 - data().friction * PI * (1.0 / n1 as f64 + 1.0 / n2 as f64) * c.factor()
}

/// Efficiency of an internal mesh: 1 − μπ·(1/Np − 1/Nr)·E.
pub(crate) fn eff_internal(n_pl: u32, n_ring: u32, c: &Contact) -> f64 {
    1.0 - data().friction * PI * (1.0 / n_pl as f64 - 1.0 / n_ring as f64) * c.factor()
}

/// MIT stress-concentration polynomial qk(N), evaluated with integer powers of N.
pub(crate) fn qk(n: u32) -> f64 {
    let n = n as u64;
    7.65734266e-08 * (n * n * n * n) as f64 - 2.19500130e-05 * (n * n * n) as f64
        + 2.33893357e-03 * (n * n) as f64
        - 1.13320908e-01 * n as f64
        + 4.44727778
}

/// MIT bending face width b \[m\] = FOS·|F|·(1/CR)·qk(N)/(σ·m·0.001) for a tooth force `force_n` \[N\],
/// contact ratio `cr` and module `m` \[mm\].
pub(crate) fn mit_width_m(force_n: f64, cr: f64, n: u32, m: f64) -> f64 {
    let d = data();
    d.fos * force_n.abs() * (1.0 / cr) * qk(n) / (d.allowable_stress * m * 0.001)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn working_pressure_angle_matches_spec() {
        let c = consts();
        assert_eq!(c.alpha, 0.3490658503988659);
        assert!(
            (c.alpha_w - 0.34906585039895033).abs() < 1e-16,
            "{}",
            c.alpha_w
        );
        assert!((c.c - 3.06e-14).abs() < 0.01e-14, "{}", c.c);
    }

    #[test]
    fn smooth_min_gives_planet_addendum_0995() {
        let y = y_coeff(60);
        assert!((qmin(y, 0.0) + 0.005).abs() < 1e-12);
        assert!((tip_planet(1.0, 30, y) - 31.99).abs() < 1e-11);
    }

    #[test]
    fn sspg_check_vector_contact_ratios() {
        // §5.6: U8, m 0.5, Ns 30, Np 30, Nr 90.
        let m = 0.5;
        let y = y_coeff(60);
        let sp = external(m, 30, tip_sun(m, 30, y), 30, tip_planet(m, 30, y));
        assert!((sp.eps_a - 0.8231756736274958).abs() < 1e-13, "{sp:?}");
        assert!((sp.eps_r - 0.8267569404516822).abs() < 1e-13, "{sp:?}");
        assert!((sp.ratio() - 1.649932614079178).abs() < 1e-13);
        let pr = internal(m, 30, tip_planet(m, 30, y), 90);
        assert!((pr.ratio() - 1.9174068675117042).abs() < 1e-13, "{pr:?}");
    }

    #[test]
    fn qk_polynomial() {
        // Independent values of §3.6's qk(N) = 7.65734266e-08·N⁴ − 2.19500130e-05·N³
        // + 2.33893357e-03·N² − 1.13320908e-01·N + 4.44727778, worked out in exact decimal
        // arithmetic (each term multiplied out by hand, checked with Python's `decimal` at 40
        // digits), e.g. N = 30: 0.062024475546 − 0.592650351 + 2.105040213 − 3.39962724
        // + 4.44727778 = 2.622064877546.
        for (n, exact) in [
            (18, 3.0453418088947616),
            (28, 2.6732359056042496),
            (30, 2.622064877546),
            (56, 2.3344901821159936),
        ] {
            let q = qk(n);
            assert!(
                ((q - exact) / exact).abs() < 1e-12,
                "qk({n}) = {q}, expected {exact}"
            );
        }
    }
}
