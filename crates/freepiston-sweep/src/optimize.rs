//! Optimisation of one summary metric over scenario fields: Nelder–Mead (argmin) over
//! box-scaled variables, with constraints as exact (L1) penalties.
//!
//! Each variable `PATH=LO..HI` is mapped to `u` in [0, 1] (log-scaled for `:log`), so that
//! all directions have the same scale. The simplex starts at the centre of the box, `u = 0.5`,
//! with one vertex a quarter of the box away along each axis. The merit that Nelder–Mead
//! minimises is
//!
//! ```text
//! merit(u) = s f(x(clamp(u))) + F · (1000 Σ (u − clamp(u))²  +  100 Σ_i v_i)
//! ```
//!
//! where `s` is −1 to maximise and +1 to minimise, `F` the magnitude of the objective at the
//! centre of the box (or 1), and `v_i` the relative violation of constraint `i`
//! (`(bound − value)/|bound|` for `KEY>=bound` when it is positive). An L1 penalty is exact:
//! for a large enough weight its minimum is the constrained optimum, on the constraint's
//! boundary when it is active. A case that fails (or lacks the objective or a constraint's
//! metric) gets a merit far above every successful one, growing with the distance from the
//! centre, so the search
//! retreats from it. The search stops when the standard deviation of the merits over the
//! simplex falls below `tolerance · F`, or after `max_evals` distinct simulations
//! (evaluations are cached, so a revisited point costs nothing). The optimum reported is the
//! best *feasible* successful evaluation of the whole history.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;

use crate::cases::Case;
use crate::results::{CaseResult, Status};
use crate::spec::{Spacing, Variable};
use crate::SweepError;

/// Minimise or maximise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// Smallest value.
    Minimize,
    /// Largest value.
    Maximize,
}

/// `>=` or `<=`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Relation {
    /// `KEY >= bound`.
    AtLeast,
    /// `KEY <= bound`.
    AtMost,
}

/// A constraint on a summary metric: `frequency_hz>=280`, `peak_piston_speed<=8 m/s`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    /// The metric key.
    pub key: String,
    /// `>=` or `<=`.
    pub relation: Relation,
    /// The bound \[SI\].
    pub bound: f64,
    /// As written.
    pub text: String,
}

impl Constraint {
    /// Relative violation (0 when satisfied).
    pub fn violation(&self, value: f64) -> f64 {
        let scale = self.bound.abs().max(1e-300);
        let v = match self.relation {
            Relation::AtLeast => (self.bound - value) / scale,
            Relation::AtMost => (value - self.bound) / scale,
        };
        v.max(0.0)
    }
}

/// The metric key of a constraint's text (`peak_piston_speed` of `peak_piston_speed<=8 m/s`),
/// if it has a comparison, so that the key can be checked before its bound's unit.
pub fn constraint_key(text: &str) -> Option<&str> {
    let pos = [">=", "<=", ">", "<"].iter().find_map(|op| text.find(op))?;
    Some(text[..pos].trim()).filter(|k| !k.is_empty())
}

/// Reads `KEY>=VALUE` or `KEY<=VALUE` (`>` and `<` mean the same); the value may carry a unit
/// and is converted to SI, like the metrics.
pub fn parse_constraint(text: &str) -> Result<Constraint, SweepError> {
    let err = |reason: &str| SweepError::Constraint {
        text: text.into(),
        reason: reason.into(),
    };
    let (pos, op, relation) = [
        (">=", Relation::AtLeast),
        ("<=", Relation::AtMost),
        (">", Relation::AtLeast),
        ("<", Relation::AtMost),
    ]
    .iter()
    .find_map(|(op, r)| text.find(op).map(|p| (p, *op, *r)))
    .ok_or_else(|| {
        err("expected KEY>=VALUE or KEY<=VALUE, e.g. 'eta_sys>=0.15' or 'peak_piston_speed<=8 m/s'")
    })?;
    let key = text[..pos].trim();
    let value = text[pos + op.len()..].trim();
    if key.is_empty() {
        return Err(err("the metric key before the comparison is missing"));
    }
    Ok(Constraint {
        key: key.to_string(),
        relation,
        bound: bound_in_si(text, key, value)?,
        text: text.to_string(),
    })
}

