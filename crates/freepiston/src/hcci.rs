//! The miniature HCCI free-piston engine compressor of Tian, Kittelson & Durfee (2009): from a
//! scenario to a network, a run from start to limit cycle, per-cycle metrics and an energy
//! audit.
//!
//! A cycle runs from one trapping of the charge (the exhaust port closes on the compression
//! stroke) to the next: compression, HCCI ignition by the integral, Wiebe burn, expansion while
//! the compressor delivers, blow-down through the exhaust port, scavenging through the transfer
//! port, and the rebound towards the head. Frequency is emergent and is measured between
//! successive top dead centres (the turning points nearest the head).

use std::sync::Arc;
use std::time::Instant;

use freepiston_analysis::riofrio_barth as rb;
use freepiston_gas::{
    lower_heating_value, reaction_mass_coefficients, stoichiometric_air_fuel_ratio,
    IdealGasMixture, Medium, SpeciesSet,
};
use serde::Serialize;

use crate::error::SimError;
use crate::network::*;
use crate::scenario::fpc::ReservoirModel;
use crate::scenario::hcci::{HeatModel, Restart};
use crate::scenario::quantity::Auto;
use crate::scenario::{HcciScenario, ScenarioError};
use crate::solver::{run_from, RunOutput, SolverOptions, StepControl};

/// Indices of the network's parts.
pub mod ix {
    /// Body: the piston.
    pub const PISTON: usize = 0;
    /// Body: the reed tip.
    pub const REED: usize = 1;
    /// Chamber: the cylinder.
    pub const CYLINDER: usize = 0;
    /// Chamber: the crankcase.
    pub const CRANKCASE: usize = 1;
    /// Chamber: the compressor.
    pub const COMPRESSOR: usize = 2;
    /// Chamber: the reservoir, when it is finite (a held reservoir is a boundary).
    pub const RESERVOIR: usize = 3;
    /// Flow: reed valve.
    pub const REED_FLOW: usize = 0;
    /// Flow: transfer port.
    pub const TRANSFER: usize = 1;
    /// Flow: exhaust port.
    pub const EXHAUST: usize = 2;
    /// Flow: compressor inlet.
    pub const INLET: usize = 3;
    /// Flow: compressor delivery.
    pub const DELIVERY: usize = 4;
}

/// The carburettor's fresh charge at `p` \[Pa\] and `t` \[K\] [kg/m³]: the reference density of
/// the delivery, intake and charging ratios (Heywood, *Internal Combustion Engine
/// Fundamentals*, §7.2: delivered mixture over "displaced volume × ambient mixture density"
/// for an engine that delivers mixture).
pub fn charge_density(m: &HcciModel, p: f64, t: f64) -> f64 {
    p / (m.charge_medium.gas_constant(&m.charge) * t)
}

/// Everything derived from a scenario before the run.
#[derive(Clone, Debug)]
pub struct HcciModel {
    /// Species carried by every chamber.
    pub species: SpeciesSet,
    /// Fuel index.
    pub fuel: usize,
    /// Air mass fractions.
    pub air: Vec<f64>,
    /// Fresh charge (carburettor mixture) mass fractions.
    pub charge: Vec<f64>,
    /// The fuel species' own LHV [J/kg].
    pub lhv_species: f64,
    /// The heating value released and used in efficiencies [J/kg].
    pub lhv: f64,
    /// Stoichiometric air–fuel ratio.
    pub afr_stoich: f64,
    /// Cylinder medium.
    pub cylinder_medium: Arc<dyn Medium>,
    /// Crankcase and intake medium (NASA-7).
    pub charge_medium: Arc<dyn Medium>,
    /// Compressor, reservoir and atmosphere medium.
    pub air_medium: Arc<dyn Medium>,
    /// Engine piston area \[m²\].
    pub a_e: f64,
    /// Compressor piston area \[m²\].
    pub a_c: f64,
    /// Travel `x_max` \[m\].
    pub travel: f64,
    /// The scenario.
    pub scenario: HcciScenario,
}

/// The fuel an ignition block was fitted to, from the `source` that `fit-ignition` writes
/// (`"…, fuel c12h26:1, oxidizer …"`); `None` for a block without one.
fn fitted_fuel(source: &str) -> Option<&str> {
    let rest = source
        .split(", fuel ")
        .nth(1)
        .or_else(|| source.strip_prefix("fuel "))?;
    let name = rest.split([':', ',', ' ']).next()?.trim();
    (!name.is_empty()).then_some(name)
}

/// The built-in species that stands for a fuel that is a mixture, not a species (`"diesel"`,
/// `"kerosene"`), with what it stands for, so that `fuel = "diesel"` is answered with the
/// species to write. (Species' own common names, `"n-heptane"` or `"propane"`, are aliases the
/// species set already accepts.)
fn species_for_fuel_name(name: &str) -> Option<(&'static str, &'static str)> {
    let n = name.trim().to_lowercase().replace(['_', ' '], "-");
    Some(match n.as_str() {
        "diesel" | "model-diesel" | "diesel-fuel" | "kerosene" | "jet-fuel" | "jp-8" | "jp8" => (
            "NC12H26",
            "n-dodecane, the surrogate for kerosene-based model diesel fuel",
        ),
        "natural-gas" => ("CH4", "methane"),
        _ => return None,
    })
}

impl HcciModel {
    /// Derive the model from a scenario.
    pub fn new(s: &HcciScenario) -> Result<Self, ScenarioError> {
        s.validate()?;
        let k = &s.carburettor;
        let builtin = SpeciesSet::builtin();
        let f0 = builtin.require(&k.fuel).map_err(|e| {
            let lead = match species_for_fuel_name(&k.fuel) {
                Some((species, what)) => format!(
                    "a fuel is named by its species: for {} write \"{species}\" ({what})",
                    k.fuel.trim()
                ),
                None => e.to_string(),
            };
            ScenarioError::invalid(
                "carburettor.fuel",
                format!("\"{}\"", k.fuel),
                format!(
                    "{lead}; the engine's fuels are built-in species: NC12H26 (n-dodecane, for model \
                     diesel fuel) or NC7H16 (n-heptane), or another built-in fuel (C3H8, CH4, H2, CO)"
                ),
            )
        })?;
        // an ignition block fitted to another fuel would ignite this one by that fuel's
        // chemistry, silently: its `source` (as `fit-ignition` writes it) names the fuel
        if let Some(fitted) = fitted_fuel(&s.combustion.ignition.source) {
            if builtin.index(fitted).is_some_and(|i| i != f0) {
                return Err(ScenarioError::invalid(
                    "combustion.ignition",
                    format!("fitted to {fitted}"),
                    format!(
                        "its coefficients were fitted to {fitted} (its `source`), but carburettor.fuel is {}: \
                         fit a block to this fuel (`freepiston fit-ignition --mechanism MECH.yaml --fuel ...` \
                         writes one) and put it in [combustion.ignition], or edit its `source` if the \
                         coefficients are meant for this fuel",
                        k.fuel
                    ),
                ));
            }
        }
        let fuel_name = builtin.get(f0).name.clone();
        let mut names: Vec<&str> = vec!["N2", "O2", "AR", "CO2", "H2O"];
        if !names.contains(&fuel_name.as_str()) {
            names.push(&fuel_name);
        }
        let err = |e: freepiston_gas::GasError| {
            ScenarioError::invalid("carburettor.fuel", &k.fuel, e.to_string())
        };
        let species = builtin.subset(&names).map_err(err)?;
        let fuel = species.require(&fuel_name).map_err(err)?;
        let air_moles = crate::scenario::air_mole_fractions(&s.ambient.air)?;
        let air = species
            .mass_fractions_from_moles(&air_moles)
            .map_err(|e| ScenarioError::invalid("ambient.air", &s.ambient.air, e.to_string()))?;
        let afr_stoich = stoichiometric_air_fuel_ratio(&species, fuel, &air).map_err(err)?;
        let lhv_species = lower_heating_value(&species, fuel).map_err(err)?;
        let lhv = k.lhv.map_or(lhv_species, |q| q.si);
        if lhv.is_nan() || lhv <= 0.0 {
            return Err(ScenarioError::invalid(
                "carburettor.lhv",
                lhv,
                "must be greater than zero",
            ));
        }
        let far = k.equivalence_ratio / afr_stoich;
        let mut charge: Vec<f64> = air.iter().map(|a| a / (1.0 + far)).collect();
        charge[fuel] += far / (1.0 + far);
        let t_amb = s.ambient.temperature.si;
        let cylinder_medium = crate::fpc::medium(
            s.cylinder.gas,
            &species,
            None,
            None,
            &charge,
            t_amb,
            "cylinder.gas",
        )?;
        let charge_medium: Arc<dyn Medium> = Arc::new(IdealGasMixture::new(species.clone()));
        let air_medium = crate::fpc::medium(
            s.compressor.gas,
            &species,
            None,
            None,
            &air,
            t_amb,
            "compressor.gas",
        )?;
        let a_e = s.engine_area();
        let a_c = std::f64::consts::FRAC_PI_4 * s.compressor.bore.si.powi(2);
        let model = Self {
            species,
            fuel,
            air,
            charge,
            lhv_species,
            lhv,
            afr_stoich,
            cylinder_medium,
            charge_medium,
            air_medium,
            a_e,
            a_c,
            travel: s.piston.travel.si,
            scenario: s.clone(),
        };
        // a `[restart]` state must fit this engine and be one its models can evaluate: known
        // before the run (and before any output folder is made)
        if let Some(r) = &s.restart {
            let net = model
                .network()
                .map_err(|e| crate::scenario::hcci::network_error(&e))?;
            // the names first: a value check that sums over names (a chamber's gas) would
            // misread a missing line as a wrong value
            net.restart_names(&r.state).map_err(|e| restart_error(&e))?;
            r.validate(s.piston.travel.si, s.crankcase.reed.max_lift.si)?;
            net.restart_state(&r.state).map_err(|e| restart_error(&e))?;
        }
        Ok(model)
    }

