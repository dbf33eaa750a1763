//! Scenario schema of the Riofrio–Barth free piston compressor (`kind = "free-piston-compressor"`).
//!
//! One free piston between a combustion chamber (`V_e = V_dead,e + A_e x`) and a compressor
//! chamber (`V_c = V_dead,c + A_c (L − x)`), as in Riofrio & Barth Eqs 17–19; the remaining piston
//! faces see the atmosphere. The combustion side breathes in through an intake check valve once
//! over-expansion pulls it below atmospheric; the compressor takes air through an inlet check
//! valve and delivers it through a delivery check valve into a reservoir, which is either held at
//! a set pressure or a finite volume. Magnets hold the piston at both ends.
//! Every field is documented with its unit, default and range in `docs/scenario.md`.

use serde::{Deserialize, Serialize};

use super::quantity::{
    Area, Auto, Damping, Force, Length, Mass, Pressure, SpecificHeat, EQ20, FLAME, MATCHED,
};
use super::quantity::{Temperature, Time, Volume, Q};
use super::ScenarioError;

/// The example a finite reservoir without a volume is refused with.
pub(crate) const FINITE_RESERVOIR_VOLUME: &str =
    "volume = \"187 mL\", which model = \"finite\" needs (or model = \"held\")";

/// The `kind` of a free-piston-compressor scenario.
pub const KIND: &str = "free-piston-compressor";

fn one() -> f64 {
    1.0
}
fn default_ambient_p() -> Q<Pressure> {
    Q::new(101_325.0)
}
fn default_ambient_t() -> Q<Temperature> {
    Q::new(298.15)
}
fn dry_air() -> String {
    "dry-air".into()
}
fn nasa7() -> GasModel {
    GasModel::Nasa7
}

/// The free-piston-compressor scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FpcScenario {
    /// Always `"free-piston-compressor"`.
    pub kind: String,
    /// Short name (used in reports).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The surroundings.
    #[serde(default)]
    pub ambient: Ambient,
    /// The free piston.
    pub piston: Piston,
    /// The combustion (engine) side.
    pub combustion: Combustion,
    /// The compressor (pumping) side.
    pub compressor: Compressor,
    /// Where the compressed air goes.
    pub reservoir: Reservoir,
    /// Magnets holding the piston at the ends of its travel.
    #[serde(default)]
    pub magnets: Magnets,
    /// Integration and run control.
    #[serde(default)]
    pub simulation: Simulation,
}

/// The surroundings: pressure, temperature and composition of the air.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ambient {
    /// Atmospheric pressure. Default 101.325 kPa.
    #[serde(default = "default_ambient_p")]
    pub pressure: Q<Pressure>,
    /// Ambient temperature. Default 298.15 K.
    #[serde(default = "default_ambient_t")]
    pub temperature: Q<Temperature>,
    /// Air composition: `"dry-air"` or mole fractions such as `"N2:0.79, O2:0.21"`.
    #[serde(default = "dry_air")]
    pub air: String,
}

impl Default for Ambient {
    fn default() -> Self {
        Self {
            pressure: default_ambient_p(),
            temperature: default_ambient_t(),
            air: dry_air(),
        }
    }
}

/// The free piston.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Piston {
    /// Moving mass.
    pub mass: Q<Mass>,
    /// Travel `L` from the combustion head (`x = 0`) to the compressor head.
    pub stroke: Q<Length>,
    /// Starting position `x0`, or `"matched"`: solve the energy match of Eq. 9 (generalised to
    /// the gas model) with the actual initial compressor volume, which delivers down to its
    /// dead volume (Eq. 4b with `V_cf` = `compressor.dead_volume`).
    pub initial_position: Auto<Length, MATCHED>,
    /// Viscous friction coefficient. Default 0.
    #[serde(default)]
    pub viscous_friction: Option<Q<Damping>>,
    /// Coulomb friction force. Default 0.
    #[serde(default)]
    pub coulomb_friction: Option<Q<Force>>,
    /// Coefficient of restitution at the ends. Default 0 (the piston is caught).
    #[serde(default)]
    pub restitution: f64,
}

/// Gas model of a chamber.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GasModel {
    /// Ideal-gas mixture with NASA-7 species data.
    Nasa7,
    /// Calorically perfect gas: constant `gamma` and gas constant.
    Perfect,
}

/// How a shot starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// From the burned state at `initial_pressure` (Riofrio & Barth's simulation).
    Burned,
    /// From the injected, unburned charge, ignited by a spark.
    Spark,
}

/// A check valve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Valve {
    /// Whether the valve exists. Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Full-open flow area.
    pub area: Q<Area>,
    /// Discharge coefficient, 0 to 1. Default 0.8.
    #[serde(default = "default_cd")]
    pub discharge_coefficient: f64,
    /// Cracking pressure difference. Default 0.
    #[serde(default)]
    pub cracking_pressure: Option<Q<Pressure>>,
    /// Pressure rise over cracking to open fully. Default 1 kPa.
    #[serde(default)]
    pub opening_range: Option<Q<Pressure>>,
}

fn yes() -> bool {
    true
}
fn default_cd() -> f64 {
    0.8
}

