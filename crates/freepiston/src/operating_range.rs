//! The operating range of a miniature HCCI engine over speed (Tian, Kittelson & Durfee 2009,
//! Figs 7 and 8): where the compression ratio the engine actually reaches is at least the one
//! its fuel needs to ignite.
//!
//! Per speed:
//! - the **actual compression ratio** and the **fuel retention** come from the motored engine
//!   of [`crate::motored`] (prescribed sinusoidal motion, gap leakage, Annand heat transfer):
//!   the actual ratio is the volume ratio of the isentrope that rises from the trapped to the
//!   peak pressure, and the fuel retention is `1 −` the share of the trapped charge leaked
//!   before TDC (the charge is premixed, so fuel leaks with the air);
//! - the **needed compression ratio** is the ratio of an ideal (adiabatic, sealed) compression
//!   at that speed, `V(t) = V_c + (V_d/2)(1 + cos 2πft)`, from the engine's trapped state, at
//!   which the charge just ignites. It is supplied by the caller: [`integral_needed_ratio`]
//!   evaluates the scenario's ignition integral along the frozen isentrope (bisection on the
//!   ratio, as `fit-ignition` does), or detailed kinetics can be used (the CLI's
//!   `--mechanism`).
//!
//! Both ratios are isentropic-equivalent volume ratios from the trapped state, so comparing
//! them is like for like: leakage and heat loss lower the actual one, and speed raises the
//! needed one (less time for the chemistry). The engine **ignites** where actual ≥ needed.

use freepiston_gas::{dry_air_mole_fractions, stoichiometric_air_fuel_ratio, IdealGasMixture};
use freepiston_gas::{Medium, SpeciesSet};
use freepiston_kinetics::ignition::{parallel_map, Isentrope};
use freepiston_kinetics::ignition_integral::{model_needed_ratio, Charge};
use freepiston_kinetics::IgnitionIntegralCoefficients;
use serde::Serialize;

use crate::error::{positive, ParameterError, SimError};
use crate::motored::{motored_cycle, MotoredEngine};

/// A premixed fresh charge: a fuel in dry air at an equivalence ratio, with the NASA-7 gas
/// model of `freepiston-gas`.
#[derive(Clone, Debug)]
pub struct FreshCharge {
    /// Species of the charge (N2, O2, AR, CO2, H2O and the fuel).
    pub species: SpeciesSet,
    /// Index of the fuel.
    pub fuel: usize,
    /// Index of O2.
    pub oxygen: usize,
    /// Mass fractions [-].
    pub mass_fractions: Vec<f64>,
    /// The gas model.
    pub medium: IdealGasMixture,
}

impl FreshCharge {
    /// `fuel` (a built-in species name, e.g. `NC12H26`, `NC7H16`) in dry air at equivalence
    /// ratio `phi` (0 < φ ≤ 5).
    pub fn new(fuel: &str, phi: f64) -> Result<Self, SimError> {
        if !(phi.is_finite() && phi > 0.0 && phi <= 5.0) {
            return Err(ParameterError::new(
                "fresh charge",
                "equivalence_ratio",
                phi,
                "it must lie in (0, 5]",
            )
            .into());
        }
        let builtin = SpeciesSet::builtin();
        let f = builtin.require(fuel)?;
        let name = builtin.get(f).name.clone();
        let mut names = vec!["N2", "O2", "AR", "CO2", "H2O"];
        if !names.contains(&name.as_str()) {
            names.push(&name);
        }
        let species = builtin.subset(&names)?;
        let fuel = species.require(&name)?;
        let oxygen = species.require("O2")?;
        let air = species.mass_fractions_from_moles(&dry_air_mole_fractions())?;
        let far = phi / stoichiometric_air_fuel_ratio(&species, fuel, &air)?;
        let mut y: Vec<f64> = air.iter().map(|a| a / (1.0 + far)).collect();
        y[fuel] += far / (1.0 + far);
        Ok(Self {
            medium: IdealGasMixture::new(species.clone()),
            species,
            fuel,
            oxygen,
            mass_fractions: y,
        })
    }

