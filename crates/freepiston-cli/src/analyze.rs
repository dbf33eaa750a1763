//! `freepiston analyze`: the Riofrio–Barth closed forms as commands.

use clap::{Args as ClapArgs, Subcommand};
use freepiston_analysis::riofrio_barth::{self as rb, FpcDesign};
use freepiston_gas::{
    adiabatic_flame_temperature, complete_combustion, dry_air_mole_fractions, lower_heating_value,
    stoichiometric_air_fuel_ratio, Constraint, IdealGasMixture, Medium, SpeciesSet,
};
use freepiston_units::{format_si, parse_as, Dimension};
use serde_json::json;

use crate::hcci_analyses::{bad, engine_speed, option_of, positive, speed_rpm};
use crate::Failure;

/// Closed-form analyses.
#[derive(Subcommand, Debug)]
pub enum Analyze {
    /// Efficiencies of a free piston compressor from its pressures (Eqs 1–10, 20).
    Fpc(FpcArgs),
    /// Pneumatic energy stored in a fixed-volume reservoir (Eq. 5) and the conversion efficiency (Eq. 24).
    Reservoir(ReservoirArgs),
    /// Bore needed for a target power over speed and compression ratio (Aichlmayr's estimate, Tian et al. Fig. 3).
    ///
    /// B = [P / (ρ_i N (π/4) R F_S Φ e_c η_i η_m η_ch(r))]^(1/3) at each speed N (two-stroke: one
    /// cycle per revolution) and compression ratio r, with R = S/B (--aspect-ratio), η_i
    /// (--eta-indicated) and P (--power) as given, and these fixed (Tian et al.'s design point,
    /// docs/models.md §1): inlet air density ρ_i = 1.184 kg/m³ (air at 25 °C and 1 atm); kerosene,
    /// stoichiometric fuel/air ratio F_S = 1/14.8 and heating value e_c = 43.1 MJ/kg;
    /// equivalence ratio Φ = 1; mechanical efficiency η_m = 1; Aichlmayr's delivery ratio
    /// Λ = (r − 1)/(2r) and Taylor's charging efficiency η_ch = (1 + Λ − e^(−Λ))/2.
    PerformanceMap(PerformanceMapArgs),
    /// A motored engine with gap leakage: actual against geometric compression ratio over speed
    /// (Tian et al. Fig. 5) and the pressure trace at one speed (Fig. 4, e.g. the AP Hornet .09).
    ///
    /// The defaults are the AP Hornet .09 of the paper's Fig. 4: its 12.5 mm bore and 4900 rpm
    /// are the paper's, the 12 mm stroke follows from the .09 in³ displacement, and the
    /// compression ratio 12, the 5 µm gap, the 5 mm land and the 350 K walls are assumed (the
    /// paper gives none of them); the oil sealing and the taper are not fitted to Fig. 4
    /// (docs/leakage.md).
    Leakage(LeakageArgs),
    /// Where the engine ignites over speed: actual compression ratio and fuel retention of the
    /// motored engine with leakage against the ratio the fuel needs (Tian et al. Figs 7–8).
    OperatingRange(crate::hcci_analyses::OperatingRangeArgs),
    /// Crankcase pumping through the reed valve with the piston crank-driven: delivery ratio,
    /// delivery ratio × rpm and reed lift over speed (Tian et al. Fig. 11).
    ReedValve(crate::hcci_analyses::ReedValveArgs),
    /// Power density and indicated efficiency over speed of the crank-driven, fired engine
    /// (Tian et al. Fig. 12).
    SpeedMap(crate::hcci_analyses::SpeedMapArgs),
}

/// Arguments of `analyze leakage`. The defaults are the AP Hornet .09 of Tian et al. Fig. 4.
#[derive(ClapArgs, Debug)]
pub struct LeakageArgs {
    /// Bore.
    #[arg(long, default_value = "12.5 mm")]
    bore: String,
    /// Stroke.
    #[arg(long, default_value = "12 mm")]
    stroke: String,
    /// Geometric compression ratio.
    #[arg(long, default_value_t = 12.0)]
    compression_ratio: f64,
    /// Radial clearance at TDC.
    #[arg(long, default_value = "5 um")]
    gap: String,
    /// Radial clearance at BDC (taper) [default: = --gap].
    #[arg(long)]
    gap_bdc: Option<String>,
    /// Sealing length of the land.
    #[arg(long, default_value = "5 mm")]
    land: String,
    /// Oil-sealing parameter φ (0 dry, 1 sealed).
    #[arg(long, default_value_t = 0.0)]
    oil_sealing: f64,
    /// Wall temperature, 200–1500 K (a metal wall).
    #[arg(long, default_value = "350 K")]
    wall_temperature: String,
    /// Speed of the pressure trace (e.g. "4900 rpm", "81.7 Hz"; a bare number is rpm, as in
    /// the other speed studies).
    #[arg(long, default_value = "4900 rpm")]
    speed: String,
    /// Lowest speed of the sweep (a bare number is rpm) [default: 2000 rpm].
    #[arg(long)]
    speed_min: Option<String>,
    /// Highest speed of the sweep (a bare number is rpm) [default: 40000 rpm].
    #[arg(long)]
    speed_max: Option<String>,
    /// Leave out heat transfer (Annand is on by default).
    #[arg(long)]
    adiabatic: bool,
    /// Output folder.
    #[arg(long)]
    out: std::path::PathBuf,
}

/// A command's `--speed-min` and `--speed-max` [Hz], each as typed or its default (a bare
/// number in `bare_unit`), in order, the one typed blamed when they are not (`leakage`,
/// `performance-map` and the sweeps of [`crate::hcci_analyses::SpeedRange`]).
pub(crate) fn speed_range(
    (min, min_default): (&Option<String>, &str),
    (max, max_default): (&Option<String>, &str),
    bare_unit: &str,
) -> Result<(f64, f64), Failure> {
    let (lo_text, hi_text) = (
        min.as_deref().unwrap_or(min_default),
        max.as_deref().unwrap_or(max_default),
    );
    let lo = engine_speed("speed-min", lo_text, bare_unit)?;
    let hi = engine_speed("speed-max", hi_text, bare_unit)?;
    crate::hcci_analyses::speeds_in_order(
        (lo, lo_text, min.is_some()),
        (hi, hi_text, max.is_some()),
    )?;
    Ok((lo, hi))
}

/// `analyze leakage`'s default speed range (as the options' help says: an option without a
/// default of clap's, so that a typed value equal to the default is still the user's own).
const LEAKAGE_SPEED_MIN: &str = "2000 rpm";
const LEAKAGE_SPEED_MAX: &str = "40000 rpm";
/// `analyze performance-map`'s default speed range.
const MAP_SPEED_MIN: &str = "50 Hz";
const MAP_SPEED_MAX: &str = "1000 Hz";