/// The combustion side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Combustion {
    /// Piston area on the combustion side `A_e` (or give `bore`).
    #[serde(default)]
    pub area: Option<Q<Area>>,
    /// Bore (alternative to `area`).
    #[serde(default)]
    pub bore: Option<Q<Length>>,
    /// Volume at `x = 0`. Default 0.
    #[serde(default)]
    pub dead_volume: Option<Q<Volume>>,
    /// Gas model. Default nasa7.
    #[serde(default = "nasa7")]
    pub gas: GasModel,
    /// Perfect gas only: ratio of specific heats (default: fitted at the initial state).
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Perfect gas only: gas constant (default: that of the initial composition).
    #[serde(default)]
    pub gas_constant: Option<Q<SpecificHeat>>,
    /// Fuel species name (mechanism spelling, e.g. `"C3H8"`).
    pub fuel: String,
    /// Equivalence ratio of the charge. Default 1.
    #[serde(default = "one")]
    pub equivalence_ratio: f64,
    /// `"burned"` or `"spark"`.
    pub start: Start,
    /// Burned start: the initial combustion pressure `P_e0`. Spark start: the charge pressure,
    /// or `"eq20"` for the injection pressure of Eq. 20 that reaches `target_pressure`.
    pub initial_pressure: Auto<Pressure, EQ20>,
    /// Burned start: initial temperature, or `"flame"` for the constant-volume adiabatic flame
    /// temperature of the charge. Default flame.
    #[serde(default, deserialize_with = "super::quantity::auto_is_default")]
    pub initial_temperature: Option<Auto<Temperature, FLAME>>,
    /// Temperature of the unburned charge. Default: ambient.
    #[serde(default)]
    pub charge_temperature: Option<Q<Temperature>>,
    /// Spark start with `initial_pressure = "eq20"`: the peak pressure `P_e0` aimed at.
    #[serde(default)]
    pub target_pressure: Option<Q<Pressure>>,
    /// Spark time. Default 0.
    #[serde(default)]
    pub spark_time: Option<Q<Time>>,
    /// Wiebe burn duration; 0 burns at constant volume at the spark. Default 0.
    #[serde(default)]
    pub burn_duration: Option<Q<Time>>,
    /// Wiebe `a`. Default 6.908.
    #[serde(default)]
    pub wiebe_a: Option<f64>,
    /// Wiebe `m`. Default 2.
    #[serde(default)]
    pub wiebe_m: Option<f64>,
    /// The breathe-in check valve from the atmosphere.
    pub intake_valve: Valve,
}

/// The compressor side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compressor {
    /// Whether there is a compressor at all (false: a purely inertial load). Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Pumping area `A_c` (or give `bore` and `rod_diameter`).
    #[serde(default)]
    pub area: Option<Q<Area>>,
    /// Bore (alternative to `area`).
    #[serde(default)]
    pub bore: Option<Q<Length>>,
    /// Rod diameter, with `bore` (the annulus `π/4 (B² − d²)` pumps). Default 0.
    #[serde(default)]
    pub rod_diameter: Option<Q<Length>>,
    /// Volume left at the compressor head (`x = L`); must be positive.
    pub dead_volume: Q<Volume>,
    /// Gas model. Default nasa7.
    #[serde(default = "nasa7")]
    pub gas: GasModel,
    /// Perfect gas only: ratio of specific heats (default: fitted to air at ambient).
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Inlet check valve from the atmosphere.
    pub inlet_valve: Valve,
    /// Delivery check valve into the reservoir.
    pub delivery_valve: Valve,
}

/// Reservoir model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReservoirModel {
    /// Held at a set pressure (a large supply tank).
    Held,
    /// A finite volume whose pressure rises.
    Finite,
}

/// Where the compressed air goes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reservoir {
    /// `"held"` or `"finite"`.
    pub model: ReservoirModel,
    /// Held pressure, or the initial pressure of a finite reservoir.
    pub pressure: Q<Pressure>,
    /// Finite reservoir volume.
    #[serde(default)]
    pub volume: Option<Q<Volume>>,
    /// Gas temperature. Default ambient.
    #[serde(default)]
    pub temperature: Option<Q<Temperature>>,
    /// Between shots the reservoir cools back to ambient temperature. Default true.
    #[serde(default = "yes")]
    pub cools_between_shots: bool,
}

/// Magnets at the ends of the travel (force–distance law `F_hold/(1 + d/d0)²`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Magnets {
    /// Break-away force in contact. Default 0 (no magnets).
    #[serde(default)]
    pub hold_force: Option<Q<Force>>,
    /// Decay length `d0`. Default 1 mm.
    #[serde(default)]
    pub decay_length: Option<Q<Length>>,
}

/// When a shot ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Until {
    /// At the end of the stroke: the piston is caught at an end, or turns back.
    StrokeEnd,
    /// At `end_time`.
    EndTime,
}

/// Integration and run control.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Longest simulated time per shot. Default 200 ms.
    #[serde(default)]
    pub end_time: Option<Q<Time>>,
    /// `"stroke-end"` (default) or `"end-time"`.
    #[serde(default = "stroke_end")]
    pub until: Until,
    /// Relative tolerance. Default 1e-9; in [`RTOL_RANGE`] (1e-13 to 1e-6).
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Number of shots (more than one needs a finite reservoir). Default 1; in
    /// [`SHOTS_RANGE`].
    #[serde(default = "one_u", deserialize_with = "read_shots")]
    pub shots: usize,
    /// Largest number of integration steps per shot. Default 2,000,000; in
    /// [`MAX_STEPS_RANGE`].
    #[serde(default = "default_max_steps", deserialize_with = "read_max_steps")]
    pub max_steps: usize,
    /// Pressure ratio `p_down/p_up` above which every valve's nozzle law turns linear (the
    /// regularisation near `Δp → 0`, models.md §7) [-]. Default 0.999; in [0.99, 0.9999].
    #[serde(default = "laminar_ratio")]
    pub laminar_pressure_ratio: f64,
}

fn laminar_ratio() -> f64 {
    crate::network::DEFAULT_LAMINAR_RATIO
}

/// `simulation.end_time` when it is not given \[s\]: 200 ms (the `riofrio-barth` preset's
/// stroke ends after 20 ms).
pub const DEFAULT_END_TIME: f64 = 0.2;

impl Simulation {
    /// The longest simulated time per shot, given or [`DEFAULT_END_TIME`] \[s\].
    pub fn end_time_s(&self) -> f64 {
        self.end_time.map_or(DEFAULT_END_TIME, |q| q.si)
    }
}

/// Accepted `simulation.shots`.
pub const SHOTS_RANGE: (usize, usize) = (1, 10_000);
/// Accepted `simulation.max_steps` (per shot): at least 10, no upper bound.
pub const MAX_STEPS_RANGE: (usize, usize) = (10, usize::MAX);

