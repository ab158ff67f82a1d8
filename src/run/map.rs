//! The map as a [`Job`]: its grid points are the slots, checkpointed in blocks; its
//! cost is estimated from the grid and the record's recorded points; its record traces
//! the recorded points once every verdict is known (which points are recorded depends on
//! the whole map), so a merged set of shards writes the bytes of a whole run.

use super::checkpoint;
use super::resume::{complete, resume};
use super::shard::Shard;
use super::{
    io, progress_bar, write_with, Job, MapStats, Options, Result, RunError, Unit,
    LARGE_RECORD_BYTES, LONG_RUN_SECONDS, MAX_MEMORY_BYTES, STEPS_PER_SECOND,
};
use crate::classify::{Class, Verdict, LANES};
use crate::kinds::map::Points;
use crate::manifest::{Config, Manifest};
use crate::record::shard::{read_shard, write_shard};
use crate::record::{self, RunData};
use crate::replay::{Trace, TRACE_POINTS};
use rayon::prelude::*;
use std::path::Path;

/// Grid points per checkpoint block: about 64 blocks per grid (so two or more cores stay
/// busy to the end), a whole number of SIMD batches, at most 1024 points. It depends on the
/// grid alone, so a resumed run finds the blocks of the interrupted one whatever its
/// thread count.
pub fn block_size(points: usize) -> usize {
    (points.div_ceil(64).div_ceil(LANES) * LANES).clamp(LANES, 1024)
}

/// Bytes a record takes per point message and per recorded sample (a trajectory message and
/// its `_x` copy), compressed: measured on Fig. 3's record (10000 points in 0.86 MB; 150
/// recorded points of 2001 samples in 31.4 MB more), rounded up.
const RECORD_BYTES_PER_POINT: f64 = 100.0;
const RECORD_BYTES_PER_SAMPLE: f64 = 110.0;

/// Cost of a run, before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// At most two integrations per point.
    pub trajectory_steps: f64,
    pub seconds: f64,
    pub memory_bytes: f64,
    /// The most points the record can trace: the sub-grid, the listed nodes and every edge
    /// point asked for (how many of those there are is known only after the run).
    pub recorded_points: usize,
    /// Samples of each traced point's trajectories.
    pub samples_per_point: usize,
    pub record_bytes: f64,
}

pub fn estimate(config: &Config, threads: usize) -> Estimate {
    let tg = config.time_grid();
    let grid = config.grid();
    let points = grid.len() as f64;
    let steps = points * 2.0 * tg.n_steps as f64;
    let window = tg.window_len() as f64 * LANES as f64 * 8.0;
    let r = &config.record;
    let [sv, sg] = r.stride;
    let sub_grid = if sv > 0 && sg > 0 {
        (grid.v_star.n / sv) * (grid.gamma.n / sg)
    } else {
        0
    };
    let recorded_points = (sub_grid + r.points.len() + r.edge_points).min(grid.len());
    let samples_per_point = tg.n_steps / r.decimate.max(1) + 1;
    Estimate {
        trajectory_steps: steps,
        seconds: steps / (STEPS_PER_SECOND * threads as f64),
        memory_bytes: window * threads as f64 + points * 64.0 + tg.n_steps as f64 * 24.0,
        recorded_points,
        samples_per_point,
        record_bytes: points * RECORD_BYTES_PER_POINT
            + (recorded_points * samples_per_point) as f64 * RECORD_BYTES_PER_SAMPLE,
    }
}

/// Refuse a run that is estimated too long or its record too large (unless allowed) or
/// too big in memory, for `points` of the grid of `config`. A shard is held to the size of
/// the record its merge will write, so that it is refused before the cluster's hours go.
fn check_cost(config: &Config, points: usize, opts: &Options) -> Result<Estimate> {
    let threads = rayon::current_num_threads();
    let mut est = estimate(config, threads);
    let share = points as f64 / config.grid().len() as f64;
    est.seconds *= share;
    est.trajectory_steps *= share;
    if est.memory_bytes > MAX_MEMORY_BYTES {
        return Err(RunError::TooBig {
            gib: est.memory_bytes / (1u64 << 30) as f64,
            shrink: "shrink integration.t_end / integration.step or the grid".into(),
        });
    }
    if est.seconds > LONG_RUN_SECONDS && !opts.allow_long {
        return Err(RunError::TooLong {
            seconds: est.seconds,
            steps: est.trajectory_steps,
            threads,
        });
    }
    if est.record_bytes > LARGE_RECORD_BYTES && !opts.allow_large {
        return Err(RunError::TooLarge {
            gib: est.record_bytes / (1u64 << 30) as f64,
            what: format!(
                "up to {} recorded points (record.stride, record.points, record.edge_points) x {} samples per point (integration.t_end / integration.step / record.decimate)",
                est.recorded_points, est.samples_per_point
            ),
            shrink: "record fewer points or decimate more".into(),
        });
    }
    Ok(est)
}

