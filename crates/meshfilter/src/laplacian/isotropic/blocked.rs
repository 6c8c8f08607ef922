//! Several smoothing steps in one pass over memory: the rows cut into
//! parts, each carrying the rings of neighbours its steps read (a "matrix
//! powers" kernel: Demmel, Hoemmen, Mohiyuddin and Yelick, 2008).
//!
//! On a big mesh a step `y_i = x_i + λ Δx_i` is bound by memory traffic,
//! not arithmetic: it reads the positions and the adjacency and writes the
//! result, about 230 MB a step at 2.2M vertices. But `d` steps of a part
//! of the rows need only the rows within `d` rings of it in the graph
//! (row `i` of step `s` reads rows of step `s − 1` one ring away). So each
//! part's signal is copied with its rings into a small local buffer
//! (the part first, then ring by ring); the `d` steps run there in cache
//! (step `s` computes the part and its first `d − 1 − s` rings) and only
//! the part's own rows are written back. The rows read the operator's own
//! adjacency and weights, whose part stays in cache across the steps; a
//! neighbour's place in the local buffer is its offset in the part, or,
//! for a ring's row, its entry in a table of the rows' local names (one
//! per thread, filled for the part's rings and cleared after). A pass of
//! `d` steps thus reads the positions and the adjacency about once and
//! writes once: on a mesh renumbered along a space-filling curve the rings
//! add about a fifth of the rows to compute, the memory traffic falls by
//! about `d`, and the rows become bound by arithmetic. On the 2.2M-vertex
//! scan of `bench/run.sh scan` (2 cores) a pass of 6 uniform steps takes
//! about 95 ms, the same steps one by one about 160 ms; finding the rings
//! costs about one pass, so schedules of fewer than [`MIN_SCHEDULE`] steps
//! take none.
//!
//! Every row is computed by the same row kernel on the same values with
//! its neighbours in the same order: the result is bit-identical to the
//! steps taken one by one (tested), whatever the parts.

use super::Kernel;
use crate::laplacian::pipeline::{RowStep, Signal};
use glam::DVec3;
use rayon::prelude::*;

/// Rows per part: a part, its rings and two buffers of them stay in a
/// core's cache.
const PART: usize = 8192;
/// The most steps taken in one pass.
const MAX_DEPTH: usize = 6;
/// The parts are built for schedules of at least this many steps (building
/// them costs about as much as a few steps).
pub(super) const MIN_SCHEDULE: usize = 6;
/// A part's rings may hold at most this many times [`PART`] rows; deeper
/// rings are not built (an order with little locality gets shallow passes,
/// or none).
const RING_BUDGET: usize = 1;
/// The rings of every part are then built to the depth judged on the
/// sample, up to this many times [`PART`] rows: a few parts where the curve
/// jumps (two pieces far apart in one part) have longer rings, and the
/// depth is the least any part reaches.
const RING_LIMIT: usize = 4;

/// The parts of an operator's rows with their rings, built once per
/// operator.
#[derive(Debug, Clone)]
pub(super) struct Blocks {
    parts: Vec<Part>,
    /// Steps a pass may take (rings built per part, at least 2).
    depth: usize,
}

/// One part: rows `start..start + own` and the rings around them (local
/// row `r < own` is row `start + r`, local row `own + k` is `ghosts[k]`).
#[derive(Debug, Clone)]
struct Part {
    start: usize,
    own: usize,
    /// The rows of the rings, ring by ring.
    ghosts: Vec<u32>,
    /// `ring_ends[l]`: local rows of the part and its first `l` rings.
    ring_ends: Vec<usize>,
}

impl Blocks {
    /// Cuts `kernel`'s rows into parts with their rings, when passes of at
    /// least 2 steps pay for the rings (`None` otherwise: too few rows,
    /// or an order with too little locality).
    pub(super) fn new(kernel: &Kernel<'_>) -> Option<Self> {
        let n = kernel.offsets.len() - 1;
        if n < crate::mesh::reorder::MIN_VERTICES {
            return None;
        }
        let bounds = |p: usize| (p * PART, ((p + 1) * PART).min(n));
        // The depth every part reaches within its ring budget, judged on
        // a sample of parts, then built for all of them.
        let count = n.div_ceil(PART);
        let depth = (0..count)
            .into_par_iter()
            .step_by(count.div_ceil(16))
            .map_init(
                || vec![0; n],
                |names, p| {
                    let (start, end) = bounds(p);
                    let rings = Rings::new(kernel, (start, end), MAX_DEPTH, RING_BUDGET, names);
                    rings.forget(names);
                    rings.ends.len() - 1
                },
            )
            .min()
            .unwrap_or(0);
        if depth < 2 {
            return None;
        }
        let parts: Vec<Part> = (0..count)
            .into_par_iter()
            .with_min_len(8)
            .map_init(
                || vec![0; n],
                |names, p| {
                    let (start, end) = bounds(p);
                    Part::new(kernel, start, end, depth, names)
                },
            )
            .collect();
        // A part of the unsampled ones may stop short of the depth.
        let depth = parts.iter().map(|p| p.ring_ends.len() - 1).min()?;
        (depth >= 2).then_some(Self { parts, depth })
    }

    /// Steps a pass may take.
    pub(super) fn depth(&self) -> usize {
        self.depth
    }