fn read_shots<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    super::quantity::count(d, SHOTS_RANGE)
}
fn read_max_steps<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    super::quantity::count(d, MAX_STEPS_RANGE)
}

/// The shortest `simulation.end_time` \[s\]: 100 µs. A shot takes milliseconds (the
/// `riofrio-barth` preset's piston turns back after 20 ms; in its first 100 µs it moves
/// 35 µm); an end time of 1e-30 s passed and then failed inside the solver ("Stop time is at
/// the current state time").
pub const MIN_END_TIME: f64 = 1e-4;

/// Accepted nonzero `combustion.burn_duration` \[s\]: 1 µs to 1 s (0, the default, burns the
/// charge at once at the spark, at constant volume). A flame crosses a compressor's chamber in
/// milliseconds (the `riofrio-barth-experiment` preset's 4 ms; a deliberately slow 200 ms
/// burn is still running when the stroke ends); a burn of 1e-14 s stopped the solver at the
/// spark ("step size too small"), and one longer than 1 s would not burn within any shot.
pub const BURN_DURATION_RANGE: (f64, f64) = (1e-6, 1.0);

/// Accepted `piston.stroke` \[m\]: 1 mm to 2 m (the presets' 101.6 mm).
pub const STROKE_RANGE: (f64, f64) = (1e-3, 2.0);

/// Accepted `combustion.bore` and `compressor.bore` \[m\]: 1 mm to 1 m (the presets' 19.05
/// and 25.4 mm).
pub const BORE_RANGE: (f64, f64) = (1e-3, 1.0);

/// Accepted `combustion.area` and `compressor.area` \[m²\]: 1 mm² to 1 m², a bore of about
/// 1.1 mm to 1.1 m (the presets' 2.85 and 5.07 cm²).
pub const AREA_RANGE: (f64, f64) = (1e-6, 1.0);

/// The largest dead volume of either chamber, as a multiple of its swept volume (`A · stroke`):
/// 10, where the chamber's volume changes by a tenth over the whole stroke (the presets'
/// combustion dead volumes are 0 and 0.22 of it).
pub const MAX_DEAD_VOLUME_MULTIPLE: f64 = 10.0;

/// The smallest `compressor.dead_volume` as a fraction of the compressor's swept volume:
/// 1e-4, a compression ratio of 10 001 (the `riofrio-barth` preset's nearly ideal 0.1 mL is
/// 3.5e-3 of it).
pub const MIN_COMPRESSOR_DEAD_FRACTION: f64 = 1e-4;

/// Accepted check valve `area` \[m²\] (both kinds of scenario): 0.01 mm² to 1 m², the
/// largest piston area (the presets' valves are 2 to 100 mm²).
pub const VALVE_AREA_RANGE: (f64, f64) = (1e-8, 1.0);

/// Accepted finite `reservoir.volume` \[m³\] (both kinds of scenario): 0.1 mL to 1000 L (the
/// `riofrio-barth-experiment` preset's 186.6 mL). A larger supply hardly changes its pressure
/// over a run, which `model = "held"` is for.
pub const RESERVOIR_VOLUME_RANGE: (f64, f64) = (1e-7, 1.0);

/// Accepted `magnets.decay_length` \[m\]: 1 µm to 1 m (the presets' 1 mm).
pub const DECAY_LENGTH_RANGE: (f64, f64) = (1e-6, 1.0);

/// A finite reservoir's volume in [`RESERVOIR_VOLUME_RANGE`] (both kinds of scenario).
pub(crate) fn reservoir_volume(v: Q<Volume>) -> Result<f64, ScenarioError> {
    super::check::within::<Volume>(
        "reservoir.volume",
        v.si,
        RESERVOIR_VOLUME_RANGE,
        "a vessel's volume; a larger supply hardly changes its pressure over a run, which \
         reservoir.model = \"held\" is for",
    )
}

fn default_max_steps() -> usize {
    2_000_000
}

fn stroke_end() -> Until {
    Until::StrokeEnd
}
fn default_rtol() -> f64 {
    1e-9
}

/// Accepted `simulation.rtol` of a free-piston-compressor scenario. Measured on the
/// `riofrio-barth` preset against its default 1e-9 (η_sys 15.9614 %, energy residual 1.5e-10):
/// at 1e-6 η_sys is 15.9614 % (within 6e-7 of it, relative) with a residual of 8.9e-8
/// (with [`crate::fpc::ACCUMULATOR_ATOL_FACTOR`]; the figures that follow are from before it),
/// at 3e-6 15.9613 % (8e-6) with 5.0e-7; at 1e-5 the integration takes another path (half the
/// evaluations) and η_sys moves to 15.9916 % (+0.19 %) with a residual of 1.9e-6, at 1e-4 the
/// shot fails on a negative gas mass, and at 1e-3 it reaches the compressor head (17.32 %).
/// 1e-6 keeps a factor of 10 below the first tolerance that moves the results, and is the
/// HCCI engine's limit too ([`super::hcci::RTOL_RANGE`]).
pub const RTOL_RANGE: (f64, f64) = (1e-13, 1e-6);
fn one_u() -> usize {
    1
}

impl Default for Simulation {
    fn default() -> Self {
        Self {
            end_time: None,
            until: Until::StrokeEnd,
            rtol: default_rtol(),
            shots: 1,
            max_steps: default_max_steps(),
            laminar_pressure_ratio: laminar_ratio(),
        }
    }
}

fn pos(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(
            path,
            v,
            if v.is_finite() {
                "must be greater than zero"
            } else {
                super::check::NOT_FINITE
            },
        ))
    }
}

/// A burned charge's temperature at the start, within the thermodynamic data: NASA-7
/// polynomials are fitted from 200 K, and the chambers' temperature solve ends at
/// [`freepiston_gas::medium::T_SOLVE_MAX`]. (The solve itself accepts 20 K: a burned start at
/// 20–50 K expanded below its data and ran into the temperature solve's floor, then a negative
/// volume; 200 K is also where an unburned charge's range starts.)
pub(crate) fn gas_temperature(path: &str, t: Q<Temperature>) -> Result<f64, ScenarioError> {
    let v = pos_q(path, t)?;
    let (min, max) = (200.0, freepiston_gas::medium::T_SOLVE_MAX);
    if !(min..=max).contains(&v) {
        return Err(ScenarioError::invalid(
            path,
            freepiston_units::format_exact(v, freepiston_units::Dimension::TEMPERATURE),
            format!(
                "must lie between {min} K and {max} K, the range of the gas model's \
                 thermodynamic data (its NASA-7 fits start at 200 K)"
            ),
        ));
    }
    Ok(v)
}

