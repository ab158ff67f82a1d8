//! Writing a run's record.

use super::schema::*;
use super::{RecordError, Result};
use crate::classify::{Class, Trace, Verdict};
use crate::manifest::{Config, ENGINE};
use crate::melnikov;
use base64::Engine as _;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions};
use rayon::prelude::*;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// Messages serialised in parallel before they are written in order.
const ENCODE_WINDOW: usize = 1 << 16;

/// Samples of the Melnikov curve written to `/stickslip/melnikov`.
const MELNIKOV_SAMPLES: usize = 1000;

/// Everything a run hands to the record.
pub struct RunData<'a> {
    pub config: &'a Config,
    pub key: &'a str,
    /// One verdict per grid point, in id order.
    pub verdicts: &'a [Verdict],
    /// The recorded points, in id order, with their traces.
    pub traces: &'a [(usize, Trace)],
}

/// The message of point `id`.
pub fn point_msg(config: &Config, id: usize, v: &Verdict, recorded: bool) -> PointMsg {
    let grid = config.grid();
    let (i, j) = grid.ij(id);
    let p = grid.point(id);
    let tg = config.time_grid();
    let gamma_c = melnikov::gamma_c(&config.model, p.v_star);
    PointMsg {
        point: id as u64,
        i: i as u64,
        j: j as u64,
        v_star: p.v_star,
        gamma: p.gamma,
        class: v.class.as_str().to_string(),
        class_id: v.class.code() as u64,
        chaotic: v.class == Class::Chaotic,
        diverged: v.k_star.is_some(),
        t_star: v.t_star(&tg).unwrap_or(0.0),
        amplitude: v.amplitude,
        max_separation: v.max_separation,
        threshold: config.wandering.alpha * v.amplitude,
        gamma_melnikov: gamma_c,
        above_melnikov: p.gamma > gamma_c,
        recorded,
        stick_fraction: v.stick_fraction,
        stick_episodes: v.stick_episodes as u64,
        period: v.period as u64,
        lyapunov: v.indicators.lyapunov,
        lyapunov_chaotic: config
            .indicators
            .and_then(|i| i.lyapunov)
            .and_then(|l| v.indicators.lyapunov.map(|x| x > l.threshold)),
        lyapunov_d0_small: v.indicators.lyapunov_d0.map(|d| d[0]),
        lyapunov_d0_large: v.indicators.lyapunov_d0.map(|d| d[1]),
        k01: v.indicators.k01,
        k01_chaotic: config
            .indicators
            .and_then(|i| i.zero_one)
            .and_then(|z| v.indicators.k01.map(|k| k > z.threshold)),
        chaos_type: match (v.class, v.sticks()) {
            (Class::Chaotic, true) => "stick-slip",
            (Class::Chaotic, false) => "slip-slip",
            _ => "none",
        }
        .to_string(),
    }
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn map_msg(config: &Config, verdicts: &[Verdict]) -> GridMsg {
    let grid = config.grid();
    let tg = config.time_grid();
    let (dv, dg) = (
        grid.v_star.max / grid.v_star.n as f64,
        grid.gamma.max / grid.gamma.n as f64,
    );
    let mut data = Vec::with_capacity(verdicts.len() * 16);
    for v in verdicts {
        let t_star = v.t_star(&tg).unwrap_or(-1.0);
        let fields = [
            v.class.code() as f32,
            t_star as f32,
            v.amplitude as f32,
            v.period as f32,
        ];
        for f in fields {
            data.extend_from_slice(&f.to_le_bytes());
        }
    }
    let field = |name: &str, offset| PackedElementField {
        name: name.into(),
        offset,
        kind: FLOAT32,
    };
    GridMsg {
        timestamp: Time { sec: 0, nsec: 0 },
        frame_id: "map".into(),
        // Cell (0, 0) is centred on node (1, 1) = (dv, dg), so the grid's corner is at half a cell.
        pose: Pose {
            position: Vector3 {
                x: 0.5 * dv,
                y: 0.5 * dg,
                z: 0.0,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        },
        column_count: grid.v_star.n as u64,
        cell_size: Vector2 { x: dv, y: dg },
        row_stride: 16 * grid.v_star.n as u64,
        cell_stride: 16,
        fields: vec![
            field("class", 0),
            field("t_star", 4),
            field("amplitude", 8),
            field("period", 12),
        ],
        data: base64::engine::general_purpose::STANDARD.encode(&data),
    }
}

fn melnikov_msg(config: &Config) -> MelnikovMsg {
    let m = &config.model;
    let v_max = config.grid.v_star.max;
    let cusp = melnikov::cusp(m);
    let v_star = melnikov::curve_speeds(m, v_max, MELNIKOV_SAMPLES);
    MelnikovMsg {
        gamma_c: v_star.iter().map(|&v| melnikov::gamma_c(m, v)).collect(),
        v_star,
        cusp_v_star: cusp,
        gamma_c_at_cusp: melnikov::gamma_c(m, cusp),
    }
}

fn to_json<T: serde::Serialize>(topic: &str, msg: &T) -> Result<Vec<u8>> {
    serde_json::to_vec(msg).map_err(|source| RecordError::Json {
        topic: topic.into(),
        source,
    })
}

/// The writer settings of every stickslip file: a fixed library string, no profile,
/// single-threaded zstd at level 1, so the bytes depend only on what is written.
pub fn options() -> WriteOptions {
    WriteOptions::new()
        .library(format!("stickslip {ENGINE}"))
        .profile("")
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
}

/// Write the record of a run to `w`. The bytes depend only on `data` and the code.
pub fn write<W: Write + Seek>(w: W, data: &RunData) -> Result<W> {
    let config = data.config;
    let tg = config.time_grid();
    let alpha = config.wandering.alpha;
    let mut out = options().create(w)?;

    let mut ids = BTreeMap::new();
    for (topic, name, schema) in channels_for(config) {
        let schema_id = out.add_schema(
            name,
            "jsonschema",
            &serde_json::to_vec(&schema).expect("schema"),
        )?;
        let channel_id = out.add_channel(schema_id, topic, "json", &BTreeMap::new())?;
        ids.insert(topic, channel_id);
    }
    let mut seq: BTreeMap<&str, u32> = BTreeMap::new();
    let mut put = |out: &mut mcap::Writer<W>,
                   topic: &'static str,
                   log_time: u64,
                   bytes: &[u8]|
     -> Result<()> {
        let s = seq.entry(topic).or_insert(0);
        let header = MessageHeader {
            channel_id: ids[topic],
            sequence: *s,
            log_time,
            publish_time: log_time,
        };
        *s += 1;
        out.write_to_known_channel(&header, bytes)?;
        Ok(())
    };

    let recorded: std::collections::BTreeSet<usize> =
        data.traces.iter().map(|(id, _)| *id).collect();
    for (id, v) in data.verdicts.iter().enumerate() {
        let msg = point_msg(config, id, v, recorded.contains(&id));
        put(&mut out, TOPIC_POINT, 0, &to_json(TOPIC_POINT, &msg)?)?;
    }
    let grid = config.grid();
    for (id, tr) in data.traces {
        let (i, j) = grid.ij(*id);
        let msg = SectionMsg {
            point: *id as u64,
            i: i as u64,
            j: j as u64,
            m: tr.strobes.iter().map(|s| s.m as u64).collect(),
            t: tr.strobes.iter().map(|s| s.t).collect(),
            x: tr.strobes.iter().map(|s| s.x).collect(),
            v: tr.strobes.iter().map(|s| s.v).collect(),
            x_neighbour: tr.strobes.iter().map(|s| s.x_n).collect(),
            v_neighbour: tr.strobes.iter().map(|s| s.v_n).collect(),
        };
        put(&mut out, TOPIC_SECTION, 0, &to_json(TOPIC_SECTION, &msg)?)?;
    }
    put(
        &mut out,
        TOPIC_MELNIKOV,
        0,
        &to_json(TOPIC_MELNIKOV, &melnikov_msg(config))?,
    )?;
    // The map goes last among the messages at log time 0: Foxglove 1.48's 3D panel can
    // rebuild its renderer while the first of them arrive and then misses a map sent early.
    put(
        &mut out,
        TOPIC_MAP,
        0,
        &to_json(TOPIC_MAP, &map_msg(config, data.verdicts))?,
    )?;

    // Trajectories and strobes of all recorded points, merged by log time so that time
    // never runs backwards within a channel; ties go by point id.
    let mut order: Vec<(u64, u8, u32, u32)> = Vec::new();
    for (n, (_, tr)) in data.traces.iter().enumerate() {
        order.extend(
            tr.samples
                .iter()
                .enumerate()
                .map(|(s, x)| (nanos(x.t), 0, n as u32, s as u32)),
        );
        order.extend(
            tr.strobes
                .iter()
                .enumerate()
                .map(|(s, x)| (nanos(x.t), 1, n as u32, s as u32)),
        );
    }
    order.sort_unstable();
    let encode =
        |&(log_time, kind, n, s): &(u64, u8, u32, u32)| -> Result<(&'static str, u64, Vec<u8>)> {
            let (id, tr) = &data.traces[n as usize];
            let (i, j) = grid.ij(*id);
            if kind == 0 {
                let x = &tr.samples[s as usize];
                let msg = TrajectoryMsg {
                    point: *id as u64,
                    i: i as u64,
                    j: j as u64,
                    k: x.k as u64,
                    t: x.t,
                    x: x.x,
                    v: x.v,
                    x_neighbour: x.x_n,
                    v_neighbour: x.v_n,
                    separation: (x.x - x.x_n).abs(),
                    threshold: alpha * data.verdicts[*id].amplitude,
                    observed: x.k >= tg.k_transient,
                };
                Ok((TOPIC_TRAJECTORY, log_time, to_json(TOPIC_TRAJECTORY, &msg)?))
            } else {
                let x = &tr.strobes[s as usize];
                let msg = PoincareMsg {
                    point: *id as u64,
                    i: i as u64,
                    j: j as u64,
                    m: x.m as u64,
                    t: x.t,
                    x: x.x,
                    v: x.v,
                    x_neighbour: x.x_n,
                    v_neighbour: x.v_n,
                };
                Ok((TOPIC_POINCARE, log_time, to_json(TOPIC_POINCARE, &msg)?))
            }
        };
    // Serialise in parallel, a window at a time (memory stays bounded), write in order.
    for window in order.chunks(ENCODE_WINDOW) {
        let encoded: Vec<_> = window.par_iter().map(encode).collect::<Result<_>>()?;
        for (topic, log_time, bytes) in encoded {
            put(&mut out, topic, log_time, &bytes)?;
        }
    }

    let config_json = serde_json::to_string(config).expect("config serialises");
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), data.key.to_string());
    meta.insert("engine".to_string(), ENGINE.to_string());
    meta.insert("config".to_string(), config_json);
    meta.insert("format_version".to_string(), FORMAT_VERSION.to_string());
    meta.insert("points".to_string(), data.verdicts.len().to_string());
    meta.insert("recorded_points".to_string(), data.traces.len().to_string());
    out.write_metadata(&Metadata {
        name: METADATA_NAME.into(),
        metadata: meta,
    })?;
    let pretty = serde_json::to_vec_pretty(config).expect("config serialises");
    out.attach(&Attachment {
        log_time: 0,
        create_time: 0,
        name: ATTACHMENT_NAME.into(),
        media_type: "application/json".into(),
        data: Cow::Owned(pretty),
    })?;
    out.finish()?;
    Ok(out.into_inner())
}
