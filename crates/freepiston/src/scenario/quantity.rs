//! Quantities in scenario files: a string with a unit (`"7 mm"`, `"3.5 MPa"`) or a bare number
//! in SI units, checked against the dimension the field expects when the file is read.

use std::fmt;
use std::marker::PhantomData;

use freepiston_units::{format_exact, parse_as, Dimension};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A marker type naming the dimension of a field.
pub trait Dim {
    /// The dimension.
    const DIM: Dimension;
    /// What a field of this kind expects, for a value of the wrong dimension, when the
    /// dimension alone would name the wrong quantity (a damping coefficient has the
    /// dimension of a mass flow rate): `None` leaves the message to the units parser.
    const EXPECTED: Option<&'static str> = None;
    /// The SI unit as this kind of field writes it, where it differs from the dimension's
    /// (`N·s/m` for a damping coefficient, not the `kg/s` of a mass flow rate).
    const SI_UNIT: Option<&'static str> = None;
}

macro_rules! dims {
    ($($name:ident => $d:ident),* $(,)?) => {$(
        #[doc = concat!("Marker for ", stringify!($d), ".")]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name;
        impl Dim for $name { const DIM: Dimension = Dimension::$d; }
    )*};
}
dims!(
    Length => LENGTH, Area => AREA, Volume => VOLUME, Mass => MASS, Time => TIME,
    Pressure => PRESSURE, Temperature => TEMPERATURE, Force => FORCE,
    SpecificHeat => SPECIFIC_HEAT, SpecificEnergy => SPECIFIC_ENERGY,
    Stiffness => STIFFNESS, Velocity => VELOCITY, Frequency => FREQUENCY,
);

/// Marker for DAMPING (a viscous friction coefficient, N·s/m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damping;
impl Dim for Damping {
    const DIM: Dimension = Dimension::DAMPING;
    const EXPECTED: Option<&'static str> =
        Some("a damping coefficient in N·s/m (e.g. \"1.5 N s/m\")");
    const SI_UNIT: Option<&'static str> = Some("N·s/m");
}

/// A value in SI units with the dimension `D`, read from `"3.5 MPa"` or `3.5e6`.
#[derive(Clone, Copy, PartialEq)]
pub struct Q<D: Dim> {
    /// SI value.
    pub si: f64,
    _d: PhantomData<D>,
}

impl<D: Dim> Q<D> {
    /// From an SI value.
    pub const fn new(si: f64) -> Self {
        Self {
            si,
            _d: PhantomData,
        }
    }
}

impl<D: Dim> fmt::Debug for Q<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", format_exact(self.si, D::DIM))
    }
}

/// A value of a field of kind `D` for a message, with 4 significant digits, in the unit the
/// kind names where it has its own (`"-0.001 N s/m"` for a damping coefficient, not the
/// `"kg/s"` of its dimension), else as [`freepiston_units::format_si`] writes it.
pub(crate) fn format_field<D: Dim>(v: f64) -> String {
    match D::SI_UNIT {
        Some(unit) if v.is_finite() => {
            let r: f64 = format!("{v:.3e}").parse().unwrap_or(v);
            format!("{r} {}", unit.replace('·', " "))
        }
        _ => freepiston_units::format_si(v, D::DIM),
    }
}

/// Written with its unit and every digit it needs to read back exactly (a saved scenario
/// reads back as the same scenario). A field whose kind names its own SI unit is written in
/// it (a damping coefficient as `"0.05 N s/m"`, not the `"0.05 kg/s"` of its dimension).
impl<D: Dim> Serialize for Q<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match D::SI_UNIT {
            _ if D::DIM == Dimension::DIMENSIONLESS => s.serialize_f64(self.si),
            // (an SI unit's factor is 1: the shortest decimal reads back exactly)
            Some(unit) if self.si.is_finite() => {
                s.serialize_str(&format!("{} {}", self.si, unit.replace('·', " ")))
            }
            _ => s.serialize_str(&format_exact(self.si, D::DIM)),
        }
    }
}

