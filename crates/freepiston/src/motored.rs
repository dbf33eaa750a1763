//! A motored engine: the piston follows a prescribed sinusoidal motion at a given speed, the
//! charge leaks through the piston–cylinder gap and loses heat to the walls, and a port near
//! bottom dead centre refills the cylinder from the atmosphere every cycle. This is the set-up
//! of Tian et al.'s leakage validation (an AP Hornet .09 motored at 4900 rpm, their Fig. 4) and
//! of their actual-versus-geometric compression ratio over speed (Fig. 5).

use std::sync::Arc;

use freepiston_gas::{dry_air_mole_fractions, IdealGasMixture, Medium, SpeciesSet};
use serde::Serialize;

use crate::error::{positive, within, ParameterError, SimError};
use crate::network::*;
use crate::solver::{run, SolverOptions, StepControl};

/// A motored engine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotoredEngine {
    /// Bore \[m\].
    pub bore: f64,
    /// Stroke \[m\].
    pub stroke: f64,
    /// Geometric compression ratio `(V_c + V_d)/V_c` [-].
    pub compression_ratio: f64,
    /// Speed \[Hz\] (one cycle per revolution).
    pub speed: f64,
    /// Radial clearance at TDC \[m\].
    pub gap_tdc: f64,
    /// Radial clearance at BDC \[m\].
    pub gap_bdc: f64,
    /// Sealing length \[m\].
    pub land_length: f64,
    /// Oil-sealing parameter [-].
    pub oil_sealing: f64,
    /// Wall temperature \[K\].
    pub wall_temperature: f64,
    /// Annand heat transfer on (else adiabatic).
    pub heat_transfer: bool,
    /// Ambient pressure \[Pa\].
    pub ambient_pressure: f64,
    /// Ambient temperature \[K\].
    pub ambient_temperature: f64,
    /// Cycles to run (the last one is reported).
    pub cycles: usize,
}

impl MotoredEngine {
    /// Check the parameters.
    pub fn validate(&self) -> Result<(), SimError> {
        let el = "motored engine";
        for (p, v) in [
            ("bore", self.bore),
            ("stroke", self.stroke),
            ("speed", self.speed),
            ("land_length", self.land_length),
            ("wall_temperature", self.wall_temperature),
            ("ambient_pressure", self.ambient_pressure),
            ("ambient_temperature", self.ambient_temperature),
        ] {
            positive(el, p, v)?;
        }
        // a miniature engine's dimensions (a bore of metres, which a bare number gives, ran
        // without complaint and reported almost no leakage)
        within(el, "bore", self.bore, 1e-3, 0.1)?;
        within(el, "stroke", self.stroke, 0.2e-3, 0.2)?;
        within(el, "land_length", self.land_length, 0.1e-3, 0.05)?;
        within(el, "compression_ratio", self.compression_ratio, 1.01, 100.0)?;
        // as a scenario's leakage gaps (1 mm was accepted here, and refused by simulate)
        for (p, v) in [("gap_tdc", self.gap_tdc), ("gap_bdc", self.gap_bdc)] {
            if !(v.is_finite() && (0.0..1e-3).contains(&v)) {
                return Err(ParameterError::new(
                    el,
                    p,
                    v,
                    "it must lie in [0, 0.001), as a scenario's leakage gaps",
                )
                .into());
            }
        }
        within(el, "oil_sealing", self.oil_sealing, 0.0, 1.0)?;
        // a metal wall: at 5000 K the Annand flux into the charge drove the solver to a
        // negative gas mass instead of an error naming the wall (steel melts near 1700 K)
        within(el, "wall_temperature", self.wall_temperature, 200.0, 1500.0)?;
        Ok(())
    }
}

