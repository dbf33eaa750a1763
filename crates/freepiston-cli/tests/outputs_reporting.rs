//! What `simulate` and `design hcci` report: unknown values as unknown (empty CSV cells, JSON
//! null, "–" on the console), the run's totals for repeated shots, `design hcci`'s limits
//! checked before anything is written, and `--out`'s help.

use std::path::{Path, PathBuf};

mod common;
use common::{bin, preset_text, text, tmp};

/// The header and the rows of a CSV file, as text cells.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let t = std::fs::read_to_string(path).unwrap();
    let mut lines = t
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect());
    let header: Vec<String> = lines.next().unwrap();
    (header, lines.collect())
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h.starts_with(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// tian2009's last cycle is unfinished (no next TDC): its frequency and powers are empty
/// cells, while the cycles before it have them and its measured columns are filled.
#[test]
fn the_unfinished_last_cycle_has_empty_frequency_and_power_cells() {
    let out = tmp("missing-last");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = csv(&out.join("cycles.csv"));
    let last = rows.last().unwrap();
    let before = &rows[rows.len() - 2];
    for k in [
        "frequency",
        "indicated_power",
        "air_power_tian",
        "air_power_eq5",
    ] {
        assert_eq!(last[col(&h, k)], "", "{k}: {last:?}");
        let v: f64 = before[col(&h, k)].parse().unwrap();
        assert!(v > 0.0, "{k}: {before:?}");
    }
    for k in [
        "stroke",
        "indicated_work",
        "peak_pressure",
        "ignition_minus_tdc",
    ] {
        assert!(last[col(&h, k)].parse::<f64>().is_ok(), "{k}: {last:?}");
    }
    // the ignition timing is there exactly for the cycles that ignited
    for r in &rows {
        let ignited = r[col(&h, "ignited [0/1]")] == "1";
        assert_eq!(
            !r[col(&h, "ignition_minus_tdc")].is_empty(),
            ignited,
            "{r:?}"
        );
    }
}

/// `simulate` the tian2009 preset with `from` replaced by `to` into a fresh folder (`tag`),
/// which must succeed, or end with an engine that stopped running (exit 1 with its run written):
/// the folder (the run is in its `out/`), the console text and the summary.
fn simulate_edited(tag: &str, from: &str, to: &str) -> (PathBuf, String, serde_json::Value) {
    let dir = tmp(tag);
    let file = dir.join("edited.toml");
    let base = preset_text("tian2009");
    let edited = base.replacen(from, to, 1);
    assert_ne!(edited, base, "no `{from}` in the preset");
    std::fs::write(&file, edited).unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let t = text(&o);
    assert!(
        o.status.success()
            || (o.status.code() == Some(1) && t.contains("did not reach a limit cycle")),
        "{t}"
    );
    let s = serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
        .unwrap();
    (dir, t, s)
}

/// A run whose only cycle has no frequency (a 50 g piston stalls after it): the summary's
/// powers are null and the console prints "–", never "0.0 W" from an unknown frequency.
#[test]
fn powers_without_a_frequency_are_unknown_not_zero() {
    let (dir, t, s) = simulate_edited("missing-freq", "mass = \"5 g\"", "mass = \"50 g\"");
    assert!(s["frequency_hz"].is_null(), "{s}");
    assert!(s["indicated_power"].is_null(), "{s}");
    assert!(s["air_power"]["tian"].is_null() && s["air_power"]["riofrio_eq5"].is_null());
    assert!(s["indicated_work"].as_f64().is_some(), "{s}");
    assert!(t.contains("J/cycle = – W"), "{t}");
    assert!(t.contains("air power – W (Tian) / – W (Eq. 5)"), "{t}");
    assert!(!t.contains("= 0.0 W"), "{t}");
    let (h, rows) = csv(&dir.join("out/cycles.csv"));
    assert_eq!(rows[0][col(&h, "frequency")], "", "{rows:?}");
    assert_eq!(rows[0][col(&h, "indicated_power")], "", "{rows:?}");
}

/// An engine that stops in its first cycle (a charge too lean to ignite) completed no cycle:
/// every per-cycle metric of its summary is null, its audit and worst-cycle residual too, and
/// the console says so instead of printing a "worst cycle 0.0e0".
#[test]
fn an_engine_without_a_complete_cycle_reports_no_cycle_figures() {
    let (_, t, s) = simulate_edited(
        "no-cycle",
        "equivalence_ratio = 0.75",
        "equivalence_ratio = 0.2",
    );
    assert_eq!(s["cycles"], 0, "{s}");
    for k in [
        "frequency_hz",
        "stroke",
        "peak_pressure",
        "indicated_work",
        "delivery_ratio",
        "reported_cycle",
        "cycle_energy_residual",
    ] {
        assert!(s[k].is_null(), "{k}: {}", s[k]);
    }
    let audit = s["energy_audit"].as_object().unwrap();
    // (its balance block keeps its keys, each null)
    assert!(
        !audit.is_empty()
            && audit.values().all(|v| v.is_null()
                || v.as_object()
                    .is_some_and(|o| o.values().all(|x| x.is_null()))),
        "{audit:?}"
    );
    // the whole run's balances are measured
    assert!(s["mass_balance_residual"].as_f64().unwrap() < 1e-9);
    assert!(t.contains("worst cycle –"), "{t}");
    assert!(!t.contains("0.0e0"), "{t}");
}

/// The 150-shot preset prints the run's totals of simulated time, steps and evaluations
/// (the sums over shots.csv's shots), and labels the per-shot lines as the first shot's.
#[test]
fn repeated_shots_print_the_runs_totals() {
    let out = tmp("shots");
    let o = bin()
        .args([
            "simulate",
            "--preset",
            "riofrio-barth-experiment-run",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let shots = s["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 150);
    let sum = |k: &str| shots.iter().map(|x| x[k].as_u64().unwrap()).sum::<u64>();
    assert_eq!(s["run"]["steps"].as_u64(), Some(sum("steps")));
    assert_eq!(
        s["run"]["rhs_evaluations"].as_u64(),
        Some(sum("rhs_evaluations"))
    );
    assert!(sum("steps") > s["steps"].as_u64().unwrap());
    assert!(t.contains("shot 1 of 150:"), "{t}");
    assert!(
        t.contains(&format!(
            "({} steps, {} right-hand-side evaluations)",
            sum("steps"),
            sum("rhs_evaluations")
        )),
        "{t}"
    );
    assert!(t.contains("all 150 shots: energy balance residual"), "{t}");
    assert!(t.contains("shots.csv"), "{t}");
}

/// Repeated shots that did not finish (each sparked 1 ms before `simulation.end_time`, 7.5 %
/// of its fuel burned) report their efficiencies as unmeasured: null in summary.json (the
/// shots', and the run's `eta_total` derived from them), empty cells in shots.csv, "–" on the
/// console, never the 0 % of a partial shot; what they measured (the fuel energy, the stored
/// energy, the residuals) is kept. The preset's shots, which finish, have every cell.
#[test]
fn shots_that_did_not_finish_have_no_efficiencies() {
    let dir = tmp("late-shots");
    let file = dir.join("late.toml");
    let base = preset_text("riofrio-barth-experiment-run");
    let edited = base
        .replacen("spark_time = \"1 ms\"", "spark_time = \"299 ms\"", 1)
        .replacen("shots = 150", "shots = 3", 1);
    assert_eq!(edited.matches("299 ms").count(), 1, "{edited}");
    std::fs::write(&file, edited).unwrap();
    let out = dir.join("out");
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "eta_ke",
        "eta_pe",
        "eta_total",
        "eta_invest",
        "eta_sys",
        "expansion_work",
        "expansion_ratio",
    ] {
        assert!(s[k].is_null(), "{k}: {}", s[k]);
        for shot in s["shots"].as_array().unwrap() {
            assert!(shot[k].is_null(), "{k}: {shot}");
        }
    }
    assert!(s["run"]["eta_total"].is_null(), "{}", s["run"]);
    assert!(
        s["run"]["fuel_energy"].as_f64().unwrap() > 140.0,
        "{}",
        s["run"]
    );
    assert!(s["energy_stored"].is_number() && s["fuel_energy"].is_number());
    let (h, rows) = csv(&out.join("shots.csv"));
    assert_eq!(rows.len(), 3);
    for r in &rows {
        for c in ["eta_total", "eta_invest", "eta_sys"] {
            assert_eq!(r[col(&h, c)], "", "{c}: {r:?}");
        }
        assert_ne!(r[col(&h, "fuel_energy")], "", "{r:?}");
    }
    assert!(
        t.contains("eta_ke –  eta_pe –  eta_total –  eta_invest –  eta_sys –"),
        "{t}"
    );
    assert!(
        t.contains("(eta_total –: not every shot's is measured)"),
        "{t}"
    );
    assert!(
        t.contains("3 of 3 shots, first shot 1 was cut off by simulation.end_time = 300 ms with 8 % of its fuel burned")
            && t.contains("raise simulation.end_time past the burn"),
        "{t}"
    );
    assert!(!t.contains("0.00 %"), "{t}");
    // the same run sparked in time: every cell measured
    let file = dir.join("in-time.toml");
    std::fs::write(&file, base.replacen("shots = 150", "shots = 2", 1)).unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("in-time"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = csv(&dir.join("in-time/shots.csv"));
    for r in &rows {
        assert_ne!(r[col(&h, "eta_total")], "", "{r:?}");
    }
}

/// `design hcci` has one limit for --max-evals (5, the optimiser's for three variables) and
/// refuses a bad --max-evals or --objective before it writes anything.
#[test]
fn design_hcci_checks_its_limits_before_writing() {
    let dir = tmp("design-limits");
    for (args, want) in [
        (
            vec!["--max-evals", "3"],
            "--max-evals = 3: must be 5 or more",
        ),
        (
            vec!["--max-evals", "4"],
            "--max-evals = 4: must be 5 or more",
        ),
        (
            vec!["--objective", "efficiency"],
            "--objective = efficiency: not a summary metric",
        ),
        // with the nearest key, or one the text begins
        (
            vec!["--objective", "overall_eff"],
            "(did you mean `overall_efficiency.",
        ),
    ] {
        let out = dir.join("out");
        let o = bin()
            .args(["design", "hcci", "--out"])
            .arg(&out)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(want), "{args:?}: {}", text(&o));
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// The first guess's line labels the probed frequency as the one at the probe's mass (the
/// scaled base, before the mass is rescaled to the target), not as the first guess's.
#[test]
fn design_hcci_labels_the_probed_frequency_with_its_mass() {
    let out = tmp("design-label").join("out");
    let o = bin()
        .args(["design", "hcci", "--max-evals", "5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(!t.contains("(the scaled base runs at"), "{t}");
    assert!(
        t.contains("with 1800 N/m and 5.00 g the base at this bore runs at 302."),
        "{t}"
    );
    // the ratio 300/302.9 shared: the spring down by it, the mass up
    assert!(t.contains("spring 1783 N/m, mass 5.05 g"), "{t}");
}

/// A target far from the base's frequency gets a first guess that starts, and a design: the
/// ratio is shared by the spring and the mass (the mass alone, 2.26 g at 1800 N/m for 450 Hz,
/// never started, and neither did any design of that search), and the probe runs at the base's
/// own nominal frequency (at the target's, 500 Hz, the base's heat loss stalled it).
#[test]
fn design_hcci_finds_a_design_far_from_the_base_frequency() {
    let out = tmp("design-450").join("out");
    let o = bin()
        .args([
            "design",
            "hcci",
            "--frequency",
            "450 Hz",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimum.json")).unwrap()).unwrap();
    let f = j["metrics"]["frequency_hz"].as_f64().unwrap();
    // the design's frequency condition is the target ±1 %
    assert!((f / 450.0 - 1.0).abs() <= 0.0101, "{f} Hz");
    assert_eq!(j["metrics"]["converged"], 1);
    // stiffer and lighter than the 300 Hz preset's 1800 N/m and 5 g
    let k = j["optimum"]["spring.stiffness [N/m]"].as_f64().unwrap();
    let m = j["optimum"]["piston.mass [kg]"].as_f64().unwrap();
    assert!(k > 2000.0 && m < 4e-3, "{k} N/m, {m} kg");
}

/// A base that stalls when scaled to the bore (3 mm: it stops in cycle 1, with no frequency)
/// keeps the mass scaled to the bore only, and the first-guess line says so.
#[test]
fn design_hcci_says_where_the_first_guess_comes_from_when_the_scaled_base_stalls() {
    let out = tmp("design-stalled-guess").join("out");
    let o = bin()
        .args([
            "design",
            "hcci",
            "--bore",
            "3mm",
            "--max-evals",
            "5",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(t.contains("the first guess does not run"), "{t}");
    assert!(
        t.contains("mass 0.92 g, compressor bore 4.29 mm (the base's spring and mass scaled to the bore only, not to 300 Hz: with 331 N/m and 0.92 g the base at this bore gives no frequency"),
        "{t}"
    );
}

/// `simulate --help` says when --out may be left out.
#[test]
fn simulate_help_says_out_is_required_without_print_scenario() {
    let o = bin().args(["simulate", "--help"]).output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("Required, except with --print-scenario"), "{t}");
    let o = bin()
        .args(["simulate", "--preset", "tian2009"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `analyze leakage` with a fully oil-sealed gap: no leakage, so the trace with the gap and the
/// sealed one have the same peak (they differed by the step sequences' sampling, 2582 against
/// 2570 kPa), and the leaked share prints as 0.00 %, not as round-off's −0.00 %; the geometric
/// ratio says it is the trapped one.
#[test]
fn a_sealed_leakage_run_reports_one_peak_and_no_negative_zero() {
    let out = tmp("leakage-sealed");
    let o = bin()
        .args(["analyze", "leakage", "--oil-sealing", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let peaks: Vec<&str> = t
        .split("peak ")
        .nth(1)
        .unwrap()
        .split(" kPa")
        .take(2)
        .map(|s| s.trim_start_matches(|c: char| !c.is_ascii_digit()))
        .collect();
    assert_eq!(peaks[0], peaks[1], "{t}");
    assert!(
        t.contains(" 0.00 % of the charge leaks") && !t.contains("-0.00"),
        "{t}"
    );
    assert!(t.contains("trapped where the port closes"), "{t}");
}

/// The speed map leaves the ignition timing empty for a speed at which the charge did not
/// ignite, as cycles.csv does.
#[test]
fn the_speed_map_leaves_the_timing_of_a_misfire_empty() {
    let out = tmp("speed-map-misfire");
    let o = bin()
        .args([
            "analyze",
            "speed-map",
            "--speed-min",
            "5000rpm",
            "--speed-max",
            "100000rpm",
            "--points",
            "2",
            "--max-cycles",
            "5",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = csv(&out.join("speed_map.csv"));
    let (ig, tim) = (col(&h, "ignited [0/1]"), col(&h, "ignition_minus_tdc [s]"));
    assert_eq!(rows.len(), 2);
    // the two delivery ratios, named as in reed_valve.csv: the reed's intake is the smaller
    // (the transfer port also carries the gas leaked past the piston into the crankcase)
    let (ir, dt) = (
        col(&h, "intake_ratio [-]"),
        col(&h, "delivery_ratio_transfer [-]"),
    );
    for r in &rows {
        let (i, d): (f64, f64) = (r[ir].parse().unwrap(), r[dt].parse().unwrap());
        assert!(i > 0.0 && i < d, "{r:?}");
    }
    for r in &rows {
        assert_eq!(r[ig] == "1", !r[tim].is_empty(), "{r:?}");
    }
    assert!(rows.iter().any(|r| r[ig] == "0"), "{rows:?}");
}

/// An HCCI run's events.csv lists the whole run's events, in the compressor's columns: one
/// trapping at the start of every cycle of cycles.csv (at its `t_start`), an ignition with the
/// fuel mass it burns (kg) in every cycle that ignited, and the turning points without a value.
#[test]
fn an_hcci_run_lists_its_events() {
    let out = tmp("hcci-events");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = csv(&out.join("events.csv"));
    assert_eq!(h, ["time [s]", "element", "kind", "value", "unit"]);
    let (ch, cycles) = csv(&out.join("cycles.csv"));
    let trapped: Vec<f64> = rows
        .iter()
        .filter(|r| r[2] == "trapped")
        .map(|r| r[0].parse().unwrap())
        .collect();
    for c in &cycles {
        let t: f64 = c[col(&ch, "t_start")].parse().unwrap();
        assert!(trapped.contains(&t), "no trapping at {t} s: {trapped:?}");
    }
    let ignitions: Vec<&Vec<String>> = rows.iter().filter(|r| r[2] == "ignition").collect();
    let ignited = cycles
        .iter()
        .filter(|c| c[col(&ch, "ignited")] == "1")
        .count();
    assert!(
        ignitions.len() >= ignited,
        "{} < {ignited}",
        ignitions.len()
    );
    for r in ignitions {
        let m: f64 = r[3].parse().unwrap();
        assert!(m > 0.0 && m < 1e-7 && r[4] == "kg", "{r:?}");
    }
    for r in rows.iter().filter(|r| r[2] == "turning-point") {
        assert!(r[3].is_empty() && r[4].is_empty(), "{r:?}");
    }
    std::fs::remove_dir_all(&out).ok();
}

/// `--points-per-step 8` writes the points between the solver's steps into timeseries.csv, so
/// that an integral taken from the file is as fine as the solution: the trapezoid `∮p dV` over
/// the reported cycle's rows comes within 1e-3 of the cycle's `indicated_work` (the solver's
/// own integral; measured 7e-5), where the steps alone leave it 0.9 % low (the steps near TDC
/// are 8–9 µs apart); the cycles themselves are the same to the bit. Out of its range the
/// option is refused by name.
#[test]
fn points_per_step_refine_the_time_series() {
    let run = |extra: &[&str], out: &Path| {
        let o = bin()
            .args(["simulate", "--preset", "tian2009", "--quiet"])
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
    };
    let base = tmp("pps-1");
    let fine = tmp("pps-8");
    run(&[], &base);
    run(&["--points-per-step", "8"], &fine);
    assert_eq!(
        std::fs::read_to_string(base.join("cycles.csv")).unwrap(),
        std::fs::read_to_string(fine.join("cycles.csv")).unwrap()
    );
    let work = |dir: &Path| {
        let (ch, cycles) = csv(&dir.join("cycles.csv"));
        let c = &cycles[cycles.len() - 2];
        let t0: f64 = c[col(&ch, "t_start")].parse().unwrap();
        let t1: f64 = cycles[cycles.len() - 1][col(&ch, "t_start")]
            .parse()
            .unwrap();
        let w: f64 = c[col(&ch, "indicated_work")].parse().unwrap();
        let (h, rows) = csv(&dir.join("timeseries.csv"));
        let (it, ip, iv) = (
            col(&h, "time [s]"),
            col(&h, "chamber.cylinder.pressure"),
            col(&h, "chamber.cylinder.volume"),
        );
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| {
                let t: f64 = r[it].parse().unwrap();
                t >= t0 && t <= t1
            })
            .map(|r| (r[ip].parse().unwrap(), r[iv].parse().unwrap()))
            .collect();
        let pdv: f64 = pts
            .windows(2)
            .map(|p| 0.5 * (p[0].0 + p[1].0) * (p[1].1 - p[0].1))
            .sum();
        (pts.len(), pdv / w - 1.0)
    };
    let (n1, e1) = work(&base);
    let (n8, e8) = work(&fine);
    assert!(n8 > 6 * n1, "{n8} rows against {n1}");
    assert!(e1 < -5e-3, "the steps alone: {e1:e}");
    assert!(e8.abs() < 1e-3, "8 points per step: {e8:e}");
    for bad in ["0", "65"] {
        let o = bin()
            .args([
                "simulate",
                "--preset",
                "tian2009",
                "--points-per-step",
                bad,
                "--out",
            ])
            .arg(tmp("pps-bad"))
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains(&format!("--points-per-step = {bad}: must lie in [1, 64]")),
            "{t}"
        );
    }
    std::fs::remove_dir_all(&base).ok();
    std::fs::remove_dir_all(&fine).ok();
}

/// A stroke that ends by itself before its charge has burned keeps its efficiencies (the
/// unburned fuel counted as lost) and says so: the prototype with a 200 ms burn reaches its end
/// with about two thirds of its fuel burned, and the warning names the share and the remedy;
/// the preset as it ships (its 4 ms burn done long before) has no such warning.
#[test]
fn a_stroke_that_ends_before_its_burn_is_warned_of() {
    let d = tmp("slow-burn");
    std::fs::create_dir_all(&d).unwrap();
    let scenario = preset_text("riofrio-barth-experiment");
    assert!(scenario.contains("burn_duration = \"4 ms\""));
    let slow = d.join("slow.toml");
    std::fs::write(
        &slow,
        scenario.replacen("burn_duration = \"4 ms\"", "burn_duration = \"200 ms\"", 1),
    )
    .unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&slow)
        .arg("--out")
        .arg(d.join("slow"))
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("ended its stroke") && t.contains("% of its burnable fuel burned"),
        "{t}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("slow/summary.json")).unwrap())
            .unwrap();
    assert!(s["eta_total"].is_number(), "{}", s["eta_total"]);
    let o = bin()
        .args(["simulate", "--preset", "riofrio-barth-experiment", "--out"])
        .arg(d.join("preset"))
        .output()
        .unwrap();
    assert!(!text(&o).contains("ended its stroke"), "{}", text(&o));
    std::fs::remove_dir_all(&d).ok();
}
