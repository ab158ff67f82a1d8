//! `orbit`: the Poincaré sections along a one-parameter sweep, in three parts: the sweep
//! from the manifest's initial state, and the sweeps up and down that start each value from
//! the previous one's last section point.

use crate::experiment::channels::{
    schema, MelnikovLineMsg, OrbitMelnikovMsg, TOPIC_MELNIKOV_LINE, TOPIC_ORBIT,
    TOPIC_ORBIT_MELNIKOV,
};
use crate::experiment::orbit::{compute, OrbitMsg, Sweep};
use crate::experiment::{
    lanes_bytes, Channel, Figure, Files, Heading, Kind, Message, Messages, Size, Tick,
};
use crate::manifest::kinds::{parse_orbit, OrbitConfig};
use crate::record::channels::to_json;
use crate::record::read::parse;
use crate::record::{RecordError, Result};
use crate::report;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Orbit;

/// Bytes a run holds per section point (the parts, then the record's messages) and bytes of
/// the record per section point, measured on `orbit-gamma` with 200 values at t_end = 300
/// and 1500 (28,600 and 258,000 section points: 93 and 184 MB of peak memory, 0.5 and
/// 4.0 MB of record), rounded up.
const HELD_BYTES_PER_STROBE: f64 = 400.0;
const RECORD_BYTES_PER_STROBE: f64 = 20.0;

/// Marks of points on the line.
const LINE_MARKS: usize = 60;

/// The sweep's threshold at log time 0, and for a sweep of gamma whose range holds gamma_c
/// a vertical line of marks over the sections' range of x at gamma_c's log time.
fn marks(c: &OrbitConfig, orbit: &[&OrbitMsg]) -> Result<Messages> {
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

fn orbit_schema() -> serde_json::Value {
    schema(
        "stickslip.Orbit",
        &[
            ("sweep", "string"),
            ("k", "integer"),
            ("value", "number"),
            ("start_x", "number"),
            ("start_v", "number"),
            ("restarted", "boolean"),
            ("m", "integer[]"),
            ("x", "number[]"),
            ("v", "number[]"),
            ("class", "string"),
            ("amplitude", "number"),
            ("stick_fraction", "number"),
            ("period", "integer"),
        ],
    )
}

impl Orbit {
    /// The record's messages: every value at the log time of its value; at one value the
    /// sweeps keep their part order (initial, up, down).
    fn messages(c: &OrbitConfig, parts: &[Vec<OrbitMsg>]) -> Result<Messages> {
        let mut orbit: Vec<&OrbitMsg> = parts.iter().flatten().collect();
        let mut out = marks(c, &orbit)?;
        orbit.sort_by_key(|m| m.k);
        for m in orbit {
            out.push((TOPIC_ORBIT, c.log_time(m.value), to_json(TOPIC_ORBIT, m)?));
        }
        Ok(out)
    }

    /// The data of a verified record's messages (in file order), checked whole against the
    /// config.
    fn data(c: &OrbitConfig, messages: &[Message]) -> Result<Vec<OrbitMsg>> {
        let orbit = messages
            .iter()
            .filter(|m| m.topic == TOPIC_ORBIT)
            .map(|m| parse::<OrbitMsg>(m.topic, m.data))
            .collect::<Result<Vec<_>>>()?;
        if orbit.len() != 3 * c.sweep.n {
            return Err(RecordError::Incomplete(format!(
                "{} orbit messages for 3 sweeps of {} values",
                orbit.len(),
                c.sweep.n
            )));
        }
        Ok(orbit)
    }
}

impl Kind for Orbit {
    const NAME: &'static str = "orbit";
    type Config = OrbitConfig;
    /// One sweep, value by value in the order it ran.
    type Part = Vec<OrbitMsg>;
    /// Every value of every sweep, in record order.
    type Data = Vec<OrbitMsg>;

    fn parse(path: &Path, text: &str) -> crate::manifest::Result<(Heading, OrbitConfig)> {
        parse_orbit(path, text)
    }

    fn parts(_: &OrbitConfig) -> Vec<String> {
        Sweep::ALL.iter().map(|s| s.as_str().to_string()).collect()
    }

    fn work(c: &OrbitConfig, _part: &str) -> u64 {
        c.sweep.n as u64
    }

    fn trajectory_steps(c: &OrbitConfig) -> f64 {
        let steps = (c.dynamics.integration.t_end / c.dynamics.integration.step).round();
        // Two trajectories per value from the initial state, one section trace per value
        // in every sweep, at a full SIMD batch each for the sequential sweeps.
        let n = c.sweep.n as f64;
        steps * (3.0 * n + 2.0 * n * crate::classify::LANES as f64)
    }

    fn size(c: &OrbitConfig) -> Size {
        let it = &c.dynamics.integration;
        let tg = crate::integrate::TimeGrid::new(it.step, it.t_end, it.t_transient);
        let window = (it.t_end - it.t_transient).max(0.0);
        let strobes =
            (window * c.dynamics.model.omega / std::f64::consts::TAU).floor() as usize + 1;
        let total = (3 * c.sweep.n * strobes) as f64;
        Size {
            per_thread_bytes: lanes_bytes(&tg),
            held_bytes: total * HELD_BYTES_PER_STROBE,
            record_bytes: total * RECORD_BYTES_PER_STROBE,
            record_what: format!(
                "3 sweeps of {} values x {strobes} section points each ((integration.t_end - integration.t_transient) x omega / 2 pi)",
                c.sweep.n
            ),
            shrink: "shorten integration.t_end - integration.t_transient or take fewer sweep.n values",
        }
    }

    fn compute(c: &OrbitConfig, part: &str, tick: Tick) -> Vec<OrbitMsg> {
        let sweep = Sweep::parse(part).expect("a part of an orbit is a sweep");
        compute(c, sweep, tick)
    }

    fn channels(_: &OrbitConfig) -> Vec<Channel> {
        vec![
            (
                TOPIC_ORBIT_MELNIKOV,
                "stickslip.OrbitMelnikov",
                schema(
                    "stickslip.OrbitMelnikov",
                    &[
                        ("parameter", "string"),
                        ("at", "string"),
                        ("marked", "boolean"),
                        ("gamma_c", "number"),
                    ],
                ),
            ),
            (
                TOPIC_MELNIKOV_LINE,
                "stickslip.MelnikovLine",
                schema("stickslip.MelnikovLine", &[("x", "number[]")]),
            ),
            (TOPIC_ORBIT, "stickslip.Orbit", orbit_schema()),
        ]
    }

    crate::message_record!(Self::messages, Self::data);

    fn recorded_parts(_: &OrbitConfig, values: &Vec<OrbitMsg>) -> Vec<Vec<OrbitMsg>> {
        Sweep::ALL
            .iter()
            .map(|s| {
                let mut sweep: Vec<OrbitMsg> = values
                    .iter()
                    .filter(|m| m.sweep == s.as_str())
                    .cloned()
                    .collect();
                // In the order the sweep ran: the sweep down from the last value.
                sweep.sort_by_key(|m| m.k);
                if *s == Sweep::Down {
                    sweep.reverse();
                }
                sweep
            })
            .collect()
    }

    fn report(
        fig: &Figure<Self>,
        v: &Vec<OrbitMsg>,
        key: &str,
        _: Option<&crate::record::Recorded>,
    ) -> Files {
        let c = &fig.config;
        report::figure::one_figure(&fig.name, "orbit.csv", |svg| {
            (
                report::orbit::svg(fig, c, v),
                report::orbit::csv(v),
                report::orbit::markdown(fig, c, v, svg, key),
            )
        })
    }
}
