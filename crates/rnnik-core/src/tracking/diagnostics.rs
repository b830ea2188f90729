//! The evidence of one solve, shared by a [`Solution`](super::Solution) and every waypoint of a
//! [`Trajectory`](super::Trajectory).
//!
//! A new diagnostic is a field of [`Diagnostics`] (with its [`Default`]) and one entry in
//! [`with_diagnostic_fields!`](crate::with_diagnostic_fields): that list is the one source of
//! every view of the record (the Python `Solution` getters, the `Trajectory` columns, the table
//! [`DIAGNOSTIC_FIELDS`] the viewer and the stub generator read).

use super::status::Status;
use super::swept::{SweptReport, SweptStatus};
use crate::Real;
use crate::integrate::{Statistics, StopReason};

/// What a solve reached and how: its status, the errors, the clearances and the KKT measures of
/// the equilibrium, and what it cost.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// The outcome; only [`Status::Converged`] is success.
    pub status: Status,
    /// Why the integrator stopped (the last attempt's reason).
    pub stop: StopReason,
    /// Distance from the tool to the target position (m).
    pub position_error: Real,
    /// Angle between the tool's and the target's orientation (rad; of the constrained axis when
    /// one tool axis is free); 0 for a position target.
    pub orientation_error: Real,
    /// Smallest signed clearance of any link to any obstacle (m); `inf` without obstacles. The
    /// constraints hold when it is >= the safety margin.
    pub min_clearance: Real,
    /// Smallest signed clearance between two of the arm's links (m); `inf` without
    /// self-collision.
    pub min_self_clearance: Real,
    /// The network residual at the end: `|| [P(x - alpha F) - x ; (y + alpha g)^+ - y] || / alpha`.
    pub residual: Real,
    /// KKT stationarity: `|| x - P_Omega(x - grad L) ||` with `grad L = grad f + G^T y` (m^2 scale).
    pub stationarity: Real,
    /// Largest constraint violation `max(0, max_j g_j)` (m).
    pub max_violation: Real,
    /// Complementarity `max_j y_j |g_j|`.
    pub complementarity: Real,
    /// How many constraints are active (`g >= -active_tol`).
    pub active_constraints: usize,
    /// Certified lower bound of every clearance (obstacles and self, m) along the straight
    /// joint-space motion from the previous waypoint (the start for the first) to this one, when
    /// [`SolverSettings::swept_check`](super::SolverSettings::swept_check) is on; NaN otherwise.
    /// A lower bound in every status (negative for [`SweptStatus::Contact`]).
    pub swept_clearance: Real,
    /// What that check found ([`SweptStatus::Off`] without it).
    pub swept_status: SweptStatus,
    /// The smallest clearance the check sampled along that motion (m): the motion comes this
    /// close, so its true minimum lies between `swept_clearance` and this. NaN without the check.
    pub swept_witness_clearance: Real,
    /// Where that sample lies along the motion, a fraction in [0, 1] (0 the previous waypoint,
    /// 1 this one). NaN without the check, or without pairs.
    pub swept_witness: Real,
    /// Integrator counters, summed over every attempt.
    pub stats: Statistics,
    /// Attempts made: 1, plus the restarts used ([`SolverSettings::restarts`](super::SolverSettings::restarts)).
    pub attempts: usize,
    /// Wall time of the solve (s; the swept check's time is not in it); the only field that
    /// varies between identical runs.
    pub solve_time: Real,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            status: Status::StepCap,
            stop: StopReason::StepCap,
            position_error: Real::INFINITY,
            orientation_error: Real::INFINITY,
            min_clearance: Real::INFINITY,
            min_self_clearance: Real::INFINITY,
            residual: Real::INFINITY,
            stationarity: Real::INFINITY,
            max_violation: 0.0,
            complementarity: 0.0,
            active_constraints: 0,
            swept_clearance: Real::NAN,
            swept_status: SweptStatus::Off,
            swept_witness_clearance: Real::NAN,
            swept_witness: Real::NAN,
            stats: Statistics::default(),
            attempts: 0,
            solve_time: 0.0,
        }
    }
}

/// What a diagnostic holds, as the views of the record see it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiagnosticKind {
    /// A flag.
    Bool,
    /// A count.
    Int,
    /// A real number.
    Float,
    /// One of a fixed set of names.
    Text,
}

