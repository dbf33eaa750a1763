//! Adiabatic homogeneous reactors: constant volume, constant pressure, and a prescribed volume
//! history (a piston compression), integrated with diffsol's BDF method and an analytic
//! Jacobian. The iteration matrix is dense (nalgebra's LU) for small mechanisms and sparse
//! (faer's supernodal LU, on the mechanism's structural pattern) from
//! [`SPARSE_FROM_SPECIES`] species ([`LinearAlgebra`]): a dense LU costs `n³/3` and takes
//! nearly all the time of a 1268-species mechanism.
//!
//! State `x = [T, Y_1 … Y_K]` (temperature \[K\] and mass fractions), as in Cantera's
//! `IdealGasReactor`. With `C_k = ρ Y_k/M_k` and the production rates `ω_k` of
//! [`Kinetics`]:
//!
//! ```text
//! dY_k/dt = ω_k M_k / ρ
//! constant volume / volume history:  ρ c_v dT/dt = −Σ_k u_k ω_k − p (dV/dt)/V      ρ = ρ₀ V₀/V(t)
//! constant pressure:                 ρ c_p dT/dt = −Σ_k h_k ω_k                      ρ = p M̄/(R_u T)
//! ```
//!
//! (`u_k`, `h_k` molar and formation-inclusive; `c_v`, `c_p` per unit mass.) Mass fractions do
//! not change under compression, so the volume history enters only through `ρ(t)` and the
//! compression work. The Jacobian is exact in the species block (at fixed `ρ`, `T`), the
//! temperature row neglects the composition dependence of `c_v`, and the temperature column is
//! a one-sided difference (one extra right-hand side per Jacobian).

use std::cell::{Cell, RefCell};
use std::f64::consts::PI;
use std::time::Instant;

use diffsol::{OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};
use freepiston_gas::R_U;

use crate::kinetics::{Kinetics, Workspace};
use crate::KineticsError;

type M = diffsol::NalgebraMat<f64>;
type Lu = diffsol::NalgebraLU<f64>;

/// How the reactor's volume (or pressure) is constrained.
#[derive(Clone, Debug, PartialEq)]
pub enum ReactorKind {
    /// Rigid adiabatic vessel.
    ConstantVolume,
    /// Adiabatic, at the initial pressure.
    ConstantPressure,
    /// Adiabatic, volume prescribed in time.
    Volume(VolumeHistory),
}

/// A prescribed volume `V(t)/V₀`.
#[derive(Clone, Debug, PartialEq)]
pub enum VolumeHistory {
    /// Sinusoidal piston motion from bottom dead centre (`t = 0`) at frequency `f` with
    /// compression ratio `r`: `V/V₀ = 1/r + (r−1)/(2r) (1 + cos 2πft)`, i.e.
    /// `V = V_c + (V_d/2)(1 + cos 2πft)` with `V_c = V_d/(r−1)` and `V₀ = V_c + V_d`.
    Piston {
        /// Cycle frequency \[Hz\] (two-stroke: rpm/60).
        frequency: f64,
        /// Compression ratio `V_max/V_min` [-].
        compression_ratio: f64,
    },
    /// Tabulated `(t [s], V/V₀)` pairs, increasing in `t`, linear in between and constant
    /// outside (e.g. the piston motion of an engine run).
    Table {
        /// Times \[s\].
        t: Vec<f64>,
        /// Volumes relative to the initial volume [-].
        v: Vec<f64>,
    },
}

impl VolumeHistory {
    /// `(V/V₀, (dV/dt)/V [1/s])` at time `t` \[s\].
    pub fn at(&self, t: f64) -> (f64, f64) {
        match self {
            VolumeHistory::Piston {
                frequency,
                compression_ratio: r,
            } => {
                let w = 2.0 * PI * frequency;
                let amp = (r - 1.0) / (2.0 * r);
                let v = 1.0 / r + amp * (1.0 + (w * t).cos());
                (v, -amp * w * (w * t).sin() / v)
            }
            VolumeHistory::Table { t: ts, v } => {
                let n = ts.len();
                if n == 0 {
                    return (1.0, 0.0);
                }
                if t <= ts[0] {
                    return (v[0], 0.0);
                }
                if t >= ts[n - 1] {
                    return (v[n - 1], 0.0);
                }
                let i = ts.partition_point(|&x| x <= t) - 1;
                let s = (v[i + 1] - v[i]) / (ts[i + 1] - ts[i]);
                let vi = v[i] + s * (t - ts[i]);
                (vi, s / vi)
            }
        }
    }
}

