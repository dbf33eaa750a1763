//! `freepiston design hcci`: Tian, Kittelson & Durfee's design procedure for the miniature HCCI
//! free-piston engine compressor, done by the simulator.
//!
//! The paper's procedure ("Choosing parameters"): choose a rebound spring so that HCCI
//! combustion occurs from the rebound energy of the spring; choose the piston mass to match the
//! target speed; choose the compressor bore so that the compressor absorbs part of the
//! combustion energy and the piston ends where scavenging can occur, with enough energy left in
//! the spring for the next compression. Those are three coupled conditions on a free piston
//! whose frequency and stroke are emergent, so here they are solved together on the full engine
//! model: maximise an efficiency (default Tian's overall efficiency) over the spring constant,
//! the moving mass and the compressor bore, subject to
//!
//! * a converged limit cycle (`converged ≥ 1`): HCCI ignites every cycle from the rebound and
//!   the cycle repeats;
//! * the target frequency within `--frequency-tolerance`;
//! * bottom dead centre past the transfer port's edge (scavenging) and short of the end stop;
//! * top dead centre clear of the head.
//!
//! The search is the project's Nelder–Mead (argmin) optimiser with exact penalties
//! (`freepiston_sweep::optimize`), over a box centred on a first guess: the base design scaled
//! to the bore (forces, masses and volumes with the piston area, port widths with the bore),
//! with the spring then scaled by `f_target/f_base` and the mass by `f_base/f_target`
//! (`f ∝ √(k/m)`).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use freepiston::evaluate::set_field;
use freepiston::scenario::HcciScenario;
use freepiston::Scenario;
use freepiston_sweep::toml;
use freepiston_units::{parse_as, Dimension};

use crate::hcci_analyses::bad;
use crate::Failure;

/// A dimensionless option: a fraction or a percentage (`"0.01"`, `"1%"`), as the other
/// efficiency and tolerance options take it.
fn fraction(text: &str) -> Result<f64, String> {
    parse_as(text, Dimension::DIMENSIONLESS).map_err(|e| e.to_string())
}

/// Design procedures.
#[derive(Subcommand, Debug)]
pub enum Design {
    /// Tian et al.'s procedure: spring, piston mass and compressor bore for a bore, a target
    /// frequency, a fuel and a delivery pressure; writes the design and its converged run.
    Hcci(HcciDesignArgs),
}

/// Arguments of `design hcci`.
#[derive(Args, Debug)]
pub struct HcciDesignArgs {
    /// The base design (an HCCI scenario file); default: the `tian2009` preset. Everything the
    /// design does not choose (ports, reed, leakage, fuelling, preload …) comes from it.
    pub file: Option<PathBuf>,
    /// Engine bore.
    #[arg(long, default_value = "7 mm", allow_hyphen_values = true)]
    pub bore: String,
    /// Target frequency (one cycle per revolution: 300 Hz = 18 000 rpm).
    #[arg(long, default_value = "300 Hz", allow_hyphen_values = true)]
    pub frequency: String,
    /// Allowed relative frequency error, 0.0001 to 0.2: a fraction or a percentage ("0.01",
    /// "1%").
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true, value_parser = fraction)]
    pub frequency_tolerance: f64,
    /// Fuel: `n-dodecane` (stands in for kerosene-based model diesel fuel) or `n-heptane`.
    #[arg(long, default_value = "n-dodecane")]
    pub fuel: String,
    /// A TOML file with a `[combustion.ignition]` block (as `fit-ignition` writes it) for the
    /// fuel; required for n-heptane (no heptane mechanism ships with freepiston).
    #[arg(long, value_name = "FILE")]
    pub ignition: Option<PathBuf>,
    /// Delivery (reservoir) pressure; the compressor's starting charge is set to it too.
    #[arg(long, default_value = "400 kPa", allow_hyphen_values = true)]
    pub delivery_pressure: String,
    /// The summary metric to maximise.
    #[arg(long, default_value = "overall_efficiency.tian", value_name = "KEY")]
    pub objective: String,
    /// Most engine simulations (each 0.05–0.3 s).
    #[arg(long, default_value_t = 150, value_parser = crate::count)]
    pub max_evals: usize,
    /// Output folder: base.toml (the scaled start), history.csv, optimum.toml (the design),
    /// optimum.json, optimum/ (its converged run: summary.json, plots).
    #[arg(long)]
    pub out: PathBuf,
    /// Print only errors.
    #[arg(long)]
    pub quiet: bool,
}

/// Run a design command.
pub fn run(d: Design) -> Result<(), Failure> {
    match d {
        Design::Hcci(a) => hcci(a),
    }
}

/// The fields the design chooses (the optimiser's variables).
const VARIABLES: [&str; 3] = ["spring.stiffness", "piston.mass", "compressor.bore"];

/// Options of `design hcci` that cannot work, refused before anything is run or written.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// Too few evaluations for the Nelder–Mead simplex.
    #[error(
        "--max-evals = {given}: must be {least} or more (Nelder–Mead over the {variables} design \
         variables needs a simplex of {simplex} points plus one step)"
    )]
    MaxEvals {
        /// `--max-evals` as given.
        given: usize,
        /// The least allowed: variables + 2.
        least: usize,
        /// The number of design variables.
        variables: usize,
        /// The simplex's points: variables + 1.
        simplex: usize,
    },
    /// An objective that is not a metric of the HCCI summary.
    #[error("--objective = {key}: not a summary metric of the HCCI engine{}; allowed: {allowed}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    Objective {
        /// The key as given.
        key: String,
        /// The nearest allowed key, if one is close.
        suggestion: Option<String>,
        /// The allowed keys, comma-separated.
        allowed: String,
    },
}

impl From<DesignError> for Failure {
    fn from(e: DesignError) -> Self {
        Failure::input(e)
    }
}

