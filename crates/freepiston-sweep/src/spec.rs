//! What is varied: `--vary PATH=START..END[:STEPS[:log]]`, checked against the scenario.

use freepiston::evaluate::set_field;
use freepiston::scenario::ScenarioError;
use freepiston::Scenario;
use freepiston_units::{format_si, parse_quantity, Dimension, Quantity};
use serde::{Deserialize, Serialize};

use crate::SweepError;

/// The syntax, for error messages.
pub const VARY_SYNTAX: &str =
    "PATH=START..END:STEPS, e.g. piston.mass=200g..300g:5 (add :log for log spacing; \
     a bare number is SI; with --lhs or in optimize the :STEPS may be left out)";

/// Spacing of grid values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced logarithms (both ends must be positive).
    Log,
}

/// One varied scenario field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// Dotted path of the field (`piston.mass`).
    pub path: String,
    /// First value \[SI\].
    pub start: f64,
    /// Last value \[SI\].
    pub end: f64,
    /// Number of grid values (`None` if not given: allowed for LHS and optimisation).
    pub steps: Option<usize>,
    /// Linear or logarithmic spacing.
    pub spacing: Spacing,
    /// SI unit of the field (`kg`, `Pa`, `m^2`), empty if dimensionless, `None` if unknown.
    pub unit: Option<String>,
    /// Whether the field takes whole numbers (`simulation.shots`).
    pub integer: bool,
}

impl Variable {
    /// The column name in results tables: `piston.mass [kg]`.
    pub fn column(&self) -> String {
        match self.unit.as_deref() {
            Some("") => format!("{} [-]", self.path),
            Some(u) => format!("{} [{u}]", self.path),
            None => format!("{} [SI]", self.path),
        }
    }

    /// The grid values (`steps` of them from `start` to `end`): the first is `start` and the
    /// last `end`, exactly, as written; the others as [`Variable::at`] places them.
    pub fn grid(&self) -> Vec<f64> {
        let n = self.steps.unwrap_or(1).max(1);
        if n == 1 {
            return vec![self.snap(self.start)];
        }
        (0..n).map(|i| self.at(i as f64 / (n - 1) as f64)).collect()
    }

    /// The value at the fraction `u` in [0, 1] of the range (in log space for log spacing).
    /// The ends are the range's own numbers: `exp(ln a + 1 · (ln b − ln a))` is not `b` to
    /// the last bit (`1e-9..1e-3:log` ended at 0.0010000000000000002, which a field allowed
    /// up to 1e-3 refused), nor is `a + 1 · (b − a)` always.
    pub fn at(&self, u: f64) -> f64 {
        let x = if u <= 0.0 {
            self.start
        } else if u >= 1.0 {
            self.end
        } else {
            let x = match self.spacing {
                Spacing::Linear => self.start + u * (self.end - self.start),
                Spacing::Log => (self.start.ln() + u * (self.end.ln() - self.start.ln())).exp(),
            };
            // to 12 significant digits, so that a case runs with the value its table shows in
            // full (0.3, not the 0.30000000000000004 of `start + u (end − start)`; a Latin
            // hypercube's 2884499.1406148183 ran, while results.csv showed 2884499.14061)
            format!("{x:.11e}").parse().unwrap_or(x)
        };
        self.snap(x)
    }

    /// Rounds to a whole number for integer fields; exact ends stay exact.
    fn snap(&self, x: f64) -> f64 {
        if self.integer {
            x.round()
        } else {
            x
        }
    }

    /// The value as it is written into the scenario: an SI number (a bare number is SI).
    pub fn toml_value(&self, x: f64) -> toml::Value {
        if self.integer {
            toml::Value::Integer(x.round() as i64)
        } else {
            toml::Value::Float(x)
        }
    }

    /// A readable value with the field's unit (`250 g`).
    pub fn display(&self, x: f64) -> String {
        match self.unit.as_deref().and_then(dimension_of_unit) {
            Some(d) => format_si(x, d),
            // a plain number to 6 significant digits (0.685714, not 0.6857142857142857)
            None => {
                let r: f64 = format!("{x:.5e}").parse().unwrap_or(x);
                format!("{r}")
            }
        }
    }

    /// The range as written back (`piston.mass=200 g..300 g:5`), for messages and manifests.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "{}={}..{}",
            self.path,
            self.display(self.start),
            self.display(self.end)
        );
        if let Some(n) = self.steps {
            s.push_str(&format!(":{n}"));
        }
        if self.spacing == Spacing::Log {
            s.push_str(":log");
        }
        s
    }
}

/// Whether a plain-number field is dimensionless by its name: the last part of its path is a
/// ratio, coefficient, fraction, efficiency or tolerance, or one of the scenario's named
/// dimensionless fields.
fn dimensionless_by_name(path: &str) -> bool {
    let last = path.rsplit('.').next().unwrap_or(path);
    [
        "_ratio",
        "_coefficient",
        "_fraction",
        "_efficiency",
        "_tolerance",
    ]
    .iter()
    .any(|s| last.ends_with(s))
        || ["restitution", "oil_sealing", "rtol", "gamma"].contains(&last)
}

