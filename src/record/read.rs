//! Reading a record back, after checking that it is whole.

use super::schema::*;
use super::{RecordError, Result};
use crate::manifest::Config;
use std::collections::{BTreeMap, BTreeSet};

/// What a report needs from a record.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    pub key: String,
    pub engine: String,
    pub config: Config,
    /// One message per grid point, in id order.
    pub points: Vec<PointMsg>,
    /// The verdict each point message holds, in id order (the writer makes the message of
    /// it, which the reader checks).
    pub verdicts: Vec<crate::classify::Verdict>,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
}

const MAGIC_LEN: usize = 8;
const FOOTER_RECORD_LEN: usize = 1 + 8 + 8 + 8 + 4;
const DATA_END_RECORD_LEN: usize = 1 + 8 + 4;

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

/// Check that `bytes` is a complete MCAP file: both magics, a summary, and every CRC
/// (data section, summary section, each chunk) as stored.
pub fn verify(bytes: &[u8]) -> Result<()> {
    verify_envelope(bytes)?;
    for m in checked_messages(bytes)? {
        m?;
    }
    Ok(())
}

/// Messages with chunk CRCs checked as each chunk is decompressed.
fn checked_messages(bytes: &[u8]) -> Result<mcap::MessageStream<'_>> {
    Ok(mcap::MessageStream::new_with_options(
        bytes,
        mcap::read::Options::ValidateChunkCrcs.into(),
    )?)
}

/// Everything [`verify`] checks except the chunk CRCs, which need a pass over the
/// messages; [`read`] checks those in the pass that reads the points.
fn verify_envelope(bytes: &[u8]) -> Result<()> {
    let footer = mcap::read::footer(bytes).map_err(|e| {
        RecordError::Incomplete(format!(
            "no valid footer ({e}); the file was probably cut short"
        ))
    })?;
    if footer.summary_start == 0 {
        return Err(RecordError::Incomplete("no summary section".into()));
    }
    let summary_start = footer.summary_start as usize;
    if summary_start < MAGIC_LEN + DATA_END_RECORD_LEN
        || summary_start > bytes.len() - MAGIC_LEN - FOOTER_RECORD_LEN
    {
        return Err(RecordError::Incomplete(
            "summary offset outside the file".into(),
        ));
    }
    // The data section runs from the start of the file to the data-end record, whose CRC
    // covers it; the footer's CRC covers the summary section and the footer up to itself.
    let data_end = summary_start - DATA_END_RECORD_LEN;
    if bytes[data_end] != 0x0F {
        return Err(RecordError::Incomplete(
            "no data-end record before the summary".into(),
        ));
    }
    let stored = u32_at(bytes, summary_start - 4);
    let computed = crc32fast::hash(&bytes[..data_end]);
    if stored != 0 && stored != computed {
        return Err(RecordError::Crc {
            what: "data section",
            stored,
            computed,
        });
    }
    let crc_at = bytes.len() - MAGIC_LEN - 4;
    let stored = footer.summary_crc;
    let computed = crc32fast::hash(&bytes[summary_start..crc_at]);
    if stored != 0 && stored != computed {
        return Err(RecordError::Crc {
            what: "summary section",
            stored,
            computed,
        });
    }
    if mcap::Summary::read(bytes)?.is_none() {
        return Err(RecordError::Incomplete("no summary section".into()));
    }
    Ok(())
}

/// A metadata record read back: its fields by name, each missing one an error that names it.
pub struct Meta {
    /// What the record is called in errors ("metadata", "shard metadata").
    what: &'static str,
    pub fields: BTreeMap<String, String>,
}

impl Meta {
    pub fn new(what: &'static str, fields: BTreeMap<String, String>) -> Meta {
        Meta { what, fields }
    }

    /// The field `k`.
    pub fn get(&self, k: &str) -> Result<String> {
        self.fields
            .get(k)
            .cloned()
            .ok_or_else(|| RecordError::Incomplete(format!("{} has no `{k}`", self.what)))
    }

