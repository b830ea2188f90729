//! Clearances of a robot with link bodies: each body (shapes fixed in its link's frame, placed by
//! forward kinematics) against each obstacle, and against the other bodies.
//!
//! A pair's clearance is the smallest over its shapes, by parry (`collision::body_obstacle_proximity`,
//! `collision::shape_proximity`), with the witness point on the body giving the gradient
//! `n^T J_p(witness)` (the point Jacobian of the link at that point). Far pairs are culled by the
//! bodies' and obstacles' bounding spheres, shape by shape a pair's smaller spheres skip shapes
//! that cannot beat the best so far.

use nalgebra::{Isometry3, IsometryMatrix3, Point3, UnitQuaternion, Vector3};

use super::pairs::{Exclusion, LinkPairs, Pair, SELF_COLLISION_SAMPLES, SelfCollision};
use crate::Real;
use crate::collision::{Obstacle, ParryShape, Shape, body_obstacle_proximity, capsule_capsule, shape_proximity};
use crate::error::{InputError, ModelError};
#[cfg(doc)]
use crate::kinematics::body_frame;
use crate::kinematics::{KinematicsData, forward_kinematics};
use crate::model::{BodyShape, ExclusionReason, LinkBody, Robot};

/// Relative slack on bounding radii, so rounding never lets a bound exceed the truth.
const BOUND_SLACK: Real = 1e-9;

/// One shape of a body: its parry geometry and a sphere holding it (link frame).
#[derive(Debug, Clone)]
struct BodyPart {
    shape: ParryShape,
    center: Point3<Real>,
    radius: Real,
    /// A sphere's or a capsule's axis and radius (link frame): these are queried as links are,
    /// by the obstacles' own hardened link queries and the closed forms, exact where parry's
    /// GJK on two rounded shapes stops about 1e-5 m short.
    axis: Option<(Point3<Real>, Point3<Real>, Real)>,
}

/// A link body ready for queries.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    pub(crate) link: String,
    /// How many joints move it (0: fixed).
    pub(crate) carried_by: usize,
    offset: IsometryMatrix3<Real>,
    parts: Vec<BodyPart>,
    /// A sphere holding every part (link frame).
    center: Point3<Real>,
    radius: Real,
}

/// The robot's bodies (moving ones, then fixed ones) and the obstacles' parry geometry.
#[derive(Debug, Clone)]
pub(crate) struct BodySet {
    pub(crate) bodies: Vec<Body>,
    obstacles: Vec<Option<ParryShape>>,
}

/// What a pair's query found: the clearance, the witness points (world frame) and the normal
/// (unit, pointing from the second body towards the first).
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyProximity {
    pub(crate) clearance: Real,
    pub(crate) point_a: Point3<Real>,
    pub(crate) point_b: Point3<Real>,
    pub(crate) normal: Vector3<Real>,
}

impl BodyProximity {
    const NONE: Self = Self {
        clearance: Real::INFINITY,
        point_a: Point3::new(0.0, 0.0, 0.0),
        point_b: Point3::new(0.0, 0.0, 0.0),
        normal: Vector3::new(0.0, 0.0, 1.0),
    };
}

/// `m` as an isometry with a unit quaternion (parry's queries take those).
pub(crate) fn to_isometry(m: &IsometryMatrix3<Real>) -> Isometry3<Real> {
    Isometry3::from_parts(m.translation, UnitQuaternion::from_rotation_matrix(&m.rotation))
}

