//! `rnnik.Robot`: the immutable robot model, its kinematics and its pickled form.

use std::path::PathBuf;

use nalgebra::{IsometryMatrix3, Matrix3, Matrix4, Rotation3, Translation3, Unit, Vector3};
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};

use rnnik_core::kinematics::{KinematicsData, forward_kinematics, jacobian, point_position};
use rnnik_core::{Joint, JointKind, LinkPoint, LinkSegment, ModelError, Robot};

use crate::convert;
use crate::errors::{BindingError, guarded};

/// A serial robot arm: movable joints from the base to the tip (flange), and the link segments
/// kept clear of obstacles. Immutable; all positions in metres in the base frame, angles in
/// radians.
///
/// Build one with `Robot.pa10()`, `Robot.from_urdf(path, tip_link=...)` or
/// `Robot.from_urdf_string(xml, tip_link=...)`.
#[pyclass(frozen, module = "rnnik", name = "Robot")]
pub(crate) struct PyRobot {
    pub(crate) inner: Robot,
}

impl PyRobot {
    /// Runs `f` on one configuration `q` (length `dof`) after forward kinematics, or on each row of
    /// a stack `(N, dof)`, and assembles the outputs (each of shape `item_shape`).
    fn map_configurations(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        item_shape: &[usize],
        mut f: impl FnMut(&Robot, &mut KinematicsData, &mut Vec<f64>),
    ) -> PyResult<Py<PyAny>> {
        let robot = &self.inner;
        let dof = robot.dof();
        let (rows, values) = convert::vector_or_stack(q, "q", dof)?;
        let mut data = KinematicsData::new(robot);
        let item_len: usize = item_shape.iter().product();
        let count = rows.unwrap_or(1);
        let mut out = Vec::with_capacity(count * item_len);
        guarded(|| {
            for k in 0..count {
                forward_kinematics(robot, &mut data, &values[k * dof..(k + 1) * dof]);
                f(robot, &mut data, &mut out);
            }
            Ok(())
        })?;
        let shape: Vec<usize> = match rows {
            Some(n) => std::iter::once(n).chain(item_shape.iter().copied()).collect(),
            None => item_shape.to_vec(),
        };
        Ok(convert::array(py, &shape, out)?.into_any().unbind())
    }
}

fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

fn pose_values(pose: &IsometryMatrix3<f64>) -> Vec<f64> {
    let m = pose.to_homogeneous();
    (0..4).flat_map(|i| (0..4).map(move |j| m[(i, j)])).collect()
}

fn pose_from_values(values: &[f64], what: &str) -> Result<IsometryMatrix3<f64>, ModelError> {
    let invalid = |reason: &str| ModelError::InvalidGeometry {
        joint: what.to_string(),
        field: "origin",
        reason: reason.to_string(),
    };
    if values.len() != 16 {
        return Err(invalid("a pose needs 16 values (a 4 x 4 matrix, row-major)"));
    }
    let m = Matrix4::from_row_slice(values);
    let rotation = Matrix3::from_fn(|i, j| m[(i, j)]);
    let translation = Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    Ok(IsometryMatrix3::from_parts(translation, Rotation3::from_matrix_unchecked(rotation)))
}

fn axis_from_values(values: &[f64], joint: &str) -> Result<Unit<Vector3<f64>>, ModelError> {
    let invalid = |reason: &str| ModelError::InvalidGeometry {
        joint: joint.to_string(),
        field: "axis",
        reason: reason.to_string(),
    };
    if values.len() != 3 {
        return Err(invalid("an axis needs 3 values"));
    }
    let v = Vector3::new(values[0], values[1], values[2]);
    // The stored axes are unit vectors; taking them unchanged keeps a round trip bit-identical.
    if v.iter().all(|x| x.is_finite()) && (v.norm() - 1.0).abs() <= 1e-9 {
        Ok(Unit::new_unchecked(v))
    } else {
        Err(invalid("it must be a finite unit vector"))
    }
}

type JointState = (String, String, Vec<f64>, Vec<f64>, f64, f64, f64);
type PointState = (usize, Vec<f64>);
type SegmentState = (String, PointState, PointState, f64);
type RobotState = (String, Vec<JointState>, Vec<f64>, Vec<SegmentState>);

fn point_from_state((carried_by, offset): PointState, segment: &str) -> Result<LinkPoint, ModelError> {
    if offset.len() != 3 {
        return Err(ModelError::InvalidGeometry {
            joint: segment.to_string(),
            field: "origin",
            reason: "a link point offset needs 3 values".into(),
        });
    }
    Ok(LinkPoint { carried_by, offset: Vector3::new(offset[0], offset[1], offset[2]) })
}