/// The last cycle of a motored run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct MotoredCycle {
    /// Crank angle from TDC \[deg\], −180 (BDC) to 180 in steps of [`TRACE_STEP`] (the
    /// solution interpolated by the integrator's dense output: its own steps lie several
    /// degrees apart near TDC).
    pub crank_angle: Vec<f64>,
    /// Cylinder pressure at [`Self::crank_angle`] \[Pa\].
    pub pressure: Vec<f64>,
    /// Cylinder volume at [`Self::crank_angle`] \[m³\].
    pub volume: Vec<f64>,
    /// Peak pressure \[Pa\].
    pub peak_pressure: f64,
    /// Pressure when the port closes \[Pa\].
    pub trapped_pressure: f64,
    /// Trapped geometric compression ratio `V(port closing)/V_c` [-].
    pub compression_ratio_geometric: f64,
    /// Actual compression ratio [-]: the volume ratio of the isentrope (of the gas model) that
    /// rises from the trapped to the peak pressure. The charge still in the cylinder keeps its
    /// entropy as the gap lets gas out (only the heat loss changes it), so its state follows
    /// the pressure: the peak is the most it is compressed, and the isentropic ratio of the
    /// peak is the sealed, adiabatic engine's ratio that compresses the charge as far. It
    /// equals the trapped geometric ratio sealed and adiabatic, and falls with leakage and heat
    /// loss wherever the peak lies (a leaky engine's pressure peaks well before TDC and falls
    /// towards it, and so does the charge's temperature).
    pub compression_ratio_actual: f64,
    /// Crank angle of the peak pressure \[deg\] (negative: before TDC).
    pub peak_crank_angle: f64,
    /// Whether the peak lies within [`PEAK_NEAR_TDC`] of TDC; if not, the gap lets the charge
    /// out faster than the piston compresses it (which the commands say).
    pub peak_near_tdc: bool,
    /// Pressure at TDC \[Pa\] (linear in crank angle between the states either side of it; the
    /// TDC event is a recorded state, so this is normally that state's pressure).
    pub tdc_pressure: f64,
    /// Mass leaked per cycle as a fraction of the trapped mass [-] (negative: the gap lets more
    /// in, while the cylinder is below the ambient pressure, than it lets out).
    pub leaked_fraction: f64,
    /// Mass that leaked out of the cylinder through the gap per cycle, from the port closing
    /// to the end of the cycle, as a fraction of the trapped mass [-]: the gross outflow,
    /// while the cylinder is above the pressure beyond the gap. It is the exact net
    /// [`Self::leaked_fraction`] plus what flowed back in ([`Self::leaked_in_fraction`]), so
    /// that out − in is the net exactly.
    pub leaked_out_fraction: f64,
    /// Mass that leaked back in through the gap per cycle, as a fraction of the trapped mass
    /// [-]: the gross inflow, while the cylinder is below the pressure beyond the gap (the
    /// trapezoidal rule over the recorded steps; the same rule on the outflow lands within
    /// 0.3 % of net + in at the solver's rtol 1e-8). A wide gap lets
    /// much of the outflow back in below ambient, so the net need not grow with the gap while
    /// both gross flows do.
    pub leaked_in_fraction: f64,
    /// The gross outflow by the inflow's trapezoidal rule [-], kept to check that rule: it
    /// lands within about 0.3 % of [`Self::leaked_out_fraction`] (net + in).
    #[serde(skip)]
    pub(crate) leaked_out_trapezoid: f64,
    /// Temperature of the charge when the port closes \[K\].
    pub trapped_temperature: f64,
    /// Mass leaked between the port closing and TDC as a fraction of the trapped mass [-]
    /// (`1 −` this is the fuel retention of a premixed charge: the share of the trapped fuel
    /// still in the cylinder when it could ignite).
    pub leaked_fraction_before_tdc: f64,
    /// Relative energy balance residual of the run.
    pub energy_balance_residual: f64,
}

