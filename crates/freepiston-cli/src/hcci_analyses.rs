//! `freepiston analyze operating-range | reed-valve | speed-map`: Tian, Kittelson & Durfee
//! (2009) Figs 7–8, 11 and 12 over engine speed, each written as CSV + PNG + SVG.
//!
//! - operating-range: actual compression ratio and fuel retention of the motored engine with
//!   leakage ([`freepiston::motored`]) against the compression ratio the fuel needs
//!   ([`freepiston::operating_range`]); the viable window is where actual ≥ needed.
//! - reed-valve and speed-map: the tian2009 engine with its piston moved by a crank
//!   ([`freepiston::crank_driven`]), motored (reed pumping) or fired (power and efficiency).

use std::path::{Path, PathBuf};

use clap::{Args as ClapArgs, ValueEnum};
use freepiston::crank_driven::{simulate_crank, CrankDrive, CrankError, CrankRun};
use freepiston::motored::MotoredEngine;
use freepiston::operating_range::{
    integral_needed_ratio, operating_range, viable_windows, FreshCharge, OperatingPoint,
    ViableWindow,
};
use freepiston::scenario::hcci::NOMINAL_FREQUENCY_RANGE;
use freepiston::scenario::HcciScenario;
use freepiston::{Scenario, SimError};
use freepiston_kinetics::ignition::{needed_compression_ratio, parallel_map, NeededRatio};
use freepiston_kinetics::ignition_integral::{FitRange, OutsideFit};
use freepiston_kinetics::{GasState, IgnitionIntegralCoefficients, ReactorOptions};
use freepiston_report::{write_figure, Figure, Panel, Series, SeriesStyle, Table};
use freepiston_units::Dimension as D;

use crate::analyze::q;
use crate::Failure;

/// A command-line option with a value outside what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("--{option} = {value}: {allowed}")]
pub struct OptionError {
    /// The option, without the dashes.
    pub option: String,
    /// The value as given or understood.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl From<OptionError> for Failure {
    fn from(e: OptionError) -> Self {
        Failure::input(e)
    }
}

/// Bad input (exit 2): `--option = value: allowed`.
pub(crate) fn bad(
    option: &str,
    value: impl std::fmt::Display,
    allowed: impl Into<String>,
) -> Failure {
    OptionError {
        option: option.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
    .into()
}

/// The note for an option's value out of range that may have been typed as a bare number,
/// which the options read in SI units (so `--bore 7` is 7 m), to append to what is allowed:
///
/// - with what was typed (`typed`), when it is a bare number:
///   ` (a bare number is read in metres: write "7 mm")`, the example being the digits typed
///   with `unit` after them, given only when that value lies in `range` (SI, inclusive) or
///   no range is given; nothing when it has a unit;
/// - with only the value (the models' parameter errors carry no text): a length of half a
///   metre or more, in these millimetre engines most likely a bare number of millimetres (or
///   of micrometres, for a gap), gets ` (a bare number is read in metres)`, with
///   `: write "5 µm"` when `unit` is given (the value being what was typed); any other value
///   nothing.
pub(crate) fn bare_number_note(
    typed: Option<&str>,
    value: f64,
    dim: D,
    unit: &str,
    range: Option<(f64, f64)>,
) -> String {
    let si = if dim == D::LENGTH {
        "metres".to_string()
    } else if dim == D::PRESSURE {
        "pascals".to_string()
    } else {
        dim.si_unit()
    };
    match typed {
        Some(t) => {
            let t = t.trim();
            if t.parse::<f64>().is_err() {
                return String::new();
            }
            let example = format!("{t} {unit}");
            let fits = freepiston_units::parse_as(&example, dim)
                .is_ok_and(|v| range.is_none_or(|(lo, hi)| v >= lo && v <= hi));
            if fits && !unit.is_empty() {
                format!(" (a bare number is read in {si}: write \"{example}\")")
            } else {
                format!(" (a bare number is read in {si})")
            }
        }
        None if dim == D::LENGTH && value.abs() >= 0.5 && !unit.is_empty() => {
            // (the value is the bare number typed, read in metres)
            format!(" (a bare number is read in {si}: write \"{value} {unit}\")")
        }
        None if dim == D::LENGTH && value.abs() >= 0.5 => {
            format!(" (a bare number is read in {si})")
        }
        None => String::new(),
    }
}

/// A positive quantity from an option, in SI units of `d`.
pub(crate) fn positive(option: &str, text: &str, d: D) -> Result<f64, Failure> {
    let v = q(option, text, d)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(option, text, "must be greater than zero"))
    }
}

/// `x` rounded to 12 significant digits (zero and non-finite values unchanged).
///
/// A speed given in rpm is divided by 60 for the models, which work in Hz, and multiplied back
/// for the tables: `n/60·60` is `n` to within a couple of ulps (43000.00000000001 for 43 000),
/// so a user's `speed == 43000` would miss the row. Rounding to 12 digits, far below any
/// speed's precision and far above the round-off, gives back `n` exactly (the division of two
/// exact integers by IEEE arithmetic is the double nearest the decimal, as the parser's is).
pub(crate) fn tidy(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = 11 - x.abs().log10().floor() as i32;
    let r = if e >= 0 {
        let s = 10f64.powi(e);
        (x * s).round() / s
    } else {
        let s = 10f64.powi(-e);
        (x / s).round() * s
    };
    if r.is_finite() {
        r
    } else {
        x
    }
}

/// A speed [Hz] in rpm, as written to tables ([`tidy`]: a speed asked for in rpm comes out
/// exactly as asked) [rpm].
pub(crate) fn speed_rpm(f: f64) -> f64 {
    tidy(f * 60.0)
}

/// Progress on stderr, unless quiet: `<what>: n speeds in parallel` at the start, then
/// `<what>: k/n speeds done (t s)` as each speed finishes (the files written do not change).
struct Progress {
    what: &'static str,
    total: usize,
    /// Speeds done; the lock is held while the line is printed, so that the counts come out
    /// in order (a counter read and a print apart let two threads swap their lines).
    done: std::sync::Mutex<usize>,
    start: std::time::Instant,
    quiet: bool,
}

impl Progress {
    fn new(what: &'static str, total: usize, quiet: bool) -> Self {
        if !quiet {
            eprintln!("{what}: {total} speeds in parallel");
        }
        Self {
            what,
            total,
            done: std::sync::Mutex::new(0),
            start: std::time::Instant::now(),
            quiet,
        }
    }
    /// One more speed is done (called from the worker threads).
    fn tick(&self) {
        // (a worker that panicked while holding the lock left a count that is still right)
        let mut done = self.done.lock().unwrap_or_else(|p| p.into_inner());
        *done += 1;
        let k = *done;
        if !self.quiet {
            eprintln!(
                "{}: {k}/{} speeds done ({:.1} s)",
                self.what,
                self.total,
                self.start.elapsed().as_secs_f64()
            );
        }
    }
    /// Count the speeds that finished without reaching a tick (a speed whose motored run failed
    /// before its needed ratio was asked for), so that the last line says every speed is done.
    fn finish(&self) {
        let done = *self.done.lock().unwrap_or_else(|p| p.into_inner());
        for _ in done..self.total {
            self.tick();
        }
    }
}

/// Highest engine speed the speed studies accept [Hz]: 500 000 rpm (8.3 kHz) is far beyond
/// any reciprocating engine; above it the models (quasi-steady flows, a time-averaged Annand)
/// are meaningless.
pub(crate) const MAX_SPEED: f64 = 500_000.0 / 60.0;

/// A speed from an option [Hz]: positive and at most [`MAX_SPEED`].
/// A bare number is read in `bare_unit` (`"rpm"` for the motored engine's speeds, as in the
/// other speed studies; the performance map refuses a bare number before, and passes `"Hz"`).
pub(crate) fn engine_speed(option: &str, text: &str, bare_unit: &str) -> Result<f64, Failure> {
    let given = with_bare_unit(text, bare_unit);
    let f = positive(option, &given, D::FREQUENCY)?;
    if f > MAX_SPEED {
        return Err(bad(option, &given, SPEED_LIMIT));
    }
    if f < MIN_SPEED {
        return Err(bad(option, &given, SPEED_FLOOR));
    }
    Ok(f)
}

/// What [`MAX_SPEED`] allows, in both units the options take.
const SPEED_LIMIT: &str = "must be at most 500000 rpm (8333 Hz)";

/// Lowest engine speed the speed studies accept [Hz]: 100 rpm, far below any engine's idle
/// (1e-30 rpm ran for minutes and reported a delivery ratio of NaN; 1 rpm used up the
/// integrator's step limit).
pub(crate) const MIN_SPEED: f64 = 100.0 / 60.0;

/// What [`MIN_SPEED`] allows.
const SPEED_FLOOR: &str = "must be at least 100 rpm (1.667 Hz)";

/// `text` with `unit` appended if it is a bare number (`"4900"` → `"4900 rpm"`).
fn with_bare_unit(text: &str, unit: &str) -> String {
    if text.trim().parse::<f64>().is_ok() {
        format!("{} {unit}", text.trim())
    } else {
        text.to_string()
    }
}

/// The speed range of a sweep.
#[derive(ClapArgs, Debug, Clone)]
pub struct SpeedRange {
    /// Lowest speed (e.g. "5000 rpm", "100 Hz"; a bare number is rpm, as in `fit-ignition`).
    #[arg(long)]
    speed_min: Option<String>,
    /// Highest speed.
    #[arg(long)]
    speed_max: Option<String>,
    /// Number of speeds, spaced evenly in speed.
    #[arg(long, default_value_t = 12, value_parser = crate::count)]
    points: usize,
}

/// `analyze operating-range`'s default speed range, (`--speed-min`, `--speed-max`), which its
/// help states ([`help_default`]: the options take no default of clap's, so that a typed value
/// equal to the default is still the user's own).
pub(crate) const OPERATING_RANGE_SPEEDS: (&str, &str) = ("5000 rpm", "50000 rpm");
/// `analyze reed-valve`'s default speed range.
pub(crate) const REED_VALVE_SPEEDS: (&str, &str) = ("5000 rpm", "80000 rpm");
/// `analyze speed-map`'s default speed range.
pub(crate) const SPEED_MAP_SPEEDS: (&str, &str) = ("5000 rpm", "100000 rpm");

/// An option's help with `[default: value]` appended, for an option of a flattened group whose
/// default is the command's own (the speed range's: `#[command(mut_arg("speed_min",
/// help_default(REED_VALVE_SPEEDS.0)))]`).
fn help_default(value: &'static str) -> impl FnOnce(clap::Arg) -> clap::Arg {
    move |a| {
        let help = a.get_help().map(ToString::to_string).unwrap_or_default();
        a.help(format!("{help} [default: {value}]"))
    }
}

impl SpeedRange {
    /// The speeds [Hz], `points` evenly spaced from min to max (the command's defaults `lo`
    /// and `hi` where the options are not given; a bare number is rpm, as engine speeds are
    /// quoted and `fit-ignition` reads them). The tables write them in rpm through [`speed_rpm`], so that
    /// with a whole step (e.g. 5000 to 50000 rpm in 10 points) every speed is written as a
    /// whole rpm.
    fn speeds(&self, (lo, hi): (&str, &str)) -> Result<Vec<f64>, Failure> {
        let (f_lo, f_hi) =
            crate::analyze::speed_range((&self.speed_min, lo), (&self.speed_max, hi), "rpm")?;
        if !(2..=200).contains(&self.points) {
            return Err(bad("points", self.points, "must lie between 2 and 200"));
        }
        let n = self.points - 1;
        Ok((0..=n)
            .map(|i| f_lo + (f_hi - f_lo) * i as f64 / n as f64)
            .collect())
    }

