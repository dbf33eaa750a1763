//! Gas leakage through the piston–cylinder gap (Sher et al. 2009; Grinnell 1955), models.md §2.
//!
//! The annulus of radial clearance `δ`, diameter `B` and sealing length `L` is unrolled into a
//! plane channel of width `πB`. Laminar, isothermal flow at the wall temperature `T_w` with the
//! piston wall moving at `U` (positive from the chamber towards the crankcase) has the mass flux
//! per unit width `G = (p/(R T_w)) [−(δ³/12μ) dp/ds + Uδ/2]`, constant along the gap. Its exact
//! solution is implicit (`exact_mass_flux`); the explicit superposition
//! `G ≈ δ³ (p₁² − p₂²)/(24 μ R T_w L) + (U δ/2)(p₁ + p₂)/(2 R T_w)`
//! is within 0.3 % of it for the engine's range and is used in the simulation. Two additions:
//! - oil sealing: the gap is narrowed by the oil film, `δ_eff = (1 − φ_oil) δ` (leakage ∝ δ³);
//! - taper: the gap varies along the stroke, `δ(x) = δ_TDC + (δ_BDC − δ_TDC) x/S`;
//!
//! and the flow is capped at the choked flow through the gap area, `ṁ ≤ ṁ*(π B δ)`, because the
//! laminar law becomes supersonic at large gaps and pressures (models.md §2).

use crate::error::{non_negative, positive, within, ParameterError};

use super::chamber::{Kinematics, PortState};
use super::flow::{nozzle_flow, FlowElement, DEFAULT_LAMINAR_RATIO};

/// Prefactor of [`viscosity`] [Pa s K^-0.7].
const MU_REF: f64 = 3.3e-7;
/// Temperature exponent of [`viscosity`] [-].
const MU_EXP: f64 = 0.7;

/// Dynamic viscosity of air and burned gas [Pa s], `μ = 3.3e-7 T^0.7` (Heywood; models.md §5).
#[inline]
pub fn viscosity(t: f64) -> f64 {
    MU_REF * t.powf(MU_EXP)
}

/// `ln μ(T)` of [`viscosity`], for correlations that raise `μ` to a power [ln(Pa s)].
#[inline]
pub fn ln_viscosity(t: f64) -> f64 {
    MU_REF.ln() + MU_EXP * t.ln()
}

/// Leakage through the gap around a piston.
#[derive(Clone, Debug, PartialEq)]
pub struct GapLeakage {
    /// Index of the piston body.
    pub body: usize,
    /// Bore `B` \[m\].
    pub bore: f64,
    /// Sealing length `L` (top land or skirt) \[m\].
    pub length: f64,
    /// Radial clearance at `x = 0` (TDC end) \[m\].
    pub gap_tdc: f64,
    /// Radial clearance at `x = stroke` (BDC end) \[m\].
    pub gap_bdc: f64,
    /// Stroke over which the taper is defined \[m\].
    pub stroke: f64,
    /// Oil-sealing parameter `φ_oil` (0: dry gap, 1: sealed) [-].
    pub oil_sealing: f64,
    /// Wall temperature `T_w` \[K\].
    pub wall_temperature: f64,
    /// `+1` if increasing `x` moves the piston wall from side `a` towards side `b`, else `−1`.
    pub direction: f64,
    /// `(T_w, μ(T_w))` [K, Pa s] computed by [`GapLeakage::new`]; used while `wall_temperature`
    /// still equals `T_w` (so the public field stays authoritative).
    mu_wall: (f64, f64),
}

