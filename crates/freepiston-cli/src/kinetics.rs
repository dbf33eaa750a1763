//! Detailed chemical kinetics: `ignition-delay`, `ignition-curve`, `fit-ignition`
//! (docs/kinetics.md).

use std::path::{Path, PathBuf};

use freepiston_kinetics::builtin;
use freepiston_kinetics::ignition::{self, NeededRatio};
use freepiston_kinetics::ignition_integral::{
    self, Charge, FitTarget, IgnitionIntegralCoefficients,
};
use freepiston_kinetics::mixture::{mass_fractions, mole_fractions_at_phi};
use freepiston_kinetics::reactor::ReactorKind;
use freepiston_kinetics::{GasState, Kinetics, Mechanism, ReactorOptions};
use freepiston_report::{write_figure, Figure, Panel, Series, Table};
use freepiston_units::{format_si, parse_as, Dimension};

use crate::hcci_analyses::bad;
use crate::Failure;

/// Mechanism selection shared by the commands.
#[derive(clap::Args, Debug, Clone)]
pub struct MechanismArgs {
    /// Cantera YAML mechanism file (default: the built-in nDodecane_Reitz.yaml).
    #[arg(long, value_name = "FILE")]
    pub mechanism: Option<PathBuf>,
    /// Phase of the file (default: the first, or, where the first is not an ideal gas, the
    /// file's only ideal-gas phase, with a note; nDodecane_IG for the built-in file).
    #[arg(long, value_name = "NAME")]
    pub phase: Option<String>,
    /// Fuel composition in the mechanism's species names, e.g. "c12h26:1" or "H2:1"
    /// (default c12h26:1 for the built-in file).
    #[arg(long, value_name = "SPEC")]
    pub fuel: Option<String>,
    /// Oxidizer composition.
    #[arg(long, value_name = "SPEC", default_value = "O2:1, N2:3.76")]
    pub oxidizer: String,
}

/// Arguments of `ignition-delay`.
#[derive(clap::Args, Debug)]
pub struct IgnitionDelayArgs {
    #[command(flatten)]
    mech: MechanismArgs,
    /// Equivalence ratio.
    #[arg(long, default_value_t = 1.0)]
    phi: f64,
    /// Initial temperature, e.g. "800 K".
    #[arg(long, value_name = "T")]
    temperature: String,
    /// Initial pressure, e.g. "20 atm".
    #[arg(long, value_name = "P")]
    pressure: String,
    /// End of the integration (the final temperature is taken there).
    #[arg(long, value_name = "TIME", default_value = "0.1 s")]
    end_time: String,
    /// Relative tolerance.
    #[arg(long, default_value = "1e-9")]
    rtol: f64,
    /// Absolute tolerance (on T and the mass fractions).
    #[arg(long, default_value = "1e-15")]
    atol: f64,
    /// Constant-pressure reactor instead of constant volume.
    #[arg(long)]
    constant_pressure: bool,
    /// Print JSON (keys ignition_delay [s], final_temperature [K], wall_time [s], …; each
    /// number's unit under `units`; no_ignition says why there is no delay).
    #[arg(long)]
    json: bool,
}

/// Engine-cycle settings shared by `ignition-curve` and `fit-ignition`.
#[derive(clap::Args, Debug, Clone)]
pub struct CycleArgs {
    /// Engine speeds (two-stroke: one cycle per revolution), comma-separated, each with a unit
    /// or in rpm.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "10000,15000,20000,25000,30000,35000,40000"
    )]
    speeds: String,
    /// Intake pressure at bottom dead centre.
    #[arg(long, value_name = "P", default_value = "1 atm")]
    intake_pressure: String,
    /// Lowest compression ratio of the search.
    #[arg(long, default_value_t = 3.0)]
    r_min: f64,
    /// Highest compression ratio of the search.
    #[arg(long, default_value_t = 60.0)]
    r_max: f64,
    /// Bisection tolerance on the compression ratio (absolute).
    #[arg(long, default_value_t = 0.05)]
    tolerance: f64,
    /// Relative tolerance of the kinetics integration.
    #[arg(long, default_value = "1e-6")]
    rtol: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Print no progress (by default each finished speed is reported on stderr, and
    /// `fit-ignition`'s optimisation, its iteration and best error so far, by a spinner on a
    /// terminal or a line every 10 s elsewhere, and a line when it is done), nor
    /// `fit-ignition`'s warnings on stderr (they are still in ignition_fit.toml, as comments,
    /// and in the --json report).
    #[arg(long)]
    quiet: bool,
}

/// How the kinetics factorise their iteration matrix for `n` species in a run that clips
/// negative concentrations or not (the default [`freepiston_kinetics::LinearAlgebra::Auto`]):
/// "dense" or "sparse".
fn lu_kind(n: usize, clip_negative: bool) -> &'static str {
    if freepiston_kinetics::LinearAlgebra::Auto.is_sparse(n, clip_negative) {
        "sparse"
    } else {
        "dense"
    }
}

/// Progress of the kinetics runs on stderr: one line per finished speed, with the count and the
/// time so far (a large mechanism takes minutes per speed).
struct Progress {
    quiet: bool,
    total: usize,
    done: std::sync::atomic::AtomicUsize,
    start: std::time::Instant,
}

impl Progress {
    /// Announces `total` points of `what` with the mechanism's size, and starts the clock.
    fn new(quiet: bool, total: usize, what: &str, l: &Loaded) -> Self {
        if !quiet {
            eprintln!(
                "{what}: {total} point(s) with {} ({} species, {} reactions, {} LU), each a bisection over the compression ratio; the points of each intake state run in parallel",
                l.file,
                l.mech.n_species(),
                l.mech.reactions.len(),
                // the engine-cycle commands' piston compressions clip negative concentrations
                lu_kind(l.mech.n_species(), true)
            );
        }
        Self {
            quiet,
            total,
            done: std::sync::atomic::AtomicUsize::new(0),
            start: std::time::Instant::now(),
        }
    }

    /// Reports the point at frequency `f` [Hz] (of the intake state `label`) as finished.
    fn point(&self, f: f64, label: &str) {
        let k = self.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if !self.quiet {
            eprintln!(
                "  {:.0} rpm{label} done ({k} of {}, {:.1} s)",
                f * 60.0,
                self.total,
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}

/// Progress of `fit-ignition`'s optimisation on stderr, which runs for a minute or so after
/// the kinetics: a spinner with the time so far, the Nelder–Mead iteration and the best error
/// so far while it runs, if stderr is a terminal (as the sweep's progress bar); elsewhere (a
/// log) the same as a line every [`FIT_LINE_EVERY`]; and one line when it is done, with its
/// time, iterations and errors (on a terminal or not). `quiet`: nothing.
struct FitSpinner {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    start: std::time::Instant,
    /// When a line was last written (no terminal).
    last_line: std::time::Instant,
    /// The last progress reported.
    last: Option<ignition_integral::FitProgress>,
}

/// How often `fit-ignition` writes its optimisation's progress as a line where stderr is no
/// terminal.
const FIT_LINE_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

/// The spinner's message (and a log line's) for the fit's progress `p`:
/// `Nelder–Mead iteration 412 (restart 1), best objective 1.234e2 (weighted rms error 1.92)`.
fn fit_progress_message(p: &ignition_integral::FitProgress) -> String {
    let restart = if p.restart > 0 {
        format!(" (restart {})", p.restart)
    } else {
        String::new()
    };
    format!(
        "Nelder–Mead iteration {}{restart}, best objective {:.4e} (weighted rms error {:.3})",
        p.iteration, p.best_objective, p.best_rms
    )
}

impl FitSpinner {
    fn new(quiet: bool) -> Self {
        use std::io::IsTerminal;
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::with_draw_target(
                None,
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] fit-ignition: {msg}",
            ) {
                b.set_style(style);
            }
            b.set_message("Nelder–Mead starting");
            b.enable_steady_tick(std::time::Duration::from_millis(200));
            b
        });
        let now = std::time::Instant::now();
        Self {
            quiet,
            bar,
            start: now,
            last_line: now,
            last: None,
        }
    }

