//! `freepiston sweep`, `optimize` and `figures`, run as the real binary in temporary folders.
//! Small sweeps of the `riofrio-barth` preset (about 7 ms a case) keep each test to a second
//! or two.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, text};

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("fp-cli-sweep-{name}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
    fn join(&self, p: &str) -> PathBuf {
        self.0.join(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run freepiston")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The CSV as rows of cells, header first.
fn csv(p: &Path) -> Vec<Vec<String>> {
    let t = std::fs::read_to_string(p).unwrap();
    let mut rows = Vec::new();
    for line in t.lines() {
        // the tests' tables have no quoted commas except in `error`, checked separately
        rows.push(line.split(',').map(|c| c.to_string()).collect());
    }
    rows
}

fn col(rows: &[Vec<String>], name: &str) -> usize {
    rows[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", rows[0]))
}

fn journal_lines(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("journal.jsonl"))
        .unwrap_or_default()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn a_grid_sweep_writes_the_tables_the_journal_and_plots() {
    let d = TempDir::new("grid");
    let out = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:3",
        "--vary",
        "reservoir.pressure=500kPa..800kPa:2",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("6 cases (full grid)"), "{t}");
    assert!(t.contains("0 of 6 failed"), "{t}");
    // plain progress lines when standard error is not a terminal
    assert!(t.contains("sweep: 6/6 cases done (100 %)"), "{t}");
    let rows = csv(&out.join("results.csv"));
    assert_eq!(rows.len(), 7);
    assert_eq!(
        &rows[0][..5],
        [
            "case",
            "piston.mass [kg]",
            "reservoir.pressure [Pa]",
            "status",
            "error"
        ]
    );
    let (m, p, st, eta) = (
        col(&rows, "piston.mass [kg]"),
        col(&rows, "reservoir.pressure [Pa]"),
        col(&rows, "status"),
        col(&rows, "eta_sys"),
    );
    // first variable slowest, SI values
    let inputs: Vec<(f64, f64)> = rows[1..]
        .iter()
        .map(|r| (r[m].parse().unwrap(), r[p].parse().unwrap()))
        .collect();
    assert_eq!(inputs[0], (0.2, 500e3));
    assert_eq!(inputs[1], (0.2, 800e3));
    assert!((inputs[2].0 - 0.25).abs() < 1e-12);
    for r in &rows[1..] {
        assert_eq!(r[st], "ok");
        let e: f64 = r[eta].parse().unwrap();
        assert!(e > 0.1 && e < 0.25, "{e}");
    }
    // eta_sys falls with the reservoir pressure
    let e = |i: usize| rows[i][eta].parse::<f64>().unwrap();
    assert!(e(1) > e(2));
    assert_eq!(journal_lines(&out).len(), 6);
    let pq = std::fs::read(out.join("results.parquet")).unwrap();
    assert_eq!(&pq[..4], b"PAR1");
    assert_eq!(&pq[pq.len() - 4..], b"PAR1");
    for f in [
        "sweep.json",
        "scenario.toml",
        "lines.png",
        "lines.svg",
        "map_eta_sys.png",
        "map_eta_sys.svg",
    ] {
        assert!(out.join(f).exists(), "{f} missing: {t}");
    }
    // the same folder again without --resume is refused
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:3",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("already holds a sweep"), "{}", text(&o));
    // a refused sweep prints its refusal only, not the header of a sweep that never starts
    assert!(!text(&o).contains("sweep of"), "{}", text(&o));
}

#[test]
fn resume_computes_only_the_missing_cases() {
    let d = TempDir::new("resume");
    let out = d.join("sw");
    let args = [
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:6",
        "--out",
        s(&out),
        "--threads",
        "2",
        "--no-plots",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    // Simulate an interruption: two cases lost, one line cut short by the kill, no tables.
    let lines = journal_lines(&out);
    assert_eq!(lines.len(), 6);
    let kept: Vec<&String> = lines
        .iter()
        .filter(|l| !l.starts_with("{\"case\":1,") && !l.starts_with("{\"case\":4,"))
        .collect();
    assert_eq!(kept.len(), 4);
    // case 2 as a release before wrote it, its grid value unrounded (0.24 is on 12
    // significant digits now): still the same case, not recomputed
    let unrounded =
        |l: &str| l.replacen("\"inputs\":[0.24]", "\"inputs\":[0.24000000000000002]", 1);
    let kept: Vec<String> = kept.iter().map(|l| unrounded(l)).collect();
    assert!(
        kept.iter().any(|l| l.contains("0.24000000000000002")),
        "{kept:?}"
    );
    let mut j = kept.iter().map(|l| format!("{l}\n")).collect::<String>();
    j.push_str("{\"case\":4,\"inputs\":[0.28");
    std::fs::write(out.join("journal.jsonl"), j).unwrap();
    std::fs::remove_file(out.join("results.csv")).unwrap();
    std::fs::remove_file(out.join("results.parquet")).unwrap();
    let before: Vec<String> = kept.iter().map(|l| l.to_string()).collect();

    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let o = run(&resumed);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("resumed: 4 of 6 cases were already done; computed the other 2"),
        "{t}"
    );
    assert!(t.contains("cut short"), "{t}");
    let after = journal_lines(&out);
    assert_eq!(after.len(), 6, "{after:?}");
    // the finished cases were not recomputed (their wall time would differ)
    for l in &before {
        assert!(after.contains(l), "case recomputed: {l}");
    }
    let rows = csv(&out.join("results.csv"));
    assert_eq!(rows.len(), 7);
    let cases: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(cases, ["0", "1", "2", "3", "4", "5"]);
    assert!(out.join("results.parquet").exists());
    // every column's unit, the metrics' too (their names carry none)
    let units: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results_units.json")).unwrap())
            .unwrap();
    assert_eq!(units["energy_stored"], "J");
    assert_eq!(units["eta_sys"], "-");
    assert_eq!(units["peak_gas_force"], "N");
    // resuming a finished sweep computes nothing and rebuilds the tables
    let o = run(&resumed);
    assert!(
        text(&o).contains("resumed: 6 of 6 cases were already done; computed the other 0"),
        "{}",
        text(&o)
    );
    assert!(
        !text(&o).contains("not cases of this sweep"),
        "{}",
        text(&o)
    );
    // a readable line for a case this sweep does not have is said, not silently dropped
    let case0 = after
        .iter()
        .find(|l| l.starts_with("{\"case\":0,"))
        .unwrap();
    let mut j = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    j.push_str(&case0.replacen("{\"case\":0,", "{\"case\":9,", 1));
    j.push('\n');
    std::fs::write(out.join("journal.jsonl"), j).unwrap();
    let o = run(&resumed);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("1 journal line(s) are not cases of this sweep"),
        "{t}"
    );
    assert_eq!(csv(&out.join("results.csv")).len(), 7);
    // case 0's line edited to other inputs: case 0 is run again, once; the next resume reads
    // the sweep's own line for it and computes nothing
    let j = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let edited = j.replacen(
        "{\"case\":0,\"inputs\":[0.2]",
        "{\"case\":0,\"inputs\":[0.21]",
        1,
    );
    assert_ne!(edited, j, "{j}");
    std::fs::write(out.join("journal.jsonl"), edited).unwrap();
    let t = text(&run(&resumed));
    assert!(
        t.contains("resumed: 5 of 6 cases were already done; computed the other 1"),
        "{t}"
    );
    assert!(
        t.contains("2 journal line(s) are not cases of this sweep"),
        "{t}"
    );
    let t = text(&run(&resumed));
    assert!(
        t.contains("resumed: 6 of 6 cases were already done; computed the other 0"),
        "{t}"
    );
    assert!(!t.contains("unreadable"), "{t}");
}

#[test]
fn resume_after_a_kill() {
    let d = TempDir::new("kill");
    let out = d.join("sw");
    let args = [
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:200",
        "--out",
        s(&out),
        "--threads",
        "1",
        "--no-plots",
    ];
    let mut child = bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while journal_lines(&out).len() < 10 && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = journal_lines(&out)
        .iter()
        .filter(|l| l.ends_with('}'))
        .count();
    assert!(done >= 10, "{done}");
    if done == 200 {
        return; // the machine finished before the kill; nothing left to test
    }
    assert!(!out.join("results.csv").exists());
    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let o = run(&resumed);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains(&format!(
            "resumed: {done} of 200 cases were already done; computed the other {}",
            200 - done
        )),
        "{t}"
    );
    assert_eq!(journal_lines(&out).len(), 200);
    assert_eq!(csv(&out.join("results.csv")).len(), 201);
}

#[test]
fn resume_refuses_a_different_sweep() {
    let d = TempDir::new("refuse");
    let out = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&out),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let refused = |extra: &[&str], want: &str| {
        let mut a = vec!["sweep", "--out", s(&out), "--resume", "--no-plots"];
        a.extend_from_slice(extra);
        let o = run(&a);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains("holds a different sweep") && t.contains(want),
            "{t}"
        );
    };
    refused(
        &[
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g:3",
        ],
        "the varied fields differ",
    );
    refused(
        &[
            "--preset",
            "riofrio-barth-experiment",
            "--vary",
            "piston.mass=200g..300g:2",
        ],
        "the scenario differs",
    );
    refused(
        &[
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g",
            "--lhs",
            "2",
        ],
        "the sampling differs",
    );
    // the same range in other units is the same sweep (its ends differ in the last bit): it
    // was refused with "varied fields differ" between two identical printed ranges
    let area = d.join("area");
    let sweep_area = |range: &str, resume: bool| {
        let vary = format!("compressor.area={range}:2");
        let mut a = vec![
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            &vary,
            "--out",
            s(&area),
            "--no-plots",
        ];
        if resume {
            a.push("--resume");
        }
        run(&a)
    };
    // (square inches: 0.3 × 0.0254² is 0.00019354799999999998 m², a bit below the
    // 193.548 mm² = 0.000193548 that a power-of-ten unit reads correctly rounded)
    let o = sweep_area("0.3in^2..0.6in^2", false);
    assert!(o.status.success(), "{}", text(&o));
    let o = sweep_area("193.548mm^2..387.096mm^2", true);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("2 of 2 cases were already done"),
        "{}",
        text(&o)
    );
    // ... while one that differs beyond the printed digits shows its SI ends
    let o = sweep_area("0.3in^2..0.60001in^2", true);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("in SI, folder: compressor.area=0.00019354799999999998..0.00038709599999999997; asked: compressor.area=0.00019354799999999998..0.0003871024516"),
        "{}",
        text(&o)
    );
    // a Latin hypercube takes no number of steps: refused, not ignored
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:5",
        "--lhs",
        "10",
        "--out",
        s(&d.join("lhs-steps")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("takes no number of steps (:5)"),
        "{}",
        text(&o)
    );
    assert!(!d.join("lhs-steps").exists());
    // nothing to resume in an empty folder
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&d.join("empty")),
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("nothing to resume"), "{}", text(&o));
    // ... and a folder that does not exist is not created by the refusal
    assert!(
        !d.join("empty").exists(),
        "the refused --resume created its folder"
    );
}

