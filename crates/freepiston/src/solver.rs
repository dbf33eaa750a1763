//! The integration driver: diffsol's explicit Tsitouras 5(4) method with root finding, state
//! resets at events, recording, and failure handling that keeps what was computed.
//!
//! The network's gas dynamics are mildly stiff only where a small chamber exchanges gas through a
//! large valve; the adaptive explicit method handles that with small steps and is several times
//! cheaper per step than an implicit one for these ~20-state systems. Events are roots of smooth
//! functions found by diffsol (the SUNDIALS secant/Illinois method); at a root the driver moves
//! the solver back to the root time (`state_mut_back`), lets the network reset the state and
//! modes, and continues.

use std::cell::RefCell;
use std::time::Instant;

use diffsol::{OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};

use crate::error::SimError;
use crate::network::{EventKind, EventRecord, Modes, Network};

type M = diffsol::NalgebraMat<f64>;
type V = diffsol::NalgebraVec<f64>;

/// When a run should end before its end time.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRule {
    /// Element name of the event (stop, observer, combustion model).
    pub element: String,
    /// Event kinds that end the run; empty means any kind (except `Ignored`).
    pub kinds: Vec<EventKind>,
}

/// How the integrator picks its next step size from its error estimates (diffsol's controller,
/// in the form `h_new = 0.9 h err^−(kI+kP)/5 err_prev^(kP/5)` with `err` the mean *squared*
/// scaled error of Tsitouras 5(4), whose embedded order is 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StepControl {
    /// diffsol's default, the integral controller `kI = 0.5, kP = 0`: `h ∝ err_rms^−1/5`.
    /// Kept for the free-piston compressor, whose short shots it integrates with an energy
    /// audit 10–60× tighter than the PI controller below happens to (the same tolerance, a
    /// different step sequence; docs/performance.md).
    #[default]
    Integral,
    /// The PI controller of Gustafsson (1991), `kI = 0.3, kP = 0.15`: `h ∝ err_rms^−0.18
    /// err_prev,rms^0.06`, close to the gains Hairer & Wanner use in DOPRI5 (`α = 0.2 − 0.75 β`,
    /// `β = 0.04`). The integral controller's step sizes oscillate where the step is
    /// bounded by stability rather than accuracy, as in a ported engine's scavenging dwell,
    /// and every second step or so is rejected there; PI control damps the oscillation. On
    /// `tian2009` it cuts the rejected steps of a converged cycle from 161 to 77 (of the whole
    /// run, 4342 to 2327) and the right-hand-side evaluations by 9 %, with the same results to
    /// the printed digits.
    Pi,
}

impl StepControl {
    /// diffsol's `(kI, kP)`.
    fn gains(self) -> (f64, f64) {
        match self {
            StepControl::Integral => (0.5, 0.0),
            StepControl::Pi => (0.3, 0.15),
        }
    }
}

/// Integration settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// Start time \[s\].
    pub t0: f64,
    /// End time \[s\].
    pub t_end: f64,
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance per state (`None`: derived from `rtol` and the initial state scales).
    pub atol: Option<Vec<f64>>,
    /// Initial step \[s\].
    pub h0: f64,
    /// Largest number of steps.
    pub max_steps: usize,
    /// The scenario field that sets `max_steps` (`simulation.max_steps`), named in the
    /// step-limit error so the user knows what to raise; `None` for a built-in limit.
    pub max_steps_setting: Option<String>,
    /// Record every `record_every`-th accepted step (events and the end are always recorded).
    pub record_every: usize,
    /// Rules that end the run early.
    pub stop_rules: Vec<StopRule>,
    /// Step-size controller.
    pub step_control: StepControl,
    /// Times at which to sample the solution as well \[s\], ascending: each is interpolated
    /// within the step that spans it by the method's own dense output (fourth order for
    /// Tsitouras 5(4)), into [`RunOutput::samples`]. They do not change the steps taken, so a
    /// trace at even intervals costs nothing in accuracy or step count. Empty: none.
    pub sample_times: Vec<f64>,
    /// Factor on the default absolute tolerances of the states without a scale of their own
    /// [-]: the accumulators (the energy and mass that crossed each flow and boundary, which
    /// never feed back into the dynamics) and, in an HCCI network, the ignition integral and
    /// the fresh-charge masses (which do; the HCCI engine keeps the factor at 1). 1 by
    /// default. Their default scale is the whole gas mass, a large reservoir's included, so a
    /// run into a big reservoir integrates them more loosely than its audit needs; a factor
    /// below 1 closes the audit tighter at the cost of some steps.
    pub accumulator_atol_factor: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            t0: 0.0,
            t_end: 1.0,
            rtol: 1e-8,
            atol: None,
            h0: 1e-8,
            max_steps: 2_000_000,
            max_steps_setting: None,
            record_every: 1,
            stop_rules: Vec::new(),
            step_control: StepControl::Integral,
            sample_times: Vec::new(),
            accumulator_atol_factor: 1.0,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum StopReason {
    /// The end time was reached.
    EndTime,
    /// A stop rule fired.
    Event {
        /// Element.
        element: String,
        /// Kind.
        kind: EventKind,
    },
    /// The run failed (see `failure`).
    Failed,
}

