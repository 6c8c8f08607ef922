//! The noise estimate on the repository's meshes with added noise of known
//! σ (in mean edge lengths, along the normals): CAD and organic shapes,
//! Gaussian noise on every vertex and impulsive noise on a fifth of them.
//! Where the estimate is within 20 % of the truth is asserted; the whole
//! table is printed (`-- --nocapture`), and docs/quality.md quotes it.

use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::measure::noise_level::{estimate_noise, NoiseLevel};
use meshfilter::Topology;
use meshfilter_testkit::load;

const SIGMAS: [f64; 5] = [0.05, 0.1, 0.3, 0.5, 1.0];

/// The estimate on `rel` with each σ of `SIGMAS` added.
fn estimates(rel: &str, impulsive: Option<f64>) -> Vec<NoiseLevel> {
    let mesh = load(rel);
    let topology = Topology::new(&mesh);
    SIGMAS
        .iter()
        .map(|&sigma| {
            let p = add_noise(
                &mesh,
                &topology,
                sigma,
                NoiseDirection::Normal,
                impulsive,
                3,
            )
            .unwrap();
            let noisy = mesh.with_positions(p).unwrap();
            estimate_noise(&noisy, &Topology::new(&noisy)).unwrap()
        })
        .collect()
}

fn ratios(levels: &[NoiseLevel]) -> Vec<f64> {
    levels
        .iter()
        .zip(SIGMAS)
        .map(|(l, s)| l.sigma / s)
        .collect()
}

/// Asserts the estimate within 20 % of the truth for the σ in `range`, the
/// noise called impulsive exactly when it is, and (`fraction`) the fraction
/// of vertices it moved found within 0.08.
fn check(rel: &str, impulsive: Option<f64>, range: std::ops::RangeInclusive<f64>, fraction: bool) {
    let levels = estimates(rel, impulsive);
    let r = ratios(&levels);
    eprintln!("{rel:28} {impulsive:?} σ/σ_true {r:.2?}");
    for ((level, sigma), ratio) in levels.iter().zip(SIGMAS).zip(&r) {
        if range.contains(&sigma) {
            assert!(
                (0.8..=1.2).contains(ratio),
                "{rel} σ {sigma} {impulsive:?}: {level:?}"
            );
            assert_eq!(
                level.impulsive_fraction.is_some(),
                impulsive.is_some(),
                "{rel} σ {sigma}: {level:?}"
            );
            if let (true, Some(found), Some(truth)) =
                (fraction, level.impulsive_fraction, impulsive)
            {
                assert!((found - truth).abs() < 0.08, "{rel} σ {sigma}: {level:?}");
            }
        }
    }
}

#[test]
fn gaussian_noise_is_measured_within_a_fifth() {
    for rel in [
        "models/stanford-bunny.obj",
        "models/lilium.obj",
        "models/spot.obj",
        "models/camelhead.off",
    ] {
        check(rel, None, 0.05..=1.0, false);
    }
    // A CAD part: from 0.1 mean edges (at 0.05 its creases read as
    // impulsive noise).
    check("models/fandisk.obj", None, 0.1..=1.0, false);
}

#[test]
fn impulsive_noise_is_measured_within_a_fifth() {
    for rel in [
        "models/lilium.obj",
        "models/spot.obj",
        "models/camelhead.off",
        "models/face.obj",
    ] {
        check(rel, Some(0.2), 0.1..=0.5, true);
    }
    check("models/stanford-bunny.obj", Some(0.2), 0.3..=0.5, true);
    // On the CAD part the crease vertices join the thrown-off ones: the
    // fraction reads high (0.36 for 0.2), σ is right.
    check("models/fandisk.obj", Some(0.2), 0.3..=0.3, false);
}

#[test]
fn more_noise_reads_as_more() {
    for rel in ["models/cow.obj", "models/beetle.obj", "models/fandisk.obj"] {
        let s: Vec<f64> = estimates(rel, None).iter().map(|l| l.sigma).collect();
        eprintln!("{rel:28} σ {s:.3?}");
        assert!(s.windows(2).skip(1).all(|w| w[0] < w[1]), "{rel}: {s:?}");
    }
}
