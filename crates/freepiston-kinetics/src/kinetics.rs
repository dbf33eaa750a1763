//! Rates of progress, species production rates and their Jacobian with respect to the
//! concentrations, for the reactions of a [`Mechanism`].
//!
//! For reaction `j` with forward orders `o_kj`, reactant and product coefficients `ν'_kj`, `ν''_kj`:
//!
//! ```text
//! q_j   = f_j (k_f,j Π_k C_k^o_kj − k_r,j Π_k C_k^ν''_kj)        [mol/(m³ s)]
//! k_r,j = k_f,j / K_c,j  (reversible reactions; 0 otherwise)
//! f_j   = [M]_j for three-body reactions, 1 otherwise ([M] enters k_f of falloff reactions)
//! ω_k   = Σ_j (ν''_kj − ν'_kj) q_j                                [mol/(m³ s)]
//! ```
//!
//! With [`Workspace::clip_negative`], negative concentrations (integrator round-off) count as
//! zero in the mass-action products (used for piston compressions). The Jacobian `∂ω_i/∂C_k` is analytic (including the third-body and falloff dependence on
//! `[M]`; the Troe/SRI broadening factor's own dependence on `P_r` by a difference).

use crate::mechanism::{Mechanism, Rate, ThirdBody};
use crate::thermo::{ThermoAt, ThermoTable};
use freepiston_gas::{P_REF, R_U};

/// One concentration factor of a rate law.
#[derive(Clone, Copy, Debug)]
struct Term {
    k: usize,
    order: f64,
}

/// `c^o`; with `clip`, negative concentrations (round-off of the integrator, at the level of
/// its absolute tolerance) count as 0: otherwise an even power of a slightly negative
/// concentration consumes it further, which can run away in a cold, expanding charge.
#[inline]
fn pow_order(c: f64, o: f64, clip: bool) -> f64 {
    let c = if clip { c.max(0.0) } else { c };
    if o == 1.0 {
        c
    } else if o == 2.0 {
        c * c
    } else if o == 3.0 {
        c * c * c
    } else {
        c.max(0.0).powf(o)
    }
}

/// `d(c^o)/dc`.
#[inline]
fn dpow_order(c: f64, o: f64, clip: bool) -> f64 {
    if clip && c < 0.0 {
        return 0.0;
    }
    if o == 1.0 {
        1.0
    } else if o == 2.0 {
        2.0 * c
    } else if o == 3.0 {
        3.0 * c * c
    } else {
        o * c.max(1e-300).powf(o - 1.0)
    }
}

#[derive(Clone, Debug)]
struct CompiledReaction {
    fwd: Vec<Term>,
    rev: Vec<Term>,
    net: Vec<(usize, f64)>,
    /// Σ ν'' − Σ ν' (stoichiometric).
    dnu: f64,
    reversible: bool,
    rate: Rate,
    third_body: Option<ThirdBody>,
}

/// Compiled reaction set of a mechanism, ready for fast evaluation.
#[derive(Clone, Debug)]
pub struct Kinetics {
    n: usize,
    molar_masses: Vec<f64>,
    thermo: ThermoTable,
    reactions: Vec<CompiledReaction>,
}

/// Scratch space of one evaluation (kept between the rate and Jacobian evaluations of a state).
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    /// Thermo at the last temperature.
    pub thermo: ThermoAt,
    kf: Vec<f64>,
    inv_kc: Vec<f64>,
    mult: Vec<f64>,
    dkf_dm: Vec<f64>,
    pf: Vec<f64>,
    pr: Vec<f64>,
    /// Rates of progress [mol/(m³ s)].
    pub q: Vec<f64>,
    dq: Vec<(usize, f64)>,
    /// Count negative concentrations as zero in the mass-action products.
    pub clip_negative: bool,
}

impl Kinetics {
    /// Compile the reactions of `mech`.
    pub fn new(mech: &Mechanism) -> Kinetics {
        let reactions = mech
            .reactions
            .iter()
            .map(|r| {
                let mut net: Vec<(usize, f64)> = Vec::new();
                for &(k, c) in &r.reactants {
                    net.push((k, -c));
                }
                for &(k, c) in &r.products {
                    match net.iter_mut().find(|(j, _)| *j == k) {
                        Some(e) => e.1 += c,
                        None => net.push((k, c)),
                    }
                }
                net.retain(|(_, c)| *c != 0.0);
                CompiledReaction {
                    fwd: r
                        .orders
                        .iter()
                        .map(|&(k, order)| Term { k, order })
                        .collect(),
                    rev: r
                        .products
                        .iter()
                        .map(|&(k, order)| Term { k, order })
                        .collect(),
                    net,
                    dnu: r.products.iter().map(|p| p.1).sum::<f64>()
                        - r.reactants.iter().map(|p| p.1).sum::<f64>(),
                    reversible: r.reversible,
                    rate: r.rate.clone(),
                    third_body: r.third_body.clone(),
                }
            })
            .collect();
        Kinetics {
            n: mech.n_species(),
            molar_masses: mech.molar_masses.clone(),
            thermo: mech.thermo.clone(),
            reactions,
        }
    }