/// Solver statistics.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test (each cost as much as an accepted one).
    pub rejected_steps: usize,
    /// Right-hand-side evaluations: the machine-independent measure of the work done.
    pub rhs_evaluations: usize,
    /// Events handled.
    pub events: usize,
}

impl SolverStats {
    /// Add another segment's statistics.
    pub fn add(&mut self, o: &SolverStats) {
        self.steps += o.steps;
        self.rejected_steps += o.rejected_steps;
        self.rhs_evaluations += o.rhs_evaluations;
        self.events += o.events;
    }
}

/// The solution at one of [`SolverOptions::sample_times`].
#[derive(Clone, Debug)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// State, interpolated within the step.
    pub y: Vec<f64>,
    /// Modes during that step (an event that ends the step at this very time has not yet
    /// reset them: the sample is the state arriving at the event).
    pub modes: Modes,
}

/// Everything a run produced, including a partial run that failed.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// Recorded times \[s\].
    pub times: Vec<f64>,
    /// Recorded states (one vector per time).
    pub states: Vec<Vec<f64>>,
    /// Modes at each recorded time.
    pub modes: Vec<Modes>,
    /// Events, in order.
    pub events: Vec<EventRecord>,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// The error that ended a failed run.
    pub failure: Option<SimError>,
    /// Statistics.
    pub stats: SolverStats,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// The solution at [`SolverOptions::sample_times`] reached before the run ended.
    pub samples: Vec<Sample>,
}

impl RunOutput {
    /// Append a run continued from this one's last state (its first record, that state, is
    /// dropped); the continuation's failure and stop reason become the whole run's.
    pub fn append(&mut self, more: RunOutput) {
        self.times
            .extend_from_slice(more.times.get(1..).unwrap_or_default());
        self.states.extend(more.states.into_iter().skip(1));
        self.modes.extend(more.modes.into_iter().skip(1));
        self.events.extend(more.events);
        self.samples.extend(more.samples);
        self.stats.add(&more.stats);
        self.failure = more.failure;
        self.stop_reason = more.stop_reason;
        self.wall_time += more.wall_time;
    }

    /// The last recorded time and state.
    pub fn last(&self) -> (f64, &[f64]) {
        let n = self.times.len() - 1;
        (self.times[n], &self.states[n])
    }

    /// The records and events from `t0` to `t1` (inclusive; at least one record: the first at
    /// or after `t0`, or the last record for a `t0` past it), with this run's stop reason and
    /// without its failure, statistics, wall time or samples: a cycle, or the last cycles, of a
    /// run, to be reported alone.
    pub fn between(&self, t0: f64, t1: f64) -> RunOutput {
        let last = self.times.len() - 1;
        let i0 = self.times.iter().position(|&t| t >= t0).unwrap_or(last);
        let i1 = self
            .times
            .iter()
            .rposition(|&t| t <= t1)
            .unwrap_or(last)
            .max(i0);
        self.records(i0, i1)
    }

