//! The one place where errors cross into Python: the exception hierarchy and the conversion of
//! every core error (and of any panic) into it.
//!
//! ```text
//! RnnikError(Exception)
//! ├── InputError(RnnikError, ValueError)     bad shapes, NaN, values out of range
//! ├── SettingsError(RnnikError, ValueError)  solver settings, unknown integrator
//! └── ModelError(RnnikError, ValueError)     robot descriptions
//!     └── UrdfError(ModelError)              a URDF that cannot be loaded
//! ```
//! A result too large for the memory available raises Python's own `MemoryError`, naming the
//! buffer and its size in bytes.
//! The classes are made at module import with `type(...)`, since `create_exception!` takes one
//! base and `InputError` needs two (callers catching `ValueError` keep working).

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyException, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

use rnnik_core::{Error, InputError, ModelError, SettingsError};

/// The Python exception classes, made once per process at module import.
struct Classes {
    rnnik: Py<PyType>,
    input: Py<PyType>,
    settings: Py<PyType>,
    model: Py<PyType>,
    urdf: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

fn make_class<'py>(py: Python<'py>, name: &str, bases: &[Bound<'py, PyType>], doc: &str) -> PyResult<Py<PyType>> {
    let namespace = PyDict::new(py);
    namespace.set_item("__module__", "rnnik")?;
    namespace.set_item("__doc__", doc)?;
    let bases = PyTuple::new(py, bases)?;
    let class = py.get_type::<PyType>().call1((name, bases, namespace))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

/// Creates the exception classes and adds them to `module`.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    let classes = CLASSES.get_or_try_init(py, || -> PyResult<Classes> {
        let value_error = py.get_type::<PyValueError>();
        let rnnik = make_class(py, "RnnikError", &[py.get_type::<PyException>()], "Root of every error rnnik raises.")?;
        let root = rnnik.bind(py).clone();
        let input = make_class(
            py,
            "InputError",
            &[root.clone(), value_error.clone()],
            "Bad input data: a wrong shape, a NaN or infinite value, a value outside its range or limits.",
        )?;
        let settings = make_class(
            py,
            "SettingsError",
            &[root.clone(), value_error.clone()],
            "Invalid solver settings (a non-positive gain or tolerance, an unknown integrator...).",
        )?;
        let model = make_class(
            py,
            "ModelError",
            &[root.clone(), value_error],
            "An invalid robot description or change to one (limits, geometry, link radius).",
        )?;
        let urdf = make_class(
            py,
            "UrdfError",
            &[model.bind(py).clone()],
            "A URDF that cannot be loaded: malformed text, an unreadable file, an unknown link, an unsupported joint.",
        )?;
        Ok(Classes { rnnik, input, settings, model, urdf })
    })?;
    module.add("RnnikError", classes.rnnik.bind(py))?;
    module.add("InputError", classes.input.bind(py))?;
    module.add("SettingsError", classes.settings.bind(py))?;
    module.add("ModelError", classes.model.bind(py))?;
    module.add("UrdfError", classes.urdf.bind(py))?;
    Ok(())
}

/// Which exception class an error becomes.
#[derive(Clone, Copy)]
enum Kind {
    Rnnik,
    Input,
    Settings,
    Model,
    Urdf,
}

fn raise(kind: Kind, message: String) -> PyErr {
    Python::attach(|py| match CLASSES.get(py) {
        Some(classes) => {
            let class = match kind {
                Kind::Rnnik => &classes.rnnik,
                Kind::Input => &classes.input,
                Kind::Settings => &classes.settings,
                Kind::Model => &classes.model,
                Kind::Urdf => &classes.urdf,
            };
            PyErr::from_type(class.bind(py).clone(), message)
        }
        // Only reachable if the module failed to initialise; keep the documented base classes.
        None => match kind {
            Kind::Rnnik => PyRuntimeError::new_err(message),
            _ => PyValueError::new_err(message),
        },
    })
}

