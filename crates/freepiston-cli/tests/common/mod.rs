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
