//! Exact closest points on a triangle mesh (polygons split into fans):
//! the point-to-triangle routine and a bounding-volume hierarchy over a
//! mesh's triangles, for `compare`'s distances.
//!
//! The tree is compact — a triangle is three vertex indices into the mesh
//! and its face (16 B); an inner node holds its two children's boxes (`f32`,
//! rounded outwards) and references in one 64-byte cache line, one node per
//! 2–4 triangles: about 40 B per triangle in all — and built in parallel:
//! with median splits the shape of the tree depends only on the triangle
//! count, so every subtree knows its node range before it is built and the
//! halves are built on their own threads into disjoint slices (the result
//! is the same on any number of threads). The splits sort triangles by
//! centroids kept inline, and the boxes are filled in bottom-up afterwards,
//! so the build reads the mesh's positions once — and a tree can be refitted
//! to moved vertices of the same faces in linear time, splits kept. A query can start from a hint (a
//! known nearby triangle's distance, e.g. the faces around the matching
//! vertex of the truth), which prunes most of the tree at once; the stack
//! is a fixed array, so a query allocates nothing.

use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
/// Detection §5.1.5): by Voronoi regions, no division by a zero area.
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + v * ab;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + w * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + w * (c - b);
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        // Degenerate triangle: the closest of its three edges.
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(s, t)| closest_point_on_segment(p, s, t))
            .min_by(|x, y| {
                (*x - p)
                    .length_squared()
                    .total_cmp(&(*y - p).length_squared())
            })
            .unwrap_or(a);
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

fn closest_point_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 == 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
}

/// Triangles per leaf (at most).
const LEAF: usize = 4;
/// Deepest possible stack of a query: the tree of 2³² triangles has depth
/// 31, and a node pushes at most two entries.
const STACK: usize = 66;
/// Centroids sampled to choose a large range's split axis.
const AXIS_SAMPLE: usize = 4096;
/// Below this many triangles a subtree is built on the current thread.
const PARALLEL_BUILD: usize = 1 << 14;

/// A mesh triangle: three vertex indices and the face it comes from.
#[derive(Debug, Clone, Copy)]
struct Triangle {
    corners: [u32; 3],
    face: u32,
}

/// A box of `f32` coordinates, rounded outwards from the `f64` geometry
/// it contains.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Bounds {
    lo: [f32; 3],
    hi: [f32; 3],
}

/// A subtree: a leaf (`count` triangles from `index`) or, when `count`
/// is 0, the inner node `index`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Child {
    index: u32,
    count: u32,
}

/// An inner node: its two children and their boxes, side by side in one
/// cache line, so a query decides which children to enter without
/// loading them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(64))]
struct Node {
    bounds: [Bounds; 2],
    children: [Child; 2],
}

/// A bounding-volume hierarchy over a mesh's triangles for closest-point
/// queries.
pub struct TriangleTree<'a> {
    positions: &'a [DVec3],
    /// The faces (their vertex indices; `positions` may be another mesh's
    /// with the same faces, after [`TriangleTree::refit`]), for the normal
    /// of a degenerate triangle.
    faces: &'a Mesh,
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
    root: Option<(Bounds, Child)>,
}

/// The closest point a query found: the point, the normal of its triangle
/// (the face's own normal for a degenerate triangle) and the squared
/// distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The closest point of the surface.
    pub point: DVec3,
    /// The normal of the triangle it lies on.
    pub normal: DVec3,
    /// Its squared distance to the query.
    pub distance_squared: f64,
}

/// Inner nodes of the tree over `n` triangles (median splits: depends on
/// n only).
fn inner_node_count(n: usize) -> usize {
    if n <= LEAF {
        0
    } else {
        1 + inner_node_count(n / 2) + inner_node_count(n - n / 2)
    }
}

/// Squared distance from `p` to box `b` (0 inside).
#[inline]
fn box_distance(b: &Bounds, p: DVec3) -> f64 {
    let lo = DVec3::new(b.lo[0] as f64, b.lo[1] as f64, b.lo[2] as f64);
    let hi = DVec3::new(b.hi[0] as f64, b.hi[1] as f64, b.hi[2] as f64);
    (lo - p).max(DVec3::ZERO).max(p - hi).length_squared()
}

