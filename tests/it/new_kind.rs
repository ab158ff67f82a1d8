//! Adding a kind, as docs/architecture.md's "Adding a kind" describes it: a tiny kind
//! defined here, in test code, implements `Kind` and nothing else, and the library's one
//! run path, record, shards, verify and report take it as they take the shipped kinds.
//! The registry (`kinds::NAMES`) is what the CLI dispatches on; this kind is not in it, so
//! it is driven through the library.

use crate::common::Dir;
use serde::{Deserialize, Serialize};
use std::path::Path;
use stickslip::experiment::channels::schema;
use stickslip::experiment::record::{read, read_messages, recorded_parts, write_messages};
use stickslip::experiment::{
    Channel, Figure, FigureRecord, Files, Heading, Kind, Message, Messages, Tick, FIGURE_ENGINE,
};
use stickslip::manifest::{ManifestError, Result};
use stickslip::record::RecordError;

/// `x(t) = exp(-rate t)` at `t = 1..=n`, one part per t.
#[derive(Debug, Clone, PartialEq)]
struct Decay;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DecayConfig {
    rate: f64,
    n: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Sample {
    t: u64,
    x: f64,
}

const TOPIC: &str = "/stickslip/decay";

impl Kind for Decay {
    const NAME: &'static str = "decay";
    type Config = DecayConfig;
    type Part = Sample;
    type Data = Vec<Sample>;

    fn parse(path: &Path, text: &str) -> Result<(Heading, DecayConfig)> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Raw {
            #[allow(dead_code)]
            kind: String,
            name: String,
            rate: f64,
            n: usize,
        }
        let raw: Raw = serde_json::from_str(text).map_err(|e| ManifestError::Field {
            path: path.into(),
            field: "(manifest)".into(),
            message: e.to_string(),
        })?;
        if !(raw.rate > 0.0 && raw.rate <= 10.0) {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "rate".into(),
                value: raw.rate.to_string(),
                allowed: "0 < rate <= 10".into(),
            });
        }
        let heading = Heading {
            name: raw.name,
            title: None,
            description: None,
            base: None,
        };
        Ok((
            heading,
            DecayConfig {
                rate: raw.rate,
                n: raw.n,
            },
        ))
    }

    fn parts(c: &DecayConfig) -> Vec<String> {
        (1..=c.n).map(|t| format!("t-{t}")).collect()
    }

    fn trajectory_steps(c: &DecayConfig) -> f64 {
        c.n as f64
    }

    fn compute(c: &DecayConfig, part: &str, tick: Tick) -> Sample {
        let t: u64 = part.strip_prefix("t-").unwrap().parse().unwrap();
        tick(1);
        Sample {
            t,
            x: (-c.rate * t as f64).exp(),
        }
    }

    fn channels(_: &DecayConfig) -> Vec<Channel> {
        let s = schema("stickslip.Decay", &[("t", "integer"), ("x", "number")]);
        vec![(TOPIC, "stickslip.Decay", s)]
    }

    fn write<W: std::io::Write + std::io::Seek>(
        w: W,
        key: &str,
        c: &DecayConfig,
        parts: &[Sample],
    ) -> stickslip::record::Result<W> {
        let messages: Messages = parts
            .iter()
            .map(|p| (TOPIC, p.t * 1_000_000_000, serde_json::to_vec(p).unwrap()))
            .collect();
        write_messages::<Self, W>(w, key, c, messages)
    }

    fn read(bytes: &[u8]) -> stickslip::record::Result<FigureRecord<Self>> {
        read_messages::<Self>(bytes, |c: &DecayConfig, messages: &[Message]| {
            let out: Vec<Sample> = messages
                .iter()
                .filter(|m| m.topic == TOPIC)
                .map(|m| stickslip::record::read::parse(m.topic, m.data))
                .collect::<stickslip::record::Result<_>>()?;
            if out.len() != c.n {
                return Err(RecordError::Incomplete(format!(
                    "{} samples of {}",
                    out.len(),
                    c.n
                )));
            }
            Ok(out)
        })
    }

    fn recorded_parts(_: &DecayConfig, data: &Vec<Sample>) -> Vec<Sample> {
        data.clone()
    }

    fn report(
        fig: &Figure<Self>,
        data: &Vec<Sample>,
        key: &str,
        _: Option<&stickslip::record::Recorded>,
    ) -> Files {
        let csv: String = std::iter::once("t,x\n".to_string())
            .chain(data.iter().map(|s| format!("{},{}\n", s.t, s.x)))
            .collect();
        let md = format!("# {}\n\nKey `{key}`.\n", fig.title);
        vec![
            ("decay.csv".into(), csv.into_bytes()),
            ("report.md".into(), md.into_bytes()),
        ]
    }
}