    /// Shows the fit's progress `p`: in the spinner's message, or as a line every
    /// [`FIT_LINE_EVERY`] where there is no spinner.
    fn update(&mut self, p: ignition_integral::FitProgress) {
        self.last = Some(p);
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.set_message(fit_progress_message(&p)),
            None if self.last_line.elapsed() >= FIT_LINE_EVERY => {
                self.last_line = std::time::Instant::now();
                eprintln!(
                    "fit-ignition: {} ({:.0} s)",
                    fit_progress_message(&p),
                    self.start.elapsed().as_secs_f64()
                );
            }
            None => {}
        }
    }

    /// Clears the spinner and reports the fit `rep` as done.
    fn finish(self, rep: &ignition_integral::FitReport) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if !self.quiet {
            let iterations = self
                .last
                .map(|p| format!(" ({} Nelder–Mead iterations)", p.iteration))
                .unwrap_or_default();
            eprintln!(
                "fit-ignition: fitted in {:.1} s; rms error in needed compression ratio {:.2} %, in ignition time {:.3} ms{iterations}",
                self.start.elapsed().as_secs_f64(),
                rep.rms_ratio_error * 100.0,
                rep.rms_time_error * 1e3
            );
        }
    }
}

/// Arguments of `ignition-curve` (detailed kinetics throughout: no ignition block is used, so
/// there is no fit range to leave).
#[derive(clap::Args, Debug)]
pub struct IgnitionCurveArgs {
    #[command(flatten)]
    mech: MechanismArgs,
    #[command(flatten)]
    cycle: CycleArgs,
    /// Equivalence ratio. The default is `fit-ignition`'s, at which the tian2009 preset's
    /// ignition block was fitted, so that the curve is that block's reference; the tian2009
    /// engine runs at 0.75 (`analyze operating-range`'s default, the scenario's).
    #[arg(long, default_value_t = 0.5)]
    phi: f64,
    /// Intake temperature at bottom dead centre. The default is the middle of `fit-ignition`'s
    /// 300/350/400 K; `analyze operating-range` starts from the ambient air instead (298.15 K,
    /// the tian2009 preset's).
    #[arg(long, value_name = "T", default_value = "350 K")]
    intake_temperature: String,
}

/// Arguments of `fit-ignition`.
#[derive(clap::Args, Debug)]
pub struct FitIgnitionArgs {
    #[command(flatten)]
    mech: MechanismArgs,
    #[command(flatten)]
    cycle: CycleArgs,
    /// Equivalence ratios of the intake states, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "0.5")]
    phis: String,
    /// Intake temperatures, comma-separated (K unless a unit is given).
    #[arg(long, value_name = "LIST", default_value = "300,350,400")]
    intake_temperatures: String,
}

/// A loaded mechanism with the names the commands print.
pub(crate) struct Loaded {
    pub(crate) mech: Mechanism,
    pub(crate) kin: Kinetics,
    pub(crate) file: String,
    pub(crate) fuel: String,
}

pub(crate) fn load(a: &MechanismArgs) -> Result<Loaded, Failure> {
    load_for(a, "--fuel")
}

/// [`load`] for a command whose option for `a.fuel` is named `fuel_option`
/// (`--mechanism-fuel` in `analyze operating-range`, whose `--fuel` is the charge's).
pub(crate) fn load_for(a: &MechanismArgs, fuel_option: &str) -> Result<Loaded, Failure> {
    let (text, file, phase, fuel) = match &a.mechanism {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                Failure::input(format!("cannot read mechanism {}: {e}", p.display()))
            })?;
            let fuel = a.fuel.clone().ok_or_else(|| {
                Failure::input(format!("{fuel_option} is required with --mechanism (species names as the file spells them, e.g. {fuel_option} \"H2:1\")"))
            })?;
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (text, name, a.phase.clone(), fuel)
        }
        None => (
            builtin::N_DODECANE_REITZ.to_string(),
            "nDodecane_Reitz.yaml (built-in)".to_string(),
            Some(
                a.phase
                    .clone()
                    .unwrap_or_else(|| builtin::N_DODECANE_PHASE.to_string()),
            ),
            a.fuel.clone().unwrap_or_else(|| "c12h26:1".to_string()),
        ),
    };
    // errors name the file as given (its path), the printed labels by its name
    let shown = a
        .mechanism
        .as_ref()
        .map_or_else(|| file.clone(), |p| p.display().to_string());
    let mech = match Mechanism::from_yaml(&text, phase.as_deref()) {
        // no --phase and the first phase is not an ideal gas (Cantera's own
        // nDodecane_Reitz.yaml starts with a Redlich–Kwong phase): the file's only ideal-gas
        // phase is taken, and said so
        Err(freepiston_kinetics::KineticsError::NotIdealGas {
            phase: first,
            thermo,
            ideal_gas_phases,
        }) if phase.is_none() && ideal_gas_phases.len() == 1 => {
            let ig = &ideal_gas_phases[0];
            eprintln!(
                "note: {shown}: the first phase, `{first}`, is {thermo} (not supported); using the file's only ideal-gas phase, `{ig}` (--phase chooses one)"
            );
            Mechanism::from_yaml(&text, Some(ig))
        }
        r => r,
    }
    .map_err(|e| Failure::input(format!("{shown}: {e}")))?;
    let kin = Kinetics::new(&mech);
    Ok(Loaded {
        mech,
        kin,
        file,
        fuel,
    })
}

/// A positive quantity of option `--what` (every one here is a temperature, a pressure or a
/// time, which a reactor needs above zero): a value at or below zero, or not finite, is
/// refused naming the option and the value as given.
///
/// A bare pressure below 1 kPa (`--pressure 20`, read as 20 Pa, where 20 atm or 20 bar was
/// meant) is taken as given, with a warning on stderr: a reactor at such a pressure is
/// chemistry, but not an engine's.
pub(crate) fn quantity(text: &str, dim: Dimension, what: &str) -> Result<f64, Failure> {
    let v = parse_as(text, dim).map_err(|e| bad(what, text, e.to_string()))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(bad(
            what,
            text,
            format!(
                "must be greater than zero{}",
                if v.is_finite() { "" } else { " and finite" }
            ),
        ));
    }
    if dim == Dimension::PRESSURE && v < 1e3 && text.trim().parse::<f64>().is_ok() {
        eprintln!(
            "warning: --{what} {}: a bare number is read in pascals, so it is {}: give a unit, e.g. \"{} atm\" or \"{} bar\"",
            text.trim(),
            format_si(v, dim),
            text.trim(),
            text.trim()
        );
    }
    Ok(v)
}

