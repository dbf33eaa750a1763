//! The reed valve of a crankcase-scavenged two-stroke (Hinds & Blair 1978; Fleck, Cartwright &
//! Thornhill 1997; Tian et al. 2009), models.md §6.
//!
//! The cantilever reed is reduced to its first mode: a tip body of mass `m_eq = k_eq/ω₁²` on a
//! spring `k_eq = 3 E I / L³` (`I = b h³/12`) with damping `c_eq = 2 ζ √(k_eq m_eq)`, between the
//! seat (`x = 0`) and the retainer (end stops). The gas pushes it with the force fitted by Tian
//! et al. to FLUENT results (`x` in mm, `ΔP = |P_intake − P_crankcase|`):
//! inflow `F = (0.332 x + 0.213) A_reed ΔP` (opening), back-flow `F = −(0.899 x + 0.2134) A_reed ΔP`.
//! The flow passes the tip curtain and the two side gaps:
//! `A_eff = Cd · min(A_port, x·w_port + 2·(x/2)·l_port)`.

use crate::error::{non_negative, positive, within, ParameterError};

use super::chamber::{Kinematics, PortState, Ports};
use super::flow::{signed_area_flow, FlowElement, DEFAULT_LAMINAR_RATIO};
use super::force::ForceElement;
use super::Node;

/// `(β₁L)²` of a clamped-free beam's first mode.
pub const BETA1L_SQ: f64 = 3.5160;

/// First-mode equivalent of a rectangular cantilever reed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReedBeam {
    /// Free length `L` \[m\].
    pub length: f64,
    /// Width `b` \[m\].
    pub width: f64,
    /// Thickness `h` \[m\].
    pub thickness: f64,
    /// Young's modulus `E` \[Pa\].
    pub youngs_modulus: f64,
    /// Density `ρ_r` [kg/m³].
    pub density: f64,
}

impl ReedBeam {
    /// Validate.
    pub fn new(
        length: f64,
        width: f64,
        thickness: f64,
        youngs_modulus: f64,
        density: f64,
    ) -> Result<Self, ParameterError> {
        for (p, v) in [
            ("length", length),
            ("width", width),
            ("thickness", thickness),
            ("youngs_modulus", youngs_modulus),
            ("density", density),
        ] {
            positive("reed", p, v)?;
        }
        Ok(Self {
            length,
            width,
            thickness,
            youngs_modulus,
            density,
        })
    }
    /// Tip stiffness `k_eq = 3 E I / L³` [N/m].
    pub fn stiffness(&self) -> f64 {
        let i = self.width * self.thickness.powi(3) / 12.0;
        3.0 * self.youngs_modulus * i / self.length.powi(3)
    }
    /// First natural frequency `ω₁ = (β₁L)² √(E I/(ρ b h L⁴))` [rad/s].
    pub fn omega1(&self) -> f64 {
        let i = self.width * self.thickness.powi(3) / 12.0;
        BETA1L_SQ
            * (self.youngs_modulus * i
                / (self.density * self.width * self.thickness * self.length.powi(4)))
            .sqrt()
    }
    /// Equivalent tip mass `m_eq = k_eq/ω₁²` (= 0.2427 of the reed mass) \[kg\].
    pub fn equivalent_mass(&self) -> f64 {
        self.stiffness() / self.omega1().powi(2)
    }
    /// Face area `A_reed = L b` \[m²\].
    pub fn area(&self) -> f64 {
        self.length * self.width
    }
}

/// Tian et al.'s pressure-force fit on the reed, between the intake (upstream) and the
/// crankcase (downstream).
#[derive(Clone, Debug, PartialEq)]
pub struct ReedPressureForce {
    /// Intake side.
    pub intake: Node,
    /// Crankcase side.
    pub crankcase: Node,
    /// Reed face area \[m²\].
    pub reed_area: f64,
    /// Inflow fit: slope [1/m] and intercept [-] (Tian: 332 /m, 0.213).
    pub inflow: (f64, f64),
    /// Back-flow fit: slope [1/m] and intercept [-] (Tian: 899 /m, 0.2134).
    pub backflow: (f64, f64),
}

impl ReedPressureForce {
    /// The published fit.
    pub fn tian(intake: Node, crankcase: Node, reed_area: f64) -> Self {
        Self {
            intake,
            crankcase,
            reed_area,
            inflow: (332.0, 0.213),
            backflow: (899.0, 0.2134),
        }
    }
}

impl ForceElement for ReedPressureForce {
    fn force(&self, x: f64, _v: f64, p: &Ports) -> f64 {
        let dp = p.of(self.intake).p - p.of(self.crankcase).p;
        // The fits are linear in the lift and continue below the seat (x < 0), where only a
        // trial stage before the seat's impact event ever goes; see [`ReedFlow::area_at`].
        let lift = x;
        if dp >= 0.0 {
            (self.inflow.0 * lift + self.inflow.1) * self.reed_area * dp
        } else {
            (self.backflow.0 * lift + self.backflow.1) * self.reed_area * dp
        }
    }
    fn potential(&self, _x: f64) -> Option<f64> {
        None
    }
}

/// Flow through a reed opened to lift `x` of its tip body.
#[derive(Clone, Debug, PartialEq)]
pub struct ReedFlow {
    /// Index of the reed tip body.
    pub body: usize,
    /// Port area under the reed \[m²\].
    pub port_area: f64,
    /// Port width (the tip curtain) \[m\].
    pub port_width: f64,
    /// Port length (each side gap) \[m\].
    pub port_length: f64,
    /// Discharge coefficient [-].
    pub discharge_coefficient: f64,
    /// Pressure ratio where the nozzle law turns linear [-].
    pub laminar_ratio: f64,
}

