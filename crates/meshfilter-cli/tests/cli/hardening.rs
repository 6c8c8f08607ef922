//! The attacks and careless uses of issue 37, one test each: flag injection
//! through the studio, a symbolic link in its save folder, stale uploads,
//! stalled request bodies, runs that must be cancelled, batches that would
//! lose outputs, glTF buffers that point anywhere, counts without bound,
//! and gzip files we write but refused to read.

use super::common::{fan_obj, meshfilter, read_mesh, run_ok, stderr, write};
use super::studio::{raw, Studio};
use std::io::Write as _;
use std::net::TcpStream;
use std::path::Path;
use std::time::{Duration, Instant};

const TETRA: &[u8] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
const CUBE: &[u8] = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

fn text(body: &[u8]) -> String {
    String::from_utf8_lossy(body).into_owned()
}

/// Item 1: a parameter's value never becomes a command-line word of its
/// own, so no file can be read or format forced through it.
#[test]
fn studio_values_cannot_inject_flags() {
    let save = tempfile::tempdir().unwrap();
    let studio = Studio::start(&["--save-dir", save.path().to_str().unwrap()]);
    for (path, body) in [
        (
            "/api/run",
            r#"{"command":"smooth","params":{"nonlinear":"--fix=/etc/passwd"}}"#,
        ),
        (
            "/api/run",
            r#"{"command":"smooth","params":{"nonlinear":"--fix=/dev/zero"}}"#,
        ),
        (
            "/api/save",
            r#"{"command":"smooth","name":"r.ply","params":{"weights":"--output-format=stl"}}"#,
        ),
        (
            "/api/save",
            r#"{"command":"smooth","name":"r.ply","params":{"filter":"taubin --output-format stl"}}"#,
        ),
    ] {
        let (status, answer) = studio.call("POST", path, body.as_bytes());
        assert_eq!(status, 400, "{body}: {}", text(&answer));
        assert!(!text(&answer).contains("root:"), "{}", text(&answer));
    }
    assert_eq!(std::fs::read_dir(save.path()).unwrap().count(), 0);
    // The page's controls come from the server's table.
    let (status, knobs) = studio.get("/api/knobs");
    assert_eq!(status, 200);
    let knobs: serde_json::Value = serde_json::from_slice(&knobs).unwrap();
    assert!(knobs["smooth"]
        .as_array()
        .unwrap()
        .iter()
        .any(|k| k["flag"] == "steps" && k["limit"][1] == 10_000));
}

/// Item 9: a symbolic link in the save folder is never written through,
/// even dangling, even with "overwrite".
#[test]
fn studio_saves_never_follow_a_symbolic_link() {
    let root = tempfile::tempdir().unwrap();
    let save = root.path().join("save");
    std::fs::create_dir(&save).unwrap();
    let outside = root.path().join("outside.ply");
    std::os::unix::fs::symlink(&outside, save.join("r.ply")).unwrap();
    std::os::unix::fs::symlink(&outside, save.join("demo-surface.ply")).unwrap();
    let studio = Studio::start(&["--save-dir", save.to_str().unwrap()]);
    for overwrite in [false, true] {
        let (status, answer) = studio.post(
            "/api/save",
            &serde_json::json!({"command": "smooth", "name": "r.ply", "overwrite": overwrite}),
        );
        assert_eq!(status, 409, "{}", text(&answer));
        assert!(text(&answer).contains("symbolic link"), "{}", text(&answer));
    }
    // Another name: the demo surface's copy avoids the link too.
    let saved = studio.post_json(
        "/api/save",
        &serde_json::json!({"command": "smooth", "name": "s.ply"}),
    );
    assert!(!outside.exists(), "a file was created through the link");
    assert!(saved["command"]
        .as_str()
        .unwrap()
        .contains("demo-surface-0.ply"));
    assert!(std::fs::symlink_metadata(save.join("r.ply"))
        .unwrap()
        .file_type()
        .is_symlink());
}

fn upload(studio: &Studio, name: &str, body: &[u8]) -> (u16, Vec<u8>) {
    let host = studio.host();
    raw(
        studio.port,
        "POST",
        "/api/upload",
        &[("Host", &host), ("X-File-Name", name)],
        body,
    )
}

