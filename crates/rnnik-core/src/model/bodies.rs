//! Link bodies: the robot's own geometry, a list of shapes fixed in each link's frame.
//!
//! A link's frame is fixed to the moving frame of the last joint that moves it (the base frame
//! when none does), so placing a body needs only the joint frames forward kinematics computes:
//! `world_from_link = moving_frame[carried_by - 1] * offset` (`base * offset` when
//! `carried_by == 0`), then each shape is placed by `world_from_link`.

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Translation3, UnitQuaternion};

use crate::Real;
use crate::collision::{Capsule, ConvexHull, Cuboid, Cylinder, Shape, ShapeProblem, Sphere};

/// A link's frame on the chain.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinkFrame {
    /// The link's name (the URDF's, or `base`, `link1`.. for a chain built from joints).
    pub name: String,
    /// How many joints move the link (0: fixed in the base frame). Its frame is fixed to the
    /// moving frame of joint `carried_by - 1`, the same count [`crate::LinkPoint`] and the point
    /// Jacobians take.
    pub carried_by: usize,
    /// That moving frame (the base frame when `carried_by == 0`) to the link frame.
    pub offset: IsometryMatrix3<Real>,
}

/// One shape of a link body, in the link frame (m): a shape's `pose`, or a sphere's centre and
/// a capsule's ends, are link-frame coordinates.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum BodyShape {
    /// A sphere.
    Sphere(Sphere),
    /// A capsule.
    Capsule(Capsule),
    /// A box.
    Box(Cuboid),
    /// A cylinder (axis = its pose's z).
    Cylinder(Cylinder),
    /// The convex hull of points (a mesh's hull keeps the hull's vertices).
    ConvexHull(ConvexHull),
}

impl BodyShape {
    /// The shape as an obstacle shape in the frame `world_from_link` places the link in.
    pub fn placed(&self, world_from_link: &IsometryMatrix3<Real>) -> Shape {
        let pose = |p: &Isometry3<Real>| to_isometry(world_from_link) * p;
        match self {
            BodyShape::Sphere(s) => Shape::Sphere(Sphere { center: world_from_link * s.center, radius: s.radius }),
            BodyShape::Capsule(c) => {
                Shape::Capsule(Capsule { a: world_from_link * c.a, b: world_from_link * c.b, radius: c.radius })
            }
            BodyShape::Box(b) => Shape::Box(Cuboid { pose: pose(&b.pose), ..*b }),
            BodyShape::Cylinder(c) => Shape::Cylinder(Cylinder { pose: pose(&c.pose), ..*c }),
            // The points are shared, only the pose changes: placing a hull copies no point.
            BodyShape::ConvexHull(h) => Shape::ConvexHull(ConvexHull { points: h.points.clone(), pose: pose(&h.pose) }),
        }
    }

    /// The shape in the link frame as an obstacle shape (the identity placement).
    pub fn to_shape(&self) -> Shape {
        self.placed(&IsometryMatrix3::identity())
    }

    /// The body shape of an obstacle shape read in the link frame; half-spaces and triangle
    /// meshes are no body shapes (a half-space is unbounded; a mesh would be its hull).
    pub fn from_shape(shape: &Shape) -> Option<Self> {
        match shape {
            Shape::Sphere(s) => Some(BodyShape::Sphere(*s)),
            Shape::Capsule(c) => Some(BodyShape::Capsule(*c)),
            Shape::Box(b) => Some(BodyShape::Box(*b)),
            Shape::Cylinder(c) => Some(BodyShape::Cylinder(*c)),
            Shape::ConvexHull(h) => Some(BodyShape::ConvexHull(h.clone())),
            _ => None,
        }
    }

    /// The shape's kind as scenes spell it (`"sphere"`, `"box"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            BodyShape::Sphere(_) => "sphere",
            BodyShape::Capsule(_) => "capsule",
            BodyShape::Box(_) => "box",
            BodyShape::Cylinder(_) => "cylinder",
            BodyShape::ConvexHull(_) => "convex_hull",
        }
    }

    /// Checks every number of the shape, as an obstacle's are checked.
    ///
    /// # Errors
    /// The first field found invalid and why.
    pub fn check(&self) -> Result<(), ShapeProblem> {
        self.to_shape().check()
    }

    /// The largest distance (m) from `center` to a point of the shape, both in the link frame of
    /// `frame_from_link` applied first (exact for spheres, capsules, boxes and hulls; a cylinder's
    /// rim is bounded by its corner circle, also exact).
    pub fn reach(&self, frame_from_link: &IsometryMatrix3<Real>) -> Real {
        let far = |points: &mut dyn Iterator<Item = Point3<Real>>| {
            points.map(|p| (frame_from_link * p).coords.norm()).fold(0.0, Real::max)
        };
        match self {
            BodyShape::Sphere(s) => (frame_from_link * s.center).coords.norm() + s.radius,
            BodyShape::Capsule(c) => far(&mut [c.a, c.b].into_iter()) + c.radius,
            BodyShape::Box(b) => {
                let h = b.half_extents;
                far(&mut (0..8).map(|k| {
                    let sign = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
                    b.pose * Point3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
                }))
            }
            BodyShape::Cylinder(c) => {
                // The farthest point of a disc from a point lies on its rim, in the plane through
                // the point's projection: for each end disc, |centre offset in plane| + r.
                let to_frame = to_matrix_isometry(&c.pose);
                let axis = (frame_from_link * to_frame).rotation * nalgebra::Vector3::z();
                [-c.half_height, c.half_height]
                    .iter()
                    .map(|&z| {
                        let centre = (frame_from_link * (to_frame * Point3::new(0.0, 0.0, z))).coords;
                        let along = centre.dot(&axis);
                        let across = (centre - axis * along).norm();
                        (along * along + (across + c.radius).powi(2)).sqrt()
                    })
                    .fold(0.0, Real::max)
            }
            BodyShape::ConvexHull(h) => far(&mut h.points.iter().map(|p| h.pose * p)),
        }
    }
}

