//! `rnnik.Solution` and `rnnik.Trajectory`: read-only views of the core results. Their pickles
//! and saved files are the core's own encoding (`rnnik_core::format`).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple, PyType};

use rnnik_core::tracking::{DIAGNOSTIC_FIELDS, DiagnosticValue};
use rnnik_core::{Diagnostics, Solution, Trajectory};

use crate::convert;
use crate::errors::{BindingError, guarded};

/// Emits `PySolution`'s methods: one getter per diagnostic (from the core's list) and the items
/// passed in braces.
macro_rules! solution_methods {
    ({ $($items:tt)* } $($name:ident: $ty:ty = |$d:ident| $get:expr, $unit:literal, $doc:literal;)*) => {
        #[pymethods]
        impl PySolution {
            $(
                #[doc = $doc]
                #[getter]
                fn $name(&self) -> $ty {
                    let $d: &Diagnostics = &self.inner;
                    $get
                }
            )*
            $($items)*
        }
    };
}

/// Emits `PyTrajectory`'s methods: one column per diagnostic (from the core's list), a numpy
/// array (a list for names), and the items passed in braces.
macro_rules! trajectory_methods {
    ({ $($items:tt)* } $($name:ident: $ty:ty = |$d:ident| $get:expr, $unit:literal, $doc:literal;)*) => {
        #[pymethods]
        impl PyTrajectory {
            $(
                #[doc = $doc]
                #[doc = ""]
                #[doc = "One value per waypoint: shape (N,) (a list of N for names)."]
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$ty as Column>::column(py, self.inner.waypoints.iter().map(|$d: &Diagnostics| -> $ty { $get }))
                }
            )*
            $($items)*
        }
    };
}

/// How a trajectory column of one diagnostic type reaches Python.
trait Column: DiagnosticValue {
    fn column<'py>(py: Python<'py>, values: impl Iterator<Item = Self>) -> PyResult<Bound<'py, PyAny>>;
}

impl Column for f64 {
    fn column<'py>(py: Python<'py>, values: impl Iterator<Item = Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(numpy::PyArray1::from_iter(py, values).into_any())
    }
}

impl Column for bool {
    fn column<'py>(py: Python<'py>, values: impl Iterator<Item = Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(numpy::PyArray1::from_iter(py, values).into_any())
    }
}

impl Column for usize {
    // int64, numpy's default integer: counts stay far below 2^63.
    fn column<'py>(py: Python<'py>, values: impl Iterator<Item = Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(numpy::PyArray1::from_iter(py, values.map(|v| v as i64)).into_any())
    }
}

impl Column for &'static str {
    fn column<'py>(py: Python<'py>, values: impl Iterator<Item = Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pyo3::types::PyList::new(py, values)?.into_any())
    }
}

/// `rnnik.DIAGNOSTIC_FIELDS`: `(name, kind, unit, doc)` for every diagnostic, the getters' and
/// columns' order.
pub(crate) fn diagnostic_fields(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    let rows = DIAGNOSTIC_FIELDS.iter().map(|f| (f.name, f.kind.as_str(), f.unit, f.doc));
    PyTuple::new(py, rows)
}

/// The outcome of one waypoint solve: joint values and the evidence for them.
///
/// Only `status == "converged"` is success: residual <= tol, position error <= position_tol (and
/// orientation error <= orientation_tol for a pose target) and every constraint held. Distances
/// in m, angles in rad, times in s, world frame. Picklable.
#[pyclass(frozen, module = "rnnik", name = "Solution")]
pub(crate) struct PySolution {
    pub(crate) inner: Solution,
}

rnnik_core::with_diagnostic_fields!(solution_methods {
    /// Joint values, shape (dof,), rad or m.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.q.as_slice())
    }

    /// Tool position reached, shape (3,), m, world frame.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.position().coords.as_slice())
    }

    /// Tool pose reached, shape (4, 4), a homogeneous transform in the world frame.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        crate::targets::pose_array(py, &self.inner.pose)
    }

    /// Constraint multipliers y >= 0, shape (m,), one per pair (`Solver.pairs` order).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.multipliers.as_slice())
    }

    /// Signed clearance of each pair, shape (m,), m (`Solver.pairs` order).
    #[getter]
    fn clearances<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.clearances.as_slice())
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Solution(status='{}', position_error={:.3e} m, orientation_error={:.3e} rad, min_clearance={:.6} m, residual={:.3e}, steps={}, rhs_evals={}, attempts={}, solve_time={:.1} us)",
            s.status.as_str(),
            s.position_error,
            s.orientation_error,
            s.min_clearance,
            s.residual,
            s.stats.steps,
            s.stats.rhs_evals,
            s.attempts,
            s.solve_time * 1e6
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let bytes = PyBytes::new(py, &slf.get().inner.to_bytes());
        Ok((slf.get_type().getattr("_from_bytes")?, PyTuple::new(py, [bytes])?))
    }

    /// Rebuilds a solution from its encoding (for pickle).
    #[classmethod]
    #[pyo3(signature = (data))]
    fn _from_bytes(_cls: &Bound<'_, PyType>, data: &[u8]) -> PyResult<Self> {
        let inner = Solution::from_bytes(data).map_err(BindingError::from)?;
        Ok(Self { inner })
    }
});

