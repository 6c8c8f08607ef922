//! `denoise`, `plan` and `normals`: Python's keyword arguments become the
//! library's [`DenoiseRequest`] through one conversion driven by the
//! library's knob list ([`KNOBS`]); the library resolves it. No default and
//! no preset value lives here.

use crate::arrays::{array_n3, mask, mesh, result, value_error};
use crate::InPool;
use meshfilter::denoise::request::{knob_named, KnobKind};
use meshfilter::denoise::{
    knob_help, preset_name, preset_values, DenoiseRequest, NormalRequest, Preset, KNOBS,
};
use meshfilter::filter::smooth::{apply_filter, LoopOptions};
use meshfilter::mesh::renumbered::Renumbered;
use meshfilter::Topology;
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList};
use serde_json::{Map, Value};

/// Python's spelling of a library knob: the same name, except for the
/// selections, which are keyword arguments of their own.
fn python_name(knob: &str) -> String {
    match knob {
        "fixed_vertices" => "fix".into(),
        "fixed_faces" => "fix_faces".into(),
        "crease_pairs" => "creases".into(),
        "lambda" => "lam".into(),
        k => k.into(),
    }
}

/// A library error as Python reports it (`ValueError`, knobs by their
/// Python names).
pub(crate) fn library_error(e: meshfilter::Error) -> PyErr {
    match e {
        meshfilter::Error::Request(r) => PyValueError::new_err(r.spelled(python_name)),
        e => value_error(e),
    }
}

/// One keyword argument as the JSON value of the knob `name`, checked
/// against its kind (`None` means "not given").
fn knob_value(name: &str, kind: KnobKind, value: &Bound<'_, PyAny>) -> PyResult<Option<Value>> {
    if value.is_none() {
        return Ok(None);
    }
    let finite = |x: f64| -> PyResult<f64> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(PyValueError::new_err(format!(
                "{name} must be a finite number, got {x}"
            )))
        }
    };
    let is_bool = value.is_instance_of::<PyBool>();
    Ok(Some(match kind {
        KnobKind::Choice(values) => {
            let v: String = value
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{name} must be a string")))?;
            if !values.contains(&v.as_str()) {
                let expected: Vec<String> = values.iter().map(|v| format!("'{v}'")).collect();
                return Err(PyValueError::new_err(format!(
                    "unknown {name} {v:?} (expected {})",
                    expected.join(", ")
                )));
            }
            Value::String(v)
        }
        KnobKind::Switch => {
            if !is_bool {
                return Err(PyValueError::new_err(format!(
                    "{name} must be True or False"
                )));
            }
            Value::Bool(value.extract()?)
        }
        KnobKind::Count { min, max } => {
            let n: i64 = match is_bool {
                false => value.extract().ok(),
                true => None,
            }
            .ok_or_else(|| PyValueError::new_err(format!("{name} must be an integer")))?;
            if n < 0 {
                return Err(PyValueError::new_err(format!(
                    "{name} must be a non-negative integer, got {n}"
                )));
            }
            if n < min as i64 || n as u64 > max {
                return Err(PyValueError::new_err(format!(
                    "{name} must be from {min} to {max}, got {n}"
                )));
            }
            Value::from(n as u64)
        }
        KnobKind::Real { .. } => {
            let x: f64 = match is_bool {
                false => value.extract().ok(),
                true => None,
            }
            .ok_or_else(|| PyValueError::new_err(format!("{name} must be a number")))?;
            Value::from(finite(x)?)
        }
        KnobKind::Reals => {
            let xs: Vec<f64> = value
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{name} must be a list of numbers")))?;
            Value::Array(
                xs.into_iter()
                    .map(|x| finite(x).map(Value::from))
                    .collect::<PyResult<_>>()?,
            )
        }
        _ => return Err(PyValueError::new_err(format!("{name}: unsupported knob"))),
    }))
}

/// The request of the keyword arguments `knobs`, each a knob of the
/// library named in `allowed` (all of [`KNOBS`] when `None`).
pub(crate) fn request_of(
    knobs: &Bound<'_, PyDict>,
    allowed: Option<&[String]>,
) -> PyResult<DenoiseRequest> {
    let mut fields = Map::new();
    for (key, value) in knobs.iter() {
        let name: String = key.extract()?;
        let known = knob_named(&name).filter(|_| allowed.is_none_or(|a| a.contains(&name)));
        let Some(knob) = known else {
            let names: Vec<String> = KNOBS
                .iter()
                .map(|k| k.name.to_string())
                .filter(|k| allowed.is_none_or(|a| a.contains(k)))
                .collect();
            let renamed = match name.as_str() {
                "sigma_c" | "sigma_s" => " (the scales are now spatial_sigma and range_sigma)",
                "sigma_r" => " (now range_sigma)",
                "fixed" => " (now fix, as the CLI's --fix)",
                _ => "",
            };
            return Err(PyTypeError::new_err(format!(
                "got an unexpected keyword argument '{name}'{renamed}; the knobs are {}",
                names.join(", ")
            )));
        };
        if let Some(v) = knob_value(&name, knob.kind, &value)? {
            fields.insert(name, v);
        }
    }
    serde_json::from_value(Value::Object(fields)).map_err(value_error)
}

