//! Performance estimate of the miniature HCCI free-piston engine compressor.
//!
//! Source: Tian, Kittelson & Durfee, "Miniature HCCI Free-Piston Engine Compressor for Orthosis
//! Application", SAE 2009-32-0176 (\[T\]), following Aichlmayr (2002) with Taylor's scavenging
//! model; corrected forms from `models.md` §1 (performance), §9 (stored energy) and §11
//! (design-point frequency budget).
//!
//! **Performance (corrected, `models.md` §1).** The OCR'd "1/3" above `π/4` is an exponent:
//!
//! ```text
//! P = ρ_i S N (π/4)^(1/3) [ (r−1) V_t/(r R) ]^(2/3) F_S Φ e_c η_fc,i η_m η_ch     [W]
//!   = ρ_i N V_d F_S Φ e_c η_fc,i η_m η_ch
//! ```
//!
//! because `V_d = (r−1) V_t/r = (π/4) B² S` and `S = R B` (`R` is the stroke/bore aspect
//! ratio). Without the exponent the estimate is 14.9 % low. `N` is cycles per second (two-stroke:
//! one cycle per revolution, `N = rpm/60`).
//!
//! SI units throughout (kg/m³, m, Hz, J/kg, W, Pa, K).

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_greater, AnalysisError};

/// Aichlmayr's delivery ratio `Λ = (r − 1)/(2 r)` [-] for compression ratio `r` [-].
///
/// Half the displaced volume referenced to the total volume; `Λ < 0.5` for every `r`. As given
/// in \[T\]; it could not be checked against Aichlmayr's thesis (`models.md` §1), so it is a
/// plain function that callers may replace.
pub fn delivery_ratio_aichlmayr(r: f64) -> f64 {
    (r - 1.0) / (2.0 * r)
}

/// Taylor's charging efficiency `η_ch = (1 + Λ − e^(−Λ))/2` [-] for delivery ratio `Λ` [-].
///
/// The arithmetic mean of perfect displacement (`η = Λ`, valid for `Λ ≤ 1`) and perfect mixing
/// (`η = 1 − e^(−Λ)`) scavenging, as printed in \[T\] (`models.md` §1).
pub fn charging_efficiency_taylor(delivery_ratio: f64) -> f64 {
    (1.0 + delivery_ratio - (-delivery_ratio).exp()) / 2.0
}

/// Inputs of the Aichlmayr/Tian performance estimate (`models.md` §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerformanceInputs {
    /// Inlet (ambient) air density `ρ_i` [kg/m³].
    pub inlet_density: f64,
    /// Cylinder bore `B` \[m\].
    pub bore: f64,
    /// Stroke/bore aspect ratio `R = S/B` [-] (\[T\] Fig. 3 uses 1).
    pub aspect_ratio: f64,
    /// Cycle frequency `N` \[Hz\] (cycles per second; rpm/60 for a two-stroke).
    pub frequency: f64,
    /// Geometric compression ratio `r = V_t/V_clearance` [-].
    pub compression_ratio: f64,
    /// Stoichiometric fuel/air mass ratio `F_S` [-] (1/14.8 for kerosene).
    pub fuel_air_ratio_stoich: f64,
    /// Equivalence ratio `Φ` [-].
    pub equivalence_ratio: f64,
    /// Fuel lower heating value `e_c` [J/kg].
    pub lhv: f64,
    /// Indicated fuel-conversion efficiency `η_fc,i` [-] (\[T\]: 0.244).
    pub eta_indicated: f64,
    /// Mechanical efficiency `η_m` [-].
    pub eta_mechanical: f64,
}

/// Result of [`PerformanceInputs::indicated_power`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerformanceEstimate {
    /// Engine power `P` (indicated power × η_m) \[W\].
    pub power: f64,
    /// Chemical power of the trapped fuel, `ρ_i N V_d F_S Φ e_c η_ch` \[W\]
    /// (= `power/(η_fc,i η_m)`).
    pub fuel_power: f64,
    /// Displacement `V_d = (π/4) B² S` \[m³\].
    pub displacement: f64,
    /// Delivery ratio `Λ` [-] ([`delivery_ratio_aichlmayr`]).
    pub delivery_ratio: f64,
    /// Charging efficiency `η_ch` [-] ([`charging_efficiency_taylor`]).
    pub charging_efficiency: f64,
}