/// The unit written after the number of `value` (`"kg"` in `"8 kg"`, `""` in `"8"`): what
/// follows the longest prefix that reads as a number.
fn unit_text(value: &str) -> &str {
    let v = value.trim();
    let cut = v
        .char_indices()
        .map(|(i, c)| i + c.len_utf8())
        .rfind(|&i| v[..i].parse::<f64>().is_ok())
        .unwrap_or(0);
    v[cut..].trim()
}

/// `name` with its indefinite article (`a mass`, `an energy`).
fn a_or_an(name: &str) -> String {
    let vowel = name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {name}", if vowel { "an" } else { "a" })
}

/// The bound `value` of constraint `text` on metric `key`, in SI. A plain number is taken
/// as SI in the metric's unit; a unit must have the dimension of the metric (from its name,
/// [`crate::plot::metric_unit`]), and is refused for a metric whose unit is not known.
fn bound_in_si(text: &str, key: &str, value: &str) -> Result<f64, SweepError> {
    use freepiston_units::{example_for, parse_quantity, Dimension, UnitError};
    let unit = unit_text(value);
    let expected = crate::plot::metric_unit(key);
    let needs = match expected {
        Some(Dimension::DIMENSIONLESS) => {
            "is dimensionless: give the bound as a plain number (e.g. \"0.15\") or in % \
             (e.g. \"15 %\")"
                .to_string()
        }
        Some(d) => {
            let kind = d.name().map_or_else(|| format!("in {d}"), a_or_an);
            let example = match example_for(d) {
                "" => String::new(),
                e => format!(", e.g. \"{e}\""),
            };
            format!("is {kind}: give the bound in {d}{example}, or as a plain number in {d}")
        }
        None => "has no known unit: give the bound as a plain number in SI units".to_string(),
    };
    let unit_error = |given: String| SweepError::ConstraintUnit {
        text: text.into(),
        key: key.into(),
        unit: unit.into(),
        given,
        expected: needs.clone(),
    };
    let q = match parse_quantity(value) {
        Ok(q) => q,
        Err(UnitError::UnknownUnit { suggestion, .. }) => {
            let hint = suggestion
                .map(|s| format!(" (did you mean {s}?)"))
                .unwrap_or_default();
            return Err(unit_error(format!("is not a unit freepiston knows{hint}")));
        }
        Err(e) => {
            return Err(SweepError::Constraint {
                text: text.into(),
                reason: format!("the bound: {e}"),
            })
        }
    };
    if unit.is_empty() {
        // an efficiency is a fraction: a bare 15 is 1500 %, which no design reaches, and the
        // whole search would run before saying that nothing satisfies it
        let efficiency = key
            .split('.')
            .any(|part| part.starts_with("eta") || part.contains("efficiency"));
        if efficiency && q.value.abs() > 1.0 {
            return Err(SweepError::Constraint {
                text: text.into(),
                reason: format!(
                    "`{key}` is an efficiency, a fraction: the bare bound {v} is {p} %; write '{v} %' or {f}",
                    v = q.value,
                    p = q.value * 100.0,
                    f = q.value / 100.0
                ),
            });
        }
        return Ok(q.value);
    }
    match expected {
        Some(d) if d == q.dimension => Ok(q.value),
        _ => {
            let found = q.dimension;
            let given = match found.name() {
                Some("dimensionless") => "is dimensionless".to_string(),
                Some(n) => format!("is {} ({found})", a_or_an(n)),
                None => format!("has unit {found}"),
            };
            Err(unit_error(given))
        }
    }
}

/// Settings of [`optimize`].
#[derive(Clone, Debug)]
pub struct Settings {
    /// Most simulations (distinct points) to run.
    pub max_evals: usize,
    /// Stop when the standard deviation of the merits over the simplex is below this times
    /// the objective's magnitude.
    pub tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_evals: 200,
            tolerance: 1e-7,
        }
    }
}

