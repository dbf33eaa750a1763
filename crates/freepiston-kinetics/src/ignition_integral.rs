//! The engine's reduced ignition model (Shaver et al. 2003 in the time-based form of Tian et al.
//! 2009) and its fit to detailed kinetics.
//!
//! ```text
//! RR(t) = ∫_{t_trap}^{t} C₁ Tⁿ exp(C₂/T) [fuel]^a [O₂]^b dt'        ignition when RR ≥ RR_th
//! ```
//!
//! with `T` in K, concentrations in mol/m³, `t` in s, so `C₁` is in (mol/m³)^(1−a−b)/(s Kⁿ) and
//! `RR_th` in mol/m³; `C₂ = −E_a/R_u` is negative. Only `C₁/RR_th` matters, so the fit keeps
//! `RR_th = 1 mol/m³` and fits `C₁`.
//!
//! **Fit.** The targets come from piston compressions with detailed kinetics (see
//! [`crate::ignition`]): for each speed and intake state the compression ratio `r*` needed to
//! ignite, where the model must give `RR(1/f) = RR_th` at `r*` over the cycle, and the
//! ignition times at ratios above `r*`. The model is evaluated on the motored (frozen) charge:
//! `T` from the isentrope, concentrations `[X] = [X]₀ V₀/V`. The objective is
//! `Σ (ln(r_model/r*)/0.01)² + Σ ((t_model − t_kin) f / 0.02)²` (a 1 % error in the needed
//! compression ratio weighs as much as a timing error of 2 % of a cycle, 7.2°), minimised by Nelder–Mead over
//! `(ln C₁, C₂, n, a, b)` within `C₂ ∈ [−80 000, 0] K`, `n ∈ [−6, 6]`, `a, b ∈ [0, 3]`.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::ignition::{self, Isentrope, NeededRatio};
use crate::reactor::{GasState, ReactorOptions};
use crate::{Kinetics, KineticsError};

/// Coefficients of the ignition integral, as the engine scenario's
/// `[combustion.ignition]` block (`model = "arrhenius-integral"`) takes them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IgnitionIntegralCoefficients {
    /// Pre-factor `C₁` [(mol/m³)^(1−a−b) K^(−n) / s].
    pub c1: f64,
    /// `C₂ = −E_a/R_u` \[K\] (negative).
    pub c2: f64,
    /// Temperature exponent `n` [-].
    pub n: f64,
    /// Fuel-concentration exponent `a` [-].
    pub a: f64,
    /// O₂-concentration exponent `b` [-].
    pub b: f64,
    /// Threshold `RR_th` [mol/m³].
    pub threshold: f64,
}

impl IgnitionIntegralCoefficients {
    /// Westbrook & Dryer's (1981) one-step n-decane rate in SI (models.md §3.1): a flame-speed
    /// fit, the fit's starting point.
    pub fn westbrook_dryer_decane() -> Self {
        IgnitionIntegralCoefficients {
            c1: 1.20e7,
            c2: -15_098.0,
            n: 0.0,
            a: 0.25,
            b: 1.5,
            threshold: 1.0,
        }
    }

    /// Westbrook & Dryer's (1981) one-step n-heptane rate in SI (models.md §3.1), likewise a
    /// flame-speed fit: `A = 5.1e11` (cgs) `= 1.61e7` (SI), `E_a/R_u = 15 098 K`, `a = 0.25`,
    /// `b = 1.5`.
    pub fn westbrook_dryer_heptane() -> Self {
        IgnitionIntegralCoefficients {
            c1: 1.61e7,
            ..Self::westbrook_dryer_decane()
        }
    }
}

/// The conditions an ignition block was fitted at, as `fit-ignition` records them in the
/// block's `source` (`"… phi [0.5], intake [300.0, 350.0, 400.0] K at 101325 Pa,
/// 10000/15000/…/40000 rpm; …"`): outside them the block extrapolates (the tian2009 block,
/// fitted at 10 000–40 000 rpm, needs a compression ratio 22 % below the kinetics' at
/// 1 000 rpm).
#[derive(Clone, Debug, PartialEq)]
pub struct FitRange {
    /// The equivalence ratios fitted at, ascending [-].
    pub phis: Vec<f64>,
    /// The intake temperatures fitted at, ascending \[K\].
    pub intake_temperatures: Vec<f64>,
    /// The intake pressure fitted at \[Pa\].
    pub intake_pressure: f64,
    /// The engine speeds fitted at, ascending \[rpm\].
    pub speeds_rpm: Vec<f64>,
}

/// A quantity outside the [`FitRange`] of a block: what it is, the values used and the range.
#[derive(Clone, Debug, PartialEq)]
pub struct OutsideFit {
    /// The quantity's name (`"speed"`, `"equivalence ratio"`, `"intake temperature"`,
    /// `"intake pressure"`).
    pub quantity: &'static str,
    /// The values used that lie outside, in the quantity's unit (rpm, -, K, Pa).
    pub values: Vec<f64>,
    /// The fit's range, lowest and highest, in the same unit.
    pub range: (f64, f64),
}

