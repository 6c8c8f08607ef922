//! `meshfilter batch`: one filter over many files, several at a time, with
//! a JSON-lines report. Each file runs the command itself (its flags parsed
//! exactly as `meshfilter OP FILE -o OUT FLAGS` would be), quietly, so a
//! batch result is bit for bit the single command's.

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
    std::fs::create_dir_all(&a.output)?;
    let jobs = a.jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let rows: Vec<serde_json::Value> = pool.install(|| {
        inputs
            .par_iter()
            .with_max_len(1)
            .map(|input| one(op, input, &a))
            .collect()
    });
    let failed = rows.iter().filter(|r| !r["error"].is_null()).count();
    for r in &rows {
        println!("{r}");
    }
    if failed > 0 {
        if !ui.quiet {
            eprintln!("meshfilter: {failed} of {} files failed", rows.len());
        }
        anyhow::bail!("{failed} of {} files failed (see the report)", rows.len());
    }
    Ok(())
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
fn one(op: &str, input: &Path, a: &BatchArgs) -> serde_json::Value {
    let start = Instant::now();
    let mut name = input.file_name().map(PathBuf::from).unwrap_or_default();
    if op == "normals" {
        name.set_extension("ply");
    }
    let output = a.output.join(name);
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
        argv.extend(a.flags.iter().map(Into::into));
        let cli = Cli::try_parse_from(argv)?;
        match cli.command {
            Command::Denoise(d) => {
                let ui = Ui {
                    quiet: true,
                    verbose: false,
                    max_memory: cli.max_memory,
                    in_memory: None,
                };
                chosen = super::denoise::run_reporting(&ui, d)?;
            }
            _ => super::run(cli)?,
        }
        Ok(vertices)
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
            out.extend(mesh_files(dir, |n| {
                matches(pattern.as_bytes(), n.as_bytes())
            })?);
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

/// Shell-style `*` and `?` matching of a whole file name.
fn matches(pattern: &[u8], name: &[u8]) -> bool {
    match (pattern.first(), name.first()) {
        (None, None) => true,
        (Some(b'*'), _) => {
            matches(&pattern[1..], name) || (!name.is_empty() && matches(pattern, &name[1..]))
        }
        (Some(b'?'), Some(_)) => matches(&pattern[1..], &name[1..]),
        (Some(p), Some(n)) if p == n => matches(&pattern[1..], &name[1..]),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::matches;

    #[test]
    fn file_name_patterns() {
        assert!(matches(b"*.ply", b"scan.ply"));
        assert!(matches(b"m??.obj", b"m07.obj"));
        assert!(!matches(b"*.ply", b"scan.obj"));
        assert!(matches(b"*", b""));
        assert!(!matches(b"a?", b"a"));
    }
}
