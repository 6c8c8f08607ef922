//! The files of the studio's runs and saves: the index files of the
//! picked sets and the edited normals a command reads, the plain names a
//! save may use, the command line printed for a shell, and the folders
//! uploads live in.

use super::params::RunRequest;
use anyhow::Result;
use glam::{DQuat, DVec3};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::Mesh;
use meshfilter_io::{Format, WriteOptions};
use std::path::{Path, PathBuf};

/// True for a folder of the studio's own uploads (`WORK/upload-N`).
pub(super) fn is_upload_dir(work: &Path, dir: &Path) -> bool {
    dir.parent() == Some(work)
        && dir
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("upload-"))
}

/// The flag and file of each picked set the request holds, named
/// `STEM-fix.txt` and so on in `dir`.
pub(super) fn planned_inputs(
    dir: &Path,
    stem: &str,
    r: &RunRequest,
) -> Vec<(&'static str, PathBuf)> {
    let mut out = Vec::new();
    let mut add = |present: bool, flag: &'static str, suffix: &str| {
        if present {
            out.push((flag, dir.join(format!("{stem}-{suffix}"))));
        }
    };
    add(!r.fixed_vertices.is_empty(), "--fix", "fix.txt");
    add(
        !r.fixed_faces.is_empty() && r.command == "denoise",
        "--fix-faces",
        "fix-faces.txt",
    );
    add(
        !r.creases.is_empty() && r.command != "integrate",
        "--creases",
        "creases.txt",
    );
    add(r.command == "integrate", "--normals", "normals.ply");
    out
}

/// Writes the index files and normals of [`planned_inputs`] (only their
/// names when `names_only`).
pub(super) fn write_inputs(
    dir: &Path,
    stem: &str,
    mesh: &Mesh,
    r: &RunRequest,
    names_only: bool,
) -> Result<Vec<(&'static str, PathBuf)>> {
    let files = planned_inputs(dir, stem, r);
    if names_only {
        return Ok(files);
    }
    for (flag, path) in &files {
        let bytes = match *flag {
            "--fix" => index_lines(r.fixed_vertices.iter().map(|v| v.to_string())),
            "--fix-faces" => index_lines(r.fixed_faces.iter().map(|f| f.to_string())),
            "--creases" => index_lines(r.creases.iter().map(|[a, b]| format!("{a} {b}"))),
            _ => {
                let normals = edited_normals(mesh, r);
                meshfilter_io::serialize_mesh(
                    mesh,
                    Format::Ply,
                    &WriteOptions::default().with_face_normals(&normals),
                )
                .map_err(anyhow::Error::msg)?
            }
        };
        meshfilter_io::write_atomic(path, &bytes)?;
    }
    Ok(files)
}

fn index_lines(lines: impl Iterator<Item = String>) -> Vec<u8> {
    let mut text = String::from("# written by meshfilter studio\n");
    for l in lines {
        text.push_str(&l);
        text.push('\n');
    }
    text.into_bytes()
}

/// The loaded mesh's face normals with the request's rotations applied in
/// order (shape design, paper §12).
pub fn edited_normals(mesh: &Mesh, r: &RunRequest) -> Vec<DVec3> {
    let mut normals = face_normals(mesh);
    for e in &r.normal_edits {
        let axis = DVec3::from_array(e.axis).normalize();
        let q = DQuat::from_axis_angle(axis, e.angle_deg.to_radians());
        for &f in &e.faces {
            normals[f] = q * normals[f];
        }
    }
    normals
}

/// Words joined for a POSIX shell, quoted where needed.
pub fn shell_line(words: &[String]) -> String {
    words
        .iter()
        .map(|w| {
            let plain = !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_./:=,+-@%".contains(c));
            if plain {
                w.clone()
            } else {
                format!("'{}'", w.replace('\'', r"'\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A plain file name: no folder, not hidden, no traversal.
pub fn safe_name(name: &str) -> Result<&str, String> {
    let ok = !name.is_empty()
        && name.len() <= 200
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0', ':'])
        && name.chars().all(|c| !c.is_control());
    match ok {
        true => Ok(name),
        false => Err(format!(
            "{name:?} is not a plain file name (no folders, no leading dot)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_cannot_leave_the_folder() {
        for bad in [
            "",
            "../x.obj",
            "a/b.obj",
            ".hidden.obj",
            "..",
            "c:x.obj",
            "a\\b.obj",
        ] {
            assert!(safe_name(bad).is_err(), "{bad}");
        }
        assert_eq!(safe_name("result 2.obj"), Ok("result 2.obj"));
    }

    #[test]
    fn shell_lines_quote_what_needs_it() {
        let words: Vec<String> = ["meshfilter", "smooth", "my mesh.obj", "-o", "it's.obj"]
            .map(String::from)
            .to_vec();
        assert_eq!(
            shell_line(&words),
            r"meshfilter smooth 'my mesh.obj' -o 'it'\''s.obj'"
        );
    }
}
