//! What a recipe and a painting may hold, and what is wrong with one that holds something
//! else, in the user's words: `shapes[0].color: must be 3 numbers (red, green, blue), got 4`.
//!
//! serde reads the documents; this walk runs first, over the JSON value, so that every error
//! names the full path (serde loses it inside a shape: the `type` tag makes it buffer the
//! object), says what is allowed, and never speaks serde's language (`u32`, `invalid type:
//! map`, `expected struct Recipe`). It also holds objects to being objects: serde would read a
//! struct from an array, field by field in order (`[2.0, 1, 0.5]` as a material). Domain
//! checks on typed values (ranges, a non-zero direction) are `validate`'s, which recipes built
//! in Rust go through too. JSON text gets a byte-order mark forgiven, syntax errors in our
//! words, and the line and column of the value at fault.

use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::limits::{MAX_CANVAS_SIDE, MAX_SAMPLES, MAX_SIZE};
use crate::validate::{must_be, whole_between, At};

/// What a value must be.
#[derive(Clone, Copy)]
pub(crate) enum Kind {
    /// A whole number in lo..=hi. A float without a fraction counts (512.0 is read as 512).
    Whole {
        lo: u32,
        hi: u32,
    },
    /// Any number: its range is `validate`'s to check.
    Number,
    /// Exactly `n` numbers, named for the message ("red, green, blue").
    Numbers {
        n: usize,
        names: &'static str,
    },
    /// Exactly `n` of `item`, called `plural` ("points").
    Several {
        n: usize,
        item: &'static Kind,
        plural: &'static str,
    },
    Bool,
    /// A file path, as text.
    Path,
    /// One of these words.
    Word(&'static [&'static str]),
    /// `"adaptive"` or a whole number of sub-samples per axis.
    Samples,
    /// A list of `item`, called `plural` ("lights"); how long it may be is `validate`'s.
    List {
        item: &'static Kind,
        plural: &'static str,
    },
    Object(&'static Object),
    /// An object with exactly one of `object`'s fields; `choices` says what each holds.
    OneOf {
        object: &'static Object,
        choices: &'static str,
    },
    /// An object whose `type` word chooses its fields; `what` names it ("a shape").
    Tagged {
        variants: &'static [(&'static str, &'static Object)],
        what: &'static str,
    },
    /// `kind`, or null for its default.
    Optional(&'static Kind),
}

pub(crate) struct Field {
    name: &'static str,
    kind: Kind,
    /// Whether the field has no default, so must be given.
    required: bool,
    /// Whether the type holds it. One that does not (a recipe's version, which its fields
    /// decide when it is written) is checked, then taken out before serde reads the object.
    kept: bool,
}

pub(crate) struct Object {
    /// The object in a sentence: "the material", "a circle".
    what: &'static str,
    fields: &'static [Field],
}

const fn field(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: false, kept: true }
}

const fn required(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: true, kept: true }
}

const fn checked_only(name: &'static str, kind: Kind) -> Field {
    Field { name, kind, required: false, kept: false }
}

const COLOUR: Kind = Kind::Numbers { n: 3, names: "red, green, blue" };
const OPTIONAL_COLOUR: Kind = Kind::Optional(&COLOUR);
const CANVAS_POINT: Kind = Kind::Numbers { n: 2, names: "x, y in canvas pixels" };
const SIDE: Kind = Kind::Whole { lo: 1, hi: MAX_CANVAS_SIDE };

static MATERIAL: Object = Object {
    what: "the material",
    fields: &[
        field("ka", Kind::Number),
        field("kd", Kind::Number),
        field("ks", Kind::Number),
        field("shininess", Kind::Number),
        field("ambient", COLOUR),
        field("diffuse", COLOUR),
        field("specular", COLOUR),
    ],
};

static LIGHT: Object = Object {
    what: "a light",
    fields: &[
        field("type", Kind::Word(&["directional", "point"])),
        field("direction", Kind::Optional(&Kind::Numbers { n: 3, names: "x, y, z towards the light" })),
        field("position", Kind::Optional(&Kind::Numbers { n: 3, names: "x, y, z" })),
        field("falloff", Kind::Optional(&Kind::Word(&["none", "inverse_square"]))),
        field("color", COLOUR),
        field("intensity", Kind::Number),
    ],
};

