//! `meshfilter spectrum`: eigenvalues of K, transfer functions, band
//! energies and the integrability of normal fields.

use super::shared::read_fixed_vertices;
use crate::args::{BoundaryArg, SpectrumArgs, SpectrumOperatorArg, WeightsArg};
use crate::ui::{load, protect_inputs, require_extension, usage, Ui};
use anyhow::{Context, Result};
use meshfilter::filter::Filter;
use meshfilter::integrate::{minimise_psi, SolveOptions};
use meshfilter::laplacian::{AnisotropicLaplacian, EdgeCost};
use meshfilter::mesh::geometry::face_normals;
use meshfilter::spectral::{
    band_energies, dense_eigen, integrability_spectrum, lanczos, End, IntegrabilitySpectrum,
    SymmetricMatrix, DENSE_LIMIT,
};
use meshfilter::{Mesh, Topology};
use std::path::Path;

/// Number of frequency bands of the energy plot.
const BANDS: usize = 20;

/// The most eigenpairs `--modes` asks for (each is a vector of the mesh's
/// size, and Lanczos keeps about twice as many).
const MAX_MODES: usize = 10_000;

pub fn run(ui: &Ui, a: SpectrumArgs) -> Result<()> {
    let mut t = crate::ui::Timings::new(ui);
    let mesh = load(ui, &a.input, None)?.mesh;
    t.mark("load");
    let topology = Topology::new(&mesh);
    if let Some(source) = &a.normals {
        return integrability(ui, &a, &mesh, &topology, source);
    }
    let o = &a.operator_options;
    if o.nonlinear {
        return Err(usage(
            "spectrum is defined for linear operators: drop --nonlinear",
        ));
    }
    if matches!(o.boundary, BoundaryArg::Project | BoundaryArg::Curve)
        || o.creases.crease_angle.is_some()
        || o.creases.creases.is_some()
    {
        return Err(usage(
            "spectrum supports --boundary free or fixed and --fix (projected boundaries and creases make K non-symmetric)",
        ));
    }
    if let Some(plot) = &a.plot {
        if require_extension(plot, "svg", "").is_err() {
            require_extension(plot, "png", "the plot is written as SVG or PNG")?;
        }
        protect_inputs(plot, &[&a.input], a.force)?;
    }
    if a.modes == Some(0) || a.modes.is_some_and(|m| m > MAX_MODES) {
        return Err(usage(format!("--modes must be from 1 to {MAX_MODES}")));
    }
    let filter = super::shared::build_filter(&a.filter)?;
    let mut fixed = vec![false; mesh.vertex_count()];
    if o.boundary == BoundaryArg::Fixed {
        fixed.copy_from_slice(topology.boundary_vertices());
    }
    if let Some(path) = &o.fix {
        for v in read_fixed_vertices(path, &mesh)? {
            fixed[v] = true;
        }
    }
    let k = match a.operator {
        SpectrumOperatorArg::Isotropic => {
            let cost = match o.weights {
                WeightsArg::Uniform => EdgeCost::Uniform,
                WeightsArg::Fujiwara => EdgeCost::Fujiwara,
                WeightsArg::Cotan => EdgeCost::Cotangent,
            };
            SymmetricMatrix::isotropic(&mesh, &topology, cost, &fixed)?
        }
        SpectrumOperatorArg::Anisotropic => {
            let op = AnisotropicLaplacian::new(&topology, &face_normals(&mesh), &fixed)?;
            SymmetricMatrix::anisotropic(&op)
        }
    };
    t.mark("matrix");
    let dense = a.modes.is_none() && k.size() <= DENSE_LIMIT;
    let (eigenvalues, vectors, method, converged, iterations) = if dense {
        let (s, u) = dense_eigen(&k, a.plot.is_some())?;
        (s, u, "dense", true, 0)
    } else {
        let m = a.modes.unwrap_or(20);
        let end = if a.highest { End::Highest } else { End::Lowest };
        // Memory: at most ~2·10⁸ numbers of Krylov basis.
        let max_dim = (200_000_000 / k.size().max(1)).clamp(m + 1, 40 * m + 100);
        let r = lanczos(&k, m, end, 1e-9, max_dim)?;
        if !r.converged {
            ui.warn(&format!(
                "Lanczos did not converge in {} iterations: the values are approximate",
                r.iterations
            ));
        }
        let method = if end == End::Lowest {
            "shift-invert lanczos"
        } else {
            "lanczos"
        };
        (r.values, None, method, r.converged, r.iterations)
    };
    t.mark("eigenvalues");
    let transfer: Vec<f64> = eigenvalues.iter().map(|&x| filter.transfer(x)).collect();
    let energy = vectors
        .as_ref()
        .map(|u| band_energies(&k, u, &eigenvalues, mesh.positions(), &filter, BANDS));
    if a.json {
        let mut j = serde_json::json!({
            "size": k.size(),
            "method": method,
            "converged": converged,
            "iterations": iterations,
            "eigenvalues": eigenvalues,
            "transfer": transfer,
        });
        if let Some((before, after)) = &energy {
            j["band_energy_before"] = serde_json::json!(before);
            j["band_energy_after"] = serde_json::json!(after);
        }
        println!("{}", serde_json::to_string(&j)?);
    } else if !ui.quiet {
        let zeros = eigenvalues.iter().filter(|&&x| x.abs() < 1e-9).count();
        println!(
            "{} eigenvalues of a {}×{} operator ({method}):",
            eigenvalues.len(),
            k.size(),
            k.size()
        );
        println!(
            "  range [{:.6e}, {:.6e}], {zeros} (near) zero",
            eigenvalues.first().copied().unwrap_or(0.0),
            eigenvalues.last().copied().unwrap_or(0.0)
        );
        let show = |xs: &[f64]| {
            xs.iter()
                .map(|x| format!("{x:.6}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let n = eigenvalues.len().min(8);
        println!("  lowest:  {}", show(&eigenvalues[..n]));
        println!("  highest: {}", show(&eigenvalues[eigenvalues.len() - n..]));
        println!(
            "  filter: max |f(k)| on [0, 2] = {:.4}, f at the highest eigenvalue = {:.4e}",
            filter.max_gain(),
            transfer.last().copied().unwrap_or(1.0)
        );
    }
    if let Some(path) = &a.plot {
        let bytes = plot_file(path, &eigenvalues, &filter, energy.as_ref(), method)?;
        meshfilter_io::write_atomic(path, &bytes).context("could not write the plot")?;
        t.mark("plot");
    }
    t.report();
    Ok(())
}

fn plot_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plot: {e:?}")
}

/// The plot as SVG text or PNG bytes, by the file's extension.
fn plot_file(
    path: &Path,
    eig: &[f64],
    filter: &Filter,
    energy: Option<&(Vec<f64>, Vec<f64>)>,
    method: &str,
) -> Result<Vec<u8>> {
    use plotters::prelude::*;
    let panels: u32 = if energy.is_some() { 3 } else { 2 };
    let size = (900, 330 * panels);
    // Both backends lay out text with the embedded DejaVu Sans (plotters'
    // ab_glyph font table): no system fonts are needed.
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        == Some("svg")
    {
        let mut svg = String::new();
        draw(
            SVGBackend::with_string(&mut svg, size).into_drawing_area(),
            panels,
            eig,
            filter,
            energy,
            method,
        )?;
        return Ok(svg.into_bytes());
    }
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    draw(
        BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area(),
        panels,
        eig,
        filter,
        energy,
        method,
    )?;
    let image = meshfilter_render::Image {
        width: size.0 as usize,
        height: size.1 as usize,
        pixels: rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    };
    crate::ui::encode_png(&image)
}

/// A chart on one panel of the plot: caption, margins, label areas.
fn panel<'a, 'b, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    caption: impl AsRef<str>,
    y_label_area: u32,
) -> plotters::prelude::ChartBuilder<'a, 'b, DB> {
    let mut b = plotters::prelude::ChartBuilder::on(area);
    b.caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(y_label_area);
    b
}

/// The series legend of a chart, on a white box.
fn legend<'a, DB: plotters::prelude::DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    c: &mut plotters::prelude::ChartContext<'a, DB, CT>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    c.configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)
}

