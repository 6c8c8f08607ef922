//! The HTTP side of the studio: who may talk to it, how much it reads, and
//! how answers are shaped.
//!
//! The server listens on 127.0.0.1 only; that alone does not stop a web
//! page open in the same browser from sending it requests (DNS rebinding,
//! cross-site form posts). So every request must name the server itself in
//! `Host` (`127.0.0.1:PORT` or `localhost:PORT`), and a request that
//! carries an `Origin` must come from `http://` + that host. Bodies are
//! read up to a cap, so an upload cannot exhaust memory, and within a
//! time: every read of a connection waits at most [`READ_TIMEOUT`] and a
//! whole body must arrive within [`BODY_DEADLINE`], so a client that sends
//! headers and then stalls cannot hold a thread of the server.

use std::io::Read;
use std::time::{Duration, Instant};
use tiny_http::{Header, Request, Response};

/// The longest a read or write of a connection waits for the client.
pub const READ_TIMEOUT: Duration = Duration::from_secs(5);
/// The longest a request body may take to arrive.
pub const BODY_DEADLINE: Duration = Duration::from_secs(60);

/// A server on `127.0.0.1:port` (0: a free port) whose connections time
/// out as [`READ_TIMEOUT`] says: the timeouts are set on the listening
/// socket, and accepted sockets inherit them (Linux and the BSDs).
pub fn listen(port: u16) -> Result<tiny_http::Server, Box<dyn std::error::Error + Send + Sync>> {
    let listener = std::net::TcpListener::bind(("127.0.0.1", port))?;
    set_timeouts(&listener, READ_TIMEOUT)?;
    tiny_http::Server::from_listener(listener, None)
}

#[cfg(unix)]
fn set_timeouts(socket: &std::net::TcpListener, timeout: Duration) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    let tv = libc::timeval {
        tv_sec: timeout.as_secs() as libc::time_t,
        tv_usec: timeout.subsec_micros() as libc::suseconds_t,
    };
    for option in [libc::SO_RCVTIMEO, libc::SO_SNDTIMEO] {
        // SAFETY: a valid socket descriptor, and a timeval of the size
        // passed, alive for the call.
        let rc = unsafe {
            libc::setsockopt(
                socket.as_raw_fd(),
                libc::SOL_SOCKET,
                option,
                (&tv as *const libc::timeval).cast(),
                std::mem::size_of::<libc::timeval>() as libc::socklen_t,
            )
        };
        if rc != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

#[cfg(not(unix))]
fn set_timeouts(_: &std::net::TcpListener, _: Duration) -> std::io::Result<()> {
    Ok(())
}

/// An answer: status, content type and body.
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
}

impl Reply {
    /// 200 with a JSON body.
    pub fn json(value: &serde_json::Value) -> Self {
        Self {
            status: 200,
            content_type: "application/json",
            body: value.to_string().into_bytes(),
        }
    }

    /// An error: `status` with `{"error": message}`.
    pub fn error(status: u16, message: impl Into<String>) -> Self {
        Self {
            status,
            content_type: "application/json",
            body: serde_json::json!({ "error": message.into() })
                .to_string()
                .into_bytes(),
        }
    }

    /// 200 with binary data (see [`framed`]).
    pub fn binary(body: Vec<u8>) -> Self {
        Self {
            status: 200,
            content_type: "application/octet-stream",
            body,
        }
    }

    /// Sends the reply; a client that went away is not an error.
    pub fn send(self, request: Request) {
        let mut response = Response::from_data(self.body).with_status_code(self.status);
        for (name, value) in [
            ("Content-Type", self.content_type),
            ("Cache-Control", "no-store"),
            ("X-Content-Type-Options", "nosniff"),
            // The page loads nothing from elsewhere, and no other page may
            // frame it.
            (
                "Content-Security-Policy",
                "default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'",
            ),
        ] {
            if let Ok(h) = Header::from_bytes(name.as_bytes(), value.as_bytes()) {
                response.add_header(h);
            }
        }
        let _ = request.respond(response);
    }
}

