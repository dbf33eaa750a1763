//! The network engine: chambers, boundaries, bodies and connectors assembled into one ODE system.
//!
//! The network owns the state vector and its layout (named offsets such as
//! `chamber.compressor.mass.N2`), so every output column has a name. Each chamber and body
//! assembles its derivatives from its connectors; events (end stops, ignition, observers) are
//! roots of smooth functions, handled by [`crate::solver`].
//!
//! State vector, in order:
//! - per chamber: the mass of every species \[kg\], then the internal energy `U` \[J\];
//! - per body: position `x` \[m\], velocity `v` [m/s];
//! - audit accumulators: per flow connector the mass \[kg\] and energy \[J\] carried from side `a`
//!   to side `b`; per force element its work on the body \[J\]; per boundary face its work \[J\];
//!   per chamber the work done by its gas on the bodies, `∫ p dV` \[J\]; per end stop the kinetic
//!   energy lost in impacts \[J\]; per combustion model the fuel burned \[kg\].

pub mod body;
pub mod chamber;
pub mod combustion;
pub mod flow;
pub mod force;
pub mod heat;
pub mod leakage;
pub mod ports;
pub mod reed;
mod relaxation;

use std::cell::RefCell;

use freepiston_gas::{Props, SpeciesSet};

use crate::error::SimError;

pub use body::{Body, EndStop, Motion, StopSide};
pub use chamber::{Boundary, Chamber, GasState, Kinematics, PortState, Ports, VolumeLaw};
pub use combustion::{Ignition, IgnitionIntegral, Wiebe, WiebeCombustion};
pub use flow::{CheckValve, FlowElement, IsentropicOrifice, DEFAULT_LAMINAR_RATIO};
pub use force::{CoulombFriction, ForceElement, LinearSpring, Magnet, ViscousDamper};
pub use heat::{AnnandHeatTransfer, HeatElement};
pub use leakage::GapLeakage;
pub use ports::UncoveredPort;
pub use reed::{ReedBeam, ReedFlow, ReedPressureForce};

/// A gas node: a chamber (state in the vector) or a boundary (held state).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    /// Index into [`Network::chambers`].
    Chamber(usize),
    /// Index into [`Network::boundaries`].
    Boundary(usize),
}

/// A flow element placed between two nodes.
#[derive(Debug)]
pub struct FlowConnector {
    /// Name, used in output columns (`flow.<name>.mass_flow`).
    pub name: String,
    /// Side `a` (positive flow leaves `a`).
    pub a: Node,
    /// Side `b`.
    pub b: Node,
    /// The flow law.
    pub element: Box<dyn FlowElement>,
    /// Scavenging model of an exhaust port (what leaves side `a`), if any.
    pub scavenging: Option<Scavenging>,
}

/// How a cylinder's exhaust outflow differs from its mixed contents during scavenging: a blend
/// of perfect displacement and perfect mixing with a short-circuit fraction (Heywood §7.3;
/// Blair). With purity `π = m_fresh/m` of the cylinder, the fresh share of the outflow is
/// `f = (1 − δ) π + δ π⁸`, where `δ` weighs displacement (the outflow is burned gas until the
/// cylinder is nearly all fresh; `π⁸` is a smooth stand-in for that step) against mixing (`π`).
/// The fresh share leaves with the fresh-charge composition, the rest with the cylinder's
/// non-fresh composition, all at the cylinder temperature. Short-circuiting: while the exhaust
/// flows out, a fraction `σ · min(1, ṁ_exhaust/ṁ_transfer)` of the transfer flow passes straight
/// to the exhaust's far side without entering the cylinder (so it can never take more than
/// arrives).
#[derive(Clone, Debug, PartialEq)]
pub struct Scavenging {
    /// Displacement weight `δ` (0: perfect mixing, 1: perfect displacement) [-].
    pub displacement: f64,
    /// Short-circuit fraction `σ` of the transfer flow [-].
    pub short_circuit: f64,
    /// Index of the transfer connector (flowing into side `a`), which is short-circuited.
    pub transfer: usize,
    /// Mass fractions of the fresh charge.
    pub fresh_composition: Vec<f64>,
}

/// A heat element placed on a chamber.
#[derive(Debug)]
pub struct HeatConnector {
    /// Name (`heat.<name>.heat`).
    pub name: String,
    /// Chamber index.
    pub chamber: usize,
    /// The heat law.
    pub element: Box<dyn HeatElement>,
}

/// A force element acting on a body.
#[derive(Debug)]
pub struct ForceConnector {
    /// Name (`force.<name>.work`).
    pub name: String,
    /// Index of the body.
    pub body: usize,
    /// The force law.
    pub element: Box<dyn ForceElement>,
}

/// Passive events: recorded when they happen, optionally ending the run.
#[derive(Clone, Debug, PartialEq)]
pub enum Observer {
    /// A chamber's pressure crosses a level \[Pa\].
    ChamberPressure {
        /// Name of the event.
        name: String,
        /// Chamber index.
        chamber: usize,
        /// Level \[Pa\].
        level: f64,
    },
    /// A body's velocity crosses zero (a turning point, the end of a stroke).
    TurningPoint {
        /// Name of the event.
        name: String,
        /// Body index.
        body: usize,
    },
}

/// Discrete modes of a running network, changed only at events.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Modes {
    /// Per body: the stop it is held at, if any.
    pub latched: Vec<Option<usize>>,
    /// Per combustion model: ignition time \[s\] and burnable fuel mass \[kg\] once ignited.
    pub ignited: Vec<Option<(f64, f64)>>,
    /// Per combustion model: the ignition integral is running (the charge is trapped).
    pub armed: Vec<bool>,
}

/// Offsets of every part of the state vector.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layout {
    /// Number of species.
    pub species: usize,
    /// Offset of each chamber's first species mass (its `U` and then its fresh-charge mass
    /// follow the species masses).
    pub chamber: Vec<usize>,
    /// Offset of each body's position (velocity follows, then the work of its drive, zero for
    /// a free body).
    pub body: Vec<usize>,
    /// Offset of each flow connector's accumulators (mass, energy).
    pub flow: Vec<usize>,
    /// Offset of each force element's work.
    pub force: Vec<usize>,
    /// Offset of each boundary's face works (one per face).
    pub face: Vec<usize>,
    /// Offset of each chamber's `∫ p dV`.
    pub chamber_work: Vec<usize>,
    /// Offset of each stop's impact loss.
    pub stop: Vec<usize>,
    /// Offset of each combustion model's fuel burned.
    pub burn: Vec<usize>,
    /// Offset of each heat element's heat into the gas.
    pub heat: Vec<usize>,
    /// Offset of each combustion model's ignition integral.
    pub integral: Vec<usize>,
    /// Per flow connector: offset of the mass and energy it short-circuited past its
    /// downstream side (only for connectors some exhaust short-circuits), else `usize::MAX`.
    pub bypass: Vec<usize>,
    /// Length of the state vector.
    pub len: usize,
}

/// Instantaneous derived state of one chamber.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChamberEval {
    /// Total mass \[kg\].
    pub mass: f64,
    /// Mass fractions [-].
    pub y: Vec<f64>,
    /// Volume \[m³\].
    pub volume: f64,
    /// Rate of volume change [m³/s].
    pub dvdt: f64,
    /// Temperature \[K\].
    pub temperature: f64,
    /// Pressure \[Pa\].
    pub pressure: f64,
    /// Properties at the current state.
    pub props: Props,
}

/// Scratch space and derived quantities of one evaluation.
#[derive(Clone, Debug, Default)]
pub struct Eval {
    /// Per chamber.
    pub chambers: Vec<ChamberEval>,
    /// Port state of every node: chambers first, then boundaries.
    pub ports: Vec<PortState>,
    /// Body positions \[m\].
    pub x: Vec<f64>,
    /// Body velocities [m/s].
    pub v: Vec<f64>,
    /// Net force on each body \[N\] (before any latch).
    pub force: Vec<f64>,
    /// Force of each force element \[N\].
    pub element_force: Vec<f64>,
    /// Mass flow of each connector, `a → b` [kg/s].
    pub mass_flow: Vec<f64>,
    /// Fuel burn rate of each combustion model [kg/s].
    pub burn_rate: Vec<f64>,
    /// Heat rate of each heat element into its gas \[W\].
    pub heat_rate: Vec<f64>,
    /// Ignition-integral rate of each combustion model [mol/(m³ s)].
    pub integral_rate: Vec<f64>,
    /// Scratch: outflow composition of a scavenged connector.
    y_out: Vec<f64>,
    /// The scavenged connector whose outflow `y_out` holds in this evaluation, with its
    /// enthalpy [J/kg] and fresh-charge share [-] (`None` at the start of each evaluation): the
    /// outflow depends on the state alone, not on the flow's size, and a relaxed evaluation
    /// asks for it up to three times (the assembly, the relaxation's sensitivities, the
    /// carried-on derivatives).
    outflow: Option<(usize, f64, f64)>,
    /// Scratch: derivatives of a probe assembly (relaxed port flows).
    dy_probe: Vec<f64>,
    /// Scratch: per chamber, the coefficients of dp/dt in its rows of dy.
    pcoef: Vec<f64>,
    /// Time and state of the last successful evaluation (to skip repeating it).
    key: (f64, Vec<f64>),
}

