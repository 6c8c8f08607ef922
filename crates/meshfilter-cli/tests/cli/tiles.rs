//! `denoise --tiles N`, `smooth --tiles N`, `normals --tiles N` and `--memory SIZE`: the same bytes as the run in
//! one piece, on boundary loops, creases, polygons, a high-valence vertex,
//! a renumbered scan-order mesh and faces repaired by the orientation
//! check; what does not run in tiles is refused by name.

use super::common::{fan_obj, meshfilter, run_ok, stderr, write};
use std::path::{Path, PathBuf};

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/meshes")
        .join(name)
}

/// `denoise INPUT ARGS` in one piece and in `tiles` tiles: the outputs'
/// bytes are equal; returns the in-one-piece run's standard error (-v).
fn same_bytes_in_tiles(dir: &Path, input: &Path, args: &[&str], tiles: &str) -> String {
    same_bytes_of("denoise", dir, input, args, tiles)
}

/// [`same_bytes_in_tiles`] for `command` (`smooth` or `denoise`).
fn same_bytes_of(command: &str, dir: &Path, input: &Path, args: &[&str], tiles: &str) -> String {
    let ext = input.extension().unwrap().to_str().unwrap();
    let whole = dir.join(format!("whole.{ext}"));
    let tiled = dir.join(format!("tiled.{ext}"));
    let run = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "-v",
            command,
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(args);
        a.extend_from_slice(extra);
        let o = meshfilter(&a);
        assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
        stderr(&o)
    };
    let log = run(&whole, &[]);
    let tiled_log = run(&tiled, &["--tiles", tiles]);
    assert!(
        tiled_log.contains(&format!("tiles: {tiles} of about")),
        "{tiled_log}"
    );
    assert!(
        std::fs::read(&whole).unwrap() == std::fs::read(&tiled).unwrap(),
        "{} {args:?} in {tiles} tiles: the bytes differ",
        input.display()
    );
    log
}

#[test]
fn tiles_write_the_same_bytes_on_boundaries_creases_polygons_and_fans() {
    let dir = tempfile::tempdir().unwrap();
    let fandisk = model("denoising/Fandisk0.3/Noisy.obj");
    same_bytes_in_tiles(dir.path(), &fandisk, &["--preset", "organic"], "5");
    same_bytes_in_tiles(
        dir.path(),
        &fandisk,
        &["--preset", "organic", "--crease-angle", "40"],
        "4",
    );
    same_bytes_in_tiles(
        dir.path(),
        &model("models/camelhead.off"),
        &["--preset", "fig1"],
        "6",
    );
    same_bytes_in_tiles(
        dir.path(),
        &model("models/3holes.off"),
        &["--preset", "organic", "--presmooth-boundary", "2"],
        "3",
    );
    same_bytes_in_tiles(
        dir.path(),
        &model("models/horse_quad.obj"),
        &["--preset", "organic"],
        "4",
    );
    // Zheng et al.'s bilateral schedule (Sun et al.'s vertex update).
    same_bytes_in_tiles(
        dir.path(),
        &fandisk,
        &[
            "--normal-weights",
            "bilateral",
            "--normal-lambda",
            "1",
            "--neighbours",
            "vertex",
            "--normal-steps",
            "20",
            "--vertex-steps",
            "10",
        ],
        "3",
    );
    let fan = write(dir.path(), "fan.obj", &fan_obj(3000));
    same_bytes_in_tiles(dir.path(), &fan, &["--preset", "organic"], "7");
}

#[test]
fn tiles_write_the_same_bytes_on_a_renumbered_mesh_with_repaired_faces() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    // 130k vertices in an order with no locality (the job renumbers them),
    // with noise heavy enough that the filter turns faces over and the
    // orientation check repairs them, tiles' edges included.
    let grid = p("grid.ply");
    run_ok(&["generate", "grid", "--resolution", "360", "-o", &grid]);
    run_ok(&["noise", &grid, "-o", &p("noisy.ply"), "--sigma", "2.0"]);
    let noisy = super::common::read_mesh(p("noisy.ply"));
    let count = noisy.vertex_count();
    let mut order: Vec<usize> = (0..count).collect();
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    for i in (1..count).rev() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        order.swap(i, (state % (i as u64 + 1)) as usize);
    }
    let mut rank = vec![0; count];
    for (new, &old) in order.iter().enumerate() {
        rank[old] = new;
    }
    let mut obj = String::new();
    for &old in &order {
        let v = noisy.positions()[old];
        obj.push_str(&format!("v {:?} {:?} {:?}\n", v.x, v.y, v.z));
    }
    for f in noisy.faces() {
        let [a, b, c] = [0, 1, 2].map(|k| rank[f[k] as usize] + 1);
        obj.push_str(&format!("f {a} {b} {c}\n"));
    }
    let shuffled = write(d, "shuffled.obj", obj.as_bytes());
    let log = same_bytes_in_tiles(d, &shuffled, &["--preset", "organic"], "8");
    assert!(log.contains("no locality"), "{log}");
    assert!(
        log.contains("kept the faces' orientation"),
        "no face was repaired: {log}"
    );
}

