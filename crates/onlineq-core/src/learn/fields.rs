//! The table of the learner's fields: for each field of [`super::AgentConfig`] its name, its kind
//! of value, its limits and its one-line help, stated once (in `config.rs`, beside the field) and
//! used three ways: the core's own range checks ([`FieldSpec::check`]), the JSON table the Python
//! package builds its models, keyword arguments, command-line options and docs from
//! ([`fields_json`]), and the defaults (read from `AgentConfig::default()`, never restated).
//!
//! # References
//! eqs. 5, 9, 12 (η, λ, γ), §5.2 (network sizes), §6.2 (momentum); the options beyond the paper in
//! `docs/algorithms.md`.

use serde_json::{json, Map, Value};

use crate::error::{Error, Result};

/// One end of the range of a real field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// The end.
    pub value: f64,
    /// Whether the end itself is allowed.
    pub inclusive: bool,
}

/// `[value` or `[value]`: an end that is allowed.
pub const fn at(value: f64) -> Bound {
    Bound {
        value,
        inclusive: true,
    }
}

/// `(value` or `value)`: an end that is not allowed.
pub const fn beyond(value: f64) -> Bound {
    Bound {
        value,
        inclusive: false,
    }
}

/// The values a field takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldKind {
    /// One of these names (parsed case-insensitively).
    Choice(&'static [&'static str]),
    /// A finite real number between two ends.
    Float {
        /// The lower end.
        min: Bound,
        /// The upper end.
        max: Bound,
    },
    /// A whole number in `min..=max` (`max` None: no upper end but the type's).
    Int {
        /// The least value.
        min: u64,
        /// The greatest value, if any.
        max: Option<u64>,
    },
    /// True or false.
    Bool,
}

/// A field's value, as [`FieldSpec::check`] sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldValue {
    /// A name (of a [`FieldKind::Choice`]).
    Name(&'static str),
    /// A real number.
    Float(f64),
    /// A whole number.
    Int(u64),
    /// A flag.
    Bool(bool),
}

impl From<f64> for FieldValue {
    fn from(v: f64) -> Self {
        FieldValue::Float(v)
    }
}

impl From<usize> for FieldValue {
    fn from(v: usize) -> Self {
        FieldValue::Int(v as u64)
    }
}

impl From<bool> for FieldValue {
    fn from(v: bool) -> Self {
        FieldValue::Bool(v)
    }
}

/// One field of the learner's configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldSpec {
    /// The field's name (as in JSON, Python and the docs).
    pub name: &'static str,
    /// Its values and limits.
    pub kind: FieldKind,
    /// A field of a training run's config too (`TrainConfig`); false for the network's shape,
    /// which a run takes from its world (inputs) and its actions.
    pub train: bool,
    /// One line of help (ASCII: the command line's help and the docs' table).
    pub help: &'static str,
}

