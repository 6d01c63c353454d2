//! A Python document as a JSON value, every value checked as it is converted: the reader
//! for whatever the serde fast path (`deserializer`) leaves, whose errors name the field.

use std::path::PathBuf;

use matcap_core::{At, Error};
use numpy::PyUntypedArray;
use pyo3::prelude::*;
use pyo3::types::{
    PyBool, PyByteArray, PyBytes, PyDict, PyFloat, PyFrozenSet, PyInt, PyList, PyMapping, PyMemoryView, PySequence,
    PySet, PyString, PyTuple,
};
use serde_json::Value;

use super::{MAX_DEPTH, MAX_DOCUMENT_VALUES};
use crate::errors::to_py;

/// A Python recipe or painting (any Mapping of plain values: numbers, numpy scalars and
/// arrays, text, os.PathLike, lists, tuples) as a JSON value, with errors that name the
/// field as the core does. Text JSON cannot hold (a file name that is not UTF-8, decoded by
/// Python with surrogate escapes) is kept aside in `os_paths` for the core's `set_path`.
pub(super) struct ToJson<'py> {
    /// What the whole document is called in errors: "recipe" or "painting".
    root: &'static str,
    /// `numpy.generic`, the type of numpy's scalars.
    numpy_scalar: Bound<'py, PyAny>,
    /// The containers being converted, by address: meeting one again is a cycle.
    open: Vec<usize>,
    pub(super) os_paths: Vec<(String, PathBuf)>,
    /// Values converted so far, within `MAX_DOCUMENT_VALUES`.
    values: usize,
}

/// A container met by `ToJson`: a mapping's items, or a sequence (iterated in place).
enum Container<'py> {
    Object(Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>),
    Array,
}

impl<'py> ToJson<'py> {
    pub(super) fn new(py: Python<'py>, root: &'static str) -> PyResult<Self> {
        let numpy_scalar = py.import("numpy")?.getattr("generic")?;
        Ok(ToJson { root, numpy_scalar, open: Vec::new(), os_paths: Vec::new(), values: 0 })
    }

    fn invalid(&self, at: &At<'_>, message: impl Into<String>) -> PyErr {
        let field = at.to_string();
        to_py(Error::invalid(if field.is_empty() { self.root } else { &field }, message))
    }