static POINT: Object = Object {
    what: "a point",
    fields: &[
        required("position", CANVAS_POINT),
        field("size", Kind::Number),
        field("color", COLOUR),
        field("round", Kind::Bool),
        field("opacity", Kind::Number),
    ],
};

static TRIANGLE: Object = Object {
    what: "a triangle",
    fields: &[
        required("points", Kind::Several { n: 3, item: &CANVAS_POINT, plural: "points" }),
        field("colors", Kind::Several { n: 3, item: &COLOUR, plural: "colours" }),
        field("opacity", Kind::Number),
    ],
};

static CIRCLE: Object = Object {
    what: "a circle",
    fields: &[
        required("center", CANVAS_POINT),
        field("radius", Kind::Number),
        field("color", COLOUR),
        field("edge_color", OPTIONAL_COLOUR),
        field("softness", Kind::Number),
        field("opacity", Kind::Number),
    ],
};

static SPHERE_CIRCLE: Object = Object {
    what: "a sphere circle",
    fields: &[
        field("longitude", Kind::Number),
        field("latitude", Kind::Number),
        field("angular_radius", Kind::Number),
        field("color", COLOUR),
        field("edge_color", OPTIONAL_COLOUR),
        field("softness", Kind::Number),
        field("opacity", Kind::Number),
    ],
};

static PAINT: Object = Object {
    what: "a painting",
    fields: &[
        field("width", SIDE),
        field("height", SIDE),
        field("background", COLOUR),
        field("interpolation", Kind::Word(&["srgb", "linear"])),
        field("image", Kind::Optional(&Kind::Path)),
        field(
            "shapes",
            Kind::List {
                item: &Kind::Tagged {
                    variants: &[
                        ("point", &POINT),
                        ("triangle", &TRIANGLE),
                        ("circle", &CIRCLE),
                        ("sphere_circle", &SPHERE_CIRCLE),
                    ],
                    what: "a shape",
                },
                plural: "shapes",
            },
        ),
    ],
};

/// A painting: the document `paint` takes, and a recipe's `texture.paint`.
pub(crate) const PAINTING: Kind = Kind::Object(&PAINT);

static RECIPE_FIELDS: Object = Object {
    what: "the recipe",
    fields: &[
        checked_only("version", Kind::Whole { lo: 0, hi: u32::MAX }),
        field("size", Kind::Whole { lo: 1, hi: MAX_SIZE }),
        field("samples", Kind::Samples),
        field("rotation", Kind::Numbers { n: 3, names: "degrees about X, Y, Z" }),
        field("flip", Kind::Bool),
        field(
            "texture",
            Kind::Optional(&Kind::OneOf {
                object: &Object { what: "a texture", fields: &[field("image", Kind::Path), field("paint", PAINTING)] },
                choices: "\"image\" (a file path) or \"paint\" (a painting)",
            }),
        ),
        field("material", Kind::Object(&MATERIAL)),
        field("ambient_light", COLOUR),
        field("lights", Kind::List { item: &Kind::Object(&LIGHT), plural: "lights" }),
        field("environment", Kind::Optional(&Kind::Object(&ENVIRONMENT))),
    ],
};

static ENVIRONMENT: Object = Object {
    what: "an environment",
    fields: &[
        field("image", Kind::Optional(&Kind::Path)),
        field("world", Kind::Optional(&Kind::Path)),
        field("strength", Kind::Number),
        field("rotation", Kind::Numbers { n: 3, names: "degrees about X, Y, Z" }),
    ],
};

