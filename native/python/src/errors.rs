//! The exceptions `matcap_native` raises, and the one conversion of core errors into them.
//! Each error the user's input or machine causes is a `MatcapError` and also the builtin it
//! replaced (a `RecipeError` is a ValueError, a `MatcapFileNotFoundError` a FileNotFoundError),
//! so that a caller may catch the module's errors alone and older `except ValueError` still
//! holds. `InternalError` (a bug of ours, a panic caught at the boundary: `detached`) and
//! `Cancelled` (no error) are outside it.

use matcap_core::Error;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyModule, PyType};

pyo3::create_exception!(
    matcap_native,
    InternalError,
    pyo3::exceptions::PyRuntimeError,
    "A fault inside matcap_native (a bug, never the input's): the call stopped, nothing was returned or written, and the module goes on working."
);

pyo3::create_exception!(
    matcap_native,
    Cancelled,
    pyo3::exceptions::PyException,
    "The work's Job was cancelled (Job.cancel()) before it finished: nothing was returned or written."
);

/// The classes of `MatcapError`'s hierarchy, as the module exports them.
pub const NAMES: [&str; 10] = [
    "MatcapError",
    "RecipeError",
    "BackendError",
    "MatcapFileError",
    "MatcapFileNotFoundError",
    "MatcapFileExistsError",
    "MatcapIsADirectoryError",
    "MatcapNotADirectoryError",
    "MatcapPermissionError",
    "FileContentError",
];

/// Defined in Python: a class with two builtin bases, and an OSError subclass with its own
/// `__str__` and OSError's attributes together, are what only a class statement gives.
const SOURCE: &std::ffi::CStr = c"
class MatcapError(Exception):
    '''What matcap_native raises for the user's input or machine (a bad value, a file, a
    backend this machine lacks): each is also the builtin exception it would otherwise be.'''

    __module__ = 'matcap_native'


class RecipeError(MatcapError, ValueError):
    '''A value out of its domain, in a recipe, a painting or an argument: the message starts
    with the field's path (``lights[2].direction: must be non-zero``).'''

    __module__ = 'matcap_native'


class BackendError(MatcapError, RuntimeError):
    '''What was asked for cannot be had on this machine: no GPU adapter, a lost device.'''

    __module__ = 'matcap_native'


class MatcapFileError(MatcapError, OSError):
    '''A file could not be read or written: ``errno``, ``strerror`` and ``filename`` as for
    OSError; the subclass of the system's error where there is one.'''

    __module__ = 'matcap_native'


class MatcapFileNotFoundError(MatcapFileError, FileNotFoundError):
    __module__ = 'matcap_native'


class MatcapFileExistsError(MatcapFileError, FileExistsError):
    '''The file exists and the call did not ask to overwrite it.'''

    __module__ = 'matcap_native'


class MatcapIsADirectoryError(MatcapFileError, IsADirectoryError):
    __module__ = 'matcap_native'


class MatcapNotADirectoryError(MatcapFileError, NotADirectoryError):
    __module__ = 'matcap_native'


class MatcapPermissionError(MatcapFileError, PermissionError):
    __module__ = 'matcap_native'


class FileContentError(MatcapFileError):
    '''A file was read but its content is not what was asked for (damaged, too large, not an
    image or mesh): ``filename`` names it and ``strerror`` says what is wrong; ``errno`` is
    None. Printed as ``filename: strerror``: OSError's own would read [Errno None] ...'''

    __module__ = 'matcap_native'

    def __str__(self):
        return f'{self.filename}: {self.strerror}' if self.filename is not None else super().__str__()


# The builtin OSError subclass Python picks for an errno, and the module's class for it.
_BY_BUILTIN = {
    FileNotFoundError: MatcapFileNotFoundError,
    FileExistsError: MatcapFileExistsError,
    IsADirectoryError: MatcapIsADirectoryError,
    NotADirectoryError: MatcapNotADirectoryError,
    PermissionError: MatcapPermissionError,
}


def file_error_class(errno):
    '''The module's class for the system's file error ``errno``: the one of the builtin Python
    picks for it.'''
    return _BY_BUILTIN.get(type(OSError(errno, '')), MatcapFileError)
";

static MODULE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// The module `SOURCE` defines, made once.
pub fn module(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    let module = MODULE.get_or_try_init(py, || {
        PyModule::from_code(py, SOURCE, c"matcap_native_errors.py", c"matcap_native_errors").map(Bound::unbind)
    })?;
    Ok(module.bind(py))
}

/// The exception class `name` of `SOURCE`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    Ok(module(py)?.getattr(name)?.cast_into::<PyType>()?)
}

/// The exception class for the system's file error `errno` (`file_error_class`).
fn file_error_class(py: Python<'_>, errno: i32) -> PyResult<Bound<'_, PyType>> {
    Ok(module(py)?.getattr("file_error_class")?.call1((errno,))?.cast_into::<PyType>()?)
}

/// `class` raised with `args`, or the error that finding it gave.
fn raised<A>(class: PyResult<Bound<'_, PyType>>, args: A) -> PyErr
where
    A: for<'py> IntoPyObject<'py> + Send + Sync + 'static,
{
    match class {
        Ok(class) => PyErr::from_type(class, args),
        Err(e) => e,
    }
}

/// Core error → Python exception. A file error with the system's error number becomes the
/// class Python would pick for it (`file_error`); one whose content is at fault, a
/// `FileContentError` with the same `strerror` and `filename`.
pub fn to_py(e: Error) -> PyErr {
    Python::attach(|py| match e {
        Error::Invalid { .. } => raised(class(py, "RecipeError"), (e.to_string(),)),
        Error::Exists { .. } => raised(class(py, "MatcapFileExistsError"), (e.to_string(),)),
        Error::File { path, message, errno: Some(errno) } => {
            raised(file_error_class(py, errno), (errno, message, path.into_os_string()))
        }
        Error::File { path, message, errno: None } => {
            raised(class(py, "FileContentError"), (py.None(), message, path.into_os_string()))
        }
        Error::Unavailable { .. } => raised(class(py, "BackendError"), (e.to_string(),)),
        Error::Cancelled => Cancelled::new_err(e.to_string()),
    })
}

/// A panic's message, as the core's `expect`s and `assert`s word it.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

/// A panic caught at the boundary, as an ordinary exception: PyO3's own PanicException is a
/// BaseException, which `except Exception` lets through, so one fault would stop a batch or
/// a background worker for good.
pub fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    InternalError::new_err(format!(
        "internal error, please report it with the input that caused it: {}",
        panic_message(&*payload)
    ))
}

/// Run core work `f` with the GIL released, a panic in it an `InternalError`.
pub fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> matcap_core::Result<T> + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))).map_err(internal_error)?.map_err(to_py)
}
