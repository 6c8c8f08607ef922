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