impl PerformanceInputs {
    const MODEL: &'static str = "PerformanceInputs";

    /// \[T\]'s design point (`models.md` §1): B = 7 mm, R = 1, 20 000 rpm (333.3 Hz), ρ_i =
    /// 1.184 kg/m³, kerosene (F_S = 1/14.8, e_c = 43.1 MJ/kg), Φ = 1, η_fc,i = 0.244, η_m = 1,
    /// with the given compression ratio.
    pub fn tian_design_point(compression_ratio: f64) -> Self {
        Self {
            inlet_density: 1.184,
            bore: 7e-3,
            aspect_ratio: 1.0,
            frequency: 20_000.0 / 60.0,
            compression_ratio,
            fuel_air_ratio_stoich: 1.0 / 14.8,
            equivalence_ratio: 1.0,
            lhv: 43.1e6,
            eta_indicated: 0.244,
            eta_mechanical: 1.0,
        }
    }

    /// Checks that every field is finite, that the density, bore, aspect ratio, frequency,
    /// fuel/air ratio, equivalence ratio, LHV and efficiencies are positive, that the
    /// efficiencies are at most 1, and that `compression_ratio > 1`.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let m = Self::MODEL;
        let positive: [(&'static str, f64, &'static str); 9] = [
            ("inlet_density", self.inlet_density, "kg/m^3"),
            ("bore", self.bore, "m"),
            ("aspect_ratio", self.aspect_ratio, "-"),
            ("frequency", self.frequency, "Hz"),
            ("fuel_air_ratio_stoich", self.fuel_air_ratio_stoich, "-"),
            ("equivalence_ratio", self.equivalence_ratio, "-"),
            ("lhv", self.lhv, "J/kg"),
            ("eta_indicated", self.eta_indicated, "-"),
            ("eta_mechanical", self.eta_mechanical, "-"),
        ];
        check_finite(m, "compression_ratio", self.compression_ratio)?;
        for (name, value, unit) in positive {
            check_greater(m, name, value, unit, 0.0, || format!("> 0 {unit}"))?;
        }
        check_greater(
            m,
            "compression_ratio",
            self.compression_ratio,
            "-",
            1.0,
            || "> 1".into(),
        )?;
        for (name, value) in [
            ("eta_indicated", self.eta_indicated),
            ("eta_mechanical", self.eta_mechanical),
        ] {
            if value > 1.0 {
                return Err(AnalysisError::OutOfRange {
                    model: m,
                    parameter: name,
                    value,
                    unit: "-",
                    allowed: "0 < value <= 1".into(),
                });
            }
        }
        Ok(())
    }

    /// Stroke `S = R B` \[m\].
    pub fn stroke(&self) -> f64 {
        self.aspect_ratio * self.bore
    }

    /// Displacement `V_d = (π/4) B² S` \[m³\].
    pub fn displacement(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 * self.bore * self.bore * self.stroke()
    }

    /// Total cylinder volume `V_t = r V_d/(r − 1)` \[m³\].
    pub fn total_volume(&self) -> f64 {
        let r = self.compression_ratio;
        r * self.displacement() / (r - 1.0)
    }

    /// The corrected Aichlmayr/Tian power estimate (`models.md` §1), evaluated in \[T\]'s form
    ///
    /// ```text
    /// P = ρ_i S N (π/4)^(1/3) [ (r−1) V_t/(r R) ]^(2/3) F_S Φ e_c η_fc,i η_m η_ch     [W]
    /// ```
    ///
    /// with `S = R B`, `V_t = r V_d/(r−1)`, `Λ` from [`delivery_ratio_aichlmayr`] and `η_ch`
    /// from [`charging_efficiency_taylor`]. Identical to `ρ_i N V_d F_S Φ e_c η_fc,i η_m η_ch`.
    /// No validation (call [`Self::validate`] first for user input); bad input gives NaN.
    pub fn indicated_power(&self) -> PerformanceEstimate {
        let r = self.compression_ratio;
        let delivery_ratio = delivery_ratio_aichlmayr(r);
        let charging_efficiency = charging_efficiency_taylor(delivery_ratio);
        let s = self.stroke();
        let geometric = std::f64::consts::FRAC_PI_4.powf(1.0 / 3.0)
            * ((r - 1.0) * self.total_volume() / (r * self.aspect_ratio)).powf(2.0 / 3.0);
        let fuel_power = self.inlet_density
            * s
            * self.frequency
            * geometric
            * self.fuel_air_ratio_stoich
            * self.equivalence_ratio
            * self.lhv
            * charging_efficiency;
        PerformanceEstimate {
            power: fuel_power * self.eta_indicated * self.eta_mechanical,
            fuel_power,
            displacement: self.displacement(),
            delivery_ratio,
            charging_efficiency,
        }
    }
}

