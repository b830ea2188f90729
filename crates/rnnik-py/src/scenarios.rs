//! The paper's scenarios, handed to `rnnik.scenarios` as plain data.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use rnnik_core::{Scenario, Target, paper_circle, paper_circle_pose, paper_rectangle};

use crate::convert;
use crate::errors::ArgumentError;
use crate::obstacles;
use crate::robot::PyRobot;

/// The data of a scenario (`"circle"`, `"rectangle"` or `"circle_pose"`) as a dict: `name`,
/// `robot`, `obstacles`, `waypoints` (the targets: (N, 3) positions, or (N, 4, 4) poses),
/// `positions` (N, 3), `q0` (dof,), `dt` and `safety_margin`.
#[pyfunction]
#[pyo3(signature = (name))]
pub(crate) fn _paper_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let scenario: Scenario = match name {
        "circle" => paper_circle(),
        "rectangle" => paper_rectangle(),
        "circle_pose" => paper_circle_pose(),
        other => {
            let reason = format!("unknown scenario `{other}` (known: circle, rectangle, circle_pose)");
            return Err(ArgumentError::Invalid { name: "name", reason }.into());
        }
    };
    let obstacles = scenario.obstacles.iter().map(|o| obstacles::to_python(py, o)).collect::<PyResult<Vec<_>>>()?;
    let positions: Vec<f64> = scenario.waypoints.iter().flat_map(|p| p.coords.iter().copied()).collect();
    let count = scenario.waypoints.len();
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
    Ok(dict)
}
