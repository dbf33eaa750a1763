//! An `--out` that cannot be used is refused as bad input (exit 2) before the run.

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
/// (`/proc`). (A sweep makes its folder itself.)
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
