//! Where a recorded part (or message) and its recomputation differ, leaf by leaf: what
//! `verify` reports, and what a kind's [`super::Kind::check_more`] gives back.

use serde_json::Value;

/// One field of one point or part that the file and the recomputation disagree on.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// What differs: `point (10, 60) (id 2369)`, or `part up` of a kind.
    pub unit: String,
    /// The field, e.g. `class`, `trajectory k=40: x` or `k=3: x[12]`.
    pub field: String,
    pub recorded: String,
    pub recomputed: String,
}

/// Every leaf in which two serialised values differ, each named by its path under
/// `prefix` (`x[3]`, `summary.class`); arrays of other lengths are one difference.
/// Leaves are compared by their JSON text, so floats are compared bit for bit.
pub fn diff_values(prefix: &str, a: &Value, b: &Value, out: &mut Vec<(String, String, String)>) {
    let join = |key: &str| match prefix {
        "" => key.to_string(),
        p if key.starts_with('[') => format!("{p}{key}"),
        p => format!("{p}.{key}"),
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => diff_values(&join(k), p, q, out),
                    (p, q) => out.push((join(k), show(p), show(q))),
                }
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (k, (p, q)) in x.iter().zip(y).enumerate() {
                diff_values(&join(&format!("[{k}]")), p, q, out);
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            out.push((join("length"), x.len().to_string(), y.len().to_string()))
        }
        (p, q) if text(p) != text(q) => out.push((prefix.to_string(), text(p), text(q))),
        _ => {}
    }
}

/// A leaf's JSON text: floats in their shortest round-trip form, so that two leaves with
/// other bits (0.0 and -0.0 included, which `==` takes as equal) have other texts.
fn text(v: &Value) -> String {
    v.to_string()
}

fn show(v: Option<&Value>) -> String {
    v.map_or("(absent)".to_string(), |v| v.to_string())
}

/// Every field in which two messages differ, each named `prefix: field` (or `field`
/// without a prefix), as differences of `unit`.
pub fn diff_fields<T: serde::Serialize>(
    unit: &str,
    prefix: &str,
    recorded: &T,
    recomputed: &T,
) -> Vec<Difference> {
    let a = serde_json::to_value(recorded).expect("a message serialises");
    let b = serde_json::to_value(recomputed).expect("a message serialises");
    let mut found = Vec::new();
    diff_values("", &a, &b, &mut found);
    found
        .into_iter()
        .map(|(field, recorded, recomputed)| Difference {
            unit: unit.to_string(),
            field: match prefix {
                "" => field,
                p => format!("{p}: {field}"),
            },
            recorded,
            recomputed,
        })
        .collect()
}
