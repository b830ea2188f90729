//! The paper's scenarios, handed to `rnnik.scenarios` as plain data.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use rnnik_core::{Scenario, paper_circle, paper_rectangle};

use crate::convert;
use crate::errors::ArgumentError;
use crate::obstacles;
use crate::robot::PyRobot;

/// The data of a paper scenario (`"circle"` or `"rectangle"`) as a dict: `name`, `robot`,
/// `obstacles`, `waypoints` (N, 3), `q0` (dof,), `dt` and `safety_margin`.
#[pyfunction]
#[pyo3(signature = (name))]
pub(crate) fn _paper_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let scenario: Scenario = match name {
        "circle" => paper_circle(),
        "rectangle" => paper_rectangle(),
        other => {
            let reason = format!("unknown scenario `{other}` (known: circle, rectangle)");
            return Err(ArgumentError::Invalid { name: "name", reason }.into());
        }
    };
    let obstacles = scenario.obstacles.iter().map(|o| obstacles::to_python(py, o)).collect::<PyResult<Vec<_>>>()?;
    let waypoints: Vec<f64> = scenario.waypoints.iter().flat_map(|p| p.coords.iter().copied()).collect();
    let dict = PyDict::new(py);
    dict.set_item("name", scenario.name)?;
    dict.set_item("robot", PyRobot { inner: scenario.robot })?;
    dict.set_item("obstacles", obstacles)?;
    dict.set_item("waypoints", convert::array(py, &[scenario.waypoints.len(), 3], waypoints)?)?;
    dict.set_item("q0", convert::array1(py, &scenario.q0))?;
    dict.set_item("dt", scenario.dt)?;
    dict.set_item("safety_margin", scenario.safety_margin)?;
    Ok(dict)
}
