//! Runs the real `freepiston` binary in temporary folders, as a user would.

use std::path::Path;

mod common;
use common::{analyze_out, bin, preset_text, text, tmp, tmp_path};

/// Run `simulate` on an edited copy of the riofrio-barth preset; return exit code and message.
fn simulate_edited(tag: &str, from: &str, to: &str) -> (i32, String) {
    simulate_edited_preset("riofrio-barth", tag, from, to)
}

/// Run `simulate` on a copy of `preset` with `from` replaced by `to` (once), into
/// `<tmp>/out`; return exit code and message.
fn simulate_edited_preset(preset: &str, tag: &str, from: &str, to: &str) -> (i32, String) {
    simulate_preset_edits(preset, tag, &[(from, to)])
}

/// [`simulate_edited_preset`] with several lines replaced.
fn simulate_preset_edits(preset: &str, tag: &str, edits: &[(&str, &str)]) -> (i32, String) {
    let dir = tmp(tag);
    let mut toml = preset_text(preset);
    for (from, to) in edits {
        assert!(toml.contains(from), "preset has no line {from:?}");
        toml = toml.replacen(from, to, 1);
    }
    let file = dir.join("s.toml");
    std::fs::write(&file, toml).unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    (o.status.code().unwrap_or(-1), text(&o))
}

#[test]
fn presets_lists_the_built_in_scenarios() {
    let o = bin().arg("presets").output().unwrap();
    assert!(o.status.success());
    let t = text(&o);
    for p in [
        "riofrio-barth",
        "riofrio-barth-experiment",
        "riofrio-barth-experiment-run",
    ] {
        assert!(t.contains(p), "{t}");
    }
}

