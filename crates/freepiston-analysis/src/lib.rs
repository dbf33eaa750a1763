//! Closed-form analyses of free-piston engine compressors.
//!
//! Pure functions, no I/O, SI units everywhere (Pa, m³, K, J, J/kg, J/(kg K), kg, W, Hz).
//! The equations follow the project's modelling reference (`models.md`), which re-derives and
//! corrects the OCR'd papers:
//!
//! - [`riofrio_barth`]: the Vanderbilt free piston compressor of Riofrio & Barth (Int. J. Fluid
//!   Power 8(1), 2007): expansion work, kinetic-energy, stored-energy and mass-investment
//!   efficiencies, the matched volume ratio, the closed-form system efficiency (Eqs 1–10),
//!   injection (Eqs 20–23) and the experimental-shot arithmetic (Eqs 24–25, Table 1)
//!   (`models.md` §9, §10).
//! - [`tian`]: the performance estimate of the miniature HCCI free-piston engine compressor of
//!   Tian, Kittelson & Durfee (SAE 2009-32-0176) after Aichlmayr, with Taylor's scavenging model,
//!   the competing stored-energy metrics and the design-point frequency budget
//!   (`models.md` §1, §9, §11).
//!
//! Sign convention for work: *work done by the gas on the piston is positive* (so the
//! compression and delivery works of Eqs 4a/4b are negative), unless a function says it returns
//! a magnitude.
//!
//! ```
//! use freepiston_analysis::riofrio_barth::FpcDesign;
//!
//! // Riofrio & Barth's design point: P_e0 = 3548 kPa, P_s = 653 kPa, T_AFT = 2903 K.
//! let a = FpcDesign::default().analyze()?;
//! assert!((a.volume_ratio - 0.04454).abs() < 5e-6); // Eq. 9, V_e0/V_c0
//! assert!((a.eta_sys - 0.173).abs() < 5e-4); // Eq. 10
//! # Ok::<(), freepiston_analysis::AnalysisError>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod riofrio_barth;
pub mod tian;

pub use error::AnalysisError;
