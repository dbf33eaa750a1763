//! Run any scenario and get its results as a flat map of named numbers — the interface that
//! sweeps and optimisers use, whatever the machine kind.

use std::collections::{BTreeMap, BTreeSet};

use crate::scenario::{Scenario, ScenarioError};

/// The flat result of one run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// Every numeric summary metric, by its `summary.json` key (nested keys joined by `.`,
    /// e.g. `energy_audit.residual`). Booleans are 0/1.
    pub metrics: BTreeMap<String, f64>,
    /// The summary's keys that this run gives no value for (`null` in `summary.json`): a
    /// metric no cycle measured (a run that stalls in its first cycle has no frequency), or an
    /// event that did not happen (`first_misfire`). They are known metric names, so an
    /// optimiser can tell them from a misspelt key.
    pub unmeasured: BTreeSet<String>,
    /// Why the run failed, if it did (metrics then hold what was computed).
    pub failure: Option<String>,
}

/// Call `f` with every leaf of a JSON value that is not an object, by its key (nested keys
/// joined by `.`, as in [`Evaluation::metrics`]).
pub fn for_each_leaf(
    prefix: &str,
    v: &serde_json::Value,
    f: &mut dyn FnMut(&str, &serde_json::Value),
) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                for_each_leaf(&key, v, f);
            }
        }
        leaf => f(prefix, leaf),
    }
}

fn flatten(
    prefix: &str,
    v: &serde_json::Value,
    out: &mut BTreeMap<String, f64>,
    unmeasured: &mut BTreeSet<String>,
) {
    for_each_leaf(prefix, v, &mut |key, leaf| match leaf {
        serde_json::Value::Null => {
            unmeasured.insert(key.to_string());
        }
        serde_json::Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.insert(key.to_string(), x);
            }
        }
        serde_json::Value::Bool(b) => {
            out.insert(key.to_string(), if *b { 1.0 } else { 0.0 });
        }
        _ => {}
    });
}

/// Every metric key a run of this scenario's kind reports, measured or not (the keys of
/// [`Evaluation::metrics`] and [`Evaluation::unmeasured`] together), known without running it:
/// the leaves of its summary's structure. An objective, a constraint or a plot of a key not in
/// here can be refused before anything runs.
pub fn metric_names(s: &Scenario) -> BTreeSet<String> {
    match s {
        Scenario::Fpc(_) => fpc_metric_names(),
        Scenario::Hcci(_) => hcci_metric_names(),
    }
}

/// [`metric_names`] of a free-piston compressor: its first shot's metrics and the run's.
pub fn fpc_metric_names() -> BTreeSet<String> {
    let mut metrics = BTreeMap::new();
    let mut names = BTreeSet::new();
    if let Ok(v) = serde_json::to_value(crate::fpc::ShotMetrics::default()) {
        flatten("", &v, &mut metrics, &mut names);
    }
    for k in [
        "run.energy_stored",
        "run.fuel_energy",
        "run.eta_total",
        "run.reservoir_pressure_final",
        "initial_position",
    ] {
        names.insert(k.to_string());
    }
    names.extend(metrics.into_keys());
    names
}

/// [`metric_names`] of an HCCI engine: the leaves of its summary (`failure`, which is text,
/// left out).
pub fn hcci_metric_names() -> BTreeSet<String> {
    let mut metrics = BTreeMap::new();
    let mut names = BTreeSet::new();
    flatten(
        "",
        &crate::hcci::HcciSummary::default().to_json(),
        &mut metrics,
        &mut names,
    );
    names.remove("failure");
    names.extend(metrics.into_keys());
    names
}

impl crate::hcci::HcciSummary {
    /// Read a summary back from the JSON of [`HcciSummary::to_json`](crate::hcci::HcciSummary::to_json)
    /// (`summary.json`), which differs from serde's form in one place: the `energy_audit` of a
    /// run in which no cycle completed is an object of `null` entries there (so that its keys
    /// stay), and `null` in serde's. Such an audit reads back as `None`; anything else is read
    /// as serde reads it, so both `to_json`'s JSON and serde's (`serde_json::to_value`) read
    /// back into the summary that wrote them (exactly, as freepiston's `serde_json` reads
    /// floats with `float_roundtrip`).
    pub fn from_json(v: &serde_json::Value) -> Result<Self, serde_json::Error> {
        let mut v = v.clone();
        // (its `balance` block is an object of nulls in turn)
        fn null_leaves(v: &serde_json::Value) -> bool {
            match v {
                serde_json::Value::Null => true,
                serde_json::Value::Object(m) => m.values().all(null_leaves),
                _ => false,
            }
        }
        if let Some(audit) = v.get_mut("energy_audit") {
            if audit.is_object() && null_leaves(audit) {
                *audit = serde_json::Value::Null;
            }
        }
        serde_json::from_value(v)
    }
}

