//! The memory a filter command will need, estimated from the mesh's size
//! and checked against what the machine has before the work allocates it:
//! a mesh too large for the machine is refused with the estimate, instead
//! of swapping for minutes or being killed by the kernel halfway.
//!
//! The per-element costs are the peak resident sizes measured on 1M- and
//! 4M-vertex tori (`bench/memory.sh`), rounded up by about a quarter. They
//! are per "element" = vertex + face corner (a triangle mesh has about 7
//! per vertex), so polygon meshes are covered too.

use anyhow::Result;
use meshfilter::Mesh;

/// Bytes per element (vertex + face corner) of a command's peak memory,
/// and per entry of the graph of faces sharing a vertex for the filters
/// that build it (its size grows with the square of the valence:
/// [`meshfilter::laplacian::sphere::VertexRingWork`]).
#[derive(Debug, Clone, Copy)]
pub struct Cost(pub u64, pub u64);

/// `smooth` (cotangent weights, the largest: measured 66 / 59 B per element
/// on 1M / 4M vertices).
pub const SMOOTH: Cost = Cost(84, 0);
/// `normals` (measured 81 / 74).
pub const NORMALS: Cost = Cost(104, 0);
/// `denoise` and `integrate` (bilateral weights, the largest: measured 110 /
/// 108; the exact solve 101 / 99).
pub const DENOISE: Cost = Cost(140, 0);
/// `denoise` with guided weights (`--preset cad|auto`: radius
/// neighbourhoods, spatial and range terms per entry, patches and their
/// inner edges; measured 274 / 243 B per element on 200k / 1M-vertex
/// tori at the reference's scale, and 345 B on the 1M-vertex torus at the
/// wide scale the cad preset keeps there, its neighbourhoods 2.25 times
/// as large).
pub const GUIDED: Cost = Cost(450, GUIDED_PER_RING_ENTRY);
/// Bytes per entry of the graph of faces sharing a vertex of guided
/// filtering beyond what the per-element cost covers on a regular mesh
/// (the ring, the patches and their inner edges: 1.2 GB over the 10⁸
/// entries of a 10⁴-face fan when fans were taken whole; with the windows
/// of [`meshfilter::laplacian::sphere::VertexRingWork`] such a fan has
/// 4.8·10⁵).
const GUIDED_PER_RING_ENTRY: u64 = 12;
/// `subdivide`, per element of the *result* (measured 25 B: one level from
/// 557k to 2.2M vertices in 397 MB).
pub const SUBDIVIDE: Cost = Cost(32, 0);
/// `noise` (measured 52 / 48).
pub const NOISE: Cost = Cost(66, 0);

/// Bytes per element a denoise in tiles holds for the whole mesh while
/// the tiles run: the mesh as read and renumbered, its topology, the
/// tiling's faces of each vertex, the positions and normals it assembles.
pub const TILED_BASE: u64 = 90;

/// `cost` run in `tiles` tiles ([`meshfilter::denoise::tiled`]): the whole
/// mesh's part, and the filter's own cost over the tiles, half as much
/// again for the halos.
pub fn tiled(cost: Cost, tiles: u64) -> Cost {
    let per_tile = |c: u64| c.div_ceil(tiles.max(1)).saturating_mul(3) / 2;
    Cost(TILED_BASE + per_tile(cost.0), per_tile(cost.1))
}

/// The tiles a job of `cost` on `mesh` needs to stay within `budget`
/// bytes: `None` when it fits in one piece.
///
/// # Errors
/// When no number of tiles brings it within the budget (the whole mesh's
/// part alone exceeds it).
pub fn tiles_within(budget: u64, mesh: &Mesh, cost: Cost) -> Result<Option<u64>> {
    if estimate(mesh, cost) <= budget {
        return Ok(None);
    }
    for tiles in (1..=20).map(|k| 1u64 << k) {
        if estimate(mesh, tiled(cost, tiles)) <= budget {
            return Ok(Some(tiles));
        }
    }
    anyhow::bail!(
        "this mesh ({} vertices, {} faces) needs about {} even in tiles, more than --memory {}",
        mesh.vertex_count(),
        mesh.face_count(),
        show_size(estimate(mesh, tiled(cost, 1 << 20))),
        show_size(budget)
    )
}

