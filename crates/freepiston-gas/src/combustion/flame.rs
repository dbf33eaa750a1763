//! Adiabatic flame temperature for complete combustion without dissociation.
//!
//! Reactants `y` at `(t0, p0)` burn to the products of [`complete_combustion`]. With
//! formation-inclusive properties the first law is simply
//!
//! ```text
//! constant volume:    u_products(T) = u_reactants(t0),   p = p0 · R_p T / (R_r t0)
//! constant pressure:  h_products(T) = h_reactants(t0),   p = p0
//! ```
//!
//! (Turns, *Introduction to Combustion*, §2.5). Without dissociation the temperature is an
//! upper bound: for stoichiometric propane–air from 298 K it is 2903 K at constant volume and
//! 2391 K at constant pressure (models.md §10); with dissociation the constant-volume value
//! drops to about 2800 K (models.md §10) and the constant-pressure one to about 2270 K
//! (textbook equilibrium value, Turns; not recomputed here).

use super::complete_combustion;
use crate::{GasError, Medium};

/// Which state variable the burning holds fixed (serialised as `"volume"` / `"pressure"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Constraint {
    /// Closed rigid vessel: internal energy and volume conserved.
    Volume,
    /// Open flame / constant-pressure vessel: enthalpy and pressure conserved.
    Pressure,
}

/// Result of [`adiabatic_flame_temperature`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlameResult {
    /// Adiabatic flame temperature \[K\].
    pub temperature: f64,
    /// Final pressure \[Pa\] (equal to `p0` at constant pressure).
    pub pressure: f64,
    /// Product mass fractions over the medium's species set [kg/kg].
    pub products: Vec<f64>,
}

/// Initial guess of the flame-temperature solve \[K\]; typical hydrocarbon–air flames end
/// between 2000 and 3000 K, and the safeguarded Newton iteration converges from anywhere in
/// its bracket.
const T_GUESS: f64 = 2500.0;

