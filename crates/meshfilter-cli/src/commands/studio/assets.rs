//! The page's files, built into the binary: the studio needs nothing
//! beside the executable and loads nothing from the network. three.js is
//! vendored from its npm package (`scripts/vendor-three.sh`; MIT licence,
//! served as /LICENSE-three.txt).

/// A file the server hands out as it is.
pub struct Asset {
    pub bytes: &'static [u8],
    pub content_type: &'static str,
}

const ASSETS: [(&str, &[u8], &str); 6] = [
    (
        "/",
        include_bytes!("../../../studio/index.html"),
        "text/html; charset=utf-8",
    ),
    (
        "/index.html",
        include_bytes!("../../../studio/index.html"),
        "text/html; charset=utf-8",
    ),
    (
        "/app.js",
        include_bytes!("../../../studio/app.js"),
        "text/javascript; charset=utf-8",
    ),
    (
        "/style.css",
        include_bytes!("../../../studio/style.css"),
        "text/css; charset=utf-8",
    ),
    (
        "/three.js",
        include_bytes!("../../../studio/three.js"),
        "text/javascript; charset=utf-8",
    ),
    (
        "/LICENSE-three.txt",
        include_bytes!("../../../studio/LICENSE-three.txt"),
        "text/plain; charset=utf-8",
    ),
];

/// The file served at `path`, if any.
pub fn find(path: &str) -> Option<Asset> {
    ASSETS
        .iter()
        .find(|(p, _, _)| *p == path)
        .map(|&(_, bytes, content_type)| Asset {
            bytes,
            content_type,
        })
}
