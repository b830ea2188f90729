//! URDF loading: the serial chain from a base link to a tip link of a URDF tree, and the shipped
//! PA-10 description.
//!
//! The joints on the path from the base link to the tip link make the chain. Fixed and locked
//! joints are folded into the next free joint's origin, or into the tip transform after the last
//! free joint. Branches off that path (gripper fingers, camera mounts, mimic joints there) add no
//! joint: with link bodies, their links are held still and folded into the chain link they hang
//! from.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Unit, Vector3};

use super::bodies::{CollisionGeometry, ExcludedPair, ExclusionReason, LinkFrame};
use super::joint::{Joint, JointKind};
use super::robot::Robot;
use crate::Real;
use crate::error::ModelError;

/// The shipped URDF of the Mitsubishi PA-10-7C: links `base_link`, `link1`..`link7` and `flange`
/// (on a fixed joint), the same kinematics as [`Robot::pa10`].
pub const PA10_URDF: &str = include_str!("../../data/pa10.urdf");

/// Axes shorter than this (before normalising) count as zero-length.
const MIN_AXIS_NORM: Real = 1e-12;

/// Deepest element nesting accepted. A URDF needs about 6 levels (robot, link, visual, geometry,
/// mesh); the XML reader recurses per level, so a document nested thousands deep would overflow the
/// stack and abort the process instead of returning an error.
const MAX_NESTING: usize = 128;

impl Robot {
    /// Loads the serial chain from `base_link` to `tip_link` of a URDF document.
    ///
    /// `base_link = None` takes the root of the tree that holds the tip link. The base link's frame
    /// is the robot's base frame; the tip link's frame is its tip (flange) frame. Revolute,
    /// continuous (limits `-inf..inf`), prismatic and fixed joints are supported; a `<limit>`
    /// velocity of 0 (or none, URDF 1.2) means no speed limit (`inf`). Lengths are in m, angles in
    /// rad, an origin's `rpy` means `Rz(yaw) Ry(pitch) Rx(roll)`. Link segment names join the
    /// names of their end points: movable joints and the tip link. The collision geometry is the
    /// link segments ([`CollisionMode::Segments`]); [`Robot::from_urdf_with`] reads the
    /// `<collision>` elements.
    ///
    /// # Errors
    /// [`ModelError::MalformedUrdf`] for text that is not a URDF tree, [`ModelError::UnknownLink`],
    /// [`ModelError::TipNotBelowBase`], [`ModelError::UnsupportedJoint`] (floating, planar,
    /// spherical or mimic joints on the chain), [`ModelError::MissingLimits`],
    /// [`ModelError::InvalidLimits`], [`ModelError::InvalidGeometry`] and [`ModelError::NoJoints`],
    /// each naming the joint or link at fault.
    pub fn from_urdf_str(xml: &str, base_link: Option<&str>, tip_link: &str) -> Result<Robot, ModelError> {
        let options = UrdfOptions { base_link: base_link.map(str::to_string), ..UrdfOptions::new(tip_link) };
        load(xml, "<string>", &MeshSource::Files { urdf_dir: None, package_dirs: &[] }, &options)
    }