/// Arguments of `analyze performance-map`.
#[derive(ClapArgs, Debug)]
pub struct PerformanceMapArgs {
    /// Target indicated power.
    #[arg(long, default_value = "30 W")]
    power: String,
    /// Stroke-to-bore ratio S/B.
    #[arg(long, default_value_t = 1.0)]
    aspect_ratio: f64,
    /// Indicated fuel-conversion efficiency, a fraction or a percentage ("0.244", "24.4%").
    #[arg(long, default_value = "0.244")]
    eta_indicated: String,
    /// Compression ratios, comma-separated.
    #[arg(long, default_value = "6,8,10,15,20")]
    compression_ratios: String,
    /// Lowest speed, with its unit (e.g. "50 Hz", "3000 rpm"; a bare number is refused, since
    /// the map's axis is in Hz and the other speed studies read a bare number as rpm)
    /// [default: 50 Hz].
    #[arg(long)]
    speed_min: Option<String>,
    /// Highest speed, with its unit [default: 1000 Hz].
    #[arg(long)]
    speed_max: Option<String>,
    /// Output folder for performance_map.csv and .png/.svg.
    #[arg(long)]
    out: std::path::PathBuf,
}

/// Arguments of `analyze fpc`. Every quantity accepts units (`3548kPa`, `2903 K`).
#[derive(ClapArgs, Debug)]
pub struct FpcArgs {
    /// Initial combustion pressure P_e0, above --patm and at most 100 MPa.
    #[arg(long)]
    pe0: String,
    /// Reservoir (supply) pressure P_s, above --patm and at most 100 MPa.
    #[arg(long)]
    ps: String,
    /// Adiabatic flame temperature T_AFT, above --t-amb and at most 6000 K [default:
    /// constant-volume, complete combustion, from the gas model].
    #[arg(long)]
    t_aft: Option<String>,
    /// Ratio of specific heats of air [default: gas model at T_amb].
    #[arg(long)]
    gamma: Option<f64>,
    /// Ratio of specific heats of the products [default: the constant value that reproduces the NASA-7 expansion work from (T_AFT, P_e0) to P_atm].
    #[arg(long)]
    gamma_e: Option<f64>,
    /// Atmospheric pressure, at least 1 kPa.
    #[arg(long, default_value = "101.325 kPa")]
    patm: String,
    /// Ambient temperature, 200 K to 1000 K.
    #[arg(long, default_value = "298.15 K")]
    t_amb: String,
    /// Fuel species.
    #[arg(long, default_value = "C3H8")]
    fuel: String,
    /// Print JSON (SI units, fractions) instead of text.
    #[arg(long)]
    json: bool,
}