/// Bore that gives `target_power` \[W\] at `frequency` \[Hz\] and compression ratio `r` [-], the
/// other inputs taken from `base` (its `bore`, `frequency` and `compression_ratio` are
/// ignored) \[m\]. For the speed/compression-ratio/bore map of \[T\] Fig. 3.
///
/// At fixed aspect ratio `P = ρ_i N (π/4) R B³ F_S Φ e_c η_fc,i η_m η_ch(r)`, so
///
/// ```text
/// B = [ P / (ρ_i N (π/4) R F_S Φ e_c η_fc,i η_m η_ch(r)) ]^(1/3)
/// ```
///
/// ≈ 6.95 mm for 30 W at 20 000 rpm and r = 10 with \[T\]'s inputs.
pub fn bore_for_power(target_power: f64, frequency: f64, r: f64, base: &PerformanceInputs) -> f64 {
    let eta_ch = charging_efficiency_taylor(delivery_ratio_aichlmayr(r));
    let per_b3 = base.inlet_density
        * frequency
        * std::f64::consts::FRAC_PI_4
        * base.aspect_ratio
        * base.fuel_air_ratio_stoich
        * base.equivalence_ratio
        * base.lhv
        * base.eta_indicated
        * base.eta_mechanical
        * eta_ch;
    (target_power / per_b3).cbrt()
}

// ---- stored energy of compressed air (models.md §9) -------------------------------------------

/// Which measure of "energy stored in compressed air" an efficiency uses (`models.md` §9).
///
/// \[T\] says its formula is "similar to Barth et al." but it is a different quantity; keep both
/// selectable and report which one an efficiency uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StoredEnergyMetric {
    /// \[T\]: `(p − p_a)/p · m R T_a = (p − p_a) V` ([`stored_energy_tian`]).
    Tian,
    /// \[R\] Eq. 5 on a mass: `m R T_a/(γ−1) [1 − (p_a/p)^((γ−1)/γ)]`
    /// ([`stored_energy_riofrio`]).
    Riofrio,
    /// Isothermal exergy `m R T_a [ln(p/p_a) − 1 + p_a/p]` ([`isothermal_exergy`]).
    IsothermalExergy,
    /// Adiabatic expansion work net of the atmosphere ([`adiabatic_useful_work`]).
    AdiabaticUseful,
    /// Open-system (flow) adiabatic work, γ × Eq. 5 ([`open_system_adiabatic_work`]).
    OpenSystemAdiabatic,
}

impl StoredEnergyMetric {
    /// Energy \[J\] of mass `m` \[kg\] of gas at `p` \[Pa\] cooled to `t_a` \[K\], with gas constant
    /// `r` [J/(kg K)], ambient pressure `p_a` \[Pa\] and ratio of specific heats `gamma` [-]
    /// (ignored by the metrics that do not use it).
    pub fn energy(self, p: f64, m: f64, r: f64, t_a: f64, p_a: f64, gamma: f64) -> f64 {
        match self {
            Self::Tian => stored_energy_tian(p, m, r, t_a, p_a),
            Self::Riofrio => stored_energy_riofrio(p, m, r, t_a, p_a, gamma),
            Self::IsothermalExergy => isothermal_exergy(p, m, r, t_a, p_a),
            Self::AdiabaticUseful => adiabatic_useful_work(p, m, r, t_a, p_a, gamma),
            Self::OpenSystemAdiabatic => open_system_adiabatic_work(p, m, r, t_a, p_a, gamma),
        }
    }
}

