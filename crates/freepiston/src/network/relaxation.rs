//! Relaxed port flows: the pressure equalisation through open ports, kept off the integrator's
//! stability bound.
//!
//! **Why.** With a two-stroke's ports open, the cylinder's pressure follows the exhaust's and
//! the crankcase's within a few pascals: every port flow sits on the linear branch of its
//! nozzle law, `ṁ = G Δp` (models.md §7), with a conductance `G` so large that the pressure
//! difference relaxes in about a microsecond (an eigenvalue of about −1e6 1/s for the
//! `tian2009` preset). An explicit integrator must then take steps of a few microseconds for
//! the whole scavenging dwell, although nothing there changes faster than the piston
//! (docs/performance.md).
//!
//! **The relaxed law.** While a port flow `f` between nodes `a` and `b` is on its linear branch
//! (`Δp_f = p_a − p_b`, `|Δp_f| < (1 − π_l) p_up`), its flow is not `G_f Δp_f` but the flow that
//! makes the pressure difference relax towards that law with a time constant `τ`:
//!
//! ```text
//! d(Δp_f)/dt = −(Δp_f − ṁ_f / G_f) / τ          for every relaxed flow f.
//! ```
//!
//! The rate of change of a chamber's pressure is linear in its species and energy rates,
//! `dp/dt = [Σ_k (T R_k − (γ−1) u_k) dm_k/dt + (γ−1) dU/dt − p dV/dt] / V` (from `pV = T Σ m_k
//! R_k` and `U = Σ m_k u_k(T)`, with `R_k = ∂(m R)/∂m_k` of the chamber's medium: the species'
//! gas constant in a mixture, the common one in a perfect gas), and those rates are linear in each flow (piecewise: the
//! upstream side, and the short-circuit's `min(ṁ_ex, ṁ_tr)`, fix the gas carried), so the
//! conditions are a small linear system in the relaxed flows, solved exactly at every
//! evaluation. Written out for one flow it reads `ṁ = (G Δp + G τ D₀) / (1 + G τ |D₁|)`, with
//! `D₀` the rate of `Δp` without the flow and `D₁ = ∂(dΔp/dt)/∂ṁ < 0`: a weighted mean of the
//! quasi-steady law `G Δp` and of the flow `D₀/|D₁|` that holds `Δp` where it is.
//!
//! **Cost.** One assembly of the derivatives at trial flows (the plain laws') gives the rates
//! `D₀`; the sensitivities `D₁` are written out from the gas each flow carries; and the
//! derivatives at the solution are that assembly carried on along the same sensitivities
//! (exact within one regime), so a relaxed evaluation assembles once, like a plain one. A
//! solution that changes a flow's direction or the short-circuit's branch is solved again from
//! there (at most three rounds).
//!
//! **What it changes.** The fast eigenvalue `−G |D₁|` becomes about `−1/τ` (`−1e5` 1/s at
//! `τ = 10 µs`) wherever `G |D₁| τ ≫ 1`, and stays as it was where the port is too small to be
//! stiff (`ṁ → G Δp` as `G τ |D₁| → 0`, so a closing port joins its ordinary law smoothly).
//! Where the pressure difference leaves the linear branch the law switches back to the plain
//! one; off the slow manifold (the end of a blowdown) that is a jump in the flow, of the order of
//! the lag below (measured: blending the relaxation out towards the branch's edge saves
//! nothing). On
//! the slow manifold the flows are those of the unrelaxed law; what lags is the pressure
//! difference, by `τ d(Δp)/dt` (a few pascals in the dwell). Mass and energy are carried
//! exactly as before, so the audit is untouched. As `τ → 0` the law is the unrelaxed one;
//! `simulation.port_relaxation_time` sets `τ` (0 turns it off), and docs/performance.md
//! measures the convergence and the savings.
//!
//! Written by hand: this is a model-level reduction (an index reduction with a relaxation, as in
//! Baumgarte's stabilisation), not something an integrator crate provides.

use super::{Eval, Kinematics, Modes, Network, Node};

/// Most flows relaxed at once (a two-stroke has two ports; more are left to their own law).
const MAX_RELAXED: usize = 4;

