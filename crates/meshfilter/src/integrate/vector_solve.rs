//! One right-hand side through a supernodal Cholesky factor `L Lᵀ`, the
//! loops written out and run in parallel over independent subtrees of the
//! elimination tree: the operator of the shift-invert Lanczos iteration
//! ([`crate::spectral`]), which solves once per iteration.
//!
//! faer's general solve dispatches a dense triangular solve and a matrix
//! product per supernode; most supernodes of a mesh's factor have a few
//! columns (on a 47k-vertex mesh 7.5k of 13k have one), so that overhead
//! was most of the time. Here a supernode's diagonal block is one loop per
//! column and the block below it one `axpy` (forward) or one dot product
//! (backward) per column.
//!
//! Parallelism: supernodes of disjoint subtrees of the elimination tree
//! touch disjoint rows, except the rows of their common ancestors. A
//! [`Plan`] cuts the tree into such subtrees ("tasks", each a contiguous
//! range of supernodes and columns, as faer numbers supernodes in
//! post-order) and the ancestors above them ("top"). Forward, the tasks run
//! in parallel, each adding what it takes from the top's rows into a
//! buffer of its own; the buffers are then subtracted in task order and the
//! top solved. Backward, the top first, then the tasks, which read the
//! top's finished rows. The cut depends only on the factor's structure, so
//! the result is the same bits on any number of threads.

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use rayon::prelude::*;
use std::ops::Range;

/// Factors smaller than this many values are solved in one sequential
/// pass: a parallel region costs more than their whole solve.
const PARALLEL_VALUES: usize = 1 << 18;
/// Tasks are cut until the heaviest holds at most this fraction of the
/// factor: enough pieces for the threads to balance.
const TASK_SHARE: f64 = 1.0 / 16.0;
/// ... or until the top would hold more than this fraction.
const TOP_SHARE: f64 = 0.2;

/// A subtree of the elimination tree: its supernodes and its columns.
#[derive(Debug, Clone)]
struct Task {
    supernodes: Range<usize>,
    columns: Range<usize>,
}

/// How a factor's solve is cut into parallel tasks and the top above them.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    /// Disjoint subtrees in increasing order (empty: one sequential pass).
    tasks: Vec<Task>,
    /// The supernodes above the tasks, increasing.
    top: Vec<usize>,
    /// The columns of the top's supernodes, increasing.
    top_columns: Vec<u32>,
    /// For every column, its place in `top_columns` (`u32::MAX` elsewhere).
    top_index: Vec<u32>,
    /// The most rows below any supernode's diagonal block.
    widest: usize,
}

/// Supernode `k` of a factor: its first column, its column count, the rows
/// below its diagonal block, and its values (column-major, one column of
/// `size + rows.len()` entries per column of the supernode).
#[inline(always)]
fn supernode<'a>(
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    values: &'a [f64],
    k: usize,
) -> (usize, usize, &'a [u32], &'a [f64]) {
    let begin = symbolic.supernode_begin()[k] as usize;
    let size = symbolic.supernode_end()[k] as usize - begin;
    let vals = symbolic.col_ptr_for_val();
    (
        begin,
        size,
        symbolic.supernode(k).pattern(),
        &values[vals[k] as usize..vals[k + 1] as usize],
    )
}

