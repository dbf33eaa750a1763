//! `sweep`, `optimize`, `figures` (in progress).

use crate::Failure;

/// Arguments of `sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {}
/// Arguments of `optimize`.
#[derive(clap::Args, Debug)]
pub struct OptimizeArgs {}
/// Arguments of `figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {}

/// Run `sweep`.
pub fn sweep(_a: SweepArgs) -> Result<(), Failure> {
    Err(Failure::input("sweep is not available yet"))
}
/// Run `optimize`.
pub fn optimize(_a: OptimizeArgs) -> Result<(), Failure> {
    Err(Failure::input("optimize is not available yet"))
}
/// Run `figures`.
pub fn figures(_a: FiguresArgs) -> Result<(), Failure> {
    Err(Failure::input("figures is not available yet"))
}
