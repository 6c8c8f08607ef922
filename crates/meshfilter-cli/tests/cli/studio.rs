//! `meshfilter studio`: the HTTP API driven on loopback — the page and its
//! files, live runs equal to the printed command line, saves, uploads, the
//! security checks, and a thousand random or malformed requests.

use super::common::{meshfilter, read_mesh, run_ok};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// A running studio; stopped when dropped as a user stops it (SIGTERM), so
/// that it removes its scratch folder, and killed only if it does not stop.
pub(crate) struct Studio {
    child: Child,
    pub(crate) port: u16,
}

impl Studio {
    pub(crate) fn start(args: &[&str]) -> Self {
        Self::start_with_env(args, &[])
    }

    pub(crate) fn start_with_env(args: &[&str], env: &[(&str, &str)]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
            .envs(env.iter().copied())
            .arg("studio")
            .arg("--no-open")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start the studio");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let port = line
            .split("http://127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| {
                let mut err = String::new();
                let _ = child.stderr.take().unwrap().read_to_string(&mut err);
                panic!("no URL in {line:?}; stderr: {err}")
            });
        Self { child, port }
    }

    pub(crate) fn host(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    /// One request with this server's own Host.
    pub(crate) fn call(&self, method: &str, path: &str, body: &[u8]) -> (u16, Vec<u8>) {
        let host = self.host();
        raw(self.port, method, path, &[("Host", &host)], body)
    }

    pub(crate) fn get(&self, path: &str) -> (u16, Vec<u8>) {
        self.call("GET", path, b"")
    }

    pub(crate) fn post(&self, path: &str, json: &serde_json::Value) -> (u16, Vec<u8>) {
        self.call("POST", path, json.to_string().as_bytes())
    }

    pub(crate) fn post_json(&self, path: &str, json: &serde_json::Value) -> serde_json::Value {
        let (status, body) = self.post(path, json);
        assert_eq!(status, 200, "{path}: {}", String::from_utf8_lossy(&body));
        serde_json::from_slice(&body).unwrap()
    }
}

impl Drop for Studio {
    fn drop(&mut self) {
        let pid = self.child.id().to_string();
        let _ = Command::new("kill").args(["-TERM", &pid]).status();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while std::time::Instant::now() < deadline {
            if !matches!(self.child.try_wait(), Ok(None)) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A raw HTTP/1.1 request (`Connection: close`); the status and body.
pub(crate) fn raw(
    port: u16,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str("\r\n");
    s.write_all(head.as_bytes()).unwrap();
    let _ = s.write_all(body);
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    let split = answer
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("an HTTP answer");
    let head = String::from_utf8_lossy(&answer[..split]).to_string();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    let mut body = answer[split + 4..].to_vec();
    if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = dechunk(&body);
    }
    (status, body)
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let Some(eol) = b.windows(2).position(|w| w == b"\r\n") else {
            return out;
        };
        let n = usize::from_str_radix(String::from_utf8_lossy(&b[..eol]).trim(), 16).unwrap_or(0);
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + n]);
        b = &b[eol + 4 + n..];
    }
}

/// The JSON header and the data of a framed answer.
fn unframe(body: &[u8]) -> (serde_json::Value, &[u8]) {
    let n = u32::from_le_bytes(body[..4].try_into().unwrap()) as usize;
    let header = serde_json::from_slice(&body[4..4 + n]).unwrap();
    (header, &body[(4 + n + 3) & !3..])
}

