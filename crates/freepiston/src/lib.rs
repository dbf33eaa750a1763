//! freepiston: simulation of free-piston engine compressors from first principles.
//!
//! - [`network`]: chambers, boundaries, bodies and connectors assembled into one ODE system,
//!   with events and an energy audit;
//! - [`solver`]: the diffsol driver (root finding, state resets, failure handling);
//! - [`scenario`]: TOML design files with units, validation and presets;
//! - [`fpc`]: the Riofrio–Barth free piston compressor;
//! - [`hcci`]: the Tian et al. miniature HCCI free-piston engine compressor;
//! - [`crank_driven`]: the same engine with its piston moved by a crank (Figs 11–12);
//! - [`motored`]: a motored engine for leakage studies (Tian et al. Figs 4–5);
//! - [`operating_range`]: actual against needed compression ratio over speed (Figs 7–8);
//! - [`timeseries`]: named output columns;
//! - [`evaluate`]: any scenario to a flat map of metrics (for sweeps and optimisers).
//!
//! The library does no I/O; the `freepiston` binary reads files and writes reports.
//!
//! # Quick start
//!
//! A scenario comes from a preset ([`scenario::presets::load`]) or from TOML text
//! ([`Scenario::from_toml`], which checks every field, naming it in a [`ScenarioError`]); it
//! is one of two kinds, each with its own `simulate`. Everything is SI inside (Pa, K, m, kg,
//! J, W, s, Hz; efficiencies as fractions), and what a run did not measure is `None`.
//!
//! The HCCI engine, from its start to its limit cycle, with the per-cycle energy audit:
//!
//! ```
//! use freepiston::scenario::{presets, Scenario};
//!
//! let Scenario::Hcci(s) = presets::load("tian2009")? else { unreachable!() };
//! let run = freepiston::hcci::simulate(&s)?;
//! let net = run.model.network()?; // the ODE network, for the summary's balances
//! let summary = freepiston::hcci::summarize(&run, &net);
//! let f = summary.frequency_hz.expect("a converged cycle has a frequency");
//! assert!(run.converged && (f / 300.0 - 1.0).abs() < 0.05);
//! let audit = summary.energy_audit.expect("a complete cycle");
//! assert!(audit.relative_residual.abs() < 1e-6); // fuel energy = work + losses, closed
//! println!("{f:.1} Hz, {:.1} W indicated", summary.indicated_power.unwrap_or(0.0));
//! // the time series with named columns and units ("time [s]", "chamber.cylinder.pressure [Pa]")
//! let series = freepiston::timeseries::columns(&net, &run.output);
//! assert!(series.get("chamber.cylinder.pressure").is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The free piston compressor, one shot, from TOML text with one value edited:
//!
//! ```
//! use freepiston::scenario::{presets, Scenario};
//!
//! let text = presets::find("riofrio-barth")?.toml.replacen("mass = \"250 g\"", "mass = \"260 g\"", 1);
//! let Scenario::Fpc(s) = Scenario::from_toml(&text)? else { unreachable!() };
//! let run = freepiston::fpc::simulate(&s)?;
//! assert!(run.failure.is_none());
//! let shot = &run.shots[0];
//! println!("eta_sys = {:.1} %, {:.1} mg delivered", 100.0 * shot.eta_sys.unwrap_or(f64::NAN), shot.delivered_mass * 1e6);
//! assert!(shot.energy_balance_residual < 1e-6);
//! // bad input is an error naming the field, the value and what is allowed
//! let bad = text.replacen("mass = \"260 g\"", "mass = \"-1 g\"", 1);
//! let e = Scenario::from_toml(&bad).unwrap_err().to_string();
//! assert!(e.contains("piston.mass"), "{e}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! For any scenario as a flat map of metrics (what sweeps and optimisers use), see
//! [`evaluate::evaluate`]; to edit a field by its dotted path, [`evaluate::set_field`].

#![warn(missing_docs)]

pub mod crank_driven;
pub mod error;
pub mod evaluate;
pub mod fpc;
pub mod hcci;
pub mod motored;
pub mod network;
pub mod operating_range;
pub mod refine;
pub mod scenario;
pub mod solver;
pub mod timeseries;

pub use error::{ParameterError, SimError};
pub use scenario::{Scenario, ScenarioError};
