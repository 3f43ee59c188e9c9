//! Strict, schema-checked loading of TOML configuration files.
//!
//! Every configuration file is first parsed into a raw TOML tree, checked against a
//! [`Schema`] (unknown keys, missing keys, types, finiteness and allowed ranges), and
//! only then deserialized with serde. Every error names the file, the full key path and
//! the allowed range, so a user can fix the file without reading code.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use thiserror::Error;

/// An error found while loading or checking a configuration file.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read")]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A key is invalid: missing, unknown, of the wrong type or out of range.
    #[error("{file}: key `{key}`: {problem}")]
    Key {
        /// The file.
        file: PathBuf,
        /// The full dotted key path, e.g. `gear[0].xn_ft`.
        key: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// A `--set KEY=VALUE` override is malformed or names an unknown key.
    #[error("override `{text}`: {problem}")]
    Override {
        /// The override as given.
        text: String,
        /// What is wrong.
        problem: String,
    },
}

impl ConfigError {
    /// Builds a [`ConfigError::Key`].
    pub fn key(file: &Path, key: impl Into<String>, problem: impl Into<String>) -> Self {
        ConfigError::Key {
            file: file.to_path_buf(),
            key: key.into(),
            problem: problem.into(),
        }
    }
}

/// The kind and allowed values of one schema field.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// A finite floating-point number in `[min, max]`, with its unit for messages.
    Num {
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
        /// Unit text for messages (e.g. "ft"); empty when dimensionless.
        unit: &'static str,
    },
    /// An integer in `[min, max]`.
    Int {
        /// Smallest allowed value.
        min: i64,
        /// Largest allowed value.
        max: i64,
    },
    /// A boolean.
    Bool,
    /// A string, one of `choices` (any string when `choices` is empty).
    Str {
        /// The allowed strings; empty means any.
        choices: &'static [&'static str],
    },
    /// An array of strings.
    StrList,
    /// An array of finite numbers, each in `[min, max]`, with a length range (a table's
    /// breakpoints or one of its columns).
    NumList {
        /// Smallest allowed element.
        min: f64,
        /// Largest allowed element.
        max: f64,
        /// Unit text for messages; empty when dimensionless.
        unit: &'static str,
        /// Fewest elements allowed.
        min_len: usize,
        /// Most elements allowed.
        max_len: usize,
    },
    /// A sub-table checked against another schema.
    Table(&'static Schema),
    /// An array of tables, each checked against another schema, with a length range.
    TableArray {
        /// The schema of each element.
        schema: &'static Schema,
        /// Fewest elements allowed.
        min_len: usize,
        /// Most elements allowed.
        max_len: usize,
    },
}

impl Kind {
    /// A human description of what is allowed.
    pub fn allowed(&self) -> String {
        match *self {
            Kind::Num { min, max, unit } => {
                let u = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!("a finite number in [{min}, {max}]{u}")
            }
            Kind::Int { min, max } => format!("an integer in [{min}, {max}]"),
            Kind::Bool => "true or false".to_string(),
            Kind::Str { choices: [] } => "a string".to_string(),
            Kind::Str { choices } => format!("one of {}", choices.join(", ")),
            Kind::StrList => "an array of strings".to_string(),
            Kind::NumList {
                min,
                max,
                unit,
                min_len,
                max_len,
            } => {
                let u = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!(
                    "an array of {min_len} to {max_len} finite numbers, each in [{min}, {max}]{u}"
                )
            }
            Kind::Table(_) => "a table".to_string(),
            Kind::TableArray {
                min_len, max_len, ..
            } => format!("an array of {min_len} to {max_len} tables"),
        }
    }
}

/// One key of a schema.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The key name.
    pub key: &'static str,
    /// What the value must be.
    pub kind: Kind,
    /// Whether the key must be present.
    pub required: bool,
}

/// A required field.
pub const fn req(key: &'static str, kind: Kind) -> Field {
    Field {
        key,
        kind,
        required: true,
    }
}

/// An optional field.
pub const fn opt(key: &'static str, kind: Kind) -> Field {
    Field {
        key,
        kind,
        required: false,
    }
}

/// A numeric kind with a unit.
pub const fn num(min: f64, max: f64, unit: &'static str) -> Kind {
    Kind::Num { min, max, unit }
}