/// A quoted value of a field of dimension `dim` [SI]. A quoted number without a unit is
/// refused for a dimensional field: `mass = "250"` would otherwise be 250 kg where the writer
/// likely meant grams; a bare (unquoted) number is the way to give SI.
fn quoted<D: Dim>(text: &str) -> Result<f64, String> {
    let dim = D::DIM;
    let v = parse_as(text, dim).map_err(|e| match (e, D::EXPECTED) {
        (freepiston_units::UnitError::WrongDimension { text, found, .. }, Some(expected)) => {
            let found = found.name().map_or_else(
                || format!("has unit {}", found.si_unit()),
                |n| {
                    let an = n.starts_with(['a', 'e', 'i', 'o', 'u']);
                    format!("is {} {n}", if an { "an" } else { "a" })
                },
            );
            format!("{text:?} {found}, expected {expected}")
        }
        (e, _) => e.to_string(),
    })?;
    let unitless = freepiston_units::parse_quantity(text)
        .is_ok_and(|q| q.dimension == Dimension::DIMENSIONLESS);
    if unitless && dim != Dimension::DIMENSIONLESS {
        let example = match D::SI_UNIT {
            Some(_) => "1.5 N s/m",
            None => freepiston_units::example_for(dim),
        };
        let eg = if example.is_empty() {
            String::new()
        } else {
            format!(" (e.g. {example:?})")
        };
        let si = D::SI_UNIT.map_or_else(|| dim.si_unit(), str::to_string);
        // the bare form of the example, so that the advice is not to write `250` for a 250 kg
        // piston where 250 g was meant
        let bare = parse_as(example, dim)
            .ok()
            // (nothing to add where the example is in the SI unit already: "1.5 N s/m")
            .filter(|v| example.split(' ').next() != Some(v.to_string().as_str()))
            .map_or_else(String::new, |v| format!(": {v} for {example:?}"));
        return Err(format!(
            "{:?} has no unit: a quoted value takes one{eg}, or write a bare number (without quotes) in {si}{bare}",
            text.trim(),
        ));
    }
    Ok(v)
}

impl<'de, D: Dim> Deserialize<'de> for Q<D> {
    fn deserialize<De: Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        let raw = NumOrText::read::<D, De>(de)?;
        let si = match raw {
            NumOrText::Num(v) => v,
            NumOrText::Int(v) => v as f64,
            NumOrText::Text(t) => quoted::<D>(&t).map_err(serde::de::Error::custom)?,
        };
        finite_si::<D, De>(si).map(Q::new)
    }
}

/// A value read as NaN or ±∞ (`nan`, `inf` in TOML) is refused with the words of a
/// non-finite value set in code ([`super::check::NOT_FINITE`]), the value shown with its unit.
fn finite_si<'de, D: Dim, De: Deserializer<'de>>(si: f64) -> Result<f64, De::Error> {
    if si.is_finite() {
        Ok(si)
    } else {
        Err(serde::de::Error::custom(format!(
            "{}: {}",
            freepiston_units::format_si(si, D::DIM),
            super::check::NOT_FINITE
        )))
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum NumOrText {
    Int(i64),
    Num(f64),
    Text(String),
}

impl NumOrText {
    /// A number or a string for a field of dimension `D`; anything else (`true`, a table) is
    /// refused saying what the field takes, not in serde's words ("data did not match any
    /// variant of untagged enum").
    fn read<'de, D: Dim, De: Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        NumOrText::deserialize(de).map_err(|e: De::Error| {
            // a missing field keeps serde's words, which name it
            if e.to_string().starts_with("missing field") {
                return e;
            }
            let example = freepiston_units::example_for(D::DIM);
            serde::de::Error::custom(match D::DIM.name() {
                Some(n) if !example.is_empty() => format!(
                    "expected a {n} with its unit in quotes (e.g. {example:?}) or a bare number in SI"
                ),
                _ if D::DIM == Dimension::DIMENSIONLESS => "expected a number".to_string(),
                _ => format!("expected a number in {}", D::DIM.si_unit()),
            })
        })
    }
}

