//! The raw TOML layout of a model file, as `serde` reads it (with source spans).
//!
//! This module only describes the shape of the file; every rule that needs more than the
//! shape (names that must exist, units, the tree) is checked in [`crate::description`].
//! The full key reference is `models/README.md`.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

/// A name with its place in the file.
pub type Name = Spanned<String>;

/// The top level of a model file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    pub doc: Spanned<String>,
    pub gravity: Spanned<FormulaText>,
    pub coordinates: Spanned<Vec<Name>>,
    #[serde(default)]
    pub driven: Option<Spanned<Vec<Name>>>,
    pub parameters: Spanned<OrderedTable<RawParam>>,
    pub bodies: Spanned<Vec<Spanned<RawBody>>>,
    pub joints: Spanned<Vec<Spanned<RawJoint>>>,
    #[serde(default)]
    pub points: Vec<Spanned<RawPoint>>,
    #[serde(default)]
    pub contacts: Vec<Spanned<RawContact>>,
    #[serde(default)]
    pub actuators: Vec<Spanned<RawActuator>>,
    #[serde(default)]
    pub torso: Option<Spanned<RawTorso>>,
    #[serde(default)]
    pub spine: Option<Spanned<RawSpine>>,
}

/// `[parameters] name = { value = .., unit = "..", doc = ".." }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParam {
    pub value: Spanned<f64>,
    pub unit: Spanned<String>,
    pub doc: Spanned<String>,
}

/// `[[bodies]]`: a rigid link. A body without `mass` and `inertia` is massless.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub name: Name,
    #[serde(default)]
    pub mass: Option<Spanned<FormulaText>>,
    #[serde(default)]
    pub inertia: Option<Spanned<FormulaText>>,
    #[serde(default)]
    pub com: Option<Spanned<Vec<Spanned<FormulaText>>>>,
}

/// `[[joints]]`: connects `parent` (a body or `"world"`) to `child`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    pub name: Name,
    #[serde(rename = "type")]
    pub kind: Spanned<String>,
    pub parent: Name,
    pub child: Name,
    #[serde(default)]
    pub coordinate: Option<Name>,
    #[serde(default)]
    pub coordinates: Option<Spanned<Vec<Name>>>,
    #[serde(default)]
    pub origin: Option<Spanned<Vec<Spanned<FormulaText>>>>,
    #[serde(default)]
    pub axis: Option<Spanned<Vec<Spanned<f64>>>>,
    #[serde(default)]
    pub zero_axis: Option<Spanned<Vec<Spanned<f64>>>>,
    #[serde(default)]
    pub sense: Option<Spanned<String>>,
}

/// `[[points]]`: a named point fixed on a body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPoint {
    pub name: Name,
    pub body: Name,
    pub at: Spanned<Vec<Spanned<FormulaText>>>,
}

/// `[[contacts]]`: a point that can touch the ground, with the names of its force inputs.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawContact {
    pub point: Name,
    pub forces: Spanned<Vec<Name>>,
}

/// `[[actuators]]`: a motor torque (or force) acting on a joint coordinate.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawActuator {
    pub name: Name,
    pub coordinate: Name,
}

/// `[torso]`: which bodies make up the torso whose centre the `torso` function reports.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTorso {
    pub bodies: Spanned<Vec<Name>>,
    pub centre: Spanned<String>,
}

/// `[spine]`: the elastic, lockable spine joint.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpine {
    pub joint: Name,
    pub form: Spanned<String>,
    pub stiffness: Name,
    pub rest: Name,
    pub lock_initial: Name,
    pub lock_final: Name,
}

/// A formula as written: a string (`"l_B/2"`) or a bare number (`0`, `0.5`).
#[derive(Debug, Clone, PartialEq)]
pub struct FormulaText {
    pub text: String,
    /// True when written as a string, so that positions inside it can be reported.
    pub quoted: bool,
}

impl<'de> Deserialize<'de> for FormulaText {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct FormulaVisitor;
        impl Visitor<'_> for FormulaVisitor {
            type Value = FormulaText;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a formula string such as \"l_B/2\", or a number")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<FormulaText, E> {
                Ok(FormulaText {
                    text: v.to_string(),
                    quoted: true,
                })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<FormulaText, E> {
                Ok(FormulaText {
                    text: v.to_string(),
                    quoted: false,
                })
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<FormulaText, E> {
                Ok(FormulaText {
                    text: v.to_string(),
                    quoted: false,
                })
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<FormulaText, E> {
                if !v.is_finite() {
                    return Err(E::custom("expected a finite number in a formula"));
                }
                // `{:?}` is the shortest text that reads back as the same f64.
                Ok(FormulaText {
                    text: format!("{v:?}"),
                    quoted: false,
                })
            }
        }
        deserializer.deserialize_any(FormulaVisitor)
    }
}

/// A TOML table read in document order (needs `toml`'s `preserve_order`), e.g. the
/// parameters, whose order is the order of every generated `params` slice.
#[derive(Debug)]
pub struct OrderedTable<T>(pub Vec<(Name, Spanned<T>)>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OrderedTable<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TableVisitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for TableVisitor<T> {
            type Value = OrderedTable<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of named entries")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry::<Name, Spanned<T>>()? {
                    entries.push(entry);
                }
                Ok(OrderedTable(entries))
            }
        }
        deserializer.deserialize_map(TableVisitor(PhantomData))
    }
}
