//! Gas nodes: chambers (variable mass and volume) and boundaries (atmosphere, held reservoirs).
//!
//! A chamber owns its gas: the mass of every species and the internal energy `U` \[J\]
//! (formation-inclusive, so combustion conserves `U` and raises the temperature). Its volume is a
//! law of body positions, `V = V0 + Σ a_i x_i` \[m³\], as in Modelica's `SweptVolume`; the pressure
//! force on body `i` follows from virtual work, `F_i = p ∂V/∂x_i = p a_i` \[N\], so the coupling
//! between gas and piston conserves energy by construction.

use std::sync::Arc;

use freepiston_gas::Medium;

use crate::error::{non_negative, positive, ParameterError};

/// Volume of a chamber as an affine law of body positions: `V = v0 + Σ coefficient·x_body`.
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeLaw {
    /// Volume when every body is at `x = 0` \[m³\].
    pub v0: f64,
    /// `(body index, ∂V/∂x [m²])` pairs. A positive coefficient means the chamber grows as the
    /// body moves towards positive `x`.
    pub terms: Vec<(usize, f64)>,
}

impl VolumeLaw {
    /// A fixed volume \[m³\].
    pub fn fixed(v: f64) -> Self {
        Self {
            v0: v,
            terms: Vec::new(),
        }
    }

    /// Volume \[m³\] at body positions `x` \[m\].
    #[inline]
    pub fn volume(&self, x: &[f64]) -> f64 {
        self.terms.iter().fold(self.v0, |v, &(b, a)| v + a * x[b])
    }

    /// Rate of change of the volume [m³/s] at body velocities `v` [m/s].
    #[inline]
    pub fn rate(&self, v: &[f64]) -> f64 {
        self.terms.iter().fold(0.0, |s, &(b, a)| s + a * v[b])
    }
}

/// The thermodynamic state of a gas node.
#[derive(Clone, Debug, PartialEq)]
pub struct GasState {
    /// Pressure \[Pa\].
    pub pressure: f64,
    /// Temperature \[K\].
    pub temperature: f64,
    /// Mass fractions over the network's species set [-].
    pub mass_fractions: Vec<f64>,
}

/// A control volume with variable mass, volume and composition.
#[derive(Clone, Debug)]
pub struct Chamber {
    /// Name, used in output columns (`chamber.<name>.pressure`).
    pub name: String,
    /// Gas model.
    pub medium: Arc<dyn Medium>,
    /// Volume law.
    pub volume: VolumeLaw,
    /// Initial state.
    pub initial: GasState,
    /// Share of the initial gas that counts as fresh charge (for scavenging bookkeeping) [-].
    pub initial_fresh_fraction: f64,
}

impl Chamber {
    /// Create a chamber, validating the initial state.
    pub fn new(
        name: impl Into<String>,
        medium: Arc<dyn Medium>,
        volume: VolumeLaw,
        initial: GasState,
    ) -> Result<Self, ParameterError> {
        let name = name.into();
        let el = format!("chamber \"{name}\"");
        positive(&el, "pressure", initial.pressure)?;
        positive(&el, "temperature", initial.temperature)?;
        check_fractions(&el, &initial.mass_fractions, medium.species_set().len())?;
        if !volume.v0.is_finite() || volume.terms.iter().any(|t| !t.1.is_finite()) {
            return Err(ParameterError::new(
                &el,
                "volume",
                volume.v0,
                "the volume law must have finite coefficients",
            ));
        }
        Ok(Self {
            name,
            medium,
            volume,
            initial,
            initial_fresh_fraction: 0.0,
        })
    }
}

/// A gas node whose state is held fixed: the atmosphere, or a reservoir held at a set pressure.
///
/// Boundaries can also act on bodies through faces: a face of area coefficient `a` \[m²\] pushes
/// body `i` with `p a` \[N\]; its work is booked as an energy input in the audit.
#[derive(Clone, Debug)]
pub struct Boundary {
    /// Name.
    pub name: String,
    /// Gas model.
    pub medium: Arc<dyn Medium>,
    /// The held state.
    pub state: GasState,
    /// `(body index, area coefficient [m²])` pairs.
    pub faces: Vec<(usize, f64)>,
    /// Share of the gas drawn from it that counts as fresh charge (1 for a carburettor, 0 for
    /// the atmosphere) [-].
    pub fresh: f64,
}

impl Boundary {
    /// Create a boundary, validating the state.
    pub fn new(
        name: impl Into<String>,
        medium: Arc<dyn Medium>,
        state: GasState,
        faces: Vec<(usize, f64)>,
    ) -> Result<Self, ParameterError> {
        let name = name.into();
        let el = format!("boundary \"{name}\"");
        positive(&el, "pressure", state.pressure)?;
        positive(&el, "temperature", state.temperature)?;
        check_fractions(&el, &state.mass_fractions, medium.species_set().len())?;
        Ok(Self {
            name,
            medium,
            state,
            faces,
            fresh: 0.0,
        })
    }
}

fn check_fractions(el: &str, y: &[f64], n: usize) -> Result<(), ParameterError> {
    if y.len() != n {
        return Err(ParameterError::new(
            el,
            "mass_fractions",
            y.len() as f64,
            format!("one mass fraction per species ({n})"),
        ));
    }
    for &v in y {
        non_negative(el, "mass_fraction", v)?;
    }
    let s: f64 = y.iter().sum();
    if (s - 1.0).abs() > 1e-9 {
        return Err(ParameterError::new(
            el,
            "mass_fractions",
            s,
            "mass fractions must sum to 1",
        ));
    }
    Ok(())
}

/// What a flow element sees of one side: the gas state of a node at this instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortState {
    /// Pressure \[Pa\].
    pub p: f64,
    /// Temperature \[K\].
    pub t: f64,
    /// Specific gas constant [J/(kg K)].
    pub r: f64,
    /// Ratio of specific heats [-].
    pub gamma: f64,
    /// Specific enthalpy, formation-inclusive [J/kg].
    pub h: f64,
    /// Density [kg/m³].
    pub rho: f64,
}

/// Positions and velocities of every body, for elements that depend on the motion (ports
/// uncovered by a piston, a reed's lift, the piston speed in a leakage gap).
#[derive(Clone, Copy, Debug)]
pub struct Kinematics<'a> {
    /// Body positions \[m\].
    pub x: &'a [f64],
    /// Body velocities [m/s].
    pub v: &'a [f64],
}

impl Kinematics<'_> {
    /// No bodies (for tests of elements that do not use them).
    pub const NONE: Kinematics<'static> = Kinematics { x: &[], v: &[] };
}

/// The port states of every node (chambers first, then boundaries), for elements that depend
/// on pressures (the gas force on a reed).
#[derive(Clone, Copy, Debug)]
pub struct Ports<'a> {
    /// States.
    pub states: &'a [PortState],
    /// Number of chambers (boundary `j` is at `n_chambers + j`).
    pub n_chambers: usize,
}

impl Ports<'_> {
    /// No nodes.
    pub const NONE: Ports<'static> = Ports {
        states: &[],
        n_chambers: 0,
    };

    /// The state of a node.
    pub fn of(&self, n: super::Node) -> &PortState {
        match n {
            super::Node::Chamber(i) => &self.states[i],
            super::Node::Boundary(j) => &self.states[self.n_chambers + j],
        }
    }
}
