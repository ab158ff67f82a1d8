//! The one MCAP writer behind every stickslip file (map records, shards, the other kinds):
//! JSON channels with `jsonschema` schemas, messages numbered per channel, a metadata
//! record and an optional attachment of the resolved config. The bytes depend only on
//! what is written and in which order.

use super::schema::ATTACHMENT_NAME;
use super::{RecordError, Result};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions};
use serde_json::Value;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The writer settings of every stickslip file: a fixed library string, no profile,
/// single-threaded zstd at level 1, so the bytes depend only on what is written.
pub fn options(library: &str) -> WriteOptions {
    WriteOptions::new()
        .library(format!("stickslip {library}"))
        .profile("")
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
}

/// A message serialised as JSON, or the error that names its topic.
pub fn to_json<T: serde::Serialize>(topic: &str, msg: &T) -> Result<Vec<u8>> {
    serde_json::to_vec(msg).map_err(|source| RecordError::Json {
        topic: topic.into(),
        source,
    })
}

/// An open file with its channels.
pub struct Channels<W: Write + Seek> {
    out: mcap::Writer<W>,
    ids: BTreeMap<&'static str, u16>,
    seq: BTreeMap<&'static str, u32>,
}

impl<W: Write + Seek> Channels<W> {
    /// Start a file written by `library` (the engine string) with one JSON channel per
    /// `(topic, schema name, schema)`, in that order.
    pub fn create(
        w: W,
        library: &str,
        channels: Vec<(&'static str, &'static str, Value)>,
    ) -> Result<Self> {
        let mut out = options(library).create(w)?;
        let mut ids = BTreeMap::new();
        for (topic, name, schema) in channels {
            let schema_id = out.add_schema(
                name,
                "jsonschema",
                &serde_json::to_vec(&schema).expect("schema"),
            )?;
            ids.insert(
                topic,
                out.add_channel(schema_id, topic, "json", &BTreeMap::new())?,
            );
        }
        Ok(Channels {
            out,
            ids,
            seq: BTreeMap::new(),
        })
    }

    /// Write one message on `topic` at `log_time` (also its publish time).
    pub fn put(&mut self, topic: &'static str, log_time: u64, bytes: &[u8]) -> Result<()> {
        let s = self.seq.entry(topic).or_insert(0);
        let header = MessageHeader {
            channel_id: self.ids[topic],
            sequence: *s,
            log_time,
            publish_time: log_time,
        };
        *s += 1;
        self.out.write_to_known_channel(&header, bytes)?;
        Ok(())
    }

    /// Serialise `msg` and write it on `topic` at `log_time`.
    pub fn put_json<T: serde::Serialize>(
        &mut self,
        topic: &'static str,
        log_time: u64,
        msg: &T,
    ) -> Result<()> {
        self.put(topic, log_time, &to_json(topic, msg)?)
    }

    /// End the file with the metadata record `name` and, when given, the resolved config
    /// as the attachment `manifest.json`.
    pub fn finish(
        mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
        config: Option<Vec<u8>>,
    ) -> Result<W> {
        self.out.write_metadata(&Metadata {
            name: name.into(),
            metadata,
        })?;
        if let Some(data) = config {
            self.out.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: ATTACHMENT_NAME.into(),
                media_type: "application/json".into(),
                data: Cow::Owned(data),
            })?;
        }
        self.out.finish()?;
        Ok(self.out.into_inner())
    }
}
