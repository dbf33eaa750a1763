//! Flow connectors: elements that return a mass flow [kg/s] from the states of their two sides.
//!
//! Sign convention: a positive flow goes from side `a` to side `b`. The enthalpy carried is that
//! of the upstream gas, `ṁ h_up` \[W\] (models.md §7).

use crate::error::{non_negative, positive, within, ParameterError};

use super::chamber::{Kinematics, PortState};

/// A flow element between two gas nodes.
pub trait FlowElement: Send + Sync + std::fmt::Debug {
    /// Mass flow from `a` to `b` [kg/s], negative when the gas flows from `b` to `a`.
    /// `k` gives the body positions and velocities for elements that depend on the motion.
    fn mass_flow(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64;
    /// Effective flow area `Cd·A` \[m²\] at this instant (for output); zero when closed.
    fn effective_area(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64;
    /// Set the pressure ratio above which the element's nozzle law turns linear (see
    /// [`nozzle_flow`]); elements without that law ignore it.
    fn set_laminar_ratio(&mut self, _ratio: f64) {}
    /// The conductance `G = dṁ/dΔp` [kg/(s·Pa)] if the element's law is on its linear branch
    /// at these states, else `None`. An element that returns it lets the network relax its
    /// flow there (see [`super::Network::set_port_relaxation`]); the default, `None`, keeps the
    /// law as it is.
    fn linear_conductance(&self, _a: &PortState, _b: &PortState, _k: &Kinematics) -> Option<f64> {
        None
    }
    /// Forget any starting guess kept from the last evaluation (an iteration's previous root),
    /// so that the next evaluation is a function of its state alone; the default keeps none.
    fn reset_guess(&self) {}
}

/// The conductance of the linear branch of [`nozzle_flow`] through `cda` \[m²\] between `a` and
/// `b`, if their pressure ratio lies on it (`p_down/p_up > π_l`): `G = ṁ(π_l) / ((1 − π_l)
/// p_up)` [kg/(s·Pa)], so that the branch's flow is `G (p_a − p_b)`.
pub fn linear_branch_conductance(cda: f64, a: &PortState, b: &PortState, pi_l: f64) -> Option<f64> {
    if cda <= 0.0 {
        return None;
    }
    let (up, dn) = if a.p >= b.p { (a, b) } else { (b, a) };
    if up.p <= 0.0 || dn.p / up.p <= pi_l {
        return None;
    }
    Some(nozzle_flow(cda, up, pi_l * up.p, pi_l) / ((1.0 - pi_l) * up.p))
}

/// Default pressure ratio `π_l` above which the nozzle law is replaced by a linear
/// (laminar-like) law, so that the flow is smooth and finite-slope as `Δp → 0`: the upper end of
/// the ISO 6358 practice 0.995–0.999 (models.md §7) and Simscape's default. The physical
/// transition to laminar flow in millimetre ports lies closer still to `π = 1`, so the linear
/// branch is a regularisation: the larger `1 − π_l`, the less stiff the equalising chambers and
/// the faster the simulation, at some cost in fidelity (docs/performance.md measures both) —
/// unless the network relaxes the ports on this branch (`Network::set_port_relaxation`), which
/// takes the stiffness out whatever its width.
pub const DEFAULT_LAMINAR_RATIO: f64 = 0.999;

/// Smallest and largest accepted `π_l`.
pub const LAMINAR_RATIO_RANGE: (f64, f64) = (0.99, 0.9999);

/// Mass flow [kg/s] through an isentropic nozzle of effective area `cda` \[m²\] from `up` to a
/// downstream pressure `p_dn` \[Pa\], choked below the critical pressure ratio:
///
/// `π = max(p_dn/p_up, π_cr)`, `π_cr = (2/(γ+1))^(γ/(γ−1))`,
/// `ṁ = Cd A p_up √(2γ/((γ−1) R T_up)) √(π^(2/γ) − π^((γ+1)/γ))`,
/// with the linear continuation `ṁ(π) = ṁ(π_l)(1−π)/(1−π_l)` for `π > π_l` (`pi_l`, by default
/// [`DEFAULT_LAMINAR_RATIO`]).
/// Source: Heywood, *ICE Fundamentals*, App. C; models.md §7.
///
/// Evaluated with one power per call (this is the innermost loop of every simulation): with
/// `w = π^((γ−1)/γ)` the flow function is `ψ = π^(2/γ) − π^((γ+1)/γ) = (π/w)² (1 − w)`, the
/// flow is choked exactly when `w ≤ w_cr = 2/(γ+1)`, and then `π_cr/w_cr = w_cr^(1/(γ−1))`.
#[inline]
pub fn nozzle_flow(cda: f64, up: &PortState, p_dn: f64, pi_l: f64) -> f64 {
    if cda <= 0.0 || up.p <= 0.0 {
        return 0.0;
    }
    let g = up.gamma;
    let pi = (p_dn / up.p).clamp(0.0, 1.0);
    let e = (g - 1.0) / g;
    let w_cr = 2.0 / (g + 1.0);
    // ψ at a pressure ratio `pi` with `w = pi^e`
    let psi_at = |pi: f64, w: f64| ((pi / w) * (pi / w) * (1.0 - w)).max(0.0);
    let (psi, linear) = if pi > pi_l {
        (psi_at(pi_l, pi_l.powf(e)), (1.0 - pi) / (1.0 - pi_l))
    } else {
        // (π = 0, a discharge into vacuum such as the leakage cap, is choked: w = 0)
        let w = if pi > 0.0 { pi.powf(e) } else { 0.0 };
        if w <= w_cr {
            let q = w_cr.powf(1.0 / (g - 1.0));
            (q * q * (1.0 - w_cr), 1.0)
        } else {
            (psi_at(pi, w), 1.0)
        }
    };
    cda * up.p * (2.0 * g * psi / ((g - 1.0) * up.r * up.t)).sqrt() * linear
}

/// Nozzle flow through `cda` \[m²\] in whichever direction the pressures drive it, positive from
/// `a` to `b` [kg/s]; the shared law of every reversible opening (orifices, ports, reeds).
#[inline]
pub fn reversible_flow(cda: f64, a: &PortState, b: &PortState, pi_l: f64) -> f64 {
    if cda <= 0.0 {
        0.0
    } else if a.p >= b.p {
        nozzle_flow(cda, a, b.p, pi_l)
    } else {
        -nozzle_flow(cda, b, a.p, pi_l)
    }
}

/// [`reversible_flow`] continued to a negative effective area `cda` as `cda · (the flow per
/// unit area)`, odd and linear in `cda` through zero. A negative area is not physical: it exists
/// only in a trial stage of a step that carries an opening's edge past its closing event (a reed
/// below its seat, say) before the event moves the state back to the edge. Continuing the law
/// smoothly there, rather than clipping the area at zero, keeps the right-hand side free of a
/// kink inside such a step, which would otherwise be rejected until it is a few microseconds
/// long.
#[inline]
pub fn signed_area_flow(cda: f64, a: &PortState, b: &PortState, pi_l: f64) -> f64 {
    if cda < 0.0 {
        -reversible_flow(-cda, a, b, pi_l)
    } else {
        reversible_flow(cda, a, b, pi_l)
    }
}

/// A fixed, reversible compressible orifice with discharge coefficient `Cd` and area `A`.
#[derive(Clone, Debug, PartialEq)]
pub struct IsentropicOrifice {
    /// Geometric area \[m²\].
    pub area: f64,
    /// Discharge coefficient [-].
    pub discharge_coefficient: f64,
    /// Pressure ratio where the nozzle law turns linear [-].
    pub laminar_ratio: f64,
}

impl IsentropicOrifice {
    /// Validate and build. `area > 0`, `0 < Cd ≤ 1`.
    pub fn new(name: &str, area: f64, discharge_coefficient: f64) -> Result<Self, ParameterError> {
        let el = format!("orifice \"{name}\"");
        positive(&el, "area", area)?;
        within(
            &el,
            "discharge_coefficient",
            discharge_coefficient,
            1e-6,
            1.0,
        )?;
        Ok(Self {
            area,
            discharge_coefficient,
            laminar_ratio: DEFAULT_LAMINAR_RATIO,
        })
    }
}

impl FlowElement for IsentropicOrifice {
    fn mass_flow(&self, a: &PortState, b: &PortState, _k: &Kinematics) -> f64 {
        reversible_flow(
            self.area * self.discharge_coefficient,
            a,
            b,
            self.laminar_ratio,
        )
    }
    fn effective_area(&self, _a: &PortState, _b: &PortState, _k: &Kinematics) -> f64 {
        self.area * self.discharge_coefficient
    }
    fn set_laminar_ratio(&mut self, ratio: f64) {
        self.laminar_ratio = ratio;
    }
}

/// A check valve that lets gas flow from `a` to `b` only, opening smoothly above its cracking
/// pressure (the Simscape *Check Valve (G)* formulation, models.md §7):
///
/// `λ = smoothstep((Δp − Δp_crack)/Δp_open)`, `Δp = p_a − p_b`, effective area
/// `Cd A (f_leak + (1 − f_leak) λ)`. The smoothstep `3s² − 2s³` keeps the flow C¹ so the
/// integrator does not stall on a kink. With a leakage fraction `f_leak > 0` a closed valve
/// leaks in both directions through `Cd A f_leak`.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckValve {
    /// Full-open geometric area \[m²\].
    pub area: f64,
    /// Discharge coefficient [-].
    pub discharge_coefficient: f64,
    /// Cracking pressure difference \[Pa\].
    pub cracking_pressure: f64,
    /// Pressure rise above cracking to open fully \[Pa\].
    pub opening_pressure_range: f64,
    /// Leakage area as a fraction of the full area [-].
    pub leakage_fraction: f64,
    /// Pressure ratio where the nozzle law turns linear [-].
    pub laminar_ratio: f64,
}

impl CheckValve {
    /// Validate and build.
    pub fn new(
        name: &str,
        area: f64,
        discharge_coefficient: f64,
        cracking_pressure: f64,
        opening_pressure_range: f64,
        leakage_fraction: f64,
    ) -> Result<Self, ParameterError> {
        let el = format!("check valve \"{name}\"");
        positive(&el, "area", area)?;
        within(
            &el,
            "discharge_coefficient",
            discharge_coefficient,
            1e-6,
            1.0,
        )?;
        non_negative(&el, "cracking_pressure", cracking_pressure)?;
        positive(&el, "opening_pressure_range", opening_pressure_range)?;
        within(&el, "leakage_fraction", leakage_fraction, 0.0, 1.0)?;
        Ok(Self {
            area,
            discharge_coefficient,
            cracking_pressure,
            opening_pressure_range,
            leakage_fraction,
            laminar_ratio: DEFAULT_LAMINAR_RATIO,
        })
    }