impl<'a> TriangleTree<'a> {
    /// Builds the tree over `mesh`'s triangles.
    pub fn new(mesh: &'a Mesh) -> Self {
        let positions = mesh.positions();
        // Triangle i: face i of a triangle mesh, else the fans' list.
        let triangle_mesh = mesh.is_triangle_mesh();
        let mut fans = Vec::new();
        if !triangle_mesh {
            for (f, face) in mesh.faces().enumerate() {
                for k in 1..face.len().saturating_sub(1) {
                    fans.push(Triangle {
                        corners: [face[0], face[k], face[k + 1]],
                        face: f as u32,
                    });
                }
            }
        }
        let count = if triangle_mesh {
            mesh.face_count()
        } else {
            fans.len()
        };
        let triangle = |i: u32| match triangle_mesh {
            true => {
                let f = mesh.face(i as usize);
                Triangle {
                    corners: [f[0], f[1], f[2]],
                    face: i,
                }
            }
            false => fans[i as usize],
        };
        // Each triangle's centroid (in f32: only the split order uses it)
        // and index, so the splits move 16-byte items through contiguous
        // memory; the triangles are put in the tree's order at the end.
        let mut items: Vec<Item> = (0..count as u32)
            .into_par_iter()
            .map(|i| {
                let t = triangle(i);
                let c = t
                    .corners
                    .map(|v| positions[v as usize])
                    .iter()
                    .sum::<DVec3>()
                    / 3.0;
                Item {
                    centre: [c.x as f32, c.y as f32, c.z as f32],
                    triangle: i,
                }
            })
            .collect();
        order(&mut items);
        let triangles: Vec<Triangle> = items.par_iter().map(|i| triangle(i.triangle)).collect();
        drop(items);
        let mut nodes = vec![Node::default(); inner_node_count(triangles.len())];
        let root =
            (!triangles.is_empty()).then(|| fill_boxes(positions, &triangles, 0, &mut nodes, 0));
        Self {
            positions,
            faces: mesh,
            triangles,
            nodes,
            root,
        }
    }

