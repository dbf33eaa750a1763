//! The HCCI engine of [`crate::hcci`] with its piston moved by a crank: the same network
//! (cylinder, crankcase and reed valve, ports and scavenging, leakage, Annand, ignition integral
//! and Wiebe burn, compressor, reservoir), but the piston follows the prescribed sinusoid
//! `x(t) = (x_TDC + x_BDC)/2 + (x_BDC − x_TDC)/2 · cos 2πft` (starting at BDC) instead of its
//! equation of motion. This is the crank-engine form in which Tian et al. (2009) studied the
//! reed valve against speed (their Fig. 11) and the engine's power density and efficiency
//! against speed (Fig. 12) before they designed the free piston: the speed is an input, not
//! emergent. The drive supplies whatever force the motion needs, and its work is booked in the
//! energy audit as an input across the boundary, so every cycle still closes its energy
//! balance.
//!
//! The piston's end stops are removed (a prescribed motion never reaches them); the spring and
//! friction stay and only change the drive's work. The run ends after a fixed number of cycles
//! or once two successive cycles agree to the tolerance in indicated work and delivered mass.

use serde::Serialize;

use crate::error::{positive, ParameterError, SimError};
use crate::hcci::{analyse, ix, CycleMetrics, HcciModel};
use crate::network::{Body, Ignition, Motion, Network};
use crate::scenario::hcci::HeatTransferSpec;
use crate::scenario::quantity::{Auto, Q};
use crate::scenario::{HcciScenario, ScenarioError};
use crate::solver::{run, SolverOptions, StepControl};

/// Why a crank-driven run could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CrankError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The drive is invalid (speed, dead centres, cycles).
    #[error(transparent)]
    Drive(#[from] ParameterError),
    /// The network could not be built or the integration failed.
    #[error("crank-driven run at {speed:.2} Hz: {source}")]
    Run {
        /// Speed \[Hz\].
        speed: f64,
        /// What failed.
        source: SimError,
    },
}

/// How the crank drives the piston.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrankDrive {
    /// Speed \[Hz\] (two-stroke: one cycle per revolution).
    pub speed: f64,
    /// Top dead centre, from the head \[m\].
    pub x_tdc: f64,
    /// Bottom dead centre \[m\].
    pub x_bdc: f64,
    /// Largest number of cycles to run (at least 3).
    pub max_cycles: usize,
    /// Relative change of indicated work and of the mass through the transfer port between the
    /// last two cycles below which the cycle counts as repeating [-].
    pub tolerance: f64,
    /// Combustion on (`false`: the ignition integral never reaches its threshold, a motored
    /// engine).
    pub fired: bool,
}

impl CrankDrive {
    /// The tian2009 preset's stroke (TDC 0.090 mm, BDC 8.036 mm, as its free limit cycle has
    /// them; `analyze reed-valve` and `speed-map` default to the same, which a CLI test checks
    /// against the preset's run) at `speed` \[Hz\], fired, up to 30 cycles to 1e-3.
    pub fn tian2009(speed: f64) -> Self {
        Self {
            speed,
            x_tdc: 0.0898e-3,
            x_bdc: 8.036e-3,
            max_cycles: 30,
            tolerance: 1e-3,
            fired: true,
        }
    }

    /// Check the drive against the engine's travel `travel` \[m\].
    pub fn validate(&self, travel: f64) -> Result<(), ParameterError> {
        let el = "crank drive";
        positive(el, "speed", self.speed)?;
        positive(el, "x_tdc", self.x_tdc)?;
        positive(el, "tolerance", self.tolerance)?;
        if !(self.x_bdc.is_finite() && self.x_bdc > self.x_tdc && self.x_bdc <= travel) {
            return Err(ParameterError::new(
                el,
                "x_bdc",
                self.x_bdc,
                format!(
                    "it must lie above x_tdc = {} m and within the travel, {} m",
                    self.x_tdc, travel
                ),
            ));
        }
        if self.max_cycles < 3 {
            return Err(ParameterError::new(
                el,
                "max_cycles",
                self.max_cycles as f64,
                "at least 3 cycles are needed",
            ));
        }
        Ok(())
    }

