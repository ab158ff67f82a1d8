//! `stickslip explain A B`: whether two manifests, or a manifest and a results file, share
//! a key, and if not, which resolved fields differ and whether the engine does.

use crate::experiment::Kind;
use crate::kinds::map::Map;
use crate::manifest::{Config, Experiment, Manifest, ManifestError, ENGINE};
use crate::record::{self, RecordError};
use crate::run::figure_shard::read_shard;
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ExplainError {
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a stickslip results file ({source})", path.display())]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error("{}: a study stands for several keys ({keys}); explain takes a manifest or a results file", path.display())]
    Study { path: PathBuf, keys: String },
    #[error("{}: a {kind} manifest (key {key}); explain compares map manifests and their results files", path.display())]
    Kind {
        path: PathBuf,
        kind: String,
        key: String,
    },
    #[error("writing output: {0}")]
    Out(#[from] std::io::Error),
}

pub type Result<T, E = ExplainError> = std::result::Result<T, E>;

/// One side of the comparison, with what decides its key.
pub struct Side {
    pub path: PathBuf,
    pub what: &'static str,
    pub key: String,
    pub engine: String,
    pub config: Config,
}

/// A manifest, or a results file (`.mcap`: a whole record or a shard).
pub fn load(path: &Path) -> Result<Side> {
    if path.extension().is_some_and(|e| e == "mcap") {
        let bytes = std::fs::read(path).map_err(|source| ExplainError::Io {
            path: path.into(),
            source,
        })?;
        let (key, engine, config, what) = match record::read(&bytes) {
            Ok(r) => (r.key, r.engine, r.config, "results file"),
            Err(first) => match read_shard::<Map>(&bytes) {
                Ok(s) => (s.key, s.engine, s.config, "shard file"),
                Err(_) => {
                    return Err(ExplainError::Record {
                        path: path.into(),
                        source: first,
                    })
                }
            },
        };
        return Ok(Side {
            path: path.into(),
            what,
            key,
            engine,
            config,
        });
    }
    let m = match Experiment::load(path)? {
        Experiment::Kind(file) if file.kind == Map::NAME => {
            Manifest::parse(&file.path, file.text.as_bytes())?
        }
        Experiment::Kind(file) => {
            struct Key;
            impl crate::kinds::OnFigure for Key {
                type Out = String;
                fn on<K: Kind>(self, fig: crate::experiment::Figure<K>) -> String {
                    fig.key()
                }
            }
            return Err(ExplainError::Kind {
                path: path.into(),
                key: crate::kinds::with_figure(&file, Key)?,
                kind: file.kind,
            });
        }
        Experiment::Study(s) => {
            return Err(ExplainError::Study {
                path: path.into(),
                keys: s
                    .variants
                    .iter()
                    .map(|v| format!("{} {}", v.manifest.key(), v.label))
                    .collect::<Vec<_>>()
                    .join("; "),
            })
        }
    };
    Ok(Side {
        path: path.into(),
        what: "manifest",
        key: m.key(),
        engine: ENGINE.to_string(),
        config: m.config,
    })
}

/// The dotted paths at which `a` and `b` differ, with both values (`None`: absent).
pub fn differences(a: &Value, b: &Value) -> Vec<(String, Option<Value>, Option<Value>)> {
    fn walk(
        at: &str,
        a: Option<&Value>,
        b: Option<&Value>,
        out: &mut Vec<(String, Option<Value>, Option<Value>)>,
    ) {
        match (a, b) {
            (Some(Value::Object(x)), Some(Value::Object(y))) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let p = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    walk(&p, x.get(k), y.get(k), out);
                }
            }
            (x, y) if x != y => out.push((at.to_string(), x.cloned(), y.cloned())),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", Some(a), Some(b), &mut out);
    out
}

/// Write the explanation of `a` against `b` to `out`.
pub fn explain(a: &Side, b: &Side, out: &mut dyn Write) -> Result<()> {
    for (name, s) in [("A", a), ("B", b)] {
        writeln!(
            out,
            "{name}: {} ({}), key {}",
            s.path.display(),
            s.what,
            s.key
        )?;
    }
    if a.key == b.key {
        writeln!(
            out,
            "Same key: the same resolved config and the same engine ({}), so they share results/{}.mcap.",
            a.engine, a.key
        )?;
        return Ok(());
    }
    writeln!(out, "The keys differ.")?;
    let diffs = differences(
        &serde_json::to_value(&a.config).expect("a config serialises"),
        &serde_json::to_value(&b.config).expect("a config serialises"),
    );
    let show = |v: &Option<Value>| {
        v.as_ref()
            .map(|v| v.to_string())
            .unwrap_or_else(|| "(absent)".into())
    };
    if diffs.is_empty() {
        writeln!(out, "The resolved configs are equal.")?;
    } else {
        writeln!(out, "Resolved fields that differ ({}):", diffs.len())?;
        for (p, x, y) in &diffs {
            writeln!(out, "  {p}: {} in A, {} in B", show(x), show(y))?;
        }
    }
    if a.engine == b.engine {
        writeln!(out, "The engine is the same ({}).", a.engine)?;
    } else {
        writeln!(
            out,
            "The engine differs: {} in A, {} in B (the code or a dependency that decides what a run records changed, so the results are computed again).",
            a.engine, b.engine
        )?;
    }
    Ok(())
}
