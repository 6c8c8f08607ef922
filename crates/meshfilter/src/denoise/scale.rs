//! The cad preset's choice of spatial scale for guided normal filtering,
//! by the discrepancy principle.
//!
//! Guided filtering (Zhang et al. 2015) averages normals over a fixed
//! neighbourhood: two mean centroid distances, σ_s = 1, σ_r = 0.35 in the
//! reference code. On a piecewise-flat part a wider neighbourhood removes
//! what that one leaves of the noise — a slight, consistent tilt of the
//! planes next to corners and edges, which no later round removes — while
//! on a curved surface it flattens the shape itself. The two cases can be
//! told apart without the true surface (Morozov's discrepancy principle:
//! a denoiser should move the data by about the noise, no further). Both
//! scales remove the noise, so on a part whose shape both keep they move
//! the vertices by nearly the same distance; a scale that also flattens
//! curved parts moves them further. The cad preset runs both
//! and keeps the wide one when its RMS vertex displacement from the input
//! is at most [`WIDE_SCALE_DISCREPANCY`] (4 %) above the standard one's.
//!
//! The thresholds' measurements are in docs/quality.md ("Where the
//! thresholds come from").
//!
//! A mesh of more than [`AUTO_SAMPLE_ABOVE`] faces is judged on a sample
//! of it, as [`super::denoise_auto`] judges its presets, and only the
//! scale chosen runs on the whole mesh.

use super::{
    denoise_at_scale,
    sample::{unrepaired, JudgingSample},
    DenoiseOptions, Denoised, AUTO_SAMPLE_ABOVE,
};
use crate::error::Result;
use crate::laplacian::sphere::{FaceNeighbours, NormalWeights};
use crate::mesh::geometry::mean_edge_length;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Radius of the wide scale's neighbourhoods, in mean distances between
/// adjacent face centroids (the standard one: 2).
pub const WIDE_GUIDED_RADIUS: f64 = 3.0;

/// σ_s of the wide scale, in the same unit (the standard one: 1).
pub const WIDE_GUIDED_SIGMA_S: f64 = 2.0;

/// σ_r of the wide scale (the standard one: 0.35): a wider neighbourhood
/// reaches faces across more edges, and the narrower range kernel keeps
/// it to one side of them. (docs/quality.md compares 0.25 and 0.2.)
pub const WIDE_GUIDED_SIGMA_R: f64 = 0.2;

/// The wide scale is kept when its RMS vertex displacement exceeds the
/// standard scale's by at most this fraction (see the module docs for
/// the measurements: at most 3.2 % where it is better, at least 5.4 %
/// where it is worse).
pub const WIDE_SCALE_DISCREPANCY: f64 = 0.04;

/// What the choice of scale measured and kept.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ScaleChoice {
    /// True when the wide scale's result was kept.
    pub wide: bool,
    /// RMS distance the vertices moved at the standard scale, in mean
    /// edge lengths of the input.
    pub standard_rms: f64,
    /// The same at the wide scale.
    pub wide_rms: f64,
    /// Vertices the displacements were measured on: all of them, or the
    /// sample's ([`AUTO_SAMPLE_ABOVE`]).
    pub judged_vertices: usize,
}

impl ScaleChoice {
    /// The choice from the two displacements: wide when it moved the
    /// vertices at most [`WIDE_SCALE_DISCREPANCY`] further (never when
    /// the standard scale moved nothing).
    fn new(standard_rms: f64, wide_rms: f64, judged_vertices: usize) -> Self {
        Self {
            wide: standard_rms > 0.0 && wide_rms <= (1.0 + WIDE_SCALE_DISCREPANCY) * standard_rms,
            standard_rms,
            wide_rms,
            judged_vertices,
        }
    }

