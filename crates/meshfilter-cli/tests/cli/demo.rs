//! `meshfilter demo`: the picture, the metrics and the claims of the README.

use crate::common::*;

#[test]
fn demo_writes_picture_and_metrics_and_reproduces_the_claims() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let t = std::time::Instant::now();
    let o = meshfilter(&["demo", "-o", out.to_str().unwrap(), "--panel-size", "200"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(t.elapsed().as_secs() < 60);
    let (w, h, _) = read_png(&out.join("demo.png"));
    // Three rows (normal error, displacement along the normal, drift),
    // each with its colour bar.
    assert_eq!((w, h), (800, 720));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let get = |method: &str, key: &str| m[method][key].as_f64().unwrap();
    // Laplacian shrinks; Taubin keeps the volume but drifts tangentially;
    // the paper's algorithm drifts least at comparable smoothness.
    let volume = |method: &str| get(method, "volume_change_percent");
    assert!(volume("laplacian") < volume("taubin") - 0.2);
    assert!((volume("taubin") - volume("noisy")).abs() < 0.2);
    for key in ["ev", "ev_rel", "mean_dist", "hausdorff"] {
        assert!(get("paper", key) > 0.0, "{key}");
    }
    assert_eq!(m["parameters"]["taubin"]["steps"], 10);
    assert!(get("taubin", "tangential_rms") > 2.0 * get("paper", "tangential_rms"));
    assert!(get("laplacian", "tangential_rms") > 2.0 * get("paper", "tangential_rms"));
    assert!(get("paper", "mean_angle_deg") <= get("taubin", "mean_angle_deg"));
    for f in ["clean", "noisy", "laplacian", "taubin", "paper"] {
        assert!(out.join(format!("{f}.obj")).exists());
    }
    // One unit per quantity (issue 38, item 8): the printed table gives
    // distances in mean edge lengths, as the picture does: the paper's
    // E_v is metrics.json's ev_rel, to the printed digits.
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed.contains("E_v (edges)") && printed.contains("drift (edges)"),
        "{printed}"
    );
    let paper = printed.lines().find(|l| l.starts_with("paper")).unwrap();
    let ev: f64 = paper.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!((ev - get("paper", "ev_rel")).abs() < 1e-4, "{paper}");
}

/// The studio says what it compares against: the mesh it loaded, not an
/// "original" it does not have (issue 38, item 8).
#[test]
fn the_studio_labels_its_comparison_with_the_loaded_mesh() {
    let page =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studio/index.html")).unwrap();
    assert!(
        !page.contains("vs original") && !page.contains("with original"),
        "stale label"
    );
    assert!(page.contains("from the loaded mesh") && page.contains("Compare with the loaded mesh"));
}

/// `demo --figure N`: each of the paper's figures is one command writing a
/// picture and its metrics; the numbers show what the figure shows.
#[test]
fn demo_figures_write_pictures_and_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for n in ["1", "2", "10", "11"] {
        run_ok(&["demo", "--figure", n, "-o", out, "--panel-size", "96"]);
        let (w, h, _) = read_png(&dir.path().join(format!("figure{n}.png")));
        assert!(w >= 3 * 96 && h >= 96, "{n}: {w}x{h}");
    }
    let json = |n: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.path().join(format!("figure{n}.json"))).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let f1 = json("1");
    let angle = |v: &serde_json::Value, k: &str| v["panels"][k]["mean_angle_deg"].as_f64().unwrap();
    assert!(angle(&f1, "C result") < 0.5 * angle(&f1, "A noisy"));
    assert!(f1["panels"]["C result"]["tangential_rms"].as_f64().unwrap() < 0.01);
    // Fig. 2: Laplacian smoothing shrinks, Taubin's does not.
    let f2 = json("2");
    let dv = |k: &str| f2["panels"][k]["volume_change_percent"].as_f64().unwrap();
    assert!(
        dv("B Laplacian") < -10.0 && dv("C Taubin").abs() < 2.0,
        "{f2}"
    );
    // Fig. 10: pre-smoothing brings the noisy boundary closer to the clean one.
    let f10 = json("10");
    let bd = |k: &str| {
        f10["panels"][k]["boundary_error_mean_edge_lengths"]
            .as_f64()
            .unwrap()
    };
    assert!(bd("C 2 Lapl.") < bd("B fixed") && bd("D 2 Taubin") < bd("B fixed"));
    // Fig. 11: 98 vertices and 192 faces after two quadrisections of the
    // triangulated cube; Laplacian normals round it more than Taubin's.
    let f11 = json("11");
    let p = &f11["panels"];
    assert_eq!(p["B 2 quadrisections"]["faces"], 192);
    assert_eq!(p["B 2 quadrisections"]["vertices"], 98);
    let round = |k: &str| p[k]["roundness_min_over_max_radius"].as_f64().unwrap();
    assert!(round("D Laplacian normals") > round("C Taubin normals"));
    let o = meshfilter(&["demo", "--figure", "3", "-o", out]);
    assert_eq!(o.status.code(), Some(2));
    // Fig. 11 as the README's pair of commands, from the written coarse mesh.
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    run_ok(&[
        "subdivide",
        &p("figure11-a.ply"),
        "-o",
        &p("fine.ply"),
        "--levels",
        "2",
    ]);
    run_ok(&[
        "denoise",
        &p("fine.ply"),
        "-o",
        &p("c.ply"),
        "--preset",
        "organic",
        "--normal-filter",
        "taubin",
        "--normal-lambda",
        "0.6307",
        "--normal-mu",
        "-0.6732",
    ]);
    let read = |name: &str| read_mesh(p(name));
    assert_eq!(
        read("fine.ply").positions(),
        read("figure11-b.ply").positions()
    );
    assert_eq!(
        read("c.ply").positions(),
        read("figure11-c.ply").positions()
    );
}