/// A JSON header, then binary data: `u32` length of the JSON (little
/// endian), the JSON, zero padding to a multiple of 4 bytes, then `data`.
/// The page reads the header with `TextDecoder` and the data as a typed
/// array on the same buffer.
pub fn framed(header: &serde_json::Value, data: &[u8]) -> Vec<u8> {
    let json = header.to_string().into_bytes();
    let mut out = Vec::with_capacity(4 + json.len() + 3 + data.len());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    while out.len() % 4 != 0 {
        out.push(0);
    }
    out.extend_from_slice(data);
    out
}

/// The value of header `name`, if present and valid text.
pub fn header<'a>(request: &'a Request, name: &str) -> Option<&'a str> {
    request
        .headers()
        .iter()
        .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name))
        .map(|h| h.value.as_str())
}

/// Refuses requests not addressed to this server by its own name, and
/// cross-origin ones (see the module docs).
pub fn check_origin(request: &Request, port: u16) -> Result<(), Reply> {
    let own = [format!("127.0.0.1:{port}"), format!("localhost:{port}")];
    let host = header(request, "Host").unwrap_or("");
    if !own.iter().any(|h| h.eq_ignore_ascii_case(host)) {
        return Err(Reply::error(
            403,
            format!("Host {host:?} is not this server (127.0.0.1:{port})"),
        ));
    }
    // Browsers mark what another site makes them send (fetches, forms,
    // images, scripts), with or without an Origin.
    if header(request, "Sec-Fetch-Site").is_some_and(|s| s.eq_ignore_ascii_case("cross-site")) {
        return Err(Reply::error(
            403,
            "cross-site requests are refused: only the studio's own page may use it",
        ));
    }
    if let Some(origin) = header(request, "Origin") {
        if !own
            .iter()
            .any(|h| origin.eq_ignore_ascii_case(&format!("http://{h}")))
        {
            return Err(Reply::error(
                403,
                format!(
                    "requests from {origin:?} are refused: only the studio's own page may use it"
                ),
            ));
        }
    }
    Ok(())
}

/// Reads the body, refusing more than `cap` bytes (413).
pub fn read_body(request: &mut Request, cap: u64) -> Result<Vec<u8>, Reply> {
    let too_large = || {
        Reply::error(
            413,
            format!("the request body is larger than the limit of {cap} bytes (meshfilter studio --max-upload)"),
        )
    };
    if request.body_length().is_some_and(|n| n as u64 > cap) {
        return Err(too_large());
    }
    let mut body = Vec::new();
    let start = Instant::now();
    let mut reader = request.as_reader().take(cap + 1);
    let mut chunk = vec![0u8; 1 << 16];
    loop {
        if start.elapsed() > BODY_DEADLINE {
            return Err(Reply::error(
                408,
                format!(
                    "the request body did not arrive within {} s",
                    BODY_DEADLINE.as_secs()
                ),
            ));
        }
        match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => body.extend_from_slice(&chunk[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return Err(Reply::error(
                    408,
                    format!(
                        "the request body stalled (nothing for {} s)",
                        READ_TIMEOUT.as_secs()
                    ),
                ))
            }
            Err(e) => {
                return Err(Reply::error(
                    400,
                    format!("could not read the request body: {e}"),
                ))
            }
        }
        if body.len() as u64 > cap {
            return Err(too_large());
        }
    }
    if request.body_length().is_some_and(|n| body.len() < n) {
        return Err(Reply::error(
            400,
            "the request body ended before its Content-Length",
        ));
    }
    Ok(body)
}

/// Parses a JSON object body.
pub fn json_object(body: &[u8]) -> Result<serde_json::Map<String, serde_json::Value>, Reply> {
    match serde_json::from_slice::<serde_json::Value>(body) {
        Ok(serde_json::Value::Object(map)) => Ok(map),
        Ok(_) => Err(Reply::error(400, "the request body must be a JSON object")),
        Err(e) => Err(Reply::error(400, format!("malformed JSON: {e}"))),
    }
}