    /// What the choice measured and kept, in a sentence for the user.
    pub fn explain(&self, face_count: usize) -> String {
        if self.standard_rms == 0.0 {
            return "guided filtering kept the standard spatial scale: it moved no vertex, so \
there was nothing to choose the scale by"
                .to_string();
        }
        let judged = if self.judged_vertices > 0 && face_count > AUTO_SAMPLE_ABOVE {
            format!(", judged on a sample of {} vertices", self.judged_vertices)
        } else {
            String::new()
        };
        let d = 100.0 * self.discrepancy();
        let how_far = if d >= 0.0 {
            format!("{d:.1} % further than")
        } else {
            format!("{:.1} % less far than", -d)
        };
        format!(
            "guided filtering kept the {} spatial scale: the wide one (radius \
{WIDE_GUIDED_RADIUS}, sigma_s {WIDE_GUIDED_SIGMA_S}, sigma_r {WIDE_GUIDED_SIGMA_R}) moved the \
vertices {how_far} the standard one ({:.3} against {:.3} mean edge lengths RMS; wide kept up to \
{:.0} % further, where it removes only noise){judged}",
            if self.wide { "wide" } else { "standard" },
            self.wide_rms,
            self.standard_rms,
            100.0 * WIDE_SCALE_DISCREPANCY,
        )
    }

    /// (wide − standard) / standard displacement: how much further the
    /// wide scale moved the vertices.
    pub fn discrepancy(&self) -> f64 {
        (self.wide_rms - self.standard_rms) / self.standard_rms.max(f64::MIN_POSITIVE)
    }
}

/// `options` at the wide scale, when it asks for the choice
/// ([`DenoiseOptions::choose_scale`] with guided weights); `None` otherwise.
pub(super) fn wide(options: &DenoiseOptions) -> Option<DenoiseOptions> {
    if !options.choose_scale || !matches!(options.normal_weights, NormalWeights::Guided { .. }) {
        return None;
    }
    let mut w = options.clone();
    w.choose_scale = false;
    w.normal_weights = NormalWeights::Guided {
        sigma_s: WIDE_GUIDED_SIGMA_S,
        sigma_r: WIDE_GUIDED_SIGMA_R,
    };
    w.neighbours = FaceNeighbours::Radius(WIDE_GUIDED_RADIUS);
    Some(w)
}

/// `options` at the standard scale (as given), without the choice.
pub(super) fn at_standard_scale(options: &DenoiseOptions) -> DenoiseOptions {
    DenoiseOptions {
        choose_scale: false,
        ..options.clone()
    }
}