    /// Cylinder volume \[m³\] at piston position `x`.
    pub fn cylinder_volume(&self, x: f64) -> f64 {
        self.scenario.cylinder.clearance_volume.si + self.a_e * x
    }

    /// The mean piston speed used by Annand's correlation [m/s].
    pub fn mean_piston_speed(&self) -> f64 {
        let s = &self.scenario;
        match s
            .cylinder
            .heat_transfer
            .as_ref()
            .and_then(|h| h.mean_piston_speed)
        {
            Some(Auto::Given(q)) => q.si,
            _ => 2.0 * s.cylinder.exhaust_port.open_position.si * s.simulation.nominal_frequency.si,
        }
    }

    /// Build the network.
    pub fn network(&self) -> Result<Network, SimError> {
        let s = &self.scenario;
        let p_atm = s.ambient.pressure.si;
        let t_amb = s.ambient.temperature.si;
        let mut net = Network::new(self.species.clone());
        let p = &s.piston;
        let piston = net.add_body(Body::new(
            "piston",
            p.mass.si,
            p.initial_position.si,
            p.initial_velocity.map_or(0.0, |q| q.si),
        )?);
        let r = &s.crankcase.reed;
        let beam = ReedBeam::new(
            r.length.si,
            r.width.si,
            r.thickness.si,
            r.youngs_modulus.map_or(200e9, |q| q.si),
            r.density.unwrap_or(7850.0),
        )?;
        let reed = net.add_body(Body::new("reed", beam.equivalent_mass(), 0.0, 0.0)?);
        debug_assert_eq!((piston, reed), (ix::PISTON, ix::REED));
        let fresh = |p: f64| GasState {
            pressure: p,
            temperature: t_amb,
            mass_fractions: self.charge.clone(),
        };
        let mut cyl = Chamber::new(
            "cylinder",
            self.cylinder_medium.clone(),
            VolumeLaw {
                v0: s.cylinder.clearance_volume.si,
                terms: vec![(piston, self.a_e)],
            },
            fresh(p_atm),
        )?;
        cyl.initial_fresh_fraction = 1.0;
        let cyl = net.add_chamber(cyl);
        let mut cc = Chamber::new(
            "crankcase",
            self.charge_medium.clone(),
            VolumeLaw {
                v0: s.crankcase.volume_at_head.si,
                terms: vec![(piston, -self.a_e)],
            },
            fresh(p_atm),
        )?;
        cc.initial_fresh_fraction = 1.0;
        let cc = net.add_chamber(cc);
        let x_max = self.travel;
        let comp = net.add_chamber(Chamber::new(
            "compressor",
            self.air_medium.clone(),
            VolumeLaw {
                v0: s.compressor.clearance_volume.si + self.a_c * x_max,
                terms: vec![(piston, -self.a_c)],
            },
            GasState {
                pressure: s.compressor.initial_pressure.map_or(p_atm, |q| q.si),
                temperature: t_amb,
                mass_fractions: self.air.clone(),
            },
        )?);
        let atm = net.add_boundary(Boundary::new(
            "atmosphere",
            self.air_medium.clone(),
            GasState {
                pressure: p_atm,
                temperature: t_amb,
                mass_fractions: self.air.clone(),
            },
            vec![(piston, self.a_c)],
        )?);
        let mut carb = Boundary::new(
            "carburettor",
            self.charge_medium.clone(),
            GasState {
                pressure: s.carburettor.pressure.map_or(p_atm, |q| q.si),
                temperature: t_amb,
                mass_fractions: self.charge.clone(),
            },
            vec![],
        )?;
        carb.fresh = 1.0;
        let carb = net.add_boundary(carb);
        let res_state = GasState {
            pressure: s.reservoir.pressure.si,
            temperature: t_amb,
            mass_fractions: self.air.clone(),
        };
        let volume = (s.reservoir.model == ReservoirModel::Finite)
            .then(|| s.reservoir.volume.map_or(0.0, |q| q.si));
        let res = net.add_reservoir("reservoir", self.air_medium.clone(), res_state, volume)?;
        // flows, in the order of `ix`
        net.add_flow(
            "reed",
            carb,
            cc,
            ReedFlow::new(
                reed,
                r.port_width.si,
                r.port_length.si,
                r.discharge_coefficient.unwrap_or(0.7),
            )?,
        );
        let port = |name: &str, q: &crate::scenario::hcci::Port| {
            UncoveredPort::new(
                name,
                piston,
                q.open_position.si,
                q.width.si,
                q.height.si,
                q.discharge_coefficient.unwrap_or(0.7),
            )
        };
        net.add_flow(
            "transfer",
            cc,
            cyl,
            port("transfer", &s.cylinder.transfer_port)?,
        );
        net.add_flow(
            "exhaust",
            cyl,
            atm,
            port("exhaust", &s.cylinder.exhaust_port)?,
        );
        let sc = s.cylinder.scavenging.clone();
        net.flows[ix::EXHAUST].scavenging = Some(Scavenging {
            displacement: sc.as_ref().and_then(|s| s.displacement).unwrap_or(0.5),
            short_circuit: sc.as_ref().and_then(|s| s.short_circuit).unwrap_or(0.1),
            transfer: ix::TRANSFER,
            fresh_composition: self.charge.clone(),
        });
        net.add_flow(
            "inlet",
            atm,
            comp,
            s.compressor.inlet_valve.check_valve("inlet")?,
        );
        net.add_flow(
            "delivery",
            comp,
            res,
            s.compressor.delivery_valve.check_valve("delivery")?,
        );
        let t_wall = s.cylinder.wall_temperature.map_or(450.0, |q| q.si);
        // the gap of the combustion side leaks to the crankcase, the compressor's to the
        // atmosphere (the gap runs the other way along x)
        for (name, spec, bore, from, to, t_gap, direction) in [
            (
                "leakage",
                &s.cylinder.leakage,
                p.bore.si,
                cyl,
                cc,
                t_wall,
                1.0,
            ),
            (
                "compressor_leakage",
                &s.compressor.leakage,
                s.compressor.bore.si,
                comp,
                atm,
                t_amb,
                -1.0,
            ),
        ] {
            if let Some(l) = spec.as_ref().filter(|l| l.enabled) {
                net.add_flow(
                    name,
                    from,
                    to,
                    GapLeakage::new(
                        name,
                        piston,
                        bore,
                        l.length.si,
                        l.gap_tdc.si,
                        l.gap_bdc_si(),
                        x_max,
                        l.oil_sealing_or_dry(),
                        t_gap,
                        direction,
                    )?,
                );
            }
        }
        // forces
        net.add_force(
            "spring",
            piston,
            LinearSpring::new("spring", s.spring.stiffness.si, s.spring.free_position.si)?,
        );
        if let Some(c) = p.viscous_friction.filter(|q| q.si > 0.0) {
            net.add_force("friction", piston, ViscousDamper { coefficient: c.si });
        }
        let k_eq = beam.stiffness();
        net.add_force(
            "reed_stiffness",
            reed,
            LinearSpring::new("reed", k_eq, 0.0)?,
        );
        let zeta = r.damping_ratio.unwrap_or(0.05);
        net.add_force(
            "reed_damping",
            reed,
            ViscousDamper {
                coefficient: 2.0 * zeta * (k_eq * beam.equivalent_mass()).sqrt(),
            },
        );
        net.add_force(
            "reed_pressure",
            reed,
            ReedPressureForce::tian(carb, cc, beam.area()),
        );
        let e = p.restitution.unwrap_or(0.3);
        net.stops
            .push(EndStop::new("head", piston, 0.0, StopSide::Lower, e, 1e-4)?);
        net.stops.push(EndStop::new(
            "end",
            piston,
            x_max,
            StopSide::Upper,
            e,
            1e-4,
        )?);
        let er = r.restitution.unwrap_or(0.3);
        net.stops.push(EndStop::new(
            "reed_seat",
            reed,
            0.0,
            StopSide::Lower,
            er,
            1e-3,
        )?);
        net.stops.push(EndStop::new(
            "reed_retainer",
            reed,
            r.max_lift.si,
            StopSide::Upper,
            er,
            1e-3,
        )?);
        if let Some(h) = s
            .cylinder
            .heat_transfer
            .as_ref()
            .filter(|h| h.model == HeatModel::Annand)
        {
            net.add_heat(
                "annand",
                ix::CYLINDER,
                AnnandHeatTransfer {
                    bore: p.bore.si,
                    a: h.a.unwrap_or(0.49),
                    b: h.b.unwrap_or(0.7),
                    c_burning: h.c_burning.unwrap_or(0.576),
                    c_other: h.c_other.unwrap_or(0.0),
                    wall_temperature: t_wall,
                    mean_piston_speed: self.mean_piston_speed(),
                    prandtl: 0.7,
                },
            );
        }
        let ig = &s.combustion.ignition;
        let burn = &s.combustion.burn;
        net.combustions.push(WiebeCombustion {
            name: "hcci".into(),
            chamber: ix::CYLINDER,
            fuel: self.fuel,
            oxygen: self.species.require("O2")?,
            coefficients: reaction_mass_coefficients(&self.species, self.fuel)?,
            lhv: self.lhv,
            heat_release_adjust: self.lhv - self.lhv_species,
            ignition: Ignition::Integral(IgnitionIntegral {
                c1: ig.c1,
                c2: ig.c2,
                n: ig.n,
                a: ig.a,
                b: ig.b,
                threshold: ig.threshold,
                arm_body: piston,
                arm_position: s.cylinder.exhaust_port.open_position.si,
            }),
            wiebe: Wiebe::new(
                burn.duration.si,
                burn.a.unwrap_or(5.0),
                burn.m.unwrap_or(2.0),
            )?,
        });
        net.observers.push(Observer::TurningPoint {
            name: "turn".into(),
            body: piston,
        });
        net.set_laminar_ratio(s.simulation.laminar_pressure_ratio);
        net.set_port_relaxation(s.simulation.port_relaxation_time.si);
        net.finalize()?;
        Ok(net)
    }
}

