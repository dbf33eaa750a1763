//! Thermally perfect ideal-gas mixture: NASA-7 polynomials per species, mass-weighted.
//!
//! ```text
//! R  = Σ Y_k R_k,      R_k = R_U / M_k
//! cp = Σ Y_k cp_k(T),  h = Σ Y_k h_k(T),   cv = cp − R,   u = h − R T
//! s  = Σ Y_k [s°_k(T) − R_k ln(X_k p / P_REF)]
//! ```
//! (models.md §8 "Mixture rules"; Cantera `IdealGasPhase`.)
//!
//! **Performance.** [`Medium::props`] is called millions of times per simulation. The
//! constructor therefore stores, per species and per temperature range, the polynomial
//! coefficients already multiplied by `R_k`, next to `R_k` itself, in one 8-number row. `props`
//! then picks each species' row with a branch-free index, accumulates `Σ Y_k row_k` into 8 sums
//! (independent multiply–adds that the compiler vectorises), derives the enthalpy coefficients
//! from the heat-capacity ones (`h` has `a_j/j` where `cp` has `a_j`, so the division happens
//! once per mixture instead of once per species) and evaluates the two mixture polynomials once
//! with Horner's rule. No allocation, one pass over the species.

use crate::medium::Medium;
use crate::{Props, SpeciesSet, P_REF};

/// Relative residual at which the temperature solve stops: `|u(T) − u| <= U_RESIDUAL_RTOL · cv ·
/// T`, so the temperature is within 1e-12 `T` of the solution (round-off in `u` is ~1e-16 of
/// `|u|`, well below this for any state of the network).
const U_RESIDUAL_RTOL: f64 = 1e-12;

/// Columns of a precomputed species row: `[R_k, R_k a1 … R_k a5, R_k a6, 0]` (the last is
/// padding so that the species sum vectorises in pairs).
const NROW: usize = 8;
/// Columns of an expanded mixture row: `[R, cp0..cp4, h1..h5, h0]`.
const NCOL: usize = 12;

/// Per-species precomputed constants.
#[derive(Clone, Debug)]
struct Row {
    /// Range boundary \[K\]; row `rows[0]` applies for `T <= t_mid`, `rows[1]` above.
    t_mid: f64,
    /// `[R_k, R_k a1, R_k a2, R_k a3, R_k a4, R_k a5, R_k a6, 0]` for both ranges.
    rows: [[f64; NROW]; 2],
}

impl Row {
    fn new(r_k: f64, t_mid: f64, low: &[f64; 7], high: &[f64; 7]) -> Row {
        let row = |a: &[f64; 7]| {
            [
                r_k,
                r_k * a[0],
                r_k * a[1],
                r_k * a[2],
                r_k * a[3],
                r_k * a[4],
                r_k * a[5],
                0.0,
            ]
        };
        Row {
            t_mid,
            rows: [row(low), row(high)],
        }
    }

    /// Row for temperature `t`: index 0 for `t <= t_mid` (Cantera's rule), 1 otherwise.
    #[inline(always)]
    fn at(&self, t: f64) -> &[f64; NROW] {
        &self.rows[usize::from(t > self.t_mid)]
    }
}

/// Expand a (species-summed) row `[R, c1 … c5, c6, 0]` into the Horner coefficients of
/// `cp = c1 + c2 T + … + c5 T⁴` and `h = c6 + c1 T + c2 T²/2 + … + c5 T⁵/5`.
#[inline(always)]
fn expand(a: &[f64; NROW]) -> [f64; NCOL] {
    [
        a[0],
        a[1],
        a[2],
        a[3],
        a[4],
        a[5],
        a[1],
        a[2] * 0.5,
        a[3] * (1.0 / 3.0),
        a[4] * 0.25,
        a[5] * 0.2,
        a[6],
    ]
}