/// The least `--max-evals`: the optimiser (`freepiston_sweep::optimize`) needs `n + 2`
/// evaluations for `n` variables.
fn check_max_evals(given: usize) -> Result<(), DesignError> {
    let variables = VARIABLES.len();
    if given < variables + 2 {
        return Err(DesignError::MaxEvals {
            given,
            least: variables + 2,
            variables,
            simplex: variables + 1,
        });
    }
    Ok(())
}

/// The numeric keys of the HCCI summary (nested ones joined by `.`), as `optimize` and
/// `summary.json` name them.
fn summary_keys() -> Vec<String> {
    freepiston::evaluate::hcci_metric_names()
        .into_iter()
        .collect()
}

/// The objective must be a summary metric (else the search would fail after its start
/// design was written).
fn check_objective(key: &str) -> Result<(), DesignError> {
    let keys = summary_keys();
    if keys.iter().any(|k| k == key) {
        Ok(())
    } else {
        Err(DesignError::Objective {
            key: key.to_string(),
            // the nearest spelling, or a key the text begins (`overall_eff`)
            suggestion: freepiston::scenario::nearest(key, keys.iter().map(String::as_str))
                .or_else(|| keys.iter().find(|k| k.starts_with(key)).cloned()),
            allowed: keys.join(", "),
        })
    }
}

/// A quantity option in SI units, refused with the parser's message
/// (`--bore = abc: "abc" does not start with a number …`).
fn quantity(option: &str, text: &str, dim: Dimension) -> Result<f64, Failure> {
    parse_as(text, dim).map_err(|e| bad(option, text, e.to_string()))
}

/// `v` (SI) if it lies in `[lo, hi]`; otherwise the refusal of `--option = given` (the text
/// typed, or the value where the text is not at hand), with the limits in `unit` (`k` of it
/// per SI unit) and `note` after them: `--bore = 7 m: must lie between 2 mm and 30 mm`.
fn within(
    option: &str,
    given: &str,
    v: f64,
    (lo, hi): (f64, f64),
    (unit, k): (&str, f64),
    note: &str,
) -> Result<f64, Failure> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        Err(bad(
            option,
            given,
            format!("must lie between {}{u} and {}{u}{note}", lo * k, hi * k),
        ))
    }
}

/// A quantity option that must lie in `range` (SI), refused in `unit` (`k` of it per SI
/// unit), with the hint for a bare number read in SI units, its example in `example`
/// ([`crate::hcci_analyses::bare_number_note`]).
fn quantity_within(
    option: &str,
    text: &str,
    dim: Dimension,
    range: (f64, f64),
    (unit, k): (&str, f64),
    example: &str,
) -> Result<f64, Failure> {
    let v = quantity(option, text, dim)?;
    let note = crate::hcci_analyses::bare_number_note(Some(text), v, dim, example, Some(range));
    within(option, text, v, range, (unit, k), &note)
}

/// The fuel's built-in species.
fn fuel_species(fuel: &str) -> Result<&'static str, Failure> {
    match fuel.to_ascii_lowercase().replace(['_', ' '], "-").as_str() {
        "n-dodecane" | "dodecane" | "nc12h26" | "model-diesel" | "kerosene" => Ok("NC12H26"),
        "n-heptane" | "heptane" | "nc7h16" => Ok("NC7H16"),
        _ => Err(bad(
            "fuel",
            fuel,
            "must be n-dodecane (model diesel fuel) or n-heptane",
        )),
    }
}

/// The `[combustion.ignition]` table of a TOML file.
fn ignition_block(path: &Path) -> Result<toml::Value, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("--ignition {}: {e}", path.display())))?;
    let v: toml::Value = text
        .parse::<toml::Table>()
        .map(toml::Value::Table)
        .map_err(|e| Failure::input(format!("--ignition {}: {e}", path.display())))?;
    v.get("combustion")
        .and_then(|c| c.get("ignition"))
        .cloned()
        .ok_or_else(|| {
            Failure::input(format!(
                "--ignition {}: no [combustion.ignition] table (write one with `freepiston fit-ignition`)",
                path.display()
            ))
        })
}

fn hcci_of(text: &str, what: &str) -> Result<Box<HcciScenario>, Failure> {
    match Scenario::from_toml(text).map_err(|e| Failure::input(format!("{what}: {e}")))? {
        Scenario::Hcci(s) => Ok(s),
        _ => Err(Failure::input(format!(
            "{what} is not an HCCI engine scenario (kind = \"hcci-free-piston-engine\")"
        ))),
    }
}

/// `text` with its reservoir held (`reservoir.model = "held"`, without the finite
/// reservoir's `volume`); its pressure is set to the delivery pressure by the caller.
fn held_reservoir(text: &str) -> Result<String, Failure> {
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| Failure::input(format!("the base design: {e}")))?;
    if let Some(toml::Value::Table(r)) = doc.get_mut("reservoir") {
        r.insert("model".into(), toml::Value::String("held".into()));
        r.remove("volume");
    }
    toml::to_string(&doc).map_err(|e| Failure::run(format!("internal: {e}")))
}

/// `text` with the chamber contents of its `[restart.state]` (every species mass, the
/// fresh-charge mass and the internal energy of each chamber, all extensive \[kg, J\]) times
/// `s`, the piston's and the reed's positions and velocities as they were. The design's
/// volumes at the same heights are `s = (B/B₀)²` times the base's (clearances, crankcase, the
/// compressor's bore scaled with `B/B₀`), so the scaled contents hold the base state's
/// pressures, temperatures and composition at the same piston position: without it, a base
/// restarted at another bore started every candidate from the old bore's chamber masses in
/// the new volumes (a 10 mm bore from the 7 mm preset's state at half its pressures).
/// Returns the text and the number of values scaled.
fn scaled_restart(text: &str, s: f64) -> Result<(String, usize), Failure> {
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| Failure::input(format!("the base design: {e}")))?;
    let mut scaled = 0;
    if let Some(toml::Value::Table(state)) = doc
        .get_mut("restart")
        .and_then(|r| r.as_table_mut())
        .and_then(|r| r.get_mut("state"))
    {
        for (name, v) in state.iter_mut() {
            let extensive = name.starts_with("chamber.")
                && (name.contains(".mass.")
                    || name.ends_with(".fresh_mass")
                    || name.ends_with(".internal_energy"));
            if let (true, Some(x)) = (
                extensive,
                v.as_float().or_else(|| v.as_integer().map(|i| i as f64)),
            ) {
                *v = toml::Value::Float(x * s);
                scaled += 1;
            }
        }
    }
    let text = toml::to_string(&doc).map_err(|e| Failure::run(format!("internal: {e}")))?;
    Ok((text, scaled))
}