pub(crate) const RECIPE: Kind = Kind::Object(&RECIPE_FIELDS);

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
fn check(value: &mut Value, kind: &Kind, at: &At) -> Result<()> {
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
fn looks_like(name: &str, typed: &str) -> bool {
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

/// `T` from a JSON value checked against `kind`; `root` names the whole document in errors.
pub(crate) fn parse<T: DeserializeOwned>(mut value: Value, kind: &Kind, root: &str) -> Result<T> {
    check(&mut value, kind, &At::root("")).map_err(|e| match e {
        Error::Invalid { field, message } if field.is_empty() => Error::invalid(root, message),
        other => other,
    })?;
    // Reached only if the schema above and the types disagree, which a test guards against.
    T::deserialize(&value).map_err(|e| Error::invalid(root, format!("{e} (a schema gap: please report it)")))
}

/// A document from JSON text the user wrote, `read` from its value: a byte-order mark is
/// forgiven, syntax errors say what is wrong in our words, and an error in a value says where
/// the value is (line and column).
pub(crate) fn parse_text<T>(text: &str, root: &str, read: impl FnOnce(Value) -> Result<T>) -> Result<T> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| Error::invalid(root, syntax(&e, text)))?;
    read(value).map_err(|e| match e {
        Error::Invalid { field, message } => match locate(text, &field) {
            Some((line, column)) if field != root => {
                Error::Invalid { field, message: format!("{message}; at line {line}, column {column}") }
            }
            _ => Error::Invalid { field, message },
        },
        other => other,
    })
}

/// A JSON syntax error in our words, with its line and column.
fn syntax(e: &serde_json::Error, text: &str) -> String {
    let (line, column) = (e.line(), e.column());
    let full = e.to_string();
    let what = full.rsplit_once(" at line ").map_or(full.as_str(), |(what, _)| what);
    // The text from the error's column on (serde_json's column is of the character it stopped at).
    let here = text.lines().nth(line.saturating_sub(1)).map_or("", |l| {
        let start = l.char_indices().nth(column.saturating_sub(1)).map_or(l.len(), |(i, _)| i);
        &l[start..]
    });
    let word = |words: &[&str]| words.iter().any(|w| here.starts_with(w));
    let said = match what {
        "expected value" if word(&["NaN", "nan", "Infinity", "-Infinity", "inf", "-inf"]) => {
            "NaN and infinity are not numbers JSON can hold: write a finite number".to_string()
        }
        "expected value" if word(&["True", "False", "None"]) => "JSON writes true, false and null in lower case".into(),
        "expected value" if here.starts_with('\'') => "text must be in double quotes".into(),
        "expected value" => "a value is missing here (a number, text, list, object, true, false or null)".into(),
        "trailing comma" => "a comma before a closing bracket (JSON allows none there)".into(),
        "trailing characters" => "more text after the end of the document".into(),
        "number out of range" => format!("a number too large to hold (the largest is {:e})", f64::MAX),
        "key must be a string" => "field names must be text in double quotes".into(),
        w if w.starts_with("EOF while parsing") => {
            "the text ends too soon (a closing bracket or quote is missing)".into()
        }
        w if w.starts_with("control character") => "a line break or tab inside text (write it as \\n or \\t)".into(),
        // serde_json's own bound.
        w if w.starts_with("recursion limit") => "nested more than 128 levels deep".into(),
        w => w.replace('`', "'"),
    };
    format!("not valid JSON at line {line}, column {column}: {said}")
}

/// Line and column (1-based) where the value at `field` (a path as `At` prints it:
/// `lights[2].direction`) starts in JSON `text`, if it is there.
fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let mut i = space(b, 0);
    for part in field.split('.') {
        let (name, mut indices) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !name.is_empty() {
            i = space(b, member(b, i, name)?);
        }
        while let Some(rest) = indices.strip_prefix('[') {
            let (index, after) = rest.split_once(']')?;
            i = space(b, element(b, i, index.parse().ok()?)?);
            indices = after;
        }
    }
    let before = &text[..i];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn space(b: &[u8], mut i: usize) -> usize {
    while b.get(i).is_some_and(u8::is_ascii_whitespace) {
        i += 1;
    }
    i
}

/// Where the value of the object's member `name` starts (the last, as serde_json keeps it);
/// the object starts at `i`.
fn member(b: &[u8], i: usize, name: &str) -> Option<usize> {
    (b.get(i) == Some(&b'{')).then_some(())?;
    let (mut i, mut found) = (i + 1, None);
    loop {
        i = space(b, i);
        match b.get(i)? {
            b'}' => return found,
            b',' => i += 1,
            b'"' => {
                let end = string_end(b, i)?;
                let key = &b[i + 1..end - 1];
                i = space(b, end);
                (b.get(i) == Some(&b':')).then_some(())?;
                i = space(b, i + 1);
                if key == name.as_bytes() {
                    found = Some(i);
                }
                i = value_end(b, i)?;
            }
            _ => return None,
        }
    }
}

