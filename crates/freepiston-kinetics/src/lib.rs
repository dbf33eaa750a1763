//! Detailed chemical kinetics for freepiston.
//!
//! - [`Mechanism::from_yaml`]: ideal-gas phases of Cantera YAML files (species with NASA-7
//!   thermo, elementary, three-body, falloff, chemically activated and PLOG reactions).
//! - [`Kinetics`]: production rates and their analytic Jacobian.
//! - [`reactor::run`]: adiabatic constant-volume, constant-pressure and volume-history reactors
//!   (diffsol BDF, dense analytic Jacobian).
//! - [`ignition`]: ignition delays (time of the largest `dT/dt`), piston compressions, the
//!   compression ratio needed to ignite at a speed.
//! - [`ignition_integral`]: the engine's reduced ignition model and its fit to kinetics.
//!
//! SI units throughout (K, Pa, s, mol/m³). The crate does no I/O: it parses text it is given.

#![warn(missing_docs)]
// Index loops mirror the equations (species i, k) in the numeric kernels.
#![allow(clippy::needless_range_loop)]

pub mod builtin;
pub mod error;
pub mod ignition;
pub mod ignition_integral;
pub mod kinetics;
pub mod mechanism;
pub mod mixture;
pub mod rates;
pub mod reactor;
pub mod thermo;
pub mod units;

pub use error::KineticsError;
pub use ignition_integral::{ignition_integrand, IgnitionIntegralCoefficients};
pub use kinetics::Kinetics;
pub use mechanism::{Mechanism, Rate, Reaction};
pub use reactor::{
    GasState, LinearAlgebra, ReactorKind, ReactorOptions, ReactorRun, VolumeHistory,
};
