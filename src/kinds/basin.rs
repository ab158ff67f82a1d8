//! `basin`: at each value of a sweep (or at one point), the attractors, where the starts
//! of a grid settle, the basin entropy, the ball test and the uncertainty exponent; one
//! part per value. With `onset`, the values are columns of v* across each column's
//! Melnikov threshold, and the record adds each column's onset of fractal boundaries.

use crate::basin::UNSETTLED;
use crate::experiment::basin::{compute, AttractorsMsg, BasinPart, Partition, UncertaintyMsg};
use crate::experiment::channels::{
    attractors_schema, onset_schema, schema, uncertainty_schema, BasinMsg, OnsetXMsg,
    UncertaintyXMsg, TOPIC_ATTRACTORS, TOPIC_BASIN, TOPIC_ONSET, TOPIC_ONSET_X, TOPIC_UNCERTAINTY,
    TOPIC_UNCERTAINTY_X, TOPIC_WELL_UNCERTAINTY,
};
use crate::experiment::onset::{columns, OnsetMsg};
use crate::experiment::{Channel, Figure, Files, Heading, Kind, Message, Messages, Size, Tick};
use crate::manifest::basin::BasinConfig;
use crate::manifest::kinds::parse_basin;
use crate::record::channels::to_json;
use crate::record::jsonschema::grid_schema;
use crate::record::read::parse;
use crate::record::schema::GridMsg;
use crate::record::{RecordError, Recorded, Result};
use crate::report;
use base64::Engine as _;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Basin;

/// Bytes a run holds per start of every value (its labels in both partitions, then the
/// record's messages) and bytes of the record per start, measured on `basins-gamma` with 4
/// drawn values of 100 x 100 and 300 x 300 starts (23 and 62 MB of peak memory, 31 and
/// 117 KB of record), rounded up.
const HELD_BYTES_PER_START: f64 = 130.0;
const RECORD_BYTES_PER_START: f64 = 1.0;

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

