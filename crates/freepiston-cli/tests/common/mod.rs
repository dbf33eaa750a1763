//! Helpers shared by the command-line tests: the real binary, a fresh temporary folder per
//! test, and what a command printed.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::PathBuf;
use std::process::{Command, Output};

/// The `freepiston` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_freepiston"))
}

/// The folder [`tmp`] makes for `name` (named after the test binary, the process and `name`).
pub fn tmp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "freepiston-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ))
}

/// An empty folder for one test.
pub fn tmp(name: &str) -> PathBuf {
    let d = tmp_path(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard output followed by standard error.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A preset's scenario text, as `simulate --print-scenario` prints it.
pub fn preset_text(name: &str) -> String {
    let o = bin()
        .args(["simulate", "--preset", name, "--print-scenario"])
        .output()
        .unwrap();
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

/// A copy of `preset`'s scenario text with each `from` replaced by `to` (once; each must be
/// there), written to `dir/name.toml`; its path.
pub fn edited_preset(
    preset: &str,
    dir: &std::path::Path,
    name: &str,
    edits: &[(&str, &str)],
) -> String {
    let mut toml = preset_text(preset);
    for (from, to) in edits {
        assert!(toml.contains(from), "{preset} has no {from:?}");
        toml = toml.replacen(from, to, 1);
    }
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, toml).unwrap();
    file.to_str().unwrap().to_string()
}

/// `freepiston analyze <args> --out <a fresh folder named by tag>`: what it printed and the
/// folder.
pub fn analyze_out(tag: &str, args: &[&str]) -> (Output, PathBuf) {
    let dir = tmp(tag);
    let o = bin()
        .arg("analyze")
        .args(args)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    (o, dir)
}

/// A column of a CSV as the text written (so that `2000` and `2000.0000000000002` differ).
pub fn column_text(path: &std::path::Path, name: &str) -> Vec<String> {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap_or("").to_string())
        .collect()
}
