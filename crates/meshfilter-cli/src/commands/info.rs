//! `meshfilter info`: counts, topology classes and geometry of a mesh.

use crate::args::InfoArgs;
use crate::ui::{load, parse_format, Timings, Ui};
use anyhow::Result;
use meshfilter::measure::noise_level::NoiseLevel;
use meshfilter::{mesh::geometry, Topology};
use serde_json::json;
use std::collections::BTreeMap;
use std::io::Write;

pub fn run(ui: &Ui, a: InfoArgs) -> Result<()> {
    let mut t = Timings::new(ui);
    let file = load(ui, &a.mesh, parse_format(a.input.input_format.as_deref())?)?;
    t.mark("load");
    let mesh = &file.mesh;
    let topo = Topology::new(mesh);
    t.mark("topology");
    let (boundary, regular, singular) = topo.edge_kind_counts();
    let normals = geometry::face_normals(mesh);
    let degenerate = normals
        .iter()
        .filter(|n| **n == meshfilter::glam::DVec3::ZERO)
        .count();
    let folded = meshfilter::measure::metrics::folded_faces(&topo, &normals);
    let mut degrees: BTreeMap<usize, usize> = BTreeMap::new();
    for f in mesh.faces() {
        *degrees.entry(f.len()).or_default() += 1;
    }
    let mean_edge = geometry::mean_edge_length(&topo, mesh.positions());
    let bbox = mesh.bounding_box();
    let isolated = mesh.vertex_count() - topo.referenced_vertex_count();
    t.mark("geometry");
    let noise = meshfilter::measure::noise_level::estimate_noise(mesh, &topo);
    t.mark("noise estimate");
    let value = json!({
        "file": a.mesh.display().to_string(),
        "format": file.format.extension(),
        "vertices": mesh.vertex_count(),
        "faces": mesh.face_count(),
        "edges": topo.edges().len(),
        "boundary_edges": boundary,
        "regular_edges": regular,
        "singular_edges": singular,
        "boundary_loops": topo.boundary_loops().node_count(),
        "components": topo.component_count(),
        "euler_characteristic": topo.euler_characteristic(),
        "isolated_vertices": isolated,
        "non_manifold_vertices": topo.non_manifold_vertices().len(),
        "inconsistent_edges": topo.inconsistently_oriented_edges().len(),
        "degenerate_faces": degenerate,
        "folded_faces": folded,
        "face_degrees": degrees.iter().map(|(k, v)| (k.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "bounding_box": bbox.map(|(lo, hi)| json!({"min": lo.to_array(), "max": hi.to_array()})),
        "bounding_box_diagonal": mesh.bounding_box_diagonal(),
        "mean_edge_length": mean_edge,
        "closed": topo.is_closed(),
        "noise": noise,
    });
    let mut out = std::io::stdout().lock();
    let text = if a.json {
        format!("{}\n", serde_json::to_string_pretty(&value)?)
    } else {
        let degrees: Vec<String> = degrees
            .iter()
            .map(|(k, v)| format!("{k}-gons: {v}"))
            .collect();
        let bbox = bbox.map_or("empty".to_string(), |(lo, hi)| {
            let [a, b, c, d, e, f] = [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z].map(quantity);
            format!("[{a}, {b}, {c}] .. [{d}, {e}, {f}]")
        });
        format!(
            "file                   {}\nvertices               {}\nfaces                  {}\nedges                  {}\n  boundary             {}\n  regular              {}\n  singular             {}\nboundary loops         {}\ncomponents             {}\nEuler characteristic   {}\nisolated vertices      {}\nnon-manifold vertices  {}\ninconsistent edges     {}\ndegenerate faces       {}\nfolded faces           {}\nface degrees           {}\nbounding box           {}\nmean edge length       {}\nnoise (estimated)      {}\n",
            a.mesh.display(),
            mesh.vertex_count(),
            mesh.face_count(),
            topo.edges().len(),
            boundary,
            regular,
            singular,
            topo.boundary_loops().node_count(),
            topo.component_count(),
            topo.euler_characteristic(),
            isolated,
            topo.non_manifold_vertices().len(),
            topo.inconsistently_oriented_edges().len(),
            degenerate,
            folded,
            degrees.join(", "),
            bbox,
            quantity(mean_edge),
            noise_line(noise.as_ref()),
        )
    };
    // A closed pipe (e.g. `| head`) is not an error.
    match out.write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        r => r?,
    }
    t.report();
    Ok(())
}

/// The noise estimate for the text report.
fn noise_line(noise: Option<&NoiseLevel>) -> String {
    match noise {
        None => "none measured (no vertex has two rings of neighbours to fit)".to_string(),
        Some(n) => noise_figures(n),
    }
}

/// The noise estimate as `denoise -v` reports it.
pub(super) fn noise_summary(n: &NoiseLevel) -> String {
    format!("noise (estimated): {}", noise_figures(n))
}

fn noise_figures(n: &NoiseLevel) -> String {
    let on = match n.impulsive_fraction {
        Some(f) => format!(" on {:.0} % of the vertices (impulsive)", 100.0 * f),
        None => String::new(),
    };
    format!(
        "{:.3} mean edge lengths along the normal{on}; face normals spread {:.1}°",
        n.sigma, n.normal_spread_degrees
    )
}

/// A length or coordinate for the text report: six decimals in everyday ranges,
/// scientific notation for very large or very small magnitudes.
fn quantity(value: f64) -> String {
    if value != 0.0 && !(1e-4..1e7).contains(&value.abs()) {
        format!("{value:.6e}")
    } else {
        format!("{value:.6}")
    }
}
