//! `simulate` never loses what it computed: a file that cannot be written costs itself alone
//! (the others are written, the console report is printed, the failure is named with why, the
//! exit code is 1); an `--out` that cannot be used is refused as bad input (exit 2) before the
//! run; results the model cannot vouch for are warned of; and a run of millions of steps writes
//! a bounded time series.

use std::path::Path;
use std::process::Output;

mod common;
use common::{bin, text, tmp};

fn simulate(args: &[&str], out: &Path) -> Output {
    bin()
        .arg("simulate")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// A compressor run whose `timeseries.csv` and `piston.svg` cannot be written (a folder of
/// each name is in the way, as a full disk or a size limit would stop them): the summary,
/// the events, the other plots and `piston.png` are written, the console report is printed,
/// `summary.json` names the two files in `unwritten_files`, and the error names both with
/// the system's reason; exit 1. The folders in the way are left alone.
#[test]
fn a_compressor_file_that_cannot_be_written_costs_itself_alone() {
    let out = tmp("unwritable-fpc");
    std::fs::create_dir(out.join("timeseries.csv")).unwrap();
    std::fs::create_dir(out.join("piston.svg")).unwrap();
    let o = simulate(&["--preset", "riofrio-barth"], &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    // the console report, before the big files were tried
    assert!(stdout.contains("eta_sys 15.96 %"), "{t}");
    assert!(stdout.contains("energy balance residual"), "{t}");
    assert!(
        stdout.contains("not written: timeseries.csv, piston.svg"),
        "{t}"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("error: 2 outputs could not be written into"),
        "{t}"
    );
    assert!(err.contains("timeseries.csv: Is a directory"), "{t}");
    assert!(err.contains("piston.svg: "), "{t}");
    for f in [
        "summary.json",
        "events.csv",
        "pressures.png",
        "pressures.svg",
        "pv_combustion.png",
        "pv_compressor.svg",
        "piston.png",
        "reservoir.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing: {t}");
    }
    assert!(out.join("timeseries.csv").is_dir() && out.join("piston.svg").is_dir());
    let s = summary(&out);
    assert_eq!(s["status"], "ok");
    let unwritten: Vec<&str> = s["unwritten_files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u["file"].as_str().unwrap())
        .collect();
    assert_eq!(unwritten, ["timeseries.csv", "piston.svg"], "{s}");
    assert!(s["unwritten_files"][0]["error"]
        .as_str()
        .unwrap()
        .contains("Is a directory"));
    // (no file of the run's own is left half-written, nor the rewrite's own)
    assert!(!out.join(".summary.json.part").exists());
}

/// An HCCI run whose `summary.json` and `timeseries.csv` cannot be written: `cycles.csv`,
/// `events.csv`, `restart.toml` and the plots are written all the same, the console report
/// is printed, and the error names both; exit 1.
#[test]
fn an_hcci_file_that_cannot_be_written_costs_itself_alone() {
    let out = tmp("unwritable-hcci");
    std::fs::create_dir(out.join("summary.json")).unwrap();
    std::fs::create_dir(out.join("timeseries.csv")).unwrap();
    let o = simulate(&["--preset", "tian2009"], &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("status converged"), "{t}");
    assert!(stdout.contains("energy residual: run"), "{t}");
    assert!(
        stdout.contains("not written: summary.json, timeseries.csv"),
        "{t}"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("summary.json: Is a directory"), "{t}");
    assert!(err.contains("timeseries.csv: Is a directory"), "{t}");
    for f in [
        "cycles.csv",
        "events.csv",
        "restart.toml",
        "pressure_cycle.png",
        "pv_cylinder.svg",
        "piston.png",
        "reed.svg",
        "cycles.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing: {t}");
    }
}

/// An existing `--out` folder that cannot be written into is refused before the run (exit 2,
/// as bad input), with the path and the system's reason: `/proc/self` on Linux (root too cannot
/// create a file there), and a folder without write permission where the permissions hold
/// (they do not for root, which the test then notes and skips).
#[test]
fn an_out_folder_that_cannot_be_written_into_is_refused_before_the_run() {
    let refused = |out: &Path| {
        let o = simulate(&["--preset", "tian2009"], out);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains(&format!(
                "--out {}: cannot write into the folder: ",
                out.display()
            )),
            "{t}"
        );
        // before the run: nothing of it was started
        assert!(!t.contains("running tian2009"), "{t}");
    };
    if cfg!(target_os = "linux") {
        refused(Path::new("/proc/self"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let d = tmp("read-only-out");
        let ro = d.join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        if std::fs::write(ro.join("probe"), "x").is_ok() {
            eprintln!(
                "note: the permissions of {} are not enforced here (running as root?): the read-only case is not tested",
                ro.display()
            );
        } else {
            refused(&ro);
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// Every `--out` that cannot be used is bad input (exit 2) with the path and the system's
/// reason, for the commands that make their folder with `out_folder`: a folder below a file
/// ("Not a directory"), a name longer than the system takes, a place that takes no folders
/// (`/proc`). (`sweep` and `optimize`: `robust2.rs`.)
#[test]
fn every_out_that_cannot_be_created_is_bad_input() {
    let d = tmp("out-cannot-be-created");
    std::fs::write(d.join("afile"), "mine").unwrap();
    let below_a_file = d.join("afile").join("sub");
    let below = below_a_file.to_str().unwrap();
    let commands = |f: &str| -> Vec<Vec<String>> {
        let v: &[&[&str]] = &[
            &["simulate", "--preset", "riofrio-barth", "--out", f],
            &["design", "hcci", "--out", f],
            &["analyze", "leakage", "--out", f],
        ];
        v.iter()
            .map(|a| a.iter().map(|s| s.to_string()).collect())
            .collect()
    };
    for args in commands(below) {
        let o = bin().args(&args).output().unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
        assert!(
            t.contains(&format!(
                "--out {below}: cannot create the folder: Not a directory"
            )),
            "{args:?}: {t}"
        );
    }
    let long = d.join("x".repeat(300));
    let long = long.to_str().unwrap();
    let mut cases = vec![(long.to_string(), "File name too long")];
    if cfg!(target_os = "linux") {
        cases.push(("/proc/x".to_string(), "No such file or directory"));
    }
    for (out, why) in cases {
        let o = simulate(&["--preset", "riofrio-barth"], Path::new(&out));
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{out}: {t}");
        assert!(
            t.contains(&format!("--out {out}: cannot create the folder: {why}")),
            "{t}"
        );
    }
    assert_eq!(std::fs::read_to_string(d.join("afile")).unwrap(), "mine");
}

/// A piston far faster than the gas's speed of sound (a 1 µg piston: 115 km/s) is warned of,
/// on the console and in `summary.json`'s `warnings`, with what does not hold and the field to
/// check; the preset's 7.3 m/s is not.
#[test]
fn a_piston_faster_than_the_model_holds_for_is_warned_of() {
    let d = tmp("fast-piston");
    let file = common::edited_preset(
        "riofrio-barth",
        &d,
        "s",
        &[("mass = \"250 g\"", "mass = \"1 ug\"")],
    );
    let out = d.join("out");
    let o = simulate(&[&file], &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    let s = summary(&out);
    let w = s["warnings"][0].as_str().unwrap();
    assert!(
        w.starts_with("shot 1's piston reached 115345 m/s: above 100 m/s"),
        "{w}"
    );
    assert!(
        w.contains("speed of sound is 346 m/s") && w.contains("quasi-static"),
        "{w}"
    );
    assert!(w.contains("piston.mass (now 1 µg)"), "{w}");
    assert!(t.contains(&format!("  warning: {w}")), "{t}");
    let out = d.join("preset");
    let o = simulate(&["--preset", "riofrio-barth"], &out);
    assert!(o.status.success());
    assert_eq!(summary(&out)["warnings"], serde_json::json!([]));
}

/// A shot whose energy audit closes only to 8e-5 (a piston held by 1 MN of friction until
/// its step limit) is warned of as not to be trusted, with the tolerance to tighten, on the
/// console and in `warnings`.
#[test]
fn a_shot_whose_energy_audit_does_not_close_is_warned_of() {
    let d = tmp("open-audit-fpc");
    let file = common::edited_preset(
        "riofrio-barth",
        &d,
        "s",
        &[
            (
                "restitution = 0.0 ",
                "coulomb_friction = \"1e6 N\"\nrestitution = 0.0 ",
            ),
            ("rtol = 1e-9", "rtol = 1e-9\nmax_steps = 2000"),
        ],
    );
    let out = d.join("out");
    let o = simulate(&[&file], &out);
    let t = text(&o);
    // (the step limit fails the run)
    assert_eq!(o.status.code(), Some(1), "{t}");
    let s = summary(&out);
    let r = s["energy_balance_residual"].as_f64().unwrap();
    assert!(r > 1e-6 && r < 1e-3, "{r}");
    let w: Vec<&str> = s["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("energy audit does not close"))
        .collect();
    assert_eq!(w.len(), 1, "{s}");
    assert!(
        w[0].starts_with("shot 1's energy audit does not close: its relative residual (energy_balance_residual) is 8."),
        "{}",
        w[0]
    );
    assert!(
        w[0].contains("over the steps before the failure"),
        "{}",
        w[0]
    );
    assert!(
        w[0].contains("not to be trusted") && w[0].contains("simulation.rtol (now 1e-9"),
        "{}",
        w[0]
    );
    assert!(t.contains(&format!("  warning: {}", w[0])), "{t}");
}

/// A shot of 250 000 steps (held by friction until its step limit) writes every 6th step to
/// `timeseries.csv`, with the first and the last (and every event's state), says so on the
/// console and as `timeseries_stride`, and draws its plots from those rows; `--every-step`
/// writes them all.
#[test]
fn a_run_of_many_steps_writes_a_thinned_time_series() {
    let d = tmp("thinned");
    let file = common::edited_preset(
        "riofrio-barth",
        &d,
        "s",
        &[
            (
                "restitution = 0.0 ",
                "coulomb_friction = \"1e6 N\"\nrestitution = 0.0 ",
            ),
            ("rtol = 1e-9", "rtol = 1e-9\nmax_steps = 250000"),
        ],
    );
    let out = d.join("out");
    let o = simulate(&[&file], &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let s = summary(&out);
    assert_eq!(s["steps"], 250_000, "{s}");
    assert_eq!(s["timeseries_stride"], 6, "{s}");
    assert!(
        t.contains("note: the shot recorded 250001 steps: timeseries.csv has every 6th of them, 41668 rows"),
        "{t}"
    );
    assert!(t.contains("timeseries.csv (every 6th step)"), "{t}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(times.len(), 41_668);
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    assert!(out.join("piston.svg").metadata().unwrap().len() < 1_000_000);
    drop(csv);
    let o = simulate(&[&file, "--every-step"], &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("writing timeseries.csv: 250001 rows (--every-step)"),
        "{t}"
    );
    assert!(summary(&out).get("timeseries_stride").is_none());
    let rows = std::io::BufRead::lines(std::io::BufReader::new(
        std::fs::File::open(out.join("timeseries.csv")).unwrap(),
    ))
    .count();
    assert_eq!(rows, 250_002);
    let _ = std::fs::remove_dir_all(&d);
}

/// A file size limit (`ulimit -f`) is a write error like a full disk, not the end of the run:
/// SIGXFSZ is ignored, so the file that grows past the limit (the HCCI preset's
/// `timeseries.csv`, some 2 MB, against a limit of 200 KiB) is removed and named in
/// `unwritten_files`, the others are written, exit 1. (The signal's default action killed the
/// run, exit 153, and left a truncated `timeseries.csv` and no plots.)
#[cfg(unix)]
#[test]
fn a_file_size_limit_costs_the_file_alone() {
    use std::os::unix::process::CommandExt;
    let out = tmp("fsize-limit");
    let mut cmd = bin();
    cmd.args(["simulate", "--preset", "tian2009", "--out"])
        .arg(&out);
    // SAFETY: `setrlimit` is async-signal-safe and touches only the child's own limits.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 200 * 1024,
                rlim_max: 200 * 1024,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    let o = cmd.output().unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(!out.join("timeseries.csv").exists(), "{t}");
    assert!(out.join("cycles.csv").exists() && out.join("pressure_cycle.png").exists());
    let s = summary(&out);
    let unwritten: Vec<&str> = s["unwritten_files"]
        .as_array()
        .expect("unwritten_files")
        .iter()
        .filter_map(|f| f["file"].as_str())
        .collect();
    assert!(unwritten.contains(&"timeseries.csv"), "{unwritten:?}");
}