impl Plan {
    /// Cuts the elimination tree of `symbolic`: starting from its roots,
    /// the heaviest subtree (by values, the work of both sweeps) is
    /// replaced by its children, its own supernode going to the top, until
    /// every subtree holds at most [`TASK_SHARE`] of the values or the top
    /// would exceed [`TOP_SHARE`].
    pub(crate) fn new(symbolic: &SymbolicSupernodalCholesky<u32>) -> Self {
        let count = symbolic.n_supernodes();
        let n = symbolic.nrows();
        let vals = symbolic.col_ptr_for_val();
        let widest = (0..count)
            .map(|k| symbolic.supernode(k).pattern().len())
            .max()
            .unwrap_or(0);
        let sequential = Self {
            tasks: Vec::new(),
            top: (0..count).collect(),
            top_columns: Vec::new(),
            top_index: Vec::new(),
            widest,
        };
        let total = vals[count] as usize;
        if total < PARALLEL_VALUES {
            return sequential;
        }
        // The parent of a supernode holds its first row below the diagonal.
        let mut owner = vec![0u32; n];
        for k in 0..count {
            let columns =
                symbolic.supernode_begin()[k] as usize..symbolic.supernode_end()[k] as usize;
            owner[columns].fill(k as u32);
        }
        let parent: Vec<Option<usize>> = (0..count)
            .map(|k| {
                let rows = symbolic.supernode(k).pattern();
                rows.first().map(|&r| owner[r as usize] as usize)
            })
            .collect();
        let mut weight: Vec<usize> = (0..count)
            .map(|k| (vals[k + 1] - vals[k]) as usize)
            .collect();
        let own = weight.clone();
        let mut first: Vec<usize> = (0..count).collect();
        let mut size = vec![1usize; count];
        let mut children = vec![Vec::new(); count];
        let mut roots = Vec::new();
        for k in 0..count {
            match parent[k] {
                // Children come before their parent in faer's numbering.
                Some(p) if p > k => {
                    weight[p] += weight[k];
                    size[p] += size[k];
                    first[p] = first[p].min(first[k]);
                    children[p].push(k);
                }
                Some(_) => return sequential,
                None => roots.push(k),
            }
        }
        // Post-order: every subtree is a contiguous range ending at its root.
        if (0..count).any(|k| k + 1 - first[k] != size[k]) {
            return sequential;
        }
        let (mut subtrees, mut top) = (roots, Vec::new());
        let mut top_weight = 0;
        while let Some((at, &heaviest)) = subtrees
            .iter()
            .enumerate()
            .max_by_key(|&(_, &k)| (weight[k], std::cmp::Reverse(k)))
        {
            let small = (weight[heaviest] as f64) <= TASK_SHARE * total as f64;
            let top_full = ((top_weight + own[heaviest]) as f64) > TOP_SHARE * total as f64;
            if small || top_full || children[heaviest].is_empty() {
                break;
            }
            subtrees.swap_remove(at);
            subtrees.extend_from_slice(&children[heaviest]);
            top.push(heaviest);
            top_weight += own[heaviest];
        }
        if subtrees.len() < 2 {
            return sequential;
        }
        subtrees.sort_unstable();
        top.sort_unstable();
        let column = |k: usize| symbolic.supernode_begin()[k] as usize;
        let tasks: Vec<Task> = subtrees
            .iter()
            .map(|&root| Task {
                supernodes: first[root]..root + 1,
                columns: column(first[root])..symbolic.supernode_end()[root] as usize,
            })
            .collect();
        let mut top_index = vec![u32::MAX; n];
        let mut top_columns = Vec::new();
        for &k in &top {
            let columns = column(k)..symbolic.supernode_end()[k] as usize;
            for (c, index) in columns.clone().zip(&mut top_index[columns]) {
                *index = top_columns.len() as u32;
                top_columns.push(c as u32);
            }
        }
        // Every row below a task's supernode is the task's own or the
        // top's (the rows of a column's factor are its ancestors in the
        // tree); checked, so that a factor of another shape is solved
        // sequentially instead of indexing outside the buffers.
        let closed = tasks.iter().all(|task| {
            task.supernodes.clone().all(|k| {
                symbolic.supernode(k).pattern().iter().all(|&r| {
                    task.columns.contains(&(r as usize)) || top_index[r as usize] != u32::MAX
                })
            })
        });
        if !closed {
            return sequential;
        }
        Self {
            tasks,
            top,
            top_columns,
            top_index,
            widest,
        }
    }

    /// The length of the `work` slice of [`Self::solve`].
    pub(crate) fn scratch_len(&self) -> usize {
        let per_task = self.top_columns.len() + self.widest;
        self.top_columns.len() + self.widest + self.tasks.len() * per_task
    }

