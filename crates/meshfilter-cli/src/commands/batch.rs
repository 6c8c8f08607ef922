//! `meshfilter batch`: one filter over many files, several at a time, with
//! a JSON-lines report. Each file runs the command itself (its flags parsed
//! exactly as `meshfilter OP FILE -o OUT FLAGS` would be), quietly, so a
//! batch result is bit for bit the single command's.
//!
//! No output is lost: every input's output path is decided before any work
//! ([`outputs`]), two inputs that would write the same file are refused
//! (naming both, and `--keep-tree`, which mirrors the input folders), an
//! existing output is replaced only with `--force`, and a row reports
//! success only once its file is on disk. Patterns are matched by the
//! `glob` crate (no exponential backtracking on many `*`).

use crate::args::{BatchArgs, BatchOp, Cli, Command};
use crate::ui::{usage, Ui};
use anyhow::Result;
use clap::Parser;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn run(ui: &Ui, a: BatchArgs) -> Result<()> {
    let inputs = expand(&a.inputs)?;
    if inputs.is_empty() {
        return Err(usage("no mesh files among the inputs"));
    }
    if a.output.exists() && !a.output.is_dir() {
        return Err(usage(format!(
            "output {} is not a folder",
            a.output.display()
        )));
    }
    let op = match a.op {
        BatchOp::Smooth => "smooth",
        BatchOp::Denoise => "denoise",
        BatchOp::Normals => "normals",
        BatchOp::Noise => "noise",
        BatchOp::Integrate => "integrate",
    };
    // The flags are checked once, up front, on the first file's command line.
    check_flags(op, &a.flags)?;
    let outputs = outputs(&inputs, &a.output, op, a.keep_tree)?;
    if !a.force {
        if let Some(existing) = outputs
            .iter()
            .find(|o| std::fs::symlink_metadata(o).is_ok())
        {
            return Err(usage(format!(
                "output {} exists: pass --force to replace existing outputs, or choose another -o folder",
                existing.display()
            )));
        }
    }
    std::fs::create_dir_all(&a.output)?;
    for dir in outputs.iter().filter_map(|o| o.parent()) {
        std::fs::create_dir_all(dir)?;
    }
    let jobs = a.jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let rows: Vec<serde_json::Value> = pool.install(|| {
        inputs
            .par_iter()
            .zip(&outputs)
            .with_max_len(1)
            .map(|(input, output)| one(op, input, output, &a, ui.allow_collapse))
            .collect()
    });
    let failed = rows.iter().filter(|r| !r["error"].is_null()).count();
    for r in &rows {
        println!("{r}");
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} files failed (see the report)", rows.len());
    }
    Ok(())
}

/// Each input's output file in `dir`: its own name (normals: as `.ply`),
/// under the input's folders relative to the inputs' common folder with
/// `keep_tree`. Two inputs with the same output are an error naming both.
fn outputs(inputs: &[PathBuf], dir: &Path, op: &str, keep_tree: bool) -> Result<Vec<PathBuf>> {
    let absolute: Vec<PathBuf> = inputs
        .iter()
        .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
        .collect();
    let common = keep_tree.then(|| common_folder(&absolute));
    let mut seen: std::collections::HashMap<PathBuf, usize> = std::collections::HashMap::new();
    let mut out = Vec::with_capacity(inputs.len());
    for (i, input) in absolute.iter().enumerate() {
        let mut relative = match &common {
            Some(c) => input.strip_prefix(c).map(PathBuf::from).unwrap_or_default(),
            None => input.file_name().map(PathBuf::from).unwrap_or_default(),
        };
        if op == "normals" {
            relative.set_extension("ply");
        }
        let output = dir.join(relative);
        if let Some(&j) = seen.get(&output) {
            return Err(usage(format!(
                "{} and {} would both be written to {}: pass --keep-tree to mirror the input folders in {}, or rename one",
                inputs[j].display(),
                inputs[i].display(),
                output.display(),
                dir.display()
            )));
        }
        seen.insert(output.clone(), i);
        out.push(output);
    }
    Ok(out)
}

/// The deepest folder holding every one of `files` (absolute paths).
fn common_folder(files: &[PathBuf]) -> PathBuf {
    let mut common: Option<PathBuf> = None;
    for f in files {
        let dir = f.parent().unwrap_or(Path::new("/")).to_path_buf();
        common = Some(match common {
            None => dir,
            Some(c) => c
                .components()
                .zip(dir.components())
                .take_while(|(a, b)| a == b)
                .map(|(a, _)| a)
                .collect(),
        });
    }
    common.unwrap_or_default()
}

/// A usage error now rather than one per file.
fn check_flags(op: &str, flags: &[String]) -> Result<()> {
    let mut argv = vec!["meshfilter", op, "in.obj", "-o", "out.obj"];
    argv.extend(flags.iter().map(String::as_str));
    Cli::try_parse_from(&argv).map_err(|e| {
        usage(format!(
            "the flags after -- are not valid for `meshfilter {op}`: {}",
            e.render().to_string().lines().next().unwrap_or_default()
        ))
    })?;
    Ok(())
}

