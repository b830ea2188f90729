//! The problem's workspace: cost, constraints and derivatives at the last evaluated configuration.

use nalgebra::{DMatrix, DMatrixView, DVector, DVectorView, Point3, Rotation3};

use crate::Real;
use crate::kinematics::KinematicsData;

/// Everything [`Problem::evaluate`](super::Problem::evaluate) computes at one configuration,
/// allocated once. Read-only from outside the crate: it remembers the configuration it describes,
/// so a new target at the same configuration reuses the kinematics. Constraint `j` is the
/// problem's pair `j` ([`Problem::pairs`](super::Problem::pairs)).
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Joint frames of the configuration (its `jacobian` stays unfilled: the tasks build their
    /// rows from the frames).
    pub(crate) kinematics: KinematicsData,
    /// Tool position (world frame, m).
    pub(crate) position: Point3<Real>,
    /// Tool rotation (world frame).
    pub(crate) rotation: Rotation3<Real>,
    /// Rows of the stacked task residual for the last goal (3 for a position target and 6 for a
    /// pose with the default tasks).
    pub(crate) rows: usize,
    /// The stacked task residual (first `rows` entries; m), the tasks in the problem's order;
    /// as long as the most rows the tasks can give.
    pub(crate) residual: DVector<Real>,
    /// The stacked task Jacobian (first `rows` rows of as many as `residual` is long, dof
    /// columns), `r(q + dq) = r - J dq + ...`.
    pub(crate) task_jacobian: DMatrix<Real>,
    /// Rows each task gave for the last goal, in the problem's order (0: it did not apply).
    pub(crate) task_rows: Vec<usize>,
    /// Largest error of the position tasks: the distance from the tool to the target (m).
    pub(crate) position_error: Real,
    /// Largest error of the orientation tasks: the angle between the tool's and the target's
    /// orientation (rad; of the constrained axis when one axis is free); 0 for a position target.
    pub(crate) orientation_error: Real,
    /// Cost `f = |r|^2 / 2` (m^2).
    pub(crate) cost: Real,
    /// `grad f = -J^T r` (length `dof`).
    pub(crate) gradient: DVector<Real>,
    /// `g_j = safety_margin - clearance_j` (m); `g <= 0` is feasible.
    pub(crate) constraints: DVector<Real>,
    /// Signed clearance of each pair (m).
    pub(crate) clearances: DVector<Real>,
    /// The configuration this evaluation describes, and whether it holds derivatives: a new
    /// target at the same configuration (the next waypoint of a track) reuses the kinematics.
    pub(crate) evaluated_at: DVector<Real>,
    pub(crate) state: EvaluationState,
    /// Column `j` is `grad g_j` (dof x m): the transposed constraint Jacobian, filled when
    /// derivatives are asked for.
    pub(crate) constraint_gradients: DMatrix<Real>,
    /// End points of every link segment (and the base column, last) at the configuration
    /// (world frame, m).
    pub(crate) segment_points: Vec<(Point3<Real>, Point3<Real>)>,
    /// Each link body's world frame (empty for a robot of segments).
    pub(crate) body_frames: Vec<nalgebra::Isometry3<Real>>,
    /// How many of the pairs are link-obstacle pairs (the first ones); the rest are link-link.
    pub(crate) obstacle_pairs: usize,
    /// The configuration the path is at, for tasks that read it ([`TaskInput::previous`](super::tasks::TaskInput::previous)).
    pub(crate) previous: DVector<Real>,
}

/// What an [`Evaluation`] currently holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EvaluationState {
    /// Nothing yet.
    Empty,
    /// Values and the task Jacobian at `evaluated_at`, without the constraint gradients.
    Values,
    /// Values and every Jacobian at `evaluated_at`.
    Derivatives,
}

