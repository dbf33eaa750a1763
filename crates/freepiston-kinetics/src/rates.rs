//! Rate-constant parameterisations (SI: (mol/m³)^(1−n)/s, `E_a/R_u` in K).
//!
//! - [`Arrhenius`]: `k = A T^b exp(−E_a/(R_u T))`.
//! - [`Falloff`]: pressure-dependent unimolecular/recombination rates,
//!   `P_r = k₀[M]/k_∞`, falloff `k = k_∞ P_r/(1+P_r) F`, chemically activated
//!   `k = k₀ F/(1+P_r)`, with the broadening factor `F` of [`FalloffForm`]: Lindemann (`F = 1`),
//!   Troe (Gilbert, Luther & Troe 1983) or SRI (Stewart, Larson & Golden 1989). The formulas and
//!   their guards follow Cantera's `Falloff.cpp`.
//! - [`Plog`]: `ln k` interpolated linearly in `ln p` between Arrhenius expressions given at
//!   pressures (Cantera's `PlogRate`); constant beyond the first and last pressures. Several
//!   expressions at one pressure are summed.

/// Smallest positive number used to guard logarithms (Cantera's `SmallNumber`).
pub const SMALL: f64 = 1e-300;

/// Modified Arrhenius expression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrhenius {
    /// Pre-exponential factor (SI for its order).
    pub a: f64,
    /// Temperature exponent [-].
    pub b: f64,
    /// Activation temperature `E_a/R_u` \[K\].
    pub ea_r: f64,
}

impl Arrhenius {
    /// `k(T)` from `ln T` and `1/T`.
    #[inline]
    pub fn eval(&self, ln_t: f64, inv_t: f64) -> f64 {
        if self.b == 0.0 && self.ea_r == 0.0 {
            return self.a;
        }
        if self.a > 0.0 {
            (self.a.ln() + self.b * ln_t - self.ea_r * inv_t).exp()
        } else {
            self.a * (self.b * ln_t - self.ea_r * inv_t).exp()
        }
    }
}

/// The broadening factor `F(T, P_r)` of a falloff reaction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FalloffForm {
    /// `F = 1`.
    Lindemann,
    /// `F_cent = (1−A) e^(−T/T3) + A e^(−T/T1) + e^(−T2/T)` (the last term if `T2` is given),
    /// `log F = log F_cent / (1 + ((log P_r + c)/(n − 0.14 (log P_r + c)))²)`,
    /// `c = −0.4 − 0.67 log F_cent`, `n = 0.75 − 1.27 log F_cent` (log base 10).
    Troe {
        /// `A` [-].
        a: f64,
        /// `1/T3` [1/K] (infinite for `T3 = 0`).
        inv_t3: f64,
        /// `1/T1` [1/K].
        inv_t1: f64,
        /// `T2` \[K\], if given.
        t2: Option<f64>,
    },
    /// `F = d (a e^(−b/T) + e^(−T/c))^X T^e`, `X = 1/(1 + (log P_r)²)`.
    Sri {
        /// `a` [-].
        a: f64,
        /// `b` \[K\].
        b: f64,
        /// `c` \[K\].
        c: f64,
        /// `d` [-] (1 if not given).
        d: f64,
        /// `e` [-] (0 if not given).
        e: f64,
    },
}

impl FalloffForm {
    /// The temperature-only part: `log10 F_cent` for Troe, `ln(a e^(−b/T) + e^(−T/c))` for SRI.
    #[inline]
    pub fn temperature_part(&self, t: f64) -> f64 {
        match *self {
            FalloffForm::Lindemann => 0.0,
            FalloffForm::Troe {
                a,
                inv_t3,
                inv_t1,
                t2,
            } => {
                let mut fcent = (1.0 - a) * (-t * inv_t3).exp() + a * (-t * inv_t1).exp();
                if let Some(t2) = t2 {
                    fcent += (-t2 / t).exp();
                }
                fcent.max(SMALL).log10()
            }
            FalloffForm::Sri { a, b, c, .. } => (a * (-b / t).exp() + (-t / c).exp()).ln(),
        }
    }

