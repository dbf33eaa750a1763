//! The Riofrio–Barth free piston compressor: from a scenario to a network, shots, metrics.
//!
//! Efficiency definitions follow Riofrio & Barth (models.md §10):
//! - `eta_ke = W_e / (m_fuel LHV)`, with `W_e = ∫ (p_e − p_atm) dV_e` up to full expansion
//!   (the first time `p_e` falls to `p_atm`), Eq. 2;
//! - `energy_stored`: Eq. 5 — on the whole finite reservoir after cooling to ambient,
//!   `E(p₂,V) − E(p₁,V)`, or on the delivered mass at the held pressure (`V_f = m R T_amb/P_s`);
//! - `eta_pe = energy_stored / W_e` (Eq. 7), `eta_total = energy_stored/(m_fuel LHV)` (Eq. 24);
//! - `eta_invest = (m_c − k m_e0)/m_c` (Eq. 8/25) with `m_c` the air delivered and `k m_e0` the
//!   air of the charge; `eta_sys = eta_total · eta_invest`, so it is undefined (`None`, `null`
//!   in the summary) wherever `eta_invest` is.
//!
//! A value the shot could not measure is NaN or `None` (`null` in the summary): the
//! full-expansion time and kinetic energy of a shot that never reached full expansion, and the
//! expansion work and efficiencies of a shot that did not finish ([`FpcModel::unfinished`]:
//! the solver failed, or `simulation.end_time` cut it off before its stroke ended or before its
//! charge had burned), which would be of a partial shot.

use std::sync::Arc;

use freepiston_analysis::riofrio_barth as rb;
use freepiston_gas::{
    adiabatic_flame_temperature, complete_combustion, lower_heating_value,
    reaction_mass_coefficients, stoichiometric_air_fuel_ratio, Constraint, IdealGasMixture, Medium,
    PerfectGas, SpeciesSet,
};
use serde::Serialize;

use crate::error::SimError;
use crate::network::*;
use crate::scenario::fpc::{GasModel, ReservoirModel, Start, Until, Valve};
use crate::scenario::quantity::Auto;
use crate::scenario::{FpcScenario, ScenarioError};
use crate::solver::{run, RunOutput, SolverOptions, StopReason, StopRule};
use crate::timeseries::{self, Columns};

/// The fuels a free-piston compressor burns, as the refusal of another names them: the
/// built-in species with combustion data (`combustion.fuel`, `analyze fpc --fuel`).
pub const FUELS: &str = "C3H8 (propane, the paper's), CH4, H2, CO, NC7H16 (n-heptane) or \
                         NC12H26 (n-dodecane)";

/// Everything derived from a scenario before the first shot.
#[derive(Clone, Debug)]
pub struct FpcModel {
    /// Species carried by every chamber.
    pub species: SpeciesSet,
    /// Fuel index.
    pub fuel: usize,
    /// Air mass fractions.
    pub air: Vec<f64>,
    /// Unburned charge mass fractions.
    pub charge: Vec<f64>,
    /// Complete-combustion products of the charge.
    pub products: Vec<f64>,
    /// Fuel lower heating value [J/kg].
    pub lhv: f64,
    /// Stoichiometric air–fuel ratio [-].
    pub afr_stoich: f64,
    /// Medium of the combustion chamber.
    pub combustion_medium: Arc<dyn Medium>,
    /// Medium of the compressor, reservoir and atmosphere.
    pub air_medium: Arc<dyn Medium>,
    /// `A_e` \[m²\].
    pub a_e: f64,
    /// `A_c` \[m²\] (0 without compressor).
    pub a_c: f64,
    /// Stroke `L` \[m\].
    pub stroke: f64,
    /// Starting position `x0` \[m\].
    pub x0: f64,
    /// Combustion dead volume \[m³\].
    pub dead_e: f64,
    /// Compressor dead volume \[m³\].
    pub dead_c: f64,
    /// Initial combustion-chamber state.
    pub combustion_initial: GasState,
    /// Adiabatic constant-volume flame temperature of the charge \[K\].
    pub flame_temperature: f64,
    /// The peak pressure the start aims at (`P_e0`) \[Pa\].
    pub target_pressure: f64,
    /// Whether the chamber starts burned.
    pub burned_start: bool,
    /// The scenario.
    pub scenario: FpcScenario,
}

/// Per-shot results.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct ShotMetrics {
    /// Shot number, from 1.
    pub shot: usize,
    /// Mass of the combustion charge `m_e0` \[kg\].
    pub charge_mass: f64,
    /// Fuel in the charge \[kg\].
    pub fuel_mass: f64,
    /// `m_fuel · LHV` \[J\].
    pub fuel_energy: f64,
    /// Peak combustion pressure \[Pa\].
    pub peak_combustion_pressure: f64,
    /// Peak combustion temperature \[K\].
    pub peak_combustion_temperature: f64,
    /// Time of full expansion (`p_e = p_atm`) \[s\]; `None` (`null` in the JSON) if the shot
    /// never reached it.
    pub full_expansion_time: Option<f64>,
    /// Whether full expansion was reached.
    pub full_expansion_reached: bool,
    /// Expansion work `W_e = ∫ (p_e − p_atm) dV_e` to full expansion, or, without full
    /// expansion, over the whole shot (a stroke that ended above `p_atm`, as the prototype's at
    /// the compressor head) \[J\]; `None` (`null` in the JSON) for a shot that ended before
    /// either ([`FpcModel::unfinished`]: its last state's work is part of an expansion).
    pub expansion_work: Option<f64>,
    /// Piston kinetic energy at full expansion \[J\]; `None` (`null` in the JSON) if the shot
    /// never reached it.
    pub kinetic_energy_at_full_expansion: Option<f64>,
    /// `V_e / V_e0` where `expansion_work` is taken [-]; `None` where it is.
    pub expansion_ratio: Option<f64>,
    /// Peak piston speed [m/s].
    pub peak_piston_speed: f64,
    /// Largest net force of the gases on the piston towards the compressor head,
    /// `(p_e − p_atm) A_e − (p_c − p_atm) A_c` (Eq. 17 without magnets and friction), over the
    /// recorded states \[N\]. A magnet hold force above it keeps the piston at its start.
    pub peak_gas_force: f64,
    /// Peak compressor pressure over the recorded states \[Pa\] (`p_atm` without compressor).
    pub peak_compressor_pressure: f64,
    /// Piston speed when the shot ended [m/s].
    pub end_speed: f64,
    /// Speed with which the piston reached the compressor end [m/s]; `None` (`null` in the
    /// JSON) if it turned back before it.
    pub arrival_speed: Option<f64>,
    /// Piston position when the shot ended \[m\].
    pub end_position: f64,
    /// End position as a fraction of the travel from `x0` to the compressor head [-].
    pub stroke_fraction: f64,
    /// Whether the piston reached the compressor end.
    pub reached_end: bool,
    /// Air delivered to the reservoir `m_c` \[kg\].
    pub delivered_mass: f64,
    /// Air breathed into the combustion chamber \[kg\].
    pub breathed_in_mass: f64,
    /// Stored pneumatic energy, Eq. 5 \[J\].
    pub energy_stored: f64,
    /// Stored energy by Tian's definition, `(p − p_a)/p · m R T_a` \[J\].
    pub energy_stored_tian: f64,
    /// Eq. 2 [-]; `None` (`null` in JSON) without fuel energy or `expansion_work`, and for a
    /// shot whose charge had not burned when `simulation.end_time` cut it off.
    pub eta_ke: Option<f64>,
    /// Eq. 7 [-]; `None` without expansion work (a piston that never moved), and for a shot
    /// that did not finish ([`FpcModel::unfinished`], as `eta_total`, `eta_invest` and
    /// `eta_sys`).
    pub eta_pe: Option<f64>,
    /// Eq. 24 [-]; `None` without fuel energy.
    pub eta_total: Option<f64>,
    /// Eq. 8 / 25 [-]; `None` for a shot that delivered no air, where it is undefined (it
    /// tends to −∞). Negative where the shot delivered less air than its charge drew in.
    pub eta_invest: Option<f64>,
    /// `eta_total · eta_invest` (Eq. 8's product, not stored energy over fuel energy) [-];
    /// `None` wherever either is.
    pub eta_sys: Option<f64>,
    /// Reservoir pressure at the start \[Pa\].
    pub reservoir_pressure_start: f64,
    /// Reservoir pressure at the end, hot \[Pa\].
    pub reservoir_pressure_end: f64,
    /// Reservoir pressure after cooling to ambient at constant volume \[Pa\].
    pub reservoir_pressure_cooled: f64,
    /// Largest relative energy-balance residual over the shot [-].
    pub energy_balance_residual: f64,
    /// Largest relative mass-balance residual over the shot [-].
    pub mass_balance_residual: f64,
    /// The energy audit of the shot.
    pub energy_audit: EnergyAudit,
    /// Why the shot ended.
    pub end_reason: String,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock time \[s\].
    pub wall_time: f64,
    /// Accepted integration steps.
    pub steps: usize,
    /// Steps rejected by the integrator's error test.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations (the machine-independent measure of the work).
    pub rhs_evaluations: usize,
}

