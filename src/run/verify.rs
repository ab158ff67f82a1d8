//! `stickslip verify`: trust a result someone else computed by recomputing a sample of it.
//!
//! A record's CRCs, key and config catch damage, not a wrong result: a file rewritten with
//! every verdict flipped and valid CRCs passes them. Every point is deterministic, so a
//! sample of points can be recomputed with this binary and compared with what the file
//! says, field by field and bit for bit. The sample is drawn from a seeded ChaCha8 stream;
//! [`DEFAULT_SAMPLE`] points catch a file with 1% of its points forged with probability at
//! least 99%. The file is only read.

use crate::classify::{classify_batch, Verdict, Workspace, LANES};
use crate::manifest::{Config, ENGINE};
use crate::record::schema::PointMsg;
use crate::record::{self, RecordError};
use crate::replay::{trace_batch, Trace, TRACE_POINTS};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The smallest n with 1 - 0.99^n >= 0.99: a sample of this many points includes one of
/// the forged points of a file with 1% of them forged with probability at least 99%.
pub const DEFAULT_SAMPLE: usize = 459;

#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a whole stickslip record ({source})", path.display())]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error("{}: its key {recorded} is not the key of its config under this binary ({this}, engine {engine}): it was computed by another engine or its config was changed, so it cannot be checked bit for bit; recompute it with `stickslip run --force`", path.display())]
    Key {
        path: PathBuf,
        recorded: String,
        this: String,
        engine: &'static str,
    },
    #[error("{}: a `{kind}` record; verify checks a map's results file or shard file", path.display())]
    Kind { path: PathBuf, kind: String },
}

/// One field of one point that the file and the recomputation disagree on.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    pub point: usize,
    pub node: (usize, usize),
    pub field: String,
    pub recorded: String,
    pub recomputed: String,
}

/// What a verify found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Points recomputed, of the points the file holds.
    pub checked: usize,
    pub points: usize,
    /// Of the points checked, the recorded ones whose trajectories and section were
    /// replayed and compared too (map results files only).
    pub traced: usize,
    pub differences: Vec<Difference>,
    pub seconds: f64,
}

/// `n` distinct indices of `0..len` (all of them when `n >= len`), sorted, from a ChaCha8
/// stream seeded with `seed` (a partial Fisher-Yates shuffle).
pub fn sample(len: usize, n: usize, seed: u64) -> Vec<usize> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut all: Vec<usize> = (0..len).collect();
    let n = n.min(len);
    for k in 0..n {
        let pick = k + (rng.next_u64() % (len - k) as u64) as usize;
        all.swap(k, pick);
    }
    let mut out = all[..n].to_vec();
    out.sort_unstable();
    out
}

/// The verdicts of `ids` recomputed with this binary (indicators included).
fn recompute(config: &Config, ids: &[usize]) -> Vec<Verdict> {
    use rayon::prelude::*;
    let grid = config.grid();
    let problem = config.problem();
    let indicators = config
        .indicators
        .map(|spec| crate::indicators::Prepared::new(&problem, spec));
    ids.par_chunks(LANES)
        .map_init(
            || Workspace::new(&problem.time),
            |ws, chunk| {
                let pts: Vec<_> = chunk.iter().map(|&id| grid.point(id)).collect();
                let mut v = classify_batch(&problem, &pts, ws);
                if let Some(ind) = &indicators {
                    for (v, values) in v.iter_mut().zip(ind.values(&problem, &pts)) {
                        v.indicators = values;
                    }
                }
                v
            },
        )
        .flatten_iter()
        .collect()
}

/// The recorded points `(id, amplitude)` replayed with this binary (the amplitude is the
/// recomputed verdict's), their trajectory and stroboscopic samples compared message by
/// message with the file's.
fn compare_traces(
    bytes: &[u8],
    config: &Config,
    points: &[(usize, f64)],
) -> Result<Vec<Difference>, RecordError> {
    use crate::record::write::{poincare_msg, trajectory_msg};
    use rayon::prelude::*;
    let ids: std::collections::BTreeSet<u64> = points.iter().map(|&(id, _)| id as u64).collect();
    let mut recorded = record::read::point_traces(bytes, &ids)?;
    let grid = config.grid();
    let problem = config.problem();
    let (alpha, k_transient) = (config.wandering.alpha, config.time_grid().k_transient);
    let traces: Vec<(usize, f64, Trace)> = points
        .par_chunks(TRACE_POINTS)
        .flat_map_iter(|chunk| {
            let items: Vec<_> = chunk.iter().map(|&(id, a)| (grid.point(id), a)).collect();
            let traces = trace_batch(&problem, &items, config.record.decimate);
            chunk.iter().zip(traces).map(|(&(id, a), t)| (id, a, t))
        })
        .collect();
    let mut out = Vec::new();
    for (id, amplitude, tr) in traces {
        let (i, j) = grid.ij(id);
        let ij = (i as u64, j as u64);
        let (old_samples, old_strobes) = recorded.remove(&(id as u64)).unwrap_or_default();
        let samples: Vec<_> = tr
            .samples
            .iter()
            .map(|s| trajectory_msg(id as u64, ij, s, alpha * amplitude, k_transient))
            .collect();
        let strobes: Vec<_> = tr
            .strobes
            .iter()
            .map(|s| poincare_msg(id as u64, ij, s))
            .collect();
        out.extend(compare_series(
            id,
            (i, j),
            "trajectory",
            &old_samples,
            &samples,
            |m| m.k,
        ));
        out.extend(compare_series(
            id,
            (i, j),
            "poincare",
            &old_strobes,
            &strobes,
            |m| m.m,
        ));
    }
    Ok(out)
}

