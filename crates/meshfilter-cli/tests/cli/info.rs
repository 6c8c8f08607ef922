//! `meshfilter info` against independently computed counts.

use crate::common::*;

#[test]
fn info_matches_independent_counts() {
    let golden: serde_json::Value =
        serde_json::from_str(include_str!("../golden/info_counts.json")).unwrap();
    let root = meshfilter_testkit::test_meshes();
    let map = golden.as_object().unwrap();
    assert!(map.len() >= 20);
    for (rel, expected) in map {
        let p = root.join(rel);
        let o = meshfilter(&["info", "--json", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{rel}: {}", stderr(&o));
        let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for key in [
            "vertices",
            "faces",
            "edges",
            "boundary_edges",
            "singular_edges",
            "components",
        ] {
            assert_eq!(got[key], expected[key], "{rel}: {key}");
        }
        for key in [
            "regular_edges",
            "boundary_loops",
            "degenerate_faces",
            "mean_edge_length",
        ] {
            assert!(!got[key].is_null(), "{rel}: missing {key}");
        }
    }
}

/// Folded faces: turned over against their neighbours. None on a clean
/// CAD model, some on its noisy copy (noise turns slivers over).
#[test]
fn info_counts_folded_faces() {
    let count = |rel: &str| {
        let p = meshfilter_testkit::mesh_path(rel);
        let got: serde_json::Value =
            serde_json::from_str(&run_ok(&["info", "--json", p.to_str().unwrap()])).unwrap();
        got["folded_faces"].as_u64().unwrap()
    };
    assert_eq!(count("denoising/Fandisk0.3/Original.obj"), 0);
    assert!(count("denoising/Fandisk0.3/Noisy.obj") > 0);
}
