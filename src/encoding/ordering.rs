//! Ordering files and their defaults.

use serde::Deserialize;

/// How states are encoded (SPEC 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EncodingKind {
    /// Reachable states enumerated breadth-first, state i as the binary number i.
    Integer,
    /// One variable per object holding its location index.
    Object,
    /// One variable per location (but `else`) holding its occupant.
    Location,
    /// One bit per location (but `else`): occupied or not; objects interchangeable.
    Occupancy,
    /// One variable per location (but `else`) holding the class of its occupant: the exact
    /// quotient by classes of interchangeable objects (`occupancy` is one class).
    Class,
}

impl EncodingKind {
    /// The name used in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            EncodingKind::Integer => "integer",
            EncodingKind::Object => "object",
            EncodingKind::Location => "location",
            EncodingKind::Occupancy => "occupancy",
            EncodingKind::Class => "class",
        }
    }
}

/// The three groups of variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Group {
    /// The robot's action choice (nondeterminism variables).
    Action,
    /// The DFA state.
    Dfa,
    /// The domain state.
    State,
}

/// A variable ordering: groups top to bottom, the order inside the state group, whether
/// each current bit sits directly above its next-state bit, and the bit order.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Ordering {
    /// The encoding this ordering is for.
    pub encoding: EncodingKind,
    /// Group order, top first.
    pub groups: [Group; 3],
    /// Names inside the state group, top first (objects for `object`, locations for
    /// `location`, `occupancy` and `class`, `human` for the position); names not listed follow in
    /// file order.
    pub state: Vec<String>,
    /// The conjuncts of a symbolic DFA (`q0`, `q1`, ... as the report's `dfa_parts`
    /// numbers them) inside the `dfa` group, top first; parts not listed follow, from the
    /// last down. A part named in `state` instead sits there, among the state variables.
    pub dfa: Vec<String>,
    /// Each current bit directly above its next bit (else: all current bits, of every
    /// group, above all next bits: the row/column layout).
    pub interleave: bool,
    /// Most significant bit first within one variable.
    pub msb_first: bool,
    /// The levels themselves, top first, by variable name (`red.1'` is bit 1 of the next
    /// copy of `red`; the report's `order` and `synth --save-ordering` spell them so):
    /// when given, every variable of the model must be listed once, and this order
    /// replaces what the other keys would give.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub levels: Vec<String>,
    /// `reorder`: `none`, `once` or `auto`, as `--reorder` (which wins when given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reorder: Option<String>,
    /// `reorder_method`, as `--reorder-method` (which wins when given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reorder_method: Option<crate::dd::ReorderMethod>,
    /// `max_growth`, as `--max-growth` (which wins when given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_growth: Option<f64>,
    /// `reorder_budget`, as `--reorder-budget` (which wins when given): `Some(None)` is
    /// `inf`, no bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reorder_budget: Option<Option<f64>>,
    /// Where the ordering came from (a file path, or `default`).
    pub source: String,
    /// Whether `groups` is the default's (no file or option set it), so that a run may
    /// choose a better group order for its model: the symbolic DFA puts the `dfa` group
    /// at the bottom.
    #[serde(skip)]
    pub groups_default: bool,
}

/// What is wrong with an ordering file or override.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct OrderingError {
    /// The file or option.
    pub origin: String,
    /// What is wrong.
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    encoding: Option<String>,
    groups: Option<Vec<String>>,
    state: Option<Vec<String>>,
    dfa: Option<Vec<String>>,
    interleave: Option<bool>,
    bits: Option<String>,
    levels: Option<Vec<String>>,
    reorder: Option<String>,
    reorder_method: Option<String>,
    max_growth: Option<f64>,
    reorder_budget: Option<f64>,
    description: Option<String>,
}

impl Ordering {
    /// The default ordering of an encoding: groups action, dfa, state; file order;
    /// interleaved; most significant bit first.
    pub fn default_for(encoding: EncodingKind) -> Self {
        Ordering {
            encoding,
            groups: [Group::Action, Group::Dfa, Group::State],
            state: Vec::new(),
            dfa: Vec::new(),
            interleave: true,
            msb_first: true,
            levels: Vec::new(),
            reorder: None,
            reorder_method: None,
            max_growth: None,
            reorder_budget: None,
            source: "default".into(),
            groups_default: true,
        }
    }

    /// Parses a group list such as `action,dfa,state` (each group once).
    ///
    /// # Errors
    /// An [`OrderingError`] naming the bad or missing group.
    pub fn parse_groups(list: &[String], source: &str) -> Result<[Group; 3], OrderingError> {
        let err = |m: String| OrderingError {
            origin: source.into(),
            message: m,
        };
        let mut out = Vec::new();
        for g in list {
            let g = match g.trim() {
                "action" => Group::Action,
                "dfa" => Group::Dfa,
                "state" => Group::State,
                other => {
                    return Err(err(format!(
                        "groups: unknown group `{other}` (use action, dfa, state)"
                    )))
                }
            };
            if out.contains(&g) {
                return Err(err(format!("groups: `{g:?}` given twice").to_lowercase()));
            }
            out.push(g);
        }
        if out.len() != 3 {
            return Err(err(
                "groups: give all three of action, dfa, state, each once".into(),
            ));
        }
        Ok([out[0], out[1], out[2]])
    }