fn f64s(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn positions(path: &Path) -> Vec<f64> {
    read_mesh(path)
        .positions()
        .iter()
        .flat_map(|p| p.to_array())
        .collect()
}

/// Runs a saved command line (plain words: the test's paths have no
/// spaces) through the binary.
fn run_command_line(line: &str) {
    let words: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(words[0], "meshfilter");
    run_ok(&words[1..]);
}

fn sample_mesh(dir: &Path) -> PathBuf {
    let mesh = dir.join("torus.obj");
    run_ok(&[
        "generate",
        "torus",
        "-o",
        mesh.to_str().unwrap(),
        "--resolution",
        "24",
    ]);
    let noisy = dir.join("noisy.obj");
    run_ok(&[
        "noise",
        mesh.to_str().unwrap(),
        "-o",
        noisy.to_str().unwrap(),
        "--sigma",
        "0.2",
    ]);
    noisy
}

#[test]
fn serves_the_page_its_files_and_the_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = sample_mesh(dir.path());
    let studio = Studio::start(&[
        mesh.to_str().unwrap(),
        "--save-dir",
        dir.path().to_str().unwrap(),
    ]);
    let (status, page) = studio.get("/");
    assert_eq!(status, 200);
    let page = String::from_utf8(page).unwrap();
    assert!(
        page.contains("<canvas id=\"view\"") && page.contains("/app.js"),
        "{page}"
    );
    let info: serde_json::Value = serde_json::from_slice(&studio.get("/api/info").1).unwrap();
    let m = read_mesh(&mesh);
    assert_eq!(info["vertices"], m.vertex_count());
    assert_eq!(info["faces"], m.face_count());
    let (status, body) = studio.get("/api/mesh");
    assert_eq!(status, 200);
    let (header, data) = unframe(&body);
    let (v, t) = (
        m.vertex_count(),
        header["triangles"].as_u64().unwrap() as usize,
    );
    assert_eq!(t, m.faces().map(|f| f.len() - 2).sum::<usize>());
    assert_eq!(data.len(), 12 * v + 16 * t);
    let x0 = f32::from_le_bytes(data[..4].try_into().unwrap());
    assert_eq!(x0, m.positions()[0].x as f32);
}

/// No URL in what the page loads points anywhere but the server itself
/// (the XHTML namespace name three.js passes to createElementNS is an
/// identifier, not a place it fetches from).
#[test]
fn the_page_works_offline() {
    let studio = Studio::start(&[]);
    for path in ["/", "/app.js", "/style.css", "/three.js"] {
        let (status, body) = studio.get(path);
        assert_eq!(status, 200, "{path}");
        let text = String::from_utf8_lossy(&body);
        for scheme in ["http://", "https://"] {
            for (at, _) in text.match_indices(scheme) {
                let rest = &text[at + scheme.len()..];
                let allowed = ["127.0.0.1", "localhost", "www.w3.org/1999/xhtml\""];
                assert!(
                    allowed.iter().any(|a| rest.starts_with(a)),
                    "{path}: external reference {}",
                    &text[at..(at + 60).min(text.len())]
                );
            }
        }
    }
    let (status, licence) = studio.get("/LICENSE-three.txt");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&licence).contains("MIT"));
}

/// With a pool of one thread the studio still answers a live run: its
/// server threads' jobs need the pool's worker, so the command itself
/// must not hold it while it waits for them (it once did, and hung).
#[test]
fn a_live_run_is_answered_with_a_single_worker_thread() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = sample_mesh(dir.path());
    let studio = Studio::start_with_env(&[mesh.to_str().unwrap()], &[("RAYON_NUM_THREADS", "1")]);
    let (port, host) = (studio.port, studio.host());
    let (done, answer) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let body = serde_json::json!({"command": "denoise", "params": {"normal-steps": 3}});
        let _ = done.send(
            raw(
                port,
                "POST",
                "/api/run",
                &[("Host", &host)],
                body.to_string().as_bytes(),
            )
            .0,
        );
    });
    let status = answer
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("the studio answers within a minute");
    assert_eq!(status, 200);
}