#[test]
fn failing_cases_are_recorded_and_do_not_stop_the_sweep() {
    let d = TempDir::new("fail");
    let out = d.join("sw");
    // an invalid design (negative mass) and a solver failure (too few steps)
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=-100g..300g:3",
        "--vary",
        "simulation.max_steps=10..100000:2",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("4 of 6 failed"), "{t}");
    // the two cases the field checks refuse are announced before the run
    assert!(
        t.contains("warning: 2 of 6 cases are refused by the scenario's field checks (recorded as failed, not run); the first, case 0: `piston.mass` = -100 g"),
        "{t}"
    );
    let body = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = body.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[1].contains(",failed,") && lines[1].contains("must be greater than zero"));
    assert!(lines[2].contains(",failed,") && lines[2].contains("piston.mass"));
    assert!(
        lines[3].contains(",failed,") && lines[3].contains("raise simulation.max_steps (now 10)"),
        "{}",
        lines[3]
    );
    assert!(lines[4].contains(",ok,"), "{}", lines[4]);
    assert!(lines[5].contains(",failed,"), "{}", lines[5]);
    assert!(lines[6].contains(",ok,"), "{}", lines[6]);
    // every case failing is a failed sweep (exit 1), still with its table
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "simulation.max_steps=10..12:2",
        "--out",
        s(&d.join("all")),
        "--no-plots",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("every case of the sweep failed"));
    assert!(d.join("all/results.csv").exists());
}

