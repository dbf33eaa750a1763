//! `freepiston`: simulate and analyse free-piston engine compressors.
//!
//! Exit codes: 0 success; 1 a simulation failed (what was computed is still written) or an
//! output could not be written; 2 bad input (a scenario field, a unit, an argument, an `--out`
//! that cannot be used).

mod analyze;
mod design;
mod hcci_analyses;
mod hcci_report;
mod kinetics;
mod plots;
mod simulate;
mod sweep;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Simulate and analyse free-piston engine compressors.
#[derive(Parser, Debug)]
#[command(
    name = "freepiston",
    version,
    about = "Simulate and analyse free-piston engine compressors",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List the built-in scenarios.
    Presets,
    /// Run a scenario (a TOML file or a preset) and write summary, time series and plots.
    Simulate(simulate::Args),
    /// Analyses: closed forms (Riofrio & Barth, Tian et al. Fig. 3) and speed studies of the
    /// HCCI engine (leakage, operating range, reed valve, speed map).
    #[command(subcommand)]
    Analyze(analyze::Analyze),
    /// Constant-volume ignition delay of a fuel–oxidizer mixture from a Cantera YAML mechanism.
    IgnitionDelay(kinetics::IgnitionDelayArgs),
    /// Compression ratio needed to ignite over engine speed (Tian et al. Fig. 6).
    IgnitionCurve(kinetics::IgnitionCurveArgs),
    /// Fit the engine's ignition-integral coefficients to detailed kinetics.
    FitIgnition(kinetics::FitIgnitionArgs),
    /// Sweep scenario fields over a grid or a Latin hypercube, in parallel, with resume.
    Sweep(sweep::SweepArgs),
    /// Optimise a summary metric over scenario fields.
    Optimize(sweep::OptimizeArgs),
    /// Regenerate the papers' figures from the simulator.
    Figures(sweep::FiguresArgs),
    /// Design procedures (Tian et al.'s for the HCCI engine compressor).
    #[command(subcommand)]
    Design(design::Design),
}

/// What a command that runs a scenario (`simulate`, `sweep`, `optimize`) is told when it is
/// given neither a scenario file nor `--preset`.
pub const NO_SCENARIO: &str = "give a scenario file or --preset NAME (see `freepiston presets`)";

/// The group of a command's scenario, its `FILE` or its `--preset` (exactly one), so that the
/// usage line shows them as the alternatives they are: `<FILE|--preset <PRESET>>`. Giving both
/// is clap's own conflict error; giving neither is told [`NO_SCENARIO`] ([`parse_error`]).
pub fn scenario_group() -> clap::ArgGroup {
    clap::ArgGroup::new(SCENARIO_GROUP)
        .args(["file", "preset"])
        .required(true)
        .multiple(false)
}

/// The id of [`scenario_group`].
const SCENARIO_GROUP: &str = "scenario";

/// The message of a command line clap refuses: [`NO_SCENARIO`] when all it lacks is the
/// scenario ([`scenario_group`], as the usage line names it), clap's own otherwise.
fn parse_error(e: &clap::Error) -> Option<&'static str> {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() != ErrorKind::MissingRequiredArgument {
        return None;
    }
    match e.get(ContextKind::InvalidArg) {
        Some(ContextValue::Strings(missing))
            if missing.len() == 1 && missing[0].starts_with("<FILE|--preset") =>
        {
            Some(NO_SCENARIO)
        }
        _ => None,
    }
}

/// An error with the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    /// 1 for a failed computation, 2 for bad input.
    pub code: u8,
    /// The message.
    pub message: String,
}