/// A free-piston machine as a network of gas nodes, bodies and connectors.
#[derive(Debug)]
pub struct Network {
    /// The species every chamber carries.
    pub species: SpeciesSet,
    /// Chambers.
    pub chambers: Vec<Chamber>,
    /// Boundaries.
    pub boundaries: Vec<Boundary>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Flow connectors.
    pub flows: Vec<FlowConnector>,
    /// Force elements.
    pub forces: Vec<ForceConnector>,
    /// End stops.
    pub stops: Vec<EndStop>,
    /// Combustion models.
    pub combustions: Vec<WiebeCombustion>,
    /// Heat elements.
    pub heats: Vec<HeatConnector>,
    /// Passive events.
    pub observers: Vec<Observer>,
    layout: Layout,
    /// Relaxation time of the port flows on their linear branch [s] (0: off); see
    /// [`Network::set_port_relaxation`].
    port_relaxation: f64,
    /// Per chamber and species, `∂(m R)/∂m_k` of the chamber's medium [J/(kg K)]: the species'
    /// gas constant in a mixture, the medium's one for a perfect gas (`chambers × species`, set
    /// by [`Network::finalize`]; the relaxation's pressure rates use it).
    species_gas_constants: Vec<f64>,
    /// Last evaluation (its temperatures are the Newton guesses of the next one).
    scratch: RefCell<Eval>,
}

/// Where the gas a connector carries comes from (see [`Network::carried`]).
#[derive(Clone, Copy, Debug)]
enum Source {
    /// A scavenged exhaust outflow (`Eval::y_out`).
    Outflow,
    /// The mixed contents of a chamber.
    Chamber(usize),
    /// A boundary's held state.
    Boundary(usize),
}

/// The gas a connector carries.
#[derive(Clone, Copy, Debug)]
struct Carried {
    /// Specific enthalpy [J/kg].
    h: f64,
    /// Fresh-charge share [-].
    fresh: f64,
    /// Mass fractions.
    source: Source,
}

/// Default port relaxation time \[s\] (`simulation.port_relaxation_time`): docs/performance.md
/// gives the convergence study behind it. The double a scenario's `"5 us"` reads as (the
/// units parser rounds a prefixed number correctly), so that leaving the field out runs the
/// preset's own value: one bit apart changed the step sequence, and the figures by ~1e-4.
pub const DEFAULT_PORT_RELAXATION: f64 = 5e-6;

/// Longest accepted port relaxation time \[s\] (0, the shortest, turns it off): well below the
/// ~0.1 ms over which anything in a cycle of these engines changes, so that the pressure lag
/// it leaves (`τ dΔp/dt`) stays small.
pub const PORT_RELAXATION_RANGE: (f64, f64) = (0.0, 5e-5);

/// Huge but finite derivative returned for a state the models cannot evaluate, so that the
/// integrator rejects the trial step and shrinks it instead of accepting NaN.
const REJECT: f64 = 1e30;

/// A force below which a held body stays held [N] (keeps the unlatch root function off zero).
const LATCH_EPS: f64 = 1e-9;

impl Network {
    /// An empty network over a species set.
    pub fn new(species: SpeciesSet) -> Self {
        Self {
            species,
            chambers: Vec::new(),
            boundaries: Vec::new(),
            bodies: Vec::new(),
            flows: Vec::new(),
            forces: Vec::new(),
            stops: Vec::new(),
            combustions: Vec::new(),
            heats: Vec::new(),
            observers: Vec::new(),
            layout: Layout::default(),
            port_relaxation: 0.0,
            species_gas_constants: Vec::new(),
            scratch: RefCell::new(Eval::default()),
        }
    }

    /// Add a chamber, returning its node.
    pub fn add_chamber(&mut self, c: Chamber) -> Node {
        self.chambers.push(c);
        Node::Chamber(self.chambers.len() - 1)
    }
    /// Add a boundary, returning its node.
    pub fn add_boundary(&mut self, b: Boundary) -> Node {
        self.boundaries.push(b);
        Node::Boundary(self.boundaries.len() - 1)
    }
    /// Add a reservoir: a boundary held at `state` when `volume` is `None`, else a chamber of
    /// that fixed volume \[m³\] starting at `state`.
    pub fn add_reservoir(
        &mut self,
        name: &str,
        medium: std::sync::Arc<dyn freepiston_gas::Medium>,
        state: GasState,
        volume: Option<f64>,
    ) -> Result<Node, crate::error::ParameterError> {
        Ok(match volume {
            None => self.add_boundary(Boundary::new(name, medium, state, vec![])?),
            Some(v) => self.add_chamber(Chamber::new(name, medium, VolumeLaw::fixed(v), state)?),
        })
    }

    /// Add a body, returning its index.
    pub fn add_body(&mut self, b: Body) -> usize {
        self.bodies.push(b);
        self.bodies.len() - 1
    }
    /// Add a flow connector.
    pub fn add_flow(
        &mut self,
        name: impl Into<String>,
        a: Node,
        b: Node,
        element: impl FlowElement + 'static,
    ) {
        self.flows.push(FlowConnector {
            name: name.into(),
            a,
            b,
            element: Box::new(element),
            scavenging: None,
        });
    }

    /// Add a heat element on a chamber.
    pub fn add_heat(
        &mut self,
        name: impl Into<String>,
        chamber: usize,
        element: impl HeatElement + 'static,
    ) {
        self.heats.push(HeatConnector {
            name: name.into(),
            chamber,
            element: Box::new(element),
        });
    }
    /// Add a force element on a body.
    pub fn add_force(
        &mut self,
        name: impl Into<String>,
        body: usize,
        element: impl ForceElement + 'static,
    ) {
        self.forces.push(ForceConnector {
            name: name.into(),
            body,
            element: Box::new(element),
        });
    }

    /// Set the pressure ratio above which every nozzle-law element's flow turns linear
    /// (`π_l` of [`flow::nozzle_flow`]; scenarios check it against
    /// [`flow::LAMINAR_RATIO_RANGE`]).
    pub fn set_laminar_ratio(&mut self, ratio: f64) {
        for f in &mut self.flows {
            f.element.set_laminar_ratio(ratio);
        }
    }

    /// Relax the flows of the ports on their linear branch with time constant `tau` \[s\] (see
    /// the `relaxation` module: the stiff pressure equalisation of open ports becomes a
    /// relaxation over `tau`); 0 keeps every flow on its own law. Scenarios check `tau`
    /// against [`PORT_RELAXATION_RANGE`].
    pub fn set_port_relaxation(&mut self, tau: f64) {
        self.port_relaxation = tau;
    }

