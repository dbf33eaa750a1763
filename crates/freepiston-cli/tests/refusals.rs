//! Refusals and warnings seen from the command line: `optimize --constraint` checks the bound's
//! unit against the metric, `simulate` refuses a burned start below atmospheric, and
//! `analyze reservoir` does not call an emptying reservoir "energy stored" and refuses
//! pressures below the atmosphere; an `--out` that is a file is refused by every command.

mod common;
use common::{bin, text, tmp};

#[test]
fn optimize_refuses_a_constraint_unit_of_the_wrong_kind() {
    let d = tmp("constraint-unit");
    for (bound, unit) in [("8 kg", "kg"), ("8 furlongs", "furlongs")] {
        let c = format!("peak_piston_speed<={bound}");
        let o = bin()
            .args([
                "optimize",
                "--preset",
                "riofrio-barth",
                "--objective",
                "eta_sys",
            ])
            .args(["--maximize", "--vary", "piston.initial_position=1.5mm..4mm"])
            .args(["--constraint", &c, "--out"])
            .arg(d.join("out"))
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains(&c) && t.contains(&format!("`{unit}`")) && t.contains("m/s"),
            "{t}"
        );
        // refused before any simulation runs
        assert!(!d.join("out").join("history.csv").exists(), "{t}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `--print-scenario` writes no folder: given with `--out` it is refused (exit 2), not left to
/// ignore the folder silently.
#[test]
fn print_scenario_takes_no_out_folder() {
    let d = tmp("print-out");
    let o = bin()
        .args([
            "simulate",
            "--preset",
            "tian2009",
            "--print-scenario",
            "--out",
        ])
        .arg(d.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("'--print-scenario' cannot be used with '--out"),
        "{}",
        text(&o)
    );
    assert!(!d.join("x").exists());
}

#[test]
fn simulate_refuses_a_burned_start_below_atmospheric() {
    let d = tmp("burned-start");
    let o = bin()
        .args(["simulate", "--preset", "riofrio-barth", "--print-scenario"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let toml = String::from_utf8(o.stdout).unwrap();
    assert!(toml.contains("initial_pressure = \"3548 kPa\""), "{toml}");
    let file = d.join("low.toml");
    std::fs::write(
        &file,
        toml.replace(
            "initial_pressure = \"3548 kPa\"",
            "initial_pressure = \"50 kPa\"",
        ),
    )
    .unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("combustion.initial_pressure") && t.contains("50 kPa") && t.contains("above"),
        "{t}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// The user's reproduction: the preset's matched start with the reservoir at the atmosphere's
/// 101.325 kPa ran, exited 0 and reported status "ok" with x0 = 0. It is refused (exit 2),
/// naming the field, the value and the ambient pressure, and nothing is written. The shot it
/// ran, started where the match ended (x0 = 5e-14 m, given), closes its energy balance only
/// to 1.2e-2: that run is reported as failed (exit 1, status "failed"), not as ok.
#[test]
fn simulate_refuses_a_matched_start_into_the_atmosphere() {
    let d = tmp("matched-atm");
    let o = bin()
        .args(["simulate", "--preset", "riofrio-barth", "--print-scenario"])
        .output()
        .unwrap();
    let toml = String::from_utf8(o.stdout).unwrap();
    assert!(toml.contains("pressure = \"653 kPa\""), "{toml}");
    let at_atm = toml.replace("pressure = \"653 kPa\"", "pressure = \"101.325 kPa\"");
    let file = d.join("atm.toml");
    std::fs::write(&file, &at_atm).unwrap();
    let out = d.join("out");
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("`reservoir.pressure` = 101.3 kPa: must be above the ambient pressure (ambient.pressure = 101.3 kPa) for a matched start"),
        "{t}"
    );
    assert!(!out.exists());
    // the degenerate shot itself, from the start the match converged to
    let file = d.join("x0.toml");
    std::fs::write(
        &file,
        at_atm.replace(
            "initial_position = \"matched\"",
            "initial_position = \"5e-14 m\"",
        ),
    )
    .unwrap();
    let o = bin()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("the energy balance does not close"), "{t}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
    assert!(summary["energy_balance_residual"].as_f64().unwrap() > 1e-3);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_emptying_reservoir_is_energy_released_and_has_no_efficiency() {
    // `analyze reservoir` of [R]'s 186.6 mL reservoir with these extra arguments
    let reservoir = |extra: &[&str]| {
        bin()
            .args(["analyze", "reservoir", "--volume", "186.6mL"])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = reservoir(&["--from", "235kPa", "--to", "222kPa"]);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{out}{err}");
    assert!(
        out.contains("energy released") && !out.contains("energy stored (Eq. 5)"),
        "{out}"
    );
    assert!(err.contains("warning") && err.contains("empties"), "{err}");
    // with the fuel, the conversion efficiency of energy given up is refused
    let o = reservoir(&[
        "--from",
        "235kPa",
        "--to",
        "222kPa",
        "--fuel-mass",
        "1.05mg",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--to = 222 kPa is below --from = 235 kPa") && t.contains("--fuel-mass"),
        "{t}"
    );
    // a filling reservoir is unchanged, and prints no warning
    let o = reservoir(&["--from", "222.75kPa", "--to", "235kPa"]);
    assert!(o.status.success() && o.stderr.is_empty(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("energy stored (Eq. 5)"));
    // below the atmosphere Eq. 5 is not monotonic (30 → 10 kPa "released" −1.44 J): refused
    let o = reservoir(&["--from", "30kPa", "--to", "10kPa"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--from = 30 kPa") && t.contains("at least the atmospheric pressure"),
        "{t}"
    );
}

/// An `--out` that is an existing file is bad input (exit 2) for every command that writes a
/// folder, named as such, and the file is left as it was.
#[test]
fn an_out_that_is_a_file_is_refused_by_every_command() {
    let d = tmp("out-is-file");
    let file = d.join("a-file");
    std::fs::write(&file, "mine").unwrap();
    let f = file.to_str().unwrap();
    let commands: &[&[&str]] = &[
        &["simulate", "--preset", "riofrio-barth", "--out", f],
        &[
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g:2",
            "--out",
            f,
        ],
        &[
            "optimize",
            "--preset",
            "riofrio-barth",
            "--objective",
            "eta_sys",
            "--maximize",
            "--vary",
            "piston.mass=200g..300g",
            "--out",
            f,
        ],
        &["design", "hcci", "--out", f],
        &["figures", "--only", "tian-fig3", "--out", f],
        &["analyze", "performance-map", "--out", f],
        &["analyze", "leakage", "--out", f],
        &["analyze", "operating-range", "--points", "2", "--out", f],
    ];
    for args in commands {
        let o = bin().args(*args).output().unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
        assert!(t.contains("is a file, not a folder"), "{args:?}: {t}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

/// `design hcci --frequency-tolerance` takes a percentage, as `--eta-indicated` does (it was a
/// bare float, and "1%" gave a raw "invalid float literal"): 30 % is read as 0.3 and refused
/// against its range, a wrong kind is refused with the unit's kind.
#[test]
fn design_takes_the_frequency_tolerance_in_percent() {
    let dir = tmp("design-tol");
    let refusal = |tolerance: &str| {
        let o = bin()
            .args([
                "design",
                "hcci",
                "--frequency-tolerance",
                tolerance,
                "--out",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        t
    };
    let t = refusal("30%");
    assert!(
        t.contains("frequency-tolerance") && t.contains("0.3"),
        "{t}"
    );
    assert!(!t.contains("invalid float literal"), "{t}");
    let t = refusal("1kg");
    assert!(
        t.contains("is a mass, expected a dimensionless number"),
        "{t}"
    );
}

/// `design hcci` of a base with a finite reservoir designs at the delivery pressure: the
/// reservoir is held at --delivery-pressure (every candidate hit the cycle limit while the
/// 100 mL filled, and the first guess came from a run at 575 kPa), and the console says so. A
/// finite reservoir in a base that starts from a [restart] state is refused by name (the state
/// holds the reservoir's gas, which a held reservoir does not have), before anything is written.
#[test]
fn design_holds_a_finite_reservoir_at_the_delivery_pressure() {
    let dir = tmp("design-finite");
    let finite = common::preset_text("tian2009").replacen(
        "model = \"held\"\npressure = \"400 kPa\"",
        "model = \"finite\"\nvolume = \"100 mL\"\npressure = \"400 kPa\"",
        1,
    );
    assert!(finite.contains("volume = \"100 mL\""), "{finite}");
    let file = dir.join("finite.toml");
    std::fs::write(&file, &finite).unwrap();
    let out = dir.join("design");
    let o = bin()
        .args(["design", "hcci"])
        .arg(&file)
        .args(["--max-evals", "5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("note: the base's finite reservoir (100 mL) is replaced by one held at the delivery pressure, 400 kPa"),
        "{t}"
    );
    let base = std::fs::read_to_string(out.join("base.toml")).unwrap();
    assert!(
        base.contains("[reservoir]\nmodel = \"held\"\npressure = \"400 kPa\"\n"),
        "{base}"
    );
    assert!(!t.contains("does not run"), "{t}");
    // with a [restart] state the reservoir cannot be replaced
    let file = dir.join("restart.toml");
    std::fs::write(
        &file,
        finite + "\n[restart]\nsource = \"hand\"\n\n[restart.state]\n\"body.piston.position\" = 0.005\n",
    )
    .unwrap();
    let out = dir.join("refused");
    let o = bin()
        .args(["design", "hcci"])
        .arg(&file)
        .args(["--max-evals", "5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(
            "`reservoir.model` = \"finite\": the design procedure is for a delivery pressure"
        ) && t.contains("[restart] state"),
        "{t}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A scenario is a file or a preset, not both: the usage lines of `simulate`, `sweep` and
/// `optimize` show them as alternatives (`<FILE|--preset <PRESET>>`, where they read
/// `--preset <PRESET> … [FILE]`, as if both could be given), and the refusals are unchanged:
/// both are clap's conflict, neither is told to give one.
#[test]
fn a_scenario_is_a_file_or_a_preset_in_the_usage_and_the_refusals() {
    let d = tmp("file-or-preset");
    let file = d.join("s.toml");
    std::fs::write(&file, common::preset_text("riofrio-barth")).unwrap();
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let file = file.to_str().unwrap();
    let rest = |cmd: &str| -> Vec<&str> {
        match cmd {
            "simulate" => vec!["--out", out],
            "sweep" => vec!["--vary", "piston.mass=1kg..2kg:2", "--out", out],
            _ => vec![
                "--objective",
                "eta_sys",
                "--maximize",
                "--vary",
                "piston.mass=1kg..2kg",
                "--out",
                out,
            ],
        }
    };
    for cmd in ["simulate", "sweep", "optimize"] {
        let o = bin().args([cmd, "--help"]).output().unwrap();
        let usage = text(&o);
        let line = usage
            .lines()
            .find(|l| l.starts_with("Usage: "))
            .unwrap_or_default();
        assert!(
            line.starts_with(&format!("Usage: freepiston {cmd} "))
                && line.ends_with(" <FILE|--preset <PRESET>>")
                && !line.contains("[FILE]"),
            "{cmd}: {line}"
        );
        // both: clap's conflict, with the usage
        let o = bin()
            .arg(cmd)
            .args([file, "--preset", "riofrio-barth"])
            .args(rest(cmd))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", text(&o));
        assert!(
            text(&o)
                .contains("error: the argument '[FILE]' cannot be used with '--preset <PRESET>'")
                && text(&o).contains("<FILE|--preset <PRESET>>"),
            "{cmd}: {}",
            text(&o)
        );
        // neither: the command's own message
        let o = bin().arg(cmd).args(rest(cmd)).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", text(&o));
        assert_eq!(
            text(&o),
            "error: give a scenario file or --preset NAME (see `freepiston presets`)\n",
            "{cmd}"
        );
    }
    // --print-scenario needs a scenario as much
    let o = bin()
        .args(["simulate", "--print-scenario"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("give a scenario file or --preset NAME"));
    assert!(!std::path::Path::new(out).exists());
    std::fs::remove_dir_all(&d).ok();
}

/// An `--ignition` file whose `[combustion.ignition]` block lacks a field is refused naming
/// the file and the field (it named only the field, as if the base design lacked it).
#[test]
fn design_hcci_names_the_ignition_file_of_a_bad_block() {
    let d = tmp("ignition-file");
    let ign = d.join("bad.toml");
    std::fs::write(
        &ign,
        "[combustion.ignition]\nmodel = \"arrhenius-integral\"\nc1 = 198.9\nn = 0.8039\na = 1.1496\n",
    )
    .unwrap();
    let out = d.join("design");
    let o = bin()
        .args(["design", "hcci", "--ignition"])
        .arg(&ign)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(
        text(&o),
        format!(
            "error: --ignition {}: missing field `combustion.ignition.c2` (e.g. c2 = -4356.4 in the tian2009 preset)\n",
            ign.display()
        )
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// `design hcci`'s quantity options read a bare number in SI units: one out of range says so,
/// with the number in the option's usual unit when that would be allowed (`--bore 7` is 7 m:
/// write "7 mm"); a value given with its unit gets no such hint. The value is shown as typed.
#[test]
fn design_hcci_says_a_bare_number_is_read_in_si() {
    let d = tmp("design-bare");
    let out = d.join("design");
    for (args, want) in [
        (
            ["--bore", "7"],
            "error: --bore = 7: must lie between 2 mm and 30 mm (a bare number is read in metres: write \"7 mm\")\n",
        ),
        // 1 mm is too small too: no example, the reading alone
        (
            ["--bore", "0.001"],
            "error: --bore = 0.001: must lie between 2 mm and 30 mm (a bare number is read in metres)\n",
        ),
        (["--bore", "7 m"], "error: --bore = 7 m: must lie between 2 mm and 30 mm\n"),
        (
            ["--bore", "7000 mm"],
            "error: --bore = 7000 mm: must lie between 2 mm and 30 mm\n",
        ),
        (
            ["--delivery-pressure", "400"],
            "error: --delivery-pressure = 400: must lie between 110 kPa and 5000 kPa (a bare number is read in pascals: write \"400 kPa\")\n",
        ),
        (
            ["--frequency", "18000"],
            "error: --frequency = 18000: must lie between 20 Hz and 2000 Hz (a bare number is read in Hz: write \"18000 rpm\")\n",
        ),
    ] {
        let o = bin()
            .args(["design", "hcci"])
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert_eq!(text(&o), want, "{args:?}");
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// An option's value out of range reads the same in every command: `--OPTION = VALUE: must …`,
/// the value as typed (`design hcci` wrote `--bore 7000 mm: allowed 2 … 30 mm`, the kinetics
/// commands `--temperature `4000 K`: allowed 200 K to 3000 K`, `analyze` `--bore = 7 m: it
/// must lie between 1 mm and 100 mm`).
#[test]
fn option_refusals_read_alike_in_every_command() {
    let d = tmp("option-refusals");
    let out = d.join("out");
    let out_arg = out.to_str().unwrap();
    // (the command, the option and its value, the other arguments, what is allowed)
    for (command, option, value, rest, allowed) in [
        (
            &["design", "hcci"][..],
            "--bore",
            "7000 mm",
            &["--out", out_arg][..],
            "lie between 2 mm and 30 mm",
        ),
        (
            &["analyze", "leakage"],
            "--bore",
            "7 m",
            &["--out", out_arg],
            "lie between 1 mm and 100 mm",
        ),
        (
            &["ignition-delay"],
            "--temperature",
            "4000 K",
            &["--pressure", "20 atm"],
            "lie between 200 K and 3000 K",
        ),
        (
            &["simulate", "--preset", "riofrio-barth"],
            "--shots",
            "0",
            &["--out", out_arg],
            "lie in [1, 10000]",
        ),
        // (the preset's reservoir is held)
        (
            &["simulate", "--preset", "riofrio-barth"],
            "--shots",
            "5",
            &["--out", out_arg],
            "be 1 with a held reservoir",
        ),
    ] {
        let o = bin()
            .args(command)
            .args([option, value])
            .args(rest)
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{command:?}: {t}");
        let form = format!("error: {option} = {value}: must ");
        assert!(t.starts_with(&form), "{command:?}: {t}");
        assert!(
            t.starts_with(&format!("{form}{allowed}")),
            "{command:?}: {t}"
        );
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// A mechanism file without its fuel is refused naming the option that gives it in that
/// command: `--fuel` in the kinetics commands, `--mechanism-fuel` in `analyze operating-range`
/// (whose own `--fuel` is the charge, n-dodecane or n-heptane, and would be the wrong advice).
#[test]
fn a_mechanism_without_its_fuel_names_the_command_s_own_option() {
    let d = tmp("mechanism-fuel");
    std::fs::create_dir_all(&d).unwrap();
    let mech = d.join("mech.yaml");
    std::fs::write(&mech, "phases: []\n").unwrap();
    let o = bin()
        .args(["analyze", "operating-range", "--kinetics", "--mechanism"])
        .arg(&mech)
        .arg("--out")
        .arg(d.join("or"))
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--mechanism-fuel is required with --mechanism"),
        "{t}"
    );
    let o = bin()
        .args([
            "ignition-delay",
            "--temperature",
            "900 K",
            "--pressure",
            "2 MPa",
        ])
        .arg("--mechanism")
        .arg(&mech)
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--fuel is required with --mechanism"), "{t}");
    std::fs::remove_dir_all(&d).ok();
}

/// A scenario with an empty or blank `name` ran as `running  from its start…`, with empty plot
/// titles: `simulate` refuses it by the field, before it runs (no output folder).
#[test]
fn an_empty_scenario_name_is_refused() {
    let d = tmp("empty-name");
    for (preset, blank) in [("riofrio-barth", ""), ("tian2009", "  ")] {
        let toml = common::preset_text(preset);
        let line = toml.lines().find(|l| l.starts_with("name = ")).unwrap();
        let file = d.join(format!("{preset}.toml"));
        std::fs::write(
            &file,
            toml.replacen(line, &format!("name = \"{blank}\""), 1),
        )
        .unwrap();
        let out = d.join(format!("{preset}-out"));
        let o = bin()
            .arg("simulate")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(
            t.contains(&format!(
                "`name` = \"{blank}\": must not be empty or only spaces"
            )),
            "{t}"
        );
        assert!(!t.contains("running"), "{t}");
        assert!(!out.exists(), "{t}");
    }
    std::fs::remove_dir_all(&d).ok();
}
