//! Meshes in and out and the measuring tools: `read`, `write`, `info`,
//! `compare`, `noise`, `subdivide`, `dual` and `render`.

use crate::arrays::*;
use crate::InPool;
use meshfilter::glam::DVec3;
use meshfilter::{Mesh, Topology};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Positions, face offsets and face indices of a mesh built in Rust.
pub(crate) type MeshArrays<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>);

#[pyfunction]
#[pyo3(signature = (v, offsets, indices))]
pub(crate) fn dual<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
) -> PyResult<(MeshArrays<'py>, Bound<'py, PyAny>)> {
    let m = mesh(&v, &offsets, &indices)?;
    let d = py
        .detach_in_pool(|| meshfilter::design::dual::dual_mesh(&m, &Topology::new(&m)))
        .map_err(value_error)?;
    let offsets = d.mesh.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = d.mesh.face_indices().to_vec().into_pyarray(py).into_any();
    let primal = d.primal_vertex.into_pyarray(py).into_any();
    Ok((
        (
            array_n3(py, d.mesh.positions().to_vec())?.into_any(),
            offsets,
            indices,
        ),
        primal,
    ))
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, *, levels))]
pub(crate) fn subdivide<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    levels: usize,
) -> PyResult<MeshArrays<'py>> {
    if levels > 8 {
        return Err(PyValueError::new_err(format!(
            "levels {levels} is more than 8 (each level multiplies the faces by 4)"
        )));
    }
    let m = mesh(&v, &offsets, &indices)?;
    let s = py
        .detach_in_pool(|| meshfilter::design::subdivide::subdivide(&m, levels))
        .map_err(value_error)?;
    let offsets = s.mesh.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = s.mesh.face_indices().to_vec().into_pyarray(py).into_any();
    Ok((
        array_n3(py, s.mesh.positions().to_vec())?.into_any(),
        offsets,
        indices,
    ))
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, options))]
pub(crate) fn noise<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    options: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let sigma: f64 = req(&options, "sigma")?;
    let direction: String = req(&options, "direction")?;
    let direction = direction.as_str();
    let impulsive: Option<f64> = opt(&options, "impulsive")?;
    let seed: u64 = req(&options, "seed")?;
    use meshfilter::measure::noise::{add_noise, NoiseDirection};
    let d = match direction {
        "normal" => NoiseDirection::Normal,
        "random" => NoiseDirection::Random,
        d => {
            return Err(PyValueError::new_err(format!(
                "unknown direction {d:?} (expected 'normal' or 'random')"
            )))
        }
    };
    let m = mesh(&v, &offsets, &indices)?;
    let topology = py.detach_in_pool(|| Topology::new(&m));
    let x = py
        .detach_in_pool(|| add_noise(&m, &topology, sigma, d, impulsive, seed))
        .map_err(value_error)?;
    Ok(array_n3(py, x)?.into_any())
}

#[pyfunction]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    truth: PyReadonlyArray2<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = mesh(&v, &offsets, &indices)?;
    let t = m.with_positions(positions(&truth)?).map_err(value_error)?;
    let c = py
        .detach_in_pool(|| meshfilter::measure::metrics::compare(&m, &t))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("mean_angle_deg", c.mean_angle_deg)?;
    d.set_item("ev", c.ev)?;
    d.set_item("ev_rel", c.ev_rel)?;
    d.set_item("mean_dist", c.mean_dist)?;
    d.set_item("hausdorff", c.hausdorff)?;
    d.set_item("volume_change_percent", c.volume_change.map(|v| 100.0 * v))?;
    d.set_item("tangential_rms", c.tangential_rms)?;
    d.set_item("flipped_faces", c.flipped_faces)?;
    d.set_item("degenerate_faces", c.degenerate_faces)?;
    Ok(d)
}