    /// Reads a URDF file and loads its chain from `base_link` to `tip_link`, as
    /// [`Robot::from_urdf_str`] does.
    ///
    /// # Errors
    /// [`ModelError::UrdfIo`] when the file cannot be read, otherwise those of
    /// [`Robot::from_urdf_str`] (a parse error names the file).
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base_link: Option<&str>,
        tip_link: &str,
    ) -> Result<Robot, ModelError> {
        let options = UrdfOptions { base_link: base_link.map(str::to_string), ..UrdfOptions::new(tip_link) };
        Robot::from_urdf_with(UrdfSource::File(path.as_ref()), &options)
    }

    /// Loads a URDF (a file or its text) with the choices of `options`: the chain from
    /// `base_link` to `tip_link`, joints held locked, link bodies from the `<collision>`
    /// elements, self-collision exclusions from an SRDF.
    ///
    /// Link bodies ([`CollisionMode::Hulls`] or [`CollisionMode::Capsules`]): every link on the
    /// chain gets the `<collision>` elements of its own and of every link hanging from it off the
    /// chain (through fixed joints, or through movable joints held at their locked value, else a
    /// mimicked joint's held value, else 0 clamped into their limits: gripper fingers), folded
    /// into its frame. Links outside the base link's subtree are ignored. Meshes (STL, OBJ, with
    /// `scale`) are found as `package://pkg/rest` -> `<dir>/pkg/rest` or `<dir>/rest` for each of
    /// `package_dirs` and then the URDF's folder; other names relative to the URDF's folder (to
    /// each of `package_dirs` for text).
    ///
    /// Locked joints are folded into fixed transforms at their value; `dof`, names and limits
    /// are those of the free joints. Adjacent links (a joint joins them) are excluded from
    /// self-collision, and so are the pairs the SRDF's `<disable_collisions>` names (a link
    /// folded into another counts as that one).
    ///
    /// # Errors
    /// Those of [`Robot::from_urdf_str`], [`ModelError::UrdfIo`] for an unreadable file,
    /// [`ModelError::LockedJoint`] for a locked joint not on the chain or a branch of it, not
    /// movable, or held outside its limits, [`ModelError::LinkGeometry`] for a `<collision>`
    /// element that cannot be read (naming the file, the link and the element), and
    /// [`ModelError::MalformedSrdf`] or [`ModelError::UnknownSrdfLink`] for the SRDF.
    pub fn from_urdf_with(source: UrdfSource<'_>, options: &UrdfOptions) -> Result<Robot, ModelError> {
        match source {
            UrdfSource::Xml(xml) => {
                let meshes = MeshSource::Files { urdf_dir: None, package_dirs: &options.package_dirs };
                load(xml, "<string>", &meshes, options)
            }
            UrdfSource::File(path) => {
                let xml = std::fs::read_to_string(path)
                    .map_err(|e| ModelError::UrdfIo { path: path.to_path_buf(), reason: e.to_string() })?;
                let meshes = MeshSource::Files { urdf_dir: path.parent(), package_dirs: &options.package_dirs };
                load(&xml, &path.display().to_string(), &meshes, options).map_err(|e| match e {
                    ModelError::MalformedUrdf { reason } => {
                        ModelError::MalformedUrdf { reason: format!("{}: {reason}", path.display()) }
                    }
                    other => other,
                })
            }
        }
    }

    /// The PA-10-7C loaded from [`PA10_URDF`] (base `base_link`, tip `flange`), with the link
    /// segments named as in [`Robot::pa10`]: `upper_arm`, `forearm`, `hand`.
    pub fn pa10_urdf() -> Robot {
        match Robot::from_urdf_str(PA10_URDF, None, "flange") {
            Ok(mut robot) => {
                robot.rename_segments(&["upper_arm", "forearm", "hand"]);
                robot
            }
            // The shipped file is constant and tested; reaching this is a bug in the file.
            Err(e) => unreachable!("the shipped PA-10 URDF is invalid: {e}"),
        }
    }
}

/// Where a URDF comes from.
#[derive(Debug, Clone, Copy)]
pub enum UrdfSource<'a> {
    /// A file: meshes are also looked for relative to its folder.
    File(&'a Path),
    /// The text of a URDF.
    Xml(&'a str),
}

/// Which collision geometry a URDF load builds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum CollisionMode {
    /// The link segments between joint origins; `<collision>` elements are not read.
    #[default]
    Segments,
    /// Each `<collision>` element: primitives as they are, meshes as their convex hulls (which
    /// contain them, so a clearance to the hull is a lower bound of the clearance to the mesh).
    Hulls,
    /// Each `<collision>` element as one capsule fitted to contain it (a sphere stays a sphere).
    Capsules,
}

impl std::str::FromStr for CollisionMode {
    type Err = crate::error::InputError;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        match name {
            "segments" => Ok(CollisionMode::Segments),
            "hulls" => Ok(CollisionMode::Hulls),
            "capsules" => Ok(CollisionMode::Capsules),
            _ => Err(crate::error::InputError::UnknownName {
                name: "collision mode",
                value: name.to_string(),
                known: "segments, hulls, capsules",
            }),
        }
    }
}