/// One evaluation of the history.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    /// Evaluation number, from 0.
    pub eval: usize,
    /// The case run (inputs, status, error, metrics).
    pub result: CaseResult,
    /// The objective's value, if the case has it.
    pub objective: Option<f64>,
    /// Sum of the relative constraint violations; `None` when a constraint's metric is
    /// unknown (the case failed, or did not measure it), so that the sum cannot be formed.
    pub violation: Option<f64>,
    /// Successful, has the objective and satisfies every constraint.
    pub feasible: bool,
    /// The merit Nelder–Mead saw (without the box penalty).
    pub merit: f64,
}

/// What [`optimize`] found.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Every evaluation, in order.
    pub history: Vec<Trial>,
    /// Index into `history` of the best feasible evaluation.
    pub best: Option<usize>,
    /// Why the search stopped.
    pub stop: String,
}

impl Report {
    /// The best feasible evaluation.
    pub fn optimum(&self) -> Option<&Trial> {
        self.best.map(|i| &self.history[i])
    }

    /// Why no evaluation is feasible (when [`Report::optimum`] is `None`), from the history:
    /// every evaluation failed (with the first failure's reason), none that ran measured the
    /// objective `objective`, or none of those that did satisfied the constraints. `None`
    /// when there is an optimum.
    pub fn no_optimum(&self, objective: &str) -> Option<NoOptimum> {
        if self.best.is_some() {
            return None;
        }
        let failed = self
            .history
            .iter()
            .filter(|t| t.result.status != Status::Ok)
            .count();
        let first_failure = || {
            self.history
                .iter()
                .find(|t| t.result.status != Status::Ok)
                .map(|t| {
                    (
                        t.eval,
                        t.result
                            .error
                            .clone()
                            .unwrap_or_else(|| "no reason recorded".into()),
                    )
                })
        };
        Some(if self.history.is_empty() {
            NoOptimum::NoEvaluation
        } else if failed == self.history.len() {
            let (eval, reason) = first_failure().unwrap_or_default();
            NoOptimum::AllFailed { eval, reason }
        } else if self
            .history
            .iter()
            .all(|t| t.result.status != Status::Ok || t.objective.is_none())
        {
            NoOptimum::Unmeasured {
                objective: objective.to_string(),
                ran: self.history.len() - failed,
                failed,
            }
        } else {
            NoOptimum::Infeasible { failed }
        })
    }
}

/// Why an optimisation found no optimum ([`Report::no_optimum`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NoOptimum {
    /// Nothing was evaluated.
    #[error("no design was evaluated")]
    NoEvaluation,
    /// Every evaluation failed.
    #[error("every evaluation failed; the first (eval {eval}): {reason}")]
    AllFailed {
        /// The first failed evaluation's number (from 0).
        eval: usize,
        /// Why it failed.
        reason: String,
    },
    /// No evaluation that ran has a value for the objective.
    #[error("no evaluation that ran measured the objective `{objective}` ({ran} ran without a value for it{})", if *failed > 0 { format!(", {failed} failed") } else { String::new() })]
    Unmeasured {
        /// The objective's metric key.
        objective: String,
        /// Evaluations that ran.
        ran: usize,
        /// Evaluations that failed.
        failed: usize,
    },
    /// Designs ran and measured the objective, but none satisfied every constraint.
    #[error("no evaluated design satisfies the constraints{}", if *failed > 0 { format!(" ({failed} evaluations failed)") } else { String::new() })]
    Infeasible {
        /// Evaluations that failed.
        failed: usize,
    },
}

fn to_unit(v: &Variable, x: f64) -> f64 {
    match v.spacing {
        Spacing::Linear => (x - v.start) / (v.end - v.start),
        Spacing::Log => (x.ln() - v.start.ln()) / (v.end.ln() - v.start.ln()),
    }
}