fn num(v: f64) -> String {
    if v.abs() >= 1e5 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl FieldKind {
    /// What a value must be, as error messages say it (`must be in (0, 1e6]`).
    pub fn expected(&self) -> String {
        match *self {
            FieldKind::Float { min, max } => format!(
                "must be in {}{}, {}{}",
                if min.inclusive { '[' } else { '(' },
                num(min.value),
                num(max.value),
                if max.inclusive { ']' } else { ')' },
            ),
            FieldKind::Int { min, max: None } => format!("must be >= {min}"),
            FieldKind::Int { min, max: Some(m) } => format!("must be in {min}..={m}"),
            FieldKind::Choice(names) => format!("must be one of {}", names.join(", ")),
            FieldKind::Bool => "must be true or false".to_string(),
        }
    }

    fn allows(&self, v: FieldValue) -> bool {
        match (*self, v) {
            (FieldKind::Float { min, max }, FieldValue::Float(x)) => {
                let above = x > min.value || (min.inclusive && x == min.value);
                let below = x < max.value || (max.inclusive && x == max.value);
                above && below // NaN is neither
            }
            (FieldKind::Int { min, max }, FieldValue::Int(n)) => {
                n >= min && max.map_or(true, |m| n <= m)
            }
            (FieldKind::Choice(names), FieldValue::Name(s)) => names.contains(&s),
            (FieldKind::Bool, FieldValue::Bool(_)) => true,
            _ => false,
        }
    }
}

impl FieldSpec {
    /// Checks `value` against the field's limits; the error names the field as `{prefix}{name}`
    /// and says the allowed range.
    pub fn check(&self, prefix: &str, value: FieldValue) -> Result<()> {
        if self.kind.allows(value) {
            return Ok(());
        }
        let field = format!("{prefix}{}", self.name);
        let expected = self.kind.expected();
        Err(match value {
            FieldValue::Float(x) => Error::config(&field, x, &expected),
            FieldValue::Int(n) => Error::config(&field, n, &expected),
            FieldValue::Name(s) => Error::config(&field, s, &expected),
            FieldValue::Bool(b) => Error::config(&field, b, &expected),
        })
    }

    /// The field as a JSON object: `name`, `type` (`choice`, `float`, `int`, `bool`),
    /// `default` (from `defaults`, the config's default serialised), `choices`, `min`,
    /// `min_inclusive`, `max`, `max_inclusive` (null where they do not apply), `train`, `help`.
    pub fn to_json(&self, defaults: &Value) -> Value {
        let (kind, choices, lo, hi) = match self.kind {
            FieldKind::Choice(names) => ("choice", json!(names), None, None),
            FieldKind::Float { min, max } => (
                "float",
                Value::Null,
                Some((json!(min.value), min.inclusive)),
                Some((json!(max.value), max.inclusive)),
            ),
            FieldKind::Int { min, max } => (
                "int",
                Value::Null,
                Some((json!(min), true)),
                max.map(|m| (json!(m), true)),
            ),
            FieldKind::Bool => ("bool", Value::Null, None, None),
        };
        let mut o = Map::new();
        o.insert("name".into(), json!(self.name));
        o.insert("type".into(), json!(kind));
        o.insert("default".into(), defaults[self.name].clone());
        o.insert("choices".into(), choices);
        for (key, end) in [("min", lo), ("max", hi)] {
            let (v, inc) = end.map_or((Value::Null, Value::Null), |(v, i)| (v, json!(i)));
            o.insert(key.into(), v);
            o.insert(format!("{key}_inclusive"), inc);
        }
        o.insert("train".into(), json!(self.train));
        o.insert("help".into(), json!(self.help));
        Value::Object(o)
    }
}

/// The table `fields` as a JSON array (see [`FieldSpec::to_json`]), defaults from `defaults`.
pub fn fields_json(fields: &[FieldSpec], defaults: &Value) -> Value {
    Value::Array(fields.iter().map(|f| f.to_json(defaults)).collect())
}

/// The names of a name table (`[("mcql", Rule::Mcql), ...]`), in its order, at compile time.
pub const fn names<T: Copy, const N: usize>(table: &[(&'static str, T); N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = table[i].0;
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_exactly_their_inclusive_ends_and_never_nan() {
        let k = FieldKind::Float {
            min: beyond(0.0),
            max: at(1.0),
        };
        assert!(!k.allows(0.0.into()));
        assert!(k.allows(1e-300.into()));
        assert!(k.allows(1.0.into()));
        assert!(!k.allows(1.0000001.into()));
        assert!(!k.allows(f64::NAN.into()));
        assert!(!k.allows(f64::INFINITY.into()));
        assert_eq!(k.expected(), "must be in (0, 1]");
        let i = FieldKind::Int {
            min: 1,
            max: Some(4096),
        };
        assert!(!i.allows(0usize.into()) && i.allows(4096usize.into()));
        assert!(!i.allows(4097usize.into()));
        assert!(!i.allows(1.0.into()), "a real is not a whole number");
        let big = FieldKind::Float {
            min: at(0.0),
            max: at(1e12),
        };
        assert_eq!(big.expected(), "must be in [0, 1e12]");
    }

    #[test]
    fn a_refused_value_names_the_field_and_the_range() {
        let f = FieldSpec {
            name: "lam",
            kind: FieldKind::Float {
                min: at(0.0),
                max: at(1.0),
            },
            train: true,
            help: "TD parameter lambda",
        };
        let e = f.check("agent.", 1.5.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid config: agent.lam = 1.5: must be in [0, 1]"
        );
        f.check("agent.", 0.5.into()).unwrap();
        let j = f.to_json(&json!({"lam": 0.5}));
        assert_eq!(j["default"], json!(0.5));
        assert_eq!(
            (j["min"].clone(), j["max_inclusive"].clone()),
            (json!(0.0), json!(true))
        );
        assert_eq!(j["choices"], Value::Null);
    }

    #[test]
    fn names_of_a_table_keep_its_order() {
        const T: [(&str, u8); 3] = [("a", 1), ("b", 2), ("c", 3)];
        assert_eq!(names(&T), ["a", "b", "c"]);
    }
}