/// Where the energy of one cycle went \[J\].
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct CycleAudit {
    /// Fuel energy inducted through the reed valve, `m_fuel LHV`.
    pub fuel_energy: f64,
    /// Chemical energy released by combustion, `LHV × fuel burned`.
    pub heat_released: f64,
    /// Indicated work `∮ p dV` of the cylinder.
    pub indicated_work: f64,
    /// Heat lost to the cylinder walls (positive for a loss).
    pub heat_loss: f64,
    /// Enthalpy carried from the cylinder to the crankcase through the gap (net).
    pub leakage_enthalpy: f64,
    /// Net enthalpy carried from the cylinder to the atmosphere by the exhaust port
    /// (formation-inclusive, so negative for products, whose formation enthalpies are).
    pub exhaust_enthalpy: f64,
    /// Net enthalpy in through the reed (the fresh charge, formation-inclusive).
    pub intake_enthalpy: f64,
    /// Work done on the compressor gas, `−∮ p_c dV_c`.
    pub compressor_work: f64,
    /// Enthalpy delivered to the reservoir.
    pub delivered_enthalpy: f64,
    /// Change of spring (and reed) potential energy.
    pub spring_energy_change: f64,
    /// The piston's viscous friction, `c ∫ v² dt` (positive for a loss).
    pub friction_loss: f64,
    /// The reed's structural damping (positive for a loss). It and [`Self::reed_gas_work`]
    /// were netted into `friction_loss` before.
    #[serde(default)]
    pub reed_damping_loss: f64,
    /// The work of the gas's pressure force on the reed (the paper's CFD fits), an input to the
    /// bodies' energy (positive when the gas drives the reed); the reed gives it up to its
    /// damping and its seat impacts.
    #[serde(default)]
    pub reed_gas_work: f64,
    /// Impact losses at the stops.
    pub impact_loss: f64,
    /// Closing error of the whole-system balance over the cycle: [`Self::balance`]'s changes
    /// of stored energy less its inputs.
    pub residual: f64,
    /// `|residual|` over a scale of the energy moved in the cycle: the magnitudes of
    /// [`Self::balance`]'s stored-energy changes, enthalpy in, face work and wall heat, plus the
    /// internal transfers the integration must carry for the balance to close (the cylinder's
    /// indicated work, the compressor's work and the heat released). About three times the
    /// balance's own terms on the preset (0.76 J against 0.27 J); the residual over the fuel
    /// energy is of the same order.
    pub relative_residual: f64,
    /// The terms that close: the energy balance of the whole engine (its three chambers, a
    /// finite reservoir, the piston, the reed and the spring) over the cycle. The terms above
    /// are where the energy went, seen from the cylinder, and do not add up by themselves (the
    /// cylinder's leakage and transfer flows are internal, and the gas energies are
    /// formation-inclusive, so the heat released is no separate input).
    pub balance: EnergyBalance,
}

/// The whole engine's energy balance over one cycle \[J\]: `internal_energy_change +
/// kinetic_energy_change + potential_energy_change = enthalpy_in + face_work + wall_heat_in +
/// heating_value_adjustment + reed_gas_work − friction_loss − reed_damping_loss − impact_loss +
/// residual`, every term from the
/// integrated state (the accumulators of each flow, wall and body), so that the sum can be
/// checked from `summary.json` alone.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct EnergyBalance {
    /// Change of the chambers' internal energy, formation-inclusive (the chemical energy of the
    /// fuel is part of it, so burning it changes nothing here).
    pub internal_energy_change: f64,
    /// Change of the bodies' kinetic energy.
    pub kinetic_energy_change: f64,
    /// Change of the spring's and the reed's potential energy.
    pub potential_energy_change: f64,
    /// Net enthalpy in from the boundaries, formation-inclusive: the fresh charge from the
    /// carburettor, the exhaust to the atmosphere, the compressor's intake air, its delivery to
    /// a held reservoir, and the compressor gap's leakage.
    pub enthalpy_in: f64,
    /// Work of the atmosphere on the piston's back face.
    pub face_work: f64,
    /// Heat into the gas from the walls (negative: the heat loss).
    pub wall_heat_in: f64,
    /// `(LHV − LHV of the surrogate species) × fuel burned`: the release that brings the
    /// surrogate species' heating value to the fuel's (`carburettor.lhv`), zero without one.
    pub heating_value_adjustment: f64,
    /// The piston's friction ([`CycleAudit::friction_loss`]).
    pub friction_loss: f64,
    /// The reed's damping ([`CycleAudit::reed_damping_loss`]).
    #[serde(default)]
    pub reed_damping_loss: f64,
    /// The gas's work on the reed ([`CycleAudit::reed_gas_work`]).
    #[serde(default)]
    pub reed_gas_work: f64,
    /// Kinetic energy lost in impacts at the stops.
    pub impact_loss: f64,
}

/// The least fuel a cycle must draw in for its efficiencies and fuel retention to be
/// reported, as a fraction of the fuel its swept volume of fresh charge carries at ambient
/// density (a delivery ratio of 0.001 in fuel) [-]: below it they are `None`.
pub const MIN_FUEL_DRAWN: f64 = 1e-3;

/// Points per step of the interpolant ([`crate::refine`]) on the two steps either side of a
/// cycle's recorded peak pressure and temperature: their peaks are taken from it, within the
/// interpolant's error `h⁴/384 · max|p⁗|` and the sampling's `|p''| (h/32)²/2` of the
/// solution's (about 2e-5 on the preset: 8 points per step give 10.94065 MPa, 16 give
/// 10.94093; the recorded steps alone gave peaks 0.02–0.34 % low).
pub const PEAK_POINTS_PER_STEP: usize = 16;

/// Metrics of one engine cycle (trapping to trapping).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct CycleMetrics {
    /// Cycle number, from 1.
    pub cycle: usize,
    /// Start time \[s\].
    pub t_start: f64,
    /// End time \[s\].
    pub t_end: f64,
    /// Frequency between this cycle's TDC and the next \[Hz\]; `None` when the cycle has no TDC
    /// or the run ends before the next one.
    pub frequency_hz: Option<f64>,
    /// Stroke, BDC − TDC \[m\].
    pub stroke: f64,
    /// How many times the piston turns back towards BDC within the cycle with the ports
    /// covered (its compressions): 1 for an engine that scavenges every oscillation; 2 or more
    /// for a skip-fire cycle, whose fired expansion turns back short of the exhaust port, so
    /// that the burned charge is recompressed without firing before a rebound scavenges it,
    /// and the cycle (trapping to trapping, and `frequency_hz`) spans that many oscillations.
    /// Cycle 1 of a run from rest counts the start-up's bounces.
    #[serde(default)]
    pub oscillations: usize,
    /// TDC position \[m\].
    pub x_tdc: f64,
    /// BDC position \[m\].
    pub x_bdc: f64,
    /// Trapped geometric compression ratio `V(x_exhaust)/V(x_TDC)` [-].
    pub compression_ratio_geometric: f64,
    /// Compression ratio from pressure: the isentropic volume ratio of the pressure rise from
    /// trapping up to ignition (or TDC), carried on to TDC with the geometric ratio
    /// `V_c/V_TDC`; it equals the geometric ratio without leakage or heat loss [-].
    pub compression_ratio_actual: f64,
    /// Peak cylinder pressure \[Pa\]: of the recorded states and of the interpolant between
    /// them on the steps either side of the highest ([`PEAK_POINTS_PER_STEP`]).
    pub peak_pressure: f64,
    /// Peak cylinder temperature \[K\], found as the peak pressure is.
    pub peak_temperature: f64,
    /// Whether the charge ignited.
    pub ignited: bool,
    /// Ignition time relative to the TDC of the compression that fired \[s\] (negative: before
    /// TDC; in a cycle of several oscillations, the piston's turn nearest the ignition); `None`
    /// when not measured (no ignition, or no TDC in the cycle).
    pub ignition_minus_tdc: Option<f64>,
    /// Indicated work \[J\].
    pub indicated_work: f64,
    /// Indicated power, the indicated work times the frequency \[W\]; `None` without a frequency.
    pub indicated_power: Option<f64>,
    /// Fuel inducted \[kg\].
    pub fuel_inducted: f64,
    /// Fuel burned \[kg\].
    pub fuel_burned: f64,
    /// Indicated efficiency, indicated work over inducted fuel energy [-]; `None` when the
    /// cycle inducted no fuel, or less than [`MIN_FUEL_DRAWN`] of its swept volume's (as do
    /// the overall efficiencies and the fuel retention).
    pub indicated_efficiency: Option<f64>,
    /// Air delivered to the reservoir \[kg\].
    pub delivered_air: f64,
    /// Reservoir pressure the air is delivered to \[Pa\]: the set pressure of a held reservoir;
    /// for a finite one the mean of its pressures at the cycle's start and end (the pressure
    /// rises by a small fraction per cycle, so the mean is the delivery-weighted pressure to
    /// second order in that rise).
    pub delivery_pressure: f64,
    /// Stored energy per cycle, Tian's definition `(p − p_a)/p · m R T_a` \[J\]: of the air
    /// delivered, at the held reservoir's pressure; for a finite reservoir the change of its
    /// whole contents' (cooled to ambient) over the cycle, as for the compressor's shot.
    pub energy_stored_tian: f64,
    /// Stored energy per cycle, Riofrio & Barth Eq. 5 \[J\]: of the air delivered at the held
    /// reservoir's pressure; for a finite reservoir `E(p₂, V) − E(p₁, V)` of the whole
    /// reservoir, cooled to ambient (models.md §9: the air already in it is recompressed too).
    pub energy_stored_eq5: f64,
    /// Air power, Tian's definition \[W\]; `None` without a frequency.
    pub air_power_tian: Option<f64>,
    /// Air power, Eq. 5 \[W\]; `None` without a frequency.
    pub air_power_eq5: Option<f64>,
    /// Overall efficiency, Tian's stored energy over fuel energy [-]; `None` when the cycle
    /// inducted no fuel.
    pub overall_efficiency_tian: Option<f64>,
    /// Overall efficiency, Eq. 5 stored energy over fuel energy [-]; `None` when the cycle
    /// inducted no fuel.
    pub overall_efficiency_eq5: Option<f64>,
    /// Delivery ratio: the whole mass through the transfer port (the crankcase's gas: fresh
    /// charge, and the gas leaked past the piston into the crankcase) over `ρ_amb A_e × stroke`
    /// [-], `ρ_amb` the fresh charge's density at the ambient pressure and temperature
    /// ([`charge_density`]; the ratios below take it too). The trapping and charging efficiencies count the fresh charge alone (the transfer
    /// mass weighted by the fresh share of the crankcase gas it carried, step by step), so the
    /// charging efficiency is below `delivery_ratio × trapping_efficiency` by that share (0.98
    /// on the preset: the crankcase's purity, ~0.95, and the burned gas blown back into the
    /// crankcase as the port opens, which carries almost none). Heywood's delivered air, the air from outside, is the reed's intake:
    /// [`intake_ratio`](Self::intake_ratio).
    pub delivery_ratio: f64,
    /// Intake ratio: the net mass the reed valve draws in from outside this cycle over
    /// `ρ_amb A_e × stroke` [-]: Heywood's delivery ratio (§7.2, the air delivered measured at
    /// the engine's inlet), and the crankcase filling Tian et al.'s Fig. 11 plots. Over a
    /// converged cycle it is below [`delivery_ratio`](Self::delivery_ratio) by the gas leaked
    /// past the piston into the crankcase, which leaves through the transfer port too.
    /// `serde(default)` reads summaries written before it.
    #[serde(default)]
    pub intake_ratio: f64,
    /// Trapping efficiency: fresh mass trapped over fresh mass delivered [-]; `None` (0/0)
    /// when the cycle delivered no fresh charge (the piston did not reach the transfer port).
    pub trapping_efficiency: Option<f64>,
    /// Charging efficiency: fresh mass delivered this cycle and trapped, over `ρ_amb A_e ×
    /// stroke` (the trapping efficiency times the delivered fresh mass; the unburned charge a
    /// misfire carries over does not count) [-].
    pub charging_efficiency: f64,
    /// Fuel retention: fuel burned over fuel inducted in the cycle [-]. Over a converged cycle
    /// the share of the inducted fuel neither leaked nor short-circuited; in the first cycle,
    /// which also burns the charge the engine starts with, it can exceed 1. `None` when the
    /// cycle inducted no fuel.
    pub fuel_retention: Option<f64>,
    /// Energy audit.
    pub audit: CycleAudit,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunStatus {
    /// The cycle converged.
    Converged,
    /// The cycle limit was reached first.
    CycleLimit,
    /// The end time was reached first.
    EndTime,
    /// Several consecutive misfires stopped the engine.
    Misfire,
    /// The piston hit the cylinder head.
    HitHead,
    /// The piston hit the end of its travel and did not return.
    FailedToReturn,
    /// The piston stopped completing cycles: for 20 nominal periods it has not turned, or not
    /// closed the exhaust port on a new charge (it rests, or moves without reaching the ports).
    Stalled,
    /// The solver failed (see `failure`).
    Failed,
}