/// The range of a gas at rest before the run, the ambient air, an unburned charge or a
/// reservoir's gas \[K\]: from 200 K, where the NASA-7 fits of the air start (`analyze fpc`
/// takes the same), to 1000 K for the air and a charge (hotter, a fuel–air charge autoignites
/// in milliseconds) and 1500 K for a reservoir's compressed air (as a metal wall's limit).
pub(crate) const AMBIENT_TEMPERATURE: (f64, f64) = (200.0, 1000.0);
/// See [`AMBIENT_TEMPERATURE`].
pub(crate) const RESERVOIR_TEMPERATURE: (f64, f64) = (200.0, 1500.0);

/// A temperature of a gas at rest that must lie in `range` \[K\] (`why`: what the bounds are).
pub(crate) fn temperature_within(
    path: &str,
    t: Q<Temperature>,
    (lo, hi): (f64, f64),
    why: &str,
) -> Result<f64, ScenarioError> {
    // (a zero or negative one is told the range)
    let v = super::check::finite(
        path,
        t.si,
        freepiston_units::format_exact(t.si, freepiston_units::Dimension::TEMPERATURE),
    )?;
    if !(lo..=hi).contains(&v) {
        return Err(ScenarioError::invalid(
            path,
            // (every digit: 1000.1 K must not read as the limit it exceeds)
            freepiston_units::format_exact(v, freepiston_units::Dimension::TEMPERATURE),
            format!("must lie between {lo} K and {hi} K ({why})"),
        ));
    }
    Ok(v)
}

/// [`temperature_within`] [`AMBIENT_TEMPERATURE`], for the air and an unburned charge.
pub(crate) fn ambient_temperature(path: &str, t: Q<Temperature>) -> Result<f64, ScenarioError> {
    temperature_within(
        path,
        t,
        AMBIENT_TEMPERATURE,
        "the air's gas data start at 200 K; a fuel–air charge hotter than 1000 K autoignites in milliseconds",
    )
}

/// `pos` for a quantity: the message shows the value with its unit.
fn pos_q<D: super::quantity::Dim>(path: &str, q: Q<D>) -> Result<f64, ScenarioError> {
    if q.si.is_finite() && q.si > 0.0 {
        Ok(q.si)
    } else {
        Err(ScenarioError::invalid(
            path,
            super::quantity::format_field::<D>(q.si),
            if q.si.is_finite() {
                "must be greater than zero"
            } else {
                super::check::NOT_FINITE
            },
        ))
    }
}

/// Highest combustion, charge and reservoir pressure a scenario accepts \[Pa\]: 100 MPa, the
/// limit of `analyze fpc` too. Every gas here is ideal, and at 100 MPa and 3000 K the covolume
/// of nitrogen (b ≈ 39 cm³/mol) already puts the compressibility at Z ≈ 1 + bp/(RT) ≈ 1.16;
/// combustion pressures of engines stay below ~30 MPa, so a value above it is most likely a
/// unit typo (`"3548 MPa"` for `"3548 kPa"`).
pub const MAX_PRESSURE: f64 = 100e6;

/// The lowest `ambient.pressure` a scenario accepts \[Pa\] (both kinds): 1 kPa, as `analyze`'s
/// `--patm`. The atmosphere is 101.3 kPa at sea level and about 34 kPa on Everest's summit;
/// 1e-27 Pa (`"1e-30 kPa"`) passed and ran the engine into its step limit within 1.4 µs.
pub const MIN_AMBIENT_PRESSURE: f64 = 1e3;

/// `ambient.pressure` (both kinds of scenario): from [`MIN_AMBIENT_PRESSURE`] to
/// [`MAX_PRESSURE`].
pub(crate) fn ambient_pressure(q: Q<Pressure>) -> Result<f64, ScenarioError> {
    let p = pressure_q("ambient.pressure", q)?;
    super::check::at_least::<Pressure>(
        "ambient.pressure",
        p,
        MIN_AMBIENT_PRESSURE,
        "the atmosphere's: 101.3 kPa at sea level, about 34 kPa on Everest's summit",
    )
}

/// `pos_q` for a pressure that must also be at most [`MAX_PRESSURE`].
fn pressure_q(path: &str, q: Q<Pressure>) -> Result<f64, ScenarioError> {
    at_most_max_pressure(path, pos_q(path, q)?)
}

/// A pressure `v` [Pa] of field `path` that must be at most [`MAX_PRESSURE`] (both kinds of
/// scenario): refused with the user's number read in kPa as the likely meaning.
pub(crate) fn at_most_max_pressure(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v > MAX_PRESSURE {
        let p = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::PRESSURE);
        // at 4 digits a value just above the limit reads as the limit itself ("100 MPa: must
        // be at most 100 MPa"); such a value is shown with the decimals that tell it apart
        let shown = if p(v) == p(MAX_PRESSURE) {
            (0..=12)
                .map(|d| format!("{:.d$}", v * 1e-6))
                .find(|s| s.parse::<f64>().is_ok_and(|x| x > MAX_PRESSURE * 1e-6))
                .map_or_else(|| format!("{v} Pa"), |s| format!("{s} MPa"))
        } else {
            p(v)
        };
        return Err(ScenarioError::invalid(
            path,
            shown,
            format!(
                "must be at most {} (the gas models are ideal, which fails at such \
                 pressures{})",
                p(MAX_PRESSURE),
                // a value a thousand times too large reads as kPa written as MPa; one just
                // above the limit is no such typo, and one that a thousandth of still exceeds
                // it (1e33 Pa) is no typo of a unit
                if v >= 10.0 * MAX_PRESSURE && v * 1e-3 <= MAX_PRESSURE {
                    format!("; a unit typo, {} meant?", p(v * 1e-3))
                } else {
                    String::new()
                }
            ),
        ));
    }
    Ok(v)
}

