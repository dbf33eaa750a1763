//! Calorically perfect gas: one constant `γ` and one `R` for every species and composition.
//!
//! This is the gas of the closed forms of Riofrio & Barth (\[R\] Eqs 11–16, models.md §8
//! "Constant-c_p special case"), extended so that combustion still releases heat: every
//! species keeps its NASA-7 enthalpy of formation at `T_REF`, and only the sensible part is
//! made linear:
//!
//! ```text
//! cp = γ R/(γ − 1),   cv = R/(γ − 1)
//! h_k(T) = h_k,NASA(T_REF) + cp (T − T_REF)          [J/kg]
//! u_k(T) = h_k(T) − R T
//! s_k(T, p) = s°_k,NASA(T_REF) + cp ln(T/T_REF) − R ln(p/P_REF)
//! ```
//!
//! Because `Σ_k ν_k = 0` on a mass basis, the `cp (T − T_REF)` terms cancel in any heat of
//! reaction, which therefore equals the NASA-7 value at `T_REF` (e.g. the lower heating value)
//! at every temperature. With one `R` for all species the mass fractions double as mole
//! fractions, so the ideal mixing entropy is `−R Σ Y_k ln Y_k`.

use crate::medium::{Medium, T_SOLVE_MAX, T_SOLVE_MIN};
use crate::{GasError, IdealGasMixture, Props, SpeciesSet, P_REF, T_REF};

/// Calorically perfect gas with formation enthalpies (see the module documentation).
#[derive(Clone, Debug)]
pub struct PerfectGas {
    set: SpeciesSet,
    gamma: f64,
    r: f64,
    cp: f64,
    cv: f64,
    /// `h_k,NASA(T_REF) − cp T_REF` [J/kg], so that `h_k(T) = h_offset_k + cp T`.
    h_offset: Vec<f64>,
    /// `s°_k,NASA(T_REF) − cp ln T_REF` [J/(kg K)], so that `s_k = s_offset_k + cp ln T − …`.
    s_offset: Vec<f64>,
}

