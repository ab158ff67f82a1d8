//! The MCAP record of a kind: its parts as JSON messages with JSON schemas, the resolved
//! config and key in the `stickslip` metadata record (with `kind`), the manifest as an
//! attachment. Written with the map's deterministic writer settings and verified by the
//! map's reader (every CRC) before anything in it is believed.

use super::basin::{AttractorsMsg, BasinPart, Partition, UncertaintyMsg};
use super::channels::*;
use super::friction::FrictionMsg;
use super::onset::OnsetMsg;
use super::orbit::OrbitMsg;
use super::portrait::{Portrait, PortraitMsg};
use super::Part;
use crate::basin::UNSETTLED;
use crate::manifest::basin::BasinConfig;
use crate::manifest::kinds::{FigureConfig, OrbitConfig, FIGURE_ENGINE};
use crate::record::channels::{to_json, Channels};
use crate::record::read::{parse, Meta};
use crate::record::schema::{
    GridMsg, SectionMsg, TrajectoryMsg, METADATA_NAME, TOPIC_SAMPLES, TOPIC_SAMPLES_X,
    TOPIC_SECTION, TOPIC_SECTION_X, TOPIC_TRAJECTORY,
};
use crate::record::write::{samples_msgs, section_x_msg};
use crate::record::{RecordError, Result};
use base64::Engine as _;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The version of the layout of a kind's record.
pub const FIGURE_FORMAT_VERSION: &str = "4";

/// What a report gets back from a verified record.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRecord {
    pub key: String,
    pub engine: String,
    pub config: FigureConfig,
    pub data: Data,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    Friction(FrictionMsg),
    /// Every value of every sweep, in record order.
    Orbit(Vec<OrbitMsg>),
    Portrait(Vec<Portrait>),
    /// Every value, in order.
    Basin(Vec<BasinPart>),
}

/// The basin of one value as a `foxglove.Grid` in frame `basin`: one cell per start, laid
/// out over (x0, v0) with the box's corner as origin, float32 fields `attractor` (the id; 0
/// for a start that left the bounds, -1 for one that had not settled) and `well` (its label
/// in the well partition: 1 right, 2 left, 3 crossing, 0 and -1 as for `attractor`).
fn basin_grid(c: &BasinConfig, b: &BasinPart) -> GridMsg {
    let s = &c.starts;
    let (dx, dv) = (
        (s.x.max - s.x.min) / s.x.n as f64,
        (s.v.max - s.v.min) / s.v.n as f64,
    );
    let cell = |id: u32| if id == UNSETTLED { -1.0 } else { id as f32 };
    let cells: Vec<f32> = b
        .grid
        .iter()
        .zip(&b.wells)
        .flat_map(|(&id, &well)| [cell(id), cell(well)])
        .collect();
    GridMsg::float32(
        "basin",
        b.attractors.k,
        [s.x.min, s.v.min],
        [dx, dv],
        s.x.n,
        &["attractor", "well"],
        &cells,
    )
}

