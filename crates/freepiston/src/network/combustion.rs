//! Combustion models acting on a chamber: spark ignition followed by a Wiebe burn.
//!
//! Combustion converts species masses at constant internal energy: `U` is formation-inclusive
//! (NASA-7, or the perfect gas with NASA formation enthalpies), so burning fuel to CO₂ and H₂O
//! raises the temperature by itself and no heat-release term is added (models.md §8, "absolute
//! enthalpies"). The heat released is booked as `LHV × fuel burned` in the audit.

use crate::error::{non_negative, positive, ParameterError};

/// The Wiebe (Vibe) burn law (models.md §4; Heywood §9.2.3):
///
/// `x_b(t) = 1 − exp(−a ((t − t0)/Δt)^(m+1))`,
/// `dx_b/dt = a (m+1)/Δt ((t − t0)/Δt)^m exp(−a ((t − t0)/Δt)^(m+1))`.
///
/// A zero duration means constant-volume combustion: the whole burnable charge is converted at
/// the ignition instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wiebe {
    /// Burn duration `Δt` \[s\]; zero for instantaneous combustion.
    pub duration: f64,
    /// Efficiency parameter `a` [-] (6.908 burns 99.9 % within `Δt`).
    pub a: f64,
    /// Form factor `m` [-].
    pub m: f64,
}

impl Wiebe {
    /// Validate and build.
    pub fn new(duration: f64, a: f64, m: f64) -> Result<Self, ParameterError> {
        non_negative("Wiebe burn", "duration", duration)?;
        positive("Wiebe burn", "a", a)?;
        non_negative("Wiebe burn", "m", m)?;
        Ok(Self { duration, a, m })
    }

    /// Burned fraction `x_b` [-] at time `tau = t − t0` \[s\] after ignition.
    pub fn fraction(&self, tau: f64) -> f64 {
        if tau <= 0.0 {
            return 0.0;
        }
        if self.duration == 0.0 {
            return 1.0;
        }
        let s = tau / self.duration;
        1.0 - (-self.a * s.powf(self.m + 1.0)).exp()
    }

    /// Hazard rate `(dx_b/dt)/(1 − x_b) = a (m+1)/Δt (τ/Δt)^m` [1/s]: the share of the remaining
    /// charge that burns per second. The burn is applied as `ṁ = m_remaining · hazard`, which is
    /// the Wiebe law for a closed charge and can never burn more fuel than is left (if some of
    /// the charge leaks away, the rest still burns by the same law). It is cut off once
    /// `x_b > 1 − 10⁻⁶`, where it would only make the equations stiff.
    #[inline]
    pub fn hazard(&self, tau: f64) -> f64 {
        if tau <= 0.0 || self.duration == 0.0 {
            return 0.0;
        }
        let s = tau / self.duration;
        let s_m = s.powf(self.m);
        if self.a * s_m * s > 1e6_f64.ln() {
            return 0.0;
        }
        self.a * (self.m + 1.0) / self.duration * s_m
    }

    /// Burn rate `dx_b/dt` [1/s] at `tau = t − t0` \[s\].
    #[inline]
    pub fn rate(&self, tau: f64) -> f64 {
        if tau <= 0.0 || self.duration == 0.0 {
            return 0.0;
        }
        let s = tau / self.duration;
        self.a * (self.m + 1.0) / self.duration
            * s.powf(self.m)
            * (-self.a * s.powf(self.m + 1.0)).exp()
    }
}

/// The HCCI ignition integral (Shaver et al. 2003, as generalised by Tian et al. 2009;
/// models.md §3.1): `I(t) = ∫ C1 T^n exp(C2/T) [fuel]^a [O2]^b dt` from the moment the charge is
/// trapped, ignition when `I ≥ threshold`; `[X]` in mol/m³, `T` in K, `C2 = −E_a/R_u < 0`.
/// The integral is armed when the body passes `arm_position` towards smaller `x` (the exhaust
/// port closes) and the cycle ends when it passes it back (the port opens).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IgnitionIntegral {
    /// Pre-factor `C1` [(mol/m³)^(1−a−b) K^(−n) / s].
    pub c1: f64,
    /// `C2` \[K\], negative.
    pub c2: f64,
    /// Temperature exponent `n` [-].
    pub n: f64,
    /// Fuel concentration exponent `a` [-].
    pub a: f64,
    /// O₂ concentration exponent `b` [-].
    pub b: f64,
    /// Threshold [mol/m³].
    pub threshold: f64,
    /// Body whose position traps the charge.
    pub arm_body: usize,
    /// Trapping position \[m\] (exhaust port edge).
    pub arm_position: f64,
}