/// `v` (SI, of dimension `d`, given as `--what text`) if it lies in `[lo, hi]`, else the
/// refusal with the range and `why`, `--what = text: must lie between lo and hi (why)` (a
/// reactor started at 1e30 K, 4000 K or 1e30 atm failed in the solver, exit 1, naming no
/// option).
fn within(
    what: &str,
    text: &str,
    v: f64,
    d: Dimension,
    (lo, hi): (f64, f64),
    why: &str,
) -> Result<f64, Failure> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else if lo <= 0.0 {
        // (a value at or below zero is refused before: only the upper bound is news)
        Err(bad(
            what,
            text,
            format!("must be at most {} ({why})", format_si(hi, d)),
        ))
    } else {
        Err(bad(
            what,
            text,
            format!(
                "must lie between {} and {} ({why})",
                format_si(lo, d),
                format_si(hi, d)
            ),
        ))
    }
}

/// An intake's temperatures \[K\]: as a scenario's ambient air (the air's gas data start at
/// 200 K; a fuel–air charge hotter than 1000 K autoignites in milliseconds).
const INTAKE_TEMPERATURE: (f64, f64) = (200.0, 1000.0);
/// Pressures of a reactor's start \[Pa\]: the ideal gas of the mechanisms, to 100 MPa.
const REACTOR_PRESSURE: (f64, f64) = (1e3, 100e6);

/// The relative tolerances a reactor integration accepts: from 1e-14, above the double's
/// rounding (1e-16 and below integrated for minutes without end), to 1e-3.
const RTOL_RANGE: (f64, f64) = (1e-14, 1e-3);
/// The absolute tolerances (on T and the mass fractions) a reactor integration accepts: to
/// 1e-6, since a fuel's mass fraction at ignition is ~1e-2 and its radicals' far less (an atol
/// of 1e-3 reported no ignition where the default finds one at 1.05 ms).
const ATOL_RANGE: (f64, f64) = (1e-30, 1e-6);

/// `--option v` if `v` lies in `range`, else the refusal naming it and the range
/// (`--rtol = 1e-30: must lie between 1e-14 and 1e-3`).
fn reactor_tolerance(option: &str, v: f64, (lo, hi): (f64, f64)) -> Result<f64, Failure> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(bad(
            option,
            format!("{v:e}"),
            format!("must lie between {lo:e} and {hi:e}"),
        ))
    }
}

/// A comma-separated list of quantities; bare numbers take `default_unit`.
/// `text`'s comma-separated items, refusing an empty one (`10000,,20000` or a trailing comma:
/// a value left out by mistake).
fn list_items<'a>(text: &'a str, what: &str) -> Result<Vec<&'a str>, Failure> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().all(|s| s.is_empty()) {
        return Err(Failure::input(format!("--{what} is empty")));
    }
    if let Some(k) = items.iter().position(|s| s.is_empty()) {
        return Err(bad(
            what,
            text,
            format!(
                "item {} is empty; give comma-separated values, e.g. --{what} {}",
                k + 1,
                items
                    .iter()
                    .filter(|s| !s.is_empty())
                    .copied()
                    .collect::<Vec<_>>()
                    .join(",")
            ),
        ));
    }
    Ok(items)
}

/// Refuse a value given twice in `--what` (within 1e-9 relative).
fn once_each(values: &[f64], what: &str, text: &str) -> Result<(), Failure> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted
        .windows(2)
        .any(|w| (w[1] - w[0]).abs() <= 1e-9 * w[1].abs())
    {
        return Err(bad(what, text, "a value is given twice; give each once"));
    }
    Ok(())
}

fn quantity_list(
    text: &str,
    dim: Dimension,
    default_unit: &str,
    what: &str,
) -> Result<Vec<f64>, Failure> {
    let mut out = Vec::new();
    for item in list_items(text, what)? {
        let s = if item.parse::<f64>().is_ok() {
            format!("{item} {default_unit}")
        } else {
            item.to_string()
        };
        out.push(quantity(&s, dim, what)?);
    }
    if out.is_empty() {
        return Err(Failure::input(format!("--{what} is empty")));
    }
    Ok(out)
}

fn number_list(text: &str, what: &str) -> Result<Vec<f64>, Failure> {
    let v: Result<Vec<f64>, _> = list_items(text, what)?
        .into_iter()
        .map(str::parse)
        .collect();
    match v {
        Ok(v) if !v.is_empty() => Ok(v),
        _ => Err(bad(what, text, "must be comma-separated numbers")),
    }
}

pub(crate) fn intake(
    l: &Loaded,
    oxidizer: &str,
    phi: f64,
    t: f64,
    p: f64,
) -> Result<GasState, Failure> {
    phi_in_range(phi, "phi", &phi.to_string())?;
    intake_state(l, oxidizer, phi, t, p)
}

/// Refuses an equivalence ratio `phi` outside (0, 10], naming the option `--what` and its
/// text as given (`--phis = 0.5,0`: an item of a list).
fn phi_in_range(phi: f64, what: &str, text: &str) -> Result<(), Failure> {
    // without fuel nothing can ignite; the upper bound is far beyond any engine's charge
    if !(phi > 0.0 && phi <= 10.0) {
        let rule = "the equivalence ratio: 0 is no fuel, so nothing ignites";
        // (an item of a list is named, as the list is echoed whole)
        let message = if what == "phi" {
            format!("must lie in (0, 10] ({rule})")
        } else {
            format!("each must lie in (0, 10] ({rule}), and {phi} does not")
        };
        return Err(bad(what, text, message));
    }
    Ok(())
}

/// The intake state of fuel and `oxidizer` at `phi`, `t` \[K\] and `p` \[Pa\] (`phi` checked by
/// the caller).
fn intake_state(l: &Loaded, oxidizer: &str, phi: f64, t: f64, p: f64) -> Result<GasState, Failure> {
    let x = mole_fractions_at_phi(&l.mech, &l.fuel, oxidizer, phi).map_err(Failure::input)?;
    Ok(GasState {
        temperature: t,
        pressure: p,
        mass_fractions: mass_fractions(&l.mech, &x),
    })
}

fn print_json(v: &serde_json::Value) -> Result<(), Failure> {
    println!("{}", serde_json::to_string_pretty(v).map_err(Failure::run)?);
    Ok(())
}