struct Search<'a, F> {
    vars: &'a [Variable],
    sense: Sense,
    objective: &'a str,
    constraints: &'a [Constraint],
    max_evals: usize,
    eval: RefCell<F>,
    cache: RefCell<HashMap<Vec<u64>, usize>>,
    history: RefCell<Vec<Trial>>,
    scale: RefCell<Option<f64>>,
    budget_spent: RefCell<bool>,
    input_error: RefCell<Option<SweepError>>,
}

const FAILED_MERIT: f64 = 1e6;
const BOX_WEIGHT: f64 = 1e3;
const CONSTRAINT_WEIGHT: f64 = 100.0;

impl<F: FnMut(&Case) -> CaseResult> Search<'_, F> {
    /// The trial at `u` (clamped to the box): from the cache, or run now.
    fn trial(&self, clamped: &[f64]) -> Result<usize, Error> {
        let x: Vec<f64> = self
            .vars
            .iter()
            .zip(clamped)
            .map(|(v, &u)| v.at(u))
            .collect();
        let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        if let Some(&i) = self.cache.borrow().get(&key) {
            return Ok(i);
        }
        if self.history.borrow().len() >= self.max_evals {
            *self.budget_spent.borrow_mut() = true;
            return Err(Error::msg("evaluation budget spent"));
        }
        let eval = self.history.borrow().len();
        let result = (self.eval.borrow_mut())(&Case {
            index: eval,
            values: x,
        });
        self.record(eval, result, clamped);
        self.cache.borrow_mut().insert(key, eval);
        Ok(eval)
    }

    fn merit(&self, u: &[f64]) -> Result<f64, Error> {
        let clamped: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        let box_pen: f64 = u.iter().zip(&clamped).map(|(a, b)| (a - b).powi(2)).sum();
        let i = self.trial(&clamped)?;
        let m = self.history.borrow()[i].merit;
        Ok(m + self.scale() * BOX_WEIGHT * box_pen)
    }

    fn scale(&self) -> f64 {
        self.scale.borrow().unwrap_or(1.0)
    }

    fn sign(&self) -> f64 {
        match self.sense {
            Sense::Minimize => 1.0,
            Sense::Maximize => -1.0,
        }
    }

    /// The merit of a trial with the current scale.
    fn merit_of(&self, t: &Trial, u: &[f64]) -> f64 {
        let scale = self.scale();
        match (t.objective, t.violation) {
            (Some(f), Some(v)) if t.result.status == Status::Ok => {
                self.sign() * f + scale * CONSTRAINT_WEIGHT * v
            }
            _ => {
                let dist: f64 = u.iter().map(|x| (x - 0.5).powi(2)).sum::<f64>().sqrt();
                scale * FAILED_MERIT * (1.0 + dist)
            }
        }
    }

    fn record(&self, eval: usize, result: CaseResult, u: &[f64]) {
        let ok = result.status == Status::Ok;
        if ok && self.input_error.borrow().is_none() {
            let missing = std::iter::once(self.objective)
                .chain(self.constraints.iter().map(|c| c.key.as_str()))
                .find(|k| !result.knows(k));
            if let Some(k) = missing {
                let keys: Vec<&str> = result.metrics.keys().map(String::as_str).collect();
                let hint = freepiston::scenario::nearest(k, keys.iter().copied())
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                *self.input_error.borrow_mut() = Some(SweepError::Options(format!(
                    "unknown metric `{k}`{hint}; the summary metrics are: {}",
                    keys.join(", ")
                )));
            }
        }
        let objective = result.metric(self.objective);
        // a constraint whose metric is unknown can be neither met nor measured against: the
        // trial is then treated like a failed one (its merit is the failed one's)
        let violation: Option<f64> = self
            .constraints
            .iter()
            .map(|c| result.metric(&c.key).map(|v| c.violation(v)))
            .sum::<Option<f64>>()
            .map(|v| v + 0.0); // an empty sum is -0.0
        let mut t = Trial {
            eval,
            objective,
            violation,
            feasible: ok && objective.is_some() && violation == Some(0.0),
            merit: 0.0,
            result,
        };
        t.merit = self.merit_of(&t, u);
        self.history.borrow_mut().push(t);
    }

    /// Fixes the scale from the trials so far (the initial simplex): the largest objective
    /// magnitude, or the spread, or 1; and recomputes their merits.
    fn set_scale(&self, units: &[Vec<f64>]) {
        let f: Vec<f64> = self
            .history
            .borrow()
            .iter()
            .filter(|t| t.result.status == Status::Ok)
            .filter_map(|t| t.objective)
            .collect();
        let mag = f.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let scale = if mag > 0.0 && mag.is_finite() {
            mag
        } else {
            1.0
        };
        *self.scale.borrow_mut() = Some(scale);
        let mut h = self.history.borrow_mut();
        for (t, u) in h.iter_mut().zip(units) {
            t.merit = self.merit_of(t, u);
        }
    }
}

