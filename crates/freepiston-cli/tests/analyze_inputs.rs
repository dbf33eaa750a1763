//! `analyze` refuses inputs outside physics by name (exit 2), writes speeds asked for in rpm
//! exactly, survives a closed stdout, reports a leakage so wide that the cylinder barely
//! compresses for what it is, and shows per-speed progress. Every command here runs in well
//! under a second (the motored and crank runs are few and short).

mod common;

use std::io::Read;
use std::process::{Output, Stdio};

use common::{analyze_out, bin, column_text, text, tmp, tmp_path};

/// Run `freepiston analyze <args>`.
fn analyze(args: &[&str]) -> Output {
    bin().arg("analyze").args(args).output().unwrap()
}

/// Exit 2 and a message with every one of `needles`.
fn refused(o: &Output, needles: &[&str]) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    for n in needles {
        assert!(t.contains(n), "no `{n}` in: {t}");
    }
    assert!(!t.contains("panicked"), "{t}");
}

const FPC: [&str; 5] = ["fpc", "--pe0", "3548kPa", "--ps", "653kPa"];

/// A flame temperature below the ambient one made η_invest −444 % (exit 0); it is refused,
/// naming both temperatures.
#[test]
fn fpc_refuses_a_flame_colder_than_the_ambient() {
    let o = analyze(&[&FPC[..], &["--t-aft", "100K"]].concat());
    refused(&o, &["--t-aft = 100K", "--t-amb = 298.15 K", "6000 K"]);
    let o = analyze(&[&FPC[..], &["--t-aft", "298.15 K"]].concat());
    refused(&o, &["--t-aft = 298.15 K", "must lie above --t-amb"]);
}

/// P_e0 = 1e300 Pa printed η_KE 107 % and a 230-digit expansion ratio; P_s likewise made a
/// 90-digit η_invest. Both are bounded by the ideal gas's range (100 MPa).
#[test]
fn fpc_refuses_pressures_beyond_the_ideal_gas() {
    let o = analyze(&["fpc", "--pe0", "1e300", "--ps", "653kPa"]);
    refused(&o, &["--pe0 = 1e300", "at most 100 MPa", "ideal"]);
    let o = analyze(&["fpc", "--pe0", "3548kPa", "--ps", "1e300"]);
    refused(&o, &["--ps = 1e300", "at most 100 MPa"]);
    let o = analyze(&["fpc", "--pe0", "50kPa", "--ps", "653kPa"]);
    refused(&o, &["--pe0 = 50kPa", "above --patm = 101.3 kPa"]);
    // each bound with its own reason: too low is not the ideal gas's fault, and a bare
    // number (read in Pa) is pointed out
    let t = text(&o);
    assert!(!t.contains("ideal"), "{t}");
    let o = analyze(&["fpc", "--pe0", "3548", "--ps", "653kPa"]);
    refused(
        &o,
        &[
            "--pe0 = 3548",
            "a bare number is read in Pa",
            "e.g. 3548kPa",
        ],
    );
}

/// A bad reservoir volume is echoed in millilitres, not as a bare SI number.
#[test]
fn reservoir_refuses_a_negative_volume_in_readable_units() {
    let o = analyze(&[
        "reservoir",
        "--volume=-186.6mL",
        "--from",
        "100kPa",
        "--to",
        "200kPa",
    ]);
    refused(&o, &["--volume = -186.6 mL", "greater than zero"]);
}

/// `--patm 0` and `--t-amb 0K` reached the gas model and exited 1 with its internal message
/// about `p0`/`t0`; they are refused up front under their own names.
#[test]
fn fpc_refuses_zero_ambient_state_up_front() {
    for (args, needle) in [
        (["--patm", "0"], "--patm = 0: must be at least 1 kPa"),
        (["--t-amb", "0K"], "--t-amb = 0K: must lie between 200 K"),
        (["--t-amb", "5000K"], "--t-amb = 5000K"),
    ] {
        let o = analyze(&[&FPC[..], &args[..]].concat());
        refused(&o, &[needle]);
        // (the gas model's internal message was `gas model: ... parameter `p0` = 0 ...`)
        assert!(!text(&o).contains("gas model:"), "{}", text(&o));
    }
}

/// Within the bounds an efficiency above 100 % is still possible from inconsistent inputs (a
/// 6000 K flame with γ_e = 1.01 gives η_KE 159 %): refused, never printed. The paper's case is
/// unchanged.
#[test]
fn fpc_never_prints_an_efficiency_above_100_percent() {
    let o = analyze(&[&FPC[..], &["--t-aft", "6000K", "--gamma-e", "1.01"]].concat());
    refused(&o, &["eta_ke (Eq. 2) = ", "exceeds 100 %", "--gamma-e"]);
    let o = analyze(&FPC);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("48.25 %"), "{}", text(&o));
}