/// A matched start against a reservoir at the ambient pressure is refused by the field checks,
/// so in a sweep its case is recorded as failed with the reason (it ran, and reported status
/// ok with x0 = 0 and η_invest = −4.5e17 %).
#[test]
fn a_matched_start_into_the_atmosphere_is_a_failed_case() {
    let d = TempDir::new("atm");
    let out = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "reservoir.pressure=101.325kPa..653kPa:2",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("1 of 2 failed"), "{t}");
    let body = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = body.lines().collect();
    assert!(
        lines[1].contains(",failed,")
            && lines[1].contains("must be above the ambient pressure (ambient.pressure = 101.3 kPa) for a matched start"),
        "{}",
        lines[1]
    );
    assert!(lines[2].contains(",ok,"), "{}", lines[2]);
}

/// An engine that stops in its first cycle measured no frequency, power or audit: its row has
/// empty cells there (as `summary.json` has nulls), never zeros that a plot would draw, while
/// what is known of it (not converged, where it stopped) is filled in.
#[test]
fn what_a_stalled_engine_did_not_measure_is_empty_not_zero() {
    let d = TempDir::new("stall");
    let out = d.join("sw");
    // a charge this lean does not ignite: the engine stops in cycle 1
    let o = run(&[
        "sweep",
        "--preset",
        "tian2009",
        "--vary",
        "carburettor.equivalence_ratio=0.2..0.8:2",
        "--out",
        s(&out),
        "--no-plots",
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("1 of 2 failed"), "{t}");
    let rows = csv(&out.join("results.csv"));
    let cell = |row: usize, name: &str| rows[row][col(&rows, name)].clone();
    assert!(
        cell(1, "error").contains("stalled at cycle 1"),
        "{:?}",
        rows[1]
    );
    for k in [
        "frequency_hz",
        "indicated_power",
        "indicated_efficiency",
        "overall_efficiency.tian",
        "air_power.riofrio_eq5",
        "stroke",
        "energy_audit.residual",
        "reported_cycle",
        "converged_at",
    ] {
        assert_eq!(cell(1, k), "", "{k} of the stalled case");
    }
    // (whole-number metrics as integers)
    assert_eq!(cell(1, "converged"), "0");
    assert_eq!(cell(1, "status_cycle"), "1");
    // the engine that runs has them all (and no `failure` column: that is `error`)
    let f: f64 = cell(2, "frequency_hz").parse().unwrap();
    assert!((280.0..320.0).contains(&f), "{f}");
    assert!(cell(2, "energy_audit.residual").parse::<f64>().is_ok());
    assert!(!rows[0].iter().any(|h| h == "failure"), "{:?}", rows[0]);
}

/// A unit on a range is checked against the field even where the base gives the field no
/// unit: a bare number (a discharge coefficient), a keyword (`initial_position = "matched"`) or
/// a field the base leaves out; cases would otherwise be written as bare SI numbers that
/// nothing checks. Metric keys are checked before anything runs.
#[test]
fn units_and_metric_keys_are_checked_before_anything_runs() {
    let d = TempDir::new("units");
    let out = d.join("sw");
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "riofrio-barth",
            &["--vary", "combustion.equivalence_ratio=100mm..200mm:2"],
            "the field is a plain number without a unit",
        ),
        (
            "riofrio-barth",
            &["--vary", "piston.initial_position=1.5g..4g:2"],
            "the range is a mass, but the field does not take it",
        ),
        // (both ends out of the field's range as bare metres: still the unit that is named)
        (
            "riofrio-barth",
            &["--vary", "piston.initial_position=1.5kg..4kg:2"],
            "the range is a mass, but the field does not take it",
        ),
        (
            "tian2009",
            &["--vary", "piston.restitution=100mm..200mm:2"],
            "the field is a plain number without a unit",
        ),
        (
            "tian2009",
            &["--vary", "piston.initial_velocity=1kg..2kg:2"],
            "expected a velocity",
        ),
        (
            "riofrio-barth",
            &[
                "--vary",
                "piston.mass=200g..300g:2",
                "--plot",
                "cycles_per_second",
            ],
            "--plot cycles_per_second: unknown metric",
        ),
        (
            "tian2009",
            &["--vary", "piston.mass=4g..6g:2", "--plot", "frequency"],
            "did you mean `frequency_hz`?",
        ),
        // a one-shot compressor has no `run` metrics: refused before the cases run (it ran
        // them all, then exited 2 "no case has this metric" without plots)
        (
            "riofrio-barth",
            &[
                "--vary",
                "piston.mass=200g..300g:2",
                "--plot",
                "run.energy_stored",
            ],
            "--plot run.energy_stored: unknown metric",
        ),
    ];
    for (preset, extra, want) in cases {
        let mut a = vec!["sweep", "--preset", preset, "--out", s(&out)];
        a.extend_from_slice(extra);
        let o = run(&a);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {t}");
        assert!(t.contains(want), "{extra:?}: {t}");
        assert!(!out.join("results.csv").exists(), "{extra:?} ran");
        std::fs::remove_dir_all(&out).ok();
    }
    // the right unit on such fields still works
    let o = run(&[
        "sweep",
        "--preset",
        "tian2009",
        "--vary",
        "piston.initial_velocity=0m/s..0.1m/s:2",
        "--out",
        s(&out),
        "--no-plots",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // optimize: a misspelt objective or constraint is refused before the first run (it used
    // to go unnoticed when every run failed), and leaves no output folder behind
    let opt_out = d.join("opt");
    for (key, want) in [
        (
            vec!["--objective", "frequncy_hz"],
            "did you mean `frequency_hz`?",
        ),
        (
            vec![
                "--objective",
                "frequency_hz",
                "--constraint",
                "stroek>=0.007",
            ],
            "--constraint stroek: unknown metric (did you mean `stroke`?)",
        ),
    ] {
        let mut a = vec![
            "optimize",
            "--preset",
            "tian2009",
            "--maximize",
            "--vary",
            "piston.mass=3g..4g",
            "--max-evals",
            "6",
            "--out",
            s(&opt_out),
        ];
        a.extend_from_slice(&key);
        let o = run(&a);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{key:?}: {t}");
        assert!(t.contains(want), "{key:?}: {t}");
        assert!(!opt_out.exists(), "{key:?}: the output folder was created");
    }
    // nor `--objective run.eta_total` of a one-shot compressor (it printed its header, then
    // failed "unknown metric" and left an empty folder)
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "run.eta_total",
        "--maximize",
        "--vary",
        "piston.mass=200g..300g",
        "--out",
        s(&opt_out),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--objective run.eta_total: unknown metric") && t.contains("eta_sys"),
        "{t}"
    );
    assert!(!t.contains("optimize run.eta_total of"), "announced: {t}");
    assert!(!opt_out.exists(), "the output folder was created");
}

