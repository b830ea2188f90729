//! Obstacle shapes, behind one type with a proximity query so new shapes join in one place.

use nalgebra::Point3;

use super::segment::{Proximity, segment_sphere};
use crate::Real;
use crate::error::InputError;

/// A sphere obstacle: centre (base frame, m) and radius (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sphere {
    /// Centre in the base frame (m).
    pub center: Point3<Real>,
    /// Radius (m), >= 0.
    pub radius: Real,
}

impl Sphere {
    /// A sphere at `center` (m, base frame) with `radius` (m).
    pub fn new(center: [Real; 3], radius: Real) -> Self {
        Self { center: Point3::from(center), radius }
    }
}

/// An obstacle in the workspace. Every shape answers the same proximity query, so the solver
/// never sees shape arithmetic.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Obstacle {
    /// A sphere (the paper's obstacle).
    Sphere(Sphere),
}

impl From<Sphere> for Obstacle {
    fn from(sphere: Sphere) -> Self {
        Obstacle::Sphere(sphere)
    }
}

impl Obstacle {
    /// Proximity of the capsule of radius `link_radius` (m) around segment `a -> b` to this obstacle.
    #[inline]
    pub fn proximity(&self, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        match self {
            Obstacle::Sphere(s) => segment_sphere(a, b, link_radius, &s.center, s.radius),
        }
    }

    /// Checks the obstacle's numbers (`index` is its place in the list, for the message).
    pub fn validate(&self, index: usize) -> Result<(), InputError> {
        match self {
            Obstacle::Sphere(s) => {
                if !s.center.iter().all(|v| v.is_finite()) {
                    return Err(InputError::InvalidObstacle {
                        index,
                        reason: format!("sphere centre {:?} is not finite", s.center.coords.as_slice()),
                    });
                }
                if !s.radius.is_finite() || s.radius < 0.0 {
                    return Err(InputError::InvalidObstacle {
                        index,
                        reason: format!("sphere radius {} must be finite and >= 0", s.radius),
                    });
                }
                Ok(())
            }
        }
    }
}