/// `text` with the field at `path` set to `v` [SI] of dimension `d`, written with its unit
/// and every digit (the design's files are read again, and carry no bare numbers).
fn set(text: &str, path: &str, v: f64, d: Dimension) -> Result<String, Failure> {
    // rounded to six significant digits, so that the file reads as a design (`14.2857 mm`, not
    // `0.014285714285714287 m`); the rounded value is the one every run of the design uses
    let v = format!("{v:.5e}").parse::<f64>().unwrap_or(v);
    let value = toml::Value::String(freepiston_units::format_exact(v, d));
    set_field(text, path, value).map_err(Failure::input)
}

/// Run `design hcci`.
pub fn hcci(a: HcciDesignArgs) -> Result<(), Failure> {
    let bore = quantity_within(
        "bore",
        &a.bore,
        Dimension::LENGTH,
        (2e-3, 30e-3),
        ("mm", 1e3),
        "mm",
    )?;
    // (a bare number is read in Hz; one meant in rpm is shown as it would be)
    let f_target = quantity_within(
        "frequency",
        &a.frequency,
        Dimension::FREQUENCY,
        (20.0, 2000.0),
        ("Hz", 1.0),
        "rpm",
    )?;
    let p_d = quantity_within(
        "delivery-pressure",
        &a.delivery_pressure,
        Dimension::PRESSURE,
        (110e3, 5e6),
        ("kPa", 1e-3),
        "kPa",
    )?;
    within(
        "frequency-tolerance",
        &a.frequency_tolerance.to_string(),
        a.frequency_tolerance,
        (1e-4, 0.2),
        ("", 1.0),
        "",
    )?;
    check_max_evals(a.max_evals)?;
    check_objective(&a.objective)?;
    // the folder before any run or write: the first guess is run and base.toml written next
    let earlier = crate::sweep::check_optimize_out(
        &a.out,
        "design hcci writes base.toml, history.csv, history_units.json, optimum.toml, optimum.json and optimum/",
    )?;
    crate::sweep::note_replaced_optimisation(&a.out, &earlier, a.quiet);
    let species = fuel_species(&a.fuel)?;
    let (mut text, source) = match &a.file {
        Some(f) => (
            std::fs::read_to_string(f)
                .map_err(|e| Failure::input(format!("cannot read {}: {e}", f.display())))?,
            f.display().to_string(),
        ),
        None => (
            freepiston::scenario::presets::find("tian2009")
                .map_err(Failure::input)?
                .toml
                .to_string(),
            "the tian2009 preset".to_string(),
        ),
    };
    let base = hcci_of(&text, &source)?;
    // the search scales the base's spring and varies it on a log scale: it needs one
    if base.spring.stiffness.si <= 0.0 {
        return Err(Failure::input(format!(
            "{source}: `spring.stiffness` = {}: the design procedure scales and searches the \
             base design's spring constant, so it must be greater than zero",
            freepiston_units::format_si(base.spring.stiffness.si, Dimension::STIFFNESS)
        )));
    }
    // The procedure designs for a delivery pressure: a finite reservoir's pressure rises as the
    // engine fills it (the preset's 400 kPa into 100 mL reaches 573 kPa and never converges),
    // so every candidate would hit the cycle limit and the first guess would be scaled from a
    // run at another pressure. The base's reservoir is held at --delivery-pressure instead,
    // and the console says so; a [restart] state holds a finite reservoir's gas and does not
    // fit a held one, so that base is refused.
    let reservoir_note = match (base.reservoir.model, &base.restart) {
        (freepiston::scenario::fpc::ReservoirModel::Held, _) => None,
        (_, Some(_)) => {
            return Err(Failure::input(format!(
                "{source}: `reservoir.model` = \"finite\": the design procedure is for a \
                 delivery pressure (--delivery-pressure), so it holds the reservoir at it, but this \
                 base starts from a [restart] state that holds a finite reservoir's gas \
                 (chamber.reservoir.*), which a held reservoir does not have; give a base with \
                 reservoir.model = \"held\" (or its restart.toml), or one without [restart]"
            )));
        }
        (_, None) => {
            let volume = base.reservoir.volume.map_or_else(
                || "its volume".to_string(),
                |v| freepiston_units::format_si(v.si, Dimension::VOLUME),
            );
            text = held_reservoir(&text)?;
            Some(format!(
                "note: the base's finite reservoir ({volume}) is replaced by one held at the \
                 delivery pressure, {}: the design is for a delivery pressure, and a finite \
                 reservoir's rises as the engine fills it, so no candidate would converge at \
                 the requested one",
                freepiston_units::format_si(p_d, Dimension::PRESSURE)
            ))
        }
    };
    let base_species = base.carburettor.fuel.to_ascii_uppercase();
    match &a.ignition {
        Some(p) => {
            text = set_field(&text, "combustion.ignition", ignition_block(p)?)
                .map_err(Failure::input)?;
            // the base was valid: what is wrong now is the file's block, so name the file
            hcci_of(&text, &format!("--ignition {}", p.display()))?;
        }
        None if base_species != species => {
            return Err(bad(
                "fuel",
                &a.fuel,
                format!(
                    "the base design's ignition model is for {}; give --ignition FILE with a \
                     [combustion.ignition] block fitted to {} (`freepiston fit-ignition \
                     --mechanism MECH.yaml --fuel ...` writes one)",
                    base.carburettor.fuel, a.fuel
                ),
            ));
        }
        None => {}
    }
    // Scale the base to the bore: areas (hence gas forces) with s = (B/B0)², the moving mass
    // and the spring with s too (same accelerations, same frequency to first order), volumes
    // at the same heights with s, port widths and the compressor bore with B/B0.
    let r = bore / base.piston.bore.si;
    let s = r * r;
    // a [restart] state's chamber contents go with the volumes (`scaled_restart`)
    let restart_note = match &base.restart {
        Some(_) if (s - 1.0).abs() > 1e-9 => {
            let (scaled, n) = scaled_restart(&text, s)?;
            text = scaled;
            Some(format!(
                "note: the base's [restart] state is of a {:.2} mm bore: its chamber contents \
                 ({n} masses and internal energies) are scaled by (B/B0)² = {s:.4} to this \
                 bore's volumes (the same pressures, temperatures and composition), its piston \
                 and reed positions and velocities kept; the restart.toml of a running engine \
                 of this bore is the better start",
                base.piston.bore.si * 1e3
            ))
        }
        _ => None,
    };
    text = set(&text, "piston.bore", bore, Dimension::LENGTH)?;
    text = set(
        &text,
        "cylinder.clearance_volume",
        base.cylinder.clearance_volume.si * s,
        Dimension::VOLUME,
    )?;
    text = set(
        &text,
        "crankcase.volume_at_head",
        base.crankcase.volume_at_head.si * s,
        Dimension::VOLUME,
    )?;
    text = set(
        &text,
        "cylinder.exhaust_port.width",
        base.cylinder.exhaust_port.width.si * r,
        Dimension::LENGTH,
    )?;
    text = set(
        &text,
        "cylinder.transfer_port.width",
        base.cylinder.transfer_port.width.si * r,
        Dimension::LENGTH,
    )?;
    text = set(
        &text,
        "compressor.clearance_volume",
        base.compressor.clearance_volume.si * s,
        Dimension::VOLUME,
    )?;
    text = set(&text, "reservoir.pressure", p_d, Dimension::PRESSURE)?;
    text = set(
        &text,
        "compressor.initial_pressure",
        p_d,
        Dimension::PRESSURE,
    )?;
    text = set_field(
        &text,
        "carburettor.fuel",
        toml::Value::String(species.into()),
    )
    .map_err(Failure::input)?;
    let k_probe = base.spring.stiffness.si * s;
    let mut k0 = k_probe;
    let d0 = base.compressor.bore.si * r;
    // the mass scaled to the bore, at which the frequency is probed
    let m_probe = base.piston.mass.si * s;
    let mut m0 = m_probe;
    text = set(&text, "spring.stiffness", k0, Dimension::STIFFNESS)?;
    text = set(&text, "compressor.bore", d0, Dimension::LENGTH)?;
    text = set(&text, "piston.mass", m0, Dimension::MASS)?;
    text = set_field(&text, "name", toml::Value::String("design-hcci".into()))
        .map_err(Failure::input)?;
    text = set_field(
        &text,
        "description",
        toml::Value::String(format!(
            "design hcci: {:.2} mm bore, target {:.0} Hz, {species}, delivery {:.0} kPa (from {source})",
            bore * 1e3,
            f_target,
            p_d * 1e-3
        )),
    )
    .map_err(Failure::input)?;
    // The base's own frequency at this scale sets the first guess of the mass.
    let probed = freepiston::evaluate::evaluate(&hcci_scenario(&text)?);
    fn frequency_of(
        run: &Result<freepiston::evaluate::Evaluation, freepiston::ScenarioError>,
    ) -> Option<f64> {
        run.as_ref()
            .ok()
            .and_then(|e| e.metrics.get("frequency_hz").copied())
            .filter(|f| f.is_finite() && *f > 0.0)
    }
    let mut probe = frequency_of(&probed);
    // A scaled base that does not run at the base's nominal frequency may run at the target's
    // (Annand's automatic mean piston speed is `2 x_exhaust f_nominal`: a 10 mm bore at 200 Hz
    // stalled at cycle 2 probed at 300 Hz and ran at 301.9 Hz probed at 200 Hz, whereupon the
    // unscaled guess left the mass's range a third too light for the target)
    if probe.is_none() && f_target != base.simulation.nominal_frequency.si {
        let at_target = set(
            &text,
            "simulation.nominal_frequency",
            f_target,
            Dimension::FREQUENCY,
        )?;
        probe = frequency_of(&freepiston::evaluate::evaluate(&hcci_scenario(&at_target)?));
    }
    // The mass of the first guess: scaled from the probe's frequency; if the scaled base gives
    // none, left as scaled to the bore, and the first-guess line says so.
    let guess = probe.map_or(FirstGuess::Unscaled, FirstGuess::Probed);
    if let FirstGuess::Probed(f0) = guess {
        // `f ∝ √(k/m)`: the ratio is shared by the spring and the mass, `k f_t/f₀` and
        // `m f₀/f_t`. A faster engine gets a stiffer spring, whose rebound energy (`k` times
        // the same start) must reach the higher compression a shorter cycle needs; the mass
        // alone (`m (f₀/f_t)²`) gave a 450 Hz first guess of 2.26 g that never started (its
        // first compression reached 24, stalled at cycle 2), where 2675 N/m and 3.37 g run.
        // (A slower engine's weaker spring can lose the start: below.)
        let ratio = f_target / f0;
        k0 *= ratio;
        m0 /= ratio;
        text = set(&text, "spring.stiffness", k0, Dimension::STIFFNESS)?;
        text = set(&text, "piston.mass", m0, Dimension::MASS)?;
    }
    // The nominal frequency (the integration's segments, and Annand's automatic mean piston
    // speed `2 x_exhaust f_nominal`) is the target's only now, for the design that runs near
    // it: set before the probe, a 500 Hz target ran the base's 5 g piston (~300 Hz) with the
    // heat loss of a 500 Hz engine, which stalled it at cycle 1 and left the mass unscaled.
    text = set(
        &text,
        "simulation.nominal_frequency",
        f_target,
        Dimension::FREQUENCY,
    )?;
    // Whether the first guess itself starts (the probe ran another spring, mass and nominal
    // frequency; a 1000 Hz target's first guess stalled at cycle 3 with no warning). When
    // nothing was rescaled the probe's run is this one.
    let mut first_run = match guess {
        FirstGuess::Probed(_) | FirstGuess::SpringKept(_) => {
            freepiston::evaluate::evaluate(&hcci_scenario(&text)?)
        }
        FirstGuess::Unscaled if f_target == base.simulation.nominal_frequency.si => probed,
        FirstGuess::Unscaled => freepiston::evaluate::evaluate(&hcci_scenario(&text)?),
    };
    let converges = |run: &Result<freepiston::evaluate::Evaluation, freepiston::ScenarioError>| {
        run.as_ref()
            .map(|e| e.metrics.get("converged").copied() == Some(1.0))
            .unwrap_or(false)
    };
    let mut start_runs = converges(&first_run);
    // A slower engine's shared ratio weakens the spring, and with it the start: a 10 mm bore at
    // 200 Hz got 2434 N/m and 15.4 g, which stalled at cycle 2, as did every one of the
    // search's 150 candidates around it. Such a first guess keeps the probe's spring (whose
    // rebound energy started the probe) and takes the whole ratio in the mass, `m (f₀/f_t)²`
    // (3673 N/m and 23.2 g: 201.3 Hz), if that one starts.
    let mut guess = guess;
    if let (false, FirstGuess::Probed(f0)) = (start_runs, guess) {
        if f_target < f0 {
            let m_kept = m_probe * (f0 / f_target).powi(2);
            let kept = set(&text, "spring.stiffness", k_probe, Dimension::STIFFNESS)?;
            let kept = set(&kept, "piston.mass", m_kept, Dimension::MASS)?;
            let run = freepiston::evaluate::evaluate(&hcci_scenario(&kept)?);
            if converges(&run) {
                (text, k0, m0, first_run, start_runs) = (kept, k_probe, m_kept, run, true);
                guess = FirstGuess::SpringKept(f0);
            }
        }
    }
    // printed after the header below, so that it reads under the design it is about
    let start_warning = (!start_runs).then(|| {
        let why = match &first_run {
            Err(e) => e.to_string(),
            Ok(e) => e
                .failure
                .clone()
                .unwrap_or_else(|| "no converged limit cycle".into()),
        };
        format!(
            "warning: the first guess does not run ({why}); the search starts from a design \
             that does not reach a limit cycle and may find none. Engines that fail in cycle 1–3 \
             do not start: the first compression does not reach the ratio the charge needs (a \
             lower delivery pressure also lowers the compressor's starting charge; a higher \
             frequency needs a higher ratio); the restart.toml of a running engine of this bore as \
             the base FILE starts every candidate from its state instead (docs/design.md)"
        )
    });
    let scaled = hcci_of(&text, "the scaled base design")?;
    crate::out_folder(&a.out)?;
    let base_path = a.out.join("base.toml");
    let header = format!(
        "# The start of `freepiston design hcci`: {source} scaled to a {:.2} mm bore, {:.0} Hz, \
         {species}, delivery at {:.0} kPa.\n",
        bore * 1e3,
        f_target,
        p_d * 1e-3
    );
    std::fs::write(&base_path, header + &text)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", base_path.display())))?;

    let travel = scaled.piston.travel.si;
    let transfer = scaled.cylinder.transfer_port.open_position.si;
    let margin = 0.3e-3_f64.min(0.25 * (travel - transfer).max(0.0));
    // bounds rounded to 4 significant digits, with units, so that the progress reads well
    let sig = |x: f64| format!("{:.4e}", x).parse::<f64>().unwrap_or(x);
    let vary = vec![
        format!(
            "{}={}N/m..{}N/m:log",
            VARIABLES[0],
            sig(k0 / 1.6),
            sig(k0 * 1.6)
        ),
        format!(
            "{}={}g..{}g:log",
            VARIABLES[1],
            sig(m0 / 1.6 * 1e3),
            sig(m0 * 1.6 * 1e3)
        ),
        format!(
            "{}={}mm..{}mm:log",
            VARIABLES[2],
            sig(d0 / 1.25 * 1e3),
            sig(d0 * 1.25 * 1e3)
        ),
    ];
    let constraint = vec![
        "converged>=1".to_string(),
        format!(
            "frequency_hz>={}Hz",
            sig(f_target * (1.0 - a.frequency_tolerance))
        ),
        format!(
            "frequency_hz<={}Hz",
            sig(f_target * (1.0 + a.frequency_tolerance))
        ),
        format!("x_bdc>={}mm", sig((transfer + margin) * 1e3)),
        format!("x_bdc<={}mm", sig((travel - margin) * 1e3)),
        "x_tdc>=0.02mm".to_string(),
    ];
    if !a.quiet {
        println!(
            "design hcci: {:.2} mm bore, {:.0} Hz (±{:.1} %), {species}, delivery {:.0} kPa, from {source}",
            bore * 1e3,
            f_target,
            a.frequency_tolerance * 100.0,
            p_d * 1e-3
        );
        for n in reservoir_note.iter().chain(&restart_note) {
            println!("  {n}");
        }
        println!(
            "  first guess: spring {:.0} N/m, mass {:.2} g, compressor bore {:.2} mm{}",
            k0,
            m0 * 1e3,
            d0 * 1e3,
            first_guess_note(guess, f_target, k_probe, m_probe)
        );
        println!(
            "  conditions: converged limit cycle, BDC between {:.2} mm (transfer port {:.2} mm + margin) and {:.2} mm, TDC clear of the head",
            (transfer + margin) * 1e3,
            transfer * 1e3,
            (travel - margin) * 1e3
        );
    }
    if let Some(w) = start_warning {
        // stdout first, so that a terminal shows the header above the warning
        use std::io::Write as _;
        let _ = std::io::stdout().flush();
        eprintln!("{w}");
    }
    crate::sweep::optimize(crate::sweep::OptimizeArgs::for_design(
        base_path,
        a.objective.clone(),
        vary,
        constraint,
        a.max_evals,
        a.out.clone(),
        a.quiet,
    ))?;
    if !a.quiet {
        print_design(&a.out, f_target, a.frequency_tolerance)?;
        if let Ok(text) = std::fs::read_to_string(a.out.join("optimum.toml")) {
            for line in margin_lines(&text, MARGIN, &a.out.join("optimum.toml")) {
                println!("{line}");
            }
        }
    }
    Ok(())
}

