//! `rnnik.Solver`: settings in, solves out, the GIL released while the core works.

use std::sync::Mutex;

use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use rnnik_core::collision::MAX_COORDINATE;
use rnnik_core::kinematics::{KinematicsData, forward_kinematics, point_position};
use rnnik_core::{
    CancelToken, IntegratorKind, IntegratorSettings, Obstacle, OrientationWeights, Robot, Solution, Solver,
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
///     obstacles (Iterable[Obstacle]): the obstacles, any shapes (none by default); no name may
///         be that of a link or `base` (pair names would be ambiguous).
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
///     posture_weight (float): weight of the posture objective 1/2 w |q - posture|^2, >= 0 (0:
///         off): among the configurations that meet the target it prefers those nearer the
///         reference, never at the cost of position_tol or orientation_tol (a waypoint's
///         self-motion moves w / (1 + w) of the way to the objectives' optimum per solve).
///     posture (array_like | None): the posture reference, shape (dof,), rad or m, inside the
///         joint limits (None: mid-range of every joint, 0 for a joint without two finite limits).
///     least_motion_weight (float): weight of the least-motion objective 1/2 w |q - q_prev|^2,
///         >= 0 (0: off), q_prev the previous waypoint's solution when tracking, the start of a
///         cold solve; with the posture objective it damps the pull towards the reference.
///     pair_clearances (bool): whether a trajectory keeps the clearance and multiplier of every
///         link-obstacle pair at every waypoint (two (N, m) arrays, 16 m bytes a waypoint);
///         False keeps only each waypoint's smallest clearance (the arrays have 0 columns), so
///         huge scenes tracked along long paths fit in memory. Solves are the same either way.
///     acceleration_limits (array_like | None): every joint's acceleration limit, shape (dof,),
///         rad/s^2 or m/s^2, each > 0 (inf frees a joint). A track with `dt` then keeps
///         `|q_k - 2 q_(k-1) + q_(k-2)| <= a dt^2` from its second waypoint on (the start is
///         `q_(-1)`; the first waypoint has no acceleration bound: the start's velocity is not
///         known). A waypoint whose limits cannot all be met (an acceleration that cannot stop a
///         joint before its position limit) gets the status `"infeasible"` with the stop reason
///         `"limits_infeasible"`. None: no acceleration limits.
///
/// Raises:
///     SettingsError: a setting is out of range or the integrator is unknown.
///     InputError: an obstacle is invalid, or named like a body of the robot (a link or `base`).
///     ModelError: the link radius is negative or not finite.
#[pyclass(frozen, module = "rnnik", name = "Solver")]
pub(crate) struct PySolver {
    pub(crate) solver: Solver,
    robot: Py<PyRobot>,
    obstacles: Vec<Obstacle>,
    link_radius: f64,
    /// The workspace and solution reused by `solve` and `track`; a call that finds it taken (by
    /// another thread) solves with a fresh one instead of waiting.
    cache: Mutex<(Workspace, Solution)>,
}

/// Readers of the constructor's settings, each naming its argument in the `SettingsError` that a
/// wrong type or an absurd value raises (pyo3's own extraction raises a `TypeError` or an
/// `OverflowError` that names nothing).
mod setting {
    use pyo3::prelude::*;

    use crate::convert;

    pub(super) fn safety_margin(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "safety_margin", true)
    }
    pub(super) fn link_radius(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "link_radius", true)
    }
    /// The integrator's own spelling of its name (a `&'static str`, so that the signature can
    /// keep its literal default).
    pub(super) fn integrator(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        let name = convert::text(obj, "integrator", true)?;
        let kind = rnnik_core::IntegratorKind::from_name(&name).map_err(crate::errors::BindingError::from)?;
        Ok(kind.as_str())
    }
    pub(super) fn gain(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "gain", true)
    }
    pub(super) fn alpha(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "alpha", true)
    }
    pub(super) fn tol(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "tol", true)
    }
    pub(super) fn position_tol(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "position_tol", true)
    }
    pub(super) fn max_steps(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
        convert::count(obj, "max_steps", usize::MAX)
    }
    pub(super) fn max_rhs_evals(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
        convert::count(obj, "max_rhs_evals", usize::MAX)
    }
    pub(super) fn pair_clearances(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
        obj.extract::<bool>().map_err(|_| {
            let got = obj.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            crate::errors::ArgumentError::Type { name: "pair_clearances", expected: "a bool", got, setting: true }
                .into()
        })
    }
    /// `None` (1, 1, 1) or three weights. NaN and infinities are passed on, so that the core
    /// refuses them with the same `SettingsError` as a negative weight.
    pub(super) fn orientation_weights(obj: &Bound<'_, PyAny>) -> PyResult<Option<[f64; 3]>> {
        if obj.is_none() {
            return Ok(None);
        }
        let floats = convert::any_floats(obj, "orientation_weights")?;
        match floats.values.as_slice() {
            [x, y, z] if floats.shape == [3] => Ok(Some([*x, *y, *z])),
            _ => Err(crate::errors::ArgumentError::Shape {
                name: "orientation_weights",
                expected: "(3,)".into(),
                got: floats.shape,
            }
            .into()),
        }
    }
    pub(super) fn orientation_tol(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "orientation_tol", true)
    }
    pub(super) fn self_margin(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "self_margin", true)
    }
    /// A count in `0..=MAX_RESTARTS`.
    pub(super) fn restarts(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
        convert::count_from(obj, "restarts", 0, rnnik_core::tracking::MAX_RESTARTS)
    }
    /// Any integer in `0..2**64`.
    pub(super) fn seed(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
        if obj.is_instance_of::<pyo3::types::PyBool>() {
            return Err(crate::errors::ArgumentError::Type {
                name: "seed",
                expected: "an int",
                got: "bool".into(),
                setting: true,
            }
            .into());
        }
        obj.extract::<u64>().map_err(|_| {
            let value = obj.str().map_or_else(|_| "?".to_string(), |s| s.to_string());
            crate::errors::ArgumentError::Setting {
                name: "seed",
                value,
                requirement: "must be an int in 0..2**64".into(),
            }
            .into()
        })
    }
    pub(super) fn self_collision(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
        flag(obj, "self_collision")
    }
    pub(super) fn swept_check(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
        flag(obj, "swept_check")
    }
    fn flag(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<bool> {
        obj.extract::<bool>().map_err(|_| {
            let got = obj.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            crate::errors::ArgumentError::Type { name, expected: "a bool", got, setting: true }.into()
        })
    }
    pub(super) fn posture_weight(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "posture_weight", true)
    }
    pub(super) fn least_motion_weight(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
        convert::real(obj, "least_motion_weight", true)
    }
    /// `None` (mid-range) or one value per joint, any shape of them; the core checks the
    /// length and the limits, naming `posture`.
    pub(super) fn posture(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
        if obj.is_none() {
            return Ok(None);
        }
        let floats = convert::any_floats(obj, "posture")?;
        if floats.shape.len() != 1 {
            let expected = "(dof,)".into();
            return Err(crate::errors::ArgumentError::Shape { name: "posture", expected, got: floats.shape }.into());
        }
        Ok(Some(floats.values))
    }
    /// `None` or an iterable of pairs of link names.
    pub(super) fn ignore_pairs(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<(String, String)>>> {
        if obj.is_none() {
            return Ok(None);
        }
        let bad = || -> PyErr {
            let got = obj.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            crate::errors::ArgumentError::Type {
                name: "ignore_pairs",
                expected: "an iterable of (str, str) pairs of link names",
                got,
                setting: true,
            }
            .into()
        };
        let mut pairs = Vec::new();
        for item in obj.try_iter().map_err(|_| bad())? {
            let pair: (String, String) = item?.extract().map_err(|_| bad())?;
            pairs.push(pair);
        }
        Ok(Some(pairs))
    }
    /// `None` or a vector of floats; its length and values are the core's to check (a
    /// `SettingsError` naming the joint).
    pub(super) fn acceleration_limits(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
        if obj.is_none() {
            return Ok(None);
        }
        let floats = convert::any_floats(obj, "acceleration_limits")?;
        if floats.shape.len() != 1 {
            return Err(crate::errors::ArgumentError::Shape {
                name: "acceleration_limits",
                expected: "(dof,)".into(),
                got: floats.shape,
            }
            .into());
        }
        Ok(Some(floats.values))
    }
    /// `None` (one per core) or a count in `1..=MAX_THREADS`.
    pub(super) fn threads(obj: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
        if obj.is_none() {
            return Ok(None);
        }
        convert::count(obj, "threads", rnnik_core::tracking::MAX_THREADS).map(Some)
    }
}

