//! Verifying a map's results or shard file by point: each sampled point's verdict
//! recomputed and compared field by field, and a sampled recorded point's trajectory and
//! stroboscopic samples replayed and compared message by message.

use super::{check_cost, check_key, diff_fields, sample, Difference, Found, Result, VerifyError};
use crate::classify::{Verdict, LANES};
use crate::kinds::map::Points;
use crate::manifest::{Config, ENGINE};
use crate::record::read::Trace as RecordedTrace;
use crate::record::schema::PointMsg;
use crate::record::shard::ShardRecord;
use crate::record::{self, RecordError, Recorded};
use crate::replay::{Trace, TRACE_POINTS};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// How a point is named in a difference.
fn unit(id: usize, (i, j): (usize, usize)) -> String {
    format!("point ({i}, {j}) (id {id})")
}

/// The verdicts of `ids` recomputed with this binary (indicators included).
fn recompute(config: &Config, ids: &[usize]) -> Vec<Verdict> {
    use rayon::prelude::*;
    let points = Points::new(config);
    ids.par_chunks(LANES)
        .map_init(
            || points.workspace(),
            |ws, chunk| points.verdicts(chunk, ws),
        )
        .flatten_iter()
        .collect()
}

/// The recorded points `(id, amplitude, recorded trace)` replayed with this binary, their
/// trajectory and stroboscopic samples compared message by message with the file's.
fn compare_traces(config: &Config, recorded: &[(usize, f64, RecordedTrace)]) -> Vec<Difference> {
    use crate::record::write::{poincare_msg, samples_msgs, trajectory_msg};
    use rayon::prelude::*;
    let grid = config.grid();
    let points = Points::new(config);
    let (alpha, k_transient) = (config.wandering.alpha, config.time_grid().k_transient);
    let traces: Vec<(usize, f64, Trace)> = recorded
        .par_chunks(TRACE_POINTS)
        .flat_map_iter(|chunk| {
            let items: Vec<_> = chunk.iter().map(|(id, a, _)| (*id, *a)).collect();
            let traces = points.traces(&items);
            chunk.iter().zip(traces).map(|((id, a, _), t)| (*id, *a, t))
        })
        .collect();
    let mut out = Vec::new();
    for ((id, amplitude, tr), (_, _, old)) in traces.into_iter().zip(recorded) {
        let (i, j) = grid.ij(id);
        let ij = (i as u64, j as u64);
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
        // What the viewers plot of the point, from its replayed trajectory.
        let (plotted, plotted_x): (Vec<_>, Vec<_>) = samples
            .iter()
            .map(|m| {
                let (mut y, mut x) = samples_msgs(&[m]);
                ((m.k, y.points.remove(0)), (m.k, x.points.remove(0)))
            })
            .unzip();
        let name = unit(id, (i, j));
        out.extend(compare_series(
            &name,
            "trajectory",
            "k",
            &old.samples,
            &samples,
            |m| m.k,
        ));
        out.extend(compare_series(
            &name,
            "poincare",
            "m",
            &old.strobes,
            &strobes,
            |m| m.m,
        ));
        let (a, b) = (flat(&old.plotted), flat(&plotted));
        out.extend(compare_series(&name, "samples", "k", &a, &b, |m| m.k));
        let (a, b) = (flat(&old.plotted_x), flat(&plotted_x));
        out.extend(compare_series(&name, "samples_x", "k", &a, &b, |m| m.k));
    }
    out
}

/// A point's entry in a message of the plots with its sample index, as one object, so that
/// a difference is named by the entry's field (`samples k=120: separation`).
#[derive(serde::Serialize)]
struct Flat<'a, T> {
    k: u64,
    #[serde(flatten)]
    entry: &'a T,
}

fn flat<T>(entries: &[(u64, T)]) -> Vec<Flat<'_, T>> {
    entries
        .iter()
        .map(|(k, entry)| Flat { k: *k, entry })
        .collect()
}

/// Every field of every message in which a recorded series of one point differs from its
/// replay, each named by the series and its sample (`trajectory k=120: x`); a series of
/// another length is one difference.
fn compare_series<T: serde::Serialize>(
    unit: &str,
    series: &str,
    index_name: &str,
    recorded: &[T],
    replayed: &[T],
    index: impl Fn(&T) -> u64,
) -> Vec<Difference> {
    if recorded.len() != replayed.len() {
        return vec![Difference {
            unit: unit.to_string(),
            field: format!("{series} samples"),
            recorded: recorded.len().to_string(),
            recomputed: replayed.len().to_string(),
        }];
    }
    recorded
        .iter()
        .zip(replayed)
        .flat_map(|(a, b)| {
            let at = format!("{series} {index_name}={}", index(a));
            diff_fields(unit, &at, a, b)
        })
        .collect()
}

/// Every field in which two point messages differ.
fn compare(recorded: &PointMsg, recomputed: &PointMsg) -> Vec<Difference> {
    let node = (recorded.i as usize, recorded.j as usize);
    diff_fields(
        &unit(recorded.point as usize, node),
        "",
        recorded,
        recomputed,
    )
}

