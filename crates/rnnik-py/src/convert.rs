//! numpy <-> Rust conversions: every array that crosses the boundary goes through here.
//!
//! Inputs may be float64 arrays (the fast path, no copy through Python), other real-valued
//! arrays or nested lists (converted with `numpy.asarray`). Each check names the argument, so a
//! user reads `q0 has length 6, expected 7` rather than a numpy traceback.

use nalgebra::Point3;
use numpy::ndarray::{Array, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyAny;

use crate::errors::{ArgumentError, BindingError};
use rnnik_core::InputError;

/// A float64 array read from Python: its values in C (row-major) order and its shape.
pub(crate) struct Floats {
    pub(crate) values: Vec<f64>,
    pub(crate) shape: Vec<usize>,
}

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// Reads `obj` as a float64 array of finite values; `name` labels the errors. Booleans read as
/// 0 and 1.
pub(crate) fn floats(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Floats> {
    finite(any_floats(obj, name)?, name)
}

/// Reads `obj` as [`floats`] does, but refuses booleans: for a rotation (a quaternion, a matrix,
/// a pose), where `[True, False, False, False]` is a mistake rather than the identity.
pub(crate) fn rotation_floats(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Floats> {
    finite(read_any(obj, name, false)?, name)
}

/// A vector of exactly `len` finite values, booleans refused (see [`rotation_floats`]).
pub(crate) fn rotation_vector(obj: &Bound<'_, PyAny>, name: &'static str, len: usize) -> PyResult<Vec<f64>> {
    sized(rotation_floats(obj, name)?, name, len)
}

fn finite(floats: Floats, name: &'static str) -> PyResult<Floats> {
    if let Some(index) = floats.values.iter().position(|v| !v.is_finite()) {
        return Err(BindingError::from(InputError::NonFinite { name, index, value: floats.values[index] }).into());
    }
    Ok(floats)
}

/// Reads `obj` as a float64 array, NaN and infinities included (for settings, whose own check
/// names them).
pub(crate) fn any_floats(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Floats> {
    read_any(obj, name, true)
}

fn read_any(obj: &Bound<'_, PyAny>, name: &'static str, booleans: bool) -> PyResult<Floats> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return read(array, name);
    }
    let py = obj.py();
    let asarray = ASARRAY.import(py, "numpy", "asarray")?;
    let not_numbers =
        |reason: String| -> PyErr { BindingError::Argument(ArgumentError::NotReal { name, reason }).into() };
    let array = asarray.call1((obj,)).map_err(|e| not_numbers(e.to_string()))?;
    let untyped =
        array.cast::<PyUntypedArray>().map_err(|_| not_numbers("numpy.asarray did not return an array".into()))?;
    let kind = untyped.dtype().kind();
    // Signed and unsigned integers, floats: the real numbers (and booleans where 0 and 1 make
    // sense). Complex values, strings and objects would be truncated or fail late, so they are
    // refused here.
    if !(matches!(kind, b'i' | b'u' | b'f') || (booleans && kind == b'b')) {
        return Err(not_numbers(format!("got an array of dtype {}", untyped.dtype())));
    }
    let converted = array.call_method1("astype", ("float64",))?;
    let array = converted.cast::<PyArrayDyn<f64>>().map_err(|e| not_numbers(e.to_string()))?;
    read(array, name)
}

fn read(array: &Bound<'_, PyArrayDyn<f64>>, name: &'static str) -> PyResult<Floats> {
    let readonly = array
        .try_readonly()
        .map_err(|e| BindingError::Argument(ArgumentError::NotReal { name, reason: e.to_string() }))?;
    let shape = readonly.shape().to_vec();
    // Every caller reads the values in logical (C, row-major) order. `as_slice` also succeeds on
    // a Fortran-ordered array (it is contiguous too) and would hand over its memory column-major,
    // so the fast path is taken only for C-contiguous arrays; every other layout (Fortran order,
    // negative or zero strides, slices) is read through the strided view, which iterates in
    // logical order.
    // The copy is as large as the input, which may have taken most of the memory: allocated
    // fallibly, so that it is a `MemoryError` rather than an abort.
    let mut values = Vec::new();
    values.try_reserve_exact(readonly.len()).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot allocate {} bytes to read `{name}`",
            readonly.len() as u128 * std::mem::size_of::<f64>() as u128
        ))
    })?;
    match readonly.as_slice() {
        Ok(slice) if array.is_c_contiguous() => values.extend_from_slice(slice),
        _ => values.extend(readonly.as_array().iter().copied()),
    }
    Ok(Floats { values, shape })
}