/// The dimension named by an SI unit string produced by [`Dimension::si_unit`].
fn dimension_of_unit(unit: &str) -> Option<Dimension> {
    if unit.is_empty() {
        return Some(Dimension::DIMENSIONLESS);
    }
    parse_quantity(&format!("1 {unit}"))
        .ok()
        .map(|q| q.dimension)
}

fn unit_of(d: Dimension) -> String {
    if d == Dimension::DIMENSIONLESS {
        String::new()
    } else if d == Dimension::DAMPING {
        // the scenario's unit of a damping coefficient (no field is a mass flow rate, the
        // same dimension, whose SI unit `kg/s` this would otherwise be)
        "N s/m".to_string()
    } else {
        d.si_unit()
    }
}

/// The kinds of quantity a scenario field can be (the scenario's `Dim` markers): probed to
/// find the kind of a field whose base value is a bare number.
const FIELD_DIMENSIONS: [Dimension; 14] = [
    Dimension::LENGTH,
    Dimension::AREA,
    Dimension::VOLUME,
    Dimension::MASS,
    Dimension::TIME,
    Dimension::PRESSURE,
    Dimension::TEMPERATURE,
    Dimension::FORCE,
    Dimension::SPECIFIC_HEAT,
    Dimension::SPECIFIC_ENERGY,
    Dimension::STIFFNESS,
    Dimension::VELOCITY,
    Dimension::FREQUENCY,
    Dimension::DAMPING,
];

/// A range end as written: its quantity and whether it carried a unit.
struct End {
    text: String,
    q: Quantity,
    has_unit: bool,
}

fn split_number(t: &str) -> (&str, &str) {
    // the number is the longest prefix that parses as f64
    let mut best = 0;
    for (i, _) in t.char_indices().chain(std::iter::once((t.len(), ' '))) {
        if t[..i].trim().parse::<f64>().is_ok() {
            best = i;
        }
    }
    (&t[..best], t[best..].trim())
}

fn parse_end(spec: &str, t: &str, which: &str) -> Result<End, SweepError> {
    let t = t.trim();
    if t.is_empty() {
        return Err(SweepError::Vary {
            text: spec.into(),
            reason: format!("the {which} value is missing; expected {VARY_SYNTAX}"),
        });
    }
    let q = parse_quantity(t).map_err(|e| SweepError::Vary {
        text: spec.into(),
        reason: format!("the {which} value: {e}"),
    })?;
    let (_, unit) = split_number(t);
    Ok(End {
        text: t.to_string(),
        q,
        has_unit: !unit.is_empty(),
    })
}

/// Reads `PATH=START..END[:STEPS][:log]`. Units are checked against each other here and
/// against the scenario in [`Base::check`]. A unit written on one end only applies to both
/// (`200..300g`). `steps_required` makes a missing `:STEPS` an error (full grids).
pub fn parse_vary(spec: &str, steps_required: bool) -> Result<Variable, SweepError> {
    let err = |reason: String| SweepError::Vary {
        text: spec.into(),
        reason,
    };
    let (path, rest) = spec
        .split_once('=')
        .ok_or_else(|| err(format!("no `=`; expected {VARY_SYNTAX}")))?;
    let path = path.trim();
    if path.is_empty()
        || path.split('.').any(|p| p.is_empty())
        || !path
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '-')
    {
        return Err(err(format!(
            "`{path}` is not a dotted field path such as piston.mass; expected {VARY_SYNTAX}"
        )));
    }
    // an HCCI `[restart]` table is a state to start from, not a design field
    if path == "restart" || path.starts_with("restart.") {
        return Err(err(format!(
            "`{path}` is part of the [restart] state, which a sweep does not vary: vary the \
             design's fields, and every case starts from that state"
        )));
    }
    let (range, opts) = match rest.split_once(':') {
        Some((r, o)) => (r, Some(o)),
        None => (rest, None),
    };
    let (a, b) = range.split_once("..").ok_or_else(|| {
        err(format!(
            "no `..` between the two ends; expected {VARY_SYNTAX}"
        ))
    })?;
    // `200g...300g` would read as 200 g to .300 g (0.3 g): a typo, not a range
    if a.ends_with('.') || b.starts_with('.') || b.contains("..") {
        return Err(err(format!(
            "the range {range:?} has more than two dots between its ends (or more than one `..`); \
             write exactly `..` between START and END; expected {VARY_SYNTAX}"
        )));
    }
    let (mut start, mut end) = (parse_end(spec, a, "start")?, parse_end(spec, b, "end")?);
    // a unit on one end only applies to both
    if start.has_unit != end.has_unit {
        let (with, without) = if start.has_unit {
            (&start, &mut end)
        } else {
            (&end, &mut start)
        };
        let (_, unit) = split_number(&with.text);
        let text = format!("{} {unit}", without.text);
        without.q = parse_quantity(&text).map_err(|e| err(e.to_string()))?;
        without.text = text;
        without.has_unit = true;
    }
    if start.q.dimension != end.q.dimension {
        return Err(err(format!(
            "the ends have different units ({:?} and {:?})",
            start.text, end.text
        )));
    }
    let mut steps = None;
    let mut spacing = Spacing::Linear;
    if let Some(o) = opts {
        // the spacing once (`:log:log` and `:log:lin` were taken, the last one winning)
        let mut spacing_given: Option<&str> = None;
        for (k, part) in o.split(':').enumerate() {
            let part = part.trim();
            let is_log = part.eq_ignore_ascii_case("log");
            if is_log || part.eq_ignore_ascii_case("lin") || part.eq_ignore_ascii_case("linear") {
                if let Some(first) = spacing_given {
                    return Err(err(format!(
                        "the spacing is given twice ({first:?}, then {part:?}); give `log` or `lin` once, after the number of steps"
                    )));
                }
                spacing_given = Some(part);
                spacing = if is_log {
                    Spacing::Log
                } else {
                    Spacing::Linear
                };
            } else if k == 0 {
                let n: usize = part.parse().map_err(|_| {
                    err(format!(
                        "STEPS {part:?} is not a whole number of at least 1; expected {VARY_SYNTAX}"
                    ))
                })?;
                if n == 0 {
                    return Err(err("STEPS must be at least 1".into()));
                }
                steps = Some(n);
            } else {
                return Err(err(format!(
                    "unknown option {part:?} after the range; allowed: a number of steps, then `log` or `lin`"
                )));
            }
        }
    }
    if steps_required && steps.is_none() {
        return Err(err(format!(
            "give the number of values, e.g. {path}={}..{}:5 (or sample with --lhs N)",
            start.text, end.text
        )));
    }
    if steps == Some(1) && start.q.value != end.q.value {
        return Err(err(
            "one step cannot span two different ends; use START..START:1 or more steps".into(),
        ));
    }
    if let Some(n) = steps.filter(|&n| n > 1) {
        if start.q.value == end.q.value {
            return Err(err(format!(
                "START and END are the same ({}), so the {n} values would be {n} identical cases; \
                 give two different ends, or :1 for the one value",
                start.text
            )));
        }
    }
    if spacing == Spacing::Log && (start.q.value <= 0.0 || end.q.value <= 0.0) {
        return Err(err("log spacing needs both ends greater than zero".into()));
    }
    let unit = start.has_unit.then(|| unit_of(start.q.dimension));
    Ok(Variable {
        path: path.to_string(),
        start: start.q.value,
        end: end.q.value,
        steps,
        spacing,
        unit,
        integer: false,
    })
}