/// What the page shows, what Save writes and what the printed command
/// line produces are the same numbers.
#[test]
fn live_results_saved_results_and_the_command_line_agree() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = sample_mesh(dir.path());
    let save = dir.path().join("save");
    std::fs::create_dir(&save).unwrap();
    let studio = Studio::start(&[mesh.to_str().unwrap(), "--save-dir", save.to_str().unwrap()]);
    let requests = [
        serde_json::json!({"command": "smooth", "params": {"steps": 12, "weights": "fujiwara", "nonlinear": true},
            "fixed_vertices": [0, 5, 9], "creases": [[0, 1]], "precision": "f64"}),
        serde_json::json!({"command": "denoise", "params": {"normal-steps": 6, "vertex-steps": 5},
            "fixed_faces": [3, 4], "fixed_vertices": [7], "precision": "f64"}),
        serde_json::json!({"command": "integrate", "params": {"fidelity": 0.1},
            "normal_edits": [{"faces": [0, 1, 2, 3], "axis": [0, 0, 1], "angle": 15}], "precision": "f64"}),
    ];
    for (i, request) in requests.iter().enumerate() {
        let (status, body) = studio.post("/api/run", request);
        assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
        let (header, data) = unframe(&body);
        let live = f64s(data);
        assert!(live.iter().all(|x| x.is_finite()));
        let name = format!("result{i}.obj");
        let mut save_request = request.clone();
        save_request["name"] = name.clone().into();
        let saved = studio.post_json("/api/save", &save_request);
        let line = saved["command"].as_str().unwrap();
        assert_eq!(
            header["command"].as_str().unwrap().split(" -o ").next(),
            line.split(" -o ").next()
        );
        let out = save.join(&name);
        assert_eq!(positions(&out), live, "{line}");
        assert_eq!(
            std::fs::read_to_string(save.join(format!("result{i}-command.txt")))
                .unwrap()
                .trim(),
            line
        );
        // The command line on its own, from a clean slate.
        let kept = std::fs::read(&out).unwrap();
        std::fs::remove_file(&out).unwrap();
        run_command_line(line);
        assert_eq!(std::fs::read(&out).unwrap(), kept, "{line}");
        if !request["fixed_vertices"].is_null() {
            let fix = std::fs::read_to_string(save.join(format!("result{i}-fix.txt"))).unwrap();
            let listed: Vec<u64> = fix
                .lines()
                .filter(|l| !l.starts_with('#'))
                .map(|l| l.parse().unwrap())
                .collect();
            let asked: Vec<u64> = request["fixed_vertices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect();
            assert_eq!(listed, asked);
        }
    }
    // A second save under the same name needs "overwrite".
    let again = serde_json::json!({"command": "smooth", "name": "result0.obj"});
    assert_eq!(studio.post("/api/save", &again).0, 409);
    let mut forced = again.clone();
    forced["overwrite"] = true.into();
    assert_eq!(studio.post("/api/save", &forced).0, 200);
    // The loaded mesh itself is never a save target.
    let (status, _) = studio.post(
        "/api/save",
        &serde_json::json!({"command": "smooth", "name": "noisy.obj", "overwrite": true}),
    );
    assert_eq!(
        status, 200,
        "saving into another folder than the input's is fine"
    );
    let studio2 = Studio::start(&[
        mesh.to_str().unwrap(),
        "--save-dir",
        dir.path().to_str().unwrap(),
    ]);
    let (status, body) = studio2.post(
        "/api/save",
        &serde_json::json!({"command": "smooth", "name": "noisy.obj", "overwrite": true}),
    );
    assert_eq!(status, 409, "{}", String::from_utf8_lossy(&body));
}

/// The built-in demo surface (no MESH): its save copies the surface
/// beside the result, so the command line stands on its own.
#[test]
fn the_demo_surface_is_saved_with_its_result() {
    let save = tempfile::tempdir().unwrap();
    let studio = Studio::start(&["--save-dir", save.path().to_str().unwrap()]);
    let saved = studio.post_json(
        "/api/save",
        &serde_json::json!({"command": "denoise", "name": "clean.ply"}),
    );
    assert!(save.path().join("demo-surface.ply").exists());
    let line = saved["command"].as_str().unwrap();
    assert!(
        line.contains(&save.path().join("demo-surface.ply").display().to_string()),
        "{line}"
    );
    let kept = std::fs::read(save.path().join("clean.ply")).unwrap();
    run_command_line(line);
    assert_eq!(std::fs::read(save.path().join("clean.ply")).unwrap(), kept);
}

