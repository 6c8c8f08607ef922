//! `meshfilter demo`: the main job on a built-in example, no input needed.

use crate::args::DemoArgs;
use crate::ui::{save, save_png, Ui};
use anyhow::{Context, Result};
use glam::DVec3;
use meshfilter::constraints::{BoundaryMode, Constraints};
use meshfilter::denoise::{denoise, DenoiseOptions};
use meshfilter::filter::{Filter, TAUBIN_LAMBDA, TAUBIN_MU};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::metrics::compare;
use meshfilter::noise::{add_noise, NoiseDirection};
use meshfilter::smooth::{filtered, LoopOptions};
use meshfilter::{shapes, Mesh, Topology};
use meshfilter_render::{error_colors, render, with_color_bar, Panel, RenderOptions, View};

fn isotropic(mesh: &Mesh, topology: &Topology, filter: &Filter) -> Result<Vec<DVec3>> {
    let c = Constraints::none().with_boundary(BoundaryMode::Fixed);
    let mut op = IsotropicLaplacian::new(mesh, topology, EdgeCost::Uniform, &c)?;
    Ok(filtered(
        &mut op,
        mesh.positions(),
        filter,
        LoopOptions::default(),
        &mut |_| {},
    )?)
}

pub fn run(ui: &Ui, a: DemoArgs) -> Result<()> {
    if !(64..=2048).contains(&a.panel_size) {
        return Err(crate::ui::usage("--panel-size must be between 64 and 2048"));
    }
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("{}: cannot create the folder", a.output.display()))?;
    let clean = shapes::bumpy_patch(64);
    let topology = Topology::new(&clean);
    // Noise on the interior only: the boundary is fixed and clean (Fig. 1).
    let mut x = add_noise(&clean, &topology, 0.35, NoiseDirection::Normal, None, 1)?;
    for (v, &b) in topology.boundary_vertices().iter().enumerate() {
        if b {
            x[v] = clean.positions()[v];
        }
    }
    let noisy = clean.with_positions(x)?;
    let steps = 10;
    let laplacian = noisy.with_positions(isotropic(
        &noisy,
        &topology,
        &Filter::laplacian(TAUBIN_LAMBDA, steps)?,
    )?)?;
    let taubin = noisy.with_positions(isotropic(
        &noisy,
        &topology,
        &Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, steps)?,
    )?)?;
    let mut options = DenoiseOptions::fig1(&topology);
    options.normal_filter = Filter::laplacian(0.5, 10)?;
    let paper =
        noisy.with_positions(denoise(&noisy, &topology, &options, &mut |_, _| {})?.positions)?;
    let v0 = meshfilter::geometry::volume_under_terrain(&clean, &topology);
    let results = [
        ("noisy", &noisy),
        ("laplacian", &laplacian),
        ("taubin", &taubin),
        ("paper", &paper),
    ];
    let mut json = serde_json::Map::new();
    if !ui.quiet {
        println!("demo: bumpy patch, {} vertices, {} faces, boundary fixed; noise 0.35 mean edge lengths along the normals", clean.vertex_count(), clean.face_count());
        println!(
            "{:<10} {:>15} {:>12} {:>14} {:>16}",
            "method", "normal error °", "E_v", "volume change", "tangential drift"
        );
    }
    let write_options = meshfilter_io::WriteOptions::default();
    save(&a.output.join("clean.obj"), &clean, &write_options)?;
    for (name, mesh) in results {
        let c = compare(mesh, &clean)?;
        let dv = meshfilter::geometry::volume_under_terrain(mesh, &topology) / v0 - 1.0;
        if !ui.quiet {
            println!(
                "{name:<10} {:>15.3} {:>12.4e} {:>13.2}% {:>16.4e}",
                c.mean_angle_deg,
                c.ev,
                100.0 * dv,
                c.tangential_rms
            );
        }
        json.insert(
            name.into(),
            serde_json::json!({
                "mean_angle_deg": c.mean_angle_deg,
                "ev": c.ev,
                "volume_change": dv,
                "tangential_rms": c.tangential_rms,
            }),
        );
        save(&a.output.join(format!("{name}.obj")), mesh, &write_options)?;
    }
    let panels: Vec<Panel> = [
        ("noisy", &noisy),
        ("Laplacian", &laplacian),
        ("Taubin", &taubin),
        ("paper", &paper),
    ]
    .into_iter()
    .map(|(title, mesh)| {
        let mut p = Panel::new(mesh, title);
        p.face_colors = Some(error_colors(mesh, &clean, 30.0));
        p
    })
    .collect();
    let mut render_options = RenderOptions::default();
    render_options.panel_width = a.panel_size;
    render_options.panel_height = a.panel_size;
    render_options.view = View {
        azimuth: 30.0,
        elevation: 30.0,
    };
    render_options.edges = false;
    render_options.shared_framing = true;
    let image = with_color_bar(&render(&panels, &render_options), "0°", "30° normal error");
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
