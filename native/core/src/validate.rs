//! Domain checks whose errors name the field by its path (`lights[2].direction`). The path is
//! only spelled out when a check fails, so validating 100,000 shapes allocates nothing.

use std::fmt;

use crate::error::{shortened, shown_number, Error, Result};
use crate::limits::MAX_LEVEL;

/// The most characters of a field's name a path shows: no field is named longer, and an
/// unknown one may be any length.
const MAX_NAME_SHOWN: usize = 40;

/// The error for a name JSON cannot hold in a field that is not a file path.
pub(crate) const ONLY_PATHS_MAY_BE_OS_NAMES: &str = "must be UTF-8 text (only file paths may be other names)";

/// A field's path: a chain of names and indices, printed as `a.b[3].c`.
#[derive(Clone, Copy)]
pub struct At<'a> {
    parent: Option<&'a At<'a>>,
    segment: Segment<'a>,
}

#[derive(Clone, Copy)]
enum Segment<'a> {
    Name(&'a str),
    Index(usize),
}

impl<'a> At<'a> {
    /// The top of a path; "" for a document checked on its own.
    pub const fn root(name: &'a str) -> At<'a> {
        At { parent: None, segment: Segment::Name(name) }
    }

    pub fn field(&'a self, name: &'a str) -> At<'a> {
        At { parent: Some(self), segment: Segment::Name(name) }
    }

    pub fn index(&'a self, i: usize) -> At<'a> {
        At { parent: Some(self), segment: Segment::Index(i) }
    }

    pub fn invalid(&self, message: impl Into<String>) -> Error {
        Error::invalid(self.to_string(), message)
    }

    fn is_empty(&self) -> bool {
        self.parent.is_none() && matches!(self.segment, Segment::Name(""))
    }
}

impl fmt::Display for At<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parent = self.parent.filter(|p| !p.is_empty());
        if let Some(p) = parent {
            p.fmt(f)?;
        }
        match self.segment {
            Segment::Name(name) if parent.is_some() => write!(f, ".{}", shortened(name, MAX_NAME_SHOWN)),
            Segment::Name(name) => f.write_str(&shortened(name, MAX_NAME_SHOWN)),
            Segment::Index(i) => write!(f, "[{i}]"),
        }
    }
}

/// "must be {wanted} (got {got})": the one shape of a wrong value's message, from the schema
/// and the checks alike. After a closing parenthesis, ", got" reads better.
pub(crate) fn must_be(wanted: &str, got: impl fmt::Display) -> String {
    if wanted.ends_with(')') {
        format!("must be {wanted}, got {got}")
    } else {
        format!("must be {wanted} (got {got})")
    }
}

pub(crate) fn whole_between(lo: u32, hi: u32) -> String {
    format!("a whole number between {lo} and {hi}")
}

pub(crate) fn check_int(at: &At, v: u32, lo: u32, hi: u32) -> Result<()> {
    if v < lo || v > hi {
        return Err(at.invalid(must_be(&whole_between(lo, hi), v)));
    }
    Ok(())
}

pub(crate) fn check_finite(at: &At, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(at.invalid(must_be("a finite number", shown_number(v))));
    }
    Ok(())
}

pub(crate) fn check_range(at: &At, v: f64, lo: f64, hi: f64) -> Result<()> {
    check_finite(at, v)?;
    if v < lo || v > hi {
        return Err(at.invalid(must_be(&format!("a number between {lo} and {hi}"), shown_number(v))));
    }
    Ok(())
}

/// Each component of `v` within [lo, hi].
pub(crate) fn check_each<const N: usize>(at: &At, v: [f64; N], lo: f64, hi: f64) -> Result<()> {
    for (i, c) in v.iter().enumerate() {
        check_range(&at.index(i), *c, lo, hi)?;
    }
    Ok(())
}

/// A linear RGB colour: each component in [0, MAX_LEVEL].
pub(crate) fn check_colour(at: &At, c: [f64; 3]) -> Result<()> {
    check_each(at, c, 0.0, MAX_LEVEL)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_print_like_the_json_they_name() {
        let root = At::root("");
        let lights = root.field("lights");
        let second = lights.index(2);
        assert_eq!(second.field("direction").to_string(), "lights[2].direction");
        assert_eq!(root.field("size").to_string(), "size");
        let texture = At::root("texture");
        let paint = texture.field("paint");
        assert_eq!(paint.field("width").to_string(), "texture.paint.width");
        let long = "x".repeat(10_000_000);
        assert_eq!(root.field(&long).to_string(), format!("{}…", "x".repeat(MAX_NAME_SHOWN)));
        let e = check_range(&root.field("shininess"), 1e300, 0.0, 1e6).unwrap_err().to_string();
        assert_eq!(e, "shininess: must be a number between 0 and 1000000 (got 1e300)");
    }
}
