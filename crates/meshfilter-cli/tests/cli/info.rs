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

/// The noise estimate: low on a clean model, near the added σ on a noisy
/// copy (in mean edge lengths), the impulsive fraction in percent.
#[test]
fn info_estimates_the_noise() {
    let dir = tempfile::tempdir().unwrap();
    let clean = meshfilter_testkit::mesh_path("models/lilium.obj");
    let noise = |sigma: &str, extra: &[&str]| -> serde_json::Value {
        let out = dir.path().join(format!("n{sigma}{}.ply", extra.len()));
        let mut args = vec![
            "noise",
            clean.to_str().unwrap(),
            "--sigma",
            sigma,
            "--seed",
            "3",
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", out.to_str().unwrap()]);
        run_ok(&args);
        let info: serde_json::Value =
            serde_json::from_str(&run_ok(&["info", "--json", out.to_str().unwrap()])).unwrap();
        info["noise"].clone()
    };
    let gaussian = noise("0.3", &[]);
    let sigma = gaussian["sigma_mean_edges"].as_f64().unwrap();
    assert!((0.24..0.36).contains(&sigma), "{gaussian}");
    assert!(gaussian["impulsive_percent"].is_null(), "{gaussian}");
    let impulsive = noise("0.3", &["--impulsive", "0.2"]);
    let percent = impulsive["impulsive_percent"].as_f64().unwrap();
    assert!((12.0..28.0).contains(&percent), "{impulsive}");
    let text = run_ok(&["info", clean.to_str().unwrap()]);
    let line = text
        .lines()
        .find(|l| l.starts_with("noise (estimated)"))
        .unwrap();
    assert!(
        line.contains("mean edge lengths along the normal"),
        "{line}"
    );
}

/// `denoise --plan` carries the same estimate as `info`, and `denoise -v`
/// says it.
#[test]
fn the_plan_and_the_verbose_summary_carry_the_noise() {
    let p = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let p = p.to_str().unwrap();
    let info: serde_json::Value = serde_json::from_str(&run_ok(&["info", "--json", p])).unwrap();
    let plan: serde_json::Value = serde_json::from_str(&run_ok(&["denoise", p, "--plan"])).unwrap();
    assert_eq!(
        plan["noise"], info["noise"],
        "one estimate, one set of names"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.obj");
    let o = meshfilter(&["denoise", p, "-o", out.to_str().unwrap(), "-v"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(all.contains("noise (estimated): "), "{all}");
}