/// Item 3: a save computes from the session's own mesh, whatever file of
/// the same name an earlier upload left in the save folder; rejected and
/// replaced uploads are not kept.
#[test]
fn studio_saves_the_mesh_loaded_now_and_keeps_no_stale_upload() {
    let save = tempfile::tempdir().unwrap();
    let scratch = tempfile::tempdir().unwrap();
    let studio = Studio::start_with_env(
        &["--save-dir", save.path().to_str().unwrap()],
        &[("TMPDIR", scratch.path().to_str().unwrap())],
    );
    assert_eq!(upload(&studio, "up.obj", TETRA).0, 200);
    studio.post_json(
        "/api/save",
        &serde_json::json!({"command": "smooth", "name": "a.obj", "allow_collapse": true}),
    );
    assert_eq!(upload(&studio, "up.obj", CUBE).0, 200);
    let saved = studio.post_json(
        "/api/save",
        &serde_json::json!({"command": "smooth", "name": "b.obj", "fixed_vertices": [7], "allow_collapse": true}),
    );
    assert_eq!(read_mesh(save.path().join("b.obj")).vertex_count(), 8);
    assert_eq!(read_mesh(save.path().join("up.obj")).vertex_count(), 4);
    let line = saved["command"].as_str().unwrap();
    assert!(line.contains("up-2.obj"), "{line}");
    assert_eq!(read_mesh(save.path().join("up-2.obj")).vertex_count(), 8);
    // A rejected upload leaves nothing behind; the replaced one is gone.
    assert_eq!(upload(&studio, "bad.obj", b"v 1 2\nf 1 2 3\n").0, 422);
    let work: Vec<_> = std::fs::read_dir(scratch.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(work.len(), 1, "{work:?}");
    let uploads: Vec<_> = std::fs::read_dir(&work[0])
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("upload-"))
        .collect();
    assert_eq!(uploads, ["upload-2"], "only the loaded upload is kept");
}

/// Item 5: four clients that send headers and stall do not stop a fifth
/// from being served within a second.
#[test]
fn studio_answers_while_four_bodies_stall() {
    let studio = Studio::start(&[]);
    let host = studio.host();
    let stalled: Vec<TcpStream> = (0..4)
        .map(|_| {
            let mut s = TcpStream::connect(("127.0.0.1", studio.port)).unwrap();
            write!(
                s,
                "POST /api/run HTTP/1.1\r\nHost: {host}\r\nContent-Length: 100000\r\n\r\n{{"
            )
            .unwrap();
            s
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let start = Instant::now();
    let (status, _) = studio.get("/api/info");
    assert_eq!(status, 200);
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "answered after {:?}",
        start.elapsed()
    );
    drop(stalled);
}

/// Item 6: a newer run cancels the one computing, and a run past its time
/// budget stops with a message.
#[test]
fn studio_runs_are_cancelled_and_bounded_in_time() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("torus.ply");
    run_ok(&[
        "generate",
        "torus",
        "--resolution",
        "300",
        "-o",
        mesh.to_str().unwrap(),
    ]);
    let studio = Studio::start(&[
        mesh.to_str().unwrap(),
        "--save-dir",
        dir.path().to_str().unwrap(),
    ]);
    let long =
        r#"{"command":"smooth","params":{"steps":10000,"weights":"cotan","nonlinear":true}}"#;
    let (port, host) = (studio.port, studio.host());
    let started = Instant::now();
    let first = std::thread::spawn(move || {
        let (status, body) = raw(
            port,
            "POST",
            "/api/run",
            &[("Host", &host)],
            long.as_bytes(),
        );
        (status, body, started.elapsed())
    });
    std::thread::sleep(Duration::from_millis(500));
    let (status, body) = studio.post(
        "/api/run",
        &serde_json::json!({"command": "smooth", "params": {"steps": 2}}),
    );
    assert_eq!(status, 200, "{}", text(&body));
    let (status, body, took) = first.join().unwrap();
    assert_eq!(status, 409, "{}", text(&body));
    assert!(text(&body).contains("superseded"), "{}", text(&body));
    assert!(
        took < Duration::from_secs(5),
        "the cancelled run took {took:?}"
    );
    drop(studio);
    let studio = Studio::start(&[
        mesh.to_str().unwrap(),
        "--save-dir",
        dir.path().to_str().unwrap(),
        "--time-limit",
        "0.5",
    ]);
    let start = Instant::now();
    let (status, body) = studio.call("POST", "/api/run", long.as_bytes());
    assert_eq!(status, 422, "{}", text(&body));
    assert!(text(&body).contains("time budget"), "{}", text(&body));
    assert!(start.elapsed() < Duration::from_secs(5));
    assert_eq!(studio.get("/api/info").0, 200);
}

