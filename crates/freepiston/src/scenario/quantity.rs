//! Quantities in scenario files: a string with a unit (`"7 mm"`, `"3.5 MPa"`) or a bare number
//! in SI units, checked against the dimension the field expects when the file is read.

use std::fmt;
use std::marker::PhantomData;

use freepiston_units::{format_si, parse_as, Dimension};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A marker type naming the dimension of a field.
pub trait Dim {
    /// The dimension.
    const DIM: Dimension;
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
    Damping => DAMPING, SpecificHeat => SPECIFIC_HEAT, SpecificEnergy => SPECIFIC_ENERGY,
    Stiffness => STIFFNESS, Velocity => VELOCITY, Frequency => FREQUENCY,
);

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
        write!(f, "{}", format_si(self.si, D::DIM))
    }
}

impl<D: Dim> Serialize for Q<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if D::DIM == Dimension::DIMENSIONLESS {
            s.serialize_f64(self.si)
        } else {
            s.serialize_str(&format_si(self.si, D::DIM))
        }
    }
}

impl<'de, D: Dim> Deserialize<'de> for Q<D> {
    fn deserialize<De: Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        let raw = NumOrText::deserialize(de)?;
        let si = match raw {
            NumOrText::Num(v) => v,
            NumOrText::Int(v) => v as f64,
            NumOrText::Text(t) => parse_as(&t, D::DIM).map_err(serde::de::Error::custom)?,
        };
        if !si.is_finite() {
            return Err(serde::de::Error::custom("the value must be finite"));
        }
        Ok(Q::new(si))
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum NumOrText {
    Int(i64),
    Num(f64),
    Text(String),
}

/// A field that is either a keyword (`"matched"`, `"flame"`, `"eq20"`) or a quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Auto<D: Dim> {
    /// Computed by freepiston.
    Auto,
    /// Given.
    Given(Q<D>),
}

/// The keywords accepted for an automatically computed field.
pub const AUTO_WORDS: &[&str] = &["auto", "matched", "flame", "eq20"];

impl<D: Dim> Serialize for Auto<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Auto::Auto => s.serialize_str("auto"),
            Auto::Given(q) => q.serialize(s),
        }
    }
}

impl<'de, D: Dim> Deserialize<'de> for Auto<D> {
    fn deserialize<De: Deserializer<'de>>(de: De) -> Result<Self, De::Error> {
        let raw = NumOrText::deserialize(de)?;
        match raw {
            NumOrText::Text(t) if AUTO_WORDS.contains(&t.trim()) => Ok(Auto::Auto),
            NumOrText::Text(t) => parse_as(&t, D::DIM)
                .map(|v| Auto::Given(Q::new(v)))
                .map_err(|e| serde::de::Error::custom(format!("{e} (or one of {AUTO_WORDS:?})"))),
            NumOrText::Num(v) => Ok(Auto::Given(Q::new(v))),
            NumOrText::Int(v) => Ok(Auto::Given(Q::new(v as f64))),
        }
    }
}