/// Check `n` points (drawn with `seed`) of the map's record or shard file `bytes` at
/// `path`, whose metadata is `meta` (a shard file has none): the key and the cost come from
/// the config alone, before anything is read further or integrated.
pub fn check_file(
    path: &Path,
    bytes: &[u8],
    meta: Option<&BTreeMap<String, String>>,
    (n, seed): (usize, u64),
) -> Result<Found> {
    let rerr = |source| VerifyError::Record {
        path: path.into(),
        source,
    };
    let threads = rayon::current_num_threads();
    match meta {
        Some(m) => {
            let config = config_of(m.clone()).map_err(rerr)?;
            let key = m.get("key").map_or("", String::as_str);
            check_key(path, key, config.key(), ENGINE)?;
            let est = crate::run::estimate(&config, threads);
            check_cost(path, est, n, config.grid().len(), "points")?;
            let (rec, checked, traced, d) = check(bytes, n, seed).map_err(rerr)?;
            check_key(path, &rec.key, rec.config.key(), ENGINE)?;
            let total = rec.points.len();
            Ok((rec.key, ENGINE, "points", checked, total, traced, d))
        }
        None => {
            let shard = record::shard::read_shard(bytes).map_err(rerr)?;
            check_key(path, &shard.key, shard.config.key(), ENGINE)?;
            let est = crate::run::estimate(&shard.config, threads);
            check_cost(path, est, n, shard.config.grid().len(), "points")?;
            let (checked, d) = check_shard(&shard, n, seed);
            let total = shard.verdicts.len();
            Ok((shard.key, ENGINE, "points", checked, total, 0, d))
        }
    }
}

/// The config of a map record's metadata `fields`, once its format version is this
/// program's and the config passes a manifest's checks.
fn config_of(fields: BTreeMap<String, String>) -> Result<Config, RecordError> {
    let meta = record::read::Meta::new("metadata", fields);
    let found = meta.get("format_version")?;
    if found != record::schema::FORMAT_VERSION {
        return Err(RecordError::Version {
            found,
            wanted: record::schema::FORMAT_VERSION,
        });
    }
    crate::manifest::recorded_config(&meta.get("config")?).map_err(RecordError::InvalidConfig)
}

/// Check `n` points (drawn with `seed`) of the results file `bytes`: the record, the
/// points checked, how many of them were traced, and the differences. The sample is drawn
/// from the grid of the metadata's config and recomputed while the file is read (every CRC,
/// the points, and the sampled points' traces, in one pass).
fn check(
    bytes: &[u8],
    n: usize,
    seed: u64,
) -> Result<(Recorded, usize, usize, Vec<Difference>), RecordError> {
    // Before the sample is drawn or anything integrated: the file may come from elsewhere.
    let config = config_of(record::read::metadata(bytes)?)?;
    let ids = sample(config.grid().len(), n, seed);
    let wanted: BTreeSet<u64> = ids.iter().map(|&id| id as u64).collect();
    // The recorded points among the sample are replayed with the file's amplitude (which
    // sets the neighbour's start), beside the recomputation of the verdicts rather than
    // after it: an honest amplitude is the recomputed one, and a forged one is named by the
    // point's own comparison (its neighbour's samples then differ too).
    let read_and_replay = || -> Result<_, RecordError> {
        let (rec, mut traces) = record::read::read_traced(bytes, &wanted)?;
        let recorded: Vec<(usize, f64, RecordedTrace)> = ids
            .iter()
            .filter(|&&id| rec.points[id].recorded)
            .map(|&id| {
                let trace = traces.remove(&(id as u64)).unwrap_or_default();
                (id, rec.points[id].amplitude, trace)
            })
            .collect();
        let replayed = compare_traces(&rec.config, &recorded);
        Ok((rec, recorded.len(), replayed))
    };
    let (read, verdicts) = rayon::join(read_and_replay, || recompute(&config, &ids));
    let (rec, traced, replayed) = read?;
    let mut differences = Vec::new();
    for (&id, v) in ids.iter().zip(&verdicts) {
        let old = &rec.points[id];
        let new = record::write::point_msg(&rec.config, id, v, old.recorded);
        differences.extend(compare(old, &new));
    }
    differences.extend(replayed);
    Ok((rec, ids.len(), traced, differences))
}

/// Check `n` points (drawn with `seed`) of a shard: the points checked and the differences.
fn check_shard(shard: &ShardRecord, n: usize, seed: u64) -> (usize, Vec<Difference>) {
    let picks = sample(shard.verdicts.len(), n, seed);
    let ids: Vec<usize> = picks.iter().map(|&k| shard.verdicts[k].0).collect();
    let mut differences = Vec::new();
    for (&k, v) in picks.iter().zip(recompute(&shard.config, &ids)) {
        let (id, old) = &shard.verdicts[k];
        let msg = |v: &Verdict| record::write::point_msg(&shard.config, *id, v, false);
        differences.extend(compare(&msg(old), &msg(&v)));
    }
    (ids.len(), differences)
}
