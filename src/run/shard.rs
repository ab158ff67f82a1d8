//! Shards: a deterministic share of a manifest's parts per process, merged into the bytes
//! of a whole run.
//!
//! Shard `K` of `N` owns the parts the kind's `Kind::owned` gives. A map's shard owns
//! every `N`-th SIMD batch of 32 points, starting with batch `K - 1`: the slow regular
//! regions spread over all shards, and a batch keeps its neighbouring points together. A
//! part does not depend on which batch-mates it had, on the thread count or on the CPU,
//! so any shards computed anywhere give the parts of a whole run. [`merge`] checks that
//! every shard is whole and belongs to this key and split, and writes the record through
//! the same writer as a whole run (a map's traces the recorded points, which depend on the
//! whole map): the same bytes.

use super::provenance::RunInfo;
use super::{io, lock, note_provenance, reuse, Options, Outcome, Paths, Result, RunError};
use crate::experiment::{Figure, Kind};
use std::path::{Path, PathBuf};

/// Shard `k` of `n` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

/// Largest number of shards.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// `K/N` with `1 <= K <= N <= 100000`.
    pub fn parse(s: &str) -> std::result::Result<Shard, String> {
        let bad =
            || format!("--shard {s:?}: expected K/N with 1 <= K <= N <= {MAX_SHARDS}, e.g. 2/16");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || k > n || n > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// The shard of a Slurm job array task, from `SLURM_ARRAY_TASK_ID`, `_MIN`, `_MAX` and
    /// `_COUNT` (`get` reads the environment); `None` outside an array. Only a plain
    /// contiguous range (`--array=1-16`, `--array=0-15`) maps onto shards.
    pub fn from_slurm(
        get: impl Fn(&str) -> Option<String>,
    ) -> std::result::Result<Option<Shard>, String> {
        let Some(id) = get("SLURM_ARRAY_TASK_ID") else {
            return Ok(None);
        };
        let num = |name: &str| -> std::result::Result<usize, String> {
            let v = get(name)
                .ok_or_else(|| format!("{name} is not set, but SLURM_ARRAY_TASK_ID is"))?;
            v.trim()
                .parse()
                .map_err(|_| format!("{name} = {v:?} is not a whole number"))
        };
        let id: usize = id
            .trim()
            .parse()
            .map_err(|_| format!("SLURM_ARRAY_TASK_ID = {id:?} is not a whole number"))?;
        let (min, max, count) = (
            num("SLURM_ARRAY_TASK_MIN")?,
            num("SLURM_ARRAY_TASK_MAX")?,
            num("SLURM_ARRAY_TASK_COUNT")?,
        );
        if max < min || max - min + 1 != count || id < min || id > max {
            return Err(format!(
                "the Slurm array is not a plain contiguous range (task {id}, min {min}, max {max}, count {count}): a step or a list of indices cannot be mapped onto shards; submit with --array={min}-{} or pass --shard K/N",
                min + count.saturating_sub(1)
            ));
        }
        Shard::parse(&format!("{}/{count}", id - min + 1)).map(Some)
    }

    fn stem(&self, key: &str) -> String {
        format!("{key}.shard-{}-of-{}", self.k, self.n)
    }

    /// `results/<key>.shard-K-of-N.mcap`.
    pub fn file(&self, results: &Path, key: &str) -> PathBuf {
        results.join(format!("{}.mcap", self.stem(key)))
    }

    pub(super) fn partial(&self, results: &Path, key: &str) -> PathBuf {
        results.join(format!("{}.partial", self.stem(key)))
    }

    pub(super) fn lock(&self, results: &Path, key: &str) -> PathBuf {
        results.join(format!("{}.lock", self.stem(key)))
    }
}

/// The shard files of `key` under `results`, by their names.
pub(super) fn shard_files(results: &Path, key: &str) -> Vec<(Shard, PathBuf)> {
    let prefix = format!("{key}.shard-");
    let mut out: Vec<(Shard, PathBuf)> = std::fs::read_dir(results)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let rest = name.strip_prefix(&prefix)?.strip_suffix(".mcap")?;
            let (k, n) = rest.split_once("-of-")?;
            let shard = Shard {
                k: k.parse().ok()?,
                n: n.parse().ok()?,
            };
            Some((shard, e.path()))
        })
        .collect();
    out.sort_by_key(|(s, _)| (s.n, s.k));
    out
}

/// `Some(N)` when every shard `1..=N` of one split of `key` has a file.
pub(super) fn complete_set(results: &Path, key: &str) -> Option<usize> {
    let files = shard_files(results, key);
    let n = files.first()?.0.n;
    let all = (1..=n).all(|k| files.iter().any(|(s, _)| *s == Shard { k, n }));
    (all && files.iter().all(|(s, _)| s.n == n)).then_some(n)
}