/// Run a scenario and collect its metrics. Set-up errors (an invalid design) are returned as
/// errors; a run that fails part-way returns what it computed with `failure` set.
pub fn evaluate(s: &Scenario) -> Result<Evaluation, ScenarioError> {
    match s {
        Scenario::Fpc(f) => {
            let run = crate::fpc::simulate(f)?;
            let mut metrics = BTreeMap::new();
            let mut unmeasured = BTreeSet::new();
            if let Some(first) = run.shots.first() {
                if let Ok(v) = serde_json::to_value(first) {
                    flatten("", &v, &mut metrics, &mut unmeasured);
                }
            }
            if run.shots.len() > 1 {
                let fuel: f64 = run.shots.iter().map(|s| s.fuel_energy).sum();
                let stored: f64 = run.shots.iter().map(|s| s.energy_stored).sum();
                metrics.insert("run.energy_stored".into(), stored);
                metrics.insert("run.fuel_energy".into(), fuel);
                // unmeasured where a shot's eta_total is (a shot that did not finish) or
                // without fuel energy, as summary.json's null says
                match run.eta_total() {
                    Some(eta) => {
                        metrics.insert("run.eta_total".into(), eta);
                    }
                    None => {
                        unmeasured.insert("run.eta_total".into());
                    }
                }
                if let Some(l) = run.shots.last() {
                    metrics.insert(
                        "run.reservoir_pressure_final".into(),
                        l.reservoir_pressure_cooled,
                    );
                }
            }
            metrics.insert("initial_position".into(), run.model.x0);
            // A shot that `simulation.end_time` cut off before its stroke ended or before its
            // charge had burned has the figures of a partial shot: a failed case, so that an
            // optimisation does not take a heavy piston's first 25 % of travel (`end-time`,
            // efficiencies null) for a feasible design, nor a sweep count it "ok"; `simulate`
            // writes it with its warning
            let cut_off = run.shots.iter().find_map(|s| {
                let (what, raise) = run.model.cut_off(s)?;
                Some(format!(
                    "shot {} {what}, so its figures are of a partial shot; {raise}",
                    s.shot
                ))
            });
            Ok(Evaluation {
                metrics,
                unmeasured,
                failure: run.failure.map(|e| e.to_string()).or(cut_off),
            })
        }
        Scenario::Hcci(h) => {
            let run = crate::hcci::simulate(h)?;
            let net = run
                .model
                .network()
                .map_err(|e| crate::scenario::hcci::network_error(&e))?;
            let summary = crate::hcci::summarize(&run, &net);
            let mut metrics = BTreeMap::new();
            let mut unmeasured = BTreeSet::new();
            flatten("", &summary.to_json(), &mut metrics, &mut unmeasured);
            // (`failure` is text, carried by `Evaluation::failure`, not a metric)
            unmeasured.remove("failure");
            let failure = match (&run.failure, &run.status) {
                (Some(e), _) => Some(e.to_string()),
                (None, crate::hcci::RunStatus::Converged) => None,
                (None, st) => Some(format!(
                    "{} at cycle {}",
                    summary.status,
                    run.status_cycle.map_or("?".into(), |c| c.to_string())
                ))
                .filter(|_| {
                    !matches!(
                        st,
                        crate::hcci::RunStatus::CycleLimit | crate::hcci::RunStatus::EndTime
                    )
                })
                // a limit that ended the run before its first cycle completed leaves it no
                // metrics: a failed case, as `simulate` exits 1 on it
                .or_else(|| {
                    run.cycles.is_empty().then(|| {
                        format!(
                            "no engine cycle completed before {} ended the run",
                            if matches!(st, crate::hcci::RunStatus::EndTime) {
                                "simulation.end_time"
                            } else {
                                "simulation.max_cycles"
                            }
                        )
                    })
                }),
            };
            Ok(Evaluation {
                metrics,
                unmeasured,
                failure,
            })
        }
    }
}

/// Set a field of a scenario's TOML text by its dotted path (`piston.mass`), creating tables
/// as needed. The value may be a number or a string with units. The result is re-validated by
/// [`Scenario::from_toml`], so an unknown path is reported there with a suggestion.
pub fn set_field(text: &str, path: &str, value: toml::Value) -> Result<String, ScenarioError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
        message: e.to_string(),
    })?;
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(ScenarioError::invalid(
            path,
            "",
            "a dotted path such as piston.mass",
        ));
    }
    let mut table = &mut doc;
    for p in &parts[..parts.len() - 1] {
        let entry = table
            .entry((*p).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(ScenarioError::invalid(
                    path,
                    "",
                    format!("`{p}` is a value, not a table"),
                ))
            }
        };
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    toml::to_string(&doc).map_err(|e| ScenarioError::Syntax {
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_set_by_path_changes_the_run() {
        let text = crate::scenario::presets::find("riofrio-barth")
            .unwrap()
            .toml;
        let edited = set_field(text, "piston.mass", toml::Value::String("300 g".into())).unwrap();
        let Scenario::Fpc(s) = Scenario::from_toml(&edited).unwrap() else {
            panic!("not an FPC")
        };
        assert!((s.piston.mass.si - 0.3).abs() < 1e-12);
        let e = evaluate(&Scenario::Fpc(s)).unwrap();
        assert!(e.metrics["eta_sys"] > 0.0 && e.metrics.contains_key("energy_audit.residual"));
        // a typo in the path is caught by the schema, with a suggestion
        let bad = set_field(text, "piston.mas", toml::Value::Float(0.3)).unwrap();
        let err = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(err.contains("did you mean `mass`"), "{err}");
    }

    /// The names known before a run are the names a run gives, for both kinds (every key of a
    /// run's metrics and unmeasured values is among them, and they hold no text fields).
    #[test]
    fn metric_names_are_known_without_running() {
        for preset in ["riofrio-barth", "tian2009"] {
            let s =
                Scenario::from_toml(crate::scenario::presets::find(preset).unwrap().toml).unwrap();
            let names = metric_names(&s);
            let e = evaluate(&s).unwrap();
            for k in e.metrics.keys().chain(&e.unmeasured) {
                assert!(names.contains(k), "{preset}: {k} not in {names:?}");
            }
            for text in ["failure", "status", "scenario", "error"] {
                assert!(!names.contains(text), "{preset}: {text}");
            }
        }
        let tian =
            Scenario::from_toml(crate::scenario::presets::find("tian2009").unwrap().toml).unwrap();
        let names = metric_names(&tian);
        for k in [
            "frequency_hz",
            "overall_efficiency.tian",
            "energy_audit.residual",
        ] {
            assert!(names.contains(k), "{k}");
        }
    }
}
