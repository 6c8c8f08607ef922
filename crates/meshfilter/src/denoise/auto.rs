//! `auto`: run the organic and the cad preset and keep one, judged from
//! the mesh itself: a mesh judged whole by a parametric bootstrap
//! (`auto/bootstrap.rs`: which preset better restores both results with
//! noise of the measured level added), a large mesh on a sample by
//! thresholds on how far each result turns the input's normals.

mod bootstrap;

pub use bootstrap::{Restore, AUTO_BOOTSTRAP_SEED};

use super::sample::{unrepaired, JudgingSample};
use super::{denoise, scale, DenoiseOptions, Denoised};
use crate::error::Result;
use crate::measure::metrics::change;
use crate::measure::noise_level::{estimate_noise, NoiseLevel};
use crate::mesh::geometry::{face_normals, face_normals_of};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use bootstrap::Bootstrap;
use glam::DVec3;

/// The largest relative excess turn of [`denoise_auto`] that still picks
/// the sharp-feature (guided) result; see there for the measurements.
pub const AUTO_EXCESS_TURN: f64 = 0.06;

/// An edge whose two faces' normals are less than this many degrees apart
/// is flat, for [`denoise_auto`]'s second test.
pub const AUTO_FLAT_DEG: f64 = 1.0;

/// [`denoise_auto`] also keeps the sharp-feature result when its excess
/// turn is at most [`AUTO_FLAT_EXCESS`] and it has at least this many
/// times the smooth result's fraction of flat edges ([`AUTO_FLAT_DEG`]):
/// most of the part came out exactly flat, where the smooth result left
/// the noise's ripples (measurements: docs/quality.md).
pub const AUTO_FLAT_RATIO: f64 = 3.2;

/// The largest excess turn at which [`AUTO_FLAT_RATIO`] still keeps the
/// sharp-feature result (organic models with noise measured ≥ 7.8 % where
/// their flat ratio is highest; the coarse ones ≥ 10 %).
pub const AUTO_FLAT_EXCESS: f64 = 0.08;

/// Meshes with more faces than this are judged by [`denoise_auto`] on a
/// sample of [`AUTO_SAMPLE_REGIONS`] regions of [`AUTO_SAMPLE_REGION_FACES`]
/// faces (16,000 faces), so that the choice costs the same on a mesh of any
/// size (on a 2M-face torus, 2 % of the organic denoise's time); smaller
/// meshes are judged on all their faces.
pub const AUTO_SAMPLE_ABOVE: usize = 60_000;

/// Faces of the sample within this many edges of where it was cut out
/// are left out of the judgement (a filter treats them as boundary faces).
pub const AUTO_SAMPLE_MARGIN: usize = 4;

/// Regions of the sample of [`AUTO_SAMPLE_ABOVE`].
pub const AUTO_SAMPLE_REGIONS: usize = 8;

/// Faces per region of the sample of [`AUTO_SAMPLE_ABOVE`].
pub const AUTO_SAMPLE_REGION_FACES: usize = 2_000;

/// What [`denoise_auto`] measured and chose.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct AutoChoice {
    /// True when the sharp-feature result was kept.
    pub sharp: bool,
    /// Mean angle between the input's face normals and the smooth
    /// (organic) result's, in degrees.
    pub smooth_turn_deg: f64,
    /// The same for the sharp-feature result.
    pub sharp_turn_deg: f64,
    /// Fraction of the edges the smooth result left flat
    /// ([`AUTO_FLAT_DEG`]).
    pub smooth_flat: f64,
    /// The same for the sharp-feature result.
    pub sharp_flat: f64,
    /// Faces the turns were measured on: all of them, or the sample's
    /// ([`AUTO_SAMPLE_ABOVE`]); 0 when the sharp preset was not run.
    pub judged_faces: usize,
    /// On a mesh judged whole with its noise measured, the bootstrap's
    /// errors, which made the choice (the turns and flat fractions are
    /// then only reported).
    pub restore: Option<Restore>,
    /// Why the sharp-feature preset was not even run (its neighbourhoods
    /// would be quadratic on this mesh:
    /// [`check_vertex_ring_work`](crate::laplacian::sphere::check_vertex_ring_work)),
    /// when it was not.
    pub declined: Option<crate::laplacian::sphere::VertexRingWork>,
}

