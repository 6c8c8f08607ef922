//! What the page asks for, checked against a typed table of knobs and
//! turned into a command line.
//!
//! A request names a command (`smooth`, `denoise`, `integrate`), its
//! parameters by their long flag names (`{"steps": 10, "weights":
//! "fujiwara", "nonlinear": true}`), and the picked sets: fixed vertices,
//! faces whose normals are fixed, crease edges, and rotations of face
//! normals for shape design. Every parameter is a knob of [`KNOBS`] with a
//! type: a choice among the CLI's own values, a switch (true/false), an
//! integer or a real number within a documented range, or a list of real
//! numbers. A value of the wrong type or out of range is refused (400)
//! before anything runs, and a checked value becomes one command-line word
//! `--flag=VALUE`, so no value can ever be read as a flag of its own. There
//! are no file-valued knobs: the files (input, output, index files of the
//! picked sets) are the studio's to name. The command line is then parsed
//! by the CLI's own parser, so the values are checked once more exactly as
//! on the command line. The page builds its controls from the same table
//! (`GET /api/knobs`, [`knobs_json`]).

use super::http::Reply;
use serde_json::{Map, Value};

/// What a knob's value is.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// One of the CLI's values for the flag (read from its parser).
    Choice,
    /// On or off (a flag without a value).
    Switch,
    /// An integer in `min..=max`; the page's slider spans `slider`.
    Integer {
        min: i64,
        max: i64,
        slider: (i64, i64),
    },
    /// A finite real number in `min..=max`; the page's slider spans
    /// `slider` in steps of `step`.
    Real {
        min: f64,
        max: f64,
        slider: (f64, f64),
        step: f64,
    },
    /// Up to `max_len` finite real numbers, each in `min..=max`.
    Reals { min: f64, max: f64, max_len: usize },
}

/// One parameter the page may set.
#[derive(Debug, Clone, Copy)]
pub struct Knob {
    /// The long flag, as on the command line.
    pub flag: &'static str,
    /// What the page shows.
    pub label: &'static str,
    pub kind: Kind,
}

const fn choice(flag: &'static str, label: &'static str) -> Knob {
    Knob {
        flag,
        label,
        kind: Kind::Choice,
    }
}

const fn switch(flag: &'static str, label: &'static str) -> Knob {
    Knob {
        flag,
        label,
        kind: Kind::Switch,
    }
}

/// A count: at least `min`, at most `max` (the studio's bound; the CLI's
/// own is larger where it has one), slider up to `slider`.
const fn count(flag: &'static str, label: &'static str, min: i64, max: i64, slider: i64) -> Knob {
    Knob {
        flag,
        label,
        kind: Kind::Integer {
            min,
            max,
            slider: (min, slider),
        },
    }
}

const fn real(
    flag: &'static str,
    label: &'static str,
    (min, max): (f64, f64),
    slider: (f64, f64),
    step: f64,
) -> Knob {
    Knob {
        flag,
        label,
        kind: Kind::Real {
            min,
            max,
            slider,
            step,
        },
    }
}

const fn reals(flag: &'static str, label: &'static str) -> Knob {
    Knob {
        flag,
        label,
        kind: Kind::Reals {
            min: -10.0,
            max: 10.0,
            max_len: MAX_STEPS as usize,
        },
    }
}

/// The most steps of any filter the studio runs (a run also has a time
/// budget: `meshfilter studio --time-limit`).
pub const MAX_STEPS: i64 = 10_000;
/// The most rounds of `denoise`.
pub const MAX_ROUNDS: i64 = 1_000;
/// Step sizes λ, μ of a Laplacian step.
const STEP_SIZE: (f64, f64) = (-10.0, 10.0);
/// Scales in mean edge lengths, ranges of normal differences.
const SCALE: (f64, f64) = (1e-6, 1e3);
/// Weights of a term of the exact solve.
const WEIGHT: (f64, f64) = (0.0, 1e6);

/// The crease angle of `smooth` and `denoise`, in degrees.
const CREASE_ANGLE: Knob = real(
    "crease-angle",
    "crease angle (°)",
    (0.0, 180.0),
    (1.0, 90.0),
    1.0,
);

