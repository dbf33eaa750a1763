//! The tian2009 figures quoted as defaults in `analyze reed-valve --help` and
//! `analyze speed-map --help` are those of the preset's free limit cycle, which the runs use;
//! `operating-range`'s `--gap-bdc` default is what its help says.

mod common;
use common::{bin, text, tmp};

#[test]
fn crank_help_quotes_the_limit_cycle_of_tian2009() {
    let d = tmp("help-defaults");
    let o = bin()
        .args(["simulate", "--preset", "tian2009", "--quiet", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let tdc = format!("tian2009: {:.3} mm", s["x_tdc"].as_f64().unwrap() * 1e3);
    let bdc = format!("tian2009: {:.3} mm", s["x_bdc"].as_f64().unwrap() * 1e3);
    for cmd in ["reed-valve", "speed-map"] {
        let o = bin().args(["analyze", cmd, "--help"]).output().unwrap();
        // clap may wrap the help: compare with the whitespace collapsed
        let help = String::from_utf8_lossy(&o.stdout)
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            help.contains(&tdc) && help.contains(&bdc),
            "{cmd}: want {tdc}, {bdc}: {help}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `--gap-bdc` follows `--gap` when only `--gap` is given (a uniform gap), as the help says:
/// a zero `--gap` alone seals the whole stroke, and nothing leaks.
#[test]
fn the_bdc_gap_follows_the_tdc_gap_as_the_help_says() {
    let o = bin()
        .args(["analyze", "operating-range", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        help.contains("--gap when that is given (a uniform gap)"),
        "{help}"
    );
    let d = tmp("gap-bdc-follows");
    let o = bin()
        .args([
            "analyze",
            "operating-range",
            "--gap",
            "0um",
            "--points",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let body = std::fs::read_to_string(d.join("operating_range.csv")).unwrap();
    let mut lines = body.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| h.starts_with("leaked_fraction_per_cycle"))
        .unwrap();
    for line in lines {
        let leaked: f64 = line.split(',').nth(k).unwrap().parse().unwrap();
        assert_eq!(leaked, 0.0, "{line}");
    }
    std::fs::remove_dir_all(&d).ok();
}