/// The scenario a sweep starts from, and its varied fields checked against it.
#[derive(Clone, Debug)]
pub struct Base {
    /// Where it came from (`preset riofrio-barth`, a file name).
    pub source: String,
    /// The TOML text.
    pub text: String,
}

impl Base {
    /// A base scenario; validates it.
    pub fn new(source: impl Into<String>, text: impl Into<String>) -> Result<Self, SweepError> {
        let b = Base {
            source: source.into(),
            text: text.into(),
        };
        Scenario::from_toml(&b.text).map_err(|e| SweepError::Scenario {
            source_name: b.source.clone(),
            message: e.to_string(),
        })?;
        Ok(b)
    }

    /// A preset as the base.
    pub fn preset(name: &str) -> Result<Self, SweepError> {
        let p = freepiston::scenario::presets::find(name).map_err(|e| SweepError::Scenario {
            source_name: "--preset".into(),
            message: e.to_string(),
        })?;
        Base::new(format!("preset {}", p.name), p.toml)
    }

    /// Every metric key a case of this base with `vars` varied can report: the keys of its
    /// scenario's kind ([`freepiston::evaluate::metric_names`]), without the repeated-shot
    /// run's `run.*` keys for a compressor that fires one shot (`simulation.shots` = 1 in the
    /// base, and not varied above 1): its summary has no `run` section.
    pub fn metric_names(&self, vars: &[Variable]) -> std::collections::BTreeSet<String> {
        let Ok(s) = Scenario::from_toml(&self.text) else {
            return Default::default(); // (the base was validated when it was made)
        };
        let mut names = freepiston::evaluate::metric_names(&s);
        if let Scenario::Fpc(f) = &s {
            let varied = vars
                .iter()
                .filter(|v| v.path == "simulation.shots")
                .map(|v| v.start.max(v.end))
                .fold(0.0, f64::max);
            if f.simulation.shots <= 1 && varied.round() <= 1.0 {
                names.retain(|k| !k.starts_with("run."));
            }
        }
        names
    }

    /// Refuse a metric key (of `--plot`, `--objective`, `--constraint`) that no case of this
    /// sweep reports ([`Base::metric_names`]), with the nearest known key, before anything runs.
    pub fn check_metric(
        &self,
        option: &str,
        key: &str,
        vars: &[Variable],
    ) -> Result<(), SweepError> {
        if Scenario::from_toml(&self.text).is_err() {
            return Ok(()); // (the base was validated when it was made)
        }
        let names = self.metric_names(vars);
        if names.contains(key) {
            return Ok(());
        }
        let hint = freepiston::scenario::nearest(key, names.iter().map(String::as_str))
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        let hint = if key.starts_with("run.") {
            format!("{hint} (the `run.*` metrics sum a run of repeated shots: this one fires one shot; set or vary simulation.shots above 1, with a finite reservoir)")
        } else {
            hint
        };
        Err(SweepError::Options(format!(
            "{option} {key}: unknown metric{hint}; the metrics of this scenario are: {}",
            names.into_iter().collect::<Vec<_>>().join(", ")
        )))
    }