#[test]
fn the_transfer_function_is_the_filters() {
    let studio = Studio::start(&[]);
    let t = studio.post_json("/api/transfer", &serde_json::json!({"command": "smooth", "params": {"filter": "laplacian", "lambda": 0.5, "steps": 3}}));
    let k = t["k"].as_array().unwrap();
    let f = t["curves"][0]["f"].as_array().unwrap();
    assert_eq!(k.len(), f.len());
    for (k, f) in k.iter().zip(f) {
        let (k, f) = (k.as_f64().unwrap(), f.as_f64().unwrap());
        assert!((f - (1.0 - 0.5 * k).powi(3)).abs() < 1e-12, "f({k}) = {f}");
    }
    let t = studio.post_json("/api/transfer", &serde_json::json!({"command": "denoise"}));
    assert_eq!(t["curves"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_requests_get_a_4xx_with_a_message_and_the_server_keeps_serving() {
    let save = tempfile::tempdir().unwrap();
    let studio = Studio::start(&[
        "--save-dir",
        save.path().to_str().unwrap(),
        "--max-upload",
        "2K",
    ]);
    let cases: Vec<(&str, &str, Vec<u8>, u16, &str)> = vec![
        (
            "POST",
            "/api/run",
            b"{not json".to_vec(),
            400,
            "malformed JSON",
        ),
        ("POST", "/api/run", b"[1, 2]".to_vec(), 400, "JSON object"),
        (
            "POST",
            "/api/run",
            br#"{"command":"smooth","params":{"output":"/etc/x"}}"#.to_vec(),
            400,
            "unknown parameter",
        ),
        (
            "POST",
            "/api/run",
            br#"{"command":"smooth","params":{"steps":"many"}}"#.to_vec(),
            400,
            "expected an integer",
        ),
        (
            "POST",
            "/api/run",
            br#"{"command":"smooth","fixed_vertices":[99999999]}"#.to_vec(),
            400,
            "out of range",
        ),
        (
            "POST",
            "/api/run",
            br#"{"command":"denoise","fixed_faces":[-3]}"#.to_vec(),
            400,
            "not an index",
        ),
        (
            "POST",
            "/api/run",
            br#"{"command":"smooth","params":{"lambda":-5}}"#.to_vec(),
            400,
            "lambda",
        ),
        (
            "POST",
            "/api/run",
            br#"{"command":"rm"}"#.to_vec(),
            400,
            "unknown command",
        ),
        (
            "POST",
            "/api/save",
            br#"{"command":"smooth","name":"../escape.ply"}"#.to_vec(),
            400,
            "plain file name",
        ),
        (
            "POST",
            "/api/save",
            br#"{"command":"smooth","name":"sub/x.ply"}"#.to_vec(),
            400,
            "plain file name",
        ),
        (
            "POST",
            "/api/save",
            br#"{"command":"smooth","name":"x.obj"}"#.to_vec(),
            400,
            ".ply",
        ),
        (
            "POST",
            "/api/compare",
            b"{}".to_vec(),
            409,
            "run a filter first",
        ),
        ("POST", "/api/upload", vec![b'x'; 5000], 400, "X-File-Name"),
        ("GET", "/api/run", Vec::new(), 405, "POST"),
        ("GET", "/../../etc/passwd", Vec::new(), 404, "no such"),
    ];
    for (method, path, body, status, message) in cases {
        let (got, answer) = studio.call(method, path, &body);
        let text = String::from_utf8_lossy(&answer);
        assert_eq!(
            got,
            status,
            "{method} {path} {}: {text}",
            String::from_utf8_lossy(&body)
        );
        assert!(
            text.contains(message),
            "{path}: expected {message:?} in {text}"
        );
    }
    let host = studio.host();
    let (status, text) = raw(
        studio.port,
        "POST",
        "/api/upload",
        &[("Host", &host), ("X-File-Name", "big.obj")],
        &[b'v'; 5000],
    );
    assert_eq!(status, 413, "{}", String::from_utf8_lossy(&text));
    let (status, text) = raw(
        studio.port,
        "POST",
        "/api/upload",
        &[("Host", &host), ("X-File-Name", "bad.obj")],
        b"v 1 2\nf 1 2 3\n",
    );
    assert_eq!(status, 422, "{}", String::from_utf8_lossy(&text));
    assert!(String::from_utf8_lossy(&text).contains("bad.obj"));
    for (name, value) in [("Origin", "http://evil.example"), ("Origin", "null")] {
        let (status, text) = raw(
            studio.port,
            "POST",
            "/api/run",
            &[("Host", &host), (name, value)],
            br#"{"command":"smooth"}"#,
        );
        assert_eq!(status, 403, "{}", String::from_utf8_lossy(&text));
    }
    let (status, _) = raw(
        studio.port,
        "GET",
        "/api/mesh",
        &[("Host", &host), ("Sec-Fetch-Site", "cross-site")],
        b"",
    );
    assert_eq!(status, 403, "an image tag on another site");
    for h in ["evil.example", "127.0.0.1", "127.0.0.1:1"] {
        let (status, _) = raw(studio.port, "GET", "/api/info", &[("Host", h)], b"");
        assert_eq!(status, 403, "Host {h}");
    }
    let origin = format!("http://{host}");
    let (status, _) = raw(
        studio.port,
        "GET",
        "/api/info",
        &[("Host", &host), ("Origin", &origin)],
        b"",
    );
    assert_eq!(status, 200);
    assert_eq!(studio.get("/api/info").0, 200);
    assert_eq!(
        std::fs::read_dir(save.path()).unwrap().count(),
        0,
        "nothing saved"
    );
}

#[test]
fn uploads_replace_the_mesh_and_stale_pages_are_told() {
    let studio = Studio::start(&[]);
    let host = studio.host();
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    let (status, body) = raw(
        studio.port,
        "POST",
        "/api/upload",
        &[("Host", &host), ("X-File-Name", "tet%20ra.obj")],
        obj,
    );
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
    let info: serde_json::Value = serde_json::from_slice(&studio.get("/api/info").1).unwrap();
    assert_eq!(
        (info["vertices"].as_u64(), info["faces"].as_u64()),
        (Some(4), Some(4))
    );
    assert_eq!(info["name"], "tet ra.obj");
    assert_eq!(info["generation"], 1);
    let (status, _) = studio.post(
        "/api/run",
        &serde_json::json!({"command": "smooth", "generation": 0}),
    );
    assert_eq!(status, 409);
    let (status, body) = studio.post(
        "/api/run",
        &serde_json::json!({"command": "smooth", "generation": 1, "fixed_vertices": [3]}),
    );
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
    let (status, _) = studio.post(
        "/api/run",
        &serde_json::json!({"command": "smooth", "fixed_vertices": [4]}),
    );
    assert_eq!(status, 400, "index 4 is out of range on the new mesh");
}

#[test]
fn a_second_studio_does_not_take_the_first_ones_port() {
    let first = Studio::start(&[]);
    let port = first.port.to_string();
    let o = meshfilter(&["studio", "--no-open", "--port", &port]);
    assert_eq!(o.status.code(), Some(2), "{}", super::common::stderr(&o));
    assert!(super::common::stderr(&o).contains("in use"));
    assert_eq!(first.get("/api/info").0, 200);
}

#[test]
fn ctrl_c_stops_it_and_removes_its_scratch_folder() {
    let mut studio = Studio::start(&[]);
    let info: serde_json::Value = serde_json::from_slice(&studio.get("/api/info").1).unwrap();
    let scratch = PathBuf::from(info["path"].as_str().unwrap())
        .parent()
        .unwrap()
        .to_path_buf();
    assert!(scratch.exists());
    let pid = studio.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let status = studio.child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert!(!scratch.exists(), "{}", scratch.display());
}

/// The listening socket's read timeout (5 s) also bounds accept() on
/// Linux: the studio must still answer after sitting idle for longer.
#[test]
fn the_studio_answers_after_sitting_idle() {
    let studio = Studio::start(&[]);
    assert_eq!(studio.get("/api/info").0, 200);
    std::thread::sleep(std::time::Duration::from_secs(7));
    assert_eq!(studio.get("/api/info").0, 200);
}
