//! A reviewer's comparison of `ignition-delay` and `fit-ignition` against Cantera: a run whose
//! end cuts into the rise, the fit's warnings, its hint and JSON units, its argument errors,
//! the mechanism and composition messages, and a scenario's plain-number example. On the
//! mechanism files the kinetics crate ships (no Cantera needed).

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{bin, edited_preset, text, tmp};

fn mechanism(file: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../freepiston-kinetics/data")
        .join(file)
        .to_str()
        .unwrap()
        .to_string()
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Methane in air at 1000 K and 20 bar ignites at 38.940 ms (Cantera 3.2 agrees); a run to
/// 38.93 ms has risen 482 K by its end, its largest dT/dt its last step. It was reported as a
/// delay of 38.9300 ms, the end time; now as no ignition within --end-time, with the
/// temperature at the end and what to change. A bare species name (`CH4`) is one mole of it.
#[test]
fn a_run_ended_during_the_rise_is_no_ignition() {
    let gri = mechanism("gri30.yaml");
    let base = [
        "ignition-delay",
        "--mechanism",
        &gri,
        "--fuel",
        "CH4:1",
        "--temperature",
        "1000 K",
        "--pressure",
        "20 bar",
    ];
    let o = run(&[&base[..], &["--end-time", "38.93 ms"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("no ignition within --end-time 38.93 ms: the temperature was still rising fast at the end (T = 1482.")
            && out.contains("; raise --end-time"),
        "{out}"
    );
    assert!(!out.contains("ignition delay"), "{out}");

    let o = run(&[&base[..], &["--end-time", "38.93 ms", "--json"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["ignition_delay"].is_null(), "{v}");
    let why = v["no_ignition"].as_str().unwrap();
    assert!(why.contains("still rising fast at the end"), "{why}");
    assert_eq!(v["units"]["ignition_delay"], "s");
    assert_eq!(v["units"]["max_dtdt"], "K/s");

    // the whole rise: the peak, and a bare `CH4` is `CH4:1`
    let mut full = base.to_vec();
    full[4] = "CH4";
    let o = run(&[&full[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = v["ignition_delay"].as_f64().unwrap();
    assert!((d - 38.9402e-3).abs() < 2e-6, "{d}");
    assert!(v["no_ignition"].is_null());
    assert_eq!(v["fuel"], "CH4");
}

/// A file that is no Cantera YAML mechanism is said to be one, with its path and the parser's
/// reason (it was "mechanism YAML: deserializing from YAML containing more than one document
/// is not supported"); a bare name in a list of several is refused naming it.
#[test]
fn mechanism_and_composition_messages() {
    let cargo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let cargo = cargo.to_str().unwrap();
    let o = run(&[
        "ignition-delay",
        "--mechanism",
        cargo,
        "--fuel",
        "CH4:1",
        "--temperature",
        "1000 K",
        "--pressure",
        "20 bar",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains(&format!(
            "{cargo}: not a Cantera YAML mechanism: the YAML parser says: "
        )),
        "{msg}"
    );

    let h2o2 = mechanism("h2o2.yaml");
    let o = run(&[
        "ignition-delay",
        "--mechanism",
        &h2o2,
        "--fuel",
        "H2",
        "--oxidizer",
        "O2, N2:3.76",
        "--temperature",
        "1000 K",
        "--pressure",
        "1 atm",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("item `O2` is not `name:value`")
            && msg.contains("a bare species name is taken alone only"),
        "{msg}"
    );
}

/// Cantera's n-dodecane file starts with a Redlich–Kwong phase: without --phase its only
/// ideal-gas phase is taken, with a note saying so; asked for the Redlich–Kwong phase, the
/// error names the ideal-gas one.
#[test]
fn the_only_ideal_gas_phase_is_taken_and_named() {
    let dod = mechanism("nDodecane_Reitz.yaml");
    let args = [
        "ignition-delay",
        "--mechanism",
        &dod,
        "--fuel",
        "n-dodecane",
        "--temperature",
        "1000 K",
        "--pressure",
        "20 bar",
        "--json",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        stderr(&o).contains("note: ")
            && stderr(&o).contains("the first phase, `nDodecane_RK`, is Redlich-Kwong (not supported); using the file's only ideal-gas phase, `nDodecane_IG`"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["phase"], "nDodecane_IG");
    assert!(v["ignition_delay"].as_f64().unwrap() > 0.0);

    let o = run(&[&args[..], &["--phase", "nDodecane_RK"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains(
            "the file's ideal-gas phase is `nDodecane_IG` (choose it with --phase nDodecane_IG)"
        ),
        "{}",
        stderr(&o)
    );
}

/// fit-ignition's argument errors: checked before any progress line, by the option's own name,
/// an unknown fuel answered with the nearest names; a bracket that holds no needed ratio
/// says which speeds ignite already at --r-min or not by --r-max, with the values (exit 2).
#[test]
fn fit_ignition_argument_errors() {
    let h2o2 = mechanism("h2o2.yaml");
    let dir = tmp("fit-errors");
    let out = dir.to_str().unwrap();
    let fit = |extra: &[&str]| {
        let mut args = vec![
            "fit-ignition",
            "--mechanism",
            &h2o2,
            "--speeds",
            "300 Hz,20000",
            "--intake-temperatures",
            "400",
            "--out",
            out,
        ];
        args.extend(extra);
        run(&args)
    };
    let o = fit(&["--fuel", "H5:1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("unknown species `H5`; nearest: H2, H, O"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("point(s)"), "{}", stderr(&o));

    let o = fit(&["--fuel", "H2", "--phis", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("--phis = 0: each must lie in (0, 10]"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("point(s)"), "{}", stderr(&o));
    // an item of a longer list is named
    let o = fit(&["--fuel", "H2", "--phis", "0.5,12"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("--phis = 0.5,12: each must lie in (0, 10]")
            && stderr(&o).contains("and 12 does not"),
        "{}",
        stderr(&o)
    );

    // hydrogen at 400 K needs 19.1 (18 000 rpm) and 19.4 (20 000 rpm)
    let o = fit(&["--fuel", "H2", "--r-min", "20", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("0 of 2 point(s) have a needed compression ratio within --r-min 20 … --r-max 60, and a fit needs two: at φ 0.5, 400 K, 18000, 20000 rpm ignite already at --r-min 20 (lower --r-min)"),
        "{}",
        stderr(&o)
    );
    let o = fit(&["--fuel", "H2", "--r-max", "19.2", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("1 of 2 point(s)")
            && stderr(&o).contains(
                "at φ 0.5, 400 K, 20000 rpm do not ignite by --r-max 19.2 (raise --r-max, at most 100)"
            ),
        "{}",
        stderr(&o)
    );
}

/// An under-constrained fit is warned of (stderr and the JSON's `warnings`): 5 coefficients to
/// 6 targets, one equivalence ratio (a and b trade off with c1), one intake temperature (n
/// with a + b); the JSON names its numbers' units and how to use the block, and so does the
/// text output. A coefficient at its bound (hydrogen's b at 0) is named with the bound.
#[test]
fn fit_ignition_warns_of_what_the_fit_does_not_determine() {
    let h2o2 = mechanism("h2o2.yaml");
    let dir = tmp("fit-warnings");
    let o = run(&[
        "fit-ignition",
        "--mechanism",
        &h2o2,
        "--fuel",
        "H2",
        "--speeds",
        "300 Hz,20000",
        "--intake-temperatures",
        "400",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let has = |s: &str| warnings.iter().any(|w| w.contains(s));
    assert!(
        has("5 coefficients fitted to 6 targets, fewer than two per coefficient"),
        "{warnings:?}"
    );
    assert!(
        has("a single equivalence ratio (φ 0.5)")
            && has("a and b are not determined separately; only a + b is, and their split trades off with c1"),
        "{warnings:?}"
    );
    assert!(
        has("a single intake temperature (400 K)") && has("n and a + b trade off"),
        "{warnings:?}"
    );
    // each also on stderr, and as a comment of the written block
    let block = std::fs::read_to_string(dir.join("ignition_fit.toml")).unwrap();
    for w in &warnings {
        assert!(
            stderr(&o).contains(&format!("warning: {w}")),
            "{}",
            stderr(&o)
        );
        assert!(block.contains(&format!("\n# warning: {w}\n")), "{block}");
    }
    let units = &v["units"];
    assert_eq!(units["report.rms_time_error"], "s");
    assert_eq!(units["report.rms_ratio_error"], "-");
    assert_eq!(units["coefficients.c2"], "K");
    assert_eq!(units["coefficients.threshold"], "mol/m^3");
    // every number of the report has its unit
    for key in v["report"].as_object().unwrap().keys() {
        assert!(units[format!("report.{key}")].is_string(), "{key}");
    }
    let usage = v["usage"].as_str().unwrap();
    let toml = dir.join("ignition_fit.toml");
    assert!(
        usage.contains("[combustion.ignition]")
            && usage.contains(&format!("--ignition {}", toml.display()))
            && usage.contains("`freepiston analyze operating-range` or `freepiston design hcci`"),
        "{usage}"
    );

    // the text output, --quiet: the block (with its warnings), then how to use it; b held
    // at its bound 0; nothing on stderr
    let dir = tmp("fit-text");
    let o = run(&[
        "fit-ignition",
        "--mechanism",
        &h2o2,
        "--fuel",
        "H2:1",
        "--speeds",
        "10000,20000,40000",
        "--intake-temperatures",
        "330,370",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let last = out.lines().last().unwrap();
    assert!(
        last.starts_with(
            "# to use it, paste the [combustion.ignition] block into a scenario's TOML"
        ),
        "{out}"
    );
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    assert!(
        out.contains("\n# warning: b = 0.0000 is at the fit's bound 0 (the fit searches 0 … 3): the bound, not the targets, sets its value\n"),
        "{out}"
    );
    // 18 targets, two intake temperatures: only the single φ is warned of besides
    assert!(!out.contains("fewer than two per coefficient"), "{out}");
    assert!(!out.contains("a single intake temperature"), "{out}");
    assert!(
        out.contains("# warning: a single equivalence ratio"),
        "{out}"
    );
    // the block with its warnings is what the file holds: the table, its keys and comments
    let block = std::fs::read_to_string(dir.join("ignition_fit.toml")).unwrap();
    assert!(out.starts_with(&block), "{out}");
    for line in block.lines().skip(1) {
        assert!(line.starts_with("# ") || line.contains(" = "), "{line}");
    }
}

/// A plain-number field given a quoted number is answered with the number in a form that
/// reads well: `c1 = "1e-12"` with `e.g. c1 = 1e-12` (it was `c1 = 0.000000000001`).
#[test]
fn a_plain_number_example_keeps_its_exponent() {
    let dir = tmp("plain-number");
    let file = edited_preset(
        "tian2009",
        &dir,
        "quoted-c1",
        &[("c1 = 1.9890980728594002e2", "c1 = \"1e-12\"")],
    );
    let o = run(&[
        "simulate",
        &file,
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("expected a plain number") && msg.contains("(e.g. c1 = 1e-12)"),
        "{msg}"
    );
    assert!(!msg.contains("0.000000000001"), "{msg}");
}