    /// Reads an ordering file; missing keys take the defaults.
    ///
    /// # Errors
    /// An [`OrderingError`] naming the file, the key and, from TOML, the line.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, OrderingError> {
        let err = |m: String| OrderingError {
            origin: source.into(),
            message: m,
        };
        let raw: Raw = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            err(format!(
                "{}invalid ordering file: {}",
                line.map(|l| format!("line {l}: ")).unwrap_or_default(),
                e.message().trim()
            ))
        })?;
        let _ = raw.description;
        let encoding = match raw.encoding.as_deref() {
            None => {
                return Err(err(
                    "missing key `encoding` (integer, object, location, occupancy or class)"
                        .into(),
                ))
            }
            Some("integer") => EncodingKind::Integer,
            Some("object") => EncodingKind::Object,
            Some("location") => EncodingKind::Location,
            Some("occupancy") => EncodingKind::Occupancy,
            Some("class") => EncodingKind::Class,
            Some(other) => {
                return Err(err(format!(
                "encoding: unknown encoding `{other}` (use integer, object, location, occupancy, class)"
            )))
            }
        };
        let mut o = Ordering::default_for(encoding);
        o.source = source.into();
        o.groups_default = false;
        if let Some(g) = raw.groups {
            o.groups = Self::parse_groups(&g, source)?;
        }
        if let Some(s) = raw.state {
            o.state = s;
        }
        if let Some(q) = raw.dfa {
            o.dfa = q;
        }
        if let Some(i) = raw.interleave {
            o.interleave = i;
        }
        if let Some(l) = raw.levels {
            o.levels = l;
        }
        if let Some(r) = raw.reorder {
            if !["none", "once", "auto"].contains(&r.as_str()) {
                return Err(err(format!(
                    "reorder: unknown value `{r}` (use none, once or auto)"
                )));
            }
            o.reorder = Some(r);
        }
        if let Some(m) = raw.reorder_method {
            use clap::ValueEnum as _;
            o.reorder_method = Some(crate::dd::ReorderMethod::from_str(&m, false).map_err(|_| {
                err(format!(
                    "reorder_method: unknown search `{m}` (use sift, group-sift, window2, window3, converge or exact)"
                ))
            })?);
        }
        if let Some(g) = raw.max_growth {
            if !(g.is_finite() && g >= 1.0) {
                return Err(err(format!(
                    "max_growth: {g} (expected a factor of at least 1)"
                )));
            }
            o.max_growth = Some(g);
        }
        if let Some(b) = raw.reorder_budget {
            o.reorder_budget =
                Some(parse_budget(b).map_err(|m| err(format!("reorder_budget: {m}")))?);
        }
        match raw.bits.as_deref() {
            None | Some("msb") => {}
            Some("lsb") => o.msb_first = false,
            Some(other) => {
                return Err(err(format!(
                    "bits: unknown bit order `{other}` (use msb or lsb)"
                )))
            }
        }
        Ok(o)
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        let g: Vec<&str> = self
            .groups
            .iter()
            .map(|g| match g {
                Group::Action => "action",
                Group::Dfa => "dfa",
                Group::State => "state",
            })
            .collect();
        format!(
            "{} [{}; state {}{}; {}; {}]",
            self.source,
            g.join(","),
            if self.state.is_empty() {
                "file order".to_string()
            } else {
                self.state.join(",")
            },
            if self.dfa.is_empty() {
                String::new()
            } else {
                format!("; dfa {}", self.dfa.join(","))
            },
            if self.interleave {
                "interleaved"
            } else {
                "blocked"
            },
            if self.msb_first { "msb" } else { "lsb" }
        ) + if self.levels.is_empty() {
            ""
        } else {
            " (levels as listed)"
        }
    }

    /// An ordering file that replays `levels` (variable names, top first) exactly: what
    /// `synth --save-ordering` writes.
    pub fn levels_file(encoding: EncodingKind, levels: &[String], description: &str) -> String {
        let quoted: Vec<String> = levels
            .iter()
            .map(|l| format!("  {}", toml::Value::String(l.clone())))
            .collect();
        format!(
            "# {description}\nencoding = \"{}\"\ndescription = {}\nlevels = [\n{},\n]\n",
            encoding.name(),
            toml::Value::String(description.into()),
            quoted.join(",\n")
        )
    }
}

/// A reordering budget: a share above 0, or infinity for no bound (`None`).
///
/// # Errors
/// What is wrong with the number.
pub fn parse_budget(b: f64) -> Result<Option<f64>, String> {
    if b == f64::INFINITY {
        Ok(None)
    } else if b.is_finite() && b > 0.0 {
        Ok(Some(b))
    } else {
        Err(format!(
            "{b} (expected a share of the run's time above 0, or inf for no bound)"
        ))
    }
}
