//! Ignition: constant-volume ignition delays, piston compressions at an engine speed, and the
//! compression ratio a charge needs to ignite (Tian et al. 2009, Fig. 6).
//!
//! - Ignition delay: the time of the largest `dT/dt` of an adiabatic constant-volume reactor,
//!   counted as an ignition if the temperature rises by more than [`IGNITION_RISE`].
//! - Compression: the charge starts at the intake state at bottom dead centre and follows
//!   [`VolumeHistory::Piston`] for one cycle (compression and expansion, `t = 0 … 1/f`). It
//!   ignites if its peak temperature exceeds that of the motored (frozen-chemistry)
//!   compression by more than [`IGNITION_RISE`]; the ignition time is that of the largest
//!   `dT/dt`.
//! - Needed compression ratio: bisection on `r` (ignition is monotone in `r`) until the bracket
//!   is narrower than the tolerance.

use crate::reactor::{self, GasState, ReactorKind, ReactorOptions, ReactorRun, VolumeHistory};
use crate::{Kinetics, KineticsError};
use freepiston_gas::R_U;

/// Temperature rise above the non-reacting reference that counts as ignition \[K\].
pub const IGNITION_RISE: f64 = 400.0;

/// Result of a constant-volume ignition-delay run.
#[derive(Clone, Debug)]
pub struct IgnitionDelay {
    /// Time of the largest `dT/dt` \[s\], if the mixture ignited before the end time.
    pub delay: Option<f64>,
    /// Temperature at the end time \[K\].
    pub final_temperature: f64,
    /// Pressure at the end time \[Pa\].
    pub final_pressure: f64,
    /// The reactor run (statistics, peak, wall time).
    pub run: ReactorRun,
}

/// Constant-volume ignition delay of `init`, integrated to `opts.t_end`.
pub fn ignition_delay(
    kin: &Kinetics,
    init: &GasState,
    opts: &ReactorOptions,
) -> Result<IgnitionDelay, KineticsError> {
    let run = reactor::run(kin, &ReactorKind::ConstantVolume, init, opts)?;
    let ignited = run.max_temperature - init.temperature > IGNITION_RISE;
    Ok(IgnitionDelay {
        delay: ignited.then_some(run.peak.time),
        final_temperature: run.final_state.temperature,
        final_pressure: run.final_state.pressure,
        run,
    })
}

/// Temperature of a frozen-composition adiabatic reversible compression from `t0` \[K\] to the
/// volume ratio `v_ratio = V/V₀` (`c_v(T) dT/T = −R dV/V`, fourth-order Runge–Kutta in `ln V`).
pub fn motored_temperature(kin: &Kinetics, mass_fractions: &[f64], t0: f64, v_ratio: f64) -> f64 {
    let table = Isentrope::new(kin, mass_fractions, t0, v_ratio.min(1.0), 200);
    table.temperature(v_ratio)
}

/// Frozen-composition isentrope `T(V/V₀)` tabulated in `ln(V/V₀)`.
#[derive(Clone, Debug)]
pub struct Isentrope {
    /// `ln(V/V₀)`, decreasing from 0.
    pub ln_v: Vec<f64>,
    /// Temperatures \[K\].
    pub t: Vec<f64>,
}

impl Isentrope {
    /// Tabulate from `V/V₀ = 1` down to `v_min` in `n` steps.
    pub fn new(kin: &Kinetics, y: &[f64], t0: f64, v_min: f64, n: usize) -> Isentrope {
        let mm = kin.molar_masses();
        let r: f64 = R_U * y.iter().zip(mm).map(|(y, m)| y / m).sum::<f64>();
        let table = kin.thermo();
        let mut at = crate::thermo::ThermoAt::default();
        let cp = |t: f64| {
            table.eval(t, &mut at);
            R_U * y
                .iter()
                .zip(mm)
                .zip(&at.cp_r)
                .map(|((y, m), c)| y / m * c)
                .sum::<f64>()
        };
        Isentrope::from_heat_capacity(r, cp, t0, v_min, n)
    }

    /// Tabulate the isentrope of a gas of gas constant `r` [J/(kg K)] and specific heat
    /// `cp(T)` [J/(kg K)] (any gas model, e.g. `freepiston-gas`'s NASA-7 mixtures) from
    /// `V/V₀ = 1` at `t0` \[K\] down to `v_min` in `n` steps: `dT/d ln V = −R T/(c_p − R)`,
    /// fourth-order Runge–Kutta.
    pub fn from_heat_capacity(
        r: f64,
        mut cp: impl FnMut(f64) -> f64,
        t0: f64,
        v_min: f64,
        n: usize,
    ) -> Isentrope {
        let mut dtdlnv = |t: f64| -r * t / (cp(t) - r);
        let n = n.max(1);
        let h = v_min.ln() / n as f64;
        let mut ln_v = Vec::with_capacity(n + 1);
        let mut ts = Vec::with_capacity(n + 1);
        let mut t = t0;
        ln_v.push(0.0);
        ts.push(t);
        for i in 0..n {
            let k1 = dtdlnv(t);
            let k2 = dtdlnv(t + 0.5 * h * k1);
            let k3 = dtdlnv(t + 0.5 * h * k2);
            let k4 = dtdlnv(t + h * k3);
            t += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            ln_v.push(h * (i + 1) as f64);
            ts.push(t);
        }
        Isentrope { ln_v, t: ts }
    }