impl RunStatus {
    /// The status as `summary.json` writes it (`"converged"`, `"hit-head"`, …).
    pub fn as_str(&self) -> &'static str {
        match self {
            RunStatus::Converged => "converged",
            RunStatus::CycleLimit => "cycle-limit",
            RunStatus::EndTime => "end-time",
            RunStatus::Misfire => "misfire",
            RunStatus::HitHead => "hit-head",
            RunStatus::FailedToReturn => "failed-to-return",
            RunStatus::Stalled => "stalled",
            RunStatus::Failed => "failed",
        }
    }
}

/// A run of the engine.
#[derive(Clone, Debug)]
pub struct HcciRun {
    /// The model.
    pub model: HcciModel,
    /// Metrics per cycle.
    pub cycles: Vec<CycleMetrics>,
    /// Whether the limit cycle converged.
    pub converged: bool,
    /// The first cycle of the converged streak.
    pub converged_at: Option<usize>,
    /// How the run ended.
    pub status: RunStatus,
    /// The cycle at which the run ended abnormally (misfire, impact), if any.
    pub status_cycle: Option<usize>,
    /// First misfire, if any.
    pub first_misfire: Option<usize>,
    /// Cycles in which the piston struck the cylinder head.
    pub head_impacts: Vec<usize>,
    /// Cycles in which the piston struck the end of its travel.
    pub end_impacts: Vec<usize>,
    /// The whole run's states (the network needed to interpret them is rebuilt by `network()`).
    pub output: RunOutput,
    /// Solver failure, if any.
    pub failure: Option<SimError>,
    /// Wall time \[s\].
    pub wall_time: f64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Integration steps.
    pub steps: usize,
    /// Steps rejected by the integrator's error test.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations (the machine-independent measure of the work).
    pub rhs_evaluations: usize,
}

/// Run an engine scenario from its documented initial state to its limit cycle.
pub fn simulate(s: &HcciScenario) -> Result<HcciRun, ScenarioError> {
    let model = HcciModel::new(s)?;
    let start = Instant::now();
    let net = model
        .network()
        .map_err(|e| crate::scenario::hcci::network_error(&e))?;
    let sim = &s.simulation;
    let t_max = sim.end_time.map_or(2.0, |q| q.si);
    // A first segment of 20 nominal periods (fewer when the cycle limit is lower, so it is
    // kept) takes the engine through its start; after it, each segment is just long enough for
    // the convergence streak to complete (two periods more than the cycles it still lacks; see
    // below), so the run stops within about two cycles of converging instead of running out a
    // segment.
    let first_seg = (sim.max_cycles.min(20) as f64) / sim.nominal_frequency.si;
    // a restart is already running: its first segment is as long as a convergence streak
    let mut seg = if s.restart.is_some() {
        (((sim.converged_cycles + 2) as f64) / sim.nominal_frequency.si).min(first_seg)
    } else {
        first_seg
    };
    let mut total: Option<RunOutput> = None;
    // the documented start, or the `[restart]` table's state
    let mut state: Option<(Vec<f64>, Modes)> = match &s.restart {
        None => None,
        Some(r) => Some(net.restart_state(&r.state).map_err(|e| restart_error(&e))?),
    };
    let mut t0 = 0.0;
    let mut result = HcciRun {
        model: model.clone(),
        cycles: Vec::new(),
        converged: false,
        converged_at: None,
        status: RunStatus::CycleLimit,
        status_cycle: None,
        first_misfire: None,
        head_impacts: Vec::new(),
        end_impacts: Vec::new(),
        output: RunOutput {
            times: vec![],
            states: vec![],
            modes: vec![],
            events: vec![],
            stop_reason: crate::solver::StopReason::EndTime,
            failure: None,
            stats: Default::default(),
            wall_time: 0.0,
            samples: Vec::new(),
        },
        failure: None,
        wall_time: 0.0,
        simulated_time: 0.0,
        steps: 0,
        rejected_steps: 0,
        rhs_evaluations: 0,
    };
    loop {
        let t_end = (t0 + seg).min(t_max);
        // `simulation.max_steps` bounds the whole run: each segment gets what is left of it
        let used = total.as_ref().map_or(0, |o| o.stats.steps);
        if used >= sim.max_steps {
            // the last segment ended on the limit itself
            result.failure = Some(SimError::StepLimit {
                time: t0,
                max_steps: sim.max_steps,
                setting: Some("simulation.max_steps".into()),
            });
            result.status = RunStatus::Failed;
            break;
        }
        let opts = SolverOptions {
            t0,
            t_end,
            rtol: sim.rtol,
            h0: 1e-9,
            max_steps: sim.max_steps - used,
            max_steps_setting: Some("simulation.max_steps".into()),
            step_control: StepControl::Pi,
            ..Default::default()
        };
        let out = match run_from(&net, &opts, state.take()) {
            Ok(o) => o,
            Err(e) => {
                result.failure = Some(e);
                result.status = RunStatus::Failed;
                break;
            }
        };
        // a segment's step limit is the run's: name the whole run's limit
        let failed = out.failure.clone().map(|e| match e {
            SimError::StepLimit { time, setting, .. } => SimError::StepLimit {
                time,
                max_steps: sim.max_steps,
                setting,
            },
            e => e,
        });
        let (tl, yl) = out.last();
        let (tl, yl) = (tl, yl.to_vec());
        let ml = out.modes.last().cloned().unwrap_or_default();
        total = Some(match total.take() {
            None => out,
            Some(mut acc) => {
                acc.append(out);
                acc
            }
        });
        let acc = total.as_ref().unwrap_or_else(|| unreachable!());
        let (cycles, status) = analyse_from(&model, &net, acc, &result.cycles);
        result.cycles = cycles;
        // every cycle asked for is complete: what the last segment's overrun met beyond them (a
        // failure, a stall) is not this run's, which ends at its limit below
        let all_done = result.cycles.len() >= sim.max_cycles;
        result.first_misfire = result.cycles.iter().find(|c| !c.ignited).map(|c| c.cycle);
        let cycle_of = |t: f64| {
            result
                .cycles
                .iter()
                .position(|c| t <= c.t_end)
                .map_or(result.cycles.len() + 1, |i| i + 1)
        };
        let impacts = |name: &str| {
            let mut v: Vec<usize> = acc
                .events
                .iter()
                .filter(|e| {
                    e.element == name && matches!(e.kind, EventKind::Impact | EventKind::Latch)
                })
                .map(|e| cycle_of(e.time))
                .collect();
            v.dedup();
            v
        };
        result.head_impacts = impacts("head");
        result.end_impacts = impacts("end");
        // (a failed run has its misfires and impacts counted over the whole run too: they were
        // the segment's before)
        if let Some(e) = failed.filter(|_| !all_done) {
            result.failure = Some(e);
            result.status = RunStatus::Failed;
            break;
        }
        // (a run that stopped has its misfires and impacts counted too)
        if let Some((st, c)) = status.filter(|&(_, c)| c <= sim.max_cycles) {
            result.status = st;
            result.status_cycle = Some(c);
            break;
        }
        // convergence over the complete cycles, up to the limit (the last segment may have run
        // a few more: a cycle beyond `max_cycles` neither converges the run nor is reported)
        let n = result.cycles.len().min(sim.max_cycles);
        let mut streak = 0;
        for i in 1..n {
            let (a, b) = (&result.cycles[i - 1], &result.cycles[i]);
            if i == n - 1 && b.frequency_hz.is_none() {
                // the last cycle's frequency waits for the next TDC: the streak is pending
                // there, not broken (else every segment would end on a streak of 0 and the next
                // one run the whole streak's length again)
                break;
            }
            let rel = |x: f64, y: f64| ((x - y) / y.abs().max(1e-300)).abs();
            // Frequency and work are integrals and event times, smooth to the tolerance; the peak
            // pressure is sampled at the integration steps, so it gets a looser bound.
            let same_frequency = match (a.frequency_hz, b.frequency_hz) {
                (Some(fa), Some(fb)) => rel(fa, fb) < sim.convergence_tolerance,
                _ => false,
            };
            // (a finite reservoir filling changes the engine's load from cycle to cycle: the
            // cycle repeats once its delivery pressure changes by less than the tolerance per
            // cycle, as work and frequency must; a large reservoir filling slowly is then at the
            // quasi-steady cycle of its present pressure)
            let ok = same_frequency
                && rel(a.indicated_work, b.indicated_work) < sim.convergence_tolerance
                && rel(a.delivery_pressure, b.delivery_pressure) < sim.convergence_tolerance
                && rel(a.peak_pressure, b.peak_pressure) < sim.convergence_tolerance.max(5e-3);
            let clean =
                !result.head_impacts.contains(&b.cycle) && !result.end_impacts.contains(&b.cycle);
            streak = if ok && clean { streak + 1 } else { 0 };
            if streak >= sim.converged_cycles {
                result.converged = true;
                result.converged_at = Some(b.cycle + 1 - streak);
                break;
            }
        }
        // the last complete cycle has no frequency yet (it waits for the next TDC): one more
        // cycle than the streak lacks, and one period of margin
        let lacking = sim.converged_cycles.saturating_sub(streak).max(1);
        seg = ((lacking + 2) as f64 / sim.nominal_frequency.si).min(first_seg);
        if result.converged || n >= sim.max_cycles {
            if !result.converged {
                result.status = RunStatus::CycleLimit;
            } else {
                result.status = RunStatus::Converged;
            }
            // the limit is a promise: report only the cycles asked for (the last segment may
            // have run a few more; `simulation.max_cycles = 23` reported 24 converged cycles)
            result.cycles.truncate(sim.max_cycles);
            result.head_impacts.retain(|&c| c <= sim.max_cycles);
            result.end_impacts.retain(|&c| c <= sim.max_cycles);
            result.first_misfire = result.cycles.iter().find(|c| !c.ignited).map(|c| c.cycle);
            break;
        }
        if tl >= t_max - 1e-15 {
            result.status = RunStatus::EndTime;
            break;
        }
        t0 = tl;
        state = Some((yl, ml));
    }
    if let Some(o) = total {
        result.simulated_time = o.times.last().copied().unwrap_or(0.0);
        result.steps = o.stats.steps;
        result.rejected_steps = o.stats.rejected_steps;
        result.rhs_evaluations = o.stats.rhs_evaluations;
        result.output = o;
    }
    result.wall_time = start.elapsed().as_secs_f64();
    result.output.wall_time = result.wall_time;
    Ok(result)
}

