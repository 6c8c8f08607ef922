//! Temporary timing scratch.
#![allow(missing_docs)]
use meshfilter::constraints::Constraints;
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian, Smoother};
use meshfilter::Topology;
use std::time::Instant;
fn med(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..21)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}
fn main() {
    if std::env::var_os("FJ").is_some() {
        let mesh = meshfilter_io::read_mesh(std::path::Path::new("bench/data/torus1m.ply"), None)
            .unwrap()
            .mesh;
        let topo = Topology::new(&mesh);
        let c = Constraints::none();
        let mut op = IsotropicLaplacian::new(&mesh, &topo, EdgeCost::Fujiwara, &c)
            .unwrap()
            .with_nonlinear(true);
        let x = mesh.positions().to_vec();
        let mut y = x.clone();
        for _ in 0..100 {
            op.refresh_and_step(&x, 0.6307, &mut y);
        }
        return;
    }
    let mesh = meshfilter_io::read_mesh(std::path::Path::new("bench/data/torus1m.ply"), None)
        .unwrap()
        .mesh;
    println!(
        "topology {:.1} ms",
        med(|| {
            std::hint::black_box(Topology::new(&mesh));
        })
    );
    let topo = Topology::new(&mesh);
    println!("far {} of {}", topo.far_star_entries(), topo.stars().nnz());
    raw_main(&mesh, &topo);
    let c = Constraints::none();
    for (cost, nl) in [(EdgeCost::Uniform, false), (EdgeCost::Fujiwara, true)] {
        let mut op = IsotropicLaplacian::new(&mesh, &topo, cost, &c)
            .unwrap()
            .with_nonlinear(nl);
        let x = mesh.positions().to_vec();
        let mut y = x.clone();
        let mut z = x.clone();
        let two = med(|| {
            op.refresh_and_step(&x, 0.6307, &mut y);
            op.refresh_and_step(&y, -0.6732, &mut z);
        });
        let mut zf = x.clone();
        let fused = med(|| {
            assert!(op.fused_pair(&x, [0.6307, -0.6732], nl, &mut zf));
        });
        let same = z == zf;
        println!("{cost:?}: two steps {two:.2} ms, fused pair {fused:.2} ms, same {same}");
    }
}

pub fn raw_kernel(
    offsets: &[usize],
    targets: &[u32],
    x: &[glam::DVec3],
    lambda: f64,
    out: &mut [glam::DVec3],
) {
    use rayon::prelude::*;
    out.par_chunks_mut(4096).enumerate().for_each(|(c, out)| {
        let base = c * 4096;
        for (k, o) in out.iter_mut().enumerate() {
            let i = base + k;
            let (lo, hi) = (offsets[i], offsets[i + 1]);
            let mut s = glam::DVec3::ZERO;
            for &j in &targets[lo..hi] {
                s += x[j as usize];
            }
            let xi = x[i];
            *o = xi + lambda * (s / (hi - lo) as f64 - xi);
        }
    });
}

pub fn raw_main(mesh: &meshfilter::Mesh, topo: &Topology) {
    let x = mesh.positions().to_vec();
    let mut y = x.clone();
    let mut z = x.clone();
    let st = topo.stars();
    let t = med(|| {
        raw_kernel(st.offsets(), st.targets(), &x, 0.6307, &mut y);
        raw_kernel(st.offsets(), st.targets(), &y, -0.6732, &mut z);
    });
    println!("raw two steps {t:.2} ms");
}