fn draw<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    panels: u32,
    eig: &[f64],
    filter: &Filter,
    energy: Option<&(Vec<f64>, Vec<f64>)>,
    method: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    {
        root.fill(&WHITE).map_err(plot_error)?;
        let areas = root.split_evenly((panels as usize, 1));
        // (a) Eigenvalue distribution.
        let bins = 40;
        let mut counts = vec![0usize; bins];
        for &x in eig {
            counts[((x.clamp(0.0, 2.0) / 2.0 * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.1 + 1.0;
        let mut c = panel(
            &areas[0],
            format!("(a) eigenvalues of K ({} values, {method})", eig.len()),
            60,
        )
        .build_cartesian_2d(0f64..2f64, 0f64..top)
        .map_err(plot_error)?;
        c.configure_mesh()
            .x_desc("frequency k")
            .y_desc("count")
            .draw()
            .map_err(plot_error)?;
        c.draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let x0 = 2.0 * i as f64 / bins as f64;
            Rectangle::new(
                [(x0, 0.0), (x0 + 2.0 / bins as f64, n as f64)],
                BLUE.mix(0.6).filled(),
            )
        }))
        .map_err(plot_error)?
        .label("eigenvalues per bin")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], BLUE.mix(0.6).filled()));
        legend(&mut c)?;
        // (b) Transfer function with the eigenvalues marked.
        let curve: Vec<(f64, f64)> = (0..=400)
            .map(|i| (i as f64 / 200.0, filter.transfer(i as f64 / 200.0)))
            .collect();
        let (lo, hi) = curve
            .iter()
            .fold((0f64, 1f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let mut c = panel(
            &areas[1],
            format!("(b) transfer function f(k), {} steps", filter.step_count()),
            60,
        )
        .build_cartesian_2d(0f64..2f64, (lo - 0.05)..(hi + 0.05))
        .map_err(plot_error)?;
        c.configure_mesh()
            .x_desc("frequency k")
            .y_desc("f(k)")
            .draw()
            .map_err(plot_error)?;
        c.draw_series(LineSeries::new(curve, RED.stroke_width(2)))
            .map_err(plot_error)?
            .label("f(k)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        c.draw_series(
            eig.iter()
                .map(|&k| Circle::new((k, filter.transfer(k)), 2, BLUE.filled())),
        )
        .map_err(plot_error)?
        .label("mesh eigenvalues")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
        legend(&mut c)?;
        // (c) Band energies before / after.
        if let Some((before, after)) = energy {
            let positive = before.iter().chain(after).filter(|&&x| x > 0.0);
            let min = positive
                .clone()
                .fold(f64::INFINITY, |a, &b| a.min(b))
                .max(1e-30);
            let max = positive.fold(0f64, |a, &b| a.max(b)).max(min * 10.0);
            let mut c = panel(
                &areas[2],
                "(c) energy of the vertex positions per frequency band",
                70,
            )
            .build_cartesian_2d(0f64..2f64, (min / 2.0..max * 2.0).log_scale())
            .map_err(plot_error)?;
            c.configure_mesh()
                .x_desc("frequency k")
                .y_desc("energy")
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()
                .map_err(plot_error)?;
            let w = 2.0 / BANDS as f64;
            // Two bars per band: before at the left of the band, after at
            // its middle.
            for (values, offset, color, label) in [
                (before, 0.05, RGBColor(90, 90, 200), "before"),
                (after, 0.5, RGBColor(220, 110, 40), "after the filter"),
            ] {
                let bars = values
                    .iter()
                    .enumerate()
                    .filter(|(_, &v)| v > 0.0)
                    .map(|(i, &v)| {
                        let x0 = i as f64 * w + offset * w;
                        Rectangle::new([(x0, min / 2.0), (x0 + 0.45 * w, v)], color.filled())
                    });
                c.draw_series(bars)
                    .map_err(plot_error)?
                    .label(label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 15, y + 5)], color.filled())
                    });
            }
            legend(&mut c)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(())
}