/// The relative change of the piston mass and of the spring constant the design is checked to
/// survive (a part made 1 % off).
const MARGIN: f64 = 0.01;

/// Whether the design still starts and reaches its limit cycle with the piston mass, and then
/// the spring constant, `rel` lighter/softer and heavier/stiffer: the search holds only the
/// design itself to its conditions, and a free-piston engine's start-up has narrow bands of
/// masses that do not start (the `tian2009` preset stalls at every mass below 4.855 g and in a
/// narrow band at 5.29–5.30 g between masses that run), so a design next to one is worth a warning. Four more runs.
fn margin_lines(text: &str, rel: f64, file: &Path) -> Vec<String> {
    let Ok(d) = hcci_of(text, "the design") else {
        return Vec::new();
    };
    let mut failed = Vec::new();
    // the first field whose neighbour fails, for the sweep the warning suggests
    let mut failing: Option<(&str, f64, &str)> = None;
    for (path, name, value, dim, lower, higher) in [
        (
            "piston.mass",
            "piston mass",
            d.piston.mass.si,
            Dimension::MASS,
            "lighter",
            "heavier",
        ),
        (
            "spring.stiffness",
            "spring constant",
            d.spring.stiffness.si,
            Dimension::STIFFNESS,
            "softer",
            "stiffer",
        ),
    ] {
        for (sign, how) in [(-1.0, lower), (1.0, higher)] {
            let outcome = set(text, path, value * (1.0 + sign * rel), dim)
                .and_then(|t| hcci_scenario(&t))
                .ok()
                .and_then(|sc| freepiston::evaluate::evaluate(&sc).ok());
            let runs = outcome
                .as_ref()
                .is_some_and(|e| e.metrics.get("converged").copied() == Some(1.0));
            if !runs {
                let why = outcome
                    .and_then(|e| e.failure)
                    .unwrap_or_else(|| "no converged limit cycle".into());
                failed.push(format!("{name} {:.0} % {how} ({why})", rel * 100.0));
                failing.get_or_insert((
                    path,
                    value,
                    if path == "piston.mass" { "g" } else { "N/m" },
                ));
            }
        }
    }
    let pct = rel * 100.0;
    // a design searched from a `[restart]` state: its margins are from that state too; whether
    // it starts from rest is one more run
    if d.restart.is_some() {
        let line = from_rest_line(
            &d,
            "the search and the margin below started every run from the base's [restart] state",
        );
        let mut v = margin_lines_from(failed, failing, &d, pct, file);
        v.insert(0, line);
        return v;
    }
    margin_lines_from(failed, failing, &d, pct, file)
}

