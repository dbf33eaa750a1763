//! `simulate` into a folder that holds an earlier run's results leaves none of them beside the
//! new ones: it removes its own output names first (never a user's file) and says so.

use std::path::Path;

mod common;
use common::{bin, preset_text, text, tmp};

fn simulate(args: &[&str], out: &Path) -> (i32, String) {
    let o = bin()
        .arg("simulate")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (o.status.code().unwrap_or(-1), text(&o))
}

/// A stalled run (500 g piston, no complete cycle) into the folder of a converged one: the
/// converged run's per-cycle plots and restart.toml are gone, its cycles.csv is rewritten as a header without
/// rows, the user's own files stay, and a note names what was removed.
#[test]
fn a_stalled_run_leaves_no_file_of_the_converged_run_before_it() {
    let dir = tmp("stale-hcci");
    let out = dir.join("D");
    let (code, t) = simulate(&["--preset", "tian2009"], &out);
    assert_eq!(code, 0, "{t}");
    assert!(out.join("cycles.csv").exists());
    let stale = [
        "cycles.png",
        "cycles.svg",
        "pressure_cycle.png",
        "pressure_cycle.svg",
        "pv_cylinder.png",
        "pv_cylinder.svg",
        // (a run with no complete cycle has no state to restart from)
        "restart.toml",
    ];
    for f in stale {
        assert!(out.join(f).exists(), "{f}");
    }
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("cycles_mine.csv"), "mine").unwrap();
    let file = dir.join("stall.toml");
    let base = preset_text("tian2009");
    assert!(base.contains("mass = \"5 g\""));
    std::fs::write(
        &file,
        base.replacen("mass = \"5 g\"", "mass = \"500 g\"", 1),
    )
    .unwrap();
    let (code, t) = simulate(&[file.to_str().unwrap()], &out);
    // (a stalled engine exits 1, with its run written)
    assert_eq!(code, 1, "{t}");
    assert!(t.contains("status stalled"), "{t}");
    for f in stale {
        assert!(
            !out.join(f).exists(),
            "{f} of the earlier run survived: {t}"
        );
    }
    assert!(
        t.contains("note: removed 7 files of an earlier run") && t.contains("pv_cylinder.png"),
        "{t}"
    );
    // rewritten files are not "removed": the note lists only what this run does not write
    let listed: Vec<&str> = t
        .lines()
        .find_map(|l| l.split_once("does not write: ").map(|(_, list)| list))
        .expect("the note's list")
        .split(", ")
        .collect();
    assert_eq!(listed.len(), 7, "{listed:?}");
    for rewritten in [
        "summary.json",
        "cycles.csv",
        "timeseries.csv",
        "piston.png",
        "reed.svg",
    ] {
        assert!(
            !listed.contains(&rewritten),
            "{rewritten} listed: {listed:?}"
        );
    }
    for f in ["summary.json", "timeseries.csv", "piston.png", "reed.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("cycles.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1,
        "the earlier run's rows survived: {csv}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(out.join("cycles_mine.csv").exists());
    // a run into a fresh folder, or one that rewrites every file, has nothing to note
    let (code, t) = simulate(&[file.to_str().unwrap()], &out);
    assert_eq!(code, 1, "{t}");
    assert!(!t.contains("note: removed"), "{t}");
}

/// An HCCI run into the folder of a free-piston-compressor run: none of the compressor's
/// tables and plots (shots.csv, pressures, P-V of both sides, reservoir) remain, and the
/// events.csv both kinds write is the engine's.
#[test]
fn a_run_of_another_kind_leaves_no_file_of_the_first() {
    let out = tmp("stale-kind").join("D");
    let (code, t) = simulate(&["--preset", "riofrio-barth-experiment-run"], &out);
    assert_eq!(code, 0, "{t}");
    let fpc_only = [
        "shots.csv",
        "pressures.png",
        "pv_combustion.svg",
        "pv_compressor.png",
        "reservoir.png",
    ];
    for f in fpc_only {
        assert!(out.join(f).exists(), "{f}");
    }
    let (code, t) = simulate(&["--preset", "tian2009", "--quiet"], &out);
    assert_eq!(code, 0, "{t}");
    for f in fpc_only {
        assert!(!out.join(f).exists(), "{f}");
    }
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(
        events.contains(",hcci,trapped,") && !events.contains("full-expansion"),
        "{events}"
    );
    // --quiet prints only errors, the note included
    assert!(t.is_empty(), "{t}");
}

