//! Helpers shared by the CLI tests: run the built binary, write inputs, decode outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn meshfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(args)
        .output()
        .expect("run meshfilter")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs meshfilter, asserts success, returns its standard output.
pub fn run_ok(args: &[&str]) -> String {
    let o = meshfilter(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Reads a mesh file the tests wrote, panicking with the reader's error.
pub fn read_mesh(path: impl AsRef<Path>) -> meshfilter::Mesh {
    meshfilter_io::read_mesh(path.as_ref(), None)
        .unwrap_or_else(|e| panic!("{e}"))
        .mesh
}

pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Asserts exit code 1 and a one-line message naming the file and the problem.
pub fn assert_bad_file(path: &Path, expected: &str) {
    let o = meshfilter(&["info", path.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}: {err}", path.display());
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&path.display().to_string()),
        "message must name the file: {err}"
    );
    assert!(err.contains(expected), "expected {expected:?} in: {err}");
}

pub fn ply_binary(vertices: &[[f32; 3]], faces: &[&[i32]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    for v in vertices {
        for c in v {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in faces {
        b.push(f.len() as u8);
        for i in *f {
            b.extend_from_slice(&i.to_le_bytes());
        }
    }
    b
}

pub const TRI: &[[f32; 3]] = &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// Decodes a PNG into (width, height, RGB bytes).
pub fn read_png(path: &Path) -> (usize, usize, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

/// A fan of `n` slightly bumpy triangles around one vertex (valence `n`).
pub fn fan_obj(n: usize) -> Vec<u8> {
    let mut text = String::from("v 0 0 0\n");
    for k in 0..n {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        let bump = 0.001 * ((k * 7919) % 13) as f64 / 13.0;
        text.push_str(&format!("v {} {} {bump}\n", t.cos(), t.sin()));
    }
    for k in 0..n {
        text.push_str(&format!("f 1 {} {}\n", 2 + k, 2 + (k + 1) % n));
    }
    text.into_bytes()
}
