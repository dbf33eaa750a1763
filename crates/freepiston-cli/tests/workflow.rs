//! A researcher's own designs, not the presets: what a run next to a start-up failure, a
//! setting far from the engine's running point or a piston at its stop tells its reader, and
//! `design hcci` for a slower, larger engine than the paper's.

use std::path::Path;
use std::process::Output;

mod common;
use common::{bin, text, tmp};

fn simulate(file: &str, out: &Path) -> Output {
    bin()
        .arg("simulate")
        .arg(file)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn warnings(out: &Path) -> Vec<String> {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    s["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

/// The preset with `simulation.nominal_frequency = 200 Hz` still runs at about 301 Hz, but
/// Annand's automatic mean piston speed is the nominal frequency's (2.12 instead of 3.18 m/s):
/// the heat loss of another engine. The run says so, in summary.json and on the console; the
/// preset itself (302.9 Hz against 300 Hz) is not warned of.
#[test]
fn a_nominal_frequency_far_from_the_running_one_is_warned_of() {
    let dir = tmp("nominal-200");
    let out = dir.join("run");
    let file = common::edited_preset(
        "tian2009",
        &dir,
        "s",
        &[(
            "nominal_frequency = \"300 Hz\"",
            "nominal_frequency = \"200 Hz\"",
        )],
    );
    let o = simulate(&file, &out);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let w = warnings(&out);
    let hit = w
        .iter()
        .find(|w| w.contains("from simulation.nominal_frequency (200.0 Hz)"))
        .unwrap_or_else(|| panic!("{w:?}"));
    assert!(
        hit.contains("Annand's automatic mean piston speed") && hit.contains("2.12 m/s"),
        "{hit}"
    );
    assert!(t.contains("warning: the piston oscillates at 30"), "{t}");

    let out = tmp("nominal-300").join("run");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    // the preset's only warning is its ignition block's φ (fitted at 0.5, run at 0.75)
    let w = warnings(&out);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("equivalence ratio 0.75 lies outside the ignition block's fit range, 0.5 only: the ignition it predicts is extrapolated there")
            && w[0].contains("fit-ignition")
            && w[0].ends_with("56 µs after the n-dodecane kinetics do: docs/presets/tian2009.md)"),
        "{w:?}"
    );
}

/// Without Annand's correlation (an adiabatic cylinder) the nominal frequency sets no heat
/// loss, and a run far from it is not warned of; a sweep's case that a limit ends before its
/// first cycle completes is a failed case with why, as `simulate` exits 1 on it (the sweep
/// counted it ok, with empty metrics).
#[test]
fn no_annand_no_nominal_frequency_warning_and_a_cycleless_case_fails() {
    let dir = tmp("nominal-adiabatic");
    let out = dir.join("run");
    let file = common::edited_preset(
        "tian2009",
        &dir,
        "s",
        &[
            (
                "nominal_frequency = \"300 Hz\"",
                "nominal_frequency = \"250 Hz\"",
            ),
            ("model = \"annand\"", "model = \"adiabatic\""),
        ],
    );
    let o = simulate(&file, &out);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        !warnings(&out)
            .iter()
            .any(|w| w.contains("simulation.nominal_frequency")),
        "{:?}",
        warnings(&out)
    );

    let sweep = dir.join("sweep");
    let o = bin()
        .args([
            "sweep",
            "--preset",
            "tian2009",
            "--vary",
            "simulation.end_time=5ms..6ms:2",
            "--out",
        ])
        .arg(&sweep)
        .output()
        .unwrap();
    let t = text(&o);
    let csv = std::fs::read_to_string(sweep.join("results.csv")).unwrap();
    let failed = csv
        .lines()
        .filter(|l| {
            l.contains("no engine cycle completed before simulation.end_time ended the run")
        })
        .count();
    assert_eq!(failed, 2, "{t}\n{csv}");
}

/// A spring 6 % softer than the preset's does not start the engine from rest (stalled at
/// cycle 2): the run says that a failed start is not a design without a limit cycle and
/// points to a restart, and the console does not print the start-up cycle's efficiencies as
/// an operating point's (it printed "= – W, efficiency 5.3 %"): it prints them as
/// summary.json holds them, said to be of a cycle the engine did not repeat (it printed "–",
/// against summary.json's numbers).
#[test]
fn a_design_that_does_not_start_says_how_to_start_it() {
    let dir = tmp("no-start");
    let out = dir.join("run");
    let file = common::edited_preset(
        "tian2009",
        &dir,
        "s",
        &[("stiffness = \"1800 N/m\"", "stiffness = \"1700 N/m\"")],
    );
    let o = simulate(&file, &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        warnings(&out)
            .iter()
            .any(|w| w.contains("did not start from rest") && w.contains("restart.toml")),
        "{:?}",
        warnings(&out)
    );
    let unrepeated = " % (of a cycle the engine did not repeat)";
    let line = |start: &str| {
        t.lines()
            .find(|l| l.trim_start().starts_with(start))
            .unwrap_or_default()
            .to_string()
    };
    let (ind, air) = (line("indicated "), line("air power "));
    assert!(
        ind.contains("= – W, efficiency ") && ind.ends_with(unrepeated),
        "{t}"
    );
    assert!(
        air.ends_with("(Eq. 5) (of a cycle the engine did not repeat)"),
        "{t}"
    );
    // the console's numbers are summary.json's
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let eta = s["indicated_efficiency"].as_f64().expect("a number");
    assert!(
        ind.contains(&format!("efficiency {:.1}{unrepeated}", eta * 100.0)),
        "{ind}"
    );
}

/// A 9 mm compressor absorbs too little of the first firings' expansion: the piston strikes
/// its end stop in a start-up cycle and the run then converges. The converged run says that
/// it struck the stop, and where (it said nothing).
#[test]
fn a_run_whose_piston_struck_its_end_stop_says_so() {
    let dir = tmp("end-stop");
    let out = dir.join("run");
    let file = common::edited_preset(
        "tian2009",
        &dir,
        "s",
        &[("bore = \"10 mm\"", "bore = \"9 mm\"")],
    );
    let o = simulate(&file, &out);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        warnings(&out).iter().any(|w| w.starts_with(
            "the piston struck its end stop (piston.travel, 9 mm) in 1 cycle(s), first in cycle"
        ) && w
            .contains("during the start-up (the limit cycle is clear of it")),
        "{:?}",
        warnings(&out)
    );
}

