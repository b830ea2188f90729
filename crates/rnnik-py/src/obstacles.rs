//! `rnnik.Obstacle` and its shapes (`Sphere`, `Capsule`, `HalfSpace`, `Box`, `Cylinder`,
//! `ConvexHull`, `TriMesh`), and `rnnik.Scene`: conversion to and from the core's types only.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Vector3};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use rnnik_core::collision::{
    Capsule, ConvexHull, Cuboid, Cylinder, DisplayMesh, HalfSpace, SceneOptions, Shape, ShapeVariant, Sphere, TriMesh,
};
use rnnik_core::math::pose_from_row_major;
use rnnik_core::{InputError, Obstacle, Scene};

use crate::convert;
use crate::errors::{ArgumentError, BindingError, guarded};

/// The base class of every obstacle shape (it cannot be made directly).
///
/// Every shape has a `name` (None unless given), compares equal to a shape with the same
/// fields, pickles, and prints as its constructor call. Positions in the world (base) frame, m.
#[pyclass(subclass, frozen, module = "rnnik", name = "Obstacle")]
pub(crate) struct PyObstacle {
    pub(crate) inner: Obstacle,
}

/// One Python class per shape: the core shape it holds and how it prints.
trait PyShape: pyo3::PyClass<BaseType = PyObstacle> {
    /// The core shape.
    type Shape: ShapeVariant;

    /// The constructor call up to the name (no closing parenthesis), poses and meshes summarised.
    fn repr(shape: &Self::Shape) -> String;
}

/// The registration table of the binding: each Python shape class and its core shape, once.
/// Generates the choice of class for an obstacle and the dispatch of its repr.
macro_rules! py_shapes {
    ($($class:ident),+ $(,)?) => {
        /// A Python object of the right class for `obstacle`.
        pub(crate) fn to_python<'py>(py: Python<'py>, obstacle: &Obstacle) -> PyResult<Bound<'py, PyAny>> {
            let base = PyClassInitializer::from(PyObstacle { inner: obstacle.clone() });
            $(if obstacle.shape().get::<<$class as PyShape>::Shape>().is_some() {
                return Ok(Bound::new(py, base.add_subclass($class))?.into_any());
            })+
            Ok(Bound::new(py, base)?.into_any())
        }

        /// The shape's constructor call up to the name, from its class.
        fn shape_repr(shape: &Shape) -> Option<String> {
            $(if let Some(s) = shape.get::<<$class as PyShape>::Shape>() {
                return Some(<$class as PyShape>::repr(s));
            })+
            None
        }
    };
}

py_shapes!(PySphere, PyCapsule, PyHalfSpace, PyBox, PyCylinder, PyConvexHull, PyTriMesh);

/// Reads the obstacles of a Python iterable; `name` labels the errors.
pub(crate) fn from_python(obstacles: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<Obstacle>> {
    let iter = obstacles.try_iter().map_err(|_| {
        let reason = format!("expected an iterable of rnnik.Obstacle, got {}", type_name(obstacles));
        PyErr::from(ArgumentError::Invalid { name, reason })
    })?;
    let mut out = Vec::new();
    for (index, item) in iter.enumerate() {
        let item = item?;
        match item.cast::<PyObstacle>() {
            Ok(obstacle) => out.push(obstacle.get().inner.clone()),
            Err(_) => {
                let reason = format!("item {index} has type {}, expected an rnnik.Obstacle", type_name(&item));
                return Err(ArgumentError::Invalid { name, reason }.into());
            }
        }
    }
    Ok(out)
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// Checks a freshly built obstacle, naming it (by name and kind) in the error.
fn checked(obstacle: Obstacle, name: Option<String>) -> PyResult<PyClassInitializer<PyObstacle>> {
    let obstacle = match name {
        Some(name) => obstacle.with_name(name),
        None => obstacle,
    };
    if let Err(problem) = obstacle.check() {
        return Err(BindingError::from(obstacle.error(None, problem)).into());
    }
    Ok(PyClassInitializer::from(PyObstacle { inner: obstacle }))
}

/// A pose from `None` (identity) or a (4, 4) rigid transform.
fn pose(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Isometry3<f64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Isometry3::identity()) };
    let floats = convert::rotation_floats(obj, "pose")?;
    if floats.shape != [4, 4] {
        return Err(ArgumentError::Shape { name: "pose", expected: "(4, 4)".into(), got: floats.shape }.into());
    }
    let mut values = [0.0; 16];
    values.copy_from_slice(&floats.values);
    pose_from_row_major(&values).map_err(|problem| {
        BindingError::from(InputError::InvalidRotation { name: "pose", index: None, problem }).into()
    })
}