    /// The field `k` parsed as JSON (the config).
    pub fn json<T: serde::de::DeserializeOwned>(&self, k: &str) -> Result<T> {
        serde_json::from_str(&self.get(k)?).map_err(|source| RecordError::Json {
            topic: format!("metadata `{k}`"),
            source,
        })
    }
}

/// The `stickslip` metadata record of a file (verified or not: it is read through a
/// checked index, see [`metadata_named`]).
pub fn metadata(bytes: &[u8]) -> Result<BTreeMap<String, String>> {
    metadata_named(bytes, METADATA_NAME)?
        .ok_or_else(|| RecordError::Incomplete(format!("no `{METADATA_NAME}` metadata record")))
}

/// The metadata record `name` of a file, through its summary's index; `None` when the
/// summary indexes none of that name. The index is checked against the file first: the
/// MCAP reader adds its offset and length without checking, so a damaged index in a file
/// from elsewhere would make it slice outside the file and panic.
pub fn metadata_named(bytes: &[u8], name: &str) -> Result<Option<BTreeMap<String, String>>> {
    let summary = mcap::Summary::read(bytes)?
        .ok_or_else(|| RecordError::Incomplete("no summary section".into()))?;
    let Some(index) = summary.metadata_indexes.iter().find(|i| i.name == name) else {
        return Ok(None);
    };
    let inside = index
        .offset
        .checked_add(index.length)
        .is_some_and(|end| end <= bytes.len() as u64);
    if !inside {
        return Err(RecordError::Incomplete(format!(
            "the index of metadata record `{name}` points outside the file"
        )));
    }
    Ok(Some(mcap::read::metadata(bytes, index)?.metadata))
}

/// Verify `bytes` and read back the key, config and per-point results.
pub fn read(bytes: &[u8]) -> Result<Recorded> {
    Ok(read_traced(bytes, &BTreeSet::new())?.0)
}

/// [`read`], and in the same pass [`point_traces`] of `traced`. A map's `verify` does not
/// use it yet: it draws its sample after reading the record, so it reads the sampled points'
/// messages in a second pass ([`point_traces`]), beside the recomputation.
pub fn read_traced(
    bytes: &[u8],
    traced: &BTreeSet<u64>,
) -> Result<(Recorded, BTreeMap<u64, Trace>)> {
    verify_envelope(bytes)?;
    let meta = Meta::new("metadata", metadata(bytes)?);
    let found = meta.get("format_version")?;
    if found != super::schema::FORMAT_VERSION {
        return Err(RecordError::Version {
            found,
            wanted: super::schema::FORMAT_VERSION,
        });
    }
    let config = crate::manifest::recorded_config(&meta.get("config")?)
        .map_err(RecordError::InvalidConfig)?;
    struct Part<'a> {
        points: Vec<PointMsg>,
        counts: BTreeMap<String, u64>,
        traces: Traces<'a>,
    }
    let parts = fold_messages(
        bytes,
        || Part {
            points: Vec::new(),
            counts: BTreeMap::new(),
            traces: Traces::new(traced),
        },
        |part, topic, data| {
            count(&mut part.counts, topic);
            if topic == TOPIC_POINT {
                part.points.push(parse::<PointMsg>(TOPIC_POINT, data)?);
                Ok(())
            } else {
                part.traces.visit(topic, data)
            }
        },
    )?;
    let (mut points, mut counts, mut traces) = (Vec::new(), BTreeMap::new(), BTreeMap::new());
    for part in parts {
        points.extend(part.points);
        for (topic, n) in part.counts {
            *counts.entry(topic).or_insert(0) += n;
        }
        part.traces.append_to(&mut traces);
    }
    points.sort_by_key(|p| p.point);
    let n = config.grid.v_star.n * config.grid.gamma.n;
    if points.len() != n || points.iter().enumerate().any(|(k, p)| p.point != k as u64) {
        return Err(RecordError::Incomplete(format!(
            "{} point messages for a grid of {n} points",
            points.len()
        )));
    }
    let verdicts = consistent(&config, &points)?;
    let rec = Recorded {
        key: meta.get("key")?,
        engine: meta.get("engine")?,
        config,
        points,
        verdicts,
        counts,
    };
    Ok((rec, traces))
}

