//! Scenario files: readable TOML design files with units, validated into networks.
//!
//! A scenario names its machine `kind`; each kind has its own schema (see `docs/scenario.md`).
//! Reading reports the first problem as a [`ScenarioError`] naming the field path, the value and
//! what is allowed, and suggests the nearest field name for a typo.

pub mod check;
pub mod fpc;
pub mod hcci;
pub mod presets;
pub mod quantity;

use serde::de::DeserializeOwned;
use thiserror::Error;

pub use fpc::FpcScenario;
pub use hcci::HcciScenario;

/// A problem with a scenario file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// The file is not valid TOML.
    #[error("not a valid TOML file: {message}")]
    Syntax {
        /// The parser's message (with line and column).
        message: String,
    },
    /// A field has a value that is not allowed.
    #[error("`{path}`{}: {allowed}", if value.is_empty() { String::new() } else { format!(" = {value}") })]
    Invalid {
        /// Dotted path of the field (`combustion.area`).
        path: String,
        /// The value as written or as understood.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A field whose value is of the wrong TOML type (a number in quotes, a fraction where a
    /// count is wanted).
    #[error("`{path}` = {value}: {allowed}")]
    WrongType {
        /// Dotted path of the field.
        path: String,
        /// The value as written.
        value: String,
        /// The TOML type given: `string`, `integer`, `floating point`, `boolean`, or serde's
        /// description of another.
        found: String,
        /// What the field takes.
        allowed: String,
    },
    /// A field that this kind of scenario does not have.
    #[error("unknown field `{path}`{}; allowed here: {}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default(), allowed.join(", "))]
    UnknownField {
        /// Dotted path of the unknown field.
        path: String,
        /// The nearest allowed name, if one is close.
        suggestion: Option<String>,
        /// The allowed names at that level.
        allowed: Vec<String>,
    },
    /// A required field is missing.
    #[error("missing field `{path}`{}", example.as_ref().map(|e| format!(" (e.g. {e})")).unwrap_or_default())]
    Missing {
        /// Dotted path of the missing field.
        path: String,
        /// The field as a built-in preset of the same kind writes it, with its unit
        /// (`mass = "5 g" in the tian2009 preset`), where one has it.
        example: Option<String>,
    },
    /// An unknown preset name.
    #[error("unknown preset \"{name}\"{}; available: {}", suggestion.as_ref().map(|s| format!(" (did you mean \"{s}\"?)")).unwrap_or_default(), available.join(", "))]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The nearest preset name.
        suggestion: Option<String>,
        /// All preset names.
        available: Vec<String>,
    },
}

