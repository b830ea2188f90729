//! The result of `Solver.plan`: the trajectory, whether it is valid, and the search's report.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rnnik_core::tracking::{BranchOrigin, PlanReport};

use crate::results::PyTrajectory;

/// A planned path: the trajectory (the chosen path, or the branch that got furthest when none is
/// whole), whether the whole path meets the contract, and what the search tried.
#[pyclass(name = "Plan", module = "rnnik._rnnik", frozen)]
pub struct PyPlan {
    pub(crate) trajectory: Py<PyTrajectory>,
    pub(crate) valid: bool,
    pub(crate) report: PlanReport,
}

#[pymethods]
impl PyPlan {
    /// The path: one row per waypoint, with the diagnostics of a final forward pass over it
    /// (fewer rows than waypoints when no path was found: the branch that got furthest).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Py<PyTrajectory> {
        self.trajectory.clone_ref(py)
    }

    /// Whether the whole path meets the contract: every waypoint converged within its
    /// tolerances with every clearance kept, every joint step within the limit, every motion
    /// between waypoints certified clear.
    #[getter]
    fn valid(&self) -> bool {
        self.valid
    }

    /// What the search tried, as a dict: `branches` (a list of dicts with `origin` ("start" or
    /// "reseed"), `reseeded_at` (int | None), `died_at` (int | None), `cause` (str | None),
    /// `length` (joint path length, rad or m)), `cold_solves`, `recoveries`,
    /// `waypoints_solved`, `chosen` (index into `branches` | None), `cost` (the chosen path's
    /// length; inf without one) and `reason` (why no path was found | None).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.report;
        let branches = PyList::empty(py);
        for b in &r.branches {
            let d = PyDict::new(py);
            let (origin, at) = match b.origin {
                BranchOrigin::Start => ("start", None),
                BranchOrigin::Reseed(k) => ("reseed", Some(k)),
            };
            d.set_item("origin", origin)?;
            d.set_item("reseeded_at", at)?;
            d.set_item("died_at", b.died_at)?;
            d.set_item("cause", b.cause.as_deref())?;
            d.set_item("length", b.length)?;
            branches.append(d)?;
        }
        let d = PyDict::new(py);
        d.set_item("branches", branches)?;
        d.set_item("cold_solves", r.cold_solves)?;
        d.set_item("recoveries", r.recoveries)?;
        d.set_item("waypoints_solved", r.waypoints_solved)?;
        d.set_item("chosen", r.chosen)?;
        d.set_item("cost", r.cost)?;
        d.set_item("reason", r.reason.as_deref())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        let valid = if self.valid { "True" } else { "False" };
        match &r.reason {
            None => format!("Plan(valid={valid}, cost={:.4}, branches={})", r.cost, r.branches.len()),
            Some(reason) => format!("Plan(valid={valid}, branches={}, reason={reason:?})", r.branches.len()),
        }
    }
}