/// Every point message is what the writer makes of its own verdict under the record's
/// config: its node and coordinates, its class code, flags and chaos type, its threshold,
/// its Melnikov threshold and side, its divergence time (a sample of the observed window),
/// its indicators' verdicts, and whether it is traced (the choice the writer makes from
/// every point's class). A report counts and places points by these fields, so a record
/// from elsewhere whose fields contradict each other is refused, naming the point and the
/// first field that does.
fn consistent(config: &Config, points: &[PointMsg]) -> Result<Vec<crate::classify::Verdict>> {
    let grid = config.grid();
    let classes: Vec<_> = points.iter().map(|p| p.class).collect();
    let traced: BTreeSet<usize> = super::select::recorded_points(&grid, &config.record, &classes)
        .into_iter()
        .collect();
    let tg = config.time_grid();
    let mut verdicts = Vec::with_capacity(points.len());
    for (id, p) in points.iter().enumerate() {
        let fail = |what: String| RecordError::Point {
            point: p.point,
            what,
        };
        let verdict = verdict_of(p, &tg).map_err(fail)?;
        let again = super::write::point_msg(config, id, &verdict, traced.contains(&id));
        verdicts.push(verdict);
        // As JSON text too, not only as numbers: `-0.0 == 0.0`, and the CSV prints the
        // sign the record holds.
        if *p == again && serde_json::to_vec(p).ok() == serde_json::to_vec(&again).ok() {
            continue;
        }
        if let Some((field, found, made)) = first_difference(p, &again) {
            return Err(fail(format!(
                "{field} {found}, where the writer makes {made} of the point's own verdict and the record's config"
            )));
        }
    }
    Ok(verdicts)
}

/// The verdict a point message holds: the classifier's fields, the divergence sample from
/// `t_star` (it must fall on a sample of the observed window), and the indicators' values.
fn verdict_of(
    p: &PointMsg,
    tg: &crate::integrate::TimeGrid,
) -> Result<crate::classify::Verdict, String> {
    let k_star = if p.diverged {
        let k = (p.t_star / tg.h).round();
        let window = tg.k_transient as f64..=tg.n_steps as f64;
        if !window.contains(&k) {
            return Err(format!(
                "t_star {} is outside the observed window [{}, {}]",
                p.t_star,
                tg.t(tg.k_transient),
                tg.t(tg.n_steps)
            ));
        }
        Some(k as usize)
    } else {
        None
    };
    let episodes = u32::try_from(p.stick_episodes);
    let period = u32::try_from(p.period);
    let (Ok(stick_episodes), Ok(period)) = (episodes, period) else {
        return Err(format!(
            "stick_episodes {} or period {} is beyond what a verdict holds",
            p.stick_episodes, p.period
        ));
    };
    Ok(crate::classify::Verdict {
        class: p.class,
        amplitude: p.amplitude,
        max_separation: p.max_separation,
        k_star,
        stick_fraction: p.stick_fraction,
        stick_episodes,
        period,
        indicators: crate::indicators::Values {
            lyapunov: p.lyapunov,
            lyapunov_d0: p
                .lyapunov_d0_small
                .zip(p.lyapunov_d0_large)
                .map(|(a, b)| [a, b]),
            k01: p.k01,
        },
    })
}