    /// Stroke `x_BDC − x_TDC` \[m\].
    pub fn stroke(&self) -> f64 {
        self.x_bdc - self.x_tdc
    }
}

/// The scenario adapted to a crank at `d.speed`: Annand's mean piston speed is `2 S f` of the
/// crank's stroke, and the nominal frequency (which sets the solver's time scales) is `f`.
pub fn crank_scenario(s: &HcciScenario, d: &CrankDrive) -> HcciScenario {
    let mut s = s.clone();
    // the crank sets the motion: a free engine's `[restart]` state does not apply
    s.restart = None;
    s.simulation.nominal_frequency = Q::new(d.speed);
    if let Some(h) = s.cylinder.heat_transfer.as_mut() {
        set_piston_speed(h, 2.0 * d.stroke() * d.speed);
    }
    s
}

fn set_piston_speed(h: &mut HeatTransferSpec, u: f64) {
    h.mean_piston_speed = Some(Auto::Given(Q::new(u)));
}

/// The model's network with the piston driven by the crank (see the module docs).
pub fn crank_network(model: &HcciModel, d: &CrankDrive) -> Result<Network, SimError> {
    d.validate(model.travel)?;
    let mut net = model.network()?;
    let motion = Motion::Sinusoid {
        centre: 0.5 * (d.x_tdc + d.x_bdc),
        amplitude: 0.5 * d.stroke(),
        frequency: d.speed,
        phase: std::f64::consts::PI,
    };
    let mass = net.bodies[ix::PISTON].mass;
    net.bodies[ix::PISTON] = Body::driven("piston", mass, motion)?;
    net.stops.retain(|s| s.body != ix::PISTON);
    if !d.fired {
        for c in &mut net.combustions {
            if let Ignition::Integral(ig) = &mut c.ignition {
                ig.threshold = f64::INFINITY;
            }
        }
    }
    net.finalize()?;
    Ok(net)
}

/// A crank-driven run.
#[derive(Clone, Debug, Serialize)]
pub struct CrankRun {
    /// The drive.
    pub drive: CrankDrive,
    /// Metrics of every complete cycle (trapping to trapping), as for the free engine.
    pub cycles: Vec<CycleMetrics>,
    /// Whether the last two cycles agree to the tolerance.
    pub converged: bool,
    /// Displacement `A_e (x_BDC − x_TDC)` \[m³\].
    pub displacement: f64,
    /// Mass through the reed in the last cycle \[kg\].
    pub reed_mass: f64,
    /// Largest reed lift in the last cycle \[m\].
    pub peak_reed_lift: f64,
    /// The fresh charge's density at ambient conditions, the ratios' reference [kg/m³]
    /// ([`crate::hcci::charge_density`]).
    pub ambient_density: f64,
}

impl CrankRun {
    /// A run that failed: no cycles, not converged.
    pub fn failed(s: &HcciScenario, d: &CrankDrive) -> Self {
        let model = HcciModel::new(&crank_scenario(s, d)).ok();
        CrankRun {
            drive: d.clone(),
            cycles: Vec::new(),
            converged: false,
            displacement: model.as_ref().map_or(f64::NAN, |m| m.a_e * d.stroke()),
            reed_mass: f64::NAN,
            peak_reed_lift: f64::NAN,
            ambient_density: f64::NAN,
        }
    }

    /// The last complete cycle.
    pub fn last(&self) -> Option<&CycleMetrics> {
        self.cycles.last()
    }
    /// Reed mass of the last cycle over `ρ_amb × displacement` [-].
    pub fn intake_ratio(&self) -> f64 {
        self.reed_mass / (self.ambient_density * self.displacement)
    }
}

