//! Scalars and rigid transforms coming in from users: the leaf every other module builds on.
//!
//! A rotation a user hands over (a quaternion, a 3 x 3 matrix, the block of a 4 x 4 transform) is
//! checked here once, with one tolerance, and turned into an exact rotation: a quaternion whose
//! norm is within [`QUATERNION_NORM_TOL`] of 1 is normalised; a matrix orthonormal to
//! [`ROTATION_TOL`] with determinant +1 is projected onto the nearest rotation (SVD). Anything
//! else is refused with the reason, never guessed at.

use nalgebra::{Isometry3, Matrix3, Matrix4, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The scalar type used throughout (metres, radians, seconds).
pub type Real = f64;

/// Largest entry of `|R^T R - I|` accepted for a rotation given as a matrix.
pub const ROTATION_TOL: Real = 1e-6;
/// Largest `| |q| - 1 |` accepted for a unit quaternion.
pub const QUATERNION_NORM_TOL: Real = 1e-6;

/// Why a rotation or rigid transform was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RotationProblem {
    /// A NaN or infinite entry.
    #[error("it has a non-finite entry")]
    NotFinite,
    /// A quaternion whose norm is not 1.
    #[error("quaternion norm {norm} is not 1 (tolerance {QUATERNION_NORM_TOL})")]
    QuaternionNorm {
        /// Its norm.
        norm: Real,
    },
    /// A matrix whose columns are not orthonormal.
    #[error("rotation block is not orthonormal: max |R^T R - I| = {deviation:e} (tolerance {ROTATION_TOL})")]
    NotOrthonormal {
        /// The largest entry of `|R^T R - I|`.
        deviation: Real,
    },
    /// An orthonormal matrix with determinant -1: a reflection, not a rotation.
    #[error("rotation block has determinant {determinant}: a reflection, not a rotation")]
    Reflection {
        /// Its determinant.
        determinant: Real,
    },
    /// A 4 x 4 transform whose last row is not (0, 0, 0, 1).
    #[error("last row is {row:?}, expected [0, 0, 0, 1]")]
    BadLastRow {
        /// The row given.
        row: [Real; 4],
    },
}

/// The unit quaternion `w + x i + y j + z k` from `[w, x, y, z]`, normalised.
///
/// # Errors
/// [`RotationProblem::NotFinite`] or [`RotationProblem::QuaternionNorm`].
pub fn quaternion_wxyz(wxyz: [Real; 4]) -> Result<UnitQuaternion<Real>, RotationProblem> {
    if wxyz.iter().any(|v| !v.is_finite()) {
        return Err(RotationProblem::NotFinite);
    }
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOL {
        return Err(RotationProblem::QuaternionNorm { norm });
    }
    Ok(UnitQuaternion::new_normalize(q))
}

/// The rotation nearest to `m` (Frobenius norm), when `m` is a rotation to [`ROTATION_TOL`].
///
/// # Errors
/// [`RotationProblem::NotFinite`], [`RotationProblem::NotOrthonormal`] or
/// [`RotationProblem::Reflection`].
pub fn rotation_from_matrix(m: &Matrix3<Real>) -> Result<Rotation3<Real>, RotationProblem> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(RotationProblem::NotFinite);
    }
    let deviation = (m.transpose() * m - Matrix3::identity()).abs().max();
    if deviation > ROTATION_TOL {
        return Err(RotationProblem::NotOrthonormal { deviation });
    }
    let determinant = m.determinant();
    if determinant < 0.0 {
        return Err(RotationProblem::Reflection { determinant });
    }
    if deviation == 0.0 {
        return Ok(Rotation3::from_matrix_unchecked(*m));
    }
    // Polar decomposition: the orthogonal factor U V^T of the SVD is the nearest rotation (det > 0
    // and a small deviation keep every singular value near 1, so no sign flip is needed).
    let svd = m.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => Ok(Rotation3::from_matrix_unchecked(u * v_t)),
        _ => Err(RotationProblem::NotOrthonormal { deviation }),
    }
}

/// A rigid transform from a homogeneous 4 x 4 matrix (rotation block checked as in
/// [`rotation_from_matrix`], last row exactly (0, 0, 0, 1)).
///
/// # Errors
/// A [`RotationProblem`] saying which check failed.
pub fn pose_from_matrix(m: &Matrix4<Real>) -> Result<Isometry3<Real>, RotationProblem> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(RotationProblem::NotFinite);
    }
    let row = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if row != [0.0, 0.0, 0.0, 1.0] {
        return Err(RotationProblem::BadLastRow { row });
    }
    let rotation = rotation_from_matrix(&m.fixed_view::<3, 3>(0, 0).into_owned())?;
    let translation = Translation3::from(Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]));
    Ok(Isometry3::from_parts(translation, UnitQuaternion::from_rotation_matrix(&rotation)))
}

