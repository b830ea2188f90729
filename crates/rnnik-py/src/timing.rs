//! `Trajectory.retime` and `rnnik.TimedTrajectory`: a tracked path timed under velocity and
//! acceleration limits, and its export (ROS `JointTrajectory` dict and JSON, CSV).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use rnnik_core::timing::{Retimed, TimedTrajectory, TimingLimits, default_joint_names};
use rnnik_core::{InputError, Trajectory};

use crate::convert;
use crate::errors::{ArgumentError, BindingError, guarded};
use crate::robot::PyRobot;

/// A joint path with times: positions, velocities and accelerations at every waypoint, time
/// from 0 (s), starting and ending at rest. Made by `Trajectory.retime`.
///
/// Units: rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints), s.
#[pyclass(frozen, module = "rnnik", name = "TimedTrajectory")]
pub(crate) struct PyTimedTrajectory {
    pub(crate) inner: TimedTrajectory,
}

/// Reads a per-joint limit vector (`inf` allowed; the core checks the values).
fn limits(obj: &Bound<'_, PyAny>, name: &'static str, dof: usize) -> PyResult<Vec<f64>> {
    let floats = convert::any_floats(obj, name)?;
    match floats.shape.as_slice() {
        [n] if *n == dof => Ok(floats.values),
        [n] => Err(BindingError::from(InputError::SizeMismatch { name, got: *n, expected: dof }).into()),
        shape => Err(ArgumentError::Shape { name, expected: format!("({dof},)"), got: shape.to_vec() }.into()),
    }
}

/// `Trajectory.retime`: see its docstring in `results.rs`.
pub(crate) fn retime_trajectory(
    py: Python<'_>,
    trajectory: &Trajectory,
    velocity_limits: Option<&Bound<'_, PyAny>>,
    acceleration_limits: Option<&Bound<'_, PyAny>>,
    robot: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyTimedTrajectory> {
    let dof = trajectory.q.ncols();
    let robot = match robot {
        Some(r) if !r.is_none() => Some(r.cast::<PyRobot>().map_err(|_| ArgumentError::Type {
            name: "robot",
            expected: "an rnnik.Robot",
            got: r.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string()),
            setting: false,
        })?),
        _ => None,
    };
    let model = robot.map(|r| &r.get().inner);
    if let Some(model) = model
        && model.dof() != dof
    {
        return Err(BindingError::from(InputError::SizeMismatch {
            name: "robot.dof",
            got: model.dof(),
            expected: dof,
        })
        .into());
    }
    let missing = |name: &'static str, reason: &str| -> PyErr {
        ArgumentError::Invalid { name, reason: reason.to_string() }.into()
    };
    let velocity = match (velocity_limits.filter(|v| !v.is_none()), model) {
        (Some(v), _) => limits(v, "velocity_limits", dof)?,
        (None, Some(model)) => model.velocity_limits().collect(),
        (None, None) => return Err(missing("velocity_limits", "is needed when no robot is given (robot=...)")),
    };
    let acceleration = match (acceleration_limits.filter(|v| !v.is_none()), model) {
        (Some(a), _) => limits(a, "acceleration_limits", dof)?,
        (None, Some(model)) if model.acceleration_limits().any(f64::is_finite) => model.acceleration_limits().collect(),
        (None, _) => {
            return Err(missing(
                "acceleration_limits",
                "is needed unless the robot has acceleration limits (robot.with_limits(acceleration=...)): rad/s^2 per joint, inf for none",
            ));
        }
    };
    let names = match model {
        Some(model) => model.joint_names().map(str::to_string).collect(),
        None => default_joint_names(dof),
    };
    let rows: Vec<f64> = trajectory.q.row_iter().flat_map(|r| r.iter().copied().collect::<Vec<_>>()).collect();
    run(py, rows, dof, names, TimingLimits { velocity, acceleration })
}

