//! Link bodies from a URDF's `<collision>` elements: primitives, meshes as convex hulls, or one
//! fitted capsule per element.
//!
//! Every element of a placed link (a chain link, or a link folded into one) becomes one shape in
//! the frame of the chain link that holds it. Meshes are read with their `scale` (each component
//! finite and > 0), from files (`package://` resolved through the package folders and the URDF's
//! folder) or from the bytes shipped with the library.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Rotation3, Translation3};

use super::bodies::{BodyShape, CapsuleFit, to_isometry};
use super::fit::{capsule_volume, convex_hull, fit_capsule, hull_volume};
use super::urdf::{CollisionMode, MeshSource, Tree};
use crate::Real;
use crate::collision::{Capsule, ConvexHull, Cuboid, Cylinder, Sphere, TriMesh};
use crate::error::ModelError;

/// Corners of the polygon standing in for a cylinder's rim when a capsule is fitted across it;
/// the polygon circumscribes the rim, so the fit still contains the cylinder.
const RIM_CORNERS: usize = 32;

/// One element's shape, in the frame of the link it belongs to, and for a capsule fit its
/// report's volumes.
struct Element {
    shape: BodyShape,
    volumes: Option<(Real, Real)>,
}

/// Chain link name -> its shapes, in its frame.
type Bodies = Vec<(String, Vec<BodyShape>)>;

/// The bodies (chain link name -> shapes in its frame) and, for capsules, the fit reports.
pub(crate) fn read(
    urdf: &urdf_rs::Robot,
    file: &str,
    meshes: &MeshSource<'_>,
    tree: &Tree,
    mode: CollisionMode,
) -> Result<(Bodies, Vec<CapsuleFit>), ModelError> {
    let mut bodies: Vec<(String, Vec<BodyShape>)> = tree.chain.iter().map(|l| (l.name.clone(), Vec::new())).collect();
    let mut fits = Vec::new();
    for placed in &tree.placed {
        let Some(link) = urdf.links.iter().find(|l| l.name == placed.name) else { continue };
        let host = &tree.chain[placed.host];
        // Both frames hang from the same carrying frame.
        let host_from_link = host.offset.inverse() * placed.offset;
        for (index, collision) in link.collision.iter().enumerate() {
            let fail = |field: String, reason: String| ModelError::LinkGeometry {
                file: file.to_string(),
                link: link.name.clone(),
                field: format!("collision {index} {field}"),
                reason,
            };
            let element = element(collision, meshes, mode, &fail)?;
            let shape = in_frame(&element.shape, &host_from_link);
            shape.check().map_err(|p| fail(p.field, p.reason))?;
            if let Some((capsule, hull)) = element.volumes {
                fits.push(CapsuleFit {
                    link: host.name.clone(),
                    source_link: link.name.clone(),
                    element: index,
                    capsule_volume: capsule,
                    hull_volume: hull,
                });
            }
            bodies[placed.host].1.push(shape);
        }
    }
    bodies.retain(|(_, shapes)| !shapes.is_empty());
    Ok((bodies, fits))
}

/// `shape` (in a link frame) expressed in the frame `frame_from_link` maps it to.
fn in_frame(shape: &BodyShape, frame_from_link: &IsometryMatrix3<Real>) -> BodyShape {
    match BodyShape::from_shape(&shape.placed(frame_from_link)) {
        Some(moved) => moved,
        // Placing a body shape keeps its kind.
        None => shape.clone(),
    }
}

type Fail<'a> = &'a dyn Fn(String, String) -> ModelError;

