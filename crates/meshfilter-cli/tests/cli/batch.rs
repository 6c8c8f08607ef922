//! `meshfilter batch`: every file processed or reported, results identical
//! to the single command's, one JSON line per input.

use crate::common::*;
use std::path::Path;

#[test]
fn batch_reports_every_file_and_matches_the_single_command() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    std::fs::create_dir(&input).unwrap();
    let models = meshfilter_testkit::test_meshes().join("models");
    for name in ["bumpy.off", "cube.off", "cylinder.obj"] {
        std::fs::copy(models.join(name), input.join(name)).unwrap();
    }
    write(&input, "bad.obj", b"v 0 0 0\nf 1 2 3\n");
    let out = dir.path().join("out");
    // The tiny closed meshes collapse under smoothing: allowed here.
    let o = meshfilter(&[
        "--allow-collapse",
        "batch",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--op",
        "smooth",
        "--",
        "--steps",
        "6",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let name = Path::new(r["input"].as_str().unwrap()).file_name().unwrap();
        if name == "bad.obj" {
            assert!(r["error"].as_str().unwrap().contains("line 2"), "{r}");
            assert!(!out.join(name).exists());
            continue;
        }
        assert!(r["error"].is_null(), "{r}");
        let single = dir.path().join(name);
        run_ok(&[
            "smooth",
            r["input"].as_str().unwrap(),
            "-o",
            single.to_str().unwrap(),
            "--steps",
            "6",
            "--allow-collapse",
        ]);
        assert_eq!(
            std::fs::read(out.join(name)).unwrap(),
            std::fs::read(&single).unwrap()
        );
        assert!(r["vertices"].as_u64().unwrap() > 0);
    }
    // Flags that the command does not take: a usage error before any work.
    let o = meshfilter(&[
        "batch",
        input.to_str().unwrap(),
        "-o",
        dir.path().join("x").to_str().unwrap(),
        "--",
        "--no-such-flag",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("x").join("cube.off").exists());
}

#[test]
fn batch_denoise_reports_what_auto_chose_and_matches_the_single_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let part = meshfilter_testkit::mesh_path("denoising/Twelve0.5Impulsive/Noisy.obj");
    let o = meshfilter(&["batch", part.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let row: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert_eq!(row["preset"], "cad", "{row}");
    assert!(row["auto_restore_ratio"].as_f64().unwrap() < 1.0, "{row}");
    assert!(row["auto_excess_turn"].as_f64().is_some(), "{row}");
    assert!(row["auto_judged_faces"].as_u64().unwrap() > 0, "{row}");
    // The cad preset chose its spatial scale: the wide one on this part.
    assert_eq!(row["scale"], "wide", "{row}");
    assert!(row["scale_discrepancy"].as_f64().unwrap() <= 0.04, "{row}");
    let single = dir.path().join("single.obj");
    run_ok(&[
        "denoise",
        part.to_str().unwrap(),
        "-o",
        single.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(out.join("Noisy.obj")).unwrap(),
        std::fs::read(&single).unwrap()
    );
    // Another preset: no choice to report.
    let o = meshfilter(&[
        "batch",
        part.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--force",
        "--",
        "--preset",
        "organic",
    ]);
    let row: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert!(row.get("preset").is_none(), "{row}");
}