/// A `[restart]` table that cannot start this engine, as the scenario error it is.
fn restart_error(e: &RestartError) -> ScenarioError {
    match e {
        RestartError::Mismatch { unknown, .. } => ScenarioError::invalid(
            "restart.state",
            unknown.join(", "),
            format!(
                "must name exactly this engine's physical state, as `freepiston simulate` writes \
                 it into restart.toml (a restart fits the engine it came from with the same \
                 chambers, fuel species and reservoir model): {e}"
            ),
        ),
        RestartError::OnStop { body, .. } => ScenarioError::invalid(
            format!("restart.state.body.{body}.velocity"),
            "",
            format!("is not a state this engine can start from: {e}"),
        ),
        RestartError::Pressure { chamber, .. } => ScenarioError::invalid(
            format!("restart.state.chamber.{chamber}.mass.*"),
            "",
            format!("is not a state this engine can start from: {e}"),
        ),
        RestartError::State(err) => {
            // the states behind a chamber the models cannot evaluate: no gas (its masses), no
            // temperature for its energy, no volume (the positions)
            let chamber = |element: &str| {
                element
                    .strip_prefix("chamber \"")
                    .and_then(|c| c.strip_suffix('"'))
                    .map(str::to_string)
            };
            // (the field alone is the path; what else may be behind it goes with the reason)
            let (path, also) = match err {
                SimError::Gas { element, .. } => chamber(element).map(|c| {
                    (
                        format!("restart.state.chamber.{c}.internal_energy"),
                        format!(
                            " (or its `restart.state.chamber.{c}.mass.*`: the energy per unit \
                             mass sets the temperature)"
                        ),
                    )
                }),
                SimError::NonPhysical {
                    element, detail, ..
                } => chamber(element).map(|c| {
                    if detail.contains("volume") {
                        (
                            "restart.state.body.piston.position".to_string(),
                            String::new(),
                        )
                    } else {
                        (format!("restart.state.chamber.{c}.mass.*"), String::new())
                    }
                }),
                _ => None,
            }
            .unwrap_or_else(|| ("restart.state".into(), String::new()));
            ScenarioError::invalid(
                path,
                "",
                format!("is not a state this engine can start from{also}: {err}"),
            )
        }
    }
}

impl HcciRun {
    /// The `[restart]` table of this run: its physical state at the trapping that ends its
    /// last complete cycle (so a run started from it continues where this one left off), or
    /// `None` when no cycle completed. `net` is the run's network (`run.model.network()`).
    pub fn restart(&self, net: &Network) -> Option<Restart> {
        let last = self.cycles.last()?;
        let o = &self.output;
        if o.times.is_empty() {
            return None;
        }
        let i = at(o, last.t_end);
        let status = if self.converged {
            format!(
                "converged at cycle {}",
                self.converged_at.unwrap_or(last.cycle)
            )
        } else {
            self.status.as_str().to_string()
        };
        // a chain of restarts keeps where it began
        const BEGAN: &str = "; the first run of this chain: ";
        let began = self.model.scenario.restart.as_ref().map(|r| {
            let origin = r.source.split(BEGAN).nth(1).unwrap_or(&r.source);
            format!("{BEGAN}{origin}")
        });
        Some(Restart {
            source: format!(
                "\"{}\": the trapping that ends cycle {} at t = {:.6} ms (run {}{}){}",
                self.model.scenario.name,
                last.cycle,
                o.times[i] * 1e3,
                status,
                if began.is_some() {
                    ", itself started from a restart"
                } else {
                    ""
                },
                began.unwrap_or_default()
            ),
            state: net.physical_state(&o.states[i]),
        })
    }
}

/// Index of the recorded state at time `t` (recorded exactly at events).
fn at(out: &RunOutput, t: f64) -> usize {
    match out
        .times
        .binary_search_by(|v| v.partial_cmp(&t).unwrap_or(std::cmp::Ordering::Less))
    {
        Ok(i) => i,
        Err(i) => i.min(out.times.len() - 1),
    }
}

/// The fresh charge a flow connector carried from its side `a` to its side `b` over the
/// recorded states `ia..=ib` \[kg\]: each step's mass through it (the difference of its
/// mass accumulator, which the solver integrates) times the fresh share of the gas it carried,
/// that of the upstream side by the step's direction, averaged over the step's two ends (the
/// trapezoid rule on the flow-weighted share). A chamber's gas carries its purity
/// `m_fresh/m`, a boundary's its set share (the connector's own scavenging blend, which only
/// the exhaust has, is not modelled here). A step ending in an event that acts on the state
/// takes its start's share for the whole step: the record at its end holds the state after
/// the event (the ignition empties the cylinder's fresh charge, which the gap leakage carried
/// until then; the trapezoid there was 0.12 % of a cycle's delivered fresh charge off).
///
/// A post-processing quadrature, so that the integrated state and its step sequence stay as
/// they are; its error is second order in the steps (microseconds while the ports are open,
/// where the crankcase's purity moves by ~1 % a cycle): the crankcase's fresh-charge balance
/// closes with it to ~1e-4 of the transfer's fresh charge (test).
pub fn fresh_carried(net: &Network, out: &RunOutput, f: usize, ia: usize, ib: usize) -> f64 {
    let l = net.layout();
    let ns = l.species;
    let share = |node: &Node, y: &[f64]| match *node {
        Node::Chamber(c) => {
            let o = l.chamber[c];
            let m: f64 = y[o..o + ns].iter().sum();
            if m > 0.0 {
                (y[o + ns + 1] / m).clamp(0.0, 1.0)
            } else {
                0.0
            }
        }
        Node::Boundary(b) => net.boundaries[b].fresh,
    };
    let (a, b) = (&net.flows[f].a, &net.flows[f].b);
    let acc = l.flow[f];
    let is_event = crate::refine::acting_events(out);
    (ia..ib)
        .map(|i| {
            let (y0, y1) = (&out.states[i], &out.states[i + 1]);
            let dm = y1[acc] - y0[acc];
            let up = if dm >= 0.0 { a } else { b };
            let s0 = share(up, y0);
            let s1 = if is_event(out.times[i + 1]) {
                s0
            } else {
                share(up, y1)
            };
            dm * 0.5 * (s0 + s1)
        })
        .sum()
}

