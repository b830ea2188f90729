//! The planning problem of one waypoint: least-squares tasks (the tool's position, and its
//! orientation for a pose target) under the box and clearance constraints over named pairs.

use nalgebra::DVector;

use super::bodies::BodySet;
use super::bounds::Bounds;
use super::evaluation::{Evaluation, EvaluationState};
use super::limits::{self, Limit, Limits, PathSoFar};
use super::objectives::Objectives;
use super::pairs::{Exclusion, Pair, SelfCollision, body, body_name, link_link_pairs, link_obstacle_pairs};
use super::target::Goal;
use super::tasks::{self, Angular, BuiltIn, ErrorKind, OrientationWeights, Task, TaskInput, TaskRows, Tasks};
use crate::Real;
use crate::collision::{Obstacle, Sphere, capsule_capsule, segment_sphere};
use crate::error::{InputError, ModelError};
use crate::kinematics::{KinematicsData, add_point_jacobian_transpose, forward_kinematics, point_position};
use crate::model::{JointKind, Robot};
use nalgebra::Vector3;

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
    /// The secondary objectives stacked after the tasks (none by default).
    objectives: Objectives,
    /// The cost's tasks, stacked in this order (see [`tasks::stack`]).
    tasks: Tasks,
    /// The limits whose intersection is the box (see [`limits::standard`]).
    limits: Limits,
    pairs: Vec<Pair>,
    /// How many of `pairs` are link-obstacle pairs (they come first).
    obstacle_pairs: usize,
    self_collision: Option<SelfCollision>,
    excluded: Vec<(Pair, Exclusion)>,
    /// The robot's link bodies ready for queries, when it has bodies: then every pair's `link`
    /// indexes them (moving bodies, then fixed ones), not the segments.
    bodies: BodiesCache,
}

/// The link bodies, derived from the robot and the obstacles (which a problem's equality
/// already compares).
#[derive(Debug, Clone)]
struct BodiesCache(Option<std::sync::Arc<BodySet>>);

impl PartialEq for BodiesCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The stacked buffers of an evaluation while its tasks write into them, task after task.
struct Stack<'a> {
    residual: &'a mut [Real],
    jacobian: &'a mut [Real],
    stride: usize,
    gradient: &'a mut [Real],
    /// Rows written so far.
    offset: usize,
    /// `|r|^2` of the rows written so far.
    squares: Real,
    /// The largest position and orientation errors so far.
    errors: (&'a mut Real, &'a mut Real),
}

impl Stack<'_> {
    /// Evaluates `task` into the next rows; returns how many it gave. Generic, so that a
    /// built-in stack's tasks inline with their heights known.
    #[inline(always)]
    fn push<T: Task + ?Sized>(&mut self, task: &T, input: &TaskInput<'_>) -> usize {
        let height = task.rows(input.goal);
        if height == 0 {
            return 0;
        }
        let (offset, stride) = (self.offset, self.stride);
        let r = &mut self.residual[offset..offset + height];
        let error = task.evaluate(input, &mut TaskRows::new(r, self.jacobian, stride, offset, self.gradient));
        let worst = match task.error_kind() {
            ErrorKind::Position => Some(&mut *self.errors.0),
            ErrorKind::Orientation => Some(&mut *self.errors.1),
            ErrorKind::Objective => None,
        };
        // A NaN error must stay NaN, never pass as converged.
        if let Some(worst) = worst
            && (error > *worst || error.is_nan())
        {
            *worst = error;
        }
        self.squares += self.residual[offset..offset + height].iter().map(|v| v * v).sum::<Real>();
        self.offset += height;
        height
    }
}

