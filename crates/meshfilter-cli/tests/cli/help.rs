//! Help that helps: suggestions for mistyped commands, short flags and
//! MeshLab's names for the common options, every option documented for
//! the flag it is shown with, and the global options after the command's.

use crate::common::*;

#[test]
fn help_of_a_mistyped_command_suggests_the_right_one() {
    let o = meshfilter(&["help", "smoth"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean 'smooth'?"),
        "{}",
        stderr(&o)
    );
    let o = meshfilter(&["help", "xyzzyq"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the commands are: info, convert"),
        "{}",
        stderr(&o)
    );
    // A real command's help still works.
    assert!(run_ok(&["help", "smooth"]).contains("--weights"));
}

#[test]
fn short_flags_and_meshlab_names_mean_the_long_options() {
    let dir = tempfile::tempdir().unwrap();
    let src = meshfilter_testkit::mesh_path("models/suzanne.obj");
    let s = src.to_str().unwrap();
    let (a, b, c) = (
        dir.path().join("a.ply"),
        dir.path().join("b.ply"),
        dir.path().join("c.ply"),
    );
    run_ok(&[
        "smooth",
        s,
        "-q",
        "-o",
        a.to_str().unwrap(),
        "--filter",
        "laplacian",
        "--lambda",
        "0.3",
        "--steps",
        "7",
        "--weights",
        "cotan",
    ]);
    run_ok(&[
        "smooth",
        s,
        "-q",
        "-o",
        b.to_str().unwrap(),
        "-f",
        "laplacian",
        "-l",
        "0.3",
        "-n",
        "7",
        "-w",
        "cotan",
    ]);
    run_ok(&[
        "smooth",
        s,
        "-q",
        "-o",
        c.to_str().unwrap(),
        "-f",
        "laplacian",
        "-l",
        "0.3",
        "--iterations",
        "7",
        "-w",
        "cotan",
    ]);
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    assert_eq!(bytes, std::fs::read(&c).unwrap());
}

#[test]
fn option_help_names_the_right_flags_and_globals_come_last() {
    let denoise = run_ok(&["denoise", "--help"]);
    let flat = denoise.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains("given with --normal-lambdas or --vertex-lambdas"),
        "{denoise}"
    );
    let smooth = run_ok(&["smooth", "--help"]);
    let own = smooth.find("--weights <WEIGHTS>").unwrap();
    let quiet = smooth.find("-q, --quiet").unwrap();
    assert!(own < quiet, "-q is listed before the command's own options");
}

/// Every command, in the order of `meshfilter --help`.
const COMMANDS: [&str; 16] = [
    "info",
    "convert",
    "generate",
    "smooth",
    "normals",
    "denoise",
    "integrate",
    "compare",
    "dual",
    "subdivide",
    "noise",
    "render",
    "demo",
    "spectrum",
    "batch",
    "studio",
];

/// The example lines of every command's `--help`, in order.
fn examples() -> Vec<String> {
    // The studio's examples start a server; dual's and subdivide's name
    // files this test does not make.
    let commands = COMMANDS
        .into_iter()
        .filter(|c| !["dual", "subdivide", "studio"].contains(c));
    let mut out = Vec::new();
    for c in commands {
        let help = run_ok(&[c, "--help"]);
        let start = help
            .find("\nExample")
            .unwrap_or_else(|| panic!("{c} --help has no examples"));
        for line in help[start..].lines().skip(1) {
            if let Some(cmd) = line.strip_prefix("  meshfilter ") {
                out.push(cmd.to_string());
            } else if !line.trim().is_empty() && !line.starts_with("exactly") {
                // Anything else in the section would be a wrapped command.
                assert!(
                    !line.starts_with(' ') || line.trim_start().starts_with('#'),
                    "{c}: an example line is wrapped or not a command: {line:?}"
                );
            }
        }
    }
    out
}

/// Every example is one line of at most 78 characters (so an 80-column
/// terminal never wraps it) and runs as printed, in a folder holding the
/// files it names (copies of a small mesh, its normals, an index file).
#[test]
fn every_help_example_is_one_line_and_runs_as_printed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let src = meshfilter_testkit::mesh_path("models/suzanne.obj");
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_meshfilter"));
    let at = |name: &str| d.join(name).to_str().unwrap().to_string();
    for name in [
        "bunny.obj",
        "noisy.obj",
        "face.obj",
        "part.obj",
        "scan.obj",
        "a.obj",
        "b.obj",
        "clean.obj",
        "Original.obj",
        "out.obj",
    ] {
        std::fs::copy(&src, d.join(name)).unwrap();
    }
    let s = at("part.obj");
    run_ok(&["convert", &s, &at("scan.ply"), "-q"]);
    run_ok(&["convert", &s, &at("part.stl"), "-q"]);
    run_ok(&["convert", &s, &at("knight.off"), "-q"]);
    for n in ["n.ply", "filtered.ply", "edited.ply"] {
        run_ok(&["normals", &s, "-o", &at(n), "-q"]);
    }
    std::fs::write(d.join("fix.txt"), "0\n1\n2\n").unwrap();
    std::fs::create_dir(d.join("scans")).unwrap();
    for n in ["scans/one.ply", "scans/two.ply"] {
        run_ok(&["convert", &s, &at(n), "-q"]);
    }
    let has_jq = std::process::Command::new("jq")
        .arg("--version")
        .output()
        .is_ok();
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let all = examples();
    assert!(all.len() >= 30, "{} examples", all.len());
    for example in all {
        let line = format!("meshfilter {example}");
        assert!(line.len() + 2 <= 78, "longer than 78 columns: {line}");
        // Without jq, the part before the pipe.
        let runnable = match line.split_once(" | jq") {
            Some((head, _)) if !has_jq => head.to_string(),
            _ => line.clone(),
        };
        let o = std::process::Command::new("bash")
            .args(["-o", "pipefail", "-c", &runnable])
            .current_dir(d)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{line}: {}", stderr(&o));
    }
}

/// Every command's `--help`, and the tool's, is checked in as a snapshot
/// (`tests/help/COMMAND.txt`): a change of the help, a default or a figure
/// it quotes shows in review and fails here until it is recorded again
/// with `MESHFILTER_BLESS=1 cargo test -p meshfilter-cli --test cli help`.
#[test]
fn every_help_matches_its_snapshot() {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/help");
    let bless = std::env::var_os("MESHFILTER_BLESS").is_some();
    let commands = std::iter::once("").chain(COMMANDS);
    // Every command `meshfilter --help` lists has its snapshot.
    let top = run_ok(&["--help"]);
    let listed: Vec<&str> = top
        .split("Commands:")
        .nth(1)
        .and_then(|rest| rest.split("Options:").next())
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|&c| c != "help")
        .collect();
    assert_eq!(listed, COMMANDS, "a command without a help snapshot");
    let mut stale = Vec::new();
    for c in commands {
        let mut args: Vec<&str> = vec![c];
        args.retain(|a| !a.is_empty());
        args.push("--help");
        // One width, whatever the terminal.
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_meshfilter"))
            .args(&args)
            .env("COLUMNS", "100")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{c} --help");
        let help = String::from_utf8(o.stdout).unwrap();
        let file = folder.join(format!(
            "{}.txt",
            if c.is_empty() { "meshfilter" } else { c }
        ));
        if bless {
            std::fs::create_dir_all(&folder).unwrap();
            std::fs::write(&file, &help).unwrap();
        } else if std::fs::read_to_string(&file).ok().as_deref() != Some(help.as_str()) {
            stale.push(file.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "help changed (check it, then record it with MESHFILTER_BLESS=1): {stale:?}"
    );
}