/// A burned start's `combustion.initial_pressure` (`P_e0`): it must exceed the ambient
/// pressure, as the closed forms of `analyze fpc` require, since products at or below
/// atmospheric cannot push the piston (they only start breathing in).
fn burned_start_pressure(pe0: Q<Pressure>, ambient: Q<Pressure>) -> Result<f64, ScenarioError> {
    let path = "combustion.initial_pressure";
    let pe0 = pressure_q(path, pe0)?;
    if pe0 > ambient.si {
        Ok(pe0)
    } else {
        Err(ScenarioError::invalid(
            path,
            freepiston_units::format_si(pe0, freepiston_units::Dimension::PRESSURE),
            format!(
                "a burned start's P_e0 must be above the ambient pressure P_atm \
                 (ambient.pressure = {}), e.g. \"3548 kPa\"",
                freepiston_units::format_si(ambient.si, freepiston_units::Dimension::PRESSURE)
            ),
        ))
    }
}

/// `nonneg` for an optional quantity (absent = 0).
fn nonneg_q<D: super::quantity::Dim>(path: &str, q: Option<Q<D>>) -> Result<f64, ScenarioError> {
    let v = q.map_or(0.0, |q| q.si);
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(
            path,
            super::quantity::format_field::<D>(v),
            if v.is_finite() {
                "must be zero or greater"
            } else {
                super::check::NOT_FINITE
            },
        ))
    }
}

fn nonneg(path: &str, v: f64) -> Result<f64, ScenarioError> {
    super::check::finite(path, v, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(path, v, "must be zero or greater"))
    }
}

/// A length for a message, to 4 significant digits with its unit (`19.05 mm`).
fn length(v: f64) -> String {
    freepiston_units::format_si(v, freepiston_units::Dimension::LENGTH)
}

fn area_of(
    path: &str,
    area: Option<Q<Area>>,
    bore: Option<Q<Length>>,
    rod: Option<Q<Length>>,
) -> Result<f64, ScenarioError> {
    match (area, bore) {
        (Some(_), Some(_)) => Err(ScenarioError::invalid(
            format!("{path}.bore"),
            "given together with area",
            "give either `area` or `bore`, not both",
        )),
        (None, None) => Err(ScenarioError::Missing {
            path: format!("{path}.area"),
            example: Some("bore = \"50 mm\" or area = \"19.6 cm^2\", one of the two".into()),
        }),
        (Some(a), None) => {
            if rod.is_some() {
                return Err(ScenarioError::invalid(
                    format!("{path}.rod_diameter"),
                    "given with area",
                    "a rod diameter goes with `bore`, not with `area`",
                ));
            }
            // (a zero or negative one is told the range)
            super::check::within::<Area>(
                &format!("{path}.area"),
                a.si,
                AREA_RANGE,
                "a piston's, of a bore from about 1.1 mm to 1.1 m: the presets' 2.85 and 5.07 cm^2",
            )
        }
        (None, Some(b)) => {
            let b = b.si;
            super::check::within::<Length>(
                &format!("{path}.bore"),
                b,
                BORE_RANGE,
                "a piston's bore, from a millimetre to a metre: the presets' 19.05 and 25.4 mm",
            )?;
            let d = nonneg_q(&format!("{path}.rod_diameter"), rod)?;
            if d >= b {
                return Err(ScenarioError::invalid(
                    format!("{path}.rod_diameter"),
                    length(d),
                    format!("must be smaller than the bore ({})", length(b)),
                ));
            }
            Ok(std::f64::consts::FRAC_PI_4 * (b * b - d * d))
        }
    }
}

/// The scenario field of each network element's parameter of the free piston compressor
/// ([`FpcModel::network`](crate::fpc::FpcModel::network)'s names), for
/// [`super::check::network_error`].
const NETWORK_FIELDS: &[super::check::FieldOf] = &[
    ("body \"piston\"", "mass", "piston.mass", "kg"),
    (
        "body \"piston\"",
        "initial_position",
        "piston.initial_position",
        "m",
    ),
    (
        "chamber \"combustion\"",
        "pressure",
        "combustion.initial_pressure",
        "Pa",
    ),
    (
        "chamber \"combustion\"",
        "temperature",
        "combustion.initial_temperature",
        "K",
    ),
    (
        "chamber \"combustion\"",
        "volume",
        "combustion.dead_volume",
        "m^3",
    ),
    (
        "chamber \"compressor\"",
        "volume",
        "compressor.dead_volume",
        "m^3",
    ),
    (
        "chamber \"compressor\"",
        "pressure",
        "ambient.pressure",
        "Pa",
    ),
    (
        "chamber \"compressor\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "boundary \"atmosphere\"",
        "pressure",
        "ambient.pressure",
        "Pa",
    ),
    (
        "boundary \"atmosphere\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "chamber \"reservoir\"",
        "pressure",
        "reservoir.pressure",
        "Pa",
    ),
    (
        "chamber \"reservoir\"",
        "temperature",
        "reservoir.temperature",
        "K",
    ),
    ("chamber \"reservoir\"", "volume", "reservoir.volume", "m^3"),
    (
        "boundary \"reservoir\"",
        "pressure",
        "reservoir.pressure",
        "Pa",
    ),
    (
        "boundary \"reservoir\"",
        "temperature",
        "reservoir.temperature",
        "K",
    ),
    (
        "check valve \"intake\"",
        "opening_pressure_range",
        "combustion.intake_valve.opening_range",
        "Pa",
    ),
    ("check valve \"intake\"", "*", "combustion.intake_valve", ""),
    (
        "friction \"coulomb\"",
        "force",
        "piston.coulomb_friction",
        "N",
    ),
    ("magnet \"magnet_start\"", "*", "magnets", ""),
    ("magnet \"magnet_end\"", "*", "magnets", ""),
    (
        "end stop \"start\"",
        "restitution",
        "piston.restitution",
        "",
    ),
    ("end stop \"end\"", "restitution", "piston.restitution", ""),
    ("end stop \"end\"", "position", "piston.stroke", "m"),
    ("Wiebe burn", "duration", "combustion.burn_duration", "s"),
    ("Wiebe burn", "a", "combustion.wiebe_a", ""),
    ("Wiebe burn", "m", "combustion.wiebe_m", ""),
];

