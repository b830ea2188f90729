//! `rnnik.Solution` and `rnnik.Trajectory`: read-only views of the core results, and their pickled
//! forms.

use nalgebra::{DMatrix, DVector, Point3};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};

use rnnik_core::{InputError, Solution, Statistics, Status, StopReason, Trajectory, WaypointReport};

use crate::convert;
use crate::errors::{ArgumentError, BindingError};

/// `Status` from its name.
fn status_from_name(name: &str) -> Result<Status, BindingError> {
    Status::ALL
        .into_iter()
        .find(|s| s.as_str() == name)
        .ok_or_else(|| ArgumentError::Invalid { name: "status", reason: format!("unknown status `{name}`") }.into())
}

/// `StopReason` from its name and, for `stalled`, the step size.
fn stop_from_name(name: &str, step: f64) -> Result<StopReason, BindingError> {
    Ok(match name {
        "converged" => StopReason::Converged,
        "equilibrium" => StopReason::Equilibrium,
        "step_cap" => StopReason::StepCap,
        "evaluation_cap" => StopReason::EvaluationCap,
        "stalled" => StopReason::Stalled { step },
        _ => {
            return Err(ArgumentError::Invalid {
                name: "stop_reason",
                reason: format!("unknown stop reason `{name}`"),
            }
            .into());
        }
    })
}

fn stalled_step(stop: &StopReason) -> f64 {
    match stop {
        StopReason::Stalled { step } => *step,
        _ => 0.0,
    }
}

/// The scalar diagnostics shared by a solution and a trajectory waypoint, as pickled.
type ReportState = (String, String, f64, f64, f64, f64, f64, f64, f64, usize, (usize, usize, usize, usize), f64);

fn report_state(r: &WaypointReport) -> ReportState {
    (
        r.status.as_str().to_string(),
        r.stop.as_str().to_string(),
        stalled_step(&r.stop),
        r.position_error,
        r.min_clearance,
        r.residual,
        r.stationarity,
        r.max_violation,
        r.complementarity,
        r.active_constraints,
        (r.stats.steps, r.stats.rejected, r.stats.rhs_evals, r.stats.jacobian_evals),
        r.solve_time,
    )
}

fn report_from_state(s: ReportState) -> Result<WaypointReport, BindingError> {
    let (
        status,
        stop,
        step,
        position_error,
        min_clearance,
        residual,
        stationarity,
        max_violation,
        complementarity,
        active,
        stats,
        time,
    ) = s;
    Ok(WaypointReport {
        status: status_from_name(&status)?,
        stop: stop_from_name(&stop, step)?,
        position_error,
        min_clearance,
        residual,
        stationarity,
        max_violation,
        complementarity,
        active_constraints: active,
        stats: Statistics { steps: stats.0, rejected: stats.1, rhs_evals: stats.2, jacobian_evals: stats.3 },
        solve_time: time,
    })
}

/// The outcome of one waypoint solve: joint values and the evidence for them.
///
/// Only `status == "converged"` is success: residual <= tol, position error <= position_tol and
/// every constraint held. Distances in m, angles in rad, times in s, base frame.
#[pyclass(frozen, module = "rnnik", name = "Solution")]
pub(crate) struct PySolution {
    pub(crate) inner: Solution,
}

type SolutionState = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, ReportState);

