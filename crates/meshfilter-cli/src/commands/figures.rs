//! `meshfilter demo --figure N`: the paper's figures 1, 2, 10 and 11, each
//! one command, on built-in deterministic meshes: a PNG of the panels (one
//! row, shared framing, titled with what each shows) and a JSON file with
//! the parameters and the metrics of every panel.
//!
//! Every panel's mesh is written too (`figureN-a.ply`, …), so that the CLI
//! commands the README gives for a figure can be checked against it.
//!
//! * Fig. 1: smoothing without tangential drift — (A) a noisy bumpy patch
//!   with irregular edge lengths, (B) its face normals after 4 isotropic
//!   Laplacian steps on the sphere (λ = 0.5, boundary faces fixed), shown
//!   as the error of those normals, (C) after 10 anisotropic vertex steps
//!   (λ = 0.5, boundary vertices fixed).
//! * Fig. 2: Laplacian vs Taubin smoothing — a noisy torus, 10 Laplacian
//!   steps (λ = 0.6307) and 10 Taubin steps (λ = 0.6307, μ = −0.6732): the
//!   same work, shrinkage against none.
//! * Fig. 10: pre-smoothing of boundary curves — a patch whose boundary is
//!   noisy too, the algorithm with boundary vertices and faces fixed, and
//!   the same after 2 Laplacian or 2 Taubin steps along the boundary.
//! * Fig. 11: design by subdivision — (A) a coarse triangle mesh (a cube),
//!   (B) two levels of linear quadrisection, (C) 10 Taubin steps on the face
//!   normals + 10 anisotropic vertex steps, (D) the same with 10 isotropic
//!   Laplacian steps on the normals.

use super::shared::taubin_pair;
use crate::ui::{save_png, Ui};
use anyhow::{Context, Result};
use glam::DVec3;
use meshfilter::denoise::{denoise, BoundaryPresmoothing, DenoiseOptions};
use meshfilter::filter::request::{FilterKind, FilterRequest};
use meshfilter::filter::smooth::{filtered, LoopOptions};
use meshfilter::filter::Filter;
use meshfilter::laplacian::constraints::{BoundaryMode, Constraints};
use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
use meshfilter::measure::metrics::compare;
use meshfilter::measure::noise::{add_noise, NoiseDirection};
use meshfilter::mesh::geometry::{face_normals, mean_edge_length, signed_volume};
use meshfilter::{shapes, Mesh, Topology};
use meshfilter_render::{
    error_color, error_colors, render, with_color_bar, Panel, RenderOptions, View,
};
use serde_json::{json, Value};
use std::path::Path;

/// The figures `--figure` accepts.
pub const FIGURES: [u32; 4] = [1, 2, 10, 11];

/// One panel: its mesh, title, face colours and metrics.
struct Shown {
    mesh: Mesh,
    /// The panel's name in the JSON file ("A noisy").
    key: String,
    /// Its title in the picture (the name and a number).
    title: String,
    colors: Option<Vec<[u8; 3]>>,
    metrics: Value,
}