    /// Check every reference and compute the state layout. Called by the solver.
    pub fn finalize(&mut self) -> Result<(), SimError> {
        // the short-circuit bookkeeping (`assemble`, the relaxation) handles two scavenged
        // exhausts, each short-circuiting a transfer flow of its own
        let scavenged: Vec<(usize, usize)> = self
            .flows
            .iter()
            .enumerate()
            .filter_map(|(f, fc)| fc.scavenging.as_ref().map(|sc| (f, sc.transfer)))
            .collect();
        for (k, &(f, tr)) in scavenged.iter().enumerate() {
            let shared = scavenged[..k].iter().any(|&(_, t)| t == tr);
            if k >= 2 || shared || tr >= self.flows.len() || tr == f {
                return Err(SimError::Parameter(crate::error::ParameterError::new(
                    format!("flow \"{}\"", self.flows[f].name),
                    "scavenging.transfer",
                    tr as f64,
                    "a network has at most two scavenged exhausts, each short-circuiting a \
                     transfer connector of its own (not itself)",
                )));
            }
        }
        let nb = self.bodies.len();
        let bad_body = |el: String, b: usize| SimError::UnknownReference {
            element: el,
            kind: "body".into(),
            name: format!("#{b}"),
        };
        for c in &self.chambers {
            for &(b, _) in &c.volume.terms {
                if b >= nb {
                    return Err(bad_body(format!("chamber \"{}\"", c.name), b));
                }
            }
        }
        for bd in &self.boundaries {
            for &(b, _) in &bd.faces {
                if b >= nb {
                    return Err(bad_body(format!("boundary \"{}\"", bd.name), b));
                }
            }
        }
        for f in &self.forces {
            if f.body >= nb {
                return Err(bad_body(format!("force \"{}\"", f.name), f.body));
            }
        }
        for s in &self.stops {
            if s.body >= nb {
                return Err(bad_body(format!("stop \"{}\"", s.name), s.body));
            }
        }
        for h in &self.heats {
            if h.chamber >= self.chambers.len() {
                return Err(SimError::UnknownReference {
                    element: format!("heat \"{}\"", h.name),
                    kind: "chamber".into(),
                    name: format!("#{}", h.chamber),
                });
            }
        }
        for c in &self.combustions {
            let body = match c.ignition {
                Ignition::SparkAtPosition { body, .. } => Some(body),
                Ignition::Integral(ig) => Some(ig.arm_body),
                Ignition::SparkAt(_) => None,
            };
            if let Some(body) = body {
                if body >= nb {
                    return Err(bad_body(format!("combustion \"{}\"", c.name), body));
                }
            }
            if c.chamber >= self.chambers.len() {
                return Err(SimError::UnknownReference {
                    element: format!("combustion \"{}\"", c.name),
                    kind: "chamber".into(),
                    name: format!("#{}", c.chamber),
                });
            }
        }
        for f in &self.flows {
            for n in [f.a, f.b] {
                let ok = match n {
                    Node::Chamber(i) => i < self.chambers.len(),
                    Node::Boundary(i) => i < self.boundaries.len(),
                };
                if !ok {
                    return Err(SimError::UnknownReference {
                        element: format!("flow \"{}\"", f.name),
                        kind: "node".into(),
                        name: format!("{n:?}"),
                    });
                }
            }
        }
        let ns = self.species.len();
        let mut off = 0;
        let mut l = Layout {
            species: ns,
            ..Default::default()
        };
        for _ in &self.chambers {
            l.chamber.push(off);
            off += ns + 2;
        }
        for _ in &self.bodies {
            l.body.push(off);
            off += 3;
        }
        for _ in &self.flows {
            l.flow.push(off);
            off += 2;
        }
        for _ in &self.forces {
            l.force.push(off);
            off += 1;
        }
        for b in &self.boundaries {
            l.face.push(off);
            off += b.faces.len();
        }
        for _ in &self.chambers {
            l.chamber_work.push(off);
            off += 1;
        }
        for _ in &self.stops {
            l.stop.push(off);
            off += 1;
        }
        for _ in &self.combustions {
            l.burn.push(off);
            off += 1;
        }
        for _ in &self.heats {
            l.heat.push(off);
            off += 1;
        }
        for _ in &self.combustions {
            l.integral.push(off);
            off += 1;
        }
        l.bypass = vec![usize::MAX; self.flows.len()];
        for fc in &self.flows {
            if let Some(sc) = &fc.scavenging {
                if sc.transfer < self.flows.len() && l.bypass[sc.transfer] == usize::MAX {
                    l.bypass[sc.transfer] = off;
                    off += 2;
                }
            }
        }
        l.len = off;
        self.layout = l;
        self.species_gas_constants.clear();
        for c in &self.chambers {
            let mut unit = vec![0.0; ns];
            for k in 0..ns {
                unit[k] = 1.0;
                self.species_gas_constants
                    .push(c.medium.gas_constant(&unit));
                unit[k] = 0.0;
            }
        }
        let mut e = Eval {
            chambers: vec![ChamberEval::default(); self.chambers.len()],
            ports: vec![PortState::default(); self.chambers.len() + self.boundaries.len()],
            x: vec![0.0; nb],
            v: vec![0.0; nb],
            force: vec![0.0; nb],
            element_force: vec![0.0; self.forces.len()],
            mass_flow: vec![0.0; self.flows.len()],
            burn_rate: vec![0.0; self.combustions.len()],
            heat_rate: vec![0.0; self.heats.len()],
            integral_rate: vec![0.0; self.combustions.len()],
            y_out: vec![0.0; ns],
            outflow: None,
            dy_probe: vec![0.0; self.layout.len],
            pcoef: Vec::new(),
            key: (f64::NAN, Vec::new()),
        };
        for (i, c) in self.chambers.iter().enumerate() {
            e.chambers[i].y = vec![0.0; ns];
            e.chambers[i].temperature = c.initial.temperature;
        }
        for (j, b) in self.boundaries.iter().enumerate() {
            let y = &b.state.mass_fractions;
            let pr = b.medium.props(y, b.state.temperature);
            e.ports[self.chambers.len() + j] = PortState {
                p: b.state.pressure,
                t: b.state.temperature,
                r: pr.r,
                gamma: pr.cp / pr.cv,
                h: pr.h,
                rho: b.state.pressure / (pr.r * b.state.temperature),
            };
        }
        *self.scratch.borrow_mut() = e;
        Ok(())
    }

    /// The state layout (valid after [`Network::finalize`]).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Names of every state, in order.
    pub fn state_names(&self) -> Vec<String> {
        let mut n = Vec::with_capacity(self.layout.len);
        for c in &self.chambers {
            for s in self.species.names() {
                n.push(format!("chamber.{}.mass.{}", c.name, s));
            }
            n.push(format!("chamber.{}.internal_energy", c.name));
            n.push(format!("chamber.{}.fresh_mass", c.name));
        }
        for b in &self.bodies {
            n.push(format!("body.{}.position", b.name));
            n.push(format!("body.{}.velocity", b.name));
            n.push(format!("body.{}.drive_work", b.name));
        }
        for f in &self.flows {
            n.push(format!("flow.{}.mass", f.name));
            n.push(format!("flow.{}.energy", f.name));
        }
        for f in &self.forces {
            n.push(format!("force.{}.work", f.name));
        }
        for b in &self.boundaries {
            for &(body, _) in &b.faces {
                n.push(format!(
                    "boundary.{}.face.{}.work",
                    b.name, self.bodies[body].name
                ));
            }
        }
        for c in &self.chambers {
            n.push(format!("chamber.{}.work", c.name));
        }
        for s in &self.stops {
            n.push(format!("stop.{}.loss", s.name));
        }
        for c in &self.combustions {
            n.push(format!("combustion.{}.fuel_burned", c.name));
        }
        for h in &self.heats {
            n.push(format!("heat.{}.heat", h.name));
        }
        for c in &self.combustions {
            n.push(format!("combustion.{}.ignition_integral", c.name));
        }
        for (f, fc) in self.flows.iter().enumerate() {
            if self.layout.bypass.get(f).is_some_and(|&o| o != usize::MAX) {
                n.push(format!("flow.{}.short_circuit.mass", fc.name));
                n.push(format!("flow.{}.short_circuit.energy", fc.name));
            }
        }
        n
    }

    /// The initial state vector and modes.
    pub fn initial_state(&self) -> Result<(Vec<f64>, Modes), SimError> {
        let l = &self.layout;
        let mut y = vec![0.0; l.len];
        let x: Vec<f64> = self.bodies.iter().map(|b| b.x0).collect();
        for (i, c) in self.chambers.iter().enumerate() {
            let v = c.volume.volume(&x);
            if v.is_nan() || v <= 0.0 {
                return Err(SimError::NonPhysical {
                    element: format!("chamber \"{}\"", c.name),
                    time: 0.0,
                    detail: format!("initial volume {v:.4e} m^3 is not positive"),
                });
            }
            let st = &c.initial;
            let pr = c.medium.props(&st.mass_fractions, st.temperature);
            let m = st.pressure * v / (pr.r * st.temperature);
            for k in 0..l.species {
                y[l.chamber[i] + k] = m * st.mass_fractions[k];
            }
            y[l.chamber[i] + l.species] = m * pr.u;
            y[l.chamber[i] + l.species + 1] = m * c.initial_fresh_fraction;
        }
        for (i, b) in self.bodies.iter().enumerate() {
            y[l.body[i]] = b.x0;
            y[l.body[i] + 1] = b.v0;
        }
        let modes = self.starting_modes(&y)?;
        Ok((y, modes))
    }

