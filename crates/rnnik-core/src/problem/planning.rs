//! The planning problem of one waypoint: least-squares tasks (the tool's position, and its
//! orientation for a pose target) under the box and clearance constraints over named pairs.

use nalgebra::DVector;

use super::evaluation::{Evaluation, EvaluationState};
use super::pairs::{Exclusion, Pair, SelfCollision, body, body_name, link_link_pairs, link_obstacle_pairs};
use super::target::Goal;
use super::tasks::{OrientationWeights, orientation_task, position_task};
use crate::Real;
use crate::collision::{Obstacle, Shape, capsule_capsule, segment_sphere};
use crate::error::{InputError, ModelError};
use crate::kinematics::{
    KinematicsData, add_point_hessian_along, add_point_jacobian_transpose, for_each_linear_column, forward_kinematics,
    point_position,
};
use crate::model::{JointKind, Robot};

/// Link-obstacle pairs whose clearance is provably (by the obstacle's bounding sphere) more than
/// this beyond the safety margin are not queried exactly (m): their constraint is inactive with a
/// wide gap, and the bound stands in for their clearance (see [`Problem::evaluate`]).
pub const CULL_DISTANCE: Real = 0.05;

/// `min 1/2 |r(q)|^2` (the stacked task residuals) subject to the box and `g_j(q) = margin_j -
/// clearance_j(q) <= 0` for every pair `j`: the link-obstacle pairs (margin `safety_margin`), then
/// the self-collision pairs (margin `self_margin`).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    robot: Robot,
    obstacles: Vec<Obstacle>,
    safety_margin: Real,
    orientation: OrientationWeights,
    pairs: Vec<Pair>,
    /// How many of `pairs` are link-obstacle pairs (they come first).
    obstacle_pairs: usize,
    self_collision: Option<SelfCollision>,
    excluded: Vec<(Pair, Exclusion)>,
}

