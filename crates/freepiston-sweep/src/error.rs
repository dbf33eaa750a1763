//! The error type of sweeps and optimisations.

use std::path::PathBuf;

/// Everything that can stop a sweep or an optimisation before it starts, or while it writes
/// its results. (A case that fails is not an error: it is recorded with its reason.)
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--vary` specification could not be read.
    #[error("--vary {text:?}: {reason}")]
    Vary {
        /// The specification as given.
        text: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// A `--constraint` could not be read.
    #[error("--constraint {text:?}: {reason}")]
    Constraint {
        /// The constraint as given.
        text: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The bound of a `--constraint` has a unit that is unknown or of the wrong kind for
    /// its metric (`peak_piston_speed<=8 kg`).
    #[error("--constraint {text:?}: the bound's unit `{unit}` {given}; `{key}` {expected}")]
    ConstraintUnit {
        /// The constraint as given.
        text: String,
        /// The metric key.
        key: String,
        /// The unit as written after the number (`kg`).
        unit: String,
        /// What that unit is (`is a mass (kg)`, `is not a unit freepiston knows`).
        given: String,
        /// What the metric needs (`is a velocity: give the bound in m/s, e.g. "8 m/s", or as
        /// a plain number in m/s`).
        expected: String,
    },
    /// Other options that do not fit together (no variable, `--lhs 0`, ...).
    #[error("{0}")]
    Options(String),
    /// The scenario refuses a varied field (unknown path, wrong unit, wrong type).
    #[error("--vary {path}: {message}")]
    Field {
        /// The dotted path.
        path: String,
        /// The scenario's message.
        message: String,
    },
    /// A varied field that the base's runs do not use: it starts from a `[restart]` state,
    /// which sets what the field would (every case would run the same engine).
    #[error(
        "--vary {path}: the scenario starts from its [restart] state, so its runs do not use \
         this field ({why}) and every case would run the same engine; vary it on a scenario \
         without [restart] (the documented start), or vary a field of the design"
    )]
    UnusedByRestart {
        /// The dotted path.
        path: String,
        /// What the restart state holds instead.
        why: String,
    },
    /// The base scenario itself is invalid.
    #[error("{source_name}: {message}")]
    Scenario {
        /// Where the scenario came from (file name or preset).
        source_name: String,
        /// The scenario's message.
        message: String,
    },
    /// The output folder holds a different sweep, or nothing to resume.
    #[error("{0}")]
    Resume(String),
    /// Reading or writing a file failed.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl SweepError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        SweepError::Io {
            path: path.into(),
            message: e.to_string(),
        }
    }

    /// Whether the error is the user's input (exit code 2) rather than a failure to write
    /// results (exit code 1).
    pub fn is_input(&self) -> bool {
        !matches!(self, SweepError::Io { .. })
    }
}
