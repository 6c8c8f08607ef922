//! `meshfilter studio` under a thousand random or malformed requests: each
//! gets a 2xx or 4xx, the server keeps serving, and nothing is written
//! outside the save folder.

use super::studio::{raw, Studio};

/// A small deterministic generator for the fuzz test.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

/// A thousand random or malformed requests: each gets a 2xx or 4xx, the
/// server still serves afterwards, and nothing is written outside the
/// save folder.
#[test]
fn a_thousand_random_requests() {
    let root = tempfile::tempdir().unwrap();
    let save = root.path().join("save");
    std::fs::create_dir(&save).unwrap();
    let studio = Studio::start(&["--save-dir", save.to_str().unwrap(), "--max-upload", "64K"]);
    let host = studio.host();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let paths = [
        "/",
        "/app.js",
        "/api/info",
        "/api/mesh",
        "/api/run",
        "/api/transfer",
        "/api/save",
        "/api/compare",
        "/api/upload",
        "/api/../../x",
        "/%2e%2e/etc",
        "/api/run?x=1",
        "//",
        "/api/",
    ];
    let methods = ["GET", "POST", "PUT", "DELETE", "HEAD", "OPTIONS"];
    let keys = [
        "steps",
        "lambda",
        "mu",
        "filter",
        "weights",
        "nonlinear",
        "boundary",
        "normal-steps",
        "normal-weights",
        "vertex-steps",
        "range-sigma",
        "integrate",
        "fidelity",
        "rounds",
        "preset",
        "bogus",
        "output",
        "fix",
    ];
    let values = [
        "3",
        "0.5",
        "-0.6",
        "\"taubin\"",
        "\"guided\"",
        "true",
        "false",
        "null",
        "\"../../x\"",
        "[]",
        "{}",
        "1e308",
        "-1",
        "\"\"",
        "\"solve\"",
        "0",
    ];
    let fields = [
        "\"fixed_vertices\":[0,1]",
        "\"fixed_faces\":[2]",
        "\"creases\":[[0,1]]",
        "\"creases\":[[0,0]]",
        "\"fixed_vertices\":[1e9]",
        "\"normal_edits\":[{\"faces\":[0],\"axis\":[1,0,0],\"angle\":10}]",
        "\"name\":\"f.ply\"",
        "\"name\":\"../f.ply\"",
        "\"name\":\"/f.ply\"",
        "\"overwrite\":true",
        "\"precision\":\"f64\"",
        "\"generation\":7",
    ];
    for i in 0..1000 {
        let method = rng.pick(&methods);
        let path = rng.pick(&paths);
        let body: Vec<u8> = match rng.below(4) {
            0 => (0..rng.below(300)).map(|_| rng.next() as u8).collect(),
            1 => Vec::new(),
            _ => {
                let command = rng.pick(&["smooth", "denoise", "integrate", "x"]);
                let mut params = Vec::new();
                for _ in 0..rng.below(3) {
                    params.push(format!("\"{}\":{}", rng.pick(&keys), rng.pick(&values)));
                }
                let mut json = format!(
                    "{{\"command\":\"{command}\",\"params\":{{{}}}",
                    params.join(",")
                );
                for _ in 0..rng.below(3) {
                    json.push(',');
                    json.push_str(rng.pick(&fields));
                }
                json.push('}');
                if rng.below(10) == 0 {
                    json.truncate(rng.below(json.len()));
                }
                json.into_bytes()
            }
        };
        let mut headers: Vec<(&str, &str)> = vec![("Host", &host)];
        match rng.below(12) {
            0 => headers[0] = ("Host", "evil.example"),
            1 => headers.push(("Origin", "http://evil.example")),
            2 => headers.push((
                "X-File-Name",
                rng.pick(&["m.obj", "../m.obj", "m.txt", ".m.ply", "a%2Fb.obj"]),
            )),
            _ => {}
        }
        let (status, answer) = raw(studio.port, method, path, &headers, &body);
        assert!(
            (200..300).contains(&status) || (400..500).contains(&status),
            "request {i}: {method} {path} {}: {status} {}",
            String::from_utf8_lossy(&body),
            String::from_utf8_lossy(&answer)
        );
    }
    assert_eq!(studio.get("/api/info").0, 200);
    let outside: Vec<_> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(outside, ["save"], "files appeared outside --save-dir");
    for entry in std::fs::read_dir(&save).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            name.starts_with("f") || name == "demo-surface.ply",
            "{name}"
        );
    }
}