/// A folder holding someone's own `results.csv` (no sweep made it: there is no `sweep.json`)
/// is refused, and the file is left as it was.
#[test]
fn a_sweep_does_not_overwrite_files_it_did_not_make() {
    let d = TempDir::new("clash");
    let out = d.join("mine");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("results.csv"), "my,data\n1,2\n").unwrap();
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("already has results.csv but no sweep.json"),
        "{t}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        "my,data\n1,2\n"
    );
    assert!(!out.join("sweep.json").exists());
}

/// `optimize` into a sweep's folder is refused before anything runs, and writes nothing there.
#[test]
fn optimize_does_not_write_into_a_sweep() {
    let d = TempDir::new("opt-into-sweep");
    let out = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=200g..300g",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("holds a sweep (sweep.json)"), "{t}");
    for f in ["history.csv", "optimum.toml", "optimum.json", "optimum"] {
        assert!(!out.join(f).exists(), "{f}");
    }
}

/// A folder that holds only a `restart.toml` (a base scenario kept there, not a run: no
/// summary.json) takes a sweep, which leaves the file as it was.
#[test]
fn a_sweep_goes_beside_a_kept_restart_toml() {
    let d = TempDir::new("beside-restart");
    let out = d.join("study");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("restart.toml"), "# kept\n").unwrap();
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("results.csv").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("restart.toml")).unwrap(),
        "# kept\n"
    );
}

/// A `simulate` run's folder (its summary.json) is not a sweep's, nor an
/// optimisation's: `sweep` refused only its own table names and mixed its files with the
/// run's, and `optimize` left the run's summary.json beside optimum/. Both are refused, naming
/// what the folder holds, and write nothing there. `design hcci` into a sweep's folder is
/// refused before its first-guess run (it wrote base.toml there first).
#[test]
fn sweep_optimize_and_design_refuse_a_simulate_runs_folder() {
    let d = TempDir::new("into-simulate");
    let run_dir = d.join("run");
    let o = run(&[
        "simulate",
        "--preset",
        "riofrio-barth",
        "--quiet",
        "--out",
        s(&run_dir),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let before: Vec<_> = std::fs::read_dir(&run_dir).unwrap().collect();
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&run_dir),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("holds a `simulate` run (summary.json), not a sweep (no sweep.json)")
            && t.contains("choose another --out folder"),
        "{t}"
    );
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=200g..300g",
        "--out",
        s(&run_dir),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("holds a `simulate` run (summary.json); optimize writes"),
        "{t}"
    );
    assert_eq!(std::fs::read_dir(&run_dir).unwrap().count(), before.len());
    for f in ["sweep.json", "journal.jsonl", "history.csv", "optimum"] {
        assert!(!run_dir.join(f).exists(), "{f}");
    }
    // design hcci into a sweep's folder: refused before anything runs or is written
    let sw = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--no-plots",
        "--out",
        s(&sw),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let started = Instant::now();
    let o = run(&["design", "hcci", "--max-evals", "5", "--out", s(&sw)]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("holds a sweep (sweep.json)"), "{t}");
    assert!(!sw.join("base.toml").exists());
    assert!(started.elapsed() < Duration::from_secs(5), "it ran first");
    // the sweep's own folder still resumes
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--no-plots",
        "--resume",
        "--out",
        s(&sw),
    ]);
    assert!(o.status.success(), "{}", text(&o));
}

/// `--plot arrival_speed` of a Riofrio–Barth sweep (whose piston turns back before the
/// compressor end, so no case measures it) drew nothing and said nothing: a note names the
/// metric and why, and the other asked metric is still drawn.
#[test]
fn an_asked_metric_no_case_has_is_noted_and_the_others_drawn() {
    let d = TempDir::new("noplot");
    let out = d.join("sw");
    let args = [
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--plot",
        "arrival_speed",
        "--plot",
        "eta_sys",
        "--out",
        s(&out),
    ];
    let o = run(&args);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let rows = csv(&out.join("results.csv"));
    assert!(rows[1..]
        .iter()
        .all(|r| r[col(&rows, "arrival_speed")].is_empty()));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains(
            "note: --plot arrival_speed: no case has a value to plot (none of the 2 cases measured it"
        ),
        "{t}"
    );
    assert!(
        out.join("lines.png").exists() && out.join("lines.svg").exists(),
        "{t}"
    );
    assert!(!t.contains("--plot eta_sys"), "{t}");
}

/// A resumed sweep that plots other metrics leaves none of the earlier plots beside its tables.
#[test]
fn resuming_with_other_plots_removes_the_earlier_ones() {
    let d = TempDir::new("replot");
    let out = d.join("sw");
    let args = |plot: &'static str| {
        vec![
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g:2",
            "--vary",
            "reservoir.pressure=500kPa..700kPa:2",
            "--plot",
            plot,
            "--quiet",
        ]
    };
    let mut first = args("eta_sys");
    first.extend(["--out", s(&out)]);
    let o = run(&first);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("map_eta_sys.png").exists());
    let mut again = args("eta_ke");
    again.extend(["--out", s(&out), "--resume"]);
    let o = run(&again);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("map_eta_ke.png").exists() && out.join("map_eta_ke.svg").exists());
    assert!(!out.join("map_eta_sys.png").exists() && !out.join("map_eta_sys.svg").exists());
    assert!(out.join("lines.png").exists() && out.join("results.csv").exists());
}