/// Arguments of `analyze reservoir`.
#[derive(ClapArgs, Debug)]
pub struct ReservoirArgs {
    /// Reservoir volume, 0.1 mL to 1000 L (as simulate's `reservoir.volume`).
    #[arg(long)]
    volume: String,
    /// Pressure before.
    #[arg(long)]
    from: String,
    /// Pressure after (cooled to ambient). Below --from the reservoir empties: the energy is
    /// reported as released, with a warning (and --fuel-mass is refused).
    #[arg(long)]
    to: String,
    /// Ratio of specific heats of air: 1.4 by default, with which Riofrio & Barth's 2.48 J
    /// is reproduced (docs/models.md §10); `simulate`'s stored energy takes the gas model's
    /// dry air at the ambient temperature, 1.40077 at 298.15 K (0.1 % less energy), which
    /// `--gamma 1.40077` matches.
    #[arg(long, default_value_t = 1.4)]
    gamma: f64,
    /// Atmospheric pressure.
    #[arg(long, default_value = "101.325 kPa")]
    patm: String,
    /// Fuel burned, for the conversion efficiency (Eq. 24): 1 ng to 1000 kg.
    #[arg(long)]
    fuel_mass: Option<String>,
    /// Fuel lower heating value (per kg of fuel, positive) [default: propane from the gas model].
    #[arg(long)]
    lhv: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn q(name: &str, text: &str, d: Dimension) -> Result<f64, Failure> {
    parse_as(text, d).map_err(|e| bad(name, text, e.to_string()))
}

fn check_gamma(name: &str, g: f64) -> Result<f64, Failure> {
    if g.is_finite() && g > 1.0 && g < 2.0 {
        Ok(g)
    } else {
        Err(Failure::input(format!(
            "--{name} = {g}: must lie in (1, 2)"
        )))
    }
}

/// Gas-model values for a stoichiometric charge of `fuel` in dry air at `t_amb`.
struct GasDefaults {
    gamma_air: f64,
    r_air: f64,
    r_mix: f64,
    r_e: f64,
    t_aft: f64,
    lhv: f64,
    afr: f64,
    nasa: IdealGasMixture,
    products: Vec<f64>,
}

fn gas_defaults(fuel: &str, t_amb: f64, patm: f64) -> Result<GasDefaults, Failure> {
    let set = SpeciesSet::builtin();
    // a fuel that is no built-in species, or one that burns nothing, is the option's fault
    let bad_fuel = |e: &dyn std::fmt::Display| {
        bad(
            "fuel",
            fuel,
            format!(
                "{e}; the fuels are built-in species: {}",
                freepiston::fpc::FUELS
            ),
        )
    };
    let f = set.require(fuel).map_err(|e| bad_fuel(&e))?;
    let gas_err = |e: freepiston_gas::GasError| Failure::run(format!("gas model: {e}"));
    let air = set
        .mass_fractions_from_moles(&dry_air_mole_fractions())
        .map_err(gas_err)?;
    // (a species that burns nothing is the option's fault: exit 2, naming it)
    let afr = stoichiometric_air_fuel_ratio(&set, f, &air).map_err(|e| bad_fuel(&e))?;
    let lhv = lower_heating_value(&set, f).map_err(gas_err)?;
    let mut charge: Vec<f64> = air.iter().map(|a| a * afr / (afr + 1.0)).collect();
    charge[f] += 1.0 / (afr + 1.0);
    let products = complete_combustion(&set, &charge).map_err(gas_err)?;
    let nasa = IdealGasMixture::new(set);
    let flame = adiabatic_flame_temperature(&nasa, &charge, t_amb, patm, Constraint::Volume)
        .map_err(gas_err)?;
    Ok(GasDefaults {
        gamma_air: nasa.gamma(&air, t_amb),
        r_air: nasa.gas_constant(&air),
        r_mix: nasa.gas_constant(&charge),
        r_e: nasa.gas_constant(&products),
        t_aft: flame.temperature,
        lhv,
        afr,
        nasa,
        products,
    })
}

/// Highest combustion and supply pressure `analyze fpc` accepts [Pa]: 100 MPa. The closed
/// forms treat both gases as ideal, and at 100 MPa and 3000 K the covolume of nitrogen
/// (b ≈ 39 cm³/mol) already puts the compressibility at Z ≈ 1 + bp/(RT) ≈ 1.16; combustion
/// pressures of engines stay below ~30 MPa. (Far above it the closed forms also leave physics:
/// at P_e0 = 10 GPa Eq. 2 gives η_KE > 100 %.)
const FPC_MAX_PRESSURE: f64 = freepiston::scenario::fpc::MAX_PRESSURE;
/// Lowest atmospheric pressure `analyze fpc` accepts [Pa]: 1 kPa, the atmosphere at ~30 km
/// (the full-expansion ratio (P_e0/P_atm)^(1/γ_e) grows without bound as P_atm falls).
const FPC_MIN_PATM: f64 = 1e3;
/// Ambient temperatures `analyze fpc` accepts [K]: from 200 K, where the NASA-7 fits of the
/// gas model start, to 1000 K (a fuel–air charge hotter than that autoignites in
/// milliseconds, so it is no ambient state).
const FPC_T_AMB: (f64, f64) = (200.0, 1000.0);
/// Highest flame temperature [K]: the upper end of the gas model's NASA-7 fits, which the
/// work-equivalent γ_e is computed over.
const FPC_MAX_T_AFT: f64 = 6000.0;

/// The hint for an option given as a bare number, which is read in SI units:
/// `a bare number is read in Pa, so 3548 is 3548 Pa: give a unit, e.g. 3548kPa` (`unit` is
/// the unit of the example). `None` if `text` has a unit.
fn bare_number_hint(text: &str, value: f64, d: Dimension, unit: &str) -> Option<String> {
    let bare = freepiston_units::parse_quantity(text)
        .is_ok_and(|q| q.dimension == Dimension::DIMENSIONLESS);
    bare.then(|| {
        format!(
            "a bare number is read in {}, so {text} is {}: give a unit, e.g. {}",
            d.si_unit(),
            format_si(value, d),
            example_in(text, value, d, unit)
        )
    })
}

/// The example of a bare number's hint: the digits typed with `unit` after them, and where the
/// value read is itself a plausible number of `unit` (0.001 to 10 000 of it), that value too, so
/// that the hint is right whichever way the number was meant (a bare `1.05e-6` for a fuel mass
/// is already 1.05 mg in kg, and `1.05e-6mg` alone would be a million times less).
fn example_in(text: &str, value: f64, d: Dimension, unit: &str) -> String {
    let typed = format!("{text}{unit}");
    match freepiston_units::parse_as(&format!("1{unit}"), d) {
        Ok(one) if one > 0.0 && (one - 1.0).abs() > 1e-12 => {
            let read = value / one;
            if (1e-3..=1e4).contains(&read.abs()) {
                format!(
                    "{typed} if {text} was meant in {unit} (the value read is {}{unit})",
                    tidy_number(read)
                )
            } else {
                typed
            }
        }
        _ => typed,
    }
}

/// A number with at most six significant digits, without trailing zeros.
fn tidy_number(v: f64) -> String {
    let s = format!("{v:.6e}");
    s.parse::<f64>().map_or(s, |x| format!("{x}"))
}

/// Check the inputs of `analyze fpc` before the gas model sees them: each message names the
/// option, the value given and what is allowed.
fn fpc_check(a: &FpcArgs, pe0: f64, ps: f64, patm: f64, t_amb: f64) -> Result<(), Failure> {
    use Dimension as D;
    let p = |v: f64| format_si(v, D::PRESSURE);
    if patm.is_nan() || patm < FPC_MIN_PATM {
        return Err(bad(
            "patm",
            &a.patm,
            format!(
                "must be at least {} (the atmosphere at ~30 km)",
                p(FPC_MIN_PATM)
            ),
        ));
    }
    if !(FPC_T_AMB.0..=FPC_T_AMB.1).contains(&t_amb) {
        return Err(bad(
            "t-amb",
            &a.t_amb,
            format!(
                "must lie between {} K (where the gas model's NASA-7 fits start) and {} K",
                FPC_T_AMB.0, FPC_T_AMB.1
            ),
        ));
    }
    for (name, text, v, why) in [
        (
            "pe0",
            &a.pe0,
            pe0,
            "the closed forms expand the combustion gas to the atmosphere",
        ),
        (
            "ps",
            &a.ps,
            ps,
            "the compressor fills the supply from the atmosphere, so a supply at or below the \
             atmosphere takes no compressed air and stores no energy (Eq. 5)",
        ),
    ] {
        // (each bound with its own reason; a bare number is read in Pa)
        if v.is_nan() || v <= patm {
            return Err(bad(
                name,
                text,
                format!(
                    "must lie above --patm = {}: {why}{}",
                    p(patm),
                    bare_number_hint(text, v, D::PRESSURE, "kPa")
                        .map(|h| format!("; {h}"))
                        .unwrap_or_default()
                ),
            ));
        }
        if v > FPC_MAX_PRESSURE {
            return Err(bad(
                name,
                text,
                format!(
                    "must be at most {} (the closed forms treat the gases as ideal, which fails \
                     at such pressures)",
                    p(FPC_MAX_PRESSURE)
                ),
            ));
        }
    }
    Ok(())
}

/// The efficiencies of a result, refused if one exceeds 100 %: more energy out than in means
/// the inputs contradict each other (e.g. a low --gamma-e with a hot --t-aft).
fn check_efficiencies(res: &rb::FpcAnalysis) -> Result<(), Failure> {
    for (name, eq, v) in [
        ("eta_ke", "Eq. 2", res.eta_ke),
        ("eta_pe", "Eq. 7", res.eta_pe),
        ("eta_invest", "Eq. 8", res.eta_invest),
        ("eta_sys", "Eq. 10", res.eta_sys),
    ] {
        if !(v.is_finite() && v <= 1.0) {
            return Err(Failure::input(format!(
                "{name} ({eq}) = {:.2} % exceeds 100 %: the inputs are inconsistent (check \
                 --pe0, --t-aft, --gamma and --gamma-e)",
                v * 100.0
            )));
        }
    }
    Ok(())
}

fn fpc(a: FpcArgs) -> Result<(), Failure> {
    use Dimension as D;
    let pe0 = q("pe0", &a.pe0, D::PRESSURE)?;
    let ps = q("ps", &a.ps, D::PRESSURE)?;
    let patm = q("patm", &a.patm, D::PRESSURE)?;
    let t_amb = q("t-amb", &a.t_amb, D::TEMPERATURE)?;
    fpc_check(&a, pe0, ps, patm, t_amb)?;
    let t_aft = match &a.t_aft {
        Some(t) => {
            let v = q("t-aft", t, D::TEMPERATURE)?;
            if !(v > t_amb && v <= FPC_MAX_T_AFT) {
                return Err(bad(
                    "t-aft",
                    t,
                    format!(
                        "must lie above --t-amb = {} (a flame is hotter than the charge it \
                         burns) and at most {FPC_MAX_T_AFT} K (the gas model's range)",
                        a.t_amb
                    ),
                ));
            }
            Some(v)
        }
        None => None,
    };
    let g = gas_defaults(&a.fuel, t_amb, patm)?;
    let t_aft = t_aft.unwrap_or(g.t_aft);
    let gamma = match a.gamma {
        Some(v) => check_gamma("gamma", v)?,
        None => g.gamma_air,
    };
    let gamma_e = match a.gamma_e {
        Some(v) => check_gamma("gamma-e", v)?,
        None => freepiston::fpc::work_equivalent_exponent(&g.nasa, &g.products, t_aft, pe0, patm),
    };
    let design = FpcDesign {
        pe0,
        ps,
        patm,
        t_amb,
        gamma,
        gamma_e,
        r_air: g.r_air,
        r_e: g.r_e,
        r_mix: g.r_mix,
        t_aft,
        e: rb::specific_energy_of_mixture(g.lhv, g.afr),
        k: g.afr / (g.afr + 1.0),
    };
    let res = design.analyze().map_err(Failure::input)?;
    check_efficiencies(&res)?;
    // (above 100 % is refused above; below 0 % is warned of, as `simulate` warns of its
    // closed forms: in the JSON as `warnings`, and on the terminal either way)
    let warnings = crate::simulate::closed_form_range_warnings("", &design, &res);
    if a.json {
        let mut v = serde_json::to_value(&res).map_err(Failure::run)?;
        v["inputs"] = serde_json::to_value(&design).map_err(Failure::run)?;
        v["warnings"] = json!(warnings);
        for w in &warnings {
            eprintln!("warning: {w}");
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(Failure::run)?
        );
    } else {
        let p = |v: f64| format_si(v, D::PRESSURE);
        println!("Riofrio & Barth closed forms (docs/models.md §10)");
        println!(
            "  inputs: P_e0 = {}, P_s = {}, P_atm = {}, T_amb = {:.2} K",
            p(pe0),
            p(ps),
            p(patm),
            t_amb
        );
        println!(
            "          T_AFT = {t_aft:.1} K, gamma = {gamma:.4}, gamma_e = {gamma_e:.4}, R_air = {:.2}, R_e = {:.2}, R_mix = {:.2} J/(kg K)",
            g.r_air, g.r_e, g.r_mix
        );
        println!(
            "          e = {:.1} kJ/kg mixture (LHV {:.2} MJ/kg, AFR {:.2})",
            design.e / 1e3,
            g.lhv / 1e6,
            g.afr
        );
        println!("  eta_ke      (Eq. 2)  {:>8.2} %", res.eta_ke * 100.0);
        println!("  eta_pe      (Eq. 7)  {:>8.2} %", res.eta_pe * 100.0);
        println!("  eta_invest  (Eq. 8)  {:>8.2} %", res.eta_invest * 100.0);
        println!("  eta_sys     (Eq. 10) {:>8.2} %", res.eta_sys * 100.0);
        for w in &warnings {
            println!("  warning: {w}");
        }
        println!("  V_e0/V_c0   (Eq. 9)  {:>10.5}", res.volume_ratio);
        println!("  V_ef/V_e0            {:>10.3}", res.expansion_ratio);
        println!(
            "  P_inj       (Eq. 20) {:>12} (T_inj = T_amb)",
            p(res.p_inj)
        );
    }
    Ok(())
}

/// Accepted `analyze reservoir --fuel-mass` [kg]: 1 ng to 1000 kg.
const FUEL_MASS_RANGE: (f64, f64) = (1e-12, 1e3);

/// Why `analyze reservoir` warns about or refuses its pressures.
#[derive(Debug, thiserror::Error)]
enum ReservoirError {
    /// `--to` is below `--from`: the reservoir empties and Eq. 5 gives a negative "stored"
    /// energy (energy the reservoir gives up, e.g. to an actuator).
    #[error(
        "--to = {to} is below --from = {from}: the reservoir empties, so it releases \
         {released:.4} J rather than storing it (the energy stored, Eq. 5, is negative)"
    )]
    Emptying {
        /// `--from`, formatted.
        from: String,
        /// `--to`, formatted.
        to: String,
        /// The energy given up [J] (positive).
        released: f64,
    },
}

