//! Verifying a map's results or shard file by point: each sampled point's verdict
//! recomputed and compared field by field, and a sampled recorded point's trajectory and
//! stroboscopic samples replayed and compared message by message.

use super::{diff_fields, sample, Difference};
use crate::classify::{Verdict, Workspace, LANES};
use crate::manifest::Config;
use crate::record::schema::PointMsg;
use crate::record::shard::ShardRecord;
use crate::record::{self, RecordError, Recorded};
use crate::replay::{trace_batch, Trace, TRACE_POINTS};

/// How a point is named in a difference.
fn unit(id: usize, (i, j): (usize, usize)) -> String {
    format!("point ({i}, {j}) (id {id})")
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
            |ws, chunk| crate::run::verdicts_of(&problem, indicators.as_ref(), &grid, chunk, ws),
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
        let name = unit(id, (i, j));
        out.extend(compare_series(
            &name,
            "trajectory",
            &old_samples,
            &samples,
            |m| m.k,
        ));
        out.extend(compare_series(
            &name,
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
    unit: &str,
    series: &str,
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
            let at = format!(
                "{series} {}={}",
                if series == "trajectory" { "k" } else { "m" },
                index(a)
            );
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

/// Check `n` points (drawn with `seed`) of the results file `bytes`, read as `rec`: the
/// points checked, how many of them were traced, and the differences.
pub fn check(
    bytes: &[u8],
    rec: &Recorded,
    n: usize,
    seed: u64,
) -> Result<(usize, usize, Vec<Difference>), RecordError> {
    let ids = sample(rec.points.len(), n, seed);
    let verdicts = recompute(&rec.config, &ids);
    let mut differences = Vec::new();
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
    differences.extend(compare_traces(bytes, &rec.config, &recorded)?);
    Ok((ids.len(), recorded.len(), differences))
}

/// Check `n` points (drawn with `seed`) of a shard: the points checked and the differences.
pub fn check_shard(shard: &ShardRecord, n: usize, seed: u64) -> (usize, Vec<Difference>) {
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