/// The items of every shard file of `key`, one slot each of `slots`, and the split N: each
/// file is read and checked by `read` (its items with their slots) and, with `--verify`,
/// recomputed in part. Refused, naming every problem at once, when there is no shard, when
/// shards of more than one split are there, or when one is missing, damaged or unverified.
pub(super) fn gather<T>(
    manifest: &Path,
    key: &str,
    slots: usize,
    opts: &Options,
    log: &dyn Fn(&str),
    read: impl Fn(&Path, Shard) -> std::result::Result<Vec<(usize, T)>, String>,
) -> Result<(Vec<T>, usize)> {
    let results = &opts.results_dir;
    let files = shard_files(results, key);
    let mut problems = Vec::new();
    let mut splits: Vec<usize> = files.iter().map(|(s, _)| s.n).collect();
    splits.dedup();
    if files.is_empty() {
        problems.push(format!(
            "there is no shard file {}/{key}.shard-K-of-N.mcap; run `stickslip run {} --shard K/N` for each K first",
            results.display(),
            manifest.display()
        ));
    }
    if splits.len() > 1 {
        problems.push(format!(
            "shards of {} different splits (N = {}) are present; keep one split",
            splits.len(),
            splits
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let n = splits.first().copied().unwrap_or(0);
    let mut items: Vec<Option<T>> = (0..slots).map(|_| None).collect();
    if splits.len() == 1 {
        for k in 1..=n {
            let shard = Shard { k, n };
            let path = shard.file(results, key);
            if !path.exists() {
                problems.push(format!("shard {k}/{n} is missing ({})", path.display()));
                continue;
            }
            match read(&path, shard) {
                Ok(found) => {
                    if let Err(why) = super::reusable(&path, Ok::<_, String>(()), opts, log) {
                        problems.push(format!("{} did not verify: {why}", path.display()));
                    }
                    for (i, item) in found {
                        items[i] = Some(item);
                    }
                }
                Err(why) => problems.push(format!("{} {why}", path.display())),
            }
        }
    }
    if !problems.is_empty() {
        return Err(RunError::Merge {
            key: key.to_string(),
            problems: problems.join("; "),
        });
    }
    let items = items
        .into_iter()
        .map(|v| v.expect("every slot is in exactly one shard"))
        .collect();
    Ok((items, n))
}

/// Compute shard `shard` of `fig` into `results/<key>.shard-K-of-N.mcap`, or use that file
/// if it is there and verified. Checkpointed and resumable like a whole run.
pub fn run_shard<K: Kind>(
    fig: &Figure<K>,
    opts: &Options,
    shard: Shard,
    log: &dyn Fn(&str),
) -> Result<Outcome> {
    let owned = fig.owned(shard);
    let estimate = fig.check_cost(owned.len(), opts)?;
    let key = fig.key();
    let results = &opts.results_dir;
    std::fs::create_dir_all(results).map_err(io(results))?;
    let _lock = lock(&shard.lock(results, &key))?;
    let path = shard.file(results, &key);
    let check = || fig.check_shard(&path, &key, shard);
    if reuse(&path, check, opts, log, "no integration", false)? {
        return Ok(Outcome::Shard {
            path,
            unit: K::UNIT,
            computed: 0,
            resumed: 0,
            cached: true,
        });
    }
    log(&estimate);
    let start = std::time::SystemTime::now();
    let partial = shard.partial(results, &key);
    super::checkpoints(&partial, opts)?;
    let (items, resumed) = fig.compute(&key, &owned, &partial, opts, log)?;
    fig.write_shard(&key, shard, &owned, &items, &path)?;
    let _ = std::fs::remove_dir_all(&partial);
    note_provenance(
        RunInfo {
            key: &key,
            start,
            inputs: vec![fig.input().to_path_buf()],
            outputs: vec![path.clone()],
            shard: Some(format!("{}/{}", shard.k, shard.n)),
            engine: fig.engine(),
        },
        log,
    );
    Ok(Outcome::Shard {
        path,
        unit: K::UNIT,
        computed: owned.len() - resumed,
        resumed,
        cached: false,
    })
}

/// Merge the shards of `fig` into `results/<key>.mcap`. Refuses, writing nothing, unless
/// one split's shards are all there, whole, and of this key and split.
pub fn merge<K: Kind>(fig: &Figure<K>, opts: &Options, log: &dyn Fn(&str)) -> Result<Outcome> {
    let key = fig.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;
    // A damaged merge is merged again over; an unverified one is kept aside.
    let check = || fig.check_record(&paths.mcap, &key);
    if reuse(&paths.mcap, check, opts, log, "nothing to merge", true)? {
        return Ok(Outcome::Cached { path: paths.mcap });
    }
    let (path, shards) = merge_locked(fig, opts, log)?;
    Ok(Outcome::Merged { path, shards })
}

/// [`merge`] for a caller that holds the key's lock: the record written, and the split N.
pub(super) fn merge_locked<K: Kind>(
    fig: &Figure<K>,
    opts: &Options,
    log: &dyn Fn(&str),
) -> Result<(PathBuf, usize)> {
    let key = fig.key();
    let start = std::time::SystemTime::now();
    let results = &opts.results_dir;
    let read = |path: &Path, shard| fig.check_shard(path, &key, shard);
    let (items, n) = gather(fig.input(), &key, fig.slots(), opts, log, read)?;
    let path = Paths::new(results, &key).mcap;
    fig.write_merged(&key, &items, &path)?;
    let mut inputs = vec![fig.input().to_path_buf()];
    inputs.extend((1..=n).map(|k| Shard { k, n }.file(results, &key)));
    note_provenance(
        RunInfo {
            key: &key,
            start,
            inputs,
            outputs: vec![path.clone()],
            shard: Some(format!("merge of {n}")),
            engine: fig.engine(),
        },
        log,
    );
    log(&format!("merged {n} shards into {}", path.display()));
    Ok((path, n))
}
