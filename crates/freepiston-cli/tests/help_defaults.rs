//! The tian2009 figures quoted as defaults in `analyze reed-valve --help` and
//! `analyze speed-map --help` are those of the preset's free limit cycle, which the runs use.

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
