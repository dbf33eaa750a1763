//! Every numeric field of the presets set to NaN, ±∞, −1 and 0: the scenario is either refused
//! by reading or by [`Scenario::check`], naming that field, or it runs without a non-finite
//! state (the promise of `check`: a scenario that passes it runs).

use freepiston::evaluate::{evaluate, set_field};
use freepiston::scenario::{presets, ScenarioError};
use freepiston::Scenario;

/// Fields the presets leave at their defaults, added with a value so that they are fuzzed too.
fn optional_fields(preset: &str) -> Vec<(&'static str, toml::Value)> {
    let s = |v: &str| toml::Value::String(v.into());
    let f = toml::Value::Float;
    let i = toml::Value::Integer;
    match preset {
        "tian2009" => vec![
            ("piston.initial_velocity", s("0 m/s")),
            ("cylinder.heat_transfer.mean_piston_speed", s("3.2 m/s")),
            ("carburettor.lhv", s("44 MJ/kg")),
            ("carburettor.pressure", s("101.325 kPa")),
            ("compressor.leakage.gap_tdc", s("3 um")),
            ("compressor.leakage.length", s("4 mm")),
            ("compressor.leakage.oil_sealing", f(0.3)),
            ("compressor.inlet_valve.opening_range", s("1 kPa")),
            ("simulation.max_steps", i(500_000)),
        ],
        "riofrio-barth" => vec![
            ("piston.viscous_friction", s("0.1 N s/m")),
            ("piston.coulomb_friction", s("1 N")),
            // (a perfect gas's constants, `combustion.gas_constant` and `compressor.gamma`,
            // are refused on the preset's NASA-7 gases: `fpc_validation.rs` checks them)
            ("combustion.charge_temperature", s("298.15 K")),
            ("combustion.target_pressure", s("3548 kPa")),
            ("combustion.spark_time", s("0 s")),
            ("combustion.burn_duration", s("0 s")),
            ("combustion.wiebe_a", f(6.908)),
            ("combustion.wiebe_m", f(2.0)),
            ("reservoir.temperature", s("298.15 K")),
            ("simulation.shots", i(1)),
            ("simulation.max_steps", i(2_000_000)),
            ("simulation.laminar_pressure_ratio", f(0.999)),
        ],
        _ => vec![],
    }
}

/// Short runs: the fuzzed values fail at once if they fail at all.
fn shorten(preset: &str, path: &str, text: &str) -> String {
    let mut t = text.to_string();
    let edits: &[(&str, toml::Value)] = match preset {
        "tian2009" => &[
            ("simulation.end_time", toml::Value::String("5 ms".into())),
            ("simulation.max_cycles", toml::Value::Integer(3)),
        ],
        _ => &[("simulation.end_time", toml::Value::String("30 ms".into()))],
    };
    for (p, v) in edits {
        if *p != path {
            t = set_field(&t, p, v.clone()).unwrap();
        }
    }
    t
}

/// Every numeric leaf of a TOML table: numbers, and strings that read as a quantity.
fn numeric_leaves(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => numeric_leaves(&path, t, out),
            toml::Value::Integer(_) | toml::Value::Float(_) => out.push(path),
            toml::Value::String(s) if freepiston_units::parse_quantity(s).is_ok() => out.push(path),
            _ => {}
        }
    }
}

/// Values refused by a check of two fields together, which names the other one: a start
/// position of 0 needs a dead volume, so `combustion.dead_volume = 0` with the experiment's
/// `initial_position = "0 mm"` is refused at the position ("give a dead_volume or a position >
/// 0").
const CROSS_FIELD: &[(&str, &str)] = &[("combustion.dead_volume", "piston.initial_position")];

fn error_path(e: &ScenarioError) -> Option<&str> {
    match e {
        ScenarioError::Invalid { path, .. }
        | ScenarioError::WrongType { path, .. }
        | ScenarioError::Missing { path, .. } => Some(path),
        _ => None,
    }
}

#[test]
fn every_numeric_field_is_refused_or_runs() {
    let start = std::time::Instant::now();
    let mut problems = Vec::new();
    let mut runs = 0;
    for preset in ["riofrio-barth", "riofrio-barth-experiment", "tian2009"] {
        let mut base = presets::find(preset).unwrap().toml.to_string();
        for (p, v) in optional_fields(preset) {
            base = set_field(&base, p, v).unwrap();
        }
        Scenario::from_toml(&base).unwrap();
        let mut fields = Vec::new();
        numeric_leaves("", &base.parse::<toml::Table>().unwrap(), &mut fields);
        assert!(fields.len() > 30, "{preset}: {fields:?}");
        for field in &fields {
            for value in [
                toml::Value::Float(f64::NAN),
                toml::Value::Float(f64::INFINITY),
                toml::Value::Float(f64::NEG_INFINITY),
                toml::Value::Integer(-1),
                toml::Value::Integer(0),
            ] {
                let shown = value.to_string();
                let text = shorten(preset, field, &set_field(&base, field, value).unwrap());
                let refused = |e: &ScenarioError, stage: &str| {
                    let named = error_path(e);
                    let cross = CROSS_FIELD
                        .iter()
                        .any(|&(f, other)| f == field && named == Some(other));
                    if named != Some(field.as_str()) && !cross {
                        Some(format!(
                            "{preset}: {field} = {shown}: {stage} refused it naming {:?}: {e}",
                            error_path(e)
                        ))
                    } else {
                        None
                    }
                };
                let s = match Scenario::from_toml(&text) {
                    Ok(s) => s,
                    Err(e) => {
                        problems.extend(refused(&e, "reading"));
                        continue;
                    }
                };
                if let Err(e) = s.check() {
                    problems.extend(refused(&e, "check"));
                    continue;
                }
                runs += 1;
                match evaluate(&s) {
                    Err(e) => problems.push(format!(
                        "{preset}: {field} = {shown} passed check() but the run refused it: {e}"
                    )),
                    Ok(ev) => {
                        if std::env::var_os("FUZZ_VERBOSE").is_some() {
                            eprintln!("{preset}: {field} = {shown}: ran: {:?}", ev.failure);
                        }
                        if let Some(f) = ev.failure.filter(|f| {
                            let l = f.to_lowercase();
                            l.contains("finite") || l.contains("nan") || l.contains("non-physical")
                        }) {
                            problems.push(format!(
                                "{preset}: {field} = {shown} passed check() but failed: {f}"
                            ));
                        }
                    }
                }
            }
        }
    }
    eprintln!("{runs} runs in {:.1} s", start.elapsed().as_secs_f64());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
