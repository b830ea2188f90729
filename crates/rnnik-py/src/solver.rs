//! `rnnik.Solver`: settings in, solves out, the GIL released while the core works.

use std::sync::Mutex;

use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use rnnik_core::kinematics::KinematicsData;
use rnnik_core::{
    CancelToken, IntegratorKind, IntegratorSettings, OrientationWeights, Robot, SettingsError, Solution, Solver,
    SolverSettings, Trajectory, Workspace,
};

use crate::convert;
use crate::errors::{ArgumentError, BindingError, guarded};
use crate::interrupt;
use crate::obstacles;
use crate::results::{PySolution, PyTrajectory};
use crate::robot::PyRobot;
use crate::targets;

/// Plans joint values for tool targets (positions or full poses) with the projection recurrent
/// network, keeping the joint position limits, the speed limits (when tracking with a time step)
/// and a clearance of `safety_margin` between every link and every obstacle.
///
/// A solver is immutable and thread-safe: `solve`, `track` and `solve_many` release the GIL, so
/// several Python threads can solve with one solver at once.
///
/// Args:
///     robot (Robot): the arm.
///     obstacles (Iterable[Obstacle]): the obstacles, any shapes (none by default).
///     safety_margin (float): clearance kept between links and obstacles, m, >= 0.
///     link_radius (float): if > 0, every link becomes a capsule of this radius (m); 0 keeps
///         the robot's own link radii.
///     integrator (str): `"rosenbrock"` (linearly implicit, the fast default) or `"dopri5"`
///         (explicit Dormand-Prince 5(4), the paper's baseline).
///     gain (float): network gain lambda, 1/s of network time, > 0.
///     alpha (float): network scaling alpha, > 0 (the equilibria do not depend on it).
///     tol (float): stop when the network residual is <= tol (m^2 scale), > 0.
///     position_tol (float): ... and the tool is within position_tol of the target position, m, > 0.
///     orientation_weights (tuple of 3 floats | None): for pose targets, the weight of the
///         orientation error about the tool's x, y and z axes, m/rad, >= 0 (None: 1, 1, 1); one
///         weight 0 frees that axis (a drill, a nozzle: the tool may turn about it freely).
///     orientation_tol (float): a pose waypoint converges only with the orientation error <=
///         orientation_tol, rad, > 0.
///     restarts (int): for cold solves (`solve`, `solve_many`; never `track`), restarts from a
///         seeded low-discrepancy sequence over the joint limits when an attempt ends
///         unconverged; the first converged attempt wins, else the best. >= 0.
///     seed (int): scrambles the restart sequence (>= 0); the same seed gives the same results.
///     max_steps (int): cap on integrator steps per waypoint, >= 1.
///     max_rhs_evals (int): cap on right-hand-side evaluations per waypoint, >= 1.
///
/// Raises:
///     SettingsError: a setting is out of range or the integrator is unknown.
///     InputError: an obstacle is invalid.
///     ModelError: the link radius is negative or not finite.
#[pyclass(frozen, module = "rnnik", name = "Solver")]
pub(crate) struct PySolver {
    solver: Solver,
    robot: Py<PyRobot>,
    link_radius: f64,
    /// The workspace and solution reused by `solve` and `track`; a call that finds it taken (by
    /// another thread) solves with a fresh one instead of waiting.
    cache: Mutex<(Workspace, Solution)>,
}

fn count(name: &'static str, value: i64) -> Result<usize, BindingError> {
    usize::try_from(value)
        .map_err(|_| SettingsError::Invalid { field: name, value: value as f64, requirement: "must be >= 1" }.into())
}

impl PySolver {
    /// The Python object around a core solver.
    fn wrap(py: Python<'_>, solver: Solver, link_radius: f64) -> PyResult<Self> {
        let robot = Py::new(py, PyRobot { inner: solver.robot().clone() })?;
        let cache = Mutex::new((solver.workspace(), solver.empty_solution()));
        Ok(Self { solver, robot, link_radius, cache })
    }

    /// Runs `f` with the cached workspace, or a fresh one when another thread holds it, watched
    /// by `token`.
    fn with_workspace<T>(
        &self,
        token: &CancelToken,
        f: impl FnOnce(&Solver, &mut Workspace, &mut Solution) -> Result<T, BindingError>,
    ) -> Result<T, BindingError> {
        match self.cache.try_lock() {
            Ok(mut guard) => {
                let (workspace, solution) = &mut *guard;
                workspace.set_cancel(Some(token.clone()));
                let outcome = f(&self.solver, workspace, solution);
                workspace.set_cancel(None);
                outcome
            }
            Err(_) => {
                let mut workspace = self.solver.workspace();
                workspace.set_cancel(Some(token.clone()));
                f(&self.solver, &mut workspace, &mut self.solver.empty_solution())
            }
        }
    }
}