    /// `F` from the temperature part `tp`, `P_r` and `T`.
    #[inline]
    pub fn factor(&self, tp: f64, pr: f64, t: f64) -> f64 {
        match *self {
            FalloffForm::Lindemann => 1.0,
            FalloffForm::Troe { .. } => {
                let lpr = pr.max(SMALL).log10();
                let c = -0.4 - 0.67 * tp;
                let n = 0.75 - 1.27 * tp;
                let f1 = (lpr + c) / (n - 0.14 * (lpr + c));
                10f64.powf(tp / (1.0 + f1 * f1))
            }
            FalloffForm::Sri { d, e, .. } => {
                let lpr = pr.max(SMALL).log10();
                let x = 1.0 / (1.0 + lpr * lpr);
                d * (x * tp).exp() * t.powf(e)
            }
        }
    }
}

/// A falloff or chemically activated rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Falloff {
    /// Low-pressure limit `k₀`.
    pub low: Arrhenius,
    /// High-pressure limit `k_∞`.
    pub high: Arrhenius,
    /// Broadening factor.
    pub form: FalloffForm,
    /// `true`: chemically activated (`k = k₀ F/(1+P_r)`); `false`: falloff.
    pub chemically_activated: bool,
}

impl Falloff {
    /// `(k, dk/d[M])` at the given temperature and third-body concentration `[M]` [mol/m³].
    /// The derivative includes the Lindemann part exactly and the broadening factor by a
    /// one-sided difference in `P_r`.
    pub fn eval(&self, ln_t: f64, inv_t: f64, t: f64, m: f64) -> (f64, f64) {
        let k0 = self.low.eval(ln_t, inv_t);
        let kinf = self.high.eval(ln_t, inv_t).max(SMALL);
        let ratio = k0 / kinf;
        let pr = ratio * m;
        let tp = self.form.temperature_part(t);
        let f = self.form.factor(tp, pr, t);
        // dF/dPr by a relative difference (F varies slowly in log Pr)
        let dfdpr = if matches!(self.form, FalloffForm::Lindemann) {
            0.0
        } else {
            let dpr = 1e-6 * pr.max(1e-30);
            (self.form.factor(tp, pr + dpr, t) - f) / dpr
        };
        if self.chemically_activated {
            let g = 1.0 / (1.0 + pr);
            let k = k0 * g * f;
            let dk = k0 * (-g * g * f + g * dfdpr) * ratio;
            (k, dk)
        } else {
            let g = pr / (1.0 + pr);
            let k = kinf * g * f;
            let dgdpr = 1.0 / ((1.0 + pr) * (1.0 + pr));
            let dk = kinf * (dgdpr * f + g * dfdpr) * ratio;
            (k, dk)
        }
    }
}

/// Pressure-dependent Arrhenius (PLOG) rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Plog {
    /// Distinct pressures, increasing, as `ln p` [ln Pa].
    pub ln_p: Vec<f64>,
    /// Expressions at each pressure (summed).
    pub rates: Vec<Vec<Arrhenius>>,
}

impl Plog {
    /// Build from `(p [Pa], expression)` pairs in any order.
    pub fn new(mut entries: Vec<(f64, Arrhenius)>) -> Plog {
        entries.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut ln_p: Vec<f64> = Vec::new();
        let mut rates: Vec<Vec<Arrhenius>> = Vec::new();
        for (p, r) in entries {
            let lp = p.ln();
            match ln_p.last() {
                Some(&last) if (last - lp).abs() < 1e-12 => rates.last_mut().unwrap().push(r),
                _ => {
                    ln_p.push(lp);
                    rates.push(vec![r]);
                }
            }
        }
        Plog { ln_p, rates }
    }

    fn at(&self, i: usize, ln_t: f64, inv_t: f64) -> f64 {
        self.rates[i]
            .iter()
            .map(|r| r.eval(ln_t, inv_t))
            .sum::<f64>()
    }

