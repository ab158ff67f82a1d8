//! The MCAP record of a kind: its parts as JSON messages with JSON schemas (the kind's
//! [`Kind::channels`] and [`Kind::messages`]), the resolved config and key in the
//! `stickslip` metadata record (with `kind`), the config as an attachment. Written with the
//! map's deterministic writer settings and verified by the map's reader (every CRC) before
//! anything in it is believed; the kind then reads its data back from the messages.

use super::{config_json, config_pretty, recorded_config, Kind, Message, FIGURE_ENGINE};
use crate::record::channels::Channels;
use crate::record::read::Meta;
use crate::record::schema::METADATA_NAME;
use crate::record::{RecordError, Result};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The version of the layout of a kind's record.
pub const FIGURE_FORMAT_VERSION: &str = "4";

/// What a report gets back from a verified record.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRecord<K: Kind> {
    pub key: String,
    pub engine: String,
    pub config: K::Config,
    pub data: K::Data,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
}

/// Write the record of a kind's `parts` to `w`; the bytes depend only on the inputs.
pub fn write<K: Kind, W: Write + Seek>(
    w: W,
    key: &str,
    config: &K::Config,
    parts: &[K::Part],
) -> Result<W> {
    let mut out = Channels::create(w, FIGURE_ENGINE, K::channels(config))?;
    for (topic, log_time, bytes) in K::messages(config, parts)? {
        out.put(topic, log_time, &bytes)?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), key.to_string());
    meta.insert("engine".to_string(), FIGURE_ENGINE.to_string());
    meta.insert("kind".to_string(), K::NAME.to_string());
    meta.insert("config".to_string(), config_json::<K>(config));
    meta.insert(
        "format_version".to_string(),
        FIGURE_FORMAT_VERSION.to_string(),
    );
    out.finish(METADATA_NAME, meta, Some(config_pretty::<K>(config)))
}

/// The `kind` a verified record's metadata names: `None` for a map, which names none.
pub fn kind(bytes: &[u8]) -> Result<Option<String>> {
    Ok(crate::record::read::metadata(bytes)?.remove("kind"))
}

/// Verify `bytes` completely and read back a record of kind `K`.
pub fn read<K: Kind>(bytes: &[u8]) -> Result<FigureRecord<K>> {
    crate::record::verify(bytes)?;
    let meta = Meta::new("metadata", crate::record::read::metadata(bytes)?);
    let found = meta.get("format_version")?;
    if found != FIGURE_FORMAT_VERSION {
        return Err(RecordError::Version {
            found,
            wanted: FIGURE_FORMAT_VERSION,
        });
    }
    let config = recorded_config::<K>(&meta.get("config")?).map_err(RecordError::InvalidConfig)?;
    let mut counts = BTreeMap::new();
    let mut held = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        let m = m?;
        crate::record::read::count(&mut counts, &m.channel.topic);
        held.push((m.channel, m.log_time, m.data));
    }
    let messages: Vec<Message> = held
        .iter()
        .map(|(channel, log_time, data)| Message {
            topic: channel.topic.as_str(),
            log_time: *log_time,
            data,
        })
        .collect();
    let data = K::data(&config, &messages)?;
    Ok(FigureRecord {
        key: meta.get("key")?,
        engine: meta.get("engine")?,
        config,
        data,
        counts,
    })
}

/// The parts of a record read back, in the order of [`Kind::parts`].
pub fn recorded_parts<K: Kind>(rec: &FigureRecord<K>) -> Vec<K::Part> {
    K::recorded_parts(&rec.config, &rec.data)
}

/// The log time of `t` seconds, in ns.
pub fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}