/// Split a run into cycles and compute their metrics; also detect abnormal ends.
pub fn analyse(
    m: &HcciModel,
    net: &Network,
    out: &RunOutput,
) -> (Vec<CycleMetrics>, Option<(RunStatus, usize)>) {
    analyse_from(m, net, out, &[])
}

/// [`analyse`] of a record that continues one already analysed into `known`: a known cycle is
/// taken as it is when the record still bounds it at the same times, except the last known
/// one, whose frequency (and so its powers) waited for the next cycle's TDC. The result is
/// that of [`analyse`]; a run analysed after each of its segments pays for each cycle once.
pub fn analyse_from(
    m: &HcciModel,
    net: &Network,
    out: &RunOutput,
    known: &[CycleMetrics],
) -> (Vec<CycleMetrics>, Option<(RunStatus, usize)>) {
    let l = net.layout();
    let ns = l.species;
    let s = &m.scenario;
    let p_atm = s.ambient.pressure.si;
    let t_amb = s.ambient.temperature.si;
    let ob = l.body[ix::PISTON];
    // cycle boundaries: trapping events (and the start, if the charge starts trapped)
    let mut bounds: Vec<f64> = Vec::new();
    if out
        .modes
        .first()
        .is_some_and(|md| md.armed.first() == Some(&true))
    {
        bounds.push(out.times[0]);
    }
    for e in &out.events {
        if e.element == "hcci" && e.kind == EventKind::Trapped {
            bounds.push(e.time);
        }
    }
    // TDC of each cycle: the state nearest the head between successive trappings
    let mut tdcs: Vec<(f64, f64)> = Vec::new();
    for w in bounds.windows(2) {
        let (ia, ib) = (at(out, w[0]), at(out, w[1]));
        let mut best = (out.times[ia], f64::MAX);
        for i in ia..=ib {
            if out.states[i][ob] < best.1 {
                best = (out.times[i], out.states[i][ob]);
            }
        }
        tdcs.push(best);
    }
    let mut status = None;
    // the reference density of the scavenging ratios: the delivered gas is the carburettor's
    // fresh charge, so Heywood's "displaced volume × ambient mixture density" (§7.2, "air (or
    // mixture)"), not the air's (the n-dodecane vapour of φ 0.75 makes the charge 4 % denser
    // than air, and the ratios read 4 % high against air's density)
    let rho_amb = charge_density(m, p_atm, t_amb);
    let r_air = m.air_medium.gas_constant(&m.air);
    let gamma_air = m.air_medium.gamma(&m.air, t_amb);
    let finite_reservoir = s.reservoir.model == ReservoirModel::Finite;
    let mut cycles: Vec<CycleMetrics> = Vec::new();
    let mut misfires = 0;
    // three misfires in a row end the run
    let mut tally = |c: &CycleMetrics, status: &mut Option<(RunStatus, usize)>| {
        if !c.ignited {
            misfires += 1;
            if misfires >= 3 && status.is_none() {
                *status = Some((RunStatus::Misfire, c.cycle));
            }
        } else {
            misfires = 0;
        }
    };
    let reusable = known.len().saturating_sub(1);
    for w in bounds.windows(2) {
        let (ta, tb) = (w[0], w[1]);
        let (ia, ib) = (at(out, ta), at(out, tb));
        if ib <= ia {
            continue;
        }
        if let Some(k) = known[..reusable]
            .get(cycles.len())
            .filter(|k| k.t_start == ta && k.t_end == tb)
        {
            tally(k, &mut status);
            cycles.push(k.clone());
            continue;
        }
        let (ya, yb) = (&out.states[ia], &out.states[ib]);
        let mut c = CycleMetrics {
            cycle: cycles.len() + 1,
            t_start: ta,
            t_end: tb,
            ..Default::default()
        };
        let mut x_min = f64::MAX;
        let mut x_max = f64::MIN;
        for y in &out.states[ia..=ib] {
            x_min = x_min.min(y[ob]);
            x_max = x_max.max(y[ob]);
        }
        // the cylinder's gas alone at every recorded state (no flows or forces needed), and
        // between the records on either side of each peak: the steps there are 8–9 µs long
        // and the sampled peak pressure scattered by 0.2 % from cycle to cycle (0.12 % below
        // the interpolated one on the preset)
        let mut gas = ChamberEval::default();
        let (mut i_p, mut i_t) = (ia, ia);
        for i in ia..=ib {
            if net
                .chamber_state(ix::CYLINDER, out.times[i], &out.states[i], &mut gas)
                .is_ok()
            {
                if gas.pressure > c.peak_pressure {
                    (c.peak_pressure, i_p) = (gas.pressure, i);
                }
                if gas.temperature > c.peak_temperature {
                    (c.peak_temperature, i_t) = (gas.temperature, i);
                }
            }
        }
        for (i, pressure) in [(i_p, true), (i_t, false)] {
            let around = out.records(i.max(ia + 1) - 1, (i + 1).min(ib));
            // (each point checked by the cylinder's gas alone, below)
            let fine =
                crate::refine::refined_where(net, &around, PEAK_POINTS_PER_STEP, |_, _, _| true);
            for (t, y) in fine.times.iter().zip(&fine.states) {
                if net.chamber_state(ix::CYLINDER, *t, y, &mut gas).is_ok() {
                    if pressure {
                        c.peak_pressure = c.peak_pressure.max(gas.pressure);
                    } else {
                        c.peak_temperature = c.peak_temperature.max(gas.temperature);
                    }
                }
            }
        }
        c.x_tdc = x_min;
        c.x_bdc = x_max;
        // the piston's turns back from the head: its velocity going from towards the head
        // (negative) to away from it, between recorded states (steps are microseconds apart,
        // far shorter than the ~1.5 ms an oscillation spends on either side of a turn)
        let x_edge = s.cylinder.exhaust_port.open_position.si;
        let turns: Vec<f64> = (ia..ib)
            .filter(|&i| {
                out.states[i][ob + 1] < 0.0
                    && out.states[i + 1][ob + 1] >= 0.0
                    && out.states[i + 1][ob] < x_edge
            })
            .map(|i| out.times[i + 1])
            .collect();
        c.oscillations = turns.len();
        c.stroke = x_max - x_min;
        c.compression_ratio_geometric =
            m.cylinder_volume(s.cylinder.exhaust_port.open_position.si) / m.cylinder_volume(x_min);
        // TDC of this cycle and the next
        let tdc = tdcs.iter().position(|&(t, _)| t >= ta && t <= tb);
        if let Some(k) = tdc {
            if let Some(&(t_next, _)) = tdcs.get(k + 1) {
                c.frequency_hz = Some(1.0 / (t_next - tdcs[k].0));
            }
        }
        let ign = out.events.iter().find(|e| {
            e.element == "hcci" && e.kind == EventKind::Ignition && e.time > ta && e.time < tb
        });
        c.ignited = ign.is_some();
        // the TDC of the fired compression: the cycle's innermost one, or (a skip-fire cycle)
        // the turn nearest the ignition when that is another
        let t_tdc = match (tdc.map(|k| tdcs[k].0), ign) {
            (Some(t_in), Some(e)) if turns.len() > 1 => turns
                .iter()
                .copied()
                .min_by(|a, b| (a - e.time).abs().total_cmp(&(b - e.time).abs()))
                .filter(|t| (t - e.time).abs() < (t_in - e.time).abs())
                .or(Some(t_in)),
            (t, _) => t,
        };
        if let (Some(e), Some(tt)) = (ign, t_tdc) {
            c.ignition_minus_tdc = Some(e.time - tt);
        }
        // actual compression ratio from the pressure rise of the trapped charge
        let t_c = match (ign.map(|e| e.time), t_tdc) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) => a,
            (None, Some(b)) => b,
            _ => tb,
        };
        let ic = at(out, t_c);
        // (from fixed Newton guesses: a cycle's figures must not depend on what the network
        // evaluated before it)
        net.reset_guesses();
        if net.eval(out.times[ia], ya, &out.modes[ia], None).is_ok() {
            let (p_trap, t_trap, y_trap) = {
                let e = net.last_eval();
                let ce = &e.chambers[ix::CYLINDER];
                (ce.pressure, ce.temperature, ce.y.clone())
            };
            net.reset_guesses();
            if net
                .eval(out.times[ic], &out.states[ic], &out.modes[ic], None)
                .is_ok()
            {
                // the effective ratio from the pressure rise up to the end of the unfired
                // compression (ignition or TDC), carried on to TDC geometrically: equal to the
                // geometric ratio without leakage or heat loss, lower with them
                let pc = net.last_eval().chambers[ix::CYLINDER].pressure;
                let v_trap = m.cylinder_volume(s.cylinder.exhaust_port.open_position.si);
                let v_c = m.cylinder_volume(out.states[ic][ob]);
                let effective = crate::fpc::isentropic_volume_ratio(
                    m.cylinder_medium.as_ref(),
                    &y_trap,
                    t_trap,
                    p_trap,
                    pc,
                );
                c.compression_ratio_actual =
                    effective / (v_trap / v_c) * c.compression_ratio_geometric;
            }
        }
        let d = |o: usize| yb[o] - ya[o];
        c.indicated_work = d(l.chamber_work[ix::CYLINDER]);
        let y_fuel = m.charge[m.fuel];
        let reed_mass = d(l.flow[ix::REED_FLOW]);
        c.fuel_inducted = reed_mass * y_fuel;
        c.fuel_burned = d(l.burn[0]);
        let fuel_energy = c.fuel_inducted * m.lhv;
        c.delivered_air = d(l.flow[ix::DELIVERY]);
        let p_del = if finite_reservoir {
            let mut res = ChamberEval::default();
            // (a state the run accepted evaluates; the set pressure is only a fallback)
            let mut p = |i: usize| {
                net.chamber_state(ix::RESERVOIR, out.times[i], &out.states[i], &mut res)
                    .map(|()| res.pressure)
                    .unwrap_or(s.reservoir.pressure.si)
            };
            0.5 * (p(ia) + p(ib))
        } else {
            s.reservoir.pressure.si
        };
        c.delivery_pressure = p_del;
        if finite_reservoir {
            // models.md §9, as [R] and the compressor's shot do: the change of the whole
            // reservoir's stored energy, its gas cooled to ambient at the cycle's start and end
            // (the air already in it is recompressed by the air delivered, and that counts)
            let o = l.chamber[ix::RESERVOIR];
            let v = net.chambers[ix::RESERVOIR].volume.v0;
            let mass = |y: &[f64]| y[o..o + ns].iter().sum::<f64>();
            let (m0, m1) = (mass(ya), mass(yb));
            let cooled = |m: f64| m * r_air * t_amb / v;
            c.energy_stored_eq5 =
                rb::reservoir_energy_change(v, cooled(m0), cooled(m1), p_atm, gamma_air);
            c.energy_stored_tian = rb::tian_stored_energy(cooled(m1), m1, r_air, t_amb, p_atm)
                - rb::tian_stored_energy(cooled(m0), m0, r_air, t_amb, p_atm);
        } else {
            c.energy_stored_tian =
                rb::tian_stored_energy(p_del, c.delivered_air, r_air, t_amb, p_atm);
            let vf = c.delivered_air * r_air * t_amb / p_del;
            c.energy_stored_eq5 = rb::stored_energy(p_del, vf, p_atm, gamma_air);
        }
        if let Some(f) = c.frequency_hz {
            c.indicated_power = Some(c.indicated_work * f);
            c.air_power_tian = Some(c.energy_stored_tian * f);
            c.air_power_eq5 = Some(c.energy_stored_eq5 * f);
        }
        // A cycle that drew in less fuel than 0.1 % of its swept volume of fresh charge at
        // ambient density carries has no efficiency or retention to speak of: their
        // denominator is then the round-off of a stopped engine's flows (a stalled run's
        // 7e-19 kg gave an "efficiency" of −6e8).
        let drew_fuel = fuel_energy > 0.0
            && c.fuel_inducted > MIN_FUEL_DRAWN * rho_amb * m.a_e * c.stroke * y_fuel;
        if drew_fuel {
            c.indicated_efficiency = Some(c.indicated_work / fuel_energy);
            c.overall_efficiency_tian = Some(c.energy_stored_tian / fuel_energy);
            c.overall_efficiency_eq5 = Some(c.energy_stored_eq5 / fuel_energy);
            c.fuel_retention = Some(c.fuel_burned / c.fuel_inducted);
        }
        let swept = m.a_e * c.stroke;
        // the net fresh charge delivered through the transfer port this cycle: its mass
        // weighted by the fresh share it carried (the crankcase holds fresh charge plus leaked
        // gas, and the burned gas blown back into it as the port opens carries almost none
        // back out; the crankcase's purity at the cycle's start, 0.943 on the preset, made the
        // trapping efficiency 4 % high, 0.727 against 0.699)
        let transfer = d(l.flow[ix::TRANSFER]);
        let delivered_fresh = fresh_carried(net, out, ix::TRANSFER, ia, ib);
        let ocy = l.chamber[ix::CYLINDER];
        let fresh_trapped = yb[ocy + ns + 1];
        c.trapping_efficiency =
            (delivered_fresh > 0.0).then(|| (fresh_trapped / delivered_fresh).min(1.0));
        if swept > 0.0 {
            c.delivery_ratio = transfer / (rho_amb * swept);
            c.intake_ratio = d(l.flow[ix::REED_FLOW]) / (rho_amb * swept);
            // the fresh charge delivered this cycle and trapped (Heywood §7.2: charging
            // efficiency = delivery ratio × trapping efficiency for a pure charge); the trapped
            // fresh mass alone would count the unburned charge a misfire carries over
            c.charging_efficiency =
                c.trapping_efficiency.unwrap_or(0.0) * delivered_fresh / (rho_amb * swept);
        }
        // energy audit over the cycle
        let e0 = net.stored_energy(ya);
        let e1 = net.stored_energy(yb);
        let b0 = net.boundary_energy(ya);
        let b1 = net.boundary_energy(yb);
        let d_stored = e1.total() - e0.total();
        let d_in = b1.net_input() - b0.net_input();
        let a = &mut c.audit;
        a.fuel_energy = fuel_energy;
        a.heat_released = c.fuel_burned * m.lhv;
        a.indicated_work = c.indicated_work;
        a.heat_loss = -(b1.heat_in - b0.heat_in) + (m.lhv - m.lhv_species) * c.fuel_burned;
        for (f, fc) in net.flows.iter().enumerate() {
            let de = d(l.flow[f] + 1);
            match fc.name.as_str() {
                "leakage" => a.leakage_enthalpy = de,
                "exhaust" => a.exhaust_enthalpy = de,
                "reed" => a.intake_enthalpy = de,
                "delivery" => a.delivered_enthalpy = de,
                _ => {}
            }
        }
        a.compressor_work = -d(l.chamber_work[ix::COMPRESSOR]);
        a.spring_energy_change = e1.potential - e0.potential;
        // the work of the non-conservative forces over the cycle, each from its accumulator
        // (the balance's residual takes all of them: a force left out here would show as a
        // balance that does not close from its terms)
        let work_of = |name: &str| -> f64 {
            net.forces
                .iter()
                .position(|fc| fc.name == name)
                .map_or(0.0, |k| yb[l.force[k]] - ya[l.force[k]])
        };
        a.friction_loss = -work_of("friction");
        a.reed_damping_loss = -work_of("reed_damping");
        a.reed_gas_work = work_of("reed_pressure");
        // the three are every non-conservative force the engine has
        debug_assert!(
            (a.friction_loss + a.reed_damping_loss
                - a.reed_gas_work
                - (b1.dissipated - b0.dissipated))
                .abs()
                <= 1e-9 * (a.friction_loss.abs() + a.reed_gas_work.abs()).max(1e-300),
            "a non-conservative force is missing from the audit's split"
        );
        a.impact_loss = b1.impact - b0.impact;
        a.residual = d_stored - d_in;
        let adjustment = (m.lhv - m.lhv_species) * c.fuel_burned;
        a.balance = EnergyBalance {
            internal_energy_change: e1.internal - e0.internal,
            kinetic_energy_change: e1.kinetic - e0.kinetic,
            potential_energy_change: e1.potential - e0.potential,
            enthalpy_in: b1.flow_in - b0.flow_in,
            face_work: b1.face_work - b0.face_work,
            wall_heat_in: (b1.heat_in - b0.heat_in) - adjustment,
            heating_value_adjustment: adjustment,
            friction_loss: a.friction_loss,
            reed_damping_loss: a.reed_damping_loss,
            reed_gas_work: a.reed_gas_work,
            impact_loss: b1.impact - b0.impact,
        };
        let scale = (e1.internal - e0.internal).abs()
            + (e1.kinetic - e0.kinetic).abs()
            + (e1.potential - e0.potential).abs()
            + (b1.flow_in - b0.flow_in).abs()
            + (b1.face_work - b0.face_work).abs()
            + (b1.heat_in - b0.heat_in).abs()
            + a.indicated_work.abs()
            + a.compressor_work.abs()
            + a.heat_released;
        a.relative_residual = a.residual.abs() / scale.max(1e-300);
        tally(&c, &mut status);
        cycles.push(c);
    }
    let cycle_at = |t: f64| {
        cycles
            .iter()
            .position(|c| t <= c.t_end)
            .map_or(cycles.len() + 1, |i| i + 1)
    };
    for e in &out.events {
        if status.is_some() {
            break;
        }
        // a bounce off the head is reported (head_impacts) but ends the run only if the piston
        // stays there
        if e.element == "head" && e.kind == EventKind::Latch {
            status = Some((RunStatus::HitHead, cycle_at(e.time)));
        }
        if e.element == "end" && e.kind == EventKind::Latch {
            status = Some((RunStatus::FailedToReturn, cycle_at(e.time)));
        }
    }
    // stalled: at the end of the record the piston has not turned, or has not completed a
    // cycle (closed the exhaust port on a new charge), for 20 nominal periods. The second test
    // catches a piston that still moves but no longer reaches the ports: bouncing on an
    // unignited charge's gas spring, or creeping towards the head as its charge leaks away
    // (whose velocity crosses zero at the integrator's noise level, a turning point each time).
    if status.is_none() {
        let t_first = out.times.first().copied().unwrap_or(0.0);
        let t_last = out.times.last().copied().unwrap_or(0.0);
        let last_turn = out
            .events
            .iter()
            .filter(|e| e.element == "turn")
            .map(|e| e.time)
            .fold(t_first, f64::max);
        let last_cycle = bounds.last().copied().unwrap_or(t_first).max(t_first);
        let patience = 20.0 / s.simulation.nominal_frequency.si;
        if t_last - last_turn > patience || t_last - last_cycle > patience {
            status = Some((RunStatus::Stalled, cycles.len() + 1));
        }
    }
    (cycles, status)
}