impl Stack<'_> {
    /// The position task alone, the built-in stacks for a position target (the orientation task
    /// gives no rows), in one pass: what pushing the two gives, bit for bit. The stack must be
    /// empty and at least 3 rows high.
    #[inline(always)]
    fn push_position(&mut self, input: &TaskInput<'_>) {
        debug_assert!(self.offset == 0 && self.stride >= 3);
        let p = input.goal.position - input.position;
        self.residual[..3].copy_from_slice(p.as_slice());
        let error = p.norm();
        if error > *self.errors.0 || error.is_nan() {
            *self.errors.0 = error;
        }
        self.squares += self.residual[..3].iter().map(|v| v * v).sum::<Real>();
        self.offset = 3;
        let kin = input.kinematics;
        let joints = input.robot.joints().iter().zip(&kin.joint_axes).zip(&kin.joint_origins);
        let slots = self.jacobian.chunks_mut(self.stride).zip(self.gradient.iter_mut());
        for ((slot, gradient), ((joint, z), origin)) in slots.zip(joints) {
            let linear = match joint.kind {
                JointKind::Revolute => z.cross(&(input.position - origin)),
                JointKind::Prismatic => *z,
            };
            slot[..3].copy_from_slice(linear.as_slice());
            *gradient = -0.0 - (linear.x * p.x + linear.y * p.y + linear.z * p.z);
        }
    }

    /// The position task and then an orientation task of angular rows `A J_w` (`angular`), the
    /// built-in stacks for a pose target, in one pass over the joints: what pushing the two
    /// gives, bit for bit (the same sums in the same order), without a second pass over the
    /// columns. The stack must be empty and at least 6 rows high.
    #[inline(always)]
    fn push_pose(&mut self, input: &TaskInput<'_>, angular: &Angular) {
        debug_assert!(self.offset == 0 && self.stride >= 6);
        let p = input.goal.position - input.position;
        let o = angular.residual;
        self.residual[..3].copy_from_slice(p.as_slice());
        self.residual[3..6].copy_from_slice(o.as_slice());
        for (error, worst) in [(p.norm(), &mut *self.errors.0), (angular.error, &mut *self.errors.1)] {
            // A NaN error must stay NaN, never pass as converged.
            if error > *worst || error.is_nan() {
                *worst = error;
            }
        }
        self.squares += self.residual[..3].iter().map(|v| v * v).sum::<Real>();
        self.squares += self.residual[3..6].iter().map(|v| v * v).sum::<Real>();
        self.offset = 6;
        let kin = input.kinematics;
        let joints = input.robot.joints().iter().zip(&kin.joint_axes).zip(&kin.joint_origins);
        let slots = self.jacobian.chunks_mut(self.stride).zip(self.gradient.iter_mut());
        for ((slot, gradient), ((joint, z), origin)) in slots.zip(joints) {
            let (linear, rotation) = match joint.kind {
                JointKind::Revolute => (z.cross(&(input.position - origin)), angular.matrix * z),
                JointKind::Prismatic => (*z, Vector3::zeros()),
            };
            slot[..3].copy_from_slice(linear.as_slice());
            slot[3..6].copy_from_slice(rotation.as_slice());
            let along = linear.x * p.x + linear.y * p.y + linear.z * p.z;
            let turn = rotation.x * o.x + rotation.y * o.y + rotation.z * o.z;
            *gradient = -0.0 - along - turn;
        }
    }
}

