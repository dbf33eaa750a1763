//! Gas leakage through the piston–cylinder gap (Sher et al. 2009; Grinnell 1955), models.md §2.
//!
//! The annulus of radial clearance `δ`, diameter `B` and sealing length `L` is unrolled into a
//! plane channel of width `πB`. Laminar, isothermal flow at the wall temperature `T_w` between
//! two walls, one of which slides at `W` along the gap (positive from the chamber, `p₁`, towards
//! the other side, `p₂`), has the mass flux per unit width
//! `G = (p/(R T_w)) [−(δ³/12μ) dp/ds + Wδ/2]`, constant along the gap where the flow is steady.
//! Its exact solution is implicit (models.md §2): with `a = δ³/(12μ)`, `b = Wδ/2` and
//! `c = G R T_w`, `L = (a/b) [(p₂ − p₁) + (c/b) ln((b p₂ − c)/(b p₁ − c))]`. The explicit
//! superposition `G ≈ δ³ (p₁² − p₂²)/(24 μ R T_w L) + (W δ/2)(p₁ + p₂)/(2 R T_w)` is within
//! 0.3 % of it at models.md's 20 µm, but not at the engine's few micrometres: the pressure the
//! wall's drag holds across the land, `β = bL/a = 6 μ W L/δ²`, is then of the order of the
//! pressures themselves (2.6 bar at 3 µm, 4 mm and 4 m/s), the two flows no longer superpose,
//! and the superposition is up to 11 % off (3 µm, 500 kPa, ±4 m/s; the tests). The simulation
//! therefore solves the implicit law ([`couette_poiseuille_flux`], a safeguarded Halley
//! iteration started from the previous evaluation's root, about two iterations per
//! evaluation); where `|β|` is below 1e-4 of the pressures it
//! takes the law's expansion to first order in `β` instead, whose error, second order in
//! `β/p`, is below 1e-8.
//!
//! **The frame.** The sealing land moves with the piston, and so do the ends of the gap that
//! the chambers' gas crosses. The flow is steady, and `G` is the mass passing from one chamber to
//! the other, in the piston's frame, in which the piston is at rest and the *liner* slides at
//! `W = −U` for a piston moving at `U`. (The lab-frame flux, `+Uδ/2` with the piston wall
//! moving, is the flux through a section fixed to the liner, which the moving land does not
//! hold still; models.md §2.) So the compression stroke, the piston moving towards the chamber,
//! drags gas out of it into the gap, and the expansion stroke drags it back.
//!
//! Two additions:
//! - oil sealing: the gap is narrowed by the oil film, `δ_eff = (1 − φ_oil) δ` (leakage ∝ δ³);
//! - taper: the liner's clearance varies along the stroke, `δ(ξ) = δ_TDC + (δ_BDC − δ_TDC) ξ/S`
//!   at the liner position `ξ` where the land's chamber-side edge is when the piston is at
//!   `x = ξ` (constant beyond `0` and `S`), and the land, spanning `[x, x + L]` behind that
//!   edge, sees it over its whole length. With `G` constant along the land, integrating the
//!   gap law over it gives `p₁² − p₂² = 24 μ R T_w G ∫ds/δ³ − 12 μ W ∫p/δ² ds`: the Poiseuille
//!   term takes the gap `δ_p = (L/∫ds/δ³)^(1/3)` and the Couette term (with `p` at its mean
//!   over the land, as in the explicit superposition) `δ_c = ∫ds/δ² / ∫ds/δ³`; both equal `δ`
//!   for a uniform gap, and for a linear taper from `δ_a` to `δ_b`,
//!   `δ_p³ = 2 δ_a² δ_b²/(δ_a + δ_b)` and `δ_c = 2 δ_a δ_b/(δ_a + δ_b)`;
//!
//! and the flow is capped at the choked flow through the narrowest section of the gap,
//! `ṁ ≤ ṁ*(π B δ_min)`, because the laminar law becomes supersonic at large gaps and pressures
//! (models.md §2).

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
    /// `+1` if increasing `x` moves the piston wall from side `a` towards side `b`, else `−1`;
    /// the land lies on the far side of its chamber-side edge, at `[x, x + direction·L]`.
    pub direction: f64,
    /// `(T_w, μ(T_w))` [K, Pa s] computed by [`GapLeakage::new`]; used while `wall_temperature`
    /// still equals `T_w` (so the public field stays authoritative).
    mu_wall: (f64, f64),
    /// Where in its bracket the last root of the gap law this element solved lay
    /// ([`couette_poiseuille_root`]'s `y`), the next solve's starting point (the state moves
    /// little between evaluations).
    warm: WarmStart,
}