#[pyfunction]
pub(crate) fn info<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = mesh(&v, &offsets, &indices)?;
    let t = py.detach_in_pool(|| Topology::new(&m));
    let (b, r, s) = t.edge_kind_counts();
    let d = PyDict::new(py);
    d.set_item("vertices", m.vertex_count())?;
    d.set_item("faces", m.face_count())?;
    d.set_item("edges", t.edges().len())?;
    d.set_item("boundary_edges", b)?;
    d.set_item("regular_edges", r)?;
    d.set_item("singular_edges", s)?;
    d.set_item("boundary_loops", t.boundary_loops().node_count())?;
    d.set_item("components", t.component_count())?;
    d.set_item("euler_characteristic", t.euler_characteristic())?;
    d.set_item(
        "isolated_vertices",
        m.vertex_count() - t.referenced_vertex_count(),
    )?;
    d.set_item("non_manifold_vertices", t.non_manifold_vertices().len())?;
    d.set_item(
        "inconsistent_edges",
        t.inconsistently_oriented_edges().len(),
    )?;
    let normals = meshfilter::mesh::geometry::face_normals(&m);
    let degenerate = normals.iter().filter(|n| **n == DVec3::ZERO).count();
    d.set_item("degenerate_faces", degenerate)?;
    d.set_item(
        "folded_faces",
        meshfilter::measure::metrics::folded_faces(&t, &normals),
    )?;
    d.set_item("bounding_box_diagonal", m.bounding_box_diagonal())?;
    d.set_item(
        "mean_edge_length",
        meshfilter::mesh::geometry::mean_edge_length(&t, m.positions()),
    )?;
    d.set_item("closed", t.is_closed())?;
    // The same keys and units as `meshfilter info --json` and the plan.
    let noise = py.detach_in_pool(|| meshfilter::measure::noise_level::estimate_noise(&m, &t));
    let noise = serde_json::to_string(&noise).map_err(value_error)?;
    let json = py.import("json")?;
    d.set_item("noise", json.call_method1("loads", (noise,))?)?;
    Ok(d)
}

/// Positions, face offsets, corner indices and per-face normals of a file.
pub(crate) type ReadResult<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
);

#[pyfunction]
#[pyo3(signature = (path, format=None))]
pub(crate) fn read<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    format: Option<&str>,
) -> PyResult<ReadResult<'py>> {
    let format = parse_format(format)?;
    let file = py
        .detach_in_pool(|| meshfilter_io::read_mesh(&path, format))
        .map_err(io_error)?;
    let m = file.mesh;
    let offsets = m.face_offsets().to_vec().into_pyarray(py).into_any();
    let indices = m.face_indices().to_vec().into_pyarray(py).into_any();
    let normals = match file.face_normals {
        Some(n) => Some(array_n3(py, n)?.into_any()),
        None => None,
    };
    Ok((
        array_n3(py, m.positions().to_vec())?.into_any(),
        offsets,
        indices,
        normals,
    ))
}

pub(crate) fn parse_format(format: Option<&str>) -> PyResult<Option<meshfilter_io::Format>> {
    match format {
        None => Ok(None),
        Some(f) => meshfilter_io::Format::from_name(f)
            .map(Some)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "unknown format {f:?} (expected obj, ply, off or stl)"
                ))
            }),
    }
}