impl GapLeakage {
    /// Validate and build.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        body: usize,
        bore: f64,
        length: f64,
        gap_tdc: f64,
        gap_bdc: f64,
        stroke: f64,
        oil_sealing: f64,
        wall_temperature: f64,
        direction: f64,
    ) -> Result<Self, ParameterError> {
        let el = format!("leakage \"{name}\"");
        positive(&el, "bore", bore)?;
        positive(&el, "length", length)?;
        non_negative(&el, "gap_tdc", gap_tdc)?;
        non_negative(&el, "gap_bdc", gap_bdc)?;
        positive(&el, "stroke", stroke)?;
        within(&el, "oil_sealing", oil_sealing, 0.0, 1.0)?;
        positive(&el, "wall_temperature", wall_temperature)?;
        Ok(Self {
            body,
            bore,
            length,
            gap_tdc,
            gap_bdc,
            stroke,
            oil_sealing,
            wall_temperature,
            direction: direction.signum(),
            mu_wall: (wall_temperature, viscosity(wall_temperature)),
        })
    }

    /// Effective radial clearance \[m\] at piston position `x` \[m\].
    pub fn gap(&self, x: f64) -> f64 {
        let s = (x / self.stroke).clamp(0.0, 1.0);
        (1.0 - self.oil_sealing) * (self.gap_tdc + (self.gap_bdc - self.gap_tdc) * s)
    }

    /// Explicit mass flux per unit width [kg/(m s)] from `p1` to `p2` with wall speed `u`.
    pub fn explicit_mass_flux(&self, delta: f64, p1: f64, p2: f64, u: f64, r: f64) -> f64 {
        let tw = self.wall_temperature;
        let mu = if tw == self.mu_wall.0 {
            self.mu_wall.1
        } else {
            viscosity(tw)
        };
        delta.powi(3) * (p1 * p1 - p2 * p2) / (24.0 * mu * r * tw * self.length)
            + 0.5 * u * delta * (p1 + p2) / (2.0 * r * tw)
    }
}