/// A gas state: temperature, pressure and mass fractions (in the mechanism's species order).
#[derive(Clone, Debug, PartialEq)]
pub struct GasState {
    /// Temperature \[K\].
    pub temperature: f64,
    /// Pressure \[Pa\].
    pub pressure: f64,
    /// Mass fractions [-].
    pub mass_fractions: Vec<f64>,
}

/// Integration settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ReactorOptions {
    /// End time \[s\].
    pub t_end: f64,
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance on every state (T \[K\] and the mass fractions) [-].
    pub atol: f64,
    /// Largest number of steps.
    pub max_steps: usize,
    /// First step \[s\].
    pub h0: f64,
    /// Integrate the chemistry (`false`: frozen composition, e.g. a motored compression).
    pub chemistry: bool,
    /// Record the trajectory (every accepted step).
    pub record: bool,
    /// Count negative concentrations as zero in the rates (see [`crate::kinetics`]); the
    /// piston compressions use it, the ignition-delay runs do not (as Cantera).
    pub clip_negative: bool,
    /// The iteration matrix's storage and LU factorisation.
    pub linear_algebra: LinearAlgebra,
}

/// How the BDF method's iteration matrix `I − hγJ` is stored and factorised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LinearAlgebra {
    /// Sparse from [`SPARSE_FROM_SPECIES`] species for runs that take the rates as they are
    /// (ignition delays); dense below, and for runs that clip negative concentrations
    /// (`clip_negative`, the piston compressions), on which the sparse LU was measured to take
    /// 1.6–3× the steps and 14× the Jacobians of the dense one, and to drift from it by 2e-5
    /// (GRI-Mech 3.0 and the n-dodecane mechanism; the cause is not known).
    #[default]
    Auto,
    /// nalgebra's dense matrix and LU: `O(n³)` per factorisation, the fastest for small
    /// mechanisms.
    Dense,
    /// faer's sparse matrix and LU, on the mechanism's structural pattern
    /// ([`Kinetics::jacobian_pattern`], plus the dense temperature row and column).
    Sparse,
}

/// The number of species from which [`LinearAlgebra::Auto`] factorises sparse. Measured on
/// constant-volume delays (φ 0.5, 20 atm, rtol 1e-9): dense 0.06 s against sparse 0.16 s for
/// GRI-Mech 3.0 (53 species), 0.27 s against 0.37 s for the n-dodecane mechanism (100); the
/// sparse LU wins above that, by a wide margin for a 1268-species mechanism (docs/kinetics.md).
pub const SPARSE_FROM_SPECIES: usize = 150;

impl LinearAlgebra {
    /// Whether a mechanism of `n_species` species is factorised sparse, in a run that clips
    /// negative concentrations (`clip_negative`) or not.
    pub fn is_sparse(self, n_species: usize, clip_negative: bool) -> bool {
        match self {
            LinearAlgebra::Auto => n_species >= SPARSE_FROM_SPECIES && !clip_negative,
            LinearAlgebra::Dense => false,
            LinearAlgebra::Sparse => true,
        }
    }
}

impl Default for ReactorOptions {
    fn default() -> Self {
        ReactorOptions {
            t_end: 0.1,
            rtol: 1e-9,
            atol: 1e-15,
            max_steps: 500_000,
            h0: 1e-10,
            chemistry: true,
            record: false,
            clip_negative: false,
            linear_algebra: LinearAlgebra::Auto,
        }
    }
}

