//! The planning problem of one waypoint: least-squares tasks (the tool's position, and its
//! orientation for a pose target) under the box and clearance constraints over named pairs.

use nalgebra::DVector;

use super::evaluation::{Evaluation, EvaluationState};
use super::pairs::{Pair, link_obstacle_pairs};
use super::target::Goal;
use super::tasks::{OrientationWeights, orientation_task, position_task};
use crate::Real;
use crate::collision::Obstacle;
use crate::error::InputError;
use crate::kinematics::{
    KinematicsData, add_point_hessian_along, add_point_jacobian_transpose, for_each_linear_column, forward_kinematics,
    jacobian, point_position,
};
use crate::model::Robot;

/// `min 1/2 |r(q)|^2` (the stacked task residuals) subject to the box and `g_j(q) = ds -
/// clearance_j(q) <= 0` for every pair `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    robot: Robot,
    obstacles: Vec<Obstacle>,
    safety_margin: Real,
    orientation: OrientationWeights,
    pairs: Vec<Pair>,
}

impl Problem {
    /// A problem for `robot` among `obstacles` with the clearance kept >= `safety_margin` (m) and
    /// the default orientation weights (1 m/rad on every tool axis).
    ///
    /// # Errors
    /// [`InputError`] for a negative or non-finite margin or an invalid obstacle.
    pub fn new(robot: Robot, obstacles: Vec<Obstacle>, safety_margin: Real) -> Result<Self, InputError> {
        if !safety_margin.is_finite() || safety_margin < 0.0 {
            return Err(InputError::OutOfRange {
                name: "safety_margin",
                value: safety_margin,
                requirement: "must be finite and >= 0 (m)",
            });
        }
        for (index, obstacle) in obstacles.iter().enumerate() {
            obstacle.validate(index)?;
        }
        let pairs = link_obstacle_pairs(robot.segments().len(), obstacles.len());
        Ok(Self { robot, obstacles, safety_margin, orientation: OrientationWeights::default(), pairs })
    }

