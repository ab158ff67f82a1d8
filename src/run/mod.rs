//! Orchestration of a run: the only place that knows about the cache, files, threads and
//! progress.
//!
//! A run of a manifest with key `K` owns `results/K.lock` (an advisory lock, released by
//! the OS even on `kill -9`), checkpoints finished blocks of points under
//! `results/K.partial/`, and finally writes `results/K.mcap` through a temporary file that
//! is synced and renamed. A cached file is used only after [`record::read()`] has verified
//! it and its key and config match; a damaged one is kept aside with a message.

pub mod checkpoint;
pub mod figure;
pub mod figure_shard;
mod files;
mod parts;
pub mod provenance;
pub mod shard;
pub mod study;
pub mod verify;

use crate::classify::{classify_batch, Class, Verdict, Workspace, LANES};
use crate::manifest::{Config, Manifest};
use crate::record::{self, RecordError, RunData};
use crate::replay::{trace_batch, Trace, TRACE_POINTS};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

use files::{lock, reusable, reuse, tmp_name, write_with};
pub use files::{write_atomic, VERIFY_SEED};

/// Grid points per checkpoint block: about 64 blocks per grid (so two or more cores stay
/// busy to the end), a whole number of SIMD batches, at most 1024 points. It depends on the
/// grid alone, so a resumed run finds the blocks of the interrupted one whatever its
/// thread count.
pub fn block_size(points: usize) -> usize {
    (points.div_ceil(64).div_ceil(LANES) * LANES).clamp(LANES, 1024)
}

/// Trajectory-steps per second per thread assumed by [`Estimate`]: Fig. 3 counts 2e9 of
/// them (two integrations a point, though most neighbours stop early) and runs in about
/// 10 s on 2 threads of an AVX2 machine (docs/performance.md).
pub const STEPS_PER_SECOND: f64 = 1e8;
/// A run estimated to take longer than this needs `--allow-long`.
pub const LONG_RUN_SECONDS: f64 = 3600.0;
/// A run estimated to need more memory than this is refused.
pub const MAX_MEMORY_BYTES: f64 = 8.0 * (1u64 << 30) as f64;
/// A run whose record is estimated larger than this needs `--allow-large`.
pub const LARGE_RECORD_BYTES: f64 = (1u64 << 30) as f64;
/// Bytes a record takes per point message and per recorded sample (a trajectory message and
/// its `_x` copy), compressed: measured on Fig. 3's record (10000 points in 0.86 MB; 150
/// recorded points of 2001 samples in 31.4 MB more), rounded up.
const RECORD_BYTES_PER_POINT: f64 = 100.0;
const RECORD_BYTES_PER_SAMPLE: f64 = 110.0;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("another `stickslip run` is computing this manifest (it holds {}); wait for it to finish", path.display())]
    Locked { path: PathBuf },
    #[error("writing {}: {source}", path.display())]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error("this run is estimated at {seconds:.0} s ({steps:.2e} trajectory-steps on {threads} threads); pass --allow-long to run it anyway, or shrink grid or integration.t_end")]
    TooLong {
        seconds: f64,
        steps: f64,
        threads: usize,
    },
    #[error("cannot merge the shards of {key}: {problems}; nothing was written")]
    Merge { key: String, problems: String },
    #[error("this run would need about {gib:.1} GiB of memory (at most 8 GiB); shrink integration.t_end / integration.step or the grid")]
    TooBig { gib: f64 },
    #[error("this run would write a record of about {gib:.1} GiB: up to {recorded} recorded points (record.stride, record.points, record.edge_points) x {samples} samples per point (integration.t_end / integration.step / record.decimate); pass --allow-large to write it anyway, or record fewer points or decimate more")]
    TooLarge {
        gib: f64,
        recorded: usize,
        samples: usize,
    },
}

pub type Result<T, E = RunError> = std::result::Result<T, E>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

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