/// The exact Couette–Poiseuille mass flux per unit width [kg/(m s)] (models.md §2): with
/// `a = δ³/(12μ)`, `b = Uδ/2`, `c = G R T_w`, solve
/// `L = (a/b) [(p₂ − p₁) + (c/b) ln((b p₂ − c)/(b p₁ − c))]` for `c` by bisection.
/// For `U → 0` it reduces to the Poiseuille result.
#[allow(clippy::too_many_arguments)]
pub fn exact_mass_flux(delta: f64, length: f64, p1: f64, p2: f64, u: f64, r: f64, tw: f64) -> f64 {
    let mu = viscosity(tw);
    let a = delta.powi(3) / (12.0 * mu);
    let b = 0.5 * u * delta;
    let rt = r * tw;
    if b.abs() < 1e-300 {
        return a * (p1 * p1 - p2 * p2) / (2.0 * length) / rt;
    }
    if p1 == p2 {
        return b * p1 / rt;
    }
    // The pressure cannot cross p* = c/b along the gap (dp/ds = 0 there), so c lies beyond
    // b·p at both ends: above both for p1 > p2 (dp/ds < 0), below both otherwise. Search along
    // c = edge + dir·d, d > 0, where f changes sign.
    let f = |c: f64| (a / b) * ((p2 - p1) + (c / b) * ((b * p2 - c) / (b * p1 - c)).ln()) - length;
    let (edge, dir) = if p1 > p2 {
        ((b * p1).max(b * p2), 1.0)
    } else {
        ((b * p1).min(b * p2), -1.0)
    };
    let g = |d: f64| f(edge + dir * d);
    let scale = a * (p1 * p1 - p2 * p2).abs() / (2.0 * length) + b.abs() * (p1 + p2) + 1e-300;
    let mut lo = 1e-14 * scale;
    let mut hi = scale;
    let s_lo = g(lo) > 0.0;
    for _ in 0..200 {
        if (g(hi) > 0.0) != s_lo {
            break;
        }
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = (lo * hi).sqrt().max(0.5 * (lo + hi) * 1e-3);
        let mid = if mid <= lo || mid >= hi {
            0.5 * (lo + hi)
        } else {
            mid
        };
        if (g(mid) > 0.0) == s_lo {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-14 * hi {
            break;
        }
    }
    (edge + dir * 0.5 * (lo + hi)) / rt
}

impl FlowElement for GapLeakage {
    fn mass_flow(&self, a: &PortState, b: &PortState, k: &Kinematics) -> f64 {
        let x = k.x[self.body];
        let u = self.direction * k.v[self.body];
        let delta = self.gap(x);
        if delta <= 0.0 {
            return 0.0;
        }
        // gas constant of the upstream side (the leaking gas)
        let r = if a.p >= b.p { a.r } else { b.r };
        let g = self.explicit_mass_flux(delta, a.p, b.p, u, r);
        let m = std::f64::consts::PI * self.bore * g;
        let area = std::f64::consts::PI * self.bore * delta;
        let up = if m >= 0.0 { a } else { b };
        // The choked flow through the gap caps the laminar law. It is at least
        // `Γ_min A p/√(R T)` with `Γ(γ) = √γ (2/(γ+1))^((γ+1)/(2(γ−1))) > e^(−1/2) = 0.6065` for
        // every γ > 1, so below 0.6 of that bound the cap cannot bind and is not evaluated.
        if m.abs() <= 0.6 * area * up.p / (up.r * up.t).sqrt() {
            return m;
        }
        // (a discharge into vacuum is choked: the linear branch never applies)
        let cap = nozzle_flow(area, up, 0.0, DEFAULT_LAMINAR_RATIO);
        m.clamp(-cap, cap)
    }
    fn effective_area(&self, _a: &PortState, _b: &PortState, k: &Kinematics) -> f64 {
        std::f64::consts::PI * self.bore * self.gap(k.x[self.body])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// models.md §2 and §14 #17: the explicit superposition is within 0.3 % of the exact root
    /// for p₁ from 110 kPa to 2 MPa and U = ±4 m/s (δ = 20 µm, L = 5 mm, T_w = 400 K); the issue
    /// asks for 0.5 %.
    #[test]
    fn explicit_leakage_matches_the_exact_couette_poiseuille_root() {
        let g = GapLeakage::new("gap", 0, 7e-3, 5e-3, 20e-6, 20e-6, 7e-3, 0.0, 400.0, 1.0).unwrap();
        let r = 287.0;
        let mut worst: f64 = 0.0;
        for &p1 in &[110e3, 200e3, 500e3, 1e6, 2e6] {
            for &u in &[-4.0, -1.0, 0.0, 1.0, 4.0] {
                let ex = exact_mass_flux(20e-6, 5e-3, p1, 101_325.0, u, r, 400.0);
                let ap = g.explicit_mass_flux(20e-6, p1, 101_325.0, u, r);
                let rel = (ap / ex - 1.0).abs();
                worst = worst.max(rel);
                assert!(rel < 5e-3, "p1 = {p1}, U = {u}: {ap} vs {ex}");
            }
        }
        assert!(worst < 3.5e-3, "worst {worst}");
    }

    #[test]
    fn oil_sealing_and_taper_narrow_or_widen_the_gap() {
        let g = GapLeakage::new("gap", 0, 7e-3, 5e-3, 10e-6, 30e-6, 7e-3, 0.5, 400.0, 1.0).unwrap();
        assert!((g.gap(0.0) - 5e-6).abs() < 1e-18);
        assert!((g.gap(7e-3) - 15e-6).abs() < 1e-18);
        // half the gap leaks an eighth as much by pressure (δ³)
        let full = g.explicit_mass_flux(10e-6, 1e6, 1e5, 0.0, 287.0);
        let half = g.explicit_mass_flux(5e-6, 1e6, 1e5, 0.0, 287.0);
        assert!((full / half - 8.0).abs() < 1e-9);
    }

    #[test]
    fn leakage_is_capped_at_the_choked_flow() {
        // models.md §2: at 2 MPa, δ = 20 µm, L = 5 mm, T_w = 400 K the laminar formula gives
        // 2.2 g/s but the choked limit through the gap is 1.8 g/s.
        let g = GapLeakage::new("gap", 0, 7e-3, 5e-3, 20e-6, 20e-6, 7e-3, 0.0, 400.0, 1.0).unwrap();
        let hot = PortState {
            p: 2e6,
            t: 400.0,
            r: 287.0,
            gamma: 1.4,
            h: 0.0,
            rho: 2e6 / (287.0 * 400.0),
        };
        let cold = PortState {
            p: 101_325.0,
            t: 400.0,
            r: 287.0,
            gamma: 1.4,
            h: 0.0,
            rho: 0.88,
        };
        let k = Kinematics {
            x: &[1e-3],
            v: &[0.0],
        };
        let m = g.mass_flow(&hot, &cold, &k);
        let laminar =
            std::f64::consts::PI * 7e-3 * g.explicit_mass_flux(20e-6, 2e6, 101_325.0, 0.0, 287.0);
        assert!(laminar > 2.0e-3 && m < laminar);
        assert!((m - 1.8e-3).abs() < 0.1e-3, "{m}");
    }
}
