//! Ignition: constant-volume ignition delays, piston compressions at an engine speed, and the
//! compression ratio a charge needs to ignite (Tian et al. 2009, Fig. 6).
//!
//! - Ignition delay: the time of the largest `dT/dt` of an adiabatic constant-volume reactor,
//!   counted as an ignition if the temperature rises by more than [`IGNITION_RISE`] and
//!   `dT/dt` has fallen below half its largest by the run's end ([`ignition_of`]: a run whose
//!   end cuts into the rise has its largest `dT/dt` at the end, which is no peak, or, for a
//!   two-stage fuel, at the first stage's peak).
//! - Compression: the charge starts at the intake state at bottom dead centre and follows
//!   [`VolumeHistory::Piston`] for one cycle (compression and expansion, `t = 0 … 1/f`). It
//!   ignites if its peak temperature exceeds that of the motored (frozen-chemistry)
//!   compression by more than [`IGNITION_RISE`], by the same criterion; the ignition time is
//!   that of the largest `dT/dt`.
//! - Needed compression ratio: bisection on `r` (ignition is monotone in `r`) until the bracket
//!   is narrower than the tolerance.

use crate::reactor::{self, GasState, ReactorKind, ReactorOptions, ReactorRun, VolumeHistory};
use crate::{Kinetics, KineticsError};
use freepiston_gas::R_U;

/// Temperature rise above the non-reacting reference that counts as ignition \[K\].
pub const IGNITION_RISE: f64 = 400.0;

/// Why a run found no ignition (see [`ignition_of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoIgnition {
    /// The temperature rose by `rise` \[K\] above the reference, not more than
    /// [`IGNITION_RISE`]; `rising_at_end`: `dT/dt` had not fallen below half its largest by
    /// the end of the run (the mixture may still ignite later).
    SmallRise {
        /// Largest temperature rise above the reference \[K\].
        rise: f64,
        /// Whether `dT/dt` had not fallen below half its largest by the run's last step.
        rising_at_end: bool,
    },
    /// The temperature rose by more than [`IGNITION_RISE`], but `dT/dt` had not fallen below
    /// half its largest by the run's end: the ignition's peak lies at or beyond the end time,
    /// so its time is not known.
    StillRising {
        /// The end of the run \[s\].
        time: f64,
        /// Temperature there \[K\].
        temperature: f64,
        /// `dT/dt` there \[K/s\].
        dtdt: f64,
    },
}

impl std::fmt::Display for NoIgnition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            NoIgnition::SmallRise {
                rise,
                rising_at_end,
            } => {
                write!(
                    f,
                    "the temperature rose {rise:.1} K, not more than {IGNITION_RISE} K"
                )?;
                if rising_at_end {
                    write!(f, ", and was still rising fast at the end")?;
                }
                Ok(())
            }
            NoIgnition::StillRising {
                temperature, dtdt, ..
            } => write!(
                f,
                "the temperature was still rising fast at the end (T = {temperature:.1} K, dT/dt = {dtdt:.3e} K/s, not below half its largest): the ignition's largest dT/dt lies beyond the end time"
            ),
        }
    }
}

/// The ignition time of `run` \[s\]: the time of its largest `dT/dt`, if its temperature rose
/// more than [`IGNITION_RISE`] above `reference` \[K\] (the initial temperature of a reactor,
/// the motored peak of a compression) and `dT/dt` has fallen below half its largest by the
/// run's end ([`crate::reactor::PeakHeatRelease::at_end`]: otherwise the run's end cut into
/// the rise, and the time would be the end time, or a two-stage fuel's first peak, not the
/// ignition's).
pub fn ignition_of(run: &ReactorRun, reference: f64) -> Result<f64, NoIgnition> {
    let rise = run.max_temperature - reference;
    if rise <= IGNITION_RISE || rise.is_nan() {
        return Err(NoIgnition::SmallRise {
            rise,
            rising_at_end: run.peak.at_end,
        });
    }
    if run.peak.at_end {
        return Err(NoIgnition::StillRising {
            time: run.peak.last.0,
            temperature: run.final_state.temperature,
            dtdt: run.peak.last.1,
        });
    }
    Ok(run.peak.time)
}

/// Result of a constant-volume ignition-delay run.
#[derive(Clone, Debug)]
pub struct IgnitionDelay {
    /// Time of the largest `dT/dt` \[s\], if the mixture ignited before the end time
    /// ([`ignition_of`]).
    pub delay: Option<f64>,
    /// Why there is no delay, if there is none.
    pub no_ignition: Option<NoIgnition>,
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
    ignition_delay_in(kin, &ReactorKind::ConstantVolume, init, opts)
}

