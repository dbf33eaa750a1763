//! Force elements acting on a body \[N\], positive towards increasing `x`.
//!
//! A conservative element reports its potential energy so that the energy audit can close;
//! a dissipative one reports none and its work is booked as a loss.

use crate::error::{non_negative, positive, ParameterError};

use super::chamber::Ports;

/// A force element acting on one body.
pub trait ForceElement: Send + Sync + std::fmt::Debug {
    /// Force on the body \[N\] at position `x` \[m\] and velocity `v` [m/s]; `p` gives the node
    /// pressures for elements driven by gas (a reed valve).
    fn force(&self, x: f64, v: f64, p: &Ports) -> f64;
    /// Potential energy \[J\] for a conservative element (`F = −dE/dx`), `None` for a dissipative one.
    fn potential(&self, x: f64) -> Option<f64>;
}

/// A linear spring to ground with preload: `F = −k (x − x_free)`, `E = ½ k (x − x_free)²`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSpring {
    /// Stiffness `k` [N/m].
    pub stiffness: f64,
    /// Position at which the spring is relaxed \[m\]; a preload `F0` at `x = 0` is `x_free = F0/k`.
    pub free_position: f64,
}

impl LinearSpring {
    /// Validate and build (`k ≥ 0`).
    pub fn new(name: &str, stiffness: f64, free_position: f64) -> Result<Self, ParameterError> {
        let el = format!("spring \"{name}\"");
        non_negative(&el, "stiffness", stiffness)?;
        if !free_position.is_finite() {
            return Err(ParameterError::new(
                el,
                "free_position",
                free_position,
                "it must be finite",
            ));
        }
        Ok(Self {
            stiffness,
            free_position,
        })
    }
}

impl ForceElement for LinearSpring {
    #[inline]
    fn force(&self, x: f64, _v: f64, _p: &Ports) -> f64 {
        -self.stiffness * (x - self.free_position)
    }
    fn potential(&self, x: f64) -> Option<f64> {
        let d = x - self.free_position;
        Some(0.5 * self.stiffness * d * d)
    }
}

/// A permanent-magnet latch that attracts the body towards its contact position `x_m`:
///
/// `|F| = F_hold / (1 + d/d0)²`, `d = |x − x_m|`, directed towards `x_m`, with the potential
/// `E = −F_hold d0 / (1 + d/d0)`. The force–distance profile of a magnet pair across a gap falls
/// off roughly with the square of the gap; `F_hold` is the break-away force in contact and `d0`
/// the gap at which the force has dropped to a quarter. Riofrio & Barth use magnets to hold the
/// piston against the injection pressure and to catch it at the end of the stroke.
#[derive(Clone, Debug, PartialEq)]
pub struct Magnet {
    /// Contact position \[m\].
    pub position: f64,
    /// Holding (break-away) force in contact \[N\].
    pub hold_force: f64,
    /// Decay length `d0` \[m\].
    pub decay_length: f64,
}

impl Magnet {
    /// Validate and build.
    pub fn new(
        name: &str,
        position: f64,
        hold_force: f64,
        decay_length: f64,
    ) -> Result<Self, ParameterError> {
        let el = format!("magnet \"{name}\"");
        non_negative(&el, "hold_force", hold_force)?;
        positive(&el, "decay_length", decay_length)?;
        Ok(Self {
            position,
            hold_force,
            decay_length,
        })
    }
}

impl ForceElement for Magnet {
    #[inline]
    fn force(&self, x: f64, _v: f64, _p: &Ports) -> f64 {
        let d = x - self.position;
        let s = 1.0 + d.abs() / self.decay_length;
        -d.signum() * self.hold_force / (s * s)
    }
    fn potential(&self, x: f64) -> Option<f64> {
        let d = (x - self.position).abs();
        Some(-self.hold_force * self.decay_length / (1.0 + d / self.decay_length))
    }
}

/// Viscous friction `F = −c v`.
#[derive(Clone, Debug, PartialEq)]
pub struct ViscousDamper {
    /// Damping coefficient `c` [N s/m].
    pub coefficient: f64,
}

impl ForceElement for ViscousDamper {
    #[inline]
    fn force(&self, _x: f64, v: f64, _p: &Ports) -> f64 {
        -self.coefficient * v
    }
    fn potential(&self, _x: f64) -> Option<f64> {
        None
    }
}

/// Coulomb (dry) friction, smoothed: `F = −F_c tanh(v / v_s)`.
///
/// The smoothing speed `v_s` [m/s] replaces the discontinuity at `v = 0` so the integrator can
/// step through it; it should be small against the piston speeds of interest.
#[derive(Clone, Debug, PartialEq)]
pub struct CoulombFriction {
    /// Friction force magnitude `F_c` \[N\].
    pub force: f64,
    /// Smoothing speed `v_s` [m/s].
    pub smoothing_speed: f64,
}

impl CoulombFriction {
    /// Validate and build.
    pub fn new(name: &str, force: f64, smoothing_speed: f64) -> Result<Self, ParameterError> {
        let el = format!("friction \"{name}\"");
        non_negative(&el, "force", force)?;
        positive(&el, "smoothing_speed", smoothing_speed)?;
        Ok(Self {
            force,
            smoothing_speed,
        })
    }
}

impl ForceElement for CoulombFriction {
    #[inline]
    fn force(&self, _x: f64, v: f64, _p: &Ports) -> f64 {
        -self.force * (v / self.smoothing_speed).tanh()
    }
    fn potential(&self, _x: f64) -> Option<f64> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `F = −dE/dx` by central differences for the conservative elements. The step 1e-7 m gives a
    /// truncation error ~1e-14 relative, so 1e-6 leaves room for rounding.
    #[test]
    fn conservative_forces_are_minus_the_gradient_of_their_potential() {
        let elems: Vec<Box<dyn ForceElement>> = vec![
            Box::new(LinearSpring::new("s", 1800.0, 0.003).unwrap()),
            Box::new(Magnet::new("m", 0.1, 40.0, 0.001).unwrap()),
        ];
        for e in &elems {
            for &x in &[0.0, 0.05, 0.0995, 0.1005, 0.2] {
                let h = 1e-7;
                let fd = -(e.potential(x + h).unwrap() - e.potential(x - h).unwrap()) / (2.0 * h);
                let f = e.force(x, 0.0, &Ports::NONE);
                assert!(
                    (fd - f).abs() <= 1e-6 * f.abs().max(1.0),
                    "{e:?} x={x}: {fd} vs {f}"
                );
            }
        }
    }

    #[test]
    fn magnet_pulls_towards_contact_and_holds_with_its_hold_force() {
        let m = Magnet::new("m", 0.0, 40.0, 0.001).unwrap();
        assert!(
            m.force(0.002, 0.0, &Ports::NONE) < 0.0 && m.force(-0.002, 0.0, &Ports::NONE) > 0.0
        );
        // at d = d0 the force is a quarter of the holding force
        assert!((m.force(0.001, 0.0, &Ports::NONE) + 10.0).abs() < 1e-12);
        assert!(Magnet::new("m", 0.0, 40.0, 0.0).is_err());
    }
}