/// Runs the command on one file and returns its report row.
fn one(
    op: &str,
    input: &Path,
    output: &Path,
    a: &BatchArgs,
    allow_collapse: bool,
) -> serde_json::Value {
    let start = Instant::now();
    // What `denoise` chose: the preset (auto, the default) and the scale.
    let mut chosen = super::denoise::Chosen::default();
    let result = (|| -> Result<usize> {
        let vertices = meshfilter_io::read_mesh(input, None)?.mesh.vertex_count();
        let mut argv: Vec<std::ffi::OsString> = vec!["meshfilter".into(), "-q".into(), op.into()];
        argv.push(input.as_os_str().into());
        argv.push("-o".into());
        argv.push(output.as_os_str().into());
        if a.force {
            argv.push("--force".into());
        }
        if allow_collapse {
            argv.push("--allow-collapse".into());
        }
        argv.extend(a.flags.iter().map(Into::into));
        let cli = Cli::try_parse_from(argv)?;
        match cli.command {
            Command::Denoise(d) => {
                let ui = Ui {
                    quiet: true,
                    verbose: false,
                    max_memory: cli.max_memory,
                    allow_collapse: cli.allow_collapse,
                    in_memory: None,
                };
                chosen = super::denoise::run_reporting(&ui, d)?;
            }
            _ => super::run(cli)?,
        }
        // Success means the file is there.
        match std::fs::metadata(output) {
            Ok(m) if m.is_file() && m.len() > 0 => Ok(vertices),
            _ => anyhow::bail!("{}: the output was not written", output.display()),
        }
    })();
    let seconds = start.elapsed().as_secs_f64();
    let (vertices, error) = match result {
        Ok(v) => (Some(v), None),
        Err(e) => (None, Some(format!("{e:#}"))),
    };
    let mut row = serde_json::json!({
        "input": input.display().to_string(),
        "output": output.display().to_string(),
        "vertices": vertices,
        "seconds": seconds,
        "error": error,
    });
    if let Some(c) = chosen.auto {
        row["preset"] = (if c.sharp { "cad" } else { "organic" }).into();
        row["auto_excess_turn"] = c.excess().into();
        row["auto_flat_ratio"] = c.flat_ratio().into();
        if let Some(r) = c.restore {
            row["auto_restore_ratio"] = r.ratio().into();
        }
        row["auto_judged_faces"] = c.judged_faces.into();
    }
    if let Some(s) = chosen.scale {
        row["scale"] = (if s.wide { "wide" } else { "standard" }).into();
        row["scale_discrepancy"] = s.discrepancy().into();
        row["scale_judged_vertices"] = s.judged_vertices.into();
    }
    row
}

/// Files, folders (their mesh files, sorted) and file-name patterns.
fn expand(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in inputs {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
        if p.is_dir() {
            out.extend(mesh_files(p, |_| true)?);
        } else if let Some(pattern) = name.filter(|n| n.contains(['*', '?']) && !p.exists()) {
            let dir = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let pattern = glob::Pattern::new(&pattern)
                .map_err(|e| usage(format!("pattern {}: {e}", p.display())))?;
            out.extend(mesh_files(dir, |n| pattern.matches(n))?);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

fn mesh_files(dir: &Path, keep: impl Fn(&str) -> bool) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && meshfilter_io::Format::from_path(p).is_some())
        .filter(|p| keep(&p.file_name().unwrap_or_default().to_string_lossy()))
        .collect();
    files.sort();
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_stars_match_in_linear_time() {
        let pattern = glob::Pattern::new("*a*a*a*a*a*a*a*b").unwrap();
        let name = "a".repeat(200);
        let start = Instant::now();
        assert!(!pattern.matches(&name));
        assert!(start.elapsed().as_secs_f64() < 0.5);
        assert!(glob::Pattern::new("m??.obj").unwrap().matches("m07.obj"));
    }

    #[test]
    fn outputs_of_the_same_name_are_refused_or_mirrored() {
        let inputs = [PathBuf::from("/d/a/x.off"), PathBuf::from("/d/b/x.off")];
        let e = outputs(&inputs, Path::new("/o"), "smooth", false).unwrap_err();
        assert!(e.to_string().contains("--keep-tree"), "{e}");
        let o = outputs(&inputs, Path::new("/o"), "smooth", true).unwrap();
        assert_eq!(
            o,
            [PathBuf::from("/o/a/x.off"), PathBuf::from("/o/b/x.off")]
        );
        let o = outputs(&inputs[..1], Path::new("/o"), "normals", false).unwrap();
        assert_eq!(o, [PathBuf::from("/o/x.ply")]);
    }
}