    /// Number of species.
    pub fn n_species(&self) -> usize {
        self.n
    }

    /// Molar masses [kg/mol], in species order.
    pub fn molar_masses(&self) -> &[f64] {
        &self.molar_masses
    }

    /// Number of reactions.
    pub fn n_reactions(&self) -> usize {
        self.reactions.len()
    }

    /// The species thermo table.
    pub fn thermo(&self) -> &ThermoTable {
        &self.thermo
    }

    /// A workspace sized for this mechanism.
    pub fn workspace(&self) -> Workspace {
        let m = self.reactions.len();
        Workspace {
            thermo: ThermoAt::default(),
            kf: vec![0.0; m],
            inv_kc: vec![0.0; m],
            mult: vec![1.0; m],
            dkf_dm: vec![0.0; m],
            pf: vec![0.0; m],
            pr: vec![0.0; m],
            q: vec![0.0; m],
            dq: Vec::with_capacity(16),
            clip_negative: false,
        }
    }

    /// Production rates `ω_k` [mol/(m³ s)] at temperature `t` \[K\] and concentrations `c`
    /// [mol/m³], written to `wdot`. Leaves in `ws` what [`Kinetics::jacobian`] needs.
    pub fn production_rates(&self, t: f64, c: &[f64], ws: &mut Workspace, wdot: &mut [f64]) {
        if ws.thermo.t != t || ws.thermo.g_rt.len() != self.n {
            self.thermo.eval(t, &mut ws.thermo);
        }
        let ln_t = t.ln();
        let inv_t = 1.0 / t;
        let c_tot: f64 = c.iter().sum();
        let p = c_tot * R_U * t;
        let ln_c0 = (P_REF / (R_U * t)).ln();
        wdot.iter_mut().for_each(|w| *w = 0.0);
        let g = &ws.thermo.g_rt;
        let clip = ws.clip_negative;
        for (j, r) in self.reactions.iter().enumerate() {
            let mut mult = 1.0;
            let mut dkf_dm = 0.0;
            let kf = match &r.rate {
                Rate::Elementary(a) => a.eval(ln_t, inv_t),
                Rate::ThreeBody(a) => {
                    mult = r
                        .third_body
                        .as_ref()
                        .map_or(c_tot, |tb| tb.concentration(c, c_tot));
                    a.eval(ln_t, inv_t)
                }
                Rate::Falloff(f) => {
                    let m = r
                        .third_body
                        .as_ref()
                        .map_or(c_tot, |tb| tb.concentration(c, c_tot));
                    let (k, dk) = f.eval(ln_t, inv_t, t, m);
                    dkf_dm = dk;
                    k
                }
                Rate::Plog(pl) => pl.eval(ln_t, inv_t, p),
            };
            let mut pf = 1.0;
            for term in &r.fwd {
                pf *= pow_order(c[term.k], term.order, clip);
            }
            let (pr, inv_kc) = if r.reversible {
                let mut dg = 0.0;
                for &(k, nu) in &r.net {
                    dg += nu * g[k];
                }
                // 1/Kc = exp(Δg/RT) (P_ref/(R T))^(−Δν)
                let inv_kc = (dg - r.dnu * ln_c0).exp();
                let mut pr = 1.0;
                for term in &r.rev {
                    pr *= pow_order(c[term.k], term.order, clip);
                }
                (pr, inv_kc)
            } else {
                (0.0, 0.0)
            };
            let q = mult * kf * (pf - inv_kc * pr);
            ws.kf[j] = kf;
            ws.inv_kc[j] = inv_kc;
            ws.mult[j] = mult;
            ws.dkf_dm[j] = dkf_dm;
            ws.pf[j] = pf;
            ws.pr[j] = pr;
            ws.q[j] = q;
            for &(k, nu) in &r.net {
                wdot[k] += nu * q;
            }
        }
    }