/// Run the scenario's engine driven by the crank `d` until its cycle repeats (or
/// `d.max_cycles`).
pub fn simulate_crank(s: &HcciScenario, d: &CrankDrive) -> Result<CrankRun, CrankError> {
    let model = HcciModel::new(&crank_scenario(s, d))?;
    d.validate(model.travel)?;
    let sim_err = |e: SimError| CrankError::Run {
        speed: d.speed,
        source: e,
    };
    let net = crank_network(&model, d).map_err(sim_err)?;
    let period = 1.0 / d.speed;
    // a first segment of 4 cycles, then one cycle at a time until the cycle repeats (each
    // segment ends on a dead centre, where a turning-point event falls on the end time; the
    // solver ends the segment there)
    let mut opts = SolverOptions {
        t0: 0.0,
        t_end: 4.0 * period,
        rtol: s.simulation.rtol,
        h0: period * 1e-6,
        max_steps: 5_000_000,
        step_control: StepControl::Pi,
        ..Default::default()
    };
    let mut out = run(&net, &opts).map_err(sim_err)?;
    // (the fresh charge's, as the free engine's ratios take it: `hcci::charge_density`)
    let ambient_density =
        crate::hcci::charge_density(&model, s.ambient.pressure.si, s.ambient.temperature.si);
    loop {
        if let Some(e) = out.failure.clone() {
            return Err(sim_err(e));
        }
        let (cycles, _) = analyse(&model, &net, &out);
        let n = cycles.len();
        let repeating = n >= 2 && {
            let (a, b) = (&cycles[n - 2], &cycles[n - 1]);
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-12 * (1.0 + x.abs()));
            let dm = |c: &CycleMetrics| c.delivery_ratio;
            rel(a.indicated_work, b.indicated_work) < d.tolerance && rel(dm(a), dm(b)) < d.tolerance
        };
        let t_last = out.times.last().copied().unwrap_or(0.0);
        let done_cycles = (t_last / period + 1e-9).floor() as usize;
        if repeating || done_cycles >= d.max_cycles {
            return Ok(finish(
                &model,
                &net,
                d,
                &out,
                cycles,
                repeating,
                ambient_density,
            ));
        }
        // continue one more cycle from the last state
        let (tl, yl) = out.last();
        let start = (yl.to_vec(), out.modes.last().cloned().unwrap_or_default());
        opts.t0 = tl;
        opts.t_end = tl + period;
        out.append(crate::solver::run_from(&net, &opts, Some(start)).map_err(sim_err)?);
    }
}

fn finish(
    model: &HcciModel,
    net: &Network,
    d: &CrankDrive,
    out: &crate::solver::RunOutput,
    cycles: Vec<CycleMetrics>,
    converged: bool,
    ambient_density: f64,
) -> CrankRun {
    // the crank sets the frequency: a cycle without a next TDC in the record (the last) has
    // it all the same, and the powers made from it
    let cycles: Vec<CycleMetrics> = cycles
        .into_iter()
        .map(|mut c| {
            if c.frequency_hz.is_none() {
                let f = d.speed;
                c.frequency_hz = Some(f);
                c.indicated_power = Some(c.indicated_work * f);
                c.air_power_tian = Some(c.energy_stored_tian * f);
                c.air_power_eq5 = Some(c.energy_stored_eq5 * f);
            }
            c
        })
        .collect();
    let l = net.layout();
    let (mut reed_mass, mut peak) = (0.0, 0.0_f64);
    if let Some(c) = cycles.last() {
        let i0 = out.times.partition_point(|&t| t < c.t_start);
        let i1 = out.times.partition_point(|&t| t <= c.t_end).max(i0 + 1) - 1;
        let o = l.flow[ix::REED_FLOW];
        reed_mass = out.states[i1][o] - out.states[i0][o];
        for y in &out.states[i0..=i1] {
            peak = peak.max(y[l.body[ix::REED]]);
        }
    }
    CrankRun {
        drive: d.clone(),
        cycles,
        converged,
        displacement: model.a_e * d.stroke(),
        reed_mass,
        peak_reed_lift: peak,
        ambient_density,
    }
}