    /// The same tree over new positions of the same vertices (a mesh with
    /// the same faces whose vertices moved, as a filter's result moves the
    /// input's): the splits are kept and every box is recomputed, in
    /// linear time, so the queries stay exact.
    ///
    /// # Panics
    /// If `positions` has fewer vertices than the triangles index.
    pub fn refit<'b>(self, positions: &'b [DVec3]) -> TriangleTree<'b>
    where
        'a: 'b,
    {
        let mut nodes = self.nodes;
        let root = (!self.triangles.is_empty())
            .then(|| fill_boxes(positions, &self.triangles, 0, &mut nodes, 0));
        TriangleTree {
            positions,
            faces: self.faces,
            triangles: self.triangles,
            nodes,
            root,
        }
    }

    /// Bytes the tree takes (triangles and nodes).
    pub fn bytes(&self) -> usize {
        self.triangles.len() * std::mem::size_of::<Triangle>()
            + self.nodes.len() * std::mem::size_of::<Node>()
    }

    fn corners(&self, t: &Triangle) -> [DVec3; 3] {
        t.corners.map(|i| self.positions[i as usize])
    }

    /// The closest point of the surface to `p`; `hint`, when given, is a
    /// candidate already known (e.g. from the faces around a matching
    /// vertex), whose distance prunes the search from the start. `None`
    /// for an empty tree with no hint.
    pub fn closest(&self, p: DVec3, hint: Option<Closest>) -> Option<Closest> {
        self.closest_beyond(p, hint, &[])
    }

    /// [`TriangleTree::closest`] where the triangles of the faces `tested`
    /// are skipped: `hint` must be at least as close as any point of them
    /// (as [`TriangleTree::closest_on_faces`] of the same faces is), so the
    /// answer is unchanged; the queries of `compare` skip the faces around
    /// the matching vertex, which the tree's nearby leaves hold.
    pub fn closest_beyond(
        &self,
        p: DVec3,
        hint: Option<Closest>,
        tested: &[u32],
    ) -> Option<Closest> {
        let mut best = hint;
        let mut bound = best.map_or(f64::INFINITY, |b| b.distance_squared);
        let Some((root_bounds, root)) = self.root else {
            return best;
        };
        // Each entry: a subtree and the squared distance to its box, which
        // is checked again when it is popped (the bound may have shrunk).
        let mut stack = [(Child::default(), 0.0f64); STACK];
        stack[0] = (root, box_distance(&root_bounds, p));
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let (child, d) = stack[depth];
            if d >= bound {
                continue;
            }
            if child.count > 0 {
                let s = child.index as usize;
                for t in &self.triangles[s..s + child.count as usize] {
                    if tested.contains(&t.face) {
                        continue;
                    }
                    if let Some(c) = self.candidate(t, p, bound) {
                        bound = c.distance_squared;
                        best = Some(c);
                    }
                }
            } else {
                let node = &self.nodes[child.index as usize];
                let (d0, d1) = (
                    box_distance(&node.bounds[0], p),
                    box_distance(&node.bounds[1], p),
                );
                // The nearer child is visited first (pushed last).
                let (near, far) = if d0 <= d1 {
                    ((node.children[0], d0), (node.children[1], d1))
                } else {
                    ((node.children[1], d1), (node.children[0], d0))
                };
                if far.1 < bound {
                    stack[depth] = far;
                    depth += 1;
                }
                if near.1 < bound {
                    stack[depth] = near;
                    depth += 1;
                }
            }
        }
        best
    }

    /// The closest point on the given faces of `mesh` (the tree's mesh), as
    /// a hint for [`TriangleTree::closest`].
    pub fn closest_on_faces(&self, mesh: &Mesh, faces: &[u32], p: DVec3) -> Option<Closest> {
        let mut best: Option<Closest> = None;
        for &f in faces {
            let face = mesh.face(f as usize);
            for k in 1..face.len().saturating_sub(1) {
                let t = Triangle {
                    corners: [face[0], face[k], face[k + 1]],
                    face: f,
                };
                let bound = best.map_or(f64::INFINITY, |b| b.distance_squared);
                if let Some(c) = self.candidate(&t, p, bound) {
                    best = Some(c);
                }
            }
        }
        best
    }

    /// The closest point of triangle `t` to `p`, if nearer than `bound`
    /// (squared), with the triangle's normal (the face's own for a
    /// degenerate triangle).
    #[inline]
    fn candidate(&self, t: &Triangle, p: DVec3, bound: f64) -> Option<Closest> {
        let [a, b, c] = self.corners(t);
        // The triangle's box first: a lower bound of its distance, for a
        // fraction of the closest point's cost.
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        if (lo - p).max(DVec3::ZERO).max(p - hi).length_squared() >= bound {
            return None;
        }
        let q = closest_point_on_triangle(p, a, b, c);
        let d2 = (q - p).length_squared();
        if d2 >= bound {
            return None;
        }
        let n = (b - a).cross(c - a);
        let normal = if n.length_squared() > 0.0 {
            n.normalize()
        } else {
            // Rare: the face's own normal (Newell's, over its polygon).
            crate::mesh::geometry::face_normal(self.positions, self.faces.face(t.face as usize))
        };
        Some(Closest {
            point: q,
            normal,
            distance_squared: d2,
        })
    }
}

/// A triangle while the tree is built, with its centroid inline.
#[derive(Debug, Clone, Copy)]
struct Item {
    centre: [f32; 3],
    triangle: u32,
}

/// The next representable `f32` above (`up`) or below `y` (finite `y`;
/// `f32::next_up` needs a newer Rust than the crate's minimum).
fn next_f32(y: f32, up: bool) -> f32 {
    if y == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let bits = y.to_bits();
    // Away from zero: one more in magnitude; towards zero: one less.
    let away = (y > 0.0) == up;
    f32::from_bits(if away { bits + 1 } else { bits - 1 })
}

/// The box of `f32` coordinates containing the `f64` box `lo..hi`.
fn round_outwards(lo: DVec3, hi: DVec3) -> Bounds {
    let down = |x: f64| {
        let y = x as f32;
        if y as f64 > x {
            next_f32(y, false)
        } else {
            y
        }
    };
    let up = |x: f64| {
        let y = x as f32;
        if (y as f64) < x {
            next_f32(y, true)
        } else {
            y
        }
    };
    Bounds {
        lo: [down(lo.x), down(lo.y), down(lo.z)],
        hi: [up(hi.x), up(hi.y), up(hi.z)],
    }
}

