//! The gas-model interface ([`Medium`]) and the temperature inversion shared by all media.
//!
//! Components never compute gas properties themselves; they ask a medium (as in the Modelica
//! `Media` library). All quantities are per unit mass, and `y` is the vector of mass fractions
//! over the medium's [`SpeciesSet`] (length `set.len()`, summing to 1). Enthalpies and internal
//! energies are formation-inclusive (NASA reference state: elements at 298.15 K), so a change of
//! composition at constant `u` releases the heat of reaction by itself (models.md §8).

use crate::{GasError, SpeciesSet};

/// Lowest temperature the inversions [`Medium::temperature_from_u`] and
/// [`Medium::temperature_from_h`] search \[K\].
pub const T_SOLVE_MIN: f64 = 20.0;
/// Highest temperature the inversions search \[K\].
pub const T_SOLVE_MAX: f64 = 6000.0;
/// Relative step size at which the Newton iteration stops: `|ΔT| <= 1e-10 · T`.
pub const T_SOLVE_RTOL: f64 = 1e-10;
/// Iteration limit of the inversion (bisection alone needs about 40 from the full bracket).
const T_SOLVE_MAX_ITER: usize = 100;

/// Mixture properties at one state, computed together in one pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Props {
    /// Specific gas constant `R = R_U Σ Y_k/M_k` [J/(kg K)].
    pub r: f64,
    /// Specific heat at constant pressure [J/(kg K)].
    pub cp: f64,
    /// Specific heat at constant volume `cv = cp − R` [J/(kg K)].
    pub cv: f64,
    /// Specific enthalpy, formation-inclusive [J/kg].
    pub h: f64,
    /// Specific internal energy `u = h − R T` [J/kg].
    pub u: f64,
}

impl Props {
    /// Ratio of specific heats `γ = cp/cv` [-].
    pub fn gamma(&self) -> f64 {
        self.cp / self.cv
    }
}

/// A gas model (medium). All quantities per unit mass; `y` = mass fractions over
/// [`Medium::species_set`] (length `set.len()`, summing to 1; extra entries are ignored and
/// missing ones count as 0).
pub trait Medium: Send + Sync + std::fmt::Debug {
    /// The species the mass-fraction vectors refer to.
    fn species_set(&self) -> &SpeciesSet;

    /// Specific gas constant `R(y)` [J/(kg K)]; `p = ρ R T`.
    fn gas_constant(&self, y: &[f64]) -> f64;

    /// `R`, `cp`, `cv`, `h`, `u` at temperature `t` \[K\] in one call (the hot path: no
    /// allocation).
    fn props(&self, y: &[f64], t: f64) -> Props;

    /// Specific heat at constant pressure [J/(kg K)].
    fn cp(&self, y: &[f64], t: f64) -> f64 {
        self.props(y, t).cp
    }

    /// Specific heat at constant volume [J/(kg K)].
    fn cv(&self, y: &[f64], t: f64) -> f64 {
        self.props(y, t).cv
    }

    /// Specific enthalpy, formation-inclusive [J/kg].
    fn h(&self, y: &[f64], t: f64) -> f64 {
        self.props(y, t).h
    }

    /// Specific internal energy, formation-inclusive [J/kg].
    fn u(&self, y: &[f64], t: f64) -> f64 {
        self.props(y, t).u
    }

    /// Ratio of specific heats `γ = cp/cv` [-].
    fn gamma(&self, y: &[f64], t: f64) -> f64 {
        self.props(y, t).gamma()
    }

    /// Specific entropy at `t` \[K\] and pressure `p` \[Pa\], ideal mixing included [J/(kg K)]:
    /// `s = Σ Y_k [s°_k(T) − R_k ln(X_k p / P_REF)]`.
    fn s(&self, y: &[f64], t: f64, p: f64) -> f64;

    /// Specific enthalpy of pure species `k` [J/kg], formation-inclusive (NaN if `k` is out
    /// of range).
    fn species_h(&self, k: usize, t: f64) -> f64;

    /// Specific internal energy of pure species `k` [J/kg], formation-inclusive (NaN if `k`
    /// is out of range).
    fn species_u(&self, k: usize, t: f64) -> f64;

    /// [`Medium::species_u`] of every species `k < out.len()` at one temperature `t` \[K\]
    /// into `out[k]` [J/kg] (NaN past the last species): the same values, in one call instead
    /// of one per species (the port relaxation wants them all at every evaluation).
    fn species_u_all(&self, t: f64, out: &mut [f64]) {
        for (k, u) in out.iter_mut().enumerate() {
            *u = self.species_u(k, t);
        }
    }

    /// Temperature \[K\] at which the mixture `y` has internal energy `u` [J/kg].
    ///
    /// Newton iteration on `u(T) − u = 0` (slope `cv`) from `t_guess`, safeguarded by
    /// bisection inside a bracket that shrinks as the iterates fall on either side; the search
    /// is limited to [`T_SOLVE_MIN`] … [`T_SOLVE_MAX`]. Stops when `|ΔT| <= 1e-10 T`.
    ///
    /// Errors: [`GasError::TemperatureOutOfRange`] if the solution lies outside the bracket,
    /// [`GasError::InvalidParameter`] if `u` is not finite, [`GasError::NoConvergence`].
    fn temperature_from_u(&self, y: &[f64], u: f64, t_guess: f64) -> Result<f64, GasError> {
        solve_temperature("u", u, t_guess, |t| {
            let p = self.props(y, t);
            (p.u, p.cv)
        })
    }

