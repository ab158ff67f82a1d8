//! The topics of the kinds beside the map, the messages that exist for the viewers, and
//! the JSON Schema of every channel.
//!
//! Like the map's record (see [`crate::record::schema::MapMsg`]), each kind keeps what a
//! message panel shows in a message a viewer cannot miss, and gives every XY plot its x
//! axis on a topic of its own: `/stickslip/portraits` (every point's summary in one
//! message), `/stickslip/basin` (each drawn grid with its value's attractor table),
//! `/stickslip/friction_x` and `/stickslip/uncertainty_x` (the x axis of both partitions'
//! exponents, `/stickslip/uncertainty` and `/stickslip/well_uncertainty`).

use super::basin::AttractorsMsg;
use super::portrait::PortraitMsg;
use crate::record::jsonschema::channels as map_channels;
use crate::record::schema::GridMsg;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

pub const TOPIC_FRICTION: &str = "/stickslip/friction";
pub const TOPIC_ORBIT: &str = "/stickslip/orbit";
pub const TOPIC_PORTRAIT: &str = "/stickslip/portrait";
pub const TOPIC_BASIN: &str = "/stickslip/basin";
pub const TOPIC_ATTRACTORS: &str = "/stickslip/attractors";
pub const TOPIC_UNCERTAINTY: &str = "/stickslip/uncertainty";
/// The uncertainty exponent of the well partition, one beside each `/stickslip/uncertainty`.
pub const TOPIC_WELL_UNCERTAINTY: &str = "/stickslip/well_uncertainty";
pub const TOPIC_PORTRAITS: &str = "/stickslip/portraits";
pub const TOPIC_ORBIT_MELNIKOV: &str = "/stickslip/orbit_melnikov";
pub const TOPIC_MELNIKOV_LINE: &str = "/stickslip/melnikov_line";
pub const TOPIC_FRICTION_X: &str = "/stickslip/friction_x";
pub const TOPIC_UNCERTAINTY_X: &str = "/stickslip/uncertainty_x";
/// An onset map's columns ([`super::onset::OnsetMsg`]), and the x axis of its plot.
pub const TOPIC_ONSET: &str = "/stickslip/onset";
pub const TOPIC_ONSET_X: &str = "/stickslip/onset_x";

/// The x axis of the onset plot (`/stickslip/onset_x`), one beside each column's message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnsetXMsg {
    pub column: u64,
    pub v_star: f64,
}

/// The sweep and its Melnikov threshold (`/stickslip/orbit_melnikov`, log time 0, where a
/// viewer's time axis starts; the orbit messages lie at the log time of their value).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitMelnikovMsg {
    pub parameter: crate::manifest::kinds::Parameter,
    /// The point the sweep holds fixed, e.g. `v_star = 0.11`.
    pub at: String,
    /// Whether the sweep has a threshold to mark (a sweep of gamma): then `gamma_c`.
    pub marked: bool,
    pub gamma_c: f64,
}

/// A vertical line of marks over the sections' range of x at the log time of gamma_c
/// (`/stickslip/melnikov_line`, a sweep of gamma only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MelnikovLineMsg {
    pub x: Vec<f64>,
}

/// Every point's summary in one message (`/stickslip/portraits`, log time 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PortraitsMsg {
    pub points: Vec<PortraitMsg>,
}

/// The x axis of the friction plot (`/stickslip/friction_x`): `y`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionXMsg {
    pub y: Vec<f64>,
}

/// The x axis of the exponent against the swept value (`/stickslip/uncertainty_x`), one
/// beside each `/stickslip/uncertainty` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyXMsg {
    pub k: u64,
    pub value: f64,
}

/// A drawn basin (`/stickslip/basin`, at its value's log time): the grid of attractor
/// ids, and its value's attractor table beside the cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinMsg {
    #[serde(flatten)]
    pub grid: GridMsg,
    pub attractors: AttractorsMsg,
}

