//! Quantities with units for freepiston.
//!
//! Design files and command lines give physical quantities as strings such as `"7 mm"`,
//! `"3.5 MPa"`, `"8.314 J/(mol K)"` or `3548kPa`. This crate parses them into SI values
//! with a checked [`Dimension`], and formats SI values back into readable strings.
//!
//! No well-kept crate parses engineering unit strings into SI with dimension checking;
//! `uom` types quantities at compile time but does not parse them. Hence this small
//! hand-written parser.
//!
//! # Grammar
//!
//! `number [space] [unit expression]`. The number uses Rust `f64` syntax (optional sign,
//! exponent); `nan` and `inf` are rejected. A string that is only a number is taken as SI
//! (see [`parse_as`]). A unit expression is a product of factors separated by spaces, `*`
//! or `·`, with at most one `/`; everything after the `/` is the denominator, which may be
//! parenthesised (`J/(kg K)`). Factors take exponents `^2`, `^-1`, `²`, `³`, `⁻¹`.
//!
//! Units: `m g s K mol N Pa bar J cal W Hz L l` (these take SI prefixes `Y`…`y`, with `µ`,
//! `μ` or `u` for micro, but no hecto/deca), and `min h in inch ft lb lbm lbf psi atm rpm
//! cc % ppm`. `cal` is the thermochemical calorie (4.184 J); `rpm` is one cycle per minute.
//! `degC`/`°C` is an offset unit, accepted only alone (`"25 degC"` is 298.15 K).
//!
//! ```
//! use freepiston_units::{format_si, parse_as, Dimension};
//! let p = parse_as("3.5 MPa", Dimension::PRESSURE).unwrap();
//! assert_eq!(p, 3.5e6);
//! assert_eq!(format_si(p, Dimension::PRESSURE), "3.5 MPa");
//! assert!(parse_as("7 mm", Dimension::PRESSURE).is_err());
//! ```
#![warn(missing_docs)]

use std::fmt;
use std::ops::{Div, Mul};
use std::str::FromStr;

/// Exponents of the SI base dimensions (length, mass, time, temperature, amount).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dimension {
    /// Exponent of length (m).
    pub length: i8,
    /// Exponent of mass (kg).
    pub mass: i8,
    /// Exponent of time (s).
    pub time: i8,
    /// Exponent of thermodynamic temperature (K).
    pub temperature: i8,
    /// Exponent of amount of substance (mol).
    pub amount: i8,
}

type D = Dimension;

impl Dimension {
    /// Pure number (ratios, efficiencies, `%`).
    pub const DIMENSIONLESS: D = D::new(0, 0, 0, 0, 0);
    /// m
    pub const LENGTH: D = D::new(1, 0, 0, 0, 0);
    /// m²
    pub const AREA: D = D::new(2, 0, 0, 0, 0);
    /// m³
    pub const VOLUME: D = D::new(3, 0, 0, 0, 0);
    /// kg
    pub const MASS: D = D::new(0, 1, 0, 0, 0);
    /// s
    pub const TIME: D = D::new(0, 0, 1, 0, 0);
    /// Hz = 1/s
    pub const FREQUENCY: D = D::new(0, 0, -1, 0, 0);
    /// m/s
    pub const VELOCITY: D = D::new(1, 0, -1, 0, 0);
    /// m/s²
    pub const ACCELERATION: D = D::new(1, 0, -2, 0, 0);
    /// N
    pub const FORCE: D = D::new(1, 1, -2, 0, 0);
    /// Pa
    pub const PRESSURE: D = D::new(-1, 1, -2, 0, 0);
    /// J
    pub const ENERGY: D = D::new(2, 1, -2, 0, 0);
    /// W
    pub const POWER: D = D::new(2, 1, -3, 0, 0);
    /// K
    pub const TEMPERATURE: D = D::new(0, 0, 0, 1, 0);
    /// mol
    pub const AMOUNT: D = D::new(0, 0, 0, 0, 1);
    /// N/m (spring stiffness)
    pub const STIFFNESS: D = D::new(0, 1, -2, 0, 0);
    /// N s/m (viscous damping). Note: the same dimension as [`Dimension::MASS_FLOW`].
    pub const DAMPING: D = D::new(0, 1, -1, 0, 0);
    /// kg/s. Note: the same dimension as [`Dimension::DAMPING`].
    pub const MASS_FLOW: D = D::new(0, 1, -1, 0, 0);
    /// J/kg
    pub const SPECIFIC_ENERGY: D = D::new(2, 0, -2, 0, 0);
    /// J/(kg K)
    pub const SPECIFIC_HEAT: D = D::new(2, 0, -2, -1, 0);
    /// kg/m³
    pub const DENSITY: D = D::new(-3, 1, 0, 0, 0);
    /// kg/mol
    pub const MOLAR_MASS: D = D::new(0, 1, 0, 0, -1);
    /// J/mol
    pub const MOLAR_ENERGY: D = D::new(2, 1, -2, 0, -1);
    /// J/(mol K)
    pub const MOLAR_HEAT_CAPACITY: D = D::new(2, 1, -2, -1, -1);
    /// Pa s
    pub const DYNAMIC_VISCOSITY: D = D::new(-1, 1, -1, 0, 0);
    /// W/(m K)
    pub const THERMAL_CONDUCTIVITY: D = D::new(1, 1, -3, -1, 0);
    /// W/(m² K)
    pub const HEAT_TRANSFER_COEFFICIENT: D = D::new(0, 1, -3, -1, 0);

    /// Build from exponents of length, mass, time, temperature and amount.
    pub const fn new(length: i8, mass: i8, time: i8, temperature: i8, amount: i8) -> D {
        D {
            length,
            mass,
            time,
            temperature,
            amount,
        }
    }

    fn to_array(self) -> [i8; 5] {
        [
            self.length,
            self.mass,
            self.time,
            self.temperature,
            self.amount,
        ]
    }

    fn from_array(a: [i8; 5]) -> D {
        D::new(a[0], a[1], a[2], a[3], a[4])
    }

    /// `self` to the integer power `n` (exponents saturate at the `i8` range).
    pub fn powi(self, n: i8) -> D {
        D::from_array(self.to_array().map(|e| e.saturating_mul(n)))
    }

    /// SI unit written for people (`"Pa"`, `"m^3"`, `"kg/s"`, `"J/(kg K)"`); `"1"` if
    /// dimensionless. Every result parses back with [`parse_quantity`].
    pub fn si_unit(&self) -> String {
        if let Some(n) = named(*self) {
            return n.unit.to_string();
        }
        let a = self.to_array();
        let part = |sign: i32| -> Vec<String> {
            [(1, "kg"), (0, "m"), (2, "s"), (3, "K"), (4, "mol")]
                .iter()
                .filter_map(|&(i, sym)| match i32::from(a[i]) * sign {
                    1 => Some(sym.to_string()),
                    e if e > 1 => Some(format!("{sym}^{e}")),
                    _ => None,
                })
                .collect()
        };
        let (num, den) = (part(1), part(-1));
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join(" ")
        };
        match den.len() {
            0 => num,
            1 => format!("{num}/{}", den[0]),
            _ => format!("{num}/({})", den.join(" ")),
        }
    }

    /// Name of the quantity (`"pressure"`, `"length"`, …), if it is one freepiston names.
    pub fn name(&self) -> Option<&'static str> {
        named(*self).map(|n| n.name)
    }
}

impl Mul for Dimension {
    type Output = D;
    /// Product of quantities: exponents add (saturating).
    fn mul(self, o: D) -> D {
        let (a, b) = (self.to_array(), o.to_array());
        D::from_array(std::array::from_fn(|i| a[i].saturating_add(b[i])))
    }
}

impl Div for Dimension {
    type Output = D;
    /// Quotient of quantities: exponents subtract (saturating).
    fn div(self, o: D) -> D {
        let (a, b) = (self.to_array(), o.to_array());
        D::from_array(std::array::from_fn(|i| a[i].saturating_sub(b[i])))
    }
}

impl fmt::Display for Dimension {
    /// Writes [`Dimension::si_unit`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.si_unit())
    }
}

struct Named {
    dim: D,
    name: &'static str,
    unit: &'static str,
    example: &'static str,
}