struct Problem<'s, 'a, F>(&'s Search<'a, F>);

impl<F: FnMut(&Case) -> CaseResult> CostFunction for Problem<'_, '_, F> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        self.0.merit(u)
    }
}

/// The checks [`optimize`] makes before its first evaluation: at least one variable, each
/// range `LO < HI`, enough evaluations for the simplex, a tolerance of zero or more. A caller
/// can make them first, to refuse a problem before announcing it.
pub fn check_problem(vars: &[Variable], settings: &Settings) -> Result<(), SweepError> {
    let n = vars.len();
    if n == 0 {
        return Err(SweepError::Options(
            "nothing to optimise over: give at least one --vary PATH=LO..HI".into(),
        ));
    }
    for v in vars {
        if v.start >= v.end || !v.start.is_finite() || !v.end.is_finite() {
            return Err(SweepError::Vary {
                text: v.describe(),
                reason: "an optimisation range needs LO < HI".into(),
            });
        }
    }
    if settings.max_evals < n + 2 {
        return Err(SweepError::Options(format!(
            "--max-evals = {}: must be {} or more (Nelder–Mead over {n} variable(s) needs a simplex of {} points plus one step)",
            settings.max_evals,
            n + 2,
            n + 1
        )));
    }
    if settings.tolerance.is_nan() || settings.tolerance < 0.0 {
        return Err(SweepError::Options(format!(
            "--tolerance {}: must be zero or greater",
            settings.tolerance
        )));
    }
    Ok(())
}

/// Optimises `objective` over the box given by `vars` (`start..end` of each; `:log` scales
/// it logarithmically), subject to `constraints`. `eval` runs one case (for a scenario:
/// [`crate::run_case`]); `on_trial` sees every evaluation as it is recorded (for progress).
pub fn optimize<F>(
    vars: &[Variable],
    objective: &str,
    sense: Sense,
    constraints: &[Constraint],
    settings: &Settings,
    eval: F,
) -> Result<Report, SweepError>
where
    F: FnMut(&Case) -> CaseResult,
{
    check_problem(vars, settings)?;
    let n = vars.len();
    let search = Search {
        vars,
        sense,
        objective,
        constraints,
        max_evals: settings.max_evals,
        eval: RefCell::new(eval),
        cache: RefCell::new(HashMap::new()),
        history: RefCell::new(Vec::new()),
        scale: RefCell::new(None),
        budget_spent: RefCell::new(false),
        input_error: RefCell::new(None),
    };
    // The initial simplex first: its objectives set the scale of the merit and tolerance.
    let centre = vec![0.5; n];
    let mut simplex = vec![centre.clone()];
    for i in 0..n {
        let mut p = centre.clone();
        p[i] += 0.25;
        simplex.push(p);
    }
    for u in &simplex {
        search
            .trial(u)
            .map_err(|e| SweepError::Options(e.to_string()))?;
        if let Some(e) = search.input_error.borrow_mut().take() {
            return Err(e);
        }
    }
    search.set_scale(&simplex);
    let scale = search.scale();
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(settings.tolerance * scale)
        .map_err(|e| SweepError::Options(e.to_string()))?;
    let run = Executor::new(Problem(&search), solver)
        .configure(|s| s.max_iters(settings.max_evals as u64))
        .run();
    if let Some(e) = search.input_error.borrow_mut().take() {
        return Err(e);
    }
    let stop = match run {
        Ok(r) => format!("{}", r.state().termination_status),
        Err(_) if *search.budget_spent.borrow() => {
            format!(
                "the evaluation budget (--max-evals {}) is spent",
                settings.max_evals
            )
        }
        Err(e) => format!("the optimiser stopped: {e}"),
    };
    let history = search.history.into_inner();
    let s = if sense == Sense::Maximize { -1.0 } else { 1.0 };
    let best = history
        .iter()
        .enumerate()
        .filter(|(_, t)| t.feasible)
        .min_by(|a, b| {
            let fa = s * a.1.objective.unwrap_or(f64::NAN);
            let fb = s * b.1.objective.unwrap_or(f64::NAN);
            fa.total_cmp(&fb)
        })
        .map(|(i, _)| i);
    Ok(Report {
        history,
        best,
        stop,
    })
}