/// Run `ignition-delay`.
pub fn ignition_delay(a: IgnitionDelayArgs) -> Result<(), Failure> {
    let l = load(&a.mech)?;
    let t = quantity(&a.temperature, Dimension::TEMPERATURE, "temperature")?;
    let t = within(
        "temperature",
        &a.temperature,
        t,
        Dimension::TEMPERATURE,
        (200.0, 3000.0),
        "a mixture ignites from 600 K or so; from 3000 K it is burned already",
    )?;
    let p = quantity(&a.pressure, Dimension::PRESSURE, "pressure")?;
    // (a bare pressure below 1 kPa was warned of above, and is still taken)
    let p = within(
        "pressure",
        &a.pressure,
        p,
        Dimension::PRESSURE,
        (0.0, REACTOR_PRESSURE.1),
        "the mechanisms' gas is ideal",
    )?;
    let t_end = quantity(&a.end_time, Dimension::TIME, "end-time")?;
    if t_end < 1e-9 {
        return Err(bad(
            "end-time",
            &a.end_time,
            "must be at least 1 ns (the integration needs an interval)",
        ));
    }
    // (an ignition delay is milliseconds to seconds; 1e30 s integrated for hours)
    if t_end > 1e3 {
        return Err(bad(
            "end-time",
            &a.end_time,
            "must be at most 1000 s (ignition delays are milliseconds to seconds)",
        ));
    }
    reactor_tolerance("rtol", a.rtol, RTOL_RANGE)?;
    reactor_tolerance("atol", a.atol, ATOL_RANGE)?;
    let init = intake(&l, &a.mech.oxidizer, a.phi, t, p)?;
    let opts = ReactorOptions {
        t_end,
        rtol: a.rtol,
        atol: a.atol,
        ..ReactorOptions::default()
    };
    let kind = if a.constant_pressure {
        ReactorKind::ConstantPressure
    } else {
        ReactorKind::ConstantVolume
    };
    let d = ignition::ignition_delay_in(&l.kin, &kind, &init, &opts).map_err(input_or_run)?;
    let (delay, run) = (d.delay, d.run);
    // why there is no delay, and what to change: a run that ended during the rise (the
    // largest dT/dt its last step) or before it needs a later --end-time
    let no_ignition = d.no_ignition.map(|why| {
        let later = match why {
            ignition::NoIgnition::StillRising { .. }
            | ignition::NoIgnition::SmallRise {
                rising_at_end: true,
                ..
            } => "; raise --end-time",
            // (a two-stage fuel's first stage may be all of the rise so far)
            ignition::NoIgnition::SmallRise { .. } => "; a later --end-time may still find one",
        };
        // (every digit of the end time: rounded, 3.6105 ms read as 3.61 ms, which ignites)
        format!(
            "no ignition within --end-time {}: {why}{later}",
            freepiston_units::format_exact(t_end, Dimension::TIME)
        )
    });
    let reactor = if a.constant_pressure {
        "constant-pressure"
    } else {
        "constant-volume"
    };
    if a.json {
        return print_json(&serde_json::json!({
            "mechanism": l.file,
            "phase": l.mech.phase,
            "species": l.mech.n_species(),
            "reactions": l.mech.reactions.len(),
            "reactor": reactor,
            "fuel": l.fuel,
            "oxidizer": a.mech.oxidizer,
            "phi": a.phi,
            "temperature": t,
            "pressure": p,
            "end_time": t_end,
            "ignition_delay": delay,
            // (null where it ignited)
            "no_ignition": no_ignition,
            "final_temperature": run.final_state.temperature,
            "final_pressure": run.final_state.pressure,
            "max_dtdt": run.peak.dtdt,
            "wall_time": run.wall_time,
            "steps": run.steps,
            "lu": lu_kind(l.mech.n_species(), false),
            "rtol": a.rtol,
            "atol": a.atol,
            // each number's SI unit, as fit-ignition's and results_units.json name them
            "units": {
                "phi": "-", "temperature": "K", "pressure": "Pa", "end_time": "s",
                "ignition_delay": "s", "final_temperature": "K", "final_pressure": "Pa",
                "max_dtdt": "K/s", "wall_time": "s", "rtol": "-", "atol": "-",
            },
        }));
    }
    println!(
        "{} (phase {}, {} species, {} reactions, {} LU), {reactor}, {} in {} at phi = {}, {}, {}",
        l.file,
        l.mech.phase,
        l.mech.n_species(),
        l.mech.reactions.len(),
        lu_kind(l.mech.n_species(), false),
        l.fuel,
        a.mech.oxidizer,
        a.phi,
        format_si(t, Dimension::TEMPERATURE),
        format_si(p, Dimension::PRESSURE)
    );
    match (delay, &no_ignition) {
        (Some(d), _) => println!(
            "ignition delay (largest dT/dt): {:.6e} s = {:.4} ms",
            d,
            d * 1e3
        ),
        (None, why) => println!("{}", why.as_deref().unwrap_or("no ignition")),
    }
    println!(
        "final temperature at {t_end} s: {:.2} K, pressure {}",
        run.final_state.temperature,
        format_si(run.final_state.pressure, Dimension::PRESSURE)
    );
    println!(
        "wall time {:.2} ms, {} steps (rtol {:e}, atol {:e})",
        run.wall_time * 1e3,
        run.steps,
        a.rtol,
        a.atol
    );
    Ok(())
}

pub(crate) fn input_or_run(e: freepiston_kinetics::KineticsError) -> Failure {
    use freepiston_kinetics::KineticsError as K;
    /// A failing solver is the run's failure; the rest is the input's.
    fn solver(e: &K) -> bool {
        match e {
            K::Solver { .. } => true,
            K::AtSpeed { source, .. } => solver(source),
            _ => false,
        }
    }
    if solver(&e) {
        Failure::run(e)
    } else {
        Failure::input(e)
    }
}

struct Cycle {
    speeds_hz: Vec<f64>,
    p: f64,
    opts: ReactorOptions,
    out: PathBuf,
}

