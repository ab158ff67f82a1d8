//! Shards of a kind's manifest: shard `K` of `N` owns every `N`-th part (parts `K - 1`,
//! `K - 1 + N`, ... of [`experiment::parts`]), computed and checkpointed like a whole run,
//! and written as `results/<key>.shard-K-of-N.mcap`: one message per part on
//! [`TOPIC_PART`] (the part in its checkpoint form), with the config, key and split in the
//! `stickslip` metadata. A part is a pure function of the config, so a shard computed
//! anywhere holds the parts of a whole run. [`merge`] checks that every shard of one split
//! is whole and belongs to this key and split, puts the parts in record order, writes the
//! record through the same writer as a whole run (the same bytes), and reads it back before
//! anything is renamed into place.
//!
//! A shard file is read as untrusted input: its CRCs, its config (checked like a manifest),
//! its key against that config, and each part against the name it is filed under.

use super::parts::{check_cost, compute_parts, log_estimate, FigureOutcome, Stored};
use super::shard::{gather, shard_files, Shard};
use super::{io, lock, note_provenance, write_with, Options, Paths, Result, RunError};
use crate::experiment::{self, record, Part};
use crate::manifest::kinds::{recorded_config, FigureConfig, FIGURE_ENGINE};
use crate::manifest::Figure;
use crate::record::channels::Channels;
use crate::record::schema::METADATA_NAME;
use crate::record::RecordError;
use crate::results::check_figure as check_cached;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The topic of a shard file's parts.
pub const TOPIC_PART: &str = "/stickslip/shard_part";
/// The version of the layout of a kind's shard file.
pub const SHARD_FORMAT_VERSION: &str = "1";

/// The part indices shard `shard` owns among `parts`.
pub fn owned(shard: Shard, parts: usize) -> Vec<usize> {
    (shard.k - 1..parts).step_by(shard.n).collect()
}

/// A kind's shard file read back and checked on its own.
#[derive(Debug)]
pub struct FigureShard {
    pub key: String,
    pub config: FigureConfig,
    pub k: usize,
    pub n: usize,
    /// `(index, part)` in the order of [`owned`].
    pub parts: Vec<(usize, Part)>,
}

fn incomplete(why: String) -> RecordError {
    RecordError::Incomplete(why)
}

/// Write shard `(k, n)` of `config`'s parts `parts` (indices and parts, in order).
pub fn write_shard<W: std::io::Write + std::io::Seek>(
    w: W,
    config: &FigureConfig,
    key: &str,
    (k, n): (usize, usize),
    parts: &[(usize, &Part)],
) -> std::result::Result<W, RecordError> {
    let schema = json!({
        "title": "stickslip.ShardPart", "type": "object",
        "properties": {"key": {"type": "string"}, "part": {"type": "string"}, "data": {"type": "object"}},
        "required": ["key", "part", "data"]
    });
    let mut out = Channels::create(
        w,
        FIGURE_ENGINE,
        vec![(TOPIC_PART, "stickslip.ShardPart", schema)],
    )?;
    let names = experiment::parts(config);
    for (seq, &(i, part)) in parts.iter().enumerate() {
        let stored = Stored {
            key: key.to_string(),
            part: names[i].clone(),
            data: part.clone(),
        };
        out.put_json(TOPIC_PART, seq as u64, &stored)?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), key.to_string());
    meta.insert("engine".to_string(), FIGURE_ENGINE.to_string());
    meta.insert("kind".to_string(), config.kind().to_string());
    meta.insert(
        "config".to_string(),
        serde_json::to_string(config).expect("config serialises"),
    );
    meta.insert("shard".to_string(), format!("{k}/{n}"));
    meta.insert(
        "shard_format_version".to_string(),
        SHARD_FORMAT_VERSION.to_string(),
    );
    out.finish(METADATA_NAME, meta, None)
}

/// Whether the metadata of a file is a kind's shard's.
pub fn is_figure_shard(meta: &BTreeMap<String, String>) -> bool {
    meta.contains_key("kind") && meta.contains_key("shard")
}

/// Verify `bytes` completely and read back a kind's shard: its CRCs, its config (with the
/// manifest's checks), its split, and every part under the name of its index.
pub fn read_shard(bytes: &[u8]) -> std::result::Result<FigureShard, RecordError> {
    crate::record::verify(bytes)?;
    let meta = crate::record::read::metadata(bytes)?;
    let get = |name: &str| {
        meta.get(name)
            .cloned()
            .ok_or_else(|| incomplete(format!("no `{name}` in its metadata")))
    };
    let found = get("shard_format_version")?;
    if found != SHARD_FORMAT_VERSION {
        return Err(RecordError::Version {
            found,
            wanted: SHARD_FORMAT_VERSION,
        });
    }
    let config = recorded_config(&get("config")?).map_err(RecordError::InvalidConfig)?;
    let split = get("shard")?;
    let shard = Shard::parse(&split).map_err(|e| incomplete(format!("its split: {e}")))?;
    let names = experiment::parts(&config);
    let want = owned(shard, names.len());
    let mut parts = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        let m = m?;
        if m.channel.topic != TOPIC_PART {
            return Err(incomplete(format!("a message on {}", m.channel.topic)));
        }
        let s: Stored = crate::record::read::parse(TOPIC_PART, &m.data)?;
        let Some(&i) = want.get(parts.len()) else {
            return Err(incomplete(format!(
                "more than the {} parts shard {split} owns",
                want.len()
            )));
        };
        if s.part != names[i] {
            return Err(incomplete(format!(
                "part {:?} where shard {split} holds {:?} next",
                s.part, names[i]
            )));
        }
        parts.push((i, s.data));
    }
    if parts.len() != want.len() {
        return Err(incomplete(format!(
            "{} of the {} parts shard {split} owns",
            parts.len(),
            want.len()
        )));
    }
    Ok(FigureShard {
        key: get("key")?,
        config,
        k: shard.k,
        n: shard.n,
        parts,
    })
}

