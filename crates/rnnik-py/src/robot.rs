//! `rnnik.Robot`: the immutable robot model, its kinematics and its pickled form.

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::IsometryMatrix3;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple, PyType};

use rnnik_core::kinematics::{KinematicsData, forward_kinematics, jacobian, point_position};
use rnnik_core::{BodyShape, CollisionMode, JointKind, JointLimits, Obstacle, Robot, UrdfOptions, UrdfSource};

use crate::convert;
use crate::errors::{ArgumentError, BindingError, guarded};
use crate::obstacles;
use crate::targets;

/// A serial robot arm: movable joints from the base to the tip (flange), and the link segments
/// kept clear of obstacles. Immutable; all positions in metres in the world frame, angles in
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

/// The options of `Robot.from_urdf` and `Robot.from_urdf_string`, from their arguments.
fn urdf_options(
    collision: &str,
    base_link: Option<String>,
    tip_link: String,
    package_dirs: Option<Vec<PathBuf>>,
    locked: Option<BTreeMap<String, f64>>,
    srdf: Option<PathBuf>,
) -> PyResult<UrdfOptions> {
    let collision: CollisionMode = collision.parse().map_err(BindingError::from)?;
    Ok(UrdfOptions {
        base_link,
        tip_link,
        collision,
        package_dirs: package_dirs.unwrap_or_default(),
        locked: locked.unwrap_or_default(),
        srdf,
    })
}

/// A robot from a URDF file or text, the GIL released (hulls and capsule fits take
/// milliseconds per mesh).
fn load_urdf(py: Python<'_>, source: UrdfSource<'_>, options: &UrdfOptions) -> PyResult<PyRobot> {
    let robot = py.detach(|| guarded(|| Robot::from_urdf_with(source, options).map_err(BindingError::Urdf)))?;
    Ok(PyRobot { inner: robot })
}

#[pymethods]
impl PyRobot {
    /// The built-in Mitsubishi PA-10-7C (7 revolute joints, standard DH).
    ///
    /// The world frame is on the mounting plate with z up; the flange is at (0, 0, 1.317) m when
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
    /// Only the joints on the path from the base link to the tip link count; fixed and locked
    /// joints are folded in. Branches off the path (gripper fingers, mimic joints) add no joint;
    /// with link bodies their links are held still (at their locked value, else 0 clamped into
    /// their limits) and their `<collision>` elements join the body of the chain link they hang
    /// from.
    ///
    /// Args:
    ///     path (str | os.PathLike): the URDF file.
    ///     tip_link (str): the link whose frame is the tip (flange) frame.
    ///     base_link (str | None): the link whose frame is the world frame; None takes the
    ///         root of the tree.
    ///     collision (str): the link geometry: `"segments"` (segments between joint origins,
    ///         `<collision>` not read), `"hulls"` (primitives, meshes as convex hulls) or
    ///         `"capsules"` (one capsule fitted around each element).
    ///     package_dirs (Sequence[str | os.PathLike] | None): folders where `package://pkg/rest`
    ///         meshes are looked for (as `<dir>/pkg/rest` and `<dir>/rest`), before the URDF's
    ///         folder.
    ///     locked (dict[str, float] | None): joints held at a value (rad or m).
    ///     srdf (str | os.PathLike | None): an SRDF whose `<disable_collisions>` pairs are
    ///         excluded from self-collision.
    ///
    /// Returns:
    ///     Robot: the chain.
    ///
    /// Raises:
    ///     UrdfError: the file cannot be read or parsed, a link is unknown, a joint on the chain
    ///         is unsupported or lacks limits, a mesh cannot be found or read, a locked joint is
    ///         not on the tree or held outside its limits, the SRDF is malformed or names an
    ///         unknown link.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (path, tip_link, base_link = None, *, collision = "segments", package_dirs = None, locked = None, srdf = None))]
    fn from_urdf(
        py: Python<'_>,
        #[pyo3(from_py_with = convert::argument::path)] path: PathBuf,
        #[pyo3(from_py_with = convert::argument::tip_link)] tip_link: String,
        #[pyo3(from_py_with = convert::argument::base_link)] base_link: Option<String>,
        collision: &str,
        package_dirs: Option<Vec<PathBuf>>,
        locked: Option<BTreeMap<String, f64>>,
        srdf: Option<PathBuf>,
    ) -> PyResult<Self> {
        let options = urdf_options(collision, base_link, tip_link, package_dirs, locked, srdf)?;
        load_urdf(py, UrdfSource::File(&path), &options)
    }