/// How far from TDC the pressure peak may lie before the commands say that the gap lets the
/// charge out faster than the piston compresses it [deg of crank angle].
///
/// The peak of a motored cycle lies before TDC: 1–2° with heat loss alone (the AP Hornet .09
/// with its 5 µm gap, 2 000–40 000 rpm: 0–2.5°), further with leakage (the leaky 7 mm engine
/// of docs/speed-analyses.md, a 7 µm dry gap, at 1 000 rpm: 24°; a 20 µm gap in the Hornet at
/// 2 000 rpm: 33°; a 500 µm gap: 92°, barely above ambient). The actual compression ratio is
/// the peak's wherever it lies ([`MotoredCycle::compression_ratio_actual`]); an earlier release
/// carried it on from the volume at the peak to the clearance volume, which has no physical
/// ground (the charge expands again after the peak) and made a leaky engine's ratio 2.5 times
/// too large at 24°, and beyond this angle read it from the pressure at TDC instead, a jump in
/// the curve over speed.
pub const PEAK_NEAR_TDC: f64 = 30.0;

/// Crank-angle interval of the trace of [`MotoredCycle`] \[deg\]: 0.5°, fine enough that a
/// straight line between samples follows the pressure at TDC to well within a line's width of
/// a plot (the curvature there is ~1e-3 of the peak per degree squared, so a chord of 0.5° is
/// off by ~3e-5 of it).
pub const TRACE_STEP: f64 = 0.5;

/// A crank angle [deg] within this of a dead centre (a multiple of 180°) is that dead centre:
/// the dead centres are recorded as turning-point events, which the root finder places within
/// ~1e-7° of them (an error in time, not in the engine), and the angle `(t − t0)/T·360 − 180`
/// adds round-off. Integration steps lie degrees apart, so no other state is moved.
const DEAD_CENTRE_SNAP: f64 = 1e-5;

/// `theta` [deg], put on the dead centre it lies within [`DEAD_CENTRE_SNAP`] of.
fn snap_to_dead_centre(theta: f64) -> f64 {
    let dc = (theta / 180.0).round() * 180.0;
    if (theta - dc).abs() < DEAD_CENTRE_SNAP {
        dc
    } else {
        theta
    }
}