impl ScenarioError {
    /// Shorthand for an invalid value.
    pub fn invalid(
        path: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        ScenarioError::Invalid {
            path: path.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// How far the mole fractions of `ambient.air` may sum from 1 [-]: 1e-3, above the rounding
/// of fractions written to three or four digits (dry air's sum to 1.00000).
pub const AIR_SUM_TOLERANCE: f64 = 1e-3;

/// Sums of the parts of `ambient.air` taken for mole fractions that do not add up (a typo or a
/// forgotten species), and refused: within 10 % of 1 but not within [`AIR_SUM_TOLERANCE`].
pub const AIR_NEAR_ONE: f64 = 0.1;

/// The mole fractions of `ambient.air` (both kinds of scenario): `"dry-air"`, or a composition
/// of relative amounts in moles, normalised as Cantera does (`"N2:0.79, O2:0.21"`, or
/// `"O2:1, N2:3.76"`). A set of parts that sums to nearly but not quite 1 (`"N2:0.79, O2:0.20"`,
/// within [`AIR_NEAR_ONE`] of 1 and more than [`AIR_SUM_TOLERANCE`] from it) is refused with its
/// sum: it reads as mole fractions with a typo or a forgotten species, which normalising would
/// hide.
pub fn air_mole_fractions(air: &str) -> Result<Vec<(String, f64)>, ScenarioError> {
    if air.trim() == "dry-air" {
        return Ok(freepiston_gas::dry_air_mole_fractions());
    }
    let moles = freepiston_gas::parse_composition(air)
        .map_err(|e| ScenarioError::invalid("ambient.air", air, e.to_string()))?;
    let sum: f64 = moles.iter().map(|(_, x)| x).sum();
    let off = (sum - 1.0).abs();
    if off > AIR_SUM_TOLERANCE && off <= AIR_NEAR_ONE {
        return Err(ScenarioError::invalid(
            "ambient.air",
            format!("\"{air}\""),
            format!(
                "the parts sum to {sum:.6}: as mole fractions they must sum to 1 (within \
                 {AIR_SUM_TOLERANCE}), e.g. \"N2:0.79, O2:0.21\"; relative amounts such as \
                 \"O2:1, N2:3.76\" are normalised, or write \"dry-air\""
            ),
        ));
    }
    // the air is what the fuel burns with: without oxygen the error would otherwise surface
    // later as the fuel's
    if !moles
        .iter()
        .any(|(n, x)| n.trim().eq_ignore_ascii_case("O2") && *x > 0.0)
    {
        return Err(ScenarioError::invalid(
            "ambient.air",
            format!("\"{air}\""),
            "contains no O2, so the fuel cannot burn: give the oxygen, e.g. \"N2:0.79, O2:0.21\", or write \"dry-air\"",
        ));
    }
    Ok(moles)
}

/// The nearest candidate to `word` by Levenshtein distance, if it is reasonably close.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    // Each candidate is judged against its own length (a short name must be nearly the word, a
    // long one may differ more), and among those close enough the nearest wins, a name the
    // word begins first on a tie: `leak` is `leakage`, not the equally distant `gas`, which
    // its length rules out.
    let mut best: Option<(usize, bool, &str)> = None;
    for c in candidates {
        let d = strsim::levenshtein(word, c);
        if d > (c.len().max(word.len()) / 2).max(2) {
            continue;
        }
        let prefix = c.starts_with(word);
        if best.is_none_or(|(bd, bp, _)| d < bd || (d == bd && prefix && !bp)) {
            best = Some((d, prefix, c));
        }
    }
    best.map(|(_, _, c)| c.to_string())
}

/// Deserialize TOML text into `T`, turning serde's messages into path-naming errors.
pub fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Syntax {
        message: e.to_string(),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().to_string();
        table_for_a_name(text, &path).unwrap_or_else(|| classify(&path, &msg))
    })
}

/// A table given for a named choice (`model = {x = 1}`), which serde reads as an enum's
/// variant named by the table's key and refuses as the name `"x"`: said as what it is, with
/// the names the field takes. `None` where the field at `path` is no named choice or its value
/// is no table.
fn table_for_a_name(text: &str, path: &str) -> Option<ScenarioError> {
    let names = choices_of(path)?;
    let mut v = toml::Value::Table(text.parse::<toml::Table>().ok()?);
    for key in path.split('.') {
        v = v.get(key)?.clone();
    }
    let toml::Value::Table(t) = v else {
        return None;
    };
    let leaf = path.rsplit('.').next().unwrap_or(path);
    // (as an inline table: `{ x = 1 }`)
    let fields: Vec<String> = t
        .iter()
        .map(|(k, v)| format!("{k} = {}", v.to_string().trim()))
        .collect();
    let shown = if fields.is_empty() {
        "{}".to_string()
    } else {
        format!("{{ {} }}", fields.join(", "))
    };
    Some(ScenarioError::invalid(
        path,
        shown,
        format!(
            "a table was given where a name is expected: one of {}, in quotes (e.g. {leaf} = \"{}\")",
            names.join(", "),
            names.first().cloned().unwrap_or_default()
        ),
    ))
}

/// `"a", "b" or "c"`: a list of allowed words as a message gives them.
fn quoted_list(words: &[&str]) -> String {
    let q: Vec<String> = words.iter().map(|w| format!("\"{w}\"")).collect();
    match q.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    }
}

/// TOML text (as the `toml` crate writes it) with every bare floating-point value far from 1
/// in scientific notation: the crate writes `1e-7` as `0.0000001` and a species mass as
/// `0.00000000016773552325108317`; they become `1e-7` and `1.6773552325108317e-10`, the
/// same double (Rust's shortest representation that reads back exactly). Values from 1e-3 to
/// 1e15, integers, strings, arrays and inline tables are left as they are.
pub fn readable_floats(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let (body, end) = match line.strip_suffix('\n') {
            Some(b) => (b, "\n"),
            None => (line, ""),
        };
        let rewritten = body.split_once(" = ").and_then(|(key, value)| {
            let v = value.trim();
            let float = v.contains(['.', 'e', 'E'])
                && v.bytes()
                    .all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b));
            let x: f64 = v.parse().ok().filter(|_| float)?;
            let a = x.abs();
            (x.is_finite() && a != 0.0 && !(1e-3..1e15).contains(&a))
                .then(|| format!("{key} = {x:e}"))
        });
        out.push_str(rewritten.as_deref().unwrap_or(body));
        out.push_str(end);
    }
    out
}