#[test]
fn guided_filtering_and_auto_write_the_same_bytes_in_tiles() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The cad preset's choice of scale runs both scales in tiles (the mesh
    // is judged whole), its rounds exchanging positions; the faces it
    // turns over are repaired on the whole mesh.
    let fandisk = model("denoising/Fandisk0.3/Noisy.obj");
    let log = same_bytes_in_tiles(d, &fandisk, &["--preset", "cad"], "3");
    assert!(log.contains("kept the wide spatial scale"), "{log}");
    // auto on a mesh it judges whole: both presets run in tiles.
    let log = same_bytes_in_tiles(d, &fandisk, &[], "2");
    assert!(log.contains("cad"), "{log}");
    // A boundary loop, guided at the reference's scale over fewer rounds,
    // and the bilateral default scale over several rounds.
    let camel = model("models/camelhead.off");
    same_bytes_in_tiles(
        d,
        &camel,
        &["--preset", "cad", "--spatial-sigma", "1", "--rounds", "4"],
        "4",
    );
    same_bytes_in_tiles(
        d,
        &camel,
        &["--normal-weights", "bilateral", "--rounds", "3"],
        "3",
    );
    // Crease edges cut out of the neighbourhoods, and a vertex of valence
    // 3000 (its fan windowed in the graph of faces sharing a vertex) on a
    // tile's edge.
    same_bytes_in_tiles(
        d,
        &fandisk,
        &["--preset", "cad", "--crease-angle", "40", "--rounds", "6"],
        "4",
    );
    let fan = write(d, "fan.obj", &fan_obj(3000));
    same_bytes_in_tiles(d, &fan, &["--preset", "cad", "--rounds", "6"], "5");
}

#[test]
fn what_does_not_run_in_tiles_is_refused_and_memory_chooses_the_tiles() {
    let dir = tempfile::tempdir().unwrap();
    let input = model("denoising/Fandisk0.3/Noisy.obj");
    let out = dir.path().join("out.obj");
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let r = meshfilter(&[
        "denoise",
        i,
        "-o",
        o,
        "--tiles",
        "4",
        "--preset",
        "organic",
        "--integrate",
        "solve",
    ]);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("exact solve") && err.contains("tiles"),
        "{err}"
    );
    assert!(!out.exists());
    let tiles_line = |memory: &str| {
        let r = meshfilter(&[
            "-v", "denoise", i, "-o", o, "--preset", "organic", "--memory", memory,
        ]);
        (r.status.code(), stderr(&r))
    };
    // Enough for one piece: no tiles; a little: tiles; nothing: refused.
    let (code, err) = tiles_line("16G");
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("tiles:"), "{err}");
    let (code, err) = tiles_line("4M");
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("tiles:"), "{err}");
    let (code, err) = tiles_line("1K");
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("even in tiles"), "{err}");
}

#[test]
fn the_plan_says_how_it_tiles() {
    let input = model("denoising/Fandisk0.3/Noisy.obj");
    let i = input.to_str().unwrap();
    let plan = |args: &[&str]| -> serde_json::Value {
        let mut a = vec!["denoise", i, "--plan"];
        a.extend_from_slice(args);
        serde_json::from_str(&run_ok(&a)).unwrap()
    };
    let organic = plan(&["--preset", "organic", "--tiles", "4"]);
    assert_eq!(organic["tiles"]["count"], 4);
    let steps = organic["runs"][0]["normal_filter"]["steps"]
        .as_u64()
        .unwrap();
    // One round: normal steps + 10 vertex steps + 2, and 2 rings more.
    assert_eq!(organic["tiles"]["depth_rings"], steps + 10 + 2 + 2);
    // Guided filtering: passes of one round (the tiles exchange their
    // positions after each), each round's halo one guided step (a radius
    // neighbourhood and the guidance two steps beyond it) and 10 vertex
    // steps deep.
    let cad = plan(&["--preset", "cad", "--tiles", "4"]);
    let rounds = cad["runs"][0]["rounds"].as_u64().unwrap();
    assert_eq!(cad["tiles"]["passes"], rounds);
    let depth = cad["tiles"]["depth_rings"].as_u64().unwrap();
    assert!((1 + 2 + 10 + 2 + 2..40).contains(&depth), "{cad}");
    let solve = plan(&[
        "--preset",
        "organic",
        "--integrate",
        "solve",
        "--tiles",
        "4",
    ]);
    assert!(solve["tiles"]["refused"]
        .as_str()
        .unwrap()
        .contains("exact solve"));
    assert!(plan(&["--preset", "organic", "--memory", "16G"])["tiles"]["count"].is_null());
    assert!(plan(&["--preset", "organic"]).get("tiles").is_none());
}

