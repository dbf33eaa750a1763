//! Reader for ideal-gas phases of Cantera YAML input files: species (NASA-7, through
//! `freepiston-gas`) and reactions.
//!
//! Supported (Cantera 3 YAML reference, sections *Phases*, *Reactions*):
//!
//! - phases with `thermo: ideal-gas`, `kinetics: gas` (or none), `species:` as a list of names or
//!   `all`, `reactions:` as `all`, `none`, `declared-species` or a list of section names in the
//!   same file;
//! - reaction types `elementary` (the default), `three-body` (`M` or an explicit collider, with
//!   `efficiencies` and `default-efficiency`), `falloff` and `chemically-activated`
//!   (Lindemann, `Troe`, `SRI`; `(+M)` or `(+species)`), and `pressure-dependent-Arrhenius`
//!   (PLOG);
//! - reversible (`<=>`, `=`) and irreversible (`=>`) equations, `duplicate`, explicit `orders`
//!   (with `negative-orders`, `nonreactant-orders`), negative pre-exponential factors.
//!   Mechanisms with explicit reverse rates (Chemkin `REV`) arrive as pairs of irreversible
//!   reactions, which this covers.
//!
//! Anything else (Chebyshev, Blowers–Masel, surface and plasma kinetics, non-ideal phases,
//! species from other files) is an error naming the phase or reaction and what is supported.

use std::collections::HashMap;

use freepiston_gas::SpeciesSet;
use serde_yaml_ng::{Mapping, Value};

use crate::rates::{Arrhenius, Falloff, FalloffForm, Plog};
use crate::thermo::ThermoTable;
use crate::units::UnitSystem;
use crate::KineticsError;

/// Supported reaction types, for messages.
const SUPPORTED_TYPES: &str =
    "elementary, three-body, falloff, chemically-activated, pressure-dependent-Arrhenius";

/// Third-body collision efficiencies: `[M] = Σ_k ε_k C_k = ε_default C_tot + Σ_k (ε_k − ε_default) C_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct ThirdBody {
    /// Efficiency of species not listed [-].
    pub default_efficiency: f64,
    /// `(species, ε_k − ε_default)` for the listed species.
    pub deltas: Vec<(usize, f64)>,
}

impl ThirdBody {
    /// `[M]` [mol/m³] from concentrations `c` and their sum `c_tot`.
    #[inline]
    pub fn concentration(&self, c: &[f64], c_tot: f64) -> f64 {
        self.default_efficiency * c_tot + self.deltas.iter().map(|&(k, d)| d * c[k]).sum::<f64>()
    }

    /// Efficiency of species `k`.
    pub fn efficiency(&self, k: usize) -> f64 {
        self.default_efficiency
            + self
                .deltas
                .iter()
                .filter(|(j, _)| *j == k)
                .map(|(_, d)| d)
                .sum::<f64>()
    }
}

/// The rate law of a reaction's forward direction.
#[derive(Clone, Debug, PartialEq)]
pub enum Rate {
    /// `k(T)`.
    Elementary(Arrhenius),
    /// `k(T) [M]`.
    ThreeBody(Arrhenius),
    /// `k(T, [M])`.
    Falloff(Falloff),
    /// `k(T, p)`.
    Plog(Plog),
}

/// One reaction, species by index into the phase's species.
#[derive(Clone, Debug, PartialEq)]
pub struct Reaction {
    /// Equation as written in the file.
    pub equation: String,
    /// `(species, stoichiometric coefficient)` of the reactants.
    pub reactants: Vec<(usize, f64)>,
    /// `(species, stoichiometric coefficient)` of the products.
    pub products: Vec<(usize, f64)>,
    /// `(species, order)` of the forward rate law (the reactant coefficients unless `orders`
    /// says otherwise).
    pub orders: Vec<(usize, f64)>,
    /// Whether the reverse reaction runs (rate from the equilibrium constant).
    pub reversible: bool,
    /// Forward rate law.
    pub rate: Rate,
    /// Third-body efficiencies for three-body and falloff reactions.
    pub third_body: Option<ThirdBody>,
    /// Marked `duplicate` in the file.
    pub duplicate: bool,
}

/// An ideal-gas phase with its reactions.
#[derive(Clone, Debug)]
pub struct Mechanism {
    /// Phase name.
    pub phase: String,
    /// Species in phase order.
    pub species: SpeciesSet,
    /// Molar masses [kg/mol], in phase order.
    pub molar_masses: Vec<f64>,
    /// NASA-7 table, in phase order.
    pub thermo: ThermoTable,
    /// Reactions in file order.
    pub reactions: Vec<Reaction>,
}