    /// The entries `(i, k)` of `∂ω_i/∂C_k` that [`Kinetics::jacobian`] can make non-zero at
    /// some state: for each reaction, each species whose amount it changes against each
    /// species of its rate laws, and against every species (or those with a non-default
    /// efficiency) through a third body. The structure of the mechanism, not the values at one
    /// state, where a rate of a species not yet formed is zero; unsorted, with repeats.
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for r in &self.reactions {
            let laws: Vec<usize> = r
                .fwd
                .iter()
                .chain(if r.reversible { &r.rev[..] } else { &[] })
                .map(|term| term.k)
                .collect();
            for &(i, _) in &r.net {
                out.extend(laws.iter().map(|&k| (i, k)));
                if let Some(tb) = &r.third_body {
                    if tb.default_efficiency != 0.0 {
                        out.extend((0..self.n).map(|k| (i, k)));
                    } else {
                        out.extend(tb.deltas.iter().map(|&(k, _)| (i, k)));
                    }
                }
            }
        }
        out
    }

    /// Add `∂ω_i/∂C_k` [1/s] into the row-major dense matrix `jac` (row stride `stride`, block
    /// offset `(row0, col0)`): `jac[(row0 + i) * stride + col0 + k] += ∂ω_i/∂C_k`. Requires a
    /// preceding [`Kinetics::production_rates`] at the same state (it reuses the rate
    /// constants left in `ws`).
    pub fn jacobian(
        &self,
        c: &[f64],
        ws: &mut Workspace,
        jac: &mut [f64],
        stride: usize,
        row0: usize,
        col0: usize,
    ) {
        let mut dq = std::mem::take(&mut ws.dq);
        let clip = ws.clip_negative;
        for (j, r) in self.reactions.iter().enumerate() {
            dq.clear();
            let kf = ws.kf[j];
            let mult = ws.mult[j];
            // forward law
            for (s, term) in r.fwd.iter().enumerate() {
                let mut d = dpow_order(c[term.k], term.order, clip);
                for (u, other) in r.fwd.iter().enumerate() {
                    if u != s {
                        d *= pow_order(c[other.k], other.order, clip);
                    }
                }
                dq.push((term.k, mult * kf * d));
            }
            if r.reversible {
                let kr = kf * ws.inv_kc[j];
                for (s, term) in r.rev.iter().enumerate() {
                    let mut d = dpow_order(c[term.k], term.order, clip);
                    for (u, other) in r.rev.iter().enumerate() {
                        if u != s {
                            d *= pow_order(c[other.k], other.order, clip);
                        }
                    }
                    dq.push((term.k, -mult * kr * d));
                }
            }
            for &(i, nu) in &r.net {
                let row = (row0 + i) * stride + col0;
                for &(k, d) in &dq {
                    jac[row + k] += nu * d;
                }
            }
            // dependence on [M]
            let dq_dm = match &r.rate {
                Rate::ThreeBody(_) => kf * (ws.pf[j] - ws.inv_kc[j] * ws.pr[j]),
                Rate::Falloff(_) => ws.dkf_dm[j] * (ws.pf[j] - ws.inv_kc[j] * ws.pr[j]),
                _ => 0.0,
            };
            if dq_dm != 0.0 {
                if let Some(tb) = &r.third_body {
                    for &(i, nu) in &r.net {
                        let row = (row0 + i) * stride + col0;
                        let v = nu * dq_dm;
                        if tb.default_efficiency != 0.0 {
                            let d = v * tb.default_efficiency;
                            for x in &mut jac[row..row + self.n] {
                                *x += d;
                            }
                        }
                        for &(k, e) in &tb.deltas {
                            jac[row + k] += v * e;
                        }
                    }
                }
            }
        }
        ws.dq = dq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mech() -> Mechanism {
        let text = include_str!("../data/h2o2.yaml");
        Mechanism::from_yaml(text, None).unwrap()
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = mech();
        let kin = Kinetics::new(&m);
        let n = kin.n_species();
        let mut ws = kin.workspace();
        // a radical-rich state so that every reaction runs
        let c: Vec<f64> = (0..n).map(|k| 1.0 + 0.3 * k as f64).collect();
        let t = 1500.0;
        let mut w0 = vec![0.0; n];
        kin.production_rates(t, &c, &mut ws, &mut w0);
        let mut jac = vec![0.0; n * n];
        kin.jacobian(&c, &mut ws, &mut jac, n, 0, 0);
        for k in 0..n {
            let h = 1e-6 * c[k];
            let mut cp = c.clone();
            cp[k] += h;
            let mut cm = c.clone();
            cm[k] -= h;
            let (mut wp, mut wm) = (vec![0.0; n], vec![0.0; n]);
            kin.production_rates(t, &cp, &mut ws, &mut wp);
            kin.production_rates(t, &cm, &mut ws, &mut wm);
            for i in 0..n {
                let fd = (wp[i] - wm[i]) / (2.0 * h);
                let an = jac[i * n + k];
                let scale = fd
                    .abs()
                    .max(an.abs())
                    .max(1e-6 * w0.iter().map(|w| w.abs()).fold(0.0, f64::max));
                assert!(
                    (fd - an).abs() <= 1e-5 * scale + 1e-9,
                    "d w{i}/d c{k}: {an} vs {fd}"
                );
            }
        }
    }
}