/// Refuses a configuration that puts a link end beyond the scale of every geometry query
/// (a prismatic joint far out, say), naming the link; the kinematics are left at `q`.
fn check_link_scale(robot: &Robot, kinematics: &mut KinematicsData, q: &[f64]) -> Result<(), rnnik_core::InputError> {
    forward_kinematics(robot, kinematics, q);
    for segment in robot.segments().iter().chain(robot.base_column()) {
        for end in [&segment.start, &segment.end] {
            let point = point_position(kinematics, end);
            if let Some(&value) = point.iter().find(|v| v.is_nan() || v.abs() > MAX_COORDINATE) {
                let what = format!("puts link `{}` at the coordinate", segment.name);
                return Err(rnnik_core::InputError::OutOfScale { name: "q", row: None, what, value });
            }
        }
    }
    Ok(())
}

impl PySolver {
    /// Checks every row of a stack of configurations (`q0s`, `qs`) against the joint limits,
    /// naming the row; with `stacked` false, `values` is one configuration.
    fn check_rows(&self, name: &'static str, values: &[f64], stacked: bool) -> PyResult<()> {
        let robot = self.solver.robot();
        let dof = robot.dof();
        if !stacked {
            return robot.check_configuration(name, values).map_err(|e| BindingError::from(e).into());
        }
        for (row, q) in values.chunks_exact(dof).enumerate() {
            robot.check_configuration(name, q).map_err(|e| BindingError::from(e.in_row(row)))?;
        }
        Ok(())
    }