/// The verdicts of `ids` (in that order), resuming from and saving checkpoints under
/// `partial`. Returns them with the number taken from checkpoints.
fn compute(
    config: &Config,
    key: &str,
    ids: &[usize],
    partial: &Path,
    opts: &Options,
    log: &dyn Fn(&str),
) -> Result<(Vec<Verdict>, usize)> {
    let grid = config.grid();
    let n = ids.len();
    let block = block_size(grid.len());
    let blocks = n.div_ceil(block);
    let span = |b: usize| (b * block, ((b + 1) * block).min(n));
    let verdicts = resume(
        blocks,
        |b| {
            let (first, end) = span(b);
            checkpoint::load(partial, key, b, first, end - first)
        },
        |b| checkpoint::path(partial, b),
        log,
    );
    let resumed: usize = verdicts.iter().flatten().map(Vec::len).sum();
    if resumed > 0 {
        log(&format!(
            "resumed {resumed} of {n} points from {}",
            partial.display()
        ));
    }
    let bar = match &opts.bar {
        Some(shared) => {
            shared.inc(resumed as u64);
            shared.clone()
        }
        None => progress_bar(opts.progress, (n - resumed) as u64, "integrating"),
    };
    let points = Points::new(config);
    let verdicts = complete(
        verdicts,
        || points.workspace(),
        |ws, b| {
            let (first, end) = span(b);
            let mut out = Vec::with_capacity(end - first);
            for chunk in ids[first..end].chunks(LANES) {
                out.extend(points.verdicts(chunk, ws));
                bar.inc(chunk.len() as u64);
            }
            checkpoint::save(partial, key, b, first, &out)
                .map_err(io(&checkpoint::path(partial, b)))?;
            Ok(out)
        },
    )?;
    if opts.bar.is_none() {
        bar.finish_and_clear();
    }
    Ok((verdicts.into_iter().flatten().collect(), resumed))
}

/// Trace the recorded points of a finished grid and write the whole record to `path`.
fn write_record(config: &Config, key: &str, verdicts: &[Verdict], path: &Path) -> Result<()> {
    let points = Points::new(config);
    let traces: Vec<(usize, Trace)> = points
        .recorded(verdicts)
        .par_chunks(TRACE_POINTS)
        .flat_map_iter(|items| items.iter().map(|&(id, _)| id).zip(points.traces(items)))
        .collect();
    let data = RunData {
        config,
        key,
        verdicts,
        traces: &traces,
    };
    write_with(path, |w| record::write(w, &data))
}

/// The verdicts in the shard file at `path`, if it is whole and is shard `shard` of
/// this manifest; otherwise why not.
fn check_shard_file(
    path: &Path,
    manifest: &Manifest,
    key: &str,
    shard: Shard,
) -> std::result::Result<Vec<(usize, Verdict)>, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let rec = read_shard(&bytes).map_err(|e| format!("damaged: {e}"))?;
    if rec.key != key {
        return Err(format!("belongs to another key ({})", rec.key));
    }
    if rec.config != manifest.config {
        return Err("its recorded config differs from the manifest".into());
    }
    if (rec.k, rec.n) != (shard.k, shard.n) {
        return Err(format!("says it is shard {}/{}", rec.k, rec.n));
    }
    let want = shard.ids(manifest.config.grid().len());
    let have: Vec<usize> = rec.verdicts.iter().map(|(id, _)| *id).collect();
    if have != want {
        return Err(format!(
            "holds {} points where shard {}/{} has {} (missing or doubled points)",
            have.len(),
            shard.k,
            shard.n,
            want.len()
        ));
    }
    Ok(rec.verdicts)
}

impl Job for Manifest {
    type Item = Verdict;
    const UNIT: Unit = Unit::Points;

    fn key(&self) -> String {
        Manifest::key(self)
    }

    fn engine(&self) -> &'static str {
        crate::manifest::ENGINE
    }

    fn input(&self) -> &Path {
        &self.path
    }

    fn slots(&self) -> usize {
        self.config.grid().len()
    }

    fn owned(&self, shard: Shard) -> Vec<usize> {
        shard.ids(self.slots())
    }

    fn check_cost(&self, owned: usize, opts: &Options) -> Result<String> {
        let est = check_cost(&self.config, owned, opts)?;
        Ok(format!(
            "estimated: {:.0} s on {} threads, {:.2} GiB of memory, a record of about {:.0} MB",
            est.seconds,
            rayon::current_num_threads(),
            est.memory_bytes / (1u64 << 30) as f64,
            est.record_bytes / 1e6
        ))
    }

    fn check_record(&self, path: &Path, key: &str) -> std::result::Result<(), String> {
        crate::results::check_map(path, &self.config, key)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    fn check_shard(
        &self,
        path: &Path,
        key: &str,
        shard: Shard,
    ) -> std::result::Result<Vec<(usize, Verdict)>, String> {
        check_shard_file(path, self, key, shard)
    }

    fn compute(
        &self,
        key: &str,
        owned: &[usize],
        partial: &Path,
        opts: &Options,
        log: &dyn Fn(&str),
    ) -> Result<(Vec<Verdict>, usize)> {
        compute(&self.config, key, owned, partial, opts, log)
    }

    fn write_record(&self, key: &str, items: &[Verdict], path: &Path) -> Result<()> {
        write_record(&self.config, key, items, path)
    }

    fn write_shard(
        &self,
        key: &str,
        shard: Shard,
        owned: &[usize],
        items: &[Verdict],
        path: &Path,
    ) -> Result<()> {
        write_with(path, |w| {
            write_shard(w, &self.config, key, (shard.k, shard.n), owned, items)
        })
    }

    fn stats(&self, items: &[Verdict], compute_seconds: f64) -> Option<MapStats> {
        Some(MapStats {
            chaotic: items.iter().filter(|v| v.class == Class::Chaotic).count(),
            compute_seconds,
        })
    }
}