/// Turn a serde message at `path` into a structured error.
fn classify(path: &str, msg: &str) -> ScenarioError {
    let path_of = |leaf: &str| {
        let base = path.trim_end_matches(leaf).trim_end_matches('.');
        let base = if base == "." { "" } else { base };
        if base.is_empty() {
            leaf.to_string()
        } else {
            format!("{base}.{leaf}")
        }
    };
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let (field, tail) = rest.split_once('`').unwrap_or((rest, ""));
        let allowed: Vec<String> = tail
            .split('`')
            .skip(1)
            .step_by(2)
            .map(|s| s.to_string())
            .collect();
        let suggestion = nearest(field, allowed.iter().map(|s| s.as_str()));
        let full = if path.ends_with(field) {
            path.to_string()
        } else {
            path_of(field)
        };
        return ScenarioError::UnknownField {
            path: full,
            suggestion,
            allowed,
        };
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let p = if path == "." || path.is_empty() {
            field.to_string()
        } else {
            format!("{path}.{field}")
        };
        return ScenarioError::Missing {
            path: p,
            example: None,
        };
    }
    if let Some(rest) = msg.strip_prefix("unknown variant `") {
        let (v, tail) = rest.split_once('`').unwrap_or((rest, ""));
        let allowed: Vec<&str> = tail.split('`').skip(1).step_by(2).collect();
        let hint = nearest(v, allowed.iter().copied())
            .map(|s| format!(" (did you mean \"{s}\"?)"))
            .unwrap_or_default();
        return ScenarioError::invalid(
            path,
            format!("\"{v}\""),
            format!("one of {}{hint}", allowed.join(", ")),
        );
    }
    // a quantity read as NaN or ±∞ (`nan`, `inf`): the value and the words of a non-finite
    // value set in code (`check::NOT_FINITE`)
    if let Some(value) = msg.strip_suffix(&format!(": {}", check::NOT_FINITE)) {
        return check::not_finite(path, value);
    }
    // a negative count (`max_cycles = -200`): the value and the field's range, as a count
    // field reads it (`quantity::count`), or in words for serde's own "expected usize"
    if let Some(rest) = msg.strip_prefix("invalid value: ") {
        if let Some((found, expected)) = rest.rsplit_once(", expected ") {
            let value = ["integer ", "floating point ", "string "]
                .iter()
                .find_map(|k| found.strip_prefix(k))
                .unwrap_or(found)
                .trim_matches('`');
            // (a count field's own words begin with "must": `check::count_range`)
            let allowed = match expected {
                "u8" | "u16" | "u32" | "u64" | "usize" => {
                    "must be a whole number, 0 or more".to_string()
                }
                other if other.starts_with("must ") => other.to_string(),
                other => format!("must be {other}"),
            };
            return ScenarioError::invalid(path, value, allowed);
        }
    }
    if let Some(rest) = msg.strip_prefix("invalid type: ") {
        if let Some((found, expected)) = rest.rsplit_once(", expected ") {
            return invalid_type(path, found, expected);
        }
    }
    // a number or a boolean for a named choice (`reservoir.model = 1`): toml says only
    // "wanted string or table"
    if msg.contains("wanted string or table") {
        if let Some(names) = choices_of(path) {
            let example = names.first().cloned().unwrap_or_default();
            let leaf = path.rsplit('.').next().unwrap_or(path);
            return ScenarioError::invalid(
                path,
                "",
                format!(
                    "expected one of {}, in quotes (e.g. {leaf} = \"{example}\")",
                    names.join(", ")
                ),
            );
        }
    }
    ScenarioError::invalid(path, "", msg.to_string())
}