/// \[T\]'s stored energy `E_T = (p − p_a)/p · m R T_a` \[J\]: the isobaric work `(p − p_a) V` of
/// mass `m` \[kg\] at `p` \[Pa\] and `t_a` \[K\] in a "non-expansive" actuator. `r` [J/(kg K)],
/// `p_a` \[Pa\]. 71.5 J per gram of air at 653 kPa, 295 K.
pub fn stored_energy_tian(p: f64, m: f64, r: f64, t_a: f64, p_a: f64) -> f64 {
    (p - p_a) / p * m * r * t_a
}

/// \[R\] Eq. 5 written for a mass: gross closed-system adiabatic expansion work of mass `m` \[kg\]
/// at `p` \[Pa\], `t_a` \[K\] down to `p_a` (no `−p_a ΔV` term) \[J\]:
///
/// ```text
/// E_R = m R T_a/(γ−1) · [1 − (p_a/p)^((γ−1)/γ)]
/// ```
///
/// Same as [`crate::riofrio_barth::stored_energy`] with `V = m R T_a/p`. 87.6 J per gram of
/// air at 653 kPa, 295 K (γ = 1.398).
pub fn stored_energy_riofrio(p: f64, m: f64, r: f64, t_a: f64, p_a: f64, gamma: f64) -> f64 {
    m * r * t_a / (gamma - 1.0) * (1.0 - (p_a / p).powf((gamma - 1.0) / gamma))
}

/// Isothermal exergy of mass `m` \[kg\] at `p` \[Pa\] and ambient temperature `t_a` \[K\] relative to
/// `p_a` \[Pa\]: `X = m R T_a [ln(p/p_a) − 1 + p_a/p]` \[J\]. 86.2 J per gram at 653 kPa, 295 K.
pub fn isothermal_exergy(p: f64, m: f64, r: f64, t_a: f64, p_a: f64) -> f64 {
    m * r * t_a * ((p / p_a).ln() - 1.0 + p_a / p)
}

/// Adiabatic expansion work down to `p_a` net of the work done against the atmosphere,
/// `E_R − p_a (V_f − V)` with `V = m R T_a/p`, `V_f = V (p/p_a)^(1/γ)` \[J\]. 50.9 J per gram at
/// 653 kPa, 295 K (γ = 1.398).
pub fn adiabatic_useful_work(p: f64, m: f64, r: f64, t_a: f64, p_a: f64, gamma: f64) -> f64 {
    let v = m * r * t_a / p;
    let v_f = v * (p / p_a).powf(1.0 / gamma);
    stored_energy_riofrio(p, m, r, t_a, p_a, gamma) - p_a * (v_f - v)
}

/// Open-system (steady-flow) adiabatic work of mass `m` expanding from `p` to `p_a`,
/// `γ/(γ−1) m R T_a [1 − (p_a/p)^((γ−1)/γ)] = γ E_R` \[J\]. 122.5 J per gram at 653 kPa, 295 K.
pub fn open_system_adiabatic_work(p: f64, m: f64, r: f64, t_a: f64, p_a: f64, gamma: f64) -> f64 {
    gamma * stored_energy_riofrio(p, m, r, t_a, p_a, gamma)
}

// ---- design-point frequency and energy budget (models.md §11) ---------------------------------

/// Natural frequency of a spring–mass system, `f₀ = √(k/m)/(2π)` \[Hz\]; `stiffness` [N/m],
/// `mass` \[kg\]. \[T\]'s 1800 N/m spring and 5 g piston: 95.49 Hz.
pub fn spring_mass_frequency(stiffness: f64, mass: f64) -> f64 {
    (stiffness / mass).sqrt() / std::f64::consts::TAU
}