/// A network error of the free piston compressor as a scenario error naming the field
/// ([`super::check::network_error`]).
pub fn network_error(e: &crate::error::SimError) -> ScenarioError {
    super::check::network_error(
        e,
        &[NETWORK_FIELDS, super::check::COMPRESSOR_VALVES].concat(),
    )
}

impl Valve {
    /// The check valve this describes (the opening range defaults to 1 kPa).
    pub fn check_valve(
        &self,
        name: &str,
    ) -> Result<crate::network::CheckValve, crate::error::ParameterError> {
        crate::network::CheckValve::new(
            name,
            self.area.si,
            self.discharge_coefficient,
            self.cracking_pressure.map_or(0.0, |q| q.si),
            self.opening_range.map_or(1e3, |q| q.si),
            0.0,
        )
    }

    /// Checks the valve's fields, each named under `path` (both scenario kinds).
    pub(crate) fn validate(&self, path: &str) -> Result<(), ScenarioError> {
        pos_q(&format!("{path}.area"), self.area)?;
        super::check::within::<Area>(
            &format!("{path}.area"),
            self.area.si,
            VALVE_AREA_RANGE,
            "a check valve's flow area, at most the largest piston's: the presets' are 2 to \
             100 mm^2",
        )?;
        super::check::discharge_coefficient(
            &format!("{path}.discharge_coefficient"),
            self.discharge_coefficient,
        )?;
        nonneg_q(&format!("{path}.cracking_pressure"), self.cracking_pressure)?;
        // a valve's cracking pressure and opening range are pressure differences, bounded by
        // the same limit as the pressures themselves (a unit typo otherwise runs silently)
        if let Some(q) = self.cracking_pressure.filter(|q| q.si > 0.0) {
            pressure_q(&format!("{path}.cracking_pressure"), q)?;
        }
        let range = self.opening_range.unwrap_or(Q::new(1e3));
        pos_q(&format!("{path}.opening_range"), range)?;
        pressure_q(&format!("{path}.opening_range"), range)?;
        Ok(())
    }
}

impl FpcScenario {
    /// Combustion-side piston area `A_e` \[m²\].
    pub fn combustion_area(&self) -> Result<f64, ScenarioError> {
        area_of(
            "combustion",
            self.combustion.area,
            self.combustion.bore,
            None,
        )
    }

    /// Compressor pumping area `A_c` \[m²\].
    pub fn compressor_area(&self) -> Result<f64, ScenarioError> {
        area_of(
            "compressor",
            self.compressor.area,
            self.compressor.bore,
            self.compressor.rod_diameter,
        )
    }