/// The time of the largest `dT/dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakHeatRelease {
    /// Time \[s\] (parabola through the three steps around the largest `dT/dt`).
    pub time: f64,
    /// The largest `dT/dt` [K/s].
    pub dtdt: f64,
    /// Temperature at that step \[K\].
    pub temperature: f64,
    /// Whether `dT/dt` had not fallen below half its largest by the run's last step (at its end
    /// time): the largest is that step itself (`dT/dt` still growing), or a two-stage fuel's
    /// first peak with the second stage's rise cut by the end (n-dodecane at 700 K, 20 atm:
    /// 4.25e8 K/s at 3.610 ms, then 1.1e9 K/s at 3.611 ms, so an end time of 3.6102 ms gave a
    /// delay of 3.6100 ms). Either way the time found is not the ignition's.
    pub at_end: bool,
    /// The time \[s\] and `dT/dt` [K/s] of the run's last step (its end time).
    pub last: (f64, f64),
}

/// A recorded trajectory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Times \[s\].
    pub t: Vec<f64>,
    /// Temperatures \[K\].
    pub temperature: Vec<f64>,
    /// Pressures \[Pa\].
    pub pressure: Vec<f64>,
}

/// What a reactor run produced.
#[derive(Clone, Debug)]
pub struct ReactorRun {
    /// State at the end time.
    pub final_state: GasState,
    /// Largest `dT/dt` and when.
    pub peak: PeakHeatRelease,
    /// Highest temperature reached \[K\].
    pub max_temperature: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations (including those of the Jacobian's temperature column).
    pub rhs_evaluations: usize,
    /// Jacobian evaluations.
    pub jacobian_evaluations: usize,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// Trajectory, if recorded.
    pub trajectory: Option<Trajectory>,
}

struct Scratch {
    ws: Workspace,
    c: Vec<f64>,
    wdot: Vec<f64>,
    dwdc: Vec<f64>,
    xp: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    jac: Vec<f64>,
    jac_x: Vec<f64>,
    jac_t: f64,
    jac_valid: bool,
    /// Row-major `n × n` structural pattern of the Jacobian (sparse runs only, else empty):
    /// how diffsol's non-zero search, a `NaN` pushed through [`System::jac_mul`], sees it.
    pattern: Vec<bool>,
}

/// The reactor equations for one run.
struct System<'a> {
    kin: &'a Kinetics,
    kind: &'a ReactorKind,
    rho0: f64,
    p0: f64,
    chemistry: bool,
    scratch: RefCell<Scratch>,
    rhs_calls: Cell<usize>,
    jac_calls: Cell<usize>,
}

/// Derived quantities of one right-hand-side evaluation.
struct Eval {
    rho: f64,
    /// `c_v` (or `c_p` at constant pressure) per unit mass [J/(kg K)].
    heat_capacity: f64,
    pressure: f64,
}

