//! The code's layout: no import circle between the files of any crate of
//! the repository. Every `crate::` and `super::` path in a file (braces
//! expanded, comments left out, tests included) is resolved to the file of
//! the module it names; those edges must form no cycle. (A parent naming
//! its child as `child::x` is not such a path: a module and its children
//! are one unit.)

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`["denoise", "scale"]`) → file.
fn modules(src: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(src).unwrap().with_extension("");
                let mut parts: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                if parts.last().is_some_and(|p| p == "mod") {
                    parts.pop();
                }
                if parts == ["lib"] || parts == ["main"] {
                    parts.clear();
                }
                out.insert(parts, path);
            }
        }
    }
    out
}

/// The text without `//` comments (doc comments and their examples
/// included).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Identifier segments after a `crate::`/`super::` prefix at `i`, braces
/// expanded.
fn paths_at(text: &[u8], mut i: usize) -> Vec<Vec<String>> {
    let mut segments = Vec::new();
    loop {
        while i < text.len() && text[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < text.len() && text[i] == b'{' {
            let (mut depth, mut start, mut j) = (0, i + 1, i);
            let mut out = Vec::new();
            while j < text.len() {
                match text[j] {
                    b'{' => depth += 1,
                    b'}' => {
                        depth -= 1;
                        if depth == 0 {
                            out.extend(expand(&segments, &text[start..j]));
                            break;
                        }
                    }
                    b',' if depth == 1 => {
                        out.extend(expand(&segments, &text[start..j]));
                        start = j + 1;
                    }
                    _ => {}
                }
                j += 1;
            }
            return out;
        }
        let start = i;
        while i < text.len() && (text[i].is_ascii_alphanumeric() || text[i] == b'_') {
            i += 1;
        }
        if start == i {
            return vec![segments];
        }
        segments.push(String::from_utf8_lossy(&text[start..i]).into_owned());
        if text[i..].starts_with(b"::") {
            i += 2;
        } else {
            return vec![segments];
        }
    }
}

fn expand(prefix: &[String], item: &[u8]) -> Vec<Vec<String>> {
    let mut padded = item.to_vec();
    padded.push(b' ');
    paths_at(&padded, 0)
        .into_iter()
        .map(|s| prefix.iter().cloned().chain(s).collect())
        .collect()
}

/// The inline modules of a file (`mod tests { … }`): name and byte range.
fn inline_modules(text: &str) -> Vec<(String, std::ops::Range<usize>)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    for (at, _) in text.match_indices("mod ") {
        if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
            continue;
        }
        let rest = &text[at + 4..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let after = rest[name.len()..].trim_start();
        if name.is_empty() || !after.starts_with('{') {
            continue;
        }
        let open = at + 4 + (rest.len() - after.len());
        let mut depth = 0usize;
        for (k, &c) in bytes.iter().enumerate().skip(open) {
            match c {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        out.push((name.clone(), open..k));
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The import edges between the files of the crate in `src`.
fn edges(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = modules(src);
    let mut out: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, file) in &modules {
        let text = code(&std::fs::read_to_string(file).unwrap());
        let bytes = text.as_bytes();
        let inline = inline_modules(&text);
        for (at, _) in text
            .match_indices("crate::")
            .chain(text.match_indices("super::"))
        {
            let before = &bytes[..at];
            if before
                .last()
                .is_some_and(|&c| c.is_ascii_alphanumeric() || c == b'_')
                || before.ends_with(b"::")
            {
                continue;
            }
            // The module the path is written in: the file's, and the
            // inline modules around it.
            let mut here = module.clone();
            here.extend(
                inline
                    .iter()
                    .filter(|(_, r)| r.contains(&at))
                    .map(|(n, _)| n.clone()),
            );
            // `super::super::` climbs twice; `crate::` starts at the root.
            let (mut base, mut i) = if text[at..].starts_with("crate::") {
                (Vec::new(), at + 7)
            } else {
                (here[..here.len().saturating_sub(1)].to_vec(), at + 7)
            };
            while text[i..].starts_with("super::") {
                base.pop();
                i += 7;
            }
            for segments in paths_at(bytes, i) {
                let full: Vec<String> = base
                    .iter()
                    .cloned()
                    .chain(segments.into_iter().filter(|s| s != "self"))
                    .collect();
                let target = (0..=full.len())
                    .rev()
                    .map(|n| full[..n].to_vec())
                    .find(|p| modules.contains_key(p));
                if let Some(t) = target.filter(|t| t != module) {
                    out.entry(module.clone()).or_default().insert(t);
                }
            }
        }
    }
    out
}

/// A cycle of the graph, if any (depth-first search).
fn cycle(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        v: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        path: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(v.clone(), 1);
        path.push(v.clone());
        for w in edges.get(v).into_iter().flatten() {
            match state.get(w) {
                Some(1) => {
                    let from = path.iter().position(|p| p == w).unwrap();
                    return Some(path[from..].to_vec());
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(w, edges, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(v.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in edges.keys() {
        if !state.contains_key(v) {
            if let Some(c) = visit(v, edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_crate_has_an_import_circle_between_its_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let crates = [
        "crates/meshfilter/src",
        "crates/meshfilter-io/src",
        "crates/meshfilter-render/src",
        "crates/meshfilter-cli/src",
        "crates/meshfilter-testkit/src",
        "python/src",
    ];
    for src in crates {
        let graph = edges(&root.join(src));
        if let Some(c) = cycle(&graph) {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            panic!("{src}: import circle {}", names.join(" -> "));
        }
    }
}

#[test]
fn the_checker_finds_a_circle_and_expands_braces() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("a")).unwrap();
    std::fs::write(dir.path().join("lib.rs"), "mod a; mod b;").unwrap();
    std::fs::write(dir.path().join("a/mod.rs"), "use crate::{b::X, c};\n").unwrap();
    std::fs::write(
        dir.path().join("b.rs"),
        "// crate::a\nfn f() { super::a::g() }\n",
    )
    .unwrap();
    let graph = edges(dir.path());
    let c = cycle(&graph).expect("a <-> b");
    assert_eq!(c.len(), 2);
    std::fs::write(dir.path().join("b.rs"), "// crate::a\n").unwrap();
    assert!(cycle(&edges(dir.path())).is_none());
}
