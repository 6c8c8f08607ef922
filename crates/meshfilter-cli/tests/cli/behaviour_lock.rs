//! The outputs of `denoise` locked by their SHA-256: every preset and a few
//! override combinations on the repository's meshes (a CAD pair, an organic
//! model, a generated 100k-face noisy torus). Recorded before the one-plan
//! redesign moves the decisions (issue 33), so that the move can be shown
//! to change no byte. To record again after a deliberate change (and say
//! which and why in the commit):
//! `MESHFILTER_BLESS=1 cargo test -p meshfilter-cli --test cli behaviour_lock`.

use super::common::{meshfilter, run_ok, stderr};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const GOLDEN: &str = "tests/golden/denoise_hashes.json";

/// (case name, mesh, flags).
fn cases(torus: &Path) -> Vec<(String, PathBuf, Vec<&'static str>)> {
    let meshes = meshfilter_testkit::test_meshes();
    let cad = meshes.join("denoising/Fandisk0.3/Noisy.obj");
    let organic = meshes.join("models/stanford-bunny.obj");
    let mut out = Vec::new();
    let flag_sets: [(&str, Vec<&'static str>); 11] = [
        ("default", vec![]),
        ("fig1", vec!["--preset", "fig1"]),
        ("organic", vec!["--preset", "organic"]),
        ("cad", vec!["--preset", "cad"]),
        ("auto", vec!["--preset", "auto"]),
        (
            "organic-7-steps",
            vec!["--preset", "organic", "--normal-steps", "7"],
        ),
        (
            "guided-range",
            vec!["--normal-weights", "guided", "--range-sigma", "0.3"],
        ),
        ("bilateral", vec!["--normal-weights", "bilateral"]),
        ("solve", vec!["--integrate", "solve"]),
        ("creases", vec!["--crease-angle", "40"]),
        ("cad-5-rounds", vec!["--preset", "cad", "--rounds", "5"]),
    ];
    for (mesh_name, mesh) in [("fandisk0.3", &cad), ("bunny", &organic)] {
        for (name, flags) in &flag_sets {
            out.push((format!("{mesh_name}/{name}"), mesh.clone(), flags.clone()));
        }
    }
    for (name, flags) in [
        ("default", vec![]),
        ("fig1", vec!["--preset", "fig1"]),
        ("organic", vec!["--preset", "organic"]),
    ] {
        out.push((format!("torus100k/{name}"), torus.to_path_buf(), flags));
    }
    out
}

#[test]
fn denoise_outputs_keep_their_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("torus.ply");
    let torus = dir.path().join("noisy-torus.ply");
    run_ok(&[
        "generate",
        "torus",
        "--resolution",
        "224",
        "-o",
        clean.to_str().unwrap(),
    ]);
    run_ok(&[
        "noise",
        clean.to_str().unwrap(),
        "-o",
        torus.to_str().unwrap(),
        "--sigma",
        "0.3",
    ]);
    let mut got = BTreeMap::new();
    for (name, mesh, flags) in cases(&torus) {
        let ext = mesh.extension().unwrap().to_string_lossy().into_owned();
        let out = dir.path().join(format!("out.{ext}"));
        let mut args = vec![
            "-q",
            "denoise",
            mesh.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(flags);
        let o = meshfilter(&args);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let hash = Sha256::digest(std::fs::read(&out).unwrap());
        let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
        got.insert(name, hex);
    }
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDEN);
    if std::env::var_os("MESHFILTER_BLESS").is_some() {
        std::fs::write(&golden, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let text = std::fs::read_to_string(&golden).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (record it with MESHFILTER_BLESS=1)",
            golden.display()
        )
    });
    let want: BTreeMap<String, String> = serde_json::from_str(&text).unwrap();
    let changed: Vec<&String> = want
        .iter()
        .filter(|(k, v)| got.get(*k) != Some(*v))
        .map(|(k, _)| k)
        .collect();
    assert!(changed.is_empty(), "outputs changed: {changed:?}");
    assert_eq!(got.len(), want.len(), "cases added or removed");
}
