//! `meshfilter demo`: the main job on a built-in example, no input needed.
//!
//! The picture shows what the paper shows, one row per quantity, each
//! panel titled with its number: the normal error (how smooth), the
//! displacement along the clean surface's normal (blue where the surface
//! sank: Laplacian shrinkage) and the displacement tangent to it (drift:
//! Taubin slides vertices along the surface, the paper's algorithm moves
//! them along the filtered normals only).

use super::shared::taubin_pair;
use crate::args::DemoArgs;
use crate::ui::{save, save_png, Ui};
use anyhow::{Context, Result};
use meshfilter::denoise::{denoise, DenoiseOptions};
use meshfilter::filter::request::{FilterKind, FilterRequest};
use meshfilter::filter::Filter;
use meshfilter::measure::metrics::compare;
use meshfilter::Mesh;
use meshfilter_render::{
    diverging_color, error_color, error_colors, render, stack, with_color_bar, with_color_bar_of,
    Panel, RenderOptions, View,
};

pub fn run(ui: &Ui, a: DemoArgs) -> Result<()> {
    if !(64..=2048).contains(&a.panel_size) {
        return Err(crate::ui::usage("--panel-size must be between 64 and 2048"));
    }
    if let Some(n) = a.figure {
        return super::figures::run(ui, n, &a.output, a.panel_size);
    }
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("{}: cannot create the folder", a.output.display()))?;
    // Noise on the interior only: the boundary is fixed and clean (Fig. 1).
    let (clean, topology, noisy) = super::figures::noisy_patch()?;
    let steps = 10;
    let isotropic = super::figures::isotropic;
    let laplacian = isotropic(
        &noisy,
        &topology,
        &FilterRequest::steps_of(FilterKind::Laplacian, steps).resolve()?,
    )?;
    let taubin = isotropic(
        &noisy,
        &topology,
        &FilterRequest::steps_of(FilterKind::Taubin, steps).resolve()?,
    )?;
    let mut options = DenoiseOptions::fig1(&topology);
    options.normal_filter = Filter::laplacian(0.5, 10)?;
    let paper =
        noisy.with_positions(denoise(&noisy, &topology, &options, &mut |_, _| {})?.positions)?;
    let v0 = meshfilter::mesh::geometry::volume_under_terrain(&clean, &topology);
    let mut json = serde_json::Map::new();
    json.insert(
        "parameters".into(),
        serde_json::json!({
            "mesh": { "shape": "bumpy_patch", "resolution": 64, "vertices": clean.vertex_count(),
                      "faces": clean.face_count(), "boundary": "fixed" },
            "noise": { "sigma_mean_edge_lengths": 0.35, "direction": "normal", "seed": 1,
                       "boundary_vertices": "clean" },
            "laplacian": { "lambda": taubin_pair().0, "steps": steps, "weights": "uniform" },
            "taubin": { "lambda": taubin_pair().0, "mu": taubin_pair().1, "steps": steps, "weights": "uniform" },
            "paper": { "normal_filter": "laplacian", "normal_lambda": 0.5, "normal_steps": 10,
                       "vertex_filter": "laplacian", "vertex_lambda": 0.5, "vertex_steps": 10,
                       "boundary": "fixed" },
        }),
    );
    if !ui.quiet {
        println!("demo: bumpy patch, {} vertices, {} faces, boundary fixed; noise 0.35 mean edge lengths along the normals", clean.vertex_count(), clean.face_count());
        println!(
            "{:<10} {:>15} {:>12} {:>14} {:>16}",
            "method", "normal error °", "E_v (edges)", "volume change", "drift (edges)"
        );
    }
    let write_options = meshfilter_io::WriteOptions::default();
    save(&a.output.join("clean.obj"), &clean, &write_options)?;
    // Displacements from the clean surface: along its vertex normals, and
    // tangent to it, in mean edge lengths.
    let normals = meshfilter::mesh::geometry::vertex_normals(
        &topology,
        &meshfilter::mesh::geometry::face_normals(&clean),
    );
    let edge = meshfilter::mesh::geometry::mean_edge_length(&topology, clean.positions());
    let split = |mesh: &Mesh| -> (Vec<f64>, Vec<f64>) {
        mesh.positions()
            .iter()
            .zip(clean.positions())
            .zip(&normals)
            .map(|((x, t), n)| {
                let d = *x - *t;
                let along = d.dot(*n);
                (along / edge, (d - along * *n).length() / edge)
            })
            .unzip()
    };
    let per_face = |values: &[f64]| -> Vec<f64> {
        clean
            .faces()
            .map(|f| f.iter().map(|&v| values[v as usize]).sum::<f64>() / f.len() as f64)
            .collect()
    };
    let mut rows: [Vec<Panel>; 3] = Default::default();
    for (name, title, mesh) in [
        ("noisy", "noisy", &noisy),
        ("laplacian", "Laplacian", &laplacian),
        ("taubin", "Taubin", &taubin),
        ("paper", "paper", &paper),
    ] {
        let c = compare(mesh, &clean)?;
        let dv =
            100.0 * (meshfilter::mesh::geometry::volume_under_terrain(mesh, &topology) / v0 - 1.0);
        if !ui.quiet {
            // Distances in mean edge lengths, as in the picture.
            println!(
                "{name:<10} {:>15.3} {:>12.4} {:>13.2}% {:>16.4}",
                c.mean_angle_deg,
                c.ev_rel,
                dv,
                c.tangential_rms / edge
            );
        }
        json.insert(
            name.into(),
            serde_json::json!({
                "mean_angle_deg": c.mean_angle_deg,
                "ev": c.ev,
                "ev_rel": c.ev_rel,
                "mean_dist": c.mean_dist,
                "hausdorff": c.hausdorff,
                "volume_change_percent": dv,
                "tangential_rms": c.tangential_rms,
            }),
        );
        save(&a.output.join(format!("{name}.obj")), mesh, &write_options)?;
        let (along, tangent) = split(mesh);
        let mut p = Panel::new(mesh, format!("{title} {:.1} deg", c.mean_angle_deg));
        p.face_colors = Some(error_colors(mesh, &clean, 30.0));
        rows[0].push(p);
        let mut p = Panel::new(mesh, format!("{title} {dv:+.2}% vol"));
        p.face_colors = Some(
            per_face(&along)
                .iter()
                .map(|&s| diverging_color(s / 0.3))
                .collect(),
        );
        rows[1].push(p);
        let drift = c.tangential_rms / edge;
        let mut p = Panel::new(mesh, format!("{title} drift {drift:.3}"));
        p.face_colors = Some(
            per_face(&tangent)
                .iter()
                .map(|&t| error_color(t / 0.3))
                .collect(),
        );
        rows[2].push(p);
    }
    let mut render_options = RenderOptions::default();
    render_options.panel_width = a.panel_size;
    render_options.panel_height = a.panel_size;
    render_options.view = View {
        azimuth: 30.0,
        elevation: 30.0,
    };
    render_options.edges = false;
    render_options.shared_framing = true;
    let image = stack(&[
        with_color_bar(
            &render(&rows[0], &render_options),
            "0 deg",
            "30 deg normal error",
        ),
        with_color_bar_of(
            &render(&rows[1], &render_options),
            "-0.3 sank",
            "+0.3 rose (along the normal, edge lengths)",
            |t| diverging_color(2.0 * t - 1.0),
        ),
        with_color_bar_of(
            &render(&rows[2], &render_options),
            "0",
            "0.3 drift (tangent, edge lengths)",
            error_color,
        ),
    ]);
    save_png(&a.output.join("demo.png"), &image)?;
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(json))?;
    meshfilter_io::write_atomic(&a.output.join("metrics.json"), text.as_bytes())?;
    if !ui.quiet {
        println!(
            "wrote {}/{{clean,noisy,laplacian,taubin,paper}}.obj, demo.png, metrics.json",
            a.output.display()
        );
    }
    Ok(())
}