/// The previous root of an iteration, kept between evaluations of a right-hand side that is
/// otherwise a pure function of its state. The root is converged to about 1e-12 of its scale
/// whatever it starts from (the evaluation's own rounding noise near the law's first-order
/// branch), so the start changes the flux only in its last digits; but the adaptive step
/// sequence follows any such change, and a run's reported figures move by up to ~1e-4 with it,
/// as they do with any change in the last bits of the right-hand side. A run is deterministic
/// (the same run gives the same bits), and [`super::Network::reset_guesses`] forgets the guess
/// for post-processing that must not depend on what was evaluated before. An atomic (relaxed)
/// so that the element stays `Sync`; a network is evaluated on one thread.
struct WarmStart(std::sync::atomic::AtomicU64);

impl Default for WarmStart {
    /// No root yet (NaN): the first solve starts from the law's expansion.
    fn default() -> Self {
        Self(std::sync::atomic::AtomicU64::new(f64::NAN.to_bits()))
    }
}

impl WarmStart {
    fn get(&self) -> f64 {
        f64::from_bits(self.0.load(std::sync::atomic::Ordering::Relaxed))
    }
    fn set(&self, y: f64) {
        self.0
            .store(y.to_bits(), std::sync::atomic::Ordering::Relaxed)
    }
}

impl Clone for WarmStart {
    fn clone(&self) -> Self {
        Self(std::sync::atomic::AtomicU64::new(self.get().to_bits()))
    }
}

impl PartialEq for WarmStart {
    /// A starting point is not part of what an element is.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for WarmStart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.get())
    }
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
            warm: WarmStart::default(),
        })
    }

    /// Effective radial clearance \[m\] at the land's chamber-side edge for the piston at `x`
    /// \[m\]: the liner's clearance there, narrowed by the oil film.
    pub fn gap(&self, x: f64) -> f64 {
        let s = (x / self.stroke).clamp(0.0, 1.0);
        (1.0 - self.oil_sealing) * (self.gap_tdc + (self.gap_bdc - self.gap_tdc) * s)
    }

    /// The land's effective gaps \[m\] for the piston at `x` \[m\]: `(δ_p, δ_c, δ_min)`, the
    /// Poiseuille term's `(L/∫ds/δ³)^(1/3)`, the Couette term's `∫ds/δ² / ∫ds/δ³` and the
    /// narrowest clearance, over the land's span `[x, x + direction·L]` (module docs). The
    /// clearance is linear in the liner position between `0` and the stroke and constant beyond,
    /// so the integrals are taken piece by piece in closed form.
    pub fn land_gaps(&self, x: f64) -> (f64, f64, f64) {
        let (d_p3, d_c, d_min) = self.land_gaps_cubed(x);
        (d_p3.cbrt(), d_c, d_min)
    }

    /// [`Self::land_gaps`] with the Poiseuille term's gap cubed, `(δ_p³, δ_c, δ_min)`
    /// [m³, m, m]: the law takes `δ_p³`, so the flow element needs no cube root.
    fn land_gaps_cubed(&self, x: f64) -> (f64, f64, f64) {
        let (a, b) = if self.direction >= 0.0 {
            (x, x + self.length)
        } else {
            (x - self.length, x)
        };
        let (d_lo, d_hi) = (self.gap(a), self.gap(b));
        if d_lo == d_hi {
            return (d_lo * d_lo * d_lo, d_lo, d_lo);
        }
        let d_min = d_lo.min(d_hi);
        if d_min <= 0.0 {
            // a closed section seals the whole land
            return (0.0, 0.0, 0.0);
        }
        // ∫ds/δ² and ∫ds/δ³ over the span's pieces: constant before 0, linear over [0, S],
        // constant beyond S
        let (mut i2, mut i3) = (0.0, 0.0);
        let mut piece = |lo: f64, hi: f64| {
            let len = hi - lo;
            if len <= 0.0 {
                return;
            }
            let (g0, g1) = (self.gap(lo), self.gap(hi));
            // δ linear over the piece: ∫ds/δⁿ = len/((n − 1)(δ₁ − δ₀)) (δ₀^(1−n) − δ₁^(1−n)),
            // i.e. len/(δ₀δ₁) for n = 2 and len (δ₀ + δ₁)/(2 δ₀² δ₁²) for n = 3 (exact for a
            // constant piece too)
            i2 += len / (g0 * g1);
            i3 += len * (g0 + g1) / (2.0 * g0 * g0 * g1 * g1);
        };
        piece(a, b.min(0.0));
        piece(a.max(0.0), b.min(self.stroke));
        piece(a.max(self.stroke), b);
        (self.length / i3, i2 / i3, d_min)
    }

    /// Explicit mass flux per unit width [kg/(m s)] from `p1` to `p2` through a uniform gap
    /// `delta` \[m\] whose one wall slides at `w` \[m/s\] relative to the other, positive from
    /// `p1` towards `p2` (for the engine: the liner's speed relative to the piston).
    pub fn explicit_mass_flux(&self, delta: f64, p1: f64, p2: f64, w: f64, r: f64) -> f64 {
        self.explicit_mass_flux_tapered(delta, delta, p1, p2, w, r)
    }

    /// [`Self::explicit_mass_flux`] over a tapered land, with the Poiseuille term's gap `d_p`
    /// and the Couette term's `d_c` \[m\] of [`Self::land_gaps`] (the superposition, kept as
    /// the reference the exact law is compared with; the simulation uses [`Self::mass_flux`]).
    pub fn explicit_mass_flux_tapered(
        &self,
        d_p: f64,
        d_c: f64,
        p1: f64,
        p2: f64,
        w: f64,
        r: f64,
    ) -> f64 {
        let tw = self.wall_temperature;
        let mu = if tw == self.mu_wall.0 {
            self.mu_wall.1
        } else {
            viscosity(tw)
        };
        d_p.powi(3) * (p1 * p1 - p2 * p2) / (24.0 * mu * r * tw * self.length)
            + 0.5 * w * d_c * (p1 + p2) / (2.0 * r * tw)
    }

    /// The mass flux per unit width [kg/(m s)] from `p1` to `p2` \[Pa\] through the land with
    /// the effective gaps `d_p`, `d_c` \[m\] of [`Self::land_gaps`] and the liner sliding at `w`
    /// \[m/s\] relative to the piston: the implicit Couette–Poiseuille law
    /// ([`couette_poiseuille_flux`] with `a = δ_p³/(12μ)`, `b = W δ_c/2`), exact for a uniform
    /// gap.
    pub fn mass_flux(&self, d_p: f64, d_c: f64, p1: f64, p2: f64, w: f64, r: f64) -> f64 {
        let root = self.gap_law_root(d_p * d_p * d_p, d_c, p1, p2, w, f64::NAN);
        root.c / (r * self.wall_temperature)
    }

    /// The root of [`couette_poiseuille_root`] for [`Self::mass_flux`] from `δ_p³` \[m³\],
    /// started from a previous root's `guess_y` (NaN: none).
    fn gap_law_root(&self, d_p3: f64, d_c: f64, p1: f64, p2: f64, w: f64, guess_y: f64) -> GapRoot {
        let tw = self.wall_temperature;
        let mu = if tw == self.mu_wall.0 {
            self.mu_wall.1
        } else {
            viscosity(tw)
        };
        couette_poiseuille_root(
            d_p3 / (12.0 * mu),
            0.5 * w * d_c,
            self.length,
            p1,
            p2,
            guess_y,
        )
    }
}