#[test]
fn bad_arguments_name_the_problem() {
    let d = TempDir::new("bad");
    let out = d.join("sw");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--vary", "piston.mas=200g..300g:3"],
            "unknown field `piston.mas` (did you mean `mass`?)",
        ),
        (
            &["--vary", "piston.mass=200mm..300mm:3"],
            "the range is length (e.g. \"7 mm\"), but the field is mass",
        ),
        (
            &["--vary", "piston.mass=200g..300g"],
            "give the number of values",
        ),
        (&["--vary", "piston.mass=200g:3"], "no `..`"),
        // a third dot ran 200 g, 100.15 g, 0.3 g (the end read as `.300g`)
        (
            &["--vary", "piston.mass=200g...300g:3"],
            "--vary \"piston.mass=200g...300g:3\": the range \"200g...300g\" has more than two dots",
        ),
        (
            &["--vary", "piston.mass=200g..200g:5"],
            "would be 5 identical cases",
        ),
        (&["--vary", "piston.mass=2x..3x:3"], "unknown unit"),
        (
            &["--vary", "piston.mass=200g..300g:3", "--threads", "0"],
            "--threads = 0: must be 1 or more",
        ),
        (
            &["--vary", "piston.mass=200g..300g:3", "--plot", "eta_sy"],
            "did you mean `eta_sys`?",
        ),
    ];
    for (extra, want) in cases {
        let mut a = vec!["sweep", "--preset", "riofrio-barth", "--out", s(&out)];
        a.extend_from_slice(extra);
        let o = run(&a);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {t}");
        assert!(t.contains(want), "{extra:?}: {t}");
        assert!(!out.exists(), "{extra:?}: the output folder was created");
        std::fs::remove_dir_all(&out).ok();
    }
    // optimize reads the same ranges: `200g...300g` was 200 g..300 mg
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=200g...300g",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("more than two dots"), "{}", text(&o));
    assert!(!out.exists());
    // a whole-number field: `1..4.6:3` ran 5 shots, beyond the end
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth-experiment",
        "--vary",
        "simulation.shots=1..4.6:3",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("takes whole numbers, but END is 4.6"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&out).ok();
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-bart",
        "--vary",
        "piston.mass=200g..300g:3",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("did you mean \"riofrio-barth\""),
        "{}",
        text(&o)
    );
}

#[test]
fn latin_hypercube_is_seeded() {
    let d = TempDir::new("lhs");
    let inputs = |name: &str, seed: &str| {
        let out = d.join(name);
        let o = run(&[
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g",
            "--vary",
            "combustion.initial_pressure=2MPa..5MPa:log",
            "--lhs",
            "6",
            "--seed",
            seed,
            "--out",
            s(&out),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(out.join("scatter_eta_sys.png").exists());
        let rows = csv(&out.join("results.csv"));
        assert_eq!(rows.len(), 7);
        rows[1..]
            .iter()
            .map(|r| (r[1].clone(), r[2].clone()))
            .collect::<Vec<_>>()
    };
    let a = inputs("a", "3");
    assert_eq!(a, inputs("b", "3"));
    assert_ne!(a, inputs("c", "4"));
    for (m, p) in &a {
        let (m, p): (f64, f64) = (m.parse().unwrap(), p.parse().unwrap());
        assert!((0.2..=0.3).contains(&m) && (2e6..=5e6).contains(&p));
    }
}

#[test]
fn optimize_finds_the_start_that_just_reaches_the_end() {
    // With the valves' losses, the matched start (Eq. 9, x0 = 2.467 mm) leaves the piston
    // 1.5 % short of the far end; the best eta_sys is where it just arrives, a little
    // further out. Too far and the surplus kinetic energy is lost at the end stop.
    let d = TempDir::new("opt");
    let out = d.join("opt");
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.initial_position=1.5mm..4mm",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("optimum after"), "{t}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimum.json")).unwrap()).unwrap();
    let x0 = j["optimum"]["piston.initial_position [m]"]
        .as_f64()
        .unwrap();
    assert!(x0 > 2.49e-3 && x0 < 2.65e-3, "{x0}");
    let m = &j["metrics"];
    assert!(m["eta_sys"].as_f64().unwrap() > 0.1609, "{m}");
    assert!(m["stroke_fraction"].as_f64().unwrap() > 0.999, "{m}");
    assert!(j["evaluations"].as_u64().unwrap() <= 200);
    // every metric's unit beside it, the objective's too
    let mu = &j["metric_units"];
    for k in m.as_object().unwrap().keys() {
        assert!(mu.get(k).is_some(), "{k}: {mu}");
    }
    assert_eq!(mu["eta_sys"], "-");
    assert_eq!(mu["energy_stored"], "J");
    assert_eq!(j["objective_unit"], "-");
    // every metric column of history.csv is in optimum.json, one the optimum did not measure
    // as null (it was left out)
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = history.lines().next().unwrap().split(',').collect();
    let status = header.iter().position(|h| *h == "status").unwrap();
    for h in &header[status + 1..] {
        let key = h.split(" [").next().unwrap();
        if ["error", "violation", "feasible", "merit"].contains(&key)
            || key.starts_with("objective")
        {
            continue;
        }
        assert!(m.get(key).is_some(), "{key} not in {m}");
    }
    // the optimum's run, written by the simulate machinery
    for f in [
        "history.csv",
        "optimum.toml",
        "optimum/summary.json",
        "optimum/pressures.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimum/summary.json")).unwrap())
            .unwrap();
    assert!((sum["eta_sys"].as_f64().unwrap() - m["eta_sys"].as_f64().unwrap()).abs() < 1e-9);
    let hist = csv(&out.join("history.csv"));
    assert_eq!(hist.len() as u64, j["evaluations"].as_u64().unwrap() + 1);
    // every column's unit, beside it (the metric columns' names carry none)
    let units: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("history_units.json")).unwrap())
            .unwrap();
    for c in &hist[0] {
        assert!(units.get(c.as_str()).is_some(), "{c}");
    }
    assert_eq!(units["objective (eta_sys)"], "-");
    assert_eq!(units["energy_stored"], "J");
    // whole-number metrics are integers (they were `"steps": 1920.0`, `"shot": 1.0`), and a
    // flag is 1 or 0 in optimum.json and both tables (history.csv's `feasible` was `true`)
    for k in ["steps", "shot", "full_expansion_reached"] {
        assert!(m[k].is_u64(), "{k}: {}", m[k]);
    }
    let feasible = col(&hist, "feasible");
    assert!(hist[1..]
        .iter()
        .all(|r| r[feasible] == "1" || r[feasible] == "0"));
    let steps = col(&hist, "steps");
    assert!(hist[1..].iter().all(|r| r[steps].parse::<u64>().is_ok()));

    // an active constraint (with a unit) moves the optimum onto it
    let out = d.join("opt2");
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.initial_position=1.5mm..4mm",
        "--constraint",
        "initial_position<=2.4 mm",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimum.json")).unwrap()).unwrap();
    let x0 = j["optimum"]["piston.initial_position [m]"]
        .as_f64()
        .unwrap();
    assert!(x0 <= 2.4e-3 && x0 > 2.38e-3, "{x0}");
    assert_eq!(j["constraints"][0]["satisfied"], true);

    // refused before anything is written, each with what is wrong: a misspelt objective, a
    // misspelt constraint key with a unit (named as an unknown metric, not for its unit), a
    // number of steps the search would ignore, a constraint without a comparison
    for (objective, vary, constraint, want) in [
        (
            "eta_sy",
            "piston.mass=200g..300g",
            None,
            "did you mean `eta_sys`?",
        ),
        (
            "eta_sys",
            "piston.mass=200g..300g",
            Some("peak_piston_sped<=8 m/s"),
            "did you mean `peak_piston_speed`?",
        ),
        (
            "eta_sys",
            "piston.mass=200g..300g:5",
            None,
            "takes no number of steps (:5); give piston.mass=LO..HI",
        ),
        (
            "eta_sys",
            "piston.mass=200g..300g",
            Some("eta_sys=3"),
            "KEY>=VALUE",
        ),
        // `=<` for `<=` was an unknown metric `peak_piston_speed=`
        (
            "eta_sys",
            "piston.mass=200g..300g",
            Some("peak_piston_speed=<8 m/s"),
            "--constraint peak_piston_speed=<8 m/s: write the comparison as `<=` or `>=` (e.g. peak_piston_speed<=8 m/s)",
        ),
    ] {
        let bad = d.join("bad");
        let mut args = vec![
            "optimize",
            "--preset",
            "riofrio-barth",
            "--objective",
            objective,
            "--maximize",
            "--vary",
            vary,
            "--out",
            s(&bad),
        ];
        if let Some(c) = constraint {
            args.extend(["--constraint", c]);
        }
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(want), "{args:?}: {}", text(&o));
        assert!(
            !bad.exists(),
            "{args:?}: refused before anything is written"
        );
    }
    // too few evaluations for the simplex: the refusal alone, no announcement above it
    let bad = d.join("bad");
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=200g..300g",
        "--max-evals",
        "2",
        "--out",
        s(&bad),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--max-evals = 2: must be 3 or more (Nelder–Mead over 1 variable(s)"),
        "{}",
        text(&o)
    );
    assert!(!text(&o).contains("optimize eta_sys of"), "{}", text(&o));
    assert!(!bad.exists());
}