impl Failure {
    /// Bad input (exit 2).
    pub fn input(message: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }
    /// A failed computation or I/O error (exit 1).
    pub fn run(message: impl std::fmt::Display) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

/// Create the output folder `dir` (an `--out`) if it is missing, and check that a file can be
/// written into it (a small file created and removed), so that a folder that cannot be used is
/// known before the work, not after it. Every `--out` that cannot be used is bad input (exit
/// 2), told with the path and the system's reason: a path that exists and is not a folder, a
/// folder that cannot be created (a file on the way, a name too long, a place that takes no
/// folders), a folder that cannot be written into (read-only).
pub fn out_folder(dir: &std::path::Path) -> Result<(), Failure> {
    if dir.exists() && !dir.is_dir() {
        return Err(Failure::input(format!(
            "--out {}: is a file, not a folder (give a folder; it is created if missing)",
            dir.display()
        )));
    }
    // the path as its components, which drops a `.` inside or at the end (`X/sub/.`), where
    // `create_dir_all` would look for `X` as the parent and fail with "No such file"
    let clean: std::path::PathBuf = dir.components().collect();
    std::fs::create_dir_all(&clean).map_err(|e| {
        Failure::input(format!(
            "--out {}: cannot create the folder: {e} (give a folder that can be created, or an existing one to write into)",
            dir.display()
        ))
    })?;
    probe_writable(dir)
}

/// The checks of [`out_folder`], with its refusals, for a command that makes its folder only
/// once its run has found the input good (`optimize` and `design hcci`: a refusal leaves no
/// folder behind): the folders it had to create to probe `dir` (`dir` and each missing parent)
/// are removed again, the deepest first, each only if empty. They are made here one by one
/// along the path as written, and each one made is recorded, so that one made on the way
/// through a `..` (`X/y/../sub` makes `X/y` and `X/sub`) goes too, and one that was there
/// already (`X/sub`) stays.
pub fn out_folder_probe(dir: &std::path::Path) -> Result<(), Failure> {
    let mut prefix = std::path::PathBuf::new();
    let mut made = Vec::new();
    for c in dir.components() {
        prefix.push(c);
        if matches!(c, std::path::Component::Normal(_)) && prefix.symlink_metadata().is_err() {
            // a folder that cannot be made is `out_folder`'s to tell, below
            if std::fs::create_dir(&prefix).is_err() {
                break;
            }
            made.push(prefix.clone());
        }
    }
    let checked = out_folder(dir);
    for p in made.iter().rev() {
        if std::fs::remove_dir(p).is_err() {
            break;
        }
    }
    checked
}

/// Whether a file can be created in `dir` and removed again (a hidden file named after this
/// process, so that two runs into one folder do not meet); refused as bad input otherwise.
fn probe_writable(dir: &std::path::Path) -> Result<(), Failure> {
    use std::io::Write as _;
    let probe = dir.join(format!(".freepiston-write-probe-{}", std::process::id()));
    let refused = |e: std::io::Error| {
        Failure::input(format!(
            "--out {}: cannot write into the folder: {e} (give a folder you can write to)",
            dir.display()
        ))
    };
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&probe)
        .and_then(|mut f| f.write_all(b"freepiston"));
    let removed = std::fs::remove_file(&probe);
    match (written, removed) {
        (Err(e), _) => Err(refused(e)),
        (Ok(()), Err(e)) => Err(Failure::input(format!(
            "--out {}: cannot remove a file from the folder ({}): {e} (give a folder you can write to)",
            dir.display(),
            probe.display()
        ))),
        (Ok(()), Ok(())) => Ok(()),
    }
}

/// Value parser of a count option (`--shots`, `--threads`, `--max-evals`, `--points`, …): a
/// whole number, with a message that says so for a negative or fractional value (clap's own
/// says "invalid digit found in string"). Each option's own range is checked where it is used,
/// so the message names no smallest count (`--points` refuses 0 and 1, `--shots` 0).
pub fn count(s: &str) -> Result<usize, String> {
    let t = s.trim();
    if let Ok(n) = t.parse::<usize>() {
        return Ok(n);
    }
    match t.parse::<f64>() {
        Ok(v) if v < 0.0 => Err(format!(
            "{t} is negative: expected a count, a whole number (e.g. 12)"
        )),
        Ok(_) => Err(format!(
            "{t} is not a whole number: expected a count (e.g. 12)"
        )),
        Err(_) => Err("expected a count, a whole number (e.g. 12)".to_string()),
    }
}

/// Restore the default action of SIGPIPE (terminate quietly). The Rust runtime ignores SIGPIPE,
/// so a write to a closed pipe (`freepiston ... | head -1`) fails with EPIPE, and `println!`
/// panics on that error ("failed printing to stdout: Broken pipe", exit 101). With the default
/// action the process ends silently as soon as its reader has gone, like any Unix filter.
///
/// And ignore SIGXFSZ: a file grown past the process's size limit (`ulimit -f`) is then a
/// write error (EFBIG) that the output code handles as it documents (the incomplete file
/// removed, named in `unwritten_files`, the other files written), instead of the signal's
/// default action killing the run and leaving a truncated `timeseries.csv` behind.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called first thing in `main`, before any other thread exists; `signal` with
    // `SIG_DFL` or `SIG_IGN` installs no handler, so there is no handler code to be
    // async-signal-safe.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// The command line with a negative value joined to its option: `--volume -186.6mL` becomes
/// `--volume=-186.6mL`. clap takes a separate token that starts with `-` for an option (and
/// says "unexpected argument '-1'"), so a negative quantity would never reach the option's own
/// check, which names what is allowed. A token counts as a negative value when a `-` is followed
/// by a digit or a point, or spells `-inf`/`-nan`; an option that takes no value then gets
/// clap's own "no value expected" message. Every other token is passed on unchanged.
fn negative_values_joined(args: impl IntoIterator<Item = OsString>) -> Vec<OsString> {
    let mut out: Vec<OsString> = Vec::new();
    for arg in args {
        let negative = arg.to_str().is_some_and(|s| {
            let mut c = s.chars();
            let lower = s.to_ascii_lowercase();
            (c.next() == Some('-') && c.next().is_some_and(|d| d.is_ascii_digit() || d == '.'))
                || lower.starts_with("-inf")
                || lower.starts_with("-nan")
        });
        let option = out
            .last()
            .and_then(|o| o.to_str())
            .is_some_and(|o| o.len() > 2 && o.starts_with("--") && !o.contains('='));
        if negative && option {
            if let Some(last) = out.last_mut() {
                last.push("=");
                last.push(&arg);
                continue;
            }
        }
        out.push(arg);
    }
    out
}