fn pose_array<'py>(py: Python<'py>, pose: &Isometry3<f64>) -> PyResult<Bound<'py, PyAny>> {
    let m = pose.to_homogeneous();
    let values = (0..4).flat_map(|i| (0..4).map(move |j| m[(i, j)])).collect();
    Ok(convert::array(py, &[4, 4], values)?.into_any())
}

fn points_array<'py>(py: Python<'py>, points: &[Point3<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let values = points.iter().flat_map(|p| p.coords.iter().copied()).collect();
    Ok(convert::array(py, &[points.len(), 3], values)?.into_any())
}

fn vector(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// Triangle indices from an integer (M, 3) array.
fn faces(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    let floats = convert::floats(obj, "faces")?;
    match floats.shape.as_slice() {
        [_, 3] | [0] => {}
        shape => {
            return Err(ArgumentError::Shape { name: "faces", expected: "(M, 3)".into(), got: shape.to_vec() }.into());
        }
    }
    let index = |v: f64| -> PyResult<u32> {
        if v.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&v) {
            Ok(v as u32)
        } else {
            let reason = format!("{v} is not a vertex index (an integer >= 0)");
            Err(ArgumentError::Invalid { name: "faces", reason }.into())
        }
    };
    floats.values.chunks_exact(3).map(|c| Ok([index(c[0])?, index(c[1])?, index(c[2])?])).collect()
}

fn tuple3(v: &[f64]) -> String {
    format!("({:?}, {:?}, {:?})", v[0], v[1], v[2])
}

fn pose_repr(pose: &Isometry3<f64>) -> String {
    if *pose == Isometry3::identity() {
        return String::new();
    }
    let q = pose.rotation.quaternion();
    format!(
        ", pose=<position {}, quat_wxyz ({:?}, {:?}, {:?}, {:?})>",
        tuple3(pose.translation.vector.as_slice()),
        q.w,
        q.i,
        q.j,
        q.k
    )
}

/// The obstacle as its constructor call (poses and meshes summarised).
pub(crate) fn obstacle_repr(obstacle: &Obstacle) -> String {
    let body =
        shape_repr(obstacle.shape()).unwrap_or_else(|| format!("Obstacle(kind={}", convert::py_repr(obstacle.kind())));
    match obstacle.name() {
        Some(name) => format!("{body}, name={})", convert::py_repr(name)),
        None => format!("{body})"),
    }
}