/// The library's knob list, for the Python layer's checks and stubs.
#[pyfunction]
pub(crate) fn knobs<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for k in KNOBS {
        let d = PyDict::new(py);
        // Each preset's own value of the knob, as JSON text.
        let mut defaults = Map::new();
        for (preset, values) in preset_values() {
            if let Some(v) = values
                .get(k.name)
                .filter(|v| !v.is_null() && k.name != "preset")
            {
                defaults.insert(preset_name(*preset).to_string(), v.clone());
            }
        }
        d.set_item("defaults", Value::Object(defaults).to_string())?;
        d.set_item("name", k.name)?;
        d.set_item("help", knob_help(k.name, python_name))?;
        let kind = match k.kind {
            KnobKind::Choice(values) => {
                d.set_item("values", values.to_vec())?;
                "choice"
            }
            KnobKind::Switch => "switch",
            KnobKind::Count { min, max } => {
                d.set_item("min", min)?;
                d.set_item("max", max)?;
                "count"
            }
            KnobKind::Real { .. } => "real",
            KnobKind::Reals => "reals",
            _ => "other",
        };
        d.set_item("kind", kind)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The names of the phase-1 knobs ([`NormalRequest`]'s fields).
fn normal_knob_names() -> Vec<String> {
    let fields = serde_json::to_value(NormalRequest::default()).expect("a plain struct");
    fields
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default()
}

/// Indices of the set entries of a mask checked to have `len` entries.
fn indices_of(m: Option<PyReadonlyArray1<bool>>, len: usize, what: &str) -> PyResult<Vec<usize>> {
    let m = mask(m, len, what)?;
    Ok((0..m.len()).filter(|&i| m[i]).collect())
}

/// Crease pairs of a `(k, 2)` array.
pub(crate) fn pairs(creases: Option<PyReadonlyArray2<u64>>) -> PyResult<Vec<[usize; 2]>> {
    let Some(p) = creases else {
        return Ok(Vec::new());
    };
    let a = p.as_array();
    if a.ncols() != 2 {
        return Err(PyValueError::new_err(
            "creases must be a (k, 2) array of vertex pairs",
        ));
    }
    Ok(a.rows()
        .into_iter()
        .map(|r| [r[0] as usize, r[1] as usize])
        .collect())
}

/// The selections of a request, from the dict the Python layer passes:
/// `fixed` (vertex mask), `fixed_faces` (face mask), `creases` (`(k, 2)`
/// vertex pairs), each optional.
fn add_selections(
    request: &mut DenoiseRequest,
    m: &Renumbered,
    selections: &Bound<'_, PyDict>,
) -> PyResult<()> {
    let get = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        Ok(selections.get_item(key)?.filter(|v| !v.is_none()))
    };
    let input = m.input();
    if let Some(a) = get("fixed")? {
        let ids = indices_of(Some(a.extract()?), input.vertex_count(), "fixed")?;
        request.fixed_vertices = m.vertex_ids(ids);
    }
    if let Some(a) = get("fixed_faces")? {
        let ids = indices_of(Some(a.extract()?), input.face_count(), "fix_faces")?;
        request.fixed_faces = m.face_ids(ids);
    }
    if let Some(a) = get("creases")? {
        request.crease_pairs = m.vertex_pairs(pairs(Some(a.extract()?))?);
    }
    Ok(())
}

/// The mesh (renumbered as the CLI does, [`Renumbered`]), its topology and
/// the resolved plan of `knobs`.
fn resolved(
    py: Python<'_>,
    (v, offsets, indices): (
        &PyReadonlyArray2<f64>,
        &Bound<'_, PyAny>,
        &PyReadonlyArray1<i64>,
    ),
    knobs: &Bound<'_, PyDict>,
    selections: &Bound<'_, PyDict>,
) -> PyResult<(Renumbered, Topology, meshfilter::denoise::Plan)> {
    let mut request = request_of(knobs, None)?;
    let input = mesh(v, offsets, indices)?;
    let m = py.detach_in_pool(|| Renumbered::for_locality(input));
    add_selections(&mut request, &m, selections)?;
    let topology = py.detach_in_pool(|| Topology::new(m.mesh()));
    let plan = py.detach_interruptible(|| request.resolve(m.mesh(), &topology))?;
    Ok((m, topology, plan))
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, knobs, selections, *, out))]
pub(crate) fn denoise<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    knobs: Bound<'py, PyDict>,
    selections: Bound<'py, PyDict>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (m, topology, plan) = resolved(py, (&v, &offsets, &indices), &knobs, &selections)?;
    let report = py.detach_interruptible(|| plan.run(m.mesh(), &topology, &mut |_, _| {}))?;
    let said = report_json(&plan, &report, m.mesh().face_count());
    let x = result(py, m.vertices_out(report.denoised.positions), out)?;
    Ok((x, said.to_string()).into_pyobject(py)?.into_any())
}

