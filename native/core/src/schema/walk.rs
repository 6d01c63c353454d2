//! The value walk: a JSON value held to a `Kind`, whole floats read as integers on the way,
//! each error naming the full path and saying what is allowed.

use serde_json::{Map, Value};

use super::tables::{Kind, Object};
use crate::error::Result;
use crate::limits::MAX_SAMPLES;
use crate::validate::{must_be, whole_between, At};

impl Kind {
    /// What a value of this kind must be, for "must be …".
    fn wanted(&self) -> String {
        match *self {
            Kind::Whole { lo: 0, hi: u32::MAX } => "a whole number".into(),
            Kind::Whole { lo, hi } => whole_between(lo, hi),
            Kind::Number => "a number".into(),
            Kind::Numbers { n, names } => format!("{n} numbers ({names})"),
            Kind::Several { n, item, plural } => format!("{n} {plural}, each {}", item.wanted()),
            Kind::Bool => "true or false".into(),
            Kind::Path => "a file path (text)".into(),
            Kind::Word(words) => either(words),
            Kind::Samples => format!("\"adaptive\" or {}", whole_between(1, MAX_SAMPLES)),
            Kind::List { plural, .. } => format!("a list of {plural}"),
            Kind::Object(object) => format!("an object ({}, a dict in Python)", object.what),
            Kind::OneOf { choices, .. } => format!("an object with {choices}"),
            Kind::Tagged { variants, what } => {
                let names: Vec<&str> = variants.iter().map(|(name, _)| *name).collect();
                format!("an object ({what}) with a \"type\": {}", either(&names))
            }
            Kind::Optional(kind) => kind.wanted(),
        }
    }
}

/// `"a"`, `"a" or "b"`, `one of "a", "b" or "c"`.
fn either(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("\"{w}\"")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [first @ .., last] => {
            let listed = format!("{} or {last}", first.join(", "));
            if first.len() > 1 {
                format!("one of {listed}")
            } else {
                listed
            }
        }
    }
}

/// A JSON value as the user would name it, for "(got …)".
fn given(v: &Value) -> String {
    const SHOWN: usize = 40;
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) if s.chars().count() > SHOWN => {
            format!("the text {:?}…", s.chars().take(SHOWN).collect::<String>())
        }
        Value::String(s) => format!("the text {s:?}"),
        Value::Array(a) if a.is_empty() => "an empty list".into(),
        Value::Array(a) if a.len() == 1 => "a list of 1 item".into(),
        Value::Array(a) => format!("a list of {} items", a.len()),
        Value::Object(o) if o.is_empty() => "an empty object".into(),
        Value::Object(_) => "an object".into(),
    }
}

/// `v` as a whole number, if it is one (a float without a fraction included).
fn whole(v: &Value) -> Option<u64> {
    let n = v.as_number()?;
    n.as_u64()
        .or_else(|| n.as_f64().filter(|f| f.fract() == 0.0 && (0.0..=u64::MAX as f64).contains(f)).map(|f| f as u64))
}