    /// The modes a run starting from state `y` begins in: nothing ignited; an ignition
    /// integral armed if its body already traps the charge (`x < arm_position`); a free body at
    /// rest on a stop, with the net force pushing into it, held there.
    fn starting_modes(&self, y: &[f64]) -> Result<Modes, SimError> {
        let l = &self.layout;
        let mut modes = Modes {
            latched: vec![None; self.bodies.len()],
            ignited: vec![None; self.combustions.len()],
            armed: vec![false; self.combustions.len()],
        };
        for (k, c) in self.combustions.iter().enumerate() {
            if let Ignition::Integral(ig) = c.ignition {
                // (a state exactly on the port edge, moving to close it, is trapped: the root
                // function is zero at the start, so no crossing would arm it later)
                let (x, v) = (y[l.body[ig.arm_body]], y[l.body[ig.arm_body] + 1]);
                modes.armed[k] = x < ig.arm_position || (x == ig.arm_position && v < 0.0);
            }
        }
        self.eval(0.0, y, &modes, None)?;
        let force = self.scratch.borrow().force.clone();
        for (s, stop) in self.stops.iter().enumerate() {
            let b = stop.body;
            if self.bodies[b].motion.is_none()
                && (y[l.body[b]] - stop.position).abs() <= 1e-12 * (1.0 + stop.position.abs())
                && y[l.body[b] + 1] == 0.0
                && force[b] * stop.side.away() <= LATCH_EPS
            {
                modes.latched[b] = Some(s);
            }
        }
        Ok(modes)
    }

    /// Whether state `i` (in [`Network::state_names`] order) is part of the physical state (a
    /// chamber's species masses, internal energy and fresh-charge mass; a body's position and
    /// velocity) rather than an accounting state (works, heats, flows, the ignition integral),
    /// which a run starts from zero.
    pub fn is_physical_state(&self, i: usize) -> bool {
        let l = &self.layout;
        let per_chamber = l.species + 2;
        l.chamber.iter().any(|&o| i >= o && i < o + per_chamber)
            || l.body.iter().any(|&o| i == o || i == o + 1)
    }

