//! What a waypoint asks of the tool: a position, or a full pose.

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Rotation3};

use crate::Real;
use crate::error::{InputError, check_finite};
use crate::math::{RotationProblem, pose_from_row_major};

/// Largest absolute target coordinate (m, world frame): the bound obstacles and the base and tool
/// placements keep. Beyond it the position error's tolerance (1e-9 m) is below the coordinates'
/// rounding, and far enough out (1e154 m) its square overflows.
pub const MAX_TARGET_COORDINATE: Real = crate::model::MAX_PLACEMENT;

/// A target for the tool frame (the flange without a tool), in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Target {
    /// Reach a point (m); the orientation is free.
    Position(Point3<Real>),
    /// Reach a pose: the position (m) and the orientation, weighed per tool axis by the solver's
    /// orientation weights.
    Pose(Isometry3<Real>),
}

impl Target {
    /// The target position (m, world frame).
    pub fn position(&self) -> Point3<Real> {
        match self {
            Target::Position(p) => *p,
            Target::Pose(pose) => Point3::from(pose.translation.vector),
        }
    }

    /// Whether the orientation counts.
    pub fn is_pose(&self) -> bool {
        matches!(self, Target::Pose(_))
    }

    /// A pose target from a row-major homogeneous 4 x 4 matrix (numpy's layout), its rotation
    /// checked and made exact as [`crate::math::pose_from_matrix`] says. `name` and `index` label
    /// the error.
    ///
    /// # Errors
    /// [`InputError::InvalidRotation`] (or [`InputError::NonFinite`]) saying what is wrong.
    pub fn from_row_major(values: &[Real; 16], name: &'static str, index: Option<usize>) -> Result<Self, InputError> {
        if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
            return Err(InputError::NonFinite { name, index: index.unwrap_or(0) * 16 + bad, value: values[bad] });
        }
        pose_from_row_major(values).map(Target::Pose).map_err(|problem: RotationProblem| InputError::InvalidRotation {
            name,
            index,
            problem,
        })
    }

    /// Checks that every number is finite and the position within [`MAX_TARGET_COORDINATE`] on
    /// every axis (`name` and `index` label the error).
    ///
    /// # Errors
    /// [`InputError::NonFinite`], or [`InputError::OutOfScale`] naming the target's row and axis.
    pub(crate) fn check(&self, name: &'static str, index: usize) -> Result<(), InputError> {
        match self {
            Target::Position(p) => check_finite(name, p.coords.as_slice(), 3).map_err(|e| shift_index(e, 3 * index))?,
            Target::Pose(pose) => {
                let (t, q) = (pose.translation.vector, pose.rotation.coords);
                let values = [t[0], t[1], t[2], q[0], q[1], q[2], q[3]];
                check_finite(name, &values, 7).map_err(|e| shift_index(e, 7 * index))?;
            }
        }
        let position = self.position();
        match position.iter().zip(["x", "y", "z"]).find(|(v, _)| v.abs() > MAX_TARGET_COORDINATE) {
            Some((&value, axis)) => {
                Err(InputError::OutOfScale { name, row: Some(index), what: format!("has {axis} ="), value })
            }
            None => Ok(()),
        }
    }
}

fn shift_index(error: InputError, offset: usize) -> InputError {
    match error {
        InputError::NonFinite { name, index, value } => InputError::NonFinite { name, index: index + offset, value },
        other => other,
    }
}

impl From<Point3<Real>> for Target {
    fn from(p: Point3<Real>) -> Self {
        Target::Position(p)
    }
}

impl From<&Point3<Real>> for Target {
    fn from(p: &Point3<Real>) -> Self {
        Target::Position(*p)
    }
}

impl From<Isometry3<Real>> for Target {
    fn from(pose: Isometry3<Real>) -> Self {
        Target::Pose(pose)
    }
}

impl From<&Isometry3<Real>> for Target {
    fn from(pose: &Isometry3<Real>) -> Self {
        Target::Pose(*pose)
    }
}

impl From<IsometryMatrix3<Real>> for Target {
    fn from(pose: IsometryMatrix3<Real>) -> Self {
        Target::Pose(Isometry3::from_parts(
            pose.translation,
            nalgebra::UnitQuaternion::from_rotation_matrix(&pose.rotation),
        ))
    }
}

impl From<&Target> for Target {
    fn from(t: &Target) -> Self {
        *t
    }
}

/// A target as the problem evaluates it: the position, and the rotation matrix when the
/// orientation counts (converted once per solve, not per evaluation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Target position (m, world frame).
    pub position: Point3<Real>,
    /// Target rotation of the tool frame (world frame), for a pose target.
    pub rotation: Option<Rotation3<Real>>,
}

impl From<&Target> for Goal {
    fn from(target: &Target) -> Self {
        match target {
            Target::Position(p) => Goal { position: *p, rotation: None },
            Target::Pose(pose) => Goal {
                position: Point3::from(pose.translation.vector),
                rotation: Some(pose.rotation.to_rotation_matrix()),
            },
        }
    }
}

impl From<Target> for Goal {
    fn from(target: Target) -> Self {
        Goal::from(&target)
    }
}

impl From<Point3<Real>> for Goal {
    fn from(p: Point3<Real>) -> Self {
        Goal { position: p, rotation: None }
    }
}

impl From<&Point3<Real>> for Goal {
    fn from(p: &Point3<Real>) -> Self {
        Goal { position: *p, rotation: None }
    }
}
