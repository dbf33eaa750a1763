//! Ports uncovered by a piston (two-stroke exhaust and transfer ports).
//!
//! A rectangular port of width `w` and height `h` in the cylinder wall is uncovered by the
//! piston crown once the piston passes its edge `x_open` (moving towards larger `x`, i.e.
//! towards bottom dead centre): open area `A(x) = w · clamp(x − x_open, 0, h)` \[m²\]. The flow is
//! the compressible nozzle of [`super::flow::nozzle_flow`] through `Cd·A(x)`, in either
//! direction (blow-down, scavenging, back-flow).

use crate::error::{positive, within, ParameterError};

use super::chamber::{Kinematics, PortState};
use super::flow::{reversible_flow, FlowElement, DEFAULT_LAMINAR_RATIO};

/// A piston-uncovered port.
#[derive(Clone, Debug, PartialEq)]
pub struct UncoveredPort {
    /// Index of the body whose crown uncovers the port.
    pub body: usize,
    /// Position of the port's edge \[m\]: the port starts to open when `x > open_position`.
    pub open_position: f64,
    /// Port width (total of all windows) \[m\].
    pub width: f64,
    /// Port height \[m\].
    pub height: f64,
    /// Discharge coefficient [-].
    pub discharge_coefficient: f64,
    /// Pressure ratio where the nozzle law turns linear [-].
    pub laminar_ratio: f64,
}

impl UncoveredPort {
    /// Validate and build.
    pub fn new(
        name: &str,
        body: usize,
        open_position: f64,
        width: f64,
        height: f64,
        discharge_coefficient: f64,
    ) -> Result<Self, ParameterError> {
        let el = format!("port \"{name}\"");
        positive(&el, "width", width)?;
        positive(&el, "height", height)?;
        within(
            &el,
            "discharge_coefficient",
            discharge_coefficient,
            1e-6,
            1.0,
        )?;
        if !open_position.is_finite() {
            return Err(ParameterError::new(
                el,
                "open_position",
                open_position,
                "it must be finite",
            ));
        }
        Ok(Self {
            body,
            open_position,
            width,
            height,
            discharge_coefficient,
            laminar_ratio: DEFAULT_LAMINAR_RATIO,
        })
    }

    /// Uncovered geometric area \[m²\] at piston position `x` \[m\].
    #[inline]
    pub fn area(&self, x: f64) -> f64 {
        self.width * (x - self.open_position).clamp(0.0, self.height)
    }
}

impl FlowElement for UncoveredPort {
    fn mass_flow(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64 {
        reversible_flow(self.effective_area(a, b, k), a, b, self.laminar_ratio)
    }
    fn effective_area(&self, _a: &PortState, _b: &PortState, k: &Kinematics) -> f64 {
        self.discharge_coefficient * self.area(k.x[self.body])
    }
    fn set_laminar_ratio(&mut self, ratio: f64) {
        self.laminar_ratio = ratio;
    }
    fn linear_conductance(&self, a: &PortState, b: &PortState, k: &Kinematics) -> Option<f64> {
        super::flow::linear_branch_conductance(
            self.effective_area(a, b, k),
            a,
            b,
            self.laminar_ratio,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn port_area_grows_linearly_then_saturates() {
        let p = UncoveredPort::new("exhaust", 0, 5e-3, 4e-3, 2e-3, 0.7).unwrap();
        assert_eq!(p.area(4e-3), 0.0);
        assert!((p.area(6e-3) - 4e-6).abs() < 1e-18);
        assert!((p.area(9e-3) - 8e-6).abs() < 1e-18);
    }
}