/// A run is not written into a sweep's folder (its files would sit among the cases' results,
/// and the sweep's resume would not know them): refused, naming the sweep's file and a folder
/// of its own, with nothing written.
#[test]
fn a_run_into_a_sweep_folder_is_refused() {
    let dir = tmp("stale-sweep");
    let o = bin()
        .args([
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=0.3kg..0.4kg:2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let before: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    let (code, t) = simulate(&["--preset", "riofrio-barth"], &dir);
    assert_eq!(code, 2, "{t}");
    assert!(
        t.contains("holds a sweep (sweep.json") && t.contains("run"),
        "{t}"
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), before.len());
    assert!(!dir.join("summary.json").exists());
}

/// An analysis and a run sent to the same folder keep each other's files (their names differ)
/// and each says the folder holds the other's: the analysis names the run's summary, the run
/// lists the analysis's tables and figures (a user's own scenario file is not listed).
#[test]
fn an_analysis_and_a_run_in_one_folder_note_each_other() {
    let out = tmp("stale-analysis").join("D");
    let (code, t) = simulate(&["--preset", "riofrio-barth"], &out);
    assert_eq!(code, 0, "{t}");
    std::fs::write(out.join("mine.toml"), "# a user's scenario").unwrap();
    let o = bin()
        .args(["analyze", "performance-map", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains(
            "holds a `simulate` run (summary.json); this analysis wrote its files beside it"
        ),
        "{t}"
    );
    assert!(out.join("summary.json").exists() && out.join("performance_map.csv").exists());
    let (code, t) = simulate(&["--preset", "riofrio-barth"], &out);
    assert_eq!(code, 0, "{t}");
    let note = t
        .lines()
        .find(|l| l.contains("also holds"))
        .unwrap_or_else(|| panic!("no note: {t}"));
    assert!(
        note.contains("3 result files this run did not write")
            && note.contains("performance_map.csv, performance_map.png, performance_map.svg"),
        "{note}"
    );
    assert!(!note.contains("mine.toml"), "{note}");
    assert!(out.join("performance_map.csv").exists());
    // quiet runs print neither note
    let o = bin()
        .args(["analyze", "performance-map", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    let (code, t) = simulate(&["--preset", "riofrio-barth", "--quiet"], &out);
    assert_eq!(code, 0, "{t}");
    assert!(t.is_empty(), "{t}");
}

/// `simulate DIR/restart.toml --out DIR`, continuing a run in its own folder: the input is
/// replaced by the new run's restart state, and said so; a run of it that stalls (and so
/// writes no restart state) keeps the input as it was instead of removing it with the rest.
#[test]
fn a_restart_continued_in_its_own_folder_keeps_or_replaces_its_input_and_says_which() {
    let out = tmp("stale-restart").join("D");
    let (code, t) = simulate(&["--preset", "tian2009", "--quiet"], &out);
    assert_eq!(code, 0, "{t}");
    let input = out.join("restart.toml");
    let first = std::fs::read_to_string(&input).unwrap();
    let (code, t) = simulate(&[input.to_str().unwrap()], &out);
    assert_eq!(code, 0, "{t}");
    assert!(
        t.contains("this run's scenario, is replaced by this run's own"),
        "{t}"
    );
    let second = std::fs::read_to_string(&input).unwrap();
    assert_ne!(first, second);
    // the same state with a piston too heavy to keep running: it stalls, and the input stays
    assert!(second.contains("mass = \"5 g\""), "{second}");
    let heavy = second.replacen("mass = \"5 g\"", "mass = \"500 g\"", 1);
    std::fs::write(&input, &heavy).unwrap();
    let (code, t) = simulate(&[input.to_str().unwrap()], &out);
    assert_eq!(code, 1, "{t}");
    assert!(t.contains("this run's scenario, is kept as it was"), "{t}");
    assert_eq!(std::fs::read_to_string(&input).unwrap(), heavy);
}