/// Evaluate `(R, cp, h)` from expanded mixture coefficients at `t`.
///
/// Estrin's scheme (`p(t) = (c0 + c1 t) + t² ((c2 + c3 t) + t² (c4 + c5 t))`) instead of
/// Horner's: the same polynomial to round-off with half the dependent multiply–add chain, which
/// is what bounds the Newton iteration of the temperature solve.
#[inline(always)]
fn eval(acc: &[f64; NCOL], t: f64) -> (f64, f64, f64) {
    let t2 = t * t;
    let cp = (acc[1] + t * acc[2]) + t2 * ((acc[3] + t * acc[4]) + t2 * acc[5]);
    let h = (acc[11] + t * acc[6]) + t2 * ((acc[7] + t * acc[8]) + t2 * (acc[9] + t * acc[10]));
    (acc[0], cp, h)
}

/// Ideal-gas mixture with temperature-dependent NASA-7 properties for every species.
#[derive(Clone, Debug)]
pub struct IdealGasMixture {
    set: SpeciesSet,
    rows: Vec<Row>,
    /// The species' distinct range boundaries `t_mid`, ascending \[K\]: the temperatures at
    /// which some species changes its NASA range (see [`IdealGasMixture::mixed`]).
    breaks: Vec<f64>,
}

impl IdealGasMixture {
    /// Mixture coefficient row at temperature `t`, and the interval `(lo, hi]` of temperatures
    /// over which it holds (no species changes its NASA range inside it): `lo` the largest
    /// boundary `t_mid < t`, `hi` the smallest `t_mid >= t` (±∞ where there is none), read from
    /// the few distinct boundaries of [`IdealGasMixture::breaks`] instead of a comparison and a
    /// max or min per species.
    #[inline]
    fn mixed(&self, y: &[f64], t: f64) -> ([f64; NCOL], f64, f64) {
        let mut acc = [0.0; NROW];
        for (row, &yk) in self.rows.iter().zip(y) {
            let c = row.at(t);
            for j in 0..NROW {
                acc[j] += yk * c[j];
            }
        }
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for &b in &self.breaks {
            if t > b {
                lo = b;
            } else {
                hi = b;
                break;
            }
        }
        (expand(&acc), lo, hi)
    }
}

impl IdealGasMixture {
    /// Mixture over the species of `set` (precomputes per-species constants).
    pub fn new(set: SpeciesSet) -> IdealGasMixture {
        let rows = set
            .species()
            .iter()
            .map(|s| {
                Row::new(
                    s.gas_constant(),
                    s.thermo.t_mid,
                    &s.thermo.low,
                    &s.thermo.high,
                )
            })
            .collect::<Vec<_>>();
        let mut breaks: Vec<f64> = rows.iter().map(|r| r.t_mid).collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        IdealGasMixture { set, rows, breaks }
    }

    /// Mixture over [`SpeciesSet::builtin`].
    pub fn builtin() -> IdealGasMixture {
        IdealGasMixture::new(SpeciesSet::builtin())
    }
}

impl Medium for IdealGasMixture {
    fn species_set(&self) -> &SpeciesSet {
        &self.set
    }

    fn gas_constant(&self, y: &[f64]) -> f64 {
        self.rows
            .iter()
            .zip(y)
            .map(|(r, yk)| yk * r.rows[0][0])
            .sum()
    }

    #[inline]
    fn props(&self, y: &[f64], t: f64) -> Props {
        let mut acc = [0.0; NROW];
        for (row, &yk) in self.rows.iter().zip(y) {
            let c = row.at(t);
            for j in 0..NROW {
                acc[j] += yk * c[j];
            }
        }
        let (r, cp, h) = eval(&expand(&acc), t);
        Props {
            r,
            cp,
            cv: cp - r,
            h,
            u: h - r * t,
        }
    }