fn check_outputs(dir: &Path) -> serde_json::Value {
    for f in [
        "summary.json",
        "timeseries.csv",
        "events.csv",
        "pressures.png",
        "pressures.svg",
        "pv_combustion.png",
        "pv_compressor.svg",
        "piston.png",
        "reservoir.png",
    ] {
        let p = dir.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert!(!csv.to_lowercase().contains("nan"), "NaN in timeseries.csv");
    let header = csv.lines().next().unwrap();
    for c in [
        "time [s]",
        "chamber.combustion.pressure [Pa]",
        "body.piston.velocity [m/s]",
    ] {
        assert!(header.contains(c), "{c} not in the header");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "energy_balance_residual",
        "mass_balance_residual",
        "peak_piston_speed",
        "eta_ke",
        "energy_stored",
        "eta_total",
        "eta_invest",
        "eta_sys",
        "simulated_time",
        "wall_time",
    ] {
        let v = s[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing or not a number"));
        assert!(v.is_finite(), "{k}");
    }
    assert!(s["energy_balance_residual"].as_f64().unwrap() < 1e-6);
    assert!(s["mass_balance_residual"].as_f64().unwrap() < 1e-6);
    s
}

#[test]
fn simulate_preset_writes_summary_timeseries_and_plots() {
    let dir = tmp("preset");
    let o = bin()
        .args(["simulate", "--preset", "riofrio-barth", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let s = check_outputs(&dir);
    assert_eq!(s["status"], "ok");
    assert!(text(&o).contains("eta_sys"));
    // the stroke's end is a turning point, which carries no value: an empty cell and no unit,
    // not a 0 a reader could take for a speed
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let turns: Vec<&str> = events
        .lines()
        .filter(|l| l.contains(",turning-point,"))
        .collect();
    assert!(!turns.is_empty(), "{events}");
    assert!(
        turns.iter().all(|l| l.ends_with(",turning-point,,")),
        "{turns:?}"
    );
    // the preset as it ships is not flagged as an edited copy
    assert!(
        !text(&o).contains("differs from the preset"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_printed_scenario_runs_as_a_file() {
    let dir = tmp("file");
    let file = dir.join("experiment.toml");
    std::fs::write(&file, preset_text("riofrio-barth-experiment")).unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    check_outputs(&dir.join("out"));
}

#[test]
fn a_typo_gets_exit_2_and_the_nearest_field_name() {
    let (code, msg) = simulate_edited("typo", "mass = \"250 g\"", "masss = \"250 g\"");
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("piston.masss") && msg.contains("did you mean `mass`"),
        "{msg}"
    );
}

#[test]
fn a_missing_field_is_named() {
    let (code, msg) = simulate_edited("missing", "mass = \"250 g\"\n", "");
    assert_eq!(code, 2, "{msg}");
    // with the field as the preset of its kind writes it: the unit and the form it takes
    assert!(
        msg.contains(
            "missing field `piston.mass` (e.g. mass = \"250 g\" in the riofrio-barth preset)"
        ),
        "{msg}"
    );
}

#[test]
fn a_negative_mass_is_refused_with_value_and_range() {
    let (code, msg) = simulate_edited("negative", "mass = \"250 g\"", "mass = \"-250 g\"");
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("piston.mass") && msg.contains("-250 g") && msg.contains("greater than zero"),
        "{msg}"
    );
}

#[test]
fn a_unit_that_does_not_fit_is_refused() {
    let (code, msg) = simulate_edited("unit", "mass = \"250 g\"", "mass = \"250 mm\"");
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("piston.mass") && msg.contains("is a length, expected a mass"),
        "{msg}"
    );
}

#[test]
fn an_impossible_geometry_is_refused() {
    let (code, msg) = simulate_edited(
        "geometry",
        "initial_position = \"matched\"",
        "initial_position = \"150 mm\"",
    );
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("piston.initial_position") && msg.contains("101.6 mm"),
        "{msg}"
    );
    let (code, msg) = simulate_edited(
        "rod",
        "area = \"2.85 cm^2\"           # a 3/4 in bore",
        "bore = \"10 mm\"\nrod_diameter = \"12 mm\"",
    );
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("compressor.rod_diameter") && msg.contains("smaller than the bore"),
        "{msg}"
    );
}

#[test]
fn an_unknown_preset_suggests_the_nearest() {
    let o = bin()
        .args(["simulate", "--preset", "riofrio-bart", "--out", "x"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("did you mean \"riofrio-barth\""),
        "{}",
        text(&o)
    );
}

#[test]
fn a_solver_failure_exits_1_and_keeps_what_was_computed() {
    let dir = tmp("fail");
    let base = preset_text("riofrio-barth");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        base.replacen("rtol = 1e-9", "rtol = 1e-9\nmax_steps = 50", 1),
    )
    .unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("t = "), "{t}");
    // the step limit names the setting to raise, with its value
    assert!(
        t.contains("limit of 50 integration steps; raise simulation.max_steps (now 50)"),
        "{t}"
    );
    // the efficiencies of the partial shot are not measurements: "–", never 0.00 %; the
    // balances are, of the steps before the failure, and say so (as summary.json has them).
    // Its 50 steps reach full expansion (6.362 ms), which is all Eq. 2 needs: eta_ke is
    // measured, the preset's 48.25 %
    assert!(
        t.contains("eta_ke 48.25 %  eta_pe –  eta_total –  eta_invest –  eta_sys –"),
        "{t}"
    );
    assert!(t.contains(" over the steps before the failure;"), "{t}");
    assert!(!t.contains("0.00 %"), "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["status"], "failed");
    assert!(s["failure"].as_str().unwrap().contains("t = "));
    assert_eq!(s["full_expansion_reached"], true);
    assert!(
        s["eta_ke"].is_number() && s["expansion_work"].is_number(),
        "{s}"
    );
    for k in ["eta_pe", "eta_total", "eta_invest", "eta_sys"] {
        assert!(s[k].is_null(), "{k}: {}", s[k]);
    }
    let csv = std::fs::read_to_string(dir.join("out/timeseries.csv")).unwrap();
    assert!(
        csv.lines().count() > 10,
        "the partial time series is written"
    );
}

#[test]
fn analyze_fpc_json_has_the_documented_keys() {
    let o = bin()
        .args([
            "analyze",
            "fpc",
            "--pe0",
            "3548kPa",
            "--ps",
            "653 kPa",
            "--t-aft",
            "2903 K",
            "--gamma",
            "1.398",
            "--gamma-e",
            "1.249",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "eta_ke",
        "eta_pe",
        "eta_invest",
        "eta_sys",
        "volume_ratio",
        "p_inj",
    ] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
    // models.md §10: η_PE = 0.4208 at 653 kPa with γ = 1.398 (4 digits); V_e0/V_c0 = 0.04454
    // with the paper's gas values (R_e here comes from dry air, 292.4 vs 293.6, which does not
    // enter Eq. 9); η_sys at T_AFT = 2903 K is 17.3 %, within 0.3 % with dry-air gas constants.
    assert!((v["eta_pe"].as_f64().unwrap() - 0.4208).abs() < 1e-4);
    assert!((v["volume_ratio"].as_f64().unwrap() - 0.04454).abs() < 1e-4);
    assert!((v["eta_sys"].as_f64().unwrap() - 0.173).abs() < 0.003);
}

#[test]
fn analyze_reservoir_reproduces_the_published_shot() {
    // models.md §10: 2.48337 J with γ = 1.4 and P_atm = 101.0 kPa; η_total 5.103 %.
    let o = bin()
        .args([
            "analyze",
            "reservoir",
            "--volume",
            "186.6 mL",
            "--from",
            "222.75 kPa",
            "--to",
            "235 kPa",
            "--gamma",
            "1.4",
            "--patm",
            "101.0 kPa",
            "--fuel-mass",
            "1.05e-6 kg",
            "--lhv",
            "46.35 MJ/kg",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["energy_stored"].as_f64().unwrap() / 2.48337 - 1.0).abs() < 1e-5);
    assert!((v["eta_total"].as_f64().unwrap() - 0.05103).abs() < 1e-5);
}

#[test]
fn analyze_refuses_a_unit_that_does_not_fit() {
    let o = bin()
        .args(["analyze", "fpc", "--pe0", "3548 mm", "--ps", "653 kPa"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("--pe0") && text(&o).contains("expected a pressure"),
        "{}",
        text(&o)
    );
}

#[test]
fn performance_map_reproduces_the_7_mm_design_point() {
    let dir = tmp("pmap");
    let o = bin()
        .args(["analyze", "performance-map", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    // models.md §1: 30 W at 20 000 rpm with r = 10 and η_i = 0.244 needs a 6.95 mm bore
    assert!(text(&o).contains("6.95 mm"), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.join("performance_map.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("bore r=10 [m]"));
    assert!(dir.join("performance_map.png").exists());
}

#[test]
fn simulate_tian2009_reports_a_converged_300_hz_cycle() {
    let dir = tmp("tian");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "frequency_hz",
        "stroke",
        "compression_ratio_actual",
        "compression_ratio_geometric",
        "indicated_work",
        "indicated_power",
        "indicated_efficiency",
        "delivery_ratio",
        "fuel_retention",
        "simulated_time",
        "wall_time",
    ] {
        assert!(s[k].as_f64().is_some_and(f64::is_finite), "{k}");
    }
    assert!(
        s["air_power"]["tian"].as_f64().is_some()
            && s["overall_efficiency"]["riofrio_eq5"].as_f64().is_some()
    );
    assert_eq!(s["converged"], true);
    assert!(s["cycles"].as_u64().unwrap() > 5);
    assert!((s["frequency_hz"].as_f64().unwrap() / 300.0 - 1.0).abs() < 0.05);
    // the preset as it ships is the paper's engine: its figures are quoted beside the run's
    assert_eq!(s["paper"]["frequency_hz"], 300.0, "{s}");
    assert!(text(&o).contains("Hz (paper 300)"), "{}", text(&o));
    for f in [
        "cycles.csv",
        "timeseries.csv",
        "pressure_cycle.png",
        "pv_cylinder.svg",
        "reed.png",
        "cycles.png",
        "piston.png",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // no NaN among the values (a NaN would be written as an empty field)
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| !l.contains(",,") && !l.ends_with(',')));
}

/// The run's `restart.toml` is a scenario that continues it: `simulate` of it starts on the
/// limit cycle (converged from cycle 2), says so, and writes a restart of its own.
#[test]
fn simulate_of_a_runs_restart_toml_continues_its_limit_cycle() {
    let first = tmp("tian-restart-a");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--quiet", "--out"])
        .arg(&first)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let restart = first.join("restart.toml");
    let t = std::fs::read_to_string(&restart).unwrap();
    assert!(t.contains("[restart.state]") && t.contains("\"body.piston.position\""));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(first.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["restart"], "restart.toml");
    // a sweep or an optimisation of a field the restart does not use would run one engine in
    // every case: refused up front, naming the field and why, and nothing is written
    let refused = common::tmp_path("tian-restart-sweep");
    let _ = std::fs::remove_dir_all(&refused);
    for cmd in [
        &["sweep", "--vary", "piston.initial_position=5mm..6mm:3"][..],
        &[
            "optimize",
            "--objective",
            "indicated_power",
            "--maximize",
            "--vary",
            "compressor.initial_pressure=200kPa..400kPa",
        ][..],
    ] {
        let o = bin()
            .args(&cmd[..1])
            .arg(&restart)
            .args(&cmd[1..])
            .arg("--out")
            .arg(&refused)
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        let field = if cmd[0] == "sweep" {
            "--vary piston.initial_position: the scenario starts from its [restart] state, so its runs do not use this field (the piston starts at the state's body.piston.position)"
        } else {
            "--vary compressor.initial_pressure: the scenario starts from its [restart] state"
        };
        assert!(
            t.contains(field) && t.contains("every case would run the same engine"),
            "{t}"
        );
        assert!(!refused.exists(), "{t}");
    }
    let second = tmp("tian-restart-b");
    let o = bin()
        .arg("simulate")
        .arg(&restart)
        .arg("--out")
        .arg(&second)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("from its [restart] state"),
        "{}",
        text(&o)
    );
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(second.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(s2["converged_at"], 2, "{s2}");
    // the same limit cycle: within the convergence tolerance (1e-3) of the first run's
    let f = |v: &serde_json::Value| v["frequency_hz"].as_f64().unwrap();
    assert!((f(&s2) / f(&s) - 1.0).abs() < 1e-3);
    // a chain of restarts says where it began
    let chain = std::fs::read_to_string(second.join("restart.toml")).unwrap();
    assert!(
        chain.contains("itself started from a restart")
            && chain.contains("the first run of this chain")
            && chain.matches("ends cycle").count() == 2,
        "{chain}"
    );
}

#[test]
fn analyze_leakage_writes_the_trace_and_the_speed_sweep() {
    let dir = tmp("leak");
    let o = bin()
        .args(["analyze", "leakage", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("4900 rpm"), "{}", text(&o));
    for f in [
        "leakage_trace.csv",
        "leakage_trace_sealed.csv",
        "leakage_trace.png",
        "leakage_speed.csv",
        "leakage_speed.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // leakage lowers the actual ratio below the geometric one, more at low speed
    let csv = std::fs::read_to_string(dir.join("leakage_speed.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    assert!(
        first[2] < last[2] && last[2] < last[1],
        "{first:?} {last:?}"
    );
    // the sealed trace of the figure is in its own table, and peaks above the leaking one
    let peak = |file: &str, column: &str| {
        let csv = std::fs::read_to_string(dir.join(file)).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let i = head.iter().position(|h| *h == column).expect(column);
        lines
            .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap())
            .fold(0.0, f64::max)
    };
    assert!(
        peak("leakage_trace_sealed.csv", "pressure_sealed [Pa]")
            > peak("leakage_trace.csv", "pressure_with_leakage [Pa]")
    );
    let o = bin()
        .args(["analyze", "leakage", "--gap", "3 kPa", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("--gap") && text(&o).contains("expected a length"),
        "{}",
        text(&o)
    );
}

/// Rows of a CSV of numbers, and its header.
fn csv_table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn analyze_operating_range_writes_the_window() {
    // the leaky engine of the library test: a bounded window
    let (h, rows) = analyze_writes(
        "oprange",
        &[
            "operating-range",
            "--gap",
            "4 um",
            "--gap-bdc",
            "4 um",
            "--oil-sealing",
            "0",
            "--compression-ratio",
            "40",
            "--speed-min",
            "1000 rpm",
            "--speed-max",
            "100000 rpm",
        ],
        "viable (actual >= needed) from",
        "operating_range",
    );
    let ret = column(&h, "fuel_retention [-]");
    let ign = column(&h, "ignites [0/1]");
    assert!(rows.iter().all(|r| r[ret] > 0.0 && r[ret] <= 1.0));
    // the fitted n-dodecane charge ignites easily at low speed; at 100 000 rpm it needs a
    // ratio of 57 against this engine's 31 (docs/speed-analyses.md; with a 7 µm gap it ignites
    // nowhere)
    assert_eq!(rows[rows.len() - 1][ign], 0.0);
    assert!(rows.iter().any(|r| r[ign] == 1.0));
    // a fuel it does not know is refused, listing the ones it does
    let o = bin()
        .args(["analyze", "operating-range", "--fuel", "propane", "--out"])
        .arg(tmp("oprange-fuel"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("n-heptane"), "{}", text(&o));
}

#[test]
fn analyze_speed_commands_refuse_bad_options_by_name() {
    let dir = tmp("badspeed");
    for (args, needle) in [
        (
            vec!["operating-range", "--bore=-7 mm"],
            "--bore = -7 mm: must be greater than zero",
        ),
        (
            vec![
                "operating-range",
                "--speed-min",
                "50000 rpm",
                "--speed-max",
                "5000 rpm",
            ],
            "--speed-max = 5000 rpm: must be above --speed-min",
        ),
        (
            vec!["operating-range", "--oil-sealing", "2"],
            "--oil-sealing = 2",
        ),
        (vec!["reed-valve", "--bdc", "12 mm"], "--bdc = 12 mm"),
        // a bare --tdc is metres: refused by its own name, with the unit it was meant in
        (
            vec!["reed-valve", "--tdc", "0.09", "--bdc", "8 mm"],
            "--tdc = 0.09: must lie between the head and the exhaust port's edge (5.3 mm), or the charge is never trapped (a bare number is read in metres: write \"0.09 mm\")",
        ),
        (
            vec!["speed-map", "--tdc", "0.09 mm", "--bdc", "8"],
            "--bdc = 8: must lie above --tdc (90 µm) and within the piston's travel (9 mm) (a bare number is read in metres: write \"8 mm\")",
        ),
        (vec!["speed-map", "--points", "1"], "--points = 1"),
        // a speed beyond the limit is told the limit, not the other end's default (a
        // crank-driven command's: its runs' nominal frequency)
        (
            vec!["reed-valve", "--speed-min", "600000 rpm"],
            "--speed-min = 600000 rpm: must lie between 600 rpm and 300000 rpm",
        ),
        (
            vec!["operating-range", "--speed-min", "600000 rpm"],
            "--speed-min = 600000 rpm: must be at most 500000 rpm",
        ),
    ] {
        let o = bin()
            .arg("analyze")
            .args(&args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
    }
}

/// Run `analyze <args> --out dir`, check it succeeded, printed `says` and wrote
/// `<stem>.csv/.png/.svg`; return the CSV.
fn analyze_writes(
    tag: &str,
    args: &[&str],
    says: &str,
    stem: &str,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let (o, dir) = analyze_out(tag, args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains(says), "{}", text(&o));
    for ext in ["csv", "png", "svg"] {
        assert!(dir.join(format!("{stem}.{ext}")).exists(), "{stem}.{ext}");
    }
    csv_table(&dir.join(format!("{stem}.csv")))
}

#[test]
fn analyze_reed_valve_writes_delivery_over_speed() {
    let (h, rows) = analyze_writes(
        "reed",
        &["reed-valve", "--points", "5"],
        "delivery ratio x rpm peaks at",
        "reed_valve",
    );
    let (ir, idx, dr) = (
        column(&h, "intake_ratio [-]"),
        column(&h, "intake_ratio_x_rpm [rpm]"),
        column(&h, "delivery_ratio_transfer [-]"),
    );
    let rpm = column(&h, "speed [rpm]");
    // 5 000 to 80 000 rpm: the reed lags, the delivery ratio falls
    assert!(rows[rows.len() - 1][ir] < rows[0][ir], "{rows:?}");
    for r in &rows {
        // Fig. 11's index is the reed's ratio times the speed; the transfer port's ratio also
        // carries the gas leaked into the crankcase, so it is the larger (0.80 against 0.69
        // at 5 000 rpm)
        assert!((r[idx] - r[ir] * r[rpm]).abs() < 1e-9 * r[idx], "{r:?}");
        assert!(r[dr] > r[ir], "{r:?}");
    }
}

/// Where the speed map's power density peaks at the last speed that fires, the console says
/// it is the ignition band's edge (the default grid: 22 273 rpm fires, 30 909 does not), not an
/// optimum to set beside the paper's; and a cycle that did not ignite has no efficiency in the
/// table (its negative work over the fuel carried through read −0.12).
#[test]
fn the_speed_maps_peak_at_the_ignition_bands_edge_is_named_so() {
    let (h, rows) = analyze_writes(
        "speedmap-edge",
        &["speed-map"],
        "the peak is the edge of the ignition band",
        "speed_map",
    );
    let (ign, eff) = (
        column(&h, "ignited [0/1]"),
        column(&h, "indicated_efficiency [-]"),
    );
    for r in &rows {
        if r[ign] == 0.0 {
            assert!(r[eff].is_nan(), "{r:?}");
        }
    }
    assert!(rows.iter().any(|r| r[ign] == 0.0), "{rows:?}");
}

#[test]
fn analyze_speed_map_writes_power_density_and_efficiency() {
    let (h, rows) = analyze_writes(
        "speedmap",
        &[
            "speed-map",
            "--points",
            "4",
            "--speed-min",
            "15000 rpm",
            "--speed-max",
            "30000 rpm",
        ],
        "power density peaks at",
        "speed_map",
    );
    let res = column(&h, "energy_residual [-]");
    let pd = column(&h, "power_density [W/cm^3]");
    assert!(rows.iter().all(|r| r[res] < 1e-5), "{rows:?}");
    assert!(rows.iter().any(|r| r[pd] > 0.0), "{rows:?}");
}

/// `design hcci` (Tian's procedure) for a bore and speed other than the preset's: it finds a
/// spring, mass and compressor bore whose limit cycle converges at the target frequency within
/// the tolerance asked (2 %), with BDC past the transfer port and TDC clear of the head, and
/// writes the design and its converged run.
#[test]
fn design_hcci_meets_its_conditions_for_another_bore_and_speed() {
    let dir = tmp("design");
    let o = bin()
        .args([
            "design",
            "hcci",
            "--bore",
            "7.5 mm",
            "--frequency",
            "320 Hz",
            "--frequency-tolerance",
            "0.02",
            "--max-evals",
            "30",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("spring constant"), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimum/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["converged"], true);
    let f = s["frequency_hz"].as_f64().unwrap();
    assert!((f / 320.0 - 1.0).abs() <= 0.02 + 1e-9, "{f}");
    let design = std::fs::read_to_string(dir.join("optimum.toml")).unwrap();
    let freepiston::Scenario::Hcci(d) = freepiston::Scenario::from_toml(&design).unwrap() else {
        panic!("the design is an HCCI scenario")
    };
    assert!((d.piston.bore.si - 7.5e-3).abs() < 1e-12);
    // its description is the optimum's, quoting the base's as the base's (the preset's "5 g,
    // 1800 N/m" would not be this design's)
    assert!(
        d.description.starts_with(
            "the optimum of `freepiston optimize` (maximize overall_efficiency.tian of "
        ) && d.description.contains("piston.mass = ")
            && d.description
                .contains("; the base: design hcci: 7.50 mm bore, target 320 Hz"),
        "{}",
        d.description
    );
    let x_bdc = s["x_bdc"].as_f64().unwrap();
    assert!(x_bdc > d.cylinder.transfer_port.open_position.si, "{x_bdc}");
    assert!(x_bdc < d.piston.travel.si);
    assert!(s["x_tdc"].as_f64().unwrap() > 0.0);
    assert!(dir.join("history.csv").exists() && dir.join("base.toml").exists());
}

/// A design whose neighbour fails to start (the paper's case, 7 mm, 300 Hz, 400 kPa: its
/// optimum stalls with the piston 1 % lighter or the spring 1 % softer; docs/design.md) is
/// warned about with a sweep over a field that fails.
#[test]
fn design_hcci_suggests_a_sweep_over_the_failing_field() {
    let dir = tmp("design-margin");
    let o = bin()
        .args(["design", "hcci", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // (which neighbour fails depends on where the search ends, which moves with the last bits
    // of the metrics; the check is that the sweep offered is over a field that fails)
    let warning = t
        .lines()
        .find(|l| l.contains("sits next to a start-up failure"))
        .unwrap_or_else(|| panic!("no start-up warning: {t}"));
    let failing: Vec<(&str, &str)> = [
        ("spring constant 1 % softer", "--vary spring.stiffness="),
        ("spring constant 1 % stiffer", "--vary spring.stiffness="),
        ("piston mass 1 % heavier", "--vary piston.mass="),
        ("piston mass 1 % lighter", "--vary piston.mass="),
    ]
    .into_iter()
    .filter(|(said, _)| warning.contains(said))
    .collect();
    assert!(!failing.is_empty(), "{warning}");
    assert!(
        failing.iter().any(|(_, sweep)| t.contains(sweep)),
        "the sweep offered is not over a failing field: {t}"
    );
    assert!(t.contains(":11 --out DIR"), "{t}");
}

/// `design hcci` refuses what it cannot do, naming the option and what is allowed.
#[test]
fn design_hcci_refuses_bad_input() {
    let dir = tmp("design-bad");
    for (args, want) in [
        (
            vec!["--bore=-3mm"],
            "--bore = -3mm: must lie between 2 mm and 30 mm",
        ),
        (
            vec!["--frequency", "5 kHz"],
            "--frequency = 5 kHz: must lie between 20 Hz and 2000 Hz",
        ),
        (
            vec!["--fuel", "kerosine"],
            "--fuel = kerosine: must be n-dodecane",
        ),
        (vec!["--fuel", "n-heptane"], "give --ignition FILE"),
        (
            vec!["--delivery-pressure", "90 kPa"],
            "--delivery-pressure = 90 kPa: must lie between 110 kPa and 5000 kPa",
        ),
    ] {
        let o = bin()
            .args(["design", "hcci", "--out"])
            .arg(&dir)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(want), "{args:?}: {}", text(&o));
    }
    // a base design the procedure cannot scale, or a bad one, is refused by its file's name
    // and its field, before any file is written
    for (tag, from, to, want) in [
        (
            "k0",
            "stiffness = \"1800 N/m\"",
            "stiffness = \"0 N/m\"",
            "`spring.stiffness` = 0 N/m: the design procedure",
        ),
        (
            "m-",
            "mass = \"5 g\"",
            "mass = \"-5 g\"",
            "`piston.mass` = -5 g",
        ),
    ] {
        let base = dir.join(format!("{tag}.toml"));
        std::fs::write(&base, preset_text("tian2009").replacen(from, to, 1)).unwrap();
        let out = dir.join(format!("{tag}-out"));
        let o = bin()
            .args(["design", "hcci"])
            .arg(&base)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{tag}: {}", text(&o));
        assert!(text(&o).contains(want), "{tag}: {}", text(&o));
        assert!(
            text(&o).contains(&format!("{tag}.toml:")),
            "{tag}: {}",
            text(&o)
        );
        assert!(!out.join("base.toml").exists(), "{tag}: a file was written");
    }
}

/// An engine that stalls before its first complete cycle (a 500 g piston never gets back to
/// the ports) is reported as stalled, with its summary and the plots that can be drawn; it is
/// not an error of the report. It exits 1, as a sweep counts it failed: the engine has no
/// operating point.
#[test]
fn an_hcci_engine_that_stalls_in_its_first_cycle_is_reported() {
    let (code, out) = simulate_edited_preset(
        "tian2009",
        "stall-first",
        "mass = \"5 g\"",
        "mass = \"500 g\"",
    );
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("status stalled"), "{out}");
    assert!(
        out.contains("error: the engine did not reach a limit cycle: stalled at cycle 1"),
        "{out}"
    );
    // no cycle was completed, so the per-cycle metrics are unknown (null), not zero
    let dir = tmp_path("stall-first");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["status"], "stalled");
    assert!(
        s["frequency_hz"].is_null() && s["indicated_power"].is_null(),
        "{s}"
    );
    // cycles.csv is still written, as its header alone, so a script finds its columns
    let csv = std::fs::read_to_string(dir.join("out/cycles.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1, "{csv}");
    assert!(csv.starts_with("cycle,t_start [s],frequency [Hz]"), "{csv}");
    assert!(
        out.contains("cycles.csv (no cycle completed: its header only)"),
        "{out}"
    );
    // an edited copy keeps the preset's name but is not the paper's engine: no paper figures
    assert!(s["paper"].is_null(), "{s}");
    assert!(out.contains("differs from the preset tian2009"), "{out}");
}

/// Scenario values that make no physical sense for the HCCI engine are refused by name.
#[test]
fn hcci_scenario_refuses_a_reservoir_below_ambient_and_a_non_positive_end_time() {
    for (from, to, want) in [
        (
            "model = \"held\"\npressure = \"400 kPa\"",
            "model = \"held\"\npressure = \"10 kPa\"",
            "reservoir.pressure",
        ),
        (
            "end_time = \"1 s\"",
            "end_time = \"0 s\"",
            "simulation.end_time",
        ),
    ] {
        let (code, out) = simulate_edited_preset("tian2009", "hcci-bad", from, to);
        assert_eq!(code, 2, "{to}: {out}");
        assert!(out.contains(want), "{to}: {out}");
    }
}

/// A shot meant to run to the end of its stroke that `simulation.end_time` cuts off first is
/// reported with a warning (console and `summary.json`), since its metrics are of a partial
/// shot; the preset's full shot has none.
#[test]
fn a_shot_cut_off_by_the_end_time_is_warned_about() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "cut-short",
        "end_time = \"100 ms\"",
        "end_time = \"1 ms\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: shot 1 was cut off by simulation.end_time = 1 ms"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("cut-short").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["warnings"].as_array().map(Vec::len), Some(1), "{s}");
    assert_eq!(s["end_reason"], "end-time");
    // nothing delivered yet: Eq. 8's eta_invest is undefined (null, "–"), not 0, and so is
    // eta_sys = eta_total · eta_invest; full expansion was not reached, so it has no time or
    // kinetic energy (not the cut-off's)
    assert!(s["eta_invest"].is_null(), "{s}");
    assert!(s["eta_sys"].is_null(), "{s}");
    assert!(out.contains("eta_invest –  eta_sys –"), "{out}");
    // nor are the others measured: they would be of the first millimetres of the stroke (the
    // 0 % and 0.8 % of the expansion so far), and so would W_e and V/V0 (null, "–")
    for k in [
        "eta_ke",
        "eta_pe",
        "eta_total",
        "expansion_work",
        "expansion_ratio",
    ] {
        assert!(s[k].is_null(), "{k}: {s}");
    }
    assert!(
        out.contains("eta_ke –  eta_pe –  eta_total –  eta_invest –  eta_sys –")
            && out.contains("W_e –"),
        "{out}"
    );
    assert!(
        out.contains("its efficiencies are not measured (null), nor its expansion work; raise simulation.end_time"),
        "{out}"
    );
    assert_eq!(s["full_expansion_reached"], false);
    assert!(s["full_expansion_time"].is_null(), "{s}");
    assert!(s["kinetic_energy_at_full_expansion"].is_null(), "{s}");
    assert!(
        out.contains("full expansion not reached") && out.contains("t = –"),
        "{out}"
    );
    let (code, out) = simulate_edited_preset("riofrio-barth", "not-cut", "x", "x");
    assert_eq!(code, 0, "{out}");
    assert!(!out.contains("warning"), "{out}");
}

/// Efficiencies the definitions allow outside [0, 1] are flagged with their reason: a burned
/// start at the preset's P_e0 and T with almost no fuel gives eta_ke far above 1 (the given
/// state holds energy the fuel did not supply), and a shot that delivers less air than its
/// charge consumed a negative eta_invest.
#[test]
fn efficiencies_outside_zero_to_one_are_flagged_with_their_reason() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "lean-burned",
        "equivalence_ratio = 1.0",
        "equivalence_ratio = 0.01",
    );
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("warning: eta_ke = "), "{out}");
    assert!(out.contains("energy the charge's fuel"), "{out}");
    assert!(out.contains("warning: eta_invest = -"), "{out}");
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("lean-burned").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(s["eta_ke"].as_f64().unwrap() > 1.0);
    // the shot's three, and the closed forms' of the same charge (their eta_ke from the given
    // state is as far above 100 %), each of which is named
    let w: Vec<&str> = s["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .collect();
    let (closed, shot): (Vec<&str>, Vec<&str>) =
        w.iter().partition(|w| w.starts_with("closed-form "));
    assert_eq!(shot.len(), 3, "{w:?}");
    assert!(
        closed
            .iter()
            .any(|w| w.starts_with("closed-form eta_ke (Eq. 2) = ")),
        "{w:?}"
    );
}

/// Closed-form efficiencies outside [0, 1] are warned of as the shot's are, each with its value
/// and why, under the closed forms' line and in `warnings` (they printed eta_ke 4965.12 %,
/// eta_invest −415.18 % and eta_sys −11746.99 % without a word): the prototype's charge at
/// φ = 1e-4 (its fuel supplies 296 J per kilogram of charge, its 230 kPa expansion does
/// 14.7 kJ/kg), and the design burned to 110 kPa (its expansion, 2.2 kJ per kilogram of
/// charge, pumps 0.011 kg of air where the charge holds 0.94 kg). The figures are the closed
/// forms' own (printed to 0.01 %), the same on every machine.
#[test]
fn closed_form_efficiencies_outside_zero_to_one_are_warned_of() {
    let (code, out) = simulate_preset_edits(
        "riofrio-barth-experiment",
        "cf-lean",
        &[
            ("equivalence_ratio = 1.0", "equivalence_ratio = 1e-4"),
            (
                "initial_pressure = \"eq20\"",
                "initial_pressure = \"229.8 kPa\"",
            ),
        ],
    );
    assert_eq!(code, 0, "{out}");
    for w in [
        "    warning: closed-form eta_ke (Eq. 2) = 4965.12 %, above 100 %: Eq. 1's full expansion of the burned charge from P_e0 = 230.1 kPa at T_AFT = 299 K does 14677 J per kilogram of charge, more than the chemical energy its fuel supplies (e = 295.6 J/kg, Eq. 3)",
        "a charge too lean to do work",
        "    warning: closed-form eta_invest (Eq. 8) = -415.18 %, below 0 %: ",
        "    warning: closed-form eta_sys (Eq. 10, eta_ke · eta_pe · eta_invest) = -11746.99 %, below 0 %: with eta_invest below 0 %",
        "    warning: closed-form eta_conversion (eta_ke · eta_pe) = 2829.35 %, above 100 %",
    ] {
        assert!(out.contains(w), "{w}\n{out}");
    }
    // (under the closed forms' line, after the shot's own warnings)
    assert!(
        out.find("closed forms (Eqs") < out.find("warning: closed-form"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("cf-lean").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let closed = s["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w.as_str().is_some_and(|w| w.starts_with("closed-form ")))
        .count();
    assert_eq!(closed, 4, "{s}");
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "cf-low",
        &[
            (
                "initial_pressure = \"3548 kPa\"",
                "initial_pressure = \"110 kPa\"",
            ),
            (
                "initial_position = \"matched\"",
                "initial_position = \"2.467 mm\"",
            ),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: closed-form eta_invest (Eq. 8) = -8756.37 %, below 0 %: the expansion does 2236 J per kilogram of charge (Eq. 1, from P_e0 = 110 kPa) and pumping a kilogram of air to P_s = 653 kPa takes 210641 J (Eqs 4a/4b), so the compressor Eq. 9 matches to it pumps 0.01061 kg of air per kilogram of charge, less than the k = 0.9400 kg of air the charge holds")
            && out.contains("warning: closed-form eta_sys (Eq. 10, eta_ke · eta_pe · eta_invest) = -2.95 %")
            && !out.contains("closed-form eta_ke"),
        "{out}"
    );
}

/// An HCCI run that reaches its cycle limit before the cycle repeats says that the cycle it
/// reports is of the start-up, and names the limit to raise.
#[test]
fn an_hcci_run_stopped_by_its_cycle_limit_warns_that_it_reports_the_start_up() {
    let (code, out) = simulate_edited_preset(
        "tian2009",
        "cycle-limit",
        "max_cycles = 200",
        "max_cycles = 5",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("status cycle-limit; 5 cycles, converged false"),
        "{out}"
    );
    assert!(
        out.contains("warning: simulation.max_cycles was reached before the cycle repeated"),
        "{out}"
    );
}

/// Magnets stronger than anything the gas exerts hold the piston at its start for the whole
/// shot: the run says so, naming the hold force and the largest net gas force, rather than
/// advising a longer end_time. The gas force is the burned charge at the target pressure of
/// Eq. 20 on the combustion area, `(P_e0 − P_atm) A_e`: the piston is held, so the charge burns
/// at constant volume to the state Eq. 20 aims at (same gas model and flame temperature), to
/// within the integrator's tolerance (1e-3 is far above it).
#[test]
fn magnets_that_never_release_are_reported_with_both_forces() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth-experiment",
        "held",
        "hold_force = \"40 N\"",
        "hold_force = \"4000 N\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: shot 1: the piston never left its start: the magnets' hold force (magnets.hold_force = 4 kN) exceeds the largest net force the gas exerted on the piston (635.2 N)"),
        "{out}"
    );
    assert!(!out.contains("; raise simulation.end_time"), "{out}");
    // (a spark start: its charge, burned; the advice is a hold force below the gas's)
    assert!(
        out.contains("so the charge, burned, did no work and nothing was delivered; lower magnets.hold_force below 635.2 N"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("held").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let w = s["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{s}");
    assert!(w[0].as_str().unwrap().contains("never left its start"));
    let a_e = std::f64::consts::FRAC_PI_4 * 0.01905_f64.powi(2);
    let expected = (2.33e6 - 101_325.0) * a_e;
    let f = s["peak_gas_force"].as_f64().unwrap();
    assert!((f / expected - 1.0).abs() < 1e-3, "{f} N vs {expected} N");
    // no expansion work: Eq. 7 is undefined, and nothing was delivered
    assert!(s["eta_pe"].is_null() && s["eta_sys"].is_null(), "{s}");
    // a shot cut off before its charge had burned (spark at 1 ms) is not the magnets' fault
    let (code, out) = simulate_edited_preset(
        "riofrio-barth-experiment",
        "held-short",
        "end_time = \"300 ms\"",
        "end_time = \"1.2 ms\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("the piston had not left its start when simulation.end_time cut the shot off")
            && out.contains("raise simulation.end_time past the burn")
            && !out.contains("magnets.hold_force"),
        "{out}"
    );
    // repeated shots held alike: one warning for all of them
    let (code, out) = simulate_preset_edits(
        "riofrio-barth-experiment-run",
        "held-run",
        &[
            ("hold_force = \"40 N\"", "hold_force = \"800 N\""),
            ("shots = 150", "shots = 5"),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert_eq!(out.matches("warning:").count(), 1, "{out}");
    assert!(
        out.contains("warning: 5 of 5 shots, first shot 1: the piston never left its start"),
        "{out}"
    );
}

/// A burned start has no burn to wait for: magnets that hold it are named as the cause
/// (hold force above the peak gas force, `(P_e0 − P_atm) A_e` = 1.747 kN for the design),
/// not a `simulation.end_time` before "0 % of the fuel burned".
#[test]
fn magnets_holding_a_burned_start_are_named_not_the_end_time() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "held-burned",
        "hold_force = \"20 N\"",
        "hold_force = \"5 kN\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: shot 1: the piston never left its start: the magnets' hold force (magnets.hold_force = 5 kN) exceeds the largest net force the gas exerted on the piston (1.747 kN)"),
        "{out}"
    );
    assert!(
        !out.contains("% of the fuel burned") && !out.contains("raise simulation.end_time past"),
        "{out}"
    );
}

/// A compressor whose compression ratio cannot reach the delivery pressure says so (console
/// and summary.json): 50 mL of dead volume behind 28.85 mL swept compresses to at most
/// 191.6 kPa (ratio 1.577), and 653 kPa needs 3.805; the shot that delivers nothing says why.
/// A start too weak to compress to the delivery pressure is named as the cause instead.
#[test]
fn a_compressor_that_cannot_deliver_is_warned_of() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "no-delivery",
        "dead_volume = \"0.1 mL\"",
        "dead_volume = \"50 mL\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: the compressor cannot reach the delivery pressure (653.0 kPa): its compression ratio (V_swept + V_dead)/V_dead = (28.85 mL + 50 mL)/50 mL = 1.577 compresses the air isentropically to at most 191.6 kPa, and 653.0 kPa needs a ratio of 3.805"),
        "{out}"
    );
    assert!(
        out.contains("warning: shot 1 delivered 0.0000 mg of air, 0.00 % of the")
            && out.contains("is at or above the highest pressure the compressor reaches by its compression ratio (191.6 kPa"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("no-delivery").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["warnings"].as_array().map(Vec::len), Some(2), "{s}");
    // a start too close to the head: the piston turns back before the compressor reaches Ps
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "weak-start",
        "initial_position = \"matched\"",
        "initial_position = \"0.8 mm\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: shot 1 delivered 0.0000 mg of air")
            && out.contains("the piston turned back at 67.5 % of its travel with the compressor at only 481.2 kPa (the reservoir at 653.0 kPa)")
            && !out.contains("cannot reach the delivery pressure"),
        "{out}"
    );
    // the design itself warns of neither
    let (code, out) =
        simulate_edited_preset("riofrio-barth", "delivers", "rtol = 1e-9", "rtol = 1e-9");
    assert_eq!(code, 0, "{out}");
    assert!(!out.contains("warning:"), "{out}");
}

/// The closed forms' line names its assumptions (Eq. 9 match, full expansion) and says when the
/// shot breaks them: with `compressor.area = 20 cm^2` the matched start needs a volume ratio
/// of 17.26 the stroke cannot give (6.16), and the piston turns back at 90.4 % of the travel.
/// The design itself (matched, fully expanded) breaks none.
#[test]
fn the_closed_forms_name_their_assumptions_and_a_shot_that_breaks_them() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "cf-area",
        "area = \"2.85 cm^2\"",
        "area = \"20 cm^2\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("closed forms (Eqs 2, 7, 8, 10; they assume the Eq. 9 match and full expansion): eta_ke 48.25 %")
            && out.contains("(this shot breaks those assumptions: it never reached full expansion (V/V0 = 6.16; full expansion needs 17.26); it turned back at 90.4 % of the travel (not matched)"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("cf-area").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        s["closed_form"]["violated_by_shot"]
            .as_array()
            .map(Vec::len),
        Some(2),
        "{s}"
    );
    // a shot the end time cut off (a 10 t piston at 0.8 % of its stroke after 100 ms) or the
    // solver's failure stopped short of the head did not turn back there: said as it happened
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "cf-cut",
        "mass = \"250 g\"",
        "mass = \"10000 kg\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("it was cut off by simulation.end_time = 100 ms at 0.8 % of the travel, before its stroke ended (raise simulation.end_time)")
            && !out.contains("turned back"),
        "{out}"
    );
    let (code, out) = simulate_edited_preset(
        "riofrio-barth",
        "cf-failed",
        "rtol = 1e-9",
        "rtol = 1e-9\nmax_steps = 10",
    );
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("the solver failed at 0.3 % of the travel, before its stroke ended (ODE solver stopped at t = ")
            && out.contains("it reached its limit of 10 integration steps")
            && !out.contains("turned back"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("cf-failed").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(
        s["closed_form"]["violated_by_shot"][1]
            .as_str()
            .is_some_and(|v| v.starts_with("the solver failed at 0.3 %")),
        "{s}"
    );
    let (code, out) =
        simulate_edited_preset("riofrio-barth", "cf-design", "rtol = 1e-9", "rtol = 1e-9");
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("they assume the Eq. 9 match and full expansion")
            && !out.contains("breaks those assumptions"),
        "{out}"
    );
    // a finite reservoir's Ps is printed with where it comes from
    let (code, out) = simulate_edited_preset(
        "riofrio-barth-experiment",
        "cf-finite",
        "rtol = 1e-9",
        "rtol = 1e-9",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains(
            "Ps = 228.6 kPa, the mean of the first shot's start and cooled reservoir pressures"
        ) && out.contains("it struck the compressor head at 4.10 m/s"),
        "{out}"
    );
}

/// The prototype's largest loss is its end-stop impact: the console prints the arrival speed
/// and the loss in J and as a share of the fuel energy. With restitution 0 the stop takes all
/// the kinetic energy of arrival, so `impact_loss = ½ M v²` (exact bookkeeping: 1e-9). Its
/// expansion never reaches the atmosphere, so the full-expansion time and kinetic energy are
/// null.
#[test]
fn the_prototypes_end_stop_impact_is_printed() {
    let dir = tmp("impact");
    let o = bin()
        .args(["simulate", "--preset", "riofrio-barth-experiment", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let v = s["arrival_speed"].as_f64().unwrap();
    let loss = s["energy_audit"]["impact_loss"].as_f64().unwrap();
    let fuel = s["fuel_energy"].as_f64().unwrap();
    assert!(
        (loss / (0.5 * 1.82 * v * v) - 1.0).abs() < 1e-9,
        "{loss} J at {v} m/s"
    );
    let line = format!(
        "end stop: arrived at {v:.2} m/s and was caught and held there (latch); impact loss {loss:.2} J ({:.1} % of the fuel energy)",
        loss / fuel * 100.0
    );
    assert!(t.contains(&line), "no `{line}` in {t}");
    assert!(loss / fuel > 0.25, "the largest loss: {loss} J of {fuel} J");
    assert_eq!(s["full_expansion_reached"], false);
    assert!(s["full_expansion_time"].is_null() && s["kinetic_energy_at_full_expansion"].is_null());
}

/// The closed forms take T_AFT as the burned charge's temperature at the start of expansion:
/// with a burned start at a given temperature they use it (and say so), so Eq. 2 agrees with
/// the simulation as it does from the flame temperature. (The work-equivalent γ_e makes Eq. 1
/// the gas model's work, and m_e0 = P_e0 V_e0/(R_e T) is the same charge; what is left is the
/// integration and the breathe-in near full expansion, well inside 2e-3.)
#[test]
fn the_closed_forms_use_a_given_start_temperature() {
    let (code, out) = simulate_edited(
        "t-aft",
        "initial_temperature = \"flame\"",
        "initial_temperature = \"1500 K\"",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains(
            "closed forms (Eqs 2, 7, 8, 10, T_AFT = 1500 K from combustion.initial_temperature; they assume"
        ),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("t-aft").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let cf = &s["closed_form"];
    assert_eq!(cf["inputs"]["t_aft"], 1500.0);
    assert_eq!(
        cf["inputs"]["t_aft_source"],
        "combustion.initial_temperature"
    );
    let (sim, closed) = (
        s["eta_ke"].as_f64().unwrap(),
        cf["eta_ke"].as_f64().unwrap(),
    );
    assert!((sim / closed - 1.0).abs() < 2e-3, "{sim} vs {closed}");
}

/// Bad input found while the model is built (an unknown or malformed air, a matched start
/// without a compressor, a pressure typo) is refused before the output folder is made or
/// "running ..." is printed; a folder that existed is left as it was.
#[test]
fn bad_input_leaves_no_output_folder() {
    for (tag, from, to) in [
        (
            "air-species",
            "air = \"dry-air\"",
            "air = \"N2:0.79, XE:0.21\"",
        ),
        ("air-malformed", "air = \"dry-air\"", "air = \"N2 0.79\""),
        ("air-sum", "air = \"dry-air\"", "air = \"N2:0.79, O2:0.20\""),
        (
            "no-compressor",
            "[compressor]\n",
            "[compressor]\nenabled = false\n",
        ),
        (
            "mpa",
            "initial_pressure = \"3548 kPa\"",
            "initial_pressure = \"3548 MPa\"",
        ),
    ] {
        let (code, out) = simulate_edited(tag, from, to);
        assert_eq!(code, 2, "{tag}: {out}");
        assert!(!out.contains("running"), "{tag}: {out}");
        assert!(
            !tmp_path(tag).join("out").exists(),
            "{tag}: a folder was left"
        );
    }
    // a folder that was there stays, with its files
    let dir = tmp("kept");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::fs::write(dir.join("out/notes.txt"), "mine").unwrap();
    let file = dir.join("s.toml");
    let bad = preset_text("riofrio-barth").replacen("air = \"dry-air\"", "air = \"XE:1\"", 1);
    std::fs::write(&file, bad).unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("out/notes.txt")).unwrap(),
        "mine"
    );
}

/// With repeated shots whose end reason changes (the prototype's run: caught at the head at
/// first, pushed back off it once the reservoir is high), the console says which shots ended
/// how and what the two reasons mean.
#[test]
fn a_change_of_end_reason_over_the_shots_is_explained() {
    let (code, out) = simulate_edited_preset(
        "riofrio-barth-experiment-run",
        "end-reasons",
        "shots = 150",
        "shots = 60",
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("end reasons: shots 1–27 end (latch), shots 28–60 end (impact) (end (latch): caught and held at the compressor head; end (impact): not held there"),
        "{out}"
    );
    // the edited copy still carries the preset's name and description, and says so
    assert!(
        out.contains(
            "(this scenario differs from the preset riofrio-barth-experiment-run; its name and \
             description are the preset's, and the description, which gives the preset's \
             values, is left out here)"
        ),
        "{out}"
    );
    // a warning about the shots as a whole reads after the run's totals, not among shot 1's
    // lines, and says how many shots and which first
    let warning = out
        .find("warning: eta_invest below 0 % in 9 of 60 shots, first in shot 52 (")
        .expect(&out);
    assert!(
        out.find("60 shots: reservoir").expect(&out) < warning,
        "{out}"
    );
    // the tables say it too: each shot's end reason, and each event's value with its unit
    let dir = tmp_path("end-reasons").join("out");
    let shots = std::fs::read_to_string(dir.join("shots.csv")).unwrap();
    let header: Vec<&str> = shots.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "end_reason")
        .expect(&shots);
    let reason = |shot: usize| {
        shots
            .lines()
            .nth(shot)
            .unwrap()
            .split(',')
            .nth(col)
            .unwrap()
    };
    assert_eq!((reason(27), reason(28)), ("end (latch)", "end (impact)"));
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    assert!(
        events.starts_with("time [s],element,kind,value,unit\n"),
        "{events}"
    );
    assert!(
        events
            .lines()
            .any(|l| l.contains(",latch,") && l.ends_with(",m/s")),
        "{events}"
    );
    assert!(
        events
            .lines()
            .any(|l| l.contains(",ignition,") && l.ends_with(",kg")),
        "{events}"
    );
    // a release carries no value: an empty cell and no unit
    assert!(events.contains(",release,,\n"), "{events}");
}

/// `simulation.max_steps` bounds an HCCI run: one that uses its steps up ends as failed, with
/// its results written and the limit named. (A spring a billion times too stiff, a bare
/// `1.8e12`, made this test's fast motion once; `spring.stiffness` is now refused above
/// 10 MN/m, with the range, before anything runs.)
#[test]
fn an_hcci_run_that_uses_up_its_steps_ends_failed_with_its_results() {
    let (code, out) = simulate_preset_edits(
        "tian2009",
        "step-limit",
        &[("max_cycles = 200", "max_cycles = 200\nmax_steps = 2000")],
    );
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("status failed"), "{out}");
    assert!(
        out.contains("limit of 2000 integration steps; raise simulation.max_steps (now 2000)"),
        "{out}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp_path("step-limit").join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["status"], "failed");
    assert_eq!(s["steps"], 2000);
    let (code, out) = simulate_preset_edits(
        "tian2009",
        "stiffness-typo",
        &[("stiffness = \"1800 N/m\"", "stiffness = 1.8e12")],
    );
    assert_eq!(code, 2, "{out}");
    assert!(
        out.contains("`spring.stiffness` = 1.8 TN/m: must lie between 0 N/m and 10 MN/m"),
        "{out}"
    );
    assert!(!tmp_path("stiffness-typo").join("out").exists());
}

/// A sound design whose `simulation.max_steps` is simply too low for the run's length is told
/// so first, with the steps it used a millisecond and a cycle, what the run's length would
/// take at that rate and the setting to raise; the design's possible faults (a motion too fast
/// to follow) come only after.
#[test]
fn a_step_limit_too_low_for_the_run_is_said_before_the_design_hint() {
    let (code, out) = simulate_preset_edits(
        "tian2009",
        "step-limit-low",
        &[("max_cycles = 200", "max_cycles = 200\nmax_steps = 1000")],
    );
    assert_eq!(code, 1, "{out}");
    // (the numbers are this run's: 34.44 ms, 29 steps a millisecond, 95 a cycle at 305.3 Hz,
    // 19000 steps for 200 cycles)
    let low = out
        .find("it used its 1000 steps (simulation.max_steps) in ")
        .unwrap_or_else(|| panic!("{out}"));
    let line = out[low..].lines().next().unwrap_or_default();
    for part in [
        " steps a millisecond, about ",
        " a cycle at ",
        " Hz. The limit may simply be too low for the run's length: at this rate its at most \
         200 cycles (simulation.max_cycles) take some ",
        " steps; raise simulation.max_steps",
    ] {
        assert!(line.contains(part), "{part:?} in {line}");
    }
    let design = out
        .find("a stiffness, mass or volume far from the engine's")
        .unwrap_or_else(|| panic!("{out}"));
    assert!(low < design, "{out}");
}

/// A preset run with the command line's own settings (`--shots`) is still the preset; a copy
/// with its own description is told it kept only the preset's name.
#[test]
fn the_edited_copy_note_is_only_for_edited_copies_and_says_what_they_kept() {
    let dir = tmp("shots-preset");
    let o = bin()
        .args([
            "simulate",
            "--preset",
            "riofrio-barth-experiment-run",
            "--shots",
            "2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        !text(&o).contains("differs from the preset"),
        "{}",
        text(&o)
    );
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "own-description",
        &[
            ("mass = \"250 g\"", "mass = \"260 g\""),
            ("description = \"", "description = \"mine; "),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains(
            "(this scenario differs from the preset riofrio-barth; its name is the preset's)"
        ),
        "{out}"
    );
    // a copy that kept the preset's description is shown without it: it states the preset's
    // values (M = 250 g), which the copy changed
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "kept-description",
        &[("mass = \"250 g\"", "mass = \"260 g\"")],
    );
    assert_eq!(code, 0, "{out}");
    assert!(out.starts_with("riofrio-barth\n"), "{out}");
    assert!(!out.contains("M = 250 g"), "{out}");
    assert!(out.contains("is left out here)"), "{out}");
    // so is a renamed copy's: the name no longer says where the description came from
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "renamed-kept-description",
        &[
            ("mass = \"250 g\"", "mass = \"260 g\""),
            ("name = \"riofrio-barth\"", "name = \"big-bore\""),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert!(out.starts_with("big-bore\n"), "{out}");
    assert!(!out.contains("M = 250 g"), "{out}");
    assert!(
        out.contains(
            "(its description is the preset riofrio-barth's, which gives that preset's values, \
             and this scenario differs from riofrio-barth: left out here; give the scenario a \
             `description` of its own)"
        ),
        "{out}"
    );
    // a copy that is only renamed is the preset's design, and its description is right
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "renamed-only",
        &[("name = \"riofrio-barth\"", "name = \"mine\"")],
    );
    assert_eq!(code, 0, "{out}");
    assert!(out.starts_with("mine — Riofrio & Barth"), "{out}");
    assert!(!out.contains("its description is the preset"), "{out}");
}

/// `--whole-run` writes the HCCI engine's start-up too: the time series from t = 0 (by
/// default the last five cycles); a compressor scenario, whose shot is written whole, refuses
/// the option.
#[test]
fn whole_run_writes_the_start_up() {
    let dir = tmp("whole-run");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--whole-run", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("timeseries.csv (the whole run)"),
        "{}",
        text(&o)
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["timeseries_from"], 0.0);
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let first: f64 = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(first, 0.0);
    // every recorded step of the run, not only the limit cycle's
    assert!(
        csv.lines().count() > s["steps"].as_u64().unwrap() as usize,
        "{}",
        csv.lines().count()
    );
    let o = bin()
        .args([
            "simulate",
            "--preset",
            "riofrio-barth",
            "--whole-run",
            "--out",
        ])
        .arg(dir.join("fpc"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--whole-run applies to HCCI"),
        "{}",
        text(&o)
    );
}

/// A reservoir whose gas starts hotter than the ambient cools, in Eq. 5's reckoning, to below
/// the atmosphere: the shot then stores negative energy, and η_PE and η_total come out
/// negative. The run says why instead of printing them alone.
#[test]
fn negative_stored_energy_is_explained() {
    let (code, out) = simulate_preset_edits(
        "riofrio-barth-experiment",
        "hot-reservoir",
        &[
            ("pressure = \"222.75 kPa\"", "pressure = \"110 kPa\""),
            (
                "temperature = \"298.15 K\"\n\n[magnets]",
                "temperature = \"1500 K\"\n\n[magnets]",
            ),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("warning: eta_pe = -")
            && out.contains("the energy stored (Eq. 5) is negative"),
        "{out}"
    );
    assert!(out.contains("warning: eta_total = -"), "{out}");
}

/// A compressor switched off (a purely inertial load) or one without a delivery valve runs
/// to exit 0 with its plots: the held reservoir's "air delivered" plot, which has no flow to
/// draw then, is left out (it failed the run with "length mismatch … found 0" after the
/// simulation had succeeded).
#[test]
fn a_run_without_a_delivery_path_writes_its_plots_and_succeeds() {
    for (tag, edits) in [
        (
            "no-compressor",
            vec![
                ("[compressor]\n", "[compressor]\nenabled = false\n"),
                (
                    "initial_position = \"matched\"",
                    "initial_position = \"2.5 mm\"",
                ),
            ],
        ),
        (
            "no-delivery",
            vec![(
                "[compressor.delivery_valve]  # a generous valve: delivery at very nearly Ps\n",
                "[compressor.delivery_valve]\nenabled = false\n",
            )],
        ),
    ] {
        let (code, out) = simulate_preset_edits("riofrio-barth", tag, &edits);
        assert_eq!(code, 0, "{tag}: {out}");
        let dir = tmp_path(tag).join("out");
        for f in [
            "summary.json",
            "pressures.png",
            "pv_combustion.svg",
            "piston.png",
        ] {
            assert!(dir.join(f).exists(), "{tag}: {f}");
        }
        assert!(!dir.join("reservoir.png").exists(), "{tag}");
    }
}

/// A piston stopped by the atmosphere, not by the compressor, is told so: a 300 mm combustion
/// bore on the preset's 101.6 mm stroke over-expands its charge below ambient, the 30 mm²
/// breathe-in valve cannot refill it, and the atmosphere takes nearly all of the combustion
/// work (a reviewer's 24.8 mm compressor: 25.6 of 25.8 J, the compressor 0.18 J); the warning
/// said "the expansion work was too
/// small to compress the air … use a smaller compressor.area" (with the preset's compressor
/// area here: 15.1 of 15.2 J against 0.06 J).
#[test]
fn a_piston_the_atmosphere_stops_is_not_blamed_on_the_compressor() {
    let (code, out) = simulate_preset_edits(
        "riofrio-barth",
        "atmosphere-stops",
        &[
            ("area = \"5.07 cm^2\"", "bore = \"300 mm\""),
            ("pressure = \"653 kPa\"", "pressure = \"900 kPa\""),
        ],
    );
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("the atmosphere on the piston's other faces took 15.1")
            && out.contains("so the combustion chamber, over-expanded below ambient pressure, and not the compressor, stopped the piston")
            && out.contains("combustion.intake_valve"),
        "{out}"
    );
    assert!(!out.contains("smaller compressor.area"), "{out}");
}

/// A field the run does not use is accepted (switching back uses it again) and noted, so that
/// a value set there is not taken for one that acts: a burned start's spark time and burn
/// duration, an adiabatic cylinder's Annand coefficients. The runs are those without them.
#[test]
fn fields_the_run_does_not_use_are_noted() {
    let (code, t) = simulate_edited(
        "ignored-spark",
        "start = \"burned\"",
        "start = \"burned\"\nspark_time = \"5 ms\"\nburn_duration = \"5 ms\"",
    );
    assert_eq!(code, 0, "{t}");
    for f in ["combustion.spark_time", "combustion.burn_duration"] {
        assert!(
            t.contains(&format!(
                "note: `{f}` is given but not used: a burned start"
            )),
            "{f}: {t}"
        );
    }
    assert!(!t.contains("target_pressure"), "{t}");
    let (code, t) = simulate_edited_preset(
        "tian2009",
        "ignored-annand",
        "model = \"annand\"",
        "model = \"adiabatic\"",
    );
    assert!(code == 0 || code == 1, "{t}");
    for f in ["a", "b", "c_burning", "c_other"] {
        assert!(
            t.contains(&format!(
                "note: `cylinder.heat_transfer.{f}` is given but not used: the cylinder is adiabatic"
            )),
            "{f}: {t}"
        );
    }
    // the preset itself notes nothing
    let (code, t) = simulate_edited_preset("tian2009", "ignored-none", "", "");
    assert_eq!(code, 0, "{t}");
    assert!(!t.contains("is given but not used"), "{t}");
}