    /// Records `i0` to `i1` (inclusive, `i0 ≤ i1 <` the number of records) and the events
    /// between their times, as [`Self::between`] gives them.
    pub fn records(&self, i0: usize, i1: usize) -> RunOutput {
        let (t0, t1) = (self.times[i0], self.times[i1]);
        RunOutput {
            times: self.times[i0..=i1].to_vec(),
            states: self.states[i0..=i1].to_vec(),
            modes: self.modes[i0..=i1].to_vec(),
            events: self
                .events
                .iter()
                .filter(|e| e.time >= t0 && e.time <= t1)
                .cloned()
                .collect(),
            stop_reason: self.stop_reason.clone(),
            failure: None,
            stats: Default::default(),
            wall_time: 0.0,
            samples: Vec::new(),
        }
    }
}

/// Default absolute tolerances: `rtol` times a scale per state (chamber masses by the chamber's
/// initial mass, energies by that mass times 1 MJ/kg, positions by 1 mm, velocities by 1 m/s).
fn default_atol(net: &Network, y0: &[f64], rtol: f64, accumulators: f64) -> Vec<f64> {
    let l = net.layout();
    let ns = l.species;
    let mut m_tot = 0.0;
    let mut atol = vec![0.0; l.len];
    for &o in &l.chamber {
        let m: f64 = y0[o..o + ns].iter().sum();
        m_tot += m;
        for k in 0..ns {
            atol[o + k] = rtol * m;
        }
        atol[o + ns] = rtol * m * 1e6;
    }
    for &o in &l.body {
        atol[o] = rtol * 1e-3;
        atol[o + 1] = rtol * 1.0;
    }
    let e_scale = m_tot * 1e6;
    for (i, a) in atol.iter_mut().enumerate() {
        if *a == 0.0 {
            // accumulators: mass ones sit at even offsets of flows, but a common energy scale is
            // safe for all (they never feed back into the dynamics).
            let _ = i;
            *a = accumulators * rtol * e_scale.max(1e-12);
        }
    }
    for &o in &l.flow {
        atol[o] = accumulators * rtol * m_tot.max(1e-300);
    }
    for &o in &l.burn {
        atol[o] = rtol * m_tot.max(1e-300);
    }
    atol
}

/// Integrate a finalized network from its initial state.
pub fn run(net: &Network, opts: &SolverOptions) -> Result<RunOutput, SimError> {
    run_from(net, opts, None)
}

