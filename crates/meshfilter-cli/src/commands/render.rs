//! `meshfilter render`: meshes side by side in a PNG.

use super::shared::{read_fixed_vertices, read_index_file};
use crate::args::{ColorByArg, FrameArg, RenderArgs, ViewArg};
use crate::ui::{load, protect_inputs, require_extension, save_png, usage, Ui};
use anyhow::Result;
use meshfilter::laplacian::creases::creases_by_angle;
use meshfilter::{Mesh, Topology};
use meshfilter_render::{error_colors, render, with_color_bar, Panel, RenderOptions, View};
use std::path::Path;

/// Parses `WIDTHxHEIGHT`.
pub(crate) fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        usage(format!(
            "--size must be WIDTHxHEIGHT with each between 32 and 8192, got {s:?}"
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (usize, usize) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(32..=8192).contains(&w) || !(32..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn run(ui: &Ui, a: RenderArgs) -> Result<()> {
    let (w, h) = parse_size(&a.size)?;
    let view = match (a.azimuth, a.elevation) {
        (None, None) => match a.view {
            ViewArg::Front => View::FRONT,
            ViewArg::Side => View::SIDE,
            ViewArg::Top => View::TOP,
            ViewArg::Iso => View::ISO,
        },
        (az, el) => View {
            azimuth: az.unwrap_or(0.0),
            elevation: el.unwrap_or(0.0),
        },
    };
    if !(view.azimuth.is_finite() && view.elevation.is_finite()) {
        return Err(usage("--azimuth and --elevation must be finite"));
    }
    if a.color_by == ColorByArg::Error && a.truth.is_none() {
        return Err(usage("--color-by error needs --truth FILE"));
    }
    if !(a.error_max > 0.0 && a.error_max.is_finite()) {
        return Err(usage("--error-max must be positive"));
    }
    if let Some(t) = &a.titles {
        if t.len() != a.inputs.len() {
            return Err(usage(format!(
                "{} titles for {} meshes",
                t.len(),
                a.inputs.len()
            )));
        }
    }
    require_extension(&a.output, "png", "the image is written as PNG")?;
    let inputs: Vec<&Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    protect_inputs(&a.output, &inputs, a.force)?;
    let meshes: Vec<Mesh> = a
        .inputs
        .iter()
        .map(|p| {
            let mesh = load(ui, p, None)?.mesh;
            super::job::require_faces(p, &mesh)?;
            Ok(mesh)
        })
        .collect::<Result<_>>()?;
    let truth = match &a.truth {
        Some(t) => Some(load(ui, t, None)?.mesh),
        None => None,
    };
    let mut panels = Vec::new();
    for (k, mesh) in meshes.iter().enumerate() {
        let title = match &a.titles {
            Some(t) => t[k].clone(),
            None => a.inputs[k]
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        let mut panel = Panel::new(mesh, title);
        let topology = Topology::new(mesh);
        if a.color_by == ColorByArg::Error {
            let truth = truth.as_ref().expect("checked");
            if truth.face_count() != mesh.face_count() {
                anyhow::bail!(
                    "{}: {} faces, but the truth has {}",
                    a.inputs[k].display(),
                    mesh.face_count(),
                    truth.face_count()
                );
            }
            panel.face_colors = Some(error_colors(mesh, truth, a.error_max));
        }
        match a.fix_faces.as_deref() {
            None => {}
            Some("boundary") => {
                let colors = panel
                    .face_colors
                    .get_or_insert_with(|| vec![[196, 200, 214]; mesh.face_count()]);
                for (f, &b) in topology.boundary_faces().iter().enumerate() {
                    if b {
                        colors[f] = [70, 110, 230];
                    }
                }
            }
            Some(file) => {
                let ids = read_index_file(Path::new(file), 1, mesh.face_count(), "face")?;
                let colors = panel
                    .face_colors
                    .get_or_insert_with(|| vec![[196, 200, 214]; mesh.face_count()]);
                for f in ids {
                    colors[f[0]] = [70, 110, 230];
                }
            }
        }
        if let Some(path) = &a.fix {
            for v in read_fixed_vertices(path, mesh)? {
                panel.marked_vertices.push((v, [220, 30, 30]));
            }
        }
        if let Some(angle) = a.crease_angle {
            let creases =
                creases_by_angle(mesh, &topology, angle).map_err(|e| usage(e.to_string()))?;
            for (e, &c) in creases.iter().enumerate() {
                if c {
                    panel
                        .highlighted_edges
                        .push((topology.edges()[e], [240, 140, 20]));
                }
            }
        }
        panels.push(panel);
    }
    let shared_framing = match a.frame {
        FrameArg::Shared => true,
        FrameArg::Each => false,
        FrameArg::Auto => meshes
            .windows(2)
            .all(|m| m[0].vertex_count() == m[1].vertex_count()),
    };
    let mut options = RenderOptions::default();
    options.panel_width = w;
    options.panel_height = h;
    options.view = view;
    options.edges = a.edges;
    options.shared_framing = shared_framing;
    let mut image = render(&panels, &options);
    if a.color_by == ColorByArg::Error {
        image = with_color_bar(&image, "0°", &format!("{}° normal error", a.error_max));
    }
    save_png(&a.output, &image)?;
    Ok(())
}
