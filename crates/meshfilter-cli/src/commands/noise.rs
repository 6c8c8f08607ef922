//! `meshfilter noise`: synthetic Gaussian noise.

use crate::args::{NoiseArgs, NoiseDirectionArg};
use crate::ui::{usage, Timings, Ui};
use anyhow::Result;
use meshfilter::error::Num;
use meshfilter::measure::noise::{add_noise, NoiseDirection};

pub fn run(ui: &Ui, a: NoiseArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    if !(a.sigma >= 0.0 && a.sigma.is_finite()) {
        return Err(usage(format!("--sigma must be >= 0, got {}", Num(a.sigma))));
    }
    if let Some(f) = a.impulsive {
        if !(f > 0.0 && f <= 1.0) {
            return Err(usage(format!(
                "--impulsive must be in (0, 1], got {}",
                Num(f)
            )));
        }
    }
    let (job, options) = super::job::Job::open(ui, &mut t, &a.files, false, crate::memory::NOISE)?;
    // Not renumbered: the noise of each vertex follows the input's order.
    let (mesh, topology) = (job.input(), &job.topology);
    let direction = match a.direction {
        NoiseDirectionArg::Normal => NoiseDirection::Normal,
        NoiseDirectionArg::Random => NoiseDirection::Random,
    };
    let x = add_noise(mesh, topology, a.sigma, direction, a.impulsive, a.seed)?;
    t.mark("noise");
    job.save(
        ui,
        &mut t,
        (&a.files.input, &a.files.output),
        x,
        &options,
        "noise",
    )?;
    t.report();
    Ok(())
}