impl Body {
    fn new(body: &LinkBody) -> Result<Self, InputError> {
        let mut parts = Vec::with_capacity(body.shapes.len());
        for (index, shape) in body.shapes.iter().enumerate() {
            let as_shape: Shape = shape.to_shape();
            // Bodies are checked when the robot is made; parry may still refuse a hull.
            let parry = as_shape.parry_shape().map_err(|p| InputError::InvalidShape {
                index: Some(index),
                name: Some(format!("body of link {}", body.link)),
                kind: shape.kind(),
                field: p.field,
                reason: p.reason,
            })?;
            let axis = match shape {
                BodyShape::Sphere(s) => Some((s.center, s.center, s.radius)),
                BodyShape::Capsule(c) => Some((c.a, c.b, c.radius)),
                _ => None,
            };
            let (center, radius) = Obstacle::new(as_shape).bounding_sphere();
            parts.push(BodyPart { shape: parry, center, radius, axis });
        }
        let center = match parts.len() {
            0 => Point3::origin(),
            n => Point3::from(parts.iter().map(|p| p.center.coords).sum::<Vector3<Real>>() / n as Real),
        };
        let radius = parts.iter().map(|p| (p.center - center).norm() + p.radius).fold(0.0, Real::max);
        Ok(Self { link: body.link.clone(), carried_by: body.carried_by, offset: body.offset, parts, center, radius })
    }

    /// The world frame of the link, from the joint frames in `kin` (as [`body_frame`] places a
    /// [`LinkBody`]).
    fn frame(&self, kin: &KinematicsData) -> Isometry3<Real> {
        let frame = match self.carried_by {
            0 => kin.base * self.offset,
            k => kin.moving_frames[k - 1] * self.offset,
        };
        to_isometry(&frame)
    }
}

impl BodySet {
    /// The bodies of `robot` (none when it has only segments) and the geometry of `obstacles`.
    pub(crate) fn new(robot: &Robot, obstacles: &[Obstacle]) -> Result<Option<Self>, InputError> {
        if robot.bodies().is_empty() && robot.fixed_bodies().is_empty() {
            return Ok(None);
        }
        let bodies = robot.bodies().iter().chain(robot.fixed_bodies()).map(Body::new).collect::<Result<Vec<_>, _>>()?;
        let obstacles = obstacles.iter().map(|o| o.shape().parry_shape().ok()).collect();
        Ok(Some(Self { bodies, obstacles }))
    }

    /// How many bodies move with the chain (the first ones).
    pub(crate) fn moving(&self) -> usize {
        self.bodies.iter().take_while(|b| b.carried_by > 0).count()
    }

    /// Every body's world frame at the configuration of `kin`, into `frames`.
    pub(crate) fn place(&self, kin: &KinematicsData, frames: &mut [Isometry3<Real>]) {
        for (frame, body) in frames.iter_mut().zip(&self.bodies) {
            *frame = body.frame(kin);
        }
    }

    /// A lower bound (m) of the clearance of body `i` (placed by `frame`) to `obstacle`, from
    /// their bounding spheres (minus infinity for a half-space).
    pub(crate) fn obstacle_bound(&self, i: usize, frame: &Isometry3<Real>, obstacle: &Obstacle) -> Real {
        let body = &self.bodies[i];
        // The body's bounding sphere as a point-like link: the obstacle's own cheap bound (exact
        // for spheres and half-spaces, the slab separation for a box: a table under an arm is
        // culled although its bounding sphere holds the arm).
        let c = frame * body.center;
        obstacle.clearance_lower_bound(&c, &c, body.radius * (1.0 + BOUND_SLACK) + BOUND_SLACK)
    }

    /// A lower bound (m) of the clearance between bodies `i` and `j`, from their bounding spheres.
    pub(crate) fn body_bound(&self, i: usize, fi: &Isometry3<Real>, j: usize, fj: &Isometry3<Real>) -> Real {
        let (a, b) = (&self.bodies[i], &self.bodies[j]);
        ((fi * a.center) - (fj * b.center)).norm() - (a.radius + b.radius) * (1.0 + BOUND_SLACK) - BOUND_SLACK
    }

