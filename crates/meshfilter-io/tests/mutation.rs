//! Malformed input on every run: a seeded byte mutator (no fuzzing engine,
//! deterministic, stable Rust) feeds each reader 10,000 mutants of small
//! real files in that format, and every mutant must pass
//! `meshfilter_testkit::check_reader` (a located error, or a mesh that a
//! filter can use and that writes and reads back). The coverage-guided
//! fuzzers in `fuzz/` go further; this keeps the readers honest in CI.

use meshfilter_io::{serialize_mesh, Encoding, Format, WriteOptions};
use meshfilter_testkit::{check_reader, load};
use std::time::Instant;

/// Mutants per format.
const MUTANTS: usize = 10_000;

/// xorshift64*: a tiny deterministic generator, enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Bytes and tokens that matter to the parsers: digits, signs, exponents,
/// separators, line ends, and the values at the edges of integer and float
/// types.
const INTERESTING: &[&[u8]] = &[
    b"0",
    b"-1",
    b"1e308",
    b"-1e999",
    b"nan",
    b"inf",
    b"4294967295",
    b"2147483648",
    b"18446744073709551616",
    b" ",
    b"\n",
    b"\r\n",
    b"/",
    b"#",
    b"\\\n",
    b"\0",
    b"\xff",
    b"element vertex 4000000000\n",
    b"property list uchar int vertex_indices\n",
    b"format binary_big_endian 1.0\n",
    b"f 1 2 3\n",
    b"v 0 0 0\n",
    b"3 0 1 2\n",
    b"facet normal 0 0 1\n",
    b"\xff\xff\xff\x7f",
];

fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = b.len();
        match rng.below(7) {
            0 if len > 0 => {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                b[i] = rng.next() as u8;
            }
            2 => {
                let i = rng.below(len + 1);
                let token = INTERESTING[rng.below(INTERESTING.len())];
                b.splice(i..i, token.iter().copied());
            }
            3 if len > 0 => {
                let i = rng.below(len);
                let j = (i + 1 + rng.below(16)).min(len);
                b.drain(i..j);
            }
            4 if len > 0 => {
                let i = rng.below(len);
                let j = (i + 1 + rng.below(64)).min(len);
                let chunk = b[i..j].to_vec();
                let at = rng.below(len + 1);
                b.splice(at..at, chunk);
            }
            5 => b.truncate(rng.below(len + 1)),
            _ => {
                // Replace a number-looking run with an interesting token.
                if len > 0 {
                    let i = rng.below(len);
                    let j = (i + 1 + rng.below(8)).min(len);
                    let token = INTERESTING[rng.below(INTERESTING.len())];
                    b.splice(i..j, token.iter().copied());
                }
            }
        }
    }
    b
}

/// Small seeds in `format`: a tiny mesh, a quad mesh, and a small mesh
/// with a boundary, written by meshfilter's own writers (both encodings
/// where the format has two).
fn seeds(format: Format) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for rel in [
        "models/cube.off",
        "models/2triangles.off",
        "models/cylinder.obj",
    ] {
        let mesh = load(rel);
        for encoding in [Encoding::Ascii, Encoding::Binary] {
            if format == Format::Obj && encoding == Encoding::Binary {
                continue;
            }
            if matches!(format, Format::Off | Format::Gltf | Format::Glb)
                && encoding == Encoding::Binary
            {
                continue;
            }
            let options = WriteOptions::default()
                .with_format(format)
                .with_encoding(encoding);
            out.push(serialize_mesh(&mesh, format, &options).unwrap());
        }
    }
    out
}

fn run(format: Format, seed: u64) {
    let seeds = seeds(format);
    let mut rng = Rng(seed);
    let start = Instant::now();
    for k in 0..MUTANTS {
        let bytes = mutate(&seeds[k % seeds.len()], &mut rng);
        let result = std::panic::catch_unwind(|| check_reader(&bytes, format));
        if result.is_err() {
            panic!(
                "{format:?} mutant {k} (seed {seed}) broke the reader; its bytes: {:?}",
                String::from_utf8_lossy(&bytes)
            );
        }
    }
    eprintln!(
        "{format:?}: {MUTANTS} mutants in {:.2} s",
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn obj_mutants() {
    run(Format::Obj, 0x0b1);
}

#[test]
fn ply_mutants() {
    run(Format::Ply, 0x91e);
}

#[test]
fn off_mutants() {
    run(Format::Off, 0x0ff);
}

#[test]
fn stl_mutants() {
    run(Format::Stl, 0x571);
}

#[test]
fn gltf_mutants() {
    run(Format::Gltf, 0x917f);
}

#[test]
fn glb_mutants() {
    run(Format::Glb, 0x91b);
}