fn options(d: &Dir) -> stickslip::run::Options {
    stickslip::run::Options {
        results_dir: d.path().join("results"),
        force: false,
        allow_long: false,
        allow_large: false,
        progress: false,
        bar: None,
        verify: None,
    }
}

#[test]
fn a_kind_defined_outside_the_library_runs_records_shards_verifies_and_reports() {
    let d = Dir::new();
    let bad = d.write(
        "bad.json",
        r#"{"kind": "decay", "name": "decay", "rate": 0.0, "n": 4}"#,
    );
    let e = Figure::<Decay>::load(&bad).expect_err("rate 0 is out of range");
    assert!(
        e.to_string().contains("rate") && e.to_string().contains("0 < rate <= 10"),
        "{e}"
    );
    let path = d.write(
        "decay.json",
        r#"{"kind": "decay", "name": "decay", "rate": 0.5, "n": 4}"#,
    );
    let fig = Figure::<Decay>::load(&path).unwrap();
    let log = |_: &str| {};

    // The one run path: computed, then reused.
    let opts = options(&d);
    let first = stickslip::run::run(&fig, &opts, &log).unwrap();
    assert!(
        matches!(first, stickslip::run::Outcome::Computed { computed: 4, .. }),
        "{first:?}"
    );
    let again = stickslip::run::run(&fig, &opts, &log).unwrap();
    assert!(
        matches!(again, stickslip::run::Outcome::Cached { .. }),
        "{again:?}"
    );

    // The record reads back to the parts, under the kind's key and engine.
    let mcap = stickslip::run::Paths::new(&opts.results_dir, &fig.key()).mcap;
    let whole = std::fs::read(&mcap).unwrap();
    let rec = read::<Decay>(&whole).unwrap();
    assert_eq!(
        (rec.key.as_str(), rec.engine.as_str()),
        (fig.key().as_str(), FIGURE_ENGINE)
    );
    let xs: Vec<f64> = rec.data.iter().map(|s| s.x).collect();
    assert_eq!(
        xs,
        (1..=4).map(|t| (-0.5 * t as f64).exp()).collect::<Vec<_>>()
    );

    // Two shards merged write the whole run's bytes.
    let d2 = Dir::new();
    let sharded = options(&d2);
    for k in 1..=2 {
        let shard = stickslip::run::shard::Shard { k, n: 2 };
        stickslip::run::shard::run_shard(&fig, &sharded, shard, &log).unwrap();
    }
    stickslip::run::shard::merge(&fig, &sharded, &log).unwrap();
    let merged = std::fs::read(stickslip::run::Paths::new(&sharded.results_dir, &fig.key()).mcap);
    assert_eq!(merged.unwrap(), whole);

    // Verify recomputes its parts bit for bit.
    let held: Vec<_> = recorded_parts(&rec).into_iter().enumerate().collect();
    let picks = stickslip::run::verify::sample(held.len(), 4, 1);
    assert_eq!(picks, [0, 1, 2, 3]);
    let differences =
        stickslip::run::verify::kind::check_parts::<Decay>(&rec.config, &held, &picks, false);
    assert!(differences.is_empty(), "{differences:?}");

    // The report, from the verified record alone.
    let written =
        stickslip::report::figure::report(&fig, &opts.results_dir, &d.path().join("reports"))
            .unwrap();
    assert_eq!(written.len(), 2, "{written:?}");
    let csv = std::fs::read_to_string(d.path().join("reports/decay/decay.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
}

/// A manifest naming a kind no module registers is refused with exit status 2, an error
/// that names the file, `kind` and every registered name, and no file written.
#[test]
fn an_unknown_kind_is_refused_with_the_registered_names() {
    let d = Dir::new();
    d.write("m.json", r#"{"kind": "bif2", "name": "m"}"#);
    let o = d.run(&["run", "m.json"]);
    assert_eq!(o.status.code(), Some(2));
    let err = crate::common::stderr(&o);
    assert!(
        err.contains("m.json") && err.contains("`kind` = \"bif2\""),
        "{err}"
    );
    for name in stickslip::kinds::NAMES {
        assert!(err.contains(&format!("\"{name}\"")), "{name} not in: {err}");
    }
    assert_eq!(d.files(), ["m.json"]);
}