/// The first field (by name) whose JSON text differs between two point messages that
/// differ, with both texts (strings without quotes).
fn first_difference(found: &PointMsg, made: &PointMsg) -> Option<(String, String, String)> {
    let as_object = |p: &PointMsg| match serde_json::to_value(p) {
        Ok(serde_json::Value::Object(o)) => o,
        _ => serde_json::Map::new(),
    };
    let (a, b) = (as_object(found), as_object(made));
    let text = |v: Option<&serde_json::Value>| match v {
        None => "(absent)".to_string(),
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
    };
    let mut fields: Vec<&String> = a.keys().collect();
    fields.extend(b.keys().filter(|k| !a.contains_key(*k)));
    fields.into_iter().find_map(|f| {
        let (x, y) = (text(a.get(f)), text(b.get(f)));
        (x != y).then(|| (f.clone(), x, y))
    })
}

/// Fold every message of `bytes` (topic, data) into partial results, one per chunk, in
/// file order; each chunk's CRC is checked as it is decompressed. Chunks are independent,
/// so they are decoded in parallel on the caller's rayon pool: decoding is most of the
/// time of reading a record, and of `verify`. A file whose chunk index does not account
/// for every message of its statistics (or has none) is read in one pass instead; one whose
/// index points outside the file is an error.
fn fold_messages<T: Send>(
    bytes: &[u8],
    init: impl Fn() -> T + Sync,
    visit: impl Fn(&mut T, &str, &[u8]) -> Result<()> + Sync,
) -> Result<Vec<T>> {
    use rayon::prelude::*;
    let sequential = || -> Result<Vec<T>> {
        let mut one = init();
        for m in checked_messages(bytes)? {
            let m = m?;
            visit(&mut one, &m.channel.topic, &m.data)?;
        }
        Ok(vec![one])
    };
    let Some(summary) = mcap::Summary::read(bytes)? else {
        return sequential();
    };
    let mut chunks = summary.chunk_indexes.clone();
    chunks.sort_by_key(|c| c.chunk_start_offset);
    let expected = summary.stats.as_ref().map(|s| s.message_count);
    if chunks.is_empty() || expected.is_none() {
        return sequential();
    }
    // The MCAP reader adds a chunk index's offset and length and slices past the record
    // header without checking either, so an index from a damaged file would panic there.
    const RECORD_HEADER_LEN: u64 = 1 + 8;
    if let Some(c) = chunks.iter().find(|c| {
        c.chunk_length < RECORD_HEADER_LEN
            || c.chunk_start_offset
                .checked_add(c.chunk_length)
                .is_none_or(|end| end > bytes.len() as u64)
    }) {
        return Err(RecordError::Incomplete(format!(
            "the index of the chunk at offset {} (length {}) points outside the file",
            c.chunk_start_offset, c.chunk_length
        )));
    }
    let parts: Vec<(T, u64)> = chunks
        .par_iter()
        .map(|c| {
            let mut part = init();
            let mut n = 0;
            for m in summary.stream_chunk(bytes, c)? {
                let m = m?;
                visit(&mut part, &m.channel.topic, &m.data)?;
                n += 1;
            }
            Ok((part, n))
        })
        .collect::<Result<_>>()?;
    if Some(parts.iter().map(|(_, n)| n).sum()) != expected {
        return sequential();
    }
    Ok(parts.into_iter().map(|(p, _)| p).collect())
}

/// One more message on `topic` (without a new `String` for each of a record's 600k).
pub fn count(counts: &mut BTreeMap<String, u64>, topic: &str) {
    match counts.get_mut(topic) {
        Some(n) => *n += 1,
        None => {
            counts.insert(topic.to_string(), 1);
        }
    }
}

/// A message of `topic` parsed from JSON.
pub fn parse<T: serde::de::DeserializeOwned>(topic: &str, data: &[u8]) -> Result<T> {
    serde_json::from_slice(data).map_err(|source| RecordError::Json {
        topic: topic.into(),
        source,
    })
}

/// The recorded messages of one point, in time order.
pub fn point_trace(bytes: &[u8], point: u64) -> Result<Trace> {
    Ok(point_traces(bytes, &BTreeSet::from([point]))?
        .remove(&point)
        .unwrap_or_default())
}

