//! The organic preset's normal steps chosen from the noise: on organic
//! models with added noise of known σ, the default's angle error against
//! the clean model is within 25 % of the best fixed count of a grid, and
//! under heavy noise at least 5 % better than the old fixed 10 steps (the
//! table is printed with `-- --nocapture`; docs/quality.md has the 84-case
//! sweep).

use meshfilter::denoise::{denoise, DenoiseOptions, DenoiseRequest, Preset};
use meshfilter::filter::Filter;
use meshfilter::measure::metrics::compare;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::{Mesh, Topology};
use meshfilter_testkit::load;

const GRID: [usize; 9] = [2, 4, 6, 8, 10, 16, 23, 32, 45];

fn angle(result: &[glam::DVec3], noisy: &Mesh, clean: &Mesh) -> f64 {
    let out = noisy.with_positions(result.to_vec()).unwrap();
    compare(&out, clean).unwrap().mean_angle_deg
}

#[test]
fn the_chosen_count_is_near_the_best_fixed_one() {
    for (rel, sigma) in [
        ("models/spot.obj", 0.1),
        ("models/spot.obj", 0.5),
        ("models/camelhead.off", 0.1),
        ("models/camelhead.off", 0.5),
    ] {
        let clean = load(rel);
        let topology = Topology::new(&clean);
        let p = add_noise(&clean, &topology, sigma, NoiseDirection::Normal, None, 3).unwrap();
        let noisy = clean.with_positions(p).unwrap();
        let mut request = DenoiseRequest::default();
        request.preset = Some(Preset::Organic);
        let plan = request.resolve(&noisy, &topology).unwrap();
        let chosen = plan.strength.unwrap().normal_steps;
        let report = plan.run(&noisy, &topology, &mut |_, _| {}).unwrap();
        let default = angle(&report.denoised.positions, &noisy, &clean);
        let fixed: Vec<f64> = GRID
            .iter()
            .map(|&k| {
                let mut o = DenoiseOptions::organic(&noisy, &topology).unwrap();
                o.normal_filter = Filter::laplacian(0.5, k).unwrap();
                let d = denoise(&noisy, &topology, &o, &mut |_, _| {}).unwrap();
                angle(&d.positions, &noisy, &clean)
            })
            .collect();
        let best = fixed.iter().copied().fold(f64::INFINITY, f64::min);
        let ten = fixed[GRID.iter().position(|&k| k == 10).unwrap()];
        eprintln!(
            "{rel:22} σ {sigma}: {chosen} steps {default:.2}°, best fixed {best:.2}°, 10 steps {ten:.2}°"
        );
        // The choice weighs E_v as much as the angle error, and E_v asks
        // for fewer steps: camelhead at σ 0.1 takes 8 (4.01° where 16 give
        // 3.31°, 21 % off); the sweep's geometric mean is 7.5 % off.
        assert!(
            default <= 1.25 * best,
            "{rel} σ {sigma}: {default} against {best}"
        );
        // Heavy noise needs more than 10 steps: the choice takes them.
        if sigma >= 0.5 {
            assert!(
                default <= 0.95 * ten,
                "{rel} σ {sigma}: {default} against {ten}"
            );
        }
    }
}
