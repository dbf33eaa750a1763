//! Bodies (mass, position, velocity) and the end stops that limit their travel.

use crate::error::{positive, within, ParameterError};

/// A rigid body moving along one axis: the free piston, a valve tip.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name, used in output columns (`body.<name>.position`).
    pub name: String,
    /// Mass \[kg\].
    pub mass: f64,
    /// Initial position \[m\].
    pub x0: f64,
    /// Initial velocity [m/s].
    pub v0: f64,
    /// A prescribed motion (a motored engine), or `None` for a free body.
    pub motion: Option<Motion>,
}

/// A prescribed motion: the body follows it whatever the forces, and the work the drive must
/// supply is booked in the energy audit (as an input across the boundary).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// `x(t) = centre − amplitude cos(2π f t + phase)`: a sinusoid starting (phase 0) at
    /// `centre − amplitude`.
    Sinusoid {
        /// Mean position \[m\].
        centre: f64,
        /// Half the stroke \[m\].
        amplitude: f64,
        /// Frequency \[Hz\].
        frequency: f64,
        /// Phase \[rad\].
        phase: f64,
    },
}

impl Motion {
    /// Position \[m\], velocity [m/s] and acceleration [m/s²] at time `t` \[s\].
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Motion::Sinusoid {
                centre,
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                let th = w * t + phase;
                (
                    centre - amplitude * th.cos(),
                    amplitude * w * th.sin(),
                    amplitude * w * w * th.cos(),
                )
            }
        }
    }
}

impl Body {
    /// Validate and build (`mass > 0`, finite initial state).
    pub fn new(
        name: impl Into<String>,
        mass: f64,
        x0: f64,
        v0: f64,
    ) -> Result<Self, ParameterError> {
        let name = name.into();
        let el = format!("body \"{name}\"");
        positive(&el, "mass", mass)?;
        for (p, v) in [("initial_position", x0), ("initial_velocity", v0)] {
            if !v.is_finite() {
                return Err(ParameterError::new(&el, p, v, "it must be finite"));
            }
        }
        Ok(Self {
            name,
            mass,
            x0,
            v0,
            motion: None,
        })
    }

    /// A body that follows a prescribed motion from `t = 0`.
    pub fn driven(
        name: impl Into<String>,
        mass: f64,
        motion: Motion,
    ) -> Result<Self, ParameterError> {
        let (x0, v0, _) = motion.at(0.0);
        let mut b = Self::new(name, mass, x0, v0)?;
        b.motion = Some(motion);
        Ok(b)
    }
}

/// Which side of its range a stop limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopSide {
    /// The body may not go below the stop position.
    Lower,
    /// The body may not go above the stop position.
    Upper,
}

impl StopSide {
    /// `+1` for a lower stop (pushing away means positive force), `−1` for an upper one.
    pub fn away(&self) -> f64 {
        match self {
            StopSide::Lower => 1.0,
            StopSide::Upper => -1.0,
        }
    }
}

/// An end stop, handled as an event: when the body reaches it moving towards it, the velocity is
/// reset to `−e v` (coefficient of restitution `e`). When the rebound speed is below
/// `latch_speed` (always for `e = 0`), the body is held at the stop until the net force pulls it
/// away. The kinetic energy lost, `½ m v² (1 − e²)`, is booked in the audit.
#[derive(Clone, Debug, PartialEq)]
pub struct EndStop {
    /// Name.
    pub name: String,
    /// Index of the body.
    pub body: usize,
    /// Position \[m\].
    pub position: f64,
    /// Side.
    pub side: StopSide,
    /// Coefficient of restitution [-], 0 to 1.
    pub restitution: f64,
    /// Rebound speed below which the body is held [m/s].
    pub latch_speed: f64,
}

impl EndStop {
    /// Validate and build.
    pub fn new(
        name: impl Into<String>,
        body: usize,
        position: f64,
        side: StopSide,
        restitution: f64,
        latch_speed: f64,
    ) -> Result<Self, ParameterError> {
        let name = name.into();
        let el = format!("end stop \"{name}\"");
        within(&el, "restitution", restitution, 0.0, 1.0)?;
        if !position.is_finite() {
            return Err(ParameterError::new(
                &el,
                "position",
                position,
                "it must be finite",
            ));
        }
        if !(latch_speed.is_finite() && latch_speed >= 0.0) {
            return Err(ParameterError::new(
                &el,
                "latch_speed",
                latch_speed,
                "it must be zero or greater",
            ));
        }
        Ok(Self {
            name,
            body,
            position,
            side,
            restitution,
            latch_speed,
        })
    }
}

/// Validate a positive mass quickly (used by builders).
pub fn check_mass(name: &str, m: f64) -> Result<f64, ParameterError> {
    positive(&format!("body \"{name}\""), "mass", m)
}