/// Whether the design `d`, found from a `[restart]` state (`how`: how the search started its
/// runs), reaches its limit cycle from rest too: one more run without the state, told as a
/// note when it does and as a warning when it does not (with why).
pub(crate) fn from_rest_line(d: &HcciScenario, how: &str) -> String {
    let mut rest = d.clone();
    rest.restart = None;
    match freepiston::evaluate::evaluate(&freepiston::Scenario::Hcci(Box::new(rest))) {
        Ok(e) if e.metrics.get("converged").copied() == Some(1.0) => format!(
            "note: {how}; from rest (without [restart] and [restart.state]) the design also reaches its limit cycle"
        ),
        Ok(e) => format!(
            "warning: {how}; from rest (without [restart] and [restart.state]) the design does not reach its limit cycle ({}), so it needs a start like that state's",
            e.failure.unwrap_or_else(|| "no converged limit cycle".into())
        ),
        Err(e) => format!("warning: the design from rest could not be run: {e}"),
    }
}

/// The margin's lines from its failed neighbours (see [`margin_lines`]).
fn margin_lines_from(
    failed: Vec<String>,
    failing: Option<(&str, f64, &str)>,
    d: &freepiston::scenario::HcciScenario,
    pct: f64,
    file: &Path,
) -> Vec<String> {
    let rel = pct / 100.0;
    if failed.is_empty() {
        vec![format!(
            "  margin            still converges with the piston mass and the spring constant {pct:.0} % off either way"
        )]
    } else {
        let mut v = vec![format!(
            "warning: the design sits next to a start-up failure: it does not run with the {}",
            failed.join("; the ")
        )];
        // the sweep over the field whose neighbour fails (grams for the mass, N/m for the spring)
        let (path, value, unit) = failing.unwrap_or(("piston.mass", d.piston.mass.si, "g"));
        let shown = if unit == "g" { value * 1e3 } else { value };
        v.push(format!(
            "  (see the band with `freepiston sweep {} --vary {path}={:.3}{unit}..{:.3}{unit}:11 --out DIR`, \
             or search again with another --objective or --frequency-tolerance)",
            file.display(),
            shown * (1.0 - 2.0 * rel),
            shown * (1.0 + 2.0 * rel)
        ));
        v
    }
}

