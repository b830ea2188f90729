//! Python bindings for rnnik: conversion, errors and GIL release only.
//!
//! The module is `rnnik._rnnik`; the Python package `rnnik` re-exports it and adds the pure
//! Python parts (scenarios, metrics, plots, CLI). Numpy arrays are read and made in
//! `convert`, every error becomes a Python exception in `errors`, and the solves release
//! the GIL.

mod convert;
mod errors;
mod interrupt;
mod obstacles;
mod plan;
mod results;
mod robot;
mod scenarios;
mod solver;
mod targets;
mod timing;

use pyo3::prelude::*;

/// rnnik's native core: robots, obstacles, the solver and its results.
#[pymodule]
fn _rnnik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    interrupt::install();
    m.add_function(wrap_pyfunction!(interrupt::_set_progress_factory, m)?)?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<obstacles::PyObstacle>()?;
    m.add_class::<obstacles::PySphere>()?;
    m.add_class::<obstacles::PyCapsule>()?;
    m.add_class::<obstacles::PyHalfSpace>()?;
    m.add_class::<obstacles::PyBox>()?;
    m.add_class::<obstacles::PyCylinder>()?;
    m.add_class::<obstacles::PyConvexHull>()?;
    m.add_class::<obstacles::PyTriMesh>()?;
    m.add_class::<obstacles::PyScene>()?;
    m.add_function(wrap_pyfunction!(obstacles::load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(obstacles::capsule_mesh, m)?)?;
    m.add_class::<solver::PySolver>()?;
    m.add_class::<results::PySolution>()?;
    m.add_class::<results::PyTrajectory>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<timing::PyTimedTrajectory>()?;
    m.add_function(wrap_pyfunction!(timing::retime, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios::_paper_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios::_scenario_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(targets::pose, m)?)?;
    m.add("PA10_URDF", rnnik_core::model::PA10_URDF)?;
    let statuses: Vec<&str> = rnnik_core::Status::ALL.iter().map(|s| s.as_str()).collect();
    m.add("STATUSES", pyo3::types::PyTuple::new(m.py(), statuses)?)?;
    let integrators: Vec<&str> = rnnik_core::IntegratorKind::ALL.iter().map(|k| k.as_str()).collect();
    m.add("INTEGRATORS", pyo3::types::PyTuple::new(m.py(), integrators)?)?;
    m.add("DIAGNOSTIC_FIELDS", results::diagnostic_fields(m.py())?)?;
    m.add("METRIC_KEYS", rnnik_core::scenarios::ScenarioMetrics::KEYS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