/// A vector of exactly `len` finite values (shape `(len,)`).
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &'static str, len: usize) -> PyResult<Vec<f64>> {
    sized(floats(obj, name)?, name, len)
}

fn sized(floats: Floats, name: &'static str, len: usize) -> PyResult<Vec<f64>> {
    match floats.shape.as_slice() {
        [n] if *n == len => Ok(floats.values),
        [n] => Err(BindingError::from(InputError::SizeMismatch { name, got: *n, expected: len }).into()),
        shape => Err(ArgumentError::Shape { name, expected: format!("({len},)"), got: shape.to_vec() }.into()),
    }
}

/// A point (shape `(3,)`), base frame, m.
pub(crate) fn point(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Point3<f64>> {
    let v = vector(obj, name, 3)?;
    Ok(Point3::new(v[0], v[1], v[2]))
}

/// Points, shape `(N, 3)` (N may be 0).
pub(crate) fn points(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<Point3<f64>>> {
    let floats = floats(obj, name)?;
    match floats.shape.as_slice() {
        [rows, 3] => {
            let mut points = Vec::new();
            points.try_reserve_exact(*rows).map_err(|_| {
                pyo3::exceptions::PyMemoryError::new_err(format!(
                    "cannot allocate {} bytes to read `{name}`",
                    *rows as u128 * std::mem::size_of::<Point3<f64>>() as u128
                ))
            })?;
            points.extend(floats.values.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])));
            Ok(points)
        }
        // An empty list reads as shape (0,): no points.
        [0] => Ok(Vec::new()),
        shape => Err(ArgumentError::Shape { name, expected: "(N, 3)".into(), got: shape.to_vec() }.into()),
    }
}

/// One vector of `len` values or a stack of them: `(len,)` gives `rows = None`, `(N, len)` gives
/// `Some(N)`. The values are row-major.
pub(crate) fn vector_or_stack(
    obj: &Bound<'_, PyAny>,
    name: &'static str,
    len: usize,
) -> PyResult<(Option<usize>, Vec<f64>)> {
    let floats = floats(obj, name)?;
    match floats.shape.as_slice() {
        [n] if *n == len => Ok((None, floats.values)),
        [n] => Err(BindingError::from(InputError::SizeMismatch { name, got: *n, expected: len }).into()),
        [rows, n] if *n == len => Ok((Some(*rows), floats.values)),
        shape => {
            Err(ArgumentError::Shape { name, expected: format!("({len},) or (N, {len})"), got: shape.to_vec() }.into())
        }
    }
}

/// A float64 numpy array of `shape` from row-major `values`.
pub(crate) fn array<'py>(py: Python<'py>, shape: &[usize], values: Vec<f64>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array: ArrayD<f64> = Array::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// A 1-D float64 numpy array.
pub(crate) fn array1<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, numpy::PyArray1<f64>> {
    numpy::PyArray1::from_slice(py, values)
}

/// A 2-D float64 numpy array from an nalgebra matrix (which is column-major). The row-major copy
/// is allocated fallibly: a trajectory's per-pair matrices can be larger than the memory left.
pub(crate) fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (rows, cols) = m.shape();
    let mut values = Vec::new();
    values.try_reserve_exact(m.len()).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot allocate {} bytes for a {rows} x {cols} array",
            m.len() as u128 * std::mem::size_of::<f64>() as u128
        ))
    })?;
    values.extend((0..rows).flat_map(|i| (0..cols).map(move |j| m[(i, j)])));
    array(py, &[rows, cols], values)
}

/// The name of `obj`'s Python type, for error messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map_or_else(|_| "an object of unknown type".to_string(), |n| n.to_string())
}

