//! `friction`: the friction law of the paper's Fig. 2 sampled over a range of relative
//! speed y; one part, no integration.

use crate::experiment::channels::{schema, FrictionXMsg, TOPIC_FRICTION, TOPIC_FRICTION_X};
use crate::experiment::friction::{compute, FrictionMsg};
use crate::experiment::{Channel, Figure, Files, Heading, Kind, Message, Messages, Tick};
use crate::manifest::kinds::{parse_friction, FrictionConfig};
use crate::record::channels::to_json;
use crate::record::read::parse;
use crate::record::{RecordError, Result};
use crate::report;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Friction;

impl Friction {
    /// The record's messages: the curve, and its `y` axis for the plots.
    fn messages(_: &FrictionConfig, parts: &[FrictionMsg]) -> Result<Messages> {
        let mut out = Vec::new();
        for f in parts {
            out.push((TOPIC_FRICTION, 0, to_json(TOPIC_FRICTION, f)?));
            let x = FrictionXMsg { y: f.y.clone() };
            out.push((TOPIC_FRICTION_X, 0, to_json(TOPIC_FRICTION_X, &x)?));
        }
        Ok(out)
    }

    /// The data of a verified record's messages (in file order), checked whole against the
    /// config.
    fn data(_: &FrictionConfig, messages: &[Message]) -> Result<FrictionMsg> {
        let mut curve = None;
        for m in messages.iter().filter(|m| m.topic == TOPIC_FRICTION) {
            curve = Some(parse(m.topic, m.data)?);
        }
        curve.ok_or_else(|| RecordError::Incomplete(format!("no message on {TOPIC_FRICTION}")))
    }
}

impl Kind for Friction {
    const NAME: &'static str = "friction";
    type Config = FrictionConfig;
    type Part = FrictionMsg;
    type Data = FrictionMsg;

    fn parse(path: &Path, text: &str) -> crate::manifest::Result<(Heading, FrictionConfig)> {
        parse_friction(path, text)
    }

    fn parts(_: &FrictionConfig) -> Vec<String> {
        vec!["curve".into()]
    }

    fn trajectory_steps(_: &FrictionConfig) -> f64 {
        0.0
    }

    fn compute(c: &FrictionConfig, _part: &str, tick: Tick) -> FrictionMsg {
        let out = compute(c);
        tick(1);
        out
    }

    fn channels(_: &FrictionConfig) -> Vec<Channel> {
        let curve = schema(
            "stickslip.Friction",
            &[
                ("y", "number[]"),
                ("t", "number[]"),
                ("jump_min", "number"),
                ("jump_max", "number"),
            ],
        );
        vec![
            (TOPIC_FRICTION, "stickslip.Friction", curve),
            (
                TOPIC_FRICTION_X,
                "stickslip.FrictionX",
                schema("stickslip.FrictionX", &[("y", "number[]")]),
            ),
        ]
    }

    crate::message_record!(Self::messages, Self::data);

    fn recorded_parts(_: &FrictionConfig, data: &FrictionMsg) -> Vec<FrictionMsg> {
        vec![data.clone()]
    }

    fn report(
        fig: &Figure<Self>,
        f: &FrictionMsg,
        key: &str,
        _: Option<&crate::record::Recorded>,
    ) -> Files {
        let c = &fig.config;
        report::figure::one_figure(&fig.name, "friction.csv", |svg| {
            (
                report::friction::svg(fig, c, f),
                report::friction::csv(f),
                report::friction::markdown(fig, c, f, svg, key),
            )
        })
    }
}