/// The choices of a URDF load ([`Robot::from_urdf_with`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrdfOptions {
    /// The link whose frame is the base frame; `None` takes the root of the tip's tree.
    pub base_link: Option<String>,
    /// The link whose frame is the tip (flange) frame.
    pub tip_link: String,
    /// Which collision geometry to build.
    pub collision: CollisionMode,
    /// Folders searched for `package://` meshes (before the URDF's own folder).
    pub package_dirs: Vec<PathBuf>,
    /// Joints held at a value (rad or m): on the chain they become fixed, off it they place the
    /// links they carry.
    pub locked: BTreeMap<String, Real>,
    /// An SRDF file whose `<disable_collisions>` pairs are excluded from self-collision.
    pub srdf: Option<PathBuf>,
}

impl UrdfOptions {
    /// The defaults (segments, nothing locked, no SRDF) for the chain ending at `tip_link`.
    pub fn new(tip_link: impl Into<String>) -> Self {
        Self { tip_link: tip_link.into(), ..Self::default() }
    }
}

/// Parses `xml` (named `file` in errors) and builds the robot `options` asks for.
pub(crate) fn load(xml: &str, file: &str, meshes: &MeshSource<'_>, options: &UrdfOptions) -> Result<Robot, ModelError> {
    if nests_deeper_than(xml, MAX_NESTING) {
        return Err(ModelError::MalformedUrdf {
            reason: format!("elements nest deeper than {MAX_NESTING} levels (a URDF needs about 6)"),
        });
    }
    let urdf = urdf_rs::read_from_string(xml).map_err(|e| {
        // urdf-rs names neither the element nor the line ("invalid float literal"): find them.
        locate_bad_value(xml).unwrap_or_else(|| ModelError::MalformedUrdf { reason: e.to_string() })
    })?;
    let (mut robot, tree) = from_urdf_robot(&urdf, &limit_lines(xml), options)?;
    robot.set_links(tree.chain.clone())?;
    let mut excluded = tree.adjacent_pairs(&urdf);
    if let Some(srdf) = &options.srdf {
        super::srdf::exclude(srdf, &urdf, &tree, &mut excluded)?;
    }
    robot.set_excluded(excluded)?;
    if options.collision != CollisionMode::Segments {
        let (bodies, fits) = super::urdf_bodies::read(&urdf, file, meshes, &tree, options.collision)?;
        robot.set_bodies(bodies, geometry_of(options.collision))?;
        robot.capsule_fits = fits;
    }
    Ok(robot)
}

fn geometry_of(mode: CollisionMode) -> CollisionGeometry {
    match mode {
        CollisionMode::Segments => CollisionGeometry::Segments,
        CollisionMode::Hulls => CollisionGeometry::Hulls,
        CollisionMode::Capsules => CollisionGeometry::Capsules,
    }
}

/// Where meshes are found.
pub(crate) enum MeshSource<'a> {
    /// Files: relative to the URDF's folder (when it has one) and the package folders.
    Files {
        /// The URDF's folder.
        urdf_dir: Option<&'a Path>,
        /// The package folders.
        package_dirs: &'a [PathBuf],
    },
    /// Files shipped inside the library, by their path relative to the URDF.
    Embedded(&'a [(&'a str, &'a [u8])]),
}

/// A link of the URDF that a body can hold: on the chain, or folded into a chain link.
#[derive(Debug, Clone)]
pub(crate) struct PlacedLink {
    /// The URDF link.
    pub name: String,
    /// Its frame on the chain.
    pub carried_by: usize,
    /// The carrying frame to the link frame.
    pub offset: IsometryMatrix3<Real>,
    /// Index (into [`Tree::chain`]) of the chain link whose body holds it.
    pub host: usize,
}

/// The links a URDF load placed: the chain's links, and every link it holds.
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    /// The chain links, base first.
    pub chain: Vec<LinkFrame>,
    /// Every placed link (the chain links first, in their order, then the folded ones).
    pub placed: Vec<PlacedLink>,
}

impl Tree {
    /// The chain link whose body holds the URDF link `name`, if it is placed.
    pub(crate) fn host_of(&self, name: &str) -> Option<usize> {
        self.placed.iter().find(|p| p.name == name).map(|p| p.host)
    }

