//! A [`Plan`] run in tiles ([`tiled`]): how it tiles a mesh, its runs
//! tile by tile or with every pass over the tiles made by a caller's
//! runner (a distributed engine), and the schedules such a runner may be
//! handed, listed so that an index names one across processes.

use super::Plan;
use crate::denoise::tiled::{self, PassRunner, TileHalo};
use crate::denoise::{scale, DenoiseOptions, Report};
use crate::error::Result;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;

impl Plan {
    /// How [`Plan::run_tiled`] tiles `mesh` (the mesh resolved on): the
    /// deepest halo and the most passes of the schedules it may run, and
    /// the passes in all ([`TileHalo::tile_runs`]: at most, as `auto` on a
    /// mesh it judges whole may keep organic and not run cad's wide
    /// scale).
    ///
    /// # Errors
    /// As [`tiled::halo`].
    pub fn tile_halo(&self, mesh: &Mesh, topology: &Topology) -> Result<TileHalo> {
        let halos = |schedules: &mut dyn Iterator<Item = &DenoiseOptions>| {
            schedules
                .map(|o| tiled::halo(mesh, topology, o))
                .collect::<Result<Vec<_>>>()
        };
        let candidates = halos(&mut self.options.iter())?;
        let tuned = halos(&mut self.tuned.iter().flatten())?;
        let all = || candidates.iter().chain(&tuned);
        let mut h = *candidates
            .first()
            .expect("a plan runs at least one schedule");
        h.depth = all().map(|t| t.depth).max().unwrap_or(0);
        h.passes = all().map(|t| t.passes).max().unwrap_or(0);
        h.runs = all().map(|t| t.runs).sum();
        // A tuned schedule runs instead of one candidate's kept run.
        h.all_passes = candidates.iter().map(|t| t.all_passes).sum::<usize>()
            + tuned.iter().map(|t| t.all_passes).max().unwrap_or(0);
        Ok(h)
    }

    /// [`Plan::run`] in `tiles` tiles ([`tiled`]): the same bits,
    /// with the filter's working memory that of one tile. `tile_done(k)`
    /// after each tile, counted over every pass and run.
    ///
    /// # Errors
    /// As [`tiled::denoise_tiled`].
    pub fn run_tiled(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        tiles: usize,
        tile_done: &mut dyn FnMut(usize),
    ) -> Result<Report> {
        let mut done = 0;
        let mut run = |o: &DenoiseOptions| {
            let base = done;
            tiled::denoise_tiled(mesh, topology, o, tiles, &mut |k| {
                done = base + k;
                tile_done(done)
            })
        };
        self.run_with(mesh, topology, &mut run)
    }

    /// [`Plan::run_tiled`] with every pass over the tiles made by `runner`
    /// ([`tiled::denoise_tiled_with`]: for a distributed engine, each tile
    /// a task calling [`tiled::tile_of_pass`] with the schedule, found by
    /// its index in [`Plan::tiled_runs`]).
    ///
    /// # Errors
    /// As [`tiled::denoise_tiled`], and what `runner` returns.
    pub fn run_tiled_with(
        &self,
        mesh: &Mesh,
        topology: &Topology,
        tiles: usize,
        runner: &mut PassRunner<'_>,
    ) -> Result<Report> {
        self.run_with(mesh, topology, &mut |o| {
            tiled::denoise_tiled_with(mesh, topology, o, tiles, runner)
        })
    }

    /// Every schedule a run of the plan in tiles may hand to its runner
    /// ([`Plan::run_tiled_with`]), in an order that depends on the plan
    /// alone: each candidate and each schedule the knobs tune, as given
    /// and unrepaired, and for the cad preset's choice of scale its
    /// standard and wide scales, as given and unrepaired (repeats left
    /// out). Processes that resolve the same plan list the same schedules,
    /// so an index names one across a cluster.
    pub fn tiled_runs(&self) -> Vec<DenoiseOptions> {
        let mut out: Vec<DenoiseOptions> = Vec::new();
        let mut push = |o: DenoiseOptions| {
            if !out.contains(&o) {
                out.push(o);
            }
        };
        for base in self.options.iter().chain(self.tuned.iter().flatten()) {
            for o in [base.clone(), base.clone().with_keep_orientation(false)] {
                if let Some(wide) = scale::wide(&o) {
                    let standard = scale::at_standard_scale(&o);
                    for s in [standard, wide] {
                        push(s.clone().with_keep_orientation(false));
                        push(s);
                    }
                }
                push(o);
            }
        }
        out
    }
}
