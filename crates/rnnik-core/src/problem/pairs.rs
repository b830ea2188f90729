//! The clearance constraints as an explicit list of named pairs.

/// One clearance constraint `clearance(q) >= margin`: which two bodies it keeps apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Pair {
    /// Link segment `link` (index into the robot's segments) against obstacle `obstacle`.
    LinkObstacle {
        /// The link segment.
        link: usize,
        /// The obstacle.
        obstacle: usize,
    },
}

/// The pairs of every link segment against every obstacle, link-major: for each link, every
/// obstacle in order.
pub(crate) fn link_obstacle_pairs(links: usize, obstacles: usize) -> Vec<Pair> {
    (0..links).flat_map(|link| (0..obstacles).map(move |obstacle| Pair::LinkObstacle { link, obstacle })).collect()
}