/// [`super::denoise`] choosing the scale: `options` as given (the
/// standard scale) and `wide`, both run, the one [`ScaleChoice`] keeps
/// returned (repaired afterwards as `options` asks, so that the repair
/// never moves the choice).
pub(super) fn denoise_choosing_scale(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    wide: &DenoiseOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Denoised> {
    choosing_scale_with(mesh, topology, options, wide, &mut |o| {
        denoise_at_scale(mesh, topology, o, progress)
    })
}

/// [`denoise_choosing_scale`] with the runs at one scale made by `run`
/// (in one piece, or in tiles: [`super::tiled`]).
pub(super) fn choosing_scale_with(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    wide: &DenoiseOptions,
    run: &mut dyn FnMut(&DenoiseOptions) -> Result<Denoised>,
) -> Result<Denoised> {
    let standard = at_standard_scale(options);
    if mesh.face_count() > AUTO_SAMPLE_ABOVE {
        let choice = judge_on_sample(mesh, topology, &standard, wide)?;
        let chosen = if choice.wide { wide } else { &standard };
        let mut out = run(chosen)?;
        out.scale = Some(choice);
        return Ok(out);
    }
    let at_standard = run(&unrepaired(&standard))?;
    choose_against(mesh, topology, options, wide, at_standard, run)
}

/// The choice on a mesh judged whole, from the standard scale's result
/// (`at_standard`, not repaired): the wide scale runs (made by `run`), and
/// the result kept is repaired as `options` asks.
pub(super) fn choose_against(
    mesh: &Mesh,
    topology: &Topology,
    options: &DenoiseOptions,
    wide: &DenoiseOptions,
    at_standard: Denoised,
    run: &mut dyn FnMut(&DenoiseOptions) -> Result<Denoised>,
) -> Result<Denoised> {
    let at_wide = run(&unrepaired(wide))?;
    let edge = length_unit(mean_edge_length(topology, mesh.positions()));
    let choice = ScaleChoice::new(
        rms_distance(mesh.positions(), &at_standard.positions, None) / edge,
        rms_distance(mesh.positions(), &at_wide.positions, None) / edge,
        mesh.vertex_count(),
    );
    let mut kept = if choice.wide { at_wide } else { at_standard };
    if options.keep_orientation {
        kept.keep_orientation(mesh, topology);
    }
    kept.scale = Some(choice);
    Ok(kept)
}

/// The choice for a large mesh, from both scales run on a sample of it
/// (the regions of [`super::judge_on_sample`]), judged on the vertices of
/// the sample's faces away from where it was cut out.
fn judge_on_sample(
    mesh: &Mesh,
    topology: &Topology,
    standard: &DenoiseOptions,
    wide: &DenoiseOptions,
) -> Result<ScaleChoice> {
    let s = JudgingSample::new(mesh, topology)?;
    let sample = &s.sample.mesh;
    // The vertices of the judged faces (all, when every face is judged).
    let judged = s.interior.as_ref().map(|faces| {
        let mut judged = vec![false; sample.vertex_count()];
        for (f, _) in faces.iter().enumerate().filter(|(_, &i)| i) {
            for &v in sample.face(f) {
                judged[v as usize] = true;
            }
        }
        judged
    });
    let count = judged
        .as_ref()
        .map_or(sample.vertex_count(), |j| j.iter().filter(|&&v| v).count());
    let x = sample.positions();
    let edge = length_unit(mean_edge_length(&s.own, x));
    let displacement = |o: &DenoiseOptions| -> Result<f64> {
        let out = s.denoise(o)?;
        Ok(rms_distance(x, &out.positions, judged.as_deref()) / edge)
    };
    Ok(ScaleChoice::new(
        displacement(standard)?,
        displacement(wide)?,
        count,
    ))
}

/// The mean edge length as the unit of the displacements, 1 when it is
/// not a positive finite length (every edge collapsed: nothing moves then,
/// and the displacements are 0 in any unit).
fn length_unit(mean_edge: f64) -> f64 {
    if mean_edge > 0.0 && mean_edge.is_finite() {
        mean_edge
    } else {
        1.0
    }
}

/// √(mean ‖a_i − b_i‖²) over the vertices of `only` (all when `None`;
/// 0 when it selects none), summed in index order.
fn rms_distance(a: &[DVec3], b: &[DVec3], only: Option<&[bool]>) -> f64 {
    let (sum, count) = a
        .iter()
        .zip(b)
        .enumerate()
        .filter(|(i, _)| only.is_none_or(|o| o[*i]))
        .fold((0.0, 0usize), |(s, c), (_, (p, q))| {
            (s + p.distance_squared(*q), c + 1)
        });
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::denoise::denoise;
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::shapes;

    /// `options` at the scale `c` kept, without a choice.
    fn at_chosen_scale(options: &DenoiseOptions, c: &ScaleChoice) -> DenoiseOptions {
        match c.wide {
            true => wide(options).unwrap(),
            false => DenoiseOptions {
                choose_scale: false,
                ..options.clone()
            },
        }
    }

    #[test]
    fn the_wide_scale_is_kept_up_to_the_discrepancy_bound() {
        assert!(ScaleChoice::new(0.30, 0.30 * 1.039, 10).wide);
        assert!(ScaleChoice::new(0.30, 0.29, 10).wide);
        let c = ScaleChoice::new(0.30, 0.30 * 1.041, 10);
        assert!(!c.wide);
        assert!((c.discrepancy() - 0.041).abs() < 1e-12);
        // Nothing moved at the standard scale: nothing to judge by.
        assert!(!ScaleChoice::new(0.0, 0.0, 10).wide);
        assert!(!ScaleChoice::new(0.3, f64::NAN, 10).wide);
    }

    #[test]
    fn collapsed_or_motionless_meshes_keep_the_standard_scale_with_finite_figures() {
        // Every vertex at one point (all edges of length 0), and a flat
        // clean grid the filter leaves in place.
        let p = vec![DVec3::ONE; 4];
        let faces: &[[u32; 3]] = &[[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
        let collapsed = Mesh::from_faces(p, faces).unwrap();
        for mesh in [collapsed, shapes::grid(6, 6)] {
            let topology = Topology::new(&mesh);
            let out = denoise(&mesh, &topology, &DenoiseOptions::cad(), &mut |_, _| {}).unwrap();
            let c = out.scale.unwrap();
            assert!(!c.wide, "{c:?}");
            assert_eq!((c.standard_rms, c.wide_rms), (0.0, 0.0));
            assert_eq!(c.discrepancy(), 0.0);
            assert!(out.positions.iter().all(|p| p.is_finite()));
        }
    }

    #[test]
    fn only_guided_weights_asked_to_choose_get_a_wide_scale() {
        let cad = DenoiseOptions::cad();
        let w = wide(&cad).unwrap();
        assert!(!w.choose_scale);
        assert_eq!(w.neighbours, FaceNeighbours::Radius(WIDE_GUIDED_RADIUS));
        assert_eq!(
            w.normal_weights,
            NormalWeights::Guided {
                sigma_s: WIDE_GUIDED_SIGMA_S,
                sigma_r: WIDE_GUIDED_SIGMA_R
            }
        );
        assert!(wide(&DenoiseOptions::guided()).is_none());
        let mut bilateral = DenoiseOptions::cad();
        bilateral.normal_weights = NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: 0.35,
        };
        assert!(wide(&bilateral).is_none());
        assert_eq!(cad.runs_reported(AUTO_SAMPLE_ABOVE), 2);
        assert_eq!(cad.runs_reported(AUTO_SAMPLE_ABOVE + 1), 1);
        assert_eq!(DenoiseOptions::guided().runs_reported(10), 1);
    }

    /// The result is exactly one of the two fixed-scale runs, the one the
    /// reported displacements choose, repaired as a plain run would be.
    #[test]
    fn the_kept_result_is_the_chosen_scales_own_run() {
        let clean = shapes::icosphere(3);
        let topology = Topology::new(&clean);
        let noisy = add_noise(&clean, &topology, 0.3, NoiseDirection::Normal, None, 4).unwrap();
        let noisy = clean.with_positions(noisy).unwrap();
        let mut cad = DenoiseOptions::cad();
        cad.rounds = 3;
        let mut runs = 0;
        let mut last = usize::MAX;
        let out = denoise(&noisy, &topology, &cad, &mut |phase, k| {
            if phase == 0 && k < last {
                runs += 1;
            }
            if phase == 0 {
                last = k;
            }
        })
        .unwrap();
        assert_eq!(runs, 2, "both scales report their progress");
        let c = out.scale.unwrap();
        assert_eq!(c.judged_vertices, clean.vertex_count());
        assert!(c.standard_rms > 0.0 && c.wide_rms > 0.0);
        let chosen = at_chosen_scale(&cad, &c);
        let plain = denoise(&noisy, &topology, &chosen, &mut |_, _| {}).unwrap();
        assert_eq!(plain.positions, out.positions);
        assert!(plain.scale.is_none());
        // On a sphere the wide scale flattens: the standard one is kept.
        assert!(!c.wide, "{c:?}");
    }

    #[test]
    fn a_large_mesh_is_judged_on_a_sample_and_only_the_choice_runs_whole() {
        let clean = shapes::torus(260, 130);
        assert!(clean.face_count() > AUTO_SAMPLE_ABOVE);
        let topology = Topology::new(&clean);
        let noisy = add_noise(&clean, &topology, 0.2, NoiseDirection::Normal, None, 2).unwrap();
        let noisy = clean.with_positions(noisy).unwrap();
        let mut cad = DenoiseOptions::cad();
        cad.rounds = 1;
        let mut reported = 0;
        let out = denoise(&noisy, &topology, &cad, &mut |_, _| reported += 1).unwrap();
        let c = out.scale.unwrap();
        assert!(c.judged_vertices > 0 && c.judged_vertices < clean.vertex_count());
        // One run reported: one normal step and ten vertex steps.
        assert_eq!(reported, 11);
        let chosen = at_chosen_scale(&cad, &c);
        let plain = denoise(&noisy, &topology, &chosen, &mut |_, _| {}).unwrap();
        assert_eq!(plain.positions, out.positions);
    }
}