    /// Body `i` (placed by `frame`) against obstacle `o`: the smallest clearance over its shapes.
    /// NaN when a query fails (an invalid obstacle): counted as violated, never as held.
    pub(crate) fn obstacle_proximity(
        &self,
        i: usize,
        frame: &Isometry3<Real>,
        o: usize,
        obstacle: &Obstacle,
    ) -> BodyProximity {
        let Some(geometry) = self.obstacles.get(o).and_then(Option::as_ref) else {
            return BodyProximity { clearance: Real::NAN, ..BodyProximity::NONE };
        };
        let mut best = BodyProximity::NONE;
        for part in &self.bodies[i].parts {
            // Nothing to beat yet for the first shape (the pair's own bound came first).
            if best.clearance.is_finite() {
                let c = frame * part.center;
                let bound = obstacle.clearance_lower_bound(&c, &c, part.radius * (1.0 + BOUND_SLACK) + BOUND_SLACK);
                if bound >= best.clearance {
                    continue;
                }
            }
            let found = match part.axis {
                Some((a, b, r)) => {
                    let p = obstacle.proximity(&(frame * a), &(frame * b), r);
                    Ok(crate::collision::ShapePairProximity {
                        clearance: p.clearance,
                        point_a: p.point,
                        point_b: p.point - p.normal * (p.clearance + r),
                        normal: p.normal,
                    })
                }
                None => body_obstacle_proximity(frame, &part.shape, obstacle, geometry),
            };
            match found {
                Ok(p) if p.clearance < best.clearance || p.clearance.is_nan() => {
                    best = BodyProximity {
                        clearance: p.clearance,
                        point_a: p.point_a,
                        point_b: p.point_b,
                        normal: p.normal,
                    };
                    if p.clearance.is_nan() {
                        return best;
                    }
                }
                Ok(_) => {}
                Err(_) => return BodyProximity { clearance: Real::NAN, ..BodyProximity::NONE },
            }
        }
        best
    }

    /// Bodies `i` and `j` (placed by `fi`, `fj`): the smallest clearance over their shape pairs,
    /// the normal pointing from `j` towards `i`.
    pub(crate) fn body_proximity(
        &self,
        i: usize,
        fi: &Isometry3<Real>,
        j: usize,
        fj: &Isometry3<Real>,
    ) -> BodyProximity {
        let mut best = BodyProximity::NONE;
        for a in &self.bodies[i].parts {
            let ca = fi * a.center;
            for b in &self.bodies[j].parts {
                if best.clearance.is_finite() {
                    let bound = (ca - fj * b.center).norm() - (a.radius + b.radius) * (1.0 + BOUND_SLACK) - BOUND_SLACK;
                    if bound >= best.clearance {
                        continue;
                    }
                }
                let found = match (a.axis, b.axis) {
                    (Some((a0, a1, ra)), Some((b0, b1, rb))) => {
                        let p = capsule_capsule(&(fi * a0), &(fi * a1), ra, &(fj * b0), &(fj * b1), rb);
                        Ok(crate::collision::ShapePairProximity {
                            clearance: p.clearance,
                            point_a: p.point_a,
                            point_b: p.point_b,
                            normal: p.normal,
                        })
                    }
                    _ => shape_proximity(fi, &a.shape, fj, &b.shape),
                };
                match found {
                    Ok(p) if p.clearance < best.clearance || p.clearance.is_nan() => {
                        best = BodyProximity {
                            clearance: p.clearance,
                            point_a: p.point_a,
                            point_b: p.point_b,
                            normal: p.normal,
                        };
                    }
                    Ok(_) => {}
                    Err(_) => return BodyProximity { clearance: Real::NAN, ..BodyProximity::NONE },
                }
            }
        }
        best
    }

    /// The exact clearance of `pair` at the joint frames of `kin` (no culling).
    pub(crate) fn pair_clearance(&self, kin: &KinematicsData, pair: &Pair, obstacles: &[Obstacle]) -> Real {
        match *pair {
            Pair::LinkObstacle { link, obstacle } => {
                let frame = self.bodies[link].frame(kin);
                self.obstacle_proximity(link, &frame, obstacle, &obstacles[obstacle]).clearance
            }
            Pair::LinkLink { a, b } => {
                let (fa, fb) = (self.bodies[a].frame(kin), self.bodies[b].frame(kin));
                self.body_proximity(a, &fa, b, &fb).clearance
            }
        }
    }

