//! The planning problem (paper eq. 11): track a point with the flange, keep the links clear.

use nalgebra::{DVector, Point3};

use super::evaluation::{Evaluation, EvaluationState};
use crate::Real;
use crate::collision::Obstacle;
use crate::error::InputError;
use crate::kinematics::{
    KinematicsData, add_point_jacobian_transpose, forward_kinematics, point_jacobian, point_position,
};
use crate::model::Robot;

/// `min 1/2 |x_d - p(q)|^2` subject to the box and `g_j(q) = ds - clearance_j(q) <= 0` for every
/// pair of link segment and obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    robot: Robot,
    obstacles: Vec<Obstacle>,
    safety_margin: Real,
}

impl Problem {
    /// A problem for `robot` among `obstacles` with the clearance kept >= `safety_margin` (m).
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
        Ok(Self { robot, obstacles, safety_margin })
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

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Number of constraints: link segments times obstacles.
    pub fn constraint_count(&self) -> usize {
        self.robot.segments().len() * self.obstacles.len()
    }

    /// A workspace for [`Problem::evaluate`].
    pub fn evaluation(&self) -> Evaluation {
        Evaluation::new(KinematicsData::new(&self.robot), self.dof(), self.constraint_count())
    }

    /// Evaluates cost, gradient and constraints at `q` for `target` (base frame, m) into `out`;
    /// with `derivatives` also the flange position Jacobian and the constraint gradients.
    /// Does not allocate.
    pub fn evaluate(&self, out: &mut Evaluation, q: &[Real], target: &Point3<Real>, derivatives: bool) {
        let robot = &self.robot;
        let reusable = match out.state {
            EvaluationState::Empty => false,
            EvaluationState::Values => !derivatives,
            EvaluationState::Derivatives => true,
        };
        if reusable && out.evaluated_at.as_slice() == q {
            // Same configuration, new target: only the error and the cost gradient change.
            self.retarget(out, target);
            return;
        }
        out.evaluated_at.copy_from_slice(q);
        out.state = if derivatives { EvaluationState::Derivatives } else { EvaluationState::Values };
        forward_kinematics(robot, &mut out.kinematics, q);
        let kin = &out.kinematics;
        out.position = Point3::from(kin.tip.translation.vector);
        out.error = target - out.position;
        out.cost = 0.5 * out.error.norm_squared();
        if derivatives {
            // grad f = -J_p^T e, from the Jacobian the integrators need anyway.
            point_jacobian(robot, kin, &out.position, robot.dof(), &mut out.position_jacobian);
            out.gradient.gemv_tr(-1.0, &out.position_jacobian, &out.error, 0.0);
        } else {
            out.gradient.fill(0.0);
            let dof = robot.dof();
            add_point_jacobian_transpose(robot, kin, &out.position, dof, &out.error, -1.0, out.gradient.as_mut_slice());
        }
        let n_obstacles = self.obstacles.len();
        if n_obstacles == 0 {
            return;
        }
        for (s, segment) in robot.segments().iter().enumerate() {
            let a = point_position(kin, &segment.start);
            let b = point_position(kin, &segment.end);
            for (o, obstacle) in self.obstacles.iter().enumerate() {
                let j = s * n_obstacles + o;
                let proximity = obstacle.proximity(&a, &b, segment.radius);
                out.clearances[j] = proximity.clearance;
                out.constraints[j] = self.safety_margin - proximity.clearance;
                if derivatives {
                    // grad g = -J_{m*}^T n with J_{m*} = (1 - t) J_a + t J_b at fixed t.
                    let dof = robot.dof();
                    let slots = &mut out.constraint_gradients.as_mut_slice()[j * dof..(j + 1) * dof];
                    slots.fill(0.0);
                    add_point_jacobian_transpose(
                        robot,
                        kin,
                        &a,
                        segment.start.carried_by,
                        &proximity.normal,
                        -(1.0 - proximity.t),
                        slots,
                    );
                    add_point_jacobian_transpose(
                        robot,
                        kin,
                        &b,
                        segment.end.carried_by,
                        &proximity.normal,
                        -proximity.t,
                        slots,
                    );
                }
            }
        }
    }

    /// Updates the target-dependent parts of `out` (error, cost, cost gradient) for `target`.
    fn retarget(&self, out: &mut Evaluation, target: &Point3<Real>) {
        out.error = target - out.position;
        out.cost = 0.5 * out.error.norm_squared();
        if out.state == EvaluationState::Derivatives {
            out.gradient.gemv_tr(-1.0, &out.position_jacobian, &out.error, 0.0);
        } else {
            out.gradient.fill(0.0);
            let dof = self.robot.dof();
            let kin = &out.kinematics;
            add_point_jacobian_transpose(
                &self.robot,
                kin,
                &out.position,
                dof,
                &out.error,
                -1.0,
                out.gradient.as_mut_slice(),
            );
        }
    }

    /// Signed clearances of every link-obstacle pair at `q` (m), into `out` (length
    /// `constraint_count`). Used to measure a path against obstacles it was not planned with.
    pub fn clearances(&self, kinematics: &mut KinematicsData, q: &[Real], out: &mut DVector<Real>) {
        forward_kinematics(&self.robot, kinematics, q);
        let n_obstacles = self.obstacles.len();
        for (s, segment) in self.robot.segments().iter().enumerate() {
            let a = point_position(kinematics, &segment.start);
            let b = point_position(kinematics, &segment.end);
            for (o, obstacle) in self.obstacles.iter().enumerate() {
                out[s * n_obstacles + o] = obstacle.proximity(&a, &b, segment.radius).clearance;
            }
        }
    }
}