    /// The Franka Emika Panda, shipped with its collision meshes: 7 revolute joints from
    /// `panda_link0` to `panda_grasptarget` (between the fingertips, 0.105 m beyond the hand),
    /// fingers held open at 0.04 m and folded into `panda_hand`'s body.
    ///
    /// Args:
    ///     collision (str): `"segments"`, `"hulls"` or `"capsules"`.
    ///
    /// Returns:
    ///     Robot: the Panda.
    #[staticmethod]
    #[pyo3(signature = (collision = "hulls"))]
    fn panda(collision: &str) -> PyResult<Self> {
        let collision: CollisionMode = collision.parse().map_err(BindingError::from)?;
        Ok(Self { inner: Robot::panda(collision) })
    }

    /// Loads the serial chain from `base_link` to `tip_link` of a URDF document, as `from_urdf`
    /// does a file's (relative mesh names are then resolved against `package_dirs` and the
    /// current folder).
    ///
    /// Args:
    ///     xml (str): the URDF text.
    ///     tip_link (str): the link whose frame is the tip (flange) frame.
    ///     base_link (str | None): the link whose frame is the world frame; None takes the
    ///         root of the tree.
    ///     collision (str): `"segments"`, `"hulls"` or `"capsules"` (see `from_urdf`).
    ///     package_dirs (Sequence[str | os.PathLike] | None): folders where `package://` and
    ///         relative mesh names are looked for.
    ///     locked (dict[str, float] | None): joints held at a value (rad or m).
    ///     srdf (str | os.PathLike | None): an SRDF file whose `<disable_collisions>` pairs are
    ///         excluded from self-collision.
    ///
    /// Returns:
    ///     Robot: the chain.
    ///
    /// Raises:
    ///     UrdfError: malformed text, an unknown link, an unsupported joint, missing limits, a
    ///         mesh that cannot be found or read, a bad locked joint or SRDF.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (xml, tip_link, base_link = None, *, collision = "segments", package_dirs = None, locked = None, srdf = None))]
    fn from_urdf_string(
        py: Python<'_>,
        #[pyo3(from_py_with = convert::argument::xml)] xml: String,
        #[pyo3(from_py_with = convert::argument::tip_link)] tip_link: String,
        #[pyo3(from_py_with = convert::argument::base_link)] base_link: Option<String>,
        collision: &str,
        package_dirs: Option<Vec<PathBuf>>,
        locked: Option<BTreeMap<String, f64>>,
        srdf: Option<PathBuf>,
    ) -> PyResult<Self> {
        let options = urdf_options(collision, base_link, tip_link, package_dirs, locked, srdf)?;
        load_urdf(py, UrdfSource::Xml(&xml), &options)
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

    /// The fixed base column (named `base`): its end points, shape (2, 3), m, world frame, or None
    /// when the chain has none. It never moves, so it takes part in self-collision only; its
    /// radius is set with `with_link_radius(r, link="base")`.
    #[getter]
    fn base_column<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, numpy::PyArrayDyn<f64>>>> {
        let Some(column) = self.inner.base_column() else {
            return Ok(None);
        };
        let mut data = KinematicsData::new(&self.inner);
        forward_kinematics(&self.inner, &mut data, &vec![0.0; self.inner.dof()]);
        let (a, b) = (point_position(&data, &column.start), point_position(&data, &column.end));
        Ok(Some(convert::array(py, &[2, 3], a.iter().chain(b.iter()).copied().collect())?))
    }

    /// Radius of the base column's capsule (float), m; None without a base column.
    #[getter]
    fn base_radius(&self) -> Option<f64> {
        self.inner.base_column().map(|c| c.radius)
    }

    /// Flange position in the world frame.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,) or a stack (N, dof), rad or m.
    ///
    /// Returns:
    ///     numpy.ndarray: shape (3,) (or (N, 3) for a stack), m, world frame.
    #[pyo3(signature = (q))]
    fn fk(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        self.map_configurations(py, q, &[3], |_, data, out| out.extend(data.tip.translation.vector.iter()))
    }

    /// Flange pose in the world frame as a homogeneous transform.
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

    /// Geometric Jacobian of the flange in the world frame.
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
    ///     start and end point, m, world frame.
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

    /// A copy of this robot with a tool (TCP) frame after the flange: `fk`, `fk_pose`,
    /// `jacobian` and every target then refer to the tool frame. Replaces any earlier tool.
    ///
    /// Args:
    ///     transform (array_like): shape (4, 4), the tool frame in the flange frame (a rigid
    ///         transform, m).
    ///
    /// Returns:
    ///     Robot: the copy.
    ///
    /// Raises:
    ///     InputError: not a (4, 4) rigid transform.
    #[pyo3(signature = (transform))]
    fn with_tool(&self, transform: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = targets::transform(transform, "transform")?;
        let robot = self.inner.clone().with_tool(t).map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }

    /// A copy of this robot with its base placed in the world: every position and pose it
    /// reports, and every target and obstacle a solver is given, are then in the world frame.
    /// Replaces any earlier placement.
    ///
    /// Args:
    ///     transform (array_like): shape (4, 4), the world frame in the world frame (a rigid
    ///         transform, m).
    ///
    /// Returns:
    ///     Robot: the copy.
    ///
    /// Raises:
    ///     InputError: not a (4, 4) rigid transform.
    #[pyo3(signature = (transform))]
    fn with_base(&self, transform: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = targets::transform(transform, "transform")?;
        let robot = self.inner.clone().with_base(t).map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }

    /// The tool frame in the flange frame, shape (4, 4) (identity unless set with `with_tool`).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        targets::pose_array(py, self.inner.tool())
    }