/// Check `value` against `kind`, reading whole floats as integers on the way.
pub(super) fn check(value: &mut Value, kind: &Kind, at: &At) -> Result<()> {
    let wrong = |value: &Value| at.invalid(must_be(&kind.wanted(), given(value)));
    match *kind {
        Kind::Optional(_) if value.is_null() => Ok(()),
        Kind::Optional(inner) => check(value, inner, at),
        Kind::Whole { lo, hi } => match whole(value) {
            Some(w) if (u64::from(lo)..=u64::from(hi)).contains(&w) => {
                *value = Value::from(w);
                Ok(())
            }
            _ => Err(wrong(value)),
        },
        Kind::Number if value.is_number() => Ok(()),
        Kind::Bool if value.is_boolean() => Ok(()),
        Kind::Path if value.is_string() => Ok(()),
        Kind::Word(words) if value.as_str().is_some_and(|w| words.contains(&w)) => Ok(()),
        Kind::Samples if value.as_str() == Some("adaptive") => Ok(()),
        // A count of sub-samples is a whole number, refused in the words of both choices.
        Kind::Samples => check(value, &Kind::Whole { lo: 1, hi: MAX_SAMPLES }, at).map_err(|_| wrong(value)),
        Kind::Numbers { n, .. } | Kind::Several { n, .. } => match value {
            Value::Array(items) if items.len() == n => {
                let item = match *kind {
                    Kind::Several { item, .. } => item,
                    _ => &Kind::Number,
                };
                items.iter_mut().enumerate().try_for_each(|(i, v)| check(v, item, &at.index(i)))
            }
            Value::Array(items) => Err(at.invalid(must_be(&kind.wanted(), items.len()))),
            _ => Err(wrong(value)),
        },
        Kind::List { item, .. } => match value {
            Value::Array(items) => items.iter_mut().enumerate().try_for_each(|(i, v)| check(v, item, &at.index(i))),
            _ => Err(wrong(value)),
        },
        Kind::Object(object) => match value {
            Value::Object(map) => fields(map, object, None, at),
            _ => Err(wrong(value)),
        },
        Kind::OneOf { object, choices } => match value {
            Value::Object(map) if map.is_empty() => Err(wrong(value)),
            Value::Object(map) => {
                let count = map.len();
                fields(map, object, None, at)?;
                match count {
                    1 => Ok(()),
                    _ => Err(at.invalid(format!("must have just one field, {choices}, not {count}"))),
                }
            }
            _ => Err(wrong(value)),
        },
        Kind::Tagged { variants, what } => match value {
            Value::Object(map) => {
                let names: Vec<&str> = variants.iter().map(|(name, _)| *name).collect();
                let Some(tag) = map.get("type") else {
                    return Err(at
                        .field("type")
                        .invalid(format!("is missing: {what} needs a type, {}", either(&names))));
                };
                match variants.iter().find(|(name, _)| tag.as_str() == Some(name)) {
                    Some((_, object)) => fields(map, object, Some("type"), at),
                    None => Err(at.field("type").invalid(must_be(&either(&names), given(tag)))),
                }
            }
            _ => Err(wrong(value)),
        },
        _ => Err(wrong(value)),
    }
}

/// Check each field of `map` against `object`'s, in the order the object lists them (the
/// order `validate` checks in), and take out those the type does not hold; `tag` is a key
/// already checked.
fn fields(map: &mut Map<String, Value>, object: &Object, tag: Option<&str>, at: &At) -> Result<()> {
    let known = |key: &str| Some(key) == tag || object.fields.iter().any(|f| f.name == key);
    if let Some(key) = map.keys().find(|key| !known(key)) {
        let names: Vec<&str> = tag.into_iter().chain(object.fields.iter().map(|f| f.name)).collect();
        let hint = names
            .iter()
            .find(|name| looks_like(name, key))
            .map_or_else(String::new, |name| format!(" (did you mean \"{name}\"?)"));
        return Err(at.field(key).invalid(format!("unknown field{hint}; {} has {}", object.what, names.join(", "))));
    }
    for f in object.fields {
        match map.get_mut(f.name) {
            Some(value) => check(value, &f.kind, &at.field(f.name))?,
            None if f.required => {
                return Err(at.field(f.name).invalid(format!(
                    "is missing: {} needs it, {}",
                    object.what,
                    f.kind.wanted()
                )))
            }
            None => {}
        }
    }
    for f in object.fields.iter().filter(|f| !f.kept) {
        map.remove(f.name);
    }
    Ok(())
}

/// Whether `typed` is probably a slip for `name`: the same but for case, or a letter or two
/// (Levenshtein distance) in a longer word: `colour` for `color`.
pub(super) fn looks_like(name: &str, typed: &str) -> bool {
    if name.eq_ignore_ascii_case(typed) {
        return true;
    }
    // (No field is named this long: an edit distance to a 10 MB key would take seconds.)
    if typed.len() > 2 * name.len() + 2 {
        return false;
    }
    let (a, b): (Vec<char>, Vec<char>) = (name.chars().collect(), typed.to_lowercase().chars().collect());
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diagonal + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()] <= a.len() / 3
}
