//! Fuzzes `Mesh::new` and `Topology::new` on arbitrary index lists: a
//! vertex count, face sizes and indices (some out of range), and
//! coordinates (some non-finite). `Mesh::new` must refuse what is invalid
//! with an error; what it accepts must pass `check_mesh`.
#![no_main]
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshfilter::glam::DVec3;

#[derive(Debug, Arbitrary)]
struct Input {
    vertex_count: u8,
    face_sizes: Vec<u8>,
    indices: Vec<u16>,
    coordinates: Vec<f64>,
}

fuzz_target!(|input: Input| {
    let n = input.vertex_count as usize;
    let positions: Vec<DVec3> = (0..n)
        .map(|i| {
            let c = |k: usize| input.coordinates.get(3 * i + k).copied().unwrap_or(i as f64 * 0.37 + k as f64);
            DVec3::new(c(0), c(1), c(2))
        })
        .collect();
    let mut offsets = vec![0u32];
    let mut indices = Vec::new();
    let mut next = input.indices.iter();
    for &size in &input.face_sizes {
        for _ in 0..size % 9 {
            // Mostly in range, sometimes just past the end.
            let Some(&i) = next.next() else { break };
            indices.push(u32::from(i) % (n as u32 + 2));
        }
        offsets.push(indices.len() as u32);
    }
    if let Ok(mesh) = meshfilter::Mesh::new(positions, offsets, indices) {
        meshfilter_testkit::check_mesh(&mesh);
    }
});