    /// This problem with pose targets weighed by `orientation`.
    pub fn with_orientation_weights(mut self, orientation: OrientationWeights) -> Self {
        self.orientation = orientation;
        self
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The safety margin (m).
    pub fn safety_margin(&self) -> Real {
        self.safety_margin
    }

    /// How pose targets weigh orientation.
    pub fn orientation_weights(&self) -> &OrientationWeights {
        &self.orientation
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The clearance constraints, in the order of every per-pair vector (constraint values,
    /// clearances, multipliers).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The names of the two bodies of every pair, in [`Problem::pairs`] order: the link segment's
    /// name and the obstacle's (`obstacle<i>` for obstacle `i`).
    pub fn pair_names(&self) -> Vec<(String, String)> {
        self.pairs
            .iter()
            .map(|pair| match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    (self.robot.segments()[link].name.clone(), format!("obstacle{obstacle}"))
                }
            })
            .collect()
    }

    /// Number of constraints (pairs).
    pub fn constraint_count(&self) -> usize {
        self.pairs.len()
    }

    /// A workspace for [`Problem::evaluate`].
    pub fn evaluation(&self) -> Evaluation {
        Evaluation::new(
            KinematicsData::new(&self.robot),
            self.dof(),
            self.robot.segments().len(),
            self.constraint_count(),
        )
    }

    /// Evaluates the tasks, the cost, its gradient and the constraints at `q` for `goal` (world
    /// frame) into `out`; with `derivatives` also the constraint gradients. Does not allocate.
    pub fn evaluate(&self, out: &mut Evaluation, q: &[Real], goal: &Goal, derivatives: bool) {
        let reusable = match out.state {
            EvaluationState::Empty => false,
            EvaluationState::Values => !derivatives,
            EvaluationState::Derivatives => true,
        };
        if reusable && out.evaluated_at.as_slice() == q {
            // Same configuration, new target: only the tasks and the cost gradient change.
            self.evaluate_tasks(out, goal);
            return;
        }
        out.evaluated_at.copy_from_slice(q);
        out.state = if derivatives { EvaluationState::Derivatives } else { EvaluationState::Values };
        let robot = &self.robot;
        forward_kinematics(robot, &mut out.kinematics, q);
        out.position = nalgebra::Point3::from(out.kinematics.tip.translation.vector);
        out.rotation = out.kinematics.tip.rotation;
        self.evaluate_tasks(out, goal);
        self.evaluate_constraints(out, derivatives);
    }

    /// The tasks at the kinematics in `out`: residual, task Jacobian, errors, cost and gradient.
    fn evaluate_tasks(&self, out: &mut Evaluation, goal: &Goal) {
        let n = self.dof();
        let (residual, position_error) = position_task(&goal.position, &out.position);
        out.residual.fixed_rows_mut::<3>(0).copy_from(&residual);
        out.position_error = position_error;
        match &goal.rotation {
            None => {
                // Only the linear columns, straight into place: every position waypoint's hot path.
                out.rows = 3;
                out.orientation_error = 0.0;
                out.cost = 0.5 * residual.norm_squared();
                let (task_jacobian, gradient) = (&mut out.task_jacobian, &mut out.gradient);
                for_each_linear_column(&self.robot, &out.kinematics, &out.position, n, |i, linear| {
                    task_jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
                    gradient[i] = -linear.dot(&residual);
                });
            }
            Some(target) => {
                out.rows = 6;
                jacobian(&self.robot, &mut out.kinematics);
                let jac = &out.kinematics.jacobian;
                let (r, a, error) = orientation_task(&self.orientation, &out.rotation, target);
                out.residual.fixed_rows_mut::<3>(3).copy_from(&r);
                out.orientation_error = error;
                out.cost = 0.5 * (residual.norm_squared() + r.norm_squared());
                for i in 0..n {
                    let linear = jac.fixed_view::<3, 1>(0, i);
                    let angular = a * jac.fixed_view::<3, 1>(3, i);
                    out.task_jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
                    out.task_jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
                    out.gradient[i] = -(linear.dot(&residual) + angular.dot(&r));
                }
            }
        }
    }

    /// Constraint values, clearances and (with `derivatives`) gradients of every pair.
    fn evaluate_constraints(&self, out: &mut Evaluation, derivatives: bool) {
        if self.pairs.is_empty() {
            return;
        }
        let robot = &self.robot;
        let kin = &out.kinematics;
        for (points, segment) in out.segment_points.iter_mut().zip(robot.segments()) {
            *points = (point_position(kin, &segment.start), point_position(kin, &segment.end));
        }
        let dof = robot.dof();
        for (j, pair) in self.pairs.iter().enumerate() {
            match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    let segment = &robot.segments()[link];
                    let (a, b) = &out.segment_points[link];
                    let proximity = self.obstacles[obstacle].proximity(a, b, segment.radius);
                    out.clearances[j] = proximity.clearance;
                    out.constraints[j] = self.safety_margin - proximity.clearance;
                    if derivatives {
                        // grad g = -J_{m*}^T n with J_{m*} = (1 - t) J_a + t J_b at fixed t.
                        let slots = &mut out.constraint_gradients.as_mut_slice()[j * dof..(j + 1) * dof];
                        slots.fill(0.0);
                        let (t, normal) = (proximity.t, proximity.normal);
                        add_point_jacobian_transpose(
                            robot,
                            kin,
                            a,
                            segment.start.carried_by,
                            &normal,
                            -(1.0 - t),
                            slots,
                        );
                        add_point_jacobian_transpose(robot, kin, b, segment.end.carried_by, &normal, -t, slots);
                    }
                }
            }
        }
    }

    /// Adds the curvature of the position task, `-sum_k r_k d^2 p_k / dq^2`, to `hessian`
    /// (`dof x dof`): the part of the cost's exact Hessian that Gauss-Newton's `J^T J` leaves out.
    /// The orientation task's curvature is left out (the model only has to be good enough for
    /// the integrator's step control, which accepts steps by merit).
    pub fn add_curvature(&self, eval: &Evaluation, hessian: &mut nalgebra::DMatrix<Real>) {
        let residual = eval.residual.fixed_rows::<3>(0).into_owned();
        let dof = self.dof();
        add_point_hessian_along(&self.robot, &eval.kinematics, &eval.position, dof, &residual, -1.0, hessian);
    }

    /// Signed clearances of every pair at `q` (m), into `out` (length `constraint_count`). Used
    /// to measure a path against obstacles it was not planned with.
    pub fn clearances(&self, kinematics: &mut KinematicsData, q: &[Real], out: &mut DVector<Real>) {
        forward_kinematics(&self.robot, kinematics, q);
        let segments = self.robot.segments();
        for (j, pair) in self.pairs.iter().enumerate() {
            match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    let segment = &segments[link];
                    let a = point_position(kinematics, &segment.start);
                    let b = point_position(kinematics, &segment.end);
                    out[j] = self.obstacles[obstacle].proximity(&a, &b, segment.radius).clearance;
                }
            }
        }
    }
}