#[pyfunction]
#[pyo3(signature = (path, v, offsets, indices, options))]
pub(crate) fn write<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    options: Bound<'py, PyDict>,
) -> PyResult<()> {
    let format: Option<String> = opt(&options, "format")?;
    let format = format.as_deref();
    let binary: Option<bool> = opt(&options, "binary")?;
    let face_normals: Option<PyReadonlyArray2<f64>> = opt(&options, "face_normals")?;
    let like: Option<std::path::PathBuf> = opt(&options, "like")?;
    use meshfilter_io::{Encoding, Format, WriteOptions};
    let format = parse_format(format)?;
    if format.is_none() && Format::from_path(&path).is_none() {
        return Err(PyValueError::new_err(format!(
            "{}: cannot tell the output format from the extension: use .obj, .ply, .off or .stl, or give format",
            path.display()
        )));
    }
    let m = mesh(&v, &offsets, &indices)?;
    let normals = match face_normals {
        Some(n) => Some(positions(&n)?),
        None => None,
    };
    let encoding = match binary {
        None => Encoding::Default,
        Some(true) => Encoding::Binary,
        Some(false) => Encoding::Ascii,
    };
    py.detach_in_pool(|| {
        // `like`: the file the mesh came from; what it holds beyond the mesh
        // (OBJ texture coordinates, normals, groups; PLY colours and other
        // properties) is written back around the new coordinates, as the CLI
        // does, when the output is in its format and the mesh still fits it.
        let source = match &like {
            Some(p) => Some(meshfilter_io::read_mesh(p, None)?),
            None => None,
        };
        let target = format.or_else(|| Format::from_path(&path));
        let layout = source
            .as_ref()
            .and_then(|f| f.layout.as_ref())
            .filter(|l| l.usable_for(target, encoding) && l.fits(&m));
        let mut o = WriteOptions::default().with_encoding(encoding);
        o.format = format;
        if let Some(n) = &normals {
            o = o.with_face_normals(n);
        }
        if let Some(l) = layout {
            o = o.with_layout(l);
        }
        meshfilter_io::write_mesh(&path, &m, &o)
    })
    .map_err(io_error)
}

#[pyfunction]
#[pyo3(signature = (meshes, options))]
pub(crate) fn render<'py>(
    py: Python<'py>,
    meshes: Vec<(
        PyReadonlyArray2<f64>,
        Bound<'py, PyAny>,
        PyReadonlyArray1<i64>,
    )>,
    options: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let o = &options;
    let width: usize = req(o, "width")?;
    let height: usize = req(o, "height")?;
    let azimuth: f64 = req(o, "azimuth")?;
    let elevation: f64 = req(o, "elevation")?;
    let edges: bool = req(o, "edges")?;
    let titles: Vec<String> = req(o, "titles")?;
    let truth: Option<PyReadonlyArray2<f64>> = opt(o, "truth")?;
    let error_max: f64 = req(o, "error_max")?;
    use meshfilter_render::{error_colors, render as draw, Panel, RenderOptions, View};
    if !(32..=8192).contains(&width) || !(32..=8192).contains(&height) {
        return Err(PyValueError::new_err(
            "size must be between 32 and 8192 pixels each way",
        ));
    }
    if meshes.is_empty() {
        return Err(PyValueError::new_err("render needs at least one mesh"));
    }
    if !(error_max > 0.0 && error_max.is_finite()) {
        return Err(PyValueError::new_err(
            "error_max must be positive and finite",
        ));
    }
    let ms: Vec<Mesh> = meshes
        .iter()
        .map(|(v, o, i)| mesh(v, o, i))
        .collect::<PyResult<_>>()?;
    let truths: Option<Vec<Mesh>> = match truth {
        None => None,
        Some(t) => {
            let t = positions(&t)?;
            Some(
                ms.iter()
                    .map(|m| m.with_positions(t.clone()))
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        PyValueError::new_err("truth must have the vertices of every mesh rendered")
                    })?,
            )
        }
    };
    let same = ms.iter().all(|m| m.vertex_count() == ms[0].vertex_count());
    let image = py.detach_in_pool(|| {
        let panels: Vec<Panel> = ms
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let mut p = Panel::new(m, titles.get(k).cloned().unwrap_or_default());
                if let Some(t) = &truths {
                    p.face_colors = Some(error_colors(m, &t[k], error_max));
                }
                p
            })
            .collect();
        let mut o = RenderOptions::default();
        o.panel_width = width;
        o.panel_height = height;
        o.view = View { azimuth, elevation };
        o.edges = edges;
        o.shared_framing = same;
        draw(&panels, &o)
    });
    let (w, h) = (image.width, image.height);
    let flat: Vec<u8> = image.pixels.into_iter().flatten().collect();
    Ok(flat.into_pyarray(py).reshape([h, w, 3])?.into_any())
}
