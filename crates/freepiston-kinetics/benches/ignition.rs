//! Ignition-delay benchmark beside Cantera: the same mechanisms, mixtures, conditions and
//! tolerances (rtol 1e-9, atol 1e-15), constant-volume adiabatic reactor integrated to the same
//! end time. Prints a table (delay, final temperature, wall time, Cantera's time / ours).
//!
//! Cantera's times come from `tests/cantera_reference.py` (best of `REPEAT`): `advance` is a
//! plain `ReactorNet.advance(t_end)` (no Python per step), `steps` the step loop that finds the
//! delay. Our time is the best of `REPEAT` runs of [`ignition_delay`], which also finds the
//! delay. Without Cantera the table has our columns only.
//!
//! `cargo bench -p freepiston-kinetics --bench ignition` (add `-- quick` for one repeat).

use std::io::Write;
use std::process::{Command, Stdio};

use freepiston_kinetics::ignition::ignition_delay;
use freepiston_kinetics::mixture::{mass_fractions, mole_fractions_at_phi};
use freepiston_kinetics::{GasState, Kinetics, Mechanism, ReactorOptions};

struct Case {
    file: &'static str,
    phase: Option<&'static str>,
    fuel: &'static str,
    oxidizer: &'static str,
    phi: f64,
    t: f64,
    p_atm: f64,
    t_end: f64,
}

const CASES: &[Case] = &[
    Case {
        file: "h2o2.yaml",
        phase: None,
        fuel: "H2:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 1.0,
        t: 1000.0,
        p_atm: 1.0,
        t_end: 5e-3,
    },
    Case {
        file: "h2o2.yaml",
        phase: None,
        fuel: "H2:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 1.0,
        t: 1200.0,
        p_atm: 10.0,
        t_end: 5e-3,
    },
    Case {
        file: "h2o2.yaml",
        phase: None,
        fuel: "H2:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 0.5,
        t: 950.0,
        p_atm: 40.0,
        t_end: 5e-2,
    },
    Case {
        file: "gri30.yaml",
        phase: None,
        fuel: "CH4:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 1.0,
        t: 1400.0,
        p_atm: 1.0,
        t_end: 2e-2,
    },
    Case {
        file: "gri30.yaml",
        phase: None,
        fuel: "CH4:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 1.0,
        t: 1200.0,
        p_atm: 20.0,
        t_end: 5e-2,
    },
    Case {
        file: "gri30.yaml",
        phase: None,
        fuel: "CH4:1",
        oxidizer: "O2:1, N2:3.76",
        phi: 0.5,
        t: 1600.0,
        p_atm: 5.0,
        t_end: 1e-2,
    },
    Case {
        file: "nDodecane_Reitz.yaml",
        phase: Some("nDodecane_IG"),
        fuel: "c12h26:1",
        oxidizer: "o2:1, n2:3.76",
        phi: 1.0,
        t: 700.0,
        p_atm: 20.0,
        t_end: 2e-2,
    },
    Case {
        file: "nDodecane_Reitz.yaml",
        phase: Some("nDodecane_IG"),
        fuel: "c12h26:1",
        oxidizer: "o2:1, n2:3.76",
        phi: 1.0,
        t: 800.0,
        p_atm: 20.0,
        t_end: 2e-2,
    },
    Case {
        file: "nDodecane_Reitz.yaml",
        phase: Some("nDodecane_IG"),
        fuel: "c12h26:1",
        oxidizer: "o2:1, n2:3.76",
        phi: 1.0,
        t: 900.0,
        p_atm: 20.0,
        t_end: 2e-2,
    },
    Case {
        file: "nDodecane_Reitz.yaml",
        phase: Some("nDodecane_IG"),
        fuel: "c12h26:1",
        oxidizer: "o2:1, n2:3.76",
        phi: 0.5,
        t: 1000.0,
        p_atm: 40.0,
        t_end: 2e-2,
    },
];

fn data(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(file)
}