    /// The speeds of the crank-driven runs ([`Self::speeds`]), whose ends must also lie within
    /// the [`NOMINAL_FREQUENCY_RANGE`] a scenario accepts, 600 to 300 000 rpm (narrower than
    /// the other speed studies' [`MIN_SPEED`] to [`MAX_SPEED`]): the crank sets each run's
    /// `simulation.nominal_frequency` to its speed ([`freepiston::crank_driven::crank_scenario`]).
    /// Checked before anything runs (a speed outside it was refused only once every speed had
    /// run, and the valid ones were lost).
    fn crank_speeds(&self, (lo, hi): (&str, &str)) -> Result<Vec<f64>, Failure> {
        let (f_min, f_max) = NOMINAL_FREQUENCY_RANGE;
        for (option, typed, default) in [
            ("speed-min", &self.speed_min, lo),
            ("speed-max", &self.speed_max, hi),
        ] {
            let given = with_bare_unit(typed.as_deref().unwrap_or(default), "rpm");
            let f = positive(option, &given, D::FREQUENCY)?;
            if !(f_min..=f_max).contains(&f) {
                let hz = |f: f64| freepiston_units::format_si(f, D::FREQUENCY);
                return Err(bad(
                    option,
                    given,
                    format!(
                        "must lie between {} rpm and {} rpm for the crank-driven runs (the crank \
                         sets each run's simulation.nominal_frequency to its speed, which a \
                         scenario allows from {} to {})",
                        speed_rpm(f_min),
                        speed_rpm(f_max),
                        hz(f_min),
                        hz(f_max)
                    ),
                ));
            }
        }
        self.speeds((lo, hi))
    }
}

/// Refuse `--speed-max` at or below `--speed-min`, blaming the option that was typed: each is
/// `(value [Hz], text, typed)`, and a `--speed-min` typed above the default `--speed-max` is the
/// lower end's fault (it used to be told about the default it never gave).
pub(crate) fn speeds_in_order(
    (f_lo, lo, lo_typed): (f64, &str, bool),
    (f_hi, hi, hi_typed): (f64, &str, bool),
) -> Result<(), Failure> {
    if f_hi > f_lo {
        return Ok(());
    }
    if lo_typed && !hi_typed {
        Err(bad(
            "speed-min",
            lo,
            format!("must be below --speed-max ({hi}, the default; give a higher --speed-max to go above it)"),
        ))
    } else {
        Err(bad(
            "speed-max",
            hi,
            format!("must be above --speed-min ({lo})"),
        ))
    }
}

/// The fuels `operating-range` knows.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fuel {
    /// n-dodecane (NC12H26), the project's stand-in for kerosene-based model diesel fuel.
    NDodecane,
    /// n-heptane (NC7H16), the fuel of Tian et al.'s Fig. 7.
    NHeptane,
}

impl Fuel {
    fn species(self) -> &'static str {
        match self {
            Fuel::NDodecane => "NC12H26",
            Fuel::NHeptane => "NC7H16",
        }
    }
    fn name(self) -> &'static str {
        match self {
            Fuel::NDodecane => "n-dodecane",
            Fuel::NHeptane => "n-heptane",
        }
    }
}

/// Arguments of `analyze operating-range`. The geometry defaults are the scenario's (tian2009:
/// 7 mm bore, its gap, land, oil film and wall); stroke and compression ratio default to the
/// scenario's free limit cycle (tian2009: 8.01 mm, trapped ratio 41.0).
#[derive(ClapArgs, Debug)]
#[command(
    mut_arg("speed_min", help_default(OPERATING_RANGE_SPEEDS.0)),
    mut_arg("speed_max", help_default(OPERATING_RANGE_SPEEDS.1))
)]
pub struct OperatingRangeArgs {
    /// Bore [default: the scenario's; tian2009: 7 mm].
    #[arg(long)]
    bore: Option<String>,
    /// Stroke [default: the scenario's free limit cycle, BDC − TDC].
    #[arg(long)]
    stroke: Option<String>,
    /// Geometric compression ratio of the whole stroke, (V_c + V_d)/V_c (a port over the last
    /// 10 % of the stroke traps the charge, so the trapped ratio is lower) [default: the one
    /// whose trapped ratio is the scenario's free limit cycle's].
    #[arg(long)]
    compression_ratio: Option<f64>,
    /// Radial clearance at TDC [default: the scenario's leakage gap; tian2009: 3 µm].
    #[arg(long)]
    gap: Option<String>,
    /// Radial clearance at BDC (taper) [default: --gap when that is given (a uniform gap), else
    /// the scenario's; tian2009: 4 µm].
    #[arg(long)]
    gap_bdc: Option<String>,
    /// Sealing length of the land [default: the scenario's; tian2009: 4 mm].
    #[arg(long)]
    land: Option<String>,
    /// Oil-sealing parameter φ (0 dry, 1 sealed) [default: the scenario's; tian2009: 0.3].
    #[arg(long)]
    oil_sealing: Option<f64>,
    /// Wall temperature, 200–1500 K (a metal wall) [default: the scenario's; tian2009: 450 K].
    #[arg(long)]
    wall_temperature: Option<String>,
    /// Leave out heat transfer (Annand is on by default).
    #[arg(long)]
    adiabatic: bool,
    #[command(flatten)]
    range: SpeedRange,
    /// Fuel of the charge.
    #[arg(long, value_enum, default_value = "n-dodecane")]
    fuel: Fuel,
    /// Equivalence ratio of the charge [default: the scenario's; tian2009: 0.75, the charge the
    /// engine runs on]. (`ignition-curve` and `fit-ignition` default to 0.5, at which the
    /// tian2009 block was fitted; away from a block's fit range its needed ratio is
    /// extrapolated, which the command warns of.)
    #[arg(long)]
    equivalence_ratio: Option<f64>,
    /// Scenario (preset name or TOML file) whose `[combustion.ignition]` block and equivalence
    /// ratio are used.
    #[arg(long, default_value = "tian2009")]
    scenario: String,
    /// A TOML file with a `[combustion.ignition]` block (e.g. `fit-ignition`'s
    /// ignition_fit.toml) to use instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    ignition: Option<PathBuf>,
    /// Temperature of the charge the needed ratio is computed from: a temperature, or
    /// "trapped" for the motored engine's trapped charge at each speed. The default is the
    /// tian2009 preset's ambient air, which the engine draws in (`ignition-curve`'s 350 K is the
    /// middle of the 300–400 K the tian2009 block was fitted at; outside a block's fit range the
    /// command warns).
    #[arg(long, default_value = "298.15 K")]
    intake_temperature: String,
    /// Pressure of that charge (with "trapped": the trapped pressure).
    #[arg(long, default_value = "101.325 kPa")]
    intake_pressure: String,
    /// Needed ratio from detailed kinetics (`ignition-curve`'s piston compression) instead of
    /// the ignition integral; uses --mechanism (default: the built-in n-dodecane mechanism).
    #[arg(long, conflicts_with = "ignition")]
    kinetics: bool,
    /// Cantera YAML mechanism for --kinetics [default: the built-in nDodecane_Reitz.yaml].
    #[arg(long, value_name = "FILE", requires = "kinetics")]
    mechanism: Option<PathBuf>,
    /// Phase of the mechanism [default: the file's first; nDodecane_IG for the built-in file].
    #[arg(long, value_name = "NAME", requires = "kinetics")]
    phase: Option<String>,
    /// Fuel in the mechanism's species names (default c12h26:1 for the built-in file).
    #[arg(long, value_name = "SPEC", requires = "kinetics")]
    mechanism_fuel: Option<String>,
    /// Print no per-speed progress on stderr.
    #[arg(long)]
    quiet: bool,
    /// Output folder for operating_range.csv and .png/.svg.
    #[arg(long)]
    out: PathBuf,
}