    /// `out = step(…step(x, λ₀)…, λ_{d−1})` for the `d ≤ depth` steps of
    /// `lambdas`, in one pass.
    pub(super) fn run<R: RowStep>(
        &self,
        rows: &R,
        x: &[DVec3],
        lambdas: &[f64],
        out: &mut [DVec3],
    ) {
        let d = lambdas.len();
        assert!(d >= 1 && d <= self.depth, "a pass of 1..=depth steps");
        out.par_chunks_mut(PART).zip(&self.parts).for_each_init(
            Buffers::default,
            |buffers, (out, part)| {
                part.run(rows, x, lambdas, buffers, out);
            },
        );
    }
}

/// A thread's buffers: two local signals and the local names of the rows
/// of a part's rings (one entry per row of the mesh, 0 between parts).
#[derive(Default)]
struct Buffers {
    a: Vec<DVec3>,
    b: Vec<DVec3>,
    names: Vec<u32>,
}

/// The rings of rows `start..end`, found by a breadth-first search.
struct Rings {
    /// The rows of the rings, ring by ring, each in the order found.
    ghosts: Vec<u32>,
    /// As [`Part::ring_ends`]; `ends.len() − 1` rings were built.
    ends: Vec<usize>,
}

impl Rings {
    /// The rings of rows `start..end` up to `depth`, within `budget` times
    /// [`PART`] rows. `names` (one entry per row, all 0 on entry) is left with
    /// `1 +` the local row of every ghost; [`Rings::forget`] zeroes them.
    fn new(
        kernel: &Kernel<'_>,
        (start, end): (usize, usize),
        depth: usize,
        budget: usize,
        names: &mut [u32],
    ) -> Self {
        let own = end - start;
        // Relative to a whole part: the last one may be short.
        let budget = budget * PART;
        let mut ghosts: Vec<u32> = Vec::new();
        let mut ends = vec![own];
        // The rows whose neighbours make the next ring: the part's own
        // rows first, then the last ring's ghosts.
        let mut from = 0..own;
        let mut first = true;
        while ends.len() <= depth {
            let ring_start = ghosts.len();
            for k in from.clone() {
                let r = if first { start + k } else { ghosts[k] as usize };
                for &t in &kernel.targets[kernel.offsets[r]..kernel.offsets[r + 1]] {
                    let tu = t as usize;
                    if (tu < start || tu >= end) && names[tu] == 0 {
                        ghosts.push(t);
                        names[tu] = (own + ghosts.len()) as u32;
                    }
                }
            }
            if ghosts.len() > budget {
                for &g in &ghosts[ring_start..] {
                    names[g as usize] = 0;
                }
                ghosts.truncate(ring_start);
                break;
            }
            ends.push(own + ghosts.len());
            from = ring_start..ghosts.len();
            first = false;
        }
        Self { ghosts, ends }
    }

    /// Zeroes the ghosts' entries of `names`.
    fn forget(&self, names: &mut [u32]) {
        for &g in &self.ghosts {
            names[g as usize] = 0;
        }
    }
}

impl Part {
    fn new(kernel: &Kernel<'_>, start: usize, end: usize, depth: usize, names: &mut [u32]) -> Self {
        let rings = Rings::new(kernel, (start, end), depth, RING_LIMIT, names);
        rings.forget(names);
        Self {
            start,
            own: end - start,
            ghosts: rings.ghosts,
            ring_ends: rings.ends,
        }
    }

    /// The part's rows of the pass, written to `out`.
    fn run<R: RowStep>(
        &self,
        rows: &R,
        x: &[DVec3],
        lambdas: &[f64],
        buffers: &mut Buffers,
        out: &mut [DVec3],
    ) {
        let d = lambdas.len();
        let Buffers { a, b, names } = buffers;
        if names.len() < x.len() {
            // Zeroed lazily by the system: only the rings' pages are touched.
            *names = vec![0; x.len()];
        }
        let read = self.ring_ends[d];
        let (start, own) = (self.start, self.own);
        let ghosts = &self.ghosts[..read - own];
        a.clear();
        a.extend_from_slice(&x[start..start + own]);
        a.extend(ghosts.iter().map(|&g| x[g as usize]));
        b.resize(read, DVec3::ZERO);
        for (k, &g) in ghosts.iter().enumerate() {
            names[g as usize] = (own + k) as u32;
        }
        let global = |r: usize| {
            if r < own {
                start + r
            } else {
                ghosts[r - own] as usize
            }
        };
        // Step s computes the part and its first d − 1 − s rings, whose
        // neighbours all lie in the rows computed by step s − 1.
        for (s, &lambda) in lambdas.iter().enumerate() {
            let computed = self.ring_ends[d - 1 - s];
            let local = Local {
                values: a,
                start,
                own,
                names,
            };
            for (r, slot) in b[..computed].iter_mut().enumerate() {
                *slot = rows.row(&local, lambda, global(r));
            }
            std::mem::swap(a, b);
        }
        for &g in ghosts {
            names[g as usize] = 0;
        }
        out.copy_from_slice(&a[..own]);
    }
}

/// The signal of a part and its rings, read by global row.
struct Local<'a> {
    values: &'a [DVec3],
    start: usize,
    own: usize,
    /// Local row of each ring row (others unused).
    names: &'a [u32],
}

impl Signal for Local<'_> {
    #[inline(always)]
    fn at(&self, j: usize) -> DVec3 {
        let k = j.wrapping_sub(self.start);
        match k < self.own {
            true => self.values[k],
            false => self.values[self.names[j] as usize],
        }
    }
}