    /// The charge at `(pressure [Pa], temperature [K])` as the ignition integral sees it: its
    /// frozen isentrope (down to a volume ratio of 1/250) and its fuel and O2 concentrations
    /// [mol/m³].
    pub fn ignition_charge(&self, pressure: f64, temperature: f64) -> Charge {
        let y = &self.mass_fractions;
        let r = self.medium.gas_constant(y);
        let isentrope = Isentrope::from_heat_capacity(
            r,
            |t| self.medium.props(y, t).cp,
            temperature,
            1.0 / 250.0,
            400,
        );
        let rho = pressure / (r * temperature);
        let c = |k: usize| rho * y[k] / self.species.get(k).molar_mass;
        Charge {
            isentrope,
            c_fuel0: c(self.fuel),
            c_o20: c(self.oxygen),
        }
    }
}

/// The compression ratio the ignition integral `c` needs at `speed` \[Hz\] for `charge` trapped at
/// `(pressure, temperature)`: the ratio of the ideal sinusoidal compression at which the
/// integral over the cycle just reaches its threshold (bisection to 1e-4 relative in
/// `[1.2, 200]`; `None` if even 200 does not ignite).
pub fn integral_needed_ratio(
    c: &IgnitionIntegralCoefficients,
    charge: &FreshCharge,
    speed: f64,
    pressure: f64,
    temperature: f64,
) -> Option<f64> {
    model_needed_ratio(c, &charge.ignition_charge(pressure, temperature), speed)
}

/// One speed of the operating range.
#[derive(Clone, Debug, Default, Serialize)]
pub struct OperatingPoint {
    /// Speed \[Hz\] (one cycle per revolution).
    pub speed: f64,
    /// Trapped geometric compression ratio [-].
    pub compression_ratio_geometric: f64,
    /// Actual compression ratio of the motored engine [-].
    pub compression_ratio_actual: f64,
    /// Compression ratio the fuel needs to ignite at this speed (`None`: not reachable) [-].
    pub compression_ratio_needed: Option<f64>,
    /// Share of the trapped fuel still in the cylinder at TDC [-].
    pub fuel_retention: f64,
    /// Share of the trapped charge leaked over the whole cycle [-].
    pub leaked_fraction: f64,
    /// Trapped pressure \[Pa\].
    pub trapped_pressure: f64,
    /// Trapped temperature \[K\].
    pub trapped_temperature: f64,
    /// Whether the charge ignites: actual ≥ needed.
    pub ignites: bool,
    /// Relative energy-balance residual of the motored run [-].
    pub energy_residual: f64,
    /// Crank angle of the motored pressure peak \[deg\] (negative: before TDC).
    pub peak_crank_angle: f64,
    /// Whether the peak lies within [`crate::motored::PEAK_NEAR_TDC`] of TDC; if not, the
    /// charge leaks out faster than it is compressed (the actual ratio is the peak's either
    /// way; see [`crate::motored::MotoredCycle::compression_ratio_actual`]).
    pub peak_near_tdc: bool,
    /// Why this speed has no result (its motored run or its needed ratio failed; the other
    /// fields are then NaN), or `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

impl OperatingPoint {
    /// The point of a speed \[Hz\] whose computation failed with `e`: every value NaN, not
    /// igniting.
    pub fn failed(speed: f64, e: &SimError) -> Self {
        OperatingPoint {
            speed,
            compression_ratio_geometric: f64::NAN,
            compression_ratio_actual: f64::NAN,
            compression_ratio_needed: None,
            fuel_retention: f64::NAN,
            leaked_fraction: f64::NAN,
            trapped_pressure: f64::NAN,
            trapped_temperature: f64::NAN,
            ignites: false,
            energy_residual: f64::NAN,
            peak_crank_angle: f64::NAN,
            peak_near_tdc: true,
            failure: Some(e.to_string()),
        }
    }