/// What a run chose, as `denoise(..., report=True)` returns it: the preset
/// asked for and the one that ran, the knob that forced it, auto's and the
/// scale choice's measurements with the CLI's sentences.
fn report_json(
    plan: &meshfilter::denoise::Plan,
    report: &meshfilter::denoise::Report,
    faces: usize,
) -> Value {
    let ran = match (&plan.forced, &report.auto) {
        (Some(f), _) => f.preset,
        (None, Some(c)) if c.sharp => Preset::Cad,
        (None, Some(_)) => Preset::Organic,
        (None, None) => plan.preset,
    };
    let auto = report.auto.map(|c| {
        serde_json::json!({
            "sharp_turn_deg": c.sharp_turn_deg,
            "smooth_turn_deg": c.smooth_turn_deg,
            "sharp_flat": c.sharp_flat,
            "smooth_flat": c.smooth_flat,
            "sharp_restore_deg": c.restore.map(|r| r.sharp_deg),
            "smooth_restore_deg": c.restore.map(|r| r.smooth_deg),
            "judged_faces": c.judged_faces,
            "reason": c.explain(faces),
        })
    });
    let scale = report.scale.map(|s| {
        serde_json::json!({
            "wide": s.wide,
            "standard_rms": s.standard_rms,
            "wide_rms": s.wide_rms,
            "reason": s.explain(faces),
        })
    });
    serde_json::json!({
        "preset": preset_name(plan.preset),
        "ran": preset_name(ran),
        "forced_by": plan.forced.map(|f| python_name(f.knob)),
        "auto": auto,
        "scale": scale,
        "flipped_faces_repaired": report.denoised.restored.flipped_faces,
    })
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, knobs, selections))]
pub(crate) fn plan(
    py: Python<'_>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'_, PyAny>,
    indices: PyReadonlyArray1<i64>,
    knobs: Bound<'_, PyDict>,
    selections: Bound<'_, PyDict>,
) -> PyResult<String> {
    let (_, _, plan) = resolved(py, (&v, &offsets, &indices), &knobs, &selections)?;
    serde_json::to_string_pretty(&plan).map_err(value_error)
}

#[pyfunction]
#[pyo3(signature = (v, offsets, indices, knobs, *, fixed_faces, creases, tiles=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn normals<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<f64>,
    offsets: Bound<'py, PyAny>,
    indices: PyReadonlyArray1<i64>,
    knobs: Bound<'py, PyDict>,
    fixed_faces: Option<PyReadonlyArray1<'py, bool>>,
    creases: Option<PyReadonlyArray2<'py, u64>>,
    tiles: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    if tiles == Some(0) {
        return Err(value_error("tiles: must be at least 1, got 0"));
    }
    let request = request_of(&knobs, Some(&normal_knob_names()))?.normals;
    // The paper's Fig. 1 takes 4 normal steps, as `meshfilter normals`.
    let (f, _) = request
        .normal_filter(request.mode(), 4)
        .map_err(library_error)?;
    // Renumbered as the CLI does (a scan's order), for its speed and bits.
    let input = mesh(&v, &offsets, &indices)?;
    let renumbered = py.detach_in_pool(|| Renumbered::for_locality(input));
    let m = renumbered.mesh();
    let fixed_faces = indices_of(fixed_faces, m.face_count(), "fix_faces")?;
    let fixed_faces = renumbered.face_ids(fixed_faces);
    let pairs: Vec<(usize, usize)> = renumbered
        .vertex_pairs(pairs(creases)?)
        .into_iter()
        .map(|[a, b]| (a, b))
        .collect();
    let topology = py.detach_in_pool(|| Topology::new(m));
    let n = py.detach_interruptible(|| {
        let (w, nb, _) = request.weights_on(m, &topology)?;
        let c = request.face_constraints(m, &topology, &fixed_faces, &pairs)?;
        if let Some(count) = tiles {
            // Tile by tile, as `meshfilter normals --tiles`: the same bits.
            let setup = meshfilter::laplacian::sphere::SphereSetup {
                weights: w,
                neighbours: nb,
                constraints: c,
            };
            let tiled = meshfilter::laplacian::sphere::filter_normals_tiled(
                m,
                &topology,
                &setup,
                &f,
                count,
                &mut |_, _| {},
            )?;
            return Ok::<_, meshfilter::Error>(tiled.normals);
        }
        let mut op = meshfilter::laplacian::SphereLaplacian::new(m, &topology, w, nb, &c)?;
        let mut n = meshfilter::mesh::geometry::face_normals(m);
        apply_filter(&mut op, &mut n, &f, LoopOptions::default(), &mut |_| {})?;
        Ok::<_, meshfilter::Error>(n)
    })?;
    Ok(array_n3(py, renumbered.faces_out(n))?.into_any())
}
