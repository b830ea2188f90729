//! Targets and rigid transforms between numpy and the core: a (3,) position or a (4, 4) pose, or
//! stacks of them, and `rnnik.pose`.

use nalgebra::{IsometryMatrix3, Point3, Rotation3};
use pyo3::prelude::*;

use rnnik_core::math::{pose_from_row_major, quaternion_wxyz, rotation_from_matrix};
use rnnik_core::{InputError, Target};

use crate::convert;
use crate::errors::{ArgumentError, BindingError};

/// One target: shape (3,) (a position) or (4, 4) (a pose).
pub(crate) fn target(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Target> {
    let floats = convert::floats(obj, name)?;
    match floats.shape.as_slice() {
        [3] => Ok(Target::Position(Point3::new(floats.values[0], floats.values[1], floats.values[2]))),
        [4, 4] => pose_target(&floats.values, name, None),
        shape => Err(ArgumentError::Shape { name, expected: "(3,) or (4, 4)".into(), got: shape.to_vec() }.into()),
    }
}

/// A stack of targets: shape (N, 3) (positions) or (N, 4, 4) (poses); an empty list is none.
pub(crate) fn targets(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<Target>> {
    let floats = convert::floats(obj, name)?;
    match floats.shape.as_slice() {
        [_, 3] => Ok(floats.values.chunks_exact(3).map(|c| Target::Position(Point3::new(c[0], c[1], c[2]))).collect()),
        [_, 4, 4] => floats.values.chunks_exact(16).enumerate().map(|(k, c)| pose_target(c, name, Some(k))).collect(),
        [0] => Ok(Vec::new()),
        shape => Err(ArgumentError::Shape { name, expected: "(N, 3) or (N, 4, 4)".into(), got: shape.to_vec() }.into()),
    }
}

fn pose_target(values: &[f64], name: &'static str, index: Option<usize>) -> PyResult<Target> {
    let values: &[f64; 16] = values
        .try_into()
        .map_err(|_| BindingError::from(InputError::SizeMismatch { name, got: values.len(), expected: 16 }))?;
    Ok(Target::from_row_major(values, name, index).map_err(BindingError::from)?)
}

/// A rigid transform from a (4, 4) array (`name` labels the errors).
pub(crate) fn transform(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<IsometryMatrix3<f64>> {
    let floats = convert::floats(obj, name)?;
    let values: &[f64; 16] = match floats.shape.as_slice() {
        [4, 4] => floats.values.as_slice().try_into().map_err(|_| {
            BindingError::from(InputError::SizeMismatch { name, got: floats.values.len(), expected: 16 })
        })?,
        shape => return Err(ArgumentError::Shape { name, expected: "(4, 4)".into(), got: shape.to_vec() }.into()),
    };
    let pose = pose_from_row_major(values)
        .map_err(|problem| BindingError::from(InputError::InvalidRotation { name, index: None, problem }))?;
    Ok(IsometryMatrix3::from_parts(pose.translation, pose.rotation.to_rotation_matrix()))
}

/// A (4, 4) numpy array of a rigid transform.
pub(crate) fn pose_array<'py>(
    py: Python<'py>,
    pose: &IsometryMatrix3<f64>,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let m = pose.to_homogeneous();
    convert::array(py, &[4, 4], (0..4).flat_map(|i| (0..4).map(move |j| m[(i, j)])).collect())
}

/// A pose target as a (4, 4) homogeneous transform, from a position and exactly one rotation.
///
/// The quaternion's order is named by its keyword, never guessed: `quat_wxyz=(w, x, y, z)` or
/// `quat_xyzw=(x, y, z, w)` (SciPy's order). A quaternion whose norm is within 1e-6 of 1 is
/// normalised; a 3 x 3 `rotation` orthonormal to 1e-6 with determinant +1 is projected onto the
/// nearest rotation. Without a rotation the pose has the identity orientation.
///
/// Args:
///     position (array_like): shape (3,), m.
///     quat_wxyz (array_like | None): shape (4,), scalar first.
///     quat_xyzw (array_like | None): shape (4,), scalar last.
///     rotation (array_like | None): shape (3, 3), a rotation matrix.
///
/// Returns:
///     numpy.ndarray: shape (4, 4), float64; rotation block exactly orthonormal.
///
/// Raises:
///     InputError: more than one rotation given, a wrong shape, a non-finite value, a boolean
///         array, a quaternion off unit norm, or a matrix that is not a proper rotation (a
///         reflection included).
#[pyfunction]
#[pyo3(signature = (position, quat_wxyz = None, quat_xyzw = None, rotation = None))]
pub(crate) fn pose<'py>(
    py: Python<'py>,
    position: &Bound<'py, PyAny>,
    quat_wxyz: Option<&Bound<'py, PyAny>>,
    quat_xyzw: Option<&Bound<'py, PyAny>>,
    rotation: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let p = convert::point(position, "position")?;
    let given = [quat_wxyz.is_some(), quat_xyzw.is_some(), rotation.is_some()].iter().filter(|&&g| g).count();
    if given > 1 {
        let reason = "give at most one of quat_wxyz, quat_xyzw and rotation".to_string();
        return Err(ArgumentError::Invalid { name: "rotation", reason }.into());
    }
    let invalid = |name: &'static str| {
        move |problem| BindingError::from(InputError::InvalidRotation { name, index: None, problem })
    };
    let r: Rotation3<f64> = if let Some(q) = quat_wxyz {
        let v = convert::rotation_vector(q, "quat_wxyz", 4)?;
        quaternion_wxyz([v[0], v[1], v[2], v[3]]).map_err(invalid("quat_wxyz"))?.to_rotation_matrix()
    } else if let Some(q) = quat_xyzw {
        let v = convert::rotation_vector(q, "quat_xyzw", 4)?;
        quaternion_wxyz([v[3], v[0], v[1], v[2]]).map_err(invalid("quat_xyzw"))?.to_rotation_matrix()
    } else if let Some(m) = rotation {
        let floats = convert::rotation_floats(m, "rotation")?;
        if floats.shape != [3, 3] {
            return Err(ArgumentError::Shape { name: "rotation", expected: "(3, 3)".into(), got: floats.shape }.into());
        }
        rotation_from_matrix(&nalgebra::Matrix3::from_row_slice(&floats.values)).map_err(invalid("rotation"))?
    } else {
        Rotation3::identity()
    };
    pose_array(py, &IsometryMatrix3::from_parts(p.coords.into(), r))
}
