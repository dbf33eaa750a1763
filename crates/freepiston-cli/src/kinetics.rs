//! `ignition-delay`, `ignition-curve`, `fit-ignition` (in progress).

use crate::Failure;

/// Arguments of `ignition-delay`.
#[derive(clap::Args, Debug)]
pub struct IgnitionDelayArgs {}
/// Arguments of `ignition-curve`.
#[derive(clap::Args, Debug)]
pub struct IgnitionCurveArgs {}
/// Arguments of `fit-ignition`.
#[derive(clap::Args, Debug)]
pub struct FitIgnitionArgs {}

/// Run `ignition-delay`.
pub fn ignition_delay(_a: IgnitionDelayArgs) -> Result<(), Failure> {
    Err(Failure::input("ignition-delay is not available yet"))
}
/// Run `ignition-curve`.
pub fn ignition_curve(_a: IgnitionCurveArgs) -> Result<(), Failure> {
    Err(Failure::input("ignition-curve is not available yet"))
}
/// Run `fit-ignition`.
pub fn fit_ignition(_a: FitIgnitionArgs) -> Result<(), Failure> {
    Err(Failure::input("fit-ignition is not available yet"))
}