#[pymethods]
impl PySolver {
    #[new]
    #[pyo3(signature = (
        robot,
        obstacles = None,
        safety_margin = 0.01,
        link_radius = 0.0,
        integrator = "rosenbrock",
        gain = 1.0,
        alpha = 1.0,
        tol = 1e-12,
        position_tol = 1e-9,
        max_steps = 20000,
        max_rhs_evals = 200000,
        orientation_weights = None,
        orientation_tol = 1e-9,
        restarts = 0,
        seed = 0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: &Bound<'_, PyRobot>,
        obstacles: Option<&Bound<'_, PyAny>>,
        safety_margin: f64,
        link_radius: f64,
        integrator: &str,
        gain: f64,
        alpha: f64,
        tol: f64,
        position_tol: f64,
        max_steps: i64,
        max_rhs_evals: i64,
        orientation_weights: Option<(f64, f64, f64)>,
        orientation_tol: f64,
        restarts: i64,
        seed: u64,
    ) -> PyResult<Self> {
        let obstacles = match obstacles {
            Some(o) => obstacles::from_python(o, "obstacles")?,
            None => Vec::new(),
        };
        let kind = IntegratorKind::from_name(integrator).map_err(BindingError::from)?;
        let (w0, w1, w2) = orientation_weights.unwrap_or((1.0, 1.0, 1.0));
        let orientation_weights = OrientationWeights::new([w0, w1, w2]).map_err(BindingError::from)?;
        let restarts = usize::try_from(restarts).map_err(|_| {
            BindingError::from(SettingsError::Invalid {
                field: "restarts",
                value: restarts as f64,
                requirement: "must be >= 0",
            })
        })?;
        let settings = SolverSettings {
            gain,
            alpha,
            safety_margin,
            orientation_weights,
            restarts,
            seed,
            integrator: IntegratorSettings {
                kind,
                tol,
                position_tol,
                orientation_tol,
                max_steps: count("max_steps", max_steps)?,
                max_rhs_evals: count("max_rhs_evals", max_rhs_evals)?,
                ..IntegratorSettings::default()
            },
            ..SolverSettings::default()
        };
        let mut model: Robot = robot.get().inner.clone();
        // 0 keeps the robot's own radii (set with Robot.with_link_radius, say); a negative or
        // NaN value goes to the core, which names it.
        if link_radius != 0.0 {
            model.set_link_radius(link_radius).map_err(BindingError::from)?;
        }
        let solver = guarded(|| Solver::new(model, obstacles, settings).map_err(BindingError::from))?;
        Self::wrap(py, solver, link_radius)
    }

    /// Solves for one tool target from `q0`, with the joint limits as the box (and restarts, when
    /// the solver has them).
    ///
    /// Args:
    ///     target (array_like): shape (3,), a position (m, world frame), or (4, 4), a pose (a
    ///         homogeneous transform; see `rnnik.pose`).
    ///     q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.
    ///
    /// Returns:
    ///     Solution: the result; check `status` (an unreachable target is a status, not an error).
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, a pose whose rotation is not one, or q0
    ///         outside the joint limits.
    #[pyo3(signature = (target, q0))]
    fn solve(&self, py: Python<'_>, target: &Bound<'_, PyAny>, q0: &Bound<'_, PyAny>) -> PyResult<PySolution> {
        let target = targets::target(target, "target")?;
        let q0 = convert::vector(q0, "q0", self.solver.robot().dof())?;
        let solution = interrupt::run(py, None, |token| {
            self.with_workspace(token, |solver, workspace, solution| {
                solver.solve_with(workspace, target, &q0, solution)?;
                Ok(solution.clone())
            })
        })?;
        Ok(PySolution { inner: solution })
    }

    /// Tracks a path: every waypoint is solved, warm-started from the previous solution (q0 for
    /// the first).
    ///
    /// With `dt` the box also holds the speed limits, |q_k - q_(k-1)| <= v_max dt, and waypoint k
    /// is reached at time (k + 1) dt.
    ///
    /// Args:
    ///     waypoints (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
    ///     q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.
    ///     dt (float | None): time between waypoints, s, > 0; None: no speed limits.
    ///     progress (bool): draw a progress bar on stderr while it runs (only when stderr is a
    ///         terminal).
    ///
    /// Returns:
    ///     Trajectory: joint values and diagnostics per waypoint.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, a pose whose rotation is not one, q0
    ///         outside the limits, or dt <= 0.
    ///     KeyboardInterrupt: Ctrl-C during the call (it stops within a waypoint).
    #[pyo3(signature = (waypoints, q0, dt = None, progress = false))]
    fn track(
        &self,
        py: Python<'_>,
        waypoints: &Bound<'_, PyAny>,
        q0: &Bound<'_, PyAny>,
        dt: Option<f64>,
        progress: bool,
    ) -> PyResult<PyTrajectory> {
        let waypoints = targets::targets(waypoints, "waypoints")?;
        let q0 = convert::vector(q0, "q0", self.solver.robot().dof())?;
        let bar = progress.then_some(interrupt::Progress { total: waypoints.len(), label: "track" });
        let trajectory = interrupt::run(py, bar, |token| {
            self.with_workspace(token, |solver, workspace, _| {
                let problem = solver.problem();
                let mut out = Trajectory::with_capacity(waypoints.len(), problem.dof(), problem.constraint_count());
                solver.track_with(workspace, &waypoints, &q0, dt, &mut out)?;
                Ok(out)
            })
        })?;
        Ok(PyTrajectory { inner: trajectory })
    }

    /// Solves every target independently (cold, with the solver's restarts), in parallel.
    ///
    /// Results come in input order and equal those of solving one by one, whatever the thread
    /// count or batch split.
    ///
    /// Args:
    ///     targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
    ///     q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
    ///     threads (int | None): worker threads, >= 1; None: one per core.
    ///     progress (bool): draw a progress bar on stderr while it runs (only when stderr is a
    ///         terminal).
    ///
    /// Returns:
    ///     list of Solution: one per target.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, a start outside the limits, threads < 1.
    #[pyo3(signature = (targets, q0s, threads = None, progress = false))]
    fn solve_many(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        q0s: &Bound<'_, PyAny>,
        threads: Option<i64>,
        progress: bool,
    ) -> PyResult<Vec<PySolution>> {
        let targets = targets::targets(targets, "targets")?;
        let dof = self.solver.robot().dof();
        let (rows, q0s) = convert::vector_or_stack(q0s, "q0s", dof)?;
        if let Some(rows) = rows
            && rows != targets.len()
        {
            let expected = format!("({dof},) or ({}, {dof})", targets.len());
            return Err(ArgumentError::Shape { name: "q0s", expected, got: vec![rows, dof] }.into());
        }
        let threads = match threads {
            None => None,
            Some(t) if t >= 1 => Some(usize::try_from(t).unwrap_or(usize::MAX)),
            Some(t) => {
                let e = rnnik_core::InputError::OutOfRange {
                    name: "threads",
                    value: t as f64,
                    requirement: "must be >= 1",
                };
                return Err(BindingError::from(e).into());
            }
        };
        let bar = progress.then_some(interrupt::Progress { total: targets.len(), label: "solve_many" });
        let solutions =
            interrupt::run(py, bar, |token| Ok(self.solver.solve_many_with(&targets, &q0s, threads, Some(token))?))?;
        Ok(solutions.into_iter().map(|inner| PySolution { inner }).collect())
    }

    /// Signed clearance of every pair at a configuration.
    ///
    /// Measures any path against this solver's obstacles, e.g. one planned without them.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (m,) (or (N, m)), m, in `Solver.pairs` order.
    #[pyo3(signature = (q))]
    fn clearances(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let problem = self.solver.problem();
        let (dof, m) = (problem.dof(), problem.constraint_count());
        let (rows, values) = convert::vector_or_stack(q, "q", dof)?;
        let count = rows.unwrap_or(1);
        let out = guarded(|| {
            let mut kinematics = KinematicsData::new(problem.robot());
            let mut clearances = DVector::zeros(m);
            let mut out = Vec::with_capacity(count * m);
            for k in 0..count {
                problem.clearances(&mut kinematics, &values[k * dof..(k + 1) * dof], &mut clearances);
                out.extend(clearances.iter());
            }
            Ok(out)
        })?;
        let shape = match rows {
            Some(n) => vec![n, m],
            None => vec![m],
        };
        Ok(convert::array(py, &shape, out)?.into_any().unbind())
    }

    /// The robot solved for, with `link_radius` applied (Robot).
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
        self.robot.clone_ref(py)
    }

    /// The obstacles (list of Obstacle).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.solver.problem().obstacles().iter().map(|o| obstacles::to_python(py, o)).collect()
    }

    /// Clearance kept between every link and every obstacle (float), m.
    #[getter]
    fn safety_margin(&self) -> f64 {
        self.solver.settings().safety_margin
    }

    /// The link radius given to the constructor (float), m (0: the robot's own radii).
    #[getter]
    fn link_radius(&self) -> f64 {
        self.link_radius
    }

    /// The integrator's name: `"rosenbrock"` or `"dopri5"`.
    #[getter]
    fn integrator(&self) -> &'static str {
        self.solver.settings().integrator.kind.as_str()
    }

    /// Network gain lambda (float), 1/s of network time.
    #[getter]
    fn gain(&self) -> f64 {
        self.solver.settings().gain
    }

    /// Network scaling alpha (float).
    #[getter]
    fn alpha(&self) -> f64 {
        self.solver.settings().alpha
    }

    /// Residual tolerance (float, m^2 scale).
    #[getter]
    fn tol(&self) -> f64 {
        self.solver.settings().integrator.tol
    }

    /// Position tolerance (float), m.
    #[getter]
    fn position_tol(&self) -> f64 {
        self.solver.settings().integrator.position_tol
    }

    /// Cap on integrator steps per waypoint (int).
    #[getter]
    fn max_steps(&self) -> usize {
        self.solver.settings().integrator.max_steps
    }

    /// Cap on right-hand-side evaluations per waypoint (int).
    #[getter]
    fn max_rhs_evals(&self) -> usize {
        self.solver.settings().integrator.max_rhs_evals
    }

    /// Number of constraints, one per pair (int).
    #[getter]
    fn constraint_count(&self) -> usize {
        self.solver.problem().constraint_count()
    }

    /// The clearance constraints: one `(link, other)` pair of names per constraint, in the order
    /// of every per-pair array (`clearances`, `multipliers`): each link segment against each
    /// obstacle (`obstacle<i>`), link by link.
    #[getter]
    fn pairs(&self) -> Vec<(String, String)> {
        self.solver.problem().pair_names()
    }

    /// Orientation weights about the tool's x, y and z axes (tuple of 3 floats), m/rad.
    #[getter]
    fn orientation_weights(&self) -> (f64, f64, f64) {
        let [a, b, c] = self.solver.settings().orientation_weights.weights();
        (a, b, c)
    }

    /// Orientation tolerance (float), rad.
    #[getter]
    fn orientation_tol(&self) -> f64 {
        self.solver.settings().integrator.orientation_tol
    }

    /// Restarts of a cold solve (int).
    #[getter]
    fn restarts(&self) -> usize {
        self.solver.settings().restarts
    }

    /// Seed of the restart sequence (int).
    #[getter]
    fn seed(&self) -> u64 {
        self.solver.settings().seed
    }

    fn __repr__(&self) -> String {
        let s = self.solver.settings();
        format!(
            "Solver(robot={}, obstacles=[{}], safety_margin={:?}, integrator='{}', gain={:?}, alpha={:?}, tol={:?}, position_tol={:?})",
            convert::py_repr(self.solver.robot().name()),
            self.solver.problem().obstacles().iter().map(obstacles::obstacle_repr).collect::<Vec<_>>().join(", "),
            s.safety_margin,
            s.integrator.kind.as_str(),
            s.gain,
            s.alpha,
            s.integrator.tol,
            s.integrator.position_tol
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let bytes = pyo3::types::PyBytes::new(py, &this.solver.to_bytes());
        let args = (bytes, this.link_radius).into_pyobject(py)?;
        Ok((slf.get_type().getattr("_from_bytes")?, args))
    }

    /// Rebuilds a solver from its encoding (for pickle).
    #[classmethod]
    #[pyo3(signature = (data, link_radius))]
    fn _from_bytes(
        _cls: &Bound<'_, pyo3::types::PyType>,
        py: Python<'_>,
        data: &[u8],
        link_radius: f64,
    ) -> PyResult<Self> {
        let solver = Solver::from_bytes(data).map_err(BindingError::from)?;
        Self::wrap(py, solver, link_radius)
    }
}
