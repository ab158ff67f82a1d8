//! The MCAP record of a kind, through its [`Kind::write`] and [`Kind::read`]; and the
//! record that every kind but the map writes: its parts as JSON messages with JSON schemas
//! (the kind's [`Kind::channels`]), the resolved config and key in the `stickslip` metadata
//! record (with `kind`), the config as an attachment. Written with the map's deterministic
//! writer settings and verified by the map's reader (every CRC) before anything in it is
//! believed; the kind then reads its data back from the messages.

use super::{config_json, config_pretty, recorded_config, FigureRecord, Kind, Message, Messages};
use crate::record::channels::Channels;
use crate::record::read::Meta;
use crate::record::schema::METADATA_NAME;
use crate::record::{RecordError, Result};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The version of the layout of a kind's record.
pub const FIGURE_FORMAT_VERSION: &str = "4";

/// Write the record of a kind's parts to `w`, as the messages `messages` (the kind's
/// [`Kind::channels`], with the config in the metadata and as an attachment); the bytes
/// depend only on the inputs. The [`Kind::write`] of every kind but the map.
pub fn write_messages<K: Kind, W: Write + Seek>(
    w: W,
    key: &str,
    config: &K::Config,
    messages: Messages,
) -> Result<W> {
    let mut out = Channels::create(w, K::ENGINE, K::channels(config))?;
    for (topic, log_time, bytes) in messages {
        out.put(topic, log_time, &bytes)?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), key.to_string());
    meta.insert("engine".to_string(), K::ENGINE.to_string());
    meta.insert("kind".to_string(), K::NAME.to_string());
    meta.insert("config".to_string(), config_json::<K>(config));
    meta.insert(
        "format_version".to_string(),
        FIGURE_FORMAT_VERSION.to_string(),
    );
    out.finish(METADATA_NAME, meta, Some(config_pretty::<K>(config)))
}

/// The `kind` a verified record's metadata names; a map's names none.
pub fn kind(bytes: &[u8]) -> Result<String> {
    let kind = crate::record::read::metadata(bytes)?.remove("kind");
    Ok(kind.unwrap_or_else(|| crate::manifest::kinds::DEFAULT_KIND.into()))
}

/// The [`Kind::write`] and [`Kind::read`] of a kind whose record is its messages, inside
/// its `impl Kind`: `messages(config, parts) -> record::Result<Messages>` makes them, and
/// `data(config, messages) -> record::Result<Data>` reads them back and checks them whole.
///
/// ```ignore
/// impl Kind for Friction {
///     // ...
///     stickslip::message_record!(Self::messages, Self::data);
/// }
/// ```
#[macro_export]
macro_rules! message_record {
    ($messages:path, $data:path) => {
        fn write<W: std::io::Write + std::io::Seek + Send>(
            w: W,
            key: &str,
            config: &Self::Config,
            parts: &[Self::Part],
        ) -> $crate::record::Result<W> {
            let messages = $messages(config, parts)?;
            $crate::experiment::record::write_messages::<Self, W>(w, key, config, messages)
        }

        fn read(bytes: &[u8]) -> $crate::record::Result<$crate::experiment::FigureRecord<Self>> {
            $crate::experiment::record::read_messages::<Self>(bytes, $data)
        }
    };
}

/// Write the record of `parts` of kind `K` ([`Kind::write`]).
pub fn write<K: Kind, W: Write + Seek + Send>(
    w: W,
    key: &str,
    config: &K::Config,
    parts: &[K::Part],
) -> Result<W> {
    K::write(w, key, config, parts)
}

/// Verify `bytes` completely and read back a record of kind `K` ([`Kind::read`]).
pub fn read<K: Kind>(bytes: &[u8]) -> Result<FigureRecord<K>> {
    K::read(bytes)
}

/// Verify `bytes` completely and read back a record written by [`write_messages`]: its
/// version, its config (with the manifest's checks), and its data from its messages (in
/// file order) by `data`, which checks them whole against the config. The [`Kind::read`]
/// of every kind but the map.
pub fn read_messages<K: Kind>(
    bytes: &[u8],
    data: impl FnOnce(&K::Config, &[Message]) -> Result<K::Data>,
) -> Result<FigureRecord<K>> {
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
    let data = data(&config, &messages)?;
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