    /// `k(T, p)` with `p` \[Pa\].
    pub fn eval(&self, ln_t: f64, inv_t: f64, p: f64) -> f64 {
        let lp = p.max(SMALL).ln();
        let n = self.ln_p.len();
        if n == 1 || lp <= self.ln_p[0] {
            return self.at(0, ln_t, inv_t);
        }
        if lp >= self.ln_p[n - 1] {
            return self.at(n - 1, ln_t, inv_t);
        }
        let i = self.ln_p.partition_point(|&x| x <= lp) - 1;
        let k1 = self.at(i, ln_t, inv_t).max(SMALL).ln();
        let k2 = self.at(i + 1, ln_t, inv_t).max(SMALL).ln();
        let w = (lp - self.ln_p[i]) / (self.ln_p[i + 1] - self.ln_p[i]);
        (k1 + w * (k2 - k1)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrhenius_matches_the_formula() {
        let r = Arrhenius {
            a: 3.5e6,
            b: 1.5,
            ea_r: 4000.0,
        };
        let t: f64 = 1200.0;
        let k = r.eval(t.ln(), 1.0 / t);
        let expect = 3.5e6 * t.powf(1.5) * (-4000.0 / t).exp();
        assert!((k / expect - 1.0).abs() < 1e-13);
        let neg = Arrhenius { a: -2.0, ..r };
        assert!(
            (neg.eval(t.ln(), 1.0 / t) / (-2.0 * t.powf(1.5) * (-4000.0 / t).exp()) - 1.0).abs()
                < 1e-13
        );
    }

    #[test]
    fn falloff_limits_and_derivative() {
        let f = Falloff {
            low: Arrhenius {
                a: 1e6,
                b: 0.0,
                ea_r: 0.0,
            },
            high: Arrhenius {
                a: 1e3,
                b: 0.0,
                ea_r: 0.0,
            },
            form: FalloffForm::Troe {
                a: 0.5,
                inv_t3: 1.0 / 100.0,
                inv_t1: 1.0 / 1000.0,
                t2: None,
            },
            chemically_activated: false,
        };
        let t: f64 = 1000.0;
        let (lt, it) = (t.ln(), 1.0 / t);
        // Lindemann: low-pressure limit k -> k0 [M], high-pressure limit k -> kinf
        let lind = Falloff {
            form: FalloffForm::Lindemann,
            ..f
        };
        let (k, _) = lind.eval(lt, it, t, 1e-9);
        assert!((k / (1e6 * 1e-9) - 1.0).abs() < 1e-3, "{k}");
        let (k, _) = lind.eval(lt, it, t, 1e12);
        assert!((k / 1e3 - 1.0).abs() < 1e-3, "{k}");
        // Troe: F -> 1 in the high-pressure limit
        let (k, _) = f.eval(lt, it, t, 1e30);
        assert!((k / 1e3 - 1.0).abs() < 5e-2, "{k}");
        // derivative against a central difference at P_r ~ 1
        let m = 1e-3;
        let (_, dk) = f.eval(lt, it, t, m);
        let h = 1e-7 * m;
        let fd = (f.eval(lt, it, t, m + h).0 - f.eval(lt, it, t, m - h).0) / (2.0 * h);
        assert!((dk / fd - 1.0).abs() < 1e-4, "{dk} {fd}");
    }

    #[test]
    fn plog_interpolates_in_log_p() {
        let r = |a| Arrhenius {
            a,
            b: 0.0,
            ea_r: 0.0,
        };
        let p = Plog::new(vec![(1e6, r(100.0)), (1e4, r(1.0)), (1e4, r(1.0))]);
        let t: f64 = 1000.0;
        let (lt, it) = (t.ln(), 1.0 / t);
        assert!((p.eval(lt, it, 1e3) - 2.0).abs() < 1e-12);
        assert!((p.eval(lt, it, 1e7) - 100.0).abs() < 1e-12);
        // halfway in ln p between 2 and 100: sqrt(200)
        assert!((p.eval(lt, it, 1e5) - 200f64.sqrt()).abs() < 1e-9);
    }
}