impl DiagnosticKind {
    /// `"bool"`, `"int"`, `"float"` or `"str"`: the Python type of one value.
    pub const fn as_str(self) -> &'static str {
        match self {
            DiagnosticKind::Bool => "bool",
            DiagnosticKind::Int => "int",
            DiagnosticKind::Float => "float",
            DiagnosticKind::Text => "str",
        }
    }
}

/// A type one diagnostic value may have, with its [`DiagnosticKind`].
pub trait DiagnosticValue: Copy {
    /// The kind of every value of this type.
    const KIND: DiagnosticKind;
}

impl DiagnosticValue for bool {
    const KIND: DiagnosticKind = DiagnosticKind::Bool;
}

impl DiagnosticValue for usize {
    const KIND: DiagnosticKind = DiagnosticKind::Int;
}

impl DiagnosticValue for Real {
    const KIND: DiagnosticKind = DiagnosticKind::Float;
}

impl DiagnosticValue for &'static str {
    const KIND: DiagnosticKind = DiagnosticKind::Text;
}

/// One entry of [`DIAGNOSTIC_FIELDS`]: a value every solve reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DiagnosticField {
    /// The name of its getter and column.
    pub name: &'static str,
    /// The type of its values.
    pub kind: DiagnosticKind,
    /// Its unit (`"m"`, `"rad"`, `"s"`), empty for a count, a flag, a name or a scale-free value.
    pub unit: &'static str,
    /// What it means, for a single solve.
    pub doc: &'static str,
}

/// Expands `$callback! { { extra tokens } entries }`, one entry a diagnostic in the form
/// `name: Type = |d| value, "unit", "doc";` where `d` is a `&Diagnostics` and `Type` a
/// [`DiagnosticValue`]. The `{ ... }` group passes through untouched, so a callback that emits a
/// whole `impl` block can take the block's other items with it.
///
/// Docs are written for Python readers (units spelled out, `Solver` argument names); a column's
/// doc is the entry's, per waypoint.
#[macro_export]
macro_rules! with_diagnostic_fields {
    ($callback:ident { $($extra:tt)* }) => {
        $callback! {
            { $($extra)* }
            converged: bool = |d| d.converged(), "",
                "Whether the status is `\"converged\"`.";
            status: &'static str = |d| d.status.as_str(), "",
                "The outcome: `\"converged\"`, `\"target_not_reached\"`, `\"step_cap\"`, `\"stalled\"` or `\"infeasible\"`; only `\"converged\"` is success.";
            stop_reason: &'static str = |d| d.stop.as_str(), "",
                "Why the integrator stopped (the last attempt's reason): `\"converged\"`, `\"equilibrium\"`, `\"singular\"`, `\"step_cap\"`, `\"evaluation_cap\"`, `\"stalled\"` or `\"cancelled\"`; or `\"limits_infeasible\"` when the waypoint's limits admit no configuration (an acceleration limit that cannot stop a joint before its position limit).";
            position_error: f64 = |d| d.position_error, "m",
                "Distance from the tool to the target position, m.";
            orientation_error: f64 = |d| d.orientation_error, "rad",
                "Angle between the tool's and the target's orientation, rad (of the constrained axis when one tool axis is free); 0 for a position target.";
            min_clearance: f64 = |d| d.min_clearance, "m",
                "Smallest signed clearance of any link to any obstacle, m; `inf` without obstacles. The constraints hold when it is >= the safety margin.";
            min_self_clearance: f64 = |d| d.min_self_clearance, "m",
                "Smallest signed clearance between two of the arm's links, m; `inf` without self-collision.";
            residual: f64 = |d| d.residual, "",
                "The network residual at the end (m^2 scale).";
            stationarity: f64 = |d| d.stationarity, "",
                "KKT stationarity `|| x - P(x - grad L) ||` at the end (m^2 scale).";
            max_violation: f64 = |d| d.max_violation, "m",
                "Largest constraint violation `max(0, max_j g_j)`, m.";
            complementarity: f64 = |d| d.complementarity, "",
                "Complementarity `max_j y_j |g_j|`.";
            active_constraints: usize = |d| d.active_constraints, "",
                "Number of active constraints (clearance within 1e-6 m of the margin or below it).";
            swept_clearance: f64 = |d| d.swept_clearance, "m",
                "Certified lower bound of every clearance (obstacles and self), m, along the straight joint-space motion from the previous waypoint (the start for the first) to this one; NaN without `swept_check` and for a single solve. A lower bound in every status: negative for `\"contact\"` and `\"undecided\"`.";
            swept_status: &'static str = |d| d.swept_status.as_str(), "",
                "What the swept check found for that motion: `\"clear\"`, `\"contact\"`, `\"undecided\"` or `\"off\"` (without `swept_check`).";
            swept_witness_clearance: f64 = |d| d.swept_witness_clearance, "m",
                "The smallest clearance the swept check sampled along that motion, m: the motion comes this close, so its true minimum lies between `swept_clearance` and this. NaN without the check.";
            swept_witness: f64 = |d| d.swept_witness, "",
                "Where that sample lies along the motion, a fraction in [0, 1] (0 the previous waypoint, 1 this one); NaN without the check, or without pairs.";
            steps: usize = |d| d.stats.steps, "",
                "Accepted integrator steps, summed over every attempt.";
            rejected_steps: usize = |d| d.stats.rejected, "",
                "Rejected integrator steps, summed over every attempt.";
            rhs_evals: usize = |d| d.stats.rhs_evals, "",
                "Right-hand-side evaluations, summed over every attempt.";
            jacobian_evals: usize = |d| d.stats.jacobian_evals, "",
                "Jacobian evaluations and factorisations, summed over every attempt (0 for dopri5).";
            attempts: usize = |d| d.attempts, "",
                "Attempts made: 1, plus the restarts used.";
            solve_time: f64 = |d| d.solve_time, "s",
                "Wall time of the solve, s (the swept check's time is not in it): the only field that varies between identical runs.";
        }
    };
}