impl Network {
    /// Replace the flows of every connector on its linear branch by the relaxed flows of the
    /// module documentation (in `e.mass_flow`). Returns whether `e.dy_probe` then holds the
    /// derivatives at those flows (else the caller assembles them). Leaves the flows as they are
    /// if the system is singular or its solution is not finite.
    pub(super) fn relax_port_flows(&self, e: &mut Eval, t: f64, y: &[f64], modes: &Modes) -> bool {
        let tau = self.port_relaxation;
        let nc = self.chambers.len();
        let port = |n: Node| match n {
            Node::Chamber(i) => i,
            Node::Boundary(j) => nc + j,
        };
        // the flows on their linear branch, with their conductances
        let mut fl = [usize::MAX; MAX_RELAXED];
        let mut g = [0.0; MAX_RELAXED];
        let mut nf = 0;
        {
            let kin = Kinematics { x: &e.x, v: &e.v };
            for (f, fc) in self.flows.iter().enumerate() {
                if nf == MAX_RELAXED {
                    break;
                }
                let (pa, pb) = (&e.ports[port(fc.a)], &e.ports[port(fc.b)]);
                if let Some(gf) = fc.element.linear_conductance(pa, pb, &kin) {
                    // (`0 < G < ∞`: two comparisons, cheaper than `is_finite`'s classification)
                    if gf > 0.0 && gf < f64::INFINITY {
                        fl[nf] = f;
                        g[nf] = gf;
                        nf += 1;
                    }
                }
            }
        }
        if nf == 0 {
            return false;
        }
        let l = &self.layout;
        let ns = l.species;
        // dp/dt coefficients of each chamber a relaxed flow touches, per chamber
        // `[c_0 … c_{ns−1}, c_U, c_V]`: dp/dt = Σ_k c_k dm_k/dt + c_U dU/dt + c_V
        let stride = ns + 2;
        let mut coef = std::mem::take(&mut e.pcoef);
        coef.resize(nc * stride, 0.0);
        let mut computed = 0u64; // chambers below 64 whose coefficients are set
        for &f in &fl[..nf] {
            let fc = &self.flows[f];
            for n in [fc.a, fc.b] {
                let Node::Chamber(i) = n else { continue };
                if i < 64 && computed & (1 << i) != 0 {
                    continue;
                }
                if i < 64 {
                    computed |= 1 << i;
                }
                let ce = &e.chambers[i];
                let gm1 = ce.props.r / ce.props.cv;
                let inv_v = 1.0 / ce.volume;
                let med = &self.chambers[i].medium;
                let c = &mut coef[i * stride..(i + 1) * stride];
                let r = &self.species_gas_constants[i * ns..(i + 1) * ns];
                // c_k = (T R_k − (γ−1) u_k) / V, with the u_k written into c first
                med.species_u_all(ce.temperature, &mut c[..ns]);
                for (ck, r_k) in c[..ns].iter_mut().zip(r) {
                    *ck = (ce.temperature * r_k - gm1 * *ck) * inv_v;
                }
                c[ns] = gm1 * inv_v;
                c[ns + 1] = -ce.pressure * ce.dvdt * inv_v;
            }
        }
        // dp/dt of a node from the derivatives `dy`
        let rate = |n: Node, dy: &[f64]| -> f64 {
            let Node::Chamber(i) = n else { return 0.0 };
            let o = l.chamber[i];
            let c = &coef[i * stride..(i + 1) * stride];
            c[ns + 1]
                + c[..=ns]
                    .iter()
                    .zip(&dy[o..=o + ns])
                    .map(|(ck, d)| ck * d)
                    .sum::<f64>()
        };
        // the rate of dp/dt of a node per unit flow of gas (mass fractions `yk`, enthalpy `h`)
        // into it
        let per_unit = |n: Node, yk: &[f64], h: f64| -> f64 {
            let Node::Chamber(i) = n else { return 0.0 };
            let c = &coef[i * stride..(i + 1) * stride];
            c[ns] * h + c[..ns].iter().zip(yk).map(|(ck, y)| ck * y).sum::<f64>()
        };
        let mut dy = std::mem::take(&mut e.dy_probe);
        dy.resize(l.len, 0.0);
        let flow_of = |m: &[f64; MAX_RELAXED], e: &Eval, f: usize| {
            fl[..nf]
                .iter()
                .position(|&h| h == f)
                .map_or(e.mass_flow[f], |q| m[q])
        };
        let mut m0 = [0.0; MAX_RELAXED];
        for q in 0..nf {
            m0[q] = e.mass_flow[fl[q]];
        }
        let mut sol = m0;
        let mut solved = false;
        // whether `dy` ends as the derivatives at the solution
        let mut final_dy = false;
        for _round in 0..3 {
            // the rates of the pressure differences at the trial flows m0
            for q in 0..nf {
                e.mass_flow[fl[q]] = m0[q];
            }
            self.assemble(e, t, y, modes, &mut dy);
            let mut d0 = [0.0; MAX_RELAXED];
            for q in 0..nf {
                let fc = &self.flows[fl[q]];
                d0[q] = rate(fc.a, &dy) - rate(fc.b, &dy);
            }
            // ∂(dp_n/dt)/∂ṁ_r for the (up to four) nodes each flow r feeds, in the trial
            // flows' regime: −(gas carried) at a, +(its share) at b, and the short-circuit
            // coupling of an exhaust with its transfer flow (while both flow forward, the
            // transfer flow delivers ṁ_tr − σ min(ṁ_ex, ṁ_tr) into the cylinder and the rest to
            // the exhaust's far side).
            let mut feeds = [[(Node::Boundary(0), 0.0); 4]; MAX_RELAXED];
            for r in 0..nf {
                let f = fl[r];
                let fc = &self.flows[f];
                let car = self.carried(e, y, f, m0[r]);
                let yk = self.carried_fractions(e, car.source);
                let (into_a, into_b) = (per_unit(fc.a, yk, car.h), per_unit(fc.b, yk, car.h));
                let mut share_b = 1.0;
                for (fx, fcx) in self.flows.iter().enumerate() {
                    let Some(sc) = &fcx.scavenging else { continue };
                    if sc.transfer == f && m0[r] > 0.0 {
                        let m_ex = flow_of(&m0, e, fx);
                        if m_ex > 0.0 && m_ex >= m0[r] {
                            share_b = 1.0 - sc.short_circuit;
                            feeds[r][2] = (fcx.b, sc.short_circuit * per_unit(fcx.b, yk, car.h));
                        }
                    }
                }
                feeds[r][0] = (fc.a, -into_a);
                feeds[r][1] = (fc.b, share_b * into_b);
                if let (Some(sc), true) = (&fc.scavenging, m0[r] > 0.0) {
                    let tr = sc.transfer;
                    let m_tr = flow_of(&m0, e, tr);
                    if m_tr > 0.0 && m0[r] < m_tr {
                        let ft = &self.flows[tr];
                        let car_t = self.carried(e, y, tr, m_tr);
                        let yt = self.carried_fractions(e, car_t.source);
                        feeds[r][3] = (ft.b, -sc.short_circuit * per_unit(ft.b, yt, car_t.h));
                        if feeds[r][2].1 == 0.0 {
                            feeds[r][2] = (fc.b, sc.short_circuit * per_unit(fc.b, yt, car_t.h));
                        }
                    }
                }
            }
            // J[q][r] = ∂(dΔp_q/dt)/∂ṁ_r, and the conditions
            // Σ_r J[q][r] (ṁ_r − m0_r) + d0_q = −(Δp_q − ṁ_q/G_q)/τ as the augmented matrix `a`
            let mut a = [[0.0; MAX_RELAXED + 1]; MAX_RELAXED];
            for q in 0..nf {
                let fq = &self.flows[fl[q]];
                let dp = e.ports[port(fq.a)].p - e.ports[port(fq.b)].p;
                let mut rhs = -dp / tau - d0[q];
                for r in 0..nf {
                    let j: f64 = feeds[r]
                        .iter()
                        .map(|&(n, d)| {
                            let mut v = 0.0;
                            if n == fq.a {
                                v += d;
                            }
                            if n == fq.b {
                                v -= d;
                            }
                            v
                        })
                        .sum();
                    a[q][r] = j;
                    rhs += j * m0[r];
                }
                a[q][q] -= 1.0 / (g[q] * tau);
                a[q][MAX_RELAXED] = rhs;
            }
            let Some(m) = solve(&mut a, nf) else { break };
            sol = m;
            solved = true;
            // the same regime (directions, short-circuit branch) as the trial flows: done
            // (a flow's direction has three states: the upstream side is a's for a zero flow, as
            // in `carried`, but a zero flow carries nothing and starts no short-circuit)
            let regime = |m: &[f64; MAX_RELAXED]| {
                let mut key = 0u64;
                for &mq in &m[..nf] {
                    key = key * 3 + u64::from(mq >= 0.0) + u64::from(mq > 0.0);
                }
                for (fx, fcx) in self.flows.iter().enumerate() {
                    if let Some(sc) = &fcx.scavenging {
                        key = key * 2 + u64::from(flow_of(m, e, fx) < flow_of(m, e, sc.transfer));
                    }
                }
                key
            };
            let same = regime(&sol) == regime(&m0);
            if same {
                // `dy` holds the derivatives at the trial flows m0, affine in the flows within
                // this regime: carry them on to the solution
                for r in 0..nf {
                    let dm = sol[r] - m0[r];
                    if dm != 0.0 {
                        self.add_flow_change(e, y, &mut dy, fl[r], dm);
                    }
                }
                final_dy = true;
                break;
            }
            m0 = sol;
        }
        for q in 0..nf {
            e.mass_flow[fl[q]] = if solved { sol[q] } else { e.mass_flow[fl[q]] };
        }
        if !solved {
            // (the trial flows were written back above: restore the ordinary law's)
            let kin = Kinematics { x: &e.x, v: &e.v };
            for &f in &fl[..nf] {
                let fc = &self.flows[f];
                e.mass_flow[f] =
                    fc.element
                        .mass_flow(&e.ports[port(fc.a)], &e.ports[port(fc.b)], &kin);
            }
        }
        e.dy_probe = dy;
        e.pcoef = coef;
        final_dy
    }