/// Rebuilds a robot from the state made by `Robot.__reduce__`.
fn robot_from_state(state: RobotState) -> Result<Robot, ModelError> {
    let (name, joints, tip, segments) = state;
    let joints = joints
        .into_iter()
        .map(|(name, kind, origin, axis, lower, upper, velocity)| {
            let kind = match kind.as_str() {
                "revolute" => JointKind::Revolute,
                "prismatic" => JointKind::Prismatic,
                other => {
                    return Err(ModelError::UnsupportedJoint { joint: name.clone(), kind: other.to_string() });
                }
            };
            let origin = pose_from_values(&origin, &name)?;
            let axis = axis_from_values(&axis, &name)?;
            Ok(Joint { name, kind, origin, axis, lower, upper, velocity })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let tip = pose_from_values(&tip, "tip")?;
    let segments = segments
        .into_iter()
        .map(|(name, start, end, radius)| {
            let start = point_from_state(start, &name)?;
            let end = point_from_state(end, &name)?;
            Ok(LinkSegment { name, start, end, radius })
        })
        .collect::<Result<Vec<_>, ModelError>>()?;
    Robot::from_parts(name, joints, tip, segments)
}

fn robot_state(robot: &Robot) -> RobotState {
    let joints = robot
        .joints()
        .iter()
        .map(|j| {
            (
                j.name.clone(),
                kind_name(j.kind).to_string(),
                pose_values(&j.origin),
                j.axis.iter().copied().collect(),
                j.lower,
                j.upper,
                j.velocity,
            )
        })
        .collect();
    let point = |p: &LinkPoint| (p.carried_by, p.offset.iter().copied().collect::<Vec<f64>>());
    let segments =
        robot.segments().iter().map(|s| (s.name.clone(), point(&s.start), point(&s.end), s.radius)).collect();
    (robot.name().to_string(), joints, pose_values(robot.tip()), segments)
}

#[pymethods]
impl PyRobot {
    /// The built-in Mitsubishi PA-10-7C (7 revolute joints, standard DH).
    ///
    /// The base frame is on the mounting plate with z up; the flange is at (0, 0, 1.317) m when
    /// every joint is 0. Link segments: `upper_arm` (shoulder -> elbow), `forearm` (elbow ->
    /// wrist), `hand` (wrist -> flange).
    ///
    /// Returns:
    ///     Robot: the PA-10.
    #[staticmethod]
    #[pyo3(signature = ())]
    fn pa10() -> Self {
        Self { inner: Robot::pa10() }
    }

    /// Loads the serial chain from `base_link` to `tip_link` of a URDF file.
    ///
    /// Only the joints on the path from the base link to the tip link count; branches off it
    /// (gripper fingers, mimic joints) are ignored and fixed joints are folded in.
    ///
    /// Args:
    ///     path (str | os.PathLike): the URDF file.
    ///     tip_link (str): the link whose frame is the tip (flange) frame.
    ///     base_link (str | None): the link whose frame is the base frame; None takes the
    ///         root of the tree.
    ///
    /// Returns:
    ///     Robot: the chain.
    ///
    /// Raises:
    ///     UrdfError: the file cannot be read or parsed, a link is unknown, a joint on the chain
    ///         is unsupported or lacks limits.
    #[staticmethod]
    #[pyo3(signature = (path, tip_link, base_link = None))]
    fn from_urdf(
        #[pyo3(from_py_with = convert::argument::path)] path: PathBuf,
        #[pyo3(from_py_with = convert::argument::tip_link)] tip_link: String,
        #[pyo3(from_py_with = convert::argument::base_link)] base_link: Option<String>,
    ) -> PyResult<Self> {
        let robot =
            guarded(|| Robot::from_urdf_file(&path, base_link.as_deref(), &tip_link).map_err(BindingError::Urdf))?;
        Ok(Self { inner: robot })
    }

    /// Loads the serial chain from `base_link` to `tip_link` of a URDF document.
    ///
    /// Args:
    ///     xml (str): the URDF text.
    ///     tip_link (str): the link whose frame is the tip (flange) frame.
    ///     base_link (str | None): the link whose frame is the base frame; None takes the
    ///         root of the tree.
    ///
    /// Returns:
    ///     Robot: the chain.
    ///
    /// Raises:
    ///     UrdfError: malformed text, an unknown link, an unsupported joint, missing limits.
    #[staticmethod]
    #[pyo3(signature = (xml, tip_link, base_link = None))]
    fn from_urdf_string(
        #[pyo3(from_py_with = convert::argument::xml)] xml: String,
        #[pyo3(from_py_with = convert::argument::tip_link)] tip_link: String,
        #[pyo3(from_py_with = convert::argument::base_link)] base_link: Option<String>,
    ) -> PyResult<Self> {
        let robot =
            guarded(|| Robot::from_urdf_str(&xml, base_link.as_deref(), &tip_link).map_err(BindingError::Urdf))?;
        Ok(Self { inner: robot })
    }

    /// The robot's name (str).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of movable joints (int).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Joint names, base to tip (list of str).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().map(str::to_string).collect()
    }

    /// Joint kinds, base to tip: `"revolute"` (values in rad) or `"prismatic"` (m).
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.inner.joints().iter().map(|j| kind_name(j.kind)).collect()
    }

    /// Lower position limits, shape (dof,), rad or m.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.lower().collect::<Vec<_>>())
    }

    /// Upper position limits, shape (dof,), rad or m.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.upper().collect::<Vec<_>>())
    }

    /// Speed limits, shape (dof,), rad/s or m/s (`inf` where a joint has none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.velocity_limits().collect::<Vec<_>>())
    }

    /// Names of the link segments checked against obstacles, base to tip (list of str).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.segments().iter().map(|s| s.name.clone()).collect()
    }

    /// Capsule radius of each link segment, shape (k,), m (0 for a bare segment).
    #[getter]
    fn link_radii<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.segments().iter().map(|s| s.radius).collect::<Vec<_>>())
    }

    /// Flange position in the base frame.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (3,) (or (N, 3) for a stack), m, base frame.
    #[pyo3(signature = (q))]
    fn fk(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.map_configurations(py, q, &[3], |_, data, out| out.extend(data.tip.translation.vector.iter()))
    }

    /// Flange pose in the base frame as a homogeneous transform.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (4, 4) (or (N, 4, 4)); rotation block and translation in m.
    #[pyo3(signature = (q))]
    fn fk_pose(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.map_configurations(py, q, &[4, 4], |_, data, out| out.extend(pose_values(&data.tip)))
    }

    /// Geometric Jacobian of the flange in the base frame.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (6, dof) (or (N, 6, dof)); rows 0-2 linear velocity (m per unit
    ///     joint speed), rows 3-5 angular velocity (rad per unit joint speed).
    #[pyo3(signature = (q))]
    fn jacobian(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let dof = self.inner.dof();
        self.map_configurations(py, q, &[6, dof], |robot, data, out| {
            jacobian(robot, data);
            let j = &data.jacobian;
            out.extend((0..6).flat_map(|r| (0..dof).map(move |c| j[(r, c)])));
        })
    }

    /// End points of the link segments checked against obstacles.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (k, 2, 3) (or (N, k, 2, 3)): for each of the k segments its
    ///     start and end point, m, base frame.
    #[pyo3(signature = (q))]
    fn link_segments(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let k = self.inner.segments().len();
        self.map_configurations(py, q, &[k, 2, 3], |robot, data, out| {
            for segment in robot.segments() {
                out.extend(point_position(data, &segment.start).iter());
                out.extend(point_position(data, &segment.end).iter());
            }
        })
    }

    /// A copy of this robot whose link segments (all, or the one named `link`) are capsules of
    /// radius `radius`.
    ///
    /// Args:
    ///     radius (float): capsule radius, m, finite and >= 0.
    ///     link (str | None): the segment to change (one of `link_names`); None changes every one.
    ///
    /// Returns:
    ///     Robot: the copy.
    ///
    /// Raises:
    ///     ModelError: the radius is negative or not finite, or the robot has no such link.
    #[pyo3(signature = (radius, link = None))]
    fn with_link_radius(
        &self,
        #[pyo3(from_py_with = convert::argument::radius)] radius: f64,
        #[pyo3(from_py_with = convert::argument::link)] link: Option<String>,
    ) -> PyResult<Self> {
        let mut robot = self.inner.clone();
        match link.as_deref() {
            None => robot.set_link_radius(radius),
            Some(name) => robot.set_segment_radius(name, radius),
        }
        .map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyRobot>() {
            Ok(other) => self.inner == other.get().inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={}, dof={}, joints={}, links={})",
            convert::py_repr(self.inner.name()),
            self.inner.dof(),
            convert::py_repr_list(&self.joint_names()),
            convert::py_repr_list(&self.link_names())
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let constructor = slf.get_type().getattr("_from_state")?;
        let state = robot_state(&slf.get().inner).into_pyobject(py)?;
        Ok((constructor, PyTuple::new(py, [state])?))
    }

    /// Rebuilds a robot from `__reduce__`'s state (for pickle).
    #[classmethod]
    #[pyo3(signature = (state))]
    fn _from_state(_cls: &Bound<'_, PyType>, state: RobotState) -> PyResult<Self> {
        let robot = guarded(|| robot_from_state(state).map_err(BindingError::from))?;
        Ok(Self { inner: robot })
    }
}
