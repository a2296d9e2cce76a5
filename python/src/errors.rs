//! The crate's errors as Python exceptions (the classes live in `forceflow/_errors.py`, one
//! hierarchy under `ForceflowError`), and a guard that keeps Rust panics out of Python.

use forceflow::Error;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// The Python exception class `name` of `forceflow._errors`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    Ok(py
        .import("forceflow._errors")?
        .getattr(name)?
        .cast_into::<PyType>()?)
}

/// A `forceflow._errors` exception of class `name` with `message`.
pub fn raise(name: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match class(py, name) {
        Ok(t) => PyErr::from_type(t, message),
        Err(e) => e,
    })
}

/// The exception class of a crate error: one per kind a caller may handle differently.
#[must_use]
pub fn class_of(e: &Error) -> &'static str {
    match e {
        Error::Urdf { .. } | Error::UnsupportedJoint { .. } | Error::Mjcf { .. } => "UrdfError",
        Error::Mesh { reason, .. } if *reason == "file not found" => "MeshFileNotFoundError",
        Error::Mesh { .. } => "MeshError",
        Error::Io(io) if io.kind() == std::io::ErrorKind::NotFound => "MissingFileError",
        Error::Io(_) => "FileError",
        Error::Penetration { .. } | Error::CrossesPalm { .. } | Error::PenetratesPalm { .. } => {
            "PenetrationError"
        }
        Error::TooLarge { .. } => "TooLargeError",
        Error::NumericalFailure { .. } => "NumericalError",
        _ => "InvalidInputError",
    }
}

/// A crate error as its Python exception.
pub fn to_py(e: Error) -> PyErr {
    raise(class_of(&e), e.to_string())
}

/// An invalid-input exception.
pub fn invalid(message: impl Into<String>) -> PyErr {
    raise("InvalidInputError", message)
}

/// The text of a panic's payload.
#[must_use]
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f`, turning a Rust panic into `forceflow.InternalError` (never a `PanicException`).
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(raise(
            "InternalError",
            format!("internal error in forceflow (please report): {}", panic_text(&*p)),
        )),
    }
}