/// An array of `min_len` to `max_len` numbers, each in `[min, max]`, with a unit.
pub const fn num_list(
    min: f64,
    max: f64,
    unit: &'static str,
    min_len: usize,
    max_len: usize,
) -> Kind {
    Kind::NumList {
        min,
        max,
        unit,
        min_len,
        max_len,
    }
}

/// The keys allowed in one TOML table.
#[derive(Debug)]
pub struct Schema {
    /// The allowed keys.
    pub fields: &'static [Field],
}

impl Schema {
    /// Looks up a field by key.
    pub fn field(&self, key: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.key == key)
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Checks a raw TOML table against a schema; the first problem found is returned.
pub fn check_table(
    file: &Path,
    prefix: &str,
    table: &toml::Table,
    schema: &Schema,
) -> Result<(), ConfigError> {
    for key in table.keys() {
        if schema.field(key).is_none() {
            let known: Vec<&str> = schema.fields.iter().map(|f| f.key).collect();
            return Err(ConfigError::key(
                file,
                join(prefix, key),
                format!("unknown key; allowed keys here: {}", known.join(", ")),
            ));
        }
    }
    for field in schema.fields {
        let path = join(prefix, field.key);
        match table.get(field.key) {
            None if field.required => {
                return Err(ConfigError::key(
                    file,
                    path,
                    format!("missing; must be {}", field.kind.allowed()),
                ));
            }
            None => {}
            Some(value) => check_value(file, &path, value, &field.kind)?,
        }
    }
    Ok(())
}

fn check_value(
    file: &Path,
    path: &str,
    value: &toml::Value,
    kind: &Kind,
) -> Result<(), ConfigError> {
    let bad = |got: String| {
        ConfigError::key(file, path, format!("must be {}, got {got}", kind.allowed()))
    };
    match (*kind, value) {
        (Kind::Num { min, max, .. }, v) => {
            let x = match v {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                other => return Err(bad(format!("{other}"))),
            };
            if !x.is_finite() || x < min || x > max {
                return Err(bad(format!("{x}")));
            }
        }
        (Kind::Int { min, max }, toml::Value::Integer(i)) => {
            if *i < min || *i > max {
                return Err(bad(format!("{i}")));
            }
        }
        (Kind::Bool, toml::Value::Boolean(_)) => {}
        (Kind::Str { choices }, toml::Value::String(s)) => {
            if !choices.is_empty() && !choices.contains(&s.as_str()) {
                return Err(bad(format!("\"{s}\"")));
            }
        }
        (Kind::StrList, toml::Value::Array(items)) => {
            if let Some(bad_item) = items.iter().find(|i| !i.is_str()) {
                return Err(bad(format!("{bad_item}")));
            }
        }
        (
            Kind::NumList {
                min,
                max,
                min_len,
                max_len,
                ..
            },
            toml::Value::Array(items),
        ) => {
            if items.len() < min_len || items.len() > max_len {
                return Err(bad(format!("{} elements", items.len())));
            }
            for (i, item) in items.iter().enumerate() {
                let x = match item {
                    toml::Value::Float(x) => *x,
                    toml::Value::Integer(n) => *n as f64,
                    other => return Err(bad(format!("{other} at index {i}"))),
                };
                if !x.is_finite() || x < min || x > max {
                    return Err(bad(format!("{x} at index {i}")));
                }
            }
        }
        (Kind::Table(schema), toml::Value::Table(t)) => check_table(file, path, t, schema)?,
        (
            Kind::TableArray {
                schema,
                min_len,
                max_len,
            },
            toml::Value::Array(items),
        ) => {
            if items.len() < min_len || items.len() > max_len {
                return Err(bad(format!("{} elements", items.len())));
            }
            for (i, item) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                match item {
                    toml::Value::Table(t) => check_table(file, &p, t, schema)?,
                    other => {
                        return Err(ConfigError::key(
                            file,
                            p,
                            format!("must be a table, got {other}"),
                        ));
                    }
                }
            }
        }
        (_, other) => return Err(bad(format!("{other}"))),
    }
    Ok(())
}

