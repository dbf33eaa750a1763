//! Input told as bad input, at once and by its name: an `--out` of `sweep` and `optimize` that
//! cannot be used (exit 2, with the path and the system's reason, before any case or
//! evaluation runs), as every other command's; a compressor's `combustion.burn_duration`
//! outside 0 or 1 µs to 1 s. And an HCCI run that its end time stops before its first cycle
//! completes writes what it computed, warns, and exits 1.

use std::path::Path;
use std::process::Output;

mod common;
use common::{bin, text, tmp};

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `sweep --out` below a file, with a name too long, or where no file can be made (`/proc`):
/// exit 2 with the path and the system's reason, as `simulate` says it (it was exit 1, "error:
/// DIR: Not a directory", once the sweep had started). A `--resume` into a missing folder is
/// still refused as nothing to resume, and makes no folder.
#[test]
fn a_sweep_out_that_cannot_be_used_is_bad_input() {
    let d = tmp("sweep-out");
    std::fs::write(d.join("afile"), "mine").unwrap();
    let below = d.join("afile").join("sub");
    let long = d.join("x".repeat(300));
    let mut cases = vec![
        (below.clone(), "cannot create the folder: Not a directory"),
        (long, "cannot create the folder: File name too long"),
        (d.join("afile"), "is a file, not a folder"),
    ];
    if cfg!(target_os = "linux") {
        cases.push((
            Path::new("/proc/self").to_path_buf(),
            "cannot write into the folder: ",
        ));
        cases.push((
            Path::new("/proc/x").to_path_buf(),
            "cannot create the folder: No such file or directory",
        ));
    }
    for (out, why) in &cases {
        let o = run(&[
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g:2",
            "--out",
            s(out),
            "--no-plots",
        ]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {t}", out.display());
        assert!(
            t.contains(&format!("--out {}: {why}", out.display())),
            "{}: {t}",
            out.display()
        );
        // before the sweep: nothing announced, no case run
        assert!(!t.contains("sweep of preset"), "{t}");
    }
    assert_eq!(std::fs::read_to_string(d.join("afile")).unwrap(), "mine");
    let missing = d.join("missing").join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&missing),
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("nothing to resume"), "{}", text(&o));
    assert!(!d.join("missing").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// `optimize --out` that cannot be used is refused before the first evaluation (it ran the
/// whole search and then refused the folder, the search lost); a folder the check had to make
/// is removed again when a later check refuses the input, so a refusal leaves none behind.
#[test]
fn an_optimize_out_that_cannot_be_used_is_refused_before_the_search() {
    let d = tmp("optimize-out");
    std::fs::write(d.join("afile"), "mine").unwrap();
    let below = d.join("afile").join("sub");
    let args = |out: &Path, evals: &str| {
        run(&[
            "optimize",
            "--preset",
            "riofrio-barth",
            "--objective",
            "eta_sys",
            "--maximize",
            "--vary",
            "piston.mass=200g..300g",
            "--max-evals",
            evals,
            "--out",
            s(out),
        ])
    };
    let o = args(&below, "4");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(&format!(
            "--out {}: cannot create the folder: Not a directory",
            below.display()
        )),
        "{t}"
    );
    assert!(!t.contains("eval "), "the search ran: {t}");
    assert!(!t.contains("optimize eta_sys of"), "{t}");
    // refused after the folder check (too few evaluations): the folders made to probe it are gone
    let nested = d.join("new").join("a").join("b");
    let o = args(&nested, "0");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--max-evals = 0"), "{t}");
    assert!(!d.join("new").exists(), "the refusal left a folder behind");
    let _ = std::fs::remove_dir_all(&d);
}