/// `--normals`: how far a face-normal field is from integrable.
fn integrability(
    ui: &Ui,
    a: &SpectrumArgs,
    mesh: &Mesh,
    topology: &Topology,
    source: &str,
) -> Result<()> {
    let normals = if source.is_empty() {
        face_normals(mesh)
    } else {
        super::shared::read_face_normals(ui, Path::new(source), mesh, &a.input)?
    };
    let small = 3 * mesh.vertex_count() <= DENSE_LIMIT;
    let mut json = serde_json::json!({ "faces": mesh.face_count() });
    if small {
        let IntegrabilitySpectrum {
            ascending,
            largest,
            ratio: relative,
            ..
        } = integrability_spectrum(mesh, &normals)?;
        json["smallest_singular_values"] = serde_json::json!(&ascending[..ascending.len().min(8)]);
        json["largest_singular_value"] = serde_json::json!(largest);
        json["integrability"] = serde_json::json!(relative);
        if !a.json && !ui.quiet {
            let rows: usize = mesh.faces().map(|f| f.len() - 1).sum();
            println!(
                "singular values of the {rows}×{} integrability system: smallest {:?}",
                3 * mesh.vertex_count(),
                &ascending[..ascending.len().min(6)]
            );
            println!("fourth smallest / largest = {relative:.3e} (three are translations; ≈ 0 when the normals are integrable)");
        }
    } else {
        let op = AnisotropicLaplacian::new(topology, &normals, &[])?;
        let mut x = mesh.positions().to_vec();
        let report = minimise_psi(
            topology,
            &normals,
            &op,
            &mut x,
            SolveOptions::default().with_fidelity(1e-8),
        )?;
        json["integrability"] = serde_json::json!(report.integrability);
        json["iterations"] = serde_json::json!(report.iterations);
        if !a.json && !ui.quiet {
            println!(
                "least-squares integration: psi(X)/|X - mean|^2 = {:.3e} after {} iterations (≈ 0 when the normals are integrable)",
                report.integrability, report.iterations
            );
        }
    }
    if a.json {
        println!("{}", serde_json::to_string(&json)?);
    }
    Ok(())
}