    /// `y ← (L Lᵀ)⁻¹ y` for the factor `values` of `symbolic` (in its
    /// permuted order); `work` has [`Self::scratch_len`] numbers, any.
    pub(crate) fn solve(
        &self,
        symbolic: &SymbolicSupernodalCholesky<u32>,
        values: &[f64],
        y: &mut [f64],
        work: &mut [f64],
    ) {
        work.fill(0.0);
        let tops = self.top_columns.len();
        let (top_values, rest) = work.split_at_mut(tops);
        let (below, rest) = rest.split_at_mut(self.widest);
        let mut buffers: Vec<(&mut [f64], &mut [f64])> = rest
            .chunks_mut(tops + self.widest)
            .map(|c| c.split_at_mut(tops))
            .collect();
        // 256-bit vectors where the CPU has them (the same bits: no FMA).
        let forward_task = |task: &Task, own: &mut [f64], buffer: &mut (&mut [f64], &mut [f64])| {
            crate::laplacian::exp::with_vector_units(
                #[inline(always)]
                || {
                    let mut rows = Forward {
                        own,
                        start: task.columns.start,
                        outside: buffer.0,
                        top_index: &self.top_index,
                    };
                    forward(
                        symbolic,
                        values,
                        task.supernodes.clone(),
                        &mut rows,
                        buffer.1,
                    );
                },
            )
        };
        self.each_task(y, &mut buffers, forward_task);
        // The tasks' contributions to the top's rows, in task order.
        for (outside, _) in &buffers {
            for (&c, &d) in self.top_columns.iter().zip(outside.iter()) {
                y[c as usize] -= d;
            }
        }
        crate::laplacian::exp::with_vector_units(
            #[inline(always)]
            || {
                let mut rows = Forward {
                    own: &mut *y,
                    start: 0,
                    outside: &mut [],
                    top_index: &self.top_index,
                };
                forward(symbolic, values, self.top.iter().copied(), &mut rows, below);
                let mut rows = Backward {
                    own: &mut *y,
                    start: 0,
                    outside: &[],
                    top_index: &self.top_index,
                };
                backward(
                    symbolic,
                    values,
                    self.top.iter().rev().copied(),
                    &mut rows,
                    below,
                );
            },
        );
        for (t, &c) in top_values.iter_mut().zip(&self.top_columns) {
            *t = y[c as usize];
        }
        let top_values = &*top_values;
        let backward_task =
            |task: &Task, own: &mut [f64], buffer: &mut (&mut [f64], &mut [f64])| {
                crate::laplacian::exp::with_vector_units(
                    #[inline(always)]
                    || {
                        let mut rows = Backward {
                            own,
                            start: task.columns.start,
                            outside: top_values,
                            top_index: &self.top_index,
                        };
                        backward(
                            symbolic,
                            values,
                            task.supernodes.clone().rev(),
                            &mut rows,
                            buffer.1,
                        );
                    },
                )
            };
        self.each_task(y, &mut buffers, backward_task);
    }

    /// Runs `work` on every task in parallel, each with its own rows of `y`
    /// and its buffers.
    fn each_task(
        &self,
        y: &mut [f64],
        buffers: &mut [(&mut [f64], &mut [f64])],
        work: impl Fn(&Task, &mut [f64], &mut (&mut [f64], &mut [f64])) + Sync,
    ) {
        let mut pieces = Vec::with_capacity(self.tasks.len());
        let mut rest = y;
        let mut at = 0;
        for task in &self.tasks {
            let (_, tail) = rest.split_at_mut(task.columns.start - at);
            let (own, tail) = tail.split_at_mut(task.columns.len());
            pieces.push(own);
            rest = tail;
            at = task.columns.end;
        }
        self.tasks
            .par_iter()
            .zip(pieces)
            .zip(buffers.par_iter_mut())
            .for_each(|((task, own), buffer)| work(task, own, buffer));
    }
}