    /// Add to `dy` the change of the derivatives when connector `f`'s flow changes by `dm` from
    /// `e.mass_flow` (the flows of the assembly `dy` came from), within one regime: the gas it carries
    /// into and out of its chambers, its accumulators, and the short-circuit coupling of an
    /// exhaust with its transfer flow (the affine dependence [`Network::assemble`] has on one
    /// flow while no flow changes direction and no `min(ṁ_ex, ṁ_tr)` switches branch).
    fn add_flow_change(&self, e: &mut Eval, y: &[f64], dy: &mut [f64], f: usize, dm: f64) {
        let l = &self.layout;
        // gas `(Y, h, fresh)` times `w` into node n
        let put = |dy: &mut [f64], e: &Eval, n: Node, car: &super::Carried, w: f64| {
            if let Node::Chamber(i) = n {
                let yk = self.carried_fractions(e, car.source);
                super::add_gas(&mut dy[l.chamber[i]..], w, yk, car.h, car.fresh);
            }
        };
        let fc = &self.flows[f];
        let m_f = e.mass_flow[f];
        let car = self.carried(e, y, f, m_f);
        // the share of a transfer flow that some exhaust short-circuits on to its far side
        let mut share_b = 1.0;
        for (fx, fcx) in self.flows.iter().enumerate() {
            let Some(sc) = &fcx.scavenging else { continue };
            let m_ex = e.mass_flow[fx];
            if sc.transfer == f && m_f > 0.0 && m_ex > 0.0 && m_ex >= m_f {
                share_b = 1.0 - sc.short_circuit;
                put(dy, e, fcx.b, &car, sc.short_circuit * dm);
                let ob = l.bypass[f];
                dy[ob] += sc.short_circuit * dm;
                dy[ob + 1] += sc.short_circuit * dm * car.h;
            }
        }
        put(dy, e, fc.a, &car, -dm);
        put(dy, e, fc.b, &car, share_b * dm);
        dy[l.flow[f]] += dm;
        dy[l.flow[f] + 1] += dm * car.h;
        // an exhaust flowing out while less than its transfer flow short-circuits σ ṁ_ex of it
        if let (Some(sc), true) = (&fc.scavenging, m_f > 0.0) {
            let tr = sc.transfer;
            let m_tr = e.mass_flow[tr];
            if m_tr > 0.0 && m_f < m_tr {
                let ft = &self.flows[tr];
                let car_t = self.carried(e, y, tr, m_tr);
                put(dy, e, ft.b, &car_t, -sc.short_circuit * dm);
                put(dy, e, fc.b, &car_t, sc.short_circuit * dm);
                let ob = l.bypass[tr];
                dy[ob] += sc.short_circuit * dm;
                dy[ob + 1] += sc.short_circuit * dm * car_t.h;
            }
        }
    }
}