/// The smallest box containing `a` and `b`.
fn union(a: &Bounds, b: &Bounds) -> Bounds {
    Bounds {
        lo: [0, 1, 2].map(|k| a.lo[k].min(b.lo[k])),
        hi: [0, 1, 2].map(|k| a.hi[k].max(b.hi[k])),
    }
}

/// Puts `items` in the tree's order: the median of the centroids along the
/// longest axis of their box splits each range into its two halves, down
/// to ranges of at most [`LEAF`] (the halves on their own threads).
fn order(items: &mut [Item]) {
    let n = items.len();
    if n <= LEAF {
        return;
    }
    // The split axis from the centroids' extent; on a large range, from a
    // sample of them (any axis gives a correct tree, and a sample of 4096
    // spread over the range picks the same longest axis but for near-ties,
    // for a fraction of a pass over the items).
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for item in items.iter().step_by((n / AXIS_SAMPLE).max(1)) {
        for k in 0..3 {
            lo[k] = lo[k].min(item.centre[k]);
            hi[k] = hi[k].max(item.centre[k]);
        }
    }
    let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    let mid = n / 2;
    items.select_nth_unstable_by(mid, |a, b| {
        a.centre[axis]
            .total_cmp(&b.centre[axis])
            .then(a.triangle.cmp(&b.triangle))
    });
    let (left, right) = items.split_at_mut(mid);
    if n >= PARALLEL_BUILD {
        rayon::join(|| order(left), || order(right));
    } else {
        order(left);
        order(right);
    }
}