const fn nd(dim: D, name: &'static str, unit: &'static str, example: &'static str) -> Named {
    Named {
        dim,
        name,
        unit,
        example,
    }
}

/// One entry per distinct dimension (DAMPING is MASS_FLOW, so it shares an entry).
#[rustfmt::skip]
const NAMED: &[Named] = &[
    nd(D::DIMENSIONLESS, "dimensionless", "1", "0.15"),
    nd(D::LENGTH, "length", "m", "7 mm"),
    nd(D::AREA, "area", "m^2", "5.07 cm^2"),
    nd(D::VOLUME, "volume", "m^3", "186.6 mL"),
    nd(D::MASS, "mass", "kg", "250 g"),
    nd(D::TIME, "time", "s", "0.3 ms"),
    nd(D::FREQUENCY, "frequency", "Hz", "300 Hz"),
    nd(D::VELOCITY, "velocity", "m/s", "20 m/s"),
    nd(D::ACCELERATION, "acceleration", "m/s^2", "9.81 m/s^2"),
    nd(D::FORCE, "force", "N", "1.2 kN"),
    nd(D::PRESSURE, "pressure", "Pa", "3.5 MPa"),
    nd(D::ENERGY, "energy", "J", "1.5 kJ"),
    nd(D::POWER, "power", "W", "2.5 kW"),
    nd(D::TEMPERATURE, "temperature", "K", "2903 K"),
    nd(D::AMOUNT, "amount of substance", "mol", "2 mol"),
    nd(D::STIFFNESS, "stiffness", "N/m", "1800 N/m"),
    nd(D::MASS_FLOW, "mass flow rate or damping coefficient", "kg/s", "1.5 N s/m"),
    nd(D::SPECIFIC_ENERGY, "specific energy", "J/kg", "46.35 MJ/kg"),
    nd(D::SPECIFIC_HEAT, "specific heat capacity", "J/(kg K)", "1005 J/(kg K)"),
    nd(D::DENSITY, "density", "kg/m^3", "1.2 kg/m^3"),
    nd(D::MOLAR_MASS, "molar mass", "kg/mol", "28.97 g/mol"),
    nd(D::MOLAR_ENERGY, "molar energy", "J/mol", "30 kcal/mol"),
    nd(D::MOLAR_HEAT_CAPACITY, "molar heat capacity", "J/(mol K)", "8.314 J/(mol K)"),
    nd(D::DYNAMIC_VISCOSITY, "dynamic viscosity", "Pa s", "1.8e-5 Pa s"),
    nd(D::THERMAL_CONDUCTIVITY, "thermal conductivity", "W/(m K)", "0.7 W/(m K)"),
    nd(D::HEAT_TRANSFER_COEFFICIENT, "heat transfer coefficient", "W/(m^2 K)", "250 W/(m^2 K)"),
];

fn named(d: D) -> Option<&'static Named> {
    NAMED.iter().find(|n| n.dim == d)
}

/// An SI value with its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// Value in SI base units (m, kg, s, K, mol and their products).
    pub value: f64,
    /// Dimension of the value.
    pub dimension: Dimension,
}

impl Quantity {
    /// A quantity from an SI value and its dimension.
    pub fn new(value: f64, dimension: Dimension) -> Self {
        Quantity { value, dimension }
    }
}

impl fmt::Display for Quantity {
    /// Writes [`format_si`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&format_si(self.value, self.dimension))
    }
}

impl FromStr for Quantity {
    type Err = UnitError;
    /// Same as [`parse_quantity`].
    fn from_str(s: &str) -> Result<Self, UnitError> {
        parse_quantity(s)
    }
}

/// Why a quantity string could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// The string was empty or only whitespace.
    #[error("empty quantity: expected a number with an optional unit, e.g. {example:?}")]
    Empty {
        /// An example of what is expected (of the expected dimension, when it is known).
        example: &'static str,
    },
    /// The string does not start with a number.
    #[error("{text:?} does not start with a number (expected e.g. {example:?})")]
    BadNumber {
        /// The whole input.
        text: String,
        /// An example of what is expected (of the expected dimension, when it is known).
        example: &'static str,
    },
    /// The number is NaN or infinite, or overflows once converted to SI.
    #[error("{text:?} is not a finite number")]
    NotFinite {
        /// The whole input.
        text: String,
    },
    /// A unit factor is not known.
    #[error("unknown unit {unit:?} in {text:?}{}", did_you_mean_or_examples(.suggestion))]
    UnknownUnit {
        /// The whole input.
        text: String,
        /// The unknown unit name (without exponent).
        unit: String,
        /// Close known spellings, joined by `" or "` (e.g. `"MPa or mPa"`, `"cm^2"`).
        suggestion: Option<String>,
    },
    /// The quantity has a different dimension than required.
    #[error("{}", wrong_dimension(.text, .found, .expected))]
    WrongDimension {
        /// The whole input.
        text: String,
        /// Dimension of the input.
        found: Dimension,
        /// Dimension that was required.
        expected: Dimension,
    },
    /// `°C`/`degC` used other than alone (it is an offset unit).
    #[error("{text:?}: degC/°C is only allowed alone, as an absolute temperature (\"25 degC\"); write temperature differences in K")]
    OffsetUnit {
        /// The whole input.
        text: String,
    },
    /// A Celsius temperature below absolute zero (`"-300 degC"`): no temperature at all, so it
    /// is refused as written rather than converted to a negative kelvin value that reads like
    /// an input the writer never gave.
    #[error("{text:?} is {kelvin} K, below absolute zero (-273.15 degC)")]
    BelowAbsoluteZero {
        /// The whole input.
        text: String,
        /// The value in kelvin, formatted (`"-26.85"`).
        kelvin: String,
    },
    /// Malformed unit expression (exponent, `/`, parentheses).
    #[error("{text:?}: {reason}")]
    BadSyntax {
        /// The whole input.
        text: String,
        /// What is wrong.
        reason: String,
    },
}

/// The nearest spellings, or, without one, what units look like.
fn did_you_mean_or_examples(s: &Option<String>) -> String {
    match s {
        Some(_) => did_you_mean(s),
        None => " (units are SI symbols with prefixes and a few others, e.g. g, kg, mm, kPa, \
                 MPa, bar, psi, mL, cm^2, N/m, rpm, degC)"
            .to_string(),
    }
}

fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref()
        .map(|s| format!(" (did you mean {s}?)"))
        .unwrap_or_default()
}

fn with_article(name: &str) -> String {
    let vowel = name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {name}", if vowel { "an" } else { "a" })
}

fn wrong_dimension(text: &str, found: &D, expected: &D) -> String {
    let found = match found.name() {
        Some("dimensionless") => "is dimensionless".to_string(),
        Some(n) => format!("is {}", with_article(n)),
        None => format!("has unit {}", found.si_unit()),
    };
    let expected = match expected.name() {
        Some("dimensionless") => {
            format!("a dimensionless number (e.g. {:?})", example_for(*expected))
        }
        Some(n) => format!("{} (e.g. {:?})", with_article(n), example_for(*expected)),
        None => format!("a quantity in {}", expected.si_unit()),
    };
    format!("{text:?} {found}, expected {expected}")
}

/// A typical input for dimension `d` (`"3.5 MPa"`, `"7 mm"`, …) for error messages;
/// empty for dimensions without a [`Dimension::name`].
pub fn example_for(d: Dimension) -> &'static str {
    named(d).map_or("", |n| n.example)
}

struct Unit {
    name: &'static str,
    scale: f64,
    dim: D,
    prefixable: bool,
}

const fn u(name: &'static str, scale: f64, dim: D, prefixable: bool) -> Unit {
    Unit {
        name,
        scale,
        dim,
        prefixable,
    }
}

const INCH: f64 = 0.0254;
const POUND: f64 = 0.453_592_37;
const LBF: f64 = POUND * 9.806_65;