impl IgnitionIntegral {
    /// Integrand `C1 T^n exp(C2/T) [fuel]^a [O2]^b` [mol/(m³ s)], evaluated as
    /// `C1 exp(C2/T + n ln T + a ln[fuel] + b ln[O2])` (one exponential instead of three
    /// powers and one exponential; the same value to round-off).
    #[inline]
    pub fn integrand(&self, t: f64, c_fuel: f64, c_o2: f64) -> f64 {
        if c_fuel <= 0.0 || c_o2 <= 0.0 || t <= 0.0 {
            return 0.0;
        }
        let mut arg = self.c2 / t + self.a * c_fuel.ln() + self.b * c_o2.ln();
        if self.n != 0.0 {
            arg += self.n * t.ln();
        }
        self.c1 * arg.exp()
    }
}

/// When a combustion model ignites.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ignition {
    /// Compression ignition by the ignition integral, once per cycle.
    Integral(IgnitionIntegral),
    /// A spark at a given time \[s\].
    SparkAt(f64),
    /// A spark when a body passes a position (an event of the motion).
    SparkAtPosition {
        /// Body index.
        body: usize,
        /// Position \[m\].
        position: f64,
    },
}

/// Ignition (by spark or the HCCI integral) of a premixed charge, burned by a Wiebe law.
#[derive(Clone, Debug, PartialEq)]
pub struct WiebeCombustion {
    /// Name.
    pub name: String,
    /// Index of the chamber.
    pub chamber: usize,
    /// Index of the fuel species.
    pub fuel: usize,
    /// Index of O₂.
    pub oxygen: usize,
    /// kg of each species produced per kg of fuel burned (negative for reactants).
    pub coefficients: Vec<f64>,
    /// Lower heating value of the fuel [J/kg], for the audit.
    pub lhv: f64,
    /// Heat added per kg of fuel burned on top of the species' heat of reaction [J/kg], so that
    /// a surrogate releases a chosen heating value (`LHV_chosen − LHV_species`); 0 normally.
    pub heat_release_adjust: f64,
    /// Ignition.
    pub ignition: Ignition,
    /// Burn law.
    pub wiebe: Wiebe,
}

impl WiebeCombustion {
    /// Fuel mass \[kg\] that can burn completely given the fuel and O₂ present: the smaller of the
    /// fuel mass and the fuel the oxygen can burn.
    pub fn burnable(&self, masses: &[f64]) -> f64 {
        let o2_per_fuel = -self.coefficients[self.oxygen];
        let by_oxygen = if o2_per_fuel > 0.0 {
            masses[self.oxygen].max(0.0) / o2_per_fuel
        } else {
            f64::INFINITY
        };
        masses[self.fuel].max(0.0).min(by_oxygen)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wiebe_completeness_matches_the_published_values() {
        // models.md §4 and §14 (check #20): a = 5 burns 99.33 % by Δt, a = 6.908 burns 99.90 % (4 digits quoted).
        let w = Wiebe::new(1e-3, 5.0, 2.0).unwrap();
        assert!((w.fraction(1e-3) - 0.9933).abs() < 5e-5);
        let w = Wiebe::new(1e-3, 6.908, 2.0).unwrap();
        assert!((w.fraction(1e-3) - 0.9990).abs() < 5e-5);
    }

    #[test]
    fn wiebe_rate_integrates_to_the_fraction() {
        // Trapezoidal integration with 20 000 steps over 3Δt: error ≪ 1e-6.
        let w = Wiebe::new(2e-3, 6.908, 2.0).unwrap();
        let n = 20_000;
        let h = 3.0 * w.duration / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            s += 0.5 * h * (w.rate(i as f64 * h) + w.rate((i + 1) as f64 * h));
        }
        assert!((s - w.fraction(3.0 * w.duration)).abs() < 1e-6);
    }
}
