//! Points between a run's recorded steps, for figures: the cubic Hermite interpolant of each
//! step from its two end states and the network's derivatives there.
//!
//! A run records one state per accepted step (steps of ~1–50 µs in the HCCI engine, ~0.1–1 ms
//! in the compressor's shot), so a trace drawn through the records alone is a polygon where the
//! solution bends fastest: the HCCI engine's pressure peak near TDC is a spike of three points,
//! 8–9 µs apart with jumps of 1.2 MPa between them. Between two records `(t₀, y₀)` and
//! `(t₁, y₁)` of one step, with `h = t₁ − t₀`, `s = (t − t₀)/h` and the derivatives
//! `f₀ = f(t₀, y₀)`, `f₁ = f(t₁, y₁)`,
//!
//! ```text
//! y(s) = (2s³ − 3s² + 1) y₀ + (s³ − 2s² + s) h f₀ + (−2s³ + 3s²) y₁ + (s³ − s²) h f₁
//! ```
//!
//! which passes through both records with their slopes and is third-order accurate: its error
//! is at most `h⁴/384 · max |y⁗|` on the step (Burden & Faires, *Numerical Analysis*, §3.4).
//! That is the interpolant every step of an explicit Runge–Kutta method admits from its ends
//! (Hairer, Nørsett & Wanner I, §II.6); the solver's own higher-order dense output is only to be
//! had during the run (`SolverOptions::sample_times`), before it is known which cycles are shown.
//! (Written here: it is four lines of arithmetic on the network's own derivative, which no
//! interpolation crate knows.)
//!
//! A step whose end is an event that acts (a mode switched, a state reset: the reed striking
//! its seat, the ignition, the trapping) is left straight, since the derivative at its end
//! belongs to the state before the event while the record holds the one after; an event that
//! only observes (a turning point such as TDC, a pressure crossing) leaves both as they were,
//! and its step is filled in. So is left straight a step across which the modes differ,
//! and any interpolated point the network cannot evaluate (a trace is never given a state the
//! model refuses). A point the model evaluates can still lie a hair outside what the solver
//! keeps: where a body starts from a stop faster than `t³` (the compressor's piston released
//! by its magnets, the reed leaving its seat) the cubic dips past the stop by ~1e-11 m, far
//! below any tolerance of the state and invisible in a figure.

use crate::network::{EventKind, Modes, Network};
use crate::solver::RunOutput;

/// The records of `out` with `per_step − 1` interpolated states inside each step (see the
/// module's doc); events, stop reason and statistics are kept as they are. `per_step ≤ 1`
/// returns the records alone.
pub fn refined(net: &Network, out: &RunOutput, per_step: usize) -> RunOutput {
    refined_where(net, out, per_step, |t, y, modes| {
        net.reset_guesses();
        net.eval(t, y, modes, None).is_ok()
    })
}

/// Whether a recorded time is that of an event that acts on the state or the modes (all but
/// a turning point, a pressure crossing and a root that needed no action, which leave both as
/// they were): the record there holds the state after the event, so the step ending there
/// ends, before its event, elsewhere. The times sorted, for a binary search per step (the
/// events of a long run number in the thousands).
pub fn acting_events(out: &RunOutput) -> impl Fn(f64) -> bool {
    let mut acting: Vec<f64> = out
        .events
        .iter()
        .filter(|e| {
            !matches!(
                e.kind,
                EventKind::TurningPoint | EventKind::Crossing | EventKind::Ignored
            )
        })
        .map(|e| e.time)
        .collect();
    acting.sort_by(f64::total_cmp);
    move |t: f64| acting.binary_search_by(|a| a.total_cmp(&t)).is_ok()
}

/// [`refined`] keeping the interpolated points that `keep` accepts, for a caller that checks
/// them more cheaply than a whole evaluation of the network (a cycle's peak pressure needs
/// only the cylinder's gas, `Network::chamber_state`, which refuses a state it cannot
/// evaluate by itself).
pub fn refined_where(
    net: &Network,
    out: &RunOutput,
    per_step: usize,
    keep: impl Fn(f64, &[f64], &Modes) -> bool,
) -> RunOutput {
    let mut r = RunOutput {
        times: Vec::with_capacity(out.times.len() * per_step.max(1)),
        states: Vec::with_capacity(out.times.len() * per_step.max(1)),
        modes: Vec::with_capacity(out.times.len() * per_step.max(1)),
        events: out.events.clone(),
        stop_reason: out.stop_reason.clone(),
        failure: out.failure.clone(),
        stats: out.stats.clone(),
        wall_time: out.wall_time,
        samples: out.samples.clone(),
    };
    let n = out.times.len();
    let is_event = acting_events(out);
    let mut f0 = vec![0.0; out.states.first().map_or(0, Vec::len)];
    let mut f1 = f0.clone();
    let mut y = f0.clone();
    // the step whose start `f0` already holds the derivative of: the previous step's end,
    // evaluated in the same modes from the same fixed guesses (so the same to the bit)
    let mut f0_at = None;
    for i in 0..n {
        r.times.push(out.times[i]);
        r.states.push(out.states[i].clone());
        r.modes.push(out.modes[i].clone());
        if i + 1 == n || per_step <= 1 {
            continue;
        }
        let (t0, t1) = (out.times[i], out.times[i + 1]);
        let h = t1 - t0;
        let modes = &out.modes[i];
        if h <= 0.0 || *modes != out.modes[i + 1] || is_event(t1) {
            continue;
        }
        let (y0, y1) = (&out.states[i], &out.states[i + 1]);
        // each evaluation from the network's fixed guesses, so that the points do not depend
        // on what it evaluated before (a cycle refined during the run and again afterwards)
        if f0_at != Some(i) {
            net.reset_guesses();
            if net.rhs(t0, y0, modes, &mut f0).is_some() {
                continue;
            }
        }
        net.reset_guesses();
        if net.rhs(t1, y1, modes, &mut f1).is_some() {
            continue;
        }
        for k in 1..per_step {
            let s = k as f64 / per_step as f64;
            let (s2, s3) = (s * s, s * s * s);
            let (a0, b0) = (2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * h);
            let (a1, b1) = (3.0 * s2 - 2.0 * s3, (s3 - s2) * h);
            for j in 0..y.len() {
                y[j] = a0 * y0[j] + b0 * f0[j] + a1 * y1[j] + b1 * f1[j];
            }
            let t = t0 + s * h;
            if keep(t, &y, modes) {
                r.times.push(t);
                r.states.push(y.clone());
                r.modes.push(modes.clone());
            }
        }
        // the next step starts where this one ends, in the same modes
        std::mem::swap(&mut f0, &mut f1);
        f0_at = Some(i + 1);
    }
    r
}