impl Evaluation {
    /// A workspace for `dof` joints, `tasks` tasks giving at most `max_rows` rows together,
    /// `segments` link segments and `constraints` pairs.
    pub(crate) fn new(
        kinematics: KinematicsData,
        dof: usize,
        (tasks, max_rows): (usize, usize),
        segments: usize,
        (constraints, obstacle_pairs): (usize, usize),
    ) -> Self {
        Self {
            kinematics,
            position: Point3::origin(),
            rotation: Rotation3::identity(),
            rows: 0,
            residual: DVector::zeros(max_rows),
            task_jacobian: DMatrix::zeros(max_rows, dof),
            task_rows: vec![0; tasks],
            position_error: Real::INFINITY,
            orientation_error: 0.0,
            cost: 0.0,
            gradient: DVector::zeros(dof),
            constraints: DVector::zeros(constraints),
            clearances: DVector::zeros(constraints),
            constraint_gradients: DMatrix::zeros(dof, constraints),
            evaluated_at: DVector::zeros(dof),
            state: EvaluationState::Empty,
            segment_points: vec![(Point3::origin(), Point3::origin()); segments],
            body_frames: Vec::new(),
            obstacle_pairs,
            previous: DVector::zeros(dof),
        }
    }

    /// Whether this evaluation was made for a problem of `problem`'s sizes (joints, task rows,
    /// tasks, pairs).
    pub(crate) fn fits(&self, problem: &super::Problem) -> bool {
        let fresh = problem.evaluation_sizes();
        (self.gradient.len(), self.residual.len(), self.task_rows.len(), self.constraints.len()) == fresh
    }

    /// Sets the configuration the path is at (`dof` values), which tasks read as
    /// [`TaskInput::previous`](super::tasks::TaskInput::previous). Tasks evaluated after this see it.
    pub fn set_previous(&mut self, previous: &[Real]) {
        self.previous.copy_from_slice(previous);
    }