/// The summary of a run (the top level of `summary.json`): the metrics of the reported cycle
/// (the last converged one, or the last complete one) plus the run's status and balances.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct HcciSummary {
    /// Scenario name.
    pub scenario: String,
    /// How the run ended.
    pub status: String,
    /// Whether the limit cycle converged.
    pub converged: bool,
    /// First cycle of the converged streak.
    pub converged_at: Option<usize>,
    /// Cycle where the run ended abnormally.
    pub status_cycle: Option<usize>,
    /// First misfiring cycle.
    pub first_misfire: Option<usize>,
    /// Cycles in which the piston struck the cylinder head (a design fault to fix).
    pub head_impacts: Vec<usize>,
    /// Cycles in which the piston struck the end of its travel.
    pub end_impacts: Vec<usize>,
    /// How many cycles struck the head (`head_impacts.len()`): a number a sweep's table holds,
    /// where the list cannot go (a skip-firing design that strikes the head every other cycle
    /// otherwise reads as `ok` there). `serde(default)` reads summaries written before it.
    #[serde(default)]
    pub head_impact_count: usize,
    /// How many cycles struck the end of the travel (`end_impacts.len()`).
    #[serde(default)]
    pub end_impact_count: usize,
    /// Complete cycles simulated.
    pub cycles: usize,
    /// The cycle the metrics below describe; `None` (and so every metric of the reported cycle
    /// below) when no cycle completed.
    pub reported_cycle: Option<usize>,
    /// Frequency \[Hz\]; `None` also for a cycle without a following TDC.
    pub frequency_hz: Option<f64>,
    /// The reported cycle's piston oscillations ([`CycleMetrics::oscillations`]): above 1, a
    /// skip-fire cycle, whose frequency is that of the whole cycle.
    #[serde(default)]
    pub oscillations_per_cycle: Option<usize>,
    /// Stroke \[m\].
    pub stroke: Option<f64>,
    /// TDC position \[m\] (distance of the piston from the head at its turn-round).
    pub x_tdc: Option<f64>,
    /// BDC position \[m\]: past the transfer port's edge for scavenging.
    pub x_bdc: Option<f64>,
    /// Actual compression ratio [-].
    pub compression_ratio_actual: Option<f64>,
    /// Geometric (trapped) compression ratio [-].
    pub compression_ratio_geometric: Option<f64>,
    /// Peak cylinder pressure \[Pa\].
    pub peak_pressure: Option<f64>,
    /// Indicated work per cycle \[J\].
    pub indicated_work: Option<f64>,
    /// Indicated power \[W\]; `None` also without a frequency.
    pub indicated_power: Option<f64>,
    /// Indicated efficiency [-] (paper: 0.244); `None` also for a cycle that inducted no fuel.
    pub indicated_efficiency: Option<f64>,
    /// Air power by both stored-energy definitions \[W\]; `None` also without a frequency.
    pub air_power: EnergyPair,
    /// Overall efficiency by both definitions [-] (paper: 0.059, Tian's); `None` also for a
    /// cycle that inducted no fuel.
    pub overall_efficiency: EnergyPair,
    /// Delivery ratio, the transfer port's mass [-] ([`CycleMetrics::delivery_ratio`]).
    pub delivery_ratio: Option<f64>,
    /// Intake ratio, the reed's net intake: Heywood's delivery ratio [-]
    /// ([`CycleMetrics::intake_ratio`]). `serde(default)` reads summaries written before it.
    #[serde(default)]
    pub intake_ratio: Option<f64>,
    /// Trapping efficiency [-] (`None` also when the cycle delivered no fresh charge).
    pub trapping_efficiency: Option<f64>,
    /// Charging efficiency [-].
    pub charging_efficiency: Option<f64>,
    /// Fuel retention [-]; `None` also for a cycle that inducted no fuel.
    pub fuel_retention: Option<f64>,
    /// Fuel inducted per cycle \[kg\].
    pub fuel_per_cycle: Option<f64>,
    /// Air delivered per cycle \[kg\].
    pub air_per_cycle: Option<f64>,
    /// Reservoir pressure the reported cycle delivers to \[Pa\] (see
    /// [`CycleMetrics::delivery_pressure`]).
    pub delivery_pressure: Option<f64>,
    /// Energy audit of the reported cycle (in `summary.json` an audit of `null` entries when
    /// no cycle completed, so that its keys stay).
    pub energy_audit: Option<CycleAudit>,
    /// Largest relative energy residual of any cycle; `None` when no cycle completed.
    pub cycle_energy_residual: Option<f64>,
    /// Relative energy balance residual of the whole run.
    pub energy_balance_residual: f64,
    /// Relative mass balance residual of the whole run.
    pub mass_balance_residual: f64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall time \[s\].
    pub wall_time: f64,
    /// Engine cycles simulated per wall-clock second.
    pub cycles_per_second: f64,
    /// Integration steps.
    pub steps: usize,
    /// Steps rejected by the integrator's error test.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// The solver failure, if any.
    pub failure: Option<String>,
}