impl System<'_> {
    fn density(&self, time: f64, t: f64, y: &[f64]) -> f64 {
        match self.kind {
            ReactorKind::ConstantVolume => self.rho0,
            ReactorKind::Volume(h) => self.rho0 / h.at(time).0,
            ReactorKind::ConstantPressure => {
                let mut inv_m = 0.0;
                for (yk, m) in y.iter().zip(self.kin.molar_masses()) {
                    inv_m += yk / m;
                }
                self.p0 / (R_U * t * inv_m)
            }
        }
    }

    fn eval(
        &self,
        time: f64,
        x: &[f64],
        dx: &mut [f64],
        ws: &mut Workspace,
        c: &mut [f64],
        wdot: &mut [f64],
    ) -> Eval {
        self.rhs_calls.set(self.rhs_calls.get() + 1);
        let t = x[0];
        let y = &x[1..];
        let mm = self.kin.molar_masses();
        let rho = self.density(time, t, y);
        let mut inv_m = 0.0;
        for k in 0..c.len() {
            c[k] = rho * y[k] / mm[k];
            inv_m += y[k] / mm[k];
        }
        if self.chemistry {
            self.kin.production_rates(t, c, ws, wdot);
        } else {
            if ws.thermo.t != t || ws.thermo.cp_r.len() != c.len() {
                self.kin.thermo().eval(t, &mut ws.thermo);
            }
            wdot.iter_mut().for_each(|w| *w = 0.0);
        }
        let th = &ws.thermo;
        let mut cp = 0.0;
        for k in 0..c.len() {
            cp += y[k] * th.cp_r[k] / mm[k];
        }
        cp *= R_U;
        let pressure = rho * R_U * t * inv_m;
        let const_p = matches!(self.kind, ReactorKind::ConstantPressure);
        let heat_capacity = if const_p { cp } else { cp - R_U * inv_m };
        let mut heat = 0.0; // Σ e_k ω_k / (R T)
        for k in 0..c.len() {
            let e = if const_p {
                th.h_rt[k]
            } else {
                th.h_rt[k] - 1.0
            };
            heat += e * wdot[k];
            dx[1 + k] = wdot[k] * mm[k] / rho;
        }
        let work = match self.kind {
            ReactorKind::Volume(h) => pressure * h.at(time).1,
            _ => 0.0,
        };
        dx[0] = (-heat * R_U * t - work) / (rho * heat_capacity);
        Eval {
            rho,
            heat_capacity,
            pressure,
        }
    }

    fn rhs(&self, time: f64, x: &[f64], dx: &mut [f64]) {
        let mut s = self.scratch.borrow_mut();
        let s = &mut *s;
        self.eval(time, x, dx, &mut s.ws, &mut s.c, &mut s.wdot);
    }

    /// Fill the dense Jacobian (row-major) at `(time, x)`.
    fn jacobian(&self, time: f64, x: &[f64], s: &mut Scratch) {
        self.jac_calls.set(self.jac_calls.get() + 1);
        let n = x.len();
        let ns = n - 1;
        let mm = self.kin.molar_masses();
        let mut f0 = std::mem::take(&mut s.f0);
        let ev = self.eval(time, x, &mut f0, &mut s.ws, &mut s.c, &mut s.wdot);
        s.jac.iter_mut().for_each(|v| *v = 0.0);
        if self.chemistry {
            s.dwdc.iter_mut().for_each(|v| *v = 0.0);
            self.kin.jacobian(&s.c, &mut s.ws, &mut s.dwdc, ns, 0, 0);
            let const_p = matches!(self.kind, ReactorKind::ConstantPressure);
            let t = x[0];
            let th = &s.ws.thermo;
            let row_t_scale = -R_U * t / ev.heat_capacity;
            for i in 0..ns {
                let e = if const_p {
                    th.h_rt[i]
                } else {
                    th.h_rt[i] - 1.0
                };
                let row = &s.dwdc[i * ns..(i + 1) * ns];
                let jrow = (1 + i) * n;
                for k in 0..ns {
                    let d = row[k];
                    if d != 0.0 {
                        s.jac[jrow + 1 + k] = mm[i] / mm[k] * d;
                        s.jac[1 + k] += row_t_scale * e * d / mm[k];
                    }
                }
            }
        }
        // temperature column by a one-sided difference
        let dt = 1e-7 * x[0].abs().max(1.0);
        s.xp.copy_from_slice(x);
        s.xp[0] += dt;
        let mut f1 = std::mem::take(&mut s.f1);
        let xp = std::mem::take(&mut s.xp);
        self.eval(time, &xp, &mut f1, &mut s.ws, &mut s.c, &mut s.wdot);
        for i in 0..n {
            s.jac[i * n] = (f1[i] - f0[i]) / dt;
        }
        let _ = (ev.rho, ev.pressure);
        s.xp = xp;
        s.f0 = f0;
        s.f1 = f1;
        s.jac_x.copy_from_slice(x);
        s.jac_t = time;
        s.jac_valid = true;
    }

    /// `y = J v`, from the cached Jacobian (recomputed when the state changed). Unit vectors,
    /// which is how diffsol assembles a dense Jacobian, are answered in O(n).
    fn jac_mul(&self, time: f64, x: &[f64], v: &[f64], y: &mut [f64]) {
        let mut s = self.scratch.borrow_mut();
        let s = &mut *s;
        if !s.jac_valid || s.jac_t != time || s.jac_x != x {
            self.jacobian(time, x, s);
        }
        let n = x.len();
        // diffsol's search for the structural non-zeros (sparse runs): a NaN in column j must
        // reach exactly the rows the mechanism couples to j, not every row through 0 · NaN
        if !s.pattern.is_empty() && v.iter().any(|vj| vj.is_nan()) {
            let probed: Vec<usize> = (0..n).filter(|&j| v[j].is_nan()).collect();
            for (i, yi) in y.iter_mut().enumerate() {
                let hit = probed.iter().any(|&j| s.pattern[i * n + j]);
                *yi = if hit { f64::NAN } else { 0.0 };
            }
            return;
        }
        let mut unit = None;
        let mut nonzero = 0;
        for (j, &vj) in v.iter().enumerate() {
            if vj != 0.0 {
                nonzero += 1;
                unit = Some(j);
            }
        }
        match (nonzero, unit) {
            (0, _) => y.iter_mut().for_each(|yi| *yi = 0.0),
            (1, Some(j)) => {
                let vj = v[j];
                for i in 0..n {
                    y[i] = s.jac[i * n + j] * vj;
                }
            }
            _ => {
                for i in 0..n {
                    let row = &s.jac[i * n..(i + 1) * n];
                    y[i] = row.iter().zip(v).map(|(a, b)| a * b).sum();
                }
            }
        }
    }
}

