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
}