/// Times any joint path time-optimally under per-joint velocity and acceleration limits
/// (TOPP-RA), as `Trajectory.retime` does.
///
/// Args:
///     q (array_like): the path, shape (N, dof), rad or m, at least 2 distinct rows.
///     velocity_limits (array_like): shape (dof,), rad/s or m/s, each > 0 (inf for none).
///     acceleration_limits (array_like): shape (dof,), rad/s^2 or m/s^2, each > 0 (inf for none).
///     joint_names (Sequence[str] | None): one per joint (None: `joint_1`, ...).
///
/// Returns:
///     TimedTrajectory: times, positions, velocities and accelerations per row.
///
/// Raises:
///     InputError: a wrong shape, a non-finite value, a limit not > 0, or fewer than 2
///         distinct rows.
#[pyfunction]
#[pyo3(signature = (q, velocity_limits, acceleration_limits, joint_names=None))]
pub(crate) fn retime(
    py: Python<'_>,
    q: &Bound<'_, PyAny>,
    velocity_limits: &Bound<'_, PyAny>,
    acceleration_limits: &Bound<'_, PyAny>,
    joint_names: Option<Vec<String>>,
) -> PyResult<PyTimedTrajectory> {
    let floats = convert::any_floats(q, "q")?;
    let [_, dof] = floats.shape[..] else {
        return Err(ArgumentError::Shape { name: "q", expected: "(N, dof)".into(), got: floats.shape }.into());
    };
    let names = joint_names.unwrap_or_else(|| default_joint_names(dof));
    let limits = TimingLimits {
        velocity: limits(velocity_limits, "velocity_limits", dof)?,
        acceleration: limits(acceleration_limits, "acceleration_limits", dof)?,
    };
    run(py, floats.values, dof, names, limits)
}

/// Retimes `rows` (row-major) with the GIL released.
fn run(
    py: Python<'_>,
    rows: Vec<f64>,
    dof: usize,
    names: Vec<String>,
    limits: TimingLimits,
) -> PyResult<PyTimedTrajectory> {
    let inner = py.detach(|| {
        guarded(|| {
            Retimed::new(&rows, dof, names, &limits, None)
                .map(|r| r.trajectory)
                .map_err(|e| BindingError::from(rnnik_core::Error::from(e)))
        })
    })?;
    Ok(PyTimedTrajectory { inner })
}

static JSON_LOADS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

#[pymethods]
impl PyTimedTrajectory {
    /// The joints' names (list of str), one per column: the robot's, or `joint_1`, ... when
    /// retimed without one.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names.clone()
    }

    /// Time of every waypoint, shape (N,), s, from 0.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.times)
    }

    /// Joint positions, shape (N, dof), rad or m (the path's own waypoints).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.positions)
    }

    /// Joint velocities, shape (N, dof), rad/s or m/s.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.velocities)
    }

    /// Joint accelerations, shape (N, dof), rad/s^2 or m/s^2.
    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.accelerations)
    }

    /// Total duration (float), s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "TimedTrajectory(waypoints={}, joints={}, duration={:.6} s)",
            self.inner.len(),
            self.inner.joint_names.len(),
            self.inner.duration()
        )
    }

    /// The trajectory in the shape of ROS `trajectory_msgs/JointTrajectory` (ROS 2 field
    /// names), JSON-serialisable: `header` (zero stamp, empty frame), `joint_names`, and
    /// `points`, each with `positions`, `velocities`, `accelerations`, `effort` (empty),
    /// `time_from_start` (`{"sec": int, "nanosec": int}`) and `time_from_start_sec` (float, s).
    ///
    /// Returns:
    ///     dict: the message.
    #[pyo3(signature = ())]
    fn to_joint_trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let loads = JSON_LOADS.import(py, "json", "loads")?;
        loads.call1((self.inner.to_json(),))
    }

    /// `to_joint_trajectory()` as JSON text.
    ///
    /// Returns:
    ///     str: the JSON.
    #[pyo3(signature = ())]
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Writes the trajectory as CSV: the header `time,<name>...,v_<name>...,a_<name>...`
    /// (positions, velocities, accelerations, one column per joint each), then one line per
    /// waypoint; every number reads back exactly (`TimedTrajectory.from_csv`).
    ///
    /// Args:
    ///     path (str | os.PathLike): the file to write.
    ///
    /// Raises:
    ///     InputError: a joint name holds a comma, a quote or a line break, or the file cannot
    ///         be written.
    #[pyo3(signature = (path))]
    fn to_csv(&self, path: PathBuf) -> PyResult<()> {
        let text = self.inner.to_csv().map_err(|e| BindingError::from(rnnik_core::Error::from(e)))?;
        std::fs::write(&path, text)
            .map_err(|e| BindingError::from(InputError::Io { path: path.clone(), reason: e.to_string() }).into())
    }

    /// Reads a CSV file written by `to_csv`.
    ///
    /// Args:
    ///     path (str | os.PathLike): the file.
    ///
    /// Returns:
    ///     TimedTrajectory: the trajectory written.
    ///
    /// Raises:
    ///     InputError: the file cannot be read or is not such a CSV (the message names the line).
    #[staticmethod]
    #[pyo3(signature = (path))]
    fn from_csv(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| BindingError::from(InputError::Io { path: path.clone(), reason: e.to_string() }))?;
        let inner = TimedTrajectory::from_csv(&text).map_err(|e| BindingError::from(rnnik_core::Error::from(e)))?;
        Ok(Self { inner })
    }
}