/// A sphere (centre, world frame, and radius, m) holding every link point at every
/// configuration: about the base's origin, the chain's lengths (prismatic joints at their largest
/// travel) plus the largest link radius.
fn reach_sphere(robot: &Robot) -> (nalgebra::Point3<Real>, Real) {
    let mut radius = robot.tip().translation.vector.norm();
    for joint in robot.joints() {
        radius += joint.origin.translation.vector.norm();
        if joint.kind == JointKind::Prismatic {
            radius += joint.lower.abs().max(joint.upper.abs());
        }
    }
    let thickest = robot.segments().iter().map(|s| s.radius).fold(0.0, Real::max);
    (nalgebra::Point3::from(robot.base().translation.vector), radius + thickest)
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
        // Obstacles out of the arm's reach (their bounding sphere farther from the base than the
        // chain's length plus the margin plus the culling distance) can never constrain it: their
        // pairs are left out of the problem, listed as excluded.
        let (center, reach) = reach_sphere(&robot);
        let far = |obstacle: usize| {
            let (c, r) = obstacles[obstacle].bounding_sphere();
            // The same relative slack as the per-evaluation bound, against rounding.
            (c - center).norm() - r * (1.0 + 1e-9) - 1e-9 - reach > safety_margin + CULL_DISTANCE
        };
        let (pairs, excluded): (Vec<Pair>, Vec<Pair>) = link_obstacle_pairs(robot.segments().len(), obstacles.len())
            .into_iter()
            .partition(|pair| !matches!(*pair, Pair::LinkObstacle { obstacle, .. } if far(obstacle)));
        let excluded = excluded.into_iter().map(|pair| (pair, Exclusion::OutOfReach)).collect();
        let obstacle_pairs = pairs.len();
        Ok(Self {
            robot,
            obstacles,
            safety_margin,
            orientation: OrientationWeights::default(),
            pairs,
            obstacle_pairs,
            self_collision: None,
            excluded,
        })
    }

    /// This problem with self-collision constraints: every pair of the arm's links (segments and
    /// the base column) that shares no joint, is not in `rule.ignore` and is at least
    /// `rule.margin` apart at some configuration of a fixed sample set; the others are listed by
    /// [`Problem::excluded_pairs`] with the reason.
    ///
    /// # Errors
    /// [`ModelError::UnknownSegment`] for a name in `rule.ignore` that the robot does not have,
    /// [`ModelError::InvalidLinkRadius`] for a negative or non-finite margin.
    pub fn with_self_collision(mut self, rule: SelfCollision) -> Result<Self, ModelError> {
        if !rule.margin.is_finite() || rule.margin < 0.0 {
            return Err(ModelError::InvalidLinkRadius { segment: "self_margin".into(), radius: rule.margin });
        }
        let (active, excluded) = link_link_pairs(&self.robot, &rule)?;
        self.pairs.truncate(self.obstacle_pairs);
        self.pairs.extend(active);
        self.excluded.retain(|(pair, _)| matches!(pair, Pair::LinkObstacle { .. }));
        self.excluded.extend(excluded);
        self.self_collision = Some(rule);
        Ok(self)
    }

    /// The self-collision rule, if self-collision is on.
    pub fn self_collision(&self) -> Option<&SelfCollision> {
        self.self_collision.as_ref()
    }

    /// How many pairs are link-obstacle pairs (the first ones of [`Problem::pairs`]).
    pub fn obstacle_pair_count(&self) -> usize {
        self.obstacle_pairs
    }

    /// The pairs left out, with the reason: link-obstacle pairs whose obstacle is out of the arm's
    /// reach, and the link pairs left out of self-collision.
    pub fn excluded_pairs(&self) -> &[(Pair, Exclusion)] {
        &self.excluded
    }

    /// The names of a pair's two bodies: a link segment (or `base`) and an obstacle
    /// (its name, or `obstacle<i>`) or another link.
    pub fn pair_name(&self, pair: &Pair) -> (String, String) {
        match *pair {
            Pair::LinkObstacle { link, obstacle } => {
                let name =
                    self.obstacles[obstacle].name().map_or_else(|| format!("obstacle{obstacle}"), str::to_string);
                (body_name(&self.robot, link).to_string(), name)
            }
            Pair::LinkLink { a, b } => (body_name(&self.robot, a).to_string(), body_name(&self.robot, b).to_string()),
        }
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

    /// The names of the two bodies of every pair, in [`Problem::pairs`] order.
    pub fn pair_names(&self) -> Vec<(String, String)> {
        self.pairs.iter().map(|pair| self.pair_name(pair)).collect()
    }

    /// Number of constraints (pairs).
    pub fn constraint_count(&self) -> usize {
        self.pairs.len()
    }

    /// A workspace for [`Problem::evaluate`].
    pub fn evaluation(&self) -> Evaluation {
        let segments = self.robot.segments().len() + usize::from(self.robot.base_column().is_some());
        Evaluation::new(
            KinematicsData::new(&self.robot),
            self.dof(),
            segments,
            self.constraint_count(),
            self.obstacle_pairs,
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
                let (r, a, error) = orientation_task(&self.orientation, &out.rotation, target);
                out.residual.fixed_rows_mut::<3>(3).copy_from(&r);
                out.orientation_error = error;
                out.cost = 0.5 * (residual.norm_squared() + r.norm_squared());
                // The geometric Jacobian's columns straight into place: linear rows as they are,
                // angular rows (the joint axes of revolute joints, 0 for prismatic ones) through A.
                let (task_jacobian, gradient) = (&mut out.task_jacobian, &mut out.gradient);
                let kin = &out.kinematics;
                for_each_linear_column(&self.robot, kin, &out.position, n, |i, linear| {
                    let angular = match self.robot.joints()[i].kind {
                        JointKind::Revolute => a * kin.joint_axes[i],
                        JointKind::Prismatic => nalgebra::Vector3::zeros(),
                    };
                    task_jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
                    task_jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
                    gradient[i] = -(linear.dot(&residual) + angular.dot(&r));
                });
            }
        }
    }

    /// Constraint values, clearances and (with `derivatives`) gradients of every pair.
    ///
    /// A link-obstacle pair whose cheap lower bound ([`Obstacle::clearance_lower_bound`]) is more
    /// than [`CULL_DISTANCE`] beyond the margin is not queried: its clearance is reported as that
    /// bound (never above the truth), its constraint is inactive and its gradient zero. Spheres,
    /// capsules and half-spaces are queried exactly, as their exact query costs what the bound does.
    fn evaluate_constraints(&self, out: &mut Evaluation, derivatives: bool) {
        if self.pairs.is_empty() {
            return;
        }
        let robot = &self.robot;
        let kin = &out.kinematics;
        // The base column never moves and only self-collision pairs use it.
        let column = robot.base_column().filter(|_| self.self_collision.is_some());
        for (points, link) in out.segment_points.iter_mut().zip(robot.segments().iter().chain(column)) {
            *points = (point_position(kin, &link.start), point_position(kin, &link.end));
        }
        let dof = robot.dof();
        let self_margin = self.self_collision.as_ref().map_or(0.0, |s| s.margin);
        for (j, pair) in self.pairs.iter().enumerate() {
            let slots = &mut out.constraint_gradients.as_mut_slice()[j * dof..(j + 1) * dof];
            match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    let segment = &robot.segments()[link];
                    let (a, b) = &out.segment_points[link];
                    let obstacle = &self.obstacles[obstacle];
                    if !matches!(obstacle.shape(), Shape::Sphere(_) | Shape::Capsule(_) | Shape::HalfSpace(_)) {
                        let bound = obstacle.clearance_lower_bound(a, b, segment.radius);
                        if bound > self.safety_margin + CULL_DISTANCE {
                            out.clearances[j] = bound;
                            out.constraints[j] = self.safety_margin - bound;
                            if derivatives {
                                slots.fill(0.0);
                            }
                            continue;
                        }
                    }
                    // Spheres (the common case) by their closed form here, inlined.
                    let proximity = match obstacle.shape() {
                        Shape::Sphere(s) => segment_sphere(a, b, segment.radius, &s.center, s.radius),
                        _ => obstacle.proximity(a, b, segment.radius),
                    };
                    out.clearances[j] = proximity.clearance;
                    out.constraints[j] = self.safety_margin - proximity.clearance;
                    if derivatives {
                        // grad g = -J_{m*}^T n with J_{m*} = (1 - t) J_a + t J_b at fixed t.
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
                Pair::LinkLink { a, b } => {
                    let (x, y) = (body(robot, a), body(robot, b));
                    let (x0, x1) = &out.segment_points[a];
                    let (y0, y1) = &out.segment_points[b];
                    let p = capsule_capsule(x0, x1, x.radius, y0, y1, y.radius);
                    out.clearances[j] = p.clearance;
                    out.constraints[j] = self_margin - p.clearance;
                    if derivatives {
                        // Both links move: grad g = -(J_a(t_a) - J_b(t_b))^T n.
                        slots.fill(0.0);
                        let n = p.normal;
                        add_point_jacobian_transpose(robot, kin, x0, x.start.carried_by, &n, -(1.0 - p.t_a), slots);
                        add_point_jacobian_transpose(robot, kin, x1, x.end.carried_by, &n, -p.t_a, slots);
                        add_point_jacobian_transpose(robot, kin, y0, y.start.carried_by, &n, 1.0 - p.t_b, slots);
                        add_point_jacobian_transpose(robot, kin, y1, y.end.carried_by, &n, p.t_b, slots);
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

    /// Signed clearances of every pair at `q` (m), into `out` (length `constraint_count`), exact
    /// (no pair is culled). Used to measure a path against obstacles it was not planned with.
    pub fn clearances(&self, kinematics: &mut KinematicsData, q: &[Real], out: &mut DVector<Real>) {
        forward_kinematics(&self.robot, kinematics, q);
        // No allocation: the swept check calls this for every configuration it samples.
        let robot = &self.robot;
        let ends = |i: usize| {
            let link = body(robot, i);
            (point_position(kinematics, &link.start), point_position(kinematics, &link.end))
        };
        for (j, pair) in self.pairs.iter().enumerate() {
            out[j] = match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    let (a, b) = ends(link);
                    self.obstacles[obstacle].proximity(&a, &b, body(robot, link).radius).clearance
                }
                Pair::LinkLink { a, b } => {
                    let ((x0, x1), (y0, y1)) = (ends(a), ends(b));
                    capsule_capsule(&x0, &x1, body(robot, a).radius, &y0, &y1, body(robot, b).radius).clearance
                }
            };
        }
    }
}