    /// Newton on the mixture's own polynomial: the species sums are formed once per NASA
    /// temperature interval instead of once per iteration, so an iteration costs one Horner
    /// evaluation. The iteration stops at the first temperature whose residual is below
    /// `U_RESIDUAL_RTOL · cv · T`, i.e. whose error is below 1e-12 `T`, and returns the
    /// properties evaluated there (so `T` and the properties are always consistent); from a
    /// guess within a few kelvin that is the second evaluation. Falls back to the safeguarded
    /// solver of [`Medium::temperature_from_u`] if Newton does not settle in a few steps.
    fn temperature_and_props_from_u(
        &self,
        y: &[f64],
        u: f64,
        t_guess: f64,
    ) -> Result<(f64, Props), crate::GasError> {
        let props_of = |acc: &[f64; NCOL], t: f64| {
            let (r, cp, h) = eval(acc, t);
            Props {
                r,
                cp,
                cv: cp - r,
                h,
                u: h - r * t,
            }
        };
        if u.is_finite() && t_guess.is_finite() {
            let mut t = t_guess.clamp(crate::T_SOLVE_MIN, crate::T_SOLVE_MAX);
            let (mut acc, mut lo, mut hi) = self.mixed(y, t);
            for _ in 0..12 {
                let p = props_of(&acc, t);
                if p.cv.is_nan() || p.cv <= 0.0 {
                    break;
                }
                let residual = p.u - u;
                if residual.abs() <= U_RESIDUAL_RTOL * p.cv * t {
                    return Ok((t, p));
                }
                let t_new = t - residual / p.cv;
                if t_new.is_nan() || t_new <= crate::T_SOLVE_MIN || t_new >= crate::T_SOLVE_MAX {
                    break;
                }
                if t_new <= lo || t_new > hi {
                    (acc, lo, hi) = self.mixed(y, t_new);
                }
                t = t_new;
            }
        }
        let t = self.temperature_from_u(y, u, t_guess)?;
        Ok((t, self.props(y, t)))
    }

    fn s(&self, y: &[f64], t: f64, p: f64) -> f64 {
        // Σ Y_k/M_k, for the mole fractions X_k = (Y_k/M_k) / Σ.
        let species = self.set.species();
        let moles: f64 = species.iter().zip(y).map(|(s, yk)| yk / s.molar_mass).sum();
        let ln_p = (p / P_REF).ln();
        species
            .iter()
            .zip(y)
            .filter(|(_, &yk)| yk > 0.0)
            .map(|(s, &yk)| {
                let ln_x = (yk / s.molar_mass / moles).ln();
                yk * (s.s0_mass(t) - s.gas_constant() * (ln_x + ln_p))
            })
            .sum()
    }

    fn species_h(&self, k: usize, t: f64) -> f64 {
        self.rows
            .get(k)
            .map_or(f64::NAN, |row| eval(&expand(row.at(t)), t).2)
    }

    fn species_u(&self, k: usize, t: f64) -> f64 {
        self.rows
            .get(k)
            .map_or(f64::NAN, |row| self.species_h(k, t) - row.rows[0][0] * t)
    }