/// Ignition delay of `init` in a reactor of `kind` (e.g. constant pressure), integrated to
/// `opts.t_end`; the delay by [`ignition_of`] from the initial temperature.
pub fn ignition_delay_in(
    kin: &Kinetics,
    kind: &ReactorKind,
    init: &GasState,
    opts: &ReactorOptions,
) -> Result<IgnitionDelay, KineticsError> {
    let run = reactor::run(kin, kind, init, opts)?;
    let found = ignition_of(&run, init.temperature);
    Ok(IgnitionDelay {
        delay: found.ok(),
        no_ignition: found.err(),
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
    /// Whether the charge ignited during the cycle ([`ignition_of`] from the motored peak).
    pub ignited: bool,
    /// Why it did not, if it did not.
    pub no_ignition: Option<NoIgnition>,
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
    let found = ignition_of(&run, motored);
    Ok(Compression {
        ignited: found.is_ok(),
        no_ignition: found.err(),
        ignition_time: found.ok(),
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

    /// A run whose end cuts into the temperature rise is no ignition found: methane in air at
    /// 1000 K and 20 bar ignites at 38.940 ms (Cantera 3.2: the same), and a run to 38.93 ms
    /// has risen 482 K by its end, its largest dT/dt its last step. That was reported as a
    /// delay of 38.9300 ms, the end time; it is now "still rising", with the temperature
    /// there. A run ended just after the peak finds the same delay as a long one.
    #[test]
    fn a_run_ended_during_the_rise_finds_no_ignition() {
        let m = Mechanism::from_yaml(include_str!("../data/gri30.yaml"), None).unwrap();
        let kin = Kinetics::new(&m);
        let x = crate::mixture::mole_fractions_at_phi(&m, "CH4:1", "O2:1, N2:3.76", 1.0).unwrap();
        let init = GasState {
            temperature: 1000.0,
            pressure: 20e5,
            mass_fractions: crate::mixture::mass_fractions(&m, &x),
        };
        let delay = |t_end: f64| {
            let opts = ReactorOptions {
                t_end,
                ..ReactorOptions::default()
            };
            ignition_delay(&kin, &init, &opts).unwrap()
        };
        let full = delay(0.1);
        let d = full.delay.expect("ignites within 0.1 s");
        assert!((d - 38.9402e-3).abs() < 2e-6, "{d}");
        assert_eq!(full.no_ignition, None);
        assert!(!full.run.peak.at_end);

        let cut = delay(38.93e-3);
        assert_eq!(cut.delay, None, "{:?}", cut.run.peak);
        assert!(cut.run.peak.at_end);
        match cut.no_ignition {
            Some(NoIgnition::StillRising {
                time, temperature, ..
            }) => {
                assert!((time - 38.93e-3).abs() < 1e-12, "{time}");
                assert!((temperature - 1482.4).abs() < 1.0, "{temperature}");
                assert_eq!(temperature, cut.final_temperature);
            }
            other => panic!("{other:?}"),
        }
        let why = cut.no_ignition.unwrap().to_string();
        assert!(
            why.starts_with("the temperature was still rising fast at the end (T = 1482."),
            "{why}"
        );
        // a run well short of the rise: too small a rise, and still rising
        let early = delay(30e-3);
        assert!(
            matches!(
                early.no_ignition,
                Some(NoIgnition::SmallRise {
                    rising_at_end: true,
                    ..
                })
            ),
            "{:?}",
            early.no_ignition
        );
        // ended just after the peak: the same delay
        let after = delay(38.96e-3);
        let d2 = after.delay.expect("the peak is inside");
        assert!((d2 / d - 1.0).abs() < 1e-6, "{d2} {d}");
    }

    /// A two-stage fuel's run cut between its stages is no ignition found either: n-dodecane
    /// in air at 700 K and 20 atm has a first peak of dT/dt (4.25e8 K/s at 3.6100 ms) just
    /// before the ignition's (1.1e9 K/s at 3.6110 ms; Cantera 3.2: 3.61104 ms), and an end
    /// time of 3.6102 ms reported the first as the delay. `dT/dt` had not fallen below half
    /// of it by the end, so the run is "still rising"; the full run finds the ignition.
    #[test]
    fn a_two_stage_run_cut_between_its_stages_finds_no_ignition() {
        let m = Mechanism::from_yaml(
            include_str!("../data/nDodecane_Reitz.yaml"),
            Some("nDodecane_IG"),
        )
        .unwrap();
        let kin = Kinetics::new(&m);
        let x =
            crate::mixture::mole_fractions_at_phi(&m, "c12h26:1", "O2:1, N2:3.76", 1.0).unwrap();
        let init = GasState {
            temperature: 700.0,
            pressure: 20.0 * 101_325.0,
            mass_fractions: crate::mixture::mass_fractions(&m, &x),
        };
        let delay = |t_end: f64| {
            let opts = ReactorOptions {
                t_end,
                ..ReactorOptions::default()
            };
            ignition_delay(&kin, &init, &opts).unwrap()
        };
        let full = delay(10e-3);
        let d = full.delay.expect("ignites within 10 ms");
        // (within 5e-4 of Cantera's 3.61104 ms: the two agree to ~1e-5 at these tolerances)
        assert!((d / 3.61104e-3 - 1.0).abs() < 5e-4, "{d}");
        let cut = delay(3.6102e-3);
        assert_eq!(cut.delay, None, "{:?}", cut.run.peak);
        // (what it says is of the end, not of the first stage's peak)
        match cut.no_ignition {
            Some(NoIgnition::StillRising {
                time, temperature, ..
            }) => {
                assert!((time - 3.6102e-3).abs() < 1e-12, "{time}");
                assert_eq!(temperature, cut.final_temperature);
            }
            other => panic!("{other:?}"),
        }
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
