//! Shards of a manifest of any kind: shard `K` of `N` owns the parts [`Kind::owned`] gives
//! (by default every `N`-th part, parts `K - 1`, `K - 1 + N`, ... of [`Kind::parts`]; a
//! map's every `N`-th batch of SIMD lanes), computed and checkpointed like a whole run,
//! and written as `results/<key>.shard-K-of-N.mcap`: one message per part on
//! [`TOPIC_PART`] (the part in its checkpoint form), with the config, key and split in the
//! `stickslip` metadata. A part is a pure function of the config, so a shard computed
//! anywhere holds the parts of a whole run. [`super::shard::merge`] checks that every shard
//! of one split is whole and belongs to this key and split, puts the parts in record order,
//! and writes the record through the same writer as a whole run (the same bytes), read back
//! before anything is renamed into place.
//!
//! A shard file is read as untrusted input: its CRCs, its config (checked like a manifest),
//! its key against that config, and each part against the name it is filed under.

use super::shard::Shard;
use crate::experiment::{config_json, recorded_config, Figure, Kind, Stored};
use crate::record::channels::Channels;
use crate::record::schema::METADATA_NAME;
use crate::record::RecordError;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;

/// The topic of a shard file's parts.
pub const TOPIC_PART: &str = "/stickslip/shard_part";
/// The version of the layout of a kind's shard file.
pub const SHARD_FORMAT_VERSION: &str = "2";

/// A kind's shard file read back and checked on its own.
#[derive(Debug)]
pub struct FigureShard<K: Kind> {
    pub key: String,
    /// The engine that wrote it.
    pub engine: String,
    pub config: K::Config,
    pub k: usize,
    pub n: usize,
    /// `(index, part)` in the order of [`owned`].
    pub parts: Vec<(usize, K::Part)>,
}

fn incomplete(why: String) -> RecordError {
    RecordError::Incomplete(why)
}

/// Write shard `(k, n)` of `config`'s parts `parts` (indices and parts, in order).
pub fn write_shard<K: Kind, W: std::io::Write + std::io::Seek>(
    w: W,
    config: &K::Config,
    key: &str,
    (k, n): (usize, usize),
    parts: &[(usize, &K::Part)],
) -> std::result::Result<W, RecordError> {
    let schema = json!({
        "title": "stickslip.ShardPart", "type": "object",
        "properties": {"key": {"type": "string"}, "part": {"type": "string"}, "data": {"type": "object"}},
        "required": ["key", "part", "data"]
    });
    let mut out = Channels::create(
        w,
        K::ENGINE,
        vec![(TOPIC_PART, "stickslip.ShardPart", schema)],
    )?;
    let names = K::parts(config);
    for (seq, &(i, part)) in parts.iter().enumerate() {
        let stored = Stored::<K> {
            key: key.to_string(),
            part: names[i].clone(),
            data: part.clone(),
        };
        out.put_json(TOPIC_PART, seq as u64, &stored)?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), key.to_string());
    meta.insert("engine".to_string(), K::ENGINE.to_string());
    meta.insert("kind".to_string(), K::NAME.to_string());
    meta.insert("config".to_string(), config_json::<K>(config));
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
pub fn read_shard<K: Kind>(bytes: &[u8]) -> std::result::Result<FigureShard<K>, RecordError> {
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
    let config = recorded_config::<K>(&get("config")?).map_err(RecordError::InvalidConfig)?;
    let split = get("shard")?;
    let shard = Shard::parse(&split).map_err(|e| incomplete(format!("its split: {e}")))?;
    let names = K::parts(&config);
    let want = K::owned(&config, (shard.k, shard.n));
    let mut parts = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        let m = m?;
        if m.channel.topic != TOPIC_PART {
            return Err(incomplete(format!("a message on {}", m.channel.topic)));
        }
        let s: Stored<K> = crate::record::read::parse(TOPIC_PART, &m.data)?;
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
        K::check_part(&config, &s.data)
            .map_err(|why| incomplete(format!("part {:?}: {why}", s.part)))?;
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
        engine: get("engine")?,
        config,
        k: shard.k,
        n: shard.n,
        parts,
    })
}

/// The shard at `path`, if it is whole and is shard `shard` of `fig`; otherwise why not.
pub(super) fn check_shard<K: Kind>(
    path: &Path,
    fig: &Figure<K>,
    key: &str,
    shard: Shard,
) -> std::result::Result<FigureShard<K>, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let s = read_shard::<K>(&bytes).map_err(|e| format!("damaged: {e}"))?;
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
