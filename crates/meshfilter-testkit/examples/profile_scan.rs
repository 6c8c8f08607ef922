//! Splits the big-scan job of `bench/run.sh scan` (read a scan-order
//! binary PLY, renumber it, 20 Taubin steps, back to the input's order,
//! the change report, the write) into its parts, in process, so that a
//! stage that grows shows up by name.
//!
//! ```text
//! profile_scan FILE OUT [REPEATS]   # medians per part, in milliseconds
//! ```

use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::laplacian::constraints::Constraints;
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::mesh::reorder::Reordering;
use meshfilter::Topology;
use meshfilter_io::{Format, WriteOptions};
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(input), Some(output)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: profile_scan FILE OUT [REPEATS]");
        std::process::exit(2);
    };
    let repeats: usize = args.get(3).map_or(3, |r| r.parse().expect("REPEATS"));
    let mut parts: Vec<(&str, Vec<f64>)> = Vec::new();
    for _ in 0..repeats {
        let mut t = Instant::now();
        let mut mark = |name: &'static str, t: &mut Instant| {
            let ms = t.elapsed().as_secs_f64() * 1e3;
            match parts.iter_mut().find(|(n, _)| *n == name) {
                Some((_, v)) => v.push(ms),
                None => parts.push((name, vec![ms])),
            }
            *t = Instant::now();
        };
        let bytes = std::fs::read(input).expect("read");
        mark("file read", &mut t);
        let format = Format::from_path(Path::new(input)).expect("format");
        let mesh = meshfilter_io::parse_mesh(&bytes, format)
            .expect("parse")
            .mesh;
        drop(bytes);
        mark("parse", &mut t);
        let (renumbered, order) = Reordering::spatial(&mesh);
        mark("reorder", &mut t);
        let topology = Topology::new(&renumbered);
        mark("topology", &mut t);
        let mut op = IsotropicLaplacian::new(
            &renumbered,
            &topology,
            EdgeCost::Uniform,
            &Constraints::none(),
        )
        .expect("operator");
        mark("operator", &mut t);
        let filter = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 20).expect("filter");
        let x = filtered(
            &mut op,
            renumbered.positions(),
            &filter,
            LoopOptions::default(),
            &mut |_| {},
        )
        .expect("smooth");
        mark("steps", &mut t);
        let positions = order.vertices_to_input(&x);
        mark("input order", &mut t);
        let change = meshfilter::measure::metrics::change(&renumbered, &topology, &x);
        std::hint::black_box(&change);
        mark("change report", &mut t);
        let result = mesh.with_positions(positions).expect("positions");
        mark("with positions", &mut t);
        meshfilter_io::write_mesh(Path::new(output), &result, &WriteOptions::default())
            .expect("write");
        mark("write", &mut t);
    }
    let mut total = 0.0;
    for (name, mut v) in parts {
        v.sort_by(f64::total_cmp);
        let median = v[v.len() / 2];
        total += median;
        println!("{name:<16}{median:>9.1} ms");
    }
    println!("{:<16}{total:>9.1} ms", "sum of medians");
}