/// The lower heating value of propane from the gas model [J/kg].
fn propane_lhv() -> Result<f64, Failure> {
    let set = SpeciesSet::builtin();
    let f = set.require("C3H8").map_err(Failure::run)?;
    lower_heating_value(&set, f).map_err(|e| Failure::run(format!("gas model: {e}")))
}

/// `analyze reservoir`: the Eq. 5 energy change of a fixed reservoir between two pressures.
/// An emptying reservoir (`--to` below `--from`) is reported as energy released, with a
/// warning; with `--fuel-mass` it is refused, since η_total of energy given up is meaningless.
fn reservoir(a: ReservoirArgs) -> Result<(), Failure> {
    use Dimension as D;
    let v = q("volume", &a.volume, D::VOLUME)?;
    let p1 = q("from", &a.from, D::PRESSURE)?;
    let p2 = q("to", &a.to, D::PRESSURE)?;
    let patm = q("patm", &a.patm, D::PRESSURE)?;
    let gamma = check_gamma("gamma", a.gamma)?;
    // every quantity given as a bare number is read in SI units, which a bench's "186.6" (mL),
    // "235" (kPa) or "1.05" (mg) is not: say so for each, before any refusal
    let fuel_mass = a
        .fuel_mass
        .as_deref()
        .map(|t| q("fuel-mass", t, D::MASS).map(|m| (t, m)))
        .transpose()?;
    let lhv_given = a
        .lhv
        .as_deref()
        .map(|t| q("lhv", t, D::SPECIFIC_ENERGY).map(|l| (t, l)))
        .transpose()?;
    let mut quantities = vec![
        ("volume", a.volume.as_str(), v, D::VOLUME, "mL"),
        ("from", a.from.as_str(), p1, D::PRESSURE, "kPa"),
        ("to", a.to.as_str(), p2, D::PRESSURE, "kPa"),
        ("patm", a.patm.as_str(), patm, D::PRESSURE, "kPa"),
    ];
    if let Some((t, m)) = fuel_mass {
        quantities.push(("fuel-mass", t, m, D::MASS, "mg"));
    }
    if let Some((t, l)) = lhv_given {
        quantities.push(("lhv", t, l, D::SPECIFIC_ENERGY, "MJ/kg"));
    }
    for (n, text, x, d, unit) in &quantities {
        if let Some(h) = bare_number_hint(text, *x, *d, unit) {
            eprintln!("warning: --{n} {text}: {h}");
        }
    }
    // the fuel mass and heating value as given (a unit of the wrong kind is refused above,
    // with or without the other); a value that is not positive is echoed as written
    for (n, given) in [("fuel-mass", fuel_mass), ("lhv", lhv_given)] {
        if let Some((text, x)) = given {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(n, text, "must be greater than zero"));
            }
        }
    }
    for (n, x, d) in [
        ("volume", v, D::VOLUME),
        ("from", p1, D::PRESSURE),
        ("to", p2, D::PRESSURE),
        ("patm", patm, D::PRESSURE),
    ] {
        if x.is_nan() || x <= 0.0 {
            return Err(Failure::input(format!(
                "--{n} = {}: must be greater than zero",
                format_si(x, d)
            )));
        }
    }
    // a vessel's volume, as `simulate` takes `reservoir.volume` (1e300 m^3 "stored" 3e304 J)
    let (v_lo, v_hi) = freepiston::scenario::fpc::RESERVOIR_VOLUME_RANGE;
    if !(v_lo..=v_hi).contains(&v) {
        return Err(bad(
            "volume",
            &a.volume,
            format!(
                "must lie between {} and {} (a vessel's volume, as simulate's reservoir.volume)",
                format_si(v_lo, D::VOLUME),
                format_si(v_hi, D::VOLUME)
            ),
        ));
    }
    // a fuel burned, from far below a micro engine's cycle (some 10 µg) to far beyond the heat
    // of the most a reservoir stores (1000 L at 100 MPa: 215 MJ, 4.6 kg of propane's); 1e-300
    // kg printed a 300-digit efficiency
    if let Some((text, m)) = fuel_mass {
        if !(FUEL_MASS_RANGE.0..=FUEL_MASS_RANGE.1).contains(&m) {
            return Err(bad(
                "fuel-mass",
                text,
                format!(
                    "must lie between {} and {} (the fuel burned to fill the reservoir)",
                    format_si(FUEL_MASS_RANGE.0, D::MASS),
                    format_si(FUEL_MASS_RANGE.1, D::MASS)
                ),
            ));
        }
    }
    // the ideal gas of Eq. 5, as `analyze fpc` takes it: pressures up to FPC_MAX_PRESSURE
    // (1e30 Pa "released" 4.7e26 J), an atmosphere from FPC_MIN_PATM
    for (n, x) in [("from", p1), ("to", p2)] {
        if x > FPC_MAX_PRESSURE {
            return Err(Failure::input(format!(
                "--{n} = {}: must be at most {} (the air is an ideal gas here, which fails at such pressures)",
                format_si(x, D::PRESSURE),
                format_si(FPC_MAX_PRESSURE, D::PRESSURE)
            )));
        }
    }
    if patm < FPC_MIN_PATM {
        return Err(Failure::input(format!(
            "--patm = {}: must be at least {} (the atmosphere at ~30 km)",
            format_si(patm, D::PRESSURE),
            format_si(FPC_MIN_PATM, D::PRESSURE)
        )));
    }
    // Eq. 5 is the energy of air compressed above the atmosphere (below it, it is not even
    // monotonic in the pressure, so "stored" and "released" would lose their meaning)
    for (n, x) in [("from", p1), ("to", p2)] {
        if x < patm {
            return Err(Failure::input(format!(
                "--{n} = {}: must be at least the atmospheric pressure --patm = {} (Eq. 5 is \
                 the energy of air compressed above it)",
                format_si(x, D::PRESSURE),
                format_si(patm, D::PRESSURE)
            )));
        }
    }
    let e = rb::reservoir_energy_change(v, p1, p2, patm, gamma);
    let emptying = p2 < p1;
    let mut out = json!({ "energy_stored": e, "volume": v, "p_from": p1, "p_to": p2, "patm": patm, "gamma": gamma });
    let mut eta = None;
    if emptying {
        let err = ReservoirError::Emptying {
            from: format_si(p1, D::PRESSURE),
            to: format_si(p2, D::PRESSURE),
            released: -e,
        };
        if a.fuel_mass.is_some() {
            return Err(Failure::input(format!(
                "{err}; with --fuel-mass there is no stored energy to set against the fuel \
                 (Eq. 24), so --to must be at least --from"
            )));
        }
        eprintln!("warning: {err}");
    }
    if let Some((_, m)) = fuel_mass {
        let lhv = match lhv_given {
            Some((_, l)) => l,
            None => propane_lhv()?,
        };
        let et = rb::eta_total(e, m, lhv);
        // more pneumatic energy than the fuel's heat: the fuel mass or the LHV is wrong
        if !(et.is_finite() && et <= 1.0) {
            // (with units and 4 digits: a tiny --lhv gave "0.000000 J" and "inf %")
            let percent = et * 100.0;
            let would_be = if percent.is_finite() {
                format!("{} %", format_si(percent, D::DIMENSIONLESS))
            } else {
                "infinite".to_string()
            };
            return Err(Failure::input(format!(
                "--fuel-mass = {} with --lhv = {}: the fuel holds {}, less than the {} stored, \
                 so eta_total would be {would_be} (it cannot exceed 100 %)",
                a.fuel_mass.as_deref().unwrap_or_default(),
                a.lhv.clone().unwrap_or_else(|| format!(
                    "{} (propane, the default)",
                    format_si(lhv, D::SPECIFIC_ENERGY)
                )),
                format_si(m * lhv, D::ENERGY),
                format_si(e, D::ENERGY)
            )));
        }
        out["eta_total"] = json!(et);
        out["fuel_mass"] = json!(m);
        out["lhv"] = json!(lhv);
        eta = Some(et);
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(Failure::run)?
        );
    } else {
        // the inputs echoed as given, not rounded to four digits (`--from 222.75kPa` read
        // "222.8 kPa")
        let exact = freepiston_units::format_exact;
        println!(
            "Reservoir of {} from {} to {} (gamma = {gamma}, P_atm = {}):",
            exact(v, D::VOLUME),
            exact(p1, D::PRESSURE),
            exact(p2, D::PRESSURE),
            exact(patm, D::PRESSURE)
        );
        if emptying {
            println!(
                "  energy released (Eq. 5)    {:.6} J (the reservoir empties: energy stored {e:.6} J)",
                -e
            );
        } else {
            println!("  energy stored (Eq. 5)      {e:.6} J");
        }
        if let Some(et) = eta {
            println!("  eta_total (Eq. 24)         {:.3} %", et * 100.0);
        }
    }
    Ok(())
}

