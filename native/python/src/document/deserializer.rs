//! A painting of plain Python values (dicts, lists, tuples, floats, ints, bools and text, as a
//! 1,000-shape painting is) read by serde straight into its Rust types, without the JSON value
//! tree `ToJson` builds and the schema then walks: that tree was most of a painting's
//! conversion. It only ever accepts what the schema accepts: anything else (another type, a
//! None, a float where a whole number goes, a struct given as a list, NaN, a depth past
//! `MAX_DEPTH`) is `Unread`, and the caller reads the value the slow way instead, whose
//! checks say what is wrong in the user's words.

use std::fmt;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::forward_to_deserialize_any;

use super::MAX_DEPTH;

/// The fast path gave up; never shown (the slow path says why).
#[derive(Debug)]
pub struct Unread;

impl fmt::Display for Unread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("left to the checked conversion")
    }
}

impl std::error::Error for Unread {}

impl de::Error for Unread {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Unread
    }
}

/// A Python value as serde input, `depth` containers down.
pub struct Plain<'a, 'py> {
    value: &'a Bound<'py, PyAny>,
    depth: usize,
}

impl<'a, 'py> Plain<'a, 'py> {
    pub fn new(value: &'a Bound<'py, PyAny>) -> Self {
        Plain { value, depth: 0 }
    }

    fn items(&self) -> Result<Items<'py>, Unread> {
        if self.depth >= MAX_DEPTH {
            return Err(Unread);
        }
        let (sequence, len) = if let Ok(list) = self.value.cast_exact::<PyList>() {
            (Sequence::List(list.clone()), list.len())
        } else if let Ok(tuple) = self.value.cast_exact::<PyTuple>() {
            (Sequence::Tuple(tuple.clone()), tuple.len())
        } else {
            return Err(Unread);
        };
        Ok(Items { sequence, len, at: 0, depth: self.depth + 1 })
    }

    fn entries(&self) -> Result<Entries<'py>, Unread> {
        let dict = self.value.cast_exact::<PyDict>().map_err(|_| Unread)?;
        if self.depth >= MAX_DEPTH {
            return Err(Unread);
        }
        // (Its items first, as `ToJson` takes them: iterating the dict in place may panic if it
        // changed, and nothing here must.)
        Ok(Entries { entries: dict.iter().collect::<Vec<_>>().into_iter(), value: None, depth: self.depth + 1 })
    }

    fn text(&self) -> Result<&'a str, Unread> {
        self.value.cast_exact::<PyString>().map_err(|_| Unread)?.to_str().map_err(|_| Unread)
    }
}

impl<'de> de::Deserializer<'de> for Plain<'_, '_> {
    type Error = Unread;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Unread> {
        let value = self.value;
        if let Ok(float) = value.cast_exact::<PyFloat>() {
            let v = float.value();
            return if v.is_finite() { visitor.visit_f64(v) } else { Err(Unread) };
        }
        if value.is_exact_instance_of::<PyBool>() {
            return visitor.visit_bool(value.is_truthy().map_err(|_| Unread)?);
        }
        if value.is_exact_instance_of::<PyInt>() {
            return visitor.visit_i64(value.extract().map_err(|_| Unread)?);
        }
        if value.is_exact_instance_of::<PyString>() {
            return visitor.visit_str(self.text()?);
        }
        if value.is_exact_instance_of::<PyDict>() {
            return self.deserialize_map(visitor);
        }
        self.deserialize_seq(visitor)
    }

    /// Only a present value: a None (which the schema refuses for most fields) is left to it.
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Unread> {
        if self.value.is_none() {
            return Err(Unread);
        }
        visitor.visit_some(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Unread> {
        let mut items = self.items()?;
        let read = visitor.visit_seq(&mut items)?;
        // (A fixed-size array reads only its own length: more items are an error.)
        if items.at < items.len {
            return Err(Unread);
        }
        Ok(read)
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value, Unread> {
        self.deserialize_seq(visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Unread> {
        visitor.visit_map(self.entries()?)
    }

    /// Only from a dict: serde would read a struct from a list by position, which the schema
    /// refuses.
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Unread> {
        self.deserialize_map(visitor)
    }

    /// A unit variant named by its text (`"linear"`, a shape's `"type"`).
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Unread> {
        visitor.visit_enum(self.text()?.into_deserializer())
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf unit
        unit_struct newtype_struct tuple_struct identifier ignored_any
    }
}

enum Sequence<'py> {
    List(Bound<'py, PyList>),
    Tuple(Bound<'py, PyTuple>),
}

/// A list's or tuple's items, read by index (with the GIL held and no Python code run, neither
/// changes).
struct Items<'py> {
    sequence: Sequence<'py>,
    len: usize,
    at: usize,
    depth: usize,
}

impl<'de> SeqAccess<'de> for Items<'_> {
    type Error = Unread;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, Unread> {
        if self.at == self.len {
            return Ok(None);
        }
        let item = match &self.sequence {
            Sequence::List(list) => list.get_item(self.at),
            Sequence::Tuple(tuple) => tuple.get_item(self.at),
        }
        .map_err(|_| Unread)?;
        self.at += 1;
        seed.deserialize(Plain { value: &item, depth: self.depth }).map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.len - self.at)
    }
}

struct Entries<'py> {
    entries: std::vec::IntoIter<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    value: Option<Bound<'py, PyAny>>,
    depth: usize,
}

impl<'de> MapAccess<'de> for Entries<'_> {
    type Error = Unread;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, Unread> {
        let Some((key, value)) = self.entries.next() else { return Ok(None) };
        // Keys are text: anything else is left to the checked conversion.
        if !key.is_exact_instance_of::<PyString>() {
            return Err(Unread);
        }
        self.value = Some(value);
        seed.deserialize(Plain { value: &key, depth: self.depth }).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Unread> {
        let value = self.value.take().ok_or(Unread)?;
        seed.deserialize(Plain { value: &value, depth: self.depth })
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.len())
    }
}
