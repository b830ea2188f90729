//! `rnnik.Solver`: settings in, solves out, the GIL released while the core works.

use std::sync::Mutex;

use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use rnnik_core::kinematics::KinematicsData;
use rnnik_core::{
    IntegratorKind, IntegratorSettings, Obstacle, Robot, SettingsError, Solution, Solver, SolverSettings, Sphere,
    Trajectory, Workspace,
};

use crate::convert;
use crate::errors::{ArgumentError, BindingError, guarded};
use crate::results::{PySolution, PyTrajectory};
use crate::robot::PyRobot;
use crate::sphere::{PySphere, sphere_repr};

/// Plans joint values for flange targets with the projection recurrent network, keeping the
/// joint position limits, the speed limits (when tracking with a time step) and a clearance of
/// `safety_margin` between every link and every obstacle.
///
/// A solver is immutable and thread-safe: `solve`, `track` and `solve_many` release the GIL, so
/// several Python threads can solve with one solver at once.
///
/// Args:
///     robot (Robot): the arm.
///     obstacles (Iterable[Sphere]): the obstacles (none by default).
///     safety_margin (float): clearance kept between links and obstacles, m, >= 0.
///     link_radius (float): if > 0, every link becomes a capsule of this radius (m); 0 keeps
///         the robot's own link radii.
///     integrator (str): `"rosenbrock"` (linearly implicit, the fast default) or `"dopri5"`
///         (explicit Dormand-Prince 5(4), the paper's baseline).
///     gain (float): network gain lambda, 1/s of network time, > 0.
///     alpha (float): network scaling alpha, > 0 (the equilibria do not depend on it).
///     tol (float): stop when the network residual is <= tol (m^2 scale), > 0.
///     position_tol (float): ... and the flange is within position_tol of the target, m, > 0.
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
    spheres: Vec<Sphere>,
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
    /// Runs `f` with the cached workspace, or a fresh one when another thread holds it.
    fn with_workspace<T>(&self, f: impl FnOnce(&Solver, &mut Workspace, &mut Solution) -> T) -> T {
        match self.cache.try_lock() {
            Ok(mut guard) => {
                let (workspace, solution) = &mut *guard;
                f(&self.solver, workspace, solution)
            }
            Err(_) => f(&self.solver, &mut self.solver.workspace(), &mut self.solver.empty_solution()),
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
        max_rhs_evals = 200000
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
    ) -> PyResult<Self> {
        let mut spheres = Vec::new();
        if let Some(obstacles) = obstacles {
            for (index, item) in obstacles.try_iter()?.enumerate() {
                let item = item?;
                match item.cast::<PySphere>() {
                    Ok(sphere) => spheres.push(sphere.get().inner),
                    Err(_) => {
                        let reason =
                            format!("item {index} has type {}, expected rnnik.Sphere", item.get_type().name()?);
                        return Err(ArgumentError::Invalid { name: "obstacles", reason }.into());
                    }
                }
            }
        }
        let kind = IntegratorKind::from_name(integrator).map_err(BindingError::from)?;
        let settings = SolverSettings {
            gain,
            alpha,
            safety_margin,
            integrator: IntegratorSettings {
                kind,
                tol,
                position_tol,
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
        let obstacles: Vec<Obstacle> = spheres.iter().copied().map(Obstacle::from).collect();
        let solver = guarded(|| Solver::new(model, obstacles, settings).map_err(BindingError::from))?;
        let robot = Py::new(py, PyRobot { inner: solver.robot().clone() })?;
        let cache = Mutex::new((solver.workspace(), solver.empty_solution()));
        Ok(Self { solver, robot, spheres, link_radius, cache })
    }

    /// Solves for one flange target from `q0`, with the joint limits as the box.
    ///
    /// Args:
    ///     target (array_like): flange target, shape (3,), m, base frame.
    ///     q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.
    ///
    /// Returns:
    ///     Solution: the result; check `status` (an unreachable target is a status, not an error).
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, or q0 outside the joint limits.
    #[pyo3(signature = (target, q0))]
    fn solve(&self, py: Python<'_>, target: &Bound<'_, PyAny>, q0: &Bound<'_, PyAny>) -> PyResult<PySolution> {
        let target = convert::point(target, "target")?;
        let q0 = convert::vector(q0, "q0", self.solver.robot().dof())?;
        let solution = py.detach(|| {
            guarded(|| {
                self.with_workspace(|solver, workspace, solution| {
                    solver.solve_with(workspace, &target, &q0, solution)?;
                    Ok(solution.clone())
                })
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
    ///     waypoints (array_like): flange waypoints, shape (N, 3), m, base frame.
    ///     q0 (array_like): start configuration, shape (dof,), rad or m, inside the limits.
    ///     dt (float | None): time between waypoints, s, > 0; None: no speed limits.
    ///
    /// Returns:
    ///     Trajectory: joint values and diagnostics per waypoint.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, q0 outside the limits, or dt <= 0.
    #[pyo3(signature = (waypoints, q0, dt = None))]
    fn track(
        &self,
        py: Python<'_>,
        waypoints: &Bound<'_, PyAny>,
        q0: &Bound<'_, PyAny>,
        dt: Option<f64>,
    ) -> PyResult<PyTrajectory> {
        let waypoints = convert::points(waypoints, "waypoints")?;
        let q0 = convert::vector(q0, "q0", self.solver.robot().dof())?;
        let trajectory = py.detach(|| {
            guarded(|| {
                self.with_workspace(|solver, workspace, _| {
                    let problem = solver.problem();
                    let mut out = Trajectory::with_capacity(waypoints.len(), problem.dof(), problem.constraint_count());
                    solver.track_with(workspace, &waypoints, &q0, dt, &mut out)?;
                    Ok(out)
                })
            })
        })?;
        Ok(PyTrajectory { inner: trajectory, dt })
    }

    /// Solves every target independently, in parallel.
    ///
    /// Results come in input order and equal those of solving one by one, whatever the thread
    /// count.
    ///
    /// Args:
    ///     targets (array_like): flange targets, shape (N, 3), m, base frame.
    ///     q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
    ///     threads (int | None): worker threads, >= 1; None: one per core.
    ///
    /// Returns:
    ///     list of Solution: one per target.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, a start outside the limits, threads < 1.
    #[pyo3(signature = (targets, q0s, threads = None))]
    fn solve_many(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        q0s: &Bound<'_, PyAny>,
        threads: Option<i64>,
    ) -> PyResult<Vec<PySolution>> {
        let targets = convert::points(targets, "targets")?;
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
        let solutions =
            py.detach(|| guarded(|| self.solver.solve_many(&targets, &q0s, threads).map_err(BindingError::from)))?;
        Ok(solutions.into_iter().map(|inner| PySolution { inner }).collect())
    }

    /// Signed clearance of every link-obstacle pair at a configuration.
    ///
    /// Measures any path against this solver's obstacles, e.g. one planned without them.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (m,) (or (N, m)), m; index `link * n_obstacles + obstacle`.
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

    /// The obstacles (list of Sphere).
    #[getter]
    fn obstacles(&self) -> Vec<PySphere> {
        self.spheres.iter().map(|&inner| PySphere { inner }).collect()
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

    /// Number of constraints, m = link segments x obstacles (int).
    #[getter]
    fn constraint_count(&self) -> usize {
        self.solver.problem().constraint_count()
    }

    fn __repr__(&self) -> String {
        let s = self.solver.settings();
        format!(
            "Solver(robot={}, obstacles=[{}], safety_margin={:?}, integrator='{}', gain={:?}, alpha={:?}, tol={:?}, position_tol={:?})",
            convert::py_repr(self.solver.robot().name()),
            self.spheres.iter().map(sphere_repr).collect::<Vec<_>>().join(", "),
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
        let s = this.solver.settings();
        let obstacles = PyList::new(py, this.obstacles())?;
        let args = (
            this.robot.clone_ref(py),
            obstacles,
            s.safety_margin,
            this.link_radius,
            s.integrator.kind.as_str(),
            s.gain,
            s.alpha,
            s.integrator.tol,
            s.integrator.position_tol,
            s.integrator.max_steps,
            s.integrator.max_rhs_evals,
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }

    /// Checks a batch as `solve_many` does, without solving: the same conversion, the same
    /// checks, the same errors. Lets a caller that splits the batch (`rnnik.distributed`) reject
    /// bad input before any part of it runs.
    ///
    /// Args:
    ///     targets (array_like): flange targets, shape (N, 3), m, base frame.
    ///     q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, or a start outside the limits.
    #[pyo3(signature = (targets, q0s))]
    fn check_batch(&self, targets: &Bound<'_, PyAny>, q0s: &Bound<'_, PyAny>) -> PyResult<()> {
        let targets = convert::points(targets, "targets")?;
        let dof = self.solver.robot().dof();
        let (rows, q0s) = convert::vector_or_stack(q0s, "q0s", dof)?;
        if let Some(rows) = rows
            && rows != targets.len()
        {
            let expected = format!("({dof},) or ({}, {dof})", targets.len());
            return Err(ArgumentError::Shape { name: "q0s", expected, got: vec![rows, dof] }.into());
        }
        guarded(|| self.solver.check_batch(&targets, &q0s).map_err(BindingError::from))?;
        Ok(())
    }
}