fn cantera(repeat: usize) -> Option<Vec<serde_json::Value>> {
    let cases: Vec<serde_json::Value> = CASES
        .iter()
        .map(|c| {
            serde_json::json!({
                "mechanism": data(c.file), "phase": c.phase, "fuel": c.fuel, "oxidizer": c.oxidizer,
                "phi": c.phi, "temperature": c.t, "pressure": c.p_atm * 101325.0, "t_end": c.t_end,
                "rtol": 1e-9, "atol": 1e-15, "repeat": repeat,
            })
        })
        .collect();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cantera_reference.py");
    let mut child = Command::new("python3")
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    child
        .stdin
        .take()?
        .write_all(serde_json::to_string(&cases).ok()?.as_bytes())
        .ok()?;
    let out = child.wait_with_output().ok()?;
    if !out.status.success() {
        return None;
    }
    serde_json::from_slice(&out.stdout).ok()
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let repeat = if quick { 1 } else { 3 };
    let reference = cantera(repeat);
    if reference.is_none() {
        println!("skipped Cantera columns: cantera not installed (python3 -m pip install cantera)");
    }
    println!(
        "| mechanism | mixture | T0 [K] | p0 [atm] | delay [ms] | Cantera delay [ms] | final T [K] | Cantera final T [K] | steps | time [ms] | Cantera advance [ms] | Cantera step loop [ms] | speed-up (advance) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut mechs: Vec<(&str, Kinetics, Mechanism)> = Vec::new();
    for (i, c) in CASES.iter().enumerate() {
        if !mechs.iter().any(|m| m.0 == c.file) {
            let text = std::fs::read_to_string(data(c.file)).expect("mechanism file");
            let m = Mechanism::from_yaml(&text, c.phase).expect("mechanism");
            mechs.push((c.file, Kinetics::new(&m), m));
        }
        let (_, kin, mech) = mechs.iter().find(|m| m.0 == c.file).unwrap();
        let x = mole_fractions_at_phi(mech, c.fuel, c.oxidizer, c.phi).unwrap();
        let init = GasState {
            temperature: c.t,
            pressure: c.p_atm * 101325.0,
            mass_fractions: mass_fractions(mech, &x),
        };
        let opts = ReactorOptions {
            t_end: c.t_end,
            rtol: 1e-9,
            atol: 1e-15,
            ..ReactorOptions::default()
        };
        let mut best = f64::INFINITY;
        let mut res = None;
        for _ in 0..repeat {
            let r = ignition_delay(kin, &init, &opts).expect("run");
            best = best.min(r.run.wall_time);
            res = Some(r);
        }
        let r = res.unwrap();
        let fuel = c.fuel.split(':').next().unwrap();
        let (cd, ct, ca, cs, ratio) = match reference.as_ref().map(|v| &v[i]) {
            Some(v) => {
                let ca = v["wall_time_advance"].as_f64().unwrap_or(f64::NAN);
                (
                    format!(
                        "{:.4}",
                        v["ignition_delay"].as_f64().unwrap_or(f64::NAN) * 1e3
                    ),
                    format!("{:.2}", v["final_temperature"].as_f64().unwrap_or(f64::NAN)),
                    format!("{:.1}", ca * 1e3),
                    format!(
                        "{:.1}",
                        v["wall_time_steps"].as_f64().unwrap_or(f64::NAN) * 1e3
                    ),
                    format!("{:.2}×", ca / best),
                )
            }
            None => ("–".into(), "–".into(), "–".into(), "–".into(), "–".into()),
        };
        println!(
            "| {} | {} φ={} | {} | {} | {:.4} | {} | {:.2} | {} | {} | {:.1} | {} | {} | {} |",
            c.file.trim_end_matches(".yaml"),
            fuel,
            c.phi,
            c.t,
            c.p_atm,
            r.delay.unwrap_or(f64::NAN) * 1e3,
            cd,
            r.final_temperature,
            ct,
            r.run.steps,
            best * 1e3,
            ca,
            cs,
            ratio
        );
    }
}