/// The messages of one value, at its log time (`k` seconds).
fn value_messages(c: &BasinConfig, b: &BasinPart, out: &mut Messages) -> Result<()> {
    let t = b.attractors.k * 1_000_000_000;
    if b.attractors.drawn {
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
    Ok(())
}

/// The messages of a record read back, by what they hold.
#[derive(Default)]
struct Read {
    attractors: Vec<AttractorsMsg>,
    grids: BTreeMap<u64, (Vec<u32>, Vec<u32>)>,
    uncertainties: BTreeMap<(Partition, u64), UncertaintyMsg>,
    onset: Vec<OnsetMsg>,
}

fn read_messages(messages: &[Message]) -> Result<Read> {
    let mut r = Read::default();
    for m in messages {
        let topic = m.topic;
        match topic {
            TOPIC_ATTRACTORS => r.attractors.push(parse(topic, m.data)?),
            TOPIC_ONSET => r.onset.push(parse(topic, m.data)?),
            TOPIC_UNCERTAINTY | TOPIC_WELL_UNCERTAINTY => {
                let u: UncertaintyMsg = parse(topic, m.data)?;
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
                r.uncertainties.insert((u.partition, u.k), u);
            }
            TOPIC_BASIN => {
                let g: BasinMsg = parse(topic, m.data)?;
                r.grids.insert(g.grid.timestamp.sec, grid_ids(&g.grid)?);
            }
            _ => {}
        }
    }
    Ok(r)
}

impl Basin {
    /// The record's messages: each value's messages at `k` seconds, then an onset map's
    /// columns at theirs.
    fn messages(c: &BasinConfig, parts: &[BasinPart]) -> Result<Messages> {
        let mut out = Vec::new();
        for b in parts {
            value_messages(c, b, &mut out)?;
        }
        for m in columns(c, parts) {
            let t = m.column * 1_000_000_000;
            let x = OnsetXMsg {
                column: m.column,
                v_star: m.v_star,
            };
            out.push((TOPIC_ONSET, t, to_json(TOPIC_ONSET, &m)?));
            out.push((TOPIC_ONSET_X, t, to_json(TOPIC_ONSET_X, &x)?));
        }
        Ok(out)
    }

    /// The data of a verified record's messages (in file order), checked whole against the
    /// config.
    fn data(c: &BasinConfig, messages: &[Message]) -> Result<Vec<BasinPart>> {
        let Read {
            attractors,
            mut grids,
            mut uncertainties,
            onset,
        } = read_messages(messages)?;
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
        // The columns are a function of the values: a record whose columns say otherwise
        // was not written by this engine from these values.
        if onset != columns(c, &out) {
            return Err(RecordError::Incomplete(format!(
                "its {} messages on {TOPIC_ONSET} are not the columns of its values",
                onset.len()
            )));
        }
        Ok(out)
    }
}

impl Kind for Basin {
    const NAME: &'static str = "basin";
    type Config = BasinConfig;
    type Part = BasinPart;
    /// Every value, in order.
    type Data = Vec<BasinPart>;

    fn parse(path: &Path, text: &str) -> crate::manifest::Result<(Heading, BasinConfig)> {
        parse_basin(path, text)
    }

    fn parts(c: &BasinConfig) -> Vec<String> {
        (1..=c.values()).map(|k| format!("value-{k}")).collect()
    }

    fn work(c: &BasinConfig, part: &str) -> u64 {
        crate::experiment::basin::work(c, value_of(part))
    }

    fn trajectory_steps(c: &BasinConfig) -> f64 {
        crate::experiment::basin::trajectory_steps(c)
    }

    fn size(c: &BasinConfig) -> Size {
        let values = Self::slots(c);
        let starts = c.starts.x.n * c.starts.v.n;
        let total = (values * starts) as f64;
        Size {
            per_thread_bytes: 0.0,
            held_bytes: total * HELD_BYTES_PER_START,
            record_bytes: total * RECORD_BYTES_PER_START,
            record_what: format!(
                "{values} values x {starts} starts each (starts.x.n x starts.v.n)"
            ),
            shrink: "take fewer starts (starts.x.n, starts.v.n) or fewer values",
        }
    }

    fn compute(c: &BasinConfig, part: &str, tick: Tick) -> BasinPart {
        compute(c, value_of(part), tick)
    }

    fn channels(c: &BasinConfig) -> Vec<Channel> {
        let mut out = Vec::new();
        if !c.draw.is_empty() {
            let mut basin = grid_schema();
            basin["properties"]["attractors"] = attractors_schema();
            basin["required"]
                .as_array_mut()
                .expect("required")
                .push("attractors".into());
            out.push((TOPIC_BASIN, "foxglove.Grid", basin));
        }
        out.push((
            TOPIC_ATTRACTORS,
            "stickslip.Attractors",
            attractors_schema(),
        ));
        if c.uncertainty.is_some() {
            out.push((
                TOPIC_UNCERTAINTY,
                "stickslip.Uncertainty",
                uncertainty_schema(),
            ));
            out.push((
                TOPIC_WELL_UNCERTAINTY,
                "stickslip.Uncertainty",
                uncertainty_schema(),
            ));
            out.push((
                TOPIC_UNCERTAINTY_X,
                "stickslip.UncertaintyX",
                schema(
                    "stickslip.UncertaintyX",
                    &[("k", "integer"), ("value", "number")],
                ),
            ));
        }
        if c.onset.is_some() {
            out.push((TOPIC_ONSET, "stickslip.Onset", onset_schema()));
            out.push((
                TOPIC_ONSET_X,
                "stickslip.OnsetX",
                schema(
                    "stickslip.OnsetX",
                    &[("column", "integer"), ("v_star", "number")],
                ),
            ));
        }
        out
    }

    crate::message_record!(Self::messages, Self::data);

    fn recorded_parts(_: &BasinConfig, values: &Vec<BasinPart>) -> Vec<BasinPart> {
        values.clone()
    }

    /// An onset map draws its base map's verdicts beside its own columns.
    fn companion(
        c: &BasinConfig,
        base: Option<&crate::manifest::Config>,
    ) -> Option<crate::manifest::Config> {
        base.filter(|_| c.onset.is_some()).cloned()
    }

    fn report(
        fig: &Figure<Self>,
        parts: &Vec<BasinPart>,
        key: &str,
        base: Option<&Recorded>,
    ) -> Files {
        let c = &fig.config;
        if c.onset.is_some() {
            let points = base.map(|m| m.points.as_slice());
            return report::onset::render(fig, c, parts, key, points);
        }
        let mut files = vec![
            (
                "basins.svg".to_string(),
                report::basin::basins_svg(fig, c, parts, Partition::Attractors).into_bytes(),
            ),
            (
                "wells.svg".to_string(),
                report::basin::basins_svg(fig, c, parts, Partition::Wells).into_bytes(),
            ),
            ("basins.csv".into(), report::basin::basins_csv(c, parts)),
            (
                "attractors.csv".into(),
                report::basin::attractors_csv(parts),
            ),
        ];
        if c.uncertainty.is_some() {
            files.push((
                "uncertainty.csv".into(),
                report::basin_findings::uncertainty_csv(parts),
            ));
            if c.sweep.is_some() {
                files.push((
                    "uncertainty.svg".into(),
                    report::basin::uncertainty_svg(fig, c, parts).into_bytes(),
                ));
            }
        }
        files.push((
            "report.md".into(),
            report::basin_findings::markdown(fig, c, parts, key).into_bytes(),
        ));
        files
    }
}

/// The value (1-based) of the part named `part` (`value-K`, from [`Kind::parts`]).
fn value_of(part: &str) -> usize {
    part.strip_prefix("value-")
        .and_then(|k| k.parse().ok())
        .expect("a part of a basin is a value")
}