/// Where element `k` of the array starting at `i` starts.
fn element(b: &[u8], i: usize, k: usize) -> Option<usize> {
    (b.get(i) == Some(&b'[')).then_some(())?;
    let (mut i, mut n) = (i + 1, 0);
    loop {
        i = space(b, i);
        match b.get(i)? {
            b']' => return None,
            b',' => i += 1,
            _ if n == k => return Some(i),
            _ => {
                i = value_end(b, i)?;
                n += 1;
            }
        }
    }
}

/// Just past the string whose opening quote is at `i`.
fn string_end(b: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'\\' => j += 2,
            b'"' => return Some(j + 1),
            _ => j += 1,
        }
    }
    None
}

/// Just past the value starting at `i`.
fn value_end(b: &[u8], i: usize) -> Option<usize> {
    match b.get(i)? {
        b'"' => string_end(b, i),
        b'{' | b'[' => {
            let (mut j, mut depth) = (i, 0usize);
            loop {
                match b.get(j)? {
                    b'"' => j = string_end(b, j)?,
                    b'{' | b'[' => {
                        depth += 1;
                        j += 1;
                    }
                    b'}' | b']' => {
                        depth -= 1;
                        j += 1;
                        if depth == 0 {
                            return Some(j);
                        }
                    }
                    _ => j += 1,
                }
            }
        }
        _ => Some(i + b[i..].iter().position(|c| b",}] \t\r\n".contains(c)).unwrap_or(b.len() - i)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paint::PaintSpec;
    use crate::Recipe;
    use serde_json::json;

    /// A recipe with every field there is, each optional one given: the documents the schema
    /// is held to.
    fn full_recipes() -> Vec<Value> {
        let shapes = json!([
            {"type": "point", "position": [1, 2], "size": 3, "color": [1, 0, 0], "round": false, "opacity": 0.5},
            {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]], "colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "opacity": 1},
            {"type": "circle", "center": [5, 5], "radius": 3, "color": [1, 1, 1], "edge_color": [0, 0, 0],
             "softness": 0.5, "opacity": 1},
            {"type": "sphere_circle", "longitude": 10, "latitude": 20, "angular_radius": 5, "color": [1, 1, 0],
             "edge_color": [0, 1, 1], "softness": 0.2, "opacity": 0.9},
        ]);
        let common = json!({
            "version": 2, "size": 64, "samples": 4, "rotation": [1, 2, 3], "flip": true,
            "material": {"ka": 1, "kd": 1, "ks": 0.5, "shininess": 40, "ambient": [0.8, 0.8, 0.8],
                         "diffuse": [0.8, 0.7, 0.6], "specular": [1, 1, 1]},
            "ambient_light": [0.1, 0.1, 0.1],
            "lights": [
                {"type": "directional", "direction": [0, 0, 1], "color": [1, 1, 1], "intensity": 1},
                {"type": "point", "position": [0, 2, 2], "falloff": "inverse_square", "color": [1, 0.5, 0], "intensity": 2},
            ],
        });
        let with = |texture: Value| {
            let mut recipe = common.clone();
            recipe["texture"] = texture;
            recipe
        };
        vec![
            with(json!({"paint": {"width": 16, "height": 8, "background": [0.5, 0.5, 0.5],
                                  "interpolation": "linear", "image": "under.png", "shapes": shapes}})),
            with(json!({"image": "checker.png"})),
        ]
    }

    /// Every value in `v` by its JSON pointer, containers included.
    fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
        match v {
            Value::Object(map) => map.iter().for_each(|(k, v)| pointers(v, format!("{at}/{k}"), out)),
            Value::Array(items) => items.iter().enumerate().for_each(|(i, v)| pointers(v, format!("{at}/{i}"), out)),
            _ => {}
        }
        out.push(at);
    }

    #[test]
    fn the_full_recipes_pass_and_hold_every_field_a_recipe_writes() {
        for recipe in full_recipes() {
            let parsed = Recipe::from_value(recipe.clone()).unwrap();
            let written: Value = serde_json::from_str(&parsed.to_json().unwrap()).unwrap();
            let (mut given, mut wrote) = (Vec::new(), Vec::new());
            pointers(&recipe, String::new(), &mut given);
            pointers(&written, String::new(), &mut wrote);
            given.sort();
            wrote.sort();
            assert_eq!(given, wrote, "the test's recipe and what the types write differ");
        }
    }

    /// The schema stands between the user and serde: whatever serde would refuse, it refuses
    /// first (in our words), so serde's messages never reach anyone.
    #[test]
    fn the_schema_refuses_whatever_serde_would_and_speaks_no_parser_jargon() {
        let wrong = [
            json!(null),
            json!(true),
            json!("x"),
            json!(1.5),
            json!(-5),
            json!(7),
            json!(1e12),
            json!([]),
            json!([1, 2, 3]),
            json!([1, 2]),
            json!([[1, 2]]),
            json!({}),
            json!({"zz": 1}),
            json!({"type": "circle"}),
        ];
        let jargon = ["u32", "u64", "f64", "invalid type", "expected", "struct", "variant", "map", "sequence", "`"];
        let mut refused = 0;
        for recipe in full_recipes() {
            let mut at = Vec::new();
            pointers(&recipe, String::new(), &mut at);
            for pointer in at.iter().filter(|p| !p.is_empty()) {
                for bad in &wrong {
                    let mut v = recipe.clone();
                    *v.pointer_mut(pointer).unwrap() = bad.clone();
                    match check(&mut v, &RECIPE, &At::root("")) {
                        Ok(()) => assert!(
                            serde_json::from_value::<Recipe>(v.clone()).is_ok(),
                            "{pointer} = {bad}: the schema passed what serde refuses"
                        ),
                        Err(e) => {
                            refused += 1;
                            let text = e.to_string();
                            assert!(!jargon.iter().any(|j| text.contains(j)), "{pointer} = {bad}: {text}");
                        }
                    }
                }
                // An extra field in every object.
                let mut v = recipe.clone();
                if let Some(Value::Object(map)) = v.pointer_mut(pointer) {
                    map.insert("zz".into(), json!(1));
                    let e = check(&mut v, &RECIPE, &At::root("")).unwrap_err().to_string();
                    assert!(e.contains(".zz: unknown field") || e.starts_with("zz: "), "{pointer}: {e}");
                }
            }
        }
        assert!(refused > 1000, "only {refused} mutations refused");
    }

    #[test]
    fn whole_floats_are_whole_numbers() {
        let r = Recipe::from_json(r#"{"size": 512.0, "samples": 4.0, "texture": {"paint": {"width": 64.0}}}"#).unwrap();
        assert_eq!((r.size, r.samples), (512, crate::recipe::Samples::Fixed(4)));
    }

    #[test]
    fn slips_get_a_suggestion_and_others_do_not() {
        assert!(looks_like("color", "colour"));
        assert!(looks_like("shininess", "Shininess"));
        assert!(looks_like("intensity", "intensty"));
        assert!(!looks_like("ka", "kz"));
        assert!(!looks_like("radius", "center"));
    }

    #[test]
    fn positions_point_at_the_value() {
        let text = "{\n  \"lights\": [\n    {},\n    {\"direction\": [0, \"up\", 0]}\n  ]\n}";
        assert_eq!(locate(text, "lights[1].direction[1]"), Some((4, 23)));
        assert_eq!(locate(text, "lights[1]"), Some((4, 5)));
        assert_eq!(locate(text, "lights[2]"), None);
        assert_eq!(locate(r#"{"a": {"b]": 1}, "a": {"c": "}"}}"#, "a.c"), Some((1, 29)));
    }

    #[test]
    fn a_painting_speaks_for_itself() {
        let e = PaintSpec::from_json("null").unwrap_err().to_string();
        assert_eq!(e, "painting: must be an object (a painting, a dict in Python), got null");
        let e = PaintSpec::from_json("{\"shapes\": [{\"type\": \"circle\", \"center\": [1, 1], \"radius\": \"big\"}]}")
            .unwrap_err();
        assert_eq!(e.to_string(), "shapes[0].radius: must be a number (got the text \"big\"); at line 1, column 60");
    }
}