/// The attractor ids and well labels of a basin grid read back.
fn grid_ids(g: &GridMsg) -> Result<(Vec<u32>, Vec<u32>)> {
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(&g.data)
        .map_err(|e| RecordError::Incomplete(format!("a basin grid that is not base64: {e}")))?;
    if g.cell_stride != 8 || bytes.len() % 8 != 0 {
        return Err(RecordError::Incomplete(format!(
            "a basin grid of {} bytes with a cell stride of {} (wanted 8: attractor, well)",
            bytes.len(),
            g.cell_stride
        )));
    }
    let label = |c: &[u8]| {
        let f = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        if f < 0.0 {
            UNSETTLED
        } else {
            f as u32
        }
    };
    Ok(bytes
        .chunks_exact(8)
        .map(|c| (label(&c[..4]), label(&c[4..])))
        .unzip())
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// `(topic, log time, bytes)` of every message, in the order they are written: orbit
/// values by index (each sweep's value `k` at `k` seconds), portrait summaries and sections
/// at 0 then trajectory samples by time.
/// `(topic, log time, bytes)` of messages.
type Messages = Vec<(&'static str, u64, Vec<u8>)>;

fn messages(config: &FigureConfig, parts: &[Part]) -> Result<Messages> {
    let mut out = Vec::new();
    let mut orbit: Vec<&OrbitMsg> = Vec::new();
    let mut samples: Vec<(u64, usize, &TrajectoryMsg)> = Vec::new();
    for part in parts {
        match part {
            Part::Friction(f) => {
                out.push((TOPIC_FRICTION, 0, to_json(TOPIC_FRICTION, f)?));
                let x = FrictionXMsg { y: f.y.clone() };
                out.push((TOPIC_FRICTION_X, 0, to_json(TOPIC_FRICTION_X, &x)?));
            }
            Part::Orbit(values) => orbit.extend(values),
            Part::Basin(b) => {
                let t = b.attractors.k * 1_000_000_000;
                if let (true, FigureConfig::Basin(c)) = (b.attractors.drawn, config) {
                    let msg = BasinMsg {
                        grid: basin_grid(c, b),
                        attractors: b.attractors.clone(),
                    };
                    out.push((TOPIC_BASIN, t, to_json(TOPIC_BASIN, &msg)?));
                }
                out.push((
                    TOPIC_ATTRACTORS,
                    t,
                    to_json(TOPIC_ATTRACTORS, &b.attractors)?,
                ));
                if let Some(u) = &b.well_uncertainty {
                    out.push((
                        TOPIC_WELL_UNCERTAINTY,
                        t,
                        to_json(TOPIC_WELL_UNCERTAINTY, u)?,
                    ));
                }
                if let Some(u) = &b.uncertainty {
                    out.push((TOPIC_UNCERTAINTY, t, to_json(TOPIC_UNCERTAINTY, u)?));
                    let x = UncertaintyXMsg {
                        k: u.k,
                        value: u.value,
                    };
                    out.push((TOPIC_UNCERTAINTY_X, t, to_json(TOPIC_UNCERTAINTY_X, &x)?));
                }
            }
            Part::Portrait(p) => {
                out.push((TOPIC_PORTRAIT, 0, to_json(TOPIC_PORTRAIT, &p.summary)?));
                out.push((TOPIC_SECTION, 0, to_json(TOPIC_SECTION, &p.section)?));
                out.push((
                    TOPIC_SECTION_X,
                    0,
                    to_json(TOPIC_SECTION_X, &section_x_msg(&p.section))?,
                ));
                samples.extend(
                    p.trajectory
                        .iter()
                        .map(|s| (nanos(s.t), s.point as usize, s)),
                );
            }
        }
    }
    let summaries: Vec<PortraitMsg> = parts
        .iter()
        .filter_map(|p| match p {
            Part::Portrait(p) => Some(p.summary.clone()),
            _ => None,
        })
        .collect();
    if !summaries.is_empty() {
        let msg = PortraitsMsg { points: summaries };
        out.push((TOPIC_PORTRAITS, 0, to_json(TOPIC_PORTRAITS, &msg)?));
    }
    if let FigureConfig::Basin(c) = config {
        let values: Vec<BasinPart> = parts
            .iter()
            .filter_map(|p| match p {
                Part::Basin(b) => Some((**b).clone()),
                _ => None,
            })
            .collect();
        for m in super::onset::columns(c, &values) {
            let t = m.column * 1_000_000_000;
            let x = OnsetXMsg {
                column: m.column,
                v_star: m.v_star,
            };
            out.push((TOPIC_ONSET, t, to_json(TOPIC_ONSET, &m)?));
            out.push((TOPIC_ONSET_X, t, to_json(TOPIC_ONSET_X, &x)?));
        }
    }
    if let FigureConfig::Orbit(c) = config {
        out.extend(orbit_marks(c, &orbit)?);
        // A stable sort: at one k the sweeps keep their part order (initial, up, down).
        orbit.sort_by_key(|m| m.k);
        for m in orbit {
            out.push((TOPIC_ORBIT, c.log_time(m.value), to_json(TOPIC_ORBIT, m)?));
        }
    }
    samples.sort_by_key(|(t, point, _)| (*t, *point));
    for at in samples.chunk_by(|a, b| a.0 == b.0) {
        let t = at[0].0;
        for (_, _, s) in at {
            out.push((TOPIC_TRAJECTORY, t, to_json(TOPIC_TRAJECTORY, s)?));
        }
        let (y, x) = samples_msgs(&at.iter().map(|(_, _, s)| *s).collect::<Vec<_>>());
        out.push((TOPIC_SAMPLES, t, to_json(TOPIC_SAMPLES, &y)?));
        out.push((TOPIC_SAMPLES_X, t, to_json(TOPIC_SAMPLES_X, &x)?));
    }
    Ok(out)
}

/// Marks of points on the line.
const LINE_MARKS: usize = 60;

/// The sweep's threshold at log time 0, and for a sweep of gamma whose range holds gamma_c
/// a vertical line of marks over the sections' range of x at gamma_c's log time.
fn orbit_marks(c: &OrbitConfig, orbit: &[&OrbitMsg]) -> Result<Messages> {
    let gamma_c = c.gamma_c();
    let head = OrbitMelnikovMsg {
        parameter: c.sweep.parameter,
        at: [("v_star", c.at.v_star), ("gamma", c.at.gamma)]
            .iter()
            .filter_map(|(name, v)| v.map(|v| format!("{name} = {v}")))
            .collect::<Vec<_>>()
            .join(", "),
        marked: gamma_c.is_some(),
        gamma_c: gamma_c.unwrap_or(0.0),
    };
    let mut out = vec![(
        TOPIC_ORBIT_MELNIKOV,
        0,
        to_json(TOPIC_ORBIT_MELNIKOV, &head)?,
    )];
    let xs = orbit.iter().flat_map(|m| m.x.iter().copied());
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    if let Some(g) = gamma_c.filter(|g| (c.sweep.min..=c.sweep.max).contains(g) && lo < hi) {
        let line = MelnikovLineMsg {
            x: (0..LINE_MARKS)
                .map(|k| lo + (hi - lo) * k as f64 / (LINE_MARKS - 1) as f64)
                .collect(),
        };
        out.push((
            TOPIC_MELNIKOV_LINE,
            c.log_time(g),
            to_json(TOPIC_MELNIKOV_LINE, &line)?,
        ));
    }
    Ok(out)
}

/// Write the record of a kind's `parts` to `w`; the bytes depend only on the inputs.
pub fn write<W: Write + Seek>(w: W, key: &str, config: &FigureConfig, parts: &[Part]) -> Result<W> {
    let mut out = Channels::create(w, FIGURE_ENGINE, channels(config))?;
    for (topic, log_time, bytes) in messages(config, parts)? {
        out.put(topic, log_time, &bytes)?;
    }
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), key.to_string());
    meta.insert("engine".to_string(), FIGURE_ENGINE.to_string());
    meta.insert("kind".to_string(), config.kind().to_string());
    meta.insert(
        "config".to_string(),
        serde_json::to_string(config).expect("config serialises"),
    );
    meta.insert(
        "format_version".to_string(),
        FIGURE_FORMAT_VERSION.to_string(),
    );
    let pretty = serde_json::to_vec_pretty(config).expect("config serialises");
    out.finish(METADATA_NAME, meta, Some(pretty))
}