#[pymethods]
impl PySolution {
    /// Joint values, shape (dof,), rad or m.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.q.as_slice())
    }

    /// Whether the status is `"converged"` (bool).
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged()
    }

    /// `"converged"`, `"target_not_reached"`, `"step_cap"`, `"stalled"` or `"infeasible"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.as_str()
    }

    /// Why the integrator stopped: `"converged"`, `"equilibrium"`, `"step_cap"`,
    /// `"evaluation_cap"` or `"stalled"`.
    #[getter]
    fn stop_reason(&self) -> &'static str {
        self.inner.stop.as_str()
    }

    /// Flange position reached, shape (3,), m, base frame.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.position.coords.as_slice())
    }

    /// Distance from the flange to the target (float), m.
    #[getter]
    fn position_error(&self) -> f64 {
        self.inner.position_error
    }

    /// Smallest signed clearance of any link to any obstacle (float), m; `inf` without obstacles.
    /// The constraints hold when it is >= the safety margin.
    #[getter]
    fn min_clearance(&self) -> f64 {
        self.inner.min_clearance
    }

    /// The network residual at the end (float, m^2 scale).
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }

    /// KKT stationarity `|| x - P(x - grad L) ||` at the end (float, m^2 scale).
    #[getter]
    fn stationarity(&self) -> f64 {
        self.inner.stationarity
    }

    /// Largest constraint violation `max(0, max_j g_j)` (float), m.
    #[getter]
    fn max_violation(&self) -> f64 {
        self.inner.max_violation
    }

    /// Complementarity `max_j y_j |g_j|` (float).
    #[getter]
    fn complementarity(&self) -> f64 {
        self.inner.complementarity
    }

    /// Number of active constraints (clearance within 1e-6 m of the margin or below it).
    #[getter]
    fn active_constraints(&self) -> usize {
        self.inner.active_constraints
    }

    /// Constraint multipliers y >= 0, shape (m,), one per link-obstacle pair
    /// (index `link * n_obstacles + obstacle`).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.multipliers.as_slice())
    }

    /// Signed clearance of each link-obstacle pair, shape (m,), m (same order as `multipliers`).
    #[getter]
    fn clearances<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, self.inner.clearances.as_slice())
    }

    /// Accepted integrator steps (int).
    #[getter]
    fn steps(&self) -> usize {
        self.inner.stats.steps
    }

    /// Rejected integrator steps (int).
    #[getter]
    fn rejected_steps(&self) -> usize {
        self.inner.stats.rejected
    }

    /// Right-hand-side evaluations (int).
    #[getter]
    fn rhs_evals(&self) -> usize {
        self.inner.stats.rhs_evals
    }

    /// Jacobian evaluations and factorisations (int; 0 for dopri5).
    #[getter]
    fn jacobian_evals(&self) -> usize {
        self.inner.stats.jacobian_evals
    }

    /// Wall time of the solve (float), s: the only field that varies between identical runs.
    #[getter]
    fn solve_time(&self) -> f64 {
        self.inner.solve_time
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Solution(status='{}', position_error={:.3e} m, min_clearance={:.6} m, residual={:.3e}, steps={}, rhs_evals={}, solve_time={:.1} us)",
            s.status.as_str(),
            s.position_error,
            s.min_clearance,
            s.residual,
            s.stats.steps,
            s.stats.rhs_evals,
            s.solve_time * 1e6
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = &slf.get().inner;
        let state: SolutionState = (
            s.q.as_slice().to_vec(),
            s.multipliers.as_slice().to_vec(),
            s.clearances.as_slice().to_vec(),
            s.position.coords.as_slice().to_vec(),
            report_state(&WaypointReport::of(s)),
        );
        let constructor = slf.get_type().getattr("_from_state")?;
        Ok((constructor, PyTuple::new(py, [state.into_pyobject(py)?])?))
    }

    /// Rebuilds a solution from `__reduce__`'s state (for pickle).
    #[classmethod]
    #[pyo3(signature = (state))]
    fn _from_state(_cls: &Bound<'_, PyType>, state: SolutionState) -> PyResult<Self> {
        let (q, multipliers, clearances, position, report) = state;
        if position.len() != 3 {
            return Err(BindingError::from(InputError::SizeMismatch {
                name: "position",
                got: position.len(),
                expected: 3,
            })
            .into());
        }
        if multipliers.len() != clearances.len() {
            let e = InputError::SizeMismatch { name: "clearances", got: clearances.len(), expected: multipliers.len() };
            return Err(BindingError::from(e).into());
        }
        let r = report_from_state(report)?;
        let inner = Solution {
            q: DVector::from_vec(q),
            multipliers: DVector::from_vec(multipliers),
            clearances: DVector::from_vec(clearances),
            status: r.status,
            stop: r.stop,
            position: Point3::new(position[0], position[1], position[2]),
            position_error: r.position_error,
            min_clearance: r.min_clearance,
            residual: r.residual,
            stationarity: r.stationarity,
            max_violation: r.max_violation,
            complementarity: r.complementarity,
            active_constraints: r.active_constraints,
            stats: r.stats,
            solve_time: r.solve_time,
        };
        Ok(Self { inner })
    }
}

/// A tracked path: row k holds the solution at waypoint k, reached at time (k + 1) dt.
///
/// Distances in m, angles in rad, times in s, base frame.
#[pyclass(frozen, module = "rnnik", name = "Trajectory")]
pub(crate) struct PyTrajectory {
    pub(crate) inner: Trajectory,
    pub(crate) dt: Option<f64>,
}

type TrajectoryState = (usize, usize, usize, Vec<f64>, Vec<f64>, Vec<f64>, Vec<ReportState>, Option<f64>);

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let (rows, cols) = m.shape();
    (0..rows).flat_map(|i| (0..cols).map(move |j| m[(i, j)])).collect()
}

impl PyTrajectory {
    fn column<'py, T: numpy::Element + Copy>(
        &self,
        py: Python<'py>,
        f: impl Fn(&WaypointReport) -> T,
    ) -> Bound<'py, numpy::PyArray1<T>> {
        let values: Vec<T> = self.inner.waypoints.iter().map(f).collect();
        numpy::PyArray1::from_vec(py, values)
    }
}

