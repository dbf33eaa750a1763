//! Cross-checks against Cantera (issue 4): ignition delays within 1 % and final temperatures
//! within 1 K on h2o2, gri30 and nDodecane_IG at several temperatures and pressures, including
//! the n-dodecane negative-temperature-coefficient region (700–900 K), for the constant-volume
//! and the constant-pressure reactor. Cantera runs through `tests/cantera_reference.py`; if it
//! is not installed the test prints "skipped: cantera not installed" and passes.

use std::io::Write;
use std::process::{Command, Stdio};

use freepiston_kinetics::ignition::ignition_delay;
use freepiston_kinetics::mixture::{mass_fractions, mole_fractions_at_phi};
use freepiston_kinetics::reactor::{self, ReactorKind};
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
    const_p: bool,
}

const AIR: &str = "O2:1, N2:3.76";
const AIR_LC: &str = "o2:1, n2:3.76";
const DOD: Option<&str> = Some("nDodecane_IG");

#[rustfmt::skip]
const CASES: &[Case] = &[
    Case { file: "h2o2.yaml", phase: None, fuel: "H2:1", oxidizer: AIR, phi: 1.0, t: 1000.0, p_atm: 1.0, t_end: 5e-3, const_p: false },
    Case { file: "h2o2.yaml", phase: None, fuel: "H2:1", oxidizer: AIR, phi: 0.5, t: 1200.0, p_atm: 10.0, t_end: 5e-3, const_p: false },
    Case { file: "h2o2.yaml", phase: None, fuel: "H2:1", oxidizer: AIR, phi: 1.0, t: 1100.0, p_atm: 5.0, t_end: 5e-3, const_p: true },
    Case { file: "gri30.yaml", phase: None, fuel: "CH4:1", oxidizer: AIR, phi: 1.0, t: 1400.0, p_atm: 1.0, t_end: 2e-2, const_p: false },
    Case { file: "gri30.yaml", phase: None, fuel: "CH4:1", oxidizer: AIR, phi: 1.0, t: 1200.0, p_atm: 20.0, t_end: 5e-2, const_p: false },
    Case { file: "gri30.yaml", phase: None, fuel: "CH4:1", oxidizer: AIR, phi: 1.0, t: 1500.0, p_atm: 10.0, t_end: 1e-2, const_p: true },
    Case { file: "nDodecane_Reitz.yaml", phase: DOD, fuel: "c12h26:1", oxidizer: AIR_LC, phi: 1.0, t: 700.0, p_atm: 20.0, t_end: 2e-2, const_p: false },
    Case { file: "nDodecane_Reitz.yaml", phase: DOD, fuel: "c12h26:1", oxidizer: AIR_LC, phi: 1.0, t: 800.0, p_atm: 20.0, t_end: 2e-2, const_p: false },
    Case { file: "nDodecane_Reitz.yaml", phase: DOD, fuel: "c12h26:1", oxidizer: AIR_LC, phi: 1.0, t: 900.0, p_atm: 20.0, t_end: 2e-2, const_p: false },
    Case { file: "nDodecane_Reitz.yaml", phase: DOD, fuel: "c12h26:1", oxidizer: AIR_LC, phi: 0.5, t: 1000.0, p_atm: 40.0, t_end: 2e-2, const_p: false },
];

fn data(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(file)
}

fn cantera_available() -> bool {
    Command::new("python3")
        .args(["-c", "import cantera"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn cantera(cases: &[Case]) -> Vec<serde_json::Value> {
    let input: Vec<serde_json::Value> = cases
        .iter()
        .map(|c| {
            serde_json::json!({
                "mechanism": data(c.file), "phase": c.phase, "fuel": c.fuel, "oxidizer": c.oxidizer,
                "phi": c.phi, "temperature": c.t, "pressure": c.p_atm * 101325.0, "t_end": c.t_end,
                "rtol": 1e-9, "atol": 1e-15, "reactor": if c.const_p { "const-p" } else { "const-v" },
            })
        })
        .collect();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cantera_reference.py");
    let mut child = Command::new("python3")
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("python3 runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(serde_json::to_string(&input).unwrap().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "cantera_reference.py failed");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn ignition_delays_and_final_temperatures_match_cantera() {
    if !cantera_available() {
        println!("skipped: cantera not installed (python3 -m pip install cantera)");
        return;
    }
    let reference = cantera(CASES);
    let mut ours = Vec::new();
    let mut mechs: Vec<(&str, Kinetics, Mechanism)> = Vec::new();
    for (c, r) in CASES.iter().zip(&reference) {
        if !mechs.iter().any(|m| m.0 == c.file) {
            let text = std::fs::read_to_string(data(c.file)).unwrap();
            let m = Mechanism::from_yaml(&text, c.phase).unwrap();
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
        let (delay, t_final) = if c.const_p {
            let run = reactor::run(kin, &ReactorKind::ConstantPressure, &init, &opts).unwrap();
            (run.peak.time, run.final_state.temperature)
        } else {
            let d = ignition_delay(kin, &init, &opts).unwrap();
            (d.delay.expect("ignites"), d.final_temperature)
        };
        let cd = r["ignition_delay"].as_f64().unwrap();
        let ct = r["final_temperature"].as_f64().unwrap();
        println!(
            "{} {} phi={} {} K {} atm {}: delay {:.6e} s (Cantera {:.6e}), final T {:.3} K (Cantera {:.3})",
            c.file, c.fuel, c.phi, c.t, c.p_atm, if c.const_p { "const-p" } else { "const-v" }, delay, cd, t_final, ct
        );
        assert!(
            (delay / cd - 1.0).abs() < 0.01,
            "delay {delay} vs Cantera {cd}"
        );
        assert!(
            (t_final - ct).abs() < 1.0,
            "final T {t_final} vs Cantera {ct}"
        );
        ours.push(delay);
    }
    // the n-dodecane NTC region: the delay grows from 800 K to 900 K at 20 atm
    assert!(
        ours[8] > ours[7],
        "no NTC: {} at 800 K, {} at 900 K",
        ours[7],
        ours[8]
    );
}
