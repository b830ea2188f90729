//! The shells of a closed mesh: its faces split into edge-connected closed surfaces, each with
//! the sign of the volume it encloses (outward, or a cavity wound inward).
//!
//! A CAD assembly exported as one file is several closed shells that may overlap (a post through
//! a block). Each shell alone is a closed, consistently oriented surface, so on its own the side
//! of its nearest face tells inside from outside; for the whole mesh the nearest face does not
//! (a point inside the block but nearest the post's buried face is outside the post). The shells
//! let the winding number be summed shell by shell instead.

use std::collections::HashMap;

use nalgebra::Point3;

use crate::math::Real;

/// One shell: its faces (reindexed into its own vertices) and its orientation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Shell {
    /// The shell's vertices (m, shape frame).
    pub vertices: Vec<Point3<Real>>,
    /// Its faces, indices into `vertices`, wound so that their normals point out of the volume
    /// the shell encloses (a cavity's faces turned around).
    pub faces: Vec<[u32; 3]>,
    /// What a point enclosed by the shell adds to the winding number: +1 for a shell wound
    /// outward, -1 for one wound inward (a cavity), 0 for one enclosing no volume.
    pub winding: i32,
}

/// The shells of a mesh whose every edge is run once in each direction (vertices at equal
/// coordinates are one vertex, as the closedness check has it): faces that share an edge are in
/// the same shell. One shell for a single connected surface.
pub(crate) fn shells(vertices: &[Point3<Real>], faces: &[[u32; 3]]) -> Vec<Shell> {
    let ids = merged_vertex_ids(vertices);
    let merged: Vec<[u32; 3]> = faces.iter().map(|f| f.map(|v| ids[v as usize])).collect();
    let mut edge_face: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * faces.len());
    for (i, f) in merged.iter().enumerate() {
        for k in 0..3 {
            edge_face.insert((f[k], f[(k + 1) % 3]), i);
        }
    }
    let mut parent: Vec<usize> = (0..faces.len()).collect();
    for (i, f) in merged.iter().enumerate() {
        for k in 0..3 {
            if let Some(&j) = edge_face.get(&(f[(k + 1) % 3], f[k])) {
                union(&mut parent, i, j);
            }
        }
    }
    let mut shell_of_root: HashMap<usize, usize> = HashMap::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for i in 0..faces.len() {
        let root = find(&mut parent, i);
        let shell = *shell_of_root.entry(root).or_insert_with(|| {
            members.push(Vec::new());
            members.len() - 1
        });
        members[shell].push(i);
    }
    members.iter().map(|faces_of_shell| shell(vertices, &merged, faces_of_shell)).collect()
}

fn shell(vertices: &[Point3<Real>], merged: &[[u32; 3]], members: &[usize]) -> Shell {
    // Divergence theorem: six times the enclosed volume, positive for outward normals. Measured
    // from the shell's first vertex, so that far from the origin it does not cancel to rounding.
    let origin = members.first().map_or_else(Point3::origin, |&i| vertices[merged[i][0] as usize]);
    let volume6: Real = members
        .iter()
        .map(|&i| {
            let [a, b, c] = merged[i].map(|v| vertices[v as usize] - origin);
            a.dot(&b.cross(&c))
        })
        .sum();
    let winding = if volume6 > 0.0 {
        1
    } else if volume6 < 0.0 {
        -1
    } else {
        0
    };
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut shell_vertices = Vec::new();
    let faces = members
        .iter()
        .map(|&i| {
            let f = merged[i].map(|v| {
                *local.entry(v).or_insert_with(|| {
                    shell_vertices.push(vertices[v as usize]);
                    (shell_vertices.len() - 1) as u32
                })
            });
            if winding < 0 { [f[0], f[2], f[1]] } else { f }
        })
        .collect();
    Shell { vertices: shell_vertices, faces, winding }
}

/// Each vertex's id after merging the vertices at equal coordinates (seams of OBJ files,
/// unindexed STL): the first vertex at those coordinates.
fn merged_vertex_ids(vertices: &[Point3<Real>]) -> Vec<u32> {
    let mut canonical: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    vertices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = [p.x, p.y, p.z].map(|v| if v == 0.0 { 0 } else { v.to_bits() });
            *canonical.entry(key).or_insert(i as u32)
        })
        .collect()
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], i: usize, j: usize) {
    let (ri, rj) = (find(parent, i), find(parent, j));
    if ri != rj {
        parent[ri.max(rj)] = ri.min(rj);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 12 outward faces of the axis-aligned box `[lo, hi]`, its 8 vertices appended.
    fn push_box(vertices: &mut Vec<Point3<Real>>, faces: &mut Vec<[u32; 3]>, lo: [Real; 3], hi: [Real; 3]) {
        let o = vertices.len() as u32;
        for k in 0..8 {
            let pick = |axis: usize| if k & (1 << axis) == 0 { lo[axis] } else { hi[axis] };
            vertices.push(Point3::new(pick(0), pick(1), pick(2)));
        }
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        for [p, q, r, s] in quads {
            faces.push([o + p, o + q, o + r]);
            faces.push([o + p, o + r, o + s]);
        }
    }

    #[test]
    fn a_block_with_a_post_and_a_cavity_is_three_shells() {
        let (mut vertices, mut faces) = (Vec::new(), Vec::new());
        push_box(&mut vertices, &mut faces, [-1.0; 3], [1.0; 3]);
        push_box(&mut vertices, &mut faces, [-0.2, -0.2, -2.0], [0.2, 0.2, 2.0]);
        let start = faces.len();
        push_box(&mut vertices, &mut faces, [0.5; 3], [0.8; 3]);
        for f in &mut faces[start..] {
            f.swap(1, 2);
        }
        let found = shells(&vertices, &faces);
        let summary: Vec<(usize, usize, i32)> =
            found.iter().map(|s| (s.vertices.len(), s.faces.len(), s.winding)).collect();
        assert_eq!(summary, vec![(8, 12, 1), (8, 12, 1), (8, 12, -1)]);
        // The cavity's faces are turned outward from the volume it encloses.
        let s = &found[2];
        let volume6: Real = s
            .faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| s.vertices[v as usize].coords);
                a.dot(&b.cross(&c))
            })
            .sum();
        assert!(volume6 > 0.0);
    }

    #[test]
    fn duplicated_seam_vertices_keep_one_shell() {
        let (mut vertices, mut faces) = (Vec::new(), Vec::new());
        push_box(&mut vertices, &mut faces, [0.0; 3], [1.0; 3]);
        // Unindexed, as an STL file has it: three fresh vertices per face.
        let unindexed: Vec<Point3<Real>> = faces.iter().flat_map(|f| f.map(|v| vertices[v as usize])).collect();
        let faces: Vec<[u32; 3]> = (0..faces.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let found = shells(&unindexed, &faces);
        assert_eq!(found.len(), 1);
        assert_eq!((found[0].vertices.len(), found[0].winding), (8, 1));
    }
}
