//! The studio's routes: the page and its files, and the JSON/binary API
//! the page drives (see the module docs of [`super`] for the list).

use super::assets;
use super::http::{check_origin, framed, header, json_object, read_body, Reply};
use super::params::RunRequest;
use super::session::Session;
use crate::args::Command;
use crate::ui::Ui;
use tiny_http::{Method, Request};

/// The largest JSON request (picked sets of a large mesh fit easily).
const MAX_JSON: u64 = 64 << 20;

/// Answers one request.
pub fn handle(session: &Session, port: u16, mut request: Request) {
    let reply = match check_origin(&request, port) {
        Err(reply) => reply,
        Ok(()) => route(session, &mut request),
    };
    reply.send(request);
}

fn route(session: &Session, request: &mut Request) -> Reply {
    let url = request.url().to_string();
    let path = url.split('?').next().unwrap_or("");
    let method = request.method().clone();
    if let Some(asset) = assets::find(path) {
        return match method {
            Method::Get | Method::Head => Reply {
                status: 200,
                content_type: asset.content_type,
                body: asset.bytes.to_vec(),
            },
            _ => Reply::error(405, format!("{path} is read with GET")),
        };
    }
    let post = |f: &dyn Fn(&mut Request) -> Reply, request: &mut Request| match method {
        Method::Post => f(request),
        _ => Reply::error(405, format!("{path} takes POST")),
    };
    match path {
        "/api/info" => match method {
            Method::Get => info(session),
            _ => Reply::error(405, "/api/info is read with GET"),
        },
        "/api/knobs" => match method {
            Method::Get => Reply::json(&super::params::knobs_json()),
            _ => Reply::error(405, "/api/knobs is read with GET"),
        },
        "/api/mesh" => match method {
            Method::Get => Reply::binary(session.loaded().display.to_vec()),
            _ => Reply::error(405, "/api/mesh is read with GET"),
        },
        "/api/run" => post(&|r| json_request(session, r, &[], run), request),
        "/api/transfer" => post(&|r| json_request(session, r, &[], transfer), request),
        "/api/plan" => post(&|r| json_request(session, r, &[], plan), request),
        "/api/save" => post(
            &|r| json_request(session, r, &["name", "overwrite", "allow_collapse"], save),
            request,
        ),
        "/api/compare" => post(
            &|_| session.compare().map_or_else(|e| e, |v| Reply::json(&v)),
            request,
        ),
        "/api/upload" => post(&|r| upload(session, r), request),
        _ => Reply::error(404, format!("no such page or API: {path}")),
    }
}

type Handler = fn(&Session, &RunRequest, &serde_json::Map<String, serde_json::Value>) -> Reply;

/// Reads and checks a JSON request, then hands it to `f`.
fn json_request(session: &Session, request: &mut Request, extra: &[&str], f: Handler) -> Reply {
    let body = match read_body(request, MAX_JSON).and_then(|b| json_object(&b)) {
        Ok(body) => body,
        Err(reply) => return reply,
    };
    let loaded = session.loaded();
    match RunRequest::parse(
        &body,
        loaded.mesh.vertex_count(),
        loaded.mesh.face_count(),
        extra,
    ) {
        Ok(r) => f(session, &r, &body),
        Err(reply) => reply,
    }
}

fn info(session: &Session) -> Reply {
    let loaded = session.loaded();
    Reply::json(&serde_json::json!({
        "name": loaded.name,
        "path": loaded.path.display().to_string(),
        "vertices": loaded.mesh.vertex_count(),
        "faces": loaded.mesh.face_count(),
        "generation": loaded.generation,
        "format": loaded.format().extension(),
        "save_dir": session.save_dir.display().to_string(),
        "max_upload": session.max_upload,
        "version": env!("CARGO_PKG_VERSION"),
    }))
}

/// A live run: the framed result ([`framed`]): a JSON header (the
/// request's id, seconds, what changed, the command line), then the
/// positions, float32 or float64 little endian, 3 per vertex.
fn run(
    session: &Session,
    r: &RunRequest,
    body: &serde_json::Map<String, serde_json::Value>,
) -> Reply {
    match session.run(r) {
        Err(reply) => reply,
        Ok(out) => {
            let header = serde_json::json!({
                "id": body.get("id"),
                "generation": session.loaded().generation,
                "seconds": out.seconds,
                "precision": if r.f64 { "f64" } else { "f32" },
                "moved": out.change.moved,
                "max_displacement": out.change.max_displacement,
                "flipped_faces": out.change.flipped_faces,
                "volume_change_percent": out.change.volume_change.map(|v| 100.0 * v),
                "command": out.command,
            });
            let mut data = Vec::with_capacity(out.positions.len() * if r.f64 { 24 } else { 12 });
            for p in &out.positions {
                for c in p.to_array() {
                    match r.f64 {
                        true => data.extend_from_slice(&c.to_le_bytes()),
                        false => data.extend_from_slice(&(c as f32).to_le_bytes()),
                    }
                }
            }
            Reply::binary(framed(&header, &data))
        }
    }
}