/// Writes `figureN.png` and `figureN.json` into `dir`.
pub fn run(ui: &Ui, figure: u32, dir: &Path, panel_size: usize) -> Result<()> {
    let (caption, parameters, panels, colour_bar, edges) = match figure {
        1 => figure_1()?,
        2 => figure_2()?,
        10 => figure_10()?,
        11 => figure_11()?,
        n => {
            return Err(crate::ui::usage(format!(
                "--figure {n}: the figures are {FIGURES:?}"
            )))
        }
    };
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    let mut options = RenderOptions::default();
    options.panel_width = panel_size;
    options.panel_height = panel_size;
    options.view = View {
        azimuth: 30.0,
        elevation: 30.0,
    };
    options.edges = edges;
    options.shared_framing = true;
    let shown: Vec<Panel> = panels
        .iter()
        .map(|s| {
            let mut p = Panel::new(&s.mesh, s.title.clone());
            p.face_colors = s.colors.clone();
            p
        })
        .collect();
    let mut image = render(&shown, &options);
    if let Some((low, high)) = colour_bar {
        image = with_color_bar(&image, low, high);
    }
    let png = dir.join(format!("figure{figure}.png"));
    save_png(&png, &image)?;
    // Each panel's mesh, to start from or compare with (binary PLY: exact).
    let binary = meshfilter_io::WriteOptions::default();
    let mut meshes = Vec::new();
    for s in &panels {
        let letter = s.key.chars().next().unwrap_or('x').to_ascii_lowercase();
        let path = dir.join(format!("figure{figure}-{letter}.ply"));
        crate::ui::save(&path, &s.mesh, &binary)?;
        meshes.push(
            path.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
    }
    let mut metrics = serde_json::Map::new();
    for s in &panels {
        metrics.insert(s.key.clone(), s.metrics.clone());
    }
    let report = json!({ "figure": figure, "caption": caption, "parameters": parameters, "panels": metrics });
    let path = dir.join(format!("figure{figure}.json"));
    meshfilter_io::write_atomic(&path, serde_json::to_string_pretty(&report)?.as_bytes())?;
    if !ui.quiet {
        println!("Fig. {figure}: {caption}");
        for s in &panels {
            println!("  {:<22} {}", s.key, s.metrics);
        }
        println!(
            "wrote {}, {} and {} in {}",
            png.file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default(),
            path.file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default(),
            meshes.join(", "),
            dir.display()
        );
    }
    Ok(())
}

type Figure = (
    &'static str,
    Value,
    Vec<Shown>,
    Option<(&'static str, &'static str)>,
    bool,
);

/// A noisy copy of `clean` (noise along the normals, in mean edge lengths).
fn noisy(clean: &Mesh, topology: &Topology, sigma: f64, seed: u64) -> Result<Mesh> {
    Ok(clean.with_positions(add_noise(
        clean,
        topology,
        sigma,
        NoiseDirection::Normal,
        None,
        seed,
    )?)?)
}

/// Metrics against the clean mesh: normal error, E_v, tangential drift,
/// all from `compare`.
fn against(mesh: &Mesh, clean: &Mesh) -> Result<Value> {
    let c = compare(mesh, clean)?;
    Ok(
        json!({ "mean_angle_deg": c.mean_angle_deg, "ev_rel": c.ev_rel,
               "tangential_rms": c.tangential_rms,
               "volume_change_percent": c.volume_change.map(|v| 100.0 * v) }),
    )
}

fn shown_against(mesh: Mesh, clean: &Mesh, title: &str) -> Result<Shown> {
    let metrics = against(&mesh, clean)?;
    let colors = Some(error_colors(&mesh, clean, 30.0));
    let angle = metrics["mean_angle_deg"].as_f64().unwrap_or(0.0);
    Ok(Shown {
        key: title.into(),
        title: format!("{title} {angle:.1} deg"),
        colors,
        metrics,
        mesh,
    })
}

/// The paper's Fig. 1 input, shared with `demo`: a 64 × 64 bumpy patch
/// (clean, its topology) and a copy with noise of 0.35 mean edge lengths
/// along the normals on the interior (seed 1), the boundary clean.
pub(super) fn noisy_patch() -> Result<(Mesh, Topology, Mesh)> {
    let clean = shapes::bumpy_patch(64);
    let topology = Topology::new(&clean);
    let mut x = add_noise(&clean, &topology, 0.35, NoiseDirection::Normal, None, 1)?;
    for (v, &b) in topology.boundary_vertices().iter().enumerate() {
        if b {
            x[v] = clean.positions()[v];
        }
    }
    let noisy = clean.with_positions(x)?;
    Ok((clean, topology, noisy))
}

fn figure_1() -> Result<Figure> {
    let (clean, topology, noisy) = noisy_patch()?;
    let options = DenoiseOptions::fig1(&topology);
    let out = denoise(&noisy, &topology, &options, &mut |_, _| {})?;
    // (B): the filtered normals, shown as their angle to the clean ones.
    let truth = face_normals(&clean);
    let angles: Vec<f64> = out
        .normals
        .iter()
        .zip(&truth)
        .map(|(n, t)| n.dot(*t).clamp(-1.0, 1.0).acos().to_degrees())
        .collect();
    let mean = angles.iter().sum::<f64>() / angles.len() as f64;
    let b = Shown {
        key: "B normals".into(),
        mesh: noisy.clone(),
        title: format!("B normals {mean:.1} deg"),
        colors: Some(angles.iter().map(|a| error_color(a / 30.0)).collect()),
        metrics: json!({ "mean_angle_deg": mean }),
    };
    let panels = vec![
        shown_against(noisy, &clean, "A noisy")?,
        b,
        shown_against(clean.with_positions(out.positions)?, &clean, "C result")?,
    ];
    let parameters = json!({
        "mesh": { "shape": "bumpy_patch", "resolution": 64, "boundary": "fixed" },
        "noise": { "sigma_mean_edge_lengths": 0.35, "direction": "normal", "seed": 1 },
        "normal_filter": { "filter": "laplacian", "lambda": 0.5, "steps": 4, "boundary_faces": "fixed" },
        "vertex_filter": { "filter": "laplacian", "lambda": 0.5, "steps": 10, "boundary_vertices": "fixed" },
    });
    Ok((
        "smoothing without tangential drift: (A) noisy mesh with irregular edge lengths, (B) face normals after 4 isotropic Laplacian steps on the sphere, (C) after 10 anisotropic vertex steps",
        parameters,
        panels,
        Some(("0 deg", "30 deg normal error")),
        false,
    ))
}

/// `mesh` after `filter` with the uniform isotropic Laplacian, boundary
/// fixed (shared with `demo`).
pub(super) fn isotropic(mesh: &Mesh, topology: &Topology, filter: &Filter) -> Result<Mesh> {
    let c = Constraints::none().with_boundary(BoundaryMode::Fixed);
    let mut op = IsotropicLaplacian::new(mesh, topology, EdgeCost::Uniform, &c)?;
    let x = filtered(
        &mut op,
        mesh.positions(),
        filter,
        LoopOptions::default(),
        &mut |_| {},
    )?;
    Ok(mesh.with_positions(x)?)
}

fn figure_2() -> Result<Figure> {
    let clean = shapes::torus(64, 32);
    let topology = Topology::new(&clean);
    let noisy = noisy(&clean, &topology, 0.35, 2)?;
    let laplacian = isotropic(
        &noisy,
        &topology,
        &FilterRequest::steps_of(FilterKind::Laplacian, 10).resolve()?,
    )?;
    let taubin = isotropic(
        &noisy,
        &topology,
        &FilterRequest::steps_of(FilterKind::Taubin, 10).resolve()?,
    )?;
    let v0 = signed_volume(&clean, clean.positions());
    let mut panels = Vec::new();
    for (mesh, title) in [
        (noisy, "A noisy"),
        (laplacian, "B Laplacian"),
        (taubin, "C Taubin"),
    ] {
        let dv = 100.0 * (signed_volume(&mesh, mesh.positions()) / v0 - 1.0);
        let mut s = shown_against(mesh, &clean, title)?;
        s.title = format!("{title} {dv:+.1}% vol");
        s.metrics["volume_change_percent"] = json!(dv);
        panels.push(s);
    }
    let parameters = json!({
        "mesh": { "shape": "torus", "major": 64, "minor": 32 },
        "noise": { "sigma_mean_edge_lengths": 0.35, "direction": "normal", "seed": 2 },
        "laplacian": { "lambda": taubin_pair().0, "steps": 10, "weights": "uniform" },
        "taubin": { "lambda": taubin_pair().0, "mu": taubin_pair().1, "steps": 10, "weights": "uniform" },
    });
    Ok((
        "Laplacian vs Taubin smoothing: (A) noisy mesh, (B) 10 Laplacian steps (lambda 0.6307): it shrinks, (C) 10 Taubin steps (lambda 0.6307, mu -0.6732): it does not",
        parameters,
        panels,
        Some(("0 deg", "30 deg normal error")),
        false,
    ))
}

fn figure_10() -> Result<Figure> {
    let clean = shapes::bumpy_patch(48);
    let topology = Topology::new(&clean);
    // Noise everywhere, the boundary curve included.
    let noisy = noisy(&clean, &topology, 0.35, 3)?;
    let boundary = topology.boundary_vertices();
    let edge = mean_edge_length(&topology, clean.positions());
    let boundary_error = |m: &Mesh| -> f64 {
        let (sum, count) = m
            .positions()
            .iter()
            .zip(clean.positions())
            .zip(boundary)
            .filter(|(_, &b)| b)
            .fold((0.0, 0), |(s, c), ((p, q), _)| {
                (s + (*p - *q).length(), c + 1)
            });
        sum / count.max(1) as f64 / edge
    };
    let run =
        |presmoothing: Option<Filter>| -> Result<Mesh> {
            let mut options = DenoiseOptions::fig1(&topology);
            options.normal_filter = Filter::laplacian(0.5, 10)?;
            options.boundary_presmoothing = presmoothing.map(BoundaryPresmoothing::new);
            Ok(noisy
                .with_positions(denoise(&noisy, &topology, &options, &mut |_, _| {})?.positions)?)
        };
    let cases = [
        (noisy.clone(), "A noisy"),
        (run(None)?, "B fixed"),
        (run(Some(Filter::laplacian(0.5, 2)?))?, "C 2 Lapl."),
        (
            run(Some(
                FilterRequest::steps_of(FilterKind::Taubin, 2).resolve()?,
            ))?,
            "D 2 Taubin",
        ),
    ];
    let mut panels = Vec::new();
    for (mesh, title) in cases {
        let b = boundary_error(&mesh);
        let mut s = shown_against(mesh, &clean, title)?;
        s.metrics["boundary_error_mean_edge_lengths"] = json!(b);
        s.title = format!("{title} bd {b:.2}");
        panels.push(s);
    }
    let parameters = json!({
        "mesh": { "shape": "bumpy_patch", "resolution": 48 },
        "noise": { "sigma_mean_edge_lengths": 0.35, "direction": "normal", "seed": 3, "boundary": "noisy" },
        "denoise": { "normal_filter": "laplacian", "normal_lambda": 0.5, "normal_steps": 10,
                     "vertex_filter": "laplacian", "vertex_lambda": 0.5, "vertex_steps": 10,
                     "boundary": "fixed vertices and faces" },
        "presmoothing": { "C": { "filter": "laplacian", "lambda": 0.5, "steps": 2 },
                          "D": { "filter": "taubin", "lambda": taubin_pair().0, "mu": taubin_pair().1, "steps": 2 } },
    });
    Ok((
        "pre-smoothing of boundary curves: (A) noisy mesh with a noisy boundary, (B) the algorithm with boundary vertices and faces fixed, (C) after 2 Laplacian steps along the boundary, (D) after 2 Taubin steps; 'bd' is the boundary's mean distance to the clean one, in mean edge lengths",
        parameters,
        panels,
        Some(("0 deg", "30 deg normal error")),
        false,
    ))
}

/// The cube's six quads split into two triangles each.
fn triangulated_cube() -> Result<Mesh> {
    let cube = shapes::cube();
    let mut faces = Vec::new();
    for f in cube.faces() {
        faces.push([f[0], f[1], f[2]]);
        faces.push([f[0], f[2], f[3]]);
    }
    Ok(Mesh::from_faces(cube.positions().to_vec(), &faces)?)
}

fn figure_11() -> Result<Figure> {
    let coarse = triangulated_cube()?;
    let fine = meshfilter::design::subdivide::subdivide(&coarse, 2)?.mesh;
    let topology = Topology::new(&fine);
    let smooth = |normal_filter: Filter| -> Result<Mesh> {
        let options = DenoiseOptions::new(normal_filter, Filter::laplacian(0.5, 10)?);
        Ok(fine.with_positions(denoise(&fine, &topology, &options, &mut |_, _| {})?.positions)?)
    };
    let taubin = smooth(FilterRequest::steps_of(FilterKind::Taubin, 10).resolve()?)?;
    let laplacian = smooth(Filter::laplacian(0.5, 10)?)?;
    let v0 = signed_volume(&fine, fine.positions());
    let normals0 = face_normals(&fine);
    let describe = |mesh: &Mesh| -> Value {
        let n = face_normals(mesh);
        let turned = if n.len() == normals0.len() {
            n.iter()
                .zip(&normals0)
                .map(|(a, b)| a.dot(*b).clamp(-1.0, 1.0).acos().to_degrees())
                .sum::<f64>()
                / n.len() as f64
        } else {
            0.0
        };
        let centre = mesh.positions().iter().sum::<DVec3>() / mesh.vertex_count() as f64;
        let radii: Vec<f64> = mesh
            .positions()
            .iter()
            .map(|p| (*p - centre).length())
            .collect();
        let (lo, hi) = radii
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
        json!({ "vertices": mesh.vertex_count(), "faces": mesh.face_count(),
                "volume_change_percent_from_B": 100.0 * (signed_volume(mesh, mesh.positions()) / v0 - 1.0),
                "mean_normal_turn_from_B_deg": turned, "roundness_min_over_max_radius": lo / hi })
    };
    let panels = vec![
        Shown {
            metrics: describe(&coarse),
            mesh: coarse,
            key: "A coarse".into(),
            title: "A coarse".into(),
            colors: None,
        },
        Shown {
            metrics: describe(&fine),
            mesh: fine.clone(),
            key: "B 2 quadrisections".into(),
            title: "B 2 quadrisections".into(),
            colors: None,
        },
        Shown {
            metrics: describe(&taubin),
            mesh: taubin,
            key: "C Taubin normals".into(),
            title: "C Taubin normals".into(),
            colors: None,
        },
        Shown {
            metrics: describe(&laplacian),
            mesh: laplacian,
            key: "D Laplacian normals".into(),
            title: "D Laplacian normals".into(),
            colors: None,
        },
    ];
    let parameters = json!({
        "mesh": { "shape": "cube, each quad split in two triangles", "subdivision": "linear quadrisection", "levels": 2 },
        "C": { "normal_filter": "taubin", "lambda": taubin_pair().0, "mu": taubin_pair().1, "steps": 10,
               "vertex_filter": "laplacian (anisotropic)", "vertex_lambda": 0.5, "vertex_steps": 10 },
        "D": { "normal_filter": "laplacian", "lambda": 0.5, "steps": 10,
               "vertex_filter": "laplacian (anisotropic)", "vertex_lambda": 0.5, "vertex_steps": 10 },
    });
    Ok((
        "design by subdivision: (A) coarse triangle mesh, (B) two levels of linear quadrisection, (C) 10 Taubin steps on the face normals + 10 anisotropic vertex steps, (D) the same with 10 isotropic Laplacian steps on the normals",
        parameters,
        panels,
        None,
        true,
    ))
}