/// The frequency the first guess's mass is scaled from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FirstGuess {
    /// The base scaled to the bore runs at this frequency [Hz] with the scaled mass.
    Probed(f64),
    /// The scaled base runs at this frequency [Hz], above the target, and the shared ratio's
    /// weaker spring does not start: the spring is the scaled base's, the mass takes the
    /// whole ratio.
    SpringKept(f64),
    /// The scaled base gives no frequency: the mass is the base's, scaled to the bore only.
    Unscaled,
}

/// How the first guess's spring and mass were found: `k_probe` (the base's spring scaled to the
/// bore) times `f_target/f` and `m_probe` (its mass scaled to the bore) times `f/f_target`,
/// with `f` the frequency of the scaled base at `k_probe`, `m_probe` (so the first guess runs
/// near the target), or left at them when the scaled base gives none.
fn first_guess_note(guess: FirstGuess, f_target: f64, k_probe: f64, m_probe: f64) -> String {
    let m = m_probe * 1e3;
    match guess {
        FirstGuess::Probed(f) => format!(
            " ({k_probe:.0} N/m × r and {m:.2} g / r, r = {f_target:.0} Hz / {f:.1} Hz, as \
             f ∝ √(k/m): with {k_probe:.0} N/m and {m:.2} g the base at this bore runs at \
             {f:.1} Hz)"
        ),
        FirstGuess::SpringKept(f) => format!(
            " ({k_probe:.0} N/m kept and {m:.2} g / r², r = {f_target:.0} Hz / {f:.1} Hz, as \
             f ∝ √(k/m): with {k_probe:.0} N/m and {m:.2} g the base at this bore runs at \
             {f:.1} Hz; the shared ratio's softer spring, {:.0} N/m, does not start the engine)",
            k_probe * f_target / f
        ),
        FirstGuess::Unscaled => format!(
            " (the base's spring and mass scaled to the bore only, not to {f_target:.0} Hz: \
             with {k_probe:.0} N/m and {m:.2} g the base at this bore gives no frequency to \
             scale them by)"
        ),
    }
}

