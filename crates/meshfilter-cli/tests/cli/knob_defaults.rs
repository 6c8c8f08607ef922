//! A value equal to the default means the default (issue 38): for every
//! knob of the library's table and every preset, the flag set to that
//! preset's own value writes the same bytes as leaving it out. Under
//! `auto` the preset's own value is that of the preset auto keeps, on a
//! part where it keeps cad and on a shape where it keeps organic.

use super::common::{meshfilter, run_ok, stderr};
use meshfilter::denoise::{DenoiseRequest, Preset};
use std::path::Path;

/// The flags that set each knob of `own` (the library's spelling with
/// `-`), skipping what the CLI has no flag value for: a switch left off
/// is the flag left out.
fn flags_of(own: &DenoiseRequest) -> Vec<Vec<String>> {
    let json = serde_json::to_value(own).unwrap();
    let mut out = Vec::new();
    for (knob, value) in json.as_object().unwrap() {
        if knob == "preset" {
            continue;
        }
        let flag = format!("--{}", knob.replace('_', "-"));
        let text = match value {
            serde_json::Value::Null | serde_json::Value::Bool(false) => continue,
            serde_json::Value::Bool(true) => {
                out.push(vec![flag]);
                continue;
            }
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Array(items) => items
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(","),
            v => v.to_string(),
        };
        out.push(vec![flag, text]);
    }
    out
}

fn denoise(mesh: &Path, out: &Path, preset: &str, extra: &[String]) -> Vec<u8> {
    let mut args = vec![
        "denoise".to_string(),
        mesh.display().to_string(),
        "-o".into(),
        out.display().to_string(),
        "--force".into(),
        "--preset".into(),
        preset.into(),
    ];
    args.extend_from_slice(extra);
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = meshfilter(&argv);
    assert_eq!(r.status.code(), Some(0), "{argv:?}: {}", stderr(&r));
    std::fs::read(out).unwrap()
}

#[test]
fn every_knob_set_to_the_presets_own_value_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let s = |name: &str| p(name).display().to_string();
    // A noisy box (auto keeps cad) and a noisy sphere (auto keeps organic).
    run_ok(&["generate", "cube", "-o", &s("cube.obj")]);
    run_ok(&[
        "subdivide",
        &s("cube.obj"),
        "-o",
        &s("box.obj"),
        "--levels",
        "3",
    ]);
    run_ok(&[
        "noise",
        &s("box.obj"),
        "-o",
        &s("part.obj"),
        "--sigma",
        "0.2",
        "--seed",
        "3",
    ]);
    run_ok(&[
        "generate",
        "icosphere",
        "--resolution",
        "4",
        "-o",
        &s("sphere.obj"),
    ]);
    run_ok(&[
        "noise",
        &s("sphere.obj"),
        "-o",
        &s("shape.obj"),
        "--sigma",
        "0.3",
        "--seed",
        "3",
    ]);
    let mut checked = 0;
    for (mesh, auto_keeps) in [("part.obj", Preset::Cad), ("shape.obj", Preset::Organic)] {
        let mesh = p(mesh);
        let said = run_ok(&[
            "denoise",
            &mesh.display().to_string(),
            "-o",
            &s("a.obj"),
            "--force",
        ]);
        let keeps = if auto_keeps == Preset::Cad {
            "cad"
        } else {
            "organic"
        };
        assert!(said.contains(&format!("auto chose {keeps}")), "{said}");
        for (preset, own) in [
            ("fig1", Preset::Fig1),
            ("organic", Preset::Organic),
            ("cad", Preset::Cad),
            ("auto", auto_keeps),
        ] {
            let base = denoise(&mesh, &p("base.obj"), preset, &[]);
            for flag in flags_of(&DenoiseRequest::own_values(own).unwrap()) {
                let got = denoise(&mesh, &p("knob.obj"), preset, &flag);
                assert!(
                    got == base,
                    "{}, --preset {preset}: {flag:?} changed the result",
                    mesh.display()
                );
                checked += 1;
            }
        }
    }
    // The counts a preset chooses from the noise: set to the value its
    // plan shows, they change nothing either.
    for mesh in ["part.obj", "shape.obj"] {
        let mesh = p(mesh);
        for (preset, knobs) in [
            (
                "organic",
                &[
                    ("--normal-steps", "/runs/0/normal_filter/steps"),
                    ("--vertex-steps", "/runs/0/phase2/vertex_filter/steps"),
                ][..],
            ),
            ("cad", &[("--rounds", "/runs/0/rounds")][..]),
        ] {
            let plan = run_ok(&[
                "denoise",
                &mesh.display().to_string(),
                "--preset",
                preset,
                "--plan",
            ]);
            let plan: serde_json::Value = serde_json::from_str(&plan).unwrap();
            let flags: Vec<String> = knobs
                .iter()
                .flat_map(|(knob, path)| {
                    [knob.to_string(), plan.pointer(path).unwrap().to_string()]
                })
                .collect();
            let base = denoise(&mesh, &p("base.obj"), preset, &[]);
            let got = denoise(&mesh, &p("knob.obj"), preset, &flags);
            assert!(
                got == base,
                "--preset {preset} {flags:?} changed the result"
            );
            checked += 1;
        }
    }
    // Every recipe knob of every preset (about 16 each; organic's normal
    // steps and cad's rounds are chosen from the noise), on both meshes.
    assert!(checked >= 95, "{checked}");
}
