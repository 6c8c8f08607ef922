//! The README stays short and true: at most 300 lines, the two commands
//! for a fresh machine first, and every figure it quotes (outside code
//! blocks) found in a page of `docs/`, where the command that measured it
//! is named.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Runs of digits with their decimal marks, ranges and units (`1.41–1.47`,
/// `8.8×`, `2.46°`, `1.43·10⁻²`).
fn figures(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::new();
    for c in text.chars() {
        let part_of =
            c.is_ascii_digit() || (!current.is_empty() && ".,·⁻⁰¹²³⁴⁵⁶⁷⁸⁹–×°%".contains(c));
        if part_of {
            current.push(c);
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    out.extend((!current.is_empty()).then_some(current));
    out
}

#[test]
fn the_readme_is_short_and_its_figures_are_measured_in_docs() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.lines().count() <= 300,
        "README: {} lines",
        readme.lines().count()
    );
    let first_block = readme
        .split("```sh")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    assert_eq!(
        first_block.trim().lines().collect::<Vec<_>>(),
        [
            "cargo run --release -- demo -o demo",
            "cargo test --workspace && scripts/test-python.sh"
        ]
    );
    let prose: String = readme.split("```").step_by(2).collect::<Vec<_>>().join(" ");
    let mut docs = String::new();
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            docs.push_str(&std::fs::read_to_string(path).unwrap());
        }
    }
    let missing: Vec<String> = figures(&prose)
        .into_iter()
        .filter(|f| !docs.contains(f.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "README figures in no docs page: {missing:?}"
    );
}

#[test]
fn figures_are_read_with_their_marks() {
    assert_eq!(
        figures("takes 1.41–1.47 s, 8.8× faster, 2.46° (1.43·10⁻²)."),
        ["1.41–1.47", "8.8×", "2.46°", "1.43·10⁻²"].map(String::from)
    );
}

/// Issue 38, item 2: the README installs the tested versions (`--locked`)
/// and the Python extras its examples need, and those extras exist.
#[test]
fn the_readme_installs_what_was_tested_and_the_extras_exist() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let pyproject = std::fs::read_to_string(root().join("python/pyproject.toml")).unwrap();
    assert!(readme.contains("cargo install --locked --path crates/meshfilter-cli"));
    for extra in ["trimesh", "dask"] {
        assert!(
            readme.contains(&format!("pip install \"./python[{extra}]\"")),
            "{extra}"
        );
        assert!(pyproject.contains(&format!("\n{extra} = [")), "{extra}");
    }
}