fn hcci_scenario(text: &str) -> Result<Scenario, Failure> {
    Scenario::from_toml(text).map_err(Failure::input)
}

/// Print the design from `optimum/summary.json` and `optimum.toml`, its frequency against the
/// target `f_target` [Hz] and the allowed relative error `tolerance`.
fn print_design(out: &Path, f_target: f64, tolerance: f64) -> Result<(), Failure> {
    let text = std::fs::read_to_string(out.join("optimum.toml"))
        .map_err(|e| Failure::run(format!("cannot read the design: {e}")))?;
    let d = hcci_of(&text, "the design")?;
    let summary: serde_json::Value = std::fs::read_to_string(out.join("optimum/summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let g = |k: &str| {
        k.split('.')
            .try_fold(&summary, |v, p| v.get(p))
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN)
    };
    // the spring's rebound energy: what it gives back between BDC and TDC
    let (k, x0) = (d.spring.stiffness.si, d.spring.free_position.si);
    let rebound = 0.5 * k * ((g("x_bdc") - x0).powi(2) - (g("x_tdc") - x0).powi(2));
    println!("design:");
    println!("  spring constant   {:.0} N/m", k);
    println!("  piston mass       {:.3} g", d.piston.mass.si * 1e3);
    println!("  compressor bore   {:.3} mm", d.compressor.bore.si * 1e3);
    println!(
        "  limit cycle       {:.1} Hz{}, TDC {:.3} mm, BDC {:.3} mm, CR {:.1} geometric / {:.1} actual",
        g("frequency_hz"),
        frequency_note(g("frequency_hz"), f_target, tolerance),
        g("x_tdc") * 1e3,
        g("x_bdc") * 1e3,
        g("compression_ratio_geometric"),
        g("compression_ratio_actual")
    );
    println!(
        "  rebound energy    {:.3} J from the spring per compression; indicated work {:.3} J",
        rebound,
        g("indicated_work")
    );
    println!(
        "  performance       {:.1} W indicated ({:.1} %), air {:.2} W, overall {:.2} % (Tian) / {:.2} % (Eq. 5)",
        g("indicated_power"),
        g("indicated_efficiency") * 100.0,
        g("air_power.tian"),
        g("overall_efficiency.tian") * 100.0,
        g("overall_efficiency.riofrio_eq5") * 100.0
    );
    Ok(())
}

