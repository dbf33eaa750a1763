//! The kinetics commands run as a user would: `ignition-delay`, `ignition-curve`,
//! `fit-ignition` (issue 4), on the mechanism files the kinetics crate ships.

use std::path::PathBuf;

mod common;
use common::{bin, text, tmp};

fn mechanism(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../freepiston-kinetics/data")
        .join(file)
}

#[test]
fn ignition_delay_json_of_hydrogen_air() {
    let o = bin()
        .args(["ignition-delay", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args([
            "--fuel",
            "H2:1",
            "--phi",
            "1",
            "--temperature",
            "1000 K",
            "--pressure",
            "1 atm",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Cantera 3.2 at the same tolerances: 3.0536e-4 s and 2908.62 K (the cross-check test of
    // freepiston-kinetics compares live when Cantera is installed).
    let d = v["ignition_delay"].as_f64().unwrap();
    assert!((d / 3.0536e-4 - 1.0).abs() < 0.01, "{d}");
    let t = v["final_temperature"].as_f64().unwrap();
    assert!((t - 2908.62).abs() < 1.0, "{t}");
    assert!(v["wall_time"].as_f64().unwrap() > 0.0);
    assert_eq!(v["species"], 10);
}

#[test]
fn bad_input_names_what_is_wrong() {
    let run = |args: &[&str]| {
        let o = bin().args(args).output().unwrap();
        (o.status.code().unwrap_or(-1), text(&o))
    };
    let h2o2 = mechanism("h2o2.yaml");
    let h2o2 = h2o2.to_str().unwrap();
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--fuel",
        "H3:1",
        "--temperature",
        "1000 K",
        "--pressure",
        "1 atm",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("H3") && msg.contains("H2"), "{msg}");
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--temperature",
        "1000 K",
        "--pressure",
        "1 atm",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("--fuel"), "{msg}");
    // no fuel (phi 0) cannot ignite: refused, not reported as "no ignition"
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--fuel",
        "H2:1",
        "--phi",
        "0",
        "--temperature",
        "1000 K",
        "--pressure",
        "1 atm",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("--phi = 0: must lie in (0, 10]"), "{msg}");
    // a bare pressure is pascals: run as given, with a warning that says so
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--fuel",
        "H2:1",
        "--temperature",
        "1000 K",
        "--pressure",
        "20",
    ]);
    assert_eq!(code, 0, "{msg}");
    assert!(
        msg.contains("warning: --pressure 20: a bare number is read in pascals, so it is 20 Pa: give a unit, e.g. \"20 atm\""),
        "{msg}"
    );
    assert!(msg.contains("at phi = 1, 1000 K, 20 Pa"), "{msg}");
    let dod = mechanism("nDodecane_Reitz.yaml");
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        dod.to_str().unwrap(),
        "--phase",
        "nDodecane_RK",
        "--fuel",
        "c12h26:1",
        "--temperature",
        "800 K",
        "--pressure",
        "20 atm",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("Redlich-Kwong") && msg.contains("ideal-gas"),
        "{msg}"
    );
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--fuel",
        "H2:1",
        "--temperature",
        "1000 m",
        "--pressure",
        "1 atm",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("--temperature"), "{msg}");
    // a negative value (joined to its option by the command line) is refused by name, as given
    let (code, msg) = run(&[
        "ignition-delay",
        "--mechanism",
        h2o2,
        "--fuel",
        "H2:1",
        "--temperature",
        "1000 K",
        "--pressure",
        "-20bar",
    ]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("--pressure = -20bar: must be greater than zero"),
        "{msg}"
    );
}

