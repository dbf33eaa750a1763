//! The polish of the speed studies' and kinetics commands' output: the ignition block's fit
//! range warned of, its placeholder marked, the defaults said in `--help`.

use std::path::Path;

mod common;
use common::{analyze_out, bin, column_text, text};

/// The text of every `<text>` element of an SVG, joined.
fn svg_texts(path: &Path) -> String {
    let svg = std::fs::read_to_string(path).unwrap();
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').map(|(_, r)| r))
        .filter_map(|r| r.split_once("</text>").map(|(t, _)| t.trim().to_string()))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The tian2009 block was fitted at 10 000–40 000 rpm, φ 0.5 and 300–400 K (its `source`);
/// `operating-range` used it at 1000 rpm without a word (it is 22 % low there). Each quantity
/// outside is now a warning naming it, the values and the fit range; the CSV flags the rows;
/// the legend says so.
#[test]
fn operating_range_warns_where_the_ignition_block_is_extrapolated() {
    let (o, dir) = analyze_out(
        "or-outside",
        &[
            "operating-range",
            "--speed-min",
            "1000 rpm",
            "--speed-max",
            "20000 rpm",
            "--points",
            "3",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "warning: speed 1000 rpm (1 of 3 speeds) lies outside the ignition block's fit range, 10000–40000 rpm: its needed compression ratio is extrapolated there"
        ),
        "{err}"
    );
    assert!(
        err.contains(
            "warning: equivalence ratio 0.75 lies outside the ignition block's fit range, 0.5 only"
        ),
        "{err}"
    );
    assert!(
        err.contains(
            "warning: intake temperature 298.15 K lies outside the ignition block's fit range, 300–400 K"
        ),
        "{err}"
    );
    // every row is outside (φ and temperature), each flagged
    flags_and_legend(
        &dir,
        "1",
        "ignition integral; beyond its fit in speed, φ, T)",
    );
}

/// operating_range.csv in `dir` flags each of its three rows `flag`, and the figure's legend
/// has `legend`.
fn flags_and_legend(dir: &Path, flag: &str, legend: &str) {
    let csv = dir.join("operating_range.csv");
    assert_eq!(
        column_text(&csv, "ignition_fit_extrapolated [0/1]"),
        [flag; 3]
    );
    let texts = svg_texts(&dir.join("operating_range.svg"));
    assert!(texts.contains(legend), "{texts}");
}

/// Inside the fit range (10 000–40 000 rpm, φ 0.5, 350 K at 1 atm): no warning, the rows are
/// flagged 0 and the legend adds nothing.
#[test]
fn operating_range_inside_the_fit_range_says_nothing() {
    // the fit's speeds and φ, from an intake temperature
    let run = |tag: &str, intake: &str| {
        analyze_out(
            tag,
            &[
                "operating-range",
                "--speed-min",
                "10000 rpm",
                "--speed-max",
                "40000 rpm",
                "--points",
                "3",
                "--equivalence-ratio",
                "0.5",
                "--intake-temperature",
                intake,
                "--quiet",
            ],
        )
    };
    let (o, dir) = run("or-inside", "350 K");
    assert!(o.status.success(), "{}", text(&o));
    assert!(o.stderr.is_empty(), "{}", text(&o));
    flags_and_legend(
        &dir,
        "0",
        "needed to ignite (n-dodecane, ignition integral)",
    );
    // with the trapped charge, its state is judged: its pressure is not the fit's 1 atm
    let (o, _) = run("or-trapped", "trapped");
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: trapped charge's pressure ")
            && err.contains("lies outside the ignition block's fit range, 101.3 kPa only"),
        "{err}"
    );
}