#[pymethods]
impl PyObstacle {
    /// The name given (str), or None.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.inner.name()
    }

    /// The shape's kind as scenes spell it: `"sphere"`, `"capsule"`, `"half_space"`, `"box"`,
    /// `"cylinder"`, `"convex_hull"` or `"trimesh"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Signed clearance (m) of the capsule of `link_radius` around segment `a -> b` to this
    /// obstacle (negative inside where the shape has an inside).
    ///
    /// Args:
    ///     a (array_like): segment start, shape (3,), m, every coordinate within +-1e6.
    ///     b (array_like): segment end, shape (3,), m, every coordinate within +-1e6.
    ///     link_radius (float): capsule radius, m, >= 0 and <= 1e6.
    ///
    /// Returns:
    ///     float: the clearance, m.
    ///
    /// Raises:
    ///     InputError: a point is not 3 finite values within +-1e6 m, or the radius is negative,
    ///         not finite or beyond 1e6 m.
    #[pyo3(signature = (a, b, link_radius = 0.0))]
    fn clearance(&self, a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>, link_radius: f64) -> PyResult<f64> {
        let (a, b) = (convert::point(a, "a")?, convert::point(b, "b")?);
        let proximity = self.inner.checked_proximity(&a, &b, link_radius).map_err(BindingError::from)?;
        Ok(proximity.clearance)
    }

    /// A triangle mesh of the shape for drawing, in the world frame.
    ///
    /// Each face winds counter-clockwise seen from outside (a closed mesh has a positive signed
    /// volume). Curved surfaces are inscribed in the true one, with `resolution` segments around
    /// (within `r (1 - cos(pi / resolution))` of it); a half-space is a square patch of half side
    /// `plane_half_size` centred on its point, facing along its normal.
    ///
    /// Args:
    ///     resolution (int): segments around curved surfaces (at least 3 are used).
    ///     plane_half_size (float): half the side of a half-space's patch, m, finite and > 0.
    ///
    /// Returns:
    ///     tuple[numpy.ndarray, numpy.ndarray]: vertices, shape (V, 3), m, world frame, and
    ///     faces, shape (F, 3), int64 vertex indices.
    ///
    /// Raises:
    ///     InputError: `plane_half_size` is not finite and > 0.
    #[pyo3(signature = (resolution = 24, plane_half_size = 1.0))]
    #[allow(clippy::type_complexity)]
    fn display_mesh<'py>(
        &self,
        py: Python<'py>,
        resolution: i64,
        plane_half_size: f64,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        if !(plane_half_size.is_finite() && plane_half_size > 0.0) {
            let requirement = "must be finite and > 0 (m)";
            let e = InputError::OutOfRange { name: "plane_half_size", value: plane_half_size, requirement };
            return Err(BindingError::from(e).into());
        }
        mesh_arrays(py, &self.inner.shape().display_mesh(segments(resolution), plane_half_size))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyObstacle>() {
            Ok(other) => self.inner == other.get().inner,
            Err(_) => false,
        }
    }

    fn __hash__(&self) -> u64 {
        // Equal obstacles have equal bounding spheres and names (0.0 and -0.0 folded together).
        let (center, radius) = self.inner.bounding_sphere();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let name = self.inner.name().unwrap_or("").bytes().map(u64::from);
        let kind = self.inner.kind().bytes().map(u64::from);
        let numbers = [center.x, center.y, center.z, radius].map(|v| if v == 0.0 { 0 } else { v.to_bits() });
        for v in name.chain(kind).chain(numbers) {
            h = (h ^ v).wrapping_mul(0x0100_0000_01b3);
        }
        h
    }

    fn __repr__(&self) -> String {
        obstacle_repr(&self.inner)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let constructor = py.get_type::<PyObstacle>().getattr("_from_bytes")?;
        let bytes = PyBytes::new(py, &rnnik_core::format::to_bytes("obstacle", &slf.get().inner));
        Ok((constructor, PyTuple::new(py, [bytes])?))
    }

    /// Rebuilds an obstacle of the right class from `__reduce__`'s bytes (for pickle).
    #[staticmethod]
    #[pyo3(signature = (data))]
    fn _from_bytes<'py>(py: Python<'py>, data: &[u8]) -> PyResult<Bound<'py, PyAny>> {
        let obstacle: Obstacle = rnnik_core::format::from_bytes("obstacle", data).map_err(BindingError::from)?;
        to_python(py, &obstacle)
    }
}

/// The shape of a subclass instance of class `C`, through its (frozen) base.
fn data<'a, C: PyShape>(slf: &'a Bound<'_, C>) -> PyResult<&'a C::Shape> {
    let base: &'a Bound<'_, PyObstacle> = slf.as_super();
    base.get()
        .inner
        .shape()
        .get::<C::Shape>()
        .ok_or_else(|| pyo3::exceptions::PyTypeError::new_err("the obstacle's shape does not match its class"))
}

/// A display mesh as numpy arrays: vertices (V, 3) float64 and faces (F, 3) int64.
fn mesh_arrays<'py>(py: Python<'py>, mesh: &DisplayMesh) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let vertices = points_array(py, &mesh.vertices)?;
    Ok((vertices, faces_array(py, &mesh.faces)?))
}