    /// `actual − needed` (negative: no ignition; `−∞` if no ratio ignites).
    pub fn margin(&self) -> f64 {
        match self.compression_ratio_needed {
            Some(n) => self.compression_ratio_actual - n,
            None => f64::NEG_INFINITY,
        }
    }
}

/// The motored engine at every speed \[Hz\] (in parallel), with the needed ratio from
/// `needed(speed, trapped pressure, trapped temperature)`. `engine.speed` is ignored. Speeds
/// must be positive and increasing.
///
/// A speed whose run or needed ratio fails is kept as an [`OperatingPoint::failed`] point
/// (with its error in `failure`), so that one failure does not lose the other speeds; only if
/// every speed fails is the first one's error returned.
pub fn operating_range<F>(
    engine: &MotoredEngine,
    speeds: &[f64],
    needed: F,
) -> Result<Vec<OperatingPoint>, SimError>
where
    F: Fn(f64, f64, f64) -> Result<Option<f64>, SimError> + Sync,
{
    for (i, &f) in speeds.iter().enumerate() {
        positive("operating range", "speed", f)?;
        if i > 0 && f <= speeds[i - 1] {
            return Err(ParameterError::new(
                "operating range",
                "speed",
                f,
                format!("speeds must increase (it follows {})", speeds[i - 1]),
            )
            .into());
        }
    }
    let mut e = engine.clone();
    e.speed = speeds.first().copied().unwrap_or(1.0);
    e.validate()?;
    let results = parallel_map(speeds, |&f| -> Result<OperatingPoint, SimError> {
        let mut e = engine.clone();
        e.speed = f;
        let c = motored_cycle(&e)?;
        let n = needed(f, c.trapped_pressure, c.trapped_temperature)?;
        Ok(OperatingPoint {
            speed: f,
            compression_ratio_geometric: c.compression_ratio_geometric,
            compression_ratio_actual: c.compression_ratio_actual,
            compression_ratio_needed: n,
            fuel_retention: 1.0 - c.leaked_fraction_before_tdc,
            leaked_fraction: c.leaked_fraction,
            trapped_pressure: c.trapped_pressure,
            trapped_temperature: c.trapped_temperature,
            ignites: n.is_some_and(|n| c.compression_ratio_actual >= n),
            energy_residual: c.energy_balance_residual,
            peak_crank_angle: c.peak_crank_angle,
            peak_near_tdc: c.peak_near_tdc,
            failure: None,
        })
    });
    if results.iter().all(Result::is_err) {
        if let Some(Err(e)) = results.into_iter().next() {
            return Err(e);
        }
        return Ok(Vec::new());
    }
    Ok(results
        .into_iter()
        .zip(speeds)
        .map(|(r, &f)| r.unwrap_or_else(|e| OperatingPoint::failed(f, &e)))
        .collect())
}

/// A speed interval in which the engine ignites.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ViableWindow {
    /// Lowest speed \[Hz\]: where `actual − needed` crosses zero, linear in speed between the
    /// computed speeds, or the first speed computed.
    pub low: f64,
    /// Highest speed \[Hz\], likewise.
    pub high: f64,
    /// Whether `low` is a crossing (false: the window may extend below the speeds computed).
    pub low_bounded: bool,
    /// Whether `high` is a crossing (false: it may extend above).
    pub high_bounded: bool,
}

impl ViableWindow {
    /// The window in rpm as the commands print it: "5000 rpm (the lowest speed computed; the
    /// window may extend lower) to 37105 rpm"; an end that is a crossing is the speed alone.
    pub fn describe_rpm(&self) -> String {
        let end = |hz: f64, bounded: bool, which: &str, beyond: &str| {
            if bounded {
                format!("{:.0} rpm", hz * 60.0)
            } else {
                format!(
                    "{:.0} rpm (the {which} speed computed; the window may extend {beyond})",
                    hz * 60.0
                )
            }
        };
        format!(
            "{} to {}",
            end(self.low, self.low_bounded, "lowest", "lower"),
            end(self.high, self.high_bounded, "highest", "higher")
        )
    }
}