/// Integrate a finalized network from `start` (state and modes at `opts.t0`), or from its
/// initial state when `start` is `None`. Used to continue a run in segments.
pub fn run_from(
    net: &Network,
    opts: &SolverOptions,
    start: Option<(Vec<f64>, Modes)>,
) -> Result<RunOutput, SimError> {
    let (mut y0, mut modes0) = match start {
        Some(s) => s,
        None => net.initial_state()?,
    };
    let mut events = net.ignite_due(opts.t0, &mut y0, &mut modes0)?;
    // a charge burned at once at the start (a spark at t0 with no burn duration) can already
    // pull a held body off its stop: its release root starts past zero, where the finder
    // never sees a sign change (as after such a burn during the run, below)
    if !events.is_empty() {
        for s in net.releases_due(opts.t0, &y0, &modes0)? {
            events.push(net.handle_event(s, opts.t0, &mut y0, &mut modes0)?);
        }
    }
    let n = y0.len();
    let atol = match &opts.atol {
        Some(a) => a.clone(),
        None => default_atol(net, &y0, opts.rtol, opts.accumulator_atol_factor),
    };
    let modes = RefCell::new(modes0);
    let rhs_error: RefCell<Option<SimError>> = RefCell::new(None);
    let rhs_count = std::cell::Cell::new(0usize);
    let nroots = net.n_roots().max(1);
    let y_init = y0.clone();
    let start = Instant::now();

    let problem = OdeBuilder::<M>::new()
        .t0(opts.t0)
        .h0(opts.h0)
        .rtol(opts.rtol)
        .atol(atol)
        .rhs(|x: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
            rhs_count.set(rhs_count.get() + 1);
            if let Some(e) = net.rhs(t, x, &modes.borrow(), dy) {
                *rhs_error.borrow_mut() = Some(e);
            }
        })
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y_init),
            n,
        )
        .root(
            |x: &[f64], _p: &[f64], t: f64, g: &mut [f64]| {
                if net.n_roots() == 0 {
                    g[0] = 1.0;
                } else {
                    net.roots(t, x, &modes.borrow(), g);
                }
            },
            nroots,
        )
        .build()
        .map_err(|e| SimError::Solver {
            time: opts.t0,
            message: e.to_string(),
        })?;
    let mut problem = problem;
    let (k_i, k_p) = opts.step_control.gains();
    problem.ode_options.pi_control_integral = k_i;
    problem.ode_options.pi_control_proportional = k_p;
    let mut solver = problem.tsit45().map_err(|e| SimError::Solver {
        time: opts.t0,
        message: e.to_string(),
    })?;
    solver.config_mut().maximum_number_timesteps = opts.max_steps;
    // a burn in progress at the start (a spark at the start time, a restart mid-burn) must not
    // be stepped over by the first steps (`Network::burn_step_limit`)
    if let Some(h_max) = net.burn_step_limit(opts.t0, &modes.borrow()) {
        if solver.state().h > h_max {
            *solver.state_mut().h = h_max;
        }
    }
    solver
        .set_stop_time(opts.t_end)
        .map_err(|e| SimError::Solver {
            time: opts.t0,
            message: e.to_string(),
        })?;

    let mut out = RunOutput {
        times: vec![opts.t0],
        states: vec![y0.clone()],
        modes: vec![modes.borrow().clone()],
        events: Vec::new(),
        stop_reason: StopReason::EndTime,
        failure: None,
        stats: SolverStats::default(),
        wall_time: 0.0,
        samples: Vec::new(),
    };
    // the next sample time to take (those before the start are never reached)
    let mut next_sample = opts.sample_times.partition_point(|&ts| ts < opts.t0);
    out.stats.events = events.len();
    out.events.append(&mut events);
    let mut since_record = 0usize;
    let mut dy = vec![0.0; n];
    // the state the last accepted step started from (see the static-state guard below)
    let mut y_prev = y0.clone();
    let mut t_prev = opts.t0;

    loop {
        // diffsol 0.19 can panic inside its root finder (an `unwrap` on an interpolation
        // outside the current step) in rare event sequences; that must not take the program
        // down with it: the run stops there as a solver failure and keeps what it computed.
        let step = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| solver.step())) {
            Ok(step) => step,
            Err(panic) => {
                let why = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown".into());
                out.failure = Some(SimError::Solver {
                    time: out.times.last().copied().unwrap_or(opts.t0),
                    message: format!("the integrator failed internally ({why})"),
                });
                out.stop_reason = StopReason::Failed;
                break;
            }
        };
        let t_now = solver.state().t;
        match step {
            Err(e) => {
                let detail = rhs_error.borrow_mut().take();
                let limit = matches!(
                    e,
                    diffsol::error::DiffsolError::OdeSolverError(
                        diffsol::error::OdeSolverError::TooManyTimesteps { .. }
                    )
                );
                out.failure = Some(detail.unwrap_or(if limit {
                    SimError::StepLimit {
                        time: t_now,
                        max_steps: opts.max_steps,
                        setting: opts.max_steps_setting.clone(),
                    }
                } else {
                    SimError::Solver {
                        time: t_now,
                        message: e.to_string(),
                    }
                }));
                out.stop_reason = StopReason::Failed;
                break;
            }
            Ok(reason) => {
                out.stats.steps += 1;
                // the samples inside this step, up to its root if it found one, taken from the
                // step's dense output before the solver is moved back to the root
                let step_end = match reason {
                    OdeSolverStopReason::RootFound(t_root, _) => t_root,
                    _ => t_now,
                };
                while let Some(&ts) = opts.sample_times.get(next_sample) {
                    if ts > step_end {
                        break;
                    }
                    let y = if ts <= t_prev {
                        y_prev.clone()
                    } else {
                        match solver.interpolate(ts) {
                            Ok(v) => v.batch_as_slice(0).to_vec(),
                            Err(e) => {
                                out.failure = Some(SimError::Solver {
                                    time: ts,
                                    message: format!("sampling the solution: {e}"),
                                });
                                break;
                            }
                        }
                    };
                    out.samples.push(Sample {
                        t: ts,
                        y,
                        modes: modes.borrow().clone(),
                    });
                    next_sample += 1;
                }
                if out.failure.is_some() {
                    out.stop_reason = StopReason::Failed;
                    break;
                }
                let mut root = None;
                if let OdeSolverStopReason::RootFound(t_root, idx) = reason {
                    if let Err(e) = solver.state_mut_back(t_root) {
                        out.failure = Some(SimError::Solver {
                            time: t_root,
                            message: e.to_string(),
                        });
                        out.stop_reason = StopReason::Failed;
                        break;
                    }
                    root = Some((t_root, idx));
                }
                let t = solver.state().t;
                // (a plain copy of the one batch: `clone_as_vec` goes element by element)
                let mut y = solver.state().y.batch_as_slice(0).to_vec();
                // Static-state guard. A network at rest (nothing moves, nothing flows) has every
                // derivative exactly zero, so two successive error norms are exactly zero, and
                // diffsol's PI controller then computes `0^−k · 0^k = NaN` and halves the step
                // instead of growing it, step after step, until the run stalls where it began.
                // Such a step changes no state at all: grow it by the controller's largest
                // factor instead, as the integral controller does.
                if root.is_none() && y == y_prev {
                    let h_used = t - t_prev;
                    if h_used > 0.0 && solver.state().h < 2.0 * h_used {
                        *solver.state_mut().h = 2.0 * h_used;
                    }
                }
                // Validate the accepted state: the models must be able to evaluate it.
                if let Err(e) = validate(net, t, &y, &modes.borrow()) {
                    out.failure = Some(e);
                    out.stop_reason = StopReason::Failed;
                    break;
                }
                rhs_error.borrow_mut().take();
                let mut stop = None;
                if let Some((t_root, idx)) = root {
                    let rec = {
                        let mut m = modes.borrow_mut();
                        net.handle_event(idx, t_root, &mut y, &mut m)
                    };
                    // whether the event burned a charge at once (a jump of the gas state)
                    let jumped = rec.as_ref().is_ok_and(|r| {
                        r.kind == EventKind::Ignition
                            && net
                                .combustions
                                .iter()
                                .any(|c| c.name == r.element && c.wiebe.duration == 0.0)
                    });
                    match rec {
                        Err(e) => {
                            out.failure = Some(e);
                            out.stop_reason = StopReason::Failed;
                            break;
                        }
                        Ok(rec) => {
                            // An observer's root (a level crossing, a turning point) changes no
                            // state, so the state placed on it can leave its root function at
                            // round-off of the wrong sign and the next step finds the same root
                            // again, 1e-16 s on: the same event is recorded once.
                            let repeat =
                                matches!(rec.kind, EventKind::Crossing | EventKind::TurningPoint)
                                    && out.events.last().is_some_and(|p| {
                                        p.element == rec.element
                                            && p.kind == rec.kind
                                            && (rec.time - p.time).abs() <= 1e-10 * rec.time.abs()
                                    });
                            if rec.kind != EventKind::Ignored && !repeat {
                                for rule in &opts.stop_rules {
                                    if rule.element == rec.element
                                        && (rule.kinds.is_empty() || rule.kinds.contains(&rec.kind))
                                    {
                                        stop = Some(StopReason::Event {
                                            element: rec.element.clone(),
                                            kind: rec.kind,
                                        });
                                    }
                                }
                                out.stats.events += 1;
                                out.events.push(rec);
                            }
                        }
                    }
                    // a held body the event's new state already pulls off its stop is released
                    // now: its root is past zero without a sign change for the finder to see.
                    // Only an instantaneous burn changes the gas state at an event (checking
                    // after every event would evaluate the network there, which moves its
                    // guesses and so the run's last bits)
                    let due = if jumped {
                        net.releases_due(t_root, &y, &modes.borrow())
                    } else {
                        Ok(Vec::new())
                    };
                    match due {
                        Err(e) => {
                            out.failure = Some(e);
                            out.stop_reason = StopReason::Failed;
                            break;
                        }
                        Ok(due) => {
                            for s in due {
                                let rec = {
                                    let mut m = modes.borrow_mut();
                                    net.handle_event(s, t_root, &mut y, &mut m)
                                };
                                match rec {
                                    Ok(rec) => {
                                        out.stats.events += 1;
                                        out.events.push(rec);
                                    }
                                    Err(e) => {
                                        out.failure = Some(e);
                                        out.stop_reason = StopReason::Failed;
                                    }
                                }
                            }
                            if out.failure.is_some() {
                                break;
                            }
                        }
                    }
                    // a burn the event started must not be stepped over (`burn_step_limit`)
                    if let Some(h_max) = net.burn_step_limit(t_root, &modes.borrow()) {
                        if solver.state().h > h_max {
                            *solver.state_mut().h = h_max;
                        }
                    }
                    let ctx = *solver.state().y.context();
                    solver.state_mut().y.copy_from(&V::from_slice(&y, ctx));
                    rhs_count.set(rhs_count.get() + 1);
                    if let Some(e) = net.rhs(t_root, &y, &modes.borrow(), &mut dy) {
                        out.failure = Some(e);
                        out.stop_reason = StopReason::Failed;
                        break;
                    }
                    solver.state_mut().dy.copy_from(&V::from_slice(&dy, ctx));
                }
                // (after any event's reset: the next step starts from this state)
                y_prev.copy_from_slice(&y);
                t_prev = t;
                since_record += 1;
                // an event exactly at the end time (a turning point on a whole period, say)
                // ends the run there: the integrator has nothing left to step
                let at_end = root.is_some_and(|(t_root, _)| {
                    t_root >= opts.t_end - 1e-12 * opts.t_end.abs().max(f64::MIN_POSITIVE)
                });
                let finished =
                    matches!(reason, OdeSolverStopReason::TstopReached) || stop.is_some() || at_end;
                if root.is_some() || finished || since_record >= opts.record_every {
                    since_record = 0;
                    out.times.push(t);
                    out.states.push(y);
                    out.modes.push(modes.borrow().clone());
                }
                if let Some(s) = stop {
                    out.stop_reason = s;
                    break;
                }
                if finished {
                    out.stop_reason = StopReason::EndTime;
                    break;
                }
            }
        }
    }
    out.wall_time = start.elapsed().as_secs_f64();
    out.stats.rejected_steps = solver.get_statistics().number_of_error_test_failures;
    // the integrator's evaluations and the driver's own (one after each root)
    out.stats.rhs_evaluations = rhs_count.get();
    Ok(out)
}