/// Run an `analyze` subcommand.
pub fn run(a: Analyze) -> Result<(), Failure> {
    // another command's folder, noted once this analysis has written its files beside it
    let beside = a.out().and_then(|(out, quiet)| {
        let manifest = freepiston_sweep::results::MANIFEST;
        let held = if out.join(manifest).exists() {
            format!("a sweep ({manifest})")
        } else {
            let (kind, files) = freepiston_sweep::run::other_run(out)?;
            format!("{} ({})", kind.what(), files.join(", "))
        };
        Some((out.to_path_buf(), held, quiet))
    });
    let done = run_analysis(a);
    if let (Ok(()), Some((out, held, false))) = (&done, beside) {
        eprintln!(
            "note: {} holds {held}; this analysis wrote its files beside it",
            out.display(),
        );
    }
    done
}

impl Analyze {
    /// The output folder, and whether the analysis was asked to be quiet (`None` for the
    /// closed forms, which print only).
    fn out(&self) -> Option<(&std::path::Path, bool)> {
        match self {
            Analyze::Fpc(_) | Analyze::Reservoir(_) => None,
            Analyze::PerformanceMap(a) => Some((&a.out, false)),
            Analyze::Leakage(a) => Some((&a.out, false)),
            Analyze::OperatingRange(a) => Some(a.out()),
            Analyze::ReedValve(a) => Some(a.out()),
            Analyze::SpeedMap(a) => Some(a.out()),
        }
    }
}