/// The names a named-choice field at `path` takes (`reservoir.model`: held, finite), read from
/// its type's own error for a name it does not have, so that they cannot drift from the type.
fn choices_of(path: &str) -> Option<Vec<String>> {
    use serde::de::value::{Error, StrDeserializer};
    use serde::Deserialize;
    fn names<'de, T: Deserialize<'de>>() -> Option<Vec<String>> {
        let e = T::deserialize(StrDeserializer::<Error>::new("\u{1}")).err()?;
        let text = e.to_string();
        let (_, expected) = text.split_once("expected ")?;
        let v: Vec<String> = expected
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        (!v.is_empty()).then_some(v)
    }
    let mut parts = path.rsplit('.');
    let leaf = parts.next()?;
    let parent = parts.next().unwrap_or("");
    match (parent, leaf) {
        ("reservoir", "model") => names::<fpc::ReservoirModel>(),
        ("heat_transfer", "model") => names::<hcci::HeatModel>(),
        (_, "gas") => names::<fpc::GasModel>(),
        ("combustion", "start") => names::<fpc::Start>(),
        ("simulation", "until") => names::<fpc::Until>(),
        _ => None,
    }
}

/// serde's "invalid type: string \"1.0\", expected f64" in a designer's words: the value given
/// and what the field takes, without Rust's type names.
fn invalid_type(path: &str, found: &str, expected: &str) -> ScenarioError {
    let (kind, value) = ["string", "integer", "floating point", "boolean"]
        .into_iter()
        .find_map(|k| {
            found
                .strip_prefix(k)
                .and_then(|v| v.strip_prefix(' '))
                .map(|v| (k.to_string(), v.trim_matches('`').to_string()))
        })
        .unwrap_or_else(|| (found.to_string(), found.to_string()));
    let quoted = kind == "string";
    let wanted = match expected {
        _ if expected.starts_with("struct ") || expected.starts_with("map") => {
            "expected a table of fields".to_string()
        }
        "f64" | "f32" => {
            if quoted {
                plain_number_wanted(path, &value)
            } else {
                "expected a number (e.g. 0.75)".to_string()
            }
        }
        "u8" | "u16" | "u32" | "u64" | "usize" | "i32" | "i64" => {
            if quoted {
                "expected a whole number, without quotes (e.g. 20)".to_string()
            } else {
                "expected a whole number (e.g. 20)".to_string()
            }
        }
        "a boolean" | "bool" => "expected true or false, without quotes".to_string(),
        other => format!("expected {other}"),
    };
    ScenarioError::WrongType {
        path: path.to_string(),
        value,
        found: kind,
        allowed: wanted,
    }
}

/// What a plain-number field given a quoted value takes, in the words of its unit
/// ([`PLAIN_NUMBER_UNITS`]) and, where the quoted value reads as a quantity of that unit, with
/// its bare number: `density = "7850 kg/m^3"` is told `expected a plain number in kg/m^3,
/// without quotes (e.g. density = 7850)`, `oil_sealing = "30 %"` `(e.g. oil_sealing = 0.3)`.
fn plain_number_wanted(path: &str, value: &str) -> String {
    let leaf = path.rsplit('.').next().unwrap_or(path);
    let unit = PLAIN_NUMBER_UNITS
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, u)| *u);
    let dim = match unit {
        Some("") => Some(freepiston_units::Dimension::DIMENSIONLESS),
        Some(u) => freepiston_units::parse_quantity(&format!("1 {u}"))
            .ok()
            .map(|q| q.dimension),
        None => None,
    };
    let text = value.trim_matches('"');
    // the quoted value as the field's bare number, if it has the field's kind (a quoted bare
    // number, "0.5", is the number itself)
    let bare = dim
        .or_else(|| {
            freepiston_units::parse_quantity(text)
                .ok()
                .filter(|q| q.dimension == freepiston_units::Dimension::DIMENSIONLESS)
                .map(|q| q.dimension)
        })
        .and_then(|d| freepiston_units::parse_as(text, d).ok())
        .filter(|v| v.is_finite());
    // (in the shortest form that reads back, with an exponent for a very small or large value:
    // `c1 = 1e-12`, not `c1 = 0.000000000001`)
    let example = bare.map_or_else(
        || "0.75".to_string(),
        |v| format!("{leaf} = {}", check::plain_number(v)),
    );
    match unit {
        Some(u) if !u.is_empty() => {
            format!("expected a plain number in {u}, without quotes (e.g. {example})")
        }
        _ => format!("expected a plain number, without quotes (e.g. {example})"),
    }
}