fn yaml_err(message: impl Into<String>) -> KineticsError {
    KineticsError::Yaml {
        message: message.into(),
    }
}

fn scalar_string(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

/// One side of an equation and what the third body looks like.
#[derive(Debug, Default, PartialEq)]
struct Side {
    species: Vec<(String, f64)>,
    /// `+ M` present.
    m: bool,
    /// `(+M)` or `(+name)` present: the collider name.
    falloff: Option<String>,
}

/// Parse `a A + b B (+M) <=> ...` into its two sides and reversibility.
fn parse_equation(eq: &str) -> Result<(Side, Side, bool), String> {
    let norm = eq.replace("(+ ", "(+").replace("( +", "(+");
    let norm = norm.replace(" )", ")");
    let (lhs, rhs, reversible) = if let Some((l, r)) = norm.split_once(" <=> ") {
        (l, r, true)
    } else if let Some((l, r)) = norm.split_once(" => ") {
        (l, r, false)
    } else if let Some((l, r)) = norm.split_once(" = ") {
        (l, r, true)
    } else {
        return Err("no ` <=> `, ` => ` or ` = ` between the sides".into());
    };
    Ok((parse_side(lhs)?, parse_side(rhs)?, reversible))
}

fn parse_side(s: &str) -> Result<Side, String> {
    let mut side = Side::default();
    let mut coeff: Option<f64> = None;
    let mut expect_term = true;
    for tok in s.split_whitespace() {
        if tok == "+" {
            if expect_term {
                return Err(format!("`+` without a species in `{s}`"));
            }
            expect_term = true;
            continue;
        }
        if let Some(inner) = tok.strip_prefix("(+").and_then(|t| t.strip_suffix(')')) {
            if inner.is_empty() {
                return Err(format!("empty `(+ )` in `{s}`"));
            }
            side.falloff = Some(inner.to_string());
            expect_term = false;
            continue;
        }
        if !expect_term {
            return Err(format!("missing `+` before `{tok}` in `{s}`"));
        }
        if coeff.is_none() {
            if let Ok(x) = tok.parse::<f64>() {
                coeff = Some(x);
                continue;
            }
        }
        if tok == "M" {
            side.m = true;
        } else {
            let c = coeff.unwrap_or(1.0);
            if let Some(e) = side.species.iter_mut().find(|(n, _)| n == tok) {
                e.1 += c;
            } else {
                side.species.push((tok.to_string(), c));
            }
        }
        coeff = None;
        expect_term = false;
    }
    if expect_term || coeff.is_some() {
        return Err(format!("side `{}` ends without a species", s.trim()));
    }
    Ok(side)
}

/// Context for errors of one reaction.
struct Ctx<'a> {
    index: usize,
    equation: &'a str,
}

impl Ctx<'_> {
    fn invalid(&self, field: &str, problem: impl Into<String>) -> KineticsError {
        KineticsError::InvalidReaction {
            index: self.index,
            equation: self.equation.to_string(),
            field: field.to_string(),
            problem: problem.into(),
        }
    }
    fn unsupported(&self, field: &str, value: &str, supported: &'static str) -> KineticsError {
        KineticsError::UnsupportedReaction {
            index: self.index,
            equation: self.equation.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            supported,
        }
    }
}

fn number(ctx: &Ctx, field: &str, v: Option<&Value>) -> Result<f64, KineticsError> {
    match v {
        Some(Value::Number(n)) => n
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| ctx.invalid(field, "must be a finite number")),
        Some(Value::String(s)) => Err(ctx.unsupported(
            field,
            s,
            "a plain number in the file's `units:` (unit strings are read for Ea and P only)",
        )),
        Some(_) => Err(ctx.invalid(field, "must be a number")),
        None => Err(ctx.invalid(field, "is missing")),
    }
}

fn arrhenius(
    ctx: &Ctx,
    field: &str,
    v: Option<&Value>,
    units: &UnitSystem,
    order: f64,
) -> Result<Arrhenius, KineticsError> {
    let Some(map) = v.and_then(Value::as_mapping) else {
        return Err(ctx.invalid(field, "must be a mapping {A: …, b: …, Ea: …}"));
    };
    let a = number(ctx, &format!("{field}.A"), map.get("A"))?;
    let b = match map.get("b") {
        None => 0.0,
        v => number(ctx, &format!("{field}.b"), v)?,
    };
    let ea_r = match map.get("Ea") {
        None => 0.0,
        Some(v) => units.activation_kelvin(v).ok_or_else(|| {
            ctx.unsupported(
                &format!("{field}.Ea"),
                &format!("{v:?}"),
                "a number in the file's activation-energy unit, or `<x> <unit>` with J/mol, kJ/mol, cal/mol, kcal/mol, eV or K",
            )
        })?,
    };
    Ok(Arrhenius {
        a: a * units.rate_constant(order),
        b,
        ea_r,
    })
}

