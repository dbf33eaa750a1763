//! Scenario schema of the miniature HCCI free-piston engine compressor of Tian, Kittelson &
//! Durfee (2009) (`kind = "hcci-free-piston-engine"`).
//!
//! One moving part: the engine piston (bore `B`) and the compressor piston on one rod, with a
//! metal rebound spring. `x` is measured from the cylinder head towards bottom dead centre:
//! - cylinder `V = V_clearance + A_e x`, with piston-uncovered exhaust and transfer ports;
//! - crankcase below the engine piston `V = V_crankcase(x=0) − A_e x`, fed through a reed valve
//!   from the carburettor, which mixes the fuel into the intake air;
//! - compressor `V = V_clearance,c + A_c (x_max − x)`, compressing on the power stroke through
//!   inlet and delivery check valves into the reservoir; the back of the compressor piston sees
//!   the atmosphere;
//! - end stops at the head (`x = 0`) and at the end of travel (`x_max`).
//!
//! Every field is documented with its unit, default and range in `docs/scenario.md`.

use serde::{Deserialize, Serialize};

use super::check::{at_least, discharge_coefficient, within};
use super::fpc::{Ambient, GasModel, ReservoirModel, Valve};
use super::quantity::{
    Auto, Damping, Length, Mass, Pressure, Stiffness, Temperature, Time, AUTO, Q,
};
use super::quantity::{Frequency, SpecificEnergy, Velocity, Volume};
use super::ScenarioError;

fn nasa7() -> GasModel {
    GasModel::Nasa7
}

/// The HCCI engine-compressor scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciScenario {
    /// Always `"hcci-free-piston-engine"`.
    pub kind: String,
    /// Short name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Surroundings.
    #[serde(default)]
    pub ambient: Ambient,
    /// The moving part.
    pub piston: HcciPiston,
    /// The combustion cylinder.
    pub cylinder: Cylinder,
    /// The crankcase and its reed valve.
    pub crankcase: Crankcase,
    /// Fuel mixed into the intake air.
    pub carburettor: Carburettor,
    /// Ignition and burn.
    pub combustion: HcciCombustion,
    /// The rebound spring.
    pub spring: Spring,
    /// The compressor.
    pub compressor: HcciCompressor,
    /// Where the compressed air goes.
    pub reservoir: HcciReservoir,
    /// Run control.
    #[serde(default)]
    pub simulation: HcciSimulation,
    /// A state to start from instead of the documented start (`piston.initial_position` and
    /// the fresh charge): the engine's state at the start of a cycle of an earlier run, as
    /// `freepiston simulate` writes it into `restart.toml`. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<Restart>,
}

/// The `[restart]` table: an engine state to start a run from, written by `freepiston
/// simulate` (`restart.toml`, the scenario with this table added) at the start of the run's
/// last complete cycle (the trapping of its charge).
///
/// Only the physical state is given, in SI, by the names of [`crate::network::Network::state_names`]:
/// every chamber's species masses \[kg\], internal energy \[J\] and fresh-charge mass \[kg\]
/// (`chamber.cylinder.mass.O2`, `chamber.cylinder.internal_energy`,
/// `chamber.cylinder.fresh_mass`), and every body's position \[m\] and velocity \[m/s\]
/// (`body.piston.position`, `body.reed.velocity`). The accounting states (work, heat, flows,
/// the ignition integral) start from zero, and the discrete modes follow from the state: the
/// ignition integral is armed when the piston covers the exhaust port, a body at rest on a
/// stop with the net force into it is held there. The state may come from another design of
/// the same engine (a sweep started from the preset's limit cycle): the gas keeps its masses
/// and energies, so its pressures follow the new volumes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restart {
    /// Where the state came from (free text).
    #[serde(default)]
    pub source: String,
    /// The state's values by name, in SI.
    pub state: std::collections::BTreeMap<String, f64>,
}

/// The fastest body velocity a `[restart]` state may hold \[m/s\].
pub const MAX_RESTART_SPEED: f64 = 100.0;

impl Restart {
    /// The checks of the values that need no network: every mass zero or more, a chamber's
    /// fresh-charge mass at most its gas mass, the piston inside its travel `(0, travel)` and
    /// the reed between its seat and its retainer `[0, max_lift]` \[m\]. They assume the
    /// names are the engine's own ([`crate::network::Network::restart_names`]: a chamber's gas
    /// is the sum of its species masses, so one missing would make it look too small), so
    /// [`crate::hcci::HcciModel::new`] runs them after that check and before the network
    /// evaluates the state ([`crate::network::Network::restart_state`]).
    pub fn validate(&self, travel: f64, max_lift: f64) -> Result<(), ScenarioError> {
        for (name, &v) in &self.state {
            let path = format!("restart.state.{name}");
            let is_mass = name.contains(".mass.") || name.ends_with(".fresh_mass");
            if is_mass && v < 0.0 {
                return Err(ScenarioError::invalid(
                    path,
                    format!("{v:e} kg"),
                    "a mass must be zero or more",
                ));
            }
            if name.starts_with("body.")
                && name.ends_with(".velocity")
                && v.abs() > MAX_RESTART_SPEED
            {
                return Err(ScenarioError::invalid(
                    path,
                    format!("{v} m/s"),
                    format!(
                        "must be at most {MAX_RESTART_SPEED} m/s either way: faster than any \
                         piston or reed of these engines moves (the preset's piston peaks at \
                         8.3 m/s)"
                    ),
                ));
            }
            if name == "body.piston.position" && !(v > 0.0 && v < travel) {
                return Err(ScenarioError::invalid(
                    path,
                    mm(v),
                    format!("must lie strictly inside the travel (0, {})", mm(travel)),
                ));
            }
        }
        for (name, &v) in &self.state {
            let Some(chamber) = name
                .strip_prefix("chamber.")
                .and_then(|n| n.strip_suffix(".fresh_mass"))
            else {
                continue;
            };
            let prefix = format!("chamber.{chamber}.mass.");
            let gas: f64 = self
                .state
                .iter()
                .filter(|(k, _)| k.starts_with(&prefix))
                .map(|(_, m)| m)
                .sum();
            // (the run's own states satisfy it to round-off)
            if v > gas * (1.0 + 1e-9) {
                return Err(ScenarioError::invalid(
                    format!("restart.state.{name}"),
                    format!("{v:e} kg"),
                    format!(
                        "the fresh charge cannot exceed the chamber's gas, {gas:e} kg (the sum of its `{prefix}*`)"
                    ),
                ));
            }
        }
        if let Some(&x) = self.state.get("body.reed.position") {
            if !(0.0..=max_lift * (1.0 + 1e-9)).contains(&x) {
                return Err(ScenarioError::invalid(
                    "restart.state.body.reed.position",
                    mm(x),
                    format!(
                        "must lie between the seat (0) and the retainer (crankcase.reed.max_lift, {})",
                        mm(max_lift)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The moving part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciPiston {
    /// Moving mass (engine piston, rod, compressor piston).
    pub mass: Q<Mass>,
    /// Engine bore `B`.
    pub bore: Q<Length>,
    /// Travel from the head (`x = 0`) to the end stop `x_max`.
    pub travel: Q<Length>,
    /// Start position.
    pub initial_position: Q<Length>,
    /// Start velocity (positive towards BDC). Default 0.
    #[serde(default)]
    pub initial_velocity: Option<Q<Velocity>>,
    /// Viscous friction. Default 0.
    #[serde(default)]
    pub viscous_friction: Option<Q<Damping>>,
    /// Coefficient of restitution at the head and the end stop. Default 0.3.
    #[serde(default)]
    pub restitution: Option<f64>,
}

/// A piston-uncovered port.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Port {
    /// Position of the port's edge (it opens for `x` beyond it).
    pub open_position: Q<Length>,
    /// Total window width.
    pub width: Q<Length>,
    /// Window height.
    pub height: Q<Length>,
    /// Discharge coefficient. Default 0.7.
    #[serde(default)]
    pub discharge_coefficient: Option<f64>,
}

/// Scavenging model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScavengingSpec {
    /// Weight of perfect displacement against perfect mixing, 0–1. Default 0.5.
    #[serde(default)]
    pub displacement: Option<f64>,
    /// Short-circuit fraction of the transfer flow, 0–1. Default 0.1.
    #[serde(default)]
    pub short_circuit: Option<f64>,
}

/// Heat-transfer model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeatModel {
    /// Annand's correlation with radiation.
    Annand,
    /// No heat transfer.
    Adiabatic,
}

/// Heat transfer in the cylinder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeatTransferSpec {
    /// `"annand"` or `"adiabatic"`. Default annand.
    #[serde(default = "annand")]
    pub model: HeatModel,
    /// Annand `a`. Default 0.49.
    #[serde(default)]
    pub a: Option<f64>,
    /// Annand `b`. Default 0.7.
    #[serde(default)]
    pub b: Option<f64>,
    /// Radiation coefficient while burning, multiple of σ. Default 0.576.
    #[serde(default)]
    pub c_burning: Option<f64>,
    /// Radiation coefficient otherwise. Default 0.
    #[serde(default)]
    pub c_other: Option<f64>,
    /// Mean piston speed `2 S N`, or `"auto"` (from the nominal stroke and frequency). Default auto.
    #[serde(default, deserialize_with = "super::quantity::auto_is_default")]
    pub mean_piston_speed: Option<Auto<Velocity, AUTO>>,
}

fn annand() -> HeatModel {
    HeatModel::Annand
}

/// Piston–cylinder gap leakage.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeakageSpec {
    /// Whether there is leakage. Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Radial clearance at the head end.
    pub gap_tdc: Q<Length>,
    /// Radial clearance at the end of travel (taper). Default = gap_tdc.
    #[serde(default)]
    pub gap_bdc: Option<Q<Length>>,
    /// Sealing length of the land.
    pub length: Q<Length>,
    /// Oil-sealing parameter φ, 0 (dry) to 1 (sealed). Default 0.
    #[serde(default)]
    pub oil_sealing: Option<f64>,
}

impl LeakageSpec {
    /// Radial clearance at the end of travel \[m\] (the head-end gap when no taper is given).
    pub fn gap_bdc_si(&self) -> f64 {
        self.gap_bdc.unwrap_or(self.gap_tdc).si
    }
    /// Oil-sealing parameter φ (0, dry, when not given).
    pub fn oil_sealing_or_dry(&self) -> f64 {
        self.oil_sealing.unwrap_or(0.0)
    }
}

fn yes() -> bool {
    true
}

/// The combustion cylinder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Volume at the head (`x = 0`).
    pub clearance_volume: Q<Volume>,
    /// Gas model. Default nasa7.
    #[serde(default = "nasa7")]
    pub gas: GasModel,
    /// Wall temperature. Default 450 K.
    #[serde(default)]
    pub wall_temperature: Option<Q<Temperature>>,
    /// Exhaust port (to the atmosphere through the silencer).
    pub exhaust_port: Port,
    /// Transfer port (from the crankcase).
    pub transfer_port: Port,
    /// Scavenging model. Default δ = 0.5, σ = 0.1.
    #[serde(default)]
    pub scavenging: Option<ScavengingSpec>,
    /// Heat transfer. Default Annand.
    #[serde(default)]
    pub heat_transfer: Option<HeatTransferSpec>,
    /// Gap leakage to the crankcase.
    #[serde(default)]
    pub leakage: Option<LeakageSpec>,
}

/// The reed valve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReedSpec {
    /// Free length of the cantilever.
    pub length: Q<Length>,
    /// Width.
    pub width: Q<Length>,
    /// Thickness.
    pub thickness: Q<Length>,
    /// Young's modulus. Default 200 GPa (steel).
    #[serde(default)]
    pub youngs_modulus: Option<Q<Pressure>>,
    /// Density [kg/m³]. Default 7850.
    #[serde(default)]
    pub density: Option<f64>,
    /// Damping ratio ζ. Default 0.05.
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Lift at the retainer.
    pub max_lift: Q<Length>,
    /// Port width under the reed (tip curtain).
    pub port_width: Q<Length>,
    /// Port length under the reed (side gaps).
    pub port_length: Q<Length>,
    /// Discharge coefficient. Default 0.7.
    #[serde(default)]
    pub discharge_coefficient: Option<f64>,
    /// Coefficient of restitution at seat and retainer. Default 0.3.
    #[serde(default)]
    pub restitution: Option<f64>,
}