    /// [`Medium::temperature_from_u`] and the properties at that temperature, in one call (the
    /// hot path of a simulation: media may override it to share work between the two).
    fn temperature_and_props_from_u(
        &self,
        y: &[f64],
        u: f64,
        t_guess: f64,
    ) -> Result<(f64, Props), GasError> {
        let t = self.temperature_from_u(y, u, t_guess)?;
        Ok((t, self.props(y, t)))
    }

    /// Temperature \[K\] at which the mixture `y` has enthalpy `h` [J/kg]; as
    /// [`Medium::temperature_from_u`] with slope `cp`.
    fn temperature_from_h(&self, y: &[f64], h: f64, t_guess: f64) -> Result<f64, GasError> {
        solve_temperature("h", h, t_guess, |t| {
            let p = self.props(y, t);
            (p.h, p.cp)
        })
    }
}

/// Safeguarded Newton solve of `f(T) = target` for increasing `f`, with `eval(T) = (f, f')`.
///
/// The bracket `[lo, hi]` starts as `[T_SOLVE_MIN, T_SOLVE_MAX]` and shrinks with every
/// iterate (f monotone: `f < target` means the root is above). The bracket ends are evaluated
/// only when a Newton step tries to leave the bracket, so a good guess costs 2–4 evaluations.
pub(crate) fn solve_temperature(
    quantity: &'static str,
    target: f64,
    t_guess: f64,
    eval: impl Fn(f64) -> (f64, f64),
) -> Result<f64, GasError> {
    if !target.is_finite() {
        return Err(GasError::InvalidParameter {
            model: "Medium::temperature_from_u/h",
            parameter: quantity,
            value: target,
            allowed: "finite",
        });
    }
    let (mut lo, mut hi) = (T_SOLVE_MIN, T_SOLVE_MAX);
    let (mut lo_checked, mut hi_checked) = (false, false);
    let mut t = if t_guess.is_finite() {
        t_guess.clamp(T_SOLVE_MIN, T_SOLVE_MAX)
    } else {
        1000.0
    };
    let out_of_range = |bound_value: f64| GasError::TemperatureOutOfRange {
        quantity,
        target,
        t_min: T_SOLVE_MIN,
        t_max: T_SOLVE_MAX,
        bound_value,
    };
    for _ in 0..T_SOLVE_MAX_ITER {
        let (value, slope) = eval(t);
        let f = value - target;
        if f == 0.0 {
            return Ok(t);
        }
        if f < 0.0 {
            lo = t;
            lo_checked = true;
        } else {
            hi = t;
            hi_checked = true;
        }
        let newton = t - f / slope;
        let mut t_new = newton;
        if !(slope > 0.0 && newton.is_finite() && newton > lo && newton < hi) {
            // The Newton step leaves the bracket (or is unusable). Make sure the root is inside
            // the search range before bisecting towards an unverified end.
            if f > 0.0 && !lo_checked {
                let (v_lo, _) = eval(T_SOLVE_MIN);
                if v_lo > target {
                    return Err(out_of_range(v_lo));
                }
                lo_checked = true;
            } else if f < 0.0 && !hi_checked {
                let (v_hi, _) = eval(T_SOLVE_MAX);
                if v_hi < target {
                    return Err(out_of_range(v_hi));
                }
                hi_checked = true;
            }
            t_new = 0.5 * (lo + hi);
        }
        if (t_new - t).abs() <= T_SOLVE_RTOL * t_new || hi - lo <= T_SOLVE_RTOL * lo {
            return Ok(t_new);
        }
        t = t_new;
    }
    Err(GasError::NoConvergence {
        quantity,
        target,
        iterations: T_SOLVE_MAX_ITER,
        last_t: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_cubic_and_reports_out_of_range() {
        // f(T) = T³/1e6 + T, strictly increasing.
        let eval = |t: f64| (t * t * t / 1e6 + t, 3.0 * t * t / 1e6 + 1.0);
        let target = eval(2345.0).0;
        for guess in [25.0, 300.0, 5999.0, f64::NAN] {
            let t = solve_temperature("u", target, guess, eval).unwrap();
            // Relative tolerance 1e-10 of the solver, with margin.
            assert!((t - 2345.0).abs() < 1e-6, "{guess}: {t}");
        }
        assert!(matches!(
            solve_temperature("u", eval(7000.0).0, 300.0, eval),
            Err(GasError::TemperatureOutOfRange { .. })
        ));
        assert!(matches!(
            solve_temperature("h", eval(10.0).0, 3000.0, eval),
            Err(GasError::TemperatureOutOfRange { .. })
        ));
        assert!(matches!(
            solve_temperature("h", f64::NAN, 3000.0, eval),
            Err(GasError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn survives_a_bad_slope() {
        // Slope reported as zero: Newton unusable, bisection must still converge.
        let eval = |t: f64| (t, 0.0);
        let t = solve_temperature("u", 1234.5, 300.0, eval).unwrap();
        assert!((t - 1234.5).abs() < 1e-6);
    }
}