/// The plan `denoise` would run with the page's parameters and picked sets
/// ([`Session::plan`]).
fn plan(
    session: &Session,
    r: &RunRequest,
    _: &serde_json::Map<String, serde_json::Value>,
) -> Reply {
    match session.plan(r) {
        Ok(plan) => Reply::json(&plan),
        Err(reply) => reply,
    }
}

/// The transfer functions f(k) of the filters the request would run,
/// sampled on k in [0, 2] (the range of the uniform Laplacian's
/// eigenvalues), from the same filters the command builds.
fn transfer(_: &Session, r: &RunRequest, _: &serde_json::Map<String, serde_json::Value>) -> Reply {
    let mut argv = vec![
        "meshfilter".to_string(),
        r.command.into(),
        "in.ply".into(),
        "-o".into(),
        "out.ply".into(),
    ];
    argv.extend(r.flag_words());
    let cli = match super::session::parse(&argv) {
        Ok(cli) => cli,
        Err(reply) => return reply,
    };
    let ui = Ui {
        quiet: true,
        verbose: false,
        max_memory: None,
        allow_collapse: false,
        in_memory: None,
    };
    let filters = match cli.command {
        Command::Smooth(a) => {
            super::super::shared::build_filter(&a.filter).map(|f| vec![("vertex positions", f)])
        }
        Command::Denoise(a) => super::super::denoise::filters(&ui, &a),
        Command::Integrate(a) if a.integrate == crate::args::IntegrateArg::Steps => {
            super::super::integrate::step_filter(&a).map(|f| vec![("vertex positions", f)])
        }
        _ => Ok(Vec::new()),
    };
    let filters = match filters {
        Ok(f) => f,
        Err(e) => return Reply::error(400, format!("{e:#}")),
    };
    const SAMPLES: usize = 201;
    let k: Vec<f64> = (0..SAMPLES)
        .map(|i| 2.0 * i as f64 / (SAMPLES - 1) as f64)
        .collect();
    let curves: Vec<serde_json::Value> = filters
        .iter()
        .map(|(what, f)| {
            serde_json::json!({
                "signal": what,
                "steps": f.step_count(),
                "f": k.iter().map(|&k| f.transfer(k)).collect::<Vec<_>>(),
            })
        })
        .collect();
    Reply::json(&serde_json::json!({ "k": k, "curves": curves }))
}

fn save(
    session: &Session,
    r: &RunRequest,
    body: &serde_json::Map<String, serde_json::Value>,
) -> Reply {
    let Some(name) = body.get("name").and_then(|n| n.as_str()) else {
        return Reply::error(400, "\"name\": the file name to save the result as");
    };
    let flag = |key: &str| body.get(key).and_then(|o| o.as_bool()).unwrap_or(false);
    session
        .save(r, name, flag("overwrite"), flag("allow_collapse"))
        .map_or_else(|e| e, |v| Reply::json(&v))
}

/// `POST /api/upload` with the file as the body and its name in
/// `X-File-Name` (percent-encoded): the new loaded mesh.
fn upload(session: &Session, request: &mut Request) -> Reply {
    let name = header(request, "X-File-Name").map(percent_decode);
    let Some(name) = name.filter(|n| !n.is_empty()) else {
        return Reply::error(400, "X-File-Name: the uploaded file's name is missing");
    };
    let body = match read_body(request, session.max_upload) {
        Ok(b) => b,
        Err(reply) => return reply,
    };
    match session.upload(&name, &body) {
        Ok(loaded) => Reply::json(&serde_json::json!({
            "name": loaded.name,
            "vertices": loaded.mesh.vertex_count(),
            "faces": loaded.mesh.face_count(),
            "generation": loaded.generation,
        })),
        Err(reply) => reply,
    }
}

/// Decodes `%XX` escapes (invalid ones are kept as they are).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    #[test]
    fn percent_escapes_decode() {
        assert_eq!(super::percent_decode("my%20mesh.obj"), "my mesh.obj");
        assert_eq!(super::percent_decode("a%2"), "a%2");
        assert_eq!(super::percent_decode("%C3%A9.ply"), "é.ply");
    }
}