fn run_analysis(a: Analyze) -> Result<(), Failure> {
    match a {
        Analyze::Fpc(a) => fpc(a),
        Analyze::Reservoir(a) => reservoir(a),
        Analyze::PerformanceMap(a) => performance_map(a),
        Analyze::Leakage(a) => leakage(a),
        Analyze::OperatingRange(a) => crate::hcci_analyses::operating_range_cmd(a),
        Analyze::ReedValve(a) => crate::hcci_analyses::reed_valve_cmd(a),
        Analyze::SpeedMap(a) => crate::hcci_analyses::speed_map_cmd(a),
    }
}

/// Fig. 3 of Tian et al.: the bore that gives the target power at each speed, for several
/// compression ratios, from the corrected performance estimate (models.md §1) with kerosene
/// (F_S = 1/14.8, e_c = 43.1 MJ/kg), Φ = 1, η_m = 1 and Taylor's charging efficiency.
fn performance_map(a: PerformanceMapArgs) -> Result<(), Failure> {
    use freepiston_analysis::tian::{bore_for_power, PerformanceInputs};
    use freepiston_report::{write_figure, Figure, Panel, Series, Table};
    let power = positive("power", &a.power, Dimension::POWER)?;
    // the largest reciprocating engines, marine two-strokes, make ~80 MW
    if power > 100e6 {
        return Err(bad(
            "power",
            &a.power,
            "must be at most 100 MW (the largest reciprocating engines make ~80 MW)",
        ));
    }
    // (1e-30 W was mapped to bores of femtometres, shown as 0.00 mm)
    if power < 1e-3 {
        return Err(bad(
            "power",
            &a.power,
            "must be at least 1 mW (the smallest engines make watts)",
        ));
    }
    // a bare speed is refused: the map is drawn in Hz, the speed studies read one as rpm, and
    // "3000" read as Hz was 180 000 rpm without a word
    for (option, typed) in [("speed-min", &a.speed_min), ("speed-max", &a.speed_max)] {
        if let Some(t) = typed.as_deref().filter(|t| t.trim().parse::<f64>().is_ok()) {
            let t = t.trim();
            return Err(bad(
                option,
                t,
                format!(
                    "give a unit, \"{t} rpm\" or \"{t} Hz\" (a bare number is refused here: the map's axis is in Hz, the speed studies read a bare number as rpm)"
                ),
            ));
        }
    }
    let (f_lo, f_hi) = speed_range(
        (&a.speed_min, MAP_SPEED_MIN),
        (&a.speed_max, MAP_SPEED_MAX),
        "Hz",
    )?;
    // (engines' stroke-to-bore ratios lie from about 0.5 to 3.5; 1e-30 gave bores of 1e8 m)
    if !(a.aspect_ratio.is_finite() && (0.1..=10.0).contains(&a.aspect_ratio)) {
        return Err(bad(
            "aspect-ratio",
            format_si(a.aspect_ratio, Dimension::DIMENSIONLESS),
            "must lie between 0.1 and 10 (a stroke-to-bore ratio: engines' lie from about 0.5 to 3.5)",
        ));
    }
    // a fraction or a percentage, as the other fractions are read
    let eta_indicated = q("eta-indicated", &a.eta_indicated, Dimension::DIMENSIONLESS)?;
    if !(eta_indicated > 0.0 && eta_indicated <= 1.0) {
        return Err(bad(
            "eta-indicated",
            &a.eta_indicated,
            "must lie in (0, 1] (a fraction, or a percentage such as 24.4%)",
        ));
    }
    let mut rs = Vec::new();
    for part in a.compression_ratios.split(',') {
        let r: f64 = part.trim().parse().map_err(|_| {
            bad(
                "compression-ratios",
                &a.compression_ratios,
                format!("`{}` is not a number (e.g. 6,8,10,15)", part.trim()),
            )
        })?;
        if !(r.is_finite() && r > 1.0 && r <= 100.0) {
            return Err(bad(
                "compression-ratios",
                &a.compression_ratios,
                format!(
                    "{} must be greater than 1 and at most 100 (as the speed studies take it)",
                    part.trim()
                ),
            ));
        }
        if rs.contains(&r) {
            return Err(bad(
                "compression-ratios",
                &a.compression_ratios,
                format!("{} is given twice", part.trim()),
            ));
        }
        rs.push(r);
    }
    // log-spaced in Hz, the unit of the figure, with the ends exactly as given; the rpm column
    // is rounded to 12 digits (`speed_rpm`), so that a speed given in rpm comes out as given
    let n = 60;
    let speeds: Vec<f64> = (0..n)
        .map(|i| match i {
            i if i == n - 1 => f_hi,
            i => f_lo * (f_hi / f_lo).powf(i as f64 / (n - 1) as f64),
        })
        .collect();
    let mut table = Table::new();
    table
        .push("speed [Hz]", speeds.clone())
        .map_err(Failure::run)?;
    table
        .push(
            "speed [rpm]",
            speeds.iter().map(|&f| speed_rpm(f)).collect(),
        )
        .map_err(Failure::run)?;
    let mut panel = Panel::new("", "speed [Hz]", "bore for the target power [mm]");
    panel.log_x = true;
    panel.log_y = true;
    for &r in &rs {
        let mut base = PerformanceInputs::tian_design_point(r);
        base.aspect_ratio = a.aspect_ratio;
        base.eta_indicated = eta_indicated;
        let bores: Vec<f64> = speeds
            .iter()
            .map(|&f| bore_for_power(power, f, r, &base))
            .collect();
        table
            .push(format!("bore r={r} [m]"), bores.clone())
            .map_err(Failure::run)?;
        panel = panel.with_series(Series::new(
            format!("r = {r}"),
            speeds.clone(),
            bores.iter().map(|b| b * 1e3).collect(),
        ));
    }
    crate::out_folder(&a.out)?;
    table
        .write_csv(&a.out.join("performance_map.csv"))
        .map_err(Failure::run)?;
    write_figure(
        &Figure::new(format!(
            "Bore for {} indicated, S/B = {}, η_i = {} (cf. Tian et al. Fig. 3)",
            format_si(power, Dimension::POWER),
            a.aspect_ratio,
            eta_indicated
        ))
        .with_panel(panel),
        &a.out.join("performance_map"),
    )
    .map_err(Failure::run)?;
    // the map's own headline: each ratio's bore at both ends of the speed range
    for &r in &rs {
        let mut base = PerformanceInputs::tian_design_point(r);
        base.aspect_ratio = a.aspect_ratio;
        base.eta_indicated = eta_indicated;
        println!(
            "bore for {}, r = {r}: {:.2} mm at {} to {:.2} mm at {}",
            format_si(power, Dimension::POWER),
            bore_for_power(power, f_lo, r, &base) * 1e3,
            format_si(f_lo, Dimension::FREQUENCY),
            bore_for_power(power, f_hi, r, &base) * 1e3,
            format_si(f_hi, Dimension::FREQUENCY),
        );
    }
    // the paper's check (Fig. 3: about 7 mm for 30 W at 20 000 rpm and r = 10), where the map
    // holds that point
    let f_paper = 1e6 / 3000.0;
    if (power - 30.0).abs() < 1e-9 && rs.contains(&10.0) && (f_lo..=f_hi).contains(&f_paper) {
        let mut base = PerformanceInputs::tian_design_point(10.0);
        base.aspect_ratio = a.aspect_ratio;
        base.eta_indicated = eta_indicated;
        println!(
            "bore for 30 W at 333.3 Hz (20 000 rpm), r = 10: {:.2} mm (paper: about 7 mm)",
            bore_for_power(power, f_paper, 10.0, &base) * 1e3
        );
    }
    println!(
        "wrote {}/performance_map.csv, .png and .svg",
        a.out.display()
    );
    Ok(())
}

