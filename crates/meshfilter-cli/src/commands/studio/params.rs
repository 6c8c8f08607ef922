//! What the page asks for, checked and turned into a command line.
//!
//! A request names a command (`smooth`, `denoise`, `integrate`), its
//! parameters by their long flag names (`{"steps": 10, "weights":
//! "fujiwara", "nonlinear": true}`), and the picked sets: fixed vertices,
//! faces whose normals are fixed, crease edges, and rotations of face
//! normals for shape design. Only flags of the command's own interface are
//! accepted; the files (input, output, index files) are the studio's to
//! name. The command line is then parsed by the CLI's own parser, so the
//! values are checked exactly as on the command line.

use super::http::Reply;
use serde_json::{Map, Value};

/// The commands the studio runs, and the flags the page may set on each.
const COMMANDS: [(&str, &[&str]); 3] = [
    (
        "smooth",
        &[
            "filter",
            "lambda",
            "mu",
            "pass-band",
            "window",
            "steps",
            "lambdas",
            "weights",
            "nonlinear",
            "refresh-every",
            "boundary",
            "crease-angle",
        ],
    ),
    (
        "denoise",
        &[
            "preset",
            "normal-filter",
            "normal-steps",
            "normal-lambda",
            "normal-mu",
            "normal-lambdas",
            "normal-weights",
            "sigma-c",
            "sigma-s",
            "sigma-r",
            "neighbours",
            "radius",
            "vertex-filter",
            "vertex-steps",
            "vertex-lambda",
            "vertex-mu",
            "vertex-lambdas",
            "boundary",
            "presmooth-boundary",
            "presmooth-filter",
            "crease-angle",
            "integrate",
            "vertex-update",
            "rounds",
            "fidelity",
            "solver",
            "rigidity",
        ],
    ),
    (
        "integrate",
        &[
            "integrate",
            "fidelity",
            "solver",
            "rigidity",
            "steps",
            "lambda",
            "boundary",
        ],
    ),
];

/// A rotation of some faces' normals (shape design): `angle` degrees
/// about `axis`, applied to the loaded mesh's normals of `faces`.
#[derive(Debug, Clone)]
pub struct NormalEdit {
    pub faces: Vec<usize>,
    pub axis: [f64; 3],
    pub angle_deg: f64,
}

/// A checked request.
#[derive(Debug, Clone)]
pub struct RunRequest {
    pub command: &'static str,
    /// `--flag value` pairs (a switch has no value), by flag name (so a
    /// state gives one command line whatever order the page lists it in).
    pub flags: Vec<(String, Option<String>)>,
    pub fixed_vertices: Vec<usize>,
    pub fixed_faces: Vec<usize>,
    pub creases: Vec<[usize; 2]>,
    pub normal_edits: Vec<NormalEdit>,
    /// Positions sent back as float64 rather than float32.
    pub f64: bool,
    /// The mesh generation the page drew (an upload starts a new one).
    pub generation: Option<u64>,
}

impl RunRequest {
    /// Checks `body` against a mesh of `vertices` and `faces`. `extra`
    /// names the further top-level keys the endpoint accepts.
    pub fn parse(
        body: &Map<String, Value>,
        vertices: usize,
        faces: usize,
        extra: &[&str],
    ) -> Result<Self, Reply> {
        const KEYS: [&str; 9] = [
            "command",
            "params",
            "fixed_vertices",
            "fixed_faces",
            "creases",
            "normal_edits",
            "precision",
            "generation",
            "id",
        ];
        if let Some(k) = body
            .keys()
            .find(|k| !KEYS.contains(&k.as_str()) && !extra.contains(&k.as_str()))
        {
            return Err(bad(format!("unknown field {k:?}")));
        }
        let name = body
            .get("command")
            .and_then(Value::as_str)
            .ok_or_else(|| bad("\"command\" must be one of smooth, denoise, integrate"))?;
        let (command, allowed) = COMMANDS.iter().find(|(c, _)| *c == name).ok_or_else(|| {
            bad(format!(
                "unknown command {name:?} (expected smooth, denoise or integrate)"
            ))
        })?;
        let mut flags = Vec::new();
        match body.get("params") {
            None | Some(Value::Null) => {}
            Some(Value::Object(params)) => {
                for (key, value) in params {
                    if !allowed.contains(&key.as_str()) {
                        return Err(bad(format!(
                            "unknown parameter {key:?} for {command} (known: {})",
                            allowed.join(", ")
                        )));
                    }
                    match value {
                        Value::Null | Value::Bool(false) => {}
                        Value::Bool(true) => flags.push((key.clone(), None)),
                        Value::Number(n) => flags.push((key.clone(), Some(n.to_string()))),
                        Value::String(s) if !s.is_empty() => {
                            flags.push((key.clone(), Some(s.clone())))
                        }
                        Value::String(_) => {}
                        _ => {
                            return Err(bad(format!(
                                "parameter {key:?}: expected a number, a string or true/false"
                            )))
                        }
                    }
                }
            }
            Some(_) => return Err(bad("\"params\" must be an object")),
        }
        let fixed_vertices = indices(body.get("fixed_vertices"), vertices, "fixed_vertices")?;
        let fixed_faces = indices(body.get("fixed_faces"), faces, "fixed_faces")?;
        let creases = match body.get("creases") {
            None | Some(Value::Null) => Vec::new(),
            Some(Value::Array(pairs)) => pairs
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let pair = indices(Some(p), vertices, &format!("creases[{i}]"))?;
                    match pair.as_slice() {
                        [a, b] if a != b => Ok([*a, *b]),
                        _ => Err(bad(format!(
                            "creases[{i}]: expected two different vertex indices"
                        ))),
                    }
                })
                .collect::<Result<_, _>>()?,
            Some(_) => return Err(bad("\"creases\" must be an array of vertex pairs")),
        };
        let normal_edits = match body.get("normal_edits") {
            None | Some(Value::Null) => Vec::new(),
            Some(Value::Array(edits)) => edits
                .iter()
                .enumerate()
                .map(|(i, e)| normal_edit(e, faces, i))
                .collect::<Result<_, _>>()?,
            Some(_) => return Err(bad("\"normal_edits\" must be an array")),
        };
        if !normal_edits.is_empty() && *command != "integrate" {
            return Err(bad("normal edits are integrated by the integrate command"));
        }
        let f64 = match body.get("precision").and_then(|p| p.as_str()) {
            None => false,
            Some("f32") => false,
            Some("f64") => true,
            Some(p) => return Err(bad(format!("precision {p:?}: expected f32 or f64"))),
        };
        let generation = body.get("generation").and_then(Value::as_u64);
        Ok(Self {
            command,
            flags,
            fixed_vertices,
            fixed_faces,
            creases,
            normal_edits,
            f64,
            generation,
        })
    }

    /// The command's flags as command-line words.
    pub fn flag_words(&self) -> Vec<String> {
        let mut words = Vec::new();
        for (key, value) in &self.flags {
            words.push(format!("--{key}"));
            if let Some(v) = value {
                words.push(v.clone());
            }
        }
        words
    }
}

