//! `meshfilter studio`: the paper's interactive design tool (Fig. 8) as a
//! local web application driven by the library.
//!
//! The server (tiny_http, blocking, a few threads) serves one page
//! ([`assets`]) and an API ([`api`]):
//!
//! | route | what |
//! |---|---|
//! | `GET /api/info` | the loaded mesh's name and counts, the save folder, the upload cap |
//! | `GET /api/knobs` | the parameters the page may set per command: name, label, type, range, choices |
//! | `GET /api/mesh` | the mesh to draw: float32 positions, triangles, triangle → face |
//! | `POST /api/plan` | the plan `denoise` would run with the page's parameters and picked sets (the JSON of `meshfilter denoise --plan`) |
//! | `POST /api/run` | run smooth / denoise / integrate with the page's parameters and picked sets; the new positions (float32, or float64 with `"precision": "f64"`) |
//! | `POST /api/transfer` | the transfer functions f(k) of the filters that run would use |
//! | `POST /api/compare` | `compare`'s metrics of the last result against the loaded mesh |
//! | `POST /api/save` | the same run for real into `--save-dir`, with the picked sets as index files and the command line that reproduces it |
//! | `POST /api/upload` | load another mesh (body: the file; `X-File-Name`) |
//!
//! Security ([`http`], [`params`], [`session`]): 127.0.0.1 only, own Host
//! and Origin only, bodies capped in size and time, parameters typed and
//! range-checked (never a command-line word of their own, never a path),
//! writes only inside the save folder under plain file names and never
//! through a symbolic link, runs cancelled by newer ones and bounded in
//! time.

mod api;
mod assets;
mod files;
mod http;
mod params;
mod session;

use crate::args::StudioArgs;
use crate::ui::{usage, Ui};
use anyhow::{Context, Result};
use std::io::Write;

/// Threads answering requests: runs take turns anyway (at most two threads
/// hold one: the run computing and the newest waiting), the others serve
/// files and refuse bad requests meanwhile, and a client that stalls
/// holds one for at most [`http::READ_TIMEOUT`] per read.
const THREADS: usize = 8;

pub fn run(ui: &Ui, a: StudioArgs) -> Result<()> {
    if !a.save_dir.is_dir() {
        return Err(usage(format!(
            "--save-dir {}: no such folder",
            a.save_dir.display()
        )));
    }
    let save_dir = a
        .save_dir
        .canonicalize()
        .with_context(|| format!("{}", a.save_dir.display()))?;
    let work = tempfile::Builder::new()
        .prefix("meshfilter-studio-")
        .tempdir()
        .context("cannot create the studio's scratch folder")?;
    crate::signals::remove_on_exit(work.path().to_path_buf());
    let session = session::Session::open(
        ui,
        a.mesh.as_deref(),
        a.input_format.clone(),
        work.path().to_path_buf(),
        save_dir,
        a.max_upload,
        std::time::Duration::from_secs_f64(a.time_limit),
    )?;
    let port = a.port.unwrap_or(0);
    let server = http::listen(port).map_err(|e| {
        let taken = format!("{e}").to_lowercase().contains("in use");
        match (a.port, taken) {
            (Some(p), true) => usage(format!(
                "port {p} is in use (another studio?): choose another --port, or leave it out for a free one"
            )),
            _ => anyhow::anyhow!("cannot listen on 127.0.0.1:{port}: {e}"),
        }
    })?;
    let port = server
        .server_addr()
        .to_ip()
        .map(|addr| addr.port())
        .context("the server has no TCP address")?;
    let url = format!("http://127.0.0.1:{port}/");
    let loaded = session.loaded();
    println!(
        "meshfilter studio: {url}  ({}, {} vertices, {} faces; saving into {}; Ctrl-C stops it)",
        loaded.name,
        loaded.mesh.vertex_count(),
        loaded.mesh.face_count(),
        session.save_dir.display()
    );
    let _ = std::io::stdout().flush();
    if !a.no_open {
        open_browser(ui, &url);
    }
    let session = &session;
    let server = &server;
    let stopped = std::sync::Mutex::new(None);
    let stopped = &stopped;
    std::thread::scope(|s| {
        // The listening socket carries the read timeout that accepted
        // connections inherit, and on Linux accept() honours it too: with
        // no new connection for READ_TIMEOUT it fails, and tiny_http's
        // accept thread stops for good. A connection every second keeps
        // accept() from ever waiting that long.
        s.spawn(move || loop {
            std::thread::sleep(http::READ_TIMEOUT / 5);
            if stopped.lock().map_or(true, |s| s.is_some()) {
                break;
            }
            let _ = std::net::TcpStream::connect(("127.0.0.1", port));
        });
        for _ in 0..THREADS {
            s.spawn(move || {
                loop {
                    match server.recv() {
                        Ok(request) => api::handle(session, port, request),
                        Err(e) => {
                            // The accept thread stopped: say so and stop,
                            // rather than live on without a listener.
                            if let Ok(mut s) = stopped.lock() {
                                s.get_or_insert_with(|| e.to_string());
                            }
                            for _ in 0..THREADS {
                                server.unblock();
                            }
                            break;
                        }
                    }
                }
            });
        }
    });
    match stopped.lock().ok().and_then(|s| s.clone()) {
        Some(e) => anyhow::bail!("the studio stopped listening on {url}: {e}"),
        None => Ok(()),
    }
}

/// Opens `url` in the desktop's browser; only a warning when there is none.
fn open_browser(ui: &Ui, url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    let started = std::process::Command::new(opener)
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if started.is_err() {
        ui.warn(&format!(
            "could not start a browser ({opener}): open {url} yourself"
        ));
    }
}