    /// The physical state at a point of a run, by name ([`Network::state_names`]; see
    /// [`Network::is_physical_state`]), for [`Network::restart_state`].
    pub fn physical_state(&self, y: &[f64]) -> std::collections::BTreeMap<String, f64> {
        self.state_names()
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| self.is_physical_state(i))
            .map(|(i, n)| (n, y[i]))
            .collect()
    }

    /// Whether a physical state given by name (as [`Network::physical_state`] writes it) names
    /// exactly this network's physical state: [`RestartError::Mismatch`] with the names it
    /// lacks, those this network does not have, and the full list, otherwise. The first check
    /// of [`Network::restart_state`]; a check of the values that sums over names (a chamber's
    /// gas) is only meaningful after it.
    pub fn restart_names(
        &self,
        values: &std::collections::BTreeMap<String, f64>,
    ) -> Result<(), RestartError> {
        let wanted: Vec<String> = self
            .state_names()
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| self.is_physical_state(i))
            .map(|(_, n)| n)
            .collect();
        let missing: Vec<String> = wanted
            .iter()
            .filter(|n| !values.contains_key(*n))
            .cloned()
            .collect();
        let unknown: Vec<String> = values
            .keys()
            .filter(|k| !wanted.contains(k))
            .cloned()
            .collect();
        if missing.is_empty() && unknown.is_empty() {
            return Ok(());
        }
        Err(RestartError::Mismatch {
            missing,
            unknown,
            expected: wanted,
        })
    }

    /// A starting state and its modes from a physical state given by name (as
    /// [`Network::physical_state`] writes it): the accounting states start from zero and the
    /// modes follow from the state, as at the documented start. Refuses a state that names
    /// a state this network does not have, lacks one it has, or that the models cannot
    /// evaluate (a non-positive chamber mass or volume, a temperature outside the gas data).
    pub fn restart_state(
        &self,
        values: &std::collections::BTreeMap<String, f64>,
    ) -> Result<(Vec<f64>, Modes), RestartError> {
        self.restart_names(values)?;
        let names = self.state_names();
        let wanted: Vec<(usize, &String)> = names
            .iter()
            .enumerate()
            .filter(|&(i, _)| self.is_physical_state(i))
            .collect();
        let mut y = vec![0.0; self.layout.len];
        for &(i, n) in &wanted {
            y[i] = values[n];
        }
        for stop in &self.stops {
            let b = stop.body;
            let o = self.layout.body[b];
            let (x, v) = (y[o], y[o + 1]);
            // on the stop (or through it) and moving into it: the impact would be missed (its
            // root function starts at zero), and the body would pass through the stop
            if (x - stop.position) * stop.side.away() <= 0.0 && v * stop.side.away() < 0.0 {
                return Err(RestartError::OnStop {
                    body: self.bodies[b].name.clone(),
                    stop: stop.name.clone(),
                    position: x,
                    velocity: v,
                });
            }
        }
        let modes = self.starting_modes(&y).map_err(RestartError::State)?;
        {
            let e = self.scratch.borrow();
            for (c, ce) in self.chambers.iter().zip(&e.chambers) {
                if ce.pressure > RESTART_MAX_PRESSURE {
                    return Err(RestartError::Pressure {
                        chamber: c.name.clone(),
                        pressure: ce.pressure,
                    });
                }
            }
        }
        Ok((y, modes))
    }

    /// Evaluate the gas of chamber `i` alone at state `y` into `ce`: mass, mass fractions,
    /// volume, temperature, pressure and properties (not `dvdt`). `ce`'s previous temperature
    /// and properties give the Newton guess (the chamber's initial temperature for a fresh
    /// `ChamberEval`). Much cheaper than [`Network::eval`] when only one chamber's state is
    /// wanted, as in post-processing; the same values to round-off.
    pub fn chamber_state(
        &self,
        i: usize,
        t: f64,
        y: &[f64],
        ce: &mut ChamberEval,
    ) -> Result<(), SimError> {
        if ce.y.len() != self.layout.species {
            ce.y = vec![0.0; self.layout.species];
        }
        if ce.temperature.is_nan() || ce.temperature <= 0.0 {
            ce.temperature = self.chambers[i].initial.temperature;
        }
        self.chamber_gas(i, t, y, ce)
    }

    /// The gas part of [`Network::chamber_state`] (`ce.y` has one entry per species).
    fn chamber_gas(
        &self,
        i: usize,
        t: f64,
        y: &[f64],
        ce: &mut ChamberEval,
    ) -> Result<(), SimError> {
        let l = &self.layout;
        let ns = l.species;
        let c = &self.chambers[i];
        let o = l.chamber[i];
        let masses = &y[o..o + ns];
        let m: f64 = masses.iter().sum();
        let el = || format!("chamber \"{}\"", c.name);
        // (`!(0 < m < ∞)`: NaN, non-positive or infinite; two comparisons, where the three
        // classifications compile to some twenty integer instructions)
        if !(m > 0.0 && m < f64::INFINITY) {
            return Err(SimError::NonPhysical {
                element: el(),
                time: t,
                detail: format!("gas mass {m:.4e} kg is not positive"),
            });
        }
        let inv_m = 1.0 / m;
        for (yk, &mk) in ce.y.iter_mut().zip(masses) {
            *yk = (mk * inv_m).max(0.0);
        }
        // V = V0 + Σ a_b x_b, with the positions read from the state
        let vol = c
            .volume
            .terms
            .iter()
            .fold(c.volume.v0, |v, &(b, a)| v + a * y[l.body[b]]);
        if vol.is_nan() || vol <= 0.0 {
            return Err(SimError::NonPhysical {
                element: el(),
                time: t,
                detail: format!(
                    "volume {vol:.4e} m^3 is not positive (a body went through its head)"
                ),
            });
        }
        let u = y[o + ns] * inv_m;
        // Newton guess: one step from the previous evaluation, `T + (u − u_prev)/cv_prev`
        // (the medium's solve is exact whatever the guess; a good one saves iterations).
        let prev = &ce.props;
        let guess = if prev.cv > 0.0 {
            let g = ce.temperature + (u - prev.u) / prev.cv;
            if g.is_finite() && g > 0.5 * ce.temperature && g < 2.0 * ce.temperature {
                g
            } else {
                ce.temperature
            }
        } else {
            ce.temperature
        };
        let (temp, pr) = c
            .medium
            .temperature_and_props_from_u(&ce.y, u, guess)
            .map_err(|err| SimError::Gas {
                element: el(),
                time: t,
                message: err.to_string(),
            })?;
        ce.mass = m;
        ce.volume = vol;
        ce.temperature = temp;
        ce.pressure = m * pr.r * temp / vol;
        ce.props = pr;
        Ok(())
    }

    /// Evaluate derived quantities and, if `dy` is given, the time derivatives.
    ///
    /// Returns an error for a state the models cannot evaluate (a non-positive mass or volume,
    /// a temperature outside the gas data).
    pub fn eval(
        &self,
        t: f64,
        y: &[f64],
        modes: &Modes,
        dy: Option<&mut [f64]>,
    ) -> Result<(), SimError> {
        let l = &self.layout;
        let ns = l.species;
        let mut guard = self.scratch.borrow_mut();
        let e = &mut *guard;
        e.key.0 = f64::NAN;
        e.outflow = None;
        for (i, &o) in l.body.iter().enumerate() {
            e.x[i] = y[o];
            e.v[i] = y[o + 1];
        }
        for (i, c) in self.chambers.iter().enumerate() {
            let ce = &mut e.chambers[i];
            self.chamber_gas(i, t, y, ce)?;
            ce.dvdt = c.volume.rate(&e.v);
            let pr = ce.props;
            let (m, vol, temp) = (ce.mass, ce.volume, ce.temperature);
            e.ports[i] = PortState {
                p: ce.pressure,
                t: temp,
                r: pr.r,
                gamma: pr.cp / pr.cv,
                h: pr.h,
                rho: m / vol,
            };
        }
        let nc = self.chambers.len();
        let port = |n: Node| match n {
            Node::Chamber(i) => i,
            Node::Boundary(j) => nc + j,
        };
        {
            let kin = Kinematics { x: &e.x, v: &e.v };
            for (f, fc) in self.flows.iter().enumerate() {
                e.mass_flow[f] =
                    fc.element
                        .mass_flow(&e.ports[port(fc.a)], &e.ports[port(fc.b)], &kin);
            }
        }
        for b in 0..self.bodies.len() {
            e.force[b] = 0.0;
        }
        for (i, c) in self.chambers.iter().enumerate() {
            let p = e.chambers[i].pressure;
            for &(b, a) in &c.volume.terms {
                e.force[b] += p * a;
            }
        }
        for bd in &self.boundaries {
            for &(b, a) in &bd.faces {
                e.force[b] += bd.state.pressure * a;
            }
        }
        {
            let ports = Ports {
                states: &e.ports,
                n_chambers: nc,
            };
            for (k, fc) in self.forces.iter().enumerate() {
                let f = fc.element.force(e.x[fc.body], e.v[fc.body], &ports);
                e.element_force[k] = f;
                e.force[fc.body] += f;
            }
        }
        for (k, cm) in self.combustions.iter().enumerate() {
            e.burn_rate[k] = match modes.ignited[k] {
                Some((t0, _)) if cm.wiebe.duration > 0.0 => {
                    let o = l.chamber[cm.chamber];
                    cm.burnable(&y[o..o + ns]) * cm.wiebe.hazard(t - t0)
                }
                _ => 0.0,
            };
            e.integral_rate[k] = match cm.ignition {
                Ignition::Integral(ig) if modes.armed[k] && modes.ignited[k].is_none() => {
                    let ce = &e.chambers[cm.chamber];
                    let rho = ce.mass / ce.volume;
                    let c_fuel = rho * ce.y[cm.fuel] / self.species.get(cm.fuel).molar_mass;
                    let c_o2 = rho * ce.y[cm.oxygen] / self.species.get(cm.oxygen).molar_mass;
                    ig.integrand(ce.temperature, c_fuel, c_o2)
                }
                _ => 0.0,
            };
        }
        for (k, hc) in self.heats.iter().enumerate() {
            let burning = self
                .combustions
                .iter()
                .zip(&modes.ignited)
                .any(|(c, ig)| c.chamber == hc.chamber && ig.is_some());
            e.heat_rate[k] = hc.element.heat_rate(&e.chambers[hc.chamber], burning);
        }
        let mut relaxed = false;
        if self.port_relaxation > 0.0 {
            relaxed = self.relax_port_flows(e, t, y, modes);
        }
        e.key.0 = t;
        if e.key.1.len() == y.len() {
            e.key.1.copy_from_slice(y);
        } else {
            e.key.1 = y.to_vec();
        }
        let Some(dy) = dy else {
            return Ok(());
        };
        if relaxed {
            // the relaxation carried its own assembly on to the relaxed flows
            dy.copy_from_slice(&e.dy_probe);
        } else {
            self.assemble(e, t, y, modes, dy);
        }
        Ok(())
    }

    /// The gas connector `f` carries when its flow is `md` (its sign picks the upstream side):
    /// specific enthalpy [J/kg], fresh-charge share [-] and where its mass fractions are (a
    /// scavenged exhaust outflow is blended into `e.y_out`, once per evaluation: `e.outflow`
    /// keeps it for the evaluation's further calls, which must come with the same `y`).
    fn carried(&self, e: &mut Eval, y: &[f64], f: usize, md: f64) -> Carried {
        let l = &self.layout;
        let ns = l.species;
        let nc = self.chambers.len();
        let fc = &self.flows[f];
        let up = if md >= 0.0 { fc.a } else { fc.b };
        let up_port = match up {
            Node::Chamber(i) => i,
            Node::Boundary(j) => nc + j,
        };
        if let (Some(sc), Node::Chamber(i), true) = (&fc.scavenging, fc.a, md > 0.0) {
            // exhaust outflow of a scavenged cylinder
            if let Some((fo, h, fresh)) = e.outflow {
                if fo == f {
                    return Carried {
                        h,
                        fresh,
                        source: Source::Outflow,
                    };
                }
            }
            let ce = &e.chambers[i];
            let o = l.chamber[i];
            let m_fresh = y[o + ns + 1].clamp(0.0, ce.mass);
            let purity = m_fresh / ce.mass;
            let f_out = ((1.0 - sc.displacement) * purity + sc.displacement * purity.powi(8))
                .clamp(0.0, 1.0);
            let m_stale = ce.mass - m_fresh;
            let inv_stale = 1.0 / m_stale;
            let mut norm = 0.0;
            for k in 0..ns {
                let stale = if m_stale > 1e-12 * ce.mass {
                    ((y[o + k] - m_fresh * sc.fresh_composition[k]) * inv_stale).max(0.0)
                } else {
                    sc.fresh_composition[k]
                };
                e.y_out[k] = f_out * sc.fresh_composition[k] + (1.0 - f_out) * stale;
                norm += e.y_out[k];
            }
            let inv_norm = 1.0 / norm;
            for k in 0..ns {
                e.y_out[k] *= inv_norm;
            }
            // h = Σ Y_k h_k(T) of the outflow, as one mixture evaluation
            let h = self.chambers[i].medium.props(&e.y_out, ce.temperature).h;
            e.outflow = Some((f, h, f_out));
            return Carried {
                h,
                fresh: f_out,
                source: Source::Outflow,
            };
        }
        let h = e.ports[up_port].h;
        match up {
            Node::Chamber(i) => {
                let ce = &e.chambers[i];
                Carried {
                    h,
                    fresh: (y[l.chamber[i] + ns + 1] / ce.mass).clamp(0.0, 1.0),
                    source: Source::Chamber(i),
                }
            }
            Node::Boundary(j) => Carried {
                h,
                fresh: self.boundaries[j].fresh,
                source: Source::Boundary(j),
            },
        }
    }

    /// The mass fractions of a [`Carried`] gas.
    fn carried_fractions<'a>(&'a self, e: &'a Eval, source: Source) -> &'a [f64] {
        match source {
            Source::Outflow => &e.y_out,
            Source::Chamber(i) => &e.chambers[i].y,
            Source::Boundary(j) => &self.boundaries[j].state.mass_fractions,
        }
    }

    /// The derivatives from the evaluated quantities in `e`.
    fn assemble(&self, e: &mut Eval, t: f64, y: &[f64], modes: &Modes, dy: &mut [f64]) {
        let l = &self.layout;
        let ns = l.species;
        dy.fill(0.0);
        // short-circuit bypasses: (transfer connector, destination, fraction)
        let mut bypass: [(usize, Node, f64); 2] = [(usize::MAX, Node::Chamber(0), 0.0); 2];
        let mut nb_used = 0;
        for (f, fc) in self.flows.iter().enumerate() {
            if let Some(sc) = &fc.scavenging {
                let m_tr = e.mass_flow[sc.transfer];
                let m_ex = e.mass_flow[f];
                if nb_used < 2 && m_tr > 0.0 && m_ex > 0.0 {
                    bypass[nb_used] =
                        (sc.transfer, fc.b, sc.short_circuit * (m_ex / m_tr).min(1.0));
                    nb_used += 1;
                }
            }
        }
        for (f, fc) in self.flows.iter().enumerate() {
            let md = e.mass_flow[f];
            if md == 0.0 {
                // a closed element carries nothing (its accumulators stay at the zero above)
                continue;
            }
            let carried = self.carried(e, y, f, md);
            let (h_up, fresh_up) = (carried.h, carried.fresh);
            let y_up = self.carried_fractions(e, carried.source);
            // md > 0: leaves a, enters b (less any short-circuited share, which goes on to the
            // bypass destination).
            let by = bypass[..nb_used]
                .iter()
                .find(|b| b.0 == f)
                .map(|b| (b.1, b.2));
            let share_b = by.map_or(1.0, |(_, frac)| 1.0 - frac);
            let mut targets = [(fc.a, -1.0), (fc.b, share_b), (fc.b, 0.0)];
            if let Some((dest, frac)) = by {
                targets[2] = (dest, frac);
            }
            for (node, sign) in targets {
                if sign == 0.0 {
                    continue;
                }
                if let Node::Chamber(i) = node {
                    add_gas(&mut dy[l.chamber[i]..], sign * md, y_up, h_up, fresh_up);
                }
            }
            dy[l.flow[f]] = md;
            dy[l.flow[f] + 1] = md * h_up;
            if let Some((_, frac)) = by {
                let ob = l.bypass[f];
                dy[ob] = frac * md;
                dy[ob + 1] = frac * md * h_up;
            }
        }
        for (i, ce) in e.chambers.iter().enumerate() {
            let o = l.chamber[i];
            dy[o + ns] -= ce.pressure * ce.dvdt;
            dy[l.chamber_work[i]] = ce.pressure * ce.dvdt;
        }
        for (k, hc) in self.heats.iter().enumerate() {
            let q = e.heat_rate[k];
            dy[l.chamber[hc.chamber] + ns] += q;
            dy[l.heat[k]] = q;
        }
        for (k, cm) in self.combustions.iter().enumerate() {
            let rate = e.burn_rate[k];
            if rate != 0.0 {
                let o = l.chamber[cm.chamber];
                for s in 0..ns {
                    dy[o + s] += cm.coefficients[s] * rate;
                }
                dy[o + ns] += cm.heat_release_adjust * rate;
            }
            dy[l.burn[k]] = rate;
            dy[l.integral[k]] = e.integral_rate[k];
        }
        for (b, body) in self.bodies.iter().enumerate() {
            let o = l.body[b];
            if let Some(m) = body.motion {
                // follow the prescribed motion; the drive supplies m a − F
                let (_, _, acc) = m.at(t);
                dy[o] = e.v[b];
                dy[o + 1] = acc;
                dy[o + 2] = (body.mass * acc - e.force[b]) * e.v[b];
            } else if modes.latched[b].is_some() {
                dy[o] = 0.0;
                dy[o + 1] = 0.0;
            } else {
                dy[o] = e.v[b];
                dy[o + 1] = e.force[b] / body.mass;
            }
        }
        let moving = |b: usize| {
            if modes.latched[b].is_some() {
                0.0
            } else {
                e.v[b]
            }
        };
        for (k, fc) in self.forces.iter().enumerate() {
            dy[l.force[k]] = e.element_force[k] * moving(fc.body);
        }
        for (j, bd) in self.boundaries.iter().enumerate() {
            for (q, &(b, a)) in bd.faces.iter().enumerate() {
                dy[l.face[j] + q] = bd.state.pressure * a * moving(b);
            }
        }
    }

    /// Right-hand side for the integrator: like [`Network::eval`] but never fails; a state the
    /// models cannot evaluate gets a huge derivative so the trial step is rejected, and the
    /// error is returned for the driver to report if the integrator cannot avoid it.
    pub fn rhs(&self, t: f64, y: &[f64], modes: &Modes, dy: &mut [f64]) -> Option<SimError> {
        match self.eval(t, y, modes, Some(dy)) {
            Ok(()) => {
                if all_finite(dy) {
                    None
                } else {
                    dy.fill(REJECT);
                    Some(SimError::NonPhysical {
                        element: "network".into(),
                        time: t,
                        detail: "a derivative is not finite".into(),
                    })
                }
            }
            Err(err) => {
                dy.fill(REJECT);
                Some(err)
            }
        }
    }

    /// Forget the temperatures the last evaluation left as Newton guesses, so that the next
    /// [`Network::eval`] starts from each chamber's initial temperature, and the flow
    /// elements' kept guesses (the gap leakage's previous root). The solves are exact to about
    /// 1e-12 whatever the guess, but their last bits depend on it: post-processing that must
    /// give the same figures however the record was evaluated before (a cycle analysed during
    /// the run and again afterwards) calls this first.
    pub fn reset_guesses(&self) {
        let mut e = self.scratch.borrow_mut();
        for (ce, c) in e.chambers.iter_mut().zip(&self.chambers) {
            ce.temperature = c.initial.temperature;
            ce.props = Props::default();
        }
        e.key.0 = f64::NAN;
        for fc in &self.flows {
            fc.element.reset_guess();
        }
    }

    /// A read-only view of the last evaluation.
    pub fn last_eval(&self) -> std::cell::Ref<'_, Eval> {
        self.scratch.borrow()
    }

    /// Number of root functions.
    pub fn n_roots(&self) -> usize {
        self.stops.len() + 2 * self.combustions.len() + self.observers.len()
    }

    /// Root functions: events happen where one changes sign.
    pub fn roots(&self, t: f64, y: &[f64], modes: &Modes, g: &mut [f64]) {
        let l = &self.layout;
        // Only a pressure observer or a held body (its unlatch root is the net force) needs the
        // gas evaluated; the other roots are read off the state. The integrator usually asks
        // for the roots at a state it has just evaluated (the last stage of a step), and the
        // derived quantities the roots need do not depend on the modes, so that evaluation is
        // reused; the root finder's interpolated states mostly need no evaluation at all.
        let needs_eval = modes.latched.iter().any(Option::is_some)
            || self
                .observers
                .iter()
                .any(|o| matches!(o, Observer::ChamberPressure { .. }));
        let cached = !needs_eval || {
            let e = self.scratch.borrow();
            e.key.0 == t && e.key.1 == y
        };
        let ok = cached || self.eval(t, y, modes, None).is_ok();
        let e = self.scratch.borrow();
        let mut i = 0;
        for (s, stop) in self.stops.iter().enumerate() {
            let b = stop.body;
            g[i] = match modes.latched[b] {
                Some(h) if h == s => e.force[b] * stop.side.away() - LATCH_EPS,
                Some(_) => 1.0,
                None => (y[l.body[b]] - stop.position) * stop.side.away(),
            };
            i += 1;
        }
        for (k, cm) in self.combustions.iter().enumerate() {
            g[i] = match (modes.ignited[k], cm.ignition) {
                (None, Ignition::SparkAt(ts)) => t - ts,
                (None, Ignition::SparkAtPosition { body, position }) => y[l.body[body]] - position,
                (None, Ignition::Integral(ig)) if modes.armed[k] => y[l.integral[k]] - ig.threshold,
                _ => 1.0,
            };
            i += 1;
        }
        for cm in &self.combustions {
            g[i] = match cm.ignition {
                Ignition::Integral(ig) => y[l.body[ig.arm_body]] - ig.arm_position,
                _ => 1.0,
            };
            i += 1;
        }
        for o in &self.observers {
            g[i] = match o {
                Observer::ChamberPressure { chamber, level, .. } => {
                    if ok {
                        e.chambers[*chamber].pressure - level
                    } else {
                        1.0
                    }
                }
                Observer::TurningPoint { body, .. } => {
                    if modes.latched[*body].is_some() {
                        1.0
                    } else {
                        y[l.body[*body] + 1]
                    }
                }
            };
            i += 1;
        }
        // Keep the finite roots (the stop and time roots need no gas evaluation); neutralise
        // any that a failed evaluation or a non-finite state made unusable.
        for v in g.iter_mut() {
            if !v.is_finite() {
                *v = 1.0;
            }
        }
    }

    /// The longest step that still resolves the burns in progress at `t` \[s\]: the shortest
    /// Wiebe duration among the combustions that have ignited and not yet finished burning; `None` when none is burning. An explicit step longer than a burn can step over
    /// it whole: every stage then falls before its start (where the Wiebe rate `∝ s^m` is zero)
    /// or after its end, the error estimate sees nothing, and the fuel never burns (a 10 µs burn
    /// of the HCCI engine, or a 0.1 ms one of the compressor sparked at its start, did exactly
    /// that). The solver caps its step at this after an ignition and at a run's start, so that
    /// the step's stages fall inside the burn, where the error control then resolves it (the
    /// whole duration, not less, so that the presets' own steps, already shorter, are left as
    /// they were: a quarter of it moved every figure of tian2009 by up to 2.5e-4).
    pub fn burn_step_limit(&self, t: f64, modes: &Modes) -> Option<f64> {
        self.combustions
            .iter()
            .zip(&modes.ignited)
            .filter_map(|(cm, ig)| {
                let (t_ign, _) = (*ig)?;
                let d = cm.wiebe.duration;
                (d > 0.0 && t < t_ign + d).then_some(d)
            })
            .min_by(f64::total_cmp)
    }

    /// The stops whose held body the net force now pulls off them. An event that changes the
    /// state (an instantaneous burn's pressure jump at the spark) can leave a release root
    /// already past zero, where the root finder, which looks for a sign change within a step,
    /// never sees it: the compressor's piston then stayed on its magnets however hard the
    /// burned charge pushed. The solver releases these at once (through [`Self::handle_event`]).
    pub fn releases_due(&self, t: f64, y: &[f64], modes: &Modes) -> Result<Vec<usize>, SimError> {
        if modes.latched.iter().all(Option::is_none) {
            return Ok(Vec::new());
        }
        self.eval(t, y, modes, None)?;
        let e = self.scratch.borrow();
        Ok(self
            .stops
            .iter()
            .enumerate()
            .filter(|(s, stop)| {
                modes.latched[stop.body] == Some(*s)
                    && e.force[stop.body] * stop.side.away() - LATCH_EPS > 0.0
            })
            .map(|(s, _)| s)
            .collect())
    }

    /// Handle root `idx` at time `t`: reset the state and modes as the event requires.
    pub fn handle_event(
        &self,
        idx: usize,
        t: f64,
        y: &mut [f64],
        modes: &mut Modes,
    ) -> Result<EventRecord, SimError> {
        let l = &self.layout;
        let ns = l.species;
        let nstop = self.stops.len();
        let ncomb = self.combustions.len();
        if idx < nstop {
            let stop = &self.stops[idx];
            let b = stop.body;
            let o = l.body[b];
            let mass = self.bodies[b].mass;
            if modes.latched[b] == Some(idx) {
                modes.latched[b] = None;
                return Ok(EventRecord::new(t, &stop.name, EventKind::Release, 0.0));
            }
            let v = y[o + 1];
            if v * stop.side.away() >= 0.0 {
                return Ok(EventRecord::new(t, &stop.name, EventKind::Ignored, v));
            }
            // Reset onto the stop, a hair on the free side: the stop's root function is then
            // strictly positive as the rebound starts, so a rebound that comes back within one
            // integration step is still seen as a sign change (a root function exactly zero
            // after the reset hides it, and the body sinks through the stop). The offset,
            // 1e-12 of (1 mm + |position|), is far below any tolerance of the state.
            y[o] = stop.position + stop.side.away() * 1e-12 * (1e-3 + stop.position.abs());
            let mut v_new = -stop.restitution * v;
            let mut kind = EventKind::Impact;
            if v_new.abs() <= stop.latch_speed {
                self.eval(t, y, modes, None)?;
                let f = self.scratch.borrow().force[b];
                v_new = 0.0;
                if f * stop.side.away() <= LATCH_EPS {
                    modes.latched[b] = Some(idx);
                    kind = EventKind::Latch;
                }
            }
            y[o + 1] = v_new;
            y[l.stop[idx]] += 0.5 * mass * (v * v - v_new * v_new);
            return Ok(EventRecord::new(t, &stop.name, kind, v));
        }
        if idx < nstop + ncomb {
            let k = idx - nstop;
            let cm = &self.combustions[k];
            let o = l.chamber[cm.chamber];
            let burnable = cm.burnable(&y[o..o + ns]);
            modes.ignited[k] = Some((t, burnable));
            modes.armed[k] = false;
            // the charge is no longer fresh once it burns
            y[o + ns + 1] = 0.0;
            if cm.wiebe.duration == 0.0 {
                for s in 0..ns {
                    y[o + s] += cm.coefficients[s] * burnable;
                    y[o + s] = y[o + s].max(0.0);
                }
                y[o + ns] += cm.heat_release_adjust * burnable;
                y[l.burn[k]] += burnable;
            }
            return Ok(EventRecord::new(t, &cm.name, EventKind::Ignition, burnable));
        }
        if idx < nstop + 2 * ncomb {
            let k = idx - nstop - ncomb;
            let cm = &self.combustions[k];
            let Ignition::Integral(ig) = cm.ignition else {
                return Ok(EventRecord::new(t, &cm.name, EventKind::Ignored, 0.0));
            };
            let v = y[l.body[ig.arm_body] + 1];
            if v < 0.0 {
                // the port closes: the charge is trapped, a new ignition integral starts
                modes.armed[k] = true;
                y[l.integral[k]] = 0.0;
                let fired_before = modes.ignited[k].is_some();
                modes.ignited[k] = None;
                return Ok(EventRecord::new(
                    t,
                    &cm.name,
                    EventKind::Trapped,
                    if fired_before { 1.0 } else { 0.0 },
                ));
            }
            // the port opens: the cycle ends (value 1 if the charge ignited, 0 for a misfire)
            let fired = modes.ignited[k].is_some();
            modes.armed[k] = false;
            modes.ignited[k] = None;
            y[l.integral[k]] = 0.0;
            return Ok(EventRecord::new(
                t,
                &cm.name,
                EventKind::Opened,
                if fired { 1.0 } else { 0.0 },
            ));
        }
        let obs = &self.observers[idx - nstop - 2 * ncomb];
        Ok(match obs {
            Observer::ChamberPressure { name, level, .. } => {
                EventRecord::new(t, name, EventKind::Crossing, *level)
            }
            Observer::TurningPoint { name, .. } => {
                EventRecord::new(t, name, EventKind::TurningPoint, 0.0)
            }
        })
    }

    /// Ignite every combustion model whose spark time is at or before `t0` (called at start).
    pub fn ignite_due(
        &self,
        t0: f64,
        y: &mut [f64],
        modes: &mut Modes,
    ) -> Result<Vec<EventRecord>, SimError> {
        let mut out = Vec::new();
        for (k, cm) in self.combustions.iter().enumerate() {
            let due = match cm.ignition {
                Ignition::SparkAt(ts) => ts <= t0,
                Ignition::SparkAtPosition { .. } | Ignition::Integral(_) => false,
            };
            if modes.ignited[k].is_none() && due {
                out.push(self.handle_event(self.stops.len() + k, t0, y, modes)?);
            }
        }
        Ok(out)
    }

    /// The mechanical and thermal energy stored in the system \[J\]: `Σ U + Σ ½ m v² + Σ E_pot`.
    pub fn stored_energy(&self, y: &[f64]) -> EnergyParts {
        let l = &self.layout;
        let mut p = EnergyParts::default();
        for (i, _) in self.chambers.iter().enumerate() {
            p.internal += y[l.chamber[i] + l.species];
        }
        for (b, body) in self.bodies.iter().enumerate() {
            let v = y[l.body[b] + 1];
            p.kinetic += 0.5 * body.mass * v * v;
        }
        for fc in &self.forces {
            if let Some(e) = fc.element.potential(y[l.body[fc.body]]) {
                p.potential += e;
            }
        }
        p
    }

    /// Energy that crossed the system boundary up to this state \[J\], by kind.
    pub fn boundary_energy(&self, y: &[f64]) -> BoundaryEnergy {
        let l = &self.layout;
        let mut be = BoundaryEnergy::default();
        for (f, fc) in self.flows.iter().enumerate() {
            let e = y[l.flow[f] + 1];
            let (by_m, by_e) = self.bypassed(f, y);
            if matches!(fc.a, Node::Boundary(_)) {
                be.flow_in += e;
            }
            if matches!(fc.b, Node::Boundary(_)) {
                be.flow_in -= e - by_e;
            }
            let _ = by_m;
            if let Some(dest) = self.bypass_destination(f) {
                if matches!(dest, Node::Boundary(_)) {
                    be.flow_in -= by_e;
                }
            }
        }
        for (j, bd) in self.boundaries.iter().enumerate() {
            for q in 0..bd.faces.len() {
                be.face_work += y[l.face[j] + q];
            }
        }
        for &o in &l.body {
            be.face_work += y[o + 2];
        }
        for (k, fc) in self.forces.iter().enumerate() {
            if fc.element.potential(0.0).is_none() {
                be.dissipated -= y[l.force[k]];
            }
        }
        for s in 0..self.stops.len() {
            be.impact += y[l.stop[s]];
        }
        for &o in &l.heat {
            be.heat_in += y[o];
        }
        for (k, cm) in self.combustions.iter().enumerate() {
            be.heat_in += cm.heat_release_adjust * y[l.burn[k]];
        }
        be
    }

    /// Total gas mass in the chambers \[kg\] and the net mass that entered from boundaries \[kg\].
    pub fn mass_account(&self, y: &[f64]) -> (f64, f64) {
        let l = &self.layout;
        let mut m = 0.0;
        for i in 0..self.chambers.len() {
            m += y[l.chamber[i]..l.chamber[i] + l.species]
                .iter()
                .sum::<f64>();
        }
        let mut inflow = 0.0;
        for (f, fc) in self.flows.iter().enumerate() {
            let dm = y[l.flow[f]];
            let (by_m, _) = self.bypassed(f, y);
            if matches!(fc.a, Node::Boundary(_)) {
                inflow += dm;
            }
            if matches!(fc.b, Node::Boundary(_)) {
                inflow -= dm - by_m;
            }
            if let Some(dest) = self.bypass_destination(f) {
                if matches!(dest, Node::Boundary(_)) {
                    inflow -= by_m;
                }
            }
        }
        (m, inflow)
    }

    /// Mass [kg] and energy [J] connector `f` has short-circuited past its downstream side.
    fn bypassed(&self, f: usize, y: &[f64]) -> (f64, f64) {
        match self.layout.bypass.get(f) {
            Some(&o) if o != usize::MAX => (y[o], y[o + 1]),
            _ => (0.0, 0.0),
        }
    }

    /// Where connector `f`'s short-circuited share goes.
    fn bypass_destination(&self, f: usize) -> Option<Node> {
        self.flows
            .iter()
            .find(|fc| fc.scavenging.as_ref().is_some_and(|s| s.transfer == f))
            .map(|fc| fc.b)
    }
}