fn cycle(c: &CycleArgs, default_out: &str) -> Result<Cycle, Failure> {
    let speeds_hz = quantity_list(&c.speeds, Dimension::FREQUENCY, "rpm", "speeds")?;
    if speeds_hz.iter().any(|f| f.is_nan() || *f <= 0.0) {
        return Err(bad("speeds", &c.speeds, "must be greater than zero"));
    }
    // the speed studies' range (a speed of 1e-30 rpm integrated for minutes)
    use crate::hcci_analyses::{MAX_SPEED, MIN_SPEED};
    if let Some(k) = speeds_hz
        .iter()
        .position(|f| !(MIN_SPEED..=MAX_SPEED).contains(f))
    {
        // (the speed as typed: the items are the speeds, in order; a bare one is rpm)
        let item = c
            .speeds
            .split(',')
            .map(str::trim)
            .nth(k)
            .unwrap_or_default();
        let unit = if item.parse::<f64>().is_ok() {
            " rpm"
        } else {
            ""
        };
        return Err(bad(
            "speeds",
            &c.speeds,
            format!("must each lie between 100 rpm and 500000 rpm ({item}{unit} does not)"),
        ));
    }
    let p = quantity(&c.intake_pressure, Dimension::PRESSURE, "intake-pressure")?;
    let p = within(
        "intake-pressure",
        &c.intake_pressure,
        p,
        Dimension::PRESSURE,
        REACTOR_PRESSURE,
        "an intake from 1 kPa, compressed as an ideal gas to at most 100 MPa",
    )?;
    // (each refused by its own option, NaN too)
    let ratio = |r: f64| format_si(r, Dimension::DIMENSIONLESS);
    if c.r_min.is_nan() || c.r_min <= 1.0 {
        return Err(bad("r-min", ratio(c.r_min), "must be greater than 1"));
    }
    if c.r_max.is_nan() || c.r_max <= c.r_min {
        return Err(bad(
            "r-max",
            ratio(c.r_max),
            format!("must be above --r-min ({})", ratio(c.r_min)),
        ));
    }
    if c.tolerance.is_nan() || c.tolerance <= 0.0 {
        return Err(bad("tolerance", c.tolerance, "must be greater than zero"));
    }
    // a compression ratio above 100 is no engine's (the speed studies take the same cap)
    if c.r_max > 100.0 {
        return Err(bad(
            "r-max",
            ratio(c.r_max),
            "must be at most 100 (no engine compresses further)",
        ));
    }
    // a bisection tolerance as wide as the range returns an end of the range as the answer
    let widest = 0.1 * (c.r_max - c.r_min);
    if c.tolerance > widest.min(1.0) {
        return Err(bad(
            "tolerance",
            c.tolerance,
            format!(
                "must be at most {} (a tenth of --r-min … --r-max, and at most 1; the default is 0.05): a wider bisection returns an end of the range, not the ratio needed",
                widest.min(1.0)
            ),
        ));
    }
    // a speed given twice is computed twice and adds nothing (to a fit it would only make a
    // degenerate fit look exact)
    once_each(&speeds_hz, "speeds", &c.speeds)?;
    reactor_tolerance("rtol", c.rtol, RTOL_RANGE)?;
    Ok(Cycle {
        speeds_hz,
        p,
        opts: ReactorOptions {
            rtol: c.rtol,
            atol: 1e-12,
            ..ReactorOptions::default()
        },
        out: c.out.clone().unwrap_or_else(|| PathBuf::from(default_out)),
    })
}

fn write_outputs(dir: &Path) -> Result<(), Failure> {
    crate::out_folder(dir)
}

fn ratio_or_nan(n: &NeededRatio) -> f64 {
    n.value().unwrap_or(f64::NAN)
}

/// A speed study's points (`None` where a speed failed) and each speed's failure message.
type Kept<P> = (Vec<Option<P>>, Vec<Option<String>>);

/// The points of a speed study that were computed, `None` where a speed failed, with each
/// failure's message (also printed as a warning naming its speed). If every speed failed, the
/// first speed's error is the command's.
fn kept_speeds<P>(
    speeds_hz: &[f64],
    results: Vec<Result<P, freepiston_kinetics::KineticsError>>,
) -> Result<Kept<P>, Failure> {
    if results.iter().all(Result::is_err) {
        if let Some(Err(e)) = results.into_iter().next() {
            return Err(input_or_run(e));
        }
        return Err(Failure::input("--speeds is empty"));
    }
    let mut points = Vec::with_capacity(results.len());
    let mut failures = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(p) => {
                points.push(Some(p));
                failures.push(None);
            }
            Err(e) => {
                eprintln!("warning: {e}; the speed's row is left empty (the others are kept)");
                points.push(None);
                failures.push(Some(e.to_string()));
            }
        }
    }
    debug_assert_eq!(points.len(), speeds_hz.len());
    Ok((points, failures))
}

/// Run `ignition-curve`.
pub fn ignition_curve(a: IgnitionCurveArgs) -> Result<(), Failure> {
    let l = load(&a.mech)?;
    let c = cycle(&a.cycle, "ignition-curve")?;
    let t = quantity(
        &a.intake_temperature,
        Dimension::TEMPERATURE,
        "intake-temperature",
    )?;
    let t = within(
        "intake-temperature",
        &a.intake_temperature,
        t,
        Dimension::TEMPERATURE,
        INTAKE_TEMPERATURE,
        "as a scenario's ambient air",
    )?;
    let init = intake(&l, &a.mech.oxidizer, a.phi, t, c.p)?;
    let start = std::time::Instant::now();
    let progress = Progress::new(a.cycle.quiet, c.speeds_hz.len(), "ignition-curve", &l);
    let results = ignition::ignition_curve(
        &l.kin,
        &init,
        &c.speeds_hz,
        (a.cycle.r_min, a.cycle.r_max),
        a.cycle.tolerance,
        &c.opts,
        &|f| progress.point(f, ""),
    );
    let wall = start.elapsed().as_secs_f64();
    let (curve, failures) = kept_speeds(&c.speeds_hz, results)?;
    write_outputs(&c.out)?;
    let rpm: Vec<f64> = c.speeds_hz.iter().map(|f| f * 60.0).collect();
    let r: Vec<f64> = curve
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| ratio_or_nan(&p.needed)))
        .collect();
    let tign: Vec<f64> = curve
        .iter()
        .map(|p| {
            p.and_then(|p| p.ignition_time)
                .map_or(f64::NAN, |t| t * 1e3)
        })
        .collect();
    let deg: Vec<f64> = curve
        .iter()
        .map(|p| {
            p.and_then(|p| Some(p.ignition_time? * p.frequency * 360.0 - 180.0))
                .unwrap_or(f64::NAN)
        })
        .collect();
    let mut table = Table::new();
    table
        .push("speed [rpm]", rpm.clone())
        .and_then(|t| t.push("compression_ratio_needed [-]", r.clone()))
        // the time from BDC, where the cycle (and the charge at the intake state) starts
        .and_then(|t| t.push("ignition_time_after_bdc [ms]", tign.clone()))
        .and_then(|t| t.push("ignition_after_tdc [deg]", deg.clone()))
        // 1 where the speed's computation failed (its other cells are empty; the terminal
        // gave the error)
        .and_then(|t| {
            t.push(
                "failed [0/1]",
                failures
                    .iter()
                    .map(|f| f64::from(u8::from(f.is_some())))
                    .collect(),
            )
        })
        .map_err(Failure::run)?;
    let csv = c.out.join("ignition_curve.csv");
    table.write_csv(&csv).map_err(Failure::run)?;
    // the fuel as a reader names it ("c12h26:1" typed, "c12h26" shown), the state in words
    let fuel = l.fuel.strip_suffix(":1").unwrap_or(&l.fuel);
    let label = format!(
        "{fuel}, φ = {}, intake {} K at {}",
        a.phi,
        t,
        format_si(c.p, Dimension::PRESSURE)
    );
    let (px, py): (Vec<f64>, Vec<f64>) = rpm
        .iter()
        .zip(&r)
        .filter(|(_, r)| r.is_finite())
        .map(|(a, b)| (*a, *b))
        .unzip();
    let fig = Figure::new(format!(
        "Compression ratio needed to ignite: {}, phase {}",
        l.file, l.mech.phase
    ))
    .with_panel(
        Panel::new("", "engine speed [rpm]", "compression ratio needed [-]")
            .with_series(Series::new(label, px, py)),
    );
    let stem = c.out.join("ignition_curve");
    // no speed ignited within the bracket: the table says so per speed; a plot of nothing is
    // left out, with what to change
    let plotted = !fig.panels[0].series[0].x.is_empty();
    if plotted {
        write_figure(&fig, &stem).map_err(Failure::run)?;
    } else {
        eprintln!(
            "warning: no speed ignites within --r-min {} … --r-max {}: no plot written; widen the range (raise --r-max)",
            a.cycle.r_min, a.cycle.r_max
        );
    }
    if a.cycle.json {
        let points: Vec<serde_json::Value> = curve
            .iter()
            .zip(&failures)
            .zip(&c.speeds_hz)
            .map(|((p, failure), f)| match p {
                Some(p) => serde_json::json!({
                    "speed_rpm": p.frequency * 60.0,
                    "compression_ratio_needed": p.needed.value(),
                    "below_range": matches!(p.needed, NeededRatio::BelowRange(_)),
                    "above_range": matches!(p.needed, NeededRatio::AboveRange(_)),
                    "ignition_time": p.ignition_time,
                }),
                None => serde_json::json!({
                    "speed_rpm": f * 60.0,
                    "compression_ratio_needed": null,
                    "below_range": null,
                    "above_range": null,
                    "ignition_time": null,
                    "failure": failure,
                }),
            })
            .collect();
        return print_json(&serde_json::json!({
            "mechanism": l.file, "phase": l.mech.phase, "fuel": l.fuel, "phi": a.phi,
            "intake_temperature": t, "intake_pressure": c.p, "tolerance": a.cycle.tolerance,
            "points": points, "wall_time": wall, "csv": csv,
            "plot": plotted.then(|| stem.with_extension("png")),
            "units": {
                "phi": "-", "intake_temperature": "K", "intake_pressure": "Pa", "tolerance": "-",
                "points.speed_rpm": "rpm", "points.compression_ratio_needed": "-",
                "points.ignition_time": "s", "wall_time": "s",
            },
        }));
    }
    println!(
        "{} (phase {}), {} at phi = {}, intake {t} K and {} Pa at BDC; bisection on r to ±{}",
        l.file, l.mech.phase, l.fuel, a.phi, c.p, a.cycle.tolerance
    );
    println!(
        "{:>10}  {:>10}  {:>14}  {:>12}",
        "speed rpm", "r needed", "ignition [ms]", "deg aTDC"
    );
    for (i, p) in curve.iter().enumerate() {
        let rs = match p.map(|p| p.needed) {
            Some(NeededRatio::Found(r)) => format!("{r:.2}"),
            Some(NeededRatio::BelowRange(r)) => format!("<{r}"),
            Some(NeededRatio::AboveRange(r)) => format!(">{r}"),
            None => "failed".into(),
        };
        // (no ignition within the bracket: no time, shown as a dash)
        let or_dash = |v: f64, digits: usize| {
            if v.is_finite() {
                format!("{v:.digits$}")
            } else {
                "–".into()
            }
        };
        println!(
            "{:>10.0}  {:>10}  {:>14}  {:>12}",
            rpm[i],
            rs,
            or_dash(tign[i], 4),
            or_dash(deg[i], 1)
        );
    }
    if plotted {
        println!(
            "wrote {}, {}.png/.svg ({:.1} s)",
            csv.display(),
            stem.display(),
            wall
        );
    } else {
        println!("wrote {} ({wall:.1} s)", csv.display());
    }
    Ok(())
}