    /// The Python object around a core solver.
    fn wrap(py: Python<'_>, solver: Solver, link_radius: f64) -> PyResult<Self> {
        let robot = Py::new(py, PyRobot { inner: solver.robot().clone() })?;
        let obstacles = solver.problem().obstacles().to_vec();
        let cache = Mutex::new((solver.workspace(), solver.empty_solution()));
        Ok(Self { solver, robot, obstacles, link_radius, cache })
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
        pair_clearances = true,
        orientation_weights = None,
        orientation_tol = 1e-9,
        restarts = 0,
        seed = 0,
        self_collision = false,
        self_margin = 0.01,
        ignore_pairs = None,
        swept_check = false,
        acceleration_limits = None,
        posture_weight = 0.0,
        posture = None,
        least_motion_weight = 0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: &Bound<'_, PyAny>,
        obstacles: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = setting::safety_margin)] safety_margin: f64,
        #[pyo3(from_py_with = setting::link_radius)] link_radius: f64,
        #[pyo3(from_py_with = setting::integrator)] integrator: &'static str,
        #[pyo3(from_py_with = setting::gain)] gain: f64,
        #[pyo3(from_py_with = setting::alpha)] alpha: f64,
        #[pyo3(from_py_with = setting::tol)] tol: f64,
        #[pyo3(from_py_with = setting::position_tol)] position_tol: f64,
        #[pyo3(from_py_with = setting::max_steps)] max_steps: usize,
        #[pyo3(from_py_with = setting::max_rhs_evals)] max_rhs_evals: usize,
        #[pyo3(from_py_with = setting::pair_clearances)] pair_clearances: bool,
        #[pyo3(from_py_with = setting::orientation_weights)] orientation_weights: Option<[f64; 3]>,
        #[pyo3(from_py_with = setting::orientation_tol)] orientation_tol: f64,
        #[pyo3(from_py_with = setting::restarts)] restarts: usize,
        #[pyo3(from_py_with = setting::seed)] seed: u64,
        #[pyo3(from_py_with = setting::self_collision)] self_collision: bool,
        #[pyo3(from_py_with = setting::self_margin)] self_margin: f64,
        #[pyo3(from_py_with = setting::ignore_pairs)] ignore_pairs: Option<Vec<(String, String)>>,
        #[pyo3(from_py_with = setting::swept_check)] swept_check: bool,
        #[pyo3(from_py_with = setting::acceleration_limits)] acceleration_limits: Option<Vec<f64>>,
        #[pyo3(from_py_with = setting::posture_weight)] posture_weight: f64,
        #[pyo3(from_py_with = setting::posture)] posture: Option<Vec<f64>>,
        #[pyo3(from_py_with = setting::least_motion_weight)] least_motion_weight: f64,
    ) -> PyResult<Self> {
        let obstacles = match obstacles {
            Some(o) => obstacles::from_python(o, "obstacles")?,
            None => Vec::new(),
        };
        let kind = IntegratorKind::from_name(integrator).map_err(BindingError::from)?;
        let orientation_weights = match orientation_weights {
            Some(weights) => OrientationWeights::new(weights).map_err(BindingError::from)?,
            None => OrientationWeights::default(),
        };
        let settings = SolverSettings {
            gain,
            alpha,
            safety_margin,
            orientation_weights,
            restarts,
            seed,
            self_collision,
            self_margin,
            swept_check,
            integrator: IntegratorSettings {
                kind,
                tol,
                position_tol,
                orientation_tol,
                max_steps,
                max_rhs_evals,
                ..IntegratorSettings::default()
            },
            pair_clearances,
            acceleration_limits,
            objectives: rnnik_core::problem::Objectives { posture_weight, posture, least_motion_weight },
            ..SolverSettings::default()
        };
        let robot = robot.cast::<PyRobot>().map_err(|_| {
            let got = robot.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            ArgumentError::Type { name: "robot", expected: "an rnnik.Robot", got, setting: false }
        })?;
        let mut model: Robot = robot.get().inner.clone();
        // 0 keeps the robot's own radii (set with Robot.with_link_radius, say); a negative or
        // NaN value goes to the core, which names it.
        if link_radius != 0.0 {
            model.set_link_radius(link_radius).map_err(BindingError::from)?;
        }
        let solver = guarded(|| {
            Solver::with_ignored_pairs(model, obstacles, settings, ignore_pairs.unwrap_or_default())
                .map_err(BindingError::from)
        })?;
        Self::wrap(py, solver, link_radius)
    }

    /// The core's default of every setting the constructor takes a number, a name or a flag
    /// for: its signature's literal defaults must equal these (the tests check it), so
    /// `help(Solver)` shows the values the core would pick.
    #[classattr]
    #[pyo3(name = "_DEFAULTS")]
    fn defaults(py: Python<'_>) -> PyResult<Py<pyo3::types::PyDict>> {
        let settings = SolverSettings::default();
        let integrator = &settings.integrator;
        let dict = pyo3::types::PyDict::new(py);
        dict.set_item("safety_margin", settings.safety_margin)?;
        dict.set_item("integrator", integrator.kind.as_str())?;
        dict.set_item("gain", settings.gain)?;
        dict.set_item("alpha", settings.alpha)?;
        dict.set_item("tol", integrator.tol)?;
        dict.set_item("position_tol", integrator.position_tol)?;
        dict.set_item("max_steps", integrator.max_steps)?;
        dict.set_item("max_rhs_evals", integrator.max_rhs_evals)?;
        dict.set_item("pair_clearances", settings.pair_clearances)?;
        dict.set_item("orientation_tol", integrator.orientation_tol)?;
        dict.set_item("restarts", settings.restarts)?;
        dict.set_item("seed", settings.seed)?;
        dict.set_item("self_collision", settings.self_collision)?;
        dict.set_item("self_margin", settings.self_margin)?;
        dict.set_item("swept_check", settings.swept_check)?;
        dict.set_item("posture_weight", settings.objectives.posture_weight)?;
        dict.set_item("least_motion_weight", settings.objectives.least_motion_weight)?;
        Ok(dict.unbind())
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
        let solution = interrupt::run(py, None, interrupt::Work::Inline, |token| {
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
        let trajectory = interrupt::run(py, bar, interrupt::Work::Inline, |token| {
            self.with_workspace(token, |solver, workspace, _| {
                // Empty: `track_with` sizes it, fallibly (a `MemoryError` rather than an abort).
                let mut out = Trajectory::with_capacity(0, 0, 0);
                solver.track_with(workspace, &waypoints, &q0, dt, &mut out)?;
                Ok(out)
            })
        })?;
        Ok(PyTrajectory { inner: trajectory })
    }

    /// Plans the whole path: joint values for every waypoint within the tolerances, every joint
    /// step within `max_joint_step` (or the speed limits times `dt`), every clearance kept and
    /// every motion between waypoints certified clear, or an honest report of why none was
    /// found.
    ///
    /// The search: distinct IK solutions of waypoint 0 (or `q0`) tracked forward in parallel;
    /// where every branch has died, fresh IK solutions at the furthest waypoint reached, tracked
    /// backwards to waypoint 0 and then forwards; of the whole branches, the shortest joint path.
    /// Deterministic for a seed, bounded by the caps.
    ///
    /// Args:
    ///     targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses;
    ///         N >= 2.
    ///     q0 (array_like | None): where the path starts, shape (dof,); None: anywhere.
    ///     max_joint_step (float | array_like | None): the largest step of each joint between
    ///         waypoints, rad or m, > 0 (one value for every joint, or shape (dof,)); None: the
    ///         speed limits times `dt`.
    ///     dt (float | None): time between waypoints, s, > 0; needed without `max_joint_step`.
    ///     seed (int): the seed of the starts.
    ///     branches (int): the most distinct starts at waypoint 0, >= 1.
    ///     start_attempts (int): cold solves tried at waypoint 0, >= 1.
    ///     reseeds (int): fresh IK solutions tried per re-seeding round.
    ///     max_recoveries (int): re-seeding rounds, at most.
    ///     threads (int | None): worker threads for the branches; None: one per core.
    ///     progress (bool): draw a progress bar on stderr (only when stderr is a terminal).
    ///
    /// Returns:
    ///     Plan: `valid`, `trajectory` and `report`.
    ///
    /// Raises:
    ///     InputError: fewer than 2 waypoints, a wrong shape, a non-finite value, q0 outside the
    ///         limits, a step limit that is not > 0, or neither a step limit nor dt.
    ///     SettingsError: a cap of 0, or threads out of range.
    ///     KeyboardInterrupt: Ctrl-C during the call.
    #[pyo3(signature = (
        targets, q0 = None, max_joint_step = None, dt = None, seed = 0, branches = 8, start_attempts = 64,
        reseeds = 16, max_recoveries = 16, threads = None, progress = false
    ))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        q0: Option<&Bound<'_, PyAny>>,
        max_joint_step: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
        seed: u64,
        branches: usize,
        start_attempts: usize,
        reseeds: usize,
        max_recoveries: usize,
        #[pyo3(from_py_with = setting::threads)] threads: Option<usize>,
        progress: bool,
    ) -> PyResult<crate::plan::PyPlan> {
        let targets = targets::targets(targets, "targets")?;
        let dof = self.solver.robot().dof();
        let q0 = q0.filter(|q| !q.is_none()).map(|q| convert::vector(q, "q0", dof)).transpose()?;
        let max_joint_step = match max_joint_step.filter(|s| !s.is_none()) {
            Some(step) => match step.extract::<f64>() {
                Ok(value) => Some(vec![value; dof]),
                Err(_) => Some(convert::vector(step, "max_joint_step", dof)?),
            },
            None => None,
        };
        let settings = rnnik_core::PlanSettings {
            max_joint_step,
            dt,
            seed,
            branches,
            start_attempts,
            reseeds,
            max_recoveries,
            threads,
            ..Default::default()
        };
        let total = targets.len() * (branches + 1);
        let bar = progress.then_some(interrupt::Progress { total, label: "plan" });
        let plan = interrupt::run(py, bar, interrupt::Work::Workers, |token| {
            Ok(self.solver.plan(&targets, q0.as_deref(), &settings, Some(token))?)
        })?;
        let trajectory = Py::new(py, PyTrajectory { inner: plan.trajectory })?;
        Ok(crate::plan::PyPlan { trajectory, valid: plan.valid, report: plan.report })
    }

    /// Solves every target independently (cold, with the solver's restarts), in parallel.
    ///
    /// Results come in input order and equal those of solving one by one, whatever the thread
    /// count or batch split.
    ///
    /// Args:
    ///     targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
    ///     q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
    ///     threads (int | None): worker threads, 1 to 1024 (never more are started than there
    ///         are targets); None: one per core.
    ///     progress (bool): draw a progress bar on stderr while it runs (only when stderr is a
    ///         terminal).
    ///
    /// Returns:
    ///     list of Solution: one per target.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, a start outside the limits.
    ///     SettingsError: threads is not an int in 1..=1024.
    ///     KeyboardInterrupt: Ctrl-C during the call (every worker stops within a solve).
    #[pyo3(signature = (targets, q0s, threads = None, progress = false))]
    fn solve_many(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        q0s: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = setting::threads)] threads: Option<usize>,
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
        self.check_rows("q0s", &q0s, rows.is_some())?;
        let bar = progress.then_some(interrupt::Progress { total: targets.len(), label: "solve_many" });
        let solutions = interrupt::run(py, bar, interrupt::Work::Workers, |token| {
            Ok(self.solver.solve_many_with(&targets, &q0s, threads, Some(token))?)
        })?;
        Ok(solutions.into_iter().map(|inner| PySolution { inner }).collect())
    }

    /// Signed clearance of every pair at a configuration.
    ///
    /// Measures any path against this solver's obstacles, e.g. one planned without them; the
    /// joint values need not lie inside the limits.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (m,) (or (N, m)), m, in `Solver.pairs` order.
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, or a configuration that puts a link
    ///         beyond +-1e6 m (naming its row).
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
                let q = &values[k * dof..(k + 1) * dof];
                check_link_scale(problem.robot(), &mut kinematics, q).map_err(|e| {
                    BindingError::from(match rows {
                        Some(_) => e.in_row(k),
                        None => e,
                    })
                })?;
                problem.clearances(&mut kinematics, q, &mut clearances);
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
        self.obstacles.iter().map(|o| obstacles::to_python(py, o)).collect()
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

    /// Whether trajectories keep the clearance and multiplier of every pair (bool).
    #[getter]
    fn pair_clearances(&self) -> bool {
        self.solver.settings().pair_clearances
    }

    /// Number of constraints, one per pair (int).
    #[getter]
    fn constraint_count(&self) -> usize {
        self.solver.problem().constraint_count()
    }

    /// The clearance constraints: one `(link, other)` pair of names per constraint, in the order
    /// of every per-pair array (`clearances`, `multipliers`): first each link segment against
    /// each obstacle within the arm's reach (named, or `obstacle<i>`), link by link; then, with
    /// self-collision, the pairs of links (`base` the base column) that can come apart.
    /// `pair_kinds` tells the two apart.
    #[getter]
    fn pairs(&self) -> Vec<(String, String)> {
        self.solver.problem().pair_names()
    }

    /// The kind of each pair, in `pairs` order: `"link_obstacle"` or `"link_link"`.
    #[getter]
    fn pair_kinds(&self) -> Vec<&'static str> {
        self.solver.problem().pairs().iter().map(|pair| pair.kind()).collect()
    }

    /// The pairs left out: `(body, body, reason)` with reason `"out_of_reach"` (an obstacle no
    /// configuration brings near: beyond the chain's length from the base), `"adjacent"` (two
    /// links that share a joint), `"never_apart"` (two links that overlap at every one of a fixed
    /// set of sampled configurations, decided without the margin, so `self_margin` never removes
    /// a pair) or `"ignored"` (in `ignore_pairs`).
    #[getter]
    fn excluded_pairs(&self) -> Vec<(String, String, &'static str)> {
        let problem = self.solver.problem();
        problem
            .excluded_pairs()
            .iter()
            .map(|(pair, why)| {
                let (a, b) = problem.pair_name(pair);
                (a, b, why.as_str())
            })
            .collect()
    }

    /// Whether the arm's own links are kept apart (bool).
    #[getter]
    fn self_collision(&self) -> bool {
        self.solver.settings().self_collision
    }

    /// Clearance kept between the arm's links (float), m.
    #[getter]
    fn self_margin(&self) -> f64 {
        self.solver.settings().self_margin
    }

    /// Whether tracks certify the clearance between waypoints (bool).
    #[getter]
    fn swept_check(&self) -> bool {
        self.solver.settings().swept_check
    }

    /// Certifies the clearance (obstacles and self) along each straight joint-space motion of a
    /// path, as `track` does with `swept_check=True`.
    ///
    /// Args:
    ///     qs (array_like): joint values, shape (N, dof) (a stack, even of one row), rad or m,
    ///         inside the limits.
    ///
    /// Returns:
    ///     tuple[numpy.ndarray, list of str]: for each of the N - 1 motions, the certified lower
    ///     bound of every clearance along it (m, in every status; negative for `"contact"`),
    ///     and its status `"clear"`, `"contact"` or `"undecided"`.
    ///
    /// Raises:
    ///     InputError: a shape other than (N, dof), a non-finite value or a configuration outside
    ///         the limits (naming its row).
    #[pyo3(signature = (qs))]
    fn certify_path<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, numpy::PyArray1<f64>>, Vec<&'static str>)> {
        let dof = self.solver.robot().dof();
        let floats = convert::floats(qs, "qs")?;
        if !matches!(floats.shape.as_slice(), [_, n] if *n == dof) {
            return Err(ArgumentError::Shape { name: "qs", expected: format!("(N, {dof})"), got: floats.shape }.into());
        }
        let values = floats.values;
        self.check_rows("qs", &values, true)?;
        let reports = interrupt::run(py, None, interrupt::Work::Inline, |_| Ok(self.solver.certify_path(&values)?))?;
        let bounds: Vec<f64> = reports.iter().map(|r| r.bound).collect();
        Ok((convert::array1(py, &bounds), reports.iter().map(|r| r.status.as_str()).collect()))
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

    /// Every joint's acceleration limit a track keeps (float array (dof,), rad/s^2 or m/s^2),
    /// or None without acceleration limits.
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        self.solver.acceleration_limits().map(|a| convert::array1(py, a))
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
            self.obstacles.iter().map(obstacles::obstacle_repr).collect::<Vec<_>>().join(", "),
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

    /// Checks a batch as `solve_many` does, without solving: the same conversion, the same
    /// checks, the same errors. Lets a caller that splits the batch (`rnnik.distributed`) reject
    /// bad input before any part of it runs.
    ///
    /// Args:
    ///     targets (array_like): shape (N, 3), positions (m, world frame), or (N, 4, 4), poses.
    ///     q0s (array_like): one start for all, shape (dof,), or one per target, shape (N, dof).
    ///
    /// Raises:
    ///     InputError: a wrong shape, a non-finite value, or a start outside the limits.
    #[pyo3(signature = (targets, q0s))]
    fn check_batch(&self, targets: &Bound<'_, PyAny>, q0s: &Bound<'_, PyAny>) -> PyResult<()> {
        let targets = targets::targets(targets, "targets")?;
        let dof = self.solver.robot().dof();
        let (rows, q0s) = convert::vector_or_stack(q0s, "q0s", dof)?;
        if let Some(rows) = rows
            && rows != targets.len()
        {
            let expected = format!("({dof},) or ({}, {dof})", targets.len());
            return Err(ArgumentError::Shape { name: "q0s", expected, got: vec![rows, dof] }.into());
        }
        self.check_rows("q0s", &q0s, rows.is_some())?;
        guarded(|| self.solver.check_batch(&targets, &q0s).map_err(BindingError::from))?;
        Ok(())
    }
}