impl FitRange {
    /// The range recorded in a `source` as `fit-ignition` writes it, or `None` where the
    /// source does not record one (a block fitted elsewhere, a placeholder).
    pub fn from_source(source: &str) -> Option<Self> {
        // a bracketed list of numbers after `key`
        fn list(s: &str, key: &str) -> Option<(Vec<f64>, usize)> {
            let at = s.find(key)? + key.len();
            let end = at + s[at..].find(']')?;
            let v: Option<Vec<f64>> = s[at..end]
                .split(',')
                .map(|x| x.trim().parse::<f64>().ok())
                .collect();
            Some((v.filter(|v| !v.is_empty())?, end + 1))
        }
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v
        };
        let (phis, _) = list(source, "phi [")?;
        let (temps, after) = list(source, "intake [")?;
        let rest = source[after..].strip_prefix(" K at ")?;
        let (p, rest) = rest.split_once(" Pa, ")?;
        let speeds = rest.split([' ', ';']).next()?;
        let speeds: Option<Vec<f64>> = speeds.split('/').map(|x| x.parse().ok()).collect();
        let speeds = speeds.filter(|v| !v.is_empty())?;
        rest[rest.find(' ')?..]
            .trim_start()
            .starts_with("rpm")
            .then_some(())?;
        let all = phis.iter().chain(&temps).chain(&speeds);
        let p: f64 = p.trim().parse().ok()?;
        if !(p.is_finite() && all.clone().all(|v| v.is_finite())) {
            return None;
        }
        Some(Self {
            phis: sorted(phis),
            intake_temperatures: sorted(temps),
            intake_pressure: p,
            speeds_rpm: sorted(speeds),
        })
    }

    /// The quantities of a use of the block outside this range: each with the values that lie
    /// outside it (speeds in rpm; a charge's equivalence ratio, intake temperatures \[K\] and
    /// pressures \[Pa\], each `None` where the use has none, e.g. a fired engine's charge
    /// state). A value within 1e-6 (relative) of the range's ends is inside.
    pub fn outside(
        &self,
        speeds_rpm: &[f64],
        phi: Option<f64>,
        intake_temperatures: Option<&[f64]>,
        intake_pressures: Option<&[f64]>,
    ) -> Vec<OutsideFit> {
        fn ends(v: &[f64]) -> (f64, f64) {
            (v[0], v[v.len() - 1])
        }
        fn check(
            quantity: &'static str,
            used: &[f64],
            (lo, hi): (f64, f64),
            out: &mut Vec<OutsideFit>,
        ) {
            let tol = 1e-6;
            let values: Vec<f64> = used
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .filter(|&v| v < lo - tol * lo.abs() || v > hi + tol * hi.abs())
                .collect();
            if !values.is_empty() {
                out.push(OutsideFit {
                    quantity,
                    values,
                    range: (lo, hi),
                });
            }
        }
        let mut out = Vec::new();
        check("speed", speeds_rpm, ends(&self.speeds_rpm), &mut out);
        if let Some(phi) = phi {
            check("equivalence ratio", &[phi], ends(&self.phis), &mut out);
        }
        if let Some(t) = intake_temperatures {
            check(
                "intake temperature",
                t,
                ends(&self.intake_temperatures),
                &mut out,
            );
        }
        if let Some(p) = intake_pressures {
            let p0 = self.intake_pressure;
            check("intake pressure", p, (p0, p0), &mut out);
        }
        out
    }
}

/// The integrand `C₁ Tⁿ exp(C₂/T) [fuel]^a [O₂]^b` [(mol/m³)/s] at temperature `t` \[K\] and
/// concentrations `c_fuel`, `c_o2` [mol/m³] (negative concentrations count as 0).
#[inline]
pub fn ignition_integrand(c: &IgnitionIntegralCoefficients, t: f64, c_fuel: f64, c_o2: f64) -> f64 {
    let mut v = c.c1 * (c.c2 / t).exp();
    if c.n != 0.0 {
        v *= t.powf(c.n);
    }
    v * c_fuel.max(0.0).powf(c.a) * c_o2.max(0.0).powf(c.b)
}

/// A trapped charge for the model: its motored isentrope and intake concentrations.
#[derive(Clone, Debug)]
pub struct Charge {
    /// Frozen isentrope from the intake state.
    pub isentrope: Isentrope,
    /// Fuel concentration at bottom dead centre [mol/m³].
    pub c_fuel0: f64,
    /// O₂ concentration at bottom dead centre [mol/m³].
    pub c_o20: f64,
}

