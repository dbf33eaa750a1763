//! The `units:` block of a Cantera YAML file and conversion of rate parameters to SI.
//!
//! Cantera's defaults are `length: m`, `quantity: kmol`, `time: s`, `energy: J`,
//! `pressure: Pa`, and `activation-energy: energy/quantity`. Inside this crate everything is SI
//! with moles: concentrations in mol/m³, rate constants in (mol/m³)^(1−n)/s for a rate law of
//! total concentration order `n`, activation energies as `E_a/R_u` in K, pressures in Pa.
//!
//! ```text
//! c_SI = c_file · q/L³                          (q: mol per quantity unit, L: m per length unit)
//! k_SI = k_file · (q/L³)^(1−n) / τ              (τ: s per time unit)
//! ```

use serde_yaml_ng::Value;

use crate::KineticsError;

/// Length units understood, for messages.
const LENGTHS: &str = "m, cm, mm, dm, km";
/// Quantity units understood.
const QUANTITIES: &str = "mol, kmol, gmol, molec";
/// Time units understood.
const TIMES: &str = "s, ms, us, ns, min, h";
/// Energy-per-quantity and temperature units for activation energies.
const ACTIVATION: &str =
    "J/mol, kJ/mol, J/kmol, kJ/kmol, cal/mol, kcal/mol, cal/kmol, kcal/kmol, erg/mol, eV, K";
/// Pressure units understood.
const PRESSURES: &str = "Pa, kPa, MPa, bar, atm, dyn/cm^2, torr";
/// Energy units understood.
const ENERGIES: &str = "J, kJ, cal, kcal, erg, eV";

/// Avogadro's number [1/mol] (exact since 2019).
const AVOGADRO: f64 = 6.02214076e23;
/// Elementary charge [C] (exact since 2019), for eV.
const ELEMENTARY_CHARGE: f64 = 1.602176634e-19;

/// The unit system of one input file, as SI factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitSystem {
    /// Metres per length unit.
    pub length: f64,
    /// Moles per quantity unit.
    pub quantity: f64,
    /// Seconds per time unit.
    pub time: f64,
    /// Kelvin of `E_a/R_u` per activation-energy unit.
    pub activation_energy: f64,
    /// Pascal per pressure unit.
    pub pressure: f64,
}

impl Default for UnitSystem {
    /// Cantera's defaults: m, kmol, s, J/kmol, Pa.
    fn default() -> Self {
        UnitSystem {
            length: 1.0,
            quantity: 1000.0,
            time: 1.0,
            activation_energy: 1.0 / (1000.0 * freepiston_gas::R_U),
            pressure: 1.0,
        }
    }
}

fn unsupported(field: &str, value: &str, supported: &'static str) -> KineticsError {
    KineticsError::UnsupportedUnit {
        field: field.to_string(),
        value: value.to_string(),
        supported,
    }
}

fn length_factor(u: &str) -> Option<f64> {
    Some(match u {
        "m" => 1.0,
        "cm" => 0.01,
        "mm" => 1e-3,
        "dm" => 0.1,
        "km" => 1e3,
        _ => return None,
    })
}

fn quantity_factor(u: &str) -> Option<f64> {
    Some(match u {
        "mol" | "gmol" => 1.0,
        "kmol" => 1000.0,
        "molec" => 1.0 / AVOGADRO,
        _ => return None,
    })
}

fn time_factor(u: &str) -> Option<f64> {
    Some(match u {
        "s" => 1.0,
        "ms" => 1e-3,
        "us" => 1e-6,
        "ns" => 1e-9,
        "min" => 60.0,
        "h" | "hr" => 3600.0,
        _ => return None,
    })
}

/// Joules per energy unit.
fn energy_factor(u: &str) -> Option<f64> {
    Some(match u {
        "J" => 1.0,
        "kJ" => 1e3,
        "cal" => 4.184,
        "kcal" => 4184.0,
        "erg" => 1e-7,
        "eV" => ELEMENTARY_CHARGE,
        _ => return None,
    })
}

fn pressure_factor(u: &str) -> Option<f64> {
    Some(match u {
        "Pa" => 1.0,
        "kPa" => 1e3,
        "MPa" => 1e6,
        "bar" => 1e5,
        "atm" => 101_325.0,
        "dyn/cm^2" => 0.1,
        "torr" => 101_325.0 / 760.0,
        _ => return None,
    })
}

/// Kelvin of `E/R_u` per unit of an activation energy written as `u` (energy/quantity, energy
/// per particle such as `eV`, or a temperature `K`), with the file's quantity unit `q` [mol]
/// for units without their own quantity.
fn activation_factor(u: &str, q: f64) -> Option<f64> {
    let u = u.trim();
    if u == "K" {
        return Some(1.0);
    }
    if u == "eV" {
        return Some(ELEMENTARY_CHARGE * AVOGADRO / freepiston_gas::R_U);
    }
    if let Some((e, n)) = u.split_once('/') {
        let e = energy_factor(e.trim())?;
        let n = quantity_factor(n.trim())?;
        return Some(e / n / freepiston_gas::R_U);
    }
    // a bare energy unit: per the file's quantity unit
    energy_factor(u).map(|e| e / q / freepiston_gas::R_U)
}