#[test]
fn figures_regenerates_the_papers_figures() {
    let d = TempDir::new("figs");
    let out = d.join("figs");
    let o = run(&["figures", "--out", s(&out)]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    for id in [
        "riofrio-barth-fig3",
        "riofrio-barth-fig4",
        "riofrio-barth-fig11",
        "tian-fig3",
        "tian-fig12",
        "tian-fig15",
    ] {
        for ext in ["png", "svg", "csv"] {
            assert!(out.join(format!("{id}.{ext}")).exists(), "{id}.{ext}: {t}");
        }
    }
    // no figure's table holds a "NaN" or "inf" (a value a run did not measure is an empty cell);
    // every column is `name [unit]` but the text ones, and a flag is 0/1 under `name [0/1]`,
    // never true/false
    for entry in std::fs::read_dir(&out).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "csv") {
            let body = std::fs::read_to_string(&p).unwrap();
            assert!(
                !body.contains("NaN") && !body.contains("inf"),
                "{}: {body}",
                p.display()
            );
            let rows = csv(&p);
            for (i, h) in rows[0].iter().enumerate() {
                let text = ["case", "status", "error"].contains(&h.as_str());
                assert!(
                    text || (h.ends_with(']') && h.contains(" [")),
                    "{}: column {h:?} has no unit",
                    p.display()
                );
                for r in &rows[1..] {
                    assert!(
                        r[i] != "true" && r[i] != "false",
                        "{}: {h} = {}",
                        p.display(),
                        r[i]
                    );
                    if h.ends_with(" [0/1]") {
                        assert!(
                            ["0", "1", ""].contains(&r[i].as_str()),
                            "{}: {h} = {}",
                            p.display(),
                            r[i]
                        );
                    }
                }
            }
        }
    }
    // Fig. 12 of the free engine: a design that reached no limit cycle (the light pistons
    // stall) has its status and no result, least of all an efficiency; a converged one has all
    let rows = csv(&out.join("tian-fig12.csv"));
    let (conv, status) = (col(&rows, "converged [0/1]"), col(&rows, "status"));
    let results = [
        "frequency [Hz]",
        "indicated_power [W]",
        "power_density [W/cm^3]",
        "indicated_efficiency [-]",
        "overall_efficiency_tian [-]",
    ]
    .map(|h| col(&rows, h));
    assert!(rows[1..].iter().any(|r| r[conv] == "1"), "{rows:?}");
    for r in &rows[1..] {
        if r[conv] == "1" {
            assert_eq!(r[status], "converged", "{r:?}");
            for &c in &results {
                let v: f64 = r[c].parse().unwrap_or_else(|_| panic!("{r:?}"));
                assert!(v > 0.0, "{r:?}");
            }
        } else {
            assert_eq!(r[conv], "0", "{r:?}");
            assert!(!r[status].is_empty() && r[status] != "converged", "{r:?}");
            for &c in &results {
                assert_eq!(r[c], "", "{r:?}");
            }
        }
    }
    let md = std::fs::read_to_string(out.join("figures.md")).unwrap();
    assert!(md.contains("![Riofrio & Barth, Fig. 3](riofrio-barth-fig3.png)"));
    assert!(md.contains("up to 20 %"), "{md}");
    assert!(md.contains("| 653 kPa | "), "{md}");
    assert!(md.contains("Tian"));
    // the simulated Fig. 3 rises with P_e0 at P_s = 653 kPa and every case ran
    let rows = csv(&out.join("riofrio-barth-fig3.csv"));
    let (p, ps, st, eta) = (
        col(&rows, "combustion.initial_pressure [Pa]"),
        col(&rows, "reservoir.pressure [Pa]"),
        col(&rows, "status"),
        col(&rows, "eta_sys [-]"),
    );
    let mut curve: Vec<(f64, f64)> = rows[1..]
        .iter()
        .filter(|r| r[ps] == "653000.0")
        .map(|r| {
            assert_eq!(r[st], "ok");
            (r[p].parse().unwrap(), r[eta].parse().unwrap())
        })
        .collect();
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(curve.len() >= 10);
    assert!(curve.windows(2).all(|w| w[1].1 > w[0].1), "{curve:?}");
    assert!(curve.last().unwrap().1 > 0.18 && curve.last().unwrap().1 < 0.22);
    // the design point: 13.1-17.3 % (models.md 10, Eq. 10 for T_AFT 2300-2903 K)
    let design = curve.iter().find(|c| c.0 == 3.548e6).unwrap().1;
    assert!(design > 0.15 && design < 0.173, "{design}");

    let o = run(&["figures", "--list"]);
    assert!(text(&o).contains("riofrio-barth-fig11"));
    // with --only, --list lists those figures alone
    let o = run(&["figures", "--only", "tian-fig3", "--list"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(text(&o).lines().count(), 1, "{}", text(&o));
    assert!(text(&o).contains("tian-fig3 "), "{}", text(&o));
    let o = run(&["figures", "--only", "riofrio-barth-fig5", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("no such figure"), "{}", text(&o));

    // --only remakes its figure's section and keeps every other figure's, in order
    let o = run(&["figures", "--only", "riofrio-barth-fig4", "--out", s(&out)]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("keeping the sections of 9 other figures made before"),
        "{t}"
    );
    let again = std::fs::read_to_string(out.join("figures.md")).unwrap();
    assert_eq!(again, md, "the remade section is the same, so is the file");
    // a section written before the markers is found by its heading, and gets its marker
    let old = md.replace("<!-- figure: tian-fig12 -->\n", "");
    std::fs::write(out.join("figures.md"), &old).unwrap();
    let o = run(&["figures", "--only", "riofrio-barth-fig4", "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(out.join("figures.md")).unwrap(), md);
}

/// An optimisation without `--constraint` whose evaluations all failed says so, with the first
/// failure's reason (it ended "no evaluated design satisfies the constraints", of which there
/// were none). Here every point of the search lies beyond the 9 mm travel.
#[test]
fn optimize_without_constraints_says_why_nothing_was_found() {
    let d = TempDir::new("opt-all-failed");
    let out = d.join("opt");
    let o = run(&[
        "optimize",
        "--preset",
        "tian2009",
        "--objective",
        "frequency_hz",
        "--maximize",
        "--vary",
        "piston.initial_position=8mm..20mm",
        "--max-evals",
        "3",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(
            "error: no optimum: every evaluation failed; the first (eval 0): \
             `piston.initial_position` = 14 mm: must lie strictly inside the travel (0, 9 mm); \
             3 evaluations, "
        ) && !t.contains("constraints"),
        "{t}"
    );
    assert!(out.join("history.csv").exists());
}

/// An optimisation whose constraint no design meets names the design that came closest and
/// what it missed by (it said only "no evaluated design satisfies the constraints … see
/// history.csv"): riofrio-barth's η_sys is about 16 %, nowhere near 90 %.
#[test]
fn an_infeasible_optimisation_names_the_closest_design() {
    let d = TempDir::new("opt-infeasible");
    let out = d.join("opt");
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=200g..300g",
        "--constraint",
        "eta_sys>=90 %",
        "--max-evals",
        "4",
        "--quiet",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains(
            "error: no optimum: no evaluated design satisfies the constraints; 4 evaluations, "
        ) && t.contains(", missed eta_sys = 1")
            && t.contains(" % against eta_sys>=90 %"),
        "{t}"
    );
    // the closest design is the heaviest piston the range allows: the constraint may be met
    // beyond it, which the message says
    assert!(
        t.contains(
            "(with piston.mass = 300 g on the upper end of its range: the constraints may be met beyond it; widen the range); see "
        ),
        "{t}"
    );
}

/// A range without a unit on a field that has one is read in SI, and the sweep says so, as
/// `simulate` does of a scenario's bare numbers; a dimensionless field's range gets no note.
#[test]
fn a_bare_range_on_a_dimensional_field_is_noted() {
    let d = TempDir::new("bare-range");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.stroke=0.09..0.1:2",
        "--vary",
        "combustion.equivalence_ratio=0.9..1:2",
        "--out",
        s(&d.join("sw")),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("note: --vary piston.stroke=0.09..0.1:2 has no unit and is read in SI, as 90 mm to 100 mm"),
        "{t}"
    );
    assert!(
        !t.contains("--vary combustion.equivalence_ratio=0.9..1:2 has no unit"),
        "{t}"
    );
}

/// An optimisation run again into its folder replaces the earlier one, and says so; an
/// analysis sent to a sweep's folder writes beside it, and says that.
#[test]
fn replacing_an_optimisation_or_writing_beside_a_sweep_is_noted() {
    let d = TempDir::new("replace-opt");
    let out = d.join("opt");
    let opt = || {
        run(&[
            "optimize",
            "--preset",
            "riofrio-barth",
            "--objective",
            "eta_sys",
            "--maximize",
            "--vary",
            "piston.initial_position=1.5mm..4mm",
            "--max-evals",
            "5",
            "--out",
            s(&out),
        ])
    };
    let o = opt();
    assert!(o.status.success(), "{}", text(&o));
    assert!(!text(&o).contains("earlier optimisation"), "{}", text(&o));
    let o = opt();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("holds an earlier optimisation (optimum.json, optimum.toml, history.csv); this run replaces it"),
        "{}",
        text(&o)
    );
    let sw = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "combustion.equivalence_ratio=0.9..1:2",
        "--out",
        s(&sw),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&["analyze", "performance-map", "--out", s(&sw)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("holds a sweep (sweep.json); this analysis wrote its files beside it"),
        "{}",
        text(&o)
    );
}

/// A sweep whose HCCI case ran out of cycles before its cycle repeated says so, and its
/// console summary ("largest at case …") leaves it out while another case converged (it
/// picked the unconverged case as the best without a word).
#[test]
fn unconverged_cases_are_noted_and_left_out_of_the_best() {
    let d = TempDir::new("unconverged");
    let out = d.join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "tian2009",
        "--vary",
        "simulation.max_cycles=5..25:2",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("note: 1 case(s) did not converge (converged = 0 in results.csv)")
            && t.contains("the ranges below leave them out")
            && t.contains("(largest at case 1: simulation.max_cycles = 25)")
            && !t.contains("at case 0"),
        "{t}"
    );
}

/// A search box whose end the field checks refuse is warned of before the search (`sweep`
/// warned of the same range; `optimize` took it without a word and spent evaluations there).
#[test]
fn an_optimisation_box_beyond_a_field_limit_is_warned_of() {
    let d = TempDir::new("opt-refused-bound");
    let out = d.join("opt");
    let o = run(&[
        "optimize",
        "--preset",
        "riofrio-barth",
        "--objective",
        "eta_sys",
        "--maximize",
        "--vary",
        "piston.mass=-200g..300g",
        "--max-evals",
        "3",
        "--out",
        s(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("warning: --vary piston.mass=-200g..300g: the bound -200 g is refused by the scenario's field checks (`piston.mass` = -200 g: must be greater than zero)")
            && !t.contains("the bound 300 g"),
        "{t}"
    );
}

/// `--warm-start` runs the HCCI base to its limit cycle and starts every case there: designs
/// next to the preset that stall from rest (Annand's mean piston speed at 4.5 m/s stalls in
/// cycle 2, docs/presets/tian2009.md "Start-up") run, and a design that starts either way
/// reaches the same limit cycle.
#[test]
fn a_warm_start_runs_the_cases_from_the_base_limit_cycle() {
    let d = TempDir::new("warm");
    let sweep = |out: &Path, warm: bool| {
        let mut args = vec![
            "sweep",
            "--preset",
            "tian2009",
            "--vary",
            "cylinder.heat_transfer.mean_piston_speed=3m/s..4.5m/s:2",
            "--out",
            s(out),
            "--no-plots",
            "--threads",
            "1",
        ];
        if warm {
            args.push("--warm-start");
        }
        run(&args)
    };
    let (cold, warm) = (d.join("cold"), d.join("warm"));
    let o = sweep(&cold, false);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("1 of 2 failed"), "{t}");
    assert!(
        t.contains("1 case(s) did not start from rest") && t.contains("--warm-start"),
        "{t}"
    );
    let o = sweep(&warm, true);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("warm start: the base converged at cycle")
            && t.contains("sweep of preset tian2009 (warm start from its cycle")
            && t.contains("0 of 2 failed"),
        "{t}"
    );
    assert!(!t.contains("did not start from rest"), "{t}");
    let (c, w) = (
        csv(&cold.join("results.csv")),
        csv(&warm.join("results.csv")),
    );
    let cell = |rows: &[Vec<String>], row: usize, name: &str| -> f64 {
        rows[row][col(rows, name)].parse().unwrap()
    };
    assert_eq!(cell(&w, 2, "converged"), 1.0);
    // the same design's limit cycle from rest and from the base's: the runs stop when five
    // cycles in a row change by less than 1e-3, so they agree to a few 1e-3 at most
    for k in ["indicated_power", "frequency_hz", "indicated_efficiency"] {
        let (a, b) = (cell(&c, 1, k), cell(&w, 1, k));
        assert!(
            (a - b).abs() <= 3e-3 * a.abs(),
            "{k}: {a} from rest, {b} warm"
        );
    }
    // the folder's scenario is the base's limit cycle, to rerun or resume from
    let base = std::fs::read_to_string(warm.join("scenario.toml")).unwrap();
    assert!(base.contains("[restart.state]"), "{base}");

    // what a warm start cannot do is refused before anything runs or is made
    for (args, says) in [
        (
            vec![
                "--preset",
                "riofrio-barth",
                "--vary",
                "piston.mass=200g..300g:2",
            ],
            "is for the HCCI engine",
        ),
        (
            vec![
                "--preset",
                "tian2009",
                "--vary",
                "piston.initial_position=6mm..7mm:2",
            ],
            "with --warm-start every case starts from the base's limit cycle",
        ),
    ] {
        let out = d.join("refused");
        let mut a = vec!["sweep", "--warm-start", "--out", s(&out)];
        a.extend(args);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(says), "{}", text(&o));
        assert!(!out.exists());
    }
    let restarted = warm.join("scenario.toml");
    let o = run(&[
        "optimize",
        s(&restarted),
        "--warm-start",
        "--maximize",
        "--objective",
        "indicated_power",
        "--vary",
        "piston.mass=4.5g..5.5g",
        "--out",
        s(&d.join("opt")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("starts from its [restart] state already"),
        "{}",
        text(&o)
    );
}

/// What a warm-started sweep says of its cases: one that strikes its stop in every cycle
/// (an 8 mm compressor absorbs too little of the expansion: the end stop) is told that more
/// cycles do not help, not to raise `simulation.max_cycles`; a skip-fire case (a 1400 N/m
/// spring: three oscillations per fired cycle) is named; a folder the sweep cannot use is
/// refused before the base runs; and a warm sweep resumed without the flag is told to add it.
#[test]
fn a_warm_sweep_tells_its_stop_strikers_skip_fire_and_resume() {
    let d = TempDir::new("warm-notes");
    let warm = |vary: &str, out: &Path, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "--preset",
            "tian2009",
            "--warm-start",
            "--vary",
            vary,
            "--out",
            s(out),
            "--no-plots",
        ];
        args.extend(extra);
        run(&args)
    };
    let o = warm("compressor.bore=8mm..10mm:2", &d.join("bore"), &[]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("1 case(s) did not converge")
            && t.contains("it strikes the head or the end stop in (nearly) every cycle")
            && t.contains("more cycles do not help"),
        "{t}"
    );
    assert!(!t.contains("raise simulation.max_cycles"), "{t}");
    let o = warm(
        "spring.stiffness=1400N/m..1800N/m:2",
        &d.join("spring"),
        &[],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("1 case(s) skip-fire"), "{t}");
    // a file as --out: refused before the base's run
    let file = d.join("a-file");
    std::fs::write(&file, "mine").unwrap();
    let o = warm("piston.mass=5g..5g:1", &file, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!text(&o).contains("warm start:"), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    // a warm sweep resumed without the flag
    let o = run(&[
        "sweep",
        "--preset",
        "tian2009",
        "--vary",
        "cylinder.heat_transfer.mean_piston_speed=3m/s..4.5m/s:2",
        "--out",
        s(&d.join("spring")),
        "--resume",
        "--no-plots",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("add --warm-start"), "{}", text(&o));
}