    /// The pairs of chain links a URDF joint joins (links folded into them count as them).
    fn adjacent_pairs(&self, urdf: &urdf_rs::Robot) -> Vec<ExcludedPair> {
        let mut pairs: Vec<(usize, usize)> = urdf
            .joints
            .iter()
            .filter_map(|j| {
                let (a, b) = (self.host_of(&j.parent.link)?, self.host_of(&j.child.link)?);
                (a != b).then_some((a.min(b), a.max(b)))
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs
            .into_iter()
            .map(|(a, b)| ExcludedPair {
                a: self.chain[a].name.clone(),
                b: self.chain[b].name.clone(),
                reason: ExclusionReason::Adjacent,
            })
            .collect()
    }
}

/// Converts a parsed URDF into the chain `options` names, and the links it places;
/// `limit_lines` has the line of each joint's `<limit>` that gives `lower` and `upper`.
fn from_urdf_robot(
    urdf: &urdf_rs::Robot,
    limit_lines: &HashMap<String, u32>,
    options: &UrdfOptions,
) -> Result<(Robot, Tree), ModelError> {
    let (base_link, tip_link) = (options.base_link.as_deref(), options.tip_link.as_str());
    let parent_joint = parent_joints(urdf)?;
    let link_exists = |name: &str| urdf.links.iter().any(|l| l.name == name);
    let unknown = |name: &str| ModelError::UnknownLink {
        link: name.to_string(),
        available: urdf.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
    };
    if let Some(base) = base_link.filter(|b| !link_exists(b)) {
        return Err(unknown(base));
    }
    if !link_exists(tip_link) {
        return Err(unknown(tip_link));
    }

    let (base, path) = chain_path(urdf, &parent_joint, base_link, tip_link)?;

    let mut joints = Vec::with_capacity(path.len());
    let mut chain = vec![LinkFrame { name: base.to_string(), carried_by: 0, offset: IsometryMatrix3::identity() }];
    // Fixed and locked joints since the last free one, from that joint's moving frame (the base
    // frame before the first free joint).
    let mut pending = IsometryMatrix3::identity();
    for joint in &path {
        let origin = pending * pose(joint)?;
        if let Some(&value) = options.locked.get(&joint.name) {
            pending = origin * held_motion(joint, value, limit_lines)?;
            chain.push(LinkFrame { name: joint.child.link.clone(), carried_by: joints.len(), offset: pending });
            continue;
        }
        let kind = match joint.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = origin;
                chain.push(LinkFrame { name: joint.child.link.clone(), carried_by: joints.len(), offset: pending });
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Floating | urdf_rs::JointType::Planar | urdf_rs::JointType::Spherical => {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: type_name(&joint.joint_type).to_string(),
                });
            }
        };
        if let Some(mimic) = &joint.mimic {
            // Its value follows another joint's, so it is no independent degree of freedom.
            return Err(ModelError::UnsupportedJoint {
                joint: joint.name.clone(),
                kind: format!("{} mimicking `{}`", type_name(&joint.joint_type), mimic.joint),
            });
        }
        let (lower, upper, velocity) = limits(joint, limit_lines.get(&joint.name).copied())?;
        joints.push(Joint {
            name: joint.name.clone(),
            kind,
            origin,
            axis: axis(joint)?,
            lower,
            upper,
            velocity,
            acceleration: Real::INFINITY,
        });
        pending = IsometryMatrix3::identity();
        chain.push(LinkFrame { name: joint.child.link.clone(), carried_by: joints.len(), offset: pending });
    }
    if joints.is_empty() {
        return Err(ModelError::NoJoints { base: base.to_string(), tip: tip_link.to_string() });
    }

    let placed = fold_branches(urdf, &chain, &path, options, limit_lines)?;
    let point_names: Vec<String> =
        joints.iter().map(|j| j.name.clone()).chain(std::iter::once(tip_link.to_string())).collect();
    let name = if urdf.name.is_empty() { "urdf" } else { urdf.name.as_str() };
    let robot = Robot::from_chain(name, joints, pending, &point_names)?;
    Ok((robot, Tree { chain, placed }))
}

