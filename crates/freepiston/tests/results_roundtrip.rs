//! The results of a run, written as JSON by serde (or by `HcciSummary::to_json`, as
//! `summary.json`), read back into the same values; and a scenario written as TOML reads back
//! into the same scenario.

use freepiston::evaluate::set_field;
use freepiston::fpc::{EnergyAudit, ShotMetrics};
use freepiston::hcci::{summarize, CycleMetrics, HcciSummary, RunStatus};
use freepiston::scenario::presets;
use freepiston::Scenario;

fn roundtrip<T>(v: &T) -> T
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    serde_json::from_str(&serde_json::to_string(v).unwrap()).unwrap()
}

fn hcci(edits: &[(&str, toml::Value)]) -> Box<freepiston::scenario::HcciScenario> {
    let mut text = presets::find("tian2009").unwrap().toml.to_string();
    for (p, v) in edits {
        text = set_field(&text, p, v.clone()).unwrap();
    }
    match Scenario::from_toml(&text).unwrap() {
        Scenario::Hcci(s) => s,
        _ => unreachable!(),
    }
}

#[test]
fn a_shot_reads_back_from_its_json() {
    let Scenario::Fpc(s) = presets::load("riofrio-barth").unwrap() else {
        panic!()
    };
    let run = freepiston::fpc::simulate(&s).unwrap();
    let shot = &run.shots[0];
    assert!(shot.eta_total.is_some() && shot.energy_audit.combustion_work != 0.0);
    let back: ShotMetrics = roundtrip(shot);
    assert_eq!(&back, shot);
    let audit: EnergyAudit = roundtrip(&shot.energy_audit);
    assert_eq!(audit, shot.energy_audit);
}

#[test]
fn an_hcci_summary_reads_back_from_its_json() {
    let s = hcci(&[
        ("simulation.end_time", toml::Value::String("60 ms".into())),
        ("simulation.max_cycles", toml::Value::Integer(5)),
    ]);
    let run = freepiston::hcci::simulate(&s).unwrap();
    let net = run.model.network().unwrap();
    let summary = summarize(&run, &net);
    assert!(
        summary.cycles >= 2 && summary.frequency_hz.is_some() && summary.energy_audit.is_some(),
        "{summary:?}"
    );
    // serde's form, and summary.json's
    assert_eq!(roundtrip(&summary), summary);
    assert_eq!(HcciSummary::from_json(&summary.to_json()).unwrap(), summary);
    // a summary.json written before the audit split the reed's terms out of friction_loss
    // (no reed_damping_loss, no reed_gas_work, in the audit or its balance) still reads, the
    // missing terms as 0
    let mut older = summary.to_json();
    for path in ["/energy_audit", "/energy_audit/balance"] {
        let o = older.pointer_mut(path).unwrap().as_object_mut().unwrap();
        assert!(o.remove("reed_damping_loss").is_some() && o.remove("reed_gas_work").is_some());
    }
    let read = HcciSummary::from_json(&older).unwrap();
    let audit = read.energy_audit.unwrap();
    assert_eq!((audit.reed_damping_loss, audit.reed_gas_work), (0.0, 0.0));
    assert_eq!(
        (audit.balance.reed_damping_loss, audit.balance.reed_gas_work),
        (0.0, 0.0)
    );
    assert_eq!(read.frequency_hz, summary.frequency_hz);
    let cycles: Vec<CycleMetrics> = roundtrip(&run.cycles);
    assert_eq!(cycles, run.cycles);
    let status: RunStatus = roundtrip(&run.status);
    assert_eq!(status, run.status);
    assert_eq!(
        serde_json::from_str::<RunStatus>("\"hit-head\"").unwrap(),
        RunStatus::HitHead
    );

    // a run in which no cycle completed: summary.json keeps the audit's keys, each null,
    // which reads back as no audit (the shortest end time is a nominal period, 3.33 ms; the
    // preset's first cycle ends at 25 ms)
    let stalled = hcci(&[
        ("simulation.end_time", toml::Value::String("3.4 ms".into())),
        ("simulation.max_cycles", toml::Value::Integer(3)),
    ]);
    let run = freepiston::hcci::simulate(&stalled).unwrap();
    let summary = summarize(&run, &run.model.network().unwrap());
    assert!(summary.energy_audit.is_none(), "{summary:?}");
    let json = summary.to_json();
    assert!(json["energy_audit"]["residual"].is_null(), "{json}");
    assert!(serde_json::from_value::<HcciSummary>(json.clone()).is_err());
    assert_eq!(HcciSummary::from_json(&json).unwrap(), summary);
    assert_eq!(roundtrip(&summary), summary);
}

/// A scenario written out (as `--print-scenario` does) reads back equal to itself.
#[test]
fn a_scenario_reads_back_equal() {
    for p in presets::PRESETS {
        let s = Scenario::from_toml(p.toml).unwrap();
        let text = match &s {
            Scenario::Fpc(f) => toml::to_string(&**f).unwrap(),
            Scenario::Hcci(h) => toml::to_string(&**h).unwrap(),
        };
        assert_eq!(Scenario::from_toml(&text).unwrap(), s, "{}", p.name);
        let edited = set_field(&text, "name", toml::Value::String("other".into())).unwrap();
        assert_ne!(Scenario::from_toml(&edited).unwrap(), s, "{}", p.name);
    }
}