#[pymethods]
impl PyTrajectory {
    /// Joint values, shape (N, dof), rad or m.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.q)
    }

    /// Whether each waypoint converged, shape (N,), bool.
    #[getter]
    fn converged<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bool>> {
        self.column(py, |w| w.status.is_converged())
    }

    /// Status of each waypoint (list of str, see `Solution.status`).
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.inner.waypoints.iter().map(|w| w.status.as_str()).collect()
    }

    /// Why the integrator stopped at each waypoint (list of str, see `Solution.stop_reason`).
    #[getter]
    fn stop_reason(&self) -> Vec<&'static str> {
        self.inner.waypoints.iter().map(|w| w.stop.as_str()).collect()
    }

    /// Flange distance to each waypoint, shape (N,), m.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.position_error)
    }

    /// Smallest signed link-obstacle clearance at each waypoint, shape (N,), m (`inf` without obstacles).
    #[getter]
    fn min_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.min_clearance)
    }

    /// Network residual at each waypoint, shape (N,).
    #[getter]
    fn residual<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.residual)
    }

    /// KKT stationarity at each waypoint, shape (N,).
    #[getter]
    fn stationarity<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.stationarity)
    }

    /// Largest constraint violation at each waypoint, shape (N,), m.
    #[getter]
    fn max_violation<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.max_violation)
    }

    /// Number of active constraints at each waypoint, shape (N,), int.
    #[getter]
    fn active_constraints<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        self.column(py, |w| w.active_constraints as i64)
    }

    /// Accepted integrator steps per waypoint, shape (N,), int.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        self.column(py, |w| w.stats.steps as i64)
    }

    /// Rejected integrator steps per waypoint, shape (N,), int.
    #[getter]
    fn rejected_steps<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        self.column(py, |w| w.stats.rejected as i64)
    }

    /// Right-hand-side evaluations per waypoint, shape (N,), int.
    #[getter]
    fn rhs_evals<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        self.column(py, |w| w.stats.rhs_evals as i64)
    }

    /// Wall time of each waypoint's solve, shape (N,), s.
    #[getter]
    fn solve_time<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.solve_time)
    }

    /// Constraint multipliers, shape (N, m).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.multipliers)
    }

    /// Signed clearance of every link-obstacle pair, shape (N, m), m.
    #[getter]
    fn clearances<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        convert::matrix(py, &self.inner.clearances)
    }

    /// Time between waypoints given to `track` (float, s), or None without one.
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.dt
    }

    /// Time at which each waypoint is reached, (k + 1) dt, shape (N,), s; None when tracked
    /// without dt.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        let dt = self.dt?;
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
            "Trajectory(waypoints={}, converged={}, max_position_error={:.3e} m, min_clearance={:.6} m)",
            t.len(),
            t.converged_count(),
            t.max_position_error(),
            t.min_clearance()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let t = &this.inner;
        let state: TrajectoryState = (
            t.q.nrows(),
            t.q.ncols(),
            t.multipliers.ncols(),
            row_major(&t.q),
            row_major(&t.multipliers),
            row_major(&t.clearances),
            t.waypoints.iter().map(report_state).collect(),
            this.dt,
        );
        let constructor = slf.get_type().getattr("_from_state")?;
        Ok((constructor, PyTuple::new(py, [state.into_pyobject(py)?])?))
    }

    /// Rebuilds a trajectory from `__reduce__`'s state (for pickle).
    #[classmethod]
    #[pyo3(signature = (state))]
    fn _from_state(_cls: &Bound<'_, PyType>, state: TrajectoryState) -> PyResult<Self> {
        let (rows, dof, m, q, multipliers, clearances, reports, dt) = state;
        let sized = |name: &'static str, values: &[f64], cols: usize| -> Result<(), BindingError> {
            let expected = rows.saturating_mul(cols);
            if values.len() == expected {
                Ok(())
            } else {
                Err(BindingError::from(InputError::SizeMismatch { name, got: values.len(), expected }))
            }
        };
        sized("q", &q, dof)?;
        sized("multipliers", &multipliers, m)?;
        sized("clearances", &clearances, m)?;
        if reports.len() != rows {
            return Err(BindingError::from(InputError::SizeMismatch {
                name: "waypoints",
                got: reports.len(),
                expected: rows,
            })
            .into());
        }
        let waypoints = reports.into_iter().map(report_from_state).collect::<Result<Vec<_>, _>>()?;
        let inner = Trajectory {
            q: DMatrix::from_row_slice(rows, dof, &q),
            multipliers: DMatrix::from_row_slice(rows, m, &multipliers),
            clearances: DMatrix::from_row_slice(rows, m, &clearances),
            waypoints,
        };
        Ok(Self { inner, dt })
    }
}