#[test]
fn ignition_curve_needs_more_compression_at_higher_speed() {
    let dir = tmp("curve");
    let o = bin()
        .args(["ignition-curve", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args([
            "--fuel",
            "H2:1",
            "--speeds",
            "10000,40000",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = v["points"].as_array().unwrap();
    let r0 = p[0]["compression_ratio_needed"].as_f64().unwrap();
    let r1 = p[1]["compression_ratio_needed"].as_f64().unwrap();
    assert!(r1 > r0 + 1.0, "{r0} {r1}");
    // ignites after TDC (t > half a cycle) and before the end of the cycle
    let t0 = p[0]["ignition_time"].as_f64().unwrap();
    assert!(
        t0 > 0.5 / (10000.0 / 60.0) && t0 < 1.0 / (10000.0 / 60.0),
        "{t0}"
    );
    for f in [
        "ignition_curve.csv",
        "ignition_curve.png",
        "ignition_curve.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("ignition_curve.csv")).unwrap();
    assert!(
        csv.starts_with("speed [rpm],compression_ratio_needed [-],ignition_time_after_bdc [ms]"),
        "{csv}"
    );
    // progress on stderr, one line per finished speed, none with --quiet
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2 point(s) with h2o2.yaml"), "{err}");
    for speed in ["10000 rpm done (", "40000 rpm done ("] {
        assert!(err.contains(speed), "{err}");
    }
    assert!(err.contains(" of 2, "), "{err}");
    let quiet = bin()
        .args(["ignition-curve", "--quiet", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args(["--fuel", "H2:1", "--speeds", "10000,40000", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(quiet.status.success(), "{}", text(&quiet));
    assert!(quiet.stderr.is_empty(), "{}", text(&quiet));
}

#[test]
fn fit_ignition_writes_a_scenario_block() {
    let dir = tmp("fit");
    let o = bin()
        .args(["fit-ignition", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args([
            "--fuel",
            "H2:1",
            "--speeds",
            "10000,20000,40000",
            "--intake-temperatures",
            "330,370",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let toml = std::fs::read_to_string(dir.join("ignition_fit.toml")).unwrap();
    assert!(
        toml.starts_with("[combustion.ignition]\nmodel = \"arrhenius-integral\"\n"),
        "{toml}"
    );
    let value = |key: &str| -> f64 {
        let line = toml
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("{key} in {toml}"));
        line.split_once(" = ").unwrap().1.parse().unwrap()
    };
    assert!(value("c1") > 0.0);
    assert!(value("c2") < 0.0);
    assert_eq!(value("threshold"), 1.0);
    for k in ["n", "a", "b"] {
        assert!(value(k).is_finite());
    }
    assert!(toml.contains("source = \"fit-ignition"), "{toml}");
    // the fit reproduces the kinetics' needed compression ratios to a few per cent
    let src = toml.lines().find(|l| l.starts_with("source")).unwrap();
    let pct: f64 = src
        .split("compression ratio ")
        .nth(1)
        .unwrap()
        .split(" %")
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!(pct < 5.0, "{src}");
    assert!(dir.join("fit_targets.csv").exists() && dir.join("ignition_fit.png").exists());
    // stdout carries the same block
    assert!(String::from_utf8_lossy(&o.stdout).contains("[combustion.ignition]"));
    // each of the 3 speeds × 2 intake states reported as it finishes, then the optimisation
    // (stderr is no terminal here: no spinner, only the line when it is done)
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches(" rpm, φ 0.5, ").count(), 6, "{err}");
    assert!(err.contains("(6 of 6, "), "{err}");
    assert!(
        err.contains("fit-ignition: fitted in ") && err.contains(" s; rms error in needed"),
        "{err}"
    );
    assert!(!err.contains('\r') && !err.contains('\x1b'), "{err:?}");
}

/// The header cells of the CSV file `path` and its rows, each checked to be in the tool's
/// `name [unit]` style (a lowercase snake_case name, one space, the unit in brackets).
fn name_unit_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    for h in &header {
        let (name, unit) = h
            .split_once(" [")
            .unwrap_or_else(|| panic!("{h:?} of {}", path.display()));
        assert!(
            !name.is_empty()
                && name
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
            "{h:?} of {}",
            path.display()
        );
        assert!(
            unit.ends_with(']') && unit.len() > 1 && !unit[..unit.len() - 1].contains(['[', ']']),
            "{h:?} of {}",
            path.display()
        );
    }
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .collect::<Vec<_>>();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{r:?} of {}", path.display());
    }
    (header, rows)
}

/// `ignition_curve.csv` and `fit_targets.csv` name their columns `name [unit]`, as the tool's
/// other tables, with the ignition times' reference (BDC) in the name; `fit_targets.csv` says
/// of each row whether it is a timing target (the kinetics' ignition time at a ratio) or a
/// threshold target (the kinetics' needed ratio).
#[test]
fn kinetics_csvs_name_their_units_and_fit_targets_each_rows_kind() {
    let dir = tmp("kinetics-csv-headers");
    let curve = dir.join("curve");
    let o = bin()
        .args(["ignition-curve", "--quiet", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args(["--fuel", "H2:1", "--speeds", "10000,40000", "--out"])
        .arg(&curve)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (header, rows) = name_unit_csv(&curve.join("ignition_curve.csv"));
    assert_eq!(
        header,
        [
            "speed [rpm]",
            "compression_ratio_needed [-]",
            "ignition_time_after_bdc [ms]",
            "ignition_after_tdc [deg]",
            "failed [0/1]",
        ]
    );
    assert_eq!(rows.len(), 2);
    for r in &rows {
        // the time from BDC and the angle from TDC (180° after BDC) tell the same instant
        let rpm: f64 = r[0].parse().unwrap();
        let t_ms: f64 = r[2].parse().unwrap();
        let deg: f64 = r[3].parse().unwrap();
        let from_bdc = t_ms * 1e-3 * rpm / 60.0 * 360.0;
        assert!((from_bdc - 180.0 - deg).abs() < 1e-9, "{r:?}");
        assert!(deg > 0.0 && deg < 180.0, "{r:?}");
        assert_eq!(r[4], "0", "{r:?}");
    }

    let fit = dir.join("fit");
    let o = bin()
        .args(["fit-ignition", "--quiet", "--mechanism"])
        .arg(mechanism("h2o2.yaml"))
        .args([
            "--fuel",
            "H2:1",
            "--speeds",
            "10000,40000",
            "--intake-temperatures",
            "350",
            "--out",
        ])
        .arg(&fit)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(o.stderr.is_empty(), "{}", text(&o));
    let (header, rows) = name_unit_csv(&fit.join("fit_targets.csv"));
    assert_eq!(
        header,
        [
            "speed [rpm]",
            "phi [-]",
            "intake_temperature [K]",
            "timing_target [0/1]",
            "compression_ratio [-]",
            "kinetics_ignition_time_after_bdc [ms]",
            "model_compression_ratio_needed [-]",
            "model_ignition_time_after_bdc [ms]",
        ]
    );
    // a threshold target has the model's needed ratio and no times; a timing target the
    // kinetics' and the model's ignition times and no needed ratio
    let (mut threshold, mut timing) = (0, 0);
    for r in &rows {
        match r[3].as_str() {
            "0" => {
                threshold += 1;
                assert!(r[5].is_empty() && r[7].is_empty(), "{r:?}");
                assert!(r[6].parse::<f64>().is_ok(), "{r:?}");
            }
            "1" => {
                timing += 1;
                let t: f64 = r[5].parse().unwrap();
                let rpm: f64 = r[0].parse().unwrap();
                // within the cycle from BDC (above the needed ratio it may ignite before TDC,
                // half a cycle from BDC)
                let cycle_ms = 60e3 / rpm;
                assert!(t > 0.0 && t < cycle_ms, "{r:?}");
                assert!(r[7].parse::<f64>().is_ok(), "{r:?}");
                assert!(r[6].is_empty(), "{r:?}");
            }
            k => panic!("timing_target {k:?} in {r:?}"),
        }
    }
    // as many of each kind as the command reports
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!(
            "# {threshold} threshold targets, {timing} timing targets;"
        )),
        "{threshold} {timing} {out}"
    );
    assert_eq!(threshold, 2, "{out}");
}

/// The `tian2009` preset's ignition block is the fit to detailed kinetics (issue 4), not a
/// hand-set constant: at 20 000 rpm with a 350 K, φ 0.5 intake at 1 atm (one of the fit's
/// targets) the compression ratio the preset's integral needs agrees with the one the n-dodecane
/// mechanism needs within 10 % — the fit's largest error over all its targets is 9.4 %.
#[test]
fn tian2009_ignition_block_reproduces_the_n_dodecane_kinetics() {
    use freepiston_kinetics::ignition::{needed_compression_ratio, NeededRatio};
    use freepiston_kinetics::ignition_integral::{model_needed_ratio, Charge};
    use freepiston_kinetics::mixture::{mass_fractions, mole_fractions_at_phi};
    use freepiston_kinetics::{builtin, GasState, IgnitionIntegralCoefficients, Kinetics};
    use freepiston_kinetics::{Mechanism, ReactorOptions};

    let freepiston::Scenario::Hcci(s) = freepiston::scenario::presets::load("tian2009").unwrap()
    else {
        panic!("tian2009 is an HCCI scenario")
    };
    let ig = &s.combustion.ignition;
    assert!(ig.source.starts_with("fit-ignition"), "{}", ig.source);
    let coef = IgnitionIntegralCoefficients {
        c1: ig.c1,
        c2: ig.c2,
        n: ig.n,
        a: ig.a,
        b: ig.b,
        threshold: ig.threshold,
    };
    let mech =
        Mechanism::from_yaml(builtin::N_DODECANE_REITZ, Some(builtin::N_DODECANE_PHASE)).unwrap();
    let kin = Kinetics::new(&mech);
    let x = mole_fractions_at_phi(&mech, "c12h26:1", "o2:1, n2:3.76", 0.5).unwrap();
    let intake = GasState {
        temperature: 350.0,
        pressure: 101_325.0,
        mass_fractions: mass_fractions(&mech, &x),
    };
    let f = 20_000.0 / 60.0;
    let opts = ReactorOptions {
        rtol: 1e-6,
        atol: 1e-12,
        ..ReactorOptions::default()
    };
    let NeededRatio::Found(r_kin) =
        needed_compression_ratio(&kin, &intake, f, (3.0, 60.0), 0.05, &opts).unwrap()
    else {
        panic!("the kinetics should ignite within CR 3 … 60 at 20 000 rpm")
    };
    let fuel = mech.species_index("c12h26").unwrap();
    let o2 = mech.species_index("o2").unwrap();
    let charge = Charge::new(&kin, &intake, &[fuel], o2, 1.0 / 90.0);
    let r_model = model_needed_ratio(&coef, &charge, f).unwrap();
    assert!(
        (r_model / r_kin - 1.0).abs() < 0.10,
        "needed CR: preset integral {r_model:.2}, kinetics {r_kin:.2}"
    );
}

/// The engine's reduced ignition model against detailed kinetics on the engine's own motion
/// (issue 4: a reactor that follows the piston motion of an engine run). The trapped charge of
/// the `tian2009` limit cycle (temperature, pressure and composition at exhaust-port closing,
/// residual CO₂ and H₂O included) is followed by the n-dodecane mechanism along the simulated
/// cylinder volume, adiabatic and sealed. The mechanism must ignite, and within 0.2 ms of the
/// engine's ignition-integral crossing: the fit's rms timing error is 0.067 ms, and the
/// kinetics run here has no heat loss or leakage (both delay the engine's ignition), so three
/// times that is the honest bound. Measured: kinetics 42 µs before TDC, the integral 14 µs after
/// (Cantera 3.2 on the same volume trace: 39 µs before).
#[test]
fn tian2009_ignition_agrees_with_n_dodecane_kinetics_on_the_engines_own_compression() {
    use freepiston_kinetics::mixture::mass_fractions;
    use freepiston_kinetics::reactor::{run, ReactorKind, VolumeHistory};
    use freepiston_kinetics::{builtin, GasState, Kinetics, Mechanism, ReactorOptions};

    let dir = tmp("engine-kinetics");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let col = |name: &str| -> Vec<f64> {
        let k = head
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"));
        rows.iter().map(|r| r[k]).collect()
    };
    let (t, x, v) = (
        col("time [s]"),
        col("body.piston.position [m]"),
        col("chamber.cylinder.volume [m^3]"),
    );
    let integral = col("state.combustion.hcci.ignition_integral [mol/m^3]");
    // the last complete compression: exhaust-port closing (x falls through 5.3 mm) to TDC
    let closings: Vec<usize> = (1..t.len())
        .filter(|&i| x[i - 1] >= 5.3e-3 && x[i] < 5.3e-3)
        .collect();
    let i0 = closings[closings.len() - 2];
    let i_end = closings[closings.len() - 1];
    let i_tdc = (i0..i_end).min_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
    let i_ign = (i0..i_end)
        .find(|&i| integral[i] >= 1.0)
        .expect("the engine ignites");
    let t_engine = t[i_ign] - t[i_tdc];

    let mech =
        Mechanism::from_yaml(builtin::N_DODECANE_REITZ, Some(builtin::N_DODECANE_PHASE)).unwrap();
    let kin = Kinetics::new(&mech);
    let mut moles = vec![0.0; mech.n_species()];
    for (ours, theirs) in [
        ("N2", "n2"),
        ("AR", "n2"),
        ("O2", "o2"),
        ("CO2", "co2"),
        ("H2O", "h2o"),
        ("NC12H26", "c12h26"),
    ] {
        let m = col(&format!("state.chamber.cylinder.mass.{ours} [kg]"))[i0];
        let k = mech.species_index(theirs).unwrap();
        moles[k] += m / mech.molar_masses[k];
    }
    let total: f64 = moles.iter().sum();
    let xs: Vec<f64> = moles.iter().map(|n| n / total).collect();
    let init = GasState {
        temperature: col("chamber.cylinder.temperature [K]")[i0],
        pressure: col("chamber.cylinder.pressure [Pa]")[i0],
        mass_fractions: mass_fractions(&mech, &xs),
    };
    let history = VolumeHistory::Table {
        t: t[i0..i_end].iter().map(|ti| ti - t[i0]).collect(),
        v: v[i0..i_end].iter().map(|vi| vi / v[i0]).collect(),
    };
    let opts = ReactorOptions {
        t_end: t[i_end - 1] - t[i0],
        rtol: 1e-7,
        atol: 1e-12,
        clip_negative: true,
        ..ReactorOptions::default()
    };
    let r = run(&kin, &ReactorKind::Volume(history), &init, &opts).unwrap();
    assert!(
        r.max_temperature > 2000.0,
        "the kinetics do not ignite: {} K",
        r.max_temperature
    );
    let t_kinetics = r.peak.time - (t[i_tdc] - t[i0]);
    eprintln!(
        "ignition from TDC: integral {:.1} µs, kinetics {:.1} µs",
        t_engine * 1e6,
        t_kinetics * 1e6
    );
    assert!(
        (t_kinetics - t_engine).abs() < 0.2e-3,
        "integral {t_engine} s, kinetics {t_kinetics} s from TDC"
    );
}

/// `fit-ignition` refuses one speed, or a speed given twice, before it runs any kinetics: a
/// fit needs timing targets at two speeds at least, and a repeated one fits exactly for
/// nothing. Both engine-cycle commands refuse a repeated speed and an empty list item (a value
/// left out by mistake, which was skipped), naming the option.
#[test]
fn fit_ignition_needs_two_distinct_speeds() {
    let dir = std::env::temp_dir().join("fp-fit-speeds");
    for (command, option, list, want) in [
        (
            "fit-ignition",
            "--speeds",
            "10000",
            "--speeds = 10000: must list at least two speeds",
        ),
        (
            "fit-ignition",
            "--speeds",
            "10000,10000",
            "--speeds = 10000,10000: a value is given twice",
        ),
        (
            "fit-ignition",
            "--phis",
            "0.5,0.5",
            "--phis = 0.5,0.5: a value is given twice",
        ),
        (
            "fit-ignition",
            "--intake-temperatures",
            "350,,400",
            "--intake-temperatures = 350,,400: item 2 is empty",
        ),
        (
            "fit-ignition",
            "--intake-temperatures",
            "350,350 K",
            "--intake-temperatures = 350,350 K: a value is given twice",
        ),
        (
            "ignition-curve",
            "--speeds",
            "10000,10000",
            "a value is given twice",
        ),
        (
            "ignition-curve",
            "--speeds",
            "10000, 600000 rpm / 60",
            "--speeds",
        ),
        (
            "ignition-curve",
            "--speeds",
            "10000,20000,",
            "item 3 is empty; give comma-separated values, e.g. --speeds 10000,20000",
        ),
        ("ignition-curve", "--speeds", ",", "--speeds is empty"),
    ] {
        let mut args = vec![command, option, list];
        if command == "fit-ignition" && option != "--speeds" {
            args.extend(["--speeds", "10000,20000"]);
        }
        if option != "--intake-temperatures" && command == "fit-ignition" {
            args.extend(["--intake-temperatures", "350"]);
        }
        let o = bin().args(&args).arg("--out").arg(&dir).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(want), "{args:?}: {}", text(&o));
    }
}

/// Reactor settings that integrated for minutes (an end time of 1e30 s, an rtol below the
/// double's rounding) or answered wrongly (an atol of 1e-3 found no ignition; a bisection
/// tolerance wider than the range returned its end) are refused by their option.
#[test]
fn reactor_settings_out_of_range_are_refused() {
    let run = |args: &[&str]| {
        let o = bin().args(args).output().unwrap();
        (o.status.code().unwrap_or(-1), text(&o))
    };
    let delay = [
        "ignition-delay",
        "--temperature",
        "800 K",
        "--pressure",
        "20 atm",
    ];
    for (extra, needle) in [
        (
            ["--end-time", "1e30 s"],
            "--end-time = 1e30 s: must be at most 1000 s",
        ),
        (
            ["--rtol", "1e-30"],
            "--rtol = 1e-30: must lie between 1e-14 and 1e-3",
        ),
        (
            ["--atol", "1e-3"],
            "--atol = 1e-3: must lie between 1e-30 and 1e-6",
        ),
    ] {
        let args: Vec<&str> = delay.iter().copied().chain(extra).collect();
        let (code, msg) = run(&args);
        assert_eq!(code, 2, "{msg}");
        assert!(msg.contains(needle), "{msg}");
    }
    // a reactor's start outside what the mechanisms describe: refused by its option
    for (t, p, needle) in [
        (
            "4000 K",
            "20 atm",
            "--temperature = 4000 K: must lie between 200 K and 3000 K",
        ),
        (
            "800 K",
            "1e30 atm",
            "--pressure = 1e30 atm: must be at most 100 MPa",
        ),
    ] {
        let (code, msg) = run(&["ignition-delay", "--temperature", t, "--pressure", p]);
        assert_eq!(code, 2, "{msg}");
        assert!(msg.contains(needle), "{msg}");
    }
    let (code, msg) = run(&["fit-ignition", "--intake-temperatures", "1e30"]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("--intake-temperatures = 1e30: must lie between 200 K and 1000 K"),
        "{msg}"
    );
    for (extra, needle) in [
        (
            ["--tolerance", "100"],
            "--tolerance = 100: must be at most 1",
        ),
        (
            ["--speeds", "1e-30"],
            "--speeds = 1e-30: must each lie between 100 rpm and 500000 rpm (1e-30 rpm does not)",
        ),
        (["--r-max", "1e30"], "--r-max = 1e30: must be at most 100"),
    ] {
        let args: Vec<&str> = ["ignition-curve"].into_iter().chain(extra).collect();
        let (code, msg) = run(&args);
        assert_eq!(code, 2, "{msg}");
        assert!(msg.contains(needle), "{msg}");
    }
}