impl UnitSystem {
    /// Read a `units:` mapping (missing keys keep Cantera's defaults).
    ///
    /// Errors: [`KineticsError::UnsupportedUnit`] naming the key and listing what is known.
    pub fn from_yaml(v: Option<&Value>) -> Result<UnitSystem, KineticsError> {
        let mut u = UnitSystem::default();
        let Some(v) = v else {
            return Ok(u);
        };
        let Some(map) = v.as_mapping() else {
            return Err(KineticsError::Yaml {
                message: "`units` must be a mapping such as {length: cm, quantity: mol}".into(),
            });
        };
        let get = |k: &str| map.get(k).and_then(|v| v.as_str()).map(str::trim);
        let mut energy = 1.0;
        if let Some(s) = get("length") {
            u.length = length_factor(s).ok_or_else(|| unsupported("length", s, LENGTHS))?;
        }
        if let Some(s) = get("quantity") {
            u.quantity =
                quantity_factor(s).ok_or_else(|| unsupported("quantity", s, QUANTITIES))?;
        }
        if let Some(s) = get("time") {
            u.time = time_factor(s).ok_or_else(|| unsupported("time", s, TIMES))?;
        }
        if let Some(s) = get("energy") {
            energy = energy_factor(s).ok_or_else(|| unsupported("energy", s, ENERGIES))?;
        }
        if let Some(s) = get("pressure") {
            u.pressure = pressure_factor(s).ok_or_else(|| unsupported("pressure", s, PRESSURES))?;
        }
        u.activation_energy = energy / u.quantity / freepiston_gas::R_U;
        if let Some(s) = get("activation-energy") {
            u.activation_energy = activation_factor(s, u.quantity)
                .ok_or_else(|| unsupported("activation-energy", s, ACTIVATION))?;
        }
        for (k, _) in map {
            let k = k.as_str().unwrap_or("");
            if !matches!(
                k,
                "length"
                    | "quantity"
                    | "time"
                    | "energy"
                    | "pressure"
                    | "activation-energy"
                    | "mass"
                    | "temperature"
            ) {
                return Err(unsupported(
                    k,
                    "",
                    "length, quantity, time, energy, pressure, activation-energy",
                ));
            }
        }
        if let Some(s) = get("temperature") {
            if s != "K" {
                return Err(unsupported("temperature", s, "K"));
            }
        }
        Ok(u)
    }

    /// SI factor of a concentration: mol/m³ per file concentration unit.
    pub fn concentration(&self) -> f64 {
        self.quantity / self.length.powi(3)
    }

    /// SI factor of a rate constant of total concentration order `order`.
    pub fn rate_constant(&self, order: f64) -> f64 {
        self.concentration().powf(1.0 - order) / self.time
    }

    /// `E_a/R_u` \[K\] of an activation energy given as a number (file units) or a string with
    /// its unit (`"10.0 kcal/mol"`, `"5000 K"`). `None` for an unknown unit or a non-number.
    pub fn activation_kelvin(&self, v: &Value) -> Option<f64> {
        match v {
            Value::Number(n) => n.as_f64().map(|x| x * self.activation_energy),
            Value::String(s) => {
                let (x, unit) = split_number_unit(s)?;
                activation_factor(unit, self.quantity).map(|f| x * f)
            }
            _ => None,
        }
    }

    /// A pressure \[Pa\] given as a number (file units) or a string with its unit (`"1 atm"`).
    pub fn pressure_pa(&self, v: &Value) -> Option<f64> {
        match v {
            Value::Number(n) => n.as_f64().map(|x| x * self.pressure),
            Value::String(s) => {
                let (x, unit) = split_number_unit(s)?;
                pressure_factor(unit).map(|f| x * f)
            }
            _ => None,
        }
    }
}

/// Split `"1.5e3 kcal/mol"` into `(1500.0, "kcal/mol")`.
fn split_number_unit(s: &str) -> Option<(f64, &str)> {
    let s = s.trim();
    let cut = s.find(char::is_whitespace)?;
    let x: f64 = s[..cut].parse().ok()?;
    Some((x, s[cut..].trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn units(text: &str) -> Result<UnitSystem, KineticsError> {
        let v: Value = serde_yaml_ng::from_str(text).unwrap();
        UnitSystem::from_yaml(Some(&v))
    }

    #[test]
    fn cgs_calories_convert_to_si() {
        let u = units("{length: cm, time: s, quantity: mol, activation-energy: cal/mol}").unwrap();
        // 1 mol/cm³ = 1e6 mol/m³; a bimolecular k in cm³/(mol s) is 1e-6 m³/(mol s).
        assert!((u.concentration() - 1e6).abs() < 1e-6);
        assert!((u.rate_constant(2.0) - 1e-6).abs() < 1e-20);
        // 1 cal/mol over R_u
        assert!((u.activation_energy - 4.184 / freepiston_gas::R_U).abs() < 1e-15);
        let ea = u
            .activation_kelvin(&Value::String("1 kcal/mol".into()))
            .unwrap();
        assert!((ea - 4184.0 / freepiston_gas::R_U).abs() < 1e-9);
    }

    #[test]
    fn defaults_are_canteras_kmol() {
        let u = UnitSystem::from_yaml(None).unwrap();
        assert_eq!(u.concentration(), 1000.0);
        assert!((u.rate_constant(2.0) - 1e-3).abs() < 1e-18);
        let p = u.pressure_pa(&Value::String("2 atm".into())).unwrap();
        assert_eq!(p, 202_650.0);
    }

    #[test]
    fn unknown_units_are_named() {
        match units("{length: furlong}") {
            Err(KineticsError::UnsupportedUnit { field, value, .. }) => {
                assert_eq!(field, "length");
                assert_eq!(value, "furlong");
            }
            other => panic!("{other:?}"),
        }
        assert!(units("{activation-energy: BTU/lbmol}").is_err());
    }
}