/// Every keyword some [`Auto`] field takes for "computed by freepiston"; each field takes only
/// its own, `AUTO_WORDS[K]`.
pub const AUTO_WORDS: &[&str] = &["matched", "flame", "eq20", "auto"];
/// `"matched"`: the start position that matches the energies (Riofrio & Barth Eq. 9).
pub const MATCHED: usize = 0;
/// `"flame"`: the constant-volume adiabatic flame temperature of the charge.
pub const FLAME: usize = 1;
/// `"eq20"`: the injection pressure of Riofrio & Barth Eq. 20.
pub const EQ20: usize = 2;
/// `"auto"`: a value derived from the other inputs (the mean piston speed).
pub const AUTO: usize = 3;

/// A field that is either its keyword `AUTO_WORDS[K]` (`"matched"`, `"flame"`, `"eq20"`,
/// `"auto"`: computed by freepiston) or a quantity of dimension `D`. Another field's keyword is
/// refused, by name, rather than read as this one's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Auto<D: Dim, const K: usize> {
    /// Computed by freepiston.
    Auto,
    /// Given.
    Given(Q<D>),
}

impl<D: Dim, const K: usize> Auto<D, K> {
    /// The field's keyword.
    pub const WORD: &'static str = AUTO_WORDS[K];
}

/// For an optional [`Auto`] field whose default is its keyword (`#[serde(default,
/// deserialize_with = "auto_is_default")]`): the keyword written out reads as the field left out,
/// so that `mean_piston_speed = "auto"` in a copy of a preset is no edit of it.
pub fn auto_is_default<'de, D: Dim, const K: usize, De: Deserializer<'de>>(
    de: De,
) -> Result<Option<Auto<D, K>>, De::Error> {
    // (`null`, as serde writes the field left out to JSON, reads as left out too)
    Ok(match Option::<Auto<D, K>>::deserialize(de)? {
        Some(Auto::Auto) | None => None,
        given => given,
    })
}

impl<D: Dim, const K: usize> Serialize for Auto<D, K> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Auto::Auto => s.serialize_str(Self::WORD),
            Auto::Given(q) => q.serialize(s),
        }
    }
}

impl<'de, D: Dim, const K: usize> Deserialize<'de> for Auto<D, K> {
    fn deserialize<De: Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        let raw = NumOrText::read::<D, De>(de)?;
        let takes = || {
            let what = match (D::DIM.name(), freepiston_units::example_for(D::DIM)) {
                (Some(n), e) if !e.is_empty() => format!("a {n} (e.g. {e:?})"),
                (Some(n), _) => format!("a {n}"),
                (None, _) => format!("a value in {}", D::DIM.si_unit()),
            };
            format!("{what} or \"{}\"", Self::WORD)
        };
        match raw {
            NumOrText::Text(t) if t.trim() == Self::WORD => Ok(Auto::Auto),
            NumOrText::Text(t) if AUTO_WORDS.contains(&t.trim()) => {
                Err(serde::de::Error::custom(format!(
                    "\"{}\" is another field's keyword; this field takes {}",
                    t.trim(),
                    takes()
                )))
            }
            NumOrText::Text(t) => quoted::<D>(&t)
                .map_err(|e| serde::de::Error::custom(format!("{e}; this field takes {}", takes())))
                .and_then(finite_si::<D, De>)
                .map(|v| Auto::Given(Q::new(v))),
            NumOrText::Num(v) => finite_si::<D, De>(v).map(|v| Auto::Given(Q::new(v))),
            NumOrText::Int(v) => Ok(Auto::Given(Q::new(v as f64))),
        }
    }
}

/// A count field (`simulation.max_cycles`, `simulation.shots`) read as TOML writes whole
/// numbers, so that a negative one is refused with the field's range (`range`, in the words
/// of [`super::check::count_range`], as one out of range is) rather than serde's "invalid
/// value: integer `-200`, expected usize"; the range itself is checked by `validate`, for a
/// scenario built in code too. A fraction or a quoted number keeps the words of a wrong type
/// ("expected a whole number").
pub fn count<'de, De: Deserializer<'de>>(
    de: De,
    range: (usize, usize),
) -> Result<usize, De::Error> {
    let v = i64::deserialize(de)?;
    usize::try_from(v).map_err(|_| {
        serde::de::Error::invalid_value(
            serde::de::Unexpected::Signed(v),
            &super::check::count_range(range.0, range.1).as_str(),
        )
    })
}