    /// `T` \[K\] at `V/V₀` (linear in `ln V`; clamped to the table).
    pub fn temperature(&self, v_ratio: f64) -> f64 {
        let x = v_ratio.ln();
        let n = self.ln_v.len();
        if n == 1 || x >= 0.0 {
            return self.t[0];
        }
        let h = self.ln_v[1];
        let s = (x / h).max(0.0);
        let i = (s.floor() as usize).min(n - 2);
        let w = (s - i as f64).min(1.0);
        self.t[i] + w * (self.t[i + 1] - self.t[i])
    }
}

/// Result of one piston compression–expansion cycle.
#[derive(Clone, Debug)]
pub struct Compression {
    /// Whether the charge ignited during the cycle.
    pub ignited: bool,
    /// Time of the largest `dT/dt` from bottom dead centre \[s\], if it ignited.
    pub ignition_time: Option<f64>,
    /// Peak temperature \[K\].
    pub max_temperature: f64,
    /// Peak temperature of the motored (frozen) compression \[K\].
    pub motored_max_temperature: f64,
    /// The reactor run.
    pub run: ReactorRun,
}

/// One cycle (`t = 0 … 1/f`; negative concentrations clipped, see
/// [`ReactorOptions::clip_negative`]) of the piston compression at `frequency` \[Hz\] and compression
/// ratio `r` from the intake state at bottom dead centre.
pub fn compression(
    kin: &Kinetics,
    intake: &GasState,
    frequency: f64,
    r: f64,
    opts: &ReactorOptions,
) -> Result<Compression, KineticsError> {
    if !(frequency.is_finite() && frequency > 0.0) {
        return Err(KineticsError::InvalidParameter {
            parameter: "frequency",
            value: frequency,
            allowed: "positive and finite [Hz]",
        });
    }
    let kind = ReactorKind::Volume(VolumeHistory::Piston {
        frequency,
        compression_ratio: r,
    });
    let o = ReactorOptions {
        t_end: 1.0 / frequency,
        clip_negative: true,
        ..opts.clone()
    };
    let run = reactor::run(kin, &kind, intake, &o)?;
    let motored = motored_temperature(kin, &intake.mass_fractions, intake.temperature, 1.0 / r);
    let ignited = run.max_temperature - motored > IGNITION_RISE;
    Ok(Compression {
        ignited,
        ignition_time: ignited.then_some(run.peak.time),
        max_temperature: run.max_temperature,
        motored_max_temperature: motored,
        run,
    })
}

/// Outcome of the search for the compression ratio needed to ignite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NeededRatio {
    /// The smallest igniting ratio, within the tolerance (the upper end of the final bracket).
    Found(f64),
    /// Even the lowest ratio of the bracket ignites.
    BelowRange(f64),
    /// Not even the highest ratio of the bracket ignites.
    AboveRange(f64),
}

impl NeededRatio {
    /// The ratio if found.
    pub fn value(&self) -> Option<f64> {
        match self {
            NeededRatio::Found(r) => Some(*r),
            _ => None,
        }
    }
}