/// Load a scenario (preset name or file) that must be an HCCI engine.
fn hcci_scenario(spec: &str) -> Result<HcciScenario, Failure> {
    let (text, source) = if Path::new(spec).is_file() {
        (
            std::fs::read_to_string(spec)
                .map_err(|e| Failure::input(format!("--scenario {spec}: {e}")))?,
            spec.to_string(),
        )
    } else {
        // a path (a folder in it, or a .toml name) is a file that is not there, not a preset
        if spec.contains(['/', '\\']) || spec.ends_with(".toml") {
            return Err(Failure::input(format!(
                "--scenario {spec}: no such file (give a scenario file that exists, or a preset: {})",
                freepiston::scenario::presets::PRESETS
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let p = freepiston::scenario::presets::find(spec)
            .map_err(|e| Failure::input(format!("--scenario {spec}: {e}")))?;
        (p.toml.to_string(), format!("preset {}", p.name))
    };
    match Scenario::from_toml(&text).map_err(|e| Failure::input(format!("{source}: {e}")))? {
        Scenario::Hcci(s) => Ok(*s),
        #[allow(unreachable_patterns)]
        _ => Err(bad(
            "scenario",
            spec,
            "must be an HCCI engine (kind = \"hcci-free-piston-engine\"), e.g. tian2009",
        )),
    }
}

/// The dead centres and trapped compression ratio of a scenario's free limit cycle.
struct LimitCycle {
    /// TDC position [m].
    x_tdc: f64,
    /// BDC position [m].
    x_bdc: f64,
    /// Trapped geometric compression ratio [-].
    compression_ratio_geometric: f64,
}

/// The scenario's free limit cycle (from its converged run's summary), which sets the defaults
/// of the stroke, dead centres and compression ratio of the speed studies.
/// `spec` is the `--scenario` as given (a preset's name or a file), which the messages name.
fn free_limit_cycle(s: &HcciScenario, spec: &str, options: &str) -> Result<LimitCycle, Failure> {
    let run = freepiston::hcci::simulate(s).map_err(Failure::input)?;
    let net = run.model.network().map_err(Failure::run)?;
    let sm = freepiston::hcci::summarize(&run, &net);
    match (sm.x_tdc, sm.x_bdc, sm.compression_ratio_geometric) {
        (Some(x_tdc), Some(x_bdc), Some(r)) if run.converged && x_bdc > x_tdc && x_tdc > 0.0 => {
            Ok(LimitCycle {
                x_tdc,
                x_bdc,
                compression_ratio_geometric: r,
            })
        }
        _ => Err(Failure::run(format!(
            "scenario {spec}: its free engine does not reach a limit cycle ({}), so there is no \
             default stroke; give {options}",
            sm.status
        ))),
    }
}

/// The ignition block of a TOML file as written: `[combustion.ignition]`, or the keys at the
/// top level.
fn ignition_table(path: &Path) -> Result<freepiston_sweep::toml::Value, Failure> {
    let show = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("--ignition {show}: {e}")))?;
    let v: freepiston_sweep::toml::Value = freepiston_sweep::toml::from_str(&text)
        .map_err(|e| Failure::input(format!("--ignition {show}: {e}")))?;
    Ok(v.get("combustion")
        .and_then(|c| c.get("ignition"))
        .cloned()
        .unwrap_or(v))
}

/// An ignition block from a TOML file ([`ignition_table`]).
fn ignition_file(path: &Path) -> Result<IgnitionIntegralCoefficients, Failure> {
    let show = path.display();
    ignition_table(path)?.try_into::<IgnitionIntegralCoefficients>().map_err(|e| {
        Failure::input(format!(
            "--ignition {show}: expected a [combustion.ignition] block with c1, c2, n, a, b and threshold: {e}"
        ))
    })
}

/// The checks a scenario makes of an ignition block (`c1 > 0`, `threshold > 0`, the ranges of
/// `c2`, `n`, `a` and `b`, the fuel its `source` names against `species`), made of the block in
/// `path`: put into the `tian2009` preset with that fuel, and read as a scenario. A block with
/// a negative threshold ran, and made every speed viable.
fn check_ignition_file(path: &Path, species: &str) -> Result<(), Failure> {
    use freepiston::evaluate::set_field;
    let show = path.display();
    let block = ignition_table(path)?;
    let base = freepiston::scenario::presets::find("tian2009")
        .map_err(|e| Failure::run(format!("internal: {e}")))?
        .toml;
    let with = set_field(base, "combustion.ignition", block)
        .and_then(|t| {
            set_field(
                &t,
                "carburettor.fuel",
                freepiston_sweep::toml::Value::String(species.into()),
            )
        })
        .map_err(|e| Failure::input(format!("--ignition {show}: {e}")))?;
    Scenario::from_toml(&with)
        .map(|_| ())
        .map_err(|e| Failure::input(format!("--ignition {show}: {e}")))
}

/// Where an ignition block came from, and what it was fitted at.
pub(crate) struct BlockOrigin {
    /// Where it came from, as the output says it.
    pub(crate) described: String,
    /// Westbrook–Dryer's flame-speed rate for a fuel the scenario's block is not for: a
    /// placeholder, not fitted to ignition.
    pub(crate) placeholder: bool,
    /// The conditions it was fitted at, where its `source` records them (`fit-ignition`'s).
    pub(crate) fit: Option<FitRange>,
}

/// The ignition block for `fuel`, and where it came from.
fn ignition_block(
    a: &OperatingRangeArgs,
    s: &HcciScenario,
) -> Result<(IgnitionIntegralCoefficients, BlockOrigin), Failure> {
    if let Some(p) = &a.ignition {
        let coefficients = ignition_file(p)?;
        check_ignition_file(p, a.fuel.species())?;
        let source = ignition_table(p)?
            .get("source")
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        return Ok((
            coefficients,
            BlockOrigin {
                described: format!("{}", p.display()),
                placeholder: false,
                fit: FitRange::from_source(&source),
            },
        ));
    }
    let ig = &s.combustion.ignition;
    let own = ig.coefficients();
    let same_fuel = freepiston_gas::SpeciesSet::builtin()
        .require(&s.carburettor.fuel)
        .ok()
        == freepiston_gas::SpeciesSet::builtin()
            .require(a.fuel.species())
            .ok();
    if same_fuel {
        return Ok((
            own,
            BlockOrigin {
                described: format!("scenario {} [combustion.ignition]", a.scenario),
                placeholder: false,
                fit: FitRange::from_source(&ig.source),
            },
        ));
    }
    // another fuel: its Westbrook–Dryer rate with the scenario's (hand-set) threshold
    let wd = match a.fuel {
        Fuel::NDodecane => IgnitionIntegralCoefficients::westbrook_dryer_decane(),
        Fuel::NHeptane => IgnitionIntegralCoefficients::westbrook_dryer_heptane(),
    };
    Ok((
        IgnitionIntegralCoefficients {
            threshold: ig.threshold,
            ..wd
        },
        BlockOrigin {
            described: format!(
                "Westbrook-Dryer {} rate with the threshold of scenario {} (a placeholder; pass --ignition)",
                a.fuel.name(),
                a.scenario
            ),
            placeholder: true,
            fit: None,
        },
    ))
}

/// What the needed ratio's legend adds for a placeholder block.
pub(crate) const PLACEHOLDER_MARK: &str = "placeholder, not fitted";

/// A value of an ignition block's fit quantity as the warnings write it: `10000 rpm`, `0.5`,
/// `298.15 K`, `101.3 kPa`.
fn fit_value(quantity: &str, v: f64) -> String {
    match quantity {
        "speed" => format!("{v:.0} rpm"),
        "equivalence ratio" => freepiston_units::format_si(v, D::DIMENSIONLESS),
        q if q.ends_with("pressure") => freepiston_units::format_si(v, D::PRESSURE),
        // (five significant digits: 298.15 K as given, a trapped 295.2536… K as 295.25 K)
        _ => format!("{} K", tidy5(v)),
    }
}

/// `v` rounded to five significant digits.
fn tidy5(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let s = 10f64.powi(4 - v.abs().log10().floor() as i32);
    (v * s).round() / s
}

/// Values of a fit quantity as the warnings write them: one value, or `lo–hi` (each with its
/// unit: `5000–9091 rpm`, `295.25–420.1 K`, `104.2 kPa to 112.4 kPa`).
fn fit_values(quantity: &str, (lo, hi): (f64, f64)) -> String {
    if lo == hi {
        fit_value(quantity, lo)
    } else if quantity == "speed" {
        format!("{lo:.0}–{hi:.0} rpm")
    } else if quantity == "equivalence ratio" {
        format!("{}–{}", fit_value(quantity, lo), fit_value(quantity, hi))
    } else if quantity.ends_with("temperature") {
        format!("{}–{} K", tidy5(lo), tidy5(hi))
    } else {
        format!("{} to {}", fit_value(quantity, lo), fit_value(quantity, hi))
    }
}

/// The warnings of a use of an ignition block outside what it was fitted at, one per quantity
/// (without the leading `warning: `), each naming the quantity, the values used outside and the
/// fit range: `speed 5000–9091 rpm and 41818–50000 rpm (5 of 12 speeds) lies outside the
/// ignition block's fit range, 10000–40000 rpm: …`. `n_speeds` is the number of speeds
/// computed; `charge` names the state compressed ("intake", or "trapped charge's" where the
/// needed ratio is found from each speed's trapped charge); `what` is what is extrapolated
/// ("its needed compression ratio", "the ignition it predicts").
pub(crate) fn fit_warnings(
    outside: &[OutsideFit],
    n_speeds: usize,
    charge: &str,
    what: &str,
) -> Vec<String> {
    let span = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let count = |k: usize| {
        if n_speeds > 1 {
            format!(" ({k} of {n_speeds} speeds)")
        } else {
            String::new()
        }
    };
    outside
        .iter()
        .map(|o| {
            let (lo, hi) = o.range;
            let fit = if lo == hi {
                format!("{} only", fit_value(o.quantity, lo))
            } else {
                fit_values(o.quantity, o.range)
            };
            let used = if o.quantity == "speed" {
                let part = |v: Vec<f64>| (!v.is_empty()).then(|| fit_values("speed", span(&v)));
                let below = part(o.values.iter().copied().filter(|&v| v < lo).collect());
                let above = part(o.values.iter().copied().filter(|&v| v > hi).collect());
                let both: Vec<String> = [below, above].into_iter().flatten().collect();
                format!("speed {}{}", both.join(" and "), count(o.values.len()))
            } else {
                let name = o.quantity.replacen("intake", charge, 1);
                let (a, b) = span(&o.values);
                // (the charge's equivalence ratio, and an intake's state, are the same at every
                // speed: no count)
                let k = if o.quantity == "equivalence ratio" || (a == b && o.values.len() == n_speeds) {
                    String::new()
                } else {
                    count(o.values.len())
                };
                format!("{name} {}{k}", fit_values(o.quantity, (a, b)))
            };
            let why = match o.quantity {
                "speed" => " (the shipped n-dodecane block's needed compression ratio, for one, is 22 % below the kinetics' at 1000 rpm: docs/speed-analyses.md)",
                // (at one φ the fuel's and O₂'s concentrations scale together, so only the sum
                // of their exponents is fitted)
                "equivalence ratio" if lo == hi => {
                    " (at one equivalence ratio the fit fixes only the sum of the fuel's and O2's exponents, not how the rate follows the equivalence ratio)"
                }
                _ => "",
            };
            format!(
                "{used} lies outside the ignition block's fit range, {fit}: {what} is extrapolated there{why}"
            )
        })
        .collect()
}

/// `text` (a library's limits, written as SI numbers: "it must lie between 0 and 0.001") with
/// every number written as a quantity of dimension `d` ("must lie between 0 m and 1 mm"), so
/// that the limits read in units, and without the library's leading "it" ([`option_allowed`]),
/// so that they read as every option's refusal does. Every number is taken for a limit: the
/// texts of the library's range checks (`within`, `positive`, `non_negative` in
/// `freepiston::error`) hold no other, and an interval's brackets (`(0, 0.001]`) are kept.
fn with_units(text: &str, d: D) -> String {
    option_allowed(text)
        .split(' ')
        .map(|word| {
            let core = word
                .trim_start_matches(['(', '['])
                .trim_end_matches([',', ';', ')', ']', '.']);
            let start = word.len() - word.trim_start_matches(['(', '[']).len();
            match core.parse::<f64>() {
                Ok(v) if v.is_finite() && !core.is_empty() => format!(
                    "{}{}{}",
                    &word[..start],
                    freepiston_units::format_si(v, d),
                    &word[start + core.len()..]
                ),
                _ => word.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A library's limits ("it must lie between 0 and 0.001") as an option's refusal says them,
/// after `--option = value:` ("must lie between 0 and 0.001"): without the leading "it".
fn option_allowed(text: &str) -> &str {
    text.strip_prefix("it ").unwrap_or(text)
}

/// A library parameter error as the option that set it (the motored engine's fields as the
/// options of `operating-range` and `leakage`).
///
/// The value is the SI value the library saw, written with its unit (`--gap = 2 mm`), and the
/// library's limits, which are SI numbers, are written in units too ([`with_units`]):
/// `--gap = 2 mm: must lie between 0 m and 1 mm`.
pub(crate) fn option_of(e: SimError) -> Failure {
    option_of_typed(e, &[])
}

/// [`option_of`] knowing what was typed for some options (`("bore", "1 m")`): the value is
/// shown as typed (`--bore = 7: …`, as every option's refusal shows it), and the bare-number
/// note is given only where the typed text is a bare number (a `--bore 1 m` was told "a bare
/// number is read in metres: write \"1 mm\""); an option not listed gets [`option_of`]'s value
/// and note from its value alone.
pub(crate) fn option_of_typed(e: SimError, typed: &[(&str, Option<&str>)]) -> Failure {
    match e {
        SimError::Parameter(p) => {
            // (and the unit a bare number typed for it was likely meant in)
            let (option, dim, meant) = match p.parameter.as_str() {
                "gap_tdc" => ("gap".to_string(), D::LENGTH, "µm"),
                "gap_bdc" => ("gap-bdc".to_string(), D::LENGTH, "µm"),
                "land_length" => ("land".to_string(), D::LENGTH, "mm"),
                "bore" | "stroke" => (p.parameter.clone(), D::LENGTH, "mm"),
                "wall_temperature" => ("wall-temperature".to_string(), D::TEMPERATURE, ""),
                "speed" => ("speed-min".to_string(), D::FREQUENCY, ""),
                other => (other.replace('_', "-"), D::DIMENSIONLESS, ""),
            };
            if dim == D::DIMENSIONLESS {
                bad(&option, p.value, option_allowed(&p.allowed))
            } else {
                // (the value is all this error carries: what was typed, where the caller
                // knows it)
                let text = typed
                    .iter()
                    .find(|(o, _)| *o == option)
                    .and_then(|(_, t)| *t);
                let bare = bare_number_note(text, p.value, dim, meant, None);
                bad(
                    &option,
                    text.map_or_else(|| freepiston_units::format_si(p.value, dim), str::to_string),
                    format!("{}{bare}", with_units(&p.allowed, dim)),
                )
            }
        }
        other => Failure::run(other),
    }
}

/// Run `analyze operating-range`.
pub fn operating_range_cmd(a: OperatingRangeArgs) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let r = operating_range_points(&a)?;
    write_operating_range(&a.out, "operating_range", &r, a.fuel)?;
    let OperatingRange {
        points,
        windows,
        method,
        speeds,
        phi,
        ..
    } = &r;
    for w in &r.warnings {
        eprintln!("{w}");
    }
    if r.extrapolated.contains(&Some(true)) {
        eprintln!(
            "note: operating_range.csv's ignition_fit_extrapolated [0/1] is 1 in the rows computed outside the ignition block's fit range"
        );
    }
    let at = if a.intake_temperature.trim() == "trapped" {
        "the trapped charge".to_string()
    } else {
        // (as read: a bare number is in SI, which the echo says)
        let shown = |text: &str, unit: &str| match text.trim().parse::<f64>() {
            Ok(v) => format!("{v} {unit}"),
            Err(_) => text.trim().to_string(),
        };
        format!(
            "{} at {}",
            shown(&a.intake_temperature, "K"),
            shown(&a.intake_pressure, "Pa")
        )
    };
    println!(
        "{} at phi = {phi}, needed ratio by the {method}, from {at}",
        a.fuel.name()
    );
    print_windows(windows, speeds);
    let far: Vec<String> = points
        .iter()
        .filter(|p| !p.peak_near_tdc)
        .map(|p| format!("{:.0}", speed_rpm(p.speed)))
        .collect();
    if !far.is_empty() {
        eprintln!(
            "note: the motored pressure peaks more than {} deg before TDC at {} rpm: the gap \
             lets the charge out faster than the piston compresses it, and the charge is \
             compressed no further than at its peak (operating_range.csv gives \
             peak_crank_angle)",
            freepiston::motored::PEAK_NEAR_TDC,
            far.join(", ")
        );
    }
    println!(
        "largest relative energy residual of the motored runs: {:.1e}",
        points.iter().map(|p| p.energy_residual).fold(0.0, f64::max)
    );
    println!(
        "wrote {}/operating_range.csv, .png and .svg ({:.1} s)",
        a.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The operating range as computed, with what the output says of the ignition block's use.
pub(crate) struct OperatingRange {
    /// The speeds' points.
    pub(crate) points: Vec<OperatingPoint>,
    /// The viable windows.
    pub(crate) windows: Vec<ViableWindow>,
    /// How the needed ratio was found.
    pub(crate) method: String,
    /// The speeds [Hz].
    pub(crate) speeds: Vec<f64>,
    /// The equivalence ratio.
    pub(crate) phi: f64,
    /// Each point's needed ratio: found outside the ignition block's fit range (`Some(true)`),
    /// within it (`Some(false)`), or not known (`None`: detailed kinetics, a placeholder block,
    /// a block whose source records no fit range, a failed speed).
    pub(crate) extrapolated: Vec<Option<bool>>,
    /// What the terminal is told of the block (`warning: …`, `note: …` lines).
    pub(crate) warnings: Vec<String>,
    /// What the needed ratio's legend adds (`placeholder, not fitted`, `beyond its fit in
    /// speed, φ`), empty for none.
    pub(crate) needed_note: String,
    /// The quantities of the block's use outside its fit range.
    pub(crate) outside: Vec<OutsideFit>,
}

/// Compute `analyze operating-range` without writing or printing.
pub(crate) fn operating_range_points(a: &OperatingRangeArgs) -> Result<OperatingRange, Failure> {
    let s = hcci_scenario(&a.scenario)?;
    let phi = a
        .equivalence_ratio
        .unwrap_or(s.carburettor.equivalence_ratio);
    // the charges a scenario takes (5 was accepted here, and refused by simulate)
    if !(phi.is_finite() && phi > 0.0 && phi <= 3.0) {
        return Err(bad(
            "equivalence-ratio",
            phi,
            "must lie in (0, 3], as the scenario's carburettor.equivalence_ratio",
        ));
    }
    let (stroke, compression_ratio) = match (&a.stroke, a.compression_ratio) {
        (Some(st), Some(r)) => (positive("stroke", st, D::LENGTH)?, r),
        (st, r) => {
            let lc = free_limit_cycle(&s, &a.scenario, "--stroke and --compression-ratio")?;
            (
                match st {
                    Some(st) => positive("stroke", st, D::LENGTH)?,
                    None => lc.x_bdc - lc.x_tdc,
                },
                // the motored engine traps at 90 % of its stroke: 1 + 0.9 (r − 1) = trapped ratio
                r.unwrap_or(1.0 + (lc.compression_ratio_geometric - 1.0) / 0.9),
            )
        }
    };
    // what the options leave open comes from the scenario (its leakage gap, if it has one)
    let leak = s.cylinder.leakage.as_ref().filter(|l| l.enabled);
    let gap_tdc = match &a.gap {
        Some(g) => q("gap", g, D::LENGTH)?,
        None => leak.map_or(0.0, |l| l.gap_tdc.si),
    };
    let engine = MotoredEngine {
        bore: match &a.bore {
            Some(b) => positive("bore", b, D::LENGTH)?,
            None => s.piston.bore.si,
        },
        stroke,
        compression_ratio,
        speed: 1.0,
        gap_tdc,
        gap_bdc: match &a.gap_bdc {
            Some(g) => q("gap-bdc", g, D::LENGTH)?,
            None if a.gap.is_some() => gap_tdc,
            None => leak.map_or(gap_tdc, |l| l.gap_bdc_si()),
        },
        land_length: match &a.land {
            Some(l) => positive("land", l, D::LENGTH)?,
            None => leak.map_or(4e-3, |l| l.length.si),
        },
        oil_sealing: a
            .oil_sealing
            .unwrap_or_else(|| leak.map_or(0.0, |l| l.oil_sealing_or_dry())),
        wall_temperature: match &a.wall_temperature {
            Some(t) => positive("wall-temperature", t, D::TEMPERATURE)?,
            None => s.cylinder.wall_temperature.map_or(450.0, |t| t.si),
        },
        heat_transfer: !a.adiabatic,
        ambient_pressure: s.ambient.pressure.si,
        ambient_temperature: s.ambient.temperature.si,
        cycles: 3,
    };
    engine.validate().map_err(|e| {
        option_of_typed(
            e,
            &[
                ("bore", a.bore.as_deref()),
                ("stroke", a.stroke.as_deref()),
                ("gap", a.gap.as_deref()),
                ("gap-bdc", a.gap_bdc.as_deref()),
                ("land", a.land.as_deref()),
                ("wall-temperature", a.wall_temperature.as_deref()),
            ],
        )
    })?;
    let speeds = a.range.speeds(OPERATING_RANGE_SPEEDS)?;
    let trapped = a.intake_temperature.trim() == "trapped";
    let (t_in, p_in) = if trapped {
        (f64::NAN, f64::NAN)
    } else {
        let t = positive("intake-temperature", &a.intake_temperature, D::TEMPERATURE)?;
        // (as a scenario's ambient temperature: 1e30 K and 1 K were taken and ran)
        if !(200.0..=1000.0).contains(&t) {
            return Err(bad(
                "intake-temperature",
                &a.intake_temperature,
                "must lie between 200 K and 1000 K (the air's gas data start at 200 K; a fuel–air charge hotter than 1000 K autoignites in milliseconds), or be \"trapped\"",
            ));
        }
        (
            t,
            positive("intake-pressure", &a.intake_pressure, D::PRESSURE)?,
        )
    };
    let state = |p: f64, t: f64| if trapped { (p, t) } else { (p_in, t_in) };
    // the needed ratio is the last step of a speed: count the speeds there
    let progress = Progress::new("operating range", speeds.len(), a.quiet);
    let mut origin = None;
    let (points, method) = if a.kinetics {
        let l = crate::kinetics::load_for(
            &crate::kinetics::MechanismArgs {
                mechanism: a.mechanism.clone(),
                phase: a.phase.clone(),
                fuel: a.mechanism_fuel.clone(),
                oxidizer: "O2:1, N2:3.76".into(),
            },
            "--mechanism-fuel",
        )?;
        let base = crate::kinetics::intake(&l, "O2:1, N2:3.76", phi, 300.0, 101_325.0)?;
        let opts = ReactorOptions {
            rtol: 1e-6,
            atol: 1e-12,
            ..ReactorOptions::default()
        };
        let pts = operating_range(&engine, &speeds, |f, p, t| {
            let (p, t) = state(p, t);
            let intake = GasState {
                temperature: t,
                pressure: p,
                ..base.clone()
            };
            let r = match needed_compression_ratio(&l.kin, &intake, f, (3.0, 60.0), 0.05, &opts) {
                Ok(NeededRatio::Found(r)) | Ok(NeededRatio::BelowRange(r)) => Ok(Some(r)),
                Ok(NeededRatio::AboveRange(_)) => Ok(None),
                Err(e) => Err(SimError::GasSetup(format!("kinetics: {e}"))),
            };
            progress.tick();
            r
        })
        .map_err(option_of)?;
        (
            pts,
            format!("detailed kinetics, {} fuel {}", l.file, l.fuel),
        )
    } else {
        let (block, o) = ignition_block(a, &s)?;
        let charge = FreshCharge::new(a.fuel.species(), phi).map_err(option_of)?;
        let pts = operating_range(&engine, &speeds, |f, p, t| {
            let (p, t) = state(p, t);
            let r = integral_needed_ratio(&block, &charge, f, p, t);
            progress.tick();
            Ok(r)
        })
        .map_err(option_of)?;
        let method = format!("ignition integral from {}", o.described);
        origin = Some(o);
        (pts, method)
    };
    progress.finish();
    for p in points.iter().filter(|p| p.failure.is_some()) {
        eprintln!(
            "warning: at {:.0} rpm: {}; the speed's row is left empty and the windows are found from the other speeds",
            speed_rpm(p.speed),
            p.failure.as_deref().unwrap_or_default()
        );
    }
    let windows = viable_windows(&points);
    // the block's use against what it was fitted at: the state each speed's needed ratio is
    // found from (the intake's, or the trapped charge's)
    let charge_state = |p: &OperatingPoint| {
        if trapped {
            (p.trapped_temperature, p.trapped_pressure)
        } else {
            (t_in, p_in)
        }
    };
    let (mut warnings, mut extrapolated, mut needed_note) =
        (Vec::new(), vec![None; points.len()], String::new());
    let mut outside_fit = Vec::new();
    match &origin {
        Some(o) if o.placeholder => {
            warnings.push(format!(
                "warning: the {} ignition block is a placeholder, not fitted: {}; its needed compression ratios are no prediction (fit a block from a {} mechanism with fit-ignition and pass it with --ignition)",
                a.fuel.name(),
                o.described,
                a.fuel.name()
            ));
            needed_note = PLACEHOLDER_MARK.to_string();
        }
        Some(BlockOrigin { fit: Some(fit), .. }) => {
            let ok: Vec<&OperatingPoint> = points.iter().filter(|p| p.failure.is_none()).collect();
            let rpm: Vec<f64> = ok.iter().map(|p| speed_rpm(p.speed)).collect();
            let (t, p): (Vec<f64>, Vec<f64>) = ok.iter().map(|p| charge_state(p)).unzip();
            let outside = fit.outside(&rpm, Some(phi), Some(&t), Some(&p));
            let charge = if trapped { "trapped charge's" } else { "intake" };
            warnings.extend(
                fit_warnings(&outside, ok.len(), charge, "its needed compression ratio")
                    .into_iter()
                    .map(|w| format!("warning: {w}")),
            );
            for (e, pt) in extrapolated.iter_mut().zip(&points) {
                if pt.failure.is_none() {
                    let (t, p) = charge_state(pt);
                    *e = Some(
                        !fit.outside(&[speed_rpm(pt.speed)], Some(phi), Some(&[t]), Some(&[p]))
                            .is_empty(),
                    );
                }
            }
            let short: Vec<&str> = outside
                .iter()
                .map(|o| match o.quantity {
                    "speed" => "speed",
                    "equivalence ratio" => "φ",
                    "intake temperature" => "T",
                    _ => "p",
                })
                .collect();
            if !short.is_empty() {
                needed_note = format!("beyond its fit in {}", short.join(", "));
            }
            outside_fit = outside;
        }
        Some(o) => warnings.push(format!(
            "note: the ignition block ({}) records no fit range in its source (fit-ignition writes one), so whether these speeds and this charge lie within what it was fitted at is not known",
            o.described
        )),
        None => {}
    }
    Ok(OperatingRange {
        points,
        windows,
        method,
        speeds,
        phi,
        extrapolated,
        warnings,
        needed_note,
        outside: outside_fit,
    })
}

fn print_windows(windows: &[ViableWindow], speeds: &[f64]) {
    let rpm = speed_rpm;
    if windows.is_empty() {
        println!(
            "no viable speed between {:.0} and {:.0} rpm: the actual compression ratio stays below the needed one",
            rpm(speeds[0]),
            rpm(speeds[speeds.len() - 1])
        );
    }
    for w in windows {
        println!("viable (actual >= needed) from {}", w.describe_rpm());
    }
}

/// Write the operating-range table and figure as `out/<stem>.csv|png|svg`.
pub(crate) fn write_operating_range(
    out: &Path,
    stem: &str,
    r: &OperatingRange,
    fuel: Fuel,
) -> Result<Vec<PathBuf>, Failure> {
    let (points, windows, method) = (&r.points, &r.windows, &r.method);
    let col = |f: &dyn Fn(&OperatingPoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
    let rpm = col(&|p| speed_rpm(p.speed));
    let needed = col(&|p| p.compression_ratio_needed.unwrap_or(f64::NAN));
    let actual = col(&|p| p.compression_ratio_actual);
    let mut t = Table::new();
    let cols: [(&str, Vec<f64>); 15] = [
        ("speed [rpm]", rpm.clone()),
        ("speed [Hz]", col(&|p| p.speed)),
        (
            "compression_ratio_geometric [-]",
            col(&|p| p.compression_ratio_geometric),
        ),
        ("compression_ratio_actual [-]", actual.clone()),
        ("compression_ratio_needed [-]", needed.clone()),
        ("fuel_retention [-]", col(&|p| p.fuel_retention)),
        ("leaked_fraction_per_cycle [-]", col(&|p| p.leaked_fraction)),
        ("trapped_pressure [Pa]", col(&|p| p.trapped_pressure)),
        ("trapped_temperature [K]", col(&|p| p.trapped_temperature)),
        // empty where no ratio ignites (the margin is then −∞)
        (
            "margin_actual_minus_needed [-]",
            col(&|p| {
                Some(p.margin())
                    .filter(|m| m.is_finite())
                    .unwrap_or(f64::NAN)
            }),
        ),
        ("energy_residual [-]", col(&|p| p.energy_residual)),
        ("ignites [0/1]", col(&|p| f64::from(u8::from(p.ignites)))),
        // (more than PEAK_NEAR_TDC before TDC: the gap empties the cylinder faster than the
        // piston compresses it)
        ("peak_crank_angle [deg]", col(&|p| p.peak_crank_angle)),
        // 1 where the speed's computation failed (its other cells are empty; the terminal
        // gave the error)
        (
            "failed [0/1]",
            col(&|p| f64::from(u8::from(p.failure.is_some()))),
        ),
        // 1 where the ignition block's needed ratio is found outside the speeds and charge it
        // was fitted at (its source's fit range), 0 within; empty where that is not known
        // (detailed kinetics, a placeholder block, a block that records no fit range)
        (
            "ignition_fit_extrapolated [0/1]",
            r.extrapolated
                .iter()
                .map(|e| e.map_or(f64::NAN, |e| f64::from(u8::from(e))))
                .collect(),
        ),
    ];
    for (name, v) in cols {
        t.push(name, v).map_err(Failure::run)?;
    }
    crate::out_folder(out)?;
    let csv = out.join(format!("{stem}.csv"));
    t.write_csv(&csv).map_err(Failure::run)?;
    let viable: Vec<f64> = points
        .iter()
        .map(|p| {
            if p.ignites {
                p.compression_ratio_actual
            } else {
                f64::NAN
            }
        })
        .collect();
    let mut ratios = Panel::new("", "speed [rpm]", "compression ratio [-]")
        .with_series(Series::new(
            "actual (motored: leakage and heat loss)",
            rpm.clone(),
            actual,
        ))
        .with_series(Series::dashed(
            format!(
                "needed to ignite ({}, {}{})",
                fuel.name(),
                if method.starts_with("detailed kinetics") {
                    "detailed kinetics"
                } else {
                    "ignition integral"
                },
                if r.needed_note.is_empty() {
                    String::new()
                } else {
                    format!("; {}", r.needed_note)
                }
            ),
            rpm.clone(),
            needed,
        ))
        .with_series(
            Series::points("viable: actual >= needed", rpm.clone(), viable)
                .with_style(SeriesStyle::Rings),
        );
    for w in windows {
        for (x, bounded) in [(w.low, w.low_bounded), (w.high, w.high_bounded)] {
            if bounded {
                // a reference line across the whole axis, as the geometric ratio's
                ratios = ratios.with_vline(x * 60.0, format!("window edge {:.0} rpm", x * 60.0));
            }
        }
    }
    if let Some(p) = points.iter().find(|p| p.failure.is_none()) {
        ratios = ratios.with_hline(p.compression_ratio_geometric, "geometric (trapped)");
    }
    // (leakage alone, the paper's Fig. 7: not `simulate`'s fuel_retention, which also loses
    // the short-circuited charge)
    let retention = Panel::new("", "speed [rpm]", "fuel retention against leakage [%]")
        .with_series(Series::new(
            "trapped fuel still in the cylinder at TDC",
            rpm,
            col(&|p| 100.0 * p.fuel_retention),
        ));
    let mut fig = Figure::new(format!(
        "Operating range, {} (cf. Tian et al. Figs 7-8)",
        fuel.name()
    ))
    .with_panel(ratios)
    .with_panel(retention);
    fig.height = 1100;
    let mut files = write_figure(&fig, &out.join(stem)).map_err(Failure::run)?;
    files.push(csv);
    Ok(files)
}

/// Crank-drive options shared by `reed-valve` and `speed-map`.
#[derive(ClapArgs, Debug, Clone)]
pub struct CrankArgs {
    /// Scenario: a preset name or a TOML file of an HCCI engine.
    #[arg(long, default_value = "tian2009")]
    scenario: String,
    /// Top dead centre of the crank's stroke, from the head [default: the scenario's free
    /// limit cycle's; tian2009: 0.090 mm].
    #[arg(long)]
    tdc: Option<String>,
    /// Bottom dead centre [default: the free limit cycle's; tian2009: 8.036 mm].
    #[arg(long)]
    bdc: Option<String>,
    /// Most cycles per speed (the run stops earlier once the cycle repeats).
    #[arg(long, default_value_t = 30, value_parser = crate::count)]
    max_cycles: usize,
    #[command(flatten)]
    range: SpeedRange,
    /// Print no per-speed progress on stderr.
    #[arg(long)]
    quiet: bool,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `analyze reed-valve`.
#[derive(ClapArgs, Debug)]
#[command(
    mut_arg("speed_min", help_default(REED_VALVE_SPEEDS.0)),
    mut_arg("speed_max", help_default(REED_VALVE_SPEEDS.1))
)]
pub struct ReedValveArgs {
    #[command(flatten)]
    crank: CrankArgs,
    /// Fire the engine (default: motored, the reed and ports alone).
    #[arg(long)]
    fired: bool,
}

/// Arguments of `analyze speed-map`.
#[derive(ClapArgs, Debug)]
#[command(
    mut_arg("speed_min", help_default(SPEED_MAP_SPEEDS.0)),
    mut_arg("speed_max", help_default(SPEED_MAP_SPEEDS.1))
)]
pub struct SpeedMapArgs {
    #[command(flatten)]
    crank: CrankArgs,
}

impl OperatingRangeArgs {
    /// The output folder and `--quiet`.
    pub(crate) fn out(&self) -> (&Path, bool) {
        (&self.out, self.quiet)
    }
}

impl ReedValveArgs {
    /// The output folder and `--quiet`.
    pub(crate) fn out(&self) -> (&Path, bool) {
        (&self.crank.out, self.crank.quiet)
    }
}

impl SpeedMapArgs {
    /// The output folder and `--quiet`.
    pub(crate) fn out(&self) -> (&Path, bool) {
        (&self.crank.out, self.crank.quiet)
    }
}

/// Crank runs at every speed of the range, in parallel (`what` names the command in the
/// progress lines).
pub(crate) fn crank_runs(
    c: &CrankArgs,
    fired: bool,
    default_range: (&str, &str),
    what: &'static str,
) -> Result<(HcciScenario, Vec<CrankRun>), Failure> {
    let s = hcci_scenario(&c.scenario)?;
    // the speeds first: the free limit cycle below is a run of its own
    let speeds = c.range.crank_speeds(default_range)?;
    let lc = match (&c.tdc, &c.bdc) {
        (Some(_), Some(_)) => None,
        _ => Some(free_limit_cycle(&s, &c.scenario, "--tdc and --bdc")?),
    };
    let x_tdc = match &c.tdc {
        Some(t) => positive("tdc", t, D::LENGTH)?,
        None => lc.as_ref().map_or(f64::NAN, |l| l.x_tdc),
    };
    let x_bdc = match &c.bdc {
        Some(b) => positive("bdc", b, D::LENGTH)?,
        None => lc.as_ref().map_or(f64::NAN, |l| l.x_bdc),
    };
    let travel = s.piston.travel.si;
    let exhaust = s.cylinder.exhaust_port.open_position.si;
    let transfer = s.cylinder.transfer_port.open_position.si;
    // a limit as read, with its unit
    let shown = |v: f64| freepiston_units::format_si(v, D::LENGTH);
    // the value refused: as typed (a bare number is metres, which the note says), or the free
    // limit cycle's, with its unit
    let given =
        |typed: &Option<String>, v: f64| typed.as_deref().map_or_else(|| shown(v), str::to_string);
    let note = |typed: &Option<String>, v: f64, range: (f64, f64)| {
        bare_number_note(typed.as_deref(), v, D::LENGTH, "mm", Some(range))
    };
    // TDC first: a BDC is judged against it
    if x_tdc >= exhaust {
        return Err(bad(
            "tdc",
            given(&c.tdc, x_tdc),
            format!(
                "must lie between the head and the exhaust port's edge ({}), or the charge is never trapped{}",
                shown(exhaust),
                note(&c.tdc, x_tdc, (0.0, exhaust))
            ),
        ));
    }
    if !(x_bdc > x_tdc && x_bdc <= travel) {
        return Err(bad(
            "bdc",
            given(&c.bdc, x_bdc),
            format!(
                "must lie above --tdc ({}) and within the piston's travel ({}){}",
                shown(x_tdc),
                shown(travel),
                note(&c.bdc, x_bdc, (transfer, travel))
            ),
        ));
    }
    if x_bdc <= transfer {
        return Err(bad(
            "bdc",
            given(&c.bdc, x_bdc),
            format!(
                "must lie beyond the transfer port's edge ({}), or the cylinder is never scavenged",
                shown(transfer)
            ),
        ));
    }
    if c.max_cycles < 3 {
        return Err(bad("max-cycles", c.max_cycles, "must be at least 3"));
    }
    let drive = |f: f64| CrankDrive {
        speed: f,
        x_tdc,
        x_bdc,
        max_cycles: c.max_cycles,
        tolerance: 1e-3,
        fired,
    };
    if fired {
        // the fired engine ignites by the scenario's block: its speeds and charge against what
        // the block was fitted at (the trapped state is the engine's own, not an intake's)
        let ig = &s.combustion.ignition;
        if let Some(fit) = FitRange::from_source(&ig.source) {
            let rpm: Vec<f64> = speeds.iter().map(|&f| speed_rpm(f)).collect();
            let outside = fit.outside(&rpm, Some(s.carburettor.equivalence_ratio), None, None);
            for w in fit_warnings(&outside, rpm.len(), "intake", "the ignition it predicts") {
                eprintln!("warning: {w}");
            }
        }
    }
    let progress = Progress::new(what, speeds.len(), c.quiet);
    let runs = parallel_map(&speeds, |&f| {
        let r = simulate_crank(&s, &drive(f));
        progress.tick();
        r
    });
    let mut out = Vec::with_capacity(runs.len());
    for (r, &f) in runs.into_iter().zip(&speeds) {
        match r {
            Ok(r) => out.push(r),
            // a speed whose run fails is a row without cycles, named on the terminal; the
            // other speeds are kept
            Err(e @ CrankError::Run { .. }) => {
                eprintln!("warning: {e}; the speed is reported without a cycle");
                out.push(CrankRun::failed(&s, &drive(f)));
            }
            Err(other) => return Err(Failure::input(other)),
        }
    }
    Ok((s, out))
}

/// A named column of a table of crank runs.
type CrankColumn<'a> = (&'a str, &'a dyn Fn(&CrankRun) -> f64);

/// Write a table whose rows are crank runs.
fn crank_table(runs: &[CrankRun], cols: &[CrankColumn<'_>], path: &Path) -> Result<(), Failure> {
    let mut t = Table::new();
    t.push(
        "speed [rpm]",
        runs.iter().map(|r| speed_rpm(r.drive.speed)).collect(),
    )
    .map_err(Failure::run)?;
    for (name, f) in cols {
        t.push(*name, runs.iter().map(f).collect())
            .map_err(Failure::run)?;
    }
    t.push(
        "converged [0/1]",
        runs.iter()
            .map(|r| f64::from(u8::from(r.converged)))
            .collect(),
    )
    .map_err(Failure::run)?;
    t.write_csv(path).map_err(Failure::run)
}

fn last(r: &CrankRun, f: impl Fn(&freepiston::hcci::CycleMetrics) -> f64) -> f64 {
    r.last().map_or(f64::NAN, f)
}

/// The speed [rpm] and value of the largest `f` among the runs whose cycle repeated.
fn peak(runs: &[CrankRun], f: impl Fn(&CrankRun) -> f64) -> (f64, f64) {
    runs.iter()
        .filter(|r| r.converged)
        .map(|r| (speed_rpm(r.drive.speed), f(r)))
        .filter(|v| v.1.is_finite())
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
}

/// A position [m] as "0.091 mm".
fn mm(x: f64) -> String {
    format!("{:.3} mm", x * 1e3)
}

/// Run `analyze reed-valve` (Fig. 11).
pub fn reed_valve_cmd(a: ReedValveArgs) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let (s, runs) = crank_runs(&a.crank, a.fired, REED_VALVE_SPEEDS, "reed valve")?;
    let files = write_reed_valve(&a.crank.out, "reed_valve", &s, &runs, a.fired)?;
    let (n_pk, v_pk) = peak(&runs, |r| r.intake_ratio() * r.drive.speed * 60.0);
    let (first, end) = (&runs[0], &runs[runs.len() - 1]);
    println!(
        "{} engine ({}), crank-driven from {} to {}: delivery ratio through the reed (intake ratio) {:.3} at {:.0} rpm to {:.3} at {:.0} rpm (through the transfer port, with the gas leaked past the piston: {:.3} to {:.3})",
        s.name,
        if a.fired { "fired" } else { "motored" },
        mm(first.drive.x_tdc),
        mm(first.drive.x_bdc),
        first.intake_ratio(),
        first.drive.speed * 60.0,
        end.intake_ratio(),
        end.drive.speed * 60.0,
        last(first, |c| c.delivery_ratio),
        last(end, |c| c.delivery_ratio),
    );
    if n_pk.is_finite() {
        println!(
            "delivery ratio x rpm peaks at {n_pk:.0} rpm, where it is {v_pk:.0} rpm (paper: peak near 40 000 rpm, falling above)"
        );
    } else {
        println!("no speed reached a repeating cycle, so there is no peak to report");
    }
    report_unconverged(&runs);
    print_written(&files, start);
    Ok(())
}

fn report_unconverged(runs: &[CrankRun]) {
    let n: Vec<String> = runs
        .iter()
        .filter(|r| !r.converged)
        .map(|r| format!("{:.0}", speed_rpm(r.drive.speed)))
        .collect();
    if !n.is_empty() {
        println!(
            "did not repeat within --max-cycles (left out of the peaks; converged = 0 in the CSV): {} rpm",
            n.join(", ")
        );
    }
}

fn print_written(files: &[PathBuf], start: std::time::Instant) {
    println!(
        "wrote {} ({:.1} s)",
        files
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        start.elapsed().as_secs_f64()
    );
}

/// Off-curve points of one curve for one reason, drawn as markers.
struct Marker<'a> {
    /// The curve's index among the panel's curves.
    curve: usize,
    /// The curve's palette colour.
    colour: usize,
    /// The curve's label.
    label: String,
    /// Why these speeds are off the curve.
    why: &'a str,
    x: Vec<f64>,
    y: Vec<f64>,
}

/// What the speeds on a curve have that those off it lack: "fired, cycle repeated" where some
/// speed misfired, else "cycle repeated".
fn on_curve_reason(off_curve: &[Option<&str>]) -> &'static str {
    if off_curve
        .iter()
        .flatten()
        .any(|w| w.starts_with("misfired"))
    {
        "fired, cycle repeated"
    } else {
        "cycle repeated"
    }
}

/// The legend label of a curve some of whose speeds are off it: the reason its own speeds are
/// on it, after the curve's name where it has one ("indicated efficiency: fired, cycle
/// repeated").
fn on_curve_label(name: &str, reason: &str) -> String {
    if name.is_empty() {
        reason.to_string()
    } else {
        format!("{name}: {reason}")
    }
}

/// A panel of curves over speed: each curve joins only the speeds that gave a result (their
/// cycle repeated, and for the fired map, it ignited), and the other speeds are markers of
/// their own, one kind per reason (`off_curve[i]`: `None` on the curve, `Some(reason)` a
/// marker labelled with it), so no line runs through a point the text leaves out or that
/// misfired. Where some speed is off, a curve's own speeds are squares on its line, named in
/// the legend by why they are on it, so that a speed with no neighbour on the curve (no line
/// to join) is still told from the markers.
fn with_speed_curves(mut panel: Panel, off_curve: &[Option<&str>], curves: Vec<Series>) -> Panel {
    // a marker belongs to its curve, so that with two curves
    // in a panel the reader can tell whose point it is
    let mut markers: Vec<Marker> = Vec::new();
    let any_off = off_curve.iter().any(Option::is_some);
    let n_curves = curves.len();
    let first = panel.series.len();
    for (ci, mut c) in curves.into_iter().enumerate() {
        let name = c.label.clone();
        if any_off {
            c.label = on_curve_label(&name, on_curve_reason(off_curve));
            c = c.with_markers();
        }
        for (i, why) in off_curve.iter().enumerate() {
            let Some(why) = why else { continue };
            if let (Some(&x), Some(y)) = (c.x.get(i), c.y.get_mut(i)) {
                if y.is_finite() {
                    match markers.iter_mut().find(|m| m.curve == ci && m.why == *why) {
                        Some(m) => {
                            m.x.push(x);
                            m.y.push(*y);
                        }
                        None => markers.push(Marker {
                            curve: ci,
                            colour: c.color.unwrap_or(first + ci),
                            label: name.clone(),
                            why,
                            x: vec![x],
                            y: vec![*y],
                        }),
                    }
                }
                *y = f64::NAN;
            }
        }
        panel = panel.with_series(c);
    }
    // a curve's markers take the curve's colour; alone in its panel, one colour per reason in
    // every panel of a figure
    for Marker {
        colour,
        label: curve,
        why,
        x,
        y,
        ..
    } in markers
    {
        let (label, color) = if n_curves > 1 {
            (format!("{curve}: {why}"), colour)
        } else if why.starts_with("misfired") {
            (why.to_string(), 6)
        } else {
            (why.to_string(), 3)
        };
        // (a point left off for not repeating is an open circle, a misfire a filled one, so
        // that a curve's two kinds of marker differ where they share its colour)
        let style = if why.starts_with("misfired") {
            SeriesStyle::Points
        } else {
            SeriesStyle::OpenPoints
        };
        panel = panel.with_series(
            Series::points(label, x, y)
                .with_color(color)
                .with_style(style),
        );
    }
    panel
}

/// The speeds off the curves of a crank-driven map: those whose cycle did not repeat, and with
/// `fired`, those whose last cycle did not ignite.
fn off_curve(runs: &[CrankRun], fired: bool) -> Vec<Option<&'static str>> {
    runs.iter()
        .map(|r| {
            if !r.converged {
                Some("did not repeat within --max-cycles (last cycle)")
            } else if fired && r.last().is_some_and(|c| !c.ignited) {
                Some("misfired (motored by the crank)")
            } else {
                None
            }
        })
        .collect()
}

/// Write the reed-valve table and figure as `out/<stem>.csv|png|svg`.
pub(crate) fn write_reed_valve(
    out: &Path,
    stem: &str,
    s: &HcciScenario,
    runs: &[CrankRun],
    fired: bool,
) -> Result<Vec<PathBuf>, Failure> {
    crate::out_folder(out)?;
    // Tian's Fig. 11 plots the crankcase's filling: the fresh charge drawn in through the reed
    // over ρ_amb V_d, ρ_amb the charge's density at ambient conditions (Heywood's delivery
    // ratio, measured at the inlet), the free engine's
    // `intake_ratio`. The transfer port's ratio also carries the gas leaked past the piston
    // into the crankcase (and, fired, burned gas), 7–25 % more
    let dr = |r: &CrankRun| last(r, |c| c.delivery_ratio);
    let ir = |r: &CrankRun| r.intake_ratio();
    let csv = out.join(format!("{stem}.csv"));
    crank_table(
        runs,
        &[
            ("intake_ratio [-]", &ir),
            ("intake_ratio_x_rpm [rpm]", &|r| {
                ir(r) * r.drive.speed * 60.0
            }),
            ("delivery_ratio_transfer [-]", &dr),
            ("reed_mass_per_cycle [kg]", &|r| r.reed_mass),
            ("peak_reed_lift [m]", &|r| r.peak_reed_lift),
            ("cycles [-]", &|r| r.cycles.len() as f64),
        ],
        &csv,
    )?;
    let rpm: Vec<f64> = runs.iter().map(|r| speed_rpm(r.drive.speed)).collect();
    let repeated = off_curve(runs, false);
    let v = |f: &dyn Fn(&CrankRun) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
    let fig = Figure::new(format!(
        "Reed valve response, {} crank-driven, {} (cf. Tian et al. Fig. 11)",
        s.name,
        if fired { "fired" } else { "motored" }
    ))
    .with_panel(with_speed_curves(
        Panel::new("", "speed [rpm]", "delivery ratio [-]"),
        &repeated,
        vec![
            Series::new("through the reed (intake ratio)", rpm.clone(), v(&ir)),
            Series::dashed(
                "through the transfer port (with the gas leaked into the crankcase)",
                rpm.clone(),
                v(&dr),
            ),
        ],
    ))
    .with_panel(with_speed_curves(
        Panel::new("", "speed [rpm]", "delivery ratio x rpm [rpm]"),
        &repeated,
        vec![Series::new(
            "power-density index (through the reed)",
            rpm.clone(),
            v(&|r| ir(r) * r.drive.speed * 60.0),
        )],
    ))
    .with_panel(
        with_speed_curves(
            Panel::new("", "speed [rpm]", "peak reed lift [mm]"),
            &repeated,
            vec![Series::new("", rpm, v(&|r| r.peak_reed_lift * 1e3))],
        )
        .with_hline(s.crankcase.reed.max_lift.si * 1e3, "retainer (max lift)"),
    );
    let mut fig = fig;
    fig.height = 1300;
    let mut files = write_figure(&fig, &out.join(stem)).map_err(Failure::run)?;
    files.push(csv);
    Ok(files)
}

/// Run `analyze speed-map` (Fig. 12).
pub fn speed_map_cmd(a: SpeedMapArgs) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let (s, runs) = crank_runs(&a.crank, true, SPEED_MAP_SPEEDS, "speed map")?;
    let files = write_speed_map(&a.crank.out, "speed_map", &s, &runs)?;
    let (n_p, v_p) = peak(&runs, power_density);
    let (n_e, v_e) = peak(&runs, |r| {
        last(r, |c| c.indicated_efficiency.unwrap_or(f64::NAN))
    });
    if !(n_p.is_finite() && v_p > 0.0) {
        println!(
            "{} engine, crank-driven from {} to {}, fired: no repeating speed does positive work (see the CSV: ignited, converged)",
            s.name,
            mm(runs[0].drive.x_tdc),
            mm(runs[0].drive.x_bdc),
        );
    } else {
        println!(
        "{} engine, crank-driven from {} to {}, fired: power density peaks at {n_p:.0} rpm ({v_p:.1} W/cm^3), indicated efficiency at {n_e:.0} rpm ({:.1} %); paper: optimum between 20 000 and 40 000 rpm",
        s.name,
        mm(runs[0].drive.x_tdc),
        mm(runs[0].drive.x_bdc),
        v_e * 100.0
    );
        // a peak at the last speed that ignites is the ignition band's edge, not an optimum
        // of the engine: it moves with the grid
        let fires = |r: &CrankRun| {
            r.last()
                .is_some_and(|c| c.ignited && c.indicated_work > 0.0)
        };
        if let Some(k) = runs.iter().position(|r| speed_rpm(r.drive.speed) == n_p) {
            if runs.get(k + 1).is_some_and(|r| !fires(r)) {
                println!(
                    "note: {n_p:.0} rpm is the last speed of the grid at which the engine fires (the next, {:.0} rpm, does not ignite): the peak is the edge of the ignition band, and it moves with the grid (--points)",
                    runs[k + 1].drive.speed * 60.0
                );
            }
        }
    }
    let residual = runs
        .iter()
        .map(|r| last(r, |c| c.audit.relative_residual))
        .fold(0.0, f64::max);
    println!("largest relative energy residual of a reported cycle: {residual:.1e}");
    report_unconverged(&runs);
    print_written(&files, start);
    Ok(())
}

/// Indicated power per displacement [W/cm³] of the last cycle.
fn power_density(r: &CrankRun) -> f64 {
    last(r, |c| c.indicated_work) * r.drive.speed / (r.displacement * 1e6)
}

/// Write the speed-map table and figure as `out/<stem>.csv|png|svg`.
pub(crate) fn write_speed_map(
    out: &Path,
    stem: &str,
    s: &HcciScenario,
    runs: &[CrankRun],
) -> Result<Vec<PathBuf>, Failure> {
    crate::out_folder(out)?;
    let csv = out.join(format!("{stem}.csv"));
    crank_table(
        runs,
        &[
            ("indicated_work [J]", &|r| last(r, |c| c.indicated_work)),
            ("indicated_power [W]", &|r| {
                last(r, |c| c.indicated_work) * r.drive.speed
            }),
            ("power_density [W/cm^3]", &power_density),
            // (empty where the cycle did not ignite: a motored cycle's negative work over
            // the fuel it carried through is no efficiency)
            ("indicated_efficiency [-]", &|r| {
                last(r, |c| {
                    if c.ignited {
                        c.indicated_efficiency.unwrap_or(f64::NAN)
                    } else {
                        f64::NAN
                    }
                })
            }),
            // (named as in reed_valve.csv: Fig. 11's delivery ratio is the reed's intake, the
            // transfer port's also carries the gas leaked into the crankcase and burned gas)
            ("intake_ratio [-]", &|r| r.intake_ratio()),
            ("delivery_ratio_transfer [-]", &|r| {
                last(r, |c| c.delivery_ratio)
            }),
            ("fuel_retention [-]", &|r| {
                last(r, |c| c.fuel_retention.unwrap_or(f64::NAN))
            }),
            ("fuel_per_cycle [kg]", &|r| last(r, |c| c.fuel_inducted)),
            ("ignited [0/1]", &|r| {
                last(r, |c| f64::from(u8::from(c.ignited)))
            }),
            // (empty where the cycle measured none, as in cycles.csv)
            ("ignition_minus_tdc [s]", &|r| {
                last(r, |c| c.ignition_minus_tdc.unwrap_or(f64::NAN))
            }),
            ("peak_pressure [Pa]", &|r| last(r, |c| c.peak_pressure)),
            ("displacement [m^3]", &|r| r.displacement),
            ("energy_residual [-]", &|r| {
                last(r, |c| c.audit.relative_residual)
            }),
        ],
        &csv,
    )?;
    let rpm: Vec<f64> = runs.iter().map(|r| speed_rpm(r.drive.speed)).collect();
    let repeated = off_curve(runs, true);
    let v = |f: &dyn Fn(&CrankRun) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
    let mut fig = Figure::new(format!(
        "Engine performance with speed, {} crank-driven (cf. Tian et al. Fig. 12)",
        s.name
    ))
    .with_panel(with_speed_curves(
        Panel::new("", "speed [rpm]", "indicated power density [W/cm^3]"),
        &repeated,
        vec![Series::new("", rpm.clone(), v(&power_density))],
    ))
    .with_panel(with_speed_curves(
        Panel::new("", "speed [rpm]", "efficiency or ratio [%]"),
        &repeated,
        vec![
            // (drawn only where the cycle ignited: a misfired cycle's negative motoring work
            // over the fuel it drew, −13 to −32 %, is no efficiency; speed_map.csv keeps it,
            // beside its `ignited` column)
            Series::new(
                "indicated efficiency",
                rpm.clone(),
                v(&|r| {
                    100.0
                        * last(r, |c| {
                            if c.ignited {
                                c.indicated_efficiency.unwrap_or(f64::NAN)
                            } else {
                                f64::NAN
                            }
                        })
                }),
            ),
            // (Fig. 11's delivery ratio, the reed's intake: the transfer port's also carries
            // the gas leaked into the crankcase and burned gas; both are in the table)
            Series::dashed(
                "delivery ratio (through the reed)",
                rpm,
                v(&|r| 100.0 * last(r, |c| c.intake_ratio)),
            ),
        ],
    ));
    fig.height = 1100;
    let mut files = write_figure(&fig, &out.join(stem)).map_err(Failure::run)?;
    files.push(csv);
    Ok(files)
}

/// Parse the options of an analysis as the command line would (`freepiston figures` runs the
/// analyses with their defaults plus `extra`).
fn parse_as<A: clap::Args>(name: &'static str, extra: &[&str]) -> Result<A, Failure> {
    let cmd = A::augment_args(clap::Command::new(name));
    let m = cmd
        .try_get_matches_from(std::iter::once(name).chain(extra.iter().copied()))
        .map_err(|e| Failure::run(format!("internal: {e}")))?;
    <A as clap::FromArgMatches>::from_arg_matches(&m)
        .map_err(|e| Failure::run(format!("internal: {e}")))
}

/// Tian Figs 7–8 for `freepiston figures`: the operating range of the tian2009 engine with its
/// fitted n-dodecane block (files `<stem>.csv|png|svg` in `out`), and its figures.md section.
pub(crate) fn figure_operating_range(
    out: &Path,
    stem: &str,
) -> Result<(Vec<PathBuf>, String), Failure> {
    let o = out.display().to_string();
    let a: OperatingRangeArgs = parse_as("operating-range", &["--quiet", "--out", &o])?;
    let r = operating_range_points(&a)?;
    let files = write_operating_range(out, stem, &r, a.fuel)?;
    let (points, windows) = (&r.points, &r.windows);
    let window = windows
        .iter()
        .map(|w| w.describe_rpm())
        .collect::<Vec<_>>()
        .join(", ");
    // the ends of the speeds that gave a result (a failed speed's values are NaN)
    let ok: Vec<&OperatingPoint> = points.iter().filter(|p| p.failure.is_none()).collect();
    let (Some(&p0), Some(&p1)) = (ok.first(), ok.last()) else {
        return Err(Failure::run("operating range: every speed failed"));
    };
    let section = format!(
        "`freepiston analyze operating-range` with its defaults: the tian2009 engine motored with \
         leakage (its free limit cycle's stroke and trapped ratio {:.1}) against the ratio its \
         fitted n-dodecane ignition block needs on an ideal compression from 298 K \
         (docs/speed-analyses.md).\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | viable speeds, model diesel fuel | 10 000–40 000 rpm | {} |\n\
         | fuel retention | rises with speed | {:.1} % at {:.0} rpm, {:.1} % at {:.0} rpm |\n\
         | needed compression ratio | rises with speed (Fig. 6) | {:.1} at {:.0} rpm, {:.1} at {:.0} rpm |\n\n\
         The window's lower end is not the paper's: the fitted charge needs little compression at \
         low speed, so there leakage costs fuel rather than ignition.\n{}",
        p0.compression_ratio_geometric,
        if window.is_empty() { "none".to_string() } else { window },
        p0.fuel_retention * 100.0,
        p0.speed * 60.0,
        p1.fuel_retention * 100.0,
        p1.speed * 60.0,
        p0.compression_ratio_needed.unwrap_or(f64::NAN),
        p0.speed * 60.0,
        p1.compression_ratio_needed.unwrap_or(f64::NAN),
        p1.speed * 60.0,
        outside_note(&r.outside, &format!("{stem}.csv")),
    );
    Ok((files, section))
}

/// A figures.md paragraph on an ignition block used outside its fit range (empty where it is
/// not): each quantity with the values used and the fit's (`speed 5000–9091 rpm and
/// 41818–50000 rpm (fitted: 10000–40000 rpm)`), and the CSV's column that marks the rows.
fn outside_note(outside: &[OutsideFit], csv: &str) -> String {
    if outside.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = outside
        .iter()
        .map(|o| {
            let fit = fit_values(o.quantity, o.range);
            let (lo, hi) = o.range;
            let used = if o.quantity == "speed" {
                let span = |v: Vec<f64>| {
                    (!v.is_empty()).then(|| {
                        let a = v.iter().copied().fold(f64::INFINITY, f64::min);
                        let b = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        fit_values("speed", (a, b))
                    })
                };
                [
                    span(o.values.iter().copied().filter(|&v| v < lo).collect()),
                    span(o.values.iter().copied().filter(|&v| v > hi).collect()),
                ]
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .join(" and ")
            } else {
                fit_value(o.quantity, o.values[0])
            };
            format!("{} {used} (fitted: {fit})", o.quantity)
        })
        .collect();
    format!(
        "\nThe ignition block is used here outside its fit range, so the needed ratio is extrapolated \
         (the command warns of it, and `{csv}`'s `ignition_fit_extrapolated [0/1]` marks the rows): {}.\n",
        parts.join("; ")
    )
}

/// Tian Fig. 11 for `freepiston figures`: the reed valve of the crank-driven, motored engine.
pub(crate) fn figure_reed_valve(out: &Path, stem: &str) -> Result<(Vec<PathBuf>, String), Failure> {
    let o = out.display().to_string();
    let c: CrankArgs = parse_as("reed-valve", &["--points", "16", "--quiet", "--out", &o])?;
    let (s, runs) = crank_runs(&c, false, REED_VALVE_SPEEDS, "reed valve")?;
    let files = write_reed_valve(out, stem, &s, &runs, false)?;
    let (n_pk, v_pk) = peak(&runs, |r| r.intake_ratio() * r.drive.speed * 60.0);
    let section = format!(
        "`freepiston analyze reed-valve --points 16`: the tian2009 network with its piston driven \
         by a crank over the free limit cycle's stroke, motored.\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | delivery ratio × rpm (through the reed) | decreases above 40 000 rpm | peaks at {:.0} rpm ({:.0}), then falls |\n\
         | delivery ratio (through the reed: the intake ratio) | – | {:.2} at {:.0} rpm to {:.2} at {:.0} rpm |\n",
        n_pk,
        v_pk,
        runs[0].intake_ratio(),
        runs[0].drive.speed * 60.0,
        runs[runs.len() - 1].intake_ratio(),
        runs[runs.len() - 1].drive.speed * 60.0,
    );
    Ok((files, section))
}

/// Tian Fig. 12 (crank form) for `freepiston figures`: power density and efficiency of the
/// crank-driven, fired engine over speed.
pub(crate) fn figure_speed_map(out: &Path, stem: &str) -> Result<(Vec<PathBuf>, String), Failure> {
    let o = out.display().to_string();
    let c: CrankArgs = parse_as(
        "speed-map",
        &[
            "--points",
            "10",
            "--speed-max",
            "50000 rpm",
            "--quiet",
            "--out",
            &o,
        ],
    )?;
    let (s, runs) = crank_runs(&c, true, SPEED_MAP_SPEEDS, "speed map")?;
    let files = write_speed_map(out, stem, &s, &runs)?;
    let (n_p, v_p) = peak(&runs, power_density);
    let at_peak = runs
        .iter()
        .find(|r| speed_rpm(r.drive.speed) == n_p)
        .map_or(f64::NAN, |r| {
            last(r, |c| c.indicated_efficiency.unwrap_or(f64::NAN))
        });
    let ignited: Vec<f64> = runs
        .iter()
        .filter(|r| {
            r.last()
                .is_some_and(|c| c.ignited && c.indicated_work > 0.0)
        })
        .map(|r| speed_rpm(r.drive.speed))
        .collect();
    let section = format!(
        "`freepiston analyze speed-map --points 10 --speed-max 50000rpm`: the tian2009 network \
         driven by a crank over the free limit cycle's stroke, fired (the crank form in which the \
         paper made its Fig. 12).\n\n\
         | quantity | paper | freepiston |\n|---|---|---|\n\
         | optimum speed | 20 000–40 000 rpm | {:.0} rpm ({:.1} W/cm³, η_i {:.1} %) |\n\
         | speeds with positive work | – | {} |\n\n\
         Above the band the needed compression ratio passes this stroke's (docs/speed-analyses.md).\n",
        n_p,
        v_p,
        at_peak * 100.0,
        match (ignited.first(), ignited.last()) {
            (Some(a), Some(b)) => format!("{a:.0}–{b:.0} rpm"),
            _ => "none".into(),
        }
    );
    Ok((files, section))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--mechanism` and `--phase` say what `--kinetics` uses without them: the built-in
    /// file and its ideal-gas phase (not its first, a real-gas one).
    #[test]
    fn the_mechanism_options_help_states_the_built_in_defaults() {
        let cmd = OperatingRangeArgs::augment_args(clap::Command::new("operating-range"));
        let help = |id: &str| {
            cmd.get_arguments()
                .find(|a| a.get_id() == id)
                .and_then(|a| a.get_help())
                .map(ToString::to_string)
                .unwrap_or_default()
        };
        assert!(
            help("mechanism").ends_with("[default: the built-in nDodecane_Reitz.yaml]"),
            "{}",
            help("mechanism")
        );
        let phase = freepiston_kinetics::builtin::N_DODECANE_PHASE;
        assert!(
            help("phase").ends_with(&format!("{phase} for the built-in file]")),
            "{}",
            help("phase")
        );
    }

    /// A library's SI limits read in units: the numbers of a range check, an interval's
    /// brackets kept, words left alone.
    #[test]
    fn limits_are_written_in_units() {
        assert_eq!(
            with_units("it must lie between 0 and 0.001", D::LENGTH),
            "must lie between 0 m and 1 mm"
        );
        assert_eq!(with_units("in (0, 0.001]", D::LENGTH), "in (0 m, 1 mm]");
        assert_eq!(
            with_units("it must lie between 250 and 600", D::TEMPERATURE),
            "must lie between 250 K and 600 K"
        );
        assert_eq!(
            with_units("it must be a finite number greater than zero", D::LENGTH),
            "must be a finite number greater than zero"
        );
    }

    /// A speed whose cycle did not repeat is a marker of its own, not a point on the curve: the
    /// curve is broken there, the marker carries its value, and an unlabelled curve gets a label
    /// so the legend does not say "series 1".
    #[test]
    fn speeds_that_did_not_repeat_are_markers_off_the_curve() {
        let x = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        let y = vec![10.0, 20.0, 30.0, f64::NAN, 50.0];
        let (no, mis) = ("did not repeat", "misfired");
        let p = with_speed_curves(
            Panel::new("", "speed [rpm]", "y"),
            &[None, Some(no), None, Some(no), Some(mis)],
            vec![Series::new("", x.clone(), y.clone())],
        );
        assert_eq!(p.series.len(), 3);
        assert_eq!(p.series[0].label, "fired, cycle repeated");
        // its own points are markers too (squares), so a lone one is not read as a misfire
        assert!(p.series[0].marked);
        assert_eq!(p.series[0].y[0], 10.0);
        assert!(
            p.series[0].y[1].is_nan() && p.series[0].y[3].is_nan() && p.series[0].y[4].is_nan()
        );
        assert_eq!(p.series[0].y[2], 30.0);
        // one marker series per reason, with the values that exist (not the NaN one)
        assert_eq!(
            (
                p.series[1].label.as_str(),
                &p.series[1].x[..],
                &p.series[1].y[..]
            ),
            (no, &[2.0][..], &[20.0][..])
        );
        assert_eq!(
            (
                p.series[2].label.as_str(),
                &p.series[2].x[..],
                &p.series[2].y[..]
            ),
            (mis, &[5.0][..], &[50.0][..])
        );
        // the two reasons differ in shape as well (open: did not repeat; filled: misfired)
        assert_eq!(p.series[1].style, SeriesStyle::OpenPoints);
        assert_eq!(p.series[2].style, SeriesStyle::Points);
        // all on the curve: the curves as given, no marker series
        let p = with_speed_curves(
            Panel::new("", "speed [rpm]", "y"),
            &[None; 5],
            vec![Series::new("", x, y)],
        );
        assert_eq!(p.series.len(), 1);
        assert_eq!(p.series[0].label, "");
        assert!(!p.series[0].marked);
        assert_eq!(p.series[0].y[2], 30.0);
    }

    /// With two curves in a panel, each curve's own points are named as fired after the
    /// curve, beside its misfired markers, even where a single speed fired.
    #[test]
    fn a_lone_fired_speed_is_named_as_fired_beside_the_misfires() {
        let x = vec![1.0, 2.0, 3.0];
        let mis = "misfired (motored by the crank)";
        let p = with_speed_curves(
            Panel::new("", "speed [rpm]", "y"),
            &[None, Some(mis), Some(mis)],
            vec![
                Series::new("indicated efficiency", x.clone(), vec![30.0, 1.0, 2.0]),
                Series::dashed("delivery ratio", x, vec![80.0, 70.0, 60.0]),
            ],
        );
        let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "indicated efficiency: fired, cycle repeated",
                "delivery ratio: fired, cycle repeated",
                "indicated efficiency: misfired (motored by the crank)",
                "delivery ratio: misfired (motored by the crank)",
            ]
        );
        assert!(p.series[0].marked && p.series[1].marked);
        assert_eq!(p.series[0].y[0], 30.0);
        assert!(p.series[0].y[1].is_nan());
    }
}