    /// Opening fraction `λ ∈ [0, 1]` at a pressure difference `Δp = p_a − p_b` \[Pa\].
    #[inline]
    pub fn opening(&self, dp: f64) -> f64 {
        let s = ((dp - self.cracking_pressure) / self.opening_pressure_range).clamp(0.0, 1.0);
        s * s * (3.0 - 2.0 * s)
    }
}

impl FlowElement for CheckValve {
    fn mass_flow(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64 {
        let cda = self.effective_area(a, b, k);
        if a.p >= b.p {
            nozzle_flow(cda, a, b.p, self.laminar_ratio)
        } else if self.leakage_fraction > 0.0 {
            -nozzle_flow(
                self.area * self.discharge_coefficient * self.leakage_fraction,
                b,
                a.p,
                self.laminar_ratio,
            )
        } else {
            0.0
        }
    }
    fn effective_area(&self, a: &PortState, b: &PortState, _k: &Kinematics) -> f64 {
        let f = self.leakage_fraction + (1.0 - self.leakage_fraction) * self.opening(a.p - b.p);
        self.area * self.discharge_coefficient * f
    }
    fn set_laminar_ratio(&mut self, ratio: f64) {
        self.laminar_ratio = ratio;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: Kinematics<'static> = Kinematics::NONE;

    fn air(p: f64, t: f64) -> PortState {
        PortState {
            p,
            t,
            r: 287.0,
            gamma: 1.4,
            h: 1004.5 * t,
            rho: p / (287.0 * t),
        }
    }

    #[test]
    fn choked_flow_matches_the_closed_form_constant() {
        // models.md §7: choked ṁ = 0.04041 Cd A p/√T for air (γ = 1.4, R = 287). The exact
        // constant is 0.040418, quoted truncated to 4 digits, so allow 3e-4 relative.
        let up = air(1.0e6, 300.0);
        let m = nozzle_flow(1e-6, &up, 1.0e5, DEFAULT_LAMINAR_RATIO);
        let expected = 0.04041 * 1e-6 * 1.0e6 / 300f64.sqrt();
        assert!((m / expected - 1.0).abs() < 3e-4, "{m} vs {expected}");
        // Any downstream pressure below critical gives the same flow.
        assert_eq!(m, nozzle_flow(1e-6, &up, 2.0e5, DEFAULT_LAMINAR_RATIO));
    }

    /// The one-power evaluation equals the textbook three-power form to round-off, in the
    /// choked, subsonic and linear ranges and for several γ.
    #[test]
    fn nozzle_flow_matches_the_textbook_form() {
        let textbook = |cda: f64, up: &PortState, p_dn: f64| {
            let g = up.gamma;
            let pi_cr = (2.0 / (g + 1.0)).powf(g / (g - 1.0));
            let pi = (p_dn / up.p).clamp(0.0, 1.0);
            let core = |pi: f64| {
                let psi = (pi.powf(2.0 / g) - pi.powf((g + 1.0) / g)).max(0.0);
                cda * up.p * (2.0 * g / ((g - 1.0) * up.r * up.t)).sqrt() * psi.sqrt()
            };
            if pi <= pi_cr {
                core(pi_cr)
            } else if pi <= DEFAULT_LAMINAR_RATIO {
                core(pi)
            } else {
                core(DEFAULT_LAMINAR_RATIO) * (1.0 - pi) / (1.0 - DEFAULT_LAMINAR_RATIO)
            }
        };
        for g in [1.05, 1.25, 1.3, 1.4, 1.667] {
            let up = PortState {
                gamma: g,
                ..air(3.0e5, 900.0)
            };
            for pi in [
                0.0, 0.1, 0.45, 0.5, 0.53, 0.6, 0.9, 0.99, 0.9989, 0.9991, 0.99999, 1.0,
            ] {
                let a = nozzle_flow(2e-6, &up, pi * up.p, DEFAULT_LAMINAR_RATIO);
                let b = textbook(2e-6, &up, pi * up.p);
                // round-off: the (1 − w) and π^(2/γ) − π^((γ+1)/γ) differences lose up to
                // ~4 digits near π = 1
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1e-12),
                    "γ {g} π {pi}: {a} {b}"
                );
            }
        }
    }