/// The Jacobian's structural pattern, row-major `n × n` for `n = 1 +` species: the
/// temperature row and column dense (the heat release and the rates' temperature dependence),
/// the species block from the mechanism ([`Kinetics::jacobian_pattern`]), and the diagonal.
fn structural_pattern(kin: &Kinetics) -> Vec<bool> {
    let n = kin.n_species() + 1;
    let mut p = vec![false; n * n];
    for k in 0..n {
        p[k] = true;
        p[k * n] = true;
        p[k * n + k] = true;
    }
    for (i, k) in kin.jacobian_pattern() {
        p[(i + 1) * n + k + 1] = true;
    }
    p
}

fn solver_error(time: f64, temperature: f64, message: impl ToString) -> KineticsError {
    KineticsError::Solver {
        time,
        temperature,
        message: message.to_string(),
    }
}

/// Integrate an adiabatic reactor from `init` to `opts.t_end`.
///
/// Errors: [`KineticsError::InvalidParameter`] for a bad initial state or option,
/// [`KineticsError::Solver`] if the integrator fails (with the time and temperature reached).
pub fn run(
    kin: &Kinetics,
    kind: &ReactorKind,
    init: &GasState,
    opts: &ReactorOptions,
) -> Result<ReactorRun, KineticsError> {
    let ns = kin.n_species();
    if init.mass_fractions.len() != ns {
        return Err(KineticsError::Mixture {
            problem: format!(
                "{} mass fractions for {ns} species",
                init.mass_fractions.len()
            ),
        });
    }
    let check = |parameter: &'static str, value: f64, ok: bool, allowed: &'static str| {
        if ok {
            Ok(())
        } else {
            Err(KineticsError::InvalidParameter {
                parameter,
                value,
                allowed,
            })
        }
    };
    let t0 = init.temperature;
    let p0 = init.pressure;
    check(
        "temperature",
        t0,
        t0.is_finite() && t0 > 0.0,
        "finite and > 0 K",
    )?;
    check(
        "pressure",
        p0,
        p0.is_finite() && p0 > 0.0,
        "finite and > 0 Pa",
    )?;
    check(
        "t_end",
        opts.t_end,
        opts.t_end.is_finite() && opts.t_end > 0.0,
        "finite and > 0 s",
    )?;
    check(
        "rtol",
        opts.rtol,
        opts.rtol > 0.0 && opts.rtol < 1.0,
        "0 < rtol < 1",
    )?;
    check("atol", opts.atol, opts.atol > 0.0, "> 0")?;
    if let ReactorKind::Volume(VolumeHistory::Piston {
        frequency,
        compression_ratio,
    }) = kind
    {
        check(
            "frequency",
            *frequency,
            frequency.is_finite() && *frequency > 0.0,
            "finite and > 0 Hz",
        )?;
        check(
            "compression_ratio",
            *compression_ratio,
            compression_ratio.is_finite() && *compression_ratio > 1.0,
            "finite and > 1",
        )?;
    }
    let inv_m: f64 = init
        .mass_fractions
        .iter()
        .zip(kin.molar_masses())
        .map(|(y, m)| y / m)
        .sum();
    let rho0 = p0 / (R_U * t0 * inv_m);
    let n = ns + 1;
    let sparse = opts.linear_algebra.is_sparse(ns, opts.clip_negative);
    let mut x0 = Vec::with_capacity(n);
    x0.push(t0);
    x0.extend_from_slice(&init.mass_fractions);

    let sys = System {
        kin,
        kind,
        rho0,
        p0,
        chemistry: opts.chemistry,
        scratch: RefCell::new(Scratch {
            ws: {
                let mut ws = kin.workspace();
                ws.clip_negative = opts.clip_negative;
                ws
            },
            c: vec![0.0; ns],
            wdot: vec![0.0; ns],
            dwdc: vec![0.0; ns * ns],
            xp: vec![0.0; n],
            f0: vec![0.0; n],
            f1: vec![0.0; n],
            jac: vec![0.0; n * n],
            jac_x: vec![0.0; n],
            jac_t: f64::NAN,
            jac_valid: false,
            pattern: if sparse {
                structural_pattern(kin)
            } else {
                Vec::new()
            },
        }),
        rhs_calls: Cell::new(0),
        jac_calls: Cell::new(0),
    };
    let start = Instant::now();
    let x_init = x0.clone();
    // the same integration on either linear algebra (the matrix type is the solver's type
    // parameter, so one body serves both)
    macro_rules! integrate {
        ($m:ty, $lu:ty) => {{
            let problem = OdeBuilder::<$m>::new()
                .t0(0.0)
                .h0(opts.h0)
                .rtol(opts.rtol)
                .atol([opts.atol])
                .rhs_implicit(
                    |x: &[f64], _p: &[f64], t: f64, dx: &mut [f64]| sys.rhs(t, x, dx),
                    |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                        sys.jac_mul(t, x, v, y)
                    },
                )
                .init(
                    move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x_init),
                    n,
                )
                .build()
                .map_err(|e| solver_error(0.0, t0, e))?;
            let mut solver = problem.bdf::<$lu>().map_err(|e| solver_error(0.0, t0, e))?;
            solver.config_mut().maximum_number_timesteps = opts.max_steps;
            solver
                .set_stop_time(opts.t_end)
                .map_err(|e| solver_error(0.0, t0, e))?;

            // peak detection: the three steps around the largest dT/dt
            let mut prev = (0.0, f64::NEG_INFINITY);
            let mut best: [(f64, f64); 3] = [(0.0, f64::NEG_INFINITY); 3];
            let mut best_temperature = t0;
            let mut need_next = false;
            let mut max_temperature = t0;
            let mut steps = 0usize;
            let mut traj = opts.record.then(|| Trajectory {
                t: vec![0.0],
                temperature: vec![t0],
                pressure: vec![p0],
            });
            loop {
                let step = solver.step();
                let state = solver.state();
                let (time, temp) = (state.t, state.y.get_index(0));
                let reason = step.map_err(|e| solver_error(time, temp, e))?;
                steps += 1;
                if !temp.is_finite() || !(1.0..=20_000.0).contains(&temp) {
                    return Err(solver_error(time, temp, "temperature left 1 K … 20 000 K"));
                }
                let dtdt = state.dy.get_index(0);
                max_temperature = max_temperature.max(temp);
                if need_next {
                    best[2] = (time, dtdt);
                    need_next = false;
                }
                if dtdt > best[1].1 {
                    best = [prev, (time, dtdt), (f64::NAN, f64::NAN)];
                    best_temperature = temp;
                    need_next = true;
                }
                prev = (time, dtdt);
                if let Some(tr) = traj.as_mut() {
                    let y = state.y.clone_as_vec();
                    let inv_m: f64 = y[1..]
                        .iter()
                        .zip(kin.molar_masses())
                        .map(|(y, m)| y / m)
                        .sum();
                    let rho = sys.density(time, temp, &y[1..]);
                    tr.t.push(time);
                    tr.temperature.push(temp);
                    tr.pressure.push(rho * R_U * temp * inv_m);
                }
                if matches!(reason, OdeSolverStopReason::TstopReached) {
                    break;
                }
            }
            (
                best,
                steps,
                traj,
                max_temperature,
                best_temperature,
                // (no step came after the largest dT/dt, or dT/dt had not fallen below half
                // of it by the end)
                need_next || (best[1].1 > 0.0 && prev.1 >= 0.5 * best[1].1),
                prev,
                solver.state().y.clone_as_vec(),
            )
        }};
    }
    let (best, steps, traj, max_temperature, best_temperature, at_end, last, y) = if sparse {
        integrate!(diffsol::FaerSparseMat<f64>, diffsol::FaerSparseLU<f64>)
    } else {
        integrate!(M, Lu)
    };
    let peak_time = parabola_peak(best);
    let t_final = y[0];
    let yk = y[1..].to_vec();
    let inv_m: f64 = yk.iter().zip(kin.molar_masses()).map(|(y, m)| y / m).sum();
    let rho = sys.density(opts.t_end, t_final, &yk);
    let wall_time = start.elapsed().as_secs_f64();
    Ok(ReactorRun {
        final_state: GasState {
            temperature: t_final,
            pressure: rho * R_U * t_final * inv_m,
            mass_fractions: yk,
        },
        peak: PeakHeatRelease {
            time: peak_time,
            dtdt: best[1].1,
            temperature: best_temperature,
            at_end,
            last,
        },
        max_temperature,
        steps,
        rhs_evaluations: sys.rhs_calls.get(),
        jacobian_evaluations: sys.jac_calls.get(),
        wall_time,
        trajectory: traj,
    })
}