    /// The common types first (exact checks), the abstract ones (numpy, os.PathLike, any
    /// Mapping or Sequence) after: a recipe of 100,000 shapes converts at memory speed.
    pub(super) fn value(&mut self, obj: &Bound<'py, PyAny>, at: &At<'_>) -> PyResult<Value> {
        let py = obj.py();
        self.count(1, at)?;
        // A painting's values are mostly floats in lists: those by exact type first.
        if let Ok(float) = obj.cast_exact::<PyFloat>() {
            return self.number(float.value(), at);
        }
        if obj.is_none() {
            return Ok(Value::Null);
        }
        if obj.is_instance_of::<PyBool>() {
            return Ok(Value::Bool(obj.extract()?));
        }
        if obj.is_instance_of::<PyFloat>() {
            return self.number(obj.extract()?, at);
        }
        if obj.is_instance_of::<PyInt>() {
            // Past i64, as the float it is close to: the field's own check then says what
            // is allowed (`size: must be a whole number between 1 and 8192 (got 1e30)`).
            return match (obj.extract::<i64>(), obj.extract::<f64>()) {
                (Ok(v), _) => Ok(Value::from(v)),
                (_, Ok(v)) => self.number(v, at),
                _ => {
                    Err(self.invalid(at, format!("must be a number (got an integer of {} digits)", obj.str()?.len()?)))
                }
            };
        }
        if let Ok(text) = obj.cast::<PyString>() {
            return self.text(text, at);
        }
        let container = if let Ok(dict) = obj.cast::<PyDict>() {
            Container::Object(dict.iter().collect())
        } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
            Container::Array
        } else if obj.is_instance_of::<PyUntypedArray>() || obj.is_instance(&self.numpy_scalar)? {
            // numpy scalars and arrays of numbers as the Python values they hold (a 0-d array:
            // its scalar). Only numbers: an object array may hold anything, itself included.
            let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
            if !"biuf".contains(kind.as_str()) {
                let dtype = obj.getattr("dtype")?.str()?.to_string();
                return Err(self.invalid(at, format!("numpy values must be numbers or booleans (got dtype {dtype})")));
            }
            return self.value(&obj.call_method0("tolist")?, at);
        } else if obj.is_instance_of::<PyBytes>()
            || obj.is_instance_of::<PyByteArray>()
            || obj.is_instance_of::<PyMemoryView>()
        {
            return Err(self.invalid(at, "bytes are not text: give a str"));
        } else if obj.hasattr("__fspath__")? {
            // A bytes path (os.fspath may return one) as Python decodes file names.
            let os = py.import("os")?;
            let name = os.call_method1("fsdecode", (os.call_method1("fspath", (obj,))?,))?;
            return self.text(name.cast::<PyString>()?, at);
        } else if obj.is_instance_of::<PySet>() || obj.is_instance_of::<PyFrozenSet>() {
            return Err(self.invalid(at, "a set has no order: give a list"));
        } else if let Ok(mapping) = obj.cast::<PyMapping>() {
            Container::Object(mapping.items()?.iter().map(|item| item.extract()).collect::<PyResult<_>>()?)
        } else if obj.cast::<PySequence>().is_ok() {
            Container::Array
        } else if obj.hasattr("__index__")? {
            return self.value(&py.import("operator")?.call_method1("index", (obj,))?, at);
        } else if obj.hasattr("__float__")? {
            return self.number(obj.call_method0("__float__")?.extract()?, at);
        } else {
            return Err(self.invalid(at, format!("unsupported value of type {}", obj.get_type().name()?)));
        };
        let address = obj.as_ptr() as usize;
        if self.open.contains(&address) {
            return Err(self.invalid(at, "contains itself"));
        }
        if self.open.len() >= MAX_DEPTH {
            return Err(self.invalid(at, format!("nested more than {MAX_DEPTH} levels deep")));
        }
        self.open.push(address);
        let converted = match container {
            Container::Object(items) => self.object(items, at),
            Container::Array => self.array(obj, at),
        };
        self.open.pop();
        converted
    }

    /// Takes `n` more values from the document's budget, or refuses them.
    fn count(&mut self, n: usize, at: &At<'_>) -> PyResult<()> {
        self.values = self.values.saturating_add(n);
        if self.values > MAX_DOCUMENT_VALUES {
            let what = if n > 1 { format!("has {n} items: ") } else { String::new() };
            return Err(self.invalid(
                at,
                format!(
                    "{what}the {} holds more than {MAX_DOCUMENT_VALUES} values in all, more than any needs",
                    self.root
                ),
            ));
        }
        Ok(())
    }

    fn number(&self, v: f64, at: &At<'_>) -> PyResult<Value> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| self.invalid(at, format!("must be a finite number (got {v})")))
    }

    fn text(&mut self, text: &Bound<'_, PyString>, at: &At<'_>) -> PyResult<Value> {
        if let Ok(utf8) = text.to_str() {
            return Ok(Value::String(utf8.to_owned()));
        }
        // Not UTF-8: a file name decoded with surrogate escapes becomes its OS path; other
        // lone surrogates name no file.
        let os_path: PathBuf = text.extract().map_err(|_| self.invalid(at, "is not valid text (a lone surrogate)"))?;
        let shown = os_path.to_string_lossy().into_owned();
        self.os_paths.push((at.to_string(), os_path));
        Ok(Value::String(shown))
    }

    fn object(&mut self, items: Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>, at: &At<'_>) -> PyResult<Value> {
        let mut map = serde_json::Map::new();
        for (key, value) in items {
            let Some(key) = key.cast::<PyString>().ok().and_then(|k| k.to_str().ok()).map(str::to_owned) else {
                return Err(self.invalid(at, format!("keys must be text (got {key:?})")));
            };
            let converted = self.value(&value, &at.field(&key))?;
            map.insert(key, converted);
        }
        Ok(Value::Object(map))
    }

    fn array(&mut self, sequence: &Bound<'py, PyAny>, at: &At<'_>) -> PyResult<Value> {
        // Its length checked against what is left before any room is made for its items (each
        // item counts again as it is read).
        let len = sequence.len().unwrap_or_default();
        self.count(len, at)?;
        self.values -= len;
        let mut items = Vec::with_capacity(len);
        // A list read by index, not through Python's iterator protocol.
        if let Ok(list) = sequence.cast_exact::<PyList>() {
            for (i, item) in list.iter().enumerate() {
                items.push(self.value(&item, &at.index(i))?);
            }
            return Ok(Value::Array(items));
        }
        for (i, item) in sequence.try_iter()?.enumerate() {
            items.push(self.value(&item?, &at.index(i))?);
        }
        Ok(Value::Array(items))
    }
}
