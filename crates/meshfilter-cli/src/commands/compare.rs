//! `meshfilter compare`: quality metrics against a ground truth.

use crate::args::CompareArgs;
use crate::ui::{load, Ui};
use anyhow::Result;
use meshfilter::measure::metrics::{compare, Comparison};

pub fn run(ui: &Ui, a: CompareArgs) -> Result<()> {
    // The two files are read at the same time (each parse is mostly one
    // thread's work); the result's error is reported first.
    let (result, truth) = rayon::join(|| load(ui, &a.result, None), || load(ui, &a.truth, None));
    let (result, truth) = (result?.mesh, truth?.mesh);
    let c = compare(&result, &truth)
        .map_err(|e| anyhow::anyhow!("{} vs {}: {e}", a.result.display(), a.truth.display()))?;
    if a.json {
        let j = comparison_json(&c);
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        println!("mean normal angle error  {:.4}°", c.mean_angle_deg);
        println!(
            "E_v (area-weighted RMS)  {:.6e}  ({:.4} mean edge lengths)",
            c.ev, c.ev_rel
        );
        println!("mean distance            {:.6e}", c.mean_dist);
        println!("Hausdorff distance       {:.6e}", c.hausdorff);
        match c.volume_change {
            Some(v) => println!("volume change            {:+.4} %", 100.0 * v),
            None => println!("volume change            n/a (open mesh)"),
        }
        println!("tangential drift (RMS)   {:.6e}", c.tangential_rms);
        println!(
            "flipped faces            {} (normal more than 90° from the truth's)",
            c.flipped_faces
        );
        println!(
            "degenerate faces         {} (zero area)",
            c.degenerate_faces
        );
    }
    Ok(())
}

/// `compare --json`'s object (the studio's Compare shows the same).
pub(crate) fn comparison_json(c: &Comparison) -> serde_json::Value {
    serde_json::json!({
        "mean_angle_deg": c.mean_angle_deg,
        "ev": c.ev,
        "ev_rel": c.ev_rel,
        "mean_dist": c.mean_dist,
        "hausdorff": c.hausdorff,
        "volume_change_percent": c.volume_change.map(|v| 100.0 * v),
        "tangential_rms": c.tangential_rms,
        "flipped_faces": c.flipped_faces,
        "degenerate_faces": c.degenerate_faces,
    })
}