#[test]
fn smoothing_in_tiles_writes_the_same_bytes_for_every_weight_boundary_and_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fandisk = model("denoising/Fandisk0.3/Noisy.obj");
    let camel = model("models/camelhead.off");
    let fix = write(d, "fix.txt", b"0\n17\n400\n5000\n");
    let fix = fix.to_str().unwrap();
    for (input, args) in [
        (&fandisk, &["-n", "20"][..]),
        (&fandisk, &["--crease-angle", "40", "-f", "sinc"][..]),
        (
            &camel,
            &["--weights", "cotan", "--boundary", "curve", "--fix", fix][..],
        ),
        (
            &camel,
            &[
                "--weights",
                "fujiwara",
                "--nonlinear",
                "--boundary",
                "project",
            ][..],
        ),
        (
            &model("models/horse_quad.obj"),
            &["-f", "laplacian", "--boundary", "fixed"][..],
        ),
    ] {
        same_bytes_of("smooth", d, input, args, "5");
    }
}

/// `normals` in tiles writes the bytes of the run in one piece for every
/// weight mode and neighbourhood, creases, fixed boundary faces and a
/// listed fixed face, on a closed CAD part and an open scan.
#[test]
fn normals_in_tiles_write_the_same_bytes_for_every_weight_mode() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fandisk = model("denoising/Fandisk0.3/Noisy.obj");
    let face = model("models/face.obj");
    let fix = write(d, "faces.txt", b"3\n900\n");
    let fix = fix.to_str().unwrap();
    let (whole, tiled) = (d.join("whole.ply"), d.join("tiled.ply"));
    for (input, args) in [
        (
            &fandisk,
            &["--normal-steps", "6", "--crease-angle", "40"][..],
        ),
        (
            &fandisk,
            &[
                "--normal-weights",
                "bilateral",
                "--neighbours",
                "vertex",
                "--normal-steps",
                "5",
            ][..],
        ),
        (
            &fandisk,
            &["--normal-weights", "guided", "--normal-steps", "2"][..],
        ),
        (
            &face,
            &[
                "--normal-filter",
                "taubin",
                "--normal-steps",
                "6",
                "--fix-boundary-faces",
                "--fix-faces",
                fix,
            ][..],
        ),
        (
            &face,
            &[
                "--normal-weights",
                "area",
                "--neighbours",
                "radius",
                "--radius",
                "2",
            ][..],
        ),
    ] {
        let run = |out: &Path, extra: &[&str]| {
            let mut a = vec!["-v", "normals", input.to_str().unwrap(), "-o"];
            a.push(out.to_str().unwrap());
            a.extend_from_slice(args);
            a.extend_from_slice(extra);
            let o = meshfilter(&a);
            assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
            stderr(&o)
        };
        run(&whole, &[]);
        let log = run(&tiled, &["--tiles", "7"]);
        assert!(log.contains("tiles: 7 of about"), "{log}");
        assert!(
            std::fs::read(&whole).unwrap() == std::fs::read(&tiled).unwrap(),
            "{} {args:?}: the bytes differ in tiles",
            input.display()
        );
    }
}

/// A tiled run that fails (a truncated input; a write refused as a full
/// disk refuses it) or that SIGTERM stops leaves no output and no
/// temporary file in the output's folder, and says why it failed.
#[test]
fn a_failed_or_stopped_tiled_run_leaves_nothing_behind() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("torus.ply");
    let i = input.to_str().unwrap();
    run_ok(&["generate", "torus", "--resolution", "300", "-o", i]);
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("out.ply");
    let o = out.to_str().unwrap();
    let left = || {
        std::fs::read_dir(&out_dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
    };
    let denoise = |input: &str, preset: &str| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_meshfilter"));
        c.args([
            "denoise", input, "-o", o, "--tiles", "4", "--preset", preset,
        ]);
        c
    };

    // A truncated binary PLY: refused before any tile runs.
    let bytes = std::fs::read(&input).unwrap();
    let cut = write(dir.path(), "cut.ply", &bytes[..bytes.len() * 2 / 3]);
    let run = denoise(cut.to_str().unwrap(), "organic").output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("cut.ply"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(left().is_empty(), "left {:?}", left());

    // A full disk: the file-size limit makes the write fail (EFBIG, with
    // SIGXFSZ ignored) once the output passes 64 KiB.
    let mut full = denoise(i, "organic");
    // SAFETY: between fork and exec the child only sets its own signal
    // disposition and resource limit (both async-signal-safe calls).
    unsafe {
        full.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let limit = libc::rlimit {
                rlim_cur: 64 << 10,
                rlim_max: 64 << 10,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let run = full.output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        err.contains("could not write") && err.contains("out.ply"),
        "{err}"
    );
    assert!(left().is_empty(), "left {:?}", left());

    // SIGTERM while the tiles run (guided filtering in 20 rounds of 4
    // tiles takes seconds): exit 143, nothing written.
    let mut child = denoise(i, "cad")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let _ = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "the run ended before the signal");
    assert!(left().is_empty(), "left {:?}", left());
}
