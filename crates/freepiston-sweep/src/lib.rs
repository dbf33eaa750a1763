//! Design-space exploration for freepiston: parallel sweeps that survive being interrupted,
//! optimisation, and plots of the results.
//!
//! Everything goes through [`freepiston::evaluate::evaluate`] and
//! [`freepiston::evaluate::set_field`], so it works for every machine kind a scenario file can
//! describe.
//!
//! * [`spec`]: `--vary PATH=START..END:STEPS[:log]`, with units, checked against the scenario
//!   (unknown paths are refused with the nearest field name, a unit of the wrong kind with the
//!   expected one).
//! * [`cases`]: full grids and seeded Latin hypercube samples.
//! * [`run`]: the cases on all cores (rayon) with a progress bar or plain progress lines; a
//!   failing case is recorded, never fatal; results are appended to a journal as they finish
//!   and `--resume` continues an interrupted sweep.
//! * [`results`]: the journal, the manifest and the CSV/Parquet tables.
//! * [`optimize`]: Nelder–Mead (argmin) over box-scaled variables with penalty constraints.
//! * [`plot`]: line plots of 1-D sweeps, heat maps with contours of 2-D grids.
#![warn(missing_docs)]

pub mod cases;
mod error;
pub mod optimize;
pub mod plot;
pub mod results;
pub mod run;
pub mod spec;

pub use cases::{generate, Case, Sampling};
pub use error::SweepError;
pub use results::{CaseResult, Status};
pub use run::{run_case, run_cases, Progress, RunOptions, Sweep, SweepOutcome};
pub use spec::{parse_vary, Base, Spacing, Variable};
/// The TOML crate the scenario texts are edited with (for `set_field` values).
pub use toml;