/// The chain links and every link hanging from them off the chain, each with its frame; checks
/// that every locked joint is on the chain or on such a branch.
fn fold_branches(
    urdf: &urdf_rs::Robot,
    chain: &[LinkFrame],
    path: &[&urdf_rs::Joint],
    options: &UrdfOptions,
    limit_lines: &HashMap<String, u32>,
) -> Result<Vec<PlacedLink>, ModelError> {
    let mut placed: Vec<PlacedLink> = chain
        .iter()
        .enumerate()
        .map(|(host, l)| PlacedLink { name: l.name.clone(), carried_by: l.carried_by, offset: l.offset, host })
        .collect();
    let on_path = |name: &str| path.iter().any(|j| j.name == name);
    let mut branch_joints: Vec<&str> = Vec::new();
    // Breadth first from the chain links; a URDF is a tree, and each link is placed once, so
    // this visits every joint at most once.
    let mut next = 0;
    while next < placed.len() {
        let parent = placed[next].clone();
        next += 1;
        for joint in urdf.joints.iter().filter(|j| j.parent.link == parent.name && !on_path(&j.name)) {
            if placed.iter().any(|p| p.name == joint.child.link) {
                continue;
            }
            let value = held_value(urdf, joint, options, path, 0);
            let motion = match options.locked.get(&joint.name) {
                Some(&v) => held_motion(joint, v, limit_lines)?,
                None => free_motion(joint, value),
            };
            branch_joints.push(joint.name.as_str());
            placed.push(PlacedLink {
                name: joint.child.link.clone(),
                carried_by: parent.carried_by,
                offset: parent.offset * pose(joint)? * motion,
                host: parent.host,
            });
        }
    }
    for (name, &value) in &options.locked {
        if !on_path(name) && !branch_joints.contains(&name.as_str()) {
            let reason = if urdf.joints.iter().any(|j| &j.name == name) {
                "it is neither on the chain nor on a branch hanging from it".to_string()
            } else {
                "the URDF has no such joint".to_string()
            };
            return Err(ModelError::LockedJoint { joint: name.clone(), value, reason });
        }
    }
    Ok(placed)
}

/// The value a joint off the chain is held at: its locked value, else (for a mimic joint of
/// another off-chain joint) the mimicked joint's held value times the multiplier plus the
/// offset, else 0; clamped into its limits.
fn held_value(
    urdf: &urdf_rs::Robot,
    joint: &urdf_rs::Joint,
    options: &UrdfOptions,
    path: &[&urdf_rs::Joint],
    depth: usize,
) -> Real {
    if let Some(&v) = options.locked.get(&joint.name) {
        return v;
    }
    let mimicked = joint.mimic.as_ref().filter(|_| depth < 8).and_then(|m| {
        let other = urdf.joints.iter().find(|j| j.name == m.joint && !path.iter().any(|p| p.name == j.name))?;
        Some(m.multiplier.unwrap_or(1.0) * held_value(urdf, other, options, path, depth + 1) + m.offset.unwrap_or(0.0))
    });
    let value = mimicked.unwrap_or(0.0);
    let limit = &joint.limit;
    match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic if limit.lower <= limit.upper => {
            value.clamp(limit.lower, limit.upper)
        }
        _ => value,
    }
}

/// The motion of an off-chain joint at `value`, without checks (a joint that cannot move, or
/// whose axis is unusable, stays at its origin).
fn free_motion(joint: &urdf_rs::Joint, value: Real) -> IsometryMatrix3<Real> {
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => return IsometryMatrix3::identity(),
    };
    match axis(joint) {
        Ok(axis) if value.is_finite() => joint_motion(kind, &axis, value),
        _ => IsometryMatrix3::identity(),
    }
}

/// The motion of a locked joint at `value`, checked: a movable joint of a supported type, its
/// value finite and inside its limits.
fn held_motion(
    joint: &urdf_rs::Joint,
    value: Real,
    limit_lines: &HashMap<String, u32>,
) -> Result<IsometryMatrix3<Real>, ModelError> {
    let refuse = |reason: String| ModelError::LockedJoint { joint: joint.name.clone(), value, reason };
    let kind = match &joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        other => return Err(refuse(format!("a `{}` joint cannot be locked at a value", type_name(other)))),
    };
    if !value.is_finite() {
        return Err(refuse("the value must be finite".into()));
    }
    let (lower, upper, _) = limits(joint, limit_lines.get(&joint.name).copied())?;
    if !(lower <= value && value <= upper) {
        return Err(refuse(format!("it lies outside the joint's limits [{lower}, {upper}]")));
    }
    Ok(joint_motion(kind, &axis(joint)?, value))
}