/// Every field of every message in which a recorded series of one point differs from its
/// replay, each named by the series and its sample (`trajectory k=120: x`); a series of
/// another length is one difference.
fn compare_series<T: serde::Serialize>(
    id: usize,
    node: (usize, usize),
    series: &str,
    recorded: &[T],
    replayed: &[T],
    index: impl Fn(&T) -> u64,
) -> Vec<Difference> {
    if recorded.len() != replayed.len() {
        return vec![Difference {
            point: id,
            node,
            field: format!("{series} samples"),
            recorded: recorded.len().to_string(),
            recomputed: replayed.len().to_string(),
        }];
    }
    recorded
        .iter()
        .zip(replayed)
        .flat_map(|(a, b)| {
            let at = format!(
                "{series} {}={}",
                if series == "trajectory" { "k" } else { "m" },
                index(a)
            );
            diff_fields(id, node, &at, a, b)
        })
        .collect()
}

/// Every field in which two point messages differ (floats compared exactly).
fn compare(recorded: &PointMsg, recomputed: &PointMsg) -> Vec<Difference> {
    diff_fields(
        recorded.point as usize,
        (recorded.i as usize, recorded.j as usize),
        "",
        recorded,
        recomputed,
    )
}

/// Every field in which two messages differ, compared as JSON values (floats exactly),
/// each named `prefix: field` (or `field` without a prefix).
fn diff_fields<T: serde::Serialize>(
    point: usize,
    node: (usize, usize),
    prefix: &str,
    recorded: &T,
    recomputed: &T,
) -> Vec<Difference> {
    let a = serde_json::to_value(recorded).expect("a message serialises");
    let b = serde_json::to_value(recomputed).expect("a message serialises");
    let (a, b) = (
        a.as_object().expect("an object"),
        b.as_object().expect("an object"),
    );
    let mut fields: Vec<&String> = a.keys().chain(b.keys()).collect();
    fields.sort();
    fields.dedup();
    let show = |v: Option<&serde_json::Value>| v.map_or("(absent)".to_string(), |v| v.to_string());
    fields
        .into_iter()
        .filter(|f| a.get(*f) != b.get(*f))
        .map(|f| Difference {
            point,
            node,
            field: if prefix.is_empty() {
                f.clone()
            } else {
                format!("{prefix}: {f}")
            },
            recorded: show(a.get(f)),
            recomputed: show(b.get(f)),
        })
        .collect()
}

fn check_key(path: &Path, key: &str, config: &Config) -> Result<(), VerifyError> {
    let this = config.key();
    if this != key {
        return Err(VerifyError::Key {
            path: path.into(),
            recorded: key.into(),
            this,
            engine: ENGINE,
        });
    }
    Ok(())
}

/// Verify `n` points (drawn with `seed`) of the results or shard file at `path`.
pub fn verify(path: &Path, n: usize, seed: u64) -> Result<Outcome, VerifyError> {
    let start = Instant::now();
    let bytes = std::fs::read(path).map_err(|source| VerifyError::Io {
        path: path.into(),
        source,
    })?;
    let rerr = |source| VerifyError::Record {
        path: path.into(),
        source,
    };
    let meta = record::read::metadata(&bytes).ok();
    if let Some(kind) = meta.as_ref().and_then(|m| m.get("kind")) {
        return Err(VerifyError::Kind {
            path: path.into(),
            kind: kind.clone(),
        });
    }
    let mut differences = Vec::new();
    let mut traced = 0;
    let (checked, points) = if meta.is_some() {
        let rec = record::read(&bytes).map_err(rerr)?;
        check_key(path, &rec.key, &rec.config)?;
        let ids = sample(rec.points.len(), n, seed);
        let verdicts = recompute(&rec.config, &ids);
        for (&id, v) in ids.iter().zip(&verdicts) {
            let old = &rec.points[id];
            let new = record::write::point_msg(&rec.config, id, v, old.recorded);
            differences.extend(compare(old, &new));
        }
        let recorded: Vec<(usize, f64)> = ids
            .iter()
            .zip(&verdicts)
            .filter(|(&id, _)| rec.points[id].recorded)
            .map(|(&id, v)| (id, v.amplitude))
            .collect();
        traced = recorded.len();
        differences.extend(compare_traces(&bytes, &rec.config, &recorded).map_err(rerr)?);
        (ids.len(), rec.points.len())
    } else {
        let shard = record::shard::read_shard(&bytes).map_err(rerr)?;
        check_key(path, &shard.key, &shard.config)?;
        let picks = sample(shard.verdicts.len(), n, seed);
        let ids: Vec<usize> = picks.iter().map(|&k| shard.verdicts[k].0).collect();
        for (&k, v) in picks.iter().zip(recompute(&shard.config, &ids)) {
            let (id, old) = &shard.verdicts[k];
            let msg = |v: &Verdict| record::write::point_msg(&shard.config, *id, v, false);
            differences.extend(compare(&msg(old), &msg(&v)));
        }
        (ids.len(), shard.verdicts.len())
    };
    Ok(Outcome {
        checked,
        points,
        traced,
        differences,
        seconds: start.elapsed().as_secs_f64(),
    })
}
