//! `rnnik.Sphere`: a sphere obstacle.

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use rnnik_core::{InputError, Sphere};

use crate::convert;
use crate::errors::BindingError;

/// A sphere obstacle: centre in the base frame (m) and radius (m).
///
/// Args:
///     center (array_like): centre, shape (3,), m, base frame.
///     radius (float): radius, m, finite and >= 0.
///
/// Raises:
///     InputError: the centre is not 3 finite values or the radius is negative or not finite.
#[pyclass(frozen, module = "rnnik", name = "Sphere")]
pub(crate) struct PySphere {
    pub(crate) inner: Sphere,
}

/// `Sphere(center=(x, y, z), radius=r)`, with the shortest decimals that round-trip.
pub(crate) fn sphere_repr(s: &Sphere) -> String {
    let c = &s.center;
    format!("Sphere(center=({:?}, {:?}, {:?}), radius={:?})", c.x, c.y, c.z, s.radius)
}

#[pymethods]
impl PySphere {
    #[new]
    #[pyo3(signature = (center, radius))]
    fn new(center: &Bound<'_, PyAny>, radius: f64) -> PyResult<Self> {
        let center = convert::point(center, "center")?;
        if !(radius.is_finite() && radius >= 0.0) {
            let e =
                InputError::OutOfRange { name: "radius", value: radius, requirement: "must be finite and >= 0 (m)" };
            return Err(BindingError::from(e).into());
        }
        Ok(Self { inner: Sphere { center, radius } })
    }

    /// Centre, shape (3,), m, base frame.
    #[getter]
    fn center<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.center.coords.as_slice())
    }

    /// Radius (float), m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PySphere>() {
            Ok(other) => self.inner == other.get().inner,
            Err(_) => false,
        }
    }

    fn __hash__(&self) -> u64 {
        // Equal spheres have equal bits, except 0.0 and -0.0, which are folded together.
        let c = &self.inner.center;
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in [c.x, c.y, c.z, self.inner.radius] {
            let bits = if v == 0.0 { 0 } else { v.to_bits() };
            h = (h ^ bits).wrapping_mul(0x0100_0000_01b3);
        }
        h
    }

    fn __repr__(&self) -> String {
        sphere_repr(&self.inner)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = &slf.get().inner;
        let center = PyTuple::new(py, [s.center.x, s.center.y, s.center.z])?;
        let args = PyTuple::new(py, [center.into_any(), s.radius.into_pyobject(py)?.into_any()])?;
        Ok((slf.get_type().into_any(), args))
    }
}
