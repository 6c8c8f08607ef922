//! How `auto` judges a mesh judged whole: by a parametric bootstrap.
//!
//! Which preset is better depends on the unknown clean surface, but each
//! result is an estimate of it. Both results are taken in turn as a
//! *proxy* of the clean surface, noise of the measured kind and level
//! ([`crate::measure::noise_level`]) is added to each, and both presets
//! denoise both noisy proxies: the preset that restores the two proxies
//! better (the smaller sum of the mean face-normal angle errors against
//! them) is kept. Each preset restores its own proxy well (a piecewise
//! flat result is what guided filtering makes, a smooth one what the
//! linear filter makes), so one proxy alone favours whichever preset made
//! it; over both, the preset that also restores the other one wins. On a
//! CAD part the organic proxy keeps soft but real edges that cad restores
//! nearly as well as organic, while organic cannot restore cad's sharp
//! proxy; on a curved shape cad's facets are what organic cannot make,
//! and cad flattens organic's smooth proxy.
//!
//! On the 168 cases of `scripts/auto_choice_sweep.py` (12 models, σ from
//! 0.05 to 1 mean edges, Gaussian and impulsive noise) the rule keeps the
//! worse preset on fewer cases than the thresholds on the mean turn of
//! the input's normals (docs/quality.md, "How `auto` chooses"). A mesh
//! judged on a sample keeps those thresholds: on the sample's regions,
//! cut out with their rims held, the bootstrap misjudged.

use super::super::{denoise, DenoiseOptions};
use super::mean_angle_deg;
use crate::error::Result;
use crate::measure::noise::{add_noise, NoiseDirection};
use crate::measure::noise_level::NoiseLevel;
use crate::mesh::geometry::{face_normals_of, mean_edge_length};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Seed of the noise added to the proxies (fixed: the same mesh gives the
/// same choice).
pub const AUTO_BOOTSTRAP_SEED: u64 = 0x5eed_a070;

/// How well each preset restored the two noisy proxies: the sum of its
/// mean face-normal angle errors against the organic proxy and against
/// the cad proxy, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restore {
    /// The smooth (organic) preset's.
    pub smooth_deg: f64,
    /// The sharp-feature (cad) preset's.
    pub sharp_deg: f64,
}

impl Restore {
    /// True when cad restored the proxies better.
    pub fn sharp(&self) -> bool {
        self.sharp_deg < self.smooth_deg
    }

    /// cad's error over organic's: below 1 when cad restored them better.
    pub fn ratio(&self) -> f64 {
        self.sharp_deg / self.smooth_deg.max(f64::MIN_POSITIVE)
    }
}

/// The bootstrap of the module header on `mesh`, its errors counted over
/// all its faces.
pub(super) struct Bootstrap<'a> {
    pub(super) mesh: &'a Mesh,
    pub(super) topology: &'a Topology,
    pub(super) noise: &'a NoiseLevel,
    pub(super) smooth: &'a DenoiseOptions,
    pub(super) sharp: &'a DenoiseOptions,
}

impl Bootstrap<'_> {
    /// Both presets on both proxies (`smooth` and `sharp`: the two
    /// results on `mesh`), their summed errors.
    pub(super) fn restore(&self, smooth: &[DVec3], sharp: &[DVec3]) -> Result<Restore> {
        let (mut smooth_restore_deg, mut sharp_restore_deg) = (0.0, 0.0);
        for proxy in [smooth, sharp] {
            let clean = self.mesh.with_positions(proxy.to_vec())?;
            let noisy = self.mesh.with_positions(self.noisy(&clean)?)?;
            let target = face_normals_of(self.mesh, proxy);
            for (options, sum) in [
                (self.smooth, &mut smooth_restore_deg),
                (self.sharp, &mut sharp_restore_deg),
            ] {
                let restored = denoise(&noisy, self.topology, options, &mut |_, _| {})?;
                let out = face_normals_of(self.mesh, &restored.positions);
                *sum += mean_angle_deg(&target, &out, None);
            }
        }
        Ok(Restore {
            smooth_deg: smooth_restore_deg,
            sharp_deg: sharp_restore_deg,
        })
    }

    /// `proxy` with noise of the measured kind and level added along its
    /// normals, the level in the proxy's own mean edge lengths.
    fn noisy(&self, proxy: &Mesh) -> Result<Vec<DVec3>> {
        let edge = mean_edge_length(self.topology, proxy.positions());
        let sigma = if edge > 0.0 {
            self.noise.sigma * self.noise.edge_length / edge
        } else {
            self.noise.sigma
        };
        add_noise(
            proxy,
            self.topology,
            sigma,
            NoiseDirection::Normal,
            self.noise.impulsive_fraction,
            AUTO_BOOTSTRAP_SEED,
        )
    }
}