/// Item 2: two inputs with one output name are refused before any work;
/// existing outputs need --force; --keep-tree keeps both.
#[test]
fn batch_never_loses_an_output() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
    }
    let a = write(&dir.path().join("a"), "x.obj", TETRA);
    let b = write(&dir.path().join("b"), "x.obj", CUBE);
    let out = dir.path().join("out");
    let args = |extra: &[&str]| {
        let mut v = vec![
            "--allow-collapse".to_string(),
            "batch".to_string(),
            a.display().to_string(),
            b.display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--op".into(),
            "smooth".into(),
        ];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let v = args(extra);
        meshfilter(&v.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--keep-tree"), "{}", stderr(&o));
    assert!(!out.join("x.obj").exists());
    let o = run(&["--keep-tree"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(read_mesh(out.join("a/x.obj")).vertex_count(), 4);
    assert_eq!(read_mesh(out.join("b/x.obj")).vertex_count(), 8);
    for line in String::from_utf8_lossy(&o.stdout).lines() {
        let row: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(row["error"].is_null());
        assert!(Path::new(row["output"].as_str().unwrap()).is_file());
    }
    let o = run(&["--keep-tree"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = run(&["--keep-tree", "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Item 11: many `*` over many names take no time.
#[test]
fn batch_patterns_match_in_linear_time() {
    let dir = tempfile::tempdir().unwrap();
    for i in 0..8 {
        write(dir.path(), &format!("{}{i}.obj", "a".repeat(40)), TETRA);
    }
    let pattern = dir.path().join("*a*a*a*a*a*a*a*b.obj");
    let start = Instant::now();
    let o = meshfilter(&[
        "batch",
        pattern.to_str().unwrap(),
        "-o",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no mesh files"), "{}", stderr(&o));
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}

/// A glTF document whose one buffer is `uri`.
fn gltf_with_buffer(uri: &str) -> Vec<u8> {
    serde_json::json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": uri, "byteLength": 36}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]
    })
    .to_string()
    .into_bytes()
}

/// Item 4: buffers load only from regular files inside the glTF file's
/// folder, within the memory limit.
#[test]
fn gltf_buffers_stay_in_their_folder() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("model");
    std::fs::create_dir(&dir).unwrap();
    let floats: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    write(root.path(), "secret.bin", &floats);
    write(&dir, "ok.bin", &floats);
    std::os::unix::fs::symlink(root.path().join("secret.bin"), dir.join("link.bin")).unwrap();
    let fifo = dir.join("fifo.bin");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = vec![0u8; 2 << 20];
    write(&dir, "big.bin", &big);
    let cases = [
        ("/etc/passwd", "absolute"),
        ("../secret.bin", "out of the folder"),
        ("sub/../../secret.bin", "out of the folder"),
        ("/dev/zero", "absolute"),
        ("file:///etc/passwd", "scheme"),
        ("link.bin", "link out of the folder"),
        ("fifo.bin", "not a regular file"),
        ("missing.bin", "does not exist"),
    ];
    for (uri, expected) in cases {
        let file = write(&dir, "m.gltf", &gltf_with_buffer(uri));
        let start = Instant::now();
        let o = meshfilter(&["info", file.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{uri}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{uri}: {}", stderr(&o));
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "{uri} took {:?}",
            start.elapsed()
        );
    }
    let file = write(&dir, "m.gltf", &gltf_with_buffer("big.bin"));
    let o = meshfilter(&["info", file.to_str().unwrap(), "--max-memory", "1M"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("memory limit"), "{}", stderr(&o));
    let file = write(&dir, "m.gltf", &gltf_with_buffer("ok%2Ebin"));
    run_ok(&["info", file.to_str().unwrap()]);
}

/// Item 6: counts have an upper bound, refused before the work.
#[test]
fn counts_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write(dir.path(), "t.obj", TETRA);
    let out = dir.path().join("o.obj");
    let (m, o) = (mesh.to_str().unwrap(), out.to_str().unwrap());
    for (args, expected) in [
        (
            vec!["denoise", m, "-o", o, "--rounds", "100000000"],
            "rounds",
        ),
        (
            vec!["smooth", m, "-o", o, "--steps", "10000000"],
            "100000 steps",
        ),
        (
            vec!["denoise", m, "-o", o, "--normal-steps", "10000000"],
            "100000 steps",
        ),
        (vec!["spectrum", m, "--modes", "100000000"], "--modes"),
    ] {
        let start = Instant::now();
        let r = meshfilter(&args);
        assert_ne!(r.status.code(), Some(0), "{args:?}");
        assert!(stderr(&r).contains(expected), "{args:?}: {}", stderr(&r));
        assert!(start.elapsed() < Duration::from_secs(20));
    }
}

/// Item 10: a gzip file of a very repetitive mesh, which compresses far
/// more than 100 times, reads back.
#[test]
fn what_we_gzip_we_read() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::new();
    for _ in 0..200_000 {
        text.push_str("v 0 0 0\n");
    }
    text.push_str("v 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\n");
    text.push_str("f 200001 200002 200003\nf 200001 200003 200004\nf 200001 200004 200002\nf 200002 200004 200003\n");
    let iso = write(dir.path(), "iso.obj", text.as_bytes());
    let gz = dir.path().join("iso_s.obj.gz");
    run_ok(&[
        "smooth",
        iso.to_str().unwrap(),
        "-o",
        gz.to_str().unwrap(),
        "--allow-collapse",
    ]);
    let ratio = 1.0 * text.len() as f64 / std::fs::metadata(&gz).unwrap().len() as f64;
    assert!(ratio > 100.0, "ratio {ratio}");
    run_ok(&["info", gz.to_str().unwrap()]);
    // A limit still refuses what does not fit.
    let o = meshfilter(&["info", gz.to_str().unwrap(), "--max-memory", "100K"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("memory limit"), "{}", stderr(&o));
}

/// Item 7: a fan of 10⁵ faces and a file of repeated faces finish in
/// seconds with every preset, guided filtering included (around a vertex
/// of many faces it sees a window of its fan: linear, not quadratic, in
/// the valence). A face repeated 10⁶ times is beyond even that: `auto`
/// does without guided filtering, `cad` is refused with the vertex named.
/// The bound is 20 s: a debug build takes about 3 s for `cad` on the fan
/// alone and more beside the other tests on 2 cores, while the quadratic
/// version this guards against took 33 s at a tenth of the valence.
#[test]
fn high_valence_and_repeated_faces_finish_in_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let fan = write(dir.path(), "fan.obj", &fan_obj(100_000));
    let mut repeated = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n");
    for _ in 0..10_000 {
        repeated.push_str("f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n");
    }
    let repeated = write(dir.path(), "repeated.obj", repeated.as_bytes());
    let out = dir.path().join("out.obj");
    for input in [&fan, &repeated] {
        for preset in ["fig1", "organic", "auto", "cad"] {
            let start = Instant::now();
            let o = denoise_verbose(input, &out, preset);
            let took = start.elapsed();
            assert!(took < Duration::from_secs(20), "{preset} took {took:?}");
            assert_eq!(o.status.code(), Some(0), "{preset}: {}", stderr(&o));
        }
        let start = Instant::now();
        run_ok(&[
            "smooth",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--allow-collapse",
        ]);
        assert!(start.elapsed() < Duration::from_secs(20));
    }
}

/// `meshfilter -v --allow-collapse denoise INPUT -o OUT --preset PRESET`.
fn denoise_verbose(input: &Path, out: &Path, preset: &str) -> std::process::Output {
    meshfilter(&[
        "-v",
        "--allow-collapse",
        "denoise",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--preset",
        preset,
    ])
}

/// A triangle repeated 10⁶ times puts 10⁶ corners on each of its
/// vertices: `auto` keeps organic without trying cad and says why, `cad`
/// is refused (exit 2) naming the vertex.
#[test]
fn a_face_repeated_a_million_times_declines_guided_filtering() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    text.push_str(&"f 1 2 3\n".repeat(1_000_000));
    let input = write(dir.path(), "repeated.obj", text.as_bytes());
    let out = dir.path().join("out.obj");
    let o = denoise_verbose(&input, &out, "auto");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("chose organic without trying cad: vertex 0 has 1000000 face corners"),
        "{}",
        stderr(&o)
    );
    let o = denoise_verbose(&input, &out, "cad");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("remove the repeated faces"),
        "{}",
        stderr(&o)
    );
}

/// Item 7: a small glTF whose one primitive is repeated a thousand times
/// (welded into repeated faces) reads and denoises in seconds.
#[test]
fn a_gltf_of_repeated_primitives_is_quick() {
    let dir = tempfile::tempdir().unwrap();
    let floats: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let indices: Vec<u8> = [0u16, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let mut bin = floats.clone();
    bin.extend_from_slice(&indices);
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let primitive = serde_json::json!({"attributes": {"POSITION": 0}, "indices": 1});
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": uri, "byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ],
        "meshes": [{"primitives": vec![primitive; 3000]}]
    });
    let file = write(dir.path(), "m.gltf", doc.to_string().as_bytes());
    let out = dir.path().join("o.gltf");
    let start = Instant::now();
    let o = meshfilter(&[
        "denoise",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The acceptance soak: 1,000 mixed requests — valid runs and saves,
/// malformed and oversized bodies, uploads good and bad, runs cancelled
/// by newer ones — then the server answers within 100 ms, nothing was
/// written outside its folders, and no upload but the loaded one is kept.
#[test]
fn a_soak_of_mixed_studio_requests() {
    let root = tempfile::tempdir().unwrap();
    let save = root.path().join("save");
    let scratch = root.path().join("scratch");
    std::fs::create_dir(&save).unwrap();
    std::fs::create_dir(&scratch).unwrap();
    let studio = Studio::start_with_env(
        &["--save-dir", save.to_str().unwrap(), "--max-upload", "16K"],
        &[("TMPDIR", scratch.to_str().unwrap())],
    );
    let (port, host) = (studio.port, studio.host());
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut background = Vec::new();
    for i in 0..1000 {
        let kind = next() % 8;
        let (status, body) = match kind {
            0 => studio.post(
                "/api/run",
                &serde_json::json!({"command": "smooth", "params": {"steps": next() % 20}}),
            ),
            1 => studio.call("POST", "/api/run", &[b'{'; 300]),
            2 => upload(&studio, "big.obj", &vec![b'v'; 20_000]),
            3 => upload(&studio, "up.obj", if next() % 2 == 0 { TETRA } else { CUBE }),
            4 => upload(&studio, "bad.obj", b"v 1 2\nf 1 2 3\n"),
            5 => studio.post(
                "/api/save",
                &serde_json::json!({"command": "smooth", "name": format!("s{}.obj", next() % 5), "overwrite": true}),
            ),
            6 => {
                // A long run, cancelled by the next request.
                let (p, h) = (port, host.clone());
                background.push(std::thread::spawn(move || {
                    raw(
                        p,
                        "POST",
                        "/api/run",
                        &[("Host", &h)],
                        br#"{"command":"smooth","params":{"steps":10000,"weights":"cotan","nonlinear":true}}"#,
                    )
                    .0
                }));
                std::thread::sleep(Duration::from_millis(5));
                studio.post("/api/run", &serde_json::json!({"command": "smooth"}))
            }
            _ => studio.post(
                "/api/run",
                &serde_json::json!({"command": "denoise", "params": {"nonlinear": "--fix=/etc/passwd"}}),
            ),
        };
        assert!(
            (200..300).contains(&status) || (400..500).contains(&status),
            "request {i} (kind {kind}): {status} {}",
            text(&body)
        );
    }
    for b in background {
        let status = b.join().unwrap();
        assert!([200, 409].contains(&status), "{status}");
    }
    let start = Instant::now();
    assert_eq!(studio.get("/api/info").0, 200);
    assert!(
        start.elapsed() < Duration::from_millis(100),
        "{:?}",
        start.elapsed()
    );
    let outside: Vec<_> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut outside = outside;
    outside.sort();
    assert_eq!(outside, ["save", "scratch"]);
    let work: Vec<_> = std::fs::read_dir(&scratch)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(work.len(), 1, "{work:?}");
    let uploads = std::fs::read_dir(&work[0])
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("upload-")
        })
        .count();
    assert!(uploads <= 1, "{uploads} uploads kept");
}

/// `smooth`'s warning about flipped faces names only flags `smooth` has.
#[test]
fn the_smooth_flip_warning_suggests_only_its_own_flags() {
    let dir = tempfile::tempdir().unwrap();
    let fan = write(dir.path(), "fan.obj", &fan_obj(100_000));
    let out = dir.path().join("out.obj");
    let o = meshfilter(&["smooth", fan.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("flipped"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("--integrate"), "{}", stderr(&o));
}