#[rustfmt::skip]
const UNITS: &[Unit] = &[
    u("m", 1.0, D::LENGTH, true), u("g", 1e-3, D::MASS, true), u("s", 1.0, D::TIME, true),
    u("K", 1.0, D::TEMPERATURE, true), u("mol", 1.0, D::AMOUNT, true), u("N", 1.0, D::FORCE, true),
    u("Pa", 1.0, D::PRESSURE, true), u("bar", 1e5, D::PRESSURE, true), u("J", 1.0, D::ENERGY, true),
    u("cal", 4.184, D::ENERGY, true), u("W", 1.0, D::POWER, true), u("Hz", 1.0, D::FREQUENCY, true),
    u("L", 1e-3, D::VOLUME, true), u("l", 1e-3, D::VOLUME, true), u("min", 60.0, D::TIME, false),
    u("h", 3600.0, D::TIME, false), u("degC", 1.0, D::TEMPERATURE, false),
    u("°C", 1.0, D::TEMPERATURE, false), u("℃", 1.0, D::TEMPERATURE, false),
    u("atm", 101_325.0, D::PRESSURE, false), u("psi", LBF / (INCH * INCH), D::PRESSURE, false),
    u("lbf", LBF, D::FORCE, false), u("rpm", 1.0 / 60.0, D::FREQUENCY, false),
    u("cc", 1e-6, D::VOLUME, false), u("in", INCH, D::LENGTH, false),
    u("inch", INCH, D::LENGTH, false), u("ft", 0.3048, D::LENGTH, false),
    u("lb", POUND, D::MASS, false), u("lbm", POUND, D::MASS, false),
    u("%", 0.01, D::DIMENSIONLESS, false), u("ppm", 1e-6, D::DIMENSIONLESS, false),
];

#[rustfmt::skip]
const PREFIXES: &[(&str, f64)] = &[
    ("Y", 1e24), ("Z", 1e21), ("E", 1e18), ("P", 1e15), ("T", 1e12), ("G", 1e9),
    ("M", 1e6), ("k", 1e3), ("d", 1e-1), ("c", 1e-2), ("m", 1e-3), ("µ", 1e-6),
    ("μ", 1e-6), ("u", 1e-6), ("n", 1e-9), ("p", 1e-12), ("f", 1e-15), ("a", 1e-18),
    ("z", 1e-21), ("y", 1e-24),
];

fn is_celsius(name: &str) -> bool {
    matches!(name, "degC" | "°C" | "℃")
}

/// Scale to SI and dimension of a unit name, with optional prefix.
fn lookup(name: &str) -> Option<(f64, D)> {
    if let Some(u) = UNITS.iter().find(|u| u.name == name) {
        return Some((u.scale, u.dim));
    }
    PREFIXES.iter().find_map(|&(p, f)| {
        let rest = name.strip_prefix(p)?;
        let u = UNITS.iter().find(|u| u.prefixable && u.name == rest)?;
        Some((f * u.scale, u.dim))
    })
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (diag + usize::from(ca != cb)).min(row[j] + 1).min(up + 1);
            diag = up;
        }
    }
    row[b.len()]
}

/// The symbol of a unit written out by name ("gram", "millimetres"), which spelling
/// distance would miss ("gram" is nearer to "rpm" than to "g").
fn symbol_of_name(unit: &str) -> Option<&'static str> {
    let lower = unit.to_lowercase();
    let word = lower.strip_suffix('s').unwrap_or(&lower);
    #[rustfmt::skip]
    const NAMES: &[(&str, &str)] = &[
        ("gram", "g"), ("kilogram", "kg"), ("milligram", "mg"), ("meter", "m"), ("metre", "m"),
        ("millimeter", "mm"), ("millimetre", "mm"), ("centimeter", "cm"), ("centimetre", "cm"),
        ("micrometer", "µm"), ("micrometre", "µm"), ("micron", "µm"), ("second", "s"),
        ("millisecond", "ms"), ("microsecond", "µs"), ("kelvin", "K"), ("pascal", "Pa"),
        ("kilopascal", "kPa"), ("megapascal", "MPa"), ("newton", "N"), ("joule", "J"),
        ("watt", "W"), ("hertz", "Hz"), ("liter", "L"), ("litre", "L"), ("milliliter", "mL"),
        ("millilitre", "mL"), ("celsius", "degC"), ("degree", "degC"),
    ];
    NAMES
        .iter()
        .find(|(n, _)| *n == lower || *n == word)
        .map(|(_, s)| *s)
}

/// Close known spellings of an unknown unit, best first.
fn suggest(unit: &str) -> Option<String> {
    if let Some(symbol) = symbol_of_name(unit) {
        return Some(symbol.to_string());
    }
    let stem = unit.trim_end_matches(|c: char| c.is_ascii_digit());
    if !stem.is_empty() && stem.len() < unit.len() && lookup(stem).is_some() {
        return Some(format!("{stem}^{}", &unit[stem.len()..]));
    }
    let n = unit.chars().count();
    let limit = match n {
        0..=2 => 0,
        3 => 1,
        4..=20 => 2,
        _ => return None,
    };
    let mut cands: Vec<String> = UNITS.iter().map(|u| u.name.to_string()).collect();
    for p in ["M", "k", "G", "m", "µ", "n", "c"] {
        cands.extend(
            UNITS
                .iter()
                .filter(|u| u.prefixable)
                .map(|u| format!("{p}{}", u.name)),
        );
    }
    let lower = unit.to_lowercase();
    let mut scored: Vec<(usize, usize, String)> = cands
        .into_iter()
        .map(|c| {
            (
                levenshtein(&lower, &c.to_lowercase()),
                levenshtein(unit, &c),
                c,
            )
        })
        .collect();
    scored.sort();
    let best = scored.first()?.0;
    let close: Vec<String> = scored
        .into_iter()
        .take_while(|s| s.0 == best)
        .take(3)
        .map(|s| s.2)
        .collect();
    (best <= limit).then(|| close.join(" or "))
}

fn sup_digit(c: char) -> Option<u32> {
    match c {
        '⁰' => Some(0),
        '¹' => Some(1),
        '²' => Some(2),
        '³' => Some(3),
        '⁴'..='⁹' => Some(c as u32 - '⁴' as u32 + 4),
        _ => None,
    }
}

fn ascii_digit(c: char) -> Option<u32> {
    c.to_digit(10)
}

/// Split `cm^2`, `s⁻¹` into name and exponent; `None` if malformed.
fn split_factor(f: &str) -> Option<(&str, i32)> {
    let is_exp = |c: char| matches!(c, '^' | '⁻' | '⁺') || sup_digit(c).is_some();
    let (name, exp) = f.split_at(f.find(is_exp).unwrap_or(f.len()));
    if name.is_empty() {
        return None;
    }
    if exp.is_empty() {
        return Some((name, 1));
    }
    let (digits, digit): (&str, fn(char) -> Option<u32>) = match exp.strip_prefix('^') {
        Some(r) => (r, ascii_digit),
        None => (exp, sup_digit),
    };
    let (neg, digits) = match digits.strip_prefix(['-', '−', '⁻']) {
        Some(r) => (true, r),
        None => (false, digits.strip_prefix(['+', '⁺']).unwrap_or(digits)),
    };
    if digits.is_empty() || digits.chars().count() > 2 {
        return None;
    }
    let v = digits
        .chars()
        .try_fold(0i32, |a, c| Some(a * 10 + digit(c)? as i32))?;
    Some((name, if neg { -v } else { v }))
}

struct ParsedUnit {
    scale: f64,
    dim: D,
    celsius: bool,
}