/// A joint's own motion for value `q` (as [`Joint::motion`]).
fn joint_motion(kind: JointKind, axis: &Unit<Vector3<Real>>, q: Real) -> IsometryMatrix3<Real> {
    match kind {
        JointKind::Revolute => {
            IsometryMatrix3::from_parts(Translation3::identity(), Rotation3::from_axis_angle(axis, q))
        }
        JointKind::Prismatic => {
            IsometryMatrix3::from_parts(Translation3::from(axis.into_inner() * q), Rotation3::identity())
        }
    }
}

/// Maps each link to the joint whose child it is, checking that the joints form a tree over
/// existing links with unique names.
fn parent_joints(urdf: &urdf_rs::Robot) -> Result<HashMap<&str, &urdf_rs::Joint>, ModelError> {
    let malformed = |reason: String| ModelError::MalformedUrdf { reason };
    let mut links: HashSet<&str> = HashSet::with_capacity(urdf.links.len());
    for link in &urdf.links {
        if !links.insert(link.name.as_str()) {
            return Err(malformed(format!("link `{}` is defined twice", link.name)));
        }
    }
    let mut joint_names: HashSet<&str> = HashSet::with_capacity(urdf.joints.len());
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::with_capacity(urdf.joints.len());
    for joint in &urdf.joints {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(malformed(format!("joint `{}` is defined twice", joint.name)));
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !links.contains(link.as_str()) {
                return Err(malformed(format!(
                    "joint `{}` names {role} link `{link}`, which is not defined",
                    joint.name
                )));
            }
        }
        if let Some(previous) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(malformed(format!(
                "link `{}` is the child of two joints, `{}` and `{}` (a URDF must be a tree)",
                joint.child.link, previous.name, joint.name
            )));
        }
    }
    Ok(parent_joint)
}

/// The joints from the base link down to the tip link, base first, and the base link's name.
fn chain_path<'a>(
    urdf: &'a urdf_rs::Robot,
    parent_joint: &HashMap<&str, &'a urdf_rs::Joint>,
    base_link: Option<&'a str>,
    tip_link: &'a str,
) -> Result<(&'a str, Vec<&'a urdf_rs::Joint>), ModelError> {
    let mut path = Vec::new();
    let mut link = tip_link;
    loop {
        if base_link == Some(link) {
            break;
        }
        match parent_joint.get(link) {
            Some(joint) => {
                // A walk longer than the joint count has gone round a cycle.
                if path.len() == urdf.joints.len() {
                    return Err(ModelError::MalformedUrdf {
                        reason: format!("the joints above link `{tip_link}` form a cycle (not a tree)"),
                    });
                }
                path.push(*joint);
                link = joint.parent.link.as_str();
            }
            None => match base_link {
                Some(base) => {
                    return Err(ModelError::TipNotBelowBase { base: base.to_string(), tip: tip_link.to_string() });
                }
                // The tip itself is the root: no chain ends at it.
                None if path.is_empty() => {
                    let isolated = !urdf.joints.iter().any(|j| j.parent.link == tip_link);
                    return Err(ModelError::TipWithoutChain { tip: tip_link.to_string(), isolated });
                }
                None => break,
            },
        }
    }
    path.reverse();
    Ok((link, path))
}

/// The joint's origin (parent link frame to child link frame at zero motion), checked finite.
fn pose(joint: &urdf_rs::Joint) -> Result<IsometryMatrix3<Real>, ModelError> {
    let [x, y, z] = joint.origin.xyz.0;
    let [roll, pitch, yaw] = joint.origin.rpy.0;
    if ![x, y, z, roll, pitch, yaw].iter().all(|v| v.is_finite()) {
        return Err(ModelError::InvalidGeometry {
            joint: joint.name.clone(),
            field: "origin",
            reason: format!("xyz ({x} {y} {z}) and rpy ({roll} {pitch} {yaw}) must be finite"),
        });
    }
    // URDF's rpy is Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's Euler-angle convention.
    Ok(IsometryMatrix3::from_parts(Translation3::new(x, y, z), Rotation3::from_euler_angles(roll, pitch, yaw)))
}

