//! Test helpers shared by meshfilter's crates: the one way to find and load
//! the real test meshes.
//!
//! The meshes live in the repository, in `tests/data/meshes` (with a
//! provenance and licence table in its README), so a fresh clone tests with
//! nothing beside it. Every test that needs them goes through
//! [`test_meshes`], which fails with a clear message when the folder is
//! missing: a silently skipped test proves nothing.

use meshfilter::Mesh;
use std::path::{Path, PathBuf};

/// The folder of test meshes, `tests/data/meshes` in the repository.
///
/// # Panics
/// When the folder does not exist (a damaged checkout).
pub fn test_meshes() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/meshes");
    if !dir.join("models").is_dir() {
        panic!(
            "the test meshes were not found at {} (expected a folder with models/ and \
             denoising/, carried by the repository)",
            dir.display()
        );
    }
    dir.canonicalize().unwrap_or(dir)
}

/// Path of a test mesh, e.g. `mesh_path("models/cow.obj")`.
pub fn mesh_path(rel: &str) -> PathBuf {
    let p = test_meshes().join(rel);
    assert!(p.is_file(), "test mesh {} is missing", p.display());
    p
}

/// Loads a test mesh.
pub fn load(rel: &str) -> Mesh {
    let p = mesh_path(rel);
    meshfilter_io::read_mesh(&p, None)
        .unwrap_or_else(|e| panic!("{e}"))
        .mesh
}

/// Every mesh file under the test mesh folder, as paths relative to it, sorted.
pub fn all_meshes() -> Vec<String> {
    let root = test_meshes();
    let mut out = Vec::new();
    for sub in ["models", "denoising"] {
        collect(&root, &root.join(sub), &mut out);
    }
    out.sort();
    assert!(!out.is_empty(), "no meshes under {}", root.display());
    out
}

/// The meshes of `models/`, relative paths, sorted.
pub fn models() -> Vec<String> {
    all_meshes()
        .into_iter()
        .filter(|p| p.starts_with("models/"))
        .collect()
}

/// The `(noisy, original)` pairs of `denoising/`, relative paths, sorted.
pub fn denoising_pairs() -> Vec<(String, String)> {
    let root = test_meshes().join("denoising");
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    dirs.into_iter()
        .map(|d| {
            (
                format!("denoising/{d}/Noisy.obj"),
                format!("denoising/{d}/Original.obj"),
            )
        })
        .collect()
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(root, &p, out);
        } else if meshfilter_io::Format::from_path(&p).is_some() {
            out.push(p.strip_prefix(root).unwrap().to_string_lossy().into_owned());
        }
    }
}

/// The oracle for malformed input, shared by the fuzz targets (`fuzz/`)
/// and the in-CI mutation test: reads `bytes` as `format` and, when the
/// reader accepts them, checks what a caller relies on: finite positions,
/// a topology that builds and whose analyses run, and a result that
/// writes and reads back to the same mesh. A reader that panics, or
/// accepts what breaks these, fails the check (by panicking).
pub fn check_reader(bytes: &[u8], format: meshfilter_io::Format) {
    if let Ok(file) = meshfilter_io::parse_mesh(bytes, format) {
        check_mesh(&file.mesh);
        let options = meshfilter_io::WriteOptions::default().with_format(format);
        if let Ok(out) = meshfilter_io::serialize_mesh(&file.mesh, format, &options) {
            let back = meshfilter_io::parse_mesh(&out, format)
                .unwrap_or_else(|e| panic!("a written {format:?} file does not read back: {e}"));
            // STL stores triangles only: vertices no face uses are not
            // written, so only OBJ, PLY and OFF keep the vertex count.
            // glTF stores triangles (polygons become fans) and 32-bit
            // positions, welded when equal: counts may change.
            use meshfilter_io::Format::{Glb, Gltf, Stl};
            if !matches!(format, Stl | Gltf | Glb) {
                assert_eq!(
                    back.mesh.vertex_count(),
                    file.mesh.vertex_count(),
                    "vertex count changed in a {format:?} round trip"
                );
            }
            if !matches!(format, Gltf | Glb) {
                assert_eq!(back.mesh.face_count(), file.mesh.face_count());
            }
        }
    }
}

/// Checks a valid mesh the way every filter uses it: finite coordinates,
/// the topology and its analyses (stars, edges, dual graph, loops,
/// components, manifoldness) built without a panic and consistent.
pub fn check_mesh(mesh: &Mesh) {
    assert!(
        mesh.positions().iter().all(|p| p.is_finite()),
        "a mesh was accepted with a non-finite coordinate"
    );
    let t = meshfilter::Topology::new(mesh);
    let stars = t.stars();
    for v in 0..mesh.vertex_count() {
        assert!(
            stars.row(v).windows(2).all(|w| w[0] < w[1]),
            "star {v} not sorted and unique"
        );
    }
    let (b, r, s) = t.edge_kind_counts();
    assert_eq!(b + r + s, t.edges().len());
    let _ = (t.dual_graph(), t.boundary_loops(), t.component_count());
    let _ = (t.non_manifold_vertices(), t.inconsistently_oriented_edges());
    let normals = meshfilter::mesh::geometry::face_normals(mesh);
    assert!(
        normals.iter().all(|n| n.is_finite()),
        "a non-finite face normal"
    );
}