/// The forward sweep's rows: a task's own (from column `start`), and the
/// top's, whose updates are added into `outside` (by `top_index`).
struct Forward<'a> {
    own: &'a mut [f64],
    start: usize,
    outside: &'a mut [f64],
    top_index: &'a [u32],
}

impl Forward<'_> {
    #[inline(always)]
    fn subtract(&mut self, row: usize, value: f64) {
        match self.own.get_mut(row.wrapping_sub(self.start)) {
            Some(y) => *y -= value,
            None => self.outside[self.top_index[row] as usize] += value,
        }
    }
}

/// The backward sweep's rows: a task's own (from column `start`), and the
/// top's finished values in `outside` (by `top_index`).
struct Backward<'a> {
    own: &'a mut [f64],
    start: usize,
    outside: &'a [f64],
    top_index: &'a [u32],
}

impl Backward<'_> {
    #[inline(always)]
    fn get(&self, row: usize) -> f64 {
        match self.own.get(row.wrapping_sub(self.start)) {
            Some(&y) => y,
            None => self.outside[self.top_index[row] as usize],
        }
    }
}

/// `y ← L⁻¹ y` over `supernodes` (increasing): each diagonal block's
/// columns in turn, the block below accumulated in `below` and subtracted
/// from its rows once.
#[inline(always)]
fn forward(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    supernodes: impl Iterator<Item = usize>,
    rows: &mut Forward<'_>,
    below: &mut [f64],
) {
    for k in supernodes {
        let (begin, size, pattern, l) = supernode(symbolic, values, k);
        let height = size + pattern.len();
        let below = &mut below[..pattern.len()];
        below.fill(0.0);
        let diagonal = &mut rows.own[begin - rows.start..begin - rows.start + size];
        for j in 0..size {
            let column = &l[j * height..(j + 1) * height];
            let xj = diagonal[j] / column[j];
            diagonal[j] = xj;
            for (yi, &lij) in diagonal[j + 1..].iter_mut().zip(&column[j + 1..size]) {
                *yi -= lij * xj;
            }
            for (b, &lij) in below.iter_mut().zip(&column[size..]) {
                *b += lij * xj;
            }
        }
        for (&r, &b) in pattern.iter().zip(below.iter()) {
            rows.subtract(r as usize, b);
        }
    }
}

/// `y ← L⁻ᵀ y` over `supernodes` (decreasing): the rows below a supernode
/// gathered into `below` once, then each column one dot product with them
/// and one with the diagonal block's later entries.
#[inline(always)]
fn backward(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    supernodes: impl Iterator<Item = usize>,
    rows: &mut Backward<'_>,
    below: &mut [f64],
) {
    use crate::mesh::reduce::lane_dot;
    for k in supernodes {
        let (begin, size, pattern, l) = supernode(symbolic, values, k);
        let height = size + pattern.len();
        let below = &mut below[..pattern.len()];
        for (b, &r) in below.iter_mut().zip(pattern) {
            *b = rows.get(r as usize);
        }
        let diagonal = &mut rows.own[begin - rows.start..begin - rows.start + size];
        for j in (0..size).rev() {
            let column = &l[j * height..(j + 1) * height];
            let inner = lane_dot(&column[j + 1..size], &diagonal[j + 1..]);
            diagonal[j] = (diagonal[j] - lane_dot(&column[size..], below) - inner) / column[j];
        }
    }
}

#[cfg(test)]
impl Plan {
    /// Tasks, and the top's share of the values.
    pub(crate) fn shape(&self, symbolic: &SymbolicSupernodalCholesky<u32>) -> (usize, f64) {
        let vals = symbolic.col_ptr_for_val();
        let own = |k: usize| (vals[k + 1] - vals[k]) as f64;
        let top: f64 = self.top.iter().map(|&k| own(k)).sum();
        (self.tasks.len(), top / vals[symbolic.n_supernodes()] as f64)
    }
}
