//! Species thermodynamics for the kinetics: NASA-7 polynomials (from `freepiston-gas`) laid out
//! flat for fast evaluation, and the equilibrium constants of reactions.
//!
//! ```text
//! cp/R = a1 + a2 T + a3 T² + a4 T³ + a5 T⁴
//! h/RT = a1 + a2 T/2 + a3 T²/3 + a4 T³/4 + a5 T⁴/5 + a6/T
//! s/R  = a1 ln T + a2 T + a3 T²/2 + a4 T³/3 + a5 T⁴/4 + a7          (at P_ref = 1 atm)
//! g/RT = h/RT − s/R
//! K_c  = exp(−Σ_k ν_k g_k/RT) · (P_ref/(R_u T))^(Σ_k ν_k)           [(mol/m³)^Δν]
//! ```
//!
//! The polynomial of the nearest range is used outside the fitted range, as in Cantera.

use freepiston_gas::SpeciesSet;

/// NASA-7 coefficients of every species of a phase, in phase order.
#[derive(Clone, Debug)]
pub struct ThermoTable {
    /// `[low a1..a7, high a1..a7]` per species.
    coeffs: Vec<[f64; 14]>,
    /// Mid temperature per species [K].
    t_mid: Vec<f64>,
}

/// Per-species dimensionless properties at one temperature.
#[derive(Clone, Debug, Default)]
pub struct ThermoAt {
    /// Temperature \[K\].
    pub t: f64,
    /// `cp/R` [-].
    pub cp_r: Vec<f64>,
    /// `h/RT` [-].
    pub h_rt: Vec<f64>,
    /// `g°/RT` [-] at `P_ref`.
    pub g_rt: Vec<f64>,
}

impl ThermoTable {
    /// Collect the polynomials of a species set.
    pub fn new(set: &SpeciesSet) -> ThermoTable {
        let mut coeffs = Vec::with_capacity(set.len());
        let mut t_mid = Vec::with_capacity(set.len());
        for sp in set.species() {
            let mut c = [0.0; 14];
            c[..7].copy_from_slice(&sp.thermo.low);
            c[7..].copy_from_slice(&sp.thermo.high);
            coeffs.push(c);
            t_mid.push(sp.thermo.t_mid);
        }
        ThermoTable { coeffs, t_mid }
    }

    /// Number of species.
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    /// `true` if there are no species.
    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }

    fn a(&self, k: usize, t: f64) -> &[f64] {
        if t <= self.t_mid[k] {
            &self.coeffs[k][..7]
        } else {
            &self.coeffs[k][7..]
        }
    }

    /// Fill `out` with `cp/R`, `h/RT` and `g/RT` of every species at `t` \[K\].
    pub fn eval(&self, t: f64, out: &mut ThermoAt) {
        let n = self.len();
        out.t = t;
        out.cp_r.resize(n, 0.0);
        out.h_rt.resize(n, 0.0);
        out.g_rt.resize(n, 0.0);
        let lnt = t.ln();
        let t2 = t * t;
        let t3 = t2 * t;
        let t4 = t3 * t;
        let rt = 1.0 / t;
        for k in 0..n {
            let a = self.a(k, t);
            out.cp_r[k] = a[0] + a[1] * t + a[2] * t2 + a[3] * t3 + a[4] * t4;
            let h = a[0]
                + a[1] * t * 0.5
                + a[2] * t2 * (1.0 / 3.0)
                + a[3] * t3 * 0.25
                + a[4] * t4 * 0.2
                + a[5] * rt;
            let s = a[0] * lnt
                + a[1] * t
                + a[2] * t2 * 0.5
                + a[3] * t3 * (1.0 / 3.0)
                + a[4] * t4 * 0.25
                + a[6];
            out.h_rt[k] = h;
            out.g_rt[k] = h - s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_gas_crate_polynomials() {
        let set = SpeciesSet::builtin();
        let table = ThermoTable::new(&set);
        let mut at = ThermoAt::default();
        for t in [300.0, 1000.0, 1800.0] {
            table.eval(t, &mut at);
            for (k, sp) in set.species().iter().enumerate() {
                // same polynomial, different evaluation order: round-off only
                assert!((at.cp_r[k] - sp.thermo.cp_over_r(t)).abs() < 1e-12);
                assert!(
                    (at.h_rt[k] - sp.thermo.h_over_rt(t)).abs() < 1e-9 * (1.0 + at.h_rt[k].abs())
                );
                let g = sp.thermo.h_over_rt(t) - sp.thermo.s_over_r(t);
                assert!((at.g_rt[k] - g).abs() < 1e-9 * (1.0 + g.abs()));
            }
        }
    }
}
