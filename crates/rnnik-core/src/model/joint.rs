//! One movable joint of a serial chain.

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Unit, Vector3};

use crate::Real;
use crate::error::ModelError;

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about the axis (rad).
    Revolute,
    /// Translation along the axis (m).
    Prismatic,
}

/// A movable joint.
///
/// Its frame is `origin` composed onto the moving frame of the joint before it (the base frame for
/// the first joint), fixed joints in between folded in. The joint then moves by its value along or
/// about `axis`, expressed in its own frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Joint {
    /// Name (from the URDF, or `joint1`.. for the built-in table).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Transform from the previous joint's moving frame to this joint's frame.
    pub origin: IsometryMatrix3<Real>,
    /// Unit axis in this joint's frame.
    pub axis: Unit<Vector3<Real>>,
    /// Lower position limit (rad or m).
    pub lower: Real,
    /// Upper position limit (rad or m).
    pub upper: Real,
    /// Speed limit (rad/s or m/s), `inf` when the joint has none.
    pub velocity: Real,
    /// Acceleration limit (rad/s^2 or m/s^2), `inf` when the joint has none (the default: URDF
    /// carries none; set it with [`Robot::with_limits`](super::Robot::with_limits)).
    pub acceleration: Real,
}

impl Joint {
    /// The joint's own motion for value `q`: a rotation about, or a translation along, its axis.
    #[inline]
    pub fn motion(&self, q: Real) -> IsometryMatrix3<Real> {
        match self.kind {
            JointKind::Revolute => {
                IsometryMatrix3::from_parts(Translation3::identity(), Rotation3::from_axis_angle(&self.axis, q))
            }
            JointKind::Prismatic => {
                IsometryMatrix3::from_parts(Translation3::from(self.axis.into_inner() * q), Rotation3::identity())
            }
        }
    }

    /// Checks the joint's numbers: finite origin and axis, lower <= upper, velocity > 0,
    /// acceleration > 0 (`inf` for none).
    pub fn validate(&self) -> Result<(), ModelError> {
        let origin_finite = self.origin.translation.vector.iter().all(|v| v.is_finite())
            && self.origin.rotation.matrix().iter().all(|v| v.is_finite());
        if !origin_finite {
            return Err(ModelError::InvalidGeometry {
                joint: self.name.clone(),
                field: "origin",
                reason: "it has a non-finite value".into(),
            });
        }
        if !self.axis.iter().all(|v| v.is_finite()) {
            return Err(ModelError::InvalidGeometry {
                joint: self.name.clone(),
                field: "axis",
                reason: "it has a non-finite value".into(),
            });
        }
        let limits_ok = !self.lower.is_nan()
            && !self.upper.is_nan()
            && self.lower <= self.upper
            && self.lower < Real::INFINITY
            && self.upper > Real::NEG_INFINITY
            && !self.velocity.is_nan()
            && self.velocity > 0.0;
        if !limits_ok {
            return Err(ModelError::InvalidLimits {
                joint: self.name.clone(),
                lower: self.lower,
                upper: self.upper,
                velocity: self.velocity,
            });
        }
        if self.acceleration.is_nan() || self.acceleration <= 0.0 {
            return Err(ModelError::InvalidJointLimit {
                joint: self.name.clone(),
                field: "acceleration",
                value: self.acceleration,
                requirement: "must be > 0 (inf for no limit)",
            });
        }
        Ok(())
    }
}