fn bad(message: impl Into<String>) -> Reply {
    Reply::error(400, message)
}

/// An array of indices below `count`.
fn indices(value: Option<&Value>, count: usize, what: &str) -> Result<Vec<usize>, Reply> {
    let items = match value {
        None | Some(Value::Null) => return Ok(Vec::new()),
        Some(Value::Array(items)) => items,
        Some(_) => return Err(bad(format!("{what:?} must be an array of indices"))),
    };
    items
        .iter()
        .map(|v| match v.as_u64() {
            Some(i) if (i as usize) < count => Ok(i as usize),
            Some(i) => Err(bad(format!(
                "{what}: index {i} is out of range (the mesh has {count})"
            ))),
            None => Err(bad(format!("{what}: {v} is not an index"))),
        })
        .collect()
}

fn normal_edit(e: &Value, faces: usize, i: usize) -> Result<NormalEdit, Reply> {
    let what = format!("normal_edits[{i}]");
    let e = e
        .as_object()
        .ok_or_else(|| bad(format!("{what}: expected {{faces, axis, angle}}")))?;
    if let Some(k) = e
        .keys()
        .find(|k| !["faces", "axis", "angle"].contains(&k.as_str()))
    {
        return Err(bad(format!("{what}: unknown field {k:?}")));
    }
    let faces = indices(e.get("faces"), faces, &format!("{what}.faces"))?;
    let axis: Vec<f64> = e
        .get("axis")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default();
    let angle = e.get("angle").and_then(Value::as_f64);
    match (axis.as_slice(), angle) {
        ([x, y, z], Some(a))
            if [*x, *y, *z, a].iter().all(|v| v.is_finite())
                && (x * x + y * y + z * z) > 1e-24 =>
        {
            Ok(NormalEdit {
                faces,
                axis: [*x, *y, *z],
                angle_deg: a,
            })
        }
        _ => Err(bad(format!(
            "{what}: expected a non-zero finite \"axis\" [x, y, z] and a finite \"angle\" in degrees"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(json: &str) -> Result<RunRequest, u16> {
        let v: Value = serde_json::from_str(json).unwrap();
        RunRequest::parse(v.as_object().unwrap(), 10, 5, &[]).map_err(|r| r.status)
    }

    #[test]
    fn flags_follow_the_parameters() {
        let r = parse(r#"{"command":"smooth","params":{"steps":10,"nonlinear":true,"weights":"fujiwara","mu":null}}"#).unwrap();
        assert_eq!(
            r.flag_words(),
            ["--nonlinear", "--steps", "10", "--weights", "fujiwara"]
        );
    }

    #[test]
    fn unknown_names_and_bad_indices_are_refused() {
        assert_eq!(
            parse(r#"{"command":"smooth","params":{"output":"x"}}"#).unwrap_err(),
            400
        );
        assert_eq!(parse(r#"{"command":"rm"}"#).unwrap_err(), 400);
        assert_eq!(
            parse(r#"{"command":"smooth","fixed_vertices":[10]}"#).unwrap_err(),
            400
        );
        assert_eq!(
            parse(r#"{"command":"smooth","fixed_faces":[-1]}"#).unwrap_err(),
            400
        );
        assert_eq!(
            parse(r#"{"command":"smooth","creases":[[1,1]]}"#).unwrap_err(),
            400
        );
        assert_eq!(parse(r#"{"command":"smooth","what":1}"#).unwrap_err(), 400);
        assert_eq!(
            parse(
                r#"{"command":"integrate","normal_edits":[{"faces":[0],"axis":[0,0,0],"angle":5}]}"#
            )
            .unwrap_err(),
            400
        );
        assert!(parse(
            r#"{"command":"integrate","normal_edits":[{"faces":[4],"axis":[0,0,1],"angle":5}]}"#
        )
        .is_ok());
    }
}