/// A real-number argument: anything `float()` takes except text. `setting` picks the error class
/// (`SettingsError` or `InputError`).
pub(crate) fn real(obj: &Bound<'_, PyAny>, name: &'static str, setting: bool) -> PyResult<f64> {
    obj.extract::<f64>()
        .map_err(|_| ArgumentError::Type { name, expected: "a real number", got: type_name(obj), setting }.into())
}

/// A text argument.
pub(crate) fn text(obj: &Bound<'_, PyAny>, name: &'static str, setting: bool) -> PyResult<String> {
    obj.extract::<String>()
        .map_err(|_| ArgumentError::Type { name, expected: "a str", got: type_name(obj), setting }.into())
}

/// A count setting in `1..=max` (an int, or anything with `__index__`; a bool is refused). Ints
/// of any size are read, so `2**64` is a range error naming the setting, not an `OverflowError`.
pub(crate) fn count(obj: &Bound<'_, PyAny>, name: &'static str, max: usize) -> PyResult<usize> {
    count_from(obj, name, 1, max)
}

/// A count setting in `min..=max`, read as [`count`] reads it.
pub(crate) fn count_from(obj: &Bound<'_, PyAny>, name: &'static str, min: usize, max: usize) -> PyResult<usize> {
    let at_least = format!("must be >= {min}");
    let out_of_range = |requirement: String| -> PyErr {
        let value = obj.str().map_or_else(|_| "?".to_string(), |s| s.to_string());
        ArgumentError::Setting { name, value, requirement }.into()
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(ArgumentError::Type { name, expected: "an int", got: "bool".into(), setting: true }.into());
    }
    let value = match obj.extract::<i64>() {
        Ok(v) => i128::from(v),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => match obj.extract::<u64>() {
            Ok(v) => i128::from(v),
            Err(_) if obj.lt(0).unwrap_or(false) => return Err(out_of_range(at_least)),
            Err(_) => return Err(out_of_range(format!("must be <= {max}"))),
        },
        Err(_) => {
            return Err(ArgumentError::Type { name, expected: "an int", got: type_name(obj), setting: true }.into());
        }
    };
    if value < min as i128 {
        return Err(out_of_range(at_least));
    }
    usize::try_from(value).ok().filter(|&v| v <= max).ok_or_else(|| out_of_range(format!("must be <= {max}")))
}

/// `s` as Python's `repr` writes a str (single quotes unless the text holds one), for `__repr__`.
pub(crate) fn py_repr(s: &str) -> String {
    if s.contains('\'') && !s.contains('"') {
        format!("\"{s}\"")
    } else {
        format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
    }
}

/// A list of str as Python's `repr` writes it.
pub(crate) fn py_repr_list<S: AsRef<str>>(items: &[S]) -> String {
    let items: Vec<String> = items.iter().map(|s| py_repr(s.as_ref())).collect();
    format!("[{}]", items.join(", "))
}

/// An optional text argument (`None` reads as `None`).
pub(crate) fn optional_text(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Option<String>> {
    if obj.is_none() { Ok(None) } else { text(obj, name, false).map(Some) }
}

/// A file-system path argument: a str or an `os.PathLike`.
pub(crate) fn path(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<std::path::PathBuf> {
    obj.extract::<std::path::PathBuf>().map_err(|_| {
        ArgumentError::Type { name, expected: "a str or os.PathLike", got: type_name(obj), setting: false }.into()
    })
}

/// Readers of arguments that name the argument in the `InputError` a wrong type raises (pyo3's
/// own extraction raises a `TypeError` that does not), for `#[pyo3(from_py_with = ...)]`.
pub(crate) mod argument {
    use pyo3::prelude::*;

    pub(crate) fn path(obj: &Bound<'_, PyAny>) -> PyResult<std::path::PathBuf> {
        super::path(obj, "path")
    }
    pub(crate) fn xml(obj: &Bound<'_, PyAny>) -> PyResult<String> {
        super::text(obj, "xml", false)
    }
    pub(crate) fn tip_link(obj: &Bound<'_, PyAny>) -> PyResult<String> {
        super::text(obj, "tip_link", false)
    }
    pub(crate) fn base_link(obj: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
        super::optional_text(obj, "base_link")
    }
    pub(crate) fn link(obj: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
        super::optional_text(obj, "link")
    }
    pub(crate) fn radius(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        super::real(obj, "radius", false)
    }
}