    /// The arithmetic of [`Medium::species_u`] in one loop over the rows.
    fn species_u_all(&self, t: f64, out: &mut [f64]) {
        let n = self.rows.len().min(out.len());
        let (known, past) = out.split_at_mut(n);
        for (u, row) in known.iter_mut().zip(&self.rows) {
            *u = eval(&expand(row.at(t)), t).2 - row.rows[0][0] * t;
        }
        past.fill(f64::NAN);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{dry_air_mole_fractions, parse_composition, R_U, T_REF};

    fn air(set: &SpeciesSet) -> Vec<f64> {
        set.mass_fractions_from_moles(&dry_air_mole_fractions())
            .unwrap()
    }

    /// Temperatures covering both ranges of every species, the 1000 K and 1391 K boundaries'
    /// neighbourhoods, and mild extrapolation.
    const TEMPS: [f64; 9] = [
        250.0, 300.0, 600.0, 999.0, 1200.0, 1500.0, 2200.0, 3000.0, 3400.0,
    ];

    #[test]
    fn precomputed_rows_match_species_functions() {
        // Same polynomials arranged differently: agreement to 1e-12 relative (round-off of
        // ~10 multiply-adds on numbers of order 1e7 J/kg).
        let gas = IdealGasMixture::builtin();
        for (k, sp) in gas.species_set().species().iter().enumerate() {
            let mut y = vec![0.0; gas.species_set().len()];
            y[k] = 1.0;
            for t in TEMPS {
                let p = gas.props(&y, t);
                let scale = sp.h_mass(t).abs().max(sp.cp_mass(t) * t);
                assert!(
                    (p.h - sp.h_mass(t)).abs() < 1e-12 * scale,
                    "{} {t}",
                    sp.name
                );
                assert!(
                    (p.u - sp.u_mass(t)).abs() < 1e-12 * scale,
                    "{} {t}",
                    sp.name
                );
                assert!((p.cp - sp.cp_mass(t)).abs() < 1e-12 * sp.cp_mass(t));
                assert!((gas.species_h(k, t) - sp.h_mass(t)).abs() < 1e-12 * scale);
                assert!((gas.species_u(k, t) - sp.u_mass(t)).abs() < 1e-12 * scale);
                let mut all = vec![0.0; gas.species_set().len() + 1];
                gas.species_u_all(t, &mut all);
                assert_eq!(all[k], gas.species_u(k, t));
                assert!(all[all.len() - 1].is_nan());
                assert_eq!(p.r, sp.gas_constant());
            }
        }
        assert!(gas.species_h(99, 300.0).is_nan());
    }

    #[test]
    fn h_equals_u_plus_rt_per_species_and_mixture() {
        let gas = IdealGasMixture::builtin();
        let set = gas.species_set();
        for sp in set.species() {
            for t in TEMPS {
                // Molar: h − u = R_U T exactly in exact arithmetic; round-off of h ~ 1e6 J/mol.
                let d = sp.h_molar(t) - sp.u_molar(t) - R_U * t;
                assert!(
                    d.abs() < 1e-8 * sp.h_molar(t).abs().max(R_U * t),
                    "{}",
                    sp.name
                );
            }
        }
        let y = air(set);
        for t in TEMPS {
            let p = gas.props(&y, t);
            assert!((p.h - p.u - p.r * t).abs() < 1e-9 * p.h.abs().max(p.r * t));
        }
    }

    #[test]
    fn cp_is_dh_dt_and_cv_is_du_dt() {
        // Central difference, step 1e-3 K: truncation error ~ h'''·δ²/6 ~ 1e-9 relative and
        // round-off ~ eps·|h|/δ ~ 1e-9 relative, so 1e-6 relative is a safe bound. Points are
        // kept away from T_mid so the difference does not straddle the range boundary.
        let gas = IdealGasMixture::builtin();
        let set = gas.species_set();
        let mut cases: Vec<Vec<f64>> = (0..set.len())
            .map(|k| {
                let mut y = vec![0.0; set.len()];
                y[k] = 1.0;
                y
            })
            .collect();
        cases.push(air(set));
        let d = 1e-3;
        for y in &cases {
            for t in TEMPS {
                let p = gas.props(y, t);
                let dh = (gas.h(y, t + d) - gas.h(y, t - d)) / (2.0 * d);
                let du = (gas.u(y, t + d) - gas.u(y, t - d)) / (2.0 * d);
                assert!(
                    (dh - p.cp).abs() < 1e-6 * p.cp,
                    "{y:?} {t}: {dh} vs {}",
                    p.cp
                );
                assert!(
                    (du - p.cv).abs() < 1e-6 * p.cv,
                    "{y:?} {t}: {du} vs {}",
                    p.cv
                );
            }
        }
    }

    #[test]
    fn cp_and_h_are_continuous_at_t_mid() {
        // models.md §12: the cp jump at T_mid is at most 4e-4 R (measured: 4.2e-4 R for
        // NC12H26, 2.9e-4 for NC7H16, < 1e-4 for the GRI species); h/R jumps by at most
        // 0.013 K (C3H8) and s/R by 2e-5. Bounds 5e-4, 0.02 K and 1e-4 pin those values; the
        // h step is 0.1 J/mol, far below anything a simulation could notice.
        for sp in SpeciesSet::builtin().species() {
            let p = &sp.thermo;
            let (lo, hi) = (&p.low, &p.high);
            let tm = p.t_mid;
            let cp = |a: &[f64; 7]| a[0] + tm * (a[1] + tm * (a[2] + tm * (a[3] + tm * a[4])));
            let h = |a: &[f64; 7]| {
                a[5] + tm
                    * (a[0]
                        + tm * (a[1] / 2.0
                            + tm * (a[2] / 3.0 + tm * (a[3] / 4.0 + tm * a[4] / 5.0))))
            };
            let s = |a: &[f64; 7]| {
                a[0] * tm.ln()
                    + tm * (a[1] + tm * (a[2] / 2.0 + tm * (a[3] / 3.0 + tm * a[4] / 4.0)))
                    + a[6]
            };
            assert!(
                (cp(lo) - cp(hi)).abs() < 5e-4,
                "{} cp jump {}",
                sp.name,
                cp(lo) - cp(hi)
            );
            assert!(
                (h(lo) - h(hi)).abs() < 0.02,
                "{} h jump {}",
                sp.name,
                h(lo) - h(hi)
            );
            assert!(
                (s(lo) - s(hi)).abs() < 1e-4,
                "{} s jump {}",
                sp.name,
                s(lo) - s(hi)
            );
        }
    }

    #[test]
    fn formation_enthalpies_match_models_md() {
        // models.md §12 (from the same polynomials), quoted to 0.01 kJ/mol, C7 and C12 to
        // 0.1 kJ/mol: tolerance = half the last quoted digit plus margin.
        let set = SpeciesSet::builtin();
        let cases = [
            ("N2", 0.0, 0.01),
            ("O2", 0.0, 0.01),
            ("CO2", -393.51, 0.01),
            ("H2O", -241.82, 0.01),
            ("C3H8", -103.85, 0.01),
            ("NC7H16", -188.5, 0.1),
            ("NC12H26", -291.7, 0.1),
        ];
        for (name, hf, tol) in cases {
            let sp = set.get(set.require(name).unwrap());
            let h = sp.h_molar(T_REF) / 1e3;
            assert!((h - hf).abs() < tol, "{name}: {h}");
        }
    }

    #[test]
    fn entropy_mixing_and_pressure_terms() {
        let gas = IdealGasMixture::builtin();
        let set = gas.species_set();
        // Pure N2 at P_REF: s = s°.
        let mut y = vec![0.0; set.len()];
        y[0] = 1.0;
        let s0 = set.get(0).s0_mass(500.0);
        assert!((gas.s(&y, 500.0, P_REF) - s0).abs() < 1e-9 * s0);
        // Isothermal doubling of pressure lowers s by R ln 2 (exact in exact arithmetic).
        let ya = air(set);
        let r = gas.gas_constant(&ya);
        let ds = gas.s(&ya, 400.0, 2.0 * P_REF) - gas.s(&ya, 400.0, P_REF);
        assert!((ds + r * 2f64.ln()).abs() < 1e-9);
        // Equimolar N2/O2: mixing entropy per kg = (R_U / M) ln 2 above the pure-species sum.
        let y = set
            .mass_fractions_from_moles(&parse_composition("N2:1, O2:1").unwrap())
            .unwrap();
        let unmixed: f64 = (0..2).map(|k| y[k] * set.get(k).s0_mass(300.0)).sum();
        let m = set.mean_molar_mass(&y);
        let mix = gas.s(&y, 300.0, P_REF) - unmixed;
        assert!((mix - R_U / m * 2f64.ln()).abs() < 1e-9);
    }

    #[test]
    fn isentropic_compression_of_air_at_constant_gamma_limit() {
        // For small pressure ratios, an isentrope follows T2/T1 = (p2/p1)^((γ−1)/γ) to second
        // order in Δp/p; with p2/p1 = 1.01 the error is ~ 1e-7 relative, hence 1e-6.
        let gas = IdealGasMixture::builtin();
        let y = air(gas.species_set());
        let s1 = gas.s(&y, 300.0, P_REF);
        let g = gas.gamma(&y, 300.0);
        // Find T2 with s(T2, 1.01 p) = s1 by Newton on ds/dT = cp/T.
        let mut t2 = 300.0;
        for _ in 0..20 {
            let f = gas.s(&y, t2, 1.01 * P_REF) - s1;
            t2 -= f / (gas.cp(&y, t2) / t2);
        }
        let expected = 300.0 * 1.01f64.powf((g - 1.0) / g);
        assert!(
            (t2 - expected).abs() < 1e-6 * expected,
            "{t2} vs {expected}"
        );
    }

    #[test]
    fn temperature_from_u_and_h_invert_props() {
        let gas = IdealGasMixture::builtin();
        let y = air(gas.species_set());
        for t in [30.0, 300.0, 999.0, 1000.5, 2500.0, 5500.0] {
            let p = gas.props(&y, t);
            for guess in [300.0, 3000.0] {
                // Solver tolerance 1e-10 relative; allow 1e-8 relative.
                let tu = gas.temperature_from_u(&y, p.u, guess).unwrap();
                let th = gas.temperature_from_h(&y, p.h, guess).unwrap();
                assert!((tu - t).abs() < 1e-8 * t, "{t} {guess}: {tu}");
                assert!((th - t).abs() < 1e-8 * t, "{t} {guess}: {th}");
            }
        }
        let hot = gas.u(&y, 7000.0);
        assert!(matches!(
            gas.temperature_from_u(&y, hot, 300.0),
            Err(crate::GasError::TemperatureOutOfRange { .. })
        ));
    }
}

#[cfg(test)]
mod fast_solve_tests {
    use super::*;
    use crate::Medium;

