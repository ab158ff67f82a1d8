//! `portrait`: a few points of the plane in full, one part per point: the trajectory
//! (decimated), its Poincaré section and the wandering verdict.

use crate::experiment::channels::{
    map_schema, portrait_schema, PortraitsMsg, TOPIC_PORTRAIT, TOPIC_PORTRAITS,
};
use crate::experiment::portrait::{compute, Portrait as Point, PortraitMsg};
use crate::experiment::record::nanos;
use crate::experiment::{
    lanes_bytes, Channel, Figure, Files, Heading, Kind, Message, Messages, Size, Tick,
};
use crate::manifest::kinds::{parse_portrait, PortraitConfig};
use crate::record::channels::to_json;
use crate::record::read::parse;
use crate::record::schema::{
    SectionMsg, TrajectoryMsg, TOPIC_SAMPLES, TOPIC_SAMPLES_X, TOPIC_SECTION, TOPIC_SECTION_X,
    TOPIC_TRAJECTORY,
};
use crate::record::write::{samples_msgs, section_x_msg};
use crate::record::{RecordError, Result};
use crate::report;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Portrait;

/// Bytes a run holds per recorded sample (the part's trajectory messages, then the record's
/// messages) and bytes of the record per sample, measured on `fig3-points` at t_end = 300
/// and 3000 (25,005 and 250,005 samples: 69 and 540 MB of peak memory, 2.6 and 25.2 MB of
/// record), rounded up.
const HELD_BYTES_PER_SAMPLE: f64 = 2100.0;
const RECORD_BYTES_PER_SAMPLE: f64 = 110.0;

impl Portrait {
    /// The record's messages: each point's summary and section at 0, every summary in one
    /// message, then the trajectory samples by time.
    fn messages(_: &PortraitConfig, parts: &[Point]) -> Result<Messages> {
        let mut out = Vec::new();
        let mut samples: Vec<(u64, usize, &TrajectoryMsg)> = Vec::new();
        for p in parts {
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
        if !parts.is_empty() {
            let msg = PortraitsMsg {
                points: parts.iter().map(|p| p.summary.clone()).collect(),
            };
            out.push((TOPIC_PORTRAITS, 0, to_json(TOPIC_PORTRAITS, &msg)?));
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

    /// The data of a verified record's messages (in file order), checked whole against the
    /// config.
    fn data(c: &PortraitConfig, messages: &[Message]) -> Result<Vec<Point>> {
        let mut summaries: Vec<PortraitMsg> = Vec::new();
        let mut sections: BTreeMap<u64, SectionMsg> = BTreeMap::new();
        let mut trajectories: BTreeMap<u64, Vec<TrajectoryMsg>> = BTreeMap::new();
        for m in messages {
            match m.topic {
                TOPIC_PORTRAIT => summaries.push(parse(m.topic, m.data)?),
                TOPIC_SECTION => {
                    let s: SectionMsg = parse(m.topic, m.data)?;
                    sections.insert(s.point, s);
                }
                TOPIC_TRAJECTORY => {
                    let s: TrajectoryMsg = parse(m.topic, m.data)?;
                    trajectories.entry(s.point).or_default().push(s);
                }
                _ => {}
            }
        }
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
            out.push(Point {
                summary,
                trajectory,
                section,
            });
        }
        Ok(out)
    }
}

impl Kind for Portrait {
    const NAME: &'static str = "portrait";
    type Config = PortraitConfig;
    type Part = Point;
    type Data = Vec<Point>;

    fn parse(path: &Path, text: &str) -> crate::manifest::Result<(Heading, PortraitConfig)> {
        parse_portrait(path, text)
    }

    /// A point is resolved to (v_star, gamma); the node it was named by is kept beside it,
    /// where a manifest gives one or the other.
    fn as_manifest(config: &mut serde_json::Map<String, serde_json::Value>) {
        if let Some(points) = config.get_mut("points").and_then(|p| p.as_array_mut()) {
            for p in points.iter_mut().filter_map(|p| p.as_object_mut()) {
                p.remove("node");
            }
        }
    }

    fn parts(c: &PortraitConfig) -> Vec<String> {
        (0..c.points.len()).map(|k| format!("point-{k}")).collect()
    }

    fn trajectory_steps(c: &PortraitConfig) -> f64 {
        let steps = (c.dynamics.integration.t_end / c.dynamics.integration.step).round();
        steps * c.points.len() as f64 * crate::classify::LANES as f64
    }

    fn size(c: &PortraitConfig) -> Size {
        let it = &c.dynamics.integration;
        let tg = crate::integrate::TimeGrid::new(it.step, it.t_end, it.t_transient);
        let samples = tg.n_steps / c.decimate.max(1) + 1;
        let total = (samples * c.points.len()) as f64;
        Size {
            per_thread_bytes: lanes_bytes(&tg),
            held_bytes: total * HELD_BYTES_PER_SAMPLE,
            record_bytes: total * RECORD_BYTES_PER_SAMPLE,
            record_what: format!(
                "{} points x {samples} samples per point (integration.t_end / integration.step / decimate)",
                c.points.len()
            ),
            shrink: "shorten integration.t_end or raise decimate",
        }
    }

    fn compute(c: &PortraitConfig, part: &str, tick: Tick) -> Point {
        let k: usize = part
            .strip_prefix("point-")
            .and_then(|k| k.parse().ok())
            .expect("a part of a portrait is a point");
        let out = compute(c, k);
        tick(1);
        out
    }

    fn channels(_: &PortraitConfig) -> Vec<Channel> {
        let portraits = json!({
            "title": "stickslip.Portraits", "type": "object",
            "properties": {"points": {"type": "array", "items": portrait_schema()}},
            "required": ["points"]
        });
        let mut out = vec![(TOPIC_PORTRAIT, "stickslip.Portrait", portrait_schema())];
        for topic in [
            TOPIC_SECTION,
            TOPIC_TRAJECTORY,
            TOPIC_SAMPLES,
            TOPIC_SECTION_X,
            TOPIC_SAMPLES_X,
        ] {
            let (name, schema) = map_schema(topic);
            out.push((topic, name, schema));
        }
        out.push((TOPIC_PORTRAITS, "stickslip.Portraits", portraits));
        out
    }

    crate::message_record!(Self::messages, Self::data);

    fn recorded_parts(_: &PortraitConfig, points: &Vec<Point>) -> Vec<Point> {
        points.clone()
    }

    fn report(
        fig: &Figure<Self>,
        p: &Vec<Point>,
        key: &str,
        _: Option<&crate::record::Recorded>,
    ) -> Files {
        let c = &fig.config;
        report::figure::one_figure(&fig.name, "points.csv", |svg| {
            (
                report::portrait::svg(fig, c, p),
                report::portrait::csv(p),
                report::portrait::markdown(fig, c, p, svg, key),
            )
        })
    }
}