/// The `kind` of a scenario file, read before the full schema.
pub fn kind_of(text: &str) -> Result<String, ScenarioError> {
    let v: toml::Table = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
        message: e.to_string(),
    })?;
    match v.get("kind") {
        Some(toml::Value::String(s)) => Ok(s.clone()),
        Some(other) => Err(ScenarioError::invalid(
            "kind",
            other,
            format!("a string, one of {}", quoted_list(KINDS)),
        )),
        None => Err(ScenarioError::Missing {
            path: "kind".into(),
            example: Some(format!("kind = \"{}\"", KINDS.join("\" or \""))),
        }),
    }
}

/// Machine kinds freepiston can simulate.
pub const KINDS: &[&str] = &["free-piston-compressor", "hcci-free-piston-engine"];

/// The SI unit of each scenario field that is written as a plain number (it takes no unit
/// string) but is a quantity or a known pure number, as `docs/scenario.md` gives it: `(field,
/// unit)`, `""` for a dimensionless one. Tables of results name a varied field's column by it
/// (`crankcase.reed.density [kg/m^3]`); a plain-number field missing here has no unit the
/// scenario states (`combustion.ignition.c1`, whose unit depends on the exponents).
pub const PLAIN_NUMBER_UNITS: &[(&str, &str)] = &[
    // the HCCI engine
    ("crankcase.reed.density", "kg/m^3"),
    ("combustion.ignition.c2", "K"),
    ("combustion.ignition.threshold", "mol/m^3"),
    ("combustion.ignition.n", ""),
    ("combustion.ignition.a", ""),
    ("combustion.ignition.b", ""),
    ("combustion.burn.a", ""),
    ("combustion.burn.m", ""),
    ("cylinder.heat_transfer.a", ""),
    ("cylinder.heat_transfer.b", ""),
    ("cylinder.heat_transfer.c_burning", ""),
    ("cylinder.heat_transfer.c_other", ""),
    ("cylinder.scavenging.displacement", ""),
    ("cylinder.scavenging.short_circuit", ""),
    // the free-piston compressor
    ("combustion.wiebe_a", ""),
    ("combustion.wiebe_m", ""),
];

/// A number written without a unit in a field that has one, read in SI: `mass = 5` is 5 kg.
/// The scenario format allows it (a bare number is the way to give SI), but a writer who
/// meant grams gets an engine that makes no sense, so a run says what was read.
#[derive(Clone, Debug, PartialEq)]
pub struct BareNumber {
    /// Dotted path of the field (`piston.mass`).
    pub path: String,
    /// The number as written.
    pub value: f64,
    /// The value as read, with its unit (`"5 kg"`).
    pub read_as: String,
}

impl std::fmt::Display for BareNumber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "`{}` = {} has no unit and is read in SI, as {} (write the unit to be sure, e.g. \"{}\")",
            self.path, self.value, self.read_as, self.read_as
        )
    }
}

