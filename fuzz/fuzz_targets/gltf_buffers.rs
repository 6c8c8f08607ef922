//! Fuzzes the glTF reader's external buffers: a document (raw bytes, or a
//! skeleton whose buffer URI, byte length, accessor count and component
//! type come from the input) in a folder holding fuzzed buffer files, one
//! in a subfolder and one *outside* the folder. Reading must give a
//! located error or a mesh that passes `check_mesh`, never a panic or a
//! hang, within a 1 MiB memory limit; a URI that leads out of the folder
//! (`..`, absolute, a scheme) must be refused.
#![no_main]
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

/// The files a case may write, relative to the glTF file's folder.
const NAMES: [&str; 4] = ["a.bin", "b%20c.bin", "sub/d.bin", "../outside.bin"];

#[derive(Debug, Arbitrary)]
enum Document<'a> {
    Raw(&'a [u8]),
    Skeleton {
        uri: &'a str,
        byte_length: u32,
        count: u16,
        component: u16,
    },
}

#[derive(Debug, Arbitrary)]
struct Case<'a> {
    document: Document<'a>,
    files: Vec<(u8, &'a [u8])>,
}

fuzz_target!(|case: Case| {
    let root = tempfile::tempdir().expect("a scratch folder");
    let dir = root.path().join("model");
    std::fs::create_dir_all(dir.join("sub")).expect("folders");
    for (name, bytes) in &case.files {
        let name = NAMES[*name as usize % NAMES.len()].replace("%20", " ");
        let _ = std::fs::write(dir.join(name), bytes);
    }
    let document = match &case.document {
        Document::Raw(bytes) => bytes.to_vec(),
        Document::Skeleton {
            uri,
            byte_length,
            count,
            component,
        } => format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":{},"byteLength":{byte_length}}}],
"bufferViews":[{{"buffer":0,"byteLength":{byte_length}}}],
"accessors":[{{"bufferView":0,"componentType":{component},"count":{count},"type":"VEC3"}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#,
            serde_json_string(uri)
        )
        .into_bytes(),
    };
    let file = dir.join("m.gltf");
    std::fs::write(&file, &document).expect("the document");
    let limits = meshfilter_io::ReadLimits::with_max_bytes(1 << 20);
    let read = meshfilter_io::read_mesh_with(&file, None, &limits);
    if let Document::Skeleton { uri, .. } = &case.document {
        if leaves_the_folder(uri) {
            assert!(read.is_err(), "{uri:?} was followed out of the folder");
        }
    }
    if let Ok(f) = read {
        meshfilter_testkit::check_mesh(&f.mesh);
    }
});

/// A JSON string literal of `s`.
fn serde_json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// True for a URI that names a file outside its folder as written (after
/// `%XX` decoding): absolute, with a scheme, or with a `..` component.
fn leaves_the_folder(uri: &str) -> bool {
    let decoded = uri.replace("%2e", ".").replace("%2E", ".").replace("%2f", "/").replace("%2F", "/");
    !uri.starts_with("data:")
        && (Path::new(&decoded).is_absolute()
            || decoded.split(['/', '\\']).any(|c| c == "..")
            || decoded.contains(':'))
}