/// A sphere (centre, world frame, and radius, m) holding every link point at every
/// configuration: about the base's origin, the chain's lengths (prismatic joints at their largest
/// travel) plus the largest link radius.
fn reach_sphere(robot: &Robot) -> (nalgebra::Point3<Real>, Real) {
    let radius = robot.chain_length_from(0);
    let thickest = robot.segments().iter().map(|s| s.radius).fold(0.0, Real::max);
    let thickest = robot.bodies().iter().map(|b| b.reach).fold(thickest, Real::max);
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
        let bodies = BodySet::new(&robot, &obstacles)?;
        // With bodies, the moving ones meet the obstacles (a fixed part of the robot stays where
        // it is, whatever the arm does).
        let links = bodies.as_ref().map_or(robot.segments().len(), |b| b.moving());
        let (pairs, excluded): (Vec<Pair>, Vec<Pair>) = link_obstacle_pairs(links, obstacles.len())
            .into_iter()
            .partition(|pair| !matches!(*pair, Pair::LinkObstacle { obstacle, .. } if far(obstacle)));
        let excluded = excluded.into_iter().map(|pair| (pair, Exclusion::OutOfReach)).collect();
        let obstacle_pairs = pairs.len();
        let tasks = tasks::stack(&OrientationWeights::default(), &Objectives::default(), &robot);
        Ok(Self {
            robot,
            obstacles,
            safety_margin,
            orientation: OrientationWeights::default(),
            objectives: Objectives::default(),
            tasks,
            limits: limits::standard(),
            pairs,
            obstacle_pairs,
            self_collision: None,
            excluded,
            bodies: BodiesCache(bodies.map(std::sync::Arc::new)),
        })
    }

    /// This problem without the link-obstacle pairs named in `ignore` (each `(link, obstacle)`
    /// or `(obstacle, link)` by name, for a robot standing on the table it touches, say); they
    /// are listed as [`Exclusion::Ignored`]. Pairs of two links are left to
    /// [`Problem::with_self_collision`].
    ///
    /// # Errors
    /// [`ModelError::UnknownSegment`] for a pair naming an obstacle and no link of the robot.
    pub fn without_obstacle_pairs(mut self, ignore: &[(String, String)]) -> Result<Self, ModelError> {
        let parts = self.part_names();
        let obstacle_index = |name: &str| self.obstacles.iter().position(|o| o.name() == Some(name));
        let mut dropped = Vec::new();
        for (a, b) in ignore {
            let (link, obstacle) = match (obstacle_index(a), obstacle_index(b)) {
                (Some(o), None) => (b, o),
                (None, Some(o)) => (a, o),
                _ => continue,
            };
            let Some(link) = parts.iter().position(|p| p == link) else {
                return Err(ModelError::UnknownSegment { name: link.clone(), available: parts.join(", ") });
            };
            dropped.push(Pair::LinkObstacle { link, obstacle });
        }
        if dropped.is_empty() {
            return Ok(self);
        }
        let before = self.pairs.len();
        self.pairs.retain(|p| !dropped.contains(p));
        self.obstacle_pairs -= before - self.pairs.len();
        self.excluded.extend(dropped.into_iter().map(|p| (p, Exclusion::Ignored)));
        Ok(self)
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
        // (link, obstacle) pairs in the ignore list are `without_obstacle_pairs`'.
        let names: Vec<&str> = self.obstacles.iter().filter_map(Obstacle::name).collect();
        let links_only = SelfCollision {
            margin: rule.margin,
            ignore: rule
                .ignore
                .iter()
                .filter(|(a, b)| !names.contains(&a.as_str()) && !names.contains(&b.as_str()))
                .cloned()
                .collect(),
        };
        let (active, excluded) = match &self.bodies.0 {
            Some(bodies) => bodies.link_link_pairs(&self.robot, &links_only, &names)?,
            None => link_link_pairs(&self.robot, &links_only)?,
        };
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
        let name_of = |i: usize| match &self.bodies.0 {
            Some(bodies) => bodies.bodies[i].link.clone(),
            None => body_name(&self.robot, i).to_string(),
        };
        match *pair {
            Pair::LinkObstacle { link, obstacle } => {
                let name =
                    self.obstacles[obstacle].name().map_or_else(|| format!("obstacle{obstacle}"), str::to_string);
                (name_of(link), name)
            }
            Pair::LinkLink { a, b } => (name_of(a), name_of(b)),
        }
    }

    /// How many joints move link body `i` (the index a pair's `link` takes), when the robot has
    /// link bodies.
    pub fn body_carrier(&self, i: usize) -> Option<usize> {
        self.bodies.0.as_ref().and_then(|b| b.bodies.get(i)).map(|b| b.carried_by)
    }

    /// Whether the pairs are between link bodies (the robot has them) rather than segments.
    pub fn has_link_bodies(&self) -> bool {
        self.bodies.0.is_some()
    }

    /// The names of the robot's parts pairs refer to: the link bodies' links, or the segments and
    /// the base column.
    pub fn part_names(&self) -> Vec<String> {
        match &self.bodies.0 {
            Some(bodies) => bodies.bodies.iter().map(|b| b.link.clone()).collect(),
            None => self
                .robot
                .segments()
                .iter()
                .map(|s| s.name.clone())
                .chain([crate::model::BASE_COLUMN.to_string()])
                .collect(),
        }
    }

    /// This problem with pose targets weighed by `orientation`.
    pub fn with_orientation_weights(mut self, orientation: OrientationWeights) -> Self {
        self.orientation = orientation;
        self.tasks = tasks::stack(&orientation, &self.objectives, &self.robot);
        self
    }

    /// This problem with the secondary objectives that are on in `objectives` stacked after its
    /// tasks, as least-squares rows of their own: the cost the solver's objective stage
    /// lowers (see `tracking::objectives`). The objectives are not checked here
    /// ([`Objectives::validate`]).
    pub fn with_objectives(mut self, objectives: Objectives) -> Self {
        self.tasks = tasks::stack(&self.orientation, &objectives, &self.robot);
        self.objectives = objectives;
        self
    }

    /// The secondary objectives stacked after the tasks.
    pub fn objectives(&self) -> &Objectives {
        &self.objectives
    }

    /// The cost's tasks, in the order their rows are stacked.
    pub fn tasks(&self) -> &[std::sync::Arc<dyn Task>] {
        self.tasks.list()
    }

    /// The limits, in the order they are intersected.
    pub fn limits(&self) -> &[std::sync::Arc<dyn Limit>] {
        self.limits.list()
    }

    /// Fills `bounds` with the box for the next configuration of `path`: the intersection of
    /// every limit's interval. Does not allocate.
    pub fn fill_box(&self, path: &PathSoFar<'_>, bounds: &mut Bounds) {
        self.limits.fill(path, bounds);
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

    /// The sizes of [`Problem::evaluation`]'s buffers: joints, task rows, tasks and pairs.
    pub(crate) fn evaluation_sizes(&self) -> (usize, usize, usize, usize) {
        (self.dof(), self.tasks.max_rows(), self.tasks.list().len(), self.constraint_count())
    }

    /// A workspace for [`Problem::evaluate`].
    pub fn evaluation(&self) -> Evaluation {
        let segments = self.robot.segments().len() + usize::from(self.robot.base_column().is_some());
        let mut eval = Evaluation::new(
            KinematicsData::new(&self.robot),
            self.dof(),
            (self.tasks.list().len(), self.tasks.max_rows()),
            segments,
            (self.constraint_count(), self.obstacle_pairs),
        );
        if let Some(bodies) = &self.bodies.0 {
            eval.body_frames = vec![nalgebra::Isometry3::identity(); bodies.bodies.len()];
        }
        eval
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

    /// The tasks at the kinematics in `out`, stacked: residual, task Jacobian, errors, cost and
    /// gradient `-J^T r`, accumulated task by task.
    fn evaluate_tasks(&self, out: &mut Evaluation, goal: &Goal) {
        let Evaluation {
            kinematics,
            position,
            rotation,
            rows,
            residual,
            task_jacobian,
            task_rows,
            position_error,
            orientation_error,
            cost,
            gradient,
            evaluated_at,
            previous,
            ..
        } = out;
        let input = TaskInput {
            robot: &self.robot,
            q: evaluated_at.as_slice(),
            kinematics,
            position,
            rotation,
            goal,
            previous: previous.as_slice(),
        };
        (*position_error, *orientation_error) = (0.0, 0.0);
        // The built-in stacks in one pass: the orientation task's rows (`None` for a position
        // target, where it gives none) and then every column.
        let angular = match (self.tasks.built_in(), &goal.rotation) {
            (BuiltIn::None, _) => None,
            (_, None) => Some(None),
            (BuiltIn::Pose(_, orientation), Some(_)) => Some(orientation.angular(&input)),
            (BuiltIn::FreeAxis(_, free), Some(_)) => Some(free.angular(&input)),
        };
        let mut stack = Stack {
            residual: residual.as_mut_slice(),
            stride: task_jacobian.nrows(),
            jacobian: task_jacobian.as_mut_slice(),
            gradient: gradient.as_mut_slice(),
            offset: 0,
            squares: 0.0,
            errors: (position_error, orientation_error),
        };
        // An evaluation made for a taller stack (the same problem with its objectives) may
        // have more task entries than these tasks: they gave no rows.
        match (angular, task_rows.as_mut_slice()) {
            (Some(Some(angular)), [first, second, rest @ ..]) if stack.stride >= 6 => {
                stack.push_pose(&input, &angular);
                (*first, *second) = (3, 3);
                rest.fill(0);
            }
            (Some(None), [first, second, rest @ ..]) if stack.stride >= 3 => {
                stack.push_position(&input);
                (*first, *second) = (3, 0);
                rest.fill(0);
            }
            (_, task_rows) => self.push_tasks(&mut stack, &input, task_rows),
        }
        let (offset, squares) = (stack.offset, stack.squares);
        *rows = offset;
        *cost = 0.5 * squares;
    }

    /// The tasks pushed one by one (every stack but a built-in one for a pose target).
    #[inline]
    fn push_tasks(&self, stack: &mut Stack<'_>, input: &TaskInput<'_>, task_rows: &mut [usize]) {
        // -0 - d is -d exactly, signed zeros included: the first task's share is `-J^T r`.
        stack.gradient.fill(-0.0);
        let input = *input;
        match (self.tasks.built_in(), task_rows) {
            (BuiltIn::Pose(position, orientation), [first, second, rest @ ..]) => {
                *first = stack.push(&position, &input);
                *second = stack.push(&orientation, &input);
                rest.fill(0);
            }
            (BuiltIn::FreeAxis(position, free), [first, second, rest @ ..]) => {
                *first = stack.push(&position, &input);
                *second = stack.push(&free, &input);
                rest.fill(0);
            }
            (_, task_rows) => {
                for (task, task_rows) in self.tasks.list().iter().zip(task_rows.iter_mut()) {
                    *task_rows = stack.push(&**task, &input);
                }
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
        if let Some(bodies) = &self.bodies.0 {
            return self.evaluate_body_constraints(bodies, out, derivatives);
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
                    // Spheres (the common case) by their closed form here, inlined.
                    let sphere = obstacle.shape().get::<Sphere>();
                    let closed = match sphere {
                        Some(s) => Some(segment_sphere(a, b, segment.radius, &s.center, s.radius)),
                        None => obstacle.closed_form_proximity(a, b, segment.radius),
                    };
                    let proximity = match closed {
                        Some(proximity) => proximity,
                        None => {
                            let bound = obstacle.clearance_lower_bound(a, b, segment.radius);
                            if bound > self.safety_margin + CULL_DISTANCE {
                                out.clearances[j] = bound;
                                out.constraints[j] = self.safety_margin - bound;
                                if derivatives {
                                    slots.fill(0.0);
                                }
                                continue;
                            }
                            obstacle.proximity(a, b, segment.radius)
                        }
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

    /// [`Problem::evaluate_constraints`] for a robot of link bodies: each pair's smallest
    /// clearance over its shapes, culled by bounding spheres beyond [`CULL_DISTANCE`], the
    /// gradient from the witness points (`grad g = -J_p(witness)^T n`; both bodies' for a link
    /// pair). Fixed bodies carry no Jacobian.
    fn evaluate_body_constraints(&self, bodies: &BodySet, out: &mut Evaluation, derivatives: bool) {
        let robot = &self.robot;
        bodies.place(&out.kinematics, &mut out.body_frames);
        let (kin, frames) = (&out.kinematics, &out.body_frames);
        let dof = robot.dof();
        let self_margin = self.self_collision.as_ref().map_or(0.0, |s| s.margin);
        for (j, pair) in self.pairs.iter().enumerate() {
            let slots = &mut out.constraint_gradients.as_mut_slice()[j * dof..(j + 1) * dof];
            let (margin, bound) = match *pair {
                Pair::LinkObstacle { link, obstacle } => {
                    (self.safety_margin, bodies.obstacle_bound(link, &frames[link], &self.obstacles[obstacle]))
                }
                Pair::LinkLink { a, b } => (self_margin, bodies.body_bound(a, &frames[a], b, &frames[b])),
            };
            if bound > margin + CULL_DISTANCE {
                out.clearances[j] = bound;
                out.constraints[j] = margin - bound;
                if derivatives {
                    slots.fill(0.0);
                }
                continue;
            }
            let (p, carriers) = match *pair {
                Pair::LinkObstacle { link, obstacle } => (
                    bodies.obstacle_proximity(link, &frames[link], obstacle, &self.obstacles[obstacle]),
                    (bodies.bodies[link].carried_by, 0),
                ),
                Pair::LinkLink { a, b } => (
                    bodies.body_proximity(a, &frames[a], b, &frames[b]),
                    (bodies.bodies[a].carried_by, bodies.bodies[b].carried_by),
                ),
            };
            out.clearances[j] = p.clearance;
            out.constraints[j] = margin - p.clearance;
            if derivatives {
                slots.fill(0.0);
                if p.clearance.is_finite() {
                    add_point_jacobian_transpose(robot, kin, &p.point_a, carriers.0, &p.normal, -1.0, slots);
                    if matches!(pair, Pair::LinkLink { .. }) {
                        add_point_jacobian_transpose(robot, kin, &p.point_b, carriers.1, &p.normal, 1.0, slots);
                    }
                }
            }
        }
    }

    /// Adds the curvature of the tasks, `sum_k r_k d^2 r_k / dq^2` over the stacked rows of
    /// those that give it ([`Task::add_curvature`]; the orientation tasks leave it out), to
    /// `hessian` (`dof x dof`): the part of the cost's exact Hessian that Gauss-Newton's `J^T J`
    /// leaves out. `eval` is the evaluation the tasks were last made in, for `goal`.
    pub fn add_curvature(&self, eval: &Evaluation, goal: &Goal, hessian: &mut nalgebra::DMatrix<Real>) {
        let input = TaskInput {
            robot: &self.robot,
            q: eval.evaluated_at.as_slice(),
            kinematics: &eval.kinematics,
            position: &eval.position,
            rotation: &eval.rotation,
            goal,
            previous: eval.previous.as_slice(),
        };
        let mut offset = 0;
        for (task, &height) in self.tasks.list().iter().zip(&eval.task_rows) {
            if height > 0 {
                task.add_curvature(&input, &eval.residual.as_slice()[offset..offset + height], hessian);
                offset += height;
            }
        }
    }

    /// Signed clearances of every pair at `q` (m), into `out` (length `constraint_count`), exact
    /// (no pair is culled). Used to measure a path against obstacles it was not planned with.
    pub fn clearances(&self, kinematics: &mut KinematicsData, q: &[Real], out: &mut DVector<Real>) {
        forward_kinematics(&self.robot, kinematics, q);
        if let Some(bodies) = &self.bodies.0 {
            // Frames computed pair by pair: no buffer to allocate (this runs per swept sample).
            for (j, pair) in self.pairs.iter().enumerate() {
                out[j] = bodies.pair_clearance(kinematics, pair, &self.obstacles);
            }
            return;
        }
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use nalgebra::{DVector, Point3};

    use super::Problem;
    use crate::Real;
    use crate::integrate::{Integrator, IntegratorKind, IntegratorSettings, Statistics, StopReason, Tolerances};
    use crate::kinematics::{KinematicsData, forward_kinematics};
    use crate::model::Robot;
    use crate::network::Network;
    use crate::problem::tasks::{ErrorKind, Task, TaskInput, TaskRows};
    use crate::problem::{Bounds, Goal};

    /// One row, `w (value - q_joint)`: holds a joint at a value (a posture task of one joint),
    /// its error in rad.
    #[derive(Debug)]
    struct HoldJoint {
        joint: usize,
        value: Real,
        weight: Real,
    }

    impl Task for HoldJoint {
        fn name(&self) -> &'static str {
            "hold_joint"
        }

        fn max_rows(&self) -> usize {
            1
        }

        fn rows(&self, _: &Goal) -> usize {
            1
        }

        fn error_kind(&self) -> ErrorKind {
            ErrorKind::Orientation
        }

        fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
            rows.set_residual(&[self.weight * (self.value - input.q[self.joint])]);
            for i in 0..rows.columns() {
                rows.set_column(i, &[if i == self.joint { self.weight } else { 0.0 }]);
            }
            (self.value - input.q[self.joint]).abs()
        }
    }

    fn degrees(values: [Real; 7]) -> Vec<Real> {
        values.iter().map(|v| v.to_radians()).collect()
    }

    /// The PA-10 with the position and orientation tasks and a fourth row holding joint 2.
    fn stacked(value: Real) -> Problem {
        let mut problem = Problem::new(Robot::pa10(), Vec::new(), 0.01).unwrap_or_else(|e| panic!("{e}"));
        let mut list = problem.tasks.list().to_vec();
        list.push(Arc::new(HoldJoint { joint: 2, value, weight: 0.5 }));
        problem.tasks = crate::problem::tasks::Tasks::new(list);
        problem
    }

    #[test]
    fn a_task_of_another_height_stacks_into_the_residual_gradient_and_conditioning() {
        let problem = stacked(0.3);
        assert_eq!(problem.tasks.max_rows(), 7);
        // A stack of its own goes task by task; the built-in ones are recognised.
        use crate::problem::tasks::BuiltIn;
        assert!(matches!(problem.tasks.built_in(), BuiltIn::None));
        let standard = Problem::new(Robot::pa10(), Vec::new(), 0.01).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(standard.tasks.built_in(), BuiltIn::Pose(..)));
        let free = crate::problem::OrientationWeights::new([1.0, 0.0, 1.0]).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(standard.with_orientation_weights(free).tasks.built_in(), BuiltIn::FreeAxis(..)));
        let mut eval = problem.evaluation();
        let q = degrees([10.0, 30.0, 5.0, 60.0, -20.0, 45.0, 10.0]);
        let goal = Goal::from(Point3::new(0.5, 0.2, 0.6));
        problem.evaluate(&mut eval, &q, &goal, true);
        // Position (3 rows), no orientation for a position target, then the held joint.
        assert_eq!((eval.rows(), eval.task_rows.as_slice()), (4, &[3, 0, 1][..]));
        assert_eq!(eval.residual()[3], 0.5 * (0.3 - q[2]));
        assert_eq!(eval.orientation_error(), (0.3 - q[2]).abs());
        // The gradient of the stacked cost against central differences.
        let (mut plus, mut minus) = (problem.evaluation(), problem.evaluation());
        for i in 0..7 {
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            problem.evaluate(&mut plus, &qp, &goal, false);
            problem.evaluate(&mut minus, &qm, &goal, false);
            let fd = (plus.cost() - minus.cost()) / (2.0 * h);
            assert!((fd - eval.gradient()[i]).abs() < 1e-8, "joint {i}: {fd} vs {}", eval.gradient()[i]);
        }
        // Conditioning of a 4-row stack: its smallest over largest singular value.
        let singular = eval.task_jacobian().into_owned().singular_values();
        let expected = singular.min() / singular.max();
        assert!((eval.conditioning() - expected).abs() < 1e-12 * expected.max(1.0), "{}", eval.conditioning());
    }

    #[test]
    fn the_integrators_solve_a_stack_of_another_height() {
        // A target the flange reaches with joint 2 at 0.3 rad: both rows can vanish together.
        let mut reached = degrees([10.0, 30.0, 0.0, 60.0, -20.0, 45.0, 10.0]);
        reached[2] = 0.3;
        let robot = Robot::pa10();
        let mut data = KinematicsData::new(&robot);
        forward_kinematics(&robot, &mut data, &reached);
        let target = Point3::from(data.tip.translation.vector);
        let problem = stacked(0.3);
        let bounds = Bounds::joint_limits(problem.robot());
        let network = Network { problem: &problem, bounds: &bounds, goal: target.into(), gain: 1.0, alpha: 1.0 };
        let settings = IntegratorSettings::default();
        let start = degrees([12.0, 28.0, 3.0, 62.0, -18.0, 44.0, 12.0]);
        for kind in IntegratorKind::ALL {
            let mut integrator = kind.build(7, 0);
            let mut eval = problem.evaluation();
            let (mut z, mut dz) = (DVector::from_column_slice(&start), DVector::zeros(7));
            let mut stats = Statistics::default();
            let stop = Tolerances::new(&settings, None);
            let reason = integrator.integrate(&network, &mut eval, &mut z, &mut dz, &settings, &stop, &mut stats);
            assert_eq!(reason, StopReason::Converged, "{kind:?}: {stats:?}");
            assert!(eval.position_error() <= 1e-9 && (z[2] - 0.3).abs() <= 1e-9, "{kind:?}: joint 2 at {}", z[2]);
        }
    }
}