/// A rigid transform from a row-major 4 x 4 matrix given as 16 values (numpy's layout).
///
/// # Errors
/// As [`pose_from_matrix`].
pub fn pose_from_row_major(values: &[Real; 16]) -> Result<Isometry3<Real>, RotationProblem> {
    pose_from_matrix(&Matrix4::from_row_slice(values))
}

/// The radical inverse of `index` in `base`: its digits mirrored behind the point, in [0, 1).
pub(crate) fn radical_inverse(mut index: u64, base: u64) -> Real {
    let (mut value, mut scale) = (0.0, 1.0);
    let inverse = 1.0 / base as Real;
    while index > 0 {
        scale *= inverse;
        value += (index % base) as Real * scale;
        index /= base;
    }
    value
}

/// The Halton bases: the first primes, one per dimension.
pub(crate) const HALTON_PRIMES: [u64; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// Coordinate `dimension` of point `index` of a Halton sequence rotated by `shift` (in [0, 1), a
/// Cranley-Patterson rotation), in [0, 1). The bases are the first `bases` of [`HALTON_PRIMES`]
/// (1 to 16), reused in turn by dimensions past them; each dimension's own shift keeps those
/// apart. Sequences that fixed their base count keep it, so their points stay the same.
pub(crate) fn shifted_halton(index: u64, dimension: usize, bases: usize, shift: Real) -> Real {
    let bases = bases.clamp(1, HALTON_PRIMES.len());
    (radical_inverse(index, HALTON_PRIMES[dimension % bases]) + shift).fract()
}

/// SplitMix64: a well-mixed 64-bit value from `state` (Steele, Lea & Flood 2014).
pub(crate) fn splitmix64(state: u64) -> u64 {
    let mut z = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform value in [0, 1) from `state`.
pub(crate) fn unit(state: u64) -> Real {
    (splitmix64(state) >> 11) as Real / (1u64 << 53) as Real
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifted_halton_keeps_both_base_tables() {
        // The self-collision samples cycled through 8 primes, the restarts through 16: past the
        // eighth dimension the two differ, and each must keep its own points.
        const EIGHT: [u64; 8] = [2, 3, 5, 7, 11, 13, 17, 19];
        for dimension in 0..40 {
            for index in [1_u64, 2, 7, 255, 256, 1 << 20] {
                let shift = unit(dimension as u64);
                let eight = (radical_inverse(index, EIGHT[dimension % 8]) + shift).fract();
                let sixteen = (radical_inverse(index, HALTON_PRIMES[dimension % 16]) + shift).fract();
                assert_eq!(shifted_halton(index, dimension, 8, shift).to_bits(), eight.to_bits());
                assert_eq!(shifted_halton(index, dimension, 16, shift).to_bits(), sixteen.to_bits());
            }
        }
    }

    #[test]
    fn rotations_in_are_checked_and_made_exact() {
        let r = Rotation3::from_euler_angles(0.3, -1.2, 2.0);
        let noisy = r.matrix() + Matrix3::repeat(3e-8);
        let fixed = rotation_from_matrix(&noisy).unwrap_or_else(|_| Rotation3::identity());
        assert!((fixed.matrix().transpose() * fixed.matrix() - Matrix3::identity()).abs().max() < 1e-15);
        assert!((fixed.matrix() - r.matrix()).abs().max() < 1e-7);
        let reflection = -r.matrix();
        assert!(matches!(rotation_from_matrix(&reflection), Err(RotationProblem::Reflection { .. })));
        let skewed = r.matrix() + Matrix3::repeat(1e-3);
        assert!(matches!(rotation_from_matrix(&skewed), Err(RotationProblem::NotOrthonormal { .. })));
        let mut m = r.to_homogeneous();
        m[(3, 0)] = 0.5;
        assert!(matches!(pose_from_matrix(&m), Err(RotationProblem::BadLastRow { .. })));
        assert!(matches!(quaternion_wxyz([1.0, 0.0, 0.0, 1e-2]), Err(RotationProblem::QuaternionNorm { .. })));
        let q = quaternion_wxyz([0.5, 0.5, 0.5, 0.5 + 1e-7]).unwrap_or_else(|_| UnitQuaternion::identity());
        assert!((q.into_inner().norm() - 1.0).abs() < 1e-15);
        assert!(matches!(quaternion_wxyz([Real::NAN, 0.0, 0.0, 1.0]), Err(RotationProblem::NotFinite)));
    }
}