fn main() -> ExitCode {
    #[cfg(unix)]
    default_sigpipe();
    let cli = match Cli::try_parse_from(negative_values_joined(std::env::args_os())) {
        Ok(cli) => cli,
        Err(e) => match parse_error(&e) {
            Some(message) => {
                eprintln!("error: {message}");
                return ExitCode::from(2);
            }
            None => e.exit(),
        },
    };
    let result = match cli.command {
        Command::Presets => {
            println!(
                "Built-in scenarios (run one with `freepiston simulate --preset NAME --out DIR`):"
            );
            for p in freepiston::scenario::presets::PRESETS {
                println!("  {:<30} {}", p.name, p.summary);
            }
            Ok(())
        }
        Command::Simulate(args) => simulate::run(args),
        Command::Analyze(a) => analyze::run(a),
        Command::IgnitionDelay(a) => kinetics::ignition_delay(a),
        Command::IgnitionCurve(a) => kinetics::ignition_curve(a),
        Command::FitIgnition(a) => kinetics::fit_ignition(a),
        Command::Sweep(a) => sweep::sweep(a),
        Command::Optimize(a) => sweep::optimize(a),
        Command::Figures(a) => sweep::figures(a),
        Command::Design(d) => design::run(d),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joined(args: &[&str]) -> Vec<String> {
        negative_values_joined(args.iter().map(OsString::from))
            .into_iter()
            .map(|a| a.into_string().unwrap())
            .collect()
    }

    /// The folder probe of `optimize` and `design hcci` removes every folder it made, one made
    /// on the way through a `..` too (`X/y/../sub` left `X/y` behind), and leaves one that
    /// was there; `X/sub/.` is a usable `--out` (it was refused: "No such file or directory").
    #[test]
    fn the_out_folder_probe_leaves_nothing_behind_and_takes_a_trailing_dot() {
        let base = std::env::temp_dir().join(format!("fp-probe-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&base).unwrap();
        let through_parent = base.join("y").join("..").join("sub");
        out_folder_probe(&through_parent).unwrap();
        assert!(!base.join("y").exists() && !base.join("sub").exists());
        // a folder that was there stays (here reached through a missing `y/..`)
        std::fs::create_dir(base.join("sub")).unwrap();
        out_folder_probe(&through_parent).unwrap();
        assert!(base.join("sub").is_dir() && !base.join("y").exists());
        std::fs::remove_dir(base.join("sub")).unwrap();
        let dotted = base.join("sub").join(".");
        out_folder_probe(&dotted).unwrap();
        assert!(!base.join("sub").exists());
        out_folder(&dotted).unwrap();
        assert!(base.join("sub").is_dir());
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn a_negative_value_is_joined_to_its_option_and_nothing_else_is_touched() {
        assert_eq!(joined(&["fp", "--pe0", "-inf"]), ["fp", "--pe0=-inf"]);
        let j = joined(&[
            "fp",
            "analyze",
            "reservoir",
            "--volume",
            "-186.6mL",
            "--to",
            "-.5 bar",
        ]);
        assert_eq!(
            j,
            [
                "fp",
                "analyze",
                "reservoir",
                "--volume=-186.6mL",
                "--to=-.5 bar"
            ]
        );
        // options, option=value pairs, a lone dash and positional values stay as they are
        let plain = [
            "fp", "simulate", "--out", "-", "x.toml", "--vary", "a=-1..2", "-h",
        ];
        assert_eq!(joined(&plain), plain);
        assert_eq!(joined(&["fp", "--a=1", "-2"]), ["fp", "--a=1", "-2"]);
    }

    #[test]
    fn a_negative_value_reaches_the_options_own_check() {
        let cli = Cli::try_parse_from(negative_values_joined(
            [
                "fp",
                "analyze",
                "reservoir",
                "--volume",
                "-186.6mL",
                "--from",
                "2 bar",
                "--to",
                "3 bar",
            ]
            .map(OsString::from),
        ));
        assert!(cli.is_ok(), "{:?}", cli.err().map(|e| e.to_string()));
        // a missing value is still clap's own message
        let e = Cli::try_parse_from(negative_values_joined(
            [
                "fp",
                "analyze",
                "reservoir",
                "--volume",
                "--from",
                "2 bar",
                "--to",
                "3 bar",
            ]
            .map(OsString::from),
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("a value is required for '--volume"), "{e}");
    }

    #[test]
    fn a_count_option_says_what_it_takes() {
        assert_eq!(count("12"), Ok(12));
        let e = Cli::try_parse_from(negative_values_joined(
            [
                "fp",
                "simulate",
                "--preset",
                "riofrio-barth",
                "--shots",
                "-5",
            ]
            .map(OsString::from),
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("--shots") && e.contains("-5 is negative: expected a count"),
            "{e}"
        );
        assert!(count("2.5").unwrap_err().contains("not a whole number"));
        assert!(count("x").unwrap_err().contains("a whole number"));
    }
}