/// Reads a TOML file into a raw table.
pub fn read_table(file: &Path) -> Result<toml::Table, ConfigError> {
    let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    parse_table(file, &text)
}

/// Parses TOML text (attributed to `file` in errors) into a raw table.
pub fn parse_table(file: &Path, text: &str) -> Result<toml::Table, ConfigError> {
    text.parse::<toml::Table>()
        .map_err(|e| ConfigError::Syntax {
            file: file.to_path_buf(),
            message: e.to_string().trim().to_string(),
        })
}

/// Checks a raw table against `schema` and deserializes it into `T`.
pub fn from_table<T: DeserializeOwned>(
    file: &Path,
    table: toml::Table,
    schema: &Schema,
) -> Result<T, ConfigError> {
    check_table(file, "", &table, schema)?;
    T::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError::Syntax {
        file: file.to_path_buf(),
        message: e.to_string().trim().to_string(),
    })
}

/// Applies a `KEY=VALUE` override to a raw table. `KEY` is a dotted path whose
/// segments may index arrays (`gear[0].xn_ft` or `gear.0.xn_ft`); the key must exist
/// in `schema` (unknown keys are refused). `VALUE` is parsed as a TOML value, falling
/// back to a bare string.
pub fn apply_override(
    table: &mut toml::Table,
    schema: &Schema,
    key: &str,
    value: &str,
    text: &str,
) -> Result<(), ConfigError> {
    let err = |problem: String| ConfigError::Override {
        text: text.to_string(),
        problem,
    };
    let value = parse_value(value);
    let segments = split_key(key);
    if segments.is_empty() {
        return Err(err("empty key".into()));
    }
    let mut cur_table: &mut toml::Table = table;
    let mut cur_schema: &Schema = schema;
    let mut i = 0;
    loop {
        let seg = &segments[i];
        let field = cur_schema.field(seg).ok_or_else(|| {
            let known: Vec<&str> = cur_schema.fields.iter().map(|f| f.key).collect();
            err(format!(
                "unknown key `{seg}`; allowed: {}",
                known.join(", ")
            ))
        })?;
        let last = i + 1 == segments.len();
        match field.kind {
            Kind::Table(sub) if !last => {
                let entry = cur_table
                    .entry(seg.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                cur_table = entry
                    .as_table_mut()
                    .ok_or_else(|| err(format!("`{seg}` is not a table")))?;
                cur_schema = sub;
                i += 1;
            }
            Kind::TableArray { schema: sub, .. } if !last => {
                let idx: usize = segments[i + 1]
                    .parse()
                    .map_err(|_| err(format!("`{seg}` needs an index, e.g. {seg}[0]")))?;
                let arr = cur_table
                    .get_mut(seg.as_str())
                    .and_then(|v| v.as_array_mut())
                    .ok_or_else(|| err(format!("`{seg}` is not present")))?;
                let len = arr.len();
                let elem = arr.get_mut(idx).ok_or_else(|| {
                    err(format!(
                        "`{seg}` has {len} elements, index {idx} is out of range"
                    ))
                })?;
                cur_table = elem
                    .as_table_mut()
                    .ok_or_else(|| err(format!("`{seg}[{idx}]` is not a table")))?;
                cur_schema = sub;
                if i + 2 == segments.len() {
                    return Err(err("cannot replace a whole array element".into()));
                }
                i += 2;
            }
            Kind::Table(_) | Kind::TableArray { .. } => {
                return Err(err(format!("`{seg}` is a table; name a key inside it")));
            }
            _ if last => {
                cur_table.insert(seg.clone(), value);
                return Ok(());
            }
            _ => return Err(err(format!("`{seg}` is not a table"))),
        }
    }
}

fn split_key(key: &str) -> Vec<String> {
    key.replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

fn parse_value(text: &str) -> toml::Value {
    let doc = format!("v = {text}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// Splits `KEY=VALUE` at the first `=`.
pub fn split_override(text: &str) -> Result<(&str, &str), ConfigError> {
    text.split_once('=')
        .map(|(k, v)| (k.trim(), v.trim()))
        .filter(|(k, _)| !k.is_empty())
        .ok_or_else(|| ConfigError::Override {
            text: text.to_string(),
            problem: "expected KEY=VALUE".into(),
        })
}