/// Points per cycle of the model's quadrature (trapezoidal).
pub const CYCLE_POINTS: usize = 720;

/// `RR` over one cycle `t = 0 … 1/f` at compression ratio `r`, and the time it first reaches the
/// threshold \[s\] (linear within a quadrature interval), on the motored charge.
pub fn cycle_integral(
    c: &IgnitionIntegralCoefficients,
    charge: &Charge,
    frequency: f64,
    r: f64,
) -> (f64, Option<f64>) {
    let n = CYCLE_POINTS;
    let dt = 1.0 / (frequency * n as f64);
    let amp = (r - 1.0) / (2.0 * r);
    let g = |i: usize| {
        let v = 1.0 / r + amp * (1.0 + (2.0 * PI * i as f64 / n as f64).cos());
        let t = charge.isentrope.temperature(v);
        ignition_integrand(c, t, charge.c_fuel0 / v, charge.c_o20 / v)
    };
    let mut sum = 0.0;
    let mut crossing = None;
    let mut g0 = g(0);
    for i in 1..=n {
        let g1 = g(i);
        let inc = 0.5 * (g0 + g1) * dt;
        if crossing.is_none() && sum + inc >= c.threshold {
            let frac = if inc > 0.0 {
                (c.threshold - sum) / inc
            } else {
                0.0
            };
            crossing = Some((i as f64 - 1.0 + frac) * dt);
        }
        sum += inc;
        g0 = g1;
    }
    (sum, crossing)
}

/// The model's needed compression ratio (bisection in `[1.2, 200]` to 1e-4 relative), if any.
pub fn model_needed_ratio(
    c: &IgnitionIntegralCoefficients,
    charge: &Charge,
    frequency: f64,
) -> Option<f64> {
    let (mut lo, mut hi) = (1.2, 200.0);
    if cycle_integral(c, charge, frequency, hi).0 < c.threshold {
        return None;
    }
    if cycle_integral(c, charge, frequency, lo).0 >= c.threshold {
        return Some(lo);
    }
    while hi / lo - 1.0 > 1e-4 {
        let mid = (lo * hi).sqrt();
        if cycle_integral(c, charge, frequency, mid).0 >= c.threshold {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// One fit target.
#[derive(Clone, Debug)]
pub struct FitTarget {
    /// Index of the charge (intake state) in the fit's charge list.
    pub charge: usize,
    /// Engine frequency \[Hz\].
    pub frequency: f64,
    /// Compression ratio [-].
    pub compression_ratio: f64,
    /// `None`: `r` is the needed ratio (threshold target); `Some(t)`: the kinetics ignited at
    /// time `t` \[s\] from bottom dead centre (timing target).
    pub ignition_time: Option<f64>,
}

/// Errors of a fitted model against its targets.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FitReport {
    /// Root-mean-square relative error of the model's needed compression ratio [-].
    pub rms_ratio_error: f64,
    /// Largest relative error of the needed compression ratio [-].
    pub max_ratio_error: f64,
    /// Root-mean-square ignition-time error over the timing targets \[s\].
    pub rms_time_error: f64,
    /// The same in crank-angle-equivalent degrees of the cycle (360° per cycle) \[deg\].
    pub rms_time_error_deg: f64,
    /// Number of threshold targets.
    pub threshold_targets: usize,
    /// Number of timing targets.
    pub timing_targets: usize,
    /// Objective value.
    pub objective: f64,
}

/// `ln(r_model/r*)`: Newton iterations in `ln r` on `ln RR(1/f; r) = ln RR_th` from `r*`
/// (`ln RR` is smooth and monotone in `ln r`); `None` if the model cannot get there.
fn ratio_error(c: &IgnitionIntegralCoefficients, ch: &Charge, f: f64, r_star: f64) -> Option<f64> {
    let g = |lr: f64| (cycle_integral(c, ch, f, lr.exp()).0.max(1e-300) / c.threshold).ln();
    let mut lr = r_star.ln();
    for _ in 0..6 {
        let g0 = g(lr);
        if g0.abs() < 1e-6 {
            break;
        }
        let h = 0.01;
        let slope = (g(lr + h) - g0) / h;
        if slope.is_nan() || slope <= 1e-6 {
            return None;
        }
        let step = (-g0 / slope).clamp(-0.7, 0.7);
        lr += step;
        if !(0.05..=6.0).contains(&lr) {
            return None;
        }
    }
    Some(lr - r_star.ln())
}

fn objective(c: &IgnitionIntegralCoefficients, charges: &[Charge], targets: &[FitTarget]) -> f64 {
    let mut s = 0.0;
    for tg in targets {
        let ch = &charges[tg.charge];
        match tg.ignition_time {
            None => {
                // 1 % in the needed compression ratio weighs 1
                let e = match ratio_error(c, ch, tg.frequency, tg.compression_ratio) {
                    Some(e) => e / 0.01,
                    None => {
                        let total = cycle_integral(c, ch, tg.frequency, tg.compression_ratio).0;
                        100.0 + (total.max(1e-300) / c.threshold).ln().abs()
                    }
                };
                s += e * e;
            }
            Some(t_kin) => {
                let (_, cross) = cycle_integral(c, ch, tg.frequency, tg.compression_ratio);
                let t_model = cross.unwrap_or(1.0 / tg.frequency);
                let e = (t_model - t_kin) * tg.frequency / 0.02;
                s += e * e;
            }
        }
    }
    s
}

fn coefficients(p: &[f64; 5]) -> IgnitionIntegralCoefficients {
    IgnitionIntegralCoefficients {
        c1: p[0].exp(),
        c2: p[1] * 1e4,
        n: p[2],
        a: p[3],
        b: p[4],
        threshold: 1.0,
    }
}

/// A bounded coefficient of the fit: its name, the range the fit searches (lowest, highest)
/// and its unit (empty: dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitBound {
    /// The coefficient (`c2`, `n`, `a`, `b`).
    pub name: &'static str,
    /// Lowest value searched.
    pub lowest: f64,
    /// Highest value searched.
    pub highest: f64,
    /// Unit (`"K"` for `c2`; empty for the exponents).
    pub unit: &'static str,
}

/// The fit's bounds: `C₂ ∈ [−80 000, 0] K`, `n ∈ [−6, 6]`, `a, b ∈ [0, 3]` (`C₁` is free, its
/// logarithm fitted).
pub const FIT_BOUNDS: [FitBound; 4] = [
    FitBound {
        name: "c2",
        lowest: -80_000.0,
        highest: 0.0,
        unit: "K",
    },
    FitBound {
        name: "n",
        lowest: -6.0,
        highest: 6.0,
        unit: "",
    },
    FitBound {
        name: "a",
        lowest: 0.0,
        highest: 3.0,
        unit: "",
    },
    FitBound {
        name: "b",
        lowest: 0.0,
        highest: 3.0,
        unit: "",
    },
];

/// How close to a bound counts as at it, as a fraction of the bound's range (1 %: 800 K for
/// `c2`, 0.12 for `n`, 0.03 for `a` and `b`).
pub const BOUND_MARGIN: f64 = 0.01;

/// The bounded coefficients of `c` in [`FIT_BOUNDS`]' order (`c2`, `n`, `a`, `b`).
fn bounded(c: &IgnitionIntegralCoefficients) -> [f64; 4] {
    [c.c2, c.n, c.a, c.b]
}

/// A fitted coefficient at (within [`BOUND_MARGIN`] of) one of its [`FIT_BOUNDS`]: the bound,
/// not the targets, sets its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtBound {
    /// The coefficient and its range.
    pub bound: FitBound,
    /// Its fitted value (in the bound's unit).
    pub value: f64,
    /// The end of the range it is at.
    pub end: f64,
}