/// A link's body: its shapes in its frame, and where that frame sits on the chain.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinkBody {
    /// The link's name.
    pub link: String,
    /// How many joints move it (0 for a fixed body), as in [`LinkFrame::carried_by`]: the moving
    /// frame of joint `carried_by - 1` carries it.
    pub carried_by: usize,
    /// That joint's moving frame (the base frame for a fixed body) to the link frame.
    pub offset: IsometryMatrix3<Real>,
    /// The shapes, in the link frame.
    pub shapes: Vec<BodyShape>,
    /// The radius (m) of a sphere about the carrying joint's moving-frame origin (the joint's
    /// origin; for a prismatic joint, where its motion has moved it) that holds every shape: the
    /// body's term in the swept-motion bound.
    pub reach: Real,
}

impl LinkBody {
    /// A body of `shapes` on the link of `frame`, its reach computed.
    pub fn new(frame: &LinkFrame, shapes: Vec<BodyShape>) -> Self {
        let reach = shapes.iter().map(|s| s.reach(&frame.offset)).fold(0.0, Real::max);
        Self { link: frame.name.clone(), carried_by: frame.carried_by, offset: frame.offset, shapes, reach }
    }
}

/// Which source a robot's collision geometry came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionGeometry {
    /// The link segments between joint origins (no link bodies).
    Segments,
    /// The URDF's `<collision>` elements, meshes as their convex hulls.
    Hulls,
    /// The URDF's `<collision>` elements, each as one fitted capsule (spheres stay spheres).
    Capsules,
    /// Bodies the user gave ([`crate::Robot::with_link_bodies`]).
    User,
}

impl CollisionGeometry {
    /// The name as the API spells it: `segments`, `hulls`, `capsules` or `user`.
    pub fn as_str(self) -> &'static str {
        match self {
            CollisionGeometry::Segments => "segments",
            CollisionGeometry::Hulls => "hulls",
            CollisionGeometry::Capsules => "capsules",
            CollisionGeometry::User => "user",
        }
    }
}

/// Why a pair of links takes no part in self-collision.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ExclusionReason {
    /// A joint joins the two links.
    Adjacent,
    /// An SRDF `<disable_collisions>` names the pair, with its `reason` attribute.
    Srdf(String),
}

impl std::fmt::Display for ExclusionReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExclusionReason::Adjacent => f.write_str("adjacent"),
            ExclusionReason::Srdf(reason) => write!(f, "srdf: {reason}"),
        }
    }
}

/// A pair of links excluded from self-collision, and why.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ExcludedPair {
    /// One link (the one nearer the base in the robot's link order).
    pub a: String,
    /// The other.
    pub b: String,
    /// Why the pair is excluded.
    pub reason: ExclusionReason,
}

/// How well one fitted capsule fits its `<collision>` element.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CapsuleFit {
    /// The body (link) the capsule belongs to.
    pub link: String,
    /// The URDF link whose `<collision>` it replaces (a link folded into `link`, or `link`).
    pub source_link: String,
    /// The element's index among that link's `<collision>` elements.
    pub element: usize,
    /// The capsule's volume (m^3).
    pub capsule_volume: Real,
    /// The volume (m^3) of the element's convex hull (of the primitive itself for a box or a
    /// cylinder).
    pub hull_volume: Real,
}

impl CapsuleFit {
    /// Capsule volume over hull volume (>= 1: the capsule contains the hull).
    pub fn ratio(&self) -> Real {
        self.capsule_volume / self.hull_volume
    }
}

/// `IsometryMatrix3` (rotation matrix) as `Isometry3` (unit quaternion), the shapes' pose type.
pub(crate) fn to_isometry(t: &IsometryMatrix3<Real>) -> Isometry3<Real> {
    Isometry3::from_parts(t.translation, UnitQuaternion::from_rotation_matrix(&t.rotation))
}

/// `Isometry3` as `IsometryMatrix3`.
pub(crate) fn to_matrix_isometry(t: &Isometry3<Real>) -> IsometryMatrix3<Real> {
    IsometryMatrix3::from_parts(Translation3::from(t.translation.vector), t.rotation.to_rotation_matrix())
}
