//! Shared helpers of the text readers: line iteration with line numbers,
//! whitespace tokens, and exact number parsing.
//!
//! Coordinates are parsed by the standard library's correctly rounded `f64`
//! parser, so a number written in shortest round-trip form reads back
//! bit-identical. Integers are parsed by hand (the hot path of face lists).

use crate::error::{show, At, FormatError};
use meshfilter::mesh::MAX_COORDINATE;

/// Iterates over the lines of `bytes` as `(line_number, line)` with the line
/// ending (`\n` or `\r\n`) removed.
pub(crate) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    // A UTF-8 byte-order mark (written by some Windows editors) is not
    // part of the first line.
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix(b"\r").unwrap_or(l)))
}

/// Whitespace-separated tokens of one line.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// Parses a finite `f64`; NaN and infinities are errors naming the line.
pub(crate) fn parse_coordinate(
    tok: Option<&[u8]>,
    line: usize,
    what: &str,
) -> Result<f64, FormatError> {
    let Some(tok) = tok else {
        return Err(FormatError::syntax(At::Line(line), what, "end of line"));
    };
    let v = std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .ok_or_else(|| FormatError::syntax(At::Line(line), what, show(tok)))?;
    if !v.is_finite() {
        return Err(FormatError::syntax(
            At::Line(line),
            format!("{what} (a finite number)"),
            show(tok),
        ));
    }
    if !in_coordinate_range(v) {
        return Err(FormatError::syntax(
            At::Line(line),
            format!("{what} within the supported ±{MAX_COORDINATE:e}"),
            show(tok),
        ));
    }
    Ok(v)
}

/// True for a finite coordinate within ±[`MAX_COORDINATE`], the range a
/// mesh accepts: every reader checks it where it reads the value, so the
/// error names the line or byte.
#[inline]
pub(crate) fn in_coordinate_range(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_COORDINATE
}

/// Parses a signed decimal integer.
#[inline]
pub(crate) fn parse_int(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut v: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (d - b'0') as i64;
    }
    Some(if neg { -v } else { v })
}

/// Parses a non-negative integer token or reports what was expected.
pub(crate) fn parse_count(
    tok: Option<&[u8]>,
    line: usize,
    what: &str,
) -> Result<usize, FormatError> {
    match tok {
        None => Err(FormatError::syntax(At::Line(line), what, "end of line")),
        Some(t) => match parse_int(t) {
            Some(v) if v >= 0 => Ok(v as usize),
            _ => Err(FormatError::syntax(At::Line(line), what, show(t))),
        },
    }
}

/// Writes `x y z` and a newline, each coordinate in shortest round-trip
/// form (the vertex line of OBJ, OFF and ascii PLY, after any keyword).
pub(crate) fn write_point(out: &mut Vec<u8>, p: glam::DVec3) {
    write_f64(out, p.x);
    out.push(b' ');
    write_f64(out, p.y);
    out.push(b' ');
    write_f64(out, p.z);
    out.push(b'\n');
}

/// Writes `v` in shortest round-trip form (exponent notation for very large
/// or small magnitudes), so it reads back bit-identical.
#[inline]
pub(crate) fn write_f64(out: &mut Vec<u8>, v: f64) {
    use std::io::Write;
    // `{:?}` is the shortest representation that round-trips exactly.
    let _ = write!(out, "{v:?}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_repr_round_trips() {
        for v in [0.1, -1e-300, 1e300, 1.0 / 3.0, 123456.789, 5e-324, -0.0] {
            let mut s = Vec::new();
            write_f64(&mut s, v);
            let back: f64 = std::str::from_utf8(&s).unwrap().parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits());
        }
    }

    #[test]
    fn ints() {
        assert_eq!(parse_int(b"-12"), Some(-12));
        assert_eq!(parse_int(b"7"), Some(7));
        assert_eq!(parse_int(b"7a"), None);
        assert_eq!(parse_int(b"-"), None);
    }
}
