//! `freepiston`: simulate and analyse free-piston engine compressors.
//!
//! Exit codes: 0 success; 1 a simulation failed (what was computed is still written);
//! 2 bad input (a scenario field, a unit, an argument).

mod analyze;
mod plots;
mod simulate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Simulate and analyse free-piston engine compressors.
#[derive(Parser, Debug)]
#[command(name = "freepiston", version, about, long_about = None)]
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
    /// Closed-form analyses (Riofrio & Barth).
    #[command(subcommand)]
    Analyze(analyze::Analyze),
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

fn main() -> ExitCode {
    let cli = Cli::parse();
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
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