/// The shard at `path`, if it is whole and is shard `shard` of `fig`; otherwise why not.
fn check_shard(
    path: &Path,
    fig: &Figure,
    key: &str,
    shard: Shard,
) -> std::result::Result<FigureShard, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let s = read_shard(&bytes).map_err(|e| format!("damaged: {e}"))?;
    if s.key != key {
        return Err(format!("belongs to another key ({})", s.key));
    }
    if s.config != fig.config {
        return Err("its recorded config differs from the manifest".into());
    }
    if (s.k, s.n) != (shard.k, shard.n) {
        return Err(format!("says it is shard {}/{}", s.k, s.n));
    }
    Ok(s)
}

/// Compute shard `shard` of `fig` into `results/<key>.shard-K-of-N.mcap`, or use that file
/// if it is there and verified. Checkpointed and resumable like a whole run.
pub fn run_shard(
    fig: &Figure,
    opts: &Options,
    shard: Shard,
    log: &dyn Fn(&str),
) -> Result<FigureOutcome> {
    let names = experiment::parts(&fig.config);
    let mine = owned(shard, names.len());
    let seconds = check_cost(fig, mine.len() as f64 / names.len().max(1) as f64, opts)?;
    let key = fig.key();
    let results = &opts.results_dir;
    std::fs::create_dir_all(results).map_err(io(results))?;
    let _lock = lock(&shard.lock(results, &key))?;
    let path = shard.file(results, &key);
    let check = || check_shard(&path, fig, &key, shard);
    if super::reuse(&path, check, opts, log, "no integration", false)? {
        return Ok(FigureOutcome::Shard {
            path,
            computed: 0,
            resumed: 0,
            cached: true,
        });
    }
    log_estimate(seconds, mine.len(), names.len(), log);
    let start = std::time::SystemTime::now();
    let partial = shard.partial(results, &key);
    let (parts, resumed) = compute_parts(fig, &key, &mine, &partial, opts, log)?;
    let held: Vec<(usize, &Part)> = mine.iter().copied().zip(&parts).collect();
    write_with(&path, |w| {
        write_shard(w, &fig.config, &key, (shard.k, shard.n), &held)
    })?;
    let _ = std::fs::remove_dir_all(&partial);
    note_provenance(
        super::provenance::RunInfo {
            key: &key,
            start,
            inputs: vec![fig.path.clone()],
            outputs: vec![path.clone()],
            shard: Some(format!("{}/{}", shard.k, shard.n)),
            engine: FIGURE_ENGINE,
        },
        log,
    );
    Ok(FigureOutcome::Shard {
        path,
        computed: mine.len() - resumed,
        resumed,
        cached: false,
    })
}

/// Merge the shards of `fig` into `results/<key>.mcap`. Refuses, writing nothing, unless
/// one split's shards are all there, whole, and of this key and split.
pub fn merge(fig: &Figure, opts: &Options, log: &dyn Fn(&str)) -> Result<FigureOutcome> {
    let key = fig.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;
    // A damaged merge is merged again over; an unverified one is kept aside.
    let check = || check_cached(&paths.mcap, fig, &key);
    if super::reuse(&paths.mcap, check, opts, log, "nothing to merge", true)? {
        return Ok(FigureOutcome::Cached { path: paths.mcap });
    }
    let shards = shard_files(&opts.results_dir, &key)
        .first()
        .map_or(0, |(s, _)| s.n);
    merge_locked(fig, opts, log).map(|path| FigureOutcome::Merged { path, shards })
}

/// [`merge`] for a caller that holds the key's lock; the path of the record written.
pub(super) fn merge_locked(fig: &Figure, opts: &Options, log: &dyn Fn(&str)) -> Result<PathBuf> {
    let key = fig.key();
    let start = std::time::SystemTime::now();
    let results = &opts.results_dir;
    let read = |path: &Path, shard| check_shard(path, fig, &key, shard).map(|s| s.parts);
    let slots = experiment::parts(&fig.config).len();
    let (parts, n) = gather(&fig.path, &key, slots, opts, log, read)?;
    // The parts came from files: the record they make must read back to them, before it
    // is put where a run would reuse it.
    let mut bytes = Vec::new();
    let written = record::write(std::io::Cursor::new(&mut bytes), &key, &fig.config, &parts)
        .map(|_| ())
        .and_then(|()| record::read(&bytes))
        .and_then(|rec| {
            (record::recorded_parts(&rec) == parts)
                .then_some(())
                .ok_or_else(|| incomplete("its parts do not read back as written".into()))
        });
    if let Err(e) = written {
        return Err(RunError::Merge {
            key,
            problems: format!("the shards' parts do not make a record: {e}"),
        });
    }
    let path = Paths::new(results, &key).mcap;
    write_with(&path, |mut w| {
        std::io::Write::write_all(&mut w, &bytes).map_err(RecordError::from)?;
        Ok(w)
    })?;
    let mut inputs = vec![fig.path.clone()];
    inputs.extend((1..=n).map(|k| Shard { k, n }.file(results, &key)));
    note_provenance(
        super::provenance::RunInfo {
            key: &key,
            start,
            inputs,
            outputs: vec![path.clone()],
            shard: Some(format!("merge of {n}")),
            engine: FIGURE_ENGINE,
        },
        log,
    );
    log(&format!("merged {n} shards into {}", path.display()));
    Ok(path)
}