/// `c = G R T_w` \[Pa m²/s\] of the steady Couette–Poiseuille gap law
/// (models.md §2): the root of `F(c) = (a/b) [(p₂ − p₁) + (c/b) ln((b p₂ − c)/(b p₁ − c))] − L`
/// for `a = δ³/(12μ)` \[m³/(Pa s)\], `b = Wδ/2` \[m²/s\], the length `L` \[m\] and the end
/// pressures `p₁`, `p₂` \[Pa\].
///
/// Written by hand: a one-dimensional root of a known bracket, where a root-finding crate would
/// cost more in set-up per call than the few iterations it takes. For `p₁ > p₂` the root lies
/// beyond `e = max(b p₁, b p₂)`, where `F` falls from `+∞` (at `e`) to `−L` (as `c → ∞`); the
/// iteration is Halley's on `F` (Newton's step corrected by the curvature, `F''` in closed
/// form at no further logarithm) from the law's first-order expansion in `b` (below), kept
/// inside the bracket it narrows (where Halley's step leaves it Newton's is taken, and where
/// that leaves it too, a bisection, geometric while the bracket is open), and stops where the error Newton's step would leave, `(F''/2F') s²`,
/// is below 1e-12 of the flux's scale `|c| + |e|`. `p₁ < p₂` is the mirror image
/// (`c(p₁, p₂, b) = −c(p₂, p₁, −b)`). Where `|β| = |b| L/a` is below 1e-4 of the larger
/// pressure (the piston turning, or a wide gap) the law's expansion to first order in `b` is
/// returned, `c = a (p₁² − p₂²)/(2L) + b p̄` with the Poiseuille profile's mean pressure
/// `p̄ = (2/3)(p₁³ − p₂³)/(p₁² − p₂²)` (from integrating the gap law over the land,
/// `p₁² − p₂² = (2L/a) c − (2b/a) ∫p ds`); its error is of the order of `(β/p)²`, below 1e-8.
pub fn couette_poiseuille_flux(a: f64, b: f64, length: f64, p1: f64, p2: f64) -> f64 {
    couette_poiseuille_root(a, b, length, p1, p2, f64::NAN).c
}

/// A root of the gap law (models.md §2) as [`couette_poiseuille_root`] finds it.
#[derive(Clone, Copy, Debug)]
struct GapRoot {
    /// `c = G R T_w` \[Pa m²/s\].
    c: f64,
    /// The root's place in its bracket [-] (NaN where the law's expansion was returned).
    y: f64,
    /// Iterations taken (0 for the expansion; read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    iterations: u32,
}

