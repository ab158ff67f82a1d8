//! What can go wrong reading a manifest, and how a JSON or serde error becomes a message
//! that names the file, the field (by its JSON path) and the position, with a "did you
//! mean" hint for a misspelt key.

use std::path::{Path, PathBuf};

/// What can go wrong reading a manifest. Every variant names the file; the field
/// variants name the JSON path.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("cannot read manifest {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{path} is a directory; give the path of a manifest file such as experiments/fig3.json"
    )]
    IsDirectory { path: PathBuf },
    #[error("{path} is empty; a manifest is a JSON object (see experiments/fig3.json)")]
    Empty { path: PathBuf },
    #[error("{path}: not valid JSON at line {line}, column {column}: {message}")]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: `{field}`: {message}")]
    Field {
        path: PathBuf,
        field: String,
        message: String,
    },
    #[error("{path}: `{field}` = {value} is out of range: {allowed}")]
    Invalid {
        path: PathBuf,
        field: String,
        value: String,
        allowed: String,
    },
}

pub type Result<T, E = ManifestError> = std::result::Result<T, E>;

pub(super) fn line_col(bytes: &[u8], offset: usize) -> (usize, usize) {
    let before = &bytes[..offset.min(bytes.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, column)
}

pub(super) fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// Every key the manifest format knows, for "did you mean" hints.
const KNOWN_KEYS: &[&str] = &[
    "$schema",
    "name",
    "title",
    "description",
    "model",
    "initial",
    "grid",
    "integration",
    "wandering",
    "period",
    "p_max",
    "tolerance",
    "record",
    "a",
    "b",
    "alpha",
    "beta",
    "t0",
    "omega",
    "epsilon",
    "x",
    "v",
    "v_star",
    "gamma",
    "max",
    "n",
    "method",
    "step",
    "t_end",
    "t_transient",
    "delta_rel",
    "stride",
    "points",
    "edge_points",
    "decimate",
    "study",
    "base",
    "claim",
    "text",
    "min_jaccard",
    "variants",
    "label",
    "set",
    "indicators",
    "lyapunov",
    "zero_one",
    "every",
    "threshold",
    "d0",
    "periods",
    "c_values",
    "seed",
    "kind",
    "starts",
    "settle",
    "uncertainty",
    "epsilons",
    "draw",
    "onset",
    "ratio",
    "friction",
    "sweep",
    "parameter",
    "min",
    "at",
    "label",
    "node",
];

pub(super) fn field_error(
    path: &Path,
    e: serde_path_to_error::Error<serde_json::Error>,
) -> ManifestError {
    let at = e.path().to_string();
    let inner = e.inner();
    let mut message = strip_position(&inner.to_string());
    let position = format!(" (line {}, column {})", inner.line(), inner.column());
    let hint = message.strip_prefix("unknown field `").and_then(|rest| {
        let (unknown, tail) = rest.split_once('`')?;
        // serde lists the expected keys as "`a`, `b`"; every other piece is a name.
        let expected: Vec<&str> = tail.split('`').skip(1).step_by(2).collect();
        let pool: &[&str] = if expected.is_empty() {
            KNOWN_KEYS
        } else {
            &expected
        };
        pool.iter()
            .map(|k| (strsim::levenshtein(unknown, k), *k))
            .min()
            .filter(|(d, _)| *d <= 3)
            .map(|(_, k)| format!("; did you mean `{k}`?"))
    });
    message.push_str(&position);
    message.push_str(&hint.unwrap_or_default());
    // A missing key is named by its own path, not by the object that lacks it.
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next())
        .map(str::to_string);
    let field = match (missing, at.as_str()) {
        (Some(name), ".") => name,
        (Some(name), _) => format!("{at}.{name}"),
        (None, ".") => "(top level)".to_string(),
        (None, _) => at,
    };
    ManifestError::Field {
        path: path.into(),
        field,
        message,
    }
}