impl std::fmt::Display for AtBound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = &self.bound;
        let u = if b.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", b.unit)
        };
        // (the value as the written block gives it: c2 to 0.1 K, the exponents to 4 decimals)
        let digits = if b.name == "c2" { 1 } else { 4 };
        write!(
            f,
            "{} = {:.digits$}{u} is at the fit's bound {}{u} (the fit searches {} … {}{u}): the bound, not the targets, sets its value",
            b.name, self.value, self.end, b.lowest, b.highest
        )?;
        if b.name == "c2" && self.end == 0.0 {
            // E_a = −C₂ R_u
            write!(
                f,
                " (an activation energy of {:.2} kJ/mol, almost none)",
                -self.value * freepiston_gas::R_U / 1e3
            )?;
        }
        Ok(())
    }
}

/// The coefficients of `c` at or within [`BOUND_MARGIN`] of a bound of [`FIT_BOUNDS`].
pub fn at_bounds(c: &IgnitionIntegralCoefficients) -> Vec<AtBound> {
    FIT_BOUNDS
        .iter()
        .zip(bounded(c))
        .filter_map(|(b, value)| {
            let margin = BOUND_MARGIN * (b.highest - b.lowest);
            let end = if value - b.lowest <= margin {
                b.lowest
            } else if b.highest - value <= margin {
                b.highest
            } else {
                return None;
            };
            Some(AtBound {
                bound: *b,
                value,
                end,
            })
        })
        .collect()
}

/// The number of coefficients the fit adjusts (`C₁`, `C₂`, `n`, `a`, `b`).
pub const FITTED_COEFFICIENTS: usize = 5;

fn penalised(p: &[f64; 5], charges: &[Charge], targets: &[FitTarget]) -> f64 {
    let inside = FIT_BOUNDS
        .iter()
        .zip(bounded(&coefficients(p)))
        .all(|(b, v)| (b.lowest..=b.highest).contains(&v));
    if !inside {
        return f64::INFINITY;
    }
    let v = objective(&coefficients(p), charges, targets);
    if v.is_finite() {
        v
    } else {
        f64::INFINITY
    }
}