    /// Check every field that can be checked without the gas model: the `kind`, every number
    /// finite (NaN and ±∞ are refused by name, [`super::check::first_non_finite`]), and each
    /// field's range as `docs/scenario.md` lists it.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.kind != KIND {
            return Err(ScenarioError::invalid(
                "kind",
                format!("\"{}\"", self.kind),
                format!("must be \"{KIND}\" for a free-piston compressor scenario"),
            ));
        }
        super::check::name(&self.name)?;
        if let Some(e) = super::check::first_non_finite(self) {
            return Err(e);
        }
        let a = &self.ambient;
        ambient_pressure(a.pressure)?;
        ambient_temperature("ambient.temperature", a.temperature)?;
        let p = &self.piston;
        pos_q("piston.mass", p.mass)?;
        let stroke = pos_q("piston.stroke", p.stroke)?;
        super::check::within::<Length>(
            "piston.stroke",
            stroke,
            STROKE_RANGE,
            "a free piston's travel, from millimetres to a metre or two: the presets' 101.6 mm",
        )?;
        if let Auto::Given(x0) = p.initial_position {
            if !(x0.si >= 0.0 && x0.si < stroke) {
                return Err(ScenarioError::invalid(
                    "piston.initial_position",
                    length(x0.si),
                    format!("must lie in [0, stroke) = [0, {})", length(stroke)),
                ));
            }
        }
        nonneg_q("piston.viscous_friction", p.viscous_friction)?;
        nonneg_q("piston.coulomb_friction", p.coulomb_friction)?;
        if !(0.0..=1.0).contains(&p.restitution) {
            return Err(ScenarioError::invalid(
                "piston.restitution",
                p.restitution,
                "must lie between 0 and 1",
            ));
        }
        let c = &self.combustion;
        let swept = self.combustion_area()? * stroke;
        let dead = nonneg_q("combustion.dead_volume", c.dead_volume)?;
        let vol = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::VOLUME);
        super::check::at_most::<Volume>(
            "combustion.dead_volume",
            dead,
            MAX_DEAD_VOLUME_MULTIPLE * swept,
            &format!(
                "{MAX_DEAD_VOLUME_MULTIPLE} times the swept volume A_e · piston.stroke = {}, \
                 beyond which the charge hardly expands over the stroke",
                vol(swept)
            ),
        )?;
        if let Auto::Given(x0) = p.initial_position {
            if c.dead_volume.map_or(0.0, |q| q.si) + self.combustion_area()? * x0.si <= 0.0 {
                return Err(ScenarioError::invalid(
                    "piston.initial_position",
                    "0 mm",
                    "the combustion chamber needs a volume at the start: give a dead_volume or a position > 0",
                ));
            }
        }
        if let Some(g) = c.gamma {
            if !(g > 1.0 && g < 2.0) {
                return Err(ScenarioError::invalid(
                    "combustion.gamma",
                    g,
                    "must lie in (1, 2)",
                ));
            }
            if c.gas != GasModel::Perfect {
                return Err(ScenarioError::invalid(
                    "combustion.gamma",
                    g,
                    "only with gas = \"perfect\" (the NASA-7 mixture computes its own)",
                ));
            }
        }
        if let Some(r) = c.gas_constant {
            pos_q("combustion.gas_constant", r)?;
            if c.gas != GasModel::Perfect {
                return Err(ScenarioError::invalid(
                    "combustion.gas_constant",
                    freepiston_units::format_si(r.si, freepiston_units::Dimension::SPECIFIC_HEAT),
                    "only with gas = \"perfect\" (the NASA-7 mixture computes its own)",
                ));
            }
        }
        if !(c.equivalence_ratio > 0.0 && c.equivalence_ratio <= 3.0) {
            return Err(ScenarioError::invalid(
                "combustion.equivalence_ratio",
                c.equivalence_ratio,
                "must lie in (0, 3]",
            ));
        }
        match (c.start, c.initial_pressure) {
            (Start::Burned, Auto::Given(q)) => {
                burned_start_pressure(q, a.pressure)?;
            }
            (Start::Spark, Auto::Given(q)) => {
                pressure_q("combustion.initial_pressure", q)?;
            }
            (Start::Burned, Auto::Auto) => {
                return Err(ScenarioError::invalid(
                    "combustion.initial_pressure",
                    "\"eq20\"",
                    "a burned start needs the initial combustion pressure P_e0 (e.g. \"3548 kPa\")",
                ))
            }
            (Start::Spark, Auto::Auto) => {
                let t = c.target_pressure.ok_or(ScenarioError::Missing {
                    path: "combustion.target_pressure".into(),
                    example: Some(
                        "target_pressure = \"2.33 MPa\", the P_e0 that initial_pressure = \"eq20\" aims the injection at".into(),
                    ),
                })?;
                pressure_q("combustion.target_pressure", t)?;
            }
        }
        // (a target pressure the start does not use is still checked, as every given value)
        if let Some(t) = c.target_pressure {
            pressure_q("combustion.target_pressure", t)?;
        }
        if c.start == Start::Spark && c.initial_temperature.is_some() {
            return Err(ScenarioError::invalid(
                "combustion.initial_temperature",
                "(given)",
                "applies to a burned start only (combustion.start = \"burned\"); a spark start \
                 begins at combustion.charge_temperature (default: the ambient temperature), so \
                 remove it or set that",
            ));
        }
        if let Some(Auto::Given(t)) = c.initial_temperature {
            gas_temperature("combustion.initial_temperature", t)?;
        }
        if let Some(t) = c.charge_temperature {
            ambient_temperature("combustion.charge_temperature", t)?;
        }
        nonneg_q("combustion.spark_time", c.spark_time)?;
        // 0 or within the range: a negative duration is told both (not only "zero or greater")
        let burn = c.burn_duration.map_or(0.0, |q| q.si);
        if burn != 0.0 {
            super::check::within::<Time>(
                "combustion.burn_duration",
                burn,
                BURN_DURATION_RANGE,
                "a flame crosses a compressor's chamber in milliseconds, the \
                 riofrio-barth-experiment preset's 4 ms; a shorter burn is faster than the \
                 solver can step, and a longer one would not burn within a shot",
            )
            .map_err(|e| match e {
                ScenarioError::Invalid {
                    path,
                    value,
                    allowed,
                } => ScenarioError::Invalid {
                    path,
                    value,
                    allowed: format!(
                        "must be 0 (the charge burned at once at the spark, at constant volume) \
                         or {}",
                        allowed.trim_start_matches("must ")
                    ),
                },
                e => e,
            })?;
        }
        pos("combustion.wiebe_a", c.wiebe_a.unwrap_or(6.908))?;
        nonneg("combustion.wiebe_m", c.wiebe_m.unwrap_or(2.0))?;
        c.intake_valve.validate("combustion.intake_valve")?;
        let k = &self.compressor;
        let c_swept = if k.enabled {
            Some(self.compressor_area()? * stroke)
        } else {
            None
        };
        let c_dead = pos_q("compressor.dead_volume", k.dead_volume)?;
        if let Some(swept) = c_swept {
            let (lo, hi) = (
                MIN_COMPRESSOR_DEAD_FRACTION * swept,
                MAX_DEAD_VOLUME_MULTIPLE * swept,
            );
            super::check::within::<Volume>(
                "compressor.dead_volume",
                c_dead,
                (lo, hi),
                &format!(
                    "{MIN_COMPRESSOR_DEAD_FRACTION} to {MAX_DEAD_VOLUME_MULTIPLE} times the swept \
                     volume A_c · piston.stroke = {}, a compression ratio from 10 001 down to \
                     1.1, below which the compressor cannot deliver; the riofrio-barth preset's \
                     nearly ideal 0.1 mL is 3.5e-3 of it",
                    vol(swept)
                ),
            )?;
        }
        if let Some(g) = k.gamma {
            if !(g > 1.0 && g < 2.0) {
                return Err(ScenarioError::invalid(
                    "compressor.gamma",
                    g,
                    "must lie in (1, 2)",
                ));
            }
            if k.gas != GasModel::Perfect {
                return Err(ScenarioError::invalid(
                    "compressor.gamma",
                    g,
                    "only with gas = \"perfect\" (the NASA-7 air computes its own)",
                ));
            }
        }
        k.inlet_valve.validate("compressor.inlet_valve")?;
        k.delivery_valve.validate("compressor.delivery_valve")?;
        let r = &self.reservoir;
        pressure_q("reservoir.pressure", r.pressure)?;
        let kpa = |p: f64| freepiston_units::format_si(p, freepiston_units::Dimension::PRESSURE);
        // the compressor delivers into the reservoir (Eq. 5's stored energy is then positive);
        // below the ambient pressure it would store negative energy, as `analyze fpc` refuses
        if r.pressure.si < self.ambient.pressure.si {
            return Err(ScenarioError::invalid(
                "reservoir.pressure",
                kpa(r.pressure.si),
                format!(
                    "at least the ambient pressure (ambient.pressure = {}): the compressor \
                     delivers into it, e.g. \"653 kPa\"",
                    kpa(self.ambient.pressure.si)
                ),
            ));
        }
        // A matched start balances the combustion gas's expansion work against the work of
        // compressing the compressor's air up to this pressure and delivering it (Eq. 9 with
        // `FpcModel::new`'s dead volume): at the ambient pressure that work is zero, so no
        // start position matches it (the solve ends at an empty combustion chamber, x0 = 0,
        // and the shot runs to garbage). Above it, however little, the work is positive and
        // the match has its root.
        // (without a compressor there is nothing to match: that is refused on its own)
        if matches!(p.initial_position, Auto::Auto)
            && self.compressor.enabled
            && r.pressure.si <= a.pressure.si
        {
            return Err(ScenarioError::invalid(
                "reservoir.pressure",
                kpa(r.pressure.si),
                format!(
                    "must be above the ambient pressure (ambient.pressure = {}) for a matched \
                     start (piston.initial_position = \"matched\"): the match sets the \
                     expansion work equal to the work of compressing air up to this pressure, \
                     which is zero at the ambient pressure, so no start position matches; raise \
                     it (e.g. \"653 kPa\") or give piston.initial_position as a length",
                    kpa(self.ambient.pressure.si)
                ),
            ));
        }
        if let Some(t) = r.temperature {
            temperature_within(
                "reservoir.temperature",
                t,
                RESERVOIR_TEMPERATURE,
                "compressed air, from the air's 200 K to a metal vessel's 1500 K",
            )?;
        }
        match r.model {
            ReservoirModel::Finite => {
                let v = r.volume.ok_or(ScenarioError::Missing {
                    path: "reservoir.volume".into(),
                    example: Some(FINITE_RESERVOIR_VOLUME.into()),
                })?;
                pos_q("reservoir.volume", v)?;
                reservoir_volume(v)?;
            }
            ReservoirModel::Held => {
                if let Some(v) = r.volume {
                    return Err(ScenarioError::invalid(
                        "reservoir.volume",
                        freepiston_units::format_si(v.si, freepiston_units::Dimension::VOLUME),
                        "a held reservoir has no volume (remove it, or set reservoir.model = \"finite\")",
                    ));
                }
            }
        }
        nonneg_q("magnets.hold_force", self.magnets.hold_force)?;
        let d0 = pos_q(
            "magnets.decay_length",
            self.magnets.decay_length.unwrap_or(Q::new(1e-3)),
        )?;
        super::check::within::<Length>(
            "magnets.decay_length",
            d0,
            DECAY_LENGTH_RANGE,
            "the gap at which a magnet's force falls to a quarter: magnets' forces fall off over \
             millimetres, the presets' 1 mm",
        )?;
        let s = &self.simulation;
        let end_time = pos_q("simulation.end_time", s.end_time.unwrap_or(Q::new(0.2)))?;
        super::check::at_least::<Time>(
            "simulation.end_time",
            end_time,
            MIN_END_TIME,
            "a shot takes milliseconds: the riofrio-barth preset's piston turns back after \
             20 ms, and moves 35 µm in its first 100 µs",
        )?;
        // a spark after the end of the shot would leave it without combustion, all zeros
        if c.start == Start::Spark {
            let spark = c.spark_time.map_or(0.0, |q| q.si);
            if spark >= end_time {
                return Err(ScenarioError::invalid(
                    "combustion.spark_time",
                    freepiston_units::format_si(spark, freepiston_units::Dimension::TIME),
                    format!(
                        "must come before simulation.end_time ({}), or the shot ends before it fires",
                        freepiston_units::format_si(end_time, freepiston_units::Dimension::TIME)
                    ),
                ));
            }
        }
        let (lo, hi) = RTOL_RANGE;
        if !(s.rtol >= lo && s.rtol <= hi) {
            return Err(ScenarioError::invalid(
                "simulation.rtol",
                s.rtol,
                format!(
                    "must lie in [{lo:e}, {hi:e}]; above {hi:e} the shot's results move with \
                     the tolerance (the riofrio-barth preset's eta_sys by 0.19 % at 1e-5, and at \
                     1e-3 it reaches the compressor head)"
                ),
            ));
        }
        super::hcci::check_laminar_ratio(s.laminar_pressure_ratio)?;
        super::check::count("simulation.shots", s.shots, SHOTS_RANGE)?;
        super::check::count("simulation.max_steps", s.max_steps, MAX_STEPS_RANGE)?;
        if s.shots > 1 && r.model != ReservoirModel::Finite {
            return Err(ScenarioError::invalid(
                "simulation.shots",
                s.shots,
                "must be 1 with a held reservoir, which does not change from shot to shot (for repeated shots set reservoir.model = \"finite\")",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pressure just above the limit is shown with the digits that set it apart from the
    /// limit; one far above it keeps the 4 digits and the kPa hint.
    #[test]
    fn a_pressure_just_above_the_limit_is_told_apart_from_it() {
        let e = at_most_max_pressure("reservoir.pressure", 100.001e6)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("= 100.001 MPa:") && e.contains("at most 100 MPa"),
            "{e}"
        );
        assert!(!e.contains("meant"), "{e}");
        let e = at_most_max_pressure("reservoir.pressure", 3548e6)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("= 3.548 GPa:") && e.contains("3.548 MPa meant"),
            "{e}"
        );
        assert_eq!(
            at_most_max_pressure("reservoir.pressure", 100e6).unwrap(),
            100e6
        );
        // far beyond it: written plainly, in Pa (it was "1e9 YPa"), and no unit typo is
        // suggested (it was "1000000 YPa meant?", itself far beyond the limit)
        let e = at_most_max_pressure("ambient.pressure", 1e33)
            .unwrap_err()
            .to_string();
        assert!(e.contains("= 1e33 Pa: must be at most 100 MPa"), "{e}");
        assert!(!e.contains("meant") && !e.contains("YPa"), "{e}");
    }
}