/// Triangles as an int64 (M, 3) array.
fn faces_array<'py>(py: Python<'py>, faces: &[[u32; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let values: Vec<i64> = faces.iter().flatten().map(|&i| i64::from(i)).collect();
    let array = numpy::ndarray::Array2::from_shape_vec((faces.len(), 3), values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
    Ok(numpy::IntoPyArray::into_pyarray(array, py).into_any())
}

/// Segments around a curved surface: at least 3 (as given, clamped).
fn segments(resolution: i64) -> usize {
    usize::try_from(resolution.max(3)).unwrap_or(3)
}

/// The triangle mesh of the capsule around segment `a -> b` (a sphere when `a = b`), for
/// drawing links.
///
/// Args:
///     a (array_like): segment start, shape (3,), m, world frame.
///     b (array_like): segment end, shape (3,), m, world frame.
///     radius (float): m, finite and >= 0.
///     resolution (int): segments around the axis (at least 3 are used).
///
/// Returns:
///     tuple[numpy.ndarray, numpy.ndarray]: vertices, shape (V, 3), m, world frame, and faces,
///     shape (F, 3), int64 vertex indices, counter-clockwise seen from outside.
///
/// Raises:
///     InputError: a point is not 3 finite values within +-1e6 m, or the radius is negative or
///         not finite.
#[pyfunction]
#[pyo3(signature = (a, b, radius, resolution = 24))]
#[allow(clippy::type_complexity)]
pub(crate) fn capsule_mesh<'py>(
    py: Python<'py>,
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    radius: f64,
    resolution: i64,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (a, b) = (convert::point(a, "a")?, convert::point(b, "b")?);
    let obstacle = Obstacle::new(Capsule { a, b, radius });
    if let Err(problem) = obstacle.check() {
        return Err(BindingError::from(obstacle.error(None, problem)).into());
    }
    mesh_arrays(py, &obstacle.shape().display_mesh(segments(resolution), 0.0))
}

/// A sphere obstacle: centre (m, world frame) and radius (m).
///
/// Args:
///     center (array_like): centre, shape (3,), m.
///     radius (float): radius, m, finite and >= 0 (-0.0 is read as 0: a point).
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: the centre is not 3 finite values or the radius is negative or not finite.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "Sphere")]
pub(crate) struct PySphere;

#[pymethods]
impl PySphere {
    #[new]
    #[pyo3(signature = (center, radius, name = None))]
    fn new(center: &Bound<'_, PyAny>, radius: f64, name: Option<String>) -> PyResult<PyClassInitializer<Self>> {
        let center = convert::point(center, "center")?;
        if !(radius.is_finite() && radius >= 0.0) {
            let e =
                InputError::OutOfRange { name: "radius", value: radius, requirement: "must be finite and >= 0 (m)" };
            return Err(BindingError::from(e).into());
        }
        Ok(checked(Sphere { center, radius }.into(), name)?.add_subclass(Self))
    }

    /// Centre, shape (3,), m.
    #[getter]
    fn center<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.center.coords.as_slice()).into_any())
    }

    /// Radius (float), m.
    #[getter]
    fn radius(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(data(slf)?.radius)
    }
}

impl PyShape for PySphere {
    type Shape = Sphere;

    fn repr(s: &Sphere) -> String {
        format!("Sphere(center={}, radius={:?}", tuple3(s.center.coords.as_slice()), s.radius)
    }
}

/// A capsule obstacle: the points within `radius` of segment `a -> b` (m, world frame).
///
/// Args:
///     a (array_like): first end of the axis, shape (3,), m.
///     b (array_like): second end of the axis, shape (3,), m.
///     radius (float): radius, m, >= 0 (-0.0 is read as 0: a segment).
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: a point is not 3 finite values or the radius is negative or not finite.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "Capsule")]
pub(crate) struct PyCapsule;

#[pymethods]
impl PyCapsule {
    #[new]
    #[pyo3(signature = (a, b, radius, name = None))]
    fn new(
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
        radius: f64,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let capsule = Capsule { a: convert::point(a, "a")?, b: convert::point(b, "b")?, radius };
        Ok(checked(capsule.into(), name)?.add_subclass(Self))
    }

    /// First end of the axis, shape (3,), m.
    #[getter]
    fn a<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.a.coords.as_slice()).into_any())
    }

    /// Second end of the axis, shape (3,), m.
    #[getter]
    fn b<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.b.coords.as_slice()).into_any())
    }

    /// Radius (float), m.
    #[getter]
    fn radius(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(data(slf)?.radius)
    }
}

impl PyShape for PyCapsule {
    type Shape = Capsule;

    fn repr(c: &Capsule) -> String {
        let (a, b) = (tuple3(c.a.coords.as_slice()), tuple3(c.b.coords.as_slice()));
        format!("Capsule(a={a}, b={b}, radius={:?}", c.radius)
    }
}

/// A half-space obstacle (a floor, a wall): the solid lies on the side of the plane through
/// `point` opposite `normal`. The normal is normalised.
///
/// Args:
///     point (array_like): a point on the boundary plane, shape (3,), m.
///     normal (array_like): outward normal, shape (3,), non-zero.
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: a value is not finite or the normal is zero.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "HalfSpace")]
pub(crate) struct PyHalfSpace;