/// The crankcase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crankcase {
    /// Volume when the piston is at the head (`x = 0`); it shrinks by `A_e x`.
    pub volume_at_head: Q<Volume>,
    /// The reed valve.
    pub reed: ReedSpec,
}

/// The carburettor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Carburettor {
    /// Fuel species (`"NC12H26"` stands in for kerosene-based model diesel fuel, `"NC7H16"`).
    pub fuel: String,
    /// Equivalence ratio of the mixture.
    pub equivalence_ratio: f64,
    /// Heating value to release per kg of fuel (default: the species' own LHV).
    #[serde(default)]
    pub lhv: Option<Q<SpecificEnergy>>,
    /// Intake pressure. Default ambient.
    #[serde(default)]
    pub pressure: Option<Q<Pressure>>,
}

/// The ignition integral's coefficients (the block `fit-ignition` writes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IgnitionSpec {
    /// Always `"arrhenius-integral"`.
    pub model: String,
    /// Pre-factor `C1`, with concentrations in mol/m³ and the integrand in mol/(m³ s).
    pub c1: f64,
    /// `C2` \[K\], negative.
    pub c2: f64,
    /// Temperature exponent.
    pub n: f64,
    /// Fuel exponent.
    pub a: f64,
    /// O₂ exponent.
    pub b: f64,
    /// Threshold [mol/m³].
    pub threshold: f64,
    /// Where the coefficients came from.
    #[serde(default)]
    pub source: String,
}

impl IgnitionSpec {
    /// The coefficients as the kinetics crate's fit and model take them.
    pub fn coefficients(&self) -> freepiston_kinetics::IgnitionIntegralCoefficients {
        freepiston_kinetics::IgnitionIntegralCoefficients {
            c1: self.c1,
            c2: self.c2,
            n: self.n,
            a: self.a,
            b: self.b,
            threshold: self.threshold,
        }
    }
}

/// The Wiebe burn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BurnSpec {
    /// Burn duration.
    pub duration: Q<Time>,
    /// Wiebe `a`. Default 5.
    #[serde(default)]
    pub a: Option<f64>,
    /// Wiebe `m`. Default 2.
    #[serde(default)]
    pub m: Option<f64>,
}

/// Ignition and burn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciCombustion {
    /// The ignition integral.
    pub ignition: IgnitionSpec,
    /// The burn after ignition.
    pub burn: BurnSpec,
}

/// The rebound spring `F = −k (x − x_free)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// Stiffness.
    pub stiffness: Q<Stiffness>,
    /// Position at which the spring is relaxed (negative: preloaded towards the head).
    pub free_position: Q<Length>,
}

/// The compressor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciCompressor {
    /// Compressor bore.
    pub bore: Q<Length>,
    /// Volume left at the end of travel (`x_max`).
    pub clearance_volume: Q<Volume>,
    /// Gas model. Default nasa7.
    #[serde(default = "nasa7")]
    pub gas: GasModel,
    /// Inlet check valve.
    pub inlet_valve: Valve,
    /// Delivery check valve.
    pub delivery_valve: Valve,
    /// Gap leakage to the atmosphere (optional).
    #[serde(default)]
    pub leakage: Option<LeakageSpec>,
    /// Initial pressure (the starting valves can pre-charge it). Default ambient.
    #[serde(default)]
    pub initial_pressure: Option<Q<Pressure>>,
}

/// The reservoir.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciReservoir {
    /// `"held"` or `"finite"`.
    pub model: ReservoirModel,
    /// Held (delivery) pressure, or the initial pressure of a finite reservoir.
    pub pressure: Q<Pressure>,
    /// Finite reservoir volume.
    #[serde(default)]
    pub volume: Option<Q<Volume>>,
}

