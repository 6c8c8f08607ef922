//! `denoise --preset auto` (the default): which preset it keeps on CAD
//! parts, refined parts and scans, and what it says on a large mesh.

use crate::common::*;
use crate::denoise::angle_error;
use std::path::{Path, PathBuf};

#[test]
fn preset_auto_keeps_cad_on_a_cad_part_and_organic_on_a_scan() {
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/meshes");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let noisy_bunny = dir.path().join("bunny.ply");
    run_ok(&[
        "noise",
        &s(&data.join("models/stanford-bunny.obj")),
        "-o",
        &s(&noisy_bunny),
        "--sigma",
        "0.2",
    ]);
    for (input, chosen) in [
        (data.join("denoising/Fandisk0.3/Noisy.obj"), "cad"),
        (noisy_bunny, "organic"),
    ] {
        let (auto, preset) = (dir.path().join("auto.ply"), dir.path().join("preset.ply"));
        let r = meshfilter(&[
            "-v",
            "denoise",
            &s(&input),
            "-o",
            &s(&auto),
            "--preset",
            "auto",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(
            stderr(&r).contains(&format!("preset auto chose {chosen}")),
            "{}",
            stderr(&r)
        );
        run_ok(&["denoise", &s(&input), "-o", &s(&preset), "--preset", chosen]);
        assert_eq!(read_mesh(&auto).positions(), read_mesh(&preset).positions());
        // With no preset and no filter option the mesh chooses, the same
        // way; constraints keep it choosing.
        let plain = dir.path().join("plain.ply");
        for extra in [&[][..], &["--boundary", "free", "--allow-flips"][..]] {
            let mut args = vec![
                "-v".to_string(),
                "denoise".to_string(),
                s(&input),
                "-o".into(),
                s(&plain),
                "--force".into(),
            ];
            args.extend(extra.iter().map(|a| a.to_string()));
            let r = meshfilter(&args.iter().map(String::as_str).collect::<Vec<_>>());
            assert!(
                stderr(&r).contains(&format!("preset auto chose {chosen}")),
                "{extra:?}: {}",
                stderr(&r)
            );
        }
        run_ok(&["denoise", &s(&input), "-o", &s(&plain), "--force"]);
        assert_eq!(read_mesh(&auto).positions(), read_mesh(&plain).positions());
    }
}

#[test]
fn the_default_keeps_cad_on_a_refined_part() {
    // Twelve refined once with noise 0.3 (where the thresholds on the
    // turn of the input's normals auto judged by before needed a second
    // test): cad is the better result by far, and the bootstrap keeps it.
    let dir = tempfile::tempdir().unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (clean, noisy) = refined_with_noise(dir.path(), "Twelve0.5Impulsive", 1);
    let out = dir.path().join("out.ply");
    let r = meshfilter(&["-v", "denoise", &s(&noisy), "-o", &s(&out)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let message = stderr(&r);
    assert!(message.contains("preset auto chose cad"), "{message}");
    assert!(
        String::from_utf8_lossy(&r.stdout).starts_with("denoising (auto chose cad): "),
        "the summary line names the choice"
    );
    let organic = dir.path().join("organic.ply");
    run_ok(&[
        "denoise",
        &s(&noisy),
        "-o",
        &s(&organic),
        "--preset",
        "organic",
    ]);
    let (kept, smooth) = (angle_error(&out, &clean), angle_error(&organic, &clean));
    assert!(kept < 0.5 * smooth, "cad {kept}°, organic {smooth}°");
}

#[test]
fn on_a_large_mesh_kept_cad_comes_with_the_hint_that_organic_is_faster() {
    // Fandisk refined twice (207k faces, noise 0.3): judged on a sample,
    // cad kept (said before the long run), with the hint that the organic
    // preset is the faster one.
    let dir = tempfile::tempdir().unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (_, noisy) = refined_with_noise(dir.path(), "Fandisk0.3", 2);
    let out = dir.path().join("out.ply");
    let r = meshfilter(&["denoise", &s(&noisy), "-o", &s(&out)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let message = stderr(&r);
    assert!(
        message.starts_with("meshfilter: preset auto chose cad"),
        "{message}"
    );
    assert!(message.contains("judged on"), "{message}");
    assert!(
        message.contains("6-15 times as long as --preset organic"),
        "{message}"
    );
}

/// A benchmark pair's clean part refined `levels` times (linear
/// quadrisection) into `dir`/clean.ply, and with noise 0.3 into
/// `dir`/noisy.ply.
fn refined_with_noise(dir: &Path, pair: &str, levels: usize) -> (PathBuf, PathBuf) {
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let original = meshfilter_testkit::mesh_path(&format!("denoising/{pair}/Original.obj"));
    let (clean, noisy) = (dir.join("clean.ply"), dir.join("noisy.ply"));
    let levels = levels.to_string();
    run_ok(&[
        "subdivide",
        &s(&original),
        "-o",
        &s(&clean),
        "--levels",
        &levels,
    ]);
    run_ok(&["noise", &s(&clean), "-o", &s(&noisy), "--sigma", "0.3"]);
    (clean, noisy)
}