/// The commands the studio runs, and the knobs the page may set on each.
pub const KNOBS: [(&str, &[Knob]); 3] = [
    (
        "smooth",
        &[
            choice("filter", "filter"),
            real("lambda", "λ", STEP_SIZE, (0.01, 1.0), 0.01),
            real("mu", "μ", STEP_SIZE, (-1.0, -0.01), 0.01),
            real("pass-band", "pass band k_PB", (0.0, 2.0), (0.01, 1.0), 0.01),
            count("steps", "steps", 0, MAX_STEPS, 200),
            reals("lambdas", "step sizes (list)"),
            choice("window", "sinc window"),
            choice("weights", "weights"),
            switch("nonlinear", "non-linear"),
            count(
                "refresh-every",
                "refresh every (non-linear)",
                1,
                MAX_STEPS,
                20,
            ),
            choice("boundary", "boundary"),
            CREASE_ANGLE,
        ],
    ),
    (
        "denoise",
        &[
            choice("preset", "preset"),
            choice("normal-filter", "normal filter"),
            count("normal-steps", "normal steps", 0, MAX_STEPS, 100),
            real("normal-lambda", "normal λ", STEP_SIZE, (0.01, 1.0), 0.01),
            real("normal-mu", "normal μ", STEP_SIZE, (-1.0, -0.01), 0.01),
            reals("normal-lambdas", "normal step sizes (list)"),
            choice("normal-weights", "normal weights"),
            real("spatial-sigma", "spatial σ", SCALE, (0.1, 5.0), 0.1),
            real("range-sigma", "range σ", SCALE, (0.05, 2.0), 0.05),
            choice("neighbours", "neighbours"),
            real(
                "radius",
                "radius (mean edge lengths)",
                (0.0, 100.0),
                (0.5, 5.0),
                0.1,
            ),
            choice("vertex-filter", "vertex filter"),
            count("vertex-steps", "vertex steps", 0, MAX_STEPS, 100),
            real("vertex-lambda", "vertex λ", STEP_SIZE, (0.01, 1.0), 0.01),
            real("vertex-mu", "vertex μ", STEP_SIZE, (-1.0, -0.01), 0.01),
            reals("vertex-lambdas", "vertex step sizes (list)"),
            choice("boundary", "boundary"),
            count("presmooth-boundary", "presmooth boundary", 0, MAX_STEPS, 10),
            choice("presmooth-filter", "presmooth filter"),
            count(
                "presmooth-steps",
                "presmooth steps (whole mesh)",
                0,
                MAX_STEPS,
                20,
            ),
            CREASE_ANGLE,
            choice("integrate", "integrate"),
            choice("vertex-update", "vertex update"),
            count("rounds", "rounds", 1, MAX_ROUNDS, 30),
            real("fidelity", "fidelity (solve)", WEIGHT, (0.0, 1.0), 0.01),
            choice("solver", "solver (solve)"),
            real("rigidity", "rigidity (solve)", WEIGHT, (0.0, 1.0), 0.001),
            switch("fix-boundary-faces", "hold the boundary faces' normals"),
            switch("allow-flips", "allow flipped faces"),
        ],
    ),
    (
        "integrate",
        &[
            choice("integrate", "integrate"),
            real("fidelity", "fidelity", WEIGHT, (0.0, 1.0), 0.001),
            real("rigidity", "rigidity", WEIGHT, (0.0, 1.0), 0.001),
            choice("solver", "solver"),
            count("steps", "steps (steps only)", 0, MAX_STEPS, 200),
            real("lambda", "λ (steps only)", STEP_SIZE, (0.01, 1.0), 0.01),
            choice("boundary", "boundary"),
        ],
    ),
];