/// The estimated peak memory of a job of `cost` on `mesh`.
pub fn estimate(mesh: &Mesh, cost: Cost) -> u64 {
    let elements = (mesh.vertex_count() + mesh.face_indices().len()) as u64;
    // Beyond its budget the graph is never built (the filters that need
    // it refuse the mesh, and `auto` does without them), so it costs
    // nothing here.
    let ring = match cost.1 {
        0 => 0,
        per_entry => {
            let work = meshfilter::laplacian::sphere::VertexRingWork::of(mesh);
            match work.fits(mesh.face_count()) {
                true => work.entries.saturating_mul(per_entry),
                false => 0,
            }
        }
    };
    elements.saturating_mul(cost.0).saturating_add(ring)
}

/// Refuses `mesh` when `cost` for it exceeds the limit: `--max-memory`
/// when given, otherwise the memory available now (see [`available`]).
pub fn check(limit: Option<u64>, mesh: &Mesh, cost: Cost) -> Result<()> {
    let estimate = estimate(mesh, cost);
    let (limit, source) = match limit {
        Some(l) => (l, "the --max-memory limit"),
        None => match available() {
            Some(a) => (a, "the memory available"),
            None => return Ok(()),
        },
    };
    if estimate > limit {
        anyhow::bail!(
            "this mesh ({} vertices, {} faces) needs about {} of memory, more than {source} ({}): \
             use a machine with more memory, or raise the limit with --max-memory SIZE (e.g. --max-memory {})",
            mesh.vertex_count(),
            mesh.face_count(),
            show_size(estimate),
            show_size(limit),
            show_size(estimate.next_multiple_of(1 << 30)),
        );
    }
    Ok(())
}

/// What one read of a mesh file may hold: `--max-memory` when given,
/// otherwise the memory available now (no limit when that is unknown).
/// A gzip file's content and a glTF file's buffers count against it too.
pub fn read_limits(limit: Option<u64>) -> meshfilter_io::ReadLimits {
    meshfilter_io::ReadLimits {
        max_bytes: limit.or_else(available),
    }
}

/// Memory available to this process now: `MemAvailable` of
/// `/proc/meminfo`, or less when a cgroup limit (a container) is lower.
/// `None` when neither can be read (then nothing is refused).
pub fn available() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let mem = meminfo.as_deref().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().strip_suffix("kB"))
            .and_then(|v| v.trim().parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    let read = |p: &str| -> Option<u64> { std::fs::read_to_string(p).ok()?.trim().parse().ok() };
    let cgroup = read("/sys/fs/cgroup/memory.max")
        .map(|max| max.saturating_sub(read("/sys/fs/cgroup/memory.current").unwrap_or(0)));
    match (mem, cgroup) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Parses a size for `--max-memory`: bytes, or a number with K, M, G or T
/// (powers of 1024; `GB`, `GiB` and lower case accepted too).
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number
        .parse()
        .map_err(|_| format!("expected a size such as 512M or 16G, got {text:?}"))?;
    let shift = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 0,
        "k" | "kb" | "kib" => 10,
        "m" | "mb" | "mib" => 20,
        "g" | "gb" | "gib" => 30,
        "t" | "tb" | "tib" => 40,
        _ => {
            return Err(format!(
                "unknown size unit {unit:?} in {text:?} (use K, M, G or T)"
            ))
        }
    };
    let bytes = value * (1u64 << shift) as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("{text:?} is not a usable memory size"));
    }
    Ok(bytes as u64)
}

/// A size in binary units, three significant digits.
pub fn show_size(bytes: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_binary_units() {
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("16G"), Ok(16 << 30));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("4096"), Ok(4096));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("-1G").is_err());
        assert!(parse_size("0").is_err());
        assert!(parse_size("12Q").is_err());
    }

    #[test]
    fn sizes_show_in_binary_units() {
        assert_eq!(show_size(512), "512 B");
        assert_eq!(show_size(3 << 29), "1.5 GiB");
    }

    #[test]
    fn a_mesh_beyond_the_limit_is_refused_with_the_estimate() {
        let mesh = meshfilter::shapes::torus(64, 32);
        assert!(check(Some(1 << 30), &mesh, DENOISE).is_ok());
        let err = check(Some(1000), &mesh, DENOISE).unwrap_err().to_string();
        assert!(
            err.contains("--max-memory") && err.contains("needs about"),
            "{err}"
        );
    }
}