/// Effective stiffness a mass needs to oscillate at `frequency`, `k = m (2π f)²` [N/m].
/// 17 765 N/m for 5 g at 300 Hz.
pub fn stiffness_for_frequency(mass: f64, frequency: f64) -> f64 {
    let w = std::f64::consts::TAU * frequency;
    mass * w * w
}

/// Linearised adiabatic gas-spring stiffness of a chamber, `k_gas = γ p A²/V` [N/m]; `gamma`
/// [-], `p` \[Pa\], `area` piston area \[m²\], `volume` chamber volume \[m³\].
pub fn gas_spring_stiffness(gamma: f64, p: f64, area: f64, volume: f64) -> f64 {
    gamma * p * area * area / volume
}

/// Energy per cycle of a power at a cycle frequency, `P/f` \[J\]. 30 W at 300 Hz: 0.100 J.
pub fn energy_per_cycle(power: f64, frequency: f64) -> f64 {
    power / frequency
}

/// Stored pneumatic power implied by an indicated power and the overall/indicated
/// efficiencies, `P_ind η_overall/η_indicated` \[W\]: 30 W × 0.059/0.244 = 7.3 W for \[T\].
pub fn stored_air_power(indicated_power: f64, eta_overall: f64, eta_indicated: f64) -> f64 {
    indicated_power * eta_overall / eta_indicated
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn scavenging_functions() {
        // models.md §1 table: Λ and η_ch printed to 1e-3 → ±5e-4 (inclusive: Λ(8) = 0.4375
        // exactly, printed 0.438 by round-half-up; the 1e-12 absorbs the binary representation).
        for (r, lam, eta) in [
            (8.0, 0.438, 0.396),
            (10.0, 0.450, 0.406),
            (15.0, 0.467, 0.420),
        ] {
            let l = delivery_ratio_aichlmayr(r);
            assert!((l - lam).abs() <= 5e-4 + 1e-12, "{l}");
            assert!((charging_efficiency_taylor(l) - eta).abs() <= 5e-4 + 1e-12);
        }
        // Limits: Λ → 1/2 as r → ∞; η_ch(0) = 0; η_ch lies between mixing and displacement.
        assert!(delivery_ratio_aichlmayr(1e12) < 0.5);
        assert_eq!(charging_efficiency_taylor(0.0), 0.0);
        let l = 0.45;
        let eta = charging_efficiency_taylor(l);
        assert!(1.0 - (-l).exp() < eta && eta < l);
    }

    #[test]
    fn corrected_formula_equals_rho_n_vd_form() {
        // Round-off only: a few powf/mul on both sides, ~1e-15; 1e-12 would still catch the
        // missing (π/4)^(1/3) exponent (a factor 0.851).
        for r in [8.0, 10.0, 15.0, 20.0] {
            for (bore, aspect) in [(7e-3, 1.0), (3e-3, 1.5), (12.5e-3, 0.8)] {
                let inp = PerformanceInputs {
                    bore,
                    aspect_ratio: aspect,
                    ..PerformanceInputs::tian_design_point(r)
                };
                inp.validate().unwrap();
                let est = inp.indicated_power();
                let direct = inp.inlet_density
                    * inp.frequency
                    * inp.displacement()
                    * inp.fuel_air_ratio_stoich
                    * inp.equivalence_ratio
                    * inp.lhv
                    * inp.eta_indicated
                    * inp.eta_mechanical
                    * est.charging_efficiency;
                assert!(rel(est.power, direct) < 1e-12, "{} vs {direct}", est.power);
                assert!(rel(est.fuel_power * inp.eta_indicated, est.power) < 1e-12);
                // V_d = (r−1) V_t / r.
                assert!(rel((r - 1.0) * inp.total_volume() / r, est.displacement) < 1e-12);
            }
        }
    }

    #[test]
    fn reproduces_models_md_section1_table() {
        // r → (P_ind, fuel power) [W]; brief's tolerance 0.2 W (the table is printed to 0.1 W,
        // so ±0.05 W would also pass: computed 29.91/122.59, 30.69/125.76, 31.71/129.98).
        let vd = PerformanceInputs::tian_design_point(10.0).displacement();
        assert!((vd - 0.2694e-6).abs() < 0.00005e-6, "{vd}"); // 0.2694 cm³ ± half a digit
        for (r, p, pf) in [(8.0, 29.9, 122.6), (10.0, 30.7, 125.8), (15.0, 31.7, 130.0)] {
            let est = PerformanceInputs::tian_design_point(r).indicated_power();
            assert!((est.power - p).abs() < 0.2, "r = {r}: {}", est.power);
            assert!(
                (est.fuel_power - pf).abs() < 0.2,
                "r = {r}: {}",
                est.fuel_power
            );
        }
        // Without the exponent (π/4 in place of (π/4)^(1/3)) the estimate is a factor
        // (π/4)^(2/3) = 0.851 low.
        let f = std::f64::consts::FRAC_PI_4.powf(2.0 / 3.0);
        assert!((f - 0.851).abs() < 5e-4);
    }

    #[test]
    fn bore_for_power_inverts_the_estimate() {
        // Round trip: P ∝ B³ exactly, so only round-off (1e-12).
        let base = PerformanceInputs::tian_design_point(10.0);
        for (bore, f, r) in [(7e-3, 333.3, 10.0), (3e-3, 800.0, 15.0), (20e-3, 50.0, 8.0)] {
            let inp = PerformanceInputs {
                bore,
                frequency: f,
                compression_ratio: r,
                ..base.clone()
            };
            let p = inp.indicated_power().power;
            assert!(rel(bore_for_power(p, f, r, &base), bore) < 1e-12);
        }
        // [T]: 30 W at 20 000 rpm ↔ a bore of "about 7 mm" (6.95 mm at r = 10, ±0.05 mm).
        let b = bore_for_power(30.0, 20_000.0 / 60.0, 10.0, &base);
        assert!((b - 6.95e-3).abs() < 0.05e-3, "{b}");
        // Bigger and slower, or smaller and faster (Fig. 3): B ∝ N^(−1/3).
        let b_slow = bore_for_power(30.0, 20_000.0 / 60.0 / 8.0, 10.0, &base);
        assert!(rel(b_slow, 2.0 * b) < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let mut inp = PerformanceInputs::tian_design_point(10.0);
        inp.compression_ratio = 1.0;
        match inp.validate() {
            Err(AnalysisError::OutOfRange { parameter, .. }) => {
                assert_eq!(parameter, "compression_ratio")
            }
            other => panic!("{other:?}"),
        }
        let mut inp = PerformanceInputs::tian_design_point(10.0);
        inp.bore = f64::NAN;
        let err = inp.validate().unwrap_err();
        assert!(err.to_string().contains("`bore`"), "{err}");
        let mut inp = PerformanceInputs::tian_design_point(10.0);
        inp.eta_indicated = 1.5;
        assert!(inp
            .validate()
            .unwrap_err()
            .to_string()
            .contains("eta_indicated"));
    }

    #[test]
    fn stored_energy_per_gram_table() {
        // models.md §9, per gram of air at 295 K, p_a = 101.325 kPa. The table does not state
        // R or γ; R = 287.05 J/(kg K) and γ = 1.398 ([R]'s value) reproduce 13 of its 15
        // entries to the printed 0.1 J, and the other two (37.45 → "37.5", 122.45 → "122.5",
        // rounding ties) within 0.054 J. Tolerance: half the printed digit (0.05 J) plus
        // 0.01 J for that unstated-constant slack.
        let (m, r, t, pa, g) = (1e-3, 287.05, 295.0, 101.325e3, 1.398);
        let table = [
            (200e3, [41.8, 37.5, 15.8, 10.6, 52.4]),
            (653e3, [71.5, 87.6, 86.2, 50.9, 122.5]),
            (1000e3, [76.1, 101.9, 117.8, 66.3, 142.4]),
        ];
        let metrics = [
            StoredEnergyMetric::Tian,
            StoredEnergyMetric::Riofrio,
            StoredEnergyMetric::IsothermalExergy,
            StoredEnergyMetric::AdiabaticUseful,
            StoredEnergyMetric::OpenSystemAdiabatic,
        ];
        for (p, row) in table {
            for (metric, expected) in metrics.iter().zip(row) {
                let got = metric.energy(p, m, r, t, pa, g);
                assert!((got - expected).abs() < 0.06, "{metric:?} at {p}: {got}");
            }
        }
    }

    #[test]
    fn stored_energy_identities() {
        let (p, m, r, t, pa, g) = (653e3, 2e-3, 287.0, 295.0, 101.325e3, 1.4);
        let v = m * r * t / p;
        // Tian's measure is (p − p_a) V; Eq. 5 on the mass equals Eq. 5 on its volume.
        assert!(rel(stored_energy_tian(p, m, r, t, pa), (p - pa) * v) < 1e-12);
        let eq5 = crate::riofrio_barth::stored_energy(p, v, pa, g);
        assert!(rel(stored_energy_riofrio(p, m, r, t, pa, g), eq5) < 1e-12);
        assert!(
            rel(
                crate::riofrio_barth::tian_stored_energy(p, m, r, t, pa),
                (p - pa) * v
            ) < 1e-12
        );
        // All measures vanish at ambient pressure.
        for metric in [
            StoredEnergyMetric::Tian,
            StoredEnergyMetric::Riofrio,
            StoredEnergyMetric::IsothermalExergy,
            StoredEnergyMetric::AdiabaticUseful,
            StoredEnergyMetric::OpenSystemAdiabatic,
        ] {
            assert!(metric.energy(pa, m, r, t, pa, g).abs() < 1e-12);
        }
    }

    #[test]
    fn section11_frequency_budget() {
        // f₀ = 95.49 Hz (±0.005); k for 300 Hz 17 765 N/m and 333 Hz 21 900 N/m (±0.5 / ±50,
        // half the printed digit; 21 932 rounds to "21 900" at three figures).
        assert!((spring_mass_frequency(1800.0, 0.005) - 95.49).abs() < 0.005);
        assert!((stiffness_for_frequency(0.005, 300.0) - 17_765.0).abs() < 0.5);
        assert!((stiffness_for_frequency(0.005, 20_000.0 / 60.0) - 21_900.0).abs() < 50.0);
        // Round trip.
        let k = stiffness_for_frequency(0.005, 300.0);
        assert!(rel(spring_mass_frequency(k, 0.005), 300.0) < 1e-12);
        // Budget: 0.100 J/cycle, fuel 0.41 J/cycle (≈ 9.5 µg kerosene), stored air 7.3 W.
        assert!((energy_per_cycle(30.0, 300.0) - 0.100).abs() < 5e-4);
        let fuel = energy_per_cycle(30.0 / 0.244, 300.0);
        assert!((fuel - 0.41).abs() < 5e-3);
        assert!((fuel / 43.1e6 - 9.5e-9).abs() < 0.05e-9);
        assert!((stored_air_power(30.0, 0.059, 0.244) - 7.3).abs() < 0.05);
    }

    #[test]
    fn section11_gas_spring_stiffness() {
        // B = 7 mm, r = 15, adiabatic compression from 101.325 kPa at BDC. models.md quotes
        // 0.7 / 3.1 / 15.7 / 408 kN/m at BDC / mid-stroke / 1.5 mm from TDC / TDC; those
        // numbers are reproduced with γ = 1.35 (γ = 1.4 gives 483 kN/m at TDC). Tolerance:
        // 1 % (the printed values have 2–3 figures).
        let inp = PerformanceInputs::tian_design_point(15.0);
        let area = std::f64::consts::FRAC_PI_4 * inp.bore * inp.bore;
        let (vt, vd) = (inp.total_volume(), inp.displacement());
        let vc = vt - vd;
        let g = 1.35;
        let k_at = |v: f64| gas_spring_stiffness(g, 101.325e3 * (vt / v).powf(g), area, v);
        for (v, expected) in [
            (vt, 0.7e3),
            (vc + vd / 2.0, 3.1e3),
            (vc + area * 1.5e-3, 15.7e3),
            (vc, 408e3),
        ] {
            let k = k_at(v);
            let tol = if expected < 1e3 {
                0.05e3
            } else {
                0.01 * expected
            };
            assert!((k - expected).abs() < tol, "V = {v}: {k}");
        }
    }
}