#[pymethods]
impl PyHalfSpace {
    #[new]
    #[pyo3(signature = (point, normal, name = None))]
    fn new(
        point: &Bound<'_, PyAny>,
        normal: &Bound<'_, PyAny>,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let normal = vector(&convert::vector(normal, "normal", 3)?);
        let half_space = HalfSpace { point: convert::point(point, "point")?, normal };
        Ok(checked(half_space.into(), name)?.add_subclass(Self))
    }

    /// A point on the boundary plane, shape (3,), m.
    #[getter]
    fn point<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.point.coords.as_slice()).into_any())
    }

    /// Unit outward normal, shape (3,).
    #[getter]
    fn normal<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.normal.as_slice()).into_any())
    }
}

impl PyShape for PyHalfSpace {
    type Shape = HalfSpace;

    fn repr(h: &HalfSpace) -> String {
        format!("HalfSpace(point={}, normal={}", tuple3(h.point.coords.as_slice()), tuple3(h.normal.as_slice()))
    }
}

/// A box obstacle: `|x_i| <= half_extents[i]` in its own frame, placed by `pose`.
///
/// Args:
///     half_extents (array_like): half side lengths along the box's x, y, z, shape (3,), m, > 0.
///     pose (array_like | None): world from box frame, a (4, 4) rigid transform; None = identity.
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: a size is not finite and > 0, or the pose is not a rigid transform.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "Box")]
pub(crate) struct PyBox;

#[pymethods]
impl PyBox {
    #[new]
    #[pyo3(signature = (half_extents, pose = None, name = None))]
    fn new(
        half_extents: &Bound<'_, PyAny>,
        pose: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let half_extents = vector(&convert::vector(half_extents, "half_extents", 3)?);
        let cuboid = Cuboid { half_extents, pose: self::pose(pose)? };
        Ok(checked(cuboid.into(), name)?.add_subclass(Self))
    }

    /// Half side lengths, shape (3,), m.
    #[getter]
    fn half_extents<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::array1(slf.py(), data(slf)?.half_extents.as_slice()).into_any())
    }

    /// World from box frame, shape (4, 4).
    #[getter]
    fn pose<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        pose_array(slf.py(), &data(slf)?.pose)
    }
}

impl PyShape for PyBox {
    type Shape = Cuboid;

    fn repr(b: &Cuboid) -> String {
        format!("Box(half_extents={}{}", tuple3(b.half_extents.as_slice()), pose_repr(&b.pose))
    }
}

/// A solid cylinder obstacle whose axis is the z axis of its pose.
///
/// Args:
///     radius (float): radius, m, > 0.
///     half_height (float): half the length along the axis, m, > 0.
///     pose (array_like | None): world from cylinder frame, (4, 4); None = identity.
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: a size is not finite and > 0, or the pose is not a rigid transform.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "Cylinder")]
pub(crate) struct PyCylinder;

#[pymethods]
impl PyCylinder {
    #[new]
    #[pyo3(signature = (radius, half_height, pose = None, name = None))]
    fn new(
        radius: f64,
        half_height: f64,
        pose: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let cylinder = Cylinder { radius, half_height, pose: self::pose(pose)? };
        Ok(checked(cylinder.into(), name)?.add_subclass(Self))
    }

    /// Radius (float), m.
    #[getter]
    fn radius(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(data(slf)?.radius)
    }

    /// Half the length along the axis (float), m.
    #[getter]
    fn half_height(slf: &Bound<'_, Self>) -> PyResult<f64> {
        Ok(data(slf)?.half_height)
    }

    /// World from cylinder frame, shape (4, 4) (the axis is its third column).
    #[getter]
    fn pose<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        pose_array(slf.py(), &data(slf)?.pose)
    }
}

impl PyShape for PyCylinder {
    type Shape = Cylinder;

    fn repr(c: &Cylinder) -> String {
        format!("Cylinder(radius={:?}, half_height={:?}{}", c.radius, c.half_height, pose_repr(&c.pose))
    }
}

/// A convex-hull obstacle: the hull of at least four non-coplanar points, placed by `pose`.
///
/// Args:
///     points (array_like): shape (N, 3), m, in the hull's frame; N >= 4, not all coplanar.
///     pose (array_like | None): world from hull frame, (4, 4); None = identity.
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: fewer than four non-coplanar points, a non-finite value, or a bad pose.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "ConvexHull")]
pub(crate) struct PyConvexHull;