/// [`couette_poiseuille_flux`] started from a previous root's place in its bracket, with that
/// place of this root: `y = (c − e)/(|b| |p₁ − p₂|)` [-], the root's distance
/// from the bracket's edge `e` in units of the Couette flux of the pressure difference (NaN
/// where the law's expansion was returned). Between nearby states `y` moves little even where
/// the edge moves by more than the root's distance from it (the drag-dominated regime, where
/// the root lies within 1e-3 of the edge), so a previous `y` is a good start where a previous
/// `c` may lie outside the new bracket. A NaN or non-positive `guess_y` starts from the
/// expansion.
fn couette_poiseuille_root(a: f64, b: f64, length: f64, p1: f64, p2: f64, guess_y: f64) -> GapRoot {
    if p1 < p2 {
        let root = couette_poiseuille_root(a, -b, length, p2, p1, guess_y);
        return GapRoot { c: -root.c, ..root };
    }
    let poiseuille = a * (p1 * p1 - p2 * p2) / (2.0 * length);
    // first order in b: the wall drags the Poiseuille profile's mean pressure,
    // ∫p ds/L = (2/3)(p₁³ − p₂³)/(p₁² − p₂²) for p² linear in s
    let first_order = poiseuille + b * (2.0 / 3.0) * (p1 * p1 + p1 * p2 + p2 * p2) / (p1 + p2);
    if a <= 0.0 || (b * length).abs() <= 1e-4 * p1 * a {
        return GapRoot {
            c: first_order,
            y: f64::NAN,
            iterations: 0,
        };
    }
    if p1 == p2 {
        // uniform pressure: plain Couette flow
        return GapRoot {
            c: b * p1,
            y: f64::NAN,
            iterations: 0,
        };
    }
    let edge = (b * p1).max(b * p2);
    // F, F' and F''/(2F') at c = edge + d, d > 0; ln((b p₂ − c)/(b p₁ − c)) as ln_1p of its
    // excess over 1
    let f = |d: f64| {
        let c = edge + d;
        let (g1, g2) = (1.0 / (b * p1 - c), 1.0 / (b * p2 - c));
        let ln = (b * (p2 - p1) * g1).ln_1p();
        let val = (a / b) * ((p2 - p1) + (c / b) * ln) - length;
        // dL/dc and d²L/dc² of L = ln((b p₂ − c)/(b p₁ − c))
        let (dl, d2l) = (g1 - g2, g1 * g1 - g2 * g2);
        let slope = (a / (b * b)) * (ln + c * dl);
        let half_curvature = 0.5 * (2.0 * dl + c * d2l) / (ln + c * dl);
        (val, slope, half_curvature)
    };
    // F > 0 at lo, F < 0 at hi (hi = ∞: not found yet)
    let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
    let unit = b.abs() * (p1 - p2);
    let mut d = if guess_y > 0.0 {
        guess_y * unit
    } else {
        first_order - edge
    };
    if d.is_nan() || d <= 0.0 {
        d = 1e-3 * (b * (p1 - p2)).abs().max(1e-300);
    }
    // no closer to the edge than `c − e` can be told from rounding (a stale guess could start
    // where `c` equals the edge in floating point)
    d = d.max(1e-12 * edge.abs());
    let root = |d: f64, iterations: u32| GapRoot {
        c: edge + d,
        y: d / unit,
        iterations,
    };
    for iteration in 1..=MAX_ITERATIONS {
        let (val, slope, half_curvature) = f(d);
        if !val.is_finite() {
            // too close to the edge for the logarithm: move away
            lo = d;
            d = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * d
            };
            continue;
        }
        if val == 0.0 {
            // landed on the root (common with a cubically converging step): taking it as a
            // bracket's end would reject every later step that overshoots it
            return root(d, iteration);
        }
        if val > 0.0 {
            lo = d;
        } else {
            hi = d;
        }
        // Halley's step, Newton's `s = F/F'` corrected by the curvature, `s/(1 − s F''/2F')`,
        // where the correction is one (F'' > 0 > F' in the bracket; far below the root near the
        // edge, `s F''/2F'` grows like the log of the distance still to go and the step would
        // turn backwards); else Newton's; else a bisection
        let s = val / slope;
        let halley = d - s / (1.0 - s * half_curvature);
        let newton = d - s;
        let inside = |x: f64| x > lo && x < hi;
        let next = if slope.is_finite() && s * half_curvature < 0.5 && inside(halley) {
            halley
        } else if slope.is_finite() && inside(newton) {
            newton
        } else if hi.is_finite() {
            (lo * hi).sqrt().max(0.5 * (lo + hi) * 1e-3)
        } else {
            2.0 * d
        };
        // The error Newton's step `s` would leave is `(F''/2F') s²`, and Halley's less (it
        // converges cubically): the root is taken where that bound is below 1e-12 of the flux's
        // scale, or where the step (Halley's or Newton's, or one inside a closed bracket) no
        // longer changes `c` in its last digits. The scale is the root and the bracket's edge
        // (the Couette flux b·p): where the drag balances the leak the root passes through zero,
        // and a test relative to the root alone would ask for digits it does not have. (A test
        // on the step's size alone is not enough near the edge, where the curvature is of the
        // order of 1/d.)
        let scale = (edge + next).abs() + edge.abs();
        let step = next - d;
        let converging = next == halley || next == newton;
        if (converging && (half_curvature * s * s).abs() <= 1e-12 * scale)
            || ((converging || hi.is_finite()) && step.abs() <= 1e-15 * scale)
        {
            return root(next, iteration);
        }
        d = next;
    }
    root(d, MAX_ITERATIONS)
}