#[derive(Debug, Clone)]
pub struct Options {
    pub results_dir: PathBuf,
    /// Recompute even if a verified result exists; drop checkpoints.
    pub force: bool,
    pub allow_long: bool,
    /// Write a record estimated above [`LARGE_RECORD_BYTES`].
    pub allow_large: bool,
    pub progress: bool,
    /// A bar to advance instead of drawing one of this run's own (a study's runs share one).
    pub bar: Option<ProgressBar>,
    /// Recompute this many points (or parts of a kind) of a cached file before reusing it;
    /// one that differs is set aside as `<file>.unverified` and recomputed.
    pub verify: Option<usize>,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A verified file was there; nothing was integrated.
    Cached { path: PathBuf },
    Computed {
        path: PathBuf,
        /// Points integrated by this run.
        integrated: usize,
        /// Points taken from checkpoints of an earlier, interrupted run.
        resumed: usize,
        chaotic: usize,
        /// Wall time of the integration of the grid.
        integrate_seconds: f64,
        /// Wall time of the whole run (integration, traces, writing).
        seconds: f64,
    },
    /// A shard was computed (or was there, verified) under `path`.
    Shard {
        path: PathBuf,
        integrated: usize,
        resumed: usize,
        cached: bool,
    },
    /// The shards were merged into the record at `path`.
    Merged { path: PathBuf, shards: usize },
}

pub use crate::results::{check_map as check_cached, Paths};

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
            recorded: est.recorded_points,
            samples: est.samples_per_point,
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
    if opts.force && partial.exists() {
        std::fs::remove_dir_all(partial).map_err(io(partial))?;
    }
    std::fs::create_dir_all(partial).map_err(io(partial))?;
    let grid = config.grid();
    let n = ids.len();
    let block = block_size(grid.len());
    let blocks = n.div_ceil(block);
    let span = |b: usize| (b * block, ((b + 1) * block).min(n));
    let mut verdicts: Vec<Option<Vec<Verdict>>> = vec![None; blocks];
    let mut resumed = 0;
    for (b, slot) in verdicts.iter_mut().enumerate() {
        let (first, end) = span(b);
        match checkpoint::load(partial, key, b, first, end - first) {
            None => {}
            Some(Ok(v)) => {
                resumed += v.len();
                *slot = Some(v);
            }
            Some(Err(why)) => log(&format!(
                "checkpoint {} is not usable ({why}); recomputing its points",
                checkpoint::path(partial, b).display()
            )),
        }
    }
    if resumed > 0 {
        log(&format!(
            "resumed {resumed} of {n} points from {}",
            partial.display()
        ));
    }
    let missing: Vec<usize> = (0..blocks).filter(|&b| verdicts[b].is_none()).collect();
    let bar = match &opts.bar {
        Some(shared) => {
            shared.inc(resumed as u64);
            shared.clone()
        }
        None => progress_bar(opts.progress, (n - resumed) as u64, "integrating"),
    };
    let problem = config.problem();
    let indicators = config
        .indicators
        .map(|spec| crate::indicators::Prepared::new(&problem, spec));
    let computed: Vec<(usize, Vec<Verdict>)> = missing
        .par_iter()
        .map_init(
            || Workspace::new(&problem.time),
            |ws, &b| {
                let (first, end) = span(b);
                let mut out = Vec::with_capacity(end - first);
                for chunk in ids[first..end].chunks(LANES) {
                    out.extend(verdicts_of(&problem, indicators.as_ref(), &grid, chunk, ws));
                    bar.inc(chunk.len() as u64);
                }
                checkpoint::save(partial, key, b, first, &out)
                    .map_err(io(&checkpoint::path(partial, b)))?;
                Ok((b, out))
            },
        )
        .collect::<Result<_>>()?;
    if opts.bar.is_none() {
        bar.finish_and_clear();
    }
    for (b, v) in computed {
        verdicts[b] = Some(v);
    }
    let verdicts = verdicts
        .into_iter()
        .flat_map(|v| v.expect("every block done"))
        .collect();
    Ok((verdicts, resumed))
}

/// The verdicts of one batch of grid points `ids` (at most [`LANES`]), with the
/// indicators when the manifest asks for them: what a run records of each point.
pub(crate) fn verdicts_of(
    problem: &crate::classify::Problem,
    indicators: Option<&crate::indicators::Prepared>,
    grid: &crate::grid::Grid,
    ids: &[usize],
    ws: &mut Workspace,
) -> Vec<Verdict> {
    let pts: Vec<_> = ids.iter().map(|&id| grid.point(id)).collect();
    let mut verdicts = classify_batch(problem, &pts, ws);
    if let Some(ind) = indicators {
        for (v, values) in verdicts.iter_mut().zip(ind.values(problem, &pts)) {
            v.indicators = values;
        }
    }
    verdicts
}