    /// The index of the body of link `name`.
    fn index_of(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.link == name)
    }

    /// The self-collision pairs of the bodies under `rule`, and the excluded ones with the
    /// reason: the robot's own exclusions (adjacent links, the SRDF's), `rule.ignore`, pairs of
    /// two fixed bodies (nothing moves them apart) and pairs that overlap at every sampled
    /// configuration.
    pub(crate) fn link_link_pairs(
        &self,
        robot: &Robot,
        rule: &SelfCollision,
        obstacle_names: &[&str],
    ) -> Result<LinkPairs, ModelError> {
        let unknown = |name: &str| ModelError::UnknownSegment {
            name: name.to_string(),
            available: self.bodies.iter().map(|b| b.link.clone()).collect::<Vec<_>>().join(", "),
        };
        let mut ignored = Vec::new();
        for (a, b) in &rule.ignore {
            // A (link, obstacle) pair is the link-obstacle rule's, checked there.
            if obstacle_names.contains(&a.as_str()) || obstacle_names.contains(&b.as_str()) {
                continue;
            }
            let (i, j) = (self.index_of(a).ok_or_else(|| unknown(a))?, self.index_of(b).ok_or_else(|| unknown(b))?);
            ignored.push((i.min(j), i.max(j)));
        }
        let robot_excluded = |i: usize, j: usize| {
            let (a, b) = (&self.bodies[i].link, &self.bodies[j].link);
            robot.excluded_pairs().iter().find(|e| (&e.a == a && &e.b == b) || (&e.a == b && &e.b == a)).map(
                |e| match e.reason {
                    ExclusionReason::Adjacent => Exclusion::Adjacent,
                    ExclusionReason::Srdf(_) => Exclusion::Disabled,
                },
            )
        };
        let samples = super::pairs::sample_configurations(robot);
        let mut data = KinematicsData::new(robot);
        let mut frames = vec![Isometry3::identity(); self.bodies.len()];
        let mut candidates = Vec::new();
        let mut excluded = Vec::new();
        for i in 0..self.bodies.len() {
            for j in i + 1..self.bodies.len() {
                let pair = Pair::LinkLink { a: i, b: j };
                let fixed = self.bodies[i].carried_by == 0 && self.bodies[j].carried_by == 0;
                if self.bodies[i].parts.is_empty() || self.bodies[j].parts.is_empty() {
                    continue;
                } else if let Some(reason) = robot_excluded(i, j) {
                    excluded.push((pair, reason));
                } else if ignored.contains(&(i, j)) {
                    excluded.push((pair, Exclusion::Ignored));
                } else if fixed {
                    excluded.push((pair, Exclusion::NeverApart));
                } else {
                    candidates.push((i, j));
                }
            }
        }
        // Overlap at every sample, not the margin, decides (as for segments).
        let mut apart = vec![false; candidates.len()];
        for q in samples.iter().take(SELF_COLLISION_SAMPLES) {
            if apart.iter().all(|&a| a) {
                break;
            }
            forward_kinematics(robot, &mut data, q);
            self.place(&data, &mut frames);
            for (k, &(i, j)) in candidates.iter().enumerate() {
                if !apart[k] {
                    let p = self.body_bound(i, &frames[i], j, &frames[j]);
                    apart[k] = p >= 0.0 || self.body_proximity(i, &frames[i], j, &frames[j]).clearance >= 0.0;
                }
            }
        }
        let mut active = Vec::new();
        for (k, &(a, b)) in candidates.iter().enumerate() {
            if apart[k] {
                active.push(Pair::LinkLink { a, b });
            } else {
                excluded.push((Pair::LinkLink { a, b }, Exclusion::NeverApart));
            }
        }
        Ok((active, excluded))
    }
}