    /// The current value at a dotted path, if any.
    fn current(&self, path: &str) -> Option<toml::Value> {
        let doc: toml::Table = toml::from_str(&self.text).ok()?;
        let mut v: &toml::Value = doc.get(path.split('.').next()?)?;
        for p in path.split('.').skip(1) {
            v = v.as_table()?.get(p)?;
        }
        Some(v.clone())
    }

    /// Checks every variable against the scenario and completes it: the unit (from the range,
    /// else from the field's current value), whether the field is an integer, and that the
    /// scenario accepts the field (an unknown path is refused with the nearest name, a unit of
    /// the wrong kind with the expected one). A value the scenario refuses at only one end (a
    /// range that leaves the allowed one) is not an error here: those cases fail and are
    /// recorded.
    pub fn check(&self, vars: &mut [Variable]) -> Result<(), SweepError> {
        for (k, v) in vars.iter().enumerate() {
            if vars[..k].iter().any(|w| w.path == v.path) {
                return Err(SweepError::Options(format!(
                    "--vary {} is given twice",
                    v.path
                )));
            }
        }
        // a restarted engine starts from its state: the fields that set the documented start
        // would change nothing (`--vary restart.…` itself is refused by `parse_vary`)
        if let Ok(Scenario::Hcci(h)) = Scenario::from_toml(&self.text) {
            if let Some((v, why)) = vars
                .iter()
                .find_map(|v| h.unused_by_restart(&v.path).map(|why| (v, why)))
            {
                return Err(SweepError::UnusedByRestart {
                    path: v.path.clone(),
                    why: why.to_string(),
                });
            }
        }
        for v in vars.iter_mut() {
            let current = self.current(&v.path);
            let current_dim = match &current {
                Some(toml::Value::String(s)) => parse_quantity(s)
                    .ok()
                    .filter(|_| !split_number(s).1.is_empty())
                    .map(|q| q.dimension),
                _ => None,
            };
            if let (Some(cd), Some(u)) = (current_dim, v.unit.as_deref()) {
                let vd = dimension_of_unit(u).unwrap_or(Dimension::DIMENSIONLESS);
                if cd != vd {
                    let what = |d: Dimension| {
                        d.name()
                            .map(|n| format!("{n} (e.g. {:?})", freepiston_units::example_for(d)))
                            .unwrap_or_else(|| format!("in {}", d.si_unit()))
                    };
                    return Err(SweepError::Field {
                        path: v.path.clone(),
                        message: format!(
                            "the range is {}, but the field is {}",
                            what(vd),
                            what(cd)
                        ),
                    });
                }
            }
            if v.unit.is_none() {
                v.unit = current_dim.map(unit_of);
            }
            v.integer = matches!(current, Some(toml::Value::Integer(_)));
            // Probe both ends: refuse if the scenario rejects the field for both of them
            // (unknown field, wrong type or unit), or for either when the field is unknown.
            let probe_with = |v: &Variable, x: f64| -> Result<(), ScenarioError> {
                let text = set_field(&self.text, &v.path, v.toml_value(x))?;
                Scenario::from_toml(&text).map(|_| ())
            };
            let structural = |e: &ScenarioError| {
                matches!(
                    e,
                    ScenarioError::UnknownField { .. } | ScenarioError::Syntax { .. }
                ) || matches!(e, ScenarioError::WrongType { .. })
                    || e.to_string().contains("is a value, not a table")
            };
            let (mut a, mut b) = (probe_with(v, v.start), probe_with(v, v.end));
            let float_refused = |r: &Result<(), ScenarioError>| matches!(r, Err(ScenarioError::WrongType { found, .. }) if found == "floating point");
            if !v.integer && float_refused(&a) && float_refused(&b) {
                // a whole-number field that the base does not set
                v.integer = true;
                (a, b) = (probe_with(v, v.start), probe_with(v, v.end));
            }
            let refuse = match (&a, &b) {
                (Err(e), _) | (_, Err(e)) if structural(e) => Some(e.clone()),
                (Err(e), Err(_)) => Some(e.clone()),
                _ => None,
            };
            // both ends refused as bare SI numbers on a field whose base carries no unit (a
            // keyword such as "matched"): if the range's own unit is what the field refuses,
            // say that, not the bare number's complaint (`1.5kg..4kg` on a length was
            // reported as "1.5 m: must lie in [0, stroke)")
            if let (Some(Err(bare)), None, Some(u)) =
                (refuse.as_ref().map(|_| &a), current_dim, v.unit.as_deref())
            {
                let vd = dimension_of_unit(u).unwrap_or(Dimension::DIMENSIONLESS);
                if vd != Dimension::DIMENSIONLESS && b.is_err() && !structural(bare) {
                    let with_unit = toml::Value::String(format!("{:?} {}", v.start, vd.si_unit()));
                    let probe = set_field(&self.text, &v.path, with_unit)
                        .and_then(|t| Scenario::from_toml(&t).map(|_| ()));
                    if let Err(e) = probe {
                        if e.to_string() != bare.to_string() {
                            let what = vd
                                .name()
                                .map(|n| format!("a {n}"))
                                .unwrap_or_else(|| format!("in {}", vd.si_unit()));
                            return Err(SweepError::Field {
                                path: v.path.clone(),
                                message: format!(
                                    "the range is {what}, but the field does not take it ({e})"
                                ),
                            });
                        }
                    }
                }
            }
            if let Some(e) = refuse {
                let hint = if a.is_err() && b.is_err() && !structural(&e) {
                    " (both ends of the range are refused)"
                } else {
                    ""
                };
                return Err(SweepError::Field {
                    path: v.path.clone(),
                    message: format!("{e}{hint}"),
                });
            }
            // A whole-number field runs the rounded values: an end that is not a whole number
            // would put a case outside the range (`1..4.6:3` ran 5 shots), and more steps than
            // whole numbers in the range would repeat cases.
            if v.integer {
                for (which, x) in [("START", v.start), ("END", v.end)] {
                    if x.fract() != 0.0 {
                        return Err(SweepError::Field {
                            path: v.path.clone(),
                            message: format!(
                                "the field takes whole numbers, but {which} is {x}; give whole-number ends ({}..{})",
                                v.start.round(),
                                v.end.round()
                            ),
                        });
                    }
                }
                if let Some(n) = v.steps {
                    let g = v.grid();
                    if g.windows(2).any(|w| w[0] == w[1]) {
                        return Err(SweepError::Field {
                            path: v.path.clone(),
                            message: format!(
                                "the field takes whole numbers, and {} values from {} to {} would repeat some (rounded: {}); give fewer steps (the range holds {} whole numbers)",
                                n,
                                v.start,
                                v.end,
                                g.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", "),
                                (v.end - v.start).abs() as usize + 1
                            ),
                        });
                    }
                }
            }
            // A range with a unit on a field whose base value carries none (a bare number, a
            // keyword, or a field the base leaves out): the cases are written as bare SI
            // numbers, which the scenario cannot check, so check the unit here. At an end the
            // scenario accepts as a bare number, the same value written with the range's unit
            // must be accepted too; if it is refused, the unit is what is wrong.
            if let (None, Some(u)) = (current_dim, v.unit.as_deref()) {
                let vd = dimension_of_unit(u).unwrap_or(Dimension::DIMENSIONLESS);
                if vd != Dimension::DIMENSIONLESS {
                    for (x, bare) in [(v.start, &a), (v.end, &b)] {
                        if bare.is_err() {
                            continue;
                        }
                        let with_unit = toml::Value::String(format!("{x:?} {}", vd.si_unit()));
                        let probe = set_field(&self.text, &v.path, with_unit)
                            .and_then(|t| Scenario::from_toml(&t).map(|_| ()));
                        if let Err(e) = probe {
                            let what = vd
                                .name()
                                .map(|n| format!("a {n}"))
                                .unwrap_or_else(|| format!("in {}", vd.si_unit()));
                            let field = if matches!(&e, ScenarioError::WrongType { found, .. } if found == "string")
                            {
                                "the field is a plain number without a unit".to_string()
                            } else {
                                format!("the field does not take it ({e})")
                            };
                            return Err(SweepError::Field {
                                path: v.path.clone(),
                                message: format!("the range is {what}, but {field}"),
                            });
                        }
                        break;
                    }
                }
            }
            // The column's unit is the field's, however the range was written: a range
            // without a unit on a field the base gives as a bare number (or leaves out) takes
            // the kind of quantity the field accepts, found by writing an accepted end with
            // each kind's SI unit (`0..5` and `0..5 N*s/m` on `piston.viscous_friction` are
            // both `[N s/m]`).
            if v.unit.is_none() && current_dim.is_none() && !v.integer {
                let accepted = [(v.start, &a), (v.end, &b)]
                    .into_iter()
                    .find(|(_, r)| r.is_ok())
                    .map(|(x, _)| x);
                if let Some(x) = accepted {
                    v.unit = FIELD_DIMENSIONS
                        .iter()
                        .find(|d| {
                            let q = toml::Value::String(format!("{x:?} {}", d.si_unit()));
                            set_field(&self.text, &v.path, q)
                                .and_then(|t| Scenario::from_toml(&t).map(|_| ()))
                                .is_ok()
                        })
                        .map(|&d| unit_of(d));
                }
            }
            if let Some(d) = v.unit.as_deref().and_then(dimension_of_unit) {
                v.unit = Some(unit_of(d));
            }
            // No unit from the range or the base: a plain-number field whose unit the
            // scenario states takes it (`crankcase.reed.density [kg/m^3]`,
            // `combustion.ignition.c2 [K]`, `freepiston::scenario::PLAIN_NUMBER_UNITS`); a
            // whole-number field is a count, `[-]` in the tables, and so is a plain-number
            // field known to be dimensionless by its name (a ratio, a coefficient, a
            // fraction, an efficiency, the restitution, the oil sealing). Other plain-number
            // fields stay `[SI]`: the scenario states no unit for them.
            if v.unit.is_none() {
                v.unit = freepiston::scenario::PLAIN_NUMBER_UNITS
                    .iter()
                    .find(|(p, _)| *p == v.path)
                    .map(|(_, u)| u.to_string());
            }
            if v.unit.is_none() && (v.integer || dimensionless_by_name(&v.path)) {
                v.unit = Some(String::new());
            }
        }
        Ok(())
    }

    /// [`Base::case_text`] for a file a user will read and run again (an optimum): each value
    /// with its unit and every digit where the field takes one (the case's scenario is the
    /// same, and carries no bare number), else the SI number.
    pub fn saved_case_text(
        &self,
        vars: &[Variable],
        values: &[f64],
    ) -> Result<String, ScenarioError> {
        let mut t = self.case_text(vars, values)?;
        for (v, &x) in vars.iter().zip(values) {
            let Some(d) = v.unit.as_deref().and_then(dimension_of_unit) else {
                continue;
            };
            if d == Dimension::DIMENSIONLESS || v.integer {
                continue;
            }
            let with_unit = toml::Value::String(freepiston_units::format_exact(x, d));
            if let Ok(u) = set_field(&t, &v.path, with_unit) {
                if Scenario::from_toml(&u).is_ok() {
                    t = u;
                }
            }
        }
        Ok(t)
    }

    /// The scenario text of one case: the base with each variable set to its value.
    pub fn case_text(&self, vars: &[Variable], values: &[f64]) -> Result<String, ScenarioError> {
        let mut t = self.text.clone();
        for (v, &x) in vars.iter().zip(values) {
            t = set_field(&t, &v.path, v.toml_value(x))?;
        }
        Ok(t)
    }

    /// A stable 64-bit FNV-1a hash of the text, as 16 hex digits (manifests compare it).
    pub fn hash(&self) -> String {
        fnv1a(self.text.as_bytes())
    }
}