/// A tracked path: row k holds the solution at waypoint k, reached at time (k + 1) dt.
///
/// Distances in m, angles in rad, times in s, world frame. Picklable.
#[pyclass(frozen, module = "rnnik", name = "Trajectory")]
pub(crate) struct PyTrajectory {
    pub(crate) inner: Trajectory,
}

rnnik_core::with_diagnostic_fields!(trajectory_methods {
    /// Joint values, shape (N, dof), rad or m.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.q)
    }

    /// How many motions the swept check did not certify clear (int).
    #[getter]
    fn swept_unclear(&self) -> usize {
        self.inner.swept_summary().0
    }

    /// Constraint multipliers, shape (N, m).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.multipliers)
    }

    /// Signed clearance of every pair, shape (N, m), m (`Solver.pairs` order).
    #[getter]
    fn clearances<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.clearances)
    }

    /// Time between waypoints given to `track` (float, s), or None without one.
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.inner.dt
    }

    /// Time at which each waypoint is reached, (k + 1) dt, shape (N,), s; None when tracked
    /// without dt.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        let dt = self.inner.dt?;
        let times: Vec<f64> = (0..self.inner.len()).map(|k| (k + 1) as f64 * dt).collect();
        Some(numpy::PyArray1::from_vec(py, times))
    }

    /// How many waypoints converged (int).
    #[getter]
    fn converged_count(&self) -> usize {
        self.inner.converged_count()
    }

    /// Whether every waypoint converged (bool).
    #[getter]
    fn all_converged(&self) -> bool {
        self.inner.all_converged()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        let t = &self.inner;
        format!(
            "Trajectory(waypoints={}, converged={}, max_position_error={:.3e} m, max_orientation_error={:.3e} rad, min_clearance={:.6} m)",
            t.len(),
            t.converged_count(),
            t.max_position_error(),
            t.max_orientation_error(),
            t.min_clearance()
        )
    }

    /// The path `q` (row 0 first; the track's start is not part of it) timed time-optimally
    /// under per-joint velocity and acceleration limits (TOPP-RA), starting and ending at rest:
    /// a C2 cubic spline through the rows over their joint-space arc length, on a grid of
    /// max(1000, 4 N) points with every waypoint on it. At the waypoints the limits hold to
    /// 1e-6 relative; between them, to the grid's discretisation error (about 1e-3).
    ///
    /// Args:
    ///     velocity_limits (array_like | None): shape (dof,), rad/s or m/s, each > 0 (inf for
    ///         none); None: `robot.velocity_limits` (then `robot` is needed).
    ///     acceleration_limits (array_like | None): shape (dof,), rad/s^2 or m/s^2, each > 0 (inf
    ///         for none); None: `robot.acceleration_limits`, when the robot has a finite one.
    ///     robot (Robot | None): the arm tracked, for its velocity and acceleration limits and
    ///         joint names (else the joints are `joint_1`, ...).
    ///
    /// Returns:
    ///     TimedTrajectory: times, positions, velocities and accelerations per waypoint.
    ///
    /// Raises:
    ///     InputError: a missing or wrong-shaped limit, a limit not > 0, a path of fewer than 2
    ///         distinct configurations, or a robot of another dof.
    #[pyo3(signature = (velocity_limits=None, acceleration_limits=None, robot=None))]
    fn retime(
        &self,
        py: Python<'_>,
        velocity_limits: Option<&Bound<'_, PyAny>>,
        acceleration_limits: Option<&Bound<'_, PyAny>>,
        robot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::timing::PyTimedTrajectory> {
        crate::timing::retime_trajectory(py, &self.inner, velocity_limits, acceleration_limits, robot)
    }

    /// Writes the trajectory to a file in rnnik's own binary format (exact: every float bit for
    /// bit), to be read back with `Trajectory.load`.
    ///
    /// Args:
    ///     path (str | os.PathLike): the file to write.
    ///
    /// Raises:
    ///     InputError: the file cannot be written.
    #[pyo3(signature = (path))]
    fn save(&self, path: PathBuf) -> PyResult<()> {
        Ok(guarded(|| self.inner.save(&path).map_err(BindingError::from))?)
    }

    /// Reads a trajectory written by `Trajectory.save`.
    ///
    /// Args:
    ///     path (str | os.PathLike): the file.
    ///
    /// Returns:
    ///     Trajectory: the trajectory saved.
    ///
    /// Raises:
    ///     InputError: the file cannot be read or does not hold a trajectory.
    #[classmethod]
    #[pyo3(signature = (path))]
    fn load(_cls: &Bound<'_, PyType>, path: PathBuf) -> PyResult<Self> {
        let inner = guarded(|| Trajectory::load(&path).map_err(BindingError::from))?;
        Ok(Self { inner })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let bytes = PyBytes::new(py, &slf.get().inner.to_bytes());
        Ok((slf.get_type().getattr("_from_bytes")?, PyTuple::new(py, [bytes])?))
    }

    /// Rebuilds a trajectory from its encoding (for pickle).
    #[classmethod]
    #[pyo3(signature = (data))]
    fn _from_bytes(_cls: &Bound<'_, PyType>, data: &[u8]) -> PyResult<Self> {
        let inner = Trajectory::from_bytes(data).map_err(BindingError::from)?;
        Ok(Self { inner })
    }
});