/// The intervals of `points` (sorted by speed) in which the charge ignites. Failed points
/// (see [`OperatingPoint::failed`]) are left out: a window's edge is found between the speeds
/// on either side of them.
pub fn viable_windows(points: &[OperatingPoint]) -> Vec<ViableWindow> {
    let points: Vec<&OperatingPoint> = points.iter().filter(|p| p.failure.is_none()).collect();
    let cross = |a: &OperatingPoint, b: &OperatingPoint| {
        let (ma, mb) = (a.margin(), b.margin());
        if ma.is_finite() && mb.is_finite() && ma != mb {
            a.speed + (b.speed - a.speed) * ma / (ma - mb)
        } else if a.ignites {
            a.speed
        } else {
            b.speed
        }
    };
    let mut out = Vec::new();
    let mut open: Option<(f64, bool)> = None;
    for (i, &p) in points.iter().enumerate() {
        match (open, p.ignites) {
            (None, true) => {
                open = Some(if i == 0 {
                    (p.speed, false)
                } else {
                    (cross(points[i - 1], p), true)
                });
            }
            (Some((low, lb)), false) => {
                out.push(ViableWindow {
                    low,
                    high: cross(points[i - 1], p),
                    low_bounded: lb,
                    high_bounded: true,
                });
                open = None;
            }
            _ => {}
        }
    }
    if let (Some((low, lb)), Some(last)) = (open, points.last()) {
        out.push(ViableWindow {
            low,
            high: last.speed,
            low_bounded: lb,
            high_bounded: false,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An end of the window that is a crossing is its speed alone; an end at the edge of the
    /// speeds computed says so and which way the window may go on.
    #[test]
    fn a_window_says_which_of_its_ends_are_open() {
        let w = ViableWindow {
            low: 5000.0 / 60.0,
            high: 37105.0 / 60.0,
            low_bounded: false,
            high_bounded: true,
        };
        assert_eq!(
            w.describe_rpm(),
            "5000 rpm (the lowest speed computed; the window may extend lower) to 37105 rpm"
        );
        let w = ViableWindow {
            low_bounded: true,
            high_bounded: false,
            ..w
        };
        assert_eq!(
            w.describe_rpm(),
            "5000 rpm to 37105 rpm (the highest speed computed; the window may extend higher)"
        );
    }

    fn point(speed: f64, actual: f64, needed: f64) -> OperatingPoint {
        OperatingPoint {
            speed,
            compression_ratio_actual: actual,
            compression_ratio_needed: Some(needed),
            ignites: actual >= needed,
            ..Default::default()
        }
    }

    /// The window's ends are the zero crossings of `actual − needed`, linear between speeds.
    #[test]
    fn windows_interpolate_the_margin() {
        let pts = [
            point(100.0, 10.0, 12.0),
            point(200.0, 12.0, 11.0),
            point(300.0, 12.5, 12.0),
            point(400.0, 12.6, 13.6),
        ];
        let w = viable_windows(&pts);
        assert_eq!(w.len(), 1);
        // margin −2 at 100 Hz, +1 at 200 Hz: zero at 166.67 Hz; +0.5 at 300, −1 at 400: 333.3
        assert!((w[0].low - 500.0 / 3.0).abs() < 1e-9, "{w:?}");
        assert!((w[0].high - 1000.0 / 3.0).abs() < 1e-9, "{w:?}");
        assert!(w[0].low_bounded && w[0].high_bounded);
        let open = viable_windows(&pts[1..3]);
        assert_eq!(open.len(), 1);
        assert!(!open[0].low_bounded && !open[0].high_bounded);
        assert!(viable_windows(&[point(100.0, 10.0, 12.0)]).is_empty());
    }

    /// The needed ratio of a charge rises with speed (less time per cycle), and a hotter
    /// trapped charge needs less.
    #[test]
    fn needed_ratio_rises_with_speed_and_falls_with_temperature() {
        let c = IgnitionIntegralCoefficients {
            c1: 1.2e7,
            c2: -15_098.0,
            n: 0.0,
            a: 0.25,
            b: 1.5,
            threshold: 1e-4,
        };
        let ch = FreshCharge::new("NC12H26", 0.75).unwrap();
        let r = |f: f64, t: f64| integral_needed_ratio(&c, &ch, f, 101_325.0, t).unwrap();
        assert!(r(200.0, 300.0) < r(400.0, 300.0));
        assert!(r(400.0, 350.0) < r(400.0, 300.0));
        assert!(FreshCharge::new("NC12H26", -1.0).is_err());
        assert!(FreshCharge::new("unobtainium", 1.0).is_err());
    }
}