/// Run control.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HcciSimulation {
    /// Most cycles to run. Default 300; in [`MAX_CYCLES_RANGE`].
    #[serde(default = "max_cycles", deserialize_with = "read_max_cycles")]
    pub max_cycles: usize,
    /// Relative cycle-to-cycle change of frequency, peak pressure, indicated work and delivery
    /// pressure (a finite reservoir's) below which a cycle counts as converged. Default 1e-3.
    #[serde(default = "conv_tol")]
    pub convergence_tolerance: f64,
    /// Consecutive converged cycles needed. Default 5; in [`CONVERGED_CYCLES_RANGE`].
    #[serde(default = "conv_cycles", deserialize_with = "read_converged_cycles")]
    pub converged_cycles: usize,
    /// Longest simulated time. Default 2 s.
    #[serde(default)]
    pub end_time: Option<Q<Time>>,
    /// Relative tolerance of the integrator [-]. Default 1e-7; in [`RTOL_RANGE`] (1e-12 to
    /// 1e-6).
    #[serde(default = "rtol")]
    pub rtol: f64,
    /// Frequency used only to size the first integration segment and the default mean piston
    /// speed \[Hz\] (`"300 Hz"`, `"18000 rpm"`, or a bare number in Hz). Default 300 Hz.
    #[serde(default = "nominal_f")]
    pub nominal_frequency: Q<Frequency>,
    /// Pressure ratio `p_down/p_up` above which every port's, valve's and reed's nozzle law
    /// turns linear (the regularisation near `Δp → 0`, models.md §7) [-]. Default 0.999; in
    /// [0.99, 0.9999]. On the plain port laws lower values make the equalising chambers less
    /// stiff and the run faster, at some cost in fidelity; with the ports relaxed
    /// (`port_relaxation_time`) the width hardly changes the work (docs/performance.md).
    #[serde(default = "laminar_ratio")]
    pub laminar_pressure_ratio: f64,
    /// Time constant over which a port flow on its linear branch relaxes the pressure
    /// difference towards its law, instead of equalising it within a microsecond (the
    /// stiffness of the open ports; `network/relaxation.rs`, docs/performance.md) \[s\].
    /// Default 5 µs; in [0, 50 µs]; 0 keeps every port on its plain law.
    #[serde(default = "port_relaxation")]
    pub port_relaxation_time: Q<Time>,
    /// Most accepted integration steps of the whole run. Default 500 000 (the preset takes
    /// about 5000; each recorded step holds ~0.7 kB, so the limit also bounds the
    /// memory, to about 0.35 GB); in [1000, 100 000 000]. A run that reaches it ends as failed
    /// at that time with what it computed (a design whose spring or gas spring oscillates far
    /// faster than the engine should, say).
    #[serde(default = "max_steps", deserialize_with = "read_max_steps")]
    pub max_steps: usize,
}

/// Accepted `simulation.max_cycles`: at least 3 (a cycle to start, one to measure, one to
/// compare it with), at most 100 000.
pub const MAX_CYCLES_RANGE: (usize, usize) = (3, 100_000);
/// Accepted `simulation.converged_cycles`: at least 1, at most as many as `max_cycles` may be.
pub const CONVERGED_CYCLES_RANGE: (usize, usize) = (1, 100_000);
/// Accepted `simulation.max_steps` (the preset takes about 5000 steps).
pub const MAX_STEPS_RANGE: (usize, usize) = (1_000, 100_000_000);

fn read_max_cycles<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    super::quantity::count(d, MAX_CYCLES_RANGE)
}
fn read_converged_cycles<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    super::quantity::count(d, CONVERGED_CYCLES_RANGE)
}
fn read_max_steps<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    super::quantity::count(d, MAX_STEPS_RANGE)
}

fn max_cycles() -> usize {
    300
}
fn max_steps() -> usize {
    500_000
}
fn conv_tol() -> f64 {
    1e-3
}
fn conv_cycles() -> usize {
    5
}
fn rtol() -> f64 {
    1e-7
}

/// Accepted `simulation.rtol` of an HCCI scenario. Above 1e-6 the cycle-to-cycle scatter of the
/// integration (a few 1e-4 of the metrics at 3e-6) approaches the convergence test's 1e-3, the
/// per-cycle energy audit leaves 1e-6 (5e-6 at 3e-6), and from 1e-5 on the preset no longer
/// converges and then fails on the burn's fuel mass, or, looser still, runs for minutes into its
/// step limit (docs/performance.md, "The tolerance"); 1e-6 is 1.3× faster than the default for
/// results within 3e-4 of it.
pub const RTOL_RANGE: (f64, f64) = (1e-12, 1e-6);
fn nominal_f() -> Q<Frequency> {
    Q::new(300.0)
}
fn laminar_ratio() -> f64 {
    crate::network::DEFAULT_LAMINAR_RATIO
}
fn port_relaxation() -> Q<Time> {
    Q::new(crate::network::DEFAULT_PORT_RELAXATION)
}

impl Default for HcciSimulation {
    fn default() -> Self {
        Self {
            max_cycles: max_cycles(),
            max_steps: max_steps(),
            convergence_tolerance: conv_tol(),
            converged_cycles: conv_cycles(),
            end_time: None,
            rtol: rtol(),
            nominal_frequency: nominal_f(),
            laminar_pressure_ratio: laminar_ratio(),
            port_relaxation_time: port_relaxation(),
        }
    }
}

/// Accepted `simulation.nominal_frequency` \[Hz\]: these engines run at a few hundred Hz (the
/// preset at 300 Hz, `design hcci` targets 20 Hz to 2 kHz). The frequency sizes the
/// integration's segments, the automatic mean piston speed of Annand's heat transfer (2 × the
/// exhaust port's `open_position` × it: 0.01 m/s at 1 Hz) and the 20 periods without a cycle
/// after which a run is called stalled (60 µs at 1 MHz, which called the preset stalled), so
/// a value far from the engine's is a unit typo (rpm written as Hz).
pub const NOMINAL_FREQUENCY_RANGE: (f64, f64) = (10.0, 5_000.0);

/// `simulation.nominal_frequency` \[Hz\] in [`NOMINAL_FREQUENCY_RANGE`]; above it, a value
/// that reads as rpm within the range is suggested as meant.
fn nominal_frequency(f: f64) -> Result<f64, ScenarioError> {
    let (lo, hi) = NOMINAL_FREQUENCY_RANGE;
    if (lo..=hi).contains(&f) {
        return Ok(f);
    }
    let hz = |f: f64| freepiston_units::format_si(f, freepiston_units::Dimension::FREQUENCY);
    let rpm = if f > hi && (lo..=hi).contains(&(f / 60.0)) {
        format!("; \"{f} rpm\" ({}) meant?", hz(f / 60.0))
    } else {
        String::new()
    };
    Err(ScenarioError::invalid(
        "simulation.nominal_frequency",
        freepiston_units::format_exact(f, freepiston_units::Dimension::FREQUENCY),
        format!(
            "must lie between {} and {} (the engine's running frequency, a few hundred Hz for \
             these engines: the preset's 300 Hz; it sizes the integration's segments, the \
             automatic mean piston speed of the heat transfer and the 20 periods after which \
             a run is called stalled){rpm}",
            hz(lo),
            hz(hi)
        ),
    ))
}

/// Accepted reed densities \[kg/m³\]: from light polymers and composites (~900) to the
/// densest metals (tungsten 19 300), with margin.
pub const REED_DENSITY_RANGE: (f64, f64) = (500.0, 25_000.0);

/// Accepted `piston.bore` and `compressor.bore` \[m\]: a miniature engine's, of millimetres
/// (the preset's 7 mm and 10 mm; `design hcci` takes 2 to 30 mm). Outside it the value is a
/// unit typo (`"7 um"`, or a bare `7`, read in metres).
pub const BORE_RANGE: (f64, f64) = (1e-3, 0.1);

/// Accepted `piston.travel` \[m\]: 0.1 mm to 200 mm, twice the largest bore (the preset's
/// 9 mm).
pub const TRAVEL_RANGE: (f64, f64) = (1e-4, 0.2);

/// The narrowest port window and port under the reed \[m\]: 10 µm, the scale of the piston's
/// clearance in its bore; a narrower opening passes no flow that matters.
pub const MIN_OPENING: f64 = 1e-5;

/// Accepted reed `length` and `width` \[m\]: a reed petal of millimetres (the preset's 8 mm
/// by 6 mm), at most twice the largest bore. A reed of 1e30 mm ran, with a broken energy
/// audit.
pub const REED_SIZE_RANGE: (f64, f64) = (1e-4, 0.2);

/// Accepted reed `thickness` \[m\]: a thin plate, 1 µm to 5 mm (steel reeds are 0.05 to
/// 0.3 mm thick, composite ones to about 1 mm; the preset's 0.1 mm).
pub const REED_THICKNESS_RANGE: (f64, f64) = (1e-6, 5e-3);

/// The least reed `max_lift` \[m\]: 1 µm (the preset's 0.4 mm); at most the reed's length,
/// since a cantilever's tip cannot rise by more. A lift of 1e-30 mm ran at 1390 Hz with a
/// delivery ratio of 67.
pub const MIN_REED_LIFT: f64 = 1e-6;

/// Accepted reed `youngs_modulus` \[Pa\]: a solid's, from polymers (about 2 GPa) to diamond
/// (1.05 TPa); steel's is 200 GPa. A value in MPa for GPa is refused.
pub const YOUNGS_MODULUS_RANGE: (f64, f64) = (1e9, 1.2e12);