/// Trace the recorded points of a finished grid and write the whole record to `path`.
fn write_record(config: &Config, key: &str, verdicts: &[Verdict], path: &Path) -> Result<()> {
    let grid = config.grid();
    let problem = config.problem();
    let classes: Vec<Class> = verdicts.iter().map(|v| v.class).collect();
    let recorded = record::select::recorded_points(&grid, &config.record, &classes);
    let traces: Vec<(usize, Trace)> = recorded
        .par_chunks(TRACE_POINTS)
        .flat_map_iter(|ids| {
            let items: Vec<_> = ids
                .iter()
                .map(|&id| (grid.point(id), verdicts[id].amplitude))
                .collect();
            ids.iter()
                .copied()
                .zip(trace_batch(&problem, &items, config.record.decimate))
        })
        .collect();
    let data = RunData {
        config,
        key,
        verdicts,
        traces: &traces,
    };
    write_with(path, |w| record::write(w, &data))
}

/// Write the provenance of a finished run; a failure is told, not fatal (the record is
/// complete without it).
fn note_provenance(info: provenance::RunInfo, log: &dyn Fn(&str)) {
    if let Err(e) = provenance::write(&info) {
        log(&format!("could not write the provenance file: {e}"));
    }
}

/// Run a manifest: use the verified cached result, merge a complete set of shards, or
/// compute (resuming from checkpoints) and record it. `log` receives one line per notable
/// event.
pub fn run(manifest: &Manifest, opts: &Options, log: &dyn Fn(&str)) -> Result<Outcome> {
    let config = &manifest.config;
    let n = config.grid().len();
    let est = check_cost(config, n, opts)?;
    let key = manifest.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;

    let check = || check_cached(&paths.mcap, config, &key);
    if reuse(&paths.mcap, check, opts, log, "no integration", false)? {
        return Ok(Outcome::Cached { path: paths.mcap });
    }
    if !opts.force {
        if let Some(count) = shard::complete_set(&opts.results_dir, &key) {
            log(&format!(
                "found all {count} shards of {key}; merging them instead of integrating"
            ));
            match shard::merge_locked(manifest, opts, log) {
                Err(RunError::Merge { problems, .. }) => log(&format!(
                    "the shards cannot be merged ({problems}); integrating the whole grid instead"
                )),
                other => return other,
            }
        }
    }
    log(&format!(
        "estimated: {:.0} s on {} threads, {:.2} GiB of memory, a record of about {:.0} MB",
        est.seconds,
        rayon::current_num_threads(),
        est.memory_bytes / (1u64 << 30) as f64,
        est.record_bytes / 1e6
    ));
    let _ = std::fs::remove_file(tmp_name(&paths.mcap));
    let started = std::time::SystemTime::now();
    let start = Instant::now();
    let ids: Vec<usize> = (0..n).collect();
    let (verdicts, resumed) = compute(config, &key, &ids, &paths.partial, opts, log)?;
    let integrate_seconds = start.elapsed().as_secs_f64();
    write_record(config, &key, &verdicts, &paths.mcap)?;
    let _ = std::fs::remove_dir_all(&paths.partial);
    note_provenance(
        provenance::RunInfo {
            key: &key,
            start: started,
            inputs: vec![manifest.path.clone()],
            outputs: vec![paths.mcap.clone()],
            shard: None,
            engine: crate::manifest::ENGINE,
        },
        log,
    );
    let chaotic = verdicts
        .iter()
        .filter(|v| v.class == Class::Chaotic)
        .count();
    Ok(Outcome::Computed {
        path: paths.mcap,
        integrated: n - resumed,
        resumed,
        chaotic,
        integrate_seconds,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// A progress bar on stderr; drawn only on a terminal.
pub fn progress_bar(show: bool, len: u64, what: &str) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} points ({percent}%), {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}