/// Stored energy by kind \[J\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyParts {
    /// `Σ U` of the chambers (formation-inclusive).
    pub internal: f64,
    /// `Σ ½ m v²`.
    pub kinetic: f64,
    /// Potential energy of springs and magnets.
    pub potential: f64,
}

impl EnergyParts {
    /// Sum.
    pub fn total(&self) -> f64 {
        self.internal + self.kinetic + self.potential
    }
}

/// Energy across the system boundary \[J\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoundaryEnergy {
    /// Enthalpy that flowed in from boundaries (net).
    pub flow_in: f64,
    /// Work done on the bodies by boundary pressures (the atmosphere on the piston's back) and
    /// by the drives of bodies with a prescribed motion.
    pub face_work: f64,
    /// Energy dissipated by friction, net of the work of other non-conservative forces such as
    /// the gas force on a reed (positive for a loss).
    pub dissipated: f64,
    /// Kinetic energy lost in impacts (positive).
    pub impact: f64,
    /// Heat into the gas from the walls (negative for a loss), plus any heating-value
    /// adjustment of a surrogate fuel.
    pub heat_in: f64,
}

impl BoundaryEnergy {
    /// Net energy input: inflows and work in, minus losses.
    pub fn net_input(&self) -> f64 {
        self.flow_in + self.face_work - self.dissipated - self.impact + self.heat_in
    }
    /// Sum of magnitudes, the scale of the energy residual.
    pub fn magnitude(&self) -> f64 {
        self.flow_in.abs()
            + self.face_work.abs()
            + self.dissipated.abs()
            + self.impact.abs()
            + self.heat_in.abs()
    }
}