/// The values the CLI's parser accepts for `--flag` of `command`, in its
/// order (empty for a flag that takes any value).
pub fn choices(command: &str, flag: &str) -> Vec<String> {
    use clap::CommandFactory;
    let cli = crate::args::Cli::command();
    cli.find_subcommand(command)
        .and_then(|c| c.get_arguments().find(|a| a.get_long() == Some(flag)))
        .map(|a| {
            a.get_possible_values()
                .iter()
                .filter(|v| !v.is_hide_set())
                .map(|v| v.get_name().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// The knob table as the page reads it (`GET /api/knobs`): per command, a
/// list of `{flag, label, kind, ...}` with `options` for a choice ("" is
/// the command's default), `min`, `max`, `step` for a slider and `limit`
/// for the range the server accepts.
pub fn knobs_json() -> Value {
    let mut out = Map::new();
    for (command, knobs) in KNOBS {
        let list: Vec<Value> = knobs
            .iter()
            .map(|k| {
                let mut v = serde_json::json!({ "flag": k.flag, "label": k.label });
                // The library's own line on the knob and its default.
                if command == "denoise" {
                    if let Some(lib) =
                        meshfilter::denoise::request::knob_named(&k.flag.replace('-', "_"))
                    {
                        v["help"] =
                            meshfilter::denoise::knob_help(lib.name, crate::args::flag).into();
                    }
                }
                match k.kind {
                    Kind::Choice => {
                        let mut options = vec![String::new()];
                        options.extend(choices(command, k.flag));
                        v["kind"] = "select".into();
                        v["options"] = options.into();
                    }
                    Kind::Switch => v["kind"] = "bool".into(),
                    Kind::Integer { min, max, slider } => {
                        v["kind"] = "number".into();
                        v["integer"] = true.into();
                        v["min"] = slider.0.into();
                        v["max"] = slider.1.into();
                        v["step"] = 1.into();
                        v["limit"] = serde_json::json!([min, max]);
                    }
                    Kind::Real {
                        min,
                        max,
                        slider,
                        step,
                    } => {
                        v["kind"] = "number".into();
                        v["min"] = slider.0.into();
                        v["max"] = slider.1.into();
                        v["step"] = step.into();
                        v["limit"] = serde_json::json!([min, max]);
                    }
                    Kind::Reals { min, max, max_len } => {
                        v["kind"] = "list".into();
                        v["limit"] = serde_json::json!([min, max]);
                        v["max_len"] = max_len.into();
                    }
                }
                v
            })
            .collect();
        out.insert(command.to_string(), list.into());
    }
    Value::Object(out)
}

/// `value` checked against `knob`: the one command-line word it becomes
/// (`--flag` or `--flag=VALUE`), or `None` for "the command's default"
/// (null, false, "").
fn word(command: &str, knob: &Knob, value: &Value) -> Result<Option<String>, Reply> {
    let flag = knob.flag;
    let wrong = |expected: String| {
        bad(format!(
            "parameter {flag:?} of {command}: expected {expected}, got {value}"
        ))
    };
    if value.is_null() {
        return Ok(None);
    }
    let text = match knob.kind {
        Kind::Choice => {
            let options = choices(command, flag);
            match value.as_str() {
                Some("") => return Ok(None),
                Some(s) if options.iter().any(|o| o == s) => s.to_string(),
                _ => return Err(wrong(format!("one of {}", options.join(", ")))),
            }
        }
        Kind::Switch => match value.as_bool() {
            Some(true) => return Ok(Some(format!("--{flag}"))),
            Some(false) => return Ok(None),
            None => return Err(wrong("true or false".into())),
        },
        Kind::Integer { min, max, .. } => match value.as_i64() {
            Some(n) if (min..=max).contains(&n) => n.to_string(),
            _ => return Err(wrong(format!("an integer from {min} to {max}"))),
        },
        Kind::Real { min, max, .. } => match value.as_f64() {
            Some(x) if x.is_finite() && (min..=max).contains(&x) => x.to_string(),
            _ => return Err(wrong(format!("a number from {min} to {max}"))),
        },
        Kind::Reals { min, max, max_len } => {
            let expected = || format!("a list of 1 to {max_len} numbers from {min} to {max}");
            let items = value.as_array().ok_or_else(|| wrong(expected()))?;
            if items.is_empty() || items.len() > max_len {
                return Err(wrong(expected()));
            }
            let mut parts = Vec::with_capacity(items.len());
            for item in items {
                match item.as_f64() {
                    Some(x) if x.is_finite() && (min..=max).contains(&x) => {
                        parts.push(x.to_string())
                    }
                    _ => return Err(wrong(expected())),
                }
            }
            parts.join(",")
        }
    };
    Ok(Some(format!("--{flag}={text}")))
}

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
    /// The checked parameters as command-line words (`--flag` or
    /// `--flag=VALUE`, one word each), by flag name (so a state gives one
    /// command line whatever order the page lists it in).
    pub flags: Vec<String>,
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
        let (command, knobs) = KNOBS.iter().find(|(c, _)| *c == name).ok_or_else(|| {
            bad(format!(
                "unknown command {name:?} (expected smooth, denoise or integrate)"
            ))
        })?;
        let mut flags = Vec::new();
        match body.get("params") {
            None | Some(Value::Null) => {}
            Some(Value::Object(params)) => {
                for (key, value) in params {
                    let Some(knob) = knobs.iter().find(|k| k.flag == key) else {
                        let known: Vec<&str> = knobs.iter().map(|k| k.flag).collect();
                        return Err(bad(format!(
                            "unknown parameter {key:?} for {command} (known: {})",
                            known.join(", ")
                        )));
                    };
                    flags.extend(word(command, knob, value)?);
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
        self.flags.clone()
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
    fn the_studio_has_every_knob_of_the_library_and_no_other() {
        let studio: Vec<String> = KNOBS
            .iter()
            .find(|(c, _)| *c == "denoise")
            .unwrap()
            .1
            .iter()
            .map(|k| k.flag.replace('-', "_"))
            .collect();
        let library: Vec<String> = meshfilter::denoise::KNOBS
            .iter()
            .map(|k| k.name.to_string())
            .collect();
        for k in &library {
            assert!(studio.contains(k), "the studio has no control for {k}");
        }
        for k in &studio {
            assert!(library.contains(k), "{k} is not a knob of the library");
        }
    }

    #[test]
    fn flags_follow_the_parameters() {
        let r = parse(r#"{"command":"smooth","params":{"steps":10,"nonlinear":true,"weights":"fujiwara","mu":null}}"#).unwrap();
        assert_eq!(
            r.flag_words(),
            ["--nonlinear", "--steps=10", "--weights=fujiwara"]
        );
    }

    #[test]
    fn a_value_never_becomes_a_flag_of_its_own() {
        // The attacks of issue 37: a switch's string value, a choice's
        // value that is a flag, a number given as text.
        for body in [
            r#"{"command":"smooth","params":{"nonlinear":"--fix=/etc/passwd"}}"#,
            r#"{"command":"smooth","params":{"weights":"--fix=/dev/zero"}}"#,
            r#"{"command":"smooth","params":{"filter":"taubin --output-format=stl"}}"#,
            r#"{"command":"smooth","params":{"steps":"10"}}"#,
            r#"{"command":"smooth","params":{"steps":1e9}}"#,
            r#"{"command":"smooth","params":{"steps":-1}}"#,
            r#"{"command":"smooth","params":{"steps":2.5}}"#,
            r#"{"command":"smooth","params":{"lambda":"0.5 --fix /etc/passwd"}}"#,
            r#"{"command":"smooth","params":{"lambdas":["--fix"]}}"#,
            r#"{"command":"smooth","params":{"lambdas":[]}}"#,
            r#"{"command":"denoise","params":{"rounds":100000000}}"#,
            r#"{"command":"denoise","params":{"fix":"/etc/passwd"}}"#,
            r#"{"command":"denoise","params":{"output-format":"stl"}}"#,
        ] {
            assert_eq!(parse(body).unwrap_err(), 400, "{body}");
        }
        let r =
            parse(r#"{"command":"smooth","params":{"lambdas":[0.5,-0.53],"mu":-0.6}}"#).unwrap();
        assert_eq!(r.flag_words(), ["--lambdas=0.5,-0.53", "--mu=-0.6"]);
    }

    #[test]
    fn every_knob_is_a_flag_of_its_command_and_every_choice_parses() {
        use clap::CommandFactory;
        let cli = crate::args::Cli::command();
        for (command, knobs) in KNOBS {
            let sub = cli.find_subcommand(command).unwrap();
            for knob in knobs {
                let arg = sub
                    .get_arguments()
                    .find(|a| a.get_long() == Some(knob.flag))
                    .unwrap_or_else(|| panic!("{command} has no --{}", knob.flag));
                let values = choices(command, knob.flag);
                match knob.kind {
                    Kind::Choice => assert!(!values.is_empty(), "--{} has no values", knob.flag),
                    _ => assert!(values.is_empty() || matches!(knob.kind, Kind::Switch)),
                }
                assert!(!arg.is_hide_set(), "--{}", knob.flag);
            }
        }
        let json = knobs_json();
        assert_eq!(json["smooth"][0]["flag"], "filter");
        assert_eq!(json["smooth"][0]["options"][0], "");
        assert!(json["denoise"]
            .as_array()
            .unwrap()
            .iter()
            .any(|k| k["flag"] == "preset"
                && k["options"].as_array().unwrap().contains(&"cad".into())));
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
