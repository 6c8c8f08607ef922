//! Read/write throughput on a generated 10⁶-vertex torus (2·10⁶ triangles),
//! as binary PLY and OBJ. Run with `cargo bench -p meshfilter-io`.

use meshfilter_io::{parse_mesh, serialize_mesh, Encoding, Format, WriteOptions};

fn main() {
    divan::main();
}

fn options(format: Format) -> WriteOptions<'static> {
    WriteOptions::default()
        .with_format(format)
        .with_encoding(Encoding::Binary)
}

fn bytes_of(format: Format) -> Vec<u8> {
    let mesh = meshfilter::shapes::torus(1000, 1000);
    let mut o = options(format);
    if format == Format::Obj {
        o.encoding = Encoding::Ascii;
    }
    serialize_mesh(&mesh, format, &o).unwrap()
}

#[divan::bench(sample_count = 10)]
fn read_ply_binary(b: divan::Bencher) {
    let bytes = bytes_of(Format::Ply);
    b.bench(|| parse_mesh(divan::black_box(&bytes), Format::Ply).unwrap());
}

#[divan::bench(sample_count = 10)]
fn read_obj(b: divan::Bencher) {
    let bytes = bytes_of(Format::Obj);
    b.bench(|| parse_mesh(divan::black_box(&bytes), Format::Obj).unwrap());
}

#[divan::bench(sample_count = 10)]
fn write_ply_binary(b: divan::Bencher) {
    let mesh = meshfilter::shapes::torus(1000, 1000);
    b.bench(|| serialize_mesh(&mesh, Format::Ply, &options(Format::Ply)).unwrap());
}

#[divan::bench(sample_count = 10)]
fn write_obj(b: divan::Bencher) {
    let mesh = meshfilter::shapes::torus(1000, 1000);
    let mut o = options(Format::Obj);
    o.encoding = Encoding::Ascii;
    b.bench(|| serialize_mesh(&mesh, Format::Obj, &o).unwrap());
}