/// Where the energy of a shot went \[J\]. Conventions: work and heat positive into the gas;
/// `residual = Δstored − (inputs − losses)`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct EnergyAudit {
    /// Chemical energy of the fuel burned, `LHV × m_burned` (informational: it is inside `U`).
    pub fuel_energy_released: f64,
    /// Work done by the combustion gas on the piston, `∫ p_e dV_e`.
    pub combustion_work: f64,
    /// Work done by the piston on the compressor gas, `−∫ p_c dV_c`.
    pub compressor_work: f64,
    /// Work done by the atmosphere on the piston's other faces.
    pub atmosphere_work: f64,
    /// Net enthalpy brought in from boundaries (intake, inlet) minus that sent to a held
    /// reservoir.
    pub boundary_enthalpy: f64,
    /// Friction dissipation.
    pub friction_loss: f64,
    /// Kinetic energy lost in impacts.
    pub impact_loss: f64,
    /// Change of gas internal energy.
    pub delta_internal_energy: f64,
    /// Change of piston kinetic energy.
    pub delta_kinetic_energy: f64,
    /// Change of magnet and spring potential energy.
    pub delta_potential_energy: f64,
    /// Closing error.
    pub residual: f64,
}

/// Largest relative energy-balance residual of a shot whose results are reported \[-\]: the
/// largest closing error over the largest energy scale of the shot, the magnitudes of the
/// balance's terms and of the fuel energy its combustion released ([`balance`]); a shot above
/// it fails ([`SimError::EnergyBalance`]). A sound shot closes its audit far below it: the
/// `riofrio-barth` preset to 1.5e-10 at its default `simulation.rtol` of 1e-9 and to 8.9e-8 at
/// the loosest accepted (1e-6), the `riofrio-barth-experiment` shot to 2.6e-9 and 3.1e-8 there
/// (with [`ACCUMULATOR_ATOL_FACTOR`]; before the scale counted the fuel energy released,
/// 6.7e-9 and 7.9e-8, and without the factor 1.5e-7 and 8e-6), the prototype sparked 1 ms
/// before its end time at rtol 1e-6 (its charge burning 3.66 J with the piston all but still)
/// to 2.1e-7 (4.1e-3 against the scale without its burn, which failed it), and even at a
/// tolerance of 1e-3 (no longer accepted) the preset closed to 5e-5. A shot that misses it by
/// orders of magnitude has lost track of its energy (a start with an all but empty combustion
/// chamber closed to 1.2e-2), and its efficiencies are not to be read.
pub const ENERGY_RESIDUAL_LIMIT: f64 = 1e-3;

/// `ShotMetrics::end_reason` of a shot that `simulation.end_time` ended.
pub const END_TIME: &str = "end-time";

/// `ShotMetrics::end_reason` of a shot the solver failed in.
pub const END_FAILED: &str = "failed";

/// Speed below which the piston counts as never having left its start \[m/s\]: a latched
/// piston's velocity is exactly 0, a free one's is far above this within a step.
pub const AT_REST: f64 = 1e-9;

/// Share of a spark charge's fuel that must have burned for the charge to count as burned
/// \[-\]: a Wiebe burn reaches it about at the end of its duration (`1 − e^−a` then: 99.9 %
/// with the default `wiebe_a` of 6.908, 99.3 % with the prototype's 5) and burns on to all but
/// 1e-6 of its fuel (the prototype's shot: 99.9999 %).
pub const BURNED: f64 = 0.99;

/// Why a shot did not finish, so that its efficiencies (and, without full expansion, its
/// expansion work) are of a partial shot and are not reported as measured
/// ([`FpcModel::unfinished`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unfinished {
    /// The solver failed part-way (`end_reason` `"failed"`).
    Failed,
    /// `simulation.end_time` came before the charge had burned: `burned`, the share of its
    /// fuel burned by then, is below [`BURNED`] (either `simulation.until`).
    Unburned {
        /// The share of the fuel burned \[-\].
        burned: f64,
    },
    /// `simulation.end_time` came before the stroke ended (`simulation.until =
    /// "stroke-end"`) with the charge burned and the piston moving.
    CutOff,
}

/// A run: one or more shots.
#[derive(Clone, Debug)]
pub struct FpcRun {
    /// The model the shots were built from.
    pub model: FpcModel,
    /// Metrics per shot.
    pub shots: Vec<ShotMetrics>,
    /// Time series of the first shot (and of the last, when there are several).
    pub first: Option<(Columns, RunOutput)>,
    /// Time series of the last shot, when there are several.
    pub last: Option<(Columns, RunOutput)>,
    /// The error that stopped the run, if any (what was computed before is kept).
    pub failure: Option<SimError>,
}

impl FpcRun {
    /// The run's Eq. 24 over all its shots, `Σ energy_stored / Σ fuel_energy` \[-\] (`run.eta_total`
    /// of `summary.json`); `None` where a shot's own `eta_total` is (a shot that did not
    /// finish, or lost track of its energy: the sums would be of a partial run) or without fuel
    /// energy.
    pub fn eta_total(&self) -> Option<f64> {
        let fuel: f64 = self.shots.iter().map(|s| s.fuel_energy).sum();
        let stored: f64 = self.shots.iter().map(|s| s.energy_stored).sum();
        (fuel > 0.0 && self.shots.iter().all(|s| s.eta_total.is_some())).then(|| stored / fuel)
    }
}