/// [`point_trace`] of several points in one pass over the file, its chunks decoded in
/// parallel as [`read`] decodes them.
pub fn point_traces(bytes: &[u8], points: &BTreeSet<u64>) -> Result<BTreeMap<u64, Trace>> {
    let parts = fold_messages(
        bytes,
        || Traces::new(points),
        |part, topic, data| part.visit(topic, data),
    )?;
    let mut traces = BTreeMap::new();
    for part in parts {
        part.append_to(&mut traces);
    }
    Ok(traces)
}

/// The trajectory and stroboscopic messages of some points, gathered message by message.
/// A message whose JSON does not begin with one of their ids is skipped unparsed
/// (`point` is the first field).
struct Traces<'a> {
    points: &'a BTreeSet<u64>,
    out: BTreeMap<u64, Trace>,
}

impl<'a> Traces<'a> {
    fn new(points: &'a BTreeSet<u64>) -> Self {
        Traces {
            points,
            out: BTreeMap::new(),
        }
    }

    /// This part's messages after those already in `traces` (the parts of a file are
    /// appended in file order, so each point's messages stay in time order).
    fn append_to(self, traces: &mut BTreeMap<u64, Trace>) {
        for (id, part) in self.out {
            let t = traces.entry(id).or_default();
            t.samples.extend(part.samples);
            t.strobes.extend(part.strobes);
            t.plotted.extend(part.plotted);
            t.plotted_x.extend(part.plotted_x);
        }
    }

    fn visit(&mut self, topic: &str, data: &[u8]) -> Result<()> {
        if self.points.is_empty() {
            return Ok(());
        }
        if topic == TOPIC_SAMPLES {
            let m: SamplesMsg = parse(topic, data)?;
            for p in m
                .points
                .into_iter()
                .filter(|p| self.points.contains(&p.point))
            {
                self.out.entry(p.point).or_default().plotted.push((m.k, p));
            }
            return Ok(());
        }
        if topic == TOPIC_SAMPLES_X {
            let m: SamplesXMsg = parse(topic, data)?;
            for p in m
                .points
                .into_iter()
                .filter(|p| self.points.contains(&p.point))
            {
                self.out
                    .entry(p.point)
                    .or_default()
                    .plotted_x
                    .push((m.k, p));
            }
            return Ok(());
        }
        if topic != TOPIC_TRAJECTORY && topic != TOPIC_POINCARE {
            return Ok(());
        }
        let id_of = |data: &[u8]| -> Option<u64> {
            let rest = data.strip_prefix(b"{\"point\":")?;
            let end = rest.iter().position(|b| !b.is_ascii_digit())?;
            std::str::from_utf8(&rest[..end]).ok()?.parse().ok()
        };
        match id_of(data) {
            Some(id) if !self.points.contains(&id) => return Ok(()),
            _ => {}
        }
        if topic == TOPIC_TRAJECTORY {
            let t: TrajectoryMsg = parse(TOPIC_TRAJECTORY, data)?;
            if self.points.contains(&t.point) {
                self.out.entry(t.point).or_default().samples.push(t);
            }
        } else {
            let s: PoincareMsg = parse(TOPIC_POINCARE, data)?;
            if self.points.contains(&s.point) {
                self.out.entry(s.point).or_default().strobes.push(s);
            }
        }
        Ok(())
    }
}

/// A recorded point's messages, in record order: its trajectory samples, its stroboscopic
/// samples, and its entries in the plots' messages (`/stickslip/samples` and
/// `/stickslip/samples_x`, each with its sample index `k`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub samples: Vec<TrajectoryMsg>,
    pub strobes: Vec<PoincareMsg>,
    pub plotted: Vec<(u64, SamplePoint)>,
    pub plotted_x: Vec<(u64, SamplePointX)>,
}
