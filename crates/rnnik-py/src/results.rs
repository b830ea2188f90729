//! `rnnik.Solution` and `rnnik.Trajectory`: read-only views of the core results. Their pickles
//! and saved files are the core's own encoding (`rnnik_core::format`).

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple, PyType};

use rnnik_core::{Diagnostics, Solution, Trajectory};

use crate::convert;
use crate::errors::{BindingError, guarded};

/// The outcome of one waypoint solve: joint values and the evidence for them.
///
/// Only `status == "converged"` is success: residual <= tol, position error <= position_tol (and
/// orientation error <= orientation_tol for a pose target) and every constraint held. Distances
/// in m, angles in rad, times in s, world frame.
#[pyclass(frozen, module = "rnnik", name = "Solution")]
pub(crate) struct PySolution {
    pub(crate) inner: Solution,
}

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

    /// Distance from the tool to the target position (float), m.
    #[getter]
    fn position_error(&self) -> f64 {
        self.inner.position_error
    }

    /// Angle between the tool's and the target's orientation (float), rad: of the constrained
    /// axis when one tool axis is free; 0 for a position target.
    #[getter]
    fn orientation_error(&self) -> f64 {
        self.inner.orientation_error
    }

    /// Attempts made (int): 1, plus the restarts used.
    #[getter]
    fn attempts(&self) -> usize {
        self.inner.attempts
    }

    /// Smallest signed clearance of any link to any obstacle (float), m; `inf` without obstacles.
    /// The constraints hold when it is >= the safety margin.
    #[getter]
    fn min_clearance(&self) -> f64 {
        self.inner.min_clearance
    }

    /// Smallest signed clearance between two of the arm's links (float), m; `inf` without
    /// self-collision.
    #[getter]
    fn min_self_clearance(&self) -> f64 {
        self.inner.min_self_clearance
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
}

/// A tracked path: row k holds the solution at waypoint k, reached at time (k + 1) dt.
///
/// Distances in m, angles in rad, times in s, world frame.
#[pyclass(frozen, module = "rnnik", name = "Trajectory")]
pub(crate) struct PyTrajectory {
    pub(crate) inner: Trajectory,
}

impl PyTrajectory {
    fn column<'py, T: numpy::Element + Copy>(
        &self,
        py: Python<'py>,
        f: impl Fn(&Diagnostics) -> T,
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

    /// Tool distance to each waypoint's position, shape (N,), m.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.position_error)
    }

    /// Orientation error at each waypoint, shape (N,), rad (0 for position targets).
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.orientation_error)
    }

    /// Smallest signed link-obstacle clearance at each waypoint, shape (N,), m (`inf` without obstacles).
    #[getter]
    fn min_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.min_clearance)
    }

    /// Smallest link-link clearance at each waypoint, shape (N,), m (`inf` without self-collision).
    #[getter]
    fn min_self_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.min_self_clearance)
    }

    /// Certified lower bound of every clearance (obstacles and self) along the joint-space motion
    /// from the previous waypoint (the start for the first), shape (N,), m; NaN without
    /// `swept_check`. A lower bound in every status: negative for `"contact"` and
    /// `"undecided"`.
    #[getter]
    fn swept_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.swept_clearance)
    }

    /// The smallest clearance the swept check sampled along each motion, shape (N,), m; NaN
    /// without `swept_check`. The motion comes this close, so its true minimum lies between
    /// `swept_clearance` and this.
    #[getter]
    fn swept_witness_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.swept_witness_clearance)
    }

    /// Where along each motion that sample lies, shape (N,): a fraction in [0, 1] (0 the
    /// previous waypoint, 1 this one); NaN without `swept_check` or without pairs.
    #[getter]
    fn swept_witness<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.column(py, |w| w.swept_witness)
    }

    /// What the swept check found for each motion: `"clear"`, `"contact"`, `"undecided"` or
    /// `"off"` (list of str).
    #[getter]
    fn swept_status(&self) -> Vec<&'static str> {
        self.inner.waypoints.iter().map(|w| w.swept_status.as_str()).collect()
    }

    /// How many motions the swept check did not certify clear (int).
    #[getter]
    fn swept_unclear(&self) -> usize {
        self.inner.swept_summary().0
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
}