/// Adiabatic flame temperature of reactants `y` (mass fractions over `medium`'s species set)
/// at `t0` \[K\] and `p0` \[Pa\], burned completely (no dissociation) at constant volume or
/// pressure. Works with any [`Medium`]; with a [`crate::PerfectGas`] the heat of reaction is
/// the NASA value at `T_REF` and the temperature rise is `Q/cv` (or `Q/cp`).
///
/// Errors: [`GasError::InvalidParameter`] for a non-positive or non-finite `t0` or `p0`; those
/// of [`complete_combustion`] and of [`Medium::temperature_from_u`]/[`Medium::temperature_from_h`].
pub fn adiabatic_flame_temperature(
    medium: &dyn Medium,
    y: &[f64],
    t0: f64,
    p0: f64,
    c: Constraint,
) -> Result<FlameResult, GasError> {
    for (parameter, value, allowed) in [
        ("t0", t0, "finite and > 0 [K]"),
        ("p0", p0, "finite and > 0 [Pa]"),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(GasError::InvalidParameter {
                model: "adiabatic_flame_temperature",
                parameter,
                value,
                allowed,
            });
        }
    }
    let products = complete_combustion(medium.species_set(), y)?;
    let reactants = medium.props(y, t0);
    let (temperature, pressure) = match c {
        Constraint::Volume => {
            let t = medium.temperature_from_u(&products, reactants.u, T_GUESS)?;
            let r_p = medium.gas_constant(&products);
            (t, p0 * r_p * t / (reactants.r * t0))
        }
        Constraint::Pressure => {
            let t = medium.temperature_from_h(&products, reactants.h, T_GUESS)?;
            (t, p0)
        }
    };
    Ok(FlameResult {
        temperature,
        pressure,
        products,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        dry_air_mole_fractions, lower_heating_value, stoichiometric_air_fuel_ratio,
        IdealGasMixture, PerfectGas, SpeciesSet, P_REF, T_REF,
    };

    /// Builtin medium, the air of `air_x` (mole fractions) and the stoichiometric
    /// propane–air mixture in it.
    fn propane_air_with(air_x: &[(String, f64)]) -> (IdealGasMixture, Vec<f64>, Vec<f64>) {
        let gas = IdealGasMixture::builtin();
        let set = gas.species_set();
        let air = set.mass_fractions_from_moles(air_x).unwrap();
        let c3 = set.require("C3H8").unwrap();
        let afr = stoichiometric_air_fuel_ratio(set, c3, &air).unwrap();
        let mut mix: Vec<f64> = air.iter().map(|a| a * afr / (1.0 + afr)).collect();
        mix[c3] += 1.0 / (1.0 + afr);
        (gas, air, mix)
    }

    /// Stoichiometric propane in dry air (N2, O2, Ar, CO2; AFR 15.68).
    fn propane_air() -> (IdealGasMixture, Vec<f64>, Vec<f64>) {
        propane_air_with(&dry_air_mole_fractions())
    }

    /// "O2 + 3.76 N2" air (AFR 15.57): the air behind the numbers of models.md §10.
    fn propane_air_376() -> (IdealGasMixture, Vec<f64>, Vec<f64>) {
        propane_air_with(&[("O2".into(), 1.0), ("N2".into(), 3.76)])
    }

    #[test]
    fn gas_data_checks_of_models_md_section_10() {
        // models.md §10 values are reproduced with "O2 + 3.76 N2" air and the stoichiometric
        // mixture in it (with dry air including Ar they are not: see the next test). They are
        // quoted to 3 decimals (γ) and 0.1 J/(kg K) (R), so the tolerance is half a unit of the
        // last digit plus a little margin: 6e-4 and 0.06.
        let (gas, air, mix) = propane_air_376();
        let g_air = gas.gamma(&air, 300.0);
        assert!((g_air - 1.399).abs() < 6e-4, "γ_air(300) = {g_air}");
        // The paper's 1.398 corresponds to about 320 K.
        let g_air_320 = gas.gamma(&air, 320.0);
        assert!((g_air_320 - 1.398).abs() < 6e-4, "γ_air(320) = {g_air_320}");
        let g_mix = gas.gamma(&mix, 300.0);
        assert!((g_mix - 1.367).abs() < 6e-4, "γ_mix(300) = {g_mix}");
        let r_mix = gas.gas_constant(&mix);
        assert!((r_mix - 282.2).abs() < 0.06, "R_mix = {r_mix}");
        let products = complete_combustion(gas.species_set(), &mix).unwrap();
        let r_e = gas.gas_constant(&products);
        assert!((r_e - 293.6).abs() < 0.06, "R_e = {r_e}");
        // γ_e = 1.249 "at about 2200 K": 2200 K gives 1.2486, and 1.249 is reached at 2176 K
        // (dγ/dT ≈ −1.5e-5 /K), so ±1e-3 is ±70 K of "about".
        let g_e = gas.gamma(&products, 2200.0);
        assert!((g_e - 1.249).abs() < 1e-3, "γ_e(2200) = {g_e}");
    }

    #[test]
    fn dry_air_properties() {
        // Dry air with 0.934 % Ar is slightly "more monatomic" than O2 + 3.76 N2, so its γ at
        // 300 K is 1.4007, the textbook 1.400 (Çengel & Boles Table A-2: cp = 1.005 kJ/(kg K),
        // R = 0.2870 kJ/(kg K), k = 1.400 at 300 K; 3 digits, so ±1e-3 and ±3 J/(kg K)).
        let (gas, air, mix) = propane_air();
        let p = gas.props(&air, 300.0);
        assert!((p.gamma() - 1.400).abs() < 1e-3, "γ_air = {}", p.gamma());
        assert!((p.cp - 1005.0).abs() < 3.0, "cp_air = {}", p.cp);
        assert!((p.r - 287.0).abs() < 0.1, "R_air = {}", p.r);
        // The stoichiometric mixture and its products shift accordingly (regression values of
        // this implementation, 4 digits): γ_mix 1.3686, R_mix 281.1, R_e 292.4.
        assert!((gas.gamma(&mix, 300.0) - 1.3686).abs() < 1e-4);
        assert!((gas.gas_constant(&mix) - 281.14).abs() < 0.01);
        let products = complete_combustion(gas.species_set(), &mix).unwrap();
        assert!((gas.gas_constant(&products) - 292.44).abs() < 0.01);
    }

    #[test]
    fn propane_air_flame_temperatures() {
        // models.md §10: 2903 K (const V) and 2391 K (const P) from 298 K without
        // dissociation, with the same GRI-Mech polynomials and O2 + 3.76 N2 air. Quoted to 1 K;
        // the tolerance of 10 K asked for covers the air model: with dry air (Ar, CO2, AFR
        // 15.68) the values are 2906 K and 2393 K. Different flame temperatures with and
        // without dissociation (≈ 2800 K at constant volume) are not an issue here: both
        // computations leave it out.
        for (air, (tv, tp)) in [
            (propane_air_376(), (2903.0, 2391.0)),
            (propane_air(), (2903.0, 2391.0)),
        ] {
            let (gas, _, mix) = air;
            let v =
                adiabatic_flame_temperature(&gas, &mix, T_REF, P_REF, Constraint::Volume).unwrap();
            let p = adiabatic_flame_temperature(&gas, &mix, T_REF, P_REF, Constraint::Pressure)
                .unwrap();
            assert!((v.temperature - tv).abs() < 10.0, "T_v = {}", v.temperature);
            assert!((p.temperature - tp).abs() < 10.0, "T_p = {}", p.temperature);
            assert_eq!(p.pressure, P_REF);
            // Ideal-gas law for the rigid vessel: p/p0 = (R_p T)/(R_r T0) ≈ 10.1.
            let ratio = v.pressure / P_REF;
            let expected =
                gas.gas_constant(&v.products) * v.temperature / (gas.gas_constant(&mix) * T_REF);
            assert!((ratio - expected).abs() < 1e-12 * expected && ratio > 10.0 && ratio < 10.2);
            // Energy is conserved to the solver's tolerance (1e-10 relative in T).
            let du = gas.u(&v.products, v.temperature) - gas.u(&mix, T_REF);
            assert!(du.abs() < 1e-8 * gas.cv(&v.products, v.temperature) * v.temperature);
            let dh = gas.h(&p.products, p.temperature) - gas.h(&mix, T_REF);
            assert!(dh.abs() < 1e-8 * gas.cp(&p.products, p.temperature) * p.temperature);
        }
    }

    #[test]
    fn perfect_gas_flame_rise_is_heat_of_reaction_over_cv() {
        // Constant γ: ΔT = Y_fuel · LHV / cv exactly (the cp(T − T_REF) terms cancel), up to
        // the solver's round-off.
        let (_, air, mix) = propane_air();
        let set = SpeciesSet::builtin();
        let pg = PerfectGas::fitted(set.clone(), &air, 300.0).unwrap();
        let c3 = set.require("C3H8").unwrap();
        let lhv = lower_heating_value(&set, c3).unwrap();
        let v = adiabatic_flame_temperature(&pg, &mix, T_REF, P_REF, Constraint::Volume).unwrap();
        let expected = T_REF + mix[c3] * lhv / pg.constant_cv();
        assert!(
            (v.temperature - expected).abs() < 1e-6,
            "{} vs {expected}",
            v.temperature
        );
        let p = adiabatic_flame_temperature(&pg, &mix, T_REF, P_REF, Constraint::Pressure).unwrap();
        let expected = T_REF + mix[c3] * lhv / pg.constant_cp();
        assert!((p.temperature - expected).abs() < 1e-6);
    }

    #[test]
    fn constraint_reads_from_scenario_text() {
        let c: Constraint = serde_yaml_ng::from_str("volume").unwrap();
        assert_eq!(c, Constraint::Volume);
        let c: Constraint = serde_yaml_ng::from_str("pressure").unwrap();
        assert_eq!(c, Constraint::Pressure);
        assert!(serde_yaml_ng::from_str::<Constraint>("entropy").is_err());
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let (gas, _, mix) = propane_air();
        assert!(matches!(
            adiabatic_flame_temperature(&gas, &mix, -1.0, P_REF, Constraint::Volume),
            Err(GasError::InvalidParameter {
                parameter: "t0",
                ..
            })
        ));
        assert!(matches!(
            adiabatic_flame_temperature(&gas, &mix, 300.0, f64::NAN, Constraint::Pressure),
            Err(GasError::InvalidParameter {
                parameter: "p0",
                ..
            })
        ));
        assert!(matches!(
            adiabatic_flame_temperature(&gas, &mix[..2], 300.0, P_REF, Constraint::Pressure),
            Err(GasError::LengthMismatch { .. })
        ));
    }
}