/// Accepted `cylinder.clearance_volume` as a fraction of the swept volume `A_e · travel`:
/// a geometric compression ratio from 2 to 10 001 (the preset's clearance is 1/231 of its
/// swept volume; an HCCI engine needs a ratio of 10 or more).
pub const CLEARANCE_FRACTION_RANGE: (f64, f64) = (1e-4, 1.0);

/// The largest `crankcase.volume_at_head` as a multiple of the swept volume: 100, a crankcase
/// compression ratio of 1.01, which pumps almost no charge (two-strokes have 1.3 to 1.6; the
/// preset 1.53).
pub const MAX_CRANKCASE_MULTIPLE: f64 = 100.0;

/// Accepted `compressor.clearance_volume` as a fraction of the compressor's swept volume
/// `A_c · travel` (the preset's is 1/71 of it): above 10 times it the compressor's
/// compression ratio is below 1.1, and it cannot deliver at all.
pub const COMPRESSOR_CLEARANCE_FRACTION_RANGE: (f64, f64) = (1e-4, 10.0);

/// Accepted leakage `length` \[m\], a piston land's: 0.1 mm to 100 mm (the preset's 4 mm).
pub const LAND_LENGTH_RANGE: (f64, f64) = (1e-4, 0.1);

/// Accepted `combustion.burn.duration` \[s\]: 1 µs to 100 ms. HCCI burns take tens of µs to
/// a millisecond (the preset's 0.15 ms); 100 ms is a whole cycle of the slowest engine the
/// nominal frequency allows (10 Hz).
pub const BURN_DURATION_RANGE: (f64, f64) = (1e-6, 0.1);

/// `v` [SI, in `unit`] must be finite and above zero; the message shows the value in the
/// units a person reads (`-250 g`, `-3 µm`), not as a bare SI number.
fn pos(path: &str, v: f64, unit: &str) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(
            path,
            si_text(v, unit),
            if v.is_finite() {
                "must be greater than zero"
            } else {
                super::check::NOT_FINITE
            },
        ))
    }
}

/// An SI value in `unit` (`"kg"`, `"m^3"`) as a person reads it (`format_si`).
fn si_text(v: f64, unit: &str) -> String {
    match freepiston_units::parse_quantity(&format!("1 {unit}")) {
        Ok(q) => freepiston_units::format_si(v, q.dimension),
        Err(_) => format!("{v} {unit}"),
    }
}

/// A length [m] in millimetres for a message, rounded to 12 significant digits so that the
/// binary round-off of the unit conversion does not show (`9 mm`, not `9.000000000000002 mm`).
fn mm(x: f64) -> String {
    let v: f64 = format!("{:.11e}", x * 1e3).parse().unwrap_or(x * 1e3);
    // (far from a millimetre, with an exponent: `1e-27 mm`, not 27 zeros)
    format!("{} mm", super::check::plain_number(v))
}

fn frac(path: &str, v: f64) -> Result<f64, ScenarioError> {
    super::check::finite(path, v, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(path, v, "must lie between 0 and 1"))
    }
}

/// The `kind` of an HCCI engine scenario.
pub const KIND: &str = "hcci-free-piston-engine";

/// The farthest `spring.free_position` may lie from the head, either way \[m\]: a metre, a
/// hundred times the travel of these engines.
pub const MAX_SPRING_FREE_POSITION: f64 = 1.0;

/// Accepted `combustion.ignition.c2` \[K\]: negative (`C2 = −E_a/R_u`, an activated ignition)
/// and at least −80 000 K (E_a ≈ 665 kJ/mol, well above the 100–250 kJ/mol of hydrocarbon
/// autoignition), the range `fit-ignition` searches; the upper end is excluded.
pub const IGNITION_C2_RANGE: (f64, f64) = (-80_000.0, 0.0);

/// Accepted `combustion.ignition.n` [-], the temperature exponent: `fit-ignition`'s search
/// range. The modified Arrhenius exponents of mechanisms lie within a few units of 0, and
/// `T^n` over the gas data's 200–6000 K stays far from overflow.
pub const IGNITION_N_RANGE: (f64, f64) = (-6.0, 6.0);

/// Accepted `combustion.ignition.a` and `b` [-], the fuel and O₂ reaction orders: global rate
/// laws of hydrocarbon oxidation have orders from −0.3 (methane's fuel order, Westbrook &
/// Dryer 1981) to about 2; `fit-ignition` fits within [0, 3].
pub const IGNITION_ORDER_RANGE: (f64, f64) = (-1.0, 3.0);