pub(crate) fn medium(
    model: GasModel,
    set: &SpeciesSet,
    gamma: Option<f64>,
    r: Option<f64>,
    y: &[f64],
    t: f64,
    path: &str,
) -> Result<Arc<dyn Medium>, ScenarioError> {
    Ok(match model {
        GasModel::Nasa7 => Arc::new(IdealGasMixture::new(set.clone())),
        GasModel::Perfect => {
            let fitted = PerfectGas::fitted(set.clone(), y, t)
                .map_err(|e| ScenarioError::invalid(path, "perfect", e.to_string()))?;
            let g = gamma.unwrap_or(fitted.constant_gamma());
            let r = r.unwrap_or(fitted.constant_r());
            Arc::new(
                PerfectGas::new(set.clone(), g, r).map_err(|e| {
                    ScenarioError::invalid(format!("{path}.gamma"), g, e.to_string())
                })?,
            )
        }
    })
}

/// Temperature at which `s(y, T, p) = s_target` (bisection; `s` rises with `T` at fixed `p`).
pub fn isentropic_temperature(m: &dyn Medium, y: &[f64], s_target: f64, p: f64) -> f64 {
    let (mut lo, mut hi) = (20.0_f64, 6000.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if m.s(y, mid, p) < s_target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-10 * mid {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Volume ratio `v1/v2` of an isentropic compression of the gas model from `(t1, p1)` to
/// `p2`: the "actual" compression ratio that a measured pressure rise corresponds to.
pub fn isentropic_volume_ratio(m: &dyn Medium, y: &[f64], t1: f64, p1: f64, p2: f64) -> f64 {
    let t2 = isentropic_temperature(m, y, m.s(y, t1, p1), p2);
    (t1 / p1) / (t2 / p2)
}

/// Expansion work per unit initial volume [J/m³] of a gas expanding adiabatically from
/// `(t0, p0)` until its pressure is `p_atm`, net of the atmosphere on the piston's back:
/// `[(u0 − u_f) − p_atm (v_f − v0)] / v0` (Eq. 1 for any gas model).
pub fn expansion_work_per_volume(m: &dyn Medium, y: &[f64], t0: f64, p0: f64, p_atm: f64) -> f64 {
    let pr0 = m.props(y, t0);
    let v0 = pr0.r * t0 / p0;
    let tf = isentropic_temperature(m, y, m.s(y, t0, p0), p_atm);
    let prf = m.props(y, tf);
    let vf = prf.r * tf / p_atm;
    ((pr0.u - prf.u) - p_atm * (vf - v0)) / v0
}

/// The constant `γ_e` for which Eq. 1's full-expansion work equals the gas model's
/// (bisection on `P_e0 C_e/(1 − γ_e)`, which falls as `γ_e` rises). This is the exponent that
/// makes the closed forms (Eqs 2, 9, 10) agree with a NASA-7 expansion; for propane products
/// from 2903 K at 3.5 MPa it is about 1.249, the paper's value.
pub fn work_equivalent_exponent(m: &dyn Medium, y: &[f64], t0: f64, p0: f64, p_atm: f64) -> f64 {
    let w = expansion_work_per_volume(m, y, t0, p0, p_atm);
    let (mut lo, mut hi) = (1.01_f64, 1.8_f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if rb::expansion_work_full(p0, 1.0, mid, p_atm) > w {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Eq. 9 generalised to any gas model: the ratio `V_e0/V_c0` for which the expansion work to
/// full expansion equals the work of adiabatic compression to `p_s` plus isobaric delivery,
/// `m_e [(u0 − u_f) − p_atm (v_f − v0)] = m_c [h(T_i) − h(T_amb)]`. With a perfect gas this is
/// exactly Eq. 9. It takes the paper's `V_cf ≈ 0` (all the compressor's air delivered); the
/// matched start of a compressor with dead volume ([`FpcModel::new`]) uses
/// [`compressor_work`], which keeps the dead volume's air.
#[allow(clippy::too_many_arguments)]
pub fn matched_volume_ratio(
    me: &dyn Medium,
    ye: &[f64],
    t_e0: f64,
    p_e0: f64,
    mc: &dyn Medium,
    yc: &[f64],
    t_amb: f64,
    p_atm: f64,
    p_s: f64,
) -> f64 {
    let w_e = expansion_work_per_volume(me, ye, t_e0, p_e0, p_atm);
    let pc = mc.props(yc, t_amb);
    let ti = isentropic_temperature(mc, yc, mc.s(yc, t_amb, p_atm), p_s);
    let w_c = mc.props(yc, ti).h - pc.h;
    let vc0 = pc.r * t_amb / p_atm;
    (w_c / vc0) / w_e
}

/// Work the piston does on the compressor's air in one stroke \[J\], net of the atmosphere on
/// the piston's back, for an ideal adiabatic compressor (Riofrio & Barth Eqs 4a/4b, any gas
/// model): the air of the initial volume `v_c0` (at `p_atm`, `t_amb`) is compressed
/// isentropically to the delivery pressure `p_s` (volume `V_ci`) and then delivered at `p_s`
/// until the compressor holds only its dead volume `v_dead` (Eq. 4b's `V_cf`):
/// `W_c = m_c [h(T_i) − h(T_amb)] − (p_s − p_atm) V_dead`, with `m_c = p_atm V_c0/(R T_amb)`
/// (the paper's `V_cf ≈ 0` gives its Eq. 4 numerator of Eq. 9). A compressor that cannot
/// reach `p_s` (`V_ci < V_dead`: too small a compression ratio) delivers nothing, and the work
/// is that of the isentropic compression into the dead volume,
/// `m_c [u(T_d) − u(T_amb)] − p_atm (V_c0 − V_dead)`.
#[allow(clippy::too_many_arguments)]
pub fn compressor_work(
    mc: &dyn Medium,
    yc: &[f64],
    t_amb: f64,
    p_atm: f64,
    p_s: f64,
    v_c0: f64,
    v_dead: f64,
) -> f64 {
    let r = mc.gas_constant(yc);
    let m = p_atm * v_c0 / (r * t_amb);
    let s0 = mc.s(yc, t_amb, p_atm);
    let p0 = mc.props(yc, t_amb);
    let t_i = isentropic_temperature(mc, yc, s0, p_s);
    let v_ci = m * r * t_i / p_s;
    if v_ci >= v_dead {
        return m * (mc.props(yc, t_i).h - p0.h) - (p_s - p_atm) * v_dead;
    }
    // the pressure at which the isentrope reaches the dead volume (between p_atm and p_s; the
    // isentropic volume falls as the pressure rises)
    let (mut lo, mut hi) = (p_atm.ln(), p_s.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let t = isentropic_temperature(mc, yc, s0, mid.exp());
        if m * r * t / mid.exp() > v_dead {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    let t_d = isentropic_temperature(mc, yc, s0, (0.5 * (lo + hi)).exp());
    m * (mc.props(yc, t_d).u - p0.u) - p_atm * (v_c0 - v_dead)
}

/// The highest pressure the compressor reaches by its own compression ratio \[Pa\]: the
/// isentropic compression of its initial volume `v_c0` (at `p_atm`, `t_amb`) into its dead
/// volume `v_dead` with the gas model (`p_atm (V_c0/V_dead)^γ` for a perfect gas); infinite
/// without dead volume. A delivery pressure above it is never reached: nothing is delivered.
pub fn compressor_peak_pressure(
    mc: &dyn Medium,
    yc: &[f64],
    t_amb: f64,
    p_atm: f64,
    v_c0: f64,
    v_dead: f64,
) -> f64 {
    if v_dead <= 0.0 {
        return f64::INFINITY;
    }
    let target = v_c0 / v_dead;
    // isentropic_volume_ratio rises with the end pressure: bisect on its logarithm
    let (mut lo, mut hi) = (p_atm.ln(), (p_atm * 1e4).ln());
    if isentropic_volume_ratio(mc, yc, t_amb, p_atm, hi.exp()) < target {
        return hi.exp();
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if isentropic_volume_ratio(mc, yc, t_amb, p_atm, mid.exp()) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    (0.5 * (lo + hi)).exp()
}

impl FpcModel {
    /// The initial compressor volume `V_c0 = V_dead + A_c (L − x0)` \[m³\].
    pub fn compressor_volume_initial(&self) -> f64 {
        self.dead_c + self.a_c * (self.stroke - self.x0)
    }

    /// The air mass of the swept compressor volume at ambient, `p_atm A_c (L − x0)/(R T_amb)`
    /// \[kg\]: what an ideal compressor without dead volume would deliver in one stroke.
    pub fn swept_air_mass(&self) -> f64 {
        let s = &self.scenario;
        let rho = s.ambient.pressure.si
            / (self.air_medium.gas_constant(&self.air) * s.ambient.temperature.si);
        rho * self.a_c * (self.stroke - self.x0)
    }

    /// The highest pressure the compressor reaches by its own compression ratio \[Pa\]
    /// ([`compressor_peak_pressure`] of `V_c0` into the dead volume).
    pub fn compressor_limit(&self) -> f64 {
        let s = &self.scenario;
        compressor_peak_pressure(
            self.air_medium.as_ref(),
            &self.air,
            s.ambient.temperature.si,
            s.ambient.pressure.si,
            self.compressor_volume_initial(),
            self.dead_c,
        )
    }

    /// The compression ratio `V_c0/V_ci` an isentropic compression from ambient to `p` needs
    /// with the compressor's gas model [-].
    pub fn compression_ratio_needed(&self, p: f64) -> f64 {
        let s = &self.scenario;
        isentropic_volume_ratio(
            self.air_medium.as_ref(),
            &self.air,
            s.ambient.temperature.si,
            s.ambient.pressure.si,
            p,
        )
    }

    /// Derive the model (composition, media, geometry, initial state) from a scenario.
    pub fn new(s: &FpcScenario) -> Result<Self, ScenarioError> {
        s.validate()?;
        let c = &s.combustion;
        let builtin = SpeciesSet::builtin();
        let fuel_name = builtin.require(&c.fuel).map_err(|e| {
            ScenarioError::invalid(
                "combustion.fuel",
                format!("\"{}\"", c.fuel),
                format!("{e}; the fuels are built-in species: {FUELS}"),
            )
        })?;
        let fuel_canon = builtin.get(fuel_name).name.clone();
        let mut names: Vec<&str> = vec!["N2", "O2", "AR", "CO2", "H2O"];
        if !names.contains(&fuel_canon.as_str()) {
            names.push(&fuel_canon);
        }
        let species = builtin
            .subset(&names)
            .map_err(|e| ScenarioError::invalid("combustion.fuel", &c.fuel, e.to_string()))?;
        let fuel = species
            .require(&fuel_canon)
            .map_err(|e| ScenarioError::invalid("combustion.fuel", &c.fuel, e.to_string()))?;
        let air_moles = crate::scenario::air_mole_fractions(&s.ambient.air)?;
        let air = species
            .mass_fractions_from_moles(&air_moles)
            .map_err(|e| ScenarioError::invalid("ambient.air", &s.ambient.air, e.to_string()))?;
        let afr_stoich = stoichiometric_air_fuel_ratio(&species, fuel, &air)
            .map_err(|e| ScenarioError::invalid("combustion.fuel", &c.fuel, e.to_string()))?;
        let lhv = lower_heating_value(&species, fuel)
            .map_err(|e| ScenarioError::invalid("combustion.fuel", &c.fuel, e.to_string()))?;
        // Charge: fuel/air mass ratio φ / AFR_st.
        let far = c.equivalence_ratio / afr_stoich;
        let mut charge: Vec<f64> = air.iter().map(|a| a / (1.0 + far)).collect();
        charge[fuel] += far / (1.0 + far);
        let products = complete_combustion(&species, &charge)
            .map_err(|e| ScenarioError::invalid("combustion.fuel", &c.fuel, e.to_string()))?;
        let t_amb = s.ambient.temperature.si;
        let p_atm = s.ambient.pressure.si;
        let t_charge = c.charge_temperature.map_or(t_amb, |q| q.si);
        let burned_start = c.start == Start::Burned;
        let nasa = IdealGasMixture::new(species.clone());
        let flame =
            adiabatic_flame_temperature(&nasa, &charge, t_charge, p_atm, Constraint::Volume)
                .map_err(|e| {
                    ScenarioError::invalid(
                        "combustion",
                        format!(
                            "the charge (ambient.air = \"{}\", equivalence ratio {})",
                            s.ambient.air, c.equivalence_ratio
                        ),
                        format!(
                            "its constant-volume adiabatic flame temperature lies outside the gas \
                             model's data (20–6000 K; an oxygen-rich oxidiser burns hotter than that): \
                             dilute the air with N2 or lower the equivalence ratio ({e})"
                        ),
                    )
                })?;
        let t_flame = flame.temperature;
        let (y0, t0) = if burned_start {
            let t = match c.initial_temperature {
                Some(Auto::Given(q)) => q.si,
                _ => t_flame,
            };
            (products.clone(), t)
        } else {
            (charge.clone(), t_charge)
        };
        let combustion_medium = medium(
            c.gas,
            &species,
            c.gamma,
            c.gas_constant.map(|q| q.si),
            &y0,
            t0,
            "combustion",
        )?;
        let air_medium = medium(
            s.compressor.gas,
            &species,
            s.compressor.gamma,
            None,
            &air,
            t_amb,
            "compressor",
        )?;
        let r_mix = combustion_medium.gas_constant(&charge);
        let r_e = combustion_medium.gas_constant(&products);
        let (p0, target) = match (c.start, c.initial_pressure) {
            (Start::Burned, Auto::Given(q)) => (q.si, q.si),
            (Start::Spark, Auto::Given(q)) => (q.si, q.si * r_e * t_flame / (r_mix * t_charge)),
            (Start::Spark, Auto::Auto) => {
                let target = c.target_pressure.map_or(0.0, |q| q.si);
                (
                    rb::injection_pressure(target, r_mix, t_charge, r_e, t_flame),
                    target,
                )
            }
            (Start::Burned, Auto::Auto) => unreachable!("rejected by validate"),
        };
        let a_e = s.combustion_area()?;
        let a_c = if s.compressor.enabled {
            s.compressor_area()?
        } else {
            0.0
        };
        let stroke = s.piston.stroke.si;
        let dead_e = c.dead_volume.map_or(0.0, |q| q.si);
        let dead_c = s.compressor.dead_volume.si;
        let p_s = s.reservoir.pressure.si;
        let x0 = match s.piston.initial_position {
            Auto::Given(q) => q.si,
            Auto::Auto => {
                if a_c == 0.0 {
                    return Err(ScenarioError::invalid(
                        "piston.initial_position",
                        "\"matched\"",
                        "matching needs a compressor (compressor.enabled = true)",
                    ));
                }
                // The match is made for the burned state at the target pressure: the
                // expansion work to full expansion, V_e0 w_e, equals the compressor work of
                // the actual initial volume V_c0 = V_dead + A_c (L − x0), which delivers down to
                // the dead volume (Eq. 4b with V_cf = compressor.dead_volume; Eq. 9 is its
                // V_cf = 0 form). f(x) = V_e0 w_e − W_c rises with x (V_e0 grows, V_c0 shrinks):
                // bisect it from the start that empties the combustion chamber to the head.
                let w_e = expansion_work_per_volume(
                    combustion_medium.as_ref(),
                    &products,
                    if burned_start { t0 } else { t_flame },
                    target,
                    p_atm,
                );
                let f = |x: f64| {
                    let w_c = compressor_work(
                        air_medium.as_ref(),
                        &air,
                        t_amb,
                        p_atm,
                        p_s,
                        dead_c + a_c * (stroke - x),
                        dead_c,
                    );
                    (dead_e + a_e * x) * w_e - w_c
                };
                let (mut lo, mut hi) = (-dead_e / a_e, stroke);
                // f(lo) = −W_c: without compressor work (a delivery pressure at the ambient
                // one, refused by `validate` with its own message) f has no root in the
                // travel, and the bisection would end at the empty chamber
                if f(lo) >= 0.0 {
                    return Err(ScenarioError::invalid(
                        "reservoir.pressure",
                        freepiston_units::format_si(p_s, freepiston_units::Dimension::PRESSURE),
                        "the matched start needs compressor work to match, and compressing air \
                         to this pressure takes none: give a delivery pressure above the ambient \
                         one, or piston.initial_position as a length",
                    ));
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid) < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-15 {
                        break;
                    }
                }
                let x = 0.5 * (lo + hi);
                if !(x >= 0.0 && x < stroke) {
                    return Err(ScenarioError::invalid(
                        "piston.initial_position",
                        format!("\"matched\" → {:.3} mm", x * 1e3),
                        "the matched start lies outside the travel: reduce combustion.dead_volume or raise the pressure",
                    ));
                }
                x
            }
        };
        if dead_e + a_e * x0 <= 0.0 {
            return Err(ScenarioError::invalid(
                "piston.initial_position",
                x0,
                "the combustion chamber has no volume at the start",
            ));
        }
        if p0 <= 0.0 || !p0.is_finite() {
            return Err(ScenarioError::invalid(
                "combustion.initial_pressure",
                p0,
                "must be positive",
            ));
        }
        let model = Self {
            species,
            fuel,
            air,
            charge,
            products,
            lhv,
            afr_stoich,
            combustion_medium,
            air_medium,
            a_e,
            a_c,
            stroke,
            x0,
            dead_e,
            dead_c,
            combustion_initial: GasState {
                pressure: p0,
                temperature: t0,
                mass_fractions: y0,
            },
            flame_temperature: t_flame,
            target_pressure: target,
            burned_start,
            scenario: s.clone(),
        };
        model.check_network()?;
        Ok(model)
    }

    /// Build the first shot's network ([`Self::network`] at [`Self::initial_reservoir`]), whose
    /// elements check their parameters once more, and return a value they refuse as bad input
    /// named by its scenario field ([`crate::scenario::fpc::network_error`]), as the HCCI
    /// engine's run does: not a run failure that names only the element. [`Self::new`] calls
    /// it, so every run (`simulate`, a sweep's case) is refused so before it starts. The
    /// scenario's checks refuse every such value first; this is the backstop.
    pub fn check_network(&self) -> Result<(), ScenarioError> {
        self.network(self.initial_reservoir())
            .map(|_| ())
            .map_err(|e| crate::scenario::fpc::network_error(&e))
    }

    /// Mass fraction of fuel in the charge [-].
    pub fn fuel_fraction(&self) -> f64 {
        self.charge[self.fuel]
    }

    /// The share of a shot's burnable fuel that had burned when it ended \[-\]: its
    /// `energy_audit.fuel_energy_released` over the energy of the fuel its oxygen can burn,
    /// `fuel_energy · min(1, 1/φ)` (the burn takes the smaller of the fuel and what the
    /// oxygen burns, `WiebeCombustion::burnable`, and φ is the charge's fuel over the
    /// stoichiometric fuel of its air, so a rich charge burns `1/φ` of its fuel: measured
    /// against all of it, a rich shot that had burned out read as unburned); 1 for a burned
    /// start, whose charge is products from the first instant (and releases nothing in the
    /// shot).
    pub fn burned_fraction(&self, m: &ShotMetrics) -> f64 {
        let phi = self.scenario.combustion.equivalence_ratio;
        if self.burned_start || m.fuel_energy <= 0.0 {
            1.0
        } else {
            m.energy_audit.fuel_energy_released / (m.fuel_energy * (1.0 / phi).min(1.0))
        }
    }

    /// What cut a shot off, for a shot that `simulation.end_time` ended before its stroke
    /// ended or before its charge burned ([`Self::unfinished`]): "was cut off by
    /// simulation.end_time = 100 ms before its stroke ended (the piston at 25.3 % of the
    /// travel)", or "… with 8 % of its fuel burned (the piston at …)"; with the setting to
    /// raise ("raise simulation.end_time", "… past the burn"). `None` for a shot that finished
    /// or failed. `simulate`'s warning and a sweep's failed case both say it.
    pub fn cut_off(&self, m: &ShotMetrics) -> Option<(String, &'static str)> {
        let end_time = freepiston_units::format_si(
            self.scenario.simulation.end_time_s(),
            freepiston_units::Dimension::TIME,
        );
        let at = m.stroke_fraction * 100.0;
        match self.unfinished(m)? {
            Unfinished::CutOff => Some((
                format!(
                    "was cut off by simulation.end_time = {end_time} before its stroke ended (the piston at {at:.1} % of the travel)"
                ),
                "raise simulation.end_time",
            )),
            Unfinished::Unburned { burned } => Some((
                format!(
                    "was cut off by simulation.end_time = {end_time} with {:.0} % of its fuel burned (the piston at {at:.1} % of the travel)",
                    burned * 100.0
                ),
                "raise simulation.end_time past the burn",
            )),
            Unfinished::Failed => None,
        }
    }

    /// Why a shot did not finish ([`Unfinished`]), `None` for a shot that did: its stroke ended
    /// (the piston turned back or reached the compressor head), or `simulation.end_time` ended
    /// it where that is the scenario's end (`simulation.until = "end-time"`) or where nothing
    /// more could happen (a piston that never left its start, its charge burned: held by the
    /// magnets or the friction, or pushed too weakly, it stays there), each with its charge
    /// burned. The efficiencies of an unfinished shot are not measured (`None`).
    pub fn unfinished(&self, m: &ShotMetrics) -> Option<Unfinished> {
        match m.end_reason.as_str() {
            END_FAILED => Some(Unfinished::Failed),
            END_TIME => {
                let burned = self.burned_fraction(m);
                if burned.is_nan() || burned < BURNED {
                    Some(Unfinished::Unburned { burned })
                } else if self.scenario.simulation.until == Until::StrokeEnd
                    && m.peak_piston_speed > AT_REST
                {
                    Some(Unfinished::CutOff)
                } else {
                    None
                }
            }
            _ => None,
        }
    }

    /// The reservoir's pressure \[Pa\] and temperature \[K\] at the first shot's start (its
    /// temperature the ambient's unless `reservoir.temperature` is given). The network built
    /// with it ([`Self::network`]) evaluates any shot's states: a held reservoir is the same
    /// in every shot, and a finite one's gas is part of the state.
    pub fn initial_reservoir(&self) -> (f64, f64) {
        let s = &self.scenario;
        (
            s.reservoir.pressure.si,
            s.reservoir
                .temperature
                .map_or(s.ambient.temperature.si, |q| q.si),
        )
    }

    /// Build the network of one shot, with the reservoir at `(p, T)`.
    pub fn network(&self, reservoir: (f64, f64)) -> Result<Network, SimError> {
        let s = &self.scenario;
        let p_atm = s.ambient.pressure.si;
        let t_amb = s.ambient.temperature.si;
        let mut net = Network::new(self.species.clone());
        let piston = net.add_body(Body::new("piston", s.piston.mass.si, self.x0, 0.0)?);
        let comb = net.add_chamber(Chamber::new(
            "combustion",
            self.combustion_medium.clone(),
            VolumeLaw {
                v0: self.dead_e,
                terms: vec![(piston, self.a_e)],
            },
            self.combustion_initial.clone(),
        )?);
        let atm_state = GasState {
            pressure: p_atm,
            temperature: t_amb,
            mass_fractions: self.air.clone(),
        };
        let atm = net.add_boundary(Boundary::new(
            "atmosphere",
            self.air_medium.clone(),
            atm_state.clone(),
            vec![(piston, self.a_c - self.a_e)],
        )?);
        let valve = |name: &str, v: &Valve| v.check_valve(name);
        if s.combustion.intake_valve.enabled {
            net.add_flow(
                "intake",
                atm,
                comb,
                valve("intake", &s.combustion.intake_valve)?,
            );
        }
        if s.compressor.enabled {
            let comp = net.add_chamber(Chamber::new(
                "compressor",
                self.air_medium.clone(),
                VolumeLaw {
                    v0: self.dead_c + self.a_c * self.stroke,
                    terms: vec![(piston, -self.a_c)],
                },
                atm_state.clone(),
            )?);
            let res_state = GasState {
                pressure: reservoir.0,
                temperature: reservoir.1,
                mass_fractions: self.air.clone(),
            };
            let volume = (s.reservoir.model == ReservoirModel::Finite)
                .then(|| s.reservoir.volume.map_or(0.0, |q| q.si));
            let res = net.add_reservoir("reservoir", self.air_medium.clone(), res_state, volume)?;
            if s.compressor.inlet_valve.enabled {
                net.add_flow(
                    "inlet",
                    atm,
                    comp,
                    valve("inlet", &s.compressor.inlet_valve)?,
                );
            }
            if s.compressor.delivery_valve.enabled {
                net.add_flow(
                    "delivery",
                    comp,
                    res,
                    valve("delivery", &s.compressor.delivery_valve)?,
                );
            }
        }
        if let Some(f) = s.piston.viscous_friction.filter(|q| q.si > 0.0) {
            net.add_force("viscous", piston, ViscousDamper { coefficient: f.si });
        }
        if let Some(f) = s.piston.coulomb_friction.filter(|q| q.si > 0.0) {
            net.add_force(
                "coulomb",
                piston,
                CoulombFriction::new("coulomb", f.si, 1e-3)?,
            );
        }
        if let Some(f) = s.magnets.hold_force.filter(|q| q.si > 0.0) {
            let d0 = s.magnets.decay_length.map_or(1e-3, |q| q.si);
            net.add_force(
                "magnet_start",
                piston,
                Magnet::new("magnet_start", self.x0, f.si, d0)?,
            );
            net.add_force(
                "magnet_end",
                piston,
                Magnet::new("magnet_end", self.stroke, f.si, d0)?,
            );
        }
        let e = s.piston.restitution;
        net.stops.push(EndStop::new(
            "start",
            piston,
            self.x0,
            StopSide::Lower,
            e,
            1e-3,
        )?);
        net.stops.push(EndStop::new(
            "end",
            piston,
            self.stroke,
            StopSide::Upper,
            e,
            1e-3,
        )?);
        if !self.burned_start {
            let c = &s.combustion;
            let coefficients = reaction_mass_coefficients(&self.species, self.fuel)?;
            let oxygen = self.species.require("O2")?;
            net.combustions.push(WiebeCombustion {
                name: "spark".into(),
                chamber: 0,
                fuel: self.fuel,
                oxygen,
                coefficients,
                lhv: self.lhv,
                heat_release_adjust: 0.0,
                ignition: Ignition::SparkAt(c.spark_time.map_or(0.0, |q| q.si)),
                wiebe: Wiebe::new(
                    c.burn_duration.map_or(0.0, |q| q.si),
                    c.wiebe_a.unwrap_or(6.908),
                    c.wiebe_m.unwrap_or(2.0),
                )?,
            });
        }
        net.observers.push(Observer::ChamberPressure {
            name: "full-expansion".into(),
            chamber: 0,
            level: p_atm,
        });
        net.observers.push(Observer::TurningPoint {
            name: "stroke-end".into(),
            body: piston,
        });
        net.set_laminar_ratio(s.simulation.laminar_pressure_ratio);
        net.finalize()?;
        Ok(net)
    }

    fn solver_options(&self) -> SolverOptions {
        let s = &self.scenario.simulation;
        let mut stop_rules = Vec::new();
        if s.until == Until::StrokeEnd {
            stop_rules.push(StopRule {
                element: "stroke-end".into(),
                kinds: vec![],
            });
            stop_rules.push(StopRule {
                element: "end".into(),
                kinds: vec![EventKind::Latch, EventKind::Impact],
            });
        }
        SolverOptions {
            t_end: s.end_time_s(),
            rtol: s.rtol,
            h0: 1e-9,
            max_steps: s.max_steps,
            max_steps_setting: Some("simulation.max_steps".into()),
            stop_rules,
            accumulator_atol_factor: ACCUMULATOR_ATOL_FACTOR,
            ..Default::default()
        }
    }
}

/// The compressor's accumulators (the work, heat and enthalpy that crossed each boundary) are
/// integrated a thousand times tighter than the solver's default, whose scale is the whole
/// gas mass, the reservoir's included: a shot into a large reservoir (the prototype's 187 mL)
/// otherwise closed its energy audit only to a few 1e-6 of the shot's energy scale
/// (`riofrio-barth-experiment-run`: worst of 150 shots 5.3e-6; tenfold tighter 4.7e-6,
/// hundredfold 2.6e-6, thousandfold **3.3e-7**, for +26 % evaluations there, +12 % on
/// `riofrio-barth`, +44 % on the one short shot of `riofrio-barth-experiment`; every
/// efficiency the same to six digits; measured against the scale before it counted the fuel
/// energy released, [`balance`]: with it the thousandfold's worst shot closes to 1.2e-7). The
/// HCCI engine keeps the default: its audit closes to 5e-8 without, and its evaluations are
/// its speed.
pub const ACCUMULATOR_ATOL_FACTOR: f64 = 1e-3;

/// Run every shot of a scenario.
pub fn simulate(s: &FpcScenario) -> Result<FpcRun, ScenarioError> {
    Ok(simulate_model(&FpcModel::new(s)?))
}

/// Run every shot of a model already derived from its scenario ([`FpcModel::new`], which
/// checks every input, so a caller can refuse bad input before it prepares anything else).
pub fn simulate_model(model: &FpcModel) -> FpcRun {
    let s = &model.scenario;
    let t_amb = s.ambient.temperature.si;
    let mut reservoir = model.initial_reservoir();
    let mut out = FpcRun {
        model: model.clone(),
        shots: Vec::new(),
        first: None,
        last: None,
        failure: None,
    };
    let n = s.simulation.shots;
    for shot in 1..=n {
        let result = model
            .network(reservoir)
            .and_then(|net| run(&net, &model.solver_options()).map(|o| (net, o)));
        let (net, output) = match result {
            Ok(v) => v,
            Err(e) => {
                out.failure = Some(e);
                break;
            }
        };
        let metrics = shot_metrics(model, &net, &output, shot);
        let columns = timeseries::columns(&net, &output);
        let failed = output.failure.clone().or_else(|| {
            let r = metrics.energy_balance_residual;
            // (a residual that is not a number has not closed either)
            (r.is_nan() || r > ENERGY_RESIDUAL_LIMIT).then_some(SimError::EnergyBalance {
                residual: r,
                limit: ENERGY_RESIDUAL_LIMIT,
                setting: "simulation.rtol".into(),
            })
        });
        // Carry the reservoir state over to the next shot.
        if let Some(ri) = net.chambers.iter().position(|c| c.name == "reservoir") {
            let (_, y) = output.last();
            net.eval(
                output.times[output.times.len() - 1],
                y,
                output.modes.last().unwrap_or(&Modes::default()),
                None,
            )
            .ok();
            let ev = net.last_eval();
            let ce = &ev.chambers[ri];
            reservoir = if s.reservoir.cools_between_shots {
                (ce.mass * ce.props.r * t_amb / ce.volume, t_amb)
            } else {
                (ce.pressure, ce.temperature)
            };
        }
        out.shots.push(metrics);
        if shot == 1 {
            out.first = Some((columns, output));
        } else if shot == n || failed.is_some() {
            out.last = Some((columns, output));
        }
        if let Some(e) = failed {
            out.failure = Some(e);
            break;
        }
    }
    out
}

/// Energy and mass balance at one state: the energy residual \[J\], the energy scale it is
/// measured against \[J\], the relative mass residual, and the audit terms.
///
/// The scale is the sum of the magnitudes of every term of the balance (the changes of the
/// internal, kinetic and potential energies, the boundaries' enthalpy, the atmosphere's work,
/// the friction and impact losses) and of the fuel energy the combustion has released,
/// `LHV × m_burned` (`EnergyAudit::fuel_energy_released`). The internal energy is
/// formation-inclusive, so burning changes it by nothing: the chemical energy the burn turns
/// into heat is an exchange inside `U` that the integration must carry (the burn's species and
/// energy), and without it a charge that burns while the piston is all but still (a spark just
/// before the end time) was measured against the few 1e-4 J its gas had done, not the joules
/// it had released (the HCCI audit's scale counts [`crate::hcci::CycleAudit::heat_released`]
/// likewise).
pub fn balance(net: &Network, y0: &[f64], y: &[f64]) -> (f64, f64, f64, EnergyAudit) {
    let e0 = net.stored_energy(y0);
    let e1 = net.stored_energy(y);
    let be = net.boundary_energy(y);
    let d_u = e1.internal - e0.internal;
    let d_k = e1.kinetic - e0.kinetic;
    let d_p = e1.potential - e0.potential;
    let res = (d_u + d_k + d_p) - be.net_input();
    let l = net.layout();
    // (from the shot's start, whose burn accumulators are zero: a spark at the start with no
    // burn duration has burned its charge into `y0` already)
    let released: f64 = net
        .combustions
        .iter()
        .enumerate()
        .map(|(k, cm)| cm.lhv * y[l.burn[k]])
        .sum();
    let scale = d_u.abs() + d_k.abs() + d_p.abs() + be.magnitude() + released.abs();
    let (m0, _) = net.mass_account(y0);
    let (m1, inflow) = net.mass_account(y);
    let flows: f64 = l.flow.iter().map(|&o| y[o].abs()).sum();
    let mres = (m1 - m0 - inflow).abs() / (m0 + flows);
    let mut audit = EnergyAudit {
        delta_internal_energy: d_u,
        delta_kinetic_energy: d_k,
        delta_potential_energy: d_p,
        atmosphere_work: be.face_work,
        boundary_enthalpy: be.flow_in,
        friction_loss: be.dissipated,
        impact_loss: be.impact,
        residual: res,
        ..Default::default()
    };
    for (i, c) in net.chambers.iter().enumerate() {
        let w = y[l.chamber_work[i]];
        match c.name.as_str() {
            "combustion" => audit.combustion_work = w,
            "compressor" => audit.compressor_work = -w,
            _ => {}
        }
    }
    // (`+ 0.0`: an empty float sum is −0.0, which summary.json wrote as "-0.0")
    audit.fuel_energy_released = released + 0.0;
    (res, scale, mres, audit)
}

fn shot_metrics(m: &FpcModel, net: &Network, out: &RunOutput, shot: usize) -> ShotMetrics {
    let s = &m.scenario;
    let l = net.layout();
    let p_atm = s.ambient.pressure.si;
    let t_amb = s.ambient.temperature.si;
    let y0 = &out.states[0];
    let (t_end, y_end) = out.last();
    let ns = l.species;
    let oc = l.chamber[0];
    let charge_mass: f64 = y0[oc..oc + ns].iter().sum();
    let fuel_mass = if m.burned_start {
        // the burned charge was made of fuel and air in the charge proportions
        charge_mass * m.fuel_fraction()
    } else {
        // (with the fuel a spark at the start burned at once, before the first record: the
        // burn's accumulator, which starts every shot at zero)
        y0[oc + m.fuel] + l.burn.first().map_or(0.0, |&o| y0[o])
    };
    let fuel_energy = fuel_mass * m.lhv;
    let ob = l.body[0];
    let mut mt = ShotMetrics {
        shot,
        charge_mass,
        fuel_mass,
        fuel_energy,
        simulated_time: t_end,
        wall_time: out.wall_time,
        steps: out.stats.steps,
        rejected_steps: out.stats.rejected_steps,
        rhs_evaluations: out.stats.rhs_evaluations,
        ..Default::default()
    };
    // Residuals and peaks over the recorded states. The relative energy residual is the
    // largest closing error over the shot divided by the largest energy scale of the shot (the
    // sum of the magnitudes of all audit terms and of the fuel energy released, `balance`),
    // so an early state with little energy moved does not inflate it.
    let (mut res_max, mut scale_max) = (0.0_f64, 0.0_f64);
    // the recorded time of the peak combustion pressure
    let mut t_peak = out.times.first().copied().unwrap_or(0.0);
    for (i, y) in out.states.iter().enumerate() {
        let (er, scale, mr, _) = balance(net, y0, y);
        res_max = res_max.max(er.abs());
        scale_max = scale_max.max(scale);
        mt.mass_balance_residual = mt.mass_balance_residual.max(mr);
        mt.peak_piston_speed = mt.peak_piston_speed.max(y[ob + 1].abs());
        if net.eval(out.times[i], y, &out.modes[i], None).is_ok() {
            let e = net.last_eval();
            let p_c = net
                .chambers
                .iter()
                .position(|c| c.name == "compressor")
                .map_or(p_atm, |k| e.chambers[k].pressure);
            let gas_force = (e.chambers[0].pressure - p_atm) * m.a_e - (p_c - p_atm) * m.a_c;
            mt.peak_gas_force = if i == 0 {
                gas_force
            } else {
                mt.peak_gas_force.max(gas_force)
            };
            mt.peak_compressor_pressure = mt.peak_compressor_pressure.max(p_c);
            if e.chambers[0].pressure > mt.peak_combustion_pressure {
                t_peak = out.times[i];
            }
            mt.peak_combustion_pressure = mt.peak_combustion_pressure.max(e.chambers[0].pressure);
            mt.peak_combustion_temperature = mt
                .peak_combustion_temperature
                .max(e.chambers[0].temperature);
        }
    }
    mt.energy_balance_residual = res_max / scale_max.max(1e-300);
    let (_, _, _, audit) = balance(net, y0, y_end);
    mt.energy_audit = audit;
    // Full expansion: the first crossing of p_atm after the peak pressure (a spark charge
    // below the atmosphere crosses it upwards as it burns, before the piston moves: that is
    // no full expansion).
    let fe = out
        .events
        .iter()
        .zip(0..)
        .find(|(e, _)| e.element == "full-expansion" && e.time > t_peak);
    let ve0 = m.dead_e + m.a_e * m.x0;
    // W_e and V_e/V_e0 at a recorded state
    let expansion_at = |y: &[f64]| {
        let ve = m.dead_e + m.a_e * y[ob];
        (y[l.chamber_work[0]] - p_atm * (ve - ve0), ve / ve0)
    };
    // (the state recorded at the event: the solver records one at every event's time)
    let i_fe = fe.and_then(|(ev, _)| out.times.iter().position(|&t| t >= ev.time));
    mt.full_expansion_reached = i_fe.is_some();
    // Without full expansion (the chamber is still above p_atm at the end of the stroke, as in
    // the prototype), W_e is the work of the whole shot, its last state's; whether that is
    // the shot's or a partial one's is known once its end is (below).
    let (w_e, ratio) = match i_fe {
        Some(i) => {
            let y = &out.states[i];
            mt.full_expansion_time = Some(out.times[i]);
            mt.kinetic_energy_at_full_expansion = Some(0.5 * s.piston.mass.si * y[ob + 1].powi(2));
            expansion_at(y)
        }
        // (not reached: no time or kinetic energy of full expansion, rather than the
        // cut-off's)
        None => expansion_at(y_end),
    };
    mt.end_speed = y_end[ob + 1];
    mt.end_position = y_end[ob];
    mt.stroke_fraction = (y_end[ob] - m.x0) / (m.stroke - m.x0);
    if let Some(e) = out
        .events
        .iter()
        .find(|e| e.element == "end" && matches!(e.kind, EventKind::Latch | EventKind::Impact))
    {
        mt.reached_end = true;
        mt.arrival_speed = Some(e.value.abs());
    }
    mt.end_reason = match &out.stop_reason {
        StopReason::EndTime => END_TIME.into(),
        StopReason::Event { element, kind } => format!(
            "{element} ({})",
            serde_json::to_value(kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        ),
        StopReason::Failed => END_FAILED.into(),
    };
    for (f, fc) in net.flows.iter().enumerate() {
        match fc.name.as_str() {
            "delivery" => mt.delivered_mass = y_end[l.flow[f]],
            "intake" => mt.breathed_in_mass = y_end[l.flow[f]],
            _ => {}
        }
    }
    let gamma_air = m.air_medium.gamma(&m.air, t_amb);
    let r_air = m.air_medium.gas_constant(&m.air);
    match s.reservoir.model {
        ReservoirModel::Held => {
            let ps = s.reservoir.pressure.si;
            let vf = mt.delivered_mass * r_air * t_amb / ps;
            mt.energy_stored = rb::stored_energy(ps, vf, p_atm, gamma_air);
            mt.energy_stored_tian =
                rb::tian_stored_energy(ps, mt.delivered_mass, r_air, t_amb, p_atm);
            mt.reservoir_pressure_start = ps;
            mt.reservoir_pressure_end = ps;
            mt.reservoir_pressure_cooled = ps;
        }
        ReservoirModel::Finite => {
            if let Some(ri) = net.chambers.iter().position(|c| c.name == "reservoir") {
                let o = l.chamber[ri];
                let v = net.chambers[ri].volume.v0;
                let m0: f64 = y0[o..o + ns].iter().sum();
                let m1: f64 = y_end[o..o + ns].iter().sum();
                let p_start = m0 * r_air * t_amb / v;
                let p_cool = m1 * r_air * t_amb / v;
                mt.reservoir_pressure_start = net.chambers[ri].initial.pressure;
                if net
                    .eval(
                        t_end,
                        y_end,
                        out.modes.last().unwrap_or(&Modes::default()),
                        None,
                    )
                    .is_ok()
                {
                    mt.reservoir_pressure_end = net.last_eval().chambers[ri].pressure;
                }
                mt.reservoir_pressure_cooled = p_cool;
                mt.energy_stored =
                    rb::reservoir_energy_change(v, p_start, p_cool, p_atm, gamma_air);
                mt.energy_stored_tian = rb::tian_stored_energy(p_cool, m1, r_air, t_amb, p_atm)
                    - rb::tian_stored_energy(p_start, m0, r_air, t_amb, p_atm);
            }
        }
    }
    // A shot that did not finish (the solver failed, or the end time came before its stroke
    // ended or its charge had burned) has the work of part of an expansion, unless it reached
    // full expansion first: unmeasured, `null` in the summary, as the full-expansion time of a
    // shot that never reached it
    let unfinished = m.unfinished(&mt);
    if mt.full_expansion_reached || unfinished.is_none() {
        mt.expansion_work = Some(w_e);
        mt.expansion_ratio = Some(ratio);
    }
    if fuel_energy > 0.0 {
        // (Eq. 2 of a charge that had not burned would be of part of its fuel)
        if !matches!(unfinished, Some(Unfinished::Unburned { .. })) {
            mt.eta_ke = mt.expansion_work.map(|w| w / fuel_energy);
        }
        mt.eta_total = Some(mt.energy_stored / fuel_energy);
    }
    // Eq. 7 needs expansion work: a piston that never left its start did none
    mt.eta_pe = mt
        .expansion_work
        .filter(|&w| w > 0.0)
        .map(|w| mt.energy_stored / w);
    // Eq. 8 is undefined without delivered air (it tends to −∞): unmeasured, `null` in the
    // summary, and so is its product eta_sys
    if mt.delivered_mass > 0.0 {
        let k_air = 1.0 - m.fuel_fraction();
        mt.eta_invest = Some((mt.delivered_mass - k_air * charge_mass) / mt.delivered_mass);
    }
    if unfinished.is_some() {
        // the shot stopped part-way: the stored energy and the air delivered are of part of a
        // shot, and so would be every efficiency of them (eta_ke is kept where the expansion
        // finished first, above: Eq. 2 needs nothing after full expansion)
        for eta in [&mut mt.eta_pe, &mut mt.eta_total, &mut mt.eta_invest] {
            *eta = None;
        }
    }
    mt.eta_sys = mt.eta_total.zip(mt.eta_invest).map(|(t, i)| t * i);
    if mt.energy_balance_residual.is_nan() || mt.energy_balance_residual > ENERGY_RESIDUAL_LIMIT {
        // a shot that lost track of its energy (it fails, `simulate_model`): no efficiency of
        // it is a measurement
        for eta in [
            &mut mt.eta_ke,
            &mut mt.eta_pe,
            &mut mt.eta_total,
            &mut mt.eta_invest,
            &mut mt.eta_sys,
        ] {
            *eta = None;
        }
    }
    mt
}