    #[test]
    fn flow_is_continuous_and_reverses_with_the_pressure_difference() {
        let o = IsentropicOrifice::new("o", 1e-6, 0.8).unwrap();
        let a = air(2.0e5, 300.0);
        // Continuity at the linear switch: across Δπ = 2e-12 the flow may change by at most its
        // slope there, |dṁ/dπ| ≈ ṁ/(2(1 − π_l)) = 500 ṁ, i.e. 1e-9 ṁ; allow 1e-8.
        for pi_l in [DEFAULT_LAMINAR_RATIO, 0.995, 0.99] {
            let lo = nozzle_flow(1e-6, &a, a.p * (pi_l - 1e-12), pi_l);
            let hi = nozzle_flow(1e-6, &a, a.p * (pi_l + 1e-12), pi_l);
            assert!((lo - hi).abs() <= 1e-8 * lo, "π_l {pi_l}");
        }
        // Zero at equal pressure, antisymmetric when the sides are swapped.
        assert_eq!(o.mass_flow(&a, &a, &K), 0.0);
        let b = air(1.5e5, 300.0);
        assert_eq!(o.mass_flow(&a, &b, &K), -o.mass_flow(&b, &a, &K));
        assert!(o.mass_flow(&a, &b, &K) > 0.0);
    }

    #[test]
    fn check_valve_opens_above_cracking_and_blocks_backflow() {
        let v = CheckValve::new("v", 1e-5, 0.7, 2300.0, 1000.0, 0.0).unwrap();
        let atm = air(101_325.0, 300.0);
        assert_eq!(v.mass_flow(&air(101_325.0 - 2000.0, 300.0), &atm, &K), 0.0);
        assert_eq!(v.mass_flow(&atm, &air(101_325.0 - 2000.0, 300.0), &K), 0.0);
        assert!(v.mass_flow(&atm, &air(101_325.0 - 3000.0, 300.0), &K) > 0.0);
        assert_eq!(v.opening(2300.0 + 1000.0), 1.0);
        assert!(CheckValve::new("v", -1.0, 0.7, 0.0, 1.0, 0.0).is_err());
    }
}