/// `design hcci` for a 10 mm bore at 200 Hz: the scaled base stalls at the base's nominal
/// 300 Hz but runs (at about 302 Hz) probed at the target's, and the shared frequency ratio's
/// softer spring (2434 N/m, 15.4 g) does not start, so the first guess keeps the probe's
/// spring and puts the ratio in the mass. The search then meets every condition. (It ended
/// with "no optimum: every evaluation failed" or, before the second probe, on the mass's
/// upper bound at 218 Hz.)
#[test]
fn design_hcci_finds_a_slower_larger_engine() {
    let dir = tmp("design-10mm-200hz");
    let o = bin()
        .args([
            "design",
            "hcci",
            "--bore",
            "10 mm",
            "--frequency",
            "200 Hz",
            "--max-evals",
            "60",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("N/m kept and"), "{t}");
    assert!(!t.contains("the first guess does not run"), "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimum/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["converged"], true);
    let f = s["frequency_hz"].as_f64().unwrap();
    assert!((f / 200.0 - 1.0).abs() <= 0.01 + 1e-9, "{f}");
    // the scaled base reads as a design: no value needs more than six significant digits
    let base = std::fs::read_to_string(dir.join("base.toml")).unwrap();
    assert!(
        base.contains("clearance_volume = \"0.00306122 mL\"")
            && base.contains("bore = \"14.2857 mm\""),
        "{base}"
    );
}

/// A run that fails (here a restart whose step limit runs out, its piston striking the end stop
/// of a 150 kPa reservoir every cycle) counts its impacts over the whole run: they were the
/// previous segment's (6 of the 10 struck cycles), and the warning then said "6 cycle(s)".
#[test]
fn a_failed_run_counts_its_impacts_over_the_whole_run() {
    let dir = tmp("failed-impacts");
    let first = dir.join("first");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--out"])
        .arg(&first)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let restart = std::fs::read_to_string(first.join("restart.toml")).unwrap();
    for from in ["\npressure = \"400 kPa\"", "max_steps = 500000"] {
        assert_eq!(restart.matches(from).count(), 1, "{from:?}");
    }
    let edited = restart
        .replacen("\npressure = \"400 kPa\"", "\npressure = \"150 kPa\"", 1)
        .replacen("max_steps = 500000", "max_steps = 3000", 1);
    let file = dir.join("r.toml");
    std::fs::write(&file, edited).unwrap();
    let out = dir.join("run");
    let o = simulate(file.to_str().unwrap(), &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    let struck = events.lines().filter(|l| l.contains(",end,")).count();
    let listed = s["end_impacts"].as_array().unwrap().len();
    assert!(struck >= 2, "{events}");
    assert_eq!(listed, struck, "{s}");
}