macro_rules! field_table {
    ({} $($name:ident: $ty:ty = |$d:ident| $get:expr, $unit:literal, $doc:literal;)*) => {
        /// Every diagnostic, in the order of [`with_diagnostic_fields!`](crate::with_diagnostic_fields).
        pub const DIAGNOSTIC_FIELDS: &[DiagnosticField] = &[$(DiagnosticField {
            name: stringify!($name),
            kind: <$ty as DiagnosticValue>::KIND,
            unit: $unit,
            doc: $doc,
        }),*];

    };
}

crate::with_diagnostic_fields!(field_table {});

impl Diagnostics {
    /// Whether the status is [`Status::Converged`].
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }

    /// Records what the swept check of the motion into this waypoint found.
    pub fn record_swept(&mut self, report: &SweptReport) {
        self.swept_clearance = report.bound;
        self.swept_status = report.status;
        self.swept_witness_clearance = report.witness_clearance;
        self.swept_witness = report.witness;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_diagnostic_has_a_unique_name_a_doc_and_a_known_unit() {
        let mut names: Vec<&str> = DIAGNOSTIC_FIELDS.iter().map(|f| f.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), DIAGNOSTIC_FIELDS.len(), "a diagnostic name is listed twice");
        for field in DIAGNOSTIC_FIELDS {
            assert!(field.doc.ends_with('.'), "{}: the doc is a sentence", field.name);
            assert!(["", "m", "rad", "s"].contains(&field.unit), "{}: unit {:?}", field.name, field.unit);
        }
    }

    #[test]
    fn the_table_reads_the_record() {
        let kinds: Vec<(&str, &str)> = DIAGNOSTIC_FIELDS.iter().map(|f| (f.name, f.kind.as_str())).collect();
        for expected in [("converged", "bool"), ("status", "str"), ("position_error", "float"), ("steps", "int")] {
            assert!(kinds.contains(&expected), "{expected:?} in {kinds:?}");
        }
        // Every field of the record is reported, by its own name or the name its view gives it.
        let serde_json::Value::Object(record) = serde_json::to_value(Diagnostics::default()).unwrap() else {
            panic!("the record serialises as a map");
        };
        let renamed = [("stop", "stop_reason"), ("stats", "steps")];
        for key in record.keys() {
            let name = renamed.iter().find(|(field, _)| field == key).map_or(key.as_str(), |(_, name)| name);
            assert!(
                kinds.iter().any(|(n, _)| *n == name),
                "record field `{key}` has no entry in with_diagnostic_fields!"
            );
        }
    }
}
