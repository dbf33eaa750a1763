//! An `--out` of `sweep` and `optimize` that cannot be used is bad input told at once (exit 2,
//! with the path and the system's reason, before any case or evaluation runs), as every other
//! command's.

use std::path::Path;
use std::process::Output;

mod common;
use common::{bin, text, tmp};

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `sweep --out` below a file, with a name too long, or where no file can be made (`/proc`):
/// exit 2 with the path and the system's reason, as `simulate` says it (it was exit 1, "error:
/// DIR: Not a directory", once the sweep had started). A `--resume` into a missing folder is
/// still refused as nothing to resume, and makes no folder.
#[test]
fn a_sweep_out_that_cannot_be_used_is_bad_input() {
    let d = tmp("sweep-out");
    std::fs::write(d.join("afile"), "mine").unwrap();
    let below = d.join("afile").join("sub");
    let long = d.join("x".repeat(300));
    let mut cases = vec![
        (below.clone(), "cannot create the folder: Not a directory"),
        (long, "cannot create the folder: File name too long"),
        (d.join("afile"), "is a file, not a folder"),
    ];
    if cfg!(target_os = "linux") {
        cases.push((
            Path::new("/proc/self").to_path_buf(),
            "cannot write into the folder: ",
        ));
        cases.push((
            Path::new("/proc/x").to_path_buf(),
            "cannot create the folder: No such file or directory",
        ));
    }
    for (out, why) in &cases {
        let o = run(&[
            "sweep",
            "--preset",
            "riofrio-barth",
            "--vary",
            "piston.mass=200g..300g:2",
            "--out",
            s(out),
            "--no-plots",
        ]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {t}", out.display());
        assert!(
            t.contains(&format!("--out {}: {why}", out.display())),
            "{}: {t}",
            out.display()
        );
        // before the sweep: nothing announced, no case run
        assert!(!t.contains("sweep of preset"), "{t}");
    }
    assert_eq!(std::fs::read_to_string(d.join("afile")).unwrap(), "mine");
    let missing = d.join("missing").join("sw");
    let o = run(&[
        "sweep",
        "--preset",
        "riofrio-barth",
        "--vary",
        "piston.mass=200g..300g:2",
        "--out",
        s(&missing),
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("nothing to resume"), "{}", text(&o));
    assert!(!d.join("missing").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// `optimize --out` that cannot be used is refused before the first evaluation (it ran the
/// whole search and then refused the folder, the search lost); a folder the check had to make
/// is removed again when a later check refuses the input, so a refusal leaves none behind.
#[test]
fn an_optimize_out_that_cannot_be_used_is_refused_before_the_search() {
    let d = tmp("optimize-out");
    std::fs::write(d.join("afile"), "mine").unwrap();
    let below = d.join("afile").join("sub");
    let args = |out: &Path, evals: &str| {
        run(&[
            "optimize",
            "--preset",
            "riofrio-barth",
            "--objective",
            "eta_sys",
            "--maximize",
            "--vary",
            "piston.mass=200g..300g",
            "--max-evals",
            evals,
            "--out",
            s(out),
        ])
    };
    let o = args(&below, "4");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(&format!(
            "--out {}: cannot create the folder: Not a directory",
            below.display()
        )),
        "{t}"
    );
    assert!(!t.contains("eval "), "the search ran: {t}");
    assert!(!t.contains("optimize eta_sys of"), "{t}");
    // refused after the folder check (too few evaluations): the folders made to probe it are gone
    let nested = d.join("new").join("a").join("b");
    let o = args(&nested, "0");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--max-evals = 0"), "{t}");
    assert!(!d.join("new").exists(), "the refusal left a folder behind");
    let _ = std::fs::remove_dir_all(&d);
}
