//! Exact closest points on a triangle mesh (polygons split into fans):
//! the point-to-triangle routine and a bounding-volume hierarchy over a
//! mesh's triangles, for `compare`'s distances.
//!
//! The tree is compact — a triangle is three vertex indices into the mesh
//! and its face (16 B), a node a box of `f32` rounded outwards plus three
//! indices (36 B), about 40 B per triangle in all — and built in parallel:
//! with median splits the shape of the tree depends only on the triangle
//! count, so every subtree knows its node range before it is built and the
//! halves are built on their own threads into disjoint slices (the result
//! is the same on any number of threads). A query can start from a hint (a
//! known nearby triangle's distance, e.g. the faces around the matching
//! vertex of the truth), which prunes most of the tree at once; the stack
//! is a fixed array, so a query allocates nothing.

use crate::mesh::Mesh;
use glam::DVec3;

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
/// Deepest possible stack of a query: the tree of 2³² triangles has depth 31.
const STACK: usize = 64;
/// Below this many triangles a subtree is built on the current thread.
const PARALLEL_BUILD: usize = 1 << 14;

/// A mesh triangle: three vertex indices and the face it comes from.
#[derive(Debug, Clone, Copy)]
struct Triangle {
    corners: [u32; 3],
    face: u32,
}

/// A box (f32, rounded outwards) and either a leaf range of triangles or,
/// for an inner node, its right child (the left one is the next node).
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    lo: [f32; 3],
    hi: [f32; 3],
    start: u32,
    count: u32,
    right: u32,
}

/// A bounding-volume hierarchy over a mesh's triangles for closest-point
/// queries.
pub struct TriangleTree<'a> {
    positions: &'a [DVec3],
    face_normals: &'a [DVec3],
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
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

/// Nodes of the tree over `n` triangles (median splits: depends on n only).
fn node_count(n: usize) -> usize {
    if n <= LEAF {
        1
    } else {
        1 + node_count(n / 2) + node_count(n - n / 2)
    }
}

impl<'a> TriangleTree<'a> {
    /// Builds the tree over `mesh`'s triangles; `face_normals` (one per
    /// face) give the normal of degenerate triangles.
    pub fn new(mesh: &'a Mesh, face_normals: &'a [DVec3]) -> Self {
        let mut triangles = Vec::with_capacity(mesh.face_indices().len());
        for (f, face) in mesh.faces().enumerate() {
            for k in 1..face.len().saturating_sub(1) {
                triangles.push(Triangle {
                    corners: [face[0], face[k], face[k + 1]],
                    face: f as u32,
                });
            }
        }
        let positions = mesh.positions();
        let mut nodes = vec![
            Node::default();
            if triangles.is_empty() {
                0
            } else {
                node_count(triangles.len())
            }
        ];
        if !triangles.is_empty() {
            build(positions, &mut triangles, 0, &mut nodes, 0);
        }
        Self {
            positions,
            face_normals,
            triangles,
            nodes,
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
        let mut best = hint;
        let mut bound = best.map_or(f64::INFINITY, |b| b.distance_squared);
        if self.nodes.is_empty() {
            return best;
        }
        let box_distance = |n: &Node| {
            let lo = DVec3::new(n.lo[0] as f64, n.lo[1] as f64, n.lo[2] as f64);
            let hi = DVec3::new(n.hi[0] as f64, n.hi[1] as f64, n.hi[2] as f64);
            (lo - p).max(DVec3::ZERO).max(p - hi).length_squared()
        };
        let mut stack = [0u32; STACK];
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let id = stack[depth] as usize;
            let node = &self.nodes[id];
            if box_distance(node) >= bound {
                continue;
            }
            if node.count > 0 {
                let s = node.start as usize;
                for t in &self.triangles[s..s + node.count as usize] {
                    if let Some(c) = self.candidate(t, p, bound) {
                        bound = c.distance_squared;
                        best = Some(c);
                    }
                }
            } else {
                let (l, r) = (id + 1, node.right as usize);
                let (dl, dr) = (box_distance(&self.nodes[l]), box_distance(&self.nodes[r]));
                // Visit the nearer child first (pushed last).
                let (first, second) = if dl < dr { (l, r) } else { (r, l) };
                stack[depth] = second as u32;
                stack[depth + 1] = first as u32;
                depth += 2;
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
        let q = closest_point_on_triangle(p, a, b, c);
        let d2 = (q - p).length_squared();
        if d2 >= bound {
            return None;
        }
        let n = (b - a).cross(c - a);
        let normal = if n.length_squared() > 0.0 {
            n.normalize()
        } else {
            self.face_normals[t.face as usize]
        };
        Some(Closest {
            point: q,
            normal,
            distance_squared: d2,
        })
    }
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

/// Builds the subtree over `triangles` (the slice of the whole array that
/// starts at index `offset`) into `nodes` (exactly its node range, the
/// root first; `base` is the root's index in the whole tree).
fn build(
    positions: &[DVec3],
    triangles: &mut [Triangle],
    offset: usize,
    nodes: &mut [Node],
    base: usize,
) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for t in triangles.iter() {
        for &i in &t.corners {
            let q = positions[i as usize];
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    // f32 rounded outwards: the box still contains every triangle.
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
    let n = triangles.len();
    nodes[0] = Node {
        lo: [down(lo.x), down(lo.y), down(lo.z)],
        hi: [up(hi.x), up(hi.y), up(hi.z)],
        start: offset as u32,
        count: n as u32,
        right: 0,
    };
    if n <= LEAF {
        return;
    }
    let ext = hi - lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let key = |t: &Triangle| {
        t.corners
            .iter()
            .map(|&i| positions[i as usize][axis])
            .sum::<f64>()
    };
    let mid = n / 2;
    triangles.select_nth_unstable_by(mid, |a, b| {
        key(a)
            .total_cmp(&key(b))
            .then(a.face.cmp(&b.face))
            .then(a.corners.cmp(&b.corners))
    });
    let left_nodes = node_count(mid);
    nodes[0].count = 0;
    nodes[0].right = (base + 1 + left_nodes) as u32;
    let (left_tris, right_tris) = triangles.split_at_mut(mid);
    let (left, right) = nodes[1..].split_at_mut(left_nodes);
    if n >= PARALLEL_BUILD {
        rayon::join(
            || build(positions, left_tris, offset, left, base + 1),
            || {
                build(
                    positions,
                    right_tris,
                    offset + mid,
                    right,
                    base + 1 + left_nodes,
                )
            },
        );
    } else {
        build(positions, left_tris, offset, left, base + 1);
        build(
            positions,
            right_tris,
            offset + mid,
            right,
            base + 1 + left_nodes,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::face_normals;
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
        let normals = face_normals(&mesh);
        let tree = TriangleTree::new(&mesh, &normals);
        assert_eq!(tree.nodes.len(), node_count(tree.triangles.len()));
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
        let normals = face_normals(&mesh);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let a = one.install(|| TriangleTree::new(&mesh, &normals));
        let b = three.install(|| TriangleTree::new(&mesh, &normals));
        assert!(a.nodes.iter().zip(&b.nodes).all(|(x, y)| x.lo == y.lo
            && x.hi == y.hi
            && x.start == y.start
            && x.count == y.count
            && x.right == y.right));
        assert!(a
            .triangles
            .iter()
            .zip(&b.triangles)
            .all(|(x, y)| x.corners == y.corners && x.face == y.face));
        assert!(a.bytes() <= 44 * a.triangles.len());
    }
}