/// Bisection on the compression ratio in `[r_lo, r_hi]` until the bracket is narrower than
/// `tol` (absolute, in compression ratio).
pub fn needed_compression_ratio(
    kin: &Kinetics,
    intake: &GasState,
    frequency: f64,
    (r_lo, r_hi): (f64, f64),
    tol: f64,
    opts: &ReactorOptions,
) -> Result<NeededRatio, KineticsError> {
    if !(r_lo > 1.0 && r_hi > r_lo && tol > 0.0) {
        return Err(KineticsError::InvalidParameter {
            parameter: "compression-ratio bracket",
            value: r_lo,
            allowed: "1 < r_lo < r_hi and tol > 0",
        });
    }
    if !compression(kin, intake, frequency, r_hi, opts)?.ignited {
        return Ok(NeededRatio::AboveRange(r_hi));
    }
    if compression(kin, intake, frequency, r_lo, opts)?.ignited {
        return Ok(NeededRatio::BelowRange(r_lo));
    }
    let (mut lo, mut hi) = (r_lo, r_hi);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if compression(kin, intake, frequency, mid, opts)?.ignited {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(NeededRatio::Found(hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mechanism;

    #[test]
    fn isentrope_of_a_perfect_monatomic_gas() {
        // AR alone: cp/R = 2.5 exactly, so T V^(2/3) is constant.
        let m = Mechanism::from_yaml(include_str!("../data/h2o2.yaml"), None).unwrap();
        let kin = Kinetics::new(&m);
        let mut y = vec![0.0; m.n_species()];
        y[m.species_index("AR").unwrap()] = 1.0;
        let t = motored_temperature(&kin, &y, 300.0, 0.1);
        let exact = 300.0 * 10f64.powf(2.0 / 3.0);
        assert!((t / exact - 1.0).abs() < 1e-9, "{t} {exact}");
    }

    /// A speed that fails is its own error, naming the speed, and the speeds that worked are
    /// kept (a long study used to lose every finished speed to one failure).
    #[test]
    fn a_failing_speed_keeps_the_others() {
        let m = Mechanism::from_yaml(include_str!("../data/h2o2.yaml"), None).unwrap();
        let kin = Kinetics::new(&m);
        // stoichiometric hydrogen in oxygen diluted by argon
        let mut y = vec![0.0; m.n_species()];
        for (name, x) in [("H2", 2.0 * 2.016), ("O2", 31.998), ("AR", 3.76 * 39.948)] {
            y[m.species_index(name).unwrap()] = x;
        }
        let sum: f64 = y.iter().sum();
        y.iter_mut().for_each(|v| *v /= sum);
        let intake = GasState {
            temperature: 400.0,
            pressure: 101_325.0,
            mass_fractions: y,
        };
        let opts = ReactorOptions {
            rtol: 1e-6,
            atol: 1e-12,
            ..ReactorOptions::default()
        };
        let done = std::sync::atomic::AtomicUsize::new(0);
        let curve = ignition_curve(
            &kin,
            &intake,
            &[500.0, -1.0],
            (5.0, 60.0),
            1.0,
            &opts,
            &|_| {
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            },
        );
        assert_eq!(curve.len(), 2);
        // every speed reports its end, the failing one too
        assert_eq!(done.into_inner(), 2);
        let good = curve[0].as_ref().expect("500 Hz computes");
        assert_eq!(good.frequency, 500.0);
        assert!(matches!(good.needed, NeededRatio::Found(_)), "{good:?}");
        match &curve[1] {
            Err(e @ KineticsError::AtSpeed { frequency, source }) => {
                assert_eq!(*frequency, -1.0);
                assert!(matches!(**source, KineticsError::InvalidParameter { .. }));
                assert!(e.to_string().starts_with("at -60 rpm: frequency"), "{e}");
            }
            other => panic!("{other:?}"),
        }
    }
}

/// One point of an ignition curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Engine frequency \[Hz\].
    pub frequency: f64,
    /// Needed compression ratio.
    pub needed: NeededRatio,
    /// Ignition time at the needed ratio [s from bottom dead centre], if found.
    pub ignition_time: Option<f64>,
}

/// Run `f` over `items` on up to `available_parallelism` threads, keeping the order.
pub fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let workers = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<R>>> =
        items.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if i >= items.len() {
                    break;
                }
                let r = f(&items[i]);
                if let Ok(mut slot) = results[i].lock() {
                    *slot = Some(r);
                }
            });
        }
    });
    results
        .into_iter()
        .filter_map(|m| m.into_inner().ok().flatten())
        .collect()
}

/// The compression ratio needed to ignite at each frequency \[Hz\] (Tian et al. Fig. 6), by
/// [`needed_compression_ratio`], the speeds in parallel. `done` is called with each frequency
/// as its point is finished (from the worker thread that computed it), for progress reports.
///
/// One result per frequency, in their order: a speed that fails is its own
/// [`KineticsError::AtSpeed`], and the others are kept (a long study does not lose its
/// finished speeds to one that failed).
pub fn ignition_curve(
    kin: &Kinetics,
    intake: &GasState,
    frequencies: &[f64],
    bracket: (f64, f64),
    tol: f64,
    opts: &ReactorOptions,
    done: &(dyn Fn(f64) + Sync),
) -> Vec<Result<CurvePoint, KineticsError>> {
    parallel_map(frequencies, |&f| {
        let point = || -> Result<CurvePoint, KineticsError> {
            let needed = needed_compression_ratio(kin, intake, f, bracket, tol, opts)?;
            let ignition_time = match needed {
                NeededRatio::Found(r) => compression(kin, intake, f, r, opts)?.ignition_time,
                _ => None,
            };
            Ok(CurvePoint {
                frequency: f,
                needed,
                ignition_time,
            })
        };
        let r = point().map_err(|e| at_speed(f, e));
        done(f);
        r
    })
}

/// `e` as the failure of the speed study's point at `frequency` \[Hz\].
pub fn at_speed(frequency: f64, e: KineticsError) -> KineticsError {
    match e {
        e @ KineticsError::AtSpeed { .. } => e,
        e => KineticsError::AtSpeed {
            frequency,
            source: Box::new(e),
        },
    }
}
