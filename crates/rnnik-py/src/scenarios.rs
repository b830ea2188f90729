//! The scenarios, handed to `rnnik.scenarios` as plain data, and their metrics for
//! `rnnik.metrics`, measured by the core.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use rnnik_core::scenarios::{MetricValue, ScenarioMetrics, panda_table, workcell};
use rnnik_core::{Scenario, Target, paper_circle, paper_circle_pose, paper_rectangle};

use crate::convert;
use crate::errors::{ArgumentError, BindingError};
use crate::obstacles;
use crate::results::PyTrajectory;
use crate::robot::PyRobot;
use crate::solver::PySolver;

/// The metrics of a scenario (`rnnik_core::scenarios::ScenarioMetrics`) as a dict in the core's
/// key order, NaN and infinite numbers as None: `trajectory` planned by `solver` from `q0` with
/// waypoints `dt` s apart, `unconstrained` the same targets planned without obstacles.
#[pyfunction]
#[pyo3(signature = (scenario, solver, q0, dt, trajectory, unconstrained))]
pub(crate) fn _scenario_metrics<'py>(
    py: Python<'py>,
    scenario: String,
    solver: &Bound<'py, PySolver>,
    q0: &Bound<'py, PyAny>,
    dt: f64,
    trajectory: &Bound<'py, PyTrajectory>,
    unconstrained: &Bound<'py, PyTrajectory>,
) -> PyResult<Bound<'py, PyDict>> {
    let solver = &solver.get().solver;
    let q0 = convert::vector(q0, "q0", solver.robot().dof())?;
    let (trajectory, unconstrained) = (&trajectory.get().inner, &unconstrained.get().inner);
    let metrics = ScenarioMetrics::measure(scenario, solver, &q0, dt, trajectory, unconstrained)
        .map_err(|e| PyErr::from(BindingError::from(e)))?;
    let finite = |value: f64| value.is_finite().then_some(value);
    let dict = PyDict::new(py);
    for (key, value) in metrics.entries() {
        match value {
            MetricValue::Text(text) => dict.set_item(key, text)?,
            MetricValue::Count(count) => dict.set_item(key, count)?,
            MetricValue::Number(number) => dict.set_item(key, finite(number))?,
            MetricValue::ByKind(by_kind) => {
                let inner = PyDict::new(py);
                for (kind, number) in by_kind {
                    inner.set_item(kind, finite(number))?;
                }
                dict.set_item(key, inner)?;
            }
        }
    }
    Ok(dict)
}

/// The data of a scenario (`"circle"`, `"rectangle"`, `"circle_pose"`, `"workcell"` or `"panda"`) as a
/// dict: `name`,
/// `robot`, `obstacles`, `waypoints` (the targets: (N, 3) positions, or (N, 4, 4) poses),
/// `positions` (N, 3), `q0` (dof,), `dt` and `safety_margin`.
#[pyfunction]
#[pyo3(signature = (name))]
pub(crate) fn _paper_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let scenario: Scenario = match name {
        "circle" => paper_circle(),
        "rectangle" => paper_rectangle(),
        "circle_pose" => paper_circle_pose(),
        "workcell" => workcell(),
        "panda" => panda_table(),
        other => {
            let reason = format!("unknown scenario `{other}` (known: circle, rectangle, circle_pose, workcell, panda)");
            return Err(ArgumentError::Invalid { name: "name", reason }.into());
        }
    };
    let obstacles = scenario.obstacles.iter().map(|o| obstacles::to_python(py, o)).collect::<PyResult<Vec<_>>>()?;
    let positions: Vec<f64> = scenario.positions.iter().flat_map(|p| p.coords.iter().copied()).collect();
    let count = scenario.positions.len();
    let waypoints = match scenario.orientation {
        None => convert::array(py, &[count, 3], positions.clone())?,
        Some(_) => {
            let mut values = Vec::with_capacity(16 * count);
            for target in scenario.targets() {
                if let Target::Pose(pose) = target {
                    let m = pose.to_homogeneous();
                    values.extend((0..4).flat_map(|i| (0..4).map(move |j| m[(i, j)])));
                }
            }
            convert::array(py, &[count, 4, 4], values)?
        }
    };
    let dict = PyDict::new(py);
    dict.set_item("name", scenario.name)?;
    dict.set_item("robot", PyRobot { inner: scenario.robot })?;
    dict.set_item("obstacles", obstacles)?;
    dict.set_item("waypoints", waypoints)?;
    dict.set_item("positions", convert::array(py, &[count, 3], positions)?)?;
    dict.set_item("q0", convert::array1(py, &scenario.q0))?;
    dict.set_item("dt", scenario.dt)?;
    dict.set_item("safety_margin", scenario.safety_margin)?;
    dict.set_item("orientation_weights", scenario.orientation_weights.to_vec())?;
    dict.set_item("self_collision", scenario.self_collision)?;
    Ok(dict)
}