    /// Joint frames of the evaluated configuration.
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kinematics
    }

    /// Tool position (world frame, m).
    pub fn position(&self) -> &Point3<Real> {
        &self.position
    }

    /// Tool rotation (world frame).
    pub fn rotation(&self) -> &Rotation3<Real> {
        &self.rotation
    }

    /// Rows of the stacked task residual (3 for a position target, 6 for a pose, with the
    /// default tasks).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The stacked task residual (length [`Evaluation::rows`], m), the problem's tasks in order:
    /// target minus tool position, then the weighted orientation residual.
    pub fn residual(&self) -> DVectorView<'_, Real> {
        self.residual.rows(0, self.rows)
    }

    /// The stacked task Jacobian ([`Evaluation::rows`] x dof), with `r(q + dq) = r - J dq + ...`.
    pub fn task_jacobian(&self) -> DMatrixView<'_, Real> {
        self.task_jacobian.rows(0, self.rows)
    }

    /// The stacked task Jacobian as one column-major slice, and its column stride (at least
    /// [`Evaluation::rows`]): column `i` starts at `i * stride`, its first `rows` entries used.
    pub fn task_jacobian_columns(&self) -> (&[Real], usize) {
        (self.task_jacobian.as_slice(), self.task_jacobian.nrows())
    }

    /// Cost `f = |r|^2 / 2` (m^2).
    pub fn cost(&self) -> Real {
        self.cost
    }

    /// `grad f` (length `dof`).
    pub fn gradient(&self) -> &DVector<Real> {
        &self.gradient
    }

    /// `g_j = safety_margin - clearance_j` (m), length `m`.
    pub fn constraints(&self) -> &DVector<Real> {
        &self.constraints
    }

    /// Signed clearance of each pair (m), length `m`.
    pub fn clearances(&self) -> &DVector<Real> {
        &self.clearances
    }

    /// `dof x m`, column `j` is `grad g_j`, when derivatives were asked for.
    pub fn constraint_gradients(&self) -> &DMatrix<Real> {
        &self.constraint_gradients
    }

    /// Distance from the tool to the target position (m).
    pub fn position_error(&self) -> Real {
        self.position_error
    }

    /// Orientation error (rad): the angle between tool and target orientation (of the
    /// constrained axis when one is free); 0 for a position target.
    pub fn orientation_error(&self) -> Real {
        self.orientation_error
    }

    /// Smallest over largest singular value of the task Jacobian (0 when it is zero): how far the
    /// configuration is from a singular one for the task.
    ///
    /// Up to 6 rows without allocating (3 and 6, the position and pose targets, by their own
    /// fixed-size paths); a taller stack allocates for its singular values, which only a stop
    /// short of the target asks for.
    pub fn conditioning(&self) -> Real {
        let rows = self.rows;
        let mut eigenvalues = match rows {
            0 => return 0.0,
            3 => self.gram::<3>().symmetric_eigenvalues().push(0.0).push(0.0).push(0.0),
            6 => self.gram::<6>().symmetric_eigenvalues(),
            1..=6 => self.gram::<6>().symmetric_eigenvalues(),
            _ => {
                // The singular values of a matrix with more rows than columns include
                // `rows - dof` zeros that the decomposition leaves out.
                if rows > self.task_jacobian.ncols() {
                    return 0.0;
                }
                let singular = self.task_jacobian().into_owned().singular_values();
                let (lo, hi) = singular.iter().fold((Real::INFINITY, 0.0_f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
                return if hi > 0.0 { lo.max(0.0) / hi } else { 0.0 };
            }
        };
        if rows != 3 && rows != 6 {
            // The gram of fewer than 6 rows, padded with zero rows: its `rows` largest
            // eigenvalues are the stack's (the padding adds zeros, and every eigenvalue of a
            // gram is >= 0 up to rounding).
            eigenvalues.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
        }
        let used = &eigenvalues.as_slice()[..rows];
        let (lo, hi) = used.iter().fold((Real::INFINITY, 0.0_f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        if hi > 0.0 { (lo.max(0.0) / hi).sqrt() } else { 0.0 }
    }

    /// `J J^T` of the task Jacobian's first `K` rows (zero rows beyond [`Evaluation::rows`]),
    /// without allocating.
    fn gram<const K: usize>(&self) -> nalgebra::SMatrix<Real, K, K> {
        let mut gram = nalgebra::SMatrix::<Real, K, K>::zeros();
        let rows = self.rows.min(K);
        for i in 0..self.task_jacobian.ncols() {
            let mut column = nalgebra::SVector::<Real, K>::zeros();
            column.as_mut_slice()[..rows].copy_from_slice(&self.task_jacobian.column(i).as_slice()[..rows]);
            gram += column * column.transpose();
        }
        gram
    }

    /// Smallest signed link-obstacle clearance (m); `inf` without obstacles.
    pub fn min_clearance(&self) -> Real {
        smallest(&self.clearances.as_slice()[..self.obstacle_pairs])
    }

    /// Smallest signed link-link clearance (m); `inf` without self-collision pairs.
    pub fn min_self_clearance(&self) -> Real {
        smallest(&self.clearances.as_slice()[self.obstacle_pairs..])
    }

    /// Largest constraint value `max_j g_j`, clipped at 0 (m): how far a constraint is violated.
    /// A constraint that could not be evaluated (NaN) counts as violated without bound: `max`
    /// would skip it, and a result would claim a clearance nobody measured.
    pub fn max_violation(&self) -> Real {
        self.constraints.iter().copied().fold(0.0, |worst, g| if g.is_nan() { Real::INFINITY } else { worst.max(g) })
    }
}

/// The smallest value, NaN if any is (`min` would skip it); `inf` for none.
fn smallest(values: &[Real]) -> Real {
    values
        .iter()
        .copied()
        .fold(Real::INFINITY, |low, v| if v.is_nan() || low.is_nan() { Real::NAN } else { low.min(v) })
}