/// `--lhv 0` printed `eta_total inf %`; an LHV too small for the energy stored gave more than
/// 100 %. Both are refused naming the options.
#[test]
fn reservoir_refuses_a_heating_value_that_cannot_pay_for_the_energy() {
    let base = [
        "reservoir",
        "--volume",
        "186.6mL",
        "--from",
        "101.325kPa",
        "--to",
        "1MPa",
        "--fuel-mass",
        "1mg",
    ];
    let o = analyze(&[&base[..], &["--lhv", "0"]].concat());
    refused(&o, &["--lhv = 0: must be greater than zero"]);
    let o = analyze(&[&base[..], &["--lhv", "1 kJ/kg"]].concat());
    refused(
        &o,
        &[
            "--fuel-mass = 1mg with --lhv = 1 kJ/kg",
            "cannot exceed 100 %",
        ],
    );
    assert!(!text(&o).contains("inf"), "{}", text(&o));
}

/// `--volume 1e300m^3` "stored" 3e304 J, printed with 300 digits, while `simulate` bounds
/// `reservoir.volume` to 0.1 mL–1000 L; `--fuel-mass 1e-300kg` printed a 300-digit efficiency,
/// and one that underflowed `inf %`. Both are bounded, by name and as typed, and a fuel too
/// small for the energy is told in readable units.
#[test]
fn reservoir_bounds_its_volume_and_fuel_mass() {
    let pressures = ["--from", "200kPa", "--to", "300kPa"];
    let o = analyze(&[&["reservoir", "--volume", "1e300m^3"][..], &pressures[..]].concat());
    refused(
        &o,
        &[
            "--volume = 1e300m^3: must lie between 0.1 mL and 1000 L",
            "reservoir.volume",
        ],
    );
    let o = analyze(&[&["reservoir", "--volume", "0.01mL"][..], &pressures[..]].concat());
    refused(
        &o,
        &["--volume = 0.01mL: must lie between 0.1 mL and 1000 L"],
    );
    let o = analyze(&[&["reservoir", "--volume", "1000L"][..], &pressures[..]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let base = [
        &["reservoir", "--volume", "186.6mL"][..],
        &pressures[..],
        &["--fuel-mass"][..],
    ]
    .concat();
    for m in ["1e-300kg", "1e-320kg", "2000kg"] {
        let o = analyze(&[&base[..], &[m][..]].concat());
        refused(
            &o,
            &[&format!(
                "--fuel-mass = {m}: must lie between 1 ng and 1000 kg"
            )],
        );
    }
    let o = analyze(&[&base[..], &["1ng"][..]].concat());
    refused(
        &o,
        &[
            "the fuel holds 46.35 µJ, less than the 20.84 J stored, so eta_total would be 4.497e7 %",
        ],
    );
    // a heating value too small for any number: no `inf %`
    let o = analyze(&[&base[..], &["1mg", "--lhv", "1e-300J/kg"][..]].concat());
    refused(
        &o,
        &["the fuel holds 1e-306 J", "eta_total would be infinite"],
    );
    assert!(!text(&o).contains("inf %"), "{}", text(&o));
}

/// `--land 0mm` was reported as `--land-length`, `--gap` as `--gap-tdc`: the messages name
/// the flags, with the value as typed.
#[test]
fn leakage_names_the_flags_it_has() {
    for (args, needle, wrong) in [
        (["--land", "0mm"], "--land = 0mm:", "--land-length"),
        (["--gap", "2mm"], "--gap = 2mm:", "--gap-tdc"),
        (
            ["--wall-temperature", "0K"],
            "--wall-temperature = 0K:",
            "wall_temperature",
        ),
        (["--speed", "0rpm"], "--speed = 0rpm:", "--speed-min"),
    ] {
        let (o, _) = analyze_out("leak-flags", &[&["leakage"][..], &args[..]].concat());
        refused(&o, &[needle]);
        assert!(!text(&o).contains(wrong), "{}", text(&o));
    }
    let (o, _) = analyze_out(
        "leak-flags",
        &[
            "leakage",
            "--speed-min",
            "2000rpm",
            "--speed-max",
            "1000rpm",
        ],
    );
    refused(
        &o,
        &["--speed-max = 1000rpm: must be above --speed-min (2000rpm)"],
    );
    let (o, _) = analyze_out("leak-flags", &["leakage", "--speed-min", "50000rpm"]);
    refused(
        &o,
        &["--speed-min = 50000rpm: must be below --speed-max (40000 rpm, the default"],
    );
}

/// One message per condition, each naming its option and the value given (it was one message
/// for power and both speeds, and one for the aspect ratio and the efficiency).
#[test]
fn performance_map_names_each_bad_option() {
    for (args, needle) in [
        (
            vec!["--speed-min", "1000Hz", "--speed-max", "50Hz"],
            "--speed-max = 50Hz: must be above --speed-min (1000Hz)",
        ),
        (vec!["--speed-min", "0Hz"], "--speed-min = 0Hz: must be"),
        // a lower end above the default upper one is the lower end's fault (the message
        // blamed the --speed-max never given)
        (
            vec!["--speed-min", "2000Hz"],
            "--speed-min = 2000Hz: must be below --speed-max (1000 Hz, the default",
        ),
        // a --speed-max typed as the default's own text is still typed, and so the one blamed
        // (it was taken for the default)
        (
            vec!["--speed-min", "2000 Hz", "--speed-max", "1000 Hz"],
            "--speed-max = 1000 Hz: must be above --speed-min (2000 Hz)",
        ),
        (
            vec!["--power", "0W"],
            "--power = 0W: must be greater than zero",
        ),
        (
            vec!["--power", "1e300W"],
            "--power = 1e300W: must be at most",
        ),
        (
            vec!["--aspect-ratio", "0"],
            "--aspect-ratio = 0: must lie between 0.1 and 10",
        ),
        (
            vec!["--eta-indicated", "1.5"],
            "--eta-indicated = 1.5: must lie in (0, 1]",
        ),
        (vec!["--eta-indicated", "0%"], "--eta-indicated = 0%"),
        (
            vec!["--compression-ratios", "6,inf"],
            "--compression-ratios = 6,inf",
        ),
    ] {
        let (o, _) = analyze_out("pm-bad", &[&["performance-map"][..], &args[..]].concat());
        refused(&o, &[needle]);
        // the message is about that option alone
        let others = ["--aspect-ratio", "--eta-indicated", "--power"];
        let own = needle.split(' ').next().unwrap();
        for other in others.iter().filter(|o| **o != own) {
            assert!(!text(&o).contains(other), "{args:?}: {}", text(&o));
        }
    }
}

/// `--eta-indicated 24.4%` was refused although other fractions take `%`; it is the default
/// 0.244 and gives the same 6.95 mm bore.
#[test]
fn performance_map_takes_eta_indicated_in_percent() {
    let (o, _) = analyze_out(
        "pm-percent",
        &["performance-map", "--eta-indicated", "24.4%"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("6.95 mm"), "{}", text(&o));
}

/// Speeds asked for in rpm are written exactly (they were 43000.00000000001 and
/// 2000.0000000000002: the grids are in Hz, and n/60·60 is n to an ulp or two), and the
/// dead centres of a trace are −180, 0 and 180 (they were −180.00000001764457).
#[test]
fn speeds_asked_for_in_rpm_are_written_exactly() {
    let (o, dir) = analyze_out(
        "pm-rpm",
        &[
            "performance-map",
            "--speed-min",
            "1000rpm",
            "--speed-max",
            "43000rpm",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let rpm = column_text(&dir.join("performance_map.csv"), "speed [rpm]");
    assert_eq!(
        (rpm[0].as_str(), rpm[rpm.len() - 1].as_str()),
        ("1000", "43000")
    );

    // the default sweep of 2000 to 40000 rpm, and the trace's dead centres
    let (o, dir) = analyze_out("leak-rpm", &["leakage"]);
    assert!(o.status.success(), "{}", text(&o));
    let rpm = column_text(&dir.join("leakage_speed.csv"), "speed [rpm]");
    assert_eq!(
        (rpm[0].as_str(), rpm[rpm.len() - 1].as_str()),
        ("2000", "40000")
    );
    let angle = column_text(&dir.join("leakage_trace.csv"), "crank_angle [deg]");
    assert_eq!(angle[0], "-180");
    assert_eq!(angle[angle.len() - 1], "180");
    assert!(angle.iter().any(|a| a == "0"), "no TDC at 0 deg");
    assert_eq!(angle[1], "-179.5", "every half degree, written exactly");

    // a bare speed is rpm here as in the other speed studies (it was read as Hz: 4900 ran at
    // 294 000 rpm, and a bare --speed-max 40000 was refused as above 500000 rpm)
    let (o, dir) = analyze_out(
        "leak-bare",
        &["leakage", "--speed", "4900", "--speed-max", "40000"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("at 4900 rpm"), "{}", text(&o));
    let rpm = column_text(&dir.join("leakage_speed.csv"), "speed [rpm]");
    assert_eq!(rpm[rpm.len() - 1], "40000");
    let o = analyze(&["leakage", "--speed", "600000", "--out", "x"]);
    refused(
        &o,
        &["--speed", "600000 rpm", "at most 500000 rpm (8333 Hz)"],
    );

    // evenly spaced speeds with a whole step are whole rpm in every speed study
    let range = [
        "--speed-min",
        "5000",
        "--speed-max",
        "43000",
        "--points",
        "3",
    ];
    let (o, dir) = analyze_out(
        "or-rpm",
        &[&["operating-range", "--quiet"][..], &range[..]].concat(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        column_text(&dir.join("operating_range.csv"), "speed [rpm]"),
        ["5000", "24000", "43000"]
    );
    let (o, dir) = analyze_out(
        "rv-rpm",
        &[
            &["reed-valve", "--quiet", "--max-cycles", "3"][..],
            &range[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        column_text(&dir.join("reed_valve.csv"), "speed [rpm]"),
        ["5000", "24000", "43000"]
    );
}

/// A reader that goes away (`| head -1`) made `println!` panic ("failed printing to stdout:
/// Broken pipe", exit 101) when the program wrote after it had gone. The read end is closed
/// before the program writes (at once, or after the first line as `head -1` does); it must end
/// without a panic: by SIGPIPE, or with success if it wrote everything before the close.
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    for args in [&FPC[..], &["sweep", "--help"][..]] {
        for read_first_line in [false, true, false, true] {
            let mut child = bin()
                .args(if args[0] == "fpc" {
                    [&["analyze"][..], args].concat()
                } else {
                    args.to_vec()
                })
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let mut out = child.stdout.take().unwrap();
            if read_first_line {
                let mut byte = [0u8; 1];
                while out.read(&mut byte).unwrap_or(0) == 1 && byte[0] != b'\n' {}
            }
            drop(out);
            let o = child.wait_with_output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!err.contains("panicked"), "{args:?}: {err}");
            assert_ne!(o.status.code(), Some(101), "{args:?}: {err}");
        }
    }
}

/// A 500 µm gap hardly compresses the cylinder (peak ≈ ambient, 92° before TDC): the actual
/// ratio was 6.65 of 10.90 (the isentrope to the peak scaled by V_peak/V_c) and the net inflow
/// read "−9.11 % of the charge leaks". Now the ratio is the peak's isentropic one (1.00), with
/// a note that the gap empties the cylinder faster than the piston compresses it, and the
/// inflow is called one (9.39 % since the gap's drag is taken in the piston's frame). The
/// normal 5 µm gap (its peak 1–2° before TDC: 9.45 of 10.90, 9.52 while the ratio was carried
/// on from the peak's volume to the clearance) has no note.
#[test]
fn a_gap_too_wide_to_compress_is_reported_as_such() {
    let (o, dir) = analyze_out("leak-wide", &["leakage", "--gap", "500um"]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        out.contains("actual compression ratio 1.00 of 10.90"),
        "{out}"
    );
    assert!(out.contains("net 9.39 % of the charge flows in"), "{out}");
    assert!(!out.contains("-9.39"), "{out}");
    assert!(
        err.contains("note: at 4900 rpm the pressure peaks 91.8 deg before TDC")
            && err.contains("faster than the piston compresses it"),
        "{err}"
    );
    let actual: Vec<f64> = column_text(
        &dir.join("leakage_speed.csv"),
        "compression_ratio_actual [-]",
    )
    .iter()
    .map(|v| v.parse().unwrap())
    .collect();
    assert!(actual.iter().all(|r| (r - 1.0).abs() < 0.01), "{actual:?}");

    let (o, _) = analyze_out("leak-normal", &["leakage"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("actual compression ratio 9.45 of 10.90")
            && text(&o).contains("a net 9.10 % of the charge leaks per cycle"),
        "{}",
        text(&o)
    );
    assert!(
        !text(&o).contains("warning") && !text(&o).contains("note:"),
        "{}",
        text(&o)
    );
}

/// The actual ratio over speed is one curve through the speed at which the peak moves past
/// 30° before TDC: with a 20 µm gap in the AP Hornet the peak lies 32° before TDC at 2000 rpm
/// and 30° at 2626, and the ratio went 1.93 → 5.30 there while it was read from the pressure
/// at TDC beyond 30°; now 2.80 → 3.09 (each speed's ratio within 15 % of the one before,
/// rising). And the leaky 7 mm engine at 1000 rpm (7 µm dry gap, CR 40), whose pressure peaks
/// 23° before TDC at 1029 kPa and falls to 530 kPa by TDC, compresses its charge as a ratio of
/// 5.4 would (the isentrope to its peak), not the 13.8 the peak's volume carried on to the
/// clearance made of it.
#[test]
fn the_actual_ratio_is_the_peaks_wherever_the_peak_lies() {
    let (o, dir) = analyze_out("leak-20um", &["leakage", "--gap", "20um"]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = dir.join("leakage_speed.csv");
    let num = |k: &str| -> Vec<f64> {
        column_text(&csv, k)
            .iter()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (ratio, angle) = (
        num("compression_ratio_actual [-]"),
        num("peak_crank_angle [deg]"),
    );
    assert!(
        angle[0] < -30.0 && angle[angle.len() - 1] > -30.0,
        "{angle:?}"
    );
    assert!(
        ratio.windows(2).all(|w| w[1] > w[0] && w[1] < 1.15 * w[0]),
        "{ratio:?}"
    );
    let (o, _) = analyze_out(
        "leak-7um-1000",
        &[
            "leakage",
            "--bore",
            "7mm",
            "--stroke",
            "7mm",
            "--compression-ratio",
            "40",
            "--gap",
            "7um",
            "--land",
            "4mm",
            "--oil-sealing",
            "0",
            "--wall-temperature",
            "450K",
            "--speed",
            "1000rpm",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("peak 1029 kPa with leakage")
            && text(&o).contains("actual compression ratio 5.36 of 36.10"),
        "{}",
        text(&o)
    );
}

/// `operating-range` with a gap so wide (100 µm, dry) that the charge leaks out faster than it
/// is compressed: the pressure peaks 55–95° before TDC, and the command says so, speed by
/// speed in the table; the actual ratio is the peak's, barely above 1 (1.01 at 2000 rpm to
/// 1.36 at 40 000: the faster, the less escapes before the peak), not the TDC pressure's an
/// earlier release jumped to there. The preset's own gap peaks near TDC, and nothing is said.
#[test]
fn operating_range_warns_where_the_peak_is_far_from_tdc() {
    let range = [
        "--speed-min",
        "2000",
        "--speed-max",
        "40000",
        "--points",
        "4",
        "--quiet",
    ];
    let (o, dir) = analyze_out(
        "or-wide-gap",
        &[
            &["operating-range", "--gap", "100um", "--oil-sealing", "0"][..],
            &range[..],
        ]
        .concat(),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("peaks more than 30 deg before TDC at 2000, 14667, 27333, 40000 rpm"),
        "{t}"
    );
    let csv = dir.join("operating_range.csv");
    for a in column_text(&csv, "peak_crank_angle [deg]") {
        let a: f64 = a.parse().unwrap();
        assert!(a < -30.0 && a > -120.0, "{a}");
    }
    let ratios: Vec<f64> = column_text(&csv, "compression_ratio_actual [-]")
        .iter()
        .map(|r| r.parse().unwrap())
        .collect();
    assert!(
        ratios.iter().all(|&r| r > 1.0 && r < 1.5) && ratios.windows(2).all(|w| w[1] > w[0]),
        "{ratios:?}"
    );
    let (o, dir) = analyze_out(
        "or-preset-gap",
        &[&["operating-range"][..], &range[..]].concat(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(!text(&o).contains("from TDC"), "{}", text(&o));
    for a in column_text(&dir.join("operating_range.csv"), "peak_crank_angle [deg]") {
        assert!(a.parse::<f64>().unwrap().abs() <= 30.0, "{a}");
    }
}

/// The speed studies print a line per finished speed on stderr (`--quiet` leaves them out);
/// what they write is the same either way.
#[test]
fn speed_studies_show_progress_per_speed() {
    let range = [
        "--speed-min",
        "10000",
        "--speed-max",
        "30000",
        "--points",
        "3",
    ];
    let (o, dir) = analyze_out(
        "or-progress",
        &[&["operating-range"][..], &range[..]].concat(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    for k in 1..=3 {
        assert!(
            err.contains(&format!("operating range: {k}/3 speeds done")),
            "{err}"
        );
    }
    let (q, quiet_dir) = analyze_out(
        "or-progress-quiet",
        &[&["operating-range", "--quiet"][..], &range[..]].concat(),
    );
    // (no progress; what is left are the warnings of the ignition block's use outside its fit
    // range, the scenario's φ 0.75 and 298.15 K, which --quiet does not silence)
    assert!(q.status.success(), "{}", text(&q));
    let quiet_err = String::from_utf8_lossy(&q.stderr);
    assert!(
        quiet_err
            .lines()
            .all(|l| l.starts_with("warning: ") && l.contains("fit range")
                || l.starts_with("note: operating_range.csv's ignition_fit_extrapolated")),
        "{quiet_err}"
    );
    assert!(!quiet_err.contains("speeds done"), "{quiet_err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("operating_range.csv")).unwrap(),
        std::fs::read_to_string(quiet_dir.join("operating_range.csv")).unwrap()
    );
    let (o, _) = analyze_out(
        "rv-progress",
        &[&["reed-valve", "--max-cycles", "3"][..], &range[..]].concat(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("reed valve: 3/3 speeds done"),
        "{}",
        text(&o)
    );
}

/// The performance map's headline follows its inputs: each ratio's bore at both ends of the
/// speed range asked for; the paper's check (about 7 mm for 30 W at 20 000 rpm and r = 10)
/// only where the map holds that point. A ratio given twice is refused.
#[test]
fn performance_map_headline_follows_its_inputs() {
    let (o, _) = analyze_out(
        "pm-headline",
        &[
            "performance-map",
            "--compression-ratios",
            "6,8",
            "--speed-min",
            "400Hz",
            "--speed-max",
            "1000Hz",
            "--power",
            "50W",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("bore for 50 W, r = 6:"), "{t}");
    assert!(t.contains("at 400 Hz to") && t.contains("at 1 kHz"), "{t}");
    assert!(!t.contains("paper"), "{t}");
    let (o, _) = analyze_out("pm-default", &["performance-map"]);
    let t = text(&o);
    assert!(
        t.contains("bore for 30 W at 333.3 Hz (20 000 rpm), r = 10: 6.95 mm (paper: about 7 mm)"),
        "{t}"
    );
    let (o, _) = analyze_out(
        "pm-twice",
        &["performance-map", "--compression-ratios", "10,10"],
    );
    refused(&o, &["--compression-ratios", "10 is given twice"]);
}

/// The motored engine's bore and stroke are a miniature engine's: a bare `--bore 7` (7 m)
/// ran and reported almost no leakage; it is refused with the unit hint.
#[test]
fn motored_analyses_refuse_a_bore_of_metres() {
    let o = analyze(&["leakage", "--bore", "7", "--out", "x"]);
    refused(
        &o,
        &[
            "--bore = 7: must lie between 1 mm and 100 mm",
            "a bare number is read in metres: write \"7 mm\"",
        ],
    );
    // a bare gap was most likely meant in micrometres
    let o = analyze(&["leakage", "--gap", "5", "--out", "x"]);
    refused(
        &o,
        &[
            "--gap = 5:",
            "a bare number is read in metres: write \"5 µm\"",
        ],
    );
    let o = analyze(&["leakage", "--stroke", "1um", "--out", "x"]);
    refused(&o, &["--stroke = 1um:"]);
    // a length given with its unit: the limits in readable units, and no bare-number hint
    let o = analyze(&["leakage", "--gap", "5mm", "--out", "x"]);
    refused(&o, &["--gap = 5mm: must lie in [0 m, 1 mm)"]);
    assert!(!text(&o).contains("bare number"), "{}", text(&o));
    // a length of metres given with its unit: no bare-number hint (it said `write "1 mm"`)
    for cmd in ["leakage", "operating-range"] {
        let o = analyze(&[cmd, "--bore", "1 m", "--out", "x"]);
        refused(&o, &["--bore = 1 m: must lie between"]);
        assert!(!text(&o).contains("bare number"), "{cmd}: {}", text(&o));
    }
    // a wall no metal survives is refused by name, not run into a negative gas mass
    let o = analyze(&[
        "operating-range",
        "--wall-temperature",
        "5000K",
        "--out",
        "x",
    ]);
    refused(
        &o,
        &["--wall-temperature = 5000K: must lie between 200 K and 1500 K"],
    );
}

/// A reservoir volume given as a bare number is read in m³: `--volume 0.5` (meant as mL)
/// still runs, but with the same bare-number hint `--pe0` gives, on stderr; `--volume 186.6`
/// (186 600 L) is beyond a vessel's 1000 L and refused, after the same hint; with a unit
/// there is none.
#[test]
fn reservoir_points_out_a_bare_volume() {
    let o = analyze(&[
        "reservoir",
        "--volume",
        "0.5",
        "--from",
        "222kPa",
        "--to",
        "235kPa",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        err.contains("warning: --volume 0.5: a bare number is read in m^3, so 0.5 is 500 L")
            && err.contains("e.g. 0.5mL"),
        "{err}"
    );
    let o = analyze(&[
        "reservoir",
        "--volume",
        "186.6",
        "--from",
        "222kPa",
        "--to",
        "235kPa",
    ]);
    refused(
        &o,
        &[
            "warning: --volume 186.6: a bare number is read in m^3, so 186.6 is 186600 L",
            "e.g. 186.6mL",
            "--volume = 186.6: must lie between 0.1 mL and 1000 L",
        ],
    );
    let o = analyze(&[
        "reservoir",
        "--volume",
        "186.6mL",
        "--from",
        "222kPa",
        "--to",
        "235kPa",
    ]);
    assert!(o.status.success() && o.stderr.is_empty(), "{}", text(&o));
}

/// `--ps` at or below the atmosphere has its own reason (the compressor fills the supply from
/// the atmosphere), not `--pe0`'s expansion to the atmosphere.
#[test]
fn fpc_gives_the_supply_pressure_its_own_reason() {
    let o = analyze(&["fpc", "--pe0", "3548kPa", "--ps", "90kPa"]);
    refused(
        &o,
        &[
            "--ps = 90kPa",
            "above --patm = 101.3 kPa",
            "fills the supply from the atmosphere",
        ],
    );
    assert!(!text(&o).contains("expand"), "{}", text(&o));
}

/// `operating-range` names the scenario file it was given (it named the preset the file was
/// copied from), and echoes bare intake conditions with the SI units they were read in.
#[test]
fn operating_range_names_its_scenario_file_and_the_units_it_read() {
    let dir = tmp("or-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.toml");
    std::fs::write(&file, common::preset_text("tian2009")).unwrap();
    let (o, _) = analyze_out(
        "or-file-out",
        &[
            "operating-range",
            "--quiet",
            "--points",
            "2",
            "--scenario",
            file.to_str().unwrap(),
            "--intake-temperature",
            "300",
            "--intake-pressure",
            "101325",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("mine.toml [combustion.ignition]"), "{t}");
    assert!(t.contains("from 300 K at 101325 Pa"), "{t}");
}

/// Every bare quantity of `analyze reservoir` is pointed out, not only `--volume`:
/// `--fuel-mass 1.05` (meant as mg) is read as 1.05 kg and gave η_total 0.000 % silently.
/// A fuel mass that is not positive is refused as written (`-1mg`, not `-0.000001`), and an
/// LHV of the wrong kind is refused even without `--fuel-mass`.
#[test]
fn reservoir_points_out_every_bare_quantity_and_checks_the_fuel_inputs() {
    let base = [
        "reservoir",
        "--volume",
        "186.6mL",
        "--from",
        "222.75kPa",
        "--to",
        "235kPa",
    ];
    let o = analyze(&[&base[..], &["--fuel-mass", "1.05"]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        err.contains("warning: --fuel-mass 1.05: a bare number is read in kg, so 1.05 is 1.05 kg")
            && err.contains("e.g. 1.05mg"),
        "{err}"
    );
    let o = analyze(&[
        "reservoir",
        "--volume",
        "186.6mL",
        "--from",
        "222750",
        "--to",
        "235kPa",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: --from 222750: a bare number is read in Pa"),
        "{err}"
    );
    let o = analyze(&[&base[..], &["--fuel-mass", "-1mg"]].concat());
    refused(&o, &["--fuel-mass = -1mg: must be greater than zero"]);
    assert!(!text(&o).contains("-0.000001"), "{}", text(&o));
    let o = analyze(&[&base[..], &["--lhv", "46MJ"]].concat());
    refused(&o, &["--lhv"]);
    let o = analyze(&[&base[..], &["--lhv", "-46MJ/kg"]].concat());
    refused(&o, &["--lhv = -46MJ/kg: must be greater than zero"]);
    // with units throughout: no warning
    let o = analyze(&[&base[..], &["--fuel-mass", "1.05mg", "--lhv", "46.35MJ/kg"]].concat());
    assert!(o.status.success() && o.stderr.is_empty(), "{}", text(&o));
}

/// `analyze fpc --fuel` names the fuels it accepts, as the scenario's `combustion.fuel` does.
#[test]
fn fpc_lists_the_fuels() {
    let o = analyze(&["fpc", "--pe0", "3548kPa", "--ps", "653kPa", "--fuel", "XYZ"]);
    refused(
        &o,
        &[
            "--fuel = XYZ:",
            "C3H8 (propane, the paper's), CH4, H2, CO, NC7H16 (n-heptane) or NC12H26 (n-dodecane)",
        ],
    );
}

/// The bare-number hint is right whichever way the number was meant: a fuel mass already in kg
/// (`1.05e-6`) is shown as the 1.05 mg it is read as, after `1.05e-6mg` for digits meant in mg
/// (it suggested only `1.05e-6mg`, a million times less than meant).
#[test]
fn a_bare_number_hint_gives_the_value_read_in_the_example_unit() {
    let o = analyze(&[
        "reservoir",
        "--volume",
        "186.6mL",
        "--from",
        "222.75kPa",
        "--to",
        "235kPa",
        "--fuel-mass",
        "1.05e-6",
    ]);
    let t = text(&o);
    assert!(
        t.contains("1.05e-6 is 1.05 mg: give a unit, e.g. 1.05e-6mg if 1.05e-6 was meant in mg (the value read is 1.05mg)"),
        "{t}"
    );
}

/// Values a fuzz run found accepted and then run for minutes, or into nonsense: each is
/// refused by its option, with what is allowed.
#[test]
fn absurd_analysis_inputs_are_refused_by_name() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["leakage", "--speed", "1e-30 rpm", "--out", "x"],
            &["--speed = 1e-30 rpm", "at least 100 rpm"],
        ),
        (
            &["reed-valve", "--speed-min", "1e-30 rpm", "--out", "x"],
            &["--speed-min", "between 600 rpm and 300000 rpm"],
        ),
        (
            &["performance-map", "--aspect-ratio", "1e-30", "--out", "x"],
            &["--aspect-ratio = 1e-30", "between 0.1 and 10"],
        ),
        (
            &["performance-map", "--power", "1e-30 W", "--out", "x"],
            &["--power", "at least 1 mW"],
        ),
        (
            &[
                "performance-map",
                "--compression-ratios",
                "10,1e30",
                "--out",
                "x",
            ],
            &["--compression-ratios", "at most 100"],
        ),
        (
            &[
                "operating-range",
                "--intake-temperature",
                "1e30 K",
                "--out",
                "x",
            ],
            &["--intake-temperature", "between 200 K and 1000 K"],
        ),
        (
            &[
                "reservoir",
                "--volume",
                "1 L",
                "--from",
                "1e30 Pa",
                "--to",
                "200 kPa",
            ],
            &["--from", "at most 100 MPa"],
        ),
        (
            &[
                "reservoir",
                "--volume",
                "1 L",
                "--from",
                "200 kPa",
                "--to",
                "300 kPa",
                "--patm",
                "1e-30 Pa",
            ],
            &["--patm", "at least 1 kPa"],
        ),
        (
            &[
                "reed-valve",
                "--scenario",
                "/no/such/file.toml",
                "--out",
                "x",
            ],
            &["--scenario /no/such/file.toml: no such file", "tian2009"],
        ),
    ];
    for (args, needles) in cases {
        refused(&analyze(args), needles);
    }
    // an ignition block a scenario would refuse is refused here too (a negative threshold
    // made every speed viable)
    let d = tmp("neg-ignition");
    let block = d.join("ign.toml");
    std::fs::write(
        &block,
        "[combustion.ignition]\nmodel = \"arrhenius-integral\"\nc1 = 198.9\nc2 = -4356.4\nn = 0.8039\na = 1.1496\nb = 0.0\nthreshold = -1.0\n",
    )
    .unwrap();
    let o = analyze(&[
        "operating-range",
        "--ignition",
        block.to_str().unwrap(),
        "--points",
        "2",
        "--out",
        d.join("o").to_str().unwrap(),
    ]);
    refused(
        &o,
        &["`combustion.ignition.threshold` = -1 mol/m^3: must be greater than zero"],
    );
    // a species that is no fuel is the option's fault
    let o = analyze(&[
        "fpc", "--fuel", "N2", "--pe0", "3548 kPa", "--ps", "653 kPa",
    ]);
    refused(&o, &["--fuel = N2:", "is not a fuel"]);
    // the closed forms of a design that consumes more air than it delivers say so
    let o = analyze(&["fpc", "--pe0", "101.4 kPa", "--ps", "653 kPa"]);
    assert!(o.status.success(), "{}", text(&o));
    // (with its value and why, as `simulate` warns of its closed forms)
    assert!(
        text(&o).contains("warning: eta_invest (Eq. 8) = -105713669.71 %, below 0 %: the expansion does 0.1873 J per kilogram of charge")
            && text(&o).contains("warning: eta_sys (Eq. 10, eta_ke · eta_pe · eta_invest) = -2.98 %"),
        "{}",
        text(&o)
    );
    // `--json` carries the same warnings as `warnings` (it printed none), and names them on
    // the terminal too; a design without any has an empty list
    let o = analyze(&["fpc", "--pe0", "101.4 kPa", "--ps", "653 kPa", "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    let w: Vec<&str> = v["warnings"]
        .as_array()
        .expect("a warnings list")
        .iter()
        .filter_map(|w| w.as_str())
        .collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].starts_with("eta_invest (Eq. 8) = -105713669.71 %"),
        "{w:?}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: eta_invest (Eq. 8)"));
    let o = analyze(&["fpc", "--pe0", "3548 kPa", "--ps", "653 kPa", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["warnings"].as_array().map(Vec::len), Some(0), "{v}");
}

/// The crank-driven commands set each run's `simulation.nominal_frequency` to its speed, which
/// a scenario allows from 10 Hz to 5 kHz: `--speed-min "300 rpm"` ran every speed and was then
/// refused as `simulation.nominal_frequency = 5 Hz`, writing nothing. Each end is refused up
/// front by its own option, as given, with the range in rpm; the range's own ends run.
#[test]
fn crank_commands_refuse_speeds_outside_their_runs_up_front() {
    for cmd in ["reed-valve", "speed-map"] {
        let out = tmp_path(&format!("crank-range-{cmd}"));
        for (range, needle) in [
            (
                ["--speed-min", "300 rpm", "--speed-max", "5000 rpm"],
                "--speed-min = 300 rpm",
            ),
            (
                ["--speed-min", "5000", "--speed-max", "400000"],
                "--speed-max = 400000 rpm",
            ),
        ] {
            let o = analyze(
                &[
                    &[cmd, "--points", "3"][..],
                    &range[..],
                    &["--out", out.to_str().unwrap()][..],
                ]
                .concat(),
            );
            refused(
                &o,
                &[
                    needle,
                    "must lie between 600 rpm and 300000 rpm",
                    "nominal_frequency",
                ],
            );
            // nothing ran and nothing was written
            let t = text(&o);
            assert!(!t.contains("speeds done"), "{t}");
            assert!(!out.exists(), "{cmd} made {}", out.display());
        }
    }
    let (o, dir) = analyze_out(
        "crank-range-ends",
        &[
            "reed-valve",
            "--quiet",
            "--points",
            "2",
            "--speed-min",
            "600",
            "--speed-max",
            "300000",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        column_text(&dir.join("reed_valve.csv"), "speed [rpm]"),
        ["600", "300000"]
    );
}

/// Options bounded as the scenario bounds the field they stand for: `operating-range
/// --equivalence-ratio 5` ran (a scenario's `carburettor.equivalence_ratio` lies in (0, 3]), and
/// `--gap "1 mm"` ran in `leakage` and `operating-range` (a scenario's leakage gaps lie in
/// [0, 1 mm)). A negative count is told a whole number is wanted, not that 0 and 1 are (which
/// `--points` refuses).
#[test]
fn options_are_bounded_as_their_scenario_fields() {
    let out = tmp_path("bounded-as-fields");
    let o = analyze(&[
        "operating-range",
        "--equivalence-ratio",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    refused(
        &o,
        &[
            "--equivalence-ratio = 5: must lie in (0, 3]",
            "carburettor.equivalence_ratio",
        ],
    );
    for cmd in ["leakage", "operating-range"] {
        for option in ["--gap", "--gap-bdc"] {
            let o = analyze(&[cmd, option, "1 mm", "--out", out.to_str().unwrap()]);
            refused(
                &o,
                &[
                    &format!("{option} = 1 mm: must lie in [0 m, 1 mm)"),
                    "leakage gaps",
                ],
            );
        }
    }
    assert!(!out.exists());
    // the ends that are allowed run
    let (o, _) = analyze_out(
        "bounded-as-fields-ends",
        &[
            "operating-range",
            "--quiet",
            "--points",
            "2",
            "--equivalence-ratio",
            "3",
            "--gap",
            "0.999 mm",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = analyze(&["reed-valve", "--points=-3", "--out", "x"]);
    refused(
        &o,
        &["-3 is negative: expected a count, a whole number (e.g. 12)"],
    );
    assert!(!text(&o).contains("0, 1, 2"), "{}", text(&o));
}
