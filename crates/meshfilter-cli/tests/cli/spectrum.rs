//! `meshfilter spectrum`: JSON, plots, errors.

use crate::common::*;

#[test]
fn spectrum_json_plot_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let knight = meshfilter_testkit::mesh_path("models/decimated-knight.off");
    let k = knight.to_str().unwrap();
    let o = meshfilter(&[
        "spectrum",
        k,
        "--json",
        "--filter",
        "laplacian",
        "--lambda",
        "0.5",
        "--steps",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let eig: Vec<f64> = j["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let tr: Vec<f64> = j["transfer"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(eig.len(), 502);
    assert!(eig.windows(2).all(|w| w[0] <= w[1]), "ascending");
    for (k, f) in eig.iter().zip(&tr) {
        assert!((f - (1.0 - 0.5 * k).powi(10)).abs() < 1e-12);
    }
    let svg = dir.path().join("s.svg");
    let o = meshfilter(&["spectrum", k, "--plot", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "eigenvalues of K",
        "transfer function",
        "energy of the vertex positions",
        "frequency k",
        "mesh eigenvalues",
        "after the filter",
    ] {
        assert!(text.contains(label), "{label} missing from the plot");
    }
    let o = meshfilter(&["spectrum", k, "--modes", "5", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["method"], "shift-invert lanczos");
    assert!(j["iterations"].as_u64().unwrap() > 0);
    assert_eq!(j["eigenvalues"].as_array().unwrap().len(), 5);
    let o = meshfilter(&["spectrum", k, "--normals", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["integrability"].as_f64().unwrap() < 1e-10);
    let png = dir.path().join("s.png");
    let o = meshfilter(&["spectrum", k, "--plot", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (w, h, px) = read_png(&png);
    assert_eq!((w, h), (900, 990));
    let drawn = px.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    assert!(drawn > w * h / 50, "the PNG plot is blank");
    for args in [
        vec!["--boundary", "curve"],
        vec!["--nonlinear"],
        vec!["--plot", "x.jpg"],
        vec!["--modes", "0"],
    ] {
        let mut all = vec!["spectrum", k];
        all.extend_from_slice(&args);
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}