/// The compressor's `combustion.burn_duration` is 0 (burned at once) or 1 µs to 1 s, told with
/// the field, the value and the range before anything is written (1e-14 s passed and then
/// stopped the solver at the spark with "step size too small", exit 1; -1 ms was told only
/// "must be zero or greater"); 0 and 1 µs run.
#[test]
fn a_compressor_burn_duration_is_0_or_1_us_to_1_s() {
    let d = tmp("burn-duration");
    let from = "burn_duration = \"4 ms\"";
    for (value, shown, typo) in [
        ("\"1e-14 s\"", "10 fs", None),
        ("\"0.5 us\"", "500 ns", Some("500 µs")),
        ("\"2 s\"", "2 s", Some("2 ms")),
        ("4", "4 s", Some("4 ms")),
        // a negative one is told the whole rule, not only "zero or greater"
        ("\"-1 ms\"", "-1 ms", None),
    ] {
        let file = common::edited_preset(
            "riofrio-barth-experiment",
            &d,
            "bad",
            &[(from, &format!("burn_duration = {value}"))],
        );
        let out = d.join("bad");
        let o = run(&["simulate", &file, "--out", s(&out)]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{value}: {t}");
        assert!(
            t.contains(&format!(
                "`combustion.burn_duration` = {shown}: must be 0 (the charge burned at once at \
                 the spark, at constant volume) or lie between 1 µs and 1 s"
            )),
            "{value}: {t}"
        );
        match typo {
            Some(x) => assert!(t.contains(&format!("a unit typo, {x} meant?")), "{t}"),
            None => assert!(!t.contains("unit typo"), "{t}"),
        }
        assert!(!t.contains("step size"), "{t}");
        assert!(
            !out.exists(),
            "{value}: the refusal wrote {}",
            out.display()
        );
    }
    for value in ["\"0 s\"", "\"1 us\""] {
        let file = common::edited_preset(
            "riofrio-barth-experiment",
            &d,
            "good",
            &[(from, &format!("burn_duration = {value}"))],
        );
        let o = run(&["simulate", &file, "--out", s(&d.join("good")), "--quiet"]);
        assert!(o.status.success(), "{value}: {}", text(&o));
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// An HCCI run whose `simulation.end_time` (10 ms, three nominal periods of tian2009) ends it
/// before its first cycle completes (at 25.5 ms) has no operating point: it writes what it
/// computed (summary.json, the time series, the events, cycles.csv's header), warns on the
/// console and in `warnings` that no cycle completed and its cycle metrics are null, and exits
/// 1 as an engine that stopped does (it exited 0 with only "no complete cycle"). One that
/// completes a cycle before its end time (30 ms) is a result, exit 0, as before.
#[test]
fn an_hcci_run_that_ends_before_its_first_cycle_warns_and_exits_1() {
    let d = tmp("no-cycle");
    let file = common::edited_preset(
        "tian2009",
        &d,
        "short",
        &[("end_time = \"1 s\"", "end_time = \"10 ms\"")],
    );
    for quiet in [false, true] {
        let out = d.join(if quiet { "quiet" } else { "out" });
        let mut args = vec!["simulate", &file, "--out", s(&out)];
        if quiet {
            args.push("--quiet");
        }
        let o = run(&args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(1), "{t}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(
                "error: no engine cycle completed before simulation.end_time ended the run \
                 (10 ms simulated), so it has no cycle metrics (null in summary.json); raise it"
            ),
            "{t}"
        );
        assert!(err.contains(&format!("is in {}", out.display())), "{t}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["status"], "end-time", "{summary}");
        assert_eq!(summary["cycles"], 0, "{summary}");
        assert!(summary["frequency_hz"].is_null() && summary["indicated_power"].is_null());
        let w = summary["warnings"][0].as_str().unwrap();
        assert!(
            w.starts_with(
                "no engine cycle completed (trapping to trapping) in the 10 ms simulated before \
                 simulation.end_time ended the run (3.0 nominal periods of 300 Hz)"
            ) && w.ends_with("raise simulation.end_time"),
            "{w}"
        );
        if !quiet {
            assert!(t.contains(&format!("  warning: {w}")), "{t}");
            assert!(t.contains("timeseries.csv (the whole run)"), "{t}");
        }
        // what was computed is written
        for f in ["timeseries.csv", "events.csv", "cycles.csv", "piston.png"] {
            assert!(out.join(f).is_file(), "{f} missing: {t}");
        }
        let rows = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        assert!(rows.lines().count() > 100, "{} rows", rows.lines().count());
        // no cycle to continue from
        assert!(!out.join("restart.toml").exists());
    }
    let file = common::edited_preset(
        "tian2009",
        &d,
        "first",
        &[("end_time = \"1 s\"", "end_time = \"30 ms\"")],
    );
    let o = run(&["simulate", &file, "--out", s(&d.join("first")), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&d);
}