/// What kind of event happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// A body hit a stop and rebounded.
    Impact,
    /// A body hit a stop and is held there.
    Latch,
    /// A held body was released.
    Release,
    /// A root that needed no action (a body leaving a stop).
    Ignored,
    /// Combustion started.
    Ignition,
    /// A pressure crossed a level.
    Crossing,
    /// A body's velocity crossed zero.
    TurningPoint,
    /// A port closed and trapped the charge (value: 1 if the previous cycle had fired).
    Trapped,
    /// A port opened and ended the cycle (value: 1 if the charge ignited, 0 for a misfire).
    Opened,
}

/// One event of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EventRecord {
    /// Time \[s\].
    pub time: f64,
    /// Element name.
    pub element: String,
    /// Kind.
    pub kind: EventKind,
    /// A value: impact speed [m/s], fuel mass ignited \[kg\], or crossing level \[Pa\].
    pub value: f64,
}

impl EventRecord {
    fn new(time: f64, element: &str, kind: EventKind, value: f64) -> Self {
        Self {
            time,
            element: element.to_string(),
            kind,
            value,
        }
    }
}

/// Why a given state cannot start a run ([`Network::restart_state`]).
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    /// The names do not match this network's physical state.
    #[error("{}{}{} (this engine's state: {})",
        if missing.is_empty() { String::new() } else { format!("lacks {}", missing.join(", ")) },
        if missing.is_empty() || unknown.is_empty() { "" } else { "; " },
        if unknown.is_empty() { String::new() } else { format!("names states this engine does not have: {}", unknown.join(", ")) },
        expected.join(", "))]
    Mismatch {
        /// States this network has that the given state lacks.
        missing: Vec<String>,
        /// Names the given state has that this network does not.
        unknown: Vec<String>,
        /// Every name this network's physical state has.
        expected: Vec<String>,
    },
    /// The models cannot evaluate the state.
    #[error("{0}")]
    State(SimError),
    /// A body on one of its stops (or past it) moving into it.
    #[error("body \"{body}\" is at or past its stop \"{stop}\" ({position:e} m) and moving into it ({velocity:e} m/s); a state to start from lies inside the stops, or on one moving away from it or at rest")]
    OnStop {
        /// The body.
        body: String,
        /// The stop.
        stop: String,
        /// Its position \[m\].
        position: f64,
        /// Its velocity \[m/s\].
        velocity: f64,
    },
    /// A chamber's gas at a pressure no engine of this kind holds.
    #[error("chamber \"{chamber}\" would start at {pressure:.4e} Pa, above the {} MPa the gas models are for (its masses are too large for its volume)", RESTART_MAX_PRESSURE * 1e-6)]
    Pressure {
        /// The chamber.
        chamber: String,
        /// Its pressure \[Pa\].
        pressure: f64,
    },
}