    /// The world frame in the world frame, shape (4, 4) (identity unless set with `with_base`).
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        targets::pose_array(py, self.inner.base())
    }

    /// Acceleration limits, shape (dof,), rad/s^2 or m/s^2 (`inf` where a joint has none).
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array1(py, &self.inner.acceleration_limits().collect::<Vec<_>>())
    }

    /// A copy of this robot with some joint limits replaced; each given array has one value per
    /// joint (a continuous joint may be given a range this way).
    ///
    /// Args:
    ///     lower (array_like | None): lower position limits, shape (dof,), rad or m, finite.
    ///     upper (array_like | None): upper position limits, shape (dof,), each above its lower.
    ///     velocity (array_like | None): speed limits, shape (dof,), rad/s or m/s, > 0 (inf for
    ///         none).
    ///     acceleration (array_like | None): acceleration limits, shape (dof,), rad/s^2 or
    ///         m/s^2, > 0 (inf for none).
    ///
    /// Returns:
    ///     Robot: the copy.
    ///
    /// Raises:
    ///     ModelError: an array of the wrong length, or a value out of its range (naming the
    ///         joint and the field).
    #[pyo3(signature = (lower = None, upper = None, velocity = None, acceleration = None))]
    fn with_limits(
        &self,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let read = |v: Option<&Bound<'_, PyAny>>, name: &'static str| -> PyResult<Option<Vec<f64>>> {
            let Some(v) = v.filter(|v| !v.is_none()) else { return Ok(None) };
            let floats = convert::any_floats(v, name)?;
            if floats.shape.len() != 1 {
                return Err(ArgumentError::Shape { name, expected: "(dof,)".into(), got: floats.shape }.into());
            }
            Ok(Some(floats.values))
        };
        let limits = JointLimits {
            lower: read(lower, "lower")?,
            upper: read(upper, "upper")?,
            velocity: read(velocity, "velocity")?,
            acceleration: read(acceleration, "acceleration")?,
        };
        let robot = self.inner.clone().with_limits(&limits).map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }

    /// The links of the chain, base first (list of str): the names `with_link_bodies` takes.
    #[getter]
    fn chain_links(&self) -> Vec<String> {
        self.inner.links().iter().map(|l| l.name.clone()).collect()
    }

    /// Where the link bodies came from (str): `"segments"` (no bodies), `"hulls"`,
    /// `"capsules"` or `"user"`.
    #[getter]
    fn collision_geometry(&self) -> &'static str {
        self.inner.collision_geometry().as_str()
    }

    /// The link pairs excluded from self-collision, each `(link_a, link_b, reason)` with reason
    /// `"adjacent"` (a joint joins them) or `"srdf: <reason>"` (list of tuple).
    #[getter]
    fn excluded_pairs(&self) -> Vec<(String, String, String)> {
        self.inner.excluded_pairs().iter().map(|p| (p.a.clone(), p.b.clone(), p.reason.to_string())).collect()
    }

    /// For bodies fitted as capsules, one dict per `<collision>` element: `link` (the body),
    /// `source_link` (the URDF link of the element), `element` (its index there),
    /// `capsule_volume` and `hull_volume` (m^3) and `ratio` (capsule over hull, >= 1). Empty
    /// for other geometry.
    #[getter]
    fn capsule_fit_report<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .capsule_fits()
            .iter()
            .map(|f| {
                let d = PyDict::new(py);
                d.set_item("link", &f.link)?;
                d.set_item("source_link", &f.source_link)?;
                d.set_item("element", f.element)?;
                d.set_item("capsule_volume", f.capsule_volume)?;
                d.set_item("hull_volume", f.hull_volume)?;
                d.set_item("ratio", f.ratio())?;
                Ok(d)
            })
            .collect()
    }

    /// A copy of this robot whose link bodies are `bodies`, replacing all it had (links not
    /// named get none); `collision_geometry` becomes `"user"`.
    ///
    /// Args:
    ///     bodies (dict[str, Sequence[Obstacle]]): link name (one of `chain_links`) -> shapes
    ///         (`Sphere`, `Capsule`, `Box`, `Cylinder`, `ConvexHull`) whose coordinates and
    ///         poses are read in that link's frame, m.
    ///
    /// Returns:
    ///     Robot: the copy.
    ///
    /// Raises:
    ///     ModelError: an unknown link (the message lists the links), or a shape that cannot
    ///         be a body (a half-space, a mesh) or has an invalid field.
    #[pyo3(signature = (bodies))]
    fn with_link_bodies(&self, bodies: BTreeMap<String, Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut shapes = BTreeMap::new();
        for (link, items) in bodies {
            let obstacles = obstacles::from_python(&items, "bodies")?;
            let mut list = Vec::with_capacity(obstacles.len());
            for (index, obstacle) in obstacles.iter().enumerate() {
                let shape = BodyShape::from_shape(obstacle.shape()).ok_or_else(|| ArgumentError::Invalid {
                    name: "bodies",
                    reason: format!(
                        "link `{link}` shape {index} is a {}: a body takes spheres, capsules, boxes, cylinders and convex hulls",
                        obstacle.kind()
                    ),
                })?;
                list.push(shape);
            }
            shapes.insert(link, list);
        }
        let robot = self.inner.clone().with_link_bodies(shapes).map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }

    /// Every link body placed in the world frame at one configuration, for drawing and checks.
    ///
    /// Args:
    ///     q (array_like): joint values, shape (dof,), rad or m.
    ///
    /// Returns:
    ///     list[tuple[str, list[Obstacle]]]: per body (fixed bodies first, then base to tip)
    ///     its link name and its shapes as obstacles in the world frame, each named after the
    ///     link.
    #[pyo3(signature = (q))]
    fn link_bodies<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<(String, Vec<Bound<'py, PyAny>>)>> {
        let q = convert::vector(q, "q", self.inner.dof())?;
        let placed = self.inner.link_bodies(&q).map_err(BindingError::from)?;
        placed
            .into_iter()
            .map(|(link, shapes)| {
                let objects = shapes
                    .into_iter()
                    .map(|s| obstacles::to_python(py, &Obstacle::new(s).with_name(link.clone())))
                    .collect::<PyResult<Vec<_>>>()?;
                Ok((link, objects))
            })
            .collect()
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
        let bytes = PyBytes::new(py, &slf.get().inner.to_bytes());
        Ok((slf.get_type().getattr("_from_bytes")?, PyTuple::new(py, [bytes])?))
    }

    /// Rebuilds a robot from its encoding (for pickle).
    #[classmethod]
    #[pyo3(signature = (data))]
    fn _from_bytes(_cls: &Bound<'_, PyType>, data: &[u8]) -> PyResult<Self> {
        let robot = Robot::from_bytes(data).map_err(BindingError::from)?;
        Ok(Self { inner: robot })
    }
}