/// How a design's frequency `f` [Hz] stands against the target: its relative error, and a
/// warning when that error is at the edge of the allowed `tolerance` (within a tenth of it),
/// where the constraint, not the objective, set the design.
fn frequency_note(f: f64, f_target: f64, tolerance: f64) -> String {
    if !f.is_finite() {
        return String::new();
    }
    let sig = |x: f64| format!("{:.4e}", x).parse::<f64>().unwrap_or(x);
    let e = f / f_target - 1.0;
    let edge = if e.abs() >= 0.9 * tolerance {
        format!(
            ", at the edge of --frequency-tolerance {} %: the objective pushed the design \
             against the limit (a tighter tolerance moves it onto the target at some cost in \
             the objective)",
            sig(tolerance * 100.0)
        )
    } else {
        String::new()
    };
    format!(" (target {} Hz, {:+.2} %{edge})", sig(f_target), e * 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The design's frequency is shown against its target, and one at the edge of the
    /// tolerance is flagged (297 Hz for 300 Hz ± 1 %), one well inside it is not.
    #[test]
    fn a_design_at_the_edge_of_its_frequency_tolerance_is_flagged() {
        let edge = frequency_note(297.0, 300.0, 0.01);
        assert!(
            edge.contains("(target 300 Hz, -1.00 %, at the edge of --frequency-tolerance 1 %"),
            "{edge}"
        );
        let inside = frequency_note(299.0, 300.0, 0.01);
        assert_eq!(inside, " (target 300 Hz, -0.33 %)");
        assert_eq!(frequency_note(f64::NAN, 300.0, 0.01), "");
    }

    /// One limit for `--max-evals`, the optimiser's (`n + 2` for the three variables): 4 is
    /// refused with "must be 5 or more", 5 is accepted.
    #[test]
    fn the_least_max_evals_is_the_optimisers() {
        for given in [0, 3, 4] {
            let e = check_max_evals(given).unwrap_err().to_string();
            assert!(
                e.contains(&format!("--max-evals = {given}: must be 5 or more")),
                "{e}"
            );
        }
        assert!(check_max_evals(5).is_ok());
    }

    /// The objective is checked against the summary's metrics, nested keys included.
    #[test]
    fn the_objective_must_be_a_summary_metric() {
        for k in [
            "overall_efficiency.tian",
            "indicated_power",
            "x_bdc",
            "converged",
        ] {
            assert!(check_objective(k).is_ok(), "{k}");
        }
        let e = check_objective("efficiency").unwrap_err().to_string();
        assert!(
            e.starts_with("--objective = efficiency: not a summary metric"),
            "{e}"
        );
        assert!(e.contains("overall_efficiency.riofrio_eq5"), "{e}");
    }

    /// The preset still converges with its mass (4.95, 5.05 g) and spring (1782, 1818 N/m) 1 %
    /// off either way. With a 4.72 g piston it converges too, but 1 % lighter (4.673 g) it lies
    /// in the band of masses that stall in their first three cycles (4.668–4.680 g, by a sweep
    /// of 1 mg steps; below it 4.570–4.667 g converge again, and 4.569 g and less stall): that
    /// is warned about.
    #[test]
    fn a_design_next_to_a_start_up_failure_is_warned_about() {
        let preset = freepiston::scenario::presets::find("tian2009")
            .unwrap()
            .toml;
        let file = Path::new("optimum.toml");
        let ok = margin_lines(preset, 0.01, file);
        assert_eq!(ok.len(), 1, "{ok:?}");
        assert!(ok[0].contains("still converges"), "{ok:?}");
        let near = set(preset, "piston.mass", 4.72e-3, Dimension::MASS).unwrap();
        let warned = margin_lines(&near, 0.01, file);
        assert!(warned[0].starts_with("warning:"), "{warned:?}");
        assert!(warned[0].contains("piston mass 1 % lighter"), "{warned:?}");
        assert!(
            warned[1].contains("sweep optimum.toml --vary piston.mass=4.626g..4.814g:11"),
            "{warned:?}"
        );
    }

    /// A `[restart]` state moved to another bore: every chamber's species masses, fresh-charge
    /// mass and internal energy (extensive) are scaled with the volumes, `s` exactly (a
    /// product of two doubles, hence the bit-exact comparison), an integer zero too; the
    /// bodies' positions and velocities and the rest of the file are kept.
    #[test]
    fn a_restart_state_moved_to_another_bore_scales_its_chamber_contents() {
        let text = r#"
name = "x"
[piston]
bore = "7 mm"
[restart]
source = "a run"
[restart.state]
"body.piston.position" = 0.0053
"body.piston.velocity" = -5.19
"body.reed.position" = 7.6e-5
"chamber.cylinder.mass.N2" = 1.2e-7
"chamber.cylinder.mass.H2O" = 0
"chamber.cylinder.fresh_mass" = 1.4e-7
"chamber.cylinder.internal_energy" = -0.0555
"chamber.crankcase.mass.O2" = 1.5e-7
"#;
        let s = (10.0_f64 / 7.0).powi(2);
        let (out, n) = scaled_restart(text, s).unwrap();
        assert_eq!(n, 5);
        let doc: toml::Table = out.parse().unwrap();
        let state = doc["restart"]["state"].as_table().unwrap();
        let v = |k: &str| state[k].as_float().unwrap();
        assert_eq!(v("chamber.cylinder.mass.N2"), 1.2e-7 * s);
        assert_eq!(v("chamber.cylinder.mass.H2O"), 0.0);
        assert_eq!(v("chamber.cylinder.fresh_mass"), 1.4e-7 * s);
        assert_eq!(v("chamber.cylinder.internal_energy"), -0.0555 * s);
        assert_eq!(v("chamber.crankcase.mass.O2"), 1.5e-7 * s);
        assert_eq!(v("body.piston.position"), 0.0053);
        assert_eq!(v("body.piston.velocity"), -5.19);
        assert_eq!(v("body.reed.position"), 7.6e-5);
        assert_eq!(doc["piston"]["bore"].as_str(), Some("7 mm"));
        assert_eq!(doc["restart"]["source"].as_str(), Some("a run"));
        // a base without [restart] passes through unscaled
        let (_, none) = scaled_restart("name = \"x\"\n", s).unwrap();
        assert_eq!(none, 0);
    }

    /// The probed frequency is labelled as the one at the probe's mass, not as the first
    /// guess's (which is rescaled to the target).
    #[test]
    fn the_first_guess_note_names_the_mass_the_frequency_was_probed_at() {
        let t = first_guess_note(FirstGuess::Probed(301.57), 300.0, 1800.0, 5.0e-3);
        assert!(
            t.contains("(1800 N/m × r and 5.00 g / r, r = 300 Hz / 301.6 Hz, as f ∝ √(k/m)")
                && t.contains("with 1800 N/m and 5.00 g the base at this bore runs at 301.6 Hz"),
            "{t}"
        );
        assert!(!t.contains("the scaled base runs at"), "{t}");
        // a slower target whose shared ratio does not start keeps the probe's spring
        let t = first_guess_note(FirstGuess::SpringKept(301.9), 200.0, 3673.0, 10.2e-3);
        assert!(
            t.contains("(3673 N/m kept and 10.20 g / r², r = 200 Hz / 301.9 Hz")
                && t.contains("the shared ratio's softer spring, 2433 N/m, does not start"),
            "{t}"
        );
        // a scaled base that gives no frequency is not passed over in silence
        let t = first_guess_note(FirstGuess::Unscaled, 300.0, 1800.0, 5.0e-3);
        assert!(
            t.contains(
                "scaled to the bore only, not to 300 Hz: with 1800 N/m and 5.00 g the base at this bore gives no frequency"
            ),
            "{t}"
        );
    }
}
