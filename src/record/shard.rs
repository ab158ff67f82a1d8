//! The record of one shard: the exact verdicts of its points, nothing a report reads.
//!
//! A shard file has one channel, `/stickslip/verdict`, with one message per point of the
//! shard (floats written so they read back to the same bits), and a metadata record that
//! names the key, engine, config and `K/N`. [`read_shard`] verifies the file like a whole
//! record before anything in it is believed.

use super::channels::Channels;
use super::read::{parse, verify, Meta};
use super::{RecordError, Result};
use crate::classify::{Class, Verdict};
use crate::manifest::{Config, ENGINE};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

pub const TOPIC_VERDICT: &str = "/stickslip/verdict";
/// Name of the metadata record of a shard file.
pub const SHARD_METADATA: &str = "stickslip-shard";

/// One point's verdict, exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerdictMsg {
    pub point: u64,
    pub class_id: u64,
    pub amplitude: f64,
    pub max_separation: f64,
    pub diverged: bool,
    pub k_star: u64,
    pub stick_fraction: f64,
    pub stick_episodes: u64,
    pub period: u64,
    pub indicators: crate::indicators::Values,
}

impl VerdictMsg {
    fn new(id: usize, v: &Verdict) -> VerdictMsg {
        VerdictMsg {
            point: id as u64,
            class_id: v.class.code() as u64,
            amplitude: v.amplitude,
            max_separation: v.max_separation,
            diverged: v.k_star.is_some(),
            k_star: v.k_star.unwrap_or(0) as u64,
            stick_fraction: v.stick_fraction,
            stick_episodes: v.stick_episodes as u64,
            period: v.period as u64,
            indicators: v.indicators,
        }
    }

    /// The verdict, once its fields are ones a classifier of the time grid `tg` can give: a
    /// known class, a divergence sample in the observed window, counts that fit a verdict.
    /// A merge writes the record from these, so what it writes reads back.
    fn verdict(&self, tg: &crate::integrate::TimeGrid) -> Result<Verdict> {
        let bad = |what: String| RecordError::Point {
            point: self.point,
            what,
        };
        let class = u8::try_from(self.class_id)
            .ok()
            .and_then(Class::from_code)
            .ok_or_else(|| bad(format!("unknown class {}", self.class_id)))?;
        let window = tg.k_transient as u64..=tg.n_steps as u64;
        if self.diverged && !window.contains(&self.k_star) {
            return Err(bad(format!(
                "k_star {} is outside the observed window {}..={}",
                self.k_star,
                window.start(),
                window.end()
            )));
        }
        let count = |name: &str, n: u64| {
            u32::try_from(n).map_err(|_| bad(format!("{name} {n} is beyond what a verdict holds")))
        };
        Ok(Verdict {
            class,
            amplitude: self.amplitude,
            max_separation: self.max_separation,
            k_star: self.diverged.then_some(self.k_star as usize),
            stick_fraction: self.stick_fraction,
            stick_episodes: count("stick_episodes", self.stick_episodes)?,
            period: count("period", self.period)?,
            indicators: self.indicators,
        })
    }
}

/// What a shard file says about itself.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardRecord {
    pub key: String,
    pub engine: String,
    pub config: Config,
    pub k: usize,
    pub n: usize,
    /// `(point id, verdict)` in id order.
    pub verdicts: Vec<(usize, Verdict)>,
}

/// Write the shard `k` of `n` of `key`: `verdicts[m]` is the verdict of point `ids[m]`.
pub fn write_shard<W: Write + Seek>(
    w: W,
    config: &Config,
    key: &str,
    (k, n): (usize, usize),
    ids: &[usize],
    verdicts: &[Verdict],
) -> Result<W> {
    let schema = serde_json::json!({
        "title": "stickslip.Verdict", "type": "object",
        "properties": {
            "point": {"type": "integer"}, "class_id": {"type": "integer"},
            "amplitude": {"type": "number"}, "max_separation": {"type": "number"},
            "diverged": {"type": "boolean"}, "k_star": {"type": "integer"},
            "stick_fraction": {"type": "number"}, "stick_episodes": {"type": "integer"},
            "period": {"type": "integer"},
            "indicators": {"type": "object", "properties": {}}
        }
    });
    let mut out = Channels::create(
        w,
        ENGINE,
        vec![(TOPIC_VERDICT, "stickslip.Verdict", schema)],
    )?;
    for (&id, v) in ids.iter().zip(verdicts) {
        out.put_json(TOPIC_VERDICT, 0, &VerdictMsg::new(id, v))?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".into(), key.to_string());
    meta.insert("engine".into(), ENGINE.to_string());
    meta.insert(
        "config".into(),
        serde_json::to_string(config).expect("config serialises"),
    );
    meta.insert("shard".into(), format!("{k}/{n}"));
    meta.insert("points".into(), ids.len().to_string());
    out.finish(SHARD_METADATA, meta, None)
}

/// Verify a shard file and read it back.
pub fn read_shard(bytes: &[u8]) -> Result<ShardRecord> {
    verify(bytes)?;
    let fields = super::read::metadata_named(bytes, SHARD_METADATA)?.ok_or_else(|| {
        RecordError::Incomplete(format!(
            "no `{SHARD_METADATA}` metadata record: not a shard"
        ))
    })?;
    let meta = Meta::new("shard metadata", fields);
    let config = crate::manifest::recorded_config(&meta.get("config")?)
        .map_err(RecordError::InvalidConfig)?;
    let shard = meta.get("shard")?;
    let (k, n) = shard
        .split_once('/')
        .and_then(|(k, n)| Some((k.parse().ok()?, n.parse().ok()?)))
        .ok_or_else(|| RecordError::Incomplete(format!("shard `{shard}` is not K/N")))?;
    let tg = config.time_grid();
    let mut verdicts = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        let m = m?;
        if m.channel.topic == TOPIC_VERDICT {
            let msg: VerdictMsg = parse(TOPIC_VERDICT, &m.data)?;
            verdicts.push((msg.point as usize, msg.verdict(&tg)?));
        }
    }
    verdicts.sort_by_key(|(id, _)| *id);
    Ok(ShardRecord {
        key: meta.get("key")?,
        engine: meta.get("engine")?,
        config,
        k,
        n,
        verdicts,
    })
}