#[pymethods]
impl PyConvexHull {
    #[new]
    #[pyo3(signature = (points, pose = None, name = None))]
    fn new(
        points: &Bound<'_, PyAny>,
        pose: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let hull = ConvexHull::new(convert::points(points, "points")?, self::pose(pose)?);
        Ok(checked(hull.into(), name)?.add_subclass(Self))
    }

    /// The points, shape (N, 3), m, hull frame.
    #[getter]
    fn points<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        points_array(slf.py(), &data(slf)?.points)
    }

    /// World from hull frame, shape (4, 4).
    #[getter]
    fn pose<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        pose_array(slf.py(), &data(slf)?.pose)
    }
}

impl PyShape for PyConvexHull {
    type Shape = ConvexHull;

    fn repr(h: &ConvexHull) -> String {
        format!("ConvexHull(points=<{} points>{}", h.points.len(), pose_repr(&h.pose))
    }
}

/// A triangle-mesh obstacle, placed by `pose`.
///
/// With `solid=True` (the default) the mesh must be closed and consistently oriented with
/// outward normals; clearances are then signed (negative inside). With `solid=False` any mesh is
/// accepted and the clearance is to its surface only: a link wholly inside is not detected.
///
/// Args:
///     vertices (array_like): shape (V, 3), m, mesh frame.
///     faces (array_like): vertex indices, shape (M, 3), counter-clockwise seen from outside.
///     pose (array_like | None): world from mesh frame, (4, 4); None = identity.
///     solid (bool): whether the mesh bounds a solid.
///     name (str | None): a name for messages and scenes.
///
/// Raises:
///     InputError: a face indexing past the vertices, a non-finite value, a bad pose, or an
///         open or inconsistently oriented mesh with `solid=True`.
#[pyclass(extends = PyObstacle, frozen, module = "rnnik", name = "TriMesh")]
pub(crate) struct PyTriMesh;

#[pymethods]
impl PyTriMesh {
    #[new]
    #[pyo3(signature = (vertices, faces, pose = None, solid = true, name = None))]
    fn new(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        pose: Option<&Bound<'_, PyAny>>,
        solid: bool,
        name: Option<String>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let mesh = TriMesh::new(convert::points(vertices, "vertices")?, self::faces(faces)?, self::pose(pose)?, solid);
        Ok(checked(mesh.into(), name)?.add_subclass(Self))
    }

    /// Reads a mesh from an STL or OBJ file.
    ///
    /// Only a regular file (or a link to one) of at most 256 MiB is read; an OBJ file's
    /// `mtllib` lines are ignored.
    ///
    /// Args:
    ///     path (str | os.PathLike): the `.stl` or `.obj` file.
    ///     pose (array_like | None): world from mesh frame, (4, 4); None = identity.
    ///     solid (bool): whether the mesh bounds a solid (see the class).
    ///     name (str | None): a name for messages and scenes.
    ///     scale (float): factor applied to the file's coordinates (0.001 for millimetres), > 0.
    ///
    /// Returns:
    ///     TriMesh: the mesh.
    ///
    /// Raises:
    ///     InputError: the file cannot be read or parsed, is not a regular file, is larger than
    ///         256 MiB, or the mesh is invalid.
    #[staticmethod]
    #[pyo3(signature = (path, pose = None, solid = true, name = None, scale = 1.0))]
    fn from_file<'py>(
        py: Python<'py>,
        path: PathBuf,
        pose: Option<&Bound<'_, PyAny>>,
        solid: bool,
        name: Option<String>,
        scale: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let pose = self::pose(pose)?;
        let mesh = guarded(|| {
            TriMesh::from_file(&path, pose, solid, scale).map_err(|problem| {
                let obstacle = Obstacle::from(TriMesh::new(Vec::new(), Vec::new(), pose, solid));
                let obstacle = match &name {
                    Some(n) => obstacle.with_name(n.clone()),
                    None => obstacle,
                };
                BindingError::from(obstacle.error(None, problem))
            })
        })?;
        let base = checked(mesh.into(), name)?;
        Ok(Bound::new(py, base.add_subclass(Self))?.into_any())
    }

    /// Vertex positions, shape (V, 3), m, mesh frame.
    #[getter]
    fn vertices<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        points_array(slf.py(), &data(slf)?.vertices)
    }

    /// Triangles, shape (M, 3), int64 vertex indices.
    #[getter]
    fn faces<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        faces_array(slf.py(), &data(slf)?.faces)
    }

    /// World from mesh frame, shape (4, 4).
    #[getter]
    fn pose<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        pose_array(slf.py(), &data(slf)?.pose)
    }

    /// Whether the mesh bounds a solid (bool).
    #[getter]
    fn solid(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(data(slf)?.solid)
    }
}