/// A JSON schema of an object whose every field is required; `fields` are `(name, type)`
/// with types `number`, `integer`, `string`, `boolean`, or one of these followed by `[]`.
pub fn schema(title: &str, fields: &[(&str, &str)]) -> Value {
    let props: serde_json::Map<String, Value> = fields
        .iter()
        .map(|(name, ty)| {
            let v = match ty.strip_suffix("[]") {
                Some(item) => json!({"type": "array", "items": {"type": item}}),
                None => json!({ "type": ty }),
            };
            ((*name).to_string(), v)
        })
        .collect();
    let required: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
    json!({"title": title, "type": "object", "properties": props, "required": required})
}

pub fn map_schema(topic: &str) -> (&'static str, Value) {
    map_channels()
        .into_iter()
        .find(|(t, _, _)| *t == topic)
        .map(|(_, name, s)| (name, s))
        .expect("the map records this topic")
}

pub fn onset_schema() -> Value {
    let bracket = schema(
        "stickslip.OnsetBracket",
        &[
            ("onset", "string"),
            ("gamma_f_low", "number"),
            ("gamma_f_high", "number"),
            ("ratio_low", "number"),
            ("ratio_high", "number"),
            ("fractal", "boolean[]"),
            ("smooth_above", "integer"),
            ("exponent_from", "number"),
            ("sbb_from", "number"),
            ("ball_from", "number"),
        ],
    );
    let mut s = schema(
        "stickslip.Onset",
        &[
            ("column", "integer"),
            ("v_star", "number"),
            ("gamma_c", "number"),
            ("gamma", "number[]"),
            ("aperiodic", "boolean"),
            ("gamma_a", "number"),
            ("ratio_a", "number"),
        ],
    );
    for p in ["wells", "attractors"] {
        s["properties"][p] = bracket.clone();
        s["required"]
            .as_array_mut()
            .expect("required")
            .push(p.into());
    }
    s
}

pub fn uncertainty_schema() -> Value {
    schema(
        "stickslip.Uncertainty",
        &[
            ("partition", "string"),
            ("k", "integer"),
            ("value", "number"),
            ("v_star", "number"),
            ("gamma", "number"),
            ("lines", "integer"),
            ("trajectories", "integer"),
            ("unsettled", "integer"),
            ("epsilons", "number[]"),
            ("uncertain", "integer[]"),
            ("fraction", "number[]"),
            ("used", "boolean[]"),
            ("local_slope", "number[]"),
            ("fitted", "boolean"),
            ("uncertainty_exponent", "number"),
            ("interval_low", "number"),
            ("interval_high", "number"),
            ("boundary_dimension", "number"),
        ],
    )
}

pub fn portrait_schema() -> Value {
    schema(
        "stickslip.Portrait",
        &[
            ("point", "integer"),
            ("label", "string"),
            ("v_star", "number"),
            ("gamma", "number"),
            ("i", "integer"),
            ("j", "integer"),
            ("class", "string"),
            ("amplitude", "number"),
            ("threshold", "number"),
            ("t_star", "number"),
            ("stick_fraction", "number"),
            ("stick_episodes", "integer"),
            ("period", "integer"),
        ],
    )
}

pub fn attractors_schema() -> Value {
    schema(
        "stickslip.Attractors",
        &[
            ("k", "integer"),
            ("value", "number"),
            ("v_star", "number"),
            ("gamma", "number"),
            ("drawn", "boolean"),
            ("starts", "integer"),
            ("unbounded", "integer"),
            ("unsettled", "integer"),
            ("grid_unsettled", "integer"),
            ("entropy_box", "integer"),
            ("s_b", "number"),
            ("s_bb", "number"),
            ("ball_radius", "integer"),
            ("ball_balls", "integer"),
            ("ball_s_bb", "number"),
            ("ball_sigma", "number"),
            ("ball_test", "string"),
            ("well_s_b", "number"),
            ("well_s_bb", "number"),
            ("well_ball_s_bb", "number"),
            ("well_ball_sigma", "number"),
            ("well_ball_test", "string"),
            ("well_grid_starts", "integer[]"),
            ("id", "integer[]"),
            ("period", "integer[]"),
            ("well", "string[]"),
            ("sticks", "boolean[]"),
            ("grid_starts", "integer[]"),
            ("share", "number[]"),
            ("point_attractor", "integer[]"),
            ("point_x", "number[]"),
            ("point_v", "number[]"),
        ],
    )
}