/// Vertex of the parabola through three `(t, value)` points around a maximum; the middle
/// time if the points do not bracket a maximum.
fn parabola_peak(p: [(f64, f64); 3]) -> f64 {
    let [(t0, d0), (t1, d1), (t2, d2)] = p;
    if !(t0.is_finite() && t2.is_finite() && d0.is_finite() && d2.is_finite())
        || t0 >= t1
        || t2 <= t1
    {
        return t1;
    }
    let a = ((d2 - d1) / (t2 - t1) - (d1 - d0) / (t1 - t0)) / (t2 - t0);
    if a >= 0.0 {
        return t1;
    }
    let b = (d1 - d0) / (t1 - t0) - a * (t1 + t0);
    let tv = -b / (2.0 * a);
    tv.clamp(t0, t2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sparse LU (faer, on the mechanism's structural pattern) integrates the same
    /// equations as the dense one: GRI-Mech 3.0 (53 species; its three-body rows are dense)
    /// ignites at the same time and ends in the same state. Both runs are held to rtol 1e-9
    /// by the same error control, and only the rounding of the linear solves differs, which
    /// moves the Newton iterates and so the step sequence by round-off: measured 3e-11
    /// relative on the delay; 1e-7 leaves two orders of margin and still catches a wrong
    /// pattern (a missing entry slows Newton and fails the run, or shifts the delay by far
    /// more). The sparse run must also take about the same steps (within 2 %).
    #[test]
    fn the_sparse_lu_integrates_as_the_dense_one() {
        let text = include_str!("../data/gri30.yaml");
        let mech = crate::Mechanism::from_yaml(text, None).unwrap();
        let kin = Kinetics::new(&mech);
        let x =
            crate::mixture::mole_fractions_at_phi(&mech, "CH4:1", "O2:1, N2:3.76", 0.5).unwrap();
        let init = GasState {
            temperature: 1300.0,
            pressure: 20.0 * 101_325.0,
            mass_fractions: crate::mixture::mass_fractions(&mech, &x),
        };
        let run = |la| {
            let opts = ReactorOptions {
                t_end: 2e-3,
                linear_algebra: la,
                ..Default::default()
            };
            super::run(&kin, &ReactorKind::ConstantVolume, &init, &opts).unwrap()
        };
        let (dense, sparse) = (run(LinearAlgebra::Dense), run(LinearAlgebra::Sparse));
        assert!(dense.max_temperature > 2000.0, "ignites");
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(
            rel(sparse.peak.time, dense.peak.time) < 1e-7,
            "{} {}",
            sparse.peak.time,
            dense.peak.time
        );
        assert!(
            rel(
                sparse.final_state.temperature,
                dense.final_state.temperature
            ) < 1e-7
        );
        assert!(
            rel(sparse.steps as f64, dense.steps as f64) < 0.02,
            "{} {}",
            sparse.steps,
            dense.steps
        );
        // the automatic choice is dense for a mechanism of this size
        assert!(!LinearAlgebra::Auto.is_sparse(kin.n_species(), false));
        assert!(LinearAlgebra::Auto.is_sparse(SPARSE_FROM_SPECIES, false));
        // ... and dense for the clipped runs, where the sparse LU is measured to be worse
        assert!(!LinearAlgebra::Auto.is_sparse(SPARSE_FROM_SPECIES, true));
    }

    /// The structural pattern holds every entry the analytic Jacobian makes non-zero, at a
    /// state where every species is present (so that every rate law is live).
    #[test]
    fn the_structural_pattern_covers_the_jacobian() {
        for text in [
            include_str!("../data/h2o2.yaml"),
            include_str!("../data/gri30.yaml"),
        ] {
            let mech = crate::Mechanism::from_yaml(text, None).unwrap();
            let kin = Kinetics::new(&mech);
            let ns = kin.n_species();
            let mut ws = kin.workspace();
            let c: Vec<f64> = (0..ns).map(|k| 1.0 + 0.3 * k as f64).collect();
            let mut w = vec![0.0; ns];
            kin.production_rates(1500.0, &c, &mut ws, &mut w);
            let mut jac = vec![0.0; ns * ns];
            kin.jacobian(&c, &mut ws, &mut jac, ns, 0, 0);
            let p = structural_pattern(&kin);
            let n = ns + 1;
            let mut nonzeros = 0;
            for i in 0..ns {
                for k in 0..ns {
                    if jac[i * ns + k] != 0.0 {
                        nonzeros += 1;
                        assert!(p[(i + 1) * n + k + 1], "({i}, {k}) missing");
                    }
                }
            }
            assert!(nonzeros > ns, "a live Jacobian");
            // ... and the temperature row and column, and the diagonal
            assert!((0..n).all(|k| p[k] && p[k * n] && p[k * n + k]));
        }
    }

    #[test]
    fn parabola_vertex() {
        // d = -(t - 1.3)^2
        let f = |t: f64| -(t - 1.3) * (t - 1.3);
        let p = parabola_peak([(1.0, f(1.0)), (1.2, f(1.2)), (1.5, f(1.5))]);
        assert!((p - 1.3).abs() < 1e-12);
        assert_eq!(
            parabola_peak([(1.0, 0.0), (1.2, 1.0), (f64::NAN, f64::NAN)]),
            1.2
        );
    }

    #[test]
    fn piston_volume_and_rate() {
        let h = VolumeHistory::Piston {
            frequency: 100.0,
            compression_ratio: 10.0,
        };
        assert!((h.at(0.0).0 - 1.0).abs() < 1e-15);
        assert!((h.at(0.005).0 - 0.1).abs() < 1e-12);
        // (dV/dt)/V against a central difference
        let t = 0.0021;
        let e = 1e-8;
        let fd = (h.at(t + e).0 - h.at(t - e).0) / (2.0 * e) / h.at(t).0;
        assert!((h.at(t).1 / fd - 1.0).abs() < 1e-6);
    }
}