impl AutoChoice {
    /// (sharp turn − smooth turn) / smooth turn: how much further the
    /// sharp-feature result turns the input's normals.
    pub fn excess(&self) -> f64 {
        (self.sharp_turn_deg - self.smooth_turn_deg) / self.smooth_turn_deg.max(f64::MIN_POSITIVE)
    }

    /// sharp flat fraction / smooth flat fraction ([`AUTO_FLAT_RATIO`]):
    /// 1 when neither has a flat edge, +∞ when only the sharp one has.
    pub fn flat_ratio(&self) -> f64 {
        match (self.sharp_flat > 0.0, self.smooth_flat > 0.0) {
            (_, true) => self.sharp_flat / self.smooth_flat,
            (true, false) => f64::INFINITY,
            (false, false) => 1.0,
        }
    }
}

/// Runs `smooth` (the linear default, for organic shapes) and `sharp`
/// (guided filtering, for CAD parts) and keeps one, judged from the mesh
/// itself.
///
/// A mesh judged whole (at most [`AUTO_SAMPLE_ABOVE`] faces) with its
/// noise measured is judged by a parametric bootstrap
/// (`denoise/auto/bootstrap.rs`): noise of the measured kind and level is
/// added to both results, both presets denoise both, and the one with the
/// smaller summed error against them is kept.
///
/// A larger mesh is judged on a sample (both presets run on the sample
/// alone), and only the preset chosen runs on the whole mesh: `progress`
/// then reports that run alone. There, as on a mesh whose noise cannot be
/// measured, both turn the noisy normals by about the noise, but on a
/// curved surface the sharp-feature filter makes flat facets, which turn
/// the normals further: the sharp result is kept when its mean turn of
/// the input's face normals exceeds the smooth one's by at most
/// [`AUTO_EXCESS_TURN`] (6 %), or when its excess is at most
/// [`AUTO_FLAT_EXCESS`] and it left at least [`AUTO_FLAT_RATIO`] times as
/// many edges flat as the smooth one (a part that came out piecewise
/// flat). The measurements behind the thresholds are in docs/quality.md.
///
/// The sharp result is judged at the standard spatial scale even when
/// `sharp` chooses its scale ([`DenoiseOptions::choose_scale`]). When cad
/// is kept, its choice of scale follows (on a mesh judged whole, from the
/// standard result already computed and one wide run).
///
/// # Errors
/// As [`denoise`].
pub fn denoise_auto(
    mesh: &Mesh,
    topology: &Topology,
    smooth: &DenoiseOptions,
    sharp: &DenoiseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(Denoised, AutoChoice)> {
    // Only a mesh judged whole judges by the noise.
    let noise = (mesh.face_count() <= AUTO_SAMPLE_ABOVE)
        .then(|| estimate_noise(mesh, topology))
        .flatten();
    denoise_auto_with(mesh, topology, smooth, sharp, noise.as_ref(), &mut |o| {
        denoise(mesh, topology, o, progress)
    })
}

/// [`denoise_auto`] with the noise measured on `mesh` (`noise`) and every
/// run of a preset on the whole mesh made by `run`, as [`denoise`] makes
/// it (in one piece, or in tiles: [`super::tiled::denoise_tiled`]).
pub(super) fn denoise_auto_with(
    mesh: &Mesh,
    topology: &Topology,
    smooth: &DenoiseOptions,
    sharp: &DenoiseOptions,
    noise: Option<&NoiseLevel>,
    run: &mut dyn FnMut(&DenoiseOptions) -> Result<Denoised>,
) -> Result<(Denoised, AutoChoice)> {
    if let Some(choice) = judge_on_sample(mesh, topology, smooth, sharp)? {
        let chosen = if choice.sharp { sharp } else { smooth };
        return Ok((run(chosen)?, choice));
    }
    let smooth_result = run(&unrepaired(smooth))?;
    // Judged at the standard scale (the one the thresholds were measured
    // with); the cad preset's choice of scale follows when cad is kept.
    let sharp_standard = scale::at_standard_scale(sharp);
    let sharp_result = run(&unrepaired(&sharp_standard))?;
    let input = face_normals(mesh);
    let mut choice = AutoChoice::new(
        Judged::new(mesh, topology, &input, &smooth_result, None),
        Judged::new(mesh, topology, &input, &sharp_result, None),
        mesh.face_count(),
    );
    if let Some(noise) = noise {
        let restore = Bootstrap {
            mesh,
            topology,
            noise,
            smooth: &unrepaired(smooth),
            sharp: &unrepaired(&sharp_standard),
        }
        .restore(&smooth_result.positions, &sharp_result.positions)?;
        // A result that collapsed (a thin part flattened, its volume
        // halved: what the CLI refuses to write) is never kept over one
        // that did not; the bootstrap judges the normals only.
        let collapsed = |d: &Denoised| {
            !change(mesh, topology, &d.positions)
                .collapse_signs(mesh.face_count())
                .is_empty()
        };
        choice.sharp = match (collapsed(&smooth_result), collapsed(&sharp_result)) {
            (false, true) => false,
            (true, false) => true,
            _ => restore.sharp(),
        };
        choice.restore = Some(restore);
    }
    let (mut kept, options) = match (choice.sharp, scale::wide(sharp)) {
        (true, Some(wide)) => {
            let kept = scale::choose_against(
                mesh,
                topology,
                &unrepaired(sharp),
                &wide,
                sharp_result,
                run,
            )?;
            (kept, sharp)
        }
        (true, None) => (sharp_result, sharp),
        (false, _) => (smooth_result, smooth),
    };
    if options.keep_orientation {
        kept.keep_orientation(mesh, topology);
    }
    Ok((kept, choice))
}

/// [`denoise_auto`]'s choice for a mesh of more than
/// [`AUTO_SAMPLE_ABOVE`] faces, judged on a sample without running either
/// preset on the whole mesh (`None` for a smaller mesh, which
/// [`denoise_auto`] judges on all its faces): for a caller that wants to
/// run the chosen preset itself (the CLI, to show that run's progress).
///
/// # Errors
/// As [`denoise`].
pub fn judge_on_sample(
    mesh: &Mesh,
    topology: &Topology,
    smooth: &DenoiseOptions,
    sharp: &DenoiseOptions,
) -> Result<Option<AutoChoice>> {
    if let Some(choice) = AutoChoice::declined(mesh, sharp) {
        return Ok(Some(choice));
    }
    if mesh.face_count() <= AUTO_SAMPLE_ABOVE {
        return Ok(None);
    }
    let s = JudgingSample::new(mesh, topology)?;
    let input = face_normals(&s.sample.mesh);
    let judge = |o: &DenoiseOptions| -> Result<Judged> {
        Ok(Judged::new(
            &s.sample.mesh,
            &s.own,
            &input,
            &s.denoise(o)?,
            s.interior.as_deref(),
        ))
    };
    // At the standard scale, as in `denoise_auto`.
    let sharp = scale::at_standard_scale(sharp);
    let judged = match &s.interior {
        Some(faces) => faces.iter().filter(|&&i| i).count(),
        None => s.sample.mesh.face_count(),
    };
    Ok(Some(AutoChoice::new(
        judge(smooth)?,
        judge(&sharp)?,
        judged,
    )))
}

impl AutoChoice {
    /// The smooth preset, without a judgement, when the sharp one cannot
    /// run on `mesh` in reasonable time and memory (a vertex of very high
    /// valence: [`check_vertex_ring_work`](crate::laplacian::sphere::check_vertex_ring_work)).
    fn declined(mesh: &Mesh, sharp: &DenoiseOptions) -> Option<Self> {
        use crate::laplacian::sphere::{needs_vertex_ring, VertexRingWork};
        if !needs_vertex_ring(sharp.normal_weights, sharp.neighbours) {
            return None;
        }
        let work = VertexRingWork::of(mesh);
        if work.fits(mesh.face_count()) {
            return None;
        }
        Some(Self {
            sharp: false,
            smooth_turn_deg: 0.0,
            sharp_turn_deg: 0.0,
            smooth_flat: 0.0,
            sharp_flat: 0.0,
            judged_faces: 0,
            restore: None,
            declined: Some(work),
        })
    }

    /// The choice from what the two results measured: sharp when its
    /// excess turn is at most [`AUTO_EXCESS_TURN`], or at most
    /// [`AUTO_FLAT_EXCESS`] with a flat ratio of at least
    /// [`AUTO_FLAT_RATIO`].
    fn new(smooth: Judged, sharp: Judged, judged_faces: usize) -> Self {
        let choice = Self {
            sharp: false,
            smooth_turn_deg: smooth.turn_deg,
            sharp_turn_deg: sharp.turn_deg,
            smooth_flat: smooth.flat,
            sharp_flat: sharp.flat,
            judged_faces,
            restore: None,
            declined: None,
        };
        Self {
            sharp: choice.excess() <= AUTO_EXCESS_TURN
                || (choice.excess() <= AUTO_FLAT_EXCESS && choice.flat_ratio() >= AUTO_FLAT_RATIO),
            ..choice
        }
    }
}

/// What [`denoise_auto`] measures of one result, over the faces of `only`
/// (all when `None`; degenerate faces on either side left out).
struct Judged {
    /// Mean angle between the input's face normals and the result's, in
    /// degrees.
    turn_deg: f64,
    /// Fraction of the edges between two such faces whose normals are
    /// less than [`AUTO_FLAT_DEG`] apart in the result.
    flat: f64,
}

/// Mean angle between the normals `a` and `b` (one per face) over the
/// faces of `only` (all when `None`), faces with a zero normal on either
/// side left out, in degrees.
fn mean_angle_deg(a: &[DVec3], b: &[DVec3], only: Option<&[bool]>) -> f64 {
    let (sum, count) = (0..a.len())
        .filter(|&f| only.is_none_or(|o| o[f]) && a[f] != DVec3::ZERO && b[f] != DVec3::ZERO)
        .fold((0.0, 0usize), |(s, c), f| {
            (s + a[f].dot(b[f]).clamp(-1.0, 1.0).acos(), c + 1)
        });
    (sum / count.max(1) as f64).to_degrees()
}

impl Judged {
    /// `input`: `mesh`'s own face normals (the same for both results).
    fn new(
        mesh: &Mesh,
        topology: &Topology,
        input: &[DVec3],
        d: &Denoised,
        only: Option<&[bool]>,
    ) -> Self {
        let out = face_normals_of(mesh, &d.positions);
        let counted = |f: usize| {
            only.is_none_or(|o| o[f]) && input[f] != DVec3::ZERO && out[f] != DVec3::ZERO
        };
        let cos_flat = AUTO_FLAT_DEG.to_radians().cos();
        let (mut flat, mut edges) = (0usize, 0usize);
        for e in 0..topology.edges().len() {
            if let [a, b] = *topology.edge_faces().row(e) {
                let (a, b) = (a as usize, b as usize);
                if counted(a) && counted(b) {
                    edges += 1;
                    flat += usize::from(out[a].dot(out[b]) >= cos_flat);
                }
            }
        }
        Self {
            turn_deg: mean_angle_deg(input, &out, only),
            flat: flat as f64 / edges.max(1) as f64,
        }
    }
}

impl AutoChoice {
    /// What `auto` measured and chose, in a sentence for the user: both
    /// tests' numbers, and on a sampled (large) mesh where cad was kept,
    /// that organic is the faster choice.
    pub fn explain(&self, face_count: usize) -> String {
        if let Some(work) = &self.declined {
            return format!(
                "preset auto chose organic without trying cad: {}",
                work.explain(face_count)
            );
        }
        if let Some(r) = &self.restore {
            return format!(
                "preset auto chose {}: noise of the measured level added to each preset's \
                 result, cad restored the two by {:.2}° of mean normal error in all, organic by \
                 {:.2}° ({:.2}×)",
                if self.sharp { "cad" } else { "organic" },
                r.sharp_deg,
                r.smooth_deg,
                r.ratio(),
            );
        }
        let sampled = self.judged_faces < face_count;
        // A ratio over no flat edge at all is said in words, never "inf×".
        let ratio = match self.flat_ratio() {
            r if r.is_finite() => format!("{r:.1}× as many edges flat"),
            _ => "flat edges where the smooth one leaves none".into(),
        };
        format!(
            "preset auto chose {}: the sharp-feature result turns the input's normals by {:.2}° on \
average, the smooth one by {:.2}° ({:+.1} %; cad up to {:.0} %), and leaves {ratio} \
({:.0} % against {:.0} %; cad also from {:.1}× up to {:.0} %){}{}",
            if self.sharp { "cad" } else { "organic" },
            self.sharp_turn_deg,
            self.smooth_turn_deg,
            100.0 * self.excess(),
            100.0 * AUTO_EXCESS_TURN,
            100.0 * self.sharp_flat,
            100.0 * self.smooth_flat,
            AUTO_FLAT_RATIO,
            100.0 * AUTO_FLAT_EXCESS,
            if sampled {
                format!(
                    ", judged on {} faces of a sample of the surface",
                    self.judged_faces
                )
            } else {
                String::new()
            },
            if sampled && self.sharp {
                "; guided filtering takes 6-15 times as long as --preset organic"
            } else {
                ""
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(excess: f64, smooth_flat: f64, sharp_flat: f64) -> AutoChoice {
        let smooth = Judged {
            turn_deg: 20.0,
            flat: smooth_flat,
        };
        let sharp = Judged {
            turn_deg: 20.0 * (1.0 + excess),
            flat: sharp_flat,
        };
        AutoChoice::new(smooth, sharp, 100)
    }

    fn cube(levels: usize) -> Mesh {
        crate::design::subdivide::subdivide(&crate::shapes::cube(), levels)
            .unwrap()
            .mesh
    }

    fn noisy(mesh: &Mesh, sigma: f64) -> (Mesh, Topology) {
        use crate::measure::noise::{add_noise, NoiseDirection};
        let topology = Topology::new(mesh);
        let p = add_noise(mesh, &topology, sigma, NoiseDirection::Normal, None, 5).unwrap();
        (mesh.with_positions(p).unwrap(), topology)
    }

    /// The default request's choice (organic at the strength it chooses
    /// from the noise, cad with its rounds) on `mesh`.
    fn default_choice(mesh: &Mesh, topology: &Topology) -> AutoChoice {
        let plan = crate::denoise::DenoiseRequest::default()
            .resolve(mesh, topology)
            .unwrap();
        let report = plan.run(mesh, topology, &mut |_, _| {}).unwrap();
        report.auto.expect("auto ran")
    }

    #[test]
    fn a_mesh_judged_whole_keeps_the_preset_that_restores_both_proxies_better() {
        let (cube, topology) = noisy(&cube(4), 0.3);
        let choice = default_choice(&cube, &topology);
        let restore = choice.restore.expect("judged by the bootstrap");
        assert!(
            choice.sharp && restore.sharp_deg < restore.smooth_deg,
            "{choice:?}"
        );
        assert!(restore.ratio() < 1.0);
        let (sphere, topology) = noisy(&crate::shapes::icosphere(4), 0.3);
        let choice = default_choice(&sphere, &topology);
        assert!(
            !choice.sharp && !choice.restore.unwrap().sharp(),
            "{choice:?}"
        );
        assert!(choice.explain(sphere.face_count()).contains("organic by"));
    }

    #[test]
    fn the_same_mesh_gives_the_same_choice_and_the_errors_are_finite() {
        let (cube, topology) = noisy(&cube(3), 0.2);
        let (smooth, sharp) = (DenoiseOptions::default(), DenoiseOptions::cad());
        let a = denoise_auto(&cube, &topology, &smooth, &sharp, &mut |_, _| {}).unwrap();
        let b = denoise_auto(&cube, &topology, &smooth, &sharp, &mut |_, _| {}).unwrap();
        assert_eq!(a.1, b.1);
        let r = a.1.restore.unwrap();
        assert!(r.smooth_deg.is_finite() && r.sharp_deg > 0.0);
        assert_eq!(a.0.positions, b.0.positions);
    }

    #[test]
    fn auto_keeps_cad_on_a_small_excess_or_a_moderate_one_that_came_out_flat() {
        // Within 6 %: cad, however flat.
        assert!(choice(0.02, 0.2, 0.2).sharp);
        // 6–8 %: cad only when it left ≥ 3.2× the flat edges (a refined
        // part, 6.3 % and 4.3×) — not an organic model (7.8 %, 2.1×).
        assert!(choice(0.063, 0.2, 0.86).sharp);
        assert!(!choice(0.078, 0.2, 0.42).sharp);
        // Beyond 8 %: organic, however flat (a coarse cylinder, 10 %, 4.5×).
        assert!(!choice(0.10, 0.1, 0.45).sharp);
        // The ratio without flat edges on one side or both.
        assert_eq!(choice(0.07, 0.0, 0.0).flat_ratio(), 1.0);
        assert_eq!(choice(0.07, 0.0, 0.5).flat_ratio(), f64::INFINITY);
        assert!(choice(0.07, 0.0, 0.5).sharp);
        assert!((choice(0.07, 0.2, 0.5).flat_ratio() - 2.5).abs() < 1e-12);
    }
}