/// The joint's unit axis in its own frame.
fn axis(joint: &urdf_rs::Joint) -> Result<Unit<Vector3<Real>>, ModelError> {
    let [x, y, z] = joint.axis.xyz.0;
    let v = Vector3::new(x, y, z);
    let invalid = |reason: String| ModelError::InvalidGeometry { joint: joint.name.clone(), field: "axis", reason };
    if !v.iter().all(|c| c.is_finite()) {
        return Err(invalid(format!("xyz ({x} {y} {z}) must be finite")));
    }
    Unit::try_new(v, MIN_AXIS_NORM).ok_or_else(|| invalid(format!("xyz ({x} {y} {z}) has zero length")))
}

/// Position limits (rad or m) and speed limit (rad/s or m/s, `inf` for none) of a movable joint.
/// Their consistency is checked by [`Joint::validate`], so NaN and inverted values pass through.
/// `explicit_limit` is the line of the joint's `<limit>` when it gives `lower` and `upper`: urdf-rs
/// reads an absent `<limit>` as all zeros, so only the text tells the two apart.
fn limits(joint: &urdf_rs::Joint, explicit_limit: Option<u32>) -> Result<(Real, Real, Real), ModelError> {
    let limit = &joint.limit;
    let velocity = if limit.velocity == 0.0 { Real::INFINITY } else { limit.velocity };
    let kind = || type_name(&joint.joint_type).to_string();
    match joint.joint_type {
        urdf_rs::JointType::Continuous => Ok((Real::NEG_INFINITY, Real::INFINITY, velocity)),
        _ if *limit == urdf_rs::JointLimit::default() => match explicit_limit {
            Some(line) => Err(ModelError::ZeroRangeLimits { joint: joint.name.clone(), kind: kind(), line }),
            None => Err(ModelError::MissingLimits { joint: joint.name.clone(), kind: kind() }),
        },
        _ => Ok((limit.lower, limit.upper, velocity)),
    }
}

/// The numeric attributes of URDF elements, by element name, with the count of numbers each
/// holds (as urdf-rs reads them).
const NUMERIC_ATTRIBUTES: &[(&str, &[(&str, usize)])] = &[
    ("origin", &[("xyz", 3), ("rpy", 3)]),
    ("axis", &[("xyz", 3)]),
    (
        "limit",
        &[
            ("lower", 1),
            ("upper", 1),
            ("effort", 1),
            ("velocity", 1),
            ("acceleration", 1),
            ("deceleration", 1),
            ("jerk", 1),
        ],
    ),
    ("dynamics", &[("damping", 1), ("friction", 1)]),
    ("mimic", &[("multiplier", 1), ("offset", 1)]),
    ("safety_controller", &[("soft_lower_limit", 1), ("soft_upper_limit", 1), ("k_position", 1), ("k_velocity", 1)]),
    ("calibration", &[("rising", 1), ("falling", 1)]),
    ("mass", &[("value", 1)]),
    ("inertia", &[("ixx", 1), ("ixy", 1), ("ixz", 1), ("iyy", 1), ("iyz", 1), ("izz", 1)]),
    ("box", &[("size", 3)]),
    ("cylinder", &[("radius", 1), ("length", 1)]),
    ("capsule", &[("radius", 1), ("length", 1)]),
    ("sphere", &[("radius", 1)]),
    ("mesh", &[("scale", 3)]),
    ("color", &[("rgba", 4)]),
];

/// The document as roxmltree reads it (with line numbers), DTDs allowed as urdf-rs allows them.
fn parse_xml(xml: &str) -> Result<roxmltree::Document<'_>, roxmltree::Error> {
    roxmltree::Document::parse_with_options(xml, roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() })
}