/// The scenario field of each network element's parameter of the HCCI engine
/// ([`HcciModel::network`](crate::hcci::HcciModel::network)'s names), for
/// [`super::check::network_error`].
const NETWORK_FIELDS: &[super::check::FieldOf] = &[
    ("body \"piston\"", "*", "piston", ""),
    ("body \"reed\"", "mass", "crankcase.reed", "kg"),
    ("reed", "*", "crankcase.reed", ""),
    ("reed port", "width", "crankcase.reed.port_width", "m"),
    ("reed port", "length", "crankcase.reed.port_length", "m"),
    ("reed port", "*", "crankcase.reed", ""),
    ("spring \"reed\"", "stiffness", "crankcase.reed", "N/m"),
    (
        "end stop \"reed_seat\"",
        "restitution",
        "crankcase.reed.restitution",
        "",
    ),
    (
        "end stop \"reed_retainer\"",
        "restitution",
        "crankcase.reed.restitution",
        "",
    ),
    (
        "end stop \"reed_retainer\"",
        "position",
        "crankcase.reed.max_lift",
        "m",
    ),
    ("end stop \"head\"", "restitution", "piston.restitution", ""),
    ("end stop \"end\"", "restitution", "piston.restitution", ""),
    ("end stop \"end\"", "position", "piston.travel", "m"),
    ("port \"exhaust\"", "*", "cylinder.exhaust_port", ""),
    ("port \"transfer\"", "*", "cylinder.transfer_port", ""),
    ("leakage \"leakage\"", "bore", "piston.bore", "m"),
    ("leakage \"leakage\"", "stroke", "piston.travel", "m"),
    (
        "leakage \"leakage\"",
        "wall_temperature",
        "cylinder.wall_temperature",
        "K",
    ),
    ("leakage \"leakage\"", "*", "cylinder.leakage", ""),
    (
        "leakage \"compressor_leakage\"",
        "bore",
        "compressor.bore",
        "m",
    ),
    (
        "leakage \"compressor_leakage\"",
        "stroke",
        "piston.travel",
        "m",
    ),
    (
        "leakage \"compressor_leakage\"",
        "wall_temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "leakage \"compressor_leakage\"",
        "*",
        "compressor.leakage",
        "",
    ),
    ("spring \"spring\"", "*", "spring", ""),
    ("Wiebe burn", "*", "combustion.burn", ""),
    (
        "chamber \"cylinder\"",
        "volume",
        "cylinder.clearance_volume",
        "m^3",
    ),
    (
        "chamber \"crankcase\"",
        "volume",
        "crankcase.volume_at_head",
        "m^3",
    ),
    (
        "chamber \"compressor\"",
        "volume",
        "compressor.clearance_volume",
        "m^3",
    ),
    (
        "chamber \"compressor\"",
        "pressure",
        "compressor.initial_pressure",
        "Pa",
    ),
    (
        "chamber \"reservoir\"",
        "pressure",
        "reservoir.pressure",
        "Pa",
    ),
    ("chamber \"reservoir\"", "volume", "reservoir.volume", "m^3"),
    (
        "boundary \"reservoir\"",
        "pressure",
        "reservoir.pressure",
        "Pa",
    ),
    (
        "boundary \"carburettor\"",
        "pressure",
        "carburettor.pressure",
        "Pa",
    ),
    ("chamber \"cylinder\"", "pressure", "ambient.pressure", "Pa"),
    (
        "chamber \"crankcase\"",
        "pressure",
        "ambient.pressure",
        "Pa",
    ),
    (
        "boundary \"atmosphere\"",
        "pressure",
        "ambient.pressure",
        "Pa",
    ),
    (
        "chamber \"cylinder\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "chamber \"crankcase\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "chamber \"compressor\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "chamber \"reservoir\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "boundary \"reservoir\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "boundary \"atmosphere\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
    (
        "boundary \"carburettor\"",
        "temperature",
        "ambient.temperature",
        "K",
    ),
];

/// A network error of the HCCI engine as a scenario error naming the field
/// ([`super::check::network_error`]; `hcci::simulate`, [`crate::evaluate::evaluate`] and
/// [`super::Scenario::check`]).
pub fn network_error(e: &crate::error::SimError) -> ScenarioError {
    super::check::network_error(
        e,
        &[NETWORK_FIELDS, super::check::COMPRESSOR_VALVES].concat(),
    )
}

/// The stiffest rebound spring a scenario may have \[N/m\] (`spring.stiffness`).
pub const MAX_SPRING_STIFFNESS: f64 = 1e7;

/// The fields that set the documented start, which a run from a `[restart]` state does not
/// use (its state holds them), with what the state holds instead: `(field, what)`. A finite
/// reservoir's `reservoir.pressure` is one too ([`HcciScenario::unused_by_restart`]).
pub const RESTART_UNUSED: &[(&str, &str)] = &[
    (
        "piston.initial_position",
        "the piston starts at the state's body.piston.position",
    ),
    (
        "piston.initial_velocity",
        "the piston starts with the state's body.piston.velocity",
    ),
    (
        "compressor.initial_pressure",
        "the compressor's gas is the state's chamber.compressor.*",
    ),
];

impl HcciScenario {
    /// Why a run of this scenario does not use the field at `path`, if it does not: the
    /// scenario has a `[restart]` table and the field sets the documented start
    /// ([`RESTART_UNUSED`], and a finite reservoir's `reservoir.pressure`, whose gas is the
    /// state's `chamber.reservoir.*`). `None` for every field without `[restart]`.
    pub fn unused_by_restart(&self, path: &str) -> Option<&'static str> {
        self.restart.as_ref()?;
        self.unused_from_a_state(path)
    }

    /// Why a run of this scenario would not use the field at `path` if it started from a
    /// `[restart]` state (as [`HcciScenario::unused_by_restart`] says of one that does), so
    /// that a sweep to be started from the base's limit cycle can refuse it before running.
    pub fn unused_from_a_state(&self, path: &str) -> Option<&'static str> {
        if path == "reservoir.pressure" && self.reservoir.model == ReservoirModel::Finite {
            return Some("the finite reservoir's gas is the state's chamber.reservoir.*");
        }
        RESTART_UNUSED
            .iter()
            .find(|(p, _)| *p == path)
            .map(|(_, why)| *why)
    }

    /// The scenario as TOML text that [`super::Scenario::from_toml`] reads back to an equal
    /// scenario (every quantity written exactly, with its unit; comments are not kept).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self)
            .map(|t| super::readable_floats(&t))
            .map_err(|e| ScenarioError::Syntax {
                message: format!("cannot write the scenario as TOML: {e}"),
            })
    }

    /// Engine piston area \[m²\].
    pub fn engine_area(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 * self.piston.bore.si.powi(2)
    }

    /// Check every field that can be checked without the gas model, including the geometry:
    /// the `kind`, every number finite (NaN and ±∞ are refused by name,
    /// [`super::check::first_non_finite`]), and each field's range as `docs/scenario.md`
    /// lists it.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.kind != KIND {
            return Err(ScenarioError::invalid(
                "kind",
                format!("\"{}\"", self.kind),
                format!("must be \"{KIND}\" for an HCCI engine scenario"),
            ));
        }
        super::check::name(&self.name)?;
        if let Some(e) = super::check::first_non_finite(self) {
            return Err(e);
        }
        super::fpc::ambient_pressure(self.ambient.pressure)?;
        super::fpc::ambient_temperature("ambient.temperature", self.ambient.temperature)?;
        let p = &self.piston;
        pos("piston.mass", p.mass.si, "kg")?;
        // (the bore and the travel have ranges, below: a zero or negative one is told the
        // range, not only "greater than zero", which the range would refuse next)
        let (bore, travel) = (p.bore.si, p.travel.si);
        if bore > BORE_RANGE.1 {
            return Err(ScenarioError::invalid(
                "piston.bore",
                mm(bore),
                "at most 100 mm: this model is for miniature engines (a number without a unit is read in metres)",
            ));
        }
        within::<Length>(
            "piston.bore",
            bore,
            BORE_RANGE,
            "this model is for miniature engines, of millimetres: the preset's 7 mm",
        )?;
        within::<Length>(
            "piston.travel",
            travel,
            TRAVEL_RANGE,
            "a miniature engine's travel from the head to the end stop, of millimetres: the \
             preset's 9 mm; at most twice the largest bore",
        )?;
        let x0 = p.initial_position.si;
        // (a restarted run starts from its `[restart]` state's position, checked there)
        if self.restart.is_none() && !(x0 > 0.0 && x0 < travel) {
            return Err(ScenarioError::invalid(
                "piston.initial_position",
                mm(x0),
                format!("must lie strictly inside the travel (0, {})", mm(travel)),
            ));
        }
        if let Some(v) = p.initial_velocity {
            // (as a `[restart]` state's velocity)
            if !(v.si.is_finite() && v.si.abs() <= MAX_RESTART_SPEED) {
                return Err(ScenarioError::invalid(
                    "piston.initial_velocity",
                    freepiston_units::format_exact(v.si, freepiston_units::Dimension::VELOCITY),
                    format!(
                        "must be at most {MAX_RESTART_SPEED} m/s either way: faster than any \
                         piston of these engines moves (the preset's peaks at 8.3 m/s)"
                    ),
                ));
            }
        }
        if let Some(e) = p.restitution {
            frac("piston.restitution", e)?;
        }
        // (a `[restart]` table's values are checked with the model, after its names:
        // `HcciModel::new`)
        if let Some(c) = p.viscous_friction {
            super::check::finite("piston.viscous_friction", c.si, format!("{} N s/m", c.si))?;
            if c.si < 0.0 {
                return Err(ScenarioError::invalid(
                    "piston.viscous_friction",
                    format!("{} N s/m", c.si),
                    "must be zero or greater",
                ));
            }
        }
        let c = &self.cylinder;
        pos("cylinder.clearance_volume", c.clearance_volume.si, "m^3")?;
        if let Some(t) = c.wall_temperature {
            // the gas in the leakage gap is at the wall's temperature; and the wall is metal
            // (steel melts near 1700 K): a 5000 K wall ran, heating the charge, as if it were
            // an engine
            super::fpc::temperature_within(
                "cylinder.wall_temperature",
                t,
                (200.0, 1500.0),
                "a metal wall; steel melts near 1700 K",
            )?;
        }
        if let Some(h) = &c.heat_transfer {
            // Annand's coefficients scale a heat flux, so none may be negative (a negative one
            // pumps heat into the gas); the mean piston speed sets the Reynolds number
            for (k, v) in [
                ("a", h.a),
                ("b", h.b),
                ("c_burning", h.c_burning),
                ("c_other", h.c_other),
            ] {
                if let Some(v) = v {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(ScenarioError::invalid(
                            format!("cylinder.heat_transfer.{k}"),
                            v,
                            "must be zero or greater (Annand: a = 0.49, b = 0.7, c_burning = 0.576)",
                        ));
                    }
                    // the Reynolds number's exponent: 0.5 laminar to 0.8 turbulent (a gas's
                    // Re of ~1e4 to the 5th ran the heat loss into the wall at t = 0)
                    if k == "b" && v > 1.0 {
                        return Err(ScenarioError::invalid(
                            "cylinder.heat_transfer.b",
                            v,
                            "must lie between 0 and 1 (the Reynolds number's exponent: Annand's 0.7; 0.5 laminar to 0.8 turbulent)",
                        ));
                    }
                }
            }
            if let Some(Auto::Given(u)) = h.mean_piston_speed {
                pos("cylinder.heat_transfer.mean_piston_speed", u.si, "m/s")?;
            }
        }
        for (name, port) in [
            ("exhaust_port", &c.exhaust_port),
            ("transfer_port", &c.transfer_port),
        ] {
            let path = format!("cylinder.{name}");
            pos(&format!("{path}.width"), port.width.si, "m")?;
            pos(&format!("{path}.height"), port.height.si, "m")?;
            at_least::<Length>(
                &format!("{path}.width"),
                port.width.si,
                MIN_OPENING,
                "a narrower window passes no flow that matters: the preset's are millimetres wide",
            )?;
            within::<Length>(
                &format!("{path}.height"),
                port.height.si,
                (MIN_OPENING, travel),
                "at most piston.travel, all the piston can uncover: the preset's are 2.4 and 3 mm",
            )?;
            let o = port.open_position.si;
            if !(o > 0.0 && o < travel) {
                return Err(ScenarioError::invalid(
                    format!("{path}.open_position"),
                    mm(o),
                    format!("must lie inside the travel (0, {})", mm(travel)),
                ));
            }
            if port.width.si > std::f64::consts::PI * bore {
                return Err(ScenarioError::invalid(
                    format!("{path}.width"),
                    mm(port.width.si),
                    format!(
                        "cannot exceed the bore's circumference ({})",
                        freepiston_units::format_si(
                            std::f64::consts::PI * bore,
                            freepiston_units::Dimension::LENGTH
                        )
                    ),
                ));
            }
            if let Some(cd) = port.discharge_coefficient {
                discharge_coefficient(&format!("{path}.discharge_coefficient"), cd)?;
            }
        }
        if c.transfer_port.open_position.si < c.exhaust_port.open_position.si {
            return Err(ScenarioError::invalid(
                "cylinder.transfer_port.open_position",
                mm(c.transfer_port.open_position.si),
                format!(
                    "the transfer port must open at or after the exhaust port ({}), as in a loop-scavenged two-stroke",
                    mm(c.exhaust_port.open_position.si)
                ),
            ));
        }
        if let Some(s) = &c.scavenging {
            frac(
                "cylinder.scavenging.displacement",
                s.displacement.unwrap_or(0.5),
            )?;
            frac(
                "cylinder.scavenging.short_circuit",
                s.short_circuit.unwrap_or(0.1),
            )?;
        }
        if let Some(l) = &c.leakage {
            check_leakage("cylinder.leakage", l)?;
        }
        let cc = &self.crankcase;
        let vcc_min = cc.volume_at_head.si - self.engine_area() * travel;
        if !vcc_min.is_finite() || vcc_min <= 0.0 {
            return Err(ScenarioError::invalid(
                "crankcase.volume_at_head",
                // (every digit: a value just short of the swept volume must not read as equal)
                freepiston_units::format_exact(
                    cc.volume_at_head.si,
                    freepiston_units::Dimension::VOLUME,
                ),
                format!(
                    "must exceed the engine's swept volume over the travel ({} = \
                     π/4 · piston.bore² · piston.travel, with the bore {} and the travel {}) so \
                     the crankcase keeps a volume at the end of travel; if the swept volume is \
                     not what you meant, check the bore's and the travel's units",
                    freepiston_units::format_exact(
                        self.engine_area() * travel,
                        freepiston_units::Dimension::VOLUME
                    ),
                    freepiston_units::format_si(
                        self.piston.bore.si,
                        freepiston_units::Dimension::LENGTH
                    ),
                    freepiston_units::format_si(travel, freepiston_units::Dimension::LENGTH),
                ),
            ));
        }
        let swept = self.engine_area() * travel;
        let vol = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::VOLUME);
        within::<Volume>(
            "crankcase.volume_at_head",
            cc.volume_at_head.si,
            (swept, MAX_CRANKCASE_MULTIPLE * swept),
            &format!(
                "more than the swept volume π/4 · piston.bore² · piston.travel = {}, and at most \
                 {MAX_CRANKCASE_MULTIPLE} times it: a larger crankcase's compression ratio is \
                 below 1.01, and it pumps almost no charge; two-strokes have 1.3 to 1.6, the \
                 preset 1.53",
                vol(swept)
            ),
        )?;
        // (after the crankcase, which names the bore and the travel that a swept volume out
        // of scale comes from)
        let (lo, hi) = CLEARANCE_FRACTION_RANGE;
        within::<Volume>(
            "cylinder.clearance_volume",
            c.clearance_volume.si,
            (lo * swept, hi * swept),
            &format!(
                "{lo} to {hi} times the swept volume π/4 · piston.bore² · piston.travel = {}: a \
                 geometric compression ratio from 2 to 10 001, where HCCI needs 10 or more; the \
                 preset's clearance is 1/231 of its swept volume",
                vol(swept)
            ),
        )?;
        let r = &cc.reed;
        // (the reed's own sizes have ranges, below, which tell a zero or negative one the range)
        for (f, v) in [
            ("port_width", r.port_width.si),
            ("port_length", r.port_length.si),
        ] {
            pos(&format!("crankcase.reed.{f}"), v, "m")?;
        }
        for (f, v, preset) in [
            ("length", r.length.si, "8 mm"),
            ("width", r.width.si, "6 mm"),
        ] {
            within::<Length>(
                &format!("crankcase.reed.{f}"),
                v,
                REED_SIZE_RANGE,
                &format!(
                    "a reed petal of millimetres, the preset's {preset}, at most twice the \
                     largest bore; beyond these it is a unit typo"
                ),
            )?;
        }
        within::<Length>(
            "crankcase.reed.thickness",
            r.thickness.si,
            REED_THICKNESS_RANGE,
            "a reed is a thin plate: steel reeds are 0.05 to 0.3 mm thick, composite ones to \
             about 1 mm; the preset's is 0.1 mm",
        )?;
        within::<Length>(
            "crankcase.reed.max_lift",
            r.max_lift.si,
            (MIN_REED_LIFT, r.length.si),
            "the retainer's lift at the reed's tip: below 1 µm the reed cannot open, the \
             preset's is 0.4 mm, and a cantilever's tip cannot rise by more than its length",
        )?;
        for (f, v) in [
            ("port_width", r.port_width.si),
            ("port_length", r.port_length.si),
        ] {
            at_least::<Length>(
                &format!("crankcase.reed.{f}"),
                v,
                MIN_OPENING,
                "a smaller port passes no flow that matters: the preset's is 4 mm by 5 mm",
            )?;
        }
        if let Some(e) = r.youngs_modulus {
            pos("crankcase.reed.youngs_modulus", e.si, "Pa")?;
            within::<Pressure>(
                "crankcase.reed.youngs_modulus",
                e.si,
                YOUNGS_MODULUS_RANGE,
                "a solid's: polymers from about 2 GPa, steel 200 GPa, diamond 1.05 TPa",
            )?;
        }
        if let Some(rho) = r.density {
            pos("crankcase.reed.density", rho, "kg/m^3")?;
            // a plain number in kg/m³: the solids a reed is made of lie within this range, so a
            // density written in g/cm³ (7.85 for steel) is caught rather than run as a reed
            // a thousand times lighter
            if !(REED_DENSITY_RANGE.0..=REED_DENSITY_RANGE.1).contains(&rho) {
                return Err(ScenarioError::invalid(
                    "crankcase.reed.density",
                    format!("{rho} kg/m^3"),
                    format!(
                        "must be {} to {} kg/m^3, a plain number in kg/m^3 (steel 7850, \
                         glass-fibre epoxy about 1900){}",
                        REED_DENSITY_RANGE.0,
                        REED_DENSITY_RANGE.1,
                        // (only where the value read as g/cm^3 is a solid's: 499 is not)
                        if rho < REED_DENSITY_RANGE.0
                            && (REED_DENSITY_RANGE.0..=REED_DENSITY_RANGE.1)
                                .contains(&(rho * 1000.0))
                        {
                            format!("; {rho} g/cm^3 is {} kg/m^3", rho * 1000.0)
                        } else {
                            String::new()
                        }
                    ),
                ));
            }
        }
        if let Some(z) = r.damping_ratio {
            // a negative damping ratio would feed energy into the reed (a passive valve only
            // dissipates); above 1 the reed is overdamped, which is allowed
            super::check::finite("crankcase.reed.damping_ratio", z, z)?;
            if z < 0.0 {
                return Err(ScenarioError::invalid(
                    "crankcase.reed.damping_ratio",
                    z,
                    "must be zero or greater (a reed valve only dissipates; 0.05 is the default)",
                ));
            }
        }
        if let Some(cd) = r.discharge_coefficient {
            discharge_coefficient("crankcase.reed.discharge_coefficient", cd)?;
        }
        if let Some(e) = r.restitution {
            frac("crankcase.reed.restitution", e)?;
        }
        // the port must fit under the reed: each of its sides named by its own field
        let mm = |v: f64| freepiston_units::format_si(v, freepiston_units::Dimension::LENGTH);
        for (field, port, reed, side) in [
            ("port_width", r.port_width.si, r.width.si, "width"),
            ("port_length", r.port_length.si, r.length.si, "length"),
        ] {
            if port > reed {
                return Err(ScenarioError::invalid(
                    format!("crankcase.reed.{field}"),
                    mm(port),
                    format!(
                        "the port must fit under the reed: at most the reed's {side} ({})",
                        mm(reed)
                    ),
                ));
            }
        }
        let k = &self.carburettor;
        if !(k.equivalence_ratio > 0.0 && k.equivalence_ratio <= 3.0) {
            return Err(ScenarioError::invalid(
                "carburettor.equivalence_ratio",
                k.equivalence_ratio,
                "must lie in (0, 3]",
            ));
        }
        if let Some(lhv) = k.lhv {
            // (hydrogen's 120 MJ/kg is the highest of any fuel; 1e12 J/kg ran into a negative
            // crankcase volume at t = 0)
            if pos("carburettor.lhv", lhv.si, "J/kg")? > 150e6 {
                return Err(ScenarioError::invalid(
                    "carburettor.lhv",
                    freepiston_units::format_exact(lhv.si, freepiston_units::Dimension::SPECIFIC_ENERGY),
                    "must be at most 150 MJ/kg (hydrogen's 120 MJ/kg is the highest of any fuel; n-dodecane's is 44 MJ/kg)",
                ));
            }
        }
        if let Some(pc) = k.pressure {
            let pc = pos("carburettor.pressure", pc.si, "Pa")?;
            super::fpc::at_most_max_pressure("carburettor.pressure", pc)?;
        }
        let ig = &self.combustion.ignition;
        if ig.model != "arrhenius-integral" {
            return Err(ScenarioError::invalid(
                "combustion.ignition.model",
                format!("\"{}\"", ig.model),
                "must be \"arrhenius-integral\" (the ignition integral of docs/models.md §3.1, the \
                 only ignition model of the HCCI engine)",
            ));
        }
        if !(ig.c1 > 0.0 && ig.c1.is_finite()) {
            return Err(ScenarioError::invalid(
                "combustion.ignition.c1",
                ig.c1,
                "must be greater than zero",
            ));
        }
        let (lo, hi) = IGNITION_C2_RANGE;
        if !(ig.c2 >= lo && ig.c2 < hi) {
            return Err(ScenarioError::invalid(
                "combustion.ignition.c2",
                format!("{} K", ig.c2),
                format!(
                    "must be negative, at least {lo} K (C2 = -Ea/Ru, docs/models.md §3.1: the ignition \
                     is activated; {lo} K is Ea = 665 kJ/mol, the bound `fit-ignition` searches)"
                ),
            ));
        }
        let (lo, hi) = IGNITION_N_RANGE;
        if !(lo..=hi).contains(&ig.n) {
            return Err(ScenarioError::invalid(
                "combustion.ignition.n",
                ig.n,
                format!(
                    "must lie in [{lo}, {hi}] (the temperature exponent of a modified Arrhenius \
                     rate; `fit-ignition` searches this range)"
                ),
            ));
        }
        let (lo, hi) = IGNITION_ORDER_RANGE;
        for (f, v) in [("a", ig.a), ("b", ig.b)] {
            if !(lo..=hi).contains(&v) {
                return Err(ScenarioError::invalid(
                    format!("combustion.ignition.{f}"),
                    v,
                    format!(
                        "must lie in [{lo}, {hi}] (a reaction order of a global rate law; \
                         `fit-ignition` fits within [0, 3])"
                    ),
                ));
            }
        }
        pos("combustion.ignition.threshold", ig.threshold, "mol/m^3")?;
        let burn = &self.combustion.burn;
        pos("combustion.burn.duration", burn.duration.si, "s")?;
        within::<Time>(
            "combustion.burn.duration",
            burn.duration.si,
            BURN_DURATION_RANGE,
            "HCCI burns take tens of µs to a millisecond, the preset's 0.15 ms; 100 ms is a \
             whole cycle of the slowest engine simulation.nominal_frequency allows, 10 Hz",
        )?;
        if let Some(a) = burn.a {
            // x_b = 1 − exp(−a τ^(m+1)): a = ln(1/(1 − x_end)), 5 burns 99.3 %
            super::check::finite("combustion.burn.a", a, a)?;
            if a <= 0.0 {
                return Err(ScenarioError::invalid(
                    "combustion.burn.a",
                    a,
                    "must be greater than zero (the Wiebe efficiency; 5 is the default)",
                ));
            }
        }
        if let Some(m) = burn.m {
            super::check::finite("combustion.burn.m", m, m)?;
            if m < 0.0 {
                return Err(ScenarioError::invalid(
                    "combustion.burn.m",
                    m,
                    "must be zero or greater (the Wiebe form factor; 2 is the default)",
                ));
            }
        }
        // A free position kilometres from the head (a unit typo) preloads the spring by
        // meganewtons: the piston then oscillates so fast that the run takes hours and
        // gigabytes before its step limit stops it.
        let x_free = self.spring.free_position.si;
        if !(x_free.is_finite() && x_free.abs() <= MAX_SPRING_FREE_POSITION) {
            return Err(ScenarioError::invalid(
                "spring.free_position",
                freepiston_units::format_exact(x_free, freepiston_units::Dimension::LENGTH),
                format!(
                    "must lie within {MAX_SPRING_FREE_POSITION} m of the head either way (the preset's is -4.5 mm; check its unit)"
                ),
            ));
        }
        let stiffness = self.spring.stiffness.si;
        super::check::finite("spring.stiffness", stiffness, format!("{stiffness} N/m"))?;
        if stiffness < 0.0 {
            return Err(ScenarioError::invalid(
                "spring.stiffness",
                format!("{stiffness} N/m"),
                "must be zero or greater",
            ));
        }
        // (1e12 N/m, a unit typo, chattered on the head 250 000 times in 0.2 µs and wrote
        // 780 MB of time series before the step limit)
        within::<Stiffness>(
            "spring.stiffness",
            stiffness,
            (0.0, MAX_SPRING_STIFFNESS),
            "a miniature engine's rebound spring: the preset's 1800 N/m; 10 MN/m would move \
             its 5 g piston at 7 kHz",
        )?;
        let cp = &self.compressor;
        let cbore = cp.bore.si;
        within::<Length>(
            "compressor.bore",
            cbore,
            BORE_RANGE,
            "a miniature engine's compressor, of millimetres: the preset's 10 mm",
        )?;
        pos("compressor.clearance_volume", cp.clearance_volume.si, "m^3")?;
        let c_swept = std::f64::consts::FRAC_PI_4 * cbore * cbore * travel;
        let (lo, hi) = COMPRESSOR_CLEARANCE_FRACTION_RANGE;
        within::<Volume>(
            "compressor.clearance_volume",
            cp.clearance_volume.si,
            (lo * c_swept, hi * c_swept),
            &format!(
                "{lo} to {hi} times the compressor's swept volume π/4 · compressor.bore² · \
                 piston.travel = {}: above it the compression ratio is below 1.1 and the \
                 compressor cannot deliver; the preset's clearance is 1/71 of its swept volume",
                vol(c_swept)
            ),
        )?;
        if let Some(l) = &cp.leakage {
            check_leakage("compressor.leakage", l)?;
        }
        cp.inlet_valve.validate("compressor.inlet_valve")?;
        cp.delivery_valve.validate("compressor.delivery_valve")?;
        for (path, v) in [
            ("compressor.inlet_valve.enabled", &cp.inlet_valve),
            ("compressor.delivery_valve.enabled", &cp.delivery_valve),
        ] {
            if !v.enabled {
                return Err(ScenarioError::invalid(
                    path,
                    "false",
                    "must be true: the engine's compressor needs both check valves, one to \
                     breathe in and one to deliver (remove the line)",
                ));
            }
        }
        if let Some(p0) = self.compressor.initial_pressure {
            let p = pos("compressor.initial_pressure", p0.si, "Pa")?;
            super::fpc::at_most_max_pressure("compressor.initial_pressure", p)?;
        }
        let p = pos("reservoir.pressure", self.reservoir.pressure.si, "Pa")?;
        super::fpc::at_most_max_pressure("reservoir.pressure", p)?;
        if self.reservoir.pressure.si < self.ambient.pressure.si {
            return Err(ScenarioError::invalid(
                "reservoir.pressure",
                format!("{} kPa", self.reservoir.pressure.si * 1e-3),
                format!(
                    "at least the ambient pressure ({} kPa): the compressor delivers into it",
                    self.ambient.pressure.si * 1e-3
                ),
            ));
        }
        if self.reservoir.model == ReservoirModel::Finite {
            let v = self.reservoir.volume.ok_or(ScenarioError::Missing {
                path: "reservoir.volume".into(),
                example: Some(super::fpc::FINITE_RESERVOIR_VOLUME.into()),
            })?;
            pos("reservoir.volume", v.si, "m^3")?;
            super::fpc::reservoir_volume(v)?;
        } else if let Some(v) = self.reservoir.volume {
            // a held reservoir has no volume: one given was meant for a finite reservoir (and
            // was silently unused), as the compressor's scenario says
            return Err(ScenarioError::invalid(
                "reservoir.volume",
                freepiston_units::format_si(v.si, freepiston_units::Dimension::VOLUME),
                "a held reservoir has no volume (remove it, or set reservoir.model = \"finite\")",
            ));
        }
        let s = &self.simulation;
        super::check::count("simulation.max_cycles", s.max_cycles, MAX_CYCLES_RANGE)?;
        super::check::count("simulation.max_steps", s.max_steps, MAX_STEPS_RANGE)?;
        if !(s.convergence_tolerance > 0.0 && s.convergence_tolerance < 0.5) {
            return Err(ScenarioError::invalid(
                "simulation.convergence_tolerance",
                s.convergence_tolerance,
                "must lie in (0, 0.5)",
            ));
        }
        super::check::count(
            "simulation.converged_cycles",
            s.converged_cycles,
            CONVERGED_CYCLES_RANGE,
        )?;
        let (lo, hi) = RTOL_RANGE;
        if !(s.rtol >= lo && s.rtol <= hi) {
            return Err(ScenarioError::invalid(
                "simulation.rtol",
                s.rtol,
                format!(
                    "must lie in [{lo:e}, {hi:e}] (looser tolerances do not converge the limit cycle or \
                     close the energy audit; docs/performance.md)"
                ),
            ));
        }
        let f = nominal_frequency(s.nominal_frequency.si)?;
        if let Some(t) = s.end_time {
            let t = pos("simulation.end_time", t.si, "s")?;
            // (a cycle runs from one trapping of the charge to the next, a period apart)
            if t < 1.0 / f {
                let time =
                    |t: f64| freepiston_units::format_si(t, freepiston_units::Dimension::TIME);
                return Err(ScenarioError::invalid(
                    "simulation.end_time",
                    freepiston_units::format_exact(t, freepiston_units::Dimension::TIME),
                    format!(
                        "must be at least one nominal period, 1/simulation.nominal_frequency = \
                         {}: a cycle runs from one trapping of the charge to the next, so a \
                         shorter run ends before it completes one (the preset runs for 1 s)",
                        time(1.0 / f)
                    ),
                ));
            }
        }
        check_laminar_ratio(s.laminar_pressure_ratio)?;
        let tau = s.port_relaxation_time.si;
        let (lo, hi) = crate::network::PORT_RELAXATION_RANGE;
        if !(tau.is_finite() && (lo..=hi).contains(&tau)) {
            return Err(ScenarioError::invalid(
                "simulation.port_relaxation_time",
                format!("{} us", (tau * 1e12).round() / 1e6),
                format!(
                    "must lie in [{lo}, {} us] (0 turns the relaxation off; the default is 5 us)",
                    hi * 1e6
                ),
            ));
        }
        Ok(())
    }
}