/// One `<collision>` element as a shape in its link's frame.
fn element(
    collision: &urdf_rs::Collision,
    meshes: &MeshSource<'_>,
    mode: CollisionMode,
    fail: Fail<'_>,
) -> Result<Element, ModelError> {
    let origin = origin(&collision.origin).ok_or_else(|| fail("origin".into(), "xyz and rpy must be finite".into()))?;
    let pose = to_isometry(&origin);
    let positive = |what: &str, v: Real| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(fail(what.into(), format!("must be finite and > 0, got {v}")))
        }
    };
    let primitive = match &collision.geometry {
        urdf_rs::Geometry::Box { size } => {
            let [x, y, z] = size.0;
            let h = [positive("box size", x)? / 2.0, positive("box size", y)? / 2.0, positive("box size", z)? / 2.0];
            BodyShape::Box(Cuboid::new(h, pose))
        }
        urdf_rs::Geometry::Cylinder { radius, length } => BodyShape::Cylinder(Cylinder::new(
            positive("cylinder radius", *radius)?,
            positive("cylinder length", *length)? / 2.0,
            pose,
        )),
        urdf_rs::Geometry::Capsule { radius, length } => {
            let half = positive("capsule length", *length)? / 2.0;
            let r = positive("capsule radius", *radius)?;
            BodyShape::Capsule(Capsule {
                a: origin * Point3::new(0.0, 0.0, -half),
                b: origin * Point3::new(0.0, 0.0, half),
                radius: r,
            })
        }
        urdf_rs::Geometry::Sphere { radius } => BodyShape::Sphere(Sphere {
            center: Point3::from(origin.translation.vector),
            radius: positive("sphere radius", *radius)?,
        }),
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            if let Some(bad) = scale.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
                return Err(fail(
                    "scale".into(),
                    format!("{scale:?} has the component {bad}: each must be finite and > 0"),
                ));
            }
            let vertices = mesh_vertices(filename, meshes, fail)?;
            let scaled: Vec<Point3<Real>> =
                vertices.iter().map(|p| Point3::new(p.x * scale[0], p.y * scale[1], p.z * scale[2])).collect();
            let (hull, faces) = convex_hull(&scaled).map_err(|reason| fail(format!("mesh `{filename}`"), reason))?;
            return Ok(match mode {
                CollisionMode::Capsules => {
                    let in_link: Vec<Point3<Real>> = hull.iter().map(|p| origin * p).collect();
                    let capsule = fit_capsule(&in_link);
                    Element {
                        shape: BodyShape::Capsule(capsule),
                        volumes: Some((capsule_volume(&capsule), hull_volume(&hull, &faces))),
                    }
                }
                _ => Element { shape: BodyShape::ConvexHull(ConvexHull::new(hull, pose)), volumes: None },
            });
        }
    };
    if mode != CollisionMode::Capsules {
        return Ok(Element { shape: primitive, volumes: None });
    }
    Ok(match primitive {
        BodyShape::Box(b) => {
            let h = b.half_extents;
            let corners: Vec<Point3<Real>> = (0..8)
                .map(|k| {
                    let sign = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
                    origin * Point3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
                })
                .collect();
            let capsule = fit_capsule(&corners);
            Element {
                shape: BodyShape::Capsule(capsule),
                volumes: Some((capsule_volume(&capsule), 8.0 * h.x * h.y * h.z)),
            }
        }
        BodyShape::Cylinder(c) => {
            let capsule = cylinder_capsule(&c, &origin);
            let volume = std::f64::consts::PI * c.radius * c.radius * 2.0 * c.half_height;
            Element { shape: BodyShape::Capsule(capsule), volumes: Some((capsule_volume(&capsule), volume)) }
        }
        // Spheres and capsules are their own best capsule.
        other => {
            let volume = match &other {
                BodyShape::Sphere(s) => 4.0 / 3.0 * std::f64::consts::PI * s.radius.powi(3),
                BodyShape::Capsule(c) => capsule_volume(c),
                _ => Real::NAN,
            };
            Element { shape: other, volumes: Some((volume, volume)) }
        }
    })
}

/// The smaller of two capsules holding a cylinder: the one along its axis (exact), and the one
/// fitted to a polygon circumscribing both rims (a flat disc fits better across).
fn cylinder_capsule(c: &Cylinder, origin: &IsometryMatrix3<Real>) -> Capsule {
    let (r, h) = (c.radius, c.half_height);
    let along = Capsule { a: origin * Point3::new(0.0, 0.0, -h), b: origin * Point3::new(0.0, 0.0, h), radius: r };
    let corner = r / (std::f64::consts::PI / RIM_CORNERS as Real).cos();
    let rims: Vec<Point3<Real>> = (0..RIM_CORNERS)
        .flat_map(|k| {
            let angle = std::f64::consts::TAU * k as Real / RIM_CORNERS as Real;
            let (x, y) = (corner * angle.cos(), corner * angle.sin());
            [origin * Point3::new(x, y, -h), origin * Point3::new(x, y, h)]
        })
        .collect();
    let across = fit_capsule(&rims);
    if capsule_volume(&across) < capsule_volume(&along) { across } else { along }
}

/// A URDF pose as a transform, `None` when not finite.
fn origin(pose: &urdf_rs::Pose) -> Option<IsometryMatrix3<Real>> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    [x, y, z, roll, pitch, yaw].iter().all(|v| v.is_finite()).then(|| {
        IsometryMatrix3::from_parts(Translation3::new(x, y, z), Rotation3::from_euler_angles(roll, pitch, yaw))
    })
}

