//! Helper of `bench/compare.py`: writes the benchmark meshes and times reads.
//!
//! ```text
//! time_io generate DIR          # DIR/torus1m.ply (binary) and DIR/torus1m.obj
//! time_io generate-scan DIR     # DIR/scan2m.ply: a 2.2M-vertex torus in random
//!                               # vertex and face order, as many scans are stored
//! time_io shuffle IN OUT SEED  # IN with its vertices and faces in random order
//! time_io read FILE [REPEATS]   # prints the median read time in seconds
//! time_io profile FILE          # splits one read into file read and parse
//! ```

use meshfilter_io::{read_mesh, write_mesh, Encoding, WriteOptions};
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("generate") => {
            let dir = Path::new(args.get(2).expect("DIR"));
            std::fs::create_dir_all(dir).expect("create DIR");
            let mesh = meshfilter::shapes::torus(1000, 1000);
            for (name, encoding) in [
                ("torus1m.ply", Encoding::Binary),
                ("torus1m.obj", Encoding::Ascii),
            ] {
                let options = WriteOptions::default().with_encoding(encoding);
                write_mesh(&dir.join(name), &mesh, &options).expect("write");
            }
        }
        Some("generate-scan") => {
            let dir = Path::new(args.get(2).expect("DIR"));
            std::fs::create_dir_all(dir).expect("create DIR");
            let path = dir.join("scan2m.ply");
            if !path.exists() {
                let torus = meshfilter::shapes::torus(2098, 1049);
                let scan = meshfilter::shapes::shuffled(&torus, 11);
                write_mesh(&path, &scan, &WriteOptions::default()).expect("write");
            }
        }
        Some("shuffle") => {
            let [input, output, seed] = [2, 3, 4].map(|k| args.get(k).expect("IN OUT SEED"));
            let mesh = read_mesh(Path::new(input), None).expect("read IN");
            let scan = meshfilter::shapes::shuffled(&mesh.mesh, seed.parse().expect("SEED"));
            write_mesh(Path::new(output), &scan, &WriteOptions::default()).expect("write OUT");
        }
        Some("read") => {
            let file = Path::new(args.get(2).expect("FILE"));
            let repeats: usize = args.get(3).map_or(5, |r| r.parse().expect("REPEATS"));
            let mut times: Vec<f64> = (0..repeats)
                .map(|_| {
                    let t = Instant::now();
                    let m = read_mesh(file, None).expect("read");
                    std::hint::black_box(m);
                    t.elapsed().as_secs_f64()
                })
                .collect();
            times.sort_by(f64::total_cmp);
            println!("{}", times[times.len() / 2]);
        }
        Some("profile") => {
            let file = Path::new(args.get(2).expect("FILE"));
            let t = Instant::now();
            let bytes = std::fs::read(file).expect("read");
            let t_read = t.elapsed().as_secs_f64();
            let format = meshfilter_io::Format::from_path(file).expect("format");
            let t = Instant::now();
            let m = meshfilter_io::parse_mesh(&bytes, format).expect("parse");
            let t_parse = t.elapsed().as_secs_f64();
            println!("file read {t_read:.4} s, parse {t_parse:.4} s");
            std::hint::black_box(m);
        }
        _ => eprintln!(
            "usage: time_io generate DIR | time_io generate-scan DIR | time_io shuffle IN OUT SEED | time_io read FILE [REPEATS]"
        ),
    }
}