/// The bare numbers of `text` (the TOML a scenario was read from) in fields that have a unit:
/// where the text has a number and the scenario, written back, has a quantity with its unit.
pub fn bare_numbers(text: &str, scenario: &Scenario) -> Vec<BareNumber> {
    let Ok(written) = text.parse::<toml::Table>() else {
        return Vec::new();
    };
    let read = match scenario {
        Scenario::Fpc(s) => serde_json::to_value(s),
        Scenario::Hcci(s) => serde_json::to_value(s),
    };
    let Ok(read) = read else {
        return Vec::new();
    };
    fn walk(path: &str, w: &toml::Value, r: &serde_json::Value, out: &mut Vec<BareNumber>) {
        match (w, r) {
            (toml::Value::Table(t), serde_json::Value::Object(o)) => {
                for (k, v) in t {
                    if let Some(rv) = o.get(k) {
                        let p = if path.is_empty() {
                            k.clone()
                        } else {
                            format!("{path}.{k}")
                        };
                        walk(&p, v, rv, out);
                    }
                }
            }
            (toml::Value::Integer(_) | toml::Value::Float(_), serde_json::Value::String(q)) => {
                let value = match w {
                    toml::Value::Integer(i) => *i as f64,
                    toml::Value::Float(x) => *x,
                    _ => return,
                };
                out.push(BareNumber {
                    path: path.to_string(),
                    value,
                    read_as: q.clone(),
                });
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", &toml::Value::Table(written), &read, &mut out);
    out
}

/// A scenario of any kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Scenario {
    /// The Riofrio–Barth free piston compressor.
    Fpc(Box<FpcScenario>),
    /// The Tian et al. miniature HCCI free-piston engine compressor.
    Hcci(Box<HcciScenario>),
}

/// A missing field's error with the field as the built-in preset `preset` writes it
/// (`mass = "5 g" in the tian2009 preset`), so that the message shows the unit and the form
/// the field takes; any other error, or a field the preset leaves out, unchanged.
fn with_example(e: ScenarioError, preset: &str) -> ScenarioError {
    let ScenarioError::Missing {
        path,
        example: None,
    } = e
    else {
        return e;
    };
    let value = presets::find(preset)
        .ok()
        .and_then(|p| p.toml.parse::<toml::Table>().ok())
        .and_then(|t| {
            let mut v = toml::Value::Table(t);
            for key in path.split('.') {
                v = v.get(key)?.clone();
            }
            Some(v)
        })
        .filter(|v| !v.is_array());
    let leaf = path.rsplit('.').next().unwrap_or(&path);
    let example = value.map(|v| match v {
        // (the ignition coefficients are a fit, which a command writes)
        toml::Value::Table(_) if path == "combustion.ignition" => format!(
            "a [{path}] table as in the {preset} preset, or one that `freepiston fit-ignition` writes"
        ),
        toml::Value::Table(_) => format!("a [{path}] table as in the {preset} preset"),
        v => format!("{leaf} = {v} in the {preset} preset"),
    });
    ScenarioError::Missing { path, example }
}

impl Scenario {
    /// Read a scenario from TOML text and check each field (its unit, its range, the fields it
    /// needs). What needs the gas data or the assembled machine (whether the fuel and the air
    /// are known species, whether the geometry fits together) is checked when the model is
    /// built, by `simulate` or by [`Scenario::check`].
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let kind = kind_of(text)?;
        match kind.as_str() {
            "free-piston-compressor" => {
                let example = |e| with_example(e, "riofrio-barth");
                let s: FpcScenario = from_toml(text).map_err(example)?;
                s.validate().map_err(example)?;
                Ok(Scenario::Fpc(Box::new(s)))
            }
            "hcci-free-piston-engine" => {
                let example = |e| with_example(e, "tian2009");
                let s: HcciScenario = from_toml(text).map_err(example)?;
                s.validate().map_err(example)?;
                Ok(Scenario::Hcci(Box::new(s)))
            }
            other => Err(ScenarioError::invalid(
                "kind",
                format!("\"{other}\""),
                format!(
                    "one of {}{}",
                    quoted_list(KINDS),
                    nearest(other, KINDS.iter().copied())
                        .map(|s| format!(" (did you mean \"{s}\"?)"))
                        .unwrap_or_default()
                ),
            )),
        }
    }

    /// Every check a run would make before it starts: builds the machine's model (the fuel,
    /// the air and the geometry together; [`crate::fpc::FpcModel::new`],
    /// [`crate::hcci::HcciModel::new`]) without running it. For input checked up front (a
    /// form, an editor), so that a scenario that passes runs.
    ///
    /// It also builds the network of the first shot or of the run, whose elements check
    /// their parameters once more; a value they refuse is named by its scenario field
    /// ([`check::network_error`]).
    pub fn check(&self) -> Result<(), ScenarioError> {
        match self {
            // (the model checks its first shot's network itself, `FpcModel::check_network`)
            Scenario::Fpc(s) => crate::fpc::FpcModel::new(s).map(|_| ()),
            Scenario::Hcci(s) => crate::hcci::HcciModel::new(s)?
                .network()
                .map(|_| ())
                .map_err(|e| hcci::network_error(&e)),
        }
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        match self {
            Scenario::Fpc(s) => &s.name,
            Scenario::Hcci(s) => &s.name,
        }
    }

    /// The fields given that the run does not use, each with why: `(path, why)`. A burned
    /// start's spark settings (`combustion.spark_time`, `burn_duration`, `target_pressure`:
    /// the charge is products from the first instant) and an adiabatic cylinder's Annand
    /// coefficients. They are accepted (switching the start or the heat transfer back uses
    /// them again), and `simulate` notes each, so that a value set there is not taken for one
    /// that acts. (A spark start's `initial_temperature`, which would contradict the charge's
    /// temperature, is refused instead.)
    pub fn ignored_fields(&self) -> Vec<(String, &'static str)> {
        let mut out = Vec::new();
        match self {
            Scenario::Fpc(s) => {
                let c = &s.combustion;
                if c.start == fpc::Start::Burned {
                    let why = "a burned start (combustion.start = \"burned\") begins with the \
                               charge's products: there is no spark or burn";
                    for (field, given) in [
                        ("spark_time", c.spark_time.is_some()),
                        ("burn_duration", c.burn_duration.is_some()),
                        ("target_pressure", c.target_pressure.is_some()),
                    ] {
                        if given {
                            out.push((format!("combustion.{field}"), why));
                        }
                    }
                }
            }
            Scenario::Hcci(s) => {
                if let Some(h) = &s.cylinder.heat_transfer {
                    if h.model == hcci::HeatModel::Adiabatic {
                        let why = "the cylinder is adiabatic (cylinder.heat_transfer.model = \
                                   \"adiabatic\"): Annand's correlation is not used";
                        for (field, given) in [
                            ("a", h.a.is_some()),
                            ("b", h.b.is_some()),
                            ("c_burning", h.c_burning.is_some()),
                            ("c_other", h.c_other.is_some()),
                            ("mean_piston_speed", h.mean_piston_speed.is_some()),
                        ] {
                            if given {
                                out.push((format!("cylinder.heat_transfer.{field}"), why));
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod nearest_tests {
    use super::nearest;

    /// A truncated name finds the field it begins (`leak` was left without a suggestion: the
    /// equally distant `gas`, first in the list, was the nearest and then too short to count),
    /// while typos keep their nearest name and a word like no field gets none.
    #[test]
    fn a_truncated_name_finds_the_field_it_begins() {
        let cylinder = [
            "clearance_volume",
            "gas",
            "wall_temperature",
            "exhaust_port",
            "transfer_port",
            "scavenging",
            "heat_transfer",
            "leakage",
        ];
        assert_eq!(nearest("leak", cylinder).as_deref(), Some("leakage"));
        assert_eq!(nearest("leakag", cylinder).as_deref(), Some("leakage"));
        assert_eq!(nearest("gass", cylinder).as_deref(), Some("gas"));
        assert_eq!(
            nearest("exhuast_port", cylinder).as_deref(),
            Some("exhaust_port")
        );
        assert_eq!(nearest("spring", cylinder), None);
        assert_eq!(nearest("mas", ["mass", "stroke"]).as_deref(), Some("mass"));
    }
}

#[cfg(test)]
mod plain_number_tests {
    use super::plain_number_wanted;

    /// The example of a quoted plain number is written as it reads back, with an exponent for
    /// a very small or large value (`c1 = "1e-12"` was answered `e.g. c1 = 0.000000000001`).
    #[test]
    fn the_example_number_keeps_a_readable_form() {
        assert_eq!(
            plain_number_wanted("combustion.ignition.c1", "\"1e-12\""),
            "expected a plain number, without quotes (e.g. c1 = 1e-12)"
        );
        assert_eq!(
            plain_number_wanted("combustion.ignition.c1", "\"2.5e20\""),
            "expected a plain number, without quotes (e.g. c1 = 2.5e20)"
        );
        // ordinary values as they are
        assert_eq!(
            plain_number_wanted("combustion.ignition.c2", "\"-15098 K\""),
            "expected a plain number in K, without quotes (e.g. c2 = -15098)"
        );
        assert_eq!(
            plain_number_wanted("combustion.ignition.c1", "\"0.0015\""),
            "expected a plain number, without quotes (e.g. c1 = 0.0015)"
        );
    }
}

#[cfg(test)]
mod readable_floats_tests {
    use super::readable_floats;

    /// Small and huge bare floats are rewritten in scientific notation, to the same double;
    /// everything else is left as it was.
    #[test]
    fn small_floats_are_written_in_scientific_notation_exactly() {
        let text = "rtol = 0.0000001\n\"a.mass.CO2\" = 0.00000000016773552325108317\n\
                    x = 0.5\nn = 12\nname = \"0.0000001\"\nv = [0.0000001, 2.0]\nbig = 1e20\nz = 0.0\n";
        let out = readable_floats(text);
        assert_eq!(
            out,
            "rtol = 1e-7\n\"a.mass.CO2\" = 1.6773552325108317e-10\n\
             x = 0.5\nn = 12\nname = \"0.0000001\"\nv = [0.0000001, 2.0]\nbig = 1e20\nz = 0.0\n"
        );
        let a: toml::Table = text.parse().unwrap();
        let b: toml::Table = out.parse().unwrap();
        assert_eq!(a, b);
    }
}