impl HcciSummary {
    /// The summary as `summary.json` has it: what no cycle measured is `null` (`None` here),
    /// never a zero that reads as a measurement; an unmeasured audit keeps its keys, each
    /// `null`. Simulate's `summary.json` and the metrics of sweeps, optimisations and designs
    /// ([`crate::evaluate`]) all come from here. It differs from serde's `Serialize` only in
    /// that audit (serde writes `null`); [`HcciSummary::from_json`] reads either back.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if self.energy_audit.is_none() {
            if let (Some(slot), Ok(mut keys)) = (
                v.get_mut("energy_audit"),
                serde_json::to_value(CycleAudit::default()),
            ) {
                null_leaves(&mut keys);
                *slot = keys;
            }
        }
        v
    }
}

/// Set every leaf of a JSON value to `null` (an object keeps its keys).
fn null_leaves(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => m.values_mut().for_each(null_leaves),
        leaf => *leaf = serde_json::Value::Null,
    }
}

/// A quantity by Tian's and by Riofrio & Barth's stored-energy definitions (`None` where the
/// run did not measure it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct EnergyPair {
    /// `(p − p_a)/p · m R T_a` (Tian et al.).
    pub tian: Option<f64>,
    /// Eq. 5 (Riofrio & Barth).
    pub riofrio_eq5: Option<f64>,
}

/// Summarise a run.
pub fn summarize(run: &HcciRun, net: &Network) -> HcciSummary {
    let mut s = HcciSummary {
        scenario: run.model.scenario.name.clone(),
        status: run.status.as_str().to_string(),
        converged: run.converged,
        converged_at: run.converged_at,
        status_cycle: run.status_cycle,
        first_misfire: run.first_misfire,
        head_impacts: run.head_impacts.clone(),
        end_impacts: run.end_impacts.clone(),
        head_impact_count: run.head_impacts.len(),
        end_impact_count: run.end_impacts.len(),
        cycles: run.cycles.len(),
        simulated_time: run.simulated_time,
        wall_time: run.wall_time,
        steps: run.steps,
        rejected_steps: run.rejected_steps,
        rhs_evaluations: run.rhs_evaluations,
        failure: run.failure.as_ref().map(|e| e.to_string()),
        ..Default::default()
    };
    if run.wall_time > 0.0 {
        s.cycles_per_second = run.cycles.len() as f64 / run.wall_time;
    }
    // the reported cycle: the last one with a known frequency
    if let Some(c) = run
        .cycles
        .iter()
        .rev()
        .find(|c| c.frequency_hz.is_some())
        .or(run.cycles.last())
    {
        s.reported_cycle = Some(c.cycle);
        s.frequency_hz = c.frequency_hz;
        s.stroke = Some(c.stroke);
        s.oscillations_per_cycle = Some(c.oscillations);
        s.x_tdc = Some(c.x_tdc);
        s.x_bdc = Some(c.x_bdc);
        s.compression_ratio_actual = Some(c.compression_ratio_actual);
        s.compression_ratio_geometric = Some(c.compression_ratio_geometric);
        s.peak_pressure = Some(c.peak_pressure);
        s.indicated_work = Some(c.indicated_work);
        s.indicated_power = c.indicated_power;
        s.indicated_efficiency = c.indicated_efficiency;
        s.air_power = EnergyPair {
            tian: c.air_power_tian,
            riofrio_eq5: c.air_power_eq5,
        };
        s.overall_efficiency = EnergyPair {
            tian: c.overall_efficiency_tian,
            riofrio_eq5: c.overall_efficiency_eq5,
        };
        s.delivery_ratio = Some(c.delivery_ratio);
        s.intake_ratio = Some(c.intake_ratio);
        s.trapping_efficiency = c.trapping_efficiency;
        s.charging_efficiency = Some(c.charging_efficiency);
        s.fuel_retention = c.fuel_retention;
        s.fuel_per_cycle = Some(c.fuel_inducted);
        s.air_per_cycle = Some(c.delivered_air);
        s.delivery_pressure = Some(c.delivery_pressure);
        s.energy_audit = Some(c.audit.clone());
    }
    s.cycle_energy_residual = run
        .cycles
        .iter()
        .map(|c| c.audit.relative_residual)
        .reduce(f64::max);
    let out = &run.output;
    if let Some(y0) = out.states.first() {
        let (mut res_max, mut scale_max, mut mres) = (0.0_f64, 0.0_f64, 0.0_f64);
        let (m0, _) = net.mass_account(y0);
        let e0 = net.stored_energy(y0);
        let l = net.layout();
        for y in out
            .states
            .iter()
            .step_by((out.states.len() / 2000).clamp(1, 50))
        {
            let e1 = net.stored_energy(y);
            let be = net.boundary_energy(y);
            let res = e1.total() - e0.total() - be.net_input();
            let scale = (e1.internal - e0.internal).abs()
                + (e1.kinetic - e0.kinetic).abs()
                + (e1.potential - e0.potential).abs()
                + be.magnitude();
            res_max = res_max.max(res.abs());
            scale_max = scale_max.max(scale);
            let (m1, inflow) = net.mass_account(y);
            let flows: f64 = l.flow.iter().map(|&o| y[o].abs()).sum();
            mres = mres.max((m1 - m0 - inflow).abs() / (m0 + flows));
        }
        s.energy_balance_residual = res_max / scale_max.max(1e-300);
        s.mass_balance_residual = mres;
    }
    s
}
