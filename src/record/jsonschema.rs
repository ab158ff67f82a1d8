//! The JSON Schema of every channel, kept to what Lichtblick's strict parser accepts (see
//! [`super::schema`]): each object has `"type": "object"` and `"properties"`, each
//! property exactly one type.

use super::schema::*;
use serde_json::{json, Map, Value};

fn num() -> Value {
    json!({"type": "number"})
}
fn int() -> Value {
    json!({"type": "integer", "minimum": 0})
}
fn boolean() -> Value {
    json!({"type": "boolean"})
}
fn string() -> Value {
    json!({"type": "string"})
}
fn object(title: &str, props: &[(&str, Value)]) -> Value {
    let mut p = Map::new();
    for (k, v) in props {
        p.insert((*k).to_string(), v.clone());
    }
    let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    json!({"title": title, "type": "object", "properties": p, "required": required})
}
fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

/// [`channels`] for a record of `config`: the point schema lists the indicator fields
/// the manifest asks for (a point may lack them only when its trajectory left every bound).
pub fn channels_for(config: &crate::manifest::Config) -> Vec<(&'static str, &'static str, Value)> {
    let mut point = point_schema();
    if let Some(ind) = &config.indicators {
        let mut extra: Vec<(&str, Value)> = Vec::new();
        if ind.lyapunov.is_some() {
            extra.push(("lyapunov", num()));
            extra.push(("lyapunov_chaotic", boolean()));
            if config.method() == crate::integrate::Method::Rk4 {
                extra.push(("lyapunov_d0_small", num()));
                extra.push(("lyapunov_d0_large", num()));
            }
        }
        if ind.zero_one.is_some() {
            extra.push(("k01", num()));
            extra.push(("k01_chaotic", boolean()));
        }
        for (k, v) in extra {
            point["properties"][k] = v;
        }
    }
    channels_with(point)
}

/// `(topic, schema name, schema)` for every channel, in channel-id order.
pub fn channels() -> Vec<(&'static str, &'static str, Value)> {
    channels_with(point_schema())
}

fn point_schema() -> Value {
    object(
        "stickslip.Point",
        &[
            ("point", int()),
            ("i", int()),
            ("j", int()),
            ("v_star", num()),
            ("gamma", num()),
            ("class", string()),
            ("class_id", int()),
            ("chaotic", boolean()),
            ("diverged", boolean()),
            ("t_star", num()),
            ("amplitude", num()),
            ("max_separation", num()),
            ("threshold", num()),
            ("gamma_melnikov", num()),
            ("above_melnikov", boolean()),
            ("recorded", boolean()),
            ("stick_fraction", num()),
            ("stick_episodes", int()),
            ("period", int()),
            ("chaos_type", string()),
        ],
    )
}

fn channels_with(point: Value) -> Vec<(&'static str, &'static str, Value)> {
    let trajectory = object(
        "stickslip.Trajectory",
        &[
            ("point", int()),
            ("i", int()),
            ("j", int()),
            ("k", int()),
            ("t", num()),
            ("x", num()),
            ("v", num()),
            ("x_neighbour", num()),
            ("v_neighbour", num()),
            ("separation", num()),
            ("threshold", num()),
            ("observed", boolean()),
        ],
    );
    let poincare = object(
        "stickslip.Poincare",
        &[
            ("point", int()),
            ("i", int()),
            ("j", int()),
            ("m", int()),
            ("t", num()),
            ("x", num()),
            ("v", num()),
            ("x_neighbour", num()),
            ("v_neighbour", num()),
        ],
    );
    let section = object(
        "stickslip.Section",
        &[
            ("point", int()),
            ("i", int()),
            ("j", int()),
            ("m", array(int())),
            ("t", array(num())),
            ("x", array(num())),
            ("v", array(num())),
            ("x_neighbour", array(num())),
            ("v_neighbour", array(num())),
        ],
    );
    let melnikov = object(
        "stickslip.Melnikov",
        &[
            ("v_star", array(num())),
            ("gamma_c", array(num())),
            ("cusp_v_star", num()),
            ("gamma_c_at_cusp", num()),
        ],
    );
    let samples = object(
        "stickslip.Samples",
        &[
            ("k", int()),
            ("t", num()),
            ("observed", boolean()),
            (
                "points",
                array(object(
                    "stickslip.SamplePoint",
                    &[
                        ("point", int()),
                        ("separation", num()),
                        ("threshold", num()),
                        ("x", num()),
                        ("v", num()),
                        ("v_neighbour", num()),
                    ],
                )),
            ),
        ],
    );
    let samples_x = object(
        "stickslip.SamplesX",
        &[
            ("k", int()),
            ("observed", boolean()),
            (
                "points",
                array(object(
                    "stickslip.SamplePointX",
                    &[("point", int()), ("x", num()), ("x_neighbour", num())],
                )),
            ),
        ],
    );
    let section_x = object(
        "stickslip.SectionX",
        &[
            ("point", int()),
            ("x", array(num())),
            ("x_neighbour", array(num())),
        ],
    );
    let melnikov_x = object("stickslip.MelnikovX", &[("v_star", array(num()))]);
    let mut map = grid_schema();
    map["properties"]["recorded"] = array(point.clone());
    map["required"]
        .as_array_mut()
        .expect("required")
        .push("recorded".into());
    vec![
        (TOPIC_POINT, "stickslip.Point", point),
        (TOPIC_MAP, "foxglove.Grid", map),
        (TOPIC_MELNIKOV, "stickslip.Melnikov", melnikov),
        (TOPIC_TRAJECTORY, "stickslip.Trajectory", trajectory),
        (TOPIC_POINCARE, "stickslip.Poincare", poincare),
        (TOPIC_SECTION, "stickslip.Section", section),
        (TOPIC_SAMPLES, "stickslip.Samples", samples),
        (TOPIC_SAMPLES_X, "stickslip.SamplesX", samples_x),
        (TOPIC_SECTION_X, "stickslip.SectionX", section_x),
        (TOPIC_MELNIKOV_X, "stickslip.MelnikovX", melnikov_x),
    ]
}

/// The JSON Schema of `foxglove.Grid` ([`GridMsg`]).
pub fn grid_schema() -> Value {
    let xyz = |t: &str| object(t, &[("x", num()), ("y", num()), ("z", num())]);
    object(
        "foxglove.Grid",
        &[
            (
                "timestamp",
                object("time", &[("sec", int()), ("nsec", int())]),
            ),
            ("frame_id", string()),
            (
                "pose",
                object(
                    "foxglove.Pose",
                    &[
                        ("position", xyz("foxglove.Vector3")),
                        (
                            "orientation",
                            object(
                                "foxglove.Quaternion",
                                &[("x", num()), ("y", num()), ("z", num()), ("w", num())],
                            ),
                        ),
                    ],
                ),
            ),
            ("column_count", int()),
            (
                "cell_size",
                object("foxglove.Vector2", &[("x", num()), ("y", num())]),
            ),
            ("row_stride", int()),
            ("cell_stride", int()),
            (
                "fields",
                array(object(
                    "foxglove.PackedElementField",
                    &[("name", string()), ("offset", int()), ("type", int())],
                )),
            ),
            (
                "data",
                json!({"type": "string", "contentEncoding": "base64"}),
            ),
        ],
    )
}
