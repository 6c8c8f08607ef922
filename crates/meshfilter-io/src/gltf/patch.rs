//! Editing a glTF document's JSON text in place: the byte range of a value
//! at a path, found without re-serialising, and the text with some values
//! replaced, so that a document written back keeps its own bytes
//! everywhere but there.

/// A step of a path into a JSON document.
pub(super) enum Key<'a> {
    Name(&'a str),
    Index(usize),
}

fn skip_ws(t: &[u8], mut i: usize) -> usize {
    while i < t.len() && t[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The end of the JSON value starting at `i` (a string, a number, a
/// literal, or a whole object or array).
fn value_end(t: &[u8], i: usize) -> Option<usize> {
    let string_end = |mut j: usize| -> Option<usize> {
        j += 1;
        while j < t.len() {
            match t[j] {
                b'\\' => j += 2,
                b'"' => return Some(j + 1),
                _ => j += 1,
            }
        }
        None
    };
    match *t.get(i)? {
        b'"' => string_end(i),
        b'{' | b'[' => {
            let mut depth = 0usize;
            let mut j = i;
            while j < t.len() {
                match t[j] {
                    b'"' => {
                        j = string_end(j)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(j + 1);
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            None
        }
        _ => {
            let mut j = i;
            while j < t.len() && !b",}] \t\r\n".contains(&t[j]) {
                j += 1;
            }
            Some(j)
        }
    }
}

/// The byte range of the value at `path` in the JSON text `t`, found
/// without re-serialising anything (so a written-back document keeps its
/// own bytes everywhere else).
pub(super) fn find_value(t: &[u8], path: &[Key]) -> Option<std::ops::Range<usize>> {
    let mut i = skip_ws(t, 0);
    for key in path {
        match key {
            Key::Name(name) => {
                if t.get(i) != Some(&b'{') {
                    return None;
                }
                i += 1;
                loop {
                    i = skip_ws(t, i);
                    if t.get(i) != Some(&b'"') {
                        return None;
                    }
                    let end = value_end(t, i)?;
                    let found = &t[i + 1..end - 1] == name.as_bytes();
                    i = skip_ws(t, end);
                    if t.get(i) != Some(&b':') {
                        return None;
                    }
                    i = skip_ws(t, i + 1);
                    if found {
                        break;
                    }
                    i = skip_ws(t, value_end(t, i)?);
                    if t.get(i) != Some(&b',') {
                        return None;
                    }
                    i += 1;
                }
            }
            Key::Index(k) => {
                if t.get(i) != Some(&b'[') {
                    return None;
                }
                i += 1;
                for _ in 0..*k {
                    i = skip_ws(t, i);
                    i = skip_ws(t, value_end(t, i)?);
                    if t.get(i) != Some(&b',') {
                        return None;
                    }
                    i += 1;
                }
                i = skip_ws(t, i);
            }
        }
    }
    Some(i..value_end(t, i)?)
}

/// `text` with each `(path, new value)` replaced, or `None` when a path is
/// not in it.
pub(super) fn patch(text: &[u8], edits: &[(Vec<Key>, String)]) -> Option<Vec<u8>> {
    let mut spans: Vec<(std::ops::Range<usize>, &str)> = Vec::new();
    for (path, value) in edits {
        spans.push((find_value(text, path)?, value));
    }
    spans.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_vec();
    for (range, value) in spans {
        out.splice(range, value.bytes());
    }
    Some(out)
}
