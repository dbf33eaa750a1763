//! NASA 7-coefficient polynomials for ideal-gas species thermodynamics.
//!
//! Two temperature ranges, `[t_min, t_mid]` (coefficients `low`) and `[t_mid, t_max]`
//! (coefficients `high`), each with `a1 … a7` (McBride, Gordon & Reno, NASA TM-4513, 1993;
//! Cantera `NasaPoly2`):
//!
//! ```text
//! cp/R   = a1 + a2 T + a3 T² + a4 T³ + a5 T⁴
//! h/(RT) = a1 + a2 T/2 + a3 T²/3 + a4 T³/4 + a5 T⁴/5 + a6/T     (h includes Δh_f at 298.15 K)
//! s°/R   = a1 ln T + a2 T + a3 T²/2 + a4 T³/3 + a5 T⁴/4 + a7     (at P_REF = 1 atm)
//! ```
//!
//! **Outside `[t_min, t_max]`** the polynomial of the nearest range is extrapolated, exactly as
//! Cantera does (it selects `low` for `T <= t_mid` and `high` otherwise, with no clamping).
//! Extrapolation a few hundred kelvin beyond the fitted range is usually smooth; far beyond it,
//! `cp` can become unphysical, so the temperature solvers of [`crate::Medium`] bracket T
//! to 20 K … 6000 K.

/// NASA 7-coefficient polynomial pair of one species (dimensionless coefficients).
#[derive(Clone, Debug, PartialEq)]
pub struct Nasa7 {
    /// Lowest temperature of the fitted range \[K\].
    pub t_min: f64,
    /// Temperature where the two ranges meet \[K\].
    pub t_mid: f64,
    /// Highest temperature of the fitted range \[K\].
    pub t_max: f64,
    /// Coefficients `a1 … a7` for `T <= t_mid` [-, K⁻¹, K⁻², K⁻³, K⁻⁴, K, -].
    pub low: [f64; 7],
    /// Coefficients `a1 … a7` for `T > t_mid`.
    pub high: [f64; 7],
}

impl Nasa7 {
    /// A single-range polynomial valid on `[t_min, t_max]` (both "ranges" use `a`; `t_mid = t_max`).
    pub fn single_range(t_min: f64, t_max: f64, a: [f64; 7]) -> Nasa7 {
        Nasa7 {
            t_min,
            t_mid: t_max,
            t_max,
            low: a,
            high: a,
        }
    }

    /// Coefficients that apply at temperature `t` \[K\]: `low` for `t <= t_mid`, else `high`
    /// (Cantera's choice; also the extrapolation rule outside `[t_min, t_max]`).
    #[inline]
    pub fn coefficients(&self, t: f64) -> &[f64; 7] {
        if t <= self.t_mid {
            &self.low
        } else {
            &self.high
        }
    }

    /// Dimensionless heat capacity `cp/R` at `t` \[K\].
    #[inline]
    pub fn cp_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * a[4])))
    }

    /// `h/R` \[K\] at `t` \[K\], formation-inclusive:
    /// `a1 T + a2 T²/2 + a3 T³/3 + a4 T⁴/4 + a5 T⁵/5 + a6`. Finite at `t = 0`, unlike `h/(RT)`.
    #[inline]
    pub fn h_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[5] + t * (a[0] + t * (a[1] / 2.0 + t * (a[2] / 3.0 + t * (a[3] / 4.0 + t * a[4] / 5.0))))
    }

    /// Dimensionless enthalpy `h/(R T)` at `t` \[K\], formation-inclusive.
    #[inline]
    pub fn h_over_rt(&self, t: f64) -> f64 {
        self.h_over_r(t) / t
    }

    /// Dimensionless standard entropy `s°/R` at `t` \[K\] and `P_REF` = 101 325 Pa.
    #[inline]
    pub fn s_over_r(&self, t: f64) -> f64 {
        let a = self.coefficients(t);
        a[0] * t.ln() + t * (a[1] + t * (a[2] / 2.0 + t * (a[3] / 3.0 + t * a[4] / 4.0))) + a[6]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// N2 from GRI-Mech 3.0.
    fn n2() -> Nasa7 {
        Nasa7 {
            t_min: 300.0,
            t_mid: 1000.0,
            t_max: 5000.0,
            low: [
                3.298677,
                1.4082404e-03,
                -3.963222e-06,
                5.641515e-09,
                -2.444854e-12,
                -1020.8999,
                3.950372,
            ],
            high: [
                2.92664,
                1.4879768e-03,
                -5.68476e-07,
                1.0097038e-10,
                -6.753351e-15,
                -922.7977,
                5.980528,
            ],
        }
    }

    #[test]
    fn n2_cp_at_298_matches_models_md() {
        // models.md §12: cp(298) of N2 = 29.07 J/(mol K); 0.01 J/(mol K) is the rounding of the
        // quoted value.
        let cp = n2().cp_over_r(298.15) * crate::R_U;
        assert!((cp - 29.07).abs() < 0.01, "{cp}");
    }

    #[test]
    fn range_selection_follows_cantera() {
        let p = n2();
        assert_eq!(p.coefficients(1000.0), &p.low);
        assert_eq!(p.coefficients(1000.0 + 1e-9), &p.high);
        // Extrapolation: below t_min the low polynomial, above t_max the high one.
        assert_eq!(p.coefficients(100.0), &p.low);
        assert_eq!(p.coefficients(6000.0), &p.high);
    }

    #[test]
    fn h_over_rt_is_h_over_r_divided_by_t() {
        let p = n2();
        for t in [300.0, 999.0, 1500.0] {
            // Same arithmetic up to one division: round-off only.
            assert!((p.h_over_rt(t) * t - p.h_over_r(t)).abs() < 1e-9);
        }
    }

    #[test]
    fn single_range_uses_the_same_coefficients_everywhere() {
        let a = [2.5, 0.0, 0.0, 0.0, 0.0, -745.375, 4.366];
        let p = Nasa7::single_range(200.0, 6000.0, a);
        assert_eq!(p.t_mid, 6000.0);
        assert_eq!(p.cp_over_r(100.0), 2.5);
        assert_eq!(p.cp_over_r(7000.0), 2.5);
    }
}