fn parse_unit(unit: &str, text: &str) -> Result<ParsedUnit, UnitError> {
    let syntax = |reason: String| UnitError::BadSyntax {
        text: text.to_string(),
        reason,
    };
    let (num, den) = match unit.split_once('/') {
        None => (unit, ""),
        Some((_, d)) if d.contains('/') => {
            return Err(syntax(
                "more than one '/'; parenthesise the denominator, e.g. \"W/(m^2 K)\"".into(),
            ))
        }
        Some((n, d)) => {
            let d = d.trim();
            let d = match d.strip_prefix('(') {
                Some(inner) => inner
                    .strip_suffix(')')
                    .ok_or_else(|| syntax("unclosed '('".into()))?,
                None => d,
            };
            if d.trim().is_empty() {
                return Err(syntax("nothing after '/'".into()));
            }
            (n.trim(), d)
        }
    };
    let num = if num == "1" { "" } else { num };
    if num.contains(['(', ')']) || den.contains(['(', ')']) {
        return Err(syntax(
            "parentheses are only allowed around the whole denominator".into(),
        ));
    }
    let (mut scale, mut exps, mut count) = (1.0, [0i32; 5], 0);
    let (mut celsius, mut celsius_alone) = (false, false);
    for (side, part) in [(1, num), (-1, den)] {
        let seps = |c: char| c.is_whitespace() || matches!(c, '*' | '·' | '⋅');
        for factor in part.split(seps).filter(|f| !f.is_empty()) {
            let (name, exp) = split_factor(factor).ok_or_else(|| {
                syntax(format!(
                    "cannot read {factor:?} (write exponents as m^2, m^-1 or m²)"
                ))
            })?;
            let (s, d) = lookup(name).ok_or_else(|| UnitError::UnknownUnit {
                text: text.to_string(),
                unit: name.to_string(),
                suggestion: suggest(name),
            })?;
            count += 1;
            if is_celsius(name) {
                celsius = true;
                celsius_alone = side == 1 && exp == 1;
            }
            let e = side * exp;
            scale *= s.powi(e);
            for (acc, d) in exps.iter_mut().zip(d.to_array()) {
                *acc = acc.saturating_add(e * i32::from(d));
            }
        }
    }
    if celsius && !(count == 1 && celsius_alone) {
        return Err(UnitError::OffsetUnit {
            text: text.to_string(),
        });
    }
    let mut a = [0i8; 5];
    for (o, e) in a.iter_mut().zip(exps) {
        *o = i8::try_from(e).map_err(|_| syntax("exponent out of range".into()))?;
    }
    Ok(ParsedUnit {
        scale,
        dim: D::from_array(a),
        celsius,
    })
}

/// Byte length of the leading number (Rust `f64` syntax without inf/nan).
fn number_end(t: &str) -> Option<usize> {
    let b = t.as_bytes();
    let digits = |mut i: usize| {
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        i
    };
    let start = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let mut i = digits(start);
    let mut n = i - start;
    if b.get(i) == Some(&b'.') {
        let j = digits(i + 1);
        n += j - i - 1;
        i = j;
    }
    if n == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let s = i + 1 + usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let j = digits(s);
        if j > s {
            i = j;
        }
    }
    Some(i)
}

/// Parse, also telling whether a unit was written.
/// The example a message gives when the dimension expected is not known.
const ANY_EXAMPLE: &str = "3.5 MPa";

/// `number × scale` correctly rounded where `scale` is a power of ten (a prefix, a unit such
/// as `bar`, `cm^3` = 1e-6): the decimal exponent is shifted in the text and the number parsed
/// once, so `"5 us"` is the double nearest 5e-6 and `"4.5 g"` the one nearest 0.0045 (the
/// product with the prefix's double, `5 × 1e-6`, lands one unit in the last place below).
/// `None` for any other scale (`rpm`, `atm`, `inch`), which is multiplied.
fn decimal_scaled(number: &str, scale: f64) -> Option<f64> {
    let k = scale.log10().round();
    if !(k.abs() <= 300.0 && (10f64.powi(k as i32) / scale - 1.0).abs() < 1e-12) {
        return None;
    }
    let (mantissa, exponent) = match number.find(['e', 'E']) {
        Some(i) => (&number[..i], number[i + 1..].parse::<i32>().ok()?),
        None => (number, 0),
    };
    // (an exponent near i32's limit falls back to the product, which gives ±∞ or 0 as before)
    format!("{mantissa}e{}", exponent.checked_add(k as i32)?)
        .parse()
        .ok()
}

fn parse_inner(text: &str) -> Result<(Quantity, bool), UnitError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(UnitError::Empty {
            example: ANY_EXAMPLE,
        });
    }
    let owned = || t.to_string();
    let unsigned = t.strip_prefix(['+', '-']).unwrap_or(t);
    let word = unsigned.get(..3).unwrap_or("");
    if word.eq_ignore_ascii_case("inf") || word.eq_ignore_ascii_case("nan") {
        return Err(UnitError::NotFinite { text: owned() });
    }
    let bad = || UnitError::BadNumber {
        text: owned(),
        example: ANY_EXAMPLE,
    };
    let end = number_end(t).ok_or_else(bad)?;
    let value: f64 = t[..end].parse().map_err(|_| bad())?;
    let unit = t[end..].trim();
    let (si, dim) = if unit.is_empty() {
        (value, D::DIMENSIONLESS)
    } else {
        let p = parse_unit(unit, t)?;
        let offset = if p.celsius { 273.15 } else { 0.0 };
        let si = decimal_scaled(&t[..end], p.scale).unwrap_or(value * p.scale) + offset;
        // (degC is an absolute temperature: below -273.15 degC there is none)
        if p.celsius && si < 0.0 {
            return Err(UnitError::BelowAbsoluteZero {
                text: owned(),
                kelvin: trim_float(si),
            });
        }
        (si, p.dim)
    };
    if !si.is_finite() {
        return Err(UnitError::NotFinite { text: owned() });
    }
    Ok((Quantity::new(si, dim), !unit.is_empty()))
}

/// Parse `"3.5 MPa"`, `"8.314 J/(mol K)"`, `"3548kPa"` into an SI [`Quantity`].
/// A string that is only a number is dimensionless here (but see [`parse_as`]).
pub fn parse_quantity(text: &str) -> Result<Quantity, UnitError> {
    parse_inner(text).map(|(q, _)| q)
}

/// Parse `text` and check it has dimension `expected`; returns the SI value.
/// A string that is only a number is taken as SI in `expected` (`"0.007"` as a length is 7 mm).
pub fn parse_as(text: &str, expected: Dimension) -> Result<f64, UnitError> {
    // an example of the kind expected (a bare SI number for a dimension without a name)
    let example = Some(example_for(expected))
        .filter(|e| !e.is_empty())
        .unwrap_or("1.0");
    let (q, has_unit) = parse_inner(text).map_err(|e| match e {
        UnitError::Empty { .. } => UnitError::Empty { example },
        UnitError::BadNumber { text, .. } => UnitError::BadNumber { text, example },
        e => e,
    })?;
    if has_unit && q.dimension != expected {
        return Err(UnitError::WrongDimension {
            text: text.trim().to_string(),
            found: q.dimension,
            expected,
        });
    }
    Ok(q.value)
}