impl PerfectGas {
    /// Perfect gas over `set` with ratio of specific heats `gamma` [-] and gas constant `r`
    /// [J/(kg K)].
    ///
    /// Errors: [`GasError::InvalidParameter`] naming `gamma` (must be finite and > 1) or `r`
    /// (finite and > 0).
    pub fn new(set: SpeciesSet, gamma: f64, r: f64) -> Result<PerfectGas, GasError> {
        if !(gamma.is_finite() && gamma > 1.0) {
            return Err(GasError::InvalidParameter {
                model: "PerfectGas",
                parameter: "gamma",
                value: gamma,
                allowed: "finite and > 1",
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(GasError::InvalidParameter {
                model: "PerfectGas",
                parameter: "r",
                value: r,
                allowed: "finite and > 0 [J/(kg K)]",
            });
        }
        let cp = gamma * r / (gamma - 1.0);
        let cv = r / (gamma - 1.0);
        let h_offset = set
            .species()
            .iter()
            .map(|s| s.h_mass(T_REF) - cp * T_REF)
            .collect();
        let s_offset = set
            .species()
            .iter()
            .map(|s| s.s0_mass(T_REF) - cp * T_REF.ln())
            .collect();
        Ok(PerfectGas {
            set,
            gamma,
            r,
            cp,
            cv,
            h_offset,
            s_offset,
        })
    }

    /// Perfect gas whose `γ` and `R` are those of the NASA-7 ideal-gas mixture `y` at
    /// temperature `t` \[K\] (e.g. dry air at 300 K gives γ = 1.4007, R = 287.04 J/(kg K)).
    ///
    /// Errors: [`GasError::LengthMismatch`] if `y.len() != set.len()`,
    /// [`GasError::InvalidParameter`] if `t` is not finite and positive or the resulting γ
    /// or R is invalid (e.g. all-zero `y`).
    pub fn fitted(set: SpeciesSet, y: &[f64], t: f64) -> Result<PerfectGas, GasError> {
        if y.len() != set.len() {
            return Err(GasError::LengthMismatch {
                what: "mass fractions",
                expected: set.len(),
                found: y.len(),
            });
        }
        if !(t.is_finite() && t > 0.0) {
            return Err(GasError::InvalidParameter {
                model: "PerfectGas::fitted",
                parameter: "t",
                value: t,
                allowed: "finite and > 0 [K]",
            });
        }
        let props = IdealGasMixture::new(set.clone()).props(y, t);
        PerfectGas::new(set, props.gamma(), props.r)
    }

    /// The constant ratio of specific heats `γ` [-].
    pub fn constant_gamma(&self) -> f64 {
        self.gamma
    }

    /// The constant gas constant `R` [J/(kg K)].
    pub fn constant_r(&self) -> f64 {
        self.r
    }

    /// The constant `cp = γ R/(γ − 1)` [J/(kg K)].
    pub fn constant_cp(&self) -> f64 {
        self.cp
    }

    /// The constant `cv = R/(γ − 1)` [J/(kg K)].
    pub fn constant_cv(&self) -> f64 {
        self.cv
    }

    /// `Σ Y_k h_offset_k`: the composition-dependent constant of `h = H0(y) + cp T` [J/kg].
    #[inline]
    fn h0(&self, y: &[f64]) -> f64 {
        self.h_offset.iter().zip(y).map(|(h, yk)| h * yk).sum()
    }
}

impl Medium for PerfectGas {
    fn species_set(&self) -> &SpeciesSet {
        &self.set
    }

    fn gas_constant(&self, _y: &[f64]) -> f64 {
        self.r
    }

    #[inline]
    fn props(&self, y: &[f64], t: f64) -> Props {
        let h = self.h0(y) + self.cp * t;
        Props {
            r: self.r,
            cp: self.cp,
            cv: self.cv,
            h,
            u: h - self.r * t,
        }
    }

    fn s(&self, y: &[f64], t: f64, p: f64) -> f64 {
        let ln_t = t.ln();
        let ln_p = (p / P_REF).ln();
        self.s_offset
            .iter()
            .zip(y)
            .filter(|(_, &yk)| yk > 0.0)
            .map(|(s0, &yk)| yk * (s0 + self.cp * ln_t - self.r * (ln_p + yk.ln())))
            .sum()
    }

    fn species_h(&self, k: usize, t: f64) -> f64 {
        self.h_offset.get(k).map_or(f64::NAN, |h| h + self.cp * t)
    }

    fn species_u(&self, k: usize, t: f64) -> f64 {
        self.h_offset.get(k).map_or(f64::NAN, |h| h + self.cv * t)
    }

    /// Closed form `T = (u − Σ Y_k h_offset_k) / cv`; same range check and errors as the
    /// iterative default (`t_guess` is not needed).
    fn temperature_from_u(&self, y: &[f64], u: f64, _t_guess: f64) -> Result<f64, GasError> {
        if !u.is_finite() {
            return Err(non_finite("u", u));
        }
        let t = (u - self.h0(y)) / self.cv;
        self.out_of_range_or("u", u, t, y)
    }

    /// Closed form `T = (h − Σ Y_k h_offset_k) / cp`.
    fn temperature_from_h(&self, y: &[f64], h: f64, _t_guess: f64) -> Result<f64, GasError> {
        if !h.is_finite() {
            return Err(non_finite("h", h));
        }
        let t = (h - self.h0(y)) / self.cp;
        self.out_of_range_or("h", h, t, y)
    }
}

/// The error the shared solver gives for a non-finite target.
fn non_finite(quantity: &'static str, value: f64) -> GasError {
    GasError::InvalidParameter {
        model: "Medium::temperature_from_u/h",
        parameter: quantity,
        value,
        allowed: "finite",
    }
}

impl PerfectGas {
    fn out_of_range_or(
        &self,
        quantity: &'static str,
        target: f64,
        t: f64,
        y: &[f64],
    ) -> Result<f64, GasError> {
        if t.is_finite() && (T_SOLVE_MIN..=T_SOLVE_MAX).contains(&t) {
            return Ok(t);
        }
        let bound = if t < T_SOLVE_MIN {
            T_SOLVE_MIN
        } else {
            T_SOLVE_MAX
        };
        let p = self.props(y, bound);
        Err(GasError::TemperatureOutOfRange {
            quantity,
            target,
            t_min: T_SOLVE_MIN,
            t_max: T_SOLVE_MAX,
            bound_value: if quantity == "u" { p.u } else { p.h },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::medium::solve_temperature;
    use crate::{dry_air_mole_fractions, lower_heating_value, reaction_mass_coefficients};

    fn air_gas() -> (PerfectGas, Vec<f64>) {
        let set = SpeciesSet::builtin();
        let y = set
            .mass_fractions_from_moles(&dry_air_mole_fractions())
            .unwrap();
        (PerfectGas::new(set, 1.4, 287.0).unwrap(), y)
    }

    #[test]
    fn constructor_validates_and_names_the_parameter() {
        let set = SpeciesSet::builtin();
        for (g, r, which) in [
            (1.0, 287.0, "gamma"),
            (f64::NAN, 287.0, "gamma"),
            (1.4, 0.0, "r"),
            (1.4, f64::INFINITY, "r"),
        ] {
            match PerfectGas::new(set.clone(), g, r) {
                Err(GasError::InvalidParameter { parameter, .. }) => assert_eq!(parameter, which),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn u_is_linear_with_slope_r_over_gamma_minus_one() {
        let (gas, y) = air_gas();
        let cv = 287.0 / 0.4;
        let u0 = gas.u(&y, 300.0);
        for t in [200.0, 800.0, 2500.0] {
            // Linear by construction; round-off only (|u| ~ 1e6 J/kg).
            assert!((gas.u(&y, t) - u0 - cv * (t - 300.0)).abs() < 1e-8);
        }
        let p = gas.props(&y, 1000.0);
        assert!((p.gamma() - 1.4).abs() < 1e-14);
        assert!((p.cp - p.cv - 287.0).abs() < 1e-12);
        assert_eq!(gas.gas_constant(&y), 287.0);
        assert!((gas.constant_cv() - cv).abs() < 1e-12);
        assert!((gas.constant_cp() - 1.4 * cv).abs() < 1e-12);
    }

    #[test]
    fn temperature_from_u_and_h_invert_props() {
        let (gas, y) = air_gas();
        for t in [25.0, 300.0, 1234.5, 5900.0] {
            let p = gas.props(&y, t);
            // Closed form: exact up to round-off of |u|/cv ~ 1e3 K · 1e-16.
            assert!((gas.temperature_from_u(&y, p.u, 0.0).unwrap() - t).abs() < 1e-9);
            assert!((gas.temperature_from_h(&y, p.h, 0.0).unwrap() - t).abs() < 1e-9);
            // And the iterative default of the trait agrees.
            let it = solve_temperature("u", p.u, 300.0, |t| {
                let q = gas.props(&y, t);
                (q.u, q.cv)
            })
            .unwrap();
            assert!((it - t).abs() < 1e-8 * t);
        }
        let too_hot = gas.u(&y, 7000.0);
        assert!(matches!(
            gas.temperature_from_u(&y, too_hot, 300.0),
            Err(GasError::TemperatureOutOfRange { .. })
        ));
        assert!(matches!(
            gas.temperature_from_h(&y, f64::NAN, 300.0),
            Err(GasError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn heat_of_reaction_equals_nasa_lhv_at_any_temperature() {
        // Σ ν_k h_k(T) with mass coefficients summing to zero: the cp terms cancel, so the
        // result is the NASA value at T_REF up to round-off (|h_k| ~ 1e7 J/kg → 1e-6 relative
        // is generous).
        let (gas, _) = air_gas();
        let set = gas.species_set().clone();
        for fuel in ["C3H8", "NC7H16", "NC12H26"] {
            let f = set.require(fuel).unwrap();
            let nu = reaction_mass_coefficients(&set, f).unwrap();
            let lhv = lower_heating_value(&set, f).unwrap();
            for t in [300.0, 1500.0, 2500.0] {
                let q: f64 = -(0..set.len())
                    .map(|k| nu[k] * gas.species_h(k, t))
                    .sum::<f64>();
                assert!((q - lhv).abs() < 1e-6 * lhv, "{fuel} {t}: {q} vs {lhv}");
                let qu: f64 = -(0..set.len())
                    .map(|k| nu[k] * gas.species_u(k, t))
                    .sum::<f64>();
                assert!((qu - lhv).abs() < 1e-6 * lhv);
            }
        }
    }

    #[test]
    fn fitted_reproduces_the_ideal_gas_gamma() {
        let set = SpeciesSet::builtin();
        let y = set
            .mass_fractions_from_moles(&dry_air_mole_fractions())
            .unwrap();
        let gas = PerfectGas::fitted(set.clone(), &y, 300.0).unwrap();
        // Dry air at 300 K: the fit must be exactly the ideal-gas mixture's γ and R there
        // (same arithmetic), which are the textbook 1.400 and 287.0 J/(kg K).
        let props = IdealGasMixture::new(set.clone()).props(&y, 300.0);
        assert_eq!(gas.constant_gamma(), props.gamma());
        assert_eq!(gas.constant_r(), props.r);
        assert!((gas.constant_gamma() - 1.400).abs() < 1e-3);
        assert!((gas.constant_r() - 287.0).abs() < 0.1);
        assert!(matches!(
            PerfectGas::fitted(set.clone(), &y[..3], 300.0),
            Err(GasError::LengthMismatch { .. })
        ));
        assert!(matches!(
            PerfectGas::fitted(set, &y, -1.0),
            Err(GasError::InvalidParameter { parameter: "t", .. })
        ));
    }

    #[test]
    fn entropy_follows_cp_ln_t_minus_r_ln_p() {
        let (gas, y) = air_gas();
        let s1 = gas.s(&y, 300.0, 1e5);
        let s2 = gas.s(&y, 600.0, 4e5);
        let expected = gas.constant_cp() * 2f64.ln() - 287.0 * 4f64.ln();
        assert!((s2 - s1 - expected).abs() < 1e-9);
    }
}