/// The vertices of the mesh `filename` names (m, before scaling).
fn mesh_vertices(filename: &str, meshes: &MeshSource<'_>, fail: Fail<'_>) -> Result<Vec<Point3<Real>>, ModelError> {
    let field = || format!("mesh `{filename}`");
    let format = Path::new(filename).extension().and_then(|e| e.to_str()).unwrap_or_default().to_ascii_lowercase();
    if format != "stl" && format != "obj" {
        return Err(fail(field(), "is neither an .stl nor an .obj file".into()));
    }
    let read = |result: Result<TriMesh, crate::collision::ShapeProblem>| {
        result.map(|m| m.vertices.to_vec()).map_err(|p| fail(field(), p.reason))
    };
    match meshes {
        MeshSource::Embedded(files) => {
            let relative = filename.strip_prefix("package://").unwrap_or(filename);
            match files.iter().find(|(name, _)| *name == relative) {
                Some((name, bytes)) => {
                    read(TriMesh::from_bytes(bytes, &format, name, Isometry3::identity(), false, 1.0))
                }
                None => Err(fail(field(), "is not among the shipped meshes".into())),
            }
        }
        MeshSource::Files { urdf_dir, package_dirs } => {
            let candidates = candidates(filename, *urdf_dir, package_dirs);
            match candidates.iter().find(|c| c.is_file()) {
                Some(path) => read(TriMesh::from_file(path, Isometry3::identity(), false, 1.0)),
                None => {
                    let tried: Vec<String> = candidates.iter().map(|c| format!("`{}`", c.display())).collect();
                    let tried =
                        if tried.is_empty() { "none (no folder to look in)".to_string() } else { tried.join(", ") };
                    Err(fail(field(), format!("no such file; tried {tried}")))
                }
            }
        }
    }
}

/// Where a mesh file name may be: `package://pkg/rest` as `<dir>/pkg/rest` and `<dir>/rest` for
/// each package folder and then the URDF's folder; `file://path` and absolute paths as they
/// are; other names relative to the URDF's folder (to each package folder without one).
fn candidates(filename: &str, urdf_dir: Option<&Path>, package_dirs: &[PathBuf]) -> Vec<PathBuf> {
    let folders: Vec<&Path> = package_dirs.iter().map(PathBuf::as_path).chain(urdf_dir).collect();
    if let Some(rest) = filename.strip_prefix("package://") {
        let without_package = rest.split_once('/').map_or(rest, |(_, r)| r);
        return folders.iter().flat_map(|d| [d.join(rest), d.join(without_package)]).collect();
    }
    let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
    if path.is_absolute() {
        return vec![path.to_path_buf()];
    }
    match urdf_dir {
        Some(dir) => vec![dir.join(path)],
        None => folders.iter().map(|d| d.join(path)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_names_try_both_spellings_in_every_folder_then_the_urdf_folder() {
        let got = candidates("package://pkg/meshes/a.stl", Some(Path::new("/u")), &[PathBuf::from("/p")]);
        let want: Vec<PathBuf> = ["/p/pkg/meshes/a.stl", "/p/meshes/a.stl", "/u/pkg/meshes/a.stl", "/u/meshes/a.stl"]
            .map(PathBuf::from)
            .into();
        assert_eq!(got, want);
        assert_eq!(candidates("m/a.obj", Some(Path::new("/u")), &[]), vec![PathBuf::from("/u/m/a.obj")]);
        assert_eq!(candidates("file:///abs/a.obj", None, &[]), vec![PathBuf::from("/abs/a.obj")]);
    }

    #[test]
    fn the_cylinder_capsule_contains_its_rims() {
        let origin =
            IsometryMatrix3::from_parts(Translation3::new(0.1, 0.0, 0.0), Rotation3::from_euler_angles(0.3, 0.0, 0.0));
        for (r, h) in [(0.05, 0.2), (0.2, 0.01)] {
            let c = cylinder_capsule(&Cylinder::new(r, h, to_isometry(&origin)), &origin);
            for k in 0..360 {
                let a = (k as Real).to_radians();
                for z in [-h, h] {
                    let p = origin * Point3::new(r * a.cos(), r * a.sin(), z);
                    let d = (p - super::super::fit::closest_on_segment(&c.a, &c.b, &p)).norm();
                    assert!(d <= c.radius + 1e-12, "{r} {h}: {d} > {}", c.radius);
                }
            }
        }
    }
}
