//! A map's `verify` beyond its sampled verdicts: each sampled point that the record traces
//! is replayed with this binary, from the record's amplitude (which sets the neighbour's
//! start), and its trajectory, stroboscopic samples and plotted samples are compared
//! message by message with the file's.

use super::Points;
use crate::experiment::difference::{diff_fields, Difference};
use crate::manifest::Config;
use crate::record::read::Trace as RecordedTrace;
use crate::record::{self, Recorded};
use crate::replay::{Trace, TRACE_POINTS};
use std::collections::BTreeSet;

/// How a point is named in a difference, as the verdicts' are: `point (i, j) (id N)`.
fn unit(grid: &crate::grid::Grid, id: usize) -> String {
    format!("point {}", super::name(grid, id))
}

/// The traced points among `picks` (grid ids) of the record `rec` read from `bytes`,
/// replayed and compared: how many there were and where they differ.
pub fn check(
    rec: &Recorded,
    bytes: &[u8],
    picks: &[usize],
) -> record::Result<(usize, Vec<Difference>)> {
    let traced: Vec<usize> = picks
        .iter()
        .copied()
        .filter(|&id| rec.points[id].recorded)
        .collect();
    if traced.is_empty() {
        return Ok((0, Vec::new()));
    }
    let wanted: BTreeSet<u64> = traced.iter().map(|&id| id as u64).collect();
    let mut traces = record::read::point_traces(bytes, &wanted)?;
    let recorded: Vec<(usize, f64, RecordedTrace)> = traced
        .iter()
        .map(|&id| {
            let trace = traces.remove(&(id as u64)).unwrap_or_default();
            (id, rec.points[id].amplitude, trace)
        })
        .collect();
    Ok((recorded.len(), compare_traces(&rec.config, &recorded)))
}

/// The recorded points `(id, amplitude, recorded trace)` replayed with this binary, their
/// trajectory and stroboscopic samples compared message by message with the file's.
fn compare_traces(config: &Config, recorded: &[(usize, f64, RecordedTrace)]) -> Vec<Difference> {
    use crate::record::write::{poincare_msg, samples_msgs, trajectory_msg};
    let grid = config.grid();
    let points = Points::new(config);
    let (alpha, k_transient) = (config.wandering.alpha, config.time_grid().k_transient);
    let traces: Vec<(usize, f64, Trace)> = recorded
        .chunks(TRACE_POINTS)
        .flat_map(|chunk| {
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
        let name = unit(&grid, id);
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