/// The first attribute that urdf-rs cannot read as its numbers, named with its element, joint or
/// link and line; or the XML error with its line and column. `None` when neither is found (the
/// caller then reports urdf-rs's own message).
fn locate_bad_value(xml: &str) -> Option<ModelError> {
    let document = match parse_xml(xml) {
        Ok(document) => document,
        Err(e) => return Some(ModelError::MalformedUrdf { reason: format!("not well-formed XML: {e}") }),
    };
    for node in document.descendants().filter(roxmltree::Node::is_element) {
        let element = node.tag_name().name();
        let Some(&(element, attributes)) = NUMERIC_ATTRIBUTES.iter().find(|(name, _)| *name == element) else {
            continue;
        };
        for &(attribute, count) in attributes {
            let Some(value) = node.attribute(attribute) else { continue };
            let readable = if count == 1 {
                value.trim().parse::<Real>().is_ok()
            } else {
                // urdf-rs drops the words that are no number and then counts what is left.
                value.split_whitespace().filter(|w| w.parse::<Real>().is_ok()).count() == count
            };
            if readable {
                continue;
            }
            let line = node
                .attribute_node(attribute)
                .map_or_else(|| document.text_pos_at(node.range().start), |a| document.text_pos_at(a.range().start))
                .row;
            // Only the elements urdf-rs reads count: those in a joint, a link or a material.
            let Some(holder) =
                node.ancestors().find(|a| ["joint", "link", "material"].iter().any(|t| a.has_tag_name(*t)))
            else {
                continue;
            };
            let owner = format!("{} `{}`", holder.tag_name().name(), holder.attribute("name").unwrap_or("?"));
            let expected = match count {
                1 => "a number",
                3 => "3 numbers",
                _ => "4 numbers",
            };
            return Some(ModelError::InvalidUrdfValue {
                line,
                element,
                owner,
                attribute,
                value: value.to_string(),
                expected,
            });
        }
    }
    None
}

/// The line of each joint's `<limit>` element that gives both `lower` and `upper`, by joint name
/// (empty when the text is not XML roxmltree reads; urdf-rs has read it by then).
fn limit_lines(xml: &str) -> HashMap<String, u32> {
    let Ok(document) = parse_xml(xml) else { return HashMap::new() };
    document
        .descendants()
        .filter(|n| n.has_tag_name("joint"))
        .filter_map(|joint| {
            let limit = joint.children().find(|c| c.has_tag_name("limit"))?;
            (limit.has_attribute("lower") && limit.has_attribute("upper")).then(|| {
                (joint.attribute("name").unwrap_or_default().to_string(), document.text_pos_at(limit.range().start).row)
            })
        })
        .collect()
}

/// The URDF spelling of a joint type.
fn type_name(kind: &urdf_rs::JointType) -> &'static str {
    match kind {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

/// Whether the elements of `xml` nest deeper than `limit`, by a scan that skips comments, CDATA,
/// declarations and quoted attribute values. Exact for well-formed XML; on malformed text it only
/// has to be safe, as the XML reader rejects that text anyway.
fn nests_deeper_than(xml: &str, limit: usize) -> bool {
    let bytes = xml.as_bytes();
    let skip_past = |from: usize, end: &[u8]| -> usize {
        bytes[from..].windows(end.len()).position(|w| w == end).map_or(bytes.len(), |at| from + at + end.len())
    };
    let mut depth = 0_usize;
    let mut i = 0;
    while let Some(offset) = bytes[i..].iter().position(|&c| c == b'<') {
        i += offset + 1;
        let rest = &bytes[i..];
        if rest.starts_with(b"!--") {
            i = skip_past(i, b"-->");
        } else if rest.starts_with(b"![CDATA[") {
            i = skip_past(i, b"]]>");
        } else if rest.starts_with(b"?") || rest.starts_with(b"!") {
            i = skip_past(i, b">");
        } else if rest.starts_with(b"/") {
            depth = depth.saturating_sub(1);
            i = skip_past(i, b">");
        } else {
            // An opening tag: find its end outside quoted attribute values.
            let mut quote = None;
            let mut self_closing = false;
            while i < bytes.len() {
                let c = bytes[i];
                i += 1;
                match (quote, c) {
                    (Some(q), _) if c == q => quote = None,
                    (Some(_), _) => {}
                    (None, b'"' | b'\'') => quote = Some(c),
                    (None, b'>') => break,
                    (None, _) => {}
                }
                self_closing = quote.is_none() && c == b'/';
            }
            if !self_closing {
                depth += 1;
                if depth > limit {
                    return true;
                }
            }
        }
    }
    false
}