/// Tian et al. Figs 4 and 5 from the motored engine of `freepiston::motored`.
///
/// Every option is read and checked before anything is computed, and a library parameter
/// error is reported under the option that set it (`--land`, not `land_length`). The sweep's
/// speeds are written in rpm through [`speed_rpm`], so that a speed asked for in rpm (its ends)
/// is written exactly. A pressure peak far from TDC (leakage faster than the compression, e.g. a
/// 500 µm gap; [`freepiston::motored::PEAK_NEAR_TDC`]) is named on stderr, and
/// leakage_speed.csv gives every speed's peak angle.
fn leakage(a: LeakageArgs) -> Result<(), Failure> {
    use freepiston::motored::{motored_cycle, MotoredEngine, PEAK_NEAR_TDC};
    use freepiston_report::{write_csv_rows, write_figure, Figure, Panel, Series, Table};
    use Dimension as D;
    let gap = q("gap", &a.gap, D::LENGTH)?;
    let gap_bdc = match &a.gap_bdc {
        Some(g) => q("gap-bdc", g, D::LENGTH)?,
        None => gap,
    };
    let base = MotoredEngine {
        bore: q("bore", &a.bore, D::LENGTH)?,
        stroke: q("stroke", &a.stroke, D::LENGTH)?,
        compression_ratio: a.compression_ratio,
        speed: 1.0,
        gap_tdc: gap,
        gap_bdc,
        land_length: q("land", &a.land, D::LENGTH)?,
        oil_sealing: a.oil_sealing,
        wall_temperature: q("wall-temperature", &a.wall_temperature, D::TEMPERATURE)?,
        heat_transfer: !a.adiabatic,
        ambient_pressure: 101_325.0,
        ambient_temperature: 298.15,
        cycles: 3,
    };
    base.validate().map_err(|e| {
        crate::hcci_analyses::option_of_typed(
            e,
            &[
                ("bore", Some(a.bore.as_str())),
                ("stroke", Some(a.stroke.as_str())),
                ("gap", Some(a.gap.as_str())),
                ("gap-bdc", a.gap_bdc.as_deref()),
                ("land", Some(a.land.as_str())),
                ("wall-temperature", Some(a.wall_temperature.as_str())),
            ],
        )
    })?;
    let speed = engine_speed("speed", &a.speed, "rpm")?;
    let (lo, hi) = speed_range(
        (&a.speed_min, LEAKAGE_SPEED_MIN),
        (&a.speed_max, LEAKAGE_SPEED_MAX),
        "rpm",
    )?;
    let engine = |speed: f64, gap: f64, gap_bdc: f64| MotoredEngine {
        speed,
        gap_tdc: gap,
        gap_bdc,
        ..base.clone()
    };
    crate::out_folder(&a.out)?;
    // Fig. 4: one trace with the leakage model and one sealed
    let with = motored_cycle(&engine(speed, gap, gap_bdc)).map_err(option_of)?;
    let sealed = motored_cycle(&engine(speed, 0.0, 0.0)).map_err(option_of)?;
    let mut t = Table::new();
    t.push("crank_angle [deg]", with.crank_angle.clone())
        .map_err(Failure::run)?;
    t.push("pressure_with_leakage [Pa]", with.pressure.clone())
        .map_err(Failure::run)?;
    // both traces are sampled at the same crank angles (every half degree)
    t.push("pressure_sealed [Pa]", sealed.pressure.clone())
        .map_err(Failure::run)?;
    t.push("volume [m^3]", with.volume.clone())
        .map_err(Failure::run)?;
    t.write_csv(&a.out.join("leakage_trace.csv"))
        .map_err(Failure::run)?;
    // the sealed trace alone, as earlier releases wrote it
    let mut t = Table::new();
    t.push("crank_angle [deg]", sealed.crank_angle.clone())
        .map_err(Failure::run)?;
    t.push("pressure_sealed [Pa]", sealed.pressure.clone())
        .map_err(Failure::run)?;
    t.push("volume [m^3]", sealed.volume.clone())
        .map_err(Failure::run)?;
    t.write_csv(&a.out.join("leakage_trace_sealed.csv"))
        .map_err(Failure::run)?;
    let fig = Figure::new(format!(
        "Motored pressure, bore {}, {:.0} rpm (cf. Tian et al. Fig. 4)",
        a.bore,
        speed * 60.0
    ))
    .with_panel(
        Panel::new("", "crank angle from TDC [deg]", "cylinder pressure [kPa]")
            .with_series(Series::new(
                "with leakage",
                with.crank_angle.clone(),
                with.pressure.iter().map(|p| p * 1e-3).collect(),
            ))
            .with_series(Series::dashed(
                "sealed",
                sealed.crank_angle.clone(),
                sealed.pressure.iter().map(|p| p * 1e-3).collect(),
            )),
    );
    write_figure(&fig, &a.out.join("leakage_trace")).map_err(Failure::run)?;
    // Fig. 5: actual against geometric compression ratio over speed
    let n = 12;
    // (in Hz as before, so the runs are unchanged; written in rpm through `speed_rpm`)
    let speeds: Vec<f64> = (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect();
    // the speeds in parallel; one that fails is a row of empty cells, named on the terminal,
    // and the others are kept (only if every speed fails is the study the command's error)
    let cycles = freepiston_kinetics::ignition::parallel_map(&speeds, |&f| {
        motored_cycle(&engine(f, gap, gap_bdc))
    });
    if cycles.iter().all(Result::is_err) {
        if let Some(Err(e)) = cycles.into_iter().next() {
            return Err(option_of(e));
        }
        return Err(Failure::run("no speeds"));
    }
    let mut rows = Vec::new();
    let (mut rpm, mut act) = (Vec::new(), Vec::new());
    let mut far = Vec::new();
    let mut geo = 0.0;
    for (c, &f) in cycles.iter().zip(&speeds) {
        let n_rpm = speed_rpm(f);
        let c = match c {
            Ok(c) => c,
            Err(e) => {
                eprintln!(
                    "warning: at {n_rpm:.0} rpm the motored run failed: {e}; the speed's row of leakage_speed.csv is left empty (the others are kept)"
                );
                let mut row = vec![String::new(); 9];
                row[0] = format!("{n_rpm}");
                row[8] = "1".into();
                rows.push(row);
                continue;
            }
        };
        geo = c.compression_ratio_geometric;
        if !c.peak_near_tdc {
            far.push(format!("{n_rpm:.0}"));
        }
        rpm.push(n_rpm);
        act.push(c.compression_ratio_actual);
        rows.push(vec![
            format!("{n_rpm}"),
            format!("{}", c.compression_ratio_geometric),
            format!("{}", c.compression_ratio_actual),
            format!("{}", c.leaked_fraction),
            format!("{}", c.leaked_out_fraction),
            format!("{}", c.leaked_in_fraction),
            format!("{}", c.peak_pressure),
            format!("{}", c.peak_crank_angle),
            "0".into(),
        ]);
    }
    write_csv_rows(
        &a.out.join("leakage_speed.csv"),
        &[
            "speed [rpm]".into(),
            "compression_ratio_geometric [-]".into(),
            "compression_ratio_actual [-]".into(),
            "leaked_fraction [-]".into(),
            "leaked_out_fraction [-]".into(),
            "leaked_in_fraction [-]".into(),
            "peak_pressure [Pa]".into(),
            "peak_crank_angle [deg]".into(),
            "failed [0/1]".into(),
        ],
        &rows,
    )
    .map_err(Failure::run)?;
    let mut panel = Panel::new("", "speed [rpm]", "compression ratio [-]")
        .with_series(Series::new("actual", rpm, act))
        .with_hline(geo, "geometric (trapped)");
    panel.log_x = true;
    write_figure(
        &Figure::new("Actual compression ratio over speed, motored (cf. Tian et al. Fig. 5)")
            .with_panel(panel),
        &a.out.join("leakage_speed"),
    )
    .map_err(Failure::run)?;
    if !with.peak_near_tdc {
        eprintln!(
            "note: at {:.0} rpm the pressure peaks {:.1} deg {} TDC, more than \
             {PEAK_NEAR_TDC} deg: the gap lets the charge out faster than the piston compresses \
             it (at TDC {:.0} kPa), and the actual compression ratio is that of the peak, the \
             most the charge is compressed",
            speed * 60.0,
            with.peak_crank_angle.abs(),
            if with.peak_crank_angle < 0.0 {
                "before"
            } else {
                "after"
            },
            with.tdc_pressure * 1e-3
        );
    }
    if !far.is_empty() {
        eprintln!(
            "note: in leakage_speed.csv the pressure peaks more than {PEAK_NEAR_TDC} deg \
             from TDC at {} rpm (peak_crank_angle): there the gap lets the charge out faster \
             than the piston compresses it",
            far.join(", ")
        );
    }
    // (a sealed gap leaks a round-off's worth either way: printed as 0.00, not −0.00)
    let leaked_percent = match with.leaked_fraction * 100.0 {
        p if p.abs() < 5e-3 => 0.0,
        p => p,
    };
    let leak = if leaked_percent < 0.0 {
        format!(
            "a net {:.2} % of the charge flows in through the gap per cycle ({:.2} % out while the cylinder is above ambient, {:.2} % in below)",
            -leaked_percent,
            with.leaked_out_fraction * 100.0,
            with.leaked_in_fraction * 100.0
        )
    } else {
        // net: what leaks out while the cylinder is above ambient, less what flows back in
        // below it (a wide gap lets much of it back, so the net loss need not grow with it)
        format!(
            "a net {leaked_percent:.2} % of the charge leaks per cycle ({:.2} % out while the cylinder is above ambient, less {:.2} % back in below)",
            with.leaked_out_fraction * 100.0,
            with.leaked_in_fraction * 100.0
        )
    };
    println!(
        "at {:.0} rpm: peak {:.0} kPa with leakage, {:.0} kPa sealed; actual compression ratio {:.2} of {:.2} geometric (trapped where the port closes, at 90 % of the stroke of --compression-ratio {}); {leak}",
        speed * 60.0,
        with.peak_pressure * 1e-3,
        sealed.peak_pressure * 1e-3,
        with.compression_ratio_actual,
        with.compression_ratio_geometric,
        a.compression_ratio,
    );
    println!(
        "wrote {}/leakage_trace.csv (with leakage), leakage_trace_sealed.csv, leakage_trace.png/.svg and leakage_speed.csv/.png/.svg",
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The speed options have no clap default (so that a typed value equal to the default is
    /// still the user's own), so their help states the default: it must be the constant the
    /// command uses, each option its own.
    #[test]
    fn the_speed_options_help_states_the_defaults_they_use() {
        use crate::hcci_analyses::{
            OperatingRangeArgs, ReedValveArgs, SpeedMapArgs, OPERATING_RANGE_SPEEDS,
            REED_VALVE_SPEEDS, SPEED_MAP_SPEEDS,
        };
        let new = clap::Command::new;
        for (cmd, (lo, hi)) in [
            (
                LeakageArgs::augment_args(new("leakage")),
                (LEAKAGE_SPEED_MIN, LEAKAGE_SPEED_MAX),
            ),
            (
                PerformanceMapArgs::augment_args(new("performance-map")),
                (MAP_SPEED_MIN, MAP_SPEED_MAX),
            ),
            (
                OperatingRangeArgs::augment_args(new("operating-range")),
                OPERATING_RANGE_SPEEDS,
            ),
            (
                ReedValveArgs::augment_args(new("reed-valve")),
                REED_VALVE_SPEEDS,
            ),
            (
                SpeedMapArgs::augment_args(new("speed-map")),
                SPEED_MAP_SPEEDS,
            ),
        ] {
            let name = cmd.get_name().to_string();
            for (id, d) in [("speed_min", lo), ("speed_max", hi)] {
                let help = cmd
                    .get_arguments()
                    .find(|a| a.get_id() == id)
                    .and_then(|a| a.get_long_help().or(a.get_help()))
                    .map(ToString::to_string)
                    .unwrap_or_default();
                assert!(
                    help.ends_with(&format!("[default: {d}]")),
                    "{name} {id}: {help}"
                );
            }
            let mut cmd = cmd;
            let help = cmd.render_long_help().to_string();
            for d in [lo, hi] {
                assert!(help.contains(&format!("[default: {d}]")), "{d}: {help}");
            }
        }
    }
}
