//! The scenario file as TOML gives it: serde structures that keep the byte span of every
//! value the validator may need to point at. Unknown keys are errors.

use std::collections::BTreeMap;

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

/// A number that may be written as a TOML integer or float.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
        }
        d.deserialize_any(V)
    }
}

pub type Name = Spanned<String>;
pub type NameMap<V> = BTreeMap<Name, V>;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub name: Option<Name>,
    pub description: Option<String>,
    pub domain: Option<Spanned<RawDomain>>,
    pub robot: Option<Spanned<RawRobot>>,
    pub human: Option<Spanned<RawHuman>>,
    pub task: Option<Spanned<RawTask>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawDomain {
    pub locations: Option<Vec<Name>>,
    pub grid: Option<Spanned<RawGrid>>,
    pub rests_on: Option<NameMap<Spanned<Vec<Name>>>>,
    pub objects: Option<Spanned<Vec<Spanned<RawObject>>>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawGrid {
    pub rows: Spanned<i64>,
    pub cols: Spanned<i64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawObject {
    pub name: Name,
    pub at: Option<Name>,
    pub success: Option<Spanned<Num>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    pub success: Option<Spanned<Num>>,
    pub on_failure: Option<Name>,
    pub wait: Option<bool>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawHuman {
    pub noop: Option<Spanned<Num>>,
    pub weights: Option<Spanned<RawWeights>>,
    pub positions: Option<Vec<Spanned<RawPosition>>>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct RawWeights {
    #[serde(default)]
    pub to: NameMap<Spanned<Num>>,
    #[serde(default)]
    pub from: NameMap<Spanned<Num>>,
    #[serde(default)]
    pub object: NameMap<Spanned<Num>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawPosition {
    pub name: Name,
    pub reach: Option<Vec<Name>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct RawTask {
    pub ltlf: Option<Name>,
    #[serde(default)]
    pub define: NameMap<Name>,
}