/// Nelder–Mead minimisation from `x0` with initial steps `step`; `on_iteration` is told the
/// best value of the simplex after each iteration.
fn nelder_mead(
    f: &dyn Fn(&[f64; 5]) -> f64,
    x0: [f64; 5],
    step: [f64; 5],
    iters: usize,
    on_iteration: &mut dyn FnMut(f64),
) -> ([f64; 5], f64) {
    let mut simplex: Vec<([f64; 5], f64)> = Vec::with_capacity(6);
    simplex.push((x0, f(&x0)));
    for i in 0..5 {
        let mut x = x0;
        x[i] += step[i];
        simplex.push((x, f(&x)));
    }
    for _ in 0..iters {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = simplex[0].1;
        let worst = simplex[5].1;
        on_iteration(best);
        if (worst - best).abs() <= 1e-10 * (1.0 + best.abs()) && worst.is_finite() {
            break;
        }
        let mut centroid = [0.0; 5];
        for (x, _) in &simplex[..5] {
            for i in 0..5 {
                centroid[i] += x[i] / 5.0;
            }
        }
        let along = |t: f64| {
            let mut x = [0.0; 5];
            for i in 0..5 {
                x[i] = centroid[i] + t * (simplex[5].0[i] - centroid[i]);
            }
            x
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            simplex[5] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[4].1 {
            simplex[5] = (xr, fr);
        } else {
            let xc = if fr < simplex[5].1 {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            if fc < simplex[5].1.min(fr) {
                simplex[5] = (xc, fc);
            } else {
                let x0 = simplex[0].0;
                for s in simplex.iter_mut().skip(1) {
                    for i in 0..5 {
                        s.0[i] = x0[i] + 0.5 * (s.0[i] - x0[i]);
                    }
                    s.1 = f(&s.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0]
}

/// Where a fit has got to, as [`fit_with_progress`] reports it after each iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitProgress {
    /// Nelder–Mead iterations so far, over the first run of the simplex and its restarts.
    pub iteration: usize,
    /// Which run of the simplex: 0 the first, then the restarts from the best point (at most 3).
    pub restart: usize,
    /// The lowest objective so far (see the module's doc: the sum of the squared needed-ratio
    /// errors in per cent and of the squared timing errors in 2 % of a cycle).
    pub best_objective: f64,
    /// `√(best_objective / targets)`: the root-mean-square of the weighted errors, 1 being a
    /// 1 % error in a needed compression ratio or an ignition 2 % of a cycle (7.2°) off.
    pub best_rms: f64,
}

/// Fit the coefficients to the targets, starting from `start` (its threshold is reset to 1).
/// Returns the coefficients and their errors against the targets.
pub fn fit(
    start: &IgnitionIntegralCoefficients,
    charges: &[Charge],
    targets: &[FitTarget],
) -> (IgnitionIntegralCoefficients, FitReport) {
    fit_with_progress(start, charges, targets, &mut |_| {})
}

/// [`fit`], telling `progress` after each Nelder–Mead iteration how far it has got (the
/// iteration and the best objective so far), e.g. for a progress bar: the fit runs for tens of
/// seconds on a real mechanism's targets.
pub fn fit_with_progress(
    start: &IgnitionIntegralCoefficients,
    charges: &[Charge],
    targets: &[FitTarget],
    progress: &mut dyn FnMut(FitProgress),
) -> (IgnitionIntegralCoefficients, FitReport) {
    let mut x0 = [
        (start.c1 / start.threshold).ln(),
        start.c2 / 1e4,
        start.n,
        start.a,
        start.b,
    ];
    // shift ln C1 so the threshold targets are met on average
    let th: Vec<&FitTarget> = targets
        .iter()
        .filter(|t| t.ignition_time.is_none())
        .collect();
    if !th.is_empty() {
        let c = coefficients(&x0);
        let mean: f64 = th
            .iter()
            .map(|t| {
                cycle_integral(&c, &charges[t.charge], t.frequency, t.compression_ratio)
                    .0
                    .max(1e-300)
                    .ln()
            })
            .sum::<f64>()
            / th.len() as f64;
        x0[0] -= mean;
    }
    let f = |p: &[f64; 5]| penalised(p, charges, targets);
    let n = targets.len().max(1) as f64;
    let (mut iteration, mut lowest) = (0, f64::INFINITY);
    let mut tell = |restart: usize, best: f64| {
        iteration += 1;
        lowest = lowest.min(best);
        progress(FitProgress {
            iteration,
            restart,
            best_objective: lowest,
            best_rms: (lowest / n).sqrt(),
        });
    };
    let mut best = nelder_mead(&f, x0, [1.0, 0.3, 0.5, 0.1, 0.2], 3000, &mut |b| tell(0, b));
    for restart in 1..=3 {
        let next = nelder_mead(&f, best.0, [0.5, 0.1, 0.2, 0.05, 0.1], 3000, &mut |b| {
            tell(restart, b)
        });
        if next.1 >= best.1 * (1.0 - 1e-6) {
            best = next;
            break;
        }
        best = next;
    }
    let c = coefficients(&best.0);
    let report = evaluate(&c, charges, targets);
    (c, report)
}

/// Errors of `c` against the targets (see [`FitReport`]).
pub fn evaluate(
    c: &IgnitionIntegralCoefficients,
    charges: &[Charge],
    targets: &[FitTarget],
) -> FitReport {
    let mut r = FitReport {
        objective: objective(c, charges, targets),
        ..FitReport::default()
    };
    let (mut sr, mut st, mut sd) = (0.0, 0.0, 0.0);
    for tg in targets {
        let ch = &charges[tg.charge];
        match tg.ignition_time {
            None => {
                r.threshold_targets += 1;
                let e = match model_needed_ratio(c, ch, tg.frequency) {
                    Some(rm) => rm / tg.compression_ratio - 1.0,
                    None => 1.0,
                };
                sr += e * e;
                r.max_ratio_error = r.max_ratio_error.max(e.abs());
            }
            Some(t_kin) => {
                r.timing_targets += 1;
                let t_model = cycle_integral(c, ch, tg.frequency, tg.compression_ratio)
                    .1
                    .unwrap_or(1.0 / tg.frequency);
                let e = t_model - t_kin;
                st += e * e;
                let d = e * tg.frequency * 360.0;
                sd += d * d;
            }
        }
    }
    if r.threshold_targets > 0 {
        r.rms_ratio_error = (sr / r.threshold_targets as f64).sqrt();
    }
    if r.timing_targets > 0 {
        r.rms_time_error = (st / r.timing_targets as f64).sqrt();
        r.rms_time_error_deg = (sd / r.timing_targets as f64).sqrt();
    }
    r
}

impl Charge {
    /// The charge of an intake state for the model: isentrope down to `V/V₀ = v_min` and the
    /// concentrations of `fuel` and `o2` (species indices) at bottom dead centre.
    pub fn new(kin: &Kinetics, intake: &GasState, fuel: &[usize], o2: usize, v_min: f64) -> Charge {
        let mm = kin.molar_masses();
        let y = &intake.mass_fractions;
        let inv_m: f64 = y.iter().zip(mm).map(|(y, m)| y / m).sum();
        let rho = intake.pressure / (freepiston_gas::R_U * intake.temperature * inv_m);
        Charge {
            isentrope: Isentrope::new(kin, y, intake.temperature, v_min, 400),
            c_fuel0: fuel.iter().map(|&k| rho * y[k] / mm[k]).sum(),
            c_o20: rho * y[o2] / mm[o2],
        }
    }
}

/// Ratios above the needed one (as factors) at which the fit takes ignition times.
pub const TIMING_FACTORS: [f64; 2] = [1.1, 1.3];

/// One speed's kinetics targets (see [`kinetics_targets_per_speed`]).
#[derive(Clone, Debug)]
pub struct SpeedTargets {
    /// Engine frequency \[Hz\].
    pub frequency: f64,
    /// What the bisection found: a needed ratio, or that the charge ignites already at the
    /// bracket's lowest ratio ([`NeededRatio::BelowRange`]) or not at its highest
    /// ([`NeededRatio::AboveRange`]), in which case the speed has no targets.
    pub needed: NeededRatio,
    /// The speed's threshold target and its timing targets.
    pub targets: Vec<FitTarget>,
}

/// Kinetics targets for one intake state over frequencies \[Hz\]: the needed compression ratio
/// at each (bisection to `tol`) and the ignition times at [`TIMING_FACTORS`] times it. Speeds
/// run in parallel. Speeds where the bracket holds no needed ratio are left out (see
/// [`kinetics_targets_per_speed`] for which and why). `done` is called with each frequency as
/// its targets are finished, for progress reports.
#[allow(clippy::too_many_arguments)]
pub fn kinetics_targets(
    kin: &Kinetics,
    intake: &GasState,
    charge: usize,
    frequencies: &[f64],
    bracket: (f64, f64),
    tol: f64,
    opts: &ReactorOptions,
    done: &(dyn Fn(f64) + Sync),
) -> Result<Vec<FitTarget>, KineticsError> {
    let per_speed =
        kinetics_targets_per_speed(kin, intake, charge, frequencies, bracket, tol, opts, done)?;
    Ok(per_speed.into_iter().flat_map(|s| s.targets).collect())
}

/// [`kinetics_targets`] speed by speed, in the order of `frequencies`, each with what its
/// bisection found (so that a caller can say which speeds ignite already at the bracket's
/// lowest ratio and which not at its highest).
#[allow(clippy::too_many_arguments)]
pub fn kinetics_targets_per_speed(
    kin: &Kinetics,
    intake: &GasState,
    charge: usize,
    frequencies: &[f64],
    bracket: (f64, f64),
    tol: f64,
    opts: &ReactorOptions,
    done: &(dyn Fn(f64) + Sync),
) -> Result<Vec<SpeedTargets>, KineticsError> {
    let per_speed =
        ignition::parallel_map(frequencies, |&f| -> Result<SpeedTargets, KineticsError> {
            let targets = || -> Result<SpeedTargets, KineticsError> {
                let mut out = Vec::new();
                let needed =
                    ignition::needed_compression_ratio(kin, intake, f, bracket, tol, opts)?;
                if let NeededRatio::Found(r) = needed {
                    out.push(FitTarget {
                        charge,
                        frequency: f,
                        compression_ratio: r,
                        ignition_time: None,
                    });
                    for fac in TIMING_FACTORS {
                        let rr = r * fac;
                        if let Some(t) =
                            ignition::compression(kin, intake, f, rr, opts)?.ignition_time
                        {
                            out.push(FitTarget {
                                charge,
                                frequency: f,
                                compression_ratio: rr,
                                ignition_time: Some(t),
                            });
                        }
                    }
                }
                Ok(SpeedTargets {
                    frequency: f,
                    needed,
                    targets: out,
                })
            };
            // (the fit needs every target: the failing speed is named in the error)
            let r = targets().map_err(|e| ignition::at_speed(f, e));
            done(f);
            r
        });
    per_speed.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn charge() -> Charge {
        // a perfect diatomic gas isentrope: T = 350 (V0/V)^0.4
        let ln_v: Vec<f64> = (0..=400).map(|i| -(i as f64) * 0.0125).collect();
        let t = ln_v.iter().map(|l| 350.0 * (-0.4 * l).exp()).collect();
        Charge {
            isentrope: Isentrope { ln_v, t },
            c_fuel0: 0.5,
            c_o20: 8.0,
        }
    }

    #[test]
    fn integrand_is_the_formula() {
        let c = IgnitionIntegralCoefficients {
            c1: 2.0e8,
            c2: -12_000.0,
            n: 1.5,
            a: 0.25,
            b: 1.5,
            threshold: 1.0,
        };
        let v = ignition_integrand(&c, 900.0, 0.3, 5.0);
        let e = 2.0e8
            * 900f64.powf(1.5)
            * (-12_000.0f64 / 900.0).exp()
            * 0.3f64.powf(0.25)
            * 5f64.powf(1.5);
        assert!((v / e - 1.0).abs() < 1e-14);
        assert_eq!(ignition_integrand(&c, 900.0, -1.0, 5.0), 0.0);
        // round trip through TOML-like serde
        let s = serde_yaml_ng::to_string(&c).unwrap();
        let back: IgnitionIntegralCoefficients = serde_yaml_ng::from_str(&s).unwrap();
        assert_eq!(back, c);
    }

    /// The fit range is read from the source `fit-ignition` writes (the tian2009 preset's),
    /// and a use outside it is named by quantity, with the values outside and the range.
    #[test]
    fn the_fit_range_is_read_from_the_source() {
        let source = "fit-ignition, nDodecane_Reitz.yaml (built-in) phase nDodecane_IG, fuel c12h26:1, oxidizer O2:1, N2:3.76, phi [0.5], intake [400.0, 300.0, 350.0] K at 101325 Pa, 10000/15000/20000/25000/30000/35000/40000 rpm; rms error in needed compression ratio 4.82 % (max 9.41 %)";
        let r = FitRange::from_source(source).unwrap();
        assert_eq!(r.phis, [0.5]);
        assert_eq!(r.intake_temperatures, [300.0, 350.0, 400.0]);
        assert_eq!(r.intake_pressure, 101_325.0);
        assert_eq!((r.speeds_rpm[0], r.speeds_rpm[6]), (10_000.0, 40_000.0));
        for none in [
            "",
            "Westbrook-Dryer n-heptane rate (a placeholder)",
            "phi [0.5], intake [300.0] K at 101325 Pa, fast rpm",
        ] {
            assert_eq!(FitRange::from_source(none), None, "{none}");
        }
        // inside: nothing; the ends themselves are inside
        assert!(r
            .outside(
                &[10_000.0, 40_000.0],
                Some(0.5),
                Some(&[300.0, 400.0]),
                Some(&[101_325.0])
            )
            .is_empty());
        let out = r.outside(
            &[1_000.0, 20_000.0, 50_000.0],
            Some(0.75),
            Some(&[298.15]),
            Some(&[101_325.0, 2e5]),
        );
        let q: Vec<(&str, Vec<f64>, (f64, f64))> = out
            .into_iter()
            .map(|o| (o.quantity, o.values, o.range))
            .collect();
        assert_eq!(
            q,
            [
                ("speed", vec![1_000.0, 50_000.0], (10_000.0, 40_000.0)),
                ("equivalence ratio", vec![0.75], (0.5, 0.5)),
                ("intake temperature", vec![298.15], (300.0, 400.0)),
                ("intake pressure", vec![2e5], (101_325.0, 101_325.0)),
            ]
        );
        // a use without a charge state is judged by its speeds alone
        assert_eq!(r.outside(&[20_000.0], None, None, None), []);
    }

    /// A coefficient at (or within 1 % of the range of) a bound of the fit is named with its
    /// value and the bound: c2 = −51 K (almost no activation energy), b = 0; one well inside
    /// (n = 4.59, the Westbrook–Dryer start) is not.
    #[test]
    fn coefficients_at_their_bounds_are_named() {
        let c = IgnitionIntegralCoefficients {
            c1: 3.0e-6,
            c2: -51.0,
            n: 4.59,
            a: 1.2,
            b: 0.0,
            threshold: 1.0,
        };
        let hits = at_bounds(&c);
        let names: Vec<(&str, f64, f64)> = hits
            .iter()
            .map(|h| (h.bound.name, h.value, h.end))
            .collect();
        assert_eq!(names, [("c2", -51.0, 0.0), ("b", 0.0, 0.0)]);
        assert_eq!(
            hits[0].to_string(),
            "c2 = -51.0 K is at the fit's bound 0 K (the fit searches -80000 … 0 K): the bound, not the targets, sets its value (an activation energy of 0.42 kJ/mol, almost none)"
        );
        assert_eq!(
            hits[1].to_string(),
            "b = 0.0000 is at the fit's bound 0 (the fit searches 0 … 3): the bound, not the targets, sets its value"
        );
        // the margin: 1 % of the range, at either end
        let near = IgnitionIntegralCoefficients {
            n: -5.9,
            a: 2.98,
            b: 0.031,
            c2: -79_100.0,
            ..c
        };
        let names: Vec<&str> = at_bounds(&near).iter().map(|h| h.bound.name).collect();
        assert_eq!(names, ["n", "a"]);
        assert!(at_bounds(&IgnitionIntegralCoefficients::westbrook_dryer_decane()).is_empty());
    }

    #[test]
    fn fit_recovers_a_known_model() {
        let truth = IgnitionIntegralCoefficients {
            c1: 5.0e9,
            c2: -18_000.0,
            n: 0.0,
            a: 0.25,
            b: 1.5,
            threshold: 1.0,
        };
        let charges = vec![charge()];
        let mut targets = Vec::new();
        for f in [150.0, 250.0, 400.0, 600.0] {
            let r = model_needed_ratio(&truth, &charges[0], f).unwrap();
            targets.push(FitTarget {
                charge: 0,
                frequency: f,
                compression_ratio: r,
                ignition_time: None,
            });
            let r2 = r * 1.2;
            let t = cycle_integral(&truth, &charges[0], f, r2).1.unwrap();
            targets.push(FitTarget {
                charge: 0,
                frequency: f,
                compression_ratio: r2,
                ignition_time: Some(t),
            });
        }
        let start = IgnitionIntegralCoefficients::westbrook_dryer_decane();
        let (c, rep) = fit(&start, &charges, &targets);
        assert!(rep.rms_ratio_error < 0.01, "{rep:?} {c:?}");
        assert!(rep.rms_time_error_deg < 1.0, "{rep:?}");

        // with progress: the same fit, told after every iteration, the best never rising and
        // ending at the fit's own objective
        let mut seen: Vec<FitProgress> = Vec::new();
        let (c2, rep2) = fit_with_progress(&start, &charges, &targets, &mut |p| seen.push(p));
        assert_eq!((c2, rep2.objective), (c, rep.objective));
        assert!(seen.len() > 10, "{}", seen.len());
        for (k, w) in seen.windows(2).enumerate() {
            assert_eq!(w[1].iteration, w[0].iteration + 1, "at {k}");
            assert!(w[1].best_objective <= w[0].best_objective, "at {k}: {w:?}");
            assert!(w[1].restart >= w[0].restart);
        }
        assert_eq!(seen[0].iteration, 1);
        let last = seen[seen.len() - 1];
        assert!(
            (last.best_objective - rep.objective).abs() <= 1e-9 * (1.0 + rep.objective),
            "{last:?} {rep:?}"
        );
        let rms = (last.best_objective / targets.len() as f64).sqrt();
        assert!((last.best_rms - rms).abs() <= 1e-12 * (1.0 + rms));
    }
}