/// `x` with at most 10 decimals and no trailing zeros (`-26.85` for -26.850000000000023).
fn trim_float(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Sign, four significant digits and decimal exponent of `x` (`3548`, `6` for 3.548e6).
fn sig4(x: f64) -> (bool, String, i32) {
    let s = format!("{:.3e}", x.abs());
    let (m, e) = s.split_once('e').unwrap_or((s.as_str(), "0"));
    (x < 0.0, m.replace('.', ""), e.parse().unwrap_or(0))
}

/// Write `d.ddd × 10^e` in decimal (or `d.ddde{e}` if far from 1), trailing zeros trimmed.
fn render(neg: bool, digits: &str, e: i32) -> String {
    let trim = |i: &str, f: &str| {
        let f = f.trim_end_matches('0');
        if f.is_empty() {
            i.to_string()
        } else {
            format!("{i}.{f}")
        }
    };
    let n = digits.len() as i32;
    let s = if !(-4..=6).contains(&e) {
        let (i, f) = digits.split_at(1.min(digits.len()));
        format!("{}e{e}", trim(i, f))
    } else if e >= n - 1 {
        format!("{digits}{}", "0".repeat((e - n + 1) as usize))
    } else if e >= 0 {
        let (i, f) = digits.split_at(e as usize + 1);
        trim(i, f)
    } else {
        trim("0", &format!("{}{digits}", "0".repeat((-e - 1) as usize)))
    };
    if neg {
        format!("-{s}")
    } else {
        s
    }
}

fn plain(x: f64) -> String {
    let (neg, digits, e) = sig4(x);
    render(neg, &digits, e)
}

/// The engineering prefixes [`format_si`] writes, as powers of ten: femto (`f`) to tera (`T`).
/// Beyond them (`1e33 Pa` would be `1e9 YPa`, `1e-27 Pa` `0.001 yPa`) a value is far from
/// anything a machine has, and reads best as a plain number in the SI unit.
const USUAL_PREFIXES: (i32, i32) = (-15, 12);

/// `x` (in `unit`) with an engineering prefix between 10^`min_p` and 10^`max_p`; `None` where
/// the prefix that keeps the mantissa in [1, 1000) is not one of the [`USUAL_PREFIXES`], or
/// where the cap at `min_p`/`max_p` leaves a mantissa that would be written with an exponent
/// (`1e7 km`): the caller writes it in the SI unit instead.
fn prefixed(x: f64, unit: &str, min_p: i32, max_p: i32) -> Option<String> {
    const SYMBOLS: [&str; 17] = [
        "y", "z", "a", "f", "p", "n", "µ", "m", "", "k", "M", "G", "T", "P", "E", "Z", "Y",
    ];
    let (neg, digits, e) = sig4(x);
    let ideal = e.div_euclid(3) * 3;
    if !(USUAL_PREFIXES.0..=USUAL_PREFIXES.1).contains(&ideal) {
        return None;
    }
    let p = ideal.clamp(min_p.max(-24), max_p.min(24));
    // (`render` writes a mantissa outside 1e-4..1e7 with an exponent)
    if !(-4..=6).contains(&(e - p)) {
        return None;
    }
    let sym = SYMBOLS.get(((p + 24) / 3) as usize).unwrap_or(&"");
    Some(format!("{} {sym}{unit}", render(neg, &digits, e - p)))
}

/// Dimensions whose SI unit takes an engineering prefix on its leading symbol.
#[rustfmt::skip]
const PREFIXED: [D; 12] = [
    D::FREQUENCY, D::FORCE, D::PRESSURE, D::ENERGY, D::POWER, D::AMOUNT, D::STIFFNESS,
    D::SPECIFIC_ENERGY, D::SPECIFIC_HEAT, D::MOLAR_ENERGY, D::MOLAR_HEAT_CAPACITY,
    D::DYNAMIC_VISCOSITY,
];

/// Format an SI value for people with 4 significant digits: `"3.548 MPa"`, `"186.6 mL"`.
///
/// Engineering prefixes keep the mantissa in [1, 1000) for single units and for compound
/// units led by N, Pa, J, W, Hz, mol (`"1.8 kN/m"`, `"46.35 MJ/kg"`, `"18 µPa s"`); mass and
/// molar mass use grams up to kg; time and length are capped at s and km. Volumes are mL
/// from 1e-9 to 1e-3 m³ and L above; areas are mm^2 (from 1e-4 mm²), cm^2 (from 1 cm²) or
/// m^2 (from 1 m²); temperature is always K without prefix; dimensionless values are plain
/// numbers; other dimensions are a plain number with [`Dimension::si_unit`]. The prefixes
/// run from femto to tera only: a value beyond them, or one the caps would leave with an
/// exponent on its prefixed unit, is a plain number in the SI unit (`"1e33 Pa"`, not `"1e9
/// YPa"`; `"3.142e-33 m"`, not `"3.142e-9 ym"`; `"1e10 m"`, not `"1e7 km"`). The output
/// parses back with [`parse_quantity`].
pub fn format_si(value: f64, d: Dimension) -> String {
    if !value.is_finite() || value == 0.0 {
        let v = if value == 0.0 { 0.0 } else { value }; // no "-0"
        let unit = if d == D::DIMENSIONLESS {
            String::new()
        } else {
            format!(" {d}")
        };
        return format!("{v}{unit}");
    }
    let a = value.abs();
    let si = || format!("{} {}", plain(value), d.si_unit());
    let prefixed = match d {
        D::DIMENSIONLESS => return plain(value),
        D::VOLUME if a >= 1e-3 => prefixed(value * 1e3, "L", 0, 0),
        D::VOLUME if a >= 1e-9 => prefixed(value * 1e3, "L", -3, -3),
        D::VOLUME => prefixed(value * 1e3, "L", -24, -6),
        // (a tiny or huge area reads best in m^2, with an exponent: "1e-20 m^2")
        D::AREA if (1e-10..1e-4).contains(&a) => Some(format!("{} mm^2", plain(value * 1e6))),
        D::AREA if (1e-4..1.0).contains(&a) => Some(format!("{} cm^2", plain(value * 1e4))),
        D::MASS => prefixed(value * 1e3, "g", -24, 3),
        D::MOLAR_MASS => prefixed(value * 1e3, "g/mol", -24, 3),
        D::LENGTH => prefixed(value, "m", -24, 3),
        D::TIME => prefixed(value, "s", -24, 0),
        _ if PREFIXED.contains(&d) => prefixed(value, &d.si_unit(), -24, 24),
        _ => None,
    };
    prefixed.unwrap_or_else(si)
}

/// `x` with the shortest digits that read back exactly, as Rust writes it (`0.0015`), but with
/// an exponent far from 1, below 1e-4 or from 1e15 on (Rust writes 1e-33 with 33 zeros).
fn shortest(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e15).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// The shortest mantissa (4 to 17 significant digits, or a neighbour of the scaled value)
/// that reads back exactly as `value` in `unit`, written with it: `Some("0.0015 cm^3")`.
fn exact_in(value: f64, d: Dimension, unit: &str) -> Option<String> {
    let scale = parse_as(&format!("1 {unit}"), d).ok()?;
    let m = value / scale;
    for digits in 4..=17 {
        let r: f64 = format!("{m:.*e}", digits - 1).parse().unwrap_or(m);
        let text = format!("{} {unit}", shortest(r));
        if parse_as(&text, d) == Ok(value) {
            return Some(text);
        }
    }
    // the scaling can round the mantissa off by an ulp or two both ways: its neighbours,
    // shortest first
    for k in 1..=4_u64 {
        for bits in [m.to_bits().wrapping_add(k), m.to_bits().wrapping_sub(k)] {
            let r = f64::from_bits(bits);
            let text = format!("{} {unit}", shortest(r));
            if r.is_finite() && parse_as(&text, d) == Ok(value) {
                return Some(text);
            }
        }
    }
    None
}

/// Significant digits of the mantissa of `text` (`"0.0015000000000000002 mL"`: 17).
fn mantissa_digits(text: &str) -> usize {
    let m = text.split(' ').next().unwrap_or(text);
    // (the mantissa's, not the exponent's: `1.5e-33`)
    let m = m.split(['e', 'E']).next().unwrap_or(m);
    m.trim_start_matches(['-', '0', '.'])
        .chars()
        .filter(char::is_ascii_digit)
        .count()
}

/// The other units [`format_exact`] may write a quantity of dimension `d` in, when
/// [`format_si`]'s unit needs all of a double's digits: the units a design file is likely
/// to have been written in, whose factor to SI is not that of `format_si`'s unit (`cm^3` is
/// `(1e-2)³`, one ulp above the `1e-6` of `mL`).
fn alternative_units(d: Dimension) -> &'static [&'static str] {
    match d {
        D::LENGTH => &["mm", "µm", "cm", "m", "nm", "km", "in", "ft"],
        D::VOLUME => &["cm^3", "mL", "mm^3", "L", "µL", "m^3"],
        D::AREA => &["mm^2", "cm^2", "m^2"],
        D::MASS => &["g", "mg", "kg", "µg"],
        D::TIME => &["ms", "µs", "s", "ns"],
        D::PRESSURE => &["kPa", "MPa", "bar", "Pa", "GPa"],
        D::STIFFNESS => &["N/m", "kN/m", "N/mm"],
        D::FREQUENCY => &["Hz", "kHz", "rpm"],
        _ => &[],
    }
}

