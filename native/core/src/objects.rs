//! "Objects are objects": serde reads a struct from an array too, field by field in order
//! (`[2.0, 1, 0.5]` as a material), which a recipe refuses. A parsed value is walked as it
//! would be written, beside the JSON it was read from; wherever it would be written as an
//! object, the JSON must hold one. Nothing is written or allocated on the way, so a painting
//! of 100,000 shapes is checked in one pass.

use std::fmt;

use serde::ser::{self, Serialize};
use serde_json::Value;

use crate::error::Error;
use crate::validate::At;

/// Check that `parsed`, read from `given`, was read from objects wherever it is one; `root`
/// names the whole document in errors.
pub(crate) fn check<T: Serialize>(parsed: &T, given: &Value, root: &str) -> crate::error::Result<()> {
    parsed.serialize(Walk { given, at: &At::root("") }).map_err(|e| match e {
        NotAnObject::At(at, got) => {
            Error::invalid(if at.is_empty() { root.to_string() } else { at }, format!("must be an object ({got})"))
        }
        NotAnObject::Unwritable(message) => Error::invalid(root, message),
    })
}

/// Where `given` should have been an object (the field's path and what it was instead), or a
/// value that cannot be written at all.
#[derive(Debug)]
enum NotAnObject {
    At(String, &'static str),
    Unwritable(String),
}

impl fmt::Display for NotAnObject {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NotAnObject::At(at, got) => write!(f, "{at}: must be an object ({got})"),
            NotAnObject::Unwritable(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for NotAnObject {}

impl ser::Error for NotAnObject {
    fn custom<M: fmt::Display>(message: M) -> Self {
        NotAnObject::Unwritable(message.to_string())
    }
}

/// The walk at one value: the JSON it was read from and its path.
#[derive(Clone, Copy)]
struct Walk<'a> {
    given: &'a Value,
    at: &'a At<'a>,
}

impl<'a> Walk<'a> {
    /// `given` as the object a struct or map is written as.
    fn object(self) -> Result<Fields<'a>, NotAnObject> {
        match self.given {
            Value::Object(_) => Ok(Fields(self)),
            other => {
                Err(NotAnObject::At(self.at.to_string(), if other.is_array() { "an array" } else { "not an object" }))
            }
        }
    }

    /// The inner value of an externally tagged tuple or struct variant, written as
    /// `{variant: inner}`. (No recipe type has one; were one added, errors inside it would
    /// name the enum's own field, as a path here cannot outlive the walk that makes it.)
    fn variant(self, variant: &'static str) -> Result<Walk<'a>, NotAnObject> {
        self.object()?;
        Ok(Walk { given: self.given.get(variant).unwrap_or(&Value::Null), at: self.at })
    }
}

/// Walk `value`, field `key` of the object at `walk`, if the JSON has that key (a field left
/// to its default was read from nothing).
fn field<T: Serialize + ?Sized>(walk: Walk<'_>, key: &str, value: &T) -> Result<(), NotAnObject> {
    match walk.given.get(key) {
        Some(given) => value.serialize(Walk { given, at: &walk.at.field(key) }),
        None => Ok(()),
    }
}

/// The fields of an object being walked.
struct Fields<'a>(Walk<'a>);

/// The elements of an array being walked, and the next one's index.
struct Elements<'a>(Walk<'a>, usize);

impl Elements<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotAnObject> {
        let i = self.1;
        self.1 += 1;
        match self.0.given.get(i) {
            Some(given) => value.serialize(Walk { given, at: &self.0.at.index(i) }),
            None => Ok(()),
        }
    }
}

/// A map's entries: the last key written, as text, for its value's look-up.
struct Entries<'a>(Walk<'a>, Option<String>);

impl<'a> ser::Serializer for Walk<'a> {
    type Ok = ();
    type Error = NotAnObject;
    type SerializeSeq = Elements<'a>;
    type SerializeTuple = Elements<'a>;
    type SerializeTupleStruct = Elements<'a>;
    type SerializeTupleVariant = Elements<'a>;
    type SerializeMap = Entries<'a>;
    type SerializeStruct = Fields<'a>;
    type SerializeStructVariant = Fields<'a>;

    fn serialize_bool(self, _: bool) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_f32(self, _: f32) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_f64(self, _: f64) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_char(self, _: char) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), NotAnObject> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), NotAnObject> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Result<(), NotAnObject> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), NotAnObject> {
        // Written as `{variant: value}`.
        field(self.object()?.0, variant, value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Elements<'a>, NotAnObject> {
        Ok(Elements(self, 0))
    }
    fn serialize_tuple(self, _: usize) -> Result<Elements<'a>, NotAnObject> {
        Ok(Elements(self, 0))
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Elements<'a>, NotAnObject> {
        Ok(Elements(self, 0))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Elements<'a>, NotAnObject> {
        Ok(Elements(self.variant(variant)?, 0))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Entries<'a>, NotAnObject> {
        Ok(Entries(self.object()?.0, None))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Fields<'a>, NotAnObject> {
        self.object()
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Fields<'a>, NotAnObject> {
        self.variant(variant)?.object()
    }
}

/// The walk's sequences of any kind: each element walked, nothing at the end.
macro_rules! walk_elements {
    ($($trait:ident::$method:ident),*) => {$(
        impl ser::$trait for Elements<'_> {
            type Ok = ();
            type Error = NotAnObject;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotAnObject> {
                self.element(value)
            }
            fn end(self) -> Result<(), NotAnObject> {
                Ok(())
            }
        }
    )*};
}

walk_elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

/// The walk's structs, plain or a variant's: each field walked, nothing at the end.
macro_rules! walk_fields {
    ($($trait:ident),*) => {$(
        impl ser::$trait for Fields<'_> {
            type Ok = ();
            type Error = NotAnObject;
            fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> Result<(), NotAnObject> {
                field(self.0, key, value)
            }
            fn end(self) -> Result<(), NotAnObject> {
                Ok(())
            }
        }
    )*};
}

walk_fields!(SerializeStruct, SerializeStructVariant);

impl ser::SerializeMap for Entries<'_> {
    type Ok = ();
    type Error = NotAnObject;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), NotAnObject> {
        // serde_json writes only text keys (and numbers as text); others name no field.
        self.1 = serde_json::to_value(key).ok().map(|key| match key {
            Value::String(text) => text,
            other => other.to_string(),
        });
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotAnObject> {
        match self.1.take() {
            Some(key) => field(self.0, &key, value),
            None => Ok(()),
        }
    }
    fn end(self) -> Result<(), NotAnObject> {
        Ok(())
    }
}