/// The position of `x` in the box of `v` (0 at `start`, 1 at `end`).
pub fn unit_position(v: &Variable, x: f64) -> f64 {
    to_unit(v, x)
}

/// Metric values of a trial for the history table, by key.
pub fn trial_metrics(t: &Trial) -> &BTreeMap<String, f64> {
    &t.result.metrics
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::parse_vary;

    fn smooth(f: impl Fn(&[f64]) -> f64) -> impl FnMut(&Case) -> CaseResult {
        move |c: &Case| CaseResult {
            case: c.index,
            inputs: c.values.clone(),
            status: Status::Ok,
            error: None,
            metrics: [
                ("f".to_string(), f(&c.values)),
                ("sum".to_string(), c.values.iter().sum()),
            ]
            .into(),
            unmeasured: Default::default(),
        }
    }

    /// Without an optimum the report says why: every evaluation failed (the first failure's
    /// reason), none that ran measured the objective, or, with constraints, none satisfied
    /// them; with an optimum there is nothing to explain.
    #[test]
    fn no_optimum_says_what_went_wrong() {
        let vars = vec![parse_vary("a.x=0..1", false).unwrap()];
        let settings = Settings {
            max_evals: 6,
            tolerance: 0.0,
        };
        let mut f = smooth(|v| v[0]);
        let run = |constraints: &[Constraint], edit: &dyn Fn(&mut CaseResult)| {
            let mut f = smooth(|v| v[0]);
            optimize(
                &vars,
                "f",
                Sense::Maximize,
                constraints,
                &settings,
                |c: &Case| {
                    let mut r = f(c);
                    edit(&mut r);
                    r
                },
            )
            .unwrap()
        };
        let failed = run(&[], &|r| {
            r.status = Status::Failed;
            r.error = Some(format!("case {} broke", r.case));
            r.metrics.clear();
        });
        assert_eq!(
            failed.no_optimum("f").map(|w| w.to_string()).as_deref(),
            Some("every evaluation failed; the first (eval 0): case 0 broke")
        );
        let blind = run(&[], &|r| {
            r.metrics.remove("f");
            r.unmeasured.insert("f".into());
        });
        assert_eq!(
            blind.no_optimum("f"),
            Some(NoOptimum::Unmeasured {
                objective: "f".into(),
                ran: blind.history.len(),
                failed: 0
            })
        );
        let infeasible = run(&[parse_constraint("sum>=5").unwrap()], &|_| {});
        assert_eq!(
            infeasible.no_optimum("f").map(|w| w.to_string()).as_deref(),
            Some("no evaluated design satisfies the constraints")
        );
        let found = optimize(&vars, "f", Sense::Maximize, &[], &settings, &mut f).unwrap();
        assert!(found.optimum().is_some() && found.no_optimum("f").is_none());
    }

    #[test]
    fn finds_the_maximum_of_a_smooth_function() {
        let vars = vec![
            parse_vary("a.x=-1..1", false).unwrap(),
            parse_vary("a.y=-2..2", false).unwrap(),
        ];
        let f = |v: &[f64]| 5.0 - (v[0] - 0.3).powi(2) - 2.0 * (v[1] + 1.0).powi(2);
        let r = optimize(
            &vars,
            "f",
            Sense::Maximize,
            &[],
            &Settings::default(),
            smooth(f),
        )
        .unwrap();
        let best = r.optimum().unwrap();
        let x = &best.result.inputs;
        assert!(
            (x[0] - 0.3).abs() < 1e-3 && (x[1] + 1.0).abs() < 1e-3,
            "{x:?}"
        );
        assert!((best.objective.unwrap() - 5.0).abs() < 1e-6);
        assert!(r.history.len() < 200, "{} evaluations", r.history.len());
    }

    #[test]
    fn rosenbrock_in_a_log_box_and_an_active_constraint() {
        // Rosenbrock's valley, minimum at (1, 1), with x on a log scale
        let vars = vec![
            parse_vary("a.x=0.1..3:log", false).unwrap(),
            parse_vary("a.y=-1..3", false).unwrap(),
        ];
        let rosen = |v: &[f64]| (1.0 - v[0]).powi(2) + 100.0 * (v[1] - v[0] * v[0]).powi(2);
        let settings = Settings {
            max_evals: 600,
            tolerance: 1e-12,
        };
        let r = optimize(&vars, "f", Sense::Minimize, &[], &settings, smooth(rosen)).unwrap();
        let x = &r.optimum().unwrap().result.inputs;
        assert!(
            (x[0] - 1.0).abs() < 1e-2 && (x[1] - 1.0).abs() < 2e-2,
            "{x:?}"
        );
        // minimise x² + y² subject to x + y >= 1: the optimum is (0.5, 0.5) on the boundary
        let vars = vec![
            parse_vary("a.x=-2..2", false).unwrap(),
            parse_vary("a.y=-2..2", false).unwrap(),
        ];
        let c = parse_constraint("sum>=1").unwrap();
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &[c],
            &settings,
            smooth(|v| v[0] * v[0] + v[1] * v[1]),
        )
        .unwrap();
        let best = r.optimum().unwrap();
        assert!(best.feasible && best.result.metrics["sum"] >= 1.0);
        let x = &best.result.inputs;
        assert!(
            (x[0] - 0.5).abs() < 1e-2 && (x[1] - 0.5).abs() < 1e-2,
            "{x:?}"
        );
    }

    #[test]
    fn budget_failures_and_unknown_keys() {
        let vars = vec![parse_vary("a.x=0..1", false).unwrap()];
        let settings = Settings {
            max_evals: 5,
            tolerance: 0.0,
        };
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &[],
            &settings,
            smooth(|v| (v[0] - 0.2).powi(2)),
        )
        .unwrap();
        assert_eq!(r.history.len(), 5);
        assert!(r.stop.contains("budget"), "{}", r.stop);
        // a case that fails is avoided, not fatal
        let mut f = smooth(|v| -v[0]);
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &[],
            &Settings::default(),
            |c: &Case| {
                let mut r = f(c);
                if c.values[0] > 0.8 {
                    r.status = Status::Failed;
                    r.error = Some("too far".into());
                }
                r
            },
        )
        .unwrap();
        let x = r.optimum().unwrap().result.inputs[0];
        assert!(x > 0.75 && x <= 0.8, "{x}");
        let e = optimize(
            &vars,
            "g",
            Sense::Minimize,
            &[],
            &settings,
            smooth(|v| v[0]),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("unknown metric `g`") && e.contains("f, sum"),
            "{e}"
        );
        assert!(optimize(
            &vars,
            "f",
            Sense::Minimize,
            &[],
            &Settings {
                max_evals: 2,
                tolerance: 0.0
            },
            smooth(|v| v[0])
        )
        .is_err());
    }

    /// A run that gives no value for the objective (an engine that stops before its second
    /// TDC has no frequency) is a point to avoid, like a failed one, not a misspelt metric.
    #[test]
    fn an_unmeasured_objective_is_avoided_not_refused() {
        let vars = vec![parse_vary("a.x=0..1", false).unwrap()];
        let mut f = smooth(|v| -v[0]);
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &[],
            &Settings::default(),
            |c: &Case| {
                let mut r = f(c);
                if c.values[0] > 0.8 {
                    r.metrics.remove("f");
                    r.unmeasured.insert("f".into());
                }
                r
            },
        )
        .expect("an unmeasured objective is not an unknown metric");
        let best = r.optimum().unwrap();
        assert!(best.feasible, "{best:?}");
        let x = best.result.inputs[0];
        assert!(x > 0.75 && x <= 0.8, "{x}");
        assert!(r
            .history
            .iter()
            .filter(|t| t.result.inputs[0] > 0.8)
            .all(|t| !t.feasible && t.objective.is_none()));
    }

    /// A failed case has no constraint values, so no violation: it is `None`, not a number
    /// made of a penalty per constraint (the history's CSV leaves the cell empty).
    #[test]
    fn a_failed_case_has_no_violation() {
        let vars = vec![parse_vary("a.x=0..1", false).unwrap()];
        let mut f = smooth(|v| -v[0]);
        let constraints = [
            parse_constraint("sum<=0.9").unwrap(),
            parse_constraint("f<=0").unwrap(),
        ];
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &constraints,
            &Settings::default(),
            |c: &Case| {
                let mut r = f(c);
                if c.values[0] > 0.8 {
                    r.status = Status::Failed;
                    r.error = Some("too far".into());
                    r.metrics.clear();
                }
                r
            },
        )
        .unwrap();
        let failed: Vec<&Trial> = r
            .history
            .iter()
            .filter(|t| t.result.status == Status::Failed)
            .collect();
        assert!(!failed.is_empty());
        assert!(failed.iter().all(|t| t.violation.is_none() && !t.feasible));
        // a run that succeeds but does not measure a constraint's metric is treated the same
        let mut f = smooth(|v| -v[0]);
        let r = optimize(
            &vars,
            "f",
            Sense::Minimize,
            &constraints,
            &Settings::default(),
            |c: &Case| {
                let mut r = f(c);
                if c.values[0] > 0.8 {
                    r.metrics.remove("sum");
                    r.unmeasured.insert("sum".into());
                }
                r
            },
        )
        .unwrap();
        let blind: Vec<&Trial> = r
            .history
            .iter()
            .filter(|t| t.result.inputs[0] > 0.8)
            .collect();
        assert!(!blind.is_empty());
        assert!(blind
            .iter()
            .all(|t| t.result.status == Status::Ok && t.violation.is_none() && !t.feasible));
        let worst_ok = r
            .history
            .iter()
            .filter(|t| t.violation.is_some())
            .map(|t| t.merit)
            .fold(f64::MIN, f64::max);
        assert!(
            blind.iter().all(|t| t.merit > worst_ok),
            "merits of the blind cases"
        );
        // a successful case inside both constraints has a violation of exactly zero
        let best = r.optimum().unwrap();
        assert_eq!(best.violation, Some(0.0), "{best:?}");
        let x = best.result.inputs[0];
        assert!(x > 0.75 && x <= 0.8, "{x}");
    }

    #[test]
    fn constraints_parse_with_units() {
        let c = parse_constraint("peak_piston_speed <= 8 m/s").unwrap();
        assert_eq!(
            (c.key.as_str(), c.relation, c.bound),
            ("peak_piston_speed", Relation::AtMost, 8.0)
        );
        let c = parse_constraint("frequency_hz>=280").unwrap();
        assert_eq!(c.relation, Relation::AtLeast);
        assert!((c.violation(252.0) - 0.1).abs() < 1e-12 && c.violation(300.0) == 0.0);
        let c = parse_constraint("eta_sys>15 %").unwrap();
        assert!((c.bound - 0.15).abs() < 1e-15);
        for bad in ["eta_sys", ">=3", "eta_sys>=fast"] {
            assert!(parse_constraint(bad).is_err(), "{bad}");
        }
    }
}