impl PyShape for PyTriMesh {
    type Shape = TriMesh;

    fn repr(m: &TriMesh) -> String {
        let solid = if m.solid { "True" } else { "False" };
        let (vertices, faces) = (m.vertices.len(), m.faces.len());
        format!("TriMesh(vertices=<{vertices} points>, faces=<{faces} triangles>{}, solid={solid}", pose_repr(&m.pose))
    }
}

/// A list of obstacles, with the JSON scene format (`to_json`, `from_json`, `load_scene`).
///
/// Args:
///     obstacles (Iterable[Obstacle]): the obstacles, in order.
///
/// Raises:
///     InputError: an item is not an Obstacle.
#[pyclass(frozen, module = "rnnik", name = "Scene")]
pub(crate) struct PyScene {
    inner: Scene,
}

#[pymethods]
impl PyScene {
    #[new]
    #[pyo3(signature = (obstacles = None))]
    fn new(obstacles: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let obstacles = match obstacles {
            Some(o) => from_python(o, "obstacles")?,
            None => Vec::new(),
        };
        let inner = Scene::new(obstacles).map_err(BindingError::from)?;
        Ok(Self { inner })
    }

    /// The obstacles (list of Obstacle), in order.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.inner.obstacles.iter().map(|o| to_python(py, o)).collect()
    }

    /// The scene as JSON text (meshes inline).
    ///
    /// Returns:
    ///     str: the document (`{"format": "rnnik-scene", "version": 1, "obstacles": [...]}`).
    #[pyo3(signature = ())]
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Reads a scene from JSON text.
    ///
    /// Args:
    ///     text (str): the document (a leading byte order mark is skipped).
    ///     base_dir (str | os.PathLike | None): folder that mesh `file` entries are relative to
    ///         (None: the current directory).
    ///     allow_outside (bool): whether a mesh `file` may lie outside `base_dir`; by default a
    ///         path that leaves it (through `..`, as an absolute path or through a symbolic link)
    ///         is refused, so a scene from elsewhere reads no other file.
    ///
    /// Returns:
    ///     Scene: the scene.
    ///
    /// Raises:
    ///     InputError: not a scene, or an obstacle with an unknown type or field, a bad value, a
    ///         mesh file that cannot be read or lies outside `base_dir` (naming the obstacle and
    ///         the field).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None, allow_outside = false))]
    fn from_json(text: &str, base_dir: Option<PathBuf>, allow_outside: bool) -> PyResult<Self> {
        let base_dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let options = SceneOptions { allow_outside };
        let inner = guarded(|| Scene::from_json_with(text, &base_dir, options).map_err(BindingError::from))?;
        Ok(Self { inner })
    }

    fn __len__(&self) -> usize {
        self.inner.obstacles.len()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyScene>() {
            Ok(other) => self.inner == other.get().inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        let items: Vec<String> = self.inner.obstacles.iter().map(obstacle_repr).collect();
        format!("Scene(obstacles=[{}])", items.join(", "))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let obstacles = slf.get().obstacles(py)?;
        Ok((slf.get_type().into_any(), PyTuple::new(py, [pyo3::types::PyList::new(py, obstacles)?])?))
    }
}

/// Reads a scene file (mesh files named in it are found next to it).
///
/// Args:
///     path (str | os.PathLike): the JSON scene file, a regular file of at most 256 MiB.
///     allow_outside (bool): whether a mesh `file` may lie outside the scene file's folder; by
///         default a path that leaves it (through `..`, as an absolute path or through a
///         symbolic link) is refused.
///
/// Returns:
///     Scene: the scene.
///
/// Raises:
///     InputError: the file cannot be read or is not a valid scene, or a mesh file lies outside
///         its folder.
#[pyfunction]
#[pyo3(signature = (path, allow_outside = false))]
pub(crate) fn load_scene(path: PathBuf, allow_outside: bool) -> PyResult<PyScene> {
    let options = SceneOptions { allow_outside };
    let inner = guarded(|| Scene::load_with(&path, options).map_err(BindingError::from))?;
    Ok(PyScene { inner })
}