    /// The interval of `mixed`, read from the sorted distinct boundaries, is the one of the
    /// per-species rule (`lo` the largest `t_mid < t`, `hi` the smallest `t_mid >= t`), at,
    /// between and beyond the boundaries.
    #[test]
    fn the_mixed_interval_is_the_per_species_one() {
        let gas = IdealGasMixture::builtin();
        let y = vec![1.0 / gas.rows.len() as f64; gas.rows.len()];
        let mut temps = vec![f64::NAN, 20.0, 6000.0];
        for r in &gas.rows {
            temps.extend([r.t_mid - 1e-9, r.t_mid, r.t_mid + 1e-9]);
        }
        for t in temps {
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for r in &gas.rows {
                if t > r.t_mid {
                    lo = lo.max(r.t_mid);
                } else {
                    hi = hi.min(r.t_mid);
                }
            }
            let (_, l, h) = gas.mixed(&y, t);
            assert_eq!((l, h), (lo, hi), "{t}");
        }
    }

    /// The fast Newton path agrees with the safeguarded solver to its tolerance (1e-10 K
    /// relative), across range boundaries (300 K → 2500 K guesses crossing T_mid = 1000 K and
    /// 1391 K) and for compositions with fuel.
    #[test]
    fn fast_temperature_solve_matches_the_safeguarded_one() {
        let set = SpeciesSet::builtin();
        let gas = IdealGasMixture::new(set.clone());
        let mut y = vec![0.0; set.len()];
        y[set.require("N2").unwrap()] = 0.70;
        y[set.require("O2").unwrap()] = 0.20;
        y[set.require("NC12H26").unwrap()] = 0.05;
        y[set.require("CO2").unwrap()] = 0.05;
        for &t_true in &[250.0, 999.0, 1001.0, 1390.0, 1392.0, 2200.0, 3500.0] {
            let u = gas.u(&y, t_true);
            for &guess in &[300.0, 1200.0, 2500.0] {
                let (t, p) = gas.temperature_and_props_from_u(&y, u, guess).unwrap();
                assert!(
                    (t - t_true).abs() < 1e-7 * t_true,
                    "{t_true} from {guess}: {t}"
                );
                assert!((p.u - u).abs() < 1e-6 * u.abs().max(1.0));
                // the returned properties belong to the returned temperature, whose residual
                // meets the stopping rule
                assert_eq!(p, gas.props(&y, t));
                assert!((p.u - u).abs() <= U_RESIDUAL_RTOL * p.cv * t);
            }
        }
    }
}