/// The n-heptane block is Westbrook–Dryer's flame-speed rate, not fitted: a warning says so,
/// its legend entry is marked "placeholder, not fitted", and its rows are not flagged either
/// way (no fit range to judge by).
#[test]
fn the_placeholder_heptane_block_is_marked() {
    let (o, dir) = analyze_out(
        "or-heptane",
        &["operating-range", "--fuel", "n-heptane", "--points", "3"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: the n-heptane ignition block is a placeholder, not fitted"),
        "{err}"
    );
    assert!(!err.contains("fit range"), "{err}");
    flags_and_legend(
        &dir,
        "",
        "needed to ignite (n-heptane, ignition integral; placeholder, not fitted)",
    );
}

/// The fired crank engine ignites by the same block: its speeds and φ are judged too; the
/// motored one uses no block, and says nothing of it.
#[test]
fn the_fired_crank_engine_warns_outside_the_fit_range() {
    let run = |tag: &str, command: &[&str]| {
        let speeds = ["--points", "2", "--speed-min", "20000 rpm", "--speed-max"];
        let rest = ["60000 rpm", "--max-cycles", "3", "--quiet"];
        let (o, _) = analyze_out(tag, &[command, &speeds[..], &rest[..]].concat());
        text(&o)
    };
    for (tag, command) in [
        ("sm-outside", &["speed-map"][..]),
        ("rv-fired", &["reed-valve", "--fired"][..]),
    ] {
        let err = run(tag, command);
        assert!(
            err.contains("warning: speed 60000 rpm (1 of 2 speeds) lies outside the ignition block's fit range, 10000–40000 rpm: the ignition it predicts is extrapolated there"),
            "{command:?}: {err}"
        );
        assert!(
            err.contains("warning: equivalence ratio 0.75 lies outside"),
            "{command:?}: {err}"
        );
    }
    let err = run("rv-motored", &["reed-valve"]);
    assert!(!err.contains("fit range"), "{err}");
}

/// `ignition-curve` (φ 0.5, 350 K) and `operating-range` (the scenario's φ 0.75, 298.15 K)
/// default differently; each one's help gives its defaults and why.
#[test]
fn the_ignition_commands_help_gives_their_defaults_and_why() {
    let help = |args: &[&str]| {
        let o = bin().args(args).arg("--help").output().unwrap();
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stdout).replace('\n', " ")
    };
    let curve = help(&["ignition-curve"]);
    for needle in [
        "at which the tian2009 preset's ignition block was fitted",
        "[default: 0.5]",
        "the middle of `fit-ignition`'s 300/350/400 K",
        "[default: \"350 K\"]",
    ] {
        assert!(curve.contains(needle), "{needle}: {curve}");
    }
    let range = help(&["analyze", "operating-range"]);
    for needle in [
        "[default: the scenario's; tian2009: 0.75, the charge the engine runs on]",
        "The default is the tian2009 preset's ambient air",
        "[default: \"298.15 K\"]",
    ] {
        assert!(range.contains(needle), "{needle}: {range}");
    }
}

/// `performance-map` read a bare speed as Hz (`--speed-min 3000` was 180 000 rpm, where the
/// other speed studies read 3000 rpm): a bare number is refused, asking for a unit either way;
/// with a unit it runs as before. Its help states the estimate's fixed assumptions.
#[test]
fn performance_map_asks_for_a_unit_and_states_its_assumptions() {
    for (option, value) in [("--speed-min", "3000"), ("--speed-max", "50000")] {
        let (o, _) = analyze_out("pm-bare", &["performance-map", option, value]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains(&format!(
                "{option} = {value}: give a unit, \"{value} rpm\" or \"{value} Hz\""
            )),
            "{t}"
        );
    }
    let (o, dir) = analyze_out(
        "pm-units",
        &[
            "performance-map",
            "--speed-min",
            "3000 rpm",
            "--speed-max",
            "600 Hz",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let rpm = column_text(&dir.join("performance_map.csv"), "speed [rpm]");
    assert_eq!(
        (rpm[0].as_str(), rpm[rpm.len() - 1].as_str()),
        ("3000", "36000")
    );
    let o = bin()
        .args(["analyze", "performance-map", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout).replace('\n', " ");
    for needle in [
        "ρ_i = 1.184 kg/m³",
        "F_S = 1/14.8",
        "e_c = 43.1 MJ/kg",
        "Φ = 1",
        "η_m = 1",
        "Λ = (r − 1)/(2r)",
        "η_ch = (1 + Λ − e^(−Λ))/2",
        "a bare number is refused",
    ] {
        assert!(help.contains(needle), "{needle}: {help}");
    }
}

/// docs/leakage.md documents every column `analyze leakage` writes, and the command's help
/// points to it and says the oil sealing and taper are not fitted.
#[test]
fn the_leakage_page_documents_what_the_command_writes() {
    let page = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/leakage.md"),
    )
    .unwrap();
    let (o, dir) = analyze_out(
        "leak-doc",
        &[
            "leakage",
            "--speed-min",
            "5000 rpm",
            "--speed-max",
            "10000 rpm",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    for file in [
        "leakage_trace.csv",
        "leakage_trace_sealed.csv",
        "leakage_speed.csv",
    ] {
        assert!(page.contains(&format!("`{file}`")), "{file}");
        let csv = std::fs::read_to_string(dir.join(file)).unwrap();
        for column in csv.lines().next().unwrap().split(',') {
            assert!(page.contains(&format!("`{column}`")), "{file}: {column}");
        }
    }
    let o = bin()
        .args(["analyze", "leakage", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout).replace('\n', " ");
    assert!(
        help.contains("not fitted to Fig. 4 (docs/leakage.md)"),
        "{help}"
    );
}