/// Fills in the boxes of the subtree over `triangles` (in the tree's
/// order; the slice of the whole array that starts at index `offset`)
/// into `nodes` (exactly its inner-node range, its root first; `base` is
/// that root's index in the whole tree), bottom-up, leaves from their
/// corners; returns the subtree's box and reference. The shape is that of
/// [`order`]: each range splits at its middle.
fn fill_boxes(
    positions: &[DVec3],
    triangles: &[Triangle],
    offset: usize,
    nodes: &mut [Node],
    base: usize,
) -> (Bounds, Child) {
    let n = triangles.len();
    if n <= LEAF {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for t in triangles {
            for &i in &t.corners {
                let q = positions[i as usize];
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
        let leaf = Child {
            index: offset as u32,
            count: n as u32,
        };
        return (round_outwards(lo, hi), leaf);
    }
    let mid = n / 2;
    let left_nodes = inner_node_count(mid);
    let (left_tris, right_tris) = triangles.split_at(mid);
    let (this, rest) = nodes.split_at_mut(1);
    let (left, right) = rest.split_at_mut(left_nodes);
    let right_base = base + 1 + left_nodes;
    let mut fill_left = || fill_boxes(positions, left_tris, offset, left, base + 1);
    let mut fill_right = || fill_boxes(positions, right_tris, offset + mid, right, right_base);
    let ((lb, lc), (rb, rc)) = if n >= PARALLEL_BUILD {
        rayon::join(fill_left, fill_right)
    } else {
        (fill_left(), fill_right())
    };
    this[0] = Node {
        bounds: [lb, rb],
        children: [lc, rc],
    };
    (
        union(&lb, &rb),
        Child {
            index: base as u32,
            count: 0,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let q = closest_point_on_triangle(DVec3::new(0.2, 0.2, 5.0), a, b, c);
        assert!((q - DVec3::new(0.2, 0.2, 0.0)).length() < 1e-15);
        assert_eq!(
            closest_point_on_triangle(DVec3::new(-1.0, -1.0, 0.0), a, b, c),
            a
        );
        assert_eq!(
            closest_point_on_triangle(DVec3::new(2.0, -0.5, 1.0), a, b, c),
            b
        );
        assert_eq!(
            closest_point_on_triangle(DVec3::new(0.5, -3.0, 0.0), a, b, c),
            DVec3::new(0.5, 0.0, 0.0)
        );
        let q = closest_point_on_triangle(DVec3::new(1.0, 1.0, 0.0), a, b, c);
        assert!((q - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-15);
        // Degenerate triangle: a segment.
        let q = closest_point_on_triangle(DVec3::new(0.5, 1.0, 0.0), a, b, b);
        assert!((q - DVec3::new(0.5, 0.0, 0.0)).length() < 1e-15);
    }

    #[test]
    fn tree_matches_brute_force_with_and_without_hints() {
        let mesh = shapes::torus(24, 12);
        let tree = TriangleTree::new(&mesh);
        assert_eq!(tree.nodes.len(), inner_node_count(tree.triangles.len()));
        for k in 0..200 {
            let t = k as f64 * 0.137;
            let p = DVec3::new(3.0 * t.cos(), 2.5 * (1.7 * t).sin(), (0.9 * t).cos());
            let brute = mesh
                .faces()
                .map(|f| {
                    let q = closest_point_on_triangle(
                        p,
                        mesh.positions()[f[0] as usize],
                        mesh.positions()[f[1] as usize],
                        mesh.positions()[f[2] as usize],
                    );
                    (q - p).length()
                })
                .fold(f64::INFINITY, f64::min);
            let c = tree.closest(p, None).unwrap();
            assert!(
                (c.distance_squared.sqrt() - brute).abs() < 1e-12,
                "query {k}"
            );
            assert!(((c.point - p).length() - brute).abs() < 1e-12);
            // A hint (any face) changes nothing but the work.
            let hint = tree.closest_on_faces(&mesh, &[(k % mesh.face_count()) as u32], p);
            let d = tree.closest(p, hint).unwrap();
            assert!(
                (d.distance_squared.sqrt() - brute).abs() < 1e-12,
                "hinted query {k}"
            );
            // Skipping the hint's own faces changes nothing either.
            let around = [
                (k % mesh.face_count()) as u32,
                ((7 * k + 3) % mesh.face_count()) as u32,
            ];
            let hint = tree.closest_on_faces(&mesh, &around, p);
            let e = tree.closest_beyond(p, hint, &around).unwrap();
            assert!(
                (e.distance_squared.sqrt() - brute).abs() < 1e-12,
                "query {k} beyond"
            );
        }
    }

    #[test]
    fn a_refitted_tree_answers_like_a_new_one() {
        let mesh = shapes::torus(40, 20);
        let moved = mesh
            .with_positions(
                mesh.positions()
                    .iter()
                    .enumerate()
                    .map(|(i, p)| *p * (1.0 + 0.2 * (i as f64 * 0.37).sin()))
                    .collect(),
            )
            .unwrap();
        let fresh = TriangleTree::new(&moved);
        let refitted = TriangleTree::new(&mesh).refit(moved.positions());
        for k in 0..300 {
            let t = k as f64 * 0.173;
            let p = DVec3::new(3.0 * t.cos(), 2.5 * (1.3 * t).sin(), (0.7 * t).cos());
            let (a, b) = (
                fresh.closest(p, None).unwrap(),
                refitted.closest(p, None).unwrap(),
            );
            // Equal up to which of two triangles meeting at the closest
            // point reported it.
            assert!(
                (a.distance_squared - b.distance_squared).abs() < 1e-12,
                "query {k}"
            );
        }
    }

    #[test]
    fn boxes_round_outwards() {
        for y in [1.0f32, -1.0, 0.0, 3.5e-20, -7.25e10] {
            assert!(next_f32(y, true) > y && next_f32(y, false) < y, "{y}");
            assert_eq!(next_f32(next_f32(y, true), false), y);
        }
    }

    #[test]
    fn the_tree_is_the_same_on_any_number_of_threads() {
        let mesh = shapes::torus(160, 80); // 25,600 triangles: built in parallel
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let a = one.install(|| TriangleTree::new(&mesh));
        let b = three.install(|| TriangleTree::new(&mesh));
        assert!(a.nodes == b.nodes && a.root == b.root);
        assert!(a
            .triangles
            .iter()
            .zip(&b.triangles)
            .all(|(x, y)| x.corners == y.corners && x.face == y.face));
        assert!(a.bytes() <= 44 * a.triangles.len());
    }
}