/// FNV-1a, 64 bit, as 16 hex digits: stable across Rust versions and platforms.
pub fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_with_units_steps_and_log() {
        let v = parse_vary("piston.mass=200g..300g:5", true).unwrap();
        assert_eq!(v.path, "piston.mass");
        assert!((v.start - 0.2).abs() < 1e-15 && (v.end - 0.3).abs() < 1e-15);
        assert_eq!(v.steps, Some(5));
        assert_eq!(v.unit.as_deref(), Some("kg"));
        assert_eq!(v.column(), "piston.mass [kg]");
        let g = v.grid();
        assert_eq!(g.len(), 5);
        assert!((g[2] - 0.25).abs() < 1e-15);
        // a unit on one end applies to both; log spacing
        let v = parse_vary("combustion.initial_pressure=1..10 MPa:3:log", true).unwrap();
        assert_eq!(v.spacing, Spacing::Log);
        let g = v.grid();
        assert!((g[0] - 1e6).abs() < 1e-6 && (g[1] - 10f64.sqrt() * 1e6).abs() < 1e-3);
        assert!((g[2] - 1e7).abs() < 1e-6);
        // a bare number is SI, unit unknown until checked against the scenario
        let v = parse_vary("piston.restitution=0..1:3", true).unwrap();
        assert_eq!(v.unit, None);
        assert_eq!(v.grid(), vec![0.0, 0.5, 1.0]);
    }

    /// An interior value (a grid's, a Latin hypercube's, an optimiser's) lies on 12 significant
    /// digits, so that the tables, which write it in full, show what the case ran with (a
    /// sample ran with 2884499.1406148183 while results.csv showed 2884499.14061), and a
    /// grid's step reads as typed (0.3, not 0.30000000000000004).
    #[test]
    fn interior_values_are_what_the_tables_show() {
        let v = parse_vary("reservoir.pressure=500kPa..8MPa:4", true).unwrap();
        for u in [0.123_456_789_012_345_6, 0.5, 0.987_654_321, 1.0 / 3.0] {
            let x = v.at(u);
            assert_eq!(format!("{x:.11e}").parse::<f64>().unwrap(), x, "{x}");
        }
        let g = parse_vary("a.x=0.1..0.5:5", true).unwrap().grid();
        assert_eq!(g, [0.1, 0.2, 0.3, 0.4, 0.5]);
    }

    /// The first and last values of a range are START and END to the bit, linear and log:
    /// `1e-9..1e-3:4:log` ended at 0.0010000000000000002 (refused by a field allowed up to
    /// 1e-3); the interior values are spaced as before.
    #[test]
    fn a_range_ends_exactly_at_its_ends() {
        let v = parse_vary("simulation.rtol=1e-9..1e-3:4:log", true).unwrap();
        let g = v.grid();
        assert_eq!(g.len(), 4);
        assert_eq!(g[0].to_bits(), 1e-9_f64.to_bits());
        assert_eq!(g[3].to_bits(), 1e-3_f64.to_bits());
        assert!((g[1] - 1e-7).abs() < 1e-20 && (g[2] - 1e-5).abs() < 1e-18);
        assert_eq!(v.at(0.0), 1e-9);
        assert_eq!(v.at(1.0), 1e-3);
        // every log range of a few decades and steps, and linear ones whose a + (b − a) is not b
        for (a, b) in [
            (1e-9, 1e-3),
            (0.1, 0.7),
            (3e-7, 7.3e-2),
            (0.3, 0.9),
            (1.1, 7.7),
        ] {
            for n in 2..=12 {
                for sp in ["", ":log"] {
                    let v = parse_vary(&format!("a.x={a:e}..{b:e}:{n}{sp}"), true).unwrap();
                    let g = v.grid();
                    assert_eq!((g[0], g[n - 1]), (a, b), "{a}..{b}:{n}{sp}");
                    assert!(g.windows(2).all(|w| w[0] < w[1]), "{g:?}");
                }
            }
        }
        assert_ne!(0.3 + 1.0 * (0.9 - 0.3), 0.9); // (why linear needs it too)
    }

    #[test]
    fn a_restart_state_is_not_varied() {
        let e = parse_vary("restart.state.body.piston.velocity=-6..-4:3", true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("[restart] state") && e.contains("design's fields"),
            "{e}"
        );
    }

    #[test]
    fn bad_syntax_is_explained() {
        let cases = [
            ("piston.mass", "no `=`"),
            ("piston.mass=200g", "no `..`"),
            ("piston.mass=200g..300g", "give the number of values"),
            ("piston.mass=200g..300g:0", "at least 1"),
            ("piston.mass=200g..300g:five", "not a whole number"),
            ("piston.mass=200g..3mm:5", "different units"),
            ("piston.mass=200gg..300g:5", "unknown unit"),
            ("piston.mass=-1g..300g:3:log", "greater than zero"),
            ("piston..mass=1..2:2", "dotted field path"),
            ("piston.mass=200g..300g:5:cubic", "unknown option"),
            // the last spacing used to win
            (
                "piston.mass=200g..300g:5:log:log",
                "the spacing is given twice",
            ),
            (
                "piston.mass=200g..300g:5:log:lin",
                "(\"log\", then \"lin\")",
            ),
            // a third dot used to make the end `.300g` (0.3 g): a silently wrong sweep
            ("piston.mass=200g...300g:3", "more than two dots"),
            ("piston.mass=200g....300g:3", "more than two dots"),
            ("piston.mass=200g.. .3g..400g:3", "more than one `..`"),
            ("piston.mass=..300g:3", "the start value is missing"),
            ("piston.mass=200g..:3", "the end value is missing"),
            // five identical cases
            ("piston.mass=200g..200g:5", "would be 5 identical cases"),
            ("piston.mass=0.2kg..200g:2", "would be 2 identical cases"),
        ];
        for (spec, want) in cases {
            let e = parse_vary(spec, true).unwrap_err().to_string();
            assert!(e.contains(want), "{spec}: {e}");
            assert!(e.starts_with("--vary"), "{e}");
            assert!(e.contains(spec), "{e}");
        }
        let e = parse_vary("piston.mass=200g...300g:3", true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("PATH=START..END:STEPS"), "{e}");
        // the one value of `:1`, and a range over one value without steps (optimize), stay
        assert!(parse_vary("piston.mass=200g..200g:1", true).is_ok());
        assert!(parse_vary("a.x=0...5..1", true).is_err());
        assert!(parse_vary("a.x=.5..1:2", true).is_ok());
        assert!(parse_vary("piston.mass=200g..300g", false).is_ok());
    }

    #[test]
    fn fields_are_checked_against_the_scenario() {
        let base = Base::preset("riofrio-barth").unwrap();
        let mut v = vec![parse_vary("piston.mas=200g..300g:3", true).unwrap()];
        let e = base.check(&mut v).unwrap_err().to_string();
        assert!(e.contains("did you mean `mass`"), "{e}");
        let mut v = vec![parse_vary("piston.mass=200mm..300mm:3", true).unwrap()];
        let e = base.check(&mut v).unwrap_err().to_string();
        assert!(e.contains("length") && e.contains("mass"), "{e}");
        // bare numbers take the unit of the field's current value
        let mut v = vec![parse_vary("piston.mass=0.2..0.3:3", true).unwrap()];
        base.check(&mut v).unwrap();
        assert_eq!(v[0].unit.as_deref(), Some("kg"));
        // an integer field is set as an integer
        let mut v = vec![parse_vary("simulation.max_steps=1000..2000:2", true).unwrap()];
        base.check(&mut v).unwrap();
        let t = base.case_text(&v, &[1500.0]).unwrap();
        assert!(t.contains("max_steps = 1500"), "{t}");
        // ... and, being a count, headed `[-]` in the tables, not `[SI]`
        assert_eq!(v[0].column(), "simulation.max_steps [-]");
        // a whole-number field refuses an end that is not whole (`1..4.6:3` ran 5 shots,
        // beyond the end) and more steps than whole numbers in the range (repeated cases);
        // the experiment's finite reservoir takes repeated shots, and it leaves `shots` unset
        let finite = Base::preset("riofrio-barth-experiment").unwrap();
        for (spec, want) in [
            ("simulation.shots=1..4.6:3", "END is 4.6"),
            ("simulation.shots=1.5..4:3", "START is 1.5"),
            (
                "simulation.shots=1..3:5",
                "would repeat some (rounded: 1, 2, 2, 3, 3)",
            ),
            ("simulation.shots=1..4:6:log", "would repeat"),
        ] {
            let mut v = vec![parse_vary(spec, true).unwrap()];
            let e = finite.check(&mut v).unwrap_err().to_string();
            assert!(
                e.contains(want) && e.contains("whole numbers"),
                "{spec}: {e}"
            );
        }
        let mut v = vec![parse_vary("simulation.shots=1..4:4", true).unwrap()];
        finite.check(&mut v).unwrap();
        assert_eq!(v[0].grid(), vec![1.0, 2.0, 3.0, 4.0]);
        // a plain-number field known by its name to be dimensionless is `[-]` ...
        let mut v = vec![parse_vary("piston.restitution=0..1:3", true).unwrap()];
        base.check(&mut v).unwrap();
        assert_eq!(v[0].column(), "piston.restitution [-]");
        let tian = Base::preset("tian2009").unwrap();
        let mut v = vec![parse_vary("carburettor.equivalence_ratio=0.5..1:3", true).unwrap()];
        tian.check(&mut v).unwrap();
        assert_eq!(v[0].column(), "carburettor.equivalence_ratio [-]");
        // ... one whose unit the scenario states has it (they were `[SI]`) ...
        let tian = Base::preset("tian2009").unwrap();
        for (spec, column, shown) in [
            (
                "crankcase.reed.density=7000..8000:3",
                "crankcase.reed.density [kg/m^3]",
                "7000 kg/m^3",
            ),
            (
                "combustion.ignition.c2=-6000..-3000:3",
                "combustion.ignition.c2 [K]",
                "-6000 K",
            ),
            (
                "cylinder.heat_transfer.a=0.4..0.6:3",
                "cylinder.heat_transfer.a [-]",
                "0.4",
            ),
        ] {
            let mut v = vec![parse_vary(spec, true).unwrap()];
            tian.check(&mut v).unwrap();
            assert_eq!(v[0].column(), column);
            assert_eq!(v[0].display(v[0].start), shown, "{spec}");
        }
        // ... and any other keeps `[SI]`: the scenario states none (C1's unit depends on the
        // exponents)
        let mut v = vec![parse_vary("combustion.ignition.c1=100..300:3", true).unwrap()];
        tian.check(&mut v).unwrap();
        assert_eq!(v[0].column(), "combustion.ignition.c1 [SI]");
        // the column's unit is the field's, however the range is written: a bare range on a
        // field the base gives as a bare number (or leaves out) was `[SI]`, and `N*s/m` `[kg/s]`
        for spec in [
            "piston.viscous_friction=0..5:2",
            "piston.viscous_friction=0..5N*s/m:2",
            "piston.viscous_friction=0..5kg/s:2",
        ] {
            let mut v = vec![parse_vary(spec, true).unwrap()];
            base.check(&mut v).unwrap();
            assert_eq!(v[0].column(), "piston.viscous_friction [N s/m]", "{spec}");
            assert_eq!(dimension_of_unit("N s/m"), Some(Dimension::DAMPING));
        }
        let mut v = vec![parse_vary("piston.initial_position=0.0015..0.004:2", true).unwrap()];
        base.check(&mut v).unwrap(); // (the base's value is the keyword "matched")
        assert_eq!(v[0].column(), "piston.initial_position [m]");
        for spec in ["piston.mass=0.2..0.3:2", "piston.mass=200g..300g:2"] {
            let mut v = vec![parse_vary(spec, true).unwrap()];
            base.check(&mut v).unwrap();
            assert_eq!(v[0].column(), "piston.mass [kg]", "{spec}");
        }
        // a range leaving the allowed one at one end is fine (those cases fail)
        let mut v = vec![parse_vary("piston.mass=-1g..300g:3", true).unwrap()];
        base.check(&mut v).unwrap();
        // ... but not at both ends
        let mut v = vec![parse_vary("piston.mass=-2g..-1g:3", true).unwrap()];
        let e = base.check(&mut v).unwrap_err().to_string();
        assert!(e.contains("both ends"), "{e}");
    }

    /// A one-shot compressor's summary has no `run` section: its `run.*` keys are refused
    /// before anything runs (they used to pass, and fail after every case had run); a sweep
    /// that fires repeated shots, by its base or its varied `simulation.shots`, has them.
    #[test]
    fn run_metrics_only_for_repeated_shots() {
        let one = Base::preset("riofrio-barth").unwrap();
        let mass = vec![parse_vary("piston.mass=200g..300g:2", true).unwrap()];
        let e = one
            .check_metric("--plot", "run.energy_stored", &mass)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--plot run.energy_stored: unknown metric"),
            "{e}"
        );
        assert!(
            e.contains("simulation.shots above 1") && e.contains("eta_sys"),
            "{e}"
        );
        assert!(!e.contains("run.eta_total"), "{e}");
        one.check_metric("--plot", "eta_sys", &mass).unwrap();
        let many = Base::preset("riofrio-barth-experiment-run").unwrap();
        many.check_metric("--objective", "run.eta_total", &mass)
            .unwrap();
        let single = Base::preset("riofrio-barth-experiment").unwrap();
        let mut shots = vec![parse_vary("simulation.shots=1..3:3", true).unwrap()];
        single.check(&mut shots).unwrap();
        single
            .check_metric("--plot", "run.energy_stored", &shots)
            .unwrap();
        assert!(single
            .check_metric("--plot", "run.energy_stored", &mass)
            .is_err());
    }

    #[test]
    fn hash_is_stable() {
        assert_eq!(fnv1a(b""), "cbf29ce484222325");
        assert_eq!(fnv1a(b"a"), "af63dc4c8601ec8c");
    }
}
