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
    /// The one schedule a run in one pass of tiles runs
    /// ([`tiled::TiledRun`], one task per tile), and the rings of
    /// halo it needs ([`tiled::depth`]).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for a plan that runs two
    /// candidates (`auto` on a mesh it judges whole) or a schedule that
    /// does not run in one pass.
    pub fn tiled_schedule(&self) -> Result<(&DenoiseOptions, usize)> {
        let [only] = self.options.as_slice() else {
            return Err(crate::error::invalid(
                "tiles",
                "auto runs both presets on a mesh this small and keeps one: choose the preset \
                 (organic or fig1) to run it in one pass of tiles"
                    .to_string(),
            ));
        };
        Ok((only, tiled::depth(only)?))
    }

    /// How [`Plan::run_tiled`] tiles `mesh` (the mesh resolved on): the
    /// deepest halo and the most passes of the schedules it may run, and
    /// the passes in all ([`TileHalo::tile_runs`]: at most, as `auto` on a
    /// mesh it judges whole may keep organic and not run cad's wide
    /// scale).
    ///
    /// # Errors
    /// As [`tiled::halo`].
    pub fn tile_halo(&self, mesh: &Mesh, topology: &Topology) -> Result<TileHalo> {
        let mut out: Option<TileHalo> = None;
        let mut tuned_passes = 0;
        for (k, o) in self
            .options
            .iter()
            .chain(self.tuned.iter().flatten())
            .enumerate()
        {
            let h = tiled::halo(mesh, topology, o)?;
            if k >= self.options.len() {
                // A tuned schedule runs instead of one candidate's kept run.
                tuned_passes = tuned_passes.max(h.all_passes);
            }
            out = Some(match out {
                None => h,
                Some(m) => TileHalo {
                    depth: m.depth.max(h.depth),
                    passes: m.passes.max(h.passes),
                    runs: m.runs + h.runs,
                    all_passes: m.all_passes
                        + if k >= self.options.len() {
                            0
                        } else {
                            h.all_passes
                        },
                },
            });
        }
        let mut h = out.expect("a plan runs at least one schedule");
        h.all_passes += tuned_passes;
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