/// Format an SI value with a readable unit and as many digits as it takes to read back
/// exactly: `parse_as(&format_exact(v, d), d) == Ok(v)` for every finite `v` (`"5 g"`,
/// `"298.15 K"`, `"1836.2418372 N/m"`). For values written into files that are read again
/// (a saved scenario, a design), where 4 digits would move them.
///
/// The unit is the one [`format_si`] picks (a stiffness from 1 to 1e5 N/m in `N/m`, as springs
/// are quoted), unless a value needs all of a double's digits in it (15 or more significant
/// digits) and another unit of the dimension reads back with 12 or fewer: a bore read from
/// `"0.75 in"` is `0.75 × 0.0254` = 0.019049999999999997 m (the inch's factor is not a power
/// of ten, so the product rounds), which `mm` can only write as `"19.049999999999997 mm"`, so
/// it is written back as `"0.75 in"`. (A prefixed number is read correctly rounded, so
/// `"0.0015 cm^3"` is the double nearest 1.5e-9 m³ and needs no other unit.) Where no unit
/// reads back, the value is written in the SI unit (whose factor is 1).
pub fn format_exact(value: f64, d: Dimension) -> String {
    if !value.is_finite() || value == 0.0 || d == D::DIMENSIONLESS {
        return if d == D::DIMENSIONLESS {
            format!("{value}")
        } else {
            format_si(value, d)
        };
    }
    let rough = format_si(value, d);
    // (a spring is quoted in N/m up to tens of kN/m, "1800 N/m", where `format_si` prefixes)
    let readable = match rough.split_once(' ') {
        _ if d == D::STIFFNESS && (1.0..1e5).contains(&value.abs()) => Some("N/m"),
        split => split.map(|(_, unit)| unit),
    };
    let first = readable.and_then(|unit| exact_in(value, d, unit));
    if let Some(t) = &first {
        if mantissa_digits(t) < 15 {
            return t.clone();
        }
    }
    // another unit only where it gives a short mantissa (the value was written in it); a
    // value that needs all its digits in every unit (a design's optimum) keeps the readable
    // one (`"5095.557875057637 mg"` was written for a 5.1 g piston)
    alternative_units(d)
        .iter()
        .filter_map(|unit| exact_in(value, d, unit))
        .filter(|t| mantissa_digits(t) <= 12)
        .min_by_key(|t| mantissa_digits(t))
        .or(first)
        // the SI unit itself reads back exactly (its factor is 1)
        .unwrap_or_else(|| format!("{} {}", shortest(value), d.si_unit()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A power-of-ten unit reads its number correctly rounded: the double nearest the decimal
    /// value typed (the product with the prefix's double, `5 × 1e-6`, was one unit in the last
    /// place below 5e-6); other factors are multiplied.
    #[test]
    fn prefixed_numbers_are_correctly_rounded() {
        for (text, d, want) in [
            ("5 us", D::TIME, 5e-6_f64),
            ("4.5 g", D::MASS, 0.0045),
            ("4.50g", D::MASS, 0.0045),
            ("4.5e2 g", D::MASS, 0.45),
            ("45E-1 g", D::MASS, 0.0045),
            ("0.1 mm", D::LENGTH, 1e-4),
            ("0.0015 cm^3", D::VOLUME, 1.5e-9),
            ("-7 mm", D::LENGTH, -7e-3),
            ("3548 kPa", D::PRESSURE, 3.548e6),
            ("2 bar", D::PRESSURE, 2e5),
        ] {
            assert_eq!(
                parse_as(text, d).unwrap().to_bits(),
                want.to_bits(),
                "{text}"
            );
        }
        assert_ne!(5.0 * 1e-6_f64, 5e-6, "the product this replaces");
        // an exponent at i32's limit is not wrapped round to a tiny number
        assert!(parse_as("1e2147483647 km", D::LENGTH).is_err());
        assert!(parse_as("5. us", D::TIME).unwrap() == 5e-6);
        // not a power of ten: multiplied
        assert_eq!(parse_as("60 rpm", D::FREQUENCY).unwrap(), 1.0);
        assert_eq!(parse_as("1 atm", D::PRESSURE).unwrap(), 101_325.0);
        assert_eq!(parse_as("25 degC", D::TEMPERATURE).unwrap(), 298.15);
    }

    /// Exact formatting reads back bit for bit, keeps the readable unit where it can, and
    /// uses no more digits than needed.
    #[test]
    fn exact_formatting_reads_back_bit_for_bit() {
        assert_eq!(format_exact(0.005, D::MASS), "5 g");
        assert_eq!(format_exact(298.15, D::TEMPERATURE), "298.15 K");
        assert_eq!(format_exact(101_325.0, D::PRESSURE), "101.325 kPa");
        assert_eq!(format_exact(0.5, D::DIMENSIONLESS), "0.5");
        // far from the usual prefixes, in the SI unit with an exponent (1e-33 m was written
        // with 33 zeros)
        assert_eq!(format_exact(1e-33, D::LENGTH), "1e-33 m");
        assert_eq!(format_exact(1e27, D::LENGTH), "1e27 m");
        assert_eq!(format_exact(1.5e33, D::PRESSURE), "1.5e33 Pa");
        // values read from a unit whose factor rounds are written back in it, not with all
        // of a double's digits in the readable unit
        for (text, d) in [
            ("0.0015 cm^3", D::VOLUME),
            ("0.01 cm^3", D::VOLUME),
            ("1 cm^3", D::VOLUME),
            ("0.1 mm", D::LENGTH),
            ("0.4 mm", D::LENGTH),
            ("2.5 mm^2", D::AREA),
            // (an inch's factor is not a power of ten: 0.75 × 0.0254 rounds, and only the
            // inch writes it back short)
            ("0.75 in", D::LENGTH),
        ] {
            let v = parse_as(text, d).unwrap();
            let t = format_exact(v, d);
            assert_eq!(parse_as(&t, d), Ok(v), "{text} -> {t}");
            assert!(mantissa_digits(&t) <= 3, "{text} -> {t}");
        }
        // (read correctly rounded, these are the doubles nearest 1.5e-9 m³ and 1e-4 m, which
        // read back from their readable units)
        assert_eq!(
            format_exact(parse_as("0.0015 cm^3", D::VOLUME).unwrap(), D::VOLUME),
            "0.0015 mL"
        );
        assert_eq!(
            format_exact(parse_as("0.1 mm", D::LENGTH).unwrap(), D::LENGTH),
            "100 µm"
        );
        // a value that needs its digits in every unit (a design's optimum) keeps the readable
        // unit, not another with as many digits
        assert_eq!(
            format_exact(5.095_557_875_057_637e-3, D::MASS),
            "5.095557875057637 g"
        );
        // (a mass whose gram mantissa needs 17 digits and its milligram one 16: still grams)
        let m = 5.095_557_875_057_637e-3_f64;
        for bits in [
            m.to_bits() - 2,
            m.to_bits() - 1,
            m.to_bits() + 1,
            m.to_bits() + 2,
        ] {
            let t = format_exact(f64::from_bits(bits), D::MASS);
            assert!(t.ends_with(" g"), "{t}");
        }
        assert_eq!(format_exact(1800.0, D::STIFFNESS), "1800 N/m");
        assert_eq!(format_exact(2.5e5, D::STIFFNESS), "250 kN/m");
        // a value no mantissa of the readable unit reads back to exactly (the unit's factor
        // rounds) is written in the SI unit, still exactly
        for x in [0.715_299_171_664_352_5, 6.008_825_380_104_539e-5] {
            let t = format_exact(x, D::LENGTH);
            assert_eq!(parse_as(&t, D::LENGTH), Ok(x), "{t}");
        }
        let mut x = 1.234_567_891_234_5e-3_f64;
        for d in [
            D::LENGTH,
            D::MASS,
            D::PRESSURE,
            D::VOLUME,
            D::AREA,
            D::TIME,
            D::STIFFNESS,
        ] {
            for _ in 0..50 {
                x = (x * 7.77).fract() * 10f64.powi((x * 1e3) as i32 % 9 - 4) + 1e-9;
                let t = format_exact(x, d);
                assert_eq!(parse_as(&t, d), Ok(x), "{t}");
            }
        }
    }

    /// Parsing multiplies a handful of f64 factors (each rounded to within 1.1e-16
    /// relative), so results agree with the decimal expectation to ~1e-15; 1e-12 leaves a
    /// wide margin yet catches any wrong conversion factor (errors there are >= 1e-9).
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn examples_parse_to_si() {
        let psi = 6_894.757_293_168;
        #[rustfmt::skip]
        let cases: &[(&str, f64, D)] = &[
            ("7 mm", 7e-3, D::LENGTH), ("3.5 MPa", 3.5e6, D::PRESSURE),
            ("186.6 mL", 186.6e-6, D::VOLUME), ("2903 K", 2903.0, D::TEMPERATURE),
            ("250 g", 0.25, D::MASS), ("5.07 cm^2", 5.07e-4, D::AREA),
            ("5.07 cm²", 5.07e-4, D::AREA), ("1800 N/m", 1800.0, D::STIFFNESS),
            ("300 Hz", 300.0, D::FREQUENCY), ("20000 rpm", 20000.0 / 60.0, D::FREQUENCY),
            ("0.3 ms", 3e-4, D::TIME), ("4 in", 0.1016, D::LENGTH),
            ("2.3 kPa", 2300.0, D::PRESSURE), ("46.35 MJ/kg", 46.35e6, D::SPECIFIC_ENERGY),
            ("1.2e-5 kg/s", 1.2e-5, D::MASS_FLOW), ("15 %", 0.15, D::DIMENSIONLESS),
            ("30 kcal/mol", 125_520.0, D::MOLAR_ENERGY),
            ("8.314 J/(mol K)", 8.314, D::MOLAR_HEAT_CAPACITY), ("25 degC", 298.15, D::TEMPERATURE),
            ("25 °C", 298.15, D::TEMPERATURE), ("-40 ℃", 233.15, D::TEMPERATURE),
            ("0.5 bar", 5e4, D::PRESSURE), ("1 atm", 101_325.0, D::PRESSURE),
            ("14.7 psi", 14.7 * psi, D::PRESSURE), ("1 L", 1e-3, D::VOLUME),
            ("6.4 mL", 6.4e-6, D::VOLUME), ("6.4 cc", 6.4e-6, D::VOLUME),
            ("1.82 kg", 1.82, D::MASS), ("2 µm", 2e-6, D::LENGTH), ("2 μm", 2e-6, D::LENGTH),
            ("2 um", 2e-6, D::LENGTH), ("20 m/s", 20.0, D::VELOCITY),
            ("1e-5 Pa s", 1e-5, D::DYNAMIC_VISCOSITY),
            ("0.7 W/(m K)", 0.7, D::THERMAL_CONDUCTIVITY), ("1.5 N s/m", 1.5, D::DAMPING),
            ("1.5 N·s/m", 1.5, D::DAMPING), ("1.5 N*s/m", 1.5, D::DAMPING),
            ("3548kPa", 3.548e6, D::PRESSURE),
            ("250 W/(m^2 K)", 250.0, D::HEAT_TRANSFER_COEFFICIENT),
            ("1.2 kg m^-3", 1.2, D::DENSITY), ("1.2 kg·m⁻³", 1.2, D::DENSITY),
            ("9.81 m/s^2", 9.81, D::ACCELERATION), ("28.97 g/mol", 0.028_97, D::MOLAR_MASS),
            ("2 h", 7200.0, D::TIME), ("2 min", 120.0, D::TIME), ("1 ft", 0.3048, D::LENGTH),
            ("1 lb", 0.453_592_37, D::MASS), ("10 mbar", 1000.0, D::PRESSURE),
            ("50 ppm", 5e-5, D::DIMENSIONLESS), ("+.5 kmol", 500.0, D::AMOUNT),
            ("1 /s", 1.0, D::FREQUENCY), ("7", 7.0, D::DIMENSIONLESS),
        ];
        for &(text, si, dim) in cases {
            let q = parse_quantity(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert!(close(q.value, si, 1e-12), "{text}: {} != {si}", q.value);
            assert_eq!(q.dimension, dim, "{text}");
            assert_eq!(parse_as(text, dim), Ok(q.value), "{text}");
        }
    }

    #[test]
    fn bare_numbers_are_si() {
        assert_eq!(parse_as("0.007", D::LENGTH), Ok(0.007));
        assert_eq!(parse_as("  -1.5e3 ", D::PRESSURE), Ok(-1500.0));
        assert_eq!(parse_as("300", D::TEMPERATURE), Ok(300.0));
        assert_eq!(
            parse_quantity("7").map(|q| q.dimension),
            Ok(D::DIMENSIONLESS)
        );
    }

    #[test]
    fn dimension_mismatch() {
        let e = parse_as("7 mm", D::PRESSURE).unwrap_err();
        assert_eq!(
            e,
            UnitError::WrongDimension {
                text: "7 mm".into(),
                found: D::LENGTH,
                expected: D::PRESSURE
            }
        );
        assert_eq!(
            e.to_string(),
            r#""7 mm" is a length, expected a pressure (e.g. "3.5 MPa")"#
        );
        let e = parse_as("15 %", D::AREA).unwrap_err().to_string();
        assert_eq!(
            e,
            r#""15 %" is dimensionless, expected an area (e.g. "5.07 cm^2")"#
        );
        let e = parse_as("1 kg m", D::ENERGY).unwrap_err().to_string();
        assert!(e.contains("has unit kg m"), "{e}");
    }

    #[test]
    fn typos_get_suggestions() {
        let sugg = |t: &str| match parse_quantity(t) {
            Err(UnitError::UnknownUnit { suggestion, .. }) => suggestion,
            other => panic!("{t}: {other:?}"),
        };
        assert_eq!(sugg("3.5 Mpa").as_deref(), Some("MPa or mPa"));
        assert_eq!(sugg("3.5 kpa").as_deref(), Some("kPa"));
        assert_eq!(sugg("25 degc").as_deref(), Some("degC"));
        assert_eq!(sugg("5 cm2").as_deref(), Some("cm^2"));
        assert_eq!(sugg("300 hz").as_deref(), Some("Hz"));
        assert_eq!(sugg("1 xyzzy"), None);
        // with no near spelling, the message shows what units look like
        let msg = parse_quantity("5 t").unwrap_err().to_string();
        assert!(
            msg.contains("unknown unit \"t\"") && msg.contains("e.g. g, kg, mm, kPa"),
            "{msg}"
        );
        assert_eq!(sugg("1e"), None);
        let msg = parse_quantity("3.5 kpa").unwrap_err().to_string();
        assert_eq!(
            msg,
            r#"unknown unit "kpa" in "3.5 kpa" (did you mean kPa?)"#
        );
        // a unit written out by name gets its symbol, not the nearest spelling
        let e = parse_quantity("250 gram").unwrap_err().to_string();
        assert!(e.contains("(did you mean g?)"), "{e}");
        let e = parse_quantity("7 millimetres").unwrap_err().to_string();
        assert!(e.contains("(did you mean mm?)"), "{e}");
    }

    #[test]
    fn celsius_below_absolute_zero_is_refused_as_written() {
        let e = parse_as("-300 degC", D::TEMPERATURE).unwrap_err();
        assert_eq!(
            e,
            UnitError::BelowAbsoluteZero {
                text: "-300 degC".into(),
                kelvin: "-26.85".into()
            }
        );
        assert_eq!(
            e.to_string(),
            "\"-300 degC\" is -26.85 K, below absolute zero (-273.15 degC)"
        );
        // absolute zero itself is a temperature (a positivity check refuses it where needed)
        assert_eq!(parse_as("-273.15 degC", D::TEMPERATURE), Ok(0.0));
        assert!(parse_as("-20 °C", D::TEMPERATURE).is_ok());
    }

    #[test]
    fn celsius_only_alone() {
        for t in ["1 J/(kg degC)", "25 degC^2", "25 degC m", "1 /°C"] {
            assert_eq!(
                parse_quantity(t),
                Err(UnitError::OffsetUnit { text: t.into() }),
                "{t}"
            );
        }
        assert!(close(
            parse_as("0 °C", D::TEMPERATURE).unwrap(),
            273.15,
            1e-12
        ));
    }

    #[test]
    fn format_examples() {
        #[rustfmt::skip]
        let cases: &[(f64, D, &str)] = &[
            (3.548e6, D::PRESSURE, "3.548 MPa"), (101_325.0, D::PRESSURE, "101.3 kPa"),
            (-2.3e3, D::PRESSURE, "-2.3 kPa"), (999.96, D::PRESSURE, "1 kPa"),
            (186.6e-6, D::VOLUME, "186.6 mL"), (2.5, D::VOLUME, "2500 L"),
            (5.07e-4, D::AREA, "5.07 cm^2"), (2e-5, D::AREA, "20 mm^2"),
            (2903.0, D::TEMPERATURE, "2903 K"), (0.25, D::MASS, "250 g"),
            (1.82, D::MASS, "1.82 kg"), (0.15, D::DIMENSIONLESS, "0.15"), (3e-4, D::TIME, "300 µs"),
            (3600.0, D::TIME, "3600 s"), (7e-3, D::LENGTH, "7 mm"),
            (1800.0, D::STIFFNESS, "1.8 kN/m"), (1.2e-5, D::MASS_FLOW, "1.2e-5 kg/s"),
            (1005.0, D::SPECIFIC_HEAT, "1.005 kJ/(kg K)"), (0.028_97, D::MOLAR_MASS, "28.97 g/mol"),
            (1.8e-5, D::DYNAMIC_VISCOSITY, "18 µPa s"), (0.0, D::PRESSURE, "0 Pa"),
        ];
        for &(v, d, s) in cases {
            assert_eq!(format_si(v, d), s);
        }
        assert_eq!(format_si(f64::NAN, D::PRESSURE), "NaN Pa");
        // beyond the usual prefixes (femto to tera), a plain number in the SI unit: these were
        // "1e9 YPa", "0.001 yPa", "3.142e-9 ym", "1e33 g" and "1e7 km"
        #[rustfmt::skip]
        let far: &[(f64, D, &str)] = &[
            (1e33, D::PRESSURE, "1e33 Pa"), (1e-27, D::PRESSURE, "1e-27 Pa"),
            (-1e33, D::PRESSURE, "-1e33 Pa"), (3.142e-33, D::LENGTH, "3.142e-33 m"),
            (1e30, D::MASS, "1e30 kg"), (1e-30, D::MASS, "1e-30 kg"), (1e10, D::LENGTH, "1e10 m"),
            (1e-30, D::VOLUME, "1e-30 m^3"), (1e30, D::VOLUME, "1e30 m^3"),
            (1e-20, D::AREA, "1e-20 m^2"), (1e30, D::TIME, "1e30 s"), (1e-30, D::TIME, "1e-30 s"),
            (1e15, D::FREQUENCY, "1e15 Hz"),
        ];
        for &(v, d, s) in far {
            assert_eq!(format_si(v, d), s, "{v} {d}");
        }
        // the usual prefixes' ends are kept
        #[rustfmt::skip]
        let near: &[(f64, D, &str)] = &[
            (2e11, D::PRESSURE, "200 GPa"), (1.5e12, D::PRESSURE, "1.5 TPa"), (1e-15, D::TIME, "1 fs"),
            (2e-9, D::LENGTH, "2 nm"), (1e6, D::LENGTH, "1000 km"), (1.5e-12, D::VOLUME, "1.5 nL"),
            (1e-10, D::AREA, "0.0001 mm^2"), (3e-12, D::MASS, "3 ng"),
        ];
        for &(v, d, s) in near {
            assert_eq!(format_si(v, d), s, "{v} {d}");
        }
        assert_eq!(format_si(-0.0, D::new(-1, 0, 0, 0, 0)), "0 1/m");
        assert_eq!(format_si(0.0, D::DIMENSIONLESS), "0");
    }

    #[test]
    fn format_round_trips_to_4_significant_digits() {
        let dims: Vec<D> = NAMED
            .iter()
            .map(|n| n.dim)
            .chain([D::new(2, 1, -3, -1, 0)])
            .collect();
        for d in dims {
            for k in -30..=30 {
                for m in [1.0, 1.234_56, 3.548, 9.999_6, -4.2] {
                    let v = m * 10f64.powi(k);
                    let s = format_si(v, d);
                    let q = parse_quantity(&s).unwrap_or_else(|e| panic!("{v} {d}: {s}: {e}"));
                    assert_eq!(q.dimension, d, "{s}");
                    assert!(
                        close(q.value, v, 5.0001e-4),
                        "{v} {d} -> {s} -> {}",
                        q.value
                    );
                }
            }
        }
    }

    #[test]
    fn dimension_algebra_and_names() {
        assert_eq!(D::MASS * D::ACCELERATION, D::FORCE);
        assert_eq!(D::FORCE / D::AREA, D::PRESSURE);
        assert_eq!(D::LENGTH.powi(3), D::VOLUME);
        assert_eq!(D::DAMPING, D::FORCE * D::TIME / D::LENGTH);
        assert_eq!(D::PRESSURE.name(), Some("pressure"));
        assert_eq!(D::SPECIFIC_HEAT.si_unit(), "J/(kg K)");
        assert_eq!(D::new(2, 1, -3, -1, 0).si_unit(), "kg m^2/(s^3 K)");
        assert_eq!(D::new(-1, 0, 0, 0, 0).si_unit(), "1/m");
        assert_eq!(example_for(D::new(5, 0, 0, 0, 0)), "");
        for n in NAMED {
            let q = parse_quantity(&format!("1 {}", n.unit)).unwrap();
            assert_eq!((q.value, q.dimension), (1.0, n.dim), "{}", n.unit);
            assert_eq!(
                parse_quantity(n.example).unwrap().dimension,
                n.dim,
                "{}",
                n.example
            );
        }
    }

    #[test]
    fn prefixed_names_do_not_shadow_units() {
        for (p, _) in PREFIXES {
            for unit in UNITS.iter().filter(|u| u.prefixable) {
                let name = format!("{p}{}", unit.name);
                assert!(UNITS.iter().all(|u| u.name != name), "{name}");
            }
        }
    }

    #[test]
    fn odd_inputs_do_not_panic() {
        use UnitError::*;
        #[rustfmt::skip]
        let odd = [
            "", " ", "mm", "1e",
            "1 m^", "1 /s", "--1 m", "1 m/",
            "1 /", "1 ^2", "1 (m)", "1 m^999",
            "1e999 m", "nan", "-inf K", "1 m^-",
            "°", "1 µ", "1 m²²²", "1 m/s/s",
            "1 J/(kg K", "1 m^99 m^99", "1..2 m", ".",
            "+", "1e308 km", "\u{0}", "1 ²",
            "1 ⁻", "é", "1 m^+", "0x10",
            "1 ))", "1 /()", "1 m^-1^2", "½ in",
            "1 Pa s s s s", "1 кг",
        ];
        for t in odd {
            let _ = parse_quantity(t).map_err(|e| e.to_string());
            let _ = parse_as(t, D::LENGTH).map_err(|e| e.to_string());
        }
        let kind = |t: &str| parse_quantity(t).map_err(|e| std::mem::discriminant(&e));
        let d = |e: UnitError| Err(std::mem::discriminant(&e));
        let s = || String::new();
        let empty = Empty { example: "" };
        assert_eq!(kind(""), d(empty.clone()));
        assert_eq!(kind(" "), d(empty));
        let bad = BadNumber {
            text: s(),
            example: "",
        };
        assert_eq!(kind("mm"), d(bad.clone()));
        assert_eq!(kind("--1 m"), d(bad));
        // the example is of the kind expected, where that is known
        let e = parse_as("auto", D::MASS).unwrap_err().to_string();
        assert!(
            e.contains("does not start with a number (expected e.g. \"250 g\")"),
            "{e}"
        );
        let e = parse_quantity("auto").unwrap_err().to_string();
        assert!(e.contains("(expected e.g. \"3.5 MPa\")"), "{e}");
        assert_eq!(
            kind("1e"),
            d(UnknownUnit {
                text: s(),
                unit: s(),
                suggestion: None
            })
        );
        assert_eq!(
            kind("1 m^"),
            d(BadSyntax {
                text: s(),
                reason: s()
            })
        );
        assert_eq!(
            kind("1 m^99 m^99"),
            d(BadSyntax {
                text: s(),
                reason: s()
            })
        );
        assert_eq!(kind("nan"), d(NotFinite { text: s() }));
        assert_eq!(kind("1e308 km"), d(NotFinite { text: s() }));
    }
}
