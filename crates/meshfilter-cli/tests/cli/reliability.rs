//! Regression tests for defects a production pipeline would hit once in a
//! million runs: values a format cannot hold, element counts that cannot
//! fit the file, tiny meshes, signals during a write, unwritable folders,
//! an output that is the input under another name, and messages that name
//! what was written.

use super::common::{meshfilter, stderr, write};

#[test]
fn binary_stl_refuses_coordinates_beyond_f32_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let src = write(
        dir.path(),
        "tri_1e39.obj",
        b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let out = dir.path().join("tri.stl");
    let o = meshfilter(&["convert", src.to_str().unwrap(), out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("tri.stl") && err.contains("vertex 1"), "{err}");
    assert!(
        err.contains("1e39") && err.contains("3.4028235e38"),
        "{err}"
    );
    assert!(!out.exists(), "nothing may be written");
    // Ascii STL holds doubles, and reads back.
    let o = meshfilter(&[
        "convert",
        src.to_str().unwrap(),
        out.to_str().unwrap(),
        "--ascii",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = meshfilter(&["info", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_mesh_below_the_smallest_size_is_refused_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let src = write(
        dir.path(),
        "tiny.obj",
        b"v 0 0 0\nv 1e-80 0 0\nv 0 1e-80 0\nf 1 2 3\n",
    );
    for cmd in ["info", "smooth"] {
        let out = dir.path().join("out.obj");
        let mut args = vec![cmd, src.to_str().unwrap()];
        if cmd != "info" {
            args.extend(["-o", out.to_str().unwrap()]);
        }
        let o = meshfilter(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {err}");
        assert!(
            err.contains("tiny.obj") && err.contains("1e-60"),
            "{cmd}: {err}"
        );
    }
}

const ASCII_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
const ASCII_BODY: &str = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

#[test]
fn an_empty_element_with_a_huge_count_is_skipped_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{ASCII_HEADER}element junk 4000000000\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n{ASCII_BODY}"
    );
    let src = write(dir.path(), "junk.ply", text.as_bytes());
    let start = std::time::Instant::now();
    let o = meshfilter(&["info", src.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
}

#[test]
fn an_element_count_that_cannot_fit_the_file_names_its_header_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{ASCII_HEADER}element face 4000000000\nproperty list uchar int vertex_indices\nend_header\n{ASCII_BODY}"
    );
    let src = write(dir.path(), "count.ply", text.as_bytes());
    let start = std::time::Instant::now();
    let o = meshfilter(&["info", src.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("count.ply: line 7:") && err.contains("4000000000"),
        "{err}"
    );
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
    // A header error names the line of the element it is about.
    let text = format!("{ASCII_HEADER}element face 1\nend_header\n{ASCII_BODY}");
    let src = write(dir.path(), "nolist.ply", text.as_bytes());
    let err = stderr(&meshfilter(&["info", src.to_str().unwrap()]));
    assert!(err.contains("nolist.ply: line 7:"), "{err}");
}

#[test]
fn negative_indices_are_shown_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let ply = format!(
        "{ASCII_HEADER}element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -4\n"
    );
    let binary = super::common::ply_binary(super::common::TRI, &[&[0, -4, 1]]);
    let files: [(&str, &[u8], &str); 3] = [
        (
            "neg.ply",
            ply.as_bytes(),
            "line 13: face 0: vertex index -4 is out of range",
        ),
        (
            "neg.off",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -4\n",
            "line 6: face 0: vertex index -4 is out of range",
        ),
        (
            "negb.ply",
            &binary,
            ": face 0: vertex index -4 is out of range",
        ),
    ];
    for (name, bytes, expected) in files {
        let src = write(dir.path(), name, bytes);
        super::common::assert_bad_file(&src, expected);
        let err = stderr(&meshfilter(&["info", src.to_str().unwrap()]));
        assert!(!err.contains("18446744073709551612"), "{err}");
    }
}

#[test]
fn every_reader_error_names_a_line_or_byte() {
    let dir = tempfile::tempdir().unwrap();
    let header = |face_extra: &str, ty: &str| {
        format!("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty {ty} x\nproperty {ty} y\nproperty {ty} z\nelement face 1\nproperty list uchar int vertex_indices\n{face_extra}end_header\n")
    };
    // A face element with a property after the index list, an index out of range.
    let mut faces = header("property uchar red\n", "float").into_bytes();
    for c in super::common::TRI.iter().flatten() {
        faces.extend_from_slice(&c.to_le_bytes());
    }
    faces.push(3);
    for i in [0i32, 1, 7] {
        faces.extend_from_slice(&i.to_le_bytes());
    }
    faces.push(9);
    let at = faces.len() - 5;
    let src = write(dir.path(), "faceprop.ply", &faces);
    super::common::assert_bad_file(
        &src,
        &format!("byte {at}: face 0: vertex index 7 is out of range"),
    );
    // A double coordinate beyond ±1e75.
    let mut huge = header("", "double").into_bytes();
    let start = huge.len();
    for c in [0.0f64, 0.0, 0.0, 1e76, 0.0, 0.0, 0.0, 1.0, 0.0] {
        huge.extend_from_slice(&c.to_le_bytes());
    }
    huge.push(3);
    for i in [0i32, 1, 2] {
        huge.extend_from_slice(&i.to_le_bytes());
    }
    let src = write(dir.path(), "huge.ply", &huge);
    super::common::assert_bad_file(
        &src,
        &format!(
            "byte {}: expected x coordinate of vertex 1 within the supported ±1e75",
            start + 24
        ),
    );
    for (name, text, expected) in [
        ("huge.off", "OFF\n3 1 0\n0 0 0\n1e76 0 0\n0 1 0\n3 0 1 2\n", "line 4:"),
        ("huge.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e76 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n", "line 5:"),
    ] {
        let src = write(dir.path(), name, text.as_bytes());
        super::common::assert_bad_file(&src, expected);
    }
}

#[test]
fn a_filter_certain_to_overflow_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/cube.off");
    let out = dir.path().join("out.off");
    let (s, o) = (src.to_str().unwrap(), out.to_str().unwrap());
    for args in [
        vec!["smooth", s, "--mu", "-1e300", "-o", o],
        vec![
            "smooth",
            s,
            "--filter",
            "list",
            "--lambdas",
            "1e200,1e200",
            "-o",
            o,
        ],
        vec![
            "denoise",
            s,
            "--vertex-filter",
            "taubin",
            "--vertex-mu",
            "-1e300",
            "-o",
            o,
        ],
        vec![
            "normals",
            s,
            "--normal-filter",
            "taubin",
            "--normal-mu",
            "-1e300",
            "-o",
            o,
        ],
    ] {
        let r = meshfilter(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("overflow"), "{err}");
    }
}

/// Files in `dir` whose name ends in `.tmp`.
fn temporaries(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_signal_during_a_write_removes_the_temporary_file() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("torus.ply");
    let b = big.to_str().unwrap();
    super::common::run_ok(&["generate", "torus", "--resolution", "1200", "-o", b]);
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("torus.obj");
    for (signal, status) in [(libc_signal::TERM, 143), (libc_signal::INT, 130)] {
        // Wait for the temporary file to appear, then signal: the write is
        // in progress (an ascii OBJ of 1.4M vertices takes a while).
        let mut caught = false;
        for _attempt in 0..5 {
            let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_meshfilter"))
                .args(["convert", b, out.to_str().unwrap(), "--force"])
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap();
            let start = std::time::Instant::now();
            while temporaries(&out_dir).is_empty() && start.elapsed().as_secs() < 60 {
                if child.try_wait().unwrap().is_some() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_micros(200));
            }
            let in_write = !temporaries(&out_dir).is_empty();
            let _ = std::process::Command::new("kill")
                .args([format!("-{signal}"), child.id().to_string()])
                .status();
            let exit = child.wait().unwrap();
            assert!(
                temporaries(&out_dir).is_empty(),
                "left {:?}",
                temporaries(&out_dir)
            );
            if in_write && exit.code() == Some(status) {
                assert!(
                    !out.exists(),
                    "an interrupted write must not leave an output"
                );
                caught = true;
                break;
            }
            assert!(exit.code().is_some() || exit.signal().is_some());
            let _ = std::fs::remove_file(&out);
        }
        assert!(caught, "never interrupted a write with SIG{signal}");
    }
}

/// Signal names for `kill`.
mod libc_signal {
    pub const TERM: &str = "TERM";
    pub const INT: &str = "INT";
}

#[test]
fn an_unwritable_output_folder_is_found_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let s = src.to_str().unwrap();
    // /proc refuses new files even for root; a folder without write
    // permission does too, unless the tests run as root.
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    let mut perms = std::fs::metadata(&locked).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o555);
    std::fs::set_permissions(&locked, perms).unwrap();
    let root = std::fs::write(locked.join("probe"), b"").is_ok();
    let mut outputs = vec!["/proc/meshfilter-out.ply".to_string()];
    if !root {
        outputs.push(locked.join("out.ply").to_string_lossy().into_owned());
    }
    for out in outputs {
        let o = meshfilter(&["denoise", s, "--normal-steps", "3000", "-o", &out]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(&format!("cannot write {out}")), "{err}");
        // Nothing was computed: no report of the work on stdout.
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

#[test]
fn standard_input_or_a_hard_link_is_never_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/cube.off");
    let input = dir.path().join("in.off");
    std::fs::copy(&src, &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let i = input.to_str().unwrap();
    // `smooth - -o in.off < in.off`
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(["smooth", "-", "--input-format", "off", "-o", i])
        .stdin(std::fs::File::open(&input).unwrap())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("standard input"), "{err}");
    // A hard link to the input.
    let link = dir.path().join("link.off");
    std::fs::hard_link(&input, &link).unwrap();
    let o = meshfilter(&["smooth", link.to_str().unwrap(), "-o", i]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(&input).unwrap(), before);
    // With --force it is the user's choice.
    let o = meshfilter(&[
        "smooth",
        link.to_str().unwrap(),
        "-o",
        i,
        "--force",
        "--allow-collapse",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_job_beyond_the_memory_limit_is_refused_with_an_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/suzanne.obj");
    let out = dir.path().join("out.ply");
    let (s, o) = (src.to_str().unwrap(), out.to_str().unwrap());
    let normals = dir.path().join("normals.ply");
    let n = normals.to_str().unwrap();
    super::common::run_ok(&["normals", s, "-o", n]);
    for cmd in ["smooth", "denoise", "normals", "integrate", "noise"] {
        let mut args = vec![cmd, s, "-o", o, "--max-memory", "64K"];
        if cmd == "integrate" {
            args.extend(["--normals", n]);
        }
        if cmd == "noise" {
            args.extend(["--sigma", "0.1"]);
        }
        let r = meshfilter(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(1), "{cmd}: {err}");
        assert!(
            err.contains("needs about") && err.contains("--max-memory"),
            "{err}"
        );
        assert!(!out.exists());
    }
    let r = meshfilter(&["smooth", s, "-o", o, "--max-memory", "1G"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let r = meshfilter(&["smooth", s, "-o", o, "--max-memory", "lots", "--force"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
}

#[test]
fn an_output_over_any_other_input_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/suzanne.obj");
    let s = src.to_str().unwrap();
    // A --fix file that is itself a mesh (its vertices are matched by
    // position), and a normals file for integrate.
    let fix = dir.path().join("anchors.ply");
    super::common::run_ok(&["convert", s, fix.to_str().unwrap(), "-q"]);
    let normals = dir.path().join("normals.ply");
    super::common::run_ok(&["normals", s, "-o", normals.to_str().unwrap(), "-q"]);
    let (f, n) = (fix.to_str().unwrap(), normals.to_str().unwrap());
    let before = std::fs::read(&fix).unwrap();
    for args in [
        vec!["smooth", s, "--fix", f, "-o", f],
        vec!["denoise", s, "--fix", f, "-o", f],
        vec!["integrate", s, "--normals", n, "--fix", f, "-o", f],
        vec!["integrate", s, "--normals", n, "-o", n],
    ] {
        let o = meshfilter(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("is the input file"), "{err}");
    }
    assert_eq!(std::fs::read(&fix).unwrap(), before);
}

/// Output piped into a reader that stops early (`meshfilter info m | head
/// -1`): the command ends quietly, killed by SIGPIPE as other Unix tools
/// are, instead of panicking at a failed print (it did, with a backtrace).
#[test]
fn a_closed_output_pipe_ends_the_command_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    let mesh = meshfilter_testkit::mesh_path("models/spot.obj");
    let mut child = Command::new(env!("CARGO_BIN_EXE_meshfilter"))
        .args(["compare", mesh.to_str().unwrap(), mesh.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader is gone before the command prints its first line.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        out.status.success() || out.status.signal() == Some(13),
        "{:?}: {err}",
        out.status
    );
}