fn falloff_form(ctx: &Ctx, map: &Mapping) -> Result<FalloffForm, KineticsError> {
    let get = |m: &Mapping, k: &str, f: &str| -> Result<Option<f64>, KineticsError> {
        match m.get(k) {
            None => Ok(None),
            v => number(ctx, &format!("{f}.{k}"), v).map(Some),
        }
    };
    if let Some(troe) = map.get("Troe") {
        let Some(t) = troe.as_mapping() else {
            return Err(ctx.invalid("Troe", "must be a mapping {A, T3, T1, T2}"));
        };
        let a = get(t, "A", "Troe")?.ok_or_else(|| ctx.invalid("Troe.A", "is missing"))?;
        let t3 = get(t, "T3", "Troe")?.ok_or_else(|| ctx.invalid("Troe.T3", "is missing"))?;
        let t1 = get(t, "T1", "Troe")?.ok_or_else(|| ctx.invalid("Troe.T1", "is missing"))?;
        let t2 = get(t, "T2", "Troe")?;
        let inv = |x: f64| {
            if x.abs() < crate::rates::SMALL {
                f64::INFINITY
            } else {
                1.0 / x
            }
        };
        return Ok(FalloffForm::Troe {
            a,
            inv_t3: inv(t3),
            inv_t1: inv(t1),
            t2,
        });
    }
    if let Some(sri) = map.get("SRI") {
        let Some(s) = sri.as_mapping() else {
            return Err(ctx.invalid("SRI", "must be a mapping {A, B, C, D, E}"));
        };
        let req = |k: &str| -> Result<f64, KineticsError> {
            get(s, k, "SRI")?.ok_or_else(|| ctx.invalid(&format!("SRI.{k}"), "is missing"))
        };
        let c = req("C")?;
        if c == 0.0 {
            return Err(ctx.invalid("SRI.C", "must not be 0"));
        }
        return Ok(FalloffForm::Sri {
            a: req("A")?,
            b: req("B")?,
            c,
            d: get(s, "D", "SRI")?.unwrap_or(1.0),
            e: get(s, "E", "SRI")?.unwrap_or(0.0),
        });
    }
    for other in ["Tsang"] {
        if map.contains_key(other) {
            return Err(ctx.unsupported("falloff form", other, "Lindemann (none), Troe, SRI"));
        }
    }
    Ok(FalloffForm::Lindemann)
}

impl Mechanism {
    /// Read the named ideal-gas phase (the first phase if `phase` is `None`) of a Cantera YAML
    /// document, with its species and reactions, converting rate parameters to SI.
    ///
    /// Errors: [`KineticsError`] naming the phase, the reaction (index and equation) or the
    /// field that cannot be read, and what is supported.
    pub fn from_yaml(text: &str, phase: Option<&str>) -> Result<Mechanism, KineticsError> {
        let not_a_mechanism = |reason: String| KineticsError::NotAMechanism { reason };
        let doc: Value = serde_yaml_ng::from_str(text)
            .map_err(|e| not_a_mechanism(format!("the YAML parser says: {e}")))?;
        let Some(root) = doc.as_mapping() else {
            return Err(not_a_mechanism(
                "expected a YAML mapping with `phases:`, `species:`, `reactions:`".into(),
            ));
        };
        let Some(Value::Sequence(phases)) = root.get("phases") else {
            return Err(not_a_mechanism("no top-level `phases:` list".into()));
        };
        let units = UnitSystem::from_yaml(root.get("units"))?;
        let names: Vec<String> = phases
            .iter()
            .filter_map(|p| p.get("name").and_then(scalar_string))
            .collect();
        let ph = match phase {
            None => phases.first(),
            Some(n) => phases
                .iter()
                .find(|p| p.get("name").and_then(scalar_string).as_deref() == Some(n)),
        };
        let Some(ph) = ph.and_then(Value::as_mapping) else {
            return Err(KineticsError::UnknownPhase {
                phase: phase.unwrap_or("(first)").to_string(),
                available: names.join(", "),
            });
        };
        let phase_name = ph.get("name").and_then(scalar_string).unwrap_or_default();
        let unsupported_phase =
            |field: &str, value: String, supported: &'static str| KineticsError::UnsupportedPhase {
                phase: phase_name.clone(),
                field: field.to_string(),
                value,
                supported,
            };
        let thermo_of = |p: &Value| p.get("thermo").and_then(scalar_string).unwrap_or_default();
        let thermo = ph.get("thermo").and_then(scalar_string).unwrap_or_default();
        if thermo != "ideal-gas" {
            return Err(KineticsError::NotIdealGas {
                phase: phase_name.clone(),
                thermo,
                ideal_gas_phases: phases
                    .iter()
                    .filter(|p| thermo_of(p) == "ideal-gas")
                    .filter_map(|p| p.get("name").and_then(scalar_string))
                    .collect(),
            });
        }
        let kinetics = ph.get("kinetics").and_then(scalar_string);
        if let Some(k) = &kinetics {
            if k != "gas" && k != "bulk" {
                return Err(unsupported_phase("kinetics", k.clone(), "gas"));
            }
        }