/// Check that a state is finite and has no clearly negative species mass. (Whether the models
/// can evaluate it is known from the integrator's last stage, which is evaluated at this very
/// state: a failure there makes the step rejected, and is reported if it cannot be avoided.)
fn validate(net: &Network, t: f64, y: &[f64], _modes: &Modes) -> Result<(), SimError> {
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        let names = net.state_names();
        return Err(SimError::NonPhysical {
            element: names.get(i).cloned().unwrap_or_default(),
            time: t,
            detail: "the state is not finite".into(),
        });
    }
    let l = net.layout();
    for (i, c) in net.chambers.iter().enumerate() {
        let o = l.chamber[i];
        let m: f64 = y[o..o + l.species].iter().sum();
        if m.is_nan() || m <= 0.0 {
            return Err(SimError::NonPhysical {
                element: format!("chamber \"{}\"", c.name),
                time: t,
                detail: format!("gas mass {m:.4e} kg is not positive"),
            });
        }
        // Round-off and the stiff tail of a burn can leave a species a hair below zero (within
        // the absolute tolerance, ~1e-7 of the chamber mass); the models clip mass fractions at
        // zero, so only a clearly negative mass is an error.
        for k in 0..l.species {
            if y[o + k] < -1e-4 * m {
                return Err(SimError::NonPhysical {
                    element: format!("chamber \"{}\"", c.name),
                    time: t,
                    detail: format!(
                        "mass of {} is negative ({:.3e} kg)",
                        net.species.get(k).name,
                        y[o + k]
                    ),
                });
            }
        }
    }
    Ok(())
}