/// Verify `bytes` completely and read back a kind's record.
pub fn read(bytes: &[u8]) -> Result<FigureRecord> {
    crate::record::verify(bytes)?;
    let meta = Meta::new("metadata", crate::record::read::metadata(bytes)?);
    let found = meta.get("format_version")?;
    if found != FIGURE_FORMAT_VERSION {
        return Err(RecordError::Version {
            found,
            wanted: FIGURE_FORMAT_VERSION,
        });
    }
    let config = crate::manifest::kinds::recorded_config(&meta.get("config")?)
        .map_err(RecordError::InvalidConfig)?;
    let mut counts = BTreeMap::new();
    let mut friction = None;
    let mut orbit = Vec::new();
    let mut summaries: Vec<PortraitMsg> = Vec::new();
    let mut sections: BTreeMap<u64, SectionMsg> = BTreeMap::new();
    let mut trajectories: BTreeMap<u64, Vec<TrajectoryMsg>> = BTreeMap::new();
    let mut attractors: Vec<AttractorsMsg> = Vec::new();
    let mut grids: BTreeMap<u64, (Vec<u32>, Vec<u32>)> = BTreeMap::new();
    let mut uncertainties: BTreeMap<(Partition, u64), UncertaintyMsg> = BTreeMap::new();
    let mut onset: Vec<OnsetMsg> = Vec::new();
    for m in mcap::MessageStream::new(bytes)? {
        let m = m?;
        let topic = m.channel.topic.as_str();
        crate::record::read::count(&mut counts, topic);
        match topic {
            TOPIC_FRICTION => friction = Some(parse::<FrictionMsg>(topic, &m.data)?),
            TOPIC_ORBIT => orbit.push(parse::<OrbitMsg>(topic, &m.data)?),
            TOPIC_PORTRAIT => summaries.push(parse(topic, &m.data)?),
            TOPIC_ATTRACTORS => attractors.push(parse(topic, &m.data)?),
            TOPIC_ONSET => onset.push(parse(topic, &m.data)?),
            TOPIC_UNCERTAINTY | TOPIC_WELL_UNCERTAINTY => {
                let u: UncertaintyMsg = parse(topic, &m.data)?;
                let wanted = if topic == TOPIC_UNCERTAINTY {
                    Partition::Attractors
                } else {
                    Partition::Wells
                };
                if u.partition != wanted {
                    return Err(RecordError::Incomplete(format!(
                        "a message of the {} partition on {topic}",
                        u.partition
                    )));
                }
                uncertainties.insert((u.partition, u.k), u);
            }
            TOPIC_BASIN => {
                let g: BasinMsg = parse(topic, &m.data)?;
                grids.insert(g.grid.timestamp.sec, grid_ids(&g.grid)?);
            }
            TOPIC_SECTION => {
                let s: SectionMsg = parse(topic, &m.data)?;
                sections.insert(s.point, s);
            }
            TOPIC_TRAJECTORY => {
                let s: TrajectoryMsg = parse(topic, &m.data)?;
                trajectories.entry(s.point).or_default().push(s);
            }
            _ => {}
        }
    }
    let data =
        match &config {
            FigureConfig::Friction(_) => Data::Friction(friction.ok_or_else(|| {
                RecordError::Incomplete(format!("no message on {TOPIC_FRICTION}"))
            })?),
            FigureConfig::Orbit(c) => {
                if orbit.len() != 3 * c.sweep.n {
                    return Err(RecordError::Incomplete(format!(
                        "{} orbit messages for 3 sweeps of {} values",
                        orbit.len(),
                        c.sweep.n
                    )));
                }
                Data::Orbit(orbit)
            }
            FigureConfig::Portrait(c) => {
                summaries.sort_by_key(|s| s.point);
                if summaries.len() != c.points.len() {
                    return Err(RecordError::Incomplete(format!(
                        "{} portraits for {} points",
                        summaries.len(),
                        c.points.len()
                    )));
                }
                let mut out = Vec::new();
                for summary in summaries {
                    let section = sections.remove(&summary.point).ok_or_else(|| {
                        RecordError::Incomplete(format!("no section of point {}", summary.point))
                    })?;
                    let trajectory = trajectories.remove(&summary.point).unwrap_or_default();
                    out.push(Portrait {
                        summary,
                        trajectory,
                        section,
                    });
                }
                Data::Portrait(out)
            }
            FigureConfig::Basin(c) => {
                if attractors.len() != c.values() {
                    return Err(RecordError::Incomplete(format!(
                        "{} attractor tables for {} values",
                        attractors.len(),
                        c.values()
                    )));
                }
                let mut out = Vec::new();
                for a in attractors {
                    let (grid, wells) = grids.remove(&a.k).unwrap_or_default();
                    if a.drawn && grid.len() != c.starts.len() {
                        return Err(RecordError::Incomplete(format!(
                            "the basin of value {} has {} of {} starts",
                            a.k,
                            grid.len(),
                            c.starts.len()
                        )));
                    }
                    let uncertainty = uncertainties.remove(&(Partition::Attractors, a.k));
                    let well_uncertainty = uncertainties.remove(&(Partition::Wells, a.k));
                    for (p, u) in Partition::ALL.iter().zip([&uncertainty, &well_uncertainty]) {
                        if c.uncertainty.is_some() != u.is_some() {
                            return Err(RecordError::Incomplete(format!(
                                "value {} has no uncertainty exponent of the {p} partition",
                                a.k
                            )));
                        }
                    }
                    out.push(BasinPart {
                        attractors: a,
                        grid,
                        wells,
                        uncertainty,
                        well_uncertainty,
                    });
                }
                // The columns are a function of the values: a record whose columns say
                // otherwise was not written by this engine from these values.
                if onset != super::onset::columns(c, &out) {
                    return Err(RecordError::Incomplete(format!(
                        "its {} messages on {TOPIC_ONSET} are not the columns of its values",
                        onset.len()
                    )));
                }
                Data::Basin(out)
            }
        };
    Ok(FigureRecord {
        key: meta.get("key")?,
        engine: meta.get("engine")?,
        config,
        data,
        counts,
    })
}

/// The parts of a record read back, in the order of [`super::parts`], so that a part
/// recomputed by [`super::compute`] can be compared with its recorded form.
pub fn recorded_parts(rec: &FigureRecord) -> Vec<Part> {
    match &rec.data {
        Data::Friction(f) => vec![Part::Friction(f.clone())],
        Data::Orbit(values) => super::orbit::Sweep::ALL
            .iter()
            .map(|s| {
                let mut sweep: Vec<OrbitMsg> = values
                    .iter()
                    .filter(|m| m.sweep == s.as_str())
                    .cloned()
                    .collect();
                // In the order the sweep ran: the sweep down from the last value.
                sweep.sort_by_key(|m| m.k);
                if *s == super::orbit::Sweep::Down {
                    sweep.reverse();
                }
                Part::Orbit(sweep)
            })
            .collect(),
        Data::Portrait(points) => points
            .iter()
            .map(|p| Part::Portrait(Box::new(p.clone())))
            .collect(),
        Data::Basin(values) => values
            .iter()
            .map(|b| Part::Basin(Box::new(b.clone())))
            .collect(),
    }
}