/// Run `fit-ignition`.
pub fn fit_ignition(a: FitIgnitionArgs) -> Result<(), Failure> {
    let l = load(&a.mech)?;
    let c = cycle(&a.cycle, "ignition-fit")?;
    // the fit needs ignition at two speeds at least, and a speed given twice adds no
    // information (it would only make a degenerate fit look exact): checked before the
    // kinetics run
    if c.speeds_hz.len() < 2 {
        return Err(bad(
            "speeds",
            &a.cycle.speeds,
            "must list at least two speeds (the fit's timing targets span the speed range), e.g. --speeds 10000,20000,30000",
        ));
    }
    let phis = number_list(&a.phis, "phis")?;
    once_each(&phis, "phis", &a.phis)?;
    for &phi in &phis {
        phi_in_range(phi, "phis", &a.phis)?;
    }
    let temps = quantity_list(
        &a.intake_temperatures,
        Dimension::TEMPERATURE,
        "K",
        "intake-temperatures",
    )?;
    once_each(&temps, "intake-temperatures", &a.intake_temperatures)?;
    for &t in &temps {
        within(
            "intake-temperatures",
            &a.intake_temperatures,
            t,
            Dimension::TEMPERATURE,
            INTAKE_TEMPERATURE,
            "each, as a scenario's ambient air",
        )?;
    }
    // the fuel's species as ignition-delay reads them (an unknown name is answered with the
    // mechanism's nearest names; a bare name is one mole of it)
    let fuel_idx = fuel_species(&l.mech, &l.fuel)?;
    let o2 = l
        .mech
        .species_index("O2")
        .or_else(|| l.mech.species.index("O2"))
        .ok_or_else(|| Failure::input("the mechanism has no O2"))?;
    // every intake state is formed before any kinetics run or progress line
    let mut charges = Vec::new();
    let mut states = Vec::new();
    let mut inits = Vec::new();
    for &phi in &phis {
        for &t in &temps {
            let init = intake_state(&l, &a.mech.oxidizer, phi, t, c.p)?;
            charges.push(Charge::new(
                &l.kin,
                &init,
                &fuel_idx,
                o2,
                1.0 / (a.cycle.r_max * 1.5),
            ));
            states.push((phi, t));
            inits.push(init);
        }
    }
    let start = std::time::Instant::now();
    let progress = Progress::new(
        a.cycle.quiet,
        c.speeds_hz.len() * phis.len() * temps.len(),
        "fit-ignition: kinetics targets",
        &l,
    );
    let mut targets: Vec<FitTarget> = Vec::new();
    // per intake state, the speeds [Hz] whose bracket holds no needed ratio: the charge
    // ignites already at --r-min, or not at --r-max
    let mut below: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut above: Vec<(usize, Vec<f64>)> = Vec::new();
    for (k, init) in inits.iter().enumerate() {
        let (phi, t) = states[k];
        let per_speed = ignition_integral::kinetics_targets_per_speed(
            &l.kin,
            init,
            k,
            &c.speeds_hz,
            (a.cycle.r_min, a.cycle.r_max),
            a.cycle.tolerance,
            &c.opts,
            &|f| progress.point(f, &format!(", φ {phi}, {t} K")),
        )
        .map_err(input_or_run)?;
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for sp in per_speed {
            match sp.needed {
                NeededRatio::BelowRange(_) => lo.push(sp.frequency),
                NeededRatio::AboveRange(_) => hi.push(sp.frequency),
                NeededRatio::Found(_) => {}
            }
            targets.extend(sp.targets);
        }
        if !lo.is_empty() {
            below.push((k, lo));
        }
        if !hi.is_empty() {
            above.push((k, hi));
        }
    }
    let left_out = range_misses(&below, &above, &states, a.cycle.r_min, a.cycle.r_max);
    let threshold_targets = targets.iter().filter(|t| t.ignition_time.is_none()).count();
    if threshold_targets < 2 {
        let message = format!(
            "{threshold_targets} of {} point(s) have a needed compression ratio within --r-min {} … --r-max {}, and a fit needs two: {}",
            c.speeds_hz.len() * states.len(),
            a.cycle.r_min,
            a.cycle.r_max,
            left_out.join("; ")
        );
        // the range is the user's to change, unless it is at its widest already (--r-max at
        // its cap of 100) and the charge still does not ignite: then the mixture is the cause
        let capped = below.is_empty() && a.cycle.r_max >= 100.0;
        return Err(if capped {
            Failure::run(message)
        } else {
            Failure::input(message)
        });
    }
    let kin_wall = start.elapsed().as_secs_f64();
    if !a.cycle.quiet {
        eprintln!(
            "fit-ignition: fitting C1, C2, n, a, b to {} target(s) (Nelder–Mead) ...",
            targets.len()
        );
    }
    let start_c = IgnitionIntegralCoefficients::westbrook_dryer_decane();
    let mut spinner = FitSpinner::new(a.cycle.quiet);
    let (coef, rep) =
        ignition_integral::fit_with_progress(&start_c, &charges, &targets, &mut |p| {
            spinner.update(p)
        });
    spinner.finish(&rep);
    // on stderr (unless --quiet), in the JSON and as comments of the written block
    let warnings = fit_warnings(&coef, &targets, &states, &left_out);
    if !a.cycle.quiet {
        for w in &warnings {
            eprintln!("warning: {w}");
        }
    }
    write_outputs(&c.out)?;

    // targets and model side by side
    let mut rows: Vec<[f64; 8]> = Vec::new();
    for tg in &targets {
        let (phi, t) = states[tg.charge];
        let ch = &charges[tg.charge];
        let (model_r, model_t) = match tg.ignition_time {
            None => (
                ignition_integral::model_needed_ratio(&coef, ch, tg.frequency).unwrap_or(f64::NAN),
                f64::NAN,
            ),
            Some(_) => (
                f64::NAN,
                ignition_integral::cycle_integral(&coef, ch, tg.frequency, tg.compression_ratio)
                    .1
                    .map_or(f64::NAN, |x| x * 1e3),
            ),
        };
        rows.push([
            tg.frequency * 60.0,
            phi,
            t,
            f64::from(u8::from(tg.ignition_time.is_some())),
            tg.compression_ratio,
            tg.ignition_time.map_or(f64::NAN, |x| x * 1e3),
            model_r,
            model_t,
        ]);
    }
    let col = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<f64>>();
    let mut table = Table::new();
    table
        .push("speed [rpm]", col(0))
        .and_then(|t| t.push("phi [-]", col(1)))
        .and_then(|t| t.push("intake_temperature [K]", col(2)))
        // the row's kind: 0 a threshold target (the compression ratio is the one the kinetics
        // need, the model's needed ratio beside it), 1 a timing target (the kinetics' ignition
        // time at that ratio, the model's beside it)
        .and_then(|t| t.push("timing_target [0/1]", col(3)))
        .and_then(|t| t.push("compression_ratio [-]", col(4)))
        // times from BDC, where the cycle starts
        .and_then(|t| t.push("kinetics_ignition_time_after_bdc [ms]", col(5)))
        .and_then(|t| t.push("model_compression_ratio_needed [-]", col(6)))
        .and_then(|t| t.push("model_ignition_time_after_bdc [ms]", col(7)))
        .map_err(Failure::run)?;
    let csv = c.out.join("fit_targets.csv");
    table.write_csv(&csv).map_err(Failure::run)?;

    // plot: needed ratio vs speed, kinetics (points) and model (lines), per intake state
    let mut panel = Panel::new("", "engine speed [rpm]", "compression ratio needed [-]");
    for (k, (phi, t)) in states.iter().enumerate() {
        let th: Vec<&FitTarget> = targets
            .iter()
            .filter(|x| x.charge == k && x.ignition_time.is_none())
            .collect();
        if th.is_empty() {
            continue;
        }
        let x: Vec<f64> = th.iter().map(|x| x.frequency * 60.0).collect();
        let y: Vec<f64> = th.iter().map(|x| x.compression_ratio).collect();
        // the kinetics points and their fit in one colour per intake state
        panel = panel.with_series(
            Series::points(format!("kinetics φ={phi} {t} K"), x.clone(), y).with_color(k),
        );
        let ym: Vec<f64> = th
            .iter()
            .map(|x| {
                ignition_integral::model_needed_ratio(&coef, &charges[k], x.frequency)
                    .unwrap_or(f64::NAN)
            })
            .collect();
        panel = panel.with_series(Series::new(format!("fit φ={phi} {t} K"), x, ym).with_color(k));
    }
    let stem = c.out.join("ignition_fit");
    write_figure(
        &Figure::new(format!(
            "Ignition integral fitted to {} ({})",
            l.file, l.mech.phase
        ))
        .with_panel(panel),
        &stem,
    )
    .map_err(Failure::run)?;

    let speeds_rpm: Vec<String> = c
        .speeds_hz
        .iter()
        .map(|f| format!("{:.0}", f * 60.0))
        .collect();
    let source = format!(
        "fit-ignition, {} phase {}, fuel {}, oxidizer {}, phi {:?}, intake {:?} K at {} Pa, {} rpm; rms error in needed compression ratio {:.2} % (max {:.2} %), rms error in ignition time {:.3} ms ({:.1} deg) over {} timing targets",
        l.file, l.mech.phase, l.fuel, a.mech.oxidizer, phis, temps, c.p, speeds_rpm.join("/"),
        rep.rms_ratio_error * 100.0, rep.max_ratio_error * 100.0, rep.rms_time_error * 1e3, rep.rms_time_error_deg, rep.timing_targets
    );
    let toml = format!(
        "[combustion.ignition]\nmodel = \"arrhenius-integral\"\nc1 = {:e}\nc2 = {:.1}\nn = {:.4}\na = {:.4}\nb = {:.4}\nthreshold = {:.1}\nsource = \"{}\"\n",
        coef.c1, coef.c2, coef.n, coef.a, coef.b, coef.threshold, source.replace('"', "'")
    ) + &warnings
        .iter()
        .map(|w| format!("# warning: {w}\n"))
        .collect::<String>();
    let toml_path = c.out.join("ignition_fit.toml");
    std::fs::write(&toml_path, &toml)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", toml_path.display())))?;
    let usage = format!(
        "to use it, paste the [combustion.ignition] block into a scenario's TOML (in place of its own), or pass --ignition {} to `freepiston analyze operating-range` or `freepiston design hcci`",
        toml_path.display()
    );
    if a.cycle.json {
        return print_json(&serde_json::json!({
            "coefficients": coef, "report": rep, "source": source, "toml": toml_path, "csv": csv,
            "plot": stem.with_extension("png"), "kinetics_wall_time": kin_wall,
            "warnings": warnings, "usage": usage, "units": fit_json_units(),
        }));
    }
    print!("{toml}");
    println!(
        "# {} threshold targets, {} timing targets; kinetics {:.1} s; wrote {}, {}, {}.png/.svg",
        rep.threshold_targets,
        rep.timing_targets,
        kin_wall,
        toml_path.display(),
        csv.display(),
        stem.display()
    );
    println!("# {usage}");
    Ok(())
}

