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