/// Solve the `n × n` system in the augmented matrix `a` (right-hand side in its last column)
/// by Gaussian elimination with partial pivoting; `None` if it is singular or the solution is
/// not finite. (Written by hand: at most four unknowns, solved at every evaluation, where a
/// linear-algebra crate's dynamic allocation would cost more than the arithmetic.)
fn solve(a: &mut [[f64; MAX_RELAXED + 1]; MAX_RELAXED], n: usize) -> Option<[f64; MAX_RELAXED]> {
    let last = MAX_RELAXED;
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        a.swap(c, piv);
        let d = a[c][c];
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        let pivot_row = a[c];
        for row in a[c + 1..n].iter_mut() {
            let f = row[c] / d;
            for (rj, pj) in row[c..=last].iter_mut().zip(&pivot_row[c..=last]) {
                *rj -= f * pj;
            }
        }
    }
    let mut x = [0.0; MAX_RELAXED];
    for c in (0..n).rev() {
        let mut v = a[c][last];
        for j in c + 1..n {
            v -= a[c][j] * x[j];
        }
        x[c] = v / a[c][c];
    }
    x[..n].iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the relaxation solves for the port flows it returns the derivatives by carrying
    /// its trial assembly on to the solution (the assembly is affine in each flow within one
    /// regime) instead of assembling again. At every state of the preset's last cycle those
    /// derivatives equal a fresh assembly at the relaxed flows to 1e-11 of each entry (measured:
    /// 1e-13, round-off of the sums; a missing term would be of order one).
    #[test]
    fn carried_on_derivatives_equal_a_fresh_assembly_at_the_relaxed_flows() {
        let crate::Scenario::Hcci(s) = crate::scenario::presets::load("tian2009").unwrap() else {
            unreachable!()
        };
        let r = crate::hcci::simulate(&s).unwrap();
        let net = r.model.network().unwrap();
        let last = r.cycles.last().unwrap();
        let o = &r.output;
        let n = o.states[0].len();
        let (mut dy, mut fresh) = (vec![0.0; n], vec![0.0; n]);
        let mut relaxed = 0;
        for i in (0..o.times.len()).filter(|&i| o.times[i] >= last.t_start) {
            let (t, y, modes) = (o.times[i], &o.states[i], &o.modes[i]);
            assert!(net.rhs(t, y, modes, &mut dy).is_none());
            let mut e = net.scratch.borrow_mut();
            if !e.dy_probe.is_empty() && e.dy_probe == dy {
                relaxed += 1;
            }
            net.assemble(&mut e, t, y, modes, &mut fresh);
            for (k, (a, b)) in dy.iter().zip(&fresh).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-11 * a.abs().max(b.abs()) + 1e-300,
                    "t = {t}, entry {k}: {a:e} carried on, {b:e} assembled"
                );
            }
        }
        assert!(relaxed >= 10, "only {relaxed} relaxed states");
    }

    #[test]
    fn the_small_solver_solves_and_refuses_a_singular_system() {
        // 2x + y = 3, x + 3y = 5 → x = 0.8, y = 1.4
        let mut a = [[0.0; MAX_RELAXED + 1]; MAX_RELAXED];
        a[0][0] = 2.0;
        a[0][1] = 1.0;
        a[0][MAX_RELAXED] = 3.0;
        a[1][0] = 1.0;
        a[1][1] = 3.0;
        a[1][MAX_RELAXED] = 5.0;
        let x = solve(&mut a, 2).expect("regular");
        assert!((x[0] - 0.8).abs() < 1e-15 && (x[1] - 1.4).abs() < 1e-15);
        let mut s = [[0.0; MAX_RELAXED + 1]; MAX_RELAXED];
        s[0][0] = 1.0;
        s[0][1] = 2.0;
        s[1][0] = 2.0;
        s[1][1] = 4.0;
        assert!(solve(&mut s, 2).is_none());
    }
}