/// The SI unit of each number of `fit-ignition --json` (by its key, `report.rms_time_error`
/// for a key of an object), as `results_units.json` names them: `-` for a dimensionless one;
/// the ratio errors are fractions (0.048 is 4.8 %).
fn fit_json_units() -> serde_json::Value {
    serde_json::json!({
        "coefficients.c1": "(mol/m^3)^(1-a-b) K^-n / s",
        "coefficients.c2": "K",
        "coefficients.n": "-",
        "coefficients.a": "-",
        "coefficients.b": "-",
        "coefficients.threshold": "mol/m^3",
        "report.rms_ratio_error": "-",
        "report.max_ratio_error": "-",
        "report.rms_time_error": "s",
        "report.rms_time_error_deg": "deg",
        "report.threshold_targets": "-",
        "report.timing_targets": "-",
        "report.objective": "-",
        "kinetics_wall_time": "s",
    })
}

/// What the speeds without a needed ratio in the bracket mean, one item per intake state and
/// end of the bracket: `at φ 0.5, 400 K, 10000, 20000 rpm ignite already at --r-min 40 (lower
/// --r-min)`, `… do not ignite by --r-max 60 (raise --r-max)`. `below` and `above` hold, per
/// intake state (an index into `states`, its (φ, K)), the speeds \[Hz\] of each kind.
fn range_misses(
    below: &[(usize, Vec<f64>)],
    above: &[(usize, Vec<f64>)],
    states: &[(f64, f64)],
    r_min: f64,
    r_max: f64,
) -> Vec<String> {
    let rpm = |fs: &[f64]| {
        fs.iter()
            .map(|f| format!("{:.0}", f * 60.0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = Vec::new();
    for (k, (phi, t)) in states.iter().enumerate() {
        if let Some((_, fs)) = below.iter().find(|(i, _)| *i == k) {
            out.push(format!(
                "at φ {phi}, {t} K, {} rpm ignite already at --r-min {r_min} (lower --r-min)",
                rpm(fs)
            ));
        }
        if let Some((_, fs)) = above.iter().find(|(i, _)| *i == k) {
            let what_to_do = if r_max >= 100.0 {
                "--r-max is at its highest, 100: the charge does not ignite in a cycle at these speeds"
            } else {
                "raise --r-max, at most 100"
            };
            out.push(format!(
                "at φ {phi}, {t} K, {} rpm do not ignite by --r-max {r_max} ({what_to_do})",
                rpm(fs)
            ));
        }
    }
    out
}

/// `fit-ignition`'s warnings on the fit `c` to `targets` (of the intake states `states`, each
/// (φ, K)): the speeds left out (`left_out`, from [`range_misses`]), coefficients at a bound of
/// the fit, fewer than two targets per fitted coefficient, and the exponents a single
/// equivalence ratio or a single intake temperature leaves undetermined.
fn fit_warnings(
    c: &IgnitionIntegralCoefficients,
    targets: &[FitTarget],
    states: &[(f64, f64)],
    left_out: &[String],
) -> Vec<String> {
    let mut w: Vec<String> = left_out
        .iter()
        .map(|m| format!("left out of the fit: {m}"))
        .collect();
    w.extend(
        ignition_integral::at_bounds(c)
            .iter()
            .map(ToString::to_string),
    );
    let k = ignition_integral::FITTED_COEFFICIENTS;
    if targets.len() < 2 * k {
        w.push(format!(
            "{} coefficients fitted to {} targets, fewer than two per coefficient: the fit is under-constrained, and its errors on these targets say little about other conditions (give more speeds, intake temperatures or equivalence ratios)",
            k,
            targets.len()
        ));
    }
    // the intake states that have targets
    let fitted: Vec<(f64, f64)> = (0..states.len())
        .filter(|&i| targets.iter().any(|t| t.charge == i))
        .map(|i| states[i])
        .collect();
    let distinct = |v: Vec<f64>| {
        let mut v = v;
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let phis = distinct(fitted.iter().map(|s| s.0).collect());
    let temps = distinct(fitted.iter().map(|s| s.1).collect());
    if let [phi] = phis[..] {
        w.push(format!(
            "a single equivalence ratio (φ {phi}): the fuel-to-O₂ ratio is the same in every target, so a and b are not determined separately; only a + b is, and their split trades off with c1 (give several --phis)"
        ));
    }
    if let [t] = temps[..] {
        w.push(format!(
            "a single intake temperature ({t} K) at the one intake pressure: along the charge's isentrope the concentrations rise as a power of the temperature, so n and a + b trade off and are not determined separately (give several --intake-temperatures)"
        ));
    }
    w
}

/// The mechanism's species of a fuel composition (`c12h26:1`, `CH4:0.5, C2H6:0.5`), each once
/// and ascending: one species given twice, by its name and an alias (`n-dodecane:0.5,
/// c12h26:0.5`), would have the ignition integral's `[fuel]` count its concentration twice.
fn fuel_species(mech: &Mechanism, spec: &str) -> Result<Vec<usize>, Failure> {
    Ok(
        freepiston_kinetics::mixture::species_amounts(mech, spec, "fuel")
            .map_err(Failure::input)?
            .into_iter()
            .map(|(k, _)| k)
            .collect::<std::collections::BTreeSet<usize>>()
            .into_iter()
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fuel species named twice, by its name and an alias (the same name twice is refused
    /// already), counts once in the ignition integral's `[fuel]`.
    #[test]
    fn a_fuel_species_named_twice_is_one_species() {
        let m = Mechanism::from_yaml(builtin::N_DODECANE_REITZ, Some("nDodecane_IG")).unwrap();
        let once = fuel_species(&m, "c12h26:1").unwrap();
        assert_eq!(once.len(), 1);
        assert_eq!(
            fuel_species(&m, "n-dodecane:0.5, c12h26:0.5").unwrap(),
            once
        );
    }

    /// The spinner shows the iteration, which run of the simplex (after the first) and the best
    /// error so far (it showed the time alone: the fit reported nothing).
    #[test]
    fn the_fit_spinner_shows_the_iteration_and_the_best_error() {
        let p = |iteration, restart, best_objective: f64| ignition_integral::FitProgress {
            iteration,
            restart,
            best_objective,
            best_rms: (best_objective / 63.0).sqrt(),
        };
        assert_eq!(
            fit_progress_message(&p(412, 0, 232.0)),
            "Nelder–Mead iteration 412, best objective 2.3200e2 (weighted rms error 1.919)"
        );
        assert_eq!(
            fit_progress_message(&p(3012, 1, 230.5)),
            "Nelder–Mead iteration 3012 (restart 1), best objective 2.3050e2 (weighted rms error 1.913)"
        );
    }
}