/// Run a motored engine and return its last cycle.
pub fn motored_cycle(e: &MotoredEngine) -> Result<MotoredCycle, SimError> {
    e.validate()?;
    let set = SpeciesSet::builtin().subset(&["N2", "O2", "AR", "CO2"])?;
    let air = set.mass_fractions_from_moles(&dry_air_mole_fractions())?;
    let gas: Arc<dyn Medium> = Arc::new(IdealGasMixture::new(set.clone()));
    let area = std::f64::consts::FRAC_PI_4 * e.bore * e.bore;
    let v_c = area * e.stroke / (e.compression_ratio - 1.0);
    let mut net = Network::new(set);
    let motion = Motion::Sinusoid {
        centre: 0.5 * e.stroke,
        amplitude: 0.5 * e.stroke,
        frequency: e.speed,
        phase: std::f64::consts::PI,
    };
    let piston = net.add_body(Body::driven("piston", 1e-3, motion)?);
    let atm_state = GasState {
        pressure: e.ambient_pressure,
        temperature: e.ambient_temperature,
        mass_fractions: air.clone(),
    };
    let cyl = net.add_chamber(Chamber::new(
        "cylinder",
        gas.clone(),
        VolumeLaw {
            v0: v_c,
            terms: vec![(piston, area)],
        },
        atm_state.clone(),
    )?);
    let atm = net.add_boundary(Boundary::new("crankcase", gas, atm_state, vec![])?);
    // a port over the last 10 % of the stroke refills the cylinder every cycle
    let port_edge = 0.9 * e.stroke;
    net.add_flow(
        "port",
        cyl,
        atm,
        UncoveredPort::new(
            "port",
            piston,
            port_edge,
            std::f64::consts::PI * e.bore / 2.0,
            0.1 * e.stroke,
            0.7,
        )?,
    );
    if e.gap_tdc > 0.0 || e.gap_bdc > 0.0 {
        net.add_flow(
            "leakage",
            cyl,
            atm,
            GapLeakage::new(
                "leakage",
                piston,
                e.bore,
                e.land_length,
                e.gap_tdc,
                e.gap_bdc,
                e.stroke,
                e.oil_sealing,
                e.wall_temperature,
                1.0,
            )?,
        );
    }
    if e.heat_transfer {
        net.add_heat(
            "annand",
            0,
            AnnandHeatTransfer {
                bore: e.bore,
                a: 0.49,
                b: 0.7,
                c_burning: 0.0,
                c_other: 0.0,
                wall_temperature: e.wall_temperature,
                mean_piston_speed: 2.0 * e.stroke * e.speed,
                prandtl: 0.7,
            },
        );
    }
    // the turning points as events, so that TDC (where the peak pressure is) and BDC are
    // recorded states rather than whichever steps fall nearest them: otherwise two runs that
    // differ only in their step sequence (a sealed gap and an oil-sealed one, say) report peaks
    // apart by the pressure change over half a step, 0.5 % at 4900 rpm
    net.observers.push(Observer::TurningPoint {
        name: "turn".into(),
        body: piston,
    });
    net.finalize()?;
    let period = 1.0 / e.speed;
    let cycles = e.cycles.max(2);
    let t0 = (cycles - 1) as f64 * period;
    let t_end = cycles as f64 * period;
    // the last cycle's trace at even crank angles, from BDC (−180°) to BDC; the last sample is
    // the end time itself (`t0 + period` can round an ulp past it, which the run never reaches:
    // the trace then lost its +180° point, and a sealed and a leaky trace of one engine
    // differed in length)
    let n_trace = (360.0 / TRACE_STEP).round() as usize;
    let sample_times: Vec<f64> = (0..=n_trace)
        .map(|i| (t0 + period * i as f64 / n_trace as f64).min(t_end))
        .collect();
    let out = run(
        &net,
        &SolverOptions {
            t_end,
            rtol: 1e-8,
            h0: period * 1e-6,
            step_control: StepControl::Pi,
            sample_times,
            ..Default::default()
        },
    )?;
    if let Some(err) = out.failure {
        return Err(err);
    }
    let l = net.layout();
    let mut c = MotoredCycle {
        compression_ratio_geometric: (v_c + area * port_edge) / v_c,
        ..Default::default()
    };
    let mut trapped_mass = 0.0;
    let mut t_trap = 0.0;
    let mut v_trap = 0.0;
    let mut y_trap: Vec<f64> = Vec::new();
    let leak = net.flows.iter().position(|f| f.name == "leakage");
    let (mut leak0, mut leak1) = (0.0, 0.0);
    // the gross flows out of and back into the cylinder after trapping (trapezoidal over the
    // steps; the outflow only as a check of the rule)
    let (mut gross_out, mut gross_in) = (0.0, 0.0);
    let mut last_flow: Option<(f64, f64)> = None;
    // leakage accumulator at the last step before TDC (crank angle 0) and the first after it
    let mut before_tdc: Option<(f64, f64)> = None;
    let mut leak_tdc: Option<f64> = None;
    // likewise the pressure
    let mut p_before_tdc: Option<(f64, f64)> = None;
    let mut p_tdc: Option<f64> = None;
    let mut peak_angle = 0.0;
    // the recorded states' crank angles and pressures, which the cycle's figures are read from
    // (the events place TDC and BDC among them exactly); the trace is the samples', below
    let (mut rec_angle, mut rec_pressure) = (Vec::new(), Vec::new());
    for (i, y) in out.states.iter().enumerate() {
        let t = out.times[i];
        if t < t0 - 1e-12 {
            continue;
        }
        net.eval(t, y, &out.modes[i], None)?;
        let ev = net.last_eval();
        let ch = &ev.chambers[0];
        let theta = snap_to_dead_centre((t - t0) / period * 360.0 - 180.0);
        rec_angle.push(theta);
        rec_pressure.push(ch.pressure);
        if ch.pressure > c.peak_pressure {
            c.peak_pressure = ch.pressure;
            peak_angle = theta;
        }
        if theta <= 0.0 {
            p_before_tdc = Some((theta, ch.pressure));
        } else if p_tdc.is_none() {
            p_tdc = Some(match p_before_tdc {
                Some((th0, p0)) if theta > th0 => {
                    p0 + (ch.pressure - p0) * (0.0 - th0) / (theta - th0)
                }
                _ => ch.pressure,
            });
        }
        // the port closes on the way up at x = port_edge (the first step past it is taken as
        // the trapped state, and the ratio is carried back to the edge geometrically; likewise
        // the step nearest TDC is carried on to the clearance volume)
        if c.trapped_pressure == 0.0 && ev.v[0] < 0.0 && ev.x[0] < port_edge {
            c.trapped_pressure = ch.pressure;
            trapped_mass = ch.mass;
            t_trap = ch.temperature;
            v_trap = ch.volume;
            y_trap = ch.y.clone();
            if let Some(f) = leak {
                leak0 = y[l.flow[f]];
            }
        }
        if let (Some(f), true) = (leak, c.trapped_pressure > 0.0) {
            let md = ev.mass_flow[f];
            if let Some((t_prev, md_prev)) = last_flow {
                let h = t - t_prev;
                gross_out += 0.5 * h * (md.max(0.0) + md_prev.max(0.0));
                gross_in += 0.5 * h * ((-md).max(0.0) + (-md_prev).max(0.0));
            }
            last_flow = Some((t, md));
        }
        if let Some(f) = leak {
            leak1 = y[l.flow[f]];
            if theta <= 0.0 {
                before_tdc = Some((theta, leak1));
            } else if leak_tdc.is_none() {
                // linear in crank angle between the steps either side of TDC
                leak_tdc = Some(match before_tdc {
                    Some((th0, l0)) if theta > th0 => {
                        l0 + (leak1 - l0) * (0.0 - th0) / (theta - th0)
                    }
                    _ => leak1,
                });
            }
        }
    }
    // The peak between recorded states: the parabola through the largest sample and its two
    // neighbours (in crank angle), whose vertex is within a step of TDC (the peak of a motored
    // cycle with heat loss lies just before it). Without this the peak is whichever step falls
    // nearest it, and two runs that differ only in their step sequence report peaks apart by
    // the change over part of a step (5e-4 at 4900 rpm).
    if let Some(k) = (1..rec_pressure.len().saturating_sub(1))
        .max_by(|&a, &b| rec_pressure[a].total_cmp(&rec_pressure[b]))
        .filter(|&k| rec_pressure[k] >= c.peak_pressure)
    {
        let (x0, x1, x2) = (rec_angle[k - 1], rec_angle[k], rec_angle[k + 1]);
        let (y0, y1, y2) = (rec_pressure[k - 1], rec_pressure[k], rec_pressure[k + 1]);
        // Newton's divided differences: p(θ) = y0 + d1 (θ − x0) + d2 (θ − x0)(θ − x1)
        let d1 = (y1 - y0) / (x1 - x0);
        let d2 = ((y2 - y1) / (x2 - x1) - d1) / (x2 - x0);
        if d2 < 0.0 {
            let th = 0.5 * (x0 + x1) - d1 / (2.0 * d2);
            if th > x0 && th < x2 {
                let p = y0 + d1 * (th - x0) + d2 * (th - x0) * (th - x1);
                if p.is_finite() && p >= c.peak_pressure {
                    c.peak_pressure = p;
                    peak_angle = th;
                }
            }
        }
    }
    c.peak_crank_angle = peak_angle;
    // (sample i is at crank angle −180° + i·TRACE_STEP, written as that exact number)
    for (i, smp) in out.samples.iter().enumerate() {
        net.eval(smp.t, &smp.y, &smp.modes, None)?;
        let ch = &net.last_eval().chambers[0];
        c.crank_angle.push(-180.0 + i as f64 * TRACE_STEP);
        c.pressure.push(ch.pressure);
        c.volume.push(ch.volume);
    }
    c.peak_near_tdc = peak_angle.abs() <= PEAK_NEAR_TDC;
    // (a cycle always passes TDC; the peak is the fallback only if no state followed it)
    c.tdc_pressure = p_tdc.unwrap_or(c.peak_pressure);
    if c.trapped_pressure > 0.0 {
        // the isentrope's volume ratio from the trapped state to the peak pressure, referred
        // to the geometric trapped volume
        c.compression_ratio_actual = crate::fpc::isentropic_volume_ratio(
            net.chambers[0].medium.as_ref(),
            &y_trap,
            t_trap,
            c.trapped_pressure,
            c.peak_pressure,
        ) * (v_c + area * port_edge)
            / v_trap;
        c.leaked_fraction = (leak1 - leak0) / trapped_mass;
        // out = net + in, so that the three add up exactly (the same rule on the outflow
        // gave net + in to 0.26 % at 2000 rpm and 0.1 % with a 40 µm gap)
        c.leaked_in_fraction = gross_in / trapped_mass;
        c.leaked_out_fraction = c.leaked_fraction + c.leaked_in_fraction;
        c.leaked_out_trapezoid = gross_out / trapped_mass;
        c.trapped_temperature = t_trap;
        if let Some(lt) = leak_tdc {
            c.leaked_fraction_before_tdc = (lt - leak0) / trapped_mass;
        }
    }
    let y0 = &out.states[0];
    let (_, yl) = out.last();
    let e0 = net.stored_energy(y0);
    let e1 = net.stored_energy(yl);
    let be = net.boundary_energy(yl);
    let res = e1.total() - e0.total() - be.net_input();
    let scale =
        (e1.internal - e0.internal).abs() + (e1.kinetic - e0.kinetic).abs() + be.magnitude();
    c.energy_balance_residual = res.abs() / scale.max(1e-300);
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn engine() -> MotoredEngine {
        MotoredEngine {
            bore: 7e-3,
            stroke: 7e-3,
            compression_ratio: 15.0,
            speed: 20_000.0 / 60.0,
            gap_tdc: 0.0,
            gap_bdc: 0.0,
            land_length: 4e-3,
            oil_sealing: 0.0,
            wall_temperature: 400.0,
            heat_transfer: false,
            ambient_pressure: 101_325.0,
            ambient_temperature: 298.15,
            cycles: 3,
        }
    }

    /// Sealed and adiabatic, the motored compression is isentropic: the actual compression
    /// ratio inferred from the pressure rise equals the trapped geometric one. The peak is
    /// sampled at the integration steps around TDC, where dp/dt = 0, so the error is second
    /// order in the step; 1e-3 is ample. The energy audit (the drive's work as an input)
    /// closes to the tolerance.
    #[test]
    fn sealed_adiabatic_motoring_reaches_the_geometric_ratio() {
        let c = motored_cycle(&engine()).unwrap();
        let rel = c.compression_ratio_actual / c.compression_ratio_geometric - 1.0;
        assert!(
            rel.abs() < 1e-3,
            "{} vs {}",
            c.compression_ratio_actual,
            c.compression_ratio_geometric
        );
        assert!(c.leaked_fraction.abs() < 1e-12);
        assert!(c.leaked_fraction_before_tdc.abs() < 1e-12);
        assert!(c.trapped_temperature > 290.0 && c.trapped_temperature < 320.0);
        assert!(
            c.energy_balance_residual < 1e-6,
            "{}",
            c.energy_balance_residual
        );
    }

    /// The trace is the last cycle at even crank angles, from BDC to BDC, interpolated by the
    /// integrator's dense output; at TDC, a recorded state (the turning-point event), the
    /// interpolant meets it. Dense output of Tsitouras 5(4) is fourth order, and the steps
    /// at rtol 1e-8 are a few degrees long, so its error is of the order of the tolerance:
    /// bound 1e-6 of the pressure (measured 3e-14 adiabatic, where a sample falls on the event's
    /// time, and 6e-11 with heat loss). With heat loss the peak of the trace lies before TDC
    /// and, sampled every half degree, below the parabola's vertex by about the chord error
    /// (~3e-5, see [`TRACE_STEP`]; measured 2.7e-5; bound 1e-4).
    #[test]
    fn the_trace_is_sampled_evenly_and_meets_the_recorded_states() {
        for heat_transfer in [false, true] {
            let c = motored_cycle(&MotoredEngine {
                heat_transfer,
                ..engine()
            })
            .unwrap();
            let n = (360.0 / TRACE_STEP) as usize + 1;
            assert_eq!(c.crank_angle.len(), n);
            assert_eq!((c.pressure.len(), c.volume.len()), (n, n));
            assert_eq!(c.crank_angle[0], -180.0);
            assert_eq!(c.crank_angle[n - 1], 180.0);
            for (i, th) in c.crank_angle.iter().enumerate() {
                assert_eq!(*th, -180.0 + i as f64 * TRACE_STEP);
            }
            let at_tdc = c.pressure[n / 2];
            assert_eq!(c.crank_angle[n / 2], 0.0);
            let rel = (at_tdc / c.tdc_pressure - 1.0).abs();
            assert!(
                rel < 1e-6,
                "{at_tdc} against {} ({rel:.1e})",
                c.tdc_pressure
            );
            let top = c.pressure.iter().copied().fold(0.0, f64::max);
            let below = 1.0 - top / c.peak_pressure;
            assert!(
                (-1e-6..1e-4).contains(&below),
                "{top} against {}",
                c.peak_pressure
            );
        }
    }

    /// Every trace has all its points, from −180° to +180°: the last sample time `t0 + period`
    /// rounded an ulp past the run's end time at some speeds and was never reached, so a leaky
    /// trace (4900 and 20 000 rpm with a 3 µm gap; the AP Hornet at 9000 rpm) came out one point
    /// short of the sealed one and `analyze leakage` refused to write them side by side.
    #[test]
    fn every_trace_ends_at_bdc_whatever_the_speed() {
        let n = (360.0 / TRACE_STEP) as usize + 1;
        for rpm in [4900.0, 9000.0, 18_000.0, 20_000.0, 37_016.0] {
            for gap in [0.0, 3e-6] {
                let c = motored_cycle(&MotoredEngine {
                    speed: rpm / 60.0,
                    gap_tdc: gap,
                    gap_bdc: gap,
                    heat_transfer: true,
                    ..engine()
                })
                .unwrap();
                assert_eq!(c.crank_angle.len(), n, "{rpm} rpm, gap {gap}");
                assert_eq!(c.crank_angle[n - 1], 180.0);
            }
        }
    }

    /// Leakage lowers the actual ratio, and more so at low speed (more time to leak per cycle)
    /// — the trend of Tian et al.'s Fig. 5.
    #[test]
    fn leakage_lowers_the_actual_ratio_more_at_low_speed() {
        let mut e = engine();
        e.gap_tdc = 5e-6;
        e.gap_bdc = 5e-6;
        e.speed = 5000.0 / 60.0;
        let slow = motored_cycle(&e).unwrap();
        e.speed = 40_000.0 / 60.0;
        let fast = motored_cycle(&e).unwrap();
        assert!(slow.compression_ratio_actual < fast.compression_ratio_actual);
        assert!(slow.leaked_fraction > fast.leaked_fraction && fast.leaked_fraction > 0.0);
        assert!(fast.compression_ratio_actual < fast.compression_ratio_geometric);
        // the charge leaks on the way up too, and more of it at low speed
        assert!(fast.leaked_fraction_before_tdc > 0.0);
        assert!(slow.leaked_fraction_before_tdc > fast.leaked_fraction_before_tdc);
        // the gross flows: out − in is the net exactly (out is defined as net + in, in the
        // trapezoidal rule over the steps), and the same rule on the outflow agrees with
        // net + in within 1 % of it: the rule's error here is well below that (steps of a few
        // µs against a cycle of 1.5–12 ms), so a wrong inflow (lost, doubled, of the wrong
        // sign) shows
        for c in [&slow, &fast] {
            assert_the_trapezoid_agrees(c);
            assert!(c.leaked_out_fraction >= c.leaked_fraction && c.leaked_in_fraction >= 0.0);
            let net = c.leaked_out_fraction - c.leaked_in_fraction;
            assert!(
                (net - c.leaked_fraction).abs() <= 1e-15,
                "out {} in {} net {}",
                c.leaked_out_fraction,
                c.leaked_in_fraction,
                c.leaked_fraction
            );
        }
    }

    /// The trapezoidal rule on the outflow lands within 1 % of net + in, the outflow the cycle
    /// reports: a check of the same rule that gives the inflow.
    fn assert_the_trapezoid_agrees(c: &MotoredCycle) {
        assert!(
            (c.leaked_out_trapezoid - c.leaked_out_fraction).abs() < 1e-2 * c.leaked_out_fraction,
            "trapezoid out {} against net + in {}",
            c.leaked_out_trapezoid,
            c.leaked_out_fraction
        );
    }

    /// A wider gap lets more out and more back in: both gross flows grow with it, whatever the
    /// net does (models.md §2: the Poiseuille term goes as the gap cubed).
    #[test]
    fn the_gross_leakage_grows_with_the_gap() {
        let mut e = engine();
        e.speed = 5000.0 / 60.0;
        let mut last: Option<(f64, f64)> = None;
        for gap in [3e-6, 6e-6, 12e-6] {
            e.gap_tdc = gap;
            e.gap_bdc = gap;
            let c = motored_cycle(&e).unwrap();
            // (the inflow's rule checked on the outflow, as above, where much flows back in)
            assert_the_trapezoid_agrees(&c);
            if let Some((out, inn)) = last {
                assert!(c.leaked_out_fraction > out, "gap {gap}");
                assert!(c.leaked_in_fraction > inn, "gap {gap}");
            }
            last = Some((c.leaked_out_fraction, c.leaked_in_fraction));
        }
    }

    /// A fully oil-sealed gap (`φ = 1`, no leakage) and no gap at all are the same engine, so
    /// they must report the same peak pressure. Their networks differ (the sealed gap's flow
    /// element and its accumulators), so their step sequences do, and the peak used to be the
    /// largest *sampled* pressure: 0.5 % apart for the AP Hornet .09 at 4900 rpm (`analyze
    /// leakage`'s defaults: 2582 against 2570 kPa with heat transfer). Now TDC is an event and
    /// the peak is the vertex of the parabola through the largest sample and its neighbours.
    /// Adiabatic, the peak is the TDC event itself, and the two agree to 6e-7 (the two charges'
    /// gas exchange through the port, integrated along different steps at rtol 1e-8; bound
    /// 1e-5). With heat loss the peak lies a degree or so before TDC, between samples ~4°
    /// apart, and the parabola's error adds to that: bound 1e-4 (measured 4.5e-5 here, 1e-4 at a
    /// compression ratio of 15).
    #[test]
    fn an_oil_sealed_gap_and_no_gap_give_the_same_peak() {
        for (heat_transfer, bound) in [(false, 1e-5), (true, 1e-4)] {
            let e = MotoredEngine {
                bore: 12.5e-3,
                stroke: 12e-3,
                compression_ratio: 12.0,
                speed: 4900.0 / 60.0,
                land_length: 5e-3,
                wall_temperature: 350.0,
                heat_transfer,
                ..engine()
            };
            let none = motored_cycle(&e).unwrap();
            let sealed = motored_cycle(&MotoredEngine {
                gap_tdc: 5e-6,
                gap_bdc: 5e-6,
                oil_sealing: 1.0,
                ..e
            })
            .unwrap();
            assert!(sealed.leaked_fraction.abs() < 1e-12);
            let rel = (sealed.peak_pressure / none.peak_pressure - 1.0).abs();
            assert!(
                rel < bound,
                "heat transfer {heat_transfer}: {} against {} Pa ({rel:.1e})",
                sealed.peak_pressure,
                none.peak_pressure
            );
        }
    }
}