        // species: all of the file, then the phase's list in its order
        let all = SpeciesSet::from_cantera_yaml(text)?;
        let species = match ph.get("species") {
            None => all,
            Some(Value::String(s)) if s == "all" => all,
            Some(Value::Sequence(list)) => {
                let mut chosen = Vec::with_capacity(list.len());
                for v in list {
                    let Some(name) = scalar_string(v) else {
                        return Err(unsupported_phase(
                            "species",
                            format!("{v:?}"),
                            "a list of species names of this file, or `all`",
                        ));
                    };
                    let k = all.names().iter().position(|n| *n == name).ok_or_else(|| {
                        unsupported_phase(
                            "species",
                            name.clone(),
                            "names of species in this file's `species:` section",
                        )
                    })?;
                    chosen.push(all.get(k).clone());
                }
                SpeciesSet::new(chosen)?
            }
            Some(v) => {
                return Err(unsupported_phase(
                    "species",
                    format!("{v:?}"),
                    "a list of species names of this file, or `all`",
                ))
            }
        };
        let index: HashMap<String, usize> = species
            .names()
            .iter()
            .enumerate()
            .map(|(k, n)| (n.to_string(), k))
            .collect();

        // reaction sections
        let mut sections: Vec<&str> = Vec::new();
        let mut declared_only = false;
        if kinetics.is_some() {
            match ph.get("reactions") {
                None => sections.push("reactions"),
                Some(Value::String(s)) if s == "all" => sections.push("reactions"),
                Some(Value::String(s)) if s == "none" => {}
                Some(Value::String(s)) if s == "declared-species" => {
                    sections.push("reactions");
                    declared_only = true;
                }
                Some(Value::Sequence(list)) => {
                    for v in list {
                        match v.as_str() {
                            Some(s) if !s.contains('/') && root.contains_key(s) => sections.push(s),
                            _ => return Err(unsupported_phase(
                                "reactions",
                                format!("{v:?}"),
                                "all, none, declared-species, or names of sections of this file",
                            )),
                        }
                    }
                }
                Some(v) => {
                    return Err(unsupported_phase(
                        "reactions",
                        format!("{v:?}"),
                        "all, none, declared-species, or names of sections of this file",
                    ))
                }
            }
        }
        let mut reactions = Vec::new();
        let mut counter = 0usize;
        for sec in sections {
            let list = match root.get(sec) {
                Some(Value::Sequence(l)) => l,
                None if sec == "reactions" => continue,
                _ => {
                    return Err(yaml_err(format!(
                        "section `{sec}` must be a list of reactions"
                    )))
                }
            };
            for entry in list {
                let i = counter;
                counter += 1;
                match parse_reaction(i, entry, &units, &index, &species) {
                    Ok(r) => reactions.push(r),
                    Err(Skip::Undeclared(_)) if declared_only => counter -= 1,
                    Err(Skip::Undeclared(e)) | Err(Skip::Error(e)) => return Err(e),
                }
            }
        }
        let molar_masses = species.species().iter().map(|s| s.molar_mass).collect();
        let thermo = ThermoTable::new(&species);
        Ok(Mechanism {
            phase: phase_name,
            species,
            molar_masses,
            thermo,
            reactions,
        })
    }

    /// Number of species.
    pub fn n_species(&self) -> usize {
        self.molar_masses.len()
    }

    /// Index of a species by its exact name in the mechanism.
    pub fn species_index(&self, name: &str) -> Option<usize> {
        self.species.names().iter().position(|n| *n == name)
    }
}