/// A problem with an argument that the binding finds before the core sees the data.
#[derive(Debug)]
pub(crate) enum ArgumentError {
    /// The array has the wrong number of dimensions or sizes.
    Shape { name: &'static str, expected: String, got: Vec<usize> },
    /// The value is not an array of real numbers.
    NotReal { name: &'static str, reason: String },
    /// Any other invalid value (an unknown name in a pickled state, a wrong type in a list).
    Invalid { name: &'static str, reason: String },
    /// A value of the wrong Python type: `got` is its type's name. Raised as `SettingsError` for
    /// a setting, `InputError` otherwise.
    Type { name: &'static str, expected: &'static str, got: String, setting: bool },
    /// A setting outside its range, given as its Python text (an int too large for any machine
    /// integer, say).
    Setting { name: &'static str, value: String, requirement: String },
}

impl std::fmt::Display for ArgumentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArgumentError::Shape { name, expected, got } => {
                let dims: Vec<String> = got.iter().map(|d| d.to_string()).collect();
                let got = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
                write!(f, "`{name}` must have shape {expected}, got shape {got}")
            }
            ArgumentError::NotReal { name, reason } => write!(f, "`{name}` must be an array of real numbers: {reason}"),
            ArgumentError::Invalid { name, reason } => write!(f, "`{name}` is invalid: {reason}"),
            ArgumentError::Type { name, expected, got, .. } => write!(f, "`{name}` must be {expected}, got {got}"),
            ArgumentError::Setting { name, value, requirement } => {
                write!(f, "setting `{name}` = {value} is invalid: {requirement}")
            }
        }
    }
}

/// Every failure of a binding call, before it becomes a Python exception.
#[derive(Debug)]
pub(crate) enum BindingError {
    /// An error returned by rnnik-core.
    Core(Error),
    /// A model error while loading a URDF (raised as `UrdfError`).
    Urdf(ModelError),
    /// A problem with an argument found by the binding.
    Argument(ArgumentError),
    /// A panic caught at the boundary: a bug, reported instead of aborting the interpreter.
    Panic(String),
}

impl From<Error> for BindingError {
    fn from(e: Error) -> Self {
        BindingError::Core(e)
    }
}

impl From<InputError> for BindingError {
    fn from(e: InputError) -> Self {
        BindingError::Core(e.into())
    }
}

impl From<ModelError> for BindingError {
    fn from(e: ModelError) -> Self {
        BindingError::Core(e.into())
    }
}

impl From<SettingsError> for BindingError {
    fn from(e: SettingsError) -> Self {
        BindingError::Core(e.into())
    }
}

impl From<ArgumentError> for BindingError {
    fn from(e: ArgumentError) -> Self {
        BindingError::Argument(e)
    }
}

impl From<ArgumentError> for PyErr {
    fn from(e: ArgumentError) -> Self {
        BindingError::Argument(e).into()
    }
}

impl From<BindingError> for PyErr {
    fn from(e: BindingError) -> Self {
        match e {
            BindingError::Core(Error::Input(e)) => raise(Kind::Input, e.to_string()),
            BindingError::Core(Error::Timing(e)) => raise(Kind::Input, e.to_string()),
            BindingError::Core(Error::Settings(e)) => raise(Kind::Settings, e.to_string()),
            BindingError::Core(Error::Model(e)) => raise(Kind::Model, e.to_string()),
            BindingError::Core(Error::Allocation(e)) => PyMemoryError::new_err(e.to_string()),
            BindingError::Core(other) => raise(Kind::Rnnik, other.to_string()),
            BindingError::Urdf(e) => raise(Kind::Urdf, e.to_string()),
            BindingError::Argument(e @ (ArgumentError::Type { setting: true, .. } | ArgumentError::Setting { .. })) => {
                raise(Kind::Settings, e.to_string())
            }
            BindingError::Argument(e) => raise(Kind::Input, e.to_string()),
            BindingError::Panic(message) => {
                raise(Kind::Rnnik, format!("internal error in rnnik (a bug, please report it): {message}"))
            }
        }
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_string()
    }
}

/// Runs `f`, turning a panic into [`BindingError::Panic`] so that no input can abort the
/// interpreter (the core is written not to panic; this is the safety net).
pub(crate) fn guarded<T>(f: impl FnOnce() -> Result<T, BindingError>) -> Result<T, BindingError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => Err(BindingError::Panic(panic_message(payload.as_ref()))),
    }
}