/// Iterations [`couette_poiseuille_root`] allows itself: far more than it takes (two or three
/// from a warm start, at most about 20 from the cold fallback start or a stale guess; the tests).
const MAX_ITERATIONS: u32 = 200;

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
        // the liner's speed relative to the piston, from a towards b (module docs: the frame)
        let w = -self.direction * k.v[self.body];
        let (d_p3, d_c, d_min) = self.land_gaps_cubed(x);
        if d_min <= 0.0 {
            return 0.0;
        }
        // gas constant of the upstream side (the leaking gas)
        let r = if a.p >= b.p { a.r } else { b.r };
        let root = self.gap_law_root(d_p3, d_c, a.p, b.p, w, self.warm.get());
        if root.y.is_finite() {
            // (where the law's expansion was taken the last solved root's place is kept)
            self.warm.set(root.y);
        }
        let m = std::f64::consts::PI * self.bore * root.c / (r * self.wall_temperature);
        let area = std::f64::consts::PI * self.bore * d_min;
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
        std::f64::consts::PI * self.bore * self.land_gaps_cubed(k.x[self.body]).2
    }
    fn reset_guess(&self) {
        self.warm.set(f64::NAN);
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

    /// Chamber states at one pressure on both sides of a gap, at the wall temperature.
    fn equal_states(p: f64) -> (PortState, PortState) {
        let st = PortState {
            p,
            t: 400.0,
            r: 287.0,
            gamma: 1.4,
            h: 0.0,
            rho: p / (287.0 * 400.0),
        };
        (st, st)
    }

    /// The Couette flux is the piston frame's: at equal pressures a piston moving towards its
    /// chamber at 4 m/s drags `ρ (U δ/2) π B` out of the chamber into the gap (in its frame the
    /// liner slides away from the chamber at 4 m/s, and the linear Couette profile carries half
    /// the wall's speed), and the expansion stroke as much back. Exact to rounding: the pressure
    /// term vanishes at equal pressures.
    #[test]
    fn the_compression_stroke_drags_gas_out_of_the_chamber() {
        let (bore, delta, p) = (7e-3, 20e-6, 300e3);
        let g = GapLeakage::new("gap", 0, bore, 5e-3, delta, delta, 9e-3, 0.0, 400.0, 1.0).unwrap();
        let (a, b) = equal_states(p);
        let rho = p / (287.0 * 400.0);
        let expected = rho * 4.0 * delta / 2.0 * std::f64::consts::PI * bore;
        let flow = |v: f64| {
            g.mass_flow(
                &a,
                &b,
                &Kinematics {
                    x: &[2e-3],
                    v: &[v],
                },
            )
        };
        // compression: x falls (the piston moves towards the head)
        let compression = flow(-4.0);
        assert!(
            (compression / expected - 1.0).abs() < 1e-12,
            "{compression} vs {expected}"
        );
        assert!((flow(4.0) + expected).abs() < 1e-12 * expected);
        // the compressor's gap runs the other way along x: its compression stroke is x rising
        let c = GapLeakage::new("c", 0, bore, 5e-3, delta, delta, 9e-3, 0.0, 400.0, -1.0).unwrap();
        let k = Kinematics {
            x: &[2e-3],
            v: &[4.0],
        };
        assert!((c.mass_flow(&a, &b, &k) / expected - 1.0).abs() < 1e-12);
    }

    /// Simpson's rule of `δ⁻ⁿ` over the land's span, the clearance sampled through `gap`.
    fn quadrature(g: &GapLeakage, lo: f64, hi: f64, n: i32) -> f64 {
        let m = 20_000;
        let h = (hi - lo) / f64::from(m);
        let f = |s: f64| g.gap(s).powi(-n);
        let mut sum = f(lo) + f(hi);
        for i in 1..m {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(lo + h * f64::from(i));
        }
        sum * h / 3.0
    }

    /// The land's effective gaps are the closed forms of the module docs: against Simpson's rule
    /// of `∫ds/δ³` and `∫ds/δ²` over the land's span inside the stroke, across its ends, beyond
    /// it and on the compressor's side (the land behind the edge, at lower x). The clearance's
    /// kinks at 0 and S cost Simpson's rule its order there, so it agrees to about 1e-8; 1e-7 is
    /// asked. A uniform gap gives itself.
    #[test]
    fn a_tapered_land_sees_the_gap_averaged_over_its_length() {
        let (len, stroke) = (4e-3, 9e-3);
        for (dir, x) in [
            (1.0, 0.1e-3),
            (1.0, 3e-3),
            (1.0, 7e-3),
            (1.0, 9.5e-3),
            (-1.0, 2e-3),
            (-1.0, 6e-3),
        ] {
            let g =
                GapLeakage::new("g", 0, 7e-3, len, 3e-6, 8e-6, stroke, 0.3, 450.0, dir).unwrap();
            let (lo, hi) = if dir > 0.0 {
                (x, x + len)
            } else {
                (x - len, x)
            };
            let (i2, i3) = (quadrature(&g, lo, hi, 2), quadrature(&g, lo, hi, 3));
            let (d_p, d_c, d_min) = g.land_gaps(x);
            assert!(
                ((len / i3).cbrt() / d_p - 1.0).abs() < 1e-7,
                "x = {x}, {dir}: δ_p"
            );
            assert!((i2 / i3 / d_c - 1.0).abs() < 1e-7, "x = {x}, {dir}: δ_c");
            assert_eq!(d_min, g.gap(lo).min(g.gap(hi)));
            // the averaged gap lies between the clearances at the land's two ends
            assert!(d_p >= d_min && d_p <= g.gap(lo).max(g.gap(hi)));
        }
        let uniform =
            GapLeakage::new("u", 0, 7e-3, len, 5e-6, 5e-6, stroke, 0.0, 450.0, 1.0).unwrap();
        assert_eq!(uniform.land_gaps(3e-3), (5e-6, 5e-6, 5e-6));
    }

    /// The exact steady flux through a tapered land, independently of the implicit law: the
    /// gap law `dp/ds = 12 μ (W δ p/2 − c)/(δ³ p)` (with `c = G R T_w`), as `d(p²)/ds`, shot
    /// from `p₁` at the chamber's end by RK4 (4000 steps), `c` found by bisection so that the
    /// far end is at `p₂`.
    /// For `p₁ > p₂` the root lies beyond `max(b p₁, b p₂)` with `b = W δ/2` at both ends
    /// (there `dp/ds < 0` all along); the far end's pressure falls as `c` grows.
    fn shot_flux(g: &GapLeakage, x: f64, p1: f64, p2: f64, w: f64, r: f64) -> f64 {
        let mu = viscosity(g.wall_temperature);
        let n = 4000;
        let h = g.length / f64::from(n);
        let end = |c: f64| {
            // in y = p², whose slope is smooth where p falls steeply: dy/ds = 2p dp/ds
            let dy = |s: f64, y: f64| {
                let d = g.gap(x + s);
                24.0 * mu * (0.5 * w * d * y.max(0.0).sqrt() - c) / (d * d * d)
            };
            let mut y = p1 * p1;
            for i in 0..n {
                let s = h * f64::from(i);
                let k1 = dy(s, y);
                let k2 = dy(s + h / 2.0, y + h / 2.0 * k1);
                let k3 = dy(s + h / 2.0, y + h / 2.0 * k2);
                let k4 = dy(s + h, y + h * k3);
                y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                if y.is_nan() || y <= 0.0 {
                    return f64::NEG_INFINITY;
                }
            }
            y.sqrt()
        };
        let b = |s: f64| 0.5 * w * g.gap(x + s);
        let mut lo = (b(0.0) * p1).max(b(g.length) * p2);
        let mut hi = lo.abs() + 1.0;
        while end(hi) > p2 {
            hi *= 2.0;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if end(mid) > p2 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi) / (r * g.wall_temperature)
    }

    /// The implicit law's Halley solution equals the bisection of `exact_mass_flux` for uniform
    /// gaps from 2 to 20 µm, pressures both ways from 110 kPa to 10 MPa and the wall at rest
    /// or sliding at ±0.1 and ±4 m/s (both solve the same equation, to 1e-10 where the drag's
    /// `β` is at least 1e-3 of the pressures: asked 1e-9). Against the RK4 shot of the gap law
    /// itself (an independent check of the implicit law's algebra, good to ~1e-9 with its 4000
    /// steps in `p²`) it agrees to 1e-7 asked, the creeping wall (1 mm/s, the first-order
    /// branch, where the bisection's `(a/b)[…]` cancels to ~1e-7 and is no reference) included.
    /// The branch joins the Halley solution continuously (1e-8 across its threshold).
    #[test]
    fn the_implicit_gap_law_is_solved_exactly() {
        let (len, tw, r) = (4e-3, 450.0, 287.0);
        for d in [2e-6, 3e-6, 5e-6, 10e-6, 20e-6] {
            let g = GapLeakage::new("g", 0, 7e-3, len, d, d, 9e-3, 0.0, tw, 1.0).unwrap();
            let pairs = [
                (110e3, 101_325.0),
                (500e3, 101_325.0),
                (10e6, 101_325.0),
                (101_325.0, 2e6),
            ];
            for (p1, p2) in pairs {
                for w in [-4.0, -0.1, -1e-3, 0.0, 1e-3, 0.1, 4.0] {
                    let newton = g.mass_flux(d, d, p1, p2, w, r);
                    // the drag's pressure β = 6 μ W L/δ² against the pressures
                    let beta = 6.0 * viscosity(tw) * w.abs() * len / (d * d);
                    if w == 0.0 || beta >= 1e-3 * p1.max(p2) {
                        let bisection = exact_mass_flux(d, len, p1, p2, w, r, tw);
                        assert!(
                            (newton / bisection - 1.0).abs() < 1e-9,
                            "δ = {d}, {p1} → {p2}, W = {w}: {newton} vs {bisection}"
                        );
                    }
                    if p1 > p2 {
                        let shot = shot_flux(&g, 0.0, p1, p2, w, r);
                        assert!(
                            (newton / shot - 1.0).abs() < 1e-7,
                            "δ = {d}, {p1}, W = {w}: {newton} vs shot {shot}"
                        );
                    }
                }
            }
        }
        // across the first-order branch's threshold |b| L = 1e-4 p₁ a
        let (a, p1, p2) = (1e-18, 2e6, 101_325.0);
        let b = 1e-4 * p1 * a / len;
        for side in [-1.0, 1.0] {
            let below = couette_poiseuille_flux(a, side * b * (1.0 - 1e-9), len, p1, p2);
            let above = couette_poiseuille_flux(a, side * b * (1.0 + 1e-9), len, p1, p2);
            assert!((below / above - 1.0).abs() < 1e-8, "{below} vs {above}");
        }
    }

    /// The simulation starts each solve from the previous one's place in the bracket. Along a
    /// cycle-like path (1 to 50 bar against 1 atm, the wall sliding at up to ±4 m/s, 3 µm, in
    /// 4000 steps, about a Runge–Kutta stage's change of state each) the warm-started root is
    /// the cold one to 1e-11 of the flux's scale (both stop where Newton's error bound is below
    /// 1e-12 of it, but near the first-order branch the law's own rounding, about ε p/|β|, is
    /// 2e-12: measured 2.1e-12) in fewer iterations (measured 0.84 of them; asked 0.9). Where
    /// the drag balances the leak, the flux passing through zero, the stopping test, scaled by
    /// the bracket's edge as well as by the root, ends the iteration within a few steps
    /// (measured 3; a test relative to the root alone took up to 26 there). Roots the iteration
    /// lands on exactly, and stale starting points (y from 1e-30, where `c` equals the edge in
    /// floating point, to 1e6), are found to 1e-11 of the scale of the bisection's (good to
    /// ~1e-14 of it) within 25 iterations (measured at most 18).
    #[test]
    fn warm_started_roots_are_the_cold_roots_in_fewer_iterations() {
        let (len, d, mu) = (4e-3, 3e-6, viscosity(450.0));
        let a = d * d * d / (12.0 * mu);
        let n = 4000;
        let (mut warm_its, mut cold_its, mut worst) = (0, 0, 0.0_f64);
        let mut y = f64::NAN;
        for i in 0..n {
            let phase = std::f64::consts::TAU * i as f64 / n as f64;
            let p1 = 101_325.0 + 4.9e6 * 0.5 * (1.0 + phase.cos()).powi(3) / 4.0;
            let (p2, b) = (101_325.0, 0.5 * 4.0 * phase.sin() * d);
            let cold = couette_poiseuille_root(a, b, len, p1, p2, f64::NAN);
            let warm = couette_poiseuille_root(a, b, len, p1, p2, y);
            y = warm.y;
            let scale = cold.c.abs() + b.abs() * p1;
            worst = worst.max((warm.c - cold.c).abs() / scale);
            warm_its += warm.iterations;
            cold_its += cold.iterations;
        }
        assert!(worst < 1e-11, "warm and cold roots {worst:e} apart");
        assert!(
            (warm_its as f64) < 0.9 * cold_its as f64,
            "{warm_its} iterations warm, {cold_its} cold"
        );
        // zero flux: p1 = 500 kPa leaking out against the drag of the liner sliding inwards,
        // the speed at which the flux changes sign found by bisection on the cold root
        let (p1, p2) = (500e3, 101_325.0);
        let flux = |w: f64| couette_poiseuille_root(a, 0.5 * w * d, len, p1, p2, f64::NAN);
        let (mut lo, mut hi) = (-10.0, 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if flux(mid).c > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut most = 0;
        for k in -50..=50 {
            let root = flux(lo * (1.0 + 1e-9 * k as f64));
            most = most.max(root.iterations);
        }
        assert!(most <= 8, "{most} iterations at zero flux");
        // roots the iteration once landed on exactly, and stale or far-off starting points
        // (a root exponentially close to the edge: y of 1e-30 needs |β| − Δp ≳ 70 p)
        let cases = [
            (3.5079714845337094e-12, -1e-4, 2e5, f64::NAN),
            (2.8063771876269665e-14, 4e-6, 5e5, 1.0),
            (3.5079714845337094e-12, -5e-6, 1.1e5, 1e-12),
            (3.5079714845337094e-12, -1e-4, 5e6, 1e-30),
            (3.5079714845337094e-12, -1e-4, 5e6, 1e6),
            (2.8063771876269665e-14, 4e-6, 5e5, 1e-30),
            (2.8063771876269665e-14, 4e-6, 5e5, 1e4),
        ];
        for (a, b, p1, y) in cases {
            let p2 = 101_325.0;
            let root = couette_poiseuille_root(a, b, len, p1, p2, y);
            // the bisection of the same law, from the gap and the wall speed these a and b mean
            // (it returns c/(R T_w): here R = 1 and T_w = 450 K)
            let delta = (12.0 * mu * a).cbrt();
            let bisection =
                450.0 * exact_mass_flux(delta, len, p1, p2, 2.0 * b / delta, 1.0, 450.0);
            let scale = bisection.abs() + b.abs() * p1;
            assert!(
                (root.c - bisection).abs() < 1e-11 * scale && root.iterations <= 25,
                "a {a:e}, b {b:e}, p1 {p1:e}, y {y:e}: {} ({} iterations) against {bisection}",
                root.c,
                root.iterations
            );
        }
    }

    /// Why the simulation solves the implicit law: at the engine's gaps the superposition is far
    /// off. At 3 µm, 4 mm, 500 kPa and 4 m/s against the piston's leak, the drag holds
    /// `β = 6 μ W L/δ² ≈ 2.6 bar` across the land, and the superposition is 5–15 % off the
    /// exact flux (measured 11 %); at models.md's 20 µm the same case is within 0.3 %.
    #[test]
    fn the_superposition_fails_at_the_engines_gaps() {
        let (len, tw, r) = (4e-3, 450.0, 287.0);
        let rel = |d: f64| {
            let g = GapLeakage::new("g", 0, 7e-3, len, d, d, 9e-3, 0.0, tw, 1.0).unwrap();
            let exact = g.mass_flux(d, d, 500e3, 101_325.0, -4.0, r);
            (g.explicit_mass_flux(d, 500e3, 101_325.0, -4.0, r) / exact - 1.0).abs()
        };
        assert!(rel(3e-6) > 0.05 && rel(3e-6) < 0.15, "{}", rel(3e-6));
        assert!(rel(20e-6) < 3e-3, "{}", rel(20e-6));
    }

    /// Over a tapered land the flux with the two effective gaps of `land_gaps` against the RK4
    /// shot through the taper itself, for the preset's kind of taper (3 → 4 µm over the
    /// stroke, the land 4 mm) and a strong one (3 → 8 µm), p₁ = 110 kPa … 10 MPa, W = 0, ±4 m/s,
    /// the land at TDC, mid-stroke and near BDC. With the wall at rest the effective gap is
    /// exact (1e-6 asked of the shot's accuracy). With it sliding, the land is a compressible
    /// slider bearing: its drag builds a pressure along a taper that the uniform law with
    /// averaged gaps only approximates (exact for the incompressible bearing, `δ_c` being its
    /// classical `2δ_aδ_b/(δ_a + δ_b)`). Measured: at the preset's taper at most 2.2 % (at
    /// 110 kPa, where the drag's flux dominates a small pressure-driven one) and 0.9 % from
    /// 500 kPa up; at the strong taper 18 % at 110 kPa and TDC, 2.1 % from 500 kPa up. The
    /// bounds asked are those, rounded up.
    #[test]
    fn a_tapered_land_leaks_as_the_exact_steady_flow() {
        for (gap_bdc, low, high) in [(4e-6, 0.025, 0.01), (8e-6, 0.2, 0.025)] {
            let g =
                GapLeakage::new("g", 0, 7e-3, 4e-3, 3e-6, gap_bdc, 9e-3, 0.0, 450.0, 1.0).unwrap();
            for x in [0.1e-3, 4e-3, 7e-3] {
                let (d_p, d_c, _) = g.land_gaps(x);
                for p1 in [110e3, 500e3, 2e6, 10e6] {
                    for w in [-4.0, 0.0, 4.0] {
                        let shot = shot_flux(&g, x, p1, 101_325.0, w, 287.0);
                        let flux = g.mass_flux(d_p, d_c, p1, 101_325.0, w, 287.0);
                        let rel = (flux / shot - 1.0).abs();
                        let bound = if w == 0.0 {
                            1e-6
                        } else if p1 < 500e3 {
                            low
                        } else {
                            high
                        };
                        assert!(
                            rel < bound,
                            "taper to {gap_bdc}, x = {x}, p1 = {p1}, W = {w}: {rel}"
                        );
                    }
                }
            }
        }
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
