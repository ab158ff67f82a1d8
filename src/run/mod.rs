//! Orchestration of a run: the only place that knows about the cache, files, threads and
//! progress.
//!
//! A run of a manifest with key `K` owns `results/K.lock` (an advisory lock, released by
//! the OS even on `kill -9`), checkpoints finished parts (a map's in blocks of points) under
//! `results/K.partial/`, and finally writes `results/K.mcap` through a temporary file that
//! is synced and renamed. A cached file is used only after [`record::read()`] has verified
//! it and its key and config match; a damaged one is kept aside with a message.

pub mod figure;
pub mod figure_shard;
mod files;
pub mod provenance;
mod resume;
pub mod shard;
pub mod study;
pub mod verify;

use crate::experiment::{Figure, Kind};
use crate::record::RecordError;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use crate::experiment::Unit;
use files::{lock, reusable, reuse, tmp_name, write_with};
pub use files::{write_atomic, VERIFY_SEED};

/// Cost of a run, before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    pub seconds: f64,
    pub memory_bytes: f64,
    pub record_bytes: f64,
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
    /// `shrink` says which fields to change.
    #[error("this run would need about {gib:.1} GiB of memory (at most 8 GiB); {shrink}")]
    TooBig { gib: f64, shrink: String },
    /// `what` says what makes the record that large, `shrink` which fields to change.
    #[error("this run would write a record of about {gib:.1} GiB: {what}; pass --allow-large to write it anyway, or {shrink}")]
    TooLarge {
        gib: f64,
        what: String,
        shrink: String,
    },
}

pub type Result<T, E = RunError> = std::result::Result<T, E>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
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

/// A plural noun (`points`, `parts`, `differences`) as `n` of them are named: `1 part`, `3 parts`.
pub(crate) fn noun(n: usize, plural: &str) -> &str {
    match n {
        1 => plural.strip_suffix('s').unwrap_or(plural),
        _ => plural,
    }
}

/// What a map's run tells beside its counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapStats {
    pub chaotic: usize,
    /// Wall time of the integration of the grid (the rest of the run traces and writes).
    pub compute_seconds: f64,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A verified file was there; nothing was computed.
    Cached { path: PathBuf },
    Computed {
        path: PathBuf,
        unit: Unit,
        /// Slots computed by this run, and taken from checkpoints of an interrupted one.
        computed: usize,
        resumed: usize,
        /// Wall time of the whole run (computing, tracing, writing).
        seconds: f64,
        map: Option<MapStats>,
    },
    /// A shard was computed (or was there, verified) under `path`.
    Shard {
        path: PathBuf,
        unit: Unit,
        computed: usize,
        resumed: usize,
        cached: bool,
    },
    /// The shards were merged into the record at `path`.
    Merged { path: PathBuf, shards: usize },
}

pub use crate::results::Paths;

/// Make the checkpoint folder `partial`, emptied first when the run is forced.
fn checkpoints(partial: &Path, opts: &Options) -> Result<()> {
    if opts.force && partial.exists() {
        std::fs::remove_dir_all(partial).map_err(io(partial))?;
    }
    std::fs::create_dir_all(partial).map_err(io(partial))
}

/// Write the provenance of a finished run; a failure is told, not fatal (the record is
/// complete without it).
fn note_provenance(info: provenance::RunInfo, log: &dyn Fn(&str)) {
    if let Err(e) = provenance::write(&info) {
        log(&format!("could not write the provenance file: {e}"));
    }
}

/// Run a manifest of any kind: use the verified cached result, merge a complete set of
/// shards, or compute (resuming from checkpoints) and record it. `log` receives one line
/// per notable event.
pub fn run<K: Kind>(fig: &Figure<K>, opts: &Options, log: &dyn Fn(&str)) -> Result<Outcome> {
    let n = fig.slots();
    let estimate = fig.check_cost(n, opts)?;
    let key = fig.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;

    let check = || fig.check_record(&paths.mcap, &key);
    if reuse(&paths.mcap, check, opts, log, "no integration", false)? {
        return Ok(Outcome::Cached { path: paths.mcap });
    }
    if !opts.force {
        if let Some(count) = shard::complete_set(&opts.results_dir, &key) {
            log(&format!(
                "found all {count} shards of {key}; merging them instead of {}",
                K::UNIT.doing()
            ));
            match shard::merge_locked(fig, opts, log) {
                Err(RunError::Merge { problems, .. }) => log(&format!(
                    "the shards cannot be merged ({problems}); {} instead",
                    K::UNIT.everything()
                )),
                Ok((path, _)) => {
                    return Ok(Outcome::Merged {
                        path,
                        shards: count,
                    })
                }
                Err(e) => return Err(e),
            }
        }
    }
    log(&estimate);
    let _ = std::fs::remove_file(tmp_name(&paths.mcap));
    let started = std::time::SystemTime::now();
    let start = Instant::now();
    let all: Vec<usize> = (0..n).collect();
    checkpoints(&paths.partial, opts)?;
    let (items, resumed) = fig.compute(&key, &all, &paths.partial, opts, log)?;
    let compute_seconds = start.elapsed().as_secs_f64();
    fig.write_record(&key, &items, &paths.mcap)?;
    let _ = std::fs::remove_dir_all(&paths.partial);
    note_provenance(
        provenance::RunInfo {
            key: &key,
            start: started,
            inputs: vec![fig.input().to_path_buf()],
            outputs: vec![paths.mcap.clone()],
            shard: None,
            engine: fig.engine(),
        },
        log,
    );
    Ok(Outcome::Computed {
        path: paths.mcap,
        unit: K::UNIT,
        computed: n - resumed,
        resumed,
        seconds: start.elapsed().as_secs_f64(),
        map: fig.stats(&items, compute_seconds),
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