/// `simulation.laminar_pressure_ratio` must lie in the accepted range.
pub(crate) fn check_laminar_ratio(r: f64) -> Result<(), ScenarioError> {
    let (lo, hi) = crate::network::flow::LAMINAR_RATIO_RANGE;
    if r.is_finite() && (lo..=hi).contains(&r) {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            "simulation.laminar_pressure_ratio",
            r,
            format!(
                "must lie in [{lo}, {hi}]; the default is 0.999, and 0.995 to 0.999 is the usual \
                 ISO 6358 range"
            ),
        ))
    }
}

fn check_leakage(path: &str, l: &LeakageSpec) -> Result<(), ScenarioError> {
    if !(l.gap_tdc.si >= 0.0 && l.gap_tdc.si < 1e-3) {
        return Err(ScenarioError::invalid(
            format!("{path}.gap_tdc"),
            si_text(l.gap_tdc.si, "m"),
            "must lie in [0, 1 mm)",
        ));
    }
    if let Some(g) = l.gap_bdc {
        if !(g.si >= 0.0 && g.si < 1e-3) {
            return Err(ScenarioError::invalid(
                format!("{path}.gap_bdc"),
                si_text(g.si, "m"),
                "must lie in [0, 1 mm)",
            ));
        }
    }
    pos(&format!("{path}.length"), l.length.si, "m")?;
    within::<Length>(
        &format!("{path}.length"),
        l.length.si,
        LAND_LENGTH_RANGE,
        "a piston land's length, of millimetres: the preset's 4 mm",
    )?;
    frac(&format!("{path}.oil_sealing"), l.oil_sealing.unwrap_or(0.0))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lengths in messages carry no round-off of the unit conversion (`9 mm` was printed as
    /// `9.000000000000002 mm`), and keep every digit a user could have written.
    #[test]
    fn lengths_in_messages_show_no_conversion_round_off() {
        assert_eq!(mm(9.0 * 1e-3), "9 mm");
        assert_eq!(mm(0.0062), "6.2 mm");
        assert_eq!(mm(1.234567e-3), "1.234567 mm");
        assert_eq!(mm(7.0), "7000 mm");
        assert_eq!(mm(1e-30), "1e-27 mm");
        assert_eq!(mm(1e27), "1e30 mm");
    }

    /// `simulation.nominal_frequency` takes a quantity with its unit, as every other dimensional
    /// field does (`"300 Hz"` was refused as "invalid type: string, expected f64"), and still a
    /// bare number in Hz.
    #[test]
    fn the_nominal_frequency_takes_a_unit() {
        let text = crate::scenario::presets::find("tian2009").unwrap().toml;
        let f = |v: &str| {
            let t = text.replacen(
                "nominal_frequency = \"300 Hz\"",
                &format!("nominal_frequency = {v}"),
                1,
            );
            match crate::Scenario::from_toml(&t).unwrap() {
                crate::Scenario::Hcci(s) => s.simulation.nominal_frequency.si,
                _ => unreachable!(),
            }
        };
        assert_eq!(f("300.0"), 300.0);
        assert_eq!(f("\"300 Hz\""), 300.0);
        assert!((f("\"18000 rpm\"") - 300.0).abs() < 1e-9);
    }

    /// The messages name the field, the value with its unit and what is allowed.
    #[test]
    fn geometry_messages_name_the_value_in_its_unit() {
        let text = crate::scenario::presets::find("tian2009").unwrap().toml;
        let with = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            crate::Scenario::from_toml(&text.replacen(from, to, 1))
                .unwrap_err()
                .to_string()
        };
        let e = with(
            "initial_position = \"6.5 mm\"",
            "initial_position = \"9 mm\"",
        );
        assert!(e.contains("= 9 mm:") && e.contains("(0, 9 mm)"), "{e}");
        let e = with("bore = \"7 mm\"", "bore = 7");
        assert!(e.contains("7000 mm") && e.contains("read in metres"), "{e}");
        // the compressor's check valves are checked as the Riofrio-Barth compressor's are:
        // a cracking pressure in MPa for kPa is refused, not run
        let e = with(
            "cracking_pressure = \"5 kPa\"",
            "cracking_pressure = \"5000 MPa\"",
        );
        assert!(
            e.contains("compressor.delivery_valve.cracking_pressure")
                && e.contains("at most 100 MPa"),
            "{e}"
        );
        let e = with(
            "[compressor.delivery_valve]\n",
            "[compressor.delivery_valve]\nenabled = false\n",
        );
        assert!(
            e.contains("compressor.delivery_valve.enabled` = false: must be true"),
            "{e}"
        );
        let e = with(
            "[compressor.inlet_valve]\narea = \"3 mm^2\"\ndischarge_coefficient = 0.7",
            "[compressor.inlet_valve]\narea = \"3 mm^2\"\ndischarge_coefficient = 1.7",
        );
        assert!(
            e.contains("compressor.inlet_valve.discharge_coefficient"),
            "{e}"
        );
        // a value of the wrong TOML kind says what the field takes, not serde's words
        let e = with("mass = \"5 g\"", "mass = true");
        assert!(
            e.contains("piston.mass")
                && e.contains("expected a mass with its unit in quotes (e.g. \"250 g\")"),
            "{e}"
        );
        let e = with("model = \"arrhenius-integral\"", "model = \"arrhenius\"");
        assert!(e.contains("must be \"arrhenius-integral\""), "{e}");
        let e = with("stiffness = ", "stiffness = -1 #");
        assert!(
            e.contains("spring.stiffness") && e.contains("= -1 N/m:"),
            "{e}"
        );
    }
}