enum Skip {
    Undeclared(KineticsError),
    Error(KineticsError),
}

impl From<KineticsError> for Skip {
    fn from(e: KineticsError) -> Self {
        Skip::Error(e)
    }
}

fn parse_reaction(
    index: usize,
    entry: &Value,
    units: &UnitSystem,
    species_index: &HashMap<String, usize>,
    species: &SpeciesSet,
) -> Result<Reaction, Skip> {
    let Some(map) = entry.as_mapping() else {
        return Err(Skip::Error(KineticsError::InvalidReaction {
            index,
            equation: String::new(),
            field: "".into(),
            problem: "a reaction entry must be a mapping".into(),
        }));
    };
    let equation = map
        .get("equation")
        .and_then(scalar_string)
        .unwrap_or_default();
    let ctx = Ctx {
        index,
        equation: &equation,
    };
    if equation.is_empty() {
        return Err(ctx.invalid("equation", "is missing").into());
    }
    let kind = map
        .get("type")
        .and_then(scalar_string)
        .unwrap_or_else(|| "elementary".into());
    let (mut lhs, mut rhs, reversible) =
        parse_equation(&equation).map_err(|p| Skip::Error(ctx.invalid("equation", p)))?;
    let lookup = |name: &str| -> Result<usize, Skip> {
        species_index.get(name).copied().ok_or_else(|| {
            Skip::Undeclared(
                ctx.invalid("equation", format!("species `{name}` is not in the phase")),
            )
        })
    };

    // third bodies
    let mut collider: Option<String> = None;
    match kind.as_str() {
        "three-body" => {
            if lhs.m != rhs.m {
                return Err(ctx.invalid("equation", "`M` must be on both sides").into());
            }
            if !lhs.m {
                // explicit collider: a species with coefficient 1 on both sides
                let c = lhs
                    .species
                    .iter()
                    .find(|(n, c)| {
                        rhs.species
                            .iter()
                            .any(|(m, d)| m == n && *c >= 1.0 && *d >= 1.0)
                    })
                    .map(|(n, _)| n.clone())
                    .ok_or_else(|| {
                        Skip::Error(ctx.invalid(
                            "equation",
                            "three-body reaction without `M` or a collider on both sides",
                        ))
                    })?;
                for side in [&mut lhs, &mut rhs] {
                    if let Some(e) = side.species.iter_mut().find(|(n, _)| *n == c) {
                        e.1 -= 1.0;
                    }
                    side.species.retain(|(_, x)| *x > 0.0);
                }
                collider = Some(c);
            }
        }
        "falloff" | "chemically-activated" => {
            if lhs.falloff.is_none() || lhs.falloff != rhs.falloff {
                return Err(ctx
                    .invalid(
                        "equation",
                        "falloff reactions need the same `(+M)` or `(+species)` on both sides",
                    )
                    .into());
            }
            let c = lhs.falloff.clone().unwrap_or_default();
            if c != "M" {
                collider = Some(c);
            }
        }
        "elementary" | "pressure-dependent-Arrhenius" => {
            if lhs.m || rhs.m || lhs.falloff.is_some() || rhs.falloff.is_some() {
                return Err(ctx
                    .invalid("type", format!("`{kind}` reaction with a third body `M`; use type three-body or falloff"))
                    .into());
            }
        }
        other => {
            return Err(ctx.unsupported("type", other, SUPPORTED_TYPES).into());
        }
    }

    let mut reactants = Vec::with_capacity(lhs.species.len());
    for (n, c) in &lhs.species {
        reactants.push((lookup(n)?, *c));
    }
    let mut products = Vec::with_capacity(rhs.species.len());
    for (n, c) in &rhs.species {
        products.push((lookup(n)?, *c));
    }
    if reactants.is_empty() || products.is_empty() {
        return Err(ctx.invalid("equation", "both sides need species").into());
    }

    // element balance
    let mut balance: HashMap<&str, f64> = HashMap::new();
    for &(k, c) in &reactants {
        for (e, n) in &species.get(k).elements {
            *balance.entry(e.as_str()).or_insert(0.0) += c * n;
        }
    }
    for &(k, c) in &products {
        for (e, n) in &species.get(k).elements {
            *balance.entry(e.as_str()).or_insert(0.0) -= c * n;
        }
    }
    if let Some((e, d)) = balance.iter().find(|(_, d)| d.abs() > 1e-3) {
        return Err(ctx
            .invalid(
                "equation",
                format!("element {e} is not balanced (reactants − products = {d})"),
            )
            .into());
    }

    // orders
    let mut orders: Vec<(usize, f64)> = reactants.clone();
    if let Some(o) = map.get("orders") {
        let Some(o) = o.as_mapping() else {
            return Err(ctx
                .invalid("orders", "must be a mapping {species: order}")
                .into());
        };
        let negative_ok = map.get("negative-orders").and_then(Value::as_bool) == Some(true);
        let nonreactant_ok = map.get("nonreactant-orders").and_then(Value::as_bool) == Some(true);
        for (k, v) in o {
            let name = scalar_string(k).unwrap_or_default();
            let x = number(&ctx, &format!("orders.{name}"), Some(v))?;
            if x < 0.0 && !negative_ok {
                return Err(ctx
                    .invalid(
                        &format!("orders.{name}"),
                        format!("is {x}; negative orders need `negative-orders: true`"),
                    )
                    .into());
            }
            let kk = lookup(&name)?;
            match orders.iter_mut().find(|(j, _)| *j == kk) {
                Some(e) => e.1 = x,
                None if nonreactant_ok => orders.push((kk, x)),
                None => {
                    return Err(ctx
                        .invalid(
                            &format!("orders.{name}"),
                            "is not a reactant; use `nonreactant-orders: true`",
                        )
                        .into())
                }
            }
        }
        orders.retain(|(_, x)| *x != 0.0);
    }
    let order: f64 = orders.iter().map(|(_, x)| x).sum();

    // third-body efficiencies
    let third_body = match kind.as_str() {
        "three-body" | "falloff" | "chemically-activated" => {
            if let Some(c) = &collider {
                let k = lookup(c)?;
                Some(ThirdBody {
                    default_efficiency: 0.0,
                    deltas: vec![(k, 1.0)],
                })
            } else {
                let default_efficiency = match map.get("default-efficiency") {
                    None => 1.0,
                    v => number(&ctx, "default-efficiency", v)?,
                };
                let mut deltas = Vec::new();
                if let Some(eff) = map.get("efficiencies") {
                    let Some(eff) = eff.as_mapping() else {
                        return Err(ctx
                            .invalid("efficiencies", "must be a mapping {species: value}")
                            .into());
                    };
                    for (k, v) in eff {
                        let name = scalar_string(k).unwrap_or_default();
                        let x = number(&ctx, &format!("efficiencies.{name}"), Some(v))?;
                        let Some(&kk) = species_index.get(&name) else {
                            return Err(ctx
                                .invalid(
                                    &format!("efficiencies.{name}"),
                                    "species is not in the phase",
                                )
                                .into());
                        };
                        if x != default_efficiency {
                            deltas.push((kk, x - default_efficiency));
                        }
                    }
                }
                Some(ThirdBody {
                    default_efficiency,
                    deltas,
                })
            }
        }
        _ => None,
    };

    let rate = match kind.as_str() {
        "elementary" => Rate::Elementary(arrhenius(
            &ctx,
            "rate-constant",
            map.get("rate-constant"),
            units,
            order,
        )?),
        "three-body" => Rate::ThreeBody(arrhenius(
            &ctx,
            "rate-constant",
            map.get("rate-constant"),
            units,
            order + 1.0,
        )?),
        "falloff" | "chemically-activated" => {
            let ca = kind == "chemically-activated";
            let (lo, hi) = if ca {
                (order, order - 1.0)
            } else {
                (order + 1.0, order)
            };
            Rate::Falloff(Falloff {
                low: arrhenius(
                    &ctx,
                    "low-P-rate-constant",
                    map.get("low-P-rate-constant"),
                    units,
                    lo,
                )?,
                high: arrhenius(
                    &ctx,
                    "high-P-rate-constant",
                    map.get("high-P-rate-constant"),
                    units,
                    hi,
                )?,
                form: falloff_form(&ctx, map)?,
                chemically_activated: ca,
            })
        }
        _ => {
            let Some(Value::Sequence(list)) = map.get("rate-constants") else {
                return Err(ctx
                    .invalid("rate-constants", "must be a list of {P, A, b, Ea}")
                    .into());
            };
            let mut entries = Vec::with_capacity(list.len());
            for (j, e) in list.iter().enumerate() {
                let f = format!("rate-constants[{j}]");
                let p = e
                    .get("P")
                    .and_then(|v| units.pressure_pa(v))
                    .filter(|p| *p > 0.0)
                    .ok_or_else(|| {
                        ctx.invalid(
                            &format!("{f}.P"),
                            "must be a positive pressure (number or `1 atm`)",
                        )
                    })?;
                entries.push((p, arrhenius(&ctx, &f, Some(e), units, order)?));
            }
            if entries.is_empty() {
                return Err(ctx.invalid("rate-constants", "is empty").into());
            }
            Rate::Plog(Plog::new(entries))
        }
    };
    let duplicate = map.get("duplicate").and_then(Value::as_bool) == Some(true);
    Ok(Reaction {
        equation,
        reactants,
        products,
        orders,
        reversible,
        rate,
        third_body,
        duplicate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equations_parse() {
        let (l, r, rev) = parse_equation("2 O + M <=> O2 + M").unwrap();
        assert!(rev && l.m && r.m);
        assert_eq!(l.species, vec![("O".to_string(), 2.0)]);
        let (l, _, rev) = parse_equation("h + c2h4 (+ M) <=> c2h5 (+ M)").unwrap();
        assert!(rev);
        assert_eq!(l.falloff.as_deref(), Some("M"));
        assert_eq!(l.species.len(), 2);
        let (l, r, rev) = parse_equation("H + H + H2 => 2 H2").unwrap();
        assert!(!rev);
        assert_eq!(
            l.species,
            vec![("H".to_string(), 2.0), ("H2".to_string(), 1.0)]
        );
        assert_eq!(r.species, vec![("H2".to_string(), 2.0)]);
        let (l, _, _) = parse_equation("H + O2 (+AR) <=> HO2 (+AR)").unwrap();
        assert_eq!(l.falloff.as_deref(), Some("AR"));
        assert!(parse_equation("H + O2 -> HO2").is_err());
        assert!(parse_equation("H + <=> H2").is_err());
        assert!(parse_equation("H H <=> H2").is_err());
    }

    const MINI: &str = r#"
units: {length: cm, quantity: mol, activation-energy: cal/mol}
phases:
- name: gas
  thermo: ideal-gas
  elements: [H, O, Ar]
  species: [H2, H, O2, AR]
  kinetics: gas
  reactions: all
species:
- name: H2
  composition: {H: 2}
  thermo: {model: NASA7, temperature-ranges: [200.0, 6000.0], data: [[3.3, 0, 0, 0, 0, -1000.0, -3.3]]}
- name: H
  composition: {H: 1}
  thermo: {model: NASA7, temperature-ranges: [200.0, 6000.0], data: [[2.5, 0, 0, 0, 0, 25473.0, -0.45]]}
- name: O2
  composition: {O: 2}
  thermo: {model: NASA7, temperature-ranges: [200.0, 6000.0], data: [[3.7, 0, 0, 0, 0, -1100.0, 3.2]]}
- name: AR
  composition: {Ar: 1}
  thermo: {model: NASA7, temperature-ranges: [200.0, 6000.0], data: [[2.5, 0, 0, 0, 0, -745.0, 4.37]]}
reactions:
- equation: 2 H + M <=> H2 + M
  type: three-body
  rate-constant: {A: 1.0e+18, b: -1.0, Ea: 0.0}
  efficiencies: {H2: 2.5, AR: 0.6}
- equation: H + H (+AR) <=> H2 (+AR)
  type: falloff
  low-P-rate-constant: {A: 1.0e+18, b: 0.0, Ea: 0.0}
  high-P-rate-constant: {A: 1.0e+13, b: 0.0, Ea: 1 kcal/mol}
  SRI: {A: 0.5, B: 100.0, C: 1000.0}
- equation: H2 => 2 H
  type: pressure-dependent-Arrhenius
  rate-constants:
  - {P: 1 atm, A: 1.0e+14, b: 0.0, Ea: 1.0e+05}
  - {P: 10 atm, A: 1.0e+15, b: 0.0, Ea: 1.0e+05}
- equation: H2 + O2 => 2 H + O2
  rate-constant: {A: 1.0e+10, b: 0, Ea: 5.0e+04}
  orders: {H2: 0.5, AR: 0.2}
  nonreactant-orders: true
"#;

    #[test]
    fn reads_every_supported_kind_with_si_units() {
        let m = Mechanism::from_yaml(MINI, None).unwrap();
        assert_eq!(m.phase, "gas");
        assert_eq!(m.n_species(), 4);
        assert_eq!(m.reactions.len(), 4);
        let r0 = &m.reactions[0];
        match &r0.rate {
            // order 2 + M = 3: cm⁶/mol² → m⁶/mol², factor 1e-12
            Rate::ThreeBody(a) => assert!((a.a / 1e6 - 1.0).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        let tb = r0.third_body.as_ref().unwrap();
        assert_eq!(tb.efficiency(0), 2.5);
        assert_eq!(tb.efficiency(1), 1.0);
        assert_eq!(tb.efficiency(3), 0.6);
        let r1 = &m.reactions[1];
        assert_eq!(r1.third_body.as_ref().unwrap().efficiency(3), 1.0);
        assert_eq!(r1.third_body.as_ref().unwrap().efficiency(0), 0.0);
        match &r1.rate {
            Rate::Falloff(f) => {
                assert!(matches!(f.form, FalloffForm::Sri { d, .. } if d == 1.0));
                assert!((f.high.ea_r - 4184.0 / freepiston_gas::R_U).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        assert!(!m.reactions[2].reversible);
        assert!(matches!(&m.reactions[2].rate, Rate::Plog(p) if p.ln_p.len() == 2));
        // orders: H2 0.5 and AR 0.2, O2 1 → total 1.7
        let o: f64 = m.reactions[3].orders.iter().map(|x| x.1).sum();
        assert!((o - 1.7).abs() < 1e-12);
    }

    #[test]
    fn unsupported_and_malformed_reactions_are_named() {
        let cheb = MINI.replace("type: pressure-dependent-Arrhenius", "type: Chebyshev");
        match Mechanism::from_yaml(&cheb, None) {
            Err(KineticsError::UnsupportedReaction {
                index,
                field,
                value,
                ..
            }) => {
                assert_eq!(
                    (index, field.as_str(), value.as_str()),
                    (2, "type", "Chebyshev")
                );
            }
            other => panic!("{other:?}"),
        }
        let unbalanced = MINI.replace("H2 + O2 => 2 H + O2", "H2 + O2 => H + O2");
        assert!(matches!(
            Mechanism::from_yaml(&unbalanced, None),
            Err(KineticsError::InvalidReaction { index: 3, .. })
        ));
        let unknown = MINI.replace("H2 + O2 => 2 H + O2", "H2 + O3 => 2 H + O3");
        assert!(matches!(
            Mechanism::from_yaml(&unknown, None),
            Err(KineticsError::InvalidReaction { index: 3, .. })
        ));
        let rk = MINI.replace("thermo: ideal-gas", "thermo: Redlich-Kwong");
        assert!(matches!(
            Mechanism::from_yaml(&rk, None),
            Err(KineticsError::NotIdealGas { thermo, ideal_gas_phases, .. })
                if thermo == "Redlich-Kwong" && ideal_gas_phases.is_empty()
        ));
        assert!(matches!(
            Mechanism::from_yaml(MINI, Some("nope")),
            Err(KineticsError::UnknownPhase { .. })
        ));
        // the file's ideal-gas phases are named (Cantera's n-dodecane file starts with its
        // Redlich–Kwong phase)
        match Mechanism::from_yaml(crate::builtin::N_DODECANE_REITZ, None) {
            Err(e @ KineticsError::NotIdealGas { .. }) => {
                let KineticsError::NotIdealGas {
                    phase,
                    ideal_gas_phases,
                    ..
                } = &e
                else {
                    unreachable!()
                };
                assert_eq!(
                    (phase.as_str(), &ideal_gas_phases[..]),
                    ("nDodecane_RK", &["nDodecane_IG".to_string()][..])
                );
                assert_eq!(
                    e.to_string(),
                    "phase `nDodecane_RK`: thermo = `Redlich-Kwong` is not supported (supported: ideal-gas); the file's ideal-gas phase is `nDodecane_IG` (choose it with --phase nDodecane_IG)"
                );
            }
            other => panic!("{other:?}"),
        }
        // not a mechanism at all: a TOML file, a YAML file without phases
        let toml = "[package]\nname = \"x\"\n\n[dependencies]\nserde = \"1\"\n";
        let e = Mechanism::from_yaml(toml, None).unwrap_err();
        assert!(matches!(e, KineticsError::NotAMechanism { .. }), "{e:?}");
        assert!(
            e.to_string()
                .starts_with("not a Cantera YAML mechanism: the YAML parser says: "),
            "{e}"
        );
        let e = Mechanism::from_yaml("name: x\n", None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "not a Cantera YAML mechanism: no top-level `phases:` list"
        );
        let neg = MINI.replace("orders: {H2: 0.5", "orders: {H2: -0.5");
        assert!(matches!(
            Mechanism::from_yaml(&neg, None),
            Err(KineticsError::InvalidReaction { index: 3, .. })
        ));
    }
}