/// The highest chamber pressure a restart state may start at \[Pa\]: the limit every scenario
/// pressure is held to (the gases are ideal).
pub const RESTART_MAX_PRESSURE: f64 = 100e6;

/// Add `w` times the gas `(Y, h, fresh)` to a chamber's rows, `rows = dy[o..]` from the
/// chamber's offset `o`: `w Y_k` to its species masses [kg/s], `w h` to its energy \[W\] and
/// `w fresh` to its fresh charge [kg/s] (`w` the flow into it [kg/s]). One pass over slices, so
/// that the species loop runs without bounds checks (and vectorises); the same products as
/// indexing `dy[o + k]`.
#[inline]
fn add_gas(rows: &mut [f64], w: f64, y: &[f64], h: f64, fresh: f64) {
    let ns = y.len();
    let (species, rest) = rows.split_at_mut(ns);
    for (d, &yk) in species.iter_mut().zip(y) {
        *d += w * yk;
    }
    rest[0] += w * h;
    rest[1] += w * fresh;
}

/// Whether every value is finite, without a branch per element (this runs after every
/// right-hand-side evaluation; `Iterator::all` with `f64::is_finite` costs several instructions
/// per element). `x · 0` is ±0 for a finite `x` and NaN for an infinity or a NaN, so a sum of
/// those products is zero exactly when every value is finite; four independent sums let the
/// compiler keep them in two vector registers (about 1.5 instructions per element, against four
/// for an OR of the exponent fields' all-ones tests, which baseline x86-64 cannot vectorise).
#[inline]
fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    for &x in chunks.remainder() {
        acc[0] += x * 0.0;
    }
    for c in chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) == 0.0
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    #[test]
    fn all_finite_refuses_exactly_the_infinities_and_nans() {
        assert!(all_finite(&[]));
        assert!(all_finite(&[
            0.0,
            -0.0,
            1.0,
            -1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324
        ]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            let mut v = vec![1.0; 61];
            v[37] = bad;
            assert!(!all_finite(&v), "{bad} passed");
            assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()));
        }
    }
}