impl ReedFlow {
    /// Validate and build.
    pub fn new(
        body: usize,
        port_width: f64,
        port_length: f64,
        discharge_coefficient: f64,
    ) -> Result<Self, ParameterError> {
        positive("reed port", "width", port_width)?;
        positive("reed port", "length", port_length)?;
        within(
            "reed port",
            "discharge_coefficient",
            discharge_coefficient,
            1e-6,
            1.0,
        )?;
        Ok(Self {
            body,
            port_area: port_width * port_length,
            port_width,
            port_length,
            discharge_coefficient,
            laminar_ratio: DEFAULT_LAMINAR_RATIO,
        })
    }

    /// Effective area at lift `x` \[m²\].
    ///
    /// Below the seat (`x < 0`) the area continues linearly and turns negative, and the flow
    /// with it ([`signed_area_flow`]). No accepted state lies there: the seat is an end stop
    /// whose impact event moves the state back onto the seat. Only a trial stage of the step
    /// that crosses it does, and clipping the area at zero would put a kink inside that step
    /// (measured on `tian2009`: 3 % more evaluations, 246 more rejected steps in a run).
    pub fn area_at(&self, x: f64) -> f64 {
        self.discharge_coefficient
            * self
                .port_area
                .min(x * self.port_width + x * self.port_length)
    }
}

impl FlowElement for ReedFlow {
    fn mass_flow(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64 {
        signed_area_flow(self.area_at(k.x[self.body]), a, b, self.laminar_ratio)
    }
    fn effective_area(&self, _a: &PortState, _b: &PortState, k: &Kinematics) -> f64 {
        self.area_at(k.x[self.body]).max(0.0)
    }
    fn set_laminar_ratio(&mut self, ratio: f64) {
        self.laminar_ratio = ratio;
    }
}

/// Check a damping ratio.
pub fn damping_ratio(z: f64) -> Result<f64, ParameterError> {
    non_negative("reed", "damping_ratio", z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steel_reed_example_of_models_md() {
        // models.md §6: steel reed 8 × 6 × 0.1 mm: k_eq = 586 N/m, f₁ = 1274 Hz, m_eq = 9.1 mg
        // (3 digits quoted, so 0.5 %); m_eq/m_reed = 3/3.516² = 0.2427.
        let r = ReedBeam::new(8e-3, 6e-3, 0.1e-3, 200e9, 7850.0).unwrap();
        assert!(
            (r.stiffness() / 586.0 - 1.0).abs() < 5e-3,
            "{}",
            r.stiffness()
        );
        let f1 = r.omega1() / (2.0 * std::f64::consts::PI);
        assert!((f1 / 1274.0 - 1.0).abs() < 5e-3, "{f1}");
        assert!((r.equivalent_mass() / 9.1e-6 - 1.0).abs() < 5e-3);
        let m_reed = 7850.0 * 8e-3 * 6e-3 * 0.1e-3;
        assert!((r.equivalent_mass() / m_reed - 0.2427).abs() < 1e-4);
    }

    #[test]
    fn reed_force_is_continuous_at_zero_lift_and_opens_on_inflow() {
        let f = ReedPressureForce::tian(Node::Boundary(0), Node::Chamber(0), 48e-6);
        let crank = PortState {
            p: 0.9e5,
            ..Default::default()
        };
        let intake = PortState {
            p: 1.0e5,
            ..Default::default()
        };
        let states = [crank, intake];
        let p = Ports {
            states: &states,
            n_chambers: 1,
        };
        let open = f.force(0.0, 0.0, &p);
        assert!((open - 0.213 * 48e-6 * 1e4).abs() < 1e-12);
        let states = [intake, crank];
        let p = Ports {
            states: &states,
            n_chambers: 1,
        };
        assert!(f.force(1e-4, 0.0, &p) < 0.0);
    }

    /// Through the seat (lift 0) the flow is smooth: the area and the flow are odd and linear in
    /// the lift there (the continuation below the seat that only a trial stage sees), so the
    /// centred second difference of the flow across the seat vanishes to round-off, where the
    /// old clip at zero left a kink of the flow's full slope.
    #[test]
    fn reed_flow_continues_smoothly_below_its_seat() {
        let r = ReedFlow::new(0, 4e-3, 5e-3, 0.7).unwrap();
        let a = PortState {
            p: 1.0e5,
            t: 300.0,
            r: 287.0,
            gamma: 1.4,
            ..Default::default()
        };
        let b = PortState { p: 0.9e5, ..a };
        let flow = |x: f64| {
            let xs = [x];
            let k = Kinematics { x: &xs, v: &[0.0] };
            r.mass_flow(&a, &b, &k)
        };
        let h = 1e-6;
        let (m_lo, m_0, m_hi) = (flow(-h), flow(0.0), flow(h));
        assert_eq!(m_0, 0.0);
        assert!(m_hi > 0.0);
        assert!((m_lo + m_hi).abs() <= 1e-12 * m_hi, "{m_lo} {m_hi}");
        assert!((m_hi - 2.0 * m_0 + m_lo).abs() <= 1e-12 * m_hi);
        // output never shows a negative area
        let k = Kinematics {
            x: &[-h],
            v: &[0.0],
        };
        assert_eq!(r.effective_area(&a, &b, &k), 0.0);
    }
}
